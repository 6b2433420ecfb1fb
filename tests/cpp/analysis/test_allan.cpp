// tests/cpp/analysis/test_allan.cpp — allan.hpp: the estimator against a brute-force definition and exact
// closed forms, the χ²/EDF confidence intervals (tabulated quantiles and Monte Carlo coverage), and
// the round trip sensor model → Allan curve → IEEE coefficients at 200 Hz, plus sample-rate
// invariance between 100 Hz and 1 kHz.
//
// Theory used in the round trips is the *exact* Allan variance of the discrete sequences the model
// produces (derived at each helper), so no continuous-limit bias enters the tolerances. Those
// tolerances are the estimate's own χ² confidence interval at 99.9 % (two-sided 1e-3), with the
// EDF of NIST SP 1065 Table 5 for the term's noise type (the smallest of the candidate types
// where the process is not a pure power law — a wider, conservative interval).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "sins/analysis/allan.hpp"
#include "sins/imu/random.hpp"
#include "sins/imu/sensor_model.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/imu/units.hpp"

using sins::AllanInput;
using sins::AllanNoise;
using sins::AllanResult;
using sins::SensorErrorModel;
using sins::SensorErrorParams;
using sins::SensorId;
using sins::Status;

namespace {
constexpr double kConf = 0.999;

// Exact AVAR of m-averages of a white sequence of per-sample variance s2: s2/m.
double avar_white_exact(double s2, std::size_t m) { return s2 / static_cast<double>(m); }
// Exact AVAR of m-averages of a random walk with step variance s2: s2·(2m² + 1)/(6m)
// (the cluster difference weights the steps by 1, 2, …, m, …, 1, Σ = m(2m²+1)/3, over m²).
double avar_rw_exact(double s2, std::size_t m) {
  const double dm = static_cast<double>(m);
  return s2 * (2 * dm * dm + 1) / (6 * dm);
}
// Exact AVAR of m-averages of a stationary AR(1) of variance s2 and coefficient φ:
// Var(ȳ) − Cov(ȳ1, ȳ2), with Var(ȳ) = s2/m²·[m + 2Σ_{d=1}^{m−1}(m−d)φ^d] and
// Cov = s2/m²·Σ_{d=1}^{2m−1} min(d, 2m−d)·φ^d.
double avar_ar1_exact(double s2, double phi, std::size_t m) {
  const double dm = static_cast<double>(m);
  double v = dm, c = 0, p = 1;
  for (std::size_t d = 1; d < 2 * m; ++d) {
    p *= phi;
    if (d < m) v += 2 * static_cast<double>(m - d) * p;
    c += static_cast<double>(std::min(d, 2 * m - d)) * p;
  }
  return s2 / (dm * dm) * (v - c);
}

// σ of one sample of the model's error, rate form, zero truth.
template <class F>
std::vector<double> record(const SensorErrorParams<double>& p, double dt, std::size_t n, std::uint64_t seed, F&& truth) {
  SensorErrorModel<double> m;
  REQUIRE(m.configure(p, dt) == Status::ok);
  m.start_run(seed, 0, SensorId::gyro);
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = m.corrupt_rate(sins::Vec3<double>(truth(k), 0, 0))[0] - truth(k);
  return x;
}
std::vector<double> record(const SensorErrorParams<double>& p, double dt, std::size_t n, std::uint64_t seed) {
  return record(p, dt, n, seed, [](std::size_t) { return 0.0; });
}

AllanResult<double> adev(const std::vector<double>& x, double dt, const std::vector<std::size_t>& m, AllanNoise noise,
                         AllanInput in = AllanInput::rate) {
  AllanResult<double> r;
  REQUIRE(sins::allan_deviation<double>(x.data(), x.size(), 1, dt, m, r, in, noise, kConf) == Status::ok);
  return r;
}

// Half-width of the 99.9 % band of ln σ from an EDF: ln σ has sd ≈ 1/√(2·edf).
double lnsd(double edf) { return 1.0 / std::sqrt(2.0 * edf); }
double min_edf(std::size_t n, std::size_t m) {
  return std::min({sins::allan_edf(n + 1, m, AllanNoise::white_fm), sins::allan_edf(n + 1, m, AllanNoise::flicker_fm),
                   sins::allan_edf(n + 1, m, AllanNoise::random_walk_fm)});
}
std::size_t index_of(const AllanResult<double>& r, std::size_t m) {
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r.m[i] == m) return i;
  FAIL("cluster " << m << " not in the result");
  return 0;
}
}  // namespace

