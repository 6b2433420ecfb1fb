// sins/imu/sensor_model.hpp — the stochastic error model of one sensor triad, one realization.
//
// Measurement, seed paper eq. (1), (2), (8) for the gyro and (5), (6) for the accelerometer,
// ω̃ = ω + 10⁻²K·ω + M×·ω + ε, and for a gyro the g-sensitivity G·f (f the true specific force in
// the sensor frame; IEEE Std 952's acceleration-sensitive drift, first order), discretised per IMU
// sample k of period T0 covering (t_k, t_k + T0] as follows (docs/sensor_model.md; shared with the
// Monte Carlo engine and the covariance analysis):
//   per run      b_S ~ σ_S·N(0,1) per axis (eq. 3, 9); k = k_fixed + σ_k·N(0,1) per axis;
//                M = M_fixed + σ_M·N(0,1) on each off-diagonal; G = G_fixed + σ_G·N(0,1) on each
//                of its 9 elements (row-major); b_GM[−1] ~ σ_b·N(0,1) (stationary);
//   per sample   ε_RW[k] = ε_RW[k−1] + K·√T0·w           (eq. 4, 10 with K = σ*·√T0; ε_RW[−1] = 0)
//                b_GM[k] = φ·b_GM[k−1] + σ_b·√(1−φ²)·w,  φ = exp(−T0/T_c)   (exact discretisation)
//                — both advanced first and then used ("update, then use");
//   rate         x̃_k = (I + diag(k) + M)·x_k + G·f_k + b_S + ε_RW[k] + b_GM[k] + (N/√T0)·w_k
//   increment    Δx̃_k = (I + diag(k) + M)·Δx_k + G·Δv_k + T0·(b_S + ε_RW[k] + b_GM[k]) + N·√T0·w_k
//                (f_k, Δv_k the true specific force / its increment over the same sample: the
//                two-argument corrupt_*; the one-argument form has no G term and is for the
//                accelerometer, whose G must be zero, ImuErrorParams::validate)
//   then         saturation |x̃_i| ≤ range (increments: range·T0), then quantisation of the
//                increment with step q and the residual carried to the next sample (rate form:
//                the quantised increment / T0).
// Each w is the next normal of the stream keyed (seed, realization, sensor, term) (random.hpp):
// the white-noise and random-walk draws of sample k are normals 3k … 3k+2 of their own streams,
// so switching one term on or off never changes the numbers of another.
// Per-sample calls are noexcept and allocation-free; NaN/Inf in the input propagates to the
// output (the quantiser's residual is left untouched by a non-finite value).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "sins/flight/lanes.hpp"
#include "sins/imu/random.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// Per-sample constants of one sensor triad's error model (the same in every realization of a
/// study): derived once by SensorErrorModel::configure.
template <class S>
struct SensorSampleConstants {
  S dt{S(0.005)};
  V3<S> white_rate{S(0), S(0), S(0)}, white_inc{S(0), S(0), S(0)}, rw_step{S(0), S(0), S(0)};
  V3<S> gm_drive{S(0), S(0), S(0)}, quantization{S(0), S(0), S(0)};
  S phi{S(0)}, range{S(0)}, range_inc{S(0)};
  bool has_white{false}, has_rw{false}, has_gm{false}, has_offset{false}, has_range{false}, has_quant{false};
};

/// The per-sample state of one realization (one per lane for a Pack T): sensor matrix
/// A = I + diag(k) + M and g-sensitivity G (row-major), b_S, ε_RW, b_GM, the quantiser residual,
/// and whether A ≠ I and G ≠ 0.
template <class T>
struct SensorSampleState {
  T A[9];
  T G[9];
  V3<T> bias, rw, gm, residual;
  lane_mask_t<T> has_matrix;
  lane_mask_t<T> has_g;
};

