// The full stack on the hardware backend: VISCA and Modbus emulators, video files for the
// cameras and a file-backed ALSA PCM for the microphones, driven by the attention loop.
#include "avsa/drivers/hardware_robot.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../support/temp_dir.hpp"
#include "avsa/attention/loop.hpp"
#include "avsa/common/error.hpp"

namespace avsa::drivers {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path dir() {
  return avsa::test::processTempDir("avsa_hw");
}

/// A black square on a light wall, shifted by `dx` px (the right camera sees it further left).
fs::path squareVideo(const std::string& name, int dx) {
  const fs::path p = dir() / name;
  cv::VideoWriter w(p.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {320, 240});
  for (int k = 0; k < 30; ++k) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(215, 220, 220));
    cv::rectangle(img, {170 - dx, 100}, {199 - dx, 129}, cv::Scalar(10, 10, 10), cv::FILLED);
    w.write(img);
  }
  return p;
}

/// Two seconds of a 262 Hz harmonic tone from about 20 degrees to the right (the right
/// external microphone hears it 0.18 m sin 20 / 340 m/s earlier), S32, four channels.
fs::path toneRaw() {
  const fs::path p = dir() / "tone.raw";
  std::ofstream f(p, std::ios::binary);
  const double delay = 0.18 * std::sin(20.0 * M_PI / 180.0) / 340.0;
  const auto tone = [](double t) {
    double v = 0.0;
    for (int h = 1; h <= 4; ++h) v += std::sin(2 * M_PI * 262.0 * h * t) / h;
    return 0.03 * v;
  };
  for (int n = 0; n < 96000; ++n) {
    const double t = n / 48000.0;
    const double on = t > 0.3 ? 1.0 : 0.0;  // silence first, then the onset
    const double l = on * tone(t - delay);
    const double r = on * tone(t);
    for (double v : {l, r, 0.18 * l, 0.18 * r}) {
      const auto s = static_cast<std::int32_t>(std::lround(v * 2147483647.0));
      f.write(reinterpret_cast<const char*>(&s), sizeof(s));
    }
  }
  return p;
}

TEST(HardwareBackend, TheFullStackRunsOnTheEmulatorsAVideoFileAndAnAlsaFileSource) {
  ViscaEmulator ptz_l;
  ViscaEmulator ptz_r;
  ModbusMotorEmulator motors;
  const fs::path cfg = dir() / "hw.yaml";
  std::ofstream(cfg) << "cameras:\n  left: " << squareVideo("left.avi", 0).string()
                     << "\n  right: " << squareVideo("right.avi", 14).string()
                     << "\n  pairing_tolerance_s: 0.01\n"
                     << "ptz: {left: " << ptz_l.port() << ", right: " << ptz_r.port() << "}\n"
                     << "microphones:\n  pcm: avsa_test\n  format: S32\n  config_text: '"
                     << "pcm.avsa_test { type file slave.pcm { type null } file \"/dev/null\" "
                        "infile \""
                     << toneRaw().string() << "\" format \"raw\" }'\n"
                     << "motors: {tcp_host: 127.0.0.1, tcp_port: " << motors.port()
                     << ", watchdog_ms: 0}\n";
  HardwareRobot robot(HardwareConfig::load(cfg));

  attention::KnowledgeBase kb;
  kb.addSound("violin", {"violin_pitch", 262.0, 0.03, {1, 2, 3, 4}});
  attention::DecliningTeacher teacher;
  attention::GraphShapeRecognizer recognizer;
  attention::SelectiveAttention att(kb, teacher, recognizer);
  attention::LoopParameters lp;
  lp.frame_period_s = 0.1;
  lp.report_frame = robot::ReportFrame(Eigen::Vector3d(0.10, 0, 1.20));
  lp.audition.head = audio::HeadGeometry::kNone;  // the tone was made for the free field
  struct Count final : attention::LoopObserver {
    int frames = 0;
    int onsets = 0;
    double azimuth = 0.0;
    int gazes = 0;
    void onFrame(const robot::StereoFrame&, const std::optional<std::string>&,
                 const vision::StereoPerception*) override {
      ++frames;
    }
    void onAudioEvent(const audio::AudioEvent&, const attention::AuditoryObservation& o) override {
      if (o.onset) {
        ++onsets;
        azimuth = o.azimuth_deg;
      }
    }
    void onGaze(double, const Eigen::Vector3d&, const robot::GazeCommand&) override { ++gazes; }
  } seen;
  attention::AttentionLoop loop(robot, att, attention::GazeController(), lp, &seen);
  while (robot.now() < 1.2) loop.tick();
  EXPECT_GE(seen.frames, 5);
  EXPECT_GE(loop.visionEvents(), 1);
  ASSERT_GE(seen.onsets, 1);
  EXPECT_NEAR(seen.azimuth, 20.0, 5.0);  // the tone's direction, through the whole chain
  ASSERT_NE(att.map().find("violin"), nullptr);
  EXPECT_GE(seen.gazes, 1);
  // The gaze reached the motor controller: the body turns right (negative yaw).
  EXPECT_LT(motors.position(robot::Joint::kBodyYaw), -0.01);
}

