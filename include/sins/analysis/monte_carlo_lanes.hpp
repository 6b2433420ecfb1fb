// sins/analysis/monte_carlo_lanes.hpp — the Monte Carlo flight loop for W realizations at once,
// one per SIMD lane (structure of arrays), with the bits of the scalar kernel.
//
// Per lane the realization is started by the scalar RealizationKernel::start (its sensor errors
// drawn, the mechanization initialised); the lanes' sensor-model states are then loaded into
// packs (flight/lanes.hpp) and the flight loop runs once for all lanes: one read of the shared
// truth sample, the sensor-error model (corrupt_sample_lanes, sensor_model.hpp) and the
// increment-form update (increment_update_lanes, mechanization.hpp) — the same functions the
// scalar kernel runs, instantiated for Pack instead of a scalar — and every output time the
// errors of each lane by the scalar RealizationKernel::record_errors. Each lane draws from its
// own realization's streams, drawn for all lanes at once (imu/random_lanes.hpp: Philox over the
// lanes, the ziggurat's fast path in lanes, its rare slow path by the lane's scalar stream), so lane l's numbers depend only on its
// realization, never on the lane, block or thread (docs/monte_carlo_lanes.md).
//
// Covered: the increment form with central or j2 gravity (or none); anything else (the rate
// form, wgs84 gravity) runs the scalar kernel. A lane that fails (a non-finite sample or state)
// makes the engine redo the group with the scalar kernel, which reports the status.
//
// ISA: lane_flight_avx2 (W = 4) and lane_flight_avx512 (W = 8) are the flight loop compiled,
// with everything it calls inlined (flatten), for those targets; the engine calls one of them
// only after isa.hpp has found the CPU's support. Bit-identity across paths needs no FMA
// contraction in the user's build (-ffp-contract=off, as for random.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/lanes.hpp"
#include "sins/imu/random_lanes.hpp"

#if SINS_HAVE_LANES

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sins {

/// The per-sample state of one sensor triad in W lanes, loaded from W started SensorErrorModels.
template <class S, int W>
class LaneSensors {
 public:
  using T = Pack<S, W>;

  void load(SensorErrorModel<S>* const* models) noexcept {
    k_ = models[0]->k_;  // the same constants in every lane (one configuration)
    NormalStream* white[std::size_t(W)];
    NormalStream* walk[std::size_t(W)];
    NormalStream* markov[std::size_t(W)];
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      const SensorErrorModel<S>& m = *models[l];
      for (int i = 0; i < 9; ++i) st_.A[i].set(l, m.A_(i / 3, i % 3));
      for (int i = 0; i < 9; ++i) st_.G[i].set(l, m.G_(i / 3, i % 3));
      set(st_.bias, l, m.bias_);
      set(st_.rw, l, m.rw_);
      set(st_.gm, l, m.gm_);
      set(st_.residual, l, m.residual_);
      st_.has_matrix.v[l] = m.has_matrix_ ? -1 : 0;
      st_.has_g.v[l] = m.has_g_ ? -1 : 0;
      white[l] = &models[l]->white_;
      walk[l] = &models[l]->walk_;
      markov[l] = &models[l]->markov_;
    }
    white_.attach(white);
    walk_.attach(walk);
    markov_.attach(markov);
  }

  /// One sample of the W lanes; `f` as corrupt_sample_lanes (the gyro's specific force, or null).
  template <bool increment>
  SINS_ALWAYS_INLINE V3<T> corrupt(const V3<T>& x, const V3<T>* f = nullptr) noexcept {
    auto draw = [this](ErrorTerm t) {
      NormalLanes<W>& s = t == ErrorTerm::white_noise ? white_ : (t == ErrorTerm::random_walk ? walk_ : markov_);
      Pack<double, W> a{}, b{}, c{};
      s.next3(a, b, c);
      return V3<T>{to_lane<T>(a), to_lane<T>(b), to_lane<T>(c)};
    };
    return corrupt_sample_lanes<increment>(k_, st_, x, f, draw);
  }

 private:
  static void set(V3<T>& v, std::size_t l, const Vec3<S>& x) noexcept {
    v.x.set(l, x.x());
    v.y.set(l, x.y());
    v.z.set(l, x.z());
  }

  SensorSampleConstants<S> k_{};
  SensorSampleState<T> st_{};
  NormalLanes<W> white_, walk_, markov_;
};

