// Hostile input, end to end: every reproducer is a file this test writes; avsa must exit 1 with
// one line naming the file (and the field), never 3 ("internal error") or 0.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../support/child_usage.hpp"
#include "../support/temp_dir.hpp"
#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

const std::string kModel = AVSA_MODELS_DIR "/flute_violin.xml";
const std::string kScenario = AVSA_SCENARIOS_DIR "/flute_violin.yaml";

using Result = avsa::test::CliResult;

Result avsa(const std::string& args) {
  return avsa::test::runCommand(std::string(AVSA_CLI) + " " + args);
}

fs::path dir() {
  return avsa::test::processTempDir("avsa_bad");
}

fs::path write(const std::string& name, const std::string& bytes) {
  const fs::path p = dir() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string okImageBytes();

/// A small clean image (a dark square on white) for the vision commands.
fs::path okImage() {
  const fs::path p = dir() / "ok.png";
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(img, cv::Point(50, 30), cv::Point(110, 90), cv::Scalar(20, 20, 20), cv::FILLED);
  cv::imwrite(p.string(), img);
  return p;
}

std::string okImageBytes() {
  std::ifstream in(okImage(), std::ios::binary);
  return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

std::string le32(std::uint32_t v) {
  return {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
          static_cast<char>((v >> 16) & 0xff), static_cast<char>(v >> 24)};
}
std::string le16(std::uint16_t v) {
  return {static_cast<char>(v & 0xff), static_cast<char>(v >> 8)};
}
/// A RIFF WAVE header for `frames` frames of 4 channels at 48 kHz (`bits` per sample, PCM).
std::string wavHeader(int bits, std::uint32_t frames) {
  const std::uint32_t block = 4 * bits / 8;
  return "RIFF" + le32(36 + frames * block) + "WAVEfmt " + le32(16) + le16(1) + le16(4) +
         le32(48000) + le32(48000 * block) + le16(static_cast<std::uint16_t>(block)) +
         le16(static_cast<std::uint16_t>(bits)) + "data" + le32(frames * block);
}

const std::string kObjects =
    "objects:\n  violin: {body: violin, position_cm: [27, -38, 183], sound: violin}\n";
const std::string kTimeline = "timeline:\n  - wait: 0.1\n";

/// A scenario file with the model line first (line 1), then `body`.
fs::path scenario(const std::string& name, const std::string& body) {
  return write(name, "model: " + kModel + "\n" + body);
}

void expectBadInput(const Result& r, const std::string& message) {
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(message));
  EXPECT_THAT(r.output, testing::Not(HasSubstr("internal error")));
}

void expectBadScenario(const std::string& name, const std::string& body,
                       const std::string& message) {
  const auto f = scenario(name, body);
  SCOPED_TRACE(name);
  expectBadInput(avsa("run " + f.string() + " --out " + (dir() / "out").string()),
                 f.string() + message);
  EXPECT_FALSE(fs::exists(dir() / "out"));
}

TEST(BadInput, ScenarioNonFiniteNumbersNeverReachTheModels) {
  expectBadScenario(
      "nan.yaml", "objects:\n  violin: {body: violin, position_cm: [.nan, -38, 183]}\n" + kTimeline,
      ":3: objects.violin.position_cm[0]: expected a finite number");
  expectBadScenario(
      "inf.yaml", "objects:\n  violin: {body: violin, position_cm: [27, .inf, 183]}\n" + kTimeline,
      ":3: objects.violin.position_cm[1]: expected a finite number");
  expectBadScenario("move_nan.yaml",
                    kObjects + "timeline:\n  - move: {object: violin, by_cm: [.nan, 0, 0]}\n",
                    ":5: timeline[0].move.by_cm[0]: expected a finite number");
  expectBadScenario("move_far.yaml",
                    kObjects + "timeline:\n  - move: {object: violin, to_cm: [1e9, 0, 0]}\n",
                    ":5: timeline[0].move.to_cm[0]: expected at most 2000 cm in magnitude");
  expectBadScenario("sound_hz_inf.yaml",
                    kObjects + "teacher:\n  - {sound_hz: .inf, name: x}\n" + kTimeline,
                    ":5: teacher[0].sound_hz: expected a finite number");
  expectBadScenario(
      "level.yaml",
      "objects:\n  violin: {body: violin, position_cm: [27, -38, 183], sound: {preset: violin, "
      "level_db_spl: 1000}}\n" +
          kTimeline,
      ":3: objects.violin.sound.level_db_spl: expected -20 to 140 dB SPL");
}

TEST(BadInput, ScenarioIntegersBeyondTheirTypesAreRejected) {
  // Found by fuzzing: 5.6e49 converted to the seed's integer type is undefined.
  expectBadScenario("seed_huge.yaml", "seed: 5.6e49\n" + kObjects + kTimeline,
                    ":2: seed: expected a whole number from 0 to 2^53");
  expectBadScenario("corners_huge.yaml",
                    kObjects + "teacher:\n  - {corners: 1e300, name: x}\n" + kTimeline,
                    ":5: teacher[0].corners: expected an integer 3 to 1000");
  expectBadScenario("size_huge.yaml", "sensors: {image: 99999999999x2}\n" + kObjects + kTimeline,
                    ":2: sensors.image: expected WIDTHxHEIGHT");
}

TEST(BadInput, ScenarioTimesThatWouldHangTheLoopAreRejected) {
  expectBadScenario("wait_inf.yaml", kObjects + "timeline:\n  - wait: .inf\n",
                    ":5: timeline[0].wait: expected a finite number");
  expectBadScenario("wait_long.yaml", kObjects + "timeline:\n  - wait: 1e6\n",
                    ":5: timeline[0].wait: expected a positive number at most 600 s");
  std::string many = kObjects + "timeline:\n";
  for (int i = 0; i < 7; ++i) many += "  - wait: 600\n";
  expectBadScenario("waits.yaml", many,
                    ":11: timeline[6]: expected a timeline of at most 3600 s of simulated time");
  expectBadScenario("block.yaml", "sensors: {audio_block_s: 0.0001}\n" + kObjects + kTimeline,
                    ":2: sensors.audio_block_s: expected 0.001 to 0.1 s");
}

TEST(BadInput, ScenarioStructureErrorsAreBadInputNotInternalErrors) {
  expectBadScenario("no_position.yaml", "objects:\n  violin: {body: violin}\n" + kTimeline,
                    ": objects.violin.position_cm: expected a list of three numbers [x, y, z] "
                    "(missing)");
  expectBadScenario("seq_key.yaml", kObjects + "? [a, b]\n: 1\n" + kTimeline,
                    ":4: a key: expected a plain name, not a list or mapping");
  expectBadScenario("dup.yaml", kObjects + kTimeline + "timeline:\n  - wait: 2\n",
                    ":6: timeline: expected each key once in a mapping (also at line 4)");
  expectBadScenario("move_no_object.yaml", kObjects + "timeline:\n  - move: {by_cm: [1, 0, 0]}\n",
                    ": timeline[0].move.object: expected a non-empty string (missing)");
  expectBadScenario("teacher_no_name.yaml",
                    kObjects + "teacher:\n  - {sound_hz: 262}\n" + kTimeline,
                    ": teacher[0].name: expected a non-empty string (missing)");
  // No model line at all.
  const auto f = write("no_model.yaml", kObjects + kTimeline);
  expectBadInput(avsa("run " + f.string() + " --out " + (dir() / "out").string()),
                 f.string() + ": model: expected a non-empty string (missing)");
  // Not text.
  const auto u = write("utf8.yaml", "model: " + kModel + "\nname: \xff\xfe\n" + kObjects);
  expectBadInput(avsa("run " + u.string() + " --out " + (dir() / "out").string()),
                 u.string() + ":2: expected UTF-8 text in the scenario file");
  // A directory.
  fs::create_directories(dir() / "adir.yaml");
  expectBadInput(
      avsa("run " + (dir() / "adir.yaml").string() + " --out " + (dir() / "out").string()),
      "adir.yaml: expected a scenario file, not a directory");
}

TEST(BadInput, KnowledgeAndObjectModelFiles) {
  const auto kb = write("kb.yaml", "sounds:\n  - {name: violin}\n");
  const auto s =
      scenario("with_kb.yaml", "knowledge: " + kb.string() + "\n" + kObjects + kTimeline);
  expectBadInput(avsa("run " + s.string() + " --out " + (dir() / "out").string()),
                 kb.string() + ": sounds[0].f0_hz: expected a number (missing)");
  const auto kb2 =
      write("kb2.yaml", "shapes:\n  - {name: sq, vertices: [[0, 0], [1, 0], [1, 0]], edges: []}\n");
  const auto s2 =
      scenario("with_kb2.yaml", "knowledge: " + kb2.string() + "\n" + kObjects + kTimeline);
  expectBadInput(
      avsa("run " + s2.string() + " --out " + (dir() / "out").string()),
      kb2.string() + ":2: shapes[0].vertices: expected distinct points (this one repeats)");
  const auto kb3 = write("kb3.yaml", "shapes:\n  - {vertices: [[0, 0], [1, 0]]}\n");
  const auto s3 =
      scenario("with_kb3.yaml", "knowledge: " + kb3.string() + "\n" + kObjects + kTimeline);
  expectBadInput(avsa("run " + s3.string() + " --out " + (dir() / "out").string()),
                 kb3.string() + ": shapes[0].name: expected a non-empty string (missing)");
  // Object models for avsa vision --models.
  fs::create_directories(dir() / "models");
  std::ofstream(dir() / "models" / "m.yaml")
      << "name: m\nvertices: [[0, 0], [.nan, 1], [1, 1]]\nedges: [[0, 1], [1, 2]]\n";
  const auto img = okImage();
  expectBadInput(avsa("vision " + img.string() + " --models " + (dir() / "models").string()),
                 "m.yaml:2: vertices: expected a finite number");
  std::ofstream(dir() / "models" / "m.yaml") << "vertices: [[0, 0], [1, 1]]\nedges: [[0, 1]]\n";
  expectBadInput(avsa("vision " + img.string() + " --models " + (dir() / "models").string()),
                 "m.yaml: name: expected a non-empty string (missing)");
}

TEST(BadInput, ImagesAreBoundedByTheirHeaderBeforeDecoding) {
  // A PNG whose header declares 30000 x 30000 pixels (a few bytes; decoding would take 2.7 GB).
  std::string png = okImageBytes();
  for (int i = 0; i < 4; ++i) png[16 + i] = "\x00\x00\x75\x30"[i];
  for (int i = 0; i < 4; ++i) png[20 + i] = "\x00\x00\x75\x30"[i];
  const auto big = write("big.png", png);
  expectBadInput(avsa("vision " + big.string()),
                 big.string() + ": the header declares 30000 x 30000 pixels");
  const auto junk = write("junk.png", "not an image at all");
  expectBadInput(avsa("vision " + junk.string()),
                 junk.string() + ": cannot read the image: expected a PNG, JPEG");
  const auto cut = write("cut.png", okImageBytes().substr(0, 60));
  expectBadInput(avsa("vision " + cut.string()), cut.string() + ": cannot decode the image");
  expectBadInput(avsa("vision " + dir().string()), ": cannot read the image");
  expectBadInput(avsa("shape learn " + okImage().string() + " --name ''"),
                 "--name '': expected a non-empty object name");
}

TEST(BadInput, WavFilesThatAreNotRecordings) {
  const auto eight = write("eight.wav", wavHeader(8, 480) + std::string(480 * 4, '\x80'));
  expectBadInput(avsa("audio " + eight.string()), eight.string() + ": 8-bit samples");
  const auto empty = write("empty.wav", wavHeader(16, 0));
  expectBadInput(avsa("audio " + empty.string()), empty.string() + ": no samples");
  // 32-bit float with a NaN, an infinity and 1e38 among ordinary samples.
  std::string f = "RIFF" + le32(36 + 4800 * 16) + "WAVEfmt " + le32(16) + le16(3) + le16(4) +
                  le32(48000) + le32(48000 * 16) + le16(16) + le16(32) + "data" + le32(4800 * 16);
  std::vector<float> samples(4800 * 4, 0.01f);
  samples[4 * 2400 + 1] = std::numeric_limits<float>::quiet_NaN();
  samples[4 * 2500] = std::numeric_limits<float>::infinity();
  samples[4 * 2600 + 3] = 1e38f;
  f.append(reinterpret_cast<const char*>(samples.data()), samples.size() * sizeof(float));
  const auto nan = write("nan.wav", f);
  expectBadInput(avsa("audio " + nan.string()),
                 nan.string() +
                     ": 3 samples are NaN, infinite or beyond 1000 x full scale (the "
                     "first at 0.0500 s, channel 1)");
  // A directory as the motor log (the WAV itself is fine).
  std::string ok = wavHeader(16, 4800) + std::string(4800 * 8, '\0');
  const auto good = write("silence.wav", ok);
  expectBadInput(avsa("audio " + good.string() + " --motor-log " + dir().string()),
                 ": expected a motor log (JSON lines), not a directory");
  // Cut off after half its samples: libsndfile read the half as the whole recording.
  const auto cut = write("cut.wav", wavHeader(16, 4800) + std::string(2400 * 8, '\0'));
  expectBadInput(
      avsa("audio " + cut.string()),
      cut.string() + ": truncated: the data chunk declares 4800 frames, the file holds 2400");
}

TEST(BadInput, ADeadMicrophoneIsReportedNotSilence) {
  // Four channels of 48 kHz 16-bit: a 440 Hz tone everywhere except channel 0, which is all 0.
  std::string pcm;
  for (int i = 0; i < 48000; ++i) {
    const auto v = static_cast<std::int16_t>(8000 * std::sin(2 * M_PI * 440 * i / 48000.0));
    for (int c = 0; c < 4; ++c) pcm += le16(c == 0 ? 0 : static_cast<std::uint16_t>(v));
  }
  const auto dead = write("dead.wav", wavHeader(16, 48000) + pcm);
  const auto json = dir() / "dead.json";
  const auto r = avsa("audio " + dead.string() + " --json " + json.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("channel 0 (external left) is constant (0.000000) over the "
                                  "whole recording: a dead microphone?"));
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_THAT(j["warnings"][0].get<std::string>(), HasSubstr("channel 0 (external left)"));
}

TEST(BadInput, AudioSimJointsAtZeroMovesAtOnceAndBadTimesAreRefused) {
  // --joints-at 0 never moved the robot (the command waited for a time before 0).
  const auto wav = dir() / "joints0.wav";
  const auto r = avsa("audio-sim " + kModel + " --joint body_yaw=30 --joints-at 0 --seconds 0.3 " +
                      "--out " + wav.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream log(dir() / "joints0.motors.jsonl");
  std::string line;
  bool moving_early = false;
  while (std::getline(log, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["t"].get<double>() <= 0.05 && j["moving"].get<bool>()) moving_early = true;
  }
  EXPECT_TRUE(moving_early);
  expectBadInput(avsa("audio-sim " + kModel + " --joint body_yaw=30 --joints-at -1 --out " +
                      (dir() / "x.wav").string()),
                 "--joints-at -1.000000: expected a time from 0 to less than --seconds");
  expectBadInput(avsa("audio-sim " + kModel + " --joint body_yaw=30 --joints-at 5 --seconds 1 " +
                      "--out " + (dir() / "x.wav").string()),
                 "--joints-at 5.000000: expected a time from 0 to less than --seconds (1.000000)");
  EXPECT_FALSE(fs::exists(dir() / "x.wav"));
}

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A WAV file's samples: its bytes from the data chunk on. The header before it holds
/// libsndfile's PEAK chunk, whose time stamp is the second the file was written (two runs a
/// second apart differed there, under load).
std::string wavSamples(const fs::path& p) {
  const std::string bytes = fileBytes(p);
  const auto at = bytes.find("data");
  EXPECT_NE(at, std::string::npos) << p;
  return at == std::string::npos ? std::string() : bytes.substr(at);
}

// `audio-sim --room-file`: a scenario's audio.room at the top level reaches the per-surface
// bands, the corners and the air from the command line. Walls that absorb everything, no air
// and no tail are the free field, sample for sample; the sidecar carries what the file gave;
// bad files and conflicting flags exit 1 naming the file, its line and the field, and write
// nothing.
TEST(BadInput, AudioSimRoomFileGivesEverySurfaceAndTheAirAndBadOnesAreRefused) {
  const std::string source = " --source violin:violin@70 --seconds 0.3 --out ";
  ASSERT_EQ(avsa("audio-sim " + kModel + source + (dir() / "free.wav").string()).status, 0);
  const auto anechoic = write("anechoic.yaml",
                              "world_min_m: [-3, -3, 0]\nworld_max_m: [3, 3, 3]\nmax_order: 4\n"
                              "absorption: 1\nair: false\nlate_tail: false\n");
  const auto r = avsa("audio-sim " + kModel + " --room-file " + anechoic.string() + source +
                      (dir() / "anechoic.wav").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string free_samples = wavSamples(dir() / "free.wav");
  EXPECT_GT(free_samples.size(), 0.3 * 48000 * 4 * 4);  // 0.3 s, 4 float channels
  EXPECT_EQ(wavSamples(dir() / "anechoic.wav"), free_samples);

  const auto hard =
      write("hard.yaml",
            "world_min_m: [-2.5, -2.0, 0.0]\nworld_max_m: [2.0, 2.2, 2.5]\nmax_order: 3\n"
            "late_tail: false\nabsorption:\n  walls: [0.02, 0.02, 0.03, 0.03, 0.04, 0.05, 0.05]\n"
            "  floor: [0.02, 0.03, 0.05, 0.1, 0.2, 0.3, 0.35]\n  ceiling: 0.6\n"
            "air: {temperature_c: 25, humidity_percent: 30}\n");
  ASSERT_EQ(avsa("audio-sim " + kModel + " --room-file " + hard.string() + source +
                 (dir() / "hard.wav").string())
                .status,
            0);
  std::ifstream sidecar(dir() / "hard.json");
  const auto room = nlohmann::json::parse(sidecar)["room"];
  EXPECT_EQ(room["max_order"], 3);
  EXPECT_EQ(room["late_tail"], false);
  EXPECT_EQ(room["world_max_m"], nlohmann::json({2.0, 2.2, 2.5}));
  EXPECT_EQ(room["absorption"][1][6], 0.05);  // x_max, 8 kHz: from `walls`
  EXPECT_EQ(room["absorption"][4][3], 0.1);   // the floor at 1 kHz
  EXPECT_EQ(room["absorption"][5][0], 0.6);   // the ceiling, one value for every band
  EXPECT_EQ(room["air"]["temperature_c"], 25.0);
  EXPECT_EQ(room["air"]["humidity_percent"], 30.0);
  EXPECT_NE(wavSamples(dir() / "hard.wav"), free_samples);

  const auto out = (dir() / "refused.wav").string();
  expectBadInput(
      avsa("audio-sim " + kModel + " --room-file " +
           write("band.yaml", "max_order: 3\nabsorption:\n  walls: 0.2\n  floor: [0.1, 2]\n")
               .string() +
           source + out),
      "band.yaml:4: room.absorption.floor: expected an energy absorption 0..1");
  expectBadInput(
      avsa("audio-sim " + kModel + " --room-file " +
           write("small.yaml", "world_min_m: [-2.5, -2, 0]\nworld_max_m: [0, 2, 2.5]\n").string() +
           source + out),
      "small.yaml:1: room: the robot's head at t = 0.000 s");
  expectBadInput(avsa("audio-sim " + kModel + " --room-file " +
                      write("key.yaml", "max_order: 3\nwalls: 0.2\n").string() + source + out),
                 "key.yaml:2: room");
  expectBadInput(
      avsa("audio-sim " + kModel + " --room-file " + hard.string() + " --air" + source + out),
      "expected no --room, --late-tail or --air beside it");
  expectBadInput(
      avsa("audio-sim " + kModel + " --room-file " + (dir() / "none.yaml").string() + source + out),
      "none.yaml: cannot read the room file");
  EXPECT_FALSE(fs::exists(out));
}

// Speech and MIDI sources in audio-sim: a text may hold '/' and '@', so a suffix after them is
// a time range or a level only where it reads as one; elsewhere a malformed one is refused.
TEST(BadInput, AudioSimSpeechTakesItsRangeAndLevelAndMalformedOnesAreRefused) {
  const auto wav = dir() / "say.wav";
  const auto r =
      avsa("audio-sim " + kModel + " --source 'violin:say=Yes/no, at 5@home.@65/0.2-0.9'" +
           " --seconds 1 --out " + wav.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir() / "say.json");
  const auto j = nlohmann::json::parse(in);
  const auto& src = j["sources"][0];
  EXPECT_DOUBLE_EQ(src["start_s"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(src["stop_s"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(src["level_db_spl_at_1m"].get<double>(), 65.0);
  expectBadInput(avsa("audio-sim " + kModel + " --source violin:violin/3-1 --out " +
                      (dir() / "x.wav").string()),
                 "START-STOP must be two times in seconds, START <= STOP");
  expectBadInput(avsa("audio-sim " + kModel + " --source violin:violin@loud --out " +
                      (dir() / "x.wav").string()),
                 "@DB_SPL must be a number");
  expectBadInput(avsa("audio-sim " + kModel + " --source violin:midi=/no/such.mid --out " +
                      (dir() / "x.wav").string()),
                 "instrument.midi '/no/such.mid': no such file");
  EXPECT_FALSE(fs::exists(dir() / "x.wav"));
}

TEST(BadInput, OutputsAreAllOrNone) {
  // render: the PNG is not replaced when --info cannot be written.
  const auto png = write("render.png", "previous");
  const auto r = avsa("render " + kModel + " --stereo --size 64x48 --out " + png.string() +
                      " --info " + (dir() / "no" / "such" / "dir.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  std::ifstream in(png);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "previous");
  // run --out naming a file: an error, and the file stays.
  const auto file = write("a_file", "keep me");
  expectBadInput(avsa("run " + kScenario + " --out " + file.string() + " --until-key 0"),
                 "a_file: exists and is not a directory");
  EXPECT_EQ(fs::file_size(file), 7u);
  // audio: --json is not replaced when --plots cannot be written.
  const auto wav = write("quiet.wav", wavHeader(16, 4800) + std::string(4800 * 8, '\0'));
  const auto json = write("sounds.json", "previous");
  const auto r2 = avsa("audio " + wav.string() + " --json " + json.string() + " --plots " +
                       (file / "plots").string());  // a folder inside a file: cannot be made
  EXPECT_EQ(r2.status, 1) << r2.output;
  EXPECT_EQ(fs::file_size(json), 8u);
  // A run that fails after it started (the WAV's content is read when the sources are built)
  // leaves no recorded session (and no run directory).
  (void)write("not_a_wav.wav", "not a wav file");
  const auto s = scenario("unreadable_wav.yaml",
                          "objects:\n  violin: {body: violin, position_cm: [27, -38, 183], sound: "
                          "{wav: not_a_wav.wav}}\n" +
                              kTimeline);
  const auto r3 = avsa("run " + s.string() + " --out " + (dir() / "failed_run").string() +
                       " --record " + (dir() / "failed_session").string());
  EXPECT_EQ(r3.status, 1) << r3.output;
  EXPECT_FALSE(fs::exists(dir() / "failed_session"));
  EXPECT_FALSE(fs::exists(dir() / "failed_run"));
  for (const auto& e : fs::directory_iterator(dir()))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
}

TEST(BoundedResources, ALongRunKeepsItsSpectrogramBoundedAndWritesItsReport) {
  // 60 s more than the scenario: more spectrogram frames than are kept (48 s), so columns merge.
  const fs::path out = dir() / "long";
  const auto r = avsa("run " + kScenario + " --out " + out.string() +
                      " --size 160x120 --no-video --set 'timeline.28={wait: 60}'");
  EXPECT_TRUE(r.status == 0 || r.status == 2) << r.output;
  EXPECT_THAT(r.output, testing::Not(HasSubstr("internal error")));
  std::ifstream in(out / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_GT(summary["sim_time_s"].get<double>(), 65.0);  // 60 s plus the scenario's own
  const cv::Mat spec = cv::imread((out / "spectrogram.png").string());
  ASSERT_FALSE(spec.empty());
  EXPECT_EQ(spec.cols, 1200);
}

/// Peak resident memory (KB) of `avsa ARGS...`, which must exit 0 (or 2, an expectation that
/// failed, when `expectations_may_fail`).
long peakRssKb(const std::vector<std::string>& args, bool expectations_may_fail = false) {
  const auto u = avsa::test::runChild(AVSA_CLI, args);
  const int status = u.status;
  EXPECT_TRUE(WIFEXITED(status) &&
              (WEXITSTATUS(status) == 0 || (expectations_may_fail && WEXITSTATUS(status) == 2)))
      << WEXITSTATUS(status);
  return u.peak_rss_kb;
}

TEST(BoundedResources, AudioAnalysisMemoryDoesNotGrowWithTheRecording) {
  // 10 s and 100 s of a 440 Hz tone (16-bit, four channels). Reading the whole file, the peak
  // grew by 1.4 MB per second of recording (126 MB more for the longer one); streamed, it is
  // flat: the difference must stay under 30 MB.
  const auto tone = [](const std::string& name, int seconds) {
    const std::uint32_t frames = 48000u * static_cast<std::uint32_t>(seconds);
    const fs::path p = dir() / name;
    std::ofstream out(p, std::ios::binary);
    out << wavHeader(16, frames);
    std::string block;
    for (std::uint32_t i = 0; i < frames; ++i) {
      const auto v = static_cast<std::uint16_t>(
          static_cast<std::int16_t>(3000 * std::sin(2 * M_PI * 440 * (i % 48000) / 48000.0)));
      for (int c = 0; c < 4; ++c) block += le16(v);
      if (block.size() >= (1u << 20)) {
        out << block;
        block.clear();
      }
    }
    out << block;
    return p;
  };
  const long short_kb = peakRssKb({"audio", tone("tone10.wav", 10).string()});
  const long long_kb = peakRssKb({"audio", tone("tone100.wav", 100).string()});
  std::printf("peak RSS: 10 s %ld KB, 100 s %ld KB\n", short_kb, long_kb);
  EXPECT_LT(long_kb - short_kb, 30 * 1024);
  fs::remove(dir() / "tone10.wav");
  fs::remove(dir() / "tone100.wav");
}

TEST(BoundedResources, AudioSimMemoryDoesNotGrowWithTheRecording) {
  // audio-sim streams its WAV: 100 s needs no more memory than 10 s. Rendered whole, the 90 s
  // more would hold 66 MB of samples (4 channels of 48 kHz float32).
  const auto sim = [](const std::string& seconds) {
    return peakRssKb({"audio-sim", kModel, "--source", "violin:violin@70", "--seconds", seconds,
                      "--out", (dir() / ("sim" + seconds + ".wav")).string()});
  };
  const long short_kb = sim("10");
  const long long_kb = sim("100");
  std::printf("audio-sim peak RSS: 10 s %ld KB, 100 s %ld KB\n", short_kb, long_kb);
  EXPECT_LT(long_kb - short_kb, 20 * 1024);
}

TEST(BoundedResources, ADeafRunsMemoryDoesNotGrowWithSimulatedTime) {
  // avsa run --no-audio grew by 0.46 MB per simulated second (issue 17): over 50 s more of a
  // waiting robot that would be 23 MB.
  const auto run = [](const std::string& wait) {
    return peakRssKb(
        {"run", kScenario, "--out", (dir() / ("deaf" + wait)).string(), "--size", "160x120",
         "--no-video", "--no-audio", "--set", "timeline.28={wait: " + wait + "}"},
        true);  // deaf, the robot misses the sounds' foci
  };
  const long short_kb = run("10");
  const long long_kb = run("60");
  std::printf("run --no-audio peak RSS: 10 s more %ld KB, 60 s more %ld KB\n", short_kb, long_kb);
  EXPECT_LT(long_kb - short_kb, 8 * 1024);
}

TEST(BadInput, ReplaySessions) {
  const fs::path session = dir() / "session";
  const auto rec =
      avsa("run " + kScenario + " --out " + (dir() / "rec_run").string() + " --record " +
           session.string() + " --until-key 0 --size 160x120 --no-video");
  ASSERT_TRUE(rec.status == 0 || rec.status == 2) << rec.output;
  ASSERT_TRUE(fs::exists(session / "session.json"));
  const auto replay = [&](const fs::path& s) {
    return avsa("run " + kScenario + " --backend replay --session " + s.string() + " --out " +
                (dir() / "replay_out").string());
  };
  const auto variant = [&](const std::string& name, const std::string& file,
                           const std::string& content) {
    const fs::path copy = dir() / name;
    fs::remove_all(copy);
    fs::copy(session, copy, fs::copy_options::recursive);
    std::ofstream(copy / file, std::ios::binary) << content;
    return copy;
  };
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"keys_garbage", "garbage\n"},
           {"keys_truncated", "{\"key\": \"0\", \"t\""},
           {"keys_typed", "{\"key\": 0, \"t\": \"x\"}\n"}}) {
    SCOPED_TRACE(name);
    expectBadInput(replay(variant(name, "keys.jsonl", text)),
                   "keys.jsonl:1: expected {\"key\": LABEL, \"t\": SECONDS} on each line");
  }
  {  // Blank lines between the keys are allowed.
    std::ifstream kin(session / "keys.jsonl");
    const std::string keys((std::istreambuf_iterator<char>(kin)), std::istreambuf_iterator<char>());
    const auto r = replay(variant("blank_keys", "keys.jsonl", "\n" + keys + "\n\n"));
    EXPECT_EQ(r.status, 0) << r.output;
  }
  expectBadInput(replay(variant("session_array", "session.json", "[1, 2]")),
                 "session.json: expected a JSON object");
  expectBadInput(replay(variant("session_typed", "session.json",
                                "{\"format\": \"one\", \"report_origin_world_m\": [0, 0, 1]}")),
                 "session.json: ");
  std::ifstream sj(session / "session.json");
  std::string header((std::istreambuf_iterator<char>(sj)), std::istreambuf_iterator<char>());
  const auto first = header.find("\"audio_first_sample\"");
  ASSERT_NE(first, std::string::npos);
  const auto colon = header.find(':', first);
  const auto end = header.find_first_of(",}\n", colon);
  const std::string huge = header.substr(0, colon + 1) + " -1e308" + header.substr(end);
  expectBadInput(replay(variant("first_sample", "session.json", huge)),
                 "audio_first_sample: expected a whole number of samples, 0 to 2^40");
  expectBadInput(
      replay(variant("block", "audio_blocks.jsonl",
                     "{\"t\": 0, \"first_sample\": 0, \"frames\": 9223372036854775807}\n")),
      "block 0: frames: expected a whole number of samples, 0 to 2^40");
}

}  // namespace
