// Tests of sins/truth/stationary.hpp: the pad at rest on the rotating Earth.
#include <catch2/catch.hpp>

#include <cmath>

#include "sins/truth/launch_vehicle.hpp"
#include "sins/truth/stationary.hpp"

using sins::Status;

TEST_CASE("stationary truth: Earth-fixed pad, constant body rate and specific force", "[stationary]") {
  const sins::LaunchVehicleParams<double> p;
  const sins::PadImuTruth<double> pad = sins::pad_imu_truth(p);
  const sins::Vec3<double> W = p.site.earth_rate_B(), R0 = p.site.pad_position_B();
  sins::TruthTrajectory<double> tr;
  REQUIRE(sins::stationary_truth(R0, pad.q_B_S, W, p.gravity(), 60.0, 0.005, &tr) == Status::ok);
  REQUIRE(tr.consistent());
  REQUIRE(tr.size() == 12001);
  CHECK(tr.t.front() == Approx(-60.0).epsilon(1e-12));
  CHECK(tr.t.back() == 0.0);
  // Ends at the lift-off state exactly (rotation by angle 0).
  CHECK((tr.R_B.back() - R0).norm() == 0.0);
  CHECK((tr.V_B.back() - p.site.pad_velocity_B()).norm() <= 1e-12);
  // 60 s earlier the pad was Ω·60 s = 4.4e-3 rad back along its circle: |R| unchanged, the angle
  // about the spin axis equals Ω·60 s (closed form; round-off ~1e-16 rad).
  const sins::Vec3<double> u = W.normalized();
  const sins::Vec3<double> a = R0 - u.dot(R0) * u, b = tr.R_B.front() - u.dot(tr.R_B.front()) * u;
  CHECK(std::atan2(b.cross(a).dot(u), a.dot(b)) == Approx(W.norm() * 60.0).epsilon(1e-10));
  // The body rate and specific force equal pad_imu_truth (the launch model's pad) at every sample
  // (f constant to round-off: central gravity is symmetric about the spin axis).
  for (std::size_t k = 0; k < tr.size(); k += 1000) {
    CHECK((tr.omega_S[k] - pad.omega_S).norm() <= 1e-18);
    CHECK((tr.f_S[k] - pad.f_S).norm() <= 1e-12);
  }
  CHECK((tr.dtheta_S[5] - pad.omega_S * 0.005).norm() <= 1e-20);
  CHECK((tr.dv_S[5] - pad.f_S * 0.005).norm() <= 1e-13);
}

TEST_CASE("stationary truth: bad input names the field and leaves the output alone", "[stationary]") {
  const sins::LaunchVehicleParams<double> p;
  const sins::PadImuTruth<double> pad = sins::pad_imu_truth(p);
  sins::TruthTrajectory<double> tr;
  tr.dt = 123.0;
  const char* what = nullptr;
  const auto R0 = p.site.pad_position_B();
  const auto W = p.site.earth_rate_B();
  CHECK(sins::stationary_truth(R0, pad.q_B_S, W, p.gravity(), 60.0, 0.0, &tr, &what) == Status::bad_parameter);
  CHECK(std::string(what) == "dt");
  CHECK(sins::stationary_truth(R0, pad.q_B_S, W, p.gravity(), -1.0, 0.005, &tr, &what) == Status::bad_parameter);
  CHECK(std::string(what) == "duration");
  CHECK(sins::stationary_truth(R0, pad.q_B_S, W, p.gravity(), 60.0025, 0.005, &tr, &what) == Status::bad_parameter);
  CHECK(std::string(what).rfind("duration (must be a whole number", 0) == 0);
  CHECK(sins::stationary_truth(R0, sins::Quat<double>(2, 0, 0, 0), W, p.gravity(), 60.0, 0.005, &tr, &what) ==
        Status::bad_parameter);
  CHECK(std::string(what) == "q0_B_S");
  CHECK(tr.dt == 123.0);
  CHECK(tr.size() == 0);
}

TEST_CASE("TruthTrajectory::resize: n point samples, n − 1 increments, bytes_for's count", "[stationary]") {
  // The one sizing member the three truth generators share (stationary, launch vehicle, poses):
  // a swapped n / n − 1 or a forgotten array fails consistent() or the byte count below.
  sins::TruthTrajectory<float> tr;
  tr.resize(7);
  CHECK(tr.consistent());
  CHECK(tr.size() == 7);
  CHECK(tr.euler.size() == 7);
  CHECK((tr.dtheta_S.size() == 6 && tr.dv_S.size() == 6));
  // bytes_for(n) counts every array at its length: the same sum from the sizes themselves.
  const auto bytes = [](const auto& v) { return double(v.size() * sizeof(v[0])); };
  const double sum = bytes(tr.t) + bytes(tr.R_B) + bytes(tr.V_B) + bytes(tr.q_B_S) + bytes(tr.omega_S) +
                     bytes(tr.f_S) + bytes(tr.euler) + bytes(tr.dtheta_S) + bytes(tr.dv_S);
  CHECK(double(sins::TruthTrajectory<float>::bytes_for(7.0f)) == sum);
  tr.resize(0);  // no samples: every array empty (no n − 1 wrap-around)
  CHECK((tr.size() == 0 && tr.dtheta_S.empty() && tr.dv_S.empty()));
}
