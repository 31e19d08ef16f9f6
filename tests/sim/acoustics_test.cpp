#include "avsa/sim/acoustics.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numeric>

#include "avsa/common/error.hpp"
#include "avsa/robot/sphere_head.hpp"

#include "../support/wav_file.hpp"

namespace avsa::sim {
namespace {

using robot::AudioBlock;
using robot::degToRad;
using robot::Joint;
constexpr double kFs = AudioBlock::kSampleRate;
const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

AcousticConfig quietConfig(HeadModel head) {
  AcousticConfig c;
  c.head = head;
  c.motors.enabled = false;
  c.self_noise_dbfs = -std::numeric_limits<double>::infinity();
  return c;
}

SoundSource toneAt(const std::string& body, HarmonicTone tone, double level = 80.0) {
  SoundSource s;
  s.name = body + "_tone";
  s.body = body;
  s.signal = std::move(tone);
  s.level_db_spl = level;
  return s;
}

HarmonicTone pureTone(double f) {
  return {f, {1.0}, 0.0, 5.0};
}

/// Complex amplitude of frequency f in x[n0, n0 + len): 2/N sum x e^{-i w n}, phase referred to
/// sample 0 of the session clock.
std::complex<double> phasor(const std::vector<float>& x, std::int64_t first_sample, std::size_t n0,
                            std::size_t len, double f) {
  std::complex<double> sum = 0.0;
  for (std::size_t i = n0; i < n0 + len; ++i) {
    const double t = static_cast<double>(first_sample + static_cast<std::int64_t>(i)) / kFs;
    sum += static_cast<double>(x[i]) * std::exp(std::complex<double>(0.0, -2.0 * M_PI * f * t));
  }
  return 2.0 / static_cast<double>(len) * sum;
}

double wrapPi(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

double rms(const std::vector<float>& x, std::size_t n0, std::size_t n1) {
  double e = 0.0;
  for (std::size_t i = n0; i < n1; ++i) e += static_cast<double>(x[i]) * x[i];
  return std::sqrt(e / static_cast<double>(n1 - n0));
}

TEST(AcousticPropagator, FreeFieldDelayIsDistanceOverCAndLevelFollowsInverseDistance) {
  double worst_delay = 0.0;
  double worst_level = 0.0;
  for (const double d : {0.5, 1.0, 2.0, 4.0}) {
    SCOPED_TRACE("distance " + std::to_string(d));
    World world(kScene);
    const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
    const Eigen::Vector3d dir = Eigen::Vector3d(0.8, 0.5, 0.2).normalized();
    world.setMocapPose("violin", mic + d * dir);
    // 100 Hz with 20 harmonics: the phase slope over the harmonics gives the delay.
    HarmonicTone comb{100.0, std::vector<double>(20, 1.0), 0.0, 5.0};
    AcousticPropagator prop(world, quietConfig(HeadModel::kNone), {toneAt("violin", comb)});
    prop.capture(world);
    const AudioBlock b = prop.render(static_cast<std::size_t>(0.5 * kFs));
    for (const int ch : {AudioBlock::kExternalLeft, AudioBlock::kExternalRight}) {
      const Eigen::Vector3d m =
          world.sitePose(ch == 0 ? "mic_ext_left" : "mic_ext_right").translation();
      const double r = (world.bodyPose("violin").translation() - m).norm();
      const double expected = r / 340.0;
      // Phases of the harmonics relative to the expectation: their slope is the delay error.
      double num = 0.0;
      double den = 0.0;
      for (int h = 1; h <= 20; ++h) {
        const double f = 100.0 * h;
        const auto z =
            phasor(b.channels[static_cast<std::size_t>(ch)], b.first_sample, 9600, 14400, f);
        // Emitted: sin(2 pi f t) = phase -pi/2; received: -pi/2 - 2 pi f tau.
        const double residual = wrapPi(std::arg(z) + M_PI / 2 + 2.0 * M_PI * f * expected);
        num += f * residual;
        den += f * f;
      }
      const double delay_error_samples = -num / den / (2.0 * M_PI) * kFs;
      EXPECT_LT(std::abs(delay_error_samples), 0.05);
      // RMS at distance r: the 1 m level (80 dB SPL, full scale 100 dB SPL) over r.
      const double level_db =
          20.0 * std::log10(rms(b.channels[static_cast<std::size_t>(ch)], 9600, 24000));
      EXPECT_NEAR(level_db, (80.0 - 100.0) - 20.0 * std::log10(r), 0.2);
      worst_delay = std::max(worst_delay, std::abs(delay_error_samples));
      worst_level =
          std::max(worst_level, std::abs(level_db - ((80.0 - 100.0) - 20.0 * std::log10(r))));
    }
  }
  std::printf("free field, 0.5 to 4 m: delay within %.5f samples, level within %.4f dB\n",
              worst_delay, worst_level);
}

TEST(AcousticPropagator, InterauralDifferencesMatchThePointSourceSphereFrom30CmTo3M) {
  // Duda and Martens' range-dependent sphere: the ears' phase and level relation of a source
  // 0.3, 0.5, 1 and 3 m from the head centre against the series solution at that range.
  const robot::SphereHead sphere(0.09, 340.0);
  for (const double range : {0.3, 0.5, 1.0, 3.0}) {
    double worst_itd_us = 0.0;
    double worst_ild_db = 0.0;
    double plane_ild_db = 0.0;  // how far the plane wave would be
    for (const double f : {262.0, 525.0, 1050.0, 2100.0}) {
      for (double az_deg = -90; az_deg <= 90; az_deg += 30) {
        SCOPED_TRACE("range " + std::to_string(range) + " f " + std::to_string(f) + " azimuth " +
                     std::to_string(az_deg));
        World world(kScene);
        const Eigen::Vector3d head = world.bodyPose("head").translation();
        const double az = degToRad(az_deg);  // positive to the right (-y)
        world.setMocapPose("violin",
                           head + range * Eigen::Vector3d(std::cos(az), -std::sin(az), 0.0));
        AcousticPropagator prop(world, quietConfig(HeadModel::kSphere),
                                {toneAt("violin", pureTone(f), 60.0)});
        prop.capture(world);
        const AudioBlock b = prop.render(static_cast<std::size_t>(0.3 * kFs));
        ASSERT_FALSE(b.clipped);
        const auto zl = phasor(b.channels[0], b.first_sample, 4800, 9600, f);
        const auto zr = phasor(b.channels[1], b.first_sample, 4800, 9600, f);
        const auto el = sphere.response(f, M_PI / 2 + az, range);
        const auto er = sphere.response(f, M_PI / 2 - az, range);
        const double omega = 2.0 * M_PI * f;
        const double itd_err = wrapPi(std::arg((zr / zl) / (er / el))) / omega;
        const double ild_err = 20.0 * std::log10(std::abs(zr / zl) / std::abs(er / el));
        EXPECT_NEAR(itd_err * 1e6, 0.0, 5.0);
        EXPECT_NEAR(ild_err, 0.0, 0.1);
        worst_itd_us = std::max(worst_itd_us, std::abs(itd_err) * 1e6);
        worst_ild_db = std::max(worst_ild_db, std::abs(ild_err));
        plane_ild_db = std::max(plane_ild_db, std::abs(20.0 * std::log10(std::abs(zr / zl)) -
                                                       sphere.interauralLevelDifferenceDb(f, az)));
      }
    }
    std::printf(
        "sphere head at %.1f m, -90..90 deg, 262..2100 Hz: ITD within %.2f us, ILD within "
        "%.3f dB of the point-source series (the plane wave's ILD is off by %.2f dB)\n",
        range, worst_itd_us, worst_ild_db, plane_ild_db);
  }
}

TEST(AcousticPropagator, ASourceTwentyCentimetresFromTheHeadIsHeardAndCloserIsAClearError) {
  World world(kScene);
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  const double radius = world.numeric("cover_radius_m").at(0);
  // 0.2 m from the surface, on the left ear's side (+y): accepted, finite and louder left.
  world.setMocapPose("violin", head + Eigen::Vector3d(0.0, radius + 0.2, 0.0));
  AcousticPropagator near(world, quietConfig(HeadModel::kSphere),
                          {toneAt("violin", pureTone(500.0), 60.0)});
  near.capture(world);
  const AudioBlock b = near.render(9600);
  EXPECT_GT(rms(b.channels[0], 4800, 9600), 2.0 * rms(b.channels[1], 4800, 9600));
  for (float v : b.channels[0]) ASSERT_TRUE(std::isfinite(v));
  // 0.1 m from the surface: an error that says how near the model allows.
  world.setMocapPose("violin", head + Eigen::Vector3d(0.0, radius + 0.1, 0.0));
  AcousticPropagator closer(world, quietConfig(HeadModel::kSphere),
                            {toneAt("violin", pureTone(500.0), 60.0)});
  EXPECT_THAT(
      [&] { closer.capture(world); },
      testing::ThrowsMessage<Error>(testing::AllOf(
          testing::HasSubstr("0.190 m from the head centre (0.100 m from its surface)"),
          testing::HasSubstr("the head model needs at least 0.284 m (0.194 m from the surface)"))));
}

/// Runs the world for `seconds` with the violin moving at 1 m/s and the body turning,
/// capturing every physics step into each propagator.
void runMovingScene(World& world, std::vector<AcousticPropagator*> props, double seconds) {
  const Eigen::Vector3d p0 = world.bodyPose("violin").translation();
  robot::GazeCommand turn;
  turn.body_yaw = degToRad(-40.0);
  world.command(turn);
  for (auto* p : props) p->capture(world);
  const double dt = world.timestep();
  for (int i = 1; i * dt <= seconds + 1e-9; ++i) {
    world.setMocapPose("violin", p0 + Eigen::Vector3d(0.0, 1.0, 0.0) * (i * dt));
    world.step(dt);
    const auto hits = world.takeStopperHits();
    for (auto* p : props) p->capture(world, hits);
  }
}

TEST(AcousticPropagator, BlockSizeDoesNotChangeTheSamples) {
  World world(kScene);
  AcousticConfig cfg;  // sphere head, motor noise, self-noise: everything on
  cfg.room.enabled = true;
  cfg.room.max_order = 2;
  cfg.room.late_tail = true;
  cfg.room.air.enabled = true;
  std::vector<SoundSource> sources = {toneAt("violin", HarmonicTone::violin())};
  SoundSource noise;
  noise.name = "pink";
  noise.body = "flute";
  noise.signal = NoiseSignal{NoiseSignal::Color::kPink};
  noise.level_db_spl = 70.0;
  noise.start_s = 0.4;
  noise.stop_s = 2.0;
  sources.push_back(noise);
  AcousticPropagator whole(world, cfg, sources);
  AcousticPropagator b360(world, cfg, sources);
  AcousticPropagator b1024(world, cfg, sources);
  AcousticPropagator b4801(world, cfg, sources);
  runMovingScene(world, {&whole, &b360, &b1024, &b4801}, 3.0);
  const std::size_t total = static_cast<std::size_t>(3.0 * kFs);
  const AudioBlock ref = whole.render(total);
  for (auto [prop, block] : {std::pair{&b360, 360}, {&b1024, 1024}, {&b4801, 4801}}) {
    SCOPED_TRACE("block " + std::to_string(block));
    std::size_t done = 0;
    double worst = 0.0;
    while (done < total) {
      const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(block), total - done);
      const AudioBlock b = prop->render(n);
      EXPECT_EQ(b.first_sample, static_cast<std::int64_t>(done));
      for (std::size_t c = 0; c < 4; ++c) {
        for (std::size_t i = 0; i < n; ++i) {
          worst = std::max(
              worst, std::abs(static_cast<double>(b.channels[c][i]) - ref.channels[c][done + i]));
        }
      }
      done += n;
    }
    std::printf("blocks of %d: largest difference to one block %.3g\n", block, worst);
    EXPECT_LT(worst, 1e-6);
  }
  // The run is not silent: the comparison compared signals.
  EXPECT_GT(rms(ref.channels[0], 0, total), 1e-3);
}

TEST(AcousticPropagator, MovingSourceDelayFollowsItsRetardedDistanceWithoutClicks) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d p0 = mic + Eigen::Vector3d(1.0, 0.0, 0.0);
  const Eigen::Vector3d v(1.0, 0.0, 0.0);  // 1 m/s away from the microphone
  world.setMocapPose("violin", p0);
  const double f = 480.0;  // 100 samples per period
  AcousticPropagator prop(world, quietConfig(HeadModel::kNone), {toneAt("violin", pureTone(f))});
  prop.capture(world);
  const double dt = world.timestep();
  for (int i = 1; i * dt <= 2.0 + 1e-9; ++i) {
    world.setMocapPose("violin", p0 + v * (i * dt));
    world.step(dt);
    prop.capture(world);
  }
  const AudioBlock b = prop.render(static_cast<std::size_t>(2.0 * kFs));
  const auto& x = b.channels[0];
  const double amp = std::sqrt(2.0) * std::pow(10.0, -20.0 / 20.0);  // peak at 1 m
  // No clicks: the largest step between samples is what a sine at the Doppler-shifted
  // frequency and the largest amplitude (nearest distance, 1 m) can have.
  double max_step = 0.0;
  for (std::size_t i = 2400; i + 1 < x.size(); ++i)
    max_step = std::max(max_step, static_cast<double>(std::abs(x[i + 1] - x[i])));
  EXPECT_LT(max_step, 1.01 * amp * 2.0 * std::sin(M_PI * f / kFs));
  // Delay track: demodulate over one period, compare with the retarded-time solution of
  // tau = |p(t - tau) - mic| / c, which for radial motion is (d0 + v (t - tau)) / c.
  double worst = 0.0;
  for (double t = 0.2; t < 1.9; t += 0.1) {
    const auto n0 = static_cast<std::size_t>(t * kFs);
    const auto z = phasor(x, b.first_sample, n0, 100, f);
    const double tc = (static_cast<double>(n0) + 49.5) / kFs;  // centre of the window
    const double expected = (1.0 + 1.0 * tc) / (340.0 + 1.0);
    const double tau =
        expected + wrapPi(-(std::arg(z) + M_PI / 2) - 2.0 * M_PI * f * expected) / (2.0 * M_PI * f);
    worst = std::max(worst, std::abs(tau - expected) * kFs);
  }
  std::printf("moving source: delay track within %.4f samples of the retarded time\n", worst);
  EXPECT_LT(worst, 0.05);
}

TEST(AcousticPropagator, MotorNoiseIsLoudInsideSilentWhenStillAndBurstsOnAStopper) {
  World world(kScene);
  AcousticConfig cfg;
  cfg.self_noise_dbfs = -std::numeric_limits<double>::infinity();
  AcousticConfig no_burst = cfg;
  no_burst.motors.burst_level_db_spl = -std::numeric_limits<double>::infinity();
  AcousticPropagator prop(world, cfg, {});
  AcousticPropagator ref(world, no_burst, {});
  const auto run = [&](double seconds) {
    const double dt = world.timestep();
    for (int i = 0; i < static_cast<int>(std::lround(seconds / dt)); ++i) {
      world.step(dt);
      const auto hits = world.takeStopperHits();
      prop.capture(world, hits);
      ref.capture(world, hits);
    }
  };
  prop.capture(world);
  ref.capture(world);
  run(0.5);  // everything still
  const AudioBlock still = prop.render(static_cast<std::size_t>(0.5 * kFs));
  (void)ref.render(static_cast<std::size_t>(0.5 * kFs));
  for (const auto& ch : still.channels) {
    EXPECT_EQ(*std::max_element(ch.begin(), ch.end(),
                                [](float a, float b) { return std::abs(a) < std::abs(b); }),
              0.0f);
  }
  robot::GazeCommand turn;
  turn.body_yaw = degToRad(45.0);
  world.command(turn);
  run(0.6);  // turning at 60 deg/s
  const AudioBlock moving = prop.render(static_cast<std::size_t>(0.6 * kFs));
  (void)ref.render(static_cast<std::size_t>(0.6 * kFs));
  const std::size_t a = 2400;
  const std::size_t e = moving.frames();
  for (int side = 0; side < 2; ++side) {
    const double ext = rms(moving.channels[static_cast<std::size_t>(side)], a, e);
    const double in = rms(moving.channels[static_cast<std::size_t>(side + 2)], a, e);
    EXPECT_GT(ext, 0.0);
    std::printf("motor noise, body turning: internal %+.1f dB over external (side %d)\n",
                20.0 * std::log10(in / ext), side);
    EXPECT_GE(20.0 * std::log10(in / ext), 15.0);
  }
  // Drive the neck onto its stopper: the difference to a run without bursts is the burst alone.
  robot::GazeCommand pan;
  pan.neck_pan = degToRad(60.0);
  world.command(pan);
  std::vector<StopperHit> hits;
  const double dt = world.timestep();
  for (int i = 0; i < 1200; ++i) {
    world.step(dt);
    const auto h = world.takeStopperHits();
    hits.insert(hits.end(), h.begin(), h.end());
    prop.capture(world, h);
    ref.capture(world, h);
  }
  const AudioBlock with = prop.render(static_cast<std::size_t>(1.2 * kFs));
  const AudioBlock without = ref.render(static_cast<std::size_t>(1.2 * kFs));
  ASSERT_EQ(hits.size(), 1u);
  std::int64_t onset = -1;
  for (std::size_t i = 0; i < with.frames() && onset < 0; ++i) {
    if (with.channels[2][i] != without.channels[2][i])
      onset = with.first_sample + static_cast<std::int64_t>(i);
  }
  ASSERT_GE(onset, 0);
  EXPECT_NEAR(static_cast<double>(onset) / kFs, hits[0].t, 0.002);
}

TEST(AcousticPropagator, CoverAttenuatesAnExternalSourceByItsTransmissionLoss) {
  double worst = 0.0;
  for (const double f : {262.0, 525.0, 2100.0}) {
    SCOPED_TRACE("f " + std::to_string(f));
    World world(kScene);
    world.setMocapPose("violin",
                       world.bodyPose("head").translation() + Eigen::Vector3d(2.0, 0.3, 0.0));
    const AcousticConfig cfg = quietConfig(HeadModel::kSphere);
    AcousticPropagator prop(world, cfg, {toneAt("violin", pureTone(f))});
    prop.capture(world);
    const AudioBlock b = prop.render(static_cast<std::size_t>(0.5 * kFs));
    for (int side = 0; side < 2; ++side) {
      const double loss =
          20.0 * std::log10(rms(b.channels[static_cast<std::size_t>(side)], 9600, 24000) /
                            rms(b.channels[static_cast<std::size_t>(side + 2)], 9600, 24000));
      EXPECT_NEAR(loss, cfg.coverLossDb(f), 1.0);
      worst = std::max(worst, std::abs(loss - cfg.coverLossDb(f)));
    }
  }
  std::printf("cover: loss within %.3f dB of TL(f) at 262, 525 and 2100 Hz\n", worst);
}

std::string writeWav(const std::string& name, const std::vector<float>& samples, int rate) {
  return avsa::test::writeMonoWav(name, samples, rate);
}

TEST(AcousticPropagator, FloorReflectionArrivesAtTheImageSourceDelay) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d src = mic + Eigen::Vector3d(2.0, 0.4, 0.0);
  world.setMocapPose("violin", src);
  // A Gaussian pulse (sigma 4 samples): band-limited, and its log is a parabola, so three
  // samples locate its peak exactly.
  std::vector<float> pulse(4800, 0.0f);
  for (int i = 0; i < 4800; ++i)
    pulse[static_cast<std::size_t>(i)] =
        static_cast<float>(std::exp(-0.5 * std::pow((i - 1000) / 4.0, 2)));
  SoundSource s;
  s.name = "click";
  s.body = "violin";
  s.signal = WavSignal{writeWav("avsa_pulse.wav", pulse, 48000), false};
  s.attack_s = 0.0;
  s.level_db_spl = 60.0;  // the file's RMS; the pulse peaks well below full scale
  AcousticConfig cfg = quietConfig(HeadModel::kNone);
  cfg.room.enabled = true;
  cfg.room.max_order = 1;
  cfg.room.absorption = RoomConfig::uniformAbsorption(1.0);
  cfg.room.absorption[4].fill(0.0);  // only the floor reflects
  // The instrument pattern (facing the microphone) and the air's loss filter the direct path
  // with linear-phase filters: they must delay nothing.
  s.directivity.pattern = Directivity::Pattern::kInstrument;
  s.directivity.facing_world = (mic - src).normalized();
  cfg.room.air.enabled = true;
  AcousticPropagator prop(world, cfg, {s});
  prop.capture(world);
  const AudioBlock b = prop.render(4800);
  ASSERT_FALSE(b.clipped);
  const auto& x = b.channels[0];
  const Eigen::Vector3d image(src.x(), src.y(), -src.z());  // the floor is z = 0
  const double direct = (src - mic).norm() / 340.0 * kFs + 1000.0;
  const double reflected = (image - mic).norm() / 340.0 * kFs + 1000.0;
  const auto peakNear = [&](double expected) {
    std::size_t best = static_cast<std::size_t>(expected) - 20;
    for (std::size_t i = best; i < static_cast<std::size_t>(expected) + 20; ++i) {
      if (x[i] > x[best]) best = i;
    }
    const double l = std::log(x[best - 1]);
    const double c = std::log(x[best]);
    const double r = std::log(x[best + 1]);
    return static_cast<double>(best) + 0.5 * (l - r) / (l - 2.0 * c + r);
  };
  const double direct_error = peakNear(direct) - direct;
  const double reflected_error = peakNear(reflected) - reflected;
  std::printf("arrival error: direct %+.4f, floor reflection %+.4f samples\n", direct_error,
              reflected_error);
  EXPECT_NEAR(direct_error, 0.0, 0.1);
  EXPECT_NEAR(reflected_error, 0.0, 0.1);
}

