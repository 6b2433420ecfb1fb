// Tests of sins/analysis/pad_alignment.hpp and initial_errors.hpp through the Monte Carlo kernel and
// the covariance analysis (docs/alignment.md): the levelling and gyrocompass closed forms, the
// levelling noise, the in-flight cancellation of the level error against the accelerometer bias,
// the init.* terms, the pad-window moments, budget = joint, and the validation contract.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "isa_selection.hpp"
#include "launch_vehicle_fixture.hpp"
#include "sins/analysis/covariance.hpp"
#include "sins/analysis/distributions.hpp"
#include "sins/analysis/error_budget.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "sins/analysis/pad_alignment.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/truth/stationary.hpp"

using sins::Status;
using V3 = sins::Vec3<double>;
using M3 = sins::Mat3<double>;

namespace {

// The default scenario's site without solving its ascent (cheap, also under the sanitizers): the
// pad at rest for 60 s ending at lift-off (R0, q0 = liftoff_attitude), and a 1 s "flight" that
// stays on the pad, starting at the pad's last sample (it is the stationary segment that ends
// 1 s of Earth rotation later). For the closed forms at t = 0; the in-flight cases use the
// solved ascent (default_launch).
struct PadAndFlight {
  sins::TruthTrajectory<double> pad, flight;
};
const PadAndFlight& pad_and_flight() {
  static const PadAndFlight d = [] {
    const sins::LaunchVehicleParams<double> p;
    const V3 W = p.site.earth_rate_B(), R0 = p.site.pad_position_B();
    const sins::Quat<double> q0 = sins::liftoff_attitude<double>();
    PadAndFlight x;
    REQUIRE(sins::stationary_truth(R0, q0, W, p.gravity(), 60.0, 0.005, &x.pad) == Status::ok);
    const sins::Quat<double> rot = sins::quat_from_rotation_vector(V3(W * 1.0));
    REQUIRE(sins::stationary_truth(V3(rot * R0), (rot * q0).normalized(), W, p.gravity(), 1.0, 0.005, &x.flight) ==
            Status::ok);
    return x;
  }();
  return d;
}
const sins::TruthTrajectory<double>& flight1() { return pad_and_flight().flight; }

// The solved default scenario's pad: 60 s of stationary truth ending at its first sample.
const sins::TruthTrajectory<double>& pad60() {
  static const sins::TruthTrajectory<double> pad = [] {
    const auto& lv = sins_test::default_launch();
    REQUIRE(lv.status == Status::ok);
    sins::TruthTrajectory<double> p;
    REQUIRE(sins::stationary_truth(lv.truth.R_B[0], lv.truth.q_B_S[0], lv.params.site.earth_rate_B(),
                                   lv.params.gravity(), 60.0, lv.truth.dt, &p) == Status::ok);
    return p;
  }();
  return pad;
}

// The first n samples of a truth.
sins::TruthTrajectory<double> head(const sins::TruthTrajectory<double>& tr, std::size_t n) {
  sins::TruthTrajectory<double> o;
  o.dt = tr.dt;
  o.t.assign(tr.t.begin(), tr.t.begin() + long(n));
  o.R_B.assign(tr.R_B.begin(), tr.R_B.begin() + long(n));
  o.V_B.assign(tr.V_B.begin(), tr.V_B.begin() + long(n));
  o.q_B_S.assign(tr.q_B_S.begin(), tr.q_B_S.begin() + long(n));
  o.omega_S.assign(tr.omega_S.begin(), tr.omega_S.begin() + long(n));
  o.f_S.assign(tr.f_S.begin(), tr.f_S.begin() + long(n));
  o.euler.assign(tr.euler.begin(), tr.euler.begin() + long(n));
  o.dtheta_S.assign(tr.dtheta_S.begin(), tr.dtheta_S.begin() + long(n - 1));
  o.dv_S.assign(tr.dv_S.begin(), tr.dv_S.begin() + long(n - 1));
  return o;
}

template <class S>
sins::MonteCarloConfig<S> aligned_config(const char* terms, double t_align, sins::AzimuthSource src,
                                         const sins::TruthTrajectory<double>* pad = &pad_and_flight().pad) {
  sins::MonteCarloConfig<S> cfg;
  cfg.runs = 2;
  cfg.seed = 777;
  cfg.threads = 1;
  if (terms) {
    std::string all(terms);
    std::size_t p = 0;
    while (p <= all.size()) {
      const std::size_t q = std::min(all.find(',', p), all.size());
      REQUIRE(cfg.terms.add(all.substr(p, q - p).c_str()) == Status::ok);
      p = q + 1;
    }
  }
  cfg.alignment.enabled = true;
  cfg.alignment.time = t_align;
  cfg.alignment.azimuth = src;
  cfg.alignment.pad = pad;
  return cfg;
}

// Geometry of the pad in B: up û, gravity |f|, north n̂ (horizontal Earth rate), east ê = n̂ × û,
// and the plumb line's latitude L (sin L = û·Ω̂), all from the true pad output (closed forms).
struct PadGeometry {
  M3 C;
  V3 u, n, e, w_B;
  double g, Omega, lat;
};
PadGeometry geometry() {
  const auto& pad = pad_and_flight().pad;
  PadGeometry G;
  G.C = flight1().q_B_S[0].toRotationMatrix();
  const V3 f_B = G.C * pad.f_S.back();
  G.w_B = G.C * pad.omega_S.back();
  G.g = f_B.norm();
  G.u = f_B / G.g;
  G.Omega = G.w_B.norm();
  const V3 wh = G.w_B - G.u.dot(G.w_B) * G.u;
  G.n = wh.normalized();
  G.e = G.n.cross(G.u);
  G.lat = std::asin(G.u.dot(G.w_B) / G.Omega);
  return G;
}

}  // namespace

