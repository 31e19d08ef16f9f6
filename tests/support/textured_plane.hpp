#pragma once
// A textured plane with exact ground truth (tests and benches): a real photograph as a MuJoCo
// texture on a plane 1.5 m in front of the SIG robot, rendered by the left camera from two
// robot poses, so that the homography between the two images is the plane's, known exactly.
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"
#include "photograph.hpp"

namespace avsa::testing {

struct TexturedPlaneViews {
  robot::CameraImage a;
  robot::CameraImage b;
  Eigen::Vector3d plane_point;   ///< world frame (m)
  Eigen::Vector3d plane_normal;  ///< toward the robot
};

/// Writes dir/photo.png (the photograph; MuJoCo 2.2 reads PNG textures) and dir/scene.xml:
/// the robot of models/sig.xml and the photograph on a 2.0 x 1.5 m plane whose centre is
/// 1.5 m ahead of the cameras, facing them. Returns the scene's path.
inline std::filesystem::path writeTexturedPlaneScene(const std::filesystem::path& dir,
                                                     const std::filesystem::path& photo) {
  const cv::Mat img = cv::imread(photo.string());
  if (img.empty()) throw Error(photo.string() + ": cannot read the photograph");
  std::filesystem::create_directories(dir);
  cv::imwrite((dir / "photo.png").string(), img);
  const auto scene = dir / "scene.xml";
  std::ofstream out(scene);
  out << "<mujoco model=\"textured_plane\">\n"
      // MuJoCo resolves an include relative to the including file's directory.
      << "  <include file=\""
      << std::filesystem::relative(std::filesystem::path(AVSA_MODELS_DIR) / "sig.xml", dir).string()
      << "\"/>\n"
      << "  <asset>\n"
      << "    <texture name=\"photo\" type=\"2d\" file=\"photo.png\"/>\n"
      << "    <material name=\"photo\" texture=\"photo\" texrepeat=\"1 1\" specular=\"0\" "
         "shininess=\"0\"/>\n"
      << "  </asset>\n"
      << "  <worldbody>\n"
      << "    <light directional=\"true\" pos=\"0 0 4\" dir=\"0.3 0 -1\" diffuse=\"0.6 0.6 0.6\" "
         "specular=\"0 0 0\" castshadow=\"false\"/>\n"
      // A plane's normal is its local +z; -90 degrees about y turns it to world -x.
      << "    <geom name=\"photo\" type=\"plane\" size=\"1.0 0.75 0.01\" pos=\"1.6 0 1.2\" "
         "euler=\"0 -90 0\" material=\"photo\"/>\n"
      << "  </worldbody>\n"
      << "</mujoco>\n";
  if (!out) throw Error(scene.string() + ": cannot write the scene");
  return scene;
}

/// The left camera's images at the zero pose (a) and with the body turned by body_yaw_deg and
/// the neck tilted by neck_tilt_deg (b).
inline TexturedPlaneViews renderTexturedPlane(const std::filesystem::path& scene, int width,
                                              int height, double body_yaw_deg,
                                              double neck_tilt_deg) {
  sim::World world(scene);
  sim::Renderer renderer(world);
  TexturedPlaneViews v;
  world.settle();
  v.a = renderer.render(world, "left", width, height);
  world.setJointTarget(robot::Joint::kBodyYaw, body_yaw_deg * M_PI / 180.0);
  world.setJointTarget(robot::Joint::kNeckTilt, neck_tilt_deg * M_PI / 180.0);
  world.settle();
  v.b = renderer.render(world, "left", width, height);
  v.plane_point = {1.6, 0.0, 1.2};
  v.plane_normal = {-1.0, 0.0, 0.0};
  return v;
}

}  // namespace avsa::testing