// Air absorbs the direct path as ISO 9613-1 gives it (the image sources had it, the direct
// path did not): at the octave-band centres 1 to 8 kHz, 2 and 6 m, 20 C and 50 % or 10 C and
// 30 %, the level with air over the level without is -alpha(f) r dB, and the phase (the
// arrival) is unchanged.
TEST(AcousticPropagator, AirAbsorbsTheDirectPathAsIso9613Gives) {
  double worst_db = 0.0;
  double worst_rad = 0.0;
  for (const double d : {2.0, 6.0}) {
    for (const auto& [temperature, humidity] : {std::pair{20.0, 50.0}, std::pair{10.0, 30.0}}) {
      std::array<AudioBlock, 2> blocks;
      double r = 0.0;
      AirAbsorption air;
      air.temperature_c = temperature;
      air.humidity_percent = humidity;
      for (const bool with_air : {false, true}) {
        World world(kScene);
        const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
        world.setMocapPose("violin", mic + d * Eigen::Vector3d(0.8, 0.5, 0.0).normalized());
        r = (world.bodyPose("violin").translation() - mic).norm();
        HarmonicTone comb{1000.0, std::vector<double>(8, 1.0), 0.0, 5.0};
        AcousticConfig cfg = quietConfig(HeadModel::kNone);
        cfg.room.enabled = true;
        cfg.room.min_corner = {-10.0, -10.0, 0.0};
        cfg.room.max_corner = {10.0, 10.0, 5.0};
        cfg.room.max_order = 0;  // the direct path alone
        cfg.room.late_tail = false;
        cfg.room.air = air;
        cfg.room.air.enabled = with_air;
        AcousticPropagator prop(world, cfg, {toneAt("violin", comb)});
        prop.capture(world);
        blocks[with_air ? 1 : 0] = prop.render(static_cast<std::size_t>(0.5 * kFs));
      }
      for (const double f : {1000.0, 2000.0, 4000.0, 8000.0}) {
        const auto z0 = phasor(blocks[0].channels[0], blocks[0].first_sample, 9600, 14400, f);
        const auto z1 = phasor(blocks[1].channels[0], blocks[1].first_sample, 9600, 14400, f);
        const double measured = 20.0 * std::log10(std::abs(z1) / std::abs(z0));
        const double expected = -airAbsorptionDbPerM(f, air) * r;
        const double phase = std::abs(wrapPi(std::arg(z1) - std::arg(z0)));
        // The filter's design and the first-order form: within 0.02 dB and 3 %.
        EXPECT_NEAR(measured, expected, 0.02 + 0.03 * std::abs(expected))
            << f << " Hz at " << r << " m, " << temperature << " C, " << humidity << " %";
        EXPECT_LT(phase, 0.005) << f << " Hz";
        worst_db = std::max(worst_db, std::abs(measured - expected));
        worst_rad = std::max(worst_rad, phase);
      }
    }
  }
  std::printf("air on the direct path: within %.4f dB of ISO 9613-1, phase within %.5f rad\n",
              worst_db, worst_rad);
}

