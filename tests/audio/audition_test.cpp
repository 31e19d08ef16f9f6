#include "avsa/audio/audition.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>

#include "avsa/common/error.hpp"
#include "avsa/robot/sphere_head.hpp"

namespace avsa::audio {
namespace {

using robot::AudioBlock;
constexpr double kFs = 48000.0;

double wrapPi(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

std::vector<std::complex<float>> spectrumOf(const std::vector<double>& x) {
  // A direct DFT of the windowed frame: independent of the FFT in the pipeline.
  const int n = static_cast<int>(x.size());
  const auto w = hannWindow(n);
  std::vector<std::complex<float>> s(static_cast<std::size_t>(n / 2 + 1));
  for (int k = 0; k <= n / 2; ++k) {
    std::complex<double> acc = 0.0;
    for (int i = 0; i < n; ++i)
      acc += static_cast<double>(w[static_cast<std::size_t>(i)]) * x[static_cast<std::size_t>(i)] *
             std::exp(std::complex<double>(0, -2.0 * M_PI * k * i / n));
    s[static_cast<std::size_t>(k)] = {static_cast<float>(acc.real()),
                                      static_cast<float>(acc.imag())};
  }
  return s;
}

TEST(PeakInterpolation, CleanTonesAnywhereBetweenBins) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> freq(100.0, 5000.0);
  std::uniform_real_distribution<double> ph(-M_PI, M_PI);
  double worst_f = 0.0;
  double worst_p = 0.0;
  double worst_a = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double f = freq(gen);
    const double phase = ph(gen);
    std::vector<double> x(1024);
    for (int i = 0; i < 1024; ++i)
      x[static_cast<std::size_t>(i)] = 0.3 * std::cos(2.0 * M_PI * f * i / kFs + phase);
    const auto s = spectrumOf(x);
    int k = 1;
    for (int j = 1; j < 512; ++j) {
      if (std::abs(s[static_cast<std::size_t>(j)]) > std::abs(s[static_cast<std::size_t>(k)]))
        k = j;
    }
    const auto p = interpolatePeak(s, k, 1024);
    worst_f = std::max(worst_f, std::abs(p.bin * kFs / 1024 - f));
    worst_p = std::max(worst_p, std::abs(wrapPi(p.phase - phase)));
    worst_a = std::max(worst_a, std::abs(p.amplitude - 0.3) / 0.3);
  }
  EXPECT_LT(worst_f, 0.05);  // Hz
  EXPECT_LT(worst_p, 0.02);  // rad
  EXPECT_LT(worst_a, 0.01);
}

TEST(PeakInterpolation, TenDecibelSnrWithinOneHertz) {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> freq(100.0, 5000.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double f = freq(gen);
    // SNR 10 dB: tone power 0.045 (amplitude 0.3), white noise power 0.0045.
    std::vector<double> x(1024);
    for (int i = 0; i < 1024; ++i)
      x[static_cast<std::size_t>(i)] =
          0.3 * std::cos(2.0 * M_PI * f * i / kFs) + std::sqrt(0.0045) * noise(gen);
    const auto s = spectrumOf(x);
    const int k0 = static_cast<int>(std::lround(f * 1024 / kFs));
    int k = k0;
    for (int j = k0 - 1; j <= k0 + 1; ++j) {
      if (std::abs(s[static_cast<std::size_t>(j)]) > std::abs(s[static_cast<std::size_t>(k)]))
        k = j;
    }
    worst = std::max(worst, std::abs(interpolatePeak(s, k, 1024).bin * kFs / 1024 - f));
  }
  EXPECT_LT(worst, 1.0);
}

/// Four channels of harmonic tones: each source (f0, partial amplitudes, onset, offset,
/// interaural delay in seconds, positive = right ear first) with 10 ms raised-cosine ramps.
struct Tone {
  double f0;
  std::vector<double> partials;
  double on;
  double off;
  double itd = 0.0;
  double level = 0.05;
};

AudioBlock synthesise(const std::vector<Tone>& tones, double seconds, double noise = 1e-4,
                      unsigned seed = 1) {
  AudioBlock b;
  const auto n = static_cast<std::size_t>(seconds * kFs);
  for (auto& c : b.channels) c.assign(n, 0.0f);
  std::mt19937 gen(seed);
  std::normal_distribution<double> g(0.0, noise);
  const double ramp = 0.01;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kFs;
    double l = 0.0;
    double r = 0.0;
    for (const auto& tone : tones) {
      const auto env = [&](double tt) {
        if (tt < tone.on || tt > tone.off + ramp) return 0.0;
        const double a = std::min(1.0, (tt - tone.on) / ramp);
        const double d = tt > tone.off ? 1.0 - (tt - tone.off) / ramp : 1.0;
        return (0.5 - 0.5 * std::cos(M_PI * a)) * (0.5 - 0.5 * std::cos(M_PI * std::max(d, 0.0)));
      };
      // Left hears the wave later by itd / 2, right earlier by itd / 2.
      const double tl = t - tone.itd / 2;
      const double tr = t + tone.itd / 2;
      for (std::size_t h = 0; h < tone.partials.size(); ++h) {
        const double w = 2.0 * M_PI * tone.f0 * (h + 1);
        l += tone.level * env(tl) * tone.partials[h] * std::sin(w * tl);
        r += tone.level * env(tr) * tone.partials[h] * std::sin(w * tr);
      }
    }
    b.channels[0][i] = static_cast<float>(l + g(gen));
    b.channels[1][i] = static_cast<float>(r + g(gen));
    b.channels[2][i] = static_cast<float>(0.18 * l + g(gen));
    b.channels[3][i] = static_cast<float>(0.18 * r + g(gen));
  }
  return b;
}

