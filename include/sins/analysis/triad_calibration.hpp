// sins/analysis/triad_calibration.hpp — the least-squares estimator of one sensor triad's 12 error
// parameters (21 for a gyro with its g-sensitivity) from a calibration plan's segment means, with
// its observability check, and the classic closed forms (6-position accelerometers, ±Ω rate table).
// docs/calibration.md §2 and §11.
//
// Model (sensor_model.hpp, python/sins/calibration.py): x̃ = (I + diag(k) + M)·x + b, and for a gyro
// with g-sensitivity ω̃ = (I + diag(k) + M)·ω + G·f + b (G a full 3×3 [rad/s per m/s²], f the
// specific force in the sensor frame). Averaged over a segment p with nominal mean input x̄_p (and
// mean specific force f̄_p) and measured mean ȳ_p, per axis i
//   ȳ_p,i − x̄_p,i = b_i + k_i·x̄_p,i + Σ_{j≠i} M_ij·x̄_p,j [+ Σ_j G_ij·f̄_p,j]     (docs §2)
// linear in θ = (b_x, b_y, b_z, k_x, k_y, k_z, M_xy, M_xz, M_yx, M_yz, M_zx, M_zy) (PARAMETER_NAMES),
// extended for the gyro's G by θ[12 + 3i + j] = G_ij (row-major: TriadLeastSquares<S, 21>).
// Each segment adds three rows h_i (one per axis) with weight w_p (its dwell time: the white-noise
// GLS). TriadLeastSquares folds them one at a time into a 12×12 upper-triangular R and its
// right-hand side z by Givens rotations (R·θ ≈ z, with RᵀR = HᵀWH and the residual beyond R kept as
// a sum): no cap on the number of segments, no 3P×12 design, no heap. R has the singular values of
// the weighted design W^½H and the column norms of its columns, so the observability rule is
// decided on R with a JacobiSVD — not on the eigenvalues of HᵀWH, whose squaring would push the
// rank threshold 1e-9·s_max below double rounding.
//
// Observability (the Python rule, exactly, in double): a column c of W^½H is dead when its norm is
// ≤ dead·scale_c·√(Σw), scale_c = 1 for a bias, the plan's largest |f̄_p| for a g-sensitivity and the
// plan's largest |x̄_p| otherwise (whole turns average an axis' input out to rounding, and
// normalising such a column would call it observable);
// the remaining columns are normalised to unit norm, the dead ones zeroed; singular values
// ≤ rank·s_max span the null space, and a parameter whose share of it (Σ_k v_kc², over the null
// vectors v_k) exceeds null_share cannot be separated. Dead or in the null space: refused.
//
// Analysis code, but flight-style: fixed-size Eigen, no heap, no exceptions; failures return a
// status and leave the outputs as they were.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"

