// sins/flight/ascent_guidance.hpp — closed-loop upper-stage guidance: predictor–corrector
// linear-tangent steering with a cutoff on the navigated orbital energy (docs/closed_loop.md §1).
//
// The guided stage flies the linear-tangent law in the base frame's pitch plane (x down-range,
// y up at the pad; the law of pitch_program.hpp, whose optimality over a flat Earth is Bryson & Ho,
// Applied Optimal Control, 1975, §2.7):
//   tan ϑ(t) = A − b·(t − t_ref),   thrust direction x̂_S = (cos ϑ, sin ϑ, 0)_B.          (G1)
// Every guidance cycle (period `cycle`) re-solves the steering from the NAVIGATED state (R̂_B, V̂_B)
// at time t: unknowns x = (A, b, t_go), residuals at the predicted cutoff t + t_go
//   F = ((r − r_p)/1 km, γ/0.05°, (v − v_p(r))/1 m/s),  v_p(r)² = 2μ·r_a/(r·(r + r_a))       (G2)
// (insertion at perigee r_p of the orbit with apogee r_a; v_p = √(μ/r) for a circular target),
// the scaling of the open-loop targeting (launch_vehicle.hpp). The predictor integrates the
// point mass R̈ = a(s)·x̂_S(s) + g_B(R) (the navigation's gravity model) over s ∈ [0, t_go] with
// `predictor_steps` RK4 steps, with the rocket-equation thrust acceleration of constant exhaust
// velocity v_e = I_sp·g0 and mass flow:
//   a(s) = a_0/(1 − s/τ),  τ = v_e/a_0,                                                    (G3)
// a_0 the thrust acceleration measured by the accelerometers now (the caller's estimate, e.g.
// from the last cycle's summed Δv), and the thrust along ϑ(s) + δϑ: δϑ the pitch offset of the
// thrust axis from the command that the attitude loop is measured to hold (e.g. a PD loop's
// steady error under a thrust-misalignment torque, docs/closed_loop.md §1: without it the
// predictor's point mass flies a direction the vehicle does not, and the cutoff γ is off by the
// offset times the last cycle's share of the burn). A cycle takes `iterations` Newton steps from the previous
// cycle's solution (forward-difference Jacobian, 4 predictions per step, a halving line search
// on |F|); a cycle that does not reduce |F| keeps the previous steering and is counted. Within
// `terminal_time` of the predicted cutoff the steering is frozen (the law is singular as
// t_go → 0).
// Cutoff is on the navigated two-body energy ε̂ = v̂²/2 − μ/r̂ reaching ε* = −μ/(r_p + r_a):
// ε̇ = V·f_B exactly for a central field (J2's work is neglected, ≤ 1e-3 of it), and
// ε̈ = f_B·(f_B + g_B) + V·ḟ_B with ḟ_B = f_B·|f_B|/v_e (the rocket equation's growth of the
// thrust acceleration along itself), so the crossing inside the next interval [t, t + Δ] is the
// root of the quadratic ε̂ + ε̇·s + ε̈·s²/2 = ε*:
//   t_c = t + 2Δε/(ε̇ + √(ε̇² + 2ε̈·Δε)),  Δε = ε* − ε̂                                      (G4)
// with f̂_B the navigated specific force (the last interval's Δv in B over its length). The
// neglected third-order term ε⃛·s³/6 at s = Δ = 40 ms is ≈ 0.01 m²/s² (0.3 mm in a); the linear
// root alone would leave ε̈Δ²/2 ≈ 5 m²/s² (≈ 1 m in a, measured: docs/closed_loop.md §1).
//
// The cycle's path is fixed-size Eigen, no heap, no exceptions; every call returns a Status and
// a refused call changes nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

#include "sins/flight/constants.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// The linear-tangent law (G1): tan ϑ(t) = tan_ref − rate·(t − t_ref), with its analytic rate and
/// acceleration (the attitude loop's command, as PitchProgram's linear_tangent segment).
template <class Scalar>
struct LinearTangentSteering {
  Scalar t_ref{0};    ///< reference time [s]
  Scalar tan_ref{0};  ///< tan ϑ at t_ref [-]
  Scalar rate{0};     ///< b [1/s]

  struct Command {
    Scalar pitch{0};         ///< ϑ_cmd [rad]
    Scalar rate{0};          ///< dϑ_cmd/dt [rad/s]
    Scalar acceleration{0};  ///< d²ϑ_cmd/dt² [rad/s²]
  };

  Scalar tangent(Scalar t) const noexcept { return tan_ref - rate * (t - t_ref); }

