// Audition on the acoustic propagator's signals: the rigid-sphere head, motor noise while the
// body turns, and stopper bursts.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "avsa/audio/audition.hpp"
#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::audio {
namespace {

using robot::degToRad;
using robot::Joint;
const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

sim::SoundSource violin(double level = 80.0) {
  sim::SoundSource s;
  s.name = "violin";
  s.body = "violin";
  s.signal = sim::HarmonicTone::violin();
  s.level_db_spl = level;
  return s;
}

sim::SoundSource flute(double level, double start_s = 0.0) {
  sim::SoundSource s;
  s.name = "flute";
  s.body = "flute";
  s.signal = sim::HarmonicTone::flute();
  s.level_db_spl = level;
  s.start_s = start_s;
  return s;
}

/// Puts the violin and the flute 2 m from the head at these azimuths (deg, positive right).
void placeAround(sim::World& world, double violin_deg, double flute_deg) {
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  for (const auto& [body, az] :
       {std::pair<const char*, double>{"violin", violin_deg}, {"flute", flute_deg}}) {
    Eigen::Vector3d p = head;
    p.x() += 2.0 * std::cos(degToRad(az));
    p.y() -= 2.0 * std::sin(degToRad(az));
    world.setMocapPose(body, p);
  }
}

/// Azimuth (deg, positive right) of a world point in the head's frame.
double headAzimuth(const sim::World& w, const Eigen::Vector3d& p) {
  const Eigen::Isometry3d head = w.bodyPose("head");
  const Eigen::Vector3d local = head.inverse() * p;
  return -robot::radToDeg(std::atan2(local.y(), local.x()));
}

struct Frame {
  double t;
  double truth;
  std::optional<double> measured;
};

/// Runs world, propagator and audition together; the body follows `yaw_target` from t = 0.3 s.
std::vector<Frame> runScene(double seconds, double yaw_target_deg, double level,
                            const AuditionParameters& ap,
                            std::vector<AnalysisFrame>* all = nullptr) {
  sim::World world(kScene);
  sim::AcousticConfig cfg;
  sim::AcousticPropagator prop(world, cfg, {violin(level)});
  Audition audition(ap);
  prop.capture(world);
  std::vector<Frame> out;
  std::vector<std::pair<double, double>> truth;  // (t, azimuth) every ms
  const Eigen::Vector3d src = world.bodyPose("violin").translation();
  const double dt = world.timestep();
  bool moving = false;
  for (int i = 1; i * dt <= seconds + 1e-9; ++i) {
    if (std::abs(i * dt - 0.3) < dt / 2) {
      robot::GazeCommand c;
      c.body_yaw = degToRad(yaw_target_deg);
      world.command(c);
    }
    world.step(dt);
    prop.capture(world, world.takeStopperHits());
    moving = moving || world.isMoving();
    truth.emplace_back(world.time(), headAzimuth(world, src));
    if (i % 10 == 0) {  // 10 ms blocks
      const auto block = prop.render(480);
      for (auto& f : audition.feed(block, world.isMoving())) {
        // The window centre's truth.
        double az = truth.front().second;
        for (const auto& [t, a] : truth) {
          if (t <= f.t) az = a;
        }
        Frame fr{f.t, az, std::nullopt};
        for (const auto& p : f.pitches) {
          if (std::abs(p.f0_hz - 262.0) < 5.0 && p.direction)
            fr.measured = p.direction->h_alpha_deg;
        }
        out.push_back(fr);
        if (all != nullptr) all->push_back(f);
      }
    }
  }
  return out;
}

TEST(AuditionOnPropagator, SphereHeadDirectionWithinThreeDegrees) {
  for (double az = -60; az <= 60; az += 15) {
    sim::World world(kScene);
    const Eigen::Vector3d head = world.bodyPose("head").translation();
    const double a = degToRad(az);
    world.setMocapPose("violin", head + 2.0 * Eigen::Vector3d(std::cos(a), -std::sin(a), 0.0));
    sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {violin()});
    prop.capture(world);
    Audition audition;  // sphere head, b = 0.18 m
    audition.feed(prop.render(static_cast<std::size_t>(0.5 * 48000)), false);
    audition.finish();
    ASSERT_EQ(audition.tracks().size(), 1u) << az;
    EXPECT_NEAR(audition.tracks()[0].h_alpha_deg, az, 3.0) << az;
    EXPECT_NEAR(audition.tracks()[0].f0_hz, 262.0, 1.0);
  }
}

