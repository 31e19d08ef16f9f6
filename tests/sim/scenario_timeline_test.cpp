// The scenario language's timeline, poses and shapes (docs/scenario-format.md): parallel
// branches, waypoints, background moves, timed sounds, waits on conditions, the robot's start
// pose, turned objects, polygons, boxes and cylinders; each against the geometry it must give.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/scene_model.hpp"
#include "scenario_files.hpp"

namespace avsa::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using test::kObjects;
using test::loadError;
using test::writeScenario;

/// A scenario played on a small robot (nothing is rendered), 10 ms at a time, with `view` as
/// what the loop knows; `each(t)` after every update.
struct Played {
  Scenario scenario;
  std::optional<SimRobot> robot;
  std::optional<ScenarioPlayer> player;

  explicit Played(const fs::path& file) : scenario(Scenario::load(file)) {
    auto cfg = scenario.robot;
    cfg.image_width = 64;
    cfg.image_height = 48;
    cfg.sounds = ScenarioPlayer::sounds(scenario);
    const SceneModel scene(scenario);
    robot.emplace(scene.path(), cfg);
    player.emplace(scenario, *robot);
  }
  template <typename Each>
  void run(Each each, const LoopView* view = nullptr, double max_s = 60.0) {
    while (!player->finished() && robot->now() < max_s) {
      player->update(view);
      each(robot->now());
      robot->advance(0.01);
      (void)robot->readAudio();
    }
  }
  [[nodiscard]] Eigen::Vector3d at(const std::string& name) const {
    return robot->world().reportFrame().fromWorldCm(player->objectWorld(name));
  }
  [[nodiscard]] double key(const std::string& label) const {
    for (const auto& [k, t] : player->keys())
      if (k == label) return t;
    return -1.0;
  }
};

TEST(ScenarioTimeline, ParallelBranchesMoveTwoObjectsAtOnceAndEndWithTheLongest) {
  Played p(writeScenario("parallel.yaml", kObjects +
                                              "timeline:\n"
                                              "  - key: a\n"
                                              "  - parallel:\n"
                                              "    - - move: {object: violin, by_cm: [-40, 0, 0], "
                                              "speed_cm_s: 20}\n"
                                              "      - key: violin_there\n"
                                              "    - - move: {object: flute, by_cm: [0, 0, -30], "
                                              "speed_cm_s: 10}\n"
                                              "      - key: flute_there\n"
                                              "  - key: b\n"));
  std::vector<std::pair<double, Eigen::Vector3d>> violin;
  std::vector<std::pair<double, Eigen::Vector3d>> flute;
  p.run([&](double t) {
    violin.emplace_back(t, p.at("violin"));
    flute.emplace_back(t, p.at("flute"));
  });
  // 40 cm at 20 cm/s and 30 cm at 10 cm/s, side by side: 2 s and 3 s, the parallel 3 s.
  EXPECT_NEAR(p.key("violin_there") - p.key("a"), 2.0, 0.011);
  EXPECT_NEAR(p.key("flute_there") - p.key("a"), 3.0, 0.011);
  EXPECT_NEAR(p.key("b") - p.key("a"), 3.0, 0.011);
  ASSERT_EQ(p.player->keys().size(), 4u);
  int checked = 0;
  for (std::size_t i = 0; i < violin.size(); ++i) {
    const double t = violin[i].first;
    if (t > 1.9) break;
    EXPECT_NEAR(violin[i].second.x(), 27.0 - 20.0 * t, 1e-6) << t;
    EXPECT_NEAR(flute[i].second.z(), 183.0 - 10.0 * t, 1e-6) << t;
    ++checked;
  }
  EXPECT_GE(checked, 180);
  EXPECT_NEAR(p.at("violin").x(), -13.0, 1e-9);
  EXPECT_NEAR(p.at("flute").z(), 153.0, 1e-9);
}

