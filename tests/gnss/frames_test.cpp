// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <canyon/gnss/frames.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;

TEST(Frames, KnownPoints) {
  const Eigen::Vector3d p0 = geodetic_to_ecef({0.0, 0.0, 0.0});
  EXPECT_NEAR(p0.x(), kWgs84A_m, 1e-9);
  EXPECT_NEAR(p0.y(), 0.0, 1e-9);
  const Eigen::Vector3d np = geodetic_to_ecef({kPi / 2, 0.3, 100.0});
  EXPECT_NEAR(np.z(), kWgs84B_m + 100.0, 1e-6);
  const Geodetic g = ecef_to_geodetic({0.0, 0.0, kWgs84B_m + 5.0});
  EXPECT_NEAR(g.lat_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(g.height_m, 5.0, 1e-6);
  // An independent conversion: polyu-ublox-static/estimated_positions.csv epoch 1 lists both the
  // geodetic and the ECEF coordinates of the same point (computed by that project's own code).
  const Eigen::Vector3d hk = geodetic_to_ecef(
      {22.30578597342844 * kDegToRad, 114.18091270590891 * kDegToRad, 32.05715479515493});
  EXPECT_NEAR(hk.x(), -2418287.8155925097, 1e-3);
  EXPECT_NEAR(hk.y(), 5385732.27751337, 1e-3);
  EXPECT_NEAR(hk.z(), 2405785.8793413336, 1e-3);
}

// Round trips to 0.1 mm over latitudes, longitudes and heights from -1 km to GEO (36 000 km).
TEST(Frames, RoundTrip) {
  for (double lat = -90.0; lat <= 90.0; lat += 7.5) {
    for (double lon = -180.0; lon < 180.0; lon += 33.0) {
      for (double h : {-1000.0, 0.0, 30.0, 8848.0, 20.2e6, 35.786e6}) {
        const Geodetic g{lat * kDegToRad, lon * kDegToRad, h};
        const Eigen::Vector3d p = geodetic_to_ecef(g);
        const Geodetic back = ecef_to_geodetic(p);
        EXPECT_LT((geodetic_to_ecef(back) - p).norm(), 1e-4) << lat << " " << lon << " " << h;
        EXPECT_NEAR(back.height_m, h, 1e-4);
        if (std::fabs(lat) < 90.0) {
          EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-11);
        }
      }
    }
  }
}

TEST(Frames, EnuAndAzimuthElevation) {
  const Geodetic g{22.3 * kDegToRad, 114.18 * kDegToRad, 10.0};
  const Eigen::Vector3d ref = geodetic_to_ecef(g);
  const Eigen::Matrix3d r = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
  // Up is along the ellipsoid normal: a point 100 m higher is (0, 0, 100) in ENU.
  const Eigen::Vector3d up = ecef_to_enu(geodetic_to_ecef({g.lat_rad, g.lon_rad, 110.0}), ref);
  EXPECT_LT((up - Eigen::Vector3d(0, 0, 100)).norm(), 1e-8);
  const Eigen::Vector3d enu(12.5, -3.25, 7.0);
  EXPECT_LT((ecef_to_enu(enu_to_ecef(enu, ref), ref) - enu).norm(), 1e-8);
  // Azimuth clockwise from North: a target to the east is at 90 degrees, elevation 45 when up == east.
  const AzEl ae = azimuth_elevation(ref, enu_to_ecef(Eigen::Vector3d(1000, 0, 1000), ref));
  EXPECT_NEAR(ae.azimuth_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(ae.elevation_rad, kPi / 4, 1e-12);
  const AzEl w = azimuth_elevation(ref, enu_to_ecef(Eigen::Vector3d(-1000, 0, -10), ref));
  EXPECT_NEAR(w.azimuth_rad, 1.5 * kPi, 1e-12);
  EXPECT_LT(w.elevation_rad, 0.0);
  const AzEl n = azimuth_elevation(ref, g, enu_to_ecef(Eigen::Vector3d(0, 2e7, 0), ref));
  EXPECT_NEAR(n.azimuth_rad, 0.0, 1e-12);
}

// Google's SvElevationDegrees / SvAzimuthDegrees (GSDC 2022 device_gnss.csv) are computed from the
// WLS receiver position and the (transmit-frame) satellite position of the same row: our
// geodetic/ENU/azimuth-elevation chain reproduces them to 1e-9 deg (measured ~1e-13 deg; both are
// double-precision WGS-84 computations). Using the receive-frame rotated position instead would
// differ by up to ~2e-3 deg, so this also documents which position Google used.
TEST(Frames, AzimuthElevationMatchesGoogle) {
  const auto rows = canyon_test::read_named_csv(canyon_test::data_path("gsdc-excerpts/google_decimeter_2022/device_gnss.csv"));
  int n = 0;
  for (const auto& r : rows) {
    if (r.at("SvPositionXEcefMeters").empty()) continue;
    const Eigen::Vector3d sat(std::stod(r.at("SvPositionXEcefMeters")), std::stod(r.at("SvPositionYEcefMeters")),
                              std::stod(r.at("SvPositionZEcefMeters")));
    const Eigen::Vector3d rx(std::stod(r.at("WlsPositionXEcefMeters")), std::stod(r.at("WlsPositionYEcefMeters")),
                             std::stod(r.at("WlsPositionZEcefMeters")));
    const AzEl ae = azimuth_elevation(rx, sat);
    EXPECT_NEAR(ae.elevation_rad * kRadToDeg, std::stod(r.at("SvElevationDegrees")), 1e-9);
    EXPECT_NEAR(ae.azimuth_rad * kRadToDeg, std::stod(r.at("SvAzimuthDegrees")), 1e-9);
    ++n;
  }
  EXPECT_GE(n, 150);
}
