// sins/imu/random.hpp — reproducible, counter-based streams of standard normal numbers.
//
// Scheme (docs/random_streams.md has the full description and the reasons):
//   * Uniform bits: Philox4x32-10 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as easy
//     as 1, 2, 3", SC'11), a counter-based generator: block b of a stream is the 10-round
//     bijection of a 128-bit counter under a 64-bit key, so any stream is a pure function of its
//     key and nothing is shared between streams or threads.
//       key     = master seed (64 bits)
//       counter = [ block bits 0–31 | block bits 32–47, term << 16, sensor << 24, aux << 31 |
//                   realization bits 0–31 | realization bits 32–63 ]
//     The map (seed, realization, sensor, term, block) → (key, counter) is injective, so two
//     different (seed, realization, sensor, term) never share a Philox block.
//     Each block gives two 64-bit words, w[2b] = out0 | out1 << 32, w[2b+1] = out2 | out3 << 32.
//   * Normal transform: a 256-layer ziggurat (Marsaglia & Tsang, J. Stat. Softw. 5(8), 2000)
//     whose tables are generated at compile time (constexpr) from r and v below with our own
//     exp/log/sqrt, so the numbers do not depend on the standard library. Normal j of a stream is
//     made from main word j alone (layer = bits 0–7, sign = bit 8, magnitude = bits 11–63); only
//     when that word falls outside its layer's rectangle (≈1.5 % of draws) are further words
//     taken, in order, from the stream's auxiliary sequence (aux = 1 in the counter).
//     The fast path is one multiply, so it is exact IEEE arithmetic; the rare wedge and tail
//     paths use detail::exp_portable / log_portable (< 3 ulp, pure + − × ÷ and comparisons).
//   * Normals are produced in blocks of NormalStream::block_size = 256 doubles into a
//     fixed-size std::array (no heap); next<float>() rounds the same double to float, so float
//     and double runs see the same draws.
// Bit-identity holds whatever the thread count, run order or C++ standard library. Across
// instruction sets it additionally needs the compiler not to fuse a·b + c into an FMA (GCC's
// default on FMA targets); build with -ffp-contract=off there (baseline x86-64 has no FMA).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "sins/flight/config.hpp"

#if defined(__GNUC__) || defined(__clang__)
#define SINS_LIKELY(x) __builtin_expect(!!(x), 1)
#else
#define SINS_LIKELY(x) (x)
#endif

