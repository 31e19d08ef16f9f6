#pragma once
// Outputs that are directories (a run, a recorded session): written into a staging directory
// beside the target and published by swapping it in, so that a kill at any instant leaves the
// old output or the new one; and SIGINT/SIGTERM turned into an orderly stop.
#include <csignal>
#include <filesystem>
#include <stdexcept>

namespace avsa::experiment {

/// Thrown by checkInterrupt() after SIGINT or SIGTERM; main() exits with 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int sig) : std::runtime_error("interrupted"), signal(sig) {}
  int signal;
};

/// While it lives, SIGINT and SIGTERM only set a flag that checkInterrupt() turns into
/// Interrupted, so that a run can remove its staging directory before it exits. Scopes may nest
/// and overlap in threads: the outermost restores the handlers that were there before.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};
/// Throws Interrupted when a signal came since the scope began.
void checkInterrupt();

/// A directory output: created as `OUT.partial-PID` beside OUT (stale ones of dead processes
/// are removed first; OUT must not be a file); publish() swaps it with OUT (renameat2
/// RENAME_EXCHANGE, or a rename when OUT does not exist) and removes the old one. Unpublished,
/// it is removed with this object.
class StagedDirectory {
 public:
  explicit StagedDirectory(const std::filesystem::path& out);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return staging_; }
  void publish();

 private:
  std::filesystem::path out_;
  std::filesystem::path staging_;
  bool published_ = false;
};

/// Removes `OUT.partial-PID` and `OUT.old-PID` siblings whose process is gone (an `.old-PID`
/// is put back as OUT when OUT is missing: it is the last complete output).
void removeStaleStaging(const std::filesystem::path& out);

}  // namespace avsa::experiment
