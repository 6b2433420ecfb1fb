// bindings/analysis/alignment_arg.hpp — the `init=` and `alignment=` arguments shared by the Monte
// Carlo and covariance bindings (include/sins/analysis/initial_errors.hpp, pad_alignment.hpp).
// Every check raises ValueError/TypeError naming the field before any work.
#pragma once

#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include "bind_common.hpp"
#include "sins/analysis/initial_errors.hpp"
#include "sins/analysis/pad_alignment.hpp"
#include "sins/truth/stationary.hpp"

namespace sins_py {

/// A Vec3 from a number (every axis) or a float64-compatible sequence of 3.
inline sins::Vec3<double> vec3_field(const py::handle& v, const std::string& name) {
  if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)) return sins::Vec3<double>::Constant(py::cast<double>(v));
  array_d a = checked(py::array::ensure(v, py::array::forcecast), name.c_str(), 3, -1);
  return row3(a, 0);
}

/// init = None or {"attitude_sigma_B": [rad], "velocity_sigma_B": [m/s], "position_sigma_B": [m]}.
inline sins::InitialErrorParams<double> init_arg(const py::handle& obj) {
  sins::InitialErrorParams<double> p;
  if (obj.is_none()) return p;
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error("init: expected a dict of attitude_sigma_B, velocity_sigma_B, position_sigma_B or None");
  for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
    const std::string k = py::cast<std::string>(py::str(item.first));
    if (k == "attitude_sigma_B") p.attitude_sigma_B = vec3_field(item.second, "init.attitude_sigma_B");
    else if (k == "velocity_sigma_B") p.velocity_sigma_B = vec3_field(item.second, "init.velocity_sigma_B");
    else if (k == "position_sigma_B") p.position_sigma_B = vec3_field(item.second, "init.position_sigma_B");
    else throw py::value_error("init: unknown field '" + k + "' (attitude_sigma_B, velocity_sigma_B, position_sigma_B)");
  }
  const char* what = "";
  if (!is_ok(p.validate(&what))) throw py::value_error(std::string(what) + ": must be finite and >= 0");
  return p;
}

/// alignment = None or {"time": T_align [s], "azimuth": "optical" | "gyrocompass", "azimuth_sigma": [rad],
/// "earth_rate_B": (3,) [rad/s] (default q_B_S[0]·omega_S[0], the pad's rate at lift-off)}. The pad
/// is the stationary truth (truth/stationary.hpp) of duration T_align ending at the truth's first
/// sample, under the given gravity model; it is built into *pad, which must outlive the run.
inline sins::AlignmentConfig alignment_arg(const py::handle& obj, const sins::TruthTrajectory<double>& truth,
                                           const sins::GravityModel<double>& gravity, sins::TruthTrajectory<double>* pad) {
  sins::AlignmentConfig a;
  if (obj.is_none()) return a;
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error("alignment: expected a dict of time, azimuth, azimuth_sigma (earth_rate_B) or None");
  a.enabled = true;
  bool have_time = false;
  sins::Vec3<double> W = truth.q_B_S[0] * truth.omega_S[0];
  for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
    const std::string k = py::cast<std::string>(py::str(item.first));
    if (k == "time") {
      a.time = py::cast<double>(item.second);
      have_time = true;
    } else if (k == "azimuth") {
      const std::string s = py::cast<std::string>(item.second);
      if (s == "optical") a.azimuth = sins::AzimuthSource::optical;
      else if (s == "gyrocompass") a.azimuth = sins::AzimuthSource::gyrocompass;
      else throw py::value_error("alignment.azimuth: must be 'optical' or 'gyrocompass', got '" + s + "'");
    } else if (k == "azimuth_sigma") {
      a.azimuth_sigma = py::cast<double>(item.second);
    } else if (k == "earth_rate_B") {
      W = vec3_field(item.second, "alignment.earth_rate_B");
    } else {
      throw py::value_error("alignment: unknown field '" + k + "' (time, azimuth, azimuth_sigma, earth_rate_B)");
    }
  }
  if (!have_time) throw py::value_error("alignment.time: missing (the alignment window T_align [s])");
  if (!(std::isfinite(a.time) && a.time > 0.0)) throw py::value_error("alignment.time (must be > 0), got " + std::to_string(a.time));
  const char* what = "";
  if (!is_ok(sins::stationary_truth(truth.R_B[0], truth.q_B_S[0], W, gravity, a.time, truth.dt, pad, &what))) {
    const std::string w(what);
    if (w.rfind("duration", 0) == 0)
      throw py::value_error("alignment.time (must be a whole number of the sample period T0 = " + std::to_string(truth.dt) +
                            " s), got " + std::to_string(a.time));
    throw py::value_error("alignment: the pad cannot be built from the truth's first sample (" + w + ")");
  }
  a.pad = pad;
  if (!is_ok(sins::validate_alignment(a, truth, nullptr, &what))) throw py::value_error(std::string(what));
  return a;
}

}  // namespace sins_py
