#pragma once
// The one interface that perception and attention talk to. Backends: sim::SimRobot (MuJoCo +
// OSMesa), and later the hardware drivers and the replay of a recorded session.
#include "avsa/robot/types.hpp"

namespace avsa::robot {

/// Stereo camera pair.
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// Captures both cameras at the current instant of the session clock.
  virtual StereoFrame captureStereo() = 0;
};

/// Joint servos and the cameras' pan/tilt/zoom heads.
class MotorControl {
 public:
  virtual ~MotorControl() = default;
  /// Sets new targets; targets outside a joint's range are clamped to it.
  virtual void command(const GazeCommand& command) = 0;
  [[nodiscard]] virtual JointState jointState() const = 0;
};

/// The four microphones.
class MicrophoneSource {
 public:
  virtual ~MicrophoneSource() = default;
  /// Every sample captured since the previous call (the first call: since the session began),
  /// contiguous on the session's sample clock.
  virtual AudioBlock readAudio() = 0;
};

/// A robot: cameras, motors, microphones and the session clock.
class RobotIO : public CameraSource, public MotorControl, public MicrophoneSource {
 public:
  /// Seconds on the session clock.
  [[nodiscard]] virtual Timestamp now() const = 0;
  /// Lets the session clock run on by `seconds` (simulation: steps the physics in lockstep;
  /// hardware: waits).
  virtual void advance(double seconds) = 0;
};

}  // namespace avsa::robot
