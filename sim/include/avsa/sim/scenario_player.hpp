#pragma once
// The player of a scenario's timeline (docs/scenario-format.md, "timeline").
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "avsa/sim/scenario.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa::sim {

/// Performs a scenario's timeline on a SimRobot: call update() at every tick of the loop (after
/// the robot advanced); actions run in order, `wait` and `wait_settled` hold the timeline,
/// moves run at their speed until they arrive.
class ScenarioPlayer {
 public:
  /// Places the objects at their start positions and registers their sounds (silent).
  ScenarioPlayer(const Scenario& scenario, SimRobot& robot);

  /// Performs the actions due at the robot's current time.
  void update();
  [[nodiscard]] bool finished() const { return next_ >= scenario_.timeline.size(); }
  /// The key timestamps reached so far: label and simulated time.
  [[nodiscard]] const std::vector<std::pair<std::string, double>>& keys() const { return keys_; }
  /// A key was reached in the last update().
  [[nodiscard]] std::optional<std::string> takeKey();
  /// Ground truth: an object's centre in the world frame now.
  [[nodiscard]] Eigen::Vector3d objectWorld(const std::string& name) const;
  /// Whether an object's sound plays now.
  [[nodiscard]] bool playing(const std::string& name) const;
  /// Sound sources for SimRobotConfig (one per object with a sound, silent until played).
  static std::vector<SoundSource> sounds(const Scenario& scenario);

 private:
  bool step(const ScenarioAction& a, double t);  ///< true when the action is done

  const Scenario& scenario_;
  SimRobot& robot_;
  std::size_t next_ = 0;
  double action_start_ = -1.0;
  double still_since_ = -1.0;
  Eigen::Vector3d move_from_ = Eigen::Vector3d::Zero();
  std::map<std::string, bool> playing_;
  std::vector<std::pair<std::string, double>> keys_;
  std::optional<std::string> new_key_;
};

}  // namespace avsa::sim
