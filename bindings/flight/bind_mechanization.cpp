// bindings/flight/bind_mechanization.cpp — quaternion/Euler helpers, gravity and the SINS mechanization.
// Quaternions cross the boundary as (4,) / (N, 4) float64 arrays in (w, x, y, z) order.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <string>

#include "bind_common.hpp"
#include "sins/sins.hpp"

namespace sins_py {
namespace {

using Vd = sins::Vec3<double>;
using Qd = sins::Quat<double>;

Vd vec3_arg(const py::handle& obj, const char* name) {
  array_d a = checked(obj, name, 3, -1);
  return {a.data()[0], a.data()[1], a.data()[2]};
}

Qd quat_arg(const py::handle& obj, const char* name, bool require_unit = true) {
  array_d a = checked(obj, name, 4, -1);
  const Qd q(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
  if (require_unit && !sins::is_unit_quaternion(q))
    throw py::value_error(std::string(name) + ": must be a unit quaternion (w, x, y, z); |q|^2 = " +
                          std::to_string(q.squaredNorm()));
  return q;
}

array_d quat_out(const Qd& q) {
  array_d a = new_array(4, -1);
  a.mutable_data()[0] = q.w();
  a.mutable_data()[1] = q.x();
  a.mutable_data()[2] = q.y();
  a.mutable_data()[3] = q.z();
  return a;
}

void raise_status(sins::Status s, const std::string& where) {
  throw py::value_error(where + ": " + sins::to_string(s));
}

// Integrates a whole array in C++ (GIL released); all validation happens before any work so
// that an error leaves no partial output.
template <class S>
py::dict integrate(bool increments, const array_d& a, const array_d& b, double dt, const Qd& q0, const Vd& V0,
                   const Vd& R0, double t0, int coning, bool gravity_on, const sins::GravityModel<double>& g,
                   const char* name_a, const char* name_b) {
  const py::ssize_t n = a.shape(0);
  sins::MechanizationConfig<S> cfg;
  cfg.coning_samples = increments ? coning : 1;
  cfg.gravity_on = gravity_on;
  cfg.gravity = g;  // gravity is computed in double (the navigation scalar)
  sins::Mechanization<S> m(cfg);
  // scalar "float": float IMU samples and per-sample arithmetic, double state (docs/float_flight.md).
  const typename sins::Mechanization<S>::State x0{t0, q0.normalized(), V0, R0};
  sins::Status s = m.initialize(x0);
  if (!is_ok(s)) raise_status(s, "initial state");
  py::ssize_t n_out;
  if (increments) {
    if (n % coning != 0)
      throw py::value_error(std::string(name_a) + ": the number of samples (" + std::to_string(n) +
                            ") must be a multiple of coning_samples (" + std::to_string(coning) + ")");
    n_out = n / coning + 1;
  } else {
    if (n < 1) throw py::value_error(std::string(name_a) + ": needs at least one sample");
    n_out = n;
  }
  array_d t = new_array(n_out, -1), q = new_array(n_out, 4), V = new_array(n_out, 3), R = new_array(n_out, 3);
  double *pt = t.mutable_data(), *pq = q.mutable_data(), *pV = V.mutable_data(), *pR = R.mutable_data();
  const double *pa = a.data(), *pb = b.data();
  py::ssize_t failed_at = -1;
  {
    py::gil_scoped_release release;
    auto store = [&](py::ssize_t j) {
      const auto& x = m.state();
      pt[j] = double(x.t);
      pq[4 * j] = double(x.q_B_S.w());
      pq[4 * j + 1] = double(x.q_B_S.x());
      pq[4 * j + 2] = double(x.q_B_S.y());
      pq[4 * j + 3] = double(x.q_B_S.z());
      for (int i = 0; i < 3; ++i) {
        pV[3 * j + i] = double(x.V_B[i]);
        pR[3 * j + i] = double(x.R_B[i]);
      }
    };
    store(0);
    auto v3 = [](const double* p) { return sins::Vec3<S>(S(p[0]), S(p[1]), S(p[2])); };
    py::ssize_t j = 1;
    if (increments) {
      for (py::ssize_t k = 0; k < n; ++k) {
        s = m.step_increment(v3(pa + 3 * k), v3(pb + 3 * k), dt);
        if (!is_ok(s)) {
          failed_at = k;
          break;
        }
        if (m.pending_samples() == 0) store(j++);
      }
    } else {
      for (py::ssize_t k = 0; k + 1 < n; ++k) {
        s = m.step_rates(v3(pa + 3 * k), v3(pb + 3 * k), v3(pa + 3 * k + 3), v3(pb + 3 * k + 3), dt);
        if (!is_ok(s)) {
          failed_at = k;
          break;
        }
        store(j++);
      }
    }
  }
  if (failed_at >= 0) raise_status(s, "step " + std::to_string(failed_at));
  py::dict out;
  out["t"] = t;
  out["q_B_S"] = q;
  out["V_B"] = V;
  out["R_B"] = R;
  return out;
}

py::dict integrate_entry(bool increments, const py::object& a_obj, const py::object& b_obj, double dt,
                         const py::object& q0, const py::object& V0, const py::object& R0, double t0, int coning,
                         bool gravity_on, const std::string& gravity_model, const py::object& spin_axis_B,
                         const std::string& scalar) {
  const char* na = increments ? "dtheta_S" : "omega_S";
  const char* nb = increments ? "dv_S" : "f_S";
  array_d a = checked(a_obj, na, -1, 3);
  array_d b = checked(b_obj, nb, a.shape(0), 3);
  checked_scalar(dt, "dt", true);
  if (!(dt <= sins::MechanizationConfig<double>{}.max_dt)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "dt: must be at most %g s (MechanizationConfig::max_dt: no strapdown IMU samples slower); got %g",
                  sins::MechanizationConfig<double>{}.max_dt, dt);
    throw py::value_error(msg);
  }
  checked_scalar(t0, "t0");
  if (coning < 1 || coning > 4) throw py::value_error("coning_samples: must be 1, 2, 3 or 4");
  if (scalar != "double" && scalar != "float") throw py::value_error("scalar: must be 'double' or 'float'");
  const Qd q = quat_arg(q0, "q0_B_S");
  const Vd v = vec3_arg(V0, "V0_B"), r = vec3_arg(R0, "R0_B");
  if (gravity_on && !(r.norm() > 0)) throw py::value_error("R0_B: must be non-zero when gravity is on");
  const auto g = gravity_model_arg(gravity_model, spin_axis_B);
  if (scalar == "float") return integrate<float>(increments, a, b, dt, q, v, r, t0, coning, gravity_on, g, na, nb);
  return integrate<double>(increments, a, b, dt, q, v, r, t0, coning, gravity_on, g, na, nb);
}

}  // namespace

void bind_mechanization(py::module_& m) {
  py::enum_<sins::Status>(m, "Status", "Status returned by every per-step call (ok = success).")
      .value("ok", sins::Status::ok)
      .value("non_finite_input", sins::Status::non_finite_input)
      .value("bad_time_step", sins::Status::bad_time_step)
      .value("time_not_increasing", sins::Status::time_not_increasing)
      .value("degenerate_quaternion", sins::Status::degenerate_quaternion)
      .value("non_finite_result", sins::Status::non_finite_result)
      .value("bad_parameter", sins::Status::bad_parameter)
      .value("size_mismatch", sins::Status::size_mismatch)
      .value("cancelled", sins::Status::cancelled)
      .value("worker_failed", sins::Status::worker_failed)
      .value("too_large", sins::Status::too_large)
      .value("measurement_rejected", sins::Status::measurement_rejected)
      .value("out_of_sequence", sins::Status::out_of_sequence)
      .value("not_positive_definite", sins::Status::not_positive_definite);

  py::dict c;
  c["mu"] = sins::Constants<double>::mu();
  c["earth_radius"] = sins::Constants<double>::earth_radius();
  c["j2"] = sins::Constants<double>::j2();
  c["earth_rate"] = sins::Constants<double>::earth_rate();
  c["g0"] = sins::Constants<double>::g0();
  m.attr("constants") = c;

  m.def("quat_from_rotation_vector", [](const py::object& phi) { return quat_out(sins::quat_from_rotation_vector(vec3_arg(phi, "phi"))); },
        py::arg("phi"),
        "exp map: rotation vector phi (3,) [rad] -> unit quaternion (4,) (w, x, y, z); Taylor branch below 1e-2 rad.");
  m.def("rotation_vector_from_quat", [](const py::object& q) { return vec_out(sins::rotation_vector_from_quat(quat_arg(q, "q"))); },
        py::arg("q"), "log map: unit quaternion (4,) (w, x, y, z) -> rotation vector (3,) [rad], |phi| <= pi.");
  m.def("quat_from_euler",
        [](double pitch, double yaw, double roll) {
          checked_scalar(pitch, "pitch");
          checked_scalar(yaw, "yaw");
          checked_scalar(roll, "roll");
          return quat_out(sins::quat_from_euler<double>({pitch, yaw, roll}));
        },
        py::arg("pitch"), py::arg("yaw"), py::arg("roll"),
        "q_B_S (4,) from pitch, yaw, roll [rad]; sequence base->body z(pitch), y(yaw), x(roll).");
  m.def("euler_from_quat",
        [](const py::object& q) {
          const auto e = sins::euler_from_quat(quat_arg(q, "q_B_S"));
          return py::make_tuple(e.pitch, e.yaw, e.roll);
        },
        py::arg("q_B_S"), "(pitch, yaw, roll) [rad] from q_B_S; at gimbal lock roll = 0.");
  m.def("attitude_error_B",
        [](const py::object& q_true, const py::object& q_hat) {
          return vec_out(sins::attitude_error_B(quat_arg(q_true, "q_true"), quat_arg(q_hat, "q_hat")));
        },
        py::arg("q_true"), py::arg("q_hat"),
        "Small rotation phi_B [rad] from computed to true attitude: C_hat = (I - [phi_B x]) C, phi_B = log(q_true * conj(q_hat)).");
  m.def("gravity_B",
        [](const py::object& R_obj, const std::string& gravity_model, const py::object& spin_axis_B) {
          array_d R = checked(R_obj, "R_B", -1, 3);
          const auto g = gravity_model_arg(gravity_model, spin_axis_B);
          array_d out = new_array(R.shape(0), 3);
          for (py::ssize_t i = 0; i < R.shape(0); ++i) {
            const Vd r = row3(R, i);
            if (!(r.norm() > 0)) throw py::value_error("R_B: row " + std::to_string(i) + " is the zero vector");
          }
          for (py::ssize_t i = 0; i < R.shape(0); ++i) {
            const Vd a = g.acceleration_B(row3(R, i));
            for (int k = 0; k < 3; ++k) out.mutable_data()[3 * i + k] = a[k];
          }
          return out;
        },
        py::arg("R_B"), py::arg("gravity_model") = "central", py::arg("spin_axis_B") = py::none(),
        "Gravitational acceleration g_B [m/s^2], shape (N, 3), at positions R_B (N, 3) [m]; gravity_model 'central', "
        "'j2' or 'wgs84' (J2 + the normal-ellipsoid J4, J6, J8); j2/wgs84 need spin_axis_B (3,) (no default).");
  m.def("gravity_gradient_B",
        [](const py::object& R_obj, const std::string& gravity_model, const py::object& spin_axis_B) {
          array_d R = checked(R_obj, "R_B", -1, 3);
          const auto g = gravity_model_arg(gravity_model, spin_axis_B);
          for (py::ssize_t i = 0; i < R.shape(0); ++i)
            if (!(row3(R, i).norm() > 0)) throw py::value_error("R_B: row " + std::to_string(i) + " is the zero vector");
          array_d out(std::vector<py::ssize_t>{R.shape(0), 3, 3});
          for (py::ssize_t i = 0; i < R.shape(0); ++i) {
            const sins::Mat3<double> G = sins::detail::gravity_gradient_B(g, row3(R, i));
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c) out.mutable_data()[9 * i + 3 * r + c] = G(r, c);
          }
          return out;
        },
        py::arg("R_B"), py::arg("gravity_model") = "central", py::arg("spin_axis_B") = py::none(),
        "Gravity gradient dg/dR [1/s^2], shape (N, 3, 3), of the named model at R_B (N, 3) [m] (covariance analysis).");

