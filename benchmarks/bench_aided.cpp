// benchmarks/bench_aided.cpp — the GNSS-aided filter's costs beside the unaided figures of the same
// run (one core, the default 500 s ascent at T0 = 5 ms, N = 2 coning samples, 15 states):
//  * IMU samples per second: the mechanization alone (baseline) and the filter (compensation,
//    mechanization, covariance time update every update interval);
//  * one GNSS update (position + velocity, 6-dof, Joseph form, feedback), µs;
//  * realization-steps per second of one Monte Carlo realization: sensor model + mechanization
//    (the unaided scalar kernel's work) against sensor model + filter with 1 Hz fixes;
//  * the library's Monte Carlo runs (one thread, 1 Hz fixes; 8 realizations, 64 for the scheduled
//    gain): the unaided engine (SIMD lanes if the CPU has them, and the scalar kernel) against the
//    aided one with the per-realization and the scheduled gain (analysis/aided_monte_carlo.hpp),
//    the schedule's one filter run along the truth included (its share falls as 1/runs);
//  * the aided covariance (analysis/aided_covariance.hpp) of the whole ascent, s.
// Not a test: it prints figures. Build: cmake --build build --target bench_aided.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "sins/sins.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

sins::ErrorStateFilterConfig<double> filter_config(const sins::LaunchVehicleParams<double>& p) {
  sins::ErrorStateFilterConfig<double> c;
  c.mechanization.gravity = p.gravity();
  c.frame = p.site.base_frame();
  c.imu.gyro.bias_sigma = sins::Vec3<double>::Constant(5e-6);
  c.imu.gyro.white_noise_density = sins::Vec3<double>::Constant(3e-6);
  c.imu.accel.bias_sigma = sins::Vec3<double>::Constant(5e-3);
  c.imu.accel.white_noise_density = sins::Vec3<double>::Constant(5e-4);
  return c;
}

sins::GnssFix<double> fix_at(const sins::TruthTrajectory<double>& T, const sins::BaseFrame<double>& B, std::size_t k) {
  sins::GnssFix<double> f;
  f.t = T.t[k];
  f.r_E = B.ecef_from_R_B(T.R_B[k], f.t);
  const sins::Vec3<double> w(0, 0, sins::Constants<double>::earth_rate());
  f.v_E = B.C_B_E(f.t).transpose() * T.V_B[k] - w.cross(f.r_E);
  f.sigma_r_ned = sins::Vec3<double>::Constant(3);
  f.sigma_v_ned = sins::Vec3<double>::Constant(0.1);
  f.has_velocity = true;
  return f;
}

}  // namespace

