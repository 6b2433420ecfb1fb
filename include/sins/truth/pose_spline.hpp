// sins/truth/pose_spline.hpp — smooth interpolants through a sampled pose history (issue 14):
// the position R_B(t) and the attitude q_B_S(t) of any vehicle, with their exact derivatives.
// docs/own_trajectories.md states and derives what the interpolants guarantee.
//
//  * PiecewiseQuintic<Scalar, Dim>: a vector curve made of polynomials of degree ≤ 5, one per
//    sample interval [t_i, t_{i+1}], y(t) = Σ_k c_k·τ^k with τ = t − t_i (Taylor coefficients at the
//    interval's left end; evaluation by Horner, derivatives up to the 5th).
//  * fit_interpolating_quintic: the interpolating spline of degree p = 5 (p = n − 1 when fewer than
//    6 samples are allowed: then the one interpolating polynomial) with not-a-knot ends. B-spline
//    form: knots t_0 (p + 1 times), t_3 … t_{n−4}, t_{n−1} (p + 1 times) (the interior sample times
//    t_1, t_2, t_{n−3}, t_{n−2} are not knots: the 5th derivative is continuous there too), n
//    coefficients from the n interpolation conditions. The collocation matrix is banded (half
//    width p) and totally positive, so Gaussian elimination without pivoting is stable (de Boor &
//    Pinkus 1977); basis functions and their derivatives by the Cox–de Boor recurrences (de Boor,
//    "A Practical Guide to Splines", ch. IX–X). The result is C⁴ everywhere (C⁵ at the non-knots),
//    reproduces the samples to round-off, and approximates a smooth function with error O(h⁶) in
//    value, O(h^(6−k)) in the k-th derivative (h = largest sample interval).
//  * PoseSpline: position = that spline through R_B (fitted relative to R_B[0], so that the
//    round-off scales with the distance travelled, not with |R_B|); attitude = the same spline
//    through the quaternion components (signs flipped to the shorter arc first: the double cover),
//    normalised: q(t) = p(t)/|p(t)|. The normalisation keeps it on SO(3) and C⁴; since |p| = 1 at
//    the samples and the true attitude is unit, q inherits the O(h⁶) accuracy. Its body rate is
//    the exact derivative  ω_S = 2·Im(p̄ ∘ ṗ)/|p|²  (docs/own_trajectories.md eq. P3).
// Fitting allocates (std::vector) and is not a per-step flight path; it returns a Status and
// leaves the output untouched on failure, naming the offending sample (row) and field in a
// FitDiagnostic. No exceptions.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sins/flight/constants.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// Why a fit or a truth generation failed: the sample (row, 0-based) and the field, with a
/// one-line reason (static strings). row == npos when no single sample is at fault.
struct FitDiagnostic {
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
  std::size_t row{npos};
  const char* field{""};
  const char* message{""};
};

namespace detail {
inline Status fit_fail(FitDiagnostic* d, Status s, std::size_t row, const char* field, const char* msg) noexcept {
  if (d) *d = FitDiagnostic{row, field, msg};
  return s;
}
}  // namespace detail

/// A vector curve of polynomial pieces of degree ≤ 5 (header comment).
template <class Scalar, int Dim>
struct PiecewiseQuintic {
  using Vec = Eigen::Matrix<Scalar, Dim, 1>;
  using Coeffs = Eigen::Matrix<Scalar, Dim, 6>;  ///< column k: c_k = y^(k)(t_i)/k!

  std::vector<Scalar> knots;   ///< t_0 < … < t_{n−1}, n ≥ 2
  std::vector<Coeffs> pieces;  ///< n − 1

  std::size_t size() const noexcept { return knots.size(); }
  Scalar begin_time() const noexcept { return knots.front(); }
  Scalar end_time() const noexcept { return knots.back(); }

