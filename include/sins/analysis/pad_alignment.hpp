// sins/analysis/pad_alignment.hpp — the pre-launch (pad) alignment of a Monte Carlo realization and
// its linearisation for the covariance analysis (docs/alignment.md).
//
// Before lift-off the vehicle is at rest on the pad (a stationary truth segment ending at the
// flight's first sample, truth/stationary.hpp). The realization's own sensor models corrupt the
// last n = T_align/T0 samples of it; the window means f̄_S, ω̄_S are fed to flight/alignment.hpp
// static_alignment (levelling from f̄_S; azimuth gyrocompassed from ω̄_S, or from an optical
// reference: the true azimuth plus the init.azimuth error), and the flight starts from that
// attitude. static_alignment works in roll/pitch/yaw of a level frame; the vehicle stands nose up
// (pitch 90° in that frame: gimbal lock), so the alignment is computed for a mounting frame P, a
// fixed rotation of S whose x axis is the body axis nearest the horizontal, projected onto it, and
// whose z axis is down: P is level at rest and its yaw (the azimuth of x_P) is well defined. The
// level frame N (x north, y east, z down along the measured plumb line) is tied to B by the true
// pad measurements: q_B_N = q_B_S ∘ q_N_S(true)*, so an error-free alignment returns q_B_S exactly.
//
// Linearisation (docs/alignment.md §2): φ_B(0) = log(q_true ∘ q̂*) = J_f·δf̄_S + J_ω·δω̄_S + j_az·δψ,
// to first order in the mean errors, with J by central differences of align() itself (steps
// 1e-4·|f|, 1e-5·|ω| and 1e-5 rad: truncation ≲ 1e-8 relative, round-off ≲ 1e-11). Closed forms it
// is tested against: φ_h = û × (C·δf̄)/|f| (levelling, û = up), and with the gyrocompass
// φ_u = tan L·φ_n − ê·C·δω̄/(Ω cos L) (ê = east, L the plumb line's latitude).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "sins/flight/alignment.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"
#include "sins/truth/truth_trajectory.hpp"

namespace sins {

/// Where the pad alignment takes the azimuth from.
enum class AzimuthSource : std::uint8_t {
  optical = 0,     ///< external optical reference: true azimuth + init.azimuth error (σ_az)
  gyrocompass = 1, ///< from the horizontal component of the mean gyro output
};

/// Pad alignment of the Monte Carlo (off by default: every realization starts from the true attitude).
struct AlignmentConfig {
  bool enabled{false};
  double time{0};                                ///< T_align [s]: a whole number of the truth's T0
  AzimuthSource azimuth{AzimuthSource::optical};
  double azimuth_sigma{0};                       ///< σ_az [rad] of the optical reference (term init.azimuth)
  const TruthTrajectory<double>* pad{nullptr};   ///< stationary segment ending at the flight's first sample