TEST_CASE("Overlapping Allan variance equals the brute-force cluster-average definition", "[allan]") {
  sins::NormalStream s({1, 0, SensorId::gyro, sins::ErrorTerm::white_noise});
  const std::size_t n = 1001;
  std::vector<double> y(n);
  for (std::size_t k = 0; k < n; ++k) y[k] = 3.0 + s.next<double>() + 1e-3 * static_cast<double>(k);  // offset + drift
  const double dt = 0.01;
  std::vector<std::size_t> ms = {1, 2, 3, 7, 50, 333, 500};
  AllanResult<double> r = adev(y, dt, ms, AllanNoise::white_fm);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const std::size_t m = ms[i];
    // σ²(τ) = 1/(2(n−2m+1)) Σ_j (ȳ_{j+m} − ȳ_j)², ȳ_j = mean of y[j … j+m−1] (IEEE 952 C.1).
    double sum = 0;
    for (std::size_t j = 0; j + 2 * m <= n; ++j) {
      double a = 0, b = 0;
      for (std::size_t l = 0; l < m; ++l) {
        a += y[j + l];
        b += y[j + m + l];
      }
      sum += (b / m - a / m) * (b / m - a / m);
    }
    const double ref = sum / (2.0 * static_cast<double>(n - 2 * m + 1));
    CHECK(r.n_terms[i] == n - 2 * m + 1);
    CHECK(r.tau[i] == Approx(m * dt).epsilon(1e-15));
    // Rounding: both sum O(n) terms of similar size; agreement to 1e-11 relative.
    CHECK(std::abs(r.avar[i] - ref) < 1e-11 * ref);
  }
  // Increments Δ = y·dt give the same curve.
  std::vector<double> inc(n);
  for (std::size_t k = 0; k < n; ++k) inc[k] = y[k] * dt;
  AllanResult<double> ri = adev(inc, dt, ms, AllanNoise::white_fm, AllanInput::increment);
  for (std::size_t i = 0; i < ms.size(); ++i) CHECK(std::abs(ri.avar[i] - r.avar[i]) < 1e-12 * r.avar[i]);
}

TEMPLATE_TEST_CASE("A rate ramp has sigma^2 = R^2 tau^2 / 2 exactly (slope +1), a constant has zero", "[allan]", float,
                   double) {
  using S = TestType;
  const std::size_t n = 20000;
  const S dt = S(0.005), R = S(2e-3);
  std::vector<S> y(n), c(n, S(7.25));
  for (std::size_t k = 0; k < n; ++k) y[k] = S(0.3) + R * dt * static_cast<S>(k);
  AllanResult<S> r, rc;
  REQUIRE(sins::allan_deviation<S>(y, dt, r) == Status::ok);
  REQUIRE(sins::allan_deviation<S>(c, dt, rc) == Status::ok);
  for (std::size_t i = 0; i < r.size(); ++i) {
    // Adjacent m-averages of a ramp differ by exactly R·τ: σ² = (Rτ)²/2 = allan_variance_rate_ramp.
    const double ref = static_cast<double>(sins::allan_variance_rate_ramp<S>(R, r.tau[i]));
    // float input: each y_k carries a rounding of 2^-24·0.4 ≈ 2.4e-8, white, adding
    // ≈ (2.4e-8)²/(3m) to σ², and the cumulative sum is in double: relative 1e-3 covers it.
    CHECK(std::abs(static_cast<double>(r.avar[i]) - ref) < (sizeof(S) == 4 ? 1e-3 : 1e-9) * ref);
    CHECK(rc.avar[i] == S(0));
  }
  const sins::IeeeCoefficients<S> q = sins::read_ieee_coefficients<S>(r.tau.data(), r.adev.data(), r.size());
  CHECK(std::abs(static_cast<double>(q.R / R) - 1) < (sizeof(S) == 4 ? 1e-3 : 1e-6));
}

