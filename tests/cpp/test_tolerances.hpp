// tests/cpp/test_tolerances.hpp — per-scalar tolerances shared by the unit tests.
#pragma once

#include <Eigen/Core>

namespace sins_test {
/// k ulps of 1 in the scalar: the tolerance of a computation of a few dozen operations.
template <class Scalar>
constexpr Scalar ulps(Scalar k) {
  return k * Eigen::NumTraits<Scalar>::epsilon();
}
}  // namespace sins_test
