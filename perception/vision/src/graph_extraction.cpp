#include "avsa/vision/graph_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <set>

namespace avsa::vision {

/// The per-pixel maps of graph extraction, kept between frames of one size (allocated and
/// cleared per frame, they cost page faults under load; docs/vision.md). Between frames
/// owner and head hold -1 and near_corner 0 everywhere; visited and mark hold stamps, which only
/// grow (a map is cleared when its stamp would overflow).
struct GraphExtractor::Workspace {
  cv::Mat owner;                 ///< the vertex that captures each pixel, or -1
  std::vector<cv::Point> owned;  ///< the pixels owner gave a vertex this frame
  cv::Mat visited;               ///< follow(): the stamp of the last contour through each pixel
  int stamp = 0;
  /// removeDoubles(): per pixel the newest cover entry (-1: none) and the contour it lists
  /// (read together: one cache line).
  cv::Mat head;
  cv::Mat mark;  ///< sharedPixels(): the stamp of the last contour marked around each pixel
  int mark_stamp = 0;
  cv::Mat near_corner;  ///< pixels within 3 px of a corner (cleared after use)

  void prepare(cv::Size size) {
    if (owner.size() == size) return;
    owner.create(size, CV_32S);
    owner.setTo(-1);
    owned.clear();
    visited.create(size, CV_32S);
    visited.setTo(0);
    stamp = 0;
    head.create(size, CV_32SC2);
    head.setTo(cv::Scalar(-1, -1));
    mark.create(size, CV_32S);
    mark.setTo(0);
    mark_stamp = 0;
    near_corner.create(size, CV_8U);
    near_corner.setTo(0);
  }
};

namespace {

/// The next stamp of a stamped map: stamps only grow; before one would overflow the map is
/// cleared and they start again.
int nextStamp(cv::Mat& map, int& stamp) {
  if (stamp == std::numeric_limits<int>::max()) {
    map.setTo(0);
    stamp = 0;
  }
  return ++stamp;
}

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
            const GraphExtractionParameters& p, GraphExtractor::Workspace& ws)
      : c_(cells.c_avg),
        p_(p),
        connect_(p.connect_sigmas * cp.sigmaAverage()),
        near_(3.0 * cp.sigma(cp.scales - 1)),
        ws_(ws),
        owner_(ws.owner),
        head_(ws.head),
        steps_left_(static_cast<long long>(p.max_steps_per_pixel) * cells.c_avg.total()) {
    // Corners first (strongest first, as the cell model orders them), then edge maxima, up to
    // max_vertices in all.
    const std::size_t cap = static_cast<std::size_t>(p_.max_vertices);
    for (const auto& k : cells.corners) {
      if (vertices_.size() >= cap) {
        ++dropped_;
        continue;
      }
      addVertex({k.x, k.y},
                {static_cast<int>(std::lround(k.x)), static_cast<int>(std::lround(k.y))}, 0);
    }
    // Pixels within 3 px of a corner: a per-pixel mask rather than a search of every corner
    // for every candidate.
    cv::Mat& near_corner = ws_.near_corner;
    std::vector<cv::Point> marked;
    for (const auto& v : vertices_) {
      for (int y = static_cast<int>(std::floor(v.position.y - 3.0));
           y <= static_cast<int>(std::ceil(v.position.y + 3.0)); ++y) {
        for (int x = static_cast<int>(std::floor(v.position.x - 3.0));
             x <= static_cast<int>(std::ceil(v.position.x + 3.0)); ++x) {
          if (inside({x, y}) && std::hypot(v.position.x - x, v.position.y - y) <= 3.0 &&
              near_corner.at<std::uint8_t>(y, x) == 0) {
            near_corner.at<std::uint8_t>(y, x) = 1;
            marked.emplace_back(x, y);
          }
        }
      }
    }
    // Local edge maxima (Sect. 5.1): strict 8-neighbourhood maxima of C_avg^all above T_C,
    // away from the corners (whose own neighbourhoods they would duplicate).
    std::vector<cv::Point> maxima;
    for (int y = 1; y < c_.rows - 1; ++y) {
      const float* up = c_.ptr<float>(y - 1);
      const float* row = c_.ptr<float>(y);
      const float* down = c_.ptr<float>(y + 1);
      const int* own = owner_.ptr<int>(y);
      const std::uint8_t* by_corner = near_corner.ptr<std::uint8_t>(y);
      for (int x = 1; x < c_.cols - 1; ++x) {
        const float v = row[x];
        if (v <= p_.edge_threshold || own[x] >= 0) continue;
        if (!(v > row[x + 1] && v > up[x + 1] && v > up[x] && v > up[x - 1] && v > row[x - 1] &&
              v > down[x - 1] && v > down[x] && v > down[x + 1])) {
          continue;
        }
        if (by_corner[x] != 0) continue;
        maxima.emplace_back(x, y);
      }
    }
    const std::size_t room = cap - std::min(cap, vertices_.size());
    if (maxima.size() > room) {
      // Keep the strongest (ties: the first in raster order), still added in raster order
      // (the order decides pixel ownership).
      std::vector<std::size_t> order(maxima.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
        return c_.at<float>(maxima[i]) > c_.at<float>(maxima[j]);
      });
      order.resize(room);
      std::sort(order.begin(), order.end());
      std::vector<cv::Point> kept;
      for (std::size_t i : order) kept.push_back(maxima[i]);
      dropped_ += static_cast<int>(maxima.size() - kept.size());
      maxima = std::move(kept);
    }
    for (const auto& q : marked) near_corner.at<std::uint8_t>(q) = 0;
    for (const auto& m : maxima) {
      if (owner_.at<int>(m) >= 0) continue;  // captured by an earlier maximum's radius
      addVertex({static_cast<double>(m.x), static_cast<double>(m.y)}, m, 1);
    }
    // Corners by grid cell of side connect_ + 1 (connectCorners looks up only the cells around a
    // contour's pixel).
    cell_ = static_cast<int>(std::ceil(connect_ + 1.0));  // a corner's pixel is 0.5 px from it
    grid_w_ = c_.cols / cell_ + 1;
    grid_h_ = c_.rows / cell_ + 1;
    grid_.assign(static_cast<std::size_t>(grid_w_ * grid_h_), {});
    for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
      const auto& vx = vertices_[static_cast<std::size_t>(v)];
      if (vx.type != 0) continue;
      grid_[static_cast<std::size_t>(vx.pixel.y / cell_ * grid_w_ + vx.pixel.x / cell_)].push_back(
          v);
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