TEST_CASE("EDF confidence intervals have their nominal coverage (white and random-walk FM)", "[allan]") {
  // 400 independent records; the 68.3 % interval must contain the true σ in a fraction whose
  // binomial sd is √(0.683·0.317/400) = 2.3 %; band 3.29σ = ±7.7 %. (An EDF off by 2× moves the
  // coverage to ≈ 52 % or ≈ 84 %.)
  const std::size_t R = 400, n = 2000;
  const double dt = 0.01;
  for (AllanNoise noise : {AllanNoise::white_fm, AllanNoise::random_walk_fm}) {
    const std::vector<std::size_t> ms = {4, 40};
    std::size_t hit[2] = {0, 0};
    for (std::size_t r = 0; r < R; ++r) {
      sins::NormalStream s({33, r, SensorId::gyro, sins::ErrorTerm::white_noise});
      std::vector<double> y(n);
      double acc = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const double w = s.next<double>();
        acc += w;
        y[k] = noise == AllanNoise::white_fm ? w : acc;
      }
      AllanResult<double> a;
      REQUIRE(sins::allan_deviation<double>(y.data(), n, 1, dt, ms, a, AllanInput::rate, noise) == Status::ok);
      for (int i = 0; i < 2; ++i) {
        const double truth = std::sqrt(noise == AllanNoise::white_fm ? avar_white_exact(1, ms[i]) : avar_rw_exact(1, ms[i]));
        hit[i] += a.ci_low[i] <= truth && truth <= a.ci_high[i];
      }
    }
    for (int i = 0; i < 2; ++i) {
      INFO("noise " << static_cast<int>(noise) << " m = " << ms[i] << " coverage " << hit[i] / double(R));
      CHECK(std::abs(hit[i] / double(R) - 0.6827) < 0.077);
    }
  }
}

TEST_CASE("Gauss-Markov closed form: peak 0.6174 sigma_b at 1.8926 Tc, limits K and N", "[allan]") {
  double best = 0, at = 0;
  for (double x = 0.5; x < 5; x += 1e-5) {
    const double v = sins::allan_variance_gauss_markov<double>(1.0, 1.0, x);
    if (v > best) {
      best = v;
      at = x;
    }
  }
  CHECK(std::sqrt(best) == Approx(sins::gauss_markov_peak_factor<double>()).epsilon(1e-9));
  CHECK(at == Approx(sins::gauss_markov_peak_tau_ratio<double>()).epsilon(1e-4));
  // τ ≪ T_c: rate random walk with K² = 2σ²/T_c (σ² → K²τ/3); τ ≫ T_c: white with N² = 2σ²T_c.
  CHECK(sins::allan_variance_gauss_markov<double>(1, 10, 1e-4) == Approx(2.0 / 10 * 1e-4 / 3).epsilon(1e-4));
  CHECK(sins::allan_variance_gauss_markov<double>(1, 10, 1e6) == Approx(2.0 * 10 / 1e6).epsilon(1e-4));
  // The continuous form against the exact discrete AR(1) at T0 = T_c/200: they differ by
  // O(T0/T_c) = 0.5 % (point samples vs continuous averages), checked at 1 %.
  const double T0 = 0.005, phi = std::exp(-T0 / 1.0);
  for (std::size_t m : {100u, 378u, 2000u})
    CHECK(avar_ar1_exact(1, phi, m) ==
          Approx(sins::allan_variance_gauss_markov<double>(1, 1, m * T0)).epsilon(0.01));
}

