// sins/flight/alignment.hpp — static (stationary-segment) alignment: levelling from the mean
// specific force, heading by gyrocompassing from the mean angular rate, and the bias estimates
// they leave observable (docs/earth_frames.md §5).
//
// At rest on the Earth the body measures f_S = C_S_N·f_N with f_N = −γ_N (the reaction to gravity
// including the centrifugal term; here from the wgs84 model, gravity.hpp) and ω_S = C_S_N·ω_ie,N,
// ω_ie,N = Ω(cos φ, 0, −sin φ). With C_N_S = Rz(ψ)·Ry(θ)·Rx(φ_r):
//   φ_r = atan2(−f_y, −f_z),  θ = atan2(f_x, √(f_y² + f_z²))          (levelling; f_N vertical)
// ("vertical" is the plumb line of normal gravity: on the ellipsoid it is the ellipsoid normal to
// 1e-8 rad; at height h it departs from it by ≈ (h/a)·f·sin 2φ, 1.5e-7 rad at 300 m and 55°.)
//   ω_L = Ry(θ)Rx(φ_r)·ω_S = Rz(−ψ)·ω_ie,N  ⇒  ψ = atan2(−ω_L,y, ω_L,x)  (gyrocompass)
// What the means cannot separate: a horizontal accelerometer bias b tilts the solution by ≈ b/g
// (only the vertical component |f| − |γ| is estimated), and an east-level gyro bias turns the
// gyrocompass heading by ≈ b/(Ω cos φ) (only with a known heading is the full ω_S − C_S_N·ω_ie,N
// a bias estimate). The gyrocompass needs Ω cos φ well above the gyro bias: it refuses |φ| > 89°.
#pragma once

#include <cmath>

#include "sins/flight/constants.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/geodetic.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/portable_trig.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

template <class Scalar>
struct StaticAlignment {
  RollPitchYaw<Scalar> rpy{};                            ///< attitude [rad] (yaw given or gyrocompassed)
  Scalar accel_bias_vertical{0};                         ///< |f̄| − |γ| [m/s²] (along the measured vertical)
  Vec3<Scalar> gyro_bias_S{Vec3<Scalar>::Zero()};        ///< ω̄_S − C_S_N·ω_ie,N [rad/s]
  bool yaw_from_gyrocompass{false};
};

/// Specific force at rest [m/s²] in NED at a geodetic point: f_N = C_N_E·(Ω×(Ω×r_E) − g_E(r_E))
/// with the named gravity model (gravity.hpp; default wgs84).
template <class Scalar>
inline Vec3<Scalar> stationary_specific_force_ned(const Geodetic<Scalar>& p,
                                                  GravityKind kind = GravityKind::wgs84) noexcept {
  const Vec3<Scalar> r_E = ecef_from_geodetic(p);
  GravityModel<Scalar> g{kind, Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(1))};
  const Vec3<Scalar> w(Scalar(0), Scalar(0), Constants<Scalar>::earth_rate());
  return ecef_from_ned_matrix(p.lat, p.lon).transpose() * (w.cross(w.cross(r_E)) - g.acceleration_B(r_E));
}

/// Static alignment from the window means f̄_S [m/s²], ω̄_S [rad/s] at a geodetic point. yaw: a
/// known heading [rad], or nullptr to gyrocompass. bad_parameter (out untouched) for non-finite
/// input, |f̄| < 1 m/s² (not at rest under gravity), |lat| > π/2, or gyrocompassing above 89°.
template <class Scalar>
inline Status static_alignment(const Vec3<Scalar>& f_S, const Vec3<Scalar>& omega_S, const Geodetic<Scalar>& p,
                               const Scalar* yaw, StaticAlignment<Scalar>* out) noexcept {
  if (!(f_S.allFinite() && omega_S.allFinite() && std::isfinite(p.lat) && std::isfinite(p.lon) &&
        std::isfinite(p.height)))
    return Status::non_finite_input;
  const Scalar half_pi = Scalar(0.5) * Constants<Scalar>::pi();
  if (!(std::abs(p.lat) <= half_pi) || !(f_S.norm() >= Scalar(1))) return Status::bad_parameter;
  if (yaw && !std::isfinite(*yaw)) return Status::non_finite_input;
  if (!yaw && !(std::abs(p.lat) <= deg2rad(Scalar(89)))) return Status::bad_parameter;
  StaticAlignment<Scalar> a;
  // Portable atan2 / sin / cos (portable_trig.hpp): the Monte Carlo's pad alignment runs this per
  // realization, and its bits must not depend on the C library.
  a.rpy.roll = atan2_portable(-f_S.y(), -f_S.z());
  a.rpy.pitch = atan2_portable(f_S.x(), std::sqrt(f_S.y() * f_S.y() + f_S.z() * f_S.z()));
  const Quat<Scalar> q_lev = quat_from_rpy(RollPitchYaw<Scalar>{a.rpy.roll, a.rpy.pitch, Scalar(0)});
  if (yaw) {
    a.rpy.yaw = *yaw;
  } else {
    const Vec3<Scalar> w_L = q_lev * omega_S;
    a.rpy.yaw = atan2_portable(-w_L.y(), w_L.x());
    a.yaw_from_gyrocompass = true;
  }
  const Scalar W = Constants<Scalar>::earth_rate();
  Scalar sin_lat = Scalar(0), cos_lat = Scalar(1);
  sin_cos_portable(p.lat, sin_lat, cos_lat);
  const Vec3<Scalar> w_N(W * cos_lat, Scalar(0), -W * sin_lat);
  const Quat<Scalar> q_N_S = quat_from_rpy(a.rpy);
  a.gyro_bias_S = omega_S - q_N_S.conjugate() * w_N;
  a.accel_bias_vertical = f_S.norm() - stationary_specific_force_ned(p).norm();
  *out = a;
  return Status::ok;
}

}  // namespace sins
