// sins/flight/error_state_filter.hpp — GNSS-aided navigation: the mechanization with an error-state
// (indirect, feedback) Kalman filter beside it (docs/aided_navigation.md derives every line).
//
// Error state δx = x̂ − x in the order of error_state_layout.hpp: δR_B, δV_B, φ_B (Ĉ = (I − [φ_B×])·C,
// the library's attitude error), δb_g, δb_a [, δk_g, δk_a [, δM_g, δM_a]] [, δl_S]. The filter runs in the frame
// of the mechanization it corrects, the inertial base frame B: the launch case, and a replayed log
// with B frozen at its first sample. GNSS fixes (gnss_fix.hpp) are mapped into B with `frame`.
//
// Sensor compensation: every sample is compensated with the current estimates before the
// mechanization sees it, Δθ_c = (Δθ̃ − b̂_g·dt) ⊘ (1 + k̂_g) (and Δv likewise; rates: (ω̃ − b̂_g) ⊘
// (1 + k̂_g)), so the increment error left is δθ = −δk_g ⊙ Δθ − δb_g·dt + white noise (first order).
// With the misalignment states (ErrorState33) the compensation is by the whole estimated matrix,
// Δθ_c = (I + diag(k̂_g) + M̂_g)⁻¹·(Δθ̃ − b̂_g·dt), which leaves δθ = −(diag(δk_g) + δM_g)·Δθ − δb_g·dt
// (first order; the sensor model's x̃ = (I + diag(k) + M)·x + b, sensor_params.hpp): the column of
// the off-diagonal δM_ij is −e_i·Δθ_j, as the scale factor δk_i's is −e_i·Δθ_i.
//
// Time update (docs §2), once per mechanization update interval H (N subsamples summed: Δθ, Δv),
// linearised about the navigated state with C = Ĉ_k, G_k = ∂g/∂R at R̂_k and R̂_{k+1} (the
// mechanization's gravity model, J2… included): the covariance analysis' discrete model
// (covariance.hpp) with δθ, δa the increment errors above,
//   φ'  = φ − C·J_l(Δθ)·δθ
//   δR' = (I + ½H²G_k)·δR + H·δV + [b×]·φ + H·C·[(½I + ⅙[Δθ×])·δa − ⅙[Δv×]·δθ]
//   δV' = δV + [a×]·φ + C·[(I + ½[Δθ×])·δa − ½[Δv×]·δθ] + ½H·(G_k·δR + G_{k+1}·δR')
// a = C·(Δv + ½Δθ×Δv), b = H·C·(½Δv + ⅙Δθ×Δv). Φ is exact to first order in the errors for one
// subsample and O(N·|Δθ|) off in its coefficients for N (as covariance.hpp). Q_d from the same
// sensor parameters (flight/sensor_params.hpp) that draw the simulated IMU: white noise N² · H
// on δθ/δa through Γ; the bias states are the turn-on bias plus the rate random walk (exact:
// q = K²·H per interval) and carry the bias instability (Gauss–Markov σ_b, T_c) as its driving
// white noise 2σ_b²/T_c·H (exact for t ≪ T_c, over-bounding after it: a named approximation, the
// filter has no Gauss–Markov state); scale factors and misalignments are random constants (prior
// σ: scale_factor_sigma, misalignment_sigma per off-diagonal). Without the misalignment states a true
// misalignment is mismodelled; quantization is not modelled by any layout.
//
// Measurement update (docs §3): position, velocity or both of the antenna, l̂_S from the body
// origin: ẑ_R = R̂_B + Ĉ·l̂_S, ẑ_V = V̂_B + Ĉ·(ω̂_S × l̂_S); y = ẑ − z = H·δx − v with
//   H_R: δR → I, φ → [(Ĉl̂)×], δl → Ĉ;   H_V: δV → I, φ → [(Ĉ(ω̂×l̂))×], δl → Ĉ[ω̂×].
// Latency: a fix valid at t_m ≤ t_now (the state's time) is compared with the navigated state at
// t_m, interpolated from a history of the last History update intervals (cubic Hermite on R with
// V: exact for a quadratic R, tested; O(h⁴·R⁽⁴⁾) otherwise, the interpolation docs/gnss_simulation.md
// measures; linear V, normalised linear q), and its sensitivity taken to t_now through the same
// Φ's: H_now = H_m·Φ(t_now, t_m)⁻¹
// (the process noise over the lag is neglected in the gain: docs §3.2). A fix older than the
// last applied one, or than the history, is refused (Status::out_of_sequence).
// Gating: NIS = yᵀS⁻¹y, S = H·P·Hᵀ + R; above chi2_gate[d−1] the fix is rejected
// (Status::measurement_rejected, counted, nothing changed). Covariance update in Joseph form,
// P⁺ = (I − KH)·P·(I − KH)ᵀ + K·R·Kᵀ, symmetrised and checked positive semidefinite
// (positive_semidefinite: scale-free, on the correlation form): positive semidefinite by
// construction for any K, so round-off in K (float) cannot make it indefinite the way P − KHP
// can (docs §3.3).
// Feedback and reset (docs §4): δx̂ = K·y is subtracted (mechanization correct(), b̂ −= δb̂, …), then
// the attitude error's reset Jacobian, φ⁺ = (I + ½[φ̂×])·φ − φ̂, is applied to P.
// Scheduled gains (docs §7.2): with propagate_covariance(false) the time update keeps only the
// state's history, and update_gnss_scheduled takes K and S⁻¹ from another run of the filter
// (last_scheduled_gain(): the Monte Carlo's filter run along the truth) — the same innovation,
// gate and feedback, no Φ, no P.
//
// No heap, no exceptions, fixed-size Eigen; every call returns a Status and changes nothing on
// failure. Scalar: the IMU samples (as Mechanization<Scalar>); the navigation state and, by default,
// the covariance in nav_scalar_t<Scalar> (double for float). CovScalar = float (the all-float
// covariance) is kept to measure it: it loses positive semidefiniteness on the levelling case,
// where the tilt–bias correlation reaches 1 − 3·10⁻⁶ (docs §3.3), and says so with a status.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "sins/flight/constants.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/error_state_layout.hpp"
#include "sins/flight/geodetic.hpp"
#include "sins/flight/gnss_fix.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/flight/nav_state.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {
namespace detail {
/// A·B evaluated coefficient by coefficient into a plain matrix (Eigen's lazyProduct, so no
/// aliasing either). The filter's products are fixed-size with dimensions 3…24; Eigen sends those
/// of 8 and more through its blocked GEMM path, whose instantiation is costly to compile and, at
/// these sizes, slower to run. Used by the time update (lazyProduct on its blocks), the
/// measurement update and the opt-in Φ accumulation. Against the GEMM products (and the update
/// compiled once per fix dimension): ErrorStateFilter<double> compiles in 7.6 s instead of 12.8 s
/// (GCC 12 front end), the time path takes 0.64 µs per sample instead of 0.82 and a GNSS update
/// 7.4 µs instead of 7.7 (benchmarks/bench_aided, the same host; docs/aided_navigation.md §8).
template <class A, class B>
auto lazy_product(const A& a, const B& b) noexcept {
  return a.lazyProduct(b).eval();
}
}  // namespace detail

