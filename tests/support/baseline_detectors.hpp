#pragma once
// OpenCV's corner detectors as baselines, each returning its n strongest points (tests and
// benches compare detectors at equal point counts).
#include <algorithm>
#include <vector>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "avsa/vision/cell_model.hpp"

namespace avsa::testing {

inline cv::Mat greyOf(const cv::Mat& rgb) {
  cv::Mat g;
  cv::cvtColor(rgb, g, cv::COLOR_RGB2GRAY);
  return g;
}

/// cv::cornerHarris (block 3, aperture 3, k 0.04), its 3 x 3 local maxima, strongest n.
inline std::vector<cv::Point2d> harrisPoints(const cv::Mat& rgb, int n) {
  cv::Mat r;
  cv::cornerHarris(greyOf(rgb), r, 3, 3, 0.04);
  cv::Mat dil;
  cv::dilate(r, dil, cv::Mat());
  std::vector<std::pair<float, cv::Point>> c;
  for (int y = 1; y < r.rows - 1; ++y) {
    for (int x = 1; x < r.cols - 1; ++x) {
      const float v = r.at<float>(y, x);
      if (v > 0.0f && v >= dil.at<float>(y, x)) c.emplace_back(v, cv::Point(x, y));
    }
  }
  std::sort(c.begin(), c.end(), [](const auto& p, const auto& q) { return p.first > q.first; });
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i < c.size() && static_cast<int>(i) < n; ++i)
    out.emplace_back(c[i].second);
  return out;
}

/// cv::goodFeaturesToTrack (Shi-Tomasi), n points at least 3 px apart.
inline std::vector<cv::Point2d> shiTomasiPoints(const cv::Mat& rgb, int n) {
  std::vector<cv::Point2f> p;
  cv::goodFeaturesToTrack(greyOf(rgb), p, n, 1e-4, 3.0);
  return {p.begin(), p.end()};
}

/// cv::FAST (threshold 10, non-maximum suppression), strongest n.
inline std::vector<cv::Point2d> fastPoints(const cv::Mat& rgb, int n) {
  std::vector<cv::KeyPoint> k;
  cv::FAST(greyOf(rgb), k, 10, true);
  std::sort(k.begin(), k.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i < k.size() && static_cast<int>(i) < n; ++i) out.emplace_back(k[i].pt);
  return out;
}

/// Our corners (strongest first), strongest n.
inline std::vector<cv::Point2d> cellModelPoints(vision::CellModel& model, const cv::Mat& rgb,
                                                int n) {
  const auto r = model.process(rgb);
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i < r.corners.size() && static_cast<int>(i) < n; ++i)
    out.emplace_back(r.corners[i].x, r.corners[i].y);
  return out;
}

}  // namespace avsa::testing
