// sins/analysis/error_budget.hpp — per-term error budget from the linear covariance analysis: each
// term's σ(t) of δR_B, δV_B, φ_B on its own, and their root-sum-square, in one pass.
//
// The terms are statistically independent (separate random streams, sensor_params.hpp), and the
// error dynamics are linear, so the covariance of all of them together is the sum of the
// single-term covariances and the per-axis total σ is the RSS of the per-axis term σ's. This
// header computes the terms separately, each with the cheapest exact propagation for its
// structure (docs/covariance.md §3):
//   * constant random parameters (bias, scale factor, misalignment): the 9×dim sensitivity
//     S = ∂x/∂s, S_{k+1} = F_k·S_k + Γ_k·E_k, and P = S·diag(p0)·Sᵀ (no covariance propagation);
//   * white noise: P_{k+1} = F_k·P_k·F_kᵀ + Γ_k·W·Γ_kᵀ;
//   * random walk, Gauss–Markov: the augmented blocks P_xx, P_xs (9×3), diag(p_ss), as in
//     covariance.hpp but fixed-size.
// The init.* terms are constant initial states propagated without input; with the pad alignment
// every sensor term starts from its initial blocks (covariance.hpp, docs/alignment.md §2) and the
// accelerometer terms use the full 9-state path (they then reach the attitude).
// The joint propagation of covariance.hpp (one augmented state, different code) is the
// cross-check: tests assert RSS(terms) = joint to 1e-6 relative (1e-9 with the alignment).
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
    P6_.setZero();
    Pxs6_.setZero();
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

  void step(const ErrorStep<Scalar>& st) noexcept {
    if (term_.is_init()) {  // no input: S ← F·S
      st.apply_transition(sens_.template leftCols<3>());
      return;
    }
    if (dyn_.dim == 0 || !dyn_.constant) {
      if (!full_) step_covariance_rv(st);
      else step_covariance(st);
    } else if (dyn_.dim == 3) {
      st.apply_transition(sens_.template leftCols<3>());
      Eigen::Matrix<Scalar, 9, 3> H = Eigen::Matrix<Scalar, 9, 3>::Zero();
      term_input_columns(term_, st, H, 0);
      sens_.template leftCols<3>() += H;
    } else {
      st.apply_transition(sens_);
      Eigen::Matrix<Scalar, 9, 6> H = Eigen::Matrix<Scalar, 9, 6>::Zero();
      term_input_columns(term_, st, H, 0);
      sens_ += H;
    }
    if (fixed_) {
      st.apply_transition(mean_);
      mean_ += fixed_input(term_, *imu_, st);
    }
  }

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
  // Gyro white / Markov terms (and accelerometer ones with the alignment): full 9×9 blocks (the
  // covariance of the augmented state).
  void step_covariance(const ErrorStep<Scalar>& st) noexcept {
    st.transform_covariance(P_);
    if (dyn_.dim == 0) {  // white noise
      const Eigen::Matrix<Scalar, 9, 3> g = (term_.is_accel() ? st.gam_accel : st.gam_theta) * sw_.asDiagonal();
      const NavCovariance<Scalar> half = Scalar(0.5) * (g * g.transpose());
      P_ += half + half.transpose();
      return;
    }
    // Random walk / Gauss–Markov: update, then use.
    p_ = (dyn_.a * dyn_.a) * p_ + dyn_.q.template head<3>();
    Pxs_ *= dyn_.a;
    Eigen::Matrix<Scalar, 9, 3> H = Eigen::Matrix<Scalar, 9, 3>::Zero();
    term_input_columns(term_, st, H, 0);
    Eigen::Matrix<Scalar, 9, 3> Y = Pxs_;
    st.apply_transition(Y);
    const Eigen::Matrix<Scalar, 9, 3> HD = H * p_.asDiagonal();
    NavCovariance<Scalar> add = Scalar(0.5) * (HD * H.transpose());
    add.noalias() += Y * H.transpose();
    P_ += add + add.transpose();
    Pxs_ = Y + HD;
  }

  // Accelerometer white / Markov terms without the alignment: φ ≡ 0 exactly (Γa has no attitude
  // rows and φ feeds nothing back into φ), so the [δR, δV] 6×6 blocks are the whole covariance.
  void step_covariance_rv(const ErrorStep<Scalar>& st) noexcept {
    st.transform_covariance_rv(P6_);
    const Eigen::Matrix<Scalar, 6, 3> gam = st.gam_accel.template topRows<6>();
    if (dyn_.dim == 0) {
      const Eigen::Matrix<Scalar, 6, 3> g = gam * sw_.asDiagonal();
      const Eigen::Matrix<Scalar, 6, 6> half = Scalar(0.5) * (g * g.transpose());
      P6_ += half + half.transpose();
      return;
    }
    p_ = (dyn_.a * dyn_.a) * p_ + dyn_.q.template head<3>();
    Pxs6_ *= dyn_.a;
    const Eigen::Matrix<Scalar, 6, 3> H = st.T0 * gam;  // E = T0·I for random walk / Gauss–Markov
    Eigen::Matrix<Scalar, 6, 3> Y = Pxs6_;
    st.apply_transition_rv(Y);
    const Eigen::Matrix<Scalar, 6, 3> HD = H * p_.asDiagonal();
    Eigen::Matrix<Scalar, 6, 6> add = Scalar(0.5) * (HD * H.transpose());
    add.noalias() += Y * H.transpose();
    P6_ += add + add.transpose();
    Pxs6_ = Y + HD;
  }

  Eigen::Matrix<Scalar, 9, 6> sens_;      // constant terms (3 or 6 columns used)
  Eigen::Matrix<Scalar, 6, 6> P6_;        // accelerometer white / Markov terms
  Eigen::Matrix<Scalar, 6, 3> Pxs6_;
  NavCovariance<Scalar> P_;               // white / Markov terms
  Eigen::Matrix<Scalar, 9, 3> Pxs_;       // Markov terms
  Vec3<Scalar> p_{Vec3<Scalar>::Zero()};  // Markov state variances
  Vec3<Scalar> sw_{Vec3<Scalar>::Zero()}; // √(white variance)
  Vec9 mean_;
};

}  // namespace detail

/// The error budget of the terms in cfg.terms: each one alone, and their RSS (see header).
/// Returns Status::ok and fills *out, or an error status (`what` naming the input) and leaves
/// *out unchanged. One pass over the truth; cost per sample ≈ the sum of the terms' costs.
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
    const detail::ErrorStep<Scalar>& st = stepper.step(k);
    for (std::size_t i = 0; i < nt; ++i) props[i].step(st);
  }
  *out = std::move(b);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
