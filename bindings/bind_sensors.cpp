// bindings/bind_sensors.cpp — placeholder until the sensors bindings land (binds nothing yet).
#include <pybind11/pybind11.h>

namespace sins_py {
void bind_sensors(pybind11::module_& /*m*/) {}
}  // namespace sins_py
