// The scenario's timeline performed on the simulated robot, in lockstep with the loop.
#include "avsa/sim/scenario_player.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avsa/common/error.hpp"

namespace avsa::sim {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

std::string describe(const WaitCondition& c) {
  using K = WaitCondition::Kind;
  switch (c.kind) {
    case K::kFocus:
      return "the focus on " + c.object;
    case K::kFocusLeaves:
      return "the focus off " + c.object;
    case K::kSettled:
      return "the robot still for " + fmt(c.value) + " s";
    case K::kVisible:
      return c.object + " in the left camera's view";
    case K::kOnset:
      return c.object.empty() ? std::string("a sound onset") : "an onset of " + c.object;
    case K::kTime:
      return "t = " + fmt(c.value) + " s";
  }
  return "";
}

}  // namespace

Eigen::Quaterniond objectRotation(const ObjectOrientation& o, const Eigen::Vector3d& object_world,
                                  const Eigen::Vector3d& head_world) {
  double yaw = robot::degToRad(o.yaw_deg);
  double pitch = robot::degToRad(o.pitch_deg);
  if (o.face_robot) {
    // The plate's normal (its body x axis, away from the robot at the zero pose) along the line
    // from the head to the object.
    const Eigen::Vector3d u = object_world - head_world;
    if (u.norm() > 1e-9) {
      yaw = std::atan2(u.y(), u.x());
      pitch = std::atan2(-u.z(), std::hypot(u.x(), u.y()));
    }
  }
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(robot::degToRad(o.roll_deg), Eigen::Vector3d::UnitX()));
}

/// An action under way.
struct ActionState {
  double start = -1.0;  ///< when it began (-1: not yet)
  double still_since = -1.0;
  // moves
  std::size_t leg = 0;
  double leg_start = 0.0;
  Eigen::Vector3d leg_from = Eigen::Vector3d::Zero();
  // turns
  Eigen::Quaterniond turn_from = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond turn_to = Eigen::Quaterniond::Identity();
  ObjectOrientation turn_angles;
  // wait_until onset conditions: the counts when it began
  int onsets_at_start = 0;
  int object_onsets_at_start = 0;
};

struct ScenarioPlayer::Sequence {
  const std::vector<ScenarioAction>* actions = nullptr;
  std::size_t next = 0;
  ActionState state;
  std::vector<Sequence> branches;  ///< of the parallel under way
  [[nodiscard]] bool done() const { return next >= actions->size(); }
};

struct ScenarioPlayer::Background {
  const ScenarioAction* action = nullptr;
  ActionState state;
};

std::vector<SoundSource> ScenarioPlayer::sounds(const Scenario& scenario) {
  std::vector<SoundSource> out;
  for (const auto& o : scenario.objects) {
    if (o.sound) out.push_back(*o.sound);
  }
  return out;
}

ScenarioPlayer::ScenarioPlayer(const Scenario& scenario, SimRobot& robot)
    : scenario_(scenario), robot_(robot), top_(std::make_unique<Sequence>()) {
  auto& w = robot_.world();
  const auto& pose = scenario_.start_pose;
  for (const auto& [joint, rad] : pose.joints_rad) w.setJointPosition(joint, rad);
  for (const auto& [joint, rad] : pose.targets_rad) w.setJointTarget(joint, rad);
  if (pose.zoom) {
    for (const auto& cam : w.cameraNames()) w.setZoomNow(cam, *pose.zoom);
  }
  const Eigen::Vector3d head = w.bodyPose("head").translation();
  for (const auto& o : scenario_.objects) {
    const Eigen::Vector3d p = w.reportFrame().toWorldFromCm(o.position_cm);
    try {
      w.setMocapPose(o.body, p, objectRotation(o.orientation, p, head));
    } catch (const Error& e) {
      throw Error(scenario_.file.string() + ": objects." + o.name + ".body: " + e.what());
    }
    playing_[o.name] = false;
    orientation_[o.name] = o.orientation;
  }
  robot_.acoustics().capture(w);
  top_->actions = &scenario_.timeline;
}

ScenarioPlayer::~ScenarioPlayer() = default;

bool ScenarioPlayer::finished() const {
  return top_->done();
}

std::optional<std::string> ScenarioPlayer::takeKey() {
  if (keys_taken_ >= keys_.size()) return std::nullopt;
  return keys_[keys_taken_++].first;
}

Eigen::Vector3d ScenarioPlayer::objectWorld(const std::string& name) const {
  const auto* o = scenario_.object(name);
  if (o == nullptr) throw Error("scenario: no object named '" + name + "'");
  return robot_.world().bodyPose(o->body).translation();
}

bool ScenarioPlayer::playing(const std::string& name) const {
  const auto it = playing_.find(name);
  return it != playing_.end() && it->second;
}

