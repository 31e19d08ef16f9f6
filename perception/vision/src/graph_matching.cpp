#include "avsa/vision/graph_matching.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "avsa/common/error.hpp"

namespace avsa::vision {
namespace {

double angleBetween(double a, double b) {
  // Unsigned angle between two directions (atan2 values, -pi..pi), 0..180 degrees.
  double d = std::abs(a - b);
  if (d > M_PI) d = 2.0 * M_PI - d;
  return d * (180.0 / M_PI);
}

/// Direction in which edge e leaves vertex v.
double leaving(const AttributedGraph::Edge& e, int v) {
  return e.a == v ? e.direction_a : e.direction_b;
}

}  // namespace

AttributedGraph AttributedGraph::fromPolygonEdges(const std::vector<cv::Point2d>& points,
                                                  const std::vector<std::pair<int, int>>& edges) {
  AttributedGraph g;
  for (const auto& p : points) g.vertices.push_back({p, 0});
  for (const auto& [a, b] : edges) {
    const cv::Point2d d = points[static_cast<std::size_t>(b)] - points[static_cast<std::size_t>(a)];
    g.edges.push_back({a, b, std::hypot(d.x, d.y), std::atan2(d.y, d.x), std::atan2(-d.y, -d.x)});
  }
  return g;
}

int AttributedGraph::edgeBetween(int a, int b) const {
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if ((edges[i].a == a && edges[i].b == b) || (edges[i].a == b && edges[i].b == a))
      return static_cast<int>(i);
  }
  return -1;
}

double AttributedGraph::longestEdge() const {
  double m = 0.0;
  for (const auto& e : edges) m = std::max(m, e.length);
  return m;
}

GraphMatcher::GraphMatcher(AttributedGraph model, MatchTolerances tolerances,
                           std::vector<double> edge_cost)
    : model_(std::move(model)), tol_(tolerances), edge_cost_(std::move(edge_cost)) {
  if (model_.vertices.empty()) throw Error("graph matcher: the model graph has no vertices");
  if (edge_cost_.empty()) edge_cost_.assign(model_.edges.size(), 1.0);
  if (edge_cost_.size() != model_.edges.size())
    throw Error("graph matcher: one edge cost per model edge expected");
}

namespace {

/// Model vertices in search order over the edges not in `missing`: breadth first, so that
/// every vertex after the first of its component is adjacent to one already placed.
std::vector<int> searchOrder(const AttributedGraph& model, const std::vector<char>& missing) {
  std::vector<int> order;
  std::vector<bool> seen(model.vertices.size(), false);
  for (std::size_t start = 0; start < model.vertices.size(); ++start) {
    if (seen[start]) continue;
    std::vector<int> queue = {static_cast<int>(start)};
    seen[start] = true;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      order.push_back(queue[q]);
      for (std::size_t e = 0; e < model.edges.size(); ++e) {
        if (missing[e]) continue;
        const auto& me = model.edges[e];
        for (const int n : {me.a == queue[q] ? me.b : -1, me.b == queue[q] ? me.a : -1}) {
          if (n >= 0 && !seen[static_cast<std::size_t>(n)]) {
            seen[static_cast<std::size_t>(n)] = true;
            queue.push_back(n);
          }
        }
      }
    }
  }
  return order;
}

/// Adjacency of an image graph, built once for all the searches on it.
struct ImageIndex {
  explicit ImageIndex(const AttributedGraph& image)
      : n(static_cast<int>(image.vertices.size())),
        edge(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), -1),
        neighbours(static_cast<std::size_t>(n)) {
    for (std::size_t i = 0; i < image.edges.size(); ++i) {
      const int a = image.edges[i].a;
      const int b = image.edges[i].b;
      edge[at(a, b)] = static_cast<int>(i);
      edge[at(b, a)] = static_cast<int>(i);
      neighbours[static_cast<std::size_t>(a)].push_back(b);
      neighbours[static_cast<std::size_t>(b)].push_back(a);
    }
  }
  [[nodiscard]] std::size_t at(int a, int b) const {
    return static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b);
  }
  int n;
  std::vector<int> edge;  ///< n x n: the image edge between two vertices, or -1
  std::vector<std::vector<int>> neighbours;
};

