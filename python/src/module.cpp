// avsa._avsa: the compiled half of the Python module (python/avsa/ is the other). Perception on
// NumPy arrays, scenarios and runs, and the loop as an environment. Long calls release the GIL;
// avsa::Error becomes avsa.AvsaError (a ValueError) with the same message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <string>

#include "audio_analysis.hpp"
#include "avsa/audio/audition.hpp"
#include "avsa/robot/error.hpp"
#include "avsa/robot/image_file.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/object_model.hpp"
#include "environment.hpp"
#include "run_command.hpp"
#include "staged_output.hpp"
#include "vision_analysis.hpp"

namespace py = pybind11;
using namespace avsa;  // NOLINT: the module's own namespace

namespace {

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
struct ImageView {
  py::array_t<std::uint8_t, py::array::c_style> array;
  cv::Mat mat;
};
ImageView imageArgument(const std::string& name, const py::handle& obj) {
  if (!py::isinstance<py::array>(obj)) badArgument(name, "an (h, w, 3) or (h, w) uint8 array", obj);
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<std::uint8_t>()) || (a.ndim() != 2 && a.ndim() != 3) ||
      (a.ndim() == 3 && a.shape(2) != 3))
    badArgument(name, "an (h, w, 3) or (h, w) uint8 array", obj);
  ImageView v{py::array_t<std::uint8_t, py::array::c_style>::ensure(a), {}};
  const int type = a.ndim() == 3 ? CV_8UC3 : CV_8UC1;
  v.mat = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type,
                  v.array.mutable_data());
  return v;
}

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

audio::AuditionParameters auditionParameters(const py::kwargs& kw) {
  audio::AuditionParameters p;
  ParameterSetter<audio::AuditionParameters> s{"Audition", p, kw, {}};
  s.field("fft_size", &audio::AuditionParameters::fft_size);
  s.field("hop", &audio::AuditionParameters::hop);
  s.field("speed_of_sound", &audio::AuditionParameters::speed_of_sound);
  s.field("mic_spacing", &audio::AuditionParameters::mic_spacing);
  s.field("head_radius", &audio::AuditionParameters::head_radius);
  s.field("peak_snr_db", &audio::AuditionParameters::peak_snr_db);
  s.field("min_f0_hz", &audio::AuditionParameters::min_f0_hz);
  s.field("max_f0_hz", &audio::AuditionParameters::max_f0_hz);
  s.field("max_harmonic_hz", &audio::AuditionParameters::max_harmonic_hz);
  s.field("harmonic_tolerance", &audio::AuditionParameters::harmonic_tolerance);
  s.field("min_harmonics", &audio::AuditionParameters::min_harmonics);
  s.field("noise_cancellation", &audio::AuditionParameters::noise_cancellation);
  s.field("nlms_step", &audio::AuditionParameters::nlms_step);
  s.field("burst_heuristic", &audio::AuditionParameters::burst_heuristic);
  s.field("burst_internal_excess_db", &audio::AuditionParameters::burst_internal_excess_db);
  s.field("burst_strong_db", &audio::AuditionParameters::burst_strong_db);
  s.field("quiet_floor_dbfs", &audio::AuditionParameters::quiet_floor_dbfs);
  s.field("burst_adjacent_subbands", &audio::AuditionParameters::burst_adjacent_subbands);
  s.field("track_gap_s", &audio::AuditionParameters::track_gap_s);
  s.field("track_hold_s", &audio::AuditionParameters::track_hold_s);
  s.field("broadband", &audio::AuditionParameters::broadband);
  s.field("broadband_min_hz", &audio::AuditionParameters::broadband_min_hz);
  s.field("broadband_max_hz", &audio::AuditionParameters::broadband_max_hz);
  s.field("broadband_active_db", &audio::AuditionParameters::broadband_active_db);
  s.field("broadband_learn_s", &audio::AuditionParameters::broadband_learn_s);
  s.field("broadband_gap_s", &audio::AuditionParameters::broadband_gap_s);
  s.field("min_track_s", &audio::AuditionParameters::min_track_s);
  s.known.emplace_back("head");
  if (kw.contains("head")) {
    const std::string h = py::str(kw["head"]);
    if (h == "sphere") {
      p.head = audio::HeadGeometry::kSphere;
    } else if (h == "none") {
      p.head = audio::HeadGeometry::kNone;
    } else {
      throw py::value_error("Audition(head='" + h + "'): expected 'sphere' or 'none'");
    }
  }
  s.finish();
  p.validate();
  return p;
}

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

