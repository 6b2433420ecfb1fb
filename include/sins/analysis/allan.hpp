// sins/analysis/allan.hpp — overlapping Allan deviation with confidence intervals, closed-form Allan
// variances of the sensor error terms, and the read-back of the IEEE coefficients off a curve.
//
// Definitions (IEEE Std 952-1997 Annex C; Riley, NIST SP 1065, 2008, §5.2.4): with n rate samples
// y_k of period T0 (or increments Δ_k = y_k·T0) form the "phase" θ_j = T0·Σ_{k<j} y_k,
// j = 0 … n. For a cluster of m samples, τ = m·T0, the overlapping Allan variance is
//   σ²(τ) = Σ_{j=0}^{n−2m} (θ_{j+2m} − 2θ_{j+m} + θ_j)² / (2τ²·(n − 2m + 1)).
// The mean rate is removed before the cumulative sum (σ² is invariant to it, and it keeps θ
// small so that the second differences lose no precision). One O(n) pass per τ.
// Confidence: χ² with the equivalent degrees of freedom of NIST SP 1065 Table 5 (Howe, Allan &
// Barnes 1981) for the chosen power-law noise, interval edf·σ²/χ²_{1∓(1−c)/2} (SP 1065 eq. 45;
// quantiles from distributions.hpp).
// Allocation happens here (analysis code, not the navigation step); errors return a Status.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "sins/analysis/distributions.hpp"
#include "sins/flight/status.hpp"
#include "sins/imu/units.hpp"

