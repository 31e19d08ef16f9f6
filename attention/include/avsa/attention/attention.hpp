#pragma once
// Selective attention (Sect. 2, 8.2 to 8.4; Figs. 2, 9, 10): features from vision and audition
// are evaluated against the map (inhibition), recognised with the knowledge base (or learned by
// asking a teacher), fused into map objects, and the focus of attention is chosen by an
// evaluation function over the time in the map and the time as centre of attention.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "avsa/attention/knowledge.hpp"
#include "avsa/attention/map.hpp"
#include "avsa/attention/observations.hpp"
#include "avsa/attention/recognizer.hpp"
#include "avsa/attention/teacher.hpp"
#include "avsa/robot/types.hpp"

namespace avsa::attention {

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

/// How a round with a stimulus decided the focus (docs/attention.md): the strongest object that
/// drew attention (the challenger) against the focused one, which it must beat by the switch
/// margin. `margin` is how far the outcome was from going the other way.
struct FocusContest {
  std::string focus;         ///< the focused object before the round ("" for none)
  double focus_value = 0.0;  ///< its attention value (the weak centre's without a focus)
  std::string challenger;    ///< the strongest other object that drew attention
  double challenger_value = 0.0;
  double switch_margin = 0.0;  ///< AttentionParameters::switch_margin
  bool switched = false;       ///< the challenger took the focus
  /// |challenger_value - (focus_value + switch_margin)|.
  [[nodiscard]] double margin() const;
};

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
  /// Set when a stimulus about an object other than the focus could have moved it.
  std::optional<FocusContest> contest;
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
  void applyOffset(const AuditoryObservation& a, Decision& d);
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

}  // namespace avsa::attention
