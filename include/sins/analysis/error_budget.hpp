// sins/analysis/error_budget.hpp — per-term error budget from the linear covariance analysis: each
// term's σ(t) of δR_B, δV_B, φ_B on its own, and their root-sum-square, in one pass.
//
// The terms are statistically independent (separate random streams, sensor_params.hpp), and the
// error dynamics are linear, so the covariance of all of them together is the sum of the
// single-term covariances and the per-axis total σ is the RSS of the per-axis term σ's. This
// header computes the terms separately in one pass over the truth, sharing every product by the
// transition F_k between them (docs/covariance.md §3.2): in a window k0 … k1 the errors are
// written z = Ψ·x with Ψ = Φ⁻¹, Φ = F_{k−1}⋯F_{k0}, in which they only accumulate the inputs
// B_k·δΔx_k, B_k = Ψ_{k+1}·Γ_k. Φ, Ψ and B are advanced once per sample for all the terms
// (BudgetFrame); each term then adds, with no product by F,
//   * constant random parameters (bias, scale factor, misalignment): B·E to its sensitivity T
//     (S = ∂x/∂s = Φ·T, P = S·diag(p0)·Sᵀ);
//   * white noise: B·W·Bᵀ to its covariance M (P = Φ·M·Φᵀ);
//   * random walk, Gauss–Markov: the rank-3 updates of M and N = Cov(z, s) (P_xs = Φ·N);
// and at the end of each window (every output, at most budget_window samples) maps back to x.
// The init.* terms are constant initial states propagated without input; with the pad alignment
// every sensor term starts from its initial blocks (covariance.hpp, docs/alignment.md §2) and the
// accelerometer terms use the full 9-state path (they then reach the attitude).
// The joint propagation of covariance.hpp (one augmented state, direct F·P·Fᵀ, different code)
// is the cross-check: tests assert RSS(terms) = joint to 1e-6 relative (1e-9 with the alignment).
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "sins/analysis/covariance.hpp"

namespace sins {

template <class Scalar>
struct ErrorBudget {
  std::vector<BudgetTerm> terms;                      ///< the selected terms, in index order
  std::vector<CovarianceResult<Scalar>> contribution; ///< one result per term, same order
  /// σ = per-axis RSS of the contributions, mean = their sum (covariance = their sum).
  CovarianceResult<Scalar> total;
};

namespace detail {

/// Samples per window of the budget's transformed coordinates (at most; a window also ends at
/// every output). Φ(k, k0) over a window stays moderate (docs/covariance.md §3.2); the window-end
/// map P = Φ·M·Φᵀ, two 9×9 products (~3·10³ flops) per covariance term, adds ~15 flops per
/// sample and term over a full window (more when the outputs are closer than that).
constexpr int budget_window = 256;

/// The transformation shared by all the terms of a budget in one window k0 … k (docs/covariance.md
/// §3.2): Φ = Φ(k, k0) = F_{k−1}⋯F_{k0} and Ψ = Φ⁻¹, advanced together one step at a time, and
/// the transformed input responses B = Ψ_{k+1}·Γ_k of the last step. Φ and Ψ keep the attitude
/// rows [0 0 I] of every F (F leaves φ alone), so Φ's first six columns have zero φ rows and
/// only the first six rows of Ψ are stored. One pass over the truth serves every term.
template <class Scalar>
struct BudgetFrame {
  NavCovariance<Scalar> Phi{NavCovariance<Scalar>::Identity()};  ///< Φ(k, k0)
  Eigen::Matrix<Scalar, 9, 6> PsiT{Eigen::Matrix<Scalar, 9, 6>::Identity()};  ///< (rows 0…5 of Ψ)ᵀ
  Eigen::Matrix<Scalar, 9, 3> B_theta{Eigen::Matrix<Scalar, 9, 3>::Zero()};  ///< Ψ_{k+1}·Γθ_k
  Eigen::Matrix<Scalar, 9, 3> B_accel{Eigen::Matrix<Scalar, 9, 3>::Zero()};  ///< Ψ_{k+1}·Γa_k (φ rows 0)
  Vec3<Scalar> dtheta_S{Vec3<Scalar>::Zero()}, dv_S{Vec3<Scalar>::Zero()};   ///< the step's truth increments
  Scalar T0{Scalar(0)};
  int steps{0};  ///< steps in the window so far

