// sins/flight/coning_sculling.hpp — multi-subsample coning and sculling compensation.
//
// Over an update interval H made of N equal IMU subsamples with increments Δθ_i = ∫ω_S dt and
// Δv_i = ∫f_S dt, the attitude rotation vector and the body-frame velocity change are
// (Savage 1998, "Strapdown inertial navigation integration algorithm design", eqs. 7.1.1.1-3
// and 7.2.2.2-9; Ignagni 1990, "Optimal strapdown attitude integration algorithms", JGCD 13(2)):
//   φ     = Δθ + δφ_con,            δφ_con  = Σ_{i<j} k_ij · Δθ_i × Δθ_j
//   Δv_sf = Δv + ½·Δθ × Δv + δv_scul, δv_scul = Σ_{i<j} k_ij · (Δθ_i × Δv_j + Δv_i × Δθ_j)
// with Δθ = ΣΔθ_i, Δv = ΣΔv_i. The coefficients k_ij null the pure-coning drift through order
// (ΩH)^(2N−1): the pure-coning optima of the N-subsample family (Ignagni 1990, Table 1); only the
// sum of k_ij over pairs of equal separation j − i matters for coning and is derived in
// docs/coning_sculling.md (a sympy series, docs/coning_coefficients.py), and we split each sum equally over its pairs:
//   N = 1: none (the single-sample rotation vector; coning drift ½Ω·sin²α·(1 − sin ΩH/ΩH))
//   N = 2: k12 = 2/3
//   N = 3: k12 = k23 = 27/40, k13 = 9/20   (Ignagni 1990; not Miller 1983, whose set is 33/80, 57/80)
//   N = 4: k12 = k23 = k34 = 214/315, k13 = k24 = 46/105, k14 = 18/35
// The residual coning drift of the N-sample algorithm is O((ΩH)^(2N)). By the coning/sculling
// duality (Ignagni 1998, JGCD 21(3)) the sculling terms use the same coefficients, and the
// residual sculling error per unit time is O((ΩH)^(2N)) too: ratio 4, 16, 64, 256 per halving of
// H for N = 1…4 (docs/coning_sculling.md, "Orders"; tested within 10 %).
#pragma once

#include "sins/flight/lanes.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// Σ_{i<j} k_ij · (a_i × b_j) over a value type T (scalar or Pack, flight/lanes.hpp), N = n
/// (1…4; 1 gives 0): the one implementation, used by the Eigen form below and the lane kernel.
template <int n, class T>
SINS_ALWAYS_INLINE V3<T> ignagni_cross_sum_lanes(const V3<T>* a, const V3<T>* b) noexcept {
  using S = lane_scalar_t<T>;
  if constexpr (n == 2) {
    return T(S(2) / S(3)) * cross(a[0], b[1]);
  } else if constexpr (n == 3) {
    return T(S(27) / S(40)) * (cross(a[0], b[1]) + cross(a[1], b[2])) + T(S(9) / S(20)) * cross(a[0], b[2]);
  } else if constexpr (n == 4) {
    return T(S(214) / S(315)) * (cross(a[0], b[1]) + cross(a[1], b[2]) + cross(a[2], b[3])) +
           T(S(46) / S(105)) * (cross(a[0], b[2]) + cross(a[1], b[3])) + T(S(18) / S(35)) * cross(a[0], b[3]);
  } else {
    return V3<T>{T(S(0)), T(S(0)), T(S(0))};
  }
}

/// Σ_{i<j} k_ij · (a_i × b_j) for the N-sample Ignagni coefficients (N = 1…4; N = 1 gives 0).
template <class Scalar>
inline Vec3<Scalar> ignagni_cross_sum(const Vec3<Scalar>* a, const Vec3<Scalar>* b, int n) noexcept {
  V3<Scalar> va[4], vb[4];
  for (int i = 0; i < n && i < 4; ++i) {
    va[i] = V3<Scalar>{a[i].x(), a[i].y(), a[i].z()};
    vb[i] = V3<Scalar>{b[i].x(), b[i].y(), b[i].z()};
  }
  V3<Scalar> r{Scalar(0), Scalar(0), Scalar(0)};
  switch (n) {
    case 2: r = ignagni_cross_sum_lanes<2>(va, vb); break;
    case 3: r = ignagni_cross_sum_lanes<3>(va, vb); break;
    case 4: r = ignagni_cross_sum_lanes<4>(va, vb); break;
    default: break;
  }
  return Vec3<Scalar>(r.x, r.y, r.z);
}

/// Coning-corrected rotation vector over N subsamples.
template <class Scalar>
inline Vec3<Scalar> coning_rotation_vector(const Vec3<Scalar>* dtheta, int n) noexcept {
  Vec3<Scalar> sum = Vec3<Scalar>::Zero();
  for (int i = 0; i < n; ++i) sum += dtheta[i];
  return sum + ignagni_cross_sum(dtheta, dtheta, n);
}

/// Rotation- and sculling-compensated body-frame velocity change over N subsamples, expressed
/// in the body frame at the start of the interval.
template <int n, class T>
SINS_ALWAYS_INLINE V3<T> sculling_velocity_lanes(const V3<T>* dtheta, const V3<T>* dv, const V3<T>& dtheta_sum,
                                                 const V3<T>& dv_sum) noexcept {
  using S = lane_scalar_t<T>;
  return dv_sum + T(S(0.5)) * cross(dtheta_sum, dv_sum) + ignagni_cross_sum_lanes<n>(dtheta, dv) +
         ignagni_cross_sum_lanes<n>(dv, dtheta);
}

template <class Scalar>
inline Vec3<Scalar> sculling_velocity(const Vec3<Scalar>* dtheta, const Vec3<Scalar>* dv, int n,
                                      const Vec3<Scalar>& dtheta_sum, const Vec3<Scalar>& dv_sum) noexcept {
  return dv_sum + Scalar(0.5) * dtheta_sum.cross(dv_sum) + ignagni_cross_sum(dtheta, dv, n) +
         ignagni_cross_sum(dv, dtheta, n);
}

}  // namespace sins
