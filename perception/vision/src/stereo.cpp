#include "avsa/vision/stereo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avsa::vision {

std::vector<RecognisedObject> recogniseObjects(const AttributedGraph& image,
                                               const std::vector<ObjectModel>& models) {
  std::vector<RecognisedObject> out;
  for (const auto& m : models) {
    const GraphMatcher matcher(m.graph, m.tolerances);
    for (const auto& match : matcher.findCopies(image)) {
      RecognisedObject r;
      r.model = m.name;
      r.match = match;
      for (int v : match.mapping)
        r.corners.push_back(image.vertices[static_cast<std::size_t>(v)].position);
      out.push_back(r);
    }
  }
  return out;
}

std::vector<StereoObject> matchStereo(const std::vector<RecognisedObject>& left,
                                      const std::vector<RecognisedObject>& right,
                                      const robot::CameraImage& lc, const robot::CameraImage& rc,
                                      const StereoNoise& noise) {
  std::vector<StereoObject> out;
  const double baseline =
      (lc.world_from_camera.translation() - rc.world_from_camera.translation()).norm();
  const auto& k = lc.intrinsics;
  std::vector<bool> used(right.size(), false);
  for (const auto& l : left) {
    StereoObject s;
    s.model = l.model;
    s.left = l.corners;
    // The left object's graph as model (its edges: consecutive corners of the model ring).
    std::vector<std::pair<int, int>> ring;
    for (std::size_t i = 0; i < l.corners.size(); ++i)
      ring.emplace_back(static_cast<int>(i), static_cast<int>((i + 1) % l.corners.size()));
    const AttributedGraph lg = AttributedGraph::fromPolygonEdges(l.corners, ring);
    MatchTolerances tol;
    tol.angle_deg = 25.0;
    tol.average_angle_deg = 15.0;
    tol.ratio = 1.5;
    tol.average_ratio = 0.2;
    double best_cost = std::numeric_limits<double>::infinity();
    std::size_t best_r = 0;
    std::vector<cv::Point2d> best_pts;
    for (std::size_t r = 0; r < right.size(); ++r) {
      if (used[r] || right[r].model != l.model || right[r].corners.size() != l.corners.size())
        continue;
      const AttributedGraph rg = AttributedGraph::fromPolygonEdges(right[r].corners, ring);
      for (const auto& m : GraphMatcher(lg, tol).findAll(rg)) {
        // Canonical rig: corresponding corners share a row and the right one lies to the left.
        double cost = 0.0;
        bool ok = true;
        for (std::size_t i = 0; i < m.mapping.size(); ++i) {
          const cv::Point2d& a = l.corners[i];
          const cv::Point2d& b = right[r].corners[static_cast<std::size_t>(m.mapping[i])];
          cost += (a.y - b.y) * (a.y - b.y);
          ok = ok && a.x - b.x > 0.0;
        }
        if (ok && cost < best_cost) {
          best_cost = cost;
          best_r = r;
          best_pts.clear();
          for (int v : m.mapping) best_pts.push_back(right[r].corners[static_cast<std::size_t>(v)]);
        }
      }
    }
    if (!best_pts.empty()) {
      used[best_r] = true;
      // The disparity is that of the sub-pixel corners (Foerstner's estimate, docs/vision.md):
      // a patch search along the row on top of them, which the peak-located corners needed,
      // made the worst depth error 0.88 -> 1.02 % at 3 m and 1.09 -> 1.39 % over a pixel of
      // disparity in 18 steps.
      s.right = best_pts;
      s.has_depth = true;
      double dsum = 0.0;
      std::vector<double> disparities;
      for (std::size_t i = 0; i < s.left.size(); ++i) {
        const double d = s.left[i].x - s.right[i].x;
        dsum += d;
        disparities.push_back(d);
        // The two rays' closest point (the midpoint method): Z = f B / d in the canonical rig,
        // and still exact when the cameras are panned together, which turns their common
        // baseline away from the image rows.
        const Eigen::Vector3d ol = lc.world_from_camera.translation();
        const Eigen::Vector3d orr = rc.world_from_camera.translation();
        const Eigen::Vector3d dl =
            lc.world_from_camera.linear() * lc.intrinsics.backproject({s.left[i].x, s.left[i].y});
        const Eigen::Vector3d dr =
            rc.world_from_camera.linear() * rc.intrinsics.backproject({s.right[i].x, s.right[i].y});
        const Eigen::Vector3d w = ol - orr;
        const double a = dl.dot(dl);
        const double b = dl.dot(dr);
        const double c = dr.dot(dr);
        const double den = a * c - b * b;
        Eigen::Vector3d p;
        if (std::abs(den) > 1e-12 * a * c) {
          const double sl = (b * dr.dot(w) - c * dl.dot(w)) / den;
          const double sr = (a * dr.dot(w) - b * dl.dot(w)) / den;
          const Eigen::Vector3d pw = 0.5 * (ol + sl * dl + orr + sr * dr);
          p = lc.world_from_camera.inverse() * pw;
        } else {
          const double z = k.fx * baseline / d;
          p = Eigen::Vector3d((s.left[i].x - k.cx) * z / k.fx,
                              (0.5 * (s.left[i].y + s.right[i].y) - k.cy) * z / k.fy, z);
        }
        s.corners_camera.push_back(p);
        s.corners_world.push_back(lc.world_from_camera * p);
        s.centre_camera += p;
      }
      s.centre_camera /= static_cast<double>(s.left.size());
      s.centre_world = lc.world_from_camera * s.centre_camera;
      s.mean_disparity = dsum / static_cast<double>(s.left.size());
      const Eigen::Matrix3d r = lc.world_from_camera.linear();
      s.centre_covariance_world =
          r * stereoCentreCovariance(s.left, disparities, k, baseline, noise) * r.transpose();
    }
    out.push_back(s);
  }
  return out;
}