  /// Index i of the piece with t_i ≤ t < t_{i+1} (clamped to the first/last piece outside).
  std::size_t piece(Scalar t) const noexcept {
    std::size_t lo = 0, hi = pieces.size();  // invariant: the answer is in [lo, hi)
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (knots[mid] <= t)
        lo = mid;
      else
        hi = mid;
    }
    return lo;
  }

  /// The `order`-th derivative (0…5) of piece i at t (t may lie outside the piece: its polynomial).
  Vec derivative(std::size_t i, Scalar t, int order) const noexcept {
    const Coeffs& c = pieces[i];
    const Scalar tau = t - knots[i];
    // d^m/dτ^m Σ c_k τ^k = Σ_{k ≥ m} k!/(k−m)!·c_k·τ^(k−m), by Horner.
    Vec y = Vec::Zero();
    for (int k = 5; k >= order; --k) {
      Scalar f = Scalar(1);
      for (int j = k - order + 1; j <= k; ++j) f *= Scalar(j);
      y = y * tau + f * c.col(k);
    }
    return y;
  }
  Vec value(Scalar t) const noexcept { return derivative(piece(t), t, 0); }
};

namespace detail {

/// Span s (p ≤ s ≤ m − p − 2 … as in de Boor) of x in the knot vector U with nb = #basis
/// functions: U[s] ≤ x < U[s+1], the last non-empty span for x at the right end.
template <class Scalar>
std::size_t bspline_span(const std::vector<Scalar>& U, std::size_t nb, int p, Scalar x) noexcept {
  const std::size_t pp = static_cast<std::size_t>(p);
  if (x >= U[nb]) return nb - 1;
  std::size_t lo = pp, hi = nb;  // U[lo] ≤ x < U[hi]
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (U[mid] <= x)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/// Values and derivatives 0…p of the p + 1 basis functions N_{s−p…s} at x (span s):
/// ders[k][j] = d^k N_{s−p+j}/dx^k. The Cox–de Boor triangle, then its differentiation
/// (de Boor ch. X; the same recurrences as Piegl & Tiller's algorithm A2.3).
/// An int index (≥ 0 by construction in the recurrences below) as a size_t.
constexpr std::size_t ix(int i) noexcept { return static_cast<std::size_t>(i); }

template <class Scalar>
void bspline_basis_derivatives(const std::vector<Scalar>& U, std::size_t s, int p, Scalar x,
                               std::array<std::array<Scalar, 6>, 6>* ders) noexcept {
  std::array<std::array<Scalar, 6>, 6> ndu{};  // ndu[j][r]: basis (upper) and knot differences (lower)
  std::array<Scalar, 6> left{}, right{};
  ndu[0][0] = Scalar(1);
  for (int j = 1; j <= p; ++j) {
    left[ix(j)] = x - U[s + 1 - ix(j)];
    right[ix(j)] = U[s + ix(j)] - x;
    Scalar saved = Scalar(0);
    for (int r = 0; r < j; ++r) {
      ndu[ix(j)][ix(r)] = right[ix(r + 1)] + left[ix(j - r)];
      const Scalar temp = ndu[ix(r)][ix(j - 1)] / ndu[ix(j)][ix(r)];
      ndu[ix(r)][ix(j)] = saved + right[ix(r + 1)] * temp;
      saved = left[ix(j - r)] * temp;
    }
    ndu[ix(j)][ix(j)] = saved;
  }
  auto& D = *ders;
  for (int j = 0; j <= p; ++j) D[0][ix(j)] = ndu[ix(j)][ix(p)];
  std::array<std::array<Scalar, 6>, 2> a{};
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0] = {};
    a[1] = {};
    a[0][0] = Scalar(1);
    for (int k = 1; k <= p; ++k) {
      Scalar d = Scalar(0);
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[ix(s2)][0] = a[ix(s1)][0] / ndu[ix(pk + 1)][ix(rk)];
        d = a[ix(s2)][0] * ndu[ix(rk)][ix(pk)];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[ix(s2)][ix(j)] =
            (a[ix(s1)][ix(j)] - a[ix(s1)][ix(j - 1)]) /
            ndu[ix(pk + 1)][ix(rk + j)];
        d += a[ix(s2)][ix(j)] * ndu[ix(rk + j)][ix(pk)];
      }
      if (r <= pk) {
        a[ix(s2)][ix(k)] = -a[ix(s1)][ix(k - 1)] / ndu[ix(pk + 1)][ix(r)];
        d += a[ix(s2)][ix(k)] * ndu[ix(r)][ix(pk)];
      }
      D[ix(k)][ix(r)] = d;
      std::swap(s1, s2);
    }
  }
  Scalar f = Scalar(p);
  for (int k = 1; k <= p; ++k) {
    for (int j = 0; j <= p; ++j) D[ix(k)][ix(j)] *= f;
    f *= Scalar(p - k);
  }
}

}  // namespace detail

