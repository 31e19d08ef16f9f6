// The furnished room (models/flute_violin_room.xml): its furniture's boards are meshes with
// texture coordinates (models/meshes/board.obj scaled), so their texture lies on every face.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {
namespace {

/// The standard deviation of grey over a 5 x 5 cm square of a surface around world point
/// `centre` (the square spans `u` and `v`), seen by the left camera.
double greySpread(const robot::CameraImage& image, const Eigen::Vector3d& centre,
                  const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  std::vector<cv::Point> corners;
  for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector3d p =
        image.world_from_camera.inverse() * (centre + 0.025 * (a * u + b * v));
    const Eigen::Vector2d px = image.intrinsics.project(p);
    corners.emplace_back(static_cast<int>(std::lround(px.x())),
                         static_cast<int>(std::lround(px.y())));
  }
  cv::Mat grey;
  cv::cvtColor(image.rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  cv::fillConvexPoly(mask, corners, cv::Scalar(255));
  cv::erode(mask, mask, cv::Mat());  // no pixel of the square's edge
  EXPECT_GT(cv::countNonZero(mask), 50) << "the square is not in view";
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(grey, mean, sd, mask);
  return sd[0];
}

// The bookshelf's back panel between two shelves, facing the robot, under directional light:
// flat-coloured it would be one grey level (a plane lit alike everywhere); its wood texture's
// specks (3 % of texels 12 grey levels darker) and gradient give it a spread of at least one
// grey level. The plain wall beside it (plaster, 3 % specks of 8 levels) for comparison.
TEST(RoomModel, FurnitureBoardsCarryTheirTextureOnEveryFace) {
  World world(AVSA_MODELS_DIR "/flute_violin_room.xml");
  const mjModel_& m = world.model();
  int textured = 0;
  for (int i = 0; i < m.nmesh; ++i) textured += m.mesh_texcoordadr[i] >= 0 ? 1 : 0;
  EXPECT_GE(textured, 8);  // the eight boards (the plates' and the shade's meshes have none)
  robot::GazeCommand c;
  c.body_yaw = robot::degToRad(-30.0);
  c.neck_tilt = robot::degToRad(-8.0);
  world.command(c);
  ASSERT_TRUE(world.settle());
  Renderer renderer(world);
  const auto image = renderer.render(world, "left", 640, 480);
  // The back panel's front face: x = 3.29 + 0.145 - 0.005 m, between shelves 1 and 2.
  const double panel =
      greySpread(image, {3.429, -1.75, 0.70}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
  const double wall =
      greySpread(image, {3.449, -0.9, 1.2}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
  std::printf("grey spread: bookshelf panel %.2f, plaster wall %.2f grey levels\n", panel, wall);
  EXPECT_GT(panel, 1.0);
}

}  // namespace
}  // namespace avsa::sim
