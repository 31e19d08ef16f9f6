// The whole audition pipeline (STFT of four channels, burst rule, NLMS cancellation, peaks,
// pitches, directions with the sphere head, tracking) on 60 s of four-channel 48 kHz audio
// from the acoustic propagator: the violin and flute playing in turn and together while the
// body turns back and forth (motor noise). Counter x_realtime = audio seconds per second of
// computation (goal: >= 200 on one core).
//
//   build/release/bench/avsa_bench_audition
#include <benchmark/benchmark.h>

#include "avsa/audio/audition.hpp"
#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/world.hpp"

namespace {

std::vector<avsa::robot::AudioBlock> record(double seconds, std::vector<bool>& moving) {
  avsa::sim::World world(AVSA_MODELS_DIR "/flute_violin.xml");
  std::vector<avsa::sim::SoundSource> s(2);
  s[0].name = "violin";
  s[0].body = "violin";
  s[0].signal = avsa::sim::HarmonicTone::violin();
  s[1].name = "flute";
  s[1].body = "flute";
  s[1].signal = avsa::sim::HarmonicTone::flute();
  s[1].start_s = 2.0;
  avsa::sim::AcousticPropagator prop(world, {}, s);
  prop.capture(world);
  std::vector<avsa::robot::AudioBlock> blocks;
  for (int i = 1; i <= static_cast<int>(seconds * 1000); ++i) {
    if (i % 3000 == 0) {
      avsa::robot::GazeCommand c;
      c.body_yaw = (i / 3000) % 2 == 0 ? 0.6 : -0.6;
      world.command(c);
    }
    world.step(0.001);
    prop.capture(world, world.takeStopperHits());
    if (i % 10 == 0) {
      blocks.push_back(prop.render(480));
      moving.push_back(world.isMoving());
    }
  }
  return blocks;
}

void BM_AuditionPipeline(benchmark::State& state) {
  std::vector<bool> moving;
  const auto blocks = record(60.0, moving);
  for (auto _ : state) {
    avsa::audio::Audition audition;
    for (std::size_t i = 0; i < blocks.size(); ++i)
      benchmark::DoNotOptimize(audition.feed(blocks[i], moving[i]).size());
    audition.finish();
  }
  state.counters["x_realtime"] =
      benchmark::Counter(60.0, benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_AuditionPipeline)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
