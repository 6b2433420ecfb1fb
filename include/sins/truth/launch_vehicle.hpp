// sins/truth/launch_vehicle.hpp — the launch-vehicle motion model: the truth trajectory of the ascent
// (docs/conventions.md §3; the seed paper's "launch vehicle motion model" block, Fig. 1).
//
// A light two-stage vehicle flies from the pad (launch_site.hpp) to cutoff at t_f = 500 s on a
// 360 km circular orbit. Frames and names follow docs/conventions.md §1: base B = Earth-centred inertial frame
// frozen at lift-off (x down-range, y up, z = x × y), body S (x = nose), q_B_S body → base.
// The derivation, parameter table and measured figures are in docs/launch_vehicle.md.
//
// State (22 scalars, integrated together): R_B, V_B, q_B_S, ω_S, actuator state u, and the
// per-sample increments Δθ_S, Δv_S.
//   Ṙ_B = V_B                                                   centre of mass
//   V̇_B = C_B_S·f_S + g_B(R_B)                                  (g: gravity.hpp, central or J2)
//   f_S  = (T/m)·x̂_S + C_S_B·a_drag_B                           specific force ("n_S")
//   a_drag_B = −ρ(h)·C_D·A/(2m)·|V_rel|·V_rel,  V_rel = V_B − Ω_E×R_B  (air co-rotates with Earth)
//   ṁ = −T/(I_sp·g0)                                            (integrated in closed form)
//   q̇_B_S = ½·q_B_S ∘ (0, ω_S)                                 kinematics (seed eq. 11)
//   J·ω̇_S + ω_S × J·ω_S = J·u + T·d_S + J·α_vib(t)              Euler's equations, J = m·diag(k²)
//   u̇ = (u_cmd − u)/τ,  u_cmd from attitude_control.hpp tracking pitch_program.hpp
//   Δθ̇_S = ω_S,  Δv̇_S = f_S  (reset to 0 at every sample: exact increments, not differences)
// d_S is the thrust line's moment arm (a misalignment/offset, giving a disturbance torque that
// changes at staging); α_vib = a·2πf·(0, cos 2πft, −sin 2πft) an optional coning vibration
// (ω_y, ω_z oscillating in quadrature with amplitude ≈ a). The inertia is quasi-static (J̇·ω and jet
// damping neglected, a standard simplification for attitude-loop truth models).
//
// Timeline (events e0…e6, every one a phase boundary that no integration step straddles):
//   e0 = 0 lift-off (stage-1 thrust T1) · e1 = t_v end of vertical rise, pitch-over starts ·
//   e2 = t_1 stage-1 tail-off starts (pitch hold) · e3 = t_1 + Δt_off separation (stage-1 dry
//   mass jettisoned) · e4 = e3 + coast stage-2 ignition, linear-tangent steering starts ·
//   e5 = e4 + Δt_on stage-2 full thrust · e6 = t_f cutoff.
// Thrust ramps use the smoothstep s(τ) = 3τ² − 2τ³, so T(t) and f_S are continuous through
// staging (a real engine's tail-off and build-up), and m(t) has the closed form ∫T/(I_sp·g0).
//
// Integration: classical RK4 with `substeps` steps per output sample (h = T0/substeps), each
// sample split at any event inside it (a default event time on the default grid needs no
// split). The RK4 global error is O(h⁴); with h = 2.5 ms it is below 1e-6 m in position at
// 500 s (measured by step halving, docs/launch_vehicle.md), far below the SINS' own error.
// The step (derivative, rk4_step, advance) uses fixed-size Eigen types only: no heap, no
// exceptions; allocation happens only for the output arrays and the solver's messages. The
// TruthTrajectory is written once and then shared read-only (e.g. by Monte Carlo threads).
//
// Targeting (solve_launch): unknowns x = (ϑ_1, b, m_pl) — the pitch reached at the end of the
// first-stage programme, the linear-tangent rate, and the payload mass (the energy parameter:
// the vehicle's propellant loads are fixed by thrust × burn time, the payload is what it can put
// on the target orbit). Residuals at t_f: r = ((h − h*)/1 km, γ/0.05°, (v − √(μ/r))/1 m/s) for a
// circular target; for an elliptic one (target_apogee_altitude = h_a* > 0) the vehicle is inserted at
// perigee h_p* = target_altitude: r = ((h − h_p*)/1 km, γ/0.05°, (v − v_p(r))/1 m/s),
// v_p(r)² = 2μ·r_a/(r·(r + r_a)), r_a = R_E + h_a* (v_p² = μ/r when r_a = r). The argument of perigee
// is then the cutoff position's: with t_f fixed and planar steering the vehicle cannot choose it.
// Newton's method with a forward-difference Jacobian on a coarse integration step (solve_dt,
// default 0.05 s, one RK4 step per sample) and a halving line search on |r|, from the documented
// initial guess (pitch_guess, steering_rate_guess, payload_guess); converged when every |r_i| <
// 1e-4, i.e. 0.1 m, 5e-6°, 1e-4 m/s. Bounded iterations; a negative payload at convergence
// ("needs a lighter than empty vehicle") or no convergence is reported as unreachable.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "sins/flight/ascent_guidance.hpp"
#include "sins/truth/atmosphere.hpp"
#include "sins/truth/attitude_control.hpp"
#include "sins/flight/constants.hpp"
#include "sins/flight/euler.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/truth/launch_site.hpp"
#include "sins/truth/orbit.hpp"
#include "sins/truth/pitch_program.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/status.hpp"
#include "sins/truth/truth_trajectory.hpp"
#include "sins/flight/types.hpp"

