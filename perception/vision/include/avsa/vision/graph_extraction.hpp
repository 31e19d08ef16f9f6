#pragma once
// Graph extraction (Sect. 5, Figs. 4 and 5): corners and local edge maxima are marked, contours
// are followed between them on C_avg^all, corners are connected to contours passing within
// d sigma_avg, and the result becomes an attributed graph.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_matching.hpp"

namespace avsa::vision {

struct GraphExtractionParameters {
  double edge_threshold = 10.0;  ///< T_C: local edge maxima of C_avg^all above this (Sect. 5.1)
  double stop_threshold = 1.0;   ///< T: contour following stops below this (Fig. 5)
  int min_free_length = 15;      ///< L: a free-ending contour is kept only if longer (px)
  int capture_radius = 1;        ///< a contour reaching within this of a vertex ends there (px)
  /// Corners connect to contours closer than this many sigma_avg (the paper's d sigma_avg with
  /// d = 1: the end-stopped cells' d = 0.6 is tuned for corner responses, not for this reach).
  double connect_sigmas = 1.0;
  /// Work bound per frame (docs/vision.md, "Graph extraction"): at most this many vertices
  /// (corners and edge maxima; the strongest are kept, corners first) ...
  int max_vertices = 4000;
  /// ... and at most this many contour-following steps per image pixel. Every stage after
  /// following is linear in the contour pixels, so these two bound the time of a frame.
  int max_steps_per_pixel = 16;
  /// Thresholds that follow the image's own noise (as Canny's automatic ones do): T_C at least
  /// noise_edge_factor and T at least noise_stop_factor times the noise level, the median of
  /// C_avg^all (on a 4-pixel grid). Sensor noise of standard deviation s gives C_avg^all a
  /// median of 1.02 s and a maximum below 2 medians over a 320 x 240 image (docs/vision.md,
  /// "Noise"); a plain render's median is 0, so its thresholds stay the paper's. 0 turns
  /// either off.
  double noise_edge_factor = 2.0;
  double noise_stop_factor = 1.5;
};

struct Contour {
  std::vector<cv::Point> pixels;  ///< from the first vertex to the second, 8-connected
  std::string freeman;            ///< Freeman chain code (0 = +x, counter-clockwise, y down)
  int a = -1;
  int b = -1;
  double length = 0.0;  ///< pixels (diagonal steps count sqrt 2)
  double mean_c = 0.0;  ///< mean C_avg^all along the contour
};

struct ExtractedGraph {
  AttributedGraph graph;  ///< edge i is contours[i]
  std::vector<Contour> contours;
  int dropped_vertices = 0;      ///< corners and edge maxima beyond max_vertices (weakest first)
  bool steps_exhausted = false;  ///< contour following stopped at max_steps_per_pixel
  double noise_level = 0.0;      ///< the median of C_avg^all on a 4-pixel grid
  double edge_threshold = 0.0;   ///< T_C as applied: the parameter's, or raised by the noise
  double stop_threshold = 0.0;   ///< T as applied
  /// Whether the frame hit a work bound (the graph then lacks its weakest parts).
  [[nodiscard]] bool truncated() const { return dropped_vertices > 0 || steps_exhausted; }
};

/// Graph extraction that keeps its per-pixel maps between frames of one size (a new size
/// allocates them again): the loop's way, one per camera stream. Not thread-safe.
class GraphExtractor {
 public:
  explicit GraphExtractor(GraphExtractionParameters params = {});
  ~GraphExtractor();
  GraphExtractor(GraphExtractor&&) noexcept;
  GraphExtractor& operator=(GraphExtractor&&) noexcept;

  /// The graph of one image from the cell model's maps and corners.
  ExtractedGraph extract(const CellModelResult& cells, const CellModelParameters& cell_params);
  [[nodiscard]] const GraphExtractionParameters& parameters() const { return params_; }

  struct Workspace;  ///< the maps (graph_extraction.cpp)

 private:
  GraphExtractionParameters params_;
  std::unique_ptr<Workspace> ws_;
};

/// Extracts the graph of one image from the cell model's maps and corners (a GraphExtractor
/// for this one image).
ExtractedGraph extractGraph(const CellModelResult& cells, const CellModelParameters& cell_params,
                            const GraphExtractionParameters& params = {});

/// The closed corner polygons of a graph (the visual clusters that attention evaluates): two
/// corners are adjacent when a chain of contours joins them through vertices that are not
/// corners (edge maxima and connection points, which split one side into pieces); of that
/// corner graph the parts where every corner has at least two neighbours (its 2-core), one
/// polygon per connected part of three or more corners. Corners are in order along the cycle
/// (or around their centroid where the part is not a simple cycle).
std::vector<std::vector<cv::Point2d>> cornerPolygons(const AttributedGraph& graph);

}  // namespace avsa::vision
