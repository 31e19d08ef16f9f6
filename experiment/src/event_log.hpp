#pragma once
// The lines of events.jsonl (docs/loop.md, "Outputs"), each kind written by one function here:
// `avsa run` on every backend and the environment's step events use them, so that the same
// event reads the same everywhere.
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "avsa/attention/loop.hpp"

namespace avsa::experiment::events {

/// {"type": "vision_event", t, reason, clusters (left), clusters_right, with_depth}.
nlohmann::json visionEvent(double t, const std::string& reason,
                           const vision::StereoPerception* perception);
/// {"type": "audio_event", t, kind (onset | offset), f0_hz, broadband, h_alpha_head_deg (the
/// head frame's lateral angle), azimuth_deg (the report frame)}.
nlohmann::json audioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o);
/// The attention round's own log line (attention::Decision::log) with "type": "attention".
nlohmann::json decision(const attention::Decision& d);
/// {"type": "gaze", t, target_cm (report frame), the commanded joints in degrees}.
nlohmann::json gaze(double t, const Eigen::Vector3d& target_report_cm,
                    const robot::GazeCommand& command);
/// {"type": "key", t, key, focus ("" for none)}.
nlohmann::json key(double t, const std::string& key, const std::optional<std::string>& focus);
/// {"type": "teacher", t, question, answer (null when declined)}.
nlohmann::json teacher(const attention::Question& q, const std::optional<std::string>& answer);

/// A rounding to 0.1 of each coordinate, as the log writes positions.
nlohmann::json vec(const Eigen::Vector3d& v);

/// An observer that writes the loop's vision events, audio events and attention rounds (the
/// lines above) to `sink`.
class EventLog final : public attention::LoopObserver {
 public:
  explicit EventLog(std::function<void(nlohmann::json)> sink) : sink_(std::move(sink)) {}
  void onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
               const vision::StereoPerception* perception) override;
  void onAudioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) override;
  void onDecision(const attention::Decision& d, const attention::AttentionMap& map) override;

 private:
  std::function<void(nlohmann::json)> sink_;
};

}  // namespace avsa::experiment::events
