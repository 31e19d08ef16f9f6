// The flute/violin scenario of Sect. 8.5 as a regression: the whole closed loop (render ->
// vision, acoustics -> audition -> attention -> gaze -> simulation) through `avsa run`, at the
// scenario's own 640 x 480 and 10 Hz, checked against the ground truth and the paper's focus
// sequence (Table 1, docs/architecture.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include "../support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kPaperFocus = {"violin", "violin", "violin", "flute",
                                              "flute",  "violin", "flute"};

struct Run {
  int status = -1;
  std::string output;
  fs::path dir;
  nlohmann::json summary;
};

Run runScenario(const std::string& name, const std::string& extra) {
  Run r;
  r.dir = avsa::test::processTempDir("avsa_scenario") / name;
  const std::string cmd = std::string(AVSA_CLI) + " run " + AVSA_SCENARIOS_DIR +
                          "/flute_violin.yaml --out " + r.dir.string() + " " + extra + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) r.output += buf.data();
  const int raw = ::pclose(pipe.release());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream f(r.dir / "summary.json");
  if (f) r.summary = nlohmann::json::parse(f);
  return r;
}

std::vector<std::string> focusSequence(const Run& r) {
  return r.summary.at("focus_sequence").get<std::vector<std::string>>();
}

const nlohmann::json* firstLocalisation(const Run& r, const std::string& object,
                                        const std::string& by) {
  for (const auto& e : r.summary.at("first_localisation")) {
    if (e["object"] == object && e["by"] == by) return &e;
  }
  return nullptr;
}

bool inMapAtKey(const Run& r, int key, const std::string& object) {
  for (const auto& o : r.summary.at("keys").at(static_cast<std::size_t>(key)).at("objects")) {
    if (o["name"] == object) return true;
  }
  return false;
}

TEST(FluteViolinScenario, FollowsTable1WithinTheErrorBoundsAndWritesTheReport) {
  const auto r = runScenario("main", "");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(focusSequence(r), ::testing::ElementsAreArray(kPaperFocus));

  // The flute is first localised by audio while outside the field of view, then by vision,
  // more accurately.
  const auto* heard = firstLocalisation(r, "flute", "audio");
  const auto* seen = firstLocalisation(r, "flute", "vision");
  ASSERT_NE(heard, nullptr);
  ASSERT_NE(seen, nullptr);
  EXPECT_FALSE((*heard)["in_field_of_view"].get<bool>());
  EXPECT_LT((*heard)["t"].get<double>(), (*seen)["t"].get<double>());
  EXPECT_LT((*seen)["error_deg"].get<double>(), (*heard)["error_deg"].get<double>());

  // Audio directions within 5 degrees at every onset (three: violin, flute, flute again).
  const auto& audio = r.summary.at("audio");
  EXPECT_GE(audio["events"].size(), 3u);
  for (const auto& e : audio["events"]) EXPECT_LE(e["error_deg"].get<double>(), 5.0) << e.dump();
  // Vision object centres within 5 cm of the ground truth, at every stereo localisation.
  const auto& vision = r.summary.at("vision");
  EXPECT_GE(vision["centre_errors"].size(), 10u);
  EXPECT_LE(vision["max_centre_error_cm"].get<double>(), 5.0);

  // The focus changes to the violin between the keys 4 and 5, and back to the flute at the
  // flute's onset between the keys 5 and 6.
  std::ifstream events(r.dir / "events.jsonl");
  std::string line;
  double t4 = -1;
  double t5 = -1;
  double t6 = -1;
  std::string last_focus;
  bool to_violin = false;
  bool to_flute_by_audio = false;
  while (std::getline(events, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "key") {
      const std::string k = j["key"];
      const double t = j["t"];
      if (k == "4") t4 = t;
      if (k == "5") t5 = t;
      if (k == "6") t6 = t;
    }
    if (j["type"] != "attention" || j["focus"].is_null()) continue;
    const std::string focus = j["focus"]["name"];
    if (focus != last_focus) {
      if (focus == "violin" && t4 > 0 && t5 < 0) to_violin = true;
      if (focus == "flute" && t5 > 0 && t6 < 0 && j["trigger"] == "audio") to_flute_by_audio = true;
    }
    last_focus = focus;
  }
  EXPECT_TRUE(to_violin);
  EXPECT_TRUE(to_flute_by_audio);

  for (const char* f : {"events.jsonl", "table1.md", "table1.csv", "summary.json", "report.html",
                        "spectrogram.png", "directions.png", "map.png", "run.mp4",
                        "audio_directions.csv", "key_t0.png", "key_t6.png"}) {
    EXPECT_TRUE(fs::exists(r.dir / f)) << f;
  }
  EXPECT_GT(fs::file_size(r.dir / "run.mp4"), 10000u);
  // Table 1: one row per object in the map at each of the seven key timestamps.
  std::ifstream csv(r.dir / "table1.csv");
  int rows = -1;  // header
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 3 * 1 + 4 * 2);  // violin alone at t = 0..2, both from t = 3
}