  /// Samples in the window, round(T_align/T0) (valid only after validate()).
  std::size_t samples(double dt) const noexcept { return std::size_t(std::floor(time / dt + 0.5)); }
};

/// The alignment map of one pad (header comment): true pad measurements → aligned attitudes.
class PadAligner {
 public:
  /// From the true pad output at rest f_S [m/s²], ω_S [rad/s] and the true lift-off attitude.
  /// bad_parameter (aligner unchanged) for non-finite input, |f_S| < 1 m/s² or |ω_S| = 0, or
  /// gyrocompassing above 89° latitude (static_alignment's limits).
  Status configure(const Vec3<double>& f_S, const Vec3<double>& omega_S, const Quat<double>& q_B_S,
                   AzimuthSource source) noexcept {
    if (!(f_S.allFinite() && omega_S.allFinite() && is_unit_quaternion(q_B_S))) return Status::bad_parameter;
    if (!(f_S.norm() >= 1.0 && omega_S.norm() > 0.0)) return Status::bad_parameter;
    const Vec3<double> u = f_S.normalized();  // up (the reaction to gravity points up)
    const double sin_lat = u.dot(omega_S.normalized());
    Geodetic<double> geo;
    geo.lat = std::asin(sin_lat > 1.0 ? 1.0 : (sin_lat < -1.0 ? -1.0 : sin_lat));
    // Mounting P: x = the body axis nearest the horizontal, projected onto it; z = down.
    int best = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(u[i]) < std::abs(u[best])) best = i;
    const Vec3<double> x = (Vec3<double>::Unit(best) - u[best] * u).normalized();
    const Vec3<double> d = -u;
    Mat3<double> C_S_P;
    C_S_P.col(0) = x;
    C_S_P.col(1) = d.cross(x);
    C_S_P.col(2) = d;
    const Quat<double> q_P_S = Quat<double>(C_S_P).conjugate().normalized();
    StaticAlignment<double> a;
    if (!is_ok(static_alignment(q_P_S * f_S, q_P_S * omega_S, geo,
                                static_cast<const double*>(nullptr), &a)))
      return Status::bad_parameter;
    if (source == AzimuthSource::gyrocompass && !(std::abs(geo.lat) <= deg2rad(89.0))) return Status::bad_parameter;
    source_ = source;
    geo_ = geo;
    q_P_S_ = q_P_S;
    yaw_true_ = a.rpy.yaw;
    f_S_ = f_S;
    omega_S_ = omega_S;
    q_B_S_ = q_B_S;
    q_B_N_ = (q_B_S * (quat_from_rpy(a.rpy) * q_P_S).conjugate()).normalized();
    configured_ = true;
    return Status::ok;
  }

  /// Aligned attitude from the window means; yaw_error [rad] is the optical reference's error
  /// (ignored when gyrocompassing). bad_parameter if unconfigured, static_alignment's status
  /// otherwise; *q_B_S_hat untouched on failure.
  Status align(const Vec3<double>& f_mean_S, const Vec3<double>& omega_mean_S, double yaw_error,
               Quat<double>* q_B_S_hat) const noexcept {
    if (!configured_ || q_B_S_hat == nullptr) return Status::bad_parameter;
    const double yaw = yaw_true_ + yaw_error;
    StaticAlignment<double> a;
    const Status s = static_alignment(q_P_S_ * f_mean_S, q_P_S_ * omega_mean_S, geo_,
                                      source_ == AzimuthSource::optical ? &yaw : nullptr, &a);
    if (!is_ok(s)) return s;
    *q_B_S_hat = (q_B_N_ * quat_from_rpy(a.rpy) * q_P_S_).normalized();
    return Status::ok;
  }

  /// φ_B(0) = J_f·δf̄_S + J_omega·δω̄_S + j_az·δψ (header comment), by central differences of align().
  Status linearize(Mat3<double>* J_f, Mat3<double>* J_omega, Vec3<double>* j_az) const noexcept {
    if (!configured_ || !J_f || !J_omega || !j_az) return Status::bad_parameter;
    const double hf = 1e-4 * f_S_.norm(), hw = 1e-5 * omega_S_.norm(), ha = 1e-5;
    Mat3<double> Jf, Jw;
    Vec3<double> ja;
    for (int i = 0; i < 3; ++i) {
      const Vec3<double> ef = hf * Vec3<double>::Unit(i), ew = hw * Vec3<double>::Unit(i);
      Vec3<double> p, m;
      if (!is_ok(phi(f_S_ + ef, omega_S_, 0.0, &p)) || !is_ok(phi(f_S_ - ef, omega_S_, 0.0, &m)))
        return Status::bad_parameter;
      Jf.col(i) = (p - m) / (2.0 * hf);
      if (!is_ok(phi(f_S_, omega_S_ + ew, 0.0, &p)) || !is_ok(phi(f_S_, omega_S_ - ew, 0.0, &m)))
        return Status::bad_parameter;
      Jw.col(i) = (p - m) / (2.0 * hw);
    }
    Vec3<double> p, m;
    if (!is_ok(phi(f_S_, omega_S_, ha, &p)) || !is_ok(phi(f_S_, omega_S_, -ha, &m))) return Status::bad_parameter;
    ja = (p - m) / (2.0 * ha);
    *J_f = Jf;
    *J_omega = Jw;
    *j_az = ja;
    return Status::ok;
  }

