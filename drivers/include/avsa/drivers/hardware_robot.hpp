#pragma once
// The hardware backend: the stereo cameras (VideoCapture), their VISCA pan/tilt/zoom heads, the
// ALSA microphones and the Modbus motor controller behind one robot::RobotIO, on wall-clock
// time. A backend config file (YAML, docs/hardware.md) names the devices.
#include <chrono>
#include <filesystem>
#include <memory>

#include "avsa/drivers/alsa_microphones.hpp"
#include "avsa/drivers/modbus_motors.hpp"
#include "avsa/drivers/video_cameras.hpp"
#include "avsa/drivers/visca_camera.hpp"
#include "avsa/robot/kinematics.hpp"
#include "avsa/robot/robot_io.hpp"

namespace avsa::drivers {

struct HardwareConfig {
  VideoCameraConfig left{"left", "", 34.0};
  VideoCameraConfig right{"right", "", 34.0};
  double pairing_tolerance_s = 0.01;
  ViscaConfig ptz_left;
  ViscaConfig ptz_right;
  AlsaMicrophoneConfig microphones;
  ModbusMotorConfig motors;
  double baseline_m = 0.065;  ///< camera spacing (models/sig.xml)

  /// Reads a backend config file; throws avsa::Error naming the file, line and field.
  static HardwareConfig load(const std::filesystem::path& file);
};

class HardwareRobot final : public robot::RobotIO {
 public:
  /// Opens every device; a missing one is an error naming it (the motors are then held).
  explicit HardwareRobot(HardwareConfig config);
  ~HardwareRobot() override;

  robot::StereoFrame captureStereo() override;
  void command(const robot::GazeCommand& command) override;
  /// The state read at the last advance of the clock (one controller request and one PTZ
  /// inquiry per step, however often the loop asks), as the simulator's changes only by steps.
  [[nodiscard]] robot::JointState jointState() const override;
  /// The session clock: the time advance() has reached (at or behind the wall clock since
  /// construction).
  [[nodiscard]] robot::Timestamp now() const override;
  /// Runs the session clock on by `seconds`, waiting until the wall clock has reached it.
  void advance(double seconds) override;
  robot::AudioBlock readAudio() override;

 private:
  /// Runs f; if it throws (a device missing, timing out, answering garbage or an exception),
  /// the motors are commanded to hold before the error goes up.
  template <class F>
  auto safely(F&& f) -> decltype(f());
  void commandNow(const robot::GazeCommand& command);
  [[nodiscard]] robot::JointState readState() const;
  robot::StereoFrame captureNow();
  robot::AudioBlock readAudioNow();

  HardwareConfig c_;
  std::unique_ptr<StereoCapture> cameras_;
  std::unique_ptr<ViscaCamera> ptz_left_;
  std::unique_ptr<ViscaCamera> ptz_right_;
  std::unique_ptr<AlsaMicrophones> mics_;
  std::unique_ptr<ModbusMotors> motors_;
  robot::SigKinematics kinematics_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double clock_ = 0.0;  ///< the session time advance() has reached
  double zoom_ = 1.0;
  robot::JointState state_;
};

}  // namespace avsa::drivers
