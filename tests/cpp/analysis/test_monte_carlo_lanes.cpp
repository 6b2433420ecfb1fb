// Tests of sins/analysis/monte_carlo_lanes.hpp and sins/analysis/isa.hpp: the lane kernel on every
// instruction-set path this CPU has gives the scalar kernel's bits (moments and every kept curve)
// for each error term alone and all together, in double and float, on 1 and 2 threads, over
// branches of the step that a lane can take on its own; the random streams give the same normals
// when their refill is compiled for the lane targets; and the dispatch refuses what the CPU lacks.
// The cases tagged [isa_path] run once per lane path under ctest (cpp:avx2:…, cpp:avx512:…) and
// are skipped, visibly and counted, where the CPU lacks the path (isa_selection.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "isa_selection.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "synthetic_truth.hpp"

using sins::IsaPath;
using sins::Status;
using sins_test::lane_paths;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool same_bits(const sins::ErrorMoments& a, const sins::ErrorMoments& b) {
  return a.count == b.count && same_bits(a.mean, b.mean) && same_bits(a.m2, b.m2);
}

bool compares(IsaPath p) {
  for (IsaPath q : lane_paths())
    if (q == p) return true;
  return false;
}

// Error parameters large enough that every term moves the errors well above round-off.
template <class S>
sins::ImuErrorParams<S> strong_errors() {
  sins::ImuErrorParams<S> p;
  auto& g = p.gyro;
  auto& a = p.accel;
  g.bias_sigma.setConstant(S(1e-5));
  g.white_noise_density.setConstant(S(1e-4));
  g.rate_random_walk.setConstant(S(1e-5));
  g.bias_instability_sigma.setConstant(S(2e-5));
  g.bias_instability_time = S(50);
  g.scale_factor_sigma.setConstant(S(1e-4));
  g.misalignment_sigma = S(1e-4);
  g.g_sensitivity_sigma = S(1e-6);  // ≈ 2 °/h/g per element (acts where f ≠ 0: thrust_truth)
  g.quantization.setConstant(S(1e-7));
  g.range = S(10);  // rad/s: the 2 rad/s spin is inside it
  a.bias_sigma.setConstant(S(0.06));
  a.white_noise_density.setConstant(S(1e-3));
  a.rate_random_walk.setConstant(S(1e-4));
  a.bias_instability_sigma.setConstant(S(1e-3));
  a.bias_instability_time = S(30);
  a.scale_factor_sigma.setConstant(S(1e-4));
  a.misalignment_sigma = S(1e-4);
  a.quantization.setConstant(S(1e-5));
  a.range = S(0.05);  // m/s²: the white noise saturates the free-fall accelerometer (f = 0) often
  return p;
}

struct Case {
  std::vector<double> curves;
  sins::ErrorMoments moments;
  IsaPath ran{IsaPath::automatic};
};

template <class S>
Case run(const sins::TruthTrajectory<double>& truth, sins::MonteCarloConfig<S> cfg, IsaPath isa) {
  cfg.isa = isa;
  Case c;
  c.curves.assign(cfg.runs * sins::output_count(truth.size(), cfg.output_stride) * sins::error_components, 0.0);
  sins::MonteCarloOutput out;
  const char* what = "";
  const Status s = sins::run_monte_carlo(truth, cfg, out, c.curves.data(), {}, &what);
  INFO("status " << sins::to_string(s) << " (" << what << ")");
  REQUIRE(s == Status::ok);
  c.moments = out.moments;
  c.ran = out.isa;
  return c;
}

// Scalar kernel vs every lane path on the same configuration: identical moments and curves,
// and the lane path really ran (not a silent fallback).
template <class S>
void compare_paths(const sins::TruthTrajectory<double>& truth, const sins::MonteCarloConfig<S>& cfg,
                   const std::string& label) {
  const Case ref = run(truth, cfg, IsaPath::scalar);
  REQUIRE(ref.ran == IsaPath::scalar);
  for (IsaPath p : lane_paths()) {
    const Case c = run(truth, cfg, p);
    INFO(label << ", " << (sizeof(S) == 4 ? "float" : "double") << ", " << sins::to_string(p) << ", "
               << cfg.threads << " thread(s)");
    CHECK(c.ran == p);
    CHECK(same_bits(ref.moments, c.moments));
    CHECK(same_bits(ref.curves, c.curves));
  }
}

