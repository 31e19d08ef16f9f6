// Stereo and motion on rendered images (Sect. 6.5, 3.3): the violin's square plate placed and
// moved in the simulated scene, seen by the SIG's canonical stereo pair at 640 x 480.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "avsa/attention/loop.hpp"
#include "avsa/sim/sim_robot.hpp"
#include "avsa/vision/stereo.hpp"
#include "avsa/vision/stereo_clusters.hpp"

namespace avsa::attention {
namespace {

// The stereo clustering is vision's (perception/vision, Sect. 6.5); the motion gate at the end
// is attention's, on the same renders.
using vision::CastShadowTest;
using vision::StereoClusterPerception;
using vision::StereoPerception;

const char* kScene = AVSA_MODELS_DIR "/flute_violin.xml";

/// 640 x 480 with 4x multisampling: without it an edge that falls on a pixel boundary renders
/// as a hard two-pixel step whose flat ridge can break a contour (a real camera's optics blur
/// it; docs/vision.md).
sim::SimRobotConfig config() {
  sim::SimRobotConfig c;
  c.image_width = 640;
  c.image_height = 480;
  c.quality.multisamples = 4;
  return c;
}

/// The square's observation (four corners), or nullptr.
const VisualObservation* square(const StereoPerception& p) {
  for (const auto& o : p.observations) {
    if (o.corners_left.size() == 4) return &o;
  }
  return nullptr;
}

TEST(StereoOnRenders, DepthWithinTwoPercentToTwoMetresFivePercentAtThreeLateralWithinOneCm) {
  sim::SimRobot robot(kScene, config());
  StereoClusterPerception perception;
  const auto& rf = robot.world().reportFrame();
  for (const double z : {1.0, 1.5, 2.0, 3.0}) {
    for (const double lateral : {-0.15, 0.0, 0.15}) {
      // The plate's front face at depth z from the cameras (report origin), 5 mm in front of
      // its centre.
      const Eigen::Vector3d centre = rf.toWorld({lateral, -0.05, z + 0.005});
      robot.world().setMocapPose("violin", centre);
      robot.advance(0.01);
      const auto p = perception.perceive(robot.captureStereo(), rf);
      SCOPED_TRACE("z " + std::to_string(z) + " lateral " + std::to_string(lateral) + ": " +
                   std::to_string(p.left_polygons.size()) + " left polygons, " +
                   std::to_string(p.right_polygons.size()) + " right, graph " +
                   std::to_string(p.right_graph.graph.vertices.size()) + " V " +
                   std::to_string(p.right_graph.graph.edges.size()) + " E");
      const auto* o = square(p);
      ASSERT_NE(o, nullptr);
      ASSERT_TRUE(o->center_world.has_value());
      const Eigen::Vector3d got = rf.fromWorld(*o->center_world);
      const Eigen::Vector3d want = rf.fromWorld(centre) - Eigen::Vector3d(0, 0, 0.005);
      EXPECT_LE(std::abs(got.z() - want.z()), (z <= 2.0 ? 0.02 : 0.05) * want.z());
      std::printf("z %.1f m, lateral %+.2f m: depth error %+.2f %%, lateral error %.2f cm\n", z,
                  lateral, 100.0 * (got.z() - want.z()) / want.z(),
                  100.0 * std::hypot(got.x() - want.x(), got.y() - want.y()));
      EXPECT_LE(std::hypot(got.x() - want.x(), got.y() - want.y()), 0.01);
    }
  }
}

// At the default render quality (RenderQuality::fast(): no shadows, 4x multisampling), 18
// placements per depth spanning one pixel of disparity (z + k z^2 / (18 f B)), each at one of
// three lateral offsets: the disparity comes from sub-pixel corners, not whole or half pixels.
// Worst depth error at most 1 % from 1 to 2 m and 2.5 % at 3 m (without multisampling the
// rendered plate moves in whole pixels: 1.7 %, 2.6 %, 3.4 %, 4.9 %).
TEST(StereoOnRenders, SubPixelDisparityWorstDepthErrorOnePercentToTwoMetres) {
  sim::SimRobot robot(kScene);  // 640 x 480, RenderQuality::fast()
  StereoClusterPerception perception;
  const auto& rf = robot.world().reportFrame();
  const auto probe = robot.captureStereo();
  const double fb = probe.left.intrinsics.fx * (probe.left.world_from_camera.translation() -
                                                probe.right.world_from_camera.translation())
                                                   .norm();
  for (const double z0 : {1.0, 1.5, 2.0, 3.0}) {
    double worst = 0.0;
    for (int k = 0; k < 18; ++k) {
      const double z = z0 + k * z0 * z0 / (18.0 * fb);
      const double lateral = 0.1 * (k % 3 - 1);
      const Eigen::Vector3d centre = rf.toWorld({lateral, -0.05, z + 0.005});
      robot.world().setMocapPose("violin", centre);
      robot.advance(0.01);
      const auto p = perception.perceive(robot.captureStereo(), rf);
      const auto* o = square(p);
      ASSERT_NE(o, nullptr) << z;
      ASSERT_TRUE(o->center_world.has_value()) << z;
      const double got = rf.fromWorld(*o->center_world).z();
      worst = std::max(worst, std::abs(got - z) / z);
    }
    std::printf("plate at %.1f m + one pixel of disparity in 18 steps: worst depth error %.2f %%\n",
                z0, 100.0 * worst);
    EXPECT_LE(worst, z0 <= 2.0 ? 0.01 : 0.025) << z0;
  }
}

// A cluster lying flat on the floor (a shadow, a mark) is no object: with shadows
// (RenderQuality::best()), the plate 0.3 m above the floor at 1.5 to 2.1 m and the head tilted
// 30 degrees down, the plate's shadow on the floor is a dark polygon that both cameras see and
// stereo pairs, its centre within 5 cm of the floor (its corners, on the shadow's soft edges,
// within 9 cm). It is counted and left out; the plate stays.
TEST(StereoOnRenders, AShadowOnTheFloorIsNoObject) {
  sim::SimRobotConfig c = config();
  c.quality = sim::RenderQuality::best();
  sim::SimRobot robot(kScene, c);
  StereoClusterPerception perception;
  CastShadowTest off;  // the floor rule alone (the shadows on the floor pass both)
  off.min_ratio = 0.0;
  StereoClusterPerception without_floor_test({}, {}, 0.0, off);
  const auto& rf = robot.world().reportFrame();
  robot::GazeCommand look_down;
  look_down.neck_tilt = robot::degToRad(-30.0);
  robot.command(look_down);
  ASSERT_TRUE(robot.world().settle());
  int shadows = 0;
  int dark = 0;
  int placements = 0;
  for (const double z : {1.5, 1.8, 2.1}) {
    for (const double lateral : {-0.2, 0.0, 0.2}) {
      const Eigen::Vector3d centre(0.1 + z, -lateral, 0.3);  // world: x ahead, y left, z up
      robot.world().setMocapPose("violin", centre);
      robot.advance(0.01);
      const auto frame = robot.captureStereo();
      const auto p = perception.perceive(frame, rf);
      const auto q = without_floor_test.perceive(frame, rf);
      ++placements;
      // The shadow: a stereo cluster whose centre is on the floor (within 5 cm).
      int flat = 0;
      for (const auto& st : q.stereo) flat += st.has_depth && std::abs(st.centre_world.z()) <= 0.05;
      shadows += flat;
      SCOPED_TRACE("z " + std::to_string(z) + " lateral " + std::to_string(lateral));
      EXPECT_EQ(p.on_floor, flat);
      // What is left of the shadows (one seen by a single camera has no depth for the floor
      // rule) is a cast shadow by its colour.
      EXPECT_EQ(p.observations.size() + static_cast<std::size_t>(flat + p.cast_shadows),
                q.observations.size());
      dark += p.cast_shadows;
      for (const auto& o : p.observations) {
        if (o.center_world) {
          EXPECT_GT(o.center_world->z(), 0.05);
        }
      }
      const auto* plate = square(p);
      ASSERT_NE(plate, nullptr);
      ASSERT_TRUE(plate->center_world.has_value());
      EXPECT_NEAR(plate->center_world->z(), 0.3, 0.03);
    }
  }
  std::printf(
      "%d placements with shadows: %d shadow clusters on the floor left out, %d more by "
      "their colour\n",
      placements, shadows, dark);
  EXPECT_GT(shadows, 0);  // the shadows were there to leave out
  // A small object standing on the floor (the flute's 10 cm triangle, its base on the floor:
  // every corner within 9 cm, its centroid at 2.9 cm) stands upright: it stays an object.
  robot.world().setMocapPose("violin", Eigen::Vector3d(1.9, 1.5, 0.3));  // out of view
  robot.world().setMocapPose("flute", Eigen::Vector3d(1.8, 0.0, 0.0289));
  robot.advance(0.01);
  const auto p = perception.perceive(robot.captureStereo(), rf);
  bool triangle = false;
  for (const auto& o : p.observations) triangle = triangle || o.corners_left.size() == 3;
  EXPECT_TRUE(triangle);
}

// A cast shadow on a wall is no object either. With shadows (RenderQuality::best()) the plate
// 1.15 m up at 3 m (18 placements spanning a pixel of disparity, as above) casts its shadow on
// the back wall 3.5 m away, low down: a grey polygon that stereo pairs and triangulates on the
// wall. It is the wall's colour with the key light blocked (inside / outside alike in every
// channel, between 0.5 and 0.95); the black plate is 0.05 of the wall. Each shadow cluster is
// counted and left out; the plate stays every time.
TEST(StereoOnRenders, APlatesShadowOnTheWallIsNoObject) {
  sim::SimRobotConfig c = config();
  c.quality = sim::RenderQuality::best();
  sim::SimRobot robot(kScene, c);
  StereoClusterPerception perception;
  CastShadowTest off;
  off.min_ratio = 0.0;
  StereoClusterPerception without_shadow_test({}, {}, StereoClusterPerception::kFloorBandM, off);
  const auto& rf = robot.world().reportFrame();
  const auto probe = robot.captureStereo();
  const double fb = probe.left.intrinsics.fx * (probe.left.world_from_camera.translation() -
                                                probe.right.world_from_camera.translation())
                                                   .norm();
  int shadows = 0;
  for (int k = 0; k < 18; ++k) {
    const double z = 3.0 + k * 9.0 / (18.0 * fb);
    const double lateral = 0.1 * (k % 3 - 1);
    const Eigen::Vector3d centre = rf.toWorld({lateral, -0.05, z + 0.005});
    robot.world().setMocapPose("violin", centre);
    robot.advance(0.01);
    const auto frame = robot.captureStereo();
    const auto p = perception.perceive(frame, rf);
    const auto q = without_shadow_test.perceive(frame, rf);
    SCOPED_TRACE("placement " + std::to_string(k));
    // The shadow: a cluster on the back wall (x = 3.45 m, its face), far from the plate.
    int on_wall = 0;
    for (const auto& st : q.stereo) {
      on_wall += st.has_depth && std::abs(st.centre_world.x() - 3.45) < 0.15 &&
                 (st.centre_world - centre).norm() > 0.3;
    }
    shadows += on_wall;
    EXPECT_GE(p.cast_shadows, on_wall);
    EXPECT_EQ(p.observations.size() + static_cast<std::size_t>(p.cast_shadows),
              q.observations.size());
    for (const auto& o : p.observations) {
      if (o.center_world) {
        EXPECT_LT((*o.center_world - centre).norm(), 0.2);  // only the plate is left
      }
    }
    const auto* plate = square(p);
    ASSERT_NE(plate, nullptr);
    ASSERT_TRUE(plate->center_world.has_value());
    EXPECT_LT((*plate->center_world - centre).norm(), 0.1);
  }
  std::printf("18 placements at 3 m with shadows: %d shadow clusters on the wall left out\n",
              shadows);
  EXPECT_GT(shadows, 0);  // the shadows were there to leave out
}

TEST(StereoOnRenders, AnObjectSeenByTheLeftCameraOnlyHasNoDepth) {
  sim::SimRobot robot(kScene, config());
  StereoClusterPerception perception;
  const auto& rf = robot.world().reportFrame();
  // At 2 m, 74.5 cm left: wholly inside the left image, cut by the right image's border.
  robot.world().setMocapPose("violin", rf.toWorld({-0.745, 0.0, 2.005}));
  robot.advance(0.01);
  const auto p = perception.perceive(robot.captureStereo(), rf);
  ASSERT_EQ(p.left_polygons.size(), 1u);
  EXPECT_TRUE(p.right_polygons.empty());
  const auto* o = square(p);
  ASSERT_NE(o, nullptr);
  EXPECT_FALSE(o->center_world.has_value());
  EXPECT_TRUE(o->corners_right.empty());
  // Its direction still comes from the left camera's ray (the camera 3.25 cm left of the
  // report origin, depth unknown).
  EXPECT_NEAR(o->direction.h_deg, -robot::radToDeg(std::atan2(0.745 - 0.0325, 2.0)), 0.5);
}

TEST(MotionOnRenders, TwentyCmPerSecondWithinTenPercentAndFiveDegrees) {
  sim::SimRobot robot(kScene, config());
  StereoClusterPerception perception;
  const auto& rf = robot.world().reportFrame();
  // Left and away from the robot at 20 cm/s (report frame: -x and +z), from 1.5 m.
  const Eigen::Vector3d dir = Eigen::Vector3d(-0.8, 0.0, 0.6).normalized();
  const Eigen::Vector3d start(0.2, -0.05, 1.505);
  std::vector<std::pair<double, Eigen::Vector3d>> track;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    robot.world().setMocapPose("violin", rf.toWorld(start + 0.2 * t * dir));
    robot.advance(0.01);
    const auto p = perception.perceive(robot.captureStereo(), rf);
    const auto* o = square(p);
    ASSERT_NE(o, nullptr) << k;
    ASSERT_TRUE(o->center_world.has_value()) << k;
    track.emplace_back(t, rf.fromWorld(*o->center_world));
  }
  const auto m = vision::estimateMotion(track);
  ASSERT_TRUE(m.has_value());
  std::printf("motion: %.3f m/s, %.2f deg off\n", m->speed,
              robot::radToDeg(std::acos(std::clamp(m->direction.dot(dir), -1.0, 1.0))));
  EXPECT_NEAR(m->speed, 0.2, 0.02);
  EXPECT_LE(robot::radToDeg(std::acos(std::clamp(m->direction.dot(dir), -1.0, 1.0))), 5.0);
}

TEST(GraphsOnRenders, RenderedSquaresAndTrianglesAtAnyRotationGiveTheirCornersWithinTwoPixels) {
  sim::SimRobot robot(kScene, config());
  StereoClusterPerception perception;
  const auto& rf = robot.world().reportFrame();
  // The plates' front-face corners in their body frames (models/flute_violin.xml).
  const std::vector<Eigen::Vector3d> square = {
      {-0.005, 0.07, 0.07}, {-0.005, -0.07, 0.07}, {-0.005, -0.07, -0.07}, {-0.005, 0.07, -0.07}};
  const std::vector<Eigen::Vector3d> triangle = {
      {-0.005, 0.0, 0.057735}, {-0.005, -0.05, -0.028868}, {-0.005, 0.05, -0.028868}};
  int images = 0;
  for (const auto& [body, corners] : {std::pair{"violin", square}, std::pair{"flute", triangle}}) {
    for (const double z : {1.2, 2.0}) {
      for (const double angle : {0.0, 30.0, 75.0, 140.0, 210.0, 300.0}) {
        // Both plates out of view but the one under test, turned about its normal.
        robot.world().setMocapPose("violin", rf.toWorld({3.0, 0.0, 2.0}));
        robot.world().setMocapPose("flute", rf.toWorld({-3.0, 0.0, 2.0}));
        const Eigen::Quaterniond q(
            Eigen::AngleAxisd(angle * M_PI / 180.0, Eigen::Vector3d::UnitX()));
        const Eigen::Vector3d centre = rf.toWorld({0.05, -0.04, z + 0.005});
        robot.world().setMocapPose(body, centre, q);
        robot.advance(0.01);
        const auto frame = robot.captureStereo();
        const auto p = perception.perceive(frame, rf);
        SCOPED_TRACE(std::string(body) + " z " + std::to_string(z) + " angle " +
                     std::to_string(angle));
        const auto& g = p.left_graph.graph;
        ASSERT_EQ(g.vertices.size(), corners.size());
        ASSERT_EQ(g.edges.size(), corners.size());
        for (const auto& c : corners) {
          const Eigen::Vector3d w = centre + q * c;
          const Eigen::Vector2d uv =
              frame.left.intrinsics.project(frame.left.world_from_camera.inverse() * w);
          double best = 1e300;
          for (const auto& v : g.vertices)
            best = std::min(best, std::hypot(v.position.x - uv.x(), v.position.y - uv.y()));
          EXPECT_LE(best, 2.0);
        }
        ++images;
      }
    }
  }
  EXPECT_EQ(images, 24);
}

}  // namespace
}  // namespace avsa::attention

