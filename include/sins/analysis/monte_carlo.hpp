// sins/analysis/monte_carlo.hpp — parallel, reproducible Monte Carlo of the SINS errors (seed paper §4).
//
// One realization r: draw the sensor errors of run r (streams keyed by (seed, r, sensor, term),
// random.hpp); optionally align on the pad with them (pad_alignment.hpp: the same sensor models
// corrupt the stationary pad segment over T_align, the flight starts from the aligned attitude and
// the models continue into the flight) and add the init.* errors (initial_errors.hpp); corrupt
// the shared truth IMU output sample by sample (sensor_model.hpp) — the truth is never copied —,
// run the SINS from that initial state (the true one when neither is on), and record at every
// `output_stride`-th sample the errors (docs/conventions.md §4; the covariance analysis uses the same ones):
//   δR_B = R̂_B − R_B,  δV_B = V̂_B − V_B,  φ_B = log(q_true ∘ q̂*) (Ĉ = (I − [φ_B×])·C),
//   φ_S = Cᵀ·φ_B.
// Realizations are grouped in blocks of `block_size`; threads take blocks from an atomic counter,
// and the blocks' moments are merged along a fixed tree (statistics.hpp), so the result is bit-
// identical for any thread count and for any aligned chunking (a cluster). Memory per thread is
// O(output times). The calling thread only waits and reports progress; the callback may cancel
// (the contract, and what happens on a worker's failure, at run_monte_carlo).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <new>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

#include "sins/analysis/error_terms.hpp"
#include "sins/analysis/isa.hpp"
#include "sins/analysis/initial_errors.hpp"
#include "sins/analysis/pad_alignment.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/imu/sensor_model.hpp"
#include "sins/analysis/statistics.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

enum class ImuForm : std::uint8_t { increments = 0, rates = 1 };

template <class Scalar>
struct MonteCarloConfig {
  ImuErrorParams<Scalar> imu{};   ///< sensor parameters (only the terms in `terms` are used)
  TermMask terms{};               ///< which error terms are on (empty = the ideal mode)
  std::uint64_t runs{30};         ///< realizations in the whole study
  std::uint64_t seed{1};          ///< master seed
  unsigned threads{0};            ///< 0 = all hardware threads
  std::size_t output_stride{200}; ///< samples between output times (200 × 5 ms = 1 s)
  std::size_t block_size{4};      ///< realizations per reduction leaf (part of the result's identity)
  std::size_t first_block{0};     ///< chunk [first_block, end_block) of the study; end 0 = all
  std::size_t end_block{0};
  ImuForm form{ImuForm::increments};
  MechanizationConfig<Scalar> mechanization{};
  /// Instruction-set path (isa.hpp): automatic = SINS_ISA if set, else the widest the CPU has.
  /// Every path gives the same bits; a forced path the CPU lacks is refused (bad_parameter).
  IsaPath isa{IsaPath::automatic};
  InitialErrorParams<double> init{};  ///< σ of the init.* terms (only those in `terms` are drawn)
  AlignmentConfig alignment{};        ///< pad alignment (off: the flight starts from the true attitude)

  std::size_t n_blocks() const noexcept { return std::size_t((runs + block_size - 1) / block_size); }
  std::size_t chunk_end() const noexcept { return end_block == 0 ? n_blocks() : end_block; }
};

/// Output times of a truth of n samples: k = 0, stride, 2·stride, … ≤ n − 1.
inline std::size_t output_count(std::size_t n_samples, std::size_t stride) noexcept {
  return n_samples == 0 || stride == 0 ? 0 : (n_samples - 1) / stride + 1;
}

/// Stated memory bound of the per-realization curves a caller keeps (`curves`, Python keep_runs):
/// 4 GiB. A larger request is refused with Status::too_large before anything is allocated.
inline constexpr std::uint64_t max_curves_bytes = std::uint64_t(4) << 30;

/// Bytes of the curves of `runs` realizations over a truth of n samples at output `stride`:
/// runs · output_count · error_components · sizeof(double); UINT64_MAX if that overflows.
inline std::uint64_t curves_bytes(std::uint64_t runs, std::size_t n_samples, std::size_t stride) noexcept {
  const std::uint64_t n_out = output_count(n_samples, stride);
  const std::uint64_t per_run = n_out * std::uint64_t(error_components) * sizeof(double);
  if (per_run != 0 && runs > std::numeric_limits<std::uint64_t>::max() / per_run)
    return std::numeric_limits<std::uint64_t>::max();
  return runs * per_run;
}

