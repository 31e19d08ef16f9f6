#include "run_report.hpp"

#include <spdlog/spdlog.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"
#include "image_io.hpp"

namespace avsa::tools {
namespace {

namespace fs = std::filesystem;

std::string fmt1(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", v);
  return b;
}

std::string triple(const Eigen::Vector3d& v) {
  char b[64];
  std::snprintf(b, sizeof(b), "(%.0f,%.0f,%.0f)", v.x(), v.y(), v.z());
  return b;
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {std::round(v.x() * 10) / 10, std::round(v.y() * 10) / 10, std::round(v.z() * 10) / 10};
}

double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 360.0));
}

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
                         const sim::SimRobot& robot, fs::path dir, RunOptions options)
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

cv::Mat RunRecorder::overlay(const cv::Mat& rgb, const attention::StereoPerception* p,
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
                          const attention::StereoPerception* perception) {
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
    int depth = 0;
    if (perception != nullptr)
      for (const auto& s : perception->stereo) depth += s.has_depth ? 1 : 0;
    log({{"type", "vision_event"},
         {"t", frame.t},
         {"reason", *event},
         {"clusters", perception ? perception->left_polygons.size() : 0},
         {"clusters_right", perception ? perception->right_polygons.size() : 0},
         {"with_depth", depth}});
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
  for (const auto& f : frames) {
    // Spectrogram column up to 3 kHz. At most kMaxSpectrogramColumns are kept: when full,
    // neighbours merge by their maximum and each column then covers twice as many frames (the
    // plot max-pools to at most 1200 columns anyway), so memory does not grow with the run.
    const std::size_t bins = std::min<std::size_t>(f.power_db.size(), 64);
    if (spec_fill_ == 0) {
      spec_.emplace_back(f.power_db.begin(),
                         f.power_db.begin() + static_cast<std::ptrdiff_t>(bins));
      spec_t_.push_back(f.t);
    } else {
      auto& col = spec_.back();
      for (std::size_t b = 0; b < std::min(bins, col.size()); ++b)
        col[b] = std::max(col[b], f.power_db[b]);
    }
    spec_fill_ = (spec_fill_ + 1) % spec_stride_;
    if (spec_fill_ == 0 && spec_.size() >= kMaxSpectrogramColumns) {
      for (std::size_t i = 0; i < spec_.size() / 2; ++i) {
        if (i > 0) spec_[i] = std::move(spec_[2 * i]);  // column 0 stays where it is
        const auto& other = spec_[2 * i + 1];
        for (std::size_t b = 0; b < std::min(spec_[i].size(), other.size()); ++b)
          spec_[i][b] = std::max(spec_[i][b], other[b]);
        spec_t_[i] = spec_t_[2 * i];
      }
      spec_.resize(spec_.size() / 2);
      spec_t_.resize(spec_.size());
      spec_stride_ *= 2;
    }
    for (const auto& p : f.pitches) {
      pitch_points_.emplace_back(f.t, p.f0_hz);
      if (!p.direction) continue;
      const double measured = p.direction->h_alpha_deg - head_yaw_deg;
      const auto obj = soundingObject(p.f0_hz);
      if (!obj) continue;
      const double truth = truthAzimuthDeg(*obj);
      direction_points_.emplace_back(f.t, measured, truth);
      frame_errors_.push_back({f.t, *obj, measured, truth, f.motors_active});
    }
  }
}

void RunRecorder::onAudioEvent(const audio::AudioEvent& e,
                               const attention::AuditoryObservation& o) {
  nlohmann::json line = {{"type", "audio_event"},
                         {"t", e.t},
                         {"kind", o.onset ? "onset" : "offset"},
                         {"f0_hz", e.f0_hz},
                         {"broadband", e.broadband},
                         {"h_alpha_head_deg", e.h_alpha_deg},
                         {"azimuth_deg", o.azimuth_deg}};
  if (const auto obj = soundingObject(e.f0_hz); obj && o.onset) {
    const double truth = truthAzimuthDeg(*obj);
    line["object"] = *obj;
    line["truth_deg"] = truth;
    const double lateral = truthLateralDeg(*obj, e.t);
    line["azimuth_error_deg"] = angleDiff(o.azimuth_deg, truth);
    line["truth_lateral_deg"] = lateral;
    line["error_deg"] = std::abs(e.h_alpha_deg - lateral);
    event_errors_.push_back(
        {e.t, *obj, o.azimuth_deg, truth, robot_.jointState().anyMoving(), e.h_alpha_deg, lateral});
    sound_h_since_key_[*obj] = o.azimuth_deg;
  }
  log(line);
}

