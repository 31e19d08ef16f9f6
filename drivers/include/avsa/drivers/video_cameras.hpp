#pragma once
// Camera capture through OpenCV VideoCapture (a V4L2 device path or index, or any OpenCV source
// string, so that a video file works too), with capture timestamps, and a stereo pair whose
// left and right images are paired by time.
#include <optional>
#include <string>

#include <opencv2/videoio.hpp>

#include "avsa/robot/types.hpp"

namespace avsa::drivers {

struct VideoCameraConfig {
  std::string name = "left";  ///< "left" or "right"
  std::string source;         ///< "/dev/video0", "0" (an index) or a file / stream URL
  double fovy_deg = 34.0;     ///< the lens's vertical field of view at zoom 1 (models/sig.xml)
  int width = 0;              ///< requested size; 0: the source's own
  int height = 0;
};

/// One camera. Timestamps: a file's own (its position, seconds from its start); a device's
/// from the steady clock at the grab, relative to the camera's opening.
class VideoCamera {
 public:
  /// Opens the source. Throws avsa::Error naming it when OpenCV cannot.
  explicit VideoCamera(VideoCameraConfig config);
  /// The next image and its capture time, or nothing at the end of a file.
  std::optional<robot::CameraImage> grab(double* t);
  [[nodiscard]] const VideoCameraConfig& config() const { return c_; }

 private:
  VideoCameraConfig c_;
  cv::VideoCapture cap_;
  bool is_file_ = false;
  double t0_ = 0.0;
};

/// Left and right paired by time: frames whose capture times differ by more than the
/// tolerance are not a pair; the older one is dropped and the next grabbed from its camera.
class StereoCapture {
 public:
  StereoCapture(VideoCameraConfig left, VideoCameraConfig right, double pairing_tolerance_s = 0.01,
                int max_drops = 10);
  /// The next pair (t: the mean of the two capture times); nothing at the end of a source.
  /// Throws avsa::Error when no pair forms within max_drops dropped frames.
  std::optional<robot::StereoFrame> next();
  [[nodiscard]] int dropped() const { return dropped_; }

 private:
  VideoCamera left_;
  VideoCamera right_;
  double tol_;
  int max_drops_;
  int dropped_ = 0;
  std::uint64_t sequence_ = 0;
};

}  // namespace avsa::drivers
