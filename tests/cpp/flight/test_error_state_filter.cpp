// Tests of sins/flight/error_state_filter.hpp (docs/aided_navigation.md): the levelling steady
// state in closed form, the χ² gate's NIS in closed form, feedback with zero innovations leaving
// the mechanization's solution unchanged to round-off, the covariance positive definite after
// every update of a GNSS-aided ascent (float and double, Earth-centred), latency applied at the
// time of validity against the same fix applied on arrival, the status contract on bad input, and
// the scale-factor and misalignment columns of Φ against the mechanization's response.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "launch_vehicle_fixture.hpp"
#include "sins/flight/error_state_filter.hpp"
#include "sins/flight/error_state_layout.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/sensor_params.hpp"
#include "test_tolerances.hpp"

using sins::ErrorState15;
using sins::ErrorStateFilter;
using sins::ErrorStateFilterConfig;
using sins::GnssFix;
using sins::NavState;
using sins::Status;
using sins::Vec3;

namespace esf_test {

/// A fix of the antenna at R_B (B frame, time t) as a receiver gives it: ECEF position and
/// Earth-relative ECEF velocity (earth_frames.hpp's transport theorem), NED σ.
GnssFix<double> fix_from_B(const sins::BaseFrame<double>& B, double t, const Vec3<double>& R_B,
                           const Vec3<double>& V_B, double sigma_r, double sigma_v, bool velocity) {
  GnssFix<double> f;
  f.t = t;
  f.r_E = B.ecef_from_R_B(R_B, t);
  const Vec3<double> w_E(0, 0, sins::Constants<double>::earth_rate());
  f.v_E = B.C_B_E(t).transpose() * V_B - w_E.cross(f.r_E);
  f.sigma_r_ned = Vec3<double>::Constant(sigma_r);
  f.sigma_v_ned = Vec3<double>::Constant(sigma_v);
  f.has_position = true;
  f.has_velocity = velocity;
  return f;
}

/// Bit equality of two navigation states, member by member (NavState has padding after t).
template <class N>
bool same_state(const N& a, const N& b) {
  return std::memcmp(&a.t, &b.t, sizeof(a.t)) == 0 && std::memcmp(a.q_B_S.coeffs().data(), b.q_B_S.coeffs().data(), 4 * sizeof(a.t)) == 0 &&
         std::memcmp(a.V_B.data(), b.V_B.data(), 3 * sizeof(a.t)) == 0 && std::memcmp(a.R_B.data(), b.R_B.data(), 3 * sizeof(a.t)) == 0;
}

template <class F>
bool same_bits(const F& a, const F& b) {
  return same_state(a.state(), b.state()) &&
         std::memcmp(a.covariance().data(), b.covariance().data(), sizeof(a.covariance())) == 0 &&
         a.accepted_count() == b.accepted_count() && a.rejected_count() == b.rejected_count();
}

/// The ascent with a tactical-grade IMU model (gyro bias 1e-6 rad/s ≈ 0.2°/h, ARW 5e-6 rad/√s,
/// accelerometer bias 1 mg, VRW 1e-4 m/s/√s).
template <class S>
ErrorStateFilterConfig<S> tactical_ascent_config(const sins_test::DefaultLaunch& L) {
  ErrorStateFilterConfig<S> cfg;
  cfg.mechanization.gravity = L.params.gravity();  // the navigation scalar is double for both
  cfg.frame = L.params.site.base_frame();
  cfg.imu.gyro.bias_sigma = Vec3<S>::Constant(S(1e-6));
  cfg.imu.gyro.white_noise_density = Vec3<S>::Constant(S(5e-6));
  cfg.imu.accel.bias_sigma = Vec3<S>::Constant(S(1e-3));
  cfg.imu.accel.white_noise_density = Vec3<S>::Constant(S(1e-4));
  return cfg;
}

}  // namespace esf_test

using esf_test::fix_from_B;
using esf_test::same_bits;
using esf_test::same_state;
using esf_test::tactical_ascent_config;

