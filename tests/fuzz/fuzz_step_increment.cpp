// tests/fuzz/fuzz_step_increment.cpp — libFuzzer harness of Mechanization::step_increment (and
// the configure/initialize calls around it), float or double by the first byte.
// Invariants (docs/fuzzing.md): non-ok ⇒ bitwise unchanged; ok ⇒ finite state and
// | |q|² − 1 | ≤ 16·ε (the renormalisation threshold 8ε of update_interval, plus 2ε of rounding
// in the code's |q|² and ≤ 5ε of rounding in the renormalised quaternion; derivation in
// docs/fuzzing.md).
#include <type_traits>

#include "mechanization_checks.hpp"

namespace {

template <class S>
typename sins::Mechanization<S>::Config read_config(sins_fuzz::Input& in) noexcept {
  typename sins::Mechanization<S>::Config c;
  using N = std::remove_reference_t<decltype(c.max_dt)>;
  using G = std::remove_reference_t<decltype(c.gravity.spin_axis_B(0))>;
  const std::uint8_t b = in.byte();
  c.coning_samples = int(b % 6);  // 0 and 5 are invalid
  c.gravity_on = (b & 0x40) != 0;
  c.gravity.kind = (b & 0x80) != 0 ? sins::GravityKind::j2 : sins::GravityKind::central;
  c.max_dt = in.scalar<N>();
  c.gravity.spin_axis_B = in.vec3<G>();
  return c;
}

template <class S>
typename sins::Mechanization<S>::State read_state(sins_fuzz::Input& in) noexcept {
  typename sins::Mechanization<S>::State x;
  using N = std::remove_reference_t<decltype(x.t)>;  // the navigation scalar (may differ from S)
  x.t = in.scalar<N>();
  const N w = in.scalar<N>(), a = in.scalar<N>(), b = in.scalar<N>(), c = in.scalar<N>();
  x.q_B_S = sins::Quat<N>(w, a, b, c);
  x.V_B = in.vec3<N>();
  x.R_B = in.vec3<N>();
  return x;
}

template <class S>
void run(sins_fuzz::Input in) noexcept {
  using sins_fuzz::check_unchanged;
  const S eps = std::numeric_limits<S>::epsilon();
  sins::Mechanization<S> m;
  for (int op = 0; op < 64 && !in.empty(); ++op) {
    const sins::Mechanization<S> before = m;
    const std::uint8_t kind = in.byte() % 8;
    sins::Status s = sins::Status::ok;
    if (kind == 0) {
      s = m.configure(read_config<S>(in));
    } else if (kind == 1) {
      s = m.initialize(read_state<S>(in));
    } else {
      const sins::Vec3<S> dth = in.vec3<S>();
      const sins::Vec3<S> dv = in.vec3<S>();
      const S dt = in.scalar<S>();
      s = m.step_increment(dth, dv, dt);
    }
    if (!sins::is_ok(s)) {
      check_unchanged(m, before);
      continue;
    }
    if (m.initialized()) {
      SINS_FUZZ_CHECK(sins_fuzz::finite_state(m.state()));
      SINS_FUZZ_CHECK(sins_fuzz::norm2_error(m.state().q_B_S) <= 16.0L * eps);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sins_fuzz::run_float_or_double(data, size, [](auto s, sins_fuzz::Input in) { run<decltype(s)>(in); });
}
