#pragma once
// Sweeps (docs/sweeps.md): a sweep file expands into a plan of `avsa run` jobs (base scenarios x
// parameter values x seeds), which an executor runs (a bounded local pool, or a SLURM job
// array), each into its own run directory under the sweep's directory; the directory alone
// says which jobs are done, failed, running or pending, so a second `sweep run` resumes.
#include <sys/types.h>
#include <filesystem>

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace avsa::experiment::sweep {

namespace fs = std::filesystem;

/// One `avsa run` of a sweep.
struct Job {
  std::string id;  ///< zero-padded index: "0007"
  fs::path scenario;
  std::optional<std::uint64_t> seed;  ///< empty: the scenario's own seed
  std::vector<std::string> set;       ///< PATH=VALUE overrides, in the sweep's order
  nlohmann::ordered_json flags;       ///< avsa run options: {"size": "320x240", "no_video": true}
  nlohmann::ordered_json params;      ///< the swept values by column name (report)

  [[nodiscard]] nlohmann::ordered_json toJson() const;
  static Job fromJson(const nlohmann::ordered_json& j, const fs::path& file, int line);
  /// The arguments of `avsa run` for this job (without the program name).
  [[nodiscard]] std::vector<std::string> runArguments(const fs::path& out) const;
};

/// A swept quantity: a scenario field (`set`) or an option of avsa run (`flag`).
struct Parameter {
  std::string name;  ///< the column name
  std::string set;   ///< scenario field path, or empty
  std::string flag;  ///< flag name, or empty
  std::vector<nlohmann::ordered_json> values;
  std::string field;  ///< where the sweep file gives it, "parameters[i]"
  int line = 0;       ///< its line in the sweep file (1-based; 0 for a parameter built in code)
};

/// How far planning has come: jobs expanded and checked, of all.
using PlanProgress = std::function<void(std::size_t done, std::size_t total)>;

struct Sweep {
  fs::path file;
  std::string name;
  std::vector<fs::path> scenarios;
  std::vector<std::uint64_t> seeds;  ///< empty: each scenario's own seed
  bool zip = false;                  ///< combine: zip (else grid)
  nlohmann::ordered_json flags;      ///< for every job
  std::vector<Parameter> parameters;
  int max_attempts = 3;

  /// Reads a sweep file; errors name the file, the line and the field (avsa::Error).
  static Sweep load(const fs::path& file);
  /// The number of jobs: scenarios x parameter combinations x seeds (at most 10^6).
  [[nodiscard]] std::size_t jobCount() const;
  /// Job i of the plan, built from its index alone (nothing else is expanded).
  [[nodiscard]] Job job(std::size_t i) const;
  /// Every job, in order, checked as writePlan checks them (for small sweeps: it holds them
  /// all).
  [[nodiscard]] std::vector<Job> plan(const PlanProgress& progress = {}) const;
};

/// Planning checks the jobs' scenarios and flags as avsa run will read them: every job when
/// there are at most this many (each distinct scenario, overrides and flags once: seeds do not
/// change what is valid); beyond that, each scenario with each value of each parameter, the
/// others at their first value (the grid's axes), and the other combinations when they run.
inline constexpr std::size_t kFullCheckJobs = 10000;

/// The sweep directory's files.
struct Layout {
  fs::path dir;
  [[nodiscard]] fs::path plan() const { return dir / "plan.jsonl"; }
  [[nodiscard]] fs::path runDir(const std::string& id) const { return dir / "jobs" / id; }
  [[nodiscard]] fs::path status(const std::string& id) const {
    return dir / "jobs" / (id + ".status.json");
  }
  [[nodiscard]] fs::path running(const std::string& id) const {
    return dir / "jobs" / (id + ".running");
  }
  [[nodiscard]] fs::path log(const std::string& id, int attempt) const {
    return dir / "logs" / (id + ".attempt-" + std::to_string(attempt) + ".log");
  }
  [[nodiscard]] fs::path slurm() const { return dir / "slurm"; }
};

/// Expands, checks and writes the plan (one JSON line per job, streamed: a plan of 10^6 jobs is
/// never held in memory) with the sweep's name beside it (sweep.json); when the directory
/// holds another plan already, throws avsa::Error (a sweep directory belongs to one plan).
/// Polls checkInterrupt(). Returns the number of jobs.
std::size_t writePlan(const Layout& layout, const Sweep& sweep, const PlanProgress& progress = {});
/// The same for jobs already expanded (tests, tools that build plans themselves).
void writePlan(const Layout& layout, const std::vector<Job>& jobs);

/// plan.jsonl, read lazily: the ids and where each line starts; a job is parsed when asked for.
class Plan {
 public:
  /// Throws avsa::Error naming the file for a missing or malformed plan.
  static Plan read(const Layout& layout);
  [[nodiscard]] std::size_t size() const { return ids_.size(); }
  [[nodiscard]] const std::string& id(std::size_t i) const { return ids_[i]; }
  /// Job i (parsed from its line; safe from several threads).
  [[nodiscard]] Job at(std::size_t i) const;
  /// The index of a job id, if the plan has it.
  [[nodiscard]] std::optional<std::size_t> find(const std::string& id) const;
  /// The sweep's name (sweep.json; the directory's name for plans written without it).
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  fs::path file_;
  std::string name_;
  std::vector<std::string> ids_;
  std::vector<std::uint64_t> offsets_;  ///< of each line, and the end
};
/// Every job of the plan (small plans and tests).
[[nodiscard]] std::vector<Job> readPlan(const Layout& layout);

/// What the directory says of a job.
struct JobState {
  enum class Kind { kPending, kRunning, kDone, kFailed };
  Kind kind = Kind::kPending;
  int attempts = 0;                ///< attempts counted against max_attempts
  int tries = 0;                   ///< every attempt, interrupted ones too (log file numbers)
  bool interrupted = false;        ///< the last attempt was stopped by an interrupt of the executor
  std::optional<int> exit_status;  ///< of the last attempt (absent when killed by a signal)
  std::optional<int> signal;
  bool passed = false;  ///< done and every expectation held
  std::string detail;   ///< why a job failed, where it runs
  std::string error;    ///< a failed attempt's error line (its log's last "avsa: error")
};
[[nodiscard]] JobState jobState(const Layout& layout, const std::string& id);
[[nodiscard]] const char* kindName(JobState::Kind k);

/// The `avsa run` processes an executor has started, so that an interrupt reaches them.
class Children {
 public:
  void add(pid_t pid);
  void remove(pid_t pid);
  /// Sends SIGTERM to every job running now (and to any that starts later).
  void interrupt(int sig);
  std::atomic<int> interrupted{0};  ///< the signal that interrupted the executor, or 0

 private:
  std::mutex m_;
  std::set<pid_t> pids_;
};

/// Runs one attempt of a job: `avsa run` as a child process (stdout and stderr to the
/// attempt's log), then its status file. Returns the new state.
JobState runJob(const Layout& layout, const Job& job, const fs::path& avsa,
                Children* children = nullptr);

struct LocalOptions {
  int jobs = 0;  ///< workers; 0: the machine's cores
  int max_attempts = 3;
};
struct LocalResult {
  int run = 0;     ///< attempts made
  int signal = 0;  ///< SIGINT, SIGTERM or SIGHUP stopped the pool (0: it ran to the end)
};
/// Runs every job that is pending, or failed with fewer than max_attempts attempts, on a
/// bounded pool of workers (one executor per directory at a time). SIGINT, SIGTERM and SIGHUP
/// stop the running jobs and the pool.
LocalResult runLocal(const Layout& layout, const Plan& plan, const LocalOptions& o,
                     const fs::path& avsa);

struct SlurmOptions {
  std::string partition;
  std::string time;
  std::string mem;
  int max_parallel = 0;  ///< %K of --array; 0: no limit
  int max_attempts = 3;
  bool wait = false;  ///< sbatch --wait: return when the array has finished
  std::string sbatch = "sbatch";
};
/// Submits the jobs to run (as runLocal chooses them, less those SLURM still holds) as
/// `sbatch --array` submissions (at most 1000 tasks each). Returns the number of jobs submitted.
int runSlurm(const Layout& layout, const Plan& plan, const SlurmOptions& o, const fs::path& avsa);

/// Counts by state, from the directory and, where the sweep was submitted to SLURM, from
/// squeue (queued and running tasks) and sacct (tasks that ended without a status).
struct StatusCounts {
  int done = 0;
  int passed = 0;
  int failed = 0;
  int running = 0;
  int pending = 0;
  int total = 0;
  std::vector<std::string> notes;  ///< per failed job: id and why
};
[[nodiscard]] StatusCounts status(const Layout& layout);

/// results.csv and report.html in the sweep directory (or `out`).
void writeReport(const Layout& layout, const fs::path& out);

}  // namespace avsa::experiment::sweep
