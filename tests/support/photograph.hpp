#pragma once
// The photograph that tests and benches use as real image content.
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace avsa::testing {

/// Debian's matplotlib-data ships this photograph (not one of OpenCV's sample images, which
/// stay an independent check).
inline const std::filesystem::path kPhotograph =
    "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";

/// The photograph as RGB at `size` (area-averaged); empty if it cannot be read.
inline cv::Mat photographRgb(cv::Size size) {
  cv::Mat photo = cv::imread(kPhotograph.string(), cv::IMREAD_COLOR);
  if (photo.empty()) return photo;
  cv::cvtColor(photo, photo, cv::COLOR_BGR2RGB);
  cv::resize(photo, photo, size, 0, 0, cv::INTER_AREA);
  return photo;
}

}  // namespace avsa::testing
