#include "run_figures.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "avsa/experiment/plots.hpp"

namespace avsa::experiment {
namespace {

cv::Point2d centroid(const std::vector<cv::Point2d>& pts) {
  cv::Point2d c(0, 0);
  for (const auto& p : pts) c += p;
  return pts.empty() ? c : c * (1.0 / static_cast<double>(pts.size()));
}

cv::Point px(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

}  // namespace

cv::Mat perceptionOverlay(const cv::Mat& rgb, const vision::StereoPerception* p, Side side,
                          const attention::AttentionMap* map) {
  cv::Mat out = rgb.clone();
  if (out.empty()) return out;
  if (p == nullptr) return out;
  const bool left = side == Side::kLeft;
  drawGraphOnto(out, left ? p->left_graph : p->right_graph);
  const auto& polygons = left ? p->left_polygons : p->right_polygons;
  for (const auto& poly : polygons) {
    for (std::size_t i = 0; i < poly.size(); ++i)
      cv::line(out, px(poly[i]), px(poly[(i + 1) % poly.size()]), cv::Scalar(0, 200, 0), 1,
               cv::LINE_AA);
  }
  if (map == nullptr || !left) return out;
  for (const auto& o : map->objects) {
    if (!o.vision) continue;
    // Label the clusters of this perception that became map objects.
    for (const auto& poly : p->left_polygons) {
      const cv::Point2d d = centroid(poly) - centroid(o.vision->corners_left);
      if (poly.size() != o.vision->corners_left.size() || std::hypot(d.x, d.y) > 6.0) continue;
      const bool focus = map->focus_key && *map->focus_key == o.key;
      cv::putText(out, o.name, px(centroid(poly)) + cv::Point(-20, -40), cv::FONT_HERSHEY_SIMPLEX,
                  0.5, focus ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 120, 0), focus ? 2 : 1);
    }
  }
  return out;
}

MapScene MapScene::of(const sim::Scenario& scenario, const sim::ScenarioPlayer& player,
                      const sim::SimRobot& robot) {
  MapScene m;
  const auto& world = robot.world();
  m.report = world.reportFrame();
  for (const auto& o : scenario.objects)
    m.objects.emplace_back(o.name, m.report.fromWorld(player.objectWorld(o.name)));
  const auto cam = world.cameraPose("left");
  const Eigen::Vector3d fwd =
      robot::ReportFrame::worldFromReportRotation().transpose() * cam.linear().col(2);
  m.heading_rad = std::atan2(fwd.x(), fwd.z());
  m.half_fov_rad = std::atan(std::tan(world.cameraFovy("left") / 2) * robot.config().image_width /
                             robot.config().image_height);
  m.t = robot.now();
  return m;
}

cv::Mat mapPlot(const attention::AttentionMap& map, const MapScene& scene, int size) {
  // Top-down view of the report frame: x right, z forward (up in the plot), metres.
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(250, 250, 250));
  const double x0 = -2.0;
  const double x1 = 1.5;
  const double z0 = -0.5;
  const double scale = size / (x1 - x0);
  const auto P = [&](double x, double z) {
    return cv::Point(static_cast<int>((x - x0) * scale), static_cast<int>(size - (z - z0) * scale));
  };
  for (double g = -2.0; g <= 3.0; g += 0.5) {
    cv::line(img, P(g, z0), P(g, z0 + size / scale), cv::Scalar(230, 230, 230));
    cv::line(img, P(x0, g), P(x1, g), cv::Scalar(230, 230, 230));
  }
  const cv::Point origin = P(0, 0);
  cv::circle(img, origin, 8, cv::Scalar(80, 80, 80), cv::FILLED);
  // Camera direction and field of view now.
  for (double s : {-1.0, 1.0}) {
    const double a = scene.heading_rad + s * scene.half_fov_rad;
    cv::line(img, origin, P(3.0 * std::sin(a), 3.0 * std::cos(a)), cv::Scalar(200, 200, 200));
  }
  // Attention direction.
  const double fa = robot::degToRad(map.focus.h_deg);
  cv::line(img, origin, P(2.5 * std::sin(fa), 2.5 * std::cos(fa)), cv::Scalar(255, 0, 0), 2);
  for (const auto& [name, t] : scene.objects) {
    cv::circle(img, P(t.x(), t.z()), 7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, name, P(t.x(), t.z()) + cv::Point(9, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  for (const auto& o : map.objects) {
    if (o.audio && o.audio->playing) {  // the audio direction as a cone of +-5 degrees
      std::vector<cv::Point> cone = {origin};
      for (double s : {-5.0, 5.0}) {
        const double a = robot::degToRad(o.audio->azimuth_deg + s);
        cone.push_back(P(2.8 * std::sin(a), 2.8 * std::cos(a)));
      }
      cv::Mat layer = img.clone();
      cv::fillConvexPoly(layer, cone, cv::Scalar(255, 170, 60));
      cv::addWeighted(layer, 0.35, img, 0.65, 0.0, img);
    }
    if (o.localised_by_vision) {
      const Eigen::Vector3d c = scene.report.fromWorld(o.center_world);
      const bool focus = map.focus_key && *map.focus_key == o.key;
      cv::circle(img, P(c.x(), c.z()), 4, focus ? cv::Scalar(255, 0, 0) : cv::Scalar(0, 140, 0),
                 cv::FILLED, cv::LINE_AA);
    }
  }
  char t[64];
  std::snprintf(t, sizeof(t), "t = %.1f s  (grid 0.5 m)", scene.t);
  cv::putText(img, t, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  return img;
}

}  // namespace avsa::experiment
