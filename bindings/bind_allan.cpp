// bindings/bind_allan.cpp — placeholder until the allan bindings land (binds nothing yet).
#include <pybind11/pybind11.h>

namespace sins_py {
void bind_allan(pybind11::module_& /*m*/) {}
}  // namespace sins_py
