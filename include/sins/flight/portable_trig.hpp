// sins/flight/portable_trig.hpp — sin, cos and atan2 built from + − × ÷ and comparisons only, so
// that every per-step path (mechanization, Monte Carlo kernel) gives the same bits on every
// IEEE-754 platform and C library (the libm sin/cos/atan2 differ in their last bits between
// glibc, musl, MSVC, ...; std::sqrt is kept: IEEE-754 requires it correctly rounded). Same idea as
// the portable exp/log of sins/imu/random.hpp. Requires no FMA contraction (-ffp-contract=off in
// our builds; a contracting build is still deterministic on its own platform).
//
// sin/cos (docs/portable_trig.md): Cody–Waite reduction x = k·π/2 + r, |r| ≤ π/4, with π/2 split
// into three parts of which the first two have 33 significant bits (k·part exact for |k| < 2^20,
// i.e. |x| < 1.6e6 rad; NaN beyond), then the Taylor series of sin r to r^17 and of cos r to r^18 (truncation
// < 2e-19 relative at |r| = π/4, below ulp/500).
// atan2: octant reduction to t = min(|x|,|y|)/max(|x|,|y|) ∈ [0, 1]; t = c + (table point c = j/8,
// j = round(8t)), atan t = atan c + atan u, u = (t − c)/(1 + t·c), |u| ≤ 1/16 (t − c is exact by
// Sterbenz's lemma), atan c as a double-double table, atan u by its Taylor series to u^15
// (truncation < 3e-22).
// Accuracy, measured against long double over the range (tests/cpp/flight/test_portable_trig.cpp):
// double: sin, cos ≤ 1 ulp on |x| ≤ 1e5 (measured 0.77), atan2 ≤ 1.5 ulp (measured 1.40); float
// is computed in double and rounded once, ≤ 0.5 ulp + the rare double rounding (tested ≤ 1 ulp).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include "sins/flight/config.hpp"
#include "sins/flight/lanes.hpp"

