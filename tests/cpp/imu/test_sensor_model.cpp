// tests/cpp/imu/test_sensor_model.cpp — sensor_model.hpp: every error term alone against its theory,
// the two input forms, the seed paper's random-walk attitude error, validation, reproducibility.
//
// Sampling tolerances: a sample mean of n iid values of sd σ has sd σ/√n; a sample variance of n
// normal values has relative sd √(2/(n−1)) (χ²_{n−1}/(n−1)); a lag-L autocorrelation of an AR(1)
// sequence has the Bartlett variance given at its check. Bounds are 5 sd (two-sided 5.7e-7) where
// samples are cheap and 3.29 sd (two-sided 1e-3) in the seed-paper check, always with fixed seeds.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "sins/imu/sensor_model.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/imu/units.hpp"

using sins::SensorErrorModel;
using sins::SensorErrorParams;
using sins::SensorId;
using sins::Status;

namespace {
template <class S> using V3 = sins::Vec3<S>;

struct Moments {
  double mean{0}, var{0};
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.var += (x - m.mean) * (x - m.mean);
  m.var /= static_cast<double>(v.size() - 1);
  return m;
}
double autocorr(const std::vector<double>& v, std::size_t lag) {
  const Moments m = moments(v);
  double s = 0;
  for (std::size_t i = 0; i + lag < v.size(); ++i) s += (v[i] - m.mean) * (v[i + lag] - m.mean);
  return s / (static_cast<double>(v.size()) * m.var);
}
// Relative bound on a sample variance of n normal values at z sd.
double var_band(std::size_t n, double z = 5) { return z * std::sqrt(2.0 / static_cast<double>(n - 1)); }

// Portable uniform [0, 1) for test inputs, from the main words of a dedicated stream.
double uniform(std::uint64_t j) {
  return static_cast<double>(sins::NormalStream::main_word({555, 0, SensorId::gyro, sins::ErrorTerm::bias}, j) >> 11) *
         0x1p-53;
}
}  // namespace

TEMPLATE_TEST_CASE("configure rejects bad parameters, names them and changes nothing", "[sensor_model]", float, double) {
  using S = TestType;
  SensorErrorParams<S> good = sins::gyro_oius1000mm<S>(S(0.005));
  SensorErrorModel<S> m;
  REQUIRE(m.configure(good, S(0.005)) == Status::ok);
  m.start_run(1, 2, SensorId::gyro);
  SensorErrorModel<S> ref = m;  // a copy continues identically

  struct Case {
    const char* field;
    SensorErrorParams<S> p;
    S dt;
  };
  std::vector<Case> cases;
  auto add = [&](const char* f, auto mutate, S dt = S(0.005)) {
    SensorErrorParams<S> p = good;
    mutate(p);
    cases.push_back({f, p, dt});
  };
  add("bias_sigma", [](SensorErrorParams<S>& p) { p.bias_sigma[1] = S(-1e-6); });
  add("white_noise_density", [](SensorErrorParams<S>& p) { p.white_noise_density[0] = std::numeric_limits<S>::quiet_NaN(); });
  add("rate_random_walk", [](SensorErrorParams<S>& p) { p.rate_random_walk[2] = -std::numeric_limits<S>::infinity(); });
  add("bias_instability_sigma", [](SensorErrorParams<S>& p) { p.bias_instability_sigma[0] = S(-1); });
  add("bias_instability_time", [](SensorErrorParams<S>& p) { p.bias_instability_time = S(0); });
  add("quantization", [](SensorErrorParams<S>& p) { p.quantization[1] = S(-1e-6); });
  add("range", [](SensorErrorParams<S>& p) { p.range = S(-1); });
  add("scale_factor", [](SensorErrorParams<S>& p) { p.scale_factor[0] = std::numeric_limits<S>::infinity(); });
  add("misalignment", [](SensorErrorParams<S>& p) { p.misalignment(1, 1) = S(1e-4); });  // diagonal must be 0
  add("scale_factor_sigma", [](SensorErrorParams<S>& p) { p.scale_factor_sigma[2] = S(-1e-4); });
  add("misalignment_sigma", [](SensorErrorParams<S>& p) { p.misalignment_sigma = std::numeric_limits<S>::quiet_NaN(); });
  add("g_sensitivity", [](SensorErrorParams<S>& p) { p.g_sensitivity(2, 0) = std::numeric_limits<S>::infinity(); });
  add("g_sensitivity_sigma", [](SensorErrorParams<S>& p) { p.g_sensitivity_sigma = S(-1e-7); });
  add("dt", [](SensorErrorParams<S>&) {}, S(0));
  add("dt", [](SensorErrorParams<S>&) {}, S(-0.005));
  add("dt", [](SensorErrorParams<S>&) {}, std::numeric_limits<S>::quiet_NaN());
  for (const Case& c : cases) {
    const char* what = nullptr;
    CHECK(m.configure(c.p, c.dt, &what) == Status::bad_parameter);
    REQUIRE(what != nullptr);
    CHECK(std::string(what) == c.field);
  }
  // Unchanged: the next samples equal those of the copy taken before the failed calls.
  for (int k = 0; k < 300; ++k) {
    const V3<S> x(S(0.1), S(-0.2), S(0.3));
    CHECK(m.corrupt_rate(x) == ref.corrupt_rate(x));
  }
  CHECK(m.params().bias_sigma == good.bias_sigma);
}

