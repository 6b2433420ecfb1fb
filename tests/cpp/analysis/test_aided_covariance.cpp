// Tests of sins/analysis/aided_covariance.hpp against a Monte Carlo of the aided system
// (docs/aided_navigation.md §6–7), the library's (analysis/aided_monte_carlo.hpp): every realization
// corrupts the ascent's exact IMU with its own sensor errors (imu/sensor_model.hpp), draws its own
// GNSS fixes (analysis/gnss_simulation.hpp) and initial errors, and runs the filter
// (flight/error_state_filter.hpp) on them. The GNSS is
// 1 Hz position + velocity with a 60 s outage, 200–260 s, on the first 360 s of the ascent.
//  * Filter model = truth model: the Monte Carlo's error variances equal the filter's P inside
//    the family-wise χ² band, per axis and output time; NEES and NIS inside theirs.
//  * Filter told a quarter of the true accelerometer bias σ: the Monte Carlo agrees with the analysis'
//    true covariance Σ inside the same band, and rejects the filter's own P where Σ/P is large.
//  * The per-term budget (analysis/aided_budget.hpp) of that case: its terms add up to Σ, and a
//    Monte Carlo of a truth with the accelerometer bias alone matches that term's Σ.
//  * Truth terms the filter has no state for (an accelerometer scale factor, a Gauss–Markov GNSS
//    error, a lever arm left out), appended to the analysis' truth: Σ matches the Monte Carlo, the
//    filter's P does not, and the budget carries the term.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "aided_case.hpp"
#include "sins/analysis/aided_budget.hpp"
#include "sins/analysis/aided_covariance.hpp"



// Filter model = truth model. N = 48 realizations: the band of s²/σ² at family-wise 1e-3 over
// 37 × 9 tests is [0.32, 2.26] (χ²_48, Bonferroni): it catches a σ off by a factor 1.8 at any
// one (component, time); the NEES sums pool 9N = 432 degrees of freedom and catch a covariance off
// by 30 % at any output (band [0.74, 1.31] over 37 outputs); the NIS sums pool the fixes of each
// 10 s window, 6·10·N = 2880 dof, and catch an innovation covariance off by 11 % in any of the 31
// windows that have fixes (band [0.89, 1.11] for a full window, family-wise 1e-3).
TEST_CASE("aided Monte Carlo: filter model = truth model is consistent (variances, NEES, NIS)", "[aided]") {
  const auto c = aided_cov_test::config(1.0);
  sins::AidedCovarianceResult<15> cov;
  REQUIRE(sins::aided_covariance(aided_cov_test::ascent_360(), c, &cov) == sins::Status::ok);
  REQUIRE(cov.size() == 37);
  // Both gain modes (analysis/aided_monte_carlo.hpp): each realization's own filter, and the gains
  // of the filter run along the truth (NEES then against that run's P).
  const auto gain = GENERATE(sins::AidedGain::per_realization, sins::AidedGain::scheduled);
  CAPTURE(int(gain));
  const auto mc = aided_cov_test::run_monte_carlo(c, aided_cov_test::kRealizations, gain);
  aided_cov_test::check_variances(mc, cov.P_filter, 1e-3);
  // NEES over the nav states per output, each realization against its own filter's P:
  // N·mean(ε) = Σ_r e_rᵀ P_r⁻¹ e_r ~ χ²_{9N}.
  const double N = double(mc.runs);
  const auto nees_band = aided_cov_test::chi2_band(9 * N, 1e-3, double(cov.size()));
  int nees_out = 0;
  for (std::size_t j = 0; j < cov.size(); ++j) {
    const double v = mc.mean(j, sins::nees_nav) / 9;
    if (!(v >= nees_band.first && v <= nees_band.second)) {
      ++nees_out;
      UNSCOPED_INFO("NEES/9 at output " << j << " = " << v);
    }
  }
  CHECK(nees_out == 0);
  // NIS pooled over the fixes of each output window (10 s): Σ_r Σ_fixes NIS ~ χ²_{Σ dim}. Every
  // realization tests the same fixes (the gate is off), so the dimensions' mean is exact.
  double fixes = 0;
  int windows = 0;
  for (std::size_t j = 1; j < cov.size(); ++j) {
    fixes += mc.mean(j, sins::nis_dof) / 6;
    if (mc.mean(j, sins::nis_dof) > 0) ++windows;
  }
  REQUIRE(fixes == double(cov.fixes_applied));
  CHECK(windows == 31);  // 36 windows, five inside the outage 200–260 s
  int nis_out = 0;
  for (std::size_t j = 1; j < cov.size(); ++j) {
    const double dof = N * mc.mean(j, sins::nis_dof);
    if (dof == 0) continue;  // the outage's windows
    const auto band = aided_cov_test::chi2_band(dof, 1e-3, double(windows));
    const double v = mc.mean(j, sins::nis_sum) / mc.mean(j, sins::nis_dof);
    if (!(v >= band.first && v <= band.second)) {
      ++nis_out;
      UNSCOPED_INFO("NIS per dof in window " << j << " = " << v << " outside [" << band.first << ", " << band.second << "]");
    }
  }
  CHECK(nis_out == 0);
}

