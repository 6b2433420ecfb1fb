// sins/analysis/aided_monte_carlo.hpp — the Monte Carlo of the GNSS-aided system
// (docs/aided_navigation.md §7): every realization runs the mechanization with the error-state
// filter (flight/error_state_filter.hpp) on its own corrupted IMU and its own GNSS fixes.
//
// Realization r: the free-inertial kernel's draws (RealizationKernel::start: the sensor errors of
// cfg.imu masked by cfg.terms, the pad alignment, the init.* errors — the truth model), its GNSS
// fixes (simulate_gnss with aiding.gnss, streams keyed by (seed, r): gnss_simulation.hpp), and the
// flight: every sample through the filter (compensated, mechanized, the covariance propagated),
// every fix applied once it has arrived (at the first update-interval boundary at or after
// t_i + latency, at its time of validity t_i). The filter's tuning is aiding.filter (the filter
// model), its mechanization the run's (cfg.mechanization). The blocks, threads, fixed-tree
// reduction, progress and cancellation are run_monte_carlo's (monte_carlo.hpp): the same seed
// gives the same bits for any thread count.
//
// Recorded per output time: the 12 errors of the free-inertial run (MonteCarloOutput::moments)
// and the filter's consistency statistics (MonteCarloOutput::consistency, AidedConsistency):
//   NEES  ε = eᵀ·P⁻¹·e of e = [δR_B, δV_B, φ_B] against the filter's P (9 dof) and of each triad
//         against its 3×3 block (3 dof): E[ε] = dof when the filter's P is the true covariance;
//   NIS   Σ yᵀS⁻¹y and Σ dim over the fixes tested since the previous output (accepted or rejected
//         by the gate): E[Σ NIS] = E[Σ dim] for a consistent filter (Bar-Shalom, Li & Kirubarajan,
//         Estimation with Applications to Tracking and Navigation, §5.4);
//   the fixes the gate rejected since the previous output.
// A fix the filter refuses as out of sequence (latency beyond its history, or valid before the
// previous update) is skipped, as the aided covariance skips it; any other refusal (a filter that
// lost positive definiteness, a non-finite result) fails the realization with its status.
//
// Gain (AidedGain): per_realization runs the whole filter in every realization — P, S and K of
// its own navigated state. scheduled runs the filter once along the truth with exact fixes (the
// aided covariance's run: P, S, K of the linearisation about the truth) and gives every
// realization that run's gains (ErrorStateFilter::update_gnss_scheduled): its own innovations,
// gate, feedback and compensation, no covariance propagation. The two differ by the gains'
// dependence on the navigation error, second order in it: docs §7.2 measures the difference and
// the cost of each. NEES in the scheduled mode is taken against the scheduled run's P.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "sins/analysis/aided_covariance.hpp"
#include "sins/analysis/gnss_simulation.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/error_state_filter.hpp"

namespace sins {

/// Where a realization's filter gains come from (header comment).
enum class AidedGain : std::uint8_t { per_realization = 0, scheduled = 1 };

/// The aiding of a Monte Carlo run: the filter model and the GNSS (truth and schedule).
template <class Scalar>
struct AidingConfig {
  /// The filter's tuning (IMU model, initial σ's, χ² gate, lever arm) and the base frame B of
  /// the truth (it maps the fixes). Its `mechanization` is replaced by the run's.
  ErrorStateFilterConfig<Scalar> filter{};
  GnssErrorParams<double> gnss{};  ///< schedule, outages, latency, lever arm and true errors of the fixes
  AidedGain gain{AidedGain::per_realization};

  Status validate(const char** what = nullptr) const noexcept {
    const char* w = "";
    if (!is_ok(filter.validate(&w))) {
      if (what) *what = w;
      return Status::bad_parameter;
    }
    const Status g = gnss.validate(what);
    if (!is_ok(g)) return g;
    if (!(gain == AidedGain::per_realization || gain == AidedGain::scheduled)) {
      if (what) *what = "gain";
      return Status::bad_parameter;
    }
    if (what) *what = "";
    return Status::ok;
  }
};

/// Index of each consistency statistic in an output time's row of MonteCarloOutput::consistency.
enum AidedConsistency : int {
  nees_nav = 0,       ///< eᵀP⁻¹e of [δR_B, δV_B, φ_B] (9 dof)
  nees_position = 1,  ///< of δR_B (3 dof)
  nees_velocity = 2,  ///< of δV_B (3 dof)
  nees_attitude = 3,  ///< of φ_B (3 dof)
  nis_sum = 4,        ///< Σ NIS of the fixes tested since the previous output time
  nis_dof = 5,        ///< Σ of their dimensions
  fixes_rejected = 6  ///< fixes the χ² gate rejected since the previous output time
};
inline constexpr int aided_consistency_components = 7;

/// The gains of the filter's run along the truth (AidedGain::scheduled), one per applied fix in
/// the order applied.
template <class Scalar, class Layout = ErrorState15>
using GainSchedule = std::vector<typename ErrorStateFilter<Scalar, Layout>::ScheduledGain>;

/// One realization of the aided system (header comment); the engine gives each worker one.
template <class Scalar, class Layout = ErrorState15>
class AidedRealizationKernel {
 public:
  using NavScalar = nav_scalar_t<Scalar>;
  using Filter = ErrorStateFilter<Scalar, Layout>;
  static constexpr int width = error_components + aided_consistency_components;