// A vehicle held at rest in inertial space at R = r·ŷ_B (f_S = −g, ω = 0, exact increments), the
// filter told of an accelerometer bias σ_b and nothing else (no noise, exact gyros), and fed
// position + velocity fixes. The tilt about x (z) and the bias along z (x) enter the velocity only
// as f·φ_x + δb_z (f·φ_z − δb_x), f = |g|: the data fix that combination and nothing else, so the
// steady state is the prior conditioned on it (docs/aided_navigation.md §5.1):
//   σ²_φ,∞ = 1/(1/σ_φ0² + f²/σ_b²),  σ²_b,∞ = 1/(1/σ_b² + 1/(f²σ_φ0²)),
// the vertical bias observed alone (σ → 0) and the yaw about ŷ unobservable (σ_φ0 kept).
// Tolerance: the combination is only known to s_c ≈ σ_v·√12/T^{3/2} = 2.4e-6 m/s² after T = 600 s
// of 1 Hz velocity fixes (σ_v = 1 cm/s, least-squares slope), which shifts σ²_φ,∞ by the fraction
// s_c²/σ_b² = 6e-6; 1e-3 relative on σ leaves a margin of 100 and still fails for a wrong f,
// a missing [a×] or bias column, or a wrong H (each changes σ_∞ by O(1)).
TEMPLATE_TEST_CASE("filter levelling: tilt and accelerometer bias split as the closed form", "[filter]", double,
                   float) {
  using S = TestType;
  using Filter = ErrorStateFilter<S, ErrorState15>;
  const double r = 6.4e6;
  const Vec3<double> R_B(0, r, 0);
  ErrorStateFilterConfig<S> cfg;
  cfg.mechanization.coning_samples = 1;
  cfg.imu.accel.bias_sigma = Vec3<S>::Constant(S(1e-3));
  cfg.sigma_position_B = Vec3<S>::Constant(S(10));
  cfg.sigma_velocity_B = Vec3<S>::Constant(S(1));
  const S sphi0 = S(1e-2), sb = S(1e-3);
  cfg.sigma_attitude_B = Vec3<S>::Constant(sphi0);
  Filter f;
  REQUIRE(f.configure(cfg) == Status::ok);
  const Vec3<double> g = cfg.mechanization.gravity.acceleration_B(R_B).template cast<double>();
  const double fmag = g.norm();
  NavState<double> x0;
  x0.R_B = R_B;
  REQUIRE(f.initialize(x0) == Status::ok);
  const double dt = 0.01;
  const Vec3<S> dv = (-g * dt).template cast<S>();  // f_S = −g, body = B
  const sins::BaseFrame<double> B{};
  for (int k = 1; k <= 60000; ++k) {
    REQUIRE(f.step_increment(Vec3<S>::Zero(), dv, dt) == Status::ok);
    if (k % 100 == 0) {
      // The truth stays at R_B with V = 0 (the increments are exact for it).
      REQUIRE(f.update_gnss(fix_from_B(B, f.state().t, R_B, Vec3<double>::Zero(), 1.0, 0.01, true)) == Status::ok);
    }
  }
  const auto& P = f.covariance();
  const double p0 = double(sphi0), b0 = double(sb);
  const double sphi_inf = 1.0 / std::sqrt(1.0 / (p0 * p0) + fmag * fmag / (b0 * b0));
  const double sb_inf = 1.0 / std::sqrt(1.0 / (b0 * b0) + 1.0 / (fmag * fmag * p0 * p0));
  const double rel = 1e-3;
  CHECK(std::sqrt(double(P(6, 6))) == Approx(sphi_inf).epsilon(rel));   // φ_x
  CHECK(std::sqrt(double(P(8, 8))) == Approx(sphi_inf).epsilon(rel));   // φ_z
  CHECK(std::sqrt(double(P(7, 7))) == Approx(double(sphi0)).epsilon(rel));  // yaw about ŷ: prior kept
  CHECK(std::sqrt(double(P(12, 12))) == Approx(sb_inf).epsilon(rel));  // δb_x
  CHECK(std::sqrt(double(P(14, 14))) == Approx(sb_inf).epsilon(rel));  // δb_z
  // Vertical bias: observed alone; after 600 s its σ is far below the prior (≤ 1 % of it: the
  // velocity slope alone gives s_c = 2.4e-6 m/s², 0.24 % of σ_b).
  CHECK(std::sqrt(double(P(13, 13))) < 0.01 * double(sb));
}

