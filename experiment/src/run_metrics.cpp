// The run's figures for summary.json: the focus at each key with the map against the truth,
// audio direction errors, vision centre errors, first localisations, time shares.
#include <algorithm>
#include <cmath>

#include "event_log.hpp"
#include "recorder.hpp"
#include "report_format.hpp"

namespace avsa::experiment {

using report::angleDiff;

nlohmann::json RunRecorder::metrics(const attention::AttentionLoop& loop, double wall_s) const {
  const double sim_s = robot_.now();
  nlohmann::json s;
  s["scenario"] = scenario_.name;
  s["seed"] = scenario_.seed;
  nlohmann::json focus = nlohmann::json::array();
  nlohmann::json keys = nlohmann::json::array();
  const auto& rf = robot_.world().reportFrame();
  for (const auto& k : keys_) {
    focus.push_back(k.focus ? *k.focus : "");
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& o : k.map.objects) {
      // An object the robot made up (a sound without pitch from nowhere it knows) has no
      // truth of the scenario's.
      const auto truth = k.truth_world.find(o.name);
      nlohmann::json j = {
          {"name", o.name},
          {"azimuth_deg", o.azimuth_deg},
          {"truth_cm", truth != k.truth_world.end() ? events::vec(rf.fromWorldCm(truth->second))
                                                    : nlohmann::json(nullptr)}};
      if (o.localised_by_vision) {
        j["center_cm"] = events::vec(rf.fromWorldCm(o.center_world));
        if (truth != k.truth_world.end())
          j["center_error_cm"] = 100.0 * (o.center_world - truth->second).norm();
      }
      objs.push_back(j);
    }
    nlohmann::json row = {{"key", k.key},
                          {"t", k.t},
                          {"focus", k.focus ? *k.focus : ""},
                          {"attention_h_deg", k.focus_angles.h_deg},
                          {"attention_v_deg", k.focus_angles.v_deg},
                          {"objects", objs},
                          {"margin", nullptr}};
    if (k.contest) {  // how the last contest before the key was decided
      row["margin"] = k.contest->margin();
      row["contest"] = {{"focus", k.contest->focus},
                        {"focus_value", k.contest->focus_value},
                        {"challenger", k.contest->challenger},
                        {"challenger_value", k.contest->challenger_value},
                        {"switched", k.contest->switched}};
    }
    keys.push_back(row);
  }
  s["focus_sequence"] = focus;
  s["teacher_questions"] = questions_;
  s["sounds_played"] = played_;
  s["objects_seen"] = seen_;
  s["timeline_failures"] = player_.failures();
  s["keys"] = keys;
  // Audio direction errors.
  nlohmann::json ev = nlohmann::json::array();
  double max_event = 0.0;
  double max_azimuth = 0.0;
  for (const auto& e : event_errors_) {
    // Like with like: the ear pair measures the lateral angle; the report-frame azimuth error
    // (atan2, ignoring elevation) is kept beside it.
    const double err = std::abs(e.lateral_measured - e.lateral_truth);
    const double az_err = angleDiff(e.measured, e.truth);
    max_event = std::max(max_event, err);
    max_azimuth = std::max(max_azimuth, az_err);
    ev.push_back({{"t", e.t},
                  {"object", e.object},
                  {"lateral_deg", e.lateral_measured},
                  {"truth_lateral_deg", e.lateral_truth},
                  {"error_deg", err},
                  {"azimuth_deg", e.measured},
                  {"truth_deg", e.truth},
                  {"azimuth_error_deg", az_err},
                  {"robot_moving", e.moving},
                  {"truth_onset_t",
                   e.truth_onset_t ? nlohmann::json(*e.truth_onset_t) : nlohmann::json(nullptr)},
                  {"onset_error_s", e.truth_onset_t ? nlohmann::json(e.t - *e.truth_onset_t)
                                                    : nlohmann::json(nullptr)}});
  }
  double sum_m = 0.0;
  double sum_s = 0.0;
  int n_m = 0;
  int n_s = 0;
  for (const auto& e : frame_errors_) {
    const double err = angleDiff(e.measured, e.truth);
    (e.moving ? sum_m : sum_s) += err;
    (e.moving ? n_m : n_s) += 1;
  }
  nlohmann::json truth = nlohmann::json::array();
  int missed = 0;
  for (const auto& t : truth_onsets_) {
    truth.push_back({{"object", t.object},
                     {"t", t.t},
                     {"lateral_deg", t.lateral_deg},
                     {"azimuth_deg", t.azimuth_deg},
                     {"heard", t.matched}});
    missed += t.matched ? 0 : 1;
  }
  s["audio"] = {{"events", ev},
                {"truth_onsets", truth},
                {"missed_onsets", missed},
                {"unmatched_onsets", unmatched_onsets_},
                {"error_against", "lateral angle asin(u . e) of the ear axis e at the event"},
                {"max_event_error_deg", max_event},
                {"max_event_azimuth_error_deg", max_azimuth},
                {"frames_moving", n_m},
                {"frames_still", n_s},
                {"mean_frame_error_moving_deg", n_m > 0 ? sum_m / n_m : 0.0},
                {"mean_frame_error_still_deg", n_s > 0 ? sum_s / n_s : 0.0},
                {"cancellation_db", loop.audition().cancellationDb()},
                {"invalid_samples", loop.audition().invalidSamples()},
                {"events_total", loop.audioEvents()}};
  double max_vis = 0.0;
  for (const auto& v : vision_errors_) max_vis = std::max(max_vis, v["error_cm"].get<double>());
  s["vision"] = {{"centre_errors", vision_errors_},
                 {"max_centre_error_cm", max_vis},
                 {"events_total", loop.visionEvents()},
                 {"truncated_frames", truncated_frames_}};
  s["first_localisation"] = first_localisation_;
  s["sim_time_s"] = sim_s;
  s["wall_time_s"] = wall_s;
  s["real_time_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
  s["attention_rounds"] = decisions_;
  s["focus_changes"] = focus_changes_;
  const auto& tm = loop.timings();
  const double total = std::max(1e-9, tm.total());
  s["time_share"] = {{"physics", tm.physics_s / total},     {"acoustics", tm.acoustics_s / total},
                     {"rendering", tm.rendering_s / total}, {"vision", tm.vision_s / total},
                     {"audition", tm.audition_s / total},   {"attention", tm.attention_s / total}};
  return s;
}

}  // namespace avsa::experiment
