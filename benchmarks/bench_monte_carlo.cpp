// benchmarks/bench_monte_carlo.cpp — whole Monte Carlo realizations of the paper scenario
// (500 s at T0 = 5 ms: 100 000 IMU samples each): ideal, one error term, all six paper terms, on
// 1 and 2 threads, for every instruction-set path this CPU has (analysis/isa.hpp). Prints
// realization-steps/s per core and each lane path's ratio to the scalar kernel measured in the
// same run (same case, same thread count, just before). Each figure is the best of `repeats`
// runs (the machine may be shared). Not a test.
//   bench_monte_carlo [runs = 64] [repeats = 3]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "sins/analysis/monte_carlo.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/truth/launch_vehicle.hpp"

namespace {

template <class S>
double steps_per_core(const sins::TruthTrajectory<double>& truth, const char* const* terms, int nterms, unsigned threads,
                      std::uint64_t runs, sins::IsaPath isa, int repeats) {
  sins::MonteCarloConfig<S> cfg;
  cfg.imu = sins::imu_oius1000mm_ce1940<S>(S(truth.dt));
  for (int i = 0; i < nterms; ++i)
    if (cfg.terms.add(terms[i]) != sins::Status::ok) std::abort();
  cfg.runs = runs;
  cfg.threads = threads;
  cfg.seed = 7;
  cfg.isa = isa;
  double best = 0;
  for (int r = 0; r < repeats; ++r) {
    sins::MonteCarloOutput out;
    const auto t0 = std::chrono::steady_clock::now();
    if (sins::run_monte_carlo(truth, cfg, out) != sins::Status::ok || out.isa != isa) std::abort();
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, double(runs) * double(truth.size() - 1) / sec / threads);
  }
  return best;
}

template <class S>
void bench(const sins::TruthTrajectory<double>& truth, const char* label, const char* const* terms, int nterms,
           unsigned threads, std::uint64_t runs, int repeats) {
  const double scalar = steps_per_core<S>(truth, terms, nterms, threads, runs, sins::IsaPath::scalar, repeats);
  std::printf("%-6s %-28s %u thread%s  scalar %6.1f M", sizeof(S) == 4 ? "float" : "double", label, threads,
              threads > 1 ? "s" : " ", scalar / 1e6);
  for (sins::IsaPath p : {sins::IsaPath::avx2, sins::IsaPath::avx512}) {
    if (!sins::isa_supported(p)) continue;
    const double lanes = steps_per_core<S>(truth, terms, nterms, threads, runs, p, repeats);
    std::printf("  %-6s %6.1f M (x%.2f)", sins::to_string(p), lanes / 1e6, lanes / scalar);
  }
  std::printf("   realization-steps/s per core\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t runs = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 64;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  sins::TruthTrajectory<double> truth;
  sins::LaunchVehicleSolution<double> sol;
  const auto t0 = std::chrono::steady_clock::now();
  if (sins::launch_vehicle_truth(sins::LaunchVehicleParams<double>{}, 0.005, &truth, &sol) != sins::Status::ok) {
    std::printf("scenario failed\n");
    return 1;
  }
  std::printf("paper scenario: %zu samples, solved and generated in %.2f s; %llu realizations per case, best of %d\n",
              truth.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              static_cast<unsigned long long>(runs), repeats);
  static const char* one[] = {"gyro.white_noise"};
  static const char* all[] = {"gyro.bias",  "gyro.white_noise",  "gyro.random_walk",
                              "accel.bias", "accel.white_noise", "accel.random_walk"};
  static const char* none[] = {nullptr};
  for (unsigned th : {1u, 2u}) {
    bench<double>(truth, "ideal (no term)", none, 0, th, runs, repeats);
    bench<double>(truth, "one term (gyro.white_noise)", one, 1, th, runs, repeats);
    bench<double>(truth, "all six paper terms", all, 6, th, runs, repeats);
    bench<float>(truth, "all six paper terms", all, 6, th, runs, repeats);
  }
  return 0;
}
