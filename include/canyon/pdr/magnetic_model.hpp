// SPDX-License-Identifier: MIT
#pragma once
/// \file magnetic_model.hpp
/// The World Magnetic Model WMM2025 (NOAA NCEI / BGS for NGA and DGC; coefficients public domain,
/// epoch 2025.0, valid 2025.0-2030.0): the geomagnetic main field, hence the declination that turns
/// the magnetometer's north into true north (orientation.hpp `apply_declination`).
///
/// Method (WMM2025 technical report, Section 1.2): geodetic -> geocentric spherical coordinates
/// (r, latitude phi', longitude lambda) through ECEF (gnss/frames.hpp); Gauss coefficients at the date
/// g(t) = g + (t - 2025.0) gdot (same for h); Schmidt semi-normalised associated Legendre functions
/// P_n^m(sin phi') up to degree 13 by the standard three-term recursion; with a = 6371.2 km,
///   X' = -sum_n (a/r)^(n+2) sum_m (g cos m lambda + h sin m lambda) dP_n^m/dphi'
///   Y' =  sum_n (a/r)^(n+2) sum_m m (g sin m lambda - h cos m lambda) P_n^m / cos phi'
///   Z' = -sum_n (n+1) (a/r)^(n+2) sum_m (g cos m lambda + h sin m lambda) P_n^m
///   dP_n^m/dphi' = (n+1) tan phi' P_n^m - sqrt((n+1)^2 - m^2) sec phi' P_{n+1}^m,
/// rotated from the geocentric to the geodetic vertical by (phi' - phi):
///   X = X' cos(phi' - phi) - Z' sin(phi' - phi),  Y = Y',  Z = X' sin(phi' - phi) + Z' cos(phi' - phi).
/// Declination D = atan2(Y, X), inclination I = atan2(Z, H). Not valid within ~0.01 degree of the
/// geographic poles (sec phi'); outside 2025.0-2030.0 the secular variation is extrapolated.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::pdr {

/// Geomagnetic field at a point: North, East, Down components (nT) and the derived angles.
struct GeomagneticField {
  Eigen::Vector3d ned_nt = Eigen::Vector3d::Zero();  ///< X (north), Y (east), Z (down), nT
  double declination_rad = 0.0;  ///< D, positive east of true north
  double inclination_rad = 0.0;  ///< I, positive down
  double horizontal_nt = 0.0, total_nt = 0.0;
  /// The field in East-North-Up, microtesla (what a phone's magnetometer reports).
  Eigen::Vector3d enu_ut() const { return 1e-3 * Eigen::Vector3d(ned_nt.y(), ned_nt.x(), -ned_nt.z()); }
};

