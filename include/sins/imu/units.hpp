// sins/imu/units.hpp — datasheet units ↔ SI, and the exact maps between the seed paper's and the
// IEEE Std 952/1293 parametrisations of the sensor noise.
//
// SI inside (docs/conventions.md §1): rad, rad/s, m/s², s. A function named after a datasheet unit converts a
// value *from* that unit to SI (deg_per_hour(0.01) → rad/s); to_<unit>() converts back.
//   gyro   bias, bias instability      °/h, °/s                → rad/s
//          angle random walk N         °/√h, °/h/√Hz, °/s/√Hz  → rad/√s   (= rad/s/√Hz)
//          rate random walk K          °/h/√h                  → rad/s/√s
//   accel  bias, bias instability      µg, mg, g               → m/s²     (g0 = 9.80665 m/s²)
//          velocity random walk N      µg/√Hz, m/s/√h          → m/s/√s   (= m/s²/√Hz)
//          acceleration random walk K  µg/√h, m/s²/√h          → m/s²/√s
//   both   scale factor                ppm, %                  → 1 (relative)
//          angles, misalignment        arcsec, arcmin, °, mrad → rad
// All are constexpr noexcept and exact up to one rounding of the product by the factor.
#pragma once

#include <cmath>

#include "sins/flight/constants.hpp"