  /// ϑ = atan u, ϑ̇ = −b/(1 + u²), ϑ̈ = −2u·b²/(1 + u²)².
  Command at(Scalar t) const noexcept {
    const Scalar u = tangent(t);
    const Scalar w = Scalar(1) / (Scalar(1) + u * u);
    return Command{std::atan(u), -rate * w, Scalar(-2) * u * rate * rate * w * w};
  }

  /// The same law referred to t_new (same pitch history).
  LinearTangentSteering rebased(Scalar t_new) const noexcept { return {t_new, tangent(t_new), rate}; }
};

template <class Scalar>
struct AscentGuidanceConfig {
  GravityModel<Scalar> gravity{};   ///< the navigation's gravity model (the mechanization's)
  Scalar mu{Constants<Scalar>::mu()};
  Scalar perigee_radius{0};         ///< r_p [m] (insertion at perigee)
  Scalar apogee_radius{0};          ///< r_a ≥ r_p [m] (= r_p: circular)
  Scalar exhaust_velocity{0};       ///< v_e = I_sp·g0 of the guided stage [m/s]
  Scalar cycle{Scalar(1)};          ///< guidance period [s]
  Scalar terminal_time{Scalar(2)};  ///< steering frozen when t_go < this [s]
  int predictor_steps{40};          ///< RK4 steps of the predictor over t_go
  int iterations{2};                ///< Newton steps per cycle

  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    if (!is_ok(gravity.validate())) return fail("gravity");
    if (!pos(mu)) return fail("mu");
    if (!(pos(perigee_radius) && perigee_radius > Constants<Scalar>::earth_radius())) return fail("perigee_radius");
    if (!(std::isfinite(apogee_radius) && apogee_radius >= perigee_radius && apogee_radius < Scalar(1e9)))
      return fail("apogee_radius");
    if (!pos(exhaust_velocity)) return fail("exhaust_velocity");
    if (!(pos(cycle) && cycle <= Scalar(100))) return fail("cycle");
    if (!(pos(terminal_time) && terminal_time < Scalar(1000))) return fail("terminal_time");
    if (!(predictor_steps >= 4 && predictor_steps <= 10000)) return fail("predictor_steps");
    if (!(iterations >= 1 && iterations <= 20)) return fail("iterations");
    if (what) *what = "";
    return Status::ok;
  }

  /// ε* = −μ/(r_p + r_a) [m²/s²], the target's two-body energy.
  Scalar target_energy() const noexcept { return -mu / (perigee_radius + apogee_radius); }
};

/// Thrust acceleration now from the mean ā over the last cycle of length T (the mean of (G3) is
/// attained, to O(T²/τ²), at its midpoint): a_now = ā/(1 − (T/2)/τ̄), τ̄ = v_e/ā.
template <class Scalar>
inline Scalar thrust_acceleration_now(Scalar mean_acceleration, Scalar cycle, Scalar exhaust_velocity) noexcept {
  const Scalar tau = exhaust_velocity / mean_acceleration;
  return mean_acceleration / (Scalar(1) - Scalar(0.5) * cycle / tau);
}

template <class Scalar>
class AscentGuidance {
 public:
  using V3 = Vec3<Scalar>;
  using Steering = LinearTangentSteering<Scalar>;

  /// Cycle outcome counters (for the run's report).
  struct Counters {
    int cycles{0};     ///< cycles that re-solved the steering
    int stalled{0};    ///< cycles that could not reduce |F| (previous steering kept)
    int frozen{0};     ///< cycles inside terminal_time (steering held)
  };

  Status configure(const AscentGuidanceConfig<Scalar>& cfg, const char** what = nullptr) noexcept {
    const Status s = cfg.validate(what);
    if (!is_ok(s)) return s;
    cfg_ = cfg;
    configured_ = true;
    return Status::ok;
  }

  /// Starts from a steering and a predicted cutoff time (e.g. the open-loop solution's).
  Status start(const Steering& steering, Scalar t_cutoff) noexcept {
    if (!configured_) return Status::bad_parameter;
    if (!(std::isfinite(steering.t_ref) && std::isfinite(steering.tan_ref) && std::isfinite(steering.rate) &&
          std::isfinite(t_cutoff)))
      return Status::non_finite_input;
    steering_ = steering;
    t_cutoff_ = t_cutoff;
    counters_ = Counters{};
    residual_ = V3::Constant(std::numeric_limits<Scalar>::quiet_NaN());
    return Status::ok;
  }