const std::vector<double> kViolin = {1,       1.0 / 2, 1.0 / 3, 1.0 / 4,
                                     1.0 / 5, 1.0 / 6, 1.0 / 7, 1.0 / 8};
const std::vector<double> kFlute = {1.0, 0.35, 0.15, 0.08, 0.04};

std::string describe(const std::vector<PitchTrack>& t) {
  std::string out;
  for (const auto& tr : t) {
    out += "[" + std::to_string(tr.f0_hz) + " Hz " + std::to_string(tr.onset_s) + ".." +
           std::to_string(tr.offset_s) + " s] ";
  }
  return out;
}

/// Feeds b to a in blocks of `block` samples; `each` gets the audition after every block.
template <typename Each>
void feedInBlocks(Audition& a, const AudioBlock& b, std::size_t block, bool motors,
                  std::optional<double> head_yaw_deg, Each each) {
  AudioBlock chunk;
  for (std::size_t s = 0; s < b.frames(); s += block) {
    const std::size_t n = std::min(block, b.frames() - s);
    chunk.first_sample = static_cast<std::int64_t>(s);
    for (std::size_t c = 0; c < 4; ++c)
      chunk.channels[c].assign(b.channels[c].begin() + static_cast<std::ptrdiff_t>(s),
                               b.channels[c].begin() + static_cast<std::ptrdiff_t>(s + n));
    a.feed(chunk, motors, head_yaw_deg);
    each(a);
  }
  a.finish();
}

std::vector<PitchTrack> run(const AudioBlock& b, AuditionParameters p = {},
                            std::size_t block = 4096) {
  Audition a(p);
  feedInBlocks(a, b, block, false, std::nullopt, [](Audition&) {});
  return a.tracks();
}

TEST(Pitch, ViolinAndFluteAloneAndTogetherWithOnsetsAndOffsets) {
  const double hop = 360.0 / kFs;
  {
    const auto t = run(synthesise({{262.0, kViolin, 0.2, 0.8}}, 1.2));
    ASSERT_EQ(t.size(), 1u) << describe(t);
    EXPECT_NEAR(t[0].f0_hz, 262.0, 1.0);
    EXPECT_NEAR(t[0].onset_s, 0.2, 2 * hop);
    EXPECT_NEAR(t[0].offset_s, 0.8, 2 * hop);
  }
  {
    const auto t = run(synthesise({{525.0, kFlute, 0.3, 0.9}}, 1.2));
    ASSERT_EQ(t.size(), 1u) << describe(t);
    EXPECT_NEAR(t[0].f0_hz, 525.0, 1.0);
    EXPECT_NEAR(t[0].onset_s, 0.3, 2 * hop);
    EXPECT_NEAR(t[0].offset_s, 0.9, 2 * hop);
  }
  // Together, an octave apart (every flute harmonic is a violin one), from two directions
  // (ITD +-0.2 ms, about 22 degrees either side; +-0.1 ms with the flute starting later).
  // From one direction they are one harmonic sound: the excess energy on the even harmonics
  // alone does not tell them from one real instrument (a bowed violin's even harmonics stand
  // 1.2 times, its third ones 2.5 times above their neighbours; test
  // AuditionOnPropagator.ABowedViolinNoteWithVibratoIsOneSound).
  for (const auto& [itd, flute_on] : {std::pair{2e-4, 0.2}, std::pair{1e-4, 0.6}}) {
    const auto t = run(synthesise(
        {{262.0, kViolin, 0.2, 1.6, itd, 0.04}, {525.0, kFlute, flute_on, 1.6, -itd, 0.05}}, 1.8));
    std::vector<double> f0s;
    for (const auto& tr : t) {
      if (tr.offset_s - tr.onset_s > 0.5) f0s.push_back(tr.f0_hz);
    }
    std::sort(f0s.begin(), f0s.end());
    ASSERT_EQ(f0s.size(), 2u) << "ITD " << itd << ": " << describe(t);
    EXPECT_NEAR(f0s[0], 262.0, 1.0);
    EXPECT_NEAR(f0s[1], 525.0, 1.0);
  }
}