TEMPLATE_TEST_CASE("All terms off: the output is the input, bit for bit", "[sensor_model]", float, double) {
  using S = TestType;
  SensorErrorModel<S> m;
  CHECK(m.is_zero());
  REQUIRE(m.configure(SensorErrorParams<S>{}, S(0.01)) == Status::ok);
  m.start_run(9, 9, SensorId::accel);
  CHECK(m.is_zero());
  const V3<S> x(S(1.25), S(-3.5), S(1e-7));
  for (int k = 0; k < 10; ++k) {
    CHECK(m.corrupt_rate(x) == x);
    CHECK(m.corrupt_increment(x) == x);
  }
  SensorErrorParams<S> p;
  p.scale_factor[0] = S(1e-4);
  REQUIRE(m.configure(p, S(0.01)) == Status::ok);
  CHECK_FALSE(m.is_zero());
}

TEMPLATE_TEST_CASE("Turn-on bias: N(0, sigma_S^2) across runs, constant within a run", "[sensor_model]", float, double) {
  using S = TestType;
  const S T0 = S(0.005);
  SensorErrorParams<S> p;
  p.bias_sigma = V3<S>(S(2.5e-6), S(1e-3), S(0.06));
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);
  const std::size_t R = 4000;
  std::vector<double> b[3];
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(42, r, SensorId::gyro);
    const V3<S> b0 = m.turn_on_bias();
    for (int k = 0; k < 5; ++k) {
      CHECK(m.corrupt_rate(V3<S>::Zero()) == b0);             // constant in the run (eq. 3)
      CHECK(m.corrupt_increment(V3<S>::Zero()) == T0 * b0);   // increment form: T0·b_S
    }
    for (int i = 0; i < 3; ++i) b[i].push_back(static_cast<double>(b0[i]));
  }
  for (int i = 0; i < 3; ++i) {
    const Moments mo = moments(b[i]);
    const double s = static_cast<double>(p.bias_sigma[i]);
    CHECK(std::abs(mo.mean) < 5 * s / std::sqrt(double(R)));
    CHECK(std::abs(mo.var / (s * s) - 1) < var_band(R));
  }
  // Differs between realizations, between sensors and between seeds; same key, same bias.
  m.start_run(42, 0, SensorId::gyro);
  const V3<S> b00 = m.turn_on_bias();
  m.start_run(42, 1, SensorId::gyro);
  const V3<S> b01 = m.turn_on_bias();
  m.start_run(42, 0, SensorId::accel);
  const V3<S> b0a = m.turn_on_bias();
  m.start_run(43, 0, SensorId::gyro);
  const V3<S> b10 = m.turn_on_bias();
  m.start_run(42, 0, SensorId::gyro);
  CHECK(m.turn_on_bias() == b00);
  for (int i = 0; i < 3; ++i) {
    CHECK(b00[i] != b01[i]);
    CHECK(b00[i] != b0a[i]);
    CHECK(b00[i] != b10[i]);
  }
}

