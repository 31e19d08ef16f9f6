#pragma once
// Recognition of model graphs in an image graph, stereo by graph matching in the canonical rig
// (Sect. 6.5), and motion from positions over time (Sect. 3.3).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "avsa/robot/types.hpp"
#include "avsa/vision/graph_matching.hpp"

namespace avsa::vision {

struct ObjectModel {
  std::string name;
  AttributedGraph graph;
  MatchTolerances tolerances;
};

/// A copy of a model in one image.
struct RecognisedObject {
  std::string model;
  GraphMatch match;
  std::vector<cv::Point2d> corners;  ///< image positions of the model's vertices, in model order
};

/// Every copy of every model in the image graph (Sect. 6.4).
std::vector<RecognisedObject> recogniseObjects(const AttributedGraph& image,
                                               const std::vector<ObjectModel>& models);

struct StereoObject {
  std::string model;
  std::vector<cv::Point2d> left;   ///< corners in the left image
  std::vector<cv::Point2d> right;  ///< corresponding corners in the right image (empty: not seen)
  bool has_depth = false;
  std::vector<Eigen::Vector3d>
      corners_camera;  ///< left optical frame (x right, y down, z depth), m
  Eigen::Vector3d centre_camera = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> corners_world;
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
  double mean_disparity = 0.0;  ///< px
  /// Covariance of centre_world (m^2), first order from the corners' pixel noise, plus the
  /// model floor and the head-pose uncertainty across the viewing ray (StereoNoise).
  Eigen::Matrix3d centre_covariance_world = Eigen::Matrix3d::Zero();
};

/// What limits a stereo localisation: the corners' pixel noise (each image coordinate,
/// independent), a floor for what the pinhole model leaves out, and the uncertainty of the
/// camera's pose (kinematics, servo settling), which moves the whole object across the ray.
struct StereoNoise {
  double corner_sigma_px = 0.5;  ///< corner position per coordinate (quantisation, detector)
  double floor_sigma_m = 0.005;  ///< isotropic model error
  double pose_sigma_deg = 0.25;  ///< direction of the optical axis
};

/// The centre's covariance in the left optical frame (x right, y down, z depth) for corners
/// `left` with disparities `disparity` (px): Z = f B / d, X = (u - cx) Z / f, Y = (v - cy) Z / f
/// propagated to first order per corner (u_l, u_r, v independent; v is the mean of two rows),
/// averaged over the corners, plus the floor and the pose term (sigma_pose Z)^2 (I - r r^T)
/// across the unit ray r.
Eigen::Matrix3d stereoCentreCovariance(const std::vector<cv::Point2d>& left,
                                       const std::vector<double>& disparity,
                                       const robot::CameraIntrinsics& k, double baseline_m,
                                       const StereoNoise& noise = {});

/// Second stage of Sect. 6.5: the objects recognised in the left image are matched with those
/// of the same model in the right one by graph matching (the left object as model graph, the
/// right object as image graph; of its mappings the one that keeps corresponding corners on the
/// same row); depth from the disparity in the canonical rig: Z = f B / d.
std::vector<StereoObject> matchStereo(const std::vector<RecognisedObject>& left,
                                      const std::vector<RecognisedObject>& right,
                                      const robot::CameraImage& left_camera,
                                      const robot::CameraImage& right_camera,
                                      const StereoNoise& noise = {});

/// Speed (m/s) and direction (unit vector) of an object from its positions at successive
/// timestamps, by a least-squares line through them.
struct Motion {
  double speed = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};
std::optional<Motion> estimateMotion(const std::vector<std::pair<double, Eigen::Vector3d>>& track);

}  // namespace avsa::vision