TEST(AcousticPropagator, SameSeedSameSamplesOtherSeedOtherNoise) {
  World world(kScene);
  AcousticConfig cfg;
  std::vector<SoundSource> sources = {toneAt("violin", HarmonicTone::violin())};
  AcousticPropagator a(world, cfg, sources);
  AcousticPropagator b(world, cfg, sources);
  cfg.seed = 2;
  AcousticPropagator c(world, cfg, sources);
  for (auto* p : {&a, &b, &c}) p->capture(world);
  const auto xa = a.render(4800);
  const auto xb = b.render(4800);
  const auto xc = c.render(4800);
  EXPECT_EQ(xa.channels, xb.channels);
  EXPECT_NE(xa.channels[0], xc.channels[0]);
}

TEST(AcousticPropagator, ClippingIsFlagged) {
  World world(kScene);
  AcousticPropagator prop(world, quietConfig(HeadModel::kNone),
                          {toneAt("violin", pureTone(300.0), 125.0)});
  prop.capture(world);
  const auto b = prop.render(4800);
  EXPECT_TRUE(b.clipped);
  EXPECT_GT(prop.clippedSamples(), 0);
  EXPECT_LE(*std::max_element(b.channels[0].begin(), b.channels[0].end()), 1.0f);
}

TEST(AcousticPropagator, BadInputNamesTheSourceAndField) {
  World world(kScene);
  SoundSource s = toneAt("violin", pureTone(300.0));
  s.body = "cello";
  EXPECT_THAT([&] { AcousticPropagator(world, {}, {s}); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("source 'violin_tone': body")));
  SoundSource w;
  w.name = "recording";
  w.body = "violin";
  w.signal = WavSignal{writeWav("avsa_44k.wav", std::vector<float>(4410, 0.5f), 44100), true};
  EXPECT_THAT([&] { AcousticPropagator(world, {}, {w}); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("expected 48000 Hz")));
  AcousticConfig bad;
  bad.room.enabled = true;
  bad.room.absorption[2][3] = 1.5;
  EXPECT_THAT([&] { AcousticPropagator(world, bad, {}); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("room.absorption")));
}

