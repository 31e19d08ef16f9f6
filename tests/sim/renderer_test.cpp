#include "avsa/sim/renderer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "../support/bare_mujoco.hpp"
#include "avsa/common/error.hpp"
#include "avsa/robot/frames.hpp"

namespace avsa::sim {
namespace {

using robot::degToRad;

const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";
constexpr double kHalfSide = 0.07;        // the violin plate: 14 x 14 cm
constexpr double kHalfThickness = 0.005;  // 1 cm thick

/// Corners of a dark convex quadrilateral on a light background, measured independently of any
/// camera model: each side is a line fitted to the region's boundary pixels, moved half a pixel
/// outwards (the boundary pixels' centres lie half a pixel inside the true edge), and adjacent
/// sides are intersected.
std::vector<Eigen::Vector2d> measureDarkQuad(const cv::Mat& rgb) {
  cv::Mat gray;
  cv::Mat mask;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  cv::threshold(gray, mask, 100, 255, cv::THRESH_BINARY_INV);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return {};
  const auto& c = *std::max_element(contours.begin(), contours.end(), [](auto& a, auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  std::vector<cv::Point> approx;
  cv::approxPolyDP(c, approx, 0.02 * cv::arcLength(c, true), true);
  if (approx.size() != 4) return {};
  cv::Moments mo = cv::moments(c);
  const Eigen::Vector2d centre(mo.m10 / mo.m00, mo.m01 / mo.m00);

  std::vector<Eigen::Vector3d> lines;  // homogeneous lines a x + b y + c = 0, (a, b) unit
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d p(approx[i].x, approx[i].y);
    const Eigen::Vector2d q(approx[(i + 1) % 4].x, approx[(i + 1) % 4].y);
    const Eigen::Vector2d dir = (q - p).normalized();
    const double len = (q - p).norm();
    std::vector<cv::Point2f> side;
    for (const auto& pt : c) {
      const Eigen::Vector2d x(pt.x, pt.y);
      const double along = (x - p).dot(dir);
      const double across = std::abs((x - p).x() * dir.y() - (x - p).y() * dir.x());
      if (along > 0.15 * len && along < 0.85 * len && across < 3.0) side.emplace_back(pt.x, pt.y);
    }
    cv::Vec4f fit;
    cv::fitLine(side, fit, cv::DIST_L2, 0, 0.01, 0.01);
    Eigen::Vector2d n(-fit[1], fit[0]);
    const Eigen::Vector2d on(fit[2], fit[3]);
    if ((on - centre).dot(n) < 0) n = -n;  // outward normal
    lines.emplace_back(n.x(), n.y(), -n.dot(on) - 0.5);
  }
  std::vector<Eigen::Vector2d> corners;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d x = lines[i].cross(lines[(i + 3) % 4]);
    corners.emplace_back(x.x() / x.z(), x.y() / x.z());
  }
  return corners;
}

/// Pinhole projection of the plate's front face corners with the renderer's reported
/// intrinsics and camera pose.
std::vector<Eigen::Vector2d> projectFrontFace(const Eigen::Isometry3d& plate,
                                              const robot::CameraImage& image) {
  std::vector<Eigen::Vector2d> out;
  for (double sy : {-1.0, 1.0}) {
    for (double sz : {-1.0, 1.0}) {
      const Eigen::Vector3d world =
          plate * Eigen::Vector3d(-kHalfThickness, sy * kHalfSide, sz * kHalfSide);
      out.push_back(image.intrinsics.project(image.world_from_camera.inverse() * world));
    }
  }
  return out;
}

double worstCornerError(const std::vector<Eigen::Vector2d>& measured,
                        const std::vector<Eigen::Vector2d>& expected) {
  double worst = 0.0;
  for (const auto& e : expected) {
    double best = 1e9;
    for (const auto& m : measured) best = std::min(best, (m - e).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

class RendererTest : public ::testing::Test {
 protected:
  /// Places the violin plate in front of the left camera, rotated about the optical axis.
  Eigen::Isometry3d placePlate(double distance, double roll_deg, double dy = 0.04,
                               double dz = 0.03) {
    const Eigen::Vector3d cam = world_.cameraPose("left").translation();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = cam + Eigen::Vector3d(distance, dy, dz);
    pose.linear() =
        Eigen::AngleAxisd(degToRad(roll_deg), Eigen::Vector3d::UnitX()).toRotationMatrix();
    world_.setMocapPose("violin", pose.translation(), Eigen::Quaterniond(pose.linear()));
    return pose;
  }

  World world_{kScene};
};

TEST_F(RendererTest, RendersWithoutADisplay) {
  ::unsetenv("DISPLAY");
  Renderer renderer(world_);
  const auto image = renderer.render(world_, "left", 320, 240);
  ASSERT_EQ(image.rgb.type(), CV_8UC3);
  EXPECT_EQ(image.rgb.cols, 320);
  EXPECT_EQ(image.rgb.rows, 240);
  // The violin is in view at t = 0: the image holds both the light wall and the black plate.
  double lo = 0.0;
  double hi = 0.0;
  cv::Mat gray;
  cv::cvtColor(image.rgb, gray, cv::COLOR_RGB2GRAY);
  cv::minMaxLoc(gray, &lo, &hi);
  EXPECT_LT(lo, 40.0);
  EXPECT_GT(hi, 150.0);
}

TEST_F(RendererTest, PlateCornersMatchThePinholeProjectionAtWideAndFullZoom) {
  Renderer renderer(world_);
  for (const double zoom : {1.0, 3.0}) {
    SCOPED_TRACE("zoom " + std::to_string(zoom));
    world_.setZoom("left", zoom);
    ASSERT_TRUE(world_.settle(5.0));
    for (const double roll : {17.0, 63.0}) {
      const auto plate = placePlate(1.5, roll, zoom > 1 ? 0.0 : 0.15, zoom > 1 ? 0.0 : -0.1);
      const auto image = renderer.render(world_, "left", 640, 480);
      const auto measured = measureDarkQuad(image.rgb);
      ASSERT_EQ(measured.size(), 4u);
      EXPECT_LT(worstCornerError(measured, projectFrontFace(plate, image)), 1.0);
    }
  }
}

TEST_F(RendererTest, FullZoomTriplesTheFocalLength) {
  Renderer renderer(world_);
  const auto side = [&](double zoom) {
    world_.setZoom("left", zoom);
    EXPECT_TRUE(world_.settle(5.0));
    placePlate(1.6, 0.0, 0.0, 0.0);
    const auto q = measureDarkQuad(renderer.render(world_, "left", 640, 480).rgb);
    EXPECT_EQ(q.size(), 4u);
    double perimeter = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) perimeter += (q[i] - q[(i + 1) % q.size()]).norm();
    return perimeter / 4.0;
  };
  const double wide = side(1.0);
  const double tele = side(3.0);
  EXPECT_NEAR(tele / wide, 3.0, 0.02 * 3.0);
  const auto k = renderer.render(world_, "left", 640, 480).intrinsics;
  EXPECT_NEAR(k.fx / robot::CameraIntrinsics::fromVerticalFov(degToRad(34.0), 640, 480).fx, 3.0,
              1e-9);
}

TEST_F(RendererTest, StereoDisparityIsFocalTimesBaselineOverDepth) {
  Renderer renderer(world_);
  const Eigen::Vector3d mid = world_.reportFrame().originWorld();
  for (const double z : {0.8, 1.5, 3.0}) {
    SCOPED_TRACE("depth " + std::to_string(z));
    // A small square straight ahead of the camera midpoint: its front face at depth z.
    world_.setMocapPose("violin", mid + Eigen::Vector3d(z + kHalfThickness, 0.0, 0.0));
    const auto frame = renderer.renderStereo(world_, 640, 480);
    // The plate's centroid weighted by its coverage of each pixel (the default quality
    // multisamples, so edge pixels are partly plate): darkness below the background's level,
    // within 2 px of the dark pixels.
    const auto centroid_u = [](const cv::Mat& rgb) {
      cv::Mat gray;
      cv::Mat mask;
      cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
      cv::threshold(gray, mask, 100, 255, cv::THRESH_BINARY_INV);
      cv::Mat near;
      cv::dilate(mask, near, cv::Mat(), {-1, -1}, 2);
      cv::Mat ring = near & ~mask;
      const double background = cv::mean(gray, ring)[0];
      cv::Mat dark;
      gray.convertTo(dark, CV_32F, -1.0, background);
      dark = cv::max(dark, 0.0);
      dark.setTo(0.0, ~near);
      const cv::Moments m = cv::moments(dark, false);
      return m.m10 / m.m00;
    };
    const double disparity = centroid_u(frame.left.rgb) - centroid_u(frame.right.rgb);
    const double baseline =
        (frame.left.world_from_camera.translation() - frame.right.world_from_camera.translation())
            .norm();
    EXPECT_NEAR(disparity, frame.left.intrinsics.fx * baseline / z, 0.5);
  }
}

TEST_F(RendererTest, RendersAreDeterministic) {
  Renderer renderer(world_, RenderQuality::best());
  const auto a = renderer.renderStereo(world_, 320, 240);
  const auto b = renderer.renderStereo(world_, 320, 240);
  EXPECT_EQ(cv::norm(a.left.rgb, b.left.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right.rgb, b.right.rgb, cv::NORM_INF), 0.0);
  // A second renderer with the same settings gives the same bytes too.
  Renderer other(world_, RenderQuality::best());
  EXPECT_EQ(cv::norm(a.left.rgb, other.render(world_, "left", 320, 240).rgb, cv::NORM_INF), 0.0);
}

/// MuJoCo's own readback of a camera, its rows flipped to run top-down.
cv::Mat bareMujocoImage(const World& world, const char* camera, int w, int h, int multisamples) {
  avsa::testing::BareMujocoRenderer bare(world.model(), multisamples, false);
  cv::Mat up(h, w, CV_8UC3);
  bare.render(world.data(), bare.cameraId(camera), w, h, up.data);
  cv::Mat image;
  cv::flip(up, image, 0);
  return image;
}

// The renderer reads the off-screen buffer its own way (RGBA, resolved as mjr_readPixels
// resolves): byte for byte MuJoCo's own readback, with and without multisampling, at a width
// whose RGB rows are no multiple of 4 bytes, on the plates and on the furnished room.
TEST_F(RendererTest, ImagesAreByteForByteWhatMuJoCosOwnReadbackGives) {
  World room(AVSA_MODELS_DIR "/flute_violin_room.xml");
  for (World* w : {&world_, &room}) {
    for (const int samples : {0, 4}) {
      RenderQuality q = RenderQuality::fast();
      q.multisamples = samples;
      Renderer renderer(*w, q);
      for (const cv::Size size : {cv::Size(320, 240), cv::Size(333, 201)}) {
        const cv::Mat ours = renderer.render(*w, "left", size.width, size.height).rgb;
        const cv::Mat bare = bareMujocoImage(*w, "left", size.width, size.height, samples);
        ASSERT_EQ(ours.size(), bare.size());
        EXPECT_EQ(cv::norm(ours, bare, cv::NORM_INF), 0.0)
            << w->modelFile() << " " << samples << " samples, " << size;
        // Not a blank image on both sides: the plates and the room have light and dark.
        double lo = 0.0;
        double hi = 0.0;
        cv::minMaxLoc(ours.reshape(1), &lo, &hi);
        EXPECT_GT(hi - lo, 100.0);
      }
    }
  }
}

TEST_F(RendererTest, StereoFrameCarriesTimeAndBothCameras) {
  Renderer renderer(world_);
  world_.step(0.25);
  const auto frame = renderer.renderStereo(world_, 160, 120, 7);
  EXPECT_DOUBLE_EQ(frame.t, world_.time());
  EXPECT_EQ(frame.sequence, 7u);
  EXPECT_EQ(frame.left.camera, "left");
  EXPECT_EQ(frame.right.camera, "right");
  EXPECT_NEAR(frame.left.world_from_camera.translation().y() -
                  frame.right.world_from_camera.translation().y(),
              0.065, 1e-9);
}

TEST_F(RendererTest, BadRequestsGiveClearErrors) {
  Renderer renderer(world_);
  try {
    (void)renderer.render(world_, "middle", 320, 240);
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no camera named 'middle'"));
  }
  try {
    (void)renderer.render(world_, "left", 4000, 3000);
    FAIL() << "expected avsa::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("1280x960"));
  }
  World other(kScene);
  EXPECT_THROW((void)renderer.render(other, "left", 320, 240), Error);
}

}  // namespace
}  // namespace avsa::sim
