#pragma once
// `avsa audio` as a library: a four-channel recording through the audition (Sect. 7), the JSON
// that --json writes and the plots; for the CLI and the Python module's analyse_wav.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "avsa/audio/audition.hpp"

namespace avsa::experiment {

struct WavAnalysisOptions {
  std::string wav;
  std::string motor_log;  ///< JSON lines of {"t", "moving"}; empty: the motors never run
  std::string head = "sphere";
  double mic_spacing = 0.18;
  bool no_cancellation = false;
  bool keep_frames = false;  ///< keep every analysis frame (the spectrogram plot needs them)
  bool progress = false;     ///< a progress line on stderr (the command line's)
};

struct WavAnalysis {
  double duration_s = 0.0;
  double bin_hz = 0.0;
  bool motor_log = false;  ///< a motor log was given (cancellation_db means something)
  double cancellation_db = 0.0;
  std::vector<audio::AnalysisFrame> frames;
  std::vector<audio::PitchTrack> tracks;
  std::vector<audio::AudioEvent> events;
  std::vector<std::string> warnings;  ///< e.g. a channel that never changes (a dead microphone)
};

/// Streams the WAV (and reads the motor log) through the audition in 10 ms blocks. Throws
/// avsa::Error naming the file or the option for bad input.
WavAnalysis analyseWav(const WavAnalysisOptions& o);
/// `avsa audio --json`'s content.
nlohmann::json wavAnalysisJson(const std::string& file, const WavAnalysis& analysis);
/// Writes `json` (wavAnalysisJson, when not empty) and, in the folder `plots` (when not empty),
/// spectrogram.png (Fig. 11e; needs keep_frames) and direction.png (Fig. 11f): all or none.
void writeWavAnalysis(const WavAnalysis& analysis, const std::string& file, const std::string& json,
                      const std::string& plots);

}  // namespace avsa::experiment