  /// cfg and aiding validated by the caller; `schedule` (scheduled gain) with `P_nominal` (the
  /// scheduled run's P at each output time) outlive the kernel.
  AidedRealizationKernel(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg,
                         const AidingConfig<Scalar>& aiding, const GainSchedule<Scalar, Layout>* schedule,
                         const std::vector<typename Filter::Covariance>* P_nominal)
      : base_(truth, cfg), truth_(truth), cfg_(cfg), aiding_(aiding), schedule_(schedule), P_nominal_(P_nominal) {
    ErrorStateFilterConfig<Scalar> fc = aiding.filter;
    fc.mechanization = cfg.mechanization;
    configured_ = is_ok(filter_.configure(fc));
  }

  /// Realization r: writes n_out × width values (the errors, then AidedConsistency).
  Status run(std::uint64_t r, double* out) {
    if (!configured_) return Status::bad_parameter;
    NavState<NavScalar> x0;
    Status s = base_.start(r, &x0);
    if (!is_ok(s)) return s;
    s = detail::simulate_gnss_into(truth_, aiding_.filter.frame, aiding_.gnss, cfg_.seed, r, &fixes_, nullptr);
    if (!is_ok(s)) return s;
    s = filter_.initialize(x0);
    if (!is_ok(s)) return s;
    filter_.propagate_covariance(aiding_.gain == AidedGain::per_realization);
    next_fix_ = 0;
    next_gain_ = 0;
    nis_ = dof_ = rejected_ = 0.0;
    record(0, out);
    const std::size_t n = truth_.size(), stride = cfg_.output_stride;
    const double dt = truth_.dt;
    std::size_t j = 1, countdown = stride;
    Vec3<Scalar> w0, f0;
    if (cfg_.form == ImuForm::rates) {
      w0 = base_.sample_rate(0, true);
      f0 = base_.sample_rate(0, false);
    }
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (cfg_.form == ImuForm::increments) {
        Vec3<Scalar> dth = truth_.dtheta_S[k].template cast<Scalar>();
        Vec3<Scalar> dv = truth_.dv_S[k].template cast<Scalar>();
        if (base_.gyro_on_) dth = base_.gyro_.corrupt_increment(dth, dv);  // dv: the true Δv (G·Δv)
        if (base_.accel_on_) dv = base_.accel_.corrupt_increment(dv);
        s = filter_.step_increment(dth, dv, dt);
      } else {
        const Vec3<Scalar> w1 = base_.sample_rate(k + 1, true), f1 = base_.sample_rate(k + 1, false);
        s = filter_.step_rates(w0, f0, w1, f1, dt);
        w0 = w1;
        f0 = f1;
      }
      if (!is_ok(s)) return s;
      if (filter_.mechanization().pending_samples() == 0) {
        s = apply_fixes();
        if (!is_ok(s)) return s;
      }
      if (--countdown == 0) {
        countdown = stride;
        record(j, out + j * std::size_t(width));
        ++j;
      }
    }
    return Status::ok;
  }

 private:
  // Every fix that has arrived by the state's time (the aided covariance's rule).
  Status apply_fixes() {
    const double t = double(filter_.state().t);
    while (next_fix_ < fixes_.size() && fixes_.t_arrival[next_fix_] <= t + 1e-9 * (1.0 + t)) {
      const GnssFix<NavScalar>& fix = fixes_.fixes[next_fix_];
      ++next_fix_;
      Status u = Status::ok;
      if (aiding_.gain == AidedGain::scheduled) {
        // The nominal run's gain for this fix (same schedule; a fix it skipped is skipped).
        while (next_gain_ < schedule_->size() && double((*schedule_)[next_gain_].t) < double(fix.t) - 1e-9) ++next_gain_;
        if (next_gain_ >= schedule_->size() || double((*schedule_)[next_gain_].t) > double(fix.t) + 1e-9) continue;
        u = filter_.update_gnss_scheduled(fix, (*schedule_)[next_gain_]);
        ++next_gain_;
      } else {
        u = filter_.update_gnss(fix);
      }
      if (u == Status::out_of_sequence) continue;  // (header comment)
      if (u != Status::ok && u != Status::measurement_rejected) return u;
      nis_ += double(filter_.innovation().nis);
      dof_ += double(filter_.innovation().dim);
      if (u == Status::measurement_rejected) rejected_ += 1.0;
    }
    return Status::ok;
  }

