// bindings/analysis/bind_covariance.cpp — the linear covariance analysis (include/sins/analysis/covariance.hpp,
// include/sins/analysis/error_budget.hpp). The Python-facing API (sins.covariance, sins.error_budget,
// result classes, tables and plots) is python/sins/budget.py; this file exposes the raw arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "alignment_arg.hpp"
#include "bind_common.hpp"
#include "sins/analysis/covariance.hpp"
#include "sins/analysis/error_budget.hpp"
#include "truth/truth_arg.hpp"

namespace sins_py {
namespace {

/// Fields of SensorErrorParams, settable from a mapping / attributes when the bound class
/// (bind_sensors.cpp) is not what was passed: vectors accept a scalar (all axes) or shape (3,).
void set_vec3(sins::Vec3<double>& dst, const py::handle& v, const std::string& name) {
  if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)) {
    dst.setConstant(py::cast<double>(v));
    return;
  }
  array_d a = checked(py::array::ensure(v, py::array::forcecast), name.c_str(), 3, -1);
  dst = row3(a, 0);
}

sins::SensorErrorParams<double> params_arg(const py::handle& obj, const char* name) {
  using P = sins::SensorErrorParams<double>;
  if (obj.is_none()) return P{};
  if (py::detail::get_type_info(typeid(P)) != nullptr && py::isinstance<P>(obj)) return py::cast<P>(obj);
  P p;
  const char* vec_fields[] = {"bias_sigma",          "white_noise_density", "rate_random_walk", "bias_instability_sigma",
                              "quantization",        "scale_factor",        "scale_factor_sigma"};
  const char* scalar_fields[] = {"bias_instability_time", "range", "misalignment_sigma", "g_sensitivity_sigma"};
  sins::Vec3<double>* vec_dst[] = {&p.bias_sigma,   &p.white_noise_density, &p.rate_random_walk, &p.bias_instability_sigma,
                                   &p.quantization, &p.scale_factor,        &p.scale_factor_sigma};
  double* scalar_dst[] = {&p.bias_instability_time, &p.range, &p.misalignment_sigma, &p.g_sensitivity_sigma};
  const bool is_map = py::isinstance<py::dict>(obj);
  auto get = [&](const char* key, py::object& out) {
    if (is_map) {
      py::dict d = py::reinterpret_borrow<py::dict>(obj);
      if (!d.contains(key)) return false;
      out = d[key];
      return true;
    }
    if (!py::hasattr(obj, key)) return false;
    out = obj.attr(key);
    return true;
  };
  if (is_map) {
    for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
      const std::string k = py::cast<std::string>(py::str(item.first));
      bool known = k == "misalignment" || k == "g_sensitivity";
      for (const char* f : vec_fields) known = known || k == f;
      for (const char* f : scalar_fields) known = known || k == f;
      if (!known) throw py::value_error(std::string(name) + ": unknown sensor parameter '" + k + "'");
    }
  } else if (!py::hasattr(obj, "bias_sigma")) {
    throw py::type_error(std::string(name) + ": expected SensorErrorParams or a dict of its fields, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  py::object v;
  for (std::size_t i = 0; i < 7; ++i)
    if (get(vec_fields[i], v)) set_vec3(*vec_dst[i], v, std::string(name) + "." + vec_fields[i]);
  for (std::size_t i = 0; i < 4; ++i)
    if (get(scalar_fields[i], v)) *scalar_dst[i] = py::cast<double>(v);
  for (const char* f : {"misalignment", "g_sensitivity"}) {
    if (!get(f, v)) continue;
    array_d a = checked(py::array::ensure(v, py::array::forcecast), (std::string(name) + "." + f).c_str(), 3, 3);
    sins::Mat3<double>& dst = f[0] == 'm' ? p.misalignment : p.g_sensitivity;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) dst(r, c) = a.data()[3 * r + c];
  }
  return p;
}

