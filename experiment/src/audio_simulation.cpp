// `avsa audio-sim`: the four microphones of a scene (docs/acoustics.md).
#include "avsa/experiment/audio_simulation.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/progress.hpp"
#include "avsa/experiment/parse.hpp"
#include "avsa/experiment/staged_output.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/robot/wav.hpp"
#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::experiment {
namespace {

/// BODY:KIND[@LEVEL][/START-STOP], KIND = flute | violin | white | pink | tone=F0 | wav=PATH |
/// midi=PATH | say=TEXT.
sim::SoundSource parseSource(const std::string& spec, int index) {
  const auto bad = [&](const std::string& why) {
    return Error("--source '" + spec + "': " + why +
                 " (expected BODY:KIND[@DB_SPL][/START-STOP], KIND one of flute, violin, white, "
                 "pink, tone=F0, wav=FILE, midi=FILE, say=TEXT; e.g. violin:violin@80/1-4)");
  };
  const auto colon = spec.find(':');
  if (colon == std::string::npos || colon == 0) throw bad("no BODY:");
  sim::SoundSource s;
  s.body = spec.substr(0, colon);
  std::string rest = spec.substr(colon + 1);
  // A file name or a text may hold '/' and '@': after one of those, a suffix is a time range
  // or a level only where it reads as one (elsewhere a malformed one is an error).
  const bool free_text = rest.compare(0, 4, "wav=") == 0 || rest.compare(0, 5, "midi=") == 0 ||
                         rest.compare(0, 4, "say=") == 0;
  if (const auto slash = rest.rfind('/'); slash != std::string::npos) {
    const std::string range = rest.substr(slash + 1);
    const auto dash = range.find('-');
    const auto a = dash == std::string::npos
                       ? std::nullopt
                       : parseNumber<double>(std::string_view(range).substr(0, dash));
    const auto b = dash == std::string::npos
                       ? std::nullopt
                       : parseNumber<double>(std::string_view(range).substr(dash + 1));
    if (a && b && *b >= *a) {
      s.start_s = *a;
      s.stop_s = *b;
      rest = rest.substr(0, slash);
    } else if (!free_text) {
      throw bad("START-STOP must be two times in seconds, START <= STOP");
    }
  }
  if (const auto at = rest.rfind('@'); at != std::string::npos) {
    const auto level = parseNumber<double>(std::string_view(rest).substr(at + 1));
    if (level) {
      s.level_db_spl = *level;
      rest = rest.substr(0, at);
    } else if (!free_text) {
      throw bad("@DB_SPL must be a number");
    }
  }
  if (rest == "flute") {
    s.signal = sim::HarmonicTone::flute();
  } else if (rest == "violin") {
    s.signal = sim::HarmonicTone::violin();
  } else if (rest == "white" || rest == "pink") {
    s.signal = sim::NoiseSignal{rest == "pink" ? sim::NoiseSignal::Color::kPink
                                               : sim::NoiseSignal::Color::kWhite};
  } else if (rest.compare(0, 5, "tone=") == 0) {
    const auto f0 = parseNumber<double>(std::string_view(rest).substr(5));
    if (!f0) throw bad("tone=F0 needs a frequency in Hz");
    s.signal = sim::HarmonicTone{*f0, {1.0}, 0.0, 5.0};
  } else if (rest.compare(0, 4, "wav=") == 0) {
    s.signal = sim::WavSignal{rest.substr(4), true};
  } else if (rest.compare(0, 5, "midi=") == 0) {
    sim::InstrumentSignal midi;
    midi.midi = rest.substr(5);
    s.signal = midi;
  } else if (rest.compare(0, 4, "say=") == 0) {
    sim::SpeechSignal speech;
    speech.text = rest.substr(4);
    s.signal = speech;
  } else {
    throw bad("unknown KIND '" + rest + "'");
  }
  s.name = s.body + "#" + std::to_string(index);
  return s;
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

void simulateAudio(const AudioSimulationOptions& o) {
  if (!(o.seconds > 0.0 && o.seconds <= 3600.0)) throw Error("--seconds: expected 0 < N <= 3600");
  sim::World world(o.scene);
  sim::AcousticConfig cfg;
  cfg.seed = o.seed;
  if (o.head == "none") {
    cfg.head = sim::HeadModel::kNone;
  } else if (o.head != "sphere") {
    throw Error("--head '" + o.head + "': expected none or sphere");
  }
  if (!o.room_file.empty()) {
    if (o.room_order > 0 || o.late_tail || o.air)
      throw Error("--room-file " + o.room_file +
                  ": expected no --room, --late-tail or --air beside it (the file gives the "
                  "order, the tail and the air)");
    cfg.room = sim::loadRoomFile(o.room_file);
  } else {
    cfg.room.enabled = o.room_order > 0;
    cfg.room.max_order = o.room_order;
    if ((o.late_tail || o.air) && o.room_order == 0)
      throw Error("--late-tail and --air need a room: expected --room N with N >= 1");
    cfg.room.late_tail = o.late_tail;
    cfg.room.air.enabled = o.air;
  }
  cfg.motors.enabled = !o.no_motor_noise;
  cfg.self_noise_dbfs = o.self_noise_dbfs;
  std::vector<sim::SoundSource> sources;
  for (std::size_t i = 0; i < o.sources.size(); ++i)
    sources.push_back(parseSource(o.sources[i], static_cast<int>(i)));
  if (!o.joints.empty() && !(o.joints_at >= 0.0 && o.joints_at < o.seconds))
    throw Error("--joints-at " + std::to_string(o.joints_at) +
                ": expected a time from 0 to less than --seconds (" + std::to_string(o.seconds) +
                ")");
  std::vector<std::pair<robot::Joint, double>> targets;
  for (const auto& spec : o.joints) {
    const auto [name, deg] = parseNamedNumber("--joint", spec, "body_yaw=30");
    const auto joint = robot::jointFromName(name);
    if (!joint) throw Error("--joint '" + spec + "': no joint named '" + name + "'");
    targets.emplace_back(*joint, robot::degToRad(deg));
  }
  sim::AcousticPropagator prop(world, cfg, sources);

  nlohmann::json info = {
      {"scene", o.scene},
      {"seconds", o.seconds},
      {"seed", o.seed},
      {"sample_rate", robot::AudioBlock::kSampleRate},
      {"channels", {"external_left", "external_right", "internal_left", "internal_right"}},
      {"head_model", o.head},
      {"room_order", cfg.room.enabled ? cfg.room.max_order : 0},
      {"room_late_tail", cfg.room.enabled && cfg.room.late_tail},
      {"room_air_absorption", cfg.room.enabled && cfg.room.air.enabled},
      {"speed_of_sound_m_s", cfg.speed_of_sound},
      {"full_scale_db_spl", cfg.full_scale_db_spl},
      {"cover_tl_db", cfg.cover_tl_db},
      {"cover_tl_corner_hz", cfg.cover_tl_corner_hz}};
  const auto& report = world.reportFrame();
  for (const char* site : {"mic_ext_left", "mic_ext_right", "mic_int_left", "mic_int_right"}) {
    const Eigen::Vector3d p = world.sitePose(site).translation();
    info["microphones"][site] = {{"world_m", vec(p)}, {"report_cm", vec(report.fromWorldCm(p))}};
  }
  for (const auto& s : sources) {
    const Eigen::Vector3d p = world.bodyPose(s.body).translation();
    info["sources"].push_back(
        {{"name", s.name},
         {"body", s.body},
         {"level_db_spl_at_1m", s.level_db_spl},
         {"start_s", s.start_s},
         {"stop_s", std::isfinite(s.stop_s) ? nlohmann::json(s.stop_s) : nlohmann::json(nullptr)},
         {"world_m", vec(p)},
         {"report_cm", vec(report.fromWorldCm(p))}});
  }

  // Streamed: the samples go to a staging file beside --out every 0.1 s of simulated time, so
  // memory does not grow with --seconds; a failure or a signal leaves --out as it was.
  const InterruptScope interrupts;
  ProgressLine progress("avsa audio-sim", "s simulated", o.progress ? stderr : nullptr);
  robot::AudioWavWriter wav(o.out);
  const auto total = std::llround(o.seconds * robot::AudioBlock::kSampleRate);
  std::int64_t rendered = 0;
  bool clipped = false;
  const auto renderTo = [&](std::int64_t upto) {
    if (upto <= rendered) return;
    const auto block = prop.render(static_cast<std::size_t>(upto - rendered));
    clipped = clipped || block.clipped;
    wav.write(block);
    rendered = upto;
  };
  prop.capture(world);
  const double dt = world.timestep();
  const auto steps = std::llround(o.seconds / dt);
  int hit_count = 0;
  bool commanded = false;
  std::string motor_log;  // JSONL: the robot's motor activity every 10 ms, for `avsa audio`
  for (long long i = 1; i <= steps; ++i) {
    if ((i - 1) % 10 == 0) {
      motor_log +=
          nlohmann::json({{"t", world.time()}, {"moving", world.isMoving()}}).dump() + "\n";
    }
    // Once, in the step that reaches --joints-at (0: the first step).
    if (!commanded && !targets.empty() && world.time() + dt >= o.joints_at) {
      for (const auto& [joint, rad] : targets) world.setJointTarget(joint, rad);
      commanded = true;
    }
    world.step(dt);
    const auto hits = world.takeStopperHits();
    hit_count += static_cast<int>(hits.size());
    prop.capture(world, hits);
    if (i % 100 == 0) {
      renderTo(std::min(total, std::llround(world.time() * robot::AudioBlock::kSampleRate)));
      checkInterrupt();
      progress.update(world.time(), o.seconds);
    }
  }
  renderTo(total);
  progress.set(o.seconds, o.seconds);
  progress.finish();
  if (cfg.room.enabled) {
    nlohmann::json absorption = nlohmann::json::array();
    for (const auto& bands : cfg.room.absorption)
      absorption.push_back(std::vector<double>(bands.begin(), bands.end()));
    info["room"] = {
        {"world_min_m", vec(cfg.room.min_corner)},
        {"world_max_m", vec(cfg.room.max_corner)},
        {"max_order", cfg.room.max_order},
        {"late_tail", cfg.room.late_tail},
        {"absorption_surfaces", {"x_min", "x_max", "y_min", "y_max", "floor", "ceiling"}},
        {"absorption_bands_hz", sim::kOctaveBandsHz},
        {"absorption", absorption}};
    if (cfg.room.air.enabled)
      info["room"]["air"] = {{"temperature_c", cfg.room.air.temperature_c},
                             {"humidity_percent", cfg.room.air.humidity_percent},
                             {"pressure_kpa", cfg.room.air.pressure_kpa}};
    if (!o.room_file.empty()) info["room"]["file"] = o.room_file;
  }
  info["clipped_samples"] = prop.clippedSamples();
  info["stopper_hits"] = hit_count;
  std::filesystem::path sidecar = o.out;
  sidecar.replace_extension(".json");
  std::filesystem::path motors = o.out;
  motors.replace_extension(".motors.jsonl");
  info["motor_log"] = motors.filename().string();
  AtomicFileSet outputs;  // the sidecars are staged before the recording is put in place
  outputs.add(sidecar, info.dump(2) + "\n");
  outputs.add(motors, motor_log);
  wav.commit();
  outputs.commit();
  if (clipped)
    spdlog::warn("{} samples clipped at +-1 (lower the source levels)", prop.clippedSamples());
  spdlog::info("wrote {} ({} s, 4 channels, 48 kHz float), {} and {}", o.out, o.seconds,
               sidecar.string(), motors.string());
}

}  // namespace avsa::experiment
