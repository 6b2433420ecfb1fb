// Tests of sins/truth/launch_vehicle.hpp: the orbit conditions at cutoff, the kinematic consistency of
// the sampled truth (finite differences), the exact increments, the initial conditions from the
// Earth's rotation, closed-form physics checks (mass, loads, attitude-hold steady state), robust
// behaviour over launch latitudes/azimuths, and clear errors on bad input. The ideal-mode tests
// (the SINS fed with this truth) are in test_ideal_mode.cpp.
#include <catch2/catch.hpp>

#include <complex>
#include <cmath>
#include <limits>
#include <string>

#include <malloc.h>

#include "launch_vehicle_fixture.hpp"
#include "sins/truth/launch_vehicle.hpp"
#include "test_tolerances.hpp"

using sins::Vec3;
using sins_test::default_launch;

// Every member of the class templates compiles in both scalars.
template class sins::detail::LaunchVehicleModel<float>;
template class sins::detail::LaunchVehicleModel<double>;
template sins::Status sins::solve_launch<float>(const sins::LaunchVehicleParams<float>&,
                                                sins::LaunchVehicleSolution<float>*);
template sins::Status sins::generate_truth<float>(const sins::LaunchVehicleParams<float>&,
                                                  const sins::LaunchVehicleSolution<float>&, float,
                                                  sins::TruthTrajectory<float>*, sins::LaunchVehicleSolution<float>*);
template sins::Status sins::launch_vehicle_truth<float>(const sins::LaunchVehicleParams<float>&, float,
                                                        sins::TruthTrajectory<float>*,
                                                        sins::LaunchVehicleSolution<float>*);

namespace {
constexpr double kG0 = 9.80665;

double altitude(const Vec3<double>& R) { return R.norm() - sins::Constants<double>::earth_radius(); }

std::size_t sample_at(const sins::TruthTrajectory<double>& tr, double t) {
  return static_cast<std::size_t>(std::lround(t / tr.dt));
}
}  // namespace

