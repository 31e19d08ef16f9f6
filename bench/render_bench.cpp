// Stereo pairs per second of sim::Renderer on the flute/violin scene, next to a bare MuJoCo
// render loop (OSMesa context, mjv_updateScene, mjr_render, mjr_readPixels) of the same scene at
// the same quality (RenderQuality::fast()'s multisamples) in the same run. The figure is the
// ratio of the two rates (goal: within 10 %).
//
//   build/release/bench/avsa_bench_render
#include <GL/osmesa.h>
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "../tests/support/bare_mujoco.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"
#include "ratio_reporter.hpp"

namespace {

const char* const kScene = AVSA_MODELS_DIR "/flute_violin.xml";

avsa::sim::RenderQuality quality(bool shadows) {
  avsa::sim::RenderQuality q = avsa::sim::RenderQuality::fast();
  q.shadows = shadows;
  return q;
}

void BM_SimRendererStereo(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  const bool shadows = state.range(2) != 0;
  avsa::sim::World world(kScene);
  avsa::sim::Renderer renderer(world, quality(shadows));
  for (auto _ : state) {
    auto frame = renderer.renderStereo(world, w, h);
    benchmark::DoNotOptimize(frame.left.rgb.data);
  }
  state.SetItemsProcessed(state.iterations());  // items = stereo pairs
  state.SetLabel(shadows ? "shadows" : "no shadows");
}

/// The furnished, textured room (models/flute_violin_room.xml) at the default quality: what the
/// room scenario's loop renders every frame.
void BM_SimRendererStereoRoom(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  avsa::sim::World world(AVSA_MODELS_DIR "/flute_violin_room.xml");
  avsa::sim::Renderer renderer(world);
  for (auto _ : state) {
    auto frame = renderer.renderStereo(world, w, h);
    benchmark::DoNotOptimize(frame.left.rgb.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("room, no shadows, 4x MSAA");
}

/// The cost of RenderQuality::best(): 4096 shadow map and 4x multisampling.
void BM_SimRendererStereoBest(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  avsa::sim::World world(kScene);
  avsa::sim::Renderer renderer(world, avsa::sim::RenderQuality::best());
  for (auto _ : state) {
    auto frame = renderer.renderStereo(world, w, h);
    benchmark::DoNotOptimize(frame.left.rgb.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("shadows + 4x MSAA");
}

/// The baseline: what any MuJoCo program must do to get two RGB images off-screen, at the
/// default quality's multisamples (RenderQuality::fast()), so that both sides render the same
/// image.
void BM_BareMujocoStereo(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  const bool shadows = state.range(2) != 0;
  char error[1000] = "";
  std::unique_ptr<mjModel, void (*)(mjModel*)> m(mj_loadXML(kScene, nullptr, error, 1000),
                                                 mj_deleteModel);
  if (!m) throw std::runtime_error(error);
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
  mj_forward(m.get(), d.get());
  avsa::testing::BareMujocoRenderer bare(*m, avsa::sim::RenderQuality::fast().multisamples,
                                         shadows);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(3 * w * h));
  const int cams[2] = {bare.cameraId("left"), bare.cameraId("right")};
  for (auto _ : state) {
    for (int id : cams) {
      bare.render(*d, id, w, h, rgb.data());
      benchmark::DoNotOptimize(rgb.data());
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(shadows ? "shadows" : "no shadows");
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int shadows : {0, 1}) {
    b->Args({320, 240, shadows});
    b->Args({640, 480, shadows});
  }
  // Wall time: llvmpipe renders on worker threads, so CPU time of the calling thread says little.
  b->ArgNames({"w", "h", "shadows"})->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
}

BENCHMARK(BM_BareMujocoStereo)->Apply(sizes);
BENCHMARK(BM_SimRendererStereo)->Apply(sizes);
/// The two image sizes, for the benchmarks with a fixed quality.
void sizesOnly(benchmark::internal::Benchmark* b) {
  b->Args({320, 240})->Args({640, 480})->ArgNames({"w", "h"});
  b->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
}

BENCHMARK(BM_SimRendererStereoRoom)->Apply(sizesOnly);
BENCHMARK(BM_SimRendererStereoBest)->Apply(sizesOnly);

}  // namespace

int main(int argc, char** argv) {
  return avsa::bench::runWithRatios(argc, argv, {{"BM_SimRendererStereo", "BM_BareMujocoStereo"}});
}
