#pragma once
// Selective attention (Sect. 2, 8.2 to 8.4; Figs. 2, 9, 10): features from vision and audition
// are evaluated against the map (inhibition), recognised with the knowledge base (or learned by
// asking a teacher), fused into map objects, and the focus of attention is chosen by an
// evaluation function over the time in the map and the time as centre of attention.
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "avsa/attention/knowledge.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/vision/graph_matching.hpp"

namespace avsa::attention {

/// A visual cluster (an object candidate) at a vision event.
struct VisualObservation {
  robot::Timestamp t = 0.0;
  std::vector<cv::Point2d> corners_left;        ///< image corners, pixels (x right, y down)
  std::vector<cv::Point2d> corners_right;       ///< empty when the right camera does not see it
  std::optional<Eigen::Vector3d> center_world;  ///< from stereo; empty without depth
  /// Covariance of center_world (m^2, vision::StereoNoise); empty: an isotropic default
  /// (AttentionParameters::default_sigma_m).
  std::optional<Eigen::Matrix3d> center_covariance;
  robot::AttentionAngles direction;  ///< report-frame azimuth / elevation of its centre (deg)
  cv::Mat crop;                      ///< the cluster's image crop, shown to a teacher
};

/// A sound onset or offset with its pitch and direction.
struct AuditoryObservation {
  robot::Timestamp t = 0.0;
  bool onset = true;   ///< false: offset
  double f0_hz = 0.0;  ///< 0 for a sound without pitch
  std::vector<int> harmonics;
  double azimuth_deg = 0.0;  ///< report-frame azimuth (positive right)
  double confidence = 1.0;
  bool broadband = false;  ///< a sound without pitch (noise, a clap): known by its direction
};

/// An audition event as an observation: the direction goes from the head frame to the report
/// frame with the head's yaw (`head_yaw_deg`, body yaw + neck pan, positive left).
AuditoryObservation fromAudioEvent(const audio::AudioEvent& e, const audio::PitchTrack& track,
                                   double head_yaw_deg);

/// Something the robot cannot evaluate, put to the teacher.
struct Question {
  enum class Kind { kSound, kShape };
  Kind kind = Kind::kSound;
  robot::Timestamp t = 0.0;
  std::string text;
  double f0_hz = 0.0;
  int corners = 0;
  cv::Mat crop;
};

class Teacher {
 public:
  virtual ~Teacher() = default;
  /// The object's name, or nothing if the teacher declines.
  virtual std::optional<std::string> ask(const Question& q) = 0;
};

/// Answers given in advance (the scenario file): for sounds by frequency, for shapes by corner
/// count.
class ScriptedTeacher final : public Teacher {
 public:
  struct Answer {
    Question::Kind kind = Question::Kind::kSound;
    double f0_hz = 0.0;  ///< sounds: matches within 3 %
    int corners = 0;     ///< shapes: matches this corner count
    std::string name;
  };
  explicit ScriptedTeacher(std::vector<Answer> answers) : answers_(std::move(answers)) {}
  std::optional<std::string> ask(const Question& q) override;
  [[nodiscard]] int questionsAsked() const { return asked_; }

 private:
  std::vector<Answer> answers_;
  int asked_ = 0;
};

/// Asks a person on a terminal; the cluster's crop is saved as a PNG for them to look at.
class InteractiveTeacher final : public Teacher {
 public:
  InteractiveTeacher(std::istream& in, std::ostream& out, std::filesystem::path crop_dir)
      : in_(in), out_(out), crop_dir_(std::move(crop_dir)) {}
  std::optional<std::string> ask(const Question& q) override;

 private:
  std::istream& in_;
  std::ostream& out_;
  std::filesystem::path crop_dir_;
  int count_ = 0;
};

/// Never answers: unknown things stay unknown.
class DecliningTeacher final : public Teacher {
 public:
  std::optional<std::string> ask(const Question&) override { return std::nullopt; }
};

/// Recognition of a visual cluster against the knowledge base's shapes.
class ShapeRecognizer {
 public:
  virtual ~ShapeRecognizer() = default;
  /// The matching shape's name, or nothing.
  virtual std::optional<std::string> recognise(const VisualObservation& o,
                                               const KnowledgeBase& kb) = 0;
};

/// Compares the cluster's corner polygon with each shape model by corner count and interior
/// angles (invariant to translation, rotation and scale), within `angle_tolerance_deg`. The
/// graph matcher of the vision issue (Sect. 6) takes its place where it is available.
class PolygonShapeRecognizer final : public ShapeRecognizer {
 public:
  explicit PolygonShapeRecognizer(double angle_tolerance_deg = 15.0) : tol_(angle_tolerance_deg) {}
  std::optional<std::string> recognise(const VisualObservation& o,
                                       const KnowledgeBase& kb) override;
  [[nodiscard]] int calls() const { return calls_; }

