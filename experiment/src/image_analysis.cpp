// `avsa vision` and `avsa shape learn`: the cell model, graph extraction and matching on an
// image (Sect. 4 to 6), Sect. 6.5 on a stereo pair, a model graph from a clean image.
#include "avsa/experiment/image_analysis.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avsa/attention/loop.hpp"
#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/image_analysis.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/experiment/png.hpp"
#include "avsa/robot/image_file.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/object_model.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::experiment {
namespace {

/// A float map as an 8-bit PNG: 0 black, `full` white (the paper's Fig. 3 style, inverted so
/// that strong responses are dark, as printed).
cv::Mat toGrey(const cv::Mat& map, double full) {
  cv::Mat out;
  map.convertTo(out, CV_8U, -255.0 / full, 255.0);
  cv::Mat rgb;
  cv::cvtColor(out, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

double mapMax(const cv::Mat& m) {
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(m, &lo, &hi);
  return std::max(hi, 1e-6);
}

/// Corners as white squares with black borders on the image (Fig. 6a, Fig. 12 style).
cv::Mat overlay(const cv::Mat& rgb, const std::vector<vision::Corner>& corners) {
  cv::Mat out = rgb.clone();
  for (const auto& c : corners) {
    const cv::Point p(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
    cv::rectangle(out, p - cv::Point(3, 3), p + cv::Point(3, 3), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::rectangle(out, p - cv::Point(2, 2), p + cv::Point(2, 2), cv::Scalar(255, 255, 255),
                  cv::FILLED);
  }
  return out;
}

}  // namespace

void analyseImage(const ImageAnalysisOptions& o) {
  const cv::Mat rgb = robot::readRgbImage(o.image);
  vision::CellModelParameters params;
  params.colour = !o.grey_only;
  vision::CellModel model(params);
  const auto r = model.process(rgb, !o.dump.empty());
  spdlog::info("{}: {}x{}, {} corners (T_E = {})", o.image, rgb.cols, rgb.rows, r.corners.size(),
               params.corner_threshold);
  for (const auto& c : r.corners) {
    spdlog::info("  corner ({:.2f}, {:.2f}) strength {:.1f} scale {:.2f}", c.x, c.y, c.strength,
                 c.scale);
  }
  const vision::GraphExtractionParameters graph_params;
  const auto graph = vision::extractGraph(r, params, graph_params);
  if (graph.truncated()) {
    spdlog::warn(
        "{}: graph extraction reached its work bound ({} vertices at most, {} steps per "
        "pixel): {} weakest vertices dropped{}",
        o.image, graph_params.max_vertices, graph_params.max_steps_per_pixel,
        graph.dropped_vertices, graph.steps_exhausted ? ", contour following stopped early" : "");
  }
  const auto polygons = vision::cornerPolygons(graph.graph);
  // The symbolic representation of Fig. 6b: edge, end vertices, their positions, length, mean C.
  std::printf("graph: %zu vertices, %zu contours\n  Vi Vj (xi, yi) (xj, yj) len score\n",
              graph.graph.vertices.size(), graph.contours.size());
  for (const auto& c : graph.contours) {
    const auto& a = graph.graph.vertices[static_cast<std::size_t>(c.a)].position;
    const auto& b = graph.graph.vertices[static_cast<std::size_t>(c.b)].position;
    std::printf("  %2d %2d (%4.0f, %4.0f) (%4.0f, %4.0f) %4.0f %7.2f\n", c.a, c.b, a.x, a.y, b.x,
                b.y, c.length, c.mean_c);
  }
  for (const auto& poly : polygons) {
    std::printf("polygon of %zu corners:", poly.size());
    for (const auto& p : poly) std::printf(" (%.1f, %.1f)", p.x, p.y);
    std::printf("\n");
  }
  nlohmann::json matches = nlohmann::json::array();
  if (!o.models.empty()) {
    const auto models = vision::loadObjectModels(o.models);
    for (const auto& obj : vision::recogniseObjects(graph.graph, models)) {
      std::printf(
          "match %s: cost %.2f, angle max %.1f avg %.1f deg, ratio max %.2f avg %.3f, corners",
          obj.model.c_str(), obj.match.cost, obj.match.max_angle_diff_deg,
          obj.match.avg_angle_diff_deg, obj.match.max_ratio_diff, obj.match.avg_ratio_diff);
      nlohmann::json corners = nlohmann::json::array();
      for (const auto& p : obj.corners) {
        std::printf(" (%.1f, %.1f)", p.x, p.y);
        corners.push_back(nlohmann::json::array({p.x, p.y}));
      }
      std::printf("\n");
      matches.push_back({{"model", obj.model}, {"cost", obj.match.cost}, {"corners", corners}});
    }
  }
  if (!o.dump.empty()) {
    namespace fs = std::filesystem;
    fs::create_directories(o.dump);
    const fs::path d = o.dump;
    writePngAtomically(d / "c_avg.png", toGrey(r.c_avg, mapMax(r.c_avg)));
    writePngAtomically(d / "e_avg.png", toGrey(r.e_avg, mapMax(r.e_avg)));
    writePngAtomically(d / "corners.png", overlay(rgb, r.corners));
    writePngAtomically(d / "graph.png", drawGraph(rgb, graph));
    for (std::size_t j = 0; j < r.c_grey.size(); ++j) {
      for (std::size_t i = 0; i < r.c_grey[j].size(); ++i) {
        const auto name = "c_grey_s" + std::to_string(j) + "_o" + std::to_string(i) + ".png";
        writePngAtomically(d / name, toGrey(r.c_grey[j][i], mapMax(r.c_grey[j][i])));
      }
      writePngAtomically(d / ("e_s" + std::to_string(j) + ".png"),
                         toGrey(r.e_per_scale[j], mapMax(r.e_per_scale[j])));
    }
    spdlog::info("wrote maps and the corner overlay to {}", o.dump);
  }
  if (!o.json.empty()) {
    nlohmann::json j = {{"image", o.image},
                        {"width", rgb.cols},
                        {"height", rgb.rows},
                        {"corner_threshold", params.corner_threshold},
                        {"corners", nlohmann::json::array()}};
    for (const auto& c : r.corners) {
      j["corners"].push_back(
          {{"x", c.x}, {"y", c.y}, {"strength", c.strength}, {"scale", c.scale}});
    }
    j["matches"] = matches;
    int corners_in_graph = 0;
    int edge_maxima = 0;
    for (const auto& v : graph.graph.vertices) {
      corners_in_graph += v.type == 0 ? 1 : 0;
      edge_maxima += v.type == 1 ? 1 : 0;
    }
    j["graph"] = {{"vertices", graph.graph.vertices.size()},
                  {"corners", corners_in_graph},
                  {"edge_maxima", edge_maxima},
                  {"contours", graph.contours.size()},
                  {"polygons", polygons.size()},
                  {"dropped_vertices", graph.dropped_vertices},
                  {"steps_exhausted", graph.steps_exhausted},
                  {"noise_level", graph.noise_level},
                  {"edge_threshold", graph.edge_threshold},
                  {"stop_threshold", graph.stop_threshold}};
    writeFileAtomically(o.json, j.dump(2) + "\n");
  }
}

namespace {

cv::Mat readRgb(const std::string& path) {
  return robot::readRgbImage(path);
}

/// A camera of an `avsa render --info` file.
robot::CameraImage cameraFromInfo(const std::string& file, const nlohmann::json& info,
                                  const std::string& name, const cv::Mat& rgb,
                                  Eigen::Vector3d* report_origin) {
  const auto cams = info.find("cameras");
  if (cams == info.end() || !cams->is_array())
    throw Error(file + ": cameras: expected a list (the --info file of avsa render --stereo)");
  for (const auto& c : *cams) {
    if (c.value("camera", "") != name) continue;
    try {
      robot::CameraImage img;
      img.camera = name;
      img.rgb = rgb;
      img.intrinsics = {c.at("width").get<int>(), c.at("height").get<int>(),
                        c.at("fx").get<double>(), c.at("fy").get<double>(),
                        c.at("cx").get<double>(), c.at("cy").get<double>()};
      if (img.intrinsics.width != rgb.cols || img.intrinsics.height != rgb.rows)
        throw Error(file + ": cameras." + name + ": " + std::to_string(img.intrinsics.width) + "x" +
                    std::to_string(img.intrinsics.height) + ", but the image is " +
                    std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows));
      const auto& p = c.at("position_world_m");
      const auto& q = c.at("orientation_world_wxyz");
      const Eigen::Vector3d pw(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
      img.world_from_camera = Eigen::Isometry3d::Identity();
      img.world_from_camera.linear() =
          Eigen::Quaterniond(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                             q.at(3).get<double>())
              .normalized()
              .toRotationMatrix();
      img.world_from_camera.translation() = pw;
      const auto& pr = c.at("position_report_cm");
      const Eigen::Vector3d p_report(pr.at(0).get<double>() / 100, pr.at(1).get<double>() / 100,
                                     pr.at(2).get<double>() / 100);
      *report_origin = pw - robot::ReportFrame::worldFromReportRotation() * p_report;
      return img;
    } catch (const nlohmann::json::exception& e) {
      throw Error(file + ": cameras." + name +
                  ": expected width, height, fx, fy, cx, cy, "
                  "position_world_m, orientation_world_wxyz and position_report_cm (" +
                  e.what() + ")");
    }
  }
  throw Error(file + ": cameras: no camera named '" + name + "'");
}

}  // namespace

nlohmann::json stereoObjects(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                             const std::string& cameras_file, const nlohmann::json& info,
                             const std::vector<vision::ObjectModel>& models, bool grey,
                             StereoAnalysis* analysis) {
  robot::StereoFrame f;
  f.t = info.is_object() ? info.value("time_s", 0.0) : 0.0;
  Eigen::Vector3d origin;
  f.left = cameraFromInfo(cameras_file, info, "left", left_rgb, &origin);
  f.right = cameraFromInfo(cameras_file, info, "right", right_rgb, &origin);
  const robot::ReportFrame rf(origin);
  vision::CellModelParameters params;
  params.colour = !grey;
  vision::StereoClusterPerception perception(params);
  auto p = perception.perceive(f, rf);
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t i = 0; i < p.stereo.size(); ++i) {
    const auto& s = p.stereo[i];
    std::vector<std::pair<int, int>> ring;
    for (std::size_t k = 0; k < s.left.size(); ++k)
      ring.emplace_back(static_cast<int>(k), static_cast<int>((k + 1) % s.left.size()));
    std::string name = "?";
    for (const auto& r : vision::recogniseObjects(
             vision::AttributedGraph::fromPolygonEdges(s.left, ring), models)) {
      if (r.corners.size() == s.left.size()) name = r.model;
    }
    const auto& v = p.observations[i];
    nlohmann::json j = {{"model", name},
                        {"corners_left", nlohmann::json::array()},
                        {"corners_right", nlohmann::json::array()},
                        {"has_depth", s.has_depth},
                        {"h_deg", v.direction.h_deg},
                        {"v_deg", v.direction.v_deg}};
    for (const auto& c : s.left) j["corners_left"].push_back({c.x, c.y});
    for (const auto& c : s.right) j["corners_right"].push_back({c.x, c.y});
    if (s.has_depth) {
      const Eigen::Vector3d rc = rf.fromWorldCm(s.centre_world);
      j["disparity_px"] = s.mean_disparity;
      j["centre_camera_m"] = {s.centre_camera.x(), s.centre_camera.y(), s.centre_camera.z()};
      j["centre_world_m"] = {s.centre_world.x(), s.centre_world.y(), s.centre_world.z()};
      j["centre_report_cm"] = {rc.x(), rc.y(), rc.z()};
    }
    objects.push_back(j);
  }
  if (analysis != nullptr) {
    analysis->frame = std::move(f);
    analysis->perception = std::move(p);
  }
  return nlohmann::json({{"objects", objects}});
}

void analyseStereoPair(const ImageAnalysisOptions& o) {
  if (o.cameras.empty())
    throw Error(
        "--stereo needs the cameras' intrinsics and poses: --cameras FILE.json (as "
        "avsa render --stereo --info FILE.json writes it)");
  std::ifstream in(o.cameras);
  if (!in) throw Error(o.cameras + ": cannot read the camera file");
  nlohmann::json info;
  try {
    info = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(o.cameras + ": not JSON (" + e.what() + ")");
  }
  const auto models =
      o.models.empty() ? std::vector<vision::ObjectModel>{} : vision::loadObjectModels(o.models);
  StereoAnalysis a;
  const auto result = stereoObjects(readRgb(o.stereo[0]), readRgb(o.stereo[1]), o.cameras, info,
                                    models, o.grey_only, &a);
  const auto& p = a.perception;
  std::printf("%zu clusters in the left image, %zu in the right\n", p.left_polygons.size(),
              p.right_polygons.size());
  std::size_t i = 0;
  for (const auto& j : result["objects"]) {
    std::printf("cluster %zu (%s): %zu corners, H %.1f V %.1f deg", i++,
                j["model"].get<std::string>().c_str(), j["corners_left"].size(),
                j["h_deg"].get<double>(), j["v_deg"].get<double>());
    if (j["has_depth"].get<bool>()) {
      const auto& rc = j["centre_report_cm"];
      std::printf(", disparity %.2f px, depth %.3f m, centre (%.1f, %.1f, %.1f) cm (report)\n",
                  j["disparity_px"].get<double>(), j["centre_camera_m"][2].get<double>(),
                  rc[0].get<double>(), rc[1].get<double>(), rc[2].get<double>());
    } else {
      std::printf(", seen by the left camera only: no depth\n");
    }
  }
  if (!o.dump.empty()) {
    std::filesystem::create_directories(o.dump);
    writePngAtomically(std::filesystem::path(o.dump) / "graph_left.png",
                       drawGraph(a.frame.left.rgb, p.left_graph));
    writePngAtomically(std::filesystem::path(o.dump) / "graph_right.png",
                       drawGraph(a.frame.right.rgb, p.right_graph));
  }
  if (!o.json.empty()) writeFileAtomically(o.json, result.dump(2) + "\n");
}

void learnShape(const std::string& image, const std::string& name, const std::string& out_file) {
  if (name.empty() || name.find_first_of("/\\") != std::string::npos || name[0] == '.')
    throw Error("--name '" + name +
                "': expected a non-empty object name (no '/', not starting with '.')");
  const cv::Mat rgb = robot::readRgbImage(image);
  vision::CellModel model;
  const auto graph = vision::extractGraph(model.process(rgb), model.parameters());
  const auto m = vision::modelFromGraph(name, graph.graph);
  const std::string out = out_file.empty() ? name + ".yaml" : out_file;
  vision::saveObjectModel(m, out);
  spdlog::info("model '{}': {} vertices, {} edges, written to {}", m.name, m.graph.vertices.size(),
               m.graph.edges.size(), out);
}

}  // namespace avsa::experiment
