// sins/analysis/aided_covariance.hpp — linear covariance analysis of the GNSS-aided system along a
// truth trajectory (docs/aided_navigation.md §6): the filter's own covariance P(t) and the TRUE
// error covariance Σ(t) when the filter's model differs from the truth's: in its noise levels, or by
// truth terms it has no state for.
//
// The filter (flight/error_state_filter.hpp) is run along the truth with exact IMU increments and
// exact fixes (GNSS errors zero, the fixes' reported σ the filter's R), so its navigated state stays
// on the truth and its Φ_k, Γ_k, gains K_k and reset maps are those of the linearisation about the
// truth. Σ is propagated with the same Φ and gains but the truth's noise (the standard analysis of
// a suboptimal filter whose states span the truth's, e.g. Maybeck, Stochastic Models, Estimation
// and Control, vol. 1, §6.8):
//   Σ⁻_{k+1} = Φ_k Σ⁺_k Φ_kᵀ + Γ_k diag(N_true²·H) Γ_kᵀ + diag(q_b,true·H)       (time update)
//   Σ⁺ = (G(I − K H)) Σ⁻ (G(I − K H))ᵀ + (G K) R_true (G K)ᵀ                    (each accepted fix)
// with N the white-noise densities, q_b = K² + 2σ_GM²/T_c of the bias states (as the filter's own
// Q_d), R_true the GNSS white error's covariance (GnssErrorParams σ_white, NED at the fix), G the
// attitude reset. Σ(0) from the truth's initial-error σ's and sensor σ's. With filter model =
// truth model Σ = P (to round-off); the Monte Carlo of the same system (tests) checks both.
// What it covers: mismodelled noise levels and initial σ's (a bias σ half the truth's, a white
// noise or a random walk mistuned, a GNSS σ claimed too small), and truth terms the filter has no
// state for, as truth states s appended to the filter's (docs §6.2):
//   scale factors (6: the truth's scale_factor_sigma in a layout without them), random constants
//     entering the time update through Φ's scale-factor columns B = [−Γ_θ·diag(Δθ), −Γ_a·diag(Δv)];
//   the GNSS Gauss–Markov position error g (3, NED at each fix), stepped at every scheduled fix
//     time t_i as the simulation steps it, g ← φ⊙g + w (φ = exp(−Δt/τ), E[w²] = σ²(1 − φ²)),
//     entering each accepted position fix as y = H·e − C_B_N·g − v;
//   the lever arm left out or wrong, d = l_filter − l_truth (3, a constant: its second moment d·dᵀ,
//     so Σ is the mean-square error about zero, as a Monte Carlo's RMS), entering each fix as
//     y = H·e + [C; C·[ω×]]·d − v with the truth's attitude C and rate ω at the fix.
// With S the extra states' covariance block and E the cross block:
//   time:   Σ ← FΣFᵀ + F·E·Bᵀ + B·Eᵀ·Fᵀ + B·S·Bᵀ + Q,   E ← F·E + B·S
//   fix:    Σ ← AΣAᵀ + A·E·Cᵀ + C·Eᵀ·Aᵀ + C·S·Cᵀ + GK·R·(GK)ᵀ,   E ← A·E + C·S
// with A = G(I − KH) and C the coupling: GK_r·C_B_N for g, −GK·[C; C·[ω×]] for d. Refused, naming the
// field: a fixed scale factor or misalignment, a misalignment σ, quantization (not modelled), and a
// latency of 1/rate or more with a Gauss–Markov error (its step would pass the fix).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sins/analysis/gnss_simulation.hpp"
#include "sins/flight/error_state_filter.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

