#pragma once
// Record and replay of a robot session (docs/architecture.md, "The loop": the third backend). A
// recording is a folder:
//   session.json        format, backend, report-frame origin, frame count, sample count
//   frames.jsonl        one line per stereo frame: t, sequence, both cameras' intrinsics,
//                       poses and zoom; the images are frames/NNNNNN_left.png, _right.png
//   audio.wav           the four microphone channels, 48 kHz float32, from sample 0
//   joints.jsonl        the joint state at the start and after every advance of the clock
//   audio_blocks.jsonl  the blocks readAudio returned (first sample, length), in order
//   commands.jsonl      every gaze command, with the time it was given
// PNG and float WAV are lossless and JSON numbers round-trip, so a replay feeds the stack the
// very bytes the live run saw.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "avsa/robot/robot_io.hpp"

namespace avsa::robot {

/// A RobotIO that passes everything through to another one and records it.
class RecordingRobot final : public RobotIO {
 public:
  /// Creates `dir` (which must not exist or be empty). `report_origin_world` is stored so that
  /// a replay can report in the same frame.
  RecordingRobot(RobotIO& inner, std::filesystem::path dir,
                 const Eigen::Vector3d& report_origin_world, std::string backend = "sim");
  ~RecordingRobot() override;
  RecordingRobot(const RecordingRobot&) = delete;
  RecordingRobot& operator=(const RecordingRobot&) = delete;

  StereoFrame captureStereo() override;
  void command(const GazeCommand& command) override;
  [[nodiscard]] JointState jointState() const override;
  [[nodiscard]] Timestamp now() const override { return inner_.now(); }
  void advance(double seconds) override;
  AudioBlock readAudio() override;

  /// Writes the audio and the session file; called by the destructor if not before.
  void close();

 private:
  RobotIO& inner_;
  std::filesystem::path dir_;
  Eigen::Vector3d origin_;
  std::string backend_;
  std::ofstream frames_;
  std::ofstream joints_;
  std::ofstream commands_;
  std::ofstream blocks_;
  AudioBlock audio_;
  std::uint64_t frame_count_ = 0;
  bool closed_ = false;
};

/// A RobotIO that plays a recording back: the clock advances as the caller says, frames,
/// audio and joint states come from the recording at that time, commands are only logged.
/// The recording is read as the replay goes (memory does not grow with its length); every
/// file is checked once when the replay opens.
class ReplayRobot final : public RobotIO {
 public:
  /// Reads and checks the session; throws avsa::Error naming the file and what is wrong.
  explicit ReplayRobot(const std::filesystem::path& dir);
  ~ReplayRobot() override;
  ReplayRobot(const ReplayRobot&) = delete;
  ReplayRobot& operator=(const ReplayRobot&) = delete;

  /// The next recorded frame; its time must be the clock's (within 1 ms): a replay driven
  /// differently from the live run is an error, not silent garbage.
  StereoFrame captureStereo() override;
  void command(const GazeCommand& command) override { commands_.push_back(command); }
  [[nodiscard]] JointState jointState() const override;
  [[nodiscard]] Timestamp now() const override { return t_; }
  void advance(double seconds) override;
  AudioBlock readAudio() override;

  [[nodiscard]] const Eigen::Vector3d& reportOrigin() const { return origin_; }
  [[nodiscard]] bool finished() const;
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] const std::vector<GazeCommand>& commands() const { return commands_; }

 private:
  struct Streams;  ///< the open files and the window of joint states around now
  /// Reads joint states until the window's first is the last at or before now.
  void settleJoints();

  std::filesystem::path dir_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::unique_ptr<Streams> streams_;
  std::int64_t audio_first_sample_ = 0;
  std::int64_t next_sample_ = 0;
  std::size_t next_frame_ = 0;
  Timestamp t_ = 0.0;
  Timestamp last_joint_t_ = 0.0;
  double duration_ = 0.0;
  std::vector<GazeCommand> commands_;
};

}  // namespace avsa::robot
