#pragma once
// The I/O contract between the robot (simulated, hardware or replayed) and everything above it.
// Units are SI (m, s, rad); frames follow REP-103 unless a name says otherwise
// (docs/architecture.md, "Frames, units, conventions").
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace avsa::robot {

/// Seconds on the session's clock (simulated time in simulation, wall time on hardware).
using Timestamp = double;

/// Pinhole intrinsics in pixel-centre coordinates: pixel (u, v) = (column, row) index, the centre
/// of the top-left pixel is (0, 0). Square pixels and a centred principal point, as in MuJoCo's
/// symmetric frustum; cx = (width - 1) / 2 and cy = (height - 1) / 2.
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  /// From the vertical field of view (radians) and the image size.
  static CameraIntrinsics fromVerticalFov(double fovy_rad, int width, int height);
  /// Projects a point in the camera's optical frame (x right, y down, z forward; metres) to
  /// pixels. The point must be in front of the camera (z > 0).
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  /// The ray through pixel (u, v) with z = 1 in the optical frame.
  [[nodiscard]] Eigen::Vector3d backproject(const Eigen::Vector2d& uv) const;
  [[nodiscard]] double horizontalFovRad() const;
  [[nodiscard]] double verticalFovRad() const;
};

/// One camera's image with everything needed to interpret it geometrically.
struct CameraImage {
  std::string camera;           ///< camera name ("left", "right")
  cv::Mat rgb;                  ///< CV_8UC3, RGB order, row 0 at the top
  CameraIntrinsics intrinsics;  ///< for this image's size and the camera's zoom at capture
  /// Pose of the optical frame (x right, y down, z forward) in the world frame.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  double zoom = 1.0;  ///< optical zoom factor (1 = wide)
};

/// The camera image sizes and frame rates a run accepts (a scenario's sensors, avsa run's
/// --size and --frame-rate, a sweep's flags), in one place. Below 32 px a side the cell model's
/// largest filters (20 px with their margin) leave nothing to see; docs/rendering.md says at
/// which sizes the perception still holds.
inline constexpr int kMinCameraSide = 32;
inline constexpr int kMaxCameraSide = 4096;
inline constexpr double kMinFrameRateHz = 0.5;
inline constexpr double kMaxFrameRateHz = 60.0;

/// Both cameras, captured at one instant.
struct StereoFrame {
  Timestamp t = 0.0;
  std::uint64_t sequence = 0;  ///< frame counter of the session, from 0
  CameraImage left;
  CameraImage right;
};

/// Four microphone channels, float32 in [-1, 1] (docs/architecture.md, "Frames, units,
/// conventions").
struct AudioBlock {
  static constexpr int kSampleRate = 48000;
  static constexpr int kChannels = 4;
  enum Channel : int {
    kExternalLeft = 0,
    kExternalRight = 1,
    kInternalLeft = 2,
    kInternalRight = 3
  };

  std::int64_t first_sample = 0;  ///< index of the first sample on the session's sample clock
  std::array<std::vector<float>, kChannels> channels;
  bool clipped = false;  ///< some sample reached +-1 and was limited there

  [[nodiscard]] std::size_t frames() const { return channels[0].size(); }
  [[nodiscard]] Timestamp startTime() const {
    return static_cast<double>(first_sample) / kSampleRate;
  }
};

/// The robot's actuated joints, in a fixed order shared by every backend.
enum class Joint : int {
  kBodyYaw = 0,
  kNeckPan,
  kNeckTilt,
  kNeckRoll,
  kCamLeftPan,
  kCamLeftTilt,
  kCamRightPan,
  kCamRightTilt,
};
inline constexpr int kJointCount = 8;
/// Joint names as in the MJCF model (models/sig.xml) and in logs.
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "body_yaw",     "neck_pan",      "neck_tilt",     "neck_roll",
    "cam_left_pan", "cam_left_tilt", "cam_right_pan", "cam_right_tilt"};
[[nodiscard]] constexpr int index(Joint j) {
  return static_cast<int>(j);
}
/// Looks a joint up by its name; empty if no joint has it.
[[nodiscard]] std::optional<Joint> jointFromName(std::string_view name);

/// Measured state of every joint (radians, rad/s) plus the cameras' zoom factors.
struct JointState {
  Timestamp t = 0.0;
  std::array<double, kJointCount> position{};
  std::array<double, kJointCount> velocity{};
  std::array<double, kJointCount> target{};  ///< last commanded target
  std::array<bool, kJointCount> moving{};    ///< the joint is moving or its servo still slews
  double zoom_left = 1.0;
  double zoom_right = 1.0;

  [[nodiscard]] bool anyMoving() const;
  [[nodiscard]] double operator[](Joint j) const { return position[index(j)]; }
};

/// Targets for the robot's joints (radians); fields left empty keep their current target.
/// The two cameras share camera_pan, camera_tilt and zoom so that the stereo pair stays in the
/// canonical configuration (parallel optical axes).
struct GazeCommand {
  std::optional<double> body_yaw;
  std::optional<double> neck_pan;
  std::optional<double> neck_tilt;
  std::optional<double> neck_roll;
  std::optional<double> camera_pan;
  std::optional<double> camera_tilt;
  std::optional<double> zoom;
};

}  // namespace avsa::robot