/// The tree search of Fig. 7 with backtracking for one set of missing model edges (EC): those
/// must be absent from the image, every other present. In place: one mapping array, extended
/// and undone, the running differences passed down by value, each match reported through one
/// reused GraphMatch (no allocation per node or per match).
class MatchSearch {
 public:
  MatchSearch(const AttributedGraph& model, const AttributedGraph& image, const ImageIndex& index,
              const MatchTolerances& tol, const std::vector<double>& edge_cost,
              std::vector<char> missing, const std::function<bool(const GraphMatch&)>& visit,
              GraphMatch& scratch)
      : model_(model),
        image_(image),
        index_(index),
        tol_(tol),
        edge_cost_(edge_cost),
        missing_(std::move(missing)),
        order_(searchOrder(model, missing_)),
        nm_(static_cast<int>(model.vertices.size())),
        ni_(static_cast<int>(image.vertices.size())),
        pos_(static_cast<std::size_t>(nm_)),
        back_(static_cast<std::size_t>(nm_)),
        present_link_(static_cast<std::size_t>(nm_), -1),
        incident_(static_cast<std::size_t>(nm_)),
        map_(static_cast<std::size_t>(nm_), -1),
        used_(static_cast<std::size_t>(ni_), 0),
        model_longest_(model.longestEdge()),
        visit_(visit),
        scratch_(scratch) {
    for (int k = 0; k < nm_; ++k)
      pos_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = k;
    // For each search position, the model edges to earlier vertices and their total EC.
    for (std::size_t e = 0; e < model.edges.size(); ++e) {
      const auto& me = model.edges[e];
      const int later =
          pos_[static_cast<std::size_t>(me.a)] > pos_[static_cast<std::size_t>(me.b)] ? me.a : me.b;
      const int earlier = later == me.a ? me.b : me.a;
      const auto at = static_cast<std::size_t>(pos_[static_cast<std::size_t>(later)]);
      back_[at].emplace_back(static_cast<int>(e), earlier);
      if (!missing_[e] && present_link_[at] < 0) present_link_[at] = earlier;
      incident_[static_cast<std::size_t>(me.a)].push_back(static_cast<int>(e));
      if (me.b != me.a) incident_[static_cast<std::size_t>(me.b)].push_back(static_cast<int>(e));
    }
  }

  /// Runs the search; false when the visitor stopped it.
  bool run() {
    if (ni_ < nm_) return true;
    for (std::size_t e = 0; e < model_.edges.size(); ++e) {
      if (missing_[e]) cost_ += edge_cost_[e];
    }
    // Fig. 7, lines 2-11: every image vertex can be the first model vertex.
    for (int v = 0; v < ni_ && !stopped_; ++v) {
      map_[static_cast<std::size_t>(order_[0])] = v;
      used_[static_cast<std::size_t>(v)] = 1;
      place(1, Acc{});
      used_[static_cast<std::size_t>(v)] = 0;
    }
    return !stopped_;
  }

 private:
  struct Acc {
    double angle_sum = 0.0;
    int angle_count = 0;
    double angle_max = 0.0;
    double ratio_max = 1.0;
    int ref_model_edge = -1;  // the first matched edge: lengths are compared relative to it
    int ref_image_edge = -1;
  };

  [[nodiscard]] int imageEdge(int a, int b) const { return index_.edge[index_.at(a, b)]; }
  [[nodiscard]] int mapped(int model_vertex) const {
    return map_[static_cast<std::size_t>(model_vertex)];
  }

  void place(int depth, const Acc& acc) {  // lines 12-30
    if (depth == nm_) {
      complete(acc);
      return;
    }
    const int mv = order_[static_cast<std::size_t>(depth)];  // the model vertex to place
    // Candidates (lines 27-30): the image neighbours of a placed vertex it must be joined to;
    // any vertex where it starts a part of the model that the missing edges cut off.
    const int link = present_link_[static_cast<std::size_t>(depth)];
    if (link >= 0) {
      for (int iv : index_.neighbours[static_cast<std::size_t>(mapped(link))]) {
        if (stopped_) return;
        tryVertex(depth, mv, iv, acc);
      }
    } else {
      for (int iv = 0; iv < ni_ && !stopped_; ++iv) tryVertex(depth, mv, iv, acc);
    }
  }

