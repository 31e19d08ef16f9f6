// The scenario's timeline performed on the simulated robot, in lockstep with the loop.
#include "avsa/sim/scenario_player.hpp"

#include <algorithm>
#include <cmath>

#include "avsa/common/error.hpp"

namespace avsa::sim {

std::vector<SoundSource> ScenarioPlayer::sounds(const Scenario& scenario) {
  std::vector<SoundSource> out;
  for (const auto& o : scenario.objects) {
    if (o.sound) out.push_back(*o.sound);
  }
  return out;
}

ScenarioPlayer::ScenarioPlayer(const Scenario& scenario, SimRobot& robot)
    : scenario_(scenario), robot_(robot) {
  auto& w = robot_.world();
  for (const auto& o : scenario_.objects) {
    try {
      w.setMocapPose(o.body, w.reportFrame().toWorldFromCm(o.position_cm));
    } catch (const Error& e) {
      throw Error(scenario_.file.string() + ": objects." + o.name + ".body: " + e.what());
    }
    playing_[o.name] = false;
  }
  robot_.acoustics().capture(w);
}

std::optional<std::string> ScenarioPlayer::takeKey() {
  auto k = std::move(new_key_);
  new_key_.reset();
  return k;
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

void ScenarioPlayer::update() {
  const double t = robot_.now();
  while (!finished()) {
    const auto& a = scenario_.timeline[next_];
    if (action_start_ < 0.0) {
      action_start_ = t;
      if (a.kind == ScenarioAction::Kind::kMove) move_from_ = objectWorld(a.object);
    }
    if (!step(a, t)) return;
    ++next_;
    action_start_ = -1.0;
    still_since_ = -1.0;
  }
}

bool ScenarioPlayer::step(const ScenarioAction& a, double t) {
  auto& w = robot_.world();
  const double elapsed = t - action_start_;
  switch (a.kind) {
    case ScenarioAction::Kind::kKey:
      keys_.emplace_back(a.key, t);
      new_key_ = a.key;
      return true;
    case ScenarioAction::Kind::kWait:
      return elapsed >= a.seconds - 1e-9;
    case ScenarioAction::Kind::kWaitSettled:
      if (w.isMoving()) {
        still_since_ = -1.0;
      } else if (still_since_ < 0.0) {
        still_since_ = t;
      }
      if (elapsed >= a.seconds) return true;  // timeout: the timeline goes on
      return still_since_ >= 0.0 && t - still_since_ >= a.min_still_s - 1e-9;
    case ScenarioAction::Kind::kMove: {
      const auto& rf = w.reportFrame();
      const Eigen::Vector3d target =
          a.relative
              ? Eigen::Vector3d(move_from_ + rf.worldFromReportRotation() * a.target_cm / 100.0)
              : rf.toWorldFromCm(a.target_cm);
      const double dist = (target - move_from_).norm();
      const double s = dist > 0.0 ? std::min(1.0, elapsed * a.speed_cm_s / 100.0 / dist) : 1.0;
      w.setMocapPose(scenario_.object(a.object)->body, move_from_ + s * (target - move_from_));
      return s >= 1.0;
    }
    case ScenarioAction::Kind::kPlay:
    case ScenarioAction::Kind::kStop: {
      const bool on = a.kind == ScenarioAction::Kind::kPlay;
      robot_.acoustics().setSourceActive(a.object, on, t);
      playing_[a.object] = on;
      return true;
    }
  }
  return true;
}

}  // namespace avsa::sim
