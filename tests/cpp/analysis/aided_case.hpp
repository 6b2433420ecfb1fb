// The aided-navigation case of the tests (docs/aided_navigation.md §6–7): the first 360 s of the
// default ascent, a tactical-grade IMU, 1 Hz GNSS position + velocity with a 60 s outage
// (200–260 s); the library's Monte Carlo of it (analysis/aided_monte_carlo.hpp) and the χ² bands
// its statistics are held to. Shared by test_aided_covariance.cpp and test_aided_monte_carlo.cpp.
#pragma once

#include <catch2/catch.hpp>

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "launch_vehicle_fixture.hpp"
#include "sins/analysis/aided_covariance.hpp"
#include "sins/analysis/aided_monte_carlo.hpp"
#include "sins/analysis/distributions.hpp"

namespace aided_cov_test {

using sins::Status;
using sins::Vec3;
using Cov = Eigen::Matrix<double, 15, 15>;

constexpr std::size_t kSamples = 72001;  // 360 s at T0 = 5 ms
constexpr std::size_t kStride = 2000;    // outputs every 10 s
// Realizations: 48 (≈ 3 s a case on two cores, release); 8 under the sanitizers, which check the
// memory of the same code path, not the statistics (the bands below follow N).
#ifdef SINS_TEST_SANITIZED
constexpr std::size_t kRealizations = 8;
#else
constexpr std::size_t kRealizations = 48;
#endif

/// The first kSamples samples of the default ascent.
inline const sins::TruthTrajectory<double>& ascent_360() {
  static const sins::TruthTrajectory<double> t = [] {
    const auto& L = sins_test::default_launch();
    sins::TruthTrajectory<double> c = L.truth;
    c.resize(kSamples);
    return c;
  }();
  return t;
}

/// A tactical-grade IMU (gyro bias 1°/h, ARW 0.01°/√h·…; accelerometer bias 0.5 mg, VRW
/// 5e-4 m/s/√s, random walk 1e-5 m/s²/√s) in SI.
inline sins::ImuErrorParams<double> tactical_imu() {
  sins::ImuErrorParams<double> p;
  p.gyro.bias_sigma = Vec3<double>::Constant(5e-6);
  p.gyro.white_noise_density = Vec3<double>::Constant(3e-6);
  p.accel.bias_sigma = Vec3<double>::Constant(5e-3);
  p.accel.white_noise_density = Vec3<double>::Constant(5e-4);
  p.accel.rate_random_walk = Vec3<double>::Constant(1e-5);
  return p;
}

inline sins::AidedCovarianceConfig<> config(double filter_accel_bias_scale) {
  const auto& L = sins_test::default_launch();
  sins::AidedCovarianceConfig<> c;
  c.filter.mechanization.gravity = L.params.gravity();
  c.filter.frame = L.params.site.base_frame();
  c.filter.imu = tactical_imu();
  c.filter.imu.accel.bias_sigma *= filter_accel_bias_scale;
  c.filter.sigma_position_B = Vec3<double>::Constant(5);
  c.filter.sigma_velocity_B = Vec3<double>::Constant(0.05);
  c.filter.sigma_attitude_B = Vec3<double>::Constant(5e-4);
  c.filter.chi2_gate.fill(std::numeric_limits<double>::infinity());  // the statistics see every fix
  c.truth_imu = tactical_imu();
  c.truth_sigma_position_B = c.filter.sigma_position_B;
  c.truth_sigma_velocity_B = c.filter.sigma_velocity_B;
  c.truth_sigma_attitude_B = c.filter.sigma_attitude_B;
  c.gnss.rate_hz = 1;
  c.gnss.first_fix_t = 1;
  c.gnss.sigma_r_white_ned = Vec3<double>::Constant(3);
  c.gnss.sigma_v_white_ned = Vec3<double>::Constant(0.1);
  c.gnss.with_velocity = true;
  REQUIRE(c.gnss.add_outage(200, 260, "outage") == Status::ok);
  c.output_stride = kStride;
  return c;
}

/// The library's Monte Carlo of the aided system (analysis/aided_monte_carlo.hpp) of the case c:
/// its truth model (sensor errors, initial errors, GNSS) as c's truth, its filter as c's filter.
struct MonteCarlo {
  std::size_t runs{0}, n_out{0};
  std::vector<double> curves;  ///< runs × n_out × 12
  sins::MonteCarloOutput out;
  /// Error component i ∈ [0, 9) ([δR, δV, φ_B]) of realization r at output j.
  double e(std::size_t r, std::size_t j, int i) const { return curves[(r * n_out + j) * sins::error_components + std::size_t(i)]; }
  /// The mean over the realizations of consistency statistic c at output j.
  double mean(std::size_t j, int c) const { return out.consistency.mean[j * sins::aided_consistency_components + std::size_t(c)]; }
};

inline void monte_carlo_config(const sins::AidedCovarianceConfig<>& c, std::size_t n, sins::MonteCarloConfig<double>* mc,
                               sins::AidingConfig<double>* aiding) {
  mc->imu = c.truth_imu;
  mc->terms = sins::TermMask::all();
  mc->terms.bits |= sins::TermMask::bit(sins::InitKind::attitude) | sins::TermMask::bit(sins::InitKind::velocity) |
                    sins::TermMask::bit(sins::InitKind::position);
  mc->init.attitude_sigma_B = c.truth_sigma_attitude_B;
  mc->init.velocity_sigma_B = c.truth_sigma_velocity_B;
  mc->init.position_sigma_B = c.truth_sigma_position_B;
  mc->runs = n;
  mc->seed = 20261224;
  mc->threads = 2;
  mc->output_stride = c.output_stride;
  mc->mechanization = c.filter.mechanization;
  aiding->filter = c.filter;
  aiding->gnss = c.gnss;
}

inline MonteCarlo run_monte_carlo(const sins::AidedCovarianceConfig<>& c, std::size_t n,
                                  sins::AidedGain gain = sins::AidedGain::per_realization, unsigned threads = 2) {
  MonteCarlo m;
  sins::MonteCarloConfig<double> mc;
  sins::AidingConfig<double> aiding;
  monte_carlo_config(c, n, &mc, &aiding);
  aiding.gain = gain;
  mc.threads = threads;
  const auto& T = ascent_360();
  m.runs = n;
  m.n_out = sins::output_count(T.size(), mc.output_stride);
  m.curves.assign(n * m.n_out * sins::error_components, 0.0);
  const char* what = "";
  const sins::Status s = sins::run_aided_monte_carlo(T, mc, aiding, m.out, m.curves.data(), {}, &what);
  INFO(what);
  REQUIRE(s == sins::Status::ok);
  return m;
}

/// Bonferroni band of (1/N)·Σ z² for N standard normals, family-wise level alpha over m tests.
inline std::pair<double, double> chi2_band(double N, double alpha, double m) {
  const double a = alpha / m;
  return {sins::chi2_quantile(0.5 * a, N) / N, sins::chi2_quantile(1 - 0.5 * a, N) / N};
}

/// The Monte Carlo's variance of each component at each output over the reference variance
/// `ref` (a 15×15 per output), checked against the family-wise band; returns the ratios.
inline std::vector<Eigen::Matrix<double, 9, 1>> check_variances(const MonteCarlo& mc, const std::vector<Cov>& ref,
                                                                double alpha) {
  const std::size_t N = mc.runs, m = ref.size();
  REQUIRE(mc.n_out == m);
  const auto band = chi2_band(double(N), alpha, double(9 * m));
  std::vector<Eigen::Matrix<double, 9, 1>> ratios(m);
  int outside = 0;
  for (std::size_t j = 0; j < m; ++j) {
    for (int i = 0; i < 9; ++i) {
      double s = 0;
      for (std::size_t r = 0; r < N; ++r) s += mc.e(r, j, i) * mc.e(r, j, i);
      ratios[j](i) = s / (double(N) * ref[j](i, i));
      if (!(ratios[j](i) >= band.first && ratios[j](i) <= band.second)) {
        ++outside;
        UNSCOPED_INFO("output " << j << " component " << i << ": ratio " << ratios[j](i) << " outside ["
                                << band.first << ", " << band.second << "]");
      }
    }
  }
  CHECK(outside == 0);
  return ratios;
}

}  // namespace aided_cov_test
