// Tests of sins/analysis/closed_loop.hpp: the exact-sensor closed loop against the open-loop
// solver's orbit (circular and 200 × 400 km, double and float IMU paths), the true injection error
// of a known sensor error against the open-loop linear prediction (the free-inertial Monte Carlo's
// realization through injection_jacobian: an independent route) converging at first order as the
// error is halved, the planar guidance's unsteered plane, reproducibility for any thread count and
// chunking, and the refusals.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "sins/analysis/closed_loop.hpp"
#include "sins/analysis/monte_carlo.hpp"

namespace closed_loop_test {

using sins::InjectionElement;

constexpr double kDt = 0.02;  // the closed loop's sample period in these tests [s]

struct Scenario {
  sins::LaunchVehicleParams<double> params;
  sins::LaunchVehicleSolution<double> solution;
  sins::TruthTrajectory<double> truth;  ///< the open-loop truth at kDt
  sins::EquatorFrame<double> equator;
};

Scenario make_scenario(double perigee, double apogee) {
  Scenario s;
  s.params.target_altitude = perigee;
  s.params.target_apogee_altitude = apogee;
  REQUIRE(sins::launch_vehicle_truth(s.params, kDt, &s.truth, &s.solution) == sins::Status::ok);
  const sins::Vec3<double> k = s.params.site.spin_axis_B(), y = sins::Vec3<double>::UnitY();
  s.equator.spin_axis_B = k;
  s.equator.node_reference_B = (y - y.dot(k) * k).normalized();
  return s;
}

const Scenario& circular() {
  static const Scenario s = make_scenario(360e3, 0.0);
  return s;
}

template <class S>
sins::ClosedLoopConfig<S> config(const Scenario& sc) {
  sins::ClosedLoopConfig<S> c;
  c.vehicle = sc.params;
  c.solution = sc.solution;
  c.dt = kDt;
  c.mechanization.gravity = sc.params.gravity();
  c.equator = sc.equator;
  c.runs = 1;
  c.threads = 1;
  return c;
}

double element(const double* rec, InjectionElement e) { return rec[sins::cl_true_elements + int(e)]; }

/// The open-loop truth's cutoff elements.
sins::InjectionVector<double> open_loop_elements(const Scenario& sc) {
  return sins::injection_elements(sc.truth.R_B.back(), sc.truth.V_B.back(), sc.equator);
}

template <class S>
void check_nominal(const Scenario& sc, bool on_truth, double h_tol) {
  sins::ClosedLoopConfig<S> c = config<S>(sc);
  c.guide_on_truth = on_truth;
  sins::ClosedLoopKernel<S> k(c);
  double rec[sins::cl_record_width];
  REQUIRE(k.run(0, rec) == sins::Status::ok);
  const sins::InjectionVector<double> ol = open_loop_elements(sc);
  // Tolerances (docs/closed_loop.md §1, measured on this scenario at dt = 0.02 s): a 0.10 m,
  // h_p/h_a 2.3 m (the terminal 2 s flown on a frozen steering), i 7e-9 rad, t_c 0.8 ms early —
  // against the open-loop solver's 0.1 m / 1e-4 m/s convergence. Bounds at ~5× the measured.
  CHECK(element(rec, InjectionElement::a) == Approx(ol[int(InjectionElement::a)]).margin(0.5));
  CHECK(element(rec, InjectionElement::h_perigee) == Approx(ol[int(InjectionElement::h_perigee)]).margin(h_tol));
  CHECK(element(rec, InjectionElement::h_apogee) == Approx(ol[int(InjectionElement::h_apogee)]).margin(h_tol));
  CHECK(element(rec, InjectionElement::i) == Approx(ol[int(InjectionElement::i)]).margin(5e-8));
  CHECK(rec[sins::cl_cutoff_time] == Approx(sc.params.cutoff_time).margin(5e-3));
  // The reserve left: ṁ2·(t_f + reserve − t_c), ṁ2 = T2/(I_sp·g0) = 110 kN/(340 s·9.80665 m/s²);
  // t_c within 5 ms of t_f → within 0.17 kg of ṁ2·10 s (the default reserve).
  const double mdot2 = 110e3 / (340.0 * 9.80665);
  CHECK(rec[sins::cl_propellant_margin] == Approx(mdot2 * 10.0).margin(0.2));
  CHECK(rec[sins::cl_burnout] == 0.0);
  CHECK(rec[sins::cl_stalled_cycles] == 0.0);
  // Exact sensors: the navigation error is the mechanization's own (mm, µm/s).
  for (int i = 0; i < 3; ++i) {
    CHECK(std::abs(rec[sins::cl_nav_dR + i]) < 0.1);
    CHECK(std::abs(rec[sins::cl_nav_dV + i]) < 1e-3);
  }
}

TEST_CASE("closed loop, exact sensors: the open-loop solver's orbit", "[closed_loop]") {
  SECTION("guided on the navigation, double") { check_nominal<double>(circular(), false, 5.0); }
  SECTION("guided on the truth") { check_nominal<double>(circular(), true, 5.0); }
  SECTION("guided on the navigation, float IMU path") { check_nominal<float>(circular(), false, 5.0); }
  SECTION("a 200 x 400 km target inserted at perigee") {
    // Measured 0.03 m / 0.12 m off the target apsides (the elliptic branch of (G2)).
    const Scenario e = make_scenario(200e3, 400e3);
    check_nominal<double>(e, false, 1.0);
    sins::ClosedLoopKernel<double> k(config<double>(e));  // (the kernel keeps its own copy)
    double rec[sins::cl_record_width];
    REQUIRE(k.run(0, rec) == sins::Status::ok);
    CHECK(element(rec, InjectionElement::h_perigee) == Approx(200e3).margin(1.0));
    CHECK(element(rec, InjectionElement::h_apogee) == Approx(400e3).margin(1.0));
  }
}

/// The true injection error of realization r (closed loop minus the nominal closed loop) and the
/// open-loop linear prediction −J·δx(t_f) of the same realization's navigation error (the
/// free-inertial Monte Carlo kernel on the open-loop truth, the same streams).
struct Pair {
  sins::InjectionVector<double> closed, linear;
};

Pair injection_pair(const char* term, double scale, std::uint64_t r) {
  const Scenario& sc = circular();
  sins::ClosedLoopConfig<double> c = config<double>(sc);
  double nominal[sins::cl_record_width];
  {
    sins::ClosedLoopKernel<double> k(c);
    REQUIRE(k.run(r, nominal) == sins::Status::ok);
  }
  REQUIRE(c.terms.add(term) == sins::Status::ok);
  c.imu.accel.bias_sigma.setConstant(1e-3 * scale);  // m/s²
  c.imu.gyro.bias_sigma.setConstant(1e-6 * scale);   // rad/s
  double rec[sins::cl_record_width];
  {
    sins::ClosedLoopKernel<double> k(c);
    REQUIRE(k.run(r, rec) == sins::Status::ok);
  }
  sins::MonteCarloConfig<double> mc;
  mc.imu = c.imu;
  mc.terms = c.terms;
  mc.mechanization = c.mechanization;
  mc.output_stride = sc.truth.size() - 1;
  mc.runs = r + 2;
  sins::RealizationKernel<double> open(sc.truth, mc);
  double err[2 * sins::error_components];
  REQUIRE(open.run(r, err) == sins::Status::ok);
  Eigen::Matrix<double, 6, 1> dx;
  for (int i = 0; i < 6; ++i) dx[i] = err[sins::error_components + i];
  Pair p;
  for (int i = 0; i < int(sins::kInjectionElementCount); ++i)
    p.closed[i] = rec[sins::cl_true_elements + i] - nominal[sins::cl_true_elements + i];
  p.linear = -(sins::injection_jacobian(sc.truth.R_B.back(), sc.truth.V_B.back(), sc.equator) * dx);
  return p;
}

TEST_CASE("closed loop: a known error's true injection error converges to the linear prediction", "[closed_loop]") {
  // Guidance puts the NAVIGATED state on the target, so the true orbit misses it by −J·δx to first
  // order; the relative difference of the ratio from 1 is then O(error): halving the error halves
  // it (ratios of successive (ρ − 1) at 2 within ±30 %: the next order, measured 1.92–2.0), until
  // the guidance's own noise floor (≈ 0.1 m in a) takes over below the sizes used here.
  SECTION("accelerometer bias 32, 16, 8 mm/s²: semi-major axis") {
    double dev[3];
    for (int h = 0; h < 3; ++h) {
      const Pair p = injection_pair("accel.bias", 32.0 / double(1 << h), 3);
      const double ratio = p.closed[int(InjectionElement::a)] / p.linear[int(InjectionElement::a)];
      dev[h] = ratio - 1.0;
      // Planar guidance (docs/closed_loop.md §1): the plane is not steered, so the cross-track
      // navigation error an accelerometer bias makes does not move the true orbit's plane.
      const double ri = p.closed[int(InjectionElement::i)] / p.linear[int(InjectionElement::i)];
      CHECK(std::abs(ri) < 0.05);  // measured 0.015
    }
    CHECK(dev[0] / dev[1] == Approx(2.0).epsilon(0.3));
    CHECK(dev[1] / dev[2] == Approx(2.0).epsilon(0.3));
    CHECK(std::abs(dev[2]) < 1.5e-3);  // measured 6.9e-4 at 8 mm/s² (a 5.2 km error)
  }
  SECTION("gyro bias 16, 8, 4 µrad/s: semi-major axis and inclination") {
    double dev_a[3], dev_i[3];
    for (int h = 0; h < 3; ++h) {
      const Pair p = injection_pair("gyro.bias", 16.0 / double(1 << h), 3);
      dev_a[h] = p.closed[int(InjectionElement::a)] / p.linear[int(InjectionElement::a)] - 1.0;
      // An attitude error tilts the true thrust (the attitude loop flies the navigated attitude):
      // the true plane moves as the linear prediction says.
      dev_i[h] = p.closed[int(InjectionElement::i)] / p.linear[int(InjectionElement::i)] - 1.0;
    }
    CHECK(dev_a[0] / dev_a[1] == Approx(2.0).epsilon(0.3));
    CHECK(dev_a[1] / dev_a[2] == Approx(2.0).epsilon(0.3));
    CHECK(dev_i[0] / dev_i[1] == Approx(2.0).epsilon(0.3));
    CHECK(std::abs(dev_i[2]) < 1e-2);  // measured 4.8e-3
  }
}

TEST_CASE("closed-loop study: the same bits for any thread count and chunking", "[closed_loop]") {
  sins::ClosedLoopConfig<double> c = config<double>(circular());
  REQUIRE(c.terms.add("accel.bias") == sins::Status::ok);
  REQUIRE(c.terms.add("gyro.white_noise") == sins::Status::ok);
  c.imu.accel.bias_sigma.setConstant(1e-3);
  c.imu.gyro.white_noise_density.setConstant(1e-5);
  c.dispersions.thrust = 0.01;
  c.dispersions.payload_mass = 20.0;
  c.dispersions.liftoff_attitude = 0.003;
  c.runs = 6;
  c.block_size = 2;
  c.trajectory_every = 10.0;
  sins::ClosedLoopOutput one, two, chunk;
  c.threads = 1;
  REQUIRE(sins::run_closed_loop(c, one) == sins::Status::ok);
  c.threads = 2;
  REQUIRE(sins::run_closed_loop(c, two) == sins::Status::ok);
  REQUIRE(one.records.size() == 6u * std::size_t(sins::cl_record_width));
  CHECK(std::memcmp(one.records.data(), two.records.data(), one.records.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(one.trajectories.data(), two.trajectories.data(), one.trajectories.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(one.moments.m2.data(), two.moments.m2.data(), one.moments.m2.size() * sizeof(double)) == 0);
  c.first_block = 1;
  c.end_block = 2;
  REQUIRE(sins::run_closed_loop(c, chunk) == sins::Status::ok);
  CHECK(chunk.first_run == 2u);
  CHECK(std::memcmp(chunk.records.data(), one.records.data() + 2 * sins::cl_record_width,
                    2 * sins::cl_record_width * sizeof(double)) == 0);
  // The nominal run's envelope: from the pad (altitude 0 over the site's surface, speed the pad's
  // Earth-rate speed) to the orbit (the nominal record's semi-major axis above R_E at 360 km).
  REQUIRE(one.nominal_trajectory.size() == 2 * c.trajectory_count());
  CHECK(one.nominal_trajectory[0] == Approx(0.0).margin(1e-6));
  CHECK(one.nominal_trajectory[1] == Approx(circular().truth.V_B[0].norm()).epsilon(1e-12));
  CHECK(one.nominal_trajectory[one.nominal_trajectory.size() - 2] == Approx(360e3).margin(50.0));
  // Every realization's own dispersions (drawn, recorded) and cutoff.
  CHECK(one.records[sins::cl_payload_dispersion] != one.records[sins::cl_record_width + sins::cl_payload_dispersion]);
}

TEST_CASE("closed loop: the payload's propellant cost follows the rocket equation", "[closed_loop]") {
  // A payload lighter by Δm (< 0: heavier), propellant loads fixed. Ideal rocket equation, first
  // order: stage 1 gains δΔv1 = −Δm·v_e1·(1/m_sep − 1/m0) (m0 lift-off, m_sep at burnout), and
  // stage 2 burns δb = Δm·(1 − m_c/m_i) − (m_c/v_e2)·δΔv1 less or more (m_i its ignition mass,
  // m_c its cutoff mass): the margin moves by −δb. Gravity and drag losses change with the burn
  // times too, which the ideal equation leaves out: ±10 % (measured 5.6 %).
  const Scenario& sc = circular();
  const sins::LaunchVehicleParams<double>& p = sc.params;
  sins::ClosedLoopConfig<double> c = config<double>(sc);
  c.dispersions.payload_mass = 50.0;
  double nominal[sins::cl_record_width], rec[sins::cl_record_width];
  {
    sins::ClosedLoopKernel<double> kn(config<double>(sc));
    REQUIRE(kn.run(0, nominal) == sins::Status::ok);
  }
  sins::ClosedLoopKernel<double> k(c);
  REQUIRE(k.run(0, rec) == sins::Status::ok);
  const double dm = rec[sins::cl_payload_dispersion];
  REQUIRE(std::abs(dm) > 5.0);  // realization 0 draws −14.0 kg
  const double g0 = 9.80665, ve1 = 300.0 * g0, ve2 = 340.0 * g0;
  const double m0 = sc.solution.liftoff_mass, m_sep = m0 - p.stage1_propellant();
  const double mdot2 = 110e3 / ve2;
  const double burn2 = mdot2 * (0.5 * 1.5 + 500.0 - 144.5);  // stage 2's propellant to t_f
  const double m_i = 1600.0 + burn2 + sc.solution.payload_mass, m_c = m_i - burn2;
  const double dv1 = -dm * ve1 * (1.0 / m_sep - 1.0 / m0);
  const double db = dm * (1.0 - m_c / m_i) - (m_c / ve2) * dv1;
  CHECK(rec[sins::cl_propellant_margin] - nominal[sins::cl_propellant_margin] == Approx(-db).epsilon(0.1));
}

TEST_CASE("closed loop: refusals name the field and run nothing", "[closed_loop]") {
  const sins::ClosedLoopConfig<double> good = config<double>(circular());
  const char* what = "";
  REQUIRE(sins::validate(good, &what) == sins::Status::ok);
  auto refused = [&](sins::ClosedLoopConfig<double> c, const char* field) {
    sins::ClosedLoopOutput out;
    const sins::Status s = sins::run_closed_loop(c, out, {}, &what);
    CHECK(s != sins::Status::ok);
    CHECK(std::string(what).rfind(field, 0) == 0);
    CHECK(out.records.empty());
  };
  sins::ClosedLoopConfig<double> c = good;
  c.dt = 0.03;  // does not divide 500 s
  refused(c, "dt");
  c = good;
  c.guidance_cycle = 0.03;  // not a multiple of coning_samples·dt
  refused(c, "guidance_cycle");
  c = good;
  c.reserve_time = 0.0;
  refused(c, "reserve_time");
  c = good;
  c.solution.status = sins::Status::bad_parameter;
  refused(c, "solution");
  c = good;
  c.dispersions.thrust = 0.5;
  refused(c, "dispersions.thrust");
  c = good;
  REQUIRE(c.terms.add("init.azimuth") == sins::Status::ok);
  refused(c, "terms");
  c = good;
  c.terminal_time = -1.0;
  refused(c, "terminal_time");
  c = good;
  c.nominal_tolerance = 1e-3;  // the nominal closed loop misses by 2 m: refused before the study
  refused(c, "guidance");
}

}  // namespace closed_loop_test