TEST(FluteViolinScenario, WithoutAudioTheFluteIsNeverFoundUpToT3) {
  // The deaf robot, through t = 3 (the flute plays outside the field of view): it never finds
  // the flute and keeps looking at the violin. (After t = 3 the scenario itself brings the
  // flute into view: at t = 4 the violin leads the robot to H = -19 degrees, 15 degrees from the
  // flute, inside the 44-degree field of view.)
  const auto r = runScenario("deaf", "--no-audio --no-video --until-key 3");
  ASSERT_NE(r.summary, nullptr) << r.output;
  EXPECT_EQ(r.summary["audio"]["events_total"], 0);
  ASSERT_EQ(r.summary["keys"].size(), 4u);
  for (int key = 0; key <= 3; ++key) EXPECT_FALSE(inMapAtKey(r, key, "flute")) << key;
  EXPECT_THAT(focusSequence(r), ::testing::ElementsAre("violin", "violin", "violin", "violin"));
  EXPECT_EQ(firstLocalisation(r, "flute", "audio"), nullptr);
  EXPECT_EQ(firstLocalisation(r, "flute", "vision"), nullptr);
  // The same run with audio finds it by t = 3.
  const auto heard = runScenario("hearing", "--no-video --until-key 3");
  ASSERT_NE(heard.summary, nullptr) << heard.output;
  EXPECT_TRUE(inMapAtKey(heard, 3, "flute"));
  EXPECT_EQ(heard.status, 0) << heard.output;  // the expected foci up to t = 3 hold
}

TEST(FluteViolinScenario, NoiseCancellationLowersTheDirectionErrorWhileTheRobotTurns) {
  const auto with = runScenario("nc_on", "--no-video");
  const auto without = runScenario("nc_off", "--no-video --no-cancellation");
  ASSERT_NE(with.summary, nullptr) << with.output;
  ASSERT_NE(without.summary, nullptr) << without.output;
  const auto& a = with.summary["audio"];
  const auto& b = without.summary["audio"];
  std::printf(
      "direction error while moving: %.2f deg over %d frames with cancellation, %.2f deg "
      "over %d frames without\n",
      a["mean_frame_error_moving_deg"].get<double>(), a["frames_moving"].get<int>(),
      b["mean_frame_error_moving_deg"].get<double>(), b["frames_moving"].get<int>());
  EXPECT_GT(a["frames_moving"].get<int>(), 50);
  // Compared on the same frames: those both runs heard while the robot moved (the ones only
  // the cancelling run hears through the noise are the hard ones, and would bias its mean).
  const auto moving = [](const fs::path& csv) {
    std::map<std::string, double> errors;  // "t,object" -> error
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header: t,object,measured_deg,truth_deg,error_deg,robot_moving
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      if (f.size() == 6 && f[5] == "1") errors[f[0] + "," + f[1]] = std::stod(f[4]);
    }
    return errors;
  };
  const auto ea = moving(with.dir / "audio_directions.csv");
  const auto eb = moving(without.dir / "audio_directions.csv");
  double sa = 0.0;
  double sb = 0.0;
  int common = 0;
  for (const auto& [k, e] : eb) {
    if (const auto it = ea.find(k); it != ea.end()) {
      sa += it->second;
      sb += e;
      ++common;
    }
  }
  std::printf("on the %d frames both heard: %.2f deg with cancellation, %.2f without\n", common,
              sa / std::max(common, 1), sb / std::max(common, 1));
  EXPECT_GT(common, 50);
  EXPECT_LT(sa / common, sb / common);
  // More of the sound is heard through the motor noise, too.
  EXPECT_GT(a["frames_moving"].get<int>(), b["frames_moving"].get<int>());
  EXPECT_GT(a["cancellation_db"].get<double>(), 3.0);
}

TEST(FluteViolinScenario, OtherSeedsGiveTheSameFocusSequenceAndTheSameSeedTheSameRun) {
  for (const char* seed : {"2", "3"}) {
    const auto r =
        runScenario(std::string("seed") + seed, std::string("--no-video --seed ") + seed);
    ASSERT_NE(r.summary, nullptr) << r.output;
    EXPECT_THAT(focusSequence(r), ::testing::ElementsAreArray(kPaperFocus)) << seed;
  }
  // Determinism: the same seed twice gives the same event log, byte for byte.
  const auto a = runScenario("again_a", "--no-video --seed 2");
  std::ifstream fa(a.dir / "events.jsonl");
  std::ifstream fb(avsa::test::processTempDir("avsa_scenario") / "seed2" / "events.jsonl");
  const std::string sa((std::istreambuf_iterator<char>(fa)), std::istreambuf_iterator<char>());
  const std::string sb((std::istreambuf_iterator<char>(fb)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(sa.empty());
  EXPECT_TRUE(sa == sb) << "events.jsonl differs between two runs of seed 2";
}

TEST(FluteViolinScenario, AReplayOfTheRecordedSessionMakesTheSameDecisions) {
  const fs::path base = avsa::test::processTempDir("avsa_scenario");
  const fs::path session = base / "session";
  fs::remove_all(session);
  const auto live =
      runScenario("recorded", "--no-video --until-key 3 --record " + session.string());
  ASSERT_EQ(live.status, 0) << live.output;
  const fs::path out = base / "replayed";
  const std::string cmd = std::string(AVSA_CLI) + " run " + AVSA_SCENARIOS_DIR +
                          "/flute_violin.yaml --backend replay --session " + session.string() +
                          " --out " + out.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(out / "summary.json");
  const auto replayed = nlohmann::json::parse(f);
  EXPECT_EQ(replayed["focus_sequence"], live.summary["focus_sequence"]);
  // Every attention round, value for value: the same map and the same focus.
  const auto rounds = [](const fs::path& file) {
    std::vector<nlohmann::json> out;
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      if (j["type"] == "attention") out.push_back(j);
    }
    return out;
  };
  const auto a = rounds(live.dir / "events.jsonl");
  const auto b = rounds(out / "events.jsonl");
  std::printf("replay: %zu attention rounds live, %zu replayed\n", a.size(), b.size());
  EXPECT_GT(a.size(), 10u);
  EXPECT_TRUE(a == b) << a.size() << " live rounds, " << b.size() << " replayed";
}

}  // namespace
