// Scenarios in Python: avsa.Scenario and a whole run (avsa.run), as `avsa run` does it.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include "avsa/experiment/run.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::python {

void defineScenarios(py::module_& m) {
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
        experiment::applyRunOptions(s, o);
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          summary = experiment::runSimulated(o, s);
        }
        return toPython(summary);
      },
      py::arg("scenario"), py::arg("options"));
}

}  // namespace avsa::python