/// Interpolating spline of degree min(5, n − 1) with not-a-knot ends through (t_i, y_i)
/// (header comment). Requires n ≥ min_samples (≥ 2) strictly increasing finite times and finite
/// values; y is taken relative to y_0 for the solve. On failure out is untouched and diag names
/// the row and `field` ("t" or the caller's value field name).
template <class Scalar, int Dim>
Status fit_interpolating_quintic(const std::vector<Scalar>& t,
                                 const std::vector<Eigen::Matrix<Scalar, Dim, 1>>& y,
                                 PiecewiseQuintic<Scalar, Dim>* out, FitDiagnostic* diag,
                                 const char* field = "y", std::size_t min_samples = 6) {
  using Vec = Eigen::Matrix<Scalar, Dim, 1>;
  using detail::fit_fail;
  const std::size_t n = t.size();
  if (!out) return fit_fail(diag, Status::bad_parameter, FitDiagnostic::npos, "out", "null output");
  if (y.size() != n) return fit_fail(diag, Status::size_mismatch, FitDiagnostic::npos, field, "length differs from t");
  if (n < min_samples || n < 2)
    return fit_fail(diag, Status::size_mismatch, FitDiagnostic::npos, "t",
                    min_samples >= 6 ? "too few samples for the quintic spline (at least 6 needed)"
                                     : "too few samples (at least 2 needed)");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i])) return fit_fail(diag, Status::non_finite_input, i, "t", "non-finite time");
    if (i > 0 && !(t[i] > t[i - 1]))
      return fit_fail(diag, Status::time_not_increasing, i, "t",
                      t[i] == t[i - 1] ? "duplicate time (equal to the previous row's)"
                                       : "time not increasing (before the previous row's)");
    if (!y[i].allFinite()) return fit_fail(diag, Status::non_finite_input, i, field, "non-finite value");
  }
  const int p = n >= 6 ? 5 : int(n) - 1;
  const std::size_t pp = std::size_t(p);
  // Knot vector (n + p + 1): t_0 ×(p+1), the not-a-knot interior t_3 … t_{n−4}, t_{n−1} ×(p+1).
  std::vector<Scalar> U;
  U.reserve(n + pp + 1);
  for (std::size_t k = 0; k <= pp; ++k) U.push_back(t.front());
  if (p == 5)
    for (std::size_t i = 3; i + 3 < n; ++i) U.push_back(t[i]);
  for (std::size_t k = 0; k <= pp; ++k) U.push_back(t.back());
  // Banded collocation matrix A (row i, column j stored at band[i][j − i + p]) and right-hand sides.
  const std::size_t w = 2 * pp + 1;
  std::vector<Scalar> band(n * w, Scalar(0));
  std::vector<Vec> rhs(n);
  std::array<std::array<Scalar, 6>, 6> D{};
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t s = detail::bspline_span(U, n, p, t[i]);
    detail::bspline_basis_derivatives(U, s, p, t[i], &D);
    for (std::size_t j = 0; j <= pp; ++j) {
      const std::size_t col = s - pp + j;
      if (col + pp < i || col > i + pp) continue;  // outside the band: basis value exactly 0 there
      band[i * w + (col + pp - i)] = D[0][j];
    }
    rhs[i] = y[i] - y[0];
  }
  // Gaussian elimination without pivoting (A totally positive), within the band.
  for (std::size_t k = 0; k < n; ++k) {
    const Scalar piv = band[k * w + pp];
    if (!(std::abs(piv) > Scalar(0)) || !std::isfinite(piv))
      return fit_fail(diag, Status::non_finite_result, k, "t", "singular interpolation system (sample times too close)");
    const std::size_t last = std::min(n - 1, k + pp);
    for (std::size_t i = k + 1; i <= last; ++i) {
      const Scalar l = band[i * w + (k + pp - i)] / piv;
      if (l == Scalar(0)) continue;
      for (std::size_t j = k; j <= last; ++j) band[i * w + (j + pp - i)] -= l * band[k * w + (j + pp - k)];
      rhs[i] -= l * rhs[k];
    }
  }
  std::vector<Vec> c(n);
  for (std::size_t k = n; k-- > 0;) {
    Vec v = rhs[k];
    const std::size_t last = std::min(n - 1, k + pp);
    for (std::size_t j = k + 1; j <= last; ++j) v -= band[k * w + (j + pp - k)] * c[j];
    c[k] = v / band[k * w + pp];
  }
  // Taylor coefficients of each sample interval's polynomial at its left end.
  PiecewiseQuintic<Scalar, Dim> curve;
  curve.knots = t;
  curve.pieces.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Scalar mid = t[i] + Scalar(0.5) * (t[i + 1] - t[i]);
    const std::size_t s = detail::bspline_span(U, n, p, mid);
    detail::bspline_basis_derivatives(U, s, p, t[i], &D);
    typename PiecewiseQuintic<Scalar, Dim>::Coeffs co = PiecewiseQuintic<Scalar, Dim>::Coeffs::Zero();
    // Σ_j N_j^(k) = δ_k0 (partition of unity), so each sum is taken over c_j − c_ref: the round-off
    // of a derivative then scales with the coefficients' differences (≈ h·y'), not with |c| (up to
    // the distance travelled): adjacent pieces agree in V to ≈ ε·|V| instead of ε·|R − R_0|/h.
    const Vec& c_ref = c[s - pp];
    Scalar fact = Scalar(1);
    for (int k = 0; k <= p; ++k) {
      if (k > 0) fact *= Scalar(k);
      Vec d = Vec::Zero();
      for (std::size_t j = 1; j <= pp; ++j) d += D[std::size_t(k)][j] * (c[s - pp + j] - c_ref);
      co.col(k) = d / fact;
    }
    co.col(0) += c_ref + y[0];
    if (!co.allFinite()) return fit_fail(diag, Status::non_finite_result, i, field, "non-finite spline coefficient");
    curve.pieces[i] = co;
  }
  *out = std::move(curve);
  return Status::ok;
}

