// sins/analysis/gnss_simulation.hpp — loosely coupled GNSS fixes (flight/gnss_fix.hpp) simulated
// from any truth trajectory, one realization at a time (docs/gnss_simulation.md).
//
// Schedule: fix i (i = 0, 1, …) has the time of validity t_i = t_first + i/rate, for every t_i
// inside the truth's span [t[0], t[n−1]]; a fix whose t_i lies in an outage window [start, end)
// is not output (its draws are still made, see Streams). Each output fix arrives at
// t_i + latency (GnssSimulation::t_arrival); the fix itself carries t_i, the time of validity.
// Antenna truth at t_i, with C_B_S = C(q_B_S) and the lever arm l_S in body axes:
//   R_ant,B = R_B + C_B_S·l_S,   V_ant,B = V_B + C_B_S·(ω_S × l_S)
// (ω_S is the absolute rate, so V_ant,B is inertial), mapped into ECEF (earth_frames.hpp)
//   r_E = C_E_B(t)·R_ant,B,      v_E = C_E_B(t)·V_ant,B − Ω ẑ_E × r_E   (transport theorem).
// Between truth samples k, k+1 (h = t[k+1] − t[k], s = (t − t[k])/h; the truth's grid is uniform):
// R_B from the cubic Hermite polynomial of R_B with V_B as its derivative; V_B from the cubic
// Hermite polynomial of V_B whose node derivatives are the 3-point differences of V_B (central,
// one-sided at the truth's ends; linear for a 2-sample truth) — never a difference of positions,
// which float could not afford (ulp(|R|)/h = 150 m/s at 5 ms); q_B_S by slerp, ω_S linearly.
// Errors: R_B ≤ h⁴/384·max|R⁽⁴⁾| (s = ½); V_B ≤ √3/108·h³·|R⁽⁴⁾| (s = (1 ∓ 1/√3)/2) on interior
// intervals, ≤ 0.0642·h³·|R⁽⁴⁾| on the first and last, to leading order (docs/gnss_simulation.md §3;
// attained, tested). On a sample the truth is used as it is.
// Errors, per NED axis of the local level at the antenna's true geodetic position (φ, λ):
//   δr_N,i = σ_r ⊙ w_r,i + b_i,   δv_N,i = σ_v ⊙ w_v,i,
//   b_i = φ⊙b_{i−1} + σ_b ⊙ √(1−φ²) ⊙ w_b,i,  φ = exp(−Δt/τ), Δt = 1/rate, b_{−1} = σ_b ⊙ w_b,−1
// (the IMU's Gauss–Markov discretisation, sensor_model.hpp: exact, stationary start, "update, then
// use"); r_E,fix = r_E + C_E_N·δr_N, v_E,fix = v_E + C_E_N·δv_N.
// Streams (random.hpp, sensor = SensorId::gnss): the white position error of fix i is normals
// 3i … 3i+2 of (seed, realization, gnss, gnss_position_white), the white velocity error the same
// normals of gnss_velocity_white, and the Gauss–Markov drive 3(i+1) … 3(i+1)+2 of
// gnss_position_gm (0 … 2: its stationary start). Every scheduled fix i (removed by an outage or
// not) consumes its draws, so fix i's white errors are a function of (seed, realization, i, σ)
// alone, and its Gauss–Markov error of (seed, realization, i, σ_b, φ): neither changes with the
// outages, the latency, the lever arm, the truth's sampling or length (while fix i is inside it),
// the first fix time, or another term's σ (a term whose σ is zero draws nothing). A changed rate
// moves fix i to another time with the same white normals, and changes φ.
// Analysis group: allocates its output; no exceptions of its own (std::bad_alloc propagates).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "sins/flight/constants.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/geodetic.hpp"
#include "sins/flight/gnss_fix.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"
#include "sins/imu/random.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

/// Capacity of GnssErrorParams::outages.
inline constexpr std::size_t gnss_max_outages = 16;

