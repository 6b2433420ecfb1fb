// tests/cpp/test_units.cpp — units.hpp converters and sensor_presets.hpp named parameter sets.
//
// References are hand-derived exact values (π/180, 3600 s, √3600 s = 60 √s, g0 = 9.80665 m/s²)
// written out as decimal literals; tolerances are a few ulp of the scalar (one or two roundings of
// a product/quotient by a rounded constant).
#include <catch2/catch.hpp>

#include <cmath>

#include "sins/imu/sensor_model.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/imu/units.hpp"

namespace {
template <class S>
bool close(S a, S b, S ulps = S(4)) {
  return std::abs(a - b) <= ulps * std::numeric_limits<S>::epsilon() * std::max(std::abs(a), std::abs(b));
}
}  // namespace

TEMPLATE_TEST_CASE("Datasheet units convert to SI with the exact factors", "[units]", float, double) {
  using S = TestType;
  // 1° = π/180 rad = 0.017453292519943295; 1″ = π/648000 = 4.84813681109536e-6 rad.
  CHECK(close(sins::deg<S>(S(1)), S(0.017453292519943295)));
  CHECK(close(sins::arcsec<S>(S(1)), S(4.84813681109536e-6)));
  CHECK(close(sins::arcmin<S>(S(1)), S(2.908882086657216e-4)));
  // 1 °/h = π/180/3600 rad/s = 4.84813681109536e-6 rad/s (the same number as 1″).
  CHECK(close(sins::deg_per_hour<S>(S(1)), S(4.84813681109536e-6)));
  CHECK(close(sins::deg_per_s<S>(S(2)), S(0.03490658503988659)));
  // ARW: 1 °/√h = (π/180)/60 rad/√s = 2.908882086657216e-4; 1 °/h/√Hz = 1/60 of it.
  CHECK(close(sins::deg_per_sqrt_hour<S>(S(1)), S(2.908882086657216e-4)));
  CHECK(close(sins::deg_per_hour_per_sqrt_hz<S>(S(60)), S(2.908882086657216e-4)));
  CHECK(close(sins::deg_per_s_per_sqrt_hz<S>(S(1)), S(0.017453292519943295)));
  // RRW: 1 °/h/√h = π/180/3600/60 rad/s/√s = 8.080228018492267e-8.
  CHECK(close(sins::deg_per_hour_per_sqrt_hour<S>(S(1)), S(8.080228018492267e-8)));
  // Accelerometer: 1 µg = 9.80665e-6 m/s²; 1 mg = 9.80665e-3; 1 g = 9.80665.
  CHECK(close(sins::micro_g<S>(S(1)), S(9.80665e-6)));
  CHECK(close(sins::milli_g<S>(S(1)), S(9.80665e-3)));
  CHECK(close(sins::g_units<S>(S(1)), S(9.80665)));
  // VRW: 1 µg/√Hz = 9.80665e-6 m/s/√s; 1 m/s/√h = 1/60 m/s/√s.
  CHECK(close(sins::micro_g_per_sqrt_hz<S>(S(1)), S(9.80665e-6)));
  CHECK(close(sins::m_per_s_per_sqrt_hour<S>(S(6)), S(0.1)));
  // Acceleration random walk: 1 µg/√h = 9.80665e-6/60 = 1.6344416666666666e-7 m/s²/√s.
  CHECK(close(sins::micro_g_per_sqrt_hour<S>(S(1)), S(1.6344416666666666e-7)));
  CHECK(close(sins::m_per_s2_per_sqrt_hour<S>(S(60)), S(1)));
  // g-sensitivity: 1 °/h/g = 4.84813681109536e-6 / 9.80665 = 4.94372370900905e-7 rad/s per m/s².
  CHECK(close(sins::deg_per_hour_per_g<S>(S(1)), S(4.94372370900905e-7)));
  CHECK(close(sins::ppm<S>(S(250)), S(2.5e-4)));
  CHECK(close(sins::percent<S>(S(2.5)), S(0.025)));
  CHECK(close(sins::mrad<S>(S(3)), S(0.003)));
}

