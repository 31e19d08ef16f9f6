#include "avsa/robot/types.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace avsa::robot {
namespace {

TEST(CameraIntrinsics, NtscWideFieldOfViewIs45By34Degrees) {
  const double fovy = 34.0 * M_PI / 180.0;
  const auto k = CameraIntrinsics::fromVerticalFov(fovy, 640, 480);
  EXPECT_NEAR(k.fy, 240.0 / std::tan(17.0 * M_PI / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(k.fx, k.fy);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_NEAR(k.verticalFovRad(), fovy, 1e-12);
  // The paper's "about 45 x 34 degrees".
  EXPECT_NEAR(k.horizontalFovRad() * 180.0 / M_PI, 44.4, 0.1);
}

TEST(CameraIntrinsics, ProjectAndBackprojectAreInverse) {
  const auto k = CameraIntrinsics::fromVerticalFov(0.6, 320, 240);
  const Eigen::Vector3d p(0.3, -0.2, 2.0);
  const Eigen::Vector2d uv = k.project(p);
  EXPECT_NEAR(uv.x(), k.cx + k.fx * 0.15, 1e-12);
  EXPECT_NEAR(uv.y(), k.cy - k.fy * 0.10, 1e-12);
  EXPECT_NEAR((k.backproject(uv) * 2.0 - p).norm(), 0.0, 1e-12);
}

TEST(Joints, NamesRoundTrip) {
  for (int i = 0; i < kJointCount; ++i) {
    const auto j = jointFromName(kJointNames[i]);
    ASSERT_TRUE(j.has_value());
    EXPECT_EQ(index(*j), i);
  }
  EXPECT_FALSE(jointFromName("elbow").has_value());
}

TEST(JointState, AnyMovingReflectsEveryJoint) {
  JointState s;
  EXPECT_FALSE(s.anyMoving());
  s.moving[index(Joint::kCamRightTilt)] = true;
  EXPECT_TRUE(s.anyMoving());
}

TEST(AudioBlock, StartTimeFollowsTheSampleClock) {
  AudioBlock b;
  b.first_sample = 96000;
  EXPECT_DOUBLE_EQ(b.startTime(), 2.0);
}

}  // namespace
}  // namespace avsa::robot
