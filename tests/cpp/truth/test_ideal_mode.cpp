// The seed paper's "ideal mode" (Fig. 4): the SINS (mechanization.hpp) fed with the launch
// vehicle's error-free IMU output reproduces the truth's R, V, q at cutoff. The truth integrates
// the same equations with RK4 at h = T0/2 (its own error at 500 s is < 1e-6 m, measured by step
// halving in docs/launch_vehicle.md), so what remains is the SINS' discretisation error, whose
// order is checked here, plus round-off.
#include <catch2/catch.hpp>

#include <cmath>

#include "launch_vehicle_fixture.hpp"
#include "sins/truth/launch_vehicle.hpp"
#include "sins/flight/mechanization.hpp"

using sins::Vec3;

namespace {
struct Errors {
  double R = 0, V = 0, theta = 0;  // |δR| [m], |δV| [m/s], |δθ| [rad] at the last update
};

Errors run_increments(const sins::TruthTrajectory<double>& tr, const sins::GravityModel<double>& g, int N) {
  sins::MechanizationConfig<double> cfg;
  cfg.coning_samples = N;
  cfg.gravity = g;
  sins::Mechanization<double> m(cfg);
  REQUIRE(m.initialize(tr.state(0)) == sins::Status::ok);
  std::size_t last = 0;
  bool ok = true;  // one assertion for the whole run (Catch2 assertions cost ~µs each)
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    ok = ok && m.step_increment(tr.dtheta_S[k], tr.dv_S[k], tr.t[k + 1] - tr.t[k]) == sins::Status::ok;
    if (m.pending_samples() == 0) last = k + 1;
  }
  REQUIRE(ok);
  const auto& x = m.state();
  REQUIRE(x.t == Approx(tr.t[last]).margin(1e-9));
  return {(x.R_B - tr.R_B[last]).norm(), (x.V_B - tr.V_B[last]).norm(),
          sins::attitude_error_B(tr.q_B_S[last], x.q_B_S).norm()};
}

Errors run_rates(const sins::TruthTrajectory<double>& tr, const sins::GravityModel<double>& g) {
  sins::MechanizationConfig<double> cfg;
  cfg.gravity = g;
  sins::Mechanization<double> m(cfg);
  REQUIRE(m.initialize(tr.state(0)) == sins::Status::ok);
  bool ok = true;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k)
    ok = ok && m.step_rates(tr.omega_S[k], tr.f_S[k], tr.omega_S[k + 1], tr.f_S[k + 1], tr.t[k + 1] - tr.t[k]) ==
                   sins::Status::ok;
  REQUIRE(ok);
  const auto& x = m.state();
  const std::size_t n = tr.size() - 1;
  return {(x.R_B - tr.R_B[n]).norm(), (x.V_B - tr.V_B[n]).norm(), sins::attitude_error_B(tr.q_B_S[n], x.q_B_S).norm()};
}

// Bounds at about twice the measured value (GCC 12 -O2, x86-64; the errors are the SINS'
// deterministic discretisation plus round-off, so they move only at round-off level between
// builds). Increments, by coning samples N = 1..4 (update N·T0, T0 = 5 ms), measured at 500 s:
//   N = 1: 0.531 mm, 1.67e-6 m/s;  N = 2: 1.222 mm, 3.348e-6 m/s;
//   N = 3: 2.732 mm, 7.53e-6 m/s;  N = 4: 4.846 mm, 1.338e-5 m/s.
constexpr double kBoundR[5] = {0, 1.1e-3, 2.5e-3, 5.5e-3, 1.0e-2};   // [m]
constexpr double kBoundV[5] = {0, 3.5e-6, 7.0e-6, 1.5e-5, 2.7e-5};   // [m/s]
// Attitude of the increment form: round-off only (see the test), measured 4.31e-13 … 4.77e-13
// rad over N = 1..4 and 4.21e-13 rad with J2: bound 1e-12 rad (2.1×).
constexpr double kBoundThetaIncrements = 1e-12;
// README ("ideal mode: |δR| ≤ 1.23 mm, |δV| ≤ 3.4 µm/s, |φ| ≤ 3·10⁻¹¹°"): the paper job's ideal
// mode is this run, N = 2 at T0 = 5 ms; checked as written, beside the 2× bounds.
constexpr double kReadmeR = 1.23e-3, kReadmeV = 3.4e-6, kReadmeTheta = 3e-11 * 3.14159265358979323846 / 180;
}  // namespace