/// Full configuration-time validation; `what` names the offending field.
template <class Scalar>
Status validate(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg, const char** what) {
  auto fail = [&](Status s, const char* name) {
    if (what) *what = name;
    return s;
  };
  if (!truth.consistent()) return fail(Status::size_mismatch, "truth");
  if (cfg.runs < 2) return fail(Status::bad_parameter, "runs");
  if (cfg.block_size < 1) return fail(Status::bad_parameter, "block_size");
  if (cfg.output_stride < 1) return fail(Status::bad_parameter, "output_stride");
  // The mechanization first: the stride check below divides by coning_samples (≥ 1 once valid).
  if (!is_ok(cfg.mechanization.validate())) return fail(Status::bad_parameter, "mechanization");
  if (cfg.form == ImuForm::increments && cfg.output_stride % std::size_t(cfg.mechanization.coning_samples) != 0)
    return fail(Status::bad_parameter, "output_stride (must be a multiple of coning_samples)");
  if (cfg.form == ImuForm::rates && cfg.mechanization.coning_samples != 1)
    return fail(Status::bad_parameter, "coning_samples (rate form needs 1)");
  if (!(truth.dt > 0.0 && truth.dt <= double(cfg.mechanization.max_dt)))
    return fail(Status::bad_time_step, "dt (must be in (0, mechanization.max_dt])");
  if (cfg.first_block >= cfg.chunk_end() || cfg.chunk_end() > cfg.n_blocks())
    return fail(Status::bad_parameter, "first_block/end_block");
  const char* field = nullptr;
  if (!is_ok(cfg.imu.validate(&field))) return fail(Status::bad_parameter, field);
  if (!is_ok(cfg.init.validate(&field))) return fail(Status::bad_parameter, field);
  if (cfg.terms.has(InitKind::azimuth) && !(cfg.alignment.enabled && cfg.alignment.azimuth == AzimuthSource::optical))
    return fail(Status::bad_parameter, "terms (init.azimuth needs alignment with the optical azimuth)");
  if (!is_ok(validate_alignment(cfg.alignment, truth, nullptr, &field))) return fail(Status::bad_parameter, field);
  if (what) *what = "";
  return Status::ok;
}

template <class S, int W> class LaneKernel;
template <class S, class Layout> class AidedRealizationKernel;
#if SINS_HAVE_LANES
template <class S> SINS_TARGET_AVX2 Status lane_flight_avx2(LaneKernel<S, 4>& k, double* const* errors) noexcept;
template <class S> SINS_TARGET_AVX512 Status lane_flight_avx512(LaneKernel<S, 8>& k, double* const* errors) noexcept;
#endif

/// Runs one realization; writes errors[n_out × error_components]. The kernel is separate from the
/// threading. A realization is two phases:
///   start(r, &x0)     draws realization r's sensor errors and returns the flight's initial
///                     navigation state x0; afterwards the two SensorErrorModel objects are in
///                     the state they have at lift-off (everything the flight needs is in them
///                     and in x0);
///   flight(x0, out)   the flight loop from x0 over the whole truth, recording the errors.
/// run(r, out) = start + flight. The lane kernel (monte_carlo_lanes.hpp) calls start() per lane
/// (scalar code) and then advances W flights in SIMD lanes.
template <class Scalar>
class RealizationKernel {
 public:
  using NavScalar = nav_scalar_t<Scalar>;

  RealizationKernel(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg) noexcept
      : truth_(truth), cfg_(cfg), mech_(cfg.mechanization) {
    const ImuErrorParams<Scalar> p = masked(cfg.imu, cfg.terms);
    const Scalar dt = Scalar(truth.dt);
    gyro_ok_ = is_ok(gyro_.configure(p.gyro, dt));
    accel_ok_ = is_ok(accel_.configure(p.accel, dt));
    gyro_on_ = !gyro_.is_zero();
    accel_on_ = !accel_.is_zero();
    align_ok_ = is_ok(validate_alignment(cfg.alignment, truth, &aligner_, nullptr));
    if (cfg.alignment.enabled && align_ok_) align_samples_ = cfg.alignment.samples(truth.dt);
  }

