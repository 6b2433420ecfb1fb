// benchmarks/bench_random.cpp — throughput of the normal streams (random.hpp), of one sensor triad
// (sensor_model.hpp) and of the Allan deviation (allan.hpp). A timing, not a test: run by hand,
// e.g. ./build/benchmarks/bench_random. Prints M normals/s, M samples/s and seconds.
#include <chrono>
#include <cstdio>
#include <vector>

#include "sins/random.hpp"

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class S>
void bench_fill(const char* name) {
  sins::NormalStream s({42, 7, sins::SensorId::gyro, sins::ErrorTerm::white_noise});
  std::vector<S> buf(1 << 14);
  const std::size_t reps = 4000;  // 65.5 M normals
  double checksum = 0;
  const auto t0 = Clock::now();
  for (std::size_t r = 0; r < reps; ++r) {
    s.fill(buf.data(), buf.size());
    checksum += static_cast<double>(buf[r % buf.size()]);
  }
  const double t = seconds_since(t0);
  std::printf("NormalStream::fill<%s>: %.1f M normals/s (checksum %.3f)\n", name,
              static_cast<double>(reps * buf.size()) / t * 1e-6, checksum);
}

template <class S>
void bench_next(const char* name) {
  sins::NormalStream s({42, 7, sins::SensorId::gyro, sins::ErrorTerm::random_walk});
  const std::size_t n = 50000000;
  S acc = 0;
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < n; ++i) acc += s.next<S>();
  const double t = seconds_since(t0);
  std::printf("NormalStream::next<%s>: %.1f M normals/s (sum %.3f)\n", name, static_cast<double>(n) / t * 1e-6,
              static_cast<double>(acc));
}
}  // namespace

int main() {
  bench_fill<double>("double");
  bench_fill<float>("float");
  bench_next<double>("double");
  bench_next<float>("float");
  return 0;
}
