// The scenario file's timeline (docs/scenario-format.md, "Actions"): actions in order, parallel
// branches, moves along waypoints and in the background, sounds with an offset and a duration,
// turns, and waits on conditions.
#include <algorithm>
#include <cmath>
#include <map>

#include "avsa/common/error.hpp"
#include "scenario_fields.hpp"

namespace avsa::sim::scenario_fields {
namespace {

/// What the timeline's checks know of the world as they go: where each object will be after the
/// actions so far, and the longest simulated time they can take.
struct TimelineBudget {
  std::map<std::string, Eigen::Vector3d> positions;
  double longest_s = 0.0;
};

const char* const kActions =
    "key, wait, wait_settled, wait_until, move, turn, play, stop or parallel";

class TimelineReader {
 public:
  TimelineReader(const Reader& r, const Scenario& scenario) : r_(r), scenario_(scenario) {}

  std::vector<ScenarioAction> sequence(const YAML::Node& n, const std::string& where,
                                       TimelineBudget& budget) const {
    if (!n || !n.IsSequence() || n.size() == 0) r_.fail(n, where, "a list of actions");
    std::vector<ScenarioAction> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      out.push_back(action(n[i], where + "[" + std::to_string(i) + "]", budget));
      out.back().latest_end_s = budget.longest_s;
      if (budget.longest_s > kMaxTimelineS)
        r_.fail(n[i], where + "[" + std::to_string(i) + "]",
                "a timeline of at most " + fmtNumber(kMaxTimelineS) +
                    " s of simulated time in all (waits, timeouts and moves at their speed)");
    }
    return out;
  }

 private:
  std::string object(const YAML::Node& x, const std::string& field) const {
    const auto name = r_.text(x, field);
    if (scenario_.object(name) == nullptr) r_.fail(x, field, "the name of an object of `objects`");
    return name;
  }

  bool waits(const YAML::Node& v, const std::string& w) const {
    return !v["wait"] || r_.boolean(v["wait"], w + ".wait");
  }

  ScenarioAction action(const YAML::Node& n, const std::string& where,
                        TimelineBudget& budget) const {
    if (!n.IsMap() || n.size() != 1) r_.fail(n, where, std::string("one action: ") + kActions);
    const auto kind = n.begin()->first.as<std::string>();
    const auto v = n.begin()->second;
    const std::string w = where + "." + kind;
    ScenarioAction a;
    a.line = n.Mark().line + 1;
    a.field = w;
    if (kind == "key") {
      a.kind = ScenarioAction::Kind::kKey;
      a.key = r_.text(v, w);
    } else if (kind == "wait") {
      a.kind = ScenarioAction::Kind::kWait;
      a.seconds = r_.positive(v, w, kMaxActionS, "s");
      budget.longest_s += a.seconds;
    } else if (kind == "wait_settled") {
      a.kind = ScenarioAction::Kind::kWaitSettled;
      a.seconds = 20.0;
      if (v.IsMap()) {
        r_.keys(v, w, {"timeout_s", "still_s"});
        if (v["timeout_s"])
          a.seconds = r_.positive(v["timeout_s"], w + ".timeout_s", kMaxActionS, "s");
        if (v["still_s"])
          a.min_still_s = r_.positive(v["still_s"], w + ".still_s", kMaxActionS, "s");
      } else if (!v.IsNull()) {
        a.seconds = r_.positive(v, w, kMaxActionS, "s");
      }
      budget.longest_s += a.seconds;
    } else if (kind == "wait_until") {
      waitUntil(v, w, a);
      budget.longest_s += a.seconds;
    } else if (kind == "move") {
      move(v, w, a, budget);
    } else if (kind == "turn") {
      turn(v, w, a, budget);
    } else if (kind == "play" || kind == "stop") {
      a.kind = kind == "play" ? ScenarioAction::Kind::kPlay : ScenarioAction::Kind::kStop;
      if (kind == "play" && v.IsMap()) {
        r_.keys(v, w, {"object", "after_s", "for_s"});
        a.object = object(v["object"], w + ".object");
        if (v["after_s"]) {
          a.after_s = r_.number(v["after_s"], w + ".after_s");
          if (!(a.after_s >= 0.0 && a.after_s <= kMaxActionS))
            r_.fail(v["after_s"], w + ".after_s", "0 to " + fmtNumber(kMaxActionS) + " s");
        }
        if (v["for_s"]) a.for_s = r_.positive(v["for_s"], w + ".for_s", kMaxTimelineS, "s");
      } else {
        a.object = object(v, w);
      }
      if (!scenario_.object(a.object)->sound) r_.fail(v, w, "an object with a sound");
    } else if (kind == "parallel") {
      parallel(v, w, a, budget);
    } else {
      r_.fail(n, where,
              std::string("one of the actions ") + kActions + " (unknown '" + kind + "')");
    }
    return a;
  }

