// SPDX-License-Identifier: MIT
#pragma once
/// \file troposphere.hpp
/// Tropospheric delay: Saastamoinen zenith delays with a standard atmosphere (RTKLIB tropmodel
/// conventions: pressure 1013.25 hPa and 15 degC at sea level, lapse 6.5 K/km, relative humidity
/// as a fraction), and the Niell (1996) mapping functions.

#include <cmath>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

/// Standard-atmosphere surface values at ellipsoidal height h (clipped at 0): pressure (hPa),
/// temperature (K), water-vapour partial pressure (hPa) for relative humidity `humidity` (0..1).
struct StandardAtmosphere {
  double pressure_hpa, temperature_k, water_vapour_hpa;
};
inline StandardAtmosphere standard_atmosphere(double height_m, double humidity = 0.7) noexcept {
  const double h = height_m < 0.0 ? 0.0 : height_m;
  StandardAtmosphere s;
  s.pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  s.temperature_k = 15.0 - 6.5e-3 * h + 273.16;
  s.water_vapour_hpa = 6.108 * humidity * std::exp((17.15 * s.temperature_k - 4684.0) / (s.temperature_k - 38.45));
  return s;
}

/// Saastamoinen slant delay (m) with the 1/cos(z) mapping of the original model: hydrostatic
/// 0.0022768 P / (1 - 0.00266 cos 2phi - 0.00028 h_km) and wet 0.002277 (1255/T + 0.05) e.
/// Zero for el <= 0 and outside -100 m .. 10 km (as RTKLIB).
inline double saastamoinen_delay_m(const Geodetic& rx, double elevation_rad, double humidity = 0.7) noexcept {
  if (rx.height_m < -100.0 || rx.height_m > 1e4 || elevation_rad <= 0.0) return 0.0;
  const double h = rx.height_m < 0.0 ? 0.0 : rx.height_m;
  const StandardAtmosphere a = standard_atmosphere(h, humidity);
  const double cos_z = std::cos(kPi / 2.0 - elevation_rad);
  const double dry = 0.0022768 * a.pressure_hpa / (1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h / 1e3) / cos_z;
  const double wet = 0.002277 * (1255.0 / a.temperature_k + 0.05) * a.water_vapour_hpa / cos_z;
  return dry + wet;
}

/// Zenith hydrostatic and wet delays (m) of the Saastamoinen model.
struct ZenithDelay {
  double hydrostatic_m, wet_m;
};
inline ZenithDelay saastamoinen_zenith(const Geodetic& rx, double humidity = 0.7) noexcept {
  const double h = rx.height_m < 0.0 ? 0.0 : rx.height_m;
  const StandardAtmosphere a = standard_atmosphere(h, humidity);
  return {0.0022768 * a.pressure_hpa / (1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h / 1e3),
          0.002277 * (1255.0 / a.temperature_k + 0.05) * a.water_vapour_hpa};
}

/// Niell mapping function values.
struct MappingFactors {
  double hydrostatic, wet;
};

namespace detail {
inline double niell_interp(const double (&c)[5], double lat_deg) noexcept {
  const int i = static_cast<int>(lat_deg / 15.0);
  if (i < 1) return c[0];
  if (i > 4) return c[4];
  return c[i - 1] * (1.0 - lat_deg / 15.0 + i) + c[i] * (lat_deg / 15.0 - i);
}
inline double marini(double el, double a, double b, double c) noexcept {
  const double s = std::sin(el);
  return (1.0 + a / (1.0 + b / (1.0 + c))) / (s + (a / (s + b / (s + c))));
}
}  // namespace detail

/// Niell (1996) mapping functions (J. Geophys. Res. 101(B2), Table 3) with the height correction;
/// the day-of-year phase is counted from 28 January and shifted by half a year south of the equator.
inline MappingFactors niell_mapping(const GpsTime& t, const Geodetic& rx, double elevation_rad) noexcept {
  if (elevation_rad <= 0.0) return {0.0, 0.0};
  static constexpr double kHydAvg[3][5] = {
      {1.2769934E-3, 1.2683230E-3, 1.2465397E-3, 1.2196049E-3, 1.2045996E-3},
      {2.9153695E-3, 2.9152299E-3, 2.9288445E-3, 2.9022565E-3, 2.9024912E-3},
      {62.610505E-3, 62.837393E-3, 63.721774E-3, 63.824265E-3, 64.258455E-3}};
  static constexpr double kHydAmp[3][5] = {
      {0.0, 1.2709626E-5, 2.6523662E-5, 3.4000452E-5, 4.1202191E-5},
      {0.0, 2.1414979E-5, 3.0160779E-5, 7.2562722E-5, 11.723375E-5},
      {0.0, 9.0128400E-5, 4.3497037E-5, 84.795348E-5, 170.37206E-5}};
  static constexpr double kWet[3][5] = {
      {5.8021897E-4, 5.6794847E-4, 5.8118019E-4, 5.9727542E-4, 6.1641693E-4},
      {1.4275268E-3, 1.5138625E-3, 1.4572752E-3, 1.5007428E-3, 1.7599082E-3},
      {4.3472961E-2, 4.6729510E-2, 4.3908931E-2, 4.4626982E-2, 5.4736038E-2}};
  static constexpr double kHeight[3] = {2.53E-5, 5.49E-3, 1.14E-3};
  const double lat_deg = rx.lat_rad * kRadToDeg;
  // Day of year (1-based, fractional) in GPST, as RTKLIB time2doy.
  const Calendar cal = t.to_calendar();
  const GpsTime jan1 = GpsTime::from_calendar(cal.year, 1, 1, 0, 0, 0.0);
  const double doy = (t - jan1) / 86400.0 + 1.0;
  const double y = (doy - 28.0) / 365.25 + (lat_deg < 0.0 ? 0.5 : 0.0);
  const double cosy = std::cos(2.0 * kPi * y);
  const double alat = std::fabs(lat_deg);
  double ah[3], aw[3];
  for (int i = 0; i < 3; ++i) {
    ah[i] = detail::niell_interp(kHydAvg[i], alat) - detail::niell_interp(kHydAmp[i], alat) * cosy;
    aw[i] = detail::niell_interp(kWet[i], alat);
  }
  const double dm = (1.0 / std::sin(elevation_rad) - detail::marini(elevation_rad, kHeight[0], kHeight[1], kHeight[2])) *
                    rx.height_m / 1e3;
  return {detail::marini(elevation_rad, ah[0], ah[1], ah[2]) + dm, detail::marini(elevation_rad, aw[0], aw[1], aw[2])};
}

/// Saastamoinen zenith delays mapped with Niell: the recommended slant delay (m) for SPP.
inline double tropo_delay_niell_m(const GpsTime& t, const Geodetic& rx, double elevation_rad,
                                  double humidity = 0.7) noexcept {
  if (rx.height_m < -100.0 || rx.height_m > 1e4 || elevation_rad <= 0.0) return 0.0;
  const ZenithDelay z = saastamoinen_zenith(rx, humidity);
  const MappingFactors m = niell_mapping(t, rx, elevation_rad);
  return z.hydrostatic_m * m.hydrostatic + z.wet_m * m.wet;
}

}  // namespace canyon::gnss
