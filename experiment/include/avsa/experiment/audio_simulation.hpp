#pragma once
// `avsa audio-sim` as a library (docs/acoustics.md).
#include <cstdint>
#include <string>
#include <vector>

namespace avsa::experiment {

struct AudioSimulationOptions {
  std::string scene;
  std::vector<std::string> sources;
  double seconds = 3.0;
  std::string out;
  std::uint64_t seed = 1;
  std::string head = "sphere";
  int room_order = 0;
  bool late_tail = false;
  bool air = false;
  std::string room_file;  ///< a room file (sim::loadRoomFile) instead of the three above
  bool no_motor_noise = false;
  double self_noise_dbfs = -60.0;
  std::vector<std::string> joints;
  double joints_at = 0.5;
  bool progress = false;  ///< a progress line on stderr (the command line's)
};

/// The four microphone channels of a scene with its sources (BODY:KIND[@DB_SPL][/START-STOP]),
/// streamed to a 48 kHz float WAV, with the geometry (FILE.json) and the motor activity
/// (FILE.motors.jsonl) beside it; all or nothing.
void simulateAudio(const AudioSimulationOptions& options);

}  // namespace avsa::experiment
