// avsa._avsa: the compiled half of the Python module (python/avsa/ is the other). Perception on
// NumPy arrays, scenarios and runs, and the loop as an environment, bound per topic
// (audition_bindings.cpp, vision_bindings.cpp, scenario_bindings.cpp, environment_bindings.cpp).
// Long calls release the GIL; avsa::Error becomes avsa.AvsaError (a ValueError) with the same
// message.
#include <pybind11/pybind11.h>

#include <spdlog/spdlog.h>

#include <string>

#include "avsa/common/error.hpp"
#include "avsa/experiment/staged_output.hpp"
#include "bindings.hpp"

namespace py = pybind11;
using namespace avsa;  // NOLINT: the module's own namespace

PYBIND11_MODULE(_avsa, m) {
  m.doc() = "avsa's compiled core (use the avsa package)";
  static py::exception<Error> avsa_error(m, "AvsaError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      avsa_error(e.what());
    } catch (const experiment::Interrupted&) {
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

  python::defineAudition(m);
  python::defineVision(m);
  python::defineScenarios(m);
  python::defineEnvironment(m);
}