TEST_CASE("default scenario at T0: orbit conditions, layout, kinematic consistency, increments",
          "[launch_vehicle]") {
  // One process computes the default T0 truth once (~0.5 s); each SECTION re-enters here.
  SECTION("default scenario reaches the 360 km circular orbit at 500 s") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& s = d.solution;
    INFO(s.message);
    // Converged from the documented initial guess (the defaults: ϑ1 = 30°, b = 2e-3 1/s, 1000 kg).
    CHECK(d.params.pitch_guess == Approx(sins::deg2rad(30.0)));
    CHECK(s.iterations >= 1);
    CHECK(s.iterations <= 10);
    // Issue 4, item 3, checked on the 100 001-sample run at T0 (not on the coarse solver runs).
    CHECK(std::abs(s.altitude_error) < 1000.0);
    CHECK(std::abs(s.flight_path_angle) < sins::deg2rad(0.05));
    CHECK(std::abs(s.speed_error) < 1.0);
    CHECK(s.integration_dt == 0.005);
    // The three conditions bound the eccentricity: e² ≈ (2δv/v)² + δγ² with δv < 1 m/s,
    // δγ < 0.05° gives e < 1e-3.
    CHECK(s.cutoff.eccentricity < 1e-3);
    // The targeting itself converges far inside the tolerances (|r_i| < 1e-4 in tolerance units on
    // the coarse model; the T0 run differs from it by the RK4 error at h = 0.05 s, ≪ 1 m).
    CHECK(std::abs(s.altitude_error) < 10.0);
    CHECK(std::abs(s.speed_error) < 0.01);
    // Inclination: a launch in the base x–y plane from latitude φ with azimuth A gives
    // cos i = cos φ·sin A; the yaw-hold error (< 0.1°) tilts the plane by less than 0.1°.
    const double i_ref = std::acos(std::cos(d.params.site.latitude) * std::sin(d.params.site.azimuth));
    CHECK(std::abs(s.cutoff.inclination - i_ref) < sins::deg2rad(0.1));
    // Solved parameters are physical: a positive payload, pitch at staging between 0 and 90°.
    CHECK(s.payload_mass > 0.0);
    CHECK(s.pitch_at_staging > 0.0);
    CHECK(s.pitch_at_staging < sins::deg2rad(90.0));
  }

  SECTION("truth trajectory layout") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    REQUIRE(tr.consistent());
    CHECK(tr.size() == 100001);
    CHECK(tr.dt == 0.005);
    CHECK(tr.t.front() == 0.0);
    CHECK(tr.t.back() == 500.0);
    bool grid = true, unit = true, euler = true, finite = true;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      grid = grid && tr.t[k] == double(k) * 0.005;
      // |q| is renormalised after every RK4 step: within a few ulps of 1.
      unit = unit && std::abs(tr.q_B_S[k].norm() - 1.0) <= 4 * sins::Constants<double>::epsilon();
      // The stored angles describe the stored attitude in docs/conventions.md §1's sequence, built here from
      // elementary rotations (not through euler.hpp): C_B_S = Rz(ϑ)·Ry(ψ)·Rx(γ), to a few ulps.
      const auto& e = tr.euler[k];
      const Eigen::Matrix3d Ce = (Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
      euler = euler && (Ce - tr.q_B_S[k].toRotationMatrix()).cwiseAbs().maxCoeff() <= 1e-14;
      finite = finite && tr.R_B[k].allFinite() && tr.V_B[k].allFinite() && tr.q_B_S[k].coeffs().allFinite() &&
               tr.omega_S[k].allFinite() && tr.f_S[k].allFinite();
      if (k + 1 < tr.size()) finite = finite && tr.dtheta_S[k].allFinite() && tr.dv_S[k].allFinite();
    }
    CHECK(grid);
    CHECK(unit);
    CHECK(euler);
    CHECK(finite);
  }

  SECTION("truth is kinematically consistent (finite differences of the output)") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    const std::size_t n = tr.size();
    const double h = tr.dt, eps = sins::Constants<double>::epsilon();
    const auto events = sins_test::launch_events(d.params, d.solution);
    const auto gravity = d.params.gravity();
    // A 5-point stencil is used only where the solution is smooth: no event on it (the model-side
    // values at an event sample are one-sided, and f_S jumps at separation with the drag/mass) and
    // no US76 layer boundary (a kink of dρ/dh, i.e. of the drag's derivative) crossed by it.
    auto smooth = [&](std::size_t k) {
      if (k < 2 || k + 2 >= n) return false;
      for (double e : events)
        if (e >= tr.t[k - 2] && e <= tr.t[k + 2]) return false;
      const int layer = d.params.atmosphere.layer(altitude(tr.R_B[k - 2]));
      for (std::size_t j = k - 1; j <= k + 2; ++j)
        if (d.params.atmosphere.layer(altitude(tr.R_B[j])) != layer) return false;
      return true;
    };
    // D: 4th-order central derivative, error −h⁴/30·x⁽⁵⁾. x⁽⁵⁾ = (ẋ)⁽⁴⁾ is estimated from the model
    // derivative's 4th difference Δ⁴ẋ ≈ h⁴·ẋ⁽⁴⁾, so the truncation is ≈ |Δ⁴ẋ|/30.
    // Round-off: between stencil points the stored state accumulates ≤ 8 RK4 updates of ½ ulp each
    // (2 substeps per sample), weighted by Σ|c_j|/12h = 1.5/h: ≤ 6·ulp(|x|)/h.
    struct Acc {
      double err = 0, trunc = 0;
      void add(double e, double t) {
        err = std::max(err, e);
        trunc = std::max(trunc, t);
      }
    } acc_R, acc_V, acc_q;
    auto D = [&](const auto& x, std::size_t k) { return ((x[k - 2] - x[k + 2]) + 8.0 * (x[k + 1] - x[k - 1])) / (12.0 * h); };
    auto D4 = [&](const auto& x, std::size_t k) { return (x[k - 2] + x[k + 2]) - 4.0 * (x[k - 1] + x[k + 1]) + 6.0 * x[k]; };
    std::vector<Vec3<double>> acc(n);  // model acceleration C(q)·f + g
    std::vector<Eigen::Vector4d> q(n), qdot(n);
    for (std::size_t k = 0; k < n; ++k) {
      acc[k] = tr.q_B_S[k] * tr.f_S[k] + gravity.acceleration_B(tr.R_B[k]);
      const sins::Quat<double> qd = tr.q_B_S[k] * sins::Quat<double>(0, tr.omega_S[k].x(), tr.omega_S[k].y(), tr.omega_S[k].z());
      q[k] = tr.q_B_S[k].coeffs();
      qdot[k] = 0.5 * qd.coeffs();
    }
    std::size_t used = 0;
    for (std::size_t k = 2; k + 2 < n; ++k) {
      if (!smooth(k)) continue;
      ++used;
      acc_R.add((D(tr.R_B, k) - tr.V_B[k]).norm(), D4(tr.V_B, k).norm() / 30.0);
      acc_V.add((D(tr.V_B, k) - acc[k]).norm(), D4(acc, k).norm() / 30.0);
      acc_q.add((D(q, k) - qdot[k]).norm(), D4(qdot, k).norm() / 30.0);
    }
    CHECK(used > n - 200);  // only a few dozen stencils skipped (6 events, 7 layer boundaries)
    const double Rmax = 6378137.0 + 400e3, Vmax = 8000.0;
    const double round_R = 6 * eps * Rmax / h, round_V = 6 * eps * Vmax / h, round_q = 6 * eps / h;
    INFO("R: max |DR - V| = " << acc_R.err << " m/s, truncation " << acc_R.trunc << ", round-off " << round_R);
    INFO("V: max |DV - (Cf + g)| = " << acc_V.err << " m/s2, truncation " << acc_V.trunc << ", round-off " << round_V);
    INFO("q: max |Dq - q.w/2| = " << acc_q.err << " 1/s, truncation " << acc_q.trunc << ", round-off " << round_q);
    // Factor 2 on the truncation estimate (Δ⁴ẋ at the stencil centre vs x⁽⁵⁾ at an unknown ξ in it).
    CHECK(acc_R.err <= 2 * acc_R.trunc + round_R);
    CHECK(acc_V.err <= 2 * acc_V.trunc + round_V);
    CHECK(acc_q.err <= 2 * acc_q.trunc + round_q);
  }

  SECTION("increments are the integrals of the rates over each sample") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    const std::size_t n = tr.size();
    const double h = tr.dt, eps = sins::Constants<double>::epsilon();
    const auto events = sins_test::launch_events(d.params, d.solution);
    // Trapezoid rule over (t_k, t_k+1]: |∫x − h(x_k + x_k+1)/2| ≤ h³/12·max|ẍ| on the interval.
    // Local bound from the samples: |ẍ(ξ)| ≤ |Δ²x_k|/h² + 2h·max|x⃛| (Δ²x_k = h²·ẍ at a point within
    // 2h of ξ), with max|x⃛| ≈ max|Δ³x|/h³ over the run; so per interval
    //   bound_k = 1.5 · h/12 · (max(|Δ²x_k|, |Δ²x_k+1|) + 2·max|Δ³x|) + round-off,
    // 1.5 covering the sampled estimates of ẍ and x⃛. Intervals whose stencil touches an event (ẍ
    // jumps there) are skipped. The same bound with the increments shifted by one sample must
    // fail almost everywhere (an off-by-one leaves h²·|ẋ| ≫ h³·|ẍ|).
    auto d2 = [&](const std::vector<Vec3<double>>& x, std::size_t k) { return (x[k - 1] - 2.0 * x[k] + x[k + 1]).norm(); };
    auto d3 = [&](const std::vector<Vec3<double>>& x, std::size_t k) {
      return (x[k + 2] - 3.0 * x[k + 1] + 3.0 * x[k] - x[k - 1]).norm();
    };
    auto usable = [&](std::size_t k) {
      if (k < 2 || k + 3 >= n) return false;
      for (double e : events)
        if (e > tr.t[k - 2] && e < tr.t[k + 3]) return false;
      return true;
    };
    double d3w = 0, d3f = 0;
    for (std::size_t k = 2; k + 3 < n; ++k)
      if (usable(k)) {
        d3w = std::max(d3w, d3(tr.omega_S, k));
        d3f = std::max(d3f, d3(tr.f_S, k));
      }
    std::size_t used = 0, bad_th = 0, bad_v = 0, shifted_ok = 0;
    double worst_th = 0, worst_v = 0;  // err/bound
    for (std::size_t k = 2; k + 3 < n; ++k) {
      if (!usable(k)) continue;
      ++used;
      const double bw = 1.5 * h / 12 * (std::max(d2(tr.omega_S, k), d2(tr.omega_S, k + 1)) + 2 * d3w) + 16 * eps * 0.02 * h;
      const double bf = 1.5 * h / 12 * (std::max(d2(tr.f_S, k), d2(tr.f_S, k + 1)) + 2 * d3f) + 16 * eps * 60.0 * h;
      const double e_th = (tr.dtheta_S[k] - 0.5 * h * (tr.omega_S[k] + tr.omega_S[k + 1])).norm();
      const double e_v = (tr.dv_S[k] - 0.5 * h * (tr.f_S[k] + tr.f_S[k + 1])).norm();
      bad_th += e_th > bw;
      bad_v += e_v > bf;
      worst_th = std::max(worst_th, e_th / bw);
      worst_v = std::max(worst_v, e_v / bf);
      shifted_ok += (tr.dv_S[k + 1] - 0.5 * h * (tr.f_S[k] + tr.f_S[k + 1])).norm() <= bf;
    }
    INFO("used " << used << " intervals; worst err/bound: dtheta " << worst_th << ", dv " << worst_v
                 << "; shifted increments within the bound: " << shifted_ok);
    CHECK(used > n - 100);
    CHECK(bad_th == 0);
    CHECK(bad_v == 0);
    CHECK(shifted_ok < used / 100);
  }
}

