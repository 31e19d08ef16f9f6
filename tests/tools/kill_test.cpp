// Interrupt-safe outputs: `avsa run` killed at random instants (SIGINT, SIGTERM, SIGKILL) over
// an existing output must leave, every time, the old output or the new one, complete; SIGINT
// and SIGTERM exit 130/143 and leave no staging directory, and a SIGKILL's staging directory is
// removed by the next run beside it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

// At 320 x 240, the suite's size: at 160 x 120 the violin's bottom corners lie 11 px from the
// image border, inside the 2 sigma_max (11.5 px) within which the loop treats a cluster as cut
// by the border (docs/loop.md), so key 0 sees nothing.
const std::string kScenario = AVSA_SCENARIOS_DIR "/flute_violin.yaml";

pid_t startRun(const fs::path& out) {
  std::fflush(nullptr);  // the child must not print what the parent buffered
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string o = out.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl(AVSA_CLI, AVSA_CLI, "run", kScenario.c_str(), "--out", o.c_str(), "--until-key", "1",
            "--size", "320x240", "--no-video", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int waitFor(pid_t pid) {
  int raw = 0;
  while (::waitpid(pid, &raw, 0) < 0) {
  }
  return raw;
}

/// Staging (or old) directories beside `out`.
std::vector<fs::path> siblings(const fs::path& out) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    const auto name = e.path().filename().string();
    if (name != out.filename().string() && name.rfind(out.filename().string() + ".", 0) == 0)
      v.push_back(e.path());
  }
  return v;
}

bool completeOutput(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  if (!in) return false;
  try {
    const auto s = nlohmann::json::parse(in);
    return s.contains("focus_sequence") && fs::exists(out / "events.jsonl") &&
           fs::exists(out / "report.html");
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

TEST(InterruptSafeOutputs, KillsAtRandomInstantsLeaveTheOldOutputOrTheNew) {
  const fs::path base = fs::temp_directory_path() / ("avsa_kill_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path out = base / "run";
  ASSERT_EQ(WEXITSTATUS(waitFor(startRun(out))), 0);
  ASSERT_TRUE(completeOutput(out));
  const auto mark = [&] { std::ofstream(out / "old.marker") << "old"; };
  mark();
  // How long one run takes here, so that the instants span it (this sets the range of the
  // random instants only; nothing is asserted about time).
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(WEXITSTATUS(waitFor(startRun(base / "timing"))), 0);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> instant(0.0, 1.2 * run_ms);
  const int signals[] = {SIGINT, SIGTERM, SIGKILL};
  int interrupted = 0;
  int completed = 0;
  bool killed_staging = false;
  std::vector<std::string> sigkilled;  // staging names of the runs killed with SIGKILL
  for (int i = 0; i < 54; ++i) {
    const int sig = signals[i % 3];
    const pid_t pid = startRun(out);
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(1000 * instant(rng))));
    ::kill(pid, sig);
    const int raw = waitFor(pid);
    SCOPED_TRACE("kill " + std::to_string(i) + " with signal " + std::to_string(sig));
    // Always a complete output: the old one (marked) or the new one.
    ASSERT_TRUE(completeOutput(out));
    const bool old = fs::exists(out / "old.marker");
    if (WIFEXITED(raw) && WEXITSTATUS(raw) == 0) {
      ++completed;  // finished before the signal (or it came after publishing)
    } else {
      ++interrupted;
      if (sig != SIGKILL && WIFEXITED(raw)) {
        EXPECT_EQ(WEXITSTATUS(raw), 128 + sig);
        EXPECT_TRUE(old) << "an interrupted run published";
      } else {
        EXPECT_TRUE(WIFSIGNALED(raw) && WTERMSIG(raw) == sig);
      }
    }
    // SIGINT and SIGTERM leave nothing beside the output; after a SIGKILL at most the killed
    // run's staging directory, which the next run removes.
    if (sig == SIGKILL)
      sigkilled.push_back(out.filename().string() + ".partial-" + std::to_string(pid));
    for (const auto& p : siblings(out)) {
      const auto name = p.filename().string();
      const bool from_sigkill =
          std::find(sigkilled.begin(), sigkilled.end(), name) != sigkilled.end();
      EXPECT_TRUE(from_sigkill) << name << " is not the staging of a run killed with SIGKILL";
      killed_staging = killed_staging || from_sigkill;
    }
    if (!old) mark();
  }
  std::printf("54 kills: %d interrupted, %d had completed; a SIGKILL left staging: %s\n",
              interrupted, completed, killed_staging ? "yes (removed by the next run)" : "no");
  EXPECT_GT(interrupted, 10);  // most instants fall within a run
  // The next run removes what a SIGKILL left.
  ASSERT_EQ(WEXITSTATUS(waitFor(startRun(out))), 0);
  EXPECT_TRUE(siblings(out).empty());
  fs::remove_all(base);
}

TEST(InterruptSafeOutputs, AnInterruptedAudioSimLeavesThePreviousRecordingAndNoStaging) {
  // avsa audio-sim streams into a staging file beside --out: SIGINT or SIGTERM while it writes
  // must leave the previous recording and its sidecars as they were, and nothing else.
  const fs::path base = fs::temp_directory_path() / ("avsa_kill_sim_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path out = base / "rec.wav";
  const std::string scene = AVSA_MODELS_DIR "/flute_violin.xml";
  const auto start = [&](const char* seconds) {
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string o = out.string();
      std::freopen("/dev/null", "w", stdout);
      std::freopen("/dev/null", "w", stderr);
      ::execl(AVSA_CLI, AVSA_CLI, "audio-sim", scene.c_str(), "--source", "violin:violin@70",
              "--seconds", seconds, "--out", o.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  };
  ASSERT_EQ(WEXITSTATUS(waitFor(start("1"))), 0);
  const auto size = fs::file_size(out);
  const auto sidecar = fs::file_size(base / "rec.json");
  EXPECT_GE(size, 48000u * 16u);  // 1 s of 4 x 32 bits and a header
  EXPECT_LT(size, 48000u * 16u + 512u);
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE("signal " + std::to_string(sig));
    const pid_t pid = start("600");
    // Wait until it writes its staging file (polling: nothing is asserted about time).
    bool staged = false;
    for (int i = 0; i < 6000 && !staged; ++i) {
      for (const auto& e : fs::directory_iterator(base))
        staged = staged || e.path().filename().string().rfind(".rec.wav.", 0) == 0;
      if (!staged) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(staged);
    ::kill(pid, sig);
    const int raw = waitFor(pid);
    ASSERT_TRUE(WIFEXITED(raw));
    EXPECT_EQ(WEXITSTATUS(raw), 128 + sig);
    EXPECT_EQ(fs::file_size(out), size);
    EXPECT_EQ(fs::file_size(base / "rec.json"), sidecar);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(base))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"rec.json", "rec.motors.jsonl", "rec.wav"}));
  }
  fs::remove_all(base);
}

