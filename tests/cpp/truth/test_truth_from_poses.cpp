// truth_from_poses.hpp, waypoints.hpp: convergence orders on analytic motions and on the launch
// vehicle decimated to 10 Hz, the ideal mode on a refitted truth, the quadrature, bad input.
// Predicted orders (docs/own_trajectories.md §2): an interpolating quintic spline of a smooth
// function errs by O(h⁶) in value, O(h⁵) in the 1st and O(h⁴) in the 2nd derivative. So ω_S and
// Δθ_S (from q̇) are O(h⁵); f_S is O(h⁴) when the acceleration dominates its error and O(h⁶)
// when the position is exact and only the attitude (O(h⁶)) rotates g. Halving h must divide
// the error by 2^p within 10 % (the criterion).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include "launch_vehicle_fixture.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/truth/truth_from_poses.hpp"
#include "sins/truth/waypoints.hpp"
#include "test_tolerances.hpp"

using sins::FitDiagnostic;
using sins::Status;
using Vd = sins::Vec3<double>;
using Qd = sins::Quat<double>;

namespace {
using sins_test::kPi;

// An analytic motion: R, V, A, q, ω in closed form, Δθ = ∫ω in closed form.
struct Motion {
  std::function<Vd(double)> R, V, A;
  std::function<Qd(double)> q;
  std::function<Vd(double)> omega;
  std::function<Vd(double, double)> dtheta;
};

Qd rot(double angle, const Vd& axis) { return Qd(Eigen::AngleAxisd(angle, axis.normalized())); }

// Coning: q = Rx(Wt)·Ry(α)·Rx(−Wt); ω_S = W·(cos α − 1, −sin α sin Wt, sin α cos Wt) (product rule).
// At rest at |R| = 6.4e6 m, so f_S = −C_S_B·g: its error is the attitude's, O(h⁶).
Motion coning() {
  const double W = 2 * kPi * 0.5, a = 5 * kPi / 180;
  const Vd R0(0, 6.4e6, 0);
  Motion m;
  m.R = [=](double) { return R0; };
  m.V = [=](double) { return Vd::Zero().eval(); };
  m.A = [=](double) { return Vd::Zero().eval(); };
  m.q = [=](double t) { return rot(W * t, Vd::UnitX()) * rot(a, Vd::UnitY()) * rot(-W * t, Vd::UnitX()); };
  m.omega = [=](double t) { return Vd(W * (std::cos(a) - 1), -W * std::sin(a) * std::sin(W * t), W * std::sin(a) * std::cos(W * t)); };
  m.dtheta = [=](double t1, double t2) {
    return Vd(W * (std::cos(a) - 1) * (t2 - t1), std::sin(a) * (std::cos(W * t2) - std::cos(W * t1)),
              std::sin(a) * (std::sin(W * t2) - std::sin(W * t1)));
  };
  return m;
}

// Circular orbit r = 6771 km at 1.2× the orbital rate (so f ≠ 0), body turning as q = Rz(βt)·Rx(γt):
// ω_S = (γ, β sin γt, β cos γt).
Motion orbit() {
  const double r = 6.771e6, n = 1.2 * std::sqrt(3.986004418e14 / (r * r * r)), b = 0.8, c = 0.5;
  Motion m;
  m.R = [=](double t) { return Vd(r * std::cos(n * t), r * std::sin(n * t), 0); };
  m.V = [=](double t) { return Vd(-r * n * std::sin(n * t), r * n * std::cos(n * t), 0); };
  m.A = [=](double t) { return Vd(-r * n * n * std::cos(n * t), -r * n * n * std::sin(n * t), 0); };
  m.q = [=](double t) { return rot(b * t, Vd::UnitZ()) * rot(c * t, Vd::UnitX()); };
  m.omega = [=](double t) { return Vd(c, b * std::sin(c * t), b * std::cos(c * t)); };
  m.dtheta = [=](double t1, double t2) {
    return Vd(c * (t2 - t1), b / c * (std::cos(c * t1) - std::cos(c * t2)), b / c * (std::sin(c * t2) - std::sin(c * t1)));
  };
  return m;
}

// Sinusoidal vibration (sample Nyquist 5 Hz): 1 cm at 1 Hz along u, 1e-4 rad at 0.5 Hz about e.
Motion vibration() {
  const double w = 2 * kPi * 1.0, a = 0.01, th = 1e-4, wa = 2 * kPi * 0.5;
  const Vd R0(1e5, 6.4e6, -2e5), u = Vd(1, 0.5, 0.2).normalized(), e = Vd(0.3, -1, 0.5).normalized();
  const Qd q0 = rot(0.7, Vd(1, 1, 0));
  Motion m;
  m.R = [=](double t) { return (R0 + a * std::sin(w * t) * u).eval(); };
  m.V = [=](double t) { return (a * w * std::cos(w * t) * u).eval(); };
  m.A = [=](double t) { return (-a * w * w * std::sin(w * t) * u).eval(); };
  m.q = [=](double t) { return q0 * rot(th * std::sin(wa * t + 0.3), e); };
  m.omega = [=](double t) { return (th * wa * std::cos(wa * t + 0.3) * e).eval(); };
  m.dtheta = [=](double t1, double t2) { return (th * (std::sin(wa * t2 + 0.3) - std::sin(wa * t1 + 0.3)) * e).eval(); };
  return m;
}

struct Err {
  double omega = 0, f = 0, dtheta = 0, dv = 0;  // max over the IMU samples: rad/s, m/s², rad, m/s
};

// Fit m sampled every h over [0, T], sample at 200 Hz, errors against the closed forms (Δv
// against the 16-node Gauss–Legendre integral of the analytic f_S, whose error is below 1e-16)
// over the interior [1.5 s, T − 1.5 s]: near the ends the not-a-knot conditions add an error of
// the same order but ~100× larger, which decays by ≈ 0.43 per sample into the interior (docs §2);
// 1.5 s is 15 samples at 10 Hz, leaving < 1e-3 of it.
Err fit_errors(const Motion& m, double h, double T, const sins::GravityModel<double>& g, double margin = 1.5) {
  std::vector<double> t;
  std::vector<Vd> R;
  std::vector<Qd> q;
  for (int i = 0; i * h <= T + 1e-9; ++i) {
    t.push_back(i * h);
    R.push_back(m.R(i * h));
    q.push_back(m.q(i * h));
  }
  sins::TruthTrajectory<double> tr;
  FitDiagnostic d;
  REQUIRE(sins::truth_from_poses(t, R, q, g, 200.0, &tr, &d) == Status::ok);
  static const sins::GaussLegendre<16> gl;
  auto f_true = [&](double x) { return (m.q(x).conjugate() * (m.A(x) - g.acceleration_B(m.R(x)))).eval(); };
  Err e;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const double x = tr.t[k];
    if (x < margin || x > T - margin) continue;
    e.omega = std::max(e.omega, (tr.omega_S[k] - m.omega(x)).norm());
    e.f = std::max(e.f, (tr.f_S[k] - f_true(x)).norm());
    if (k + 1 == tr.size()) break;
    const double x1 = tr.t[k + 1], half = 0.5 * (x1 - x);
    Vd dv = Vd::Zero();
    for (std::size_t j = 0; j < 16; ++j) dv += half * gl.w[j] * f_true(x + half * (1 + gl.x[j]));
    e.dtheta = std::max(e.dtheta, (tr.dtheta_S[k] - m.dtheta(x, x1)).norm());
    e.dv = std::max(e.dv, (tr.dv_S[k] - dv).norm());
  }
  return e;
}

