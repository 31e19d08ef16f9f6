#pragma once
// Vision events (Sect. 8.2): when a camera frame is worth the vision's time.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace avsa::attention {

/// Vision events (Sect. 8.2): the first frame, the frame after the robot stops moving, and a
/// frame that differs considerably from the frame of the previous event while the robot is
/// still. Difference measure: the share of pixels of the grey images, blurred and reduced to
/// 160 px wide, that differ by more than `pixel_threshold` grey levels; an event when it exceeds
/// `changed_fraction`.
class VisionEventDetector {
 public:
  struct Parameters {
    double pixel_threshold = 20.0;
    double changed_fraction = 0.001;
    bool every_frame = false;  ///< evaluation mode: every frame is an event ("frame")
  };
  VisionEventDetector() = default;
  explicit VisionEventDetector(Parameters p) : p_(p) {}
  /// Returns the reason of an event ("first frame", "robot stopped", "scene changed", or "frame"
  /// in every-frame mode) or nothing.
  std::optional<std::string> update(const cv::Mat& rgb, bool robot_moving);
  /// The difference measure between two frames.
  [[nodiscard]] double difference(const cv::Mat& a, const cv::Mat& b) const;

 private:
  [[nodiscard]] cv::Mat reduce(const cv::Mat& rgb) const;
  Parameters p_;
  cv::Mat reference_;
  bool was_moving_ = false;
  bool first_ = true;
};

}  // namespace avsa::attention
