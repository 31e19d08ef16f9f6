// avsa audio FILE.wav [--motor-log JOINTS.jsonl] [--json OUT.json] [--plots DIR]
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "avsa/experiment/wav_analysis.hpp"
#include "commands.hpp"

namespace avsa::tools {

using experiment::WavAnalysis;
using experiment::WavAnalysisOptions;

namespace {

void run(WavAnalysisOptions o, const std::string& json, const std::string& plots) {
  o.keep_frames = !plots.empty();  // the spectrogram needs them; nothing else does
  o.progress = true;
  const WavAnalysis a = experiment::analyseWav(o);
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
  experiment::writeWavAnalysis(a, o.wav, json, plots);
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
