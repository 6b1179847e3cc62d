// SPDX-License-Identifier: MIT
#pragma once
/// \file pseudorange_model.hpp
/// The code pseudorange model of single-point positioning (as RTKLIB's rescode / the paper's
/// eq. (5) h(p_r, p^s, delta_r)), from a satellite state and a receiver position:
///   P = |p^s - p_r| + sagnac + c dt_r - c (dt^s - TGD_band) + I_f + T + noise
/// with the transmit-frame satellite position (Sagnac as the range term), broadcast ionosphere
/// scaled to the carrier and Saastamoinen troposphere (optionally mapped with Niell).
/// Receiver clock and inter-system biases are left to the estimator.

#include <cmath>
#include <optional>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/gnss/troposphere.hpp>

namespace canyon::gnss {

/// Choice of atmosphere corrections.
struct AtmosphereSettings {
  bool ionosphere = true;
  bool troposphere = true;
  /// GPS Klobuchar coefficients; used for every system (scaled by (f_L1 / f)^2) unless BeiDou has its own.
  KlobucharCoefficients klobuchar;
  /// If set, BeiDou signals use the BDS Klobuchar variant with these (BDSA/BDSB), scaled from B1I.
  std::optional<KlobucharCoefficients> beidou_klobuchar;
  bool niell_mapping = false;  ///< Saastamoinen zenith delays + Niell instead of 1/cos(z)
  double humidity = 0.7;       ///< relative humidity of the standard atmosphere (RTKLIB default 0.7)
};

/// The modelled terms of one code measurement (all in metres).
struct PseudorangeTerms {
  AzEl azel;
  double range_m = 0.0;      ///< geometric range incl. the Sagnac term
  double sat_clock_m = 0.0;  ///< c (dt^s - TGD_band)
  double iono_m = 0.0;       ///< ionospheric group delay on this carrier
  double tropo_m = 0.0;      ///< slant tropospheric delay

  /// Modelled pseudorange for receiver clock bias c dt_r (m).
  double predicted_m(double receiver_clock_m) const noexcept {
    return range_m + receiver_clock_m - sat_clock_m + iono_m + tropo_m;
  }
  /// The measurement with the satellite clock and atmosphere removed: range + c dt_r + noise.
  double corrected_pseudorange_m(double pseudorange_m) const noexcept {
    return pseudorange_m + sat_clock_m - iono_m - tropo_m;
  }
};

/// Terms for a signal on carrier `carrier_hz` received at `t` by a receiver at `rx_ecef` (`rx_geo`
/// its geodetic position). Receivers at the Earth's centre (not yet initialised) get no atmosphere.
inline PseudorangeTerms pseudorange_terms(const SatelliteState& s, const Eigen::Vector3d& rx_ecef, const Geodetic& rx_geo,
                                          double carrier_hz, const GpsTime& t, const AtmosphereSettings& atm = {}) {
  PseudorangeTerms out;
  const bool initialised = rx_ecef.squaredNorm() > 1e12;  // |rx| > 1000 km
  out.azel = initialised ? azimuth_elevation(rx_ecef, rx_geo, s.position_m) : AzEl{0.0, kPi / 2.0};
  out.range_m = geometric_range_m(s.position_m, rx_ecef, earth_rotation_rate(s.sat.system));
  out.sat_clock_m = kSpeedOfLight_mps * s.code_clock_bias_s();
  if (!initialised) return out;
  if (atm.ionosphere) {
    if (s.sat.system == System::BeiDou && atm.beidou_klobuchar) {
      out.iono_m = scale_iono_delay(beidou_klobuchar_delay_m(*atm.beidou_klobuchar, rx_geo, out.azel, t), kFreqB1I_hz,
                                    carrier_hz);
    } else if (atm.klobuchar.valid()) {
      out.iono_m = scale_iono_delay(klobuchar_delay_m(atm.klobuchar, rx_geo, out.azel, t), kFreqL1_hz, carrier_hz);
    }
  }
  if (atm.troposphere) {
    out.tropo_m = atm.niell_mapping ? tropo_delay_niell_m(t, rx_geo, out.azel.elevation_rad, atm.humidity)
                                    : saastamoinen_delay_m(rx_geo, out.azel.elevation_rad, atm.humidity);
  }
  return out;
}

}  // namespace canyon::gnss