// The gate's statistic in closed form: just after initialize (P = P0, no time elapsed), a
// position fix off by δ along B's x gives S = P0_RR + R (both diagonal in B when C_B_N's
// rotation leaves an isotropic σ isotropic), so NIS = δ²/(σ_R0² + σ_r²). δ = 4·√S (NIS = 16)
// passes the 3-dof gate 21.1; δ = 5·√S (NIS = 25) is rejected, counted, and changes nothing.
TEST_CASE("filter gate: NIS of a displaced fix and rejection without a change", "[filter]") {
  using Filter = ErrorStateFilter<double, ErrorState15>;
  const auto& L = sins_test::default_launch();
  REQUIRE(L.status == Status::ok);
  const auto& T = L.truth;
  ErrorStateFilterConfig<double> cfg;
  cfg.mechanization.gravity = L.params.gravity();
  cfg.frame = L.params.site.base_frame();
  cfg.sigma_position_B = Vec3<double>::Constant(3.0);
  const double sr = 4.0, sS = std::sqrt(3.0 * 3.0 + sr * sr);  // √S = 5 m
  Filter f;
  REQUIRE(f.configure(cfg) == Status::ok);
  REQUIRE(f.initialize(T.state(0)) == Status::ok);
  for (double m : {5.0, 4.0}) {
    Filter g = f;
    const Vec3<double> R = T.R_B[0] + Vec3<double>(m * sS, 0, 0);
    GnssFix<double> fix = fix_from_B(cfg.frame, 0.0, R, T.V_B[0], sr, 1.0, false);
    const Status s = g.update_gnss(fix);
    CHECK(g.innovation().nis == Approx(m * m).epsilon(1e-9));  // y = −δ exactly up to round-off of R
    if (m == 5.0) {
      CHECK(s == Status::measurement_rejected);
      CHECK(g.rejected_count() == 1);
      CHECK(g.consecutive_rejections() == 1);
      CHECK(same_state(g.state(), f.state()));
      CHECK(g.covariance() == f.covariance());
    } else {
      CHECK(s == Status::ok);
      CHECK(g.accepted_count() == 1);
      // The position moves by K·y = P0/(P0 + R)·δ = 9/25·δ towards the fix along x.
      CHECK(g.state().R_B.x() - T.R_B[0].x() == Approx(9.0 / 25.0 * m * sS).epsilon(1e-9));
    }
  }
}

// Exact IMU, the fixes taken from the unaided mechanization's own solution: every innovation is
// round-off (|y| ≲ a few ulp of |R| = 6.4e6 m, 1e-9 m), so the aided solution must equal the
// unaided one to that level over the whole 500 s ascent at 1 Hz position + velocity fixes. A
// feedback of the wrong sign or scale, a reset that moves q, or a compensation that alters the
// samples when the estimates are zero would each show at the metre level.
TEST_CASE("filter feedback: zero innovations leave the ascent's solution unchanged", "[filter]") {
  using Filter = ErrorStateFilter<double, ErrorState15>;
  const auto& L = sins_test::default_launch();
  REQUIRE(L.status == Status::ok);
  const auto& T = L.truth;
  ErrorStateFilterConfig<double> cfg;
  cfg.mechanization.gravity = L.params.gravity();
  cfg.frame = L.params.site.base_frame();
  sins::Mechanization<double> m(cfg.mechanization);
  REQUIRE(m.initialize(T.state(0)) == Status::ok);
  Filter f;
  REQUIRE(f.configure(cfg) == Status::ok);
  REQUIRE(f.initialize(T.state(0)) == Status::ok);
  double max_dR = 0, max_dV = 0;
  for (std::size_t k = 1; k < T.t.size(); ++k) {
    REQUIRE(m.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt) == Status::ok);
    REQUIRE(f.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt) == Status::ok);
    if (k % 200 == 0) {
      const auto& x = m.state();
      REQUIRE(f.update_gnss(fix_from_B(cfg.frame, x.t, x.R_B, x.V_B, 2.0, 0.05, true)) == Status::ok);
      max_dR = std::max(max_dR, (f.state().R_B - x.R_B).norm());
      max_dV = std::max(max_dV, (f.state().V_B - x.V_B).norm());
    }
  }
  CAPTURE(max_dR, max_dV);
  CHECK(max_dR < 1e-6);
  CHECK(max_dV < 1e-8);
}

