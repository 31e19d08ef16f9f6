// Sweeps: plan expansion (grid, zip, ranges, seeded draws), the local executor with a killed
// job and a resume, results.csv, and report.html as headless Chromium renders it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/sweep.hpp"
#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using avsa::experiment::sweep::Layout;
using avsa::experiment::sweep::Sweep;
using testing::HasSubstr;

const std::string kScenario = AVSA_SCENARIOS_DIR "/flute_violin.yaml";

fs::path tempDir(const std::string& name) {
  return avsa::test::processTempDir("avsa_sweep_" + name);
}

fs::path writeFile(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

using Result = avsa::test::CliResult;

Result run(const std::string& cmd) {
  return avsa::test::runCommand(cmd);
}

Result avsa(const std::string& args) {
  return run(std::string(AVSA_CLI) + " " + args);
}

std::vector<nlohmann::json> planLines(const fs::path& dir) {
  std::vector<nlohmann::json> v;
  std::ifstream in(dir / "plan.jsonl");
  for (std::string l; std::getline(in, l);) v.push_back(nlohmann::json::parse(l));
  return v;
}

std::string errorOf(const fs::path& file) {
  try {
    (void)Sweep::load(file).plan();
  } catch (const avsa::Error& e) {
    return e.what();
  }
  return "";
}

TEST(SweepPlan, AGridCrossesEveryValueWithEverySeedTheLastParameterFastest) {
  const auto d = tempDir("grid");
  const auto f = writeFile(
      d / "s.yaml", "scenarios: [" + kScenario +
                        "]\nseeds: [1, 2]\nparameters:\n"
                        "  - {set: objects.flute.position_cm.0, values: [-130, -123, -110]}\n"
                        "  - {flag: every_frame, values: [false, true]}\n");
  const auto jobs = Sweep::load(f).plan();
  ASSERT_EQ(jobs.size(), 3u * 2u * 2u);
  EXPECT_EQ(jobs[0].id, "0000");
  EXPECT_EQ(jobs[11].id, "0011");
  // Job 5 = (x index 1, every_frame index 0, seed index 1).
  EXPECT_EQ(jobs[5].set, std::vector<std::string>{"objects.flute.position_cm.0=-123"});
  EXPECT_EQ(jobs[5].flags["every_frame"], false);
  EXPECT_EQ(*jobs[5].seed, 2u);
  EXPECT_EQ(jobs[3].flags["every_frame"], true);
  EXPECT_EQ(jobs[3].params["objects.flute.position_cm.0"], -130);
  // Every combination once.
  std::set<std::string> combos;
  for (const auto& j : jobs) combos.insert(j.params.dump());
  EXPECT_EQ(combos.size(), jobs.size());
  // The plan file keeps every job as it is, the columns in the sweep's order.
  const Layout layout{d / "out"};
  avsa::experiment::sweep::writePlan(layout, jobs);
  const auto back = avsa::experiment::sweep::readPlan(layout);
  ASSERT_EQ(back.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i)
    EXPECT_EQ(back[i].toJson().dump(), jobs[i].toJson().dump());
  EXPECT_EQ(back[5].params.begin().key(), "objects.flute.position_cm.0");
  // The runs' arguments.
  const auto args = jobs[3].runArguments("/x/jobs/0003");
  EXPECT_THAT(args, testing::ElementsAre("run", kScenario, "--out", "/x/jobs/0003", "--seed", "2",
                                         "--set", "objects.flute.position_cm.0=-130", "--no-video",
                                         "--every-frame"));
}

TEST(SweepPlan, ZipPairsTheIthValuesAndRangesAreExact) {
  const auto d = tempDir("zip");
  const auto f = writeFile(
      d / "s.yaml", "scenarios: " + kScenario +
                        "\ncombine: zip\nflags: {size: 320x240, frame_rate: 15}\nparameters:\n"
                        "  - {set: audio.self_noise_dbfs, range: {from: -70, to: -60, step: 2.5}}\n"
                        "  - {set: objects.violin.position_cm, name: violin_at,\n"
                        "     values: [[1, -38, 183], [2, -38, 183], [3, -38, 183], [4, -38, 183], "
                        "[5, -38, 183]]}\n");
  const auto jobs = Sweep::load(f).plan();
  ASSERT_EQ(jobs.size(), 5u);
  EXPECT_EQ(jobs[1].set[0], "audio.self_noise_dbfs=-67.5");
  EXPECT_EQ(jobs[1].set[1], "objects.violin.position_cm=[2,-38,183]");
  EXPECT_EQ(jobs[4].set[0], "audio.self_noise_dbfs=-60");
  EXPECT_EQ(jobs[4].params["violin_at"], nlohmann::ordered_json::parse("[5,-38,183]"));
  EXPECT_FALSE(jobs[0].seed.has_value());
  EXPECT_EQ(jobs[0].flags["size"], "320x240");
  // Lists of unequal length cannot be zipped.
  const auto g =
      writeFile(d / "bad.yaml", "scenarios: " + kScenario +
                                    "\ncombine: zip\nparameters:\n"
                                    "  - {set: audio.self_noise_dbfs, values: [-70, -60]}\n"
                                    "  - {set: audio.room_order, values: [0, 1, 2]}\n");
  EXPECT_THAT(errorOf(g), HasSubstr("parameters: expected lists of one length to zip"));
}

TEST(SweepPlan, SeededDrawsGiveTheSamePlanTwiceAndStayInTheirBounds) {
  const auto d = tempDir("random");
  const auto text = [&](int seed) {
    return "scenarios: " + kScenario + "\nseeds: {from: 3, to: 4}\nparameters:\n" +
           "  - {set: objects.violin.sound.level_db_spl, random: {uniform: [60, 80], count: 50, "
           "seed: " +
           std::to_string(seed) + "}}\n" +
           "  - {set: audio.room_order, random: {integer: [0, 3], count: 4, seed: 9}}\n";
  };
  const auto a = Sweep::load(writeFile(d / "a.yaml", text(7))).plan();
  const auto b = Sweep::load(writeFile(d / "b.yaml", text(7))).plan();
  const auto c = Sweep::load(writeFile(d / "c.yaml", text(8))).plan();
  ASSERT_EQ(a.size(), 50u * 4u * 2u);
  int differ = 0;
  double lo = 1e9;
  double hi = -1e9;
  std::set<long long> orders;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].toJson().dump(), b[i].toJson().dump());
    differ += a[i].params.dump() != c[i].params.dump() ? 1 : 0;
    const double level = a[i].params["objects.violin.sound.level_db_spl"].get<double>();
    lo = std::min(lo, level);
    hi = std::max(hi, level);
    orders.insert(a[i].params["audio.room_order"].get<long long>());
  }
  EXPECT_GT(differ, 300);  // another seed, other draws
  EXPECT_GE(lo, 60.0);
  EXPECT_LT(hi, 80.0);
  EXPECT_GT(hi - lo, 15.0);  // 50 uniform draws span most of 20 dB
  for (const auto o : orders) EXPECT_TRUE(o >= 0 && o <= 3) << o;
  EXPECT_EQ(a.front().params["seed"], 3);
}