TEST(ScenarioTimeline, AMoveAlongWaypointsKeepsEachLegsSpeedAndABackgroundMoveLetsTheTimelineGoOn) {
  Played p(writeScenario(
      "path.yaml",
      kObjects + "timeline:\n"
                 "  - key: a\n"
                 "  - move: {object: flute, by_cm: [0, 50, 0], speed_cm_s: 10, wait: false}\n"
                 "  - move: {object: violin, path: [{by_cm: [-30, 0, 0], speed_cm_s: 30},\n"
                 "                                  {to_cm: [-3, -38, 143], speed_cm_s: 20}]}\n"
                 "  - key: b\n"
                 "  - wait: 0.5\n"));
  std::vector<std::pair<double, Eigen::Vector3d>> violin;
  std::vector<std::pair<double, double>> flute_y;
  p.run([&](double t) {
    violin.emplace_back(t, p.at("violin"));
    flute_y.emplace_back(t, p.at("flute").y());
  });
  // Leg 1: 30 cm at 30 cm/s (1 s); leg 2: 40 cm at 20 cm/s (2 s).
  EXPECT_NEAR(p.key("b") - p.key("a"), 3.0, 0.011);
  for (const auto& [t, x] : violin) {
    if (t < 1.0) {
      EXPECT_NEAR(x.x(), 27.0 - 30.0 * t, 1e-6) << t;
    } else if (t <= 3.0) {
      EXPECT_NEAR(x.z(), 183.0 - 20.0 * (t - 1.0), 1e-6) << t;
      EXPECT_NEAR(x.x(), -3.0, 1e-6) << t;
    }
  }
  // The flute moved in the background from t = 0, while the violin went its way: 10 cm/s for
  // the whole 3.5 s (it would take 5 s to arrive).
  for (const auto& [t, y] : flute_y) EXPECT_NEAR(y, -39.0 + 10.0 * t, 1e-6) << t;
  EXPECT_GT(flute_y.back().second, -39.0 + 34.0);
}

TEST(ScenarioTimeline, ASoundWithAnOffsetAndADurationPlaysExactlyThen) {
  Played p(writeScenario("play.yaml", kObjects +
                                          "timeline:\n"
                                          "  - play: {object: violin, after_s: 0.5, for_s: 1.0}\n"
                                          "  - wait: 2\n"));
  double on = -1.0;
  double off = -1.0;
  p.run([&](double t) {
    const bool playing = p.player->playing("violin");
    if (playing && on < 0.0) on = t;
    if (!playing && on >= 0.0 && off < 0.0) off = t;
  });
  EXPECT_NEAR(on, 0.5, 1e-9);
  EXPECT_NEAR(off, 1.5, 1e-9);
}

TEST(ScenarioTimeline, WaitUntilHoldsTheTimelineUntilItsConditionsAndATimeoutIsAFailure) {
  Played p(writeScenario(
      "until.yaml", kObjects + "timeline:\n"
                               "  - wait_until: {time_s: 0.7}\n"
                               "  - key: a\n"
                               "  - wait_until: {focus: flute, timeout_s: 0.4}\n"
                               "  - key: b\n"
                               "  - wait_until: {focus: violin, onset: violin, timeout_s: 5}\n"
                               "  - key: c\n"
                               "  - wait_until: {visible: violin, settled_s: 0.2, timeout_s: 5}\n"
                               "  - key: d\n"));
  LoopView view;
  p.run(
      [&](double t) {
        // The loop's view: the focus on the violin from 1.5 s, an onset of it at 1.8 s.
        if (t >= 1.5) view.focus = "violin";
        if (t >= 1.8 && view.onsets == 0) {
          view.onsets = 1;
          view.onsets_by_object["violin"] = 1;
        }
      },
      &view);
  EXPECT_NEAR(p.key("a"), 0.7, 1e-9);
  EXPECT_NEAR(p.key("b") - p.key("a"), 0.4, 0.011);  // timed out
  // Both conditions: the onset came last (at the first update after 1.8 s).
  EXPECT_GT(p.key("c"), 1.8);
  EXPECT_LT(p.key("c"), 1.83);
  EXPECT_NEAR(p.key("d") - p.key("c"), 0.2, 0.011);  // the violin is in view, the robot still
  ASSERT_EQ(p.player->failures().size(), 1u);
  EXPECT_THAT(p.player->failures()[0],
              HasSubstr(":8: timeline[2].wait_until: timed out after 0.4 s"));
  EXPECT_THAT(p.player->failures()[0], HasSubstr("waiting for the focus on flute"));
}

