// sins/flight/lanes.hpp — the value types of the per-step arithmetic: a plain scalar, or a pack of
// W lanes (one Monte Carlo realization per lane), and the 3-vector / quaternion algebra on them.
//
// Why: the per-step functions (mechanization update, sensor-error model, portable sin/cos) are
// written ONCE, generically over the value type T, and instantiated both for T = float/double
// (the scalar kernel, Mechanization, SensorErrorModel) and for T = Pack<float|double, W> (the
// lane kernel of analysis/monte_carlo_lanes.hpp). IEEE-754 + − × ÷ and √ are correctly rounded
// lane by lane, so the same operations in the same order give every lane the bits the scalar
// code gives (bit-identity of the lane kernel, docs/monte_carlo_lanes.md); that needs no FMA
// contraction (-ffp-contract=off, as for random.hpp) and no reassociation.
//
// A data-dependent branch `if (c) x = f(x);` is written `if (any(c)) x = select(c, f(x), x);`:
// for a scalar any(c) is c and select picks, for a pack the branch is computed when some lane
// needs it and blended per lane. The branch not taken by a lane may compute garbage (NaN) in that
// lane; it is discarded by select and never trapped (the default IEEE environment).
//
// Pack uses the GCC/Clang vector extensions (no intrinsics): the same source compiles to SSE2,
// AVX2 or AVX-512 instructions depending on the target of the function it is inlined into
// (analysis/isa.hpp chooses at run time). Other compilers get no Pack (SINS_HAVE_LANES = 0) and
// the Monte Carlo engine runs the scalar kernel.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sins/flight/config.hpp"

// Defining SINS_NO_LANES before including any sins header builds only the scalar kernel (no
// target attributes, no intrinsics: e.g. for flight software); it must then be defined in every
// translation unit of the program, as for any macro that changes inline functions.
#if !defined(SINS_NO_LANES) && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(_M_X64))
#define SINS_HAVE_LANES 1
#else
#define SINS_HAVE_LANES 0
#endif

#if SINS_HAVE_LANES
/// Function attributes of the lane targets: AVX2, and AVX-512 (F, DQ, VL, BW), with everything
/// inlined into them (flatten, in optimised builds without sanitizers). GCC's AVX-512 code generator fuses a·b + c into an FMA whenever
/// contraction is allowed (GCC's default outside ISO modes), which the baseline scalar code
/// cannot do: so GCC also gets optimize("fp-contract=off") here, and the lanes round as the
/// scalar code does whatever the user's -ffp-contract. (Clang contracts only within one
/// expression and has no such attribute: build with -ffp-contract=off, as our builds do.)
// Sanitizer and unoptimised builds skip `flatten` (the always_inline step functions are inlined
// anyway): a flattened lane loop under ASan instrumentation takes minutes to compile.
#if defined(__SANITIZE_ADDRESS__) || !defined(__OPTIMIZE__)
#define SINS_LANES_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SINS_LANES_FLATTEN
#else
#define SINS_LANES_FLATTEN , flatten
#endif
#else
#define SINS_LANES_FLATTEN , flatten
#endif
#if defined(__clang__)
#define SINS_TARGET_AVX2 __attribute__((target("avx2") SINS_LANES_FLATTEN))
#define SINS_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512dq,avx512vl,avx512bw") SINS_LANES_FLATTEN))
#else
#define SINS_TARGET_AVX2 __attribute__((target("avx2") SINS_LANES_FLATTEN, optimize("fp-contract=off")))
#define SINS_TARGET_AVX512 \
  __attribute__((target("avx2,avx512f,avx512dq,avx512vl,avx512bw") SINS_LANES_FLATTEN, optimize("fp-contract=off")))
#endif
#endif