template <class S>
sins::MonteCarloConfig<S> base_config(unsigned threads) {
  sins::MonteCarloConfig<S> cfg;
  cfg.imu = strong_errors<S>();
  cfg.runs = 13;  // not a multiple of the lane width: the last group is padded
  cfg.seed = 2024;
  cfg.threads = threads;
  cfg.output_stride = 100;
  return cfg;
}

}  // namespace

TEMPLATE_TEST_CASE("lane kernel: the scalar kernel's bits for each term alone and all together", "[monte_carlo][lanes][isa_path]",
                   float, double) {
  using S = TestType;
  REQUIRE(!lane_paths().empty());  // under ctest --isa names one, and a CPU without it skipped the run
  // 2 rad/s about z: |φ| = 2e-2 rad per 10 ms update, above Constants::small_angle(), so the exp
  // map takes its sin/cos branch (1e-3 rad/s below: the Taylor branch); the orbit under central
  // gravity exercises the gravity term and its cache.
  const auto fast = sins_test::orbit_truth(4.0, 0.005, 2.0);
  const auto slow = sins_test::orbit_truth(4.0, 0.005, 1e-3);
  std::vector<std::string> terms;
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < sins::term_kind_count; ++k)
      if (sins::is_sensor_term(s, sins::TermKind(k)))
        terms.push_back(std::string(s == 0 ? "gyro." : "accel.") + sins::term_kind_names[k]);
  // The g-sensitivity needs a specific force (the orbit is in free fall): 20 m/s² of thrust along
  // body x on a body spinning at 2 rad/s, in free space; its fixed part too.
  const auto thrust = sins_test::thrust_truth(4.0, 0.005, 2.0, 20.0);
  for (unsigned threads : {1u, 2u}) {
    auto gs = base_config<S>(threads);
    REQUIRE(gs.terms.add("gyro.g_sensitivity") == Status::ok);
    REQUIRE(gs.terms.add("gyro.white_noise") == Status::ok);
    gs.mechanization.gravity_on = false;
    gs.imu.gyro.g_sensitivity << S(3e-7), S(-1e-7), S(2e-7), S(1e-7), S(4e-7), S(-2e-7), S(-3e-7), S(2e-7), S(1e-7);
    compare_paths(thrust, gs, "gyro.g_sensitivity (thrust, 2 rad/s)");
    for (const auto& term : terms) {
      auto cfg = base_config<S>(threads);
      REQUIRE(cfg.terms.add(term.c_str()) == Status::ok);
      compare_paths(fast, cfg, term + " (2 rad/s)");
    }
    auto all = base_config<S>(threads);
    for (const auto& term : terms) REQUIRE(all.terms.add(term.c_str()) == Status::ok);
    compare_paths(fast, all, "all terms (2 rad/s)");
    compare_paths(slow, all, "all terms (1e-3 rad/s)");
    auto ideal = base_config<S>(threads);
    compare_paths(slow, ideal, "ideal mode");
  }
}

TEMPLATE_TEST_CASE("lane kernel: identity over coning samples, j2 gravity, block sizes and chunks",
                   "[monte_carlo][lanes][isa_path]", float, double) {
  using S = TestType;
  REQUIRE(!lane_paths().empty());
  const auto truth = sins_test::orbit_truth(3.0, 0.005, 0.7);
  auto cfg = base_config<S>(2);
  for (const char* t : {"gyro.white_noise", "gyro.random_walk", "accel.bias", "accel.white_noise", "gyro.scale_factor"})
    REQUIRE(cfg.terms.add(t) == Status::ok);
  for (int n : {1, 3, 4}) {
    auto c = cfg;
    c.mechanization.coning_samples = n;
    c.output_stride = 120;  // a multiple of 1, 3 and 4
    compare_paths(truth, c, "coning_samples " + std::to_string(n));
  }
  auto j2 = cfg;
  j2.mechanization.gravity.kind = sins::GravityKind::j2;
  j2.mechanization.gravity.spin_axis_B = sins::Vec3<double>(0.3, 0.4, std::sqrt(1 - 0.25));
  compare_paths(truth, j2, "j2 gravity");
  for (std::size_t bs : {std::size_t(1), std::size_t(3), std::size_t(16)}) {  // below and above the width
    auto c = cfg;
    c.block_size = bs;
    c.runs = 21;
    compare_paths(truth, c, "block_size " + std::to_string(bs));
  }
  auto chunk = cfg;  // an aligned chunk of a study: blocks [2, 4) of 4 realizations
  chunk.runs = 21;
  chunk.first_block = 2;
  chunk.end_block = 4;
  const Case ref = run(truth, chunk, IsaPath::scalar);
  for (IsaPath p : lane_paths()) {
    INFO("chunk, " << sins::to_string(p));
    const Case c = run(truth, chunk, p);
    CHECK(same_bits(ref.moments, c.moments));
    CHECK(same_bits(ref.curves, c.curves));
  }
}

