// Tests of sins/analysis/monte_carlo.hpp and sins/analysis/statistics.hpp: the seed paper's eq. (12), the ideal
// mode, accelerometer terms leaving attitude alone, linearity in σ, bit-identical results for
// any thread count and chunking, and the validation / cancellation contract.
#include <catch2/catch.hpp>

#include <cmath>
#include <atomic>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "sins/analysis/distributions.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "synthetic_truth.hpp"

using sins::Status;

namespace {

sins::MonteCarloConfig<double> config(std::uint64_t runs, const char* term) {
  sins::MonteCarloConfig<double> cfg;
  cfg.runs = runs;
  cfg.seed = 12345;
  cfg.threads = 2;
  cfg.output_stride = 200;  // 1 s at 5 ms
  if (term) REQUIRE(cfg.terms.add(term) == Status::ok);
  return cfg;
}

// RMS about zero of component c at output j.
double rms(const sins::ErrorMoments& m, std::size_t j, int c) {
  const double mu = m.mean[j * sins::error_components + c];
  return std::sqrt(mu * mu + m.m2[j * sins::error_components + c] / double(m.count));
}

bool same_bits(const sins::ErrorMoments& a, const sins::ErrorMoments& b) {
  return a.count == b.count && a.mean.size() == b.mean.size() &&
         std::memcmp(a.mean.data(), b.mean.data(), a.mean.size() * sizeof(double)) == 0 &&
         std::memcmp(a.m2.data(), b.m2.data(), a.m2.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("eq. (12): gyro white noise gives sigma_theta = sigma_WN sqrt(T0 t)", "[monte_carlo]") {
  // Seed paper Fig. 5: σ_WN = 0.0041 rad/s per sample, T0 = 0.005 s, 30 realizations, 500 s.
  // The attitude error is Σ of T0·σ_WN·w_k, so its per-axis variance is σ_WN²·T0·t exactly (the
  // free-fall truth has f = 0, so nothing else enters). The pooled per-axis RMS over 3 axes has
  // 90 degrees of freedom: its pointwise 99 % band is √(χ²_{0.005,90}/90) … √(χ²_{0.995,90}/90)
  // ≈ 0.81 … 1.19, asserted at 500 s (one draw). The whole curve is one family of 500 strongly
  // correlated checks (one random walk per run), so no count of points outside a pointwise band
  // has a known distribution; it is held to the family-wise (Bonferroni) band instead: each of
  // the 500 times inside √(χ²_{α/2,90}/90) … √(χ²_{1−α/2,90}/90) with α = 0.01/500, which
  // bounds the chance of any exceedance by 1 % whatever the correlation (≈ 0.70 … 1.33 by Wilson–Hilferty).
  const auto truth = sins_test::orbit_truth(500.0, 0.005);
  auto cfg = config(30, "gyro.white_noise");
  const double sigma_wn = 0.0041, T0 = 0.005;
  cfg.imu.gyro.white_noise_density.setConstant(sigma_wn * std::sqrt(T0));
  sins::MonteCarloOutput out;
  REQUIRE(sins::run_monte_carlo(truth, cfg, out) == Status::ok);
  const double lo = std::sqrt(sins::chi2_quantile(0.005, 90) / 90);
  const double hi = std::sqrt(sins::chi2_quantile(0.995, 90) / 90);
  const double alpha_fw = 0.01 / 500;  // family-wise 1 % over the 500 output times (Bonferroni)
  const double lo_fw = std::sqrt(sins::chi2_quantile(alpha_fw / 2, 90) / 90);
  const double hi_fw = std::sqrt(sins::chi2_quantile(1 - alpha_fw / 2, 90) / 90);
  int outside = 0;
  const std::size_t n_out = out.moments.n_out;
  REQUIRE(n_out == 501);
  double ratio_end = 0;
  for (std::size_t j = 1; j < n_out; ++j) {
    const double t = double(j);
    double ms = 0;
    for (int c = 6; c < 9; ++c) ms += rms(out.moments, j, c) * rms(out.moments, j, c) / 3;
    const double ratio = std::sqrt(ms) / (sigma_wn * std::sqrt(T0 * t));
    outside += ratio < lo_fw || ratio > hi_fw;
    ratio_end = ratio;
  }
  INFO("family-wise band " << lo_fw << " .. " << hi_fw << ", outside at " << outside << " of 500 times; 99 % band "
                           << lo << " .. " << hi << ", ratio at 500 s " << ratio_end);
  CHECK(outside == 0);
  CHECK(ratio_end > lo);
  CHECK(ratio_end < hi);
}

TEST_CASE("ideal and deterministic modes: every realization equals a plain SINS run, errors as in docs/conventions.md §4",
          "[monte_carlo]") {
  // Independent of the engine's plumbing: run the mechanization directly over the truth
  // increments (corrupted, for the second case, by a fixed gyro scale factor and misalignment,
  // written out here as (1 + k_i)·Δθ_i + Σ_{j≠i} M_ij·Δθ_j), and form the errors from rotation
  // matrices rather than quaternion logs: C·Ĉᵀ = exp([φ_B×]), whose skew part is sin|φ|·φ/|φ|
  // (docs/conventions.md §4), and φ_S = Cᵀ·φ_B. A wrong output index, a sensor term
  // leaking into the ideal mode, a swapped error sign or frame, or a realization-dependent
  // initial state fails this.
  const auto truth = sins_test::orbit_truth(100.0, 0.005, 1e-3);
  for (const bool scale : {false, true}) {
    auto cfg = config(8, scale ? "gyro.scale_factor" : nullptr);
    const sins::Vec3<double> k(1e-4, -2e-4, 3e-4);
    sins::Mat3<double> M = sins::Mat3<double>::Zero();
    M(0, 2) = 2e-4;
    M(1, 2) = -1e-4;
    M(2, 0) = 5e-5;
    if (scale) {  // fixed (no σ): the same in every realization
      REQUIRE(cfg.terms.add("gyro.misalignment") == Status::ok);
      cfg.imu.gyro.scale_factor = k;
      cfg.imu.gyro.misalignment = M;
    }
    const std::size_t n_out = sins::output_count(truth.size(), cfg.output_stride);
    std::vector<double> curves(8 * n_out * 12);
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_monte_carlo(truth, cfg, out, curves.data()) == Status::ok);
    REQUIRE(out.moments.count == 8);
    sins::Mechanization<double> mech(cfg.mechanization);
    REQUIRE(mech.initialize(truth.state(0)) == Status::ok);
    std::vector<double> direct(n_out * 12);
    double phi_max = 0, phi_S_vs_B = 0;
    auto record = [&](std::size_t j) {
      const std::size_t kk = j * cfg.output_stride;
      const auto& x = mech.state();
      const Eigen::Matrix3d C = truth.q_B_S[kk].toRotationMatrix(), Ch = x.q_B_S.toRotationMatrix();
      const Eigen::Matrix3d S = C * Ch.transpose();
      const Eigen::Vector3d v(0.5 * (S(2, 1) - S(1, 2)), 0.5 * (S(0, 2) - S(2, 0)), 0.5 * (S(1, 0) - S(0, 1)));
      const Eigen::Vector3d phi_B = v.norm() > 0 ? Eigen::Vector3d(v * (std::asin(v.norm()) / v.norm())) : v;
      const Eigen::Vector3d phi_S = C.transpose() * phi_B;
      for (int i = 0; i < 3; ++i) {
        direct[j * 12 + i] = x.R_B[i] - truth.R_B[kk][i];
        direct[j * 12 + 3 + i] = x.V_B[i] - truth.V_B[kk][i];
        direct[j * 12 + 6 + i] = phi_B[i];
        direct[j * 12 + 9 + i] = phi_S[i];
      }
      phi_max = std::max(phi_max, phi_B.norm());
      phi_S_vs_B = std::max(phi_S_vs_B, (phi_S - phi_B).norm());
    };
    record(0);
    for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
      sins::Vec3<double> dth = truth.dtheta_S[i];
      if (scale) {
        const sins::Vec3<double> d = truth.dtheta_S[i];
        for (int a = 0; a < 3; ++a) {
          dth[a] = (1 + k[a]) * d[a];
          for (int b = 0; b < 3; ++b)
            if (b != a) dth[a] += M(a, b) * d[b];
        }
      }
      REQUIRE(mech.step_increment(dth, truth.dv_S[i], truth.dt) == Status::ok);
      if ((i + 1) % cfg.output_stride == 0) record((i + 1) / cfg.output_stride);
    }
    // δR, δV: f = 0 in free fall, so the attitude never enters them: the same double
    // subtraction, bit-equal. φ: the round-off of the 3×3 products, ≈ a few ε per entry, and of
    // the corrupted increments written differently from the model's A·Δθ (1 ulp of 5e-6 rad per
    // step): 3e-15 absolute. With the misalignment, φ has x, y parts that turn with the body
    // (0.1 rad in 100 s), so φ_S and φ_B differ by ≈ 0.1·2e-5 = 2e-6, far above it.
    INFO((scale ? "scale factor" : "ideal") << ": largest |phi_B| " << phi_max << ", |phi_S - phi_B| " << phi_S_vs_B);
    if (scale) CHECK(phi_S_vs_B > 1e-7);
    for (int r = 0; r < 8; ++r)
      for (std::size_t i = 0; i < n_out * 12; ++i) {
        const double tol = (i % 12) < 6 ? 0.0 : 3e-15;
        INFO("realization " << r << ", output " << i / 12 << ", component " << i % 12);
        REQUIRE(std::abs(curves[r * n_out * 12 + i] - direct[i]) <= tol);
      }
    // Identical realizations: Welford's mean of equal values is that value exactly.
    for (std::size_t i = 0; i < n_out * 12; ++i) REQUIRE(out.moments.mean[i] == curves[i]);
  }
}

TEST_CASE("accelerometer terms alone leave the attitude at numerical noise", "[monte_carlo]") {
  const auto truth = sins_test::orbit_truth(100.0, 0.005);
  for (const char* term : {"accel.bias", "accel.white_noise", "accel.random_walk"}) {
    auto cfg = config(8, term);
    cfg.imu.accel.bias_sigma.setConstant(0.06);
    cfg.imu.accel.white_noise_density.setConstant(0.0283 * std::sqrt(0.005));
    cfg.imu.accel.rate_random_walk.setConstant(sins::deg2rad(1.5e-4) * std::sqrt(0.005));
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_monte_carlo(truth, cfg, out) == Status::ok);
    double worst = 0, pos = 0;
    for (std::size_t j = 0; j < out.moments.n_out; ++j) {
      for (int c = 6; c < 9; ++c) worst = std::max(worst, rms(out.moments, j, c));
      pos = std::max(pos, rms(out.moments, j, 0));
    }
    INFO(term << ": worst attitude RMS " << sins::rad2deg(worst) << " deg, position RMS " << pos << " m");
    CHECK(sins::rad2deg(worst) < 1e-8);  // docs/conventions.md §4
    CHECK(pos > 1e-3);                   // the term really is on
  }
}

