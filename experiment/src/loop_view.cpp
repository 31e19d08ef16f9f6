#include "loop_view.hpp"

namespace avsa::experiment {

void LoopViewTracker::onAudioEvent(const audio::AudioEvent&,
                                   const attention::AuditoryObservation& o) {
  if (o.onset) ++view_.onsets;
}

void LoopViewTracker::onDecision(const attention::Decision& d, const attention::AttentionMap&) {
  view_.focus = d.focus;
  for (const auto& s : d.stimuli) {
    if (s.kind == attention::Stimulus::Kind::kOnset) ++view_.onsets_by_object[s.object];
  }
}

void ObserverFanOut::onFrame(const robot::StereoFrame& frame,
                             const std::optional<std::string>& event,
                             const vision::StereoPerception* perception) {
  for (auto* o : observers_) o->onFrame(frame, event, perception);
}

void ObserverFanOut::onAudioFrames(const std::vector<audio::AnalysisFrame>& frames,
                                   double head_yaw_deg) {
  for (auto* o : observers_) o->onAudioFrames(frames, head_yaw_deg);
}

void ObserverFanOut::onAudioEvent(const audio::AudioEvent& e,
                                  const attention::AuditoryObservation& a) {
  for (auto* o : observers_) o->onAudioEvent(e, a);
}

void ObserverFanOut::onDecision(const attention::Decision& d, const attention::AttentionMap& map) {
  for (auto* o : observers_) o->onDecision(d, map);
}

void ObserverFanOut::onGaze(double t, const Eigen::Vector3d& target,
                            const robot::GazeCommand& cmd) {
  for (auto* o : observers_) o->onGaze(t, target, cmd);
}

}  // namespace avsa::experiment