TEST(Pitch, MissingFundamentalStillGivesThePitch) {
  // Harmonics 2..6 of 300 Hz only.
  const auto t = run(synthesise({{300.0, {0.0, 1.0, 0.8, 0.6, 0.5, 0.4}, 0.1, 0.7}}, 0.9));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0].f0_hz, 300.0, 1.0);
  EXPECT_THAT(t[0].harmonic_numbers, ::testing::Not(::testing::Contains(1)));
}

TEST(Direction, FreeFieldEpipolarWithinOneDegree) {
  AuditionParameters p;
  p.head = HeadGeometry::kNone;
  for (double az = -80; az <= 80; az += 10) {
    const double itd = 0.18 * std::sin(az * M_PI / 180.0) / 340.0;  // two microphones b apart
    const auto t = run(synthesise({{262.0, kViolin, 0.05, 0.6, itd}}, 0.7), p);
    ASSERT_EQ(t.size(), 1u) << az;
    EXPECT_NEAR(t[0].h_alpha_deg, az, 1.0) << az;
  }
}

TEST(Audition, BlockSizeDoesNotChangeTheResult) {
  const auto b =
      synthesise({{262.0, kViolin, 0.1, 0.5, 2e-4}, {525.0, kFlute, 0.6, 0.9, -3e-4}}, 1.0);
  const auto a = run(b, {}, 360);
  const auto c = run(b, {}, 4801);
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].f0_hz, c[i].f0_hz);
    EXPECT_DOUBLE_EQ(a[i].h_alpha_deg, c[i].h_alpha_deg);
    EXPECT_DOUBLE_EQ(a[i].onset_s, c[i].onset_s);
  }
}

TEST(Audition, EventsComeInOnsetOffsetPairs) {
  Audition a;
  auto b = synthesise({{262.0, kViolin, 0.1, 0.4}, {525.0, kFlute, 0.5, 0.8}}, 1.0);
  a.feed(b, false);
  a.finish();
  const auto events = a.takeEvents();
  ASSERT_EQ(events.size(), 4u);
  std::map<int, int> state;
  for (const auto& e : events) {
    if (e.type == AudioEvent::Type::kOnset) {
      EXPECT_EQ(state[e.track]++, 0);
    } else {
      EXPECT_EQ(state[e.track]--, 1);
    }
  }
}

TEST(Audition, ABurstOfNaNAndInfWhileTheMotorsRunDoesNotStopDetection) {
  // A glitching device: 2 ms of NaN on every channel at 0.6 s and 10 samples of Inf on one
  // internal channel at 1.0 s, with the motors running throughout (the adaptive filter
  // learns). Before, the filter's weights became NaN and nothing was detected after 0.6 s.
  auto b = synthesise({{262.0, kViolin, 0.1, 1.6}}, 1.8);
  const auto burst = static_cast<std::size_t>(0.6 * kFs);
  for (auto& c : b.channels) {
    for (std::size_t i = burst; i < burst + 96; ++i) c[i] = std::numeric_limits<float>::quiet_NaN();
  }
  const auto inf_at = static_cast<std::size_t>(1.0 * kFs);
  for (std::size_t i = inf_at; i < inf_at + 10; ++i)
    b.channels[2][i] = std::numeric_limits<float>::infinity();
  Audition a;
  AudioBlock chunk;
  double heard_again = -1.0;
  for (std::size_t s = 0; s < b.frames(); s += 480) {
    const std::size_t n = std::min<std::size_t>(480, b.frames() - s);
    chunk.first_sample = static_cast<std::int64_t>(s);
    for (std::size_t c = 0; c < 4; ++c)
      chunk.channels[c].assign(b.channels[c].begin() + static_cast<std::ptrdiff_t>(s),
                               b.channels[c].begin() + static_cast<std::ptrdiff_t>(s + n));
    for (const auto& f : a.feed(chunk, true)) {
      for (float v : f.power_db) ASSERT_FALSE(std::isnan(v)) << "frame at " << f.t;
      for (const auto& p : f.pitches) {
        if (std::abs(p.f0_hz - 262.0) < 3.0 && f.t > 0.6 + 0.002 && heard_again < 0.0)
          heard_again = f.t;
      }
    }
  }
  a.finish();
  // The filter recovers: the violin's pitch is back within 0.1 s of the burst's end (the frames
  // whose 21 ms window holds the burst cannot be clean).
  const double burst_end = 0.6 + 96.0 / kFs;
  std::printf("NaN burst: the pitch is heard again %.1f ms after it\n",
              1000.0 * (heard_again - burst_end));
  EXPECT_GE(heard_again, burst_end);
  EXPECT_LE(heard_again, burst_end + 0.1);
  EXPECT_EQ(a.invalidSamples(), 4 * 96 + 10);
  EXPECT_TRUE(std::isfinite(a.cancellationDb()));
  // The violin is heard after the burst: a 262 Hz sound that lasts to the tone's end.
  double last_offset = 0.0;
  for (const auto& t : a.tracks()) {
    if (std::abs(t.f0_hz - 262.0) < 3.0) last_offset = std::max(last_offset, t.offset_s);
  }
  EXPECT_NEAR(last_offset, 1.6, 0.05) << describe(a.tracks());
}

