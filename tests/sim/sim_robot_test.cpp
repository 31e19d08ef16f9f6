#include "avsa/sim/sim_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "avsa/common/error.hpp"

namespace avsa::sim {
namespace {

const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

double rms(const std::vector<float>& x) {
  double e = 0.0;
  for (float v : x) e += static_cast<double>(v) * v;
  return std::sqrt(e / static_cast<double>(x.size()));
}

TEST(SimRobot, CamerasAudioAndMotorsRunInLockstepOnSimulatedTime) {
  SimRobotConfig cfg;
  cfg.image_width = 160;
  cfg.image_height = 120;
  SoundSource violin;
  violin.name = "violin";
  violin.body = "violin";
  violin.signal = HarmonicTone::violin();
  cfg.sounds = {violin};
  SimRobot robot(kScene, cfg);
  robot::RobotIO& io = robot;

  io.advance(0.5);
  EXPECT_NEAR(io.now(), 0.5, 1e-9);
  const auto a = io.readAudio();
  EXPECT_EQ(a.first_sample, 0);
  EXPECT_EQ(a.frames(), 24000u);  // 0.5 s at 48 kHz
  io.advance(0.25);
  const auto b = io.readAudio();
  EXPECT_EQ(b.first_sample, 24000);
  EXPECT_EQ(b.frames(), 12000u);
  // The violin (80 dB SPL at 1 m, 1.85 m from the head) reaches the external microphones at
  // about -25 dBFS RMS; the internal ones are 15 dB or more lower.
  const double ext = 20.0 * std::log10(rms(b.channels[0]));
  EXPECT_NEAR(ext, -20.0 - 20.0 * std::log10(1.87), 3.0);
  EXPECT_GT(ext - 20.0 * std::log10(rms(b.channels[2])), 14.0);

  const auto frame = io.captureStereo();
  EXPECT_DOUBLE_EQ(frame.t, io.now());
  EXPECT_EQ(frame.left.rgb.cols, 160);
  EXPECT_EQ(io.captureStereo().sequence, frame.sequence + 1);

  robot::GazeCommand cmd;
  cmd.body_yaw = robot::degToRad(20.0);
  io.command(cmd);
  io.advance(0.05);
  (void)io.readAudio();  // the servo accelerates
  io.advance(0.2);
  EXPECT_TRUE(io.jointState().anyMoving());
  const auto moving = io.readAudio();
  // The body motor runs at its 60 deg/s limit: its configured level (dB SPL at 0.1 m) falls off
  // as 1 / distance to the internal microphone and adds to the violin there.
  const auto& world = robot.world();
  const double d =
      (world.jointAnchor(robot::Joint::kBodyYaw) - world.sitePose("mic_int_left").translation())
          .norm();
  const double motor_db =
      (cfg.acoustics.motors.level_db_spl[0] - 100.0) - 20.0 * std::log10(d / 0.1);
  const double violin_db = 20.0 * std::log10(rms(b.channels[2]));
  const double expected =
      10.0 * std::log10(std::pow(10.0, motor_db / 10) + std::pow(10.0, violin_db / 10));
  EXPECT_NEAR(20.0 * std::log10(rms(moving.channels[2])), expected, 1.0);
  io.advance(1.0);
  EXPECT_FALSE(io.jointState().anyMoving());
  EXPECT_NEAR(io.jointState()[robot::Joint::kBodyYaw], robot::degToRad(20.0), 1e-3);
}

TEST(SimRobot, AnImpossibleCameraResolutionFailsAtConstruction) {
  SimRobotConfig cfg;
  cfg.image_width = 4000;
  cfg.image_height = 3000;
  try {
    SimRobot robot(kScene, cfg);
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1280x960"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace avsa::sim