  bool configured() const noexcept { return configured_; }
  AzimuthSource source() const noexcept { return source_; }
  /// Latitude of the plumb line the alignment levels to [rad]: sin L = f̂_S·ω̂_S.
  double latitude() const noexcept { return geo_.lat; }
  const Quat<double>& q_P_S() const noexcept { return q_P_S_; }   ///< mounting of the level frame P
  const Quat<double>& q_B_N() const noexcept { return q_B_N_; }   ///< level frame N (NED at the pad) in B
  const Vec3<double>& f_S() const noexcept { return f_S_; }       ///< true pad specific force [m/s²]
  const Vec3<double>& omega_S() const noexcept { return omega_S_; }  ///< true pad rate [rad/s]

 private:
  Status phi(const Vec3<double>& f, const Vec3<double>& w, double yaw_error, Vec3<double>* out) const noexcept {
    Quat<double> q;
    const Status s = align(f, w, yaw_error, &q);
    if (is_ok(s)) *out = attitude_error_B(q_B_S_, q);
    return s;
  }

  bool configured_{false};
  AzimuthSource source_{AzimuthSource::optical};
  Geodetic<double> geo_{};
  Quat<double> q_P_S_{Quat<double>::Identity()}, q_B_N_{Quat<double>::Identity()}, q_B_S_{Quat<double>::Identity()};
  double yaw_true_{0};
  Vec3<double> f_S_{Vec3<double>::Zero()}, omega_S_{Vec3<double>::Zero()};
};

/// Configuration-time validation of an alignment for a flight truth (docs/alignment.md §4); on
/// success configures *aligner (if not null). `what` names the offending field.
inline Status validate_alignment(const AlignmentConfig& a, const TruthTrajectory<double>& flight,
                                 PadAligner* aligner, const char** what) noexcept {
  auto fail = [&](const char* name) {
    if (what) *what = name;
    return Status::bad_parameter;
  };
  if (!a.enabled) {
    if (what) *what = "";
    return Status::ok;
  }
  if (!(std::isfinite(a.azimuth_sigma) && a.azimuth_sigma >= 0.0)) return fail("alignment.azimuth_sigma (must be finite and >= 0)");
  if (a.azimuth != AzimuthSource::optical && a.azimuth != AzimuthSource::gyrocompass) return fail("alignment.azimuth");
  if (!(std::isfinite(a.time) && a.time > 0.0)) return fail("alignment.time (must be > 0)");
  const double dt = flight.dt;
  const double steps = a.time / dt, rounded = std::floor(steps + 0.5);
  if (!(rounded >= 1.0) || std::abs(steps - rounded) > 1e-9 * rounded)
    return fail("alignment.time (must be a whole number of the sample period T0)");
  if (a.pad == nullptr) return fail("alignment.pad (missing)");
  const TruthTrajectory<double>& pad = *a.pad;
  if (!pad.consistent()) return fail("alignment.pad (inconsistent arrays)");
  if (!(std::abs(pad.dt - dt) <= 1e-12 * dt)) return fail("alignment.pad (sample period differs from the flight's)");
  const std::size_t n = std::size_t(rounded), m = pad.size();
  if (m < n + 1) return fail("alignment.pad (shorter than alignment.time)");
  const std::size_t last = m - 1;
  const Vec3<double> w = pad.omega_S[last], f = pad.f_S[last];
  if (!(w.allFinite() && f.allFinite())) return fail("alignment.pad (non-finite)");
  // At rest on the uniformly rotating Earth ω_S and f_S are constant in the body axes
  // (truth/stationary.hpp); tolerances far above round-off (1e-15 relative) and far below any
  // motion (1e-9 rad/s is 1e-5 of the Earth rate, 1e-7 m/s² is 1e-8 g).
  for (std::size_t k = last - n; k <= last; ++k) {
    if (!((pad.omega_S[k] - w).norm() <= 1e-9 && (pad.f_S[k] - f).norm() <= 1e-7))
      return fail("alignment.pad (not stationary: omega_S or f_S varies over the window)");
    if (k < last && !((pad.dtheta_S[k] - w * dt).norm() <= 1e-9 * dt && (pad.dv_S[k] - f * dt).norm() <= 1e-7 * dt))
      return fail("alignment.pad (not stationary: increments differ from the rates)");
  }
  if (!(attitude_error_B(flight.q_B_S[0], pad.q_B_S[last]).norm() <= 1e-9 &&
        (flight.R_B[0] - pad.R_B[last]).norm() <= 1e-6 && (flight.V_B[0] - pad.V_B[last]).norm() <= 1e-6))
    return fail("alignment.pad (must end at the flight's first sample)");
  PadAligner al;
  if (!is_ok(al.configure(f, w, flight.q_B_S[0], a.azimuth)))
    return fail(f.norm() < 1.0 ? "alignment.pad (not at rest under gravity: |f_S| < 1 m/s^2)"
                               : "alignment.azimuth (gyrocompassing needs |latitude| <= 89 deg)");
  if (aligner) *aligner = al;
  if (what) *what = "";
  return Status::ok;
}