TEST_CASE("lane kernel: the paths a configuration is not covered by run the scalar kernel and say so",
          "[monte_carlo][lanes][isa_path]") {
  REQUIRE(!lane_paths().empty());
  const auto truth = sins_test::orbit_truth(2.0, 0.005, 0.5);
  auto cfg = base_config<double>(1);
  REQUIRE(cfg.terms.add("gyro.white_noise") == Status::ok);
  cfg.form = sins::ImuForm::rates;
  cfg.mechanization.coning_samples = 1;
  for (IsaPath p : lane_paths()) CHECK(run(truth, cfg, p).ran == IsaPath::scalar);
  auto w = base_config<double>(1);
  w.mechanization.gravity.kind = sins::GravityKind::wgs84;
  w.mechanization.gravity.spin_axis_B = sins::Vec3<double>(0, 0, 1);
  for (IsaPath p : lane_paths()) CHECK(run(truth, w, p).ran == IsaPath::scalar);
}

TEST_CASE("lane kernel: a non-finite sample gives the scalar kernel's status", "[monte_carlo][lanes][status][isa_path]") {
  REQUIRE(!lane_paths().empty());
  auto truth = sins_test::orbit_truth(2.0, 0.005, 1e-3);
  truth.dtheta_S[150].x() = std::numeric_limits<double>::quiet_NaN();  // every realization fails there
  auto cfg = base_config<double>(1);
  REQUIRE(cfg.terms.add("gyro.white_noise") == Status::ok);
  std::vector<IsaPath> paths = lane_paths();
  paths.insert(paths.begin(), IsaPath::scalar);
  for (IsaPath p : paths) {
    cfg.isa = p;
    sins::MonteCarloOutput out;
    out.first_run = 77;
    const char* what = "";
    INFO(sins::to_string(p));
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::non_finite_input);
    CHECK(std::string(what) == "realization");
    CHECK(out.first_run == 77);  // untouched
  }
}

#if SINS_HAVE_LANES
namespace {
// The stream's refill compiled for the lane targets (as inside the lane kernel).
SINS_TARGET_AVX2 void fill_avx2(sins::NormalStream& s, double* out, std::size_t n) noexcept { s.fill(out, n); }
SINS_TARGET_AVX512 void fill_avx512(sins::NormalStream& s, double* out, std::size_t n) noexcept { s.fill(out, n); }
}  // namespace

TEST_CASE("random streams: 2 million normals with the same bits when refilled by AVX2 and AVX-512 code", "[random][lanes][isa_path]") {
  REQUIRE(!lane_paths().empty());
  // Both ziggurat paths are covered: ≈1.5 % of the words fall outside their rectangle, i.e.
  // ≈ 30 000 slow-path normals (wedge and tail) here.
  constexpr std::size_t n = 500000;
  std::vector<double> ref(n), got(n);
  for (std::uint64_t r : {std::uint64_t(0), std::uint64_t(123456789)}) {
    for (sins::ErrorTerm t : {sins::ErrorTerm::white_noise, sins::ErrorTerm::random_walk}) {
      const sins::StreamKey key{42, r, sins::SensorId::accel, t};
      sins::NormalStream a(key);
      a.fill(ref.data(), n);
      if (compares(IsaPath::avx2)) {
        sins::NormalStream b(key);
        fill_avx2(b, got.data(), n);
        CHECK(same_bits(ref, got));
      }
      if (compares(IsaPath::avx512)) {
        sins::NormalStream b(key);
        fill_avx512(b, got.data(), n);
        CHECK(same_bits(ref, got));
      }
    }
  }
}
#endif

