#include "view_composer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "avsa/experiment/plots.hpp"
#include "avsa/robot/types.hpp"
#include "run_figures.hpp"

namespace avsa::experiment {
namespace {

constexpr double kMaxHz = 4000.0;  // the spectrogram's top, as in Fig. 11e

/// A pitch's colour: its nearest semitone, so that a note keeps its colour as it goes.
int seriesOf(double f0_hz) {
  const auto semitone =
      static_cast<int>(std::lround(12.0 * std::log2(std::max(f0_hz, 1.0) / 440.0)));
  return ((semitone % 5) + 5) % 5;
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45,
           cv::Scalar colour = cv::Scalar(20, 20, 20), int thickness = 1) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

}  // namespace

ViewComposer::Layout ViewComposer::Layout::of(int w, int h) {
  Layout l;
  l.camera_w = w;
  l.camera_h = h;
  l.width = 2 * w + h;
  l.cameras_top = l.header;
  l.spectrogram_top = l.cameras_top + h;
  l.directions_top = l.spectrogram_top + l.spectrogram_h;
  l.height = l.directions_top + l.directions_h;
  return l;
}

ViewComposer::ViewComposer(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
                           const sim::SimRobot& robot, std::function<void(const cv::Mat&)> sink)
    : scenario_(scenario), player_(player), robot_(robot), sink_(std::move(sink)) {}

void ViewComposer::onDecision(const attention::Decision& /*d*/,
                              const attention::AttentionMap& map) {
  map_ = map;
}

void ViewComposer::onAudioFrames(const std::vector<audio::AnalysisFrame>& frames,
                                 double head_yaw_deg) {
  for (const auto& f : frames) {
    if (f.power_db.size() > 1) {
      bin_hz_ = robot::AudioBlock::kSampleRate / (2.0 * static_cast<double>(f.power_db.size() - 1));
      const auto bins = std::min(f.power_db.size(), static_cast<std::size_t>(kMaxHz / bin_hz_) + 1);
      columns_.push_back({f.t, std::vector<float>(f.power_db.begin(),
                                                  f.power_db.begin() + static_cast<long>(bins))});
    }
    for (const auto& p : f.pitches) {
      const int series = seriesOf(p.f0_hz);
      for (const auto& h : p.harmonics) pitches_.push_back({f.t, h.f_hz, series});
      // The direction in the report frame (positive right), as the run's report plots it.
      if (p.direction)
        directions_.push_back({f.t, p.direction->h_alpha_deg - head_yaw_deg, series});
    }
    if (f.broadband_h_deg) directions_.push_back({f.t, *f.broadband_h_deg - head_yaw_deg, -1});
  }
  // Only the window is kept: memory does not grow with the run.
  const double now = frames.empty() ? robot_.now() : frames.back().t;
  const auto old = [&](const auto& x) { return x.t < now - kWindowS; };
  while (!columns_.empty() && old(columns_.front())) columns_.pop_front();
  while (!pitches_.empty() && old(pitches_.front())) pitches_.pop_front();
  while (!directions_.empty() && old(directions_.front())) directions_.pop_front();
}

void ViewComposer::onFrame(const robot::StereoFrame& frame,
                           const std::optional<std::string>& /*event*/,
                           const vision::StereoPerception* perception) {
  last_ = compose(frame, perception);
  if (sink_) sink_(last_);
}

cv::Mat ViewComposer::compose(const robot::StereoFrame& frame,
                              const vision::StereoPerception* perception) const {
  const int w = frame.left.rgb.cols;
  const int h = frame.left.rgb.rows;
  const Layout l = Layout::of(w, h);
  cv::Mat out(l.height, l.width, CV_8UC3, cv::Scalar(255, 255, 255));
  // The header: the time and the focus.
  std::string focus = "none";
  for (const auto& o : map_.objects)
    if (map_.focus_key && *map_.focus_key == o.key) focus = o.name;
  char head[160];
  std::snprintf(head, sizeof(head), "%s   t = %.2f s   focus: %s   map objects: %zu",
                scenario_.name.c_str(), frame.t, focus.c_str(), map_.objects.size());
  cv::rectangle(out, cv::Rect(0, 0, l.width, l.header), cv::Scalar(235, 235, 235), cv::FILLED);
  label(out, head, {8, 19}, 0.55);
  // Both cameras with what was perceived in them, and the map.
  perceptionOverlay(frame.left.rgb, perception, Side::kLeft, &map_)
      .copyTo(out(cv::Rect(0, l.cameras_top, w, h)));
  perceptionOverlay(frame.right.rgb, perception, Side::kRight, &map_)
      .copyTo(out(cv::Rect(w, l.cameras_top, w, h)));
  mapPlot(map_, MapScene::of(scenario_, player_, robot_), h)
      .copyTo(out(cv::Rect(2 * w, l.cameras_top, h, h)));
  label(out, "left", {6, l.cameras_top + h - 8}, 0.45, cv::Scalar(255, 255, 255));
  label(out, "right", {w + 6, l.cameras_top + h - 8}, 0.45, cv::Scalar(255, 255, 255));
  cv::Mat spec = out(cv::Rect(0, l.spectrogram_top, l.width, l.spectrogram_h));
  drawSpectrogram(spec, frame.t);
  cv::Mat dirs = out(cv::Rect(0, l.directions_top, l.width, l.directions_h));
  drawDirections(dirs, frame.t);
  return out;
}

void ViewComposer::drawSpectrogram(cv::Mat& strip, double now) const {
  strip.setTo(cv::Scalar(0, 0, 0));
  const int W = strip.cols;
  const int H = strip.rows;
  const auto xOf = [&](double t) { return (t - (now - kWindowS)) / kWindowS * W; };
  if (!columns_.empty() && bin_hz_ > 0.0) {
    // 60 dB below the window's loudest to it, through the inferno colour map.
    float top = -1e9f;
    for (const auto& c : columns_)
      for (const float v : c.db) top = std::max(top, v);
    cv::Mat level(H, W, CV_8UC1, cv::Scalar(0));
    const double span_t = kWindowS / std::max<std::size_t>(1, columns_.size());
    for (const auto& c : columns_) {
      const int x0 = std::clamp(static_cast<int>(std::floor(xOf(c.t - span_t))), 0, W - 1);
      const int x1 = std::clamp(static_cast<int>(std::ceil(xOf(c.t))), x0 + 1, W);
      for (int y = 0; y < H; ++y) {
        const double hz = (1.0 - (y + 0.5) / H) * kMaxHz;
        const auto bin = std::min(c.db.size() - 1, static_cast<std::size_t>(hz / bin_hz_));
        const double v = std::clamp((c.db[bin] - (top - 60.0f)) / 60.0, 0.0, 1.0);
        level.row(y).colRange(x0, x1).setTo(static_cast<int>(v * 255.0));
      }
    }
    cv::Mat colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_INFERNO);  // BGR
    cv::cvtColor(colour, strip, cv::COLOR_BGR2RGB);
    for (const auto& m : pitches_) {
      const int x = static_cast<int>(xOf(m.t));
      const int y = static_cast<int>((1.0 - m.value / kMaxHz) * H);
      if (x >= 0 && x < W && y >= 0 && y < H)
        cv::circle(strip, {x, y}, 1, seriesColour(m.series), cv::FILLED);
    }
  }
  label(strip, "spectrogram, last 5 s, 0 to 4 kHz; pitches' harmonics as dots", {8, 16}, 0.45,
        cv::Scalar(255, 255, 255));
}

void ViewComposer::drawDirections(cv::Mat& strip, double now) const {
  strip.setTo(cv::Scalar(250, 250, 250));
  const int W = strip.cols;
  const int H = strip.rows;
  const auto yOf = [&](double deg) {
    return static_cast<int>((std::clamp(deg, -90.0, 90.0) + 90.0) / 180.0 * (H - 1));
  };
  for (const double g : {-45.0, 0.0, 45.0})
    cv::line(strip, {0, yOf(g)}, {W, yOf(g)},
             g == 0.0 ? cv::Scalar(180, 180, 180) : cv::Scalar(225, 225, 225));
  for (const auto& m : directions_) {
    const int x = static_cast<int>((m.t - (now - kWindowS)) / kWindowS * W);
    if (x < 0 || x >= W) continue;
    cv::circle(strip, {x, yOf(m.value)}, 2, seriesColour(m.series), cv::FILLED, cv::LINE_AA);
  }
  label(strip, "sound directions, last 5 s: -90 (left, top) to 90 deg (right), report frame",
        {8, 14}, 0.42);
}

}  // namespace avsa::experiment
