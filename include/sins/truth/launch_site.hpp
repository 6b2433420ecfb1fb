// sins/truth/launch_site.hpp — geometry of the base frame frozen at lift-off.
//
// Base frame B (docs/conventions.md §1, §7): origin at the Earth's centre, y up, x horizontal down-range along the
// launch azimuth A (from north, clockwise), z = x × y. With local north n, east e, up u:
// x = cos A·n + sin A·e, y = u, z = cos A·e − sin A·n. The Earth's spin axis cos φ·n + sin φ·u
// then has base components u_B = (cos φ·cos A, sin φ, −cos φ·sin A).
//
// Two site kinds (docs/earth_frames.md §1):
//  * spherical (geodetic = false, the seed paper's scenario and the default): φ is the geocentric
//    latitude, "up" the geocentric radius, the pad at R_B = (0, R_E + h, 0) on a sphere of radius R_E;
//  * geodetic (geodetic = true, from_geodetic): φ the WGS 84 geodetic latitude, "up" the ellipsoid
//    normal, h the height above the ellipsoid; the pad is then off the y axis by the angle of the
//    vertical: R_B = (r_n cos A, r_u, −r_n sin A), r_n = −N e² sin φ cos φ, r_u = N(1 − e² sin²φ) + h.
// In both, B coincides at t = 0 with earth_frames.hpp's BaseFrame::at_site(φ, λ, A).
#pragma once

#include <cmath>

#include "sins/flight/constants.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/geodetic.hpp"
#include "sins/flight/types.hpp"
#include "sins/flight/wgs84.hpp"

namespace sins {

template <class Scalar>
struct LaunchSite {
  Scalar latitude{0};   ///< φ [rad]: geocentric (spherical site) or geodetic (geodetic site)
  Scalar azimuth{0};    ///< launch azimuth A [rad] from north, clockwise
  Scalar altitude{0};   ///< pad height [m] above R_E (spherical) or above the ellipsoid (geodetic)
  Scalar longitude{0};  ///< λ [rad], east positive (fixes ECEF ↔ B; the dynamics do not depend on it)
  bool geodetic{false}; ///< WGS 84 site: geodetic latitude, up = ellipsoid normal

  /// A WGS 84 site from geodetic latitude, longitude [rad], height [m] and azimuth [rad].
  static LaunchSite from_geodetic(Scalar lat, Scalar lon, Scalar height, Scalar azimuth) noexcept {
    LaunchSite s;
    s.latitude = lat;
    s.azimuth = azimuth;
    s.altitude = height;
    s.longitude = lon;
    s.geodetic = true;
    return s;
  }

  Vec3<Scalar> spin_axis_B() const noexcept {
    const Scalar cl = std::cos(latitude);
    return Vec3<Scalar>(cl * std::cos(azimuth), std::sin(latitude), -cl * std::sin(azimuth));
  }
  /// Pad position R_B(0) [m] (header comment).
  Vec3<Scalar> pad_position_B() const noexcept {
    if (!geodetic) return Vec3<Scalar>(Scalar(0), Constants<Scalar>::earth_radius() + altitude, Scalar(0));
    const Scalar s = std::sin(latitude), c = std::cos(latitude);
    const Scalar N = prime_vertical_radius(latitude);
    const Scalar e2 = Wgs84<Scalar>::e2();
    const Scalar r_n = -N * e2 * s * c, r_u = N * (Scalar(1) - e2 * s * s) + altitude;
    return Vec3<Scalar>(r_n * std::cos(azimuth), r_u, -r_n * std::sin(azimuth));
  }
  /// Geocentric radius of the surface under the pad [m]: R_E (spherical site) or the WGS 84
  /// ellipsoid's, |pad_position_B()| at height 0 (geodetic site). The launch model measures the
  /// altitude of the atmosphere and of its crash check as |R_B| − surface_radius(): the height over
  /// the surface at the site (exact at the pad to h·(1 − cos δ) ≤ 6e-6·h, δ ≤ 0.19° the angle of the
  /// vertical), over a sphere through the site's surface down-range (docs/earth_frames.md §1).
  Scalar surface_radius() const noexcept {
    if (!geodetic) return Constants<Scalar>::earth_radius();
    const Scalar s = std::sin(latitude), c = std::cos(latitude);
    const Scalar N = prime_vertical_radius(latitude);
    const Scalar e2 = Wgs84<Scalar>::e2();
    return std::hypot(N * e2 * s * c, N * (Scalar(1) - e2 * s * s));
  }
  /// Earth angular velocity in the base frame Ω_E·u_B [rad/s].
  Vec3<Scalar> earth_rate_B() const noexcept { return Constants<Scalar>::earth_rate() * spin_axis_B(); }
  /// Inertial velocity of the pad V_B(0) = Ω_E × R_B(0) [m/s].
  Vec3<Scalar> pad_velocity_B() const noexcept { return earth_rate_B().cross(pad_position_B()); }
  /// The base frame as an Earth frame (epoch t = 0): ECEF ↔ B, NED, geodetic output.
  BaseFrame<Scalar> base_frame() const noexcept { return BaseFrame<Scalar>::at_site(latitude, longitude, azimuth); }
};

}  // namespace sins
