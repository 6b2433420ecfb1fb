// sins/analysis/closed_loop.hpp — the closed-loop ascent: guidance and the attitude loop fly the
// NAVIGATED state, each realization its own truth (docs/closed_loop.md §2–§3).
//
// Realization r (streams keyed by (seed, r, …) as in monte_carlo.hpp, so any thread count gives the
// same bits):
//   1. the sensor errors of cfg.imu masked by cfg.terms (the free-inertial Monte Carlo's draws),
//      the init.* errors of the navigation's initial state, and the vehicle dispersions (below);
//   2. the truth vehicle (launch_vehicle.hpp) with the open-loop solution's programme up to the
//      guidance's engagement, then the guidance's steering (flight/ascent_guidance.hpp); its
//      attitude loop drives the navigated attitude onto the command (command rotation
//      E = q_B_S ∘ q̂_B_S*, held per sample); the engine is cut off when the navigated energy
//      reaches the target's (G4), at t_c inside a sample (an event no RK4 step straddles), or at
//      burnout;
//   3. the SINS (mechanization.hpp) on the corrupted increments of that truth, sample by sample,
//      feeding the guidance every `guidance_cycle` and the cutoff test every update interval;
//   4. recorded at the first navigation update at or after t_c (the vehicle coasting): the true
//      orbit's injection elements (injection.hpp), the navigated minus true elements, t_c, the
//      propellant left, the navigation errors δR_B, δV_B, and the guidance's counters.
// With guide_on_truth the guidance and the attitude loop take the true state instead (the
// closed loop of a perfect navigation: the reference the navigation's effect is measured from).
//
// Vehicle dispersions (1σ; each stage's thrust and I_sp independent; streams SensorId::vehicle):
//   thrust T_i → T_i(1 + σ_T n), I_sp,i → I_sp,i(1 + σ_I n): the mass flows change with them, the
//     propellant loads do not — stage 1 burns over its fixed timeline (a residual, or a shortfall,
//     leaves with its dry mass), stage 2 until the guidance cuts it off or it burns out;
//   payload m_pl → m_pl + σ_m n;  lift-off attitude q_B_S(0) → q(σ_q n) ∘ q_B_S(0) (rotation in B;
//     the navigation starts aligned to it: only the vehicle is disturbed).
// Propellant reserve: the closed-loop vehicle carries stage-2 propellant for `reserve_time` s of
// nominal burn beyond t_f and a payload lighter by that mass, so its nominal mass history is the
// open-loop vehicle's; the margin recorded is the stage-2 propellant left at cutoff [kg].
//
// The per-realization path allocates nothing and throws nothing (fixed-size state, the caller's
// record buffers); the study's threads, blocks and fixed-tree reduction are run_monte_carlo's.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sins/analysis/error_terms.hpp"
#include "sins/analysis/initial_errors.hpp"
#include "sins/analysis/injection.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "sins/flight/ascent_guidance.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/imu/random.hpp"
#include "sins/imu/sensor_model.hpp"
#include "sins/truth/launch_vehicle.hpp"

namespace sins {

/// 1σ vehicle dispersions (header comment); 0 = off.
struct VehicleDispersions {
  double thrust{0};            ///< relative σ of each stage's thrust [-]
  double isp{0};               ///< relative σ of each stage's specific impulse [-]
  double payload_mass{0};      ///< σ of the payload mass [kg]
  double liftoff_attitude{0};  ///< σ per base axis of the lift-off attitude [rad]