TEST(SweepPlan, BadSweepFilesNameTheFileLineAndField) {
  const auto d = tempDir("bad");
  const auto err = [&](const std::string& body) {
    return errorOf(writeFile(d / "s.yaml", "scenarios: " + kScenario + "\n" + body));
  };
  EXPECT_THAT(err("parameters:\n  - {set: audio.room_order, values: []}\n"),
              HasSubstr("s.yaml:3: parameters[0].values: expected a non-empty list"));
  EXPECT_THAT(err("parameters:\n  - {flag: colour, values: [1]}\n"),
              HasSubstr("parameters[0].flag: expected a flag of avsa run"));
  EXPECT_THAT(err("parameters:\n  - {flag: every_frame, values: [1.5]}\n"),
              HasSubstr("parameters[0].values[0]: expected true or false"));
  EXPECT_THAT(err("flags: {size: big}\n"),
              HasSubstr("s.yaml:2: flags.size: expected WIDTHxHEIGHT"));
  EXPECT_THAT(err("combine: star\n"), HasSubstr("s.yaml:2: combine: expected grid or zip"));
  EXPECT_THAT(err("parameters:\n  - {set: audio.room_order, range: {from: 3, to: 1}}\n"),
              HasSubstr("parameters[0].range.to: expected at least from"));
  EXPECT_THAT(err("seedz: [1]\n"),
              HasSubstr("s.yaml:2: sweep.seedz: expected one of the known keys"));
  EXPECT_THAT(errorOf(writeFile(d / "t.yaml", "scenarios: [nowhere.yaml]\n")),
              HasSubstr("scenarios[0]: expected an existing scenario file"));
  // A value the scenario rejects fails the plan, naming the job, its --set and the field.
  const auto e = err("parameters:\n  - {set: audio.room_order, values: [2, 9]}\n");
  EXPECT_THAT(e, HasSubstr("job 0001"));
  EXPECT_THAT(e,
              HasSubstr("--set audio.room_order=9: audio.room_order: expected an integer 0 to 6"));
}

