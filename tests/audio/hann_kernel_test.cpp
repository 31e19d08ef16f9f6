// White-box test of the Hann window's spectrum used by the peak interpolation.
#include "hann_kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

namespace avsa::audio {
namespace {

/// The DFT of the periodic Hann window at offset x, summed term by term.
std::complex<double> directDft(double x, int n) {
  std::complex<double> s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * k / n);
    s += w * std::polar(1.0, -2.0 * M_PI * x * k / n);
  }
  return s;
}

TEST(HannKernel, EqualsTheWindowsDftAtAnyOffsetIncludingTheSingularOnes) {
  constexpr int kN = 1024;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> offset(-3.0, 520.0);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    double x = offset(gen);
    if (i % 3 == 0) x = std::round(x);  // whole bins: the Dirichlet limits
    worst = std::max(worst, std::abs(hannKernel(x, kN) - directDft(x, kN)));
  }
  for (const double x : {0.0, 1.0, -1.0, 1024.0, 1023.0, 1025.0}) {
    EXPECT_NEAR(std::abs(hannKernel(x, kN) - directDft(x, kN)), 0.0, 1e-8) << x;
  }
  std::printf("Hann kernel: worst error %.2e (peak value %d)\n", worst, kN / 2);
  EXPECT_LT(worst, 1e-8);
  // Known values: N / 2 at 0, -N / 4 at +-1, 0 at every other whole bin.
  EXPECT_NEAR(hannKernel(0.0, kN).real(), kN / 2.0, 1e-9);
  EXPECT_NEAR(hannKernel(1.0, kN).real(), -kN / 4.0, 1e-9);
  EXPECT_NEAR(std::abs(hannKernel(7.0, kN)), 0.0, 1e-9);
}

}  // namespace
}  // namespace avsa::audio