  int addVertex(cv::Point2d pos, cv::Point px, int type) {
    const int id = static_cast<int>(vertices_.size());
    vertices_.push_back({pos, px, type});
    const int r = p_.capture_radius;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const cv::Point q = px + cv::Point(dx, dy);
        if (q.x >= 0 && q.y >= 0 && q.x < owner_.cols && q.y < owner_.rows &&
            owner_.at<int>(q) < 0) {
          owner_.at<int>(q) = id;
          ws_.owned.push_back(q);
        }
      }
    }
    return id;
  }

  /// Fig. 5: from vertex v, first step in direction d; each step takes the strongest of the
  /// neighbours at 135, 180 and 225 degrees; stops at the border, on revisiting, below T, or on
  /// reaching another vertex; a free end is kept only if longer than L.
  void follow(int v, int d, std::vector<Contour>& out) {
    if (steps_left_ <= 0) {
      exhausted_ = true;
      return;
    }
    const cv::Point start = vertices_[static_cast<std::size_t>(v)].pixel;
    std::vector<cv::Point> seg = {start};
    // Pixels of this contour carry this call's stamp (a set per call cost a third of the time
    // on textured images).
    cv::Mat& visited = ws_.visited;
    const int stamp = nextStamp(visited, ws_.stamp);
    visited.at<int>(start) = stamp;
    cv::Point pp = start;
    cv::Point p = start + kDirs[d];
    int end = -1;
    while (true) {
      if (--steps_left_ < 0) {
        exhausted_ = true;  // the frame's budget is spent: this contour is not finished
        return;
      }
      if (at(p) < 0.0f) break;  // border
      if (visited.at<int>(p) == stamp) break;
      if (at(p) < p_.stop_threshold) break;
      const int o = owner_.at<int>(p);
      seg.push_back(p);
      visited.at<int>(p) = stamp;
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
    px.reserve(c.pixels.size() + 8);
    for (const auto& q : c.pixels) {
      while (!px.empty() &&
             std::max(std::abs(q.x - px.back().x), std::abs(q.y - px.back().y)) > 1) {
        const cv::Point last = px.back();
        px.push_back(last +
                     cv::Point((q.x > last.x) - (q.x < last.x), (q.y > last.y) - (q.y < last.y)));
      }
      if (px.empty() || q != px.back()) px.push_back(q);
    }
    c.pixels = std::move(px);
    const std::vector<cv::Point>& chain = c.pixels;
    c.freeman.clear();
    c.freeman.reserve(chain.size());
    c.length = 0.0;
    double sum = 0.0;
    for (std::size_t i = 0; i < chain.size(); ++i) {
      sum += at(chain[i]);
      if (i > 0) {
        const int d = dirIndex(chain[i] - chain[i - 1]);
        c.freeman.push_back(static_cast<char>('0' + d));
        c.length += d % 2 == 0 ? 1.0 : std::sqrt(2.0);
      }
    }
    c.mean_c = chain.empty() ? 0.0 : sum / static_cast<double>(chain.size());
  }

  /// Line 12: contours between the same vertices that share most of their pixels are one
  /// contour detected twice (from each end, or with a detour): the strongest stays. Parallel
  /// contours along different paths (the two halves of a loop) both stay.
  ///
  /// `changed` (one flag per contour of `in`; null: all) says which contours are new or changed
  /// since a removeDoubles that kept all the others: two unchanged contours were compared
  /// then with the same outcome, so only pairs with a changed one are compared again (the
  /// later passes change a few contours each). The result is the full comparison's.
  std::vector<Contour> removeDoubles(std::vector<Contour> in,
                                     const std::vector<bool>* changed = nullptr) {
    std::vector<std::size_t> order(in.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t x, std::size_t y) { return in[x].mean_c > in[y].mean_c; });
    // A contour between two vertices is compared with the kept ones between the same two
    // (listed at the lower vertex; usually none); a free end with the kept contours through
    // per-pixel lists of those passing within a pixel (head_, then cover_[i].next), which
    // hold the changed kept contours: time linear in the pixels.
    std::vector<Contour> out;
    std::vector<bool> out_changed;
    // Kept contours between two vertices, at the lower vertex: (the other vertex, kept id).
    by_vertex_.resize(vertices_.size());
    for (auto& l : by_vertex_) l.clear();
    // The same contour when half the shorter one's pixels (a free end's own) lie within a
    // pixel of the other (the ridge is two pixels wide).
    const auto same = [](const Contour& c, const Contour& k, std::size_t shared) {
      return 2 * shared >= (c.b < 0 ? c.pixels.size() : std::min(c.pixels.size(), k.pixels.size()));
    };
    cover_.clear();
    shared_.clear();
    std::vector<int> touched;
    std::vector<cv::Point> used;  // head_ entries to reset
    for (const std::size_t i : order) {
      Contour& c = in[i];
      const bool ch = changed == nullptr || (*changed)[i];
      bool twice = false;
      if (c.b >= 0) {
        const auto [lo, hi] = std::minmax(c.a, c.b);
        for (const auto& [other, ki] : by_vertex_[static_cast<std::size_t>(lo)]) {
          const auto k = static_cast<std::size_t>(ki);
          if (other == hi && (ch || out_changed[k]) && same(c, out[k], sharedPixels(c, out[k]))) {
            twice = true;
            break;
          }
        }
      } else if (ch && changed != nullptr) {
        // A changed free end against every kept contour (rare: a contraction moved its start).
        for (const Contour& k : out) {
          if (same(c, k, sharedPixels(c, k))) {
            twice = true;
            break;
          }
        }
      } else {
        touched.clear();
        for (const auto& q : c.pixels) {
          if (!inside(q)) continue;
          for (int e = head_.at<cv::Vec2i>(q)[0]; e >= 0;
               e = cover_[static_cast<std::size_t>(e)].next) {
            const int k = cover_[static_cast<std::size_t>(e)].contour;
            if (shared_[static_cast<std::size_t>(k)]++ == 0) touched.push_back(k);
          }
        }
        for (const int ki : touched) {
          const auto k = static_cast<std::size_t>(ki);
          twice = twice || same(c, out[k], shared_[k]);
          shared_[k] = 0;
        }
      }
      if (twice) continue;
      const int id = static_cast<int>(out.size());
      if (c.b >= 0) {
        const auto [lo, hi] = std::minmax(c.a, c.b);
        by_vertex_[static_cast<std::size_t>(lo)].emplace_back(hi, id);
      }
      shared_.push_back(0);
      if (ch) cover(c, id, used);
      out_changed.push_back(ch);
      out.push_back(std::move(c));
    }
    for (const auto& r : used) head_.at<cv::Vec2i>(r) = cv::Vec2i(-1, -1);
    return out;
  }

  /// Adds kept contour `id` to the per-pixel lists of the pixels within a pixel of it.
  void cover(const Contour& c, int id, std::vector<cv::Point>& used) {
    for (const auto& q : c.pixels) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const cv::Point r(q.x + dx, q.y + dy);
          if (!inside(r)) continue;
          cv::Vec2i& head = head_.at<cv::Vec2i>(r);
          // Entries of one contour are added together: the newest at r tells if it is there.
          if (head[1] == id) continue;
          if (head[0] < 0) used.push_back(r);
          cover_.push_back({id, head[0]});
          head = cv::Vec2i(static_cast<int>(cover_.size()) - 1, id);
        }
      }
    }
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
      // Local minima of the distance to a corner along the contour, within reach, away from
      // the ends that already are this corner; the corners near a pixel come from the grid.
      for (std::size_t i = 1; i + 1 < c.pixels.size(); ++i) {
        const cv::Point q = c.pixels[i];
        for (int gy = std::max(0, q.y / cell_ - 1); gy <= std::min(grid_h_ - 1, q.y / cell_ + 1);
             ++gy) {
          for (int gx = std::max(0, q.x / cell_ - 1); gx <= std::min(grid_w_ - 1, q.x / cell_ + 1);
               ++gx) {
            for (int v : grid_[static_cast<std::size_t>(gy * grid_w_ + gx)]) {
              const auto& pos = vertices_[static_cast<std::size_t>(v)].position;
              const auto dist = [&](std::size_t k) {
                return std::hypot(c.pixels[k].x - pos.x, c.pixels[k].y - pos.y);
              };
              const double di = dist(i);
              if (di > connect_ || di > dist(i - 1) || di >= dist(i + 1)) continue;
              if ((c.a == v && i < 6) || (c.b == v && i + 6 > c.pixels.size())) continue;
              splits.emplace_back(i, v);
            }
          }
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
  /// In passes: each maximum merges into the corner of its first such contour; a contour
  /// between two merged maxima may make a further pass (a chain of maxima beside one corner).
  std::vector<Contour> contractNearMaxima(std::vector<Contour> in) {
    while (true) {
      std::vector<int> into(vertices_.size(), -1);  // this pass's merges: maximum -> corner
      std::vector<bool> target(vertices_.size(), false);
      bool merged = false;
      for (const auto& c : in) {
        if (c.b < 0 || c.length >= near_) continue;
        const int ta = vertices_[static_cast<std::size_t>(c.a)].type;
        const int tb = vertices_[static_cast<std::size_t>(c.b)].type;
        int corner = -1;
        int maximum = -1;
        if (ta == 0 && tb == 1) {
          corner = c.a;
          maximum = c.b;
        } else if (tb == 0 && ta == 1) {
          corner = c.b;
          maximum = c.a;
        }
        if (corner < 0 || into[static_cast<std::size_t>(maximum)] >= 0) continue;
        into[static_cast<std::size_t>(maximum)] = corner;
        target[static_cast<std::size_t>(corner)] = true;
        merged = true;
      }
      if (!merged) return in;
      std::vector<Contour> out;
      std::vector<bool> changed;
      for (auto& x : in) {
        const int a = x.a >= 0 && into[static_cast<std::size_t>(x.a)] >= 0
                          ? into[static_cast<std::size_t>(x.a)]
                          : x.a;
        const int b = x.b >= 0 && into[static_cast<std::size_t>(x.b)] >= 0
                          ? into[static_cast<std::size_t>(x.b)]
                          : x.b;
        if (a == b && target[static_cast<std::size_t>(a)] && x.length < 2.0 * near_)
          continue;  // a contracted edge
        const bool moved = a != x.a || b != x.b;
        if (moved) {
          x.a = a;
          x.b = b;
          x.pixels.front() = vertices_[static_cast<std::size_t>(a)].pixel;
          if (b >= 0) x.pixels.back() = vertices_[static_cast<std::size_t>(b)].pixel;
          finish(x);
        }
        changed.push_back(moved);
        out.push_back(std::move(x));
      }
      in = removeDoubles(std::move(out), &changed);
    }
  }

  /// An edge maximum with two contours is a point on one contour: merge them; an edge maximum
  /// on a closed chain (one contour from it back to it) stays, closing the chain (Fig. 6).
  /// Each merge updates the vertices' contour lists and checks the merged contour against the
  /// contours between the same two vertices only (the others were checked before): linear in
  /// the contour pixels.
  std::vector<Contour> dissolveEdgeMaxima(std::vector<Contour> in) {
    std::vector<bool> alive(in.size(), true);
    const std::size_t original = in.size();
    std::vector<std::vector<int>> inc(vertices_.size());
    const auto attach = [&](int i) {
      const Contour& c = in[static_cast<std::size_t>(i)];
      inc[static_cast<std::size_t>(c.a)].push_back(i);
      if (c.b >= 0 && c.b != c.a) inc[static_cast<std::size_t>(c.b)].push_back(i);
    };
    for (int i = 0; i < static_cast<int>(in.size()); ++i) attach(i);
    const auto incident = [&](int v) {
      auto& l = inc[static_cast<std::size_t>(v)];
      l.erase(std::remove_if(l.begin(), l.end(),
                             [&](int i) { return !alive[static_cast<std::size_t>(i)]; }),
              l.end());
      return l;
    };
    std::set<int> pending;  // edge maxima to look at, in vertex order as a full rescan would
    for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
      if (vertices_[static_cast<std::size_t>(v)].type == 1) pending.insert(v);
    }
    const auto kill = [&](int i) {
      alive[static_cast<std::size_t>(i)] = false;
      const Contour& c = in[static_cast<std::size_t>(i)];
      for (int e : {c.a, c.b}) {
        if (e >= 0 && vertices_[static_cast<std::size_t>(e)].type == 1) pending.insert(e);
      }
    };
    bool merged_any = false;
    while (!pending.empty()) {
      const int v = *pending.begin();
      pending.erase(pending.begin());
      const std::vector<int> l = incident(v);
      if (l.size() != 2) continue;
      const Contour& x0 = in[static_cast<std::size_t>(l[0])];
      const Contour& y0 = in[static_cast<std::size_t>(l[1])];
      if (x0.a == x0.b || y0.a == y0.b || x0.b < 0 || y0.b < 0) continue;
      Contour x = x0;
      Contour y = y0;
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
      m.pixels = std::move(x.pixels);
      m.pixels.insert(m.pixels.end(), y.pixels.begin() + 1, y.pixels.end());
      finish(m);
      kill(l[0]);
      kill(l[1]);
      pending.erase(v);
      merged_any = true;
      // The merged contour against those between the same vertices: the weaker of a pair
      // sharing half its pixels goes (removeDoubles' rule).
      bool keep = true;
      for (int k : incident(m.a)) {
        const Contour& o = in[static_cast<std::size_t>(k)];
        if (o.b < 0 || std::minmax(o.a, o.b) != std::minmax(m.a, m.b)) continue;
        const bool m_stronger = m.mean_c > o.mean_c;
        const Contour& weak = m_stronger ? o : m;
        const Contour& strong = m_stronger ? m : o;
        if (2 * sharedPixels(weak, strong) < std::min(weak.pixels.size(), strong.pixels.size()))
          continue;
        if (!m_stronger) {
          keep = false;
          break;
        }
        kill(k);
      }
      if (!keep) continue;
      alive.push_back(true);
      in.push_back(std::move(m));
      attach(static_cast<int>(in.size()) - 1);
    }
    if (!merged_any) return in;
    std::vector<Contour> out;
    std::vector<bool> changed;  // the merged contours, appended after the first `original`
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!alive[i]) continue;
      out.push_back(std::move(in[i]));
      changed.push_back(i >= original);
    }
    return removeDoubles(std::move(out), &changed);
  }

  /// Pixels of `c` within a pixel of `k`.
  std::size_t sharedPixels(const Contour& c, const Contour& k) {
    cv::Mat& mark = ws_.mark;
    const int stamp = nextStamp(mark, ws_.mark_stamp);
    for (const auto& q : k.pixels) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const cv::Point r(q.x + dx, q.y + dy);
          if (inside(r)) mark.at<int>(r) = stamp;
        }
      }
    }
    std::size_t n = 0;
    for (const auto& q : c.pixels) n += inside(q) && mark.at<int>(q) == stamp ? 1 : 0;
    return n;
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
    g.dropped_vertices = dropped_;
    g.steps_exhausted = exhausted_;
    return g;
  }

  const cv::Mat& c_;
  GraphExtractionParameters p_;
  double connect_;
  double near_;
  GraphExtractor::Workspace& ws_;
  cv::Mat& owner_;
  cv::Mat& head_;
  struct Cover {
    int contour = 0;
    int next = -1;
  };
  std::vector<Cover> cover_;
  std::vector<std::size_t> shared_;
  std::vector<std::vector<std::pair<int, int>>> by_vertex_;  ///< removeDoubles()
  long long steps_left_;  ///< contour-following steps left in this frame
  bool exhausted_ = false;
  int dropped_ = 0;
  int cell_ = 1;  ///< corner grid: cell side (px), width in cells, corners per cell
  int grid_w_ = 1;
  int grid_h_ = 1;
  std::vector<std::vector<int>> grid_;
  std::vector<Vertex> vertices_;
};

