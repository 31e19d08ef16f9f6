// The scenario language end to end through `avsa run` (docs/scenario-format.md): the truth of
// sounds of every kind, expectations that say what they check (map contents, teacher questions,
// any, margins, not evaluated), processing in the file, triggers, and a scenario run by its bare
// file name from its own folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/temp_dir.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/sim/world.hpp"
#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path& dir() {
  return avsa::test::processTempDir("avsa_language");
}

fs::path scenario(const std::string& name, const std::string& text) {
  const fs::path f = dir() / name;
  std::ofstream(f) << "model: " << AVSA_MODELS_DIR << "/flute_violin.xml\n" << text;
  return f;
}

struct Run {
  avsa::test::CliResult cli;
  nlohmann::json summary;
};

Run run(const fs::path& file, const std::string& flags = "") {
  const fs::path out = dir() / (file.stem().string() + "_out");
  Run r;
  r.cli = avsa::test::runCommand(std::string(AVSA_CLI) + " run " + file.string() + " --out " +
                                 out.string() + " --no-video " + flags);
  std::ifstream in(out / "summary.json");
  if (in) r.summary = nlohmann::json::parse(in);
  return r;
}

const nlohmann::json* check(const nlohmann::json& summary, const std::string& name) {
  for (const auto& c : summary["checks"])
    if (c["name"] == name) return &c;
  return nullptr;
}

// Noise and speech, heard only (the robot is blind and stays at its zero pose): every onset of
// theirs has its rendered truth, at the time the direct sound reaches the head, from the
// geometry's direction.
TEST(ScenarioLanguage, EveryKindOfSoundHasItsRenderedTruthAndItsOnsetsAreScored) {
  const auto file = scenario(
      "truth.yaml",
      "sensors: {image: 160x120}\n"
      "audio: {motor_noise: false}\n"
      "objects:\n"
      "  fan: {body: violin, position_cm: [27, -38, 183], sound: {noise: pink, level_db_spl: 70}}\n"
      "  talker: {body: flute, position_cm: [-123, -39, 183], sound: {speech: {text: \"Hello "
      "robot.\", loop: false}, level_db_spl: 70}}\n"
      "timeline:\n"
      "  - wait: 0.5\n"
      "  - play: {object: fan, for_s: 1.0}\n"
      "  - wait: 2.0\n"
      "  - play: talker\n"
      "  - wait: 2.5\n"
      "  - key: end\n"
      "expect:\n"
      "  audio_error_deg: 10\n");
  const auto r = run(file, "--no-vision");
  ASSERT_EQ(r.cli.status, 0) << r.cli.output;
  // The geometry: the head at the zero pose, each body where the scenario put it.
  avsa::sim::World world(AVSA_MODELS_DIR "/flute_violin.xml");
  const auto& rf = world.reportFrame();
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  const auto expected = [&](const Eigen::Vector3d& cm, double* delay) {
    const Eigen::Vector3d p = rf.toWorldFromCm(cm);
    *delay = (p - head).norm() / 340.0;
    const Eigen::Vector3d u = (p - head).normalized();
    return avsa::robot::radToDeg(std::asin(-u.y()));  // the ear axis: -y at the zero pose
  };
  double fan_delay = 0.0;
  double talker_delay = 0.0;
  const double fan_lateral = expected({27, -38, 183}, &fan_delay);
  const double talker_lateral = expected({-123, -39, 183}, &talker_delay);
  const auto& truth = r.summary["audio"]["truth_onsets"];
  ASSERT_GE(truth.size(), 2u);
  EXPECT_EQ(truth[0]["object"], "fan");
  EXPECT_NEAR(truth[0]["t"].get<double>(), 0.5 + fan_delay, 0.010);
  EXPECT_NEAR(truth[0]["lateral_deg"].get<double>(), fan_lateral, 0.1);
  bool talker = false;
  for (const auto& t : truth) {
    if (t["object"] != "talker") continue;
    talker = true;
    EXPECT_GE(t["t"].get<double>(), 2.5 + talker_delay);  // eSpeak starts after a little silence
    EXPECT_LT(t["t"].get<double>(), 2.5 + talker_delay + 0.2);
    EXPECT_NEAR(t["lateral_deg"].get<double>(), talker_lateral, 0.1);
    break;
  }
  EXPECT_TRUE(talker);
  // Both sounds' onsets were heard and scored against their truth.
  int scored_fan = 0;
  int scored_talker = 0;
  for (const auto& e : r.summary["audio"]["events"]) {
    ASSERT_FALSE(e["truth_onset_t"].is_null()) << e.dump();
    EXPECT_LT(std::abs(e["onset_error_s"].get<double>()), 0.3);
    scored_fan += e["object"] == "fan" ? 1 : 0;
    scored_talker += e["object"] == "talker" ? 1 : 0;
  }
  EXPECT_GE(scored_fan, 1);
  EXPECT_GE(scored_talker, 1);
  const auto* c = check(r.summary, "audio direction error at the sound events");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE((*c)["evaluated"].get<bool>());
}

