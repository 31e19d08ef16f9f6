// Running a sweep's jobs: one attempt of a job as a child `avsa run`, a bounded local pool, and
// SLURM job arrays (docs/sweeps.md).
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/progress.hpp"
#include "avsa/experiment/sweep.hpp"

extern char** environ;

namespace avsa::experiment::sweep {
namespace {

std::string hostName() {
  char b[256] = {};
  if (::gethostname(b, sizeof(b) - 1) != 0) return "unknown";
  return b;
}

std::optional<nlohmann::json> readJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // a torn or foreign file: treated as absent
  }
}

std::string nowText() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof(b), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

/// A child process's stdout and stderr go to `log`; returns its wait status.
int spawnAndWait(const fs::path& program, const std::vector<std::string>& args, const fs::path& log,
                 pid_t* child_out, const std::function<void(pid_t)>& started) {
  std::vector<std::string> argv_s = {program.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::unique_ptr<posix_spawn_file_actions_t, int (*)(posix_spawn_file_actions_t*)> fa_guard(
      &fa, posix_spawn_file_actions_destroy);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  // The pool blocks SIGINT and SIGTERM for its watcher thread; a job starts with neither
  // blocked nor ignored.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  const std::unique_ptr<posix_spawnattr_t, int (*)(posix_spawnattr_t*)> attr_guard(
      &attr, posix_spawnattr_destroy);
  sigset_t none;
  sigset_t defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, &attr, argv.data(), environ);
  if (rc != 0) throw Error(program.string() + ": cannot start a job (" + std::strerror(rc) + ")");
  if (child_out != nullptr) *child_out = pid;
  if (started) started(pid);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(std::string("waitpid: ") + std::strerror(errno));
  }
  return status;
}

bool processAlive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

/// Jobs SLURM still holds (queued or running), by job id: their state name; nothing when the
/// sweep was never submitted or squeue cannot say.
std::optional<std::map<std::string, std::string>> slurmHeld(const Layout& layout,
                                                            std::vector<std::string>* notes);

}  // namespace

const char* kindName(JobState::Kind k) {
  switch (k) {
    case JobState::Kind::kPending:
      return "pending";
    case JobState::Kind::kRunning:
      return "running";
    case JobState::Kind::kDone:
      return "done";
    case JobState::Kind::kFailed:
      return "failed";
  }
  return "?";
}

/// What a failed attempt's log says went wrong: its last "avsa: error" line (the one-line
/// message of exit status 1 or 3), else its last line; at most 300 characters.
std::string errorLine(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::int64_t>(in.tellg());
  const std::int64_t from = std::max<std::int64_t>(0, size - 65536);  // the tail suffices
  in.seekg(from);
  std::string last;
  std::string error;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    last = line;
    if (line.rfind("avsa: error:", 0) == 0 || line.rfind("avsa: internal error:", 0) == 0)
      error = line;
  }
  std::string out = error.empty() ? last : error;
  if (out.size() > 300) out = out.substr(0, 297) + "...";
  return out;
}

JobState jobState(const Layout& layout, const std::string& id) {
  JobState s;
  if (const auto st = readJson(layout.status(id))) {
    s.attempts = st->value("attempts", 0);
    s.tries = st->value("tries", s.attempts);
    s.interrupted = st->value("interrupted", false);
    if (st->contains("exit_status") && (*st)["exit_status"].is_number())
      s.exit_status = (*st)["exit_status"].get<int>();
    if (st->contains("signal") && (*st)["signal"].is_number())
      s.signal = (*st)["signal"].get<int>();
    s.passed = st->value("passed", false);
    const auto state = st->value("state", std::string());
    s.kind = state == "done" ? JobState::Kind::kDone : JobState::Kind::kFailed;
    s.detail = st->value("detail", std::string());
    s.error = st->value("error", std::string());
  }
  if (const auto run = readJson(layout.running(id))) {
    // An attempt in progress: here a live process, elsewhere (a SLURM node) assumed alive
    // until squeue says otherwise (status() checks).
    const bool here = run->value("host", std::string()) == hostName();
    if (!here || processAlive(run->value("pid", 0L))) {
      s.kind = JobState::Kind::kRunning;
      s.detail = "on " + run->value("host", std::string()) + " pid " +
                 std::to_string(run->value("pid", 0L));
    } else if (s.kind != JobState::Kind::kDone) {
      s.kind = JobState::Kind::kFailed;  // its process died without writing a status
      s.tries = std::max(s.tries, run->value("attempt", 1));
      s.attempts = std::max(s.attempts, s.tries);
      s.detail = "attempt " + std::to_string(run->value("attempt", 1)) +
                 " ended without a status (its process was killed)";
    }
  }
  return s;
}