TEST(SweepCli, PlanWritesTheJobListAndNothingElseAndRefusesAnotherPlanInTheSameDirectory) {
  const auto d = tempDir("cli");
  const auto f = writeFile(d / "s.yaml", "scenarios: " + kScenario +
                                             "\nseeds: [1, 2, 3]\nparameters:\n"
                                             "  - {set: timeline.3.wait, values: [1.5, 2]}\n");
  const auto r = avsa("sweep plan " + f.string() + " --out " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(d / "out"))
    files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"plan.jsonl", "sweep.json"}));
  std::ifstream meta_in(d / "out" / "sweep.json");
  const auto meta = nlohmann::json::parse(meta_in);
  EXPECT_EQ(meta["name"], "s");  // the file's name: the sweep has no name of its own
  EXPECT_EQ(meta["jobs"], 6);
  const auto lines = planLines(d / "out");
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[4]["set"][0], "timeline.3.wait=2");
  EXPECT_EQ(lines[4]["seed"], 2);
  EXPECT_EQ(lines[4]["id"], "0004");
  // The same sweep again: the same plan; another one: refused.
  EXPECT_EQ(avsa("sweep plan " + f.string() + " --out " + (d / "out").string()).status, 0);
  const auto g = writeFile(d / "g.yaml", "scenarios: " + kScenario + "\nseeds: [4]\n");
  const auto r2 = avsa("sweep plan " + g.string() + " --out " + (d / "out").string());
  EXPECT_EQ(r2.status, 1);
  EXPECT_THAT(r2.output, HasSubstr("plan.jsonl: holds another plan"));
  EXPECT_EQ(planLines(d / "out").size(), 6u);
  const auto r3 = avsa("sweep status " + (d / "out").string());
  EXPECT_EQ(r3.status, 0) << r3.output;
  EXPECT_THAT(
      r3.output,
      HasSubstr("6 jobs: 0 done (0 passed, 0 failed a check), 0 failed, 0 running, 6 pending"));
  EXPECT_EQ(avsa("sweep status " + (d / "nothing").string()).status, 1);
}

TEST(SweepCli, RunSetErrorsExitOneNamingTheFileAndField) {
  const auto d = tempDir("set");
  const auto r = avsa("run " + kScenario + " --out " + (d / "o").string() +
                      " --set audio.room_order=9 --set timeline.3.wait=2");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.output, HasSubstr(kScenario + ": --set audio.room_order=9: audio.room_order: "
                                              "expected an integer 0 to 6"));
  EXPECT_FALSE(fs::exists(d / "o"));
  const auto r2 = avsa("run " + kScenario + " --out " + (d / "o").string() + " --set room");
  EXPECT_EQ(r2.status, 1);
  EXPECT_THAT(r2.output, HasSubstr("--set 'room': expected PATH=VALUE"));
  // Command-line range errors are bad input too (1), not CLI11's own exit codes.
  const auto r3 = avsa("run " + kScenario + " --out " + (d / "o").string() + " --frame-rate 99");
  EXPECT_EQ(r3.status, 1);
  EXPECT_THAT(r3.output, HasSubstr("--frame-rate"));
  EXPECT_EQ(avsa("sweep run x.yaml --out " + (d / "s").string() + " --jobs 0").status, 1);
  EXPECT_EQ(avsa("sweep run x.yaml --out " + (d / "s").string() + " --executor pbs").status, 1);
}

/// A 2 x 2 sweep of short runs (the scenario up to its second key, 320 x 240).
fs::path shortSweep(const fs::path& d) {
  return writeFile(d / "short.yaml",
                   "name: short\nscenarios: " + kScenario +
                       "\nseeds: [1, 2]\nflags: {size: 320x240, until_key: \"1\"}\n"
                       "parameters:\n"
                       "  - {set: objects.violin.position_cm.0, values: [27, 15]}\n");
}