/// W realizations of the increment-form flight loop in lanes (header comment).
template <class S, int W>
class LaneKernel {
 public:
  using T = Pack<S, W>;
  using NS = nav_scalar_t<S>;
  using N = Pack<NS, W>;
  static constexpr int width = W;

  LaneKernel(const TruthTrajectory<double>& truth, const MonteCarloConfig<S>& cfg) noexcept
      : truth_(truth), cfg_(cfg), kernels_(make_kernels(truth, cfg, std::make_index_sequence<std::size_t(W)>{})) {}

  /// True if the lane kernel covers this configuration (header comment).
  static bool covers(const MonteCarloConfig<S>& cfg) noexcept {
    return cfg.form == ImuForm::increments &&
           (!cfg.mechanization.gravity_on || cfg.mechanization.gravity.kind != GravityKind::wgs84);
  }

  /// Starts realizations r[0 … W−1] (scalar code, one per lane) and loads the lanes.
  Status start(const std::uint64_t* r) noexcept {
    SensorErrorModel<S>* gyro[std::size_t(W)];
    SensorErrorModel<S>* accel[std::size_t(W)];
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      // RealizationKernel::start, then the mechanization's initialisation as its flight() does
      // it (q renormalised there): the lane starts from the state the scalar flight starts from.
      RealizationKernel<S>& k = kernels_[std::size_t(l)];
      NavState<NS> x_start;
      Status s = k.start(r[l], &x_start);
      if (!is_ok(s)) return s;
      s = k.mech_.initialize(x_start);
      if (!is_ok(s)) return s;
      const NavState<NS>& x0 = k.mech_.state();
      q_.w.set(l, x0.q_B_S.w());
      q_.x.set(l, x0.q_B_S.x());
      q_.y.set(l, x0.q_B_S.y());
      q_.z.set(l, x0.q_B_S.z());
      V_.x.set(l, x0.V_B.x());
      V_.y.set(l, x0.V_B.y());
      V_.z.set(l, x0.V_B.z());
      R_.x.set(l, x0.R_B.x());
      R_.y.set(l, x0.R_B.y());
      R_.z.set(l, x0.R_B.z());
      if (l == 0) t_ = x0.t;
      gyro[l] = &kernels_[std::size_t(l)].gyro_;
      accel[l] = &kernels_[std::size_t(l)].accel_;
    }
    gyro_on_ = kernels_[0].gyro_on_;
    accel_on_ = kernels_[0].accel_on_;
    gyro_.load(gyro);
    accel_.load(accel);
    g_valid_ = false;
    pending_ = 0;
    pending_time_ = NS(0);
    poison_ = T(S(0));
    return Status::ok;
  }

  /// The flight loop of the started lanes; errors[l] receives lane l's n_out × 12 errors.
  /// Non-ok if any lane failed (the engine then redoes the group with the scalar kernel).
  SINS_ALWAYS_INLINE Status flight(double* const* errors) noexcept {
    switch (cfg_.mechanization.coning_samples) {
      case 1: return loop<1>(errors);
      case 2: return loop<2>(errors);
      case 3: return loop<3>(errors);
      default: return loop<4>(errors);
    }
  }

 private:
  template <std::size_t... I>
  static std::array<RealizationKernel<S>, std::size_t(W)> make_kernels(const TruthTrajectory<double>& truth,
                                                           const MonteCarloConfig<S>& cfg,
                                                           std::index_sequence<I...>) noexcept {
    return {{(static_cast<void>(I), RealizationKernel<S>(truth, cfg))...}};
  }

  template <int n>
  SINS_ALWAYS_INLINE Status loop(double* const* errors) noexcept {
    record(0, errors);
    const std::size_t n_samples = truth_.size(), stride = cfg_.output_stride;
    const NS dt = NS(truth_.dt);
    std::size_t j = 1, countdown = stride;
    for (std::size_t k = 0; k + 1 < n_samples; ++k) {
      const Vec3<double>& a = truth_.dtheta_S[k];
      const Vec3<double>& b = truth_.dv_S[k];
      V3<T> dth{T(S(a.x())), T(S(a.y())), T(S(a.z()))};
      V3<T> dv{T(S(b.x())), T(S(b.y())), T(S(b.z()))};
      if (gyro_on_) dth = gyro_.template corrupt<true>(dth, &dv);  // dv: the true Δv, for G·Δv
      if (accel_on_) dv = accel_.template corrupt<true>(dv);
      // Mechanization::check_sample: finite samples (x − x is 0 for a finite x, NaN otherwise;
      // the sum keeps a NaN, checked at each output: a failed group is redone anyway); dt was
      // validated; time increasing.
      poison_ += nonfinite(dth) + nonfinite(dv);
      if (!(t_ + (pending_time_ + dt) > t_)) return Status::time_not_increasing;
      dth_[pending_] = dth;
      dv_[pending_] = dv;
      dts_[pending_] = dt;
      if (pending_ + 1 < n) {
        pending_time_ += dt;
        ++pending_;
      } else {
        const Status s = update<n>();
        if (!is_ok(s)) return s;
        pending_ = 0;
        pending_time_ = NS(0);
      }
      if (--countdown == 0) {
        countdown = stride;
        if (!all(poison_ == T(S(0)))) return Status::non_finite_input;
        record(j, errors);
        ++j;
      }
    }
    return all(poison_ == T(S(0))) ? Status::ok : Status::non_finite_input;
  }

  template <class P>
  static SINS_ALWAYS_INLINE P nonfinite(const V3<P>& a) noexcept {
    return (a.x - a.x) + (a.y - a.y) + (a.z - a.z);
  }

  template <int n>
  SINS_ALWAYS_INLINE Status update() noexcept {
    auto gravity = [this](const V3<N>& R) {
      if (!cfg_.mechanization.gravity_on) return V3<N>{N(NS(0)), N(NS(0)), N(NS(0))};
      return cfg_.mechanization.gravity.template acceleration_lanes<N>(R);
    };
    const V3<N> g0 = g_valid_ ? g_ : gravity(R_);
    Q4<N> q1{};
    V3<N> V1{}, R1{}, g1{};
    NS H = NS(0);
    increment_update_lanes<n>(dth_, dv_, dts_, q_, V_, R_, g0, gravity, q1, V1, R1, g1, H);
    const V3<N> qv{q1.x, q1.y, q1.z};
    // Non-finite results: into the poison sum (the scalar kernel reports which status).
    poison_ += to_lane<T>(nonfinite(qv) + (q1.w - q1.w) + nonfinite(V1) + nonfinite(R1) + nonfinite(g1));
    if (!std::isfinite(t_ + H)) return Status::non_finite_result;
    q_ = q1;
    V_ = V1;
    R_ = R1;
    t_ += H;
    g_ = g1;
    g_valid_ = true;
    return Status::ok;
  }

  // Lane l's errors at output j by the scalar kernel's code (once per output_stride samples).
