// Values checked where they are written (docs/reliability.md, "Checked before any work"): each
// case is input that an earlier avsa accepted and then ran wrong or for minutes. Each must exit
// 1 with one line naming the file and line (or the flag) and the field, write no output, and
// do so before the work it would have cost: its peak memory stays that of a start-up (the
// bound says what the work would have needed, never a time).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/child_usage.hpp"
#include "../support/midi_file.hpp"
#include "../support/temp_dir.hpp"
#include "avsa/sim/acoustics.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

const std::string kModel = AVSA_MODELS_DIR "/flute_violin.xml";
const std::string kScenario = AVSA_SCENARIOS_DIR "/flute_violin.yaml";
// Start-up and parsing of a scenario take 150 to 200 MB here (MuJoCo, OpenCV, the model); the
// work each case would have done takes a gigabyte or more.
constexpr long kStartUpKb = 400 * 1024;

fs::path dir() {
  return avsa::test::processTempDir("avsa_checked");
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

struct Outcome {
  int status = -1;
  std::string output;
  long peak_rss_kb = 0;
};

Outcome avsa(const std::vector<std::string>& args) {
  const fs::path log = dir() / "output.txt";
  const auto u = avsa::test::runChild(AVSA_CLI, args, log.string());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(u.status) ? WEXITSTATUS(u.status) : -1, ss.str(), u.peak_rss_kb};
}

/// Exit 1, exactly one line, which holds `message`; no output directory; a start-up's memory.
void expectRefused(const Outcome& r, const std::string& message, const fs::path& out) {
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(message));
  EXPECT_THAT(r.output, testing::StartsWith("avsa: error: "));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_LT(r.peak_rss_kb, kStartUpKb);
}

/// A scenario with the violin's sound `sound` (YAML) and a short timeline that plays it.
fs::path violinScenario(const std::string& name, const std::string& sound,
                        const std::string& extra = "") {
  return write(name, "model: " + kModel + "\n" + extra +
                         "objects:\n  violin: {body: violin, position_cm: [27, -38, 183], "
                         "sound: " +
                         sound + "}\ntimeline:\n  - play: violin\n  - wait: 0.5\n");
}

void expectRunRefused(const fs::path& scenario, const std::string& message) {
  SCOPED_TRACE(scenario.string());
  const fs::path out = dir() / "out";
  expectRefused(avsa({"run", scenario.string(), "--out", out.string(), "--size", "176x132"}),
                scenario.string() + message, out);
}

void expectPlanRefused(const std::string& name, const std::string& body,
                       const std::string& message) {
  const auto f = write(name, "scenarios: " + kScenario + "\nflags: {size: 320x240}\n" + body);
  SCOPED_TRACE(name);
  const fs::path out = dir() / "plan";
  expectRefused(avsa({"sweep", "plan", f.string(), "--out", out.string()}), f.string() + message,
                out);
}

TEST(CheckedInput, SweepRandomIntegersBeyondExactNumbersAreRefusedNotWrapped) {
  // A span of 2e19 overflowed a 64-bit integer: three draws of 0, or INT64_MIN.
  expectPlanRefused("wide.yaml",
                    "parameters:\n  - {set: objects.violin.position_cm.0, random: {integer: "
                    "[-1e19, 1e19], count: 3, seed: 1}}\n",
                    ":4: parameters[0].random.integer: expected integers lo <= hi, each within "
                    "+-2^53");
  expectPlanRefused("high.yaml",
                    "parameters:\n  - {set: objects.violin.position_cm.0, random: {integer: [0, "
                    "9.3e18], count: 3, seed: 1}}\n",
                    ":4: parameters[0].random.integer: expected integers lo <= hi");
}

