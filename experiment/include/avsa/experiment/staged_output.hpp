#pragma once
// Outputs that are directories (a run, a recorded session): written into a staging directory
// beside the target and published by swapping it in, so that a kill at any instant leaves the
// old output or the new one; and SIGINT/SIGTERM turned into an orderly stop.
#include <filesystem>
#include <string>

#include "avsa/common/interrupt.hpp"

namespace avsa::experiment {

// SIGINT and SIGTERM as an orderly stop (Interrupted, InterruptScope, checkInterrupt) live in
// common, so that every layer's long work can poll them.
using avsa::checkInterrupt;
using avsa::Interrupted;
using avsa::InterruptScope;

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

/// Throws avsa::Error unless `dir` is a directory or can be made one: it, or the nearest of its
/// folders that exists, is a file (names the file). `what` names the option, e.g. "--out".
void requireDirectoryPath(const std::filesystem::path& dir, const std::string& what);

/// Creates a directory (and its missing parents); unless keep() is called, removes at scope exit
/// the outermost folder it created, with what was written into it (a refused or interrupted
/// output leaves nothing behind).
class CreatedDirectory {
 public:
  explicit CreatedDirectory(const std::filesystem::path& dir);
  ~CreatedDirectory();
  CreatedDirectory(const CreatedDirectory&) = delete;
  CreatedDirectory& operator=(const CreatedDirectory&) = delete;
  void keep() { outermost_.clear(); }

 private:
  std::filesystem::path outermost_;  ///< empty: nothing to remove
};

/// Removes `OUT.partial-PID` and `OUT.old-PID` siblings whose process is gone (an `.old-PID`
/// is put back as OUT when OUT is missing: it is the last complete output).
void removeStaleStaging(const std::filesystem::path& out);

}  // namespace avsa::experiment
