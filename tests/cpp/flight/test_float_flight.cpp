// The float flight build in the Earth-centred frame (docs/float_flight.md): Mechanization<float>
// (float IMU samples and per-sample arithmetic, double navigation state) against double along the
// launch-vehicle truth (|R_B| ≈ 6.4e6 m, 500 s), in the ideal mode and in a Monte Carlo with gyro
// white noise; and the all-float state (Mechanization<float, float>) failing the same bound.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "launch_vehicle_fixture.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/imu/sensor_presets.hpp"

using sins::Status;
using sins::Vec3;

namespace {

struct End {
  double R = 0, V = 0, theta = 0;  // |δR| [m], |δV| [m/s], |φ| [rad] against the truth at 500 s
  Vec3<double> dR{Vec3<double>::Zero()}, dV{Vec3<double>::Zero()};
};

// Ideal mode (exact increments or rates, rounded to S) through Mechanization<S, N>.
template <class S, class N>
End ideal(const sins::TruthTrajectory<double>& tr, const sins::GravityModel<double>& g, bool rates) {
  sins::MechanizationConfig<S, N> cfg;
  cfg.coning_samples = rates ? 1 : 2;
  cfg.gravity.kind = g.kind;
  cfg.gravity.spin_axis_B = g.spin_axis_B.cast<N>();
  sins::Mechanization<S, N> m(cfg);
  REQUIRE(m.initialize(tr.state(0).template cast<N>()) == Status::ok);
  bool ok = true;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    const Status s = rates ? m.step_rates(tr.omega_S[k].cast<S>(), tr.f_S[k].cast<S>(), tr.omega_S[k + 1].cast<S>(),
                                          tr.f_S[k + 1].cast<S>(), N(tr.dt))
                           : m.step_increment(tr.dtheta_S[k].cast<S>(), tr.dv_S[k].cast<S>(), N(tr.dt));
    ok = ok && s == Status::ok;
  }
  REQUIRE(ok);
  const sins::NavState<double> x = m.state().template cast<double>();
  const std::size_t n = tr.size() - 1;
  End e;
  e.dR = x.R_B - tr.R_B[n];
  e.dV = x.V_B - tr.V_B[n];
  e.R = e.dR.norm();
  e.V = e.dV.norm();
  e.theta = sins::attitude_error_B(tr.q_B_S[n], x.q_B_S).norm();
  return e;
}

// Bound on what rounding the IMU samples and the per-sample sums to float can do, taken
// systematic (every rounding of the same sign), u = 2^-24 the float unit round-off:
//   δθ ≤ u·(Σ|Δθ_k| + Σ|noise_k|)        (attitude: the float increments feed q)
//   δV ≤ u·Σ|Δv_k| + δθ·Σ|Δv_k|          (rounded Δv, and Δv rotated by the δθ-wrong attitude)
//   δR ≤ δV·T
// along the truth. It holds for any float rounding pattern, with two orders of magnitude in hand
// for the random one (measured below); an all-float state cannot meet it (float spacing of R_B
// near 6.4e6 m is 0.5 m, and a float q random-walks by ≈ ε_f·√(updates)).
struct FloatBound {
  double theta, V, R;
};
FloatBound float_bound(const sins::TruthTrajectory<double>& tr, double noise_per_sample = 0) {
  const double u = std::ldexp(1.0, -24);
  double sum_th = 0, sum_dv = 0;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    sum_th += tr.dtheta_S[k].norm() + noise_per_sample;
    sum_dv += tr.dv_S[k].norm();
  }
  const double th = u * sum_th, V = u * sum_dv + th * sum_dv;
  return {th, V, V * (tr.t.back() - tr.t.front())};
}

}  // namespace

