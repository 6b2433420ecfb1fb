// tests/cpp/imu/test_random.cpp — random.hpp: Philox known answers, the documented stream layout,
// the ziggurat tables, the portable elementary functions, the quality of the normals and the
// reproducibility of the streams across threads and run orders.
//
// Statistical checks use fixed seeds, so each is deterministic; the bounds are quantiles of the
// estimator's sampling distribution (stated at each check) so that a correct generator passes
// them with probability ≥ 1 − 1e-3 per check for an arbitrary seed, and a wrong one fails.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "sins/imu/random.hpp"

using sins::ErrorTerm;
using sins::NormalStream;
using sins::SensorId;
using sins::StreamKey;

namespace {
double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

std::vector<double> draw(const StreamKey& k, std::size_t n) {
  NormalStream s(k);
  std::vector<double> v(n);
  s.fill(v.data(), n);
  return v;
}
}  // namespace

TEST_CASE("Philox4x32-10 reproduces the Random123 known-answer vectors", "[random]") {
  // kat_vectors of Random123 1.09 (counter[4] key[2] -> output[4]).
  using A4 = std::array<std::uint32_t, 4>;
  CHECK(sins::detail::philox4x32_10({0, 0, 0, 0}, {0, 0}) == A4{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u});
  CHECK(sins::detail::philox4x32_10({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu}) ==
        A4{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu});
  CHECK(sins::detail::philox4x32_10({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}, {0xa4093822u, 0x299f31d0u}) ==
        A4{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u});
}

TEST_CASE("Stream words follow the documented counter layout", "[random]") {
  // key = seed; counter = [block lo | block hi16, term<<16, sensor<<24, aux<<31 | realization lo | hi]
  const StreamKey k{0x0123456789abcdefULL, 0xfedcba9876543210ULL, SensorId::accel, ErrorTerm::gauss_markov};
  for (std::uint64_t j : {0ULL, 1ULL, 2ULL, 511ULL, (1ULL << 33) + 7ULL}) {
    const std::uint64_t b = j / 2;
    const std::array<std::uint32_t, 4> c{static_cast<std::uint32_t>(b),
                                         static_cast<std::uint32_t>((b >> 32) & 0xFFFF) | (3u << 16) | (1u << 24),
                                         0x76543210u, 0xfedcba98u};
    const auto o = sins::detail::philox4x32_10(c, {0x89abcdefu, 0x01234567u});
    const std::uint64_t w = j % 2 == 0 ? (std::uint64_t(o[0]) | (std::uint64_t(o[1]) << 32))
                                       : (std::uint64_t(o[2]) | (std::uint64_t(o[3]) << 32));
    CHECK(NormalStream::main_word(k, j) == w);
  }
}

TEST_CASE("Normal j of a stream is made from main word j on the ziggurat's fast path", "[random]") {
  // Recompute independently from the tables: layer i = bits 0-7, sign bit 8, magnitude bits 11-63.
  const StreamKey k{7, 11, SensorId::gyro, ErrorTerm::white_noise};
  NormalStream s(k);
  const auto& z = sins::detail::kZiggurat;
  constexpr std::uint64_t n = 1u << 18;
  std::uint64_t fast = 0, wrong_value = 0, wrong_sign = 0;
  for (std::uint64_t j = 0; j < n; ++j) {
    const double got = s.next<double>();
    const std::uint64_t w = NormalStream::main_word(k, j);
    const unsigned i = static_cast<unsigned>(w & 0xFF);
    const std::uint64_t u = w >> 11;
    if (u < z.k[i]) {
      const double mag = static_cast<double>(u) * z.x[i] * 0x1p-53;
      wrong_value += got == ((w & 0x100) ? -mag : mag) ? 0 : 1;  // bit-exact
      ++fast;
    } else {
      // Outside the rectangle: the magnitude lies beyond x_{i+1} of the chosen layer or came from
      // a restart; only its sign is fixed by the main word.
      wrong_sign += std::signbit(got) == ((w & 0x100) != 0) ? 0 : 1;
    }
  }
  CHECK(wrong_value == 0);
  CHECK(wrong_sign == 0);
  // Fraction on the fast path: mean over layers of k_i/2^53 = 0.98508 (from the tables), i.e.
  // ≈ 1.5 % of draws on the slow path (the figure the headers quote); with 2^18 binomial trials
  // the 5σ band is ±5·√(0.985·0.015/2^18) = ±1.2e-3, which tells 1.5 % from, e.g., 1.2 %.
  CHECK(std::abs(double(fast) / double(n) - 0.98508) < 1.2e-3);
}

