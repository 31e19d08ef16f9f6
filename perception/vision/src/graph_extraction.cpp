#include "avsa/vision/graph_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace avsa::vision {
namespace {

// The eight neighbours in Freeman order (0 = +x, counter-clockwise with y pointing down).
const cv::Point kDirs[8] = {{1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}, {0, 1}, {1, 1}};

int dirIndex(cv::Point d) {
  for (int i = 0; i < 8; ++i) {
    if (kDirs[i] == d) return i;
  }
  return -1;
}

struct Vertex {
  cv::Point2d position;
  cv::Point pixel;
  int type = 0;
};

class Extractor {
 public:
  Extractor(const CellModelResult& cells, const CellModelParameters& cp,
            const GraphExtractionParameters& p)
      : c_(cells.c_avg),
        p_(p),
        connect_(p.connect_sigmas * cp.sigmaAverage()),
        near_(3.0 * cp.sigma(cp.scales - 1)),
        owner_(cells.c_avg.size(), CV_32S, cv::Scalar(-1)),
        visited_(cells.c_avg.size(), CV_32S, cv::Scalar(0)),
        head_(cells.c_avg.size(), CV_32S, cv::Scalar(-1)) {
    for (const auto& k : cells.corners) {
      addVertex({k.x, k.y},
                {static_cast<int>(std::lround(k.x)), static_cast<int>(std::lround(k.y))}, 0);
    }
    // Local edge maxima (Sect. 5.1): strict 8-neighbourhood maxima of C_avg^all above T_C,
    // away from the corners (whose own neighbourhoods they would duplicate).
    for (int y = 1; y < c_.rows - 1; ++y) {
      for (int x = 1; x < c_.cols - 1; ++x) {
        const float v = c_.at<float>(y, x);
        if (v <= p_.edge_threshold || owner_.at<int>(y, x) >= 0) continue;
        bool max = true;
        for (const auto& d : kDirs) max = max && v > c_.at<float>(y + d.y, x + d.x);
        if (!max || nearCorner({x, y}, 3.0)) continue;
        addVertex({static_cast<double>(x), static_cast<double>(y)}, {x, y}, 1);
      }
    }
  }