  const char* common_doc = R"doc(
    dt : float, sample period T0 [s], 0 < dt <= 1 (MechanizationConfig::max_dt).
    q0_B_S : (4,) float64, initial attitude (w, x, y, z), unit.
    V0_B, R0_B : (3,) float64, initial inertial velocity [m/s] and position [m].
    t0 : float, initial time [s].
    gravity : bool, central gravity on (default) or g = 0.
    gravity_model : 'central' (default), 'j2' or 'wgs84'; j2/wgs84 need spin_axis_B (3,), no default.
    scalar : 'double' (default) or 'float': the flight build, float IMU samples and per-sample
             arithmetic (coning/sculling sums) with a double navigation state (docs/float_flight.md).

    Returns
    -------
    dict with t (M,), q_B_S (M, 4) (w, x, y, z), V_B (M, 3), R_B (M, 3); row 0 is the initial state.

    Raises
    ------
    TypeError for non-float64 arrays; ValueError naming the argument for wrong shapes, non-finite
    values, dt <= 0, a non-unit quaternion, or a failing step (no partial output).)doc";
  m.def("integrate_increments",
        [](const py::object& a, const py::object& b, double dt, const py::object& q0, const py::object& V0,
           const py::object& R0, double t0, int coning, bool gravity, const std::string& gm, const py::object& spin,
           const std::string& scalar) {
          return integrate_entry(true, a, b, dt, q0, V0, R0, t0, coning, gravity, gm, spin, scalar);
        },
        py::arg("dtheta_S"), py::arg("dv_S"), py::arg("dt"), py::arg("q0_B_S"), py::arg("V0_B"), py::arg("R0_B"),
        py::arg("t0") = 0.0, py::arg("coning_samples") = 2, py::arg("gravity") = true, py::arg("gravity_model") = "central",
        py::arg("spin_axis_B") = py::none(), py::arg("scalar") = "double",
        (std::string("Run the increment-form SINS over whole arrays (GIL released).\n\n    dtheta_S, dv_S : (N, 3) float64, "
                     "angle [rad] and velocity [m/s] increments per sample; N a multiple of coning_samples.\n"
                     "    coning_samples : 1..4, subsamples per update (Ignagni coning + sculling); M = N / coning_samples + 1.\n") +
         common_doc)
            .c_str());
  m.def("integrate_rates",
        [](const py::object& a, const py::object& b, double dt, const py::object& q0, const py::object& V0,
           const py::object& R0, double t0, bool gravity, const std::string& gm, const py::object& spin,
           const std::string& scalar) {
          return integrate_entry(false, a, b, dt, q0, V0, R0, t0, 1, gravity, gm, spin, scalar);
        },
        py::arg("omega_S"), py::arg("f_S"), py::arg("dt"), py::arg("q0_B_S"), py::arg("V0_B"), py::arg("R0_B"),
        py::arg("t0") = 0.0, py::arg("gravity") = true, py::arg("gravity_model") = "central", py::arg("spin_axis_B") = py::none(),
        py::arg("scalar") = "double",
        (std::string("Run the rate-form SINS (seed eq. 11, RK4, |q| renormalised after each step) over whole arrays.\n\n"
                     "    omega_S, f_S : (N, 3) float64, body rate [rad/s] and specific force [m/s^2] at the N sample times; M = N.\n") +
         common_doc)
            .c_str());
}

}  // namespace sins_py
