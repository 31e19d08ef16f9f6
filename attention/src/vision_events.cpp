// Vision events (Sect. 8.2): the first frame, the frame after the robot stops, a changed scene.
#include "avsa/attention/vision_events.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace avsa::attention {

cv::Mat VisionEventDetector::reduce(const cv::Mat& rgb) const {
  cv::Mat grey;
  if (rgb.channels() == 3) {
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  } else {
    grey = rgb;
  }
  cv::Mat small;
  const double s = 160.0 / grey.cols;
  cv::resize(grey, small, cv::Size(), s, s, cv::INTER_AREA);
  cv::GaussianBlur(small, small, cv::Size(5, 5), 1.0);
  return small;
}

double VisionEventDetector::difference(const cv::Mat& a, const cv::Mat& b) const {
  cv::Mat d;
  cv::absdiff(reduce(a), reduce(b), d);
  cv::Mat changed = d > p_.pixel_threshold;
  return static_cast<double>(cv::countNonZero(changed)) / static_cast<double>(changed.total());
}

std::optional<std::string> VisionEventDetector::update(const cv::Mat& rgb, bool moving) {
  std::optional<std::string> event;
  if (first_) {
    event = "first frame";
  } else if (was_moving_ && !moving) {
    event = "robot stopped";
  } else if (!moving && !reference_.empty()) {
    cv::Mat d;
    cv::absdiff(reduce(rgb), reference_, d);
    cv::Mat changed = d > p_.pixel_threshold;
    if (static_cast<double>(cv::countNonZero(changed)) / static_cast<double>(changed.total()) >
        p_.changed_fraction) {
      event = "scene changed";
    }
  }
  if (!event && p_.every_frame) event = "frame";
  if (event && !moving) reference_ = reduce(rgb);
  first_ = false;
  was_moving_ = moving;
  return event;
}

}  // namespace avsa::attention