TEMPLATE_TEST_CASE("White noise: zero mean, sigma_WN = N/sqrt(T0) per sample, uncorrelated", "[sensor_model]", float,
                   double) {
  using S = TestType;
  const S T0 = S(0.005);
  SensorErrorParams<S> p;
  p.white_noise_density = V3<S>(S(8.2e-6), S(1e-3), S(0.0283)) * std::sqrt(T0);  // σ_WN = 8.2e-6, 1e-3, 0.0283
  SensorErrorModel<S> m, mi;
  REQUIRE(m.configure(p, T0) == Status::ok);
  REQUIRE(mi.configure(p, T0) == Status::ok);
  m.start_run(7, 3, SensorId::accel);
  mi.start_run(7, 3, SensorId::accel);
  const std::size_t n = 200000;
  const V3<S> x(S(0.5), S(-9.8), S(2));
  std::vector<double> e[3];
  double max_rel = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const V3<S> y = m.corrupt_rate(x);
    const V3<S> yi = mi.corrupt_increment(x * T0);
    for (int i = 0; i < 3; ++i) {
      const double er = static_cast<double>(y[i]) - static_cast<double>(x[i]);
      const double ei = static_cast<double>(yi[i]) - static_cast<double>(x[i] * T0);
      e[i].push_back(er);
      // Same draw in both forms: increment error = T0 × rate error. The difference is the rounding
      // of x + e in S (relative eps·|x|/|e|) — compared on the rate scale with a few eps of |x|.
      max_rel = std::max(max_rel, std::abs(ei / static_cast<double>(T0) - er) /
                                      (std::abs(static_cast<double>(x[i])) + std::abs(er)));
    }
  }
  CHECK(max_rel < 8 * static_cast<double>(std::numeric_limits<S>::epsilon()));
  for (int i = 0; i < 3; ++i) {
    const double s = static_cast<double>(p.white_noise_density[i] / std::sqrt(T0));
    const Moments mo = moments(e[i]);
    // Rate-form rounding of x + e adds ≤ eps·|x| of noise; negligible against σ except the
    // 8.2e-6 axis against x = 0.5 in float (eps·0.5 = 6e-8 = 0.7 % of σ, inflating the variance
    // by < 1e-4 relative), so the same bounds apply.
    CHECK(std::abs(mo.mean) < 5 * s / std::sqrt(double(n)) +
                                    2 * static_cast<double>(std::numeric_limits<S>::epsilon()) * std::abs(static_cast<double>(x[i])));
    CHECK(std::abs(mo.var / (s * s) - 1) < var_band(n));
    CHECK(std::abs(autocorr(e[i], 1)) < 5 / std::sqrt(double(n)));
    CHECK(std::abs(autocorr(e[i], 7)) < 5 / std::sqrt(double(n)));
  }
}

TEMPLATE_TEST_CASE("Random walk: steps K*sqrt(T0), variance K^2*T0*(k+1) growing linearly in t", "[sensor_model]",
                   float, double) {
  using S = TestType;
  const S T0 = S(0.005);
  // Paper form: σ* = 7.5e-3 °/h (eq. 10), so the step is T0·σ* = K·√T0.
  const S sigma_star = sins::deg_per_hour<S>(S(7.5e-3));
  const SensorErrorParams<S> p = sins::paper_params<S>(S(0), S(0), sigma_star, T0);
  const double step = static_cast<double>(T0 * sigma_star);
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);

  // (a) One long run: the differences ε[k] − ε[k−1] are iid N(0, (T0σ*)²); ε[0] is one step
  //     ("update, then use").
  m.start_run(1, 0, SensorId::gyro);
  const std::size_t n = 100000;
  std::vector<double> d[3];
  V3<S> prev = V3<S>::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const V3<S> y = m.corrupt_rate(V3<S>::Zero());
    for (int i = 0; i < 3; ++i) d[i].push_back(static_cast<double>(y[i] - prev[i]));
    prev = y;
  }
  for (int i = 0; i < 3; ++i) {
    const Moments mo = moments(d[i]);
    // float: ε[k] − ε[k−1] loses eps·|ε| ≈ 6e-8·1e-8 (|ε| ≲ 300·step) — below 1e-4 of the step.
    CHECK(std::abs(mo.mean) < 5 * step / std::sqrt(double(n)));
    CHECK(std::abs(mo.var / (step * step) - 1) < var_band(n) + (sizeof(S) == 4 ? 2e-3 : 0));
  }

  // (b) Across runs: Var ε[k] = (k + 1)·(T0σ*)², i.e. ∝ t (eq. 4 is a Wiener process). 3000
  //     runs × 3 axes = 9000 samples per checked k; 5σ band ±7.5 %.
  const std::size_t R = 3000, K = 400;
  std::vector<double> at[3];
  const std::size_t ks[3] = {0, 99, 399};
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(2, r, SensorId::gyro);
    int c = 0;
    for (std::size_t k = 0; k < K; ++k) {
      const V3<S> y = m.corrupt_increment(V3<S>::Zero()) / T0;
      if (c < 3 && k == ks[c]) {
        for (int i = 0; i < 3; ++i) at[c].push_back(static_cast<double>(y[i]));
        ++c;
      }
    }
  }
  for (int c = 0; c < 3; ++c) {
    const double theory = static_cast<double>(ks[c] + 1) * step * step;
    const Moments mo = moments(at[c]);
    CHECK(std::abs(mo.var / theory - 1) < var_band(3 * R));
  }
}

