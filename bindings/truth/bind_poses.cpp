// bindings/truth/bind_poses.cpp — a truth from the user's own poses or waypoints
// (sins/truth/pose_spline.hpp, truth_from_poses.hpp, waypoints.hpp). Errors raise ValueError
// "<field>: row <i>: <reason>" (row 0-based, the C++ FitDiagnostic); quaternions (w, x, y, z).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "bind_common.hpp"
#include "sins/truth/pose_spline.hpp"
#include "sins/truth/truth_from_poses.hpp"
#include "sins/truth/waypoints.hpp"
#include "truth_arg.hpp"

namespace sins_py {
namespace {

using Vd = sins::Vec3<double>;
using Qd = sins::Quat<double>;
using Spline = sins::PoseSpline<double>;

[[noreturn]] void raise_fit(sins::Status st, const sins::FitDiagnostic& d) {
  std::string msg = std::string(*d.field ? d.field : "poses") + ": ";
  if (d.row != sins::FitDiagnostic::npos) msg += "row " + std::to_string(d.row) + ": ";
  msg += *d.message ? d.message : sins::to_string(st);
  throw py::value_error(msg);
}

// Arrays without the finite check: the C++ fit names the row of a NaN itself.
array_d shaped(const py::handle& obj, const char* name, py::ssize_t rows, py::ssize_t cols) {
  array_d a = require_float64(obj, name);
  require_shape(a, name, rows, cols);
  return a;
}

struct Poses {
  std::vector<double> t;
  std::vector<Vd> R;
  std::vector<Qd> q;
};

Poses poses_arg(const py::object& t_o, const py::object& R_o, const py::object& q_o) {
  array_d t = shaped(t_o, "t", -1, -1);
  const py::ssize_t n = t.shape(0);
  array_d R = shaped(R_o, "R_B", n, 3);
  Poses p;
  p.t.assign(t.data(), t.data() + n);
  for (py::ssize_t i = 0; i < n; ++i) p.R.push_back(row3(R, i));
  if (!q_o.is_none()) {
    array_d q = shaped(q_o, "q_B_S", n, 4);
    for (py::ssize_t i = 0; i < n; ++i) {
      const double* r = q.data() + 4 * i;
      p.q.emplace_back(r[0], r[1], r[2], r[3]);
    }
  }
  return p;
}

array_d times_1d(const py::object& t_o) {
  py::object a = py::module_::import("numpy").attr("atleast_1d")(
      py::module_::import("numpy").attr("asarray")(t_o, py::arg("dtype") = "float64"));
  return checked(a, "t", -1, -1);
}

py::dict with_gravity(py::dict d, const sins::GravityModel<double>& g, const py::object& spin_axis_B) {
  d["gravity_model"] = sins::to_string(g.kind);
  if (spin_axis_B.is_none())
    d["spin_axis_B"] = py::none();
  else {
    array_d a = new_array(3, -1);
    put3(a, 0, g.spin_axis_B);
    d["spin_axis_B"] = a;
  }
  return d;
}

py::dict sample_truth(const Spline& s, double imu_rate, const std::string& gravity_model, const py::object& spin_axis_B) {
  const auto g = gravity_model_arg(gravity_model, spin_axis_B, "gravity");
  sins::TruthTrajectory<double> tr;
  sins::FitDiagnostic d;
  sins::Status st;
  {
    py::gil_scoped_release release;
    st = sins::truth_from_spline(s, g, imu_rate, &tr, &d);
  }
  if (st != sins::Status::ok) raise_fit(st, d);
  return with_gravity(truth_dict(tr), g, spin_axis_B);
}

}  // namespace

void bind_poses(py::module_& m) {
  py::class_<Spline>(m, "PoseSpline", R"doc(
Smooth interpolant of a pose history (C++ sins::PoseSpline<double>, truth/pose_spline.hpp): the
not-a-knot quintic spline through R_B (C4) and the normalised quintic spline through the
sign-aligned quaternions q_B_S (C4 on SO(3)); omega_S is its exact derivative
2 Im(conj(p) p')/|p|^2. Build with PoseSpline.fit(t, R_B, q_B_S) or waypoint_spline(...).
)doc")
      .def_static(
          "fit",
          [](const py::object& t, const py::object& R_B, const py::object& q_B_S) {
            Poses p = poses_arg(t, R_B, q_B_S);
            Spline s;
            sins::FitDiagnostic d;
            sins::Status st;
            {
              py::gil_scoped_release release;
              st = sins::fit_pose_spline(p.t, p.R, p.q, &s, &d);
            }
            if (st != sins::Status::ok) raise_fit(st, d);
            return s;
          },
          py::arg("t"), py::arg("R_B"), py::arg("q_B_S"),
          "Fit through t (n,) [s] strictly increasing, R_B (n, 3) [m] Earth-centred base frame, q_B_S (n, 4) "
          "(w, x, y, z), n >= 6. ValueError '<field>: row <i>: <reason>' on bad input.")
      .def_property_readonly("begin_time", &Spline::begin_time, "first sample time [s]")
      .def_property_readonly("end_time", &Spline::end_time, "last sample time [s]")
      .def_property_readonly(
          "sample_times",
          [](const Spline& s) {
            array_d a = new_array(py::ssize_t(s.position.size()), -1);
            for (std::size_t i = 0; i < s.position.size(); ++i) a.mutable_data()[py::ssize_t(i)] = s.position.knots[i];
            return a;
          },
          "the position curve's sample (knot) times [s]")
      .def(
          "evaluate",
          [](const Spline& s, const py::object& t_o) {
            array_d t = times_1d(t_o);
            const py::ssize_t n = t.shape(0);
            for (py::ssize_t i = 0; i < n; ++i)
              if (!(t.data()[i] >= s.begin_time() && t.data()[i] <= s.end_time()))
                throw py::value_error("t: [" + std::to_string(i) + "] = " + std::to_string(t.data()[i]) +
                                      " is outside the spline's span [" + std::to_string(s.begin_time()) + ", " +
                                      std::to_string(s.end_time()) + "]");
            array_d R = new_array(n, 3), V = new_array(n, 3), A = new_array(n, 3), q = new_array(n, 4),
                    w = new_array(n, 3);
            for (py::ssize_t i = 0; i < n; ++i) {
              const auto e = s.evaluate(t.data()[i]);
              put3(R, i, e.R_B), put3(V, i, e.V_B), put3(A, i, e.A_B), put4(q, i, e.q_B_S), put3(w, i, e.omega_S);
            }
            py::dict d;
            d["R_B"] = R, d["V_B"] = V, d["A_B"] = A, d["q_B_S"] = q, d["omega_S"] = w;
            return d;
          },
          py::arg("t"),
          "dict R_B, V_B, A_B (N, 3) [m, m/s, m/s^2] (position and its exact derivatives), q_B_S (N, 4), "
          "omega_S (N, 3) [rad/s] at times t (N,) inside [begin_time, end_time].");

  m.def(
      "truth_from_spline",
      [](const Spline& s, double imu_rate, const std::string& gravity, const py::object& spin_axis_B) {
        return sample_truth(s, imu_rate, gravity, spin_axis_B);
      },
      py::arg("spline"), py::arg("imu_rate"), py::arg("gravity") = "central", py::arg("spin_axis_B") = py::none(),
      R"doc(
Error-free IMU output of a PoseSpline sampled at imu_rate [Hz] from its first time
(truth/truth_from_poses.hpp): the dict of launch_vehicle_truth (t, dt, R_B, V_B, q_B_S, omega_S,
f_S, euler, dtheta_S, dv_S) plus gravity_model and spin_axis_B. f_S = C_S_B (A_B - g(R_B));
dtheta_S, dv_S are the integrals of omega_S, f_S over each sample (8-point Gauss-Legendre on
every polynomial piece). GIL released.
)doc");

  m.def(
      "truth_from_poses",
      [](const py::object& t, const py::object& R_B, const py::object& q_B_S, double imu_rate,
         const std::string& gravity, const py::object& spin_axis_B) {
        const auto g = gravity_model_arg(gravity, spin_axis_B, "gravity");
        Poses p = poses_arg(t, R_B, q_B_S);
        sins::TruthTrajectory<double> tr;
        sins::FitDiagnostic d;
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::truth_from_poses(p.t, p.R, p.q, g, imu_rate, &tr, &d);
        }
        if (st != sins::Status::ok) raise_fit(st, d);
        return with_gravity(truth_dict(tr), g, spin_axis_B);
      },
      py::arg("t"), py::arg("R_B"), py::arg("q_B_S"), py::arg("imu_rate"), py::arg("gravity") = "central",
      py::arg("spin_axis_B") = py::none(),
      "PoseSpline.fit then truth_from_spline in one call (the C++ sins::truth_from_poses).");

  m.def(
      "waypoint_spline",
      [](const py::object& t, const py::object& R_B, const py::object& q_B_S, const std::string& gravity,
         const py::object& spin_axis_B, const py::object& earth_rate_B, double attitude_rate, double min_speed) {
        sins::WaypointOptions opt;
        opt.gravity = gravity_model_arg(gravity, spin_axis_B, "gravity");
        if (!earth_rate_B.is_none()) {
          array_d w = checked(earth_rate_B, "earth_rate_B", 3, -1);
          opt.earth_rate_B = Vd(w.data()[0], w.data()[1], w.data()[2]);
        }
        opt.attitude_rate = attitude_rate;
        opt.min_speed = min_speed;
        Poses p = poses_arg(t, R_B, q_B_S);
        Spline s;
        sins::FitDiagnostic d;
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::waypoint_spline(p.t, p.R, q_B_S.is_none() ? nullptr : &p.q, opt, &s, &d);
        }
        if (st != sins::Status::ok) raise_fit(st, d);
        return s;
      },
      py::arg("t"), py::arg("R_B"), py::arg("q_B_S") = py::none(), py::arg("gravity") = "central",
      py::arg("spin_axis_B") = py::none(), py::arg("earth_rate_B") = py::none(), py::arg("attitude_rate") = 100.0,
      py::arg("min_speed") = 1.0, R"doc(
PoseSpline through timed waypoints (truth/waypoints.hpp): the spline of degree min(5, n - 1)
through R_B (n >= 2); attitude q_B_S given, or (None) derived at attitude_rate [Hz]: body x along
the Earth-relative velocity V_B - earth_rate_B x R_B, z along minus the specific force normal to
it (coordinated turn, forward-right-down body axes). min_speed [m/s]: least speed for it.
)doc");
}

}  // namespace sins_py