template <class S>
sins::TruthTrajectory<S> cast_truth(const sins::TruthTrajectory<double>& d) {
  sins::TruthTrajectory<S> t;
  t.dt = S(d.dt);
  const std::size_t n = d.size();
  t.t.resize(n);
  t.R_B.resize(n);
  t.V_B.resize(n);
  t.q_B_S.resize(n);
  t.omega_S.resize(n);
  t.f_S.resize(n);
  t.dtheta_S.resize(n - 1);
  t.dv_S.resize(n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    t.t[k] = S(d.t[k]);
    t.R_B[k] = d.R_B[k].cast<S>();
    t.V_B[k] = d.V_B[k].cast<S>();
    t.q_B_S[k] = d.q_B_S[k].cast<S>().normalized();
    t.omega_S[k] = d.omega_S[k].cast<S>();
    t.f_S[k] = d.f_S[k].cast<S>();
    if (k + 1 < n) {
      t.dtheta_S[k] = d.dtheta_S[k].cast<S>();
      t.dv_S[k] = d.dv_S[k].cast<S>();
    }
  }
  return t;
}

template <class S>
py::dict result_out(const sins::CovarianceResult<S>& r) {
  const auto n = py::ssize_t(r.size());
  py::dict d;
  array_d t = new_array(n, -1);
  py::array_t<std::int64_t> idx(std::vector<py::ssize_t>{n});
  for (py::ssize_t i = 0; i < n; ++i) {
    t.mutable_data()[i] = double(r.t[std::size_t(i)]);
    idx.mutable_data()[i] = std::int64_t(r.index[std::size_t(i)]);
  }
  d["t"] = t;
  d["index"] = idx;
  auto vec = [&](const std::vector<sins::Vec3<S>>& v) {
    array_d a = new_array(n, 3);
    double* p = a.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i)
      for (int j = 0; j < 3; ++j) p[3 * i + j] = double(v[std::size_t(i)][j]);
    return a;
  };
  d["sigma_R_B"] = vec(r.sigma_R_B);
  d["sigma_V_B"] = vec(r.sigma_V_B);
  d["sigma_phi_B"] = vec(r.sigma_phi_B);
  d["mean_R_B"] = vec(r.mean_R_B);
  d["mean_V_B"] = vec(r.mean_V_B);
  d["mean_phi_B"] = vec(r.mean_phi_B);
  if (!r.covariance.empty()) {
    array_d P(std::vector<py::ssize_t>{n, 9, 9});
    double* p = P.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i)
      for (int a = 0; a < 9; ++a)
        for (int b = 0; b < 9; ++b) p[81 * i + 9 * a + b] = double(r.covariance[std::size_t(i)](a, b));
    d["covariance"] = P;
  } else {
    d["covariance"] = py::none();
  }
  return d;
}

template <class S>
py::dict run(const sins::TruthTrajectory<double>& truth_d, const sins::ImuErrorParams<double>& imu_d,
             sins::TermMask mask, std::size_t stride, bool budget, bool gravity_gradient,
             const sins::GravityModel<double>& gm, bool store, const sins::InitialErrorParams<double>& init,
             const sins::AlignmentModel<double>& alignment) {
  sins::CovarianceConfig<S> cfg;
  cfg.init = init.cast<S>();
  cfg.alignment = alignment.cast<S>();
  cfg.terms = mask;
  cfg.output_stride = stride;
  cfg.gravity_gradient = gravity_gradient;
  cfg.gravity.kind = gm.kind;
  cfg.gravity.spin_axis_B = gm.spin_axis_B.cast<S>();
  cfg.store_covariance = store;
  sins::Status s;
  const char* what = "";
  sins::CovarianceResult<S> joint;
  sins::ErrorBudget<S> b;
  {
    py::gil_scoped_release release;
    if constexpr (std::is_same<S, double>::value) {
      const sins::ImuErrorParams<S>& imu = imu_d;
      s = budget ? sins::error_budget(truth_d, imu, cfg, &b, &what) : sins::propagate_covariance(truth_d, imu, cfg, &joint, &what);
    } else {
      const sins::TruthTrajectory<S> truth = cast_truth<S>(truth_d);
      const sins::ImuErrorParams<S> imu{imu_d.gyro.cast<S>(), imu_d.accel.cast<S>()};
      s = budget ? sins::error_budget(truth, imu, cfg, &b, &what) : sins::propagate_covariance(truth, imu, cfg, &joint, &what);
    }
  }
  if (!is_ok(s)) throw py::value_error(std::string(what && *what ? what : "covariance") + ": " + sins::to_string(s));
  if (!budget) return result_out(joint);
  py::dict d;
  py::list names, parts;
  for (std::size_t i = 0; i < b.terms.size(); ++i) {
    names.append(b.terms[i].name());
    parts.append(result_out(b.contribution[i]));
  }
  d["terms"] = names;
  d["contributions"] = parts;
  d["total"] = result_out(b.total);
  return d;
}

}  // namespace

