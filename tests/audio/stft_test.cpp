// The STFT on its own: a periodic Hann window, and the spectrum of a cosine on a bin, whose
// value follows from the window's DFT (the main lobe of 0.5 w at the bin, -0.25 beside it).
#include "stft.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {
namespace {

TEST(Stft, TheWindowIsAPeriodicHann) {
  const auto w = hannWindow(1024);
  ASSERT_EQ(w.size(), 1024u);
  EXPECT_EQ(w[0], 0.0f);
  EXPECT_NEAR(w[512], 1.0f, 1e-7);
  EXPECT_NEAR(w[256], 0.5f, 1e-7);
  EXPECT_NEAR(w[1], w[1023], 1e-7);  // periodic: symmetric about n = N / 2
}

// A cosine of amplitude A on bin k0 (phase phi): the Hann window's DFT is N/2 at 0 and -N/4 at
// +-1 bin, so X(k0) = A N / 4 e^{i phi}, X(k0 +- 1) = -A N / 8 e^{i phi}, and the other bins 0.
TEST(Stft, ACosineOnABinGivesTheHannWindowsThreeBins) {
  const int n = 1024;
  const auto w = hannWindow(n);
  Stft stft(w);
  ASSERT_EQ(stft.bins(), n / 2 + 1);
  const int k0 = 100;
  const double a = 0.3;
  const double phi = 0.7;
  std::vector<float> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    x[static_cast<std::size_t>(i)] =
        static_cast<float>(a * std::cos(2.0 * M_PI * k0 * i / n + phi));
  std::vector<std::complex<float>> s;
  stft.spectrum(x.data(), s);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(n / 2 + 1));
  const std::complex<double> at = std::polar(a * n / 4.0, phi);
  const std::complex<double> beside = std::polar(-a * n / 8.0, phi);
  EXPECT_NEAR(std::abs(std::complex<double>(s[k0]) - at), 0.0, 1e-3);
  EXPECT_NEAR(std::abs(std::complex<double>(s[k0 - 1]) - beside), 0.0, 1e-3);
  EXPECT_NEAR(std::abs(std::complex<double>(s[k0 + 1]) - beside), 0.0, 1e-3);
  double rest = 0.0;
  for (int k = 0; k < n / 2 + 1; ++k) {
    if (std::abs(k - k0) > 1)
      rest = std::max(rest, static_cast<double>(std::abs(s[static_cast<std::size_t>(k)])));
  }
  EXPECT_LT(rest, 1e-3);
}

}  // namespace
}  // namespace avsa::audio
