// The scenario's expectations against a run's summary (docs/scenario-format.md, "expect").
#include "run_checks.hpp"

#include "report_format.hpp"

namespace avsa::experiment {

using report::fmt1;

CheckResult checkExpectations(const sim::ScenarioExpectations& expect,
                              const nlohmann::json& summary) {
  const nlohmann::json& focus = summary["focus_sequence"];
  const nlohmann::json& ev = summary["audio"]["events"];
  const double max_event = summary["audio"]["max_event_error_deg"].get<double>();
  const double max_vis = summary["vision"]["max_centre_error_cm"].get<double>();
  const nlohmann::json& vision_errors = summary["vision"]["centre_errors"];
  const nlohmann::json& focus_changes = summary["focus_changes"];
  nlohmann::json checks = nlohmann::json::array();
  bool passed = true;
  const auto check = [&](const std::string& name, bool ok, const std::string& detail) {
    checks.push_back({{"name", name}, {"passed", ok}, {"detail", detail}});
    passed = passed && ok;
  };
  if (!expect.focus_sequence.empty()) {
    const auto want = nlohmann::json(expect.focus_sequence);
    check("focus sequence", focus == want, "got " + focus.dump() + ", expected " + want.dump());
  }
  if (expect.audio_error_deg)
    check("audio direction error at the sound events",
          !ev.empty() && max_event <= *expect.audio_error_deg,
          "max " + fmt1(max_event) + " deg over " + std::to_string(ev.size()) + " onsets, bound " +
              fmt1(*expect.audio_error_deg));
  if (expect.vision_error_cm)
    check("vision object centres", !vision_errors.empty() && max_vis <= *expect.vision_error_cm,
          "max " + fmt1(max_vis) + " cm over " + std::to_string(vision_errors.size()) +
              " localisations, bound " + fmt1(*expect.vision_error_cm));
  if (expect.focus_changes) {
    const auto got = static_cast<int>(focus_changes.size());
    check("focus changes", got == *expect.focus_changes,
          "got " + std::to_string(got) + ", expected " + std::to_string(*expect.focus_changes));
  }
  return {checks, passed};
}

}  // namespace avsa::experiment