namespace sins {

template <int W> class NormalLanes;  // random_lanes.hpp: W streams drawn in SIMD lanes

/// Which sensor triad a random stream belongs to (part of the stream key).
/// `initial` keys the initial-condition draws (analysis/initial_errors.hpp), not a sensor;
/// `gnss` the simulated GNSS receiver's errors (analysis/gnss_simulation.hpp).
/// `vehicle` the closed-loop ascent's vehicle dispersions (analysis/closed_loop.hpp).
enum class SensorId : std::uint32_t { gyro = 0, accel = 1, initial = 2, gnss = 3, vehicle = 4 };

/// Which error term a random stream drives (part of the stream key). Values < 256.
enum class ErrorTerm : std::uint32_t {
  bias = 0,          ///< turn-on bias b_S, 3 normals per run (seed eq. 9)
  white_noise = 1,   ///< white sequence, 3 normals per sample
  random_walk = 2,   ///< random-walk increments, 3 normals per sample (seed eq. 10)
  gauss_markov = 3,  ///< bias instability: 3 normals for the stationary start, then 3 per sample
  scale_factor = 4,  ///< per-run scale-factor errors, 3 normals per run
  misalignment = 5,  ///< per-run misalignment off-diagonals, 6 normals per run
  // Initial-condition streams (sensor = SensorId::initial), 3 normals per run each (1 for azimuth):
  init_attitude = 6,  ///< φ_B(0) per base axis
  init_velocity = 7,  ///< δV_B(0) per base axis
  init_position = 8,  ///< δR_B(0) per base axis
  init_azimuth = 9,   ///< optical azimuth reference error of the pad alignment
  // GNSS streams (sensor = SensorId::gnss, analysis/gnss_simulation.hpp), N/E/D per fix i:
  gnss_position_white = 10,  ///< white position error: normals 3i … 3i+2
  gnss_velocity_white = 11,  ///< white velocity error: normals 3i … 3i+2
  gnss_position_gm = 12,     ///< Gauss–Markov position error: 3 for the stationary start, then 3(i+1) … 3(i+1)+2
  // Vehicle dispersions (sensor = SensorId::vehicle, analysis/closed_loop.hpp), 3 normals per run each:
  vehicle_thrust = 13,    ///< stage 1, stage 2 thrust (third unused)
  vehicle_isp = 14,       ///< stage 1, stage 2 specific impulse (third unused)
  vehicle_mass = 15,      ///< payload mass (first; the others unused)
  vehicle_attitude = 16,  ///< lift-off attitude per base axis
  // The gyro's g-sensitivity (sensor_model.hpp), appended so that no other stream's key changes:
  g_sensitivity = 17,  ///< per-run elements of G, 9 normals per run (row-major)
};

/// Identity of one stream: every draw of the whole study is the k-th normal of exactly one key.
struct StreamKey {
  std::uint64_t seed{0};         ///< master seed of the study
  std::uint64_t realization{0};  ///< Monte Carlo realization index
  SensorId sensor{SensorId::gyro};
  ErrorTerm term{ErrorTerm::bias};
};

namespace detail {

// ---------------------------------------------------------------------------------------------
// Portable elementary functions (double). Only + − × ÷, comparisons and exact scalings by powers
// of two, so the result is the same on every IEEE-754 implementation (given no FMA contraction).
// All are constexpr so that the ziggurat tables below are built by the compiler.
// ---------------------------------------------------------------------------------------------

/// x · 2^n for integer n, by exact multiplications with powers of two (binary decomposition).
constexpr double scale_by_pow2(double x, int n) noexcept {
  constexpr double up[] = {0x1p512, 0x1p256, 0x1p128, 0x1p64, 0x1p32, 0x1p16, 0x1p8, 0x1p4, 0x1p2, 0x1p1};
  constexpr double dn[] = {0x1p-512, 0x1p-256, 0x1p-128, 0x1p-64, 0x1p-32,
                           0x1p-16,  0x1p-8,   0x1p-4,   0x1p-2,  0x1p-1};
  constexpr int pw[] = {512, 256, 128, 64, 32, 16, 8, 4, 2, 1};
  if (n > 0) {
    while (n >= 1024) { x *= up[0]; n -= 512; }
    for (int j = 0; j < 10; ++j)
      if (n >= pw[j]) { x *= up[j]; n -= pw[j]; }
  } else if (n < 0) {
    n = -n;
    while (n >= 1024) { x *= dn[0]; n -= 512; }
    for (int j = 0; j < 10; ++j)
      if (n >= pw[j]) { x *= dn[j]; n -= pw[j]; }
  }
  return x;
}

// ln 2 split for Cody–Waite reduction (fdlibm's ln2_hi has 21 trailing zero bits, so n·ln2_hi is
// exact for |n| < 2^21).
inline constexpr double kLn2Hi = 6.93147180369123816490e-01;
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;
inline constexpr double kLog2e = 1.44269504088896338700e+00;

/// e^x, error < 3 ulp of the result where it is normal, measured against long double: at most
/// 2.18 ulp over 2·10⁷ uniform x in [−708, 709.7] (1.50 where the result is just below a power of
/// two); tests/cpp/imu/test_random.cpp checks ≤ 3 ulp on its 7·10⁴ arguments (worst 2.03). Reduction
/// x = n·ln2 + r, |r| ≤ ln2/2, then the Taylor series of e^r to degree 13 (truncation
/// r^14/14! < 5e-18 < ulp/20).
constexpr double exp_portable(double x) noexcept {
  if (x != x) return x;
  if (x > 709.782712893384) return std::numeric_limits<double>::infinity();
  if (x < -745.1332191019412) return 0.0;
  const double t = x * kLog2e;
  const long long n = static_cast<long long>(t >= 0.0 ? t + 0.5 : t - 0.5);
  const double dn = static_cast<double>(n);
  const double r = (x - dn * kLn2Hi) - dn * kLn2Lo;
  // Σ r^k/k!, k = 0..13, in Estrin's scheme (pairs, then r², r⁴, r⁸): a dependency chain of
  // 5 multiply–adds instead of Horner's 13, same accuracy class (< 3 ulp, tested).
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double q0 = 1.0 + r, q1 = 0.5 + r * (1.0 / 6.0), q2 = 1.0 / 24.0 + r * (1.0 / 120.0),
               q3 = 1.0 / 720.0 + r * (1.0 / 5040.0), q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0),
               q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0), q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
  const double s0 = q0 + r2 * q1, s1 = q2 + r2 * q3, s2 = q4 + r2 * q5;
  const double t0 = s0 + r4 * s1, t1 = s2 + r4 * q6;
  const double p = t0 + r8 * t1;
#if defined(__GNUC__) || defined(__clang__)
  // At run time build 2^n from its bit pattern (exact, identical to the loop) when it is normal.
  if (!__builtin_is_constant_evaluated() && n >= -1022 && n <= 1023) {
    const std::uint64_t bits = static_cast<std::uint64_t>(n + 1023) << 52;
    return p * __builtin_bit_cast(double, bits);
  }
#endif
  return scale_by_pow2(p, static_cast<int>(n));
}

