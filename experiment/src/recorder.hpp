#pragma once
// What `avsa run` records while the loop runs and the report it writes afterwards
// (events.jsonl, table1.md/csv, summary.json, PNGs, run.mp4, report.html).
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "avsa/attention/loop.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/scene_model.hpp"

namespace avsa::experiment {

struct RecorderOptions {
  bool video = true;  ///< write run.mp4
};

/// The loop's observer: logs every event to events.jsonl as it happens and keeps what the
/// report needs. Ground truth comes from the scenario player.
class RunRecorder final : public attention::LoopObserver {
 public:
  RunRecorder(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
              const sim::SimRobot& robot, std::filesystem::path dir, RecorderOptions options);

  void onFrame(const robot::StereoFrame& frame, const std::optional<std::string>& event,
               const vision::StereoPerception* perception) override;
  void onAudioFrames(const std::vector<audio::AnalysisFrame>& frames, double head_yaw_deg) override;
  void onAudioEvent(const audio::AudioEvent& e, const attention::AuditoryObservation& o) override;
  void onDecision(const attention::Decision& d, const attention::AttentionMap& map) override;
  void onGaze(double t, const Eigen::Vector3d& target, const robot::GazeCommand& cmd) override;

  /// A key timestamp of the timeline was reached now.
  void onKey(const std::string& key, double t, const attention::AttentionMap& map);
  /// A scenario action happened (logged).
  void log(nlohmann::json line);
  /// The teacher was asked (logged and counted).
  void onQuestion(const attention::Question& q, const std::optional<std::string>& answer);
  /// Writes the report files; returns the summary.
  nlohmann::json finish(const attention::AttentionLoop& loop, double wall_s);

 private:
  struct KeyRow {
    std::string key;
    double t = 0.0;
    std::optional<std::string> focus;
    robot::AttentionAngles focus_angles;
    attention::AttentionMap map;
    std::map<std::string, Eigen::Vector3d> truth_world;
    std::map<std::string, std::vector<Eigen::Vector3d>> corners_cm;  ///< local, per object
    std::map<std::string, double> sound_h;                           ///< since the previous key
    std::optional<attention::FocusContest> contest;  ///< the last one before the key
  };
  struct AudioErr {
    double t = 0.0;
    std::string object;
    double measured = 0.0;
    double truth = 0.0;
    bool moving = false;
    double lateral_measured = 0.0;  ///< the ear pair's lateral angle (head frame, + right)
    double lateral_truth = 0.0;
    std::optional<double> truth_onset_t;  ///< the rendered onset it was scored against
  };
  [[nodiscard]] double truthAzimuthDeg(const std::string& object) const;
  /// What an ear pair measures: the lateral angle asin(u . e), u toward the source from the
  /// head's centre, e the ear axis (to the right), with the head's pose at time t.
  [[nodiscard]] double truthLateralDeg(const std::string& object, double t) const;
  std::deque<std::pair<double, Eigen::Isometry3d>> head_history_;  ///< the last seconds
  [[nodiscard]] std::optional<std::string> soundingObject(double f0_hz) const;
  /// An onset of a source as rendered: when its direct sound reaches the head, from where.
  struct TruthOnset {
    std::string object;
    double t = 0.0;
    double lateral_deg = 0.0;  ///< the ear pair's lateral angle then
    double azimuth_deg = 0.0;  ///< report frame
    bool matched = false;      ///< an onset event was scored against it
  };
  /// Adds the onsets whose direct sound reached the head since the last call.
  void trackTruth();
  /// The truth onset an onset event is of, or nullptr.
  TruthOnset* matchTruth(const audio::AudioEvent& e);
  std::vector<TruthOnset> truth_onsets_;
  std::map<std::string, double> emission_checked_;  ///< per object: emission time seen up to
  int unmatched_onsets_ = 0;                        ///< onset events of no source
  /// summary.json's figures (all but the checks).
  [[nodiscard]] nlohmann::json metrics(const attention::AttentionLoop& loop, double wall_s) const;
  void writeAudioDirections(const std::filesystem::path& file) const;
  void writeTable(const std::filesystem::path& md, const std::filesystem::path& csv) const;
  void writeHtml(const nlohmann::json& summary) const;

  const sim::Scenario& scenario_;
  const sim::ScenarioPlayer& player_;
  const sim::SimRobot& robot_;
  std::filesystem::path dir_;
  RecorderOptions options_;
  std::ofstream events_;
  cv::VideoWriter video_;
  bool video_failed_ = false;
  cv::Mat last_left_;
  std::optional<vision::StereoPerception> last_perception_;
  attention::AttentionMap last_map_;
  std::map<std::string, std::vector<Eigen::Vector3d>> corners_cm_;  ///< latest, per object
  std::map<std::string, double> sound_h_since_key_;
  std::vector<KeyRow> keys_;
  // Figs. 11e/f of the run
  std::optional<SpectrogramColumns> spectrogram_;  ///< from the first frame with a spectrum
  std::vector<PitchMark> pitch_marks_;
  std::vector<DirectionMark> direction_marks_;  ///< measured and true, per frame
  std::vector<AudioErr> frame_errors_;
  std::vector<AudioErr> event_errors_;
  std::vector<nlohmann::json> vision_errors_;
  std::vector<nlohmann::json> first_localisation_;
  std::vector<std::string> localised_;  ///< objects already reported in first_localisation_
  int decisions_ = 0;
  int questions_ = 0;
  std::optional<attention::FocusContest> last_contest_;
  std::set<std::string> played_;  ///< objects whose sound played at some time
  std::set<std::string> seen_;    ///< objects in the left camera's view at a vision event
  int truncated_frames_ = 0;      ///< frames whose graph extraction reached its work bound
  nlohmann::json focus_changes_ = nlohmann::json::array();  ///< t, from, to, cause
};

}  // namespace avsa::experiment
