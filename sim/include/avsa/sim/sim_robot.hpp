#pragma once
// The simulated robot behind robot::RobotIO: MuJoCo physics and OSMesa cameras in lockstep on
// simulated time.
#include <filesystem>

#include <optional>

#include "avsa/robot/robot_io.hpp"
#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/camera_model.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {

struct SimRobotConfig {
  int image_width = 640;  ///< NTSC 640 x 480 by default (docs/model.md)
  int image_height = 480;
  RenderQuality quality = RenderQuality::fast();
  CameraModel camera;             ///< the sensor on both cameras (default: none)
  Lighting lighting;              ///< relative to the model's lights (default: as modelled)
  std::uint64_t camera_seed = 1;  ///< seeds both cameras' noise (each its own stream)
  AcousticConfig acoustics;
  std::vector<SoundSource> sounds;
};

class SimRobot final : public robot::RobotIO {
 public:
  SimRobot(const std::filesystem::path& model_file, const SimRobotConfig& config = {});

  robot::StereoFrame captureStereo() override;
  void command(const robot::GazeCommand& command) override { world_.command(command); }
  [[nodiscard]] robot::JointState jointState() const override { return world_.jointState(); }
  [[nodiscard]] robot::Timestamp now() const override { return world_.time(); }
  /// Steps the physics and records the acoustic geometry after every step, so that audio and
  /// motion stay in lockstep.
  void advance(double seconds) override;
  /// The samples up to the current simulated time.
  robot::AudioBlock readAudio() override;

  /// The simulation itself, for scenario scripts and ground truth.
  [[nodiscard]] World& world() { return world_; }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const SimRobotConfig& config() const { return config_; }
  [[nodiscard]] AcousticPropagator& acoustics() { return acoustics_; }
  [[nodiscard]] const AcousticPropagator& acoustics() const { return acoustics_; }

 private:
  SimRobotConfig config_;
  World world_;
  Renderer renderer_;
  AcousticPropagator acoustics_;
  CameraSensor left_sensor_;
  CameraSensor right_sensor_;
  std::uint64_t frames_ = 0;
};

}  // namespace avsa::sim