/// One sample of the measurement model (header comment), increment form (Δx̃ from Δx) or rate
/// form (x̃ from x), over a value type T (scalar or Pack, flight/lanes.hpp). The one
/// implementation: SensorErrorModel::corrupt_increment/corrupt_rate and the Monte Carlo lane
/// kernel call it. `draw(term)` returns the next three normals of that term's stream; `f` is the
/// true specific force (rate form) or its increment Δv (increment form) of the same sample for the
/// g-sensitivity G·f, or null (no G term).
template <bool increment, class T, class S, class Draw>
SINS_ALWAYS_INLINE V3<T> corrupt_sample_lanes(const SensorSampleConstants<S>& c, SensorSampleState<T>& st,
                                              const V3<T>& x, const V3<T>* f, Draw&& draw) noexcept {
  V3<T> y = x;
  if (any(st.has_matrix)) {
    const T* A = st.A;
    const V3<T> Ax{A[0] * x.x + A[1] * x.y + A[2] * x.z, A[3] * x.x + A[4] * x.y + A[5] * x.z,
                   A[6] * x.x + A[7] * x.y + A[8] * x.z};
    y = select(st.has_matrix, Ax, x);
  }
  if (f != nullptr && any(st.has_g)) {  // + G·f (increment form: G·Δv)
    const T* G = st.G;
    const V3<T> Gf{G[0] * f->x + G[1] * f->y + G[2] * f->z, G[3] * f->x + G[4] * f->y + G[5] * f->z,
                   G[6] * f->x + G[7] * f->y + G[8] * f->z};
    y = select(st.has_g, y + Gf, y);
  }
  if (c.has_offset) {  // b_S + ε_RW[k] + b_GM[k], advancing the walk and the Gauss–Markov state first
    V3<T> e = st.bias;
    if (c.has_rw) {
      st.rw += cwise(V3<T>{T(c.rw_step.x), T(c.rw_step.y), T(c.rw_step.z)}, draw(ErrorTerm::random_walk));
      e += st.rw;
    }
    if (c.has_gm) {
      const V3<T> w = draw(ErrorTerm::gauss_markov);
      st.gm = T(c.phi) * st.gm + cwise(V3<T>{T(c.gm_drive.x), T(c.gm_drive.y), T(c.gm_drive.z)}, w);
      e += st.gm;
    }
    if (increment) y += T(c.dt) * e;
    else y += e;
  }
  if (c.has_white) {
    const V3<S>& k = increment ? c.white_inc : c.white_rate;
    y += cwise(V3<T>{T(k.x), T(k.y), T(k.z)}, draw(ErrorTerm::white_noise));
  }
  if (c.has_range) {
    const T lim(increment ? c.range_inc : c.range), nlim(-(increment ? c.range_inc : c.range));
    auto sat = [&](const T& v) { return select(v > lim, lim, select(v < nlim, nlim, v)); };
    y = V3<T>{sat(y.x), sat(y.y), sat(y.z)};
  }
  if (c.has_quant) {
    // Quantisation of an increment with the residual carried: t = Δ + r, Δq = q·⌊t/q + ½⌋, r = t − Δq.
    // (Rate form: the quantised increment y·T0, divided by T0.)
    V3<T> inc = increment ? y : T(c.dt) * y;
    T* o[3] = {&inc.x, &inc.y, &inc.z};
    T* r[3] = {&st.residual.x, &st.residual.y, &st.residual.z};
    const S qs[3] = {c.quantization.x, c.quantization.y, c.quantization.z};
    for (int i = 0; i < 3; ++i) {
      if (!(qs[i] > S(0))) continue;
      const T q(qs[i]);
      const T t = *o[i] + *r[i];
      const T v = q * lane_floor(t / q + T(S(0.5)));
      *r[i] = select(lane_isfinite(v), t - v, *r[i]);
      *o[i] = v;
    }
    y = increment ? inc : V3<T>{inc.x / T(c.dt), inc.y / T(c.dt), inc.z / T(c.dt)};
  }
  return y;
}

template <class S>
class SensorErrorModel {
 public:
  using Scalar = S;

  /// An unconfigured model: every term off (is_zero()), T0 = 0.005 s.
  SensorErrorModel() noexcept { apply(SensorErrorParams<S>{}, S(0.005)); }

