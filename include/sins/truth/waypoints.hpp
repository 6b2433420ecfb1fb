// sins/truth/waypoints.hpp — a smooth path through timed waypoints, with the attitude given or
// derived (velocity-aligned, coordinated turns), as a PoseSpline for truth_from_spline
// (issue 14 item 2; the rules are in docs/own_trajectories.md §4).
//
//  * Path: the interpolating not-a-knot spline of pose_spline.hpp through the waypoint positions,
//    of degree min(5, n − 1): C⁴ for n ≥ 6 waypoints; with 2…5 waypoints the one polynomial of
//    degree n − 1 through them (2: a straight line at constant velocity; 3: constant
//    acceleration). It passes through every waypoint at its time.
//  * Attitude given (q_B_S at the waypoint times): the normalised quaternion spline of
//    pose_spline.hpp, same degree rule.
//  * Attitude derived (air/ground vehicle, body axes forward-right-down): at attitude_rate
//    samples over the span, x_S along the Earth-relative velocity V_rel = V_B − Ω_E×R_B
//    (zero angle of attack and sideslip), z_S along −f⊥ with f⊥ the part of the specific force
//    f_B = A_B − g_B(R_B) normal to x_S, y_S = z_S × x_S. Then the specific force has no lateral
//    component (f·y_S = 0: a coordinated turn, bank from the turn rate and speed) and its normal
//    component points up through the floor, as for a vehicle held by lift or by the ground.
//    The samples are fitted by the attitude spline (so ω_S is its exact derivative). Undefined
//    where |V_rel| < min_speed or f_B is parallel to the velocity (vertical flight, free fall):
//    refused, naming the waypoint segment.
// Double only (the truth is TruthTrajectory<double>); allocates; Status + FitDiagnostic, no exceptions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "sins/flight/gravity.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"
#include "sins/truth/pose_spline.hpp"

namespace sins {

struct WaypointOptions {
  GravityModel<double> gravity{};               ///< for f_B of the derived attitude
  Vec3<double> earth_rate_B{Vec3<double>::Zero()};  ///< Ω_E·spin axis [rad/s] (V_rel); zero: inertial velocity
  double attitude_rate{100.0};                  ///< derived-attitude samples per second [Hz]
  double min_speed{1.0};                        ///< least Earth-relative speed of a derived attitude [m/s]
};

/// The PoseSpline through timed waypoints (header comment). q_B_S == nullptr: derived attitude.
inline Status waypoint_spline(const std::vector<double>& t, const std::vector<Vec3<double>>& R_B,
                              const std::vector<Quat<double>>* q_B_S, const WaypointOptions& opt,
                              PoseSpline<double>* out, FitDiagnostic* diag = nullptr) {
  using detail::fit_fail;
  using FD = FitDiagnostic;
  if (!out) return fit_fail(diag, Status::bad_parameter, FD::npos, "out", "null output");
  if (q_B_S) return fit_pose_spline(t, R_B, *q_B_S, out, diag, 2);
  if (!is_ok(opt.gravity.validate()))
    return fit_fail(diag, Status::bad_parameter, FD::npos, "gravity", "invalid gravity model (j2/wgs84 need a unit spin_axis_B)");
  if (!opt.earth_rate_B.allFinite() || !(opt.earth_rate_B.norm() < 1e-3))
    return fit_fail(diag, Status::bad_parameter, FD::npos, "earth_rate_B", "must be finite and below 1e-3 rad/s");
  if (!(std::isfinite(opt.attitude_rate) && opt.attitude_rate > 0.0))
    return fit_fail(diag, Status::bad_parameter, FD::npos, "attitude_rate", "must be a finite number > 0");
  if (!(std::isfinite(opt.min_speed) && opt.min_speed > 0.0))
    return fit_fail(diag, Status::bad_parameter, FD::npos, "min_speed", "must be a finite number > 0");
  if (R_B.size() != t.size()) return fit_fail(diag, Status::size_mismatch, FD::npos, "R_B", "length differs from t");
  for (std::size_t i = 0; i < R_B.size(); ++i)
    if (R_B[i].allFinite() && !(R_B[i].norm() >= 1e6))
      return fit_fail(diag, Status::bad_parameter, i, "R_B",
                      "within 1000 km of the Earth's centre: R_B is Earth-centred (base frame), not local");
  PoseSpline<double> s;
  Status st = fit_interpolating_quintic<double, 3>(t, R_B, &s.position, diag, "R_B", 2);
  if (st != Status::ok) return st;
  const double t0 = t.front(), span = t.back() - t0;
  const double m_d = std::ceil(span * opt.attitude_rate) + 1.0;
  if (!(m_d <= 5e6 + 1)) return fit_fail(diag, Status::too_large, FD::npos, "attitude_rate", "more than 5e6 attitude samples");
  const std::size_t m = std::max<std::size_t>(6, std::size_t(m_d));
  std::vector<double> ta(m);
  std::vector<Quat<double>> qa(m);
  for (std::size_t j = 0; j < m; ++j) {
    ta[j] = j + 1 == m ? t.back() : t0 + span * double(j) / double(m - 1);
    const std::size_t i = s.position.piece(ta[j]);
    const Vec3<double> R = s.position.derivative(i, ta[j], 0);
    const Vec3<double> v_rel = s.position.derivative(i, ta[j], 1) - opt.earth_rate_B.cross(R);
    const Vec3<double> f = s.position.derivative(i, ta[j], 2) - opt.gravity.acceleration_B(R);
    const double speed = v_rel.norm();
    if (!(speed >= opt.min_speed))
      return fit_fail(diag, Status::bad_parameter, i, "R_B",
                      "Earth-relative speed below min_speed on the segment from this row: the velocity-aligned "
                      "attitude is undefined there (give the attitude)");
    const Vec3<double> x = v_rel / speed;
    const Vec3<double> f_perp = f - f.dot(x) * x;
    if (!(f_perp.norm() > 1e-3 * f.norm() && f_perp.norm() > 1e-6))
      return fit_fail(diag, Status::bad_parameter, i, "R_B",
                      "specific force along the velocity on the segment from this row (vertical flight or free "
                      "fall): the coordinated-turn attitude is undefined there (give the attitude)");
    const Vec3<double> z = -f_perp.normalized();
    Mat3<double> C_B_S;
    C_B_S.col(0) = x;
    C_B_S.col(1) = z.cross(x);
    C_B_S.col(2) = z;
    qa[j] = Quat<double>(C_B_S);
    qa[j].normalize();
  }
  std::vector<Eigen::Matrix<double, 4, 1>> aligned;
  st = align_quaternions(qa, &aligned, diag);
  if (st != Status::ok) return fit_fail(diag, st, FD::npos, "attitude_rate",
                                        "derived attitude turns by more than pi/2 between samples: raise attitude_rate");
  st = fit_interpolating_quintic<double, 4>(ta, aligned, &s.attitude, diag, "q_B_S", 6);
  if (st != Status::ok) return st;
  *out = std::move(s);
  return Status::ok;
}

}  // namespace sins
