// Consumer TU of the flight core (tests/profile, issue 12 item 2): includes only the umbrella a
// flight computer would, and instantiates every class template and function template of the
// group for float and double, so that the strict flags of profile.cmake see every line.
#include "sins/flight.hpp"

#define SINS_PROFILE_FLIGHT(S)                                                                 \
  template struct sins::Constants<S>;                                                          \
  template struct sins::EulerAngles<S>;                                                        \
  template struct sins::GravityModel<S>;                                                       \
  template struct sins::NavState<S>;                                                           \
  template struct sins::MechanizationConfig<S>;                                                \
  template class sins::Mechanization<S>;                                                       \
  template sins::NavState<double> sins::NavState<S>::cast<double>() const noexcept;            \
  template sins::NavState<float> sins::NavState<S>::cast<float>() const noexcept;             \
  template struct sins::SensorErrorParams<S>;                                                  \
  template struct sins::ImuErrorParams<S>;                                                     \
  template struct sins::GnssFix<S>;                                                            \
  template struct sins::ErrorStateFilterConfig<S>;                                             \
  template class sins::ErrorStateFilter<S>;                                                    \
  template class sins::ErrorStateFilter<S, sins::ErrorState36>;                                \
  template struct sins::LinearTangentSteering<S>;                                              \
  template struct sins::AscentGuidanceConfig<S>;                                               \
  template class sins::AscentGuidance<S>;                                                      \
  template sins::SensorErrorParams<double> sins::SensorErrorParams<S>::cast<double>() const;   \
  template sins::SensorErrorParams<float> sins::SensorErrorParams<S>::cast<float>() const;

SINS_PROFILE_FLIGHT(float)
SINS_PROFILE_FLIGHT(double)
template class sins::ErrorStateFilter<float, sins::ErrorState15, 64, float>;  // the all-float covariance

namespace {
template <class S>
int use_flight_functions() {
  using namespace sins;
  const Vec3<S> a(S(0.1), S(-0.2), S(0.3));
  Vec3<S> seq[4] = {a, a, a, a};
  const Quat<S> q = quat_from_rotation_vector(a);
  const Vec3<S> r = rotation_vector_from_quat(q) + attitude_error_B(q, q) + attitude_error_S(q, q) +
                    coning_rotation_vector(seq, 4) + sculling_velocity(seq, seq, 4, a, a) +
                    ignagni_cross_sum(seq, seq, 3);
  const Quat<S> q2 = renormalize_first_order(quat_from_euler(euler_from_quat(q)));
  const Mat3<S> m = skew(r);
  const S d = deg2rad(S(1)) + rad2deg(S(1));
  (void)&detail::left_jacobian_so3<S>;
  (void)&detail::left_jacobian_so3_times<S>;
  (void)&detail::gravity_gradient_B<S>;
  (void)&thrust_acceleration_now<S>;
  return int(is_unit_quaternion(q2)) + int(all_finite(m)) + int(d > S(0)) + int(to_string(Status::ok)[0]) +
         int(is_ok(Status::ok));
}
}  // namespace

int sins_profile_flight() { return use_flight_functions<float>() + use_flight_functions<double>(); }
