#include "motor_noise.hpp"

#include <cmath>

namespace avsa::sim {
namespace {

constexpr double kFs = robot::AudioBlock::kSampleRate;
constexpr int kControl = 48;  // the propagator's control grid: the tone resynchronises on it

/// Complex product without the C99 Annex G NaN recovery that operator* calls out of line for.
std::complex<double> mul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

}  // namespace

MotorNoise::MotorNoise(const MotorNoiseConfig& config, std::size_t j, double full_scale_db_spl,
                       double speed_limit_in, double moving_threshold, std::uint64_t seed)
    : amplitude_full(splToAmplitude(config.level_db_spl[j], full_scale_db_spl)),
      speed_limit(speed_limit_in),
      threshold(moving_threshold),
      rng(seed, 200 + static_cast<std::uint64_t>(j)),
      burst_rng(seed, 300 + static_cast<std::uint64_t>(j)),
      band(dsp::Biquad::bandPass(config.broadband_center_hz, 0.5, kFs)),
      band_scale(1.0 / std::sqrt(band.whiteNoisePowerGain())) {}

double MotorNoise::sample(const MotorNoiseConfig& config, std::int64_t n, double speed) {
  double x = 0.0;
  if (speed > threshold) {
    const double a = amplitude_full * std::min(speed / speed_limit, 2.0);
    const double tone_frac = config.tone_power_fraction;
    x += a * std::sqrt(1.0 - tone_frac) * band_scale * band(rng.gaussian());
    const double k = 2.0 * M_PI * config.tone_hz_per_rad_s / kFs;  // rad/sample per rad/s
    if (osc_n != n || n % kControl == 0) {  // resynchronise from the exact phase
      z = std::polar(1.0, 2.0 * M_PI * tone_phase);
      r = std::polar(1.0, k * speed);
      e = std::polar(1.0, k * (s1 - s0) / kControl);
    }
    const double sw = z.imag();
    const double cw = z.real();
    // Three harmonics 1, 1/2, 1/4: unit RMS after the sqrt(2 / 1.3125) normalisation;
    // sin 2w = 2 sin w cos w and sin 3w = sin w (4 cos^2 w - 1).
    x += a * std::sqrt(tone_frac) * 1.2344 *
         (sw + 0.5 * (2.0 * sw * cw) + 0.25 * (sw * (4.0 * cw * cw - 1.0)));
    z = mul(z, r);
    r = mul(r, e);
    osc_n = n + 1;
    tone_phase += config.tone_hz_per_rad_s * speed / kFs;
    tone_phase -= std::floor(tone_phase);
  }
  const double tau = config.burst_decay_s * kFs;
  for (const MotorBurst& b : bursts) {
    if (n >= b.start && n < b.start + static_cast<std::int64_t>(8 * tau)) {
      x += b.amplitude * std::exp(-static_cast<double>(n - b.start) / tau) * burst_rng.gaussian();
    }
  }
  return x;
}

}  // namespace avsa::sim
