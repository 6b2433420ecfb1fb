// bindings/bind_covariance.cpp — placeholder until the covariance bindings land (binds nothing yet).
#include <pybind11/pybind11.h>

namespace sins_py {
void bind_covariance(pybind11::module_& /*m*/) {}
}  // namespace sins_py
