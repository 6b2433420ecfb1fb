// tests/portable/per_step_kernel.cpp — every per-step path of the flight core and the Monte Carlo
// kernel, instantiated for float and double with external linkage, so that
// tests/portable/check_no_libm.cmake can list the C-library functions the object file calls (nm):
// none may be a transcendental (sin, cos, atan2, exp, log, pow, ... and their f/l variants), whose
// last bits differ between C libraries (issue 10, defect 5). sqrt is allowed: IEEE-754 requires it
// correctly rounded.
#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/imu/sensor_model.hpp"

template <class S>
sins::Status step_both(sins::Mechanization<S>& m, const sins::Vec3<S>& a, const sins::Vec3<S>& b, double dt) {
  const sins::Status s = m.step_increment(a, b, dt);
  if (!sins::is_ok(s)) return s;
  return m.step_rates(a, b, b, a, dt);
}

template <class S>
sins::Vec3<S> corrupt_both(sins::SensorErrorModel<S>& g, const sins::Vec3<S>& x) {
  return g.corrupt_increment(x) + g.corrupt_rate(x);
}

// The flight loop of a realization (RealizationKernel::flight) and the initial-condition errors
// of its start. Not the pad alignment of start(): it runs once per realization through euler.hpp /
// geodetic.hpp, which use the C library's sin/cos (docs/portable_trig.md, "Not portable").
template <class S>
sins::Status kernel_flight(sins::RealizationKernel<S>& k, const sins::NavState<sins::nav_scalar_t<S>>& x0,
                           double* out) {
  return k.flight(x0, out);
}

template <class S>
void initial_errors(const sins::InitialErrorParams<double>& p, sins::TermMask m, sins::NavState<S>* x) {
  sins::apply_initial_errors(p, m, 1, 2, x);
}

template <class S>
sins::Vec3<S> log_map(const sins::Quat<S>& a, const sins::Quat<S>& b) {
  return sins::attitude_error_B(a, b) + sins::quat_from_rotation_vector<S>(a.vec()).vec();
}

template sins::Status step_both<float>(sins::Mechanization<float>&, const sins::Vec3<float>&, const sins::Vec3<float>&, double);
template sins::Status step_both<double>(sins::Mechanization<double>&, const sins::Vec3<double>&, const sins::Vec3<double>&, double);
template sins::Vec3<float> corrupt_both<float>(sins::SensorErrorModel<float>&, const sins::Vec3<float>&);
template sins::Vec3<double> corrupt_both<double>(sins::SensorErrorModel<double>&, const sins::Vec3<double>&);
template sins::Status kernel_flight<float>(sins::RealizationKernel<float>&, const sins::NavState<double>&, double*);
template sins::Status kernel_flight<double>(sins::RealizationKernel<double>&, const sins::NavState<double>&, double*);
template void initial_errors<double>(const sins::InitialErrorParams<double>&, sins::TermMask, sins::NavState<double>*);
template sins::Vec3<float> log_map<float>(const sins::Quat<float>&, const sins::Quat<float>&);
template sins::Vec3<double> log_map<double>(const sins::Quat<double>&, const sins::Quat<double>&);
