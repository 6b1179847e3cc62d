// SPDX-License-Identifier: MIT
#pragma once
/// \file ionosphere.hpp
/// Broadcast ionosphere models: GPS Klobuchar (IS-GPS-200 §20.3.3.5.2.5), the BeiDou variant of
/// Klobuchar (BDS-SIS-ICD-B1I §5.2.4.7: geographic latitude of a 375 km pierce point, one-layer
/// slant factor), and frequency scaling (f_ref / f)^2 of a first-order ionospheric group delay.
/// Galileo NeQuick-G coefficients are carried (`NequickCoefficients`) but the NeQuick-G model is
/// not implemented; use Klobuchar (GPS coefficients) for Galileo too.

#include <array>
#include <cmath>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

/// Eight Klobuchar coefficients: alpha (s, s/sc, s/sc^2, s/sc^3), beta (s, s/sc, ...).
struct KlobucharCoefficients {
  std::array<double, 4> alpha{};
  std::array<double, 4> beta{};
  bool valid() const noexcept {
    double s = 0.0;
    for (int i = 0; i < 4; ++i) s += std::fabs(alpha[i]) + std::fabs(beta[i]);
    return s > 0.0;
  }
};

/// Galileo NeQuick-G effective ionisation level coefficients ai0, ai1, ai2 (sfu, sfu/deg, sfu/deg^2).
struct NequickCoefficients {
  std::array<double, 3> ai{};
  bool valid() const noexcept { return ai[0] != 0.0 || ai[1] != 0.0 || ai[2] != 0.0; }
};

/// GPS Klobuchar L1 ionospheric delay (m) for a receiver at `rx` (geodetic), a satellite at
/// `azel`, GPS time `t`. Same algorithm and arithmetic as IS-GPS-200 Figure 20-4 (and RTKLIB's
/// ionmodel); zero below the horizon or for receivers below -1 km.
inline double klobuchar_delay_m(const KlobucharCoefficients& c, const Geodetic& rx, const AzEl& azel,
                                const GpsTime& t) noexcept {
  if (rx.height_m < -1e3 || azel.elevation_rad <= 0.0) return 0.0;
  const double el_sc = azel.elevation_rad / kPi;
  // Earth-centred angle (semicircles), pierce-point latitude/longitude (semicircles).
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;
  double phi_i = rx.lat_rad / kPi + psi * std::cos(azel.azimuth_rad);
  if (phi_i > 0.416) phi_i = 0.416;
  if (phi_i < -0.416) phi_i = -0.416;
  const double lam_i = rx.lon_rad / kPi + psi * std::sin(azel.azimuth_rad) / std::cos(phi_i * kPi);
  const double phi_m = phi_i + 0.064 * std::cos((lam_i - 1.617) * kPi);  // geomagnetic latitude
  double local_t = 43200.0 * lam_i + t.tow_s();
  local_t -= std::floor(local_t / 86400.0) * 86400.0;
  const double f = 1.0 + 16.0 * std::pow(0.53 - el_sc, 3.0);  // obliquity factor
  double amp = c.alpha[0] + phi_m * (c.alpha[1] + phi_m * (c.alpha[2] + phi_m * c.alpha[3]));
  double per = c.beta[0] + phi_m * (c.beta[1] + phi_m * (c.beta[2] + phi_m * c.beta[3]));
  if (amp < 0.0) amp = 0.0;
  if (per < 72000.0) per = 72000.0;
  const double x = 2.0 * kPi * (local_t - 50400.0) / per;
  const double delay_s =
      std::fabs(x) < 1.57 ? 5e-9 + amp * (1.0 + x * x * (-0.5 + x * x / 24.0)) : 5e-9;
  return kSpeedOfLight_mps * f * delay_s;
}

/// BeiDou Klobuchar B1I ionospheric delay (m) (BDS-SIS-ICD-B1I v3.0 §5.2.4.7): the vertical delay at
/// the 375 km pierce point uses the geographic latitude and the BDT local time; the slant factor is
/// 1/sqrt(1 - (R cos E / (R + h))^2) with R = 6378 km.
inline double beidou_klobuchar_delay_m(const KlobucharCoefficients& c, const Geodetic& rx, const AzEl& azel,
                                       const GpsTime& t) noexcept {
  if (rx.height_m < -1e3 || azel.elevation_rad <= 0.0) return 0.0;
  constexpr double kR = 6378.0e3, kH = 375.0e3;
  const double e = azel.elevation_rad, a = azel.azimuth_rad;
  const double psi = kPi / 2.0 - e - std::asin(kR / (kR + kH) * std::cos(e));  // rad
  const double phi_m = std::asin(std::sin(rx.lat_rad) * std::cos(psi) +
                                 std::cos(rx.lat_rad) * std::sin(psi) * std::cos(a));
  const double lam_m = rx.lon_rad + std::asin(std::sin(psi) * std::sin(a) / std::cos(phi_m));
  double tl = t.bdt_tow_s() + lam_m * 43200.0 / kPi;
  tl -= std::floor(tl / 86400.0) * 86400.0;
  const double p = std::fabs(phi_m / kPi);  // semicircles
  double a2 = c.alpha[0] + p * (c.alpha[1] + p * (c.alpha[2] + p * c.alpha[3]));
  double a4 = c.beta[0] + p * (c.beta[1] + p * (c.beta[2] + p * c.beta[3]));
  if (a2 < 0.0) a2 = 0.0;
  if (a4 >= 172800.0) a4 = 172800.0;
  if (a4 < 72000.0) a4 = 72000.0;
  const double iz = std::fabs(tl - 50400.0) < a4 / 4.0 ? 5e-9 + a2 * std::cos(2.0 * kPi * (tl - 50400.0) / a4)
                                                      : 5e-9;
  const double ratio = kR / (kR + kH) * std::cos(e);
  return kSpeedOfLight_mps * iz / std::sqrt(1.0 - ratio * ratio);
}

/// First-order ionospheric group delay scales with 1/f^2: delay(f) = delay(f_ref) (f_ref / f)^2.
constexpr double scale_iono_delay(double delay_ref_m, double f_ref_hz, double f_hz) noexcept {
  return delay_ref_m * (f_ref_hz / f_hz) * (f_ref_hz / f_hz);
}

}  // namespace canyon::gnss
