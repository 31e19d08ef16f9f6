// The loop as an environment in Python (avsa.Env's compiled half, python/avsa/env.py).
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <chrono>

#include "avsa/common/error.hpp"
#include "avsa/experiment/environment.hpp"
#include "avsa/experiment/live_view.hpp"
#include "avsa/robot/types.hpp"

namespace avsa::python {
namespace {

/// One step of the environment as the Python side's raw material: arrays share the C++ memory.
py::dict stepToPython(experiment::EnvironmentStep&& s) {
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
  py::array_t<double> pa(experiment::kActionSize);
  for (int i = 0; i < experiment::kActionSize; ++i)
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
  d["view"] = s.view.empty() ? py::object(py::none()) : py::object(matToArray(s.view));
  d["terminated"] = s.terminated;
  d["truncated"] = s.truncated;
  return d;
}

std::array<double, experiment::kActionSize> actionArgument(const py::handle& obj) {
  if (!py::isinstance<py::array>(obj))
    badArgument("action", "a float array of shape (7,) (NaN keeps a field)", obj);
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.ndim() != 1 || a.shape(0) != experiment::kActionSize ||
      (a.dtype().kind() != 'f' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    badArgument("action", "a float array of shape (7,) (NaN keeps a field)", obj);
  const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  std::array<double, experiment::kActionSize> out{};
  for (int i = 0; i < experiment::kActionSize; ++i) out[static_cast<std::size_t>(i)] = c.at(i);
  return out;
}

}  // namespace

void defineEnvironment(py::module_& m) {
  // --- the environment ---
  py::class_<experiment::LoopEnvironment>(m, "_Environment")
      .def(py::init([](const sim::Scenario& s, const py::dict& options, double step_s,
                       int max_steps, bool view) {
             experiment::EnvironmentOptions o;
             o.run = runOptions(options);
             o.step_s = step_s;
             o.max_steps = max_steps;
             o.view = view;
             return experiment::LoopEnvironment(s, o);
           }),
           py::arg("scenario"), py::arg("options"), py::arg("step_s"), py::arg("max_steps"),
           py::arg("view") = false)
      .def(
          "reset",
          [](experiment::LoopEnvironment& env, std::optional<long long> seed) {
            std::optional<std::uint64_t> s;
            if (seed) {
              if (*seed < 0) throw Error("seed: expected a whole number from 0 to 2^53");
              s = static_cast<std::uint64_t>(*seed);
            }
            experiment::EnvironmentStep r;
            {
              py::gil_scoped_release release;
              r = env.reset(s);
            }
            return stepToPython(std::move(r));
          },
          py::arg("seed") = py::none())
      .def(
          "step",
          [](experiment::LoopEnvironment& env, const py::handle& action) {
            const auto a = actionArgument(action);
            experiment::EnvironmentStep r;
            {
              py::gil_scoped_release release;
              r = env.step(a);
            }
            return stepToPython(std::move(r));
          },
          py::arg("action"))
      .def("action_bounds", &experiment::LoopEnvironment::actionBounds)
      .def("joint_bounds", &experiment::LoopEnvironment::jointBounds)
      .def_property_readonly("samples_per_step", &experiment::LoopEnvironment::samplesPerStep)
      .def_property_readonly("step_s", &experiment::LoopEnvironment::stepSeconds)
      .def_property_readonly("steps", &experiment::LoopEnvironment::steps)
      .def_property_readonly("focus_sequence", &experiment::LoopEnvironment::focusSequence)
      .def_property_readonly("image_size",
                             [](const experiment::LoopEnvironment& env) {
                               const auto& r = env.scenario().robot;
                               return py::make_tuple(r.image_width, r.image_height);
                             })
      .def(
          "_native_steps",
          [](experiment::LoopEnvironment& env, int steps) {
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

  // --- the live view (render_mode "human") ---
  py::class_<experiment::LiveView>(m, "_View")
      .def(py::init<std::string>(), py::arg("title"))
      .def(
          "show",
          [](experiment::LiveView& view, const py::handle& image) {
            const auto v = imageArgument("image", image);
            if (v.mat.channels() != 3) badArgument("image", "an (h, w, 3) uint8 array", image);
            view.show(v.mat);
          },
          py::arg("image"));

  py::list names;
  for (const char* n : experiment::kActionNames) names.append(n);
  m.attr("ACTION_NAMES") = names;
  py::list joints;
  for (const auto& n : robot::kJointNames) joints.append(std::string(n));
  m.attr("JOINT_NAMES") = joints;
}

}  // namespace avsa::python