namespace sins {

/// One propulsive stage. Its propellant load is what the engine burns over its timeline.
template <class Scalar>
struct StageParams {
  Scalar thrust{0};    ///< T [N] (constant, vacuum-equivalent; ramps at staging, see above)
  Scalar isp{0};       ///< specific impulse I_sp [s]
  Scalar dry_mass{0};  ///< stage structure + residuals [kg] (stage 1: jettisoned at separation)
  /// Radii of gyration (x, y, z) of the stack flown on this stage [m]: J = m·diag(k²).
  Vec3<Scalar> radius_of_gyration{Scalar(1), Scalar(5), Scalar(5)};
  /// Thrust-line moment arm d_S [m]: disturbance torque T·d_S (offset/misalignment, roll swirl).
  Vec3<Scalar> thrust_torque_arm{Vec3<Scalar>::Zero()};
};

/// Scenario parameters. Defaults are the seed paper's scenario (500 s ascent, 360 km circular
/// orbit) flown by a light two-stage vehicle (~65 t at lift-off), see docs/launch_vehicle.md.
template <class Scalar>
struct LaunchVehicleParams {
  // --- launch site and environment ---
  LaunchSite<Scalar> site{deg2rad(Scalar(45)), deg2rad(Scalar(90)), Scalar(0)};
  GravityKind gravity_model{GravityKind::central};  ///< gravity by name (central, j2, wgs84); spin axis from the site
  Atmosphere<Scalar> atmosphere{};       ///< drag model (us_standard_1976 by default; none = off)
  Scalar drag_coefficient{Scalar(0.3)};  ///< C_D [-] (constant, on the reference area)
  Scalar reference_area{Scalar(4.9)};    ///< A [m²] (2.5 m diameter)
  // --- vehicle ---
  StageParams<Scalar> stage1{Scalar(950e3), Scalar(300), Scalar(5000),
                             Vec3<Scalar>(Scalar(0.9), Scalar(7), Scalar(7)),
                             Vec3<Scalar>(Scalar(2e-6), Scalar(-1.5e-3), Scalar(2e-3))};
  StageParams<Scalar> stage2{Scalar(110e3), Scalar(340), Scalar(1600),
                             Vec3<Scalar>(Scalar(0.9), Scalar(3), Scalar(3)),
                             Vec3<Scalar>(Scalar(-3e-6), Scalar(1e-3), Scalar(-1e-3))};
  // --- timeline [s] ---
  Scalar vertical_rise_end{Scalar(10)};  ///< t_v
  Scalar stage1_cutoff{Scalar(140)};     ///< t_1: end of full thrust and of the pitch-over
  Scalar stage1_tail_off{Scalar(1)};     ///< Δt_off: thrust decay; separation at its end
  Scalar coast{Scalar(2)};               ///< separation → stage-2 ignition
  Scalar stage2_thrust_rise{Scalar(1.5)};///< Δt_on: stage-2 thrust build-up
  Scalar cutoff_time{Scalar(500)};       ///< t_f: stage-2 cutoff, end of the trajectory
  // --- target ---
  Scalar target_altitude{Scalar(360e3)};  ///< insertion (perigee) altitude h_p* above R_E [m]
  /// Apogee altitude h_a* above R_E [m] of an elliptic target inserted at perigee h_p* =
  /// target_altitude; 0 (the default) = circular at target_altitude (the original residuals, bit for
  /// bit). A value equal to target_altitude is circular too, through the elliptic residual.
  Scalar target_apogee_altitude{Scalar(0)};
  /// True when the target is circular through the original residual (target_apogee_altitude = 0).
  bool circular_target() const noexcept { return target_apogee_altitude == Scalar(0); }
  // --- attitude dynamics ---
  AttitudeController<Scalar> control{};
  Scalar coning_rate_amplitude{Scalar(0)};  ///< a [rad/s], optional vibration (0 = off)
  Scalar coning_frequency{Scalar(10)};      ///< f [Hz]
  // --- targeting solver ---
  Scalar pitch_guess{deg2rad(Scalar(30))};   ///< initial ϑ_1 [rad]
  Scalar steering_rate_guess{Scalar(2e-3)};  ///< initial b [1/s]
  Scalar payload_guess{Scalar(1000)};        ///< initial m_pl [kg]
  int max_iterations{30};                    ///< Newton iterations (each ≤ 4 + 9 coarse runs)
  Scalar solve_dt{Scalar(0.05)};             ///< integration step of the targeting runs [s]
  // --- truth integration ---
  int substeps{2};  ///< RK4 steps per output sample T0

  // Derived timeline and propellant loads.
  Scalar separation_time() const noexcept { return stage1_cutoff + stage1_tail_off; }
  Scalar stage2_ignition_time() const noexcept { return separation_time() + coast; }
  Scalar stage2_full_thrust_time() const noexcept { return stage2_ignition_time() + stage2_thrust_rise; }
  Scalar stage1_mass_flow() const noexcept { return stage1.thrust / (stage1.isp * Constants<Scalar>::g0()); }
  Scalar stage2_mass_flow() const noexcept { return stage2.thrust / (stage2.isp * Constants<Scalar>::g0()); }
  /// Propellant burnt by stage 1 [kg]: ṁ1·(t_1 + Δt_off/2) (∫(1 − s) over the ramp = 1/2).
  Scalar stage1_propellant() const noexcept {
    return stage1_mass_flow() * (stage1_cutoff + Scalar(0.5) * stage1_tail_off);
  }
  /// Propellant burnt by stage 2 [kg]: ṁ2·(Δt_on/2 + t_f − e5).
  Scalar stage2_propellant() const noexcept {
    return stage2_mass_flow() * (Scalar(0.5) * stage2_thrust_rise + cutoff_time - stage2_full_thrust_time());
  }
  /// The gravity model the truth uses; configure the SINS with the same one (ideal mode).
  GravityModel<Scalar> gravity() const noexcept { return GravityModel<Scalar>{gravity_model, site.spin_axis_B()}; }

