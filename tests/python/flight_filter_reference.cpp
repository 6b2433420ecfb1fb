// tests/python/flight_filter_reference.cpp — the offline reference of the aided flight loop's
// bit-identity test (tests/python/test_hil.py): sins::ErrorStateFilter<double> run on decoded
// increments and fixes that the test has already decoded and scheduled. It knows no frame, socket,
// fault policy or stream order; the test tells it after which step each fix is applied.
//
// Input (argv[1], little-endian float64 records): t0, q_B_S w x y z, V_B, R_B (11); site lat, lon,
// azimuth [rad], epoch [s] (4); gyro σ_S, N, K (3); accel σ_S, N, K (3); σ0 of δR, δV, φ (3);
// χ² gate scale (1); every (1); n steps (1); m fixes (1); then n × (Δθ_S (3), Δv_S (3), dt);
// then m × (after step k, t, r_E (3), v_E (3), σ_r NED (3), σ_v NED (3), has_position, has_velocity).
// Output (stdout, %.17g): "nav k t R_B V_B q_B_S" and "cov k Pxx Pxy Pxz Pyy Pyz Pzz" after every
// `every`-th step (the fixes of step k applied first), "gnss i <Status>" per fix.
#include <cstdio>
#include <vector>

#include <sins/flight.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  std::FILE* in = std::fopen(argv[1], "rb");
  if (in == nullptr) return 2;
  std::vector<double> d;
  double x;
  while (std::fread(&x, sizeof x, 1, in) == 1) d.push_back(x);
  std::fclose(in);
  const double* h = d.data();
  sins::NavState<double> x0;
  x0.t = h[0];
  x0.q_B_S = sins::Quat<double>(h[1], h[2], h[3], h[4]);
  x0.V_B = sins::Vec3<double>(h[5], h[6], h[7]);
  x0.R_B = sins::Vec3<double>(h[8], h[9], h[10]);
  sins::ErrorStateFilterConfig<double> c;
  c.frame = sins::BaseFrame<double>::at_site(h[11], h[12], h[13], h[14]);
  c.imu.gyro.bias_sigma.setConstant(h[15]);
  c.imu.gyro.white_noise_density.setConstant(h[16]);
  c.imu.gyro.rate_random_walk.setConstant(h[17]);
  c.imu.accel.bias_sigma.setConstant(h[18]);
  c.imu.accel.white_noise_density.setConstant(h[19]);
  c.imu.accel.rate_random_walk.setConstant(h[20]);
  c.sigma_position_B.setConstant(h[21]);
  c.sigma_velocity_B.setConstant(h[22]);
  c.sigma_attitude_B.setConstant(h[23]);
  for (double& g : c.chi2_gate) g *= h[24];
  const long every = long(h[25]), n = long(h[26]), m = long(h[27]);
  const double* steps = h + 28;
  const double* fixes = steps + 7 * n;
  static sins::ErrorStateFilter<double> f;
  if (f.configure(c) != sins::Status::ok || f.initialize(x0) != sins::Status::ok) return 3;
  long j = 0;
  for (long k = 0; k < n; ++k) {
    const double* s = steps + 7 * k;
    if (f.step_increment(sins::Vec3<double>(s[0], s[1], s[2]), sins::Vec3<double>(s[3], s[4], s[5]), s[6]) !=
        sins::Status::ok)
      return 4;
    for (; j < m && long(fixes[16 * j]) == k; ++j) {
      const double* q = fixes + 16 * j;
      sins::GnssFix<double> fx;
      fx.t = q[1];
      fx.r_E = sins::Vec3<double>(q[2], q[3], q[4]);
      fx.v_E = sins::Vec3<double>(q[5], q[6], q[7]);
      fx.sigma_r_ned = sins::Vec3<double>(q[8], q[9], q[10]);
      fx.sigma_v_ned = sins::Vec3<double>(q[11], q[12], q[13]);
      fx.has_position = q[14] != 0.0;
      fx.has_velocity = q[15] != 0.0;
      std::printf("gnss %ld %s\n", j, sins::to_string(f.update_gnss(fx)));
    }
    if ((k + 1) % every == 0) {
      const sins::NavState<double>& s1 = f.state();
      std::printf("nav %ld %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k, s1.t, s1.R_B.x(),
                  s1.R_B.y(), s1.R_B.z(), s1.V_B.x(), s1.V_B.y(), s1.V_B.z(), s1.q_B_S.w(), s1.q_B_S.x(),
                  s1.q_B_S.y(), s1.q_B_S.z());
      const auto& P = f.covariance();
      std::printf("cov %ld %.17g %.17g %.17g %.17g %.17g %.17g\n", k, P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2),
                  P(2, 2));
    }
  }
  return 0;
}
