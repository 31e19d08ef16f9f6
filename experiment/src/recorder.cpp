#include "recorder.hpp"

#include "event_log.hpp"
#include "report_format.hpp"
#include "run_figures.hpp"

#include <spdlog/spdlog.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/experiment/png.hpp"

namespace avsa::experiment {
namespace {

namespace fs = std::filesystem;
using report::angleDiff;

}  // namespace

RunRecorder::RunRecorder(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
                         const sim::SimRobot& robot, fs::path dir, RecorderOptions options)
    : scenario_(scenario), player_(player), robot_(robot), dir_(std::move(dir)), options_(options) {
  events_.open(dir_ / "events.jsonl");
  if (!events_) throw Error((dir_ / "events.jsonl").string() + ": cannot write");
  log({{"type", "start"},
       {"t", robot_.now()},
       {"scenario", scenario_.name},
       {"file", scenario_.file.string()},
       {"seed", scenario_.seed}});
}

void RunRecorder::log(nlohmann::json line) {
  events_ << line.dump() << '\n';
}

void RunRecorder::onQuestion(const attention::Question& q, const std::optional<std::string>& a) {
  ++questions_;
  log(events::teacher(q, a));
}

double RunRecorder::truthAzimuthDeg(const std::string& object) const {
  // Sound directions are measured at the head: the azimuth from the head's centre, in the
  // report frame's convention (positive right).
  const Eigen::Vector3d d =
      player_.objectWorld(object) - robot_.world().bodyPose("head").translation();
  return -robot::radToDeg(std::atan2(d.y(), d.x()));
}

double RunRecorder::truthLateralDeg(const std::string& object, double t) const {
  Eigen::Isometry3d head = robot_.world().bodyPose("head");
  for (auto it = head_history_.rbegin(); it != head_history_.rend(); ++it) {
    if (it->first <= t + 1e-9) {
      head = it->second;
      break;
    }
  }
  const Eigen::Vector3d u = (player_.objectWorld(object) - head.translation()).normalized();
  const Eigen::Vector3d right = -head.linear().col(1);  // body frame: x forward, y left
  return robot::radToDeg(std::asin(std::clamp(u.dot(right), -1.0, 1.0)));
}

std::optional<std::string> RunRecorder::soundingObject(double f0_hz) const {
  for (const auto& o : scenario_.objects) {
    if (!o.sound || !player_.playing(o.name)) continue;
    const auto* tone = std::get_if<sim::HarmonicTone>(&o.sound->signal);
    if (tone != nullptr && std::abs(tone->f0_hz - f0_hz) <= 0.05 * tone->f0_hz) return o.name;
  }
  return std::nullopt;
}

void RunRecorder::onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
                          const vision::StereoPerception* perception) {
  last_left_ = frame.left.rgb;
  if (perception != nullptr) {
    last_perception_ = *perception;
    if (perception->left_graph.truncated() || perception->right_graph.truncated()) {
      // The graph bound (GraphExtractionParameters::max_vertices, max_steps_per_pixel) kept the
      // frame's time bounded by dropping its weakest vertices or contours.
      if (truncated_frames_++ == 0)
        spdlog::warn(
            "frame at t = {:.3f} s: graph extraction reached its work bound ({} + {} "
            "vertices dropped); the weakest parts of the graph are missing",
            frame.t, perception->left_graph.dropped_vertices,
            perception->right_graph.dropped_vertices);
    }
  }
  if (event) {
    log(events::visionEvent(frame.t, *event, perception));
    for (const auto& o : scenario_.objects)
      if (player_.visible(o.name)) seen_.insert(o.name);
  }
  if (!options_.video || video_failed_) return;
  const cv::Mat left = perceptionOverlay(frame.left.rgb, perception, Side::kLeft, &last_map_);
  const cv::Mat m = mapPlot(last_map_, MapScene::of(scenario_, player_, robot_), left.rows);
  cv::Mat both;
  cv::hconcat(left, m, both);
  if (!video_.isOpened()) {
    const auto path = dir_ / "run.mp4";
    video_.open(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), scenario_.frame_rate_hz,
                both.size());
    if (!video_.isOpened()) {
      spdlog::warn("{}: OpenCV cannot write MPEG-4 video here; no video", path.string());
      video_failed_ = true;
      return;
    }
  }
  cv::Mat bgr;
  cv::cvtColor(both, bgr, cv::COLOR_RGB2BGR);
  video_.write(bgr);
}

