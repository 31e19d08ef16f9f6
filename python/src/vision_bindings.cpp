// Vision (Sect. 4 to 6) in Python: the cell model on NumPy images, graphs, models, stereo.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <fstream>

#include "avsa/common/error.hpp"
#include "avsa/experiment/image_analysis.hpp"
#include "avsa/robot/image_file.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/object_model.hpp"

namespace avsa::python {
namespace {

vision::CellModelParameters cellParameters(const py::kwargs& kw) {
  vision::CellModelParameters p;
  ParameterSetter<vision::CellModelParameters> s{"CellModel", p, kw, {}};
  s.field("orientations", &vision::CellModelParameters::orientations);
  s.field("scales", &vision::CellModelParameters::scales);
  s.field("sigma0", &vision::CellModelParameters::sigma0);
  s.field("delta_sigma", &vision::CellModelParameters::delta_sigma);
  s.field("d", &vision::CellModelParameters::d);
  s.field("w_t", &vision::CellModelParameters::w_t);
  s.field("w_r", &vision::CellModelParameters::w_r);
  s.field("g", &vision::CellModelParameters::g);
  s.field("intensity_scale", &vision::CellModelParameters::intensity_scale);
  s.field("corner_threshold", &vision::CellModelParameters::corner_threshold);
  s.field("colour", &vision::CellModelParameters::colour);
  s.field("border_margin", &vision::CellModelParameters::border_margin);
  s.field("subpixel_radius", &vision::CellModelParameters::subpixel_radius);
  s.field("corner_separation", &vision::CellModelParameters::corner_separation);
  s.field("spectral_floor", &vision::CellModelParameters::spectral_floor);
  s.finish();
  p.validate();
  return p;
}

py::array cornersArray(const std::vector<vision::Corner>& corners) {
  py::list names;
  for (const char* n : {"x", "y", "strength", "scale"}) names.append(n);
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = py::make_tuple("<f8", "<f8", "<f8", "<f8");
  const py::dtype dt = py::dtype::from_args(spec);
  py::array out(dt, std::vector<py::ssize_t>{static_cast<py::ssize_t>(corners.size())});
  auto* p = static_cast<double*>(out.mutable_data());
  for (std::size_t i = 0; i < corners.size(); ++i) {
    p[4 * i] = corners[i].x;
    p[4 * i + 1] = corners[i].y;
    p[4 * i + 2] = corners[i].strength;
    p[4 * i + 3] = corners[i].scale;
  }
  return out;
}

}  // namespace

void defineVision(py::module_& m) {
  // --- vision ---
  py::class_<vision::CellModelResult>(m, "CellResult")
      .def_property_readonly(
          "corners", [](const vision::CellModelResult& r) { return cornersArray(r.corners); })
      .def_property_readonly("c_avg",
                             [](const vision::CellModelResult& r) { return matToArray(r.c_avg); })
      .def_property_readonly("e_avg",
                             [](const vision::CellModelResult& r) { return matToArray(r.e_avg); })
      .def_property_readonly("c_per_scale",
                             [](const vision::CellModelResult& r) {
                               py::list l;
                               for (const auto& x : r.c_per_scale) l.append(matToArray(x));
                               return l;
                             })
      .def_property_readonly("e_per_scale", [](const vision::CellModelResult& r) {
        py::list l;
        for (const auto& x : r.e_per_scale) l.append(matToArray(x));
        return l;
      });
  py::class_<vision::CellModel>(m, "CellModel")
      .def(py::init([](const py::kwargs& kw) { return vision::CellModel(cellParameters(kw)); }))
      .def(
          "process",
          [](vision::CellModel& model, const py::handle& image, bool per_scale) {
            const ImageView v = imageArgument("image", image);
            py::gil_scoped_release release;
            return model.process(v.mat, per_scale);
          },
          py::arg("image"), py::arg("per_scale") = false)
      .def_property_readonly("corner_threshold", [](const vision::CellModel& model) {
        return model.parameters().corner_threshold;
      });

  py::class_<vision::ExtractedGraph>(m, "Graph")
      .def_property_readonly("vertices",
                             [](const vision::ExtractedGraph& g) {
                               std::vector<cv::Point2d> p;
                               for (const auto& v : g.graph.vertices) p.push_back(v.position);
                               return pointsArray(p);
                             })
      .def_property_readonly("vertex_types",
                             [](const vision::ExtractedGraph& g) {
                               std::vector<int> t;
                               for (const auto& v : g.graph.vertices) t.push_back(v.type);
                               return t;
                             })
      .def_property_readonly(
          "edges",
          [](const vision::ExtractedGraph& g) {
            py::list l;
            for (const auto& c : g.contours)
              l.append(py::dict(py::arg("a") = c.a, py::arg("b") = c.b,
                                py::arg("length") = c.length, py::arg("mean_c") = c.mean_c,
                                py::arg("freeman") = c.freeman));
            return l;
          })
      .def_property_readonly("polygons", [](const vision::ExtractedGraph& g) {
        py::list l;
        for (const auto& poly : vision::cornerPolygons(g.graph)) l.append(pointsArray(poly));
        return l;
      });
  m.def(
      "extract_graph",
      [](const vision::CellModelResult& cells, const vision::CellModel& model) {
        py::gil_scoped_release release;
        return vision::extractGraph(cells, model.parameters());
      },
      py::arg("cells"), py::arg("model"));
  py::class_<vision::ObjectModel>(m, "ObjectModel")
      .def_readonly("name", &vision::ObjectModel::name)
      .def_property_readonly("vertices", [](const vision::ObjectModel& o) {
        std::vector<cv::Point2d> p;
        for (const auto& v : o.graph.vertices) p.push_back(v.position);
        return pointsArray(p);
      });
  m.def(
      "load_object_models", [](const std::string& dir) { return vision::loadObjectModels(dir); },
      py::arg("directory"));
  m.def(
      "load_object_model", [](const std::string& f) { return vision::loadObjectModel(f); },
      py::arg("path"));
  m.def(
      "recognise",
      [](const vision::ExtractedGraph& g, const std::vector<vision::ObjectModel>& models) {
        std::vector<vision::RecognisedObject> found;
        {
          py::gil_scoped_release release;
          found = vision::recogniseObjects(g.graph, models);
        }
        py::list l;
        for (const auto& r : found) {
          py::dict d;
          d["model"] = r.model;
          d["cost"] = r.match.cost;
          d["max_angle_diff_deg"] = r.match.max_angle_diff_deg;
          d["avg_angle_diff_deg"] = r.match.avg_angle_diff_deg;
          d["corners"] = pointsArray(r.corners);
          l.append(d);
        }
        return l;
      },
      py::arg("graph"), py::arg("models"));
  m.def(
      "stereo_objects",
      [](const py::handle& left, const py::handle& right, const py::handle& cameras,
         const std::vector<vision::ObjectModel>& models, bool grey) {
        const ImageView l = imageArgument("left", left);
        const ImageView r = imageArgument("right", right);
        if (l.mat.type() != CV_8UC3) badArgument("left", "an (h, w, 3) uint8 array", left);
        if (r.mat.type() != CV_8UC3) badArgument("right", "an (h, w, 3) uint8 array", right);
        std::string file = "cameras";
        nlohmann::json info;
        if (py::isinstance<py::str>(cameras) || py::hasattr(cameras, "__fspath__")) {
          file = py::str(py::module_::import("os").attr("fspath")(cameras));
          std::ifstream in(file);
          if (!in) throw Error(file + ": cannot read the camera file");
          try {
            info = nlohmann::json::parse(in);
          } catch (const nlohmann::json::exception& e) {
            throw Error(file + ": not JSON (" + e.what() + ")");
          }
        } else {
          info = fromPython(cameras);
        }
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = experiment::stereoObjects(l.mat, r.mat, file, info, models, grey);
        }
        return toPython(j);
      },
      py::arg("left"), py::arg("right"), py::arg("cameras"),
      py::arg("models") = std::vector<vision::ObjectModel>{}, py::arg("grey") = false);
  m.def(
      "read_image", [](const std::string& path) { return matToArray(robot::readRgbImage(path)); },
      py::arg("path"));
}

}  // namespace avsa::python