void RunRecorder::onDecision(const attention::Decision& d, const attention::AttentionMap& map) {
  ++decisions_;
  nlohmann::json line = d.log;
  if (line.contains("focus_change")) {
    nlohmann::json change = line["focus_change"];
    change["t"] = d.t;
    focus_changes_.push_back(change);
  }
  line["type"] = "attention";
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
  log({{"type", "gaze"},
       {"t", t},
       {"target_cm", vec(robot_.world().reportFrame().fromWorldCm(target))},
       {"body_yaw_deg", robot::radToDeg(cmd.body_yaw.value_or(0))},
       {"neck_pan_deg", robot::radToDeg(cmd.neck_pan.value_or(0))},
       {"neck_tilt_deg", robot::radToDeg(cmd.neck_tilt.value_or(0))},
       {"camera_pan_deg", robot::radToDeg(cmd.camera_pan.value_or(0))},
       {"camera_tilt_deg", robot::radToDeg(cmd.camera_tilt.value_or(0))}});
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
  sound_h_since_key_.clear();
  keys_.push_back(r);
  log({{"type", "key"}, {"t", t}, {"key", key}, {"focus", r.focus ? *r.focus : ""}});
  if (!last_left_.empty()) {
    writePngAtomically(dir_ / ("key_t" + key + ".png"),
                       overlay(last_left_, last_perception_ ? &*last_perception_ : nullptr, &map));
  }
}

cv::Mat RunRecorder::spectrogram() const {
  const int w = std::max<int>(1, static_cast<int>(std::min<std::size_t>(spec_.size(), 1200)));
  const int bins = spec_.empty() ? 1 : static_cast<int>(spec_[0].size());
  const int scale = 4;
  cv::Mat db(bins, w, CV_32F, cv::Scalar(-100));
  for (std::size_t i = 0; i < spec_.size(); ++i) {
    const int x = static_cast<int>(i * static_cast<std::size_t>(w) / spec_.size());
    for (int b = 0; b < bins && b < static_cast<int>(spec_[i].size()); ++b)
      db.at<float>(bins - 1 - b, x) =
          std::max(db.at<float>(bins - 1 - b, x), spec_[i][static_cast<std::size_t>(b)]);
  }
  cv::Mat u8;
  db.convertTo(u8, CV_8U, 255.0 / 80.0, 255.0 * 100.0 / 80.0);  // -100 .. -20 dBFS
  cv::Mat big;
  cv::resize(u8, big, cv::Size(w, bins * scale), 0, 0, cv::INTER_NEAREST);
  cv::Mat colour;
  cv::applyColorMap(big, colour, cv::COLORMAP_VIRIDIS);
  cv::cvtColor(colour, colour, cv::COLOR_BGR2RGB);
  if (!spec_t_.empty()) {
    const double t0 = spec_t_.front();
    const double t1 = std::max(spec_t_.back(), t0 + 1e-3);
    const double hz_per_bin = 48000.0 / 1024.0;
    for (const auto& [t, f] : pitch_points_) {
      const int x = static_cast<int>((t - t0) / (t1 - t0) * (w - 1));
      const int y = static_cast<int>(bins * scale - f / hz_per_bin * scale);
      if (y >= 0 && y < colour.rows)
        cv::circle(colour, {x, y}, 1, cv::Scalar(255, 60, 60), cv::FILLED);
    }
    cv::putText(colour, "0 - 3 kHz, " + fmt1(t0) + " - " + fmt1(t1) + " s; red: pitches", {6, 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255));
  }
  return colour;
}

