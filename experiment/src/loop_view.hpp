#pragma once
// What a scenario's timeline may wait for (sim::LoopView), gathered from the loop as it runs, and
// an observer that hands the loop's events to several others.
#include <vector>

#include "avsa/attention/loop.hpp"
#include "avsa/sim/scenario_player.hpp"

namespace avsa::experiment {

/// The focus after each attention round and the sound onsets heard, in all and by the object
/// attention took each for.
class LoopViewTracker final : public attention::LoopObserver {
 public:
  void onAudioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) override;
  void onDecision(const attention::Decision& d, const attention::AttentionMap& map) override;
  [[nodiscard]] const sim::LoopView& view() const { return view_; }

 private:
  sim::LoopView view_;
};

/// Every event to each observer, in order.
class ObserverFanOut final : public attention::LoopObserver {
 public:
  explicit ObserverFanOut(std::vector<attention::LoopObserver*> observers)
      : observers_(std::move(observers)) {}
  void onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
               const vision::StereoPerception* perception) override;
  void onAudioFrames(const std::vector<audio::AnalysisFrame>& frames, double head_yaw_deg) override;
  void onAudioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) override;
  void onDecision(const attention::Decision& d, const attention::AttentionMap& map) override;
  void onGaze(double t, const Eigen::Vector3d& target, const robot::GazeCommand& cmd) override;

 private:
  std::vector<attention::LoopObserver*> observers_;
};

}  // namespace avsa::experiment
