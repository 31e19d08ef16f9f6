#pragma once
// The figures avsa draws, each in one place: the extracted graph over an image (Fig. 6a), the
// spectrogram with the pitches over it (Fig. 11e) and the sound directions over time (Fig. 11f).
// `avsa audio --plots` and `avsa run`'s report draw them with the same axes.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/vision/graph_extraction.hpp"

namespace avsa::experiment {

/// The extracted graph over the image (Fig. 6a): contours dark grey, corners white squares with
/// a black border, edge maxima black squares with a white border. Draws into `rgb`.
void drawGraphOnto(cv::Mat& rgb, const vision::ExtractedGraph& g);
/// A copy of `rgb` with the graph drawn.
cv::Mat drawGraph(const cv::Mat& rgb, const vision::ExtractedGraph& g);

/// A spectrogram of bounded size: power spectra (dBFS per bin) added in time order, up to
/// `max_hz`. At most `max_columns` columns are kept: when full, neighbours merge by their
/// maximum and each column then covers twice as many frames, so memory does not grow with the
/// recording.
class SpectrogramColumns {
 public:
  explicit SpectrogramColumns(double bin_hz, double max_hz = 4000.0,
                              std::size_t max_columns = 4800);
  /// The spectrum of the frame at time t.
  void add(double t, std::span<const float> power_db);
  [[nodiscard]] bool empty() const { return columns_.empty(); }
  [[nodiscard]] std::size_t size() const { return columns_.size(); }
  [[nodiscard]] double binHz() const { return bin_hz_; }
  [[nodiscard]] std::size_t bins() const { return bins_; }
  [[nodiscard]] const std::vector<float>& column(std::size_t i) const { return columns_[i]; }
  /// The first frame's time of each column.
  [[nodiscard]] double time(std::size_t i) const { return t_[i]; }

 private:
  double bin_hz_;
  std::size_t bins_;
  std::size_t max_columns_;
  std::vector<std::vector<float>> columns_;
  std::vector<double> t_;
  std::size_t stride_ = 1;  ///< frames per column
  std::size_t fill_ = 0;    ///< frames in the last column, modulo the stride
};

/// A frequency marked over the spectrogram (a pitch's harmonic) at a time; `series` picks its
/// colour (a sound's id).
struct PitchMark {
  double t = 0.0;
  double f_hz = 0.0;
  int series = 0;
};

/// Fig. 11e: the spectrogram (60 dB below its maximum to the maximum, colour-mapped, 0 Hz at
/// the bottom), at most 1200 px wide, with the marks over it.
cv::Mat spectrogramPlot(const SpectrogramColumns& spectrogram, std::span<const PitchMark> marks);

/// A direction at a time; `series` picks its colour, `radius` its size in pixels.
struct DirectionMark {
  double t = 0.0;
  double azimuth_deg = 0.0;
  int series = 0;
  int radius = 2;
};

/// Fig. 11f: directions from -90 (top) to 90 degrees over [0, duration_s], with `title`.
cv::Mat directionPlot(std::span<const DirectionMark> marks, double duration_s,
                      const std::string& title);

/// The colour of series i (RGB): red, blue, green, magenta, orange, then again; -1 is black.
cv::Scalar seriesColour(int i);

}  // namespace avsa::experiment