  /// Phase (a) of realization `realization`: draws its sensor errors, runs the pad alignment with
  /// them (if on; the sensor models then stand at lift-off, T_align after their turn-on), adds the
  /// init.* errors and writes the flight's initial navigation state to *x0. bad_parameter if the
  /// kernel's configuration was invalid, the alignment's status if it failed; *x0 is untouched on
  /// failure.
  Status start(std::uint64_t realization, NavState<NavScalar>* x0) noexcept {
    if (!(gyro_ok_ && accel_ok_ && align_ok_) || x0 == nullptr) return Status::bad_parameter;
    gyro_.start_run(cfg_.seed, realization, SensorId::gyro);
    accel_.start_run(cfg_.seed, realization, SensorId::accel);
    NavState<NavScalar> x = truth_.state(0).template cast<NavScalar>();
    if (cfg_.alignment.enabled) {
      Quat<double> q;
      const Status s = align(realization, &q);
      if (!is_ok(s)) return s;
      x.q_B_S = q.template cast<NavScalar>();
    }
    apply_initial_errors(cfg_.init, cfg_.terms, cfg_.seed, realization, &x);
    *x0 = x;
    return Status::ok;
  }

  /// Phase (b): the flight from x0 with the sensor models as start() left them.
  Status flight(const NavState<NavScalar>& x0, double* errors) noexcept {
    Status s = mech_.initialize(x0);
    if (!is_ok(s)) return s;
    record(0, errors);
    const std::size_t n = truth_.size(), stride = cfg_.output_stride;
    const double dt = truth_.dt;  // the state (and time) is in the navigation scalar, double
    std::size_t j = 1;
    if (cfg_.form == ImuForm::increments) {
      std::size_t countdown = stride;  // samples to the next output (no division in the loop)
      for (std::size_t k = 0; k + 1 < n; ++k) {
        Vec3<Scalar> dth = truth_.dtheta_S[k].template cast<Scalar>();
        Vec3<Scalar> dv = truth_.dv_S[k].template cast<Scalar>();
        if (gyro_on_) dth = gyro_.corrupt_increment(dth, dv);  // dv: the true Δv (G·Δv)
        if (accel_on_) dv = accel_.corrupt_increment(dv);
        s = mech_.step_increment(dth, dv, dt);
        if (!is_ok(s)) return s;
        if (--countdown == 0) {
          countdown = stride;
          record(j, errors + j * error_components);
          ++j;
        }
      }
    } else {
      Vec3<Scalar> w0 = sample_rate(0, true), f0 = sample_rate(0, false);
      std::size_t countdown = stride;
      for (std::size_t k = 0; k + 1 < n; ++k) {
        const Vec3<Scalar> w1 = sample_rate(k + 1, true), f1 = sample_rate(k + 1, false);
        s = mech_.step_rates(w0, f0, w1, f1, dt);
        if (!is_ok(s)) return s;
        w0 = w1;
        f0 = f1;
        if (--countdown == 0) {
          countdown = stride;
          record(j, errors + j * error_components);
          ++j;
        }
      }
    }
    return Status::ok;
  }

  Status run(std::uint64_t realization, double* errors) noexcept {
    NavState<NavScalar> x0;
    const Status s = start(realization, &x0);
    if (!is_ok(s)) return s;
    return flight(x0, errors);
  }

  /// The sensor models (after start(): their state at lift-off).
  const SensorErrorModel<Scalar>& gyro() const noexcept { return gyro_; }
  const SensorErrorModel<Scalar>& accel() const noexcept { return accel_; }

  /// Errors of the state x against truth sample k into out[0 … 11], in double (header comment).
  static void record_errors(const TruthTrajectory<double>& truth, std::size_t k, const NavState<double>& x,
                            double* out) noexcept {
    const Vec3<double> dR = x.R_B - truth.R_B[k];
    const Vec3<double> dV = x.V_B - truth.V_B[k];
    const Vec3<double> phi_B = attitude_error_B(truth.q_B_S[k], x.q_B_S);
    const Vec3<double> phi_S = truth.q_B_S[k].conjugate() * phi_B;
    for (int i = 0; i < 3; ++i) {
      out[i] = dR[i];
      out[3 + i] = dV[i];
      out[6 + i] = phi_B[i];
      out[9 + i] = phi_S[i];
    }
  }

