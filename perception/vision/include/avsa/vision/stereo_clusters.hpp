#pragma once
// Stereo clustering (Sect. 6.5): both images through the cell model and graph extraction, their
// closed corner polygons (the visual clusters), paired by stereo graph matching and
// triangulated, with the clusters that are no objects (cut off by the border, flat on the
// floor, cast shadows) left out.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "avsa/robot/frames.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::vision {

/// A visual cluster (an object candidate) at a vision event: its corners in both images, its
/// centre from stereo with its covariance, its direction and its image crop.
struct VisualCluster {
  robot::Timestamp t = 0.0;
  std::vector<cv::Point2d> corners_left;        ///< image corners, pixels (x right, y down)
  std::vector<cv::Point2d> corners_right;       ///< empty when the right camera does not see it
  std::optional<Eigen::Vector3d> center_world;  ///< from stereo; empty without depth
  /// Covariance of center_world (m^2, StereoNoise); empty: the consumer's isotropic default
  /// (attention::AttentionParameters::default_sigma_m).
  std::optional<Eigen::Matrix3d> center_covariance;
  robot::AttentionAngles direction;  ///< report-frame azimuth / elevation of its centre (deg)
  cv::Mat crop;                      ///< the cluster's image crop, shown to a teacher
};

/// What vision makes of one stereo frame: both images' graphs, their closed corner polygons
/// (the visual clusters), the clusters paired by stereo graph matching, and one observation
/// per left cluster.
struct StereoPerception {
  robot::Timestamp t = 0.0;  ///< the frame's time
  ExtractedGraph left_graph;
  ExtractedGraph right_graph;
  std::vector<std::vector<cv::Point2d>> left_polygons;
  std::vector<std::vector<cv::Point2d>> right_polygons;
  std::vector<StereoObject> stereo;  ///< one per left polygon
  std::vector<VisualCluster> observations;
  /// Stereo clusters lying flat on the floor (a shadow, a rug's pattern, a mark): no objects,
  /// left out of observations.
  int on_floor = 0;
  /// Clusters that are their surround darkened alike in every colour channel (cast shadows on
  /// a wall or anywhere else): no objects, left out of observations.
  int cast_shadows = 0;
};

/// A cast shadow is the surface around it with one light blocked: the same colour, darker by
/// one factor in every channel, the other lights and the ambient still there. A cluster whose
/// mean colour inside (2 px in from its sides) is its surround's (3 to 8 px outside) times a
/// factor between min_ratio and max_ratio, in every channel within chroma_tolerance of the
/// others, is taken for one. docs/vision.md, "Cast shadows anywhere", derives the bounds and
/// says what they cost: a neutral object of 50 to 95 % of its background's brightness would be
/// taken for a shadow too.
struct CastShadowTest {
  double min_ratio = 0.5;  ///< 0 turns the test off
  double max_ratio = 0.95;
  double chroma_tolerance = 0.04;  ///< (largest / smallest channel ratio) - 1
  double min_surround = 40.0;      ///< grey levels: darker surrounds give no reliable ratio
};

/// Vision of the loop (Sect. 4 to 6): the cell model on both images, graph extraction, corner
/// polygons, stereo pairing (polygons of the same corner count, by graph matching on the rows of
/// the canonical rig) and triangulation; directions in the report frame. Clusters with a
/// corner within 2 sigma_max of the image border are cut off by it and are dropped, and so are
/// clusters lying flat on the floor (world z = 0, where the robot's base stands): mean corner
/// height within floor_band_m, every corner within twice that, the polygon's plane within 60
/// degrees of horizontal; and cast shadows (CastShadowTest).
class StereoClusterPerception {
 public:
  /// A cluster's mean corner height within this of the floor plane (m): on the floor. 5 cm is
  /// twice the height error of a floor point seen from the head at 3.5 m with 2.5 % of depth
  /// error.
  static constexpr double kFloorBandM = 0.05;

  explicit StereoClusterPerception(CellModelParameters cells = {},
                                   GraphExtractionParameters graph = {},
                                   double floor_band_m = kFloorBandM, CastShadowTest shadows = {});
  StereoPerception perceive(const robot::StereoFrame& frame, const robot::ReportFrame& report);

 private:
  // One front end and graph extractor per camera, so that the two images are processed side
  // by side (each keeps its maps between frames).
  CellModel left_cells_;
  CellModel right_cells_;
  GraphExtractor left_graph_;
  GraphExtractor right_graph_;
  double border_px_;     ///< clusters with a corner this close to the border are cut off: dropped
  double floor_band_m_;  ///< 0: no floor test
  CastShadowTest shadows_;
};

}  // namespace avsa::vision