void check_order(const char* what, double e_h, double e_h2, int p) {
  const double ratio = e_h / e_h2;
  INFO(what << ": error " << e_h << " at h, " << e_h2 << " at h/2, ratio " << ratio << " (2^" << p << " = "
            << std::pow(2.0, p) << ")");
  CHECK(std::abs(ratio / std::pow(2.0, p) - 1.0) <= 0.10);
}

sins::GravityModel<double> central() { return {}; }
}  // namespace

TEST_CASE("fitted truth of analytic motions sampled at 10 Hz converges at the predicted order", "[truth_from_poses]") {
  const auto g = central();
  SECTION("coning: omega, dtheta O(h^5); f O(h^6) (at rest: only the attitude rotates g)") {
    const Err a = fit_errors(coning(), 0.1, 6.0, g), b = fit_errors(coning(), 0.05, 6.0, g);
    check_order("coning omega", a.omega, b.omega, 5);
    check_order("coning dtheta", a.dtheta, b.dtheta, 5);
    check_order("coning f", a.f, b.f, 6);
    check_order("coning dv", a.dv, b.dv, 6);
    // Over the whole span (ends included) ω keeps the order; the error is far larger near the
    // ends (not-a-knot conditions; measured 475× the interior's), which the interior excludes.
    const Err fa = fit_errors(coning(), 0.1, 6.0, g, 0.0), fb = fit_errors(coning(), 0.05, 6.0, g, 0.0);
    check_order("coning omega, whole span", fa.omega, fb.omega, 5);
    INFO("end / interior error at 10 Hz: omega " << fa.omega / a.omega << ", f " << fa.f / a.f);
    CHECK(fa.omega > 10 * a.omega);
  }
  SECTION("circular orbit with body rotation: omega, dtheta O(h^5); f at the samples' round-off floor") {
    const Err a = fit_errors(orbit(), 0.1, 6.0, g), b = fit_errors(orbit(), 0.05, 6.0, g);
    check_order("orbit omega", a.omega, b.omega, 5);
    check_order("orbit dtheta", a.dtheta, b.dtheta, 5);
    // The orbit's own interpolation error (r·(n·h)⁶ ≈ 1e-16 m) is far below the rounding of the
    // samples, ε·|R| = 1.5e-9 m, which the acceleration sees amplified by ~1/h² (times a factor of
    // a few: the spline's second-derivative response to noise; measured 2.3 and 2.5): bound 10·ε|R|/h².
    const double floor_h = 10 * 2.2e-16 * 6.771e6 / (0.1 * 0.1);
    INFO("orbit f " << a.f << " / " << b.f << " m/s^2, dv " << a.dv << " / " << b.dv << " m/s");
    CHECK(a.f < floor_h);
    CHECK(b.f < 4 * floor_h);
    CHECK(a.dv < floor_h * 0.005);
    CHECK(b.dv < 4 * floor_h * 0.005);
  }
  SECTION("sinusoidal vibration at 1 Hz / 0.5 Hz: f, dv O(h^4) (acceleration); omega, dtheta O(h^5)") {
    const Err a = fit_errors(vibration(), 0.1, 6.0, g), b = fit_errors(vibration(), 0.05, 6.0, g);
    check_order("vibration omega", a.omega, b.omega, 5);
    check_order("vibration dtheta", a.dtheta, b.dtheta, 5);
    check_order("vibration f", a.f, b.f, 4);
    check_order("vibration dv", a.dv, b.dv, 4);
  }
}