#if SINS_HAVE_LANES
namespace {
// n_triples three-normal draws of W streams through NormalLanes<W> in the lane target's code (as
// inside the lane kernel): out[(3i + c)·W + l] = draw c of triple i in lane l.
template <int W>
void draw_lanes(sins::NormalLanes<W>& g, std::size_t n_triples, double* out) noexcept {
  for (std::size_t i = 0; i < n_triples; ++i) {
    sins::Pack<double, W> a{}, b{}, c{};
    g.next3(a, b, c);
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      out[(3 * i) * W + l] = a[l];
      out[(3 * i + 1) * W + l] = b[l];
      out[(3 * i + 2) * W + l] = c[l];
    }
  }
}
SINS_TARGET_AVX2 void draw_avx2(sins::NormalLanes<4>& g, std::size_t n, double* out) noexcept { draw_lanes(g, n, out); }
SINS_TARGET_AVX512 void draw_avx512(sins::NormalLanes<8>& g, std::size_t n, double* out) noexcept { draw_lanes(g, n, out); }

// Lanes l = 0 … W−1 hold realizations r0 + l·stride (stride 2^32 + 1 moves both counter words)
// after `skip[l]` normals were taken from each stream; every normal must be the stream's own
// (a scalar NormalStream of the same key, filled on its own), and each stream must continue with
// its next normal afterwards (the lanes advanced it as if it had drawn them itself).
template <int W, class Draw>
void check_lanes(Draw draw, std::uint64_t r0, std::uint64_t stride, const std::size_t* skip, std::size_t n_triples) {
  const std::size_t n = 3 * n_triples;
  std::vector<sins::NormalStream> streams;
  std::vector<sins::NormalStream*> ptr(W);
  std::vector<double> sink(600);
  streams.reserve(W);
  for (std::size_t l = 0; l < std::size_t(W); ++l) {
    streams.emplace_back(sins::StreamKey{2026, r0 + l * stride, sins::SensorId::gyro, sins::ErrorTerm::random_walk});
    streams[l].fill(sink.data(), skip[l]);
    ptr[l] = &streams[l];
  }
  sins::NormalLanes<W> g;
  g.attach(ptr.data());
  std::vector<double> got(n * W);
  draw(g, n_triples, got.data());
  std::vector<double> ref(n + 1), lane(n);
  std::size_t mismatches = 0, continued = 0;
  for (std::size_t l = 0; l < std::size_t(W); ++l) {
    sins::NormalStream s(streams[l].key());
    s.fill(sink.data(), skip[l]);
    s.fill(ref.data(), n + 1);
    for (std::size_t i = 0; i < n; ++i) lane[i] = got[i * W + l];
    if (std::memcmp(lane.data(), ref.data(), n * sizeof(double)) != 0) ++mismatches;
    // The lanes made whole refills (256 normals) past the last draw: the stream goes on from there.
    const std::uint64_t made = streams[l].position();
    std::vector<double> all(made + 1);
    sins::NormalStream t(streams[l].key());
    t.fill(all.data(), made + 1);
    const double next = streams[l].next<double>();
    if (made >= skip[l] + n && std::memcmp(&next, &all[made], sizeof(double)) == 0) ++continued;
  }
  CHECK(mismatches == 0);
  CHECK(continued == std::size_t(W));
}
}  // namespace