TEMPLATE_TEST_CASE("Gauss-Markov bias instability: stationary sigma_b, autocorrelation exp(-tau/Tc)", "[sensor_model]",
                   float, double) {
  using S = TestType;
  const S T0 = S(0.005), Tc = S(0.05);
  SensorErrorParams<S> p;
  p.bias_instability_sigma = V3<S>(S(2), S(1e-5), S(0.3));
  p.bias_instability_time = Tc;
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);
  const double phi = std::exp(-0.005 / 0.05);
  CHECK(std::abs(static_cast<double>(m.gauss_markov_phi()) - phi) <= 2 * static_cast<double>(std::numeric_limits<S>::epsilon()));

  m.start_run(5, 0, SensorId::accel);
  const std::size_t n = 400000;
  std::vector<double> b[3];
  for (std::size_t k = 0; k < n; ++k) {
    const V3<S> y = m.corrupt_rate(V3<S>::Zero());
    for (int i = 0; i < 3; ++i) b[i].push_back(static_cast<double>(y[i]));
  }
  // Bartlett: for AR(1) the sample variance has relative variance (2/n)(1+φ²)/(1−φ²), and the
  // lag-L autocorrelation r_L has variance (1/n)[(1+φ²)(1−φ^2L)/(1−φ²) − 2Lφ^2L].
  const double rel_var_sd = std::sqrt(2.0 / n * (1 + phi * phi) / (1 - phi * phi));
  for (int i = 0; i < 3; ++i) {
    const double s = static_cast<double>(p.bias_instability_sigma[i]);
    const Moments mo = moments(b[i]);
    CHECK(std::abs(mo.var / (s * s) - 1) < 5 * rel_var_sd);
    for (std::size_t L : {1u, 10u, 20u, 40u}) {
      const double expect = std::exp(-static_cast<double>(L) * 0.005 / 0.05);  // e^(−τ/T_c)
      const double p2L = std::pow(phi, 2.0 * L);
      const double sd = std::sqrt(((1 + phi * phi) * (1 - p2L) / (1 - phi * phi) - 2.0 * L * p2L) / n);
      CHECK(std::abs(autocorr(b[i], L) - expect) < 5 * sd);
    }
  }
  // Stationary start: b_GM[0] ~ N(0, σ_b²) already at the first sample (b_GM[−1] ~ N(0, σ_b²)).
  const std::size_t R = 3000;
  std::vector<double> first;
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(6, r, SensorId::accel);
    first.push_back(static_cast<double>(m.corrupt_rate(V3<S>::Zero())[0]));
  }
  CHECK(std::abs(moments(first).var / 4.0 - 1) < var_band(R));
}

TEMPLATE_TEST_CASE("Scale factor and misalignment: fixed values exact, per-run draws N(0, sigma^2)", "[sensor_model]",
                   float, double) {
  using S = TestType;
  SensorErrorParams<S> p;
  p.scale_factor = V3<S>(S(1e-3), S(-2e-3), S(5e-4));
  p.misalignment << S(0), S(1e-3), S(-2e-3), S(3e-4), S(0), S(4e-4), S(-5e-4), S(6e-4), S(0);
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, S(0.005)) == Status::ok);
  m.start_run(3, 3, SensorId::gyro);
  sins::Mat3<S> A = sins::Mat3<S>::Identity() + p.misalignment;
  A.diagonal() += p.scale_factor;
  const V3<S> x(S(0.3), S(-1.1), S(2.2));
  // ω̃ = (I + 10⁻²K + M)·ω, eq. (1). The model sums each row left to right (flight/lanes.hpp);
  // Eigen's A·x may group the three products otherwise: two roundings of ½ ulp each of a sum of
  // magnitude ≤ Σ_j |A_ij x_j|, so the two agree to 2ε·Σ_j |A_ij x_j| per component (and a
  // wrong A, a missing term or a transposed M is off by > 1e-5 here).
  const V3<S> bound = S(2) * std::numeric_limits<S>::epsilon() * (A.cwiseAbs() * x.cwiseAbs());
  const V3<S> ref = A * x;
  CHECK(((m.corrupt_rate(x) - ref).cwiseAbs().array() <= bound.array()).all());
  CHECK(((m.corrupt_increment(x) - ref).cwiseAbs().array() <= bound.array()).all());

  SensorErrorParams<S> q;
  q.scale_factor_sigma = V3<S>(S(1e-4), S(3e-4), S(1e-3));
  q.misalignment_sigma = S(2e-4);
  REQUIRE(m.configure(q, S(0.005)) == Status::ok);
  const std::size_t R = 4000;
  std::vector<double> k[3], off;
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(8, r, SensorId::accel);
    for (int i = 0; i < 3; ++i) k[i].push_back(static_cast<double>(m.scale_factor()[i]));
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (a == b) CHECK(m.misalignment()(a, b) == S(0));
        else off.push_back(static_cast<double>(m.misalignment()(a, b)));
      }
    if (r < 3) {
      // Eq. (1) with this run's draws, written out per component (not through sensor_matrix()):
      // ỹ_i = (1 + k_i)·x_i + Σ_{j≠i} M_ij·x_j. A model that drew k, M but applied the fixed
      // values, or applied M transposed, fails; rounding: a few ulps of |x| ≈ 2.5.
      const V3<S> y = m.corrupt_rate(x);
      for (int i = 0; i < 3; ++i) {
        double e = (1.0 + static_cast<double>(m.scale_factor()[i])) * static_cast<double>(x[i]);
        for (int j = 0; j < 3; ++j)
          if (j != i) e += static_cast<double>(m.misalignment()(i, j)) * static_cast<double>(x[j]);
        CHECK(std::abs(static_cast<double>(y[i]) - e) <= 8 * static_cast<double>(std::numeric_limits<S>::epsilon()) * 2.5);
      }
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double s = static_cast<double>(q.scale_factor_sigma[i]);
    CHECK(std::abs(moments(k[i]).var / (s * s) - 1) < var_band(R));
  }
  CHECK(std::abs(moments(off).var / (2e-4 * 2e-4) - 1) < var_band(off.size()));
}