TEST(CheckedInput, SweepFlagRangesAndKeysAreCheckedAtPlanTimeWithTheirLine) {
  // frame_rate 0 to 100: the CLI's bound is 0.5 to 60 Hz; every job would have failed.
  expectPlanRefused("rates.yaml",
                    "parameters:\n  - {flag: frame_rate, range: {from: 0, to: 100, step: 50}}\n",
                    ":4: parameters[0].flag frame_rate, job 0000 {\"frame_rate\":0}: "
                    "--frame-rate 0: expected 0.5 to 60 Hz");
  expectPlanRefused("key.yaml", "parameters:\n  - {flag: until_key, values: [\"0\", \"99\"]}\n",
                    ":4: parameters[0].flag until_key, job 0001 {\"until_key\":\"99\"}: "
                    "--until-key 99: ");
  // A field path the scenario does not have: the sweep's line first, then the scenario's word.
  expectPlanRefused("path.yaml",
                    "parameters:\n  - {set: objects.nonexistent.bogus, values: [1, 2]}\n",
                    ":4: parameters[0].set objects.nonexistent.bogus, job 0000");
}

TEST(CheckedInput, TwoParametersOnOneFieldAreRefusedWithBothLines) {
  // The second would win and the first one's column would lie about every job.
  expectPlanRefused("twice.yaml",
                    "parameters:\n  - {set: objects.violin.position_cm.0, values: [10, 20], "
                    "name: a}\n  - {set: objects.violin.position_cm.0, values: [30], name: b}\n",
                    ":5: parameters[1].set: expected a field no other parameter sets "
                    "(parameters[0], line 4, sets objects.violin.position_cm.0)");
}

TEST(CheckedInput, SeedsHaveOneBoundOnTheCommandLineAsEverywhere) {
  const fs::path out = dir() / "out";
  for (const char* seed : {"-1", "18446744073709551616", "9007199254740993", "1e3", ""}) {
    SCOPED_TRACE(seed);
    expectRefused(avsa({"run", kScenario, "--out", out.string(), "--seed", seed}),
                  std::string("--seed: expected a whole number from 0 to 2^53, got '") + seed +
                      "' (avsa run --help)",
                  out);
  }
  expectRefused(avsa({"audio-sim", kModel, "--out", (dir() / "a.wav").string(), "--seed", "-1"}),
                "--seed: expected a whole number from 0 to 2^53", dir() / "a.wav");
  // 2^53 itself is a seed (as in a scenario file, a sweep and Python).
  expectPlanRefused("seeds.yaml", "seeds: [1, 9007199254740993]\n",
                    ":3: seeds[1]: expected a whole number from 0 to 2^53");
}

TEST(CheckedInput, ARoomMustHoldTheRobotsHead) {
  // The sources inside and the robot (at the world origin, head 1.2 m up) outside: the direction
  // error went from 0.1 to 22.5 degrees without a word.
  const auto f =
      violinScenario("room.yaml", "violin",
                     "audio:\n  room: {world_min_m: [0.5, -3, 0], world_max_m: [4, 3, 3]}\n");
  expectRunRefused(f,
                   ":3: audio.room: the robot's head at t = 0.000 s, world (0.000, 0.000, 1.200) "
                   "m, is not inside the room (its x spans 0.500 to 4.000 m)");
}

TEST(CheckedInput, LongSoundsAreRefusedBeforeTheyAreSynthesised) {
  // An instrument note at 3500 s would have rendered 1.27 GB before the run.
  expectRunRefused(violinScenario("late_note.yaml",
                                  "{instrument: {notes: [{key: 60, start_s: 3500, duration_s: "
                                  "1}]}}"),
                   ":3: objects.violin.sound.instrument.notes[0].start_s: expected");
  // 99,990 characters of speech ran 295 s.
  expectRunRefused(
      violinScenario("long_speech.yaml", "{speech: {text: \"" + std::string(99990, 'a') + "\"}}"),
      ":3: objects.violin.sound.speech.text: expected 1 to 10000 characters");
  // A MIDI file that plays 700 s: found by reading it, before a sample is rendered.
  const auto midi = dir() / "long.mid";
  avsa::test::writeMidiFile(midi, avsa::test::midiOneNote(60, 700.0));
  expectRunRefused(violinScenario("long_midi.yaml", "{instrument: {midi: " + midi.string() + "}}"),
                   ":3: objects.violin.sound.instrument.midi: expected a MIDI file that plays "
                   "at most 600 s");
}