TEST_CASE("Ziggurat tables have equal-area layers and close at the top", "[random]") {
  const auto& z = sins::detail::kZiggurat;
  const double r = sins::detail::kZigR, v = sins::detail::kZigV;
  // Base layer = rectangle under f(r) up to r plus the Gaussian tail beyond r (closed form with
  // erfc): v = r·f(r) + √(π/2)·erfc(r/√2). Relative 1e-13 ≈ the rounding of the literals.
  const double v_ref = r * std::exp(-0.5 * r * r) + std::sqrt(std::acos(-1.0) / 2) * std::erfc(r / std::sqrt(2.0));
  CHECK(std::abs(v - v_ref) < 1e-13 * v);
  CHECK(std::abs(z.x[0] * z.f[0] - v) < 1e-15);
  for (int i = 1; i < 256; ++i) {
    CHECK(z.x[i + 1] < z.x[i]);
    // Every layer has area v: x_i·(f(x_{i+1}) − f(x_i)) = v; the recursion loses ≈ 1 ulp per
    // step in x (relative error of the area grows at most to ~256·4 ulp ≈ 2e-13).
    CHECK(std::abs(z.x[i] * (z.f[i + 1] - z.f[i]) - v) < 1e-12 * v);
    CHECK(std::abs(z.f[i] - std::exp(-0.5 * z.x[i] * z.x[i])) < 4e-16);
  }
  CHECK(z.x[256] == 0.0);
  CHECK(z.f[256] == 1.0);
}

TEST_CASE("The wedge squeeze answers as the exponential does, and skips it for ≈ 93 % of wedge points", "[random]") {
  using sins::detail::exp_portable;
  using sins::detail::ziggurat_wedge_accept;
  const auto& z = sins::detail::kZiggurat;
  // (1) Same answer as y < exp_portable(−x²/2), the decision that defines the normals' bits. A band
  // that missed the curve f somewhere would answer wrongly for points next to the curve there:
  // so on a grid of 513 x per layer (ends included) the points on the curve, one ulp either side
  // and 1e-14 … 1e-9 relative either side are all checked, and 64 uniform points of the box.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  long points = 0, mismatches = 0;
  for (unsigned i = 1; i < 256; ++i) {
    const double a = z.x[i + 1], b = z.x[i];
    for (int n = 0; n <= 512; ++n) {
      const double x = n == 512 ? std::nextafter(b, 0.0) : a + (b - a) * n / 512.0;
      const double e = exp_portable(-0.5 * x * x);
      const double near[] = {e,           std::nextafter(e, 0.0), std::nextafter(e, 2.0), e * (1 - 1e-14),
                             e * (1 + 1e-14), e * (1 - 1e-11),     e * (1 + 1e-11),       e * (1 - 1e-9),
                             e * (1 + 1e-9)};
      for (double y : near) {
        ++points;
        mismatches += ziggurat_wedge_accept(i, x, y) != (y < e) ? 1 : 0;
      }
    }
    for (int n = 0; n < 64; ++n) {
      const double x = a + (b - a) * unif(rng), y = z.f[i] + (z.f[i + 1] - z.f[i]) * unif(rng);
      ++points;
      mismatches += ziggurat_wedge_accept(i, x, y) != (y < exp_portable(-0.5 * x * x)) ? 1 : 0;
    }
  }
  CHECK(points == 255L * (513 * 9 + 64));
  CHECK(mismatches == 0);
  // (2) The share of wedge points inside the band (those that still evaluate the exponential),
  // over the wedge points as the slow path meets them: layer i with weight 1 − k_i/2^53, the point
  // uniform in the layer's box. Reference 0.0665: the same band (chord ± (b − a)²/8·max|f''| on the
  // curved side, ± 2^-43) integrated independently in numpy on a 20 000-point grid per layer
  // (docs/random_streams.md). 2^20 points: σ = √(0.0665·0.9335/2^20) = 2.4e-4; bound 6σ.
  double wsum = 0;
  for (unsigned i = 1; i < 256; ++i) wsum += 1.0 - double(z.k[i]) * 0x1p-53;
  long in_band = 0, total = 0;
  for (unsigned i = 1; i < 256; ++i) {
    const long n = std::lround((1.0 - double(z.k[i]) * 0x1p-53) / wsum * double(1 << 20));
    const double a = z.x[i + 1], b = z.x[i], s = (z.f[i + 1] - z.f[i]) / (b - a);
    for (long m = 0; m < n; ++m) {
      const double x = a + (b - a) * unif(rng), y = z.f[i] + (z.f[i + 1] - z.f[i]) * unif(rng);
      const double chord = z.f[i] + (b - x) * s;
      in_band += (y >= chord + z.lo[i] && y < chord + z.hi[i]) ? 1 : 0;
      ++total;
    }
  }
  CHECK(std::abs(double(in_band) / double(total) - 0.0665) < 1.5e-3);
}