TEST_CASE("float flight build, Earth-centred ideal mode: within the float-rounding bound of double, all-float is not", "[float][ideal_mode]") {
  const auto& d = sins_test::default_launch();
  REQUIRE(d.status == Status::ok);
  const auto g = d.params.gravity();
  const FloatBound b = float_bound(d.truth);
  for (bool rates : {false, true}) {
    const End ed = ideal<double, double>(d.truth, g, rates);
    const End ef = ideal<float, double>(d.truth, g, rates);  // Mechanization<float>
    const End ea = ideal<float, float>(d.truth, g, rates);   // MechanizationAllFloat
    const double dR = (ef.dR - ed.dR).norm(), dV = (ef.dV - ed.dV).norm();
    WARN((rates ? "rates" : "increments") << " at 500 s: double |dR| " << ed.R << " m |dV| " << ed.V << " m/s |phi| "
         << ed.theta << "; float build |dR| " << ef.R << " m |dV| " << ef.V << " m/s |phi| " << ef.theta
         << " (float - double: " << dR << " m, " << dV << " m/s); all-float |dR| " << ea.R << " m |dV| " << ea.V
         << " m/s |phi| " << ea.theta << "; bound " << b.R << " m, " << b.V << " m/s, " << b.theta << " rad");
    CHECK(dR <= b.R);
    CHECK(dV <= b.V);
    CHECK(std::abs(ef.theta - ed.theta) <= b.theta);
    CHECK(dR > 0);  // the float build really differs: the comparison is not vacuous
    // The float build's own ideal-mode errors (docs/float_flight.md's table) at about twice their
    // measured values: increments (N = 2) 3.773 mm, 8.29e-6 m/s, 2.38e-10 rad; rates 3.559 mm,
    // 1.550e-5 m/s, 1.637e-9 rad (the double row is test_ideal_mode.cpp's).
    CHECK(ef.R < (rates ? 7e-3 : 7.5e-3));
    CHECK(ef.V < (rates ? 3.1e-5 : 1.7e-5));
    CHECK(ef.theta < (rates ? 3.3e-9 : 5e-10));
    // The all-float state fails the same bound (measured 30.6 m increments, 182 m rates).
    CHECK((ea.dR - ed.dR).norm() > b.R);
  }
}

TEST_CASE("float flight build, Earth-centred Monte Carlo with gyro white noise: the same runs as double", "[float][monte_carlo]") {
  // 8 realizations of gyro.white_noise (Table 1) along the launch-vehicle truth, float and double
  // builds with the same seed: the float sensor model draws the same normals (rounded to float),
  // so each realization's float error must stay within the float-rounding bound of the double
  // one (noise per sample bounded by 6σ·T0·√3 in the attitude sum), and the 3-D RMS agrees with
  // it to that bound / RMS (the issue measured 34 m float against 14.4 m double for the all-float
  // state).
  const auto& d = sins_test::default_launch();
  REQUIRE(d.status == Status::ok);
  const auto g = d.params.gravity();
  const std::size_t stride = 20000;  // outputs every 100 s
  const std::size_t n_out = sins::output_count(d.truth.size(), stride);
  auto run = [&](auto tag) {
    using S = decltype(tag);
    sins::MonteCarloConfig<S> cfg;
    cfg.imu = sins::imu_oius1000mm_ce1940<S>(S(0.005));
    REQUIRE(cfg.terms.add("gyro.white_noise") == Status::ok);
    cfg.runs = 8;
    cfg.threads = 2;
    cfg.output_stride = stride;
    cfg.mechanization.gravity.kind = g.kind;
    cfg.mechanization.gravity.spin_axis_B = g.spin_axis_B;
    std::vector<double> curves(cfg.runs * n_out * sins::error_components);
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_monte_carlo(d.truth, cfg, out, curves.data()) == Status::ok);
    return curves;
  };
  const std::vector<double> cd = run(double{}), cf = run(float{});
  const double sigma_wn = sins::gyro_oius1000mm<double>(0.005).white_noise_density.maxCoeff() / std::sqrt(0.005);
  const FloatBound b = float_bound(d.truth, 6 * sigma_wn * 0.005 * std::sqrt(3.0));
  double ss_d = 0, ss_f = 0, max_dR = 0, max_dV = 0;
  for (std::size_t r = 0; r < 8; ++r) {
    const double* a = &cd[(r * n_out + n_out - 1) * sins::error_components];
    const double* f = &cf[(r * n_out + n_out - 1) * sins::error_components];
    const Vec3<double> Ra(a[0], a[1], a[2]), Rf(f[0], f[1], f[2]), Va(a[3], a[4], a[5]), Vf(f[3], f[4], f[5]);
    ss_d += Ra.squaredNorm();
    ss_f += Rf.squaredNorm();
    max_dR = std::max(max_dR, (Rf - Ra).norm());
    max_dV = std::max(max_dV, (Vf - Va).norm());
  }
  const double rms_d = std::sqrt(ss_d / 8), rms_f = std::sqrt(ss_f / 8);
  WARN("gyro.white_noise, 8 runs, 500 s: 3-D RMS |dR| double " << rms_d << " m, float " << rms_f
       << " m; largest per-run float - double " << max_dR << " m, " << max_dV << " m/s; bound " << b.R << " m, " << b.V
       << " m/s");
  CHECK(max_dR <= b.R);
  CHECK(max_dV <= b.V);
  CHECK(std::abs(rms_f - rms_d) <= b.R);
  CHECK(max_dR > 0);
}
