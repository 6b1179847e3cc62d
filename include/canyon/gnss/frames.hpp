// SPDX-License-Identifier: MIT
#pragma once
/// \file frames.hpp
/// WGS-84 Earth frames: geodetic <-> ECEF, local East-North-Up, azimuth/elevation.
/// canyon's one frame conversion; every layer uses these functions.

#include <cmath>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>

namespace canyon::gnss {

/// WGS-84 ellipsoid (NIMA TR8350.2).
inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;
inline constexpr double kWgs84B_m = kWgs84A_m * (1.0 - kWgs84F);
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);  ///< first eccentricity squared

/// Geodetic coordinates on WGS-84: latitude, longitude (radians), ellipsoidal height (m).
struct Geodetic {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double height_m = 0.0;
};

/// Geodetic -> ECEF (closed form).
inline Eigen::Vector3d geodetic_to_ecef(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double n = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sl * sl);  // prime-vertical radius
  return {(n + g.height_m) * cl * std::cos(g.lon_rad), (n + g.height_m) * cl * std::sin(g.lon_rad),
          (n * (1.0 - kWgs84E2) + g.height_m) * sl};
}

/// ECEF -> geodetic. Fixed-point iteration on z + N e^2 sin(lat) (as in RTKLIB's ecef2pos), iterated
/// to 1e-10 m, so round trips agree to well below a millimetre for any point from the centre of the
/// Earth to GEO altitude. The poles and the origin are handled.
inline Geodetic ecef_to_geodetic(const Eigen::Vector3d& p) {
  const double r2 = p.x() * p.x() + p.y() * p.y();
  double z = p.z(), zk = 0.0, v = kWgs84A_m, sinp = 0.0;
  for (int i = 0; i < 20 && std::fabs(z - zk) >= 1e-10; ++i) {
    zk = z;
    const double rho = std::sqrt(r2 + z * z);
    sinp = rho > 0.0 ? z / rho : 0.0;
    v = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sinp * sinp);
    z = p.z() + v * kWgs84E2 * sinp;
  }
  Geodetic g;
  if (r2 > 1e-24) {
    g.lat_rad = std::atan(z / std::sqrt(r2));
    g.lon_rad = std::atan2(p.y(), p.x());
  } else {
    g.lat_rad = p.z() > 0.0 ? kPi / 2.0 : (p.z() < 0.0 ? -kPi / 2.0 : 0.0);
    g.lon_rad = 0.0;
  }
  g.height_m = std::sqrt(r2 + z * z) - v;
  return g;
}

/// Rotation taking ECEF vectors to local ENU at (lat, lon): rows are the East, North, Up unit vectors.
inline Eigen::Matrix3d ecef_to_enu_rotation(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad), co = std::cos(lon_rad);
  Eigen::Matrix3d r;
  r << -so, co, 0.0,          //
      -sl * co, -sl * so, cl,  //
      cl * co, cl * so, sl;
  return r;
}

/// ENU coordinates of the ECEF point `p_ecef` relative to the ECEF origin `ref_ecef`.
inline Eigen::Vector3d ecef_to_enu(const Eigen::Vector3d& p_ecef, const Eigen::Vector3d& ref_ecef) {
  const Geodetic g = ecef_to_geodetic(ref_ecef);
  return ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * (p_ecef - ref_ecef);
}

/// ECEF point of the local ENU coordinates `enu` about the ECEF origin `ref_ecef`.
inline Eigen::Vector3d enu_to_ecef(const Eigen::Vector3d& enu, const Eigen::Vector3d& ref_ecef) {
  const Geodetic g = ecef_to_geodetic(ref_ecef);
  return ref_ecef + ecef_to_enu_rotation(g.lat_rad, g.lon_rad).transpose() * enu;
}

/// Azimuth (from North, clockwise, [0, 2pi)) and elevation ([-pi/2, pi/2]) of a direction.
struct AzEl {
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
};

/// Azimuth/elevation of a unit ENU direction.
inline AzEl azimuth_elevation_enu(const Eigen::Vector3d& enu) {
  AzEl ae;
  const double h2 = enu.x() * enu.x() + enu.y() * enu.y();
  ae.azimuth_rad = h2 < 1e-24 ? 0.0 : std::atan2(enu.x(), enu.y());
  if (ae.azimuth_rad < 0.0) ae.azimuth_rad += 2.0 * kPi;
  ae.elevation_rad = std::atan2(enu.z(), std::sqrt(h2));
  return ae;
}

/// Azimuth/elevation of the satellite seen from the receiver (both ECEF). At the Earth's centre
/// (receiver not yet initialised) the elevation is reported as +pi/2 so that masks accept it.
inline AzEl azimuth_elevation(const Eigen::Vector3d& rx_ecef, const Eigen::Vector3d& sat_ecef) {
  if (rx_ecef.squaredNorm() < 1.0) return AzEl{0.0, kPi / 2.0};
  const Geodetic g = ecef_to_geodetic(rx_ecef);
  return azimuth_elevation_enu(ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * (sat_ecef - rx_ecef));
}

/// Same, with the receiver's geodetic position already known (saves the iteration in hot loops).
inline AzEl azimuth_elevation(const Eigen::Vector3d& rx_ecef, const Geodetic& rx_geo,
                              const Eigen::Vector3d& sat_ecef) {
  return azimuth_elevation_enu(ecef_to_enu_rotation(rx_geo.lat_rad, rx_geo.lon_rad) * (sat_ecef - rx_ecef));
}

}  // namespace canyon::gnss
