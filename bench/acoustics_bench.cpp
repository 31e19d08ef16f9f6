// Real-time factor of the acoustic propagator: 2 harmonic sources (the flute and violin
// presets) moving at 0.5 m/s, 4 microphones, sphere head, motor noise of a turning body, in free
// field, in a shoebox room of order 3, and in one of order 12 with octave-band walls, air
// absorption and the late tail. Each iteration simulates 1 s of audio; the physics
// steps are excluded from the timing (manual timing of the captures and the rendering only:
// PauseTiming/ResumeTiming around every 1 ms step would cost CPU-clock system calls that land in
// the measurement), the geometry captures and the rendering are included. Counter x_realtime =
// audio seconds per second of computation (goal: >= 100 in free field, >= 20 with the room, one
// core).
//
//   build/release/bench/avsa_bench_acoustics
#include <benchmark/benchmark.h>

#include <chrono>

#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/world.hpp"

namespace {

const char* const kScene = AVSA_MODELS_DIR "/flute_violin.xml";

void runAcoustics(benchmark::State& state, int room_order, bool real_room = false) {
  avsa::sim::World world(kScene);
  avsa::sim::AcousticConfig cfg;
  cfg.room.enabled = room_order > 0;
  cfg.room.max_order = room_order;
  if (real_room) {
    // Octave-band walls (plaster, a carpeted floor, an absorbing ceiling), air at 20 C and
    // 50 %, and the late tail.
    cfg.room.absorption = avsa::sim::RoomConfig::uniformAbsorption(0.0);
    for (std::size_t w = 0; w < 4; ++w)
      cfg.room.absorption[w] = {0.02, 0.02, 0.03, 0.04, 0.05, 0.05, 0.05};
    cfg.room.absorption[4] = {0.08, 0.24, 0.57, 0.69, 0.71, 0.73, 0.73};
    cfg.room.absorption[5] = {0.30, 0.45, 0.60, 0.70, 0.75, 0.80, 0.80};
    cfg.room.air.enabled = true;
    cfg.room.late_tail = true;
  }
  std::vector<avsa::sim::SoundSource> sources(2);
  sources[0].name = "violin";
  sources[0].body = "violin";
  sources[0].signal = avsa::sim::HarmonicTone::violin();
  sources[1].name = "flute";
  sources[1].body = "flute";
  sources[1].signal = avsa::sim::HarmonicTone::flute();
  avsa::sim::AcousticPropagator prop(world, cfg, sources);
  prop.capture(world);
  const Eigen::Vector3d v0 = world.bodyPose("violin").translation();
  const Eigen::Vector3d f0 = world.bodyPose("flute").translation();
  const double dt = world.timestep();
  double sign = 1.0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    avsa::robot::GazeCommand turn;
    turn.body_yaw = sign * 0.5;
    sign = -sign;
    world.command(turn);
    Clock::duration spent{};
    for (int i = 0; i < 1000; ++i) {
      const double s = 0.5 * std::sin(world.time());
      world.setMocapPose("violin", v0 + Eigen::Vector3d(0.0, s, 0.0));
      world.setMocapPose("flute", f0 + Eigen::Vector3d(0.0, -s, 0.0));
      world.step(dt);
      const auto hits = world.takeStopperHits();
      const auto t0 = Clock::now();
      prop.capture(world, hits);
      spent += Clock::now() - t0;
    }
    const auto t0 = Clock::now();
    auto block = prop.render(48000);
    spent += Clock::now() - t0;
    benchmark::DoNotOptimize(block.channels[0].data());
    state.SetIterationTime(std::chrono::duration<double>(spent).count());
  }
  state.counters["x_realtime"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_AcousticsFreeField(benchmark::State& state) {
  runAcoustics(state, 0);
}
void BM_AcousticsRoomOrder3(benchmark::State& state) {
  runAcoustics(state, 3);
}

void BM_AcousticsRoomOrder12OctaveBandsTail(benchmark::State& state) {
  runAcoustics(state, 12, true);
}

BENCHMARK(BM_AcousticsFreeField)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseManualTime();
BENCHMARK(BM_AcousticsRoomOrder3)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseManualTime();
BENCHMARK(BM_AcousticsRoomOrder12OctaveBandsTail)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