  /// Full validation. Returns Status::ok or Status::bad_parameter; `what` names the field.
  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    auto finite = [](Scalar v) { return std::isfinite(v); };
    auto pos = [&](Scalar v) { return finite(v) && v > Scalar(0); };
    auto nonneg = [&](Scalar v) { return finite(v) && v >= Scalar(0); };
    const Scalar half_pi = Scalar(0.5) * Constants<Scalar>::pi();
    if (!(finite(site.latitude) && std::abs(site.latitude) <= half_pi)) return fail("site.latitude");
    if (!finite(site.azimuth)) return fail("site.azimuth");
    if (!(finite(site.altitude) && site.altitude >= Scalar(-500) && site.altitude <= Scalar(10000)))
      return fail("site.altitude");
    if (!finite(site.longitude)) return fail("site.longitude");
    if (!is_ok(gravity().validate())) return fail("gravity_model");
    Status s = atmosphere.validate(what);
    if (s != Status::ok) return s;
    if (!nonneg(drag_coefficient)) return fail("drag_coefficient");
    if (!nonneg(reference_area)) return fail("reference_area");
    const StageParams<Scalar>* st[2] = {&stage1, &stage2};
    const char* names[2][5] = {
        {"stage1.thrust", "stage1.isp", "stage1.dry_mass", "stage1.radius_of_gyration", "stage1.thrust_torque_arm"},
        {"stage2.thrust", "stage2.isp", "stage2.dry_mass", "stage2.radius_of_gyration", "stage2.thrust_torque_arm"}};
    for (int i = 0; i < 2; ++i) {
      if (!pos(st[i]->thrust)) return fail(names[i][0]);
      if (!pos(st[i]->isp)) return fail(names[i][1]);
      if (!pos(st[i]->dry_mass)) return fail(names[i][2]);
      if (!(st[i]->radius_of_gyration.allFinite() && (st[i]->radius_of_gyration.array() > Scalar(0)).all()))
        return fail(names[i][3]);
      if (!st[i]->thrust_torque_arm.allFinite()) return fail(names[i][4]);
    }
    if (!nonneg(vertical_rise_end)) return fail("vertical_rise_end");
    if (!(finite(stage1_cutoff) && stage1_cutoff > vertical_rise_end)) return fail("stage1_cutoff");
    if (!nonneg(stage1_tail_off)) return fail("stage1_tail_off");
    if (!nonneg(coast)) return fail("coast");
    if (!nonneg(stage2_thrust_rise)) return fail("stage2_thrust_rise");
    if (!(finite(cutoff_time) && cutoff_time > stage2_full_thrust_time() && cutoff_time <= Scalar(1e5)))
      return fail("cutoff_time");
    if (!(pos(target_altitude) && target_altitude < Scalar(1e8))) return fail("target_altitude");
    if (!(circular_target() || (finite(target_apogee_altitude) && target_apogee_altitude >= target_altitude &&
                                target_apogee_altitude < Scalar(1e8))))
      return fail("target_apogee_altitude");
    s = control.validate(what);
    if (s != Status::ok) return s;
    if (!nonneg(coning_rate_amplitude)) return fail("coning_rate_amplitude");
    if (!pos(coning_frequency)) return fail("coning_frequency");
    if (!(finite(pitch_guess) && std::abs(pitch_guess) < half_pi - Scalar(0.01))) return fail("pitch_guess");
    if (!finite(steering_rate_guess)) return fail("steering_rate_guess");
    if (!nonneg(payload_guess)) return fail("payload_guess");
    if (!(max_iterations >= 1 && max_iterations <= 1000)) return fail("max_iterations");
    if (!(pos(solve_dt) && solve_dt <= Scalar(1))) return fail("solve_dt");
    if (!(substeps >= 1 && substeps <= 64)) return fail("substeps");
    // The vehicle must lift off even when empty (no payload): T1 > m0·g at the pad.
    const Scalar m_empty = stage1.dry_mass + stage1_propellant() + stage2.dry_mass + stage2_propellant();
    const Scalar g_pad = gravity().acceleration_B(site.pad_position_B()).norm();
    if (!(stage1.thrust > m_empty * g_pad)) return fail("stage1.thrust");
    if (what) *what = "";
    return Status::ok;
  }
};

/// Result of the targeting and the physics figures of one run (solve_launch, generate_truth).
template <class Scalar>
struct LaunchVehicleSolution {
  Status status{Status::bad_parameter};
  std::string field;    ///< offending parameter when status != ok
  std::string message;  ///< human-readable reason when status != ok
  // solved steering and energy parameters
  Scalar pitch_at_staging{0};  ///< ϑ_1 [rad]
  Scalar steering_rate{0};     ///< b [1/s]
  Scalar payload_mass{0};      ///< m_pl [kg]
  int iterations{0};           ///< Newton iterations used
  // orbit at cutoff and the residuals against the target
  OrbitElements<Scalar> cutoff{};
  Scalar altitude_error{0};     ///< h − h* [m]
  Scalar flight_path_angle{0};  ///< γ [rad]
  Scalar speed_error{0};        ///< v − v_p(r) [m/s] (v_p = √(μ/r) on a circular target; header comment)
  // vehicle and physics figures (from the run at integration_dt)
  Scalar integration_dt{0};     ///< sample step of the run these figures come from [s]
  Scalar liftoff_mass{0};       ///< [kg]
  Scalar liftoff_thrust_to_weight{0};  ///< T1/(m0·|g(R0)|) [-]
  Scalar stage1_propellant{0}, stage2_propellant{0};  ///< [kg]
  Scalar separation_time{0};    ///< [s]
  Scalar stage2_ignition_time{0};  ///< [s]
  Scalar final_mass{0};         ///< mass at cutoff [kg]
  Scalar min_mass{0};           ///< minimum over the samples [kg] (> 0)
  Scalar max_axial_load{0};     ///< max f_S,x [m/s²] (divide by g0 for "g")
  Scalar max_axial_load_time{0};
  Scalar max_dynamic_pressure{0};  ///< max ½ρ|V_rel|² [Pa]
  Scalar max_dynamic_pressure_time{0};
  Scalar max_body_rate{0};      ///< max |ω_S| [rad/s]
};

/// IMU truth on the pad before lift-off: the gyros read the Earth rate and the accelerometers
/// the reaction to gravity minus the centripetal acceleration.
template <class Scalar>
struct PadImuTruth {
  Quat<Scalar> q_B_S{Quat<Scalar>::Identity()};
  Vec3<Scalar> omega_S{Vec3<Scalar>::Zero()};  ///< C_S_B·Ω_E [rad/s]
  Vec3<Scalar> f_S{Vec3<Scalar>::Zero()};      ///< C_S_B·(Ω×(Ω×R) − g(R)) [m/s²]
};

/// Attitude at lift-off: nose up, ϑ = 90°, ψ = γ = 0 (docs/conventions.md §1).
template <class Scalar>
inline Quat<Scalar> liftoff_attitude() noexcept {
  return quat_from_euler(EulerAngles<Scalar>{Scalar(0.5) * Constants<Scalar>::pi(), Scalar(0), Scalar(0)});
}

template <class Scalar>
inline PadImuTruth<Scalar> pad_imu_truth(const LaunchVehicleParams<Scalar>& p) noexcept {
  PadImuTruth<Scalar> o;
  o.q_B_S = liftoff_attitude<Scalar>();
  const Vec3<Scalar> W = p.site.earth_rate_B();
  const Vec3<Scalar> R = p.site.pad_position_B();
  o.omega_S = o.q_B_S.conjugate() * W;
  o.f_S = o.q_B_S.conjugate() * (W.cross(W.cross(R)) - p.gravity().acceleration_B(R));
  return o;
}

namespace detail {

/// The right-hand side and the event-aware RK4 integrator of the model above.
template <class Scalar>
class LaunchVehicleModel {
 public:
  static constexpr int N = 22;
  static constexpr int kPhases = 6;          ///< open loop: lift-off … cutoff at t_f
  static constexpr int kClosedLoopPhases = 7;///< closed loop: + the coast after the guided cutoff
  using State = Eigen::Matrix<Scalar, N, 1>;

  struct Outputs {
    Vec3<Scalar> f_S{Vec3<Scalar>::Zero()};
    Scalar mass{0};
    Scalar thrust{0};
    Scalar dynamic_pressure{0};
  };