int main() {
  sins::LaunchVehicleParams<double> p;
  sins::TruthTrajectory<double> T;
  sins::LaunchVehicleSolution<double> sol;
  if (sins::launch_vehicle_truth(p, 0.005, &T, &sol) != sins::Status::ok) return 1;
  const std::size_t n = T.t.size();
  const auto cfg = filter_config(p);
  double sink = 0;
  std::printf("aided navigation on the 500 s ascent (%zu samples, T0 = 5 ms, N = 2), one core, best of 3\n", n);

  double mech = 1e30, filt = 1e30, upd = 1e30, mc_u = 1e30, mc_a = 1e30, cov = 1e30;
  double run_lanes = 1e30, run_scalar = 1e30, run_per = 1e30, run_sched = 1e30;
  sins::IsaPath lanes_path = sins::IsaPath::scalar;
  sins::MonteCarloConfig<double> mcc;
  mcc.imu = cfg.imu;
  mcc.terms = sins::TermMask::all();
  mcc.runs = 8;
  mcc.threads = 1;
  mcc.mechanization = cfg.mechanization;
  sins::AidingConfig<double> aiding;
  aiding.filter = cfg;
  aiding.gnss.first_fix_t = 1;
  aiding.gnss.sigma_r_white_ned = sins::Vec3<double>::Constant(3);
  aiding.gnss.sigma_v_white_ned = sins::Vec3<double>::Constant(0.1);
  for (int rep = 0; rep < 3; ++rep) {
    {  // baseline: the mechanization alone
      sins::Mechanization<double> m(cfg.mechanization);
      (void)m.initialize(T.state(0));
      const auto t0 = Clock::now();
      for (std::size_t k = 1; k < n; ++k) (void)m.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt);
      mech = std::min(mech, seconds_since(t0));
      sink += m.state().R_B.x();
    }
    {  // the filter's time path, no fixes
      sins::ErrorStateFilter<double> f;
      (void)f.configure(cfg);
      (void)f.initialize(T.state(0));
      const auto t0 = Clock::now();
      for (std::size_t k = 1; k < n; ++k) (void)f.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt);
      filt = std::min(filt, seconds_since(t0));
      sink += f.covariance()(0, 0);
    }
    {  // one GNSS update, repeated on copies of a filter 100 s into the ascent
      sins::ErrorStateFilter<double> f;
      (void)f.configure(cfg);
      (void)f.initialize(T.state(0));
      for (std::size_t k = 1; k <= 20000; ++k) (void)f.step_increment(T.dtheta_S[k - 1], T.dv_S[k - 1], T.dt);
      const auto fix = fix_at(T, cfg.frame, 20000);
      const int reps = 2000;
      double acc = 0;
      for (int i = 0; i < reps; ++i) {
        sins::ErrorStateFilter<double> g = f;
        const auto t0 = Clock::now();
        (void)g.update_gnss(fix);
        acc += seconds_since(t0);
        sink += g.covariance()(0, 0);
      }
      upd = std::min(upd, acc / reps);
    }
    {  // one Monte Carlo realization: unaided (sensor model + mechanization) and aided (+ filter, 1 Hz fixes)
      sins::SensorErrorModel<double> gy, ac;
      (void)gy.configure(cfg.imu.gyro, T.dt);
      (void)ac.configure(cfg.imu.accel, T.dt);
      gy.start_run(1, 0, sins::SensorId::gyro);
      ac.start_run(1, 0, sins::SensorId::accel);
      sins::Mechanization<double> m(cfg.mechanization);
      (void)m.initialize(T.state(0));
      auto t0 = Clock::now();
      for (std::size_t k = 1; k < n; ++k)
        (void)m.step_increment(gy.corrupt_increment(T.dtheta_S[k - 1]), ac.corrupt_increment(T.dv_S[k - 1]), T.dt);
      mc_u = std::min(mc_u, seconds_since(t0));
      sink += m.state().R_B.x();
      gy.start_run(1, 0, sins::SensorId::gyro);
      ac.start_run(1, 0, sins::SensorId::accel);
      sins::ErrorStateFilter<double> f;
      (void)f.configure(cfg);
      (void)f.initialize(T.state(0));
      t0 = Clock::now();
      for (std::size_t k = 1; k < n; ++k) {
        (void)f.step_increment(gy.corrupt_increment(T.dtheta_S[k - 1]), ac.corrupt_increment(T.dv_S[k - 1]), T.dt);
        if (k % 200 == 0) (void)f.update_gnss(fix_at(T, cfg.frame, k));
      }
      mc_a = std::min(mc_a, seconds_since(t0));
      sink += f.state().R_B.x();
    }
    {  // the library's Monte Carlo runs (header comment)
      sins::MonteCarloOutput out;
      auto timed = [&](auto&& run) {
        const auto t0 = Clock::now();
        if (run() != sins::Status::ok) std::printf("a Monte Carlo run failed\n");
        sink += out.moments.mean.empty() ? 0.0 : out.moments.mean.back();
        return seconds_since(t0);
      };
      auto c = mcc;
      run_lanes = std::min(run_lanes, timed([&] { return sins::run_monte_carlo(T, c, out); }));
      lanes_path = out.isa;
      c.isa = sins::IsaPath::scalar;
      run_scalar = std::min(run_scalar, timed([&] { return sins::run_monte_carlo(T, c, out); }));
      aiding.gain = sins::AidedGain::per_realization;
      run_per = std::min(run_per, timed([&] { return sins::run_aided_monte_carlo(T, mcc, aiding, out); }));
      aiding.gain = sins::AidedGain::scheduled;
      auto c64 = mcc;
      c64.runs = 64;
      run_sched = std::min(run_sched, timed([&] { return sins::run_aided_monte_carlo(T, c64, aiding, out); }) / 8);
    }
    {  // the aided covariance of the whole ascent, 1 Hz position + velocity
      sins::AidedCovarianceConfig<> c;
      c.filter = cfg;
      c.truth_imu = cfg.imu;
      c.gnss.sigma_r_white_ned = sins::Vec3<double>::Constant(3);
      c.gnss.sigma_v_white_ned = sins::Vec3<double>::Constant(0.1);
      c.gnss.first_fix_t = 1;
      sins::AidedCovarianceResult<15> r;
      const auto t0 = Clock::now();
      (void)sins::aided_covariance(T, c, &r);
      cov = std::min(cov, seconds_since(t0));
      sink += r.P_true.empty() ? 0.0 : r.P_true.back()(0, 0);
    }
  }
  const double steps = double(n - 1);
  std::printf("mechanization alone (baseline)         %8.2f M samples/s  (%.3f us/sample)\n", steps / mech / 1e6, 1e6 * mech / steps);
  std::printf("filter time path (15 states)           %8.2f M samples/s  (%.3f us/sample, %.1fx the baseline)\n",
              steps / filt / 1e6, 1e6 * filt / steps, filt / mech);
  std::printf("one GNSS update (position + velocity)  %8.2f us\n", 1e6 * upd);
  std::printf("Monte Carlo realization, unaided       %8.2f M realization-steps/s\n", steps / mc_u / 1e6);
  std::printf("Monte Carlo realization, aided (1 Hz)  %8.2f M realization-steps/s  (%.1fx the unaided cost)\n",
              steps / mc_a / 1e6, mc_a / mc_u);
  const double rs = steps * double(mcc.runs);
  std::printf("Monte Carlo run, unaided, %-6s lanes    %8.2f M realization-steps/s  (baseline)\n",
              sins::to_string(lanes_path), rs / run_lanes / 1e6);
  std::printf("Monte Carlo run, unaided, scalar kernel  %8.2f M realization-steps/s  (%.1fx the baseline's cost)\n",
              rs / run_scalar / 1e6, run_scalar / run_lanes);
  std::printf("Monte Carlo run, aided, own gain         %8.2f M realization-steps/s  (%.1fx the baseline's cost, %.1fx the scalar's)\n",
              rs / run_per / 1e6, run_per / run_lanes, run_per / run_scalar);
  std::printf("Monte Carlo run, aided, scheduled gain   %8.2f M realization-steps/s  (%.1fx the baseline's cost, %.1fx the scalar's)\n",
              rs / run_sched / 1e6, run_sched / run_lanes, run_sched / run_scalar);
  std::printf("aided covariance of the 500 s ascent   %8.3f s\n", cov);
  std::printf("  (checksum %g)\n", sink);
  return 0;
}