TEMPLATE_TEST_CASE("Quantisation carries the residual: multiples of q, bounded error, uniform residual",
                   "[sensor_model]", float, double) {
  using S = TestType;
  const S T0 = S(0.005), q = S(1e-3);
  SensorErrorParams<S> p;
  p.quantization = V3<S>(q, q, S(0));  // z axis unquantised
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);
  m.start_run(1, 1, SensorId::gyro);
  const std::size_t n = 100000;
  double cum_true[3] = {0, 0, 0}, cum_out[3] = {0, 0, 0};
  std::vector<double> res;
  bool multiples = true, bounded = true;
  for (std::size_t k = 0; k < n; ++k) {
    // Increments uniform over [0, 50q): an integer number of steps, so the carried residual is
    // exactly uniform on [−q/2, q/2) and independent between samples.
    V3<S> dx;
    for (int i = 0; i < 3; ++i) dx[i] = static_cast<S>(50 * uniform(3 * k + i)) * q;
    const V3<S> y = m.corrupt_increment(dx);
    for (int i = 0; i < 2; ++i) {
      const double r = static_cast<double>(y[i] / q);
      multiples = multiples && std::abs(r - std::round(r)) < 1e-3;
      cum_true[i] += static_cast<double>(dx[i]);
      cum_out[i] += static_cast<double>(y[i]);
      // Σ outputs = Σ inputs − residual, |residual| ≤ q/2 (+ accumulated rounding of the sums).
      bounded = bounded && std::abs(cum_out[i] - cum_true[i]) <= 0.5 * static_cast<double>(q) * (1 + 1e-3) +
                                                                     1e-6 * (sizeof(S) == 4 ? 100 : 1);
    }
    res.push_back(cum_true[0] - cum_out[0]);
    CHECK(y[2] == dx[2]);
  }
  CHECK(multiples);
  CHECK(bounded);
  if (sizeof(S) == 8) {
    // Residual of a uniform on a step: mean 0 (sd q/√12/√n), variance q²/12 with relative sd
    // 3·√(4/45)/√n = 0.894/√n (fourth moment of the uniform); 5σ.
    const Moments mo = moments(res);
    const double qd = static_cast<double>(q);
    CHECK(std::abs(mo.mean) < 5 * qd / std::sqrt(12.0 * n));
    CHECK(std::abs(mo.var / (qd * qd / 12) - 1) < 5 * 0.894 / std::sqrt(double(n)));
  }
  // Rate form: the quantised increment divided by T0.
  m.start_run(1, 1, SensorId::gyro);
  const V3<S> yr = m.corrupt_rate(V3<S>(S(0.77), S(0.12), S(0.5)));
  CHECK(std::abs(static_cast<double>(yr[0] * T0 / q) - std::round(static_cast<double>(yr[0] * T0 / q))) < 1e-3);
}

TEMPLATE_TEST_CASE("Saturation clamps rates at range and increments at range*T0", "[sensor_model]", float, double) {
  using S = TestType;
  const S T0 = S(0.005);
  SensorErrorParams<S> p;
  p.range = S(1);
  p.white_noise_density.setConstant(S(1e-3));
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);
  m.start_run(0, 0, SensorId::gyro);
  for (int k = 0; k < 100; ++k) {
    const V3<S> y = m.corrupt_rate(V3<S>(S(5), S(-5), S(0.5)));
    CHECK(y[0] == S(1));
    CHECK(y[1] == S(-1));
    CHECK(std::abs(y[2]) < S(1));
    const V3<S> yi = m.corrupt_increment(V3<S>(S(5), S(-5), S(0.5)) * T0);
    CHECK(yi[0] == T0 * S(1));
    CHECK(yi[1] == -T0 * S(1));
  }
}