namespace {
// |got − ref| in ulps of ref rounded to double (the spacing of doubles at ref; ref normal).
double ulp_error(double got, long double ref) {
  int e = 0;
  std::frexp(static_cast<double>(ref), &e);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - ref) / std::ldexp(1.0L, e - 53));
}
}  // namespace

TEST_CASE("Portable exp and log within 3 ulp, expm1 within a few ulp of the C library", "[random]") {
  // exp_portable / log_portable claim < 3 ulp of the result (random.hpp: measured maxima exp 2.18
  // over 2·10⁷ uniform arguments, log 2.97 over 2.6·10⁷ chosen as below; on this test's arguments
  // exp 2.03, log 2.90, GCC 12 -O2 x86-64). Reference: the C library in long double (x86:
  // 64-bit significand, its own error ≤ 1 ulp of that = 2^-11 ulp of double), or, where long
  // double is double, glibc's double (≤ 1 ulp): bound 3 + that reference error. A Taylor term
  // dropped (r^13/13! ≈ 1.3 ulp at |r| = ln2/2) or the ln2 low part dropped (n·1.9e-10) fails.
  constexpr int kExtra = std::numeric_limits<long double>::digits - std::numeric_limits<double>::digits;
  const double bound = 3.0 + (kExtra >= 11 ? std::ldexp(1.0, -kExtra) : 1.0);
  double worst_exp = 0, worst_log = 0;
  for (double x = -40.0; x <= 40.0; x += 0.0137)
    worst_exp = std::max(worst_exp, ulp_error(sins::detail::exp_portable(x), std::exp(static_cast<long double>(x))));
  for (double x = 1e-300; x < 1e300; x *= 1.7319)
    worst_log = std::max(worst_log, ulp_error(sins::detail::log_portable(x), std::log(static_cast<long double>(x))));
  for (double x = 0.5; x < 2.0; x += 0.001)
    if (x != 1.0) worst_log = std::max(worst_log, ulp_error(sins::detail::log_portable(x), std::log(static_cast<long double>(x))));
  // 2^16 random arguments each: exp over its whole normal-result range, log on [½, 2) (where the
  // result is small and the relative error largest) and over e^±690.
  std::mt19937_64 g(20240611);
  std::uniform_real_distribution<double> ue(-708.0, 709.7), ul(0.5, 2.0), uw(-690.0, 690.0);
  for (int i = 0; i < (1 << 16); ++i) {
    const double xe = ue(g), xl = ul(g), xw = std::exp(uw(g));
    worst_exp = std::max(worst_exp, ulp_error(sins::detail::exp_portable(xe), std::exp(static_cast<long double>(xe))));
    if (xl != 1.0) worst_log = std::max(worst_log, ulp_error(sins::detail::log_portable(xl), std::log(static_cast<long double>(xl))));
    worst_log = std::max(worst_log, ulp_error(sins::detail::log_portable(xw), std::log(static_cast<long double>(xw))));
  }
  // log where the result lies just below a power of two, ±2^-k·(1 − d), d ∈ [0, 0.03), k = 2..14:
  // the top of a binade, where a relative error weighs most in ulps (log's worst cases: 2.97 ulp
  // over 2.6·10⁷ such arguments), 2^12 arguments for each k and sign.
  std::uniform_real_distribution<double> ud(0.0, 0.03);
  for (int k = 2; k <= 14; ++k)
    for (double sign : {-1.0, 1.0})
      for (int i = 0; i < (1 << 12); ++i) {
        const double x = static_cast<double>(std::exp(static_cast<long double>(sign * std::ldexp(1.0 - ud(g), -k))));
        if (x != 1.0) worst_log = std::max(worst_log, ulp_error(sins::detail::log_portable(x), std::log(static_cast<long double>(x))));
      }
  INFO("worst exp " << worst_exp << " ulp, worst log " << worst_log << " ulp");
  CHECK(worst_exp <= bound);
  CHECK(worst_log <= bound);
  // expm1 (no ulp claim in random.hpp) against glibc's double (< 1 ulp). Its exp − 1 branch beyond
  // ±ln2/2 amplifies exp's error by e^x/|e^x − 1| ≤ 3.4: on this grid 2.50 eps·|ref| measured
  // (off it up to 6.6 ulp was seen at x = 0.375), bound 4; the Taylor branch for |x| ≤ 1e-6 is
  // a few roundings: 0.97 measured, bound 2.
  const double eps = std::numeric_limits<double>::epsilon();
  for (double x = -40.0; x <= 40.0; x += 0.0137)
    CHECK(std::abs(sins::detail::expm1_portable(x) - std::expm1(x)) <= 4 * eps * std::abs(std::expm1(x)) + 1e-300);
  for (double x = -1e-6; x <= 1e-6; x += 1.37e-8)
    CHECK(std::abs(sins::detail::expm1_portable(x) - std::expm1(x)) <= 2 * eps * std::abs(std::expm1(x)));
  CHECK(sins::detail::exp_portable(0.0) == 1.0);
  CHECK(sins::detail::log_portable(1.0) == 0.0);
  CHECK(std::isnan(sins::detail::log_portable(-1.0)));
  CHECK(sins::detail::exp_portable(-1000.0) == 0.0);
}

