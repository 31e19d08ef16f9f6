#include "image_io.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"

namespace avsa::tools {

void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb) {
  writeFileAtomically(path, encodePng(path, rgb));
}

void drawGraphOnto(cv::Mat& out, const vision::ExtractedGraph& g) {
  for (const auto& c : g.contours) {
    for (const auto& p : c.pixels) out.at<cv::Vec3b>(p) = cv::Vec3b(90, 90, 90);
  }
  for (const auto& v : g.graph.vertices) {
    const cv::Point p(static_cast<int>(std::lround(v.position.x)),
                      static_cast<int>(std::lround(v.position.y)));
    const bool corner = v.type == 0;
    cv::rectangle(out, p - cv::Point(3, 3), p + cv::Point(3, 3),
                  corner ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(out, p - cv::Point(2, 2), p + cv::Point(2, 2),
                  corner ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), cv::FILLED);
  }
}

cv::Mat drawGraph(const cv::Mat& rgb, const vision::ExtractedGraph& g) {
  cv::Mat out = rgb.clone();
  drawGraphOnto(out, g);
  return out;
}

}  // namespace avsa::tools
