// Instruments through FluidSynth and speech through eSpeak NG: pitch, vibrato, timing, levels
// and errors, measured by an autocorrelation pitch tracker written here (not audition's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "../support/midi_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/sim/acoustics.hpp"

namespace avsa::sim {
namespace {

constexpr double kFs = 48000.0;

/// Fundamental (Hz) of x[begin, begin + n) by normalised autocorrelation with parabolic
/// refinement, searched in [lo, hi] Hz; 0 when no lag correlates above 0.6 (unvoiced, silent).
double pitchAt(const std::vector<float>& x, std::size_t begin, std::size_t n, double lo,
               double hi) {
  if (begin + n + static_cast<std::size_t>(kFs / lo) + 2 > x.size()) return 0.0;
  const auto lag_min = static_cast<std::size_t>(kFs / hi);
  const auto lag_max = static_cast<std::size_t>(kFs / lo) + 1;
  std::vector<double> r(lag_max + 2, 0.0);
  double e0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) e0 += static_cast<double>(x[begin + i]) * x[begin + i];
  if (e0 <= 0.0) return 0.0;
  for (std::size_t lag = lag_min - 1; lag <= lag_max + 1; ++lag) {
    double c = 0.0;
    double e1 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      c += static_cast<double>(x[begin + i]) * x[begin + i + lag];
      e1 += static_cast<double>(x[begin + i + lag]) * x[begin + i + lag];
    }
    r[lag] = c / std::sqrt(e0 * e1 + 1e-30);
  }
  // The first lag whose correlation is within 10 % of the best: the fundamental, not a multiple.
  const double best = *std::max_element(r.begin() + static_cast<std::ptrdiff_t>(lag_min),
                                        r.begin() + static_cast<std::ptrdiff_t>(lag_max + 1));
  if (best < 0.6) return 0.0;
  for (std::size_t lag = lag_min; lag <= lag_max; ++lag) {
    if (r[lag] >= 0.9 * best && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      const double a = r[lag - 1];
      const double b = r[lag];
      const double c = r[lag + 1];
      const double d = a - 2 * b + c;
      const double off = d < 0.0 ? 0.5 * (a - c) / d : 0.0;
      return kFs / (static_cast<double>(lag) + off);
    }
  }
  return 0.0;
}

double cents(double f, double ref) {
  return 1200.0 * std::log2(f / ref);
}

/// The pitch (cents from ref, 150 to 1000 Hz) of windows of n samples every `step` s over
/// [t0, t1); empty when a window has none.
std::vector<double> centsOver(const std::vector<float>& x, double t0, double t1, double step,
                              std::size_t n, double ref) {
  std::vector<double> out;
  for (double t = t0; t < t1; t += step) {
    const double f = pitchAt(x, static_cast<std::size_t>(t * kFs), n, 150, 1000);
    if (!(f > 0.0)) return {};
    out.push_back(cents(f, ref));
  }
  return out;
}

InstrumentSignal violinNote(int key, double seconds, double vibrato_cents) {
  InstrumentSignal v;
  v.program = 40;
  v.notes = {{0.0, seconds, key, 100}};
  v.vibrato_cents = vibrato_cents;
  v.vibrato_rate_hz = 5.5;
  return v;
}

TEST(Instrument, AViolinNoteSoundsAtItsKeysFrequencyWithItsDuration) {
  // G4 = MIDI 67: 440 * 2^(-2/12) = 392.00 Hz.
  const RenderedSound s = renderInstrument(violinNote(67, 1.5, 0.0), "test");
  const double f_expected = 440.0 * std::pow(2.0, (67 - 69) / 12.0);
  const std::vector<double> err = centsOver(s.samples, 0.3, 1.4, 0.05, 1920, f_expected);
  ASSERT_FALSE(err.empty());
  const double mean =
      std::accumulate(err.begin(), err.end(), 0.0) / static_cast<double>(err.size());
  double worst = 0.0;
  for (double e : err) worst = std::max(worst, std::abs(e));
  std::printf("violin G4 (392.00 Hz): mean pitch error %+.2f cents, worst %.2f over 0.3-1.4 s\n",
              mean, worst);
  // A SoundFont's samples are tuned to a few cents; the bound is a fifth of a semitone, far
  // below the 3 % (51 cents) within which audition groups harmonics.
  EXPECT_LT(std::abs(mean), 10.0);
  EXPECT_LT(worst, 20.0);
  // It lasts its 1.5 s plus a release, not forever and not cut short.
  const double length = static_cast<double>(s.samples.size()) / kFs;
  std::printf("rendered length %.3f s for a 1.5 s note\n", length);
  EXPECT_GT(length, 1.5);
  EXPECT_LT(length, 1.5 + 2.0);
}

