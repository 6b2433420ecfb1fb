// Tests of sins/flight/earth_frames.hpp, alignment.hpp and the geodetic launch site
// (truth/launch_site.hpp) against closed forms and kinematics.
#include <catch2/catch.hpp>

#include <cmath>

#include "sins/flight/alignment.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/truth/launch_site.hpp"
#include "test_tolerances.hpp"

using sins::Vec3;
using sins::Mat3;
using sins::Quat;

namespace {
using sins_test::kPi;
constexpr double kDeg = kPi / 180;
}  // namespace

TEMPLATE_TEST_CASE("NED axes in ECEF: closed forms and orthonormality", "[earth_frames]", float, double) {
  using S = TestType;
  const S tol = sins_test::ulps(S(16));
  // At (0, 0): north = +z_E, east = +y_E, down = −x_E.
  Mat3<S> C = sins::ecef_from_ned_matrix(S(0), S(0));
  Mat3<S> expect;
  expect << S(0), S(0), S(-1), S(0), S(1), S(0), S(1), S(0), S(0);
  CHECK((C - expect).norm() <= tol);
  // At the north pole, λ = 0: north = −x_E, east = +y_E, down = −z_E.
  C = sins::ecef_from_ned_matrix(S(kPi / 2), S(0));
  expect << S(0), S(0), S(0), S(0), S(1), S(0), S(1), S(0), S(0);
  expect.col(0) << S(-1), S(0), S(0);
  expect.col(2) << S(0), S(0), S(-1);
  CHECK((C - expect).norm() <= tol);
  for (int lat = -90; lat <= 90; lat += 30)
    for (int lon = -180; lon < 180; lon += 60) {
      C = sins::ecef_from_ned_matrix(S(lat * kDeg), S(lon * kDeg));
      CHECK((C.transpose() * C - Mat3<S>::Identity()).norm() <= tol);
      CHECK(std::abs(C.determinant() - S(1)) <= tol);
      // Down is the ellipsoid normal: parallel to the gradient of x²/a² + y²/a² + z²/b² at the point.
      const Vec3<S> r = sins::ecef_from_geodetic<S>({S(lat * kDeg), S(lon * kDeg), S(0)});
      const S a = sins::Wgs84<S>::a(), b = sins::Wgs84<S>::b();
      const Vec3<S> normal = Vec3<S>(r.x() / (a * a), r.y() / (a * a), r.z() / (b * b)).normalized();
      CHECK((C.col(2) + normal).norm() <= S(64) * sins_test::ulps(S(1)));
    }
}

TEMPLATE_TEST_CASE("roll/pitch/yaw <-> quaternion, z-y-x NED to body", "[earth_frames]", float, double) {
  using S = TestType;
  const S tol = sins_test::ulps(S(64));
  // Yaw 90°: the nose (body x) points east; pitch 30°: nose 30° above the horizon (NED z up is −).
  Quat<S> q = sins::quat_from_rpy<S>({S(0), S(0), S(kPi / 2)});
  CHECK((q * Vec3<S>(1, 0, 0) - Vec3<S>(0, 1, 0)).norm() <= tol);
  q = sins::quat_from_rpy<S>({S(0), S(30 * kDeg), S(0)});
  CHECK((q * Vec3<S>(1, 0, 0) - Vec3<S>(S(std::cos(30 * kDeg)), S(0), S(-0.5))).norm() <= tol);
  // Roll 90° (right wing down): body y points down.
  q = sins::quat_from_rpy<S>({S(kPi / 2), S(0), S(0)});
  CHECK((q * Vec3<S>(0, 1, 0) - Vec3<S>(0, 0, 1)).norm() <= tol);
  for (double r : {-170.0, -30.0, 0.0, 45.0, 179.0})
    for (double p : {-80.0, -10.0, 0.0, 60.0, 85.0})  // float's gimbal-lock band starts at 88.9° (euler.hpp)
      for (double y : {-179.0, -90.0, 0.0, 10.0, 135.0}) {
        const sins::RollPitchYaw<S> a{S(r * kDeg), S(p * kDeg), S(y * kDeg)};
        const auto b = sins::rpy_from_quat(sins::quat_from_rpy(a));
        // Near |pitch| = 85° roll and yaw lose a factor 1/cos(pitch) ≈ 11 of precision.
        const S t = S(4096) * sins_test::ulps(S(1));
        CHECK(std::abs(b.roll - a.roll) <= t);
        CHECK(std::abs(b.pitch - a.pitch) <= t);
        CHECK(std::abs(b.yaw - a.yaw) <= t);
      }
}