TEST_CASE("linearity: doubling sigma doubles sigma(t) with the same seed", "[monte_carlo]") {
  // The errors are linear in the sensor errors to first order; the second-order remainder is
  // relative O(|φ|): at 100 s |φ| ≈ 2.5e-4 rad (bias 2.5e-6 rad/s), 6e-5 (random walk K =
  // 1e-7 rad/s/√s: K·t^1.5/√3) and 1e-5 (white), so the ratio must be 2 to 1e-3. A thrusting truth (f =
  // 20 m/s² along the spinning body x, no gravity) makes attitude errors reach V and R through
  // (C·f) × φ; its algorithm error (~1e-9 m) is far below the sensor-driven one.
  const auto truth = sins_test::thrust_truth(100.0, 0.005);
  for (const char* term : {"gyro.bias", "gyro.white_noise", "gyro.random_walk"}) {
    sins::ErrorMoments m[2];
    for (int k = 0; k < 2; ++k) {
      auto cfg = config(8, term);
      cfg.mechanization.gravity_on = false;
      const double s = k == 0 ? 1.0 : 2.0;
      cfg.imu.gyro.bias_sigma.setConstant(s * 2.5e-6);
      cfg.imu.gyro.white_noise_density.setConstant(s * 8.2e-6 * std::sqrt(0.005));
      cfg.imu.gyro.rate_random_walk.setConstant(s * 1e-7);
      sins::MonteCarloOutput out;
      REQUIRE(sins::run_monte_carlo(truth, cfg, out) == Status::ok);
      m[k] = out.moments;
    }
    const std::size_t j = m[0].n_out - 1;
    for (int c : {0, 3, 6}) {
      INFO(term << " component " << c);
      CHECK(std::abs(rms(m[1], j, c) / rms(m[0], j, c) - 2) < 1e-3);
    }
  }
}

