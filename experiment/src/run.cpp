// `avsa run` in simulation: the closed loop, headless, with its report; the run's options and
// set-up for every backend.
#include "avsa/experiment/run.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "avsa/attention/loop.hpp"
#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/progress.hpp"
#include "avsa/robot/session.hpp"
#ifdef AVSA_HAVE_DRIVERS
#include "avsa/drivers/hardware_robot.hpp"
#endif
#include "avsa/experiment/live_view.hpp"
#include "avsa/experiment/parse.hpp"
#include "avsa/experiment/png.hpp"
#include "avsa/experiment/run.hpp"
#include "avsa/experiment/staged_output.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/scene_model.hpp"
#include "cognition.hpp"
#include "event_log.hpp"
#include "loop_view.hpp"
#include "recorder.hpp"
#include "run_outputs.hpp"
#include "view_composer.hpp"

namespace avsa::experiment {

namespace fs = std::filesystem;

/// A key's focus decided by less attention value than this is a knife-edge outcome: about 0.4 s
/// of fading (docs/scenario-format.md, "Writing the expectations").
constexpr double kKnifeEdge = 0.05;

RunOutputs::RunOutputs(const RunOptions& o) : options_(o), run_(fs::absolute(o.out)) {
  if (o.record.empty()) return;
  if (fs::exists(o.record)) throw Error(o.record + ": exists (a session folder must be new)");
  session_.emplace(o.record);
}

void RunOutputs::publish() {
  checkInterrupt();
  if (session_) {
    for (const auto& [from, name] : options_.record_inputs)
      fs::copy_file(from, session_->path() / name, fs::copy_options::overwrite_existing);
    session_->publish();
  }
  run_.publish();
}

namespace {}  // namespace

/// The teacher's answers of a scenario.
std::vector<attention::ScriptedTeacher::Answer> teacherAnswers(const sim::Scenario& scenario) {
  std::vector<attention::ScriptedTeacher::Answer> answers;
  for (const auto& a : scenario.teacher) {
    std::vector<cv::Point2d> shape;  // the image's y is down: a reflection, which fitting allows
    for (const auto& v : a.shape) shape.emplace_back(v.x(), v.y());
    answers.push_back({a.kind == sim::TeacherAnswer::Kind::kSound
                           ? attention::Question::Kind::kSound
                           : attention::Question::Kind::kShape,
                       a.f0_hz, a.corners, a.name, shape});
  }
  return answers;
}

/// The loop's settings for a scenario and the command line's ablations (the same for every
/// backend).
attention::LoopParameters loopParameters(const sim::Scenario& scenario,
                                         const robot::ReportFrame& report, const RunOptions& o) {
  attention::LoopParameters lp;
  lp.frame_period_s = 1.0 / scenario.frame_rate_hz;
  lp.audio_block_s = scenario.audio_block_s;
  lp.report_frame = report;
  lp.audition.speed_of_sound = scenario.robot.acoustics.speed_of_sound;
  lp.audition.head = scenario.robot.acoustics.head == sim::HeadModel::kSphere
                         ? audio::HeadGeometry::kSphere
                         : audio::HeadGeometry::kNone;
  lp.audio = !o.no_audio;
  lp.vision = !o.no_vision;
  lp.vision_events.every_frame = o.every_frame || scenario.every_frame;
  lp.audition.noise_cancellation = !o.no_cancellation;
  return lp;
}

void warnIfImagesTooSmall(const sim::Scenario& scenario) {
  const auto& r = scenario.robot;
  if (r.image_width >= kSmallestReliableWidth && r.image_height >= kSmallestReliableHeight) return;
  spdlog::warn(
      "{}: the perception may not hold at {}x{}: below {}x{} the flute/violin scenario loses "
      "its foci (docs/rendering.md, \"Image size\")",
      scenario.file.string(), r.image_width, r.image_height, kSmallestReliableWidth,
      kSmallestReliableHeight);
}

void checkFrameRate(double hz) {
  if (!(hz >= robot::kMinFrameRateHz && hz <= robot::kMaxFrameRateHz)) {
    char rate[32];
    std::snprintf(rate, sizeof(rate), "%g", hz);
    throw Error("--frame-rate " + std::string(rate) + ": expected 0.5 to 60 Hz");
  }
}

void applyRunOptions(sim::Scenario& scenario, const RunOptions& o) {
  if (o.seed) {
    scenario.seed = *o.seed;
    scenario.robot.acoustics.seed = *o.seed;
  }
  if (!o.size.empty()) {
    const auto [w, h] = parseSize("--size", o.size);
    if (w < robot::kMinCameraSide || h < robot::kMinCameraSide || w > robot::kMaxCameraSide ||
        h > robot::kMaxCameraSide)
      throw Error("--size '" + o.size + "': expected WIDTHxHEIGHT, " +
                  std::to_string(robot::kMinCameraSide) + " to " +
                  std::to_string(robot::kMaxCameraSide) + " each, e.g. 320x240");
    scenario.robot.image_width = w;
    scenario.robot.image_height = h;
  }
  if (o.frame_rate != 0.0) {
    checkFrameRate(o.frame_rate);
    scenario.frame_rate_hz = o.frame_rate;
  }
  if (!o.until_key.empty()) {  // the timeline ends at that key; so do the expected foci
    // The keys of one action (a parallel's in its branches), in the file's order.
    const auto keysIn = [](const sim::ScenarioAction& a) {
      std::vector<std::pair<std::string, int>> out;
      const auto collect = [&out](const sim::ScenarioAction& x, const auto& self) -> void {
        if (x.kind == sim::ScenarioAction::Kind::kKey) out.emplace_back(x.key, x.line);
        for (const auto& b : x.branches)
          for (const auto& y : b) self(y, self);
      };
      collect(a, collect);
      return out;
    };
    std::size_t keys = 0;
    bool found = false;
    for (std::size_t i = 0; i < scenario.timeline.size() && !found; ++i) {
      const auto& a = scenario.timeline[i];
      for (const auto& [label, line] : keysIn(a)) {
        if (a.kind != sim::ScenarioAction::Kind::kKey && label == o.until_key)
          throw Error("--until-key " + o.until_key + ": " + scenario.file.string() + ":" +
                      std::to_string(line) + ": the key is inside " + a.field +
                      "; expected a key of the top-level timeline");
      }
      keys += keysIn(a).size();
      if (a.kind == sim::ScenarioAction::Kind::kKey && a.key == o.until_key) {
        scenario.timeline.resize(i + 1);
        found = true;
      }
    }
    if (!found)
      throw Error("--until-key " + o.until_key + ": " + scenario.file.string() +
                  " has no key of that label in its timeline");
    if (scenario.expect.focus_sequence.size() > keys) scenario.expect.focus_sequence.resize(keys);
    // The number of focus changes is the whole timeline's: a part of it has its own.
    scenario.expect.focus_changes.reset();
  }
}

nlohmann::json runScenario(const RunOptions& o) {
  std::vector<sim::ScenarioOverride> overrides;
  for (const auto& spec : o.set) overrides.push_back(sim::ScenarioOverride::parse(spec));
  auto scenario = sim::Scenario::load(o.scenario, overrides);
  applyRunOptions(scenario, o);
  if (o.backend == "replay") return runReplay(o, scenario);
  if (o.backend == "hw") return runHardware(o, scenario);
  if (o.backend != "sim") throw Error("--backend " + o.backend + ": expected sim, hw or replay");
  return runSimulated(o, scenario);
}

nlohmann::json runSimulated(const RunOptions& o, const sim::Scenario& scenario) {
  // Everything goes to a staging directory beside the output; it replaces DIR when complete.
  // So does a recorded session. SIGINT and SIGTERM stop the loop and remove both.
  RunOutputs outputs(o);
  warnIfImagesTooSmall(scenario);
  // The live view's window first: without a display the run stops before it begins.
  std::optional<LiveView> window;
  if (o.view || o.view_hold) window.emplace("avsa run: " + scenario.name);
  const fs::path& staging = outputs.dir();
  const StagedDirectory* staged_session = outputs.session();
  {
    auto cfg = scenario.robot;
    cfg.sounds = sim::ScenarioPlayer::sounds(scenario);
    std::optional<sim::SimRobot> robot_holder;
    {
      const sim::SceneModel scene(scenario);  // a generated copy lives only while it loads
      robot_holder.emplace(scene.path(), cfg);
    }
    sim::SimRobot& robot = *robot_holder;
    sim::ScenarioPlayer player(scenario, robot);
    RecorderOptions ro;
    ro.video = !o.no_video;
    RunRecorder rec(scenario, player, robot, staging, ro);

    const auto lp = loopParameters(scenario, robot.world().reportFrame(), o);
    // --record: the loop talks to the robot through a recorder (the scenario still drives the
    // simulation itself); the key times go beside it for a replay.
    std::optional<robot::RecordingRobot> recording;
    std::optional<std::ofstream> recorded_keys;
    if (staged_session) {
      recording.emplace(robot, staged_session->path(), robot.world().reportFrame().originWorld(),
                        "sim");
      recorded_keys.emplace(staged_session->path() / "keys.jsonl");
    }
    robot::RobotIO& io = recording ? static_cast<robot::RobotIO&>(*recording) : robot;
    LoopViewTracker tracker;
    std::optional<ViewComposer> view;
    std::vector<attention::LoopObserver*> watching = {&rec, &tracker};
    if (window) {
      view.emplace(scenario, player, robot, [&window](const cv::Mat& f) { window->show(f); });
      watching.push_back(&*view);
    }
    ObserverFanOut observers(watching);
    Cognition cognition(
        scenario, io, lp, &observers,
        [&rec](const attention::Question& q, const std::optional<std::string>& a) {
          rec.onQuestion(q, a);
        },
        staging / "knowledge.yaml");
    auto& att = cognition.attention();
    auto& loop = cognition.loop();
    const auto start = std::chrono::steady_clock::now();
    const auto wall = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    // How far the simulation is, of the most the timeline can take (on a terminal every 0.5 s,
    // in a log every 10 s).
    ProgressLine progress("avsa run", "s simulated");
    progress.setTotalIsBound(true);
    constexpr double kMaxSimS = 3600.0;
    while (true) {
      player.update(&tracker.view());
      while (const auto k = player.takeKey()) {
        rec.onKey(*k, robot.now(), att.map());
        if (recorded_keys)
          *recorded_keys << nlohmann::json({{"key", *k}, {"t", robot.now()}}).dump() << '\n';
      }
      if (player.finished()) break;
      checkInterrupt();
      if (robot.now() > kMaxSimS)
        throw Error(scenario.file.string() +
                    ": the timeline did not end within an hour of simulated time");
      loop.tick();
      if (progress.due())
        progress.update(robot.now(), player.latestEndS(),
                        "events " + std::to_string(loop.visionEvents() + loop.audioEvents()));
    }
    loop.finish();
    if (recording) recording->close();
    if (recorded_keys) recorded_keys->close();
    progress.set(robot.now(), robot.now(),
                 "events " + std::to_string(loop.visionEvents() + loop.audioEvents()));
    progress.finish();
    const auto summary = rec.finish(loop, wall());
    att.knowledge().save(staging / "knowledge.yaml");
    if (view && !view->last().empty()) writePngAtomically(staging / "view.png", view->last());
    outputs.publish();
    spdlog::info("{}: simulated {:.1f} s in {:.1f} s (real-time factor {:.2f})", scenario.name,
                 summary["sim_time_s"].get<double>(), summary["wall_time_s"].get<double>(),
                 summary["real_time_factor"].get<double>());
    spdlog::info("focus sequence: {}", summary["focus_sequence"].dump());
    for (const auto& c : summary["checks"]) {
      const bool evaluated = c.value("evaluated", true);
      spdlog::info("{} {}: {}", !evaluated ? "-" : (c["passed"].get<bool>() ? "passed" : "FAILED"),
                   c["name"].get<std::string>(), c["detail"].get<std::string>());
    }
    for (const auto& k : summary["keys"]) {
      if (k["margin"].is_null() || k["margin"].get<double>() >= kKnifeEdge) continue;
      spdlog::warn(
          "key {}: the focus ({}) was decided by {:.3f} of attention value, less than {}: a "
          "knife-edge outcome (another frame rate or seed may give another; expect.min_margin "
          "can require more)",
          k["key"].get<std::string>(), k["focus"].get<std::string>(), k["margin"].get<double>(),
          kKnifeEdge);
    }
    spdlog::info("report: {}", (fs::absolute(o.out) / "report.html").string());
    if (window && o.view_hold) {
      // The run is complete and published; the window stays until it is closed, a key is
      // pressed in it, or SIGINT/SIGTERM come (which then end the command with the run's status).
      std::fprintf(stderr,
                   "avsa run: holding the view; press a key in it or close it (or Ctrl-C) to "
                   "end\n");
      std::fflush(stderr);
      window->hold([] { return pendingInterrupt() != 0; });
    }
    return summary;
  }
}

}  // namespace avsa::experiment
