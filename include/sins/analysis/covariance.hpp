// sins/analysis/covariance.hpp — linear covariance analysis of the SINS errors along a truth trajectory
// (docs/conventions.md §5): σ(t) of the position, velocity and attitude errors in one pass, without sampling
// noise, for any set of sensor error terms.
//
// Error state (base frame B), in this order everywhere (also in the stored 9×9 covariance):
//   x = [δR_B (0..2), δV_B (3..5), φ_B (6..8)]
//   δR_B = R̂_B − R_B,  δV_B = V̂_B − V_B  (computed minus true),
//   φ_B  = attitude_error_B(q_true, q̂) = log(q_true ∘ q̂*),  i.e.  Ĉ = (I − [φ_B×])·C.
// These are exactly the Monte Carlo's error definitions. In continuous time they obey
//   φ̇_B = −C·δω_S,   δV̇_B = (C·f_S) × φ_B + C·δf_S + G·δR_B,   δṘ_B = δV_B,
// with G = ∂g/∂R the gravity gradient (central μ/r³·(3r̂r̂ᵀ − I), plus the J2 part when the
// gravity model uses J2; detail::gravity_gradient_B, gravity.hpp).
//
// Discrete model (docs/covariance.md §2 derives it). We linearise, exactly to first order in the
// errors, the single-subsample (N = 1) increment-form mechanization of sins/flight/mechanization.hpp,
//   q_{k+1} = q_k ∘ exp(Δθ),  ΔV_sf = C_k·[Δv + ½Δθ×Δv],  ΔR_sf = C_k·T0·[½Δv + ⅙Δθ×Δv],
//   R_{k+1} = R_k + T0·V_k + ΔR_sf + ½T0²·g_k,  V_{k+1} = V_k + ΔV_sf + ½T0·(g_k + g_{k+1}),
// around the truth; with gyro / accelerometer increment errors δθ, δa of sample k:
//   φ_{k+1}  = φ_k − C_k·J_l(Δθ_k)·δθ                                      (J_l: SO(3) left Jacobian, quaternion.hpp)
//   δR_{k+1} = (I + ½T0²G_k)·δR_k + T0·δV_k + [b×]·φ_k + T0·C_k·[(½I + ⅙[Δθ×])·δa − ⅙[Δv×]·δθ]
//   δV_{k+1} = δV_k + [a×]·φ_k + C_k·[(I + ½[Δθ×])·δa − ½[Δv×]·δθ] + ½T0·(G_k·δR_k + G_{k+1}·δR_{k+1})
// with a = ΔV_sf, b = ΔR_sf (base frame). For N > 1 coning/sculling subsamples the mechanization
// differs from this by O(N·|Δθ|) in each coefficient and O(N·T0/t) in timing (docs §2.4); both
// are far below Monte Carlo resolution.
//
// Sensor errors follow the shared discretisation convention (sensor_params.hpp, docs §1): per
// sample k the increment error is (diag(k) + M)·Δx_k + T0·(b_S + ε_RW[k] + b_GM[k]) + N·√T0·w_k
// (+ G·Δv_k for the gyro's g-sensitivity, Δv_k the true specific-force increment),
// the random walk and Gauss–Markov states being advanced first and then used ("update, then
// use"): ε_RW[k] = ε_RW[k−1] + K·√T0·w (ε_RW[−1] = 0), b_GM[k] = φ·b_GM[k−1] + σ_b·√(1−φ²)·w,
// φ = exp(−T0/T_c), b_GM[−1] ~ N(0, σ_b²). The rate form has the same statistics (increment =
// T0 × rate error), so one model serves both. Quantisation and saturation are not modelled
// (non-linear; quantisation with the residual carried is a bounded, not accumulating, error).
//
// Each sensor state evolves on its own (diagonal dynamics, independent noise), so its covariance
// stays diagonal; the augmented covariance is kept as the blocks P_xx (9×9), P_xs (9×m) and
// diag(p_ss) (m), m ≤ 45 (error_budget.hpp propagates the terms separately, sharing the
// products by F between them).
//
// Initial conditions (docs/alignment.md §2): the init.* terms are diagonal initial blocks of P_xx;
// with the pad alignment (AlignmentModel, pad_alignment.hpp) φ_B(0) = J·(window-mean rate error),
// so P_φφ(0), P_φs(0) = J·Cov(s̄, s) and the sensor states' variances at lift-off come from the n
// pad samples (pad_markov_moments), exactly as the Monte Carlo draws them.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sins/flight/constants.hpp"
#include "sins/analysis/error_terms.hpp"
#include "sins/analysis/initial_errors.hpp"
#include "sins/analysis/pad_alignment.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/truth_trajectory.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// One error term, named as everywhere else (error_terms.hpp): "gyro.bias", "gyro.white_noise", …,
/// "accel.misalignment", "init.attitude", …, "init.azimuth", "gyro.g_sensitivity". The covariance
/// analysis models the six linear kinds bias … misalignment of each triad (12 terms; quantization
/// is not modelled), the four init.* terms (group 2, `kind` holding the InitKind value) and the
/// gyro's g-sensitivity (index 16: appended, so that the older indices stay as they were).
struct BudgetTerm {
  int sensor{0};                  ///< 0 = gyro, 1 = accelerometer, 2 = init (TermMask's numbering)
  TermKind kind{TermKind::bias};  ///< bias … misalignment, g_sensitivity; for init, the InitKind value