/// e^x − 1 without cancellation for small |x| (Taylor to degree 14 for |x| < ln2/2, truncation
/// < x^15/15! < 1e-19 relative), e^x − 1 otherwise.
constexpr double expm1_portable(double x) noexcept {
  if (!(x > -0.34657359027997264 && x < 0.34657359027997264)) return exp_portable(x) - 1.0;
  double p = 1.0 / 87178291200.0;  // 1/14!
  p = p * x + 1.0 / 6227020800.0;
  p = p * x + 1.0 / 479001600.0;
  p = p * x + 1.0 / 39916800.0;
  p = p * x + 1.0 / 3628800.0;
  p = p * x + 1.0 / 362880.0;
  p = p * x + 1.0 / 40320.0;
  p = p * x + 1.0 / 5040.0;
  p = p * x + 1.0 / 720.0;
  p = p * x + 1.0 / 120.0;
  p = p * x + 1.0 / 24.0;
  p = p * x + 1.0 / 6.0;
  p = p * x + 0.5;
  p = p * x + 1.0;
  return p * x;
}

/// ln x for x ≥ DBL_MIN (normal numbers), error < 3 ulp of the result, measured against long
/// double: at most 2.90 ulp over 2·10⁷ uniform x in [½, 2), 2.97 over 2.6·10⁷ x whose ln lies just
/// below a power of two (the worst place: a relative error weighs most in ulps there); counting
/// roundings (m + 1, the division, p's last addition, 2s·p, the sum with e·ln2) allows up to ≈ 4.
/// tests/cpp/imu/test_random.cpp checks ≤ 3 ulp on its 2.4·10⁵ arguments (worst 2.90).
/// x = m·2^e with m ∈ [√½, √2), then ln m = 2·atanh(s), s = (m−1)/(m+1), |s| ≤ 0.1716, series
/// to s^23 (truncation < 3e-21).
constexpr double log_portable(double x) noexcept {
  if (x != x || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  constexpr double up[] = {0x1p512, 0x1p256, 0x1p128, 0x1p64, 0x1p32, 0x1p16, 0x1p8, 0x1p4, 0x1p2, 0x1p1};
  constexpr double dn[] = {0x1p-512, 0x1p-256, 0x1p-128, 0x1p-64, 0x1p-32,
                           0x1p-16,  0x1p-8,   0x1p-4,   0x1p-2,  0x1p-1};
  constexpr int pw[] = {512, 256, 128, 64, 32, 16, 8, 4, 2, 1};
  double m = x;
  int e = 0;
  for (int j = 0; j < 10; ++j)
    if (m >= up[j]) { m *= dn[j]; e += pw[j]; }  // now m < 2
  for (int j = 0; j < 10; ++j)
    if (m < dn[j]) { m *= up[j]; e -= pw[j]; }   // now m ≥ 1/2
  if (m < 0.70710678118654752440) { m *= 2.0; --e; }
  if (m >= 1.41421356237309504880) { m *= 0.5; ++e; }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  double p = 1.0 / 23.0;
  p = p * s2 + 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  p = p * s2 + 1.0;
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (2.0 * s * p + de * kLn2Lo);
}

/// √x by Newton's iteration (compile-time table generation only; at run time use std::sqrt,
/// which IEEE-754 requires to be correctly rounded and is therefore portable).
constexpr double sqrt_newton(double x) noexcept {
  if (!(x > 0.0)) return x == 0.0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
  double y = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 200; ++i) {
    const double ny = 0.5 * (y + x / y);
    if (ny >= y) break;  // monotone decrease from above until round-off
    y = ny;
  }
  return y;
}

