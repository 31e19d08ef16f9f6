// Following pitches and broadband sounds over frames (Sect. 7.2, 7.4) on its own: frames made
// by hand, so onset and offset times, directions and events follow from the frames.
#include "tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "direction_model.hpp"

namespace avsa::audio {
namespace {

constexpr double kHop = 0.0075;

/// A pitch of f0 with `count` harmonics of amplitude a, from azimuth h (confidence 1).
FramePitch pitch(double f0, double a, double h, int count = 4) {
  FramePitch fp;
  fp.f0_hz = f0;
  for (int n = 1; n <= count; ++n) {
    Peak p;
    p.f_hz = n * f0;
    p.amplitude = a;
    p.bin_left = {a, 0.0};
    p.bin_right = {0.0, a};
    fp.harmonic_numbers.push_back(n);
    fp.harmonics.push_back(p);
  }
  fp.direction = Direction{h, 90.0 - h, 1.0, count};
  return fp;
}

struct Fixture {
  AuditionParameters params;
  DirectionModel head{params};
  SoundTracker sounds{params, head};
  double t = 0.0;
  /// One frame at the next hop with these pitches (and the head's yaw, if given).
  void frame(std::vector<FramePitch> pitches, std::optional<double> yaw = std::nullopt,
             bool motors = false) {
    AnalysisFrame f;
    f.t = t;
    f.pitches = std::move(pitches);
    f.head_yaw_deg = yaw;
    f.motors_active = motors;
    sounds.track(f, std::vector<bool>(f.pitches.size(), false));
    t += kHop;
  }
};

// Onset and offset are the first and last frames at half power or more (a quarter of the
// median power): quiet frames at 0.3 of the amplitude (power 0.09) before and after do not
// count; the onset event comes once 50 ms (min_track_s) lie between them, and the offset
// event after a gap longer than track_gap_s.
TEST(SoundTracker, OnsetAndOffsetAreAtHalfPowerAndEventsFollow) {
  Fixture fx;
  for (int i = 0; i < 2; ++i) fx.frame({pitch(440.0, 0.03, 10.0)});
  const double first_full = fx.t;
  for (int i = 0; i < 60; ++i) fx.frame({pitch(440.0, 0.1, 10.0)});
  const double last_full = fx.t - kHop;
  for (int i = 0; i < 5; ++i) fx.frame({pitch(440.0, 0.03, 10.0)});
  for (int i = 0; i < 10; ++i) fx.frame({});  // 75 ms of silence: longer than the 40 ms gap
  const auto events = fx.sounds.takeEvents();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].type, AudioEvent::Type::kOnset);
  EXPECT_EQ(events[1].type, AudioEvent::Type::kOffset);
  EXPECT_NEAR(events[0].t, first_full, 1e-9);
  EXPECT_NEAR(events[1].t, last_full, 1e-9);
  EXPECT_NEAR(events[0].f0_hz, 440.0, 1e-9);
  EXPECT_NEAR(events[0].h_alpha_deg, 10.0, 1e-9);
  const auto& tracks = fx.sounds.tracks();
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_TRUE(tracks[0].ended);
  EXPECT_EQ(tracks[0].harmonic_numbers, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(tracks[0].direction_track.size(), 67u);
}

// A pitch shorter than min_track_s (50 ms) makes no sound; a gap shorter than track_gap_s
// does not end one.
TEST(SoundTracker, ShortPitchesAreDroppedAndShortGapsBridged) {
  Fixture fx;
  for (int i = 0; i < 5; ++i) fx.frame({pitch(300.0, 0.1, 0.0)});  // 30 ms
  for (int i = 0; i < 10; ++i) fx.frame({});
  EXPECT_TRUE(fx.sounds.takeEvents().empty());
  EXPECT_TRUE(fx.sounds.tracks().empty());
  for (int i = 0; i < 20; ++i) fx.frame({pitch(300.0, 0.1, 0.0)});
  for (int i = 0; i < 4; ++i) fx.frame({});  // 30 ms: bridged
  for (int i = 0; i < 20; ++i) fx.frame({pitch(300.0, 0.1, 0.0)});
  fx.sounds.finish();
  const auto events = fx.sounds.takeEvents();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(fx.sounds.tracks().size(), 1u);
}

// A sound an octave above a sounding one may be hidden under its harmonics: it holds for
// track_hold_s (0.5 s) instead of track_gap_s, and so does any sound while the motors run.
TEST(SoundTracker, ASoundUnderAnOctaveBelowOrMotorNoiseHoldsLonger) {
  Fixture fx;
  for (int i = 0; i < 20; ++i) fx.frame({pitch(200.0, 0.1, -30.0), pitch(400.0, 0.1, 30.0)});
  fx.sounds.takeEvents();                                             // two onsets
  for (int i = 0; i < 40; ++i) fx.frame({pitch(200.0, 0.1, -30.0)});  // 0.3 s
  EXPECT_TRUE(fx.sounds.takeEvents().empty());
  for (int i = 0; i < 40; ++i) fx.frame({pitch(200.0, 0.1, -30.0)});  // 0.6 s in all
  auto events = fx.sounds.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, AudioEvent::Type::kOffset);
  EXPECT_NEAR(events[0].f0_hz, 400.0, 1e-9);
  // Motors: 0.3 s without the pitch keeps it.
  Fixture m;
  for (int i = 0; i < 20; ++i) m.frame({pitch(500.0, 0.1, 0.0)});
  for (int i = 0; i < 40; ++i) m.frame({}, std::nullopt, /*motors=*/true);
  events = m.sounds.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, AudioEvent::Type::kOnset);
}