bool ScenarioPlayer::visible(const std::string& name) const {
  const auto& w = robot_.world();
  const Eigen::Vector3d pc = w.cameraPose("left").inverse() * objectWorld(name);
  if (!(pc.z() > 0.0)) return false;
  const double ty = std::tan(w.cameraFovy("left") / 2);
  const double tx = ty * robot_.config().image_width / robot_.config().image_height;
  return std::abs(pc.x() / pc.z()) < tx && std::abs(pc.y() / pc.z()) < ty;
}

double ScenarioPlayer::latestEndS() const {
  const auto& actions = *top_->actions;
  const double now = robot_.now();
  if (top_->done()) return now;
  const std::size_t i = top_->next;
  const double before = i == 0 ? 0.0 : actions[i - 1].latest_end_s;
  const double began = top_->state.start >= 0.0 ? top_->state.start : now;
  return began + scenario_.timelineBoundS() - before;
}

void ScenarioPlayer::update(const LoopView* view) {
  const double t = robot_.now();
  // Sounds switched by `play` with an offset or a duration, as they come due.
  for (auto it = scheduled_.begin(); it != scheduled_.end();) {
    if (std::get<0>(*it) <= t + 1e-9) {
      playing_[std::get<1>(*it)] = std::get<2>(*it);
      it = scheduled_.erase(it);
    } else {
      ++it;
    }
  }
  run(*top_, t, view);
}