double noiseLevel(const cv::Mat& c_avg) {
  // The median on a 4-pixel grid (a 16th of the pixels: the same median to a fraction of a
  // grey level on noise, at a 16th of the cost).
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>((c_avg.rows / 4 + 1) * (c_avg.cols / 4 + 1)));
  for (int y = 2; y < c_avg.rows; y += 4) {
    const float* row = c_avg.ptr<float>(y);
    for (int x = 2; x < c_avg.cols; x += 4) v.push_back(row[x]);
  }
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

GraphExtractor::GraphExtractor(GraphExtractionParameters params)
    : params_(params), ws_(std::make_unique<Workspace>()) {}
GraphExtractor::~GraphExtractor() = default;
GraphExtractor::GraphExtractor(GraphExtractor&&) noexcept = default;
GraphExtractor& GraphExtractor::operator=(GraphExtractor&&) noexcept = default;

ExtractedGraph GraphExtractor::extract(const CellModelResult& cells,
                                       const CellModelParameters& cell_params) {
  GraphExtractionParameters p = params_;
  const double noise = noiseLevel(cells.c_avg);
  p.edge_threshold = std::max(p.edge_threshold, p.noise_edge_factor * noise);
  p.stop_threshold = std::max(p.stop_threshold, p.noise_stop_factor * noise);
  ws_->prepare(cells.c_avg.size());
  ExtractedGraph g;
  try {
    g = Extractor(cells, cell_params, p, *ws_).run();
  } catch (...) {
    *ws_ = Workspace();  // a half-finished frame leaves its marks: start afresh
    throw;
  }
  for (const auto& q : ws_->owned) ws_->owner.at<int>(q) = -1;
  ws_->owned.clear();
  g.noise_level = noise;
  g.edge_threshold = p.edge_threshold;
  g.stop_threshold = p.stop_threshold;
  return g;
}

