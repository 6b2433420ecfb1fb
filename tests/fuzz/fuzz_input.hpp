// tests/fuzz/fuzz_input.hpp — decoding of a fuzzer's byte string into the arguments of the
// harnesses (docs/fuzzing.md). Each scalar costs one selector byte plus its payload, so that the
// fuzzer reaches raw IEEE bit patterns (NaN payloads, subnormals, huge values), IEEE specials,
// and ordinary physical magnitudes alike. Reading past the end yields zeros.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "sins/flight/types.hpp"

namespace sins_fuzz {

struct Input {
  const std::uint8_t* p;
  std::size_t n;

  bool empty() const noexcept { return n == 0; }

  std::uint8_t byte() noexcept {
    if (n == 0) return 0;
    --n;
    return *p++;
  }

  template <class T>
  T raw() noexcept {
    T v{};
    if (n >= sizeof(T)) {
      std::memcpy(&v, p, sizeof(T));
      p += sizeof(T);
      n -= sizeof(T);
    } else {
      n = 0;
    }
    return v;
  }

  template <class S>
  S scalar() noexcept {
    const std::uint8_t sel = byte();
    switch (sel % 4) {
      case 0:  // any bit pattern of S
        return raw<S>();
      case 1: {  // m·2^e, |m| < 2^15, e ∈ [−48, 15]: ordinary magnitudes
        const auto m = static_cast<S>(raw<std::int16_t>());
        return std::ldexp(m, int(sel / 4) - 48);
      }
      case 2: {  // IEEE specials and edges
        constexpr S table[] = {S(0), -S(0), S(1), -S(1), std::numeric_limits<S>::quiet_NaN(),
                               std::numeric_limits<S>::infinity(), -std::numeric_limits<S>::infinity(),
                               std::numeric_limits<S>::denorm_min(), std::numeric_limits<S>::max(),
                               std::numeric_limits<S>::epsilon(), std::numeric_limits<S>::min(),
                               -std::numeric_limits<S>::max()};
        return table[(sel / 4) % (sizeof(table) / sizeof(table[0]))];
      }
      default:  // small signed value k/64
        return static_cast<S>(static_cast<std::int8_t>(byte())) / S(64);
    }
  }

  template <class S>
  sins::Vec3<S> vec3() noexcept {
    const S x = scalar<S>();
    const S y = scalar<S>();
    const S z = scalar<S>();
    return sins::Vec3<S>(x, y, z);
  }
};

/// Bitwise equality of two scalars / fixed-size Eigen objects (NaN == NaN, 0 != −0).
template <class T>
bool same_bits(const T& a, const T& b) noexcept {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <class Derived>
bool same_bits_eigen(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) noexcept {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a.derived().data()[i], b.derived().data()[i])) return false;
  return true;
}

/// The float/double dispatch every scalar-templated harness shares: bit 0 of the first byte picks
/// the scalar (1: double; 0, or an empty input: float) and fn(S(0), rest) runs the harness on the
/// remaining bytes, S deduced from the tag (`[](auto s, Input in) { run<decltype(s)>(in); }`).
/// The byte layout is the one the regression corpus was recorded with; returns libFuzzer's 0.
template <class Fn>
int run_float_or_double(const std::uint8_t* data, std::size_t size, Fn&& fn) noexcept {
  Input in{data, size};
  if (in.byte() & 1)
    fn(double(0), in);
  else
    fn(float(0), in);
  return 0;
}

[[noreturn]] inline void fail(const char* what, int line) noexcept {
  std::fprintf(stderr, "fuzz invariant violated at line %d: %s\n", line, what);
  std::abort();
}

}  // namespace sins_fuzz

#define SINS_FUZZ_CHECK(cond)                                 \
  do {                                                        \
    if (!(cond)) ::sins_fuzz::fail(#cond, __LINE__);          \
  } while (0)