namespace sins {

namespace detail {
template <class S> constexpr S k_deg() noexcept { return Constants<S>::pi() / S(180); }
template <class S> constexpr S k_hour() noexcept { return S(3600); }
template <class S> constexpr S k_sqrt_hour() noexcept { return S(60); }  // √(3600 s)
template <class S> constexpr S k_micro_g() noexcept { return Constants<S>::g0() * S(1e-6); }
}  // namespace detail

// ---- angles ----
template <class S> constexpr S deg(S x) noexcept { return x * detail::k_deg<S>(); }
template <class S> constexpr S arcmin(S x) noexcept { return x * (detail::k_deg<S>() / S(60)); }
template <class S> constexpr S arcsec(S x) noexcept { return x * (detail::k_deg<S>() / S(3600)); }
template <class S> constexpr S mrad(S x) noexcept { return x * S(1e-3); }
template <class S> constexpr S to_deg(S rad) noexcept { return rad / detail::k_deg<S>(); }
template <class S> constexpr S to_arcsec(S rad) noexcept { return rad / (detail::k_deg<S>() / S(3600)); }

// ---- angular rate: bias, bias instability, range ----
template <class S> constexpr S deg_per_s(S x) noexcept { return x * detail::k_deg<S>(); }
template <class S> constexpr S deg_per_hour(S x) noexcept { return x * (detail::k_deg<S>() / detail::k_hour<S>()); }
template <class S> constexpr S to_deg_per_s(S rad_s) noexcept { return rad_s / detail::k_deg<S>(); }
template <class S> constexpr S to_deg_per_hour(S rad_s) noexcept {
  return rad_s / (detail::k_deg<S>() / detail::k_hour<S>());
}

// ---- the gyro's g-sensitivity [rad/s per m/s²] ----
/// °/h/g → rad/s per m/s²: 1 °/h/g = (π/180)/3600 rad/s per g0 = 9.80665 m/s².
template <class S> constexpr S deg_per_hour_per_g(S x) noexcept {
  return x * (detail::k_deg<S>() / detail::k_hour<S>() / Constants<S>::g0());
}
template <class S> constexpr S to_deg_per_hour_per_g(S si) noexcept {
  return si / (detail::k_deg<S>() / detail::k_hour<S>() / Constants<S>::g0());
}

// ---- angle random walk N [rad/√s] ----
/// °/√h → rad/√s: 1 °/√h = (π/180) rad / √(3600 s).
template <class S> constexpr S deg_per_sqrt_hour(S x) noexcept {
  return x * (detail::k_deg<S>() / detail::k_sqrt_hour<S>());
}
/// (°/h)/√Hz → rad/√s: 1 °/h/√Hz = (π/180)/3600 rad/s·√s = (1/60) °/√h.
template <class S> constexpr S deg_per_hour_per_sqrt_hz(S x) noexcept {
  return x * (detail::k_deg<S>() / detail::k_hour<S>());
}
/// (°/s)/√Hz → rad/√s.
template <class S> constexpr S deg_per_s_per_sqrt_hz(S x) noexcept { return x * detail::k_deg<S>(); }
template <class S> constexpr S to_deg_per_sqrt_hour(S rad_sqrt_s) noexcept {
  return rad_sqrt_s / (detail::k_deg<S>() / detail::k_sqrt_hour<S>());
}

// ---- rate random walk K [rad/s/√s] ----
/// (°/h)/√h → rad/s/√s: (π/180)/3600 rad/s per √(3600 s).
template <class S> constexpr S deg_per_hour_per_sqrt_hour(S x) noexcept {
  return x * (detail::k_deg<S>() / (detail::k_hour<S>() * detail::k_sqrt_hour<S>()));
}
template <class S> constexpr S to_deg_per_hour_per_sqrt_hour(S si) noexcept {
  return si / (detail::k_deg<S>() / (detail::k_hour<S>() * detail::k_sqrt_hour<S>()));
}

// ---- acceleration: bias, bias instability, range ----
template <class S> constexpr S g_units(S x) noexcept { return x * Constants<S>::g0(); }
template <class S> constexpr S milli_g(S x) noexcept { return x * (Constants<S>::g0() * S(1e-3)); }
template <class S> constexpr S micro_g(S x) noexcept { return x * detail::k_micro_g<S>(); }
template <class S> constexpr S to_micro_g(S m_s2) noexcept { return m_s2 / detail::k_micro_g<S>(); }
template <class S> constexpr S to_milli_g(S m_s2) noexcept { return m_s2 / (Constants<S>::g0() * S(1e-3)); }

// ---- velocity random walk N [m/s/√s] ----
/// µg/√Hz → m/s/√s (m/s²/√Hz ≡ m/s/√s).
template <class S> constexpr S micro_g_per_sqrt_hz(S x) noexcept { return x * detail::k_micro_g<S>(); }
/// m/s/√h → m/s/√s.
template <class S> constexpr S m_per_s_per_sqrt_hour(S x) noexcept { return x / detail::k_sqrt_hour<S>(); }
template <class S> constexpr S to_micro_g_per_sqrt_hz(S si) noexcept { return si / detail::k_micro_g<S>(); }
template <class S> constexpr S to_m_per_s_per_sqrt_hour(S si) noexcept { return si * detail::k_sqrt_hour<S>(); }

// ---- acceleration random walk K [m/s²/√s] ----
/// µg/√h → m/s²/√s.
template <class S> constexpr S micro_g_per_sqrt_hour(S x) noexcept {
  return x * (detail::k_micro_g<S>() / detail::k_sqrt_hour<S>());
}
/// (m/s²)/√h → m/s²/√s.
template <class S> constexpr S m_per_s2_per_sqrt_hour(S x) noexcept { return x / detail::k_sqrt_hour<S>(); }
template <class S> constexpr S to_micro_g_per_sqrt_hour(S si) noexcept {
  return si / (detail::k_micro_g<S>() / detail::k_sqrt_hour<S>());
}

// ---- relative ----
template <class S> constexpr S ppm(S x) noexcept { return x * S(1e-6); }
template <class S> constexpr S percent(S x) noexcept { return x * S(1e-2); }
template <class S> constexpr S to_ppm(S rel) noexcept { return rel * S(1e6); }
template <class S> constexpr S to_percent(S rel) noexcept { return rel * S(1e2); }

// ---------------------------------------------------------------------------------------------
// Paper ↔ IEEE parametrisation (docs/conventions.md §2; the discretisation in docs/sensor_model.md)
// ---------------------------------------------------------------------------------------------

/// White-noise density N from the per-sample σ_WN at period T0: N = σ_WN·√T0.
template <class S> inline S white_noise_density_from_sigma(S sigma_wn, S T0) noexcept { return sigma_wn * std::sqrt(T0); }
/// Per-sample σ_WN of a white-noise density N: σ_WN = N/√T0.
template <class S> inline S white_noise_sigma(S N, S T0) noexcept { return N / std::sqrt(T0); }
/// Rate random walk K from the seed paper's σ* of eq. (10), ε(t) = ε(t−T0) + T0·σ*·N(0,1):
/// the increment T0·σ* = K·√T0 gives K = σ*·√T0.
template <class S> inline S rate_random_walk_from_paper(S sigma_star, S T0) noexcept { return sigma_star * std::sqrt(T0); }
/// The paper's σ* of a rate random walk K: σ* = K/√T0.
template <class S> inline S paper_sigma_star(S K, S T0) noexcept { return K / std::sqrt(T0); }

/// IEEE quantisation coefficient Q [unit·s] of a quantiser with step q (the increment LSB):
/// the carried residual is uniform on a step, variance q²/12, so σ_A(τ) = √3·Q/τ with Q = q/√12.
template <class S> inline S ieee_quantization_coefficient(S q) noexcept { return q / std::sqrt(S(12)); }
/// Quantiser step q of an IEEE quantisation coefficient Q: q = √12·Q.
template <class S> inline S quantization_step(S Q) noexcept { return Q * std::sqrt(S(12)); }

/// √(2·ln2/π) = 0.6643: the flicker floor of the Allan deviation is 0.664·B (IEEE Std 952 C.1).
template <class S> constexpr S flicker_floor_factor() noexcept { return S(0.66428247026796010); }
/// Peak of the Allan deviation of a first-order Gauss–Markov process of σ_b, reached at
/// τ = 1.8926·T_c: max_τ σ_A(τ) = 0.617364·σ_b (from σ_A² = (2σ_b²T_c/τ)[1 − (T_c/2τ)(3 −
/// 4e^(−τ/T_c) + e^(−2τ/T_c))], maximised numerically; checked in test_allan.cpp).
template <class S> constexpr S gauss_markov_peak_factor() noexcept { return S(0.61736428314444130); }
template <class S> constexpr S gauss_markov_peak_tau_ratio() noexcept { return S(1.8926177976452210); }

/// σ_b of the first-order Gauss–Markov that represents an IEEE bias instability B: chosen so
/// that the model's Allan curve peaks at the level 0.664·B where a datasheet reads B, i.e.
/// σ_b = B·0.6643/0.6174 = 1.0760·B. (A single Gauss–Markov has a hump, not the flat floor of
/// flicker noise; this is the convention of sensor_presets.hpp and of the Allan read-back.)
template <class S> constexpr S gauss_markov_sigma_from_bias_instability(S B) noexcept {
  return B * (flicker_floor_factor<S>() / gauss_markov_peak_factor<S>());
}
template <class S> constexpr S bias_instability_from_gauss_markov_sigma(S sigma_b) noexcept {
  return sigma_b * (gauss_markov_peak_factor<S>() / flicker_floor_factor<S>());
}

}  // namespace sins