TEST(HardwareBackend, AMalformedConfigOrAMissingDeviceIsAClearError) {
  const fs::path bad = dir() / "bad.yaml";
  std::ofstream(bad) << "cameras: {left: a.avi, right: b.avi}\nptz: {left: /dev/x, right: /dev/y}\n"
                        "microphones: {pcm: default}\nmotors: {slave: 1}\n";
  EXPECT_THAT(
      [&] { (void)HardwareConfig::load(bad); },
      ::testing::ThrowsMessage<Error>(HasSubstr("motors: expected one of tcp_host or rtu_device")));
  ModbusMotorEmulator motors;
  HardwareConfig c;
  c.motors.tcp_host = "127.0.0.1";
  c.motors.tcp_port = motors.port();
  c.motors.watchdog_ms = 0;
  c.left.source = "/nonexistent/left.avi";
  c.right.source = "/nonexistent/right.avi";
  EXPECT_THAT([&] { HardwareRobot r(c); }, ::testing::ThrowsMessage<Error>(HasSubstr(
                                               "'/nonexistent/left.avi': no such file or device")));
  EXPECT_GE(motors.holdsReceived(), 1);  // the motors were held on the way out
}

TEST(HardwareBackend, ADeviceFailingDuringTheSessionHoldsTheMotors) {
  ViscaEmulator ptz_l;
  ViscaEmulator ptz_r;
  ModbusMotorEmulator motors;
  HardwareConfig c;
  c.left.source = squareVideo("l3.avi", 0).string();
  c.right.source = squareVideo("r3.avi", 14).string();
  c.ptz_left.port = ptz_l.port();
  c.ptz_right.port = ptz_r.port();
  c.ptz_left.reply_timeout_ms = c.ptz_right.reply_timeout_ms = 50;
  c.microphones.pcm = "avsa_test";
  c.microphones.config_text =
      "pcm.avsa_test { type file slave.pcm { type null } file \"/dev/null\" infile \"" +
      toneRaw().string() + "\" format \"raw\" }";
  c.motors.tcp_host = "127.0.0.1";
  c.motors.tcp_port = motors.port();
  c.motors.watchdog_ms = 0;
  HardwareRobot robot(c);
  const int before = motors.holdsReceived();
  ptz_l.setMode(ViscaEmulator::Mode::kSilent);  // the left head stops answering
  robot::GazeCommand g;
  g.camera_pan = 0.1;
  EXPECT_THAT([&] { robot.command(g); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no reply within 50 ms")));
  EXPECT_GT(motors.holdsReceived(), before);
}

}  // namespace
}  // namespace avsa::drivers
