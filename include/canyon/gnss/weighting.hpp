// SPDX-License-Identifier: MIT
#pragma once
/// \file weighting.hpp
/// Measurement masks and the goGPS elevation / C/N0 weighting model that the paper uses for the
/// pseudorange and Doppler covariances (paper §III-B, eq. (4) and (7), ref. [41]: Realini &
/// Reguzzoni 2013, goGPS; same function and parameters in Hsu's GraphGNSSLib cofactorMatrixCal).
///
/// goGPS model (weights == 3 in goGPS cofactor_matrix_SA.m). With C/N0 s in dB-Hz, elevation E:
///   q(s, E) = 1 / sin^2(E) * 10^(-(s - T)/a) * [ (A / 10^(-(F - T)/a) - 1) / (F - T) * (s - T) + 1 ]  if s < T
///   q(s, E) = 1                                                                                 if s >= T
/// with T = 50 dB-Hz (above: "excellent", unit cofactor), F = 10 dB-Hz, A = 30 (cofactor at s = F),
/// a = 30 dB. q is the cofactor: variance = sigma0^2 q, weight = 1 / q. The paper multiplies the
/// Doppler covariance by a fixed factor (10 in the text; see paper eq. (7)).
/// Note: as in goGPS, 1/sin^2(E) is applied only for s < T; for s >= T the cofactor is 1 whatever
/// the elevation.

#include <cmath>

#include <canyon/gnss/constants.hpp>

namespace canyon::gnss {

/// Observation masks (paper §II: elevation 15 deg, "SNR" 20 dB-Hz).
struct MeasurementMask {
  double min_elevation_rad = 15.0 * kDegToRad;
  double min_cn0_dbhz = 20.0;
  bool accepts(double elevation_rad, double cn0_dbhz) const noexcept {
    return elevation_rad >= min_elevation_rad && cn0_dbhz >= min_cn0_dbhz;
  }
};

/// Parameters of the goGPS weighting function.
struct GoGpsWeighting {
  double threshold_dbhz = 50.0;  ///< T
  double floor_dbhz = 10.0;      ///< F
  double cofactor_at_floor = 30.0;  ///< A
  double slope_db = 30.0;        ///< a
  double sigma0_m = 1.0;         ///< unit-weight standard deviation (m) that turns q into a variance

  /// Cofactor q(s, E) (dimensionless, >= 1 for s < T).
  double cofactor(double cn0_dbhz, double elevation_rad) const noexcept {
    if (cn0_dbhz >= threshold_dbhz) return 1.0;
    const double s = cn0_dbhz - threshold_dbhz;
    const double k = (cofactor_at_floor / std::pow(10.0, -(floor_dbhz - threshold_dbhz) / slope_db) - 1.0) /
                     (floor_dbhz - threshold_dbhz);
    const double se = std::sin(elevation_rad);
    return std::pow(10.0, -s / slope_db) * (k * s + 1.0) / (se * se);
  }
  /// Variance (m^2) = sigma0^2 q.
  double variance_m2(double cn0_dbhz, double elevation_rad) const noexcept {
    return sigma0_m * sigma0_m * cofactor(cn0_dbhz, elevation_rad);
  }
  double sigma_m(double cn0_dbhz, double elevation_rad) const noexcept {
    return std::sqrt(variance_m2(cn0_dbhz, elevation_rad));
  }
};

/// A phone's pseudorange σ from its C/N0 alone (canyon's alternative to goGPS, SppWeighting::Cn0):
///   σ² = floor² + noise² · 10^(−C/N0 / 10)
/// The second term is the form of a delay-lock loop's thermal noise (variance ∝ 1 / (C/N0) in
/// linear units); in a street it also stands for the multipath and reflections that arrive weak.
/// The floor holds what does not depend on the signal's strength (broadcast orbit and clock,
/// atmosphere residuals, strong multipath). Fitted on the GSDC 2021 Pixel 5 drive (Mountain View,
/// phone in a car, GPS L1): its pseudorange errors at the true horizontal position (a clock and a
/// height offset fitted per epoch, the truth's heights being off), robust σ (1.4826 MAD) in 2 dB-Hz
/// bins from 22 to 44 dB-Hz, best fit in log σ (`ctest -R Cn0Weighting -V` prints the bins and the
/// fit; docs/weighting.md). The errors fall from 17.1 m at 23 dB-Hz to 4.2 m above 36 dB-Hz. Unlike
/// goGPS there is no 1/sin²E: a phone's C/N0 already falls with elevation (antenna gain, blockage),
/// and the model takes the error's growth from the C/N0 alone.
struct Cn0Weighting {
  double floor_m = 3.5;
  double noise_m = 197.0;  ///< σ of the C/N0 term at 0 dB-Hz, m (10^(−C/N0/20) times this at C/N0)
  double variance_m2(double cn0_dbhz) const noexcept {
    return floor_m * floor_m + noise_m * noise_m * std::pow(10.0, -cn0_dbhz / 10.0);
  }
};

}  // namespace canyon::gnss