TEST_CASE("pad aligner: exact without errors, its Jacobians equal the closed forms", "[pad_alignment]") {
  const auto& pad = pad_and_flight().pad;
  const auto& q_lift = flight1().q_B_S[0];
  const PadGeometry G = geometry();
  for (auto src : {sins::AzimuthSource::optical, sins::AzimuthSource::gyrocompass}) {
    sins::PadAligner al;
    REQUIRE(al.configure(pad.f_S.back(), pad.omega_S.back(), q_lift, src) == Status::ok);
    CHECK(al.latitude() == Approx(G.lat).epsilon(1e-12));
    sins::Quat<double> q;
    REQUIRE(al.align(pad.f_S.back(), pad.omega_S.back(), 0.0, &q) == Status::ok);
    // A few dozen double operations on angles of order 1: ≤ 1e-14 rad.
    CHECK(sins::attitude_error_B(q_lift, q).norm() <= 1e-14);
    M3 Jf, Jw;
    V3 ja;
    REQUIRE(al.linearize(&Jf, &Jw, &ja) == Status::ok);
    // Levelling: φ_h = û × (C·δf̄)/g. Gyrocompass: φ_u = tan L·φ_n − ê·C·δω̄/(Ω cos L) (docs/alignment.md
    // §2). Optical: φ_u = δψ (yaw about down, φ about up: the computed frame turned by δψ about
    // the down axis), and no gyro dependence. Central differences: truncation (h/scale)² ≈ 1e-8.
    const M3 level = sins::skew(G.u) * G.C / G.g;
    M3 Jf_exp = level, Jw_exp = M3::Zero();
    V3 ja_exp = G.u;
    if (src == sins::AzimuthSource::gyrocompass) {
      Jf_exp = (M3::Identity() + std::tan(G.lat) * G.u * G.n.transpose()) * level;
      Jw_exp = -G.u * (G.e.transpose() * G.C) / (G.Omega * std::cos(G.lat));
      ja_exp.setZero();
    }
    CHECK((Jf - Jf_exp).norm() <= 1e-6 * Jf_exp.norm());
    if (src == sins::AzimuthSource::gyrocompass) {
      CHECK((Jw - Jw_exp).norm() <= 1e-6 * Jw_exp.norm());
      CHECK(ja.norm() == 0.0);
    } else {
      CHECK(Jw.norm() == 0.0);  // the optical azimuth never reads the gyros
      CHECK((ja - ja_exp).norm() <= 1e-6);
    }
  }
}