TEST_CASE("bit-identical statistics for 1, 2 and 7 threads and for chunked runs", "[monte_carlo]") {
  const auto truth = sins_test::orbit_truth(20.0, 0.005);
  auto base = config(30, "gyro.white_noise");
  REQUIRE(base.terms.add("gyro.random_walk") == Status::ok);
  REQUIRE(base.terms.add("accel.bias") == Status::ok);
  base.imu.gyro.white_noise_density.setConstant(1e-4);
  base.imu.gyro.rate_random_walk.setConstant(1e-5);
  base.imu.accel.bias_sigma.setConstant(0.06);
  sins::ErrorMoments ref;
  for (unsigned threads : {1u, 2u, 7u}) {
    auto cfg = base;
    cfg.threads = threads;
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_monte_carlo(truth, cfg, out) == Status::ok);
    if (threads == 1) ref = out.moments;
    INFO(threads << " threads");
    CHECK(same_bits(ref, out.moments));
  }
  // 30 runs in blocks of 4 = 8 blocks; chunks of 2 blocks (L = 1) merged along the same tree.
  sins::TreeReducer chunks(0, 4);
  for (std::size_t c = 0; c < 4; ++c) {
    auto cfg = base;
    cfg.first_block = 2 * c;
    cfg.end_block = std::min<std::size_t>(2 * c + 2, cfg.n_blocks());
    sins::MonteCarloOutput out;
    REQUIRE(sins::run_monte_carlo(truth, cfg, out) == Status::ok);
    chunks.add_leaf(c, std::move(out.moments));
  }
  REQUIRE(chunks.done());
  CHECK(same_bits(ref, chunks.root()));
  // A different seed gives different numbers (the comparison above is not vacuous).
  auto other = base;
  other.seed = 1;
  sins::MonteCarloOutput out;
  REQUIRE(sins::run_monte_carlo(truth, other, out) == Status::ok);
  CHECK_FALSE(same_bits(ref, out.moments));
}

