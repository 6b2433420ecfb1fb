// examples/cpp/ideal_mode.cpp — the smallest flight-software-style use of sins: feed the SINS
// exact increments of a known motion (a circular orbit in free fall with a slow body rotation)
// and print its error after one orbit. Exit code 1 if the error exceeds 1 m.
#include <cmath>
#include <cstdio>

#include <sins/sins.hpp>

int main() {
  using S = double;
  using C = sins::Constants<S>;
  const S r = C::earth_radius() + S(360e3);
  const S v = std::sqrt(C::mu() / r);
  const S period = S(2) * C::pi() * std::sqrt(r * r * r / C::mu());
  const S dt = S(0.005);
  const sins::Vec3<S> omega_S(S(0), S(0), S(0.01));  // slow constant body rate [rad/s]

  sins::MechanizationConfig<S> cfg;  // 2-sample coning/sculling, central gravity
  sins::Mechanization<S> sins_nav(cfg);
  const sins::NavState<S> x0{S(0), sins::Quat<S>::Identity(), sins::Vec3<S>(v, S(0), S(0)),
                             sins::Vec3<S>(S(0), r, S(0))};
  if (sins_nav.initialize(x0) != sins::Status::ok) return 2;
  const long steps = static_cast<long>(period / dt) / 2 * 2;
  for (long k = 0; k < steps; ++k) {
    const sins::Status s = sins_nav.step_increment(omega_S * dt, sins::Vec3<S>::Zero(), dt);
    if (s != sins::Status::ok) {
      std::printf("step %ld: %s\n", k, sins::to_string(s));
      return 2;
    }
  }
  // Closed form after t: position on the circle, attitude exp(ω·t).
  const S t = sins_nav.state().t;
  const S th = v / r * t;
  const sins::Vec3<S> R_true(r * std::sin(th), r * std::cos(th), S(0));
  const sins::Quat<S> q_true = sins::quat_from_rotation_vector<S>(omega_S * t);
  const S dR = (sins_nav.state().R_B - R_true).norm();
  const S dphi = sins::attitude_error_B(q_true, sins_nav.state().q_B_S).norm();
  std::printf("after %.1f s: position error %.3e m, attitude error %.3e rad\n", t, dR, dphi);
  return dR < S(1) ? 0 : 1;
}
