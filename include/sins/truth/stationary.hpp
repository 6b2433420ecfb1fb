// sins/truth/stationary.hpp — the truth of a body at rest on the rotating Earth: the pad phase
// before lift-off (the alignment window of analysis/pad_alignment.hpp, docs/alignment.md §1).
//
// The body is fixed to the Earth, which turns at Ω_B (rad/s, base components) about its centre; B
// is inertial and coincides at t = 0 with the frame frozen at lift-off. With Rot(t) the rotation
// by the angle |Ω|·t about Ω_B, sample k at t_k = −T + k·T0 (k = 0 … n−1, t_{n−1} = 0):
//   R_B(t) = Rot(t)·R0_B,   V_B(t) = Ω_B × R_B(t),   q_B_S(t) = Rot(t) ∘ q0_B_S,
//   ω_S = C_S_B(t)·Ω_B (= C_S_B(0)·Ω_B, constant),  f_S = C_S_B(t)·(Ω×(Ω×R_B) − g(R_B)),
// f_S constant too for a gravity field symmetric about the spin axis (central, j2, wgs84 with the
// spin axis Ω̂). The increments over each sample are then exactly Δθ_S = ω_S·T0, Δv_S = f_S·T0.
#pragma once

#include <cmath>
#include <cstddef>

#include "sins/flight/euler.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

/// Fills *out with the stationary truth of `duration` seconds ending at t = 0 (header comment),
/// sampled at dt. bad_parameter (out untouched) for non-finite inputs, dt ≤ 0, duration ≤ 0 or
/// not a whole number of dt (to 1e-9 relative), |R0_B| = 0 or a non-unit q0_B_S.
template <class Scalar>
inline Status stationary_truth(const Vec3<Scalar>& R0_B, const Quat<Scalar>& q0_B_S, const Vec3<Scalar>& earth_rate_B,
                               const GravityModel<Scalar>& gravity, Scalar duration, Scalar dt,
                               TruthTrajectory<Scalar>* out, const char** what = nullptr) {
  auto fail = [&](const char* name) {
    if (what) *what = name;
    return Status::bad_parameter;
  };
  if (out == nullptr) return fail("out");
  if (!(std::isfinite(dt) && dt > Scalar(0))) return fail("dt");
  if (!(std::isfinite(duration) && duration > Scalar(0))) return fail("duration");
  const Scalar steps = duration / dt;
  const Scalar rounded = std::floor(steps + Scalar(0.5));
  if (!(rounded >= Scalar(1)) || std::abs(steps - rounded) > Scalar(1e-9) * rounded)
    return fail("duration (must be a whole number of dt)");
  if (!(R0_B.allFinite() && R0_B.squaredNorm() > Scalar(0))) return fail("R0_B");
  if (!is_unit_quaternion(q0_B_S)) return fail("q0_B_S");
  if (!earth_rate_B.allFinite()) return fail("earth_rate_B");
  if (!is_ok(gravity.validate())) return fail("gravity");
  const std::size_t n = std::size_t(rounded) + 1;
  TruthTrajectory<Scalar> tr;
  tr.dt = dt;
  tr.resize(n);
  const Vec3<Scalar> omega_S = q0_B_S.conjugate() * earth_rate_B;
  for (std::size_t k = 0; k < n; ++k) {
    const Scalar t = -Scalar(n - 1 - k) * dt;
    const Quat<Scalar> rot = quat_from_rotation_vector(Vec3<Scalar>(earth_rate_B * t));
    tr.t[k] = t;
    tr.R_B[k] = rot * R0_B;
    tr.V_B[k] = earth_rate_B.cross(tr.R_B[k]);
    tr.q_B_S[k] = (rot * q0_B_S).normalized();
    tr.omega_S[k] = omega_S;
    tr.f_S[k] = tr.q_B_S[k].conjugate() *
                (earth_rate_B.cross(earth_rate_B.cross(tr.R_B[k])) - gravity.acceleration_B(tr.R_B[k]));
    tr.euler[k] = euler_from_quat(tr.q_B_S[k]);
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    tr.dtheta_S[k] = omega_S * dt;
    tr.dv_S[k] = Scalar(0.5) * (tr.f_S[k] + tr.f_S[k + 1]) * dt;
  }
  *out = std::move(tr);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
