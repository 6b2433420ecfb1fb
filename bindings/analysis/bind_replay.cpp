// bindings/analysis/bind_replay.cpp — the replay loop (analysis/replay.hpp) over numpy arrays,
// GIL released; the Python front end (sins.replay, python -m sins replay) validates the log first.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include "log_arg.hpp"
#include "bind_common.hpp"
#include "sins/sins.hpp"

namespace sins_py {
namespace {

template <class S>
py::dict run(const LogArg& L, const std::string& gravity_model, int coning, double max_dt, bool convert) {
  const array_d& t = L.t;
  const bool increments = L.increments;
  const py::ssize_t n = t.shape(0);
  sins::ReplayConfig<S> cfg;
  cfg.increments = increments;
  cfg.frame = sins::BaseFrame<double>::at_site(L.e0.position.lat, L.e0.position.lon, 0.0, t.data()[0]);
  cfg.C_S_I = L.q_S_I.toRotationMatrix();
  cfg.mechanization.coning_samples = increments ? coning : 1;
  cfg.mechanization.max_dt = max_dt;  // navigation scalar (double)
  set_gravity(gravity_model, cfg.frame, &cfg.mechanization.gravity);  // spin axis from the frame, always
  sins::NavState<double> x0;
  sins::base_from_earth(cfg.frame, L.e0, t.data()[0], &x0.R_B, &x0.V_B, &x0.q_B_S);
  const py::ssize_t rows = py::ssize_t(sins::replay_output_rows(increments, cfg.mechanization.coning_samples, std::size_t(n)));
  array_d to = new_array(rows, -1), R = new_array(rows, 3), V = new_array(rows, 3), q = new_array(rows, 4);
  array_d lat = new_array(rows, -1), lon = new_array(rows, -1), h = new_array(rows, -1);
  array_d v = new_array(rows, 3), rpy = new_array(rows, 3);
  sins::ReplayOutputs o;
  o.t = to.mutable_data(), o.R_B = R.mutable_data(), o.V_B = V.mutable_data(), o.q_B_S = q.mutable_data();
  if (convert) {
    o.lat = lat.mutable_data(), o.lon = lon.mutable_data(), o.height = h.mutable_data();
    o.v_ned = v.mutable_data(), o.rpy = rpy.mutable_data();
  }
  std::size_t written = 0, failed = 0, unused = 0;
  sins::Status s;
  {
    py::gil_scoped_release release;
    s = sins::replay(cfg, x0, t.data(), L.a.data(), L.b.data(), std::size_t(n), o, &written, &failed, &unused);
  }
  if (!is_ok(s)) {
    if (failed > 0)
      throw py::value_error("sample " + std::to_string(failed) + " (t = " + std::to_string(t.data()[failed]) +
                            " s): " + sins::to_string(s));
    throw py::value_error(std::string("replay configuration: ") + sins::to_string(s));
  }
  py::dict d;
  d["t"] = to, d["R_B"] = R, d["V_B"] = V, d["q_B_S"] = q;
  if (convert) d["lat"] = lat, d["lon"] = lon, d["height"] = h, d["v_ned"] = v, d["rpy"] = rpy;
  d["unused_samples"] = unused;
  write_frame(cfg.frame, &d);
  return d;
}

}  // namespace

void bind_replay(py::module_& m) {
  m.def(
      "_replay",
      [](const py::object& t_o, const py::object& a_o, const py::object& b_o, bool increments, double lat, double lon,
         double height, const py::object& v_o, const py::object& rpy_o, const py::object& mount_o,
         const std::string& gravity_model, int coning, double max_dt, const std::string& scalar, bool convert) {
        const LogArg L = log_arg(t_o, a_o, b_o, increments, lat, lon, height, v_o, rpy_o, mount_o, coning, max_dt);
        if (scalar != "double" && scalar != "float") throw py::value_error("scalar: must be 'double' or 'float'");
        if (scalar == "float") return run<float>(L, gravity_model, coning, max_dt, convert);
        return run<double>(L, gravity_model, coning, max_dt, convert);
      },
      py::arg("t"), py::arg("a"), py::arg("b"), py::arg("increments"), py::arg("lat"), py::arg("lon"),
      py::arg("height"), py::arg("v_ned"), py::arg("rpy"), py::arg("mount") = py::none(),
      py::arg("gravity") = "wgs84", py::arg("coning_samples") = 1, py::arg("max_dt") = 1.0,
      py::arg("scalar") = "double", py::arg("convert") = true,
      "Low-level replay (GIL released): t (n,) [s]; a, b (n, 3) increments (dtheta [rad], dv [m/s]) or rates\n"
      "(gyro [rad/s], accel [m/s^2]) in IMU axes; initial geodetic lat, lon [rad], height [m], v_ned (3,) [m/s],\n"
      "rpy (3,) [rad] at t[0]; mount q_S_I (4,) IMU -> body. Returns t, R_B, V_B, q_B_S and (convert) lat, lon,\n"
      "height, v_ned, rpy on the output rows (analysis/replay.hpp). Use sins.replay() instead.");
}

}  // namespace sins_py