/// Position and attitude interpolants of a pose history (header comment).
template <class Scalar>
struct PoseSpline {
  PiecewiseQuintic<Scalar, 3> position;  ///< R_B(t) [m]
  PiecewiseQuintic<Scalar, 4> attitude;  ///< p(t) = (w, x, y, z), q_B_S = p/|p|

  /// Largest accepted rotation between neighbouring samples [rad]: beyond π/2 the samples are
  /// too sparse for the motion (the shorter-arc choice and the interpolant become unreliable).
  static constexpr Scalar max_step_rotation() noexcept { return Scalar(0.5) * Constants<Scalar>::pi(); }
  /// Accepted deviation of a sample quaternion's norm from 1 (it is normalised within it).
  static constexpr Scalar unit_tolerance() noexcept { return Scalar(1e-5); }

  Scalar begin_time() const noexcept { return position.begin_time(); }
  Scalar end_time() const noexcept { return position.end_time(); }

  struct Sample {
    Vec3<Scalar> R_B, V_B, A_B;  ///< position [m], velocity [m/s], inertial acceleration [m/s²]
    Quat<Scalar> q_B_S;          ///< unit
    Vec3<Scalar> omega_S;        ///< body rate [rad/s], eq. P3
  };

  /// Everything at t, from the position piece ip and the attitude piece ia (t in or at their ends).
  Sample evaluate(Scalar t, std::size_t ip, std::size_t ia) const noexcept {
    Sample s;
    s.R_B = position.derivative(ip, t, 0);
    s.V_B = position.derivative(ip, t, 1);
    s.A_B = position.derivative(ip, t, 2);
    const Eigen::Matrix<Scalar, 4, 1> p = attitude.derivative(ia, t, 0), pd = attitude.derivative(ia, t, 1);
    const Scalar n2 = p.squaredNorm();
    s.q_B_S = Quat<Scalar>(p[0], p[1], p[2], p[3]);
    s.q_B_S.normalize();
    s.omega_S = omega_from(p, pd, n2);
    return s;
  }
  Sample evaluate(Scalar t) const noexcept { return evaluate(t, position.piece(t), attitude.piece(t)); }

  /// ω_S = 2·Im(p̄ ∘ ṗ)/|p|² = 2·(w·v̇ − ẇ·v − v × v̇)/|p|² (eq. P3), p = (w, v).
  static Vec3<Scalar> omega_from(const Eigen::Matrix<Scalar, 4, 1>& p, const Eigen::Matrix<Scalar, 4, 1>& pd,
                                 Scalar n2) noexcept {
    const Vec3<Scalar> v = p.template tail<3>(), vd = pd.template tail<3>();
    return (Scalar(2) / n2) * (p[0] * vd - pd[0] * v - v.cross(vd));
  }
};

