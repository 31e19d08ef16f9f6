#include "broadband.hpp"

#include <algorithm>
#include <cmath>

namespace avsa::audio {

BroadbandDetector::BroadbandDetector(Config config, const ItdModel& itd) : cfg_(config) {
  const double bin_hz = cfg_.sample_rate / cfg_.fft_size;
  k_lo_ = std::max(1, static_cast<int>(std::ceil(cfg_.min_hz / bin_hz)));
  k_hi_ = std::min(cfg_.fft_size / 2, static_cast<int>(std::floor(cfg_.max_hz / bin_hz)) + 1);
  const int nb = k_hi_ - k_lo_;
  steer_.resize(static_cast<std::size_t>(kAzimuths * nb));
  for (int a = 0; a < kAzimuths; ++a) {
    for (int k = k_lo_; k < k_hi_; ++k) {
      const double f = k * bin_hz;
      const double phase = -2.0 * M_PI * f * itd(f, a - 90.0);
      steer_[static_cast<std::size_t>(a * nb + k - k_lo_)] = {static_cast<float>(std::cos(phase)),
                                                              static_cast<float>(std::sin(phase))};
    }
  }
  const auto subbands = static_cast<std::size_t>((nb + kSubbandBins - 1) / kSubbandBins);
  floor_.assign(subbands, 0.0);
  past_.assign(subbands, {0.0, 0.0, 0.0});
  learn_sum_.assign(subbands, 0.0);
  learn_count_.assign(subbands, 0);
  learn_frames_ = std::max(1, static_cast<int>(std::lround(cfg_.learn_s / cfg_.hop_s)));
  rise_ = std::pow(10.0, cfg_.floor_rise_db_s * cfg_.hop_s / 10.0);
  follow_rate_ = std::min(1.0, cfg_.hop_s / cfg_.floor_follow_s);
  fall_rate_ = std::min(1.0, cfg_.hop_s / cfg_.floor_fall_s);
}

BroadbandDetector::Result BroadbandDetector::analyse(std::span<const std::complex<float>> left,
                                                     std::span<const std::complex<float>> right,
                                                     std::span<const double> p_ext,
                                                     std::span<const double> p_int,
                                                     const std::vector<bool>& exclude) {
  Result r;
  const bool learning = frames_ < learn_frames_;
  ++frames_;
  const double active = std::pow(10.0, cfg_.active_db / 10.0);
  use_.assign(left.size(), false);
  int rising = 0;
  int usable = 0;
  int active_bands = 0;
  for (std::size_t b = 0; b < floor_.size(); ++b) {
    auto& past = past_[b];  // this subband's power 1, 2 and 3 frames ago (0: unusable)
    const std::array<double, 3> before = past;
    past = {0.0, before[0], before[1]};
    const int k0 = k_lo_ + static_cast<int>(b) * kSubbandBins;
    const int k1 = std::min(k_hi_, k0 + kSubbandBins);
    double sum = 0.0;
    int count = 0;
    for (int k = k0; k < k1; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (exclude[kk] || p_int[kk] >= p_ext[kk]) continue;
      sum += p_ext[kk];
      ++count;
    }
    if (count < 3) continue;  // too little left of it to judge
    const double p = sum / count;
    past[0] = p;
    ++usable;
    double& f = floor_[b];
    if (learning) {
      // The background is what was there when listening started: its mean level.
      learn_sum_[b] += p;
      ++learn_count_[b];
      f = learn_sum_[b] / learn_count_[b];
      continue;
    }
    if (f <= 0.0) {  // first seen now: its background
      f = p;
      continue;
    }
    if (p > active * f) {
      ++active_bands;
      // Risen 3 dB over 2 and 3 frames ago (a window that the onset half fills may lie
      // between): a sound beginning, where a decay (a room's reverberation) only falls. A band
      // not usable in both (masked by the motors) cannot tell.
      if ((before[1] > 0.0 || before[2] > 0.0) && p > 2.0 * std::max(before[1], before[2]))
        ++rising;
      for (int k = k0; k < k1; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        use_[kk] = !exclude[kk] && p_int[kk] < p_ext[kk];
      }
      f *= rise_;  // a lasting sound becomes the background, slowly
      continue;
    }
    // The background follows the band's level in dB, down faster than up: near the noise's
    // own level, not its dips (a minimum tracker sits at the dips of a fan's fluctuation,
    // which then cross the activity threshold).
    f *= std::pow(p / f, p < f ? fall_rate_ : follow_rate_);
  }
  r.active =
      !learning && usable >= 4 && active_bands >= std::max(3.0, cfg_.active_fraction * usable);
  r.rising = r.active && rising >= std::max(2.0, 0.5 * active_bands);
  if (r.active) {
    const auto d = direction(left, right, use_);
    if (d && d->second >= cfg_.min_coherence) {
      r.h_deg = d->first;
    } else {
      r.active = false;  // energy without a direction: a diffuse field
    }
  }
  return r;
}

std::optional<std::pair<double, double>> BroadbandDetector::direction(
    std::span<const std::complex<float>> left, std::span<const std::complex<float>> right,
    const std::vector<bool>& use) const {
  // The phase transform: every used bin's cross spectrum R L* with unit weight.
  const int nb = k_hi_ - k_lo_;
  std::vector<std::complex<float>> c(static_cast<std::size_t>(nb), {0.0f, 0.0f});
  int used = 0;
  for (int k = k_lo_; k < k_hi_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!use[kk]) continue;
    const std::complex<float> x = right[kk] * std::conj(left[kk]);
    const float m = std::abs(x);
    if (m <= 0.0f) continue;
    c[static_cast<std::size_t>(k - k_lo_)] = x / m;
    ++used;
  }
  if (used < 8) return std::nullopt;
  std::vector<double> score(kAzimuths);
  for (int a = 0; a < kAzimuths; ++a) {
    const std::complex<float>* s = &steer_[static_cast<std::size_t>(a * nb)];
    double acc = 0.0;
    for (int i = 0; i < nb; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      acc += c[ii].real() * s[i].real() - c[ii].imag() * s[i].imag();
    }
    score[static_cast<std::size_t>(a)] = acc;
  }
  const auto best = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
  double h = best - 90.0;
  if (best > 0 && best < kAzimuths - 1) {  // parabolic refinement on the 1-degree grid
    const double l = score[static_cast<std::size_t>(best - 1)];
    const double m = score[static_cast<std::size_t>(best)];
    const double r = score[static_cast<std::size_t>(best + 1)];
    const double den = l - 2.0 * m + r;
    if (den < 0.0) h += std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
  }
  return std::pair{h, score[static_cast<std::size_t>(best)] / used};
}

}  // namespace avsa::audio