TEST_CASE("Monte Carlo moments agree with a direct two-pass computation", "[statistics]") {
  // Welford + Chan merges along the tree versus mean and Σ(x − mean)² from stored curves.
  const auto truth = sins_test::orbit_truth(10.0, 0.005);
  auto cfg = config(13, "gyro.bias");
  cfg.imu.gyro.bias_sigma.setConstant(1e-4);
  const std::size_t n_out = sins::output_count(truth.size(), cfg.output_stride);
  std::vector<double> curves(13 * n_out * 12);
  sins::MonteCarloOutput out;
  REQUIRE(sins::run_monte_carlo(truth, cfg, out, curves.data()) == Status::ok);
  for (std::size_t i = 0; i < n_out * 12; ++i) {
    double mean = 0, m2 = 0;
    for (int r = 0; r < 13; ++r) mean += curves[r * n_out * 12 + i] / 13;
    for (int r = 0; r < 13; ++r) m2 += std::pow(curves[r * n_out * 12 + i] - mean, 2);
    // Both are backward stable: agreement to ~1e-12 relative of the spread.
    REQUIRE(std::abs(out.moments.mean[i] - mean) <= 1e-12 * (std::abs(mean) + std::sqrt(m2) + 1e-300));
    REQUIRE(std::abs(out.moments.m2[i] - m2) <= 1e-10 * m2 + 1e-30);
  }
}

TEST_CASE("Monte Carlo rejects bad configurations and cancels cleanly", "[monte_carlo][status]") {
  const auto truth = sins_test::orbit_truth(20.0, 0.005);
  const char* what = nullptr;
  sins::MonteCarloOutput out;
  auto cfg = config(1, "gyro.bias");
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::bad_parameter);
  CHECK(std::string(what) == "runs");
  cfg = config(4, "gyro.bias");
  cfg.imu.gyro.bias_sigma.x() = -1;
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::bad_parameter);
  CHECK(std::string(what) == "gyro");
  cfg.imu.gyro.bias_sigma.x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::bad_parameter);
  cfg = config(4, "gyro.bias");
  cfg.output_stride = 3;  // not a multiple of the 2-sample update
  CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what) == Status::bad_parameter);
  sins::TermMask mask;
  CHECK(mask.add("gyro.bogus") == Status::bad_parameter);
  CHECK(mask.add("magnetometer.bias") == Status::bad_parameter);
  CHECK(mask.empty());
  auto broken = truth;
  broken.dv_S.pop_back();  // mismatched arrays
  cfg = config(4, "gyro.bias");
  CHECK(sins::run_monte_carlo(broken, cfg, out, nullptr, {}, &what) == Status::size_mismatch);
}