// Every accepted update of an aided ascent (1 Hz position fixes of σ = 3 m, a tactical-grade
// IMU model) leaves P symmetric and positive definite, for the double filter, the float flight
// build (float samples, double state and covariance) and the all-float covariance
// (CovScalar = float: σ's from 1e-6 rad/s to 10 m, 14 decades of variance in float), and the
// σ's follow the double filter's: within 1e-4 for the float build (its samples are rounded to
// float, 6e-8 relative), within 2 % for the all-float P (measured 0.4 %, docs §3.3).
using AscentFilters = std::tuple<ErrorStateFilter<double>, ErrorStateFilter<float>,
                                 ErrorStateFilter<float, ErrorState15, 64, float>>;
TEMPLATE_LIST_TEST_CASE("filter covariance stays positive definite on the ascent", "[filter]", AscentFilters) {
  using Filter = TestType;
  using S = typename Filter::cov_scalar;
  using In = std::decay_t<decltype(std::declval<typename Filter::Config>().sigma_position_B(0))>;
  const auto& L = sins_test::default_launch();
  REQUIRE(L.status == Status::ok);
  const auto& T = L.truth;
  const auto cfg = tactical_ascent_config<In>(L);
  const auto cfgd = tactical_ascent_config<double>(L);
  Filter f;
  ErrorStateFilter<double> fd;
  REQUIRE(f.configure(cfg) == Status::ok);
  REQUIRE(fd.configure(cfgd) == Status::ok);
  REQUIRE(f.initialize(T.state(0)) == Status::ok);
  REQUIRE(fd.initialize(T.state(0)) == Status::ok);
  double worst = 0;
  int updates = 0;
  for (std::size_t k = 1; k < T.t.size(); ++k) {
    REQUIRE(f.step_increment(T.dtheta_S[k - 1].template cast<In>(), T.dv_S[k - 1].template cast<In>(), T.dt) ==
            Status::ok);
    REQUIRE(fd.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt) == Status::ok);
    if (k % 200 == 0) {
      const auto fix = fix_from_B(cfgd.frame, T.t[k], T.R_B[k], T.V_B[k], 3.0, 0.1, false);
      REQUIRE(f.update_gnss(fix) == Status::ok);
      REQUIRE(fd.update_gnss(fix) == Status::ok);
      ++updates;
      const auto& P = f.covariance();
      CHECK((P - P.transpose()).cwiseAbs().maxCoeff() == S(0));
      REQUIRE(Eigen::LLT<std::decay_t<decltype(P)>>(P).info() == Eigen::Success);
      for (int i = 0; i < 15; ++i)
        worst = std::max(worst, std::abs(std::sqrt(double(P(i, i)) / fd.covariance()(i, i)) - 1.0));
    }
  }
  CAPTURE(worst, updates);
  CHECK(updates == 500);
  CHECK(worst < (std::is_same<S, float>::value ? 2e-2 : 1e-4));
}