/// The audition with a running sample clock, fed from (n, 4) float32 arrays.
class PyAudition {
 public:
  explicit PyAudition(const py::kwargs& kw) : audition_(auditionParameters(kw)) {}

  py::tuple feed(const py::handle& block, bool motors_active, std::optional<double> head_yaw_deg) {
    if (!py::isinstance<py::array>(block)) badArgument("block", "an (n, 4) float32 array", block);
    const auto a = py::reinterpret_borrow<py::array>(block);
    if (!a.dtype().is(py::dtype::of<float>()) || a.ndim() != 2 || a.shape(1) != 4)
      badArgument("block", "an (n, 4) float32 array", block);
    const auto c = py::array_t<float, py::array::c_style>::ensure(a);
    robot::AudioBlock b;
    b.first_sample = next_sample_;
    const auto n = static_cast<std::size_t>(c.shape(0));
    const float* d = c.data();
    for (std::size_t ch = 0; ch < 4; ++ch) {
      b.channels[ch].resize(n);
      for (std::size_t i = 0; i < n; ++i) b.channels[ch][i] = d[4 * i + ch];
    }
    std::vector<audio::AnalysisFrame> frames;
    std::vector<audio::AudioEvent> events;
    {
      py::gil_scoped_release release;
      frames = audition_.feed(b, motors_active, head_yaw_deg);
      events = audition_.takeEvents();
    }
    next_sample_ += static_cast<std::int64_t>(n);
    return py::make_tuple(py::cast(std::move(frames)), py::cast(std::move(events)));
  }
  std::vector<audio::AudioEvent> finish() {
    py::gil_scoped_release release;
    audition_.finish();
    return audition_.takeEvents();
  }
  [[nodiscard]] const std::vector<audio::PitchTrack>& tracks() const { return audition_.tracks(); }
  [[nodiscard]] double cancellationDb() const { return audition_.cancellationDb(); }
  [[nodiscard]] std::int64_t samples() const { return next_sample_; }
  [[nodiscard]] std::int64_t invalidSamples() const { return audition_.invalidSamples(); }

 private:
  audio::Audition audition_;
  std::int64_t next_sample_ = 0;
};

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

py::array pointsArray(const std::vector<cv::Point2d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), static_cast<py::ssize_t>(2)});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    r(static_cast<py::ssize_t>(i), 0) = pts[i].x;
    r(static_cast<py::ssize_t>(i), 1) = pts[i].y;
  }
  return a;
}

/// One step of the environment as the Python side's raw material: arrays share the C++ memory.
py::dict stepToPython(tools::EnvironmentStep&& s) {
  py::dict d;
  d["t"] = s.t;
  d["left"] = matToArray(s.frame.left.rgb);
  d["right"] = matToArray(s.frame.right.rgb);
  d["frame_t"] = s.frame.t;
  d["new_frame"] = s.new_frame;
  {
    auto* keep = new std::vector<float>(std::move(s.audio));
    py::capsule owner(keep, [](void* p) { delete static_cast<std::vector<float>*>(p); });
    d["audio"] = py::array_t<float>(
        {static_cast<py::ssize_t>(keep->size() / 4), static_cast<py::ssize_t>(4)}, keep->data(),
        owner);
  }
  d["audio_first_sample"] = s.audio_first_sample;
  py::array_t<double> pos(robot::kJointCount);
  py::array_t<double> vel(robot::kJointCount);
  for (int i = 0; i < robot::kJointCount; ++i) {
    pos.mutable_at(i) = s.joints.position[static_cast<std::size_t>(i)];
    vel.mutable_at(i) = s.joints.velocity[static_cast<std::size_t>(i)];
  }
  d["joint_positions"] = pos;
  d["joint_velocities"] = vel;
  d["zoom"] = py::make_tuple(s.joints.zoom_left, s.joints.zoom_right);
  d["moving"] = s.joints.anyMoving();
  py::list events;
  for (const auto& e : s.events) events.append(toPython(e));
  d["events"] = events;
  d["focus"] = s.focus ? py::object(py::str(*s.focus)) : py::object(py::none());
  py::list keys;
  for (const auto& [k, f] : s.keys)
    keys.append(py::make_tuple(k, f ? py::object(py::str(*f)) : py::object(py::none())));
  d["keys"] = keys;
  py::array_t<double> pa(tools::kActionSize);
  for (int i = 0; i < tools::kActionSize; ++i)
    pa.mutable_at(i) = s.paper_action[static_cast<std::size_t>(i)];
  d["paper_action"] = pa;
  py::dict truth;
  for (const auto& [name, t] : s.truth) {
    py::dict o;
    o["position_world_m"] = py::make_tuple(t.world.x(), t.world.y(), t.world.z());
    o["playing"] = t.playing;
    o["in_view"] = t.in_view;
    o["off_axis_deg"] = t.off_axis_deg;
    truth[py::str(name)] = o;
  }
  d["truth"] = truth;
  d["last_sounded"] = s.last_sounded ? py::object(py::str(*s.last_sounded)) : py::none();
  d["gaze_object"] = s.gaze_object ? py::object(py::str(*s.gaze_object)) : py::none();
  d["terminated"] = s.terminated;
  d["truncated"] = s.truncated;
  return d;
}

