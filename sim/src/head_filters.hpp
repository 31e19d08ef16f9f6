#pragma once
// FIR realisation of the rigid-sphere head for the direct path to an external microphone.
//
// The exact response H(f, theta) (robot::SphereHead) is split into a frequency-independent
// bulk delay, the sphere's low-frequency arrival time tau_b = -(3a / 2c) cos(theta), which the
// fractional-delay reader applies, and a residual FIR h_theta with target
// H(f, theta) exp(i 2 pi f tau_b) exp(-i 2 pi f L0 / fs) (L0 = kLatency samples of modelling
// delay, subtracted from the bulk delay). The residual's slow low-frequency tail needs about
// 128 taps: with 96 the ITD error reaches 7 us at 262 Hz, with 128 it is 0.2 us (docs/acoustics.md
// lists the error of the FIR against the exact sphere at 262, 525, 1050 and 2100 Hz).
//
// The response depends on the source's range as well (Duda and Martens' point source): the
// bank holds one table per range on a grid in 1 / range (kRanges, the last one the plane
// wave), each built when a source first comes near it, and interpolates between the two
// around a source's range. The bulk delay does not depend on the range, so that neighbouring
// tables' impulses line up.
#include <array>
#include <complex>
#include <limits>
#include <vector>

#include "avsa/robot/sphere_head.hpp"

namespace avsa::sim {

class HeadFilterBank {
 public:
  static constexpr int kTaps = 128;
  static constexpr int kLatency = 11;  ///< samples
  /// The ranges (m) of the tables; the last, infinite, is the plane wave.
  static constexpr std::array<double, 16> kRanges = {
      0.26, 0.3, 0.35, 0.42, 0.5, 0.6, 0.75, 0.9,
      1.1,  1.4, 1.8,  2.4,  3.2, 4.5, 7.0,  std::numeric_limits<double>::infinity()};
  static constexpr double kStepDeg = 1.0;  ///< incidence-angle grid

  HeadFilterBank(const robot::SphereHead& head, double sample_rate);

  /// Coefficients for incidence theta (radians) and a source range_m from the centre (at least
  /// kRanges[0]; infinite: a plane wave), interpolated linearly between grid angles and in
  /// 1 / range between the tables.
  void coefficients(double theta_rad, double range_m, float* out) const;
  /// Frequency response of the FIR for theta and range, including its bulk delay, relative to
  /// the centre (for the accuracy table and tests).
  [[nodiscard]] std::complex<double> response(double f_hz, double theta_rad, double range_m) const;
  [[nodiscard]] const robot::SphereHead& head() const { return head_; }
  /// The bulk delay (seconds) that goes with the FIR: tau_b minus the FIR latency.
  [[nodiscard]] double bulkDelay(double theta_rad) const;

 private:
  /// The table of range kRanges[r], built on first use.
  const float* table(std::size_t r) const;

  robot::SphereHead head_;
  double fs_;
  int grid_ = 0;
  mutable std::array<std::vector<float>, kRanges.size()> tables_;  // each grid_ x kTaps
};

}  // namespace avsa::sim
