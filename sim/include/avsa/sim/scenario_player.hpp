#pragma once
// The player of a scenario's timeline (docs/scenario-format.md, "timeline").
#include <map>
#include <memory>
#include <tuple>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avsa/sim/scenario.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa::sim {

/// What the loop knows that a timeline may wait for (`wait_until`): the focus of attention and
/// the sound onsets heard so far, in all and by the object attention took each for.
struct LoopView {
  std::optional<std::string> focus;
  int onsets = 0;
  std::map<std::string, int> onsets_by_object;
};

/// The orientation of an object as a rotation of the world (docs/scenario-format.md,
/// "Objects"): yaw about the world's vertical, then pitch about the object's left axis, then
/// roll about its normal, from the orientation that faces the robot at the zero pose; with
/// face_robot, yaw and pitch turn it to face `head_world` from `object_world`.
Eigen::Quaterniond objectRotation(const ObjectOrientation& o, const Eigen::Vector3d& object_world,
                                  const Eigen::Vector3d& head_world);

/// Performs a scenario's timeline on a SimRobot: call update() at every tick of the loop (after
/// the robot advanced). Actions run in order; `wait`, `wait_settled`, `wait_until` and the
/// moves and turns that wait hold their sequence; `parallel` runs its branches side by side
/// until the last ends; moves and turns with `wait: false` go on in the background.
class ScenarioPlayer {
 public:
  /// Places the objects at their start positions and orientations, puts the robot in its start
  /// pose and registers the sounds (silent).
  ScenarioPlayer(const Scenario& scenario, SimRobot& robot);
  ~ScenarioPlayer();
  ScenarioPlayer(const ScenarioPlayer&) = delete;
  ScenarioPlayer& operator=(const ScenarioPlayer&) = delete;

  /// Performs the actions due at the robot's current time; `view` (may be null: every focus and
  /// onset condition waits) is what the loop knows.
  void update(const LoopView* view = nullptr);
  /// The top-level timeline has ended (background moves may still run).
  [[nodiscard]] bool finished() const;
  /// The key timestamps reached so far: label and simulated time.
  [[nodiscard]] const std::vector<std::pair<std::string, double>>& keys() const { return keys_; }
  /// The next key reached and not yet taken (call until empty: one update may reach several).
  [[nodiscard]] std::optional<std::string> takeKey();
  /// Ground truth: an object's centre in the world frame now.
  [[nodiscard]] Eigen::Vector3d objectWorld(const std::string& name) const;
  /// Whether an object's sound plays now.
  [[nodiscard]] bool playing(const std::string& name) const;
  /// What went wrong in the timeline (a `wait_until` that timed out), one line each naming the
  /// file, line and field.
  [[nodiscard]] const std::vector<std::string>& failures() const { return failures_; }
  /// The latest simulated time the timeline can end, as far as it has come: when the action in
  /// progress began plus the bound of it and the rest (Scenario::timelineBoundS; waits met
  /// early bring it forward). For a progress line's total.
  [[nodiscard]] double latestEndS() const;
  /// Whether an object's centre projects inside the left camera's image now.
  [[nodiscard]] bool visible(const std::string& name) const;
  /// Sound sources for SimRobotConfig (one per object with a sound, silent until played).
  static std::vector<SoundSource> sounds(const Scenario& scenario);

 private:
  struct Sequence;
  struct Background;
  /// Runs the sequence's actions due at t; true when it has ended.
  bool run(Sequence& seq, double t, const LoopView* view);

  const Scenario& scenario_;
  SimRobot& robot_;
  std::unique_ptr<Sequence> top_;
  std::vector<Background> background_;
  std::map<std::string, bool> playing_;
  std::map<std::string, ObjectOrientation> orientation_;  ///< each object's angles now
  std::vector<std::tuple<double, std::string, bool>> scheduled_;  ///< (t, object, on) to come
  std::vector<std::pair<std::string, double>> keys_;
  std::size_t keys_taken_ = 0;
  std::vector<std::string> failures_;
};

}  // namespace avsa::sim
