#pragma once
// The closed loop (docs/architecture.md, "One tick of the loop") on any robot::RobotIO: sensors ->
// vision and audition
// -> events -> selective attention -> gaze -> motors, in lockstep on the robot's clock.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avsa/attention/attention.hpp"
#include "avsa/attention/gaze.hpp"
#include "avsa/attention/vision_events.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/robot/robot_io.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/stereo.hpp"
#include "avsa/vision/stereo_clusters.hpp"

namespace avsa::attention {

struct LoopParameters {
  double frame_period_s = 0.1;         ///< camera frames (vision events are checked on each)
  double audio_block_s = 0.01;         ///< the loop's tick: audio is read and analysed this often
  double update_period_s = 1.0;        ///< attention is re-evaluated at least this often ("update")
  bool vision = true;                  ///< false: the robot is blind (ablation)
  bool audio = true;                   ///< false: the robot is deaf (ablation)
  double audio_gaze_distance_m = 2.0;  ///< an audio-only target is looked at at this distance
  double regaze_m = 0.01;              ///< a new gaze command when the target moved more than this
  robot::ReportFrame report_frame;
  audio::AuditionParameters audition;
  VisionEventDetector::Parameters vision_events;
};

/// Receives everything the loop does, for logs, reports and videos.
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  /// Every frame; `event` and `perception` are set when it was a vision event.
  virtual void onFrame(const robot::StereoFrame& /*frame*/,
                       const std::optional<std::string>& /*event*/,
                       const vision::StereoPerception* /*perception*/) {}
  virtual void onAudioFrames(const std::vector<audio::AnalysisFrame>& /*frames*/,
                             double /*head_yaw_deg*/) {}
  virtual void onAudioEvent(const audio::AudioEvent& /*e*/, const AuditoryObservation& /*o*/) {}
  virtual void onDecision(const Decision& /*d*/, const AttentionMap& /*map*/) {}
  virtual void onGaze(double /*t*/, const Eigen::Vector3d& /*target_world*/,
                      const robot::GazeCommand& /*command*/) {}
};

/// Wall time spent in each stage of the loop (seconds), for the real-time budget.
struct LoopTimings {
  double physics_s = 0.0;    ///< RobotIO::advance (simulation: physics, acoustic geometry)
  double acoustics_s = 0.0;  ///< RobotIO::readAudio (simulation: the acoustic synthesis)
  double rendering_s = 0.0;  ///< RobotIO::captureStereo
  double vision_s = 0.0;     ///< vision events and stereo perception
  double audition_s = 0.0;
  double attention_s = 0.0;  ///< attention rounds and gaze commands
  [[nodiscard]] double total() const {
    return physics_s + acoustics_s + rendering_s + vision_s + audition_s + attention_s;
  }
};

class AttentionLoop {
 public:
  AttentionLoop(robot::RobotIO& robot, SelectiveAttention& attention, GazeController gaze,
                LoopParameters params, LoopObserver* observer = nullptr);

  /// One tick: the robot advances by audio_block_s; audio is analysed; at frame times a stereo
  /// frame is captured and checked for a vision event (and then perceived); an attention round
  /// runs at every event and at least every update_period_s; the focus becomes a gaze command.
  void tick();
  /// Ends the audio stream (open sounds get their offsets) and runs a last round.
  void finish();

  [[nodiscard]] const audio::Audition& audition() const { return audition_; }
  [[nodiscard]] const LoopParameters& parameters() const { return p_; }
  [[nodiscard]] int visionEvents() const { return vision_events_; }
  [[nodiscard]] int audioEvents() const { return audio_events_; }
  [[nodiscard]] const LoopTimings& timings() const { return timings_; }

 private:
  void round(double t, std::vector<VisualObservation> vision,
             std::vector<AuditoryObservation> audio, const std::string& trigger);
  void gazeAtFocus(double t);
  [[nodiscard]] double headYawDeg() const;
  std::vector<AuditoryObservation> audioObservations(const std::vector<audio::AudioEvent>& events);

  robot::RobotIO& robot_;
  SelectiveAttention& attention_;
  GazeController gaze_;
  LoopParameters p_;
  LoopObserver* observer_;
  vision::StereoClusterPerception vision_;
  audio::Audition audition_;
  VisionEventDetector detector_;
  double next_frame_t_ = 0.0;
  double last_round_t_ = -1e9;
  std::optional<Eigen::Vector3d> gaze_target_;
  double gaze_elevation_deg_ = 0.0;
  int vision_events_ = 0;
  int audio_events_ = 0;
  LoopTimings timings_;
};

}  // namespace avsa::attention