// ---------------------------------------------------------------------------------------------
// Ziggurat tables, 256 layers of equal area v under f(x) = exp(−x²/2), x ≥ 0.
//   layer 0: the base strip [0, x0] × [0, f(r)] (x0 = v/f(r)) plus the tail x > r;
//   layer i = 1..255: [0, x_i] × [f(x_i), f(x_{i+1})], x_1 = r, x_{i+1} = f⁻¹(f(x_i) + v/x_i),
//   x_256 = 0. r is the root of the closure condition x_255·(1 − f(x_255)) = v; r and v were
//   computed offline (docs/random_streams.md) and agree with Marsaglia & Tsang (2000);
//   tests/cpp/imu/test_random.cpp re-checks v = r·f(r) + √(π/2)·erfc(r/√2) and the closure.
// ---------------------------------------------------------------------------------------------
inline constexpr int kZigLayers = 256;
inline constexpr double kZigR = 3.6541528853610088;
inline constexpr double kZigV = 4.928673233974658e-3;

struct ZigguratTables {
  double x[kZigLayers + 1]{};         ///< right edges x_0 … x_256 (x_256 = 0)
  double f[kZigLayers + 1]{};         ///< f(x_i) (f_0 = f(r), f_256 = 1)
  double w[kZigLayers]{};             ///< x_i · 2^-53: magnitude = (53-bit integer) · w_i
  double ws[2 * kZigLayers]{};        ///< w with the sign folded in: ws[i + 256·s] = (−1)^s · w_i
  std::uint64_t k[kZigLayers]{};      ///< ⌊2^53 · x_{i+1}/x_i⌋: below it the point is in the rectangle
  // The wedge squeeze of layer i ≥ 1 (ziggurat_wedge_accept): the chord through (x_{i+1}, f_{i+1})
  // and (x_i, f_i), c(x) = f_i + (x_i − x)·s_i, and the band [c + lo_i, c + hi_i] that holds f.
  double s[kZigLayers]{};             ///< chord slope (f_{i+1} − f_i)/(x_i − x_{i+1}) > 0
  double lo[kZigLayers]{};            ///< f − c ≥ lo_i on the layer (≤ 0)
  double hi[kZigLayers]{};            ///< f − c ≤ hi_i on the layer (≥ 0)
  double alo[kZigLayers]{};           ///< f_i + x_i·s_i + lo_i: the band's lower edge is alo_i − x·s_i
  double ahi[kZigLayers]{};           ///< f_i + x_i·s_i + hi_i: its upper edge is ahi_i − x·s_i
};

/// |f''(t)| = |t² − 1|·e^{−t²/2}, the curvature bound of the squeeze.
constexpr double ziggurat_abs_f2(double t) noexcept {
  const double q = t * t - 1.0;
  return (q < 0.0 ? -q : q) * exp_portable(-0.5 * t * t);
}

