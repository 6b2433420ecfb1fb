// bindings/analysis/bind_calibration.cpp — the triad least squares, its observability check and the
// classic closed forms (triad_calibration.hpp). python/sins/calibration.py builds the plans and the
// messages on top; the numbers are computed here only. Short calls: the GIL is kept.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bind_common.hpp"
#include "sins/analysis/triad_calibration.hpp"

namespace sins_py {
namespace {

using V3 = Eigen::Matrix<double, 3, 1>;

// The (12,) or (21,) bool mask (PARAMETER_NAMES order; 21: the gyro's with its g-sensitivity).
sins::TriadMask mask_arg(const py::handle& obj, int n) {
  auto m = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!m || m.ndim() != 1 || m.shape(0) != n)
    throw py::value_error(n == sins::triad_parameter_count
                              ? "mask: expected a (12,) bool array (PARAMETER_NAMES order), or (21,) with f_means"
                              : "mask: expected a (21,) bool array (PARAMETER_NAMES order) with f_means");
  sins::TriadMask bits = 0;
  for (int c = 0; c < n; ++c)
    if (m.data()[c]) bits |= sins::TriadMask(1) << c;
  return bits;
}

py::array_t<bool> bits_array(sins::TriadMask bits, int n) {
  py::array_t<bool> a(n);
  for (int c = 0; c < n; ++c) a.mutable_data()[c] = (bits >> c) & 1u;
  return a;
}

// The number of parameters a call asks for: 21 with f_means (the gyro's G·f̄ columns), else 12.
int parameter_count(const py::handle& mask_obj, const py::object& f_obj) {
  if (!f_obj.is_none()) return sins::triad_gyro_parameter_count;
  auto m = py::array::ensure(mask_obj);
  if (m && m.ndim() == 1 && m.shape(0) == sins::triad_gyro_parameter_count)
    throw py::value_error("mask: a (21,) mask (the gyro's g-sensitivity) needs f_means, the (P, 3) mean specific force");
  return sins::triad_parameter_count;
}

template <int N>
py::dict least_squares_n(const array_d& x, const array_d& y, const array_d& w, const array_d* f,
                         const py::handle& mask_obj) {
  const sins::TriadMask mask = mask_arg(mask_obj, N);
  sins::TriadLeastSquares<double, N> ls;
  for (py::ssize_t p = 0; p < x.shape(0); ++p) {
    sins::Status st;
    if constexpr (N == sins::triad_parameter_count) {
      st = ls.add(row3(x, p), row3(y, p), w.data()[p]);
    } else {
      st = ls.add(row3(x, p), row3(*f, p), row3(y, p), w.data()[p]);
    }
    if (st != sins::Status::ok)
      throw py::value_error("weights: must be > 0, got " + std::to_string(w.data()[p]) + " at weights[" +
                            std::to_string(p) + "]");
  }
  sins::TriadSolution<double, N> sol;
  const sins::TriadSolveResult r = ls.solve(mask, sol);
  if (r.status == sins::TriadStatus::no_parameters || r.status == sins::TriadStatus::no_segments ||
      r.status == sins::TriadStatus::non_finite_result)
    throw py::value_error(std::string("triad_least_squares: ") + sins::to_string(r.status));
  py::dict d;
  d["status"] = std::string(r.ok() ? "ok" : "unobservable");
  d["parameter"] = r.parameter;
  d["unobservable"] = bits_array(r.unobservable, N);
  d["rank"] = r.rank;
  array_d theta(N);
  array_d cov(std::vector<py::ssize_t>{N, N});
  for (int i = 0; i < N; ++i) {
    theta.mutable_data()[i] = sol.theta(i);
    for (int j = 0; j < N; ++j) cov.mutable_data()[i * N + j] = sol.covariance(i, j);
  }
  d["theta"] = theta;
  d["covariance"] = cov;
  d["residual_sum"] = sol.residual_sum;
  return d;
}

py::dict least_squares(const py::object& x_obj, const py::object& y_obj, const py::object& w_obj,
                       const py::object& mask_obj, const py::object& f_obj) {
  array_d x = checked(x_obj, "x_means", -1, 3);
  array_d y = checked(y_obj, "y_means", x.shape(0), 3);
  array_d w = checked(w_obj, "weights", x.shape(0), -1);
  if (parameter_count(mask_obj, f_obj) == sins::triad_parameter_count)
    return least_squares_n<sins::triad_parameter_count>(x, y, w, nullptr, mask_obj);
  array_d f = checked(f_obj, "f_means", x.shape(0), 3);
  return least_squares_n<sins::triad_gyro_parameter_count>(x, y, w, &f, mask_obj);
}

array_d design(const py::object& x_obj, const py::object& f_obj) {
  array_d x = checked(x_obj, "x_means", -1, 3);
  const py::ssize_t P = x.shape(0);
  const int n = f_obj.is_none() ? sins::triad_parameter_count : sins::triad_gyro_parameter_count;
  array_d f = f_obj.is_none() ? array_d() : checked(f_obj, "f_means", P, 3);
  array_d H(std::vector<py::ssize_t>{3 * P, n});
  for (py::ssize_t p = 0; p < P; ++p) {
    Eigen::Matrix<double, 3, 21> h = Eigen::Matrix<double, 3, 21>::Zero();
    if (n == sins::triad_parameter_count)
      h.leftCols<12>() = sins::triad_regressors<double>(row3(x, p));
    else
      h = sins::triad_gyro_regressors<double>(row3(x, p), row3(f, p));
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < n; ++c) H.mutable_data()[(3 * p + i) * n + c] = h(i, c);
  }
  return H;
}

