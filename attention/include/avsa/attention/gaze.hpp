#pragma once
// Gaze control: a point to look at becomes joint targets for body yaw, neck pan and tilt and
// the cameras' common pan and tilt (the stereo pair stays canonical). Small moves go to the
// cameras, large ones to the body (azimuth) and the neck (elevation).
#include <Eigen/Core>

#include "avsa/robot/kinematics.hpp"
#include "avsa/robot/types.hpp"

namespace avsa::attention {

struct GazeLimits {
  // Joint ranges of models/sig.xml (docs/model.md), radians.
  double body_yaw = 1.5707963;
  double neck_pan = 0.7853982;
  double neck_tilt_min = -0.5235988;
  double neck_tilt_max = 0.3490659;
  double camera_pan = 0.5235988;
  double camera_tilt = 0.2617994;
  /// Moves of the gaze up to this (radians) use the cameras alone.
  double camera_only = 0.1745329;  // 10 degrees
};

class GazeController {
 public:
  GazeController() = default;
  explicit GazeController(robot::SigKinematics kinematics, GazeLimits limits = {})
      : kin_(kinematics), limits_(limits) {}

  /// Joint targets that point the cameras' (parallel) optical axes through the camera
  /// midpoint at `target_world`, starting from the current joint state. All fields are set.
  [[nodiscard]] robot::GazeCommand lookAt(const Eigen::Vector3d& target_world,
                                          const robot::JointState& current) const;
  /// Angle (radians) between the cyclopean optical axis of `q` and the direction to the target.
  [[nodiscard]] double pointingError(const Eigen::Vector3d& target_world,
                                     const robot::JointState& q) const;
  /// The robot has arrived: no joint moves and every position is within `tolerance` of its target.
  [[nodiscard]] static bool settled(const robot::JointState& q, double tolerance = 0.0035);

 private:
  robot::SigKinematics kin_{};
  GazeLimits limits_{};
};

}  // namespace avsa::attention