// The filter told a quarter of the true accelerometer bias σ (1.25e-3 instead of 5e-3 m/s²): the true
// covariance Σ of the analysis agrees with the Monte Carlo inside the same band, and where Σ/P
// exceeds twice the band's upper end (the filter under-estimates by more than the Monte Carlo can
// miss) the Monte Carlo rejects the filter's own P at the same points. Measured: Σ/P up to 7.4,
// 20 (component, output) points beyond 2 × 2.26, the Monte Carlo above the band at all 20.
TEST_CASE("aided covariance: a mismodelled filter's true covariance and its own under-estimate", "[aided]") {
  const auto c = aided_cov_test::config(0.25);
  sins::AidedCovarianceResult<15> cov;
  REQUIRE(sins::aided_covariance(aided_cov_test::ascent_360(), c, &cov) == sins::Status::ok);
  const auto mc = aided_cov_test::run_monte_carlo(c, aided_cov_test::kRealizations);
  aided_cov_test::check_variances(mc, cov.P_true, 1e-3);
  // Where the analysis predicts P to under-estimate beyond the band, the Monte Carlo shows it.
  const auto band = aided_cov_test::chi2_band(double(aided_cov_test::kRealizations), 1e-3, 9.0 * double(cov.size()));
  int predicted = 0, shown = 0;
  double worst = 1;
  for (std::size_t j = 0; j < cov.size(); ++j)
    for (int i = 0; i < 9; ++i) {
      const double under = cov.P_true[j](i, i) / cov.P_filter[j](i, i);
      worst = std::max(worst, under);
      if (under > 2 * band.second) {  // 2×: the Monte Carlo's own scatter cannot pull it inside
        ++predicted;
        double s = 0;
        for (std::size_t r = 0; r < mc.runs; ++r) s += mc.e(r, j, i) * mc.e(r, j, i);
        if (s / (double(aided_cov_test::kRealizations) * cov.P_filter[j](i, i)) > band.second) ++shown;
      }
    }
  CAPTURE(worst, predicted, shown);
#ifndef SINS_TEST_SANITIZED  // 8 realizations: a band too wide for the under-estimate to stand out
  CHECK(predicted >= 10);
  CHECK(shown == predicted);
#endif
}