TEST_CASE("Round trip at 200 Hz: N, K, B, Q recovered within the estimate's confidence interval", "[allan]") {
  const double T0 = 0.005;
  const std::size_t n = 400000;  // 2000 s
  const std::vector<std::size_t> ms = sins::allan_log_clusters(n, 20);
  auto slope = [](const AllanResult<double>& r, std::size_t i, std::size_t j) {
    return std::log(r.adev[j] / r.adev[i]) / std::log(r.tau[j] / r.tau[i]);
  };
  // Tolerance on a measured log-log slope between points i and j: the two ln σ are nearly
  // independent when τ_j ≫ τ_i; 3.29·√(sd_i² + sd_j²)/ln(τ_j/τ_i).
  auto slope_tol = [&](const AllanResult<double>& r, std::size_t i, std::size_t j, bool conservative) {
    const double ei = conservative ? min_edf(n, r.m[i]) : r.edf[i], ej = conservative ? min_edf(n, r.m[j]) : r.edf[j];
    return 3.29 * std::sqrt(lnsd(ei) * lnsd(ei) + lnsd(ej) * lnsd(ej)) / std::log(r.tau[j] / r.tau[i]);
  };

  SECTION("white noise N: sigma(1 s) = N, slope -1/2") {
    const double N = sins::deg_per_sqrt_hour(0.1);
    SensorErrorParams<double> p;
    p.white_noise_density.setConstant(N);
    const AllanResult<double> r = adev(record(p, T0, n, 1), T0, ms, AllanNoise::white_fm);
    const std::size_t i1 = index_of(r, 200);  // τ = 1 s
    const double exact = std::sqrt(avar_white_exact(N * N / T0, 200));
    CHECK(r.ci_low[i1] <= exact);
    CHECK(exact <= r.ci_high[i1]);
    const sins::IeeeCoefficients<double> c = sins::read_ieee_coefficients(r);
    // The read-back fits many τ, so its error is below that of the single τ = 1 s point: the
    // input must lie in the read value's interval scaled like that point's CI.
    CHECK(c.N * r.ci_low[i1] / r.adev[i1] <= N);
    CHECK(N <= c.N * r.ci_high[i1] / r.adev[i1]);
    const std::size_t a = index_of(r, 10), b = index_of(r, 10000);  // 0.05 s … 50 s
    CHECK(std::abs(slope(r, a, b) + 0.5) < slope_tol(r, a, b, false));
  }
  SECTION("rate random walk K: sigma(3 s) = K, slope +1/2") {
    const double K = sins::deg_per_hour_per_sqrt_hour(2.0);
    SensorErrorParams<double> p;
    p.rate_random_walk.setConstant(K);
    const AllanResult<double> r = adev(record(p, T0, n, 2), T0, ms, AllanNoise::random_walk_fm);
    const std::size_t i3 = index_of(r, 631);  // nearest log-grid point to τ = 3 s is 3.155 s
    const double exact = std::sqrt(avar_rw_exact(K * K * T0, 631));
    CHECK(r.ci_low[i3] <= exact);
    CHECK(exact <= r.ci_high[i3]);
    // K = σ(τ)·√(3/τ) on the +½ line; the read-back evaluates its fitted line at 3 s.
    const sins::IeeeCoefficients<double> c = sins::read_ieee_coefficients(r);
    CHECK(c.K * r.ci_low[i3] / r.adev[i3] <= K);
    CHECK(K <= c.K * r.ci_high[i3] / r.adev[i3]);
    const std::size_t a = index_of(r, 10), b = index_of(r, 10000);
    const double exact_slope = 0.5 * std::log(avar_rw_exact(1, 10000) / avar_rw_exact(1, 10)) / std::log(1000.0);
    CHECK(std::abs(slope(r, a, b) - exact_slope) < slope_tol(r, a, b, false));
  }
  SECTION("bias instability B (Gauss-Markov): peak / 0.664 = B, slopes +1/2 -> 0 -> -1/2") {
    const double B = sins::deg_per_hour(1.0), Tc = 1.0;
    SensorErrorParams<double> p;
    p.bias_instability_sigma.setConstant(sins::gauss_markov_sigma_from_bias_instability(B));
    p.bias_instability_time = Tc;
    const double sb = p.bias_instability_sigma[0], phi = std::exp(-T0 / Tc);
    const AllanResult<double> r = adev(record(p, T0, n, 3), T0, ms, AllanNoise::flicker_fm);
    // Every point against the exact discrete AR(1) curve, with the conservative EDF.
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (r.m[i] > 20000) break;
      const double e = std::sqrt(avar_ar1_exact(sb * sb, phi, r.m[i]));
      CHECK(std::abs(std::log(r.adev[i] / e)) < 3.29 * lnsd(min_edf(n, r.m[i])));
    }
    const sins::IeeeCoefficients<double> c = sins::read_ieee_coefficients(r);
    // (the grid point nearest the peak τ* = 1.89 s is m = 398, 1.99 s)
    // B from the flat extremum: within the CI of the point at the peak, widened by the exact
    // discrete-vs-continuous offset of the peak level (|ln| of their ratio, ≈ 0.3 %).
    double peak_exact = 0, m_peak = 0;
    for (std::size_t m = 300; m < 500; ++m) {
      const double v = std::sqrt(avar_ar1_exact(sb * sb, phi, m));
      if (v > peak_exact) {
        peak_exact = v;
        m_peak = double(m);
      }
    }
    const double offset = std::abs(std::log(peak_exact / (sins::gauss_markov_peak_factor<double>() * sb)));
    INFO("B read " << c.B << " input " << B << " at tau " << c.tau_B << ", discretisation offset " << offset);
    CHECK(std::abs(std::log(c.B / B)) < 3.29 * lnsd(min_edf(n, 398)) + offset);
    // τ_B is the zero of the smoothed log-log slope. Near the peak ln σ ≈ ln σ* − κ·(u − u*)²,
    // u = ln τ, so a slope error δs moves the zero by δs/(2κ); κ = −½·d²ln σ/du² from the closed
    // form by central differences (≈ 0.16: a flat top). The smoother's slope is a weighted fit
    // over ±¼ decade, no noisier than the two-point slope across that window (independent ends,
    // conservative EDF): sd ≤ √(sd_a² + sd_b²)/(½·ln 10). For one 2000 s record that is
    // sd(ln τ_B) ≈ 0.09, i.e. ±34 % at 99.9 % — a single record cannot place τ_B to 25 %. So
    // eight independent records are read, and the mean of ln(τ_B/τ_ref) must be within
    // 3.29·sd/√8 (≈ ±11 %); τ_ref is the same read-off on the exact discrete curve (it removes
    // the smoother's own, deterministic, offset from the true peak).
    auto ln_sigma = [&](double u) { return 0.5 * std::log(sins::allan_variance_gauss_markov<double>(sb, Tc, std::exp(u))); };
    const double u0 = std::log(sins::gauss_markov_peak_tau_ratio<double>() * Tc), du = 0.01;
    const double kappa = -(ln_sigma(u0 + du) - 2 * ln_sigma(u0) + ln_sigma(u0 - du)) / (2 * du * du);
    const auto ma = static_cast<std::size_t>(m_peak / std::pow(10.0, 0.25));
    const auto mb = static_cast<std::size_t>(m_peak * std::pow(10.0, 0.25));
    const double sd_slope = std::sqrt(std::pow(lnsd(min_edf(n, ma)), 2) + std::pow(lnsd(min_edf(n, mb)), 2)) / (0.5 * std::log(10.0));
    const double sd_one = sd_slope / (2 * kappa);
    std::vector<double> exact_adev(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) exact_adev[i] = std::sqrt(avar_ar1_exact(sb * sb, phi, r.m[i]));
    const auto c_ref = sins::read_ieee_coefficients<double>(r.tau.data(), exact_adev.data(), r.size(), r.edf.data(), 30.0);
    REQUIRE(std::isfinite(c_ref.tau_B));
    double mean_ln = 0;
    constexpr int n_records = 8;
    for (int rec = 0; rec < n_records; ++rec) {
      const auto cr = sins::read_ieee_coefficients(adev(record(p, T0, n, 100 + rec), T0, ms, AllanNoise::flicker_fm));
      mean_ln += std::log(cr.tau_B / c_ref.tau_B) / n_records;
    }
    const double tol_mean = 3.29 * sd_one / std::sqrt(double(n_records));
    INFO("tau_B ref (exact curve) " << c_ref.tau_B << " s, exact discrete peak " << m_peak * T0 << " s, kappa " << kappa
                                    << ", sd(ln tau_B) one record " << sd_one << ", mean ln ratio over " << n_records
                                    << " records " << mean_ln << ", tolerance " << tol_mean);
    CHECK(std::abs(std::log(c_ref.tau_B / (m_peak * T0))) < 0.02);  // the smoother's offset on exact data
    CHECK(std::abs(mean_ln) < tol_mean);
    // Slopes: + below T_c, − above, and the measured ones equal the exact curve's within CI.
    for (auto ab : {std::pair<std::size_t, std::size_t>{10, 100}, {100, 398}, {398, 1995}, {1995, 19953}}) {
      const std::size_t a = index_of(r, ab.first), b = index_of(r, ab.second);
      const double ex = 0.5 * std::log(avar_ar1_exact(1, phi, ab.second) / avar_ar1_exact(1, phi, ab.first)) /
                        std::log(double(ab.second) / ab.first);
      INFO("slope " << r.tau[a] << " .. " << r.tau[b] << " s: " << slope(r, a, b) << " exact " << ex);
      CHECK(std::abs(slope(r, a, b) - ex) < slope_tol(r, a, b, true));
    }
    // The flat top: the local slope changes sign at the peak (0 crossed between 1 and 4 s).
    CHECK(slope(r, index_of(r, 100), index_of(r, 200)) > 0);
    CHECK(slope(r, index_of(r, 794), index_of(r, 1585)) < 0);
  }
  SECTION("quantisation Q: sigma(sqrt3 s) = Q = q/sqrt12, slope -1") {
    const double q = 1e-6;
    SensorErrorParams<double> p;
    p.quantization.setConstant(q);
    // Increments uniform over 50 steps make the carried residual exactly uniform and iid.
    auto truth = [&](std::size_t k) {
      const std::uint64_t w = sins::NormalStream::main_word({4, 4, SensorId::gyro, sins::ErrorTerm::bias}, k);
      return 50.0 * q / T0 * static_cast<double>(w >> 11) * 0x1p-53;
    };
    const AllanResult<double> r = adev(record(p, T0, n, 4, truth), T0, ms, AllanNoise::white_pm);
    // Exact: the phase error is −r_k (residual), σ² = 6·(q²/12)/(2τ²) = 3Q²/τ², Q = q/√12.
    const double Q = sins::ieee_quantization_coefficient(q);
    const std::size_t is = index_of(r, 355);  // 1.775 s, nearest grid point to √3 s
    const double exact = std::sqrt(sins::allan_variance_quantization(Q, r.tau[is]));
    CHECK(r.ci_low[is] <= exact);
    CHECK(exact <= r.ci_high[is]);
    const sins::IeeeCoefficients<double> c = sins::read_ieee_coefficients(r);
    CHECK(c.Q * r.ci_low[is] / r.adev[is] <= Q);
    CHECK(Q <= c.Q * r.ci_high[is] / r.adev[is]);
    const std::size_t a = index_of(r, 10), b = index_of(r, 10000);
    CHECK(std::abs(slope(r, a, b) + 1.0) < slope_tol(r, a, b, false));
  }
}