/// Starts `avsa sweep run SWEEP --jobs 1` in the background and waits until job `id` has
/// started its `avsa run`: {the sweep's pid, the job's pid (0 if it never started)}.
std::pair<pid_t, long> startAndAwaitJob(const fs::path& sweep, const Layout& layout,
                                        const fs::path& log, const std::string& id) {
  const std::string cmd = "exec " + std::string(AVSA_CLI) + " sweep run " + sweep.string() +
                          " --out " + layout.dir.string() + " --jobs 1 > " + log.string() + " 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  long child = 0;
  for (int i = 0; i < 6000 && child == 0 && pid > 0; ++i) {  // polls; no timing is asserted
    std::ifstream in(layout.running(id));
    try {
      if (in) child = nlohmann::json::parse(in).value("child", 0L);
    } catch (const nlohmann::json::exception&) {
    }
    if (child == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {pid, child};
}

TEST(SweepLocal, AnInterruptStopsTheRunningJobAndItsAttemptDoesNotCount) {
  const auto d = tempDir("interrupt");
  const auto f = shortSweep(d);
  const Layout layout{d / "out"};
  const auto [pid, child] = startAndAwaitJob(f, layout, d / "first.log", "0001");
  ASSERT_GT(child, 0) << "job 0001 never started";
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int raw = 0;
  ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 143);
  std::ifstream st_in(layout.status("0001"));
  const auto st = nlohmann::json::parse(st_in);
  EXPECT_EQ(st["state"], "failed");
  EXPECT_EQ(st["interrupted"], true);
  EXPECT_EQ(st["attempts"], 0);
  EXPECT_EQ(st["tries"], 1);
  EXPECT_EQ(::kill(static_cast<pid_t>(child), 0), -1);  // the job's process is gone
  // Nothing half-written is left: no staging directory, no running marker, no job after it.
  for (const auto& e : fs::directory_iterator(layout.dir / "jobs")) {
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
    EXPECT_NE(e.path().extension(), ".running") << e.path();
  }
  EXPECT_FALSE(fs::exists(layout.status("0002")));
  // The resume runs the rest; with max_attempts 1 the interrupted job still gets its attempt.
  const auto r =
      avsa("sweep run " + f.string() + " --out " + layout.dir.string() + " --max-attempts 1");
  EXPECT_THAT(r.output, HasSubstr("3 jobs run"));
  const auto c =
      nlohmann::json::parse(avsa("sweep status " + layout.dir.string() + " --json").output);
  EXPECT_EQ(c["done"], 4);
}

TEST(SweepLocal, AKilledJobFailsKeepsItsLogAndTheNextRunResumesIt) {
  const auto d = tempDir("local");
  const auto f = shortSweep(d);
  const Layout layout{d / "out"};
  // Run in the background, one job at a time; kill the first job's `avsa run` once it started.
  const auto [pid, child] = startAndAwaitJob(f, layout, d / "first.log", "0000");
  ASSERT_GT(child, 0) << "job 0000 never started";
  ASSERT_EQ(::kill(static_cast<pid_t>(child), SIGKILL), 0);
  int raw = 0;
  ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
  EXPECT_EQ(WEXITSTATUS(raw), 2);  // not every job passed
  std::ifstream st_in(layout.status("0000"));
  const auto st = nlohmann::json::parse(st_in);
  EXPECT_EQ(st["state"], "failed");
  EXPECT_EQ(st["signal"], 9);
  EXPECT_EQ(st["attempts"], 1);
  EXPECT_TRUE(fs::exists(layout.dir / st["log"].get<std::string>()));
  EXPECT_FALSE(fs::exists(layout.running("0000")));
  EXPECT_FALSE(fs::exists(layout.runDir("0000")));  // the run directory only appears complete
  fs::path staging = layout.runDir("0000");
  staging += ".partial-" + std::to_string(child);
  EXPECT_FALSE(fs::exists(staging));  // the killed run's staging directory is removed
  const auto s1 = avsa("sweep status " + layout.dir.string() + " --json");
  const auto c1 = nlohmann::json::parse(s1.output);
  EXPECT_EQ(c1["failed"], 1);
  EXPECT_EQ(c1["done"], 3);
  EXPECT_EQ(c1["pending"], 0);
  // The resume runs only the failed job, as its second attempt.
  const auto r2 = avsa("sweep run " + f.string() + " --out " + layout.dir.string());
  EXPECT_THAT(r2.output, HasSubstr("1 jobs run"));
  std::ifstream st2_in(layout.status("0000"));
  const auto st2 = nlohmann::json::parse(st2_in);
  EXPECT_EQ(st2["state"], "done");
  EXPECT_EQ(st2["attempts"], 2);
  const auto c2 =
      nlohmann::json::parse(avsa("sweep status " + layout.dir.string() + " --json").output);
  EXPECT_EQ(c2["done"], 4);
  EXPECT_EQ(c2["failed"], 0);
  // Nothing is left to run.
  const auto r3 = avsa("sweep run " + f.string() + " --out " + layout.dir.string());
  EXPECT_THAT(r3.output, HasSubstr("0 jobs run"));
  EXPECT_EQ(r3.status, r2.status);
  // Every run's seed and override reached it: its summary says so (the violin's ground truth
  // and where vision saw it, report frame x).
  for (const auto& line : planLines(layout.dir)) {
    std::ifstream in(layout.runDir(line["id"]) / "summary.json");
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(s["seed"], line["seed"]);
    const double x = line["params"]["objects.violin.position_cm.0"].get<double>();
    const auto& violin = s["keys"][0]["objects"][0];
    EXPECT_EQ(violin["name"], "violin");
    EXPECT_DOUBLE_EQ(violin["truth_cm"][0].get<double>(), x);
    EXPECT_NEAR(violin["center_cm"][0].get<double>(), x, 5.0);
  }
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SweepReport, ResultsTableAndAPlottedReportThatChromiumRenders) {
  const auto d = tempDir("report");
  const auto f = shortSweep(d);
  const Layout layout{d / "out"};
  const auto r = avsa("sweep run " + f.string() + " --out " + layout.dir.string() + " --jobs 2");
  ASSERT_TRUE(r.status == 0 || r.status == 2) << r.output;
  ASSERT_EQ(avsa("sweep report " + layout.dir.string()).status, 0);
  // results.csv: a header and one row per job, with the parameter and the run's own figures.
  std::ifstream csv(layout.dir / "results.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr("id,scenario,seed,objects.violin.position_cm.0,state,exit_status"));
  int rows = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_GE(cells.size(), 12u) << line;
    std::ifstream in(layout.runDir(cells[0]) / "summary.json");
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(cells[2], s["seed"].dump());
    EXPECT_EQ(cells[4], "done");
    EXPECT_EQ(cells[7], s["passed"].get<bool>() ? "1" : "0");
    std::string focus;
    for (const auto& name : s["focus_sequence"])
      focus += (focus.empty() ? "" : " ") + name.get<std::string>();
    EXPECT_EQ(cells[8], focus);
    EXPECT_NEAR(std::stod(cells[11]), s["vision"]["max_centre_error_cm"].get<double>(), 1e-3);
  }
  EXPECT_EQ(rows, 4);
  const auto html = readAll(layout.dir / "report.html");
  // Seeds are replicates: no plot by seed, and the value's row aggregates its two seeds.
  EXPECT_THAT(html, testing::Not(HasSubstr("by seed")));
  EXPECT_THAT(html, HasSubstr("<h1 id=\"title\">short</h1>"));  // the sweep's name

  // Chromium, headless: the DOM it builds and a screenshot of the page.
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium))
    GTEST_SKIP() << "chromium is not installed (tools/setup.sh installs it)";
  const std::string flags =
      std::string(chromium) +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--hide-scrollbars --user-data-dir=" +
      (d / "profile").string() + " --window-size=1300,1400 ";
  const std::string url = "file://" + (layout.dir / "report.html").string();
  const auto dom = run(flags + "--dump-dom " + url);
  for (const char* title :
       {"Pass rate by objects.violin.position_cm.0",
        "Audio direction error by objects.violin.position_cm.0",
        "Vision centre error by objects.violin.position_cm.0", "By objects.violin.position_cm.0"})
    EXPECT_THAT(dom.output, HasSubstr(title));
  // Each value's row: 2 jobs, 2 seeds.
  EXPECT_THAT(dom.output, testing::ContainsRegex("<td>27</td><td>2</td><td>2</td>"));
  EXPECT_THAT(dom.output, testing::ContainsRegex("<td>15</td><td>2</td><td>2</td>"));
  const auto shot = run(flags + "--screenshot=" + (d / "shot.png").string() + " " + url);
  ASSERT_TRUE(fs::exists(d / "shot.png")) << shot.output;
  const cv::Mat img = cv::imread((d / "shot.png").string());
  ASSERT_EQ(img.cols, 1300);
  int ink = 0;
  int bars = 0;
  int dots = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      ink += (p[0] < 200 || p[1] < 200 || p[2] < 200) ? 1 : 0;
      // The bars' blue (#2a7ab8) and the dots' orange (#d9632b, 75 % over white).
      bars += std::abs(p[0] - 184) < 8 && std::abs(p[1] - 122) < 8 && std::abs(p[2] - 42) < 8;
      dots += p[2] > 200 && p[1] > 95 && p[1] < 150 && p[0] < 110;
    }
  }
  EXPECT_GT(ink, img.rows * img.cols / 100);  // not blank
  EXPECT_GT(bars, 1000);                      // the pass-rate bars are drawn
  EXPECT_GT(dots, 20);                        // the error dots are drawn
  if (std::getenv("AVSA_KEEP_TEST_OUTPUT") == nullptr) fs::remove_all(d);
}

