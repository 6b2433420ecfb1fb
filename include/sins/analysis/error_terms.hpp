// sins/analysis/error_terms.hpp — names of the sensor error terms and the "which terms are on" mask.
//
// An experiment switches on a set of terms (the seed paper switches on one at a time, Tables
// 2–3). A term is identified as "<sensor>.<term>", e.g. "gyro.bias", "accel.random_walk":
//   bias             turn-on bias σ_S                  (seed eq. 3, 9)
//   white_noise      white sequence σ_WN = N/√T0       (seed eq. 2)
//   random_walk      rate random walk K = σ*·√T0       (seed eq. 4, 10)
//   bias_instability 1st-order Gauss–Markov σ_b, T_c    (IEEE 952)
//   scale_factor     fixed + per-run scale-factor error (seed eq. 1, K)
//   misalignment     fixed + per-run misalignment       (seed eq. 1, M×)
//   quantization     increment quantum Q                (IEEE 952)
//   g_sensitivity    fixed + per-run g-sensitivity G·f  (gyro only; IEEE 952 acceleration-sensitive drift)
// and the initial-condition group "init.<kind>" (analysis/initial_errors.hpp, docs/alignment.md):
//   attitude         initial attitude error φ_B(0), σ per base axis
//   velocity         initial velocity error δV_B(0), σ per base axis
//   position         initial position error δR_B(0), σ per base axis
//   azimuth          error of the optical azimuth reference of the pad alignment (pad_alignment.hpp)
// `masked()` returns a copy of the parameters with every term not in the mask set to zero.
#pragma once

#include <cstdint>
#include <cstring>

#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"

namespace sins {

enum class TermKind : std::uint32_t {
  bias = 0,
  white_noise = 1,
  random_walk = 2,
  bias_instability = 3,
  scale_factor = 4,
  misalignment = 5,
  quantization = 6,
  g_sensitivity = 7,  ///< the gyro's only: "accel.g_sensitivity" is not a term (TermMask::add refuses it)
};
inline constexpr int term_kind_count = 8;
inline constexpr const char* term_kind_names[term_kind_count] = {
    "bias", "white_noise", "random_walk", "bias_instability", "scale_factor", "misalignment", "quantization",
    "g_sensitivity"};

/// True if "<sensor>.<kind>" names a term (every kind of the gyro; all but g_sensitivity of the
/// accelerometer).
constexpr bool is_sensor_term(int sensor, TermKind k) noexcept { return !(sensor == 1 && k == TermKind::g_sensitivity); }

/// Kinds of the initial-condition group "init.<kind>" (group index 2 of TermMask).
enum class InitKind : std::uint32_t { attitude = 0, velocity = 1, position = 2, azimuth = 3 };
inline constexpr int init_kind_count = 4;
inline constexpr const char* init_kind_names[init_kind_count] = {"attitude", "velocity", "position", "azimuth"};
inline constexpr int init_group = 2;  ///< TermMask group of the init.* terms (after gyro = 0, accel = 1)

/// Bit set over (sensor ∈ {gyro = 0, accel = 1}) × TermKind, and the init group (2) × InitKind:
/// bit group·8 + kind.
struct TermMask {
  std::uint32_t bits{0};

  static constexpr std::uint32_t bit(int sensor, TermKind k) noexcept {
    return std::uint32_t(1) << (sensor * 8 + int(k));
  }
  static constexpr TermMask all() noexcept {
    TermMask m;
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < term_kind_count; ++k)
        if (is_sensor_term(s, TermKind(k))) m.bits |= bit(s, TermKind(k));
    return m;
  }
  static constexpr std::uint32_t bit(InitKind k) noexcept { return std::uint32_t(1) << (init_group * 8 + int(k)); }
  /// Every init.* bit.
  static constexpr std::uint32_t init_bits() noexcept { return std::uint32_t(0xF) << (init_group * 8); }
  constexpr bool has(int sensor, TermKind k) const noexcept { return (bits & bit(sensor, k)) != 0; }
  constexpr bool has(InitKind k) const noexcept { return (bits & bit(k)) != 0; }
  constexpr bool empty() const noexcept { return bits == 0; }
  /// The sensor terms only (init.* bits cleared).
  constexpr TermMask sensor_terms() const noexcept { return TermMask{bits & ~init_bits()}; }

  /// Adds the term named "gyro.<kind>", "accel.<kind>" or "init.<kind>"; bad_parameter for an
  /// unknown name.
  Status add(const char* name) noexcept {
    if (std::strncmp(name, "init.", 5) == 0) {
      for (int k = 0; k < init_kind_count; ++k)
        if (std::strcmp(name + 5, init_kind_names[k]) == 0) {
          bits |= bit(InitKind(k));
          return Status::ok;
        }
      return Status::bad_parameter;
    }
    int sensor = 0;
    const char* rest = nullptr;
    if (std::strncmp(name, "gyro.", 5) == 0) {
      sensor = 0;
      rest = name + 5;
    } else if (std::strncmp(name, "accel.", 6) == 0) {
      sensor = 1;
      rest = name + 6;
    } else {
      return Status::bad_parameter;
    }
    for (int k = 0; k < term_kind_count; ++k)
      if (is_sensor_term(sensor, TermKind(k)) && std::strcmp(rest, term_kind_names[k]) == 0) {
        bits |= bit(sensor, TermKind(k));
        return Status::ok;
      }
    return Status::bad_parameter;
  }
};

/// The parameters with every term outside `mask` switched off (σ = 0); the range is kept.
template <class Scalar>
SensorErrorParams<Scalar> masked(const SensorErrorParams<Scalar>& p, TermMask mask, int sensor) noexcept {
  SensorErrorParams<Scalar> o = p;
  if (!mask.has(sensor, TermKind::bias)) o.bias_sigma.setZero();
  if (!mask.has(sensor, TermKind::white_noise)) o.white_noise_density.setZero();
  if (!mask.has(sensor, TermKind::random_walk)) o.rate_random_walk.setZero();
  if (!mask.has(sensor, TermKind::bias_instability)) o.bias_instability_sigma.setZero();
  if (!mask.has(sensor, TermKind::scale_factor)) {
    o.scale_factor.setZero();
    o.scale_factor_sigma.setZero();
  }
  if (!mask.has(sensor, TermKind::misalignment)) {
    o.misalignment.setZero();
    o.misalignment_sigma = Scalar(0);
  }
  if (!mask.has(sensor, TermKind::quantization)) o.quantization.setZero();
  if (!mask.has(sensor, TermKind::g_sensitivity)) {
    o.g_sensitivity.setZero();
    o.g_sensitivity_sigma = Scalar(0);
  }
  return o;
}

template <class Scalar>
ImuErrorParams<Scalar> masked(const ImuErrorParams<Scalar>& p, TermMask mask) noexcept {
  return ImuErrorParams<Scalar>{masked(p.gyro, mask, 0), masked(p.accel, mask, 1)};
}

}  // namespace sins