TEST_CASE("default scenario at T0: initial conditions, physics, attitude hold, float model",
          "[launch_vehicle]") {
  // One process computes the default T0 truth once (~0.5 s); each SECTION re-enters here.
  SECTION("initial conditions come from the rotating pad") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    const auto& site = d.params.site;
    using C = sins::Constants<double>;
    // docs/conventions.md §1: the pad on the base y axis at R_E + h.
    CHECK(tr.R_B[0] == Vec3<double>(0, C::earth_radius() + site.altitude, 0));
    // V(0) = Ω_E × R(0): eastward at Ω_E·r·cos φ; with x down-range at azimuth A from north and
    // z = x × y, east = (sin A, 0, cos A). (A few ulps of 465 m/s: 1e-12 m/s.)
    const double r0 = C::earth_radius() + site.altitude, ve = C::earth_rate() * r0 * std::cos(site.latitude);
    CHECK((tr.V_B[0] - Vec3<double>(ve * std::sin(site.azimuth), 0, ve * std::cos(site.azimuth))).norm() <= 1e-12);
    // Nose up: ϑ = 90°, and the gyros read the Earth rate at lift-off.
    CHECK(std::abs(tr.euler[0].pitch - C::pi() / 2) <= 1e-15);
    CHECK((tr.omega_S[0] - tr.q_B_S[0].conjugate() * site.earth_rate_B()).norm() <= 1e-20);
    CHECK(std::abs(tr.omega_S[0].norm() - C::earth_rate()) <= 1e-19);
    // Lift-off specific force: thrust only (V_rel = 0 on the pad), f = T1/m0 along the nose.
    const double m0 = d.solution.liftoff_mass;
    CHECK(std::abs(tr.f_S[0].x() - d.params.stage1.thrust / m0) <= 4 * C::epsilon() * tr.f_S[0].x());
    CHECK(tr.f_S[0].tail<2>().norm() <= 1e-12);
    // m0 is the sum of the parts.
    const auto& p = d.params;
    CHECK(std::abs(m0 - (p.stage1.dry_mass + p.stage1_propellant() + p.stage2.dry_mass + p.stage2_propellant() +
                         d.solution.payload_mass)) <= 1e-9 * m0);
  }

  SECTION("physics of the ascent: mass, loads, dynamic pressure, staging") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    const auto& p = d.params;
    const auto& s = d.solution;
    INFO("m0 " << s.liftoff_mass << " kg, T/W " << s.liftoff_thrust_to_weight << ", payload " << s.payload_mass
               << " kg, max axial " << s.max_axial_load / kG0 << " g at " << s.max_axial_load_time << " s, max q "
               << s.max_dynamic_pressure << " Pa at " << s.max_dynamic_pressure_time << " s");
    // Plausibility for a light two-stage launcher (issue 4): 50–100 t, T/W 1.3–1.6, a few g,
    // max-q of tens of kPa in the first minute or so of flight.
    CHECK(s.liftoff_mass > 50e3);
    CHECK(s.liftoff_mass < 100e3);
    CHECK(s.liftoff_thrust_to_weight > 1.3);
    CHECK(s.liftoff_thrust_to_weight < 1.6);
    CHECK(s.max_axial_load > 3 * kG0);
    CHECK(s.max_axial_load < 6 * kG0);
    CHECK(s.max_dynamic_pressure > 20e3);
    CHECK(s.max_dynamic_pressure < 60e3);
    CHECK(s.max_dynamic_pressure_time > 40.0);
    CHECK(s.max_dynamic_pressure_time < 100.0);
    CHECK(s.separation_time == 141.0);
    CHECK(s.stage2_ignition_time == 143.0);
    // Mass: the stage-2 propellant is burnt exactly by cutoff, leaving dry mass + payload > 0.
    CHECK(std::abs(s.final_mass - (p.stage2.dry_mass + s.payload_mass)) <= 1e-9 * s.final_mass);
    CHECK(s.min_mass == s.final_mass);
    CHECK(s.min_mass > 0.0);
    // Axial load closed form: f_x = T/m(t) minus the drag, bounded by ½ρ|V_rel|²·C_D·A/m.
    const auto atm = p.atmosphere;
    auto drag_bound = [&](std::size_t k, double m) {
      const Vec3<double> V_rel = tr.V_B[k] - p.site.earth_rate_B().cross(tr.R_B[k]);
      return 0.5 * atm.density(altitude(tr.R_B[k])) * V_rel.squaredNorm() * p.drag_coefficient * p.reference_area / m;
    };
    const double m_bo1 = s.liftoff_mass - p.stage1_mass_flow() * p.stage1_cutoff;  // at t_1, full thrust
    const std::size_t k1 = sample_at(tr, p.stage1_cutoff - 0.005);                 // last full-thrust sample
    const double m_k1 = s.liftoff_mass - p.stage1_mass_flow() * tr.t[k1];
    CHECK(std::abs(tr.f_S[k1].x() - p.stage1.thrust / m_k1) <= drag_bound(k1, m_k1) + 1e-12);
    CHECK(std::abs(tr.f_S.back().x() - p.stage2.thrust / s.final_mass) <= drag_bound(tr.size() - 1, s.final_mass) + 1e-12);
    // The maximum is at one of the two burn-outs (T/m grows as m falls; thrust is constant).
    const double peak = std::max(p.stage1.thrust / m_bo1, p.stage2.thrust / s.final_mass);
    CHECK(std::abs(s.max_axial_load - peak) <= 0.01 * peak);
    // Coast between separation and ignition: no thrust, the specific force is drag only.
    const std::size_t kc = sample_at(tr, 142.0);
    const double m2 = p.stage2.dry_mass + p.stage2_propellant() + s.payload_mass;
    CHECK(tr.f_S[kc].norm() <= drag_bound(kc, m2) * (1 + 1e-9));
    CHECK(tr.f_S[kc].norm() > 0.0);  // drag is on (US76)
    // Altitude and speed are monotonic after the vertical rise (a sane ascent, no fall-back).
    bool climbing = true;
    for (std::size_t k = sample_at(tr, 10.0); k + 1 < tr.size(); ++k)
      climbing = climbing && altitude(tr.R_B[k + 1]) > altitude(tr.R_B[k]);
    CHECK(climbing);
  }

  SECTION("attitude hold: yaw and roll errors are the PD steady state under the thrust-arm torque") {
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto& tr = d.truth;
    const auto& p = d.params;
    const std::size_t n = tr.size();
    const auto program = sins::launch_pitch_program(p, d.solution);
    const auto cmd = program.at(500.0);
    const double hp = 0.5 * cmd.pitch;
    const sins::Quat<double> q_B_C(std::cos(hp), 0, 0, std::sin(hp));
    const Vec3<double> phi = sins::AttitudeController<double>::attitude_error(tr.q_B_S[n - 1], q_B_C);
    // Error dynamics per axis: φ̈ + 2ζω_n φ̇ + ω_n² φ = T·d/J (− ϑ̈_cmd on z). The forcing grows
    // slowly (J ∝ m, relative rate ṁ/m ≈ 0.013 1/s at cutoff), so φ ≈ forcing/ω_n² with a lag
    // correction of relative size (2ζ/ω_n)·ṁ/m ≈ 1 %; the actuator lag adds τ·ṁ/m < 0.1 %.
    const double m = d.solution.final_mass;
    const double rel_rate = p.stage2_mass_flow() / m;
    for (int i = 0; i < 3; ++i) {
      const double J = m * p.stage2.radius_of_gyration[i] * p.stage2.radius_of_gyration[i];
      const double wn = p.control.natural_frequency[i], zeta = p.control.damping[i];
      double forcing = p.stage2.thrust * p.stage2.thrust_torque_arm[i] / J;
      if (i == 2) forcing -= cmd.acceleration;
      const double predicted = forcing / (wn * wn);
      const double lag = 2 * zeta / wn * rel_rate;
      INFO("axis " << i << ": phi " << phi[i] << " predicted " << predicted << " lag correction " << lag);
      CHECK(std::abs(phi[i] - predicted) <= 2 * lag * std::abs(predicted));
    }
    // Yaw and roll stay small over the whole flight (held at zero; < 0.1° for these arms).
    double max_yaw = 0, max_roll = 0;
    for (const auto& e : tr.euler) {
      max_yaw = std::max(max_yaw, std::abs(e.yaw));
      max_roll = std::max(max_roll, std::abs(e.roll));
    }
    CHECK(max_yaw < sins::deg2rad(0.1));
    CHECK(max_roll < sins::deg2rad(0.1));
  }

  SECTION("float model agrees with the double model") {
    // The truth is generated in double (float round-off over 4e5 RK4 steps would reach kilometres
    // in R, see docs/launch_vehicle.md); the float instantiation must still compute the same
    // physics: its right-hand side agrees with double's to float round-off at states of the run.
    const auto& d = default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto pf = [&] {
      sins::LaunchVehicleParams<float> q;
      q.site = {float(d.params.site.latitude), float(d.params.site.azimuth), float(d.params.site.altitude)};
      return q;
    }();
    const sins::detail::LaunchVehicleModel<double> md(d.params, d.solution.pitch_at_staging, d.solution.steering_rate,
                                                      d.solution.payload_mass);
    const sins::detail::LaunchVehicleModel<float> mf(pf, float(d.solution.pitch_at_staging),
                                                     float(d.solution.steering_rate), float(d.solution.payload_mass));
    const auto& tr = d.truth;
    for (double t : {0.5, 60.0, 142.0, 300.0, 499.0}) {
      const std::size_t k = sample_at(tr, t);
      sins::detail::LaunchVehicleModel<double>::State x = md.initial_state();
      x.segment<3>(0) = tr.R_B[k];
      x.segment<3>(3) = tr.V_B[k];
      x.segment<4>(6) << tr.q_B_S[k].w(), tr.q_B_S[k].x(), tr.q_B_S[k].y(), tr.q_B_S[k].z();
      x.segment<3>(10) = tr.omega_S[k];
      const auto dx_d = md.derivative(tr.t[k], x, md.phase_at(tr.t[k]));
      const auto dx_f = mf.derivative(float(tr.t[k]), x.cast<float>(), mf.phase_at(float(tr.t[k])));
      INFO("t " << t);
      // V̇ (≈ |f| + |g| ≤ 60 m/s²): float rounding of R (ulp 0.5 m at 6.7e6 m → δg/g ≈ 1.5e-7) and
      // of the ~100 operations: 1e-5 relative. ω̇ is dominated by the PD terms on the attitude
      // error, which float resolves to ~1e-7 rad: kp·1e-7 ≈ 4e-7 rad/s².
      CHECK((dx_f.segment<3>(3).cast<double>() - dx_d.segment<3>(3)).norm() <= 1e-5 * 60.0);
      CHECK((dx_f.segment<3>(10).cast<double>() - dx_d.segment<3>(10)).norm() <= 4e-6);
      CHECK((dx_f.segment<3>(19).cast<double>() - dx_d.segment<3>(19)).norm() <= 1e-5 * 60.0);
    }
  }
}

