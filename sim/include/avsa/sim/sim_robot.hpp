#pragma once
// The simulated robot behind robot::RobotIO: MuJoCo physics and OSMesa cameras in lockstep on
// simulated time.
#include <filesystem>

#include "avsa/robot/robot_io.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {

struct SimRobotConfig {
  int image_width = 640;  ///< NTSC 640 x 480 by default (DESIGN.md section 4)
  int image_height = 480;
  RenderQuality quality = RenderQuality::fast();
};

class SimRobot final : public robot::RobotIO {
 public:
  SimRobot(const std::filesystem::path& model_file, const SimRobotConfig& config = {});

  robot::StereoFrame captureStereo() override;
  void command(const robot::GazeCommand& command) override { world_.command(command); }
  [[nodiscard]] robot::JointState jointState() const override { return world_.jointState(); }
  [[nodiscard]] robot::Timestamp now() const override { return world_.time(); }
  void advance(double seconds) override { world_.step(seconds); }

  /// The simulation itself, for scenario scripts and ground truth.
  [[nodiscard]] World& world() { return world_; }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const SimRobotConfig& config() const { return config_; }

 private:
  SimRobotConfig config_;
  World world_;
  Renderer renderer_;
  std::uint64_t frames_ = 0;
};

}  // namespace avsa::sim