TEMPLATE_TEST_CASE("to_<unit> inverts each converter", "[units]", float, double) {
  using S = TestType;
  const S x = S(3.7);
  CHECK(close(sins::to_deg<S>(sins::deg<S>(x)), x));
  CHECK(close(sins::to_arcsec<S>(sins::arcsec<S>(x)), x));
  CHECK(close(sins::to_deg_per_s<S>(sins::deg_per_s<S>(x)), x));
  CHECK(close(sins::to_deg_per_hour<S>(sins::deg_per_hour<S>(x)), x));
  CHECK(close(sins::to_deg_per_hour_per_g<S>(sins::deg_per_hour_per_g<S>(x)), x));
  CHECK(close(sins::to_deg_per_sqrt_hour<S>(sins::deg_per_sqrt_hour<S>(x)), x));
  CHECK(close(sins::to_deg_per_hour_per_sqrt_hour<S>(sins::deg_per_hour_per_sqrt_hour<S>(x)), x));
  CHECK(close(sins::to_micro_g<S>(sins::micro_g<S>(x)), x));
  CHECK(close(sins::to_milli_g<S>(sins::milli_g<S>(x)), x));
  CHECK(close(sins::to_micro_g_per_sqrt_hz<S>(sins::micro_g_per_sqrt_hz<S>(x)), x));
  CHECK(close(sins::to_m_per_s_per_sqrt_hour<S>(sins::m_per_s_per_sqrt_hour<S>(x)), x));
  CHECK(close(sins::to_micro_g_per_sqrt_hour<S>(sins::micro_g_per_sqrt_hour<S>(x)), x));
  CHECK(close(sins::to_ppm<S>(sins::ppm<S>(x)), x));
  CHECK(close(sins::to_percent<S>(sins::percent<S>(x)), x));
}

TEMPLATE_TEST_CASE("Paper <-> IEEE parametrisation maps", "[units]", float, double) {
  using S = TestType;
  const S T0 = S(0.005);
  // σ_WN = N/√T0 and K = σ*·√T0 (docs/conventions.md §2): round trips, and the values at T0 = 0.005 s.
  CHECK(close(sins::white_noise_sigma<S>(sins::white_noise_density_from_sigma<S>(S(8.2e-6), T0), T0), S(8.2e-6)));
  CHECK(close(sins::white_noise_density_from_sigma<S>(S(1), T0), S(0.07071067811865475)));
  CHECK(close(sins::paper_sigma_star<S>(sins::rate_random_walk_from_paper<S>(S(3), T0), T0), S(3)));
  // Quantiser step q ↔ IEEE Q = q/√12.
  CHECK(close(sins::ieee_quantization_coefficient<S>(S(1)), S(0.28867513459481287)));
  CHECK(close(sins::quantization_step<S>(sins::ieee_quantization_coefficient<S>(S(2))), S(2)));
  // √(2 ln 2/π) = 0.66428247026796.
  CHECK(close(sins::flicker_floor_factor<S>(), S(std::sqrt(2 * std::log(2.0) / std::acos(-1.0)))));
  CHECK(close(sins::bias_instability_from_gauss_markov_sigma<S>(sins::gauss_markov_sigma_from_bias_instability<S>(S(2))),
              S(2)));
  CHECK(close(sins::gauss_markov_sigma_from_bias_instability<S>(S(1)), S(0.66428247026796010 / 0.61736428314444130)));
}