namespace sins {

/// Power-law noise type α of S_y(f) ∝ f^α, used for the EDF of the confidence interval. In the
/// terms of IEEE Std 952: quantisation ≈ white_pm, angle/velocity random walk = white_fm, bias
/// instability (flicker) = flicker_fm, rate random walk = random_walk_fm.
enum class AllanNoise : int { white_pm = 2, flicker_pm = 1, white_fm = 0, flicker_fm = -1, random_walk_fm = -2 };

/// Whether the samples are rates y_k [unit] or increments Δ_k = ∫y dt over a sample [unit·s].
enum class AllanInput : int { rate = 0, increment = 1 };

template <class S>
struct AllanResult {
  std::vector<std::size_t> m;        ///< cluster sizes (τ = m·T0)
  std::vector<S> tau;                ///< [s]
  std::vector<S> avar;               ///< σ²(τ) [unit²]
  std::vector<S> adev;               ///< σ(τ) [unit]
  std::vector<std::size_t> n_terms;  ///< number of second differences averaged (n − 2m + 1)
  std::vector<S> edf;                ///< equivalent degrees of freedom of σ² (NIST SP 1065 Table 5)
  std::vector<S> ci_low, ci_high;    ///< confidence interval of σ [unit]
  double confidence{0.6826894921370859};
  std::size_t size() const noexcept { return m.size(); }
};

/// Equivalent degrees of freedom of the overlapping Allan variance for n_phase = n + 1 phase
/// points and cluster m (NIST SP 1065 Table 5 / Howe, Allan & Barnes 1981), at least 1.
inline double allan_edf(std::size_t n_phase, std::size_t m_cluster, AllanNoise noise) noexcept {
  const double N = static_cast<double>(n_phase), m = static_cast<double>(m_cluster);
  double e = N - 1.0;
  switch (noise) {
    case AllanNoise::white_pm: e = (N + 1.0) * (N - 2.0 * m) / (2.0 * (N - m)); break;
    case AllanNoise::flicker_pm:
      e = std::exp(std::sqrt(std::log((N - 1.0) / (2.0 * m)) * std::log((2.0 * m + 1.0) * (N - 1.0) / 4.0)));
      break;
    case AllanNoise::white_fm:
      e = (3.0 * (N - 1.0) / (2.0 * m) - 2.0 * (N - 2.0) / N) * (4.0 * m * m / (4.0 * m * m + 5.0));
      break;
    case AllanNoise::flicker_fm:
      e = m_cluster == 1 ? 2.0 * (N - 2.0) / (2.3 * N - 4.9) : 5.0 * N * N / (4.0 * m * (N + 3.0 * m));
      break;
    case AllanNoise::random_walk_fm:
      e = (N - 2.0) / m * ((N - 1.0) * (N - 1.0) - 3.0 * m * (N - 1.0) + 4.0 * m * m) / ((N - 3.0) * (N - 3.0));
      break;
  }
  return std::isfinite(e) && e > 1.0 ? e : 1.0;
}

/// Octave-spaced clusters m = 1, 2, 4, … with m ≤ (n − 1)/2 (at least two second differences).
inline std::vector<std::size_t> allan_octave_clusters(std::size_t n) {
  std::vector<std::size_t> m;
  for (std::size_t c = 1; n >= 3 && c <= (n - 1) / 2; c *= 2) m.push_back(c);
  return m;
}

/// Log-spaced clusters, `per_decade` per decade (rounded, duplicates removed), m ≤ (n − 1)/2.
inline std::vector<std::size_t> allan_log_clusters(std::size_t n, unsigned per_decade) {
  std::vector<std::size_t> m;
  if (n < 3 || per_decade == 0) return m;
  const std::size_t mmax = (n - 1) / 2;
  for (int k = 0;; ++k) {
    const double v = std::pow(10.0, static_cast<double>(k) / per_decade);
    const auto c = static_cast<std::size_t>(std::llround(v));
    if (c > mmax) break;
    if (m.empty() || m.back() != c) m.push_back(c);
  }
  return m;
}

/// The cluster sizes nearest to the requested τ [s] (m = round(τ/T0), clamped to [1, (n−1)/2]),
/// sorted, duplicates removed. Non-finite or non-positive τ are skipped.
template <class S>
inline std::vector<std::size_t> allan_clusters_for_taus(const S* taus, std::size_t k, S dt, std::size_t n) {
  std::vector<std::size_t> m;
  if (n < 3 || !(dt > S(0))) return m;
  const std::size_t mmax = (n - 1) / 2;
  for (std::size_t i = 0; i < k; ++i) {
    const double t = static_cast<double>(taus[i]);
    if (!(std::isfinite(t) && t > 0)) continue;
    double c = std::round(t / static_cast<double>(dt));
    c = std::min(std::max(c, 1.0), static_cast<double>(mmax));
    m.push_back(static_cast<std::size_t>(c));
  }
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  return m;
}

/// Overlapping Allan deviation of n samples x[0], x[stride], … at period dt for the cluster sizes
/// `clusters` (each 1 ≤ m ≤ (n − 1)/2). Returns bad_parameter (n < 3, dt ≤ 0, a bad cluster,
/// confidence ∉ (0, 1)) or non_finite_input, leaving `out` unchanged; ok otherwise.
template <class S>
inline Status allan_deviation(const S* x, std::size_t n, std::ptrdiff_t stride, S dt,
                              const std::vector<std::size_t>& clusters, AllanResult<S>& out,
                              AllanInput input = AllanInput::rate, AllanNoise noise = AllanNoise::white_fm,
                              double confidence = 0.6826894921370859) {
  if (x == nullptr || n < 3 || stride == 0 || !(std::isfinite(dt) && dt > S(0)) ||
      !(confidence > 0.0 && confidence < 1.0))
    return Status::bad_parameter;
  for (std::size_t c : clusters)
    if (c < 1 || c > (n - 1) / 2) return Status::bad_parameter;
  // θ in units of "rate × samples": θ_j = Σ_{k<j}(y_k − ȳ); then σ² = D²/(2m²·terms).
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double v = static_cast<double>(x[static_cast<std::ptrdiff_t>(k) * stride]);
    if (!std::isfinite(v)) return Status::non_finite_input;
    mean += v;
  }
  mean /= static_cast<double>(n);
  std::vector<double> th(n + 1);
  th[0] = 0.0;
  double acc = 0.0, comp = 0.0;  // Kahan-compensated running sum
  for (std::size_t k = 0; k < n; ++k) {
    const double v = static_cast<double>(x[static_cast<std::ptrdiff_t>(k) * stride]) - mean;
    const double yv = v - comp;
    const double t = acc + yv;
    comp = (t - acc) - yv;
    acc = t;
    th[k + 1] = acc;
  }
  const double scale = input == AllanInput::increment ? 1.0 / static_cast<double>(dt) : 1.0;
  const double lo_p = 0.5 * (1.0 - confidence), hi_p = 1.0 - lo_p;