  Status validate(const char** what = nullptr) const noexcept {
    auto fail = [&](const char* name) {
      if (what) *what = name;
      return Status::bad_parameter;
    };
    auto ok = [](double v, double hi) { return std::isfinite(v) && v >= 0.0 && v <= hi; };
    if (!ok(thrust, 0.2)) return fail("dispersions.thrust");
    if (!ok(isp, 0.2)) return fail("dispersions.isp");
    if (!ok(payload_mass, 1e4)) return fail("dispersions.payload_mass");
    if (!ok(liftoff_attitude, 0.2)) return fail("dispersions.liftoff_attitude");
    if (what) *what = "";
    return Status::ok;
  }
  bool any() const noexcept { return thrust > 0.0 || isp > 0.0 || payload_mass > 0.0 || liftoff_attitude > 0.0; }
};

template <class Scalar>
struct ClosedLoopConfig {
  LaunchVehicleParams<double> vehicle{};     ///< the scenario (as solved)
  LaunchVehicleSolution<double> solution{};  ///< solve_launch's: programme to engagement, payload
  double dt{0.01};            ///< IMU sample period [s]; cutoff_time/dt an integer
  int substeps{1};            ///< RK4 steps of the truth per sample
  /// Stage-2 propellant reserve in seconds of nominal burn [s]: 10 s = 330 kg, 3.8σ of the
  /// margin's spread under the six paper terms and the four vehicle terms together (σ 88 kg
  /// measured over 100 realizations, docs/closed_loop.md §5; 5 s left 3 of them burnt out).
  double reserve_time{10.0};
  double guidance_cycle{1.0}; ///< [s], a multiple of coning_samples·dt
  double terminal_time{2.0};  ///< steering frozen within this of the predicted cutoff [s]
  int predictor_steps{40};
  int iterations{1};          ///< Newton steps per guidance cycle
  bool guide_on_truth{false}; ///< guidance and attitude loop on the true state (header comment)
  EquatorFrame<double> equator{};  ///< frame of the recorded elements (injection.hpp)
  // --- errors ---
  ImuErrorParams<Scalar> imu{};
  TermMask terms{};
  InitialErrorParams<double> init{};
  VehicleDispersions dispersions{};
  MechanizationConfig<Scalar> mechanization{};
  // --- study ---
  std::uint64_t runs{30};
  std::uint64_t seed{1};
  unsigned threads{0};
  std::size_t block_size{4};
  std::size_t first_block{0}, end_block{0};
  double trajectory_every{0.0};  ///< [s] between the envelope samples (altitude, speed); 0 = none
  /// The nominal run's largest accepted miss of the target's perigee and apogee heights [m]
  /// (measured 2.3 m at dt = 0.02 s on the default scenario, docs/closed_loop.md §1).
  double nominal_tolerance{50.0};