namespace {
sins::TruthTrajectory<double> refit(const sins::TruthTrajectory<double>& tr, std::size_t every,
                                    const sins::GravityModel<double>& g, double imu_rate) {
  std::vector<double> t;
  std::vector<Vd> R;
  std::vector<Qd> q;
  for (std::size_t k = 0; k < tr.size(); k += every) {
    t.push_back(tr.t[k]);
    R.push_back(tr.R_B[k]);
    q.push_back(tr.q_B_S[k]);
  }
  sins::TruthTrajectory<double> out;
  FitDiagnostic d;
  REQUIRE(sins::truth_from_poses(t, R, q, g, imu_rate, &out, &d) == Status::ok);
  return out;
}

struct NavErr {
  double R = 0, V = 0, theta = 0;
};
NavErr ideal_increments(const sins::TruthTrajectory<double>& tr, const sins::GravityModel<double>& g, int N) {
  sins::MechanizationConfig<double> cfg;
  cfg.coning_samples = N;
  cfg.gravity = g;
  sins::Mechanization<double> m(cfg);
  REQUIRE(m.initialize(tr.state(0)) == Status::ok);
  std::size_t last = 0;
  bool ok = true;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    ok = ok && m.step_increment(tr.dtheta_S[k], tr.dv_S[k], tr.t[k + 1] - tr.t[k]) == Status::ok;
    if (m.pending_samples() == 0) last = k + 1;
  }
  REQUIRE(ok);
  const auto& x = m.state();
  return {(x.R_B - tr.R_B[last]).norm(), (x.V_B - tr.V_B[last]).norm(),
          sins::attitude_error_B(tr.q_B_S[last], x.q_B_S).norm()};
}
NavErr ideal_rates(const sins::TruthTrajectory<double>& tr, const sins::GravityModel<double>& g) {
  sins::MechanizationConfig<double> cfg;
  cfg.gravity = g;
  sins::Mechanization<double> m(cfg);
  REQUIRE(m.initialize(tr.state(0)) == Status::ok);
  bool ok = true;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k)
    ok = ok && m.step_rates(tr.omega_S[k], tr.f_S[k], tr.omega_S[k + 1], tr.f_S[k + 1], tr.t[k + 1] - tr.t[k]) == Status::ok;
  REQUIRE(ok);
  const auto& x = m.state();
  const std::size_t n = tr.size() - 1;
  return {(x.R_B - tr.R_B[n]).norm(), (x.V_B - tr.V_B[n]).norm(), sins::attitude_error_B(tr.q_B_S[n], x.q_B_S).norm()};
}
}  // namespace