#if defined(__GNUC__) || defined(__clang__)
  __attribute__((noinline))
#endif
  void record(std::size_t j, double* const* errors) const noexcept {
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      NavState<double> x;
      x.t = double(t_);
      x.q_B_S = Quat<double>(double(q_.w[l]), double(q_.x[l]), double(q_.y[l]), double(q_.z[l]));
      x.V_B = Vec3<double>(double(V_.x[l]), double(V_.y[l]), double(V_.z[l]));
      x.R_B = Vec3<double>(double(R_.x[l]), double(R_.y[l]), double(R_.z[l]));
      RealizationKernel<S>::record_errors(truth_, j * cfg_.output_stride, x, errors[l] + j * error_components);
    }
  }

  const TruthTrajectory<double>& truth_;
  const MonteCarloConfig<S>& cfg_;
  std::array<RealizationKernel<S>, std::size_t(W)> kernels_;
  LaneSensors<S, W> gyro_, accel_;
  bool gyro_on_{false}, accel_on_{false}, g_valid_{false};
  Q4<N> q_{};
  V3<N> V_{}, R_{}, g_{};
  NS t_{0}, pending_time_{0};
  int pending_{0};
  T poison_{S(0)};  // Σ (x − x) over the samples and states so far: 0 while all are finite
  V3<T> dth_[4]{}, dv_[4]{};
  NS dts_[4]{};
};

// The flight loop compiled for each lane target, everything inlined into it (flatten).
template <class S>
SINS_TARGET_AVX2 Status lane_flight_avx2(LaneKernel<S, 4>& k, double* const* errors) noexcept {
  return k.flight(errors);
}

template <class S>
SINS_TARGET_AVX512 Status lane_flight_avx512(LaneKernel<S, 8>& k, double* const* errors) noexcept {
  return k.flight(errors);
}

}  // namespace sins

#pragma GCC diagnostic pop

#endif  // SINS_HAVE_LANES