// The flute/violin scenario with expectations derived from the rules (docs/attention.md): at key
// 0 the map holds the violin, seen with depth, and not the flute (out of view, silent); the
// knowledge covers both objects, so the teacher is never asked; the first focus is the new
// violin against the weak centre, 1.0 against 0.2 exp(-t / 30) + the 0.02 of hysteresis, which
// no min_margin of 0.9 allows; `any` takes whatever the focus is at key 5.
TEST(ScenarioLanguage, ExpectationsSayWhatTheyCheckAndMarginsAreReported) {
  std::ifstream in(AVSA_SCENARIOS_DIR "/flute_violin.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("model: ../models/"), 17, "model: " AVSA_MODELS_DIR "/");
  text.replace(text.find("knowledge: flute_violin"), 23,
               "knowledge: " AVSA_SCENARIOS_DIR "/flute_violin");
  text.replace(text.find("focus_sequence: [violin, violin, violin, flute, flute, violin, flute]"),
               69, "focus_sequence: [violin, violin, violin, flute, flute, any, flute]");
  text +=
      "  map:\n"
      "    - {key: \"0\", present: [violin], absent: [flute], with_depth: [violin]}\n"
      "  teacher_questions: 0\n"
      "  min_margin: 0.9\n";
  const fs::path file = dir() / "expect.yaml";
  std::ofstream(file) << text;
  const auto r = run(file, "--size 320x240");
  ASSERT_EQ(r.cli.status, 2) << r.cli.output;  // min_margin 0.9 fails, the rest holds
  const auto& s = r.summary;
  EXPECT_TRUE((*check(s, "focus sequence"))["passed"].get<bool>());
  EXPECT_TRUE((*check(s, "map at key 0"))["passed"].get<bool>()) << (*check(s, "map at key 0"));
  EXPECT_TRUE((*check(s, "teacher questions"))["passed"].get<bool>());
  const auto* m = check(s, "focus decided by at least 0.900");
  ASSERT_NE(m, nullptr);
  EXPECT_FALSE((*m)["passed"].get<bool>());
  EXPECT_THAT((*m)["detail"].get<std::string>(), HasSubstr("key 0 by 0.780"));
  // The first focus change's values: the new violin (1.0) over the weak centre.
  const auto& first = s["focus_changes"][0];
  const double t = first["t"].get<double>();
  EXPECT_NEAR(first["to_value"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(first["from_value"].get<double>(), 0.2 * std::exp(-t / 30.0), 1e-9);
  EXPECT_NEAR(first["margin"].get<double>(), 1.0 - 0.2 * std::exp(-t / 30.0) - 0.02, 1e-9);
  EXPECT_NEAR(s["keys"][0]["margin"].get<double>(), first["margin"].get<double>(), 1e-12);
}

// A parallel timeline with a move, a timed sound and a trigger gives the same bytes twice.
TEST(ScenarioLanguage, TheSameFileAndSeedGiveTheSameEvents) {
  const auto file =
      scenario("twice.yaml",
               "sensors: {image: 160x120}\n"
               "objects:\n"
               "  violin: {body: violin, position_cm: [27, -38, 183], sound: violin}\n"
               "  flute: {body: flute, position_cm: [-123, -39, 183], sound: flute}\n"
               "timeline:\n"
               "  - parallel:\n"
               "    - - move: {object: violin, path: [{by_cm: [-20, 0, 0]}, {by_cm: [0, 0, 20], "
               "speed_cm_s: 40}]}\n"
               "    - - play: {object: flute, after_s: 0.3, for_s: 0.6}\n"
               "      - wait_until: {onset: any, timeout_s: 2}\n"
               "  - turn: {object: violin, by_deg: [30, 0, 0]}\n"
               "  - key: end\n");
  const auto a = run(file);
  const fs::path first = dir() / "twice_first.jsonl";
  fs::copy_file(dir() / "twice_out" / "events.jsonl", first, fs::copy_options::overwrite_existing);
  const auto b = run(file);
  ASSERT_EQ(a.cli.status, 0) << a.cli.output;
  ASSERT_EQ(b.cli.status, 0) << b.cli.output;
  std::ifstream x(first);
  std::ifstream y(dir() / "twice_out" / "events.jsonl");
  const std::string ex((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  const std::string ey((std::istreambuf_iterator<char>(y)), std::istreambuf_iterator<char>());
  EXPECT_GT(ex.size(), 1000u);
  EXPECT_EQ(ex, ey);
}

// processing: every_frame in the file; a bound with nothing to measure is not evaluated; a
// wait_until that times out fails the run naming its line; a key inside a parallel cannot end a
// run; a scenario beside its own model runs by its bare file name.
TEST(ScenarioLanguage, ProcessingTriggersAndBareFileNames) {
  const std::string objects =
      "objects:\n"
      "  violin: {body: violin, position_cm: [27, -38, 183], sound: violin}\n"
      "  flute: {body: flute, position_cm: [-123, -39, 183], sound: flute}\n";
  const auto quiet = scenario("quiet.yaml",
                              "sensors: {image: 160x120, frame_rate_hz: 10}\n"
                              "processing: every_frame\n" +
                                  objects +
                                  "timeline:\n  - wait: 1.0\n  - key: a\n"
                                  "  - wait_until: {focus: flute, timeout_s: 0.5}\n"
                                  "expect:\n  audio_error_deg: 5\n");
  const auto r = run(quiet, "--no-vision");
  ASSERT_EQ(r.cli.status, 2) << r.cli.output;
  const auto* audio = check(r.summary, "audio direction error at the sound events");
  ASSERT_NE(audio, nullptr);
  EXPECT_FALSE((*audio)["evaluated"].get<bool>());
  EXPECT_TRUE((*audio)["passed"].get<bool>());
  const auto* timeline = check(r.summary, "timeline");
  ASSERT_NE(timeline, nullptr);
  EXPECT_THAT((*timeline)["detail"].get<std::string>(),
              HasSubstr("quiet.yaml:10: timeline[2].wait_until: timed out after 0.5 s"));
  // Every frame was processed (1.5 s at 10 Hz), as --every-frame would.
  const auto seen = run(scenario("frames.yaml",
                                 "sensors: {image: 160x120, frame_rate_hz: 10}\n"
                                 "processing: every_frame\n" +
                                     objects + "timeline:\n  - wait: 1.5\n"));
  ASSERT_EQ(seen.cli.status, 0) << seen.cli.output;
  EXPECT_GE(seen.summary["vision"]["events_total"].get<int>(), 15);
  // --until-key at a key inside a parallel branch: bad input naming the line.
  const auto par = scenario("par.yaml", objects +
                                            "timeline:\n"
                                            "  - parallel: [[{wait: 0.2}, {key: k}], "
                                            "[{wait: 0.3}]]\n");
  const auto bad = run(par, "--until-key k");
  EXPECT_EQ(bad.cli.status, 1);
  EXPECT_THAT(bad.cli.output, HasSubstr("par.yaml:6: the key is inside timeline[0].parallel"));
  // A model beside the scenario, the scenario run by its bare name from its folder, with a shape
  // of its own (the scene is generated from the model's folder).
  const fs::path own = dir() / "own";
  fs::create_directories(own);
  fs::copy(AVSA_MODELS_DIR, own, fs::copy_options::recursive);
  std::ofstream(own / "x.yaml")
      << "model: flute_violin.xml\n"
         "objects:\n  pentagon: {shape: polygon, vertices_cm: [[0, 6], "
         "[6, 2], [4, -5], [-4, -5], [-6, 2]], position_cm: [0, 0, 150]}\n"
         "timeline:\n  - wait: 0.3\n";
  const auto bare = avsa::test::runCommand("cd " + own.string() + " && " + AVSA_CLI +
                                           " run x.yaml --out out --no-video --size 160x120");
  EXPECT_EQ(bare.status, 0) << bare.output;
}

}  // namespace