TEMPLATE_TEST_CASE("base frame: axes, spin axis, Earth rotation and Earth <-> base states", "[earth_frames]", float,
                   double) {
  using S = TestType;
  const bool dbl = sizeof(S) == 8;
  const S lat = S(51.5 * kDeg), lon = S(-0.12 * kDeg), az = S(63 * kDeg);
  const sins::BaseFrame<S> B = sins::BaseFrame<S>::at_site(lat, lon, az);
  // The same axes as the launch site's closed form u_B = (cos φ cos A, sin φ, −cos φ sin A).
  const sins::LaunchSite<S> site = sins::LaunchSite<S>::from_geodetic(lat, lon, S(0), az);
  CHECK((B.spin_axis_B() - site.spin_axis_B()).norm() <= sins_test::ulps(S(16)));
  CHECK(site.base_frame().C_B_E0.isApprox(B.C_B_E0));
  // B's y is the geodetic up: C_B_E0 · (−d) = ŷ.
  const Mat3<S> C_E_N = sins::ecef_from_ned_matrix(lat, lon);
  CHECK((B.C_B_E0 * (-C_E_N.col(2)) - Vec3<S>(0, 1, 0)).norm() <= sins_test::ulps(S(16)));
  // Geodetic pad: the closed form (r_n cos A, r_u, −r_n sin A) equals C_B_E0 · r_E(φ, λ, h).
  const sins::LaunchSite<S> pad = sins::LaunchSite<S>::from_geodetic(lat, lon, S(120), az);
  const Vec3<S> r_E = sins::ecef_from_geodetic<S>({lat, lon, S(120)});
  const S pos_tol = dbl ? S(1e-8) : S(8) * sins_test::ulps(S(1)) * S(6.4e6);
  CHECK((pad.pad_position_B() - B.R_B_from_ecef(r_E, S(0))).norm() <= pos_tol);
  // A point fixed on the Earth turns about the spin axis at Ω: dR_B/dt = Ω u_B × R_B.
  if (dbl) {
    const double h = 1.0, t = 1000.0;
    const Vec3<S> dR = (B.R_B_from_ecef(r_E, S(t + h)) - B.R_B_from_ecef(r_E, S(t - h))) / S(2 * h);
    const Vec3<S> expect = B.earth_rate_B().cross(B.R_B_from_ecef(r_E, S(t)));
    // Central-difference truncation Ω²h²/6·|V| ≈ 4e-7 m/s·… ≪ 1e-6 m/s; round-off eps·R/h ≈ 1.4e-9 m/s.
    CHECK((dR - expect).norm() < S(1e-6));
  }
  // Earth state → base → Earth round trip, and the stationary case V_B = Ω × R_B (|V| = Ω·p).
  const S t = S(3600);
  sins::EarthState<S> e;
  e.position = {lat, lon, S(250)};
  e.v_ned = Vec3<S>(S(12), S(-30), S(0.5));
  e.rpy = {S(0.1), S(-0.2), S(2.5)};
  Vec3<S> R, V;
  Quat<S> q;
  sins::base_from_earth(B, e, t, &R, &V, &q);
  const auto e2 = sins::earth_from_base(B, R, V, q, t);
  const S ang = dbl ? S(1e-12) : S(64) * sins_test::ulps(S(1));
  CHECK(std::abs(e2.position.lat - e.position.lat) <= ang);
  CHECK(std::abs(e2.position.lon - e.position.lon) <= ang);
  CHECK(std::abs(e2.position.height - e.position.height) <= (dbl ? S(1e-6) : S(4)));
  // Velocity: |V_B| ≈ 350 m/s carries ulp(350) per operation; float ≈ 3e-5·few.
  CHECK((e2.v_ned - e.v_ned).norm() <= (dbl ? S(1e-10) : S(1e-3)));
  CHECK(std::abs(e2.rpy.roll - e.rpy.roll) <= 4 * ang);
  CHECK(std::abs(e2.rpy.pitch - e.rpy.pitch) <= 4 * ang);
  CHECK(std::abs(e2.rpy.yaw - e.rpy.yaw) <= 4 * ang);
  e.v_ned.setZero();
  sins::base_from_earth(B, e, t, &R, &V, &q);
  const Vec3<S> rE = sins::ecef_from_geodetic(e.position);
  const S p = std::hypot(rE.x(), rE.y());
  CHECK(std::abs(V.norm() - sins::Constants<S>::earth_rate() * p) <= (dbl ? S(1e-10) : S(1e-3)));
  CHECK(std::abs(V.dot(B.spin_axis_B())) <= (dbl ? S(1e-10) : S(1e-3)));
}