namespace sins {

/// Number of error parameters of one triad (3 biases, 3 scale factors, 6 misalignments).
constexpr int triad_parameter_count = 12;
/// ... and of a gyro triad with its g-sensitivity: the 12, then the 9 elements G_ij row-major.
constexpr int triad_gyro_parameter_count = 21;

/// θ's index of the g-sensitivity element G_ij (sensor axis i, specific-force axis j).
constexpr int triad_g_sensitivity_index(int i, int j) noexcept { return 12 + 3 * i + j; }

// The misalignment elements θ[6 + c], c = 0 … 5, are the off-diagonals in the library's one order
// (misalignment_row / misalignment_col, flight/sensor_params.hpp), the sensor model's draw order.

/// A set of θ's parameters: bit c ↔ θ[c] (32 bits: the gyro's 21 do not fit the 16 of the 12-path's
/// first version; the values of the 12-parameter masks are unchanged).
using TriadMask = std::uint32_t;

/// Bit masks of θ's groups.
constexpr TriadMask triad_bias_mask = 0x007;
constexpr TriadMask triad_scale_factor_mask = 0x038;
constexpr TriadMask triad_misalignment_mask = 0xFC0;
constexpr TriadMask triad_all_parameters = 0xFFF;                ///< the 12 (any triad)
constexpr TriadMask triad_g_sensitivity_mask = 0x1FF000;         ///< G_ij, bits 12–20 (gyro, N = 21)
constexpr TriadMask triad_all_gyro_parameters = 0x1FFFFF;        ///< the 21 (gyro, N = 21)

/// All the bits a triad of N parameters has.
constexpr TriadMask triad_parameters_of(int n) noexcept { return n >= 32 ? ~TriadMask(0) : (TriadMask(1) << n) - 1u; }

/// Outcome of TriadLeastSquares::solve (anything but ok leaves the solution untouched).
enum class [[nodiscard]] TriadStatus : std::uint8_t {
  ok = 0,
  no_segments,        ///< nothing accumulated (or a zero total weight)
  no_parameters,      ///< the mask selects none of the N (or bits beyond the N)
  unobservable,       ///< the plan cannot separate a parameter (TriadSolveResult::parameter, ::unobservable)
  non_finite_result,  ///< the solution overflowed
};

constexpr const char* to_string(TriadStatus s) noexcept {
  switch (s) {
    case TriadStatus::ok: return "ok";
    case TriadStatus::no_segments: return "no segments accumulated";
    case TriadStatus::no_parameters: return "no parameters to estimate";
    case TriadStatus::unobservable: return "the plan cannot separate a parameter";
    case TriadStatus::non_finite_result: return "non-finite result";
  }
  return "unknown";
}

/// The status of a solve with its diagnosis: for unobservable, `parameter` is the index (θ order)
/// of the first parameter the plan cannot separate and `unobservable` has a bit for each of them;
/// `rank` is the numerical rank of the normalised design (counted for every outcome past the
/// argument checks).
struct [[nodiscard]] TriadSolveResult {
  TriadStatus status{TriadStatus::ok};
  int parameter{-1};
  TriadMask unobservable{0};
  int rank{0};
  constexpr bool ok() const noexcept { return status == TriadStatus::ok; }
};

/// The thresholds of the observability rule. The double defaults are python/sins/calibration.py's;
/// float's follow from ε_float (rounding in the rotations is ~ε·cond relative, and a null vector's
/// share on a column that is not in the null space is ~(ε·cond)²): rank 1e-9 → 3e-5, null_share
/// 1e-12 → 1e-6 (the square of a ~1e-3 component), dead unchanged at 1e-6 (50 ε_float).
template <class S>
struct TriadTolerances {
  S dead{S(1e-6)};
  S rank{std::is_same<S, float>::value ? S(3e-5) : S(1e-9)};
  S null_share{std::is_same<S, float>::value ? S(1e-6) : S(1e-12)};
};

/// A triad's solved errors: θ (N = 12, or 21 with a gyro's G) in PARAMETER_NAMES order (zero where not estimated), the unscaled
/// covariance (HᵀWH)⁻¹ on the estimated block (zero elsewhere; times σ² of a unit-weight row — for
/// white noise of density N and weights = dwell times [s], σ² = N² — it is the covariance of θ̂), and
/// the weighted residual sum Σ_p w_p·|ȳ_p − x̄_p − H_p·θ̂|².
template <class S, int N = triad_parameter_count>
struct TriadSolution {
  Eigen::Matrix<S, N, 1> theta{Eigen::Matrix<S, N, 1>::Zero()};
  Eigen::Matrix<S, N, N> covariance{Eigen::Matrix<S, N, N>::Zero()};
  S residual_sum{0};
};

/// The three regressor rows of one segment with mean input x (rows = sensor axes i, columns = θ):
/// H(i, i) = 1, H(i, 3 + i) = x_i, H(i, 6 + c) = x_j for the off-diagonal c = (i, j).
template <class S>
inline Eigen::Matrix<S, 3, 12> triad_regressors(const Eigen::Matrix<S, 3, 1>& x) noexcept {
  Eigen::Matrix<S, 3, 12> H = Eigen::Matrix<S, 3, 12>::Zero();
  for (int i = 0; i < 3; ++i) {
    H(i, i) = S(1);
    H(i, 3 + i) = x(i);
  }
  for (int c = 0; c < 6; ++c) H(misalignment_row(c), 6 + c) = x(misalignment_col(c));
  return H;
}

/// The gyro's 21 regressors of one segment with mean input x [rad/s] and mean specific force f
/// [m/s²]: the 12 of triad_regressors(x), then H(i, 12 + 3i + j) = f_j (the G·f̄ term).
template <class S>
inline Eigen::Matrix<S, 3, 21> triad_gyro_regressors(const Eigen::Matrix<S, 3, 1>& x, const Eigen::Matrix<S, 3, 1>& f) noexcept {
  Eigen::Matrix<S, 3, 21> H = Eigen::Matrix<S, 3, 21>::Zero();
  H.template leftCols<12>() = triad_regressors<S>(x);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) H(i, triad_g_sensitivity_index(i, j)) = f(j);
  return H;
}