// The per-term budget of the mismodelled case (filter told ¼ of the accelerometer bias σ).
//  * Its terms are the ten sources with a non-zero σ, in AidedTerm order: three initial errors,
//    gyro bias and white noise, accelerometer bias, white noise and random walk, GNSS position and
//    velocity noise.
//  * Each term equals aided_covariance of a truth reduced to that source by hand here (field by
//    field, not through the budget's table; the filter's R pinned to what the full truth's fixes
//    report), a run of its own: same arithmetic, so to 1e-12·√(Σ_ii Σ_ll). A term mapped to the
//    wrong sensor field, or a Σ(0) share given to the wrong term, breaks it.
//  * The terms add up to the whole truth's Σ: |Σ_k Σ_k − Σ| ≤ 1e-9·√(Σ_ii Σ_ll) per entry and
//    output (the error is linear in the sources and the gains do not depend on them; the round-off
//    of 36 000 interval steps is ≈ 1e-12). A source left out or counted twice breaks it.
//  * What docs/aided_navigation.md §6.1 reads off it: at 190 s (GNSS) the largest position term is
//    the GNSS position noise, at 260 s (end of the outage) the accelerometer bias, and there the
//    filter's own P is below the true Σ in position (2.84 m against 3.64 m RSS).
//  * A Monte Carlo of a truth that has the accelerometer bias alone (built here), with the same
//    filter and the same fixes' reported σ: its variances match that term's Σ inside the
//    family-wise band of the tests above (outputs 1…36; at t = 0 that source has no nav error).
TEST_CASE("aided budget: the terms add up to the true covariance, and one term matches its own Monte Carlo", "[aided]") {
  using sins::AidedTerm;
  const auto c = aided_cov_test::config(0.25);
  const auto& T = aided_cov_test::ascent_360();
  sins::AidedBudget<> b;
  REQUIRE(sins::aided_error_budget(T, c, &b) == sins::Status::ok);
  const std::vector<AidedTerm> expected = {AidedTerm::init_position, AidedTerm::init_velocity, AidedTerm::init_attitude,
                                           AidedTerm::gyro_bias,     AidedTerm::gyro_white,    AidedTerm::accel_bias,
                                           AidedTerm::accel_white,   AidedTerm::accel_random_walk,
                                           AidedTerm::gnss_position_white, AidedTerm::gnss_velocity_white};
  REQUIRE(b.terms == expected);
  REQUIRE(b.contribution.size() == expected.size());
  const std::size_t m = b.total.size();
  REQUIRE(m == 37);
  auto rel_diff = [](const aided_cov_test::Cov& X, const aided_cov_test::Cov& S) {
    double worst = 0;
    for (int i = 0; i < 15; ++i)
      for (int l = 0; l < 15; ++l) {
        const double scale = std::sqrt(S(i, i) * S(l, l));
        if (scale > 0) worst = std::max(worst, std::abs(X(i, l) - S(i, l)) / scale);
      }
    return worst;
  };
  // Each term against its own run on a hand-reduced truth.
  auto reduced = [&](AidedTerm term) {
    auto one = c;
    one.truth_sigma_position_B.setZero();
    one.truth_sigma_velocity_B.setZero();
    one.truth_sigma_attitude_B.setZero();
    one.truth_imu = sins::ImuErrorParams<double>{};
    one.gnss.report_model_sigma = false;  // the filter's R: what the full truth's fixes report
    one.gnss.reported_sigma_r_ned = c.gnss.sigma_r_white_ned;
    one.gnss.reported_sigma_v_ned = c.gnss.sigma_v_white_ned;
    one.gnss.sigma_r_white_ned.setZero();
    one.gnss.sigma_v_white_ned.setZero();
    switch (term) {
      case AidedTerm::init_position: one.truth_sigma_position_B = c.truth_sigma_position_B; break;
      case AidedTerm::init_velocity: one.truth_sigma_velocity_B = c.truth_sigma_velocity_B; break;
      case AidedTerm::init_attitude: one.truth_sigma_attitude_B = c.truth_sigma_attitude_B; break;
      case AidedTerm::gyro_bias: one.truth_imu.gyro.bias_sigma = c.truth_imu.gyro.bias_sigma; break;
      case AidedTerm::gyro_white: one.truth_imu.gyro.white_noise_density = c.truth_imu.gyro.white_noise_density; break;
      case AidedTerm::accel_bias: one.truth_imu.accel.bias_sigma = c.truth_imu.accel.bias_sigma; break;
      case AidedTerm::accel_white: one.truth_imu.accel.white_noise_density = c.truth_imu.accel.white_noise_density; break;
      case AidedTerm::accel_random_walk: one.truth_imu.accel.rate_random_walk = c.truth_imu.accel.rate_random_walk; break;
      case AidedTerm::gnss_position_white: one.gnss.sigma_r_white_ned = c.gnss.sigma_r_white_ned; break;
      case AidedTerm::gnss_velocity_white: one.gnss.sigma_v_white_ned = c.gnss.sigma_v_white_ned; break;
      default: FAIL("term not in this case");
    }
    return one;
  };
  double worst_term = 0;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    sins::AidedCovarianceResult<15> own;
    REQUIRE(sins::aided_covariance(T, reduced(expected[k]), &own) == sins::Status::ok);
    REQUIRE(own.size() == m);
    for (std::size_t j = 0; j < m; ++j) worst_term = std::max(worst_term, rel_diff(b.contribution[k][j], own.P_true[j]));
  }
  CAPTURE(worst_term);
  CHECK(worst_term <= 1e-12);
  // The terms add up to the whole truth's Σ.
  double worst = 0;
  for (std::size_t j = 0; j < m; ++j) {
    aided_cov_test::Cov sum = aided_cov_test::Cov::Zero();
    for (const auto& term : b.contribution) sum += term[j];
    worst = std::max(worst, rel_diff(sum, b.total.P_true[j]));
  }
  CAPTURE(worst);
  CHECK(worst <= 1e-9);
  // The dominant position term at 190 s and 260 s, and the filter's under-estimate at 260 s.
  auto largest_position_term = [&](std::size_t j) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < expected.size(); ++k)
      if (b.contribution[k][j].topLeftCorner<3, 3>().trace() > b.contribution[best][j].topLeftCorner<3, 3>().trace())
        best = k;
    return expected[best];
  };
  REQUIRE(b.total.t[19] == Approx(190.0));
  REQUIRE(b.total.t[26] == Approx(260.0));
  CHECK(largest_position_term(19) == AidedTerm::gnss_position_white);
  CHECK(largest_position_term(26) == AidedTerm::accel_bias);
  CHECK(b.total.P_filter[26].topLeftCorner<3, 3>().trace() < b.total.P_true[26].topLeftCorner<3, 3>().trace());

  // Monte Carlo of the accelerometer bias alone (the filter and what the fixes report unchanged).
  const auto one = reduced(AidedTerm::accel_bias);
  const std::size_t k = 5;  // accel_bias in `expected`
  REQUIRE(expected[k] == AidedTerm::accel_bias);
  const auto mc = aided_cov_test::run_monte_carlo(one, aided_cov_test::kRealizations);
  const double N = double(mc.runs);
  const auto band = aided_cov_test::chi2_band(N, 1e-3, 9.0 * double(m - 1));
  int outside = 0;
  for (std::size_t j = 1; j < m; ++j)
    for (int i = 0; i < 9; ++i) {
      double s = 0;
      for (std::size_t r = 0; r < mc.runs; ++r) s += mc.e(r, j, i) * mc.e(r, j, i);
      const double ratio = s / (N * b.contribution[k][j](i, i));
      if (!(ratio >= band.first && ratio <= band.second)) {
        ++outside;
        UNSCOPED_INFO("output " << j << " component " << i << ": ratio " << ratio);
      }
    }
  CHECK(outside == 0);
}

