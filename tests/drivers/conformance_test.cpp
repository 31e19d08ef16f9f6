// One conformance suite per RobotIO interface (cameras, motors and PTZ, microphones, clock),
// written once and run against every backend CI can run: the simulator, a replay of a recorded
// simulator session, and the hardware backend on its emulators.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../support/temp_dir.hpp"
#include "avsa/drivers/hardware_robot.hpp"
#include "avsa/robot/session.hpp"
#include "avsa/sim/sim_robot.hpp"

namespace avsa {
namespace {

namespace fs = std::filesystem;
using robot::Joint;

/// What a script checks; on a recording pass nothing is checked.
struct Check {
  bool enabled = true;
  void near(double a, double b, double tol, const std::string& what) const {
    if (enabled) {
      EXPECT_NEAR(a, b, tol) << what;
    }
  }
  void that(bool c, const std::string& what) const {
    if (enabled) {
      EXPECT_TRUE(c) << what;
    }
  }
};

using Script = std::function<void(robot::RobotIO&, const Check&)>;

// --- the interface suites ---

void cameras(robot::RobotIO& io, const Check& check) {
  io.advance(0.05);
  std::uint64_t last = 0;
  for (int k = 0; k < 3; ++k) {
    const auto f = io.captureStereo();
    check.that(!f.left.rgb.empty() && f.left.rgb.type() == CV_8UC3, "left image RGB");
    check.that(f.left.rgb.size() == f.right.rgb.size(), "same size");
    check.that(f.left.camera == "left" && f.right.camera == "right", "camera names");
    const auto& kk = f.left.intrinsics;
    check.near(kk.cx, (kk.width - 1) / 2.0, 1e-9, "cx pixel-centre");
    check.near(kk.fx, kk.fy, 1e-9, "square pixels");
    check.near(
        (f.left.world_from_camera.translation() - f.right.world_from_camera.translation()).norm(),
        0.065, 0.001, "baseline");
    // Canonical rig: parallel optical axes.
    check.near(
        f.left.world_from_camera.linear().col(2).dot(f.right.world_from_camera.linear().col(2)),
        1.0, 1e-6, "parallel axes");
    check.near(f.t, io.now(), 0.05, "frame time is the session clock's");
    check.that(k == 0 || f.sequence > last, "sequence increases");
    last = f.sequence;
    io.advance(0.1);
  }
}

void motors(robot::RobotIO& io, const Check& check) {
  robot::GazeCommand c;
  c.body_yaw = 0.1;
  c.neck_tilt = -0.05;
  c.camera_pan = 0.05;
  io.command(c);
  for (int k = 0; k < 300 && (k < 5 || io.jointState().anyMoving()); ++k) io.advance(0.01);
  const auto q = io.jointState();
  check.near(q[Joint::kBodyYaw], 0.1, 0.01, "body yaw reached");
  check.near(q[Joint::kNeckTilt], -0.05, 0.01, "neck tilt reached");
  check.near(q[Joint::kCamLeftPan], 0.05, 0.01, "camera pan reached");
  check.near(q.target[robot::index(Joint::kBodyYaw)], 0.1, 0.001, "target reported");
  check.that(!q.anyMoving(), "settled");
  // Beyond the joint range: the joint stays within it (plus the model's 2 degrees over-travel).
  robot::GazeCommand far;
  far.body_yaw = 10.0;
  io.command(far);
  for (int k = 0; k < 400 && (k < 5 || io.jointState().anyMoving()); ++k) io.advance(0.01);
  check.that(io.jointState()[Joint::kBodyYaw] <= 1.5708 + 0.035 + 1e-3, "clamped to the range");
}

void microphones(robot::RobotIO& io, const Check& check) {
  (void)io.readAudio();
  std::int64_t next = -1;
  for (int k = 0; k < 5; ++k) {
    io.advance(0.05);
    const auto b = io.readAudio();
    if (next >= 0) check.that(b.first_sample == next, "contiguous blocks");
    check.near(static_cast<double>(b.frames()), 2400.0, 480.0, "50 ms of samples");
    for (const auto& ch : b.channels) check.that(ch.size() == b.frames(), "four equal channels");
    bool finite = true;
    for (const auto& ch : b.channels)
      for (float v : ch) finite = finite && std::isfinite(v) && std::abs(v) <= 1.0f;
    check.that(finite, "samples in [-1, 1]");
    next = b.first_sample + static_cast<std::int64_t>(b.frames());
  }
}

void clock(robot::RobotIO& io, const Check& check) {
  const double t0 = io.now();
  io.advance(0.2);
  check.near(io.now() - t0, 0.2, 0.02, "advance runs the clock on");
}

// --- the backends ---

fs::path tmp(const std::string& name) {
  return avsa::test::processTempDir("avsa_conformance") / name;
}

std::unique_ptr<sim::SimRobot> simRobot() {
  sim::SimRobotConfig c;
  c.image_width = 160;
  c.image_height = 120;
  return std::make_unique<sim::SimRobot>(AVSA_MODELS_DIR "/flute_violin.xml", c);
}

void onSim(const Script& s) {
  auto r = simRobot();
  s(*r, Check{});
}

void onReplay(const Script& s, const std::string& name) {
  const fs::path session = tmp("session_" + name);
  fs::remove_all(session);
  {
    auto r = simRobot();
    robot::RecordingRobot rec(*r, session, r->world().reportFrame().originWorld());
    s(rec, Check{false});
  }
  robot::ReplayRobot replay(session);
  s(replay, Check{});
}

struct HardwareRig {
  drivers::ViscaEmulator ptz_l;
  drivers::ViscaEmulator ptz_r;
  drivers::ModbusMotorEmulator motors;
  std::unique_ptr<drivers::HardwareRobot> robot;
  HardwareRig() {
    for (const char* side : {"left", "right"}) {
      cv::VideoWriter w(tmp(std::string(side) + ".avi").string(),
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {160, 120});
      for (int k = 0; k < 60; ++k) w.write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(k, 100, 200)));
    }
    const fs::path raw = tmp("silence.raw");
    std::ofstream(raw, std::ios::binary) << std::string(48000 * 4 * 4 * 10, '\0');
    drivers::HardwareConfig c;
    c.left.source = tmp("left.avi").string();
    c.right.source = tmp("right.avi").string();
    c.ptz_left.port = ptz_l.port();
    c.ptz_right.port = ptz_r.port();
    c.microphones.pcm = "avsa_test";
    c.microphones.config_text =
        "pcm.avsa_test { type file slave.pcm { type null } file \"/dev/null\" infile \"" +
        raw.string() + "\" format \"raw\" }";
    c.motors.tcp_host = "127.0.0.1";
    c.motors.tcp_port = motors.port();
    c.motors.watchdog_ms = 0;
    robot = std::make_unique<drivers::HardwareRobot>(c);
  }
};

void onHardware(const Script& s) {
  HardwareRig rig;
  s(*rig.robot, Check{});
}

TEST(CamerasConformance, Sim) {
  onSim(cameras);
}
TEST(CamerasConformance, Replay) {
  onReplay(cameras, "cameras");
}
TEST(CamerasConformance, Hardware) {
  onHardware(cameras);
}
TEST(MotorsConformance, Sim) {
  onSim(motors);
}
TEST(MotorsConformance, Replay) {
  onReplay(motors, "motors");
}
TEST(MotorsConformance, Hardware) {
  onHardware(motors);
}
TEST(MicrophonesConformance, Sim) {
  onSim(microphones);
}
TEST(MicrophonesConformance, Replay) {
  onReplay(microphones, "microphones");
}
TEST(MicrophonesConformance, Hardware) {
  onHardware(microphones);
}
TEST(ClockConformance, Sim) {
  onSim(clock);
}
TEST(ClockConformance, Replay) {
  onReplay(clock, "clock");
}
TEST(ClockConformance, Hardware) {
  onHardware(clock);
}

}  // namespace
}  // namespace avsa
