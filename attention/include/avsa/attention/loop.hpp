#pragma once
// The closed loop of DESIGN.md section 1 on any robot::RobotIO: sensors -> vision and audition
// -> events -> selective attention -> gaze -> motors, in lockstep on the robot's clock.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avsa/attention/attention.hpp"
#include "avsa/attention/gaze.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/robot/robot_io.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::attention {

/// What vision makes of one stereo frame: both images' graphs, their closed corner polygons
/// (the visual clusters), the clusters paired by stereo graph matching, and one observation
/// per left cluster.
struct StereoPerception {
  robot::Timestamp t = 0.0;  ///< the frame's time
  vision::ExtractedGraph left_graph;
  vision::ExtractedGraph right_graph;
  std::vector<std::vector<cv::Point2d>> left_polygons;
  std::vector<std::vector<cv::Point2d>> right_polygons;
  std::vector<vision::StereoObject> stereo;  ///< one per left polygon
  std::vector<VisualObservation> observations;
  /// Stereo clusters lying flat on the floor (a shadow, a rug's pattern, a mark): no objects,
  /// left out of observations.
  int on_floor = 0;
  /// Clusters that are their surround darkened alike in every colour channel (cast shadows on
  /// a wall or anywhere else): no objects, left out of observations.
  int cast_shadows = 0;
};

/// A cast shadow is the surface around it with one light blocked: the same colour, darker by
/// one factor in every channel, the other lights and the ambient still there. A cluster whose
/// mean colour inside (2 px in from its sides) is its surround's (3 to 8 px outside) times a
/// factor between min_ratio and max_ratio, in every channel within chroma_tolerance of the
/// others, is taken for one. docs/vision.md, "Cast shadows anywhere", derives the bounds and
/// says what they cost: a neutral object of 50 to 95 % of its background's brightness would be
/// taken for a shadow too.
struct CastShadowTest {
  double min_ratio = 0.5;  ///< 0 turns the test off
  double max_ratio = 0.95;
  double chroma_tolerance = 0.04;  ///< (largest / smallest channel ratio) - 1
  double min_surround = 40.0;      ///< grey levels: darker surrounds give no reliable ratio
};

/// Vision of the loop (Sect. 4 to 6): the cell model on both images, graph extraction, corner
/// polygons, stereo pairing (polygons of the same corner count, by graph matching on the rows of
/// the canonical rig) and triangulation; directions in the report frame. Clusters with a
/// corner within 2 sigma_max of the image border are cut off by it and are dropped, and so are
/// clusters lying flat on the floor (world z = 0, where the robot's base stands): mean corner
/// height within floor_band_m, every corner within twice that, the polygon's plane within 60
/// degrees of horizontal; and cast shadows (CastShadowTest).
class StereoClusterPerception {
 public:
  /// A cluster's mean corner height within this of the floor plane (m): on the floor. 5 cm is
  /// twice the height error of a floor point seen from the head at 3.5 m with 2.5 % of depth
  /// error.
  static constexpr double kFloorBandM = 0.05;

  explicit StereoClusterPerception(vision::CellModelParameters cells = {},
                                   vision::GraphExtractionParameters graph = {},
                                   double floor_band_m = kFloorBandM, CastShadowTest shadows = {});
  StereoPerception perceive(const robot::StereoFrame& frame, const robot::ReportFrame& report);

 private:
  // One front end and graph extractor per camera, so that the two images are processed side
  // by side (each keeps its maps between frames).
  vision::CellModel left_cells_;
  vision::CellModel right_cells_;
  vision::GraphExtractor left_graph_;
  vision::GraphExtractor right_graph_;
  double border_px_;     ///< clusters with a corner this close to the border are cut off: dropped
  double floor_band_m_;  ///< 0: no floor test
  CastShadowTest shadows_;
};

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
                       const StereoPerception* /*perception*/) {}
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
  StereoClusterPerception vision_;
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
