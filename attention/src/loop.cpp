#include "avsa/attention/loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace avsa::attention {
namespace {

using robot::Joint;

/// Adds the wall time of its scope to a counter.
class StageTimer {
 public:
  explicit StageTimer(double& sink) : sink_(sink), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& sink_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

AttentionLoop::AttentionLoop(robot::RobotIO& robot, SelectiveAttention& attention,
                             GazeController gaze, LoopParameters params, LoopObserver* observer)
    : robot_(robot),
      attention_(attention),
      gaze_(gaze),
      p_(params),
      observer_(observer),
      audition_(params.audition),
      detector_(params.vision_events) {
  next_frame_t_ = robot_.now();
}

double AttentionLoop::headYawDeg() const {
  const auto q = robot_.jointState();
  return robot::radToDeg(q[Joint::kBodyYaw] + q[Joint::kNeckPan]);
}

std::vector<AuditoryObservation> AttentionLoop::audioObservations(
    const std::vector<audio::AudioEvent>& events) {
  std::vector<AuditoryObservation> out;
  // Audition has each direction sample in the world frame already (fed with the yaw); the
  // yaw now is only the fallback of an event without one.
  const double yaw = headYawDeg();
  for (const auto& e : events) {
    const auto& tracks = audition_.tracks();
    const auto it = std::find_if(tracks.begin(), tracks.end(),
                                 [&](const audio::PitchTrack& k) { return k.id == e.track; });
    if (it == tracks.end()) continue;
    out.push_back(fromAudioEvent(e, *it, yaw));
    ++audio_events_;
    if (observer_ != nullptr) observer_->onAudioEvent(e, out.back());
  }
  return out;
}

void AttentionLoop::tick() {
  {
    StageTimer timer(timings_.physics_s);
    robot_.advance(p_.audio_block_s);
  }
  const double t = robot_.now();
  std::vector<AuditoryObservation> heard;
  robot::AudioBlock block;
  {
    // Read even when deaf (the --no-audio ablation): what is not read would pile up in the
    // device's buffer or the simulator's history for the rest of the run.
    StageTimer timer(timings_.acoustics_s);
    block = robot_.readAudio();
  }
  if (p_.audio) {
    StageTimer timer(timings_.audition_s);
    const bool moving = robot_.jointState().anyMoving();
    const auto frames = audition_.feed(block, moving, headYawDeg());
    if (observer_ != nullptr && !frames.empty()) observer_->onAudioFrames(frames, headYawDeg());
    heard = audioObservations(audition_.takeEvents());
  }
  std::vector<VisualObservation> seen;
  std::optional<std::string> vision_event;
  if (t + 1e-9 >= next_frame_t_) {
    next_frame_t_ += p_.frame_period_s;
    robot::StereoFrame frame;
    {
      StageTimer timer(timings_.rendering_s);
      frame = robot_.captureStereo();
    }
    std::optional<vision::StereoPerception> perception;
    if (p_.vision) {
      StageTimer timer(timings_.vision_s);
      vision_event = detector_.update(frame.left.rgb, robot_.jointState().anyMoving());
      if (vision_event) {
        ++vision_events_;
        perception = vision_.perceive(frame, p_.report_frame);
        seen = perception->observations;
      }
    }
    if (observer_ != nullptr)
      observer_->onFrame(frame, vision_event, perception ? &*perception : nullptr);
  }
  if (vision_event || !heard.empty()) {
    round(t, std::move(seen), std::move(heard),
          vision_event ? "vision: " + *vision_event : std::string("audio"));
  } else if (t - last_round_t_ >= p_.update_period_s - 1e-9) {
    round(t, {}, {}, "update");
  }
}

void AttentionLoop::finish() {
  if (!p_.audio) return;
  audition_.finish();
  auto heard = audioObservations(audition_.takeEvents());
  if (!heard.empty()) round(robot_.now(), {}, std::move(heard), "audio");
}

void AttentionLoop::round(double t, std::vector<VisualObservation> vision,
                          std::vector<AuditoryObservation> audio, const std::string& trigger) {
  last_round_t_ = t;
  StageTimer timer(timings_.attention_s);
  const Decision d = attention_.process(t, vision, audio, trigger);
  if (observer_ != nullptr) observer_->onDecision(d, attention_.map());
  gazeAtFocus(t);
}

void AttentionLoop::gazeAtFocus(double t) {
  const auto& map = attention_.map();
  if (!map.focus_key) return;
  const MapObject* o = map.byKey(*map.focus_key);
  Eigen::Vector3d target;
  if (o->localised_by_vision) {
    target = o->center_world;
  } else {  // heard only: its azimuth at the elevation the robot looks at now
    const auto dir = robot::directionFromAngles({o->azimuth_deg, gaze_elevation_deg_});
    target = p_.report_frame.toWorld(p_.audio_gaze_distance_m * dir);
  }
  if (gaze_target_ && (target - *gaze_target_).norm() <= p_.regaze_m) return;
  gaze_target_ = target;
  gaze_elevation_deg_ = robot::attentionAngles(p_.report_frame.fromWorld(target)).v_deg;
  const auto cmd = gaze_.lookAt(target, robot_.jointState());
  robot_.command(cmd);
  if (observer_ != nullptr) observer_->onGaze(t, target, cmd);
}

}  // namespace avsa::attention
