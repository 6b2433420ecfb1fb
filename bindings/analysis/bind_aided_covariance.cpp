// bindings/analysis/bind_aided_covariance.cpp — the linear covariance analysis of the GNSS-aided
// system and its per-term budget (analysis/aided_covariance.hpp, aided_budget.hpp): the filter's P
// and the true Σ of the 15-state filter along a truth, GIL released. The Python API is
// sins.budget.aided_covariance.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "aiding_arg.hpp"
#include "alignment_arg.hpp"
#include "bind_common.hpp"
#include "sins/analysis/aided_budget.hpp"
#include "sins/analysis/aided_covariance.hpp"
#include "sins/analysis/error_terms.hpp"
#include "truth/truth_arg.hpp"

namespace sins_py {
namespace {

using Matrix15 = Eigen::Matrix<double, 15, 15>;

/// (n, 15, 15) from n matrices.
py::array_t<double> stack(const std::vector<Matrix15>& ms) {
  py::array_t<double> a(std::vector<py::ssize_t>{py::ssize_t(ms.size()), 15, 15});
  double* p = a.mutable_data();
  for (const Matrix15& m : ms)
    for (int i = 0; i < 15; ++i)
      for (int j = 0; j < 15; ++j) *p++ = m(i, j);
  return a;
}

}  // namespace

void bind_aided_covariance(py::module_& m) {
  m.def(
      "_aided_covariance",
      [](const py::object& truth_obj, const sins::SensorErrorParams<double>& gyro,
         const sins::SensorErrorParams<double>& accel, const std::vector<std::string>& terms, const py::object& init_obj,
         const py::object& aided_obj, std::size_t stride, int coning, const std::string& gravity_model,
         const py::object& spin_obj, bool budget) {
        sins::TermMask mask;
        for (const auto& t : terms)
          if (!is_ok(mask.add(t.c_str())))
            throw py::value_error("terms: unknown error term '" + t + "' (see sins.term_names())");
        const char* what = "";
        if (!is_ok(gyro.validate(&what))) throw py::value_error(std::string("gyro.") + what + ": must be finite and >= 0");
        if (!is_ok(accel.validate(&what))) throw py::value_error(std::string("accel.") + what + ": must be finite and >= 0");
        const sins::TruthTrajectory<double> truth = truth_arg(truth_obj);
        const sins::InitialErrorParams<double> init = init_arg(init_obj);
        const sins::ImuErrorParams<double> truth_imu = sins::masked(sins::ImuErrorParams<double>{gyro, accel}, mask);
        const sins::AidingConfig<double> aiding = aiding_arg<double>(aided_obj, truth, truth_imu);
        sins::AidedCovarianceConfig<> c;
        c.filter = aiding.filter;
        c.filter.mechanization.coning_samples = coning;
        c.filter.mechanization.gravity = gravity_model_arg(gravity_model, spin_obj);
        c.truth_imu = truth_imu;
        c.truth_sigma_attitude_B = mask.has(sins::InitKind::attitude) ? init.attitude_sigma_B : sins::Vec3<double>::Zero();
        c.truth_sigma_velocity_B = mask.has(sins::InitKind::velocity) ? init.velocity_sigma_B : sins::Vec3<double>::Zero();
        c.truth_sigma_position_B = mask.has(sins::InitKind::position) ? init.position_sigma_B : sins::Vec3<double>::Zero();
        c.gnss = aiding.gnss;
        c.output_stride = stride;
        if (mask.has(sins::InitKind::azimuth))
          throw py::value_error("terms: init.azimuth needs the pad alignment, which the aided covariance does not model");
        sins::Status s = sins::Status::ok;
        sins::AidedBudget<> b;
        {
          py::gil_scoped_release release;
          if (budget) {
            s = sins::aided_error_budget(truth, c, &b, &what);
          } else {
            s = sins::aided_covariance(truth, c, &b.total, &what);
          }
        }
        if (!is_ok(s)) throw py::value_error(std::string(what && *what ? what : "aided_covariance") + ": " +
                                             sins::to_string(s));
        py::dict d;
        array_d t = new_array(py::ssize_t(b.total.t.size()), -1);
        std::copy(b.total.t.begin(), b.total.t.end(), t.mutable_data());
        d["t"] = t;
        d["P_filter"] = stack(b.total.P_filter);
        d["P_true"] = stack(b.total.P_true);
        d["fixes_applied"] = b.total.fixes_applied;
        if (budget) {
          py::list names, contrib;
          for (std::size_t k = 0; k < b.terms.size(); ++k) {
            names.append(std::string(sins::to_string(b.terms[k])));
            contrib.append(stack(b.contribution[k]));
          }
          d["terms"] = names;
          d["contribution"] = contrib;
        }
        return d;
      },
      py::arg("truth"), py::arg("gyro"), py::arg("accel"), py::arg("terms"), py::arg("init"), py::arg("aided"),
      py::arg("output_stride") = 200, py::arg("coning_samples") = 2, py::arg("gravity_model") = "central",
      py::arg("spin_axis_B") = py::none(), py::arg("budget") = false,
      "Low-level (GIL released): the aided covariance of the 15-state filter along the truth (truth model: the\n"
      "sensors masked by terms, init's sigma of the init terms on, the GNSS of `aided`; filter model: `aided`, the\n"
      "dict sins.aiding.aiding_config builds). Returns t (n,), P_filter and P_true (n, 15, 15) in the layout\n"
      "dR_B, dV_B, phi_B, gyro bias, accel bias; fixes_applied; with budget also terms (names) and contribution\n"
      "(one (n, 15, 15) per term). Use sins.aided_covariance() instead.");
}

}  // namespace sins_py
