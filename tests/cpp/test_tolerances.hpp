// tests/cpp/test_tolerances.hpp — per-scalar tolerances shared by the unit tests.
#pragma once

#include <Eigen/Core>

namespace sins_test {
/// π to the double's last digit, for the tests' angle arithmetic (one definition: the unity
/// build of the tests compiles many test files in one translation unit).
inline constexpr double kPi = 3.14159265358979323846;

/// k ulps of 1 in the scalar: the tolerance of a computation of a few dozen operations.
template <class Scalar>
constexpr Scalar ulps(Scalar k) {
  return k * Eigen::NumTraits<Scalar>::epsilon();
}
}  // namespace sins_test