TEST(AcousticPropagator, ASourceInsideTheHeadOrOutsideTheRoomIsAClearError) {
  // At the head centre the direction to the source is 0/0: it wrote a WAV full of NaN.
  World world(kScene);
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  world.setMocapPose("violin", head);
  AcousticPropagator prop(world, quietConfig(HeadModel::kSphere),
                          {toneAt("violin", pureTone(300.0))});
  EXPECT_THAT([&] { prop.capture(world); },
              testing::ThrowsMessage<Error>(
                  testing::AllOf(testing::HasSubstr("source 'violin_tone' at t = 0.000 s"),
                                 testing::HasSubstr("inside the head"))));
  // Just outside the sphere (radius + 2 cm): nearer than the head model goes, and it says so
  // (ASourceTwentyCentimetresFromTheHeadIsHeardAndCloserIsAClearError has the limit).
  const double radius = world.numeric("cover_radius_m").at(0);
  world.setMocapPose("violin", head + Eigen::Vector3d(0.0, radius + 0.02, 0.0));
  AcousticPropagator near(world, quietConfig(HeadModel::kSphere),
                          {toneAt("violin", pureTone(300.0), 60.0)});
  EXPECT_THAT([&] { near.capture(world); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("the head model needs at least")));
  // Free field: on a microphone.
  world.setMocapPose("violin", world.sitePose("mic_ext_left").translation());
  AcousticPropagator free(world, quietConfig(HeadModel::kNone),
                          {toneAt("violin", pureTone(300.0))});
  EXPECT_THAT([&] { free.capture(world); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("on a microphone")));
  // With a room: below the floor, and on a wall, are refused; inside it is not.
  AcousticConfig cfg = quietConfig(HeadModel::kSphere);
  cfg.room.enabled = true;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(1.9, -0.3, -0.5), Eigen::Vector3d(cfg.room.max_corner.x(), 0.0, 1.0)}) {
    world.setMocapPose("violin", p);
    AcousticPropagator room(world, cfg, {toneAt("violin", pureTone(300.0))});
    EXPECT_THAT([&] { room.capture(world); },
                testing::ThrowsMessage<Error>(testing::HasSubstr("outside the room or on a wall")));
  }
  world.setMocapPose("violin", Eigen::Vector3d(1.9, -0.3, 0.8));
  AcousticPropagator inside(world, cfg, {toneAt("violin", pureTone(300.0))});
  EXPECT_NO_THROW(inside.capture(world));
}

// ---- Room -------------------------------------------------------------------------------------

/// A unit impulse at sample `at` of a `len`-sample WAV (played once).
SoundSource impulseAt(const std::string& body, int at, int len, const std::string& file) {
  std::vector<float> x(static_cast<std::size_t>(len), 0.0f);
  x[static_cast<std::size_t>(at)] = 1.0f;
  SoundSource s;
  s.name = "impulse";
  s.body = body;
  s.signal = WavSignal{writeWav(file, x, 48000), false};
  s.attack_s = 0.0;
  // The file's RMS is 1 / sqrt(len): at this level the impulse is exactly 1 at 1 m.
  s.level_db_spl = 100.0 - 10.0 * std::log10(static_cast<double>(len));
  return s;
}