TEMPLATE_TEST_CASE("Rate and increment forms use the same draws for all terms", "[sensor_model]", float, double) {
  using S = TestType;
  const S T0 = S(0.01);
  SensorErrorParams<S> p = sins::gyro_tactical_mems<S>();
  p.quantization.setZero();  // quantisation is a nonlinear map of the increment; off here
  p.range = S(0);
  SensorErrorModel<S> a, b;
  REQUIRE(a.configure(p, T0) == Status::ok);
  REQUIRE(b.configure(p, T0) == Status::ok);
  a.start_run(11, 4, SensorId::gyro);
  b.start_run(11, 4, SensorId::gyro);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const V3<S> x(S(0.2) * std::sin(S(0.001) * k), S(-0.1), S(0.05));
    const V3<S> yr = a.corrupt_rate(x);
    const V3<S> yi = b.corrupt_increment(x * T0);
    worst = std::max(worst, static_cast<double>((yi / T0 - yr).cwiseAbs().maxCoeff() / (x.norm() + S(1e-3))));
  }
  // Identical up to the rounding of the few products by T0 (a handful of eps of |x| + |error|).
  CHECK(worst < 16 * static_cast<double>(std::numeric_limits<S>::epsilon()));
}

namespace {
// Seed paper check (docs/conventions.md §2): Table 1 gyro random walk alone, T0 = 0.005 s, 500 s; R runs × 3
// axes of θ = Σ Δθ̃ (zero true rate), the attitude error of one axis.
template <class S>
void paper_random_walk_check(std::size_t R) {
  const S T0 = S(0.005);
  SensorErrorParams<S> p = sins::gyro_oius1000mm<S>(T0);
  p.bias_sigma.setZero();  // the random-walk term alone (one term at a time, docs/conventions.md §4)
  p.white_noise_density.setZero();
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, T0) == Status::ok);
  const std::size_t n = 100000;  // 500 s at 200 Hz
  double sumsq = 0;
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(2026, r, SensorId::gyro);
    double th[3] = {0, 0, 0};
    for (std::size_t k = 0; k < n; ++k) {
      const V3<S> y = m.corrupt_increment(V3<S>::Zero());
      for (int i = 0; i < 3; ++i) th[i] += static_cast<double>(y[i]);
    }
    for (double t : th) sumsq += t * t;
  }
  const double K = static_cast<double>(p.rate_random_walk[0]), t = 500.0, dn = double(n);
  // Exact for the discrete walk: θ_n = T0·Σ_k ε[k] = T0·K√T0·Σ_j (n − j)·w_j, so
  // Var θ_n = K²T0³·n(n+1)(2n+1)/6 → K²t³/3 (the continuous σ* √T0 t^1.5/√3) as n → ∞.
  const double var_exact = K * K * 0.005 * 0.005 * 0.005 * dn * (dn + 1) * (2 * dn + 1) / 6;
  // The preset's K against docs/conventions.md §2's printed σ_θ(500 s) = σ*·√T0·t^1.5/√3 = 0.00095° (±½ digit).
  const double sigma_cont = K * std::pow(t, 1.5) / std::sqrt(3.0);
  CHECK(std::abs(sins::to_deg<double>(sigma_cont) - 0.00095) < 0.000005);
  // Σθ²/σ² ~ χ²_{3R}: relative sd of the mean square √(2/(3R)); 3.29σ (two-sided 1e-3).
  const double ms = sumsq / (3.0 * static_cast<double>(R));
  INFO("sigma_theta sampled = " << sins::to_deg<double>(std::sqrt(ms)) << " deg over " << 3 * R
                                << " axis-runs, theory " << sins::to_deg<double>(std::sqrt(var_exact)) << " deg");
  CHECK(std::abs(ms / var_exact - 1) < 3.29 * std::sqrt(2.0 / (3.0 * static_cast<double>(R))));
}
}  // namespace

TEMPLATE_TEST_CASE("Seed paper: gyro random walk gives sigma_theta = sigma* sqrt(T0) t^1.5/sqrt(3) at 500 s",
                   "[sensor_model][paper]", float, double) {
  paper_random_walk_check<TestType>(200);  // 600 axis-runs: ±19 % on σ², ±9.5 % on σ
}

TEST_CASE("Seed paper random-walk attitude error, 3000 runs (slow)", "[.slow][sensor_model][paper]") {
  paper_random_walk_check<double>(3000);  // 9000 axis-runs: ±4.9 % on σ², ±2.5 % on σ
}

