#include "avsa/robot/types.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::robot {

CameraIntrinsics CameraIntrinsics::fromVerticalFov(double fovy_rad, int width, int height) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  // MuJoCo's frustum spans height/2 image units over tan(fovy/2) at unit depth.
  k.fy = 0.5 * height / std::tan(0.5 * fovy_rad);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const {
  return {cx + fx * p.x() / p.z(), cy + fy * p.y() / p.z()};
}

Eigen::Vector3d CameraIntrinsics::backproject(const Eigen::Vector2d& uv) const {
  return {(uv.x() - cx) / fx, (uv.y() - cy) / fy, 1.0};
}

double CameraIntrinsics::horizontalFovRad() const {
  return 2.0 * std::atan(0.5 * width / fx);
}
double CameraIntrinsics::verticalFovRad() const {
  return 2.0 * std::atan(0.5 * height / fy);
}

std::optional<Joint> jointFromName(std::string_view name) {
  const auto* it = std::find(kJointNames.begin(), kJointNames.end(), name);
  if (it == kJointNames.end()) return std::nullopt;
  return static_cast<Joint>(it - kJointNames.begin());
}

bool JointState::anyMoving() const {
  return std::any_of(moving.begin(), moving.end(), [](bool m) { return m; });
}

}  // namespace avsa::robot