/// The linear model of a pad alignment that the covariance analysis propagates (covariance.hpp,
/// docs/alignment.md §2): φ_B(0) = J_f·δf̄_S + J_omega·δω̄_S + j_az·δψ over a window of n samples,
/// and the true pad output f_S, ω_S that the scale-factor and misalignment terms act on.
template <class Scalar>
struct AlignmentModel {
  bool enabled{false};
  bool optical{true};           ///< optical azimuth (init.azimuth applies) or gyrocompass
  std::size_t samples{0};       ///< n = T_align/T0
  Mat3<Scalar> J_f{Mat3<Scalar>::Zero()};      ///< ∂φ_B/∂f̄_S [rad/(m/s²)]
  Mat3<Scalar> J_omega{Mat3<Scalar>::Zero()};  ///< ∂φ_B/∂ω̄_S [rad/(rad/s)]
  Vec3<Scalar> j_az{Vec3<Scalar>::Zero()};     ///< ∂φ_B/∂ψ (optical reference error)
  Scalar azimuth_sigma{0};                     ///< σ_az [rad]
  Vec3<Scalar> f_S{Vec3<Scalar>::Zero()};      ///< true pad specific force [m/s²]
  Vec3<Scalar> omega_S{Vec3<Scalar>::Zero()};  ///< true pad rate [rad/s]

  template <class Other>
  AlignmentModel<Other> cast() const noexcept {
    AlignmentModel<Other> o;
    o.enabled = enabled;
    o.optical = optical;
    o.samples = samples;
    o.J_f = J_f.template cast<Other>();
    o.J_omega = J_omega.template cast<Other>();
    o.j_az = j_az.template cast<Other>();
    o.azimuth_sigma = Other(azimuth_sigma);
    o.f_S = f_S.template cast<Other>();
    o.omega_S = omega_S.template cast<Other>();
    return o;
  }
};

/// Validates the alignment (validate_alignment) and linearises it; *out untouched on failure.
inline Status alignment_model(const AlignmentConfig& a, const TruthTrajectory<double>& flight, AlignmentModel<double>* out,
                              const char** what = nullptr) noexcept {
  if (out == nullptr) {
    if (what) *what = "out";
    return Status::bad_parameter;
  }
  PadAligner al;
  if (Status s = validate_alignment(a, flight, &al, what); !is_ok(s)) return s;
  AlignmentModel<double> m;
  if (a.enabled) {
    m.enabled = true;
    m.optical = a.azimuth == AzimuthSource::optical;
    m.samples = a.samples(flight.dt);
    m.azimuth_sigma = a.azimuth_sigma;
    m.f_S = al.f_S();
    m.omega_S = al.omega_S();
    if (!is_ok(al.linearize(&m.J_f, &m.J_omega, &m.j_az))) {
      if (what) *what = "alignment (linearisation failed)";
      return Status::bad_parameter;
    }
  }
  *out = m;
  return Status::ok;
}

}  // namespace sins
