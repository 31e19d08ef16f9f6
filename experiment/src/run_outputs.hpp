#pragma once
// The staged outputs every run writes (docs/reliability.md, "Outputs"): its directory and, with
// --record, its session, published together once complete.
#include <optional>

#include "avsa/experiment/run.hpp"
#include "avsa/experiment/staged_output.hpp"

namespace avsa::experiment {

/// Stages the session that o.record asks for (none without it); a session folder must be new.
void stageSession(const RunOptions& o, std::optional<StagedDirectory>& session);
/// The run's directory and its recorded session, once everything is in them (the session gets
/// what it was recorded with first: the scenario and the backend config). Not after a signal.
void publishOutputs(const RunOptions& o, StagedDirectory& run,
                    std::optional<StagedDirectory>& session);

}  // namespace avsa::experiment