  constexpr int index() const noexcept {
    return kind == TermKind::g_sensitivity && sensor == 0 ? 16 : sensor * 6 + static_cast<int>(kind);
  }
  static constexpr BudgetTerm from_index(int i) noexcept {
    return i == 16 ? BudgetTerm{0, TermKind::g_sensitivity} : BudgetTerm{i / 6, static_cast<TermKind>(i % 6)};
  }
  constexpr bool is_accel() const noexcept { return sensor == 1; }
  constexpr bool is_init() const noexcept { return sensor == init_group; }
  constexpr InitKind init_kind() const noexcept { return static_cast<InitKind>(kind); }
  /// "gyro.bias", …, "accel.misalignment", "init.attitude", …, "init.azimuth", "gyro.g_sensitivity".
  const char* name() const noexcept {
    static constexpr const char* names[17] = {
        "gyro.bias",        "gyro.white_noise",  "gyro.random_walk",  "gyro.bias_instability",
        "gyro.scale_factor", "gyro.misalignment", "accel.bias",        "accel.white_noise",
        "accel.random_walk", "accel.bias_instability", "accel.scale_factor", "accel.misalignment",
        "init.attitude",    "init.velocity",     "init.position",     "init.azimuth",
        "gyro.g_sensitivity"};
    const int i = index();
    return i >= 0 && i < 17 ? names[i] : "unknown";
  }
  friend constexpr bool operator==(BudgetTerm a, BudgetTerm b) noexcept { return a.index() == b.index(); }
};

/// Terms indexed 0 … 16: the 12 sensor terms, init.attitude, .velocity, .position, .azimuth, then
/// gyro.g_sensitivity.
constexpr int budget_term_count = 17;

/// The mask of every sensor term the covariance analysis models (all but quantization).
constexpr TermMask covariance_terms() noexcept {
  TermMask m;
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 6; ++k) m.bits |= TermMask::bit(s, static_cast<TermKind>(k));
  m.bits |= TermMask::bit(0, TermKind::g_sensitivity);
  return m;
}

/// The seed paper's six terms (Tables 2–3): bias, white noise, random walk of each triad.
constexpr TermMask paper_terms() noexcept {
  TermMask m;
  for (int s = 0; s < 2; ++s)
    for (TermKind k : {TermKind::bias, TermKind::white_noise, TermKind::random_walk}) m.bits |= TermMask::bit(s, k);
  return m;
}

template <class Scalar>
using NavCovariance = Eigen::Matrix<Scalar, 9, 9>;

template <class Scalar>
struct CovarianceConfig {
  TermMask terms{covariance_terms()};  ///< terms switched on (a term with zero σ adds nothing)
  std::size_t output_stride{200};      ///< samples between outputs: k = 0, s, 2s, … ≤ n − 1 (as MonteCarloConfig)
  bool gravity_gradient{true};         ///< false: G ≡ 0 (free space, as MechanizationConfig::gravity_on)
  GravityModel<Scalar> gravity{};      ///< the mechanization's model; j2/wgs84 add their zonal gradient
  bool store_covariance{false};        ///< keep the full 9×9 nav covariance at each output
  InitialErrorParams<Scalar> init{};   ///< σ of the init.* terms (initial P blocks)
  AlignmentModel<Scalar> alignment{};  ///< pad alignment (alignment_model(), pad_alignment.hpp); off by default

  /// Configuration-time validation; `what` names the offending field.
  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    if (output_stride < 1) return fail("output_stride");
    if ((terms.bits & ~(covariance_terms().bits | TermMask::init_bits())) != 0)
      return fail("terms (quantization is not modelled by the covariance analysis)");
    const char* w = "";
    if (!is_ok(init.validate(&w))) return fail(w);
    if (terms.has(InitKind::azimuth) && !(alignment.enabled && alignment.optical))
      return fail("terms (init.azimuth needs alignment with the optical azimuth)");
    if (alignment.enabled &&
        !(alignment.samples >= 1 && alignment.J_f.allFinite() && alignment.J_omega.allFinite() &&
          alignment.j_az.allFinite() && std::isfinite(alignment.azimuth_sigma) && alignment.azimuth_sigma >= Scalar(0) &&
          alignment.f_S.allFinite() && alignment.omega_S.allFinite()))
      return fail("alignment");
    if (!is_ok(gravity.validate())) return fail("gravity.spin_axis_B");
    if (what) *what = "";
    return Status::ok;
  }
};

/// σ (and the deterministic mean) of the navigation errors at the output times.
template <class Scalar>
struct CovarianceResult {
  std::vector<Scalar> t;                 ///< output times [s] (truth.t at the output samples)
  std::vector<std::size_t> index;        ///< truth sample index of each output
  std::vector<Vec3<Scalar>> sigma_R_B;   ///< per-axis σ of δR_B [m]
  std::vector<Vec3<Scalar>> sigma_V_B;   ///< per-axis σ of δV_B [m/s]
  std::vector<Vec3<Scalar>> sigma_phi_B; ///< per-axis σ of φ_B [rad]
  /// Deterministic error from the fixed scale factors / misalignments (SensorErrorParams::
  /// scale_factor, ::misalignment) of the selected *.scale_factor / *.misalignment terms;
  /// zero otherwise. The RMS over realizations is √(σ² + mean²) per axis.
  std::vector<Vec3<Scalar>> mean_R_B, mean_V_B, mean_phi_B;
  /// Full covariance of [δR_B, δV_B, φ_B] at each output (only if store_covariance).
  std::vector<NavCovariance<Scalar>> covariance;

  std::size_t size() const noexcept { return t.size(); }
};

namespace detail {

/// The linearised one-sample error dynamics x_{k+1} = F_k·x_k + Γθ_k·δθ + Γa_k·δa (header
/// comment). F_k is applied in factored form (apply_transition), never stored.
template <class Scalar>
struct ErrorStep {
  Scalar T0{Scalar(0)};
  bool gravity{false};
  Mat3<Scalar> A;        ///< [a×], a = C_k·(Δv + ½Δθ×Δv): velocity row, attitude column
  Mat3<Scalar> Bm;       ///< [b×], b = C_k·T0·(½Δv + ⅙Δθ×Δv): position row, attitude column
  Mat3<Scalar> G0h, G1h; ///< ½T0·G_k, ½T0·G_{k+1}
  Eigen::Matrix<Scalar, 9, 3> gam_theta;  ///< Γθ: response to a gyro increment error δθ [rad]
  Eigen::Matrix<Scalar, 9, 3> gam_accel;  ///< Γa: response to an accel increment error δa [m/s]
  Vec3<Scalar> dtheta_S, dv_S;            ///< the truth increments (scale-factor couplings)

