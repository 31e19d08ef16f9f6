// Sect. 7.1 on its own: the burst heuristic's three conditions and the adaptive filter's
// convergence on spectra built here.
#include "noise_cancellation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace avsa::audio {
namespace {

constexpr int kBins = 513;
using Spectra = std::array<std::vector<std::complex<float>>, 4>;

Spectra silence(double level, std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, static_cast<float>(level));
  Spectra s;
  for (auto& c : s) {
    c.resize(kBins);
    for (auto& v : c) v = {g(rng), g(rng)};
  }
  return s;
}

// Motor noise that reaches each external microphone through a fixed transfer (a tenth of the
// internal one, turned by a phase per bin): while the motors run the filter learns it and
// takes out the noise, 20 dB or more after 200 frames; with the motors still it does nothing.
TEST(MotorNoiseCanceller, TheAdaptiveFilterLearnsTheInternalToExternalTransfer) {
  const AuditionParameters p;
  const std::vector<float> window = hannWindow(p.fft_size);
  MotorNoiseCanceller still(p, window);
  MotorNoiseCanceller moving(p, window);
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  double residual = 0.0;
  double noise = 0.0;
  for (int frame = 0; frame < 400; ++frame) {
    Spectra s;
    for (auto& c : s) c.resize(kBins);
    for (int k = 0; k < kBins; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const std::complex<float> transfer = std::polar(0.1f, 0.01f * static_cast<float>(k));
      for (int side = 0; side < 2; ++side) {
        const std::complex<float> motor(g(rng), g(rng));
        s[static_cast<std::size_t>(side + 2)][kk] = motor;
        s[static_cast<std::size_t>(side)][kk] = transfer * motor;
      }
    }
    Spectra t = s;
    std::vector<bool> ignore;
    std::vector<double> p_int, p_ext;
    EXPECT_EQ(still.process(t, false, ignore, p_int, p_ext), 0);
    EXPECT_EQ(t[0], s[0]);  // untouched while the motors are still
    moving.process(s, true, ignore, p_int, p_ext);
    if (frame >= 200) {
      for (int k = 1; k < kBins; ++k) {
        residual += std::norm(s[0][static_cast<std::size_t>(k)]);
        noise += p_ext[static_cast<std::size_t>(k)] / 2.0;
      }
    }
  }
  const double after_db = 10.0 * std::log10(noise / residual);
  std::printf("adaptive filter: %.1f dB less motor noise after 200 frames; %.1f dB over all\n",
              after_db, moving.cancellationDb());
  EXPECT_GT(after_db, 20.0);
  EXPECT_GT(moving.cancellationDb(), 10.0);
  EXPECT_EQ(still.cancellationDb(), 0.0);
}

// The burst heuristic ignores a subband only with all three conditions: a run of at least 20
// strong subbands (30 dB over the learned quiet floor) inside, 15 dB louder inside than
// outside, while a motor runs. A run of 19 is kept; so is the run where outside is as loud.
TEST(MotorNoiseCanceller, TheBurstHeuristicNeedsAllThreeConditions) {
  AuditionParameters p;
  p.noise_cancellation = false;
  const std::vector<float> window = hannWindow(p.fft_size);
  MotorNoiseCanceller c(p, window);
  std::mt19937 rng(3);
  std::vector<bool> ignore;
  std::vector<double> p_int, p_ext;
  // Learn the quiet floor with the motors still.
  for (int i = 0; i < 50; ++i) {
    Spectra q = silence(1e-3, rng);
    c.process(q, false, ignore, p_int, p_ext);
  }
  const auto burst = [&](int first, int count, float inside, float outside) {
    Spectra s = silence(1e-3, rng);
    for (int k = first; k < first + count; ++k) {
      for (int ch = 0; ch < 4; ++ch)
        s[static_cast<std::size_t>(ch)][static_cast<std::size_t>(k)] = {ch >= 2 ? inside : outside,
                                                                        0.0f};
    }
    return s;
  };
  Spectra run20 = burst(100, 20, 1.0f, 0.01f);  // 60 dB over the floor, 40 dB louder inside
  EXPECT_EQ(c.process(run20, true, ignore, p_int, p_ext), 20);
  EXPECT_TRUE(ignore[100] && ignore[119] && !ignore[99] && !ignore[120]);
  Spectra run19 = burst(100, 19, 1.0f, 0.01f);
  EXPECT_EQ(c.process(run19, true, ignore, p_int, p_ext), 0);
  Spectra outside = burst(100, 30, 1.0f, 0.5f);  // 6 dB louder inside only
  EXPECT_EQ(c.process(outside, true, ignore, p_int, p_ext), 0);
  Spectra still = burst(100, 30, 1.0f, 0.01f);
  EXPECT_EQ(c.process(still, false, ignore, p_int, p_ext), 0);
}

}  // namespace
}  // namespace avsa::audio