  // Output j: the errors, then the consistency statistics (header comment).
  void record(std::size_t j, double* out) {
    RealizationKernel<Scalar>::record_errors(truth_, j * cfg_.output_stride,
                                             filter_.state().template cast<double>(), out);
    const Eigen::Matrix<double, 9, 9> P =
        (aiding_.gain == AidedGain::scheduled ? (*P_nominal_)[j] : filter_.covariance())
            .template topLeftCorner<9, 9>()
            .template cast<double>();
    const Eigen::Map<const Eigen::Matrix<double, 9, 1>> e(out);
    double* c = out + error_components;
    c[nees_nav] = e.dot(P.ldlt().solve(e));
    for (Eigen::Index b = 0; b < 3; ++b) {
      const Eigen::Matrix3d Pb = P.block<3, 3>(3 * b, 3 * b);
      const Eigen::Vector3d eb = e.segment<3>(3 * b);
      c[nees_position + b] = eb.dot(Pb.ldlt().solve(eb));
    }
    c[nis_sum] = nis_;
    c[nis_dof] = dof_;
    c[fixes_rejected] = rejected_;
    nis_ = dof_ = rejected_ = 0.0;
  }

  RealizationKernel<Scalar> base_;
  const TruthTrajectory<double>& truth_;
  const MonteCarloConfig<Scalar>& cfg_;
  const AidingConfig<Scalar>& aiding_;
  const GainSchedule<Scalar, Layout>* schedule_;
  const std::vector<typename Filter::Covariance>* P_nominal_;
  Filter filter_{};
  GnssSimulation<double> fixes_{};
  std::size_t next_fix_{0}, next_gain_{0};
  double nis_{0}, dof_{0}, rejected_{0};
  bool configured_{false};
};

namespace detail {

/// The scheduled gains: the filter of `aiding` run along the truth on exact fixes
/// (detail::filter_along_truth, the aided covariance's run), its gain at every applied fix and
/// its P at every output time.
template <class Scalar, class Layout>
Status gain_schedule(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg,
                     const AidingConfig<Scalar>& aiding, GainSchedule<Scalar, Layout>* gains,
                     std::vector<typename ErrorStateFilter<Scalar, Layout>::Covariance>* P_out, const char** what) {
  using Filter = ErrorStateFilter<Scalar, Layout>;
  ErrorStateFilterConfig<Scalar> fc = aiding.filter;
  fc.mechanization = cfg.mechanization;
  gains->clear();
  P_out->clear();
  return filter_along_truth<Scalar, Layout>(
      truth, fc, aiding.gnss, cfg.form == ImuForm::rates, cfg.output_stride, [](const Filter&) {},
      [&](const Filter& f, const GnssFix<double>&) { gains->push_back(f.last_scheduled_gain()); },
      [&](const Filter& f, std::size_t) { P_out->push_back(f.covariance()); }, what);
}

}  // namespace detail

/// The Monte Carlo of the aided system (header comment): run_monte_carlo's contract and outputs
/// (`curves` receives the errors), plus out.consistency (AidedConsistency per output time). The
/// SIMD lanes do not cover the filter: out.isa is scalar. `what` names a refused field.
template <class Scalar, class Layout = ErrorState15>
Status run_aided_monte_carlo(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg,
                             const AidingConfig<Scalar>& aiding, MonteCarloOutput& out, double* curves = nullptr,
                             const ProgressFn& progress = {}, const char** what = nullptr,
                             const RealizationHook& after_realization = {}) {
  Status s = validate(truth, cfg, what);
  if (!is_ok(s)) return s;
  s = aiding.validate(what);
  if (!is_ok(s)) return s;
  IsaPath path = IsaPath::scalar;
  s = resolve_isa(cfg.isa, &path, what);  // a forced path the CPU lacks is still refused
  if (!is_ok(s)) return s;
  {  // the fixes' schedule against the truth (realization 0's draws: the checks do not depend on them)
    GnssSimulation<double> probe;
    s = simulate_gnss(truth, aiding.filter.frame, aiding.gnss, cfg.seed, 0, &probe, what);
    if (!is_ok(s)) return s;
  }
  GainSchedule<Scalar, Layout> gains;
  std::vector<typename ErrorStateFilter<Scalar, Layout>::Covariance> P_nominal;
  if (aiding.gain == AidedGain::scheduled) {
    s = detail::gain_schedule<Scalar, Layout>(truth, cfg, aiding, &gains, &P_nominal, what);
    if (!is_ok(s)) return s;
  }
  ErrorMoments root;
  s = detail::monte_carlo_engine<Scalar, false>(
      truth, cfg, IsaPath::scalar, AidedRealizationKernel<Scalar, Layout>::width,
      [&] { return AidedRealizationKernel<Scalar, Layout>(truth, cfg, aiding, &gains, &P_nominal); }, &root, curves,
      progress, what, after_realization);
  if (!is_ok(s)) return s;
  out.moments = root.columns(0, error_components);
  out.consistency = root.columns(error_components, aided_consistency_components);
  out.first_run = std::uint64_t(cfg.first_block) * cfg.block_size;
  out.isa = IsaPath::scalar;
  out.status = Status::ok;
  return Status::ok;
}

}  // namespace sins
