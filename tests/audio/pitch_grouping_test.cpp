// Harmonic grouping (Sect. 7.2) on its own: peaks built from known sources, with the direction
// model's own interaural relation, so that every expectation follows from the sources.
#include "pitch_grouping.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "direction_model.hpp"
#include "tracking.hpp"

namespace avsa::audio {
namespace {

/// A harmonic source: amplitude of harmonic n (1-based) at amplitudes[n - 1] (0: absent),
/// from azimuth h (deg, positive right).
struct Source {
  double f0 = 0.0;
  double h = 0.0;
  std::vector<double> amplitudes;
  double phase = 0.0;  ///< of harmonic n: phase * n
};

/// The peaks the external pair would give for the sources: L = a e^{i phi}, R = L ild e^{i w
/// ITD}; harmonics of two sources within 1 Hz are one peak (their phasors add).
std::vector<Peak> peaksOf(const std::vector<Source>& sources, const DirectionModel& m) {
  struct Bin {
    double f = 0.0;
    std::complex<double> l, r;
  };
  std::vector<Bin> bins;
  for (const Source& s : sources) {
    for (std::size_t i = 0; i < s.amplitudes.size(); ++i) {
      if (s.amplitudes[i] <= 0.0) continue;
      const double f = s.f0 * static_cast<double>(i + 1);
      const std::complex<double> l = std::polar(s.amplitudes[i], s.phase * (i + 1.0));
      const std::complex<double> r =
          l * m.ild(f, s.h) * std::polar(1.0, 2.0 * M_PI * f * m.itd(f, s.h));
      const auto at = std::find_if(bins.begin(), bins.end(),
                                   [&](const Bin& b) { return std::abs(b.f - f) < 1.0; });
      if (at == bins.end()) {
        bins.push_back({f, l, r});
      } else {
        at->l += l;
        at->r += r;
      }
    }
  }
  std::sort(bins.begin(), bins.end(), [](const Bin& a, const Bin& b) { return a.f < b.f; });
  std::vector<Peak> out;
  for (const Bin& b : bins) {
    Peak p;
    p.f_hz = b.f;
    p.level_left = std::abs(b.l);
    p.level_right = std::abs(b.r);
    p.amplitude = 0.5 * (p.level_left + p.level_right);
    p.phase_left = std::arg(b.l);
    p.phase_right = std::arg(b.r);
    p.bin = static_cast<int>(std::lround(b.f / (48000.0 / 1024)));
    p.bin_left = b.l;
    p.bin_right = b.r;
    out.push_back(p);
  }
  return out;
}

std::vector<double> flat(int count, double a) {
  return std::vector<double>(static_cast<std::size_t>(count), a);
}

struct Fixture {
  AuditionParameters params;
  DirectionModel head{params};
  HarmonicGrouper grouper{params, head};
  SoundTracker sounds{params, head};
  std::vector<bool> shares;
  std::vector<FramePitch> group(const std::vector<Source>& sources, bool motors = false) {
    return grouper.group(peaksOf(sources, head), motors, sounds, shares);
  }
};

TEST(HarmonicGrouper, OneSoundIsOnePitchWithItsHarmonicsAndDirection) {
  Fixture fx;
  const auto pitches = fx.group({{220.0, 30.0, flat(8, 0.05)}});
  ASSERT_EQ(pitches.size(), 1u);
  EXPECT_NEAR(pitches[0].f0_hz, 220.0, 1e-9);
  EXPECT_EQ(pitches[0].harmonic_numbers, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(pitches[0].fundamental_present);
  ASSERT_TRUE(pitches[0].direction);
  std::printf("one sound at 30 deg: %.3f Hz from %.2f deg\n", pitches[0].f0_hz,
              pitches[0].direction->h_alpha_deg);
  EXPECT_NEAR(pitches[0].direction->h_alpha_deg, 30.0, 1.0);
  EXPECT_EQ(fx.shares, std::vector<bool>{false});
}

// A missing fundamental is the pitch, not its second harmonic (Sect. 7.2: a peak may be
// harmonic 1..4 of the pitch); a subharmonic (100 Hz) would leave every other harmonic missing.
TEST(HarmonicGrouper, AMissingFundamentalIsThePitch) {
  Fixture fx;
  std::vector<double> a = flat(8, 0.05);
  a[0] = 0.0;
  const auto pitches = fx.group({{200.0, -20.0, a}});
  ASSERT_EQ(pitches.size(), 1u);
  EXPECT_NEAR(pitches[0].f0_hz, 200.0, 1e-9);
  EXPECT_FALSE(pitches[0].fundamental_present);
  EXPECT_EQ(pitches[0].harmonic_numbers.front(), 2);
}

// Two sounds whose harmonics interleave (a fifth apart, 2:3) are two pitches, each with its
// own direction; their common harmonics (660, 1320, 1980 Hz) carry both, and each pitch's
// direction comes from the peaks only it explains.
TEST(HarmonicGrouper, TwoInterleavedSoundsAreTwoPitchesFromTheirDirections) {
  Fixture fx;
  const auto pitches =
      fx.group({{220.0, -30.0, flat(10, 0.05), 0.4}, {330.0, 20.0, flat(8, 0.04)}});
  ASSERT_EQ(pitches.size(), 2u);
  std::vector<double> f0s = {pitches[0].f0_hz, pitches[1].f0_hz};
  std::sort(f0s.begin(), f0s.end());
  EXPECT_NEAR(f0s[0], 220.0, 0.5);
  EXPECT_NEAR(f0s[1], 330.0, 0.5);
  for (const auto& p : pitches) {
    ASSERT_TRUE(p.direction);
    const double truth = p.f0_hz < 275.0 ? -30.0 : 20.0;
    std::printf("interleaved: %.2f Hz from %.2f deg (truth %.0f)\n", p.f0_hz,
                p.direction->h_alpha_deg, truth);
    EXPECT_NEAR(p.direction->h_alpha_deg, truth, 1.0);
  }
}

// A second sound an octave above from elsewhere shares every harmonic of its own with the
// lower one: the excess energy on the even harmonics, pointing elsewhere, makes it a pitch,
// and the lower one's direction comes from its odd harmonics alone. A shared harmonic counts
// where the lower sound has both neighbours (its expected share is their geometric mean):
// n = 12 of 12 has none above, so the upper pitch has harmonics 1 to 5.
TEST(HarmonicGrouper, AnOctaveFromElsewhereIsFoundOnTheSharedHarmonics) {
  Fixture fx;
  const auto pitches =
      fx.group({{200.0, -30.0, flat(12, 0.05)}, {400.0, 30.0, flat(6, 0.06), 1.1}});
  ASSERT_EQ(pitches.size(), 2u);
  EXPECT_NEAR(pitches[0].f0_hz, 200.0, 0.5);
  EXPECT_NEAR(pitches[1].f0_hz, 400.0, 1.0);
  EXPECT_EQ(pitches[1].harmonic_numbers, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(fx.shares, (std::vector<bool>{true, false}));
  ASSERT_TRUE(pitches[0].direction);
  std::printf("octave pair: lower %.2f deg (truth -30) from its odd harmonics\n",
              pitches[0].direction->h_alpha_deg);
  EXPECT_NEAR(pitches[0].direction->h_alpha_deg, -30.0, 1.0);
}

// The same energy pattern from one place is one instrument with strong even harmonics (a real
// violin's), not two sounds.
TEST(HarmonicGrouper, StrongEvenHarmonicsFromOnePlaceAreOneSound) {
  Fixture fx;
  std::vector<double> a = flat(12, 0.05);
  for (std::size_t i = 1; i < a.size(); i += 2) a[i] = 0.125;  // n = 2, 4, ...: 2.5 times
  const auto pitches = fx.group({{200.0, -30.0, a}});
  ASSERT_EQ(pitches.size(), 1u);
  EXPECT_NEAR(pitches[0].f0_hz, 200.0, 1e-9);
  EXPECT_EQ(fx.shares, std::vector<bool>{false});
}

// A weak octave (1.2 times the lower sound's share: under the excess test's 1.5) is found once
// the tracker holds what the lower sound alone gave there: the ears' relation changed on the
// shared harmonics and not on the others. The motors running disables this (the head's turn
// changes every relation).
TEST(HarmonicGrouper, AWeakOctaveIsFoundFromTheLowerSoundsReference) {
  Fixture fx;
  const Source lower{200.0, -30.0, flat(12, 0.05)};
  const Source weak_upper{400.0, 40.0, flat(6, 0.012), 2.0};
  // Without a reference: one pitch.
  EXPECT_EQ(fx.group({lower, weak_upper}).size(), 1u);
  // The lower sound alone for 0.2 s gives the tracker its reference.
  for (int i = 0; i < 27; ++i) {
    AnalysisFrame frame;
    frame.t = 0.1 + i * 0.0075;
    frame.pitches = fx.group({lower});
    fx.sounds.track(frame, fx.shares);
  }
  ASSERT_NE(fx.sounds.referenceFor(200.0), nullptr);
  EXPECT_EQ(fx.group({lower, weak_upper}, /*motors=*/true).size(), 1u);
  const auto pitches = fx.group({lower, weak_upper});
  ASSERT_EQ(pitches.size(), 2u);
  EXPECT_NEAR(pitches[1].f0_hz, 400.0, 1.0);
  EXPECT_EQ(fx.shares, (std::vector<bool>{true, false}));
  ASSERT_TRUE(pitches[1].direction);
  std::printf("weak octave at 40 deg found with the reference: %.2f Hz from %.2f deg\n",
              pitches[1].f0_hz, pitches[1].direction->h_alpha_deg);
  EXPECT_NEAR(pitches[1].direction->h_alpha_deg, 40.0, 5.0);
}

}  // namespace
}  // namespace avsa::audio