TEST_CASE("Normals: moments, tail probabilities and chi-square on bins", "[random]") {
  const std::size_t n = std::size_t(1) << 22;  // 4.19 M
  const std::vector<double> z = draw({20240601, 0, SensorId::gyro, ErrorTerm::white_noise}, n);
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  std::size_t t3 = 0, tr = 0, t45 = 0;
  for (double v : z) {
    const double v2 = v * v;
    s1 += v; s2 += v2; s3 += v2 * v; s4 += v2 * v2;
    t3 += std::abs(v) > 3.0;
    tr += std::abs(v) > sins::detail::kZigR;
    t45 += std::abs(v) > 4.5;
  }
  const double dn = static_cast<double>(n);
  const double mean = s1 / dn, m2 = s2 / dn, m3 = s3 / dn, m4 = s4 / dn;
  // Sampling sds for N(0,1): mean 1/√n, second moment √(2/n), third √(15/n), fourth √(96/n).
  // Bounds at 5σ (two-sided tail 5.7e-7).
  CHECK(std::abs(mean) < 5 / std::sqrt(dn));
  CHECK(std::abs(m2 - 1) < 5 * std::sqrt(2 / dn));
  CHECK(std::abs(m3) < 5 * std::sqrt(15 / dn));
  CHECK(std::abs(m4 - 3) < 5 * std::sqrt(96 / dn));
  // Tail counts are binomial: P(|z| > 3) = 2.6998e-3, P(|z| > r = 3.6542) = 2.5802e-4 (the tail
  // algorithm's region), P(|z| > 4.5) = 6.7953e-6; 5σ bands.
  auto band = [&](std::size_t count, double p) {
    const double mu = dn * p, sd = std::sqrt(dn * p * (1 - p));
    return std::abs(static_cast<double>(count) - mu) < 5 * sd;
  };
  CHECK(band(t3, 2 * (1 - Phi(3.0))));
  CHECK(band(tr, 2 * (1 - Phi(sins::detail::kZigR))));
  CHECK(band(t45, 2 * (1 - Phi(4.5))));

  // Chi-square on 100 equiprobable bins (edges Φ⁻¹(k/100) found by bisection on Φ):
  // 99 degrees of freedom, critical value χ²_0.999(99) = 148.2 (Wilson–Hilferty, error < 0.1).
  std::vector<double> edges;
  for (int k = 1; k < 100; ++k) {
    double lo = -10, hi = 10;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (Phi(mid) < k / 100.0 ? lo : hi) = mid;
    }
    edges.push_back(0.5 * (lo + hi));
  }
  std::vector<double> cnt(100, 0.0);
  for (double v : z) cnt[std::upper_bound(edges.begin(), edges.end(), v) - edges.begin()] += 1;
  double chi2 = 0;
  for (double c : cnt) chi2 += (c - dn / 100) * (c - dn / 100) / (dn / 100);
  CHECK(chi2 < 148.2);

  // Tail-focused chi-square (the ziggurat's wedges and tail): counts of |z| in 7 bins beyond 2.5,
  // 7 degrees of freedom (unconditional multinomial cells), χ²_0.999(7) = 24.32.
  const double tb[] = {2.5, 2.8, 3.1, 3.4, 3.6541528853610088, 3.9, 4.2, 1e300};
  double tcnt[7] = {0};
  for (double v : z) {
    const double a = std::abs(v);
    for (int b = 0; b < 7; ++b)
      if (a > tb[b] && a <= tb[b + 1]) tcnt[b] += 1;
  }
  double chi2t = 0;
  for (int b = 0; b < 7; ++b) {
    const double e = dn * 2 * (Phi(std::min(tb[b + 1], 40.0)) - Phi(tb[b]));
    chi2t += (tcnt[b] - e) * (tcnt[b] - e) / e;
  }
  CHECK(chi2t < 24.32);
}