TEST_CASE("levelling: accelerometer bias alone tilts the attitude by u x (C b)/g", "[pad_alignment]") {
  // First-order theory; the neglected terms are O(|b|/g) relative: |b| ~ 1e-6 m/s² makes them 1e-7,
  // below the 1e-6 asserted. With the optical azimuth (exact here) the up component is second
  // order, |φ_h|² ~ 1e-14 rad.
  const auto& tr = flight1();
  const PadGeometry G = geometry();
  auto cfg = aligned_config<double>("accel.bias", 10.0, sins::AzimuthSource::optical);
  cfg.imu.accel.bias_sigma.setConstant(1e-6);
  sins::RealizationKernel<double> kernel(tr, cfg);
  for (std::uint64_t r = 0; r < 4; ++r) {
    sins::NavState<double> x0;
    REQUIRE(kernel.start(r, &x0) == Status::ok);
    const V3 b = kernel.accel().turn_on_bias();
    const V3 expected = G.u.cross(G.C * b) / G.g;
    const V3 phi = sins::attitude_error_B(tr.q_B_S[0], x0.q_B_S);
    const V3 phi_h = phi - G.u.dot(phi) * G.u;
    CHECK((phi_h - expected).norm() <= 1e-6 * expected.norm());
    CHECK(std::abs(G.u.dot(phi)) <= 1e-6 * expected.norm());
    // Position and velocity start true; the sensor model has run through the 2000 pad samples.
    CHECK((x0.R_B - tr.R_B[0]).norm() == 0.0);
    CHECK(kernel.accel().samples() == 2000);
  }
}

TEST_CASE("levelling in the float flight build equals the double one to float rounding", "[pad_alignment]") {
  // The paper's accelerometer bias σ_S = 0.06 m/s². The float sensor model rounds each increment
  // Δv ≈ 0.049 m/s to float (relative u_f = 6e-8, the same rounding every sample), so the mean
  // specific force differs by ≤ u_f·|f| and the tilt by ≤ u_f rad per component: bound 2·u_f.
  const auto& tr = flight1();
  auto cd = aligned_config<double>("accel.bias", 10.0, sins::AzimuthSource::optical);
  cd.imu.accel.bias_sigma.setConstant(0.06);
  auto cf = aligned_config<float>("accel.bias", 10.0, sins::AzimuthSource::optical);
  cf.imu.accel.bias_sigma.setConstant(0.06f);
  sins::RealizationKernel<double> kd(tr, cd);
  sins::RealizationKernel<float> kf(tr, cf);
  for (std::uint64_t r = 0; r < 4; ++r) {
    sins::NavState<double> xd, xf;
    REQUIRE(kd.start(r, &xd) == Status::ok);
    REQUIRE(kf.start(r, &xf) == Status::ok);
    const V3 pd = sins::attitude_error_B(tr.q_B_S[0], xd.q_B_S);
    const V3 pf = sins::attitude_error_B(tr.q_B_S[0], xf.q_B_S);
    CHECK(pd.norm() > 1e-3);  // the paper's bias tilts by ~6 mrad
    CHECK((pd - pf).norm() <= 2.0 * 6e-8);
  }
}

TEST_CASE("gyrocompass: an east gyro bias turns the azimuth by eps_E/(Omega cos L)", "[pad_alignment]") {
  // φ = −(ê·C·ε)/(Ω cos L)·û; the north and up components of ε do not enter. First-order theory,
  // neglected terms O(ε/(Ω cos L)) relative: ε ~ 1e-11 rad/s makes them ~2e-7 < 1e-6.
  const auto& tr = flight1();
  const PadGeometry G = geometry();
  auto cfg = aligned_config<double>("gyro.bias", 10.0, sins::AzimuthSource::gyrocompass);
  cfg.imu.gyro.bias_sigma.setConstant(1e-11);
  sins::RealizationKernel<double> kernel(tr, cfg);
  for (std::uint64_t r = 0; r < 4; ++r) {
    sins::NavState<double> x0;
    REQUIRE(kernel.start(r, &x0) == Status::ok);
    const V3 eps_B = G.C * kernel.gyro().turn_on_bias();
    const V3 expected = -(G.e.dot(eps_B) / (G.Omega * std::cos(G.lat))) * G.u;
    const V3 phi = sins::attitude_error_B(tr.q_B_S[0], x0.q_B_S);
    CHECK((phi - expected).norm() <= 1e-6 * expected.norm());
  }
}