/// The accumulator (one triad, one plan). add() a segment at a time, then solve() for any mask.
/// N = 12 (any triad: add(x, y, w)) or 21 (a gyro with its g-sensitivity G: add(x, f, y, w), the
/// segment's mean specific force f as the second regressor input; solve() for a mask of up to bits
/// 0–20). The two are separate types so that a 12-parameter solve is the same code and the same
/// arithmetic whether or not G exists anywhere else.
template <class S, int N = triad_parameter_count>
class TriadLeastSquares {
  static_assert(N == triad_parameter_count || N == triad_gyro_parameter_count,
                "TriadLeastSquares: N is 12 (b, k, M) or 21 (a gyro's b, k, M and G)");

 public:
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using VectorN = Eigen::Matrix<S, N, 1>;
  using MatrixN = Eigen::Matrix<S, N, N>;
  using Vector12 = VectorN;  ///< the first version's names (N = 12)
  using Matrix12 = MatrixN;
  static constexpr int parameter_count = N;
  static constexpr TriadMask all_parameters = triad_parameters_of(N);

  /// One segment: nominal mean input x, measured mean y [unit], weight w > 0 (its dwell time [s]).
  /// non_finite_input / bad_parameter (w ≤ 0 or not finite) leave the accumulator unchanged.
  template <int M = N, std::enable_if_t<M == triad_parameter_count, int> = 0>
  Status add(const Vector3& x, const Vector3& y, S w) noexcept {
    if (!(x.allFinite() && y.allFinite())) return Status::non_finite_input;
    if (!(std::isfinite(w) && w > S(0))) return Status::bad_parameter;
    fold(triad_regressors<S>(x), x, y, w);
    return Status::ok;
  }

  /// One gyro segment with its mean specific force f [m/s²] (nominal, as x): the G·f̄ columns.
  /// non_finite_input (x, f or y) / bad_parameter (w) leave the accumulator unchanged.
  template <int M = N, std::enable_if_t<M == triad_gyro_parameter_count, int> = 0>
  Status add(const Vector3& x, const Vector3& f, const Vector3& y, S w) noexcept {
    if (!(x.allFinite() && f.allFinite() && y.allFinite())) return Status::non_finite_input;
    if (!(std::isfinite(w) && w > S(0))) return Status::bad_parameter;
    fold(triad_gyro_regressors<S>(x, f), x, y, w);
    max_force_ = std::max(max_force_, f.norm());
    return Status::ok;
  }

  /// Solve for the parameters of `mask` (bit c ↔ θ[c]; the others taken as zero). On ok, writes
  /// `out`; otherwise `out` is untouched and the result says why (TriadSolveResult).
  TriadSolveResult solve(TriadMask mask, TriadSolution<S, N>& out,
                         const TriadTolerances<S>& tol = TriadTolerances<S>()) const noexcept {
    TriadSolveResult res;
    if (mask == 0 || (mask & ~all_parameters) != 0) {
      res.status = TriadStatus::no_parameters;
      return res;
    }
    if (segments_ == 0 || !(weight_sum_ > S(0))) {
      res.status = TriadStatus::no_segments;
      return res;
    }
    // Column norms of W^½H = those of R (RᵀR = HᵀWH); the dead test; the normalised matrix A.
    MatrixN A = MatrixN::Zero();
    VectorN norm = VectorN::Zero();
    TriadMask dead = 0;
    const S root_w = std::sqrt(weight_sum_);
    for (int c = 0; c < N; ++c) {
      if (!(mask & bit(c))) continue;
      norm(c) = R_.col(c).norm();
      const S scale = c < 3 ? S(1) : (c < 12 ? max_input_ : max_force_);
      if (norm(c) <= tol.dead * scale * root_w) {
        dead |= bit(c);
      } else {
        A.col(c) = R_.col(c) / norm(c);
      }
    }
    const Eigen::JacobiSVD<MatrixN> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const VectorN& s = svd.singularValues();
    const S s_max = s(0);
    const S cut = tol.rank * (s_max > S(0) ? s_max : std::numeric_limits<S>::min());
    TriadMask bad = dead;
    int rank = 0;
    for (int k = 0; k < N; ++k) rank += s(k) > cut ? 1 : 0;
    for (int c = 0; c < N; ++c) {
      if (!(mask & bit(c))) continue;
      S share(0);
      for (int k = 0; k < N; ++k)
        if (!(s(k) > cut)) share += svd.matrixV()(c, k) * svd.matrixV()(c, k);
      if (share > tol.null_share) bad |= bit(c);
    }
    res.rank = rank;
    if (bad != 0) {
      res.status = TriadStatus::unobservable;
      res.unobservable = bad;
      for (int c = 0; c < N && res.parameter < 0; ++c)
        if (bad & bit(c)) res.parameter = c;
      return res;
    }
    // θ_n = V·Σ⁺·Uᵀz on the normalised columns, θ = D⁻¹θ_n; cov = D⁻¹·V·Σ⁺²·Vᵀ·D⁻¹.
    VectorN inv_s = VectorN::Zero();
    for (int k = 0; k < N; ++k)
      if (s(k) > cut) inv_s(k) = S(1) / s(k);
    const VectorN u_z = svd.matrixU().transpose() * z_;
    const MatrixN VS = svd.matrixV() * inv_s.asDiagonal();
    VectorN theta = VS * u_z;
    MatrixN cov = VS * VS.transpose();
    for (int c = 0; c < N; ++c) {
      const S d = (mask & bit(c)) ? S(1) / norm(c) : S(0);
      theta(c) *= d;
      cov.row(c) *= d;
      cov.col(c) *= d;
    }
    // Residual: |z − R·θ|² + the part rotated out of R.
    const S rss = (z_ - R_ * theta).squaredNorm() + rss_;
    if (!(theta.allFinite() && cov.allFinite() && std::isfinite(rss))) {
      res.status = TriadStatus::non_finite_result;
      return res;
    }
    out.theta = theta;
    out.covariance = cov;
    out.residual_sum = rss;
    return res;
  }

