#include "head_filters.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "avsa/common/fftw.hpp"

namespace avsa::sim {

HeadFilterBank::HeadFilterBank(const robot::SphereHead& head, double sample_rate)
    : head_(head), fs_(sample_rate) {
  grid_ = static_cast<int>(std::lround(180.0 / kStepDeg)) + 1;
}

const float* HeadFilterBank::table(std::size_t r) const {
  std::vector<float>& t = tables_[r];
  if (!t.empty()) return t.data();
  constexpr int kFft = 1024;
  t.assign(static_cast<std::size_t>(grid_ * kTaps), 0.0f);
  auto spec = fftw::allocateDouble<fftw_complex>(kFft / 2 + 1);
  auto ir = fftw::allocateDouble<double>(kFft);
  const auto plan = fftw::planDouble("acoustics: head filters", [&] {
    return fftw_plan_dft_c2r_1d(kFft, spec.get(), ir.get(), FFTW_ESTIMATE);
  });
  // The sphere at every angle of the grid, one frequency at a time (its series terms once).
  std::vector<double> angles(static_cast<std::size_t>(grid_));
  for (int g = 0; g < grid_; ++g) angles[static_cast<std::size_t>(g)] = g * kStepDeg * M_PI / 180.0;
  std::vector<std::complex<double>> h(static_cast<std::size_t>(grid_ * (kFft / 2 + 1)));
  std::vector<std::complex<double>> at(angles.size());
  for (int k = 0; k <= kFft / 2; ++k) {
    head_.responses(k * fs_ / kFft, angles, at, kRanges[r]);
    for (int g = 0; g < grid_; ++g)
      h[static_cast<std::size_t>(g * (kFft / 2 + 1) + k)] = at[static_cast<std::size_t>(g)];
  }
  for (int g = 0; g < grid_; ++g) {
    const double bulk = bulkDelay(angles[static_cast<std::size_t>(g)]);  // includes -L0 / fs
    for (int k = 0; k <= kFft / 2; ++k) {
      const double f = k * fs_ / kFft;
      const double omega = 2.0 * M_PI * f;
      std::complex<double> v = h[static_cast<std::size_t>(g * (kFft / 2 + 1) + k)] *
                               std::exp(std::complex<double>(0.0, omega * bulk));
      // Fade the target out above 20 kHz, where the fractional-delay reader cuts off anyway,
      // so that the truncated FIR does not ring.
      if (f > 20000.0) v *= 0.5 + 0.5 * std::cos(M_PI * std::min(1.0, (f - 20000.0) / 4000.0));
      spec.get()[k][0] = v.real();
      spec.get()[k][1] = v.imag();
    }
    fftw_execute(plan.get());
    float* taps = &t[static_cast<std::size_t>(g * kTaps)];
    for (int n = 0; n < kTaps; ++n) {
      // Tukey window: a short raised-cosine onset, flat over the body of the response,
      // raised-cosine tail.
      const int tail = 12;
      double w = 1.0;
      if (n < 3) w = 0.5 - 0.5 * std::cos(M_PI * (n + 0.5) / 3.0);
      if (n >= kTaps - tail) w = 0.5 + 0.5 * std::cos(M_PI * (n - (kTaps - tail) + 0.5) / tail);
      taps[n] = static_cast<float>(w * ir.get()[n] / kFft);
    }
  }
  return t.data();
}

void HeadFilterBank::coefficients(double theta_rad, double range_m, float* out) const {
  const double pos = std::clamp(theta_rad * 180.0 / M_PI / kStepDeg, 0.0, grid_ - 1.0);
  const int lo = std::min(static_cast<int>(pos), grid_ - 2);
  const float w = static_cast<float>(pos - lo);
  // The two tables around 1 / range (1 / kRanges falls with the index, to 0 for the plane).
  const double u = 1.0 / std::max(range_m, kRanges.front());
  std::size_t r = 0;
  while (r + 2 < kRanges.size() && 1.0 / kRanges[r + 1] > u) ++r;
  const double u0 = 1.0 / kRanges[r];
  const double u1 = 1.0 / kRanges[r + 1];
  const auto wr = static_cast<float>(std::clamp((u0 - u) / (u0 - u1), 0.0, 1.0));
  const float* near = table(r) + static_cast<std::size_t>(lo * kTaps);
  const float* far = table(r + 1) + static_cast<std::size_t>(lo * kTaps);
  for (int n = 0; n < kTaps; ++n) {
    const float a = near[n] + w * (near[n + kTaps] - near[n]);
    const float b = far[n] + w * (far[n + kTaps] - far[n]);
    out[n] = a + wr * (b - a);
  }
}

double HeadFilterBank::bulkDelay(double theta_rad) const {
  return -1.5 * head_.radius() / head_.speedOfSound() * std::cos(theta_rad) - kLatency / fs_;
}

std::complex<double> HeadFilterBank::response(double f_hz, double theta_rad, double range_m) const {
  std::vector<float> taps(kTaps);
  coefficients(theta_rad, range_m, taps.data());
  const double omega = 2.0 * M_PI * f_hz;
  std::complex<double> sum = 0.0;
  for (int n = 0; n < kTaps; ++n) {
    sum += static_cast<double>(taps[n]) * std::exp(std::complex<double>(0.0, -omega * n / fs_));
  }
  return sum * std::exp(std::complex<double>(0.0, -omega * bulkDelay(theta_rad)));
}

}  // namespace avsa::sim
