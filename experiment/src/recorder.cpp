#include "recorder.hpp"

#include "event_log.hpp"
#include "report_format.hpp"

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

cv::Point2d centroid(const std::vector<cv::Point2d>& pts) {
  cv::Point2d c(0, 0);
  for (const auto& p : pts) c += p;
  return pts.empty() ? c : c * (1.0 / static_cast<double>(pts.size()));
}

cv::Point px(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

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

cv::Mat RunRecorder::overlay(const cv::Mat& rgb, const vision::StereoPerception* p,
                             const attention::AttentionMap* map) const {
  cv::Mat out = rgb.clone();
  if (out.empty()) return out;
  if (p != nullptr) {
    drawGraphOnto(out, p->left_graph);
    for (const auto& poly : p->left_polygons) {
      for (std::size_t i = 0; i < poly.size(); ++i)
        cv::line(out, px(poly[i]), px(poly[(i + 1) % poly.size()]), cv::Scalar(0, 200, 0), 1,
                 cv::LINE_AA);
    }
  }
  if (map != nullptr && p != nullptr) {
    for (const auto& o : map->objects) {
      if (!o.vision) continue;
      // Label the clusters of this perception that became map objects.
      for (const auto& poly : p->left_polygons) {
        const cv::Point2d d = centroid(poly) - centroid(o.vision->corners_left);
        if (poly.size() != o.vision->corners_left.size() || std::hypot(d.x, d.y) > 6.0) continue;
        const bool focus = map->focus_key && *map->focus_key == o.key;
        cv::putText(out, o.name, px(centroid(poly)) + cv::Point(-20, -40), cv::FONT_HERSHEY_SIMPLEX,
                    0.5, focus ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 120, 0), focus ? 2 : 1);
      }
    }
  }
  return out;
}

cv::Mat RunRecorder::mapPlot(const attention::AttentionMap& map, int size) const {
  // Top-down view of the report frame: x right, z forward (up in the plot), metres.
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(250, 250, 250));
  const double x0 = -2.0;
  const double x1 = 1.5;
  const double z0 = -0.5;
  const double scale = size / (x1 - x0);
  const auto P = [&](double x, double z) {
    return cv::Point(static_cast<int>((x - x0) * scale), static_cast<int>(size - (z - z0) * scale));
  };
  for (double g = -2.0; g <= 3.0; g += 0.5) {
    cv::line(img, P(g, z0), P(g, z0 + size / scale), cv::Scalar(230, 230, 230));
    cv::line(img, P(x0, g), P(x1, g), cv::Scalar(230, 230, 230));
  }
  const auto& rf = robot_.world().reportFrame();
  const cv::Point origin = P(0, 0);
  cv::circle(img, origin, 8, cv::Scalar(80, 80, 80), cv::FILLED);
  // Camera direction and field of view now.
  const auto cam = robot_.world().cameraPose("left");
  const Eigen::Vector3d fwd =
      robot::ReportFrame::worldFromReportRotation().transpose() * cam.linear().col(2);
  const double heading = std::atan2(fwd.x(), fwd.z());
  const double half_h = std::atan(std::tan(robot_.world().cameraFovy("left") / 2) *
                                  robot_.config().image_width / robot_.config().image_height);
  for (double s : {-1.0, 1.0}) {
    const double a = heading + s * half_h;
    cv::line(img, origin, P(3.0 * std::sin(a), 3.0 * std::cos(a)), cv::Scalar(200, 200, 200));
  }
  // Attention direction.
  const double fa = robot::degToRad(map.focus.h_deg);
  cv::line(img, origin, P(2.5 * std::sin(fa), 2.5 * std::cos(fa)), cv::Scalar(255, 0, 0), 2);
  for (const auto& o : scenario_.objects) {
    const Eigen::Vector3d t = rf.fromWorld(player_.objectWorld(o.name));
    cv::circle(img, P(t.x(), t.z()), 7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, o.name, P(t.x(), t.z()) + cv::Point(9, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  for (const auto& o : map.objects) {
    if (o.audio && o.audio->playing) {  // the audio direction as a cone of +-5 degrees
      std::vector<cv::Point> cone = {origin};
      for (double s : {-5.0, 5.0}) {
        const double a = robot::degToRad(o.audio->azimuth_deg + s);
        cone.push_back(P(2.8 * std::sin(a), 2.8 * std::cos(a)));
      }
      cv::Mat layer = img.clone();
      cv::fillConvexPoly(layer, cone, cv::Scalar(255, 170, 60));
      cv::addWeighted(layer, 0.35, img, 0.65, 0.0, img);
    }
    if (o.localised_by_vision) {
      const Eigen::Vector3d c = rf.fromWorld(o.center_world);
      const bool focus = map.focus_key && *map.focus_key == o.key;
      cv::circle(img, P(c.x(), c.z()), 4, focus ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 140, 0),
                 cv::FILLED, cv::LINE_AA);
    }
  }
  char t[64];
  std::snprintf(t, sizeof(t), "t = %.1f s  (grid 0.5 m)", robot_.now());
  cv::putText(img, t, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  return img;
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
  const cv::Mat left = overlay(frame.left.rgb, perception, &last_map_);
  const cv::Mat m = mapPlot(last_map_, left.rows);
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
    writePngAtomically(dir_ / ("key_t" + key + ".png"),
                       overlay(last_left_, last_perception_ ? &*last_perception_ : nullptr, &map));
  }
}

}  // namespace avsa::experiment
