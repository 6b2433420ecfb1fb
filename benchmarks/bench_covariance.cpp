// benchmarks/bench_covariance.cpp — speed of the linear covariance analysis on the paper's
// scenario: the default launch-vehicle truth (T0 = 0.005 s, 100 001 samples, 500 s) with the
// Table 1 sensors. Reports the six-term error budget (issue 7: "well under a second"; issue 18:
// < 50 ms on one core) beside the joint propagation of the same terms measured in the same run
// (a different algorithm: one augmented covariance, F·P·Fᵀ per step), and all 12 modelled terms,
// in double and float; then the joint propagation of each paper term alone, with the covariance
// stored (the paper job's per-experiment case before it took those from one budget).
//
//   ./build/benchmarks/bench_covariance [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <time.h>

#include "sins/analysis/covariance.hpp"
#include "sins/analysis/error_budget.hpp"
#include "sins/truth/launch_vehicle.hpp"
#include "sins/imu/sensor_presets.hpp"

namespace {

// Thread CPU time (POSIX CLOCK_THREAD_CPUTIME_ID): on a shared machine it is far less sensitive
// to other processes than wall time; both are reported.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Timing {
  double wall{1e300}, cpu{1e300};
};

Timing best_of(int repeats, const std::function<void()>& f) {
  Timing best;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_seconds();
    f();
    const double c1 = thread_cpu_seconds();
    const auto t1 = std::chrono::steady_clock::now();
    best.wall = std::min(best.wall, std::chrono::duration<double>(t1 - t0).count());
    best.cpu = std::min(best.cpu, c1 - c0);
  }
  return best;
}

template <class S>
sins::TruthTrajectory<S> cast_truth(const sins::TruthTrajectory<double>& d) {
  sins::TruthTrajectory<S> t;
  t.dt = S(d.dt);
  for (std::size_t k = 0; k < d.size(); ++k) {
    t.t.push_back(S(d.t[k]));
    t.R_B.push_back(d.R_B[k].cast<S>());
    t.V_B.push_back(d.V_B[k].cast<S>());
    t.q_B_S.push_back(d.q_B_S[k].cast<S>().normalized());
    t.omega_S.push_back(d.omega_S[k].cast<S>());
    t.f_S.push_back(d.f_S[k].cast<S>());
    if (k + 1 < d.size()) {
      t.dtheta_S.push_back(d.dtheta_S[k].cast<S>());
      t.dv_S.push_back(d.dv_S[k].cast<S>());
    }
  }
  return t;
}

template <class S>
void run(const sins::TruthTrajectory<double>& truth_d, int repeats, const char* label) {
  const sins::TruthTrajectory<S> truth = cast_truth<S>(truth_d);
  sins::ImuErrorParams<S> imu = sins::imu_oius1000mm_ce1940<S>(S(0.005));
  imu.gyro.bias_instability_sigma.setConstant(S(1e-6));
  imu.gyro.scale_factor_sigma.setConstant(S(1e-4));
  imu.gyro.misalignment_sigma = S(1e-4);
  imu.accel.bias_instability_sigma.setConstant(S(1e-3));
  imu.accel.scale_factor_sigma.setConstant(S(1e-4));
  imu.accel.misalignment_sigma = S(1e-4);
  const double n = double(truth.size() - 1);
  for (const bool all : {false, true}) {
    sins::CovarianceConfig<S> cfg;
    cfg.terms = all ? sins::covariance_terms() : sins::paper_terms();
    sins::ErrorBudget<S> b;
    sins::CovarianceResult<S> r;
    sins::Status s1 = sins::Status::ok, s2 = sins::Status::ok;
    const Timing tb = best_of(repeats, [&] { s1 = sins::error_budget(truth, imu, cfg, &b); });
    const Timing tj = best_of(repeats, [&] { s2 = sins::propagate_covariance(truth, imu, cfg, &r); });
    if (!is_ok(s1) || !is_ok(s2)) {
      std::printf("failed: %s / %s\n", sins::to_string(s1), sins::to_string(s2));
      std::exit(1);
    }
    const int nt = all ? 12 : 6;
    std::printf("%-6s %2d terms: error_budget %.3f s CPU / %.3f s wall (%.0f ns/step), "
                "joint propagate_covariance %.3f s CPU / %.3f s wall (%.0f ns/step); joint/budget CPU %.1fx\n",
                label, nt, tb.cpu, tb.wall, 1e9 * tb.cpu / n, tj.cpu, tj.wall, 1e9 * tj.cpu / n, tj.cpu / tb.cpu);
  }
  // The paper job's per-experiment case: the joint propagation of one term alone, for each of the six.
  {
    sins::CovarianceConfig<S> cfg;
    sins::CovarianceResult<S> r;
    cfg.store_covariance = true;
    double cpu = 0, wall = 0;
    std::printf("%-6s one term each (joint, store_covariance):", label);
    for (const sins::TermKind k : {sins::TermKind::bias, sins::TermKind::white_noise, sins::TermKind::random_walk})
      for (int sensor = 0; sensor < 2; ++sensor) {
        cfg.terms = sins::TermMask{};
        cfg.terms.bits = sins::TermMask::bit(sensor, k);
        sins::Status s = sins::Status::ok;
        const Timing t = best_of(repeats, [&] { s = sins::propagate_covariance(truth, imu, cfg, &r); });
        if (!is_ok(s)) std::exit(1);
        cpu += t.cpu;
        wall += t.wall;
        std::printf(" %.0f", 1e9 * t.cpu / n);
      }
    std::printf(" ns/step; the six %.3f s CPU / %.3f s wall\n", cpu, wall);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  sins::LaunchVehicleParams<double> params;
  sins::TruthTrajectory<double> truth;
  sins::LaunchVehicleSolution<double> sol;
  const auto t0 = std::chrono::steady_clock::now();
  const sins::Status s = sins::launch_vehicle_truth(params, 0.005, &truth, &sol);
  const double tt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!is_ok(s)) {
    std::printf("launch_vehicle_truth failed: %s\n", sins::to_string(s));
    return 1;
  }
  std::printf("truth: %zu samples (T0 = 0.005 s, %.0f steps) in %.2f s; best of %d\n", truth.size(),
              double(truth.size() - 1), tt, repeats);
  run<double>(truth, repeats, "double");
  run<float>(truth, repeats, "float");
  return 0;
}
