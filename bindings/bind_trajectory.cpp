// bindings/bind_trajectory.cpp — placeholder until the trajectory bindings land (binds nothing yet).
#include <pybind11/pybind11.h>

namespace sins_py {
void bind_trajectory(pybind11::module_& /*m*/) {}
}  // namespace sins_py
