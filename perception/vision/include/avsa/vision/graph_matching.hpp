#pragma once
// Attributed graphs and inexact subgraph matching (Sect. 6 of the paper, Fig. 7): find all
// copies of a model graph in an image graph by tree search with backtracking, tolerating
// missing image edges at a real-valued cost (EC) and pruning with four similarity tolerances.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::vision {

/// An attributed graph: vertices with positions, undirected edges with lengths and the
/// directions in which they leave their end vertices (the attributes of Sect. 6.1 are derived
/// from these: angles between adjacent edges at a vertex, lengths relative to the longest).
struct AttributedGraph {
  struct Vertex {
    cv::Point2d position;
    int type = 0;  ///< 0 corner, 1 edge maximum, 2 connection point
  };
  struct Edge {
    int a = 0;
    int b = 0;
    double length = 0.0;       ///< pixels (the contour's length)
    double direction_a = 0.0;  ///< radians: the contour's starting direction at a
    double direction_b = 0.0;  ///< at b
  };
  std::vector<Vertex> vertices;
  std::vector<Edge> edges;

  /// A graph of straight edges between the given vertex pairs (model graphs, tests).
  static AttributedGraph fromPolygonEdges(const std::vector<cv::Point2d>& points,
                                          const std::vector<std::pair<int, int>>& edges);
  /// Index of the edge between a and b, or -1.
  [[nodiscard]] int edgeBetween(int a, int b) const;
  [[nodiscard]] double longestEdge() const;
};

struct MatchTolerances {
  double angle_deg = 20.0;          ///< every angle between adjacent edges
  double average_angle_deg = 10.0;  ///< their mean difference
  double ratio = 1.35;              ///< every edge-length ratio: max(r_m / r, r / r_m)
  double average_ratio = 0.15;      ///< mean difference of relative lengths
  double max_missing_cost = 0.0;    ///< total EC of tolerated missing image edges
};

struct GraphMatch {
  std::vector<int> mapping;  ///< model vertex i -> image vertex mapping[i]
  double cost = 0.0;         ///< total EC of the missing edges
  double max_angle_diff_deg = 0.0;
  double avg_angle_diff_deg = 0.0;
  double max_ratio_diff = 1.0;  ///< largest max(r_m / r, r / r_m)
  double avg_ratio_diff = 0.0;  ///< mean |relative length difference|
};

class GraphMatcher {
 public:
  /// `edge_cost[e]`: EC of model edge e missing in the image (default 1 each).
  GraphMatcher(AttributedGraph model, MatchTolerances tolerances,
               std::vector<double> edge_cost = {});

  /// Calls `visit` with every mapping of the model into `image` within the tolerances as the
  /// search finds it (the same set as findAll(), in the same order), storing nothing: the match
  /// is valid during the call only. `visit` returns false to stop the search.
  void forEachMatch(const AttributedGraph& image,
                    const std::function<bool(const GraphMatch&)>& visit) const;
  /// Every mapping of the model into `image` within the tolerances (automorphic copies
  /// included: a square maps in 8 ways).
  [[nodiscard]] std::vector<GraphMatch> findAll(const AttributedGraph& image) const;
  /// One match per distinct set of image vertices (the best of its automorphic mappings).
  [[nodiscard]] std::vector<GraphMatch> findCopies(const AttributedGraph& image) const;
  [[nodiscard]] const AttributedGraph& model() const { return model_; }

 private:
  AttributedGraph model_;
  MatchTolerances tol_;
  std::vector<double> edge_cost_;
};

}  // namespace avsa::vision
