// Sect. 7.1: motor-noise cancellation (the burst heuristic and the adaptive filter).
#include "noise_cancellation.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::audio {

MotorNoiseCanceller::MotorNoiseCanceller(const AuditionParameters& params,
                                         const std::vector<float>& window)
    : params_(params) {
  const std::size_t bins = window.size() / 2 + 1;
  for (auto& h : nlms_) h.assign(bins, C(0.0, 0.0));
  int_floor_.assign(bins, -1.0);
  double w2 = 0.0;
  for (float w : window) w2 += static_cast<double>(w) * w;
  // Two internal channels of white noise at quiet_floor_dbfs RMS: E|X|^2 = 2 sigma^2 sum w^2.
  quiet_bin_power_ = 2.0 * std::pow(10.0, params.quiet_floor_dbfs / 10.0) * w2;
}

int MotorNoiseCanceller::process(std::array<std::vector<std::complex<float>>, 4>& s, bool motors,
                                 std::vector<bool>& ignore, std::vector<double>& p_int,
                                 std::vector<double>& p_ext) {
  // Burst heuristic (Sect. 7.1): ignore a subband when (1) internal power is much stronger
  // than external, (2) it lies in a run of twenty adjacent subbands with strong power (30 dB
  // over the internal floor), (3) a motor is active.
  const int nb = static_cast<int>(s[0].size());
  int burst_subbands = 0;
  ignore.assign(static_cast<std::size_t>(nb), false);
  p_int.resize(static_cast<std::size_t>(nb));
  p_ext.resize(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    p_int[kk] = std::norm(s[2][kk]) + std::norm(s[3][kk]);
    p_ext[kk] = std::norm(s[0][kk]) + std::norm(s[1][kk]);
    // The internal channels' quiet floor: learned while no motor runs (slow minimum
    // tracking), starting from the microphones' nominal self-noise.
    double& fl = int_floor_[kk];
    if (fl < 0.0) fl = quiet_bin_power_;
    if (!motors) fl = std::max(std::min(fl * 1.002, p_int[kk]), 1e-20);
  }
  if (params_.burst_heuristic && motors) {
    const double strong = std::pow(10.0, params_.burst_strong_db / 10.0);
    const double excess = std::pow(10.0, params_.burst_internal_excess_db / 10.0);
    int run = 0;
    for (int k = 0; k <= nb; ++k) {
      const bool is_strong = k < nb && p_int[static_cast<std::size_t>(k)] >
                                           strong * int_floor_[static_cast<std::size_t>(k)];
      if (is_strong) {
        ++run;
        continue;
      }
      if (run >= params_.burst_adjacent_subbands) {
        for (int j = k - run; j < k; ++j) {
          if (p_int[static_cast<std::size_t>(j)] > excess * p_ext[static_cast<std::size_t>(j)]) {
            ignore[static_cast<std::size_t>(j)] = true;
            ++burst_subbands;
          }
        }
      }
      run = 0;
    }
  }
  // Adaptive filter: per subband, the internal microphone is the noise reference of its
  // external twin (frequency-domain NLMS), applied while motors run. It adapts only where
  // the internal channel is the louder one, i.e. where motor noise dominates the reference,
  // and only there is the estimate subtracted:
  // where the outside sound dominates it (it leaks in through the cover, 15 dB down) the
  // Wiener solution would turn toward the inverse cover loss and cancel the sound itself.
  if (params_.noise_cancellation && motors) {
    double before = 0.0;
    double after = 0.0;
    for (int side = 0; side < 2; ++side) {
      auto& h = nlms_[static_cast<std::size_t>(side)];
      for (int k = 1; k < nb; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const C x_ext(s[side][kk].real(), s[side][kk].imag());
        const C x_int(s[side + 2][kk].real(), s[side + 2][kk].imag());
        // Cancelled only where it adapts: elsewhere the reference carries mostly the outside
        // sound's leak, and subtracting it would shift that sound's phase (its direction).
        if (std::norm(x_int) <= std::norm(x_ext)) continue;
        const C e = x_ext - h[kk] * x_int;
        h[kk] += params_.nlms_step * e * std::conj(x_int) / (std::norm(x_int) + 1e-12);
        before += std::norm(x_ext);
        after += std::norm(e);
        s[static_cast<std::size_t>(side)][kk] = {static_cast<float>(e.real()),
                                                 static_cast<float>(e.imag())};
      }
    }
    before_ += before;
    after_ += after;
  }
  return burst_subbands;
}

double MotorNoiseCanceller::cancellationDb() const {
  if (after_ <= 0.0 || before_ <= 0.0) return 0.0;
  return 10.0 * std::log10(before_ / after_);
}

}  // namespace avsa::audio