TEST(CheckedInput, SoundFilesAreNamedByTheirScenarioLineAndLibrariesSayNothingRaw) {
  const auto not_midi = write("noise.mid", std::string(1000, '\x5a'));
  expectRunRefused(
      violinScenario("not_midi.yaml", "{instrument: {midi: " + not_midi.string() + "}}"),
      ":3: objects.violin.sound.instrument.midi: the file '" + not_midi.string() +
          "': expected a standard MIDI file: an MThd header");
  // Not a SoundFont: FluidSynth, libinstpatch and GLib printed four lines before avsa's.
  const auto sf = write("bad.sf2", "not a soundfont\n");
  expectRunRefused(
      violinScenario("bad_sf.yaml", "{instrument: {soundfont: " + sf.string() +
                                        ", notes: [{key: 60, start_s: 0, duration_s: 0.3}]}}"),
      ":3: objects.violin.sound: instrument.soundfont '" + sf.string() + "': not a SoundFont");
  // A truncated SoundFont gets past the header check: what FluidSynth and GLib said is folded
  // into the one line.
  std::ifstream real(avsa::sim::kDefaultSoundfont, std::ios::binary);
  std::string head(200000, '\0');
  real.read(head.data(), static_cast<std::streamsize>(head.size()));
  const auto cut = write("cut.sf2", head);
  const auto f = violinScenario("cut_sf.yaml", "{instrument: {soundfont: " + cut.string() +
                                                   ", notes: [{key: 60, start_s: 0, "
                                                   "duration_s: 0.3}]}}");
  const fs::path out = dir() / "out";
  const auto r = avsa({"run", f.string(), "--out", out.string(), "--size", "176x132"});
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.output, testing::MatchesRegex("avsa: error: [^\n]*cut_sf.yaml:3: "
                                              "objects.violin.sound: instrument.soundfont "
                                              "[^\n]*not a SoundFont FluidSynth reads "
                                              "\\(FluidSynth: [^\n]*\\)\n"));
  EXPECT_FALSE(fs::exists(out));
  expectRunRefused(violinScenario("vibrato.yaml", "{preset: violin, vibrato: 5}"),
                   ":3: objects.violin.sound.vibrato: expected a relative depth 0 <= depth < 0.5");
  expectRunRefused(violinScenario("no_wav.yaml", "{wav: missing.wav}"),
                   ":3: objects.violin.sound.wav: expected an existing file");
  expectRunRefused(violinScenario("voice.yaml", "{speech: {text: hello, voice: zz-none}}"),
                   ":3: objects.violin.sound: speech.voice 'zz-none': not an eSpeak NG voice");
  const auto body = write("body.yaml", "model: " + kModel +
                                           "\nobjects:\n  violin: {body: no_such_body, "
                                           "position_cm: [27, -38, 183], sound: violin}\n"
                                           "timeline:\n  - wait: 0.5\n");
  expectRunRefused(body, ":3: objects.violin.sound: body 'no_such_body': ");
}

TEST(CheckedInput, OutputsUnderAFileAndCommandLineErrorsAreOneAvsaLine) {
  const auto file = write("a_file", "keep");
  const auto sweep = write("ok.yaml", "scenarios: " + kScenario + "\n");
  expectRefused(avsa({"sweep", "plan", sweep.string(), "--out", (file / "plan").string()}),
                "--out " + (file / "plan").string() + ": " + file.string() + " is a file",
                file / "plan");
  EXPECT_EQ(fs::file_size(file), 4u);
  expectRefused(avsa({"run"}), "SCENARIO is required (avsa run --help)", dir() / "none");
  expectRefused(avsa({"frobnicate"}), "(avsa --help)", dir() / "none");
  expectRefused(avsa({"run", kScenario, "--out", (dir() / "o").string(), "--frame-rate", "99"}),
                "--frame-rate: ", dir() / "o");
}

}  // namespace