  /// Full validation, then (on success only) adopts the parameters and restarts the current
  /// run (seed, realization and sensor of the last start_run, initially 0, 0, gyro).
  /// Returns bad_parameter naming the field in `what` on σ < 0, NaN/Inf, T_c ≤ 0, a non-zero
  /// diagonal in the fixed misalignment, or dt ≤ 0 / non-finite ("dt"); the model is unchanged.
  Status configure(const SensorErrorParams<S>& p, S dt, const char** what = nullptr) noexcept {
    const char* name = "";
    Status s = p.validate(&name);
    if (s == Status::ok && !p.misalignment.diagonal().isZero(S(0))) {
      name = "misalignment";
      s = Status::bad_parameter;
    }
    if (s == Status::ok && !(std::isfinite(dt) && dt > S(0))) {
      name = "dt";
      s = Status::bad_parameter;
    }
    if (what) *what = name;
    if (s != Status::ok) return s;
    apply(p, dt);
    start_run(seed_, realization_, sensor_);
    return Status::ok;
  }

  /// Starts realization `realization` of the study `seed` for sensor `id`: draws the turn-on
  /// bias, the per-run scale factors, misalignments and g-sensitivity and the Gauss–Markov start, and resets
  /// the random walk and the quantiser residual.
  void start_run(std::uint64_t seed, std::uint64_t realization, SensorId id) noexcept {
    seed_ = seed;
    realization_ = realization;
    sensor_ = id;
    white_ = NormalStream(key(ErrorTerm::white_noise));
    walk_ = NormalStream(key(ErrorTerm::random_walk));
    markov_ = NormalStream(key(ErrorTerm::gauss_markov));
    samples_ = 0;
    rw_.setZero();
    residual_.setZero();
    bias_.setZero();
    if (has_bias_) {
      NormalStream b(key(ErrorTerm::bias));
      for (int i = 0; i < 3; ++i) bias_[i] = p_.bias_sigma[i] * b.next<S>();
    }
    gm_.setZero();
    if (has_gm_) {
      for (int i = 0; i < 3; ++i) gm_[i] = p_.bias_instability_sigma[i] * markov_.next<S>();
    }
    scale_ = p_.scale_factor;
    if (has_sf_sigma_) {
      NormalStream k(key(ErrorTerm::scale_factor));
      for (int i = 0; i < 3; ++i) scale_[i] += p_.scale_factor_sigma[i] * k.next<S>();
    }
    mis_ = p_.misalignment;
    if (has_mis_sigma_) {
      NormalStream m(key(ErrorTerm::misalignment));
      // Off-diagonals in the library's one order (misalignment_row / misalignment_col).
      for (int c = 0; c < 6; ++c) mis_(misalignment_row(c), misalignment_col(c)) += p_.misalignment_sigma * m.next<S>();
    }
    A_ = Mat3<S>::Identity() + mis_;
    A_.diagonal() += scale_;
    has_matrix_ = !(scale_.isZero(S(0)) && mis_.isZero(S(0)));
    G_ = p_.g_sensitivity;
    if (has_g_sigma_) {
      NormalStream g(key(ErrorTerm::g_sensitivity));
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) G_(r, c) += p_.g_sensitivity_sigma * g.next<S>();
    }
    has_g_ = !G_.isZero(S(0));
  }

  /// One sample, increment form: Δx_true [unit·s] over (t_k, t_k + T0] → measured Δx̃ (no G term).
  SINS_ALWAYS_INLINE Vec3<S> corrupt_increment(const Vec3<S>& dx_true) noexcept {
    return corrupt<true>(dx_true, nullptr);
  }
  /// The same with the g-sensitivity G·Δv of the sample's true specific-force increment Δv [m/s].
  SINS_ALWAYS_INLINE Vec3<S> corrupt_increment(const Vec3<S>& dx_true, const Vec3<S>& dv_true) noexcept {
    return corrupt<true>(dx_true, &dv_true);
  }

  /// One sample, rate form: x_true [unit] at sample k → measured x̃ (no G term).
  SINS_ALWAYS_INLINE Vec3<S> corrupt_rate(const Vec3<S>& x_true) noexcept { return corrupt<false>(x_true, nullptr); }
  /// The same with the g-sensitivity G·f of the sample's true specific force f [m/s²].
  SINS_ALWAYS_INLINE Vec3<S> corrupt_rate(const Vec3<S>& x_true, const Vec3<S>& f_true) noexcept {
    return corrupt<false>(x_true, &f_true);
  }

  /// n samples of either form, in[j] → out[j] (in and out may alias).
  void corrupt_increments(const Vec3<S>* in, Vec3<S>* out, std::size_t n) noexcept {
    for (std::size_t j = 0; j < n; ++j) out[j] = corrupt_increment(in[j]);
  }
  void corrupt_rates(const Vec3<S>* in, Vec3<S>* out, std::size_t n) noexcept {
    for (std::size_t j = 0; j < n; ++j) out[j] = corrupt_rate(in[j]);
  }
  /// n samples with the specific force (increments Δv / rates f) for the G term, f[j] with in[j].
  void corrupt_increments(const Vec3<S>* in, const Vec3<S>* dv, Vec3<S>* out, std::size_t n) noexcept {
    for (std::size_t j = 0; j < n; ++j) out[j] = corrupt_increment(in[j], dv[j]);
  }
  void corrupt_rates(const Vec3<S>* in, const Vec3<S>* f, Vec3<S>* out, std::size_t n) noexcept {
    for (std::size_t j = 0; j < n; ++j) out[j] = corrupt_rate(in[j], f[j]);
  }

  /// True when no term is on: the output equals the input and the engine may skip the model.
  bool is_zero() const noexcept {
    return !(has_matrix_ || has_g_ || has_bias_ || has_white_ || has_rw_ || has_gm_ || has_range_ || has_quant_ ||
             has_sf_sigma_ || has_mis_sigma_ || has_g_sigma_);
  }

  // ---- inspection ----
  const SensorErrorParams<S>& params() const noexcept { return p_; }
  S dt() const noexcept { return dt_; }
  std::uint64_t seed() const noexcept { return seed_; }
  std::uint64_t realization() const noexcept { return realization_; }
  SensorId sensor() const noexcept { return sensor_; }
  std::uint64_t samples() const noexcept { return samples_; }  ///< samples since start_run
  const Vec3<S>& turn_on_bias() const noexcept { return bias_; }           ///< b_S of this run
  const Vec3<S>& scale_factor() const noexcept { return scale_; }          ///< k of this run
  const Mat3<S>& misalignment() const noexcept { return mis_; }            ///< M of this run
  const Mat3<S>& sensor_matrix() const noexcept { return A_; }             ///< I + diag(k) + M
  const Mat3<S>& g_sensitivity() const noexcept { return G_; }             ///< G of this run
  const Vec3<S>& random_walk_state() const noexcept { return rw_; }        ///< ε_RW after the last sample
  const Vec3<S>& gauss_markov_state() const noexcept { return gm_; }       ///< b_GM after the last sample
  const Vec3<S>& quantization_residual() const noexcept { return residual_; }
  S gauss_markov_phi() const noexcept { return phi_; }                     ///< φ = exp(−T0/T_c)

 private:
  StreamKey key(ErrorTerm t) const noexcept { return StreamKey{seed_, realization_, sensor_, t}; }

  template <class, int> friend class LaneSensors;  // the Monte Carlo lane kernel reads the run's state

  template <bool increment>
  SINS_ALWAYS_INLINE Vec3<S> corrupt(const Vec3<S>& x, const Vec3<S>* f) noexcept {
    SensorSampleState<S> st{{A_(0, 0), A_(0, 1), A_(0, 2), A_(1, 0), A_(1, 1), A_(1, 2), A_(2, 0), A_(2, 1), A_(2, 2)},
                            {G_(0, 0), G_(0, 1), G_(0, 2), G_(1, 0), G_(1, 1), G_(1, 2), G_(2, 0), G_(2, 1), G_(2, 2)},
                            V3<S>{bias_.x(), bias_.y(), bias_.z()},
                            V3<S>{rw_.x(), rw_.y(), rw_.z()},
                            V3<S>{gm_.x(), gm_.y(), gm_.z()},
                            V3<S>{residual_.x(), residual_.y(), residual_.z()},
                            has_matrix_,
                            has_g_};
    auto draw = [this](ErrorTerm t) {
      NormalStream& s = t == ErrorTerm::white_noise ? white_ : (t == ErrorTerm::random_walk ? walk_ : markov_);
      V3<S> w{};
      s.next3<S>(w.x, w.y, w.z);
      return w;
    };
    const V3<S> fv = f ? V3<S>{f->x(), f->y(), f->z()} : V3<S>{S(0), S(0), S(0)};
    const V3<S> y = corrupt_sample_lanes<increment>(k_, st, V3<S>{x.x(), x.y(), x.z()}, f ? &fv : nullptr, draw);
    if (k_.has_rw) rw_ = Vec3<S>(st.rw.x, st.rw.y, st.rw.z);
    if (k_.has_gm) gm_ = Vec3<S>(st.gm.x, st.gm.y, st.gm.z);
    if (k_.has_quant) residual_ = Vec3<S>(st.residual.x, st.residual.y, st.residual.z);
    ++samples_;
    return Vec3<S>(y.x, y.y, y.z);
  }

  void apply(const SensorErrorParams<S>& p, S dt) noexcept {
    p_ = p;
    dt_ = dt;
    const S sq = std::sqrt(dt);
    white_rate_ = p.white_noise_density / sq;  // σ_WN = N/√T0
    white_inc_ = p.white_noise_density * sq;   // N·√T0
    rw_step_ = p.rate_random_walk * sq;        // K·√T0 (= T0·σ*, eq. 10)
    // φ = e^(−T0/T_c) and √(1 − φ²) = √(−expm1(−2T0/T_c)), evaluated in double with the portable
    // functions of random.hpp so that they do not depend on the standard library.
    const double x = static_cast<double>(dt) / static_cast<double>(p.bias_instability_time);
    phi_ = static_cast<S>(detail::exp_portable(-x));
    const S drive = static_cast<S>(std::sqrt(-detail::expm1_portable(-2.0 * x)));
    gm_drive_ = p.bias_instability_sigma * drive;
    range_inc_ = p.range * dt;
    has_bias_ = !p.bias_sigma.isZero(S(0));
    has_white_ = !p.white_noise_density.isZero(S(0));
    has_rw_ = !p.rate_random_walk.isZero(S(0));
    has_gm_ = !p.bias_instability_sigma.isZero(S(0));
    has_offset_ = has_bias_ || has_rw_ || has_gm_;
    has_quant_ = !p.quantization.isZero(S(0));
    has_range_ = p.range > S(0);
    has_sf_sigma_ = !p.scale_factor_sigma.isZero(S(0));
    has_mis_sigma_ = p.misalignment_sigma > S(0);
    has_g_sigma_ = p.g_sensitivity_sigma > S(0);
    auto v3 = [](const Vec3<S>& v) { return V3<S>{v.x(), v.y(), v.z()}; };
    k_ = SensorSampleConstants<S>{dt_, v3(white_rate_), v3(white_inc_), v3(rw_step_), v3(gm_drive_),
                                  v3(p.quantization), phi_, p.range, range_inc_, has_white_, has_rw_, has_gm_,
                                  has_offset_, has_range_, has_quant_};
  }

  SensorErrorParams<S> p_{};
  S dt_{S(0.005)};
  Vec3<S> white_rate_{Vec3<S>::Zero()}, white_inc_{Vec3<S>::Zero()}, rw_step_{Vec3<S>::Zero()};
  Vec3<S> gm_drive_{Vec3<S>::Zero()};
  S phi_{S(0)}, range_inc_{S(0)};
  bool has_bias_{false}, has_white_{false}, has_rw_{false}, has_gm_{false}, has_offset_{false};
  bool has_quant_{false}, has_range_{false}, has_sf_sigma_{false}, has_mis_sigma_{false}, has_g_sigma_{false};
  bool has_matrix_{false}, has_g_{false};
  SensorSampleConstants<S> k_{};

  std::uint64_t seed_{0}, realization_{0};
  SensorId sensor_{SensorId::gyro};
  std::uint64_t samples_{0};
  Vec3<S> bias_{Vec3<S>::Zero()}, scale_{Vec3<S>::Zero()}, rw_{Vec3<S>::Zero()}, gm_{Vec3<S>::Zero()};
  Vec3<S> residual_{Vec3<S>::Zero()};
  Mat3<S> mis_{Mat3<S>::Zero()}, A_{Mat3<S>::Identity()}, G_{Mat3<S>::Zero()};
  NormalStream white_{StreamKey{0, 0, SensorId::gyro, ErrorTerm::white_noise}};
  NormalStream walk_{StreamKey{0, 0, SensorId::gyro, ErrorTerm::random_walk}};
  NormalStream markov_{StreamKey{0, 0, SensorId::gyro, ErrorTerm::gauss_markov}};
};

}  // namespace sins