TEST_CASE("static alignment: levelling and gyrocompass from exact stationary signals", "[alignment]") {
  for (double lat_deg : {-60.0, 0.0, 30.0, 55.0})
    for (double yaw_deg : {-150.0, 0.0, 40.0, 100.0}) {
      // On the ellipsoid (h = 0): above it the normal plumb line curves away from the ellipsoid
      // normal by ≈ (h/a)·f·sin 2φ (1.5e-7 rad at 300 m), and levelling follows the plumb line.
      const sins::Geodetic<double> p{lat_deg * kDeg, 0.4, 0.0};
      const sins::RollPitchYaw<double> a{3 * kDeg, -7 * kDeg, yaw_deg * kDeg};
      const Quat<double> q_N_S = sins::quat_from_rpy(a);
      const double W = sins::Constants<double>::earth_rate();
      const Vec3<double> w_N(W * std::cos(p.lat), 0, -W * std::sin(p.lat));
      const Vec3<double> f_S = q_N_S.conjugate() * sins::stationary_specific_force_ned(p);
      const Vec3<double> w_S = q_N_S.conjugate() * w_N;
      sins::StaticAlignment<double> out;
      REQUIRE(sins::static_alignment(f_S, w_S, p, static_cast<const double*>(nullptr), &out) == sins::Status::ok);
      INFO("lat " << lat_deg << " yaw " << yaw_deg);
      // Levelling assumes f_N vertical; the normal gravity's deflection from the ellipsoid normal
      // is below 1e-8 rad (test_gravity), so roll/pitch agree to 1e-8 rad; heading from the
      // Earth rate to round-off of Ω·cos φ ≈ 6e-5 rad/s: 1e-10 rad.
      CHECK(std::abs(out.rpy.roll - a.roll) < 1e-8);
      CHECK(std::abs(out.rpy.pitch - a.pitch) < 1e-8);
      CHECK(std::abs(std::remainder(out.rpy.yaw - a.yaw, 2 * kPi)) < 1e-7);
      CHECK(out.yaw_from_gyrocompass);
      CHECK(std::abs(out.accel_bias_vertical) < 1e-12);
      CHECK(out.gyro_bias_S.norm() < 1e-11);  // heading to 1e-7 rad × Ω: 7e-12 rad/s
      // A vertical accelerometer bias and a gyro bias with a known heading come back.
      const Vec3<double> down_S = q_N_S.conjugate() * Vec3<double>(0, 0, 1);
      const Vec3<double> gb(1e-6, -2e-6, 3e-6);
      const double yaw = a.yaw;
      REQUIRE(sins::static_alignment(Vec3<double>(f_S - 0.01 * down_S), Vec3<double>(w_S + gb), p, &yaw, &out) ==
              sins::Status::ok);
      CHECK(std::abs(out.accel_bias_vertical - 0.01) < 1e-12);
      CHECK((out.gyro_bias_S - gb).norm() < 1e-11);  // attitude to 1e-8 rad × |ω| 7e-5 rad/s
    }
  sins::StaticAlignment<double> out;
  const Vec3<double> f(0, 0, -9.8), w(1e-5, 0, 0);
  CHECK(sins::static_alignment<double>(f, w, {89.5 * kDeg, 0, 0}, nullptr, &out) == sins::Status::bad_parameter);
  CHECK(sins::static_alignment<double>(Vec3<double>::Zero(), w, {0, 0, 0}, nullptr, &out) ==
        sins::Status::bad_parameter);
}