TEST_CASE("Normals pass a Kolmogorov-Smirnov test", "[random]") {
  const std::size_t n = std::size_t(1) << 20;
  std::vector<double> z = draw({99, 5, SensorId::accel, ErrorTerm::random_walk}, n);
  std::sort(z.begin(), z.end());
  double d = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double F = Phi(z[i]);
    d = std::max(d, std::max(F - double(i) / n, double(i + 1) / n - F));
  }
  // Kolmogorov distribution: P(√n·D > 1.9495) = 0.001 (asymptotic, exact to < 1e-3 at n = 2^20).
  CHECK(std::sqrt(double(n)) * d < 1.9495);
}

TEST_CASE("Streams are uncorrelated across lags and across key components", "[random]") {
  const std::size_t n = std::size_t(1) << 18;
  const StreamKey base{314159, 2, SensorId::gyro, ErrorTerm::random_walk};
  const std::vector<double> a = draw(base, n);
  // Sample correlation of independent N(0,1) sequences has sd 1/√n; 5σ bounds.
  const double bound = 5 / std::sqrt(double(n));
  auto corr = [&](const std::vector<double>& x, const std::vector<double>& y, std::size_t lag) {
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t i = 0; i + lag < n; ++i) {
      sxy += x[i] * y[i + lag]; sxx += x[i] * x[i]; syy += y[i + lag] * y[i + lag];
    }
    return sxy / std::sqrt(sxx * syy);
  };
  for (std::size_t lag : {1u, 2u, 3u, 255u, 256u, 257u}) CHECK(std::abs(corr(a, a, lag)) < bound);
  StreamKey k = base;
  k.realization = 3;
  CHECK(std::abs(corr(a, draw(k, n), 0)) < bound);
  k = base;
  k.seed = 314160;
  CHECK(std::abs(corr(a, draw(k, n), 0)) < bound);
  k = base;
  k.sensor = SensorId::accel;
  CHECK(std::abs(corr(a, draw(k, n), 0)) < bound);
  k = base;
  k.term = ErrorTerm::white_noise;
  CHECK(std::abs(corr(a, draw(k, n), 0)) < bound);
}

