// tests/fuzz/fuzz_validate.cpp — libFuzzer harness of every parameter validate(): sensor
// parameters, mechanization, atmosphere, attitude controller, pitch programme, launch vehicle,
// covariance configuration and the Monte Carlo configuration (with its truth), float or double.
// Each field of a default (valid) object is replaced by a fuzzed value when a fuzz byte says so.
// Invariants (docs/fuzzing.md), each independent of the code under test:
//  * validate() is const: the object is bitwise unchanged;
//  * the status is ok or bad_parameter (size_mismatch for a Monte Carlo truth), and `what` is
//    "" on ok and a non-empty field name otherwise;
//  * ok ⇒ every floating-point field is finite (the documented "NaN/Inf rejected" contract);
//  * SensorErrorParams ok ⇒ every σ, N, K, Q, range ≥ 0 and T_c > 0.
#include <cstring>
#include <type_traits>

#include "fuzz_input.hpp"
#include "sins/analysis/covariance.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/truth/launch_vehicle.hpp"

namespace {

using sins_fuzz::Input;

struct Mutator {
  Input& in;
  bool finite{true};  // every floating field finite after the mutations

  template <class S, std::enable_if_t<std::is_floating_point<S>::value, int> = 0>
  void field(S& v) noexcept {
    if (in.byte() & 1) v = in.scalar<S>();
    finite = finite && std::isfinite(v);
  }
  template <class Derived>
  void field(Eigen::MatrixBase<Derived>& m) noexcept {
    for (Eigen::Index i = 0; i < m.size(); ++i) field(m.derived().data()[i]);
  }
  void integer(int& v) noexcept {
    if (in.byte() & 1) v = in.raw<int>();
  }
  void size(std::size_t& v) noexcept {
    if (in.byte() & 1) v = in.raw<std::size_t>();
  }
  void u64(std::uint64_t& v) noexcept {
    if (in.byte() & 1) v = in.raw<std::uint64_t>();
  }
  void flag(bool& v) noexcept {
    if (in.byte() & 1) v = (in.byte() & 1) != 0;
  }
};

template <class T>
void check_what(sins::Status s, const char* what) noexcept {
  SINS_FUZZ_CHECK(what != nullptr);
  if (sins::is_ok(s))
    SINS_FUZZ_CHECK(what[0] == '\0');
  else
    SINS_FUZZ_CHECK(what[0] != '\0');
}

/// validate() on a copy: unchanged bytes, status in the allowed set, `what` consistent.
template <class T, class Fn>
sins::Status checked(const T& obj, Fn&& fn, bool finite) noexcept {
  unsigned char before[sizeof(T)];
  std::memcpy(before, &obj, sizeof(T));
  const char* what = "<unset>";
  const sins::Status s = fn(obj, &what);
  SINS_FUZZ_CHECK(std::memcmp(before, &obj, sizeof(T)) == 0);
  SINS_FUZZ_CHECK(s == sins::Status::ok || s == sins::Status::bad_parameter || s == sins::Status::size_mismatch);
  check_what<T>(s, what);
  if (sins::is_ok(s)) SINS_FUZZ_CHECK(finite);
  return s;
}

template <class S>
void sensor(Input& in, sins::SensorErrorParams<S>& p, bool& finite) noexcept {
  Mutator m{in};
  m.field(p.bias_sigma);
  m.field(p.white_noise_density);
  m.field(p.rate_random_walk);
  m.field(p.bias_instability_sigma);
  m.field(p.bias_instability_time);
  m.field(p.quantization);
  m.field(p.range);
  m.field(p.scale_factor);
  m.field(p.misalignment);
  m.field(p.scale_factor_sigma);
  m.field(p.misalignment_sigma);
  m.field(p.g_sensitivity);
  m.field(p.g_sensitivity_sigma);
  finite = m.finite;
}

template <class S>
void run(Input in) noexcept {
  auto call = [](const auto& o, const char** w) { return o.validate(w); };
  // Sensor parameters.
  {
    sins::SensorErrorParams<S> p;
    bool finite = true;
    sensor(in, p, finite);
    if (sins::is_ok(checked(p, call, finite))) {
      auto nonneg = [](const sins::Vec3<S>& v) { return v.minCoeff() >= S(0); };
      SINS_FUZZ_CHECK(nonneg(p.bias_sigma) && nonneg(p.white_noise_density) && nonneg(p.rate_random_walk) &&
                      nonneg(p.bias_instability_sigma) && nonneg(p.quantization) && nonneg(p.scale_factor_sigma));
      SINS_FUZZ_CHECK(p.bias_instability_time > S(0) && p.range >= S(0) && p.misalignment_sigma >= S(0) &&
                      p.g_sensitivity_sigma >= S(0) && p.g_sensitivity.allFinite());
    }
  }
  // Mechanization configuration (no `what`).
  sins::MechanizationConfig<S> mc;
  {
    Mutator m{in};
    m.integer(mc.coning_samples);
    m.flag(mc.gravity_on);
    if (in.byte() & 1) mc.gravity.kind = static_cast<sins::GravityKind>(in.byte() % 4);
    m.field(mc.max_dt);
    m.field(mc.gravity.spin_axis_B);
    const sins::Status s = mc.validate();
    SINS_FUZZ_CHECK(s == sins::Status::ok || s == sins::Status::bad_parameter);
    if (sins::is_ok(s)) SINS_FUZZ_CHECK(m.finite && mc.coning_samples >= 1 && mc.coning_samples <= 4 && mc.max_dt > 0.0);
  }
  // Launch vehicle (contains atmosphere, attitude controller) and the pitch programme.
  {
    sins::LaunchVehicleParams<S> p;
    Mutator m{in};
    const std::uint8_t model = in.byte();
    if (model & 1) p.atmosphere.model = static_cast<sins::AtmosphereModel>(model >> 1);
    m.field(p.site.latitude);
    m.field(p.site.azimuth);
    m.field(p.site.altitude);
    if (in.byte() & 1) p.gravity_model = static_cast<sins::GravityKind>(in.byte() % 4);
    m.field(p.atmosphere.surface_density);
    m.field(p.atmosphere.scale_height);
    m.field(p.drag_coefficient);
    m.field(p.reference_area);
    for (sins::StageParams<S>* st : {&p.stage1, &p.stage2}) {
      m.field(st->thrust);
      m.field(st->isp);
      m.field(st->dry_mass);
      m.field(st->radius_of_gyration);
      m.field(st->thrust_torque_arm);
    }
    m.field(p.vertical_rise_end);
    m.field(p.stage1_cutoff);
    m.field(p.stage1_tail_off);
    m.field(p.coast);
    m.field(p.stage2_thrust_rise);
    m.field(p.cutoff_time);
    m.field(p.target_altitude);
    m.field(p.control.natural_frequency);
    m.field(p.control.damping);
    m.field(p.control.actuator_time_constant);
    m.field(p.coning_rate_amplitude);
    m.field(p.coning_frequency);
    m.field(p.pitch_guess);
    m.field(p.steering_rate_guess);
    m.field(p.payload_guess);
    m.integer(p.max_iterations);
    m.field(p.solve_dt);
    m.integer(p.substeps);
    // The atmosphere and controller alone, then the whole vehicle.
    (void)checked(p.atmosphere, call, std::isfinite(p.atmosphere.surface_density) && std::isfinite(p.atmosphere.scale_height));
    (void)checked(p.control, call, p.control.natural_frequency.allFinite() && p.control.damping.allFinite() &&
                                 std::isfinite(p.control.actuator_time_constant));
    (void)checked(p, call, m.finite);

    sins::PitchProgram<S> pp;
    Mutator n{in};
    n.field(pp.vertical_rise_end);
    n.field(pp.pitch_over_end);
    n.field(pp.pitch_over_final);
    n.field(pp.steering_start);
    n.field(pp.steering_rate);
    (void)checked(pp, call, n.finite);
  }
  // Covariance configuration.
  {
    sins::CovarianceConfig<S> c;
    Mutator m{in};
    if (in.byte() & 1) c.terms.bits = in.raw<std::uint32_t>();
    m.size(c.output_stride);
    m.flag(c.gravity_gradient);
    if (in.byte() & 1) c.gravity.kind = static_cast<sins::GravityKind>(in.byte() % 4);
    m.field(c.gravity.spin_axis_B);
    m.flag(c.store_covariance);
    (void)checked(c, call, m.finite);
  }
  // Monte Carlo configuration against a small consistent truth (whose dt may be fuzzed).
  {
    sins::TruthTrajectory<double> truth;
    const std::size_t n = 3 + in.byte() % 8;
    truth.t.assign(n, 0.0);
    truth.R_B.assign(n, sins::Vec3<double>(0, 6378137, 0));
    truth.V_B.assign(n, sins::Vec3<double>::Zero());
    truth.q_B_S.assign(n, sins::Quat<double>::Identity());
    truth.omega_S.assign(n, sins::Vec3<double>::Zero());
    truth.f_S.assign(n, sins::Vec3<double>::Zero());
    truth.dtheta_S.assign(n - 1, sins::Vec3<double>::Zero());
    truth.dv_S.assign(n - 1, sins::Vec3<double>::Zero());
    for (std::size_t k = 0; k < n; ++k) truth.t[k] = 0.005 * double(k);
    if (in.byte() & 1) truth.dt = in.scalar<double>();
    sins::MonteCarloConfig<S> c;
    Mutator m{in};
    bool gyro_finite = true, accel_finite = true;
    sensor(in, c.imu.gyro, gyro_finite);
    sensor(in, c.imu.accel, accel_finite);
    if (in.byte() & 1) c.terms.bits = in.raw<std::uint32_t>();
    m.u64(c.runs);
    m.size(c.output_stride);
    m.size(c.block_size);
    m.size(c.first_block);
    m.size(c.end_block);
    if (in.byte() & 1) c.form = static_cast<sins::ImuForm>(in.byte() & 1);
    c.mechanization = mc;
    const char* what = "<unset>";
    const sins::Status s = sins::validate(truth, c, &what);
    // bad_time_step: the truth's dt outside (0, mechanization.max_dt] (the 1 s physical maximum).
    SINS_FUZZ_CHECK(s == sins::Status::ok || s == sins::Status::bad_parameter || s == sins::Status::size_mismatch ||
                    s == sins::Status::bad_time_step);
    check_what<int>(s, what);
    if (sins::is_ok(s)) SINS_FUZZ_CHECK(gyro_finite && accel_finite && c.runs >= 2 && c.block_size >= 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sins_fuzz::run_float_or_double(data, size, [](auto s, sins_fuzz::Input in) { run<decltype(s)>(in); });
}