void Children::add(pid_t pid) {
  const std::lock_guard<std::mutex> lock(m_);
  pids_.insert(pid);
  if (interrupted != 0) ::kill(pid, SIGTERM);  // started just as the interrupt came
}

void Children::remove(pid_t pid) {
  const std::lock_guard<std::mutex> lock(m_);
  pids_.erase(pid);
}

void Children::interrupt(int sig) {
  const std::lock_guard<std::mutex> lock(m_);
  interrupted = sig;
  for (const pid_t p : pids_) ::kill(p, SIGTERM);
}

JobState runJob(const Layout& layout, const Job& job, const fs::path& avsa, Children* children) {
  fs::create_directories(layout.dir / "jobs");
  fs::create_directories(layout.dir / "logs");
  const JobState before = jobState(layout, job.id);
  const int attempt = before.tries + 1;
  const fs::path log = layout.log(job.id, attempt);
  const auto marker = [&](long child) {
    writeFileAtomically(layout.running(job.id),
                        nlohmann::json({{"pid", static_cast<long>(::getpid())},
                                        {"child", child},
                                        {"host", hostName()},
                                        {"attempt", attempt},
                                        {"started", nowText()}})
                                .dump() +
                            "\n");
  };
  marker(0);
  pid_t child = 0;
  const int raw =
      spawnAndWait(avsa, job.runArguments(layout.runDir(job.id)), log, &child, [&](pid_t pid) {
        marker(pid);
        if (children != nullptr) children->add(pid);
      });
  if (children != nullptr) children->remove(child);
  JobState s;
  if (WIFEXITED(raw)) s.exit_status = WEXITSTATUS(raw);
  if (WIFSIGNALED(raw)) s.signal = WTERMSIG(raw);
  // A run killed before it published leaves its staging directory (avsa run names it after
  // its pid); nothing else will remove it.
  for (const char* kind : {".partial-", ".old-"}) {
    fs::path stale = layout.runDir(job.id);
    stale += kind + std::to_string(child);
    std::error_code ec;
    fs::remove_all(stale, ec);
  }
  // An attempt the user interrupted does not count against the job's attempts.
  s.interrupted = children != nullptr && children->interrupted != 0 && !s.exit_status;
  s.tries = attempt;
  s.attempts = before.attempts + (s.interrupted ? 0 : 1);
  // 0: passed; 2: ran to the end with an expectation failed. Both are results.
  const bool complete = s.exit_status && (*s.exit_status == 0 || *s.exit_status == 2) &&
                        fs::exists(layout.runDir(job.id) / "summary.json");
  s.kind = complete ? JobState::Kind::kDone : JobState::Kind::kFailed;
  s.passed = complete && *s.exit_status == 0;
  if (!complete) {
    s.detail = s.signal ? "killed by signal " + std::to_string(*s.signal)
                        : "exit status " + std::to_string(s.exit_status.value_or(-1));
    if (s.interrupted) s.detail += ", interrupted";
    s.error = errorLine(log);
    if (!s.error.empty()) s.detail += ": " + s.error;
    s.detail += " (log " + fs::relative(log, layout.dir).string() + ")";
  }
  nlohmann::json st = {{"id", job.id},
                       {"state", kindName(s.kind)},
                       {"attempts", s.attempts},
                       {"tries", s.tries},
                       {"interrupted", s.interrupted},
                       {"exit_status", s.exit_status ? nlohmann::json(*s.exit_status) : nullptr},
                       {"signal", s.signal ? nlohmann::json(*s.signal) : nullptr},
                       {"passed", s.passed},
                       {"detail", s.detail},
                       {"error", s.error},
                       {"log", fs::relative(log, layout.dir).string()},
                       {"host", hostName()},
                       {"ended", nowText()}};
  writeFileAtomically(layout.status(job.id), st.dump(2) + "\n");
  std::error_code ec;
  fs::remove(layout.running(job.id), ec);
  return s;
}

