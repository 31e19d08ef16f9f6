#pragma once
// Forward kinematics of the SIG head for gaze control, in the world frame (REP-103). The
// dimensions are those of models/sig.xml (docs/model.md); a test checks them against the
// compiled MuJoCo model, so that the two cannot drift apart.
#include <Eigen/Geometry>

#include "avsa/robot/types.hpp"

namespace avsa::robot {

struct SigDimensions {
  Eigen::Vector3d torso{0.0, 0.0, 0.50};    ///< body_yaw axis origin (world)
  Eigen::Vector3d neck{0.0, 0.0, 0.55};     ///< neck joints' origin, in the torso frame
  Eigen::Vector3d head{0.0, 0.0, 0.15};     ///< head centre, in the neck frame
  Eigen::Vector3d cyclops{0.10, 0.0, 0.0};  ///< camera midpoint, in the head frame
};

class SigKinematics {
 public:
  SigKinematics() = default;
  explicit SigKinematics(SigDimensions d) : d_(d) {}
  /// Pose of the cyclopean camera frame (origin at the camera midpoint, x along the parallel
  /// optical axes, y left, z up) for the joint positions of `q` (camera joints: the left ones).
  [[nodiscard]] Eigen::Isometry3d cyclops(const JointState& q) const;
  /// Pose of the head body (centre of the cover).
  [[nodiscard]] Eigen::Isometry3d head(const JointState& q) const;
  [[nodiscard]] const SigDimensions& dimensions() const { return d_; }

 private:
  SigDimensions d_{};
};

}  // namespace avsa::robot