TEST(ScenarioTimeline, TheRobotStartsInItsPoseWithItsZoomAndHeadsForItsTargets) {
  Played p(writeScenario("pose.yaml", kObjects + "robot:\n"
                                                 "  joints_deg: {body_yaw: -40, neck_tilt: -10}\n"
                                                 "  targets_deg: {body_yaw: 20}\n"
                                                 "  zoom: 2\n"
                                                 "timeline:\n  - wait: 3\n"));
  const auto& w = p.robot->world();
  EXPECT_NEAR(robot::radToDeg(w.jointPosition(robot::Joint::kBodyYaw)), -40.0, 1e-9);
  EXPECT_NEAR(robot::radToDeg(w.jointPosition(robot::Joint::kNeckTilt)), -10.0, 1e-9);
  EXPECT_NEAR(w.zoom("left"), 2.0, 1e-12);
  double at_half_second = 0.0;
  p.run([&](double t) {
    if (std::abs(t - 0.5) < 0.005)
      at_half_second = robot::radToDeg(w.jointPosition(robot::Joint::kBodyYaw));
  });
  // Slewing at the body's 60 deg/s toward +20: -10 after 0.5 s (the servo lags a little).
  EXPECT_NEAR(at_half_second, -10.0, 3.0);
  EXPECT_NEAR(robot::radToDeg(w.jointPosition(robot::Joint::kBodyYaw)), 20.0, 0.5);
  EXPECT_THAT(loadError("badjoint.yaml", kObjects + "robot: {joints_deg: {elbow: 3}}\n"
                                                    "timeline:\n  - wait: 1\n"),
              HasSubstr("robot.joints_deg.elbow: expected a joint of models/sig.xml"));
  EXPECT_THAT(loadError("badzoom.yaml", kObjects + "robot: {zoom: 0.5}\ntimeline:\n  - wait: 1\n"),
              HasSubstr(":5: robot.zoom: expected a zoom factor 1 (wide) to 10"));
}

TEST(ScenarioTimeline, ObjectsTurnToTheirAnglesAndFaceTheRobot) {
  Played p(writeScenario("turn.yaml",
                         "objects:\n"
                         "  violin: {body: violin, position_cm: [27, -38, 183], yaw_deg: 30}\n"
                         "  flute: {body: flute, position_cm: [-123, -39, 183], face: robot}\n"
                         "timeline:\n"
                         "  - turn: {object: violin, by_deg: [-60, 0, 0], speed_deg_s: 30}\n"
                         "  - key: turned\n"
                         "  - move: {object: flute, by_cm: [100, 0, 0], speed_cm_s: 50}\n"));
  const auto normal = [&](const std::string& name) {  // the plate's normal, away from the robot
    return Eigen::Vector3d(p.robot->world().bodyPose(name).linear().col(0));
  };
  // Yaw 30 degrees: the normal turned counter-clockwise about the vertical.
  EXPECT_NEAR(std::atan2(normal("violin").y(), normal("violin").x()), robot::degToRad(30.0), 1e-9);
  const auto faces = [&](const std::string& name) {
    const Eigen::Vector3d head = p.robot->world().bodyPose("head").translation();
    const Eigen::Vector3d u = (p.player->objectWorld(name) - head).normalized();
    return normal(name).dot(u);
  };
  EXPECT_NEAR(faces("flute"), 1.0, 1e-12);
  double mid = 0.0;
  std::vector<double> facing;
  p.run([&](double t) {
    if (std::abs(t - 1.0) < 0.005)
      mid = robot::radToDeg(std::atan2(normal("violin").y(), normal("violin").x()));
    if (t > p.key("turned") && p.key("turned") >= 0.0) facing.push_back(faces("flute"));
  });
  // 60 degrees at 30 deg/s: 2 s; half way at 1 s.
  EXPECT_NEAR(p.key("turned"), 2.0, 0.011);
  EXPECT_NEAR(mid, 0.0, 0.4);
  EXPECT_NEAR(std::atan2(normal("violin").y(), normal("violin").x()), robot::degToRad(-30.0), 1e-9);
  // A plate that faces the robot keeps facing it while it moves.
  ASSERT_GE(facing.size(), 100u);
  for (const double f : facing) EXPECT_NEAR(f, 1.0, 1e-9);
}

