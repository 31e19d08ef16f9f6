#include "avsa/attention/gaze.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "avsa/sim/world.hpp"

namespace avsa::attention {
namespace {

using robot::degToRad;
using robot::Joint;
using robot::radToDeg;
const std::string kSig = AVSA_MODELS_DIR "/sig.xml";

TEST(SigKinematics, MatchesTheMujocoModel) {
  sim::World world(kSig);
  robot::GazeCommand c;
  c.body_yaw = degToRad(35);
  c.neck_pan = degToRad(-20);
  c.neck_tilt = degToRad(-12);
  c.neck_roll = degToRad(7);
  c.camera_pan = degToRad(15);
  c.camera_tilt = degToRad(9);
  world.command(c);
  ASSERT_TRUE(world.settle(5.0));
  const robot::SigKinematics kin;
  const auto q = world.jointState();
  const Eigen::Isometry3d cyc = kin.cyclops(q);
  const Eigen::Vector3d mid =
      0.5 * (world.cameraPose("left").translation() + world.cameraPose("right").translation());
  EXPECT_LT((cyc.translation() - mid).norm(), 1e-9);
  // MuJoCo's optical frame has z along the axis; ours x.
  EXPECT_LT((cyc.linear().col(0) - world.cameraPose("left").linear().col(2)).norm(), 1e-9);
  EXPECT_LT((kin.head(q).translation() - world.bodyPose("head").translation()).norm(), 1e-9);
}

TEST(GazeController, PointsTheOpticalAxesAtTargetsAcrossTheReachableRangeWithinLimits) {
  const GazeController gaze;
  const GazeLimits lim;
  int checked = 0;
  for (double az = -110; az <= 110; az += 22) {
    for (double el = -35; el <= 20; el += 11) {
      for (double dist : {0.8, 2.0, 4.0}) {
        sim::World world(kSig);
        const Eigen::Vector3d origin = world.reportFrame().originWorld();
        const double a = degToRad(az);
        const double e = degToRad(el);
        const Eigen::Vector3d target =
            origin + dist * Eigen::Vector3d(std::cos(e) * std::cos(a), -std::cos(e) * std::sin(a),
                                            std::sin(e));
        const auto cmd = gaze.lookAt(target, world.jointState());
        EXPECT_LE(std::abs(*cmd.body_yaw), lim.body_yaw + 1e-9);
        EXPECT_LE(std::abs(*cmd.neck_pan), lim.neck_pan + 1e-9);
        EXPECT_LE(std::abs(*cmd.camera_pan), lim.camera_pan + 1e-9);
        EXPECT_LE(std::abs(*cmd.camera_tilt), lim.camera_tilt + 1e-9);
        EXPECT_GE(*cmd.neck_tilt, lim.neck_tilt_min - 1e-9);
        EXPECT_LE(*cmd.neck_tilt, lim.neck_tilt_max + 1e-9);
        world.command(cmd);
        ASSERT_TRUE(world.settle(6.0));
        // Measured with the model's own kinematics: the left camera's axis, through the midpoint.
        const Eigen::Vector3d mid = 0.5 * (world.cameraPose("left").translation() +
                                           world.cameraPose("right").translation());
        const Eigen::Vector3d axis = world.cameraPose("left").linear().col(2);
        const double err =
            radToDeg(std::acos(std::clamp(axis.dot((target - mid).normalized()), -1.0, 1.0)));
        EXPECT_LT(err, 0.5) << "az " << az << " el " << el << " d " << dist;
        EXPECT_TRUE(GazeController::settled(world.jointState(), 0.01));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 11 * 6 * 3);
}

TEST(GazeController, SmallMovesUseTheCamerasLargeOnesTheBody) {
  sim::World world(kSig);
  const GazeController gaze;
  const Eigen::Vector3d origin = world.reportFrame().originWorld();
  const auto small = gaze.lookAt(origin + Eigen::Vector3d(2.0, -2.0 * std::tan(degToRad(5)), 0.0),
                                 world.jointState());
  EXPECT_NEAR(*small.body_yaw, 0.0, 1e-12);
  EXPECT_NEAR(radToDeg(*small.camera_pan), -5.0, 0.5);
  const auto large = gaze.lookAt(origin + Eigen::Vector3d(2.0, 2.0 * std::tan(degToRad(40)), 0.0),
                                 world.jointState());
  EXPECT_GT(radToDeg(*large.body_yaw), 35.0);
  EXPECT_LT(std::abs(radToDeg(*large.camera_pan)), 5.0);
}

}  // namespace
}  // namespace avsa::attention