TEST_CASE("IMU reading on the pad before lift-off", "[launch_vehicle]") {
  using C = sins::Constants<double>;
  for (double lat_deg : {0.0, 45.0, 62.0, 90.0}) {
    sins::LaunchVehicleParams<double> p;
    p.site.latitude = sins::deg2rad(lat_deg);
    p.site.azimuth = sins::deg2rad(37.0);
    const auto pad = sins::pad_imu_truth(p);
    const double R = p.site.pad_position_B().norm(), W = C::earth_rate(), phi = p.site.latitude;
    INFO("latitude " << lat_deg);
    CHECK(std::abs(pad.omega_S.norm() - W) <= 4 * C::epsilon() * W);
    // f = Ω×(Ω×R) − g: radial (body x, nose up) μ/R² − Ω²R cos²φ; horizontal Ω²R sinφ cosφ.
    const double radial = C::mu() / (R * R) - W * W * R * std::cos(phi) * std::cos(phi);
    CHECK(std::abs(pad.f_S.x() - radial) <= 16 * C::epsilon() * radial);
    CHECK(std::abs(pad.f_S.tail<2>().norm() - W * W * R * std::sin(phi) * std::cos(phi)) <= 1e-12);
  }
}

TEST_CASE("optional coning vibration gives the designed body-rate oscillation", "[launch_vehicle]") {
  sins::LaunchVehicleParams<double> p;
  sins::LaunchVehicleSolution<double> sol;
  REQUIRE(sins::solve_launch(p, &sol) == sins::Status::ok);  // steering of the default scenario
  p.coning_rate_amplitude = 2e-3;  // rad/s
  p.coning_frequency = 10.0;       // Hz
  sins::TruthTrajectory<double> tr;
  REQUIRE(sins::generate_truth(p, sol, 0.005, &tr) == sins::Status::ok);
  // Least-squares fit of ω_y, ω_z over 200–210 s (100 periods) to a + b·t + c·cos Ωt + s·sin Ωt.
  const double Om = 2 * sins::Constants<double>::pi() * p.coning_frequency;
  const std::size_t k0 = sample_at(tr, 200.0), k1 = sample_at(tr, 210.0);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 2> B = Eigen::Matrix<double, 4, 2>::Zero();
  for (std::size_t k = k0; k < k1; ++k) {
    const double t = tr.t[k];
    const Eigen::Vector4d phi_k(1.0, t - 205.0, std::cos(Om * t), std::sin(Om * t));
    A += phi_k * phi_k.transpose();
    B.col(0) += phi_k * tr.omega_S[k].y();
    B.col(1) += phi_k * tr.omega_S[k].z();
  }
  const Eigen::Matrix<double, 4, 2> coef = A.ldlt().solve(B);
  const double amp_y = std::hypot(coef(2, 0), coef(3, 0)), amp_z = std::hypot(coef(2, 1), coef(3, 1));
  // Closed loop from the disturbance acceleration α (amplitude a·Ω) to ω, one axis, linear:
  // ω = α·s/(s² + s·kd/(1 + sτ) + kp/(1 + sτ)), evaluated at s = iΩ (gyroscopic coupling and
  // the nonlinearity of the attitude error are O(a/Ω) ≈ 3e-5 relative).
  auto gain = [&](int axis) {
    const std::complex<double> s(0, Om);
    const double wn = p.control.natural_frequency[axis], z = p.control.damping[axis];
    const std::complex<double> lag = 1.0 + s * p.control.actuator_time_constant;
    return std::abs(s / (s * s + s * (2 * z * wn) / lag + wn * wn / lag));
  };
  const double pred_y = p.coning_rate_amplitude * Om * gain(1), pred_z = p.coning_rate_amplitude * Om * gain(2);
  INFO("amplitude y " << amp_y << " (pred " << pred_y << "), z " << amp_z << " (pred " << pred_z << ")");
  // Tolerance 1e-3 relative: the slow motion left after the linear detrend (its curvature over
  // 10 s, projected on 100 whole periods) and the RK4 amplitude error (Ωh)⁴/120 ≈ 5e-6.
  CHECK(std::abs(amp_y - pred_y) <= 1e-3 * pred_y);
  CHECK(std::abs(amp_z - pred_z) <= 1e-3 * pred_z);
  // The vibration is a coning motion: ω_y and ω_z in quadrature (phase difference 90°).
  const double phase = std::atan2(coef(3, 0), coef(2, 0)) - std::atan2(coef(3, 1), coef(2, 1));
  CHECK(std::abs(std::remainder(phase, 2 * sins::Constants<double>::pi()) - sins::Constants<double>::pi() / 2) < 1e-2);
}

