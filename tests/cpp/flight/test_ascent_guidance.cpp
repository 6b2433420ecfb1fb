// Tests of sins/flight/ascent_guidance.hpp against closed forms: the linear-tangent law's rate and
// acceleration (derivatives of atan), the predictor against the rocket equation in (nearly) free
// space with its RK4 convergence at the predicted ratio 16, the pitch offset as a rotation, the
// energy cutoff (G4) against the exact crossing of a rocket-equation burn, and the refusals.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "sins/flight/ascent_guidance.hpp"

namespace ascent_guidance_test {

using sins::Vec3;


/// A guidance far from the Earth: at |R| = 1e13 m gravity is μ/r² = 4e-12 m/s², so over 100 s it
/// moves the velocity by 4e-10 m/s and the position by 2e-8 m — below every tolerance here.
sins::AscentGuidance<double> far_guidance(double exhaust_velocity) {
  sins::AscentGuidanceConfig<double> c;
  c.perigee_radius = 7.0e6;
  c.apogee_radius = 7.0e6;
  c.exhaust_velocity = exhaust_velocity;
  sins::AscentGuidance<double> g;
  REQUIRE(g.configure(c) == sins::Status::ok);
  return g;
}

TEST_CASE("linear-tangent law: pitch atan(A - b t), rate and acceleration its derivatives", "[guidance]") {
  const sins::LinearTangentSteering<double> s{100.0, 0.7, 2.5e-3};
  const double h = 1e-3;
  for (double t : {100.0, 180.0, 350.0, 600.0}) {
    const auto c = s.at(t);
    CHECK(c.pitch == Approx(std::atan(0.7 - 2.5e-3 * (t - 100.0))).margin(1e-15));
    // Central differences: truncation ϑ'''h²/6 ≤ 1e-12 here, round-off 1e-16/h = 1e-13.
    CHECK(c.rate == Approx((s.at(t + h).pitch - s.at(t - h).pitch) / (2 * h)).margin(1e-11));
    CHECK(c.acceleration == Approx((s.at(t + h).rate - s.at(t - h).rate) / (2 * h)).margin(1e-11));
    CHECK(s.rebased(250.0).at(t).pitch == Approx(c.pitch).margin(1e-15));
  }
}

TEST_CASE("predictor: the rocket equation in free space, 4th order in the step", "[guidance]") {
  // Constant pitch 0 (b = 0) from rest: v(t) = v_e·ln(1/(1 − t/τ)) along x,
  // x(t) = v_e·(t + (τ − t)·ln(1 − t/τ)) (its integral), τ = v_e/a0.
  const double ve = 3334.0, a0 = 10.0, tau = ve / a0, T = 200.0;
  const Vec3<double> R0(0.0, 1.0e13, 0.0), V0 = Vec3<double>::Zero();
  const double v_exact = ve * std::log(1.0 / (1.0 - T / tau));
  const double x_exact = ve * (T + (tau - T) * std::log(1.0 - T / tau));
  double err[2], err_x[2];
  for (int k = 0; k < 2; ++k) {
    sins::AscentGuidanceConfig<double> c = far_guidance(ve).config();
    c.predictor_steps = 20 << k;
    sins::AscentGuidance<double> g;
    REQUIRE(g.configure(c) == sins::Status::ok);
    Vec3<double> R, V;
    REQUIRE(g.predict(R0, V0, a0, 0.0, 0.0, T, &R, &V));
    CHECK(std::abs(V.y()) < 1e-6);  // gravity's 4e-10 m/s and the zero-pitch law
    CHECK(std::abs(V.z()) == 0.0);
    err[k] = std::abs(V.x() - v_exact);
    err_x[k] = std::abs(R.x() - R0.x() - x_exact);
  }
  // RK4 on a smooth right-hand side: halving the step divides the error by 2⁴ = 16 (±25 % for the
  // next term of the expansion at τ/T = 1.67).
  CHECK(err[0] / err[1] == Approx(16.0).epsilon(0.25));
  CHECK(err_x[0] / err_x[1] == Approx(16.0).epsilon(0.25));
  // 40 steps over 200 s (the predictor's default resolution): 4e-4 m/s and 1.8e-3 m measured of
  // 6.5 km/s and 259 km — the predictor's own error is far below what guidance corrects each cycle.
  CHECK(err[1] < 1e-3);
  CHECK(err_x[1] < 5e-3);
}

TEST_CASE("predictor: a pitch offset rotates the thrust by it", "[guidance]") {
  const double ve = 3334.0, a0 = 20.0, T = 100.0, off = 0.01;
  const sins::AscentGuidance<double> g = far_guidance(ve);
  const Vec3<double> R0(0.0, 1.0e13, 0.0), V0 = Vec3<double>::Zero();
  Vec3<double> R, V, R1, V1;
  const double pitch = 0.3;
  REQUIRE(g.predict(R0, V0, a0, std::tan(pitch), 0.0, T, &R, &V, off));
  REQUIRE(g.predict(R0, V0, a0, std::tan(pitch + off), 0.0, T, &R1, &V1));
  CHECK((V - V1).norm() < 1e-9 * V.norm());  // the same direction, two routes (the sum formula vs tan)
  CHECK(std::atan2(V.y(), V.x()) == Approx(pitch + off).margin(1e-12));
}

TEST_CASE("energy cutoff: the quadratic root against a rocket-equation burn's exact crossing", "[guidance]") {
  // Speed along x under a(s) = a0/(1 − s/τ), far out and across the radius: v(s) = v0 +
  // v_e·ln(1/(1 − s/τ)), so ε(s) = v(s)²/2 − μ/r crosses ε* at s* = τ·(1 − exp(−(v1 − v0)/v_e)).
  // The energy's μ is set to 1e18 m³/s² so that the target is bound (ε* < 0) at r = 1.5e9 m with
  // the speed of an orbit insertion; then over 40 ms the 304 m flown along x raise r by 3e-5 m,
  // −μ/r by 1.4e-5 m²/s² (4e-11 s of t_c), and the Earth's gravity (1.8e-4 m/s², the gravity
  // model's μ) does no work on V ⟂ R to first order — the closed form holds far below the tolerance.
  const double ve = 3334.0, a0 = 42.0, tau = ve / a0, v0 = 7600.0, r = 1.5e9, mu = 1e18;
  const Vec3<double> R(0.0, r, 0.0), V(v0, 0.0, 0.0), f(a0, 0.0, 0.0);
  sins::AscentGuidanceConfig<double> c = far_guidance(ve).config();
  c.mu = mu;
  for (double s_star : {0.003, 0.021, 0.039}) {
    const double v1 = v0 + ve * std::log(1.0 / (1.0 - s_star / tau));
    const double eps_star = 0.5 * v1 * v1 - mu / r;
    c.perigee_radius = c.apogee_radius = -mu / (2.0 * eps_star);  // ε* = −μ/(2 r_p)
    sins::AscentGuidance<double> g;
    REQUIRE(g.configure(c) == sins::Status::ok);
    double t_c = -1.0;
    REQUIRE(g.cutoff_in(10.0, 0.04, R, V, f, &t_c));
    // Third-order term ε⃛s³/6 with ε⃛ = 3a·ȧ + v·ä ≈ 270 m²/s⁵: ≤ 3e-3 m²/s² at s = 0.04, i.e.
    // ≤ 1e-8 s in t_c (ε̇ = 3.2e5 m²/s³); the linear root alone would be off by 1.4e-5 s.
    CHECK(t_c - 10.0 == Approx(s_star).margin(1e-7));
  }
  // Not reached within the interval, and an energy already above the target.
  c.perigee_radius = c.apogee_radius = -mu / (2.0 * (0.5 * 8000.0 * 8000.0 - mu / r));
  sins::AscentGuidance<double> g;
  REQUIRE(g.configure(c) == sins::Status::ok);
  double t_c = -1.0;
  CHECK_FALSE(g.cutoff_in(10.0, 0.04, R, V, f, &t_c));
  CHECK(t_c == -1.0);
  REQUIRE(g.cutoff_in(10.0, 0.04, R, Vec3<double>(8001.0, 0.0, 0.0), f, &t_c));
  CHECK(t_c == 10.0);
}

TEST_CASE("guidance: configuration and update refusals change nothing", "[guidance]") {
  sins::AscentGuidanceConfig<double> c;
  c.perigee_radius = 6.7e6;
  c.apogee_radius = 6.7e6;
  c.exhaust_velocity = 3334.0;
  const char* what = "";
  sins::AscentGuidanceConfig<double> bad = c;
  bad.apogee_radius = 6.6e6;
  CHECK(bad.validate(&what) == sins::Status::bad_parameter);
  CHECK(std::string(what) == "apogee_radius");
  bad = c;
  bad.perigee_radius = 6.0e6;  // below the Earth's surface
  CHECK(bad.validate(&what) == sins::Status::bad_parameter);
  CHECK(std::string(what) == "perigee_radius");
  bad = c;
  bad.exhaust_velocity = 0.0;
  CHECK(bad.validate(&what) == sins::Status::bad_parameter);
  CHECK(std::string(what) == "exhaust_velocity");
  sins::AscentGuidance<double> g;
  CHECK(g.update(1.0, Vec3<double>(6.7e6, 0, 0), Vec3<double>(0, 7e3, 0), 20.0) == sins::Status::bad_parameter);
  REQUIRE(g.configure(c) == sins::Status::ok);
  const sins::LinearTangentSteering<double> s0{150.0, 0.5, 2e-3};
  REQUIRE(g.start(s0, 500.0) == sins::Status::ok);
  const Vec3<double> R(6.6e6, 1e6, 0), V(7000.0, 300.0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(g.update(200.0, R, Vec3<double>(nan, 0, 0), 20.0) == sins::Status::non_finite_input);
  CHECK(g.update(200.0, R, V, 0.0) == sins::Status::bad_parameter);
  CHECK(g.update(200.0, R, V, 20.0, 0.5) == sins::Status::bad_parameter);  // |offset| ≥ 0.2 rad
  // t_go = 300 s ≥ τ = v_e/a0 = 167 s: the predictor's vehicle would burn out first.
  CHECK(g.update(200.0, R, V, 20.0) == sins::Status::bad_parameter);
  CHECK(g.steering().t_ref == 150.0);
  CHECK(g.steering().tan_ref == 0.5);
  CHECK(g.steering().rate == 2e-3);
  CHECK(g.predicted_cutoff() == 500.0);
  CHECK(g.counters().cycles == 0);
  // Within terminal_time of the predicted cutoff: frozen, counted, nothing else changes.
  CHECK(g.update(499.0, R, V, 20.0) == sins::Status::ok);
  CHECK(g.counters().frozen == 1);
  CHECK(g.steering().tan_ref == 0.5);
}

}  // namespace ascent_guidance_test