TEST(Instrument, PitchBendVibratoHasTheAskedDepthAndRate) {
  const RenderedSound s = renderInstrument(violinNote(67, 3.0, 30.0), "test");
  const double f0 = 440.0 * std::pow(2.0, (67 - 69) / 12.0);
  // Pitch every 5 ms over 0.5-2.5 s (11 vibrato periods).
  const std::vector<double> c = centsOver(s.samples, 0.5, 2.5, 0.005, 960, f0);
  ASSERT_FALSE(c.empty());
  const double mean = std::accumulate(c.begin(), c.end(), 0.0) / static_cast<double>(c.size());
  double sq = 0.0;
  int crossings = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    sq += (c[i] - mean) * (c[i] - mean);
    if (i > 0 && (c[i - 1] - mean < 0.0) != (c[i] - mean < 0.0)) ++crossings;
  }
  // A sinusoid of peak D has RMS D / sqrt(2).
  const double depth = std::sqrt(sq / static_cast<double>(c.size())) * std::sqrt(2.0);
  const double rate = crossings / 2.0 / 2.0;
  std::printf("vibrato: depth %.1f cents (asked 30), rate %.2f Hz (asked 5.5), mean %+.1f cents\n",
              depth, rate, mean);
  EXPECT_NEAR(depth, 30.0, 6.0);
  EXPECT_NEAR(rate, 5.5, 0.5);
  EXPECT_LT(std::abs(mean), 10.0);
}

TEST(Instrument, RenderingIsDeterministicAndLevelsIgnorePauses) {
  InstrumentSignal a = violinNote(60, 0.5, 20.0);
  const RenderedSound one = renderInstrument(a, "test");
  const RenderedSound two = renderInstrument(a, "test");
  EXPECT_EQ(one.samples, two.samples);
  // The same note twice with 2 s of silence between: the active level is the note's (within
  // 0.5 dB), while the plain RMS over the loop falls by the duty cycle.
  InstrumentSignal gap = a;
  gap.notes.push_back({2.5, 0.5, 60, 100});
  const RenderedSound g = renderInstrument(gap, "test");
  double e = 0.0;
  for (float v : g.samples) e += static_cast<double>(v) * v;
  const double plain = std::sqrt(e / static_cast<double>(g.samples.size()));
  const double active_db = 20.0 * std::log10(g.active_rms / one.active_rms);
  std::printf("active level of two notes 2 s apart vs one: %+.2f dB; plain RMS %+.2f dB\n",
              active_db, 20.0 * std::log10(plain / one.active_rms));
  EXPECT_LT(std::abs(active_db), 0.5);
  EXPECT_LT(plain, one.active_rms * std::pow(10.0, -3.0 / 20.0));
}

