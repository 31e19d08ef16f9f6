#pragma once
// The staged outputs every run writes (docs/reliability.md, "Outputs"): its directory and, with
// --record, its session, published together once complete.
#include <filesystem>
#include <optional>

#include "avsa/experiment/run.hpp"
#include "avsa/experiment/staged_output.hpp"

namespace avsa::experiment {

/// While it lives, SIGINT and SIGTERM stop the run in order (checkInterrupt); the run's
/// directory o.out and, with o.record, its session (which must be new) are staged beside their
/// targets. publish() puts both in place, the session first with what it was recorded with (the
/// scenario and the backend config); unpublished, both are removed.
class RunOutputs {
 public:
  explicit RunOutputs(const RunOptions& o);
  /// Where the run's files go until they are published.
  [[nodiscard]] const std::filesystem::path& dir() const { return run_.path(); }
  /// The staged session, or nullptr without --record.
  [[nodiscard]] const StagedDirectory* session() const { return session_ ? &*session_ : nullptr; }
  /// Not after a signal (checkInterrupt throws first).
  void publish();

 private:
  const RunOptions& options_;
  InterruptScope interrupts_;
  StagedDirectory run_;
  std::optional<StagedDirectory> session_;
};

}  // namespace avsa::experiment
