#pragma once
// The closed loop as a reinforcement-learning environment (the Python module's avsa.Env): a
// scenario's timeline in simulation, the paper's perception and attention running as the
// robot's cognition, and the gaze chosen from outside. Each step applies a gaze action, then
// runs the loop for step_s of simulated time; the attention's own gaze commands are not sent to
// the motors but collected as `paper_action`, which the paper's policy applies.
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "avsa/experiment/run.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::experiment {

/// The seven gaze fields of robot::GazeCommand, in this order, as the action vector.
inline constexpr int kActionSize = 7;
inline constexpr std::array<const char*, kActionSize> kActionNames = {
    "body_yaw", "neck_pan", "neck_tilt", "neck_roll", "camera_pan", "camera_tilt", "zoom"};

struct EnvironmentOptions {
  RunOptions run;             ///< seed, size, frame rate, ablations, every_frame (as avsa run)
  double step_s = 0.0;        ///< simulated time per step; 0: the scenario's camera frame period
  int max_steps = 0;          ///< 0: no limit; else the episode is truncated after this many
  double max_sim_s = 3600.0;  ///< truncated beyond this simulated time (avsa run's guard)
  bool view = false;          ///< compose the live view's picture at every frame (`view`)
};

/// Ground truth of one scenario object at the end of a step.
struct ObjectTruth {
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  ///< centre, world frame (m)
  bool playing = false;                             ///< its sound plays now
  bool in_view = false;                             ///< its centre projects inside the left image
  double off_axis_deg = 180.0;  ///< angle between the left optical axis and its centre
};

struct EnvironmentStep {
  double t = 0.0;            ///< simulated time at the end of the step
  robot::StereoFrame frame;  ///< the latest stereo frame (captured in this step or before)
  bool new_frame = false;    ///< the frame was captured in this step
  /// Every sample the loop read in this step, interleaved (frames x 4 channels).
  std::vector<float> audio;
  std::int64_t audio_first_sample = 0;
  robot::JointState joints;
  std::vector<nlohmann::json> events;  ///< audition, vision, attention and key events
  std::optional<std::string> focus;    ///< the attention's focus now
  std::vector<std::pair<std::string, std::optional<std::string>>> keys;  ///< reached, with focus
  /// The gaze the paper's attention commanded in this step (NaN: no command for that field).
  std::array<double, kActionSize> paper_action{};
  std::map<std::string, ObjectTruth> truth;
  std::optional<std::string> last_sounded;  ///< the object whose sound started most recently
  std::optional<std::string> gaze_object;   ///< the in-view object nearest the optical axis
  /// With EnvironmentOptions::view: the live view's latest picture (RGB; empty before the
  /// loop's first frame).
  cv::Mat view;
  bool terminated = false;  ///< the scenario's timeline ended
  bool truncated = false;   ///< max_steps or max_sim_s reached
};

class LoopEnvironment {
 public:
  /// Checks the options (throws avsa::Error naming the option); builds nothing until reset.
  LoopEnvironment(sim::Scenario scenario, EnvironmentOptions options);
  ~LoopEnvironment();
  LoopEnvironment(LoopEnvironment&&) noexcept;
  LoopEnvironment& operator=(LoopEnvironment&&) noexcept;

  /// A new episode (the robot, the scene and the attention rebuilt), with the scenario's seed
  /// or `seed`. The environment is then bound to the calling thread (the renderer's GL context).
  EnvironmentStep reset(std::optional<std::uint64_t> seed = std::nullopt);
  /// Applies `action` (NaN: keep that field's target; others must lie within actionBounds),
  /// then runs the loop for step_s. Throws avsa::Error before reset or after the episode ended.
  EnvironmentStep step(const std::array<double, kActionSize>& action);

  /// Lower and upper bounds of each action field (joint ranges in radians, zoom factor).
  [[nodiscard]] std::array<std::pair<double, double>, kActionSize> actionBounds() const;
  [[nodiscard]] const sim::Scenario& scenario() const { return scenario_; }
  [[nodiscard]] double stepSeconds() const;
  [[nodiscard]] int ticksPerStep() const;
  /// The most audio samples (frames of 4 channels) one step reads: ticksPerStep() blocks.
  [[nodiscard]] int samplesPerStep() const;
  /// Each joint's range (radians), in robot::kJointNames order.
  [[nodiscard]] std::array<std::pair<double, double>, robot::kJointCount> jointBounds() const;
  [[nodiscard]] int steps() const;
  /// The focus at every key reached so far (the focus sequence of avsa run's summary).
  [[nodiscard]] std::vector<std::string> focusSequence() const;

 private:
  struct Episode;
  sim::Scenario scenario_;
  EnvironmentOptions options_;
  std::unique_ptr<Episode> episode_;
};

}  // namespace avsa::experiment
