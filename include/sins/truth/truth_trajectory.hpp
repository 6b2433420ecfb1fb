// sins/truth/truth_trajectory.hpp — a sampled truth trajectory with its error-free IMU output.
//
// Sample k is at t[k] = t0 + k·dt, k = 0 … n−1. Point values (R_B, V_B, q_B_S, omega_S, f_S,
// euler) are at t[k]; increments dtheta_S[k], dv_S[k] are the exact integrals ∫ω_S dt and
// ∫f_S dt over (t[k], t[k+1]] (length n−1), as a real IMU delivers them. The data are written
// once and then shared read-only by all Monte Carlo threads.
#pragma once

#include <cstddef>
#include <vector>

#include "sins/flight/euler.hpp"
#include "sins/flight/nav_state.hpp"
#include "sins/flight/types.hpp"

namespace sins {

template <class Scalar>
struct TruthTrajectory {
  Scalar dt{Scalar(0.005)};             ///< sample period T0 [s]
  std::vector<Scalar> t;                ///< [s], n
  std::vector<Vec3<Scalar>> R_B;        ///< [m], n
  std::vector<Vec3<Scalar>> V_B;        ///< [m/s], n
  std::vector<Quat<Scalar>> q_B_S;      ///< n
  std::vector<Vec3<Scalar>> omega_S;    ///< absolute angular rate in S [rad/s], n
  std::vector<Vec3<Scalar>> f_S;        ///< specific (apparent) acceleration in S [m/s²], n
  std::vector<EulerAngles<Scalar>> euler;  ///< pitch/yaw/roll [rad], n
  std::vector<Vec3<Scalar>> dtheta_S;   ///< ∫ω_S dt over each sample [rad], n−1
  std::vector<Vec3<Scalar>> dv_S;       ///< ∫f_S dt over each sample [m/s], n−1

  std::size_t size() const noexcept { return t.size(); }

  /// Sizes every array for n ≥ 1 samples: the point arrays (t … euler) to n, the increments
  /// (dtheta_S, dv_S) to n − 1; consistent() holds afterwards for n ≥ 2 and dt > 0. New values
  /// are unspecified (Eigen's fixed-size types do not zero themselves): the generator writes
  /// each. Allocates; the one place the layout above is turned into lengths (stationary,
  /// launch-vehicle and pose truths all call it).
  void resize(std::size_t n) {
    const std::size_t m = n == 0 ? 0 : n - 1;
    t.resize(n);
    R_B.resize(n);
    V_B.resize(n);
    q_B_S.resize(n);
    omega_S.resize(n);
    f_S.resize(n);
    euler.resize(n);
    dtheta_S.resize(m);
    dv_S.resize(m);
  }

  /// Memory of a truth of n samples [bytes]: every array above at its length.
  static constexpr Scalar bytes_for(Scalar n) noexcept {
    return n * Scalar(sizeof(Scalar) + 4 * sizeof(Vec3<Scalar>) + sizeof(Quat<Scalar>) + sizeof(EulerAngles<Scalar>)) +
           (n - Scalar(1)) * Scalar(2 * sizeof(Vec3<Scalar>));
  }

  NavState<Scalar> state(std::size_t k) const noexcept { return {t[k], q_B_S[k], V_B[k], R_B[k]}; }

  /// True when every array has the length its definition above requires.
  bool consistent() const noexcept {
    const std::size_t n = t.size();
    return n >= 2 && R_B.size() == n && V_B.size() == n && q_B_S.size() == n && omega_S.size() == n &&
           f_S.size() == n && (euler.empty() || euler.size() == n) && dtheta_S.size() == n - 1 &&
           dv_S.size() == n - 1 && dt > Scalar(0);
  }
};

}  // namespace sins
