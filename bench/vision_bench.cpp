// The vision front end per RGB frame: our full cell model (3 channels, S scales, N
// orientations), our Gabor bank alone (FFT), the same Gabor bank with cv::filter2D (baseline;
// OpenCV switches to its DFT path for kernels this large), and cv::cornerHarris for reference,
// in the same run. Goal: full front end at 320x240 <= 12 ms, Gabor bank >= 10x filter2D.
// Corner detectors on a photograph textured on a plane (tests/support/textured_plane.hpp), seen
// from five robot poses: time per 640 x 480 image and repeatability at 1.5 px under the four
// viewpoint changes, pooled, every detector at equal counts (ours, cv::cornerHarris,
// cv::goodFeaturesToTrack, cv::FAST). BM_FrontEndRoom and BM_GraphExtractionRoom: the front
// end and graph extraction on the furnished room (models/flute_violin_room.xml) as the left
// camera sees it at the flute/violin scenario's start (issue goals at 640 x 480 on 2 cores:
// <= 25 ms and <= 5 ms per image).
//
//   build/release/bench/avsa_bench_vision
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "../tests/support/baseline_detectors.hpp"
#include "../tests/support/textured_plane.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/evaluation.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "ratio_reporter.hpp"
#include "scene_image.hpp"

namespace {

void BM_CellModelFull(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  model.process(img);  // plans and kernel spectra for this size
  for (auto _ : state) benchmark::DoNotOptimize(model.process(img).corners.data());
}

/// The furnished room from the left camera, the body turned 8 degrees right and the head 11
/// degrees down (toward the violin's plate, as at the scenario's start).
cv::Mat roomImage(int w, int h) {
  avsa::sim::World world(AVSA_MODELS_DIR "/flute_violin_room.xml");
  avsa::robot::GazeCommand c;
  c.body_yaw = avsa::robot::degToRad(-8.0);
  c.neck_tilt = avsa::robot::degToRad(-11.0);
  world.command(c);
  world.settle();
  avsa::sim::Renderer renderer(world);
  return renderer.render(world, "left", w, h).rgb;
}

void BM_FrontEndRoom(benchmark::State& state) {
  const cv::Mat img = roomImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  model.process(img);
  for (auto _ : state) benchmark::DoNotOptimize(model.process(img).corners.data());
}

void BM_GraphExtractionRoom(benchmark::State& state) {
  const cv::Mat img = roomImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  const auto cells = model.process(img);
  std::size_t vertices = 0;
  avsa::vision::GraphExtractor extractor;  // as the loop runs it: maps kept between frames
  for (auto _ : state) {
    const auto g = extractor.extract(cells, model.parameters());
    vertices = g.graph.vertices.size();
    benchmark::DoNotOptimize(vertices);
  }
  state.counters["vertices"] = static_cast<double>(vertices);
}

void BM_GaborBankFft(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  (void)model.complexCells(img);
  for (auto _ : state) benchmark::DoNotOptimize(model.complexCells(img).size());
}

/// The same bank: for every channel and kernel, two real filter2D calls and a magnitude.
void BM_GaborBankFilter2D(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const avsa::vision::CellModelParameters p;
  std::vector<avsa::vision::GaborKernel> kernels;
  for (int j = 0; j < p.scales; ++j) {
    for (int i = 0; i < p.orientations; ++i)
      kernels.emplace_back(p.sigma(j), i * M_PI / p.orientations, p.intensity_scale);
  }
  for (auto _ : state) {
    const auto channels = avsa::vision::opponentChannels(img);
    for (const auto& ch : channels) {
      for (const auto& k : kernels) {
        cv::Mat re;
        cv::Mat im;
        cv::Mat mag;
        cv::filter2D(ch, re, CV_32F, k.real(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
        cv::filter2D(ch, im, CV_32F, k.imag(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
        cv::magnitude(re, im, mag);
        benchmark::DoNotOptimize(mag.data);
      }
    }
  }
}

void BM_CornerHarris(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_RGB2GRAY);
  cv::Mat out;
  for (auto _ : state) {
    cv::cornerHarris(grey, out, 5, 3, 0.04);
    benchmark::DoNotOptimize(out.data);
  }
}

using Detector = std::function<std::vector<cv::Point2d>(const cv::Mat&, int)>;

/// The rendered views, made once per run (in a directory removed when the run ends).
struct PlaneViews {
  std::vector<avsa::testing::TexturedPlaneViews> views;
  std::vector<int> counts;  ///< our corner count above T_E in each first view
  std::string error;
};

const PlaneViews& planeViews() {
  static const std::unique_ptr<PlaneViews> data = [] {
    auto d = std::make_unique<PlaneViews>();
    const auto dir =
        std::filesystem::temp_directory_path() / ("avsa_bench_plane_" + std::to_string(::getpid()));
    try {
      const auto scene = avsa::testing::writeTexturedPlaneScene(dir, avsa::testing::kPhotograph);
      avsa::vision::CellModel model;
      for (const auto& [yaw, tilt] :
           {std::pair{10.0, 0.0}, {15.0, 8.0}, {20.0, 5.0}, {-12.0, -6.0}}) {
        d->views.push_back(avsa::testing::renderTexturedPlane(scene, 640, 480, yaw, tilt));
        d->counts.push_back(static_cast<int>(model.process(d->views.back().a.rgb).corners.size()));
      }
    } catch (const std::exception& e) {
      d->error = e.what();
    }
    std::filesystem::remove_all(dir);
    return d;
  }();
  return *data;
}

/// Time per image, and the pooled repeatability as a counter.
void detectorOnPlane(benchmark::State& state, const Detector& detect) {
  const auto& p = planeViews();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  int matched = 0;
  int common = 0;
  for (std::size_t i = 0; i < p.views.size(); ++i) {
    const auto& v = p.views[i];
    const auto r = avsa::vision::repeatability(
        detect(v.a.rgb, p.counts[i]), detect(v.b.rgb, p.counts[i]),
        avsa::vision::planeHomography(v.a, v.b, v.plane_point, v.plane_normal), {640, 480},
        {640, 480}, 1.5, 10.0);
    matched += r.matched;
    common += std::min(r.in_a, r.in_b);
  }
  for (auto _ : state) benchmark::DoNotOptimize(detect(p.views[0].a.rgb, p.counts[0]).size());
  state.counters["repeatability"] = common > 0 ? static_cast<double>(matched) / common : 0.0;
  state.counters["points"] = p.counts[0];
}

void BM_CornersOursOnPlane(benchmark::State& state) {
  avsa::vision::CellModelParameters ranked;
  ranked.corner_threshold /= 4;  // rank among the maxima above T_E / 4, as the tests do
  avsa::vision::CellModel model(ranked);
  detectorOnPlane(state, [&](const cv::Mat& img, int n) {
    return avsa::testing::cellModelPoints(model, img, n);
  });
}
void BM_CornersHarrisOnPlane(benchmark::State& state) {
  detectorOnPlane(state, avsa::testing::harrisPoints);
}
void BM_CornersShiTomasiOnPlane(benchmark::State& state) {
  detectorOnPlane(state, avsa::testing::shiTomasiPoints);
}
void BM_CornersFastOnPlane(benchmark::State& state) {
  detectorOnPlane(state, avsa::testing::fastPoints);
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({320, 240})
      ->Args({640, 480})
      ->ArgNames({"w", "h"})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

BENCHMARK(BM_CellModelFull)->Apply(sizes);
BENCHMARK(BM_GaborBankFft)->Apply(sizes);
BENCHMARK(BM_FrontEndRoom)->Apply(sizes);
BENCHMARK(BM_GraphExtractionRoom)->Apply(sizes);
BENCHMARK(BM_GaborBankFilter2D)->Apply(sizes);
BENCHMARK(BM_CornerHarris)->Apply(sizes);
BENCHMARK(BM_CornersOursOnPlane)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CornersHarrisOnPlane)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CornersShiTomasiOnPlane)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CornersFastOnPlane)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  return avsa::bench::runWithRatios(argc, argv,
                                    {{"BM_GaborBankFft", "BM_GaborBankFilter2D"},
                                     {"BM_CellModelFull", "BM_CornerHarris"},
                                     {"BM_CornersOursOnPlane", "BM_CornersHarrisOnPlane"}});
}
