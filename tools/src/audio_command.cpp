// avsa audio FILE.wav [--motor-log JOINTS.jsonl] [--json OUT.json] [--plots DIR]
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "audio_analysis.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"
#include "avsa/robot/wav.hpp"
#include "commands.hpp"
#include "png_encode.hpp"

namespace avsa::tools {
namespace {

/// Motor activity from a JSONL log: one object per line with "t" (s) and "moving" (bool);
/// the state holds until the next line.
std::vector<std::pair<double, bool>> readMotorLog(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(path + ": expected a motor log (JSON lines), not a directory");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the motor log");
  std::vector<std::pair<double, bool>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw Error(path + ":" + std::to_string(n) + ": not JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("t") || !j["t"].is_number() || !j.contains("moving") ||
        !j["moving"].is_boolean()) {
      throw Error(path + ":" + std::to_string(n) +
                  ": expected {\"t\": seconds, \"moving\": true|false}");
    }
    const double t = j["t"].get<double>();
    if (!out.empty() && !(t >= out.back().first))
      throw Error(path + ":" + std::to_string(n) + ": t " + std::to_string(t) +
                  " is before the previous line's; expected times in order");
    out.emplace_back(t, j["moving"].get<bool>());
  }
  return out;
}

cv::Scalar trackColour(int id) {
  static const cv::Scalar palette[] = {
      {230, 60, 40}, {40, 120, 230}, {40, 170, 60}, {200, 60, 200}, {230, 160, 0}};
  return palette[static_cast<std::size_t>(id) % 5];
}

/// Spectrogram (external pair, 0..4 kHz, 60 dB range) with the pitches' harmonics over it (Fig.
/// 11e).
cv::Mat spectrogram(const std::vector<audio::AnalysisFrame>& frames,
                    const std::vector<audio::PitchTrack>& tracks, double bin_hz) {
  const int bins = static_cast<int>(4000.0 / bin_hz);
  const int scale = 3;
  const int w = std::max(1, static_cast<int>(frames.size()));
  cv::Mat grey(bins, w, CV_8U, cv::Scalar(255));
  float top = -200.0f;
  for (const auto& f : frames) {
    for (int k = 0; k < bins; ++k) top = std::max(top, f.power_db[static_cast<std::size_t>(k)]);
  }
  for (int x = 0; x < static_cast<int>(frames.size()); ++x) {
    for (int k = 0; k < bins; ++k) {
      const double v = (frames[static_cast<std::size_t>(x)].power_db[static_cast<std::size_t>(k)] -
                        (top - 60.0)) /
                       60.0;
      grey.at<unsigned char>(bins - 1 - k, x) =
          cv::saturate_cast<unsigned char>(255.0 * (1.0 - std::clamp(v, 0.0, 1.0)));
    }
  }
  cv::Mat big;
  cv::resize(grey, big, cv::Size(w * 2, bins * scale), 0, 0, cv::INTER_NEAREST);
  cv::Mat rgb;
  cv::cvtColor(big, rgb, cv::COLOR_GRAY2RGB);
  for (std::size_t x = 0; x < frames.size(); ++x) {
    for (const auto& p : frames[x].pitches) {
      int id = 0;
      for (const auto& t : tracks) {
        if (std::abs(t.f0_hz - p.f0_hz) < 0.03 * p.f0_hz && frames[x].t >= t.onset_s - 0.05 &&
            frames[x].t <= t.offset_s + 0.05)
          id = t.id;
      }
      for (const auto& h : p.harmonics) {
        const int y = bins * scale - 1 - static_cast<int>(h.f_hz / bin_hz * scale);
        if (y >= 0) cv::circle(rgb, {static_cast<int>(2 * x), y}, 1, trackColour(id), cv::FILLED);
      }
    }
  }
  return rgb;
}

/// Direction of each sound over time (Fig. 11f): H_alpha from -90 (top) to 90 degrees.
cv::Mat directionPlot(const std::vector<audio::PitchTrack>& tracks, double duration) {
  const int w = 720;
  const int h = 360;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int deg = -90; deg <= 90; deg += 30) {
    const int y = static_cast<int>((deg + 90) / 180.0 * (h - 1));
    cv::line(img, {0, y}, {w - 1, y},
             deg == 0 ? cv::Scalar(150, 150, 150) : cv::Scalar(220, 220, 220));
    cv::putText(img, std::to_string(deg), {2, std::max(10, y - 2)}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(90, 90, 90));
  }
  for (const auto& t : tracks) {
    for (const auto& [time, az] : t.direction_track) {
      const int x = static_cast<int>(time / std::max(duration, 1e-3) * (w - 1));
      const int y = static_cast<int>((std::clamp(az, -90.0, 90.0) + 90.0) / 180.0 * (h - 1));
      cv::circle(img, {x, y}, 2, trackColour(t.id), cv::FILLED);
    }
  }
  return img;
}

}  // namespace