  void reset() noexcept {
    Phi.setIdentity();
    PsiT.setIdentity();
    steps = 0;
  }
  /// Φ ← F_k·Φ, Ψ ← Ψ·F_k⁻¹, then B = Ψ·Γ of step k.
  void advance(const ErrorStep<Scalar>& st) noexcept {
    st.apply_transition_rv(Phi.template topLeftCorner<6, 6>());  // columns with zero φ rows
    st.apply_transition(Phi.template rightCols<3>());
    st.apply_inverse_transpose(PsiT);
    B_theta.template topRows<6>().noalias() = PsiT.transpose() * st.gam_theta;
    B_theta.template bottomRows<3>() = st.gam_theta.template bottomRows<3>();
    B_accel.template topRows<6>().noalias() =
        PsiT.template topRows<6>().transpose() * st.gam_accel.template topRows<6>();  // Γa has no φ rows
    dtheta_S = st.dtheta_S;
    dv_S = st.dv_S;
    T0 = st.T0;
    ++steps;
  }
};

template <class Scalar>
class TermPropagator {
 public:
  using Vec9 = Eigen::Matrix<Scalar, 9, 1>;

  TermPropagator() noexcept = default;
  TermPropagator(BudgetTerm t, const ImuErrorParams<Scalar>& imu, Scalar T0,
                 const CovarianceConfig<Scalar>& cfg = CovarianceConfig<Scalar>{}) noexcept
      : term_(t), imu_(&imu) {
    sens_.setZero();
    P_.setZero();
    Pxs_.setZero();
    A_.setZero();
    P6_.setZero();
    Pxs6_.setZero();
    A6_.setZero();
    mean_.setZero();
    if (t.is_init()) {  // init.*: a constant random initial state, propagated without input
      dyn_.constant = true;
      const InitKind k = t.init_kind();
      if (k == InitKind::azimuth) {
        dyn_.dim = 1;
        dyn_.p0[0] = cfg.alignment.azimuth_sigma * cfg.alignment.azimuth_sigma;
        sens_.col(0).template tail<3>() = cfg.alignment.j_az;
      } else {
        dyn_.dim = 3;
        const int row = k == InitKind::attitude ? 6 : (k == InitKind::velocity ? 3 : 0);
        const Vec3<Scalar>& sg = k == InitKind::attitude   ? cfg.init.attitude_sigma_B
                                 : k == InitKind::velocity ? cfg.init.velocity_sigma_B
                                                           : cfg.init.position_sigma_B;
        dyn_.p0.template head<3>() = sg.cwiseAbs2();
        sens_.template block<3, 3>(row, 0).setIdentity();
      }
      return;
    }
    dyn_ = term_dynamics(t, imu, T0);
    fixed_ = has_fixed_part(t, imu);
    p_ = dyn_.p0.template head<3>();
    sw_ = dyn_.white.cwiseSqrt();
    const AlignmentModel<Scalar>& al = cfg.alignment;
    // Accelerometer white / Markov terms reach the attitude only through the alignment.
    full_ = !t.is_accel() || al.enabled;
    if (!al.enabled) return;
    // Initial conditions of the pad alignment (covariance.hpp propagate_covariance, docs/alignment.md §2).
    const Mat3<Scalar>& J = pad_jacobian(t, al);
    const auto n = Scalar(al.samples);
    if (dyn_.constant) {
      sens_.template bottomRows<3>() = J * pad_coupling(t, al);
    } else if (dyn_.dim == 0) {
      P_.template bottomRightCorner<3, 3>() = J * (dyn_.white / (n * T0 * T0)).asDiagonal() * J.transpose();
    } else {
      for (int j = 0; j < 3; ++j) {
        const PadMoments<Scalar> mo = pad_markov_moments(dyn_.a, dyn_.q[j], dyn_.p0[j], al.samples);
        p_[j] = mo.p_ss;
        Pxs_.col(j).template tail<3>() = J.col(j) * (mo.p_sS / n);
        P_.template bottomRightCorner<3, 3>() += (mo.p_SS / (n * n)) * (J.col(j) * J.col(j).transpose());
      }
    }
    {
      const NavCovariance<Scalar> Ps = Scalar(0.5) * (P_ + P_.transpose());
      P_ = Ps;
    }
    if (fixed_) mean_.template tail<3>() = J * pad_fixed_error(t, imu, al);
  }