template <class Layout = ErrorState15>
struct AidedCovarianceConfig {
  ErrorStateFilterConfig<double> filter{};  ///< the filter model (tuning, initial σ, frame, mechanization)
  ImuErrorParams<double> truth_imu{};       ///< the truth's IMU (bias, white noise, random walk, GM σ/T_c)
  Vec3<double> truth_sigma_position_B{Vec3<double>::Constant(10)};   ///< true initial 1σ of δR_B [m]
  Vec3<double> truth_sigma_velocity_B{Vec3<double>::Constant(0.1)};  ///< of δV_B [m/s]
  Vec3<double> truth_sigma_attitude_B{Vec3<double>::Constant(1e-3)}; ///< of φ_B [rad]
  /// The GNSS: schedule (rate, first fix, latency, outages), what the fixes report (the filter's
  /// R: reported_sigma_* with report_model_sigma = false, else the model's σ), the true white errors
  /// (sigma_*_white_ned: R_true), the Gauss–Markov position error and the true lever arm (the
  /// filter's is filter.lever_arm_S).
  GnssErrorParams<double> gnss{};
  std::size_t output_stride{200};  ///< IMU samples between outputs (k = 0, s, 2s, …)

  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* f) {
      if (what) *what = f;
      return Status::bad_parameter;
    };
    const char* w = "";
    if (!is_ok(filter.validate(&w))) return fail(w);
    if (!is_ok(truth_imu.gyro.validate(&w))) return fail("truth_imu.gyro");
    if (!is_ok(truth_imu.accel.validate(&w))) return fail("truth_imu.accel");
    if (!truth_imu.gyro.g_sensitivity.isZero(0.0) || truth_imu.gyro.g_sensitivity_sigma != 0.0)
      return fail("truth_imu.gyro.g_sensitivity (not modelled by the aided covariance)");
    if (!truth_imu.accel.g_sensitivity.isZero(0.0) || truth_imu.accel.g_sensitivity_sigma != 0.0)
      return fail("truth_imu.accel.g_sensitivity (a gyro term: an accelerometer has none)");
    if (!is_ok(gnss.validate(&w))) return fail(w);
    auto nonneg = [](const Vec3<double>& v) { return v.allFinite() && (v.array() >= 0.0).all(); };
    if (!nonneg(truth_sigma_position_B)) return fail("truth_sigma_position_B");
    if (!nonneg(truth_sigma_velocity_B)) return fail("truth_sigma_velocity_B");
    if (!nonneg(truth_sigma_attitude_B)) return fail("truth_sigma_attitude_B");
    for (const SensorErrorParams<double>* p : {&truth_imu.gyro, &truth_imu.accel}) {
      const bool gyro = p == &truth_imu.gyro;
      if (!p->scale_factor.isZero(0.0))
        return fail(gyro ? "truth_imu.gyro.scale_factor (fixed: not modelled by the aided covariance)"
                         : "truth_imu.accel.scale_factor (fixed: not modelled by the aided covariance)");
      if (!p->misalignment.isZero(0.0) || p->misalignment_sigma != 0.0)
        return fail(gyro ? "truth_imu.gyro.misalignment (not modelled by the aided covariance)"
                         : "truth_imu.accel.misalignment (not modelled by the aided covariance)");
      if (!p->quantization.isZero(0.0))
        return fail(gyro ? "truth_imu.gyro.quantization (not modelled by the aided covariance)"
                         : "truth_imu.accel.quantization (not modelled by the aided covariance)");
    }
    if (gnss.with_position && !gnss.sigma_r_gm_ned.isZero(0.0) && !(gnss.latency < gnss.period()))
      return fail("gnss.latency (with a Gauss–Markov error: below 1/rate_hz)");
    if (Layout::has_lever_arm && !(gnss.lever_arm_S - filter.lever_arm_S).isZero(0.0))
      return fail("gnss.lever_arm_S (a layout that estimates the lever arm: not modelled yet)");
    if (output_stride < 1) return fail("output_stride");
    if (what) *what = "";
    return Status::ok;
  }
};

template <int n>
struct AidedCovarianceResult {
  using Matrix = Eigen::Matrix<double, n, n>;
  std::vector<double> t;        ///< output times [s]
  std::vector<Matrix> P_filter; ///< the filter's own covariance at each output
  std::vector<Matrix> P_true;   ///< the true error covariance Σ
  std::size_t fixes_applied{0}; ///< accepted fixes (all of them: the fixes are exact)
  std::size_t size() const noexcept { return t.size(); }
};