namespace sins {

// ---- scalar side of the generic interface ----------------------------------------------------

/// Scalar element type of a value type (T itself for float/double).
template <class T> struct lane_traits {
  using scalar = T;
  using mask = bool;
  static constexpr int width = 1;
};

template <class T> using lane_scalar_t = typename lane_traits<T>::scalar;
template <class T> using lane_mask_t = typename lane_traits<T>::mask;

SINS_ALWAYS_INLINE constexpr bool any(bool m) noexcept { return m; }
SINS_ALWAYS_INLINE constexpr bool mask_and(bool a, bool b) noexcept { return a && b; }
SINS_ALWAYS_INLINE constexpr bool mask_or(bool a, bool b) noexcept { return a || b; }
SINS_ALWAYS_INLINE constexpr bool all(bool m) noexcept { return m; }
template <class T, class = std::enable_if_t<std::is_floating_point<T>::value>>
SINS_ALWAYS_INLINE constexpr T select(bool m, T a, T b) noexcept { return m ? a : b; }
template <class T, class = std::enable_if_t<std::is_floating_point<T>::value>>
SINS_ALWAYS_INLINE T lane_sqrt(T x) noexcept { return std::sqrt(x); }
template <class T, class = std::enable_if_t<std::is_floating_point<T>::value>>
SINS_ALWAYS_INLINE T lane_floor(T x) noexcept { return std::floor(x); }
template <class T, class = std::enable_if_t<std::is_floating_point<T>::value>>
SINS_ALWAYS_INLINE T lane_abs(T x) noexcept { return std::fabs(x); }
template <class T, class = std::enable_if_t<std::is_floating_point<T>::value>>
SINS_ALWAYS_INLINE bool lane_isfinite(T x) noexcept { return std::isfinite(x); }
/// Value conversion (float ↔ double), lane-wise for packs.
template <class To, class From, class = std::enable_if_t<std::is_floating_point<From>::value>>
SINS_ALWAYS_INLINE To lane_cast(From x) noexcept { return static_cast<To>(x); }

#if SINS_HAVE_LANES
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 256/512-bit packs in baseline code: never an ABI boundary

template <class T, int W> struct Pack;

/// Lane mask of a Pack<T, W>: all-ones (−1) or zero per lane, as the vector comparisons give.
template <class T, int W>
struct PackMask {
  using I = std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>;
  typedef I V __attribute__((vector_size(sizeof(T) * W)));
  V v;
  SINS_ALWAYS_INLINE PackMask operator&(PackMask o) const noexcept { return {v & o.v}; }
  SINS_ALWAYS_INLINE PackMask operator|(PackMask o) const noexcept { return {v | o.v}; }
  SINS_ALWAYS_INLINE PackMask operator!() const noexcept { return {~v}; }
  SINS_ALWAYS_INLINE bool operator[](std::size_t l) const noexcept { return v[l] != 0; }
};

/// W values of T, one per lane; element-wise IEEE arithmetic.
template <class T, int W>
struct Pack {
  static_assert(std::is_same<T, float>::value || std::is_same<T, double>::value, "Pack: float or double");
  static_assert(W == 2 || W == 4 || W == 8 || W == 16, "Pack: W a power of two");
  typedef T V __attribute__((vector_size(sizeof(T) * W)));
  using Mask = PackMask<T, W>;
  V v;

  Pack() noexcept = default;
  SINS_ALWAYS_INLINE Pack(T s) noexcept : v(V{} + s) {}  // NOLINT(google-explicit-constructor): broadcast
  SINS_ALWAYS_INLINE Pack(V x, int /*raw*/) noexcept : v(x) {}
  SINS_ALWAYS_INLINE T operator[](std::size_t l) const noexcept { return v[l]; }
  SINS_ALWAYS_INLINE void set(std::size_t l, T x) noexcept { v[l] = x; }