 private:
  double tol_;
  int calls_ = 0;
};

/// Recognition by inexact graph matching (Sect. 6, vision::GraphMatcher): the cluster's corners
/// as a closed polygon graph against each shape model's graph, within the match tolerances.
class GraphShapeRecognizer final : public ShapeRecognizer {
 public:
  explicit GraphShapeRecognizer(vision::MatchTolerances tolerances = {}) : tol_(tolerances) {}
  std::optional<std::string> recognise(const VisualObservation& o,
                                       const KnowledgeBase& kb) override;
  [[nodiscard]] int calls() const { return calls_; }

 private:
  vision::MatchTolerances tol_;
  int calls_ = 0;
};

/// One object of the map (Fig. 9).
struct MapObject {
  std::string name;
  int key = 0;
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_world = Eigen::Vector3d::Zero();       ///< centre when it last moved
  Eigen::Matrix3d center_covariance = Eigen::Matrix3d::Zero();  ///< of center_world, m^2
  Eigen::Matrix3d anchor_covariance = Eigen::Matrix3d::Zero();  ///< of anchor_world, m^2
  bool localised_by_vision = false;
  double azimuth_deg = 0.0;  ///< report-frame direction of the centre (or of the sound)
  double elevation_deg = 0.0;
  robot::Timestamp t_recognised = 0.0;    ///< first recognised
  robot::Timestamp t_last_centre = -1.0;  ///< last time it was the centre of attention (-1: never)
  robot::Timestamp t_updated = 0.0;       ///< last update (salience reference)
  double salience = 0.0;                  ///< strong / medium at the last update
  robot::Timestamp centre_since = -1.0;   ///< centre of attention continuously since
  /// Time as the centre accumulated before centre_since since the last update that drew
  /// attention: habituation is kept when the focus moves away and reset by a new stimulus.
  double habituation_s = 0.0;
  struct Vision {
    robot::Timestamp t = 0.0;
    robot::AttentionAngles local;
    std::vector<cv::Point2d> corners_left;
    std::vector<cv::Point2d> corners_right;
  };
  struct Audio {
    robot::Timestamp t = 0.0;  ///< the last onset
    double azimuth_deg = 0.0;
    bool playing = false;
    robot::Timestamp t_offset = -1.0;  ///< the last offset (-1: none yet)
    bool broadband = false;            ///< the last onset was a sound without pitch
  };
  std::optional<Vision> vision;
  std::optional<Audio> audio;
};

struct AttentionMap {
  robot::AttentionAngles focus;  ///< global attention H_alpha, V_alpha (report frame, deg)
  std::optional<int> focus_key;
  std::vector<MapObject> objects;
  [[nodiscard]] const MapObject* find(const std::string& name) const;
  [[nodiscard]] const MapObject* byKey(int key) const;
};

struct AttentionParameters {
  double strong = 1.0;             ///< a new object (Fig. 10 line 8)
  double medium = 0.6;             ///< an object that moved, sounded or was seen again (line 6)
  double weak = 0.2;               ///< the initial centre attention (line 3)
  double salience_decay_s = 30.0;  ///< tau_e: an update's salience fades with this time constant
  double habituation_s = 10.0;     ///< tau_h: attention fades while an object stays the centre
  double fuse_angle_deg = 15.0;    ///< audio and vision of one object agree within this
  double unchanged_px = 2.0;       ///< inhibition: corners within this of the map's are no change
  /// Motion is a statistical test: an object has moved when its stereo centre differs from
  /// where it was when it last drew attention (the anchor) by more than the two localisations'
  /// combined uncertainty allows: d^T (S_new + S_anchor)^-1 d above this chi-square quantile
  /// (3 degrees of freedom, p = 0.999: 16.27). The anchor makes a slow motion add up.
  double motion_gate_chi2 = 16.27;
  /// Seen again at least rest_interval_s later and consistent with the last sighting (the same
  /// statistic below the median of chi-square with 3 degrees of freedom, 2.37), an object is at
  /// rest: not moving now, and the anchor moves there (so that where a motion ended does not
  /// count as motion later, when noise adds to it).
  double rest_gate_chi2 = 2.37;
  double rest_interval_s = 0.3;
  /// The localisation uncertainty (m, per axis) of an observation that carries no covariance.
  double default_sigma_m = 0.02;
  /// An onset of an object that went silent at most this long before, from a direction within
  /// reonset_angle_deg of the silenced sound, is the same sound coming back (a gap: motor noise,
  /// a breath): it plays again but is no new stimulus.
  double reonset_s = 0.5;
  double reonset_angle_deg = 15.0;
  /// The focus moves to another object only when its attention exceeds the focused object's
  /// by this much (hysteresis: two objects of nearly equal value do not alternate).
  double switch_margin = 0.02;
};

/// Something that happened to one object in a round: what may move the focus (docs/attention.md).
struct Stimulus {
  enum class Kind { kNew, kMoved, kOnset, kOffset, kLearned };
  Kind kind = Kind::kNew;
  std::string object;
  int key = 0;
};
[[nodiscard]] std::string toString(Stimulus::Kind k);

/// The outcome of one processing round.
struct Decision {
  robot::Timestamp t = 0.0;
  std::string trigger;
  std::vector<int> changed_keys;
  /// The stimuli of this round; the focus is re-evaluated (Fig. 10 line 9) only when one of
  /// them draws attention (all but an offset): between events, fading values never move it.
  std::vector<Stimulus> stimuli;
  std::optional<std::string> focus;
  /// Set when the focus moved in this round: the stimulus that moved it (the one concerning the
  /// new focus, or else the round's first).
  std::optional<Stimulus> focus_cause;
  nlohmann::json log;  ///< the structured log line (time, trigger, stimuli, rows, focus)
};

class SelectiveAttention {
 public:
  /// `kb_file`: where learned knowledge is persisted (empty: not persisted).
  SelectiveAttention(KnowledgeBase kb, Teacher& teacher, ShapeRecognizer& recognizer,
                     AttentionParameters params = {}, std::filesystem::path kb_file = {});

