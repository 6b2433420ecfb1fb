// sins/truth/truth_from_poses.hpp — the error-free IMU output of any smooth motion given as a
// sampled pose history (issue 14): a PoseSpline (pose_spline.hpp) sampled into a
// TruthTrajectory<double> at the IMU rate, with exact increments (docs/own_trajectories.md §3).
//
// At every IMU time t_k = t_0 + k/rate (k = 0 … n − 1, the last one ≤ the last pose time):
//   R_B, V_B, A_B  = the position spline and its first two derivatives (exact, not differenced);
//   q_B_S, ω_S     = the normalised attitude spline and eq. P3;
//   f_S = C_S_B·(A_B − g_B(R_B))  (the specific force "n_S"; gravity by name, spin axis given).
// Over every IMU interval (t_k, t_{k+1}]:
//   Δθ_S = ∫ω_S dt,  Δv_S = ∫f_S dt   (the same definitions as truth_trajectory.hpp and the
//   launch-vehicle truth's Δθ̇ = ω_S, Δv̇ = f_S), by Gauss–Legendre quadrature with kQuadraturePoints
//   = 8 nodes on each part of the interval between pose sample times (the spline is a polynomial
//   there). 8 nodes integrate degree 15 exactly; the integrands are a degree-9 (ω: p̄∘ṗ) or
//   degree-13 (f: C(p)·A with frozen g) numerator over |p|² = 1 + O(interpolation error) and the
//   gravity (time scale ~ r/v ≥ 800 s): against 24 nodes the difference is the round-off of the
//   integrand, < 1e-15 of dt·(|f| + |g|) (tests/cpp/truth/test_truth_from_poses.cpp; docs/own_trajectories.md §3).
// The IMU rate needs no relation to the pose rate (the quadrature splits at the pose times).
// Allocates the output arrays only; Status + FitDiagnostic on failure, output untouched.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "sins/flight/euler.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/pose_spline.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

/// Gauss–Legendre nodes x_j ∈ (−1, 1) and weights w_j of an m-point rule (m ≤ 32): roots of P_m by
/// Newton's method from the Chebyshev-like guess cos(π(j + 3/4)/(m + 1/2)), w = 2/((1 − x²)P_m'²).
template <int M>
struct GaussLegendre {
  static_assert(M >= 1 && M <= 32, "GaussLegendre: 1 ≤ M ≤ 32");
  std::array<double, static_cast<std::size_t>(M)> x{}, w{};
  GaussLegendre() noexcept {
    const double pi = Constants<double>::pi();
    for (int j = 0; j < M; ++j) {
      double z = std::cos(pi * (j + 0.75) / (M + 0.5)), dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;  // P_0, P_1; recurrence (k+1)P_{k+1} = (2k+1)zP_k − kP_{k−1}
        for (int k = 1; k < M; ++k) {
          const double p2 = ((2.0 * k + 1.0) * z * p1 - k * p0) / (k + 1.0);
          p0 = p1;
          p1 = p2;
        }
        dp = M * (z * p1 - p0) / (z * z - 1.0);  // P_M' from P_M = p1, P_{M−1} = p0
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) <= 1e-17) break;
      }
      x[std::size_t(j)] = z;
      w[std::size_t(j)] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

/// Gauss–Legendre nodes per integration part (header comment: why 8).
constexpr int kQuadraturePoints = 8;

/// Upper bound of the generated truth's length (the launch-vehicle truth's bound).
constexpr double kMaxTruthSamples = 5e6 + 1;

namespace detail {

/// ∫_a^b (ω_S, f_S) dt over a part [a, b] inside position piece ip and attitude piece ia.
template <int M>
inline void integrate_part(const PoseSpline<double>& s, const GravityModel<double>& g, const GaussLegendre<M>& gl,
                           double a, double b, std::size_t ip, std::size_t ia, Vec3<double>* dtheta,
                           Vec3<double>* dv) noexcept {
  const double half = 0.5 * (b - a), mid = a + half;
  for (std::size_t j = 0; j < std::size_t(M); ++j) {
    const double t = mid + half * gl.x[j];
    const auto e = s.evaluate(t, ip, ia);
    *dtheta += (half * gl.w[j]) * e.omega_S;
    *dv += (half * gl.w[j]) * (e.q_B_S.conjugate() * (e.A_B - g.acceleration_B(e.R_B)));
  }
}

}  // namespace detail

