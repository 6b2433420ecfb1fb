// Proves that the per-step path never touches the heap: Eigen's EIGEN_RUNTIME_NO_MALLOC
// asserts on any Eigen allocation, and a replaced global operator new counts every other one.
// Built as its own executable so that the macro does not change Eigen in other test TUs.
#define EIGEN_RUNTIME_NO_MALLOC
#undef NDEBUG  // keep Eigen's allocation assert alive in Release builds

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

#include "sins/imu/sensor_presets.hpp"
#include "sins/sins.hpp"

static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

template <class S>
static int run_steps() {
  using V = sins::Vec3<S>;
  int failures = 0;
  for (int n = 1; n <= 4; ++n) {
    sins::MechanizationConfig<S> cfg;
    cfg.coning_samples = n;
    cfg.gravity.kind = n % 2 ? sins::GravityKind::j2 : sins::GravityKind::wgs84;  // both zonal paths
    cfg.gravity.spin_axis_B = sins::Vec3<double>(0.6, 0.8, 0.0);  // the navigation scalar (double)
    if (cfg.validate() != sins::Status::ok) return 1;
    sins::Mechanization<S> m(cfg);
    const sins::NavState<double> x0{0.0, sins::quat_from_euler<double>({1.5, 0.0, 0.0}), sins::Vec3<double>(400, 0, 0),
                                    sins::Vec3<double>(0, 6.4e6, 0)};
    if (m.initialize(x0) != sins::Status::ok) return 1;
    const long before = g_allocations.load();
    Eigen::internal::set_is_malloc_allowed(false);
    for (int k = 0; k < 1000; ++k) {
      const V w(S(0.01), S(-0.02), S(0.03));
      const V f(S(15), S(0.1), S(-0.2));
      if (m.step_increment(w * S(0.005), f * S(0.005), 0.005) != sins::Status::ok) ++failures;
      if (n == 1 && m.step_rates(w, f, w, f, 0.005) != sins::Status::ok) ++failures;
    }
    // bad input paths too
    (void)m.step_increment(V(S(NAN), S(0), S(0)), V::Zero(), 0.005);
    (void)m.step_increment(V::Zero(), V::Zero(), -1.0);
    Eigen::internal::set_is_malloc_allowed(true);
    const long used = g_allocations.load() - before;
    std::printf("%s, %d-sample: %ld heap allocations in 1000 steps\n", sizeof(S) == 4 ? "float" : "double", n, used);
    if (used != 0) ++failures;
  }
  return failures;
}