/// One outage window: no fix whose time of validity t satisfies start ≤ t < end.
template <class Scalar>
struct GnssOutage {
  Scalar start{0};                ///< [s], navigation clock
  Scalar end{0};                  ///< [s], > start
  std::array<char, 32> name{};    ///< NUL-terminated label (may be empty); longer names are cut to 31 chars
};

/// The GNSS error model and schedule of one simulated receiver (header comment for the equations).
template <class Scalar>
struct GnssErrorParams {
  Scalar rate_hz{Scalar(1)};      ///< fix rate [Hz]; Δt = 1/rate_hz is also the Gauss–Markov step
  Scalar first_fix_t{Scalar(0)};  ///< time of validity of fix 0 [s], ≥ the truth's first sample
  Vec3<Scalar> sigma_r_white_ned{Vec3<Scalar>::Zero()};  ///< σ of the white position error, N/E/D [m]
  Vec3<Scalar> sigma_v_white_ned{Vec3<Scalar>::Zero()};  ///< σ of the white velocity error, N/E/D [m/s]
  Vec3<Scalar> sigma_r_gm_ned{Vec3<Scalar>::Zero()};     ///< stationary σ of the Gauss–Markov position error, N/E/D [m]
  Vec3<Scalar> tau_r_gm{Vec3<Scalar>::Constant(Scalar(100))};  ///< its correlation time per axis [s], > 0 (∞: a random constant)
  Scalar latency{Scalar(0)};      ///< arrival − time of validity [s], ≥ 0
  Vec3<Scalar> lever_arm_S{Vec3<Scalar>::Zero()};  ///< antenna phase centre from the IMU, body axes [m]
  bool with_position{true};       ///< fixes carry a position
  bool with_velocity{true};       ///< fixes carry a velocity
  /// true: each fix reports the model's stationary σ, √(σ_white² + σ_gm²) per axis for the position
  /// and σ_v_white for the velocity (zero if the model is error-free: such a fix fails
  /// GnssFix::validate). false: it reports reported_sigma_r_ned / reported_sigma_v_ned (> 0), e.g.
  /// an exact GNSS with a σ the filter can use, or a mistuned receiver.
  bool report_model_sigma{true};
  Vec3<Scalar> reported_sigma_r_ned{Vec3<Scalar>::Ones()};  ///< [m], used when !report_model_sigma
  Vec3<Scalar> reported_sigma_v_ned{Vec3<Scalar>::Ones()};  ///< [m/s], used when !report_model_sigma
  std::array<GnssOutage<Scalar>, gnss_max_outages> outages{};  ///< the first n_outages are in force
  std::size_t n_outages{0};

  Scalar period() const noexcept { return Scalar(1) / rate_hz; }  ///< Δt [s]

  /// Appends the window [start, end) named `name` (nullptr: unnamed). bad_parameter (nothing
  /// changed) when the array is full or the window is not finite with start < end.
  Status add_outage(Scalar start, Scalar end, const char* name = nullptr, const char** what = nullptr) noexcept {
    auto fail = [&](const char* f) {
      if (what) *what = f;
      return Status::bad_parameter;
    };
    if (n_outages >= gnss_max_outages) return fail("outages (full: at most 16 windows)");
    if (!(std::isfinite(start) && std::isfinite(end) && start < end)) return fail("outages (start < end, finite)");
    GnssOutage<Scalar>& o = outages[n_outages];
    o.start = start;
    o.end = end;
    o.name.fill('\0');
    for (std::size_t j = 0; name && name[j] != '\0' && j + 1 < o.name.size(); ++j) o.name[j] = name[j];
    ++n_outages;
    if (what) *what = "";
    return Status::ok;
  }

