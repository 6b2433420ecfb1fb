// sins/imu/sensor_presets.hpp — named sensor error parameter sets and constructors in datasheet units.
//
//   paper_params(σ_S, σ_WN, σ*, T0)   the seed paper's parametrisation (eq. 9, 10), T0-dependent
//   gyro_oius1000mm(T0), accel_ce1940(T0), imu_oius1000mm_ce1940(T0)   Table 1 of the seed paper
//   GyroDatasheet / AccelDatasheet    fields in the units of a datasheet (°/h, °/√h, µg, ppm, …)
//   gyro_tactical_mems(), accel_tactical_mems(), imu_tactical_mems()  an IEEE-style example
// Every function returns plain SensorErrorParams<S> (SI, sensor_params.hpp), which the caller
// validates with SensorErrorModel::configure.
#pragma once

#include "sins/flight/sensor_params.hpp"
#include "sins/imu/units.hpp"

namespace sins {

/// The seed paper's three zero-offset terms at sample period T0 (eq. 2, 6, 9, 10):
/// σ_S turn-on bias [unit], σ_WN white-sequence σ per sample [unit], σ* of eq. (10) [unit/s].
/// Stored as N = σ_WN·√T0 and K = σ*·√T0 (sensor_params.hpp), so that a model configured with
/// the same T0 reproduces exactly σ_WN per sample and increments T0·σ* of the walk.
template <class S>
inline SensorErrorParams<S> paper_params(const Vec3<S>& sigma_S, const Vec3<S>& sigma_WN, const Vec3<S>& sigma_star,
                                         S T0) noexcept {
  SensorErrorParams<S> p;
  const S r = std::sqrt(T0);
  p.bias_sigma = sigma_S;
  p.white_noise_density = sigma_WN * r;
  p.rate_random_walk = sigma_star * r;
  return p;
}
template <class S>
inline SensorErrorParams<S> paper_params(S sigma_S, S sigma_WN, S sigma_star, S T0) noexcept {
  return paper_params<S>(Vec3<S>::Constant(sigma_S), Vec3<S>::Constant(sigma_WN), Vec3<S>::Constant(sigma_star), T0);
}

/// Gyro ОИУС1000ММ (FOG), seed paper Table 1: σ_S = 2.5·10⁻⁶ rad/s, σ_WN = 8.2·10⁻⁶ rad/s per
/// sample, σ* = 7.5·10⁻³ °/h (eq. 10 form). The table's σ_WN and σ* are tied to T0 (0.005 s in
/// the paper).
template <class S>
inline SensorErrorParams<S> gyro_oius1000mm(S T0 = S(0.005)) noexcept {
  return paper_params<S>(S(2.5e-6), S(8.2e-6), deg_per_hour<S>(S(7.5e-3)), T0);
}

/// Accelerometer ЦЕ1940 (pendulous, force-rebalance), seed paper Table 1: σ_S = 0.06 m/s²,
/// σ_WN = 0.0283 m/s² per sample, σ* = 1.5·10⁻⁴ (eq. 10 form, m/s² per s).
template <class S>
inline SensorErrorParams<S> accel_ce1940(S T0 = S(0.005)) noexcept {
  return paper_params<S>(S(0.06), S(0.0283), S(1.5e-4), T0);
}

template <class S>
inline ImuErrorParams<S> imu_oius1000mm_ce1940(S T0 = S(0.005)) noexcept {
  return {gyro_oius1000mm<S>(T0), accel_ce1940<S>(T0)};
}

/// A gyro triad described in datasheet units (same value on the three axes). Zero = term off.
template <class S>
struct GyroDatasheet {
  S bias_deg_per_h{0};                    ///< turn-on bias repeatability, 1σ [°/h]
  S arw_deg_per_sqrt_h{0};                ///< angle random walk N [°/√h]
  S rrw_deg_per_h_per_sqrt_h{0};          ///< rate random walk K [°/h/√h]
  S bias_instability_deg_per_h{0};        ///< IEEE bias instability B [°/h] (Gauss–Markov, units.hpp)
  S bias_instability_time_s{100};         ///< its correlation time T_c [s]
  S angle_quantum_arcsec{0};              ///< step of the delta-angle output q [arcsec]
  S range_deg_per_s{0};                   ///< measurement range [°/s] (0 = none)
  S scale_factor_ppm{0};                  ///< fixed scale-factor error [ppm]
  S scale_factor_sigma_ppm{0};            ///< per-run scale-factor error, 1σ [ppm]
  S misalignment_sigma_arcsec{0};         ///< per-run misalignment of each off-diagonal, 1σ [arcsec]
  S g_sensitivity_sigma_deg_per_h_per_g{0};  ///< per-run g-sensitivity of each of G's 9 elements, 1σ [°/h/g]