  /// Builds step k from the truth; G0 = G(R_k), G1 = G(R_{k+1}) given by the caller (cached).
  void build(const Quat<Scalar>& q_B_S, const Vec3<Scalar>& dtheta, const Vec3<Scalar>& dv, Scalar dt,
             bool use_gravity, const Mat3<Scalar>& G0, const Mat3<Scalar>& G1) noexcept {
    T0 = dt;
    gravity = use_gravity;
    dtheta_S = dtheta;
    dv_S = dv;
    const Mat3<Scalar> C = q_B_S.toRotationMatrix();
    const Vec3<Scalar> cr = dtheta.cross(dv);
    const Vec3<Scalar> a = C * (dv + Scalar(0.5) * cr);
    const Vec3<Scalar> b = C * (dt * (Scalar(0.5) * dv + cr / Scalar(6)));
    A = skew(a);
    Bm = skew(b);
    const Mat3<Scalar> CK = C * skew(dtheta);  // C·[Δθ×], reused below
    const Mat3<Scalar> CdvX = C * skew(dv);
    // Position rows, then velocity rows including ½T0·G_{k+1}·(position row), then attitude.
    const Mat3<Scalar> r_th = (-dt / Scalar(6)) * CdvX;
    const Mat3<Scalar> r_a = dt * (Scalar(0.5) * C + CK / Scalar(6));  // T0·C·(½I + ⅙[Δθ×])
    Mat3<Scalar> v_th = Scalar(-0.5) * CdvX;
    Mat3<Scalar> v_a = C + Scalar(0.5) * CK;                           // C·(I + ½[Δθ×])
    if (use_gravity) {
      G0h = (Scalar(0.5) * dt) * G0;
      G1h = (Scalar(0.5) * dt) * G1;
      v_th += G1h * r_th;
      v_a += G1h * r_a;
    } else {
      G0h.setZero();
      G1h.setZero();
    }
    gam_theta.template topRows<3>() = r_th;
    gam_theta.template middleRows<3>(3) = v_th;
    gam_theta.template bottomRows<3>() = -left_jacobian_so3_times(C, CK, dtheta);
    gam_accel.template topRows<3>() = r_a;
    gam_accel.template middleRows<3>(3) = v_a;
    gam_accel.template bottomRows<3>().setZero();
  }

  /// X ← F_k·X for a 9×m block X (m columns of error states), in the mechanization's order:
  /// position first, then velocity with the new position (velocity Verlet), attitude unchanged.
  /// (Takes a const reference so that block expressions can be passed; it writes through it,
  /// the idiom of Eigen's "Writing functions taking Eigen types as parameters".)
  template <class Derived>
  void apply_transition(const Eigen::MatrixBase<Derived>& X_) const noexcept {
    Eigen::MatrixBase<Derived>& X = const_cast<Eigen::MatrixBase<Derived>&>(X_);  // NOLINT(cppcoreguidelines-pro-type-const-cast): Eigen's idiom, see above
    using Block3 = Eigen::Matrix<Scalar, 3, Derived::ColsAtCompileTime, 0, 3, Derived::MaxColsAtCompileTime>;
    auto R = X.template topRows<3>();
    auto V = X.template middleRows<3>(3);
    const auto P = X.template bottomRows<3>();
    Block3 Rn = R + T0 * V;
    Rn.noalias() += Bm * P;
    if (gravity) {
      Block3 g0r;
      g0r.noalias() = G0h * R;  // ½T0·G_k·δR_k
      Rn += T0 * g0r;           // + ½T0²·G_k·δR_k
      V += g0r;
      V.noalias() += A * P;
      V.noalias() += G1h * Rn;
    } else {
      V.noalias() += A * P;
    }
    R = Rn;
  }

  /// The same for a 6-row block X = [δR; δV] with no attitude part (accelerometer-only terms,
  /// whose φ rows are identically zero): X ← F_xx·X.
  template <class Derived>
  void apply_transition_rv(const Eigen::MatrixBase<Derived>& X_) const noexcept {
    Eigen::MatrixBase<Derived>& X = const_cast<Eigen::MatrixBase<Derived>&>(X_);  // NOLINT(cppcoreguidelines-pro-type-const-cast): Eigen's idiom, see above
    using Block3 = Eigen::Matrix<Scalar, 3, Derived::ColsAtCompileTime, 0, 3, Derived::MaxColsAtCompileTime>;
    auto R = X.template topRows<3>();
    auto V = X.template middleRows<3>(3);
    if (!gravity) {
      R += T0 * V;
      return;
    }
    Block3 g0r;
    g0r.noalias() = G0h * R;
    Block3 Rn = R + T0 * V + T0 * g0r;
    V += g0r;
    V.noalias() += G1h * Rn;
    R = Rn;
  }

  /// P ← F·P·Fᵀ for a symmetric 9×9 P (result exactly symmetric). F leaves the attitude rows
  /// alone, so (F·P·Fᵀ)[:, φ] = (F·P)[:, φ]: the second product is needed on the six δR, δV
  /// columns only.
  void transform_covariance(NavCovariance<Scalar>& P) const noexcept {
    apply_transition(P);  // P ← F·P (rows δR, δV)
    Eigen::Matrix<Scalar, 9, 6> Y = P.template topRows<6>().transpose();  // (F·P)ᵀ[:, δR δV]
    apply_transition(Y);                                                   // F·P·Fᵀ[:, δR δV]
    P.template topLeftCorner<6, 6>() = Scalar(0.5) * (Y.template topRows<6>() + Y.template topRows<6>().transpose());
    P.template bottomLeftCorner<3, 6>() = P.template topRightCorner<6, 3>().transpose();
  }

