// Tests of sins/flight/wgs84.hpp and geodetic.hpp: the round trip over a grid that includes the
// poles and heights −10 km … GEO, and known points against independent published numbers.
#include <catch2/catch.hpp>

#include <cmath>

#include "sins/flight/geodetic.hpp"
#include "test_tolerances.hpp"

using sins::Vec3;

namespace {
using sins_test::kPi;
double dms(double d, double m, double s) { return (d + m / 60.0 + s / 3600.0) * kPi / 180.0; }
}  // namespace

TEMPLATE_TEST_CASE("geodetic <-> ECEF round trip over latitude, longitude and height", "[geodetic]", float, double) {
  using S = TestType;
  // Tolerances. double: the 1 µm and 1e-12 rad. float: the ECEF coordinates themselves
  // carry ulp(|r|) ≈ 6e-8·|r| (0.4 m on the ground, 2.5 m at GEO), so the round trip is held to
  // 16 ulp of |r| in position and 16·eps rad in angle (a few dozen rounded operations).
  const bool dbl = sizeof(S) == 8;
  double max_dr = 0, max_dlat = 0, max_dlon = 0, max_dh = 0;
  const double heights[] = {-10e3, 0.0, 1.0, 8848.0, 1e5, 1e6, 2.02e7, 3.5786e7};
  for (int ilat = -12; ilat <= 12; ++ilat)
    for (int ilon = -4; ilon <= 4; ++ilon)
      for (double h : heights) {
        const double lat = ilat * (kPi / 24), lon = ilon * (kPi / 4);  // ±90° exactly at the ends
        const sins::Geodetic<S> g{S(lat), S(lon), S(h)};
        const Vec3<S> r = sins::ecef_from_geodetic(g);
        const sins::Geodetic<S> g2 = sins::geodetic_from_ecef(r);
        const Vec3<S> r2 = sins::ecef_from_geodetic(g2);
        const double rn = double(r.norm());
        const double dr = double((r2 - r).norm());
        const double dh = std::abs(double(g2.height) - double(g.height));
        const double dlat = std::abs(double(g2.lat) - double(g.lat));
        // Longitude is meaningless on the axis; elsewhere compare the angle wrapped to (−π, π].
        const double dl = std::remainder(double(g2.lon) - double(g.lon), 2 * kPi);
        const double dlon = std::abs(ilat) == 12 ? 0.0 : std::abs(dl);
        if (dbl) {
          INFO("lat " << lat << " lon " << lon << " h " << h);
          CHECK(dr < 1e-6);
          CHECK(dh < 1e-6);
          CHECK(dlat < 1e-12);
          CHECK(dlon < 1e-12);
        } else {
          const double ulp_r = 16 * double(sins_test::ulps(S(1))) * rn;
          CHECK(dr < ulp_r);
          CHECK(dh < ulp_r);
          CHECK(dlat < 16 * double(sins_test::ulps(S(1))));
          CHECK(dlon < 16 * double(sins_test::ulps(S(1))));
        }
        max_dr = std::max(max_dr, dr), max_dh = std::max(max_dh, dh);
        max_dlat = std::max(max_dlat, dlat), max_dlon = std::max(max_dlon, dlon);
      }
  WARN("round trip " << (dbl ? "double" : "float") << ": max |dr| " << max_dr << " m, |dh| " << max_dh
                     << " m, |dlat| " << max_dlat << " rad, |dlon| " << max_dlon << " rad");
}

TEST_CASE("geodetic <-> ECEF at known points", "[geodetic]") {
  using W = sins::Wgs84<double>;
  // Equator, prime meridian: (a, 0, 0) exactly; 90° E: (0, a, 0).
  Vec3<double> r = sins::ecef_from_geodetic<double>({0.0, 0.0, 0.0});
  CHECK(r.x() == 6378137.0);
  CHECK(std::abs(r.y()) == 0.0);
  CHECK(std::abs(r.z()) == 0.0);
  // North pole: (0, 0, b), b = 6356752.3142 m (NGA.STND.0036 Table 3.3, 4 decimals published).
  r = sins::ecef_from_geodetic<double>({kPi / 2, 0.0, 0.0});
  CHECK(std::abs(r.z() - 6356752.3142) < 1e-4);
  CHECK(std::hypot(r.x(), r.y()) < 1e-9);  // cos(π/2) in double: 6e-17·a
  CHECK(std::abs(W::b() - 6356752.3142) < 1e-4);
  // Inverse at the pole and at the equator, 100 km up and 10 km down.
  sins::Geodetic<double> g = sins::geodetic_from_ecef(Vec3<double>(0, 0, -(W::b() + 1e5)));
  CHECK(g.lat == Approx(-kPi / 2).margin(1e-15));
  CHECK(g.height == Approx(1e5).margin(1e-8));
  g = sins::geodetic_from_ecef(Vec3<double>(0, W::a() - 1e4, 0));
  CHECK(std::abs(g.lat) < 1e-15);
  CHECK(g.lon == Approx(kPi / 2).margin(1e-15));
  CHECK(g.height == Approx(-1e4).margin(1e-8));
  // Published pair: IOGP Guidance Note 7-2 (EPSG method 9602, WGS 84) worked example:
  // φ = 53°48'33.820" N, λ = 2°07'46.380" E, h = 73.0 m ↔ X = 3771793.968, Y = 140253.342,
  // Z = 5124304.349 m. The published figures are rounded to 1 mm and 0.001" (3 cm): forward held
  // to 1 mm; reverse of the rounded XYZ to 0.0006" (3e-9 rad) in angle and 1 mm in height.
  const sins::Geodetic<double> p{dms(53, 48, 33.820), dms(2, 7, 46.380), 73.0};
  r = sins::ecef_from_geodetic(p);
  CHECK(std::abs(r.x() - 3771793.968) < 1e-3);
  CHECK(std::abs(r.y() - 140253.342) < 1e-3);
  CHECK(std::abs(r.z() - 5124304.349) < 1e-3);
  g = sins::geodetic_from_ecef(Vec3<double>(3771793.968, 140253.342, 5124304.349));
  CHECK(std::abs(g.lat - p.lat) < 3e-9);
  CHECK(std::abs(g.lon - p.lon) < 3e-9);
  CHECK(std::abs(g.height - 73.0) < 1e-3);
  // Radii of curvature: M(0) = a(1 − e²), N(0) = a; N(90°) = M(90°) = a²/b (closed forms).
  CHECK(sins::meridian_radius(0.0) == Approx(W::a() * (1 - W::e2())).epsilon(1e-15));
  CHECK(sins::prime_vertical_radius(0.0) == W::a());
  CHECK(sins::meridian_radius(kPi / 2) == Approx(W::a() * W::a() / W::b()).epsilon(1e-14));
  CHECK(sins::prime_vertical_radius(kPi / 2) == Approx(W::a() * W::a() / W::b()).epsilon(1e-14));
}