  SensorErrorParams<S> to_params() const noexcept {
    SensorErrorParams<S> p;
    p.bias_sigma.setConstant(deg_per_hour<S>(bias_deg_per_h));
    p.white_noise_density.setConstant(deg_per_sqrt_hour<S>(arw_deg_per_sqrt_h));
    p.rate_random_walk.setConstant(deg_per_hour_per_sqrt_hour<S>(rrw_deg_per_h_per_sqrt_h));
    p.bias_instability_sigma.setConstant(
        gauss_markov_sigma_from_bias_instability<S>(deg_per_hour<S>(bias_instability_deg_per_h)));
    p.bias_instability_time = bias_instability_time_s;
    p.quantization.setConstant(arcsec<S>(angle_quantum_arcsec));
    p.range = deg_per_s<S>(range_deg_per_s);
    p.scale_factor.setConstant(ppm<S>(scale_factor_ppm));
    p.scale_factor_sigma.setConstant(ppm<S>(scale_factor_sigma_ppm));
    p.misalignment_sigma = arcsec<S>(misalignment_sigma_arcsec);
    p.g_sensitivity_sigma = deg_per_hour_per_g<S>(g_sensitivity_sigma_deg_per_h_per_g);
    return p;
  }
};

/// An accelerometer triad described in datasheet units (same value on the three axes).
template <class S>
struct AccelDatasheet {
  S bias_micro_g{0};                      ///< turn-on bias repeatability, 1σ [µg]
  S vrw_micro_g_per_sqrt_hz{0};           ///< velocity random walk N [µg/√Hz]
  S arw_micro_g_per_sqrt_h{0};            ///< acceleration random walk K [µg/√h]
  S bias_instability_micro_g{0};          ///< IEEE bias instability B [µg] (Gauss–Markov, units.hpp)
  S bias_instability_time_s{100};         ///< its correlation time T_c [s]
  S velocity_quantum_m_per_s{0};          ///< step of the delta-velocity output q [m/s]
  S range_g{0};                           ///< measurement range [g] (0 = none)
  S scale_factor_ppm{0};                  ///< fixed scale-factor error [ppm]
  S scale_factor_sigma_ppm{0};            ///< per-run scale-factor error, 1σ [ppm]
  S misalignment_sigma_arcsec{0};         ///< per-run misalignment of each off-diagonal, 1σ [arcsec]

  SensorErrorParams<S> to_params() const noexcept {
    SensorErrorParams<S> p;
    p.bias_sigma.setConstant(micro_g<S>(bias_micro_g));
    p.white_noise_density.setConstant(micro_g_per_sqrt_hz<S>(vrw_micro_g_per_sqrt_hz));
    p.rate_random_walk.setConstant(micro_g_per_sqrt_hour<S>(arw_micro_g_per_sqrt_h));
    p.bias_instability_sigma.setConstant(
        gauss_markov_sigma_from_bias_instability<S>(micro_g<S>(bias_instability_micro_g)));
    p.bias_instability_time = bias_instability_time_s;
    p.quantization.setConstant(velocity_quantum_m_per_s);
    p.range = g_units<S>(range_g);
    p.scale_factor.setConstant(ppm<S>(scale_factor_ppm));
    p.scale_factor_sigma.setConstant(ppm<S>(scale_factor_sigma_ppm));
    p.misalignment_sigma = arcsec<S>(misalignment_sigma_arcsec);
    return p;
  }
};

/// An illustrative tactical-grade MEMS gyro triad (values typical of the class, not of one
/// product): turn-on bias 10 °/h, ARW 0.1 °/√h, B = 1 °/h with T_c = 300 s, RRW 2 °/h/√h,
/// range 400 °/s, scale factor 300 ppm (1σ per run), misalignment 180″ (1σ), LSB 0.02″.
template <class S>
inline GyroDatasheet<S> gyro_tactical_mems_datasheet() noexcept {
  GyroDatasheet<S> d;
  d.bias_deg_per_h = S(10);
  d.arw_deg_per_sqrt_h = S(0.1);
  d.rrw_deg_per_h_per_sqrt_h = S(2);
  d.bias_instability_deg_per_h = S(1);
  d.bias_instability_time_s = S(300);
  d.angle_quantum_arcsec = S(0.02);
  d.range_deg_per_s = S(400);
  d.scale_factor_sigma_ppm = S(300);
  d.misalignment_sigma_arcsec = S(180);
  return d;
}

/// An illustrative tactical-grade MEMS accelerometer triad: turn-on bias 1000 µg, VRW
/// 0.03 m/s/√h (= 51 µg/√Hz), B = 20 µg with T_c = 300 s, acceleration random walk 5 µg/√h,
/// range 16 g, scale factor 300 ppm (1σ), misalignment 180″ (1σ), LSB 1e-5 m/s.
template <class S>
inline AccelDatasheet<S> accel_tactical_mems_datasheet() noexcept {
  AccelDatasheet<S> d;
  d.bias_micro_g = S(1000);
  d.vrw_micro_g_per_sqrt_hz = to_micro_g_per_sqrt_hz<S>(m_per_s_per_sqrt_hour<S>(S(0.03)));
  d.arw_micro_g_per_sqrt_h = S(5);
  d.bias_instability_micro_g = S(20);
  d.bias_instability_time_s = S(300);
  d.velocity_quantum_m_per_s = S(1e-5);
  d.range_g = S(16);
  d.scale_factor_sigma_ppm = S(300);
  d.misalignment_sigma_arcsec = S(180);
  return d;
}

template <class S>
inline SensorErrorParams<S> gyro_tactical_mems() noexcept { return gyro_tactical_mems_datasheet<S>().to_params(); }
template <class S>
inline SensorErrorParams<S> accel_tactical_mems() noexcept { return accel_tactical_mems_datasheet<S>().to_params(); }
template <class S>
inline ImuErrorParams<S> imu_tactical_mems() noexcept { return {gyro_tactical_mems<S>(), accel_tactical_mems<S>()}; }

}  // namespace sins
