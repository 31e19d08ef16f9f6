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
#include <complex>
#include <vector>

#include "avsa/robot/sphere_head.hpp"

namespace avsa::sim {

class HeadFilterBank {
 public:
  static constexpr int kTaps = 128;
  static constexpr int kLatency = 16;      ///< samples
  static constexpr double kStepDeg = 1.0;  ///< incidence-angle grid

  HeadFilterBank(const robot::SphereHead& head, double sample_rate);

  /// Coefficients for incidence theta (radians), interpolated linearly between grid angles.
  void coefficients(double theta_rad, float* out) const;
  /// Frequency response of the FIR for theta, including its bulk delay, relative to the centre
  /// (for the accuracy table and tests).
  [[nodiscard]] std::complex<double> response(double f_hz, double theta_rad) const;
  [[nodiscard]] const robot::SphereHead& head() const { return head_; }
  /// The bulk delay (seconds) that goes with the FIR: tau_b minus the FIR latency.
  [[nodiscard]] double bulkDelay(double theta_rad) const;

 private:
  robot::SphereHead head_;
  double fs_;
  int grid_ = 0;
  std::vector<float> table_;  // grid_ x kTaps
};

}  // namespace avsa::sim
