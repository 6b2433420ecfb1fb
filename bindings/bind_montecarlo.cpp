// bindings/bind_montecarlo.cpp — placeholder until the montecarlo bindings land (binds nothing yet).
#include <pybind11/pybind11.h>

namespace sins_py {
void bind_montecarlo(pybind11::module_& /*m*/) {}
}  // namespace sins_py