double meanError(const std::vector<Frame>& frames, double from, double to) {
  double sum = 0.0;
  int n = 0;
  for (const auto& f : frames) {
    if (f.t < from || f.t > to || !f.measured) continue;
    sum += std::abs(*f.measured - f.truth);
    ++n;
  }
  return n > 0 ? sum / n : 1e9;
}

TEST(AuditionOnPropagator, MotorNoiseCancellationKeepsTheDirectionWhileTheBodyTurns) {
  // A quiet violin (58 dB SPL at 1 m, -48 dBFS at the head) while the body turns 40 degrees
  // at 60 deg/s, its motor 95 dB SPL at 0.1 m. Over 55..64 dB the cancellation lowers the
  // error from 5.2..6.5 to 2.9..3.8 degrees.
  AuditionParameters with;
  AuditionParameters without;
  without.noise_cancellation = false;
  const auto a = runScene(1.2, -40.0, 58.0, with);
  const auto b = runScene(1.2, -40.0, 58.0, without);
  const double err_with = meanError(a, 0.33, 1.0);
  const double err_without = meanError(b, 0.33, 1.0);
  EXPECT_LE(err_with, 5.0);
  EXPECT_GT(err_without, err_with + 1.0) << "with " << err_with << ", without " << err_without;
  std::printf("direction error while turning: %.2f deg with cancellation, %.2f deg without\n",
              err_with, err_without);
}

TEST(AuditionOnPropagator, BurstHeuristicRemovesMoreSubbandsAtAStopperHit) {
  // The rule (Sect. 7.1) drops motor-dominated subbands while a motor runs; a stopper burst,
  // broadband and loud, adds many more in the frames that hold it.
  sim::World world(kScene);
  sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {});
  Audition a;
  prop.capture(world);
  robot::GazeCommand c;
  c.neck_pan = degToRad(60.0);  // beyond the 45-degree stopper
  world.command(c);
  std::vector<double> hits;
  std::vector<int> moving;
  int at_hit = 0;
  const double dt = world.timestep();
  for (int i = 1; i <= 1200; ++i) {
    world.step(dt);
    const auto h = world.takeStopperHits();
    for (const auto& hit : h) hits.push_back(hit.t);
    prop.capture(world, h);
    if (i % 10 != 0) continue;
    for (const auto& f : a.feed(prop.render(480), true)) {
      bool near = false;
      for (double t : hits) near = near || std::abs(f.t - t) < 0.012;
      if (near) {
        at_hit = std::max(at_hit, f.burst_subbands);
      } else if (f.t > 0.1 && hits.empty()) {
        moving.push_back(f.burst_subbands);
      }
    }
  }
  ASSERT_EQ(hits.size(), 1u);
  ASSERT_FALSE(moving.empty());
  std::nth_element(moving.begin(), moving.begin() + static_cast<std::ptrdiff_t>(moving.size() / 2),
                   moving.end());
  const int median = moving[moving.size() / 2];
  EXPECT_GE(at_hit, 20);  // twenty adjacent subbands at least
  EXPECT_GT(at_hit, median + 40) << "at the hit " << at_hit << ", while moving " << median;
}

TEST(AuditionOnPropagator, BurstHeuristicKeepsEverythingWhileTheRobotIsStill) {
  sim::World world(kScene);
  sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {violin(95.0)});
  Audition a;
  prop.capture(world);
  int ignored = 0;
  for (const auto& f : a.feed(prop.render(24000), false)) ignored += f.burst_subbands;
  EXPECT_EQ(ignored, 0);
}

/// Every audio event of `duration_s` of `prop`'s sound while the body turns to
/// `body_yaw_deg` from `turn_at_s` on, fed in 10-step blocks as the loop does.
std::vector<AudioEvent> eventsThroughATurn(sim::World& world, sim::AcousticPropagator& prop,
                                           double duration_s, double turn_at_s,
                                           double body_yaw_deg) {
  Audition audition;
  std::vector<AudioEvent> events;
  const double dt = world.timestep();
  for (int i = 1; i * dt <= duration_s + 1e-9; ++i) {
    if (std::abs(i * dt - turn_at_s) < dt / 2) {
      robot::GazeCommand c;
      c.body_yaw = degToRad(body_yaw_deg);
      world.command(c);
    }
    world.step(dt);
    prop.capture(world, world.takeStopperHits());
    if (i % 10 == 0) {
      audition.feed(prop.render(480), world.isMoving());
      for (const auto& e : audition.takeEvents()) events.push_back(e);
    }
  }
  audition.finish();
  for (const auto& e : audition.takeEvents()) events.push_back(e);
  return events;
}