// Truth terms the 15-state filter has no state for, appended to the analysis' truth (header of
// aided_covariance.hpp, docs §6.2), each against a Monte Carlo of the same truth (the scheduled
// gain: the gains of the filter run along the truth, the system the analysis linearises; 48
// realizations, the band [0.32, 2.26] of the cases above): an unmodelled accelerometer scale
// factor (1000 ppm), a Gauss–Markov GNSS position error (2, 2, 4 m, τ = 100 s) the fixes report
// as white, and a 1.5 m lever arm the filter is not told of. Each also makes the filter's own P
// an under-estimate where the analysis says so (Σ/P beyond twice the band's top at ≥ 5 points):
// the band could not be met there by Σ = P, i.e. by an analysis without the appended states.
TEST_CASE("aided covariance: truth terms the filter lacks, appended as truth states, match the Monte Carlo", "[aided]") {
  auto c = aided_cov_test::config(1.0);
  const char* name = "";
  SECTION("unmodelled accelerometer scale factor") {
    name = "accel scale factor";
    c.truth_imu.accel.scale_factor_sigma = sins::Vec3<double>::Constant(1e-3);
  }
  SECTION("Gauss-Markov GNSS position error reported as white") {
    name = "GNSS Gauss-Markov";
    c.gnss.sigma_r_gm_ned = sins::Vec3<double>(2, 2, 4);
    c.gnss.tau_r_gm = sins::Vec3<double>::Constant(100);
  }
  SECTION("lever arm left out") {
    name = "lever arm";
    c.gnss.lever_arm_S = sins::Vec3<double>(0, 1.5, 0);
  }
  sins::AidedTerm term = sins::AidedTerm::accel_scale_factor;
  if (c.gnss.sigma_r_gm_ned.any()) term = sins::AidedTerm::gnss_position_gm;
  if (c.gnss.lever_arm_S.any()) term = sins::AidedTerm::lever_arm;
  CAPTURE(name);
  sins::AidedCovarianceResult<15> cov;
  const char* what = "";
  REQUIRE(sins::aided_covariance(aided_cov_test::ascent_360(), c, &cov, &what) == sins::Status::ok);
  // The budget has the appended source as a term of its own, and its terms still add up to Σ
  // (the sources are independent, the lever-arm error's cross moments with them zero).
  sins::AidedBudget<> b;
  REQUIRE(sins::aided_error_budget(aided_cov_test::ascent_360(), c, &b) == sins::Status::ok);
  CHECK(std::count(b.terms.begin(), b.terms.end(), term) == 1);
  double worst_sum = 0;
  for (std::size_t j = 0; j < cov.size(); ++j) {
    aided_cov_test::Cov sum = aided_cov_test::Cov::Zero();
    for (const auto& t : b.contribution) sum += t[j];
    for (int i = 0; i < 15; ++i)
      for (int l = 0; l < 15; ++l) {
        const double scale = std::sqrt(cov.P_true[j](i, i) * cov.P_true[j](l, l));
        if (scale > 0) worst_sum = std::max(worst_sum, std::abs(sum(i, l) - cov.P_true[j](i, l)) / scale);
      }
  }
  CAPTURE(worst_sum);
  CHECK(worst_sum <= 1e-9);
  const auto mc = aided_cov_test::run_monte_carlo(c, aided_cov_test::kRealizations, sins::AidedGain::scheduled);
  aided_cov_test::check_variances(mc, cov.P_true, 1e-3);
  const auto band = aided_cov_test::chi2_band(double(aided_cov_test::kRealizations), 1e-3, 9.0 * double(cov.size()));
  int under = 0;
  double worst = 1;
  for (std::size_t j = 0; j < cov.size(); ++j)
    for (int i = 0; i < 9; ++i) {
      const double r = cov.P_true[j](i, i) / cov.P_filter[j](i, i);
      worst = std::max(worst, r);
      if (r > 2 * band.second) ++under;
    }
  CAPTURE(worst, under);
#ifndef SINS_TEST_SANITIZED  // 8 realizations: a band too wide for the under-estimate to stand out
  CHECK(under >= 5);
#endif
}

