#include "avsa/vision/stereo_clusters.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <thread>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace avsa::vision {
namespace {

cv::Rect cropBox(const std::vector<cv::Point2d>& pts, const cv::Size& size) {
  double x0 = 1e300;
  double y0 = 1e300;
  double x1 = -1e300;
  double y1 = -1e300;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const double m = 0.25 * std::max(x1 - x0, y1 - y0) + 4.0;  // some background around it
  const cv::Rect r(
      cv::Point(static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(y0 - m))),
      cv::Point(static_cast<int>(std::ceil(x1 + m)), static_cast<int>(std::ceil(y1 + m))));
  return r & cv::Rect(cv::Point(0, 0), size);
}

/// Whether a triangulated polygon lies flat on the floor (world z = 0): its mean height within
/// `band`, every corner within twice that (a shadow's soft edges give its corners more depth
/// noise than an object's), and its least-squares plane (the covariance's least direction, which
/// needs no corner order) within 60 degrees of horizontal, so that a small object standing on
/// the floor, whose corners are all low, stays.
bool onFloor(const std::vector<Eigen::Vector3d>& corners, double band) {
  if (corners.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : corners) {
    if (std::abs(c.z()) > 2.0 * band) return false;
    mean += c;
  }
  mean /= static_cast<double>(corners.size());
  if (std::abs(mean.z()) > band) return false;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& c : corners) cov += (c - mean) * (c - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  return std::abs(eig.eigenvectors().col(0).z()) >= 0.5;  // eigenvalues ascending
}

/// Whether the polygon is its surround darkened alike in every channel (CastShadowTest).
bool castShadow(const cv::Mat& rgb, const std::vector<cv::Point2d>& poly, const CastShadowTest& t) {
  if (!(t.min_ratio > 0.0) || poly.size() < 3 || rgb.type() != CV_8UC3) return false;
  constexpr int kOut = 8;  // the surround's outer edge (px outside the sides)
  const cv::Rect box = cropBox(poly, rgb.size()) & cv::Rect(0, 0, rgb.cols, rgb.rows);
  const cv::Rect roi = cv::Rect(box.x - kOut - 1, box.y - kOut - 1, box.width + 2 * kOut + 2,
                                box.height + 2 * kOut + 2) &
                       cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (roi.empty()) return false;
  constexpr int kShift = 4;  // sub-pixel corners, 1/16 px
  std::vector<cv::Point> pts;
  for (const auto& p : poly) {
    pts.emplace_back(static_cast<int>(std::lround((p.x - roi.x) * (1 << kShift))),
                     static_cast<int>(std::lround((p.y - roi.y) * (1 << kShift))));
  }
  cv::Mat shape = cv::Mat::zeros(roi.size(), CV_8U);
  cv::fillPoly(shape, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_8,
               kShift);
  const auto disc = [](int r) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  };
  cv::Mat inside, near, far;
  cv::erode(shape, inside, disc(2));
  cv::dilate(shape, near, disc(3));
  cv::dilate(shape, far, disc(kOut));
  const cv::Mat ring = far & ~near;
  if (cv::countNonZero(inside) < 9 || cv::countNonZero(ring) < 9) return false;
  const cv::Mat patch = rgb(roi);
  const cv::Scalar in = cv::mean(patch, inside);
  const cv::Scalar out = cv::mean(patch, ring);
  double lo = 1e9;
  double hi = 0.0;
  for (int c = 0; c < 3; ++c) {
    if (out[c] < t.min_surround) return false;
    const double r = in[c] / out[c];
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return lo >= t.min_ratio && hi <= t.max_ratio && hi <= lo * (1.0 + t.chroma_tolerance);
}

/// Worker threads of each camera's front end: half the machine, as the two images run side by
/// side.
int imageThreads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
}

}  // namespace

StereoClusterPerception::StereoClusterPerception(CellModelParameters cells,
                                                 GraphExtractionParameters graph,
                                                 double floor_band_m, CastShadowTest shadows)
    : left_cells_(cells, imageThreads()),
      right_cells_(cells, imageThreads()),
      left_graph_(graph),
      right_graph_(graph),
      border_px_(2.0 * cells.sigma(cells.scales - 1)),
      floor_band_m_(floor_band_m),
      shadows_(shadows) {}

StereoPerception StereoClusterPerception::perceive(const robot::StereoFrame& f,
                                                   const robot::ReportFrame& report) {
  StereoPerception out;
  out.t = f.t;
  const auto& cp = left_cells_.parameters();
  // The right image on a thread of its own while this one does the left (the results do not
  // depend on the order); the future's destructor waits for it if the left one throws.
  auto right = std::async(std::launch::async, [&] {
    return right_graph_.extract(right_cells_.process(f.right.rgb), cp);
  });
  out.left_graph = left_graph_.extract(left_cells_.process(f.left.rgb), cp);
  out.right_graph = right.get();
  // A cluster cut by the image border has false corners there: only whole ones count.
  const auto whole = [&](const cv::Mat& img, std::vector<std::vector<cv::Point2d>> polys) {
    const double m = border_px_;
    std::erase_if(polys, [&](const std::vector<cv::Point2d>& poly) {
      return std::any_of(poly.begin(), poly.end(), [&](const cv::Point2d& p) {
        return p.x < m || p.y < m || p.x > img.cols - 1 - m || p.y > img.rows - 1 - m;
      });
    });
    return polys;
  };
  out.left_polygons = whole(f.left.rgb, cornerPolygons(out.left_graph.graph));
  out.right_polygons = whole(f.right.rgb, cornerPolygons(out.right_graph.graph));
  // Stereo pairs clusters of one corner count ("model" polygon<n>) by graph matching.
  const auto asObjects = [](const std::vector<std::vector<cv::Point2d>>& polys) {
    std::vector<RecognisedObject> objs;
    for (const auto& p : polys) {
      RecognisedObject o;
      o.model = "polygon" + std::to_string(p.size());
      o.corners = p;
      objs.push_back(o);
    }
    return objs;
  };
  out.stereo =
      matchStereo(asObjects(out.left_polygons), asObjects(out.right_polygons), f.left, f.right);
  const Eigen::Matrix3d report_from_world =
      robot::ReportFrame::worldFromReportRotation().transpose();
  for (const auto& s : out.stereo) {
    if (floor_band_m_ > 0.0 && s.has_depth && onFloor(s.corners_world, floor_band_m_)) {
      ++out.on_floor;  // a shadow or a pattern on the floor, not an object standing there
      continue;
    }
    if (castShadow(f.left.rgb, s.left, shadows_)) {
      ++out.cast_shadows;
      continue;
    }
    VisualCluster o;
    o.t = f.t;
    o.corners_left = s.left;
    o.corners_right = s.right;
    if (s.has_depth) {
      o.center_world = s.centre_world;
      o.center_covariance = s.centre_covariance_world;
      o.direction = robot::attentionAngles(report.fromWorld(s.centre_world));
    } else {  // the direction of the ray through the cluster's centroid
      cv::Point2d c(0, 0);
      for (const auto& p : s.left) c += p;
      c *= 1.0 / static_cast<double>(s.left.size());
      const Eigen::Vector3d ray =
          f.left.world_from_camera.linear() * f.left.intrinsics.backproject({c.x, c.y});
      o.direction = robot::attentionAngles(report_from_world * ray);
    }
    o.crop = f.left.rgb(cropBox(s.left, f.left.rgb.size())).clone();
    out.observations.push_back(std::move(o));
  }
  return out;
}

}  // namespace avsa::vision
