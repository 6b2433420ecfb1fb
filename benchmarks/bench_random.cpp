// benchmarks/bench_random.cpp — throughput of the normal streams (random.hpp), of one sensor triad
// (sensor_model.hpp) and of the Allan deviation (allan.hpp). A timing, not a test: run by hand,
// e.g. ./build/benchmarks/bench_random. Prints M normals/s, M samples/s and seconds (CPU time).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "sins/analysis/allan.hpp"
#include "sins/analysis/isa.hpp"
#include "sins/imu/random.hpp"
#include "sins/imu/random_lanes.hpp"
#include "sins/imu/sensor_model.hpp"
#include "sins/imu/sensor_presets.hpp"

namespace {
// Process CPU time, not wall time: on a shared machine it measures the throughput of one core
// while this process runs on it (single-threaded benchmark).
struct Clock {
  using time_point = std::clock_t;
  static time_point now() { return std::clock(); }
};
double seconds_since(Clock::time_point t0) { return static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC; }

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
// A whole IMU realization with the seed paper's terms on: gyro and accelerometer each with
// bias + white noise + random walk (12 normals per sample), increment form.
template <class S>
void bench_imu(const char* name) {
  using V = sins::Vec3<S>;
  const S T0 = S(0.005);
  sins::SensorErrorModel<S> g, a;
  if (g.configure(sins::gyro_oius1000mm<S>(T0), T0) != sins::Status::ok ||
      a.configure(sins::accel_ce1940<S>(T0), T0) != sins::Status::ok)
    return;
  const std::size_t runs = 100, n = 100000;  // 100 realizations of the paper's 500 s at 200 Hz
  V acc = V::Zero();
  const auto t0 = Clock::now();
  for (std::size_t r = 0; r < runs; ++r) {
    g.start_run(1, r, sins::SensorId::gyro);
    a.start_run(1, r, sins::SensorId::accel);
    const V w(S(1e-3), S(-2e-3), S(5e-4)), f(S(0.1), S(0.05), S(-0.02));
    for (std::size_t k = 0; k < n; ++k) {
      acc += g.corrupt_increment(w);
      acc += a.corrupt_increment(f);
    }
  }
  const double t = seconds_since(t0);
  std::printf("SensorErrorModel gyro+accel, 12 normals/sample <%s>: %.1f M IMU samples/s (%.3g)\n", name,
              static_cast<double>(runs * n) / t * 1e-6, static_cast<double>(acc.sum()));
}

#if SINS_HAVE_LANES
// W streams (realizations 0 … W−1 of one term) drawn in lanes (random_lanes.hpp), three normals
// per lane at a time as the lane kernel draws them, beside the same W streams filled one by one
// (the scalar baseline, same run). Prints ns per normal.
template <int W>
double draw_lanes(sins::NormalLanes<W>& g, std::size_t triples) noexcept {
  sins::Pack<double, W> acc(0.0);
  for (std::size_t i = 0; i < triples; ++i) {
    sins::Pack<double, W> a{}, b{}, c{};
    g.next3(a, b, c);
    acc = acc + a + b + c;
  }
  return acc[0];
}
SINS_TARGET_AVX2 double draw_avx2(sins::NormalLanes<4>& g, std::size_t n) noexcept { return draw_lanes(g, n); }
SINS_TARGET_AVX512 double draw_avx512(sins::NormalLanes<8>& g, std::size_t n) noexcept { return draw_lanes(g, n); }

template <int W, class Draw>
void bench_lanes(const char* name, Draw draw) {
  const std::size_t triples = 1024 * 1953;  // ≈ 2·10⁶, whole baseline chunks
  std::vector<sins::NormalStream> s;
  std::vector<sins::NormalStream*> p;
  for (int l = 0; l < W; ++l) s.emplace_back(sins::StreamKey{42, std::uint64_t(l), sins::SensorId::gyro, sins::ErrorTerm::white_noise});
  for (auto& x : s) p.push_back(&x);
  std::vector<double> buf(3 * 1024);  // the baseline fills a cache-resident buffer, chunk by chunk
  double checksum = 0;
  auto t0 = Clock::now();
  for (auto& x : s) {
    for (std::size_t done = 0; done < 3 * triples; done += buf.size()) {
      x.fill(buf.data(), buf.size());
      checksum += buf.back();
    }
  }
  const double t_scalar = seconds_since(t0);
  for (auto& x : s) x = sins::NormalStream(x.key());
  sins::NormalLanes<W> g;
  g.attach(p.data());
  t0 = Clock::now();
  checksum += draw(g, triples);
  const double t_lanes = seconds_since(t0);
  const double n = double(3 * triples * std::size_t(W));
  std::printf("NormalLanes<%d> (%s): %.2f ns/normal, %d NormalStream::fill: %.2f ns/normal (x%.2f) (%.3f)\n", W, name,
              t_lanes / n * 1e9, W, t_scalar / n * 1e9, t_scalar / t_lanes, checksum);
}
#endif

void bench_allan() {
  const std::size_t n = 10000000;
  std::vector<double> x(n);
  sins::NormalStream s({3, 0, sins::SensorId::gyro, sins::ErrorTerm::white_noise});
  s.fill(x.data(), n);
  sins::AllanResult<double> r;
  const auto t0 = Clock::now();
  if (sins::allan_deviation<double>(x, 0.005, r) != sins::Status::ok) return;
  std::printf("allan_deviation, 1e7 samples, %zu octave taus: %.3f s\n", r.size(), seconds_since(t0));
}
}  // namespace

int main() {
  bench_fill<double>("double");
  bench_fill<float>("float");
  bench_next<double>("double");
  bench_next<float>("float");
  bench_imu<double>("double");
  bench_imu<float>("float");
#if SINS_HAVE_LANES
  if (sins::isa_supported(sins::IsaPath::avx2)) bench_lanes<4>("avx2", draw_avx2);
  if (sins::isa_supported(sins::IsaPath::avx512)) bench_lanes<8>("avx512", draw_avx512);
#endif
  bench_allan();
  return 0;
}
