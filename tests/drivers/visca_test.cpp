#include "avsa/drivers/visca.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "avsa/common/error.hpp"
#include "avsa/drivers/visca_camera.hpp"

namespace avsa::drivers {
namespace {

using ::testing::HasSubstr;
using visca::Packet;

TEST(Visca, CommandsAreThePublishedByteStrings) {
  // Sony's table: 90 degrees = 0x0510, -30 degrees = 0xFE50 (two's complement).
  EXPECT_EQ(visca::degreesToUnits(90.0), 0x0510);
  EXPECT_EQ(visca::degreesToUnits(-30.0), -0x01B0);
  EXPECT_EQ(
      visca::panTiltAbsolute(1, 0x18, 0x14, visca::degreesToUnits(90), visca::degreesToUnits(-30)),
      (Packet{0x81, 0x01, 0x06, 0x02, 0x18, 0x14, 0x00, 0x05, 0x01, 0x00, 0x0F, 0x0E, 0x05, 0x00,
              0xFF}));
  // 8x 01 04 47 0p 0q 0r 0s FF: tele end 0x4000.
  EXPECT_EQ(visca::zoomDirect(2, visca::zoomToUnits(3.0, 3.0)),
            (Packet{0x82, 0x01, 0x04, 0x47, 0x04, 0x00, 0x00, 0x00, 0xFF}));
  EXPECT_EQ(visca::panTiltPositionInquiry(1), (Packet{0x81, 0x09, 0x06, 0x12, 0xFF}));
  EXPECT_EQ(visca::zoomPositionInquiry(1), (Packet{0x81, 0x09, 0x04, 0x47, 0xFF}));
  EXPECT_THROW((void)visca::panTiltAbsolute(8, 1, 1, 0, 0), Error);     // address 1..7
  EXPECT_THROW((void)visca::panTiltAbsolute(1, 0x19, 1, 0, 0), Error);  // speed
  EXPECT_NEAR(visca::unitsToZoom(visca::zoomToUnits(2.0, 3.0), 3.0), 2.0, 1e-3);
}

TEST(Visca, RepliesDecodeAndMalformedOnesAreRejected) {
  auto r = visca::decodeReply(Packet{0x90, 0x41, 0xFF});
  EXPECT_EQ(r.kind, visca::Reply::Kind::kAck);
  EXPECT_EQ(r.address, 1);
  EXPECT_EQ(r.socket, 1);
  EXPECT_EQ(visca::decodeReply(Packet{0x90, 0x51, 0xFF}).kind, visca::Reply::Kind::kCompletion);
  r = visca::decodeReply(Packet{0x90, 0x60, 0x02, 0xFF});
  EXPECT_EQ(r.kind, visca::Reply::Kind::kError);
  EXPECT_EQ(visca::errorText(r.error), "syntax error");
  EXPECT_EQ(visca::errorText(visca::decodeReply(Packet{0x90, 0x61, 0x41, 0xFF}).error),
            "command not executable");
  r = visca::decodeReply(Packet{0x90, 0x50, 0x00, 0x05, 0x01, 0x00, 0x0F, 0x0E, 0x05, 0x00, 0xFF});
  const auto [pan, tilt] = visca::panTiltUnits(r);
  EXPECT_DOUBLE_EQ(visca::unitsToDegrees(pan), 90.0);
  EXPECT_DOUBLE_EQ(visca::unitsToDegrees(tilt), -30.0);
  EXPECT_EQ(visca::zoomUnits(visca::decodeReply(Packet{0x90, 0x50, 0x04, 0x00, 0x00, 0x00, 0xFF})),
            0x4000);
  for (const Packet& bad :
       {Packet{0x90, 0x41}, Packet{0x10, 0x41, 0xFF}, Packet{0x90, 0x41, 0x00, 0xFF},
        Packet{0x90, 0x70, 0xFF}, Packet{0x90, 0xFF, 0x41, 0xFF}, Packet{0xFF}}) {
    EXPECT_THROW((void)visca::decodeReply(bad), Error) << visca::hex(bad);
  }
  EXPECT_THAT(
      [] {
        (void)visca::decodeReply(Packet{0x12, 0x34, 0x56, 0xFF});
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("malformed reply 12 34 56 FF")));
  EXPECT_THROW((void)visca::panTiltUnits(visca::decodeReply(Packet{0x90, 0x50, 0x01, 0xFF})),
               Error);
}

TEST(ViscaCamera, MovesTheEmulatedHeadToTheAngleWithinOneUnit) {
  ViscaEmulator emu;
  ViscaConfig c;
  c.port = emu.port();
  ViscaCamera cam(c);
  cam.panTilt(20.0, -5.0);  // returns at completion
  const auto [pan, tilt] = cam.panTiltPosition();
  EXPECT_NEAR(pan, 20.0, 1.0 / visca::kUnitsPerDegree);
  EXPECT_NEAR(tilt, -5.0, 1.0 / visca::kUnitsPerDegree);
  const auto [pu, tu] = emu.panTiltUnitsNow();
  EXPECT_EQ(pu, visca::degreesToUnits(20.0));
  EXPECT_EQ(tu, visca::degreesToUnits(-5.0));
  // Beyond the camera model's limits (pan +-30 deg): clamped.
  cam.panTilt(50.0, 0.0);
  EXPECT_NEAR(cam.panTiltPosition().first, 30.0, 1.0 / visca::kUnitsPerDegree);
  cam.zoom(2.0);
  EXPECT_NEAR(cam.zoomFactor(), 2.0, 2.0 / (visca::kZoomTeleUnits - visca::kZoomWideUnits));
}

TEST(ViscaCamera, TimeoutsGarbageAndErrorRepliesAreClearErrors) {
  ViscaEmulator emu;
  ViscaConfig c;
  c.port = emu.port();
  c.reply_timeout_ms = 50;
  c.retries = 2;
  ViscaCamera cam(c);
  emu.setMode(ViscaEmulator::Mode::kSilent);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(
      [&] { cam.panTilt(5.0, 0.0); },
      ::testing::ThrowsMessage<Error>(HasSubstr("failed after 3 attempts: no reply within 50 ms")));
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.13);  // three attempts of 50 ms (to the millisecond), no hang
  EXPECT_LT(waited, 1.0);
  EXPECT_EQ(emu.commandsReceived(), 3);
  emu.setMode(ViscaEmulator::Mode::kGarbage);
  EXPECT_THAT([&] { (void)cam.panTiltPosition(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("malformed reply")));
  emu.setMode(ViscaEmulator::Mode::kNotExecutable);
  EXPECT_THAT([&] { cam.zoom(1.5); },
              ::testing::ThrowsMessage<Error>(HasSubstr("camera error command not executable")));
  emu.setMode(ViscaEmulator::Mode::kNormal);
  cam.panTilt(-10.0, 3.0);  // and it recovers
  EXPECT_NEAR(cam.panTiltPosition().first, -10.0, 1.0 / visca::kUnitsPerDegree);
  ViscaConfig missing;
  missing.port = "/dev/avsa-no-such-port";
  EXPECT_THAT([&] { ViscaCamera x(missing); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/dev/avsa-no-such-port")));
}

}  // namespace
}  // namespace avsa::drivers