TEST_CASE("no NaN and a clear outcome for latitudes 0-90 deg and any azimuth", "[launch_vehicle]") {
  // Coarse steps keep this sweep at ~1.5 s; the full grid with J2 is the [.slow] test below.
  // At the pole the azimuth only rotates the down-range axis about the spin axis (the physics is
  // the same), so one azimuth suffices there; at 45° the default azimuth 90° is tested elsewhere.
  const double grid[][2] = {{0, 0}, {0, 90}, {0, 180}, {0, 270}, {45, 0}, {45, 180}, {45, 270}, {90, 0}};
  int solved = 0;
  for (const auto& g : grid) {
    {
      const double lat = g[0], az = g[1];
      sins::LaunchVehicleParams<double> p;
      p.site.latitude = sins::deg2rad(lat);
      p.site.azimuth = sins::deg2rad(az);
      p.solve_dt = 0.1;
      sins::TruthTrajectory<double> tr;
      sins::LaunchVehicleSolution<double> s;
      const sins::Status st = sins::launch_vehicle_truth(p, 0.1, &tr, &s);
      INFO("lat " << lat << " az " << az << ": " << sins::to_string(st) << " " << s.field << " " << s.message);
      if (st == sins::Status::ok) {
        ++solved;
        bool finite = true;
        for (std::size_t k = 0; k < tr.size(); ++k)
          finite = finite && tr.R_B[k].allFinite() && tr.V_B[k].allFinite() && tr.omega_S[k].allFinite() &&
                   tr.f_S[k].allFinite() && std::isfinite(tr.euler[k].pitch);
        CHECK(finite);
        CHECK(std::abs(s.altitude_error) < 1000.0);
        CHECK(s.min_mass > 0.0);
      } else {
        // The only acceptable failure is a reported unreachable target (westward launches lose
        // up to 2·465 m/s of Earth-rotation speed), with a reason.
        CHECK(st == sins::Status::bad_parameter);
        CHECK(s.field == "target_altitude");
        CHECK(!s.message.empty());
      }
    }
  }
  CHECK(solved >= 6);  // not vacuous: most of the grid is reachable (measured: all 8)
}