constexpr ZigguratTables make_ziggurat_tables() noexcept {
  ZigguratTables t{};
  const double fr = exp_portable(-0.5 * kZigR * kZigR);
  t.x[0] = kZigV / fr;
  t.f[0] = fr;
  t.x[1] = kZigR;
  t.f[1] = fr;
  for (int i = 1; i < kZigLayers - 1; ++i) {
    const double y = t.f[i] + kZigV / t.x[i];
    t.x[i + 1] = sqrt_newton(-2.0 * log_portable(y));
    t.f[i + 1] = exp_portable(-0.5 * t.x[i + 1] * t.x[i + 1]);
  }
  t.x[kZigLayers] = 0.0;
  t.f[kZigLayers] = 1.0;
  for (int i = 0; i < kZigLayers; ++i) {
    t.w[i] = t.x[i] * 0x1p-53;
    t.ws[i] = t.w[i];
    t.ws[i + kZigLayers] = -t.w[i];
    t.k[i] = static_cast<std::uint64_t>(t.x[i + 1] / t.x[i] * 0x1p53);
  }
  // Linear interpolation's error on [a, b] (a = x_{i+1}, b = x_i): f(x) − c(x) = f''(ξ)/2 ·
  // (x − a)(x − b), so |f − c| ≤ (b − a)²/8 · max|f''| and f − c has the sign of −f''. |f''| falls
  // on [0, 1] and rises to its maximum at √3 on [1, ∞), so its maximum on [a, b] is at an end or
  // at √3. f is concave below 1 (f ≥ c: lo = 0) and convex above (f ≤ c: hi = 0). Each side is
  // widened by delta = 2^-43 ≈ 1.1e-13, which covers every rounding between
  // the exact band and the computed comparison: exp_portable's < 3 ulp in f and in the tabulated
  // f_i, f_{i+1}; the rounding of −x²/2 (≤ 6.7·2^-53 in the exponent); x's ulp-level excursion
  // below x_{i+1} (u ≥ k_i, k_i rounded down); and the band's edges evaluated as alo_i − x·s_i
  // (the constant part summed here, f_i + x_i·s_i ≤ 1.22: a few ulp of 2 and two roundings at run
  // time), ≲ 1e-14 in all: a factor > 10.
  constexpr double delta = 0x1p-43;
  for (int i = 1; i < kZigLayers; ++i) {
    const double a = t.x[i + 1], b = t.x[i];
    t.s[i] = (t.f[i + 1] - t.f[i]) / (b - a);
    double m = ziggurat_abs_f2(a) > ziggurat_abs_f2(b) ? ziggurat_abs_f2(a) : ziggurat_abs_f2(b);
    constexpr double root3 = 1.7320508075688772;
    if (a < root3 && root3 < b && ziggurat_abs_f2(root3) > m) m = ziggurat_abs_f2(root3);
    const double bound = (b - a) * (b - a) * 0.125 * m * (1.0 + 0x1p-40);
    t.lo[i] = -((b > 1.0 ? bound : 0.0) + delta);
    t.hi[i] = (a < 1.0 ? bound : 0.0) + delta;
    t.alo[i] = t.f[i] + t.x[i] * t.s[i] + t.lo[i];
    t.ahi[i] = t.f[i] + t.x[i] * t.s[i] + t.hi[i];
  }
  return t;
}

inline constexpr ZigguratTables kZiggurat = make_ziggurat_tables();

/// The wedge test of layer i ≥ 1 for a point (x, y) of its box: `y < exp_portable(−x²/2)`, the
/// same answer bit for bit, without the exponential when y is outside the band [c + lo_i, c + hi_i]
/// around the chord that holds f (make_ziggurat_tables; ≈ 93 % of wedge tests, docs/
/// random_streams.md). This shortens the slow path's dependency chain; no normal changes.
SINS_ALWAYS_INLINE constexpr bool ziggurat_wedge_accept(unsigned i, double x, double y) noexcept {
  const ZigguratTables& z = kZiggurat;
  const double xs = x * z.s[i];  // the edges c(x) + lo_i, c(x) + hi_i in two operations each
  if (y < z.alo[i] - xs) return true;
  if (!(y < z.ahi[i] - xs)) return false;
  return y < exp_portable(-0.5 * x * x);
}

// ---------------------------------------------------------------------------------------------
// Philox4x32-10 (Salmon et al. 2011; constants from Random123).
// ---------------------------------------------------------------------------------------------
inline constexpr std::uint32_t kPhiloxM0 = 0xD2511F53u;
inline constexpr std::uint32_t kPhiloxM1 = 0xCD9E8D57u;
inline constexpr std::uint32_t kPhiloxW0 = 0x9E3779B9u;
inline constexpr std::uint32_t kPhiloxW1 = 0xBB67AE85u;

/// One Philox4x32-10 block: counter c (4 words), key k (2 words) → 4 words.
constexpr std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> c,
                                                     std::array<std::uint32_t, 2> k) noexcept {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += kPhiloxW0;
      k[1] += kPhiloxW1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(kPhiloxM0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(kPhiloxM1) * c[2];
    c = {static_cast<std::uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<std::uint32_t>(p1),
         static_cast<std::uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<std::uint32_t>(p0)};
  }
  return c;
}

}  // namespace detail

/// A stream of standard normal numbers N(0, 1) identified by a StreamKey. Trivially copyable,
/// fixed size (≈ 2.1 kB), never allocates, every member noexcept. A copy continues the same
/// sequence independently.
class NormalStream {
 public:
  static constexpr std::size_t block_size = 256;  ///< normals generated per refill