// While the head turns every harmonic's interaural relation changes with it, the higher ones
// faster: that is no second sound an octave or a twelfth up (a 262 Hz violin gave 524 and
// 787 Hz onsets during a 40-degree turn, and 524 Hz is the flute's pitch).
TEST(AuditionOnPropagator, ASoundThroughATurnHasNoOctaveOrTwelfthAboveIt) {
  for (const double start_deg : {35.0, -20.0}) {
    sim::World world(kScene);
    placeAround(world, start_deg, 170.0);  // the flute, silent here, out of the way
    sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {violin(70.0)});
    prop.capture(world);
    const auto events = eventsThroughATurn(world, prop, 2.5, 0.6, start_deg > 0 ? 40.0 : -40.0);
    int onsets = 0;
    int above = 0;
    for (const auto& e : events) {
      if (e.type != AudioEvent::Type::kOnset) continue;
      ++onsets;
      if (e.f0_hz > 1.5 * 262.0) ++above;
    }
    std::printf("violin from %.0f degrees through a 40-degree turn: %d onsets, %d above it\n",
                start_deg, onsets, above);
    EXPECT_EQ(onsets, 1) << start_deg;
    EXPECT_EQ(above, 0) << start_deg;
  }
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

// An octave pair starting 0.15 s apart (the violin, 262 Hz, 15 degrees right; the flute,
// 525 Hz, 30 degrees left; 2 m, free of the room): every harmonic of the flute is one of the
// violin's. Each is one sound (no split track, no second onset), and each onset's direction is
// within 3 degrees of the truth, the flute's from the shared peaks with the violin explained
// away (docs/audition.md, "Octave pairs"). Before, the flute came out at -42 degrees.
TEST(AuditionOnPropagator, AnOctavePairStartingTogetherGivesTwoSoundsInTheirDirections) {
  sim::World world(kScene);
  placeAround(world, 15.0, -30.0);
  sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {violin(80.0), flute(80.0, 0.15)});
  prop.capture(world);
  Audition audition;
  audition.feed(prop.render(static_cast<std::size_t>(1.5 * 48000)), false);
  audition.finish();
  std::vector<AudioEvent> onsets;
  for (const auto& e : audition.takeEvents()) {
    if (e.type == AudioEvent::Type::kOnset) onsets.push_back(e);
  }
  ASSERT_EQ(onsets.size(), 2u);
  for (const auto& e : onsets) {
    const bool is_flute = std::abs(e.f0_hz - 525.0) < 10.0;
    std::printf("%s onset at %.3f s: %.2f deg\n", is_flute ? "flute" : "violin", e.t,
                e.h_alpha_deg);
    EXPECT_NEAR(e.h_alpha_deg, is_flute ? -30.0 : 15.0, 3.0);
    // Within three hops of its start (the half-power point of a 20 ms attack).
    EXPECT_NEAR(e.t, is_flute ? 0.15 : 0.0, 3 * 360.0 / 48000 + 0.02);
  }
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