namespace sins {

namespace detail {

// π/2 = kPio2_1 + kPio2_2 + kPio2_3 (+ 1e-37): the first two have 33 significant bits.
inline constexpr double kPio2_1 = 1.5707963267341256;      // 0x1.921fb544p+0
inline constexpr double kPio2_2 = 6.077100506303966e-11;   // 0x1.0b4611a6p-34
inline constexpr double kPio2_3 = 2.0222662487959506e-21;  // 0x1.3198a2e037073p-69
inline constexpr double kTwoOverPi = 0.63661977236758138;  // 2/π rounded (only selects k)
inline constexpr double kMaxReducedArg = 1647099.3291652855;  // 2^20·π/2: |k| ≤ 2^20
// π and π/2 as double-double (hi + lo), for the atan2 quadrant fix-ups.
inline constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;
inline constexpr double kPio2Hi = 1.5707963267948966, kPio2Lo = 6.123233995736766e-17;
// atan(j/8), j = 0…8, as double-double (computed with mpmath at 300 bits).
inline constexpr double kAtanHi[9] = {0.0,
                                      0.12435499454676144,
                                      0.24497866312686414,
                                      0.35877067027057225,
                                      0.4636476090008061,
                                      0.5585993153435624,
                                      0.6435011087932844,
                                      0.7188299996216245,
                                      0.7853981633974483};
inline constexpr double kAtanLo[9] = {0.0,
                                      -3.1253241424539383e-18,
                                      1.0698755618734451e-17,
                                      -2.4623815582638635e-17,
                                      2.2698777452961687e-17,
                                      -5.4556305485916264e-18,
                                      1.5834785051444286e-17,
                                      -2.1478388444456983e-17,
                                      3.061616997868383e-17};

/// sin x and cos x, lane-wise over a value type T of doubles (double or Pack<double, W>,
/// flight/lanes.hpp): the one implementation of the portable sin/cos (NaN for non-finite x).
template <class T>
SINS_ALWAYS_INLINE void sin_cos_lanes(const T& x, T& s, T& c) noexcept {
  // NaN, ±Inf, and |x| ≥ 2^20·π/2 (beyond the exact k·kPio2_1 products; no per-step caller
  // passes a rotation of 1.6e6 rad per sample, and the mechanization reports the NaN as
  // Status::non_finite_result): NaN. ±0: sin keeps the sign, cos = 1.
  const auto in_range = lane_abs(x) < T(kMaxReducedArg);
  const auto is_zero = x == T(0.0);
  // k = nearest integer to x·2/π (half away from zero; any k within ±1 of it would also do, as
  // the kernel's Taylor series is accurate slightly beyond π/4), as a double (exact, |k| ≤ 2^20);
  // + 0.0 turns a −0 into +0. Quadrant k mod 4 = k − 4·⌊k/4⌋ (exact for these integers).
  const T kd = x * T(kTwoOverPi);
  const T dk = select(kd >= T(0.0), lane_floor(kd + T(0.5)), -lane_floor(T(0.5) - kd)) + T(0.0);
  const T quadrant = dk - T(4.0) * lane_floor(dk * T(0.25));
  // r = x − k·π/2 as r + d: y exact (k·kPio2_1 exact, then Sterbenz), y − k·kPio2_2 rounded
  // with its error recovered exactly (Fast2Sum, |y| ≥ |k·kPio2_2|), then the third part.
  const T y = x - dk * T(kPio2_1);
  const T p2 = dk * T(kPio2_2);
  const T r1 = y - p2;
  const T e1 = ((y - r1) - p2) - dk * T(kPio2_3);
  const T r = r1 + e1;
  const T d = e1 - (r - r1);
  // sin(r + d) and cos(r + d) for |r| ≤ π/4 (+ a few ulps), |d| ≤ ulp(r) the low part of the
  // reduced argument: Taylor series in r² (Horner), d added to first order (d·cos r ≈ d·(1 − r²/2),
  // −d·sin r ≈ −d·r; the neglected d·r⁴/24 is below 1e-33).
  const T z = r * r;
  // sin r = r + r·z·(−1/3! + z/5! − … + z⁷/17!)
  T ps = T(1.0 / 355687428096000.0);  // 1/17!
  ps = ps * z - T(1.0 / 1307674368000.0);  // 1/15!
  ps = ps * z + T(1.0 / 6227020800.0);     // 1/13!
  ps = ps * z - T(1.0 / 39916800.0);       // 1/11!
  ps = ps * z + T(1.0 / 362880.0);         // 1/9!
  ps = ps * z - T(1.0 / 5040.0);           // 1/7!
  ps = ps * z + T(1.0 / 120.0);            // 1/5!
  ps = ps * z - T(1.0 / 6.0);              // 1/3!
  const T hz = T(0.5) * z;
  const T sr = r + ((r * z) * ps + d * (T(1.0) - hz));
  // cos r = 1 − z/2 + z²·(1/4! − z/6! + … − z⁷/18!); w = 1 − z/2 rounded, with its rounding
  // error (1 − w) − z/2 (both subtractions exact by Sterbenz's lemma) added back.
  T pc = T(-1.0 / 6402373705728000.0);  // 1/18!
  pc = pc * z + T(1.0 / 20922789888000.0);   // 1/16!
  pc = pc * z - T(1.0 / 87178291200.0);      // 1/14!
  pc = pc * z + T(1.0 / 479001600.0);        // 1/12!
  pc = pc * z - T(1.0 / 3628800.0);          // 1/10!
  pc = pc * z + T(1.0 / 40320.0);            // 1/8!
  pc = pc * z - T(1.0 / 720.0);              // 1/6!
  pc = pc * z + T(1.0 / 24.0);               // 1/4!
  const T w = T(1.0) - hz;
  const T cr = w + (((T(1.0) - w) - hz) + ((z * z) * pc - r * d));
  // Quadrant 0: (sr, cr); 1: (cr, −sr); 2: (−sr, −cr); 3: (−cr, sr).
  const auto swap = mask_or(quadrant == T(1.0), quadrant == T(3.0));
  const T s0 = select(swap, cr, sr), c0 = select(swap, sr, cr);
  const T s1 = select(quadrant >= T(2.0), -s0, s0);
  const T c1 = select(mask_or(quadrant == T(1.0), quadrant == T(2.0)), -c0, c0);
  const T nan = T(std::numeric_limits<double>::quiet_NaN());
  s = select(is_zero, x, select(in_range, s1, nan));
  c = select(is_zero, T(1.0), select(in_range, c1, nan));
}

/// sin x and cos x in double (NaN for non-finite x).
inline void sin_cos_double(double x, double& s, double& c) noexcept { sin_cos_lanes<double>(x, s, c); }

/// atan2(y, x) in double, C99 conventions for signed zeros and infinities.
inline double atan2_double(double y, double x) noexcept {
  if (x != x || y != y) return x + y;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool swap = ay > ax;
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  double t = 0.0;  // ∈ [0, 1]
  if (den == 0.0) t = 0.0;
  else if (den == std::numeric_limits<double>::infinity()) t = num == den ? 1.0 : 0.0;
  else t = num / den;
  // atan t = atan c + atan u; below t = 3/32 directly (|u| ≤ 3/32: no cancellation between
  // atan c and atan u near t = 1/16).
  // t ≥ 0, so truncating t·8 + ½ rounds to nearest (half up): the intended table index.
  const int j = t < 0.09375 ? 0 : static_cast<int>(t * 8.0 + 0.5);  // NOLINT(bugprone-incorrect-roundings)
  const double cj = static_cast<double>(j) * 0.125;
  const double u = j == 0 ? t : (t - cj) / (1.0 + t * cj);
  const double z = u * u;
  // atan u = u − u·z·p, p = 1/3 − z/5 + … + z⁸/19 (truncation u²¹/21 < 1e-22·|u| at |u| ≤ 3/32).
  double p = 1.0 / 19.0;
  p = p * z - 1.0 / 17.0;
  p = p * z + 1.0 / 15.0;
  p = p * z - 1.0 / 13.0;
  p = p * z + 1.0 / 11.0;
  p = p * z - 1.0 / 9.0;
  p = p * z + 1.0 / 7.0;
  p = p * z - 1.0 / 5.0;
  p = p * z + 1.0 / 3.0;
  const double lo = kAtanLo[j] + (u - (u * z) * p);
  double a = kAtanHi[j] + lo;
  if (swap) a = kPio2Hi - (a - kPio2Lo);    // atan(1/t) = π/2 − atan t
  if (std::signbit(x)) a = kPiHi - (a - kPiLo);  // second/third quadrant
  return std::copysign(a, y);
}

}  // namespace detail

/// sin x and cos x, portable (see the header comment for accuracy and range).
template <class Scalar>
inline void sin_cos_portable(Scalar x, Scalar& s, Scalar& c) noexcept {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "sin_cos_portable: float or double");
  double sd = 0.0, cd = 0.0;
  detail::sin_cos_double(static_cast<double>(x), sd, cd);
  s = static_cast<Scalar>(sd);
  c = static_cast<Scalar>(cd);
}

/// atan2(y, x), portable (float computed in double and rounded once).
template <class Scalar>
inline Scalar atan2_portable(Scalar y, Scalar x) noexcept {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "atan2_portable: float or double");
  return static_cast<Scalar>(detail::atan2_double(static_cast<double>(y), static_cast<double>(x)));
}

}  // namespace sins