  void tryVertex(int depth, int mv, int iv, const Acc& acc) {
    if (used_[static_cast<std::size_t>(iv)]) return;
    Acc n = acc;
    map_[static_cast<std::size_t>(mv)] = iv;
    // Edges to every placed model vertex: present (check ratio) or missing (cost).
    for (const auto& [ei, other] : back_[static_cast<std::size_t>(depth)]) {
      const auto e = static_cast<std::size_t>(ei);
      const int ie = imageEdge(iv, mapped(other));
      if ((ie < 0) != (missing_[e] != 0)) return;  // present where it must be, absent elsewhere
      if (ie < 0) continue;
      if (n.ref_model_edge < 0) {
        n.ref_model_edge = ei;
        n.ref_image_edge = ie;
        continue;
      }
      // The ratio of this edge to the first, model against image.
      const double rm =
          model_.edges[e].length / model_.edges[static_cast<std::size_t>(n.ref_model_edge)].length;
      const double ri = image_.edges[static_cast<std::size_t>(ie)].length /
                        image_.edges[static_cast<std::size_t>(n.ref_image_edge)].length;
      const double dr = std::max(rm / ri, ri / rm);
      n.ratio_max = std::max(n.ratio_max, dr);
      if (dr > tol_.ratio) return;
    }
    // Angles (Sect. 6.1) at every placed vertex between pairs of matched edges: the model's
    // angle against the image's.
    for (const int e1 : incident_[static_cast<std::size_t>(mv)]) {
      const auto& m1 = model_.edges[static_cast<std::size_t>(e1)];
      const int other1 = m1.a == mv ? m1.b : m1.a;
      if (pos_[static_cast<std::size_t>(other1)] >= depth) continue;
      const int i1 = imageEdge(iv, mapped(other1));
      if (i1 < 0) continue;
      // At both ends of the new edge, pair it with every other matched edge there.
      for (const int at : {mv, other1}) {
        const int ia = mapped(at);
        for (const int e2 : incident_[static_cast<std::size_t>(at)]) {
          if (e2 == e1) continue;
          const auto& m2 = model_.edges[static_cast<std::size_t>(e2)];
          const int far = m2.a == at ? m2.b : m2.a;
          if (far != mv && pos_[static_cast<std::size_t>(far)] >= depth) continue;
          const int i2 = imageEdge(ia, mapped(far));
          if (i2 < 0) continue;
          const double am = angleBetween(leaving(m1, at), leaving(m2, at));
          const double ai = angleBetween(leaving(image_.edges[static_cast<std::size_t>(i1)], ia),
                                         leaving(image_.edges[static_cast<std::size_t>(i2)], ia));
          const double d = std::abs(am - ai);
          n.angle_max = std::max(n.angle_max, d);
          n.angle_sum += d;
          ++n.angle_count;
          if (d > tol_.angle_deg) return;  // line 18: the pruning that makes the search fast
        }
      }
    }
    used_[static_cast<std::size_t>(iv)] = 1;
    place(depth + 1, n);
    used_[static_cast<std::size_t>(iv)] = 0;
  }

