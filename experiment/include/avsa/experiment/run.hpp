#pragma once
// `avsa run` as a library: what a run is asked for, the scenario it prepares and the runs on the
// three backends (simulation, the hardware, a recorded session), for the CLI and the Python
// module (python/).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "avsa/attention/knowledge.hpp"
#include "avsa/attention/loop.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::experiment {

/// What a run is asked for (the flags of `avsa run`, `avsa record` and `avsa bench`).
struct RunOptions {
  std::string scenario;
  std::string out;
  std::optional<std::uint64_t> seed;
  bool no_audio = false;
  bool no_vision = false;
  bool no_cancellation = false;
  bool no_video = false;
  bool every_frame = false;
  std::string until_key;
  std::string record;
  std::string backend = "sim";
  std::string backend_config;  ///< hw: the backend config file
  std::string session;         ///< replay: the recorded session
  double seconds = 10.0;       ///< hw: how long to run
  std::string size;
  double frame_rate = 0.0;
  std::vector<std::string> set;  ///< --set PATH=VALUE overrides of scenario fields
  bool view = false;             ///< --view: the live view in a window (needs an X display)
  bool view_hold = false;  ///< --view-hold: keep it open after the run until a key or a signal
  /// Files copied into the recorded session before it is published: {source, name}.
  std::vector<std::pair<std::string, std::string>> record_inputs;
};

/// The smallest camera image at which the shipped flute/violin scenario keeps its foci, found by
/// a sweep of sizes and seeds (docs/rendering.md, "Image size"); runs below it are warned.
inline constexpr int kSmallestReliableWidth = 176;
inline constexpr int kSmallestReliableHeight = 132;
/// Warns (spdlog) when the scenario's images are smaller than that.
void warnIfImagesTooSmall(const sim::Scenario& scenario);

/// --frame-rate's bound (robot::kMinFrameRateHz to kMaxFrameRateHz); throws avsa::Error naming
/// the flag.
void checkFrameRate(double hz);
/// The command line's changes to a loaded scenario: --seed, --size, --frame-rate, --until-key.
/// Throws avsa::Error naming the flag for a bad value.
void applyRunOptions(sim::Scenario& scenario, const RunOptions& o);
/// The teacher's answers of a scenario.
std::vector<attention::ScriptedTeacher::Answer> teacherAnswers(const sim::Scenario& scenario);
/// The loop's settings for a scenario and the command line's ablations (the same for every
/// backend).
attention::LoopParameters loopParameters(const sim::Scenario& scenario,
                                         const robot::ReportFrame& report, const RunOptions& o);
/// `avsa run`: loads o.scenario with o.set, applies the options and runs it on o.backend.
/// Returns summary.json's content.
nlohmann::json runScenario(const RunOptions& o);
/// The closed loop on a prepared scenario in simulation; writes o.out (atomically) and, with
/// o.record, a session. Returns summary.json's content.
nlohmann::json runSimulated(const RunOptions& o, const sim::Scenario& scenario);
/// The loop on a recorded session (o.session): events.jsonl and summary.json with the focus at
/// the recorded key times.
nlohmann::json runReplay(const RunOptions& o, const sim::Scenario& scenario);
/// The loop on the robot (o.backend_config) for o.seconds.
nlohmann::json runHardware(const RunOptions& o, const sim::Scenario& scenario);

}  // namespace avsa::experiment
