#pragma once
// The pictures of a run as it goes, shared by run.mp4, the key images and the live view: what a
// camera saw with the perception over it, and the map seen from above.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "avsa/attention/map.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/sim_robot.hpp"

#include "avsa/vision/stereo_clusters.hpp"

namespace avsa::experiment {

enum class Side { kLeft, kRight };

/// A copy of one camera's image with that camera's extracted graph and corner polygons; on the
/// left image, each cluster that became a map object is labelled with its name (the focus in
/// bold red).
[[nodiscard]] cv::Mat perceptionOverlay(const cv::Mat& rgb, const vision::StereoPerception* p,
                                        Side side, const attention::AttentionMap* map);

/// What the map plot shows of the world now: the objects' true positions and the camera's view.
struct MapScene {
  std::vector<std::pair<std::string, Eigen::Vector3d>> objects;  ///< name, report frame (m)
  double heading_rad = 0.0;   ///< the left camera's optical axis (report frame, x over z)
  double half_fov_rad = 0.0;  ///< its horizontal half field of view
  double t = 0.0;             ///< simulated time
  robot::ReportFrame report;  ///< for the map's world positions
  static MapScene of(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
                     const sim::SimRobot& robot);
};

/// The map from above (report frame: x right, z forward, 0.5 m grid): the robot, its camera's
/// field of view, the focus direction, the objects' true positions (rings), the audio directions
/// of sounding map objects (cones of +-5 degrees) and the visual localisations (dots, the focus
/// red). `size` x `size` pixels, RGB.
[[nodiscard]] cv::Mat mapPlot(const attention::AttentionMap& map, const MapScene& scene, int size);

}  // namespace avsa::experiment