void bind_covariance(py::module_& m) {
  m.def(
      "_covariance",
      [](const py::object& truth_obj, const py::object& gyro_obj, const py::object& accel_obj,
         const std::vector<std::string>& terms, std::size_t output_stride, bool budget, bool gravity_gradient,
         const std::string& gravity_model,
         const py::object& spin_obj, bool store_covariance, const std::string& scalar, const py::object& init_obj,
         const py::object& alignment_obj) {
        sins::TermMask mask;
        for (const auto& t : terms)
          if (!is_ok(mask.add(t.c_str())))
            throw py::value_error("terms: unknown error term '" + t + "' (see sins.term_names())");
        if ((mask.bits & ~(sins::covariance_terms().bits | sins::TermMask::init_bits())) != 0)
          throw py::value_error("terms: the quantization terms are not modelled by the covariance analysis");
        if (output_stride < 1) throw py::value_error("output_stride: must be >= 1");
        if (scalar != "double" && scalar != "float") throw py::value_error("scalar: must be 'double' or 'float'");
        const sins::SensorErrorParams<double> gyro = params_arg(gyro_obj, "gyro");
        const sins::SensorErrorParams<double> accel = params_arg(accel_obj, "accel");
        const char* what = nullptr;
        if (!is_ok(gyro.validate(&what))) throw py::value_error(std::string("gyro.") + what + ": out of range");
        if (!is_ok(accel.validate(&what))) throw py::value_error(std::string("accel.") + what + ": out of range");
        const sins::GravityModel<double> gm = gravity_model_arg(gravity_model, spin_obj);
        const sins::TruthTrajectory<double> truth = truth_arg(truth_obj);
        const sins::ImuErrorParams<double> imu{gyro, accel};
        const sins::InitialErrorParams<double> init = init_arg(init_obj);
        sins::TruthTrajectory<double> pad;
        const sins::AlignmentConfig ac = alignment_arg(alignment_obj, truth, gm, &pad);
        sins::AlignmentModel<double> model;
        if (!is_ok(sins::alignment_model(ac, truth, &model, &what))) throw py::value_error(std::string(what));
        if (scalar == "float")
          return run<float>(truth, imu, mask, output_stride, budget, gravity_gradient, gm, store_covariance, init, model);
        return run<double>(truth, imu, mask, output_stride, budget, gravity_gradient, gm, store_covariance, init, model);
      },
      py::arg("truth"), py::arg("gyro"), py::arg("accel"), py::arg("terms"), py::arg("output_stride") = 200,
      py::arg("budget") = false, py::arg("gravity_gradient") = true, py::arg("gravity_model") = "central",
      py::arg("spin_axis_B") = py::none(), py::arg("store_covariance") = false, py::arg("scalar") = "double",
      py::arg("init") = py::none(), py::arg("alignment") = py::none(),
      "Low-level linear covariance analysis (GIL released). budget=False: the joint propagation of\n"
      "all the terms (dict t, index, sigma_/mean_ R_B, V_B, phi_B of shape (n_out, 3), covariance\n"
      "(n_out, 9, 9) or None); budget=True: dict terms, contributions (one such dict per term),\n"
      "total (RSS). Use sins.covariance() / sins.error_budget() instead.");
}

}  // namespace sins_py