// A standard MIDI file written here (format 0, 480 ticks per quarter at the default 120 bpm:
// 0.5 s per quarter): a violin's C4 for a quarter, then A4 for a quarter.
TEST(Instrument, AMidiFilePlaysItsNotesAtTheirTimes) {
  const std::vector<unsigned char> track = {0x00, 0xC0, 40,             // program: violin
                                            0x00, 0x90, 60,   100,      // C4 on
                                            0x83, 0x60, 0x80, 60,  64,  // 480 ticks later: off
                                            0x00, 0x90, 69,   100,      // A4 on
                                            0x83, 0x60, 0x80, 69,  64,  // off
                                            0x00, 0xFF, 0x2F, 0x00};    // end of track
  std::vector<unsigned char> file = {
      'M', 'T',  'h',  'd', 0,   0,   0,   6, 0, 0, 0,
      1,   0x01, 0xE0, 'M', 'T', 'r', 'k', 0, 0, 0, static_cast<unsigned char>(track.size())};
  file.insert(file.end(), track.begin(), track.end());
  const auto path = std::filesystem::temp_directory_path() / "avsa_two_notes.mid";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(file.data(), 1, file.size(), f);
    std::fclose(f);
  }
  InstrumentSignal midi;
  midi.midi = path;
  const RenderedSound s = renderInstrument(midi, "test");
  const double c4 = 440.0 * std::pow(2.0, -9 / 12.0);
  const double f1 = pitchAt(s.samples, static_cast<std::size_t>(0.25 * kFs), 1920, 150, 1000);
  const double f2 = pitchAt(s.samples, static_cast<std::size_t>(0.75 * kFs), 1920, 150, 1000);
  const double length = static_cast<double>(s.samples.size()) / kFs;
  std::printf("MIDI: %.2f Hz at 0.25 s (C4 %.2f), %.2f Hz at 0.75 s (A4 440), %.3f s long\n", f1,
              c4, f2, length);
  EXPECT_LT(std::abs(cents(f1, c4)), 20.0);
  EXPECT_LT(std::abs(cents(f2, 440.0)), 20.0);
  EXPECT_GT(length, 1.0);
  EXPECT_LT(length, 3.0);
  std::filesystem::remove(path);
}