  /// One round at an event: evaluate features (inhibited by the map), recognise, learn, update
  /// the map (Fig. 10) and the focus of attention.
  Decision process(robot::Timestamp t, const std::vector<VisualObservation>& vision,
                   const std::vector<AuditoryObservation>& audio, const std::string& trigger);

  /// Attention value of a map object at time t (the evaluation function).
  [[nodiscard]] double attentionValue(const MapObject& o, robot::Timestamp t) const;
  [[nodiscard]] const AttentionMap& map() const { return map_; }
  [[nodiscard]] const KnowledgeBase& knowledge() const { return kb_; }
  [[nodiscard]] int recognitionCalls() const { return recognitions_; }

 private:
  struct Recognised {
    std::string name;
    const VisualObservation* v = nullptr;
    const AuditoryObservation* a = nullptr;
  };
  std::optional<std::string> recogniseVisual(const VisualObservation& o);
  std::optional<std::string> recogniseSound(const AuditoryObservation& o);
  bool unchanged(const VisualObservation& o) const;
  int apply(robot::Timestamp t, const Recognised& r, std::vector<Stimulus>& stimuli);
  [[nodiscard]] double mahalanobis2(const Eigen::Vector3d& d, const Eigen::Matrix3d& s) const;

  KnowledgeBase kb_;
  Teacher& teacher_;
  ShapeRecognizer& recognizer_;
  AttentionParameters params_;
  std::filesystem::path kb_file_;
  AttentionMap map_;
  bool initialised_ = false;
  int next_key_ = 1;
  int recognitions_ = 0;
  int answers_ = 0;         ///< the teacher's answers so far
  int unnamed_sounds_ = 0;  ///< objects made for sounds without pitch ("sound 1", ...)
};

/// Vision events (Sect. 8.2): the first frame, the frame after the robot stops moving, and a
/// frame that differs considerably from the frame of the previous event while the robot is
/// still. Difference measure: the share of pixels of the grey images, blurred and reduced to
/// 160 px wide, that differ by more than `pixel_threshold` grey levels; an event when it exceeds
/// `changed_fraction`.
class VisionEventDetector {
 public:
  struct Parameters {
    double pixel_threshold = 20.0;
    double changed_fraction = 0.001;
    bool every_frame = false;  ///< evaluation mode: every frame is an event ("frame")
  };
  VisionEventDetector() = default;
  explicit VisionEventDetector(Parameters p) : p_(p) {}
  /// Returns the reason of an event ("first frame", "robot stopped", "scene changed", or "frame"
  /// in every-frame mode) or nothing.
  std::optional<std::string> update(const cv::Mat& rgb, bool robot_moving);
  /// The difference measure between two frames.
  [[nodiscard]] double difference(const cv::Mat& a, const cv::Mat& b) const;

 private:
  [[nodiscard]] cv::Mat reduce(const cv::Mat& rgb) const;
  Parameters p_;
  cv::Mat reference_;
  bool was_moving_ = false;
  bool first_ = true;
};

}  // namespace avsa::attention