/// Headless Chromium's DOM of a page, or nullopt where chromium is not installed.
std::optional<std::string> chromiumDom(const fs::path& page, const fs::path& profile) {
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) return std::nullopt;
  return run(std::string(chromium) +
             " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
             "--disable-background-networking --disable-component-update --disable-sync "
             "--user-data-dir=" +
             profile.string() + " --dump-dom file://" + page.string())
      .output;
}

TEST(SweepCli, ASweepWithoutParametersPlansRunsReportsAndRunsItsJob) {
  // One scenario, no seeds, no parameters: one job, whose params are {} (not null).
  const auto d = tempDir("noparams");
  const auto f = writeFile(
      d / "s.yaml", "scenarios: " + kScenario + "\nflags: {size: 320x240, until_key: \"0\"}\n");
  const std::string dir = (d / "out").string();
  const auto plan = avsa("sweep plan " + f.string() + " --out " + dir);
  ASSERT_EQ(plan.status, 0) << plan.output;
  const auto lines = planLines(d / "out");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_TRUE(lines[0]["params"].is_object() && lines[0]["params"].empty());
  const auto st = avsa("sweep status " + dir);
  EXPECT_EQ(st.status, 0) << st.output;
  EXPECT_THAT(st.output, HasSubstr("1 jobs: 0 done"));
  // What a SLURM task runs: a result (0 or 2), never bad input.
  const auto job = avsa("sweep job " + dir + " 0000");
  EXPECT_TRUE(job.status == 0 || job.status == 2) << job.output;
  EXPECT_TRUE(fs::exists(Layout{d / "out"}.runDir("0000") / "summary.json"));
  const auto rep = avsa("sweep report " + dir);
  EXPECT_EQ(rep.status, 0) << rep.output;
  EXPECT_THAT(readAll(d / "out" / "report.html"), HasSubstr("Pass rate"));
  // The end of sweep run: nothing left to run, the counts, exit 0 or 2.
  const auto again = avsa("sweep run " + f.string() + " --out " + dir);
  EXPECT_TRUE(again.status == 0 || again.status == 2) << again.output;
  EXPECT_THAT(again.output, HasSubstr("0 jobs run"));
  EXPECT_THAT(again.output, HasSubstr("1 jobs: 1 done"));
  // A plan of an earlier version, "params": null, still reads.
  {
    auto text = readAll(d / "out" / "plan.jsonl");
    text.replace(text.find("\"params\":{}"), 11, "\"params\":null");
    writeFile(d / "out" / "plan.jsonl", text);
  }
  EXPECT_EQ(avsa("sweep status " + dir).status, 0);
}