// The all-float covariance on the levelling case: the tilt–bias correlation reaches
// 1 − 3·10⁻⁶, below float's resolution of a correlation form (n·ε = 1.8e-6 on its pivots), and
// P loses positive semidefiniteness. The filter must say so (Status::not_positive_definite,
// nothing changed) rather than return NaN or an indefinite P; the double covariance of the same
// float build passes the whole run (the levelling case above).
TEST_CASE("filter all-float covariance: loss of definiteness is a status", "[filter]") {
  using Filter = ErrorStateFilter<float, ErrorState15, 64, float>;
  const Vec3<double> R_B(0, 6.4e6, 0);
  ErrorStateFilterConfig<float> cfg;
  cfg.mechanization.coning_samples = 1;
  cfg.imu.accel.bias_sigma = Vec3<float>::Constant(1e-3f);
  cfg.sigma_position_B = Vec3<float>::Constant(10.f);
  cfg.sigma_velocity_B = Vec3<float>::Constant(1.f);
  cfg.sigma_attitude_B = Vec3<float>::Constant(1e-2f);
  Filter f;
  REQUIRE(f.configure(cfg) == Status::ok);
  NavState<double> x0;
  x0.R_B = R_B;
  REQUIRE(f.initialize(x0) == Status::ok);
  const Vec3<float> dv = (-cfg.mechanization.gravity.acceleration_B(R_B) * 0.01).cast<float>();
  const sins::BaseFrame<double> B{};
  Status last = Status::ok;
  int k = 1;
  for (; k <= 60000 && last == Status::ok; ++k) {
    REQUIRE(f.step_increment(Vec3<float>::Zero(), dv, 0.01) == Status::ok);
    if (k % 100 == 0) {
      const Filter before = f;
      last = f.update_gnss(fix_from_B(B, f.state().t, R_B, Vec3<double>::Zero(), 1.0, 0.01, true));
      if (last != Status::ok) {
        CHECK(same_bits(f, before));
        CHECK(f.covariance().allFinite());
      }
    }
  }
  CAPTURE(k);
  CHECK(last == Status::not_positive_definite);
}

// Latency, in closed form. A vehicle accelerating at a constant a_B = (5, 0, 10) m/s² in free
// space (exact increments Δv = a·dt), from V0 = 100 m/s; noise-free position fixes valid at t_m,
// every second, arriving L = 0.2 s later; the filter told of no sensor error (its states that
// move are δR, δV; P0 wide). Applied at their time of validity, the fixes are consistent with the
// truth and the error vanishes (the history's Hermite interpolation is exact for a quadratic R,
// and Φ over the lag is exact for this linear model: round-off only). Applied as if valid on
// arrival, they are the trajectory delayed by L and, since a fix is an ECEF position mapped into
// B with the Earth angle of its assumed time, turned by the Earth's rotation over L about the
// spin axis: z(t) = E·R(t − L), E = C_B_E(t)·C_B_E(t − L)ᵀ (a constant rotation by Ω·L). The
// filter's δR, δV and accelerometer bias (for E·a − a, 7e-5 m/s²; the states that move here)
// represent that trajectory exactly, so its error converges to
// δR = E·R(t − L) − R(t), δV = E·V(t − L) − V(t): the predicted amount (here −V·L + ½a·L² =
// 224 m from the delay and Ω·|R|·L = 93 m from the Earth's turn; 2.2 m/s). Tolerance: the
// prior's pull towards zero after N = 100 fixes is (σ_z/σ_R0)²/N = 1e-8 of it (1e-5 allowed).
TEST_CASE("filter latency: a fix applied at its time of validity against the same fix on arrival", "[filter]") {
  using Filter = ErrorStateFilter<double, ErrorState15>;
  const Vec3<double> R0(0, 6.4e6, 0), V0(100, 0, 0), a(5, 0, 10);
  auto R = [&](double t) { return (R0 + V0 * t + 0.5 * a * t * t).eval(); };
  auto V = [&](double t) { return (V0 + a * t).eval(); };
  ErrorStateFilterConfig<double> cfg;
  cfg.mechanization.gravity_on = false;
  cfg.mechanization.coning_samples = 1;
  cfg.sigma_position_B = Vec3<double>::Constant(100);
  cfg.sigma_velocity_B = Vec3<double>::Constant(10);
  cfg.sigma_attitude_B = Vec3<double>::Zero();
  cfg.imu.accel.bias_sigma = Vec3<double>::Constant(1e-3);       // takes the turned acceleration, below
  cfg.chi2_gate.fill(std::numeric_limits<double>::infinity());  // the late filter's first fixes are far off
  Filter right, late;
  NavState<double> x0;
  x0.R_B = R0;
  x0.V_B = V0;
  for (Filter* f : {&right, &late}) {
    REQUIRE(f->configure(cfg) == Status::ok);
    REQUIRE(f->initialize(x0) == Status::ok);
  }
  const double dt = 0.01, lag = 0.2;
  const sins::BaseFrame<double> B{};
  for (int k = 1; k <= 10000; ++k) {
    REQUIRE(right.step_increment(Vec3<double>::Zero(), a * dt, dt) == Status::ok);
    REQUIRE(late.step_increment(Vec3<double>::Zero(), a * dt, dt) == Status::ok);
    if (k >= 120 && (k - 20) % 100 == 0) {  // arrival at t = n + 0.2 s of the fix valid at n s
      const double t = right.state().t, tm = t - lag;
      auto fix = fix_from_B(B, tm, R(tm), V(tm), 0.1, 1.0, false);
      REQUIRE(right.update_gnss(fix) == Status::ok);
      fix.t = t;
      REQUIRE(late.update_gnss(fix) == Status::ok);
    }
  }
  const double t = right.state().t;
  const sins::Mat3<double> E = B.C_B_E(t) * B.C_B_E(t - lag).transpose();
  const Vec3<double> dR_pred = E * R(t - lag) - R(t), dV_pred = E * V(t - lag) - V(t);
  const Vec3<double> dR_late = late.state().R_B - R(t), dV_late = late.state().V_B - V(t);
  CAPTURE(t, dR_pred.transpose(), dR_late.transpose(), dV_late.transpose());
  CHECK((dR_late - dR_pred).norm() < 1e-5 * dR_pred.norm());
  CHECK((dV_late - dV_pred).norm() < 1e-5 * dV_pred.norm());
  // Right: round-off of |R| = 6.4e6 m over the run (1e-9 m per operation, ~1e4 steps) and the
  // interpolation at s = 0.8 of a 10 ms interval (exact for the quadratic).
  CHECK((right.state().R_B - R(t)).norm() < 1e-5);
  CHECK((right.state().V_B - V(t)).norm() < 1e-7);
}