AcousticConfig roomConfig() {
  AcousticConfig cfg = quietConfig(HeadModel::kNone);
  cfg.room.enabled = true;
  return cfg;
}

/// The first `frames` samples at the external left microphone, the geometry held still.
std::vector<float> renderStill(World& world, const AcousticConfig& cfg, const SoundSource& s,
                               std::size_t frames) {
  AcousticPropagator prop(world, cfg, {s});
  prop.capture(world);
  AudioBlock b = prop.render(frames);
  EXPECT_FALSE(b.clipped);
  return std::move(b.channels[0]);
}

/// One image of `src` by explicit mirroring: the sequence of walls (0..5 = -x, +x, -y, +y,
/// floor, ceiling) it reflects off, in order, and its amplitude factor.
struct MirrorImage {
  Eigen::Vector3d position;
  double beta = 1.0;
};

std::vector<MirrorImage> mirrorImages(const RoomConfig& room, const Eigen::Vector3d& src,
                                      int order) {
  // Order 1: mirror across each wall; order 2: mirror an order-1 image across another wall.
  // Mirroring twice across the same wall gives the source back, so it is not an image.
  std::vector<MirrorImage> out;
  const auto mirror = [&](const Eigen::Vector3d& x, int wall) {
    const int axis = wall / 2;
    const double plane = wall % 2 == 0 ? room.min_corner[axis] : room.max_corner[axis];
    Eigen::Vector3d y = x;
    y[axis] = 2.0 * plane - x[axis];
    return y;
  };
  const auto beta = [&](int wall) {
    return std::sqrt(1.0 - room.absorption[static_cast<std::size_t>(wall)][0]);
  };
  for (int w1 = 0; w1 < 6; ++w1) {
    const Eigen::Vector3d a = mirror(src, w1);
    if (order >= 1) out.push_back({a, beta(w1)});
    if (order < 2) continue;
    for (int w2 = 0; w2 < 6; ++w2) {
      if (w2 == w1) continue;
      out.push_back({mirror(a, w2), beta(w1) * beta(w2)});
    }
  }
  // Mirroring across two perpendicular walls in either order gives the same image: keep one.
  std::vector<MirrorImage> unique;
  for (const auto& im : out) {
    bool seen = false;
    for (const auto& u : unique) seen = seen || (u.position - im.position).norm() < 1e-9;
    if (!seen) unique.push_back(im);
  }
  return unique;
}

/// A Gaussian pulse (sigma 3 samples) at sample 1000 of a 9600-sample WAV, on the violin's
/// body, at the level where it peaks at 1 at 1 m: its log is a parabola, so three samples
/// locate its peak and give its height (pulsePeak).
SoundSource gaussianPulse(const std::string& file) {
  std::vector<float> pulse(9600, 0.0f);
  for (int i = 0; i < 9600; ++i)
    pulse[static_cast<std::size_t>(i)] =
        static_cast<float>(std::exp(-0.5 * std::pow((i - 1000) / 3.0, 2)));
  double energy = 0.0;
  for (float v : pulse) energy += static_cast<double>(v) * v;
  SoundSource s;
  s.name = "pulse";
  s.body = "violin";
  s.signal = WavSignal{writeWav(file, pulse, 48000), false};
  s.attack_s = 0.0;
  s.level_db_spl = 100.0 + 10.0 * std::log10(energy / 9600.0);
  return s;
}

/// The position (samples) and height of the Gaussian pulse arriving near sample `at` of x.
std::pair<double, double> pulsePeak(const std::vector<float>& x, double at) {
  auto best = static_cast<std::size_t>(at) - 3;
  for (std::size_t i = best; i <= static_cast<std::size_t>(at) + 3; ++i)
    if (x[i] > x[best]) best = i;
  const double l = std::log(x[best - 1]);
  const double c = std::log(x[best]);
  const double rr = std::log(x[best + 1]);
  const double offset = 0.5 * (l - rr) / (l - 2.0 * c + rr);
  return {static_cast<double>(best) + offset, std::exp(c - 0.25 * (l - rr) * offset)};
}

TEST(Room, ReflectionsArriveAtTheImageSourcesDelaysWithTheirWallsGains) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d src = mic + Eigen::Vector3d(1.3, 0.9, -0.35);
  world.setMocapPose("violin", src);
  AcousticConfig cfg = roomConfig();
  cfg.room.max_order = 2;
  // A different, frequency-independent absorption on every surface.
  const std::array<double, 6> alpha{0.1, 0.25, 0.4, 0.55, 0.2, 0.7};
  for (std::size_t w = 0; w < 6; ++w) cfg.room.absorption[w].fill(alpha[w]);
  const SoundSource s = gaussianPulse("avsa_room_pulse.wav");
  const std::vector<float> x = renderStill(world, cfg, s, 9600);

  // Expected arrivals: the direct sound and the images up to order 2, by explicit mirroring.
  std::vector<MirrorImage> arrivals = {{src, 1.0}};
  for (const auto& im : mirrorImages(cfg.room, src, 2)) arrivals.push_back(im);
  ASSERT_EQ(arrivals.size(), 1u + 6u + 18u);  // 6 first-order, 30 - 12 coincident pairs
  double worst_delay = 0.0;
  double worst_db = 0.0;
  int checked = 0;
  for (const auto& a : arrivals) {
    const double r = (a.position - mic).norm();
    const double at = r / 340.0 * kFs + 1000.0;
    bool isolated = true;  // no other arrival within 8 pulse widths
    for (const auto& b : arrivals) {
      const double other = (b.position - mic).norm() / 340.0 * kFs + 1000.0;
      if (&a != &b && std::abs(other - at) < 24.0) isolated = false;
    }
    if (!isolated || at + 30.0 > 9600.0) continue;
    const auto [peak_at, height] = pulsePeak(x, at);
    const double delay_error = peak_at - at;
    const double db_error = 20.0 * std::log10(height / (a.beta / r));
    EXPECT_NEAR(delay_error, 0.0, 0.02) << "arrival at " << at;
    EXPECT_NEAR(db_error, 0.0, 0.02) << "arrival at " << at;
    worst_delay = std::max(worst_delay, std::abs(delay_error));
    worst_db = std::max(worst_db, std::abs(db_error));
    ++checked;
  }
  std::printf(
      "room order 2, six absorptions: %d isolated arrivals within %.4f samples and %.4f dB\n",
      checked, worst_delay, worst_db);
  EXPECT_GE(checked, 12);
}

// ---- Directivity ------------------------------------------------------------------------------

/// A unit vector at `deg` degrees from `axis` in the horizontal plane.
Eigen::Vector3d turned(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * axis;
}

