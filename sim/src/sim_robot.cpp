#include "avsa/sim/sim_robot.hpp"

#include "avsa/robot/error.hpp"

namespace avsa::sim {

SimRobot::SimRobot(const std::filesystem::path& model_file, const SimRobotConfig& config)
    : config_(config), world_(model_file), renderer_(world_, config.quality) {
  if (config.image_width > renderer_.maxWidth() || config.image_height > renderer_.maxHeight() ||
      config.image_width < 1 || config.image_height < 1) {
    throw Error(model_file.string() + ": camera resolution " + std::to_string(config.image_width) +
                "x" + std::to_string(config.image_height) + " is outside 1x1.." +
                std::to_string(renderer_.maxWidth()) + "x" + std::to_string(renderer_.maxHeight()));
  }
}

robot::StereoFrame SimRobot::captureStereo() {
  return renderer_.renderStereo(world_, config_.image_width, config_.image_height, frames_++);
}

}  // namespace avsa::sim