// What the analysis does not model is refused naming the field, the result untouched.
TEST_CASE("aided covariance: unmodelled truth terms are refused by name, nothing written", "[aided]") {
  const auto good = aided_cov_test::config(1.0);
  auto expect = [&](const sins::AidedCovarianceConfig<>& c, const std::string& field) {
    sins::AidedCovarianceResult<15> out;
    out.fixes_applied = 7;  // a marker
    const char* what = "";
    CHECK(sins::aided_covariance(aided_cov_test::ascent_360(), c, &out, &what) == sins::Status::bad_parameter);
    CHECK(std::string(what).rfind(field, 0) == 0);
    CHECK(out.fixes_applied == 7);
    CHECK(out.P_true.empty());
  };
  auto c = good;
  c.truth_imu.accel.quantization = sins::Vec3<double>::Constant(1e-4);
  expect(c, "truth_imu.accel.quantization");
  c = good;
  c.truth_imu.gyro.misalignment_sigma = 1e-4;
  expect(c, "truth_imu.gyro.misalignment");
  c = good;
  c.truth_imu.accel.scale_factor = sins::Vec3<double>::Constant(1e-4);
  expect(c, "truth_imu.accel.scale_factor (fixed");
  c = good;
  c.gnss.sigma_r_gm_ned = sins::Vec3<double>::Constant(1);
  c.gnss.latency = 1.0;  // = 1/rate
  expect(c, "gnss.latency");
}
