// The closed loop as an environment: the run loop of `avsa run`, with the gaze taken from the
// caller (environment.hpp).
#include "avsa/experiment/environment.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "avsa/attention/loop.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/seed.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/scene_model.hpp"
#include "avsa/sim/sim_robot.hpp"
#include "cognition.hpp"
#include "event_log.hpp"
#include "loop_view.hpp"
#include "view_composer.hpp"

namespace avsa::experiment {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A gaze command's fields in action order (kActionNames), const or not.
template <typename Command>
auto gazeFields(Command& c) {
  return std::array{&c.body_yaw,   &c.neck_pan,    &c.neck_tilt, &c.neck_roll,
                    &c.camera_pan, &c.camera_tilt, &c.zoom};
}

/// The simulated robot as the loop sees it, except that motor commands are collected (the
/// paper's proposal) instead of sent; what the loop reads in a step is kept for the observation.
class GatedRobot final : public robot::RobotIO {
 public:
  explicit GatedRobot(sim::SimRobot& robot) : robot_(robot) { proposed_.fill(kNaN); }

  robot::StereoFrame captureStereo() override {
    auto f = robot_.captureStereo();
    frame_ = f;
    new_frame_ = true;
    return f;
  }
  void command(const robot::GazeCommand& c) override {
    const auto fields = gazeFields(c);
    for (std::size_t k = 0; k < kActionSize; ++k) {
      if (*fields[k]) proposed_[k] = **fields[k];
    }
  }
  [[nodiscard]] robot::JointState jointState() const override { return robot_.jointState(); }
  [[nodiscard]] robot::Timestamp now() const override { return robot_.now(); }
  void advance(double seconds) override { robot_.advance(seconds); }
  robot::AudioBlock readAudio() override {
    auto b = robot_.readAudio();
    if (audio_.empty()) audio_first_ = b.first_sample;
    const std::size_t n = b.frames();
    const std::size_t at = audio_.size();
    audio_.resize(at + 4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 4; ++c) audio_[at + 4 * i + c] = b.channels[c][i];
    }
    return b;
  }

  /// Starts a step: the proposal and the audio of the last one are handed out and cleared.
  void startStep() {
    proposed_.fill(kNaN);
    audio_.clear();
    new_frame_ = false;
  }
  void setFrame(robot::StereoFrame f) { frame_ = std::move(f); }
  [[nodiscard]] const std::array<double, kActionSize>& proposed() const { return proposed_; }
  std::vector<float> takeAudio() { return std::move(audio_); }
  [[nodiscard]] std::int64_t audioFirst() const { return audio_first_; }
  [[nodiscard]] const robot::StereoFrame& frame() const { return frame_; }
  [[nodiscard]] bool newFrame() const { return new_frame_; }

 private:
  sim::SimRobot& robot_;
  std::array<double, kActionSize> proposed_{};
  std::vector<float> audio_;
  std::int64_t audio_first_ = 0;
  robot::StereoFrame frame_;
  bool new_frame_ = false;
};

robot::Joint actionJoint(int i) {
  static constexpr std::array<robot::Joint, kActionSize - 1> joints = {
      robot::Joint::kBodyYaw,  robot::Joint::kNeckPan,    robot::Joint::kNeckTilt,
      robot::Joint::kNeckRoll, robot::Joint::kCamLeftPan, robot::Joint::kCamLeftTilt};
  return joints[static_cast<std::size_t>(i)];
}

std::array<std::pair<double, double>, kActionSize> boundsOf(const sim::World& world) {
  std::array<std::pair<double, double>, kActionSize> b{};
  for (int i = 0; i + 1 < kActionSize; ++i) {
    const auto& j = world.joint(actionJoint(i));
    b[static_cast<std::size_t>(i)] = {j.lower, j.upper};
  }
  b[kActionSize - 1] = {1.0, world.zoomMax()};
  return b;
}

}  // namespace

struct LoopEnvironment::Episode {
  explicit Episode(const sim::Scenario& s, const EnvironmentOptions& o)
      : scenario(s),
        robot([&] {
          auto cfg = scenario.robot;
          cfg.sounds = sim::ScenarioPlayer::sounds(scenario);
          const sim::SceneModel scene(scenario);  // a generated copy lives only while it loads
          return std::make_unique<sim::SimRobot>(scene.path(), cfg);
        }()),
        player(scenario, *robot),
        gated(*robot),
        collector([this](nlohmann::json line) { step_events.push_back(std::move(line)); }),
        view(o.view ? std::optional<ViewComposer>(std::in_place, scenario, player, *robot)
                    : std::nullopt),
        observers(view ? std::vector<attention::LoopObserver*>{&collector, &tracker, &*view}
                       : std::vector<attention::LoopObserver*>{&collector, &tracker}),
        cognition(scenario, gated, loopParameters(scenario, robot->world().reportFrame(), o.run),
                  &observers),
        bounds(boundsOf(robot->world())) {}