 private:
  template <class, int> friend class LaneKernel;
  template <class, class> friend class AidedRealizationKernel;
  // The pad alignment of this realization (pad_alignment.hpp): the window is the last n samples
  // of the pad segment before the flight's first one — increments n … 1 before it, or (rate
  // form) the rate samples n … 1 before it, the flight's own first sample being the lift-off one.
  Status align(std::uint64_t realization, Quat<double>* q) noexcept {
    const TruthTrajectory<double>& pad = *cfg_.alignment.pad;
    const std::size_t n = align_samples_, k0 = pad.size() - 1 - n;
    Vec3<double> sw = Vec3<double>::Zero(), sf = Vec3<double>::Zero();
    if (cfg_.form == ImuForm::increments) {
      for (std::size_t k = k0; k < k0 + n; ++k) {
        const Vec3<Scalar> dth = pad.dtheta_S[k].template cast<Scalar>(), dv = pad.dv_S[k].template cast<Scalar>();
        sw += (gyro_on_ ? gyro_.corrupt_increment(dth, dv) : dth).template cast<double>();
        sf += (accel_on_ ? accel_.corrupt_increment(dv) : dv).template cast<double>();
      }
      sw /= double(n) * pad.dt;
      sf /= double(n) * pad.dt;
    } else {
      for (std::size_t k = k0; k < k0 + n; ++k) {
        const Vec3<Scalar> w = pad.omega_S[k].template cast<Scalar>(), f = pad.f_S[k].template cast<Scalar>();
        sw += (gyro_on_ ? gyro_.corrupt_rate(w, f) : w).template cast<double>();
        sf += (accel_on_ ? accel_.corrupt_rate(f) : f).template cast<double>();
      }
      sw /= double(n);
      sf /= double(n);
    }
    double yaw_error = 0.0;
    if (cfg_.terms.has(InitKind::azimuth))
      yaw_error = cfg_.alignment.azimuth_sigma * initial_error_normals(cfg_.seed, realization, ErrorTerm::init_azimuth)[0];
    return aligner_.align(sf, sw, yaw_error, q);
  }

  Vec3<Scalar> sample_rate(std::size_t k, bool gyro) noexcept {
    if (gyro) {
      const Vec3<Scalar> w = truth_.omega_S[k].template cast<Scalar>();
      return gyro_on_ ? gyro_.corrupt_rate(w, truth_.f_S[k].template cast<Scalar>()) : w;
    }
    const Vec3<Scalar> f = truth_.f_S[k].template cast<Scalar>();
    return accel_on_ ? accel_.corrupt_rate(f) : f;
  }

  // Errors at output index j (truth sample j·stride) into out[0 … 11], in double.
  void record(std::size_t j, double* out) const noexcept {
    record_errors(truth_, j * cfg_.output_stride, mech_.state().template cast<double>(), out);
  }

  const TruthTrajectory<double>& truth_;
  const MonteCarloConfig<Scalar>& cfg_;
  Mechanization<Scalar> mech_;
  SensorErrorModel<Scalar> gyro_, accel_;
  bool gyro_ok_{false}, accel_ok_{false}, gyro_on_{false}, accel_on_{false}, align_ok_{false};
  PadAligner aligner_{};
  std::size_t align_samples_{0};
};

/// Result of a (chunk of a) study: the moments of its tree root and, optionally, every curve.
struct MonteCarloOutput {
  ErrorMoments moments;        ///< of the errors (error_components per output time)
  /// Aided runs (aided_monte_carlo.hpp): the filter's consistency statistics per output time
  /// (aided_consistency_components, AidedConsistency); empty for the free-inertial run.
  ErrorMoments consistency;
  std::uint64_t first_run{0};  ///< realizations [first_run, first_run + moments.count)
  IsaPath isa{IsaPath::scalar}; ///< the instruction-set path that ran (isa.hpp)
  Status status{Status::ok};   ///< ok once a run succeeded (a failed run leaves the whole struct untouched)
};

/// Progress callback, called from the calling thread about every 100 ms while workers run and
/// once at the end: (realizations done, realizations in this call); return false to cancel.
using ProgressFn = std::function<bool(std::uint64_t, std::uint64_t)>;