  AllanResult<S> r;
  r.confidence = confidence;
  const std::size_t K = clusters.size();
  r.m = clusters;
  r.tau.resize(K); r.avar.resize(K); r.adev.resize(K); r.n_terms.resize(K); r.edf.resize(K);
  r.ci_low.resize(K); r.ci_high.resize(K);
  const double* t = th.data();
  for (std::size_t i = 0; i < K; ++i) {
    const std::size_t m = clusters[i];
    const std::size_t terms = n - 2 * m + 1;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;  // four independent sums for instruction-level parallelism
    std::size_t j = 0;
    for (; j + 4 <= terms; j += 4) {
      const double d0 = t[j + 2 * m] - 2.0 * t[j + m] + t[j];
      const double d1 = t[j + 1 + 2 * m] - 2.0 * t[j + 1 + m] + t[j + 1];
      const double d2 = t[j + 2 + 2 * m] - 2.0 * t[j + 2 + m] + t[j + 2];
      const double d3 = t[j + 3 + 2 * m] - 2.0 * t[j + 3 + m] + t[j + 3];
      s0 += d0 * d0; s1 += d1 * d1; s2 += d2 * d2; s3 += d3 * d3;
    }
    for (; j < terms; ++j) {
      const double d = t[j + 2 * m] - 2.0 * t[j + m] + t[j];
      s0 += d * d;
    }
    const double md = static_cast<double>(m);
    const double av = (s0 + s1 + s2 + s3) * scale * scale / (2.0 * md * md * static_cast<double>(terms));
    const double edf = allan_edf(n + 1, m, noise);
    r.tau[i] = static_cast<S>(md * static_cast<double>(dt));
    r.avar[i] = static_cast<S>(av);
    r.adev[i] = static_cast<S>(std::sqrt(av));
    r.n_terms[i] = terms;
    r.edf[i] = static_cast<S>(edf);
    r.ci_low[i] = static_cast<S>(std::sqrt(edf * av / chi2_quantile(hi_p, edf)));
    r.ci_high[i] = static_cast<S>(std::sqrt(edf * av / chi2_quantile(lo_p, edf)));
    // Finite input can still overflow the squares (|x| ≳ 1e154, or S = float): refuse, never inf.
    if (!(std::isfinite(r.avar[i]) && std::isfinite(r.adev[i]))) return Status::non_finite_result;
  }
  out = std::move(r);
  return Status::ok;
}

/// Convenience: contiguous samples, octave-spaced clusters.
template <class S>
inline Status allan_deviation(const std::vector<S>& x, S dt, AllanResult<S>& out, AllanInput input = AllanInput::rate,
                              AllanNoise noise = AllanNoise::white_fm, double confidence = 0.6826894921370859) {
  return allan_deviation<S>(x.data(), x.size(), 1, dt, allan_octave_clusters(x.size()), out, input, noise, confidence);
}

