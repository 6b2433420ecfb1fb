// sins/analysis/aided_replay.hpp — a recorded IMU log navigated with the GNSS-aided error-state
// filter (flight/error_state_filter.hpp): the per-sample loop over caller-owned arrays, the
// per-fix report, and the history a fixed-interval smoother needs (docs/aided_replay.md).
//
// Time base, mounting and Earth conversion as analysis/replay.hpp: row k of the log is the sample
// at t[k] (increments: over (t[k−1], t[k]], updates every N = coning_samples rows; rates: one RK4
// step per row pair), the samples are rotated into the body axes by C_S_I, the mechanization runs
// with time relative to t[0], and the Earth terms use the absolute t (double).
//
// Fixes: a time-sorted array of GnssFix<double> on the log's absolute clock. A fix is applied at
// the first update instant whose time reaches its time of validity (t_now ≥ t_fix): its latency
// t_now − t_fix is applied by the filter (the navigated state at t_fix from its history), never by
// shifting data. A fix inside one of the caller's outage windows [start, end) is not applied but
// compared with the navigated antenna position (held out: y = R̂ + Ĉl̂ − z, the state taken back to
// t_fix by −V̂·(t_now − t_fix), first order in the lag of at most one interval; S from the position
// block of P). A second fix reaching the same instant as an applied one is refused by the filter
// (out_of_sequence: reported, not applied, the run goes on).
//
// Output rows: every `output_stride`-th update instant (the first included) and every instant at
// which a fix was applied, so that between two rows the error state only propagates (what the
// smoother's recursion assumes). Per row: t, R_B, V_B, q_B_S, the Earth terms, σ = √diag P of
// position (B and NED at the navigated position), velocity (B), attitude (B), the sensor-error
// estimates and their σ. With the smoother storage set, row j also gets P⁺_j (after any update at
// j) and, for the step j → j+1, Φ_j (the product of the interval transitions, with the reset
// Jacobian the filter multiplies in at an update taken out again, so that Φ_j maps δx⁺_j to the
// error just before the update at j+1), P⁻_{j+1} (prior_covariance() if a fix was applied at j+1,
// else P there) and δx̂_{j+1} (last_correction(), zero if none); the last row's are left as given.
//
// Stops (the Status returned, outputs before it valid, never a NaN written): a failing sample
// (its Status, *failed_at = the log row), a filter update that fails (not_positive_definite,
// non_finite_result, a fix failing validation: its Status, *failed_fix = the fix index), and
// `max_consecutive_rejections` fixes in a row rejected by the gate (Status::measurement_rejected,
// *failed_fix = the last of them): a diverging filter. No heap, no exceptions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "sins/analysis/replay.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/error_state_filter.hpp"
#include "sins/flight/error_state_layout.hpp"
#include "sins/flight/gnss_fix.hpp"
#include "sins/flight/nav_state.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// What became of one fix.
enum class FixOutcome : std::int32_t {
  not_reached = 0,      ///< after the last update instant of the log
  applied = 1,          ///< accepted by the gate and fed back
  rejected = 2,         ///< refused by the χ² gate (counted)
  held_out = 3,         ///< inside an outage window: compared, not applied
  out_of_sequence = 4,  ///< a second fix at an instant that already had one (refused by the filter)
};

template <class Scalar>
struct AidedReplayConfig {
  bool increments{true};                         ///< increments (Δθ, Δv) or rates (ω, f)
  ErrorStateFilterConfig<Scalar> filter{};       ///< mechanization (gravity, N, max_dt), IMU model,
                                                 ///< initial σ, lever arm, gate; its frame is set here
  BaseFrame<double> frame{};                     ///< inertial frame of the run (absolute epoch)
  Mat3<double> C_S_I{Mat3<double>::Identity()};  ///< mounting: IMU axes → body axes
  int output_stride{1};                          ///< every stride-th update instant (≥ 1)
  int max_consecutive_rejections{10};            ///< stop after this many rejections in a row (≥ 1)
  const double* outage_start{nullptr};           ///< outage windows [start, end) [s], absolute time
  const double* outage_end{nullptr};
  std::size_t n_outages{0};
};