namespace {

/// The jobs a run should attempt now (their indices in the plan): pending ones, and failed ones
/// with attempts left.
std::vector<std::size_t> toRun(const Layout& layout, const Plan& plan, int max_attempts,
                               const std::set<std::string>& held) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (held.count(plan.id(i)) != 0) continue;
    const auto s = jobState(layout, plan.id(i));
    if (s.kind == JobState::Kind::kPending ||
        (s.kind == JobState::Kind::kFailed && (s.attempts < max_attempts || s.interrupted)))
      out.push_back(i);
  }
  return out;
}

}  // namespace

/// One executor at a time per sweep directory (an flock, released when the process ends).
class DirectoryLock {
 public:
  explicit DirectoryLock(const Layout& layout) {
    fs::create_directories(layout.dir);
    const fs::path p = layout.dir / ".lock";
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw Error(p.string() + ": cannot open the sweep's lock (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw Error(layout.dir.string() +
                  ": another avsa sweep run is using this directory (expected one at a time)");
    }
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

LocalResult runLocal(const Layout& layout, const Plan& plan, const LocalOptions& o,
                     const fs::path& avsa) {
  const DirectoryLock lock(layout);
  const auto todo = toRun(layout, plan, o.max_attempts, {});
  const auto start = std::chrono::steady_clock::now();
  const int workers = std::max(
      1, std::min<int>(o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()),
                       static_cast<int>(todo.size())));
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex print;
  std::exception_ptr error;
  Children children;
  // SIGINT, SIGTERM and SIGHUP go to a watcher thread: it stops the running jobs (their status
  // says interrupted) and the pool takes no more.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stop_signals, sig);
  sigset_t previous;
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous);
  std::atomic<bool> pool_done{false};
  std::thread watcher([&] {
    const timespec tick{0, 100'000'000};
    while (!pool_done) {
      const int sig = ::sigtimedwait(&stop_signals, nullptr, &tick);
      if (sig > 0) {
        next = todo.size();
        children.interrupt(sig);
      }
    }
  });
  const auto work = [&] {
    try {
      for (std::size_t i = next++; i < todo.size(); i = next++) {
        const Job job = plan.at(todo[i]);
        const auto s = runJob(layout, job, avsa, &children);
        const std::lock_guard<std::mutex> guard(print);
        ++finished;
        // The rate so far says how long the rest will take.
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const auto done = static_cast<double>(finished.load());
        const double left = elapsed * (static_cast<double>(todo.size()) - done) / done;
        spdlog::info(
            "[{}/{}] job {} {}{} ({} elapsed{})", finished.load(), todo.size(), job.id,
            s.kind == JobState::Kind::kDone ? (s.passed ? "passed" : "failed a check") : "FAILED",
            s.detail.empty() ? "" : ": " + s.detail, formatDuration(elapsed),
            finished.load() < static_cast<int>(todo.size())
                ? ", about " + formatDuration(left) + " left"
                : std::string());
      }
    } catch (...) {
      const std::lock_guard<std::mutex> guard(print);
      if (!error) error = std::current_exception();
      next = todo.size();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  pool_done = true;
  watcher.join();
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (error) std::rethrow_exception(error);
  return {finished.load(), children.interrupted.load()};
}

namespace {

/// Runs a command, returns its stdout (and whether it exited 0).
std::pair<bool, std::string> capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return {false, out};
  char b[4096];
  size_t n = 0;
  while ((n = std::fread(b, 1, sizeof(b), p)) > 0) out.append(b, n);
  const int rc = ::pclose(p);
  return {WIFEXITED(rc) && WEXITSTATUS(rc) == 0, out};
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Submission {
  std::string array_id;
  fs::path ids;
};

std::vector<Submission> submissions(const Layout& layout) {
  std::vector<Submission> out;
  std::ifstream in(layout.slurm() / "submissions.jsonl");
  for (std::string line; std::getline(in, line);) {
    try {
      const auto j = nlohmann::json::parse(line);
      out.push_back({j.at("array_job").get<std::string>(), j.at("ids").get<std::string>()});
    } catch (const nlohmann::json::exception&) {
    }
  }
  return out;
}

std::vector<std::string> readIds(const fs::path& p) {
  std::vector<std::string> ids;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) ids.push_back(l);
  return ids;
}

std::optional<std::map<std::string, std::string>> slurmHeld(const Layout& layout,
                                                            std::vector<std::string>* notes) {
  std::map<std::string, std::string> held;
  const auto subs = submissions(layout);
  if (subs.empty()) return std::nullopt;
  // This user's tasks (asking for the arrays by id fails once SLURM has forgotten them).
  const auto [ok, out] = capture("squeue -h -r --me -o '%F %K %T' 2>/dev/null");
  if (!ok) {
    if (notes != nullptr)
      notes->push_back("squeue failed: jobs queued or running in SLURM count as pending");
    return std::nullopt;
  }
  std::map<std::string, std::vector<std::string>> ids;
  for (const auto& s : subs) ids[s.array_id] = readIds(s.ids);
  std::istringstream lines(out);
  for (std::string array, task, state; lines >> array >> task >> state;) {
    const auto it = ids.find(array);
    if (it == ids.end()) continue;
    // A pending array prints its tasks as a range ("0-5%2"): every index in it is held.
    const auto dash = task.find('-');
    const std::size_t pct = task.find('%');
    const std::string range = task.substr(0, pct);
    std::size_t lo = 0;
    std::size_t hi = 0;
    try {
      lo = std::stoul(range.substr(0, dash));
      hi = dash == std::string::npos ? lo : std::stoul(range.substr(dash + 1));
    } catch (const std::exception&) {
      continue;
    }
    for (std::size_t k = lo; k <= hi && k < it->second.size(); ++k) held[it->second[k]] = state;
  }
  return held;
}

}  // namespace