  void complete(const Acc& acc) {
    // Line 15: maximum and average length differences. A missing edge counts with the
    // distance of its end vertices.
    double image_longest = 0.0;
    lengths_.clear();
    for (const auto& me : model_.edges) {
      const int ia = mapped(me.a);
      const int ib = mapped(me.b);
      const int ie = imageEdge(ia, ib);
      const cv::Point2d d = image_.vertices[static_cast<std::size_t>(ia)].position -
                            image_.vertices[static_cast<std::size_t>(ib)].position;
      lengths_.push_back(ie >= 0 ? image_.edges[static_cast<std::size_t>(ie)].length
                                 : std::sqrt(d.x * d.x + d.y * d.y));
      image_longest = std::max(image_longest, lengths_.back());
    }
    double diff = 0.0;
    for (std::size_t e = 0; e < model_.edges.size(); ++e) {
      diff += std::abs(lengths_[e] / std::max(image_longest, 1e-12) -
                       model_.edges[e].length / std::max(model_longest_, 1e-12));
    }
    const double avg_ratio =
        model_.edges.empty() ? 0.0 : diff / static_cast<double>(model_.edges.size());
    const double avg_angle = acc.angle_count > 0 ? acc.angle_sum / acc.angle_count : 0.0;
    if (avg_ratio > tol_.average_ratio || avg_angle > tol_.average_angle_deg) return;
    scratch_.mapping.assign(map_.begin(), map_.end());  // keeps its capacity: no allocation
    scratch_.cost = cost_;
    scratch_.max_angle_diff_deg = acc.angle_max;
    scratch_.avg_angle_diff_deg = avg_angle;
    scratch_.max_ratio_diff = acc.ratio_max;
    scratch_.avg_ratio_diff = avg_ratio;
    if (!visit_(scratch_)) stopped_ = true;
  }

  const AttributedGraph& model_;
  const AttributedGraph& image_;
  const ImageIndex& index_;
  const MatchTolerances& tol_;
  const std::vector<double>& edge_cost_;
  std::vector<char> missing_;  ///< per model edge: must be absent from the image
  std::vector<int> order_;
  int nm_;
  int ni_;
  std::vector<int> pos_;  ///< model vertex -> its position in the search order
  std::vector<std::vector<std::pair<int, int>>> back_;  ///< per position: (edge, earlier vertex)
  std::vector<int> present_link_;  ///< per position: a placed vertex it is joined to, or -1
  std::vector<std::vector<int>> incident_;  ///< model vertex -> its edges
  std::vector<int> map_;
  std::vector<char> used_;
  std::vector<double> lengths_;
  double model_longest_;
  double cost_ = 0.0;  ///< EC of the missing edges
  const std::function<bool(const GraphMatch&)>& visit_;
  GraphMatch& scratch_;
  bool stopped_ = false;
};

}  // namespace

void GraphMatcher::forEachMatch(const AttributedGraph& image,
                                const std::function<bool(const GraphMatch&)>& visit) const {
  // One search per set of missing model edges within the EC bound (the empty set first): each
  // mapping is found once, by the set of edges it lacks, and every search prunes with the edges
  // it must find.
  const ImageIndex index(image);
  GraphMatch scratch;
  std::vector<char> missing(model_.edges.size(), 0);
  const std::function<bool(std::size_t, double)> subsets = [&](std::size_t from, double cost) {
    if (!MatchSearch(model_, image, index, tol_, edge_cost_, missing, visit, scratch).run())
      return false;
    for (std::size_t e = from; e < model_.edges.size(); ++e) {
      if (cost + edge_cost_[e] > tol_.max_missing_cost) continue;
      missing[e] = 1;
      const bool go_on = subsets(e + 1, cost + edge_cost_[e]);
      missing[e] = 0;
      if (!go_on) return false;
    }
    return true;
  };
  subsets(0, 0.0);
}

std::vector<GraphMatch> GraphMatcher::findAll(const AttributedGraph& image) const {
  std::vector<GraphMatch> found;
  forEachMatch(image, [&](const GraphMatch& m) {
    found.push_back(m);
    return true;
  });
  return found;
}

std::vector<GraphMatch> GraphMatcher::findCopies(const AttributedGraph& image) const {
  // Streamed: only the best mapping of each vertex set is kept.
  std::map<std::set<int>, GraphMatch> best;
  const auto score = [](const GraphMatch& g) {
    return g.cost * 1e3 + g.avg_angle_diff_deg + 100.0 * g.avg_ratio_diff;
  };
  forEachMatch(image, [&](const GraphMatch& m) {
    std::set<int> key(m.mapping.begin(), m.mapping.end());
    const auto it = best.find(key);
    if (it == best.end()) {
      best.emplace(std::move(key), m);
    } else if (score(m) < score(it->second)) {
      it->second = m;
    }
    return true;
  });
  std::vector<GraphMatch> out;
  out.reserve(best.size());
  for (auto& [k, m] : best) out.push_back(std::move(m));
  return out;
}

}  // namespace avsa::vision
