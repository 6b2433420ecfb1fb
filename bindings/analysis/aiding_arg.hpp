// bindings/analysis/aiding_arg.hpp — the aiding of a simulated run from Python (sins/aiding.py builds
// the dict): the filter model and the GNSS of the Monte Carlo (analysis/aided_monte_carlo.hpp) and of
// the aided covariance (analysis/aided_covariance.hpp). Every check raises ValueError/TypeError
// naming the key.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "alignment_arg.hpp"
#include "bind_common.hpp"
#include "gnss_arg.hpp"
#include "sins/analysis/aided_monte_carlo.hpp"

namespace sins_py {

/// aided = the dict sins.aiding.aiding_config builds (every key present): base (C_B_E0, epoch of the
/// truth's BaseFrame), gnss (simulate_gnss's keywords), gyro / accel (the filter's SensorErrorParams;
/// None: the truth's, masked by the terms: `truth_imu`),
/// sigma_position_B [m], sigma_velocity_B [m/s], sigma_attitude_B [rad], lever_arm_S [m], chi2_gate
/// (None or six numbers), gain ('per_realization' | 'scheduled').
template <class S>
inline sins::AidingConfig<S> aiding_arg(const py::handle& obj, const sins::TruthTrajectory<double>& truth,
                                        const sins::ImuErrorParams<S>& truth_imu) {
  if (!py::isinstance<py::dict>(obj)) throw py::type_error("aided: expected a dict");
  const py::dict a = py::reinterpret_borrow<py::dict>(obj);
  for (const char* k : {"base", "gnss", "gyro", "accel", "sigma_position_B", "sigma_velocity_B", "sigma_attitude_B",
                        "lever_arm_S", "chi2_gate", "gain"})
    if (!a.contains(k)) throw py::value_error(std::string("aided: missing key '") + k + "'");
  sins::AidingConfig<S> c;
  if (!py::isinstance<py::dict>(a["base"]) || !a["base"].contains("C_B_E0") || !a["base"].contains("epoch"))
    throw py::type_error("aided.base: expected a dict of C_B_E0 (3, 3) and epoch [s] (a BaseFrame's fields)");
  const py::dict base = py::reinterpret_borrow<py::dict>(a["base"]);
  const array_d C = checked(py::array::ensure(base["C_B_E0"], py::array::forcecast), "aided.base.C_B_E0", 3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.filter.frame.C_B_E0(i, j) = C.data()[3 * i + j];
  c.filter.frame.epoch = py::cast<double>(base["epoch"]);
  auto sensor = [&](const char* k, const sins::SensorErrorParams<S>& dflt) {
    if (a[k].is_none()) return dflt;
    try {
      return py::cast<sins::SensorErrorParams<double>>(a[k]).template cast<S>();
    } catch (const py::cast_error&) {
      throw py::type_error(std::string("aided.") + k + ": expected a SensorErrorParams or None");
    }
  };
  c.filter.imu = {sensor("gyro", truth_imu.gyro), sensor("accel", truth_imu.accel)};
  c.filter.sigma_position_B = vec3_field(a["sigma_position_B"], "aided.sigma_position_B").template cast<S>();
  c.filter.sigma_velocity_B = vec3_field(a["sigma_velocity_B"], "aided.sigma_velocity_B").template cast<S>();
  c.filter.sigma_attitude_B = vec3_field(a["sigma_attitude_B"], "aided.sigma_attitude_B").template cast<S>();
  c.filter.lever_arm_S = vec3_field(a["lever_arm_S"], "aided.lever_arm_S").template cast<S>();
  if (!a["chi2_gate"].is_none()) {
    // +inf switches a threshold off, so not `checked` (finite); NaN and <= 0 are refused by validate.
    const array_d g = require_float64(py::array::ensure(a["chi2_gate"], py::array::forcecast), "aided.chi2_gate");
    require_shape(g, "aided.chi2_gate", 6, -1);
    for (std::size_t d = 0; d < 6; ++d) c.filter.chi2_gate[d] = S(g.data()[d]);
  }
  const std::string gain = py::cast<std::string>(py::str(a["gain"]));
  if (gain == "per_realization") c.gain = sins::AidedGain::per_realization;
  else if (gain == "scheduled") c.gain = sins::AidedGain::scheduled;
  else throw py::value_error("aided.gain: must be 'per_realization' or 'scheduled', got '" + gain + "'");
  c.gnss = gnss_params_from_dict(a["gnss"], truth.t.front(), "gnss");
  const char* what = "";
  if (!is_ok(c.validate(&what))) {
    const std::string w = what;
    throw py::value_error((w.rfind("gnss.", 0) == 0 ? w : "aided." + w) + ": out of its domain");
  }
  return c;
}

}  // namespace sins_py