  void move(const YAML::Node& v, const std::string& w, ScenarioAction& a,
            TimelineBudget& budget) const {
    a.kind = ScenarioAction::Kind::kMove;
    r_.keys(v, w, {"object", "to_cm", "by_cm", "speed_cm_s", "path", "wait"});
    a.object = object(v["object"], w + ".object");
    a.blocking = waits(v, w);
    const auto leg = [&](const YAML::Node& x, const std::string& f, double default_speed) {
      MoveLeg l;
      if (x["to_cm"] && !x["by_cm"]) {
        l.target_cm = vec3(r_, x["to_cm"], f + ".to_cm");
      } else if (x["by_cm"] && !x["to_cm"]) {
        l.target_cm = vec3(r_, x["by_cm"], f + ".by_cm");
        l.relative = true;
      } else {
        r_.fail(x, f, "one of to_cm or by_cm");
      }
      l.speed_cm_s = default_speed;
      if (x["speed_cm_s"])
        l.speed_cm_s = r_.positive(x["speed_cm_s"], f + ".speed_cm_s", kMaxSpeedCmS, "cm/s");
      return l;
    };
    double speed = 20.0;
    if (v["speed_cm_s"])
      speed = r_.positive(v["speed_cm_s"], w + ".speed_cm_s", kMaxSpeedCmS, "cm/s");
    if (const auto p = v["path"]) {
      if (v["to_cm"] || v["by_cm"]) r_.fail(p, w + ".path", "a path or to_cm / by_cm, not both");
      if (!p.IsSequence() || p.size() == 0 || p.size() > 1000)
        r_.fail(p, w + ".path", "a list of 1 to 1000 waypoints {to_cm | by_cm, speed_cm_s}");
      for (std::size_t i = 0; i < p.size(); ++i) {
        const std::string f = w + ".path[" + std::to_string(i) + "]";
        r_.keys(p[i], f, {"to_cm", "by_cm", "speed_cm_s"});
        a.path.push_back(leg(p[i], f, speed));
      }
    } else {
      a.path.push_back(leg(v, w, speed));
    }
    // The longest the timeline can take: a background move is counted as if it held it.
    Eigen::Vector3d& at = budget.positions.at(a.object);
    for (const auto& l : a.path) {
      const Eigen::Vector3d to = l.relative ? Eigen::Vector3d(at + l.target_cm) : l.target_cm;
      budget.longest_s += (to - at).norm() / l.speed_cm_s;
      at = to;
    }
  }

  void turn(const YAML::Node& v, const std::string& w, ScenarioAction& a,
            TimelineBudget& budget) const {
    a.kind = ScenarioAction::Kind::kTurn;
    r_.keys(v, w, {"object", "to_deg", "by_deg", "face", "speed_deg_s", "wait"});
    a.object = object(v["object"], w + ".object");
    a.blocking = waits(v, w);
    const int given = (v["to_deg"] ? 1 : 0) + (v["by_deg"] ? 1 : 0) + (v["face"] ? 1 : 0);
    if (given != 1) r_.fail(v, w, "one of to_deg, by_deg or face: robot");
    if (v["face"]) {
      if (r_.text(v["face"], w + ".face") != "robot") r_.fail(v["face"], w + ".face", "robot");
      a.turn.face_robot = true;
    } else {
      const std::string f = w + (v["to_deg"] ? ".to_deg" : ".by_deg");
      a.turn = angles(v["to_deg"] ? v["to_deg"] : v["by_deg"], f);
      a.turn_relative = static_cast<bool>(v["by_deg"]);
    }
    if (v["speed_deg_s"])
      a.speed_deg_s = r_.positive(v["speed_deg_s"], w + ".speed_deg_s", 3600.0, "deg/s");
    budget.longest_s += 180.0 / a.speed_deg_s;  // no turn is longer than half a circle
  }