/// Increments (Δθ_S, Δv_S) over [a, b] (a < b, inside the spline), split at the sample times of
/// the position and of the attitude curve (each part lies inside one polynomial piece of both).
template <int M = kQuadraturePoints>
inline void spline_increments(const PoseSpline<double>& s, const GravityModel<double>& g, double a, double b,
                              Vec3<double>* dtheta, Vec3<double>* dv) {
  static const GaussLegendre<M> gl;
  *dtheta = Vec3<double>::Zero();
  *dv = Vec3<double>::Zero();
  const auto& kp = s.position.knots;
  const auto& ka = s.attitude.knots;
  std::size_t ip = s.position.piece(a), ia = s.attitude.piece(a);
  double lo = a;
  while (lo < b) {
    const double next_p = ip + 2 < kp.size() ? kp[ip + 1] : b;  // the last piece runs to the end
    const double next_a = ia + 2 < ka.size() ? ka[ia + 1] : b;
    const double hi = std::min(b, std::min(next_p, next_a));
    if (hi > lo) detail::integrate_part(s, g, gl, lo, hi, ip, ia, dtheta, dv);
    if (hi >= next_p && ip + 2 < kp.size()) ++ip;
    if (hi >= next_a && ia + 2 < ka.size()) ++ia;
    if (!(hi > lo) && hi < b) break;  // cannot happen for increasing knots; no endless loop either way
    lo = hi;
  }
}

/// The error-free IMU output of the motion s, sampled at imu_rate [Hz] from s.begin_time()
/// (header comment). Refuses a bad rate (bad_time_step), fewer than 2 IMU samples, more than
/// kMaxTruthSamples (too_large), a gravity model that does not validate (bad_parameter),
/// position and attitude curves over different spans (size_mismatch), or a non-finite result.
inline Status truth_from_spline(const PoseSpline<double>& s, const GravityModel<double>& gravity, double imu_rate,
                                TruthTrajectory<double>* out, FitDiagnostic* diag = nullptr) {
  using detail::fit_fail;
  using FD = FitDiagnostic;
  if (!out) return fit_fail(diag, Status::bad_parameter, FD::npos, "out", "null output");
  if (s.position.size() < 2 || s.attitude.size() < 2 || s.position.begin_time() != s.attitude.begin_time() ||
      s.position.end_time() != s.attitude.end_time())
    return fit_fail(diag, Status::size_mismatch, FD::npos, "spline", "position and attitude over different time spans");
  if (!is_ok(gravity.validate()))
    return fit_fail(diag, Status::bad_parameter, FD::npos, "gravity",
                    "invalid gravity model (j2/wgs84 need a unit spin_axis_B)");
  if (!(std::isfinite(imu_rate) && imu_rate > 0.0))
    return fit_fail(diag, Status::bad_time_step, FD::npos, "imu_rate", "must be a finite number > 0");
  const double t0 = s.begin_time(), span = s.end_time() - t0, dt = 1.0 / imu_rate;
  const double steps = std::floor(span * imu_rate * (1.0 + 1e-12));  // a span of whole samples keeps its end
  if (!(steps >= 1.0))
    return fit_fail(diag, Status::bad_time_step, FD::npos, "imu_rate", "gives fewer than 2 samples over the poses");
  if (steps + 1.0 > kMaxTruthSamples)
    return fit_fail(diag, Status::too_large, FD::npos, "imu_rate", "more than 5e6 IMU samples over the poses");
  const std::size_t n = std::size_t(steps) + 1;
  TruthTrajectory<double> tr;
  tr.dt = dt;
  tr.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    // The last sample may fall a round-off beyond the last pose time: clamp into the spline.
    const double t = std::min(t0 + double(k) * dt, s.end_time());
    tr.t[k] = t0 + double(k) * dt;
    const auto e = s.evaluate(t);
    tr.R_B[k] = e.R_B;
    tr.V_B[k] = e.V_B;
    tr.q_B_S[k] = e.q_B_S;
    tr.omega_S[k] = e.omega_S;
    tr.f_S[k] = e.q_B_S.conjugate() * (e.A_B - gravity.acceleration_B(e.R_B));
    tr.euler[k] = euler_from_quat(e.q_B_S);
    if (!(e.R_B.allFinite() && e.V_B.allFinite() && tr.f_S[k].allFinite() && e.omega_S.allFinite()))
      return fit_fail(diag, Status::non_finite_result, FD::npos, "spline", "non-finite value of the interpolant");
  }
  for (std::size_t k = 0; k + 1 < n; ++k)
    spline_increments(s, gravity, std::min(tr.t[k], s.end_time()), std::min(tr.t[k + 1], s.end_time()),
                      &tr.dtheta_S[k], &tr.dv_S[k]);
  *out = std::move(tr);
  return Status::ok;
}

/// Fit (fit_pose_spline) and sample (truth_from_spline) in one call; spline (optional) receives
/// the fitted interpolant for validation reports.
inline Status truth_from_poses(const std::vector<double>& t, const std::vector<Vec3<double>>& R_B,
                               const std::vector<Quat<double>>& q_B_S, const GravityModel<double>& gravity,
                               double imu_rate, TruthTrajectory<double>* out, FitDiagnostic* diag = nullptr,
                               PoseSpline<double>* spline = nullptr) {
  PoseSpline<double> s;
  Status st = fit_pose_spline(t, R_B, q_B_S, &s, diag);
  if (st != Status::ok) return st;
  st = truth_from_spline(s, gravity, imu_rate, out, diag);
  if (st != Status::ok) return st;
  if (spline) *spline = std::move(s);
  return Status::ok;
}

}  // namespace sins
