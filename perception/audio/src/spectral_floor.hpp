#pragma once
// The noise floor of a power spectrum as a running order statistic.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace avsa::audio {

/// floor[k] for k < min(up_to, n): the value of rank (hi - lo) / 10 (0-based) among
/// power[lo, hi), the bins within 16 of k, divided by 0.105; 1e-20 elsewhere and at least that.
/// The 10th percentile because the main lobes of a dense harmonic series (every 5.6 bins at
/// 262 Hz) cover most bins, so a median would sit on them; for noise alone |X|^2 is
/// exponential, whose 10th percentile is 0.105 x its mean. The window is kept sorted as it
/// slides (one value out, one in), not re-ranked per bin. NaN counts as +infinity.
inline std::vector<double> spectralFloor(std::span<const double> power, int up_to) {
  constexpr int kHalf = 16;
  const int n = static_cast<int>(power.size());
  std::vector<double> floor(power.size(), 1e-20);
  std::array<double, 2 * kHalf + 1> w{};
  double* const begin = w.data();
  int m = 0;
  const auto value = [&](int j) {
    const double v = power[static_cast<std::size_t>(j)];
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  };
  const auto insert = [&](double v) {
    double* pos = std::upper_bound(begin, begin + m, v);
    std::copy_backward(pos, begin + m, begin + m + 1);
    *pos = v;
    ++m;
  };
  const auto erase = [&](double v) {
    double* pos = std::lower_bound(begin, begin + m, v);
    std::copy(pos + 1, begin + m, pos);
    --m;
  };
  for (int j = 0; j < std::min(n, kHalf + 1); ++j) insert(value(j));
  for (int k = 0; k < std::min(n, up_to); ++k) {
    if (k > kHalf) erase(value(k - kHalf - 1));
    if (k > 0 && k + kHalf < n) insert(value(k + kHalf));
    const int lo = std::max(0, k - kHalf);
    const int hi = std::min(n, k + kHalf + 1);
    floor[static_cast<std::size_t>(k)] =
        std::max(w[static_cast<std::size_t>((hi - lo) / 10)] / 0.105, 1e-20);
  }
  return floor;
}

}  // namespace avsa::audio