  /// X ← F_k⁻ᵀ·X for a 9×m block X, i.e. the rows ψ = Xᵀ of a matrix Ψ become ψ·F_k⁻¹ (the
  /// budget's inverse transition, error_budget.hpp). F_k⁻¹ undoes apply_transition's stages in
  /// reverse (docs/covariance.md §3.2): W = V' − A·φ − ½T0·G_{k+1}·R', R = R' − T0·W − [b×]·φ,
  /// V = W − ½T0·G_k·R; the transpose applies the transposed stages in the opposite order.
  template <class Derived>
  void apply_inverse_transpose(const Eigen::MatrixBase<Derived>& X_) const noexcept {
    Eigen::MatrixBase<Derived>& X = const_cast<Eigen::MatrixBase<Derived>&>(X_);  // NOLINT(cppcoreguidelines-pro-type-const-cast): Eigen's idiom, see above
    auto R = X.template topRows<3>();
    auto V = X.template middleRows<3>(3);
    auto P = X.template bottomRows<3>();
    if (gravity) R.noalias() -= G0h.transpose() * V;
    V -= T0 * R;
    P.noalias() += Bm * R;  // −[b×]ᵀ = [b×] (skew() writes exact negatives)
    if (gravity) R.noalias() -= G1h.transpose() * V;
    P.noalias() += A * V;   // −[a×]ᵀ = [a×]
  }
};

/// Yields the per-step ErrorStep along a truth trajectory, caching G(R_{k+1}) for step k+1.
template <class Scalar>
class ErrorStepper {
 public:
  ErrorStepper(const TruthTrajectory<Scalar>& truth, bool gravity_gradient, const GravityModel<Scalar>& g) noexcept
      : truth_(truth), gravity_(gravity_gradient), g_(g) {
    if (gravity_) G_next_ = gravity_gradient_B(g_, truth_.R_B[0]);
    else G_next_.setZero();
  }
  /// Step k: from sample k to k+1 (k = 0 … n−2, called in order).
  const ErrorStep<Scalar>& step(std::size_t k) noexcept {
    const Mat3<Scalar> G0 = G_next_;
    if (gravity_) G_next_ = gravity_gradient_B(g_, truth_.R_B[k + 1]);
    step_.build(truth_.q_B_S[k], truth_.dtheta_S[k], truth_.dv_S[k], truth_.dt, gravity_, G0, G_next_);
    return step_;
  }

