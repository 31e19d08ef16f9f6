// White-box tests of the acoustic simulator's signal-processing blocks.
#include "dsp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace avsa::sim::dsp {
namespace {

TEST(NormalZiggurat, LayersHaveEqualAreaAndTheTopLayerClosesAtTheMode) {
  const auto& z = NormalZiggurat::tables();
  // Layer 0 (rectangle + tail) has area kV: R f(R) + integral of f beyond R.
  const double tail = std::sqrt(M_PI / 2.0) * std::erfc(NormalZiggurat::kR / std::sqrt(2.0));
  EXPECT_NEAR(NormalZiggurat::kR * z.f[1] + tail, NormalZiggurat::kV, 1e-12);
  // The recursion f(x[i+1]) = f(x[i]) + kV / x[i] must end at the mode: the top layer's
  // rectangle reaches f = 1.
  EXPECT_NEAR(z.f[255] + NormalZiggurat::kV / z.x[255], 1.0, 1e-9);
  for (int i = 1; i < 256; ++i) EXPECT_LT(z.x[static_cast<std::size_t>(i + 1)], z.x[i]);
}

TEST(Xoshiro256pp, FollowsTheReferenceRecurrence) {
  // Worked by hand from Blackman and Vigna's definition: out = rotl(s0 + s3, 23) + s0.
  auto g = Xoshiro256pp::fromState({1, 2, 3, 4});
  EXPECT_EQ(g(), (5ULL << 23) + 1);
  // After one step the state is {7, 0, 262146, 6 << 45}; rotl(6 << 45 + 7, 23) wraps 6 << 68.
  EXPECT_EQ(g(), (7ULL << 23) + (6ULL << 4) + 7);
  EXPECT_EQ(g(), 3588806011781223ULL);
}

TEST(Xoshiro256pp, BitsAreBalancedAndSuccessiveDrawsUncorrelated) {
  Xoshiro256pp g(42);
  constexpr int kN = 200'000;
  std::array<int, 64> ones{};
  double prev = 0.0;
  double sum = 0.0;
  double lag1 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const std::uint64_t x = g();
    for (std::size_t b = 0; b < 64; ++b) ones[b] += static_cast<int>((x >> b) & 1U);
    const double u = static_cast<double>(x >> 11) * 0x1.0p-53 - 0.5;
    sum += u;
    lag1 += u * prev;
    prev = u;
  }
  // Each bit is a fair coin: 4.5 standard deviations over 64 bits.
  for (const int n : ones) EXPECT_NEAR(n, kN / 2.0, 4.5 * std::sqrt(kN / 4.0));
  EXPECT_NEAR(sum / kN, 0.0, 4.0 * std::sqrt(1.0 / 12.0 / kN));
  // Lag-1 autocovariance of a uniform on [-1/2, 1/2): 0, standard deviation (1/12) / sqrt(n).
  EXPECT_NEAR(lag1 / kN, 0.0, 4.0 / 12.0 / std::sqrt(kN));
}

TEST(Rng, GaussianHasTheNormalDistribution) {
  Rng rng(7, 3);
  constexpr int kN = 2'000'000;
  std::vector<double> v(kN);
  double sum = 0.0;
  double sum2 = 0.0;
  double sum4 = 0.0;
  for (double& x : v) {
    x = rng.gaussian();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  const double mean = sum / kN;
  const double var = sum2 / kN - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(kN));
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / kN));
  EXPECT_NEAR(sum4 / kN, 3.0, 4.0 * std::sqrt(96.0 / kN));
  // Kolmogorov-Smirnov distance to the normal CDF; 1.63 / sqrt(n) is the 1 % critical value.
  std::sort(v.begin(), v.end());
  double ks = 0.0;
  for (int i = 0; i < kN; i += 7) {
    const double cdf = 0.5 * std::erfc(-v[static_cast<std::size_t>(i)] / std::sqrt(2.0));
    ks = std::max({ks, std::abs(cdf - static_cast<double>(i) / kN),
                   std::abs(cdf - static_cast<double>(i + 1) / kN)});
  }
  std::printf("gaussian: mean %.5f, variance %.5f, KS distance %.6f\n", mean, var, ks);
  EXPECT_LT(ks, 1.63 / std::sqrt(kN));
  // The tail beyond the ziggurat's base strip (|x| > 3.654) and far beyond it.
  for (const double t : {3.0, 3.654, 4.5}) {
    const auto beyond =
        std::count_if(v.begin(), v.end(), [t](double x) { return std::abs(x) > t; });
    const double p = std::erfc(t / std::sqrt(2.0));
    EXPECT_NEAR(static_cast<double>(beyond) / kN, p, 4.0 * std::sqrt(p / kN)) << "|x| > " << t;
  }
}

TEST(Rng, TheSameSeedAndStreamGiveTheSameSequenceAndOthersDiffer) {
  Rng a(11, 2);
  Rng b(11, 2);
  Rng c(11, 3);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.gaussian();
    EXPECT_EQ(x, b.gaussian());
    differ += x != c.gaussian() ? 1 : 0;
  }
  EXPECT_EQ(differ, 1000);
}

}  // namespace
}  // namespace avsa::sim::dsp
