#pragma once
// The scenario's expectations checked against a run's summary.
#include <nlohmann/json.hpp>

#include "avsa/sim/scenario.hpp"

namespace avsa::experiment {

struct CheckResult {
  nlohmann::json checks;  ///< [{name, passed, detail}], one per expectation the scenario has
  bool passed = true;     ///< every check passed
};

/// Each expectation of `expect` against `summary` (summary.json's content, without its checks):
/// the focus sequence, the audio direction error at the onsets, the vision centre errors and the
/// number of focus changes.
CheckResult checkExpectations(const sim::ScenarioExpectations& expect,
                              const nlohmann::json& summary);

}  // namespace avsa::experiment