bool ScenarioPlayer::run(Sequence& seq, double t, const LoopView* view) {
  auto& w = robot_.world();
  const auto& rf = w.reportFrame();
  const auto bodyOf = [&](const std::string& object) { return scenario_.object(object)->body; };
  const auto rotationOf = [&](const std::string& object) {
    return objectRotation(orientation_[object], objectWorld(object),
                          w.bodyPose("head").translation());
  };
  // One step of a move or a turn at t; true when it has arrived.
  const auto moveStep = [&](const ScenarioAction& a, ActionState& st) {
    if (st.start < 0.0) {
      st.start = st.leg_start = t;
      st.leg_from = objectWorld(a.object);
    }
    const Eigen::Vector3d head = w.bodyPose("head").translation();
    while (true) {
      const MoveLeg& leg = a.path[st.leg];
      const Eigen::Vector3d target =
          leg.relative
              ? Eigen::Vector3d(st.leg_from + rf.worldFromReportRotation() * leg.target_cm / 100.0)
              : rf.toWorldFromCm(leg.target_cm);
      const double dist = (target - st.leg_from).norm();
      const double elapsed = t - st.leg_start;
      const double s = dist > 0.0 ? std::min(1.0, elapsed * leg.speed_cm_s / 100.0 / dist) : 1.0;
      const Eigen::Vector3d p = st.leg_from + s * (target - st.leg_from);
      w.setMocapPose(bodyOf(a.object), p, objectRotation(orientation_[a.object], p, head));
      if (s < 1.0) return false;
      if (st.leg + 1 >= a.path.size()) return true;
      // The next leg starts when this one arrived, between ticks.
      st.leg_start += dist / (leg.speed_cm_s / 100.0);
      st.leg_from = target;
      ++st.leg;
    }
  };
  const auto turnStep = [&](const ScenarioAction& a, ActionState& st) {
    const Eigen::Vector3d p = objectWorld(a.object);
    const Eigen::Vector3d head = w.bodyPose("head").translation();
    if (st.start < 0.0) {
      st.start = t;
      st.turn_from = rotationOf(a.object);
      ObjectOrientation to = a.turn;
      if (a.turn_relative) {
        const auto& now = orientation_[a.object];
        to = {now.yaw_deg + a.turn.yaw_deg, now.pitch_deg + a.turn.pitch_deg,
              now.roll_deg + a.turn.roll_deg, false};
      } else if (a.turn.face_robot) {
        to.roll_deg = orientation_[a.object].roll_deg;
      }
      st.turn_angles = to;
      st.turn_to = objectRotation(to, p, head);
    }
    const double angle = robot::radToDeg(st.turn_from.angularDistance(st.turn_to));
    const double s = angle > 1e-9 ? std::min(1.0, (t - st.start) * a.speed_deg_s / angle) : 1.0;
    w.setMocapPose(bodyOf(a.object), p, st.turn_from.slerp(s, st.turn_to));
    if (s < 1.0) return false;
    orientation_[a.object] = st.turn_angles;
    return true;
  };
  // One step of the action at the front of seq; true when it is done.
  const auto step = [&](const ScenarioAction& a, ActionState& st) -> bool {
    if (st.start < 0.0 && a.kind != ScenarioAction::Kind::kMove &&
        a.kind != ScenarioAction::Kind::kTurn)
      st.start = t;
    const double elapsed = t - st.start;
    switch (a.kind) {
      case ScenarioAction::Kind::kKey:
        keys_.emplace_back(a.key, t);
        return true;
      case ScenarioAction::Kind::kWait:
        return elapsed >= a.seconds - 1e-9;
      case ScenarioAction::Kind::kWaitSettled:
        if (w.isMoving()) {
          st.still_since = -1.0;
        } else if (st.still_since < 0.0) {
          st.still_since = t;
        }
        if (elapsed >= a.seconds) return true;  // timeout: the timeline goes on
        return st.still_since >= 0.0 && t - st.still_since >= a.min_still_s - 1e-9;
      case ScenarioAction::Kind::kWaitUntil: {
        if (elapsed == 0.0 && view != nullptr) {
          st.onsets_at_start = view->onsets;
          for (const auto& c : a.conditions) {
            if (c.kind != WaitCondition::Kind::kOnset || c.object.empty()) continue;
            const auto it = view->onsets_by_object.find(c.object);
            st.object_onsets_at_start = it == view->onsets_by_object.end() ? 0 : it->second;
          }
        }
        if (w.isMoving()) {
          st.still_since = -1.0;
        } else if (st.still_since < 0.0) {
          st.still_since = t;
        }
        bool all = true;
        std::string waiting;
        for (const auto& c : a.conditions) {
          bool holds = false;
          switch (c.kind) {
            case WaitCondition::Kind::kFocus:
              holds = view != nullptr && view->focus == c.object;
              break;
            case WaitCondition::Kind::kFocusLeaves:
              holds = view != nullptr && view->focus != c.object;
              break;
            case WaitCondition::Kind::kSettled:
              holds = st.still_since >= 0.0 && t - st.still_since >= c.value - 1e-9;
              break;
            case WaitCondition::Kind::kVisible:
              holds = visible(c.object);
              break;
            case WaitCondition::Kind::kOnset:
              if (view != nullptr && c.object.empty()) {
                holds = view->onsets > st.onsets_at_start;
              } else if (view != nullptr) {
                const auto it = view->onsets_by_object.find(c.object);
                holds =
                    it != view->onsets_by_object.end() && it->second > st.object_onsets_at_start;
              }
              break;
            case WaitCondition::Kind::kTime:
              holds = t >= c.value - 1e-9;
              break;
          }
          if (!holds) {
            all = false;
            waiting += (waiting.empty() ? "" : ", ") + describe(c);
          }
        }
        if (all) return true;
        if (elapsed >= a.seconds - 1e-9) {
          failures_.push_back(scenario_.file.string() + ":" + std::to_string(a.line) + ": " +
                              a.field + ": timed out after " + fmt(a.seconds) +
                              " s (t = " + fmt(t) + " s) waiting for " + waiting);
          return true;  // the timeline goes on; the run fails its timeline check
        }
        return false;
      }
      case ScenarioAction::Kind::kMove:
      case ScenarioAction::Kind::kTurn:
        if (!a.blocking) {
          background_.push_back({&a, {}});
          Background& b = background_.back();
          if (a.kind == ScenarioAction::Kind::kMove) {
            (void)moveStep(a, b.state);
          } else {
            (void)turnStep(a, b.state);
          }
          return true;
        }
        return a.kind == ScenarioAction::Kind::kMove ? moveStep(a, st) : turnStep(a, st);
      case ScenarioAction::Kind::kPlay:
      case ScenarioAction::Kind::kStop: {
        const bool on = a.kind == ScenarioAction::Kind::kPlay;
        if (a.after_s > 0.0 || a.for_s > 0.0) {
          const double from = t + a.after_s;
          robot_.acoustics().setSourceActive(a.object, true, from);
          if (a.after_s > 0.0) {
            scheduled_.emplace_back(from, a.object, true);
          } else {
            playing_[a.object] = true;
          }
          if (a.for_s > 0.0) {
            robot_.acoustics().setSourceActive(a.object, false, from + a.for_s);
            scheduled_.emplace_back(from + a.for_s, a.object, false);
          }
          return true;
        }
        robot_.acoustics().setSourceActive(a.object, on, t);
        playing_[a.object] = on;
        return true;
      }
      case ScenarioAction::Kind::kParallel:
        return false;  // run() runs its branches
    }
    return true;
  };

  if (&seq == top_.get()) {  // the background activities, once per update, before the timeline
    for (auto it = background_.begin(); it != background_.end();) {
      const bool done = it->action->kind == ScenarioAction::Kind::kMove
                            ? moveStep(*it->action, it->state)
                            : turnStep(*it->action, it->state);
      it = done ? background_.erase(it) : it + 1;
    }
  }
  while (!seq.done()) {
    const ScenarioAction& a = (*seq.actions)[seq.next];
    if (a.kind == ScenarioAction::Kind::kParallel) {
      if (seq.branches.empty()) {
        for (const auto& b : a.branches) {
          Sequence s;
          s.actions = &b;
          seq.branches.push_back(std::move(s));
        }
      }
      bool all = true;
      for (auto& b : seq.branches) all = run(b, t, view) && all;
      if (!all) return false;
      seq.branches.clear();
    } else if (!step(a, seq.state)) {
      return false;
    }
    ++seq.next;
    seq.state = ActionState{};
  }
  return true;
}

}  // namespace avsa::sim