/// Instrumentation hook, called in the worker thread after realization r is recorded (tests use
/// it to order events and to inject failures). It may throw: that is a worker failure.
using RealizationHook = std::function<void(std::uint64_t)>;

namespace detail {

/// The engine of run_monte_carlo (its contract below: blocks, threads, the fixed-tree reduction,
/// progress, cancellation, failures) for any scalar kernel: make_kernel() gives each worker its
/// kernel, whose run(r, record) writes realization r's n_out × record_width values (the first
/// error_components of each output time are the errors, which `curves` receives; an aided kernel
/// appends its consistency statistics). The SIMD lanes (unaided only: with_lanes) when `path`
/// names them. On success *root holds the moments of the chunk (record_width values per output
/// time).
template <class Scalar, bool with_lanes, class MakeKernel>
Status monte_carlo_engine(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg, IsaPath path,
                          int record_width, const MakeKernel& make_kernel, ErrorMoments* root, double* curves,
                          const ProgressFn& progress, const char** what, const RealizationHook& after_realization) {
  static_cast<void>(path);  // (read by the lane dispatch only)
  const std::size_t n_out = output_count(truth.size(), cfg.output_stride);
  const std::size_t b0 = cfg.first_block, b1 = cfg.chunk_end();
  const std::uint64_t run0 = std::uint64_t(b0) * cfg.block_size;
  const std::uint64_t run1 = std::min<std::uint64_t>(cfg.runs, std::uint64_t(b1) * cfg.block_size);
  const std::uint64_t total = run1 - run0;
  if (curves != nullptr && curves_bytes(total, truth.size(), cfg.output_stride) > max_curves_bytes) {
    if (what) *what = "curves (keep_runs): above max_curves_bytes";
    return Status::too_large;
  }
  const std::size_t w = std::size_t(record_width);
  unsigned threads = cfg.threads ? cfg.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = unsigned(std::min<std::size_t>(threads, b1 - b0));

  TreeReducer reducer(b0, b1);
  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<std::size_t> next_block{b0};
  std::atomic<std::uint64_t> done{0};
  std::atomic<bool> cancel{false};
  std::atomic<int> failure{int(Status::ok)};
  std::atomic<const char*> failure_what{nullptr};
  unsigned running = 0;

  // The first failure wins; every worker stops at its next realization.
  auto fail = [&](Status s, const char* name) noexcept {
    int expected = int(Status::ok);
    if (failure.compare_exchange_strong(expected, int(s))) failure_what.store(name);
    cancel.store(true);
  };

  // One realization is recorded: its moments into its block's leaf, its curve, the hook.
  auto recorded = [&](std::uint64_t r, const double* errors, ErrorMoments& m) {
    m.add(errors);
    if (curves) {
      double* c = curves + (r - run0) * n_out * error_components;
      for (std::size_t j = 0; j < n_out; ++j)
        std::copy(errors + j * w, errors + j * w + error_components, c + j * error_components);
    }
    if (after_realization) after_realization(r);
    done.fetch_add(1);
  };

  auto scalar_worker = [&]() {
    auto kernel = make_kernel();
    std::vector<double> errors(n_out * w);
    while (!cancel.load()) {
      const std::size_t b = next_block.fetch_add(1);
      if (b >= b1) break;
      ErrorMoments m(n_out, record_width);
      const std::uint64_t r_begin = std::uint64_t(b) * cfg.block_size;
      const std::uint64_t r_end = std::min<std::uint64_t>(cfg.runs, r_begin + cfg.block_size);
      bool complete = true;
      for (std::uint64_t r = r_begin; r < r_end; ++r) {
        if (cancel.load()) {
          complete = false;
          break;
        }
        const Status s = kernel.run(r, errors.data());
        if (!is_ok(s)) {
          fail(s, "realization");
          complete = false;
          break;
        }
        recorded(r, errors.data(), m);
      }
      if (!complete) break;
      std::lock_guard<std::mutex> lock(mutex);
      reducer.add_leaf(b, std::move(m));  // a finished block counts even if cancelled later
    }
  };

#if SINS_HAVE_LANES
  // W realizations per lane group; a worker takes ⌈W/block_size⌉ consecutive blocks at a time and
  // runs their realizations in order, W at a time (the last group padded with copies of its last
  // realization, whose results are dropped). Each block's leaf is added once its last
  // realization is recorded, exactly as in the scalar worker; a cancel seen between two
  // realizations of a group stops the recording there (the contract of run_monte_carlo).
  auto lane_worker = [&](auto width, auto flight) {
    constexpr int W = decltype(width)::value;
    RealizationKernel<Scalar> kernel(truth, cfg);  // a failed group is redone by it
    auto lanes = std::make_unique<LaneKernel<Scalar, W>>(truth, cfg);
    std::vector<double> errors(std::size_t(W) * n_out * error_components);
    double* lane_errors[std::size_t(W)];
    for (std::size_t l = 0; l < std::size_t(W); ++l) lane_errors[l] = errors.data() + l * n_out * error_components;
    const std::size_t per_claim = std::max<std::size_t>(1, (std::size_t(W) + cfg.block_size - 1) / cfg.block_size);
    std::vector<ErrorMoments> leaves;
    while (!cancel.load()) {
      const std::size_t b = next_block.fetch_add(per_claim);
      if (b >= b1) break;
      const std::size_t be = std::min(b1, b + per_claim);
      leaves.clear();
      for (std::size_t i = b; i < be; ++i) leaves.emplace_back(n_out);
      const std::uint64_t r_begin = std::uint64_t(b) * cfg.block_size;
      const std::uint64_t r_end = std::min<std::uint64_t>(cfg.runs, std::uint64_t(be) * cfg.block_size);
      bool complete = true;
      for (std::uint64_t r = r_begin; r < r_end && complete; r += std::uint64_t(W)) {
        if (cancel.load()) {
          complete = false;
          break;
        }
        const std::size_t valid = std::size_t(std::min<std::uint64_t>(std::uint64_t(W), r_end - r));
        std::uint64_t rs[std::size_t(W)];
        for (std::size_t l = 0; l < std::size_t(W); ++l) rs[l] = r + std::uint64_t(std::min(l, valid - 1));
        Status s = lanes->start(rs);
        if (is_ok(s)) s = flight(*lanes, lane_errors);
        if (!is_ok(s)) {  // the scalar kernel redoes the group and reports the failing realization
          for (std::size_t l = 0; l < valid && complete; ++l) {
            const Status sl = kernel.run(rs[l], lane_errors[l]);
            if (!is_ok(sl)) {
              fail(sl, "realization");
              complete = false;
            }
          }
          if (!complete) break;
        }
        for (std::size_t l = 0; l < valid; ++l) {
          if (l > 0 && cancel.load()) {  // stop at the next realization, as the scalar worker does
            complete = false;
            break;
          }
          const std::uint64_t rl = rs[l];
          const std::size_t blk = std::size_t(rl / cfg.block_size);
          recorded(rl, lane_errors[l], leaves[blk - b]);
          if (rl + 1 == std::min<std::uint64_t>(cfg.runs, std::uint64_t(blk + 1) * cfg.block_size)) {
            std::lock_guard<std::mutex> lock(mutex);
            reducer.add_leaf(blk, std::move(leaves[blk - b]));  // a finished block counts even if cancelled later
          }
        }
      }
      if (!complete) break;
    }
  };
#endif

  auto worker = [&]() noexcept {
    try {
#if SINS_HAVE_LANES
      if constexpr (with_lanes) {
        if (path == IsaPath::avx512)
          lane_worker(std::integral_constant<int, 8>{},
                      [](LaneKernel<Scalar, 8>& k, double* const* e) { return lane_flight_avx512<Scalar>(k, e); });
        else if (path == IsaPath::avx2)
          lane_worker(std::integral_constant<int, 4>{},
                      [](LaneKernel<Scalar, 4>& k, double* const* e) { return lane_flight_avx2<Scalar>(k, e); });
        else
          scalar_worker();
      } else {
        scalar_worker();
      }
#else
      scalar_worker();
#endif
    } catch (const std::bad_alloc&) {
      fail(Status::worker_failed, "worker (out of memory)");
    } catch (...) {
      fail(Status::worker_failed, "worker (exception)");
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    cv.notify_all();
  };

  std::vector<std::thread> pool;
  try {
    pool.reserve(threads);
    for (unsigned i = 0; i < threads; ++i) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++running;
      }
      try {
        pool.emplace_back(worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        --running;
        throw;
      }
    }
  } catch (...) {
    fail(Status::worker_failed, "threads");
  }
  std::exception_ptr progress_error;
  auto report = [&]() {
    if (!progress || progress_error) return;
    try {
      if (!progress(done.load(), total)) cancel.store(true);
    } catch (...) {
      progress_error = std::current_exception();
      cancel.store(true);
    }
  };
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {  // NOLINT(bugprone-infinite-loop): the workers decrement it under `mutex`
      cv.wait_for(lock, std::chrono::milliseconds(100));
      lock.unlock();
      report();
      lock.lock();
    }
  }
  for (auto& t : pool) t.join();
  report();  // the final call: all work has stopped, so its answer cannot change the result
  if (progress_error) std::rethrow_exception(progress_error);