  LaunchVehicleModel(const LaunchVehicleParams<Scalar>& p, Scalar pitch1, Scalar steering_rate,
                     Scalar payload) noexcept
      : p_(p), gravity_(p.gravity()), earth_rate_B_(p.site.earth_rate_B()), r_surface_(p.site.surface_radius()) {
    e_[0] = Scalar(0);
    e_[1] = p.vertical_rise_end;
    e_[2] = p.stage1_cutoff;
    e_[3] = p.separation_time();
    e_[4] = p.stage2_ignition_time();
    e_[5] = p.stage2_full_thrust_time();
    e_[6] = p.cutoff_time;
    e_[7] = std::numeric_limits<Scalar>::infinity();
    mdot1_ = p.stage1_mass_flow();
    mdot2_ = p.stage2_mass_flow();
    m2_ = p.stage2.dry_mass + p.stage2_propellant() + payload;
    m0_ = p.stage1.dry_mass + p.stage1_propellant() + m2_;
    program_.vertical_rise_end = e_[1];
    program_.pitch_over_end = e_[2];
    program_.pitch_over_final = pitch1;
    program_.steering_start = e_[4];
    program_.steering_rate = steering_rate;
    k2_[0] = p.stage1.radius_of_gyration.cwiseProduct(p.stage1.radius_of_gyration);
    k2_[1] = p.stage2.radius_of_gyration.cwiseProduct(p.stage2.radius_of_gyration);
    drag_k_ = p.atmosphere.model == AtmosphereModel::none
                  ? Scalar(0)
                  : Scalar(0.5) * p.drag_coefficient * p.reference_area;
  }

  const std::array<Scalar, 8>& events() const noexcept { return e_; }
  const PitchProgram<Scalar>& program() const noexcept { return program_; }
  Scalar liftoff_mass() const noexcept { return m0_; }

  /// Phase containing [t, t+) (right-continuous; zero-length phases skipped; ≥ t_f → last).
  int phase_at(Scalar t) const noexcept {
    std::size_t i = 0;
    while (i + 1 < std::size_t(phases_) && t >= e_[i + 1]) ++i;
    return int(i);
  }

  // --- Closed loop (analysis/closed_loop.hpp, docs/closed_loop.md §2). Off by default: then the
  // model is the open-loop one above, operation for operation. ---

  /// Stage 2 burns until `burnout_time` unless cut off earlier (set_cutoff); after the cutoff a
  /// seventh phase coasts (thrust 0, mass frozen). The stage-2 thrust phase no longer ends at t_f.
  void enable_closed_loop(Scalar burnout_time) noexcept {
    phases_ = kClosedLoopPhases;
    e_[6] = burnout_time;
  }
  /// Engine cutoff at t_c (an event no step straddles); only an earlier cutoff than the set one.
  void set_cutoff(Scalar t_c) noexcept {
    if (t_c < e_[6]) e_[6] = std::max(t_c, e_[5]);
  }
  Scalar cutoff_event() const noexcept { return e_[6]; }
  /// From now on the stage-2 phases fly `s` instead of the programme's linear-tangent segment.
  void set_steering(const LinearTangentSteering<Scalar>& s) noexcept {
    steering_ = s;
    steering_on_ = true;
  }
  /// The attitude loop drives the NAVIGATED attitude q̂ onto the command: in truth terms it tracks
  /// q_B_C' = E ∘ q_B_C, E = q_B_S ∘ q̂_B_S* (held over a sample; identity = the true attitude).
  void set_command_rotation(const Quat<Scalar>& E) noexcept {
    command_rotation_ = E;
    rotate_command_ = true;
  }
  /// The truth's attitude at lift-off (a dispersion: liftoff_attitude() rotated).
  void set_initial_attitude(const Quat<Scalar>& q0) noexcept { q0_ = q0; }

  static typename PitchProgram<Scalar>::Segment segment(int phase) noexcept {
    using Seg = typename PitchProgram<Scalar>::Segment;
    return phase == 0 ? Seg::vertical : phase == 1 ? Seg::pitch_over : phase <= 3 ? Seg::hold : Seg::linear_tangent;
  }

  Scalar thrust(Scalar t, int ph) const noexcept {
    switch (ph) {
      case 0:
      case 1: return p_.stage1.thrust;
      case 2: return p_.stage1.thrust * (Scalar(1) - smoothstep((t - e_[2]) / (e_[3] - e_[2])));
      case 3: return Scalar(0);
      case 4: return p_.stage2.thrust * smoothstep((t - e_[4]) / (e_[5] - e_[4]));
      case 6: return Scalar(0);  // closed loop: coast after the cutoff
      default: return p_.stage2.thrust;
    }
  }

  /// m(t) in closed form: m0 − ∫T/(I_sp·g0) (∫(1 − s) = τ − τ³ + τ⁴/2, ∫s = τ³ − τ⁴/2).
  Scalar mass(Scalar t, int ph) const noexcept {
    switch (ph) {
      case 0:
      case 1: return m0_ - mdot1_ * t;
      case 2: {
        const Scalar d = e_[3] - e_[2], tau = (t - e_[2]) / d;
        const Scalar tau3 = tau * tau * tau;
        return m0_ - mdot1_ * (e_[2] + d * (tau - tau3 + Scalar(0.5) * tau3 * tau));
      }
      case 3: return m2_;
      case 4: {
        const Scalar d = e_[5] - e_[4], tau = (t - e_[4]) / d;
        const Scalar tau3 = tau * tau * tau;
        return m2_ - mdot2_ * d * (tau3 - Scalar(0.5) * tau3 * tau);
      }
      case 6: return m2_ - mdot2_ * (Scalar(0.5) * (e_[5] - e_[4]) + e_[6] - e_[5]);
      default: return m2_ - mdot2_ * (Scalar(0.5) * (e_[5] - e_[4]) + t - e_[5]);
    }
  }

  /// Altitude [m] of a base-frame position over the surface at the site: |R_B| − r_s
  /// (LaunchSite::surface_radius; R_E for the spherical site).
  Scalar altitude(const Vec3<Scalar>& R_B) const noexcept { return R_B.norm() - r_surface_; }

  State initial_state() const noexcept {
    State x = State::Zero();
    const Quat<Scalar> q0 = q0_;
    x.template segment<3>(0) = p_.site.pad_position_B();
    x.template segment<3>(3) = p_.site.pad_velocity_B();
    x(6) = q0.w();
    x(7) = q0.x();
    x(8) = q0.y();
    x(9) = q0.z();
    x.template segment<3>(10) = q0.conjugate() * earth_rate_B_;  // the pad's Earth rate
    return x;
  }