/// GPS time as a decimal year (UTC calendar), as the WMM uses it: year + (day of year - 1 + fraction
/// of day) / days in year.
inline double decimal_year(const gnss::GpsTime& t) {
  const gnss::Calendar c = t.to_calendar(gnss::TimeScale::UTC);
  const bool leap = (c.year % 4 == 0 && c.year % 100 != 0) || c.year % 400 == 0;
  static const int cum[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
  const double doy = cum[c.month - 1] + (leap && c.month > 2 ? 1 : 0) + (c.day - 1) +
                     (c.hour * 3600.0 + c.minute * 60.0 + c.second) / 86400.0;
  return c.year + doy / (leap ? 366.0 : 365.0);
}

class WorldMagneticModel {
 public:
  static constexpr int kDegree = 12;
  static constexpr double kEpoch = 2025.0;
  static constexpr double kReferenceRadius_km = 6371.2;

  /// Main field at a geodetic position and decimal year.
  static GeomagneticField field(const gnss::Geodetic& where, double year) {
    const Eigen::Vector3d p = gnss::geodetic_to_ecef(where) * 1e-3;  // km
    const double r = p.norm();
    const double phi_c = std::asin(p.z() / r);  // geocentric latitude
    const double lambda = where.lon_rad;
    const double x = std::sin(phi_c), cphi = std::cos(phi_c);
    const double dt = year - kEpoch;

    // Schmidt semi-normalised P_n^m(x), n <= kDegree + 1 (the derivative needs n + 1).
    constexpr int N = kDegree + 1;
    double pnm[N + 1][N + 1] = {};
    // Unnormalised (no Condon-Shortley phase), then normalised.
    double u[N + 1][N + 1] = {};
    u[0][0] = 1.0;
    for (int m = 0; m <= N; ++m) {
      if (m > 0) u[m][m] = (2.0 * m - 1.0) * cphi * u[m - 1][m - 1];
      if (m + 1 <= N) u[m + 1][m] = (2.0 * m + 1.0) * x * u[m][m];
      for (int n = m + 2; n <= N; ++n) u[n][m] = ((2.0 * n - 1.0) * x * u[n - 1][m] - (n + m - 1.0) * u[n - 2][m]) / (n - m);
    }
    for (int n = 0; n <= N; ++n)
      for (int m = 0; m <= n; ++m) {
        double f = 1.0;  // sqrt(2 (n-m)! / (n+m)!) for m > 0
        if (m > 0) {
          double ratio = 1.0;  // (n-m)! / (n+m)!
          for (int k = n - m + 1; k <= n + m; ++k) ratio /= k;
          f = std::sqrt(2.0 * ratio);
        }
        pnm[n][m] = f * u[n][m];
      }

    double bx = 0.0, by = 0.0, bz = 0.0;
    const double tphi = x / cphi, sec = 1.0 / cphi;
    for (int n = 1; n <= kDegree; ++n) {
      const double ar = std::pow(kReferenceRadius_km / r, n + 2);
      for (int m = 0; m <= n; ++m) {
        const Coefficient& c = coefficient(n, m);
        const double g = c.g + dt * c.gdot, h = c.h + dt * c.hdot;
        const double cm = std::cos(m * lambda), sm = std::sin(m * lambda);
        const double dp = (n + 1.0) * tphi * pnm[n][m] - std::sqrt((n + 1.0) * (n + 1.0) - m * m) * sec * pnm[n + 1][m];
        bx -= ar * (g * cm + h * sm) * dp;
        by += ar * m * (g * sm - h * cm) * pnm[n][m] / cphi;
        bz -= (n + 1.0) * ar * (g * cm + h * sm) * pnm[n][m];
      }
    }
    const double psi = phi_c - where.lat_rad;
    GeomagneticField out;
    out.ned_nt = Eigen::Vector3d(bx * std::cos(psi) - bz * std::sin(psi), by, bx * std::sin(psi) + bz * std::cos(psi));
    out.horizontal_nt = out.ned_nt.head<2>().norm();
    out.total_nt = out.ned_nt.norm();
    out.declination_rad = std::atan2(out.ned_nt.y(), out.ned_nt.x());
    out.inclination_rad = std::atan2(out.ned_nt.z(), out.horizontal_nt);
    return out;
  }
  static GeomagneticField field(const gnss::Geodetic& where, const gnss::GpsTime& t) { return field(where, decimal_year(t)); }
  /// Declination (radians, positive east) at an ECEF position and time.
  static double declination_rad(const Eigen::Vector3d& ecef_m, const gnss::GpsTime& t) {
    return field(gnss::ecef_to_geodetic(ecef_m), t).declination_rad;
  }

 private:
  struct Coefficient {
    int n, m;
    double g, h, gdot, hdot;  ///< nT and nT/year
  };
  static const Coefficient& coefficient(int n, int m) {
    // WMM.COF, "2025.0 WMM-2025 11/13/2024", in (n, m) order.
    static const Coefficient kCof[] = {
    {1, 0, -29351.8, 0.0, 12.0, 0.0}, {1, 1, -1410.8, 4545.4, 9.7, -21.5}, {2, 0, -2556.6, 0.0, -11.6, 0.0},
    {2, 1, 2951.1, -3133.6, -5.2, -27.7}, {2, 2, 1649.3, -815.1, -8.0, -12.1}, {3, 0, 1361.0, 0.0, -1.3, 0.0},
    {3, 1, -2404.1, -56.6, -4.2, 4.0}, {3, 2, 1243.8, 237.5, 0.4, -0.3}, {3, 3, 453.6, -549.5, -15.6, -4.1},
    {4, 0, 895.0, 0.0, -1.6, 0.0}, {4, 1, 799.5, 278.6, -2.4, -1.1}, {4, 2, 55.7, -133.9, -6.0, 4.1},
    {4, 3, -281.1, 212.0, 5.6, 1.6}, {4, 4, 12.1, -375.6, -7.0, -4.4}, {5, 0, -233.2, 0.0, 0.6, 0.0},
    {5, 1, 368.9, 45.4, 1.4, -0.5}, {5, 2, 187.2, 220.2, 0.0, 2.2}, {5, 3, -138.7, -122.9, 0.6, 0.4},
    {5, 4, -142.0, 43.0, 2.2, 1.7}, {5, 5, 20.9, 106.1, 0.9, 1.9}, {6, 0, 64.4, 0.0, -0.2, 0.0},
    {6, 1, 63.8, -18.4, -0.4, 0.3}, {6, 2, 76.9, 16.8, 0.9, -1.6}, {6, 3, -115.7, 48.8, 1.2, -0.4},
    {6, 4, -40.9, -59.8, -0.9, 0.9}, {6, 5, 14.9, 10.9, 0.3, 0.7}, {6, 6, -60.7, 72.7, 0.9, 0.9},
    {7, 0, 79.5, 0.0, 0.0, 0.0}, {7, 1, -77.0, -48.9, -0.1, 0.6}, {7, 2, -8.8, -14.4, -0.1, 0.5},
    {7, 3, 59.3, -1.0, 0.5, -0.8}, {7, 4, 15.8, 23.4, -0.1, 0.0}, {7, 5, 2.5, -7.4, -0.8, -1.0},
    {7, 6, -11.1, -25.1, -0.8, 0.6}, {7, 7, 14.2, -2.3, 0.8, -0.2}, {8, 0, 23.2, 0.0, -0.1, 0.0},
    {8, 1, 10.8, 7.1, 0.2, -0.2}, {8, 2, -17.5, -12.6, 0.0, 0.5}, {8, 3, 2.0, 11.4, 0.5, -0.4},
    {8, 4, -21.7, -9.7, -0.1, 0.4}, {8, 5, 16.9, 12.7, 0.3, -0.5}, {8, 6, 15.0, 0.7, 0.2, -0.6},
    {8, 7, -16.8, -5.2, 0.0, 0.3}, {8, 8, 0.9, 3.9, 0.2, 0.2}, {9, 0, 4.6, 0.0, 0.0, 0.0},
    {9, 1, 7.8, -24.8, -0.1, -0.3}, {9, 2, 3.0, 12.2, 0.1, 0.3}, {9, 3, -0.2, 8.3, 0.3, -0.3},
    {9, 4, -2.5, -3.3, -0.3, 0.3}, {9, 5, -13.1, -5.2, 0.0, 0.2}, {9, 6, 2.4, 7.2, 0.3, -0.1},
    {9, 7, 8.6, -0.6, -0.1, -0.2}, {9, 8, -8.7, 0.8, 0.1, 0.4}, {9, 9, -12.9, 10.0, -0.1, 0.1},
    {10, 0, -1.3, 0.0, 0.1, 0.0}, {10, 1, -6.4, 3.3, 0.0, 0.0}, {10, 2, 0.2, 0.0, 0.1, 0.0},
    {10, 3, 2.0, 2.4, 0.1, -0.2}, {10, 4, -1.0, 5.3, 0.0, 0.1}, {10, 5, -0.6, -9.1, -0.3, -0.1},
    {10, 6, -0.9, 0.4, 0.0, 0.1}, {10, 7, 1.5, -4.2, -0.1, 0.0}, {10, 8, 0.9, -3.8, -0.1, -0.1},
    {10, 9, -2.7, 0.9, 0.0, 0.2}, {10, 10, -3.9, -9.1, 0.0, 0.0}, {11, 0, 2.9, 0.0, 0.0, 0.0},
    {11, 1, -1.5, 0.0, 0.0, 0.0}, {11, 2, -2.5, 2.9, 0.0, 0.1}, {11, 3, 2.4, -0.6, 0.0, 0.0},
    {11, 4, -0.6, 0.2, 0.0, 0.1}, {11, 5, -0.1, 0.5, -0.1, 0.0}, {11, 6, -0.6, -0.3, 0.0, 0.0},
    {11, 7, -0.1, -1.2, 0.0, 0.1}, {11, 8, 1.1, -1.7, -0.1, 0.0}, {11, 9, -1.0, -2.9, -0.1, 0.0},
    {11, 10, -0.2, -1.8, -0.1, 0.0}, {11, 11, 2.6, -2.3, -0.1, 0.0}, {12, 0, -2.0, 0.0, 0.0, 0.0},
    {12, 1, -0.2, -1.3, 0.0, 0.0}, {12, 2, 0.3, 0.7, 0.0, 0.0}, {12, 3, 1.2, 1.0, 0.0, -0.1},
    {12, 4, -1.3, -1.4, 0.0, 0.1}, {12, 5, 0.6, 0.0, 0.0, 0.0}, {12, 6, 0.6, 0.6, 0.1, 0.0},
    {12, 7, 0.5, -0.1, 0.0, 0.0}, {12, 8, -0.1, 0.8, 0.0, 0.0}, {12, 9, -0.4, 0.1, 0.0, 0.0},
    {12, 10, -0.2, -1.0, -0.1, 0.0}, {12, 11, -1.3, 0.1, 0.0, 0.0}, {12, 12, -0.7, 0.2, -0.1, -0.1},
    };
    return kCof[n * (n + 1) / 2 - 1 + m];
  }
};

}  // namespace canyon::pdr