// First-order patterns in free field: the level toward the microphone, as the source turns
// away from it, against g = 1 - a (1 - cos theta) (cardioid a = 0.5, supercardioid 0.63).
TEST(Directivity, FirstOrderPatternsFollowTheirFormulaAsTheSourceTurns) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d src = mic + Eigen::Vector3d(2.0, 0.3, 0.0);
  world.setMocapPose("violin", src);
  const Eigen::Vector3d toward = (mic - src).normalized();
  SoundSource s;
  s.name = "noise";
  s.body = "violin";
  s.signal = NoiseSignal{};
  s.level_db_spl = 80.0;
  const auto level = [&](Directivity d) {
    s.directivity = d;
    const auto x = renderStill(world, quietConfig(HeadModel::kNone), s, 48000);
    return rms(x, 4800, 48000);
  };
  const double omni = level({});
  double worst = 0.0;
  for (const auto pattern :
       {Directivity::Pattern::kCardioid, Directivity::Pattern::kSupercardioid}) {
    const double a = pattern == Directivity::Pattern::kCardioid ? 0.5 : 0.63;
    for (const double deg : {0.0, 60.0, 90.0, 135.0}) {
      const double measured = 20.0 * std::log10(level({pattern, turned(toward, deg)}) / omni);
      const double expected =
          20.0 * std::log10(std::abs(1.0 - a * (1.0 - std::cos(deg * M_PI / 180.0))));
      EXPECT_NEAR(measured, expected, 0.05) << a << " at " << deg << " deg";
      worst = std::max(worst, std::abs(measured - expected));
    }
  }
  // The cardioid's null behind.
  const double behind = 20.0 * std::log10(level({Directivity::Pattern::kCardioid, -toward}) / omni);
  std::printf(
      "cardioid, supercardioid at 0-135 deg: within %.3f dB of the formula; the "
      "cardioid behind %.1f dB\n",
      worst, behind);
  EXPECT_LT(behind, -40.0);
}

// The instrument pattern narrows with frequency: turned 90 degrees away, a tone at a band
// centre falls by 20 log10(1 - a) with a = 0 at 125 Hz, 0.3 at 1 kHz, 0.55 at 4 kHz; on its
// axis it is the omni's level (the filter's passband).
TEST(Directivity, TheInstrumentPatternNarrowsWithFrequency) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d src = mic + Eigen::Vector3d(2.0, -0.4, 0.1);
  world.setMocapPose("violin", src);
  const Eigen::Vector3d toward = (mic - src).normalized();
  const Directivity instrument{Directivity::Pattern::kInstrument, toward};
  const OctaveBands a = instrument.alpha();
  double worst = 0.0;
  for (const std::size_t b : {0u, 3u, 5u}) {
    const double f = kOctaveBandsHz[b];
    SoundSource s = toneAt("violin", pureTone(f));
    const auto amplitude = [&](Directivity d) {
      s.directivity = d;
      const auto x = renderStill(world, quietConfig(HeadModel::kNone), s, 48000);
      return std::abs(phasor(x, 0, 9600, 38400, f));
    };
    const double omni = amplitude({});
    const double on_axis = 20.0 * std::log10(amplitude(instrument) / omni);
    Directivity side = instrument;
    side.facing_world = turned(toward, 90.0);
    const double measured = 20.0 * std::log10(amplitude(side) / omni);
    const double expected = 20.0 * std::log10(1.0 - a[b]);
    std::printf("instrument pattern, %.0f Hz: on axis %+.3f dB, 90 deg %.3f dB (expected %.3f)\n",
                f, on_axis, measured, expected);
    EXPECT_NEAR(on_axis, 0.0, 0.1);
    EXPECT_NEAR(measured, expected, 0.25);
    worst = std::max(worst, std::abs(measured - expected));
  }
}

// Reflections leave the source in their own directions: each first-order arrival of a
// cardioid has its wall's gain times the pattern for the direction toward the receiver's
// mirror image across that wall (found here by mirroring the receiver, not the source).
TEST(Directivity, EachReflectionCarriesThePatternOfTheDirectionItLeftIn) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d src = mic + Eigen::Vector3d(1.3, 0.9, -0.35);
  world.setMocapPose("violin", src);
  AcousticConfig cfg = roomConfig();
  cfg.room.max_order = 1;
  SoundSource s = gaussianPulse("avsa_dir_pulse.wav");
  const Eigen::Vector3d facing = Eigen::Vector3d(0.3, -1.0, 0.2).normalized();
  s.directivity = {Directivity::Pattern::kCardioid, facing};
  const std::vector<float> x = renderStill(world, cfg, s, 9600);
  const double beta = std::sqrt(1.0 - 0.3);
  struct Expected {
    double at, height;
  };
  std::vector<Expected> arrivals;
  const auto g = [&](const Eigen::Vector3d& toward) {
    return 1.0 - 0.5 * (1.0 - toward.normalized().dot(facing));
  };
  arrivals.push_back(
      {(mic - src).norm() / 340.0 * kFs + 1000.0, g(mic - src) / (mic - src).norm()});
  for (int wall = 0; wall < 6; ++wall) {
    const int axis = wall / 2;
    const double plane = wall % 2 == 0 ? cfg.room.min_corner[axis] : cfg.room.max_corner[axis];
    Eigen::Vector3d mirrored = mic;
    mirrored[axis] = 2.0 * plane - mic[axis];
    const double r = (mirrored - src).norm();
    arrivals.push_back({r / 340.0 * kFs + 1000.0, beta * g(mirrored - src) / r});
  }
  int checked = 0;
  double worst_db = 0.0;
  for (const auto& e : arrivals) {
    bool isolated = true;
    for (const auto& o : arrivals)
      if (&o != &e && std::abs(o.at - e.at) < 24.0) isolated = false;
    if (!isolated || e.height < 0.05 || e.at + 30.0 > 9600.0) continue;
    const double db = 20.0 * std::log10(pulsePeak(x, e.at).second / e.height);
    EXPECT_NEAR(db, 0.0, 0.05) << "arrival at " << e.at;
    worst_db = std::max(worst_db, std::abs(db));
    ++checked;
  }
  std::printf("cardioid in a room, order 1: %d arrivals within %.4f dB of wall gain x pattern\n",
              checked, worst_db);
  EXPECT_GE(checked, 5);
}

/// |X(f)| of x[n0, n0 + len) by direct summation.
double magnitudeAt(const std::vector<float>& x, std::size_t n0, std::size_t len, double f) {
  std::complex<double> sum = 0.0;
  for (std::size_t i = 0; i < len; ++i)
    sum += static_cast<double>(x[n0 + i]) *
           std::exp(std::complex<double>(0.0, -2.0 * M_PI * f * static_cast<double>(i) / kFs));
  return std::abs(sum);
}

TEST(Room, AFloorReflectionIsFlatTo16KHzAndFollowsItsOctaveBandAbsorption) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  AcousticConfig none = roomConfig();
  none.room.max_order = 1;
  none.room.absorption = RoomConfig::uniformAbsorption(1.0);  // nothing reflects
  AcousticConfig flat = none;
  flat.room.absorption[4].fill(0.0);  // the floor reflects everything
  AcousticConfig banded = none;
  const OctaveBands floor_alpha{0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85};
  banded.room.absorption[4] = floor_alpha;
  const SoundSource s = impulseAt("violin", 1000, 24000, "avsa_room_impulse.wav");
  // Eight placements spanning one sample of the reflection's delay: every fraction of the sinc.
  double worst_flat = 0.0;
  double worst_band = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d src = mic + Eigen::Vector3d(1.5 + k * (340.0 / kFs / 8.0), 0.3, 0.0);
    world.setMocapPose("violin", src);
    const std::vector<float> base = renderStill(world, none, s, 24000);
    std::vector<float> a = renderStill(world, flat, s, 24000);
    std::vector<float> b = renderStill(world, banded, s, 24000);
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] -= base[i];  // the reflection alone: the direct sound is the same in both
      b[i] -= base[i];
    }
    const Eigen::Vector3d image(src.x(), src.y(), -src.z());  // the floor is z = 0
    const double r = (image - mic).norm();
    // 16384 samples around the arrival hold the crossovers' smear.
    const auto arrival = static_cast<std::size_t>(r / 340.0 * kFs + 1000.0);
    const std::size_t n0 = arrival > 4096 ? arrival - 4096 : 0;
    for (double f = 100.0; f <= 16000.0; f *= std::pow(2.0, 1.0 / 12.0)) {
      const double db = 20.0 * std::log10(magnitudeAt(a, n0, 16384, f) * r);
      EXPECT_NEAR(db, 0.0, 0.2) << f << " Hz, placement " << k;
      worst_flat = std::max(worst_flat, std::abs(db));
    }
    for (std::size_t band = 0; band < kOctaveBandsHz.size(); ++band) {
      const double f = kOctaveBandsHz[band];
      const double expected = 10.0 * std::log10(1.0 - floor_alpha[band]);  // energy, dB
      const double db = 20.0 * std::log10(magnitudeAt(b, n0, 16384, f) * r);
      EXPECT_NEAR(db, expected, 0.1) << f << " Hz, placement " << k;
      worst_band = std::max(worst_band, std::abs(db - expected));
    }
  }
  std::printf(
      "floor reflection: flat within %.3f dB from 100 Hz to 16 kHz (8 fractional delays); "
      "octave-band absorption within %.3f dB at the band centres\n",
      worst_flat, worst_band);
}