  sim::Scenario scenario;  ///< the episode's copy (its seed); the player keeps a reference
  std::unique_ptr<sim::SimRobot> robot;
  sim::ScenarioPlayer player;
  GatedRobot gated;
  std::vector<nlohmann::json> step_events;  ///< the events of the step under way
  events::EventLog collector;
  LoopViewTracker tracker;
  std::optional<ViewComposer> view;  ///< the live view's picture (render_mode "human")
  ObserverFanOut observers;
  Cognition cognition;
  std::array<std::pair<double, double>, kActionSize> bounds;
  std::vector<std::string> focus_sequence;
  std::map<std::string, bool> was_playing;
  std::optional<std::string> last_sounded;
  int steps = 0;
  bool done = false;
};

LoopEnvironment::LoopEnvironment(sim::Scenario scenario, EnvironmentOptions options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  applyRunOptions(scenario_, options_.run);
  warnIfImagesTooSmall(scenario_);
  if (!(options_.step_s >= 0.0 && options_.step_s <= 10.0))
    throw Error("step_s " + std::to_string(options_.step_s) +
                ": expected 0 (the frame period) to 10 seconds");
  if (options_.step_s > 0.0 && options_.step_s < scenario_.audio_block_s - 1e-12)
    throw Error("step_s " + std::to_string(options_.step_s) +
                ": expected at least the scenario's audio block (" +
                std::to_string(scenario_.audio_block_s) + " s)");
  if (options_.max_steps < 0)
    throw Error("max_steps " + std::to_string(options_.max_steps) + ": expected 0 or more");
  if (!(options_.max_sim_s > 0.0 && options_.max_sim_s <= 3600.0))
    throw Error("max_sim_s: expected more than 0 and at most 3600 seconds");
}

LoopEnvironment::~LoopEnvironment() = default;
LoopEnvironment::LoopEnvironment(LoopEnvironment&&) noexcept = default;
LoopEnvironment& LoopEnvironment::operator=(LoopEnvironment&&) noexcept = default;

double LoopEnvironment::stepSeconds() const {
  return options_.step_s > 0.0 ? options_.step_s : 1.0 / scenario_.frame_rate_hz;
}

int LoopEnvironment::ticksPerStep() const {
  return std::max(1, static_cast<int>(std::lround(stepSeconds() / scenario_.audio_block_s)));
}

int LoopEnvironment::steps() const {
  return episode_ ? episode_->steps : 0;
}

std::vector<std::string> LoopEnvironment::focusSequence() const {
  return episode_ ? episode_->focus_sequence : std::vector<std::string>{};
}

int LoopEnvironment::samplesPerStep() const {
  return ticksPerStep() *
         static_cast<int>(std::lround(scenario_.audio_block_s * robot::AudioBlock::kSampleRate));
}

std::array<std::pair<double, double>, robot::kJointCount> LoopEnvironment::jointBounds() const {
  std::optional<sim::World> local;
  const sim::World* world = nullptr;
  if (episode_) {
    world = &episode_->robot->world();
  } else {
    const sim::SceneModel scene(scenario_);
    local.emplace(scene.path());
    world = &*local;
  }
  std::array<std::pair<double, double>, robot::kJointCount> b{};
  for (int j = 0; j < robot::kJointCount; ++j) {
    const auto& info = world->joint(static_cast<robot::Joint>(j));
    b[static_cast<std::size_t>(j)] = {info.lower, info.upper};
  }
  return b;
}

std::array<std::pair<double, double>, kActionSize> LoopEnvironment::actionBounds() const {
  if (episode_) return episode_->bounds;
  const sim::SceneModel scene(scenario_);
  return boundsOf(sim::World(scene.path()));
}