template <class Scalar>
struct ErrorStateFilterConfig {
  using NavScalar = nav_scalar_t<Scalar>;
  MechanizationConfig<Scalar> mechanization{};   ///< the SINS the filter corrects (gravity model, N)
  ImuErrorParams<Scalar> imu{};                  ///< the filter's IMU model: datasheet values in SI
  BaseFrame<NavScalar> frame{};                  ///< B: maps the fixes (ECEF) into the filter's frame
  Vec3<Scalar> sigma_position_B{Vec3<Scalar>::Constant(Scalar(10))};   ///< initial 1σ of δR_B [m]
  Vec3<Scalar> sigma_velocity_B{Vec3<Scalar>::Constant(Scalar(0.1))};  ///< initial 1σ of δV_B [m/s]
  Vec3<Scalar> sigma_attitude_B{Vec3<Scalar>::Constant(Scalar(1e-3))}; ///< initial 1σ of φ_B [rad]
  Vec3<Scalar> lever_arm_S{Vec3<Scalar>::Zero()};        ///< antenna from the IMU, body axes [m] (the
                                                         ///< known one; the initial estimate with LeverArm)
  Vec3<Scalar> sigma_lever_arm_S{Vec3<Scalar>::Zero()};  ///< initial 1σ of δl_S [m] (LeverArm layouts)
  /// NIS thresholds by measurement dimension d = 1…6: the χ²_d quantile 1 − 10⁻⁴ (a correct fix
  /// is rejected once in 10⁴). +∞ switches the gate off.
  std::array<Scalar, 6> chi2_gate{{Scalar(15.136705226623606), Scalar(18.420680743952584),
                                   Scalar(21.107513466160444), Scalar(23.512742444991076),
                                   Scalar(25.74483195905612), Scalar(27.85634123601417)}};

  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    if (!is_ok(mechanization.validate())) return fail("mechanization");
    const char* w = "";
    if (!is_ok(imu.gyro.validate(&w))) return fail("imu.gyro");
    if (!is_ok(imu.accel.validate(&w))) return fail("imu.accel");
    auto nonneg = [](const Vec3<Scalar>& v) { return v.allFinite() && (v.array() >= Scalar(0)).all(); };
    if (!nonneg(sigma_position_B)) return fail("sigma_position_B");
    if (!nonneg(sigma_velocity_B)) return fail("sigma_velocity_B");
    if (!nonneg(sigma_attitude_B)) return fail("sigma_attitude_B");
    if (!lever_arm_S.allFinite()) return fail("lever_arm_S");
    if (!nonneg(sigma_lever_arm_S)) return fail("sigma_lever_arm_S");
    for (Scalar g : chi2_gate)
      if (!(g > Scalar(0))) return fail("chi2_gate");  // +∞ allowed (gate off); NaN refused
    if (!frame.C_B_E0.allFinite() || !std::isfinite(frame.epoch)) return fail("frame");
    if (what) *what = "";
    return Status::ok;
  }
};

/// What the last measurement update saw (accepted or rejected).
template <class Scalar>
struct Innovation {
  int dim{0};                                                   ///< 3 or 6 (0: none yet)
  Eigen::Matrix<Scalar, 6, 1> y{Eigen::Matrix<Scalar, 6, 1>::Zero()};  ///< ẑ − z in B [m, m/s]
  Eigen::Matrix<Scalar, 6, 1> sigma{Eigen::Matrix<Scalar, 6, 1>::Zero()};  ///< √diag(S)
  Scalar nis{0};                                                ///< yᵀS⁻¹y
  Scalar t{0};                                                  ///< the fix's time of validity [s]
  bool accepted{false};
};

template <class Scalar, class Layout = ErrorState15, int History = 64, class CovScalar = nav_scalar_t<Scalar>>
class ErrorStateFilter {
  static_assert(History >= 2, "the latency history needs at least two entries");

 public:
  using NavScalar = nav_scalar_t<Scalar>;
  static constexpr int n = Layout::size;
  using layout = Layout;
  using Vec = Vec3<Scalar>;
  using VecN = Vec3<NavScalar>;
  using Mat = Mat3<CovScalar>;
  using cov_scalar = CovScalar;
  using MatN = Mat3<NavScalar>;
  using Covariance = Eigen::Matrix<CovScalar, n, n>;
  using StateVector = Eigen::Matrix<CovScalar, n, 1>;
  using Config = ErrorStateFilterConfig<Scalar>;
  using State = NavState<NavScalar>;

  ErrorStateFilter() noexcept = default;

  /// Validates and takes cfg; refused (bad_parameter, `what` names the field) with nothing changed.
  Status configure(const Config& cfg, const char** what = nullptr) noexcept {
    const Status s = cfg.validate(what);
    if (!is_ok(s)) return s;
    Mechanization<Scalar> m;
    if (!is_ok(m.configure(cfg.mechanization))) return Status::bad_parameter;
    cfg_ = cfg;
    mech_ = m;
    configured_ = true;
    initialized_ = false;
    return Status::ok;
  }

  /// Starts the filter at x0 with the configured initial σ's (P diagonal: δR, δV, φ from the
  /// config, biases σ_b² + σ_GM² (turn-on plus stationary bias instability), scale factors σ_k²,
  /// misalignments σ_M² per off-diagonal, lever arm σ_l²) and zero sensor-error estimates.
  Status initialize(const State& x0) noexcept {
    if (!configured_) return Status::bad_parameter;
    Mechanization<Scalar> m = mech_;
    const Status s = m.initialize(x0);
    if (!is_ok(s)) return s;
    mech_ = m;
    P_.setZero();
    set_diag(Layout::position, cfg_.sigma_position_B.cwiseAbs2());
    set_diag(Layout::velocity, cfg_.sigma_velocity_B.cwiseAbs2());
    set_diag(Layout::attitude, cfg_.sigma_attitude_B.cwiseAbs2());
    set_diag(Layout::gyro_bias, cfg_.imu.gyro.bias_sigma.cwiseAbs2() + cfg_.imu.gyro.bias_instability_sigma.cwiseAbs2());
    set_diag(Layout::accel_bias,
             cfg_.imu.accel.bias_sigma.cwiseAbs2() + cfg_.imu.accel.bias_instability_sigma.cwiseAbs2());
    if constexpr (Layout::has_scale_factors) {
      set_diag(Layout::gyro_scale, cfg_.imu.gyro.scale_factor_sigma.cwiseAbs2());
      set_diag(Layout::accel_scale, cfg_.imu.accel.scale_factor_sigma.cwiseAbs2());
    }
    if constexpr (Layout::has_misalignment) {
      for (int p = 0; p < 6; ++p) {
        P_(Layout::gyro_misalignment + p, Layout::gyro_misalignment + p) =
            CovScalar(cfg_.imu.gyro.misalignment_sigma) * CovScalar(cfg_.imu.gyro.misalignment_sigma);
        P_(Layout::accel_misalignment + p, Layout::accel_misalignment + p) =
            CovScalar(cfg_.imu.accel.misalignment_sigma) * CovScalar(cfg_.imu.accel.misalignment_sigma);
      }
    }
    if constexpr (Layout::has_lever_arm) set_diag(Layout::lever_arm, cfg_.sigma_lever_arm_S.cwiseAbs2());
    b_g_.setZero();
    b_a_.setZero();
    k_g_.setZero();
    k_a_.setZero();
    mis_ = Misalignments{};
    lever_S_ = cfg_.lever_arm_S.template cast<NavScalar>();
    acc_dtheta_.setZero();
    acc_dv_.setZero();
    acc_H_ = NavScalar(0);
    omega_S_.setZero();
    hist_count_ = 0;
    hist_head_ = 0;
    push_history(mech_.state(), VecN::Zero(), VecN::Zero(), VecN::Zero(), NavScalar(0));
    last_update_t_ = -std::numeric_limits<NavScalar>::infinity();
    accepted_ = rejected_ = consecutive_rejections_ = 0;
    innovation_ = Innovation<CovScalar>{};
    dx_last_.setZero();
    P_prior_ = P_;
    Phi_acc_.setIdentity();
    initialized_ = true;
    return Status::ok;
  }