// With the head's yaw, each direction is also in the world frame (h - yaw: the yaw is positive
// to the left): a source fixed in the world stays one place while the head turns, and the
// offset carries the head-frame direction of the last 0.1 s.
TEST(SoundTracker, WorldDirectionsHoldWhileTheHeadTurns) {
  Fixture fx;
  for (int i = 0; i < 80; ++i) {
    const double yaw = -0.25 * i;  // the head turns right, 20 degrees in 0.6 s
    fx.frame({pitch(262.0, 0.1, 20.0 + yaw)}, yaw);
  }
  fx.sounds.finish();
  const auto events = fx.sounds.takeEvents();
  ASSERT_EQ(events.size(), 2u);
  ASSERT_TRUE(events[0].azimuth_world_deg);
  ASSERT_TRUE(events[1].azimuth_world_deg);
  EXPECT_NEAR(*events[0].azimuth_world_deg, 20.0, 1e-9);
  EXPECT_NEAR(*events[1].azimuth_world_deg, 20.0, 1e-9);
  // The last 0.1 s: frames 67..79 (t within 0.1 s of the last), h = 20 - 0.25 i.
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < 80; ++i) {
    if (i * kHop >= 79 * kHop - 0.1 - 1e-9) {
      sum += 20.0 - 0.25 * i;
      ++count;
    }
  }
  EXPECT_NEAR(events[1].h_alpha_deg, sum / count, 1e-9);
  const auto& track = fx.sounds.tracks().at(0);
  ASSERT_TRUE(track.azimuth_world_deg);
  EXPECT_NEAR(*track.azimuth_world_deg, 20.0, 1e-9);
}