  explicit NormalStream(const StreamKey& key) noexcept
      : key_(key),
        k0_(static_cast<std::uint32_t>(key.seed)),
        k1_(static_cast<std::uint32_t>(key.seed >> 32)),
        tag_(((static_cast<std::uint32_t>(key.term) & 0xFFu) << 16) |
             ((static_cast<std::uint32_t>(key.sensor) & 0x7Fu) << 24)),
        c2_(static_cast<std::uint32_t>(key.realization)),
        c3_(static_cast<std::uint32_t>(key.realization >> 32)) {}

  /// Next normal, rounded to S (the same double for every S).
  template <class S>
  SINS_ALWAYS_INLINE S next() noexcept {
    if (pos_ == block_size) refill();
    return static_cast<S>(buf_[pos_++]);
  }

  /// The next three normals (one per axis); identical to three calls of next<S>().
  template <class S>
  SINS_ALWAYS_INLINE void next3(S& a, S& b, S& c) noexcept {
    if (pos_ + 3 <= block_size) {
      a = static_cast<S>(buf_[pos_]);
      b = static_cast<S>(buf_[pos_ + 1]);
      c = static_cast<S>(buf_[pos_ + 2]);
      pos_ += 3;
    } else {
      a = next<S>();
      b = next<S>();
      c = next<S>();
    }
  }

  /// The next n normals into out[0 … n−1]; identical to n calls of next<S>().
  template <class S>
  void fill(S* out, std::size_t n) noexcept {
    while (n > 0) {
      if (pos_ == block_size) refill();
      std::size_t take = block_size - pos_;
      if (take > n) take = n;
      for (std::size_t j = 0; j < take; ++j) out[j] = static_cast<S>(buf_[pos_ + j]);
      pos_ += take;
      out += take;
      n -= take;
    }
  }

  /// The next n normals (n ≤ block_size) as a pointer into the buffer, consumed, if they are
  /// contiguous there (refilling first when the buffer is used up); nullptr and nothing consumed
  /// if they straddle a refill. The values are those of n calls of next<double>().
  SINS_ALWAYS_INLINE const double* take(std::size_t n) noexcept {
    if (pos_ == block_size) refill();
    if (pos_ + n > block_size) return nullptr;
    const double* p = buf_.data() + pos_;
    pos_ += n;
    return p;
  }

  const StreamKey& key() const noexcept { return key_; }
  /// Number of normals delivered so far.
  std::uint64_t position() const noexcept { return block_ * 2u - (block_size - pos_); }

  /// Main word j of the stream (j = 0, 1, …), as defined in the header comment. For tests.
  static std::uint64_t main_word(const StreamKey& key, std::uint64_t j) noexcept {
    NormalStream s(key);
    return s.word(j >> 1, false)[j & 1u];
  }

 private:
  // The two 64-bit words of Philox block `b` of the main (aux = false) or auxiliary sequence.
  SINS_ALWAYS_INLINE std::array<std::uint64_t, 2> word(std::uint64_t b, bool aux) const noexcept {
    const std::array<std::uint32_t, 4> c{static_cast<std::uint32_t>(b),
                                         tag_ | static_cast<std::uint32_t>((b >> 32) & 0xFFFFu) |
                                             (aux ? 0x80000000u : 0u),
                                         c2_, c3_};
    const std::array<std::uint32_t, 4> o = detail::philox4x32_10(c, {k0_, k1_});
    return {static_cast<std::uint64_t>(o[0]) | (static_cast<std::uint64_t>(o[1]) << 32),
            static_cast<std::uint64_t>(o[2]) | (static_cast<std::uint64_t>(o[3]) << 32)};
  }

  // Auxiliary words in order, generated 8 blocks (16 words) at a time by fill(*this): refill_aux
  // (ScalarAuxFill), or the lane refill's vector form of it (random_lanes.hpp), same words.
  template <class AuxFill>
  SINS_ALWAYS_INLINE std::uint64_t next_aux_word(const AuxFill& fill) noexcept {
    if (aux_pos_ == aux_words) fill(*this);
    return aux_buf_[aux_pos_++];
  }