std::array<double, tools::kActionSize> actionArgument(const py::handle& obj) {
  if (!py::isinstance<py::array>(obj))
    badArgument("action", "a float array of shape (7,) (NaN keeps a field)", obj);
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.ndim() != 1 || a.shape(0) != tools::kActionSize ||
      (a.dtype().kind() != 'f' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    badArgument("action", "a float array of shape (7,) (NaN keeps a field)", obj);
  const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  std::array<double, tools::kActionSize> out{};
  for (int i = 0; i < tools::kActionSize; ++i) out[static_cast<std::size_t>(i)] = c.at(i);
  return out;
}

tools::RunCliOptions runOptions(const py::dict& o) {
  tools::RunCliOptions r;
  if (o.contains("seed") && !o["seed"].is_none()) {
    const auto seed = o["seed"].cast<long long>();
    if (seed < 0 || seed > (1LL << 53)) throw Error("seed: expected a whole number from 0 to 2^53");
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

}  // namespace

PYBIND11_MODULE(_avsa, m) {
  m.doc() = "avsa's compiled core (use the avsa package)";
  static py::exception<Error> avsa_error(m, "AvsaError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      avsa_error(e.what());
    } catch (const tools::Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });

  m.def(
      "set_log_level",
      [](const std::string& level) {
        const auto l = spdlog::level::from_str(level);
        if (l == spdlog::level::off && level != "off")
          throw py::value_error("level '" + level +
                                "': expected trace, debug, info, warning, error, critical or off");
        spdlog::set_level(l);
      },
      py::arg("level"));

  // --- audition ---
  py::class_<audio::Peak>(m, "Peak")
      .def_readonly("f_hz", &audio::Peak::f_hz)
      .def_readonly("amplitude", &audio::Peak::amplitude)
      .def_readonly("phase_left", &audio::Peak::phase_left)
      .def_readonly("phase_right", &audio::Peak::phase_right)
      .def_readonly("level_left", &audio::Peak::level_left)
      .def_readonly("level_right", &audio::Peak::level_right);
  py::class_<audio::Direction>(m, "Direction")
      .def_readonly("h_alpha_deg", &audio::Direction::h_alpha_deg)
      .def_readonly("theta_deg", &audio::Direction::theta_deg)
      .def_readonly("confidence", &audio::Direction::confidence)
      .def_readonly("harmonics_used", &audio::Direction::harmonics_used);
  py::class_<audio::FramePitch>(m, "Pitch")
      .def_readonly("f0_hz", &audio::FramePitch::f0_hz)
      .def_readonly("harmonic_numbers", &audio::FramePitch::harmonic_numbers)
      .def_readonly("harmonics", &audio::FramePitch::harmonics)
      .def_readonly("fundamental_present", &audio::FramePitch::fundamental_present)
      .def_readonly("direction", &audio::FramePitch::direction);
  py::class_<audio::AnalysisFrame>(m, "AnalysisFrame")
      .def_readonly("t", &audio::AnalysisFrame::t)
      .def_readonly("peaks", &audio::AnalysisFrame::peaks)
      .def_readonly("pitches", &audio::AnalysisFrame::pitches)
      .def_readonly("burst_subbands", &audio::AnalysisFrame::burst_subbands)
      .def_readonly("motors_active", &audio::AnalysisFrame::motors_active)
      .def_property_readonly("power_db", [](const audio::AnalysisFrame& f) {
        return py::array_t<float>(static_cast<py::ssize_t>(f.power_db.size()), f.power_db.data());
      });
  py::class_<audio::AudioEvent>(m, "AudioEvent")
      .def_property_readonly("type",
                             [](const audio::AudioEvent& e) {
                               return e.type == audio::AudioEvent::Type::kOnset ? "onset"
                                                                                : "offset";
                             })
      .def_readonly("t", &audio::AudioEvent::t)
      .def_readonly("sound", &audio::AudioEvent::track)
      .def_readonly("f0_hz", &audio::AudioEvent::f0_hz)
      .def_readonly("broadband", &audio::AudioEvent::broadband)
      .def_readonly("h_alpha_deg", &audio::AudioEvent::h_alpha_deg)
      .def_readonly("azimuth_world_deg", &audio::AudioEvent::azimuth_world_deg)
      .def("__repr__", [](const audio::AudioEvent& e) {
        return std::string("AudioEvent(") +
               (e.type == audio::AudioEvent::Type::kOnset ? "onset" : "offset") +
               ", t=" + std::to_string(e.t) + ", f0_hz=" + std::to_string(e.f0_hz) +
               (e.broadband ? ", broadband" : "") +
               ", h_alpha_deg=" + std::to_string(e.h_alpha_deg) + ")";
      });
  py::class_<audio::PitchTrack>(m, "Sound")
      .def_readonly("id", &audio::PitchTrack::id)
      .def_readonly("f0_hz", &audio::PitchTrack::f0_hz)
      .def_readonly("broadband", &audio::PitchTrack::broadband)
      .def_readonly("harmonic_numbers", &audio::PitchTrack::harmonic_numbers)
      .def_readonly("onset_s", &audio::PitchTrack::onset_s)
      .def_readonly("offset_s", &audio::PitchTrack::offset_s)
      .def_readonly("h_alpha_deg", &audio::PitchTrack::h_alpha_deg)
      .def_readonly("confidence", &audio::PitchTrack::confidence)
      .def_readonly("ended", &audio::PitchTrack::ended)
      .def_readonly("direction_track", &audio::PitchTrack::direction_track)
      .def_readonly("world_direction_track", &audio::PitchTrack::world_direction_track)
      .def_readonly("azimuth_world_deg", &audio::PitchTrack::azimuth_world_deg);
  py::class_<PyAudition>(m, "Audition")
      .def(py::init<const py::kwargs&>())
      .def("feed", &PyAudition::feed, py::arg("block"), py::arg("motors_active") = false,
           py::arg("head_yaw_deg") = std::nullopt)
      .def("finish", &PyAudition::finish)
      .def_property_readonly("sounds", &PyAudition::tracks)
      .def_property_readonly("cancellation_db", &PyAudition::cancellationDb)
      .def_property_readonly("samples", &PyAudition::samples)
      .def_property_readonly("invalid_samples", &PyAudition::invalidSamples);
  m.def(
      "analyse_wav",
      [](const std::string& path, const std::string& motor_log, const std::string& head,
         double mic_spacing, bool cancellation) {
        tools::WavAnalysisOptions o{path, motor_log, head, mic_spacing, !cancellation};
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = tools::wavAnalysisJson(path, tools::analyseWav(o));
        }
        return toPython(j);
      },
      py::arg("path"), py::arg("motor_log") = "", py::arg("head") = "sphere",
      py::arg("mic_spacing") = 0.18, py::arg("cancellation") = true);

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
          j = tools::stereoObjects(l.mat, r.mat, file, info, models, grey);
        }
        return toPython(j);
      },
      py::arg("left"), py::arg("right"), py::arg("cameras"),
      py::arg("models") = std::vector<vision::ObjectModel>{}, py::arg("grey") = false);
  m.def(
      "read_image", [](const std::string& path) { return matToArray(robot::readRgbImage(path)); },
      py::arg("path"));

  // --- scenarios ---
  py::class_<sim::Scenario>(m, "Scenario")
      .def_static(
          "_load",
          [](const std::string& path, const std::vector<std::string>& set) {
            std::vector<sim::ScenarioOverride> overrides;
            for (const auto& s : set) overrides.push_back(sim::ScenarioOverride::parse(s));
            return sim::Scenario::load(path, overrides);
          },
          py::arg("path"), py::arg("overrides"))
      .def_property_readonly("file", [](const sim::Scenario& s) { return s.file.string(); })
      .def_readonly("name", &sim::Scenario::name)
      .def_readonly("seed", &sim::Scenario::seed)
      .def_readonly("frame_rate_hz", &sim::Scenario::frame_rate_hz)
      .def_readonly("audio_block_s", &sim::Scenario::audio_block_s)
      .def_property_readonly("image_size",
                             [](const sim::Scenario& s) {
                               return py::make_tuple(s.robot.image_width, s.robot.image_height);
                             })
      .def_property_readonly("objects",
                             [](const sim::Scenario& s) {
                               std::vector<std::string> n;
                               for (const auto& o : s.objects) n.push_back(o.name);
                               return n;
                             })
      .def_property_readonly("timeline_length",
                             [](const sim::Scenario& s) { return s.timeline.size(); })
      .def_property_readonly("expected_focus_sequence",
                             [](const sim::Scenario& s) { return s.expect.focus_sequence; });
  m.def(
      "_run",
      [](const sim::Scenario& scenario, const py::dict& options) {
        auto o = runOptions(options);
        sim::Scenario s = scenario;
        tools::applyRunOptions(s, o);
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          summary = tools::runSimulated(o, s);
        }
        return toPython(summary);
      },
      py::arg("scenario"), py::arg("options"));

  // --- the environment ---
  py::class_<tools::LoopEnvironment>(m, "_Environment")
      .def(py::init(
               [](const sim::Scenario& s, const py::dict& options, double step_s, int max_steps) {
                 tools::EnvironmentOptions o;
                 o.run = runOptions(options);
                 o.step_s = step_s;
                 o.max_steps = max_steps;
                 return tools::LoopEnvironment(s, o);
               }),
           py::arg("scenario"), py::arg("options"), py::arg("step_s"), py::arg("max_steps"))
      .def(
          "reset",
          [](tools::LoopEnvironment& env, std::optional<long long> seed) {
            std::optional<std::uint64_t> s;
            if (seed) {
              if (*seed < 0) throw Error("seed: expected a whole number from 0 to 2^53");
              s = static_cast<std::uint64_t>(*seed);
            }
            tools::EnvironmentStep r;
            {
              py::gil_scoped_release release;
              r = env.reset(s);
            }
            return stepToPython(std::move(r));
          },
          py::arg("seed") = py::none())
      .def(
          "step",
          [](tools::LoopEnvironment& env, const py::handle& action) {
            const auto a = actionArgument(action);
            tools::EnvironmentStep r;
            {
              py::gil_scoped_release release;
              r = env.step(a);
            }
            return stepToPython(std::move(r));
          },
          py::arg("action"))
      .def("action_bounds", &tools::LoopEnvironment::actionBounds)
      .def_property_readonly("step_s", &tools::LoopEnvironment::stepSeconds)
      .def_property_readonly("steps", &tools::LoopEnvironment::steps)
      .def_property_readonly("focus_sequence", &tools::LoopEnvironment::focusSequence)
      .def_property_readonly("image_size",
                             [](const tools::LoopEnvironment& env) {
                               const auto& r = env.scenario().robot;
                               return py::make_tuple(r.image_width, r.image_height);
                             })
      .def(
          "_native_steps",
          [](tools::LoopEnvironment& env, int steps) {
            // The same steps driven from C++ (the paper's gaze fed back), for the benchmark
            // of the Python layer's cost; returns the seconds they took.
            py::gil_scoped_release release;
            const auto start = std::chrono::steady_clock::now();
            auto r = env.reset();
            for (int i = 0; i < steps && !r.terminated && !r.truncated; ++i)
              r = env.step(r.paper_action);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          },
          py::arg("steps"));
  py::list names;
  for (const char* n : tools::kActionNames) names.append(n);
  m.attr("ACTION_NAMES") = names;
  py::list joints;
  for (const auto& n : robot::kJointNames) joints.append(std::string(n));
  m.attr("JOINT_NAMES") = joints;
}
