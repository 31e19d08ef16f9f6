#pragma once
// Recognition of a visual cluster with the knowledge base's shapes (Sect. 6.4, 8.3).
#include <optional>
#include <string>
#include <vector>

#include "avsa/attention/knowledge.hpp"
#include "avsa/attention/observations.hpp"
#include "avsa/vision/graph_matching.hpp"

namespace avsa::attention {

/// Corners in order around their centroid (a simple polygon for convex clusters).
std::vector<cv::Point2d> orderedAroundCentroid(std::vector<cv::Point2d> pts);

/// Recognition of a visual cluster against the knowledge base's shapes.
class ShapeRecognizer {
 public:
  virtual ~ShapeRecognizer() = default;
  /// The matching shape's name, or nothing.
  virtual std::optional<std::string> recognise(const VisualObservation& o,
                                               const KnowledgeBase& kb) = 0;
};

/// Compares the cluster's corner polygon with each shape model by corner count and interior
/// angles (invariant to translation, rotation and scale), within `angle_tolerance_deg`. The
/// graph matcher of the vision issue (Sect. 6) takes its place where it is available.
class PolygonShapeRecognizer final : public ShapeRecognizer {
 public:
  explicit PolygonShapeRecognizer(double angle_tolerance_deg = 15.0) : tol_(angle_tolerance_deg) {}
  std::optional<std::string> recognise(const VisualObservation& o,
                                       const KnowledgeBase& kb) override;
  [[nodiscard]] int calls() const { return calls_; }

 private:
  double tol_;
  int calls_ = 0;
};

/// Recognition by inexact graph matching (Sect. 6, vision::GraphMatcher): the cluster's corners
/// as a closed polygon graph against each shape model's graph, within the match tolerances.
class GraphShapeRecognizer final : public ShapeRecognizer {
 public:
  explicit GraphShapeRecognizer(vision::MatchTolerances tolerances = {}) : tol_(tolerances) {}
  std::optional<std::string> recognise(const VisualObservation& o,
                                       const KnowledgeBase& kb) override;
  [[nodiscard]] int calls() const { return calls_; }

 private:
  vision::MatchTolerances tol_;
  int calls_ = 0;
};

}  // namespace avsa::attention
