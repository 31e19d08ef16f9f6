// White-box test of the running order statistic behind the peak extractor's noise floor.
#include "spectral_floor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace avsa::audio {
namespace {

/// The definition, ranked afresh for every bin.
std::vector<double> bruteForce(const std::vector<double>& p, int up_to) {
  const int n = static_cast<int>(p.size());
  std::vector<double> out(p.size(), 1e-20);
  for (int k = 0; k < std::min(n, up_to); ++k) {
    std::vector<double> w(p.begin() + std::max(0, k - 16), p.begin() + std::min(n, k + 17));
    const auto q = w.size() / 10;
    std::nth_element(w.begin(), w.begin() + static_cast<long>(q), w.end());
    out[static_cast<std::size_t>(k)] = std::max(w[q] / 0.105, 1e-20);
  }
  return out;
}

TEST(SpectralFloor, EqualsTheOrderStatisticOfEveryWindowWithTiesAndShortSpectra) {
  std::mt19937 rng(7);
  std::exponential_distribution<double> noise(1.0);
  int compared = 0;
  for (const int n : {5, 17, 33, 34, 60, 513}) {
    for (const int up_to : {n, n / 2, n + 10}) {
      std::vector<double> p(static_cast<std::size_t>(n));
      for (auto& v : p) v = noise(rng);
      // Ties (repeated values) and exact zeros, as a silent or clipped spectrum has.
      for (std::size_t i = 0; i < p.size(); i += 3) p[i] = 0.5;
      for (std::size_t i = 1; i < p.size(); i += 7) p[i] = 0.0;
      const auto got = spectralFloor(p, up_to);
      const auto want = bruteForce(p, up_to);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k], want[k]) << "n " << n << " up_to " << up_to << " k " << k;
        ++compared;
      }
    }
  }
  // Exponential noise of mean 1 (|X|^2 of white noise): the rank-3 value of 33 has the mean
  // 1/33 + 1/32 + 1/31 + 1/30 (order statistics of the exponential), 0.105 of which is the
  // design's 10th percentile.
  std::vector<double> p(1 << 18);
  for (auto& v : p) v = noise(rng);
  const auto f = spectralFloor(p, static_cast<int>(p.size()));
  double mean = 0.0;
  for (double v : f) mean += v * 0.105 / static_cast<double>(f.size());
  const double expected = 1.0 / 33 + 1.0 / 32 + 1.0 / 31 + 1.0 / 30;
  std::printf(
      "spectral floor: %d bins equal the brute force; rank statistic mean %.4f, "
      "expected %.4f\n",
      compared, mean, expected);
  EXPECT_NEAR(mean, expected, 0.005);
}

}  // namespace
}  // namespace avsa::audio