  /// Increment form: one raw IMU sample (Δθ̃_S, Δṽ_S over dt), compensated with the current
  /// estimates, into the mechanization; at the end of each update interval the covariance is
  /// propagated. On failure nothing changes (the mechanization is restored).
  [[nodiscard]] Status step_increment(const Vec& dtheta_S, const Vec& dv_S, NavScalar dt) noexcept {
    if (!initialized_) return Status::bad_parameter;
    if (!(dtheta_S.allFinite() && dv_S.allFinite() && std::isfinite(dt))) return Status::non_finite_input;
    const Vec dth_c = compensate(dtheta_S, b_g_, k_g_, 0, Scalar(dt));
    const Vec dv_c = compensate(dv_S, b_a_, k_a_, 1, Scalar(dt));
    const bool completes = mech_.pending_samples() + 1 >= cfg_.mechanization.coning_samples;
    if (!completes || !propagate_P_) {  // (without P the interval's end cannot fail after the step)
      const Status s = mech_.step_increment(dth_c, dv_c, dt);  // unchanged on failure
      if (!is_ok(s)) return s;
      accumulate(dth_c, dv_c, dt);
      if (completes) {
        end_interval(mech_.state(), acc_dtheta_, acc_dv_, acc_H_);
        acc_dtheta_.setZero();
        acc_dv_.setZero();
        acc_H_ = NavScalar(0);
      }
      return s;
    }
    const Mechanization<Scalar> before = mech_;
    const Status s = mech_.step_increment(dth_c, dv_c, dt);
    if (!is_ok(s)) return s;
    const VecN dth = acc_dtheta_ + dth_c.template cast<NavScalar>();
    const VecN dv = acc_dv_ + dv_c.template cast<NavScalar>();
    const NavScalar H = acc_H_ + dt;
    const Status p = time_update(before.state(), mech_.state(), dth, dv, H);
    if (!is_ok(p)) {
      mech_ = before;
      return p;
    }
    acc_dtheta_.setZero();
    acc_dv_.setZero();
    acc_H_ = NavScalar(0);
    return Status::ok;
  }

  /// Rate form: raw samples at t and t + dt (mechanization step_rates), compensated; one update
  /// interval per step, Δθ ≈ ½(ω_c0 + ω_c1)·dt and Δv likewise for Φ.
  [[nodiscard]] Status step_rates(const Vec& omega0_S, const Vec& f0_S, const Vec& omega1_S, const Vec& f1_S,
                                  NavScalar dt) noexcept {
    if (!initialized_) return Status::bad_parameter;
    if (!(omega0_S.allFinite() && f0_S.allFinite() && omega1_S.allFinite() && f1_S.allFinite() &&
          std::isfinite(dt)))
      return Status::non_finite_input;
    const Vec w0 = compensate(omega0_S, b_g_, k_g_, 0, Scalar(1));
    const Vec w1 = compensate(omega1_S, b_g_, k_g_, 0, Scalar(1));
    const Vec f0 = compensate(f0_S, b_a_, k_a_, 1, Scalar(1));
    const Vec f1 = compensate(f1_S, b_a_, k_a_, 1, Scalar(1));
    const Mechanization<Scalar> before = mech_;
    const Status s = mech_.step_rates(w0, f0, w1, f1, dt);
    if (!is_ok(s)) return s;
    const VecN dth = (NavScalar(0.5) * dt) * (w0 + w1).template cast<NavScalar>();
    const VecN dv = (NavScalar(0.5) * dt) * (f0 + f1).template cast<NavScalar>();
    const Status p = time_update(before.state(), mech_.state(), dth, dv, dt);
    if (!is_ok(p)) mech_ = before;
    return p;
  }

  /// Measurement update with one GNSS fix (header comment): validated, mapped into B, gated,
  /// applied at its time of validity, fed back. Returns ok, measurement_rejected (gate; counted),
  /// out_of_sequence, not_positive_definite, or a validation status; only ok changes the state.
  [[nodiscard]] Status update_gnss(const GnssFix<NavScalar>& fix, const char** what = nullptr) noexcept {
    if (!initialized_) return Status::bad_parameter;
    const Status v = fix.validate(what);
    if (!is_ok(v)) return v;
    return update(fix);
  }

  /// A gain computed by another run of the filter (analysis/aided_monte_carlo.hpp: the filter run
  /// along the truth gives every Monte Carlo realization its gains): the fix's time of validity,
  /// its dimension, the gain K (n × dim, before the reset; first dim columns) and S⁻¹ for the gate.
  struct ScheduledGain {
    NavScalar t{0};
    int dim{0};
    Eigen::Matrix<CovScalar, n, 6> K{Eigen::Matrix<CovScalar, n, 6>::Zero()};
    Eigen::Matrix<CovScalar, 6, 6> S_inv{Eigen::Matrix<CovScalar, 6, 6>::Zero()};
    Eigen::Matrix<CovScalar, 6, 1> sigma{Eigen::Matrix<CovScalar, 6, 1>::Zero()};  ///< √diag(S)
  };