void RunRecorder::onAudioFrames(const std::vector<audio::AnalysisFrame>& frames,
                                double head_yaw_deg) {
  const double now = robot_.now();
  head_history_.emplace_back(now, robot_.world().bodyPose("head"));
  while (head_history_.size() > 2 && head_history_[1].first < now - 5.0) head_history_.pop_front();
  for (const auto& o : scenario_.objects)
    if (o.sound && player_.playing(o.name)) played_.insert(o.name);
  trackTruth();
  for (const auto& f : frames) {
    if (!spectrogram_ && f.power_db.size() > 1)  // power_db: the fft_size / 2 + 1 bins
      spectrogram_.emplace(robot::AudioBlock::kSampleRate /
                           (2.0 * static_cast<double>(f.power_db.size() - 1)));
    if (spectrogram_) spectrogram_->add(f.t, f.power_db);
    for (const auto& p : f.pitches) {
      for (const auto& h : p.harmonics) pitch_marks_.push_back({f.t, h.f_hz, 0});
      if (!p.direction) continue;
      const double measured = p.direction->h_alpha_deg - head_yaw_deg;
      const auto obj = soundingObject(p.f0_hz);
      if (!obj) continue;
      const double truth = truthAzimuthDeg(*obj);
      direction_marks_.push_back({f.t, truth, -1, 1});
      direction_marks_.push_back({f.t, measured, 0, 2});
      frame_errors_.push_back({f.t, *obj, measured, truth, f.motors_active, 0.0, 0.0, {}});
    }
  }
}

void RunRecorder::onAudioEvent(const audio::AudioEvent& e,
                               const attention::AuditoryObservation& o) {
  nlohmann::json line = events::audioEvent(e, o);
  // The onset it is: the nearest rendered onset (a tone's of its pitch), else a tone playing.
  TruthOnset* truth = o.onset ? matchTruth(e) : nullptr;
  std::optional<std::string> obj =
      truth != nullptr ? std::optional(truth->object) : soundingObject(e.f0_hz);
  if (o.onset && !obj) ++unmatched_onsets_;
  if (truth != nullptr) {
    truth->matched = true;
    line["truth_onset_t"] = truth->t;
  }
  if (obj && o.onset) {
    const double truth_h = truthAzimuthDeg(*obj);
    line["object"] = *obj;
    line["truth_deg"] = truth_h;
    const double lateral = truthLateralDeg(*obj, e.t);
    line["azimuth_error_deg"] = angleDiff(o.azimuth_deg, truth_h);
    line["truth_lateral_deg"] = lateral;
    line["error_deg"] = std::abs(e.h_alpha_deg - lateral);
    event_errors_.push_back({e.t, *obj, o.azimuth_deg, truth_h, robot_.jointState().anyMoving(),
                             e.h_alpha_deg, lateral,
                             truth != nullptr ? std::optional(truth->t) : std::nullopt});
    sound_h_since_key_[*obj] = o.azimuth_deg;
  }
  log(line);
}

RunRecorder::TruthOnset* RunRecorder::matchTruth(const audio::AudioEvent& e) {
  constexpr double kWindowS = 0.3;  // an onset event comes at most this far from its sound's
  TruthOnset* best = nullptr;
  for (auto& t : truth_onsets_) {
    if (std::abs(t.t - e.t) > kWindowS) continue;
    const auto* o = scenario_.object(t.object);
    const auto* tone =
        o != nullptr && o->sound ? std::get_if<sim::HarmonicTone>(&o->sound->signal) : nullptr;
    // A pitch belongs to a tone of that pitch; sounds of other kinds take any event.
    if (tone != nullptr && (e.f0_hz <= 0.0 || std::abs(tone->f0_hz - e.f0_hz) > 0.05 * tone->f0_hz))
      continue;
    if (best == nullptr || std::abs(t.t - e.t) < std::abs(best->t - e.t)) best = &t;
  }
  return best;
}

void RunRecorder::trackTruth() {
  const double now = robot_.now();
  const Eigen::Vector3d head = robot_.world().bodyPose("head").translation();
  const double c = scenario_.robot.acoustics.speed_of_sound;
  for (const auto& o : scenario_.objects) {
    if (!o.sound) continue;
    const double delay = (player_.objectWorld(o.name) - head).norm() / c;
    const double emitted = now - delay;  // what reaches the head now left the source then
    auto [it, fresh] = emission_checked_.emplace(o.name, -1.0);
    if (emitted <= it->second) continue;
    for (const auto& [a, b] :
         robot_.acoustics().emissionSegments(o.sound->name, it->second, emitted)) {
      if (a <= it->second + 1e-12) continue;  // the continuation of a segment already seen
      const double arrival = a + delay;
      truth_onsets_.push_back(
          {o.name, arrival, truthLateralDeg(o.name, arrival), truthAzimuthDeg(o.name), false});
    }
    it->second = emitted;
  }
}