// Bad input: every refusal returns its status and leaves state, covariance and counters as they
// were (bit for bit).
TEST_CASE("filter status contract: bad fixes and samples change nothing", "[filter]") {
  using Filter = ErrorStateFilter<double, ErrorState15>;
  const auto& L = sins_test::default_launch();
  REQUIRE(L.status == Status::ok);
  const auto& T = L.truth;
  ErrorStateFilterConfig<double> cfg;
  cfg.mechanization.gravity = L.params.gravity();
  cfg.frame = L.params.site.base_frame();
  {
    Filter u;
    CHECK(u.update_gnss(GnssFix<double>{}) == Status::bad_parameter);  // not configured
    ErrorStateFilterConfig<double> bad = cfg;
    bad.sigma_attitude_B.x() = -1;
    const char* what = "";
    CHECK(u.configure(bad, &what) == Status::bad_parameter);
    CHECK(std::string(what) == "sigma_attitude_B");
    bad = cfg;
    bad.chi2_gate[2] = std::numeric_limits<double>::quiet_NaN();
    CHECK(u.configure(bad, &what) == Status::bad_parameter);
    CHECK(std::string(what) == "chi2_gate");
  }
  Filter f;
  REQUIRE(f.configure(cfg) == Status::ok);
  REQUIRE(f.initialize(T.state(0)) == Status::ok);
  for (std::size_t k = 1; k <= 400; ++k) REQUIRE(f.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt) == Status::ok);
  const Filter ref = f;
  const auto good = fix_from_B(cfg.frame, T.t[400], T.R_B[400], T.V_B[400], 3.0, 0.1, true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* name;
    GnssFix<double> fix;
    Status expect;
    const char* field;
  };
  std::vector<Case> cases;
  auto with = [&](auto mutate) {
    GnssFix<double> x = good;
    mutate(x);
    return x;
  };
  cases.push_back({"NaN position", with([&](auto& x) { x.r_E.y() = nan; }), Status::non_finite_input, "r_E"});
  cases.push_back({"position in degrees", with([](auto& x) { x.r_E = Vec3<double>(45, 90, 100); }),
                   Status::bad_parameter, "r_E"});
  cases.push_back({"zero sigma", with([](auto& x) { x.sigma_r_ned.z() = 0; }), Status::bad_parameter, "sigma_r_ned"});
  cases.push_back({"negative velocity sigma", with([](auto& x) { x.sigma_v_ned.x() = -0.1; }), Status::bad_parameter,
                   "sigma_v_ned"});
  cases.push_back({"NaN time", with([&](auto& x) { x.t = nan; }), Status::non_finite_input, "t"});
  cases.push_back({"nothing carried", with([](auto& x) { x.has_position = x.has_velocity = false; }),
                   Status::bad_parameter, "has_position/has_velocity"});
  cases.push_back({"fix from the future", with([](auto& x) { x.t += 0.5; }), Status::out_of_sequence, nullptr});
  cases.push_back({"older than the history", with([&](auto& x) { x.t = T.t[400] - 1.5; }), Status::out_of_sequence,
                   nullptr});
  for (const auto& c : cases) {
    CAPTURE(c.name);
    Filter g = f;
    const char* what = "";
    CHECK(g.update_gnss(c.fix, &what) == c.expect);
    if (c.field) CHECK(std::string(what) == c.field);
    CHECK(same_bits(g, ref));
  }
  // Samples: NaN and a bad dt refused by the mechanization, nothing changed.
  Filter g = f;
  CHECK(g.step_increment(Vec3<double>(nan, 0, 0), Vec3<double>::Zero(), T.dt) == Status::non_finite_input);
  CHECK(g.step_increment(Vec3<double>::Zero(), Vec3<double>::Zero(), -T.dt) == Status::bad_time_step);
  CHECK(same_bits(g, ref));
  // After an accepted update a fix older than it is out of sequence.
  REQUIRE(g.update_gnss(good) == Status::ok);
  const Filter after = g;
  auto old = good;
  old.t -= 0.1;
  CHECK(g.update_gnss(old) == Status::out_of_sequence);
  CHECK(same_bits(g, after));
}

