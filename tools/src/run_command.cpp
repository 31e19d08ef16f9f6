// avsa run SCENARIO --out DIR; avsa bench [SCENARIO]; avsa record SCENARIO --out SESSION
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "avsa/common/error.hpp"
#include "avsa/experiment/run.hpp"
#include "avsa/robot/types.hpp"
#include "commands.hpp"

namespace avsa::tools {

namespace fs = std::filesystem;

void addRunCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::RunOptions>();
  auto* cmd = app.add_subcommand(
      "run", "Run a scenario headless in simulation (the closed loop) and write its report");
  cmd->add_option("SCENARIO", o->scenario, "Scenario file (e.g. scenarios/flute_violin.yaml)")
      ->required();
  cmd->add_option("--out", o->out, "Output directory (replaced atomically when the run completes)")
      ->required();
  cmd->add_option("--seed", o->seed, "Override the scenario's seed")->check(seedCheck());
  cmd->add_option("--set", o->set,
                  "Set a scenario field, PATH=VALUE (YAML), e.g. "
                  "objects.flute.position_cm=[-100,-39,183] or timeline.3.wait=2; repeatable")
      ->allow_extra_args(false);
  cmd->add_option("--size", o->size,
                  "Override the camera image size, WIDTHxHEIGHT (32 to 4096 each; the perception "
                  "holds from 176x132, docs/rendering.md)");
  cmd->add_option("--frame-rate", o->frame_rate, "Override the camera frame rate (Hz)")
      ->check(CLI::Range(robot::kMinFrameRateHz, robot::kMaxFrameRateHz));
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
  cmd->add_flag("--view", o->view,
                "Show the live view in a window as the loop runs (both cameras and the objects, "
                "the map, the focus, the spectrogram and sound directions); needs an X display; "
                "writes DIR/view.png");
  cmd->add_flag("--view-hold", o->view_hold,
                "With the live view: keep its window open after the run until a key is pressed "
                "in it, it is closed, or Ctrl-C");
  cmd->callback([o] {
    if ((o->view || o->view_hold) && o->backend != "sim")
      throw Error("--view: the live view shows a simulated run (expected --backend sim)");
    const auto summary = experiment::runScenario(*o);
    if (!summary.value("passed", true)) throw CLI::RuntimeError(2);
  });
}

void addBenchCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::RunOptions>();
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
      ->check(CLI::Range(robot::kMinFrameRateHz, robot::kMaxFrameRateHz))
      ->capture_default_str();
  cmd->callback([o] {
    auto opt = *o;
    opt.every_frame = true;
    opt.no_video = true;
    const fs::path dir = fs::temp_directory_path() / ("avsa_bench_" + std::to_string(::getpid()));
    opt.out = dir.string();
    const auto s = experiment::runScenario(opt);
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

void addRecordCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::RunOptions>();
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
    (void)experiment::runScenario(opt);
    spdlog::info(
        "session recorded in {} (replay: avsa run {} --backend replay --session {} --out DIR)",
        o->record, o->scenario, o->record);
  });
}

}  // namespace avsa::tools
