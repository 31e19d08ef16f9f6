// Stereo correspondence by graph matching, triangulation in the canonical rig, and motion, on
// corner sets projected from known 3D geometry.
#include "avsa/vision/stereo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace avsa::vision {
namespace {

/// The canonical rig of the SIG at the zero pose: optical axes along world +x, 6.5 cm apart.
robot::CameraImage camera(double y_offset) {
  robot::CameraImage c;
  c.intrinsics = robot::CameraIntrinsics::fromVerticalFov(34.0 * M_PI / 180.0, 640, 480);
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitY();  // image right
  r.col(1) = -Eigen::Vector3d::UnitZ();  // image down
  r.col(2) = Eigen::Vector3d::UnitX();   // optical axis
  c.world_from_camera.linear() = r;
  c.world_from_camera.translation() = Eigen::Vector3d(0.10, y_offset, 1.20);
  return c;
}

std::vector<cv::Point2d> project(const robot::CameraImage& c,
                                 const std::vector<Eigen::Vector3d>& world) {
  std::vector<cv::Point2d> out;
  for (const auto& p : world) {
    const Eigen::Vector2d uv = c.intrinsics.project(c.world_from_camera.inverse() * p);
    out.emplace_back(uv.x(), uv.y());
  }
  return out;
}

std::vector<Eigen::Vector3d> plate(const Eigen::Vector3d& centre, double half = 0.07) {
  return {centre + Eigen::Vector3d(0, half, half), centre + Eigen::Vector3d(0, -half, half),
          centre + Eigen::Vector3d(0, -half, -half), centre + Eigen::Vector3d(0, half, -half)};
}

RecognisedObject object(std::vector<cv::Point2d> corners) {
  RecognisedObject o;
  o.model = "violin";
  o.corners = std::move(corners);
  return o;
}

TEST(Stereo, TriangulatesCornersFromTheirDisparity) {
  const auto left = camera(0.0325);
  const auto right = camera(-0.0325);
  for (const double depth : {1.0, 2.0, 3.0}) {
    const Eigen::Vector3d centre(0.10 + depth, -0.2, 0.9);
    const auto corners = plate(centre);
    auto r = project(right, corners);
    // The right copy's corners in another order (an automorphism of the square): the row
    // constraint of the canonical rig picks the right correspondence.
    std::rotate(r.begin(), r.begin() + 2, r.end());
    const auto st = matchStereo({object(project(left, corners))}, {object(r)}, left, right);
    ASSERT_EQ(st.size(), 1u);
    ASSERT_TRUE(st[0].has_depth);
    EXPECT_LT((st[0].centre_world - centre).norm(), 1e-9);
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_LT((st[0].corners_world[i] - corners[i]).norm(), 1e-9);
    // Disparity f B / Z.
    EXPECT_NEAR(st[0].mean_disparity, left.intrinsics.fx * 0.065 / depth, 1e-9);
  }
}

TEST(Stereo, CornerNoisePropagatesToDepthAsTheDisparityPredicts) {
  // Corner noise of sigma 0.25 px per coordinate: each disparity has sigma 0.25 sqrt 2 and the
  // centre's depth averages four corners, so its relative error is sigma_d / (2 d).
  const auto left = camera(0.0325);
  const auto right = camera(-0.0325);
  std::mt19937 gen(2);
  const double sigma = 0.25;
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Vector3d centre(2.1, 0.1, 1.1);  // 2 m in front of the cameras
  const double disparity = left.intrinsics.fx * 0.065 / 2.0;
  const double predicted = sigma * std::sqrt(2.0) / (2.0 * disparity);
  double sum2 = 0.0;
  const int trials = 400;
  for (int trial = 0; trial < trials; ++trial) {
    const auto corners = plate(centre);
    auto l = project(left, corners);
    auto r = project(right, corners);
    for (auto* v : {&l, &r}) {
      for (auto& p : *v) p += cv::Point2d(noise(gen), noise(gen));
    }
    const auto st = matchStereo({object(l)}, {object(r)}, left, right);
    ASSERT_TRUE(st[0].has_depth);
    const double rel = (st[0].centre_world.x() - centre.x()) / 2.0;
    sum2 += rel * rel;
  }
  const double rms = std::sqrt(sum2 / trials);
  EXPECT_NEAR(rms, predicted, 0.2 * predicted);
  EXPECT_LT(rms, 0.01);  // under 1 % at 2 m: within the 2 % the scenario needs
}

TEST(Stereo, AnObjectSeenByOneCameraOnlyHasNoDepth) {
  const auto left = camera(0.0325);
  const auto right = camera(-0.0325);
  const auto st = matchStereo({object(project(left, plate({1.9, 0.3, 1.0})))}, {}, left, right);
  ASSERT_EQ(st.size(), 1u);
  EXPECT_FALSE(st[0].has_depth);
  EXPECT_TRUE(st[0].right.empty());
}

TEST(Motion, SpeedAndDirectionFromPositionsOverTime) {
  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 0.004);  // 4 mm of localisation noise
  const Eigen::Vector3d dir = Eigen::Vector3d(0.1, -1.0, 0.05).normalized();
  std::vector<std::pair<double, Eigen::Vector3d>> track;
  for (int i = 0; i < 8; ++i) {
    const double t = 0.25 * i;
    track.emplace_back(t, Eigen::Vector3d(2.0, 0.3, 0.8) + 0.2 * t * dir +
                              Eigen::Vector3d(noise(gen), noise(gen), noise(gen)));
  }
  const auto m = estimateMotion(track);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->speed, 0.2, 0.02);  // 20 cm/s within 10 %
  EXPECT_LT(std::acos(std::clamp(m->direction.dot(dir), -1.0, 1.0)) * 180.0 / M_PI, 5.0);
  EXPECT_FALSE(estimateMotion({track[0]}).has_value());
}

}  // namespace
}  // namespace avsa::vision