  const MatrixN& r_factor() const noexcept { return R_; }  ///< upper triangular, RᵀR = HᵀWH
  const VectorN& rhs() const noexcept { return z_; }       ///< z = the rotated W^½(ȳ − x̄)
  S weight_sum() const noexcept { return weight_sum_; }     ///< Σ w_p [s]
  S max_input_norm() const noexcept { return max_input_; }  ///< max_p |x̄_p| [unit]
  S max_force_norm() const noexcept { return max_force_; }  ///< max_p |f̄_p| [m/s²] (N = 21; 0 otherwise)
  long segments() const noexcept { return segments_; }

 private:
  static constexpr TriadMask bit(int c) noexcept { return TriadMask(1) << c; }

  // Givens: the three rows √w·H (one per axis) with right-hand side √w·(y − x), one at a time into R.
  void fold(const Eigen::Matrix<S, 3, N>& H, const Vector3& x, const Vector3& y, S w) noexcept {
    const S sw = std::sqrt(w);
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix<S, 1, N> h = sw * H.row(i);
      S r = sw * (y(i) - x(i));
      for (int k = 0; k < N; ++k) {  // zero h(k) against R(k, k)
        if (h(k) == S(0)) continue;
        const S a = R_(k, k), b = h(k);
        const S rho = std::hypot(a, b);
        const S c = a / rho, s = b / rho;
        for (int j = k; j < N; ++j) {
          const S rj = R_(k, j), hj = h(j);
          R_(k, j) = c * rj + s * hj;
          h(j) = c * hj - s * rj;
        }
        const S zk = z_(k);
        z_(k) = c * zk + s * r;
        r = c * r - s * zk;
        h(k) = S(0);
      }
      rss_ += r * r;
    }
    weight_sum_ += w;
    max_input_ = std::max(max_input_, x.norm());
    ++segments_;
  }

  MatrixN R_{MatrixN::Zero()};
  VectorN z_{VectorN::Zero()};
  S rss_{0};
  S weight_sum_{0};
  S max_input_{0};
  S max_force_{0};
  long segments_{0};
};

/// The gyro's accumulator with its g-sensitivity (21 parameters).
template <class S>
using GyroTriadLeastSquares = TriadLeastSquares<S, triad_gyro_parameter_count>;

/// One triad's errors in matrix form: bias b [unit], scale factors k [-], misalignment M [rad]
/// (zero diagonal), and for a gyro the g-sensitivity G [rad/s per m/s²] (zero for the 12-parameter
/// θ), with θ's packing.
template <class S>
struct TriadErrors {
  Eigen::Matrix<S, 3, 1> bias{Eigen::Matrix<S, 3, 1>::Zero()};
  Eigen::Matrix<S, 3, 1> scale_factor{Eigen::Matrix<S, 3, 1>::Zero()};
  Eigen::Matrix<S, 3, 3> misalignment{Eigen::Matrix<S, 3, 3>::Zero()};
  Eigen::Matrix<S, 3, 3> g_sensitivity{Eigen::Matrix<S, 3, 3>::Zero()};

