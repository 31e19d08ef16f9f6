// `avsa run` on a robot other than the simulator: a recorded session (--backend replay) or the
// hardware (--backend hw), with events.jsonl and summary.json.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/run.hpp"
#include "avsa/robot/session.hpp"
#ifdef AVSA_HAVE_DRIVERS
#include "avsa/drivers/hardware_robot.hpp"
#endif
#include "cognition.hpp"
#include "event_log.hpp"
#include "run_outputs.hpp"

namespace avsa::experiment {
namespace {

namespace fs = std::filesystem;

/// The loop on a robot other than the simulator (a replay or the hardware): no scenario
/// timeline and no ground truth; events.jsonl and summary.json (the focus at the recorded key
/// times of a replay, or at the end).
nlohmann::json runOnRobot(robot::RobotIO& io, const sim::Scenario& scenario,
                          const robot::ReportFrame& report, const RunOptions& o,
                          const std::vector<std::pair<std::string, double>>& keys,
                          const std::function<bool()>& done) {
  RunOutputs outputs(o);
  const fs::path& staging = outputs.dir();
  const StagedDirectory* staged_session = outputs.session();
  {
    std::ofstream event_file(staging / "events.jsonl");
    events::EventLog log(
        [&event_file](const nlohmann::json& line) { event_file << line.dump() << '\n'; });
    const auto lp = loopParameters(scenario, report, o);
    std::optional<robot::RecordingRobot> recording;
    if (staged_session)
      recording.emplace(io, staged_session->path(), report.originWorld(), o.backend);
    robot::RobotIO& loop_io = recording ? static_cast<robot::RobotIO&>(*recording) : io;
    Cognition cognition(scenario, loop_io, lp, &log);
    const auto& att = cognition.attention();
    auto& loop = cognition.loop();
    nlohmann::json focus = nlohmann::json::array();
    std::size_t next_key = 0;
    const auto start = std::chrono::steady_clock::now();
    const auto focusName = [&] { return cognition.focus().value_or(""); };
    const auto takeKeys = [&] {
      while (next_key < keys.size() && io.now() >= keys[next_key].second - 1e-9) {
        focus.push_back(focusName());
        ++next_key;
      }
    };
    while (!done()) {
      takeKeys();
      checkInterrupt();
      loop.tick();
    }
    takeKeys();
    loop.finish();
    if (recording) recording->close();
    event_file.close();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& m : att.map().objects) {
      nlohmann::json j = {{"name", m.name}, {"azimuth_deg", m.azimuth_deg}};
      if (m.localised_by_vision)
        j["center_cm"] = {100 * report.fromWorld(m.center_world).x(),
                          100 * report.fromWorld(m.center_world).y(),
                          100 * report.fromWorld(m.center_world).z()};
      objects.push_back(j);
    }
    const nlohmann::json summary = {{"backend", o.backend},
                                    {"focus_sequence", focus},
                                    {"final_focus", focusName()},
                                    {"map", objects},
                                    {"session_time_s", io.now()},
                                    {"wall_time_s", wall},
                                    {"vision_events", loop.visionEvents()},
                                    {"audio_events", loop.audioEvents()}};
    writeFileAtomically(staging / "summary.json", summary.dump(2) + "\n");
    outputs.publish();
    spdlog::info("{} backend: {:.1f} s in {:.1f} s; focus sequence {}, final focus '{}'", o.backend,
                 io.now(), wall, focus.dump(), focusName());
    return summary;
  }
}

}  // namespace

nlohmann::json runReplay(const RunOptions& o, const sim::Scenario& scenario) {
  if (o.session.empty()) throw Error("--backend replay needs --session DIR (a recorded session)");
  robot::ReplayRobot replay(o.session);
  std::vector<std::pair<std::string, double>> keys;
  const fs::path key_file = fs::path(o.session) / "keys.jsonl";
  std::ifstream kf(key_file);
  int line_no = 0;
  for (std::string line; std::getline(kf, line);) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      keys.emplace_back(j.at("key").get<std::string>(), j.at("t").get<double>());
    } catch (const nlohmann::json::exception&) {
      throw Error(key_file.string() + ":" + std::to_string(line_no) +
                  ": expected {\"key\": LABEL, \"t\": SECONDS} on each line");
    }
  }
  return runOnRobot(replay, scenario, robot::ReportFrame(replay.reportOrigin()), o, keys,
                    [&] { return replay.finished(); });
}

nlohmann::json runHardware(const RunOptions& o, const sim::Scenario& scenario) {
#ifdef AVSA_HAVE_DRIVERS
  if (o.backend_config.empty())
    throw Error("--backend hw needs --backend-config FILE.yaml (docs/hardware.md)");
  drivers::HardwareRobot hw(drivers::HardwareConfig::load(o.backend_config));
  // The report frame of the robot at its zero pose (models/sig.xml's camera midpoint).
  const robot::ReportFrame report(Eigen::Vector3d(0.10, 0.0, 1.20));
  return runOnRobot(hw, scenario, report, o, {}, [&] { return hw.now() >= o.seconds; });
#else
  (void)o;
  (void)scenario;
  throw Error(
      "--backend hw: this build has no hardware drivers (install libserialport-dev, "
      "libmodbus-dev and libasound2-dev and rebuild)");
#endif
}

}  // namespace avsa::experiment