  ExtractedGraph run() {
    std::vector<Contour> contours;
    // Fig. 4, lines 4-7: from every local edge maximum in its two opposite best directions.
    for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
      if (vertices_[static_cast<std::size_t>(v)].type != 1) continue;
      const cv::Point m = vertices_[static_cast<std::size_t>(v)].pixel;
      // The opposite pair of neighbours with the largest sum: the ridge's direction. (The
      // single strongest neighbour can lie across a ridge two pixels wide, where an edge falls
      // on a pixel boundary, and send both contours off it.)
      int best = 0;
      for (int i = 1; i < 4; ++i) {
        if (at(m + kDirs[i]) + at(m + kDirs[i + 4]) > at(m + kDirs[best]) + at(m + kDirs[best + 4]))
          best = i;
      }
      for (int i : {best, best + 4}) follow(v, i, contours);
    }
    // Lines 8-11: from every corner in all eight directions.
    for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
      if (vertices_[static_cast<std::size_t>(v)].type != 0) continue;
      for (int i = 0; i < 8; ++i) follow(v, i, contours);
    }
    contours = removeDoubles(std::move(contours));                  // line 12
    contours = removeDoubles(connectCorners(std::move(contours)));  // lines 13-16
    contours = contractNearMaxima(std::move(contours));
    contours = dissolveEdgeMaxima(std::move(contours));
    return build(std::move(contours));  // line 17
  }

 private:
  float at(cv::Point p) const {
    if (p.x < 0 || p.y < 0 || p.x >= c_.cols || p.y >= c_.rows) return -1.0f;
    return c_.at<float>(p);
  }

  bool nearCorner(cv::Point p, double r) const {
    for (const auto& v : vertices_) {
      if (v.type == 0 && std::hypot(v.position.x - p.x, v.position.y - p.y) <= r) return true;
    }
    return false;
  }

  int addVertex(cv::Point2d pos, cv::Point px, int type) {
    const int id = static_cast<int>(vertices_.size());
    vertices_.push_back({pos, px, type});
    const int r = p_.capture_radius;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const cv::Point q = px + cv::Point(dx, dy);
        if (q.x >= 0 && q.y >= 0 && q.x < owner_.cols && q.y < owner_.rows && owner_.at<int>(q) < 0)
          owner_.at<int>(q) = id;
      }
    }
    return id;
  }

  /// Fig. 5: from vertex v, first step in direction d; each step takes the strongest of the
  /// neighbours at 135, 180 and 225 degrees; stops at the border, on revisiting, below T, or on
  /// reaching another vertex; a free end is kept only if longer than L.
  void follow(int v, int d, std::vector<Contour>& out) {
    const cv::Point start = vertices_[static_cast<std::size_t>(v)].pixel;
    std::vector<cv::Point> seg = {start};
    // Pixels of this contour carry this call's stamp (a set per call cost a third of the time
    // on textured images).
    const int stamp = ++stamp_;
    visited_.at<int>(start) = stamp;
    cv::Point pp = start;
    cv::Point p = start + kDirs[d];
    int end = -1;
    while (true) {
      if (at(p) < 0.0f) break;  // border
      if (visited_.at<int>(p) == stamp) break;
      if (at(p) < p_.stop_threshold) break;
      const int o = owner_.at<int>(p);
      seg.push_back(p);
      visited_.at<int>(p) = stamp;
      // Another vertex ends the contour; so does the start vertex once the contour has gone
      // round: a closed chain (the bowl of a P) from an edge maximum back to itself.
      if (o >= 0 && (o != v || seg.size() > static_cast<std::size_t>(4 * p_.capture_radius + 8))) {
        end = o;
        break;
      }
      const int dir = dirIndex(p - pp);
      cv::Point best = p + kDirs[dir];
      for (int turn : {1, 7}) {
        const cv::Point q = p + kDirs[(dir + turn) % 8];
        if (at(q) > at(best)) best = q;
      }
      pp = p;
      p = best;
    }
    Contour c;
    c.pixels = seg;
    c.a = v;
    c.b = end;
    if (end >= 0) {
      c.pixels.back() = vertices_[static_cast<std::size_t>(end)].pixel;
    } else if (static_cast<int>(seg.size()) <= p_.min_free_length) {
      return;
    }
    finish(c);
    // A free end must follow an edge: below T_C on average it wandered through the background.
    if (end < 0 && c.mean_c < p_.edge_threshold) return;
    // A free end back beside its own start is a loop that missed its vertex: no contour.
    if (end < 0 && std::hypot(c.pixels.back().x - start.x, c.pixels.back().y - start.y) <= 3.0)
      return;
    out.push_back(c);
  }

  void finish(Contour& c) const {
    // Make the chain 8-connected after snapping its end onto the vertex pixel.
    std::vector<cv::Point> px;
    for (const auto& q : c.pixels) {
      while (!px.empty() &&
             std::max(std::abs(q.x - px.back().x), std::abs(q.y - px.back().y)) > 1) {
        const cv::Point last = px.back();
        px.push_back(last +
                     cv::Point((q.x > last.x) - (q.x < last.x), (q.y > last.y) - (q.y < last.y)));
      }
      if (px.empty() || q != px.back()) px.push_back(q);
    }
    c.pixels = px;
    c.freeman.clear();
    c.length = 0.0;
    double sum = 0.0;
    for (std::size_t i = 0; i < px.size(); ++i) {
      sum += at(px[i]);
      if (i > 0) {
        const int d = dirIndex(px[i] - px[i - 1]);
        c.freeman.push_back(static_cast<char>('0' + d));
        c.length += d % 2 == 0 ? 1.0 : std::sqrt(2.0);
      }
    }
    c.mean_c = px.empty() ? 0.0 : sum / static_cast<double>(px.size());
  }

  /// Line 12: contours between the same vertices that share most of their pixels are one
  /// contour detected twice (from each end, or with a detour): the strongest stays. Parallel
  /// contours along different paths (the two halves of a loop) both stay.
  std::vector<Contour> removeDoubles(std::vector<Contour> in) {
    std::sort(in.begin(), in.end(),
              [](const Contour& x, const Contour& y) { return x.mean_c > y.mean_c; });
    // Which kept contours pass within a pixel of each pixel: per pixel a list (head_, then
    // cover_[i].next) of kept contours, each once. A candidate counts its pixels in each kept
    // contour's neighbourhood by walking those lists: time linear in the pixels, where
    // comparing every pair of contours was quadratic in their number.
    std::vector<Contour> out;
    cover_.clear();
    shared_.clear();
    std::vector<int> touched;
    std::vector<cv::Point> used;  // head_ entries to reset
    for (auto& c : in) {
      touched.clear();
      for (const auto& q : c.pixels) {
        if (!inside(q)) continue;
        for (int e = head_.at<int>(q); e >= 0; e = cover_[static_cast<std::size_t>(e)].next) {
          const int k = cover_[static_cast<std::size_t>(e)].contour;
          if (shared_[static_cast<std::size_t>(k)]++ == 0) touched.push_back(k);
        }
      }
      bool twice = false;
      for (int ki : touched) {
        const Contour& k = out[static_cast<std::size_t>(ki)];
        const std::size_t shared = shared_[static_cast<std::size_t>(ki)];
        shared_[static_cast<std::size_t>(ki)] = 0;
        // Same end vertices, or a free end running along a kept contour: the same contour
        // when half its pixels lie within a pixel of the other (the ridge is two pixels wide).
        if (c.b >= 0 && (k.b < 0 || std::minmax(c.a, c.b) != std::minmax(k.a, k.b))) continue;
        const std::size_t n =
            c.b < 0 ? c.pixels.size() : std::min(c.pixels.size(), k.pixels.size());
        twice = twice || 2 * shared >= n;
      }
      if (twice) continue;
      const int id = static_cast<int>(out.size());
      shared_.push_back(0);
      for (const auto& q : c.pixels) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const cv::Point r(q.x + dx, q.y + dy);
            if (!inside(r)) continue;
            int& head = head_.at<int>(r);
            // Entries of one contour are added together: the newest at r tells if it is there.
            if (head >= 0 && cover_[static_cast<std::size_t>(head)].contour == id) continue;
            if (head < 0) used.push_back(r);
            cover_.push_back({id, head});
            head = static_cast<int>(cover_.size()) - 1;
          }
        }
      }
      out.push_back(std::move(c));
    }
    for (const auto& r : used) head_.at<int>(r) = -1;
    return out;
  }

  [[nodiscard]] bool inside(cv::Point p) const {
    return p.x >= 0 && p.y >= 0 && p.x < head_.cols && p.y < head_.rows;
  }

  /// Lines 13-16: a contour passing within d sigma_avg of a corner (not at its ends) is split
  /// there and the corner takes the split point: its connection vertex merged into it, so that
  /// the graph's vertices are the corners the paper names.
  std::vector<Contour> connectCorners(std::vector<Contour> in) const {
    std::vector<Contour> out;
    for (auto& c : in) {
      std::vector<std::pair<std::size_t, int>> splits;  // (pixel index, corner)
      for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
        if (vertices_[static_cast<std::size_t>(v)].type != 0) continue;
        const auto& pos = vertices_[static_cast<std::size_t>(v)].position;
        // Local minima of the distance along the contour, within reach, away from the ends
        // that already are this corner.
        for (std::size_t i = 1; i + 1 < c.pixels.size(); ++i) {
          const auto dist = [&](std::size_t k) {
            return std::hypot(c.pixels[k].x - pos.x, c.pixels[k].y - pos.y);
          };
          const double di = dist(i);
          if (di > connect_ || di > dist(i - 1) || di >= dist(i + 1)) continue;
          if ((c.a == v && i < 6) || (c.b == v && i + 6 > c.pixels.size())) continue;
          splits.emplace_back(i, v);
        }
      }
      if (splits.empty()) {
        out.push_back(c);
        continue;
      }
      std::sort(splits.begin(), splits.end());
      std::size_t from = 0;
      int from_v = c.a;
      for (const auto& [i, v] : splits) {
        Contour piece;
        piece.a = from_v;
        piece.b = v;
        piece.pixels.assign(c.pixels.begin() + static_cast<std::ptrdiff_t>(from),
                            c.pixels.begin() + static_cast<std::ptrdiff_t>(i) + 1);
        piece.pixels.front() = vertices_[static_cast<std::size_t>(from_v)].pixel;
        piece.pixels.back() = vertices_[static_cast<std::size_t>(v)].pixel;
        if (piece.a != piece.b || piece.pixels.size() > 3) {
          finish(piece);
          out.push_back(piece);
        }
        from = i;
        from_v = v;
      }
      Contour last;
      last.a = from_v;
      last.b = c.b;
      last.pixels.assign(c.pixels.begin() + static_cast<std::ptrdiff_t>(from), c.pixels.end());
      last.pixels.front() = vertices_[static_cast<std::size_t>(from_v)].pixel;
      if (last.b >= 0) last.pixels.back() = vertices_[static_cast<std::size_t>(last.b)].pixel;
      if ((last.b >= 0 && (last.a != last.b || last.pixels.size() > 3)) ||
          (last.b < 0 && static_cast<int>(last.pixels.size()) > p_.min_free_length)) {
        finish(last);
        out.push_back(last);
      }
    }
    return out;
  }

  /// Edge maxima joined to a corner by a contour shorter than 3 sigma_max lie in the corner's
  /// own response (acute corners have ridge maxima beside them): they merge into the corner.
  std::vector<Contour> contractNearMaxima(std::vector<Contour> in) {
    bool changed = true;
    while (changed) {
      changed = false;
      for (const auto& c : in) {
        if (c.b < 0 || c.length >= near_) continue;
        int corner = -1;
        int maximum = -1;
        if (vertices_[static_cast<std::size_t>(c.a)].type == 0 &&
            vertices_[static_cast<std::size_t>(c.b)].type == 1) {
          corner = c.a;
          maximum = c.b;
        } else if (vertices_[static_cast<std::size_t>(c.b)].type == 0 &&
                   vertices_[static_cast<std::size_t>(c.a)].type == 1) {
          corner = c.b;
          maximum = c.a;
        }
        if (corner < 0) continue;
        std::vector<Contour> out;
        for (auto x : in) {
          if (x.a == maximum) x.a = corner;
          if (x.b == maximum) x.b = corner;
          if (x.a == corner && x.b == corner && x.length < 2.0 * near_)
            continue;  // the contracted edge
          x.pixels.front() = vertices_[static_cast<std::size_t>(x.a)].pixel;
          if (x.b >= 0) x.pixels.back() = vertices_[static_cast<std::size_t>(x.b)].pixel;
          finish(x);
          out.push_back(x);
        }
        in = removeDoubles(std::move(out));
        changed = true;
        break;
      }
    }
    return in;
  }

  /// An edge maximum with two contours is a point on one contour: merge them; an edge maximum
  /// on a closed chain (one contour from it back to it) stays, closing the chain (Fig. 6).
  std::vector<Contour> dissolveEdgeMaxima(std::vector<Contour> in) {
    bool changed = true;
    while (changed) {
      changed = false;
      for (int v = 0; v < static_cast<int>(vertices_.size()) && !changed; ++v) {
        if (vertices_[static_cast<std::size_t>(v)].type != 1) continue;
        std::vector<std::size_t> inc;
        for (std::size_t i = 0; i < in.size(); ++i) {
          if (in[i].a == v || in[i].b == v) inc.push_back(i);
        }
        if (inc.size() != 2 || in[inc[0]].a == in[inc[0]].b || in[inc[1]].a == in[inc[1]].b ||
            in[inc[0]].b < 0 || in[inc[1]].b < 0) {
          continue;
        }
        Contour x = in[inc[0]];
        Contour y = in[inc[1]];
        if (x.a == v) {
          std::reverse(x.pixels.begin(), x.pixels.end());
          std::swap(x.a, x.b);
        }
        if (y.b == v) {
          std::reverse(y.pixels.begin(), y.pixels.end());
          std::swap(y.a, y.b);
        }
        Contour m;
        m.a = x.a;
        m.b = y.b;
        m.pixels = x.pixels;
        m.pixels.insert(m.pixels.end(), y.pixels.begin() + 1, y.pixels.end());
        finish(m);
        in.erase(in.begin() + static_cast<std::ptrdiff_t>(std::max(inc[0], inc[1])));
        in.erase(in.begin() + static_cast<std::ptrdiff_t>(std::min(inc[0], inc[1])));
        in.push_back(m);
        in = removeDoubles(std::move(in));
        changed = true;
      }
    }
    return in;
  }

  ExtractedGraph build(std::vector<Contour> contours) {
    // Free ends get vertices of their own; unused vertices are dropped.
    for (auto& c : contours) {
      if (c.a < 0) c.a = addVertex(cv::Point2d(c.pixels.front()), c.pixels.front(), 3);
      if (c.b < 0) c.b = addVertex(cv::Point2d(c.pixels.back()), c.pixels.back(), 3);
    }
    std::map<int, int> renumber;
    ExtractedGraph g;
    for (auto& c : contours) {
      for (int* v : {&c.a, &c.b}) {
        if (renumber.count(*v) == 0) {
          renumber[*v] = static_cast<int>(g.graph.vertices.size());
          const auto& vx = vertices_[static_cast<std::size_t>(*v)];
          g.graph.vertices.push_back({vx.position, std::min(vx.type, 2)});
        }
        *v = renumber[*v];
      }
      // Starting directions (Sect. 6.1): toward the contour's pixel a third of the way along it
      // (at most 15 px): near a corner the chain first climbs onto the ridge.
      // A one-pixel contour has only that pixel to point at (k = 0: reading past it was a
      // heap overflow, found by ASan on a 160x120 run). Contours have at least one pixel.
      const std::size_t n = c.pixels.size();
      const std::size_t k = n < 2 ? 0
                                  : std::min<std::size_t>(std::max<std::size_t>(n / 3, 1),
                                                          std::min<std::size_t>(15, n - 1));
      const cv::Point2d pa = g.graph.vertices[static_cast<std::size_t>(c.a)].position;
      const cv::Point2d pb = g.graph.vertices[static_cast<std::size_t>(c.b)].position;
      const cv::Point2d qa(c.pixels[k]);
      const cv::Point2d qb(c.pixels[c.pixels.size() - 1 - k]);
      g.graph.edges.push_back({c.a, c.b, c.length, std::atan2(qa.y - pa.y, qa.x - pa.x),
                               std::atan2(qb.y - pb.y, qb.x - pb.x)});
    }
    g.contours = std::move(contours);
    return g;
  }

  const cv::Mat& c_;
  GraphExtractionParameters p_;
  double connect_;
  double near_;
  cv::Mat owner_;
  cv::Mat visited_;  ///< follow(): the stamp of the last contour through each pixel
  int stamp_ = 0;
  cv::Mat head_;  ///< removeDoubles(): per pixel the newest cover_ entry, or -1
  struct Cover {
    int contour = 0;
    int next = -1;
  };
  std::vector<Cover> cover_;
  std::vector<std::size_t> shared_;
  std::vector<Vertex> vertices_;
};

}  // namespace