TEST(ScenarioTimeline, TheNewFieldsCanBeSetFromTheCommandLineAndSwept) {
  std::vector<ScenarioOverride> sets;
  for (const char* spec :
       {"objects.violin.yaw_deg=45", "robot.zoom=2", "robot.joints_deg={neck_pan: 10}",
        "timeline.0.parallel.1.0.wait=0.7", "expect.teacher_questions=3"})
    sets.push_back(ScenarioOverride::parse(spec));
  const auto s = Scenario::load(
      writeScenario("sets.yaml",
                    kObjects + "timeline:\n  - parallel: [[{wait: 0.2}], [{wait: 0.3}]]\n"),
      sets);
  EXPECT_DOUBLE_EQ(s.object("violin")->orientation.yaw_deg, 45.0);
  EXPECT_DOUBLE_EQ(*s.start_pose.zoom, 2.0);
  ASSERT_EQ(s.start_pose.joints_rad.size(), 1u);
  EXPECT_NEAR(s.start_pose.joints_rad[0].second, robot::degToRad(10.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.timeline[0].branches[1][0].seconds, 0.7);
  EXPECT_EQ(*s.expect.teacher_questions, 3);
  // A furniture body of the furnished room is an object like any mocap body.
  std::ofstream(avsa::test::processTempDir("avsa_scenario") / "chair.yaml")
      << "model: " << AVSA_MODELS_DIR << "/flute_violin_room.xml\n"
      << "objects:\n  chair: {body: chair, position_cm: [60, -120, 250], yaw_deg: 200}\n"
         "timeline:\n  - wait: 0.1\n";
  Played p(avsa::test::processTempDir("avsa_scenario") / "chair.yaml");
  EXPECT_LT((p.at("chair") - Eigen::Vector3d(60, -120, 250)).norm(), 1e-9);
}

TEST(ScenarioTimeline, MalformedActionsNameTheLineAndField) {
  const auto t = [&](const std::string& actions) { return kObjects + "timeline:\n" + actions; };
  EXPECT_THAT(loadError("p1.yaml", t("  - parallel: [[{wait: 1}]]\n")),
              HasSubstr(":6: timeline[0].parallel: expected a list of 2 to 64 branches"));
  EXPECT_THAT(loadError("p2.yaml", t("  - parallel: [[{wait: 1}], [{jump: 1}]]\n")),
              HasSubstr("timeline[0].parallel[1][0]: expected one of the actions"));
  EXPECT_THAT(loadError("u1.yaml", t("  - wait_until: {timeout_s: 3}\n")),
              HasSubstr("timeline[0].wait_until: expected at least one condition"));
  EXPECT_THAT(loadError("u2.yaml", t("  - wait_until: {focus: drum}\n")),
              HasSubstr("timeline[0].wait_until.focus: expected the name of an object"));
  EXPECT_THAT(loadError("m1.yaml", t("  - move: {object: violin, by_cm: [1, 0, 0], path: "
                                     "[{by_cm: [1, 0, 0]}]}\n")),
              HasSubstr("timeline[0].move.path: expected a path or to_cm / by_cm, not both"));
  EXPECT_THAT(loadError("m2.yaml", t("  - move: {object: violin, path: [{by_cm: [1, 0, 0]}, "
                                     "{speed_cm_s: 3}]}\n")),
              HasSubstr("timeline[0].move.path[1]: expected one of to_cm or by_cm"));
  EXPECT_THAT(loadError("t1.yaml", t("  - turn: {object: violin, to_deg: [1, 2]}\n")),
              HasSubstr("timeline[0].turn.to_deg: expected [yaw, pitch, roll]"));
  EXPECT_THAT(loadError("pl.yaml", t("  - play: {object: violin, after_s: -1}\n")),
              HasSubstr("timeline[0].play.after_s: expected 0 to 600 s"));
  // A background move still counts toward the timeline's bound.
  EXPECT_THAT(loadError("long.yaml", t("  - move: {object: violin, by_cm: [1000, 0, 0], "
                                       "speed_cm_s: 0.2, wait: false}\n")),
              HasSubstr("expected a timeline of at most 3600 s"));
}

TEST(SceneModel, APolygonABoxAndACylinderAreRenderedAtTheirSizeFromTheirGeometry) {
  // An L of 20 x 20 cm with a 10 x 10 cm notch (area 300 cm^2), a box and a cylinder.
  const auto s = Scenario::load(writeScenario(
      "polygon.yaml",
      "objects:\n"
      "  ell: {shape: polygon, vertices_cm: [[-10, -10], [10, -10], [10, 0], [0, 0], [0, 10], "
      "[-10, 10]], colour: red, position_cm: [0, 0, 150]}\n"
      "  crate: {shape: box, size_cm: [16, 12, 30], colour: blue, position_cm: [-45, 0, 150]}\n"
      "  can: {shape: cylinder, size_cm: [10, 20], colour: green, position_cm: [45, 0, 150]}\n"
      "timeline:\n  - wait: 0.1\n"));
  auto cfg = s.robot;
  cfg.image_width = 640;
  cfg.image_height = 480;
  std::optional<SimRobot> robot;
  {
    const SceneModel scene(s);
    robot.emplace(scene.path(), cfg);
  }
  ScenarioPlayer player(s, *robot);
  const auto frame = robot->captureStereo();
  const cv::Mat& img = frame.left.rgb;
  const auto& cam = frame.left;
  const auto count = [&](auto colour) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) n += colour(img.at<cv::Vec3b>(y, x)) ? 1 : 0;
    return n;
  };
  const auto zOf = [&](const std::string& name) {
    return (cam.world_from_camera.inverse() * player.objectWorld(name)).z();
  };
  // The L's area in pixels: f^2 A / Z^2 at its front face (the notch stays open).
  const double z = zOf("ell") - 0.005;
  const double expected = cam.intrinsics.fx * cam.intrinsics.fy * 0.03 / (z * z);
  const int red = count([](const cv::Vec3b& c) { return c[0] > 120 && c[1] < 60 && c[2] < 60; });
  EXPECT_NEAR(red, expected, 0.05 * expected);
  // The notch's centre (5, 5) cm is background; the L's arm centre (5, -5) cm is red.
  const auto pixel = [&](double x_cm, double y_cm) {
    const Eigen::Vector3d w =
        player.objectWorld("ell") + robot->world().reportFrame().worldFromReportRotation() *
                                        Eigen::Vector3d(x_cm / 100.0, y_cm / 100.0, -0.005);
    const Eigen::Vector2d uv = cam.intrinsics.project(cam.world_from_camera.inverse() * w);
    return img.at<cv::Vec3b>(static_cast<int>(std::lround(uv.y())),
                             static_cast<int>(std::lround(uv.x())));
  };
  EXPECT_GT(pixel(5, 5)[1], 100);  // not the red plate: the light wall behind the notch
  EXPECT_GT(pixel(5, -5)[0], 120);
  EXPECT_LT(pixel(5, -5)[1], 60);
  // Extents through a point's pixel along its row and its column.
  const auto extents = [&](const Eigen::Vector3d& world, auto colour) {
    const Eigen::Vector2d uv = cam.intrinsics.project(cam.world_from_camera.inverse() * world);
    const int u = static_cast<int>(std::lround(uv.x()));
    const int v = static_cast<int>(std::lround(uv.y()));
    int across = 0;
    int up = 0;
    for (int x = 0; x < img.cols; ++x) across += colour(img.at<cv::Vec3b>(v, x)) ? 1 : 0;
    for (int y = 0; y < img.rows; ++y) up += colour(img.at<cv::Vec3b>(y, u)) ? 1 : 0;
    return std::pair{across, up};
  };
  // The box's front face, 12 cm high, 15 cm nearer than its centre (its side shows beside it,
  // so only its height is the front's).
  const Eigen::Vector3d front =
      player.objectWorld("crate") +
      robot->world().reportFrame().worldFromReportRotation() * Eigen::Vector3d(0, 0, -0.15);
  const double zb = zOf("crate") - 0.15;
  const auto blue = extents(front, [](const cv::Vec3b& c) { return c[2] > 100 && c[0] < 60; });
  EXPECT_NEAR(blue.second, cam.intrinsics.fy * 0.12 / zb, 2.0);
  // The cylinder: 10 cm across (the tangents from the camera), 20 cm high at its near side.
  const Eigen::Vector3d axis = cam.world_from_camera.inverse() * player.objectWorld("can");
  const double bearing = std::atan2(axis.x(), axis.z());
  const double half = std::asin(0.05 / std::hypot(axis.x(), axis.z()));  // to the tangents
  const double across = cam.intrinsics.fx * (std::tan(bearing + half) - std::tan(bearing - half));
  const auto green = extents(player.objectWorld("can"), [](const cv::Vec3b& c) {
    return c[1] > c[0] + 30 && c[1] > c[2] + 30;
  });
  EXPECT_NEAR(green.first, across, 2.0);
  EXPECT_NEAR(green.second, cam.intrinsics.fy * 0.20 / (axis.z() - 0.05), 3.0);
  EXPECT_THAT(
      [] {
        try {
          (void)Scenario::load(writeScenario(
              "cross.yaml",
              "objects:\n  x: {shape: polygon, vertices_cm: [[0, 0], [10, 10], [10, 0], [0, 10]], "
              "position_cm: [0, 0, 100]}\ntimeline:\n  - wait: 1\n"));
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr(":3: objects.x.vertices_cm: expected a simple polygon (sides 0 and 2 cross)"));
}

}  // namespace
}  // namespace avsa::sim