TEST(Audition, NonContiguousBlocksAreRejected) {
  Audition a;
  AudioBlock b;
  for (auto& c : b.channels) c.assign(1000, 0.0f);
  a.feed(b, false);
  b.first_sample = 5000;
  EXPECT_THAT([&] { a.feed(b, false); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("contiguous")));
}

}  // namespace
}  // namespace avsa::audio

namespace avsa::audio {
namespace {

/// The events of a synthesised recording fed in 10 ms blocks, the motors said to run or not.
std::vector<AudioEvent> eventsOf(const AudioBlock& b, bool motors, AuditionParameters p = {},
                                 std::optional<double> head_yaw_deg = std::nullopt) {
  Audition a(p);
  std::vector<AudioEvent> out;
  const auto take = [&](Audition& x) {
    for (const auto& e : x.takeEvents()) out.push_back(e);
  };
  feedInBlocks(a, b, 480, motors, head_yaw_deg, take);
  take(a);
  return out;
}

int onsets(const std::vector<AudioEvent>& events) {
  return static_cast<int>(std::count_if(events.begin(), events.end(), [](const AudioEvent& e) {
    return e.type == AudioEvent::Type::kOnset;
  }));
}

TEST(Audition, AGapWhileTheMotorsRunIsOneSoundAnUnmaskedGapTwo) {
  // The violin silent for 0.2 s: with the motors running the pitch may only be masked (the
  // track holds track_hold_s = 0.5 s), with them still the sound has ended.
  const auto b =
      synthesise({{262.0, kViolin, 0.1, 0.5, 2e-4}, {262.0, kViolin, 0.7, 1.1, 2e-4}}, 1.4);
  EXPECT_EQ(onsets(eventsOf(b, true)), 1);
  EXPECT_EQ(onsets(eventsOf(b, false)), 2);
  // Longer than the hold: two sounds either way.
  const auto c =
      synthesise({{262.0, kViolin, 0.1, 0.5, 2e-4}, {262.0, kViolin, 1.2, 1.6, 2e-4}}, 1.9);
  EXPECT_EQ(onsets(eventsOf(c, true)), 2);
}

TEST(Audition, AnOffsetCarriesTheDirectionWhereTheSoundEnded) {
  // One sound that moves from 20 degrees right to 20 degrees left halfway (free field): its
  // onset says where it started, its offset where it ended, not the mean of the two.
  AuditionParameters p;
  p.head = HeadGeometry::kNone;
  const double itd = 0.18 * std::sin(20.0 * M_PI / 180.0) / 340.0;
  const auto b =
      synthesise({{262.0, kViolin, 0.1, 0.6, itd}, {262.0, kViolin, 0.6, 1.1, -itd}}, 1.3);
  const auto events = eventsOf(b, false, p, 10.0);
  ASSERT_EQ(onsets(events), 1);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_NEAR(events[0].h_alpha_deg, 20.0, 2.0);
  EXPECT_NEAR(events[1].h_alpha_deg, -20.0, 2.0);
  // With the head's yaw given (10 degrees, positive left) the same in the world frame:
  // H_alpha - yaw, since H_alpha is positive to the right.
  ASSERT_TRUE(events[0].azimuth_world_deg.has_value());
  ASSERT_TRUE(events[1].azimuth_world_deg.has_value());
  EXPECT_NEAR(*events[0].azimuth_world_deg, events[0].h_alpha_deg - 10.0, 1e-9);
  EXPECT_NEAR(*events[1].azimuth_world_deg, events[1].h_alpha_deg - 10.0, 1e-9);
}

}  // namespace
}  // namespace avsa::audio