TEMPLATE_TEST_CASE("fill equals repeated next, and S = float rounds the same doubles", "[random]", float, double) {
  const StreamKey k{1, 2, SensorId::accel, ErrorTerm::bias};
  NormalStream a(k), b(k), c(k);
  std::vector<TestType> fa(1000);
  a.fill(fa.data(), 3);
  a.fill(fa.data() + 3, 997);  // across a refill boundary
  for (std::size_t i = 0; i < fa.size(); ++i) {
    const TestType nb = b.next<TestType>();
    const double nc = c.next<double>();
    CHECK(fa[i] == nb);
    CHECK(nb == static_cast<TestType>(nc));
  }
  CHECK(a.position() == 1000);
  NormalStream e(k), f(k);  // next3 across refill boundaries (256 is not a multiple of 3)
  for (int i = 0; i < 400; ++i) {
    TestType x, y, z;
    e.next3<TestType>(x, y, z);
    CHECK(x == f.next<TestType>());
    CHECK(y == f.next<TestType>());
    CHECK(z == f.next<TestType>());
  }
  NormalStream d = a;  // a copy continues the same sequence independently
  CHECK(d.next<double>() == a.next<double>());
}

TEST_CASE("Pinned values guard the scheme against silent changes", "[random]") {
  // Regression pins (computed once with this implementation, not an independent reference): any
  // change of key layout, word order, tables or transform changes them. They are identical with
  // any C++ standard library because nothing in the path calls it.
  NormalStream s({2024, 3, SensorId::accel, ErrorTerm::random_walk});
  std::vector<double> v(6);
  s.fill(v.data(), v.size());
  const double pinned[6] = {-0x1.5b6d9f69e13cfp-1, -0x1.9ede0cd099059p+0, 0x1.376a850a5d426p+0,
                            0x1.7602f9579a228p-1,  0x1.25c99b79e5614p-1,  0x1.2d75f76245841p-6};
  for (int i = 0; i < 6; ++i) CHECK(v[i] == pinned[i]);
  // The first 2^16 normals (≈ 980 of them through the wedge/tail paths), summed in order.
  NormalStream t({2024, 3, SensorId::accel, ErrorTerm::random_walk});
  double a = 0, b = 0;
  for (int i = 0; i < (1 << 16); ++i) {
    const double x = t.next<double>();
    a += x;
    b += x * x;
  }
  CHECK(a == 0x1.e10091b2269d3p+5);
  CHECK(b == 0x1.fe32827c77eccp+15);
}

TEST_CASE("Same key, same numbers: 1 or 2 threads, any order", "[random]") {
  const std::size_t R = 8, n = 5000;
  const ErrorTerm terms[3] = {ErrorTerm::white_noise, ErrorTerm::random_walk, ErrorTerm::bias};
  auto job = [&](std::size_t r, std::vector<double>& out) {
    out.resize(3 * n);
    for (int t = 0; t < 3; ++t) {
      NormalStream s({77, r, SensorId::gyro, terms[t]});
      s.fill(out.data() + t * n, n);
    }
  };
  std::vector<std::vector<double>> seq(R), par(R);
  for (std::size_t r = 0; r < R; ++r) job(r, seq[r]);
  // Two threads, each taking realizations in reverse order, interleaved.
  std::thread t1([&] { for (std::size_t r = R; r-- > 0;) if (r % 2 == 0) job(r, par[r]); });
  std::thread t2([&] { for (std::size_t r = R; r-- > 0;) if (r % 2 == 1) job(r, par[r]); });
  t1.join();
  t2.join();
  for (std::size_t r = 0; r < R; ++r) {
    REQUIRE(par[r].size() == seq[r].size());
    CHECK(std::memcmp(par[r].data(), seq[r].data(), seq[r].size() * sizeof(double)) == 0);
  }
  CHECK(seq[0] != seq[1]);
}