TEST_CASE("levelling noise: sigma = sigma_a/(g sqrt(T_align/T0)) (Monte Carlo chi2 band, covariance exact)",
          "[pad_alignment]") {
  // Accelerometer white noise σ_a = 0.0283 m/s² per sample (the paper's), T_align = 10 s = 2000
  // samples: each horizontal base axis i has σ_i = σ_a/(g·√n)·√(1 − u_i²) (φ = û × C·δf̄/g). The
  // RMS over R = 1000 runs (mean 0, dof = R) lies in √(χ²_{p,R}/R) with p = 0.0025, 0.9975 for two
  // checks at family-wise 99 % (Bonferroni). The covariance's φ(0) block is the closed form to
  // the Jacobian's 1e-8.
  const auto& tr = flight1();
  const PadGeometry G = geometry();
  const double sa = 0.0283, T0 = tr.dt;
  const std::size_t n = 2000;
  auto cfg = aligned_config<double>("accel.white_noise", 10.0, sins::AzimuthSource::optical);
  cfg.imu.accel.white_noise_density.setConstant(sa * std::sqrt(T0));
  sins::RealizationKernel<double> kernel(tr, cfg);
  const int R = 1000;
  V3 ss = V3::Zero();
  for (int r = 0; r < R; ++r) {
    sins::NavState<double> x0;
    REQUIRE(kernel.start(std::uint64_t(r), &x0) == Status::ok);
    ss += sins::attitude_error_B(tr.q_B_S[0], x0.q_B_S).cwiseAbs2();
  }
  const double lo = std::sqrt(sins::chi2_quantile(0.0025, R) / R), hi = std::sqrt(sins::chi2_quantile(0.9975, R) / R);
  sins::CovarianceConfig<double> cc;
  cc.terms = cfg.terms;
  cc.output_stride = 100;
  REQUIRE(sins::alignment_model(cfg.alignment, tr, &cc.alignment) == Status::ok);
  sins::CovarianceResult<double> cov;
  REQUIRE(sins::propagate_covariance(tr, cfg.imu, cc, &cov) == Status::ok);
  for (int i : {0, 2}) {  // the horizontal base axes (û ≈ y)
    const double sigma = sa / (G.g * std::sqrt(double(n))) * std::sqrt(1.0 - G.u[i] * G.u[i]);
    const double ratio = std::sqrt(ss[i] / R) / sigma;
    INFO("axis " << i << ": MC rms / closed form = " << ratio << ", band [" << lo << ", " << hi << "]");
    CHECK(ratio >= lo);
    CHECK(ratio <= hi);
    CHECK(cov.sigma_phi_B[0][i] == Approx(sigma).epsilon(1e-6));
  }
}

TEST_CASE("cancellation: the level error cancels the horizontal accelerometer bias at the pad's f",
          "[pad_alignment]") {
  // Bias only, perfect gyros, optical azimuth exact: φ0 = û × C·b/g, and in flight (linear model,
  // docs/alignment.md §5) δV(t) = ∫C·b dτ + (∫f_B dτ) × φ0 (+ the gravity-gradient term, relative
  // ~G·t²/6 ≈ 3e-5 at 10 s, and second-order terms ~|φ0| ~ 1e-4 for |b| = 1e-3 m/s²), against
  // ∫C·b dτ without the alignment. During the vertical rise (t ≤ 10 s) C and the direction of f_B
  // stay put, so the horizontal ratio aligned/perfect is |1 − ⟨|f|⟩_t/g| (⟨|f|⟩_t the time mean of
  // |f_S| over [0, t], g its value on the pad): the bias is cancelled exactly at the pad's specific
  // force and only the thrust's excess over it leaves a residual. Tolerance 2e-3 on both.
  const auto& lv = sins_test::default_launch();
  const PadGeometry G = geometry();  // the same site and lift-off attitude as the solved scenario
  REQUIRE(sins::attitude_error_B(lv.truth.q_B_S[0], flight1().q_B_S[0]).norm() <= 1e-12);
  const auto tr = head(lv.truth, 4001);  // 20 s
  auto on = aligned_config<double>("accel.bias", 10.0, sins::AzimuthSource::optical, &pad60());
  on.imu.accel.bias_sigma.setConstant(1e-3);
  auto off = on;
  off.alignment = sins::AlignmentConfig{};
  sins::RealizationKernel<double> k_on(tr, on), k_off(tr, off);
  const std::size_t n_out = sins::output_count(tr.size(), on.output_stride);
  std::vector<double> e_on(n_out * sins::error_components), e_off(e_on.size());
  for (std::uint64_t r = 0; r < 3; ++r) {
    sins::NavState<double> x0;
    REQUIRE(k_on.start(r, &x0) == Status::ok);
    const V3 b = k_on.accel().turn_on_bias();
    const V3 phi0 = sins::attitude_error_B(tr.q_B_S[0], x0.q_B_S);
    REQUIRE(k_on.flight(x0, e_on.data()) == Status::ok);
    REQUIRE(k_off.run(r, e_off.data()) == Status::ok);
    V3 intCb = V3::Zero(), intf = V3::Zero();
    double int_fnorm = 0.0;
    std::size_t k = 0;
    for (std::size_t j = 1; j < n_out; ++j) {
      for (; k < j * on.output_stride; ++k) {
        const M3 Ck = tr.q_B_S[k].toRotationMatrix();
        intCb += Ck * b * tr.dt;
        intf += Ck * tr.dv_S[k];
        int_fnorm += tr.dv_S[k].norm();
      }
      const double t = tr.t[j * on.output_stride];
      const V3 dv_on(&e_on[j * sins::error_components + 3]), dv_off(&e_off[j * sins::error_components + 3]);
      const V3 pred_on = intCb + intf.cross(phi0);
      auto h = [&](const V3& v) { return V3(v - G.u.dot(v) * G.u); };
      INFO("run " << r << " t = " << t);
      CHECK((h(dv_on) - h(pred_on)).norm() <= 2e-3 * h(pred_on).norm());
      CHECK((h(dv_off) - h(intCb)).norm() <= 2e-3 * h(intCb).norm());
      if (t <= 10.0 + 1e-9) {
        const double ratio = h(dv_on).norm() / h(dv_off).norm();
        const double predicted = std::abs(1.0 - int_fnorm / t / G.g);
        INFO("ratio aligned/perfect = " << ratio << ", predicted |1 - <|f|>/g| = " << predicted);
        CHECK(ratio == Approx(predicted).epsilon(2e-3));
      }
    }
  }
}