int runSlurm(const Layout& layout, const Plan& plan, const SlurmOptions& o, const fs::path& avsa) {
  const DirectoryLock lock(layout);
  std::set<std::string> held;
  for (const auto& [id, state] :
       slurmHeld(layout, nullptr).value_or(std::map<std::string, std::string>{}))
    held.insert(id);
  const auto todo = toRun(layout, plan, o.max_attempts, held);
  if (todo.empty()) return 0;
  fs::create_directories(layout.slurm());
  fs::create_directories(layout.dir / "jobs");
  fs::create_directories(layout.dir / "logs");
  const fs::path dir = fs::absolute(layout.dir);
  int number = static_cast<int>(submissions(layout).size());
  constexpr std::size_t kMaxTasks = 1000;  // SLURM's default MaxArraySize is 1001
  for (std::size_t first = 0; first < todo.size(); first += kMaxTasks) {
    const std::size_t n = std::min(kMaxTasks, todo.size() - first);
    const fs::path ids = dir / "slurm" / ("submit-" + std::to_string(number) + ".ids");
    const fs::path script = dir / "slurm" / ("submit-" + std::to_string(number) + ".sh");
    std::string id_text;
    for (std::size_t k = 0; k < n; ++k) id_text += plan.id(todo[first + k]) + "\n";
    writeFileAtomically(ids, id_text);
    writeFileAtomically(
        script, "#!/bin/sh\n# avsa sweep: one array task runs one job of " +
                    ids.filename().string() + "\nexec " + shellQuote(fs::absolute(avsa).string()) +
                    " sweep job " + shellQuote(dir.string()) + " --ids " +
                    shellQuote(ids.string()) + " --index \"$SLURM_ARRAY_TASK_ID\"\n");
    fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
    std::string cmd = shellQuote(o.sbatch) +
                      " --parsable --job-name=" + shellQuote("avsa-" + dir.filename().string()) +
                      " --array=0-" + std::to_string(n - 1) +
                      (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") +
                      " --output=" + shellQuote((dir / "slurm" / "%A_%a.out").string()) +
                      " --chdir=" + shellQuote(dir.string());
    if (!o.partition.empty()) cmd += " --partition=" + shellQuote(o.partition);
    if (!o.time.empty()) cmd += " --time=" + shellQuote(o.time);
    if (!o.mem.empty()) cmd += " --mem=" + shellQuote(o.mem);
    if (o.wait) cmd += " --wait";
    cmd += " " + shellQuote(script.string()) + " 2>&1";
    // With --wait sbatch prints the job id at once and returns when the array ends.
    FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) throw Error("sbatch: cannot start it");
    std::string first_line;
    std::string rest;
    char b[4096];
    if (std::fgets(b, sizeof(b), p) != nullptr) first_line = b;
    while (!first_line.empty() && (first_line.back() == '\n' || first_line.back() == '\r'))
      first_line.pop_back();
    const std::string array_id = first_line.substr(0, first_line.find(';'));
    const bool numeric =
        !array_id.empty() && array_id.find_first_not_of("0123456789") == std::string::npos;
    if (numeric) {
      std::ofstream(layout.slurm() / "submissions.jsonl", std::ios::app)
          << nlohmann::json({{"array_job", array_id},
                             {"ids", ids.string()},
                             {"tasks", n},
                             {"submitted", nowText()}})
                 .dump()
          << "\n";
      spdlog::info("submitted {} jobs as SLURM array job {}", n, array_id);
    }
    while (std::fgets(b, sizeof(b), p) != nullptr) rest += b;
    const int rc = ::pclose(p);
    if (!numeric)
      throw Error("sbatch: the submission failed: " + first_line +
                  (rest.empty() ? "" : " " + rest));
    if (!(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) && !o.wait)
      throw Error("sbatch: exit status " + std::to_string(WEXITSTATUS(rc)) + ": " + rest);
    ++number;
  }
  return static_cast<int>(todo.size());
}