  /// Measurement update with a given gain instead of the filter's own (ScheduledGain): the
  /// innovation y of this filter's navigated state at the fix's time (as update_gnss), NIS =
  /// yᵀ·S⁻¹·y against the gate, δx̂ = K·y fed back; P is not touched (run with
  /// propagate_covariance(false)). bad_parameter if the gain is for another fix (dimension, or a
  /// time of validity off by more than 10⁻⁹·(1 + |t|)); otherwise as update_gnss.
  [[nodiscard]] Status update_gnss_scheduled(const GnssFix<NavScalar>& fix, const ScheduledGain& g,
                                             const char** what = nullptr) noexcept {
    if (!initialized_) return Status::bad_parameter;
    const Status v = fix.validate(what);
    if (!is_ok(v)) return v;
    const int d = fix.has_position && fix.has_velocity ? 6 : 3;
    if (g.dim != d || !(std::abs(g.t - fix.t) <= NavScalar(1e-9) * (NavScalar(1) + std::abs(fix.t)))) {
      if (what) *what = "gain (computed for another fix)";
      return Status::bad_parameter;
    }
    return update_scheduled(fix, g);
  }

  /// Off: the time update propagates only the state (no Φ, no P), for a filter that takes its
  /// gains from a schedule (update_gnss_scheduled); P stays as it was. On by default.
  void propagate_covariance(bool on) noexcept { propagate_P_ = on; }

  // ---- accessors ----
  const State& state() const noexcept { return mech_.state(); }
  const Mechanization<Scalar>& mechanization() const noexcept { return mech_; }
  const Covariance& covariance() const noexcept { return P_; }
  const Config& config() const noexcept { return cfg_; }
  bool initialized() const noexcept { return initialized_; }
  /// Estimated sensor errors in the sensor's own units (what the compensation subtracts).
  const VecN& gyro_bias_S() const noexcept { return b_g_; }   ///< [rad/s]
  const VecN& accel_bias_S() const noexcept { return b_a_; }  ///< [m/s²]
  const VecN& gyro_scale() const noexcept { return k_g_; }    ///< [-] (zero unless ScaleFactors)
  const VecN& accel_scale() const noexcept { return k_a_; }   ///< [-]
  /// Estimated misalignments M̂ (zero diagonal) [rad] (zero unless Misalignment).
  MatN gyro_misalignment() const noexcept {
    if constexpr (Layout::has_misalignment) return mis_.M_g;
    return MatN::Zero();
  }
  MatN accel_misalignment() const noexcept {
    if constexpr (Layout::has_misalignment) return mis_.M_a;
    return MatN::Zero();
  }
  const VecN& lever_arm_S() const noexcept { return lever_S_; }  ///< [m]
  std::uint64_t accepted_count() const noexcept { return accepted_; }
  std::uint64_t rejected_count() const noexcept { return rejected_; }
  /// Fixes rejected since the last accepted one (a diverging filter rejects them in a row).
  std::uint64_t consecutive_rejections() const noexcept { return consecutive_rejections_; }
  const Innovation<CovScalar>& innovation() const noexcept { return innovation_; }
  /// The correction δx̂ = K·y fed back by the last accepted update (zero before the first).
  const StateVector& last_correction() const noexcept { return dx_last_; }
  /// P just before the last accepted update (its prior, P⁻), for a smoother.
  const Covariance& prior_covariance() const noexcept { return P_prior_; }
  /// Φ(t_now, t_mark): the product of the update intervals' transitions since mark_transition()
  /// (identity right after it), for a smoother on the caller's own output grid (a fixed-interval
  /// RTS smoother needs Φ between its grid points and the prior/posterior P at them). Kept only
  /// when accumulate_transition(true) is set: it costs one n×n product per update interval.
  const Covariance& transition_since_mark() const noexcept { return Phi_acc_; }
  /// The last update interval's Φ, its noise input Γ (9×6, for [δθ, δa]) and length H: with
  /// them and the last accepted update's I − K·H, K and reset Jacobian, an analysis propagates
  /// another covariance along the filter's own gains (analysis/aided_covariance.hpp: the true
  /// error covariance of a mismodelled filter).
  const Covariance& last_transition() const noexcept { return Phi_last_; }
  const Eigen::Matrix<CovScalar, 9, 6>& last_noise_input() const noexcept { return Gam_last_; }
  NavScalar last_interval() const noexcept { return H_last_; }
  /// That interval's summed compensated increments Δθ, Δv (the scale-factor columns of Φ are
  /// −Γ·diag(Δθ), −Γ·diag(Δv), the misalignment δM_ij's −Γ_i·Δθ_j: an analysis whose truth has
  /// scale factors this layout lacks).
  const VecN& last_dtheta() const noexcept { return dth_last_; }
  const VecN& last_dv() const noexcept { return dv_last_; }
  const Covariance& last_update_map() const noexcept { return IKH_last_; }            ///< G·(I − K·H)
  const Eigen::Matrix<CovScalar, n, 6>& last_gain() const noexcept { return K_last_; }  ///< G·K (first dim columns)
  /// The last accepted update's gain as another filter takes it (update_gnss_scheduled).
  const ScheduledGain& last_scheduled_gain() const noexcept { return gain_last_; }
  int last_update_dim() const noexcept { return dim_last_; }
  void mark_transition() noexcept { Phi_acc_.setIdentity(); }
  void accumulate_transition(bool on) noexcept {
    accumulate_phi_ = on;
    Phi_acc_.setIdentity();
  }

 private:
  struct HistoryEntry {
    NavScalar t{0};
    Quat<NavScalar> q_B_S{Quat<NavScalar>::Identity()};
    VecN V_B{VecN::Zero()}, R_B{VecN::Zero()};
    VecN omega_S{VecN::Zero()};                       ///< compensated rate over the interval ending here
    VecN dtheta{VecN::Zero()}, dv{VecN::Zero()};      ///< that interval's summed increments
    NavScalar H{0};                                   ///< its length (0 for the first entry)
  };

  /// P ⪰ 0 judged on its correlation form D^{-1/2}·P·D^{-1/2} (D = diag P; a state of zero σ,
  /// e.g. an unmodelled bias, keeps a zero row and is left out), whose pivoted LDLᵀ pivots must
  /// exceed −n·ε: scale-free, so the 14 decades between a position and a bias variance do not
  /// set the tolerance, and a float P whose tilt–bias correlation is 1 − 10⁻⁴ still passes.
  static bool positive_semidefinite(const Covariance& P) noexcept {
    StateVector d;
    for (int i = 0; i < n; ++i) {
      if (!(P(i, i) >= CovScalar(0))) return false;
      d(i) = P(i, i) > CovScalar(0) ? CovScalar(1) / std::sqrt(P(i, i)) : CovScalar(0);
    }
    const Covariance Cr = d.asDiagonal() * P * d.asDiagonal();
    const Eigen::LDLT<Covariance> ldlt(Cr);
    if (ldlt.info() != Eigen::Success) return false;
    return (ldlt.vectorD().array() >= -CovScalar(n) * Constants<CovScalar>::epsilon()).all();
  }

  void set_diag(int i, const Vec& v) noexcept {
    for (int j = 0; j < 3; ++j) P_(i + j, i + j) = CovScalar(v(j));
  }

