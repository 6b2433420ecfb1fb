// sins/analysis/initial_errors.hpp — initial-condition error terms init.attitude, init.velocity,
// init.position (docs/alignment.md §3): each realization starts from the true state (or the pad
// alignment's attitude) plus its own draws,
//   φ_B(0) = σ_φ ⊙ z_φ,   δV_B(0) = σ_V ⊙ z_V,   δR_B(0) = σ_R ⊙ z_R   (z ~ N(0, I₃), base axes),
// with q̂ = exp(−φ_B) ∘ q (so that attitude_error_B(q, q̂) = φ_B, the library's φ definition).
// Each z is the first three normals of its own stream (seed, realization, SensorId::initial,
// ErrorTerm::init_*) (random.hpp), so these draws never change another term's.
#pragma once

#include <cmath>
#include <cstdint>

#include "sins/analysis/error_terms.hpp"
#include "sins/flight/nav_state.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"
#include "sins/imu/random.hpp"

namespace sins {

template <class Scalar>
struct InitialErrorParams {
  Vec3<Scalar> attitude_sigma_B{Vec3<Scalar>::Zero()};  ///< σ of φ_B(0) per base axis [rad]
  Vec3<Scalar> velocity_sigma_B{Vec3<Scalar>::Zero()};  ///< σ of δV_B(0) per base axis [m/s]
  Vec3<Scalar> position_sigma_B{Vec3<Scalar>::Zero()};  ///< σ of δR_B(0) per base axis [m]

  /// bad_parameter naming the field for a negative or non-finite σ.
  Status validate(const char** what = nullptr) const noexcept {
    auto ok = [](const Vec3<Scalar>& v) { return v.allFinite() && (v.array() >= Scalar(0)).all(); };
    const char* name = !ok(attitude_sigma_B)   ? "init.attitude_sigma_B"
                       : !ok(velocity_sigma_B) ? "init.velocity_sigma_B"
                       : !ok(position_sigma_B) ? "init.position_sigma_B"
                                               : "";
    if (what) *what = name;
    return *name ? Status::bad_parameter : Status::ok;
  }

  template <class Other>
  InitialErrorParams<Other> cast() const noexcept {
    return {attitude_sigma_B.template cast<Other>(), velocity_sigma_B.template cast<Other>(),
            position_sigma_B.template cast<Other>()};
  }
};

/// The first three normals of the initial-condition stream `term` of a realization.
inline Vec3<double> initial_error_normals(std::uint64_t seed, std::uint64_t realization, ErrorTerm term) noexcept {
  NormalStream s(StreamKey{seed, realization, SensorId::initial, term});
  double a = 0.0, b = 0.0, c = 0.0;
  s.next3<double>(a, b, c);
  return Vec3<double>(a, b, c);
}

/// Adds realization r's init.attitude / init.velocity / init.position errors (those in `mask`)
/// to *x (header comment).
template <class Scalar, class NavScalar>
inline void apply_initial_errors(const InitialErrorParams<Scalar>& p, TermMask mask, std::uint64_t seed,
                                 std::uint64_t realization, NavState<NavScalar>* x) noexcept {
  if (mask.has(InitKind::attitude)) {
    const Vec3<NavScalar> phi =
        (p.attitude_sigma_B.template cast<double>().cwiseProduct(initial_error_normals(seed, realization, ErrorTerm::init_attitude)))
            .template cast<NavScalar>();
    x->q_B_S = (quat_from_rotation_vector(Vec3<NavScalar>(-phi)) * x->q_B_S).normalized();
  }
  if (mask.has(InitKind::velocity))
    x->V_B += (p.velocity_sigma_B.template cast<double>().cwiseProduct(initial_error_normals(seed, realization, ErrorTerm::init_velocity)))
                  .template cast<NavScalar>();
  if (mask.has(InitKind::position))
    x->R_B += (p.position_sigma_B.template cast<double>().cwiseProduct(initial_error_normals(seed, realization, ErrorTerm::init_position)))
                  .template cast<NavScalar>();
}

}  // namespace sins
