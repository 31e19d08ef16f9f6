// avsa sweep plan|run|status|report|job: parameter sweeps of scenarios (docs/sweeps.md).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>

#include "avsa/common/error.hpp"
#include "avsa/common/interrupt.hpp"
#include "avsa/common/progress.hpp"
#include "avsa/experiment/sweep.hpp"
#include "commands.hpp"

namespace avsa::tools {
namespace {

namespace fs = std::filesystem;
using namespace experiment::sweep;

/// This executable, for the jobs it starts (the same build runs every job).
fs::path selfExecutable() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("/proc/self/exe: cannot find the avsa executable (" + ec.message() + ")");
  return p;
}

struct SweepCliOptions {
  std::string file;
  std::string out;
  std::string executor = "local";
  int jobs = 0;
  int max_attempts = 0;  ///< 0: the sweep file's (default 3)
  std::string partition;
  std::string time;
  std::string mem;
  int max_parallel = 0;
  bool wait = false;
  std::string dir;
  std::string id;
  std::string ids;
  int index = -1;
  bool json = false;
  std::string report_out;
};

/// Expands and checks the plan into the sweep directory with a progress line (a large grid takes
/// a while); SIGINT and SIGTERM stop it within a job and leave no partial plan.
std::size_t planWithProgress(const Sweep& s, const Layout& layout) {
  const InterruptScope interrupts;
  ProgressLine progress("avsa sweep plan", "jobs");
  const std::size_t n = writePlan(layout, s, [&](std::size_t done, std::size_t total) {
    progress.update(static_cast<double>(done), static_cast<double>(total));
  });
  progress.finish();
  return n;
}

void printCounts(const StatusCounts& c) {
  std::printf(
      "%d jobs: %d done (%d passed, %d failed a check), %d failed, %d running, %d pending\n",
      c.total, c.done, c.passed, c.done - c.passed, c.failed, c.running, c.pending);
  for (const auto& n : c.notes) std::printf("  %s\n", n.c_str());
}

}  // namespace