TEST_CASE("init.velocity alone: dR = dV0 t without gravity, covariance sigma_v0 t", "[pad_alignment]") {
  // Free space at rest (f = 0, C = I, no gravity in the SINS or the covariance): δR(t) = δV0·t
  // exactly per realization (round-off of R ~ 6.4e6 m over 1000 steps: ≲ 1e-6 m), and the per-axis
  // RMS over 1000 runs within its χ² band (dof 1000, Bonferroni over 3 axes, family-wise 99 %).
  sins::TruthTrajectory<double> tr;
  tr.dt = 0.01;
  const std::size_t n = 1001;
  for (std::size_t k = 0; k < n; ++k) {
    tr.t.push_back(double(k) * tr.dt);
    tr.R_B.emplace_back(0.0, 6.4e6, 0.0);
    tr.V_B.push_back(V3::Zero());
    tr.q_B_S.push_back(sins::Quat<double>::Identity());
    tr.omega_S.push_back(V3::Zero());
    tr.f_S.push_back(V3::Zero());
    tr.euler.push_back({});
    if (k + 1 < n) {
      tr.dtheta_S.push_back(V3::Zero());
      tr.dv_S.push_back(V3::Zero());
    }
  }
  sins::MonteCarloConfig<double> cfg;
  cfg.runs = 1000;
  cfg.seed = 99;
  cfg.threads = 2;
  cfg.output_stride = 100;
  cfg.mechanization.gravity_on = false;
  REQUIRE(cfg.terms.add("init.velocity") == Status::ok);
  cfg.init.velocity_sigma_B = V3(0.1, 0.2, 0.3);
  {
    sins::RealizationKernel<double> kernel(tr, cfg);
    std::vector<double> e(sins::output_count(n, 100) * sins::error_components);
    REQUIRE(kernel.run(5, e.data()) == Status::ok);
    const V3 dv0(&e[3]);
    CHECK(dv0.cwiseQuotient(cfg.init.velocity_sigma_B).norm() > 0.0);
    for (std::size_t j = 0; j < 11; ++j)
      CHECK((V3(&e[j * sins::error_components]) - dv0 * tr.t[j * 100]).norm() <= 1e-5);
  }
  sins::MonteCarloOutput out;
  REQUIRE(sins::run_monte_carlo(tr, cfg, out) == Status::ok);
  sins::CovarianceConfig<double> cc;
  cc.terms = cfg.terms;
  cc.output_stride = 100;
  cc.gravity_gradient = false;
  cc.init = cfg.init;
  sins::CovarianceResult<double> cov;
  REQUIRE(sins::propagate_covariance(tr, cfg.imu, cc, &cov) == Status::ok);
  const double R = 1000, lo = std::sqrt(sins::chi2_quantile(0.01 / 6, R) / R),
               hi = std::sqrt(sins::chi2_quantile(1 - 0.01 / 6, R) / R);
  for (std::size_t j = 1; j < cov.size(); ++j)
    for (int i = 0; i < 3; ++i) {
      const double sigma = cfg.init.velocity_sigma_B[i] * cov.t[j];
      CHECK(cov.sigma_R_B[j][i] == Approx(sigma).epsilon(1e-12));
      CHECK(cov.sigma_V_B[j][i] == Approx(cfg.init.velocity_sigma_B[i]).epsilon(1e-12));
      if (j == cov.size() - 1) {
        const double mu = out.moments.mean[j * sins::error_components + i];
        const double rms = std::sqrt(mu * mu + out.moments.m2[j * sins::error_components + i] / R);
        INFO("axis " << i << " MC rms / sigma_v0 t = " << rms / sigma);
        CHECK(rms / sigma >= lo);
        CHECK(rms / sigma <= hi);
      }
    }
}

