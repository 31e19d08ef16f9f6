#pragma once
// The cortical cell model of Sect. 4 (Eq. 1 to 13): Gabor complex cells, single and double
// end-stopped cells with tangential and radial inhibition, colour-opponent channels and the
// multiscale combination into C_avg^all (edges) and E_avg^all (corners).
//
// docs/vision.md explains every parameter's default and the reasoning behind it.
#include <array>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::vision {

struct CellModelParameters {
  int orientations = 4;      ///< N: theta_i = i 180 / N degrees (Sect. 4.1)
  int scales = 4;            ///< S: sigma_j = sigma0 + j delta_sigma, j < S
  double sigma0 = 2.74;      ///< smallest scale (px); with delta_sigma 1, sigma_avg = 3.24 (Fig. 6)
  double delta_sigma = 1.0;  ///< scale step (px)
  double d = 0.6;            ///< end-stopped offsets are d sigma (Eq. 3 to 6); docs/vision.md
  double w_t = 1.0;          ///< tangential inhibition weight (Eq. 5)
  double w_r = 4.0;          ///< radial inhibition weight (Eq. 6)
  double g = 2.0;            ///< inhibition gain (Eq. 7)
  /// Kernel one-norm. 7.7 makes a right-angled corner of contrast 30 grey levels reach
  /// E_avg^all = 20 = T_E, as the paper says; C of a straight step edge is then 1.78 x its
  /// contrast, so T_C = 10 is an edge of 5.6 grey levels (docs/vision.md).
  double intensity_scale = 7.7;
  double corner_threshold = 20.0;  ///< T_E (Sect. 5.1)
  bool colour = true;              ///< add the red-green and blue-yellow channels (Eq. 10, 11)
  int border_margin = 3;           ///< no corners this close to the image border (px)
  /// Sub-pixel corners: Foerstner's estimate from the finest odd simple cells over a disc of
  /// this radius (px; 0 keeps the end-stopped peak). docs/vision.md, "Corners".
  int subpixel_radius = 9;
  /// One point per corner: of corners closer than this (px) after sub-pixel refinement, the
  /// strongest stays (the two to four maxima of an X-junction meet at its saddle).
  double corner_separation = 3.0;
  /// The inverse transforms leave out the columns of a kernel's spectrum whose magnitude stays
  /// below this fraction of its peak (the ripple of the kernel's truncation at 3.5 sigma): 58 %
  /// of them at the defaults, which changes C by at most 5e-5 of its maximum on a photograph;
  /// 0 keeps every column. docs/vision.md, "Cost".
  double spectral_floor = 1e-4;

  /// sigma_j for j < scales.
  [[nodiscard]] double sigma(int j) const { return sigma0 + j * delta_sigma; }
  /// The mean of the S/2 smallest scales (Sect. 5.2's sigma_avg).
  [[nodiscard]] double sigmaAverage() const;
  /// Throws avsa::Error naming the field if a value is out of range.
  void validate() const;
};

/// A sampled, modified Gabor kernel (Eq. 1): zero sum and a one-norm of intensity_scale at
/// every sigma. The real part is the even, the imaginary part the odd simple cell.
class GaborKernel {
 public:
  GaborKernel(double sigma, double theta_rad, double one_norm);
  [[nodiscard]] const cv::Mat& real() const { return re_; }  ///< CV_32F, centred
  [[nodiscard]] const cv::Mat& imag() const { return im_; }
  [[nodiscard]] int radius() const { return re_.rows / 2; }
  [[nodiscard]] double sum() const;      ///< |sum of the complex kernel|
  [[nodiscard]] double oneNorm() const;  ///< sum of |G|

 private:
  cv::Mat re_;
  cv::Mat im_;
};

struct Corner {
  double x = 0.0;         ///< sub-pixel, x right (column)
  double y = 0.0;         ///< sub-pixel, y down (row)
  double strength = 0.0;  ///< E_avg^all at the corner
  double scale = 0.0;     ///< sigma at which E^all_sigma is largest there
};

struct CellModelResult {
  cv::Mat c_avg;  ///< C_avg^all, CV_32F, image size (Eq. 13)
  cv::Mat e_avg;  ///< E_avg^all, CV_32F, image size (Eq. 12)
  /// Local maxima of E_avg^all above T_E, localised to sub-pixel, at most one within
  /// corner_separation; strongest first.
  std::vector<Corner> corners;
  /// With keep_per_scale: C^all_sigma and E^all_sigma per scale, and C_{sigma,theta} of the grey
  /// channel per scale and orientation ([j][i]).
  std::vector<cv::Mat> c_per_scale;
  std::vector<cv::Mat> e_per_scale;
  std::vector<std::vector<cv::Mat>> c_grey;
};

/// The most memory the cell model's buffers may take for one image size (an upper bound computed
/// before allocating, about 620 bytes a pixel with the default parameters, so that the largest
/// camera image, 4096 x 4096, fits): a larger image is refused at once with avsa::Error rather
/// than allocated for minutes (docs/vision.md, "Limits").
inline constexpr std::size_t kMaxCellModelBytes = 12'000'000'000;

/// The whole front end for one image size; reuses FFT plans and kernel spectra between frames
/// of that size (a new size re-plans). Not thread-safe: one per thread.
class CellModel {
 public:
  /// `threads`: worker threads for one image, 0 for the machine's cores (at most 4 either way);
  /// the results do not depend on it. Throws avsa::Error for a negative count.
  explicit CellModel(CellModelParameters params = {}, int threads = 0);
  ~CellModel();
  CellModel(CellModel&&) noexcept;
  CellModel& operator=(CellModel&&) noexcept;

  /// `rgb`: CV_8UC3 (RGB) or CV_8UC1 (grey). Throws avsa::Error for other types, an image
  /// smaller than the kernels or one whose buffers would exceed kMaxCellModelBytes.
  CellModelResult process(const cv::Mat& rgb, bool keep_per_scale = false);
  /// Only the complex cells (Eq. 2): C_{sigma_j, theta_i} per channel, index [channel][j N + i],
  /// image size. The maps are views of the model's buffers, valid until its next call.
  std::vector<std::vector<cv::Mat>> complexCells(const cv::Mat& rgb);
  [[nodiscard]] const CellModelParameters& parameters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Local maxima of a map above `threshold` (strict in the 3 x 3 neighbourhood), refined to
/// sub-pixel by a quadratic fit, excluding `margin` pixels at the border; strongest first.
std::vector<Corner> localMaxima(const cv::Mat& map, double threshold, int margin);

/// The colour-opponent channels of Sect. 4.4: grey (R + G + B) / 3, red-green (R - G) / 2 and
/// blue-yellow (B - (R + G) / 2) / 2, as CV_32F.
std::array<cv::Mat, 3> opponentChannels(const cv::Mat& rgb);

}  // namespace avsa::vision