 private:
  const TruthTrajectory<Scalar>& truth_;
  bool gravity_;
  GravityModel<Scalar> g_;
  Mat3<Scalar> G_next_;
  ErrorStep<Scalar> step_{};
};

/// Increment-error coupling E of a term whose states s enter as δx = E·s (3 × dim):
/// bias / random walk / Gauss–Markov T0·I, scale factor diag(Δx), misalignment M_ij·Δx_j,
/// g-sensitivity G_ij·Δv_j (the gyro's error from the true specific-force increment Δv).
/// Misalignment states are the off-diagonals in the order (0,1), (0,2), (1,0), (1,2), (2,0), (2,1)
/// (misalignment_row / misalignment_col, flight/sensor_params.hpp); g-sensitivity states the nine
/// elements of G row-major (state 3i + j is G_ij).

/// Per-state discrete dynamics of a term: s_k = a·s_{k−1} + √q·w (diagonal), s_{−1} ~ N(0, p0).
template <class Scalar>
struct TermDynamics {
  int dim{0};             ///< 0 (white noise), 3, 6 (misalignment) or 9 (g-sensitivity)
  Scalar a{Scalar(1)};    ///< transition (1, or φ = exp(−T0/T_c))
  Eigen::Matrix<Scalar, 9, 1> q{Eigen::Matrix<Scalar, 9, 1>::Zero()};   ///< process noise per step
  Eigen::Matrix<Scalar, 9, 1> p0{Eigen::Matrix<Scalar, 9, 1>::Zero()};  ///< variance of s_{−1}
  Vec3<Scalar> white{Vec3<Scalar>::Zero()};  ///< white increment-error variance per sample (N²·T0)
  bool constant{false};                      ///< a = 1, q = 0 (sensitivity propagation suffices)
};

template <class Scalar>
inline TermDynamics<Scalar> term_dynamics(BudgetTerm t, const ImuErrorParams<Scalar>& imu, Scalar T0) noexcept {
  const SensorErrorParams<Scalar>& p = t.is_accel() ? imu.accel : imu.gyro;
  TermDynamics<Scalar> d;
  switch (static_cast<int>(t.kind)) {
    case 0:  // bias: constant, σ_S per axis
      d.dim = 3;
      d.constant = true;
      d.p0.template head<3>() = p.bias_sigma.cwiseAbs2();
      break;
    case 1:  // white noise: increment error N·√T0·w, variance N²·T0
      d.white = p.white_noise_density.cwiseAbs2() * T0;
      break;
    case 2:  // random walk: ε_k = ε_{k−1} + K·√T0·w, ε_{−1} = 0
      d.dim = 3;
      d.q.template head<3>() = p.rate_random_walk.cwiseAbs2() * T0;
      break;
    case 3: {  // Gauss–Markov, stationary start; 1 − φ² = −expm1(−2T0/T_c) without cancellation
      d.dim = 3;
      d.a = std::exp(-T0 / p.bias_instability_time);
      const Scalar one_minus_a2 = -std::expm1(Scalar(-2) * T0 / p.bias_instability_time);
      d.q.template head<3>() = p.bias_instability_sigma.cwiseAbs2() * one_minus_a2;
      d.p0.template head<3>() = p.bias_instability_sigma.cwiseAbs2();
      break;
    }
    case 4:  // scale factor: per-run random part (the fixed part is the deterministic mean)
      d.dim = 3;
      d.constant = true;
      d.p0.template head<3>() = p.scale_factor_sigma.cwiseAbs2();
      break;
    case 5:  // misalignment: six off-diagonals, each σ_M
      d.dim = 6;
      d.constant = true;
      d.p0.template head<6>().setConstant(p.misalignment_sigma * p.misalignment_sigma);
      break;
    default:  // g-sensitivity (the gyro's): nine elements, each σ_G
      d.dim = 9;
      d.constant = true;
      d.p0.setConstant(p.g_sensitivity_sigma * p.g_sensitivity_sigma);
      break;
  }
  return d;
}

/// Writes the columns Γ·E of the term's states into H (9 × dim, at column `offset`), given the
/// term's sensor response `gam` (Γθ or Γa, or a transformed one: error_budget.hpp), the truth
/// increment dx (Δθ or Δv), the true specific-force increment dv (the g-sensitivity's input) and T0.
template <class Scalar, class Derived>
inline void term_input_columns(BudgetTerm t, const Eigen::Matrix<Scalar, 9, 3>& gam, const Vec3<Scalar>& dx,
                               const Vec3<Scalar>& dv, Scalar T0, Eigen::MatrixBase<Derived>& H, int offset) noexcept {
  switch (static_cast<int>(t.kind)) {
    case 0:
    case 2:
    case 3:
      H.template middleCols<3>(offset) = T0 * gam;
      break;
    case 4:
      for (int i = 0; i < 3; ++i) H.col(offset + i) = gam.col(i) * dx[i];
      break;
    case 5:
      for (int s = 0; s < 6; ++s) H.col(offset + s) = gam.col(misalignment_row(s)) * dx[misalignment_col(s)];
      break;
    case 7:
      for (int s = 0; s < 9; ++s) H.col(offset + s) = gam.col(s / 3) * dv[s % 3];
      break;
    default:
      break;
  }
}

/// The same with the step's own Γθ / Γa.
template <class Scalar, class Derived>
inline void term_input_columns(BudgetTerm t, const ErrorStep<Scalar>& st, Eigen::MatrixBase<Derived>& H,
                               int offset) noexcept {
  const bool acc = t.is_accel();
  term_input_columns(t, acc ? st.gam_accel : st.gam_theta, acc ? st.dv_S : st.dtheta_S, st.dv_S, st.T0, H, offset);
}

/// Increment error (diag(k) + M)·Δx of the fixed scale factor / misalignment of a term, or G·Δv
/// of the fixed g-sensitivity (dv the true specific-force increment).
template <class Scalar>
inline Vec3<Scalar> fixed_error(BudgetTerm t, const ImuErrorParams<Scalar>& imu, const Vec3<Scalar>& dx,
                                const Vec3<Scalar>& dv) noexcept {
  const SensorErrorParams<Scalar>& p = t.is_accel() ? imu.accel : imu.gyro;
  Vec3<Scalar> e = Vec3<Scalar>::Zero();
  if (t.kind == TermKind::g_sensitivity) e = p.g_sensitivity * dv;
  if (t.kind == TermKind::scale_factor) e = p.scale_factor.cwiseProduct(dx);
  if (t.kind == TermKind::misalignment) {
    Mat3<Scalar> M = p.misalignment;
    M.diagonal().setZero();  // the convention's M has a zero diagonal (scale factor is separate)
    e = M * dx;
  }
  return e;
}

/// Deterministic input of the fixed scale factor / misalignment / g-sensitivity: Γ·(diag(k) + M)·Δx, Γθ·G·Δv.
template <class Scalar>
inline Eigen::Matrix<Scalar, 9, 1> fixed_input(BudgetTerm t, const ImuErrorParams<Scalar>& imu,
                                              const ErrorStep<Scalar>& st) noexcept {
  const bool acc = t.is_accel();
  return (acc ? st.gam_accel : st.gam_theta) * fixed_error(t, imu, acc ? st.dv_S : st.dtheta_S, st.dv_S);
}

/// True if the fixed (deterministic) part of a term is non-zero.
template <class Scalar>
inline bool has_fixed_part(BudgetTerm t, const ImuErrorParams<Scalar>& imu) noexcept {
  const SensorErrorParams<Scalar>& p = t.is_accel() ? imu.accel : imu.gyro;
  if (t.kind == TermKind::scale_factor) return !p.scale_factor.isZero(Scalar(0));
  if (t.kind == TermKind::misalignment) {
    Mat3<Scalar> M = p.misalignment;
    M.diagonal().setZero();
    return !M.isZero(Scalar(0));
  }
  if (t.kind == TermKind::g_sensitivity) return !p.g_sensitivity.isZero(Scalar(0));
  return false;
}

/// Coupling of a sensor term's states into the window-mean rate error of the pad alignment,
/// δx̄ = E_pad·s (3 × dim): bias / random walk / Gauss–Markov I (their mean is handled by
/// pad_markov_moments), scale factor diag(x), misalignment M_ij·x_j, x the true pad rate,
/// g-sensitivity G_ij·f_j, f the true pad specific force.
template <class Scalar>
inline Eigen::Matrix<Scalar, 3, 9> pad_coupling(BudgetTerm t, const AlignmentModel<Scalar>& al) noexcept {
  const Vec3<Scalar>& x = t.is_accel() ? al.f_S : al.omega_S;
  Eigen::Matrix<Scalar, 3, 9> E = Eigen::Matrix<Scalar, 3, 9>::Zero();
  switch (static_cast<int>(t.kind)) {
    case 4:
      for (int i = 0; i < 3; ++i) E(i, i) = x[i];
      break;
    case 5:
      for (int j = 0; j < 6; ++j) E(misalignment_row(j), j) = x[misalignment_col(j)];
      break;
    case 7:
      for (int s = 0; s < 9; ++s) E(s / 3, s) = al.f_S[s % 3];
      break;
    default:
      E.template leftCols<3>().setIdentity();
      break;
  }
  return E;
}

/// The fixed (deterministic) scale factor / misalignment's rate error on the pad: (diag(k) + M)·x;
/// the fixed g-sensitivity's G·f.
template <class Scalar>
inline Vec3<Scalar> pad_fixed_error(BudgetTerm t, const ImuErrorParams<Scalar>& imu, const AlignmentModel<Scalar>& al) noexcept {
  const SensorErrorParams<Scalar>& p = t.is_accel() ? imu.accel : imu.gyro;
  const Vec3<Scalar>& x = t.is_accel() ? al.f_S : al.omega_S;
  if (t.kind == TermKind::g_sensitivity) return p.g_sensitivity * al.f_S;
  if (t.kind == TermKind::scale_factor) return p.scale_factor.cwiseProduct(x);
  if (t.kind == TermKind::misalignment) {
    Mat3<Scalar> M = p.misalignment;
    M.diagonal().setZero();
    return M * x;
  }
  return Vec3<Scalar>::Zero();
}

/// ∂φ_B(0)/∂(mean rate error) of the term's sensor: J_omega (gyro) or J_f (accelerometer).
template <class Scalar>
inline const Mat3<Scalar>& pad_jacobian(BudgetTerm t, const AlignmentModel<Scalar>& al) noexcept {
  return t.is_accel() ? al.J_f : al.J_omega;
}

/// Moments of one axis of a diagonal AR(1) state over the n-sample pad window (docs/alignment.md
/// §2): s_k = a·s_{k−1} + √q·w, s_{−1} ~ N(0, p0), Σ_k = Σ_{j≤k} s_j; returns Var(s_{n−1}),
/// Cov(s_{n−1}, Σ_{n−1}) and Var(Σ_{n−1}) (the window mean is Σ/n).
template <class Scalar>
struct PadMoments {
  Scalar p_ss{0}, p_sS{0}, p_SS{0};
};
template <class Scalar>
inline PadMoments<Scalar> pad_markov_moments(Scalar a, Scalar q, Scalar p0, std::size_t n) noexcept {
  // Accumulated in double: n is up to ~10⁵ and float would lose the sum's precision.
  double pss = double(p0), psS = 0.0, pSS = 0.0;
  const double ad = double(a), qd = double(q);
  for (std::size_t k = 0; k < n; ++k) {
    pss = ad * ad * pss + qd;           // Var(s_k)
    pSS = pSS + 2.0 * ad * psS + pss;   // Var(Σ_{k−1} + s_k), Cov(Σ_{k−1}, s_k) = a·Cov(Σ_{k−1}, s_{k−1})
    psS = ad * psS + pss;               // Cov(s_k, Σ_k)
  }
  return {Scalar(pss), Scalar(psS), Scalar(pSS)};
}

/// Configuration-time checks shared by propagate_covariance and error_budget.
template <class Scalar>
inline Status validate_inputs(const TruthTrajectory<Scalar>& truth, const ImuErrorParams<Scalar>& imu,
                              const CovarianceConfig<Scalar>& cfg, const char** what) noexcept {
  auto fail = [&](Status s, const char* name) {
    if (what) *what = name;
    return s;
  };
  const char* w = "";
  if (Status s = cfg.validate(&w); !is_ok(s)) return fail(s, w);
  if (Status s = imu.gyro.validate(&w); !is_ok(s)) return fail(s, "imu.gyro");
  if (Status s = imu.accel.validate(&w); !is_ok(s)) return fail(s, "imu.accel");
  if (Status s = imu.validate(&w); !is_ok(s)) return fail(s, "imu.accel.g_sensitivity (a gyro term: an accelerometer has none)");
  if (!truth.consistent()) return fail(Status::size_mismatch, "truth");
  if (!(std::isfinite(truth.dt) && truth.dt > Scalar(0))) return fail(Status::bad_time_step, "truth.dt");
  const std::size_t n = truth.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(truth.t[k])) return fail(Status::non_finite_input, "truth.t");
    if (k > 0 && !(truth.t[k] > truth.t[k - 1])) return fail(Status::time_not_increasing, "truth.t");
    if (!truth.R_B[k].allFinite()) return fail(Status::non_finite_input, "truth.R_B");
    if (cfg.gravity_gradient && !(truth.R_B[k].squaredNorm() > Scalar(0)))
      return fail(Status::bad_parameter, "truth.R_B");
    if (!is_unit_quaternion(truth.q_B_S[k])) return fail(Status::degenerate_quaternion, "truth.q_B_S");
    if (k + 1 < n && !truth.dtheta_S[k].allFinite()) return fail(Status::non_finite_input, "truth.dtheta_S");
    if (k + 1 < n && !truth.dv_S[k].allFinite()) return fail(Status::non_finite_input, "truth.dv_S");
  }
  if (what) *what = "";
  return Status::ok;
}