TEST_CASE("NormalLanes: W streams drawn in lanes give every stream's own normals, in step or not",
          "[random][lanes][isa_path]") {
  REQUIRE(!lane_paths().empty());
  // 100 002 normals per lane: ≈ 1 500 slow-path draws (wedge and tail) per lane, in every lane.
  constexpr std::size_t triples = 33334;
  const std::size_t fresh[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  const std::size_t in_step[8] = {259, 259, 259, 259, 259, 259, 259, 259};  // mid-buffer, 2nd refill
  const std::size_t out_of_step[8] = {3, 4, 3, 3, 3, 3, 3, 3};             // scalar fills per lane
  for (const std::size_t* skip : {fresh, in_step, out_of_step}) {
    if (compares(IsaPath::avx2)) {
      check_lanes<4>(draw_avx2, 0, 1, skip, triples);
      check_lanes<4>(draw_avx2, (std::uint64_t(1) << 32) - 2, (std::uint64_t(1) << 32) + 1, skip, triples);
    }
    if (compares(IsaPath::avx512)) {
      check_lanes<8>(draw_avx512, 0, 1, skip, triples);
      check_lanes<8>(draw_avx512, (std::uint64_t(1) << 32) - 2, (std::uint64_t(1) << 32) + 1, skip, triples);
    }
  }
}
#endif

TEST_CASE("ISA dispatch: forced paths the CPU lacks are refused, automatic picks a supported one", "[monte_carlo][lanes][status]") {
  const unsigned saved_mask = sins::detail::isa_feature_mask.load();  // SINS_TEST_ISA_FEATURE_MASK's
  const auto truth = sins_test::orbit_truth(1.0, 0.005, 1e-3);
  auto cfg = base_config<double>(1);
  REQUIRE(cfg.terms.add("gyro.bias") == Status::ok);
  auto run_isa = [&](IsaPath p, sins::MonteCarloOutput& out, const char** what) {
    cfg.isa = p;
    return sins::run_monte_carlo(truth, cfg, out, nullptr, {}, what);
  };
  // Automatic: the widest path the CPU has (or scalar); it is a supported one.
  {
    sins::MonteCarloOutput out;
    REQUIRE(run_isa(IsaPath::automatic, out, nullptr) == Status::ok);
    CHECK(sins::isa_supported(out.isa));
    CHECK(out.isa == (std::getenv("SINS_ISA") ? out.isa : sins::widest_isa()));
  }
  // Masking the features away (the test hook): forced avx512 / avx2 are refused, out untouched;
  // automatic falls back to the scalar kernel.
  sins::set_isa_feature_mask_for_testing(0u);
  for (IsaPath p : {IsaPath::avx512, IsaPath::avx2}) {
    sins::MonteCarloOutput out;
    out.first_run = 99;
    const char* what = "";
    CHECK(run_isa(p, out, &what) == Status::bad_parameter);
    CHECK(std::string(what) == (p == IsaPath::avx512 ? "isa (avx512 not supported by this CPU)"
                                                     : "isa (avx2 not supported by this CPU)"));
    CHECK(out.first_run == 99);
  }
  if (std::getenv("SINS_ISA") == nullptr) {
    sins::MonteCarloOutput out;
    REQUIRE(run_isa(IsaPath::automatic, out, nullptr) == Status::ok);
    CHECK(out.isa == IsaPath::scalar);
  }
  sins::set_isa_feature_mask_for_testing(saved_mask & sins::isa_feature_avx2);  // an AVX2-only CPU
  {
    sins::MonteCarloOutput out;
    const char* what = "";
    CHECK(run_isa(IsaPath::avx512, out, &what) == Status::bad_parameter);
    if (sins::isa_supported(IsaPath::avx2)) {
      CHECK(run_isa(IsaPath::avx2, out, &what) == Status::ok);
      CHECK(out.isa == IsaPath::avx2);
    }
  }
  sins::set_isa_feature_mask_for_testing(saved_mask);
  // The scalar path is always there.
  sins::MonteCarloOutput out;
  CHECK(run_isa(IsaPath::scalar, out, nullptr) == Status::ok);
  CHECK(out.isa == IsaPath::scalar);
}

TEST_CASE("ISA dispatch: SINS_ISA forces a path when the configuration says automatic", "[monte_carlo][lanes][status]") {
  const char* saved = std::getenv("SINS_ISA");
  const std::string saved_value = saved ? saved : "";
  const auto truth = sins_test::orbit_truth(1.0, 0.005, 1e-3);
  auto cfg = base_config<double>(1);
  cfg.isa = IsaPath::automatic;
  sins::MonteCarloOutput out;
  const char* what = "";
  REQUIRE(setenv("SINS_ISA", "scalar", 1) == 0);  // NOLINT(concurrency-mt-unsafe)
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::ok);
  CHECK(out.isa == IsaPath::scalar);
  REQUIRE(setenv("SINS_ISA", "avx9000", 1) == 0);  // NOLINT(concurrency-mt-unsafe)
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::bad_parameter);
  CHECK(std::string(what) == "SINS_ISA (must be scalar, avx2, avx512 or auto)");
  if (sins::isa_supported(IsaPath::avx2)) {
    REQUIRE(setenv("SINS_ISA", "avx2", 1) == 0);  // NOLINT(concurrency-mt-unsafe)
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::ok);
    CHECK(out.isa == IsaPath::avx2);
    cfg.isa = IsaPath::scalar;  // the configuration field wins over the variable
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::ok);
    CHECK(out.isa == IsaPath::scalar);
  }
  if (saved) REQUIRE(setenv("SINS_ISA", saved_value.c_str(), 1) == 0);  // NOLINT(concurrency-mt-unsafe)
  else REQUIRE(unsetenv("SINS_ISA") == 0);  // NOLINT(concurrency-mt-unsafe)
}