void addSweepCommand(CLI::App& app) {
  auto o = std::make_shared<SweepCliOptions>();
  auto* cmd = app.add_subcommand(
      "sweep", "Parameter sweeps of scenarios: plan, run (locally or on SLURM), status, report");
  cmd->require_subcommand(1);

  auto* plan = cmd->add_subcommand("plan", "Expand a sweep file into its job list (plan.jsonl)");
  plan->add_option("SWEEP", o->file, "Sweep file (YAML, docs/sweeps.md)")->required();
  plan->add_option("--out", o->out, "Sweep directory")->required();
  plan->callback([o] {
    const auto s = Sweep::load(o->file);
    const std::size_t n = planWithProgress(s, Layout{o->out});
    std::printf("%zu jobs planned in %s\n", n, Layout{o->out}.plan().c_str());
  });

  auto* run = cmd->add_subcommand(
      "run", "Run a sweep's jobs not yet done (again: resume, retrying failed ones)");
  run->add_option("SWEEP", o->file, "Sweep file (YAML)")->required();
  run->add_option("--out", o->out, "Sweep directory (shared by every node for SLURM)")->required();
  run->add_option("--executor", o->executor, "local (a pool of processes) or slurm (sbatch)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  run->add_option("--jobs", o->jobs, "local: jobs at once (default: the machine's cores)")
      ->check(CLI::Range(1, 4096));
  run->add_option("--max-attempts", o->max_attempts,
                  "Attempts per job before it stays failed (default: the sweep file's, 3)")
      ->check(CLI::Range(1, 100));
  run->add_option("--partition", o->partition, "slurm: sbatch --partition");
  run->add_option("--time", o->time, "slurm: sbatch --time per job (e.g. 00:20:00)");
  run->add_option("--mem", o->mem, "slurm: sbatch --mem per job (e.g. 2G)");
  run->add_option("--max-parallel", o->max_parallel, "slurm: tasks of the array at once (%K)")
      ->check(CLI::Range(1, 100000));
  run->add_flag("--wait", o->wait, "slurm: return when the array has finished (sbatch --wait)");
  run->callback([o, run] {
    // Options of the other executor would be silently ignored: refuse them.
    const bool local = o->executor == "local";
    for (const char* flag : {"--partition", "--time", "--mem", "--max-parallel", "--wait"})
      if (local && run->count(flag) > 0)
        throw Error(std::string(flag) +
                    ": an option of --executor slurm; the local executor does not use it "
                    "(expected --executor slurm, or no " +
                    flag + ")");
    if (!local && run->count("--jobs") > 0)
      throw Error(
          "--jobs: an option of the local executor; SLURM runs the jobs (expected "
          "--max-parallel K to bound the tasks at once)");
    const auto s = Sweep::load(o->file);
    const Layout layout{o->out};
    planWithProgress(s, layout);
    const Plan plan = Plan::read(layout);
    const int attempts = o->max_attempts > 0 ? o->max_attempts : s.max_attempts;
    if (local) {
      const auto r = runLocal(layout, plan, {o->jobs, attempts}, selfExecutable());
      spdlog::info("{} jobs run", r.run);
      if (r.signal != 0) {
        spdlog::warn(
            "interrupted by signal {}: the jobs in progress were stopped (run again to resume)",
            r.signal);
        printCounts(status(layout));
        throw CLI::RuntimeError(128 + r.signal);
      }
    } else {
      SlurmOptions so;
      so.partition = o->partition;
      so.time = o->time;
      so.mem = o->mem;
      so.max_parallel = o->max_parallel;
      so.max_attempts = attempts;
      so.wait = o->wait;
      const int n = runSlurm(layout, plan, so, selfExecutable());
      if (!o->wait) {
        std::printf("%d jobs submitted; avsa sweep status %s\n", n, o->out.c_str());
        return;
      }
    }
    const auto c = status(layout);
    printCounts(c);
    if (c.passed != c.total) throw CLI::RuntimeError(2);
  });

  auto* st = cmd->add_subcommand("status", "Count a sweep's jobs: done, failed, running, pending");
  st->add_option("DIR", o->dir, "Sweep directory")->required();
  st->add_flag("--json", o->json, "Print the counts as JSON");
  st->callback([o] {
    const auto c = status(Layout{o->dir});
    if (o->json) {
      std::printf("%s\n", nlohmann::json({{"total", c.total},
                                          {"done", c.done},
                                          {"passed", c.passed},
                                          {"failed", c.failed},
                                          {"running", c.running},
                                          {"pending", c.pending},
                                          {"notes", c.notes}})
                              .dump()
                              .c_str());
    } else {
      printCounts(c);
    }
  });

  auto* rep = cmd->add_subcommand("report", "Write results.csv and report.html of a sweep");
  rep->add_option("DIR", o->dir, "Sweep directory")->required();
  rep->add_option("--out", o->report_out, "Where to write them (default: DIR)");
  rep->callback([o] {
    const Layout layout{o->dir};
    const fs::path out = o->report_out.empty() ? layout.dir : fs::path(o->report_out);
    writeReport(layout, out);
    std::printf("%s\n%s\n", (out / "results.csv").c_str(), (out / "report.html").c_str());
  });

  auto* job = cmd->add_subcommand(
      "job", "Run one job of a planned sweep (what each SLURM array task runs)");
  job->add_option("DIR", o->dir, "Sweep directory")->required();
  job->add_option("ID", o->id, "Job id (plan.jsonl)");
  job->add_option("--ids", o->ids, "A file of job ids, one per line (a SLURM submission)");
  job->add_option("--index", o->index, "The line of --ids to run (SLURM_ARRAY_TASK_ID)")
      ->check(CLI::NonNegativeNumber);
  job->callback([o] {
    const Layout layout{o->dir};
    std::string id = o->id;
    if (!o->ids.empty()) {
      if (o->index < 0) throw Error("avsa sweep job --ids needs --index");
      std::ifstream in(o->ids);
      if (!in) throw Error(o->ids + ": cannot read the job ids");
      std::string line;
      for (int i = 0; i <= o->index; ++i)
        if (!std::getline(in, line))
          throw Error(o->ids + ": --index " + std::to_string(o->index) +
                      ": expected a line of the file");
      id = line;
    }
    if (id.empty()) throw Error("avsa sweep job: expected a job ID or --ids FILE --index I");
    const Plan plan = Plan::read(layout);
    const auto index = plan.find(id);
    if (!index) throw Error(layout.plan().string() + ": no job " + id);
    const auto s = runJob(layout, plan.at(*index), selfExecutable());
    std::printf("job %s: %s%s\n", id.c_str(), kindName(s.kind),
                s.detail.empty() ? "" : (": " + s.detail).c_str());
    if (s.signal) throw CLI::RuntimeError(128 + *s.signal);
    if (s.exit_status && *s.exit_status != 0) throw CLI::RuntimeError(*s.exit_status);
  });
}

}  // namespace avsa::tools
