// bindings/module.cpp — the extension module sins._core. Each concept binds itself in its own
// bind_<concept>.cpp; this file only assembles them. Names mirror the C++ ones.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace sins_py {
void bind_core(py::module_& m);         // bind_core.cpp: quaternion, euler, gravity, mechanization
void bind_sensors(py::module_& m);      // bind_sensors.cpp: sensor error models, units, random streams
void bind_allan(py::module_& m);        // bind_allan.cpp: Allan deviation
void bind_trajectory(py::module_& m);   // bind_trajectory.cpp: launch-vehicle truth model
void bind_montecarlo(py::module_& m);   // bind_montecarlo.cpp: Monte Carlo engine
void bind_covariance(py::module_& m);   // bind_covariance.cpp: linear covariance analysis
}  // namespace sins_py

PYBIND11_MODULE(_core, m) {
  m.doc() = "sins C++ core: strapdown inertial navigation simulation and error analysis";
#ifdef SINS_VERSION
  m.attr("__version__") = SINS_VERSION;
#endif
  sins_py::bind_core(m);
  sins_py::bind_sensors(m);
  sins_py::bind_allan(m);
  sins_py::bind_trajectory(m);
  sins_py::bind_montecarlo(m);
  sins_py::bind_covariance(m);
}
