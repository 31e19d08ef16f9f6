// Shape recognition of a visual cluster: by interior angles, or by inexact graph matching
// (Sect. 6.4).
#include "avsa/attention/recognizer.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::attention {
namespace {

/// Interior angles (degrees) of a polygon, sorted: invariant to translation, rotation, scale.
std::vector<double> interiorAngles(const std::vector<cv::Point2d>& poly) {
  std::vector<double> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d a = poly[(i + n - 1) % n] - poly[i];
    const cv::Point2d b = poly[(i + 1) % n] - poly[i];
    const double cosang = a.dot(b) / std::max(1e-12, std::hypot(a.x, a.y) * std::hypot(b.x, b.y));
    out.push_back(std::acos(std::clamp(cosang, -1.0, 1.0)) * 180.0 / M_PI);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<cv::Point2d> orderedAroundCentroid(std::vector<cv::Point2d> pts) {
  cv::Point2d c(0, 0);
  for (const auto& p : pts) c += p;
  c *= 1.0 / std::max<std::size_t>(1, pts.size());
  std::sort(pts.begin(), pts.end(), [&](const cv::Point2d& a, const cv::Point2d& b) {
    return std::atan2(a.y - c.y, a.x - c.x) < std::atan2(b.y - c.y, b.x - c.x);
  });
  return pts;
}

std::optional<std::string> PolygonShapeRecognizer::recognise(const VisualObservation& o,
                                                             const KnowledgeBase& kb) {
  ++calls_;
  const auto seen = interiorAngles(orderedAroundCentroid(o.corners_left));
  std::optional<std::string> best;
  double best_err = 1e300;
  for (const auto& m : kb.shapes()) {
    if (m.vertices.size() != o.corners_left.size()) continue;
    const auto model = interiorAngles(m.vertices);
    double worst = 0.0;
    for (std::size_t i = 0; i < model.size(); ++i)
      worst = std::max(worst, std::abs(model[i] - seen[i]));
    if (worst <= tol_ && worst < best_err) {
      best_err = worst;
      best = m.name;
    }
  }
  return best;
}

std::optional<std::string> GraphShapeRecognizer::recognise(const VisualObservation& o,
                                                           const KnowledgeBase& kb) {
  ++calls_;
  if (o.corners_left.size() < 3) return std::nullopt;
  const auto corners = orderedAroundCentroid(o.corners_left);
  std::vector<std::pair<int, int>> ring;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    ring.emplace_back(static_cast<int>(i), static_cast<int>((i + 1) % corners.size()));
  }
  const auto image = vision::AttributedGraph::fromPolygonEdges(corners, ring);
  std::optional<std::string> best;
  double best_diff = 1e300;
  for (const auto& m : kb.shapes()) {
    const auto model = vision::AttributedGraph::fromPolygonEdges(m.vertices, m.edges);
    for (const auto& match : vision::GraphMatcher(model, tol_).findCopies(image)) {
      // A model must explain the whole cluster, not a part of it.
      if (match.mapping.size() != corners.size()) continue;
      if (match.avg_angle_diff_deg < best_diff) {
        best_diff = match.avg_angle_diff_deg;
        best = m.name;
      }
    }
  }
  return best;
}

}  // namespace avsa::attention
