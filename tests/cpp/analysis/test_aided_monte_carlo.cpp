// Tests of sins/analysis/aided_monte_carlo.hpp beyond its statistics against the aided covariance
// (test_aided_covariance.cpp): the scheduled gain against the per-realization gain, the result's
// independence of the thread count, the refusal of bad input, and the rate form's consistency.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "aided_case.hpp"
#include "sins/analysis/aided_covariance.hpp"
#include "sins/analysis/aided_monte_carlo.hpp"

namespace aided_mc_test {

/// Case c with every error source and the filter's model of it scaled by a (σ's, densities,
/// random walks, the GNSS σ): the gains are unchanged (K = P·Hᵀ·(H·P·Hᵀ + R)⁻¹ is invariant
/// under P, R → a²·P, a²·R) and the linear part of every realization's error scales by a.
inline sins::AidedCovarianceConfig<> scaled(sins::AidedCovarianceConfig<> c, double a) {
  for (sins::ImuErrorParams<double>* p : {&c.truth_imu, &c.filter.imu})
    for (sins::SensorErrorParams<double>* q : {&p->gyro, &p->accel}) {
      q->bias_sigma *= a;
      q->white_noise_density *= a;
      q->rate_random_walk *= a;
    }
  c.truth_sigma_position_B *= a;
  c.truth_sigma_velocity_B *= a;
  c.truth_sigma_attitude_B *= a;
  c.filter.sigma_position_B *= a;
  c.filter.sigma_velocity_B *= a;
  c.filter.sigma_attitude_B *= a;
  c.gnss.sigma_r_white_ned *= a;
  c.gnss.sigma_v_white_ned *= a;
  return c;
}

/// max over realizations, outputs and the nine components of |e_scheduled − e_per-realization|/σ,
/// σ from the filter's P of the aided covariance; *phi_max the largest attitude error seen.
inline double gain_difference(const sins::AidedCovarianceConfig<>& c, std::size_t N, double* phi_max) {
  sins::AidedCovarianceResult<15> cov;
  REQUIRE(sins::aided_covariance(aided_cov_test::ascent_360(), c, &cov) == sins::Status::ok);
  const auto per = aided_cov_test::run_monte_carlo(c, N, sins::AidedGain::per_realization);
  const auto sch = aided_cov_test::run_monte_carlo(c, N, sins::AidedGain::scheduled);
  double worst = 0;
  *phi_max = 0;
  for (std::size_t r = 0; r < N; ++r)
    for (std::size_t j = 0; j < per.n_out; ++j)
      for (int i = 0; i < 9; ++i) {
        worst = std::max(worst, std::abs(sch.e(r, j, i) - per.e(r, j, i)) / std::sqrt(cov.P_filter[j](i, i)));
        if (i >= 6) *phi_max = std::max(*phi_max, std::abs(per.e(r, j, i)));
      }
  return worst;
}

}  // namespace aided_mc_test

// The scheduled gain (every realization takes the gains of the filter run along the truth)
// against the per-realization gain (every realization's filter computes its own), same seed,
// same draws. The gains differ through the linearisation point, the navigated state (Φ's
// coefficients through Ĉ and the gravity gradient at R̂): ΔK is linear in the realization's
// error and the innovation it multiplies is too, so the difference of the errors is second
// order. Asserted at the predicted ratio: with every source and the filter's model of it doubled
// (K unchanged, the errors doubled) the difference relative to σ doubles: 2 ± 0.01, the next
// order being O(|φ|) ≈ 1e-3 of it (measured 2.0007). At the case's own scale (16 realizations) the
// largest difference is 1.9 % of σ, in φ_z (the yaw, observable through the specific force
// only) at the end of the outage; docs/aided_navigation.md §7.2.
TEST_CASE("aided Monte Carlo: the scheduled gain differs from the per-realization gain at second order", "[aided]") {
  const auto c = aided_cov_test::config(1.0);
#ifdef SINS_TEST_SANITIZED
  const std::size_t N = 4;  // the sanitizers check the memory of the same path; the ratio holds for any subset
#else
  const std::size_t N = 16;
#endif
  double phi1 = 0, phi2 = 0;
  const double d1 = aided_mc_test::gain_difference(c, N, &phi1);
  const double d2 = aided_mc_test::gain_difference(aided_mc_test::scaled(c, 2.0), N, &phi2);
  CAPTURE(d1, d2, phi1, phi2, d2 / d1);
  CHECK(d1 > 0);  // different computations
  CHECK(d1 <= 0.02);
  CHECK(d2 / d1 == Approx(2.0).margin(0.01));
}

