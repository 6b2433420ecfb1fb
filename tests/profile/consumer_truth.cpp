// Consumer TU of the truth sources (tests/profile, issue 12 item 2): the umbrella only, every
// class template instantiated and every function template odr-used for float and double.
#include "sins/truth.hpp"

#define SINS_PROFILE_TRUTH(S)                                                                  \
  template struct sins::AtmosphereState<S>;                                                    \
  template struct sins::detail::Us76<S>;                                                       \
  template struct sins::Atmosphere<S>;                                                         \
  template struct sins::AttitudeController<S>;                                                 \
  template struct sins::LaunchSite<S>;                                                         \
  template struct sins::StageParams<S>;                                                        \
  template struct sins::LaunchVehicleParams<S>;                                                \
  template struct sins::LaunchVehicleSolution<S>;                                              \
  template struct sins::PadImuTruth<S>;                                                        \
  template class sins::detail::LaunchVehicleModel<S>;                                          \
  template struct sins::detail::RunFigures<S>;                                                 \
  template struct sins::OrbitElements<S>;                                                      \
  template struct sins::PitchProgram<S>;                                                       \
  template struct sins::TruthTrajectory<S>;                                                    \
  template struct sins::PiecewiseQuintic<S, 3>;                                                \
  template struct sins::PiecewiseQuintic<S, 4>;                                                \
  template struct sins::PoseSpline<S>;

SINS_PROFILE_TRUTH(float)
SINS_PROFILE_TRUTH(double)

namespace {
template <class S>
int use_truth_functions() {
  using namespace sins;
  (void)&liftoff_attitude<S>;
  (void)&pad_imu_truth<S>;
  (void)&detail::sample_count<S>;
  (void)&detail::fill_figures<S>;
  (void)&detail::targeting_residual<S>;
  (void)&launch_gravity_model<S>;
  (void)&launch_pitch_program<S>;
  (void)&solve_launch<S>;
  (void)&generate_truth<S>;  // instantiates detail::propagate with its observer
  (void)&launch_vehicle_truth<S>;
  (void)&orbit_elements<S>;
  (void)&fit_interpolating_quintic<S, 3>;
  (void)&fit_interpolating_quintic<S, 4>;
  (void)&align_quaternions<S>;
  (void)&fit_pose_spline<S>;
  return int(to_string(AtmosphereModel::none)[0]);
}
}  // namespace

int sins_profile_truth() {
  // The pose-history truth is double only (it fills a TruthTrajectory<double>).
  (void)&sins::truth_from_spline;
  (void)&sins::truth_from_poses;
  (void)&sins::waypoint_spline;
  (void)&sins::spline_increments<sins::kQuadraturePoints>;
  return use_truth_functions<float>() + use_truth_functions<double>();
}