  ObjectOrientation angles(const YAML::Node& x, const std::string& f) const {
    if (!x.IsSequence() || x.size() != 3) r_.fail(x, f, "[yaw, pitch, roll] in degrees");
    ObjectOrientation o;
    o.yaw_deg = r_.number(x[0], f + "[0]");
    o.pitch_deg = r_.number(x[1], f + "[1]");
    o.roll_deg = r_.number(x[2], f + "[2]");
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::abs(r_.number(x[i], f)) > 360.0)
        r_.fail(x[i], f + "[" + std::to_string(i) + "]", "-360 to 360 degrees");
    }
    return o;
  }

  void waitUntil(const YAML::Node& v, const std::string& w, ScenarioAction& a) const {
    a.kind = ScenarioAction::Kind::kWaitUntil;
    r_.keys(v, w,
            {"focus", "focus_leaves", "settled_s", "visible", "onset", "time_s", "timeout_s"});
    a.seconds = 30.0;
    if (v["timeout_s"]) a.seconds = r_.positive(v["timeout_s"], w + ".timeout_s", kMaxActionS, "s");
    using K = WaitCondition::Kind;
    const auto add = [&](const char* key, K kind) {
      const auto x = v[key];
      if (!x) return;
      const std::string f = w + "." + key;
      WaitCondition c;
      c.kind = kind;
      if (kind == K::kSettled) {
        c.value = r_.positive(x, f, kMaxActionS, "s");
      } else if (kind == K::kTime) {
        c.value = r_.number(x, f);
        if (!(c.value >= 0.0 && c.value <= kMaxTimelineS))
          r_.fail(x, f, "a simulated time 0 to " + fmtNumber(kMaxTimelineS) + " s");
      } else if (kind == K::kOnset && r_.text(x, f) == "any") {
        c.object.clear();
      } else {
        c.object = object(x, f);
        if (kind == K::kOnset && !scenario_.object(c.object)->sound)
          r_.fail(x, f, "an object with a sound, or any");
      }
      a.conditions.push_back(c);
    };
    add("focus", K::kFocus);
    add("focus_leaves", K::kFocusLeaves);
    add("settled_s", K::kSettled);
    add("visible", K::kVisible);
    add("onset", K::kOnset);
    add("time_s", K::kTime);
    if (a.conditions.empty())
      r_.fail(v, w,
              "at least one condition: focus, focus_leaves, settled_s, visible, onset, time_s");
  }

  void parallel(const YAML::Node& v, const std::string& w, ScenarioAction& a,
                TimelineBudget& budget) const {
    a.kind = ScenarioAction::Kind::kParallel;
    if (!v.IsSequence() || v.size() < 2 || v.size() > 64)
      r_.fail(v, w, "a list of 2 to 64 branches, each a list of actions");
    // Each branch starts from where the objects are; the parallel lasts as long as its longest.
    TimelineBudget after = budget;
    double longest = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      TimelineBudget branch = budget;
      branch.longest_s = 0.0;
      a.branches.push_back(sequence(v[i], w + "[" + std::to_string(i) + "]", branch));
      longest = std::max(longest, branch.longest_s);
      for (auto& [name, p] : branch.positions) {
        if (p != budget.positions.at(name)) after.positions[name] = p;
      }
    }
    budget.positions = after.positions;
    budget.longest_s += longest;
  }

  const Reader& r_;
  const Scenario& scenario_;
};

}  // namespace

std::vector<ScenarioAction> parseTimeline(const Reader& r, const YAML::Node& root,
                                          const Scenario& scenario) {
  TimelineBudget budget;
  for (const auto& o : scenario.objects) budget.positions[o.name] = o.position_cm;
  const auto timeline = root["timeline"];
  if (!timeline || !timeline.IsSequence() || timeline.size() == 0)
    r.fail(timeline ? timeline : root, "timeline", "a list of actions");
  return TimelineReader(r, scenario).sequence(timeline, "timeline", budget);
}

}  // namespace avsa::sim::scenario_fields
