// Peak extraction (Eq. 14 to 16) on its own, on the STFT of tones at known frequencies and
// levels.
#include "peaks.hpp"
#include "stft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace avsa::audio {
namespace {

// Two tones (440.3 Hz at 0.1, 1234.5 Hz at 0.02) on both channels, the right one later by
// 0.2 ms: two peaks at their frequencies within 0.1 Hz, their amplitudes within 0.5 %, the
// phase difference 2 pi f 0.2 ms within 0.01 rad; an ignored bin removes its peak.
TEST(Peaks, ExtractPeaksFindsTonesAtTheirFrequencyLevelAndPhase) {
  const AuditionParameters params;
  const std::vector<float> window = hannWindow(params.fft_size);
  Stft stft(window);
  const double fs = 48000.0;
  const double delay = 2e-4;
  std::vector<float> left(static_cast<std::size_t>(params.fft_size));
  std::vector<float> right(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    const auto tone = [&](double tt) {
      return 0.1 * std::sin(2.0 * M_PI * 440.3 * tt) + 0.02 * std::sin(2.0 * M_PI * 1234.5 * tt);
    };
    left[i] = static_cast<float>(tone(t));
    right[i] = static_cast<float>(tone(t - delay));
  }
  std::vector<std::complex<float>> l, r;
  stft.spectrum(left.data(), l);
  stft.spectrum(right.data(), r);
  ASSERT_EQ(l.size(), static_cast<std::size_t>(stft.bins()));
  std::vector<double> p(l.size());
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = std::norm(l[k]) + std::norm(r[k]);
  std::vector<bool> ignore(p.size(), false);
  std::vector<float> power_db;
  const auto peaks = extractPeaks(l, r, p, ignore, params, &power_db);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_EQ(power_db.size(), p.size());
  const double f[2] = {440.3, 1234.5};
  const double a[2] = {0.1, 0.02};
  for (int i = 0; i < 2; ++i) {
    const Peak& pk = peaks[static_cast<std::size_t>(i)];
    const double dphi =
        std::remainder(pk.phase_left - pk.phase_right - 2.0 * M_PI * f[i] * delay, 2.0 * M_PI);
    std::printf("peak %.3f Hz (%.1f), amplitude %.5f (%.2f), phase error %.4f rad\n", pk.f_hz, f[i],
                pk.amplitude, a[i], dphi);
    EXPECT_NEAR(pk.f_hz, f[i], 0.1);
    EXPECT_NEAR(pk.amplitude, a[i], 0.005 * a[i]);
    EXPECT_NEAR(dphi, 0.0, 0.01);
  }
  ignore[static_cast<std::size_t>(peaks[1].bin)] = true;
  EXPECT_EQ(extractPeaks(l, r, p, ignore, params, nullptr).size(), 1u);
}

}  // namespace
}  // namespace avsa::audio