ExtractedGraph extractGraph(const CellModelResult& cells, const CellModelParameters& cell_params,
                            const GraphExtractionParameters& params) {
  return GraphExtractor(params).extract(cells, cell_params);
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
  // Each connected part of non-corner vertices joins every corner beside it to every other;
  // the parts are found once (one search from each corner was quadratic on photographs).
  std::vector<std::set<int>> cadj(n);
  std::vector<int> part_of(n, -1);
  for (int s0 = 0; s0 < static_cast<int>(n); ++s0) {
    if (is_corner(s0) || part_of[static_cast<std::size_t>(s0)] >= 0) continue;
    std::set<int> beside;
    std::vector<int> stack = {s0};
    part_of[static_cast<std::size_t>(s0)] = s0;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int w : adj[static_cast<std::size_t>(v)]) {
        if (is_corner(w)) {
          beside.insert(w);
        } else if (part_of[static_cast<std::size_t>(w)] < 0) {
          part_of[static_cast<std::size_t>(w)] = s0;
          stack.push_back(w);
        }
      }
    }
    for (int c : beside) {
      for (int d : beside) {
        if (c != d) cadj[static_cast<std::size_t>(c)].insert(d);
      }
    }
  }
  for (int c = 0; c < static_cast<int>(n); ++c) {
    if (!is_corner(c)) continue;
    for (int w : adj[static_cast<std::size_t>(c)]) {
      if (is_corner(w) && w != c) {
        cadj[static_cast<std::size_t>(c)].insert(w);
        cadj[static_cast<std::size_t>(w)].insert(c);
      }
    }
  }
  // 2-core: peel corners with fewer than two neighbours (a queue: each corner once).
  std::vector<bool> alive(n, false);
  std::vector<int> degree(n, 0);
  std::vector<int> peel;
  for (int c = 0; c < static_cast<int>(n); ++c) {
    if (!is_corner(c)) continue;
    alive[static_cast<std::size_t>(c)] = true;
    degree[static_cast<std::size_t>(c)] =
        static_cast<int>(cadj[static_cast<std::size_t>(c)].size());
    if (degree[static_cast<std::size_t>(c)] < 2) peel.push_back(c);
  }
  while (!peel.empty()) {
    const int c = peel.back();
    peel.pop_back();
    if (!alive[static_cast<std::size_t>(c)]) continue;
    alive[static_cast<std::size_t>(c)] = false;
    for (int w : cadj[static_cast<std::size_t>(c)]) {
      if (alive[static_cast<std::size_t>(w)] && --degree[static_cast<std::size_t>(w)] < 2)
        peel.push_back(w);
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
