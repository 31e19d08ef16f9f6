#include "avsa/experiment/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace avsa::experiment {

void drawGraphOnto(cv::Mat& out, const vision::ExtractedGraph& g) {
  for (const auto& c : g.contours) {
    for (const auto& p : c.pixels) out.at<cv::Vec3b>(p) = cv::Vec3b(90, 90, 90);
  }
  for (const auto& v : g.graph.vertices) {
    const cv::Point p(static_cast<int>(std::lround(v.position.x)),
                      static_cast<int>(std::lround(v.position.y)));
    const bool corner = v.type == 0;
    cv::rectangle(out, p - cv::Point(3, 3), p + cv::Point(3, 3),
                  corner ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(out, p - cv::Point(2, 2), p + cv::Point(2, 2),
                  corner ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), cv::FILLED);
  }
}

cv::Mat drawGraph(const cv::Mat& rgb, const vision::ExtractedGraph& g) {
  cv::Mat out = rgb.clone();
  drawGraphOnto(out, g);
  return out;
}

SpectrogramColumns::SpectrogramColumns(double bin_hz, double max_hz, std::size_t max_columns)
    : bin_hz_(bin_hz),
      bins_(static_cast<std::size_t>(std::max(1.0, std::floor(max_hz / bin_hz)))),
      max_columns_(std::max<std::size_t>(max_columns, 2)) {}

void SpectrogramColumns::add(double t, std::span<const float> power_db) {
  const std::size_t n = std::min(bins_, power_db.size());
  if (fill_ == 0) {
    columns_.emplace_back(power_db.begin(), power_db.begin() + static_cast<std::ptrdiff_t>(n));
    t_.push_back(t);
  } else {
    auto& col = columns_.back();
    for (std::size_t b = 0; b < std::min(n, col.size()); ++b)
      col[b] = std::max(col[b], power_db[b]);
  }
  fill_ = (fill_ + 1) % stride_;
  if (fill_ == 0 && columns_.size() >= max_columns_) {
    for (std::size_t i = 0; i < columns_.size() / 2; ++i) {
      if (i > 0) columns_[i] = std::move(columns_[2 * i]);  // column 0 stays where it is
      const auto& other = columns_[2 * i + 1];
      for (std::size_t b = 0; b < std::min(columns_[i].size(), other.size()); ++b)
        columns_[i][b] = std::max(columns_[i][b], other[b]);
      t_[i] = t_[2 * i];
    }
    columns_.resize(columns_.size() / 2);
    t_.resize(columns_.size());
    stride_ *= 2;
  }
}

cv::Scalar seriesColour(int i) {
  static const cv::Scalar palette[] = {
      {230, 60, 40}, {40, 120, 230}, {40, 170, 60}, {200, 60, 200}, {230, 160, 0}};
  if (i < 0) return {0, 0, 0};
  return palette[static_cast<std::size_t>(i) % 5];
}

namespace {

std::string fmt1(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", v);
  return b;
}

}  // namespace

cv::Mat spectrogramPlot(const SpectrogramColumns& s, std::span<const PitchMark> marks) {
  constexpr int kMaxWidth = 1200;
  constexpr int kScale = 3;  // pixels per bin
  const int w = std::clamp(static_cast<int>(s.size()), 1, kMaxWidth);
  const int bins = static_cast<int>(s.bins());
  cv::Mat db(bins, w, CV_32F, cv::Scalar(-300));
  float top = -300.0f;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int x = static_cast<int>(i * static_cast<std::size_t>(w) / s.size());
    const auto& col = s.column(i);
    for (int b = 0; b < bins && b < static_cast<int>(col.size()); ++b) {
      const float v = col[static_cast<std::size_t>(b)];
      db.at<float>(bins - 1 - b, x) = std::max(db.at<float>(bins - 1 - b, x), v);
      top = std::max(top, v);
    }
  }
  cv::Mat u8;  // 60 dB below the maximum (0) to the maximum (255)
  db.convertTo(u8, CV_8U, 255.0 / 60.0, -255.0 * (top - 60.0) / 60.0);
  cv::Mat big;
  cv::resize(u8, big, cv::Size(w, bins * kScale), 0, 0, cv::INTER_NEAREST);
  cv::Mat colour;
  cv::applyColorMap(big, colour, cv::COLORMAP_VIRIDIS);
  cv::cvtColor(colour, colour, cv::COLOR_BGR2RGB);
  const double t0 = s.empty() ? 0.0 : s.time(0);
  const double t1 = s.empty() ? 1.0 : std::max(s.time(s.size() - 1), t0 + 1e-3);
  for (const auto& m : marks) {
    const int x = static_cast<int>((m.t - t0) / (t1 - t0) * (w - 1));
    const int y = bins * kScale - 1 - static_cast<int>(m.f_hz / s.binHz() * kScale);
    if (x >= 0 && x < w && y >= 0 && y < colour.rows)
      cv::circle(colour, {x, y}, 1, seriesColour(m.series), cv::FILLED);
  }
  cv::putText(colour,
              "0 - " + fmt1(bins * s.binHz() / 1000.0) + " kHz, " + fmt1(t0) + " - " + fmt1(t1) +
                  " s, 60 dB; dots: pitches' harmonics",
              {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255));
  return colour;
}

cv::Mat directionPlot(std::span<const DirectionMark> marks, double duration_s,
                      const std::string& title) {
  const int w = 900;
  const int h = 360;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t1 = std::max(duration_s, 1e-3);
  const auto at = [&](double t, double az) {
    return cv::Point(static_cast<int>(40 + t / t1 * (w - 50)),
                     static_cast<int>(h / 2 + std::clamp(az, -90.0, 90.0) * (h / 2 - 10) / 90.0));
  };
  for (int a = -90; a <= 90; a += 30) {
    cv::line(img, at(0, a), at(t1, a),
             a == 0 ? cv::Scalar(150, 150, 150) : cv::Scalar(225, 225, 225));
    cv::putText(img, std::to_string(a), at(0, a) + cv::Point(-36, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0));
  }
  for (const auto& m : marks)
    cv::circle(img, at(m.t, m.azimuth_deg), m.radius, seriesColour(m.series), cv::FILLED);
  cv::putText(img, title + " (deg, -90 at the top; 0 - " + fmt1(t1) + " s)", {40, 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  return img;
}

}  // namespace avsa::experiment