TEST(SweepCli, FlagValuesAreCheckedAtPlanTimeAgainstTheCommandLinesOwnBounds) {
  const auto d = tempDir("flagcheck");
  const auto plan = [&](const std::string& body) {
    const auto f = writeFile(d / "s.yaml", "scenarios: " + kScenario + "\n" + body);
    fs::remove_all(d / "out");
    return avsa("sweep plan " + f.string() + " --out " + (d / "out").string());
  };
  // A range past avsa run's 60 Hz: the job and the flag named, nothing planned.
  auto r = plan("parameters:\n  - {flag: frame_rate, range: {from: 40, to: 70, step: 10}}\n");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("job 0003 {\"frame_rate\":70}"));
  EXPECT_THAT(r.output, HasSubstr("--frame-rate 70: expected 0.5 to 60 Hz"));
  EXPECT_FALSE(fs::exists(d / "out" / "plan.jsonl"));
  // Random draws below 0.5 Hz (uniform on [0.1, 5]: 20 draws, about 8 % each below).
  r = plan(
      "parameters:\n  - {flag: frame_rate, random: {uniform: [0.1, 5], count: 20, seed: 3}}\n");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("expected 0.5 to 60 Hz"));
  // A key the scenario does not have.
  r = plan("parameters:\n  - {flag: until_key, values: [\"1\", \"9\"]}\n");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--until-key 9: "));
  EXPECT_THAT(r.output, HasSubstr("has no key of that label"));
  // A size below the smallest camera image.
  r = plan("flags: {size: 16x16}\n");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("flags.size: expected WIDTHxHEIGHT, e.g. 320x240 (32 to 4096 each)"));
  // The local executor refuses SLURM's options, and SLURM the local pool's.
  const auto f = writeFile(d / "ok.yaml", "scenarios: " + kScenario + "\n");
  for (const char* option :
       {"--partition short", "--time 00:10:00", "--mem 2G", "--max-parallel 4", "--wait"}) {
    const auto e = avsa("sweep run " + f.string() + " --out " + (d / "x").string() + " " + option);
    EXPECT_EQ(e.status, 1) << option;
    EXPECT_THAT(e.output, HasSubstr("an option of --executor slurm")) << option;
  }
  const auto e = avsa("sweep run " + f.string() + " --out " + (d / "x").string() +
                      " --executor slurm --jobs 2");
  EXPECT_EQ(e.status, 1);
  EXPECT_THAT(e.output, HasSubstr("--jobs: an option of the local executor"));
  EXPECT_FALSE(fs::exists(d / "x" / "plan.jsonl"));  // refused before anything was planned
}

