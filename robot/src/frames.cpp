#include "avsa/robot/frames.hpp"

#include <cmath>

namespace avsa::robot {

Eigen::Matrix3d ReportFrame::worldFromReportRotation() {
  // Columns: the report axes expressed in world coordinates.
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);  // report x (right) = world -y
  r.col(1) = Eigen::Vector3d(0, 0, 1);   // report y (up)    = world z
  r.col(2) = Eigen::Vector3d(1, 0, 0);   // report z (depth) = world x
  return r;
}

Eigen::Vector3d ReportFrame::fromWorld(const Eigen::Vector3d& p_world) const {
  return worldFromReportRotation().transpose() * (p_world - origin_world_);
}

Eigen::Vector3d ReportFrame::toWorld(const Eigen::Vector3d& p_report) const {
  return origin_world_ + worldFromReportRotation() * p_report;
}

Eigen::Vector3d ReportFrame::fromWorldCm(const Eigen::Vector3d& p_world) const {
  return 100.0 * fromWorld(p_world);
}

Eigen::Vector3d ReportFrame::toWorldFromCm(const Eigen::Vector3d& p_report_cm) const {
  return toWorld(0.01 * p_report_cm);
}

AttentionAngles attentionAngles(const Eigen::Vector3d& d) {
  return {radToDeg(std::atan2(d.x(), d.z())),
          radToDeg(std::atan2(d.y(), std::hypot(d.x(), d.z())))};
}

Eigen::Vector3d directionFromAngles(const AttentionAngles& a) {
  const double h = degToRad(a.h_deg);
  const double v = degToRad(a.v_deg);
  return {std::cos(v) * std::sin(h), std::sin(v), std::cos(v) * std::cos(h)};
}

}  // namespace avsa::robot