TEST_CASE("launch sweep over latitude, azimuth and J2", "[launch_vehicle][.slow]") {
  for (bool j2 : {false, true})
    for (double lat = 0; lat <= 90.0; lat += 15.0)
      for (double az = 0; az < 360.0; az += 30.0) {
        sins::LaunchVehicleParams<double> p;
        p.site.latitude = sins::deg2rad(lat);
        p.site.azimuth = sins::deg2rad(az);
        p.gravity_model = j2 ? sins::GravityKind::j2 : sins::GravityKind::central;
        sins::TruthTrajectory<double> tr;
        sins::LaunchVehicleSolution<double> s;
        const sins::Status st = sins::launch_vehicle_truth(p, 0.05, &tr, &s);
        INFO("j2 " << j2 << " lat " << lat << " az " << az << ": " << s.message);
        CHECK((st == sins::Status::ok || (st == sins::Status::bad_parameter && s.field == "target_altitude")));
        if (st == sins::Status::ok) {
          bool finite = true;
          for (std::size_t k = 0; k < tr.size(); ++k)
            finite = finite && tr.R_B[k].allFinite() && tr.V_B[k].allFinite() && tr.omega_S[k].allFinite();
          CHECK(finite);
        }
      }
}

TEST_CASE("bad scenario parameters give a clear error and change nothing", "[launch_vehicle]") {
  sins::LaunchVehicleSolution<double> s;
  auto expect = [&](sins::LaunchVehicleParams<double> p, const char* field) {
    INFO(field);
    CHECK(sins::solve_launch(p, &s) == sins::Status::bad_parameter);
    CHECK(s.field == field);
  };
  sins::LaunchVehicleParams<double> p;
  p.stage1.dry_mass = -100;
  expect(p, "stage1.dry_mass");
  p = {};
  p.stage2.thrust = 0;
  expect(p, "stage2.thrust");
  p = {};
  p.stage1.isp = std::numeric_limits<double>::quiet_NaN();
  expect(p, "stage1.isp");
  p = {};
  p.stage1.thrust = 300e3;  // T/W < 1 even with no payload: the vehicle cannot lift off
  expect(p, "stage1.thrust");
  p = {};
  p.site.latitude = sins::deg2rad(95.0);
  expect(p, "site.latitude");
  p = {};
  p.stage1_cutoff = 5;  // before the end of the vertical rise
  expect(p, "stage1_cutoff");
  p = {};
  p.cutoff_time = 100;  // before stage-2 ignition
  expect(p, "cutoff_time");
  p = {};
  p.control.actuator_time_constant = 2;  // unstable loop
  expect(p, "control.actuator_time_constant");

  // T0 ≤ 0, or not dividing t_f: bad_time_step, and the output is left untouched (checked before
  // any integration, so a plausible steering is enough here).
  const sins::LaunchVehicleParams<double> p0;
  sins::LaunchVehicleSolution<double> steer;
  steer.pitch_at_staging = sins::deg2rad(40.0);
  steer.steering_rate = 3.7e-3;
  steer.payload_mass = 800.0;
  sins::TruthTrajectory<double> out;
  out.t = {42.0};
  for (double dt : {0.0, -0.005, 0.003, std::numeric_limits<double>::infinity()}) {
    INFO("dt " << dt);
    CHECK(sins::generate_truth(p0, steer, dt, &out) == sins::Status::bad_time_step);
    CHECK(out.t.size() == 1);
    CHECK(out.t[0] == 42.0);
    CHECK(sins::launch_vehicle_truth(p0, dt, &out, &s) == sins::Status::bad_time_step);
    CHECK(s.field == "dt");
    CHECK(out.t.size() == 1);
  }
}

