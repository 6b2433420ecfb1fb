// Tests of sins/truth/launch_vehicle.hpp's elliptic targets (target_apogee_altitude): insertion at
// perigee of a 200 × 400 km and a 200 × 2000 km orbit (the elements at cutoff against the target,
// tolerances mapped from the solver's convergence test through closed-form partials), the GTO the
// default vehicle cannot reach, validation, and the circular target unchanged bit for bit.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "launch_vehicle_fixture.hpp"
#include "sins/truth/launch_vehicle.hpp"

namespace elliptic_target_test {

constexpr double kMu = 3.986004418e14;      // μ [m³/s²] (constants.hpp's value, written out)
constexpr double kEarthRadius = 6378137.0;  // R_E [m]

/// Tolerances on h_p, h_a of an orbit inserted at perigee r_p with apogee r_a, given bounds dh [m]
/// on the insertion altitude and dv [m/s] on the insertion speed (γ's effect is second order:
/// below 1 mm for |γ| < 1.4e-6 rad, δe ≈ (1 − e²)γ²/(2e), counted as the 1 mm term). At γ = 0,
/// r_p = r and r_a = 2a − r with a from vis-viva, so ∂r_p/∂r = 1, ∂r_p/∂v = 0,
/// ∂r_a/∂r = 4a²/r² − 1, ∂r_a/∂v = 4a²v/μ.
struct ApsisTolerance {
  double perigee;
  double apogee;
};
ApsisTolerance apsis_tolerance(double h_p, double h_a, double dh, double dv) {
  const double rp = kEarthRadius + h_p, ra = kEarthRadius + h_a, a = 0.5 * (rp + ra);
  const double v = std::sqrt(2.0 * kMu * ra / (rp * (rp + ra)));
  const double dra_dr = 4.0 * a * a / (rp * rp) - 1.0, dra_dv = 4.0 * a * a * v / kMu;
  return {dh + 1e-3, dra_dr * dh + dra_dv * dv + 1e-3};
}

}  // namespace elliptic_target_test

TEST_CASE("elliptic target 200 x 400 km: the truth at T0 is inserted at perigee of the target orbit",
          "[launch_vehicle][elliptic]") {
  namespace et = elliptic_target_test;
  sins::LaunchVehicleParams<double> p;
  p.target_altitude = 200e3;
  p.target_apogee_altitude = 400e3;
  sins::TruthTrajectory<double> tr;
  sins::LaunchVehicleSolution<double> s;
  REQUIRE(sins::launch_vehicle_truth(p, 0.005, &tr, &s) == sins::Status::ok);
  INFO(s.message);
  CHECK(s.payload_mass > 0.0);
  // Bounds on the T0 run's insertion errors: the solver's |r_i| < 1e-4 (0.1 m, 5e-6°, 1e-4 m/s) plus
  // the T0-vs-solve_dt integration difference the circular tests allow (10 m, 0.01 m/s; γ: 0.01 m/s
  // across the 7.8 km/s velocity, 1.3e-6 rad).
  const double dh = 0.1 + 10.0, dv = 1e-4 + 0.01, dgamma = sins::deg2rad(5e-6) + 0.01 / 7842.0;
  CHECK(std::abs(s.altitude_error) < dh);
  CHECK(std::abs(s.flight_path_angle) < dgamma);
  CHECK(std::abs(s.speed_error) < dv);
  // The elements of the last sample, computed here from R_B, V_B (orbit_elements is tested against
  // closed forms in test_orbit.cpp).
  const auto oe = sins::orbit_elements<double>(tr.R_B.back(), tr.V_B.back(), p.site.spin_axis_B());
  const auto tol = et::apsis_tolerance(200e3, 400e3, dh, dv);  // 10.1 m, 67.0 m
  CHECK(std::abs(oe.periapsis_altitude - 200e3) < tol.perigee);
  CHECK(std::abs(oe.apoapsis_altitude - 400e3) < tol.apogee);
  // e* = (r_a − r_p)/(r_a + r_p); |δe| ≤ 2(r_p·δr_a + r_a·δr_p)/(r_a + r_p)².
  const double rp = et::kEarthRadius + 200e3, ra = et::kEarthRadius + 400e3;
  const double tol_e = 2.0 * (rp * tol.apogee + ra * tol.perigee) / ((ra + rp) * (ra + rp));
  CHECK(std::abs(oe.eccentricity - (ra - rp) / (ra + rp)) < tol_e);
  // The speed error is against the perigee speed v_p(r), not the circular one (closed forms at
  // 200 km: v_p = 7842.3 m/s, v_c = 7784.3 m/s, 58 m/s apart).
  CHECK(s.cutoff.speed - s.cutoff.circular_speed > 50.0);
}

TEST_CASE("elliptic target 200 x 2000 km: the solver closes with a positive payload",
          "[launch_vehicle][elliptic]") {
  namespace et = elliptic_target_test;
  sins::LaunchVehicleParams<double> p;
  p.target_altitude = 200e3;
  p.target_apogee_altitude = 2000e3;
  sins::LaunchVehicleSolution<double> s;
  REQUIRE(sins::solve_launch(p, &s) == sins::Status::ok);
  CHECK(s.payload_mass > 0.0);
  // The elements of the last coarse run, within the solver's convergence alone (0.1 m, 1e-4 m/s):
  // 0.1 m and 0.88 m.
  const auto tol = et::apsis_tolerance(200e3, 2000e3, 0.1, 1e-4);
  CHECK(std::abs(s.cutoff.periapsis_altitude - 200e3) < tol.perigee);
  CHECK(std::abs(s.cutoff.apoapsis_altitude - 2000e3) < tol.apogee);
}

