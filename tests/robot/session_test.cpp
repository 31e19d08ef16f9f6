#include "avsa/robot/session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"

namespace avsa::robot {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A robot whose sensors are functions of time: a frame with a moving bright column, a tone on
/// four channels, a joint that follows its command at 1 rad/s.
class FakeRobot final : public RobotIO {
 public:
  StereoFrame captureStereo() override {
    StereoFrame f;
    f.t = t_;
    f.sequence = seq_++;
    for (auto* c : {&f.left, &f.right}) {
      c->camera = c == &f.left ? "left" : "right";
      c->rgb = cv::Mat(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
      c->rgb.col(static_cast<int>(seq_ % 32)).setTo(cv::Scalar(250, 200, 100));
      c->intrinsics = CameraIntrinsics::fromVerticalFov(0.6, 32, 24);
      c->world_from_camera.translation() =
          Eigen::Vector3d(0.1, c == &f.left ? 0.0325 : -0.0325, 1.2);
      c->world_from_camera.linear() =
          Eigen::AngleAxisd(0.1 * t_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    return f;
  }
  void command(const GazeCommand& c) override { target_ = c.body_yaw.value_or(target_); }
  [[nodiscard]] JointState jointState() const override {
    JointState q;
    q.t = t_;
    q.position[0] = yaw_;
    q.target[0] = target_;
    q.moving[0] = std::abs(target_ - yaw_) > 1e-9;
    return q;
  }
  [[nodiscard]] Timestamp now() const override { return t_; }
  void advance(double s) override {
    for (int i = 0; i < 10; ++i) {  // sums time as a simulator does: in small steps
      t_ += s / 10;
      yaw_ += std::clamp(target_ - yaw_, -0.1 * s, 0.1 * s);
    }
  }
  AudioBlock readAudio() override {
    AudioBlock b;
    b.first_sample = next_;
    const auto end = static_cast<std::int64_t>(std::floor(t_ * AudioBlock::kSampleRate + 1e-6));
    for (auto n = next_; n < end; ++n) {
      for (int c = 0; c < AudioBlock::kChannels; ++c)
        b.channels[static_cast<std::size_t>(c)].push_back(
            static_cast<float>(0.1 * std::sin(0.01 * static_cast<double>(n) + c)));
    }
    next_ = end;
    return b;
  }

 private:
  double t_ = 0.0;
  double yaw_ = 0.0;
  double target_ = 0.0;
  std::uint64_t seq_ = 0;
  std::int64_t next_ = 0;
};

fs::path tempDir(const std::string& name) {
  const fs::path d = avsa::test::processTempDir("avsa_session") / name;
  fs::remove_all(d);
  return d;
}

TEST(Session, AReplayGivesTheLiveRunsFramesAudioAndJointStatesExactly) {
  const fs::path dir = tempDir("exact");
  FakeRobot live;
  std::vector<StereoFrame> frames;
  std::vector<AudioBlock> audio;
  std::vector<JointState> joints;
  {
    RecordingRobot rec(live, dir, {0.1, 0, 1.2});
    GazeCommand turn;
    turn.body_yaw = 0.05;
    rec.command(turn);
    for (int k = 0; k < 30; ++k) {
      rec.advance(0.01);
      audio.push_back(rec.readAudio());
      joints.push_back(rec.jointState());
      if (k % 10 == 0) frames.push_back(rec.captureStereo());
    }
  }
  ReplayRobot replay(dir);
  EXPECT_EQ(replay.reportOrigin(), Eigen::Vector3d(0.1, 0, 1.2));
  int f = 0;
  for (int k = 0; k < 30; ++k) {
    replay.advance(0.01);
    const auto b = replay.readAudio();
    ASSERT_EQ(b.first_sample, audio[static_cast<std::size_t>(k)].first_sample);
    EXPECT_EQ(b.channels, audio[static_cast<std::size_t>(k)].channels);
    const auto q = replay.jointState();
    EXPECT_EQ(q.t, joints[static_cast<std::size_t>(k)].t);  // the live clock, bit for bit
    EXPECT_EQ(q.position, joints[static_cast<std::size_t>(k)].position);
    EXPECT_EQ(q.moving, joints[static_cast<std::size_t>(k)].moving);
    if (k % 10 == 0) {
      const auto got = replay.captureStereo();
      const auto& want = frames[static_cast<std::size_t>(f++)];
      EXPECT_EQ(got.t, want.t);
      EXPECT_EQ(cv::norm(got.left.rgb, want.left.rgb, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(got.right.rgb, want.right.rgb, cv::NORM_INF), 0.0);
      EXPECT_TRUE(got.left.world_from_camera.isApprox(want.left.world_from_camera, 0.0));
      EXPECT_EQ(got.left.intrinsics.fx, want.left.intrinsics.fx);
    }
  }
  EXPECT_TRUE(replay.finished());
}

TEST(Session, AReplayDrivenDifferentlyOrAMissingSessionIsAClearError) {
  const fs::path dir = tempDir("errors");
  FakeRobot live;
  {
    RecordingRobot rec(live, dir, {0, 0, 0});
    rec.advance(0.01);
    (void)rec.readAudio();
    rec.advance(0.01);
    (void)rec.captureStereo();
  }
  {
    ReplayRobot replay(dir);
    EXPECT_THAT([&] { replay.advance(0.05); },
                ::testing::ThrowsMessage<Error>(HasSubstr("the recording's next step ends at")));
  }
  {
    ReplayRobot replay(dir);
    replay.advance(0.01);
    EXPECT_THAT([&] { (void)replay.captureStereo(); },
                ::testing::ThrowsMessage<Error>(HasSubstr("the next recorded frame is at")));
  }
  EXPECT_THAT([&] { ReplayRobot r(tempDir("nothing")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("session.json: cannot read")));
  // Recording into a folder that holds something else is refused.
  EXPECT_THAT(
      [&] {
        RecordingRobot r(live, dir, {0, 0, 0});
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("exists and is not empty")));
}

}  // namespace
}  // namespace avsa::robot