  /// Accumulates sample k's input in the window's coordinates z = Ψ·x (docs/covariance.md §3.2):
  /// z_{k+1} = z_k + B_k·(E_k·s_k + w_k), B_k = Ψ_{k+1}·Γ_k (fr.B_theta / fr.B_accel), so the
  /// constant terms add B·E to their sensitivity, the white noise B·W·Bᵀ to its covariance and
  /// the random walk / Gauss–Markov terms update their blocks without any product by F.
  void step(const BudgetFrame<Scalar>& fr) noexcept {
    if (term_.is_init()) return;  // no input: z constant in the window
    const bool acc = term_.is_accel();
    const Eigen::Matrix<Scalar, 9, 3>& B = acc ? fr.B_accel : fr.B_theta;
    const Vec3<Scalar>& dx = acc ? fr.dv_S : fr.dtheta_S;
    if (dyn_.constant) {
      if (dyn_.dim == 3) {
        Eigen::Matrix<Scalar, 9, 3> H = Eigen::Matrix<Scalar, 9, 3>::Zero();
        term_input_columns(term_, B, dx, fr.dv_S, fr.T0, H, 0);
        sens_.template leftCols<3>() += H;
      } else if (dyn_.dim == 6) {
        Eigen::Matrix<Scalar, 9, 6> H = Eigen::Matrix<Scalar, 9, 6>::Zero();
        term_input_columns(term_, B, dx, fr.dv_S, fr.T0, H, 0);
        sens_.template leftCols<6>() += H;
      } else {
        Eigen::Matrix<Scalar, 9, 9> H = Eigen::Matrix<Scalar, 9, 9>::Zero();
        term_input_columns(term_, B, dx, fr.dv_S, fr.T0, H, 0);
        sens_ += H;
      }
    } else if (dyn_.dim == 0) {  // white noise: M += B·W·Bᵀ
      const Eigen::Matrix<Scalar, 9, 3> g = B * sw_.asDiagonal();
      if (full_) {
        P_.noalias() += g.lazyProduct(g.transpose());  // coefficient-based: no GEMM for 9×3·3×9
      } else {
        P6_.noalias() += g.template topRows<6>().lazyProduct(g.template topRows<6>().transpose());
      }
    } else {  // random walk / Gauss–Markov, update then use: p ← a²p + q, N ← a·N, then the input
      p_ = (dyn_.a * dyn_.a) * p_ + dyn_.q.template head<3>();
      // M += H·Nᵀ + N·Hᵀ + H·D·Hᵀ = H·Uᵀ + U·Hᵀ with U = N + ½H·D;  N += H·D  (H = T0·B, D = diag(p)).
      // Only A = Σ H·Uᵀ is summed per sample; M += A + Aᵀ once per window (close), which halves
      // the products and keeps M exactly symmetric.
      if (full_) {
        Pxs_ *= dyn_.a;
        const Eigen::Matrix<Scalar, 9, 3> H = fr.T0 * B;
        const Eigen::Matrix<Scalar, 9, 3> HD = H * p_.asDiagonal();
        const Eigen::Matrix<Scalar, 9, 3> U = Pxs_ + Scalar(0.5) * HD;
        A_.noalias() += H.lazyProduct(U.transpose());
        Pxs_ += HD;
      } else {
        Pxs6_ *= dyn_.a;
        const Eigen::Matrix<Scalar, 6, 3> H = fr.T0 * B.template topRows<6>();
        const Eigen::Matrix<Scalar, 6, 3> HD = H * p_.asDiagonal();
        const Eigen::Matrix<Scalar, 6, 3> U = Pxs6_ + Scalar(0.5) * HD;
        A6_.noalias() += H.lazyProduct(U.transpose());
        Pxs6_ += HD;
      }
    }
    if (fixed_) mean_.noalias() += B * fixed_error(term_, *imu_, dx, fr.dv_S);
  }