TEST_CASE("a GTO (185 x 35786 km) is out of the default vehicle's reach: refused with the payload it needs",
          "[launch_vehicle][elliptic]") {
  namespace et = elliptic_target_test;
  sins::LaunchVehicleParams<double> p;
  p.target_altitude = 185e3;
  p.target_apogee_altitude = 35786e3;
  sins::LaunchVehicleSolution<double> s;
  CHECK(sins::solve_launch(p, &s) == sins::Status::bad_parameter);
  INFO(s.message);
  CHECK(s.field == "target_apogee_altitude");
  // Newton converged on a lighter-than-empty vehicle: the message carries that (negative) payload.
  CHECK(s.payload_mass < 0.0);
  CHECK(s.message.find("negative payload of " + std::to_string(s.payload_mass) + " kg") != std::string::npos);
  // ... at the GTO's perigee speed v_p = √(2μ·r_a/(r_p(r_p + r_a))) = 10 252 m/s (closed form), to the
  // solver's 1e-4 m/s plus |∂v_p/∂r|·0.1 m = 8.9e-4 /s · 0.1 m = 0.9e-4 m/s.
  const double rp = et::kEarthRadius + 185e3, ra = et::kEarthRadius + 35786e3;
  CHECK(std::abs(s.cutoff.speed - std::sqrt(2.0 * et::kMu * ra / (rp * (rp + ra)))) < 2e-4);
}

TEST_CASE("target_apogee_altitude is validated and named", "[launch_vehicle][elliptic]") {
  sins::LaunchVehicleSolution<double> s;
  for (double ha : {100e3, -1.0, 1e8, std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::infinity()}) {
    INFO("target_apogee_altitude " << ha);
    sins::LaunchVehicleParams<double> p;
    p.target_altitude = 200e3;  // an apogee below this perigee is refused
    p.target_apogee_altitude = ha;
    const char* what = "";
    CHECK(p.validate(&what) == sins::Status::bad_parameter);
    CHECK(std::string(what) == "target_apogee_altitude");
    CHECK(sins::solve_launch(p, &s) == sins::Status::bad_parameter);
    CHECK(s.field == "target_apogee_altitude");
  }
  sins::LaunchVehicleParams<double> p;
  for (double ha : {0.0, 360e3, 99e6}) {  // circular, circular through the elliptic residual, the bound
    p.target_apogee_altitude = ha;
    CHECK(p.validate() == sins::Status::ok);
  }
}

TEST_CASE("circular target: the original residual bit for bit, and the elliptic one with r_a = r_p agrees",
          "[launch_vehicle][elliptic]") {
  const auto& d = sins_test::default_launch();
  REQUIRE(d.status == sins::Status::ok);
  CHECK(d.params.target_apogee_altitude == 0.0);  // the default is the circular target
  sins::LaunchVehicleParams<double> p;
  sins::LaunchVehicleSolution<double> circ, ell;
  REQUIRE(sins::solve_launch(p, &circ) == sins::Status::ok);
#if defined(__x86_64__) && !defined(__FMA__)
  // Recorded before target_apogee_altitude existed (commit 49aee45, printf("%a") of solve_launch and of
  // launch_vehicle_truth at T0 = 0.005 s on the default scenario). The same bits were measured with
  // GCC -O0, -O2 and -O3 -ffp-contract=off and with clang -O2 on x86-64 without FMA; a build that
  // may fuse a·b + c (FMA targets) rounds differently and skips this part.
  CHECK(circ.pitch_at_staging == 0x1.6a7c6acbb9af4p-1);
  CHECK(circ.steering_rate == 0x1.df4c8c91b03c9p-9);
  CHECK(circ.payload_mass == 0x1.b1567d6021c23p+9);
  CHECK(circ.iterations == 4);
  CHECK(circ.cutoff.altitude == 0x1.5f9000000079p+18);
  CHECK(circ.cutoff.flight_path_angle == 0x1.31b0634414352p-47);
  CHECK(circ.cutoff.speed == 0x1.e0b494141fe3dp+12);
  CHECK(circ.speed_error == 0x1.38p-34);
  CHECK(d.solution.pitch_at_staging == circ.pitch_at_staging);
  CHECK(d.truth.R_B.back() == sins::Vec3<double>(0x1.86fb9ddaca753p+20, 0x1.8f7a8bff405ccp+22, -0x1.001b04237726dp+6));
  CHECK(d.truth.V_B.back() == sins::Vec3<double>(0x1.d2ee546f6c211p+12, -0x1.c90029adf93fep+10, -0x1.6c1d927950d95p+1));
#endif
  // The elliptic residual with r_a = r_p is a different function with the same root; Newton from the
  // same guess lands on it to far inside the convergence test (measured: 2e-13 relative on m_pl).
  p.target_apogee_altitude = p.target_altitude;
  REQUIRE(sins::solve_launch(p, &ell) == sins::Status::ok);
  CHECK(std::abs(ell.pitch_at_staging - circ.pitch_at_staging) <= 1e-9 * std::abs(circ.pitch_at_staging));
  CHECK(std::abs(ell.steering_rate - circ.steering_rate) <= 1e-9 * std::abs(circ.steering_rate));
  CHECK(std::abs(ell.payload_mass - circ.payload_mass) <= 1e-9 * std::abs(circ.payload_mass));
  // ... and the two paths really differ (the elliptic one is not the circular one relabelled).
  CHECK(ell.payload_mass != circ.payload_mass);
}