/// Output sample indices k = 0, s, 2s, … ≤ n − 1 (the Monte Carlo's, monte_carlo.hpp).
template <class Scalar>
inline std::vector<std::size_t> output_indices(const TruthTrajectory<Scalar>& truth, std::size_t stride) {
  std::vector<std::size_t> idx;
  const std::size_t n = truth.size();
  idx.reserve((n - 1) / stride + 1);
  for (std::size_t k = 0; k < n; k += stride) idx.push_back(k);
  return idx;
}

template <class Scalar>
inline void prepare_result(CovarianceResult<Scalar>& r, const TruthTrajectory<Scalar>& truth,
                           const std::vector<std::size_t>& idx, bool store) {
  r = CovarianceResult<Scalar>{};
  r.index = idx;
  r.t.reserve(idx.size());
  for (std::size_t k : idx) r.t.push_back(truth.t[k]);
  r.sigma_R_B.reserve(idx.size());
  r.sigma_V_B.reserve(idx.size());
  r.sigma_phi_B.reserve(idx.size());
  r.mean_R_B.reserve(idx.size());
  r.mean_V_B.reserve(idx.size());
  r.mean_phi_B.reserve(idx.size());
  if (store) r.covariance.reserve(idx.size());
}

/// Appends one output from the variances (diagonal, 9) and the mean (9).
template <class Scalar>
inline void record_output(CovarianceResult<Scalar>& r, const Eigen::Matrix<Scalar, 9, 1>& var,
                   const Eigen::Matrix<Scalar, 9, 1>& mean) noexcept {
  // Round-off can leave a variance a few ulps below zero where its exact value is 0.
  const Eigen::Matrix<Scalar, 9, 1> s = var.cwiseMax(Scalar(0)).cwiseSqrt();
  r.sigma_R_B.push_back(s.template segment<3>(0));
  r.sigma_V_B.push_back(s.template segment<3>(3));
  r.sigma_phi_B.push_back(s.template segment<3>(6));
  r.mean_R_B.push_back(mean.template segment<3>(0));
  r.mean_V_B.push_back(mean.template segment<3>(3));
  r.mean_phi_B.push_back(mean.template segment<3>(6));
}

}  // namespace detail

