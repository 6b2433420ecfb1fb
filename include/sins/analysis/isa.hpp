// sins/analysis/isa.hpp — run-time choice of the instruction-set path of the Monte Carlo engine.
//
// The library is header-only and never built with -march=native: the lane kernel
// (monte_carlo_lanes.hpp) is compiled in the same translation unit for baseline x86-64 (the
// scalar kernel), AVX2 and AVX-512 by function target attributes, and the path is chosen at run
// time from the CPU's features (__builtin_cpu_supports). Other architectures and compilers: the
// scalar kernel only. Every path gives the same bits (docs/monte_carlo_lanes.md).
//
// Choice, first match: MonteCarloConfig::isa if not `automatic`; else the environment variable
// SINS_ISA = scalar | avx2 | avx512 | auto, if set; else the widest path the CPU supports. A
// forced path the CPU lacks is refused with Status::bad_parameter ("isa (… not supported by
// this CPU)"), as is an unknown SINS_ISA value.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdlib>

#include "sins/flight/lanes.hpp"
#include "sins/flight/status.hpp"

namespace sins {

/// Instruction-set path of the Monte Carlo engine (Python: "auto", "scalar", "avx2", "avx512").
enum class IsaPath : std::uint8_t { automatic = 0, scalar = 1, avx2 = 2, avx512 = 3 };

constexpr const char* to_string(IsaPath p) noexcept {
  switch (p) {
    case IsaPath::automatic: return "auto";
    case IsaPath::scalar: return "scalar";
    case IsaPath::avx2: return "avx2";
    case IsaPath::avx512: return "avx512";
  }
  return "unknown";
}

/// Parses "auto" / "scalar" / "avx2" / "avx512"; false (p untouched) for anything else.
inline bool isa_path_from_string(const char* name, IsaPath* p) noexcept {
  auto eq = [](const char* a, const char* b) {
    while (*a && *a == *b) ++a, ++b;
    return *a == *b;
  };
  if (!name) return false;
  if (eq(name, "auto")) return *p = IsaPath::automatic, true;
  if (eq(name, "scalar")) return *p = IsaPath::scalar, true;
  if (eq(name, "avx2")) return *p = IsaPath::avx2, true;
  if (eq(name, "avx512")) return *p = IsaPath::avx512, true;
  return false;
}

/// Feature bits of the lane paths.
inline constexpr unsigned isa_feature_avx2 = 1u;    ///< AVX2
inline constexpr unsigned isa_feature_avx512 = 2u;  ///< AVX-512 F + DQ + VL + BW

namespace detail {
/// Test hook: features outside this mask are treated as absent (tests of the refusal on CPUs
/// that have them). All bits set by default.
inline std::atomic<unsigned> isa_feature_mask{~0u};
}  // namespace detail

/// Masks the detected features (tests only; ~0u restores the CPU's own set).
inline void set_isa_feature_mask_for_testing(unsigned mask) noexcept { detail::isa_feature_mask.store(mask); }

/// The lane-path features of this CPU (and compiler), after the test mask.
inline unsigned isa_features() noexcept {
  unsigned f = 0;
#if SINS_HAVE_LANES
  if (__builtin_cpu_supports("avx2")) f |= isa_feature_avx2;
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw"))
    f |= isa_feature_avx512;
#endif
  return f & detail::isa_feature_mask.load();
}

/// True if `p` can run here (scalar always; automatic resolves to something that can).
inline bool isa_supported(IsaPath p) noexcept {
  switch (p) {
    case IsaPath::automatic:
    case IsaPath::scalar: return true;
    case IsaPath::avx2: return (isa_features() & isa_feature_avx2) != 0;
    case IsaPath::avx512: return (isa_features() & isa_feature_avx512) != 0;
  }
  return false;
}

/// The widest supported path.
inline IsaPath widest_isa() noexcept {
  const unsigned f = isa_features();
  if (f & isa_feature_avx512) return IsaPath::avx512;
  if (f & isa_feature_avx2) return IsaPath::avx2;
  return IsaPath::scalar;
}

/// Resolves the requested path (header comment) into *chosen (never automatic). On failure
/// *chosen is untouched and `what` names the reason.
inline Status resolve_isa(IsaPath requested, IsaPath* chosen, const char** what) noexcept {
  IsaPath p = requested;
  if (p == IsaPath::automatic) {
    const char* env = std::getenv("SINS_ISA");  // NOLINT(concurrency-mt-unsafe): read-only use
    if (env != nullptr && *env != '\0' && !isa_path_from_string(env, &p)) {
      if (what) *what = "SINS_ISA (must be scalar, avx2, avx512 or auto)";
      return Status::bad_parameter;
    }
  }
  if (p == IsaPath::automatic) p = widest_isa();
  if (!isa_supported(p)) {
    if (what) *what = p == IsaPath::avx512 ? "isa (avx512 not supported by this CPU)" : "isa (avx2 not supported by this CPU)";
    return Status::bad_parameter;
  }
  *chosen = p;
  return Status::ok;
}

}  // namespace sins