  /// (raw − b·dt) ⊘ (1 + k), or (I + diag(k) + M)⁻¹·(raw − b·dt) with the misalignment states
  /// (triad 0 the gyro, 1 the accelerometer: the inverse refresh_compensation keeps).
  Vec compensate(const Vec& raw, const VecN& b, const VecN& k, int triad, Scalar dt) const noexcept {
    Vec out;
    if constexpr (Layout::has_misalignment) {
      VecN r;
      for (int j = 0; j < 3; ++j) r(j) = NavScalar(raw(j)) - b(j) * NavScalar(dt);
      out = ((triad == 0 ? mis_.Ainv_g : mis_.Ainv_a) * r).template cast<Scalar>();
    } else {
      static_cast<void>(triad);
      for (int j = 0; j < 3; ++j) out(j) = Scalar((NavScalar(raw(j)) - b(j) * NavScalar(dt)) / (NavScalar(1) + k(j)));
    }
    return out;
  }

  /// (I + diag(k̂) + M̂)⁻¹ of each triad after the estimates change (the misalignment layouts).
  void refresh_compensation() noexcept {
    if constexpr (Layout::has_misalignment) {
      MatN A = MatN::Identity() + mis_.M_g;
      A.diagonal() += k_g_;
      mis_.Ainv_g = A.inverse();
      A = MatN::Identity() + mis_.M_a;
      A.diagonal() += k_a_;
      mis_.Ainv_a = A.inverse();
    }
  }

  void accumulate(const Vec& dth, const Vec& dv, NavScalar dt) noexcept {
    acc_dtheta_ += dth.template cast<NavScalar>();
    acc_dv_ += dv.template cast<NavScalar>();
    acc_H_ += dt;
  }

  MatN gravity_gradient(const VecN& R_B) const noexcept {
    if (!cfg_.mechanization.gravity_on) return MatN::Zero();
    return detail::gravity_gradient_B(cfg_.mechanization.gravity, R_B);
  }

  /// Φ of one update interval (header comment) from the state before it (x0, R1 after it) and its
  /// compensated increments; Γ of the increment errors [δθ, δa] returned alongside (for Q_d).
  void transition(const Quat<NavScalar>& q0, const VecN& R0, const VecN& R1, const VecN& dth, const VecN& dv,
                  NavScalar H, Eigen::Matrix<NavScalar, n, n>& F, Eigen::Matrix<NavScalar, 9, 6>& Gam) const noexcept {
    using MN = MatN;
    const MN I = MN::Identity();
    const MN C = q0.toRotationMatrix();
    const MN Kth = skew(dth), Kdv = skew(dv);
    const VecN a = C * (dv + NavScalar(0.5) * dth.cross(dv));
    const VecN b = H * (C * (NavScalar(0.5) * dv + dth.cross(dv) / NavScalar(6)));
    const MN G0 = gravity_gradient(R0), G1 = gravity_gradient(R1);
    F.setIdentity();
    const MN ARR = I + (NavScalar(0.5) * H * H) * G0;
    F.template block<3, 3>(0, 0) = ARR;
    F.template block<3, 3>(0, 3) = H * I;
    F.template block<3, 3>(0, 6) = skew(b);
    F.template block<3, 3>(3, 0) = (NavScalar(0.5) * H) * (G0 + G1 * ARR);
    F.template block<3, 3>(3, 3) = I + (NavScalar(0.5) * H * H) * G1;
    F.template block<3, 3>(3, 6) = skew(a) + (NavScalar(0.5) * H) * (G1 * skew(b));
    const MN GRth = (-H / NavScalar(6)) * (C * Kdv);
    const MN GRa = H * (C * (NavScalar(0.5) * I + Kth / NavScalar(6)));
    Gam.template block<3, 3>(0, 0) = GRth;
    Gam.template block<3, 3>(0, 3) = GRa;
    Gam.template block<3, 3>(3, 0) = NavScalar(-0.5) * (C * Kdv) + (NavScalar(0.5) * H) * (G1 * GRth);
    Gam.template block<3, 3>(3, 3) = C * (I + NavScalar(0.5) * Kth) + (NavScalar(0.5) * H) * (G1 * GRa);
    Gam.template block<3, 3>(6, 0) = -(C * detail::left_jacobian_so3(dth));
    Gam.template block<3, 3>(6, 3) = MN::Zero();
    // δθ = −H·δb_g − diag(Δθ)·δk_g (+ noise), δa = −H·δb_a − diag(Δv)·δk_a (+ noise).
    F.template block<9, 3>(0, Layout::gyro_bias) = -H * Gam.template block<9, 3>(0, 0);
    F.template block<9, 3>(0, Layout::accel_bias) = -H * Gam.template block<9, 3>(0, 3);
    if constexpr (Layout::has_scale_factors) {
      F.template block<9, 3>(0, Layout::gyro_scale) = -(Gam.template block<9, 3>(0, 0) * dth.asDiagonal());
      F.template block<9, 3>(0, Layout::accel_scale) = -(Gam.template block<9, 3>(0, 3) * dv.asDiagonal());
    }
    if constexpr (Layout::has_misalignment) {  // δθ_i = −δM_ij·Δθ_j, δa_i = −δM_ij·Δv_j (header comment)
      for (int p = 0; p < 6; ++p) {
        const int i = misalignment_row(p), j = misalignment_col(p);
        F.template block<9, 1>(0, Layout::gyro_misalignment + p) = -dth(j) * Gam.template block<9, 1>(0, i);
        F.template block<9, 1>(0, Layout::accel_misalignment + p) = -dv(j) * Gam.template block<9, 1>(0, 3 + i);
      }
    }
  }