  /// One guidance cycle at t from the navigated state and the thrust acceleration a_0 [m/s²]
  /// measured now. ok also when the cycle stalled or is frozen (counted); non_finite_input or
  /// bad_parameter (a_0 ≤ 0, or t_go ≥ τ: the predictor's mass would run out) change nothing.
  Status update(Scalar t, const V3& R_B, const V3& V_B, Scalar thrust_acceleration,
                Scalar pitch_offset = Scalar(0)) noexcept {
    if (!configured_) return Status::bad_parameter;
    if (!(std::isfinite(t) && R_B.allFinite() && V_B.allFinite() && std::isfinite(thrust_acceleration) &&
          std::isfinite(pitch_offset)))
      return Status::non_finite_input;
    if (!(std::abs(pitch_offset) < Scalar(0.2))) return Status::bad_parameter;
    if (!(thrust_acceleration > Scalar(0) && R_B.squaredNorm() > Scalar(0))) return Status::bad_parameter;
    const Scalar t_go = t_cutoff_ - t;
    if (t_go < cfg_.terminal_time) {
      ++counters_.frozen;
      return Status::ok;
    }
    const Scalar tau = cfg_.exhaust_velocity / thrust_acceleration;
    const Scalar previous_offset = offset_;
    offset_ = pitch_offset;  // (read by residual())
    Eigen::Matrix<Scalar, 3, 1> x(steering_.tangent(t), steering_.rate, t_go);
    V3 F = V3::Zero();
    if (!residual(R_B, V_B, thrust_acceleration, tau, x, &F)) {
      offset_ = previous_offset;
      return Status::bad_parameter;
    }
    bool improved = false;
    for (int it = 0; it < cfg_.iterations; ++it) {
      // Forward differences: steps ≈ √eps relative to the unknowns' scales (1, 1e-3 1/s, 100 s).
      const Scalar se = Scalar(16) * std::sqrt(Constants<Scalar>::epsilon());
      const V3 h(se, se * Scalar(1e-3), se * Scalar(100));
      Mat3<Scalar> J;
      bool ok = true;
      for (int j = 0; j < 3 && ok; ++j) {
        Eigen::Matrix<Scalar, 3, 1> xj = x;
        xj[j] += h[j];
        V3 Fj = V3::Zero();
        ok = residual(R_B, V_B, thrust_acceleration, tau, xj, &Fj);
        if (ok) J.col(j) = (Fj - F) / h[j];
      }
      if (!ok) break;
      const Scalar det = J.determinant();
      if (!(std::isfinite(det) && det != Scalar(0))) break;
      V3 dx = J.inverse() * F;
      // Bound a step (a far-off guess must not throw the predictor out of its domain).
      const Scalar lim = std::max({std::abs(dx[0]) / Scalar(1), std::abs(dx[1]) / Scalar(2e-3),
                                   std::abs(dx[2]) / Scalar(30), Scalar(1)});
      dx /= lim;
      bool accepted = false;
      Scalar lambda = Scalar(1);
      for (int ls = 0; ls < 5 && !accepted; ++ls, lambda *= Scalar(0.5)) {  // NOLINT(cert-flp30-c): int-counted
        const Eigen::Matrix<Scalar, 3, 1> xt = x - lambda * dx;
        V3 Ft = V3::Zero();
        if (xt[2] > Scalar(0) && residual(R_B, V_B, thrust_acceleration, tau, xt, &Ft) && Ft.norm() < F.norm()) {
          x = xt;
          F = Ft;
          accepted = true;
        }
      }
      if (!accepted) break;
      improved = true;
    }
    ++counters_.cycles;
    if (!improved) {
      ++counters_.stalled;
      return Status::ok;
    }
    steering_ = Steering{t, x[0], x[1]};
    t_cutoff_ = t + x[2];
    residual_ = F;
    return Status::ok;
  }

  /// Cutoff time (G4) inside (t, t + dt] given the navigated state at t and the navigated specific
  /// force f_B [m/s²]; false if ε* is not reached in the interval (or ε̇ ≤ 0).
  bool cutoff_in(Scalar t, Scalar dt, const V3& R_B, const V3& V_B, const V3& f_B, Scalar* t_c) const noexcept {
    const Scalar eps = Scalar(0.5) * V_B.squaredNorm() - cfg_.mu / R_B.norm();
    const Scalar eps_dot = V_B.dot(f_B);
    const Scalar target = cfg_.target_energy();
    if (eps >= target) {
      *t_c = t;
      return true;
    }
    if (!(eps_dot > Scalar(0))) return false;
    const Scalar eps_ddot =
        f_B.dot(f_B + cfg_.gravity.acceleration_B(R_B)) + eps_dot * f_B.norm() / cfg_.exhaust_velocity;
    const Scalar d = target - eps;
    const Scalar disc = eps_dot * eps_dot + Scalar(2) * eps_ddot * d;
    const Scalar s = Scalar(2) * d / (eps_dot + std::sqrt(std::max(disc, Scalar(0))));
    if (!(s <= dt)) return false;
    *t_c = t + s;
    return true;
  }

