#include "avsa/robot/kinematics.hpp"

namespace avsa::robot {
namespace {

Eigen::Matrix3d rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
// Tilt joints turn about -y, so that positive tilt raises the gaze (models/sig.xml).
Eigen::Matrix3d tilt(double a) {
  return Eigen::AngleAxisd(a, -Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

}  // namespace

Eigen::Isometry3d SigKinematics::head(const JointState& q) const {
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();
  torso.translation() = d_.torso;
  torso.linear() = rz(q[Joint::kBodyYaw]);
  Eigen::Isometry3d neck = Eigen::Isometry3d::Identity();
  neck.translation() = d_.neck;
  // One body with three hinges: MuJoCo composes them in the order the model lists them.
  neck.linear() = rz(q[Joint::kNeckPan]) * tilt(q[Joint::kNeckTilt]) * rx(q[Joint::kNeckRoll]);
  Eigen::Isometry3d head = Eigen::Isometry3d::Identity();
  head.translation() = d_.head;
  return torso * neck * head;
}

Eigen::Isometry3d SigKinematics::cyclops(const JointState& q) const {
  Eigen::Isometry3d cam = Eigen::Isometry3d::Identity();
  cam.translation() = d_.cyclops;
  cam.linear() = rz(q[Joint::kCamLeftPan]) * tilt(q[Joint::kCamLeftTilt]);
  return head(q) * cam;
}

}  // namespace avsa::robot
