// sins/analysis/aided_budget.hpp — per-term error budget of the GNSS-aided system
// (docs/aided_navigation.md §6.1): each truth error source's share of the true error covariance Σ(t)
// of aided_covariance.hpp, with the filter's tuning, schedule and gains held fixed.
//
// The filter's gains K_k and maps Φ_k, G_k do not depend on the truth's noise (aided_covariance.hpp:
// the filter runs along the truth on exact fixes), so the true error is a fixed linear map of the
// truth's independent sources (initial errors, each sensor term, the GNSS white and Gauss–Markov
// errors, the lever-arm error: its cross moments with the zero-mean others vanish) and
//   Σ(t) = Σ_term Σ_term(t),   Σ_term = Σ of a truth reduced to that term
// (its initial σ's, its noise, its share of Σ(0)). One run of the filter serves the total and every
// term (detail::aided_covariance_runs): each Σ is propagated with the same Φ, Γ, gains and reset.
// Which term dominates at cutoff, with and without GNSS, and during an outage is read off the
// contributions (an outage is a GnssErrorParams outage of the same configuration).
#pragma once

#include <cstdint>
#include <iterator>
#include <utility>
#include <vector>

#include "sins/analysis/aided_covariance.hpp"
#include "sins/flight/status.hpp"

namespace sins {

/// The independent truth sources of the aided budget (docs/aided_navigation.md §6.1).
enum class AidedTerm : std::uint8_t {
  init_position,           ///< truth_sigma_position_B
  init_velocity,           ///< truth_sigma_velocity_B
  init_attitude,           ///< truth_sigma_attitude_B
  gyro_bias,               ///< truth_imu.gyro.bias_sigma (turn-on bias)
  gyro_white,              ///< truth_imu.gyro.white_noise_density (angle random walk)
  gyro_random_walk,        ///< truth_imu.gyro.rate_random_walk
  gyro_bias_instability,   ///< truth_imu.gyro.bias_instability_sigma (its Σ(0) share and its drive)
  gyro_scale_factor,       ///< truth_imu.gyro.scale_factor_sigma (layouts with scale factors)
  accel_bias,              ///< the same five for the accelerometers
  accel_white,
  accel_random_walk,
  accel_bias_instability,
  accel_scale_factor,
  gnss_position_white,     ///< gnss.sigma_r_white_ned (R_true of the position fixes)
  gnss_velocity_white,     ///< gnss.sigma_v_white_ned
  gnss_position_gm,        ///< gnss.sigma_r_gm_ned (the Gauss–Markov position error, a truth state)
  lever_arm,               ///< gnss.lever_arm_S − filter.lever_arm_S (the lever arm the filter is wrong by)
};
inline constexpr int aided_term_count = 17;

inline const char* to_string(AidedTerm t) noexcept {
  constexpr const char* names[aided_term_count] = {
      "init.position", "init.velocity", "init.attitude", "gyro.bias", "gyro.white_noise", "gyro.random_walk",
      "gyro.bias_instability", "gyro.scale_factor", "accel.bias", "accel.white_noise", "accel.random_walk",
      "accel.bias_instability", "accel.scale_factor", "gnss.position_white", "gnss.velocity_white",
      "gnss.position_gm", "lever_arm"};
  return names[static_cast<int>(t)];
}

template <class Layout = ErrorState15>
struct AidedBudget {
  using Matrix = typename AidedCovarianceResult<Layout::size>::Matrix;
  std::vector<AidedTerm> terms;                  ///< the terms with a non-zero σ, in enum order
  std::vector<std::vector<Matrix>> contribution; ///< Σ_term at each output of total.t, per term, same order
  AidedCovarianceResult<Layout::size> total;     ///< aided_covariance of the whole truth (t, P, Σ)
};

namespace detail {

/// The truth fields of cfg reduced to one term (header comment), or false when that term's σ is zero.
/// Only the truth side is read from the result (detail::aided_truth_model): the filter, its schedule
/// and the σ its fixes report are cfg's in the one run.
template <class Layout>
bool aided_single_term(const AidedCovarianceConfig<Layout>& cfg, AidedTerm term, AidedCovarianceConfig<Layout>* one) {
  AidedCovarianceConfig<Layout> c = cfg;
  c.truth_sigma_position_B.setZero();
  c.truth_sigma_velocity_B.setZero();
  c.truth_sigma_attitude_B.setZero();
  c.gnss.sigma_r_white_ned.setZero();
  c.gnss.sigma_v_white_ned.setZero();
  c.gnss.sigma_r_gm_ned.setZero();
  c.gnss.lever_arm_S = cfg.filter.lever_arm_S;  // no lever-arm error
  // The sensor terms, in AidedTerm's order from gyro_bias (3) and accel_bias (8).
  using P = SensorErrorParams<double>;
  constexpr Vec3<double> P::*fields[5] = {&P::bias_sigma, &P::white_noise_density, &P::rate_random_walk,
                                          &P::bias_instability_sigma, &P::scale_factor_sigma};
  for (Vec3<double> P::*f : fields) {
    (c.truth_imu.gyro.*f).setZero();
    (c.truth_imu.accel.*f).setZero();
  }
  Vec3<double> src = Vec3<double>::Zero();
  Vec3<double>* dst = nullptr;
  const int i = static_cast<int>(term);
  if (i >= static_cast<int>(AidedTerm::gyro_bias) && i < static_cast<int>(AidedTerm::gnss_position_white)) {
    const bool gyro = i < static_cast<int>(AidedTerm::accel_bias);
    Vec3<double> P::*const f = fields[(i - static_cast<int>(AidedTerm::gyro_bias)) % 5];
    src = (gyro ? cfg.truth_imu.gyro : cfg.truth_imu.accel).*f;
    dst = &((gyro ? c.truth_imu.gyro : c.truth_imu.accel).*f);
  } else {
    switch (term) {
      case AidedTerm::init_position: src = cfg.truth_sigma_position_B; dst = &c.truth_sigma_position_B; break;
      case AidedTerm::init_velocity: src = cfg.truth_sigma_velocity_B; dst = &c.truth_sigma_velocity_B; break;
      case AidedTerm::init_attitude: src = cfg.truth_sigma_attitude_B; dst = &c.truth_sigma_attitude_B; break;
      case AidedTerm::gnss_position_white: src = cfg.gnss.sigma_r_white_ned; dst = &c.gnss.sigma_r_white_ned; break;
      case AidedTerm::gnss_velocity_white: src = cfg.gnss.sigma_v_white_ned; dst = &c.gnss.sigma_v_white_ned; break;
      case AidedTerm::gnss_position_gm: src = cfg.gnss.sigma_r_gm_ned; dst = &c.gnss.sigma_r_gm_ned; break;
      case AidedTerm::lever_arm:  // its source is the error l_filter − l_truth; the truth's arm is restored
        if ((cfg.gnss.lever_arm_S - cfg.filter.lever_arm_S).isZero(0.0)) return false;
        c.gnss.lever_arm_S = cfg.gnss.lever_arm_S;
        *one = c;
        return true;
      default: break;  // the sensor terms, above
    }
  }
  if (dst == nullptr || src.isZero(0.0)) return false;
  *dst = src;
  *one = c;
  return true;
}

}  // namespace detail

/// Runs the budget (header comment). On failure returns its status (what names the field) and
/// leaves *out untouched.
template <class Layout = ErrorState15>
inline Status aided_error_budget(const TruthTrajectory<double>& truth, const AidedCovarianceConfig<Layout>& cfg,
                                 AidedBudget<Layout>* out, const char** what = nullptr) {
  const Status v = detail::check_aided_inputs(truth, cfg, out != nullptr, what);
  if (!is_ok(v)) return v;
  AidedBudget<Layout> b;
  std::vector<detail::AidedTruthModel<Layout::size>> models{detail::aided_truth_model(cfg)};  // [0]: the whole truth
  for (int i = 0; i < aided_term_count; ++i) {
    const auto term = static_cast<AidedTerm>(i);
    AidedCovarianceConfig<Layout> one;
    if (!detail::aided_single_term(cfg, term, &one)) continue;
    b.terms.push_back(term);
    models.push_back(detail::aided_truth_model(one));
  }
  std::vector<std::vector<typename AidedBudget<Layout>::Matrix>> sigma;
  const Status s = detail::aided_covariance_runs(truth, cfg, models.data(), models.size(), &b.total.t,
                                                 &b.total.P_filter, &sigma, &b.total.fixes_applied, what);
  if (!is_ok(s)) return s;
  b.total.P_true = std::move(sigma[0]);
  b.contribution.assign(std::make_move_iterator(sigma.begin() + 1), std::make_move_iterator(sigma.end()));
  *out = std::move(b);
  if (what) *what = "";
  return Status::ok;
}

}  // namespace sins