  SINS_ALWAYS_INLINE friend Pack operator+(Pack a, Pack b) noexcept { return {a.v + b.v, 0}; }
  SINS_ALWAYS_INLINE friend Pack operator-(Pack a, Pack b) noexcept { return {a.v - b.v, 0}; }
  SINS_ALWAYS_INLINE friend Pack operator*(Pack a, Pack b) noexcept { return {a.v * b.v, 0}; }
  SINS_ALWAYS_INLINE friend Pack operator/(Pack a, Pack b) noexcept { return {a.v / b.v, 0}; }
  SINS_ALWAYS_INLINE friend Pack operator-(Pack a) noexcept { return {-a.v, 0}; }
  SINS_ALWAYS_INLINE Pack& operator+=(Pack b) noexcept { v = v + b.v; return *this; }
  SINS_ALWAYS_INLINE Pack& operator-=(Pack b) noexcept { v = v - b.v; return *this; }
  SINS_ALWAYS_INLINE Pack& operator*=(Pack b) noexcept { v = v * b.v; return *this; }
  SINS_ALWAYS_INLINE friend Mask operator<(Pack a, Pack b) noexcept { return {__builtin_bit_cast(typename Mask::V, a.v < b.v)}; }
  SINS_ALWAYS_INLINE friend Mask operator>(Pack a, Pack b) noexcept { return {__builtin_bit_cast(typename Mask::V, a.v > b.v)}; }
  SINS_ALWAYS_INLINE friend Mask operator<=(Pack a, Pack b) noexcept { return {__builtin_bit_cast(typename Mask::V, a.v <= b.v)}; }
  SINS_ALWAYS_INLINE friend Mask operator>=(Pack a, Pack b) noexcept { return {__builtin_bit_cast(typename Mask::V, a.v >= b.v)}; }
  SINS_ALWAYS_INLINE friend Mask operator==(Pack a, Pack b) noexcept { return {__builtin_bit_cast(typename Mask::V, a.v == b.v)}; }
};

template <class T, int W> struct lane_traits<Pack<T, W>> {
  using scalar = T;
  using mask = PackMask<T, W>;
  static constexpr int width = W;
};

template <class T, int W>
SINS_ALWAYS_INLINE bool any(const PackMask<T, W>& m) noexcept {
  typename PackMask<T, W>::I r = 0;
  for (std::size_t l = 0; l < std::size_t(W); ++l) r |= m.v[l];
  return r != 0;
}
template <class T, int W>
SINS_ALWAYS_INLINE bool all(const PackMask<T, W>& m) noexcept { return !any(!m); }
template <class T, int W>
SINS_ALWAYS_INLINE PackMask<T, W> mask_and(const PackMask<T, W>& a, const PackMask<T, W>& b) noexcept { return a & b; }
template <class T, int W>
SINS_ALWAYS_INLINE PackMask<T, W> mask_or(const PackMask<T, W>& a, const PackMask<T, W>& b) noexcept { return a | b; }
/// Lane l of the result is a[l] where m[l], else b[l] (bit-exact: a blend of the bit patterns).
template <class T, int W>
SINS_ALWAYS_INLINE Pack<T, W> select(const PackMask<T, W>& m, const Pack<T, W>& a, const Pack<T, W>& b) noexcept {
  using MV = typename PackMask<T, W>::V;
  const MV r = (__builtin_bit_cast(MV, a.v) & m.v) | (__builtin_bit_cast(MV, b.v) & ~m.v);
  return {__builtin_bit_cast(typename Pack<T, W>::V, r), 0};
}
template <class T, int W>
SINS_ALWAYS_INLINE Pack<T, W> lane_sqrt(const Pack<T, W>& x) noexcept {
  Pack<T, W> r{};
  for (std::size_t l = 0; l < std::size_t(W); ++l) r.v[l] = std::sqrt(x.v[l]);  // correctly rounded per lane (IEEE-754)
  return r;
}
template <class T, int W>
SINS_ALWAYS_INLINE Pack<T, W> lane_floor(const Pack<T, W>& x) noexcept {
  Pack<T, W> r{};
  for (std::size_t l = 0; l < std::size_t(W); ++l) r.v[l] = std::floor(x.v[l]);
  return r;
}
template <class T, int W>
SINS_ALWAYS_INLINE Pack<T, W> lane_abs(const Pack<T, W>& x) noexcept {
  return select(x < Pack<T, W>(T(0)), -x, x);  // (−0 stays −0: only its sign differs, |·| is not used on it)
}
template <class T, int W>
SINS_ALWAYS_INLINE PackMask<T, W> lane_isfinite(const Pack<T, W>& x) noexcept {
  const Pack<T, W> d = x - x;  // 0 for finite x, NaN for ±Inf and NaN
  return d == d;
}
template <class To, class From, int W, class = std::enable_if_t<std::is_floating_point<To>::value>>
SINS_ALWAYS_INLINE Pack<To, W> lane_cast(const Pack<From, W>& x) noexcept {
  return {__builtin_convertvector(x.v, typename Pack<To, W>::V), 0};
}

#pragma GCC diagnostic pop
#endif  // SINS_HAVE_LANES

/// Pack<To, W> for a pack From, To itself for a scalar From: the same lane structure, another scalar.
template <class To, class From> struct rebind_lane { using type = To; };
#if SINS_HAVE_LANES
template <class To, class T, int W> struct rebind_lane<To, Pack<T, W>> { using type = Pack<To, W>; };
#endif
template <class To, class From> using rebind_lane_t = typename rebind_lane<To, From>::type;

/// Converts scalar or pack values to the value type To (same lanes), rounding per lane.
template <class To, class From>
SINS_ALWAYS_INLINE To to_lane(const From& x) noexcept {
  if constexpr (std::is_same<To, From>::value) return x;
  else return lane_cast<lane_scalar_t<To>>(x);
}

// ---- 3-vectors and quaternions over a value type ---------------------------------------------
// Sums are evaluated left to right: a dot product is (a₀b₀ + a₁b₁) + a₂b₂ for every scalar and
// ISA. (Eigen's own order is not one formula: its unrolled scalar reduction of 3 terms is
// a₀b₀ + (a₁b₁ + a₂b₂), used for float, its SSE2 reduction (a₀b₀ + a₁b₁) + a₂b₂ for double, and
// both change with the packet size of the build; the step path therefore does not use them.)

template <class T>
struct V3 {
  T x, y, z;
  SINS_ALWAYS_INLINE friend V3 operator+(const V3& a, const V3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  SINS_ALWAYS_INLINE friend V3 operator-(const V3& a, const V3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  SINS_ALWAYS_INLINE friend V3 operator*(const T& s, const V3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
  SINS_ALWAYS_INLINE V3& operator+=(const V3& b) noexcept {
    x += b.x;
    y += b.y;
    z += b.z;
    return *this;
  }
};

template <class T>
SINS_ALWAYS_INLINE V3<T> cross(const V3<T>& a, const V3<T>& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
SINS_ALWAYS_INLINE T dot(const V3<T>& a, const V3<T>& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
SINS_ALWAYS_INLINE V3<T> cwise(const V3<T>& a, const V3<T>& b) noexcept { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <class T>
SINS_ALWAYS_INLINE V3<T> select(const lane_mask_t<T>& m, const V3<T>& a, const V3<T>& b) noexcept {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
template <class To, class From>
SINS_ALWAYS_INLINE V3<To> to_lane(const V3<From>& a) noexcept {
  return {to_lane<To>(a.x), to_lane<To>(a.y), to_lane<To>(a.z)};
}
template <class T>
SINS_ALWAYS_INLINE lane_mask_t<T> all_finite(const V3<T>& a) noexcept {
  return mask_and(mask_and(lane_isfinite(a.x), lane_isfinite(a.y)), lane_isfinite(a.z));
}

/// Hamilton quaternion (w, x, y, z) over a value type.
template <class T>
struct Q4 {
  T w, x, y, z;
};

/// a ∘ b, the formula of Eigen's generic (non-SIMD) quaternion product. Both the scalar
/// mechanization and the lane kernel use this one: Eigen's SSE product for Quaterniond orders
/// the sums differently, so `q * p` on Eigen types is not used on the per-step path.
template <class T>
SINS_ALWAYS_INLINE Q4<T> quat_mul(const Q4<T>& a, const Q4<T>& b) noexcept {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z, a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x};
}

/// C(q)·v for a unit q, the formula of Eigen's q * v (_transformVector): u×v doubled, then
/// v + w·(2u×v) + u×(2u×v).
template <class T>
SINS_ALWAYS_INLINE V3<T> quat_rotate(const Q4<T>& q, const V3<T>& v) noexcept {
  const V3<T> u{q.x, q.y, q.z};
  V3<T> uv = cross(u, v);
  uv += uv;
  return v + q.w * uv + cross(u, uv);
}

template <class T>
SINS_ALWAYS_INLINE T squared_norm(const Q4<T>& q) noexcept {
  // In the order x, y, z, w, left to right (not Eigen's vectorised reduction, whose order
  // depends on the packet size of the build).
  return q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
}

}  // namespace sins