namespace {

TEST(ScenarioTimeline, ItsBoundIsTheLongestTheActionsCanTake) {
  // wait 2 s; the flute moved 30 cm at 10 cm/s (3 s) and back along a path of two 15 cm legs
  // at 15 cm/s (2 s); a parallel whose longest branch waits 4 s; a wait_until of timeout 5 s;
  // a turn of half a circle at most at 45 deg/s (4 s); play and key take no time: 20 s.
  const auto f = avsa::sim::test::writeScenario(
      "bound.yaml", avsa::sim::test::kObjects +
                        "timeline:\n"
                        "  - wait: 2\n"
                        "  - move: {object: flute, by_cm: [30, 0, 0], speed_cm_s: 10}\n"
                        "  - move: {object: flute, path: [{by_cm: [-15, 0, 0], speed_cm_s: 15}, "
                        "{by_cm: [-15, 0, 0], speed_cm_s: 15}]}\n"
                        "  - key: \"0\"\n"
                        "  - parallel: [[{wait: 1}], [{wait: 4}, {play: violin}]]\n"
                        "  - wait_until: {focus: violin, timeout_s: 5}\n"
                        "  - turn: {object: violin, face: robot, speed_deg_s: 45}\n"
                        "  - key: \"1\"\n");
  const auto s = avsa::sim::Scenario::load(f);
  EXPECT_NEAR(s.timelineBoundS(), 20.0, 1e-9);
  EXPECT_NEAR(s.timeline[1].latest_end_s, 5.0, 1e-9);
  EXPECT_NEAR(s.timeline[4].latest_end_s, 11.0, 1e-9);
}

}  // namespace
