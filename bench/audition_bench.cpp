// The whole audition pipeline (STFT of four channels, burst rule, NLMS cancellation, peaks,
// pitches, directions with the sphere head, tracking) on 60 s of four-channel 48 kHz audio
// from the acoustic propagator: the violin and flute playing in turn and together while the
// body turns back and forth (motor noise). Counter x_realtime = audio seconds per second of
// computation (goal: >= 200 on one core).
//
// BM_AvsaAudioCli: `avsa audio FILE --motor-log LOG --json OUT` end to end on the same
// recording written as a WAV (as a user runs it): the child's CPU time (user + system, from
// wait4) is the iteration time, and its peak resident memory a counter (goal: <= 0.4 s of CPU
// for the 60 s file). BM_AvsaAudioCli600s and BM_AvsaAudioSim600s: peak memory for 10 minutes
// (goal: <= 150 MB, independent of the length).
//
//   build/release/bench/avsa_bench_audition
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "../tests/support/child_usage.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/wav.hpp"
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

/// Times `avsa ARGS...` per iteration by the child's CPU (manual time) and sets the counter
/// peak_rss_mb; a failing command ends the benchmark with an error.
void timeAvsa(benchmark::State& state, const std::vector<std::string>& args) {
  double peak = 0.0;
  for (auto _ : state) {
    const auto u = avsa::test::runChild(AVSA_CLI, args);
    if (!WIFEXITED(u.status) || WEXITSTATUS(u.status) != 0) {
      state.SkipWithError(("avsa " + args.front() + " failed").c_str());
      break;
    }
    peak = std::max(peak, static_cast<double>(u.peak_rss_kb) / 1024.0);
    state.SetIterationTime(u.cpu_s);
  }
  state.counters["peak_rss_mb"] = peak;
}

/// The pipeline benchmark's recording as a WAV and its motor log, in a temporary directory.
std::filesystem::path writeRecording(double seconds) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("avsa_bench_audio_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<bool> moving;
  const auto blocks = record(seconds, moving);
  avsa::robot::AudioWavWriter wav(dir / "rec.wav");
  for (const auto& b : blocks) wav.write(b);
  wav.commit();
  std::ofstream log(dir / "rec.motors.jsonl");
  for (std::size_t i = 0; i < moving.size(); ++i)
    log << "{\"t\": " << 0.01 * static_cast<double>(i)
        << ", \"moving\": " << (moving[i] ? "true" : "false") << "}\n";
  return dir;
}

void runCli(benchmark::State& state, double seconds) {
  const auto dir = writeRecording(seconds);
  timeAvsa(state, {"audio", (dir / "rec.wav").string(), "--motor-log",
                   (dir / "rec.motors.jsonl").string(), "--json", (dir / "out.json").string()});
  state.counters["x_realtime"] =
      benchmark::Counter(seconds, benchmark::Counter::kIsIterationInvariantRate);
  std::filesystem::remove_all(dir);
}

void BM_AvsaAudioCli(benchmark::State& state) {
  runCli(state, 60.0);
}
void BM_AvsaAudioCli600s(benchmark::State& state) {
  runCli(state, 600.0);
}

void BM_AvsaAudioSim600s(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("avsa_bench_audio_sim_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  timeAvsa(state, {"audio-sim", AVSA_MODELS_DIR "/flute_violin.xml", "--source", "violin:violin@70",
                   "--source", "flute:flute@70/2-600", "--joint", "body_yaw=30", "--seconds", "600",
                   "--out", (dir / "sim.wav").string()});
  std::filesystem::remove_all(dir);
}

BENCHMARK(BM_AvsaAudioCli)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseManualTime();
BENCHMARK(BM_AvsaAudioCli600s)->Unit(benchmark::kMillisecond)->Iterations(1)->UseManualTime();
BENCHMARK(BM_AvsaAudioSim600s)->Unit(benchmark::kMillisecond)->Iterations(1)->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
