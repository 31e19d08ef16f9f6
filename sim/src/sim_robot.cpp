#include "avsa/sim/sim_robot.hpp"

#include <cmath>

#include "avsa/common/error.hpp"

namespace avsa::sim {

SimRobot::SimRobot(const std::filesystem::path& model_file, const SimRobotConfig& config)
    : config_(config),
      world_(model_file),
      renderer_(world_, config.quality),
      acoustics_(world_, config.acoustics, config.sounds),
      // Two independent streams from one seed (splitmix64's increment apart).
      left_sensor_(config.camera, config.camera_seed),
      right_sensor_(config.camera, config.camera_seed + 0x9e3779b97f4a7c15ULL) {
  world_.setLighting(config.lighting);
  acoustics_.capture(world_);
  renderer_.checkSize(world_, config.image_width,
                      config.image_height);  // fail early, not at the first frame
}

void SimRobot::advance(double seconds) {
  if (!(seconds >= 0.0)) throw Error("SimRobot::advance: expected a non-negative duration");
  const double dt = world_.timestep();
  const auto steps = std::llround(seconds / dt);
  if (steps == 0 && seconds > 0.0)  // time would never advance (e.g. sensors.audio_block_s)
    throw Error("SimRobot::advance: " + std::to_string(seconds) +
                " s is shorter than half the model's physics time step (" + std::to_string(dt) +
                " s); expected sensors.audio_block_s of at least the time step");
  for (long long i = 0; i < steps; ++i) {
    world_.step(dt);
    const auto hits = world_.takeStopperHits();
    acoustics_.capture(world_, hits);
  }
}

robot::AudioBlock SimRobot::readAudio() {
  const auto now =
      static_cast<std::int64_t>(std::floor(world_.time() * robot::AudioBlock::kSampleRate + 1e-6));
  return acoustics_.render(
      static_cast<std::size_t>(std::max<std::int64_t>(0, now - acoustics_.nextSample())));
}

robot::StereoFrame SimRobot::captureStereo() {
  auto frame = renderer_.renderStereo(world_, config_.image_width, config_.image_height, frames_++);
  if (config_.camera.active()) {
    left_sensor_.apply(frame.left, frame.t);
    right_sensor_.apply(frame.right, frame.t);
  }
  return frame;
}

}  // namespace avsa::sim
