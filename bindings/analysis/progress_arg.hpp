// bindings/analysis/progress_arg.hpp — the `progress=` argument of the long C++ runs (Monte Carlo,
// closed loop) as a sins::ProgressFn: called from the calling thread, it re-acquires the GIL, turns
// Ctrl-C into a cancellation (flagged in *interrupted, so that the caller re-raises after the
// join) and lets a user callback cancel by returning False.
#pragma once

#include <pybind11/pybind11.h>

#include "sins/analysis/monte_carlo.hpp"

namespace sins_py {
namespace py = pybind11;

inline sins::ProgressFn progress_arg(const py::object& progress, bool* interrupted) {
  return [&progress, interrupted](std::uint64_t done, std::uint64_t total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      *interrupted = true;
      return false;
    }
    if (progress.is_none()) return true;
    const py::object r = progress(done, total);
    return r.is_none() ? true : py::cast<bool>(r);
  };
}

}  // namespace sins_py
