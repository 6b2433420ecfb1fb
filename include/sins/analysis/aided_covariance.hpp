// sins/analysis/aided_covariance.hpp — linear covariance analysis of the GNSS-aided system along a
// truth trajectory (docs/aided_navigation.md §6): the filter's own covariance P(t) and the TRUE
// error covariance Σ(t) when the filter's model differs from the truth's in its noise levels.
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
// noise or a random walk mistuned, a GNSS σ claimed too small). Not yet: terms the filter has no
// state for (an unmodelled scale factor, a Gauss–Markov GNSS error, a lever arm left out), which
// need the truth's extra states augmented — refused with bad_parameter naming the field.
#pragma once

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
  /// R: reported_sigma_* with report_model_sigma = false, else the model's σ) and the true white
  /// errors (sigma_*_white_ned: R_true). No Gauss–Markov error, no lever arm (not yet modelled).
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
    if (!is_ok(gnss.validate(&w))) return fail(w);
    auto nonneg = [](const Vec3<double>& v) { return v.allFinite() && (v.array() >= 0.0).all(); };
    if (!nonneg(truth_sigma_position_B)) return fail("truth_sigma_position_B");
    if (!nonneg(truth_sigma_velocity_B)) return fail("truth_sigma_velocity_B");
    if (!nonneg(truth_sigma_attitude_B)) return fail("truth_sigma_attitude_B");
    if (!gnss.sigma_r_gm_ned.isZero(0.0)) return fail("gnss.sigma_r_gm_ned (not modelled by the aided covariance yet)");
    if (!gnss.lever_arm_S.isZero(0.0) || !filter.lever_arm_S.isZero(0.0))
      return fail("gnss.lever_arm_S (not modelled by the aided covariance yet)");
    if (!Layout::has_scale_factors &&
        !(truth_imu.gyro.scale_factor_sigma.isZero(0.0) && truth_imu.accel.scale_factor_sigma.isZero(0.0)))
      return fail("truth_imu.*.scale_factor_sigma (no scale-factor state in this layout)");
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
  return m;
}

/// The model's fix schedule with its errors removed, each fix reporting the σ the model's fixes
/// report (√(σ_white² + σ_gm²) in position, σ_white in velocity, or the reported σ's): the
/// filter's R of the model, on the truth.
inline GnssErrorParams<double> exact_fixes(const GnssErrorParams<double>& g) noexcept {
  GnssErrorParams<double> exact = g;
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
  const Status g = simulate_gnss(truth, fc.frame, exact_fixes(gnss), 0, 0, &fixes, what);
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
  auto on_interval = [&](const Filter& f) {
    const M& F = f.last_transition();
    const auto& G = f.last_noise_input();
    const double H = f.last_interval();
    for (std::size_t j = 0; j < m; ++j) {
      M Sn = F * S[j] * F.transpose();
      Sn.template topLeftCorner<9, 9>() += G * (H * models[j].wn).asDiagonal() * G.transpose();
      for (int i = 0; i < 3; ++i) {
        Sn(Layout::gyro_bias + i, Layout::gyro_bias + i) += H * models[j].qg(i);
        Sn(Layout::accel_bias + i, Layout::accel_bias + i) += H * models[j].qa(i);
      }
      S[j] = (0.5 * (Sn + Sn.transpose())).eval();
    }
  };
  auto on_fix = [&](const Filter& f, const GnssFix<double>& fix) {
    // R_true in B at the fix (the filter's R uses the reported σ; here the true white σ).
    const Mat3<double> C_B_E = cfg.filter.frame.C_B_E(fix.t);
    const Geodetic<double> geo = geodetic_from_ecef(fix.r_E);
    const Mat3<double> C_B_N = C_B_E * ecef_from_ned_matrix(geo.lat, geo.lon);
    const M& A = f.last_update_map();
    const auto& K = f.last_gain();
    for (std::size_t j = 0; j < m; ++j) {
      Eigen::Matrix<double, 6, 6> Rt = Eigen::Matrix<double, 6, 6>::Zero();
      int row = 0;
      if (fix.has_position) {
        Rt.template block<3, 3>(0, 0) = C_B_N * models[j].r2_ned.asDiagonal() * C_B_N.transpose();
        row = 3;
      }
      if (fix.has_velocity)
        Rt.template block<3, 3>(row, row) = C_B_N * models[j].v2_ned.asDiagonal() * C_B_N.transpose();
      const M Sn = A * S[j] * A.transpose() + K * Rt * K.transpose();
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

}  // namespace detail

/// Runs the analysis (header comment). On failure returns its status (what names the field) and
/// leaves *out untouched.
template <class Layout = ErrorState15>
inline Status aided_covariance(const TruthTrajectory<double>& truth, const AidedCovarianceConfig<Layout>& cfg,
                               AidedCovarianceResult<Layout::size>* out, const char** what = nullptr) {
  if (out == nullptr) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  const Status v = cfg.validate(what);
  if (!is_ok(v)) return v;
  if (!truth.consistent() || truth.t.size() < 2) {
    if (what) *what = "truth";
    return Status::size_mismatch;
  }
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