  Status time_update(const State& x0, const State& x1, const VecN& dth, const VecN& dv, NavScalar H) noexcept {
    if (!propagate_P_) {  // scheduled gains: the state's history only (step_rates; step_increment's own)
      end_interval(x1, dth, dv, H);
      return Status::ok;
    }
    Eigen::Matrix<NavScalar, n, n> F;
    Eigen::Matrix<NavScalar, 9, 6> Gam;
    transition(x0.q_B_S, x0.R_B, x1.R_B, dth, dv, H, F, Gam);
    const Eigen::Matrix<CovScalar, n, n> Fs = F.template cast<CovScalar>();
    // Φ·P·Φᵀ by blocks: Φ = [[A, B], [0, I]] (A 9×9 on δR, δV, φ; B 9×k on the k = n − 9 sensor
    // and lever-arm states, constant over the interval), so with X = A·P₁₂ + B·P₂₂:
    //   P⁺₁₁ = (A·P₁₁ + B·P₂₁)·Aᵀ + X·Bᵀ,  P⁺₁₂ = X,  P⁺₂₂ = P₂₂   (about half the dense products).
    constexpr int k = n - 9;
    const auto A = Fs.template topLeftCorner<9, 9>();
    const auto B = Fs.template topRightCorner<9, k>();
    const Eigen::Matrix<CovScalar, 9, k> X =
        A.lazyProduct(P_.template topRightCorner<9, k>()) + B.lazyProduct(P_.template bottomRightCorner<k, k>());
    const Eigen::Matrix<CovScalar, 9, 9> Y =
        A.lazyProduct(P_.template topLeftCorner<9, 9>()) + B.lazyProduct(P_.template bottomLeftCorner<k, 9>());
    Covariance Pn;
    Pn.template topLeftCorner<9, 9>() = Y.lazyProduct(A.transpose()) + X.lazyProduct(B.transpose());
    Pn.template topRightCorner<9, k>() = X;
    Pn.template bottomLeftCorner<k, 9>() = X.transpose();
    Pn.template bottomRightCorner<k, k>() = P_.template bottomRightCorner<k, k>();
    // Q_d: white noise through Γ, bias random walk and Gauss–Markov drive on the bias states.
    const auto& g = cfg_.imu.gyro;
    const auto& ac = cfg_.imu.accel;
    Eigen::Matrix<CovScalar, 6, 1> wn;
    wn << g.white_noise_density.cwiseAbs2().template cast<CovScalar>(),
        ac.white_noise_density.cwiseAbs2().template cast<CovScalar>();
    const Eigen::Matrix<CovScalar, 9, 6> Gs = Gam.template cast<CovScalar>();
    Pn.template topLeftCorner<9, 9>() += (Gs * (CovScalar(H) * wn).asDiagonal()).eval().lazyProduct(Gs.transpose());
    const Vec3<CovScalar> qg = (g.rate_random_walk.cwiseAbs2() +
                                (Scalar(2) / g.bias_instability_time) * g.bias_instability_sigma.cwiseAbs2())
                                   .template cast<CovScalar>();
    const Vec3<CovScalar> qa = (ac.rate_random_walk.cwiseAbs2() +
                                (Scalar(2) / ac.bias_instability_time) * ac.bias_instability_sigma.cwiseAbs2())
                                   .template cast<CovScalar>();
    for (int j = 0; j < 3; ++j) {
      Pn(Layout::gyro_bias + j, Layout::gyro_bias + j) += CovScalar(H) * qg(j);
      Pn(Layout::accel_bias + j, Layout::accel_bias + j) += CovScalar(H) * qa(j);
    }
    Pn = (CovScalar(0.5) * (Pn + Pn.transpose())).eval();  // eval: no aliasing through the transpose
    if (!Pn.allFinite()) return Status::non_finite_result;
    P_ = Pn;
    Phi_last_ = Fs;
    Gam_last_ = Gs;
    H_last_ = H;
    dth_last_ = dth;
    dv_last_ = dv;
    if (accumulate_phi_) Phi_acc_ = detail::lazy_product(Fs, Phi_acc_);
    end_interval(x1, dth, dv, H);
    return Status::ok;
  }

  /// The end of an update interval in the state's history: x1 after it, its compensated
  /// increments and length H (the rate ω_S = Δθ/H the lever arm's velocity uses).
  void end_interval(const State& x1, const VecN& dth, const VecN& dv, NavScalar H) noexcept {
    omega_S_ = dth / H;
    push_history(x1, omega_S_, dth, dv, H);
  }

  void push_history(const State& x, const VecN& omega, const VecN& dth, const VecN& dv, NavScalar H) noexcept {
    HistoryEntry& e = hist_[std::size_t(hist_head_)];
    e.t = x.t;
    e.q_B_S = x.q_B_S;
    e.V_B = x.V_B;
    e.R_B = x.R_B;
    e.omega_S = omega;
    e.dtheta = dth;
    e.dv = dv;
    e.H = H;
    hist_head_ = (hist_head_ + 1) % History;
    if (hist_count_ < History) ++hist_count_;
  }

  /// Entry i back from the newest (0 = newest).
  const HistoryEntry& back(int i) const noexcept {
    return hist_[std::size_t((hist_head_ - 1 - i + 2 * History) % History)];
  }

  using Vec6C = Eigen::Matrix<CovScalar, 6, 1>;
  using Mat6N = Eigen::Matrix<CovScalar, 6, n>;
  using Mat6C = Eigen::Matrix<CovScalar, 6, 6>;