TEST_CASE("launch vehicle decimated to 10 Hz and refitted: orders, ideal mode, quadrature", "[truth_from_poses]") {
  const auto& d = sins_test::default_launch();
  REQUIRE(d.status == Status::ok);
  const auto g = d.params.gravity();
  SECTION("f and dv converge at O(h^2): the thrust ramps (smoothstep) make f only C1") {
    // The ascent is not smooth: the staging ramps s = 3τ² − 2τ³ leave f̈ discontinuous, so R is C³
    // with a jump in R⁽⁴⁾ and the spline's acceleration errs by O(h²) there (docs §2). 10 → 20 Hz.
    const auto a = refit(d.truth, 20, g, 200.0), b = refit(d.truth, 10, g, 200.0);
    double ef[2] = {0, 0}, edv[2] = {0, 0}, ew[2] = {0, 0};
    for (std::size_t k = 0; k + 1 < d.truth.size(); ++k) {
      const sins::TruthTrajectory<double>* fit[2] = {&a, &b};
      for (int i = 0; i < 2; ++i) {
        ef[i] = std::max(ef[i], (fit[i]->f_S[k] - d.truth.f_S[k]).norm());
        edv[i] = std::max(edv[i], (fit[i]->dv_S[k] - d.truth.dv_S[k]).norm());
        ew[i] = std::max(ew[i], (fit[i]->omega_S[k] - d.truth.omega_S[k]).norm());
      }
    }
    check_order("launch f", ef[0], ef[1], 2);
    check_order("launch dv", edv[0], edv[1], 2);
    // ω: the attitude loop's rate has a jump in a higher derivative at the pitch-over start (10 s);
    // the asymptotic order there is 2, pre-asymptotic at 10/20 Hz (measured ratio ≈ 5.2): only
    // "at least order 2" is claimed.
    INFO("launch omega: " << ew[0] << " / " << ew[1] << ", ratio " << ew[0] / ew[1]);
    CHECK(ew[0] / ew[1] >= 0.9 * 4.0);
  }
  SECTION("ideal mode on the 10 Hz refit closes like the built-in truth's") {
    // The order criterion of test_ideal_mode.cpp (p ∈ [1.8, 2.2]) and its 2× bounds: the refit's
    // errors equal the built-in truth's to 0.1 % (measured N = 1..4: 0.5310 / 1.2221 / 2.7319 /
    // 4.8466 mm, 1.671e-6 / 3.352e-6 / 7.530e-6 / 1.338e-5 m/s; attitude 2.3e-13 rad and below).
    constexpr double kRefitBoundR[5] = {0, 1.1e-3, 2.5e-3, 5.5e-3, 1.0e-2}, kRefitBoundV[5] = {0, 3.5e-6, 7.0e-6, 1.5e-5, 2.7e-5};
    const auto tr = refit(d.truth, 20, g, 200.0);
    REQUIRE(tr.size() == d.truth.size());
    NavErr e[5];
    for (int N = 1; N <= 4; ++N) {
      e[N] = ideal_increments(tr, g, N);
      INFO("N = " << N << ": dR " << e[N].R << " m, dV " << e[N].V << " m/s, dtheta " << e[N].theta << " rad");
      CHECK(e[N].R < kRefitBoundR[N]);
      CHECK(e[N].V < kRefitBoundV[N]);
      CHECK(e[N].theta < 1e-12);  // the bound (and reason) of the built-in truth's test
    }
    const double pR = std::log2(e[4].R / e[2].R), pV = std::log2(e[4].V / e[2].V);
    INFO("observed order: position " << pR << ", velocity " << pV);
    CHECK(pR > 1.8);
    CHECK(pR < 2.2);
    CHECK(pV > 1.8);
    CHECK(pV < 2.2);
    const NavErr r = ideal_rates(tr, g);
    INFO("rates: dR " << r.R << " m, dV " << r.V << " m/s, dtheta " << r.theta << " rad");
    CHECK(r.R < 6e-3);    // measured 3.084 mm
    CHECK(r.V < 2.5e-5);  // measured 1.241e-5 m/s
    CHECK(r.theta < 3.5e-9);  // measured 1.744e-9 rad
  }
  SECTION("8 Gauss-Legendre nodes are at the round-off of the integrand (24 nodes as reference)") {
    std::vector<double> t;
    std::vector<Vd> R;
    std::vector<Qd> q;
    for (std::size_t k = 0; k < d.truth.size(); k += 20) {
      t.push_back(d.truth.t[k]);
      R.push_back(d.truth.R_B[k]);
      q.push_back(d.truth.q_B_S[k]);
    }
    sins::PoseSpline<double> s;
    FitDiagnostic diag;
    REQUIRE(sins::fit_pose_spline(t, R, q, &s, &diag) == Status::ok);
    double ev = 0, et = 0;
    for (std::size_t k = 0; k + 1 < d.truth.size(); k += 37) {  // 2 700 intervals over the ascent, events included
      Vd a8, b8, a24, b24;
      sins::spline_increments<8>(s, g, d.truth.t[k], d.truth.t[k + 1], &a8, &b8);
      sins::spline_increments<24>(s, g, d.truth.t[k], d.truth.t[k + 1], &a24, &b24);
      // Scales: dt·(|f| + |g|) for Δv (f = C(A − g) is formed from two ~10 m/s² terms), dt·max(|ω|, 1e-3) for Δθ.
      const double dt = d.truth.dt;
      ev = std::max(ev, (b8 - b24).norm() / (dt * (d.truth.f_S[k].norm() + g.acceleration_B(d.truth.R_B[k]).norm())));
      et = std::max(et, (a8 - a24).norm() / (dt * std::max(d.truth.omega_S[k].norm(), 1e-3)));
    }
    INFO("8 vs 24 nodes, relative: dv " << ev << ", dtheta " << et);
    CHECK(ev < 1e-15);
    CHECK(et < 1e-14);
  }
}