TEST_CASE("Sample-rate invariance: the same IEEE sensor at 100 Hz and 1 kHz gives the same curve", "[allan]") {
  // White N = 1e-4 unit·√s (dominates τ ≤ 1 s), Gauss–Markov σ_b = 8e-5 unit with T_c = 2 s
  // (peak 4.9e-5 at 3.8 s), rate random walk K = 2e-5 unit/√s (dominates τ ≥ 30 s); 2000 s long.
  // Each τ range is dominated by a different term, so a wrong T0 scaling of any of them shows.
  SensorErrorParams<double> p;
  p.white_noise_density.setConstant(1e-4);
  p.rate_random_walk.setConstant(2e-5);
  p.bias_instability_sigma.setConstant(8e-5);
  p.bias_instability_time = 2.0;
  const double T = 2000.0;
  const double taus[] = {0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0};
  AllanResult<double> r[2];
  const double dts[2] = {0.01, 0.001};
  std::size_t ns[2];
  for (int j = 0; j < 2; ++j) {
    ns[j] = static_cast<std::size_t>(std::llround(T / dts[j]));
    const std::vector<std::size_t> ms = sins::allan_clusters_for_taus(taus, 7, dts[j], ns[j]);
    r[j] = adev(record(p, dts[j], ns[j], 100 + j), dts[j], ms, AllanNoise::white_fm);
  }
  REQUIRE(r[0].size() == 7);
  REQUIRE(r[1].size() == 7);
  for (int i = 0; i < 7; ++i) {
    // Exact discrete theory at each rate (white + walk + AR(1) add as independent terms).
    double ex[2];
    for (int j = 0; j < 2; ++j) {
      const double dt = dts[j], N = p.white_noise_density[0], K = p.rate_random_walk[0];
      const double sb = p.bias_instability_sigma[0];
      ex[j] = avar_white_exact(N * N / dt, r[j].m[i]) + avar_rw_exact(K * K * dt, r[j].m[i]) +
              avar_ar1_exact(sb * sb, std::exp(-dt / 2.0), r[j].m[i]);
    }
    const double sd = std::sqrt(lnsd(min_edf(ns[0], r[0].m[i])) * lnsd(min_edf(ns[0], r[0].m[i])) +
                                lnsd(min_edf(ns[1], r[1].m[i])) * lnsd(min_edf(ns[1], r[1].m[i])));
    const double d_meas = std::log(r[0].adev[i] / r[1].adev[i]);
    const double d_theory = 0.5 * std::log(ex[0] / ex[1]);  // discretisation offset, < 0.3 %
    INFO("tau " << taus[i] << ": 100 Hz " << r[0].adev[i] << ", 1 kHz " << r[1].adev[i] << ", ln ratio " << d_meas);
    CHECK(r[0].tau[i] == Approx(taus[i]));
    CHECK(r[1].tau[i] == Approx(taus[i]));
    CHECK(std::abs(d_meas - d_theory) < 3.29 * sd);
    // And each against its own exact theory.
    for (int j = 0; j < 2; ++j)
      CHECK(std::abs(std::log(r[j].adev[i]) - 0.5 * std::log(ex[j])) < 3.29 * lnsd(min_edf(ns[j], r[j].m[i])));
  }
}

