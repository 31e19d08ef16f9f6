// The scenario's expectations against a run's summary (docs/scenario-format.md, "expect").
#include "run_checks.hpp"

#include <algorithm>
#include <set>

#include "report_format.hpp"

namespace avsa::experiment {

using report::fmt1;

namespace {

bool contains(const nlohmann::json& list, const std::string& name) {
  return std::any_of(list.begin(), list.end(),
                     [&](const nlohmann::json& v) { return v.get<std::string>() == name; });
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

class Checks {
 public:
  void add(const std::string& name, bool ok, const std::string& detail) {
    checks_.push_back({{"name", name}, {"passed", ok}, {"evaluated", true}, {"detail", detail}});
    passed_ = passed_ && ok;
  }
  /// A bound with nothing to measure: no failure, said so.
  void notEvaluated(const std::string& name, const std::string& why) {
    checks_.push_back({{"name", name},
                       {"passed", true},
                       {"evaluated", false},
                       {"detail", "not evaluated: " + why}});
  }
  CheckResult result() const { return {checks_, passed_}; }

 private:
  nlohmann::json checks_ = nlohmann::json::array();
  bool passed_ = true;
};

/// The audio direction bound over the onsets of `object` ("" for every object).
void audioBound(Checks& c, const nlohmann::json& summary, const std::string& object, double bound) {
  const std::string name = object.empty() ? "audio direction error at the sound events"
                                          : "audio direction error of " + object;
  double worst = 0.0;
  int n = 0;
  for (const auto& e : summary["audio"]["events"]) {
    if (!object.empty() && e["object"].get<std::string>() != object) continue;
    worst = std::max(worst, e["error_deg"].get<double>());
    ++n;
  }
  const auto& played = summary["sounds_played"];
  const bool sounded = object.empty() ? !played.empty() : contains(played, object);
  if (n == 0 && !sounded) {
    c.notEvaluated(name, object.empty() ? "no sound played" : object + "'s sound never played");
    return;
  }
  if (n == 0) {
    c.add(name, false,
          "no onset heard of " + (object.empty() ? std::string("the sounds that played") : object));
    return;
  }
  c.add(name, worst <= bound,
        "max " + fmt1(worst) + " deg over " + std::to_string(n) + " onsets, bound " + fmt1(bound));
}

/// The vision centre bound over the localisations of `object` ("" for every object).
void visionBound(Checks& c, const nlohmann::json& summary, const std::string& object,
                 double bound) {
  const std::string name = object.empty() ? "vision object centres" : "vision centre of " + object;
  double worst = 0.0;
  int n = 0;
  for (const auto& e : summary["vision"]["centre_errors"]) {
    if (!object.empty() && e["object"].get<std::string>() != object) continue;
    worst = std::max(worst, e["error_cm"].get<double>());
    ++n;
  }
  const auto& seen = summary["objects_seen"];
  const bool in_view = object.empty() ? !seen.empty() : contains(seen, object);
  if (n == 0 && !in_view) {
    c.notEvaluated(name, object.empty() ? "no object was in view at a vision event"
                                        : object + " was never in view at a vision event");
    return;
  }
  c.add(name, n > 0 && worst <= bound,
        "max " + fmt1(worst) + " cm over " + std::to_string(n) + " localisations, bound " +
            fmt1(bound));
}

}  // namespace

CheckResult checkExpectations(const sim::ScenarioExpectations& expect,
                              const nlohmann::json& summary) {
  Checks c;
  const nlohmann::json& focus = summary["focus_sequence"];
  if (!expect.focus_sequence.empty()) {
    const auto want = nlohmann::json(expect.focus_sequence);
    bool same = focus.size() == want.size();
    for (std::size_t i = 0; same && i < want.size(); ++i)
      same = want[i] == "any" || want[i] == focus[i];
    c.add("focus sequence", same, "got " + focus.dump() + ", expected " + want.dump());
  }
  if (expect.audio_error_deg) audioBound(c, summary, "", *expect.audio_error_deg);
  if (expect.vision_error_cm) visionBound(c, summary, "", *expect.vision_error_cm);
  for (const auto& [object, b] : expect.objects) {
    if (b.audio_error_deg) audioBound(c, summary, object, *b.audio_error_deg);
    if (b.vision_error_cm) visionBound(c, summary, object, *b.vision_error_cm);
  }
  if (expect.focus_changes) {
    const auto got = static_cast<int>(summary["focus_changes"].size());
    c.add("focus changes", got == *expect.focus_changes,
          "got " + std::to_string(got) + ", expected " + std::to_string(*expect.focus_changes));
  }
  if (expect.teacher_questions) {
    const int got = summary["teacher_questions"].get<int>();
    c.add("teacher questions", got == *expect.teacher_questions,
          "got " + std::to_string(got) + ", expected " + std::to_string(*expect.teacher_questions));
  }
  for (const auto& m : expect.map) {
    const std::string name = "map at key " + m.key;
    const nlohmann::json* row = nullptr;
    for (const auto& k : summary["keys"])
      if (k["key"].get<std::string>() == m.key) row = &k;
    if (row == nullptr) {
      c.notEvaluated(name, "the run ended before key " + m.key);
      continue;
    }
    std::set<std::string> present;
    std::set<std::string> localised;
    for (const auto& o : (*row)["objects"]) {
      present.insert(o["name"].get<std::string>());
      if (o.contains("center_cm")) localised.insert(o["name"].get<std::string>());
    }
    std::vector<std::string> wrong;
    for (const auto& o : m.present)
      if (present.count(o) == 0) wrong.push_back(o + " missing");
    for (const auto& o : m.absent)
      if (present.count(o) != 0) wrong.push_back(o + " present");
    for (const auto& o : m.with_depth)
      if (localised.count(o) == 0) wrong.push_back(o + " without depth");
    for (const auto& o : m.without_depth)
      if (localised.count(o) != 0) wrong.push_back(o + " with depth");
    std::vector<std::string> have(present.begin(), present.end());
    c.add(name, wrong.empty(),
          (wrong.empty() ? std::string("as expected") : joined(wrong)) + " (the map holds " +
              (have.empty() ? std::string("nothing") : joined(have)) + ")");
  }
  if (expect.min_margin) {
    std::vector<std::string> thin;
    for (const auto& k : summary["keys"]) {
      if (k["margin"].is_null()) continue;
      const double m = k["margin"].get<double>();
      if (m < *expect.min_margin)
        thin.push_back("key " + k["key"].get<std::string>() + " by " + report::fmt3(m));
    }
    c.add("focus decided by at least " + report::fmt3(*expect.min_margin), thin.empty(),
          thin.empty() ? std::string("every key") : joined(thin));
  }
  if (summary.contains("timeline_failures") && !summary["timeline_failures"].empty()) {
    std::vector<std::string> lines;
    for (const auto& f : summary["timeline_failures"]) lines.push_back(f.get<std::string>());
    c.add("timeline", false, joined(lines));
  }
  return c.result();
}

}  // namespace avsa::experiment
