// Teachers (Sect. 8.3): answers given in advance, or a person on a terminal.
#include "avsa/attention/teacher.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace avsa::attention {

namespace {

std::vector<double> interiorAnglesDeg(const std::vector<cv::Point2d>& p) {
  std::vector<double> out;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d a = p[(i + n - 1) % n] - p[i];
    const cv::Point2d b = p[(i + 1) % n] - p[i];
    const double c = a.dot(b) / std::max(1e-12, std::hypot(a.x, a.y) * std::hypot(b.x, b.y));
    out.push_back(std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
  }
  return out;
}

/// Each side's length as a share of the perimeter; side i runs from corner i to i + 1.
std::vector<double> sideShares(const std::vector<cv::Point2d>& p) {
  std::vector<double> out;
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const cv::Point2d d = p[(i + 1) % p.size()] - p[i];
    out.push_back(std::hypot(d.x, d.y));
    sum += out.back();
  }
  for (auto& v : out) v /= std::max(sum, 1e-12);
  return out;
}

}  // namespace

double ShapeFit::cost() const {
  return max_angle_diff_deg / ScriptedTeacher::kShapeAngleDeg +
         std::log(max_side_ratio) / std::log(ScriptedTeacher::kShapeSideRatio);
}

std::optional<ShapeFit> fitShape(const std::vector<cv::Point2d>& seen,
                                 const std::vector<cv::Point2d>& shape) {
  const std::size_t n = seen.size();
  if (n < 3 || shape.size() != n) return std::nullopt;
  const auto angles = interiorAnglesDeg(seen);
  const auto sides = sideShares(seen);
  std::optional<ShapeFit> best;
  for (const bool reversed : {false, true}) {
    std::vector<cv::Point2d> s = shape;
    if (reversed) std::reverse(s.begin(), s.end());
    const auto a = interiorAnglesDeg(s);
    const auto l = sideShares(s);
    for (std::size_t shift = 0; shift < n; ++shift) {
      ShapeFit f;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + shift) % n;
        f.max_angle_diff_deg = std::max(f.max_angle_diff_deg, std::abs(angles[i] - a[j]));
        const double r = sides[i] / std::max(l[j], 1e-12);
        f.max_side_ratio = std::max(f.max_side_ratio, std::max(r, 1.0 / std::max(r, 1e-12)));
      }
      if (!best || f.cost() < best->cost()) best = f;
    }
  }
  return best;
}

std::optional<std::string> ScriptedTeacher::ask(const Question& q) {
  ++asked_;
  // A shape given as a polygon: the closest within the tolerances.
  if (q.kind == Question::Kind::kShape) {
    const Answer* closest = nullptr;
    double cost = 0.0;
    for (const auto& a : answers_) {
      if (a.kind != q.kind || a.shape.empty()) continue;
      const auto fit = fitShape(q.polygon, a.shape);
      if (!fit || fit->max_angle_diff_deg > kShapeAngleDeg || fit->max_side_ratio > kShapeSideRatio)
        continue;
      if (closest == nullptr || fit->cost() < cost) {
        closest = &a;
        cost = fit->cost();
      }
    }
    if (closest != nullptr) return closest->name;
  }
  for (const auto& a : answers_) {
    if (a.kind != q.kind) continue;
    if (q.kind == Question::Kind::kSound && std::abs(q.f0_hz - a.f0_hz) <= 0.03 * a.f0_hz)
      return a.name;
    if (q.kind == Question::Kind::kShape && a.shape.empty() && q.corners == a.corners)
      return a.name;
  }
  return std::nullopt;
}

std::optional<std::string> InteractiveTeacher::ask(const Question& q) {
  std::string where;
  if (!q.crop.empty()) {
    std::filesystem::create_directories(crop_dir_);
    const auto path = crop_dir_ / ("question_" + std::to_string(++count_) + ".png");
    cv::Mat bgr;
    cv::cvtColor(q.crop, bgr, cv::COLOR_RGB2BGR);
    if (cv::imwrite(path.string(), bgr)) where = " (see " + path.string() + ")";
  }
  out_ << "[teacher] t = " << q.t << " s: " << q.text << where << "\n"
       << "[teacher] what is it? (a name, or an empty line to decline) " << std::flush;
  std::string line;
  if (!std::getline(in_, line)) return std::nullopt;
  line.erase(0, line.find_first_not_of(" \t"));
  line.erase(line.find_last_not_of(" \t\r") + 1);
  if (line.empty()) return std::nullopt;
  return line;
}

}  // namespace avsa::attention