namespace {
// A sentinel output: the engine must not touch `out` unless it returns ok.
sins::MonteCarloOutput sentinel() {
  sins::MonteCarloOutput o;
  o.first_run = 777;
  o.moments.count = 5;
  return o;
}
bool untouched(const sins::MonteCarloOutput& o) { return o.first_run == 777 && o.moments.count == 5 && o.moments.mean.empty(); }
}  // namespace

TEST_CASE("Monte Carlo cancellation: deterministic contract", "[monte_carlo][status]") {
  // Contract (monte_carlo.hpp, run_monte_carlo): a false answer stops the workers at the next
  // realization; the status is `cancelled` iff a realization was left undone, `ok` with the
  // complete result otherwise. Both cases are forced here without any dependence on timing.
  const auto truth = sins_test::orbit_truth(20.0, 0.005);
  auto cfg = config(40, "gyro.white_noise");
  cfg.imu.gyro.white_noise_density.setConstant(1e-4);
  cfg.threads = 1;
  sins::MonteCarloOutput ref;
  REQUIRE(sins::run_monte_carlo(truth, cfg, ref) == Status::ok);

  SECTION("a cancel while work remains: cancelled, out untouched") {
    // The worker holds realization 0 until the callback has answered false twice; the first
    // false answer is stored before the second call is made, so the worker must then see it.
    std::atomic<int> false_answers{0};
    std::atomic<std::uint64_t> ran{0};
    const sins::ProgressFn cancel = [&](std::uint64_t, std::uint64_t) {
      ++false_answers;
      return false;
    };
    const sins::RealizationHook hold = [&](std::uint64_t r) {
      ++ran;
      if (r == 0)
        while (false_answers.load() < 2) std::this_thread::yield();
    };
    auto out = sentinel();
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, cancel, nullptr, hold) == Status::cancelled);
    CHECK(untouched(out));
    CHECK(ran.load() == 1);  // stopped at the next realization
  }
  SECTION("a cancel after every realization finished: ok, the complete result") {
    // The callback answers false exactly when done == total, which always happens (at the latest
    // at the final call after the join): nothing is left to cancel, so nothing is discarded.
    std::uint64_t last_done = 0, calls = 0;
    const sins::ProgressFn late = [&](std::uint64_t done, std::uint64_t total) {
      ++calls;
      last_done = done;
      return done < total;
    };
    for (unsigned threads : {1u, 2u}) {
      cfg.threads = threads;
      auto out = sentinel();
      CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, late) == Status::ok);
      CHECK(last_done == 40);
      CHECK(same_bits(out.moments, ref.moments));
      CHECK(out.first_run == 0);
    }
    CHECK(calls >= 2);
  }
}

TEST_CASE("Monte Carlo worker failures return a status instead of terminating", "[monte_carlo][status]") {
  const auto truth = sins_test::orbit_truth(20.0, 0.005);
  auto cfg = config(40, "gyro.bias");
  cfg.imu.gyro.bias_sigma.setConstant(1e-5);
  const char* what = nullptr;
  for (unsigned threads : {1u, 2u}) {
    cfg.threads = threads;
    auto out = sentinel();
    // std::bad_alloc in a worker (as a large allocation failing would throw it).
    const sins::RealizationHook oom = [](std::uint64_t r) {
      if (r == 5) throw std::bad_alloc();
    };
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what, oom) == Status::worker_failed);
    CHECK(std::string(what) == "worker (out of memory)");
    CHECK(untouched(out));
    const sins::RealizationHook other = [](std::uint64_t r) {
      if (r == 17) throw std::runtime_error("boom");
    };
    CHECK(sins::run_monte_carlo(truth, cfg, out, nullptr, {}, &what, other) == Status::worker_failed);
    CHECK(std::string(what) == "worker (exception)");
    CHECK(untouched(out));
  }
  // A realization's own failure (a NaN in the IMU data reaches the step): its status, named.
  auto bad = truth;
  bad.dtheta_S[1000].x() = std::numeric_limits<double>::quiet_NaN();
  auto out = sentinel();
  CHECK(sins::run_monte_carlo(bad, cfg, out, nullptr, {}, &what) == Status::non_finite_input);
  CHECK(std::string(what) == "realization");
  CHECK(untouched(out));
  // An exception from the progress callback: workers stop, are joined, and it is rethrown.
  const sins::ProgressFn throws = [](std::uint64_t, std::uint64_t) -> bool { throw std::runtime_error("callback"); };
  CHECK_THROWS_AS(sins::run_monte_carlo(truth, cfg, out, nullptr, throws), std::runtime_error);
  CHECK(untouched(out));
}