/// The pids of a process's children (Linux: /proc/PID/task/PID/children).
std::vector<pid_t> childrenOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  std::vector<pid_t> out;
  for (pid_t c = 0; in >> c;) out.push_back(c);
  return out;
}

TEST(InterruptSafeOutputs, AnInterruptDuringSpeechSynthesisStopsItAndItsProcess) {
  // Ten thousand characters of speech (about ten minutes): eSpeak NG speaks them in a child
  // process while the run resamples what arrives. SIGINT while the child lives stops the
  // synthesis itself (the message says so), kills the child, publishes nothing.
  const fs::path base = fs::temp_directory_path() / ("avsa_kill_tts_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  std::string text;
  while (text.size() < 9990) text += "the robot looks at the talker and listens. ";
  text.resize(9990);
  const std::string set = "objects.talker.sound.speech.text=\"" + text + "\"";
  const std::string scenario = AVSA_SCENARIOS_DIR "/suite/talker_and_violin.yaml";
  const fs::path out = base / "run";
  const fs::path log = base / "log.txt";
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen(log.c_str(), "w", stderr);
    ::execl(AVSA_CLI, AVSA_CLI, "run", scenario.c_str(), "--out", out.c_str(), "--size", "320x240",
            "--until-key", "0", "--no-video", "--set", set.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for the speech process (polling: nothing is asserted about time).
  std::vector<pid_t> speaking;
  for (int i = 0; i < 20000 && speaking.empty(); ++i) {
    speaking = childrenOf(pid);
    if (speaking.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_FALSE(speaking.empty()) << "no speech process appeared";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int raw = waitFor(pid);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 130);
  std::ifstream in(log);
  const std::string said((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // It names the source where the scenario gives it (here through the --set of its text).
  EXPECT_THAT(said,
              testing::ContainsRegex("interrupted by signal 2 during speech synthesis \\([^)]*"
                                     "talker_and_violin.yaml: --set "
                                     "objects.talker.sound.speech.text=[^)]*\\.\\.\\.: "
                                     "objects.talker.sound\\)"));
  // The child was killed and reaped by the run, not left to speak on.
  for (const pid_t c : speaking) EXPECT_NE(::kill(c, 0), 0) << "speech process " << c << " lives";
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(siblings(out).empty());
  fs::remove_all(base);
}

}  // namespace
