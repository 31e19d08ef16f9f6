#include "avsa/attention/attention.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <numeric>
#include <ostream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"

namespace avsa::attention {
namespace {

double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 360.0));
}

std::vector<const AuditoryObservation*> inTimeOrder(const std::vector<AuditoryObservation>& audio) {
  std::vector<const AuditoryObservation*> sorted;
  sorted.reserve(audio.size());
  for (const auto& a : audio) sorted.push_back(&a);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto* x, const auto* y) { return x->t < y->t; });
  return sorted;
}

nlohmann::json rowJson(const MapObject& o) {
  nlohmann::json j = {{"key", o.key},
                      {"name", o.name},
                      {"azimuth_deg", o.azimuth_deg},
                      {"elevation_deg", o.elevation_deg},
                      {"localised_by_vision", o.localised_by_vision},
                      {"t_recognised", o.t_recognised}};
  if (o.localised_by_vision)
    j["center_world_m"] = {o.center_world.x(), o.center_world.y(), o.center_world.z()};
  if (o.audio)
    j["audio"] = {
        {"t", o.audio->t}, {"azimuth_deg", o.audio->azimuth_deg}, {"playing", o.audio->playing}};
  if (o.vision) j["vision"] = {{"t", o.vision->t}, {"corners", o.vision->corners_left.size()}};
  return j;
}

}  // namespace

double FocusContest::margin() const {
  return std::abs(challenger_value - (focus_value + switch_margin));
}

AuditoryObservation fromAudioEvent(const audio::AudioEvent& e, const audio::PitchTrack& track,
                                   double head_yaw_deg) {
  AuditoryObservation o;
  o.t = e.t;
  o.onset = e.type == audio::AudioEvent::Type::kOnset;
  o.f0_hz = e.f0_hz;
  o.broadband = e.broadband;
  o.harmonics = track.harmonic_numbers;
  // H_alpha is positive to the right, yaw positive to the left. The samples' own yaws, where
  // audition had them, hold while the head turned during the sound.
  o.azimuth_deg = e.azimuth_world_deg ? *e.azimuth_world_deg : e.h_alpha_deg - head_yaw_deg;
  o.confidence = track.confidence;
  return o;
}

SelectiveAttention::SelectiveAttention(KnowledgeBase kb, Teacher& teacher,
                                       ShapeRecognizer& recognizer, AttentionParameters params,
                                       std::filesystem::path kb_file)
    : kb_(std::move(kb)),
      teacher_(teacher),
      recognizer_(recognizer),
      params_(params),
      kb_file_(std::move(kb_file)) {}

double SelectiveAttention::attentionValue(const MapObject& o, robot::Timestamp t) const {
  // The evaluation function: salience of the last update, fading with the time since it, and
  // habituation with the time the object has been the centre since its last stimulus.
  const double centre = o.habituation_s + (o.centre_since >= 0.0 ? t - o.centre_since : 0.0);
  return o.salience * std::exp(-(t - o.t_updated) / params_.salience_decay_s) *
         std::exp(-centre / params_.habituation_s);
}

bool SelectiveAttention::unchanged(const VisualObservation& o) const {
  for (const auto& m : map_.objects) {
    if (!m.vision || m.vision->corners_left.size() != o.corners_left.size() ||
        o.corners_left.empty())
      continue;
    double sum = 0.0;
    for (const auto& c : o.corners_left) {
      double best = 1e300;
      for (const auto& d : m.vision->corners_left)
        best = std::min(best, std::hypot(c.x - d.x, c.y - d.y));
      sum += best;
    }
    if (sum / static_cast<double>(o.corners_left.size()) <= params_.unchanged_px) return true;
  }
  return false;
}

std::optional<std::string> SelectiveAttention::recogniseVisual(const VisualObservation& o) {
  ++recognitions_;
  if (const auto shape = recognizer_.recognise(o, kb_)) {
    if (const auto* obj = kb_.objectWithShape(*shape)) return obj->name;
    return *shape;
  }
  Question q{Question::Kind::kShape,
             o.t,
             "an unknown shape with " + std::to_string(o.corners_left.size()) + " corners",
             0.0,
             static_cast<int>(o.corners_left.size()),
             o.crop,
             orderedAroundCentroid(o.corners_left)};
  const auto answer = teacher_.ask(q);
  if (!answer) return std::nullopt;
  ++answers_;
  ShapeModel m;
  m.vertices = orderedAroundCentroid(o.corners_left);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    m.edges.emplace_back(static_cast<int>(i), static_cast<int>((i + 1) % m.vertices.size()));
  }
  kb_.addShape(*answer, m);
  if (!kb_file_.empty()) kb_.save(kb_file_);
  return *answer;
}