ExtractedGraph extractGraph(const CellModelResult& cells, const CellModelParameters& cell_params,
                            const GraphExtractionParameters& params) {
  return Extractor(cells, cell_params, params).run();
}

std::vector<std::vector<cv::Point2d>> cornerPolygons(const AttributedGraph& graph) {
  const auto n = graph.vertices.size();
  std::vector<std::vector<int>> adj(n);
  for (const auto& e : graph.edges) {
    if (e.a == e.b) continue;
    adj[static_cast<std::size_t>(e.a)].push_back(e.b);
    adj[static_cast<std::size_t>(e.b)].push_back(e.a);
  }
  const auto is_corner = [&](int v) {
    return graph.vertices[static_cast<std::size_t>(v)].type == 0;
  };
  // Corner graph: from each corner through non-corner vertices to the corners they reach.
  std::vector<std::set<int>> cadj(n);
  for (int c = 0; c < static_cast<int>(n); ++c) {
    if (!is_corner(c)) continue;
    for (int first : adj[static_cast<std::size_t>(c)]) {
      std::vector<int> stack = {first};
      std::set<int> seen = {c};
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        if (!seen.insert(v).second) continue;
        if (is_corner(v)) {
          cadj[static_cast<std::size_t>(c)].insert(v);
          cadj[static_cast<std::size_t>(v)].insert(c);
          continue;
        }
        for (int w : adj[static_cast<std::size_t>(v)]) stack.push_back(w);
      }
    }
  }
  // 2-core: peel corners with fewer than two neighbours.
  std::vector<bool> alive(n, false);
  for (int c = 0; c < static_cast<int>(n); ++c) alive[static_cast<std::size_t>(c)] = is_corner(c);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t c = 0; c < n; ++c) {
      if (!alive[c]) continue;
      int deg = 0;
      for (int w : cadj[c]) deg += alive[static_cast<std::size_t>(w)] ? 1 : 0;
      if (deg < 2) {
        alive[c] = false;
        changed = true;
      }
    }
  }
  std::vector<std::vector<cv::Point2d>> out;
  std::vector<bool> done(n, false);
  for (std::size_t s = 0; s < n; ++s) {
    if (!alive[s] || done[s]) continue;
    std::vector<int> part;
    std::vector<int> stack = {static_cast<int>(s)};
    done[s] = true;
    bool simple = true;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      part.push_back(v);
      int deg = 0;
      for (int w : cadj[static_cast<std::size_t>(v)]) {
        if (!alive[static_cast<std::size_t>(w)]) continue;
        ++deg;
        if (!done[static_cast<std::size_t>(w)]) {
          done[static_cast<std::size_t>(w)] = true;
          stack.push_back(w);
        }
      }
      simple = simple && deg == 2;
    }
    if (part.size() < 3) continue;
    std::vector<int> order;
    if (simple) {  // walk the cycle
      int prev = -1;
      int v = part.front();
      do {
        order.push_back(v);
        int next = -1;
        for (int w : cadj[static_cast<std::size_t>(v)]) {
          if (alive[static_cast<std::size_t>(w)] && w != prev) {
            next = w;
            break;
          }
        }
        prev = v;
        v = next;
      } while (v != part.front() && v >= 0 && order.size() <= part.size());
    }
    if (order.size() != part.size()) {  // not a simple cycle: around the centroid
      order = part;
      cv::Point2d m(0, 0);
      for (int v : part) m += graph.vertices[static_cast<std::size_t>(v)].position;
      m *= 1.0 / static_cast<double>(part.size());
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        const auto& pa = graph.vertices[static_cast<std::size_t>(a)].position;
        const auto& pb = graph.vertices[static_cast<std::size_t>(b)].position;
        return std::atan2(pa.y - m.y, pa.x - m.x) < std::atan2(pb.y - m.y, pb.x - m.x);
      });
    }
    std::vector<cv::Point2d> poly;
    for (int v : order) poly.push_back(graph.vertices[static_cast<std::size_t>(v)].position);
    out.push_back(std::move(poly));
  }
  return out;
}

}  // namespace avsa::vision