  if (failure.load() != int(Status::ok)) {
    if (what) *what = failure_what.load();
    return Status(failure.load());
  }
  if (!reducer.done()) return Status::cancelled;
  *root = std::move(reducer.root());
  return Status::ok;
}


}  // namespace detail

/// Runs the realizations of blocks [cfg.first_block, cfg.chunk_end()). `curves`, if not null,
/// receives every realization's errors as [runs_in_chunk × n_out × error_components].
///
/// Threads: min(cfg.threads (0 = hardware threads), blocks in the chunk). A block is the unit of
/// work a thread takes (its leaf moments are accumulated in realization order), so a chunk of B
/// blocks keeps at most B threads busy (30 runs in blocks of 4: 8). block_size is part of the
/// result's identity (it fixes the reduction tree): for more threads on few runs choose a smaller
/// block_size, which gives a different, equally valid, bit-reproducible result.
///
/// Cancellation: a false answer from `progress` stops the workers at the next realization; a
/// block already finished is never discarded. The status says whether the result is complete,
/// not how the callback answered: `cancelled` if a realization of the chunk was left undone, `ok`
/// with the full result if every realization had already finished when the answer came (in
/// particular the answer to the final call, made after the join, cancels nothing).
///
/// Failures: a realization's non-ok status is returned (`what` = "realization"); an exception in
/// a worker (std::bad_alloc, or anything thrown by `after_realization`) stops every worker and
/// returns `worker_failed` (`what` = "worker (out of memory)" or "worker (exception)"), and so
/// does a failure to start a thread (`what` = "threads"). An exception thrown by `progress`
/// cancels the workers, is held until they are joined and is then rethrown. On any non-ok result
/// `out` is left untouched and the content of `curves` is unspecified.
template <class Scalar>
Status run_monte_carlo(const TruthTrajectory<double>& truth, const MonteCarloConfig<Scalar>& cfg,
                       MonteCarloOutput& out, double* curves = nullptr, const ProgressFn& progress = {},
                       const char** what = nullptr, const RealizationHook& after_realization = {}) {
  const Status v = validate(truth, cfg, what);
  if (!is_ok(v)) return v;
  IsaPath path = IsaPath::scalar;
  const Status vi = resolve_isa(cfg.isa, &path, what);
  if (!is_ok(vi)) return vi;
#if SINS_HAVE_LANES
  if (!LaneKernel<Scalar, 4>::covers(cfg)) path = IsaPath::scalar;  // (header comment of monte_carlo_lanes.hpp)
#else
  path = IsaPath::scalar;
#endif
  ErrorMoments root;
  const Status s = detail::monte_carlo_engine<Scalar, true>(
      truth, cfg, path, error_components, [&] { return RealizationKernel<Scalar>(truth, cfg); }, &root, curves,
      progress, what, after_realization);
  if (s == Status::too_large) out.status = s;  // (as before the engine was shared)
  if (!is_ok(s)) return s;
  out.moments = std::move(root);
  out.consistency = ErrorMoments{};
  out.first_run = std::uint64_t(cfg.first_block) * cfg.block_size;
  out.isa = path;
  out.status = Status::ok;
  return Status::ok;
}

}  // namespace sins

// The lane kernel (it uses RealizationKernel, and run_monte_carlo above instantiates it).
#include "sins/analysis/monte_carlo_lanes.hpp"