  /// Samples of the envelope record: t = 0, every, 2·every, … ≤ t_f + reserve_time (0 if none).
  std::size_t trajectory_count() const noexcept {
    if (!(trajectory_every > 0.0)) return 0;
    return std::size_t(std::floor((vehicle.cutoff_time + reserve_time) / trajectory_every + 1e-9)) + 1;
  }
};

/// Values recorded per realization (a row of ClosedLoopOutput::records).
enum ClosedLoopRecord : int {
  cl_true_elements = 0,        ///< 14: the true orbit's elements (InjectionElement order)
  cl_nav_minus_true = 14,      ///< 14: navigated − true elements
  cl_cutoff_time = 28,         ///< t_c [s]
  cl_propellant_margin = 29,   ///< stage-2 propellant left at cutoff [kg]
  cl_nav_dR = 30,              ///< 3: δR_B = R̂ − R at the record time [m]
  cl_nav_dV = 33,              ///< 3: δV_B [m/s]
  cl_burnout = 36,             ///< 1 if stage 2 burnt out before the guidance's cutoff
  cl_stalled_cycles = 37,      ///< guidance cycles that kept the previous steering
  cl_record_time = 38,         ///< the time of the recorded state [s]
  cl_thrust_dispersion = 39,   ///< 2: the drawn relative thrust errors of stage 1, stage 2 [-]
  cl_isp_dispersion = 41,      ///< 2: relative I_sp errors of stage 1, stage 2 [-]
  cl_payload_dispersion = 43,  ///< payload mass error [kg]
  cl_attitude_dispersion = 44, ///< 3: lift-off attitude rotation vector (in B) [rad]
  cl_record_width = 47
};
static_assert(cl_nav_minus_true == cl_true_elements + int(kInjectionElementCount) &&
                  cl_cutoff_time == cl_nav_minus_true + int(kInjectionElementCount),
              "record layout: the element blocks");

/// Result of a closed-loop study (or chunk).
struct ClosedLoopOutput {
  /// The nominal closed loop (exact sensors, no dispersions, guided on the navigation): the
  /// reference of the injection errors, checked before any realization runs (run_closed_loop).
  std::vector<double> nominal;
  std::vector<double> nominal_trajectory;  ///< its envelope samples (trajectory_count × 2)
  ErrorMoments moments;              ///< of the records (one "output time", cl_record_width values)
  std::vector<double> records;       ///< runs × cl_record_width, realization order
  std::vector<double> trajectories;  ///< runs × trajectory_count × 2: altitude [m], inertial speed [m/s]
  std::uint64_t first_run{0};
  Status status{Status::ok};
};

namespace detail {

inline Vec3<double> vehicle_normals(std::uint64_t seed, std::uint64_t realization, ErrorTerm term) noexcept {
  NormalStream s(StreamKey{seed, realization, SensorId::vehicle, term});
  double a = 0.0, b = 0.0, c = 0.0;
  s.next3<double>(a, b, c);
  return Vec3<double>(a, b, c);
}

}  // namespace detail

/// The guidance of a closed-loop study: the scenario's target (circular, or inserted at perigee),
/// the navigation's gravity, the nominal stage 2's exhaust velocity, the study's cycle settings.
template <class Scalar>
AscentGuidanceConfig<double> closed_loop_guidance(const ClosedLoopConfig<Scalar>& cfg) noexcept {
  AscentGuidanceConfig<double> g;
  const LaunchVehicleParams<double>& p = cfg.vehicle;
  g.gravity = cfg.mechanization.gravity;
  g.perigee_radius = Constants<double>::earth_radius() + p.target_altitude;
  g.apogee_radius = p.circular_target() ? g.perigee_radius : Constants<double>::earth_radius() + p.target_apogee_altitude;
  g.exhaust_velocity = p.stage2.isp * Constants<double>::g0();
  g.cycle = cfg.guidance_cycle;
  g.terminal_time = cfg.terminal_time;
  g.predictor_steps = cfg.predictor_steps;
  g.iterations = cfg.iterations;
  return g;
}

/// Configuration-time validation of a closed-loop study; `what` names the field.
template <class Scalar>
Status validate(const ClosedLoopConfig<Scalar>& cfg, const char** what) {
  auto fail = [&](Status s, const char* name) {
    if (what) *what = name;
    return s;
  };
  const char* field = "";
  if (!is_ok(cfg.vehicle.validate(&field))) return fail(Status::bad_parameter, field);
  if (!is_ok(cfg.solution.status)) return fail(Status::bad_parameter, "solution (not a converged solve_launch)");
  if (detail::sample_count(cfg.vehicle.cutoff_time, cfg.dt) < 2) return fail(Status::bad_time_step, "dt");
  if (!(cfg.substeps >= 1 && cfg.substeps <= 64)) return fail(Status::bad_parameter, "substeps");
  if (!(std::isfinite(cfg.reserve_time) && cfg.reserve_time > 0.0 && cfg.reserve_time < cfg.vehicle.cutoff_time))
    return fail(Status::bad_parameter, "reserve_time");
  if (!is_ok(cfg.mechanization.validate())) return fail(Status::bad_parameter, "mechanization");
  const double n_cycle = cfg.guidance_cycle / cfg.dt;
  const double N = double(cfg.mechanization.coning_samples);
  if (!(std::isfinite(n_cycle) && n_cycle >= N && std::abs(n_cycle - std::round(n_cycle)) < 1e-6 &&
        std::fmod(std::round(n_cycle), N) == 0.0))
    return fail(Status::bad_parameter, "guidance_cycle (a multiple of coning_samples·dt)");
  if (!(cfg.dt <= double(cfg.mechanization.max_dt))) return fail(Status::bad_time_step, "dt");
  if (!(cfg.runs >= 1)) return fail(Status::bad_parameter, "runs");
  if (cfg.block_size < 1) return fail(Status::bad_parameter, "block_size");
  const std::size_t n_blocks = std::size_t((cfg.runs + cfg.block_size - 1) / cfg.block_size);
  const std::size_t end = cfg.end_block == 0 ? n_blocks : cfg.end_block;
  if (cfg.first_block >= end || end > n_blocks) return fail(Status::bad_parameter, "first_block/end_block");
  if (!(cfg.trajectory_every >= 0.0 && std::isfinite(cfg.trajectory_every) &&
        (cfg.trajectory_every == 0.0 || cfg.trajectory_every >= cfg.dt)))
    return fail(Status::bad_parameter, "trajectory_every");
  if (!is_ok(cfg.imu.validate(&field))) return fail(Status::bad_parameter, field);
  if (!is_ok(cfg.init.validate(&field))) return fail(Status::bad_parameter, field);
  if (cfg.terms.has(InitKind::azimuth)) return fail(Status::bad_parameter, "terms (init.azimuth needs the pad alignment)");
  if (!is_ok(cfg.dispersions.validate(&field))) return fail(Status::bad_parameter, field);
  if (!is_ok(cfg.equator.validate())) return fail(Status::bad_parameter, "equator");
  if (!(std::isfinite(cfg.nominal_tolerance) && cfg.nominal_tolerance > 0.0))
    return fail(Status::bad_parameter, "nominal_tolerance");
  if (!is_ok(closed_loop_guidance(cfg).validate(&field))) return fail(Status::bad_parameter, field);
  if (what) *what = "";
  return Status::ok;
}

/// One closed-loop realization at a time (the kernel of run_closed_loop; also usable alone).
template <class Scalar>
class ClosedLoopKernel {
 public:
  using NavScalar = nav_scalar_t<Scalar>;
  using Model = detail::LaunchVehicleModel<double>;