// Same seed → the same bits for 1, 2 and 3 threads, both gain modes (the engine's blocks and
// fixed-tree reduction, the realization's draws keyed by (seed, r)): moments of the errors, of the
// consistency statistics, and every curve. 7 realizations in blocks of 2 (a short last block).
TEST_CASE("aided Monte Carlo: bit-identical for any thread count", "[aided]") {
  const auto c = aided_cov_test::config(1.0);
  sins::MonteCarloConfig<double> mc;
  sins::AidingConfig<double> aiding;
  aided_cov_test::monte_carlo_config(c, 7, &mc, &aiding);
  mc.block_size = 2;
  sins::TruthTrajectory<double> T = aided_cov_test::ascent_360();
  T.resize(12001);  // 60 s
  const std::size_t n_out = sins::output_count(T.size(), mc.output_stride);
  for (auto gain : {sins::AidedGain::per_realization, sins::AidedGain::scheduled}) {
    aiding.gain = gain;
    std::vector<sins::MonteCarloOutput> outs;
    std::vector<std::vector<double>> curves;
    for (unsigned threads : {1u, 2u, 3u}) {
      mc.threads = threads;
      sins::MonteCarloOutput out;
      std::vector<double> cv(mc.runs * n_out * sins::error_components);
      REQUIRE(sins::run_aided_monte_carlo(T, mc, aiding, out, cv.data()) == sins::Status::ok);
      outs.push_back(out);
      curves.push_back(cv);
    }
    REQUIRE(outs[0].moments.count == 7);
    REQUIRE(outs[0].consistency.components == sins::aided_consistency_components);
    REQUIRE(outs[0].consistency.n_out == n_out);
    for (std::size_t k = 1; k < outs.size(); ++k) {
      CHECK(outs[k].moments.mean == outs[0].moments.mean);
      CHECK(outs[k].moments.m2 == outs[0].moments.m2);
      CHECK(outs[k].consistency.mean == outs[0].consistency.mean);
      CHECK(outs[k].consistency.m2 == outs[0].consistency.m2);
      CHECK(curves[k] == curves[0]);
    }
  }
}

// Bad input: the field named, the output untouched.
TEST_CASE("aided Monte Carlo: bad input is refused naming the field, nothing written", "[aided]") {
  const auto c = aided_cov_test::config(1.0);
  sins::MonteCarloConfig<double> mc;
  sins::AidingConfig<double> good;
  aided_cov_test::monte_carlo_config(c, 4, &mc, &good);
  sins::TruthTrajectory<double> T = aided_cov_test::ascent_360();
  T.resize(2001);
  auto expect = [&](const sins::AidingConfig<double>& a, const sins::MonteCarloConfig<double>& m, sins::Status status,
                    const char* field) {
    sins::MonteCarloOutput out;
    out.first_run = 12345;  // a marker: untouched on failure
    const char* what = "";
    CHECK(sins::run_aided_monte_carlo(T, m, a, out, nullptr, {}, &what) == status);
    CHECK(std::string(what) == field);
    CHECK(out.first_run == 12345);
    CHECK(out.moments.count == 0);
  };
  auto a = good;
  a.filter.sigma_position_B(1) = -1;
  expect(a, mc, sins::Status::bad_parameter, "sigma_position_B");
  a = good;
  a.filter.chi2_gate[2] = std::numeric_limits<double>::quiet_NaN();
  expect(a, mc, sins::Status::bad_parameter, "chi2_gate");
  a = good;
  a.gnss.rate_hz = 0;
  expect(a, mc, sins::Status::bad_parameter, "gnss.rate_hz");
  a = good;
  a.gain = sins::AidedGain(7);
  expect(a, mc, sins::Status::bad_parameter, "gain");
  a = good;
  a.gnss.first_fix_t = -5;  // before the truth
  expect(a, mc, sins::Status::bad_parameter, "gnss.first_fix_t (before the truth's first sample)");
  auto m = mc;
  m.runs = 1;
  expect(good, m, sins::Status::bad_parameter, "runs");
}

// The rate form (ω, f samples through ErrorStateFilter::step_rates, the gain schedule's run too):
// filter model = truth model is consistent, NEES/9 per output inside the χ²_{9N} band (N = 24,
// family-wise 1e-3 over the 7 outputs of the first 60 s: [0.67, 1.41]); both gains.
TEST_CASE("aided Monte Carlo: the rate form is consistent (NEES), both gains", "[aided]") {
  auto c = aided_cov_test::config(1.0);
  c.filter.mechanization.coning_samples = 1;
  sins::MonteCarloConfig<double> mc;
  sins::AidingConfig<double> aiding;
#ifdef SINS_TEST_SANITIZED
  const std::size_t runs = 8;  // the band follows N
#else
  const std::size_t runs = 24;
#endif
  aided_cov_test::monte_carlo_config(c, runs, &mc, &aiding);
  mc.form = sins::ImuForm::rates;
  sins::TruthTrajectory<double> T = aided_cov_test::ascent_360();
  T.resize(12001);  // 60 s
  const std::size_t n_out = sins::output_count(T.size(), mc.output_stride);
  const auto band = aided_cov_test::chi2_band(9.0 * double(runs), 1e-3, double(n_out));
  for (auto gain : {sins::AidedGain::per_realization, sins::AidedGain::scheduled}) {
    CAPTURE(int(gain));
    aiding.gain = gain;
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_aided_monte_carlo(T, mc, aiding, out) == sins::Status::ok);
    for (std::size_t j = 0; j < n_out; ++j) {
      const double v = out.consistency.mean[j * sins::aided_consistency_components + sins::nees_nav] / 9;
      CAPTURE(j, v);
      CHECK(v >= band.first);
      CHECK(v <= band.second);
    }
  }
}