std::optional<std::string> SelectiveAttention::recogniseSound(const AuditoryObservation& o) {
  ++recognitions_;
  if (o.broadband) {
    // No pitch to know it by: it is the sound of the object of the map in its direction (within
    // the audio-vision fusion angle), or, where there is none, a new object there.
    const MapObject* nearest = nullptr;
    double best = params_.fuse_angle_deg;
    for (const auto& obj : map_.objects) {
      const double d = angleDiff(obj.azimuth_deg, o.azimuth_deg);
      if (d <= best) {
        best = d;
        nearest = &obj;
      }
    }
    if (nearest != nullptr) return nearest->name;
    return "sound " + std::to_string(++unnamed_sounds_);
  }
  if (const auto* p = kb_.matchSound(o.f0_hz)) {
    if (const auto* obj = kb_.objectWithSound(p->name)) return obj->name;
    return p->name;
  }
  char text[96];
  std::snprintf(text, sizeof(text), "an unknown sound of %.1f Hz", o.f0_hz);
  const auto answer = teacher_.ask({Question::Kind::kSound, o.t, text, o.f0_hz, 0, {}, {}});
  if (!answer) return std::nullopt;
  ++answers_;
  kb_.addSound(*answer, {"", o.f0_hz, 0.03, o.harmonics});
  if (!kb_file_.empty()) kb_.save(kb_file_);
  return *answer;
}

std::string toString(Stimulus::Kind k) {
  switch (k) {
    case Stimulus::Kind::kNew:
      return "new";
    case Stimulus::Kind::kMoved:
      return "moved";
    case Stimulus::Kind::kOnset:
      return "onset";
    case Stimulus::Kind::kOffset:
      return "offset";
    case Stimulus::Kind::kLearned:
      return "learned";
  }
  return "?";
}

double SelectiveAttention::mahalanobis2(const Eigen::Vector3d& d, const Eigen::Matrix3d& s) const {
  // A singular sum (two exact localisations) falls back to the default uncertainty.
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(s);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || s.determinant() <= 0.0) {
    const double v = 2.0 * params_.default_sigma_m * params_.default_sigma_m;
    return d.squaredNorm() / v;
  }
  return d.dot(ldlt.solve(d));
}

int SelectiveAttention::apply(robot::Timestamp t, const Recognised& r,
                              std::vector<Stimulus>& stimuli) {
  auto it = std::find_if(map_.objects.begin(), map_.objects.end(),
                         [&](const MapObject& o) { return o.name == r.name; });
  const bool is_new = it == map_.objects.end();
  if (is_new) {  // Fig. 10, line 8: AddToMap with strong attention
    MapObject o;
    o.name = r.name;
    o.key = next_key_++;
    o.t_recognised = t;
    o.t_updated = t;
    o.salience = params_.strong;
    map_.objects.push_back(o);
    it = map_.objects.end() - 1;
    stimuli.push_back({Stimulus::Kind::kNew, r.name, it->key});
  }
  MapObject& o = *it;
  bool moved = false;
  bool onset = false;
  if (r.v != nullptr) {
    const VisualObservation& v = *r.v;
    if (v.center_world) {
      const Eigen::Matrix3d cov = v.center_covariance.value_or(
          params_.default_sigma_m * params_.default_sigma_m * Eigen::Matrix3d::Identity());
      const bool at_rest = o.localised_by_vision && o.vision &&
                           t - o.vision->t >= params_.rest_interval_s &&
                           mahalanobis2(*v.center_world - o.center_world,
                                        cov + o.center_covariance) < params_.rest_gate_chi2;
      moved = o.localised_by_vision && !at_rest &&
              mahalanobis2(*v.center_world - o.anchor_world, cov + o.anchor_covariance) >
                  params_.motion_gate_chi2;
      if (moved || at_rest || !o.localised_by_vision) {
        o.anchor_world = *v.center_world;
        o.anchor_covariance = cov;
      }
      o.center_world = *v.center_world;
      o.center_covariance = cov;
      o.localised_by_vision = true;
    }
    o.azimuth_deg = v.direction.h_deg;  // vision localises more accurately than audition
    o.elevation_deg = v.direction.v_deg;
    o.vision = MapObject::Vision{t, v.direction, v.corners_left, v.corners_right};
  }
  if (r.a != nullptr) {
    // The same sound back after a short gap is not a new onset (property (c)).
    const bool resumed =
        o.audio && !o.audio->playing && o.audio->t_offset >= 0.0 &&
        r.a->t - o.audio->t_offset <= params_.reonset_s &&
        angleDiff(r.a->azimuth_deg, o.audio->azimuth_deg) <= params_.reonset_angle_deg;
    onset = r.a->onset && !resumed;
    const double t_offset = o.audio ? o.audio->t_offset : -1.0;
    o.audio = MapObject::Audio{resumed ? o.audio->t : t, r.a->azimuth_deg, r.a->onset, t_offset,
                               r.a->broadband};
    if (!o.localised_by_vision && r.v == nullptr) o.azimuth_deg = r.a->azimuth_deg;
  }
  if (!is_new && (moved || onset)) {
    // Fig. 10, line 6: UpdateMap with medium attention. A stimulus never lowers an object's
    // attention (property (b)): an object above medium keeps its value, now as a fresh
    // salience (dishabituated), so repeated onsets or sightings of a moving object cannot
    // wear it down.
    o.salience = std::max(attentionValue(o, t), params_.medium);
    o.t_updated = t;
    o.habituation_s = 0.0;
    if (o.centre_since >= 0.0) o.centre_since = t;
  }
  if (!is_new && moved) stimuli.push_back({Stimulus::Kind::kMoved, o.name, o.key});
  if (!is_new && onset) stimuli.push_back({Stimulus::Kind::kOnset, o.name, o.key});
  return o.key;
}