  struct ScalarAuxFill {
    SINS_ALWAYS_INLINE void operator()(NormalStream& s) const noexcept { s.refill_aux(); }
  };

#if defined(__GNUC__) || defined(__clang__)
  __attribute__((noinline))
#endif
  void refill_aux() noexcept {
    for (std::size_t j = 0; j < aux_words / 2; ++j) {
      const std::array<std::uint64_t, 2> w = word(aux_block_ + j, true);
      aux_buf_[2 * j] = w[0];
      aux_buf_[2 * j + 1] = w[1];
    }
    aux_block_ += aux_words / 2;
    aux_pos_ = 0;
  }

  // Generates main words for blocks [block_, block_ + block_size/2) in a loop the compiler can
  // vectorise (lanes differ only in c0 and, at 2^32 boundaries, c1), then runs the ziggurat.
  void refill() noexcept {
    constexpr std::size_t nb = block_size / 2;
    std::uint64_t words[block_size];
    std::uint32_t c0[nb], c1[nb], c2[nb], c3[nb];
    for (std::size_t j = 0; j < nb; ++j) {
      const std::uint64_t b = block_ + j;
      c0[j] = static_cast<std::uint32_t>(b);
      c1[j] = tag_ | static_cast<std::uint32_t>((b >> 32) & 0xFFFFu);
      c2[j] = c2_;
      c3[j] = c3_;
    }
    std::uint32_t k0 = k0_, k1 = k1_;
    for (int round = 0; round < 10; ++round) {
      if (round > 0) {
        k0 += detail::kPhiloxW0;
        k1 += detail::kPhiloxW1;
      }
      for (std::size_t j = 0; j < nb; ++j) {
        const std::uint64_t p0 = static_cast<std::uint64_t>(detail::kPhiloxM0) * c0[j];
        const std::uint64_t p1 = static_cast<std::uint64_t>(detail::kPhiloxM1) * c2[j];
        const std::uint32_t n0 = static_cast<std::uint32_t>(p1 >> 32) ^ c1[j] ^ k0;
        const std::uint32_t n2 = static_cast<std::uint32_t>(p0 >> 32) ^ c3[j] ^ k1;
        c1[j] = static_cast<std::uint32_t>(p1);
        c3[j] = static_cast<std::uint32_t>(p0);
        c0[j] = n0;
        c2[j] = n2;
      }
    }
    for (std::size_t j = 0; j < nb; ++j) {
      words[2 * j] = static_cast<std::uint64_t>(c0[j]) | (static_cast<std::uint64_t>(c1[j]) << 32);
      words[2 * j + 1] = static_cast<std::uint64_t>(c2[j]) | (static_cast<std::uint64_t>(c3[j]) << 32);
    }
    block_ += nb;

    // The ziggurat in two passes: (1) the fast path for every word, branch-free so that it
    // vectorises (under the lane kernel's AVX2/AVX-512 targets as well); (2) the ≈1.5 % of words
    // outside their layer's rectangle redone by the scalar slow path, in order (it consumes the
    // auxiliary sequence in that order), so every normal has the bits of the one-pass loop.
    // Layer i = bits 0–7, sign = bit 8 (folded into the table ws), magnitude u = bits 11–63.
    const detail::ZigguratTables& z = detail::kZiggurat;
    std::uint8_t slow[block_size];  // 1 where the word is outside its layer's rectangle
    double* const out = buf_.data();
    for (std::size_t j = 0; j < block_size; ++j) {
      const std::uint64_t w = words[j];
      const std::uint64_t u = w >> 11;
      // double(u) for u < 2^53, exactly, from its 32-bit halves (2^52 + lo and 2^84 + hi·2^32 by
      // their bit patterns; both differences and the sum are exact): no int64 → double
      // conversion instruction, which AVX2 lacks.
      const double lo = __builtin_bit_cast(double, (u & 0xFFFFFFFFu) | 0x4330000000000000u) - 0x1p52;
      const double hi = __builtin_bit_cast(double, (u >> 32) | 0x4530000000000000u) - 0x1p84;
      out[j] = (hi + lo) * z.ws[w & 0x1FFu];
      slow[j] = static_cast<std::uint8_t>(u >= z.k[w & 0xFFu]);
    }
    for (std::size_t c = 0; c < block_size; c += 8) {  // 8 flags at a time, in order
      std::uint64_t m = 0;
      for (std::size_t b = 0; b < 8; ++b) m |= static_cast<std::uint64_t>(slow[c + b]) << (8 * b);
      while (m != 0) {
        const std::size_t j = c + static_cast<std::size_t>(count_trailing_zeros(m) / 8);
        m &= m - 1;  // flags are 0/1 bytes: this clears flag j
        const std::uint64_t w = words[j];
        buf_[j] = with_sign_bit8(slow_path(static_cast<unsigned>(w & 0xFFu), w >> 11), w);
      }
    }
    pos_ = 0;
  }