TEST_CASE("tree reducer: any leaf order gives the same bits, and the two-pass moments", "[statistics]") {
  // 1001 synthetic realizations of 12 values, x = 1000 + N(0, 1) per entry (a mean-to-spread
  // ratio κ ≈ 1e3 that makes a wrong merge or a naive Σx² visible), in blocks of 4 = 251 leaves.
  const std::size_t runs = 1001, bs = 4, n_blocks = (runs + bs - 1) / bs;
  std::vector<double> x(runs * 12);
  std::uint64_t st = 0x9e3779b97f4a7c15ULL;
  auto uniform = [&] {  // splitmix64 → (0, 1)
    st += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = st;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return (double((z ^ (z >> 31)) >> 11) + 0.5) * 0x1p-53;
  };
  for (double& v : x) v = 1000.0 + std::sqrt(-2 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
  auto leaf = [&](std::size_t b) {
    sins::ErrorMoments m(1);
    for (std::size_t r = b * bs; r < std::min(runs, (b + 1) * bs); ++r) m.add(&x[r * 12]);
    return m;
  };
  auto reduce = [&](const std::vector<std::size_t>& order) {
    sins::TreeReducer red(0, n_blocks);
    for (std::size_t b : order) red.add_leaf(b, leaf(b));
    REQUIRE(red.done());
    return red.root();
  };
  std::vector<std::size_t> order(n_blocks);
  for (std::size_t b = 0; b < n_blocks; ++b) order[b] = b;
  const sins::ErrorMoments ref = reduce(order);
  REQUIRE(ref.count == runs);
  std::vector<std::size_t> rev(order.rbegin(), order.rend());
  CHECK(same_bits(ref, reduce(rev)));
  for (int trial = 0; trial < 5; ++trial) {  // Fisher–Yates shuffles
    auto perm = order;
    for (std::size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[std::size_t(uniform() * double(i + 1))]);
    CHECK(same_bits(ref, reduce(perm)));
  }
  // Against a two-pass computation in long double. Round-off of the updating/pairwise scheme
  // (Chan, Golub & LeVeque 1983): mean to (b + L)·u·max|x|, M2 to (b + L)·κ·u relative, with b = 4
  // Welford steps per leaf, L = ⌈log2 251⌉ = 8 merge levels, u = 2^-53 and κ = √(1 + x̄²/s²)
  // ≈ 1e3; a factor 4 covers the constants of the bound. (A merge weight n_a·n_b/n written as
  // n_a·n_b/(n − 1) is off by 1/n ≈ 1e-3 relative in M2; a naive Σx² − n x̄² by ≈ κ²u ≈ 1e-10.)
  const double u = 0x1p-53, levels = 8, b = double(bs);
  for (int c = 0; c < 12; ++c) {
    long double mean = 0, m2 = 0;
    for (std::size_t r = 0; r < runs; ++r) mean += static_cast<long double>(x[r * 12 + c]);
    mean /= runs;
    for (std::size_t r = 0; r < runs; ++r) {
      const long double d = static_cast<long double>(x[r * 12 + c]) - mean;
      m2 += d * d;
    }
    const double kappa = std::sqrt(1.0 + double(mean * mean) * runs / double(m2));
    INFO("component " << c << ", kappa " << kappa);
    CHECK(std::abs(ref.mean[c] - double(mean)) <= 4 * (b + levels) * u * 1005.0);
    CHECK(std::abs(ref.m2[c] - double(m2)) <= 4 * (b + levels) * kappa * u * double(m2));
  }
}