TEST_CASE("pad window moments of random walk and Gauss-Markov states: closed forms", "[pad_alignment]") {
  // Random walk (a = 1, p0 = 0): Var(s) = n·q, Cov(s, Σ) = q·n(n+1)/2, Var(Σ) = q·n(n+1)(2n+1)/6.
  // Stationary AR(1) (p0 = q/(1 − a²)): Var(s) = p, Cov(s, Σ) = p(1 − aⁿ)/(1 − a),
  // Var(Σ) = p·[n(1 + a)/(1 − a) − 2a(1 − aⁿ)/(1 − a)²]. n·u accumulation: ≤ 1e-10 relative.
  const std::size_t n = 12000;
  const double q = 3.7e-12, dn = double(n);
  const auto rw = sins::detail::pad_markov_moments(1.0, q, 0.0, n);
  CHECK(rw.p_ss == Approx(dn * q).epsilon(1e-10));
  CHECK(rw.p_sS == Approx(q * dn * (dn + 1) / 2).epsilon(1e-10));
  CHECK(rw.p_SS == Approx(q * dn * (dn + 1) * (2 * dn + 1) / 6).epsilon(1e-10));
  const double a = std::exp(-0.005 / 30.0), p = 2.0e-10, qa = p * (1 - a * a);
  const auto gm = sins::detail::pad_markov_moments(a, qa, p, n);
  const double an = std::pow(a, dn);
  CHECK(gm.p_ss == Approx(p).epsilon(1e-10));
  CHECK(gm.p_sS == Approx(p * (1 - an) / (1 - a)).epsilon(1e-9));
  CHECK(gm.p_SS == Approx(p * (dn * (1 + a) / (1 - a) - 2 * a * (1 - an) / ((1 - a) * (1 - a)))).epsilon(1e-9));
}

TEST_CASE("with alignment and init terms, the RSS of single-term budgets equals the joint covariance",
          "[pad_alignment]") {
  // Two implementations of the initial blocks and their propagation (joint augmented state vs one
  // propagator per term): they agree to round-off (1e-9 relative) if both are right. On the 1 s
  // pad "flight" (f ≠ 0, gravity gradient on): the initial blocks are what differs between the two.
  const auto& tr = flight1();
  for (auto src : {sins::AzimuthSource::optical, sins::AzimuthSource::gyrocompass}) {
    sins::AlignmentConfig ac;
    ac.enabled = true;
    ac.time = 20.0;
    ac.azimuth = src;
    ac.azimuth_sigma = 1e-4;
    ac.pad = &pad_and_flight().pad;
    sins::CovarianceConfig<double> cc;
    cc.terms = sins::TermMask{};
    cc.output_stride = 50;
    for (const char* t : {"gyro.bias", "gyro.white_noise", "gyro.random_walk", "gyro.bias_instability",
                          "gyro.scale_factor", "accel.bias", "accel.white_noise", "accel.random_walk",
                          "accel.bias_instability", "accel.misalignment", "init.attitude", "init.velocity",
                          "init.position"})
      REQUIRE(cc.terms.add(t) == Status::ok);
    if (src == sins::AzimuthSource::optical) REQUIRE(cc.terms.add("init.azimuth") == Status::ok);
    REQUIRE(sins::alignment_model(ac, tr, &cc.alignment) == Status::ok);
    cc.init.attitude_sigma_B = V3(1e-4, 2e-4, 3e-4);
    cc.init.velocity_sigma_B = V3(0.1, 0.2, 0.05);
    cc.init.position_sigma_B = V3(3, 1, 2);
    sins::ImuErrorParams<double> imu{sins::gyro_oius1000mm<double>(0.005), sins::accel_ce1940<double>(0.005)};
    imu.gyro.bias_instability_sigma.setConstant(1e-6);
    imu.gyro.bias_instability_time = 100;
    imu.accel.bias_instability_sigma.setConstant(1e-3);
    imu.accel.bias_instability_time = 50;
    imu.gyro.scale_factor_sigma.setConstant(1e-4);
    imu.gyro.scale_factor = V3(1e-4, -2e-4, 3e-4);
    imu.accel.misalignment_sigma = 1e-4;
    sins::CovarianceResult<double> joint;
    sins::ErrorBudget<double> budget;
    REQUIRE(sins::propagate_covariance(tr, imu, cc, &joint) == Status::ok);
    REQUIRE(sins::error_budget(tr, imu, cc, &budget) == Status::ok);
    REQUIRE(budget.terms.size() == (src == sins::AzimuthSource::optical ? 14u : 13u));
    for (std::size_t j = 0; j < joint.size(); ++j) {
      CHECK((budget.total.sigma_R_B[j] - joint.sigma_R_B[j]).norm() <= 1e-9 * joint.sigma_R_B[j].norm());
      CHECK((budget.total.sigma_V_B[j] - joint.sigma_V_B[j]).norm() <= 1e-9 * joint.sigma_V_B[j].norm());
      CHECK((budget.total.sigma_phi_B[j] - joint.sigma_phi_B[j]).norm() <= 1e-9 * joint.sigma_phi_B[j].norm());
      CHECK((budget.total.mean_phi_B[j] - joint.mean_phi_B[j]).norm() <= 1e-9 * joint.mean_phi_B[j].norm());
    }
  }
}