  /// Full validation; bad_parameter naming the field (in `what`) for the first value out of its domain.
  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* f) {
      if (what) *what = f;
      return Status::bad_parameter;
    };
    auto nonneg = [](const Vec3<Scalar>& v) { return v.allFinite() && (v.array() >= Scalar(0)).all(); };
    auto positive = [](const Vec3<Scalar>& v) { return v.allFinite() && (v.array() > Scalar(0)).all(); };
    if (!(std::isfinite(rate_hz) && rate_hz > Scalar(0))) return fail("gnss.rate_hz");
    if (!std::isfinite(first_fix_t)) return fail("gnss.first_fix_t");
    if (!nonneg(sigma_r_white_ned)) return fail("gnss.sigma_r_white_ned");
    if (!nonneg(sigma_v_white_ned)) return fail("gnss.sigma_v_white_ned");
    if (!nonneg(sigma_r_gm_ned)) return fail("gnss.sigma_r_gm_ned");
    for (int a = 0; a < 3; ++a)
      if (!(tau_r_gm[a] > Scalar(0))) return fail("gnss.tau_r_gm");  // NaN fails; +∞ allowed
    if (!(std::isfinite(latency) && latency >= Scalar(0))) return fail("gnss.latency");
    if (!lever_arm_S.allFinite()) return fail("gnss.lever_arm_S");
    if (!with_position && !with_velocity) return fail("gnss.with_position/with_velocity");
    if (!report_model_sigma) {
      if (with_position && !positive(reported_sigma_r_ned)) return fail("gnss.reported_sigma_r_ned");
      if (with_velocity && !positive(reported_sigma_v_ned)) return fail("gnss.reported_sigma_v_ned");
    }
    if (n_outages > gnss_max_outages) return fail("gnss.n_outages");
    for (std::size_t j = 0; j < n_outages; ++j)
      if (!(std::isfinite(outages[j].start) && std::isfinite(outages[j].end) && outages[j].start < outages[j].end))
        return fail("gnss.outages (start < end, finite)");
    if (what) *what = "";
    return Status::ok;
  }

  /// Index of the first outage window containing t, or n_outages if none.
  std::size_t outage_at(Scalar t) const noexcept {
    for (std::size_t j = 0; j < n_outages; ++j)
      if (outages[j].start <= t && t < outages[j].end) return j;
    return n_outages;
  }
};

/// The fixes of one realization, in time order, and what the schedule did.
template <class Scalar>
struct GnssSimulation {
  std::vector<GnssFix<Scalar>> fixes;       ///< output fixes; fixes[j].t is the time of validity
  std::vector<Scalar> t_arrival;            ///< fixes[j].t + latency [s]
  std::vector<std::uint64_t> index;         ///< schedule index i of fixes[j]: t = t_first + i/rate
  std::vector<Vec3<Scalar>> error_r_ned;    ///< the drawn position error δr_N of fixes[j] [m]
  std::vector<Vec3<Scalar>> error_v_ned;    ///< the drawn velocity error δv_N of fixes[j] [m/s]
  std::uint64_t scheduled{0};               ///< fix times inside the truth (output + removed)
  std::array<std::uint64_t, gnss_max_outages> removed{};  ///< fixes removed by each outage window (the first containing it)

  std::size_t size() const noexcept { return fixes.size(); }
};