TEST_CASE("truth_from_spline refuses a bad rate, gravity or span, output untouched", "[truth_from_poses]") {
  const Motion m = coning();
  std::vector<double> t;
  std::vector<Vd> R;
  std::vector<Qd> q;
  for (int i = 0; i < 11; ++i) {
    t.push_back(0.1 * i);
    R.push_back(m.R(0.1 * i));
    q.push_back(m.q(0.1 * i));
  }
  sins::PoseSpline<double> s;
  FitDiagnostic d;
  REQUIRE(sins::fit_pose_spline(t, R, q, &s, &d) == Status::ok);
  sins::TruthTrajectory<double> tr;
  tr.dt = 123.0;
  auto expect = [&](double rate, const sins::GravityModel<double>& g, Status want, const char* field) {
    FitDiagnostic dd;
    CHECK(sins::truth_from_spline(s, g, rate, &tr, &dd) == want);
    CHECK(std::strcmp(dd.field, field) == 0);
    CHECK(tr.dt == 123.0);
  };
  expect(0.0, central(), Status::bad_time_step, "imu_rate");
  expect(std::nan(""), central(), Status::bad_time_step, "imu_rate");
  expect(0.5, central(), Status::bad_time_step, "imu_rate");  // span 1 s: 1 sample
  expect(1e7, central(), Status::too_large, "imu_rate");
  sins::GravityModel<double> j2;
  j2.kind = sins::GravityKind::j2;  // no spin axis
  expect(200.0, j2, Status::bad_parameter, "gravity");
  // A rate that is not a multiple of the pose rate is fine (the quadrature splits at the poses):
  // 3.7 Hz over 1 s gives t = 0, 1/3.7, 2/3.7, 3/3.7.
  FitDiagnostic dd;
  REQUIRE(sins::truth_from_spline(s, central(), 3.7, &tr, &dd) == Status::ok);
  CHECK(tr.size() == 4);
  CHECK(tr.consistent());
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) CHECK((tr.dtheta_S[k] - m.dtheta(tr.t[k], tr.t[k + 1])).norm() < 1e-6);
}

