// bindings/analysis/log_arg.hpp — the recorded-log arguments shared by the replay bindings
// (bind_replay.cpp: _replay; bind_aided_replay.cpp: _aided_replay): the samples, the initial
// geodetic state at t[0], the IMU mount, the gravity model, and the frame written back. Every check
// raises ValueError naming the argument before any work.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>
#include <vector>

#include "bind_common.hpp"
#include "sins/sins.hpp"

namespace sins_py {

/// A recorded log as the replay loops take it (analysis/replay.hpp, aided_replay.hpp).
struct LogArg {
  array_d t, a, b;      ///< t (n,) [s]; a, b (n, 3): increments (Δθ, Δv) or rates (ω, f), IMU axes
  bool increments{true};
  sins::EarthState<double> e0;                          ///< geodetic state at t[0]
  sins::Quat<double> q_S_I{sins::Quat<double>::Identity()};  ///< mount, IMU → body
};

/// The log's arguments, checked: n ≥ 2 samples and (n, 3) sensor arrays named by the input kind,
/// finite lat/lon/height/max_dt (max_dt > 0), |lat| ≤ π/2, coning_samples 1…4, a unit mount quaternion.
inline LogArg log_arg(const py::object& t_o, const py::object& a_o, const py::object& b_o, bool increments,
                      double lat, double lon, double height, const py::object& v_o, const py::object& rpy_o,
                      const py::object& mount_o, int coning, double max_dt) {
  LogArg L;
  L.t = checked(t_o, "t", -1, -1);
  const py::ssize_t n = L.t.shape(0);
  if (n < 2) throw py::value_error("t: the log needs at least 2 samples, got " + std::to_string(n));
  L.a = checked(a_o, increments ? "dtheta" : "gyro", n, 3);
  L.b = checked(b_o, increments ? "dv" : "accel", n, 3);
  L.increments = increments;
  const array_d v = checked(v_o, "v_ned", 3, -1), r = checked(rpy_o, "rpy", 3, -1);
  checked_scalar(lat, "lat"), checked_scalar(lon, "lon"), checked_scalar(height, "height");
  checked_scalar(max_dt, "max_dt", true);
  if (!(std::abs(lat) <= sins::Constants<double>::pi() / 2))
    throw py::value_error("lat: " + std::to_string(lat) + " rad is outside [-pi/2, pi/2]");
  if (coning < 1 || coning > 4) throw py::value_error("coning_samples: must be 1, 2, 3 or 4");
  if (!mount_o.is_none()) {
    const array_d mq = checked(mount_o, "mount", 4, -1);
    L.q_S_I = sins::Quat<double>(mq.data()[0], mq.data()[1], mq.data()[2], mq.data()[3]);
    if (!sins::is_unit_quaternion(L.q_S_I)) throw py::value_error("mount: must be a unit quaternion (w, x, y, z)");
  }
  L.e0.position = {lat, lon, height};
  L.e0.v_ned = row3(v, 0);
  const sins::Vec3<double> rr = row3(r, 0);
  L.e0.rpy = {rr[0], rr[1], rr[2]};
  return L;
}

/// The gravity model by name into g (its spin axis from the frame), or ValueError.
template <class T>
void set_gravity(const std::string& name, const sins::BaseFrame<double>& frame, sins::GravityModel<T>* g) {
  if (!sins::gravity_kind_from_string(name.c_str(), &g->kind))
    throw py::value_error("gravity: expected 'central', 'j2' or 'wgs84', got '" + name + "'");
  g->spin_axis_B = frame.spin_axis_B().template cast<T>();
}

/// The frame the replay ran in, for the Python side: spin_axis_B (3,) and C_B_E0 (3, 3).
inline void write_frame(const sins::BaseFrame<double>& frame, py::dict* d) {
  array_d u = new_array(3, -1);
  for (int i = 0; i < 3; ++i) u.mutable_data()[i] = frame.spin_axis_B()[i];
  (*d)["spin_axis_B"] = u;
  array_d C = array_d(std::vector<py::ssize_t>{3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C.mutable_data()[3 * r + c] = frame.C_B_E0(r, c);
  (*d)["C_B_E0"] = C;
}

}  // namespace sins_py
