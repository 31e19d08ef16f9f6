#pragma once
// Synthetic test images with known geometry: filled shapes (outer boundary and holes) rendered
// with 8 x 8 supersampling, their true corners, and noise.
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace avsa::vision::testing {

struct Shape {
  std::vector<std::vector<cv::Point2d>> contours;  ///< outer boundary first, then holes
  std::vector<cv::Point2d> corners;  ///< true corners (boundary points where the tangent jumps)
};

inline cv::Point2d transform(const cv::Point2d& p, double angle_deg, double scale,
                             const cv::Point2d& at) {
  const double a = angle_deg * M_PI / 180.0;
  return {at.x + scale * (p.x * std::cos(a) - p.y * std::sin(a)),
          at.y + scale * (p.x * std::sin(a) + p.y * std::cos(a))};
}

inline Shape transformed(const Shape& s, double angle_deg, double scale, const cv::Point2d& at) {
  Shape out;
  for (const auto& c : s.contours) {
    std::vector<cv::Point2d> t;
    for (const auto& p : c) t.push_back(transform(p, angle_deg, scale, at));
    out.contours.push_back(t);
  }
  for (const auto& p : s.corners) out.corners.push_back(transform(p, angle_deg, scale, at));
  return out;
}

/// A polygon centred on its vertices' mean.
inline Shape polygon(std::vector<cv::Point2d> v) {
  cv::Point2d c(0, 0);
  for (const auto& p : v) c += p;
  c *= 1.0 / static_cast<double>(v.size());
  for (auto& p : v) p -= c;
  return {{v}, v};
}

inline Shape triangle(double side) {
  const double h = side * std::sqrt(3.0) / 2.0;
  return polygon({{0, -2 * h / 3}, {side / 2, h / 3}, {-side / 2, h / 3}});
}
inline Shape rightTriangle(double a) {
  return polygon({{0, 0}, {a, 0}, {0, a}});
}
inline Shape rectangle(double w, double h) {
  return polygon({{0, 0}, {w, 0}, {w, h}, {0, h}});
}
inline Shape lShape(double s) {
  return polygon({{0, 0}, {0.4 * s, 0}, {0.4 * s, 0.6 * s}, {s, 0.6 * s}, {s, s}, {0, s}});
}

/// A thick "P": a stalk of width w and height h with a D-shaped bowl of outer radius r and
/// stroke t. Corners: the stalk's ends and the junctions of the bowl with the stalk; the
/// bowl's arcs meet their straight parts tangentially (no corner).
inline Shape pShape(double w = 16, double h = 100, double r = 25, double t = 14) {
  const double bx = w + 10;  // the bowl's straight top and bottom end here, the arc begins
  std::vector<cv::Point2d> outer = {{0, h}, {0, 0}, {bx, 0}};
  for (int k = 1; k < 64; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 64;
    outer.push_back({bx + r * std::cos(a), r + r * std::sin(a)});
  }
  outer.push_back({bx, 2 * r});
  outer.push_back({w, 2 * r});
  outer.push_back({w, h});
  std::vector<cv::Point2d> hole = {{w, t}, {bx, t}};
  const double ri = r - t;
  for (int k = 1; k < 64; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 64;
    hole.push_back({bx + ri * std::cos(a), r + ri * std::sin(a)});
  }
  hole.push_back({bx, 2 * r - t});
  hole.push_back({w, 2 * r - t});
  Shape s{{outer, hole}, {{0, h}, {0, 0}, {w, 2 * r}, {w, h}, {w, t}, {w, 2 * r - t}}};
  // Centre it.
  const cv::Point2d c(bx / 2, h / 2);
  for (auto& contour : s.contours) {
    for (auto& p : contour) p -= c;
  }
  for (auto& p : s.corners) p -= c;
  return s;
}

/// A "P" whose bowl is a ring: a stalk w x h and a ring (outer radius big_r, inner small_r,
/// centre (cx, big_r)) overlapping the stalk's right side. Corners: the stalk's four and the two
/// junctions where the ring's outer circle meets the stalk's right edge; the ring's hole is a
/// closed contour without corners.
inline Shape pRing(double w = 20, double h = 150, double big_r = 40, double small_r = 22,
                   double cx = 55) {
  const double dy = std::sqrt(big_r * big_r - (w - cx) * (w - cx));
  const double y1 = big_r - dy;
  const double y2 = big_r + dy;
  std::vector<cv::Point2d> outer = {{0, h}, {0, 0}, {w, 0}, {w, y1}};
  const double a1 = std::atan2(y1 - big_r, w - cx);  // angle of the upper junction on the circle
  double a2 = std::atan2(y2 - big_r, w - cx);
  if (a2 > a1) a2 -= 2 * M_PI;
  for (int k = 1; k < 160; ++k) {  // clockwise on screen from the upper to the lower junction
    const double a = a1 + (a2 - a1) * k / 160.0;
    outer.push_back({cx + big_r * std::cos(a), big_r + big_r * std::sin(a)});
  }
  outer.push_back({w, y2});
  outer.push_back({w, h});
  std::vector<cv::Point2d> hole;
  for (int k = 0; k < 160; ++k) {
    const double a = 2 * M_PI * k / 160.0;
    hole.push_back({cx + small_r * std::cos(a), big_r + small_r * std::sin(a)});
  }
  Shape s{{outer, hole}, {{0, h}, {0, 0}, {w, 0}, {w, y1}, {w, y2}, {w, h}}};
  const cv::Point2d c((cx + big_r) / 2, h / 2);
  for (auto& contour : s.contours) {
    for (auto& p : contour) p -= c;
  }
  for (auto& p : s.corners) p -= c;
  return s;
}

/// The "P" of Fig. 3a: a stalk of width w and height h with a D-shaped bowl (outer radius r,
/// straight top and bottom runs joining the stalk) whose counter is a round hole of radius ri
/// (centre (w + d, r)). Corners: the stalk's three outer ones and the junction of the bowl's
/// bottom with the stalk, in that order: (0, 0), (0, h), (w, h), (w, 2 r). The counter is a
/// closed contour without corners.
inline Shape pRound(double w = 36, double h = 220, double r = 60, double d = 28, double ri = 24) {
  const double bx = w + d;
  std::vector<cv::Point2d> outer = {{0, h}, {0, 0}, {bx, 0}};
  for (int k = 1; k < 96; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 96;
    outer.push_back({bx + r * std::cos(a), r + r * std::sin(a)});
  }
  outer.push_back({bx, 2 * r});
  outer.push_back({w, 2 * r});
  outer.push_back({w, h});
  std::vector<cv::Point2d> hole;
  for (int k = 0; k < 160; ++k) {
    const double a = 2 * M_PI * k / 160.0;
    hole.push_back({bx + ri * std::cos(a), r + ri * std::sin(a)});
  }
  Shape s{{outer, hole}, {{0, 0}, {0, h}, {w, h}, {w, 2 * r}}};
  const cv::Point2d c((bx + r) / 2, h / 2);
  for (auto& contour : s.contours) {
    for (auto& p : contour) p -= c;
  }
  for (auto& p : s.corners) p -= c;
  return s;
}

/// Renders shapes in `fg` on `bg` (RGB), anti-aliased by 8 x 8 supersampling; pixel (x, y)
/// covers [x - 0.5, x + 0.5) so that shape coordinates are pixel-centre coordinates.
inline cv::Mat render(cv::Size size, const std::vector<Shape>& shapes, cv::Scalar fg,
                      cv::Scalar bg) {
  const int ss = 8;
  cv::Mat mask = cv::Mat::zeros(size.height * ss, size.width * ss, CV_8U);
  for (const auto& s : shapes) {
    std::vector<std::vector<cv::Point>> pts;
    for (const auto& c : s.contours) {
      std::vector<cv::Point> q;
      for (const auto& p : c)
        q.emplace_back(static_cast<int>(std::lround((p.x + 0.5) * ss * 16 - 8)),
                       static_cast<int>(std::lround((p.y + 0.5) * ss * 16 - 8)));
      pts.push_back(q);
    }
    cv::fillPoly(mask, pts, cv::Scalar(255), cv::LINE_8, 4);
  }
  cv::Mat cover;
  cv::resize(mask, cover, size, 0, 0, cv::INTER_AREA);
  cv::Mat out(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double a = cover.at<unsigned char>(y, x) / 255.0;
      for (int k = 0; k < 3; ++k) {
        out.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<unsigned char>(a * fg[k] + (1 - a) * bg[k]);
      }
    }
  }
  return out;
}

inline void addNoise(cv::Mat& rgb, double sigma, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (int y = 0; y < rgb.rows; ++y) {
    for (int x = 0; x < rgb.cols; ++x) {
      for (int k = 0; k < 3; ++k) {
        auto& v = rgb.at<cv::Vec3b>(y, x)[k];
        v = cv::saturate_cast<unsigned char>(v + n(gen));
      }
    }
  }
}

}  // namespace avsa::vision::testing