// The reference is what the sound alone gave at each harmonic (R / L, level, frequency); it
// is not renewed on harmonics a sound above shares, and it is renewed where it still agrees.
TEST(SoundTracker, TheReferenceIsWhatTheSoundAloneGave) {
  Fixture fx;
  EXPECT_EQ(fx.sounds.referenceFor(440.0), nullptr);
  fx.frame({pitch(440.0, 0.1, 10.0)});
  const SoundReference* ref = fx.sounds.referenceFor(440.0);
  ASSERT_NE(ref, nullptr);
  EXPECT_EQ(fx.sounds.referenceFor(470.0), nullptr);  // 6.8 % off: another pitch
  for (int n = 1; n <= 4; ++n) {
    ASSERT_TRUE(ref->has(n));
    EXPECT_NEAR(std::abs(ref->ratio[static_cast<std::size_t>(n)] - std::complex<double>(0, 1)), 0.0,
                1e-12);
    EXPECT_NEAR(ref->level[static_cast<std::size_t>(n)], 0.1, 1e-12);
    EXPECT_NEAR(ref->f_hz[static_cast<std::size_t>(n)], 440.0 * n, 1e-9);
  }
  EXPECT_FALSE(ref->has(5));
  EXPECT_NEAR(ref->h_alpha_deg, 10.0, 1e-12);
  // The same sound: residual 0. A peak whose R / L turned by 0.5 rad: |1 - e^{0.5i}| = 0.495.
  FramePitch same = pitch(440.0, 0.1, 10.0);
  EXPECT_NEAR(ref->residual(same.harmonics[1], 2, fx.head), 0.0, 1e-12);
  Peak turned = same.harmonics[1];
  turned.bin_right *= std::polar(1.0, 0.5);
  EXPECT_NEAR(ref->residual(turned, 2, fx.head), 2.0 * std::sin(0.25), 1e-12);
  // Shared with a sound above: not renewed.
  AnalysisFrame f;
  f.t = fx.t;
  FramePitch other = pitch(440.0, 0.2, 10.0);
  for (auto& h : other.harmonics) h.bin_left = {0.2, 0.0};
  f.pitches = {other};
  fx.sounds.track(f, {true});
  EXPECT_NEAR(fx.sounds.referenceFor(440.0)->level[1], 0.1, 1e-12);
  f.t += kHop;
  fx.sounds.track(f, {false});
  EXPECT_NEAR(fx.sounds.referenceFor(440.0)->level[1], 0.2, 1e-12);
}

// A broadband sound (no pitch) becomes a sound with f0 0 and the median of its frames'
// directions, announced 0.1 s after it began; within 10 degrees of a harmonic sound it is that
// sound's own (a bow's noise) and makes no event.
TEST(SoundTracker, BroadbandSoundsAreAnnouncedOrAttributed) {
  Fixture fx;
  const auto bbFrame = [&](double h, bool rising, std::vector<FramePitch> pitches = {}) {
    AnalysisFrame f;
    f.t = fx.t;
    f.pitches = std::move(pitches);
    f.broadband_active = true;
    f.broadband_rising = rising;
    f.broadband_h_deg = h;
    fx.sounds.track(f, std::vector<bool>(f.pitches.size(), false));
    fx.sounds.trackBroadband(f);
    fx.t += kHop;
  };
  const auto quiet = [&](int frames) {
    for (int i = 0; i < frames; ++i) {
      AnalysisFrame f;
      f.t = fx.t;
      fx.sounds.track(f, {});
      fx.sounds.trackBroadband(f);
      fx.t += kHop;
    }
  };
  // Not rising: nothing begins.
  for (int i = 0; i < 20; ++i) bbFrame(40.0, false);
  quiet(10);
  EXPECT_TRUE(fx.sounds.takeEvents().empty());
  const double onset = fx.t;
  bbFrame(39.0, true);
  for (int i = 0; i < 19; ++i) bbFrame(i % 2 == 0 ? 40.0 : 41.0, false);
  quiet(10);
  auto events = fx.sounds.takeEvents();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_TRUE(events[0].broadband);
  EXPECT_EQ(events[0].f0_hz, 0.0);
  EXPECT_NEAR(events[0].t, onset, 1e-9);
  EXPECT_NEAR(events[0].h_alpha_deg, 40.0, 1e-9);
  EXPECT_EQ(events[1].type, AudioEvent::Type::kOffset);
  EXPECT_NEAR(events[1].t, onset + 19 * kHop, 1e-9);
  // Beside a violin 5 degrees away: its own.
  for (int i = 0; i < 10; ++i) fx.frame({pitch(392.0, 0.1, -25.0)});
  fx.sounds.takeEvents();
  bbFrame(-20.0, true, {pitch(392.0, 0.1, -25.0)});
  for (int i = 0; i < 19; ++i) bbFrame(-20.0, false, {pitch(392.0, 0.1, -25.0)});
  quiet(10);
  for (const auto& e : fx.sounds.takeEvents()) EXPECT_FALSE(e.broadband);
}

}  // namespace
}  // namespace avsa::audio