TEST_CASE("Same seed, same output: 1 or 2 threads, any run order", "[sensor_model]") {
  using S = double;
  const S T0 = S(0.005);
  SensorErrorParams<S> g = sins::gyro_tactical_mems<S>(), a = sins::accel_tactical_mems<S>();
  g.bias_sigma += sins::gyro_oius1000mm<S>(T0).bias_sigma;
  const std::size_t R = 8, n = 5000;
  auto job = [&](std::size_t r, std::vector<S>& out) {
    SensorErrorModel<S> mg, ma;
    (void)mg.configure(g, T0);
    (void)ma.configure(a, T0);
    mg.start_run(123, r, SensorId::gyro);
    ma.start_run(123, r, SensorId::accel);
    out.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const sins::Vec3<S> w = mg.corrupt_increment(sins::Vec3<S>(1e-3, 2e-3, -1e-3));
      const sins::Vec3<S> f = ma.corrupt_rate(sins::Vec3<S>(12, 0.1, -0.2));
      out.insert(out.end(), {w[0], w[1], w[2], f[0], f[1], f[2]});
    }
  };
  std::vector<std::vector<S>> seq(R), par(R);
  for (std::size_t r = 0; r < R; ++r) job(r, seq[r]);
  std::thread t1([&] { for (std::size_t r = R; r-- > 0;) if (r % 2 == 0) job(r, par[r]); });
  std::thread t2([&] { for (std::size_t r = R; r-- > 0;) if (r % 2 == 1) job(r, par[r]); });
  t1.join();
  t2.join();
  for (std::size_t r = 0; r < R; ++r)
    CHECK(std::memcmp(seq[r].data(), par[r].data(), seq[r].size() * sizeof(S)) == 0);
  // One model object reused in another order: start_run resets everything.
  SensorErrorModel<S> m;
  (void)m.configure(g, T0);
  std::vector<S> five_first, five_after;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t r : {5u, 3u}) {
      m.start_run(123, r, SensorId::gyro);
      for (std::size_t k = 0; k < 100; ++k) {
        const sins::Vec3<S> w = m.corrupt_increment(sins::Vec3<S>(1e-3, 2e-3, -1e-3));
        if (r == 5) (pass == 0 ? five_first : five_after).push_back(w[0]);
      }
    }
  }
  CHECK(five_first == five_after);
  for (std::size_t k = 0; k < 100; ++k) CHECK(five_first[k] == seq[5][6 * k]);
}

TEMPLATE_TEST_CASE("g-sensitivity: G*f added exactly, per-run draws N(0, sigma_G^2), other streams unchanged",
                   "[sensor_model]", float, double) {
  using S = TestType;
  const double eps = static_cast<double>(std::numeric_limits<S>::epsilon());
  // A tactical-grade gyro at 3 g: 0.1–1 °/h/g elements (1 °/h/g = 4.94e-7 rad/s per m/s²).
  SensorErrorParams<S> p;
  p.g_sensitivity << S(4.9e-7), S(-1e-7), S(2e-7), S(3e-7), S(-4.9e-8), S(1.5e-7), S(-2.5e-7), S(6e-8), S(3.5e-7);
  SensorErrorModel<S> m;
  REQUIRE(m.configure(p, S(0.005)) == Status::ok);
  m.start_run(3, 3, SensorId::gyro);
  CHECK_FALSE(m.is_zero());
  const V3<S> w(S(0.01), S(-0.02), S(0.5)), f(S(2.0), S(-29.4), S(0.7)), dv = S(0.005) * f;
  // ω̃_i = ω_i + Σ_j G_ij·f_j written out in double; the model adds the row sum in S: rounding of
  // ω_i + (G·f)_i at ½ ulp of |ω_i| + Σ_j |G_ij f_j| plus the three products' (≤ 2ε of Σ|G_ij f_j|).
  auto expect = [&](const V3<S>& x, const V3<S>& u, const V3<S>& y) {
    for (int i = 0; i < 3; ++i) {
      double e = static_cast<double>(x[i]), mag = std::abs(e);
      for (int j = 0; j < 3; ++j) {
        e += static_cast<double>(p.g_sensitivity(i, j)) * static_cast<double>(u[j]);
        mag += std::abs(static_cast<double>(p.g_sensitivity(i, j)) * static_cast<double>(u[j]));
      }
      CHECK(std::abs(static_cast<double>(y[i]) - e) <= 3 * eps * mag);
    }
  };
  expect(w, f, m.corrupt_rate(w, f));
  expect(S(0.005) * w, dv, m.corrupt_increment(S(0.005) * w, dv));
  // Without a specific force there is no G term (the accelerometer's call): the input, exactly.
  CHECK(m.corrupt_rate(w) == w);
  CHECK(m.g_sensitivity() == p.g_sensitivity);

  // Per run: each of the nine elements ~ N(0, σ_G²) (row-major), independent of the others.
  SensorErrorParams<S> q;
  q.g_sensitivity_sigma = S(5e-7);
  REQUIRE(m.configure(q, S(0.005)) == Status::ok);
  const std::size_t R = 4000;
  std::vector<double> g[9];
  for (std::size_t r = 0; r < R; ++r) {
    m.start_run(8, r, SensorId::gyro);
    for (int e = 0; e < 9; ++e) g[e].push_back(static_cast<double>(m.g_sensitivity()(e / 3, e % 3)));
  }
  for (int e = 0; e < 9; ++e) {
    const Moments mo = moments(g[e]);
    CHECK(std::abs(mo.mean) < 5 * 5e-7 / std::sqrt(double(R)));          // 5 sd of a mean of R
    CHECK(std::abs(mo.var / (5e-7 * 5e-7) - 1) < var_band(R));            // 5 sd of χ²_{R−1}/(R−1)
  }
  // Distinct elements uncorrelated: |r| < 5/√R (sd of a sample correlation of independent normals).
  double r01 = 0, r48 = 0;
  for (std::size_t r = 0; r < R; ++r) {
    r01 += g[0][r] * g[1][r];
    r48 += g[4][r] * g[8][r];
  }
  CHECK(std::abs(r01 / (double(R) * 25e-14)) < 5 / std::sqrt(double(R)));
  CHECK(std::abs(r48 / (double(R) * 25e-14)) < 5 / std::sqrt(double(R)));

  // Switching G on changes no other term's numbers: bias + white noise + random walk with and
  // without σ_G, fed f = 0 (G·0 = 0), give the same samples bit for bit.
  SensorErrorParams<S> base = sins::gyro_oius1000mm<S>(S(0.005)), with = base;
  with.g_sensitivity_sigma = S(5e-7);
  SensorErrorModel<S> a, b;
  REQUIRE(a.configure(base, S(0.005)) == Status::ok);
  REQUIRE(b.configure(with, S(0.005)) == Status::ok);
  a.start_run(4, 7, SensorId::gyro);
  b.start_run(4, 7, SensorId::gyro);
  CHECK_FALSE(b.g_sensitivity().isZero(S(0)));
  const V3<S> zero = V3<S>::Zero();
  for (int k = 0; k < 200; ++k) CHECK(a.corrupt_increment(S(0.005) * w, zero) == b.corrupt_increment(S(0.005) * w, zero));
}

