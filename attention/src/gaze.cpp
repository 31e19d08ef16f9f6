#include "avsa/attention/gaze.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::attention {
namespace {

using robot::Joint;

void setAll(robot::JointState& q, const robot::GazeCommand& c) {
  q.position[robot::index(Joint::kBodyYaw)] = *c.body_yaw;
  q.position[robot::index(Joint::kNeckPan)] = *c.neck_pan;
  q.position[robot::index(Joint::kNeckTilt)] = *c.neck_tilt;
  q.position[robot::index(Joint::kNeckRoll)] = *c.neck_roll;
  for (Joint j : {Joint::kCamLeftPan, Joint::kCamRightPan})
    q.position[robot::index(j)] = *c.camera_pan;
  for (Joint j : {Joint::kCamLeftTilt, Joint::kCamRightTilt})
    q.position[robot::index(j)] = *c.camera_tilt;
}

/// Azimuth and elevation of `target` in a frame (x forward, y left, z up).
Eigen::Vector2d angles(const Eigen::Isometry3d& frame, const Eigen::Vector3d& target) {
  const Eigen::Vector3d v = frame.inverse() * target;
  return {std::atan2(v.y(), v.x()), std::atan2(v.z(), std::hypot(v.x(), v.y()))};
}

}  // namespace

robot::GazeCommand GazeController::lookAt(const Eigen::Vector3d& target,
                                          const robot::JointState& current) const {
  robot::GazeCommand c;
  c.body_yaw = current[Joint::kBodyYaw];
  c.neck_pan = current[Joint::kNeckPan];
  c.neck_tilt = current[Joint::kNeckTilt];
  c.neck_roll = 0.0;
  c.camera_pan = current[Joint::kCamLeftPan];
  c.camera_tilt = current[Joint::kCamLeftTilt];
  c.zoom = current.zoom_left;
  robot::JointState q = current;
  setAll(q, c);
  // How far the gaze has to move from where it looks now.
  const Eigen::Vector2d move = angles(kin_.cyclops(q), target);
  if (std::abs(move.x()) > limits_.camera_only) {
    // A large turn: the body takes the azimuth (the neck what the body cannot), the cameras
    // return to the centre of their range.
    const double total = *c.body_yaw + *c.neck_pan + *c.camera_pan + move.x();
    c.body_yaw = std::clamp(total, -limits_.body_yaw, limits_.body_yaw);
    c.neck_pan = std::clamp(total - *c.body_yaw, -limits_.neck_pan, limits_.neck_pan);
    c.camera_pan = 0.0;
  }
  if (std::abs(move.y()) > limits_.camera_only) {
    const double total = *c.neck_tilt + *c.camera_tilt + move.y();
    c.neck_tilt = std::clamp(total, limits_.neck_tilt_min, limits_.neck_tilt_max);
    c.camera_tilt = 0.0;
  }
  // The cameras sit off the rotation axes (parallax): refine on the kinematics, the cameras
  // first and the neck and body with what the cameras' range cannot take.
  for (int it = 0; it < 20; ++it) {
    setAll(q, c);
    const Eigen::Vector2d e = angles(kin_.cyclops(q), target);
    if (e.norm() < 1e-6) break;
    const double pan = *c.camera_pan + e.x();
    c.camera_pan = std::clamp(pan, -limits_.camera_pan, limits_.camera_pan);
    const double pan_rest = pan - *c.camera_pan;
    if (pan_rest != 0.0) {
      const double body = std::clamp(*c.body_yaw + pan_rest, -limits_.body_yaw, limits_.body_yaw);
      c.neck_pan = std::clamp(*c.neck_pan + pan_rest - (body - *c.body_yaw), -limits_.neck_pan,
                              limits_.neck_pan);
      c.body_yaw = body;
    }
    const double tlt = *c.camera_tilt + e.y();
    c.camera_tilt = std::clamp(tlt, -limits_.camera_tilt, limits_.camera_tilt);
    const double tilt_rest = tlt - *c.camera_tilt;
    if (tilt_rest != 0.0) {
      c.neck_tilt =
          std::clamp(*c.neck_tilt + tilt_rest, limits_.neck_tilt_min, limits_.neck_tilt_max);
    }
  }
  return c;
}

double GazeController::pointingError(const Eigen::Vector3d& target,
                                     const robot::JointState& q) const {
  const Eigen::Isometry3d f = kin_.cyclops(q);
  const Eigen::Vector3d axis = f.linear().col(0);
  const Eigen::Vector3d to = (target - f.translation()).normalized();
  return std::acos(std::clamp(axis.dot(to), -1.0, 1.0));
}

bool GazeController::settled(const robot::JointState& q, double tolerance) {
  if (q.anyMoving()) return false;
  for (int i = 0; i < robot::kJointCount; ++i) {
    if (std::abs(q.position[static_cast<std::size_t>(i)] - q.target[static_cast<std::size_t>(i)]) >
        tolerance)
      return false;
  }
  return true;
}

}  // namespace avsa::attention