TEST_CASE("read_ieee_coefficients recovers exact synthetic curves", "[allan]") {
  // Q, N, K, R well separated over τ = 1e-3 … 1e5 s, plus a flicker floor.
  const double Q = 2e-6, N = 3e-5, Bf = 1e-6, K = 4e-8, R = 1e-11;
  std::vector<double> tau, ad;
  for (double lt = -3; lt <= 5; lt += 0.05) {
    const double t = std::pow(10.0, lt);
    tau.push_back(t);
    ad.push_back(std::sqrt(sins::allan_variance_quantization(Q, t) + sins::allan_variance_white(N, t) +
                           sins::allan_variance_flicker(Bf, t) + sins::allan_variance_rate_random_walk(K, t) +
                           sins::allan_variance_rate_ramp(R, t)));
  }
  const auto c = sins::read_ieee_coefficients(tau.data(), ad.data(), tau.size());
  // The power-law model is exact here, so the least squares reproduce it to round-off
  // (normal equations of a 5-column system with column scaling: ~1e-8 relative).
  CHECK(c.Q == Approx(Q).epsilon(1e-6));
  CHECK(c.N == Approx(N).epsilon(1e-6));
  CHECK(c.K == Approx(K).epsilon(1e-6));
  CHECK(c.R == Approx(R).epsilon(1e-6));
  CHECK(std::sqrt(c.avar_coefficients[2]) / sins::flicker_floor_factor<double>() == Approx(Bf).epsilon(1e-6));
  // White only: the other terms read as zero, B has no extremum.
  std::vector<double> aw;
  for (double t : tau) aw.push_back(std::sqrt(sins::allan_variance_white(N, t)));
  const auto w = sins::read_ieee_coefficients(tau.data(), aw.data(), tau.size());
  CHECK(w.N == Approx(N).epsilon(1e-9));
  CHECK(w.Q == 0.0);
  CHECK(w.K == 0.0);
  CHECK(std::isnan(w.B));
  // A lone Gauss–Markov built from B: the flat extremum reads B back (parabola vertex on a
  // 20-per-decade grid: error ≪ 1e-3).
  const double B = 5e-6, sb = sins::gauss_markov_sigma_from_bias_instability(B);
  std::vector<double> ag;
  for (double t : tau) ag.push_back(std::sqrt(sins::allan_variance_gauss_markov(sb, 7.0, t)));
  const auto g = sins::read_ieee_coefficients(tau.data(), ag.data(), tau.size());
  CHECK(g.B == Approx(B).epsilon(1e-3));
  CHECK(g.tau_B == Approx(1.8926 * 7.0).epsilon(0.02));
}