  static Quat<Scalar> quat(const State& x) noexcept { return Quat<Scalar>(x(6), x(7), x(8), x(9)); }

  /// ẋ at (t, x) with the formulas of phase ph (one-sided at the phase's boundaries).
  State derivative(Scalar t, const State& x, int ph, Outputs* out = nullptr) const noexcept {
    const Vec3<Scalar> R = x.template segment<3>(0);
    const Vec3<Scalar> V = x.template segment<3>(3);
    const Quat<Scalar> q = quat(x);
    const Quat<Scalar> qn = q.normalized();
    const Vec3<Scalar> w = x.template segment<3>(10);
    const Vec3<Scalar> u = x.template segment<3>(13);
    const int stage = ph <= 2 ? 0 : 1;
    const Scalar m = mass(t, ph);
    const Scalar T = thrust(t, ph);

    // Specific force: thrust along body x plus drag on the air-relative velocity.
    Vec3<Scalar> a_drag_B = Vec3<Scalar>::Zero();
    Scalar qdyn = Scalar(0);
    if (drag_k_ > Scalar(0)) {
      const Vec3<Scalar> V_rel = V - earth_rate_B_.cross(R);
      const Scalar vr = V_rel.norm();
      const Scalar rho = p_.atmosphere.density(altitude(R));
      qdyn = Scalar(0.5) * rho * vr * vr;
      a_drag_B = -(rho * drag_k_ * vr / m) * V_rel;
    }
    const Vec3<Scalar> f_S = Vec3<Scalar>(T / m, Scalar(0), Scalar(0)) + qn.conjugate() * a_drag_B;

    // Attitude loop: command, actuator, Euler's equations.
    typename PitchProgram<Scalar>::Command cmd;
    if (steering_on_ && ph >= 4) {
      const auto c = steering_.at(t);
      cmd.pitch = c.pitch;
      cmd.rate = c.rate;
    } else {
      cmd = program_.at(t, segment(ph));
    }
    const Scalar hp = Scalar(0.5) * cmd.pitch;
    Quat<Scalar> q_B_C(std::cos(hp), Scalar(0), Scalar(0), std::sin(hp));
    Vec3<Scalar> omega_cmd_B(Scalar(0), Scalar(0), cmd.rate);
    if (rotate_command_) {
      q_B_C = command_rotation_ * q_B_C;
      omega_cmd_B = command_rotation_ * omega_cmd_B;
    }
    const Vec3<Scalar> u_cmd = p_.control.command(qn, w, q_B_C, omega_cmd_B);
    const bool lag = p_.control.actuator_time_constant > Scalar(0);
    const Vec3<Scalar> u_eff = lag ? u : u_cmd;
    const Vec3<Scalar> J = m * k2_[stage];
    const Vec3<Scalar> arm = stage == 0 ? p_.stage1.thrust_torque_arm : p_.stage2.thrust_torque_arm;
    Vec3<Scalar> w_dot = u_eff + (T * arm - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
    if (p_.coning_rate_amplitude > Scalar(0)) {
      const Scalar om = Scalar(2) * Constants<Scalar>::pi() * p_.coning_frequency;
      const Scalar k = p_.coning_rate_amplitude * om;
      w_dot += Vec3<Scalar>(Scalar(0), k * std::cos(om * t), -k * std::sin(om * t));
    }

    State d;
    d.template segment<3>(0) = V;
    d.template segment<3>(3) = qn * f_S + gravity_.acceleration_B(R);
    // q̇ = ½ q ∘ (0, ω): scalar part −½ q_v·ω, vector part ½(q_w ω + q_v × ω).
    const Vec3<Scalar> qv(x(7), x(8), x(9));
    d(6) = Scalar(-0.5) * qv.dot(w);
    d.template segment<3>(7) = Scalar(0.5) * (x(6) * w + qv.cross(w));
    d.template segment<3>(10) = w_dot;
    d.template segment<3>(13) = lag ? p_.control.actuator_rate(u, u_cmd) : Vec3<Scalar>::Zero();
    d.template segment<3>(16) = w;
    d.template segment<3>(19) = f_S;
    if (out) {
      out->f_S = f_S;
      out->mass = m;
      out->thrust = T;
      out->dynamic_pressure = qdyn;
    }
    return d;
  }

  /// One classical RK4 step of length h inside phase ph, then q renormalised (a projection that
  /// changes the solution by O(h⁵) like the step itself).
  void rk4_step(Scalar t, Scalar h, int ph, State& x) const noexcept {
    const Scalar hh = Scalar(0.5) * h;
    const State k1 = derivative(t, x, ph);
    const State k2 = derivative(t + hh, x + hh * k1, ph);
    const State k3 = derivative(t + hh, x + hh * k2, ph);
    const State k4 = derivative(t + h, x + h * k3, ph);
    x += (h / Scalar(6)) * (k1 + Scalar(2) * (k2 + k3) + k4);
    const Scalar qn = std::sqrt(x(6) * x(6) + x(7) * x(7) + x(8) * x(8) + x(9) * x(9));
    x.template segment<4>(6) /= qn;
  }

  /// Integrate x from ta to tb with steps ≤ h_max, splitting at every event inside (ta, tb); an
  /// event within 1e-9·(tb − ta) of an end is taken as that end (grid-aligned events).
  void advance(Scalar ta, Scalar tb, Scalar h_max, State& x) const noexcept {
    const Scalar snap = Scalar(1e-9) * (tb - ta);
    Scalar a = ta;
    while (a < tb) {
      Scalar b = tb;
      for (std::size_t i = 1; i < e_.size(); ++i)
        if (e_[i] > a + snap && e_[i] < b - snap) b = e_[i];
      const int ph = phase_at(Scalar(0.5) * (a + b));
      const Scalar len = b - a;
      int steps = static_cast<int>(std::ceil(len / h_max - Scalar(1e-6)));
      if (steps < 1) steps = 1;
      const Scalar h = len / Scalar(steps);
      for (int s = 0; s < steps; ++s) rk4_step(a + Scalar(s) * h, h, ph, x);
      a = b;
    }
  }

 private:
  static Scalar smoothstep(Scalar tau) noexcept { return tau * tau * (Scalar(3) - Scalar(2) * tau); }

  LaunchVehicleParams<Scalar> p_;
  GravityModel<Scalar> gravity_;
  Vec3<Scalar> earth_rate_B_;
  Scalar r_surface_;
  std::array<Scalar, 8> e_{};
  Scalar mdot1_{0}, mdot2_{0}, m0_{0}, m2_{0}, drag_k_{0};
  PitchProgram<Scalar> program_{};
  Vec3<Scalar> k2_[2];
  int phases_{kPhases};
  LinearTangentSteering<Scalar> steering_{};
  bool steering_on_{false}, rotate_command_{false};
  Quat<Scalar> command_rotation_{Quat<Scalar>::Identity()};
  Quat<Scalar> q0_{liftoff_attitude<Scalar>()};
};

/// x in %g notation, 6 significant digits (messages only).
template <class Scalar>
inline std::string format_g(Scalar x) {
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%.6Lg", static_cast<long double>(x));  // ≤ 13 chars + NUL
  return buf;
}

/// Number of samples n for step dt (t_f/dt must be an integer within 1e-6); 0 if invalid.
template <class Scalar>
inline std::size_t sample_count(Scalar cutoff_time, Scalar dt) noexcept {
  if (!(std::isfinite(dt) && dt > Scalar(0))) return 0;
  const Scalar ratio = cutoff_time / dt;
  if (!(ratio >= Scalar(1) && ratio <= Scalar(5e6))) return 0;
  const Scalar r = std::round(ratio);
  if (std::abs(ratio - r) > Scalar(1e-6) * r) return 0;
  return static_cast<std::size_t>(r) + 1;
}

/// Run-wide figures collected at the samples.
template <class Scalar>
struct RunFigures {
  Scalar max_axial_load{0}, max_axial_load_time{0};
  Scalar max_dynamic_pressure{0}, max_dynamic_pressure_time{0};
  Scalar max_body_rate{0};
  Scalar min_mass{std::numeric_limits<Scalar>::infinity()};
  Scalar final_mass{0};
  void observe(Scalar t, const typename LaunchVehicleModel<Scalar>::State& x,
               const typename LaunchVehicleModel<Scalar>::Outputs& o) noexcept {
    if (o.f_S.x() > max_axial_load) { max_axial_load = o.f_S.x(); max_axial_load_time = t; }
    if (o.dynamic_pressure > max_dynamic_pressure) {
      max_dynamic_pressure = o.dynamic_pressure;
      max_dynamic_pressure_time = t;
    }
    const Scalar w = x.template segment<3>(10).norm();
    if (w > max_body_rate) max_body_rate = w;
    if (o.mass < min_mass) min_mass = o.mass;
    final_mass = o.mass;
  }
};

/// Propagate from lift-off to t_f with output step dt and `substeps` RK4 steps per sample,
/// calling obs(k, t_k, x_k, outputs_k) at every sample (x's increment slots hold the integrals
/// over (t_{k−1}, t_k]). Returns false (and stops) if the state goes non-finite or the vehicle
/// falls below −1 km altitude over the site's surface (a crash of a bad steering guess).
template <class Scalar, class Obs>
bool propagate(const LaunchVehicleModel<Scalar>& model, Scalar cutoff_time, std::size_t n, int substeps,
               Obs&& obs, typename LaunchVehicleModel<Scalar>::State* final_state = nullptr) {
  using Model = LaunchVehicleModel<Scalar>;
  typename Model::State x = model.initial_state();
  typename Model::Outputs o;
  const Scalar dt = cutoff_time / Scalar(n - 1);
  model.derivative(Scalar(0), x, model.phase_at(Scalar(0)), &o);
  obs(std::size_t(0), Scalar(0), x, o);
  const Scalar h_max = dt / Scalar(substeps);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Scalar ta = Scalar(k) * dt;
    const Scalar tb = k + 2 == n ? cutoff_time : Scalar(k + 1) * dt;
    x.template tail<6>().setZero();
    model.advance(ta, tb, h_max, x);
    model.derivative(tb, x, model.phase_at(tb), &o);
    const Scalar h = model.altitude(x.template segment<3>(0));
    if (!x.allFinite() || !o.f_S.allFinite() || !(h > Scalar(-1000))) return false;
    obs(k + 1, tb, x, o);
  }
  if (final_state) *final_state = x;
  return true;
}

/// The speed the target asks for at the cutoff radius r: √(μ/r) (OrbitElements::circular_speed,
/// unchanged) on a circular target; else v_p(r) = √(2μ·r_a/(r·(r + r_a))), r_a = R_E + h_a*, the
/// perigee speed of the orbit with perigee r and apogee r_a (vis-viva with a = (r + r_a)/2).
template <class Scalar>
inline Scalar target_speed(const LaunchVehicleParams<Scalar>& p, const OrbitElements<Scalar>& oe) noexcept {
  if (p.circular_target()) return oe.circular_speed;
  const Scalar r_a = Constants<Scalar>::earth_radius() + p.target_apogee_altitude;
  return std::sqrt(Scalar(2) * Constants<Scalar>::mu() * r_a / (oe.radius * (oe.radius + r_a)));
}

/// Fill the cutoff orbit, residuals and figures of a run into sol.
template <class Scalar>
inline void fill_figures(const LaunchVehicleParams<Scalar>& p, const LaunchVehicleModel<Scalar>& model,
                         const typename LaunchVehicleModel<Scalar>::State& xf, const RunFigures<Scalar>& f,
                         Scalar dt, LaunchVehicleSolution<Scalar>* sol) {
  sol->cutoff = orbit_elements<Scalar>(xf.template segment<3>(0), xf.template segment<3>(3), p.site.spin_axis_B());
  sol->altitude_error = sol->cutoff.altitude - p.target_altitude;
  sol->flight_path_angle = sol->cutoff.flight_path_angle;
  sol->speed_error = sol->cutoff.speed - target_speed(p, sol->cutoff);
  sol->integration_dt = dt;
  sol->liftoff_mass = model.liftoff_mass();
  sol->liftoff_thrust_to_weight =
      p.stage1.thrust / (model.liftoff_mass() * p.gravity().acceleration_B(p.site.pad_position_B()).norm());
  sol->stage1_propellant = p.stage1_propellant();
  sol->stage2_propellant = p.stage2_propellant();
  sol->separation_time = p.separation_time();
  sol->stage2_ignition_time = p.stage2_ignition_time();
  sol->final_mass = f.final_mass;
  sol->min_mass = f.min_mass;
  sol->max_axial_load = f.max_axial_load;
  sol->max_axial_load_time = f.max_axial_load_time;
  sol->max_dynamic_pressure = f.max_dynamic_pressure;
  sol->max_dynamic_pressure_time = f.max_dynamic_pressure_time;
  sol->max_body_rate = f.max_body_rate;
}

/// Scaled residuals r = ((h − h*)/1 km, γ/0.05°, (v − v_p(r))/1 m/s) of one coarse run; false on crash.
template <class Scalar>
inline bool targeting_residual(const LaunchVehicleParams<Scalar>& p, const Vec3<Scalar>& x, Vec3<Scalar>* r,
                               LaunchVehicleSolution<Scalar>* figures = nullptr) {
  const LaunchVehicleModel<Scalar> model(p, x[0], x[1], x[2]);
  const std::size_t n = static_cast<std::size_t>(std::ceil(p.cutoff_time / p.solve_dt - Scalar(1e-9))) + 1;
  typename LaunchVehicleModel<Scalar>::State xf;
  RunFigures<Scalar> fig;
  auto obs = [&](std::size_t, Scalar t, const typename LaunchVehicleModel<Scalar>::State& s,
                 const typename LaunchVehicleModel<Scalar>::Outputs& o) {
    if (figures) fig.observe(t, s, o);
  };
  if (!propagate(model, p.cutoff_time, n, 1, obs, &xf)) return false;
  const OrbitElements<Scalar> oe =
      orbit_elements<Scalar>(xf.template segment<3>(0), xf.template segment<3>(3), p.site.spin_axis_B());
  (*r)[0] = (oe.altitude - p.target_altitude) / Scalar(1000);
  (*r)[1] = oe.flight_path_angle / deg2rad(Scalar(0.05));
  (*r)[2] = (oe.speed - target_speed(p, oe)) / Scalar(1);
  if (figures) fill_figures(p, model, xf, fig, p.cutoff_time / Scalar(n - 1), figures);
  return r->allFinite();
}

}  // namespace detail