TEST_CASE("waypoints: path through every waypoint, velocity-aligned coordinated-turn attitude", "[truth_from_poses]") {
  // A car circling at 10 m/s on a 200 m circle at a site at 45°N (base frame at the site, epoch
  // 0), waypoints every 2 s (0.1 rad of arc), central gravity, Earth rate for V_rel.
  const double lat = 45 * kPi / 180, lon = 0.2;
  const auto B = sins::BaseFrame<double>::at_site(lat, lon, 0.0);
  const Vd r_site = sins::ecef_from_geodetic(sins::Geodetic<double>{lat, lon, 100.0});
  const sins::Mat3<double> C_E_N = sins::ecef_from_ned_matrix(lat, lon);
  std::vector<double> t;
  std::vector<Vd> R;
  for (int i = 0; i <= 15; ++i) {
    const double a = 0.05 * 2 * i;  // Earth-fixed circle in the local NED plane, turned into B at t
    t.push_back(2.0 * i);
    R.push_back(B.R_B_from_ecef(r_site + C_E_N * Vd(200.0 * std::cos(a), 200.0 * std::sin(a), 0.0), t.back()));
  }
  const Vd R0 = R.front();
  sins::WaypointOptions opt;
  opt.earth_rate_B = B.earth_rate_B();
  sins::PoseSpline<double> s;
  FitDiagnostic d;
  REQUIRE(sins::waypoint_spline(t, R, nullptr, opt, &s, &d) == Status::ok);
  double dev = 0, lateral = 0, misalign = 0;
  for (std::size_t i = 0; i < t.size(); ++i) dev = std::max(dev, (s.position.value(t[i]) - R[i]).norm());
  for (double x = 0.0; x <= 30.0; x += 0.01) {
    const auto e = s.evaluate(x);
    const Vd v_rel = e.V_B - opt.earth_rate_B.cross(e.R_B);
    const Vd f_S = e.q_B_S.conjugate() * (e.A_B - opt.gravity.acceleration_B(e.R_B));
    lateral = std::max(lateral, std::abs(f_S.y()) / f_S.norm());
    misalign = std::max(misalign, (e.q_B_S * Vd::UnitX()).cross(v_rel.normalized()).norm());
  }
  INFO("waypoint reproduction " << dev << " m, lateral f " << lateral << ", nose off the velocity " << misalign << " rad");
  CHECK(dev < 1e-8);  // 8 ulps of |R| = 6.4e6 m is 1.1e-8 m
  // The attitude spline through the 100 Hz derived samples errs by O(h⁶) ≈ (ω h)⁶ with ω = 0.05
  // rad/s, h = 0.01 s: far below 1e-9; the bounds leave room for the turn's start and end.
  CHECK(lateral < 1e-9);
  CHECK(misalign < 1e-9);
  // Not derivable: a vehicle standing still (speed below min_speed) names the segment.
  std::vector<Vd> Rs;
  for (double x : t) Rs.push_back(B.R_B_from_ecef(B.ecef_from_R_B(R0, 0.0), x));  // parked
  FitDiagnostic ds;
  CHECK(sins::waypoint_spline(t, Rs, nullptr, opt, &s, &ds) == Status::bad_parameter);
  CHECK(ds.row == 0);
  CHECK(std::strcmp(ds.field, "R_B") == 0);
}