  explicit ClosedLoopKernel(const ClosedLoopConfig<Scalar>& cfg) noexcept : cfg_(cfg), mech_(cfg.mechanization) {
    const ImuErrorParams<Scalar> p = masked(cfg.imu, cfg.terms);
    ok_ = is_ok(gyro_.configure(p.gyro, Scalar(cfg.dt))) && is_ok(accel_.configure(p.accel, Scalar(cfg.dt)));
    gyro_on_ = !gyro_.is_zero();
    accel_on_ = !accel_.is_zero();
    ok_ = ok_ && is_ok(guidance_.configure(closed_loop_guidance(cfg)));
    ok_ = ok_ && detail::sample_count(cfg.vehicle.cutoff_time, cfg.dt) >= 2;
    cycle_samples_ = std::size_t(std::llround(cfg.guidance_cycle / cfg.dt));
    n_traj_ = cfg.trajectory_count();
    traj_stride_ = n_traj_ ? std::size_t(std::llround(cfg.trajectory_every / cfg.dt)) : 0;
  }

  /// Realization r into record[cl_record_width] and, if given, trajectory[trajectory_count × 2].
  Status run(std::uint64_t r, double* record, double* trajectory = nullptr) noexcept {
    if (!ok_) return Status::bad_parameter;
    const ClosedLoopConfig<Scalar>& c = cfg_;
    const LaunchVehicleParams<double>& nominal = c.vehicle;
    // 1. The vehicle of realization r.
    LaunchVehicleParams<double> p = nominal;
    double payload = c.solution.payload_mass;
    Quat<double> q0 = liftoff_attitude<double>();
    Vec3<double> d_thrust = Vec3<double>::Zero(), d_isp = Vec3<double>::Zero(), d_att = Vec3<double>::Zero();
    double d_payload = 0.0;
    if (c.dispersions.thrust > 0.0) {
      d_thrust = c.dispersions.thrust * detail::vehicle_normals(c.seed, r, ErrorTerm::vehicle_thrust);
      p.stage1.thrust *= 1.0 + d_thrust[0];
      p.stage2.thrust *= 1.0 + d_thrust[1];
    }
    if (c.dispersions.isp > 0.0) {
      d_isp = c.dispersions.isp * detail::vehicle_normals(c.seed, r, ErrorTerm::vehicle_isp);
      p.stage1.isp *= 1.0 + d_isp[0];
      p.stage2.isp *= 1.0 + d_isp[1];
    }
    if (c.dispersions.payload_mass > 0.0) {
      d_payload = c.dispersions.payload_mass * detail::vehicle_normals(c.seed, r, ErrorTerm::vehicle_mass)[0];
      payload += d_payload;
    }
    if (c.dispersions.liftoff_attitude > 0.0) {
      d_att = c.dispersions.liftoff_attitude * detail::vehicle_normals(c.seed, r, ErrorTerm::vehicle_attitude);
      q0 = (quat_from_rotation_vector<double>(d_att) * q0).normalized();
    }
    // The loads stay the nominal ones (header comment): stage 1's residual leaves with its dry
    // mass, stage 2's load is the model's ṁ2'·(burn to t_f) plus what the payload term absorbs.
    p.stage1.dry_mass += nominal.stage1_propellant() - p.stage1_propellant();
    payload += nominal.stage2_propellant() - p.stage2_propellant();
    const double reserve = nominal.stage2_mass_flow() * c.reserve_time;  // [kg]
    const double load2 = nominal.stage2_propellant() + reserve;
    const double t_burnout = p.stage2_full_thrust_time() - 0.5 * p.stage2_thrust_rise + load2 / p.stage2_mass_flow();
    Model model(p, c.solution.pitch_at_staging, c.solution.steering_rate, payload);
    model.enable_closed_loop(t_burnout);
    model.set_initial_attitude(q0);

    // 2. Sensors, navigation, guidance.
    gyro_.start_run(c.seed, r, SensorId::gyro);
    accel_.start_run(c.seed, r, SensorId::accel);
    Model::State x = model.initial_state();
    NavState<NavScalar> x0;
    x0.t = NavScalar(0);
    x0.q_B_S = Model::quat(x).template cast<NavScalar>();
    x0.V_B = x.template segment<3>(3).template cast<NavScalar>();
    x0.R_B = x.template segment<3>(0).template cast<NavScalar>();
    apply_initial_errors(c.init, c.terms, c.seed, r, &x0);
    Status s = mech_.initialize(x0);
    if (!is_ok(s)) return s;
    const double t_f = nominal.cutoff_time;
    LinearTangentSteering<double> open_loop{nominal.stage2_ignition_time(), std::tan(c.solution.pitch_at_staging),
                                            c.solution.steering_rate};
    s = guidance_.start(open_loop, t_f);
    if (!is_ok(s)) return s;

    const double dt = c.dt;
    const double h_max = dt / double(c.substeps);
    const double engage = p.stage2_full_thrust_time() + c.guidance_cycle;  // one full-thrust cycle measured
    const int N = c.mechanization.coning_samples;
    Vec3<double> dv_cycle = Vec3<double>::Zero();  // measured Δv_S summed over the guidance cycle
    Vec3<double> dv_update = Vec3<double>::Zero(); // … and over the navigation update interval
    bool cut = false, engaged = false;
    double offset_sum = 0.0;
    int offset_n = 0;
    std::size_t traj_j = 0;
    auto sample_trajectory = [&](std::size_t k) {
      if (trajectory && traj_stride_ && k % traj_stride_ == 0 && traj_j < n_traj_) {
        trajectory[2 * traj_j] = model.altitude(x.template segment<3>(0));
        trajectory[2 * traj_j + 1] = x.template segment<3>(3).norm();
        ++traj_j;
      }
    };
    sample_trajectory(0);
    const std::size_t k_max = std::size_t(std::ceil((t_burnout + 2.0 * c.guidance_cycle) / dt)) + 1;
    std::size_t k = 0;
    for (; k < k_max; ++k) {
      const double ta = double(k) * dt, tb = double(k + 1) * dt;
      const Vec3<double> R_true = x.template segment<3>(0), V_true = x.template segment<3>(3);
      const Quat<double> q_true = Model::quat(x).normalized();
      if (!c.guide_on_truth) {
        const Quat<double> q_hat = mech_.state().q_B_S.template cast<double>();
        model.set_command_rotation((q_true * q_hat.conjugate()).normalized());
      }
      // Navigation update boundary: cutoff test for the next interval (N samples).
      if (engaged && !cut && k % std::size_t(N) == 0) {
        const NavState<double> xn = mech_.state().template cast<double>();
        const Vec3<double> R = c.guide_on_truth ? R_true : xn.R_B;
        const Vec3<double> V = c.guide_on_truth ? V_true : xn.V_B;
        const Quat<double> q = c.guide_on_truth ? q_true : xn.q_B_S;
        // The interval's mean specific force is its midpoint value; brought to ta as (G3) grows it.
        const Vec3<double> f_mean = q * (dv_update / (double(N) * dt));
        const double fm = f_mean.norm();
        const Vec3<double> f_B =
            fm > 0.0 ? Vec3<double>(f_mean * (thrust_acceleration_now(fm, double(N) * dt,
                                                                      guidance_.config().exhaust_velocity) / fm))
                     : f_mean;
        double t_c = 0.0;
        if (guidance_.cutoff_in(ta, double(N) * dt, R, V, f_B, &t_c)) {
          model.set_cutoff(t_c);
          cut = true;
        }
      }
      if (k % std::size_t(N) == 0) {
        dv_update.setZero();
        // The thrust axis' pitch offset from the command, as the flight computer sees it (its
        // navigated attitude) — averaged over the guidance cycle for the predictor (G3).
        const Quat<double> q = c.guide_on_truth ? q_true : Quat<double>(mech_.state().q_B_S.template cast<double>());
        const Vec3<double> x_axis = q * Vec3<double>::UnitX();
        const double commanded = engaged ? guidance_.steering().at(ta).pitch : std::atan(open_loop.tangent(ta));
        offset_sum += std::atan2(x_axis.y(), x_axis.x()) - commanded;
        ++offset_n;
      }
      x.template tail<6>().setZero();
      model.advance(ta, tb, h_max, x);
      if (!x.allFinite() || !(model.altitude(x.template segment<3>(0)) > -1000.0)) return Status::non_finite_result;
      Vec3<Scalar> dth = x.template segment<3>(16).template cast<Scalar>();
      Vec3<Scalar> dvs = x.template segment<3>(19).template cast<Scalar>();
      const Vec3<double> dv_true = x.template segment<3>(19);
      if (gyro_on_) dth = gyro_.corrupt_increment(dth, dvs);  // dvs: the true Δv (G·Δv)
      if (accel_on_) dvs = accel_.corrupt_increment(dvs);
      s = mech_.step_increment(dth, dvs, NavScalar(dt));
      if (!is_ok(s)) return s;
      const Vec3<double> dv_meas = c.guide_on_truth ? dv_true : dvs.template cast<double>();
      dv_cycle += dv_meas;
      dv_update += dv_meas;
      sample_trajectory(k + 1);
      // Guidance cycle at tb (a navigation update boundary: the cycle is a multiple of N samples).
      if ((k + 1) % cycle_samples_ == 0) {
        if (!cut && tb >= engage - 1e-9) {
          engaged = true;
          const NavState<double> xn = mech_.state().template cast<double>();
          const Vec3<double> R = c.guide_on_truth ? Vec3<double>(x.template segment<3>(0)) : xn.R_B;
          const Vec3<double> V = c.guide_on_truth ? Vec3<double>(x.template segment<3>(3)) : xn.V_B;
          const double a_mean = dv_cycle.norm() / c.guidance_cycle;
          const double a_now = thrust_acceleration_now(a_mean, c.guidance_cycle, guidance_.config().exhaust_velocity);
          s = guidance_.update(tb, R, V, a_now, offset_n ? offset_sum / double(offset_n) : 0.0);
          if (!is_ok(s)) return s;
          model.set_steering(guidance_.steering());
        }
        dv_cycle.setZero();
        offset_sum = 0.0;
        offset_n = 0;
      }
      // Burnout without a guided cutoff: the engine stopped at the model's event.
      if (!cut && tb >= model.cutoff_event()) cut = true;
      if (cut && tb >= model.cutoff_event() && (k + 1) % std::size_t(N) == 0) break;
    }
    if (k == k_max) return Status::non_finite_result;  // never reached (bounded by burnout)
    // 4. Record at tb = (k + 1)·dt.
    const double t_rec = double(k + 1) * dt;
    const Vec3<double> R = x.template segment<3>(0), V = x.template segment<3>(3);
    const NavState<double> xn = mech_.state().template cast<double>();
    const InjectionVector<double> el = injection_elements(R, V, c.equator);
    const InjectionVector<double> el_nav = injection_elements(xn.R_B, xn.V_B, c.equator);
    for (int i = 0; i < int(kInjectionElementCount); ++i) {
      record[cl_true_elements + i] = el[i];
      record[cl_nav_minus_true + i] = el_nav[i] - el[i];
    }
    const double t_c = model.cutoff_event();
    record[cl_cutoff_time] = t_c;
    record[cl_propellant_margin] = p.stage2_mass_flow() * (t_burnout - t_c);
    for (int i = 0; i < 3; ++i) {
      record[cl_nav_dR + i] = xn.R_B[i] - R[i];
      record[cl_nav_dV + i] = xn.V_B[i] - V[i];
    }
    record[cl_burnout] = t_c >= t_burnout ? 1.0 : 0.0;
    record[cl_stalled_cycles] = double(guidance_.counters().stalled);
    record[cl_record_time] = t_rec;
    for (int i = 0; i < 2; ++i) {
      record[cl_thrust_dispersion + i] = d_thrust[i];
      record[cl_isp_dispersion + i] = d_isp[i];
    }
    record[cl_payload_dispersion] = d_payload;
    for (int i = 0; i < 3; ++i) record[cl_attitude_dispersion + i] = d_att[i];
    if (trajectory)  // the coast after the record time: the last value held
      for (; traj_j < n_traj_; ++traj_j) {
        trajectory[2 * traj_j] = model.altitude(R);
        trajectory[2 * traj_j + 1] = V.norm();
      }
    return Status::ok;
  }