/// Gravity model of the scenario (same as params.gravity()); give it to the SINS.
template <class Scalar>
inline GravityModel<Scalar> launch_gravity_model(const LaunchVehicleParams<Scalar>& p) noexcept {
  return p.gravity();
}

/// The pitch programme flown with a given solution.
template <class Scalar>
inline PitchProgram<Scalar> launch_pitch_program(const LaunchVehicleParams<Scalar>& p,
                                                 const LaunchVehicleSolution<Scalar>& sol) noexcept {
  return detail::LaunchVehicleModel<Scalar>(p, sol.pitch_at_staging, sol.steering_rate, sol.payload_mass).program();
}

/// Solve the steering (ϑ_1, b) and payload m_pl so that the vehicle is on the target orbit at t_f
/// (circular, or at perigee of an elliptic one; algorithm in the header comment). An unreachable
/// target is reported on target_altitude (circular) or target_apogee_altitude (elliptic). On
/// success sol holds the solved parameters, the cutoff orbit and the figures of the last coarse
/// run; on failure sol->status, field and message say why (bad parameter, unreachable target, no
/// convergence) and nothing hangs: at most 1 + max_iterations·(3 + 9) + 1 coarse runs.
template <class Scalar>
inline Status solve_launch(const LaunchVehicleParams<Scalar>& p, LaunchVehicleSolution<Scalar>* sol) {
  using V3 = Vec3<Scalar>;
  LaunchVehicleSolution<Scalar> out;
  V3 x(p.pitch_guess, p.steering_rate_guess, p.payload_guess);
  V3 r = V3::Zero();
  int it = 0;
  // On failure the last iterate, its residuals and the iteration count go into *sol as well.
  auto finish = [&](Status s, const char* field, std::string msg, bool with_residuals) {
    out.status = s;
    out.field = field;
    out.iterations = it;
    out.pitch_at_staging = x[0];
    out.steering_rate = x[1];
    out.payload_mass = x[2];
    if (with_residuals) {
      out.altitude_error = r[0] * Scalar(1000);
      out.flight_path_angle = r[1] * deg2rad(Scalar(0.05));
      out.speed_error = r[2];
      if (s != Status::ok)
        msg += " (after " + std::to_string(it) + " iterations: h - h* = " +
               std::to_string(static_cast<double>(out.altitude_error)) + " m, flight-path angle = " +
               std::to_string(static_cast<double>(rad2deg(out.flight_path_angle))) + " deg, " +
               (p.circular_target() ? "v - v_circ" : "v - v_perigee") + " = " +
               std::to_string(static_cast<double>(out.speed_error)) + " m/s)";
    }
    out.message = std::move(msg);
    if (sol) *sol = out;
    return s;
  };
  const char* what = "";
  if (p.validate(&what) != Status::ok) return finish(Status::bad_parameter, what, "invalid value", false);
  // An unreachable target is reported on the key that sets its energy: the apogee when elliptic.
  const char* target_field = p.circular_target() ? "target_altitude" : "target_apogee_altitude";

  const Scalar half_pi = Scalar(0.5) * Constants<Scalar>::pi();
  const Scalar pitch_max = half_pi - Scalar(0.02);
  const Scalar payload_min = Scalar(-0.5) * p.stage2.dry_mass;  // keeps every mass positive
  auto clamp = [&](V3 y) {
    y[0] = std::max(-pitch_max, std::min(pitch_max, y[0]));
    y[1] = std::max(Scalar(-1), std::min(Scalar(1), y[1]));
    y[2] = std::max(payload_min, y[2]);
    return y;
  };
  if (!detail::targeting_residual(p, x, &r))
    return finish(Status::bad_parameter, "pitch_guess",
                  "the trajectory flown with the initial guess falls back before cutoff (vehicle too weak for "
                  "its timeline, or the guess too far off)",
                  false);
  // Forward-difference steps: 16·√eps relative to the variables' scales (0.5 rad, 2e-3 1/s, 1000 kg).
  const Scalar se = Scalar(16) * std::sqrt(Constants<Scalar>::epsilon());
  const V3 step(se * Scalar(0.5), se * Scalar(2e-3), se * Scalar(1000));
  const Scalar tol = Scalar(1e-4);
  for (; it < p.max_iterations; ++it) {
    if (r.cwiseAbs().maxCoeff() < tol) break;
    Mat3<Scalar> J;
    for (int j = 0; j < 3; ++j) {
      V3 xj = x;
      xj[j] += step[j];
      V3 rj;
      if (!detail::targeting_residual(p, xj, &rj))
        return finish(Status::bad_parameter, target_field,
                      "target orbit unreachable: the trajectory falls back near the current steering", true);
      J.col(j) = (rj - r) / step[j];
    }
    const Eigen::FullPivLU<Mat3<Scalar>> lu(J);
    if (lu.rank() < 3)
      return finish(Status::bad_parameter, target_field,
                    "target orbit unreachable: the steering has no control over the cutoff conditions", true);
    const V3 dx = lu.solve(r);
    // Halving line search on |r| (Armijo with a small slope factor); at most 9 runs.
    Scalar lambda = Scalar(1);
    bool accepted = false;
    for (int ls = 0; ls < 9 && !accepted; ++ls, lambda *= Scalar(0.5)) {  // NOLINT(cert-flp30-c): int-counted
      const V3 xt = clamp(x - lambda * dx);
      V3 rt;
      if (detail::targeting_residual(p, xt, &rt) && rt.norm() < (Scalar(1) - Scalar(1e-4) * lambda) * r.norm()) {
        x = xt;
        r = rt;
        accepted = true;
      }
    }
    if (!accepted)
      return finish(Status::bad_parameter, target_field,
                    "target orbit unreachable: Newton's method stalled (no decrease of the cutoff residuals)", true);
  }
  if (!(r.cwiseAbs().maxCoeff() < tol))
    return finish(Status::bad_parameter, "max_iterations",
                  "targeting did not converge in max_iterations Newton iterations", true);
  detail::targeting_residual(p, x, &r, &out);
  if (x[2] < Scalar(0))
    return finish(Status::bad_parameter, target_field,
                  "target orbit unreachable: it needs a negative payload of " +
                      std::to_string(static_cast<double>(x[2])) + " kg",
                  true);
  return finish(Status::ok, "", "", true);
}