py::tuple errors_tuple(const sins::TriadErrors<double>& e) {
  array_d b(3), k(3), M(std::vector<py::ssize_t>{3, 3});
  for (int i = 0; i < 3; ++i) {
    b.mutable_data()[i] = e.bias(i);
    k.mutable_data()[i] = e.scale_factor(i);
    for (int j = 0; j < 3; ++j) M.mutable_data()[3 * i + j] = e.misalignment(i, j);
  }
  return py::make_tuple(b, k, M);
}

template <class F>
py::tuple closed_form(const py::object& means_obj, F&& f) {
  array_d m = checked(means_obj, "means", 6, 3);
  V3 rows[6];
  for (int p = 0; p < 6; ++p) rows[p] = row3(m, p);
  sins::TriadErrors<double> e;
  if (f(rows, e) != sins::Status::ok) throw py::value_error("closed form: bad parameter (g or rate)");
  return errors_tuple(e);
}

}  // namespace

void bind_calibration(py::module_& m) {
  m.def("triad_least_squares", &least_squares, py::arg("x_means"), py::arg("y_means"), py::arg("weights"),
        py::arg("mask"), py::arg("f_means") = py::none(), R"doc(
Weighted least squares of one triad's 12 error parameters (triad_calibration.hpp), or of a gyro's
21 with its g-sensitivity G (f_means given), segment by segment into a Givens-updated triangular
factor, with the observability check.

Parameters
----------
x_means, y_means : (P, 3) float64 ndarray
    Nominal mean input and measured mean of each segment [unit].
weights : (P,) float64 ndarray
    Segment weights > 0 (the dwell times [s]).
mask : (12,) or (21,) bool array
    The parameters estimated (PARAMETER_NAMES order; 21 with f_means: the 12, then G_ij
    row-major); the others are taken as zero.
f_means : (P, 3) float64 ndarray, optional
    The nominal mean specific force of each segment [m/s²] (the regressors of G, θ[12 + 3i + j] =
    G_ij [rad/s per m/s²]); None: the 12-parameter model.

Returns
-------
dict
    status ('ok' or 'unobservable'), parameter (first unobservable index or -1), unobservable
    ((n,) bool), rank (of the column-normalised design), theta (n,), covariance (n, n) the
    unscaled (HᵀWH)⁻¹ on the estimated block, residual_sum (Σ w·|ȳ − x̄ − Hθ|²), n = 12 or 21.
    theta, covariance and residual_sum are zero unless status is 'ok'.
)doc");
  m.def("triad_design", &design, py::arg("x_means"), py::arg("f_means") = py::none(),
        "(3P, 12) regressors of the triad model for the (P, 3) mean inputs (rows p-major, axis-minor); "
        "(3P, 21) with the (P, 3) mean specific forces f_means (the gyro's G·f̄ columns).");
  m.def(
      "triad_six_position_closed_form",
      [](const py::object& means, double g) {
        return closed_form(means, [g](const V3(&r)[6], sins::TriadErrors<double>& e) {
          return sins::six_position_closed_form<double>(r, g, e);
        });
      },
      py::arg("means"), py::arg("g"),
      "Classic 6-position estimates (bias (3,), scale_factor (3,), misalignment (3, 3)) from the (6, 3) means.");
  m.def(
      "triad_rate_table_closed_form",
      [](const py::object& means, double rate, double earth_rate_up) {
        return closed_form(means, [rate, earth_rate_up](const V3(&r)[6], sins::TriadErrors<double>& e) {
          return sins::rate_table_closed_form<double>(r, rate, earth_rate_up, e);
        });
      },
      py::arg("means"), py::arg("rate"), py::arg("earth_rate_up"),
      "Classic ±Ω estimates (bias (3,), scale_factor (3,), misalignment (3, 3)) from the (6, 3) gyro means.");
}

}  // namespace sins_py