TEST(Room, AReflectionThroughTheSphereHeadAgainstTheExactSphere) {
  // The reflections pass the head as its exact magnitude and phase delay at the octave-band
  // centres, joined by the crossovers (docs/acoustics.md, "Room"): measured here against the
  // exact sphere for a plane wave from the floor's image, at five incidences.
  World world(kScene);
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  const Eigen::Vector3d ear = (world.sitePose("mic_ext_left").translation() - head).normalized();
  const robot::SphereHead sphere(world.numeric("cover_radius_m").at(0), 340.0);
  AcousticConfig none = roomConfig();
  none.head = HeadModel::kSphere;
  none.room.max_order = 1;
  none.room.absorption = RoomConfig::uniformAbsorption(1.0);
  AcousticConfig floor = none;
  floor.room.absorption[4].fill(0.0);
  const SoundSource s = impulseAt("violin", 1000, 24000, "avsa_room_head.wav");
  struct Worst {
    double db = 0.0;
    double us = 0.0;
  };
  std::array<Worst, 3> worst{};  // up to 1, 4 and 16 kHz
  double worst_centre_db = 0.0;
  for (double lateral : {-2.5, -1.2, 0.0, 1.2, 2.5}) {
    const Eigen::Vector3d src = head + Eigen::Vector3d(2.0, lateral, -0.3);
    world.setMocapPose("violin", src);
    const std::vector<float> base = renderStill(world, none, s, 24000);
    std::vector<float> d = renderStill(world, floor, s, 24000);
    for (std::size_t i = 0; i < d.size(); ++i) d[i] -= base[i];
    const Eigen::Vector3d image(src.x(), src.y(), -src.z());
    const Eigen::Vector3d v = image - head;
    const double r = v.norm();
    const double theta = std::acos(v.dot(ear) / r);
    const double arrival = (r / 340.0) * kFs + 1000.0;
    const auto n0 = static_cast<std::size_t>(std::max(0.0, arrival - 4096.0));
    const auto spectrum = [&](double f) {
      std::complex<double> sum = 0.0;
      for (std::size_t i = n0; i < n0 + 16384; ++i)
        sum += static_cast<double>(d[i]) *
               std::exp(std::complex<double>(0.0, -2.0 * M_PI * f * static_cast<double>(i) / kFs));
      return sum;
    };
    const auto exact = [&](double f) {
      return sphere.response(f, theta) / r *
             std::exp(std::complex<double>(0.0, -2.0 * M_PI * f * (r / 340.0 + 1000.0 / kFs)));
    };
    for (double f = 100.0; f <= 16000.0; f *= std::pow(2.0, 1.0 / 6.0)) {
      const std::complex<double> ratio = spectrum(f) / exact(f);
      const double db = 20.0 * std::log10(std::abs(ratio));
      const double us = -std::arg(ratio) / (2.0 * M_PI * f) * 1e6;  // phase delay error
      for (std::size_t k = 0; k < 3; ++k) {
        if (f > std::array<double, 3>{1000.0, 4000.0, 16000.0}[k] * 1.01) continue;
        worst[k].db = std::max(worst[k].db, std::abs(db));
        worst[k].us = std::max(worst[k].us, std::abs(us));
      }
    }
    for (double f : kOctaveBandsHz) {
      const double db = 20.0 * std::log10(std::abs(spectrum(f) / exact(f)));
      EXPECT_NEAR(db, 0.0, 0.1) << f << " Hz, theta " << theta * 180.0 / M_PI;
      worst_centre_db = std::max(worst_centre_db, std::abs(db));
    }
  }
  std::printf(
      "reflection through the sphere head vs the exact sphere (5 incidences): "
      "%.3f dB at the band centres; to 1 kHz %.2f dB, %.1f us; to 4 kHz %.2f dB, %.1f us; "
      "to 16 kHz %.2f dB, %.1f us\n",
      worst_centre_db, worst[0].db, worst[0].us, worst[1].db, worst[1].us, worst[2].db,
      worst[2].us);
  // Below 1 kHz, where the ear pair's phase carries direction, the bands hold the sphere's
  // magnitude and phase delay between their centres (the sphere's low-frequency delay alone is
  // off by up to 53 us there).
  EXPECT_LT(worst[0].db, 0.5);
  EXPECT_LT(worst[0].us, 15.0);
}

TEST(Room, AirAbsorptionFollowsTheIso9613Table) {
  // ISO 9613-2:1996 Table 2, 20 degrees C and 70 % relative humidity, dB/km (rounded to 0.1).
  // The table is for the exact midband frequencies, 1000 x 10^(3 k / 10) Hz.
  const std::array<double, 7> table{0.3, 1.1, 2.8, 5.0, 9.0, 22.9, 76.6};
  AirAbsorption air;
  air.enabled = true;
  air.temperature_c = 20.0;
  air.humidity_percent = 70.0;
  double worst = 0.0;
  for (std::size_t b = 0; b < table.size(); ++b) {
    const double f = 1000.0 * std::pow(10.0, 0.3 * (static_cast<double>(b) - 3.0));
    const double ours = 1000.0 * airAbsorptionDbPerM(f, air);
    EXPECT_NEAR(ours, table[b], 0.05 + 0.005 * table[b]) << kOctaveBandsHz[b] << " Hz";
    worst = std::max(worst, std::abs(ours - table[b]));
    std::printf("air at %6.1f Hz: %6.2f dB/km (table %5.1f)\n", f, ours, table[b]);
  }
  std::printf("air absorption: within %.3f dB/km of ISO 9613's table\n", worst);
}

