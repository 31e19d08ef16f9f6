// Corners of the end-stopped map (Sect. 5): its local maxima, their refinement to the finest
// scale and Foerstner's sub-pixel estimate from the odd simple cells, and one corner per place.
#include "corners.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::vision {

std::vector<Corner> localMaxima(const cv::Mat& map, double threshold, int margin) {
  std::vector<Corner> out;
  const int m = std::max(margin, 1);
  for (int y = m; y < map.rows - m; ++y) {
    const float* r0 = map.ptr<float>(y - 1);
    const float* r1 = map.ptr<float>(y);
    const float* r2 = map.ptr<float>(y + 1);
    for (int x = m; x < map.cols - m; ++x) {
      const float v = r1[x];
      if (v <= threshold) continue;
      // Strict maximum, with ties broken toward the top-left so that a plateau gives one.
      if (!(v > r0[x - 1] && v > r0[x] && v > r0[x + 1] && v > r1[x - 1] && v >= r1[x + 1] &&
            v >= r2[x - 1] && v >= r2[x] && v >= r2[x + 1])) {
        continue;
      }
      // Quadratic refinement along each axis.
      const double dxx = r1[x - 1] - 2.0 * v + r1[x + 1];
      const double dyy = r0[x] - 2.0 * v + r2[x];
      const double ox =
          dxx < 0.0 ? std::clamp(0.5 * (r1[x - 1] - r1[x + 1]) / dxx, -0.5, 0.5) : 0.0;
      const double oy = dyy < 0.0 ? std::clamp(0.5 * (r0[x] - r2[x]) / dyy, -0.5, 0.5) : 0.0;
      out.push_back({x + ox, y + oy, v, 0.0});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Corner& a, const Corner& b) { return a.strength > b.strength; });
  return out;
}

/// Moves a corner to the strongest finest-scale E^all within `reach` pixels, sub-pixel.
void refineOnFinestScale(Corner& c, int reach, const cv::Mat& e_fine) {
  const int width = e_fine.cols;
  const int height = e_fine.rows;
  const int cx = static_cast<int>(std::lround(c.x));
  const int cy = static_cast<int>(std::lround(c.y));
  int bx = cx;
  int by = cy;
  float best = -1.0f;
  for (int y = std::max(1, cy - reach); y <= std::min(height - 2, cy + reach); ++y) {
    for (int x = std::max(1, cx - reach); x <= std::min(width - 2, cx + reach); ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > reach * reach) continue;
      const float v = e_fine.at<float>(y, x);
      if (v > best) {
        best = v;
        bx = x;
        by = y;
      }
    }
  }
  if (best <= 0.0f) return;
  const auto at = [&](int x, int y) { return static_cast<double>(e_fine.at<float>(y, x)); };
  const double dxx = at(bx - 1, by) - 2 * best + at(bx + 1, by);
  const double dyy = at(bx, by - 1) - 2 * best + at(bx, by + 1);
  c.x = bx + (dxx < 0 ? std::clamp(0.5 * (at(bx - 1, by) - at(bx + 1, by)) / dxx, -0.5, 0.5) : 0.0);
  c.y = by + (dyy < 0 ? std::clamp(0.5 * (at(bx, by - 1) - at(bx, by + 1)) / dyy, -0.5, 0.5) : 0.0);
}

