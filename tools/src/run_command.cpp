// avsa run SCENARIO --out DIR: the closed loop, headless, in simulation, with its report.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "avsa/attention/loop.hpp"
#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"
#include "avsa/robot/session.hpp"
#ifdef AVSA_HAVE_DRIVERS
#include "avsa/drivers/hardware_robot.hpp"
#endif
#include "avsa/sim/scenario.hpp"
#include "commands.hpp"
#include "parse.hpp"
#include "run_command.hpp"
#include "run_report.hpp"
#include "staged_output.hpp"

namespace avsa::tools {
namespace {

namespace fs = std::filesystem;

/// The scenario's teacher, with every question and answer logged.
class LoggingTeacher final : public attention::Teacher {
 public:
  LoggingTeacher(attention::Teacher& inner, RunRecorder& rec) : inner_(inner), rec_(rec) {}
  std::optional<std::string> ask(const attention::Question& q) override {
    const auto a = inner_.ask(q);
    rec_.log({{"type", "teacher"},
              {"t", q.t},
              {"question", q.text},
              {"answer", a ? nlohmann::json(*a) : nlohmann::json(nullptr)}});
    return a;
  }

 private:
  attention::Teacher& inner_;
  RunRecorder& rec_;
};

/// Stages the session that --record asks for (none without it).
void stageSession(const RunCliOptions& o, std::optional<StagedDirectory>& session) {
  if (o.record.empty()) return;
  if (fs::exists(o.record)) throw Error(o.record + ": exists (a session folder must be new)");
  session.emplace(o.record);
}

/// The run's directory and its recorded session, once everything is in them (the session gets
/// what it was recorded with first: the scenario and the backend config). Not after a signal.
void publishOutputs(const RunCliOptions& o, StagedDirectory& run,
                    std::optional<StagedDirectory>& session) {
  checkInterrupt();
  if (session) {
    for (const auto& [from, name] : o.record_inputs)
      fs::copy_file(from, session->path() / name, fs::copy_options::overwrite_existing);
    session->publish();
  }
  run.publish();
}

void progress(double sim, double wall, int events) {
  std::fprintf(stderr, "\r[avsa run] simulated %6.1f s  wall %6.1f s  events %d ", sim, wall,
               events);
  std::fflush(stderr);
}

}  // namespace

/// The teacher's answers of a scenario.
std::vector<attention::ScriptedTeacher::Answer> teacherAnswers(const sim::Scenario& scenario) {
  std::vector<attention::ScriptedTeacher::Answer> answers;
  for (const auto& a : scenario.teacher) {
    answers.push_back({a.kind == sim::TeacherAnswer::Kind::kSound
                           ? attention::Question::Kind::kSound
                           : attention::Question::Kind::kShape,
                       a.f0_hz, a.corners, a.name});
  }
  return answers;
}

/// The loop's settings for a scenario and the command line's ablations (the same for every
/// backend).
attention::LoopParameters loopParameters(const sim::Scenario& scenario,
                                         const robot::ReportFrame& report, const RunCliOptions& o) {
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
  lp.vision_events.every_frame = o.every_frame;
  lp.audition.noise_cancellation = !o.no_cancellation;
  return lp;
}

nlohmann::json runReplay(const RunCliOptions& o, const sim::Scenario& scenario);
nlohmann::json runHardware(const RunCliOptions& o, const sim::Scenario& scenario);

void applyRunOptions(sim::Scenario& scenario, const RunCliOptions& o) {
  if (o.seed) {
    scenario.seed = *o.seed;
    scenario.robot.acoustics.seed = *o.seed;
  }
  if (!o.size.empty()) {
    const auto [w, h] = parseSize("--size", o.size);
    if (w < 16 || h < 16 || w > 4096 || h > 4096)
      throw Error("--size '" + o.size + "': expected WIDTHxHEIGHT, 16 to 4096 each, e.g. 320x240");
    scenario.robot.image_width = w;
    scenario.robot.image_height = h;
  }
  if (o.frame_rate > 0.0) scenario.frame_rate_hz = o.frame_rate;
  if (!o.until_key.empty()) {  // the timeline ends at that key; so do the expected foci
    std::size_t keys = 0;
    bool found = false;
    for (std::size_t i = 0; i < scenario.timeline.size() && !found; ++i) {
      if (scenario.timeline[i].kind != sim::ScenarioAction::Kind::kKey) continue;
      ++keys;
      if (scenario.timeline[i].key == o.until_key) {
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

nlohmann::json runScenario(const RunCliOptions& o) {
  std::vector<sim::ScenarioOverride> overrides;
  for (const auto& spec : o.set) overrides.push_back(sim::ScenarioOverride::parse(spec));
  auto scenario = sim::Scenario::load(o.scenario, overrides);
  applyRunOptions(scenario, o);
  if (o.backend == "replay") return runReplay(o, scenario);
  if (o.backend == "hw") return runHardware(o, scenario);
  if (o.backend != "sim") throw Error("--backend " + o.backend + ": expected sim, hw or replay");
  return runSimulated(o, scenario);
}

nlohmann::json runSimulated(const RunCliOptions& o, const sim::Scenario& scenario) {
  // Everything goes to a staging directory beside the output; it replaces DIR when complete.
  // So does a recorded session. SIGINT and SIGTERM stop the loop and remove both.
  const InterruptScope interrupts;
  const fs::path out = fs::absolute(o.out);
  StagedDirectory staged(out);
  const fs::path& staging = staged.path();
  std::optional<StagedDirectory> staged_session;
  stageSession(o, staged_session);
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
    RunOptions ro;
    ro.video = !o.no_video;
    const bool terminal = ::isatty(2) != 0;
    RunRecorder rec(scenario, player, robot, staging, ro);

    attention::KnowledgeBase kb;
    if (!scenario.knowledge.empty()) kb = attention::KnowledgeBase::load(scenario.knowledge);
    attention::ScriptedTeacher scripted(teacherAnswers(scenario));
    LoggingTeacher teacher(scripted, rec);
    attention::GraphShapeRecognizer recognizer;
    attention::SelectiveAttention att(kb, teacher, recognizer, {}, staging / "knowledge.yaml");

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
    attention::AttentionLoop loop(io, att, attention::GazeController(), lp, &rec);
    const auto start = std::chrono::steady_clock::now();
    const auto wall = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    double next_progress = 0.0;
    constexpr double kMaxSimS = 3600.0;
    while (true) {
      player.update();
      if (const auto k = player.takeKey()) {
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
      if (terminal && wall() >= next_progress) {
        progress(robot.now(), wall(), loop.visionEvents() + loop.audioEvents());
        next_progress = wall() + 0.5;
      }
    }
    loop.finish();
    if (recording) recording->close();
    if (recorded_keys) recorded_keys->close();
    if (terminal) std::fprintf(stderr, "\n");
    const auto summary = rec.finish(loop, wall());
    att.knowledge().save(staging / "knowledge.yaml");
    publishOutputs(o, staged, staged_session);
    spdlog::info("{}: simulated {:.1f} s in {:.1f} s (real-time factor {:.2f})", scenario.name,
                 summary["sim_time_s"].get<double>(), summary["wall_time_s"].get<double>(),
                 summary["real_time_factor"].get<double>());
    spdlog::info("focus sequence: {}", summary["focus_sequence"].dump());
    for (const auto& c : summary["checks"]) {
      spdlog::info("{} {}: {}", c["passed"].get<bool>() ? "passed" : "FAILED",
                   c["name"].get<std::string>(), c["detail"].get<std::string>());
    }
    spdlog::info("report: {}", (out / "report.html").string());
    return summary;
  }
}

void addRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunCliOptions>();
  auto* cmd = app.add_subcommand(
      "run", "Run a scenario headless in simulation (the closed loop) and write its report");
  cmd->add_option("SCENARIO", o->scenario, "Scenario file (e.g. scenarios/flute_violin.yaml)")
      ->required();
  cmd->add_option("--out", o->out, "Output directory (replaced atomically when the run completes)")
      ->required();
  cmd->add_option("--seed", o->seed, "Override the scenario's seed");
  cmd->add_option("--set", o->set,
                  "Set a scenario field, PATH=VALUE (YAML), e.g. "
                  "objects.flute.position_cm=[-100,-39,183] or timeline.3.wait=2; repeatable")
      ->allow_extra_args(false);
  cmd->add_option("--size", o->size, "Override the camera image size, WIDTHxHEIGHT");
  cmd->add_option("--frame-rate", o->frame_rate, "Override the camera frame rate (Hz)")
      ->check(CLI::Range(0.5, 60.0));
  cmd->add_flag("--no-audio", o->no_audio, "Ablation: the robot is deaf");
  cmd->add_flag("--no-vision", o->no_vision, "Ablation: the robot is blind");
  cmd->add_flag("--no-cancellation", o->no_cancellation,
                "Ablation: no adaptive motor-noise cancellation");
  cmd->add_flag("--no-video", o->no_video, "Do not write run.mp4");
  cmd->add_option("--backend", o->backend,
                  "sim (the scenario in simulation), hw (the robot: --backend-config) or replay "
                  "(a recorded session: --session)")
      ->capture_default_str();
  cmd->add_option("--backend-config", o->backend_config,
                  "--backend hw: the devices (YAML, docs/hardware.md)");
  cmd->add_option("--session", o->session, "--backend replay: the recorded session folder");
  cmd->add_option("--seconds", o->seconds, "--backend hw: how long to run")->capture_default_str();
  cmd->add_option("--record", o->record,
                  "Also record the session the loop sees (frames, audio, joints, commands) here, "
                  "for --backend replay");
  cmd->add_option("--until-key", o->until_key,
                  "End the run at this key of the timeline (its expectations up to there)");
  cmd->add_flag("--every-frame", o->every_frame,
                "Process every camera frame (evaluation mode), not only vision events");
  cmd->callback([o] {
    const auto summary = runScenario(*o);
    if (!summary.value("passed", true)) throw CLI::RuntimeError(2);
  });
}

void addBenchCommand(CLI::App& app) {
  auto o = std::make_shared<RunCliOptions>();
  o->scenario = "scenarios/flute_violin.yaml";
  o->size = "320x240";
  o->frame_rate = 15.0;
  auto* cmd = app.add_subcommand(
      "bench",
      "Closed-loop real-time factor of a scenario with every frame processed, and the "
      "share of each stage");
  cmd->add_option("SCENARIO", o->scenario, "Scenario file")->capture_default_str();
  cmd->add_option("--size", o->size, "Camera image size")->capture_default_str();
  cmd->add_option("--frame-rate", o->frame_rate, "Camera frame rate (Hz)")
      ->check(CLI::Range(0.5, 60.0))
      ->capture_default_str();
  cmd->callback([o] {
    auto opt = *o;
    opt.every_frame = true;
    opt.no_video = true;
    const fs::path dir = fs::temp_directory_path() / ("avsa_bench_" + std::to_string(::getpid()));
    opt.out = dir.string();
    const auto s = runScenario(opt);
    std::error_code ec;
    fs::remove_all(dir, ec);
    std::printf(
        "closed loop, %s at %.0f Hz, every frame processed: simulated %.1f s in %.1f s, "
        "real-time factor %.2f\n",
        opt.size.c_str(), opt.frame_rate, s["sim_time_s"].get<double>(),
        s["wall_time_s"].get<double>(), s["real_time_factor"].get<double>());
    for (const auto& [stage, share] : s["time_share"].items())
      std::printf("  %-10s %5.1f %%\n", stage.c_str(), 100.0 * share.get<double>());
  });
}

/// The loop on a robot other than the simulator (a replay or the hardware): no scenario
/// timeline and no ground truth; events.jsonl and summary.json (the focus at the recorded key
/// times of a replay, or at the end).
nlohmann::json runOnRobot(robot::RobotIO& io, const sim::Scenario& scenario,
                          const robot::ReportFrame& report, const RunCliOptions& o,
                          const std::vector<std::pair<std::string, double>>& keys,
                          const std::function<bool()>& done) {
  const InterruptScope interrupts;
  const fs::path out = fs::absolute(o.out);
  StagedDirectory staged(out);
  const fs::path& staging = staged.path();
  std::optional<StagedDirectory> staged_session;
  stageSession(o, staged_session);
  {
    std::ofstream events(staging / "events.jsonl");
    struct Log final : attention::LoopObserver {
      std::ofstream& f;
      explicit Log(std::ofstream& s) : f(s) {}
      void onAudioEvent(const audio::AudioEvent& e,
                        const attention::AuditoryObservation& a) override {
        f << nlohmann::json({{"type", "audio_event"},
                             {"t", e.t},
                             {"kind", a.onset ? "onset" : "offset"},
                             {"f0_hz", e.f0_hz},
                             {"broadband", e.broadband},
                             {"azimuth_deg", a.azimuth_deg}})
                 .dump()
          << '\n';
      }
      void onDecision(const attention::Decision& d, const attention::AttentionMap&) override {
        nlohmann::json line = d.log;
        line["type"] = "attention";
        f << line.dump() << '\n';
      }
    } log(events);
    attention::KnowledgeBase kb;
    if (!scenario.knowledge.empty()) kb = attention::KnowledgeBase::load(scenario.knowledge);
    attention::ScriptedTeacher teacher(teacherAnswers(scenario));
    attention::GraphShapeRecognizer recognizer;
    attention::SelectiveAttention att(kb, teacher, recognizer);
    const auto lp = loopParameters(scenario, report, o);
    std::optional<robot::RecordingRobot> recording;
    if (staged_session)
      recording.emplace(io, staged_session->path(), report.originWorld(), o.backend);
    robot::RobotIO& loop_io = recording ? static_cast<robot::RobotIO&>(*recording) : io;
    attention::AttentionLoop loop(loop_io, att, attention::GazeController(), lp, &log);
    nlohmann::json focus = nlohmann::json::array();
    std::size_t next_key = 0;
    const auto start = std::chrono::steady_clock::now();
    const auto focusName = [&] {
      const auto& m = att.map();
      return m.focus_key ? m.byKey(*m.focus_key)->name : std::string();
    };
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
    events.close();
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
    publishOutputs(o, staged, staged_session);
    spdlog::info("{} backend: {:.1f} s in {:.1f} s; focus sequence {}, final focus '{}'", o.backend,
                 io.now(), wall, focus.dump(), focusName());
    return summary;
  }
}

nlohmann::json runReplay(const RunCliOptions& o, const sim::Scenario& scenario) {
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

nlohmann::json runHardware(const RunCliOptions& o, const sim::Scenario& scenario) {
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

void addRecordCommand(CLI::App& app) {
  auto o = std::make_shared<RunCliOptions>();
  auto* cmd = app.add_subcommand(
      "record",
      "Record a session (frames, audio, joint states, commands) while the loop runs, "
      "for --backend replay");
  cmd->add_option("SCENARIO", o->scenario, "Scenario file (its knowledge, teacher, settings)")
      ->required();
  cmd->add_option("--out", o->record, "Session folder to write (must not exist)")->required();
  cmd->add_option("--backend", o->backend, "sim or hw")->capture_default_str();
  cmd->add_option("--backend-config", o->backend_config, "--backend hw: the devices (YAML)");
  cmd->add_option("--seconds", o->seconds, "--backend hw: how long to record")
      ->capture_default_str();
  cmd->add_flag("--no-video", o->no_video, "Do not write the run's run.mp4");
  cmd->callback([o] {
    if (o->backend != "sim" && o->backend != "hw")
      throw Error("avsa record --backend " + o->backend + ": expected sim or hw");
    if (fs::exists(o->record)) throw Error(o->record + ": exists (a session folder must be new)");
    auto opt = *o;
    opt.out = (fs::path(o->record).string() + ".run");  // the run's own report beside it
    // What the session was recorded with goes inside it: the scenario and the backend config.
    opt.record_inputs.emplace_back(o->scenario, "scenario.yaml");
    if (!o->backend_config.empty())
      opt.record_inputs.emplace_back(o->backend_config, "backend_config.yaml");
    (void)runScenario(opt);
    spdlog::info(
        "session recorded in {} (replay: avsa run {} --backend replay --session {} --out DIR)",
        o->record, o->scenario, o->record);
  });
}

}  // namespace avsa::tools