TEST(SweepPlan, ALargeGridIsPlannedAsAStreamAndAnInterruptLeavesNoPlan) {
  // 100 x 100 x 20 = 200000 jobs: above kFullCheckJobs, so the grid's axes are checked (220
  // scenario loads) and the rest streamed to the file.
  const auto d = tempDir("large");
  const auto f = writeFile(
      d / "s.yaml", "scenarios: " + kScenario +
                        "\nparameters:\n"
                        "  - {set: objects.flute.position_cm.2, range: {from: 100, to: 199}}\n"
                        "  - {set: objects.violin.sound.level_db_spl, range: {from: 40, to: 139}}\n"
                        "  - {flag: frame_rate, range: {from: 1, to: 20}}\n");
  const auto sweep = Sweep::load(f);
  ASSERT_EQ(sweep.jobCount(), 200000u);
  std::size_t last_done = 0;
  std::size_t calls = 0;
  const Layout layout{d / "out"};
  const auto n =
      avsa::experiment::sweep::writePlan(layout, sweep, [&](std::size_t done, std::size_t total) {
        EXPECT_EQ(total, 200000u);
        EXPECT_GE(done, last_done);
        last_done = done;
        ++calls;
      });
  EXPECT_EQ(n, 200000u);
  EXPECT_EQ(last_done, 200000u);
  EXPECT_GT(calls, 100u);  // progress all along, not only at the end
  const auto plan = avsa::experiment::sweep::Plan::read(layout);
  ASSERT_EQ(plan.size(), 200000u);
  EXPECT_EQ(plan.id(0), "000000");
  EXPECT_EQ(plan.id(199999), "199999");
  // Job 123456 = (flute index 61, level index 72, frame rate index 16), built from its index.
  const auto j = plan.at(123456);
  EXPECT_EQ(j.toJson().dump(), sweep.job(123456).toJson().dump());
  EXPECT_EQ(j.params["objects.flute.position_cm.2"], 161);
  EXPECT_EQ(j.params["objects.violin.sound.level_db_spl"], 112);
  EXPECT_EQ(j.params["frame_rate"], 17);
  EXPECT_EQ(*plan.find("123456"), 123456u);
  // A bad value off the grid's axes is found when its job runs, not here: the axes are clean.
  // An interrupt (SIGINT) during planning: exit 130 and no plan, no staging file.
  const auto big =
      writeFile(d / "big.yaml",
                "scenarios: " + kScenario +
                    "\nparameters:\n"
                    "  - {set: objects.flute.position_cm.2, range: {from: 100, to: 199}}\n"
                    "  - {set: objects.violin.sound.level_db_spl, range: {from: 40, to: 139}}\n"
                    "  - {flag: frame_rate, range: {from: 1, to: 50.5, step: 0.5}}\n");
  const fs::path out = d / "big";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(AVSA_CLI, AVSA_CLI, "sweep", "plan", big.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until planning writes its staging file (polls; no timing is asserted), then SIGINT.
  bool staging = false;
  for (int i = 0; i < 20000 && !staging; ++i) {
    std::error_code ec;
    if (fs::is_directory(out, ec))
      for (const auto& e : fs::directory_iterator(out, ec))
        staging = staging || e.path().filename().string().rfind(".plan.jsonl", 0) == 0;
    if (!staging) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(staging);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int raw = 0;
  ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 130);  // stopped by the interrupt, not at the end of 10^6 jobs
  EXPECT_FALSE(fs::exists(out));     // no plan.jsonl, no staging file, not the folder it made
  if (std::getenv("AVSA_KEEP_TEST_OUTPUT") == nullptr) fs::remove_all(d);
}

/// Scenario copies in `d/scenarios` (the models and the knowledge file beside them, as in the
/// repository), so that a test can break one after planning.
fs::path scenarioCopy(const fs::path& d, const std::string& name) {
  fs::create_directories(d / "scenarios");
  std::error_code ec;
  fs::create_directory_symlink(AVSA_MODELS_DIR, d / "models", ec);
  fs::copy_file(AVSA_SCENARIOS_DIR "/flute_violin.knowledge.yaml",
                d / "scenarios" / "flute_violin.knowledge.yaml",
                fs::copy_options::overwrite_existing);
  const fs::path p = d / "scenarios" / (name + ".yaml");
  fs::copy_file(kScenario, p, fs::copy_options::overwrite_existing);
  return p;
}

TEST(SweepReport, SaysWhyJobsFailedAggregatesSeedsAndMapsTheRealParameters) {
  const auto d = tempDir("why");
  const auto good = scenarioCopy(d, "good");
  const auto broken = scenarioCopy(d, "broken");
  // teacher_questions 10000 cannot hold in a second of the scenario (it asks at most once per
  // unknown object): a failed check by construction; 0 is what the known objects give.
  const auto f =
      writeFile(d / "why.yaml",
                "name: explained failures\nscenarios: [" + good.string() + ", " + broken.string() +
                    "]\nseeds: [1, 2]\nmax_attempts: 1\n"
                    "flags: {size: 320x240, until_key: \"0\"}\nparameters:\n"
                    "  - {set: expect.teacher_questions, name: questions, values: [0, "
                    "10000]}\n");
  const Layout layout{d / "out"};
  ASSERT_EQ(avsa("sweep plan " + f.string() + " --out " + layout.dir.string()).status, 0);
  // Broken after planning (sweep run would check it again and refuse): each job run as a
  // SLURM task runs it, the broken ones fail (exit 1) with the scenario's error.
  std::ofstream(broken, std::ios::app) << "bogus_key: 1\n";
  for (const auto& line : planLines(layout.dir)) {
    const auto id = line["id"].get<std::string>();
    const auto r = avsa("sweep job " + layout.dir.string() + " " + id);
    EXPECT_EQ(r.status, line["scenario"] == broken.string() ? 1
                        : line["params"]["questions"] == 0  ? 0
                                                            : 2)
        << id << ": " << r.output;
  }
  const auto st = avsa("sweep status " + layout.dir.string());
  EXPECT_THAT(st.output, HasSubstr("bogus_key: expected one of the known keys"));  // the notes
  ASSERT_EQ(avsa("sweep report " + layout.dir.string()).status, 0);
  const auto csv = readAll(layout.dir / "results.csv");
  EXPECT_THAT(csv, HasSubstr("teacher questions: got 0, expected 10000"));
  EXPECT_THAT(csv, HasSubstr("broken.yaml:"));
  const auto page = chromiumDom(layout.dir / "report.html", d / "profile");
  if (!page) GTEST_SKIP() << "chromium is not installed (tools/setup.sh installs it)";
  const std::string& dom = *page;
  EXPECT_THAT(dom, HasSubstr("<h1 id=\"title\">explained failures</h1>"));
  EXPECT_THAT(dom, HasSubstr("<title>explained failures – avsa sweep</title>"));
  // Why: the failed check of the done jobs and the error line of the failed ones, with counts.
  EXPECT_THAT(dom, testing::ContainsRegex("<td>2</td><td class=\"why\">teacher questions: got 0, "
                                          "expected 10000</td>"));
  EXPECT_THAT(dom,
              testing::ContainsRegex("<td>4</td><td class=\"why\">avsa: error: [^<]*broken.yaml:"
                                     "[0-9]+: scenario.bogus_key: expected one of the known keys"));
  // The real parameters (scenario, questions) map; the seeds are replicates.
  EXPECT_THAT(dom, HasSubstr("Pass rate by scenario and questions"));
  EXPECT_THAT(dom, testing::Not(HasSubstr("by seed")));
  EXPECT_THAT(dom, HasSubstr("By combination, over the seeds"));
  // scenario good with 0 questions: both seeds pass (100 %); with 10000: none (0 %).
  EXPECT_THAT(dom,
              testing::ContainsRegex(
                  "<td>scenario good, questions 0</td><td>2</td><td>2</td><td>2</td><td>100 %"));
  EXPECT_THAT(dom,
              testing::ContainsRegex(
                  "<td>scenario good, questions 10000</td><td>2</td><td>2</td><td>0</td><td>0 %"));
  if (std::getenv("AVSA_KEEP_TEST_OUTPUT") == nullptr) fs::remove_all(d);
}

TEST(SweepReport, AnAllFailedSweepShowsItsFailuresNotEmptyPlots) {
  const auto d = tempDir("allfailed");
  const auto broken = scenarioCopy(d, "broken");
  const auto f = writeFile(d / "s.yaml", "name: nothing works\nscenarios: " + broken.string() +
                                             "\nseeds: [1, 2, 3]\nmax_attempts: 1\n");
  const Layout layout{d / "out"};
  ASSERT_EQ(avsa("sweep plan " + f.string() + " --out " + layout.dir.string()).status, 0);
  std::ofstream(broken, std::ios::app) << "bogus_key: 1\n";
  for (const char* id : {"0000", "0001", "0002"})
    EXPECT_EQ(avsa("sweep job " + layout.dir.string() + " " + id).status, 1);
  ASSERT_EQ(avsa("sweep report " + layout.dir.string()).status, 0);
  const auto page = chromiumDom(layout.dir / "report.html", d / "profile");
  if (!page) GTEST_SKIP() << "chromium is not installed (tools/setup.sh installs it)";
  EXPECT_THAT(*page, HasSubstr("3 jobs: 0 done (0 passed, 0 failed a check), 3 failed"));
  EXPECT_THAT(*page, HasSubstr("id=\"no-results\""));
  EXPECT_THAT(*page, testing::Not(HasSubstr("Audio direction error by")));
  EXPECT_THAT(*page,
              testing::ContainsRegex("<td>3</td><td class=\"why\">avsa: error: [^<]*bogus_key"));
  if (std::getenv("AVSA_KEEP_TEST_OUTPUT") == nullptr) fs::remove_all(d);
}

}  // namespace
