// The per-step path of the flight core and of the IMU error model, and nothing else: one
// external function per entry point and scalar (tests/profile/per_step.cmake inspects the
// object's undefined symbols for allocation, exception and thread calls).
#include "sins/flight/ascent_guidance.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/imu/sensor_model.hpp"

#define SINS_PER_STEP(S, suffix)                                                                  \
  sins::Status sins_step_increment_##suffix(sins::Mechanization<S>& m, const sins::Vec3<S>& dtheta, \
                                            const sins::Vec3<S>& dv, S dt) noexcept {             \
    return m.step_increment(dtheta, dv, dt);                                                      \
  }                                                                                               \
  sins::Status sins_step_rates_##suffix(sins::Mechanization<S>& m, const sins::Vec3<S>& w0,       \
                                        const sins::Vec3<S>& f0, const sins::Vec3<S>& w1,         \
                                        const sins::Vec3<S>& f1, S dt) noexcept {                 \
    return m.step_rates(w0, f0, w1, f1, dt);                                                      \
  }                                                                                               \
  sins::Vec3<S> sins_corrupt_increment_##suffix(sins::SensorErrorModel<S>& e,                     \
                                                const sins::Vec3<S>& x) noexcept {                \
    return e.corrupt_increment(x);                                                                \
  }                                                                                               \
  sins::Vec3<S> sins_corrupt_rate_##suffix(sins::SensorErrorModel<S>& e, const sins::Vec3<S>& x) noexcept { \
    return e.corrupt_rate(x);                                                                     \
  }                                                                                               \
  void sins_corrupt_increments_##suffix(sins::SensorErrorModel<S>& e, const sins::Vec3<S>* in,    \
                                        sins::Vec3<S>* out, std::size_t n) noexcept {             \
    e.corrupt_increments(in, out, n);                                                             \
  }                                                                                               \
  void sins_corrupt_rates_##suffix(sins::SensorErrorModel<S>& e, const sins::Vec3<S>* in,         \
                                   sins::Vec3<S>* out, std::size_t n) noexcept {                  \
    e.corrupt_rates(in, out, n);                                                                  \
  }                                                                                               \
  sins::Status sins_guidance_update_##suffix(sins::AscentGuidance<S>& g, S t, const sins::Vec3<S>& R, \
                                             const sins::Vec3<S>& V, S a, S offset) noexcept {   \
    return g.update(t, R, V, a, offset);                                                          \
  }                                                                                               \
  bool sins_guidance_cutoff_##suffix(const sins::AscentGuidance<S>& g, S t, S dt, const sins::Vec3<S>& R, \
                                     const sins::Vec3<S>& V, const sins::Vec3<S>& f, S* tc) noexcept { \
    return g.cutoff_in(t, dt, R, V, f, tc);                                                      \
  }

SINS_PER_STEP(float, f)
SINS_PER_STEP(double, d)

#if defined(SINS_PER_STEP_CONTROL_ALLOC)  // controls: each must make the check fail
#include <new>
int* sins_control_alloc() { return new int(1); }
#elif defined(SINS_PER_STEP_CONTROL_THROW)
#include <stdexcept>
void sins_control_throw(int x) {
  if (x) throw std::runtime_error("x");
}
#elif defined(SINS_PER_STEP_CONTROL_THREAD)
#include <thread>
void sins_control_thread() { std::thread([] {}).join(); }
#endif