TEST_CASE("an unreachable orbit is reported, not a hang", "[launch_vehicle]") {
  sins::LaunchVehicleSolution<double> s;
  for (double target : {5000e3}) {
    sins::LaunchVehicleParams<double> p;
    p.target_altitude = target;
    p.solve_dt = 0.1;
    const sins::Status st = sins::solve_launch(p, &s);
    INFO("target " << target << ": " << s.message << " (" << s.iterations << " iterations)");
    CHECK(st == sins::Status::bad_parameter);
    CHECK(s.field == "target_altitude");
    CHECK(s.message.find("unreachable") != std::string::npos);
    // Bounded work, counted rather than timed (a wall-clock bound fails on a loaded or sanitizer
    // machine and passes a slow loop on a fast one): each Newton iteration is 3 + ≤ 9 coarse runs
    // (solve_launch), and the iterations reported never exceed max_iterations (measured: Newton
    // stalls after 1 iteration here).
    CHECK(s.iterations >= 0);
    CHECK(s.iterations <= p.max_iterations);
  }
  // The iteration cap is obeyed: a target that does converge (the default) given too few
  // iterations stops at exactly max_iterations with its own status, not later.
  for (int cap : {1, 2}) {
    sins::LaunchVehicleParams<double> p;
    p.solve_dt = 0.1;
    p.max_iterations = cap;
    INFO("max_iterations " << cap);
    CHECK(sins::solve_launch(p, &s) == sins::Status::bad_parameter);
    CHECK(s.field == "max_iterations");
    CHECK(s.iterations == cap);
  }
  // A second stage too weak for orbit (20 kN burns 2.1 t: the orbit needs a negative payload).
  sins::LaunchVehicleParams<double> p;
  p.stage2.thrust = 20e3;
  p.solve_dt = 0.1;
  CHECK(sins::solve_launch(p, &s) == sins::Status::bad_parameter);
  CHECK(s.field == "target_altitude");
}