/// Foerstner's corner estimate: the point nearest, in least squares, to the edge lines
/// through every pixel of a disc, sum g g^T (x - q) = 0, with each pixel's gradient from the
/// finest odd simple cells, g = sum_i O_i n_i (n_i the carrier direction of orientation i;
/// 2/N times that for a derivative filter), summed over the channels. It is the vertex of an
/// L and the saddle of an X, where the end-stopped peak lies inside an L by up to a pixel
/// (docs/vision.md). Iterated on a disc re-centred at each estimate; kept only where the disc
/// holds two edge directions (the smaller eigenvalue at least 5 % of the larger), the edge
/// lines meet in a point (below) and the estimate stays within `reach` of the peak.
void foerstner(Corner& c, int reach, std::span<const std::vector<cv::Mat>> odd_fine, int radius,
               int margin) {
  const int w = radius;
  const int n_or = static_cast<int>(odd_fine.front().size());
  const int width = odd_fine.front().front().cols - 2 * margin;
  const int height = odd_fine.front().front().rows - 2 * margin;
  std::vector<double> cs(static_cast<std::size_t>(n_or));
  std::vector<double> sn(static_cast<std::size_t>(n_or));
  for (int i = 0; i < n_or; ++i) {
    cs[static_cast<std::size_t>(i)] = std::cos(i * M_PI / n_or);
    sn[static_cast<std::size_t>(i)] = std::sin(i * M_PI / n_or);
  }
  constexpr double kResidualPx2 = 4.0;  // (2 px)^2: the Cauchy weights' scale
  double spread = 0.0;  // sum of w |g|^2 r^2: how far the edge lines pass from the estimate
  double mass = 0.0;
  double x = c.x;
  double y = c.y;
  for (int it = 0; it < 6; ++it) {
    const int xi = static_cast<int>(std::lround(x));
    const int yi = static_cast<int>(std::lround(y));
    double a = 0.0;
    double b = 0.0;
    double d = 0.0;
    double rx = 0.0;
    double ry = 0.0;
    spread = 0.0;
    mass = 0.0;
    for (int py = std::max(yi - w, -margin); py <= std::min(yi + w, height + margin - 1); ++py) {
      for (int px = std::max(xi - w, -margin); px <= std::min(xi + w, width + margin - 1); ++px) {
        if ((px - x) * (px - x) + (py - y) * (py - y) > static_cast<double>(w * w)) continue;
        for (const auto& odd : odd_fine) {
          double gx = 0.0;
          double gy = 0.0;
          for (int i = 0; i < n_or; ++i) {
            const double o = odd[static_cast<std::size_t>(i)].at<float>(py + margin, px + margin);
            gx += o * cs[static_cast<std::size_t>(i)];
            gy += o * sn[static_cast<std::size_t>(i)];
          }
          // After the first pass, Cauchy weights on the distance of the estimate from this
          // pixel's edge line: edges that do not pass through the corner (a parallel side
          // a few pixels away) stop pulling at it.
          const double g2 = gx * gx + gy * gy;
          const double r = g2 > 0.0 ? (gx * (x - px) + gy * (y - py)) / std::sqrt(g2) : 0.0;
          const double wq = it > 0 ? 1.0 / (1.0 + r * r / kResidualPx2) : 1.0;
          spread += wq * g2 * r * r;
          mass += wq * g2;
          a += wq * gx * gx;
          b += wq * gx * gy;
          d += wq * gy * gy;
          rx += wq * (gx * gx * px + gx * gy * py);
          ry += wq * (gx * gy * px + gy * gy * py);
        }
      }
    }
    const double det = a * d - b * b;
    const double half = 0.5 * (a + d);
    const double lo = half - std::sqrt(std::max(0.0, half * half - det));
    const double hi = a + d - lo;
    if (!(det > 0.0) || lo < 0.05 * hi) return;  // one edge direction: no corner to locate
    const double nx = (d * rx - b * ry) / det;
    const double ny = (a * ry - b * rx) / det;
    if (std::hypot(nx - c.x, ny - c.y) > reach) return;
    const bool settled = it > 0 && std::hypot(nx - x, ny - y) < 0.01;
    x = nx;
    y = ny;
    if (settled) break;
  }
  // The edge lines of a corner meet in a point: their weighted RMS distance from it is about a
  // pixel on rendered polygons and chessboards, where it is only the blur of the cells, and more
  // on photographed texture, where lines of several structures meet and the estimate would move
  // between two views of the same point; there the peak stays (docs/vision.md, "Corners").
  constexpr double kMaxLineRmsPx = 1.1;
  if (!(mass > 0.0) || std::sqrt(spread / mass) > kMaxLineRmsPx) return;
  c.x = x;
  c.y = y;
}

/// Strongest first, a corner within corner_separation of a stronger one is the same corner.
std::vector<Corner> separated(std::vector<Corner> in, double sep, int width, int height) {
  std::sort(in.begin(), in.end(),
            [](const Corner& p, const Corner& q) { return p.strength > q.strength; });
  if (sep <= 0.0) return in;
  // Kept corners by grid cell of side sep: each candidate looks at the 3 x 3 cells around it.
  const int gw = static_cast<int>(width / sep) + 3;
  const int gh = static_cast<int>(height / sep) + 3;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(gw * gh));
  const auto cell = [&](double v, int n) {
    return std::clamp(static_cast<int>(std::floor(v / sep)) + 1, 0, n - 1);
  };
  std::vector<Corner> out;
  for (const Corner& c : in) {
    const int cx = cell(c.x, gw);
    const int cy = cell(c.y, gh);
    bool near = false;
    for (int gy = std::max(0, cy - 1); gy <= std::min(gh - 1, cy + 1) && !near; ++gy) {
      for (int gx = std::max(0, cx - 1); gx <= std::min(gw - 1, cx + 1) && !near; ++gx) {
        for (std::size_t k : grid[static_cast<std::size_t>(gy * gw + gx)]) {
          if (std::hypot(out[k].x - c.x, out[k].y - c.y) < sep) {
            near = true;
            break;
          }
        }
      }
    }
    if (near) continue;
    grid[static_cast<std::size_t>(cy * gw + cx)].push_back(out.size());
    out.push_back(c);
  }
  return out;
}

}  // namespace avsa::vision