/// Sign-aligned, normalised attitude samples: q_i flipped when q_i·q_{i−1} < 0 (the double
/// cover), normalised when ||q_i| − 1| ≤ unit_tolerance, refused otherwise; a rotation of more
/// than max_step_rotation between neighbours is refused as too sparse.
template <class Scalar>
Status align_quaternions(const std::vector<Quat<Scalar>>& q_B_S, std::vector<Eigen::Matrix<Scalar, 4, 1>>* out,
                         FitDiagnostic* diag) {
  using detail::fit_fail;
  std::vector<Eigen::Matrix<Scalar, 4, 1>> a(q_B_S.size());
  // Neighbours within π/2 of rotation: q_i·q_{i−1} = cos(angle/2) ≥ cos(π/4).
  const Scalar min_dot = std::cos(Scalar(0.5) * PoseSpline<Scalar>::max_step_rotation());
  for (std::size_t i = 0; i < q_B_S.size(); ++i) {
    Eigen::Matrix<Scalar, 4, 1> v(q_B_S[i].w(), q_B_S[i].x(), q_B_S[i].y(), q_B_S[i].z());
    if (!v.allFinite()) return fit_fail(diag, Status::non_finite_input, i, "q_B_S", "non-finite quaternion");
    const Scalar nrm = v.norm();
    if (!(std::abs(nrm - Scalar(1)) <= PoseSpline<Scalar>::unit_tolerance()))
      return fit_fail(diag, Status::degenerate_quaternion, i, "q_B_S", "not a unit quaternion (| |q| - 1 | > 1e-5)");
    v /= nrm;
    if (i > 0) {
      Scalar d = v.dot(a[i - 1]);
      if (d < Scalar(0)) {
        v = -v;
        d = -d;
      }
      if (d < min_dot)
        return fit_fail(diag, Status::bad_parameter, i, "q_B_S",
                        "rotation from the previous row above pi/2: samples too sparse for the motion");
    }
    a[i] = v;
  }
  *out = std::move(a);
  return Status::ok;
}

/// Fit the PoseSpline through (t_i, R_B_i, q_B_S_i), n ≥ 6 samples (header comment). Also
/// refuses |R_B| < 1000 km (the base frame is Earth-centred: a local position is a mistake).
template <class Scalar>
Status fit_pose_spline(const std::vector<Scalar>& t, const std::vector<Vec3<Scalar>>& R_B,
                       const std::vector<Quat<Scalar>>& q_B_S, PoseSpline<Scalar>* out, FitDiagnostic* diag,
                       std::size_t min_samples = 6) {
  using detail::fit_fail;
  if (!out) return fit_fail(diag, Status::bad_parameter, FitDiagnostic::npos, "out", "null output");
  if (R_B.size() != t.size()) return fit_fail(diag, Status::size_mismatch, FitDiagnostic::npos, "R_B", "length differs from t");
  if (q_B_S.size() != t.size())
    return fit_fail(diag, Status::size_mismatch, FitDiagnostic::npos, "q_B_S", "length differs from t");
  for (std::size_t i = 0; i < R_B.size(); ++i)
    if (R_B[i].allFinite() && !(R_B[i].norm() >= Scalar(1e6)))
      return fit_fail(diag, Status::bad_parameter, i, "R_B",
                      "within 1000 km of the Earth's centre: R_B is Earth-centred (base frame), not local");
  PoseSpline<Scalar> s;
  Status st = fit_interpolating_quintic<Scalar, 3>(t, R_B, &s.position, diag, "R_B", min_samples);
  if (st != Status::ok) return st;
  std::vector<Eigen::Matrix<Scalar, 4, 1>> qa;
  st = align_quaternions(q_B_S, &qa, diag);
  if (st != Status::ok) return st;
  st = fit_interpolating_quintic<Scalar, 4>(t, qa, &s.attitude, diag, "q_B_S", min_samples);
  if (st != Status::ok) return st;
  *out = std::move(s);
  return Status::ok;
}

}  // namespace sins