namespace canyon::pdr {

/// What the magnetometer should read where the recording is: total field strength and dip. From
/// WMM2025 (`from_model`) when the position is known, else from the recording itself
/// (`from_recording`: the median strength and dip, i.e. the field most of the samples saw).
struct ExpectedField {
  double total_ut = 0.0;  ///< |B|, microtesla
  double dip_rad = 0.0;   ///< inclination, positive down

  static ExpectedField from_model(const GeomagneticField& f) { return {1e-3 * f.total_nt, f.inclination_rad}; }

  /// Median strength and median dip of the samples (`up_device[i]`: Up in the device frame at sample
  /// i). Empty input gives total_ut = 0 (then every weight is 0).
  static ExpectedField from_recording(const std::vector<Eigen::Vector3d>& field_ut,
                                      const std::vector<Eigen::Vector3d>& up_device) {
    std::vector<double> b, dip;
    const std::size_t n = std::min(field_ut.size(), up_device.size());
    b.reserve(n);
    dip.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double bn = field_ut[i].norm(), un = up_device[i].norm();
      if (!(bn > 0.0) || !(un > 0.0)) continue;
      b.push_back(bn);
      dip.push_back(std::asin(std::clamp(-field_ut[i].dot(up_device[i]) / (bn * un), -1.0, 1.0)));
    }
    if (b.empty()) return {};
    auto median = [](std::vector<double>& v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    return {median(b), median(dip)};
  }
};

/// Tolerances of the disturbance test (see `magnetic_field_weight`).
struct MagneticDisturbanceSettings {
  /// Relative strength error |(|B| - B_ref) / B_ref| below which the field is trusted fully; the weight
  /// falls linearly to 0 at twice this. WMM2025's own error is ~1 % of the total field; phone
  /// magnetometers after hard-iron calibration read within ~5 %; steel frames change it by 10-50 %.
  double strength_tolerance = 0.10;
  /// Dip error below which the field is trusted fully (weight 0 at twice this). The WMM dip is good
  /// to ~0.2 deg; a phone's tilt from gravity while walking is good to ~2-3 deg.
  double dip_tolerance_rad = 5.0 * gnss::kPi / 180.0;
};

/// Weight in [0, 1] of one magnetometer sample for the heading: 1 when its strength and its dip
/// (angle below the horizontal, from `up_device`, the Up direction in the device frame) match
/// `expected`, falling linearly to 0 at twice the tolerances. Steel structures, cars and lifts bend
/// and scale the field; a sample they touched carries a wrong azimuth.
inline double magnetic_field_weight(const Eigen::Vector3d& field_ut, const Eigen::Vector3d& up_device,
                                    const ExpectedField& expected, const MagneticDisturbanceSettings& s = {}) {
  const double b = field_ut.norm();
  if (!(b > 0.0) || !(expected.total_ut > 0.0)) return 0.0;
  const double dip = std::asin(std::clamp(-field_ut.dot(up_device) / (b * up_device.norm()), -1.0, 1.0));
  auto ramp = [](double err, double tol) { return std::clamp(2.0 - err / tol, 0.0, 1.0); };
  return ramp(std::abs(b - expected.total_ut) / expected.total_ut, s.strength_tolerance) *
         ramp(std::abs(dip - expected.dip_rad), s.dip_tolerance_rad);
}

}  // namespace canyon::pdr