  /// Ends the window: back to the navigation errors, x = Φ·z (P = Φ·M·Φᵀ, made exactly
  /// symmetric; P_xs = Φ·N; S = Φ·T; mean = Φ·m). The next window starts from these with Φ = I.
  void close(const BudgetFrame<Scalar>& fr) noexcept {
    if (fr.steps == 0) return;
    const NavCovariance<Scalar>& Phi = fr.Phi;
    if (!dyn_.constant && dyn_.dim > 0) {  // the window's A + Aᵀ into M (step)
      if (full_) {
        P_ += A_ + A_.transpose();
        A_.setZero();
      } else {
        P6_ += A6_ + A6_.transpose();
        A6_.setZero();
      }
    }
    if (dyn_.constant) {
      const Eigen::Matrix<Scalar, 9, 9> S = Phi * sens_;
      sens_ = S;
    } else if (full_) {
      const NavCovariance<Scalar> Y = Phi * P_;
      const NavCovariance<Scalar> P = Y * Phi.transpose();
      P_ = Scalar(0.5) * (P + P.transpose());
      if (dyn_.dim > 0) {
        const Eigen::Matrix<Scalar, 9, 3> N = Phi * Pxs_;
        Pxs_ = N;
      }
    } else {  // φ ≡ 0: the [δR, δV] block Φ_xx of Φ is the whole map
      const Eigen::Matrix<Scalar, 6, 6> Phi6 = Phi.template topLeftCorner<6, 6>();
      const Eigen::Matrix<Scalar, 6, 6> Y = Phi6 * P6_;
      const Eigen::Matrix<Scalar, 6, 6> P = Y * Phi6.transpose();
      P6_ = Scalar(0.5) * (P + P.transpose());
      if (dyn_.dim > 0) {
        const Eigen::Matrix<Scalar, 6, 3> N = Phi6 * Pxs6_;
        Pxs6_ = N;
      }
    }
    if (fixed_) {
      const Vec9 m = Phi * mean_;
      mean_ = m;
    }
  }

  /// The navigation-error moments below are valid at the start and after close().
  Vec9 variance() const noexcept {
    if (dyn_.constant) return sens_.cwiseAbs2() * dyn_.p0;
    if (!full_) {
      Vec9 v = Vec9::Zero();
      v.template head<6>() = P6_.diagonal();
      return v;
    }
    return P_.diagonal();
  }
  NavCovariance<Scalar> covariance() const noexcept {
    if (dyn_.constant) {
      const NavCovariance<Scalar> P = sens_ * dyn_.p0.asDiagonal() * sens_.transpose();
      return Scalar(0.5) * (P + P.transpose());  // exactly symmetric
    }
    if (!full_) {
      NavCovariance<Scalar> P = NavCovariance<Scalar>::Zero();
      P.template topLeftCorner<6, 6>() = P6_;
      return P;
    }
    return P_;
  }
  const Vec9& mean() const noexcept { return mean_; }
  BudgetTerm term() const noexcept { return term_; }