TEST_CASE("J2 gravity option: the targeting still closes", "[launch_vehicle]") {
  sins::LaunchVehicleParams<double> p;
  p.gravity_model = sins::GravityKind::j2;
  sins::LaunchVehicleSolution<double> s;
  REQUIRE(sins::solve_launch(p, &s) == sins::Status::ok);
  CHECK(std::abs(s.altitude_error) < 1000.0);
  CHECK(std::abs(s.flight_path_angle) < sins::deg2rad(0.05));
  CHECK(std::abs(s.speed_error) < 1.0);
  // J2 changes the solution measurably (it is not silently ignored): J2/|g| ~ 1e-3 of gravity
  // over the flight moves the solved payload by kilograms, not by round-off.
  sins::LaunchVehicleSolution<double> central;
  REQUIRE(sins::solve_launch(sins::LaunchVehicleParams<double>{}, &central) == sins::Status::ok);
  CHECK(std::abs(s.payload_mass - central.payload_mass) > 0.1);
}

TEST_CASE("runs are deterministic", "[launch_vehicle]") {
  sins::LaunchVehicleParams<double> p;
  p.solve_dt = 0.1;
  sins::TruthTrajectory<double> a, b;
  sins::LaunchVehicleSolution<double> sa, sb;
  REQUIRE(sins::launch_vehicle_truth(p, 0.05, &a, &sa) == sins::Status::ok);
  REQUIRE(sins::launch_vehicle_truth(p, 0.05, &b, &sb) == sins::Status::ok);
  bool same = sa.payload_mass == sb.payload_mass;
  for (std::size_t k = 0; k < a.size(); ++k)
    same = same && a.R_B[k] == b.R_B[k] && a.q_B_S[k].coeffs() == b.q_B_S[k].coeffs() && a.f_S[k] == b.f_S[k];
  CHECK(same);
}

TEST_CASE("the truth integrator step does not touch the heap", "[launch_vehicle]") {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && defined(__GLIBC_MINOR__) && \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  sins::LaunchVehicleParams<double> p;
  const sins::detail::LaunchVehicleModel<double> model(p, sins::deg2rad(40.0), 3.7e-3, 800.0);
  auto x = model.initial_state();
  const struct mallinfo2 before = mallinfo2();
  // 150 s across three events (vertical rise end, tail-off start, separation) at T0 = 0.005 s.
  for (int k = 0; k < 30000; ++k) model.advance(0.005 * k, 0.005 * (k + 1), 0.0025, x);
  const struct mallinfo2 after = mallinfo2();
  CHECK(after.uordblks == before.uordblks);
  CHECK(after.hblkhd == before.hblkhd);
  CHECK(x.allFinite());
#else
  SUCCEED("allocation count needs glibc >= 2.33 without ASan");
#endif
}