/// Generate the truth trajectory flown with `sol` (from solve_launch), sampled every dt [s]
/// (t_f/dt must be an integer, n = t_f/dt + 1 ≤ 5e6+1 samples). out gets t, R_B, V_B, q_B_S,
/// omega_S, f_S, euler at the n sample times and the exact increments dtheta_S, dv_S over the
/// n−1 intervals. A point value at an event time is the one-sided value of the phase that starts
/// there (the left value at t_f). If report is given, it receives sol with the cutoff orbit,
/// residuals and figures of this run. Returns bad_parameter / bad_time_step (out unchanged) or
/// non_finite_result.
template <class Scalar>
inline Status generate_truth(const LaunchVehicleParams<Scalar>& p, const LaunchVehicleSolution<Scalar>& sol,
                             Scalar dt, TruthTrajectory<Scalar>* out, LaunchVehicleSolution<Scalar>* report = nullptr) {
  if (!out) return Status::bad_parameter;
  if (p.validate() != Status::ok) return Status::bad_parameter;
  if (!(std::isfinite(sol.pitch_at_staging) && std::isfinite(sol.steering_rate) && std::isfinite(sol.payload_mass) &&
        std::abs(sol.pitch_at_staging) < Scalar(0.5) * Constants<Scalar>::pi() &&
        sol.payload_mass > Scalar(-0.5) * p.stage2.dry_mass))
    return Status::bad_parameter;
  const std::size_t n = detail::sample_count(p.cutoff_time, dt);
  if (n < 2) return Status::bad_time_step;
  using Model = detail::LaunchVehicleModel<Scalar>;
  const Model model(p, sol.pitch_at_staging, sol.steering_rate, sol.payload_mass);
  TruthTrajectory<Scalar> tr;
  tr.dt = p.cutoff_time / Scalar(n - 1);
  tr.resize(n);
  detail::RunFigures<Scalar> fig;
  auto obs = [&](std::size_t k, Scalar t, const typename Model::State& x, const typename Model::Outputs& o) {
    tr.t[k] = t;
    tr.R_B[k] = x.template segment<3>(0);
    tr.V_B[k] = x.template segment<3>(3);
    tr.q_B_S[k] = Model::quat(x);
    tr.omega_S[k] = x.template segment<3>(10);
    tr.f_S[k] = o.f_S;
    tr.euler[k] = euler_from_quat(tr.q_B_S[k]);
    if (k > 0) {
      tr.dtheta_S[k - 1] = x.template segment<3>(16);
      tr.dv_S[k - 1] = x.template segment<3>(19);
    }
    fig.observe(t, x, o);
  };
  typename Model::State xf;
  if (!detail::propagate(model, p.cutoff_time, n, p.substeps, obs, &xf)) return Status::non_finite_result;
  if (report) {
    *report = sol;
    detail::fill_figures(p, model, xf, fig, tr.dt, report);
  }
  *out = std::move(tr);
  return Status::ok;
}