namespace avsa::attention {
namespace {

using vision::StereoClusterPerception;

KnowledgeBase squareKnowledge() {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "avsa_kb_square.yaml";
  std::ofstream(p) << R"(shapes:
  - {name: square, vertices: [[0, 0], [14, 0], [14, 14], [0, 14]], edges: [[0, 1], [1, 2], [2, 3], [3, 0]]}
objects:
  - {name: violin, shape: square}
)";
  return KnowledgeBase::load(p);
}

bool moved(const Decision& d) {
  return std::any_of(d.stimuli.begin(), d.stimuli.end(),
                     [](const Stimulus& s) { return s.kind == Stimulus::Kind::kMoved; });
}

// The motion gate of docs/attention.md on rendered stereo: the plate at rest from 0.8 to 3.5 m
// (20 degrees to the right: the room's far wall is 3.4 m straight ahead of the cameras),
// seen from three robot poses each (the gaze 6 degrees left of it, on it, 6 degrees right: the
// plate at other pixels, the head and cameras elsewhere), is never a motion; moved 10 cm
// sideways at 2 m it is, at the first sighting.
TEST(MotionGateOnRenders, AtRestNeverMovedFromPointEightToThreeAndAHalfMetresTenCmAtTwoAlways) {
  for (const int width : {320, 640}) {
    sim::SimRobotConfig c = config();
    c.image_width = width;
    c.image_height = width * 3 / 4;
    sim::SimRobot robot(kScene, c);
    StereoClusterPerception perception;
    GazeController gaze;
    const auto& rf = robot.world().reportFrame();
    robot.world().setMocapPose("flute", rf.toWorld({-3.0, 0.0, -2.0}));  // out of every view
    for (const double z : {0.8, 1.2, 1.6, 2.0, 2.5, 3.0, 3.5}) {
      DecliningTeacher teacher;
      GraphShapeRecognizer recognizer;
      SelectiveAttention att(squareKnowledge(), teacher, recognizer);
      // 20 degrees to the right, so that 3.5 m fits before the far wall (3.4 m straight ahead).
      const double az = robot::degToRad(20.0);
      const Eigen::Vector3d plate(z * std::sin(az), -0.12 * z, z * std::cos(az) + 0.005);
      robot.world().setMocapPose("violin", rf.toWorld(plate));
      int sightings = 0;
      for (const double off_deg : {0.0, -6.0, 6.0, 0.0}) {
        const double a = robot::degToRad(off_deg);
        const Eigen::Vector3d target =
            plate + Eigen::Vector3d(z * std::sin(a), 0.0, z * (std::cos(a) - 1.0));
        robot.command(gaze.lookAt(rf.toWorld(target), robot.jointState()));
        robot.advance(2.0);
        const auto p = perception.perceive(robot.captureStereo(), rf);
        const auto* o = square(p);
        if (o == nullptr || !o->center_world) continue;
        ++sightings;
        // The unchanged-corner inhibition would skip a sighting from the same pixels: every
        // sighting here is from another pose, so each reaches the motion test.
        const Decision d = att.process(robot.now(), {*o}, {}, "vision");
        EXPECT_FALSE(moved(d)) << width << " px, " << z << " m, gaze " << off_deg;
      }
      EXPECT_GE(sightings, 3) << width << " px, " << z << " m";
      if (z == 2.0) {
        robot.world().setMocapPose("violin", rf.toWorld(plate + Eigen::Vector3d(-0.10, 0, 0)));
        robot.advance(0.05);
        const auto p = perception.perceive(robot.captureStereo(), rf);
        const auto* o = square(p);
        ASSERT_NE(o, nullptr);
        EXPECT_TRUE(moved(att.process(robot.now(), {*o}, {}, "vision"))) << width << " px";
      }
    }
  }
}

}  // namespace
}  // namespace avsa::attention
