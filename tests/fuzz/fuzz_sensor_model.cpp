// tests/fuzz/fuzz_sensor_model.cpp — libFuzzer harness of SensorErrorModel::configure,
// start_run, corrupt_increment and corrupt_rate, float or double by the first byte.
// Invariants (docs/fuzzing.md):
//  * configure() non-ok ⇒ the model is unchanged: every inspection value bit-identical to a copy
//    taken before, and the next corrupt_increment/corrupt_rate of both bit-identical;
//  * a NaN anywhere in a sample's input ⇒ a NaN in its output (the header's propagation
//    contract; Inf may be clipped by the saturation, so only NaN is asserted);
//  * finite input and a configured model ⇒ the quantiser residual stays finite (a non-finite
//    value never enters it).
#include "fuzz_input.hpp"
#include "sins/imu/sensor_model.hpp"

namespace {

using sins_fuzz::same_bits;
using sins_fuzz::same_bits_eigen;

template <class S>
bool same_model(const sins::SensorErrorModel<S>& a, const sins::SensorErrorModel<S>& b) noexcept {
  return same_bits(a.dt(), b.dt()) && a.seed() == b.seed() && a.realization() == b.realization() &&
         a.sensor() == b.sensor() && a.samples() == b.samples() && a.is_zero() == b.is_zero() &&
         same_bits_eigen(a.turn_on_bias(), b.turn_on_bias()) && same_bits_eigen(a.scale_factor(), b.scale_factor()) &&
         same_bits_eigen(a.misalignment(), b.misalignment()) && same_bits_eigen(a.sensor_matrix(), b.sensor_matrix()) &&
         same_bits_eigen(a.g_sensitivity(), b.g_sensitivity()) &&
         same_bits_eigen(a.random_walk_state(), b.random_walk_state()) &&
         same_bits_eigen(a.gauss_markov_state(), b.gauss_markov_state()) &&
         same_bits_eigen(a.quantization_residual(), b.quantization_residual()) &&
         same_bits(a.gauss_markov_phi(), b.gauss_markov_phi());
}

template <class S>
sins::SensorErrorParams<S> read_params(sins_fuzz::Input& in) noexcept {
  sins::SensorErrorParams<S> p;
  auto maybe = [&](auto& v) {
    if (in.byte() & 1) v = in.vec3<S>();
  };
  auto maybe_s = [&](S& v) {
    if (in.byte() & 1) v = in.scalar<S>();
  };
  maybe(p.bias_sigma);
  maybe(p.white_noise_density);
  maybe(p.rate_random_walk);
  maybe(p.bias_instability_sigma);
  maybe_s(p.bias_instability_time);
  maybe(p.quantization);
  maybe_s(p.range);
  maybe(p.scale_factor);
  if (in.byte() & 1) {
    for (int i = 0; i < 9; ++i) p.misalignment.data()[i] = in.scalar<S>();
  }
  maybe(p.scale_factor_sigma);
  maybe_s(p.misalignment_sigma);
  if (in.byte() & 1) {
    for (int i = 0; i < 9; ++i) p.g_sensitivity.data()[i] = in.scalar<S>();
  }
  maybe_s(p.g_sensitivity_sigma);
  return p;
}

template <class S>
void run(sins_fuzz::Input in) noexcept {
  sins::SensorErrorModel<S> m;
  for (int op = 0; op < 48 && !in.empty(); ++op) {
    const std::uint8_t kind = in.byte() % 6;
    if (kind == 0) {
      const sins::SensorErrorModel<S> before = m;
      const sins::SensorErrorParams<S> p = read_params<S>(in);
      const S dt = in.scalar<S>();
      const char* what = "<unset>";
      const sins::Status s = m.configure(p, dt, &what);
      if (!sins::is_ok(s)) {
        SINS_FUZZ_CHECK(s == sins::Status::bad_parameter && what != nullptr && what[0] != '\0');
        SINS_FUZZ_CHECK(same_model(m, before));
        const sins::Vec3<S> x(S(1e-3), S(-2e-3), S(3e-3));
        sins::SensorErrorModel<S> a = m, b = before;
        SINS_FUZZ_CHECK(same_bits_eigen(a.corrupt_increment(x), b.corrupt_increment(x)));
        SINS_FUZZ_CHECK(same_bits_eigen(a.corrupt_rate(x), b.corrupt_rate(x)));
      }
    } else if (kind == 1) {
      const auto seed = in.raw<std::uint64_t>();
      const auto r = in.raw<std::uint64_t>();
      m.start_run(seed, r, (in.byte() & 1) ? sins::SensorId::accel : sins::SensorId::gyro);
    } else {
      const sins::Vec3<S> x = in.vec3<S>();
      // kinds 4, 5: the gyro's two-argument form with a specific force for G·f.
      const sins::Vec3<S> f = kind >= 4 ? in.vec3<S>() : sins::Vec3<S>::Zero();
      const sins::Vec3<S> y = kind >= 4 ? ((kind & 1) ? m.corrupt_increment(x, f) : m.corrupt_rate(x, f))
                                        : ((kind & 1) ? m.corrupt_increment(x) : m.corrupt_rate(x));
      if (x.hasNaN()) SINS_FUZZ_CHECK(y.hasNaN());
      if (x.allFinite()) SINS_FUZZ_CHECK(m.quantization_residual().allFinite());
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sins_fuzz::run_float_or_double(data, size, [](auto s, sins_fuzz::Input in) { run<decltype(s)>(in); });
}
