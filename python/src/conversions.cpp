#include "bindings.hpp"

#include "avsa/common/error.hpp"
#include "avsa/common/seed.hpp"

namespace avsa::python {

/// JSON to Python objects through the json module: exact for every number nlohmann writes.
py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json fromPython(const py::handle& o) {
  const std::string s = py::str(py::module_::import("json").attr("dumps")(o));
  return nlohmann::json::parse(s);
}

[[noreturn]] void badArgument(const std::string& name, const std::string& expected,
                              const py::handle& got) {
  std::string what = py::str(py::type::of(got).attr("__name__"));
  if (py::isinstance<py::array>(got)) {
    const auto a = py::reinterpret_borrow<py::array>(got);
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    what = std::string(py::str(a.dtype())) + " array of shape " + shape;
  }
  throw py::value_error(name + ": expected " + expected + ", got " + what);
}

/// A cv::Mat as a NumPy array sharing its memory (the Mat's reference count keeps it alive).
py::array matToArray(const cv::Mat& m) {
  auto* keep = new cv::Mat(m);  // owned by the capsule
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape = {m.rows, m.cols};
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(m.step[0]),
                                      static_cast<py::ssize_t>(m.elemSize())};
  if (m.channels() > 1) {
    shape.push_back(m.channels());
    strides.push_back(static_cast<py::ssize_t>(m.elemSize1()));
  }
  switch (m.depth()) {
    case CV_8U:
      return py::array(py::dtype::of<std::uint8_t>(), shape, strides, keep->data, owner);
    case CV_32F:
      return py::array(py::dtype::of<float>(), shape, strides, keep->data, owner);
    default:
      throw std::logic_error("matToArray: unexpected depth");
  }
}

/// An (h, w, 3) or (h, w) uint8 array as an RGB or grey cv::Mat over the same memory (copied
/// to C order first when it is not).
ImageView imageArgument(const std::string& name, const py::handle& obj) {
  if (!py::isinstance<py::array>(obj)) badArgument(name, "an (h, w, 3) or (h, w) uint8 array", obj);
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<std::uint8_t>()) || (a.ndim() != 2 && a.ndim() != 3) ||
      (a.ndim() == 3 && a.shape(2) != 3))
    badArgument(name, "an (h, w, 3) or (h, w) uint8 array", obj);
  ImageView v{py::array_t<std::uint8_t, py::array::c_style>::ensure(a), {}};
  const int type = a.ndim() == 3 ? CV_8UC3 : CV_8UC1;
  // Read only: a read-only array (a view of a file, a frozen observation) is accepted as it is;
  // nothing writes through this header.
  v.mat = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type,
                  const_cast<std::uint8_t*>(v.array.data()));
  return v;
}

py::array pointsArray(const std::vector<cv::Point2d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), static_cast<py::ssize_t>(2)});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    r(static_cast<py::ssize_t>(i), 0) = pts[i].x;
    r(static_cast<py::ssize_t>(i), 1) = pts[i].y;
  }
  return a;
}

experiment::RunOptions runOptions(const py::dict& o) {
  experiment::RunOptions r;
  if (o.contains("seed") && !o["seed"].is_none()) {
    const auto seed = o["seed"].cast<long long>();
    if (seed < 0 || static_cast<std::uint64_t>(seed) > kMaxSeed)
      throw Error("seed: expected a whole number from 0 to 2^53");
    r.seed = static_cast<std::uint64_t>(seed);
  }
  if (o.contains("size") && !o["size"].is_none()) {
    const auto wh = o["size"].cast<std::pair<int, int>>();
    r.size = std::to_string(wh.first) + "x" + std::to_string(wh.second);
  }
  if (o.contains("frame_rate") && !o["frame_rate"].is_none()) {
    r.frame_rate = o["frame_rate"].cast<double>();
    if (!(r.frame_rate >= 0.5 && r.frame_rate <= 60.0))
      throw Error("frame_rate: expected 0.5 to 60 Hz");
  }
  if (o.contains("until_key") && !o["until_key"].is_none())
    r.until_key = o["until_key"].cast<std::string>();
  r.every_frame = o.contains("every_frame") && o["every_frame"].cast<bool>();
  r.no_audio = o.contains("audio") && !o["audio"].cast<bool>();
  r.no_vision = o.contains("vision") && !o["vision"].cast<bool>();
  r.no_cancellation = o.contains("cancellation") && !o["cancellation"].cast<bool>();
  r.no_video = !(o.contains("video") && o["video"].cast<bool>());
  if (o.contains("out") && !o["out"].is_none()) r.out = py::str(o["out"]);
  return r;
}

}  // namespace avsa::python
