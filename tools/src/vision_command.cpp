// avsa vision IMAGE [--dump DIR] [--json OUT.json]
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/object_model.hpp"
#include "avsa/vision/stereo.hpp"
#include "commands.hpp"
#include "image_io.hpp"

namespace avsa::tools {
namespace {

struct VisionOptions {
  std::string image;
  std::string dump;
  std::string json;
  std::string models;
  bool grey_only = false;
};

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

void run(const VisionOptions& o) {
  cv::Mat bgr = cv::imread(o.image, cv::IMREAD_COLOR);
  if (bgr.empty())
    throw Error(o.image + ": cannot read the image (missing, or not an image OpenCV reads)");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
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
  const auto graph = vision::extractGraph(r, params);
  // The symbolic representation of Fig. 6b: edge, end vertices, their positions, length, mean C.
  std::printf("graph: %zu vertices, %zu contours\n  Vi Vj (xi, yi) (xj, yj) len score\n",
              graph.graph.vertices.size(), graph.contours.size());
  for (const auto& c : graph.contours) {
    const auto& a = graph.graph.vertices[static_cast<std::size_t>(c.a)].position;
    const auto& b = graph.graph.vertices[static_cast<std::size_t>(c.b)].position;
    std::printf("  %2d %2d (%4.0f, %4.0f) (%4.0f, %4.0f) %4.0f %7.2f\n", c.a, c.b, a.x, a.y, b.x,
                b.y, c.length, c.mean_c);
  }
  for (const auto& poly : vision::cornerPolygons(graph.graph)) {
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
    writeFileAtomically(o.json, j.dump(2) + "\n");
  }
}

}  // namespace

void addVisionCommand(CLI::App& app) {
  auto o = std::make_shared<VisionOptions>();
  CLI::App* cmd =
      app.add_subcommand("vision", "Run the cortical cell model on an image: edges, corners");
  cmd->add_option("IMAGE", o->image, "Input image (PNG, JPEG, ...)")->required();
  cmd->add_option("--dump", o->dump,
                  "Write C_avg, E_avg, per-scale maps and the corner overlay here");
  cmd->add_option("--json", o->json, "Write the corners as JSON");
  cmd->add_flag("--grey", o->grey_only, "Grey channel only (no colour opponency)");
  cmd->add_option("--models", o->models, "Directory of object model files (*.yaml) to match");
  cmd->callback([o] { run(*o); });
}

void addShapeCommand(CLI::App& app) {
  CLI::App* shape = app.add_subcommand("shape", "Object models (model graphs)");
  shape->require_subcommand(1);
  struct LearnOptions {
    std::string image;
    std::string name;
    std::string out;
  };
  auto o = std::make_shared<LearnOptions>();
  CLI::App* learn = shape->add_subcommand("learn", "Extract a model graph from a clean image");
  learn->add_option("IMAGE", o->image, "A clean image of the object")->required();
  learn->add_option("--name", o->name, "The object's name")->required();
  learn->add_option("--out", o->out, "Model file to write (default NAME.yaml)");
  learn->callback([o] {
    cv::Mat bgr = cv::imread(o->image, cv::IMREAD_COLOR);
    if (bgr.empty())
      throw Error(o->image + ": cannot read the image (missing, or not an image OpenCV reads)");
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    vision::CellModel model;
    const auto graph = vision::extractGraph(model.process(rgb), model.parameters());
    const auto m = vision::modelFromGraph(o->name, graph.graph);
    const std::string out = o->out.empty() ? o->name + ".yaml" : o->out;
    vision::saveObjectModel(m, out);
    spdlog::info("model '{}': {} vertices, {} edges, written to {}", m.name,
                 m.graph.vertices.size(), m.graph.edges.size(), out);
  });
}

}  // namespace avsa::tools