/// Joint linear covariance propagation of all the selected terms together (one augmented state).
///
/// Returns Status::ok and fills *out, or an error status (with `what` naming the offending input)
/// and leaves *out unchanged. Cost O(n·(9 + m)²), m ≤ 45 the number of sensor states; for the
/// per-term budget of many terms error_budget() is faster. The truth must be sampled uniformly at
/// truth.dt (= the IMU period T0), increments over each interval as in truth.hpp.
template <class Scalar>
Status propagate_covariance(const TruthTrajectory<Scalar>& truth, const ImuErrorParams<Scalar>& imu,
                            const CovarianceConfig<Scalar>& cfg, CovarianceResult<Scalar>* out,
                            const char** what = nullptr) {
  if (out == nullptr) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  if (Status s = detail::validate_inputs(truth, imu, cfg, what); !is_ok(s)) return s;

  constexpr int kMax = 45;  // 12 sensor terms' 36 states + the g-sensitivity's 9
  using StateCols = Eigen::Matrix<Scalar, 9, Eigen::Dynamic, 0, 9, kMax>;
  using StateVec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, kMax, 1>;
  using Vec9 = Eigen::Matrix<Scalar, 9, 1>;
  const Scalar T0 = truth.dt;

  // Lay out the augmented sensor states of the selected terms.
  BudgetTerm group_term[budget_term_count];
  int group_offset[budget_term_count];
  int n_groups = 0, m = 0;
  StateVec a(kMax), q(kMax), p(kMax);
  Vec3<Scalar> white_theta = Vec3<Scalar>::Zero(), white_accel = Vec3<Scalar>::Zero();
  BudgetTerm fixed_terms[5];  // the fixed scale factor and misalignment of each triad, the gyro's G
  int n_fixed = 0;
  for (int i = 0; i < budget_term_count; ++i) {
    const BudgetTerm t = BudgetTerm::from_index(i);
    if (t.is_init() || !cfg.terms.has(t.sensor, t.kind)) continue;  // init.*: initial P blocks below
    const detail::TermDynamics<Scalar> d = detail::term_dynamics(t, imu, T0);
    (t.is_accel() ? white_accel : white_theta) += d.white;
    if (detail::has_fixed_part(t, imu)) fixed_terms[n_fixed++] = t;
    // White noise has no state; a constant term with zero σ keeps zero states (their columns of
    // P_xs stay exactly 0, so leaving them out changes no bit of P_xx).
    if (d.dim == 0 || (d.constant && d.p0.isZero(Scalar(0)))) continue;
    group_term[n_groups] = t;
    group_offset[n_groups++] = m;
    for (int j = 0; j < d.dim; ++j) {
      a[m + j] = d.a;
      q[m + j] = d.q[j];
      p[m + j] = d.p0[j];
    }
    m += d.dim;
  }
  a.conservativeResize(m);
  q.conservativeResize(m);
  p.conservativeResize(m);
  const StateVec a2 = a.cwiseAbs2();
  const Vec3<Scalar> sw_theta = white_theta.cwiseSqrt(), sw_accel = white_accel.cwiseSqrt();
  const bool any_white_theta = !white_theta.isZero(Scalar(0)), any_white_accel = !white_accel.isZero(Scalar(0));

  const std::vector<std::size_t> idx = detail::output_indices(truth, cfg.output_stride);
  CovarianceResult<Scalar> res;
  detail::prepare_result(res, truth, idx, cfg.store_covariance);

  NavCovariance<Scalar> Pxx = NavCovariance<Scalar>::Zero();
  StateCols Pxs = StateCols::Zero(9, m);
  StateCols H = StateCols::Zero(9, m);
  Vec9 mean = Vec9::Zero();
  Eigen::Matrix<Scalar, 9, 3> gw;

  // Initial conditions (docs/alignment.md §2, §3). With the pad alignment, φ_B(0) = J·(window-mean
  // rate error) for each sensor, which correlates it with the sensor states at lift-off; the
  // states themselves have then run through the n pad samples.
  const AlignmentModel<Scalar>& al = cfg.alignment;
  if (al.enabled) {
    const auto n = Scalar(al.samples);
    for (int g = 0; g < n_groups; ++g) {
      const BudgetTerm t = group_term[g];
      const detail::TermDynamics<Scalar> d = detail::term_dynamics(t, imu, T0);
      const int o = group_offset[g];
      const Mat3<Scalar>& J = detail::pad_jacobian(t, al);
      if (d.constant) {  // mean = E_pad·s exactly
        const Eigen::Matrix<Scalar, 3, 9> JE = J * detail::pad_coupling(t, al);
        for (int j = 0; j < d.dim; ++j) {
          Pxs.col(o + j).template tail<3>() = JE.col(j) * d.p0[j];
          Pxx.template bottomRightCorner<3, 3>() += (d.p0[j] * JE.col(j)) * JE.col(j).transpose();
        }
      } else {  // random walk / Gauss–Markov: the running-mean moments of each axis
        for (int j = 0; j < 3; ++j) {
          const detail::PadMoments<Scalar> mo = detail::pad_markov_moments(d.a, d.q[j], d.p0[j], al.samples);
          p[o + j] = mo.p_ss;
          Pxs.col(o + j).template tail<3>() = J.col(j) * (mo.p_sS / n);
          Pxx.template bottomRightCorner<3, 3>() += (mo.p_SS / (n * n)) * (J.col(j) * J.col(j).transpose());
        }
      }
    }
    // White noise: the mean of n rate errors of variance N²/T0 has variance N²/(n·T0) = white/(n·T0²).
    const Vec3<Scalar> vw = white_theta / (n * T0 * T0), va = white_accel / (n * T0 * T0);
    Pxx.template bottomRightCorner<3, 3>() += al.J_omega * vw.asDiagonal() * al.J_omega.transpose() +
                                              al.J_f * va.asDiagonal() * al.J_f.transpose();
    if (cfg.terms.has(InitKind::azimuth))
      Pxx.template bottomRightCorner<3, 3>() += (al.azimuth_sigma * al.azimuth_sigma) * (al.j_az * al.j_az.transpose());
    for (int i = 0; i < n_fixed; ++i) {  // the fixed scale factor / misalignment during the window
      const BudgetTerm t = fixed_terms[i];
      mean.template tail<3>() += detail::pad_jacobian(t, al) * detail::pad_fixed_error(t, imu, al);
    }
  }
  if (cfg.terms.has(InitKind::attitude)) Pxx.template block<3, 3>(6, 6) += cfg.init.attitude_sigma_B.cwiseAbs2().asDiagonal();
  if (cfg.terms.has(InitKind::velocity)) Pxx.template block<3, 3>(3, 3) += cfg.init.velocity_sigma_B.cwiseAbs2().asDiagonal();
  if (cfg.terms.has(InitKind::position)) Pxx.template block<3, 3>(0, 0) += cfg.init.position_sigma_B.cwiseAbs2().asDiagonal();
  {
    const NavCovariance<Scalar> Ps = Scalar(0.5) * (Pxx + Pxx.transpose());
    Pxx = Ps;
  }

  // Every sensor term has 3, 6 or 9 states, so the sensor columns come in m/3 blocks of three, and
  // each block's states share one transition a (a group's). The products below are taken block by
  // block on fixed-size 9×3 matrices (coefficient-based, unrolled) rather than on the dynamic 9×m
  // ones, which Eigen would hand to its blocked GEMM (set-up costlier than the product at m ≤ 45).
  const int n_blocks = m / 3;
  Eigen::Matrix<Scalar, 9, 3> Yb, HDb;

  detail::ErrorStepper<Scalar> stepper(truth, cfg.gravity_gradient, cfg.gravity);
  std::size_t next_out = 0;
  const std::size_t n = truth.size();
  for (std::size_t k = 0;; ++k) {
    if (next_out < idx.size() && idx[next_out] == k) {
      detail::record_output(res, Vec9(Pxx.diagonal()), mean);
      if (cfg.store_covariance) res.covariance.push_back(Pxx);
      ++next_out;
    }
    if (k + 1 >= n) break;
    const detail::ErrorStep<Scalar>& st = stepper.step(k);
    // 1. Advance the sensor states (update, then use): s_k = a·s_{k−1} + w.
    p = a2.cwiseProduct(p) + q;
    // 2. Their inputs H = Γ·E, and the nav update with them.
    for (int g = 0; g < n_groups; ++g) detail::term_input_columns(group_term[g], st, H, group_offset[g]);
    st.transform_covariance(Pxx);
    // Pxx ← F·Pxx·Fᵀ + Y·Hᵀ + H·Yᵀ + H·D·Hᵀ + Γθ·Wθ·Γθᵀ + Γa·Wa·Γaᵀ with Y = F·P_xs·diag(a),
    // D = diag(p), written as add + addᵀ with add = (Y + ½H·D)·Hᵀ + ½·white so that the sum is
    // exactly symmetric; then P_xs ← Y + H·D.
    NavCovariance<Scalar> add = NavCovariance<Scalar>::Zero();
    for (int b = 0; b < n_blocks; ++b) {
      auto Pb = Pxs.template middleCols<3>(3 * b);
      const auto Hb = H.template middleCols<3>(3 * b);
      Yb = Pb;
      if (a[3 * b] != Scalar(1)) Yb *= a[3 * b];  // Gauss–Markov (a = 1 otherwise: exact either way)
      st.apply_transition(Yb);  // F·P_xs
      HDb = Hb * p.template segment<3>(3 * b).asDiagonal();
      Pb = Yb + HDb;
      Yb += Scalar(0.5) * HDb;  // U = Y + ½H·D
      add.noalias() += Yb.lazyProduct(Hb.transpose());
    }
    if (any_white_theta) {
      gw = st.gam_theta * sw_theta.asDiagonal();
      add.noalias() += Scalar(0.5) * gw.lazyProduct(gw.transpose());
    }
    if (any_white_accel) {
      gw = st.gam_accel * sw_accel.asDiagonal();
      add.noalias() += Scalar(0.5) * gw.lazyProduct(gw.transpose());
    }
    Pxx += add + add.transpose();
    // 3. Deterministic mean of the fixed scale factors / misalignments.
    if (n_fixed > 0) {
      st.apply_transition(mean);
      for (int i = 0; i < n_fixed; ++i) mean += detail::fixed_input(fixed_terms[i], imu, st);
    }
  }
  *out = std::move(res);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
