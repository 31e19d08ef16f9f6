#include "event_log.hpp"

#include <cmath>

#include "avsa/robot/frames.hpp"

namespace avsa::experiment::events {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {std::round(v.x() * 10) / 10, std::round(v.y() * 10) / 10, std::round(v.z() * 10) / 10};
}

nlohmann::json visionEvent(double t, const std::string& reason,
                           const vision::StereoPerception* perception) {
  int depth = 0;
  if (perception != nullptr)
    for (const auto& s : perception->stereo) depth += s.has_depth ? 1 : 0;
  return {{"type", "vision_event"},
          {"t", t},
          {"reason", reason},
          {"clusters", perception ? perception->left_polygons.size() : 0},
          {"clusters_right", perception ? perception->right_polygons.size() : 0},
          {"with_depth", depth}};
}

nlohmann::json audioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) {
  return {{"type", "audio_event"},
          {"t", e.t},
          {"kind", o.onset ? "onset" : "offset"},
          {"f0_hz", e.f0_hz},
          {"broadband", e.broadband},
          {"h_alpha_head_deg", e.h_alpha_deg},
          {"azimuth_deg", o.azimuth_deg}};
}

nlohmann::json decision(const attention::Decision& d) {
  nlohmann::json line = d.log;
  line["type"] = "attention";
  return line;
}

nlohmann::json gaze(double t, const Eigen::Vector3d& target_report_cm,
                    const robot::GazeCommand& cmd) {
  return {{"type", "gaze"},
          {"t", t},
          {"target_cm", vec(target_report_cm)},
          {"body_yaw_deg", robot::radToDeg(cmd.body_yaw.value_or(0))},
          {"neck_pan_deg", robot::radToDeg(cmd.neck_pan.value_or(0))},
          {"neck_tilt_deg", robot::radToDeg(cmd.neck_tilt.value_or(0))},
          {"camera_pan_deg", robot::radToDeg(cmd.camera_pan.value_or(0))},
          {"camera_tilt_deg", robot::radToDeg(cmd.camera_tilt.value_or(0))}};
}

nlohmann::json key(double t, const std::string& key, const std::optional<std::string>& focus) {
  return {{"type", "key"}, {"t", t}, {"key", key}, {"focus", focus.value_or("")}};
}

nlohmann::json teacher(const attention::Question& q, const std::optional<std::string>& answer) {
  return {{"type", "teacher"},
          {"t", q.t},
          {"question", q.text},
          {"answer", answer ? nlohmann::json(*answer) : nlohmann::json(nullptr)}};
}

void EventLog::onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
                       const vision::StereoPerception* perception) {
  if (event) sink_(visionEvent(frame.t, *event, perception));
}

void EventLog::onAudioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) {
  sink_(audioEvent(e, o));
}

void EventLog::onDecision(const attention::Decision& d, const attention::AttentionMap&) {
  sink_(decision(d));
}

}  // namespace avsa::experiment::events