  static TriadErrors from_theta(const Eigen::Matrix<S, 12, 1>& theta) noexcept {
    TriadErrors e;
    e.bias = theta.template head<3>();
    e.scale_factor = theta.template segment<3>(3);
    for (int c = 0; c < 6; ++c) e.misalignment(misalignment_row(c), misalignment_col(c)) = theta(6 + c);
    return e;
  }
  /// The gyro's 21: the 12, then G_ij = θ[12 + 3i + j].
  static TriadErrors from_theta(const Eigen::Matrix<S, 21, 1>& theta) noexcept {
    TriadErrors e = from_theta(Eigen::Matrix<S, 12, 1>(theta.template head<12>()));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e.g_sensitivity(i, j) = theta(triad_g_sensitivity_index(i, j));
    return e;
  }
  /// The 12 (G not included).
  Eigen::Matrix<S, 12, 1> theta() const noexcept {
    Eigen::Matrix<S, 12, 1> t;
    t.template head<3>() = bias;
    t.template segment<3>(3) = scale_factor;
    for (int c = 0; c < 6; ++c) t(6 + c) = misalignment(misalignment_row(c), misalignment_col(c));
    return t;
  }
  /// The gyro's 21 (the 12, then G row-major).
  Eigen::Matrix<S, 21, 1> gyro_theta() const noexcept {
    Eigen::Matrix<S, 21, 1> t;
    t.template head<12>() = theta();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t(triad_g_sensitivity_index(i, j)) = g_sensitivity(i, j);
    return t;
  }
};

/// Classic 6-position estimates (docs/calibration.md §2) from the accelerometer means of the rows
/// x up, x down, y up, y down, z up, z down (`means[p]`) and g = |f_N| [m/s²]: per axis i
/// b_i = (f_up + f_down)/2, k_i = (f_up − f_down − 2g)/(2g), M_ij = (f_i(j up) − f_i(j down))/(2g).
/// bad_parameter (g ≤ 0) / non_finite_input leave `out` unchanged.
template <class S>
inline Status six_position_closed_form(const Eigen::Matrix<S, 3, 1> (&means)[6], S g, TriadErrors<S>& out) noexcept {
  if (!(std::isfinite(g) && g > S(0))) return Status::bad_parameter;
  for (const auto& m : means)
    if (!m.allFinite()) return Status::non_finite_input;
  TriadErrors<S> e;
  for (int i = 0; i < 3; ++i) {
    const S up = means[2 * i](i), down = means[2 * i + 1](i);
    e.bias(i) = (up + down) / S(2);
    e.scale_factor(i) = (up - down - S(2) * g) / (S(2) * g);
  }
  for (int c = 0; c < 6; ++c) {
    const int i = misalignment_row(c), j = misalignment_col(c);
    e.misalignment(i, j) = (means[2 * j](i) - means[2 * j + 1](i)) / (S(2) * g);
  }
  out = e;
  return Status::ok;
}

/// Classic ±Ω rate-table estimates (docs/calibration.md §2) from the gyro means of the rows x +Ω,
/// x −Ω, y +Ω, y −Ω, z +Ω, z −Ω (whole turns, axis j up), the table rate Ω [rad/s] and
/// w = Ω_E·sin L [rad/s] the Earth rate along the upward table axis: k_j = (ω₊ − ω₋)/(2Ω) − 1,
/// b_j = (ω₊ + ω₋)/2 − (1 + k_j)·w, M_ij = (ω_i(+) − ω_i(−))/(2Ω).
/// bad_parameter (Ω = 0 or not finite, w not finite) / non_finite_input leave `out` unchanged.
template <class S>
inline Status rate_table_closed_form(const Eigen::Matrix<S, 3, 1> (&means)[6], S rate, S earth_rate_up,
                                     TriadErrors<S>& out) noexcept {
  if (!(std::isfinite(rate) && rate != S(0) && std::isfinite(earth_rate_up))) return Status::bad_parameter;
  for (const auto& m : means)
    if (!m.allFinite()) return Status::non_finite_input;
  TriadErrors<S> e;
  for (int j = 0; j < 3; ++j) {
    const S plus = means[2 * j](j), minus = means[2 * j + 1](j);
    e.scale_factor(j) = (plus - minus) / (S(2) * rate) - S(1);
    e.bias(j) = (plus + minus) / S(2) - (S(1) + e.scale_factor(j)) * earth_rate_up;
  }
  for (int c = 0; c < 6; ++c) {
    const int i = misalignment_row(c), j = misalignment_col(c);
    e.misalignment(i, j) = (means[2 * j](i) - means[2 * j + 1](i)) / (S(2) * rate);
  }
  out = e;
  return Status::ok;
}

}  // namespace sins