TEST_CASE("ideal mode: the SINS fed with the exact output reproduces R, V, q at 500 s", "[ideal_mode]") {
  // Both forms share one default truth per process (each SECTION re-enters the test case).
  SECTION("increments, N = 1..4, and the observed order") {
    const auto& d = sins_test::default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto g = d.params.gravity();
    Errors e[5];
    for (int N = 1; N <= 4; ++N) {
      e[N] = run_increments(d.truth, g, N);
      INFO("N = " << N << ": dR " << e[N].R << " m, dV " << e[N].V << " m/s, dtheta " << e[N].theta << " rad");
      CHECK(e[N].R < kBoundR[N]);  // measured: the table above kBoundR
      CHECK(e[N].V < kBoundV[N]);
      // Attitude: the increments are exact and the rotation stays within 0.1° of one plane, so the
      // coning truncation is negligible; left is the round-off of ~1e5 quaternion products (SINS)
      // and ~4e5 renormalised RK4 steps (truth): a random walk √5e5·ε ≈ 1.6e-13, times a few
      // roundings per product. Measured 4.3e-13 … 4.8e-13 rad: bound 1e-12 (2.1×).
      CHECK(e[N].theta < kBoundThetaIncrements);
    }
    // The README's figures, as written (N = 2: measured 1.2219 mm, 3.348e-6 m/s, 4.33e-13 rad
    // = 2.48e-11°; the Python paper job measured 1.222 mm, 3.348e-6 m/s, 2.785e-11°).
    CHECK(e[2].R <= kReadmeR);
    CHECK(e[2].V <= kReadmeV);
    CHECK(e[2].theta <= kReadmeTheta);
    // Order: mechanization.hpp is second order in the update interval H = N·T0 (velocity-Verlet
    // gravity, compensated double integral of f), so e(4T0)/e(2T0) = 2^p with p = 2 (N = 1 uses
    // different compensation terms and is not in the asymptotic sequence). A residual
    // inconsistency ε of the truth (increments vs states) adds to both: the ratio becomes
    // 4 − 3ε/e(2T0), and p ≥ 1.8 rejects ε above ~17 % of e(2T0) (≈ 2e-4 m, 6e-7 m/s).
    const double pR = std::log2(e[4].R / e[2].R), pV = std::log2(e[4].V / e[2].V);
    INFO("observed order: position " << pR << ", velocity " << pV);
    CHECK(pR > 1.8);
    CHECK(pR < 2.2);
    CHECK(pV > 1.8);
    CHECK(pV < 2.2);
  }
  SECTION("rates, and the observed order without drag") {
    const auto& d = sins_test::default_launch();
    REQUIRE(d.status == sins::Status::ok);
    const auto g = d.params.gravity();
    const Errors e = run_rates(d.truth, g);
    INFO("rates, T0 = 0.005 s: dR " << e.R << " m, dV " << e.V << " m/s, dtheta " << e.theta << " rad");
    // Measured 3.490 mm, 1.470e-5 m/s, 1.546e-9 rad (the rate form's attitude carries the
    // linear interpolation of ω: second order, not round-off): bounds 7 mm, 3e-5 m/s, 3e-9 rad.
    CHECK(e.R < 7e-3);
    CHECK(e.V < 3e-5);
    CHECK(e.theta < 3e-9);
    // Order of the rate form: linear interpolation of (ω, f) inside each step makes it second
    // order in T0 (mechanization.hpp). With drag, f_S jumps at separation (the drag force is
    // continuous, the mass is not: Δf ≈ 6e-3 m/s² at 69 km), which a rate-sampled integrator sees
    // as a first-order error Δf·T0/2; so the order is checked with the atmosphere off, on the same
    // steering, at T0 and 2·T0: the ratio must be 2^p, p ∈ [1.8, 2.2] as above.
    auto p = d.params;
    p.atmosphere.model = sins::AtmosphereModel::none;
    sins::TruthTrajectory<double> t1, t2;
    REQUIRE(sins::generate_truth(p, d.solution, 0.005, &t1) == sins::Status::ok);
    REQUIRE(sins::generate_truth(p, d.solution, 0.01, &t2) == sins::Status::ok);
    const Errors e1 = run_rates(t1, g), e2 = run_rates(t2, g);
    const double pR = std::log2(e2.R / e1.R), pV = std::log2(e2.V / e1.V), pT = std::log2(e2.theta / e1.theta);
    INFO("no drag: dR " << e1.R << " / " << e2.R << ", dV " << e1.V << " / " << e2.V << ", dtheta " << e1.theta
                        << " / " << e2.theta << "; orders " << pR << ", " << pV << ", " << pT);
    CHECK(pR > 1.8);
    CHECK(pR < 2.2);
    CHECK(pV > 1.8);
    CHECK(pV < 2.2);
    CHECK(pT > 1.8);
    CHECK(pT < 2.2);
  }
}

TEST_CASE("ideal mode with J2 gravity needs the same gravity model in the SINS", "[ideal_mode]") {
  sins::LaunchVehicleParams<double> p;
  p.gravity_model = sins::GravityKind::j2;
  sins::TruthTrajectory<double> tr;
  sins::LaunchVehicleSolution<double> s;
  REQUIRE(sins::launch_vehicle_truth(p, 0.005, &tr, &s) == sins::Status::ok);
  const Errors e = run_increments(tr, p.gravity(), 2);
  INFO("J2, N = 2: dR " << e.R << " m, dV " << e.V << " m/s, dtheta " << e.theta << " rad");
  // Measured 1.2234 mm, 3.350e-6 m/s, 4.21e-13 rad: the N = 2 bounds of the central-gravity run.
  CHECK(e.R < kBoundR[2]);
  CHECK(e.V < kBoundV[2]);
  CHECK(e.theta < kBoundThetaIncrements);
  // With central gravity in the SINS the J2 acceleration (~1.5e-2 m/s²) is missing: over 500 s
  // that is ~½·1.5e-2·500² ≈ 2 km, so the check above is not blind to the gravity model.
  sins::GravityModel<double> central = p.gravity();
  central.kind = sins::GravityKind::central;
  const Errors wrong = run_increments(tr, central, 2);
  CHECK(wrong.R > 100.0);
}
