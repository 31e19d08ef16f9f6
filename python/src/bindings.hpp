#pragma once
// What the bindings share: JSON, images, point lists and errors between C++ and Python, and the
// run options of a Python call (python/avsa/ documents them).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "avsa/experiment/run.hpp"

namespace avsa::python {

namespace py = pybind11;

/// JSON to Python objects through the json module: exact for every number nlohmann writes.
py::object toPython(const nlohmann::json& j);
nlohmann::json fromPython(const py::handle& o);
/// Throws ValueError "NAME: expected EXPECTED, got WHAT" (WHAT: the type, or an array's dtype
/// and shape).
[[noreturn]] void badArgument(const std::string& name, const std::string& expected,
                              const py::handle& got);
/// A cv::Mat as a NumPy array sharing its memory (the Mat's reference count keeps it alive).
py::array matToArray(const cv::Mat& m);
/// An (h, w, 3) or (h, w) uint8 array as an RGB or grey cv::Mat over the same memory (copied
/// to C order first when it is not).
struct ImageView {
  py::array_t<std::uint8_t, py::array::c_style> array;
  cv::Mat mat;
};
ImageView imageArgument(const std::string& name, const py::handle& obj);
/// Points as an (n, 2) float64 array.
py::array pointsArray(const std::vector<cv::Point2d>& pts);
/// The options dict of avsa.run and avsa.Env (seed, size, frame_rate, until_key, every_frame,
/// audio, vision, cancellation, video, out) as a run's options.
experiment::RunOptions runOptions(const py::dict& o);

/// Parameters from keyword arguments, by name; an unknown name or a wrong type is a ValueError.
template <typename P>
struct ParameterSetter {
  std::string owner;
  P& p;
  const py::kwargs& kw;
  std::vector<std::string> known;
  template <typename T>
  void field(const char* name, T P::*member) {
    known.emplace_back(name);
    if (!kw.contains(name)) return;
    try {
      p.*member = kw[name].template cast<T>();
    } catch (const py::cast_error&) {
      badArgument(owner + "(" + name + "=...)", std::is_same_v<T, bool> ? "a bool" : "a number",
                  kw[name]);
    }
  }
  void finish() const {
    for (const auto& [k, v] : kw) {
      const std::string key = py::str(k);
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
        throw py::value_error(owner + ": unknown parameter '" + key + "' (expected one of " + list +
                              ")");
      }
    }
  }
};

/// The bindings, one function per topic (module.cpp calls them).
void defineAudition(py::module_& m);
void defineVision(py::module_& m);
void defineScenarios(py::module_& m);
void defineEnvironment(py::module_& m);

}  // namespace avsa::python