/// Antenna truth in ECEF at time t inside the truth's span (header comment: Hermite/slerp between
/// samples). Status: size_mismatch ("truth") for an inconsistent truth, bad_parameter ("t") for t
/// outside [t[0], t[n−1]] or not finite, non_finite_input ("truth") for a non-finite result.
template <class Scalar>
inline Status gnss_antenna_truth(const TruthTrajectory<Scalar>& truth, const BaseFrame<Scalar>& base,
                                 const Vec3<Scalar>& lever_arm_S, Scalar t, Vec3<Scalar>* r_E, Vec3<Scalar>* v_E,
                                 const char** what = nullptr) noexcept {
  auto fail = [&](const char* f, Status s) {
    if (what) *what = f;
    return s;
  };
  if (!truth.consistent()) return fail("truth", Status::size_mismatch);
  const std::size_t n = truth.size();
  if (!(std::isfinite(t) && t >= truth.t.front() && t <= truth.t.back())) return fail("t", Status::bad_parameter);
  // Interval k with t[k] ≤ t ≤ t[k+1] (k = n − 2 at the last sample).
  std::size_t k = static_cast<std::size_t>(std::upper_bound(truth.t.begin(), truth.t.end(), t) - truth.t.begin());
  k = k == 0 ? 0 : k - 1;
  if (k > n - 2) k = n - 2;
  Vec3<Scalar> R, V, w;
  Quat<Scalar> q;
  if (t == truth.t[k] || t == truth.t[k + 1]) {  // on a sample: the truth as it is
    const std::size_t j = t == truth.t[k] ? k : k + 1;
    R = truth.R_B[j];
    V = truth.V_B[j];
    q = truth.q_B_S[j];
    w = truth.omega_S[j];
  } else {
    const Scalar h = truth.t[k + 1] - truth.t[k];
    const Scalar s = (t - truth.t[k]) / h;
    const Scalar s2 = s * s, s3 = s2 * s;
    const Vec3<Scalar> dR = truth.R_B[k + 1] - truth.R_B[k];
    const Vec3<Scalar>& V0 = truth.V_B[k];
    const Vec3<Scalar>& V1 = truth.V_B[k + 1];
    const Scalar h00 = Scalar(3) * s2 - Scalar(2) * s3;  // weight of the difference (1 − h00 of the left node)
    const Scalar h10 = h * (s - Scalar(2) * s2 + s3), h11 = h * (s3 - s2);
    // Cubic Hermite in the difference form (R0 + …, so that float keeps R0's ulp at Earth scale).
    R = truth.R_B[k] + h00 * dR + h10 * V0 + h11 * V1;
    // dV/dt at node j from three velocity samples (second order).
    auto accel = [&](std::size_t j) -> Vec3<Scalar> {
      if (n == 2) return (truth.V_B[1] - truth.V_B[0]) / (truth.t[1] - truth.t[0]);
      if (j == 0)
        return (Scalar(4) * truth.V_B[1] - Scalar(3) * truth.V_B[0] - truth.V_B[2]) / (truth.t[2] - truth.t[0]);
      if (j == n - 1)
        return (Scalar(3) * truth.V_B[n - 1] - Scalar(4) * truth.V_B[n - 2] + truth.V_B[n - 3]) /
               (truth.t[n - 1] - truth.t[n - 3]);
      return (truth.V_B[j + 1] - truth.V_B[j - 1]) / (truth.t[j + 1] - truth.t[j - 1]);
    };
    V = V0 + h00 * (V1 - V0) + h10 * accel(k) + h11 * accel(k + 1);
    q = truth.q_B_S[k].slerp(s, truth.q_B_S[k + 1]).normalized();
    w = (Scalar(1) - s) * truth.omega_S[k] + s * truth.omega_S[k + 1];
  }
  const Mat3<Scalar> C_B_S = q.toRotationMatrix();
  const Vec3<Scalar> R_ant = R + C_B_S * lever_arm_S;
  const Vec3<Scalar> V_ant = V + C_B_S * w.cross(lever_arm_S);
  const Mat3<Scalar> C_E_B = base.C_B_E(t).transpose();
  const Vec3<Scalar> rE = C_E_B * R_ant;
  const Vec3<Scalar> w_E(Scalar(0), Scalar(0), Constants<Scalar>::earth_rate());
  const Vec3<Scalar> vE = C_E_B * V_ant - w_E.cross(rE);
  if (!(rE.allFinite() && vE.allFinite())) return fail("truth (non-finite sample)", Status::non_finite_input);
  *r_E = rE;
  *v_E = vE;
  if (what) *what = "";
  return Status::ok;
}

