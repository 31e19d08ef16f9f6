// `avsa audio`: a four-channel recording through the audition (Sect. 7), its JSON and plots.
#include "avsa/experiment/wav_analysis.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "avsa/audio/audition.hpp"
#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/interrupt.hpp"
#include "avsa/common/progress.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/experiment/png.hpp"
#include "avsa/robot/wav.hpp"

namespace avsa::experiment {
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
  const InterruptScope interrupts;
  ProgressLine progress("avsa audio", "s of audio", o.progress ? stderr : nullptr);
  for (std::int64_t s = 0; s < total; s += kStep) {
    if (s % (100 * kStep) == 0) {  // every second of the recording
      checkInterrupt("the analysis of " + o.wav);
      progress.update(static_cast<double>(s) / 48000.0, static_cast<double>(total) / 48000.0);
    }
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
  progress.set(static_cast<double>(total) / 48000.0, static_cast<double>(total) / 48000.0);
  progress.finish();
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

void writeWavAnalysis(const WavAnalysis& a, const std::string& file, const std::string& json,
                      const std::string& plots) {
  AtomicFileSet outputs;  // --json and --plots together or neither
  if (!json.empty()) outputs.add(json, wavAnalysisJson(file, a).dump(2) + "\n");
  if (!plots.empty()) {
    SpectrogramColumns spectrogram(a.bin_hz);
    std::vector<PitchMark> pitches;
    for (const auto& f : a.frames) {
      spectrogram.add(f.t, f.power_db);
      for (const auto& p : f.pitches) {
        int id = 0;  // the sound this frame's pitch belongs to, for its colour
        for (const auto& t : a.tracks) {
          if (std::abs(t.f0_hz - p.f0_hz) < 0.03 * p.f0_hz && f.t >= t.onset_s - 0.05 &&
              f.t <= t.offset_s + 0.05)
            id = t.id;
        }
        for (const auto& h : p.harmonics) pitches.push_back({f.t, h.f_hz, id});
      }
    }
    std::vector<DirectionMark> directions;
    for (const auto& t : a.tracks)
      for (const auto& [time, az] : t.direction_track) directions.push_back({time, az, t.id, 2});
    std::filesystem::create_directories(plots);
    const auto sp = std::filesystem::path(plots) / "spectrogram.png";
    const auto dp = std::filesystem::path(plots) / "direction.png";
    outputs.add(sp, encodePng(sp, spectrogramPlot(spectrogram, pitches)));
    outputs.add(dp, encodePng(dp, directionPlot(directions, a.duration_s,
                                                "H_alpha of each sound (head frame, + right)")));
  }
  outputs.commit();
}

}  // namespace avsa::experiment
