#pragma once
// The paper's report frame (Table 1) and the conversions to and from the world frame.
//
// World (REP-103): x forward, y left, z up, metres; the robot faces +x at the zero pose.
// Report: origin at the midpoint of the two cameras at t = 0, x right, y up, z forward (depth);
// Table 1 prints it in centimetres. H_alpha is the azimuth, positive to the right, V_alpha the
// elevation, positive up, both in degrees. Note that the report frame is left-handed.
#include <Eigen/Geometry>

namespace avsa::robot {

/// Azimuth and elevation of a direction in the report frame, in degrees.
struct AttentionAngles {
  double h_deg = 0.0;  ///< H_alpha: positive to the right
  double v_deg = 0.0;  ///< V_alpha: positive up
};

class ReportFrame {
 public:
  ReportFrame() = default;
  /// `origin_world`: the camera midpoint at t = 0 in world coordinates (metres).
  explicit ReportFrame(const Eigen::Vector3d& origin_world) : origin_world_(origin_world) {}

  [[nodiscard]] const Eigen::Vector3d& originWorld() const { return origin_world_; }
  /// World point (m) to report point (m).
  [[nodiscard]] Eigen::Vector3d fromWorld(const Eigen::Vector3d& p_world) const;
  /// Report point (m) to world point (m).
  [[nodiscard]] Eigen::Vector3d toWorld(const Eigen::Vector3d& p_report) const;
  /// World point (m) to report point in centimetres, as Table 1 prints it.
  [[nodiscard]] Eigen::Vector3d fromWorldCm(const Eigen::Vector3d& p_world) const;
  /// Report point in centimetres to world point (m).
  [[nodiscard]] Eigen::Vector3d toWorldFromCm(const Eigen::Vector3d& p_report_cm) const;

  /// Rotation that maps report-frame axes to world-frame axes (x_r = -y_w, y_r = z_w, z_r = x_w).
  [[nodiscard]] static Eigen::Matrix3d worldFromReportRotation();

 private:
  Eigen::Vector3d origin_world_ = Eigen::Vector3d::Zero();
};

/// H_alpha and V_alpha of a direction given in the report frame.
[[nodiscard]] AttentionAngles attentionAngles(const Eigen::Vector3d& direction_report);
/// Unit direction in the report frame for H_alpha and V_alpha (degrees).
[[nodiscard]] Eigen::Vector3d directionFromAngles(const AttentionAngles& angles);

[[nodiscard]] constexpr double degToRad(double deg) {
  return deg * 0.017453292519943295;
}
[[nodiscard]] constexpr double radToDeg(double rad) {
  return rad * 57.29577951308232;
}

}  // namespace avsa::robot
