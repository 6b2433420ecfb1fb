// bindings/bind_common.hpp — numpy conversion and validation helpers shared by the bindings.
// Every check raises ValueError/TypeError naming the argument, before any work is done.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sins/flight/gravity.hpp"
#include "sins/flight/types.hpp"

namespace sins_py {
namespace py = pybind11;

using array_d = py::array_t<double, py::array::c_style>;

/// Accepts only a float64 ndarray (no silent casts from ints/objects/float32 lists of the wrong
/// shape); raises TypeError naming `name` otherwise.
inline array_d require_float64(const py::handle& obj, const char* name) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(std::string(name) + ": expected a numpy.ndarray of float64, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  auto a = py::reinterpret_borrow<py::array>(obj);
  // Compare by value (kind, size, native order), not identity: unpickled arrays (executors,
  // Dask) carry an equal but distinct dtype object.
  const py::dtype dt = a.dtype();
  const std::uint16_t probe = 1;
  const char native = *reinterpret_cast<const char*>(&probe) == 1 ? '<' : '>';
  const char order = dt.byteorder();
  if (!(dt.kind() == 'f' && dt.itemsize() == 8 && (order == '=' || order == '|' || order == native)))
    throw py::type_error(std::string(name) + ": expected dtype float64, got " +
                         std::string(py::str(a.dtype())));
  return array_d::ensure(a);  // C-contiguous copy only if needed
}

/// Shape check: rows == -1 means any; cols == -1 means 1-D.
inline void require_shape(const array_d& a, const char* name, py::ssize_t rows, py::ssize_t cols) {
  const bool one_d = cols < 0;
  bool ok = one_d ? a.ndim() == 1 : (a.ndim() == 2 && a.shape(1) == cols);
  if (ok && rows >= 0) ok = a.shape(0) == rows;
  if (!ok) {
    std::string want = one_d ? "(" + (rows >= 0 ? std::to_string(rows) : std::string("N")) + ",)"
                             : "(" + (rows >= 0 ? std::to_string(rows) : std::string("N")) + ", " +
                                   std::to_string(cols) + ")";
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    got += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(name) + ": expected shape " + want + ", got " + got);
  }
}

inline void require_finite(const array_d& a, const char* name) {
  const double* p = a.data();
  // Report the element as [row, column] of the (N, cols) array (or [i] of an (N,) one), the
  // indices a user finds in numpy; C-contiguous layout, as require_float64 guarantees.
  const py::ssize_t cols = a.ndim() == 2 ? a.shape(1) : 1;
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(p[i])) {
      const std::string where = a.ndim() == 2 ? "[" + std::to_string(i / cols) + ", " + std::to_string(i % cols) + "]"
                                              : "[" + std::to_string(i) + "]";
      throw py::value_error(std::string(name) + ": contains a non-finite value (NaN or Inf) at " + name + where);
    }
}

inline array_d checked(const py::handle& obj, const char* name, py::ssize_t rows, py::ssize_t cols) {
  array_d a = require_float64(obj, name);
  require_shape(a, name, rows, cols);
  require_finite(a, name);
  return a;
}

inline double checked_scalar(double v, const char* name, bool positive = false, bool nonneg = false) {
  if (!std::isfinite(v)) throw py::value_error(std::string(name) + ": must be finite, got " + std::to_string(v));
  if (positive && !(v > 0)) throw py::value_error(std::string(name) + ": must be > 0, got " + std::to_string(v));
  if (nonneg && !(v >= 0)) throw py::value_error(std::string(name) + ": must be >= 0, got " + std::to_string(v));
  return v;
}

inline sins::Vec3<double> row3(const array_d& a, py::ssize_t i) {
  const double* p = a.data() + 3 * i;
  return {p[0], p[1], p[2]};
}

/// New (n, cols) float64 array (or 1-D when cols < 0).
inline array_d new_array(py::ssize_t n, py::ssize_t cols) {
  if (cols < 0) return array_d(std::vector<py::ssize_t>{n});
  return array_d(std::vector<py::ssize_t>{n, cols});
}

/// v as a new (3,) float64 array.
inline array_d vec_out(const sins::Vec3<double>& v) {
  array_d a = new_array(3, -1);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

/// Row i of an (n, 3) array set to v.
inline void put3(array_d& a, py::ssize_t i, const sins::Vec3<double>& v) {
  for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = v[k];
}

/// Row i of an (n, 4) array set to the quaternion q as (w, x, y, z).
inline void put4(array_d& a, py::ssize_t i, const sins::Quat<double>& q) {
  double* p = a.mutable_data() + 4 * i;
  p[0] = q.w(), p[1] = q.x(), p[2] = q.y(), p[3] = q.z();
}

/// Gravity by name ("central", "j2", "wgs84") with its spin axis: j2 and wgs84 without a spin
/// axis are a configuration error (there is no default axis; the site / base frame gives it).
inline sins::GravityModel<double> gravity_model_arg(const std::string& name, const py::object& spin_axis_B,
                                                    const char* arg = "gravity_model") {
  sins::GravityModel<double> g;
  if (!sins::gravity_kind_from_string(name.c_str(), &g.kind))
    throw py::value_error(std::string(arg) + ": expected 'central', 'j2' or 'wgs84', got '" + name + "'");
  if (!spin_axis_B.is_none()) {
    array_d a = checked(spin_axis_B, "spin_axis_B", 3, -1);
    const sins::Vec3<double> u(a.data()[0], a.data()[1], a.data()[2]);
    if (!(u.norm() > 0)) throw py::value_error("spin_axis_B: must be a non-zero vector");
    g.spin_axis_B = u.normalized();
  } else if (g.kind != sins::GravityKind::central) {
    throw py::value_error(std::string(arg) + ": '" + name +
                          "' needs the Earth's spin axis: pass spin_axis_B (from the site or base frame; no default)");
  }
  return g;
}

}  // namespace sins_py