Eigen::Matrix3d stereoCentreCovariance(const std::vector<cv::Point2d>& left,
                                       const std::vector<double>& disparity,
                                       const robot::CameraIntrinsics& k, double baseline_m,
                                       const StereoNoise& noise) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  const double s2 = noise.corner_sigma_px * noise.corner_sigma_px;
  const Eigen::Vector3d input_var(s2, s2, 0.5 * s2);  // u_l, u_r, v (the mean of two rows)
  const auto n = static_cast<double>(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) {
    const double d = disparity[i];
    const double z = k.fx * baseline_m / d;
    const double xn = (left[i].x - k.cx) / k.fx;
    const double yn = (left[i].y - k.cy) / k.fy;
    centre += Eigen::Vector3d(xn * z, yn * z, z) / n;
    // d(x, y, z) / d(u_l, u_r, v) with d = u_l - u_r and dZ/dd = -Z / d.
    const double dz_dd = -z / d;
    Eigen::Matrix3d j;
    j << z / k.fx + xn * dz_dd, -xn * dz_dd, 0.0,  //
        yn * dz_dd, -yn * dz_dd, z / k.fy,         //
        dz_dd, -dz_dd, 0.0;
    cov += j * input_var.asDiagonal() * j.transpose() / (n * n);
  }
  cov += noise.floor_sigma_m * noise.floor_sigma_m * Eigen::Matrix3d::Identity();
  const double range = centre.norm();
  if (range > 0.0) {
    const Eigen::Vector3d ray = centre / range;
    const double sp = range * noise.pose_sigma_deg * M_PI / 180.0;
    cov += sp * sp * (Eigen::Matrix3d::Identity() - ray * ray.transpose());
  }
  return cov;
}

std::optional<Motion> estimateMotion(const std::vector<std::pair<double, Eigen::Vector3d>>& track) {
  if (track.size() < 2) return std::nullopt;
  double tm = 0.0;
  Eigen::Vector3d pm = Eigen::Vector3d::Zero();
  for (const auto& [t, p] : track) {
    tm += t;
    pm += p;
  }
  tm /= static_cast<double>(track.size());
  pm /= static_cast<double>(track.size());
  double stt = 0.0;
  Eigen::Vector3d stp = Eigen::Vector3d::Zero();
  for (const auto& [t, p] : track) {
    stt += (t - tm) * (t - tm);
    stp += (t - tm) * (p - pm);
  }
  if (stt <= 0.0) return std::nullopt;
  const Eigen::Vector3d v = stp / stt;  // least-squares velocity
  Motion m;
  m.speed = v.norm();
  if (m.speed > 0.0) m.direction = v / m.speed;
  return m;
}

}  // namespace avsa::vision
