#pragma once
// A window that shows what the robot sees and thinks as a run goes (`avsa run --view`, the
// environment's render_mode "human"): OpenCV's highgui on the X display.
#include <string>

#include <opencv2/core.hpp>

namespace avsa::experiment {

class LiveView {
 public:
  /// Opens a window titled `title`. Throws avsa::Error naming the reason when there is no X
  /// display (DISPLAY unset, or the display cannot be opened).
  explicit LiveView(std::string title);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  /// Shows an RGB image (CV_8UC3) and lets the window handle its events.
  void show(const cv::Mat& rgb);
  /// Keeps the window open until a key is pressed in it, it is closed, or `stop()` says so
  /// (polled every 50 ms of wall time: a signal's flag).
  template <typename Stop>
  void hold(Stop stop) {
    while (open() && !stop())
      if (waitKey(50) >= 0) break;
  }
  [[nodiscard]] const std::string& title() const { return title_; }

 private:
  [[nodiscard]] bool open() const;
  int waitKey(int ms);
  std::string title_;
};

}  // namespace avsa::experiment