namespace detail {
/// simulate_gnss's work into *out, whose vectors are cleared and refilled (their capacity kept: the
/// aided Monte Carlo's kernel draws every realization's fixes into the same one). On failure *out
/// may be partly filled; simulate_gnss, which leaves its output untouched, runs it on a local.
template <class Scalar>
inline Status simulate_gnss_into(const TruthTrajectory<Scalar>& truth, const BaseFrame<Scalar>& base,
                                 const GnssErrorParams<Scalar>& p, std::uint64_t seed, std::uint64_t realization,
                                 GnssSimulation<Scalar>* out, const char** what) {
  auto fail = [&](const char* f, Status s) {
    if (what) *what = f;
    return s;
  };
  if (out == nullptr) return fail("out", Status::bad_parameter);
  const Status ps = p.validate(what);
  if (ps != Status::ok) return ps;
  if (!truth.consistent()) return fail("truth", Status::size_mismatch);
  if (!(base.C_B_E0.allFinite() && std::isfinite(base.epoch) &&
        (base.C_B_E0 * base.C_B_E0.transpose() - Mat3<Scalar>::Identity()).cwiseAbs().maxCoeff() <=
            Scalar(1e-5)))
    return fail("base", Status::bad_parameter);
  const Scalar t0 = truth.t.front(), t1 = truth.t.back();
  if (p.first_fix_t < t0) return fail("gnss.first_fix_t (before the truth's first sample)", Status::bad_parameter);
  if (p.first_fix_t > t1) return fail("truth (too short: no fix time inside it)", Status::bad_parameter);
  // Number of scheduled fixes: i = 0 … while t_first + i/rate ≤ t1 (counted in double, then checked
  // against the Scalar times actually used).
  const double span = (static_cast<double>(t1) - static_cast<double>(p.first_fix_t)) * static_cast<double>(p.rate_hz);
  if (!(span < 1e7)) return fail("gnss.rate_hz (more than 1e7 fixes)", Status::too_large);  // ≈ 1.8 GB of output in double: 176 B per fix
  auto t_of = [&](std::size_t i) { return p.first_fix_t + Scalar(i) / p.rate_hz; };
  std::size_t n_sched = static_cast<std::size_t>(std::floor(span)) + 1;
  while (n_sched > 1 && t_of(n_sched - 1) > t1) --n_sched;
  while (t_of(n_sched) <= t1) ++n_sched;

  const double dt_gm = 1.0 / static_cast<double>(p.rate_hz);
  Vec3<Scalar> phi, drive;
  for (int a = 0; a < 3; ++a) {
    const double x = dt_gm / static_cast<double>(p.tau_r_gm[a]);  // 0 for τ = ∞
    phi[a] = static_cast<Scalar>(detail::exp_portable(-x));
    drive[a] = p.sigma_r_gm_ned[a] * static_cast<Scalar>(std::sqrt(-detail::expm1_portable(-2.0 * x)));
  }
  const bool has_wr = p.with_position && !p.sigma_r_white_ned.isZero(Scalar(0));
  const bool has_wv = p.with_velocity && !p.sigma_v_white_ned.isZero(Scalar(0));
  const bool has_gm = p.with_position && !p.sigma_r_gm_ned.isZero(Scalar(0));
  NormalStream s_wr(StreamKey{seed, realization, SensorId::gnss, ErrorTerm::gnss_position_white});
  NormalStream s_wv(StreamKey{seed, realization, SensorId::gnss, ErrorTerm::gnss_velocity_white});
  NormalStream s_gm(StreamKey{seed, realization, SensorId::gnss, ErrorTerm::gnss_position_gm});
  auto next3 = [](NormalStream& s) {
    Vec3<Scalar> w;
    s.next3<Scalar>(w[0], w[1], w[2]);
    return w;
  };
  Vec3<Scalar> b = Vec3<Scalar>::Zero();
  if (has_gm) b = p.sigma_r_gm_ned.cwiseProduct(next3(s_gm));  // b_{−1}, stationary

  Vec3<Scalar> sig_r = p.reported_sigma_r_ned, sig_v = p.reported_sigma_v_ned;
  if (p.report_model_sigma) {
    sig_r = (p.sigma_r_white_ned.cwiseAbs2() + p.sigma_r_gm_ned.cwiseAbs2()).cwiseSqrt();
    sig_v = p.sigma_v_white_ned;
  }
  if (!p.with_position) sig_r.setZero();
  if (!p.with_velocity) sig_v.setZero();

  GnssSimulation<Scalar>& sim = *out;  // refilled: its vectors keep their capacity
  sim.fixes.clear();
  sim.t_arrival.clear();
  sim.index.clear();
  sim.error_r_ned.clear();
  sim.error_v_ned.clear();
  sim.removed.fill(0);
  sim.scheduled = n_sched;
  sim.fixes.reserve(n_sched);
  sim.t_arrival.reserve(n_sched);
  sim.index.reserve(n_sched);
  sim.error_r_ned.reserve(n_sched);
  sim.error_v_ned.reserve(n_sched);
  for (std::size_t i = 0; i < n_sched; ++i) {
    // Draws of fix i, made whether or not the fix is output.
    const Vec3<Scalar> wr = has_wr ? next3(s_wr) : Vec3<Scalar>::Zero();
    const Vec3<Scalar> wv = has_wv ? next3(s_wv) : Vec3<Scalar>::Zero();
    if (has_gm) b = phi.cwiseProduct(b) + drive.cwiseProduct(next3(s_gm));
    const Scalar t = t_of(i);
    const std::size_t o = p.outage_at(t);
    if (o < p.n_outages) {
      ++sim.removed[o];
      continue;
    }
    Vec3<Scalar> r_E, v_E;
    const Status st = gnss_antenna_truth(truth, base, p.lever_arm_S, t, &r_E, &v_E, what);
    if (st != Status::ok) return st;
    Scalar sin_lat, cos_lat;
    (void)geodetic_from_ecef(r_E, &sin_lat, &cos_lat);
    const Scalar pr = std::sqrt(r_E.x() * r_E.x() + r_E.y() * r_E.y());
    const Scalar cos_lon = pr > Scalar(0) ? r_E.x() / pr : Scalar(1);
    const Scalar sin_lon = pr > Scalar(0) ? r_E.y() / pr : Scalar(0);
    const Mat3<Scalar> C_E_N = ecef_from_ned_matrix(sin_lat, cos_lat, sin_lon, cos_lon);
    const Vec3<Scalar> dr = p.with_position ? Vec3<Scalar>(p.sigma_r_white_ned.cwiseProduct(wr) + b)
                                            : Vec3<Scalar>::Zero();
    const Vec3<Scalar> dv = p.with_velocity ? Vec3<Scalar>(p.sigma_v_white_ned.cwiseProduct(wv))
                                            : Vec3<Scalar>::Zero();
    GnssFix<Scalar> f;
    f.t = t;
    f.r_E = r_E + C_E_N * dr;  // a velocity-only fix still carries the (true) position for its frame
    f.v_E = p.with_velocity ? Vec3<Scalar>(v_E + C_E_N * dv) : Vec3<Scalar>::Zero();
    f.sigma_r_ned = sig_r;
    f.sigma_v_ned = sig_v;
    f.has_position = p.with_position;
    f.has_velocity = p.with_velocity;
    sim.fixes.push_back(f);
    sim.t_arrival.push_back(t + p.latency);
    sim.index.push_back(i);
    sim.error_r_ned.push_back(dr);
    sim.error_v_ned.push_back(dv);
  }
  if (what) *what = "";
  return Status::ok;
}
}  // namespace detail

/// Fixes of realization `realization` of the study `seed` from `truth` (header comment). On
/// success *out is replaced; on failure it is untouched and `what` names the field:
/// bad_parameter for a parameter (GnssErrorParams::validate), "base" (a non-orthonormal or
/// non-finite C_B_E0 or epoch), "gnss.first_fix_t (before the truth's first sample)", "truth
/// (too short: no fix time inside it)"; size_mismatch "truth" for an inconsistent truth;
/// too_large "gnss.rate_hz" beyond 10⁷ scheduled fixes (refused before allocating); non_finite_input "truth" for a
/// non-finite truth value at a fix time.
template <class Scalar>
inline Status simulate_gnss(const TruthTrajectory<Scalar>& truth, const BaseFrame<Scalar>& base,
                            const GnssErrorParams<Scalar>& p, std::uint64_t seed, std::uint64_t realization,
                            GnssSimulation<Scalar>* out, const char** what = nullptr) {
  if (out == nullptr) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  GnssSimulation<Scalar> sim;
  const Status s = detail::simulate_gnss_into(truth, base, p, seed, realization, &sim, what);
  if (s == Status::ok) *out = std::move(sim);
  return s;
}

}  // namespace sins