cv::Mat RunRecorder::directionPlot() const {
  const int w = 900;
  const int h = 360;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t1 = std::max(1.0, robot_.now());
  const auto P = [&](double t, double az) {
    return cv::Point(static_cast<int>(40 + t / t1 * (w - 50)),
                     static_cast<int>(h / 2 - az * (h / 2 - 10) / 90.0));
  };
  for (double a = -90; a <= 90; a += 30) {
    cv::line(img, P(0, a), P(t1, a), cv::Scalar(225, 225, 225));
    cv::putText(img, std::to_string(static_cast<int>(a)), P(0, a) + cv::Point(-36, 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  for (const auto& [t, m, tr] : direction_points_) {
    cv::circle(img, P(t, tr), 1, cv::Scalar(0, 0, 0), cv::FILLED);
    cv::circle(img, P(t, m), 2, cv::Scalar(220, 40, 40), cv::FILLED);
  }
  cv::putText(img,
              "sound direction (deg, report frame, + right) vs time; red measured, black truth",
              {40, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  return img;
}

void RunRecorder::writeTable(const fs::path& md, const fs::path& csv) const {
  std::ostringstream m;
  std::ostringstream c;
  m << "# Table 1: " << scenario_.name << " (seed " << scenario_.seed << ")\n\n"
    << "Report frame (x right, y up, z forward), cm; angles in degrees, H positive right. "
       "Corners: local 3D coordinates in the left camera (x right, y up, z depth).\n\n"
    << "| t | sim time (s) | object | corners (cm) | attention H | attention V | sound H | "
       "center (cm) | ground truth (cm) |\n|---|---|---|---|---|---|---|---|---|\n";
  c << "t,sim_time_s,object,corners_cm,attention_h_deg,attention_v_deg,sound_h_deg,center_cm,"
       "measured_cm\n";
  const auto& rf = robot_.world().reportFrame();
  for (const auto& k : keys_) {
    for (const auto& o : k.map.objects) {
      std::string corners;
      if (const auto it = k.corners_cm.find(o.name); it != k.corners_cm.end()) {
        for (const auto& p : it->second) corners += (corners.empty() ? "" : " ") + triple(p);
      }
      const bool focus = k.focus && *k.focus == o.name;
      const std::string h = focus ? fmt1(k.focus_angles.h_deg) : "";
      const std::string v = focus ? fmt1(k.focus_angles.v_deg) : "";
      std::string sound;
      if (const auto it = k.sound_h.find(o.name); it != k.sound_h.end()) sound = fmt1(it->second);
      const std::string centre =
          o.localised_by_vision ? triple(rf.fromWorldCm(o.center_world)) : "";
      std::string truth;
      if (const auto it = k.truth_world.find(o.name); it != k.truth_world.end())
        truth = triple(rf.fromWorldCm(it->second));
      m << "| " << k.key << " | " << fmt1(k.t) << " | " << o.name << (focus ? " **(focus)**" : "")
        << " | " << corners << " | " << h << " | " << v << " | " << sound << " | " << centre
        << " | " << truth << " |\n";
      c << k.key << ',' << fmt1(k.t) << ',' << o.name << ",\"" << corners << "\"," << h << ',' << v
        << ',' << sound << ",\"" << centre << "\",\"" << truth << "\"\n";
    }
  }
  writeFileAtomically(md, m.str());
  writeFileAtomically(csv, c.str());
}

void RunRecorder::writeHtml(const nlohmann::json& s) const {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>avsa run: " << scenario_.name
    << "</title><style>body{font-family:sans-serif;max-width:1200px;margin:1em auto}"
       "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px;font-size:13px}"
       "img{max-width:100%}.ok{color:#070}.bad{color:#b00}</style></head><body>"
    << "<h1>" << scenario_.name << "</h1><p>Scenario <code>" << scenario_.file.string()
    << "</code>, seed " << scenario_.seed << "; simulated " << fmt1(s["sim_time_s"].get<double>())
    << " s in " << fmt1(s["wall_time_s"].get<double>()) << " s (real-time factor "
    << fmt1(s["real_time_factor"].get<double>()) << ").</p><h2>Checks</h2><ul>";
  for (const auto& c : s["checks"]) {
    const bool ok = c["passed"].get<bool>();
    h << "<li class=\"" << (ok ? "ok" : "bad") << "\">" << (ok ? "passed" : "FAILED") << ": "
      << c["name"].get<std::string>() << " (" << c["detail"].get<std::string>() << ")</li>";
  }
  h << "</ul><h2>Focus of attention</h2><p>";
  for (const auto& k : s["keys"])
    h << "t = " << k["key"].get<std::string>() << ": <b>" << k["focus"].get<std::string>()
      << "</b> &nbsp; ";
  h << "</p><h2>Table 1</h2><table><tr><th>t</th><th>object</th><th>corners (cm)</th>"
       "<th>H</th><th>V</th><th>sound H</th><th>center (cm)</th><th>truth (cm)</th></tr>";
  // The rows again, from the CSV's fields.
  const auto& rf = robot_.world().reportFrame();
  for (const auto& k : keys_) {
    for (const auto& o : k.map.objects) {
      const bool focus = k.focus && *k.focus == o.name;
      std::string corners;
      if (const auto it = k.corners_cm.find(o.name); it != k.corners_cm.end())
        for (const auto& p : it->second) corners += triple(p) + " ";
      std::string sound;
      if (const auto it = k.sound_h.find(o.name); it != k.sound_h.end()) sound = fmt1(it->second);
      std::string truth;
      if (const auto it = k.truth_world.find(o.name); it != k.truth_world.end())
        truth = triple(rf.fromWorldCm(it->second));
      h << "<tr><td>" << k.key << "</td><td>" << (focus ? "<b>" + o.name + "</b>" : o.name)
        << "</td><td>" << corners << "</td><td>" << (focus ? fmt1(k.focus_angles.h_deg) : "")
        << "</td><td>" << (focus ? fmt1(k.focus_angles.v_deg) : "") << "</td><td>" << sound
        << "</td><td>" << (o.localised_by_vision ? triple(rf.fromWorldCm(o.center_world)) : "")
        << "</td><td>" << truth << "</td></tr>";
    }
  }
  h << "</table><p><a href=\"table1.csv\">table1.csv</a> &middot; <a "
       "href=\"table1.md\">table1.md</a>"
       " &middot; <a href=\"summary.json\">summary.json</a> &middot; <a href=\"events.jsonl\">"
       "events.jsonl</a></p><h2>Left camera at the key timestamps</h2>";
  for (const auto& k : keys_)
    h << "<figure style=\"display:inline-block;width:48%\"><img src=\"key_t" << k.key
      << ".png\"><figcaption>t = " << k.key << " (" << fmt1(k.t) << " s), focus "
      << (k.focus ? *k.focus : "none") << "</figcaption></figure>";
  h << "<h2>Audition</h2><img src=\"spectrogram.png\"><br><img src=\"directions.png\">"
       "<h2>Map</h2><img src=\"map.png\">";
  if (fs::exists(dir_ / "run.mp4"))
    h << "<h2>Video</h2><video controls src=\"run.mp4\" style=\"max-width:100%\"></video>"
         "<p><a href=\"run.mp4\">run.mp4</a></p>";
  h << "</body></html>\n";
  writeFileAtomically(dir_ / "report.html", h.str());
}

nlohmann::json RunRecorder::finish(const attention::AttentionLoop& loop, double wall_s) {
  if (video_.isOpened()) video_.release();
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
          {"truth_cm", truth != k.truth_world.end() ? vec(rf.fromWorldCm(truth->second))
                                                    : nlohmann::json(nullptr)}};
      if (o.localised_by_vision) {
        j["center_cm"] = vec(rf.fromWorldCm(o.center_world));
        if (truth != k.truth_world.end())
          j["center_error_cm"] = 100.0 * (o.center_world - truth->second).norm();
      }
      objs.push_back(j);
    }
    keys.push_back({{"key", k.key},
                    {"t", k.t},
                    {"focus", k.focus ? *k.focus : ""},
                    {"attention_h_deg", k.focus_angles.h_deg},
                    {"attention_v_deg", k.focus_angles.v_deg},
                    {"objects", objs}});
  }
  s["focus_sequence"] = focus;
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
                  {"robot_moving", e.moving}});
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
  {
    std::ostringstream csv;
    csv << "t,object,measured_deg,truth_deg,error_deg,robot_moving\n";
    for (const auto& e : frame_errors_) {
      char b[160];
      std::snprintf(b, sizeof(b), "%.4f,%s,%.3f,%.3f,%.3f,%d\n", e.t, e.object.c_str(), e.measured,
                    e.truth, angleDiff(e.measured, e.truth), e.moving ? 1 : 0);
      csv << b;
    }
    writeFileAtomically(dir_ / "audio_directions.csv", csv.str());
  }
  s["audio"] = {{"events", ev},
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
  // Expectations.
  nlohmann::json checks = nlohmann::json::array();
  bool passed = true;
  const auto check = [&](const std::string& name, bool ok, const std::string& detail) {
    checks.push_back({{"name", name}, {"passed", ok}, {"detail", detail}});
    passed = passed && ok;
  };
  if (!scenario_.expect.focus_sequence.empty()) {
    const auto want = nlohmann::json(scenario_.expect.focus_sequence);
    check("focus sequence", focus == want, "got " + focus.dump() + ", expected " + want.dump());
  }
  if (scenario_.expect.audio_error_deg)
    check("audio direction error at the sound events",
          !ev.empty() && max_event <= *scenario_.expect.audio_error_deg,
          "max " + fmt1(max_event) + " deg over " + std::to_string(ev.size()) + " onsets, bound " +
              fmt1(*scenario_.expect.audio_error_deg));
  if (scenario_.expect.vision_error_cm)
    check("vision object centres",
          !vision_errors_.empty() && max_vis <= *scenario_.expect.vision_error_cm,
          "max " + fmt1(max_vis) + " cm over " + std::to_string(vision_errors_.size()) +
              " localisations, bound " + fmt1(*scenario_.expect.vision_error_cm));
  if (scenario_.expect.focus_changes) {
    const auto got = static_cast<int>(focus_changes_.size());
    check("focus changes", got == *scenario_.expect.focus_changes,
          "got " + std::to_string(got) + ", expected " +
              std::to_string(*scenario_.expect.focus_changes));
  }
  s["checks"] = checks;
  s["passed"] = passed;
  log({{"type", "end"}, {"t", sim_s}, {"passed", passed}});
  events_.close();
  writeTable(dir_ / "table1.md", dir_ / "table1.csv");
  writePngAtomically(dir_ / "spectrogram.png", spectrogram());
  writePngAtomically(dir_ / "directions.png", directionPlot());
  writePngAtomically(dir_ / "map.png", mapPlot(last_map_, 600));
  writeFileAtomically(dir_ / "summary.json", s.dump(2) + "\n");
  writeHtml(s);
  return s;
}

}  // namespace avsa::tools
