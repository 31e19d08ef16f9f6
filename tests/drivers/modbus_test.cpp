#include "avsa/drivers/modbus_motors.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "avsa/common/error.hpp"

namespace avsa::drivers {
namespace {

using robot::Joint;
using ::testing::HasSubstr;

ModbusMotorConfig config(const ModbusMotorEmulator& emu) {
  ModbusMotorConfig c;
  c.tcp_host = "127.0.0.1";
  c.tcp_port = emu.port();
  c.timeout_ms = 100;
  c.watchdog_ms = 0;
  return c;
}

/// Polls until the joint stops moving (at most 5 s).
robot::JointState settle(ModbusMotors& m) {
  robot::JointState q;
  for (int i = 0; i < 500; ++i) {
    q = m.read();
    if (!q.anyMoving()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return q;
}

TEST(ModbusMotors, AJointTargetIsReachedAndReadBackAndClampedToTheJointLimits) {
  ModbusMotorEmulator emu;
  ModbusMotors m(config(emu));
  std::array<std::optional<double>, robot::kJointCount> t{};
  t[robot::index(Joint::kBodyYaw)] = 0.3;    // 17.2 degrees at 60 degrees per second
  t[robot::index(Joint::kNeckTilt)] = -2.0;  // beyond its lower limit (-30 degrees)
  m.setTargets(t);
  const auto q = settle(m);
  const double centideg = M_PI / 18000.0;
  EXPECT_NEAR(q[Joint::kBodyYaw], 0.3, centideg);
  EXPECT_NEAR(q[Joint::kNeckTilt], -0.5236, centideg);
  EXPECT_NEAR(emu.position(Joint::kBodyYaw), 0.3, centideg);
  EXPECT_FALSE(q.anyMoving());
}

TEST(ModbusMotors, TimeoutsAndExceptionsAreErrorsAfterAHold) {
  ModbusMotorEmulator emu;
  ModbusMotors m(config(emu));
  std::array<std::optional<double>, robot::kJointCount> t{};
  t[robot::index(Joint::kBodyYaw)] = 1.0;
  m.setTargets(t);
  // One request unanswered: the read times out; the hold that follows gets through.
  emu.failNext(1, ModbusMotorEmulator::Mode::kSilent);
  EXPECT_THAT([&] { (void)m.read(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("motors commanded to hold")));
  EXPECT_EQ(m.holdsSent(), 1);
  EXPECT_GE(emu.holdsReceived(), 1);
  // The joint stopped short of 1 rad and stays there.
  const double stopped = emu.position(Joint::kBodyYaw);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT(stopped, 0.99);
  EXPECT_NEAR(emu.position(Joint::kBodyYaw), stopped, 1e-3);
  // A Modbus exception.
  emu.failNext(1, ModbusMotorEmulator::Mode::kException);
  EXPECT_THAT([&] { m.setTargets(t); },
              ::testing::ThrowsMessage<Error>(HasSubstr("Illegal data address")));
  EXPECT_EQ(m.holdsSent(), 2);
}

TEST(ModbusMotors, TheWatchdogHoldsWhenTheLoopStallsAndAMissingControllerIsAnError) {
  ModbusMotorEmulator emu;
  auto c = config(emu);
  c.watchdog_ms = 100;
  ModbusMotors m(c);
  std::array<std::optional<double>, robot::kJointCount> t{};
  t[robot::index(Joint::kBodyYaw)] = 1.5;  // 1.4 s at 60 degrees per second
  m.setTargets(t);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // the loop stalls
  EXPECT_EQ(m.holdsSent(), 1);
  const double stopped = emu.position(Joint::kBodyYaw);
  EXPECT_LT(stopped, 0.4);  // held after about 0.1 s, not at 1.5 rad
  ModbusMotorConfig none;
  none.tcp_host = "127.0.0.1";
  none.tcp_port = 1;  // nothing listens there
  EXPECT_THAT([&] { ModbusMotors x(none); },
              ::testing::ThrowsMessage<Error>(HasSubstr("cannot connect to the motor controller")));
}

TEST(ModbusMotors, RtuOnAPseudoTerminalReachesTheTargetToo) {
  ModbusMotorEmulator emu(ModbusMotorEmulator::Transport::kRtu);
  ModbusMotorConfig c;
  c.rtu_device = emu.rtuDevice();
  c.timeout_ms = 300;
  c.watchdog_ms = 0;
  ModbusMotors m(c);
  std::array<std::optional<double>, robot::kJointCount> t{};
  t[robot::index(Joint::kNeckPan)] = -0.2;
  m.setTargets(t);
  const auto q = settle(m);
  EXPECT_NEAR(q[Joint::kNeckPan], -0.2, M_PI / 18000.0);
  emu.failNext(1, ModbusMotorEmulator::Mode::kSilent);
  EXPECT_THAT([&] { (void)m.read(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("motors commanded to hold")));
}

}  // namespace
}  // namespace avsa::drivers