/// Per output row (row-major, double; each may be nullptr). n = the layout's state count.
struct AidedReplayOutputs {
  ReplayOutputs nav{};                  ///< t, R_B, V_B, q_B_S, lat, lon, height, v_ned, rpy
  std::int64_t* sample_index{nullptr};  ///< log row of the instant
  std::int32_t* updated{nullptr};       ///< 1 if a fix was applied at the instant
  double* sigma_R_B{nullptr};           ///< (3) [m]
  double* sigma_r_ned{nullptr};         ///< (3) [m], at the navigated position
  double* sigma_V_B{nullptr};           ///< (3) [m/s]
  double* sigma_attitude_B{nullptr};    ///< (3) [rad]
  double* gyro_bias_S{nullptr};         ///< (3) [rad/s] the estimate the compensation subtracts
  double* accel_bias_S{nullptr};        ///< (3) [m/s²]
  double* sigma_gyro_bias_S{nullptr};   ///< (3)
  double* sigma_accel_bias_S{nullptr};  ///< (3)
  double* lever_arm_S{nullptr};         ///< (3) [m] (the configured one unless the layout estimates it)
  double* sigma_lever_arm_S{nullptr};   ///< (3) (zero unless estimated)
  double* gyro_scale_S{nullptr};        ///< (3) [-] the scale-factor estimate k̂_g (zero unless ScaleFactors)
  double* accel_scale_S{nullptr};       ///< (3) [-] k̂_a
  double* sigma_gyro_scale_S{nullptr};  ///< (3) (zero unless estimated)
  double* sigma_accel_scale_S{nullptr}; ///< (3)
  double* gyro_misalignment_S{nullptr};  ///< (6) [rad] M̂_g's off-diagonals, misalignment_row/col order
                                         ///< (zero unless Misalignment)
  double* accel_misalignment_S{nullptr}; ///< (6) [rad] M̂_a's
  double* sigma_gyro_misalignment_S{nullptr};   ///< (6) (zero unless estimated)
  double* sigma_accel_misalignment_S{nullptr};  ///< (6)
  double* P_last{nullptr};              ///< n×n (not per row): the covariance at the last output row
  // Smoother history (header comment), n×n / n per row:
  double* P_post{nullptr};
  double* Phi{nullptr};
  double* P_prior_next{nullptr};
  double* dx_next{nullptr};
};

/// Per fix (each may be nullptr): outcome and dim are written for every fix (not_reached / 0 until
/// the run reaches it); the others only for the fixes reached.
struct AidedFixOutputs {
  std::int32_t* outcome{nullptr};  ///< FixOutcome
  double* t_applied{nullptr};      ///< absolute time of the instant it was reached [s]
  std::int32_t* dim{nullptr};      ///< 3 or 6 (0: not reached)
  double* y{nullptr};              ///< (6) innovation ẑ − z in B [m, m/s] (zero past dim)
  double* sigma{nullptr};          ///< (6) √diag S
  double* nis{nullptr};            ///< yᵀS⁻¹y
};

/// Update instants of n log rows (replay.hpp's output rows).
inline std::size_t aided_update_instants(bool increments, int coning_samples, std::size_t n) noexcept {
  return replay_output_rows(increments, coning_samples, n);
}

/// Upper bound of the output rows: ⌈instants / stride⌉ plus one per fix.
inline std::size_t aided_replay_max_rows(bool increments, int coning_samples, std::size_t n, int stride,
                                         std::size_t n_fixes) noexcept {
  const std::size_t u = aided_update_instants(increments, coning_samples, n);
  if (u == 0 || stride < 1) return 0;
  return (u + std::size_t(stride) - 1) / std::size_t(stride) + n_fixes;
}

namespace detail {
inline bool in_outage(double t, const double* s, const double* e, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i)
    if (t >= s[i] && t < e[i]) return true;
  return false;
}
}  // namespace detail

