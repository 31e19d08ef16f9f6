// The scene a scenario runs in: the model, or a generated copy with the objects that have shapes.
#include "avsa/sim/scene_model.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>

#include "avsa/common/error.hpp"
#include "polygon.hpp"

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
      case ObjectShape::Kind::kPolygon: {
        // A plate 1 cm thick: front (toward the robot), back and one quad per side, each with
        // vertices of its own so that every face is shaded flat. (u right, v up, n toward the
        // robot) is body (-n, -u, v).
        const auto& p = sh.vertices_cm;
        const auto n = static_cast<int>(p.size());
        std::string v;
        std::string f;
        int count = 0;
        const auto vertex = [&](const Eigen::Vector2d& q, double nn) {
          std::snprintf(b, sizeof(b), "%.6f %.6f %.6f  ", -nn, -q.x() / 100.0, q.y() / 100.0);
          v += b;
          return count++;
        };
        const auto face = [&](int i, int j, int k) {
          std::snprintf(b, sizeof(b), "%d %d %d  ", i, j, k);
          f += b;
        };
        const auto triangles = triangulate(p);
        for (const double side : {0.005, -0.005}) {
          const int base = count;
          for (const auto& q : p) (void)vertex(q, side);
          for (const auto& t : triangles) {
            if (side > 0) {
              face(base + t[0], base + t[1], base + t[2]);
            } else {
              face(base + t[0], base + t[2], base + t[1]);
            }
          }
        }
        const bool ccw = twiceSignedArea(p) > 0.0;
        for (int i = 0; i < n; ++i) {
          const auto& a = p[static_cast<std::size_t>(ccw ? i : (i + 1) % n)];
          const auto& c = p[static_cast<std::size_t>(ccw ? (i + 1) % n : i)];
          const int va = vertex(a, 0.005);
          const int vb = vertex(a, -0.005);
          const int vc = vertex(c, -0.005);
          const int vd = vertex(c, 0.005);
          face(va, vb, vc);
          face(va, vc, vd);
        }
        assets += "    <mesh name=\"avsa_shape_" + o.name + "\" vertex=\"" + v + "\" face=\"" + f +
                  "\"/>\n";
        geom = "<geom type=\"mesh\" mesh=\"avsa_shape_" + o.name + "\"";
        break;
      }
      case ObjectShape::Kind::kBox:
        std::snprintf(b, sizeof(b), "<geom type=\"box\" size=\"%.6f %.6f %.6f\"",
                      sh.depth_cm / 200.0, w / 2, h / 2);
        geom = b;
        break;
      case ObjectShape::Kind::kCylinder:
        // Upright: a cylinder's axis is its z, the world's vertical.
        std::snprintf(b, sizeof(b), "<geom type=\"cylinder\" size=\"%.6f %.6f\"", w / 2, h / 2);
        geom = b;
        break;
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
  // Absolute: a model beside a scenario run by its bare name has an empty parent path.
  fs::copy(fs::absolute(scenario.model).parent_path(), dir_, fs::copy_options::recursive);
  path_ = dir_ / ("avsa_scene_" + scenario.model.filename().string());
  std::ofstream(path_) << text.substr(0, end) << added << text.substr(end);
}

SceneModel::~SceneModel() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

}  // namespace avsa::sim