StatusCounts status(const Layout& layout) {
  const Plan plan = Plan::read(layout);
  StatusCounts c;
  const auto queue = slurmHeld(layout, &c.notes);
  const std::map<std::string, std::string> held =
      queue.value_or(std::map<std::string, std::string>{});
  // Tasks that SLURM ended without a status file (time limit, memory, node failure): sacct
  // says how, where accounting is on.
  std::map<std::string, std::string> ended;
  for (const auto& sub : submissions(layout)) {
    const auto [ok, out] =
        capture("sacct -n -X -P -j " + shellQuote(sub.array_id) + " -o JobID,State 2>/dev/null");
    if (!ok) continue;
    const auto ids = readIds(sub.ids);
    std::istringstream lines(out);
    for (std::string l; std::getline(lines, l);) {
      const auto us = l.find('_');
      const auto bar = l.find('|');
      if (us == std::string::npos || bar == std::string::npos) continue;
      try {
        const auto k = std::stoul(l.substr(us + 1, bar - us - 1));
        if (k < ids.size()) ended[ids[k]] = l.substr(bar + 1);
      } catch (const std::exception&) {
      }
    }
  }
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const std::string& id = plan.id(i);
    auto s = jobState(layout, id);
    const auto h = held.find(id);
    if (h != held.end() && s.kind != JobState::Kind::kDone) {
      s.kind = h->second == "RUNNING" || h->second == "COMPLETING" ? JobState::Kind::kRunning
                                                                   : JobState::Kind::kPending;
    } else if (s.kind == JobState::Kind::kRunning && queue && h == held.end() &&
               readJson(layout.running(id))
                       .value_or(nlohmann::json::object())
                       .value("host", hostName()) != hostName()) {
      // Marked running on another host (a SLURM node), but SLURM no longer holds it.
      const auto e = ended.find(id);
      s.kind = JobState::Kind::kFailed;
      s.detail = "its SLURM task ended without a status" +
                 (e != ended.end() ? " (" + e->second + ")" : std::string());
    }
    ++c.total;
    switch (s.kind) {
      case JobState::Kind::kDone:
        ++c.done;
        c.passed += s.passed ? 1 : 0;
        break;
      case JobState::Kind::kFailed:
        ++c.failed;
        c.notes.push_back(id + ": " + s.detail + " after " + std::to_string(s.attempts) +
                          " attempt(s)");
        break;
      case JobState::Kind::kRunning:
        ++c.running;
        break;
      case JobState::Kind::kPending:
        ++c.pending;
        break;
    }
  }
  return c;
}

}  // namespace avsa::experiment::sweep