  const AscentGuidance<double>& guidance() const noexcept { return guidance_; }

 private:
  const ClosedLoopConfig<Scalar> cfg_;  // a copy: the kernel outlives no caller's temporary
  Mechanization<Scalar> mech_;
  SensorErrorModel<Scalar> gyro_, accel_;
  AscentGuidance<double> guidance_{};
  bool ok_{false}, gyro_on_{false}, accel_on_{false};
  std::size_t cycle_samples_{1}, n_traj_{0}, traj_stride_{0};
};

/// The closed-loop study: realizations of blocks [first_block, end_block) on cfg.threads threads,
/// their records' moments along run_monte_carlo's fixed tree (bit-identical for any thread count),
/// every record and envelope in out. Progress, cancellation and failures as run_monte_carlo.
template <class Scalar>
Status run_closed_loop(const ClosedLoopConfig<Scalar>& cfg, ClosedLoopOutput& out, const ProgressFn& progress = {},
                       const char** what = nullptr) {
  const Status v = validate(cfg, what);
  if (!is_ok(v)) return v;
  // The nominal closed loop first: a guidance that cannot fly the scenario is refused here,
  // naming it, before the study starts.
  std::vector<double> nominal(static_cast<std::size_t>(cl_record_width), 0.0);
  std::vector<double> nominal_trajectory(cfg.trajectory_count() * 2, 0.0);
  {
    ClosedLoopConfig<Scalar> n = cfg;
    n.terms = TermMask{};
    n.dispersions = VehicleDispersions{};
    n.guide_on_truth = false;
    ClosedLoopKernel<Scalar> k(n);
    const Status s = k.run(0, nominal.data(), nominal_trajectory.empty() ? nullptr : nominal_trajectory.data());
    auto refuse = [&](const char* why) {
      if (what) *what = why;
      return Status::bad_parameter;
    };
    if (!is_ok(s)) return refuse("guidance (the nominal closed loop failed: the vehicle fell back or went non-finite)");
    if (nominal[cl_burnout] != 0.0)
      return refuse("guidance (the nominal closed loop burns out before reaching the target energy: raise reserve_time)");
    const double r_e = Constants<double>::earth_radius();
    const double hp = nominal[cl_true_elements + int(InjectionElement::h_perigee)];
    const double ha = nominal[cl_true_elements + int(InjectionElement::h_apogee)];
    const double hp_target = k.guidance().config().perigee_radius - r_e;
    const double ha_target = k.guidance().config().apogee_radius - r_e;
    if (!(std::abs(hp - hp_target) <= cfg.nominal_tolerance && std::abs(ha - ha_target) <= cfg.nominal_tolerance))
      return refuse("guidance (the nominal closed loop misses the target perigee/apogee heights by more than "
                    "nominal_tolerance)");
  }
  // The engine's bookkeeping: one "output time" (a 1-sample truth at stride 1).
  MonteCarloConfig<Scalar> mc;
  mc.runs = cfg.runs;
  mc.seed = cfg.seed;
  mc.threads = cfg.threads;
  mc.block_size = cfg.block_size;
  mc.first_block = cfg.first_block;
  mc.end_block = cfg.end_block;
  mc.output_stride = 1;
  TruthTrajectory<double> one;
  one.resize(1);
  const std::uint64_t run0 = std::uint64_t(cfg.first_block) * cfg.block_size;
  const std::uint64_t run1 = std::min<std::uint64_t>(cfg.runs, std::uint64_t(mc.chunk_end()) * cfg.block_size);
  const std::size_t n_traj = cfg.trajectory_count();
  std::vector<double> records(std::size_t(run1 - run0) * std::size_t(cl_record_width));
  std::vector<double> traj(std::size_t(run1 - run0) * n_traj * 2);
  struct Kernel {
    ClosedLoopKernel<Scalar> k;
    std::uint64_t run0;
    double* records;
    double* traj;
    std::size_t n_traj;
    Status run(std::uint64_t r, double* rec) noexcept {
      const Status s = k.run(r, rec, n_traj ? traj + (r - run0) * n_traj * 2 : nullptr);
      if (is_ok(s)) std::copy(rec, rec + cl_record_width, records + (r - run0) * std::size_t(cl_record_width));
      return s;
    }
  };
  ErrorMoments root;
  const Status s = detail::monte_carlo_engine<Scalar, false>(
      one, mc, IsaPath::scalar, cl_record_width,
      [&] { return Kernel{ClosedLoopKernel<Scalar>(cfg), run0, records.data(), traj.data(), n_traj}; }, &root,
      nullptr, progress, what, {});
  if (!is_ok(s)) return s;
  out.nominal = std::move(nominal);
  out.nominal_trajectory = std::move(nominal_trajectory);
  out.moments = std::move(root);
  out.records = std::move(records);
  out.trajectories = std::move(traj);
  out.first_run = run0;
  out.status = Status::ok;
  return Status::ok;
}

}  // namespace sins
