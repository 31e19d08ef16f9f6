#include "avsa/vision/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

namespace avsa::vision {

Eigen::Matrix3d planeHomography(const robot::CameraImage& a, const robot::CameraImage& b,
                                const Eigen::Vector3d& plane_point,
                                const Eigen::Vector3d& plane_normal) {
  const auto k = [](const robot::CameraIntrinsics& i) {
    Eigen::Matrix3d m;
    m << i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0;
    return m;
  };
  // b_from_a takes a point in a's optical frame to b's: X_b = R X_a + t.
  const Eigen::Isometry3d b_from_a = b.world_from_camera.inverse() * a.world_from_camera;
  const Eigen::Isometry3d a_from_world = a.world_from_camera.inverse();
  const Eigen::Vector3d n = (a_from_world.linear() * plane_normal).normalized();
  const double d = n.dot(a_from_world * plane_point);  // n^T X_a = d on the plane
  const Eigen::Matrix3d r = b_from_a.linear();
  const Eigen::Vector3d t = b_from_a.translation();
  return k(b.intrinsics) * (r + t * n.transpose() / d) * k(a.intrinsics).inverse();
}

cv::Point2d applyHomography(const Eigen::Matrix3d& h, const cv::Point2d& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x, p.y, 1.0);
  return {q.x() / q.z(), q.y() / q.z()};
}

Repeatability repeatability(std::span<const cv::Point2d> a, std::span<const cv::Point2d> b,
                            const Eigen::Matrix3d& h, cv::Size size_a, cv::Size size_b, double eps,
                            double margin) {
  const auto inside = [margin](const cv::Point2d& p, cv::Size s) {
    return p.x >= margin && p.y >= margin && p.x <= s.width - 1 - margin &&
           p.y <= s.height - 1 - margin;
  };
  const Eigen::Matrix3d h_inv = h.inverse();
  std::vector<cv::Point2d> mapped;  // the common points of a, in b's pixels
  for (const auto& p : a) {
    const cv::Point2d q = applyHomography(h, p);
    if (inside(p, size_a) && inside(q, size_b)) mapped.push_back(q);
  }
  std::vector<cv::Point2d> seen;  // the common points of b
  for (const auto& p : b) {
    if (inside(p, size_b) && inside(applyHomography(h_inv, p), size_a)) seen.push_back(p);
  }
  Repeatability r;
  r.in_a = static_cast<int>(mapped.size());
  r.in_b = static_cast<int>(seen.size());
  // Candidate pairs within eps, nearest first, each point used once.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    for (std::size_t j = 0; j < seen.size(); ++j) {
      const double d = std::hypot(mapped[i].x - seen[j].x, mapped[i].y - seen[j].y);
      if (d < eps) pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_a(mapped.size(), false);
  std::vector<bool> used_b(seen.size(), false);
  for (const auto& [d, i, j] : pairs) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = true;
    used_b[j] = true;
    ++r.matched;
  }
  const int n = std::min(r.in_a, r.in_b);
  r.value = n > 0 ? static_cast<double>(r.matched) / n : 0.0;
  return r;
}

}  // namespace avsa::vision