void SelectiveAttention::applyOffset(const AuditoryObservation& a, Decision& d) {
  for (auto& o : map_.objects) {
    // An offset ends a sound of its own kind: with pitch or without.
    if (o.audio && o.audio->playing && o.audio->broadband == a.broadband &&
        std::abs(a.azimuth_deg - o.audio->azimuth_deg) < 30.0) {
      const auto* known = kb_.object(o.name);
      const auto* particle = known ? kb_.sound(known->sound) : nullptr;
      if (particle == nullptr || a.broadband ||
          std::abs(a.f0_hz - particle->f0_hz) <= particle->tolerance * particle->f0_hz) {
        o.audio->playing = false;
        o.audio->t_offset = a.t;
        o.audio->azimuth_deg = a.azimuth_deg;  // where it was when it ended
        d.changed_keys.push_back(o.key);
        d.stimuli.push_back({Stimulus::Kind::kOffset, o.name, o.key});
      }
    }
  }
}

Decision SelectiveAttention::process(robot::Timestamp t,
                                     const std::vector<VisualObservation>& vision,
                                     const std::vector<AuditoryObservation>& audio,
                                     const std::string& trigger) {
  Decision d;
  d.t = t;
  d.trigger = trigger;
  if (!initialised_) {  // Fig. 10, line 3: empty map, weak attention at the centre
    map_.focus = {0.0, 0.0};
    initialised_ = true;
  }
  // Evaluate features: inhibit what the map already holds, recognise the rest (Fig. 2).
  std::vector<Recognised> ro;
  std::vector<std::string> learned;
  for (const auto& v : vision) {
    if (unchanged(v)) continue;
    const int answers = answers_;
    if (const auto name = recogniseVisual(v)) {
      ro.push_back({*name, &v, nullptr});
      if (answers_ != answers) learned.push_back(*name);
    }
  }
  // Audio events apply in time order, whatever order they were collected in: an offset ends
  // what the onsets before it started (an onset and its offset in one round leave the object
  // silent), and an offset at or before an onset ends the old sound first, so that the same
  // sound back is a resumption, not a new stimulus.
  std::vector<const AuditoryObservation*> offsets;
  for (const auto* a : inTimeOrder(audio)) {
    if (!a->onset) {
      offsets.push_back(a);
      continue;
    }
    const int answers = answers_;
    const auto name = recogniseSound(*a);
    if (!name) continue;
    if (answers_ != answers) learned.push_back(*name);
    // One object: an audio direction and a visual object that agree and are associated.
    auto same = std::find_if(ro.begin(), ro.end(), [&](const Recognised& r) {
      return r.name == *name && r.a == nullptr;
    });
    if (same != ro.end() && same->v != nullptr &&
        angleDiff(same->v->direction.h_deg, a->azimuth_deg) <= params_.fuse_angle_deg) {
      same->a = a;
    } else {
      ro.push_back({*name, nullptr, a});
    }
  }
  // Sightings without sound first (in their order), then everything heard by its onset time.
  std::stable_sort(ro.begin(), ro.end(), [](const Recognised& x, const Recognised& y) {
    return (x.a != nullptr) < (y.a != nullptr) ||
           (x.a != nullptr && y.a != nullptr && x.a->t < y.a->t);
  });
  std::size_t next_offset = 0;
  for (const auto& r : ro) {
    while (r.a != nullptr && next_offset < offsets.size() && offsets[next_offset]->t <= r.a->t)
      applyOffset(*offsets[next_offset++], d);
    d.changed_keys.push_back(apply(t, r, d.stimuli));
  }
  while (next_offset < offsets.size()) applyOffset(*offsets[next_offset++], d);
  for (const auto& name : learned) {
    if (const auto* o = map_.find(name))
      d.stimuli.push_back({Stimulus::Kind::kLearned, name, o->key});
  }
  // UpdateAttention (Fig. 10, line 9). Attention is drawn by stimuli to their objects: the
  // focus may move only to an object that drew attention in this round (new, moved, sounded,
  // learned; an offset draws none), the one of highest value, and only when that value beats
  // the focused object's (or the weak centre's) by the switch margin. Between stimuli fading
  // values never move it (property (a)), and a stimulus about one object never turns the
  // robot to another.
  nlohmann::json values = nlohmann::json::object();
  for (const auto& o : map_.objects) values[o.name] = attentionValue(o, t);
  const MapObject* current = map_.focus_key ? map_.byKey(*map_.focus_key) : nullptr;
  const double current_a = current != nullptr
                               ? attentionValue(*current, t)
                               : params_.weak * std::exp(-t / params_.salience_decay_s);
  const MapObject* best = current;
  double best_a = current_a + params_.switch_margin;
  std::optional<Stimulus> cause;
  for (const auto& s : d.stimuli) {
    if (s.kind == Stimulus::Kind::kOffset) continue;
    const MapObject* o = map_.byKey(s.key);
    if (o == nullptr || o == current) continue;
    const double a = attentionValue(*o, t);
    if (!d.contest || a > d.contest->challenger_value)
      d.contest = FocusContest{current != nullptr ? current->name : std::string(),
                               current_a,
                               o->name,
                               a,
                               params_.switch_margin,
                               false};
    if (a > best_a) {
      best_a = a;
      best = o;
      cause = s;
    }
  }
  if (d.contest) d.contest->switched = best != current;
  if (best != nullptr) {
    const int key = best->key;
    if (map_.focus_key != key) d.focus_cause = cause;
    for (auto& o : map_.objects) {
      if (o.key == key) {
        if (map_.focus_key != key) o.centre_since = t;
        o.t_last_centre = t;
        map_.focus = {o.azimuth_deg, o.elevation_deg};
      } else if (o.centre_since >= 0.0) {  // loses the focus: its habituation stays
        o.habituation_s += t - o.centre_since;
        o.centre_since = -1.0;
      }
    }
    map_.focus_key = key;
    d.focus = best->name;
  }
  std::sort(d.changed_keys.begin(), d.changed_keys.end());
  d.changed_keys.erase(std::unique(d.changed_keys.begin(), d.changed_keys.end()),
                       d.changed_keys.end());
  nlohmann::json rows = nlohmann::json::array();
  for (int k : d.changed_keys) rows.push_back(rowJson(*map_.byKey(k)));
  const auto stimulusJson = [](const Stimulus& s) {
    return nlohmann::json{{"kind", toString(s.kind)}, {"object", s.object}, {"key", s.key}};
  };
  nlohmann::json stimuli = nlohmann::json::array();
  for (const auto& s : d.stimuli) stimuli.push_back(stimulusJson(s));
  d.log = {{"t", t},
           {"trigger", trigger},
           {"stimuli", stimuli},
           {"changed", rows},
           {"attention", values},
           {"focus", d.focus ? nlohmann::json({{"name", *d.focus},
                                               {"key", *map_.focus_key},
                                               {"h_deg", map_.focus.h_deg},
                                               {"v_deg", map_.focus.v_deg}})
                             : nlohmann::json(nullptr)},
           {"recognitions", recognitions_}};
  if (d.contest) {
    d.log["contest"] = {
        {"focus", d.contest->focus},           {"focus_value", d.contest->focus_value},
        {"challenger", d.contest->challenger}, {"challenger_value", d.contest->challenger_value},
        {"switched", d.contest->switched},     {"margin", d.contest->margin()}};
  }
  if (d.focus_cause) {
    d.log["focus_change"] = {
        {"from", current != nullptr ? nlohmann::json(current->name) : nlohmann::json(nullptr)},
        {"to", *d.focus},
        {"cause", stimulusJson(*d.focus_cause)}};
  }
  return d;
}

}  // namespace avsa::attention