namespace {

/// Ground truth, the most recently started sound and the object looked at, at the step's end.
void observeTruth(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
                  const sim::World& world, const robot::StereoFrame& frame,
                  std::map<std::string, bool>& was_playing,
                  std::optional<std::string>& last_sounded, EnvironmentStep& s) {
  const Eigen::Isometry3d cam = world.cameraPose("left");
  const auto& k = frame.left.intrinsics;
  double best = 1e9;
  for (const auto& o : scenario.objects) {
    ObjectTruth t;
    t.world = player.objectWorld(o.name);
    t.playing = player.playing(o.name);
    const Eigen::Vector3d pc = cam.inverse() * t.world;
    t.off_axis_deg = std::acos(std::clamp(pc.normalized().z(), -1.0, 1.0)) * 180.0 / M_PI;
    if (pc.z() > 0.0 && k.width > 0) {
      const Eigen::Vector2d uv = k.project(pc);
      t.in_view =
          uv.x() >= -0.5 && uv.x() <= k.width - 0.5 && uv.y() >= -0.5 && uv.y() <= k.height - 0.5;
    }
    if (t.playing && !was_playing[o.name]) last_sounded = o.name;
    was_playing[o.name] = t.playing;
    if (t.in_view && t.off_axis_deg < best) {
      best = t.off_axis_deg;
      s.gaze_object = o.name;
    }
    s.truth[o.name] = t;
  }
  s.last_sounded = last_sounded;
}

}  // namespace

EnvironmentStep LoopEnvironment::reset(std::optional<std::uint64_t> seed) {
  sim::Scenario s = scenario_;
  if (seed) {
    if (*seed > kMaxSeed) throw Error("seed: expected a whole number from 0 to 2^53");
    s.seed = *seed;
    s.robot.acoustics.seed = *seed;
  }
  episode_.reset();  // the old robot and its GL context go first
  episode_ = std::make_unique<Episode>(s, options_);
  Episode& e = *episode_;
  EnvironmentStep out;
  out.t = e.robot->now();
  // The first observation: the cameras at t = 0 (the loop's own first capture still comes at
  // its first tick, so the episode matches avsa run's).
  e.gated.setFrame(e.robot->captureStereo());
  out.frame = e.gated.frame();
  out.new_frame = true;
  out.joints = e.robot->jointState();
  out.paper_action.fill(kNaN);
  observeTruth(e.scenario, e.player, e.robot->world(), out.frame, e.was_playing, e.last_sounded,
               out);
  return out;
}

EnvironmentStep LoopEnvironment::step(const std::array<double, kActionSize>& action) {
  if (!episode_) throw Error("step: call reset() first");
  Episode& e = *episode_;
  if (e.done) throw Error("step: the episode has ended (terminated or truncated); call reset()");
  robot::GazeCommand cmd;
  const auto fields = gazeFields(cmd);
  bool any = false;
  for (std::size_t i = 0; i < kActionSize; ++i) {
    const double v = action[i];
    if (std::isnan(v)) continue;
    const auto [lo, hi] = e.bounds[i];
    if (!(v >= lo - 1e-9 && v <= hi + 1e-9))
      throw Error(std::string("action[") + std::to_string(i) + "] (" + kActionNames[i] +
                  "): " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
    *fields[i] = v;
    any = true;
  }
  if (any) e.robot->command(cmd);

  e.gated.startStep();
  e.step_events.clear();
  EnvironmentStep out;
  const int ticks = ticksPerStep();
  for (int i = 0; i < ticks; ++i) {
    // The order of avsa run's loop: the timeline, its keys, its end, then one tick.
    e.player.update(&e.tracker.view());
    while (const auto k = e.player.takeKey()) {
      const auto f = e.cognition.focus();
      e.focus_sequence.push_back(f.value_or(""));
      out.keys.emplace_back(*k, f);
      e.step_events.push_back(events::key(e.robot->now(), *k, f));
    }
    if (e.player.finished()) {
      e.cognition.loop().finish();
      out.terminated = true;
      break;
    }
    if (e.robot->now() > options_.max_sim_s) {
      out.truncated = true;
      break;
    }
    e.cognition.loop().tick();
  }
  ++e.steps;
  if (!out.terminated && options_.max_steps > 0 && e.steps >= options_.max_steps)
    out.truncated = true;
  e.done = out.terminated || out.truncated;

  out.t = e.robot->now();
  out.frame = e.gated.frame();
  out.new_frame = e.gated.newFrame();
  out.audio_first_sample = e.gated.audioFirst();
  out.audio = e.gated.takeAudio();
  out.joints = e.robot->jointState();
  out.events = std::move(e.step_events);
  e.step_events.clear();
  out.focus = e.cognition.focus();
  out.paper_action = e.gated.proposed();
  if (e.view) out.view = e.view->last();
  observeTruth(e.scenario, e.player, e.robot->world(), out.frame, e.was_playing, e.last_sounded,
               out);
  return out;
}

}  // namespace avsa::experiment