TEMPLATE_TEST_CASE("ImuErrorParams::validate: an accelerometer has no g-sensitivity", "[sensor_model]", float, double) {
  using S = TestType;
  sins::ImuErrorParams<S> imu;
  imu.gyro.g_sensitivity_sigma = S(5e-7);
  const char* what = nullptr;
  CHECK(imu.validate(&what) == Status::ok);
  CHECK(std::string(what) == "");
  imu.accel.g_sensitivity(0, 1) = S(1e-7);
  CHECK(imu.validate(&what) == Status::bad_parameter);
  CHECK(std::string(what) == "accel.g_sensitivity");
  imu.accel.g_sensitivity.setZero();
  imu.accel.g_sensitivity_sigma = S(1e-7);
  CHECK(imu.validate(&what) == Status::bad_parameter);
  CHECK(std::string(what) == "accel.g_sensitivity");
  imu.accel.g_sensitivity_sigma = S(0);
  imu.gyro.g_sensitivity_sigma = S(-1);
  CHECK(imu.validate(&what) == Status::bad_parameter);
  CHECK(std::string(what) == "gyro");
}

TEST_CASE("The per-sample path does not touch the heap", "[sensor_model]") {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && defined(__GLIBC_MINOR__) && \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  SensorErrorModel<double> m;
  REQUIRE(m.configure(sins::gyro_tactical_mems<double>(), 0.005) == Status::ok);
  m.start_run(1, 1, SensorId::gyro);
  sins::Vec3<double> acc = sins::Vec3<double>::Zero();
  const struct mallinfo2 before = mallinfo2();
  for (int k = 0; k < 20000; ++k) {
    acc += m.corrupt_increment(sins::Vec3<double>(1e-3, 0, 0));
    acc += m.corrupt_rate(sins::Vec3<double>(0.2, 0, 0));
    acc += m.corrupt_increment(sins::Vec3<double>(1e-3, 0, 0), sins::Vec3<double>(0, 0, -0.049));  // the G path
    if (k == 10000) m.start_run(1, 2, SensorId::gyro);
  }
  const struct mallinfo2 after = mallinfo2();
  // glibc's count of bytes in use and of mmapped blocks: unchanged if nothing was allocated.
  CHECK(after.uordblks == before.uordblks);
  CHECK(after.hblkhd == before.hblkhd);
  CHECK(std::isfinite(acc.sum()));
#else
  SUCCEED("allocation count needs glibc >= 2.33 without ASan");
#endif
}
