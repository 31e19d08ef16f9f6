#include "avsa/sim/world.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "avsa/common/error.hpp"

namespace avsa::sim {
namespace {

using robot::degToRad;
using robot::Joint;
using robot::radToDeg;
using testing::HasSubstr;

const std::string kSig = AVSA_MODELS_DIR "/sig.xml";
const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

struct ExpectedJoint {
  Joint joint;
  double lower_deg;
  double upper_deg;
  double speed_deg_s;
};

// docs/model.md (body DOFs, 60 deg/s) and the EVI-G20-like camera heads (80 deg/s, the
// value models/sig.xml documents).
const ExpectedJoint kExpected[] = {
    {Joint::kBodyYaw, -90, 90, 60},     {Joint::kNeckPan, -45, 45, 60},
    {Joint::kNeckTilt, -30, 20, 60},    {Joint::kNeckRoll, -20, 20, 60},
    {Joint::kCamLeftPan, -30, 30, 80},  {Joint::kCamLeftTilt, -15, 15, 80},
    {Joint::kCamRightPan, -30, 30, 80}, {Joint::kCamRightTilt, -15, 15, 80},
};

TEST(World, JointRangesAndServoLimitsMatchTheDocumentedValues) {
  const World world(kSig);
  for (const auto& e : kExpected) {
    const JointInfo& j = world.joint(e.joint);
    SCOPED_TRACE(j.name);
    EXPECT_NEAR(radToDeg(j.lower), e.lower_deg, 1e-9);
    EXPECT_NEAR(radToDeg(j.upper), e.upper_deg, 1e-9);
    EXPECT_NEAR(radToDeg(j.speed_limit), e.speed_deg_s, 1e-9);
    // The servo range is the joint range plus 2 degrees of over-travel onto the stoppers.
    EXPECT_NEAR(radToDeg(j.ctrl_lower), e.lower_deg - 2.0, 1e-4);
    EXPECT_NEAR(radToDeg(j.ctrl_upper), e.upper_deg + 2.0, 1e-4);
  }
}

TEST(World, TargetsBeyondALimitStopAtTheStopper) {
  for (const auto& e : kExpected) {
    for (const bool upper : {false, true}) {
      World world(kSig);
      const double limit_deg = upper ? e.upper_deg : e.lower_deg;
      SCOPED_TRACE(world.joint(e.joint).name + (upper ? " upper" : " lower"));
      world.setJointTarget(e.joint, degToRad(upper ? 400.0 : -400.0));
      world.step(std::abs(limit_deg) / e.speed_deg_s + 1.0);
      EXPECT_NEAR(radToDeg(world.jointPosition(e.joint)), limit_deg, 0.5);
      const auto hits = world.takeStopperHits();
      ASSERT_EQ(hits.size(), 1u);
      EXPECT_EQ(hits[0].joint, e.joint);
      EXPECT_EQ(hits[0].upper, upper);
      // The joint arrives at speed: the servo drives it into the stopper at its speed limit.
      EXPECT_GT(radToDeg(hits[0].speed), 0.5 * e.speed_deg_s);
    }
  }
}

TEST(World, BodyYawReaches30DegreesInTheTimeTheSpeedLimitImplies) {
  World world(kSig);
  world.setJointTarget(Joint::kBodyYaw, degToRad(30.0));
  const double expected = 30.0 / 60.0;
  double reached = -1.0;
  while (world.time() < 2.0) {
    world.step(world.timestep());
    if (std::abs(radToDeg(world.jointPosition(Joint::kBodyYaw)) - 30.0) < 0.5) {
      reached = world.time();
      break;
    }
  }
  EXPECT_NEAR(reached, expected, 0.1 * expected);
  EXPECT_TRUE(world.settle(2.0));
  EXPECT_NEAR(radToDeg(world.jointPosition(Joint::kBodyYaw)), 30.0, 0.05);
  EXPECT_TRUE(world.takeStopperHits().empty());
}

TEST(World, MovingFlagFollowsTheServos) {
  World world(kSig);
  EXPECT_FALSE(world.isMoving());
  robot::GazeCommand cmd;
  cmd.neck_tilt = degToRad(-10.0);
  world.command(cmd);
  world.step(0.05);
  EXPECT_TRUE(world.isMoving());
  EXPECT_TRUE(world.jointState().moving[robot::index(Joint::kNeckTilt)]);
  EXPECT_FALSE(world.jointState().moving[robot::index(Joint::kBodyYaw)]);
  EXPECT_TRUE(world.settle(2.0));
  EXPECT_FALSE(world.jointState().anyMoving());
}

TEST(World, GazeCommandMovesBothCamerasTogether) {
  World world(kSig);
  robot::GazeCommand cmd;
  cmd.camera_pan = degToRad(12.0);
  cmd.camera_tilt = degToRad(-7.0);
  world.command(cmd);
  ASSERT_TRUE(world.settle(3.0));
  for (Joint j : {Joint::kCamLeftPan, Joint::kCamRightPan}) {
    EXPECT_NEAR(radToDeg(world.jointPosition(j)), 12.0, 0.05);
  }
  for (Joint j : {Joint::kCamLeftTilt, Joint::kCamRightTilt}) {
    EXPECT_NEAR(radToDeg(world.jointPosition(j)), -7.0, 0.05);
  }
  // Parallel optical axes: the canonical stereo configuration is kept.
  const Eigen::Matrix3d l = world.cameraPose("left").linear();
  const Eigen::Matrix3d r = world.cameraPose("right").linear();
  EXPECT_NEAR((l.col(2) - r.col(2)).norm(), 0.0, 1e-3);
}

TEST(World, GeometryOfTheHeadMatchesTheDesign) {
  const World world(kSig);
  const Eigen::Vector3d cl = world.cameraPose("left").translation();
  const Eigen::Vector3d cr = world.cameraPose("right").translation();
  EXPECT_NEAR((cl - cr).norm(), 0.065, 1e-9);  // stereo baseline
  // At the zero pose the optical axes point forward (+x world), image right is -y.
  EXPECT_NEAR((world.cameraPose("left").linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 0,
              1e-9);
  EXPECT_NEAR((world.cameraPose("left").linear().col(0) + Eigen::Vector3d::UnitY()).norm(), 0,
              1e-9);
  const Eigen::Vector3d el = world.sitePose("mic_ext_left").translation();
  const Eigen::Vector3d er = world.sitePose("mic_ext_right").translation();
  const Eigen::Vector3d il = world.sitePose("mic_int_left").translation();
  const Eigen::Vector3d ir = world.sitePose("mic_int_right").translation();
  EXPECT_NEAR((el - er).norm(), 0.18, 1e-9);  // b = 0.18 m
  const Eigen::Vector3d head = world.bodyPose("head").translation();
  const double cover = world.numeric("cover_radius_m").at(0);
  EXPECT_NEAR((el - head).norm(), cover, 1e-9);  // external microphones on the cover
  EXPECT_LT((il - head).norm(), cover);          // internal ones inside it
  EXPECT_LT((ir - head).norm(), cover);
  EXPECT_GT(el.y(), 0.0);  // left is +y
  // The report frame's origin is the camera midpoint at the zero pose.
  EXPECT_NEAR((world.reportFrame().originWorld() - 0.5 * (cl + cr)).norm(), 0.0, 1e-12);
}

TEST(World, SceneObjectsStartAtTheDesignGroundTruth) {
  const World world(kScene);
  const auto& report = world.reportFrame();
  const Eigen::Vector3d violin = report.fromWorldCm(world.bodyPose("violin").translation());
  const Eigen::Vector3d flute = report.fromWorldCm(world.bodyPose("flute").translation());
  EXPECT_NEAR((violin - Eigen::Vector3d(27, -38, 183)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((flute - Eigen::Vector3d(-123, -39, 183)).norm(), 0.0, 1e-6);
}

TEST(World, MocapBodiesMoveByScript) {
  World world(kScene);
  const auto& report = world.reportFrame();
  // The violin's first move of the scenario: 50 cm to the left.
  world.setMocapPose("violin", report.toWorldFromCm({-23, -38, 183}));
  EXPECT_NEAR(
      (report.fromWorldCm(world.bodyPose("violin").translation()) - Eigen::Vector3d(-23, -38, 183))
          .norm(),
      0.0, 1e-9);
  EXPECT_THROW(world.setMocapPose("torso", Eigen::Vector3d::Zero()), Error);
}

TEST(World, ZoomScalesTheFocalLengthAndIsClamped) {
  World world(kSig);
  const double wide = world.cameraFovy("left");
  EXPECT_NEAR(radToDeg(wide), 34.0, 1e-9);
  world.setZoom("left", 10.0);  // beyond the 3x optical zoom
  ASSERT_TRUE(world.settle(5.0));
  EXPECT_DOUBLE_EQ(world.zoom("left"), 3.0);
  EXPECT_NEAR(std::tan(0.5 * wide) / std::tan(0.5 * world.cameraFovy("left")), 3.0, 1e-9);
  EXPECT_NEAR(radToDeg(world.cameraFovy("right")), 34.0, 1e-9);  // the other camera untouched
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(World, MalformedModelGivesMujocosErrorWithTheFileName) {
  const std::string file = writeTemp("avsa_malformed.xml", "<mujoco><worldbody><body></mujoco>");
  try {
    World world(file);
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(file));
    EXPECT_THAT(e.what(), HasSubstr("XML parse error"));
  }
}

TEST(World, MissingModelFileIsNamed) {
  try {
    World world("/nonexistent/robot.xml");
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/robot.xml"));
    EXPECT_THAT(e.what(), HasSubstr("not found"));
  }
}

TEST(World, ModelWithoutTheRobotNamesTheMissingJoint) {
  const std::string file = writeTemp(
      "avsa_norobot.xml",
      "<mujoco><worldbody><body name=\"box\"><joint type=\"free\"/><geom size=\"0.1\"/></body>"
      "</worldbody></mujoco>");
  try {
    World world(file);
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(file));
    EXPECT_THAT(e.what(), HasSubstr("joint 'body_yaw'"));
  }
}

TEST(World, UnknownCameraListsTheCameras) {
  const World world(kSig);
  try {
    (void)world.cameraId("middle");
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'middle'"));
    EXPECT_THAT(e.what(), HasSubstr("left, right"));
  }
}

}  // namespace
}  // namespace avsa::sim