// ---------------------------------------------------------------------------------------------
// Closed-form Allan variances of the model's terms (continuous-time limits; IEEE Std 952 C.1)
// ---------------------------------------------------------------------------------------------
/// Quantisation, IEEE coefficient Q [unit·s]: σ² = 3Q²/τ²  (slope −1 of σ).
template <class S> inline S allan_variance_quantization(S Q, S tau) noexcept { return S(3) * Q * Q / (tau * tau); }
/// White rate noise (angle / velocity random walk) N [unit·√s]: σ² = N²/τ  (slope −½).
template <class S> inline S allan_variance_white(S N, S tau) noexcept { return N * N / tau; }
/// Flicker bias instability B [unit]: σ² = (2 ln2/π)·B²  (slope 0).
template <class S> inline S allan_variance_flicker(S B, S tau) noexcept {
  (void)tau;
  const S f = flicker_floor_factor<S>();
  return f * f * B * B;
}
/// Rate random walk K [unit/√s]: σ² = K²τ/3  (slope +½).
template <class S> inline S allan_variance_rate_random_walk(S K, S tau) noexcept { return K * K * tau / S(3); }
/// Rate ramp R [unit/s]: σ² = R²τ²/2  (slope +1).
template <class S> inline S allan_variance_rate_ramp(S R, S tau) noexcept { return R * R * tau * tau / S(2); }
/// First-order Gauss–Markov of σ_b, T_c: σ² = (2σ_b²T_c/τ)[1 − (T_c/2τ)(3 − 4e^(−τ/T_c) + e^(−2τ/T_c))]
/// (IEEE Std 952 C.1.5, with q_c = 2σ_b²/T_c). With x = τ/T_c the bracket is O(x²), so the closed
/// form loses ≈ 9ε/x² relative; below x = 1 the Taylor series (docs/statistics.md)
///   σ²/σ_b² = Σ_{k≥3} (−1)^(k+1)·(2^k − 4)/k!·x^(k−2) = 2x/3 − x²/2 + 7x³/30 − x⁴/12 + …
/// is summed to double precision instead (alternating, decreasing terms for x < 1).
template <class S>
inline S allan_variance_gauss_markov(S sigma_b, S Tc, S tau) noexcept {
  const double x = static_cast<double>(tau) / static_cast<double>(Tc);
  const double s2 = static_cast<double>(sigma_b) * static_cast<double>(sigma_b);
  if (x < 1.0) {
    double sum = 0.0, pow2 = 4.0, fact = 2.0, xp = 1.0;  // 2^k, k!, x^(k−2) at k = 2
    for (int k = 3; k < 60; ++k) {
      pow2 *= 2.0;
      fact *= k;
      xp *= x;
      const double term = (pow2 - 4.0) / fact * xp;
      sum += (k & 1) ? term : -term;
      if (term <= 0.25 * std::numeric_limits<double>::epsilon() * std::abs(sum)) break;
    }
    return static_cast<S>(s2 * sum);
  }
  // 3 − 4e^(−x) + e^(−2x) = −4·expm1(−x) + expm1(−2x) (no cancellation of the constant 3 − 4 + 1).
  const double br = 1.0 - (-4.0 * std::expm1(-x) + std::expm1(-2.0 * x)) / (2.0 * x);
  return static_cast<S>(2.0 * s2 / x * br);
}

// ---------------------------------------------------------------------------------------------
// Read-back of the IEEE coefficients off a curve
// ---------------------------------------------------------------------------------------------
template <class S>
struct IeeeCoefficients {
  S Q{std::numeric_limits<S>::quiet_NaN()};  ///< quantisation [unit·s]: σ(√3 s) of the −1 line
  S N{std::numeric_limits<S>::quiet_NaN()};  ///< white noise density [unit·√s]: σ(1 s) of the −½ line
  S B{std::numeric_limits<S>::quiet_NaN()};  ///< bias instability [unit]: flat extremum / 0.664
  S K{std::numeric_limits<S>::quiet_NaN()};  ///< rate random walk [unit/√s]: σ(3 s) of the +½ line
  S R{std::numeric_limits<S>::quiet_NaN()};  ///< rate ramp [unit/s]: σ(√2 s) of the +1 line
  S tau_B{std::numeric_limits<S>::quiet_NaN()};  ///< τ of the flat extremum [s]
  /// Fitted σ² = c0/τ² + c1/τ + c2 + c3·τ + c4·τ² (all c ≥ 0); Q, N, K, R are read off these.
  S avar_coefficients[5]{S(0), S(0), S(0), S(0), S(0)};
};

