// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_result.hpp
/// What the SPP solver (gnss/spp_solver.hpp) returns for one epoch: status, position and velocity
/// with their covariances, receiver clocks, DOPs, test statistics and every prepared measurement.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp_measurements.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

/// Largest number of unknowns of the position solution: 3 coordinates + one clock per system.
inline constexpr int kSppMaxUnknowns = 3 + kNumSystems;

/// Outcome of one epoch.
enum class SppStatus : std::uint8_t {
  Ok,                      ///< solved and passed the chi-square test
  NoRedundancy,            ///< solved with exactly as many measurements as unknowns (not checkable)
  TooFewSatellites,        ///< fewer usable measurements than unknowns (+ min_redundancy)
  NoEphemeris,             ///< pseudoranges, but no satellite had an ephemeris
  Diverged,                ///< Gauss-Newton did not converge / non-physical solution
  OutlierRejectionFailed,  ///< chi-square test still fails after the allowed exclusions
  DopTooLarge,             ///< GDOP above settings.max_gdop
};

inline const char* to_string(SppStatus s) noexcept {
  switch (s) {
    case SppStatus::Ok: return "ok";
    case SppStatus::NoRedundancy: return "no redundancy";
    case SppStatus::TooFewSatellites: return "too few satellites";
    case SppStatus::NoEphemeris: return "no ephemeris";
    case SppStatus::Diverged: return "diverged";
    case SppStatus::OutlierRejectionFailed: return "outlier rejection failed";
    case SppStatus::DopTooLarge: return "DOP too large";
  }
  return "?";
}

/// Dilutions of precision (NaN when not computed). GDOP includes every estimated clock.
struct Dop {
  double gdop = std::numeric_limits<double>::quiet_NaN();
  double pdop = std::numeric_limits<double>::quiet_NaN();
  double hdop = std::numeric_limits<double>::quiet_NaN();
  double vdop = std::numeric_limits<double>::quiet_NaN();
  double tdop = std::numeric_limits<double>::quiet_NaN();  ///< of the first estimated clock
};

/// Result of one epoch. Position fields are NaN unless has_position(); velocity fields NaN unless
/// has_velocity.
struct SppEpochResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  std::size_t epoch_index = 0;
  GpsTime time{};
  SppStatus status = SppStatus::TooFewSatellites;

  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Constant(kNaN);
  Eigen::Matrix3d position_cov_m2 = Eigen::Matrix3d::Constant(kNaN);  ///< a-priori (not scaled by chi2/dof)
  /// Receiver clock bias c dt_r per system (m), NaN for systems not estimated (QZSS: the GPS clock
  /// when settings.qzss_uses_gps_clock).
  std::array<double, kNumSystems> clock_bias_m{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};

  bool has_velocity = false;
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Constant(kNaN);
  Eigen::Matrix3d velocity_cov_m2ps2 = Eigen::Matrix3d::Constant(kNaN);
  double clock_drift_mps = kNaN;  ///< c ddt_r (m/s), common to all systems
  int num_rate_used = 0;

  Dop dop{};
  int iterations = 0;     ///< Gauss-Newton iterations of the final solve
  int num_used = 0;       ///< measurements in the position solution
  int num_rejected = 0;   ///< excluded as outliers
  int num_usable = 0;     ///< passed ephemeris and masks
  /// Signals with a physically impossible value (see kMaxPlausiblePseudorange_m): excluded when the
  /// pseudorange or C/N0 is impossible, only the range rate dropped when that is.
  int num_implausible = 0;
  int num_unknowns = 0;
  double chi2 = kNaN;            ///< sum of squared whitened residuals of the used measurements
  double chi2_threshold = kNaN;  ///< quantile it was tested against (NaN if no redundancy)

  std::vector<PreparedMeasurement> measurements;  ///< every selected signal, used or not

  /// A position was computed (Ok, NoRedundancy, OutlierRejectionFailed, DopTooLarge): the best
  /// estimate of the epoch, possibly unchecked or failing a check (see `passed_checks`).
  bool has_position() const noexcept {
    return status == SppStatus::Ok || status == SppStatus::NoRedundancy ||
           status == SppStatus::OutlierRejectionFailed || status == SppStatus::DopTooLarge;
  }
  /// The position passed the chi-square test (redundancy >= 1) and the GDOP limit.
  bool passed_checks() const noexcept { return status == SppStatus::Ok; }
  int redundancy() const noexcept { return num_used - num_unknowns; }
};

}  // namespace canyon::gnss
