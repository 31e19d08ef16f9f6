#include "head_filters.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace avsa::sim {
namespace {

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
struct PlanDestroy {
  void operator()(fftw_plan_s* p) const { fftw_destroy_plan(p); }
};

}  // namespace

HeadFilterBank::HeadFilterBank(const robot::SphereHead& head, double sample_rate)
    : head_(head), fs_(sample_rate) {
  constexpr int kFft = 1024;
  grid_ = static_cast<int>(std::lround(180.0 / kStepDeg)) + 1;
  table_.assign(static_cast<std::size_t>(grid_ * kTaps), 0.0f);
  std::unique_ptr<fftw_complex, FftwFree> spec(
      static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (kFft / 2 + 1))));
  std::unique_ptr<double, FftwFree> ir(static_cast<double*>(fftw_malloc(sizeof(double) * kFft)));
  std::unique_ptr<fftw_plan_s, PlanDestroy> plan(
      fftw_plan_dft_c2r_1d(kFft, spec.get(), ir.get(), FFTW_ESTIMATE));
  for (int g = 0; g < grid_; ++g) {
    const double theta = g * kStepDeg * M_PI / 180.0;
    const double bulk = bulkDelay(theta);  // includes -L0 / fs
    for (int k = 0; k <= kFft / 2; ++k) {
      const double f = k * fs_ / kFft;
      const double omega = 2.0 * M_PI * f;
      std::complex<double> h =
          head_.response(f, theta) * std::exp(std::complex<double>(0.0, omega * bulk));
      // Fade the target out above 20 kHz, where the fractional-delay reader cuts off anyway,
      // so that the truncated FIR does not ring.
      if (f > 20000.0) h *= 0.5 + 0.5 * std::cos(M_PI * std::min(1.0, (f - 20000.0) / 4000.0));
      spec.get()[k][0] = h.real();
      spec.get()[k][1] = h.imag();
    }
    fftw_execute(plan.get());
    float* taps = &table_[static_cast<std::size_t>(g * kTaps)];
    for (int n = 0; n < kTaps; ++n) {
      // Tukey window: flat over the body of the response, raised-cosine tails.
      const int tail = 12;
      double w = 1.0;
      if (n < 4) w = 0.5 - 0.5 * std::cos(M_PI * (n + 0.5) / 4.0);
      if (n >= kTaps - tail) w = 0.5 + 0.5 * std::cos(M_PI * (n - (kTaps - tail) + 0.5) / tail);
      taps[n] = static_cast<float>(w * ir.get()[n] / kFft);
    }
  }
}

void HeadFilterBank::coefficients(double theta_rad, float* out) const {
  const double pos = std::clamp(theta_rad * 180.0 / M_PI / kStepDeg, 0.0, grid_ - 1.0);
  const int lo = std::min(static_cast<int>(pos), grid_ - 2);
  const float w = static_cast<float>(pos - lo);
  const float* a = &table_[static_cast<std::size_t>(lo * kTaps)];
  const float* b = a + kTaps;
  for (int n = 0; n < kTaps; ++n) out[n] = a[n] + w * (b[n] - a[n]);
}

double HeadFilterBank::bulkDelay(double theta_rad) const {
  return -1.5 * head_.radius() / head_.speedOfSound() * std::cos(theta_rad) - kLatency / fs_;
}

std::complex<double> HeadFilterBank::response(double f_hz, double theta_rad) const {
  std::vector<float> taps(kTaps);
  coefficients(theta_rad, taps.data());
  const double omega = 2.0 * M_PI * f_hz;
  std::complex<double> sum = 0.0;
  for (int n = 0; n < kTaps; ++n) {
    sum += static_cast<double>(taps[n]) * std::exp(std::complex<double>(0.0, -omega * n / fs_));
  }
  return sum * std::exp(std::complex<double>(0.0, -omega * bulkDelay(theta_rad)));
}

}  // namespace avsa::sim