namespace detail {

/// The truth side of one Σ (header comment): Σ(0), the white-noise densities N², the bias-state
/// drives q_b and the GNSS white σ² (NED) of R_true. From cfg's truth fields only.
template <int n>
struct AidedTruthModel {
  Eigen::Matrix<double, n, n> Sigma0{Eigen::Matrix<double, n, n>::Zero()};
  Eigen::Matrix<double, 6, 1> wn{Eigen::Matrix<double, 6, 1>::Zero()};
  Vec3<double> qg{Vec3<double>::Zero()}, qa{Vec3<double>::Zero()};
  Vec3<double> r2_ned{Vec3<double>::Zero()}, v2_ned{Vec3<double>::Zero()};
  // The truth states the filter lacks (header comment), after its n: their offsets in the extra
  // block (−1: absent), its size m and its initial second moment S0 (m × m).
  int sf{-1}, gm{-1}, lever{-1}, m{0};
  Eigen::MatrixXd S0{};
  Vec3<double> gm_phi{Vec3<double>::Ones()}, gm_q{Vec3<double>::Zero()};  ///< g ← φ⊙g + w, E[w²] = q
};

template <class Layout>
AidedTruthModel<Layout::size> aided_truth_model(const AidedCovarianceConfig<Layout>& cfg) {
  AidedTruthModel<Layout::size> m;
  auto set3 = [&](int i, const Vec3<double>& s2) {
    for (int j = 0; j < 3; ++j) m.Sigma0(i + j, i + j) = s2(j);
  };
  const auto& tg = cfg.truth_imu.gyro;
  const auto& ta = cfg.truth_imu.accel;
  set3(Layout::position, cfg.truth_sigma_position_B.cwiseAbs2());
  set3(Layout::velocity, cfg.truth_sigma_velocity_B.cwiseAbs2());
  set3(Layout::attitude, cfg.truth_sigma_attitude_B.cwiseAbs2());
  set3(Layout::gyro_bias, tg.bias_sigma.cwiseAbs2() + tg.bias_instability_sigma.cwiseAbs2());
  set3(Layout::accel_bias, ta.bias_sigma.cwiseAbs2() + ta.bias_instability_sigma.cwiseAbs2());
  if constexpr (Layout::has_scale_factors) {
    set3(Layout::gyro_scale, tg.scale_factor_sigma.cwiseAbs2());
    set3(Layout::accel_scale, ta.scale_factor_sigma.cwiseAbs2());
  }
  m.wn << tg.white_noise_density.cwiseAbs2(), ta.white_noise_density.cwiseAbs2();
  m.qg = tg.rate_random_walk.cwiseAbs2() + (2.0 / tg.bias_instability_time) * tg.bias_instability_sigma.cwiseAbs2();
  m.qa = ta.rate_random_walk.cwiseAbs2() + (2.0 / ta.bias_instability_time) * ta.bias_instability_sigma.cwiseAbs2();
  m.r2_ned = cfg.gnss.sigma_r_white_ned.cwiseAbs2();
  m.v2_ned = cfg.gnss.sigma_v_white_ned.cwiseAbs2();
  // Extra truth states (header comment), present only with a non-zero source.
  const Vec3<double> ksg = tg.scale_factor_sigma, ksa = ta.scale_factor_sigma;
  const Vec3<double> sgm = cfg.gnss.sigma_r_gm_ned;
  const Vec3<double> d = cfg.filter.lever_arm_S - cfg.gnss.lever_arm_S;
  if (!Layout::has_scale_factors && !(ksg.isZero(0.0) && ksa.isZero(0.0))) m.sf = m.m, m.m += 6;
  if (cfg.gnss.with_position && !sgm.isZero(0.0)) m.gm = m.m, m.m += 3;
  if (!d.isZero(0.0)) m.lever = m.m, m.m += 3;
  m.S0 = Eigen::MatrixXd::Zero(m.m, m.m);
  for (int j = 0; j < 3; ++j) {
    if (m.sf >= 0) {
      m.S0(m.sf + j, m.sf + j) = ksg(j) * ksg(j);
      m.S0(m.sf + 3 + j, m.sf + 3 + j) = ksa(j) * ksa(j);
    }
    if (m.gm >= 0) {
      // The simulation's step (gnss_simulation.hpp): φ = exp(−Δt/τ), drive σ²·(1 − φ²); stationary start.
      const double x = cfg.gnss.period() / cfg.gnss.tau_r_gm(j);
      m.gm_phi(j) = std::exp(-x);
      m.gm_q(j) = sgm(j) * sgm(j) * -std::expm1(-2.0 * x);
      m.S0(m.gm + j, m.gm + j) = sgm(j) * sgm(j);
    }
  }
  if (m.lever >= 0) m.S0.block(m.lever, m.lever, 3, 3) = d * d.transpose();
  return m;
}

/// The model's fix schedule with its errors removed, each fix reporting the σ the model's fixes
/// report (√(σ_white² + σ_gm²) in position, σ_white in velocity, or the reported σ's): the
/// filter's R of the model, on the truth, at the antenna the filter assumes (lever_arm_S, the
/// filter's).
inline GnssErrorParams<double> exact_fixes(const GnssErrorParams<double>& g, const Vec3<double>& lever_arm_S) noexcept {
  GnssErrorParams<double> exact = g;
  exact.lever_arm_S = lever_arm_S;  // at the antenna the filter assumes: its innovations are zero
  if (exact.report_model_sigma) {
    exact.report_model_sigma = false;
    exact.reported_sigma_r_ned = (g.sigma_r_white_ned.cwiseAbs2() + g.sigma_r_gm_ned.cwiseAbs2()).cwiseSqrt();
    exact.reported_sigma_v_ned = g.sigma_v_white_ned;
  }
  exact.sigma_r_white_ned.setZero();
  exact.sigma_v_white_ned.setZero();
  exact.sigma_r_gm_ned.setZero();
  return exact;
}

/// The filter of `fc` run along the truth on exact fixes (exact_fixes(gnss)): its navigated state
/// stays on the truth, so its Φ, gains and P are those of the linearisation about the truth.
/// Increments (or, with `rates`, the rate samples) of the truth; after each update interval
/// on_interval(f); after each applied fix on_fix(f, fix) (a fix refused as out of sequence is
/// skipped: its arrival fell between updates); at k = 0, stride, 2·stride, … on_output(f, k).
/// Returns the first refusal, `what` naming it.
template <class Scalar, class Layout, class OnInterval, class OnFix, class OnOutput>
Status filter_along_truth(const TruthTrajectory<double>& truth, const ErrorStateFilterConfig<Scalar>& fc,
                          const GnssErrorParams<double>& gnss, bool rates, std::size_t stride, OnInterval&& on_interval,
                          OnFix&& on_fix, OnOutput&& on_output, const char** what) {
  auto fail = [&](const char* f, Status s) {
    if (what) *what = f;
    return s;
  };
  GnssSimulation<double> fixes;
  const Status g = simulate_gnss(truth, fc.frame, exact_fixes(gnss, fc.lever_arm_S.template cast<double>()), 0, 0,
                                 &fixes, what);
  if (!is_ok(g)) return g;
  ErrorStateFilter<Scalar, Layout> f;
  if (!is_ok(f.configure(fc, what))) return Status::bad_parameter;
  if (!is_ok(f.initialize(truth.state(0).template cast<nav_scalar_t<Scalar>>())))
    return fail("truth (its first state)", Status::bad_parameter);
  on_output(f, std::size_t(0));
  std::size_t next = 0;  // next fix to apply
  for (std::size_t k = 1; k < truth.t.size(); ++k) {
    const double dt = truth.t[k] - truth.t[k - 1];
    const Status s = rates ? f.step_rates(truth.omega_S[k - 1].template cast<Scalar>(), truth.f_S[k - 1].template cast<Scalar>(),
                                          truth.omega_S[k].template cast<Scalar>(), truth.f_S[k].template cast<Scalar>(), dt)
                           : f.step_increment(truth.dtheta_S[k - 1].template cast<Scalar>(),
                                              truth.dv_S[k - 1].template cast<Scalar>(), dt);
    if (!is_ok(s)) return fail("truth (a sample the mechanization refused)", s);
    if (f.mechanization().pending_samples() == 0) {
      on_interval(f);
      const double t_now = double(f.state().t);
      while (next < fixes.size() && fixes.t_arrival[next] <= t_now + 1e-9 * (1.0 + t_now)) {
        const GnssFix<double>& fix = fixes.fixes[next];
        ++next;
        const Status u = f.update_gnss(fix);
        if (u == Status::out_of_sequence) continue;
        if (!is_ok(u)) return fail("the filter refused an exact fix", u);
        on_fix(f, fix);
      }
    }
    if (k % stride == 0) on_output(f, k);
  }
  return Status::ok;
}

/// One run of the filter of cfg along the truth (exact fixes reporting cfg's σ), propagating Σ_j for
/// each of the models[0…m−1] with the filter's Φ, Γ, gains and reset (header comment). Writes the
/// output times, the filter's P and Σ_j at each output; returns the status (what names the field).
template <class Layout>
Status aided_covariance_runs(const TruthTrajectory<double>& truth, const AidedCovarianceConfig<Layout>& cfg,
                             const AidedTruthModel<Layout::size>* models, std::size_t m, std::vector<double>* t_out,
                             std::vector<Eigen::Matrix<double, Layout::size, Layout::size>>* P_filter,
                             std::vector<std::vector<Eigen::Matrix<double, Layout::size, Layout::size>>>* Sigma,
                             std::size_t* fixes_applied, const char** what) {
  constexpr int n = Layout::size;
  using M = Eigen::Matrix<double, n, n>;
  std::vector<M> S(m);
  for (std::size_t j = 0; j < m; ++j) S[j] = models[j].Sigma0;
  const std::size_t n_out = (truth.t.size() - 1) / cfg.output_stride + 1;
  t_out->reserve(n_out);
  P_filter->reserve(n_out);
  Sigma->assign(m, {});
  for (auto& sj : *Sigma) sj.reserve(n_out);
  using Filter = ErrorStateFilter<double, Layout>;
  // The extra truth states (header comment): E[j] (n × m_j) and X[j] (m_j × m_j) of model j. Their
  // products are coefficient-based (lazyProduct): dynamic-size GEMM instantiations cost ~1 min of
  // compile time per translation unit for blocks of at most 12 columns.
  using Cross = Eigen::Matrix<double, n, Eigen::Dynamic>;
  std::vector<Cross> E(m);
  std::vector<Eigen::MatrixXd> X(m);
  for (std::size_t j = 0; j < m; ++j) {
    E[j] = Cross::Zero(n, models[j].m);
    X[j] = models[j].S0;
  }
  // The Gauss–Markov steps at the scheduled fix times t_i = t_first + i/rate (gnss_simulation.hpp).
  std::size_t next_step = 0;
  auto gm_steps = [&](double t_now) {
    for (;;) {
      const double t_i = cfg.gnss.first_fix_t + double(next_step) / cfg.gnss.rate_hz;
      if (!(t_i <= t_now + 1e-9 * (1.0 + std::abs(t_now)))) return;
      ++next_step;
      for (std::size_t j = 0; j < m; ++j) {
        const AidedTruthModel<n>& md = models[j];
        if (md.gm < 0) continue;
        for (int i = 0; i < 3; ++i) {
          E[j].col(md.gm + i) *= md.gm_phi(i);
          X[j].row(md.gm + i) *= md.gm_phi(i);
          X[j].col(md.gm + i) *= md.gm_phi(i);
          X[j](md.gm + i, md.gm + i) += md.gm_q(i);
        }
      }
    }
  };
  auto on_interval = [&](const Filter& f) {
    const M& F = f.last_transition();
    const auto& G = f.last_noise_input();
    const double H = f.last_interval();
    for (std::size_t j = 0; j < m; ++j) {
      const AidedTruthModel<n>& md = models[j];
      M Sn = F * S[j] * F.transpose();
      Sn.template topLeftCorner<9, 9>() += G * (H * md.wn).asDiagonal() * G.transpose();
      for (int i = 0; i < 3; ++i) {
        Sn(Layout::gyro_bias + i, Layout::gyro_bias + i) += H * md.qg(i);
        Sn(Layout::accel_bias + i, Layout::accel_bias + i) += H * md.qa(i);
      }
      if (md.m > 0) {
        Cross En = F.lazyProduct(E[j]);
        if (md.sf >= 0) {  // B: the scale-factor columns of Φ the filter's layout lacks
          Cross B = Cross::Zero(n, md.m);
          B.block(0, md.sf, 9, 3) = -(G.template leftCols<3>() * f.last_dtheta().asDiagonal());
          B.block(0, md.sf + 3, 9, 3) = -(G.template rightCols<3>() * f.last_dv().asDiagonal());
          const Cross BX = B.lazyProduct(X[j]);
          Sn += En.lazyProduct(B.transpose()) + B.lazyProduct(En.transpose()) + BX.lazyProduct(B.transpose());
          En += BX;
        }
        E[j] = En;
      }
      S[j] = (0.5 * (Sn + Sn.transpose())).eval();
    }
    gm_steps(f.state().t);
  };
  auto on_fix = [&](const Filter& f, const GnssFix<double>& fix) {
    // R_true in B at the fix (the filter's R uses the reported σ; here the true white σ).
    const Mat3<double> C_B_E = cfg.filter.frame.C_B_E(fix.t);
    const Geodetic<double> geo = geodetic_from_ecef(fix.r_E);
    const Mat3<double> C_B_N = C_B_E * ecef_from_ned_matrix(geo.lat, geo.lon);
    const M& A = f.last_update_map();
    const auto& K = f.last_gain();
    // The truth's attitude and rate at the fix (its nearest sample: the fixes of a schedule on the
    // sample grid fall on one) for the lever-arm coupling.
    const double kf = (fix.t - truth.t.front()) / truth.dt;
    const std::size_t ks = std::size_t(std::min(double(truth.t.size() - 1), std::max(0.0, std::round(kf))));
    for (std::size_t j = 0; j < m; ++j) {
      const AidedTruthModel<n>& md = models[j];
      Eigen::Matrix<double, 6, 6> Rt = Eigen::Matrix<double, 6, 6>::Zero();
      int row = 0;
      if (fix.has_position) {
        Rt.template block<3, 3>(0, 0) = C_B_N * md.r2_ned.asDiagonal() * C_B_N.transpose();
        row = 3;
      }
      if (fix.has_velocity)
        Rt.template block<3, 3>(row, row) = C_B_N * md.v2_ned.asDiagonal() * C_B_N.transpose();
      M Sn = A * S[j] * A.transpose() + K * Rt * K.transpose();
      if (md.m > 0) {
        Cross Cs = Cross::Zero(n, md.m);
        if (md.gm >= 0 && fix.has_position) Cs.middleCols(md.gm, 3) = K.template leftCols<3>() * C_B_N;
        if (md.lever >= 0) {
          const Mat3<double> C = truth.q_B_S[ks].toRotationMatrix();
          if (fix.has_position) Cs.middleCols(md.lever, 3) -= K.template leftCols<3>() * C;
          if (fix.has_velocity) Cs.middleCols(md.lever, 3) -= K.template middleCols<3>(row) * (C * skew(truth.omega_S[ks]));
        }
        const Cross AE = A.lazyProduct(E[j]);
        const Cross CX = Cs.lazyProduct(X[j]);
        Sn += AE.lazyProduct(Cs.transpose()) + Cs.lazyProduct(AE.transpose()) + CX.lazyProduct(Cs.transpose());
        E[j] = AE + CX;
      }
      S[j] = (0.5 * (Sn + Sn.transpose())).eval();
    }
    ++*fixes_applied;
  };
  auto on_output = [&](const Filter& f, std::size_t k) {
    t_out->push_back(truth.t[k]);
    P_filter->push_back(f.covariance());
    for (std::size_t j = 0; j < m; ++j) (*Sigma)[j].push_back(S[j]);
  };
  return filter_along_truth<double, Layout>(truth, cfg.filter, cfg.gnss, false, cfg.output_stride, on_interval, on_fix,
                                            on_output, what);
}

/// The checks aided_covariance and aided_error_budget share: an output (has_out), a valid
/// configuration, a consistent truth of two samples or more.
template <class Layout>
Status check_aided_inputs(const TruthTrajectory<double>& truth, const AidedCovarianceConfig<Layout>& cfg, bool has_out,
                          const char** what) {
  if (!has_out) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  const Status v = cfg.validate(what);
  if (!is_ok(v)) return v;
  if (!truth.consistent() || truth.t.size() < 2) {
    if (what) *what = "truth";
    return Status::size_mismatch;
  }
  return Status::ok;
}

}  // namespace detail

/// Runs the analysis (header comment). On failure returns its status (what names the field) and
/// leaves *out untouched.
template <class Layout = ErrorState15>
inline Status aided_covariance(const TruthTrajectory<double>& truth, const AidedCovarianceConfig<Layout>& cfg,
                               AidedCovarianceResult<Layout::size>* out, const char** what = nullptr) {
  const Status v = detail::check_aided_inputs(truth, cfg, out != nullptr, what);
  if (!is_ok(v)) return v;
  const auto model = detail::aided_truth_model(cfg);
  AidedCovarianceResult<Layout::size> r;
  std::vector<std::vector<typename AidedCovarianceResult<Layout::size>::Matrix>> sigma;
  const Status s = detail::aided_covariance_runs(truth, cfg, &model, 1, &r.t, &r.P_filter, &sigma, &r.fixes_applied, what);
  if (!is_ok(s)) return s;
  r.P_true = std::move(sigma[0]);
  *out = std::move(r);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