TEST_CASE("bad alignment and init input: a status naming the field, nothing written", "[pad_alignment]") {
  const auto& tr = flight1();
  const auto& pad = pad_and_flight().pad;
  auto cfg = aligned_config<double>("accel.bias", 10.0, sins::AzimuthSource::optical);
  const char* what = nullptr;
  auto expect = [&](const sins::MonteCarloConfig<double>& c, const char* prefix) {
    CHECK(sins::validate(tr, c, &what) == Status::bad_parameter);
    INFO("what = " << what);
    CHECK(std::string(what).rfind(prefix, 0) == 0);
    sins::MonteCarloOutput out;
    out.first_run = 4242;
    CHECK(sins::run_monte_carlo(tr, c, out) == Status::bad_parameter);
    CHECK(out.first_run == 4242);
    sins::CovarianceConfig<double> cc;
    sins::AlignmentModel<double> m;
    m.samples = 77;
    if (std::string(prefix).rfind("alignment", 0) == 0) {
      CHECK(sins::alignment_model(c.alignment, tr, &m, &what) == Status::bad_parameter);
      CHECK(std::string(what).rfind(prefix, 0) == 0);
      CHECK(m.samples == 77);
    }
  };
  CHECK(sins::validate(tr, cfg, &what) == Status::ok);
  auto c = cfg;
  c.alignment.time = 0.0;
  expect(c, "alignment.time (must be > 0)");
  c.alignment.time = -5.0;
  expect(c, "alignment.time (must be > 0)");
  c.alignment.time = 10.0025;
  expect(c, "alignment.time (must be a whole number");
  c.alignment.time = 61.0;
  expect(c, "alignment.pad (shorter");
  c = cfg;
  c.alignment.azimuth_sigma = -1e-4;
  expect(c, "alignment.azimuth_sigma");
  c = cfg;
  sins::TruthTrajectory<double> turning = pad;
  for (std::size_t k = 0; k < turning.size() - 1000; ++k) turning.omega_S[k].z() += 1e-6;  // turning before the last 5 s
  c.alignment.pad = &turning;
  expect(c, "alignment.pad (not stationary");
  sins::TruthTrajectory<double> moved = pad;
  for (std::size_t k = 0; k < moved.size() - 1000; ++k) moved.f_S[k].x() += 0.5;  // moving before the last 5 s
  c = cfg;
  c.alignment.pad = &moved;
  expect(c, "alignment.pad (not stationary");
  sins::TruthTrajectory<double> other = pad;
  for (auto& R : other.R_B) R.x() += 10.0;
  c.alignment.pad = &other;
  expect(c, "alignment.pad (must end at the flight's first sample)");
  c = cfg;
  c.alignment.pad = nullptr;
  expect(c, "alignment.pad (missing)");
  c = cfg;
  c.init.velocity_sigma_B.y() = -0.1;
  expect(c, "init.velocity_sigma_B");
  c = cfg;
  c.init.attitude_sigma_B.x() = std::nan("");
  expect(c, "init.attitude_sigma_B");
  c = cfg;
  REQUIRE(c.terms.add("init.azimuth") == Status::ok);
  c.alignment.azimuth = sins::AzimuthSource::gyrocompass;
  expect(c, "terms (init.azimuth needs");
  c.alignment.enabled = false;
  expect(c, "terms (init.azimuth needs");
  // The covariance: the same fields.
  sins::CovarianceConfig<double> cc;
  cc.init.position_sigma_B.z() = -1.0;
  CHECK(cc.validate(&what) == Status::bad_parameter);
  CHECK(std::string(what) == "init.position_sigma_B");
  sins::TermMask m;
  CHECK(m.add("init.nonsense") == Status::bad_parameter);
  CHECK(m.add("init.velocity") == Status::ok);
  CHECK(m.has(sins::InitKind::velocity));
  CHECK(m.sensor_terms().empty());
}