/// Runs the aided replay (header comment). x0: R_B, V_B, q_B_S at t[0] (x0.t ignored). Writes
/// *rows (output rows written), *failed_at (log row of a failing sample, else 0), *failed_fix
/// (index of a failing fix, else SIZE_MAX), *unused (trailing samples not filling an interval).
template <class Scalar, class Layout = ErrorState15>
inline Status aided_replay(const AidedReplayConfig<Scalar>& cfg, const NavState<double>& x0, const double* t,
                           const double* a, const double* b, std::size_t n, const GnssFix<double>* fixes,
                           std::size_t n_fixes, const AidedReplayOutputs& out, const AidedFixOutputs& fout,
                           std::size_t* rows, std::size_t* failed_at, std::size_t* failed_fix,
                           std::size_t* unused) noexcept {
  using N = nav_scalar_t<Scalar>;
  using Filter = ErrorStateFilter<Scalar, Layout>;
  constexpr int ns = Layout::size;
  *rows = 0;
  *failed_at = 0;
  *failed_fix = std::numeric_limits<std::size_t>::max();
  *unused = 0;
  if (n == 0) return Status::size_mismatch;
  if (cfg.output_stride < 1 || cfg.max_consecutive_rejections < 1) return Status::bad_parameter;
  if (cfg.n_outages > 0 && (!cfg.outage_start || !cfg.outage_end)) return Status::bad_parameter;
  if (n_fixes > 0 && !fixes) return Status::bad_parameter;
  for (std::size_t i = 0; i < n_fixes; ++i) {  // every fix starts as not reached
    if (fout.outcome) fout.outcome[i] = std::int32_t(FixOutcome::not_reached);
    if (fout.dim) fout.dim[i] = 0;
  }
  const double t0 = t[0];
  ErrorStateFilterConfig<Scalar> fc = cfg.filter;
  fc.frame.C_B_E0 = cfg.frame.C_B_E0.template cast<N>();
  fc.frame.epoch = N(cfg.frame.epoch - t0);  // the filter's clock is relative to t[0]
  fc.mechanization.gravity.spin_axis_B = fc.frame.spin_axis_B().template cast<N>();
  if (!cfg.increments) fc.mechanization.coning_samples = 1;
  Filter f;
  Status s = f.configure(fc);
  if (!is_ok(s)) return s;
  NavState<N> xs = x0.template cast<N>();
  xs.t = N(0);
  s = f.initialize(xs);
  if (!is_ok(s)) return s;
  const bool smooth = out.P_post || out.Phi || out.P_prior_next || out.dx_next;
  f.accumulate_transition(smooth);

  ReplayConfig<Scalar> rc;  // for replay_store's Earth conversion
  rc.increments = cfg.increments;
  rc.frame = cfg.frame;
  rc.C_S_I = cfg.C_S_I;
  std::size_t j = 0;       // next output row
  std::size_t next = 0;    // next fix not yet reached
  std::size_t instant = 0; // update instants so far
  using Cov = typename Filter::Covariance;
  auto store_mat = [&](double* dst, const Cov& M) {
    for (int r = 0; r < ns; ++r)
      for (int c = 0; c < ns; ++c) dst[std::size_t(ns) * std::size_t(ns) * j + std::size_t(ns * r + c)] = double(M(r, c));
  };
  auto put3 = [&](double* dst, std::size_t row, const Vec3<double>& v) {
    if (dst)
      for (int i = 0; i < 3; ++i) dst[3 * row + std::size_t(i)] = v[i];
  };
  auto sig3 = [&](int i0) -> Vec3<double> {
    const Cov& P = f.covariance();
    return Vec3<double>(std::sqrt(double(P(i0, i0))), std::sqrt(double(P(i0 + 1, i0 + 1))),
                        std::sqrt(double(P(i0 + 2, i0 + 2))));
  };

  // The update instant at log row k: fixes reached, then (if due) an output row. Returns a stop status.
  auto at_instant = [&](std::size_t k) -> Status {
    const N t_now = f.state().t;
    const N tol = N(1e-9) * (N(1) + std::abs(t_now));
    bool updated = false;
    while (next < n_fixes && N(fixes[next].t - t0) <= t_now + tol) {
      const std::size_t i = next++;
      GnssFix<N> fx;
      fx = fixes[i];
      fx.t = N(fixes[i].t - t0);
      if (fout.t_applied) fout.t_applied[i] = t[k];
      if (cfg.n_outages && detail::in_outage(fixes[i].t, cfg.outage_start, cfg.outage_end, cfg.n_outages)) {
        if (fout.outcome) fout.outcome[i] = std::int32_t(FixOutcome::held_out);
        if (!fx.has_position) continue;
        // Held out: compared with the navigated antenna position (header comment).
        const NavState<N>& x = f.state();
        const Mat3<N> C = x.q_B_S.toRotationMatrix();
        const Vec3<N> Cl = C * f.lever_arm_S();
        const Mat3<N> C_B_E = fc.frame.C_B_E(fx.t);
        const Vec3<N> y = x.R_B - x.V_B * (t_now - fx.t) + Cl - C_B_E * fx.r_E;
        const Geodetic<N> geo = geodetic_from_ecef(fx.r_E);
        const Mat3<N> C_B_N = C_B_E * ecef_from_ned_matrix(geo.lat, geo.lon);
        Eigen::Matrix<N, 3, ns> H = Eigen::Matrix<N, 3, ns>::Zero();
        H.template block<3, 3>(0, Layout::position).setIdentity();
        H.template block<3, 3>(0, Layout::attitude) = skew(Cl);
        const Mat3<N> S = H * f.covariance().template cast<N>() * H.transpose() +
                          C_B_N * fx.sigma_r_ned.cwiseAbs2().asDiagonal() * C_B_N.transpose();
        const Eigen::LLT<Mat3<N>> llt(S);
        if (fout.dim) fout.dim[i] = 3;
        for (int r = 0; r < 6; ++r) {
          if (fout.y) fout.y[6 * i + std::size_t(r)] = r < 3 ? double(y[r]) : 0.0;
          if (fout.sigma) fout.sigma[6 * i + std::size_t(r)] = r < 3 ? double(std::sqrt(S(r, r))) : 0.0;
        }
        if (fout.nis) fout.nis[i] = llt.info() == Eigen::Success ? double(y.dot(llt.solve(y))) : 0.0;
        continue;
      }
      const Status u = f.update_gnss(fx);
      const auto& in = f.innovation();
      const bool evaluated = is_ok(u) || u == Status::measurement_rejected;
      if (fout.dim) fout.dim[i] = evaluated ? std::int32_t(in.dim) : 0;
      for (int r = 0; r < 6; ++r) {
        if (fout.y) fout.y[6 * i + std::size_t(r)] = evaluated ? double(in.y[r]) : 0.0;
        if (fout.sigma) fout.sigma[6 * i + std::size_t(r)] = evaluated ? double(in.sigma[r]) : 0.0;
      }
      if (fout.nis) fout.nis[i] = evaluated ? double(in.nis) : 0.0;
      if (is_ok(u)) {
        if (fout.outcome) fout.outcome[i] = std::int32_t(FixOutcome::applied);
        updated = true;
      } else if (u == Status::measurement_rejected) {
        if (fout.outcome) fout.outcome[i] = std::int32_t(FixOutcome::rejected);
        if (f.consecutive_rejections() >= std::uint64_t(cfg.max_consecutive_rejections)) {
          *failed_fix = i;
          return u;
        }
      } else if (u == Status::out_of_sequence) {
        if (fout.outcome) fout.outcome[i] = std::int32_t(FixOutcome::out_of_sequence);
      } else {
        *failed_fix = i;
        return u;
      }
    }
    const bool due = instant % std::size_t(cfg.output_stride) == 0;
    ++instant;
    if (!(due || updated)) return Status::ok;
    // Output row j.
    const NavState<N>& x = f.state();
    replay_store(rc, x, t[k], j, out.nav);
    if (out.sample_index) out.sample_index[j] = std::int64_t(k);
    if (out.updated) out.updated[j] = updated ? 1 : 0;
    put3(out.sigma_R_B, j, sig3(Layout::position));
    put3(out.sigma_V_B, j, sig3(Layout::velocity));
    put3(out.sigma_attitude_B, j, sig3(Layout::attitude));
    put3(out.sigma_gyro_bias_S, j, sig3(Layout::gyro_bias));
    put3(out.sigma_accel_bias_S, j, sig3(Layout::accel_bias));
    put3(out.gyro_bias_S, j, f.gyro_bias_S().template cast<double>());
    put3(out.accel_bias_S, j, f.accel_bias_S().template cast<double>());
    put3(out.lever_arm_S, j, f.lever_arm_S().template cast<double>());
    if constexpr (Layout::has_lever_arm) {
      put3(out.sigma_lever_arm_S, j, sig3(Layout::lever_arm));
    } else {
      put3(out.sigma_lever_arm_S, j, Vec3<double>::Zero());
    }
    put3(out.gyro_scale_S, j, f.gyro_scale().template cast<double>());
    put3(out.accel_scale_S, j, f.accel_scale().template cast<double>());
    if constexpr (Layout::has_scale_factors) {
      put3(out.sigma_gyro_scale_S, j, sig3(Layout::gyro_scale));
      put3(out.sigma_accel_scale_S, j, sig3(Layout::accel_scale));
    } else {
      put3(out.sigma_gyro_scale_S, j, Vec3<double>::Zero());
      put3(out.sigma_accel_scale_S, j, Vec3<double>::Zero());
    }
    for (int p = 0; p < 6; ++p) {
      const int r = misalignment_row(p), c = misalignment_col(p);
      const std::size_t o = std::size_t(6) * j + std::size_t(p);
      double sg = 0.0, sa = 0.0;
      if constexpr (Layout::has_misalignment) {
        sg = std::sqrt(std::max(0.0, double(f.covariance()(Layout::gyro_misalignment + p, Layout::gyro_misalignment + p))));
        sa = std::sqrt(
            std::max(0.0, double(f.covariance()(Layout::accel_misalignment + p, Layout::accel_misalignment + p))));
      }
      if (out.gyro_misalignment_S) out.gyro_misalignment_S[o] = double(f.gyro_misalignment()(r, c));
      if (out.accel_misalignment_S) out.accel_misalignment_S[o] = double(f.accel_misalignment()(r, c));
      if (out.sigma_gyro_misalignment_S) out.sigma_gyro_misalignment_S[o] = sg;
      if (out.sigma_accel_misalignment_S) out.sigma_accel_misalignment_S[o] = sa;
    }
    if (out.P_last)
      for (int r = 0; r < ns; ++r)
        for (int c = 0; c < ns; ++c) out.P_last[std::size_t(ns * r + c)] = double(f.covariance()(r, c));
    if (out.sigma_r_ned) {
      const Mat3<double> C_B_E = cfg.frame.C_B_E(t[k]);
      const Vec3<double> r_E = C_B_E.transpose() * x.R_B.template cast<double>();
      const Geodetic<double> geo = geodetic_from_ecef(r_E);
      const Mat3<double> C_N_B = (C_B_E * ecef_from_ned_matrix(geo.lat, geo.lon)).transpose();
      const Mat3<double> Pr = f.covariance().template block<3, 3>(Layout::position, Layout::position).template cast<double>();
      const Mat3<double> Pn = C_N_B * Pr * C_N_B.transpose();
      put3(out.sigma_r_ned, j, Pn.diagonal().cwiseMax(0.0).cwiseSqrt());
    }
    if (smooth) {
      if (j > 0) {
        --j;  // the previous row's step j−1 → j
        if (out.Phi) {
          Cov Phi = f.transition_since_mark();
          if (updated) {  // take the reset Jacobian (I + ½[φ̂×] on the attitude rows) out again
            const Vec3<double> ph = f.last_correction().template segment<3>(Layout::attitude).template cast<double>();
            const Mat3<double> A = Mat3<double>::Identity() + 0.5 * skew(ph);
            const Eigen::Matrix<double, 3, ns> rows3 = Phi.template block<3, ns>(Layout::attitude, 0).template cast<double>();
            Phi.template block<3, ns>(Layout::attitude, 0) = (A.inverse() * rows3).template cast<typename Cov::Scalar>();
          }
          store_mat(out.Phi, Phi);
        }
        if (out.P_prior_next) store_mat(out.P_prior_next, updated ? f.prior_covariance() : f.covariance());
        if (out.dx_next)
          for (int r = 0; r < ns; ++r)
            out.dx_next[std::size_t(ns) * j + std::size_t(r)] = updated ? double(f.last_correction()[r]) : 0.0;
        ++j;
      }
      if (out.P_post) store_mat(out.P_post, f.covariance());
      f.mark_transition();
    }
    ++j;
    return Status::ok;
  };

  auto row = [&](const double* p, std::size_t k) -> Vec3<Scalar> {
    const Vec3<double> v(p[3 * k], p[3 * k + 1], p[3 * k + 2]);
    return (cfg.C_S_I * v).template cast<Scalar>();
  };
  s = at_instant(0);
  if (!is_ok(s)) {
    *rows = j;
    return s;
  }
  for (std::size_t k = 1; k < n; ++k) {
    const N dt = N(t[k] - t[k - 1]);
    if (cfg.increments) {
      s = f.step_increment(row(a, k), row(b, k), dt);
    } else {
      s = f.step_rates(row(a, k - 1), row(b, k - 1), row(a, k), row(b, k), dt);
    }
    if (!is_ok(s)) {
      *failed_at = k;
      *rows = j;
      return s;
    }
    if (f.mechanization().pending_samples() == 0) {
      s = at_instant(k);
      if (!is_ok(s)) {
        *failed_at = k;
        *rows = j;
        return s;
      }
    }
  }
  *rows = j;
  *unused = std::size_t(f.mechanization().pending_samples());
  return Status::ok;
}

}  // namespace sins