// A source 20 dB below another while the body turns 40 degrees under its motor noise: the
// quiet violin (60 dB SPL) stays one sound (one onset), as does the flute (80 dB SPL). Before
// the track hold, motor noise split the quiet one into several re-onsets.
TEST(AuditionOnPropagator, AQuietSourceStaysOneSoundThroughATurn) {
  sim::World world(kScene);
  placeAround(world, 20.0, -25.0);
  sim::AcousticPropagator prop(world, sim::AcousticConfig{}, {violin(60.0), flute(80.0)});
  prop.capture(world);
  const auto events = eventsThroughATurn(world, prop, 2.0, 0.5, 40.0);
  int violin_onsets = 0;
  int flute_onsets = 0;
  for (const auto& e : events) {
    if (e.type != AudioEvent::Type::kOnset) continue;
    if (std::abs(e.f0_hz - 262.0) < 8.0) ++violin_onsets;
    if (std::abs(e.f0_hz - 525.0) < 15.0) ++flute_onsets;
  }
  EXPECT_EQ(violin_onsets, 1);
  EXPECT_EQ(flute_onsets, 1);
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

/// Tracks of a still robot hearing `sources` (placed by placeAround) for `seconds`.
std::vector<PitchTrack> tracksOf(sim::World& world, std::vector<sim::SoundSource> sources,
                                 double seconds) {
  sim::AcousticPropagator prop(world, sim::AcousticConfig{}, std::move(sources));
  prop.capture(world);
  Audition audition;
  audition.feed(prop.render(static_cast<std::size_t>(seconds * 48000)), false);
  audition.finish();
  return audition.tracks();
}

// A bowed violin note from the General MIDI SoundFont (G4, 392 Hz, 2.5 s) with a 30-cent
// vibrato at 5.5 Hz, 25 degrees right at 2 m: one sound for the whole note (its pitch moves by
// 3.5 % peak to peak, beyond the 3 % harmonic tolerance of a fixed pitch), at its direction.
TEST(AuditionOnPropagator, ABowedViolinNoteWithVibratoIsOneSound) {
  sim::World world(kScene);
  placeAround(world, 25.0, -60.0);
  sim::SoundSource v;
  v.name = "violin";
  v.body = "violin";
  sim::InstrumentSignal note;
  note.program = 40;
  note.notes = {{0.1, 2.5, 67, 100}};
  note.vibrato_cents = 30.0;
  note.loop = false;
  v.signal = note;
  v.level_db_spl = 75.0;
  const auto tracks = tracksOf(world, {v}, 3.2);
  int long_tracks = 0;
  for (const auto& t : tracks) {
    std::printf("track %d: %.1f Hz, %.3f-%.3f s, %.2f deg\n", t.id, t.f0_hz, t.onset_s, t.offset_s,
                t.h_alpha_deg);
    if (t.offset_s - t.onset_s < 0.2) continue;
    ++long_tracks;
    EXPECT_NEAR(t.f0_hz, 392.0, 392.0 * 0.02);
    EXPECT_NEAR(t.onset_s, 0.1, 0.1);
    EXPECT_GT(t.offset_s, 2.5);  // the note is bowed to 2.6 s, then released
    EXPECT_NEAR(t.h_alpha_deg, 25.0, 3.0);
  }
  EXPECT_EQ(long_tracks, 1);
}

// eSpeak NG speaking 30 degrees left at 1.5 m: its voiced parts are harmonic sounds in the
// speaker's direction, at a voice's pitch (80 to 300 Hz). A female voice (en+f3, about
// 200 Hz) has its harmonics 4 bins or more apart in the 1024-point Hann spectrum (Sect. 7):
// most of its voiced time is at its pitch. A male one (about 105 Hz) has them 2.2 bins apart,
// where neighbouring harmonics' main lobes overlap and bend each other's frequencies: part
// of its time goes to a pitch at 2 to 10 times its own (docs/audition.md, "Real sounds").
TEST(AuditionOnPropagator, TheVoicedPartsOfSpeechAreHarmonicSoundsInItsDirection) {
  for (const char* voice_name : {"en+f3", "en"}) {
    const bool female = std::string(voice_name) == "en+f3";
    sim::World world(kScene);
    const Eigen::Vector3d head = world.bodyPose("head").translation();
    Eigen::Vector3d p = head;
    p.x() += 1.5 * std::cos(degToRad(-30.0));
    p.y() -= 1.5 * std::sin(degToRad(-30.0));
    world.setMocapPose("violin", p);
    world.setMocapPose("flute", head + Eigen::Vector3d(3.0, 1.5, 0.0));
    sim::SoundSource s;
    s.name = "talker";
    s.body = "violin";
    sim::SpeechSignal speech;
    speech.text = "Good morning. Would you please look over here, at me.";
    speech.voice = voice_name;
    speech.loop = false;
    s.signal = speech;
    s.level_db_spl = 70.0;
    const auto tracks = tracksOf(world, {s}, 4.5);
    double total = 0.0;
    double voice = 0.0;
    double aimed = 0.0;
    int unvoiced = 0;
    for (const auto& t : tracks) {
      const double d = t.offset_s - t.onset_s;
      if (t.broadband) {  // a stretch of consonants away from any voiced part: noise from there
        ++unvoiced;
        EXPECT_NEAR(t.h_alpha_deg, -30.0, 5.0);
        continue;
      }
      total += d;
      if (t.f0_hz >= 80.0 && t.f0_hz <= 300.0) voice += d;
      if (std::abs(t.h_alpha_deg + 30.0) <= 5.0) aimed += d;
    }
    const auto harmonic = tracks.size() - static_cast<std::size_t>(unvoiced);
    std::printf(
        "%s: %zu harmonic sounds, %.2f s: %.0f %% at a voice's pitch, %.0f %% within "
        "5 deg; %d without pitch\n",
        voice_name, harmonic, total, 100 * voice / total, 100 * aimed / total, unvoiced);
    EXPECT_GE(harmonic, 3u);
    EXPECT_GT(voice, 0.5);
    EXPECT_GE(voice / total, female ? 2.0 / 3.0 : 0.5);
    EXPECT_GE(aimed / total, 0.8);
  }
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

/// A source of white noise at `azimuth` (head frame, positive right) and 2 m, on over
/// [on, off) with the given ramps; every sound audition reports over `seconds`.
std::vector<PitchTrack> broadbandTracks(double azimuth, bool sphere, double on, double off,
                                        double attack_s, double release_s, double seconds,
                                        bool room = false) {
  sim::World world(kScene);
  placeAround(world, azimuth, azimuth > 0 ? -60.0 : 60.0);
  sim::SoundSource s;
  s.name = "noise";
  s.body = "violin";
  s.signal = sim::NoiseSignal{};
  s.level_db_spl = 70.0;
  s.start_s = on;
  s.stop_s = off;
  s.attack_s = attack_s;
  s.release_s = release_s;
  sim::AcousticConfig cfg;
  if (room) {  // plaster walls, a carpet, order 12 and the tail (Eyring RT60 0.8 s)
    cfg.room.enabled = true;
    cfg.room.max_order = 12;
    cfg.room.late_tail = true;
    cfg.room.absorption = sim::RoomConfig::uniformAbsorption(0.1);
    cfg.room.absorption[4].fill(0.3);
  }
  AuditionParameters ap;
  if (!sphere) {
    cfg.head = sim::HeadModel::kNone;
    ap.head = HeadGeometry::kNone;
    ap.mic_spacing = (world.sitePose("mic_ext_left").translation() -
                      world.sitePose("mic_ext_right").translation())
                         .norm();
  }
  sim::AcousticPropagator prop(world, cfg, {s});
  prop.capture(world);
  Audition audition(ap);
  audition.feed(prop.render(static_cast<std::size_t>(seconds * 48000)), false);
  audition.finish();
  return audition.tracks();
}

// White noise for 1 s at -80 to 80 degrees, 2 m: one sound without pitch from its direction,
// within 3 degrees free field and 5 on the sphere head, with its onset and offset.
TEST(Broadband, WhiteNoiseIsOneSoundWithoutPitchInItsDirection) {
  for (const bool sphere : {false, true}) {
    double worst = 0.0;
    for (double az = -80.0; az <= 80.0; az += 20.0) {
      const auto tracks = broadbandTracks(az, sphere, 0.5, 1.5, 0.02, 0.05, 2.0);
      ASSERT_EQ(tracks.size(), 1u) << (sphere ? "sphere " : "free field ") << az << " deg";
      const auto& t = tracks[0];
      EXPECT_TRUE(t.broadband);
      EXPECT_EQ(t.f0_hz, 0.0);
      EXPECT_NEAR(t.onset_s, 0.5, 0.03);
      EXPECT_NEAR(t.offset_s, 1.5, 0.05);
      worst = std::max(worst, std::abs(t.h_alpha_deg - az));
      EXPECT_NEAR(t.h_alpha_deg, az, sphere ? 5.0 : 3.0) << az << " deg";
    }
    std::printf("white noise, %s: worst direction error %.2f deg over -80..80\n",
                sphere ? "sphere head" : "free field", worst);
  }
}

// A clap: 20 ms of noise with a 1 ms onset and a 10 ms decay. One short sound in its direction.
TEST(Broadband, AClapIsOneShortSoundInItsDirection) {
  for (const bool sphere : {false, true}) {
    double worst = 0.0;
    for (double az = -80.0; az <= 80.0; az += 40.0) {
      const auto tracks = broadbandTracks(az, sphere, 0.6, 0.62, 0.001, 0.01, 1.2);
      ASSERT_EQ(tracks.size(), 1u) << (sphere ? "sphere " : "free field ") << az << " deg";
      const auto& t = tracks[0];
      EXPECT_TRUE(t.broadband);
      EXPECT_NEAR(t.onset_s, 0.6, 0.03);
      EXPECT_LT(t.offset_s - t.onset_s, 0.1);
      worst = std::max(worst, std::abs(t.h_alpha_deg - az));
      EXPECT_NEAR(t.h_alpha_deg, az, sphere ? 5.0 : 3.0) << az << " deg";
    }
    std::printf("clap, %s: worst direction error %.2f deg over -80..80\n",
                sphere ? "sphere head" : "free field", worst);
  }
}

// In a reverberant room (Eyring RT60 0.8 s) a clap's direct sound still gives its direction
// within 5 degrees on the sphere head (the frames of its reverberant decay have little
// coherence, so none of them points elsewhere).
TEST(Broadband, AClapInAReverberantRoomIsOneSoundInItsDirection) {
  double worst = 0.0;
  for (double az = -60.0; az <= 60.0; az += 40.0) {
    const auto tracks = broadbandTracks(az, true, 0.6, 0.62, 0.001, 0.01, 1.5, true);
    for (const auto& t : tracks)
      std::printf("  %.0f deg: %s %.1f Hz %.3f-%.3f s at %.2f\n", az,
                  t.broadband ? "broadband" : "pitch", t.f0_hz, t.onset_s, t.offset_s,
                  t.h_alpha_deg);
    ASSERT_EQ(tracks.size(), 1u) << az << " deg";
    worst = std::max(worst, std::abs(tracks[0].h_alpha_deg - az));
    EXPECT_NEAR(tracks[0].h_alpha_deg, az, 5.0);
  }
  std::printf("clap in a reverberant room, sphere head: worst %.2f deg\n", worst);
}

// Nothing but the microphones' self-noise, then the body turning 40 degrees (motor noise and
// the stopper-free run of the joints): no sound at all. A violin alone: its one harmonic
// sound and no sound without pitch (its attack and release are its own).
TEST(Broadband, ASilentRoomAndTheRobotsOwnMotorsGiveNothingAHarmonicSoundNoBroadband) {
  sim::World world(kScene);
  placeAround(world, 20.0, -20.0);
  sim::AcousticPropagator silent(world, sim::AcousticConfig{}, {});
  silent.capture(world);
  const auto events = eventsThroughATurn(world, silent, 3.0, 0.5, 40.0);
  EXPECT_TRUE(events.empty()) << events.size() << " events in a silent room";
  sim::World w2(kScene);
  placeAround(w2, 20.0, -20.0);
  const auto tracks = tracksOf(w2, {violin(80.0)}, 2.0);
  int broadband = 0;
  for (const auto& t : tracks) broadband += t.broadband ? 1 : 0;
  EXPECT_EQ(broadband, 0);
  EXPECT_EQ(tracks.size(), 1u);
  // A violin's note and its reverberation in a room (order 12 with the tail): the decaying
  // harmonics after its offset are its own, no sound without pitch.
  sim::World w3(kScene);
  placeAround(w3, 20.0, -20.0);
  sim::AcousticConfig cfg;
  cfg.room.enabled = true;
  cfg.room.max_order = 12;
  cfg.room.late_tail = true;
  cfg.room.absorption = sim::RoomConfig::uniformAbsorption(0.1);
  sim::SoundSource note = violin(80.0);
  note.stop_s = 1.0;
  sim::AcousticPropagator prop(w3, cfg, {note});
  prop.capture(w3);
  Audition audition;
  audition.feed(prop.render(static_cast<std::size_t>(2.5 * 48000)), false);
  audition.finish();
  int reverberant = 0;
  for (const auto& t : audition.tracks()) reverberant += t.broadband ? 1 : 0;
  EXPECT_EQ(reverberant, 0);
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

/// A steady noise (a fan, air conditioning) at `level` dB SPL from t = 0 at 35 degrees, 2 m,
/// and optionally a clap (20 ms of white noise, 1 ms attack, 10 ms decay) 20 dB above it
/// from -40 degrees at `clap_s`.
sim::AcousticPropagator steadyNoise(sim::World& world, sim::NoiseSignal::Color color, double level,
                                    std::uint64_t seed, double clap_s = -1.0) {
  placeAround(world, 35.0, -40.0);
  sim::SoundSource fan;
  fan.name = "fan";
  fan.body = "violin";
  fan.signal = sim::NoiseSignal{color};
  fan.level_db_spl = level;
  std::vector<sim::SoundSource> sources = {fan};
  if (clap_s >= 0.0) {
    sim::SoundSource clap;
    clap.name = "clap";
    clap.body = "flute";
    clap.signal = sim::NoiseSignal{};
    clap.level_db_spl = level + 20.0;
    clap.start_s = clap_s;
    clap.stop_s = clap_s + 0.02;
    clap.attack_s = 0.001;
    clap.release_s = 0.01;
    sources.push_back(clap);
  }
  sim::AcousticConfig cfg;
  cfg.seed = seed;
  sim::AcousticPropagator prop(world, cfg, sources);
  prop.capture(world);
  return prop;
}

// A noise that is there from the start and never changes is background, never a sound: white
// and pink, 40 to 70 dB SPL, several seeds, 20 s still and 12 s with the body turning 40
// degrees (the bands the motors mask come back afterwards). Before this, the background was
// a minimum tracker sitting at the noise's dips, and 4 of these 32 runs announced a sound.
TEST(Broadband, ASteadyNoiseFromTheStartIsNeverASound) {
  int runs = 0;
  for (const auto color : {sim::NoiseSignal::Color::kWhite, sim::NoiseSignal::Color::kPink}) {
    const char* name = color == sim::NoiseSignal::Color::kWhite ? "white" : "pink";
    for (const double level : {40.0, 50.0, 60.0, 70.0}) {
      for (const std::uint64_t seed : {5u, 6u}) {
        sim::World still(kScene);
        auto prop = steadyNoise(still, color, level, seed);
        Audition audition;
        audition.feed(prop.render(static_cast<std::size_t>(20 * 48000)), false);
        audition.finish();
        EXPECT_TRUE(audition.tracks().empty())
            << name << " " << level << " dB, seed " << seed << ": " << audition.tracks().size()
            << " sounds, the first at " << audition.tracks()[0].onset_s << " s";
        sim::World turning(kScene);
        auto turned = steadyNoise(turning, color, level, seed + 10);
        const auto events = eventsThroughATurn(turning, turned, 12.0, 4.0, 40.0);
        EXPECT_TRUE(events.empty()) << name << " " << level << " dB, seed " << seed + 10
                                    << ", turning: " << events.size() << " events";
        runs += 2;
      }
    }
  }
  std::printf("steady noise: %d runs (512 s of noise), no sound announced\n", runs);
}

// A clap 20 dB above the steady noise is still announced, once, from its direction (the
// detector wants 10 dB over the background per subband; the background is the noise and the
// microphones' self-noise, 40 dB SPL).
TEST(Broadband, AClapOverASteadyNoiseIsStillOneSoundInItsDirection) {
  double worst = 0.0;
  for (const auto color : {sim::NoiseSignal::Color::kWhite, sim::NoiseSignal::Color::kPink}) {
    for (const double level : {40.0, 55.0, 70.0}) {
      sim::World world(kScene);
      auto prop = steadyNoise(world, color, level, 7, 3.0);
      Audition audition;
      audition.feed(prop.render(static_cast<std::size_t>(4 * 48000)), false);
      audition.finish();
      const auto& tracks = audition.tracks();
      ASSERT_EQ(tracks.size(), 1u) << level << " dB";
      EXPECT_TRUE(tracks[0].broadband);
      EXPECT_NEAR(tracks[0].onset_s, 3.0, 0.03);
      EXPECT_LT(tracks[0].offset_s - tracks[0].onset_s, 0.15);
      const double truth = headAzimuth(world, world.bodyPose("flute").translation());
      worst = std::max(worst, std::abs(tracks[0].h_alpha_deg - truth));
      EXPECT_NEAR(tracks[0].h_alpha_deg, truth, 5.0) << level << " dB";
    }
  }
  std::printf("clap 20 dB over a steady noise: worst direction error %.2f deg\n", worst);
}

}  // namespace
}  // namespace avsa::audio
