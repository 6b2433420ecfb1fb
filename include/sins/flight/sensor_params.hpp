// sins/flight/sensor_params.hpp — parameters of one sensor triad's error model (docs/conventions.md §2, seed eq. 1–10).
//
// Measurement (gyro eq. 1, 2, 8; accelerometer eq. 5, 6), rate form, per sample of period T0:
//   x̃ = (I + diag(k) + M)·x + G·f + b_S + b_WN + b_RW + b_GM   (then quantisation and saturation)
// with G·f the gyro's g-sensitivity (f the true specific force in the sensor frame; an
// accelerometer has none: its G must be zero, ImuErrorParams::validate).
// All values SI: for a gyro the "unit" is rad/s, for an accelerometer m/s². Every term is off
// when its σ is zero, so one experiment can switch on a single term.
//
// Noise parameters are stored in the sample-rate-invariant IEEE Std 952/1293 form:
//   N  white-noise density (angle / velocity random walk) [unit·√s];  σ_WN = N/√T0 per sample
//   K  rate random walk [unit/√s]; increment per sample K·√T0.  The seed paper's eq. (10)
//      ε(t) = ε(t−T0) + T0·σ*·N(0,1) is the same process with K = σ*·√T0.
// Named constructors in sensor_presets.hpp / units.hpp convert from datasheet units.
#pragma once

#include <cmath>

#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// Row and column of off-diagonal c = 0 … 5 of a misalignment matrix M, row-major: (0,1), (0,2),
/// (1,0), (1,2), (2,0), (2,1). The one order of the library: the sensor model's per-run draws, the
/// covariance analysis' and the aided filter's misalignment states, the calibration's parameters.
constexpr int misalignment_row(int c) noexcept { return c / 2; }
constexpr int misalignment_col(int c) noexcept { return c % 2 >= c / 2 ? c % 2 + 1 : c % 2; }

template <class Scalar>
struct SensorErrorParams {
  // --- the seed paper's three zero-offset terms (eq. 2, 6) ---
  Vec3<Scalar> bias_sigma{Vec3<Scalar>::Zero()};          ///< σ_S: turn-on bias, drawn once per run [unit]
  Vec3<Scalar> white_noise_density{Vec3<Scalar>::Zero()}; ///< N [unit·√s] (σ_WN = N/√T0)
  Vec3<Scalar> rate_random_walk{Vec3<Scalar>::Zero()};    ///< K [unit/√s] (paper σ* = K/√T0)
  // --- the rest of IEEE 952/1293 ---
  Vec3<Scalar> bias_instability_sigma{Vec3<Scalar>::Zero()}; ///< σ_b of a 1st-order Gauss–Markov [unit]
  Scalar bias_instability_time{Scalar(100)};              ///< correlation time T_c [s] (> 0)
  Vec3<Scalar> quantization{Vec3<Scalar>::Zero()};        ///< Q: increment quantum [unit·s]; 0 = off
  Scalar range{Scalar(0)};                                ///< saturation |x̃_i| ≤ range [unit]; 0 = none
  // --- scale factor and misalignment (eq. 1, 5) ---
  Vec3<Scalar> scale_factor{Vec3<Scalar>::Zero()};        ///< fixed relative error k (paper 10⁻²·K_g) [-]
  Mat3<Scalar> misalignment{Mat3<Scalar>::Zero()};        ///< fixed M (zero diagonal) [rad]
  Vec3<Scalar> scale_factor_sigma{Vec3<Scalar>::Zero()};  ///< σ of k drawn per run [-]
  Scalar misalignment_sigma{Scalar(0)};                   ///< σ of each off-diagonal of M drawn per run [rad]
  // --- g-sensitivity (gyro only; IEEE Std 952 "acceleration-sensitive drift", first order) ---
  Mat3<Scalar> g_sensitivity{Mat3<Scalar>::Zero()};       ///< fixed G: rate error G·f [rad/s per m/s²]; G_ii axial, G_ij cross-axis
  Scalar g_sensitivity_sigma{Scalar(0)};                  ///< σ of each of G's 9 elements drawn per run [rad/s per m/s²]

  /// Full configuration-time validation ("bad input gets a clear error").
  /// Returns Status::ok or Status::bad_parameter; `what` names the offending field.
  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    auto nonneg = [](const Vec3<Scalar>& v) { return v.allFinite() && (v.array() >= Scalar(0)).all(); };
    if (!nonneg(bias_sigma)) return fail("bias_sigma");
    if (!nonneg(white_noise_density)) return fail("white_noise_density");
    if (!nonneg(rate_random_walk)) return fail("rate_random_walk");
    if (!nonneg(bias_instability_sigma)) return fail("bias_instability_sigma");
    if (!(std::isfinite(bias_instability_time) && bias_instability_time > Scalar(0)))
      return fail("bias_instability_time");
    if (!nonneg(quantization)) return fail("quantization");
    if (!(std::isfinite(range) && range >= Scalar(0))) return fail("range");
    if (!scale_factor.allFinite()) return fail("scale_factor");
    if (!misalignment.allFinite()) return fail("misalignment");
    if (!nonneg(scale_factor_sigma)) return fail("scale_factor_sigma");
    if (!(std::isfinite(misalignment_sigma) && misalignment_sigma >= Scalar(0)))
      return fail("misalignment_sigma");
    if (!g_sensitivity.allFinite()) return fail("g_sensitivity");
    if (!(std::isfinite(g_sensitivity_sigma) && g_sensitivity_sigma >= Scalar(0))) return fail("g_sensitivity_sigma");
    if (what) *what = "";
    return Status::ok;
  }

  template <class Other>
  SensorErrorParams<Other> cast() const {
    SensorErrorParams<Other> o;
    o.bias_sigma = bias_sigma.template cast<Other>();
    o.white_noise_density = white_noise_density.template cast<Other>();
    o.rate_random_walk = rate_random_walk.template cast<Other>();
    o.bias_instability_sigma = bias_instability_sigma.template cast<Other>();
    o.bias_instability_time = Other(bias_instability_time);
    o.quantization = quantization.template cast<Other>();
    o.range = Other(range);
    o.scale_factor = scale_factor.template cast<Other>();
    o.misalignment = misalignment.template cast<Other>();
    o.scale_factor_sigma = scale_factor_sigma.template cast<Other>();
    o.misalignment_sigma = Other(misalignment_sigma);
    o.g_sensitivity = g_sensitivity.template cast<Other>();
    o.g_sensitivity_sigma = Other(g_sensitivity_sigma);
    return o;
  }
};

/// The IMU: a gyro triad and an accelerometer triad.
template <class Scalar>
struct ImuErrorParams {
  SensorErrorParams<Scalar> gyro;   ///< unit rad/s
  SensorErrorParams<Scalar> accel;  ///< unit m/s²

  /// Both triads' validate() (`what` = "gyro" / "accel"), then: the accelerometer has no
  /// g-sensitivity (`what` = "accel.g_sensitivity").
  Status validate(const char** what = nullptr) const noexcept {
    const char* name = "";
    if (!is_ok(gyro.validate())) name = "gyro";
    else if (!is_ok(accel.validate())) name = "accel";
    else if (!accel.g_sensitivity.isZero(Scalar(0)) || accel.g_sensitivity_sigma != Scalar(0))
      name = "accel.g_sensitivity";
    if (what) *what = name;
    return *name ? Status::bad_parameter : Status::ok;
  }
};

}  // namespace sins