// The misalignment order every layer shares (sensor_params.hpp; the docs' error-state table and the
// Python PARAMETER_NAMES): row-major off-diagonals, written out here as the docs give them.
TEST_CASE("misalignment off-diagonals are in the documented row-major order", "[filter]") {
  const int want[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
  for (int c = 0; c < 6; ++c) {
    CAPTURE(c);
    CHECK(sins::misalignment_row(c) == want[c][0]);
    CHECK(sins::misalignment_col(c) == want[c][1]);
  }
  static_assert(sins::ErrorState33::gyro_misalignment == 21 && sins::ErrorState33::accel_misalignment == 27 &&
                    sins::ErrorState33::size == 33 && sins::ErrorState36::lever_arm == 33 && sins::ErrorState36::size == 36,
                "the documented indices of the misalignment layouts");
}

// The sensor columns of Φ (scale factors and misalignments, ErrorState33) against the
// mechanization's own response: two filters run side by side on constant increments (free space,
// N = 1, a body rate and a specific force with components on all three axes, so every column is
// excited), the second fed the triad corrupted by one parameter ε (x̃ = (I + ε·E_ij)·x: E_ii a scale
// factor, E_ij a misalignment, the sensor model's convention). The filters estimate nothing (no
// updates), so the state δ = (estimate 0) − (true ε) = −ε, and the second's navigation error from the
// first must be Φ(t, 0)·δ in its first nine rows, Φ the first filter's accumulated transition.
// Φ is exact to first order for one subsample (the header), so the difference is second order:
// relative O(ε·|Δθ|·steps) ≈ 1e-6·0.06·1500 < 1e-4 (measured 1.8e-7); a wrong sign is off by 2,
// a column of the wrong axis or sensor by O(1).
TEST_CASE("filter scale-factor and misalignment columns of Phi match the mechanization's response", "[filter]") {
  using Filter = ErrorStateFilter<double, sins::ErrorState33>;
  using L = sins::ErrorState33;
  ErrorStateFilterConfig<double> cfg;
  cfg.mechanization.gravity_on = false;
  cfg.mechanization.coning_samples = 1;
  cfg.imu.gyro.scale_factor_sigma = Vec3<double>::Constant(1e-4);  // priors: P only, no update runs
  cfg.imu.accel.scale_factor_sigma = Vec3<double>::Constant(1e-4);
  cfg.imu.gyro.misalignment_sigma = 1e-4;
  cfg.imu.accel.misalignment_sigma = 1e-4;
  NavState<double> x0;
  x0.t = 0.0;
  x0.R_B = Vec3<double>(100.0, -50.0, 20.0);
  x0.V_B = Vec3<double>(5.0, 1.0, -2.0);
  x0.q_B_S = sins::quat_from_rotation_vector<double>(Vec3<double>(0.3, -0.2, 0.5));
  const double dt = 0.01, eps = 1e-6;
  const int steps = 1500;
  const Vec3<double> w_S(0.03, -0.02, 0.05), f_S(3.0, -4.0, 12.0);
  Filter ref;
  REQUIRE(ref.configure(cfg) == Status::ok);
  REQUIRE(ref.initialize(x0) == Status::ok);
  ref.accumulate_transition(true);
  for (int k = 0; k < steps; ++k) REQUIRE(ref.step_increment(w_S * dt, f_S * dt, dt) == Status::ok);
  const auto& Phi = ref.transition_since_mark();
  const sins::Mat3<double> C_ref = ref.state().q_B_S.toRotationMatrix();
  double worst = 0;
  for (int sensor = 0; sensor < 2; ++sensor) {
    for (int s = 0; s < 9; ++s) {  // 0..2: the scale factor of axis s, 3..8: misalignment pair s − 3
      const int i = s < 3 ? s : sins::misalignment_row(s - 3);
      const int j = s < 3 ? s : sins::misalignment_col(s - 3);
      const int col = s < 3 ? (sensor == 0 ? L::gyro_scale : L::accel_scale) + s
                            : (sensor == 0 ? L::gyro_misalignment : L::accel_misalignment) + (s - 3);
      sins::Mat3<double> A = sins::Mat3<double>::Identity();
      A(i, j) += eps;
      const Vec3<double> dth = sensor == 0 ? Vec3<double>(A * w_S * dt) : Vec3<double>(w_S * dt);
      const Vec3<double> dv = sensor == 1 ? Vec3<double>(A * f_S * dt) : Vec3<double>(f_S * dt);
      Filter f;
      REQUIRE(f.configure(cfg) == Status::ok);
      REQUIRE(f.initialize(x0) == Status::ok);
      for (int k = 0; k < steps; ++k) REQUIRE(f.step_increment(dth, dv, dt) == Status::ok);
      Eigen::Matrix<double, 9, 1> err;
      err.head<3>() = f.state().R_B - ref.state().R_B;
      err.segment<3>(3) = f.state().V_B - ref.state().V_B;
      const sins::Mat3<double> E = sins::Mat3<double>::Identity() - f.state().q_B_S.toRotationMatrix() * C_ref.transpose();
      err.tail<3>() = Vec3<double>(0.5 * (E(2, 1) - E(1, 2)), 0.5 * (E(0, 2) - E(2, 0)), 0.5 * (E(1, 0) - E(0, 1)));
      const Eigen::Matrix<double, 9, 1> want = Phi.block<9, 1>(0, col) * (-eps);
      const double rel = (err - want).norm() / want.norm();
      CAPTURE(sensor, s, col, err.transpose(), want.transpose(), rel);
      CHECK(want.norm() > 1e-6 * eps);  // every column is excited
      CHECK(rel < 1e-4);
      worst = std::max(worst, rel);
    }
  }
  CAPTURE(worst);
  CHECK(worst < 1e-4);
}
