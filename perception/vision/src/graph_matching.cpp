#include "avsa/vision/graph_matching.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "avsa/robot/error.hpp"

namespace avsa::vision {
namespace {

double angleBetween(double a, double b) {
  // Unsigned angle between two directions, 0..180 degrees.
  return std::abs(std::remainder(a - b, 2.0 * M_PI)) * 180.0 / M_PI;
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
  // Search order: breadth first from vertex 0, so that every vertex after the first of its
  // component is adjacent to one already placed (its angles can be evaluated at once).
  std::vector<bool> seen(model_.vertices.size(), false);
  for (std::size_t start = 0; start < model_.vertices.size(); ++start) {
    if (seen[start]) continue;
    std::vector<int> queue = {static_cast<int>(start)};
    seen[start] = true;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      order_.push_back(queue[q]);
      for (const auto& e : model_.edges) {
        for (const int n : {e.a == queue[q] ? e.b : -1, e.b == queue[q] ? e.a : -1}) {
          if (n >= 0 && !seen[static_cast<std::size_t>(n)]) {
            seen[static_cast<std::size_t>(n)] = true;
            queue.push_back(n);
          }
        }
      }
    }
  }
}

std::vector<GraphMatch> GraphMatcher::findAll(const AttributedGraph& image) const {
  const int nm = static_cast<int>(model_.vertices.size());
  const int ni = static_cast<int>(image.vertices.size());
  std::vector<GraphMatch> out;
  if (ni < nm) return out;
  // Adjacency lookups for the image.
  std::vector<std::vector<int>> edge_index(static_cast<std::size_t>(ni),
                                           std::vector<int>(static_cast<std::size_t>(ni), -1));
  for (std::size_t i = 0; i < image.edges.size(); ++i) {
    edge_index[static_cast<std::size_t>(image.edges[i].a)]
              [static_cast<std::size_t>(image.edges[i].b)] = static_cast<int>(i);
    edge_index[static_cast<std::size_t>(image.edges[i].b)]
              [static_cast<std::size_t>(image.edges[i].a)] = static_cast<int>(i);
  }
  // For each model vertex position in the order, the model edges to earlier vertices.
  std::vector<int> pos(static_cast<std::size_t>(nm));
  for (int k = 0; k < nm; ++k)
    pos[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = k;

  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(ni));
  for (const auto& e : image.edges) {
    neighbours[static_cast<std::size_t>(e.a)].push_back(e.b);
    neighbours[static_cast<std::size_t>(e.b)].push_back(e.a);
  }
  // For each search position, the model edges to earlier vertices and their total EC.
  std::vector<std::vector<std::pair<int, int>>> back(
      static_cast<std::size_t>(nm));  // (edge, other)
  std::vector<double> back_cost(static_cast<std::size_t>(nm), 0.0);
  for (std::size_t e = 0; e < model_.edges.size(); ++e) {
    const auto& me = model_.edges[e];
    const int later =
        pos[static_cast<std::size_t>(me.a)] > pos[static_cast<std::size_t>(me.b)] ? me.a : me.b;
    const int earlier = later == me.a ? me.b : me.a;
    back[static_cast<std::size_t>(pos[static_cast<std::size_t>(later)])].emplace_back(
        static_cast<int>(e), earlier);
    back_cost[static_cast<std::size_t>(pos[static_cast<std::size_t>(later)])] += edge_cost_[e];
  }

  struct State {
    int depth = 0;  // vertices placed
    std::vector<int> map;
    std::vector<char> used;
    double cost = 0.0;
    double angle_sum = 0.0;
    int angle_count = 0;
    double angle_max = 0.0;
    double ratio_max = 1.0;
    int ref_model_edge = -1;  // the first matched edge: lengths are compared relative to it
    int ref_image_edge = -1;
  };
  std::vector<State> stack;
  // Fig. 7, lines 2-11: every image vertex can be the first model vertex.
  for (int v = ni - 1; v >= 0; --v) {
    State s;
    s.depth = 1;
    s.map.assign(static_cast<std::size_t>(nm), -1);
    s.used.assign(static_cast<std::size_t>(ni), 0);
    s.map[static_cast<std::size_t>(order_[0])] = v;
    s.used[static_cast<std::size_t>(v)] = 1;
    stack.push_back(std::move(s));
  }
  const double model_longest = model_.longestEdge();
  while (!stack.empty()) {  // lines 12-30
    State s = std::move(stack.back());
    stack.pop_back();
    if (s.depth == nm) {  // line 14: a match; line 15: maximum and average length differences
      // Length of the image counterpart of each model edge; a missing edge counts with the
      // distance of its end vertices.
      std::vector<double> lengths;
      for (const auto& me : model_.edges) {
        const auto ia = static_cast<std::size_t>(s.map[static_cast<std::size_t>(me.a)]);
        const auto ib = static_cast<std::size_t>(s.map[static_cast<std::size_t>(me.b)]);
        const int ie = edge_index[ia][ib];
        const cv::Point2d d = image.vertices[ia].position - image.vertices[ib].position;
        lengths.push_back(ie >= 0 ? image.edges[static_cast<std::size_t>(ie)].length
                                  : std::hypot(d.x, d.y));
      }
      const double image_longest =
          lengths.empty() ? 0.0 : *std::max_element(lengths.begin(), lengths.end());
      double diff = 0.0;
      for (std::size_t e = 0; e < model_.edges.size(); ++e) {
        diff += std::abs(lengths[e] / std::max(image_longest, 1e-12) -
                         model_.edges[e].length / std::max(model_longest, 1e-12));
      }
      const double avg_ratio =
          model_.edges.empty() ? 0.0 : diff / static_cast<double>(model_.edges.size());
      const double avg_angle = s.angle_count > 0 ? s.angle_sum / s.angle_count : 0.0;
      if (avg_ratio <= tol_.average_ratio && avg_angle <= tol_.average_angle_deg) {
        out.push_back({s.map, s.cost, s.angle_max, avg_angle, s.ratio_max, avg_ratio});
      }
      continue;
    }
    const int mv = order_[static_cast<std::size_t>(s.depth)];  // the model vertex to place
    const auto& links = back[static_cast<std::size_t>(s.depth)];
    // Candidates: if not every edge to a placed vertex may be missing, the vertex must neighbour
    // the image vertex of one of them; otherwise any unused vertex (lines 27-30).
    std::vector<int> candidates;
    if (!links.empty() &&
        s.cost + back_cost[static_cast<std::size_t>(s.depth)] > tol_.max_missing_cost) {
      std::vector<char> seen(static_cast<std::size_t>(ni), 0);
      for (const auto& [e, other] : links) {
        for (int c : neighbours[static_cast<std::size_t>(s.map[static_cast<std::size_t>(other)])]) {
          if (!seen[static_cast<std::size_t>(c)]) {
            seen[static_cast<std::size_t>(c)] = 1;
            candidates.push_back(c);
          }
        }
      }
      std::sort(candidates.rbegin(), candidates.rend());
    } else {
      for (int iv = ni - 1; iv >= 0; --iv) candidates.push_back(iv);
    }
    for (const int iv : candidates) {
      if (s.used[static_cast<std::size_t>(iv)]) continue;
      State n = s;
      n.map[static_cast<std::size_t>(mv)] = iv;
      n.used[static_cast<std::size_t>(iv)] = 1;
      bool ok = true;
      // Edges to every placed model vertex: present (check ratio, angles) or missing (cost).
      for (const auto& [ei, other] : links) {
        if (!ok) break;
        const auto e = static_cast<std::size_t>(ei);
        const auto& me = model_.edges[e];
        const int ie = edge_index[static_cast<std::size_t>(iv)]
                                 [static_cast<std::size_t>(n.map[static_cast<std::size_t>(other)])];
        if (ie < 0) {
          n.cost += edge_cost_[e];
          ok = n.cost <= tol_.max_missing_cost;
          continue;
        }
        const auto& edge = image.edges[static_cast<std::size_t>(ie)];
        if (n.ref_model_edge < 0) {
          n.ref_model_edge = static_cast<int>(e);
          n.ref_image_edge = ie;
        } else {  // the ratio of this edge to the first, model against image
          const double rm =
              me.length / model_.edges[static_cast<std::size_t>(n.ref_model_edge)].length;
          const double ri =
              edge.length / image.edges[static_cast<std::size_t>(n.ref_image_edge)].length;
          const double dr = std::max(rm / ri, ri / rm);
          n.ratio_max = std::max(n.ratio_max, dr);
          ok = dr <= tol_.ratio;
        }
      }
      // Angles (Sect. 6.1) at every placed vertex between pairs of matched edges: compare the
      // model's angle with the image's.
      if (ok) {
        for (std::size_t e1 = 0; e1 < model_.edges.size() && ok; ++e1) {
          const auto& m1 = model_.edges[e1];
          if (m1.a != mv && m1.b != mv) continue;
          const int other1 = m1.a == mv ? m1.b : m1.a;
          if (pos[static_cast<std::size_t>(other1)] >= s.depth) continue;
          const int i1 =
              edge_index[static_cast<std::size_t>(iv)]
                        [static_cast<std::size_t>(n.map[static_cast<std::size_t>(other1)])];
          if (i1 < 0) continue;
          // At both ends of the new edge, pair it with every other matched edge there.
          for (const int at : {mv, other1}) {
            for (std::size_t e2 = 0; e2 < model_.edges.size() && ok; ++e2) {
              if (e2 == e1) continue;
              const auto& m2 = model_.edges[e2];
              if (m2.a != at && m2.b != at) continue;
              const int far = m2.a == at ? m2.b : m2.a;
              if (far != mv && pos[static_cast<std::size_t>(far)] >= s.depth) continue;
              const int ia = n.map[static_cast<std::size_t>(at)];
              const int i2 =
                  edge_index[static_cast<std::size_t>(ia)]
                            [static_cast<std::size_t>(n.map[static_cast<std::size_t>(far)])];
              if (i2 < 0) continue;
              const double am = angleBetween(leaving(m1, at), leaving(m2, at));
              const double ai =
                  angleBetween(leaving(image.edges[static_cast<std::size_t>(i1)], ia),
                               leaving(image.edges[static_cast<std::size_t>(i2)], ia));
              const double d = std::abs(am - ai);
              n.angle_max = std::max(n.angle_max, d);
              n.angle_sum += d;
              ++n.angle_count;
              ok = d <= tol_.angle_deg;  // line 18: the pruning that makes the search fast
            }
          }
        }
      }
      if (!ok) continue;
      n.depth = s.depth + 1;
      stack.push_back(std::move(n));
    }
  }
  return out;
}

std::vector<GraphMatch> GraphMatcher::findCopies(const AttributedGraph& image) const {
  std::map<std::set<int>, GraphMatch> best;
  for (auto& m : findAll(image)) {
    std::set<int> key(m.mapping.begin(), m.mapping.end());
    const auto it = best.find(key);
    const auto score = [](const GraphMatch& g) {
      return g.cost * 1e3 + g.avg_angle_diff_deg + 100.0 * g.avg_ratio_diff;
    };
    if (it == best.end() || score(m) < score(it->second)) best[key] = m;
  }
  std::vector<GraphMatch> out;
  for (auto& [k, m] : best) out.push_back(m);
  return out;
}

}  // namespace avsa::vision
