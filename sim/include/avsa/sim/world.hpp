#pragma once
// The simulated world: a MuJoCo model of the SIG robot in a scene, its position servos with
// speed limits, the cameras' zoom, scripted (mocap) bodies and ground truth.
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "avsa/robot/frames.hpp"
#include "avsa/robot/types.hpp"

struct mjModel_;
struct mjData_;

namespace avsa::sim {

/// A joint's range and servo limits as compiled from the model (radians, rad/s).
struct JointInfo {
  std::string name;
  double lower = 0.0;  ///< joint range (the stoppers)
  double upper = 0.0;
  double ctrl_lower = 0.0;  ///< servo set-point range (range plus the model's over-travel)
  double ctrl_upper = 0.0;
  double speed_limit = 0.0;  ///< servo set-points slew at most this fast
};

/// A joint reaching one of its stoppers while moving.
struct StopperHit {
  robot::Timestamp t = 0.0;  ///< simulated time of the step in which the contact began
  robot::Joint joint = robot::Joint::kBodyYaw;
  bool upper = false;  ///< the upper (true) or lower stopper
  double speed = 0.0;  ///< joint speed just before the contact, rad/s
};

/// Lighting of a scene, relative to its model's (docs/rendering.md, "Lighting"): every light
/// (the model's and the headlight) scaled and tinted, and the model's lights turned about the
/// vertical, as daylight or a lamp varies from one room or hour to another.
struct Lighting {
  double scale = 1.0;       ///< diffuse, ambient and specular of every light (1: the model's)
  double rotate_deg = 0.0;  ///< the model's lights turned about the world's vertical axis
  std::array<double, 3> tint = {1.0, 1.0, 1.0};  ///< per colour channel (1: white)

  struct Problem {
    std::string field;     ///< scale, rotate_deg or tint
    std::string expected;  ///< the range
  };
  /// The first field out of range, if any.
  [[nodiscard]] std::optional<Problem> check() const;
};

class World {
 public:
  /// Loads and compiles an MJCF file. Throws avsa::Error with MuJoCo's message and the file
  /// name if the file is missing or malformed, or if it lacks the robot's joints, servos,
  /// cameras or the custom numerics that models/sig.xml documents.
  explicit World(const std::filesystem::path& model_file);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  [[nodiscard]] const std::filesystem::path& modelFile() const { return model_file_; }
  [[nodiscard]] const mjModel_& model() const { return *model_; }
  [[nodiscard]] const mjData_& data() const { return *data_; }

  // --- time ---
  [[nodiscard]] robot::Timestamp time() const;
  [[nodiscard]] double timestep() const;
  /// Advances by `seconds`, rounded to whole physics steps.
  void step(double seconds);
  /// Steps until nothing moves (servos and zoom have arrived), at most `max_seconds`.
  /// Returns whether it settled.
  bool settle(double max_seconds = 10.0);

  // --- joints ---
  [[nodiscard]] const JointInfo& joint(robot::Joint j) const;
  /// Sets a joint's target; the servo's set-point slews there at the speed limit. Targets are
  /// clamped to the servo range: beyond the joint range the joint stops on its stopper.
  void setJointTarget(robot::Joint j, double rad);
  /// Puts a joint at `rad` at once (clamped to its range), at rest, its servo's set-point and
  /// target there too: a start pose, not a motion.
  void setJointPosition(robot::Joint j, double rad);
  /// Applies a gaze command; camera pan, tilt and zoom go to both cameras.
  void command(const robot::GazeCommand& cmd);
  [[nodiscard]] double jointPosition(robot::Joint j) const;
  [[nodiscard]] double jointVelocity(robot::Joint j) const;
  /// World position of a joint's axis anchor (where its motor sits).
  [[nodiscard]] Eigen::Vector3d jointAnchor(robot::Joint j) const;
  [[nodiscard]] robot::JointState jointState() const;
  /// Any joint moving faster than the model's moving threshold, a servo still slewing, or a
  /// zoom still changing.
  [[nodiscard]] bool isMoving() const;
  /// Stopper contacts since the last call.
  std::vector<StopperHit> takeStopperHits();

  // --- cameras ---
  [[nodiscard]] int cameraId(std::string_view camera) const;  ///< throws listing the cameras
  [[nodiscard]] std::vector<std::string> cameraNames() const;
  /// Sets the zoom target (factor 1 = wide .. zoomMax()); the zoom moves at the model's rate.
  void setZoom(std::string_view camera, double zoom);
  /// Sets the zoom at once (a start pose), target and current alike.
  void setZoomNow(std::string_view camera, double zoom);
  [[nodiscard]] double zoom(std::string_view camera) const;
  [[nodiscard]] double zoomMax() const { return zoom_max_; }
  /// Current vertical field of view (radians) of a camera, given its zoom.
  [[nodiscard]] double cameraFovy(std::string_view camera) const;
  /// Pose of a camera's optical frame (x right, y down, z forward) in the world.
  [[nodiscard]] Eigen::Isometry3d cameraPose(std::string_view camera) const;

  // --- lighting ---
  /// Sets the lighting relative to the model's own (the same call twice gives the same
  /// scene). Throws avsa::Error naming the field out of range.
  void setLighting(const Lighting& lighting);

  // --- bodies, sites, ground truth ---
  /// Moves a mocap body (a scripted object). Throws if `body` is not a mocap body.
  void setMocapPose(std::string_view body, const Eigen::Vector3d& position,
                    const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity());
  [[nodiscard]] Eigen::Isometry3d bodyPose(std::string_view body) const;
  [[nodiscard]] Eigen::Isometry3d sitePose(std::string_view site) const;
  /// The report frame: origin at the camera midpoint at the zero pose.
  [[nodiscard]] const robot::ReportFrame& reportFrame() const { return report_frame_; }
  /// A <custom><numeric> value of the model; throws naming the field if absent.
  [[nodiscard]] std::vector<double> numeric(std::string_view name) const;

 private:
  struct Servo {
    int joint_id = -1;
    int actuator_id = -1;
    int qpos_adr = -1;
    int dof_adr = -1;
    double target = 0.0;
    double setpoint = 0.0;
    bool was_beyond = false;  ///< beyond a stopper in the previous step
  };
  struct Zoom {
    int camera_id = -1;
    double wide_fovy_deg = 0.0;
    double current = 1.0;
    double target = 1.0;
  };
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };

  void stepOnce();
  void applyZoomToModel(Zoom& z);
  [[nodiscard]] int requireId(int type, std::string_view name, std::string_view what) const;
  [[nodiscard]] const Zoom& zoomOf(std::string_view camera) const;

  /// The model's own lights, as compiled (setLighting works from them).
  struct LightBase {
    std::vector<float> diffuse, ambient, specular;  // 3 per light
    std::vector<double> pos, dir;                   // 3 per light
    std::array<float, 3> head_diffuse{}, head_ambient{}, head_specular{};
  };

  std::filesystem::path model_file_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  LightBase light_base_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  std::array<JointInfo, robot::kJointCount> joints_;
  std::array<Servo, robot::kJointCount> servos_;
  std::vector<Zoom> zooms_;
  std::vector<StopperHit> stopper_hits_;
  double zoom_max_ = 1.0;
  double zoom_rate_ = 1.0;
  double moving_threshold_ = 0.0;
  robot::ReportFrame report_frame_;
};

/// Installs MuJoCo error and warning handlers (once per process): errors become avsa::Error
/// exceptions carrying MuJoCo's message instead of terminating the process.
void installMujocoErrorHandlers();

}  // namespace avsa::sim
