// bindings/truth/truth_arg.hpp — builds a sins::TruthTrajectory<double> from a Python object that
// holds the truth arrays (a dict, an .npz mapping or an object with attributes): t (n,),
// R_B, V_B, omega_S, f_S (n, 3), q_B_S (n, 4) (w, x, y, z), dtheta_S, dv_S (n−1, 3); dt is
// taken from the object if present, else t[1] − t[0]. Every array is validated and named.
#pragma once

#include <cmath>
#include <string>

#include "bind_common.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins_py {

/// The truth arrays as the dict of sins.launch_vehicle_trajectory (t, dt, R_B, V_B, q_B_S, omega_S,
/// f_S, euler, dtheta_S, dv_S); defined in bind_trajectory.cpp.
py::dict truth_dict(const sins::TruthTrajectory<double>& tr);

inline py::object truth_field(const py::handle& obj, const char* key) {
  if (py::isinstance<py::dict>(obj) || py::hasattr(obj, "__getitem__")) {
    try {
      return obj[py::str(key)];
    } catch (py::error_already_set&) {
    }
  }
  if (py::hasattr(obj, key)) return obj.attr(key);
  throw py::value_error(std::string("truth: missing array '") + key + "'");
}

inline sins::TruthTrajectory<double> truth_arg(const py::handle& obj) {
  sins::TruthTrajectory<double> tr;
  array_d t = checked(truth_field(obj, "t"), "truth['t']", -1, -1);
  const py::ssize_t n = t.shape(0);
  if (n < 2) throw py::value_error("truth['t']: needs at least 2 samples");
  auto vec_rows = [&](const char* key, py::ssize_t rows, std::vector<sins::Vec3<double>>& dst) {
    const std::string name = std::string("truth['") + key + "']";
    array_d a = checked(truth_field(obj, key), name.c_str(), rows, 3);
    dst.resize(std::size_t(rows));
    for (py::ssize_t i = 0; i < rows; ++i) dst[std::size_t(i)] = row3(a, i);
  };
  tr.t.assign(t.data(), t.data() + n);
  for (py::ssize_t i = 1; i < n; ++i)
    if (!(tr.t[std::size_t(i)] > tr.t[std::size_t(i - 1)]))
      throw py::value_error("truth['t']: time must increase strictly (sample " + std::to_string(i) + ")");
  vec_rows("R_B", n, tr.R_B);
  vec_rows("V_B", n, tr.V_B);
  vec_rows("omega_S", n, tr.omega_S);
  vec_rows("f_S", n, tr.f_S);
  vec_rows("dtheta_S", n - 1, tr.dtheta_S);
  vec_rows("dv_S", n - 1, tr.dv_S);
  array_d q = checked(truth_field(obj, "q_B_S"), "truth['q_B_S']", n, 4);
  tr.q_B_S.resize(std::size_t(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const double* p = q.data() + 4 * i;
    const sins::Quat<double> qi(p[0], p[1], p[2], p[3]);
    if (!sins::is_unit_quaternion(qi))
      throw py::value_error("truth['q_B_S']: row " + std::to_string(i) + " is not a unit quaternion");
    tr.q_B_S[std::size_t(i)] = qi;
  }
  double dt = tr.t[1] - tr.t[0];
  try {
    py::object d = truth_field(obj, "dt");
    dt = py::cast<double>(d);
  } catch (py::value_error&) {
  }
  if (!(std::isfinite(dt) && dt > 0)) throw py::value_error("truth['dt']: must be > 0");
  // The engine assumes uniform sampling at dt: check it to 1e-9 relative.
  for (py::ssize_t i = 1; i < n; ++i)
    if (std::abs((tr.t[std::size_t(i)] - tr.t[std::size_t(i - 1)]) - dt) > 1e-9 * std::max(1.0, std::abs(tr.t[std::size_t(i)])))
      throw py::value_error("truth['t']: samples must be uniformly spaced by dt (sample " + std::to_string(i) + ")");
  tr.dt = dt;
  return tr;
}

}  // namespace sins_py