/// Reverberation time (s) from Schroeder's backward integral of h's energy between -5 and -25 dB
/// (T20), with h through the octave band around f: two RBJ band-pass biquads (0 dB peak, Q of an
/// octave), run forward, whose own ringing (a few ms) is far shorter than the decay.
double reverberationTime(const std::vector<float>& h, std::size_t first, double f) {
  const std::size_t n = h.size() - first;
  std::vector<double> band(n);
  for (std::size_t i = 0; i < n; ++i) band[i] = h[first + i];
  const double q = std::sqrt(2.0) / (2.0 - 1.0);  // f0 / bandwidth of one octave
  const double w0 = 2.0 * M_PI * f / kFs;
  const double al = std::sin(w0) / (2.0 * q);
  const double a0 = 1.0 + al;
  const double b0 = al / a0;
  const double a1 = -2.0 * std::cos(w0) / a0;
  const double a2 = (1.0 - al) / a0;
  for (int pass = 0; pass < 2; ++pass) {
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (double& v : band) {
      const double y = b0 * v - b0 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = v;
      y2 = y1;
      y1 = y;
      v = y;
    }
  }
  std::vector<double> edc(n + 1, 0.0);
  for (std::size_t i = n; i-- > 0;) edc[i] = edc[i + 1] + band[i] * band[i];
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double db = 10.0 * std::log10(edc[i] / edc[0]);
    if (db > -5.0 || db < -25.0) continue;
    const double t = static_cast<double>(i) / kFs;
    sx += t;
    sy += db;
    sxx += t * t;
    sxy += t * db;
    ++count;
  }
  const double slope = (count * sxy - sx * sy) / (count * sxx - sx * sx);  // dB per second
  return -60.0 / slope;
}

TEST(Room, ReverberationTimeOfOrderTwelveWithTheTailWithinTenPercentOfEyring) {
  World world(kScene);
  const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
  world.setMocapPose("violin", mic + Eigen::Vector3d(1.8, 1.1, -0.2));
  AcousticConfig cfg = roomConfig();
  cfg.room.max_order = 12;
  cfg.room.late_tail = true;
  // A diffuse case: the same absorption on every surface, falling with frequency.
  const OctaveBands alpha{0.10, 0.12, 0.15, 0.18, 0.22, 0.26, 0.30};
  for (auto& wall : cfg.room.absorption) wall = alpha;
  const int len = 96000;
  const std::vector<float> h =
      renderStill(world, cfg, impulseAt("violin", 100, len, "avsa_room_rt.wav"), len);
  const Eigen::Vector3d l = cfg.room.max_corner - cfg.room.min_corner;
  const double v = l.prod();
  const double area = 2.0 * (l.x() * l.y() + l.y() * l.z() + l.x() * l.z());
  for (std::size_t b : {std::size_t{1}, std::size_t{3}, std::size_t{5}}) {
    const double eyring = 24.0 * std::log(10.0) * v / (340.0 * -area * std::log(1.0 - alpha[b]));
    const double measured = reverberationTime(h, 100, kOctaveBandsHz[b]);
    std::printf("RT60 at %4.0f Hz: %.3f s, Eyring %.3f s (%+.1f %%)\n", kOctaveBandsHz[b], measured,
                eyring, 100.0 * (measured / eyring - 1.0));
    EXPECT_NEAR(measured / eyring, 1.0, 0.10) << kOctaveBandsHz[b] << " Hz";
  }
}

/// Millington and Sette's reverberation time (s): each surface's own loss -S_w ln(1 - alpha_w).
double millingtonSetteRt60(const RoomConfig& room, std::size_t b, double c) {
  const Eigen::Vector3d l = room.max_corner - room.min_corner;
  const std::array<double, 6> area{l.y() * l.z(), l.y() * l.z(), l.x() * l.z(),
                                   l.x() * l.z(), l.x() * l.y(), l.x() * l.y()};
  double loss = 0.0;
  for (std::size_t w = 0; w < 6; ++w) loss += -area[w] * std::log(1.0 - room.absorption[w][b]);
  return 24.0 * std::log(10.0) * room.volume() / (c * loss);
}

// Rooms whose absorption sits on some surfaces (an absorbing ceiling and a carpet between
// hard walls; one absorbing wall): the decay of order 12 with the tail follows Arau-Puchades'
// time, which measured rooms of this kind follow (docs/acoustics.md, "Late tail"), not
// Millington and Sette's, which the tail followed before (2-3x shorter than a ray-traced
// tail). Arau-Puchades' time is checked against its formula by hand for one room too.
TEST(Room, ReverberationTimeWithUnequalSurfacesFollowsArauPuchades) {
  struct Case {
    const char* name;
    Eigen::Vector3d min, max;
    std::array<OctaveBands, 6> absorption;
  };
  const OctaveBands hard{0.02, 0.02, 0.03, 0.03, 0.04, 0.05, 0.05};
  const OctaveBands carpet{0.05, 0.10, 0.20, 0.35, 0.50, 0.60, 0.65};
  const OctaveBands tiles{0.30, 0.45, 0.60, 0.70, 0.70, 0.65, 0.60};
  const std::vector<Case> cases = {{"office: hard walls, carpet, absorbing ceiling",
                                    {-2.5, -2.0, 0.0},
                                    {2.0, 2.2, 2.5},
                                    {hard, hard, hard, hard, carpet, tiles}},
                                   {"one absorbing wall",
                                    {-3.0, -2.5, 0.0},
                                    {3.0, 2.5, 3.0},
                                    {tiles, hard, hard, hard, hard, hard}}};
  for (const auto& c : cases) {
    World world(kScene);
    const Eigen::Vector3d mic = world.sitePose("mic_ext_left").translation();
    world.setMocapPose("violin", mic + Eigen::Vector3d(1.3, 0.9, -0.2));
    AcousticConfig cfg = roomConfig();
    cfg.room.min_corner = c.min;
    cfg.room.max_corner = c.max;
    cfg.room.max_order = 12;
    cfg.room.late_tail = true;
    cfg.room.absorption = c.absorption;
    const int len = 4 * 48000;
    const std::vector<float> h =
        renderStill(world, cfg, impulseAt("violin", 100, len, "avsa_room_rt_unequal.wav"), len);
    for (std::size_t b : {std::size_t{1}, std::size_t{3}, std::size_t{5}}) {
      const double arau = arauPuchadesRt60(cfg.room, b, 340.0);
      const double eyring = eyringRt60(cfg.room, b, 340.0);
      const double ms = millingtonSetteRt60(cfg.room, b, 340.0);
      const double measured = reverberationTime(h, 100, kOctaveBandsHz[b]);
      std::printf(
          "%s, %4.0f Hz: RT60 %.3f s; Arau-Puchades %.3f s (%+.1f %%), Eyring %.3f s, "
          "Millington-Sette %.3f s\n",
          c.name, kOctaveBandsHz[b], measured, arau, 100.0 * (measured / arau - 1.0), eyring, ms);
      EXPECT_NEAR(measured / arau, 1.0, 0.15) << c.name << ", " << kOctaveBandsHz[b] << " Hz";
    }
  }
  // By hand, the office at 1 kHz: V = 4.5 x 4.2 x 2.5 = 47.25 m^3, S = 81.3 m^2; the pairs'
  // mean absorptions 0.03 (x walls, 21 m^2), 0.03 (y walls, 22.5 m^2), 0.525 (floor and
  // ceiling, 37.8 m^2); Eyring's time of each: 0.161 V / (-S ln(1 - alpha)).
  RoomConfig office;
  office.min_corner = cases[0].min;
  office.max_corner = cases[0].max;
  office.absorption = cases[0].absorption;
  const double t_walls = 24.0 * std::log(10.0) * 47.25 / (340.0 * -81.3 * std::log(0.97));
  const double t_floor = 24.0 * std::log(10.0) * 47.25 / (340.0 * -81.3 * std::log(0.475));
  const double by_hand = std::pow(t_walls, (21.0 + 22.5) / 81.3) * std::pow(t_floor, 37.8 / 81.3);
  EXPECT_NEAR(arauPuchadesRt60(office, 3, 340.0), by_hand, 0.01 * by_hand);
}

}  // namespace
}  // namespace avsa::sim
