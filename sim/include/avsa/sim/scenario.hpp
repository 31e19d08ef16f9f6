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
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "avsa/robot/types.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa::sim {

/// The form of an object that the scenario adds to the scene instead of a body of the model: a
/// flat plate 1 cm thick (a rectangle, a triangle, a disc or any simple polygon) facing the
/// robot at the zero pose, or a box or an upright cylinder; centred on its position.
struct ObjectShape {
  enum class Kind { kRectangle, kTriangle, kDisc, kPolygon, kBox, kCylinder };
  Kind kind = Kind::kRectangle;
  double width_cm = 10.0;   ///< rectangle and box width; triangle side; disc, cylinder diameter
  double height_cm = 10.0;  ///< rectangle, box and cylinder height
  double depth_cm = 1.0;    ///< box depth (a plate's thickness otherwise)
  /// kPolygon: the corners in the plate's plane as the robot sees it at the zero pose (x right,
  /// y up, cm), relative to the object's position, in order around the polygon.
  std::vector<Eigen::Vector2d> vertices_cm;
  Eigen::Vector3d rgb{0.04, 0.04, 0.04};  ///< 0..1
};

/// An object's orientation: yaw about the vertical, then pitch about its horizontal axis, then
/// roll about its normal (degrees, counter-clockwise positive, REP-103), from the orientation
/// that faces the robot at the zero pose. `face_robot`: turned to face the robot's head from
/// where it is (yaw and pitch computed, roll kept).
struct ObjectOrientation {
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  bool face_robot = false;
};

/// An object of the scene: a mocap body of the model (or one the scenario adds, `shape`), its
/// start position and orientation, and its sound.
struct ScenarioObject {
  std::string name;
  std::string body;
  std::optional<ObjectShape> shape;
  Eigen::Vector3d position_cm = Eigen::Vector3d::Zero();  ///< report frame (x right, y up, z fwd)
  ObjectOrientation orientation;
  std::optional<SoundSource> sound;  ///< silent until a `play` action
};

/// The robot at t = 0 (`robot:`): joints where they start, the servos' first targets (a robot
/// already turning) and the cameras' zoom.
struct RobotStartPose {
  std::vector<std::pair<robot::Joint, double>> joints_rad;   ///< positions at t = 0
  std::vector<std::pair<robot::Joint, double>> targets_rad;  ///< servo targets from t = 0
  std::optional<double> zoom;                                ///< both cameras, at t = 0
};

/// A teacher's answer given in advance: for a sound by its pitch, for a shape by its polygon or
/// its corner count.
struct TeacherAnswer {
  enum class Kind { kSound, kShape };
  Kind kind = Kind::kSound;
  double f0_hz = 0.0;
  int corners = 0;
  std::vector<Eigen::Vector2d> shape;  ///< a shape's corners (x right, y up); empty: by count
  std::string name;
};

/// One leg of a move: to a position (or by an offset from where the leg starts) at a speed.
struct MoveLeg {
  Eigen::Vector3d target_cm = Eigen::Vector3d::Zero();  ///< report frame
  bool relative = false;                                ///< `by_cm` instead of `to_cm`
  double speed_cm_s = 20.0;
};

/// What `wait_until` waits for (all of them at once).
struct WaitCondition {
  enum class Kind { kFocus, kFocusLeaves, kSettled, kVisible, kOnset, kTime };
  Kind kind = Kind::kTime;
  std::string object;  ///< kFocus, kFocusLeaves, kVisible, kOnset ("" for any sound)
  double value = 0.0;  ///< kSettled: seconds still; kTime: the simulated time
};

struct ScenarioAction {
  enum class Kind { kKey, kWait, kWaitSettled, kMove, kPlay, kStop, kParallel, kWaitUntil, kTurn };
  Kind kind = Kind::kWait;
  int line = 0;               ///< line in the scenario file (for messages)
  std::string field;          ///< its field, e.g. "timeline[3]" (for messages)
  std::string key;            ///< kKey: the key timestamp's label ("0" .. "6")
  std::string object;         ///< kMove, kPlay, kStop, kTurn
  double seconds = 0.0;       ///< kWait: duration; kWaitSettled, kWaitUntil: timeout
  double min_still_s = 0.5;   ///< kWaitSettled: the robot must stay still this long
  std::vector<MoveLeg> path;  ///< kMove: one leg or the waypoints of `path:`
  bool blocking = true;       ///< kMove, kTurn: false (`wait: false`) runs it in the background
  double after_s = 0.0;       ///< kPlay: the sound starts this long after the action
  double for_s = 0.0;         ///< kPlay: and stops this long after it started (0: until stopped)
  std::vector<std::vector<ScenarioAction>> branches;  ///< kParallel: sequences run side by side
  std::vector<WaitCondition> conditions;              ///< kWaitUntil
  ObjectOrientation turn;                             ///< kTurn: the orientation to turn to
  bool turn_relative = false;  ///< kTurn: `by_deg` (yaw, pitch, roll added) instead of `to_deg`
  double speed_deg_s = 30.0;   ///< kTurn
  /// The latest this action can end, from the start of its sequence: every wait at its timeout,
  /// moves at their speed (background ones too), turns of half a circle.
  double latest_end_s = 0.0;
};

/// Bounds for one object's errors (expect.objects.NAME).
struct ObjectBounds {
  std::optional<double> audio_error_deg;
  std::optional<double> vision_error_cm;
};

/// What the map holds at a key (expect.map): objects present or absent, localised by vision
/// (with depth) or not.
struct MapExpectation {
  std::string key;
  int line = 0;
  std::vector<std::string> present;
  std::vector<std::string> absent;
  std::vector<std::string> with_depth;
  std::vector<std::string> without_depth;
};

struct ScenarioExpectations {
  /// The focus at each key, in order ("any": whatever it is, none included).
  std::vector<std::string> focus_sequence;
  std::optional<double> audio_error_deg;  ///< every audio event's direction error at most
  std::optional<double> vision_error_cm;  ///< every vision object centre's error at most
  std::optional<int> focus_changes;  ///< the focus moves exactly this often (the first included)
  std::map<std::string, ObjectBounds> objects;  ///< per object
  std::vector<MapExpectation> map;
  std::optional<int> teacher_questions;  ///< the teacher is asked exactly this often
  /// Every key's focus decided by at least this much attention value (the contest before it).
  std::optional<double> min_margin;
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
  bool every_frame = false;  ///< `processing: every_frame` (else events)
  double audio_block_s = 0.01;
  std::vector<ScenarioObject> objects;
  std::vector<TeacherAnswer> teacher;
  RobotStartPose start_pose;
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
  /// Every `key` of the timeline in the order they come in the file, parallel branches included.
  [[nodiscard]] std::vector<const ScenarioAction*> keys() const;
  /// The simulated time the timeline takes at the most (its last action's latest_end_s; the
  /// bound the file's checks hold to an hour): for a progress line's total. The loop ends
  /// sooner when waits are met before their timeouts.
  [[nodiscard]] double timelineBoundS() const;
};

/// A room file (docs/acoustics.md, "Room files"): a scenario's `audio.room` mapping at its top
/// level, with the same fields, defaults and checks (errors name the field as `room.FIELD`),
/// for `avsa audio-sim --room-file`.
RoomConfig loadRoomFile(const std::filesystem::path& file);

}  // namespace avsa::sim