  /// What fix measures (header comment): y = ẑ − z of the navigated state at its time t_m, H_m at
  /// t_m and R, in the first *dim = 3 or 6 rows (position before velocity). The rows after *dim
  /// are zero in y and H_m and the identity in R, so that one 6-row update serves both dimensions:
  /// their blocks of S are the identity and of H·P·Hᵀ, K, K·H and K·R·Kᵀ exact zeros (and one
  /// instantiation of the update, not two, is compiled). with_lag: also Φ(t_now, t_m) (*lagged:
  /// t_m before the last update interval's end).
  Status measurement(const GnssFix<NavScalar>& fix, bool with_lag, Vec6C& y, Mat6N& Hm, Mat6C& Rm,
                     Eigen::Matrix<CovScalar, n, n>& Phi, bool& lagged, int* dim) const noexcept {
    const NavScalar t_now = mech_.state().t;
    const NavScalar tm = fix.t;
    const NavScalar tol = NavScalar(1e-9) * (NavScalar(1) + std::abs(t_now));
    if (!(tm <= t_now + tol) || !(tm > last_update_t_)) return Status::out_of_sequence;
    // The history entry j with t_j ≤ t_m (searched from the newest back).
    int j = 0;
    while (j < hist_count_ && back(j).t > tm + tol) ++j;
    if (j >= hist_count_) return Status::out_of_sequence;  // older than the history
    // Navigated state at t_m: between back(j) (t_j ≤ t_m) and back(j−1) (after it), if any.
    const HistoryEntry& e0 = back(j);
    Quat<NavScalar> q = e0.q_B_S;
    VecN R = e0.R_B, V = e0.V_B, omega = e0.omega_S;
    Phi.setIdentity();  // Φ(t_now, t_m)
    lagged = j > 0;
    if (j > 0) {
      const HistoryEntry& e1 = back(j - 1);
      const NavScalar h = e1.H;
      const NavScalar s = (tm - e0.t) / h;  // ∈ [0, 1)
      // Cubic Hermite for R (derivative V), linear V, normalised linear q (header comment).
      const NavScalar h00 = (NavScalar(1) + NavScalar(2) * s) * (NavScalar(1) - s) * (NavScalar(1) - s);
      const NavScalar h10 = s * (NavScalar(1) - s) * (NavScalar(1) - s);
      const NavScalar h01 = s * s * (NavScalar(3) - NavScalar(2) * s);
      const NavScalar h11 = s * s * (s - NavScalar(1));
      R = h00 * e0.R_B + (h10 * h) * e0.V_B + h01 * e1.R_B + (h11 * h) * e1.V_B;
      V = (NavScalar(1) - s) * e0.V_B + s * e1.V_B;
      Quat<NavScalar> q1 = e1.q_B_S;
      if (q1.dot(q) < NavScalar(0)) q1.coeffs() = -q1.coeffs();
      q.coeffs() = (NavScalar(1) - s) * q.coeffs() + s * q1.coeffs();
      q.normalize();
      omega = e1.omega_S;
      // Φ over the lag: the whole intervals after e1, then the part (t_m, t_e1] of e1's interval
      // as I + (1 − s)(Φ_e1 − I) (first order in the fraction).
      Eigen::Matrix<NavScalar, n, n> F;
      Eigen::Matrix<NavScalar, 9, 6> Gam;
      for (int i = with_lag ? j - 1 : -1; i >= 0; --i) {
        const HistoryEntry& a = back(i + 1);
        const HistoryEntry& b = back(i);
        transition(a.q_B_S, a.R_B, b.R_B, b.dtheta, b.dv, b.H, F, Gam);
        Eigen::Matrix<CovScalar, n, n> Fs = F.template cast<CovScalar>();
        if (i == j - 1) {
          Fs = Eigen::Matrix<CovScalar, n, n>::Identity() +
               CovScalar(NavScalar(1) - s) * (Fs - Eigen::Matrix<CovScalar, n, n>::Identity());
        }
        Phi = detail::lazy_product(Fs, Phi);
      }
    }
    const MatN C = q.toRotationMatrix();
    const MatN C_B_E = cfg_.frame.C_B_E(tm);
    // The fix's NED axes at its own geodetic position.
    const Geodetic<NavScalar> geo = geodetic_from_ecef(fix.r_E);
    const MatN C_B_N = C_B_E * ecef_from_ned_matrix(geo.lat, geo.lon);
    y.setZero();
    Hm.setZero();
    Rm.setIdentity();
    int row = 0;
    const VecN l = lever_S_;
    if (fix.has_position) {
      const VecN Cl = C * l;
      const VecN z = C_B_E * fix.r_E;
      y.template segment<3>(row) = (R + Cl - z).template cast<CovScalar>();
      Hm.template block<3, 3>(row, Layout::position) = Mat::Identity();
      Hm.template block<3, 3>(row, Layout::attitude) = skew(Cl).template cast<CovScalar>();
      if constexpr (Layout::has_lever_arm) Hm.template block<3, 3>(row, Layout::lever_arm) = C.template cast<CovScalar>();
      Rm.template block<3, 3>(row, row) =
          (C_B_N * fix.sigma_r_ned.cwiseAbs2().asDiagonal() * C_B_N.transpose()).template cast<CovScalar>();
      row += 3;
    }
    if (fix.has_velocity) {
      const VecN r_E = fix.r_E;
      const VecN w_E(NavScalar(0), NavScalar(0), Constants<NavScalar>::earth_rate());
      const VecN z = C_B_E * (fix.v_E + w_E.cross(r_E));
      const VecN Cwl = C * omega.cross(l);
      y.template segment<3>(row) = (V + Cwl - z).template cast<CovScalar>();
      Hm.template block<3, 3>(row, Layout::velocity) = Mat::Identity();
      Hm.template block<3, 3>(row, Layout::attitude) = skew(Cwl).template cast<CovScalar>();
      if constexpr (Layout::has_lever_arm)
        Hm.template block<3, 3>(row, Layout::lever_arm) = (C * skew(omega)).template cast<CovScalar>();
      Rm.template block<3, 3>(row, row) =
          (C_B_N * fix.sigma_v_ned.cwiseAbs2().asDiagonal() * C_B_N.transpose()).template cast<CovScalar>();
      row += 3;
    }
    *dim = row;
    return Status::ok;
  }

  /// Fills innovation_ (the first d entries of y and sigma) and applies the gate; false (counted)
  /// if the fix is rejected.
  bool gate(const Vec6C& y, const Vec6C& sigma, CovScalar nis, int d, NavScalar tm) noexcept {
    innovation_.dim = d;
    innovation_.y.setZero();
    innovation_.sigma.setZero();
    for (int i = 0; i < d; ++i) {
      innovation_.y(i) = y(i);
      innovation_.sigma(i) = sigma(i);
    }
    innovation_.nis = nis;
    innovation_.t = CovScalar(tm);
    innovation_.accepted = false;
    if (!(nis <= CovScalar(cfg_.chi2_gate[std::size_t(d - 1)]))) {
      ++rejected_;
      ++consecutive_rejections_;
      return false;
    }
    return true;
  }

  /// The mechanization corrected by dx (a copy: *m), or its refusal.
  Status corrected(const StateVector& dx, Mechanization<Scalar>* m) const noexcept {
    *m = mech_;
    return m->correct(dx.template segment<3>(Layout::position).template cast<NavScalar>(),
                      dx.template segment<3>(Layout::velocity).template cast<NavScalar>(),
                      dx.template segment<3>(Layout::attitude).template cast<NavScalar>());
  }

  /// Feedback of an accepted update (header comment): the corrected mechanization m, the sensor
  /// and lever-arm estimates, the history restarted at the corrected state, the counters.
  void commit(const Mechanization<Scalar>& m, const StateVector& dx) noexcept {
    const NavScalar t_now = mech_.state().t;
    mech_ = m;
    dx_last_ = dx;
    b_g_ -= dx.template segment<3>(Layout::gyro_bias).template cast<NavScalar>();
    b_a_ -= dx.template segment<3>(Layout::accel_bias).template cast<NavScalar>();
    if constexpr (Layout::has_scale_factors) {
      k_g_ -= dx.template segment<3>(Layout::gyro_scale).template cast<NavScalar>();
      k_a_ -= dx.template segment<3>(Layout::accel_scale).template cast<NavScalar>();
    }
    if constexpr (Layout::has_misalignment) {
      for (int p = 0; p < 6; ++p) {
        const int i = misalignment_row(p), j = misalignment_col(p);
        mis_.M_g(i, j) -= NavScalar(dx(Layout::gyro_misalignment + p));
        mis_.M_a(i, j) -= NavScalar(dx(Layout::accel_misalignment + p));
      }
    }
    refresh_compensation();
    if constexpr (Layout::has_lever_arm) lever_S_ -= dx.template segment<3>(Layout::lever_arm).template cast<NavScalar>();
    // The history before now holds the uncorrected states: no later fix may refer to them.
    last_update_t_ = t_now;
    hist_count_ = 0;
    hist_head_ = 0;
    push_history(mech_.state(), omega_S_, VecN::Zero(), VecN::Zero(), NavScalar(0));
    innovation_.accepted = true;
    ++accepted_;
    consecutive_rejections_ = 0;
  }