namespace detail {
/// Solves the q×q system A·x = b (q ≤ 5; A row-major in a[5][5]) by Gaussian elimination with
/// partial pivoting: the small normal equations of read_ieee_coefficients (Gram matrices of the
/// fit's columns). False if a pivot is zero or not finite (a singular subset: the fit skips it,
/// which leaves the minimum over subsets unchanged, the smaller subset spanning the same
/// solutions). Plain loops: instantiating Eigen's ColPivHouseholderQR for the two solves took 4 s
/// of clang 14's front end in every TU that reads coefficients (-ftime-trace, the analysis profile).
inline bool solve_small_linear(double (&a)[5][5], double (&b)[5], int q, double (&x)[5]) noexcept {
  for (int c = 0; c < q; ++c) {
    int piv = c;
    for (int r = c + 1; r < q; ++r)
      if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
    if (!(std::abs(a[piv][c]) > 0.0) || !std::isfinite(a[piv][c])) return false;
    if (piv != c) {
      for (int k = 0; k < q; ++k) std::swap(a[c][k], a[piv][k]);
      std::swap(b[c], b[piv]);
    }
    for (int r = c + 1; r < q; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < q; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = q - 1; r >= 0; --r) {
    double v = b[r];
    for (int k = r + 1; k < q; ++k) v -= a[r][k] * x[k];
    x[r] = v / a[r][r];
  }
  return true;
}
}  // namespace detail

/// Reads Q, N, K, R (and B) off an Allan curve (tau ascending, adev > 0).
///  * Q, N, K, R: the non-negative weighted least-squares fit (relative residuals of σ², weights
///    edf_i — the inverse relative variance of σ̂², 2/edf — or 1 without edf; every subset of the
///    five power laws tried, the best feasible kept, which is the exact NNLS optimum) of
///    σ²(τ) = 3Q²/τ² + N²/τ + c + K²τ/3 + R²τ²/2, i.e. the IEEE slope lines −1, −½, 0, +½, +1
///    read at τ = √3, 1, —, 3, √2 s. A term the fit leaves at zero is reported as 0.
///  * B: IEEE "flat region" reading — the extremum with the smallest σ of the curve smoothed by a
///    weighted local quadratic in log–log over ±¼ decade, divided by 0.664; NaN when the
///    smoothed slope never changes sign. For a lone first-order Gauss–Markov
///    (sensor_presets.hpp convention) the extremum is its peak and this recovers the B it was
///    built from; for white + flicker/GM + random walk it is the flat minimum.
/// Points with edf[i] < min_edf are ignored when edf is given (their σ is too uncertain to
/// place an extremum).
template <class S>
inline IeeeCoefficients<S> read_ieee_coefficients(const S* tau, const S* adev, std::size_t k, const S* edf = nullptr,
                                                  S min_edf = S(0)) {
  IeeeCoefficients<S> res;
  std::vector<double> lt, ls, wt;
  for (std::size_t i = 0; i < k; ++i) {
    const double t = static_cast<double>(tau[i]), a = static_cast<double>(adev[i]);
    if (!(std::isfinite(t) && t > 0 && std::isfinite(a) && a > 0)) continue;
    if (edf && !(edf[i] >= min_edf && edf[i] > S(0))) continue;
    lt.push_back(std::log(t));
    ls.push_back(std::log(a));
    wt.push_back(edf ? static_cast<double>(edf[i]) : 1.0);
  }
  const std::size_t n = lt.size();
  if (n == 0) return res;

  // --- power-law fit, relative residuals: row i = √w_i·[τ_i^p / σ_i²], target √w_i ---
  constexpr int P = 5;
  const double pw[P] = {-2, -1, 0, 1, 2};
  using Mat5 = Eigen::Matrix<double, P, P>;
  using Vec5 = Eigen::Matrix<double, P, 1>;
  std::vector<Vec5> rows(n);
  Vec5 colscale = Vec5::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < P; ++j) rows[i][j] = std::exp(pw[j] * lt[i] - 2.0 * ls[i]);
    colscale += wt[i] * rows[i].cwiseAbs2();
  }
  colscale = colscale.cwiseSqrt();
  Mat5 G = Mat5::Zero();
  Vec5 h = Vec5::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    rows[i] = rows[i].cwiseQuotient(colscale);
    G += wt[i] * rows[i] * rows[i].transpose();
    h += wt[i] * rows[i];
  }
  double best_cost = std::numeric_limits<double>::infinity();
  Vec5 best = Vec5::Zero();
  for (int mask = 1; mask < (1 << P); ++mask) {
    int idx[P], q = 0;
    for (int j = 0; j < P; ++j)
      if (mask & (1 << j)) idx[q++] = j;
    if (static_cast<std::size_t>(q) > n) continue;
    double g[P][P], hv[P], c[P];
    for (int a = 0; a < q; ++a) {
      hv[a] = h[idx[a]];
      for (int b = 0; b < q; ++b) g[a][b] = G(idx[a], idx[b]);
    }
    if (!detail::solve_small_linear(g, hv, q, c)) continue;
    bool feasible = true;
    for (int a = 0; a < q; ++a) feasible = feasible && std::isfinite(c[a]) && c[a] >= 0.0;
    if (!feasible) continue;
    Vec5 full = Vec5::Zero();
    for (int a = 0; a < q; ++a) full[idx[a]] = c[a];
    double cost = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = rows[i].dot(full) - 1.0;
      cost += wt[i] * e * e;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = full;
    }
  }
  const Vec5 coef = best.cwiseQuotient(colscale);
  for (int j = 0; j < P; ++j) res.avar_coefficients[j] = static_cast<S>(coef[j]);
  res.Q = static_cast<S>(std::sqrt(coef[0] / 3.0));
  res.N = static_cast<S>(std::sqrt(coef[1]));
  res.K = static_cast<S>(std::sqrt(3.0 * coef[3]));
  res.R = static_cast<S>(std::sqrt(2.0 * coef[4]));

  // --- flat-region extremum of the smoothed curve ---
  // Local weighted quadratic ls ≈ a + b·u + c·u², u = lt − lt_i, over |u| ≤ ¼ decade.
  const double half = 0.25 * std::log(10.0);
  std::vector<double> sv(n), sd(n), sc(n);
  std::vector<char> okv(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double A[P][P] = {}, y[P] = {}, c[P] = {};
    int cnt = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double u = lt[j] - lt[i];
      if (std::abs(u) > half) continue;
      const double f[3] = {1.0, u, u * u};
      for (int r = 0; r < 3; ++r) {
        for (int m = 0; m < 3; ++m) A[r][m] += wt[j] * f[r] * f[m];
        y[r] += wt[j] * ls[j] * f[r];
      }
      ++cnt;
    }
    if (cnt < 3) continue;
    if (!detail::solve_small_linear(A, y, 3, c)) continue;
    if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]))) continue;
    sv[i] = c[0];
    sd[i] = c[1];
    sc[i] = c[2];
    okv[i] = 1;
  }
  double best_ls = std::numeric_limits<double>::infinity(), best_lt = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!okv[i] || !okv[i + 1]) continue;
    if (!((sd[i] < 0 && sd[i + 1] >= 0) || (sd[i] > 0 && sd[i + 1] <= 0))) continue;
    // Zero of the smoothed slope by linear interpolation, value from the nearer local quadratic.
    const double f = sd[i] / (sd[i] - sd[i + 1]);
    const double x = lt[i] + f * (lt[i + 1] - lt[i]);
    const std::size_t j = f < 0.5 ? i : i + 1;
    const double u = x - lt[j];
    const double v = sv[j] + sd[j] * u + sc[j] * u * u;
    if (v < best_ls) {
      best_ls = v;
      best_lt = x;
    }
  }
  if (std::isfinite(best_ls)) {
    res.B = static_cast<S>(std::exp(best_ls) / flicker_floor_factor<double>());
    res.tau_B = static_cast<S>(std::exp(best_lt));
  }
  return res;
}

/// The same on an AllanResult, weighting by its EDF and ignoring points with edf < min_edf.
template <class S>
inline IeeeCoefficients<S> read_ieee_coefficients(const AllanResult<S>& r, S min_edf = S(30)) {
  return read_ieee_coefficients<S>(r.tau.data(), r.adev.data(), r.size(), r.edf.data(), min_edf);
}

}  // namespace sins