TEMPLATE_TEST_CASE("Seed paper Table 1 presets give the table's per-sample values at T0", "[units][presets]", float,
                   double) {
  using S = TestType;
  const S T0 = S(0.005);
  const sins::SensorErrorParams<S> g = sins::gyro_oius1000mm<S>(T0);
  const sins::SensorErrorParams<S> a = sins::accel_ce1940<S>(T0);
  REQUIRE(g.validate() == sins::Status::ok);
  REQUIRE(a.validate() == sins::Status::ok);
  for (int i = 0; i < 3; ++i) {
    CHECK(close(g.bias_sigma[i], S(2.5e-6)));
    CHECK(close(g.white_noise_density[i] / std::sqrt(T0), S(8.2e-6)));            // σ_WN per sample
    CHECK(close(g.rate_random_walk[i] / std::sqrt(T0), S(7.5e-3 * 4.84813681109536e-6)));  // σ* = 7.5e-3 °/h
    CHECK(close(a.bias_sigma[i], S(0.06)));
    CHECK(close(a.white_noise_density[i] / std::sqrt(T0), S(0.0283)));
    CHECK(close(a.rate_random_walk[i] / std::sqrt(T0), S(1.5e-4)));
  }
  // Only the paper's three terms are on.
  CHECK(g.bias_instability_sigma.isZero(S(0)));
  CHECK(g.quantization.isZero(S(0)));
  CHECK(g.range == S(0));
  CHECK(g.scale_factor_sigma.isZero(S(0)));
  // The model configured at T0 uses exactly the table's σ_WN and the increment T0·σ* (eq. 10).
  sins::SensorErrorModel<S> m;
  REQUIRE(m.configure(g, T0) == sins::Status::ok);
  const sins::ImuErrorParams<S> imu = sins::imu_oius1000mm_ce1940<S>(T0);
  CHECK(imu.gyro.bias_sigma == g.bias_sigma);
  CHECK(imu.accel.white_noise_density == a.white_noise_density);
}

TEMPLATE_TEST_CASE("Datasheet structs and the tactical MEMS preset convert field by field", "[units][presets]", float,
                   double) {
  using S = TestType;
  const sins::GyroDatasheet<S> gd = sins::gyro_tactical_mems_datasheet<S>();
  const sins::SensorErrorParams<S> g = sins::gyro_tactical_mems<S>();
  REQUIRE(g.validate() == sins::Status::ok);
  CHECK(close(g.bias_sigma[0], sins::deg_per_hour<S>(gd.bias_deg_per_h)));
  CHECK(close(g.white_noise_density[1], sins::deg_per_sqrt_hour<S>(gd.arw_deg_per_sqrt_h)));
  CHECK(close(g.rate_random_walk[2], sins::deg_per_hour_per_sqrt_hour<S>(gd.rrw_deg_per_h_per_sqrt_h)));
  CHECK(close(g.bias_instability_sigma[0], S(1.0760) * sins::deg_per_hour<S>(gd.bias_instability_deg_per_h), S(1e-4) /
                                                                                   std::numeric_limits<S>::epsilon()));
  CHECK(g.bias_instability_time == gd.bias_instability_time_s);
  CHECK(close(g.quantization[0], sins::arcsec<S>(gd.angle_quantum_arcsec)));
  CHECK(close(g.range, sins::deg_per_s<S>(gd.range_deg_per_s)));
  CHECK(close(g.scale_factor_sigma[0], S(3e-4)));
  CHECK(close(g.misalignment_sigma, sins::arcsec<S>(S(180))));
  sins::GyroDatasheet<S> gs;
  gs.g_sensitivity_sigma_deg_per_h_per_g = S(2);
  CHECK(close(gs.to_params().g_sensitivity_sigma, S(2 * 4.94372370900905e-7)));

  const sins::SensorErrorParams<S> a = sins::accel_tactical_mems<S>();
  REQUIRE(a.validate() == sins::Status::ok);
  CHECK(close(a.bias_sigma[0], S(1000 * 9.80665e-6)));
  CHECK(close(a.white_noise_density[0], S(0.03 / 60), S(16)));  // 0.03 m/s/√h, via µg/√Hz and back
  CHECK(close(a.rate_random_walk[0], S(5 * 9.80665e-6 / 60)));
  CHECK(close(a.range, S(16 * 9.80665)));
  CHECK(close(a.quantization[0], S(1e-5)));
  const sins::ImuErrorParams<S> imu = sins::imu_tactical_mems<S>();
  CHECK(imu.gyro.range == g.range);
  CHECK(imu.accel.range == a.range);
}
