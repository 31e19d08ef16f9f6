#pragma once
// The live view's picture (avsa run --view, the environment's render_mode "human"): both cameras
// with the perception over them, the attention map from above, the focus, and the last five
// seconds of the spectrogram with the pitches and of the sound directions, composed at every
// camera frame of the loop (simulated time).
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/attention/loop.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa::experiment {

class ViewComposer final : public attention::LoopObserver {
 public:
  /// Seconds of sound the scrolling strips show.
  static constexpr double kWindowS = 5.0;
  /// `sink` gets each composed frame (RGB), e.g. a window's show; may be empty.
  ViewComposer(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
               const sim::SimRobot& robot, std::function<void(const cv::Mat&)> sink = {});

  void onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
               const vision::StereoPerception* perception) override;
  void onAudioFrames(const std::vector<audio::AnalysisFrame>& frames, double head_yaw_deg) override;
  void onDecision(const attention::Decision& d, const attention::AttentionMap& map) override;

  /// The last frame composed (empty before the first camera frame).
  [[nodiscard]] const cv::Mat& last() const { return last_; }

  /// The layout, in pixels, for a camera image of w x h: a header, then left | right | map
  /// (h x h), then the spectrogram strip and the direction strip, each the full width.
  struct Layout {
    int width = 0;
    int header = 28;
    int cameras_top = 28;
    int camera_w = 0;
    int camera_h = 0;
    int spectrogram_top = 0;
    int spectrogram_h = 150;
    int directions_top = 0;
    int directions_h = 120;
    int height = 0;
    static Layout of(int w, int h);
  };

 private:
  struct Column {
    double t = 0.0;
    std::vector<float> db;  ///< up to 4 kHz
  };
  struct Mark {
    double t = 0.0;
    double value = 0.0;  ///< Hz or degrees
    int series = 0;
  };
  [[nodiscard]] cv::Mat compose(const robot::StereoFrame& frame,
                                const vision::StereoPerception* perception) const;
  void drawSpectrogram(cv::Mat& strip, double now) const;
  void drawDirections(cv::Mat& strip, double now) const;

  const sim::Scenario& scenario_;
  const sim::ScenarioPlayer& player_;
  const sim::SimRobot& robot_;
  std::function<void(const cv::Mat&)> sink_;
  attention::AttentionMap map_;
  std::deque<Column> columns_;
  std::deque<Mark> pitches_;
  std::deque<Mark> directions_;
  double bin_hz_ = 0.0;
  cv::Mat last_;
};

}  // namespace avsa::experiment