  // ±z by bit 8 of the word w (1: negative), the sign bit set by an xor: the same double as
  // z·(−1)^bit8, without GCC's branch on that random bit (which can only be guessed half the time).
  static SINS_ALWAYS_INLINE double with_sign_bit8(double z, std::uint64_t w) noexcept {
    return __builtin_bit_cast(double, __builtin_bit_cast(std::uint64_t, z) ^ ((w & 0x100u) << 55));
  }

  static int count_trailing_zeros(std::uint64_t m) noexcept {  // m ≠ 0
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(m);
#else
    int n = 0;
    while (!(m & 1u)) {
      m >>= 1;
      ++n;
    }
    return n;
#endif
  }

  // Outside the rectangle of layer i: wedge test (i ≥ 1) or tail (i = 0); on rejection a fresh
  // (layer, magnitude) pair is drawn from the auxiliary sequence. Returns |z|.
#if defined(__GNUC__) || defined(__clang__)
  __attribute__((noinline))
#endif
  double slow_path(unsigned i, std::uint64_t u) noexcept { return slow_path_inline(i, u, ScalarAuxFill{}); }

  // The same, inlined into its caller (the lane refill, random_lanes.hpp: compiled for the lane
  // target there, with no call in its loop), the auxiliary words made by `fill`.
  template <class AuxFill>
  SINS_ALWAYS_INLINE double slow_path_inline(unsigned i, std::uint64_t u, const AuxFill& fill) noexcept {
    const detail::ZigguratTables& z = detail::kZiggurat;
    for (;;) {
      const double x = static_cast<double>(static_cast<std::int64_t>(u)) * z.w[i];
      if (i == 0) {
        if (x < detail::kZigR) return x;  // base rectangle (only reached through ⌊·⌋ in k_0)
        // Tail beyond r (Marsaglia 1964): t = −ln(U1)/r, y = −ln(U2), accept if 2y > t².
        for (;;) {
          const double u1 = static_cast<double>(static_cast<std::int64_t>((next_aux_word(fill) >> 11) + 1)) * 0x1p-53;
          const double u2 = static_cast<double>(static_cast<std::int64_t>((next_aux_word(fill) >> 11) + 1)) * 0x1p-53;
          const double t = -detail::log_portable(u1) / detail::kZigR;
          const double y = -detail::log_portable(u2);
          if (y + y > t * t) return detail::kZigR + t;
        }
      }
      // Wedge of layer i: accept (x, y) with y uniform in [f(x_i), f(x_{i+1})] if y < f(x).
      const double uy = static_cast<double>(static_cast<std::int64_t>(next_aux_word(fill) >> 11)) * 0x1p-53;
      const double y = z.f[i] + uy * (z.f[i + 1] - z.f[i]);
      if (detail::ziggurat_wedge_accept(i, x, y)) return x;
      // Rejected: a fresh (layer, magnitude) from the auxiliary sequence.
      const std::uint64_t w = next_aux_word(fill);
      i = static_cast<unsigned>(w & 0xFFu);
      u = w >> 11;
      if (u < z.k[i]) return static_cast<double>(static_cast<std::int64_t>(u)) * z.w[i];
    }
  }

  template <int W> friend class NormalLanes;

  StreamKey key_;
  std::uint32_t k0_, k1_;      // Philox key = seed
  std::uint32_t tag_;          // term and sensor bits of counter word 1
  std::uint32_t c2_, c3_;      // realization
  std::uint64_t block_{0};     // next main block
  static constexpr std::size_t aux_words = 16;
  std::uint64_t aux_block_{0}; // next auxiliary block
  std::size_t aux_pos_{aux_words};
  std::array<std::uint64_t, aux_words> aux_buf_{};
  std::size_t pos_{block_size};
  std::array<double, block_size> buf_{};
};

}  // namespace sins
