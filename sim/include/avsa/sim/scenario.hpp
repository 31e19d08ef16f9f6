#pragma once
// Scenario files (docs/scenario-format.md): the scene, its objects and sounds, the sensors, the
// knowledge and the teacher's answers, a timeline of actions and the expectations that
// `avsa run` checks. The scene they run in is scene_model.hpp; the timeline's player
// scenario_player.hpp.
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avsa/sim/sim_robot.hpp"

namespace avsa::sim {

/// The form of an object that the scenario adds to the scene (a flat plate facing the robot at
/// the zero pose, 1 cm thick, or a disc), instead of a body of the model.
struct ObjectShape {
  enum class Kind { kRectangle, kTriangle, kDisc };
  Kind kind = Kind::kRectangle;
  double width_cm = 10.0;                 ///< rectangle width; triangle side; disc diameter
  double height_cm = 10.0;                ///< rectangle height
  Eigen::Vector3d rgb{0.04, 0.04, 0.04};  ///< 0..1
};

/// An object of the scene: a mocap body of the model (or one the scenario adds, `shape`), its
/// start position and its sound.
struct ScenarioObject {
  std::string name;
  std::string body;
  std::optional<ObjectShape> shape;
  Eigen::Vector3d position_cm = Eigen::Vector3d::Zero();  ///< report frame (x right, y up, z fwd)
  std::optional<SoundSource> sound;                       ///< silent until a `play` action
};

/// A teacher's answer given in advance: for a sound by its pitch, for a shape by corner count.
struct TeacherAnswer {
  enum class Kind { kSound, kShape };
  Kind kind = Kind::kSound;
  double f0_hz = 0.0;
  int corners = 0;
  std::string name;
};

struct ScenarioAction {
  enum class Kind { kKey, kWait, kWaitSettled, kMove, kPlay, kStop };
  Kind kind = Kind::kWait;
  int line = 0;              ///< line in the scenario file (for messages)
  std::string key;           ///< kKey: the key timestamp's label ("0" .. "6")
  std::string object;        ///< kMove, kPlay, kStop
  double seconds = 0.0;      ///< kWait: duration; kWaitSettled: timeout; kPlay: 0 = until stopped
  double min_still_s = 0.5;  ///< kWaitSettled: the robot must stay still this long
  Eigen::Vector3d target_cm = Eigen::Vector3d::Zero();  ///< kMove: report frame
  bool relative = false;                                ///< kMove: `by_cm` instead of `to_cm`
  double speed_cm_s = 20.0;                             ///< kMove
};

struct ScenarioExpectations {
  std::vector<std::string> focus_sequence;  ///< focus at each key, in order
  std::optional<double> audio_error_deg;    ///< every audio event's direction error at most
  std::optional<double> vision_error_cm;    ///< every vision object centre's error at most
  std::optional<int> focus_changes;  ///< the focus moves exactly this often (the first included)
};

/// A change of one field of a scenario file, as `avsa run --set PATH=VALUE` gives it: PATH is
/// the field's dotted path (list entries by index: `timeline.3.wait`), VALUE is YAML.
struct ScenarioOverride {
  std::string path;
  std::string value;
  /// "PATH=VALUE"; throws avsa::Error for anything else.
  static ScenarioOverride parse(const std::string& spec);
};

struct Scenario {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path model;      ///< MJCF scene, resolved against the scenario's folder
  std::filesystem::path knowledge;  ///< knowledge base (YAML); empty: start with none
  std::uint64_t seed = 1;
  SimRobotConfig robot;  ///< sensors (image size, render quality) and acoustics
  double frame_rate_hz = 10.0;
  double audio_block_s = 0.01;
  std::vector<ScenarioObject> objects;
  std::vector<TeacherAnswer> teacher;
  std::vector<ScenarioAction> timeline;
  ScenarioExpectations expect;

  /// Reads and checks a scenario file. Throws avsa::Error naming the file, the line and the
  /// field for unknown keys, wrong types, out-of-range values and references to missing
  /// objects; the model itself is checked when it is loaded. `overrides` change fields of the
  /// file before it is checked (creating mappings on the way, a list index up to its size
  /// appends); the same checks apply, and an error in an overridden value names its --set.
  static Scenario load(const std::filesystem::path& file,
                       std::span<const ScenarioOverride> overrides = {});
  [[nodiscard]] const ScenarioObject* object(const std::string& name) const;
};

}  // namespace avsa::sim