/// Solve and generate in one call (the default scenario: sins::launch_vehicle_truth(params, 0.005,
/// &truth, &solution)). The figures in *sol come from the run at dt, and the target conditions
/// (|h − h*| < 1 km, |γ| < 0.05°, |v − v_p(r)| < 1 m/s) are re-checked on it: a dt so coarse that
/// they fail returns bad_time_step.
template <class Scalar>
inline Status launch_vehicle_truth(const LaunchVehicleParams<Scalar>& p, Scalar dt, TruthTrajectory<Scalar>* out,
                                   LaunchVehicleSolution<Scalar>* sol) {
  LaunchVehicleSolution<Scalar> s;
  Status st = Status::ok;
  if (!out) {
    st = Status::bad_parameter;
    s.field = "out";
    s.message = "null output trajectory";
  } else if (std::isfinite(dt) && dt > Scalar(0) && std::isfinite(p.cutoff_time) &&
             p.cutoff_time / dt > Scalar(5e6)) {  // the stated bound of sample_count, before allocating
    st = Status::too_large;
    s.field = "dt";
    const Scalar n = std::floor(p.cutoff_time / dt) + Scalar(1);
    s.message = "a truth of " + detail::format_g(n) + " samples would need " +
                detail::format_g(TruthTrajectory<Scalar>::bytes_for(n)) + " bytes; the bound is 5e6 samples (" +
                detail::format_g(TruthTrajectory<Scalar>::bytes_for(Scalar(5e6 + 1))) + " bytes)";
  } else if (detail::sample_count(p.cutoff_time, dt) < 2) {  // checked before the (costly) solve
    st = Status::bad_time_step;
    s.field = "dt";
    s.message = "dt must be > 0 and divide cutoff_time (at most 5e6 samples)";
  } else {
    st = solve_launch(p, &s);
    if (st == Status::ok) {
      LaunchVehicleSolution<Scalar> rep;
      st = generate_truth(p, s, dt, out, &rep);
      if (st == Status::ok) {
        s = std::move(rep);
        if (!(std::abs(s.altitude_error) < Scalar(1000) && std::abs(s.flight_path_angle) < deg2rad(Scalar(0.05)) &&
              std::abs(s.speed_error) < Scalar(1))) {
          st = Status::bad_time_step;
          s.field = "dt";
          s.message = "dt too coarse: the run at dt misses the target orbit conditions";
        }
      } else {
        s.field = "dt";
        s.message = to_string(st);
      }
    }
  }
  s.status = st;
  if (sol) *sol = std::move(s);
  return st;
}

}  // namespace sins