TEST_CASE("allan_deviation validates its input and leaves the result unchanged", "[allan]") {
  std::vector<double> y(100, 1.0);
  AllanResult<double> r;
  r.tau = {42.0};
  const std::vector<std::size_t> ok = {1, 2};
  CHECK(sins::allan_deviation<double>(y.data(), 2, 1, 0.01, {1}, r) == Status::bad_parameter);       // n < 3
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, 0.0, ok, r) == Status::bad_parameter);       // dt ≤ 0
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, -1.0, ok, r) == Status::bad_parameter);
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, 0.01, {50}, r) == Status::bad_parameter);    // m > (n−1)/2
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, 0.01, {0}, r) == Status::bad_parameter);
  CHECK(sins::allan_deviation<double>(y.data(), 100, 0, 0.01, ok, r) == Status::bad_parameter);      // stride 0
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, 0.01, ok, r, AllanInput::rate, AllanNoise::white_fm, 1.0) ==
        Status::bad_parameter);
  y[17] = std::nan("");
  CHECK(sins::allan_deviation<double>(y.data(), 100, 1, 0.01, ok, r) == Status::non_finite_input);
  CHECK(r.tau == std::vector<double>{42.0});
  // Strided access reads every stride-th value (here the x column of an (n, 3) array).
  std::vector<double> xyz(300);
  for (std::size_t k = 0; k < 100; ++k) {
    xyz[3 * k] = static_cast<double>(k % 7);
    xyz[3 * k + 1] = 1e9;
    xyz[3 * k + 2] = -1e9;
  }
  std::vector<double> x(100);
  for (std::size_t k = 0; k < 100; ++k) x[k] = xyz[3 * k];
  AllanResult<double> a, b;
  REQUIRE(sins::allan_deviation<double>(xyz.data(), 100, 3, 0.01, ok, a) == Status::ok);
  REQUIRE(sins::allan_deviation<double>(x.data(), 100, 1, 0.01, ok, b) == Status::ok);
  CHECK(a.avar == b.avar);
  CHECK(sins::allan_octave_clusters(100).back() == 32);  // 1 … 32 ≤ 49
  CHECK(sins::allan_clusters_for_taus<double>(std::vector<double>{0.014, 0.0151, 100.0, -1.0}.data(), 4, 0.01, 100) ==
        std::vector<std::size_t>{1, 2, 49});
}

TEST_CASE("Finite input whose Allan variance overflows is refused, not returned as inf", "[allan]") {
  // Found by the Hypothesis property tests: x = (9.48e153, 0, 9.48e153) gave adev = inf.
  // With a = 9.48e153 the phase is θ = (0, a/3, −a/3, 0), so for m = 1 the two second
  // differences are ∓a and Σd² = 2a² ≈ 1.79769e308 rounds above DBL_MAX = 1.79769313e308: inf.
  const std::vector<double> y = {9.48075191e153, 0.0, 9.48075191e153};
  sins::AllanResult<double> r;
  r.tau = {42.0};
  CHECK(sins::allan_deviation<double>(y.data(), 3, 1, 0.01, {1}, r) == sins::Status::non_finite_result);
  CHECK(r.tau == std::vector<double>{42.0});  // output untouched
  // A tenth of it is fine (Σd² = 2a² ≈ 1.8e306): a finite result.
  const std::vector<double> z = {9.48075191e152, 0.0, 9.48075191e152};
  REQUIRE(sins::allan_deviation<double>(z.data(), 3, 1, 0.01, {1}, r) == sins::Status::ok);
  CHECK(std::isfinite(r.adev[0]));
}