// The lane kernel (monte_carlo_lanes.hpp) starts each lane with RealizationKernel::start(), which
// runs the pad alignment and the init.* draws, and then continues the sensor models' streams in
// lanes: with alignment and initial errors on, every lane path must still give the scalar
// kernel's bits (a lane that restarted a stream, skipped the alignment's draws or lost the initial
// errors would differ).
TEMPLATE_TEST_CASE("pad alignment and init terms: every lane path gives the scalar kernel's bits",
                   "[pad_alignment][lanes][isa_path]", float, double) {
  using S = TestType;
  REQUIRE(!sins_test::lane_paths().empty());  // ctest: --isa names one path (isa_selection.hpp)
  for (auto src : {sins::AzimuthSource::optical, sins::AzimuthSource::gyrocompass}) {
    auto cfg = aligned_config<S>("gyro.bias,gyro.white_noise,gyro.random_walk,accel.bias,accel.white_noise,"
                                 "init.attitude,init.velocity,init.position",
                                 10.0, src);
    if (src == sins::AzimuthSource::optical) {
      REQUIRE(cfg.terms.add("init.azimuth") == Status::ok);
      cfg.alignment.azimuth_sigma = 1e-4;
    }
    cfg.runs = 13;  // not a multiple of the lane width
    cfg.output_stride = 20;
    cfg.imu.gyro.bias_sigma.setConstant(S(1e-9));
    cfg.imu.gyro.white_noise_density.setConstant(S(1e-7));
    cfg.imu.gyro.rate_random_walk.setConstant(S(1e-8));
    cfg.imu.accel.bias_sigma.setConstant(S(1e-3));
    cfg.imu.accel.white_noise_density.setConstant(S(1e-4));
    cfg.init.attitude_sigma_B = V3(1e-4, 2e-4, 3e-4);
    cfg.init.velocity_sigma_B = V3(0.1, 0.2, 0.3);
    cfg.init.position_sigma_B = V3(1.0, 2.0, 3.0);
    const std::size_t n_out = sins::output_count(flight1().size(), cfg.output_stride);
    auto run = [&](sins::IsaPath isa, sins::IsaPath* ran) {
      auto c = cfg;
      c.isa = isa;
      std::vector<double> curves(c.runs * n_out * sins::error_components, 0.0);
      sins::MonteCarloOutput out;
      const char* what = "";
      REQUIRE(sins::run_monte_carlo(flight1(), c, out, curves.data(), {}, &what) == Status::ok);
      *ran = out.isa;
      curves.insert(curves.end(), out.moments.mean.begin(), out.moments.mean.end());
      curves.insert(curves.end(), out.moments.m2.begin(), out.moments.m2.end());
      return curves;
    };
    sins::IsaPath ran = sins::IsaPath::automatic;
    const std::vector<double> ref = run(sins::IsaPath::scalar, &ran);
    for (sins::IsaPath p : sins_test::lane_paths()) {
      const std::vector<double> c = run(p, &ran);
      INFO(sins::to_string(p) << (src == sins::AzimuthSource::optical ? ", optical" : ", gyrocompass"));
      CHECK(ran == p);
      REQUIRE(c.size() == ref.size());
      CHECK(std::memcmp(c.data(), ref.data(), c.size() * sizeof(double)) == 0);
    }
  }
}