// The Monte Carlo's per-sample path: sensor models corrupting increments, then the SINS step.
template <class S>
static int run_corrupted_steps() {
  using V = sins::Vec3<S>;
  sins::SensorErrorParams<S> g = sins::gyro_oius1000mm<S>(S(0.005)), a = sins::accel_ce1940<S>(S(0.005));
  g.bias_instability_sigma.setConstant(S(1e-6));
  g.quantization.setConstant(S(1e-7));
  g.scale_factor_sigma.setConstant(S(1e-4));
  g.misalignment_sigma = S(1e-4);
  g.g_sensitivity_sigma = S(5e-7);  // ≈ 1 °/h/g: the gyro's G·Δv path
  sins::SensorErrorModel<S> gyro, accel;
  if (gyro.configure(g, S(0.005)) != sins::Status::ok || accel.configure(a, S(0.005)) != sins::Status::ok) return 1;
  sins::Mechanization<S> m;
  const sins::NavState<double> x0{0.0, sins::quat_from_euler<double>({1.5, 0.0, 0.0}), sins::Vec3<double>(400, 0, 0),
                                  sins::Vec3<double>(0, 6.4e6, 0)};
  if (m.initialize(x0) != sins::Status::ok) return 1;
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int failures = 0;
  for (std::uint64_t r = 0; r < 3; ++r) {
    gyro.start_run(7, r, sins::SensorId::gyro);
    accel.start_run(7, r, sins::SensorId::accel);
    for (int k = 0; k < 2000; ++k) {
      const V dv_true(S(0.1), S(0.0), S(-0.001));
      const V dth = gyro.corrupt_increment(V(S(1e-5), S(-2e-5), S(3e-5)), dv_true);
      const V dv = accel.corrupt_increment(dv_true);
      if (m.step_increment(dth, dv, 0.005) != sins::Status::ok) ++failures;
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  const long used = g_allocations.load() - before;
  std::printf("%s, sensor models + SINS: %ld heap allocations in 3 runs x 2000 samples\n",
              sizeof(S) == 4 ? "float" : "double", used);
  return failures + (used != 0);
}

// The replay loop (analysis/replay.hpp) with the Earth-frame conversion of every row, over
// caller-owned buffers allocated before the no-malloc region.
template <class S>
static int run_replay() {
  constexpr std::size_t n = 2000;
  static double t[n], a[3 * n], b[3 * n], out[20 * n];
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = 0.01 * double(k);
    a[3 * k] = 1e-6, a[3 * k + 1] = -5.2e-7, a[3 * k + 2] = -5.2e-7;
    b[3 * k] = 1e-3, b[3 * k + 1] = 0.0, b[3 * k + 2] = -0.098;
  }
  sins::ReplayConfig<S> cfg;
  cfg.frame = sins::BaseFrame<double>::at_site(0.785, 0.17, 0.0, 0.0);
  cfg.mechanization.coning_samples = 1;
  cfg.mechanization.max_dt = 0.015;  // navigation scalar (double)
  cfg.mechanization.gravity = {sins::GravityKind::wgs84, cfg.frame.spin_axis_B()};
  sins::EarthState<double> e0;
  e0.position = {0.785, 0.17, 100.0};
  sins::NavState<double> x0;
  sins::base_from_earth(cfg.frame, e0, 0.0, &x0.R_B, &x0.V_B, &x0.q_B_S);
  sins::ReplayOutputs o;
  o.t = out, o.R_B = out + n, o.V_B = out + 4 * n, o.q_B_S = out + 7 * n, o.lat = out + 11 * n;
  o.lon = out + 12 * n, o.height = out + 13 * n, o.v_ned = out + 14 * n, o.rpy = out + 17 * n;
  std::size_t rows = 0, failed = 0, unused = 0;
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const sins::Status s = sins::replay(cfg, x0, t, a, b, n, o, &rows, &failed, &unused);
  Eigen::internal::set_is_malloc_allowed(true);
  const long used = g_allocations.load() - before;
  std::printf("replay (%s): %ld heap allocations in %zu samples\n", sizeof(S) == 4 ? "float" : "double", used, n);
  return (s != sins::Status::ok) + (rows != n) + (used != 0);
}

// The Monte Carlo lane kernel (analysis/monte_carlo_lanes.hpp): W realizations started and
// flown in lanes, over a truth and error buffers allocated before the no-malloc region, on every
// lane path this CPU has.
template <class S>
static int run_lanes() {
#if SINS_HAVE_LANES
  static sins::TruthTrajectory<double> truth;
  truth = sins::TruthTrajectory<double>{};
  truth.dt = 0.005;
  for (std::size_t k = 0; k <= 2000; ++k) {
    truth.t.push_back(0.005 * double(k));
    truth.R_B.emplace_back(0, 6.4e6, 0);
    truth.V_B.emplace_back(0, 0, 0);
    truth.q_B_S.push_back(sins::Quat<double>::Identity());
    truth.omega_S.emplace_back(0, 0, 0);
    truth.f_S.emplace_back(0, 0, 9.8);
    truth.euler.push_back({0, 0, 0});
    if (k < 2000) {
      truth.dtheta_S.emplace_back(1e-5, -2e-5, 3e-5);
      truth.dv_S.emplace_back(0.049, 0.0, -0.001);
    }
  }
  sins::MonteCarloConfig<S> cfg;
  cfg.imu = sins::imu_oius1000mm_ce1940<S>(S(0.005));
  for (const char* t : {"gyro.bias", "gyro.white_noise", "gyro.random_walk", "accel.bias", "accel.white_noise",
                        "accel.random_walk"})
    if (cfg.terms.add(t) != sins::Status::ok) return 1;
  cfg.output_stride = 200;
  const std::size_t n_out = sins::output_count(truth.size(), cfg.output_stride);
  static double errors[8 * 11 * 12];
  if (8 * n_out * 12 > sizeof(errors) / sizeof(double)) return 1;
  double* lanes[8];
  for (int l = 0; l < 8; ++l) lanes[l] = errors + std::size_t(l) * n_out * 12;
  const std::uint64_t r[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  int failures = 0;
  auto k4 = std::make_unique<sins::LaneKernel<S, 4>>(truth, cfg);
  auto k8 = std::make_unique<sins::LaneKernel<S, 8>>(truth, cfg);
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  if (sins::isa_supported(sins::IsaPath::avx2))
    failures += k4->start(r) != sins::Status::ok || sins::lane_flight_avx2<S>(*k4, lanes) != sins::Status::ok;
  if (sins::isa_supported(sins::IsaPath::avx512))
    failures += k8->start(r) != sins::Status::ok || sins::lane_flight_avx512<S>(*k8, lanes) != sins::Status::ok;
  Eigen::internal::set_is_malloc_allowed(true);
  const long used = g_allocations.load() - before;
  std::printf("Monte Carlo lane kernel (%s, six terms): %ld heap allocations\n", sizeof(S) == 4 ? "float" : "double",
              used);
  return failures + (used != 0);
#else
  return 0;
#endif
}

// The aided filter's per-step path: compensation, mechanization, covariance time update, a GNSS
// update with latency (history, Φ over the lag, LU), the gate's rejection and the bad-input paths.
template <class Filter>
static int run_filter(const char* name) {
  using S = typename Filter::Config::NavScalar;
  using In = std::decay_t<decltype(std::declval<typename Filter::Config>().sigma_position_B(0))>;
  using V = sins::Vec3<In>;
  (void)sizeof(S);
  typename Filter::Config cfg;
  cfg.mechanization.gravity.kind = sins::GravityKind::j2;
  cfg.mechanization.gravity.spin_axis_B = sins::Vec3<double>(0.6, 0.8, 0.0);
  cfg.imu.gyro.bias_sigma.setConstant(In(1e-6));
  cfg.imu.accel.bias_sigma.setConstant(In(1e-3));
  cfg.imu.accel.white_noise_density.setConstant(In(1e-4));
  cfg.lever_arm_S = V(In(1), In(0.5), In(-0.2));
  Filter f;
  if (f.configure(cfg) != sins::Status::ok) return 1;
  const sins::NavState<double> x0{0.0, sins::quat_from_euler<double>({1.5, 0.0, 0.0}), sins::Vec3<double>(400, 0, 0),
                                  sins::Vec3<double>(0, 6.4e6, 0)};
  if (f.initialize(x0) != sins::Status::ok) return 1;
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int failures = 0;
  for (int k = 1; k <= 1000; ++k) {
    const V w(In(0.01), In(-0.02), In(0.03));
    const V a(In(15), In(0.1), In(-0.2));
    if (f.step_increment(w * In(0.005), a * In(0.005), 0.005) != sins::Status::ok) ++failures;
    if (k % 100 == 0) {
      sins::GnssFix<double> fix;
      fix.t = f.state().t - 0.2;  // latency: through the history
      fix.r_E = cfg.frame.ecef_from_R_B(f.state().R_B, fix.t);
      fix.v_E = sins::Vec3<double>(1, 2, 3);
      fix.sigma_r_ned.setConstant(3);
      fix.sigma_v_ned.setConstant(0.1);
      fix.has_velocity = true;
      (void)f.update_gnss(fix);  // accepted or gated: both paths are allocation-free
      fix.r_E.x() += 1e4;
      (void)f.update_gnss(fix);  // out of sequence now, or rejected
    }
  }
  (void)f.step_increment(V(In(NAN), In(0), In(0)), V::Zero(), 0.005);
  Eigen::internal::set_is_malloc_allowed(true);
  const long used = g_allocations.load() - before;
  std::printf("%s: %ld heap allocations in 1000 filter steps and 20 GNSS updates\n", name, used);
  if (used != 0) ++failures;
  return failures;
}

// The triad calibration's least squares (analysis/triad_calibration.hpp): add() and solve(),
// the refusal path too, fixed-size to the JacobiSVD.
template <class S>
static int run_triad() {
  using V = Eigen::Matrix<S, 3, 1>;
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int failures = 0;
  sins::TriadLeastSquares<S> ls, up_only;
  for (int p = 0; p < 600; ++p) {
    V x = V::Zero();
    x(p % 3) = (p % 2 ? S(-9.8) : S(9.8));
    if (ls.add(x, x + V::Constant(S(1e-3)), S(10)) != sins::Status::ok) ++failures;
    if (p % 2 == 0 && up_only.add(x, x, S(10)) != sins::Status::ok) ++failures;
  }
  sins::TriadSolution<S> sol;
  if (!ls.solve(sins::triad_all_parameters, sol).ok()) ++failures;
  if (up_only.solve(sins::triad_all_parameters, sol).status != sins::TriadStatus::unobservable) ++failures;
  // The gyro's 21 (b, k, M and the g-sensitivity G, add(x, f, y, w)): the six positions (f = ±g along
  // each axis, ω the Earth rate) and a ±Ω table about each axis up; the table alone is refused.
  sins::GyroTriadLeastSquares<S> gyro, table_only;
  for (int p = 0; p < 600; ++p) {
    V f = V::Zero(), w = V::Zero();
    f(p % 3) = (p % 2 ? S(-9.8) : S(9.8));
    w(p % 3) = (p % 2 ? S(-5e-5) : S(5e-5));
    if (gyro.add(w, f, w + V::Constant(S(1e-6)), S(10)) != sins::Status::ok) ++failures;
    V wt = V::Zero(), ft = V::Zero();
    wt((p / 2) % 3) = (p % 2 ? S(-0.17) : S(0.17));
    ft((p / 2) % 3) = S(9.8);
    if (gyro.add(wt, ft, wt, S(36)) != sins::Status::ok) ++failures;
    if (table_only.add(wt, ft, wt, S(36)) != sins::Status::ok) ++failures;
  }
  sins::TriadSolution<S, 21> gsol;
  if (!gyro.solve(sins::triad_all_gyro_parameters, gsol).ok()) ++failures;
  if (table_only.solve(sins::triad_all_gyro_parameters, gsol).status != sins::TriadStatus::unobservable) ++failures;
  Eigen::internal::set_is_malloc_allowed(true);
  const long used = g_allocations.load() - before;
  std::printf("%s: %ld heap allocations in 600 triad segments, 1800 gyro (21-parameter) segments and 4 solves\n",
              sizeof(S) == 4 ? "float" : "double", used);
  if (used != 0) ++failures;
  return failures;
}

int main() {
  const int f = run_steps<float>() + run_steps<double>() + run_corrupted_steps<float>() + run_corrupted_steps<double>() +
                run_replay<float>() + run_replay<double>() + run_lanes<float>() + run_lanes<double>() +
                run_filter<sins::ErrorStateFilter<double>>("filter double") +
                run_filter<sins::ErrorStateFilter<float>>("filter float") +
                run_filter<sins::ErrorStateFilter<double, sins::ErrorState36>>("filter double, 36 states") +
                run_triad<float>() + run_triad<double>();
  std::printf("%s\n", f == 0 ? "no allocation in the step path" : "FAILED");
  return f == 0 ? 0 : 1;
}