  const Steering& steering() const noexcept { return steering_; }
  Scalar predicted_cutoff() const noexcept { return t_cutoff_; }
  const Counters& counters() const noexcept { return counters_; }
  const V3& last_residual() const noexcept { return residual_; }
  const AscentGuidanceConfig<Scalar>& config() const noexcept { return cfg_; }

  /// Predicted (R, V) at t_go after the navigated (R_B, V_B) under (G1)–(G3) with the steering
  /// (tan at now, rate) — the predictor, public for its tests. false if the thrust model's mass
  /// runs out (t_go ≥ τ) or the state goes non-finite.
  bool predict(const V3& R_B, const V3& V_B, Scalar a0, Scalar tan_now, Scalar rate, Scalar t_go, V3* R_f,
               V3* V_f, Scalar pitch_offset = Scalar(0)) const noexcept {
    const Scalar tau = cfg_.exhaust_velocity / a0;
    if (!(t_go > Scalar(0) && t_go < tau)) return false;
    const int n = cfg_.predictor_steps;
    const Scalar h = t_go / Scalar(n);
    V3 R = R_B, V = V_B;
    const Scalar co = std::cos(pitch_offset), so = std::sin(pitch_offset);
    auto accel = [&](Scalar s, const V3& r) -> V3 {
      const Scalar u = tan_now - rate * s;
      const Scalar c = Scalar(1) / std::sqrt(Scalar(1) + u * u);  // (cos ϑ, sin ϑ) = (1, u)·c
      const Scalar a = a0 / (Scalar(1) - s / tau);
      // rotated by δϑ: (cos(ϑ + δϑ), sin(ϑ + δϑ))
      return V3(a * c * (co - u * so), a * c * (so + u * co), Scalar(0)) + cfg_.gravity.acceleration_B(r);
    };
    for (int k = 0; k < n; ++k) {
      const Scalar s = Scalar(k) * h, hh = Scalar(0.5) * h;
      const V3 k1v = accel(s, R), k1r = V;
      const V3 k2v = accel(s + hh, R + hh * k1r), k2r = V + hh * k1v;
      const V3 k3v = accel(s + hh, R + hh * k2r), k3r = V + hh * k2v;
      const V3 k4v = accel(s + h, R + h * k3r), k4r = V + h * k3v;
      R += (h / Scalar(6)) * (k1r + Scalar(2) * (k2r + k3r) + k4r);
      V += (h / Scalar(6)) * (k1v + Scalar(2) * (k2v + k3v) + k4v);
    }
    *R_f = R;
    *V_f = V;
    return R.allFinite() && V.allFinite();
  }

  /// The residuals (G2) of a state [m, m/s].
  V3 target_residual(const V3& R, const V3& V) const noexcept {
    const Scalar r = R.norm();
    const Scalar ra = cfg_.apogee_radius;
    const Scalar vp = ra == cfg_.perigee_radius ? std::sqrt(cfg_.mu / r)
                                                : std::sqrt(Scalar(2) * cfg_.mu * ra / (r * (r + ra)));
    const Scalar gamma = std::atan2(R.dot(V), R.cross(V).norm());
    return V3((r - cfg_.perigee_radius) / Scalar(1000), gamma / deg2rad(Scalar(0.05)), V.norm() - vp);
  }

 private:
  bool residual(const V3& R_B, const V3& V_B, Scalar a0, Scalar tau, const Eigen::Matrix<Scalar, 3, 1>& x,
                V3* F) const noexcept {
    if (!(x[2] > Scalar(0) && x[2] < tau)) return false;
    V3 R = V3::Zero(), V = V3::Zero();
    if (!predict(R_B, V_B, a0, x[0], x[1], x[2], &R, &V, offset_)) return false;
    *F = target_residual(R, V);
    return F->allFinite();
  }

  AscentGuidanceConfig<Scalar> cfg_{};
  bool configured_{false};
  Steering steering_{};
  Scalar t_cutoff_{0};
  Scalar offset_{0};
  Counters counters_{};
  V3 residual_{V3::Zero()};
};

}  // namespace sins
