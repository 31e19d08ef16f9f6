// The truth of every sound (docs/acoustics.md, "Truth of every sound"): when each kind of source
// sounds, as AcousticPropagator::emissionSegments says, against the onsets of what it renders at
// a microphone, delayed by the path: tones, noise, WAV files, instruments and speech.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "../support/wav_file.hpp"
#include "avsa/sim/acoustics.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {
namespace {

constexpr double kFs = robot::AudioBlock::kSampleRate;
const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

std::string writeWav(const std::string& name, const std::vector<float>& samples) {
  return avsa::test::writeMonoWav(name, samples, 48000);
}

/// The source switched on at `on_s` (and off at `off_s`) rendered for `seconds` at the external
/// left microphone, free field: the times (s) where 1 ms windows rise above 40 dB below the
/// loudest after at least 20 ms below it.
struct Rendered {
  std::vector<double> onsets;
  std::vector<std::pair<double, double>> segments;  ///< emissionSegments, emission time
  double delay_s = 0.0;                             ///< source to the microphone
};

Rendered render(SoundSource s, double on_s, double off_s, double seconds) {
  World world(kScene);
  AcousticConfig cfg;
  cfg.head = HeadModel::kNone;
  cfg.motors.enabled = false;
  cfg.self_noise_dbfs = -std::numeric_limits<double>::infinity();
  s.name = "source";
  s.body = "violin";
  s.start_s = 0.0;
  s.stop_s = 0.0;  // silent until switched, as a scenario's sounds are
  AcousticPropagator prop(world, cfg, {s});
  prop.capture(world);
  prop.setSourceActive("source", true, on_s);
  if (off_s > on_s) prop.setSourceActive("source", false, off_s);
  const auto block = prop.render(static_cast<std::size_t>(seconds * kFs));
  const auto& x = block.channels[0];
  std::vector<double> power;
  for (std::size_t i = 0; i + 48 <= x.size(); i += 48) {
    double e = 0.0;
    for (std::size_t k = i; k < i + 48; ++k) e += static_cast<double>(x[k]) * x[k];
    power.push_back(e / 48.0);
  }
  double peak = 0.0;
  for (const double p : power) peak = std::max(peak, p);
  Rendered r;
  int quiet = 20;
  for (std::size_t w = 0; w < power.size(); ++w) {
    if (power[w] >= peak * 1e-4) {
      if (quiet >= 20) r.onsets.push_back(static_cast<double>(w) * 48.0 / kFs);
      quiet = 0;
    } else {
      ++quiet;
    }
  }
  r.segments = prop.emissionSegments("source", 0.0, seconds);
  r.delay_s =
      (world.bodyPose("violin").translation() - world.sitePose("mic_ext_left").translation())
          .norm() /
      cfg.speed_of_sound;
  return r;
}

/// Every rendered onset has a segment that starts within 10 ms of it, delayed by the path, and
/// every segment that starts after a silence has a rendered onset.
void expectOnsetsAgree(const Rendered& r, std::size_t expected, const char* what) {
  std::vector<double> starts;
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    if (i == 0 || r.segments[i].first - r.segments[i - 1].second >= 0.02)
      starts.push_back(r.segments[i].first + r.delay_s);
  }
  ASSERT_EQ(r.onsets.size(), expected) << what;
  ASSERT_EQ(starts.size(), expected) << what;
  for (std::size_t i = 0; i < expected; ++i) {
    EXPECT_NEAR(starts[i], r.onsets[i], 0.010) << what << " onset " << i;
    std::printf("%s onset %zu: truth %.4f s, rendered %.4f s\n", what, i, starts[i], r.onsets[i]);
  }
}

TEST(SoundTruth, ToneAndNoiseSoundWhileSwitchedOn) {
  SoundSource tone;
  tone.signal = HarmonicTone{440.0, {1.0, 0.5}, 0.0, 5.0};
  const auto t = render(tone, 0.3, 0.8, 1.2);
  ASSERT_EQ(t.segments.size(), 1u);
  EXPECT_NEAR(t.segments[0].first, 0.3, 1e-9);
  EXPECT_NEAR(t.segments[0].second, 0.8, 1e-9);
  expectOnsetsAgree(t, 1, "tone");
  SoundSource noise;
  noise.signal = NoiseSignal{NoiseSignal::Color::kPink};
  expectOnsetsAgree(render(noise, 0.45, 1.0, 1.2), 1, "pink noise");
}

TEST(SoundTruth, AWavFileSoundsInItsBurstsNotItsSilences) {
  // 0.2 s of silence, 0.3 s of a tone, 0.35 s of silence, 0.2 s of noise-like clicks.
  std::vector<float> x(static_cast<std::size_t>(1.05 * kFs), 0.0f);
  for (std::size_t i = 9600; i < 24000; ++i)
    x[i] = 0.3f * static_cast<float>(std::sin(2 * M_PI * 700 * static_cast<double>(i) / kFs));
  for (std::size_t i = 40800; i < 50400; ++i) x[i] = (i % 37 < 3) ? 0.4f : -0.02f;
  SoundSource wav;
  wav.signal = WavSignal{writeWav("bursts.wav", x), false};
  wav.attack_s = 0.0;
  const auto r = render(wav, 0.25, 2.0, 1.6);
  // The bursts at 0.25 + 0.2 and 0.25 + 0.85 s of emission.
  ASSERT_GE(r.segments.size(), 2u);
  EXPECT_NEAR(r.segments.front().first, 0.45, 0.0051);
  expectOnsetsAgree(r, 2, "WAV bursts");
}

TEST(SoundTruth, InstrumentNotesAndSpeechPhrasesAreSegmentsOfTheirOwn) {
  SoundSource piano;
  InstrumentSignal notes;
  notes.program = 0;
  notes.notes = {{0.0, 0.3, 60, 100}, {1.2, 0.3, 64, 100}};
  notes.loop = false;
  piano.signal = notes;
  expectOnsetsAgree(render(piano, 0.2, 3.5, 3.5), 2, "piano notes");
  SoundSource talker;
  SpeechSignal speech;
  speech.text = "Hello.";
  speech.loop = false;
  talker.signal = speech;
  const auto s = render(talker, 0.3, 3.0, 2.5);
  ASSERT_FALSE(s.onsets.empty());
  ASSERT_FALSE(s.segments.empty());
  EXPECT_NEAR(s.segments.front().first + s.delay_s, s.onsets.front(), 0.010) << "speech";
}

}  // namespace
}  // namespace avsa::sim