  /// The update of update_gnss (header comment), for a fix of d = 3 or 6 dimensions held in the
  /// 6-row form of measurement().
  Status update(const GnssFix<NavScalar>& fix) noexcept {
    Vec6C y;
    Mat6N Hm;
    Mat6C Rm;
    Eigen::Matrix<CovScalar, n, n> Phi;
    bool lagged = false;
    int d = 0;
    const Status ms = measurement(fix, true, y, Hm, Rm, Phi, lagged, &d);
    if (!is_ok(ms)) return ms;
    // Sensitivity to the error at t_now: H_now = H_m·Φ⁻¹ (solve Φᵀ·H_nowᵀ = H_mᵀ).
    Mat6N Hn = Hm;
    if (lagged) {
      const Eigen::PartialPivLU<Eigen::Matrix<CovScalar, n, n>> lu(Phi.transpose());
      Hn = lu.solve(Hm.transpose()).transpose();
    }
    if (!(y.allFinite() && Hn.allFinite() && Rm.allFinite())) return Status::non_finite_result;
    const Eigen::Matrix<CovScalar, n, 6> PHt = detail::lazy_product(P_, Hn.transpose());
    Mat6C S = detail::lazy_product(Hn, PHt) + Rm;
    S = (CovScalar(0.5) * (S + S.transpose())).eval();
    const Eigen::LLT<Mat6C> llt(S);
    if (llt.info() != Eigen::Success) return Status::not_positive_definite;
    const CovScalar nis = y.dot(llt.solve(y));
    const Vec6C sigma = S.diagonal().cwiseSqrt();
    if (!gate(y, sigma, nis, d, fix.t)) return Status::measurement_rejected;
    const Eigen::Matrix<CovScalar, n, 6> K = llt.solve(PHt.transpose()).transpose();
    const Eigen::Matrix<CovScalar, n, n> IKH = Eigen::Matrix<CovScalar, n, n>::Identity() - detail::lazy_product(K, Hn);
    Covariance Pp = detail::lazy_product(detail::lazy_product(IKH, P_), IKH.transpose()) +
                    detail::lazy_product(detail::lazy_product(K, Rm), K.transpose());
    const StateVector dx = K * y;
    // Reset for the multiplicative attitude correction: φ⁺ = (I + ½[φ̂×])·φ − φ̂ (header comment).
    const Vec3<CovScalar> phi_hat = dx.template segment<3>(Layout::attitude);
    Eigen::Matrix<CovScalar, n, n> Gr = Eigen::Matrix<CovScalar, n, n>::Identity();
    if (phi_hat.squaredNorm() > CovScalar(0)) {
      Gr.template block<3, 3>(Layout::attitude, Layout::attitude) += CovScalar(0.5) * skew(phi_hat);
      Pp = detail::lazy_product(detail::lazy_product(Gr, Pp), Gr.transpose());
    }
    Pp = (CovScalar(0.5) * (Pp + Pp.transpose())).eval();
    if (!(Pp.allFinite() && dx.allFinite())) return Status::non_finite_result;
    if (!positive_semidefinite(Pp)) return Status::not_positive_definite;
    Mechanization<Scalar> m;
    const Status c = corrected(dx, &m);
    if (!is_ok(c)) return c;
    P_prior_ = P_;
    IKH_last_ = detail::lazy_product(Gr, IKH);
    K_last_ = detail::lazy_product(Gr, K);  // the columns after d are zero (measurement())
    dim_last_ = d;
    gain_last_.t = fix.t;
    gain_last_.dim = d;
    gain_last_.K = K;
    gain_last_.S_inv = llt.solve(Mat6C::Identity());
    gain_last_.sigma = sigma;
    for (int i = d; i < 6; ++i) {  // the rows after d: S's identity block, not the fix's
      gain_last_.S_inv.row(i).setZero();
      gain_last_.S_inv.col(i).setZero();
      gain_last_.sigma(i) = CovScalar(0);
    }
    if (accumulate_phi_) Phi_acc_ = detail::lazy_product(Gr, Phi_acc_);  // the reset is part of the error's map
    P_ = Pp;
    commit(m, dx);
    return Status::ok;
  }

  Status update_scheduled(const GnssFix<NavScalar>& fix, const ScheduledGain& g) noexcept {
    Vec6C y;
    Mat6N Hm;
    Mat6C Rm;
    Eigen::Matrix<CovScalar, n, n> Phi;
    bool lagged = false;
    int d = 0;
    const Status ms = measurement(fix, false, y, Hm, Rm, Phi, lagged, &d);
    if (!is_ok(ms)) return ms;
    if (!y.allFinite()) return Status::non_finite_result;
    const CovScalar nis = y.dot(g.S_inv * y);  // S⁻¹ and K are zero after the first d rows/columns
    if (!gate(y, g.sigma, nis, d, fix.t)) return Status::measurement_rejected;
    const StateVector dx = g.K * y;
    if (!dx.allFinite()) return Status::non_finite_result;
    Mechanization<Scalar> m;
    const Status c = corrected(dx, &m);
    if (!is_ok(c)) return c;
    commit(m, dx);
    return Status::ok;
  }

  Config cfg_{};
  Mechanization<Scalar> mech_{};
  Covariance P_{Covariance::Zero()};
  VecN b_g_{VecN::Zero()}, b_a_{VecN::Zero()}, k_g_{VecN::Zero()}, k_a_{VecN::Zero()};
  /// The misalignment estimates (zero diagonal) and (I + diag(k̂) + M̂)⁻¹ per triad: a member of the
  /// misalignment layouts only (NoMisalignments, empty, in the others).
  struct MisalignmentEstimates {
    MatN M_g{MatN::Zero()}, M_a{MatN::Zero()};
    MatN Ainv_g{MatN::Identity()}, Ainv_a{MatN::Identity()};
  };
  struct NoMisalignments {};
  using Misalignments = std::conditional_t<Layout::has_misalignment, MisalignmentEstimates, NoMisalignments>;
  Misalignments mis_{};
  VecN lever_S_{VecN::Zero()};
  VecN acc_dtheta_{VecN::Zero()}, acc_dv_{VecN::Zero()};  // the pending interval's compensated sums
  NavScalar acc_H_{0};
  VecN omega_S_{VecN::Zero()};  // compensated rate of the last interval (lever-arm velocity)
  std::array<HistoryEntry, std::size_t(History)> hist_{};
  int hist_head_{0}, hist_count_{0};
  NavScalar last_update_t_{0};
  std::uint64_t accepted_{0}, rejected_{0}, consecutive_rejections_{0};
  Innovation<CovScalar> innovation_{};
  StateVector dx_last_{StateVector::Zero()};
  Covariance P_prior_{Covariance::Zero()};
  Covariance Phi_acc_{Covariance::Identity()};
  Covariance Phi_last_{Covariance::Identity()};
  Eigen::Matrix<CovScalar, 9, 6> Gam_last_{Eigen::Matrix<CovScalar, 9, 6>::Zero()};
  NavScalar H_last_{0};
  VecN dth_last_{VecN::Zero()}, dv_last_{VecN::Zero()};
  Covariance IKH_last_{Covariance::Identity()};
  Eigen::Matrix<CovScalar, n, 6> K_last_{Eigen::Matrix<CovScalar, n, 6>::Zero()};
  int dim_last_{0};
  ScheduledGain gain_last_{};
  bool accumulate_phi_{false};
  bool propagate_P_{true};
  bool configured_{false};
  bool initialized_{false};
};

}  // namespace sins