WavAnalysis analyseWav(const WavAnalysisOptions& o) {
  // Streamed in 10 ms blocks: memory does not grow with the recording (only the frames for
  // the plots do, when asked for).
  robot::AudioWavStream wav(o.wav);
  const std::int64_t total = wav.frames();
  if (total == 0) throw Error(o.wav + ": no samples (a header only); expected a recording");
  audio::AuditionParameters p;
  if (o.head == "none") {
    p.head = audio::HeadGeometry::kNone;
  } else if (o.head != "sphere") {
    throw Error("--head '" + o.head + "': expected none or sphere");
  }
  if (!(o.mic_spacing >= 0.01 && o.mic_spacing <= 2.0))
    throw Error("--mic-spacing " + std::to_string(o.mic_spacing) + ": expected 0.01 to 2 m");
  p.mic_spacing = o.mic_spacing;
  p.noise_cancellation = !o.no_cancellation;
  p.spectrum = o.keep_frames;  // only the spectrogram plot reads it
  const auto log =
      o.motor_log.empty() ? std::vector<std::pair<double, bool>>{} : readMotorLog(o.motor_log);
  audio::Audition audition(p);
  WavAnalysis r;
  r.bin_hz = 48000.0 / p.fft_size;
  r.motor_log = !log.empty();
  // A channel that never changes is a dead microphone or cable: each channel's first sample,
  // and whether any later one differs from it.
  std::array<float, 4> first{};
  std::array<bool, 4> changes{};
  robot::AudioBlock chunk;
  constexpr std::int64_t kStep = 480;
  std::size_t log_at = 0;  // the motor log's entry in force (the log is in time order)
  bool moving = false;
  for (std::int64_t s = 0; s < total; s += kStep) {
    wav.read(s, std::min(kStep, total - s), chunk);
    for (std::size_t c = 0; c < 4; ++c) {
      const auto& x = chunk.channels[c];
      if (s == 0 && !x.empty()) first[c] = x[0];
      bool differs = false;  // a compare-and-or loop: it vectorises, as min and max do not
      for (float v : x) differs |= v != first[c];
      changes[c] = changes[c] || differs;
    }
    const double t = static_cast<double>(s) / 48000.0;
    while (log_at < log.size() && log[log_at].first <= t) moving = log[log_at++].second;
    auto f = audition.feed(chunk, moving);
    if (o.keep_frames)
      r.frames.insert(r.frames.end(), std::make_move_iterator(f.begin()),
                      std::make_move_iterator(f.end()));
  }
  // A channel that never changes is a dead microphone or cable: the analysis still runs, but
  // without both external channels there are no directions (and no sounds), and without the
  // internal ones no noise cancellation; say so instead of reporting silence.
  static constexpr std::array<const char*, 4> kNames = {"external left", "external right",
                                                        "internal left", "internal right"};
  for (std::size_t c = 0; c < 4; ++c) {
    if (!changes[c])
      r.warnings.push_back("channel " + std::to_string(c) + " (" + kNames[c] + ") is constant (" +
                           std::to_string(first[c]) +
                           ") over the whole recording: a dead microphone?");
  }
  audition.finish();
  r.events = audition.takeEvents();
  r.tracks = audition.tracks();
  r.duration_s = static_cast<double>(total) / 48000.0;
  r.cancellation_db = audition.cancellationDb();
  return r;
}