void RunRecorder::onDecision(const attention::Decision& d, const attention::AttentionMap& map) {
  ++decisions_;
  nlohmann::json line = events::decision(d);
  if (d.contest) last_contest_ = d.contest;
  if (line.contains("focus_change")) {
    nlohmann::json change = line["focus_change"];
    change["t"] = d.t;
    if (d.contest && d.contest->switched) {  // the two values compared and the margin
      change["from_value"] = d.contest->focus_value;
      change["to_value"] = d.contest->challenger_value;
      change["margin"] = d.contest->margin();
    }
    focus_changes_.push_back(change);
  }
  log(line);
  const auto& rf = robot_.world().reportFrame();
  for (int key : d.changed_keys) {
    const auto* o = map.byKey(key);
    if (o == nullptr || scenario_.object(o->name) == nullptr) continue;
    const Eigen::Vector3d truth = player_.objectWorld(o->name);
    // A stereo measurement of this round: its centre against the ground truth.
    if (o->vision && o->vision->t == d.t && last_perception_ && last_perception_->t == d.t) {
      for (const auto& s : last_perception_->stereo) {
        if (!s.has_depth || s.left.empty() || s.left[0] != o->vision->corners_left[0]) continue;
        const double err = 100.0 * (s.centre_world - truth).norm();
        vision_errors_.push_back({{"t", d.t}, {"object", o->name}, {"error_cm", err}});
        std::vector<Eigen::Vector3d> cm;
        for (const auto& c : s.corners_camera)
          cm.emplace_back(100 * c.x(), -100 * c.y(), 100 * c.z());
        corners_cm_[o->name] = cm;
      }
    }
    // First localisation of each object by each sense, and whether it was in view.
    const bool by_vision = o->vision && o->vision->t == d.t;
    if (!by_vision && !(o->audio && o->audio->t == d.t)) continue;
    const std::string by = by_vision ? "vision" : "audio";
    const std::string tag = o->name + "/" + by;
    if (std::find(localised_.begin(), localised_.end(), tag) == localised_.end()) {
      localised_.push_back(tag);
      const double truth_h = by == "vision" ? robot::attentionAngles(rf.fromWorld(truth)).h_deg
                                            : truthAzimuthDeg(o->name);
      const auto cam = robot_.world().cameraPose("left");
      const Eigen::Vector3d pc = cam.inverse() * truth;
      const double ty = std::tan(robot_.world().cameraFovy("left") / 2);
      const double tx = ty * robot_.config().image_width / robot_.config().image_height;
      const bool in_view =
          pc.z() > 0 && std::abs(pc.x() / pc.z()) < tx && std::abs(pc.y() / pc.z()) < ty;
      first_localisation_.push_back({{"object", o->name},
                                     {"by", by},
                                     {"t", d.t},
                                     {"azimuth_deg", o->azimuth_deg},
                                     {"truth_deg", truth_h},
                                     {"error_deg", angleDiff(o->azimuth_deg, truth_h)},
                                     {"in_field_of_view", in_view}});
    }
  }
  last_map_ = map;
}

void RunRecorder::onGaze(double t, const Eigen::Vector3d& target, const robot::GazeCommand& cmd) {
  log(events::gaze(t, robot_.world().reportFrame().fromWorldCm(target), cmd));
}

void RunRecorder::onKey(const std::string& key, double t, const attention::AttentionMap& map) {
  KeyRow r;
  r.key = key;
  r.t = t;
  if (map.focus_key) r.focus = map.byKey(*map.focus_key)->name;
  r.focus_angles = map.focus;
  r.map = map;
  for (const auto& o : scenario_.objects) r.truth_world[o.name] = player_.objectWorld(o.name);
  r.corners_cm = corners_cm_;
  r.sound_h = sound_h_since_key_;
  r.contest = last_contest_;
  sound_h_since_key_.clear();
  keys_.push_back(r);
  log(events::key(t, key, r.focus));
  if (!last_left_.empty()) {
    writePngAtomically(
        dir_ / ("key_t" + key + ".png"),
        perceptionOverlay(last_left_, last_perception_ ? &*last_perception_ : nullptr, Side::kLeft,
                          &map));
  }
}

}  // namespace avsa::experiment