 private:
  BudgetTerm term_{};
  TermDynamics<Scalar> dyn_{};
  bool fixed_{false};
  bool full_{true};  // full 9×9 path (gyro terms; accelerometer terms with the pad alignment)
  const ImuErrorParams<Scalar>* imu_{nullptr};
  Eigen::Matrix<Scalar, 9, 9> sens_;      // constant terms (3, 6 or 9 columns used)
  Eigen::Matrix<Scalar, 6, 6> P6_;        // accelerometer white / Markov terms
  Eigen::Matrix<Scalar, 6, 3> Pxs6_;
  Eigen::Matrix<Scalar, 6, 6> A6_;        // Markov terms: the window's Σ H·Uᵀ (step)
  NavCovariance<Scalar> P_;               // white / Markov terms
  Eigen::Matrix<Scalar, 9, 3> Pxs_;       // Markov terms
  NavCovariance<Scalar> A_;               // Markov terms: the window's Σ H·Uᵀ (step)
  Vec3<Scalar> p_{Vec3<Scalar>::Zero()};  // Markov state variances
  Vec3<Scalar> sw_{Vec3<Scalar>::Zero()}; // √(white variance)
  Vec9 mean_;
};

}  // namespace detail

/// The error budget of the terms in cfg.terms: each one alone, and their RSS (see header).
/// Returns Status::ok and fills *out, or an error status (`what` naming the input) and leaves
/// *out unchanged. One pass over the truth; per sample the shared BudgetFrame (Φ, Ψ, B) plus one rank-3 update
/// (or a 9×dim addition) per term.
template <class Scalar>
Status error_budget(const TruthTrajectory<Scalar>& truth, const ImuErrorParams<Scalar>& imu,
                    const CovarianceConfig<Scalar>& cfg, ErrorBudget<Scalar>* out, const char** what = nullptr) {
  if (out == nullptr) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  if (Status s = detail::validate_inputs(truth, imu, cfg, what); !is_ok(s)) return s;
  using Vec9 = Eigen::Matrix<Scalar, 9, 1>;

  std::array<detail::TermPropagator<Scalar>, budget_term_count> props;
  ErrorBudget<Scalar> b;
  for (int i = 0; i < budget_term_count; ++i) {
    const BudgetTerm t = BudgetTerm::from_index(i);
    if (!cfg.terms.has(t.sensor, t.kind)) continue;
    props[b.terms.size()] = detail::TermPropagator<Scalar>(t, imu, truth.dt, cfg);
    b.terms.push_back(t);
  }
  const std::size_t nt = b.terms.size();
  const std::vector<std::size_t> idx = detail::output_indices(truth, cfg.output_stride);
  b.contribution.resize(nt);
  for (auto& r : b.contribution) detail::prepare_result(r, truth, idx, cfg.store_covariance);
  detail::prepare_result(b.total, truth, idx, cfg.store_covariance);

  detail::ErrorStepper<Scalar> stepper(truth, cfg.gravity_gradient, cfg.gravity);
  detail::BudgetFrame<Scalar> frame;
  std::size_t next_out = 0;
  const std::size_t n = truth.size();
  for (std::size_t k = 0;; ++k) {
    if (next_out < idx.size() && idx[next_out] == k) {
      Vec9 var_total = Vec9::Zero(), mean_total = Vec9::Zero();
      NavCovariance<Scalar> P_total = NavCovariance<Scalar>::Zero();
      for (std::size_t i = 0; i < nt; ++i) {
        const Vec9 v = props[i].variance();
        detail::record_output(b.contribution[i], v, props[i].mean());
        var_total += v.cwiseMax(Scalar(0));
        mean_total += props[i].mean();
        if (cfg.store_covariance) {
          const NavCovariance<Scalar> P = props[i].covariance();
          b.contribution[i].covariance.push_back(P);
          P_total += P;
        }
      }
      detail::record_output(b.total, var_total, mean_total);
      if (cfg.store_covariance) b.total.covariance.push_back(P_total);
      ++next_out;
    }
    if (k + 1 >= n) break;
    frame.advance(stepper.step(k));
    for (std::size_t i = 0; i < nt; ++i) props[i].step(frame);
    if ((next_out < idx.size() && idx[next_out] == k + 1) || frame.steps == detail::budget_window) {
      for (std::size_t i = 0; i < nt; ++i) props[i].close(frame);
      frame.reset();
    }
  }
  *out = std::move(b);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