nlohmann::json wavAnalysisJson(const std::string& file, const WavAnalysis& a) {
  nlohmann::json j = {{"file", file},
                      {"duration_s", a.duration_s},
                      {"pitches", nlohmann::json::array()},
                      {"events", nlohmann::json::array()},
                      {"noise_cancellation_db", a.cancellation_db},
                      {"warnings", a.warnings}};
  for (const auto& t : a.tracks) {
    j["pitches"].push_back({{"id", t.id},
                            {"f0_hz", t.f0_hz},
                            {"broadband", t.broadband},
                            {"harmonics", t.harmonic_numbers},
                            {"onset_s", t.onset_s},
                            {"offset_s", t.offset_s},
                            {"h_alpha_deg", t.h_alpha_deg},
                            {"confidence", t.confidence}});
  }
  for (const auto& e : a.events) {
    j["events"].push_back({{"type", e.type == audio::AudioEvent::Type::kOnset ? "onset" : "offset"},
                           {"t", e.t},
                           {"sound", e.track},
                           {"f0_hz", e.f0_hz},
                           {"broadband", e.broadband},
                           {"h_alpha_deg", e.h_alpha_deg}});
  }
  return j;
}

namespace {

void run(WavAnalysisOptions o, const std::string& json, const std::string& plots) {
  o.keep_frames = !plots.empty();  // the spectrogram needs them; nothing else does
  const WavAnalysis a = analyseWav(o);
  const auto& frames = a.frames;
  const auto& tracks = a.tracks;
  for (const auto& w : a.warnings) spdlog::warn("{}: {}", o.wav, w);
  spdlog::info("{}: {:.2f} s, {} sounds", o.wav, a.duration_s, tracks.size());
  for (const auto& t : tracks) {
    if (t.broadband) {
      spdlog::info("  sound {}: no pitch (broadband), {:.3f}..{:.3f} s, H_alpha {:+.1f} deg", t.id,
                   t.onset_s, t.offset_s, t.h_alpha_deg);
      continue;
    }
    std::string hs;
    for (int n : t.harmonic_numbers) hs += (hs.empty() ? "" : ",") + std::to_string(n);
    spdlog::info(
        "  sound {}: f0 {:.1f} Hz (harmonics {}), {:.3f}..{:.3f} s, H_alpha {:+.1f} deg "
        "(confidence {:.2f})",
        t.id, t.f0_hz, hs, t.onset_s, t.offset_s, t.h_alpha_deg, t.confidence);
  }
  if (a.motor_log)
    spdlog::info("  noise cancellation: {:.1f} dB in motor-dominated subbands", a.cancellation_db);
  AtomicFileSet outputs;  // --json and --plots together or neither
  if (!json.empty()) outputs.add(json, wavAnalysisJson(o.wav, a).dump(2) + "\n");
  if (!plots.empty()) {
    std::filesystem::create_directories(plots);
    const auto sp = std::filesystem::path(plots) / "spectrogram.png";
    const auto dp = std::filesystem::path(plots) / "direction.png";
    outputs.add(sp, encodePng(sp, spectrogram(frames, tracks, a.bin_hz)));
    outputs.add(dp, encodePng(dp, directionPlot(tracks, a.duration_s)));
  }
  outputs.commit();
  if (!plots.empty()) spdlog::info("wrote spectrogram.png and direction.png to {}", plots);
}

}  // namespace

void addAudioCommand(CLI::App& app) {
  struct AudioCliOptions {
    WavAnalysisOptions analysis;
    std::string json;
    std::string plots;
  };
  auto cli = std::make_shared<AudioCliOptions>();
  WavAnalysisOptions* o = &cli->analysis;
  CLI::App* cmd = app.add_subcommand(
      "audio", "Analyse a four-channel 48 kHz recording: pitches, directions, events");
  cmd->add_option("FILE", o->wav,
                  "Four-channel 48 kHz WAV (ext left, ext right, int left, int right)")
      ->required();
  cmd->add_option("--motor-log", o->motor_log,
                  "JSONL of {\"t\": s, \"moving\": bool} (avsa audio-sim writes one)");
  cmd->add_option("--json", cli->json, "Write pitches and events as JSON");
  cmd->add_option("--plots", cli->plots,
                  "Write spectrogram.png (Fig. 11e) and direction.png (Fig. 11f) here");
  cmd->add_option("--head", o->head,
                  "Direction model: sphere (the robot's head) or none (free field, Eq. 18)")
      ->capture_default_str();
  cmd->add_option("--mic-spacing", o->mic_spacing, "External microphone spacing b, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 2.0));
  cmd->add_flag("--no-cancellation", o->no_cancellation, "Disable the adaptive motor-noise filter");
  cmd->callback([cli] { run(cli->analysis, cli->json, cli->plots); });
}

}  // namespace avsa::tools
