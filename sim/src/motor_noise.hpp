#pragma once
// The robot's motors as sound sources (docs/acoustics.md, "Motor noise"): per joint, band noise
// and a tone whose frequency follows the joint's speed, and the bursts of a joint hitting its
// stopper. Private to avsa_sim (the propagator adds them at the four microphones).
#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include "avsa/sim/acoustics.hpp"
#include "dsp.hpp"

namespace avsa::sim {

struct MotorBurst {
  std::int64_t start = 0;
  double amplitude = 0.0;
};

struct MotorNoise {
  MotorNoise() = default;
  /// Joint j's motor: its level from `config` (full_scale_db_spl: the level of 0 dBFS RMS), its
  /// speed limit and the speed below which it is silent (rad/s), its noise seeded by `seed`.
  MotorNoise(const MotorNoiseConfig& config, std::size_t j, double full_scale_db_spl,
             double speed_limit, double moving_threshold, std::uint64_t seed);
  /// The motor's sound at sample n at joint speed `speed` (rad/s): band noise and the speed's
  /// tone above the threshold, and the stopper bursts that ring at n.
  double sample(const MotorNoiseConfig& config, std::int64_t n, double speed);

  double amplitude_full = 0.0;
  double speed_limit = 1.0;
  double threshold = 0.0;
  dsp::Rng rng;
  dsp::Rng burst_rng;
  dsp::Biquad band;
  double band_scale = 1.0;
  double tone_phase = 0.0;
  // The tone as a phasor z = exp(i 2 pi tone_phase), advanced by a rotation r that itself
  // turns by e each sample (the speed, hence the frequency, is linear over a segment).
  std::complex<double> z{1.0, 0.0}, r{1.0, 0.0}, e{1.0, 0.0};
  std::int64_t osc_n = -1;  // the sample z is valid for
  std::vector<MotorBurst> bursts;
  double s0 = 0.0, s1 = 0.0;         // |speed| at the segment's ends
  std::array<double, 4> g0{}, g1{};  // gains to the four microphones (0.1 m / distance)
};

}  // namespace avsa::sim
