// The scene a scenario runs in: the model, or a generated copy with the objects that have shapes.
#include "avsa/sim/scene_model.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>

#include "avsa/common/error.hpp"

namespace avsa::sim {

namespace fs = std::filesystem;

std::string SceneModel::generatedBodies(const Scenario& scenario) {
  std::string assets;
  std::string bodies;
  char b[512];
  for (const auto& o : scenario.objects) {
    if (!o.shape) continue;
    const auto& sh = *o.shape;
    const double w = sh.width_cm / 100.0;
    const double h = sh.height_cm / 100.0;
    std::snprintf(b, sizeof(b), "rgba=\"%.4f %.4f %.4f 1\"", sh.rgb.x(), sh.rgb.y(), sh.rgb.z());
    const std::string rgba = b;
    std::string geom;
    switch (sh.kind) {
      case ObjectShape::Kind::kRectangle:
        std::snprintf(b, sizeof(b), "<geom type=\"box\" size=\"0.005 %.6f %.6f\"", w / 2, h / 2);
        geom = b;
        break;
      case ObjectShape::Kind::kTriangle: {
        // Equilateral, apex up, centroid at the body's origin, in the plate's y-z plane.
        const double top = w / std::sqrt(3.0);
        const double bottom = -w / (2.0 * std::sqrt(3.0));
        std::string v;
        for (const double x : {-0.005, 0.005}) {
          std::snprintf(b, sizeof(b), "%.6f 0 %.6f  %.6f %.6f %.6f  %.6f %.6f %.6f  ", x, top, x,
                        -w / 2, bottom, x, w / 2, bottom);
          v += b;
        }
        assets += "    <mesh name=\"avsa_shape_" + o.name + "\" vertex=\"" + v + "\"/>\n";
        geom = "<geom type=\"mesh\" mesh=\"avsa_shape_" + o.name + "\"";
        break;
      }
      case ObjectShape::Kind::kDisc:
        // A cylinder's axis is its z: turned onto world x, the disc faces the robot.
        std::snprintf(
            b, sizeof(b),
            "<geom type=\"cylinder\" size=\"%.6f 0.005\" quat=\"0.70710678 0 0.70710678 0\"",
            w / 2);
        geom = b;
        break;
    }
    bodies += "    <body name=\"" + o.body + "\" mocap=\"true\">\n      " + geom + " " + rgba +
              " contype=\"0\" conaffinity=\"0\"/>\n    </body>\n";
  }
  if (bodies.empty()) return "";
  std::string out = "  <!-- added by the scenario " + scenario.file.filename().string() + " -->\n";
  if (!assets.empty()) out += "  <asset>\n" + assets + "  </asset>\n";
  return out + "  <worldbody>\n" + bodies + "  </worldbody>\n";
}

SceneModel::SceneModel(const Scenario& scenario) : path_(scenario.model) {
  const std::string added = generatedBodies(scenario);
  if (added.empty()) return;
  std::ifstream in(scenario.model);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto end = text.rfind("</mujoco>");
  if (!in || end == std::string::npos)
    throw Error(scenario.model.string() +
                ": not an MJCF file (no </mujoco>) to add the objects to");
  static std::atomic<int> counter{0};
  dir_ = fs::temp_directory_path() /
         ("avsa_scene_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(dir_);
  fs::copy(scenario.model.parent_path(), dir_, fs::copy_options::recursive);
  path_ = dir_ / ("avsa_scene_" + scenario.model.filename().string());
  std::ofstream(path_) << text.substr(0, end) << added << text.substr(end);
}

SceneModel::~SceneModel() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

}  // namespace avsa::sim