TEST(Instrument, BadInputNamesTheField) {
  const auto message = [](const InstrumentSignal& s) {
    try {
      (void)renderInstrument(s, "source 'x'");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  InstrumentSignal missing = violinNote(60, 1.0, 0.0);
  missing.soundfont = "/nonexistent/none.sf2";
  EXPECT_NE(message(missing).find("instrument.soundfont '/nonexistent/none.sf2': no such file"),
            std::string::npos)
      << message(missing);
  InstrumentSignal key = violinNote(128, 1.0, 0.0);
  EXPECT_NE(message(key).find("instrument.notes[0].key"), std::string::npos);
  InstrumentSignal program = violinNote(60, 1.0, 0.0);
  program.program = 200;
  EXPECT_NE(message(program).find("instrument.program"), std::string::npos);
  InstrumentSignal none;
  EXPECT_NE(message(none).find("exactly one of notes"), std::string::npos);
  InstrumentSignal midi = violinNote(60, 1.0, 0.0);
  midi.notes.clear();
  midi.midi = "/nonexistent/tune.mid";
  EXPECT_NE(message(midi).find("instrument.midi '/nonexistent/tune.mid'"), std::string::npos);
}

// The playing time read from the file's events (before anything is rendered), against the
// times the format defines: ticks over the division at the tempo in force.
TEST(Instrument, AMidiFilesPlayingTimeFollowsItsTempoMapAndDivision) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / "avsa_midi_length.mid";
  using avsa::test::midiVarLength;
  using avsa::test::writeMidiFile;
  const auto length = [&](std::vector<unsigned char> events, int division) {
    writeMidiFile(p, std::move(events), division);
    return midiPlayingTimeS(p, "test");
  };
  // One note of 2.5 s at the default 120 bpm (960 ticks a second at 480 a quarter).
  EXPECT_NEAR(length(avsa::test::midiOneNote(60, 2.5), 480), 2.5, 1e-9);
  // A quarter at 120 bpm, then FF 51 to 1 s a quarter, then two quarters (running status: the
  // second note-off has no status byte): 0.5 + 2 = 2.5 s.
  std::vector<unsigned char> e = {0x90, 60, 100};
  e.insert(e.begin(), 0x00);
  auto d = midiVarLength(480);
  e.insert(e.end(), d.begin(), d.end());
  e.insert(e.end(), {0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40});  // 1,000,000 us a quarter
  e.insert(e.end(), {0x00, 0x90, 62, 100});
  d = midiVarLength(960);
  e.insert(e.end(), d.begin(), d.end());
  e.insert(e.end(), {62, 0});  // running status: note 62 velocity 0
  EXPECT_NEAR(length(e, 480), 2.5, 1e-9);
  // SMPTE: 25 frames a second of 40 ticks (division 0xE7 0x28): 1000 ticks a second.
  d = midiVarLength(3000);
  std::vector<unsigned char> smpte = {0x00, 0x90, 60, 100};
  smpte.insert(smpte.end(), d.begin(), d.end());
  smpte.insert(smpte.end(), {0x80, 60, 64});
  EXPECT_NEAR(length(smpte, 0xE728), 3.0, 1e-9);
  // A track cut short, and a data byte with no status before it, are not MIDI files.
  writeMidiFile(p, {0x00, 0x90, 60}, 480);
  EXPECT_THROW((void)midiPlayingTimeS(p, "test"), Error);
  writeMidiFile(p, {0x00, 60, 100}, 480);
  EXPECT_THROW((void)midiPlayingTimeS(p, "test"), Error);
  fs::remove(p);
}

TEST(Speech, VoicedPartsHaveAVoicesPitchAndTheTextItsDuration) {
  SpeechSignal sp;
  sp.text = "Hello robot, please look at me while I am talking to you.";
  sp.words_per_minute = 160;
  sp.pause_s = 0.0;
  const RenderedSound s = renderSpeech(sp, "test");
  const double length = static_cast<double>(s.samples.size()) / kFs;
  // 12 words at 160 per minute: 4.5 s of speech; eSpeak adds the comma's pause and phrase ends.
  std::printf("12 words at 160 wpm: %.2f s\n", length);
  EXPECT_GT(length, 2.5);
  EXPECT_LT(length, 7.0);
  // Voiced 20 ms frames: pitch of an adult voice (eSpeak's en at pitch 50 is near 120 Hz).
  std::vector<double> f0;
  int frames = 0;
  for (std::size_t i = 0; i + 4000 < s.samples.size(); i += 960) {
    ++frames;
    const double f = pitchAt(s.samples, i, 960, 60, 400);
    if (f > 0.0) f0.push_back(f);
  }
  std::sort(f0.begin(), f0.end());
  const double voiced = static_cast<double>(f0.size()) / frames;
  const double median = f0[f0.size() / 2];
  std::printf("voiced frames %.0f %%, median f0 %.1f Hz, 10-90 %% %.1f-%.1f Hz\n", 100 * voiced,
              median, f0[f0.size() / 10], f0[f0.size() * 9 / 10]);
  EXPECT_GT(voiced, 0.3);
  EXPECT_LT(voiced, 0.95);
  EXPECT_GT(median, 80.0);
  EXPECT_LT(median, 180.0);
  // A higher pitch setting raises the median.
  SpeechSignal high = sp;
  high.pitch = 90;
  const RenderedSound h = renderSpeech(high, "test");
  std::vector<double> fh;
  for (std::size_t i = 0; i + 4000 < h.samples.size(); i += 960) {
    const double f = pitchAt(h.samples, i, 960, 60, 400);
    if (f > 0.0) fh.push_back(f);
  }
  std::sort(fh.begin(), fh.end());
  std::printf("pitch 90: median f0 %.1f Hz\n", fh[fh.size() / 2]);
  EXPECT_GT(fh[fh.size() / 2], median * 1.2);
}

TEST(Speech, DeterministicWithItsPauseAndBadInputNamed) {
  SpeechSignal sp;
  sp.text = "one two three";
  sp.pause_s = 0.25;
  const RenderedSound a = renderSpeech(sp, "test");
  const RenderedSound b = renderSpeech(sp, "test");
  EXPECT_EQ(a.samples, b.samples);
  // The pause is trailing silence of exactly 0.25 s.
  std::size_t trailing = 0;
  for (auto it = a.samples.rbegin(); it != a.samples.rend() && *it == 0.0f; ++it) ++trailing;
  EXPECT_EQ(trailing, 12000u);
  const auto message = [](const SpeechSignal& s) {
    try {
      (void)renderSpeech(s, "source 'x'");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SpeechSignal voice = sp;
  voice.voice = "no-such-voice";
  EXPECT_NE(message(voice).find("speech.voice 'no-such-voice'"), std::string::npos);
  SpeechSignal empty;
  EXPECT_NE(message(empty).find("speech.text"), std::string::npos);
  SpeechSignal rate = sp;
  rate.words_per_minute = 1000;
  EXPECT_NE(message(rate).find("speech.words_per_minute"), std::string::npos);
}

}  // namespace
}  // namespace avsa::sim
