// SPDX-License-Identifier: MIT
#pragma once
/// \file epoch_solution.hpp
/// What every method returns: one row per input epoch, with a status where it had no solution,
/// and the inputs all methods share (the prepared GNSS epochs and the PDR displacements).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/carrier_continuity.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::methods {

enum class SolutionStatus {
  Ok,            ///< estimated with GNSS measurements at this epoch
  MotionOnly,    ///< no usable GNSS at this epoch: carried by the motion/PDR factors or the filter
  NoSolution,    ///< nothing determines the state (reported, never dropped)
  /// A position was estimated but fails an integrity check (methods/integrity.hpp): height outside
  /// the plausible band, a speed no phone moves at, or post-fit pseudorange residuals failing the
  /// chi-square test. Its position is still written (nothing is lost) and `detail` names the check;
  /// it is not counted as available (evaluation.hpp).
  Suspect,
};
inline const char* to_string(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::Ok: return "ok";
    case SolutionStatus::MotionOnly: return "motion_only";
    case SolutionStatus::NoSolution: return "no_solution";
    case SolutionStatus::Suspect: return "suspect";
  }
  return "?";
}

struct EpochSolution {
  gnss::GpsTime time;
  SolutionStatus status = SolutionStatus::NoSolution;
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double sigma_h_m = std::numeric_limits<double>::quiet_NaN();  ///< horizontal 1-σ (√(σ_E² + σ_N²))
  /// The position's covariance (m²) in the local East-North-Up frame at `position_ecef_m`; NaN where
  /// the method has none. sigma_h_m is √(C_EE + C_NN) of it.
  Eigen::Matrix3d covariance_enu_m2 = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  int num_sats = 0;    ///< GNSS measurements used at this epoch
  std::string detail;  ///< why a status is not Ok

  /// Sets covariance_enu_m2 and sigma_h_m from an ECEF position covariance, rotated to ENU at
  /// position_ecef_m (which must be set first). A covariance that is not finite leaves both NaN.
  void set_position_covariance_ecef(const Eigen::Matrix3d& cov_ecef_m2) {
    if (!cov_ecef_m2.allFinite() || !position_ecef_m.allFinite()) return;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(position_ecef_m);
    const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    covariance_enu_m2 = R * cov_ecef_m2 * R.transpose();
    sigma_h_m = std::sqrt(std::max(0.0, covariance_enu_m2(0, 0) + covariance_enu_m2(1, 1)));
  }
  /// Vertical 1-σ (√C_UU), NaN without a covariance.
  double sigma_up_m() const {
    const double c = covariance_enu_m2(2, 2);
    return std::isfinite(c) ? std::sqrt(std::max(0.0, c)) : std::numeric_limits<double>::quiet_NaN();
  }
};

/// The PDR displacement between GNSS epoch k−1 and k (eq. (11)), in ECEF, with its covariance,
/// and the same in the local East-North-Up frame with the rotation between the two (the calibrated
/// PDR factor, factors/pdr_calibration_factor.hpp, rotates the ENU displacement by the heading
/// offset before eq. (11)). The ENU members are NaN when only the ECEF ones were set; the factor
/// builders then take them from the ECEF ones at the epoch's position (methods/epoch_factors.hpp).
struct PdrDisplacement {
  bool valid = false;
  Eigen::Vector3d delta_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Identity();
  int steps = 0;
  Eigen::Vector3d delta_enu_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix3d covariance_enu_m2 = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Rᵀ: ENU at the reference position to ECEF (delta_ecef_m = enu_to_ecef · delta_enu_m).
  Eigen::Matrix3d enu_to_ecef = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double distance_m = std::numeric_limits<double>::quiet_NaN();  ///< path length walked (Σ f_i l_i)
};

/// One block of the PDR calibration estimated in the graph (factors/pdr_calibration_factor.hpp):
/// the stride scale and heading offset that apply to the epochs [t_begin, t_end], with 1-σ from the
/// marginal covariances (NaN where they are unavailable, or for a quantity not estimated).
struct PdrCalibrationSample {
  gnss::GpsTime t_begin, t_end;
  int epochs = 0;                                                 ///< PDR factors that use the block
  double stride_scale = std::numeric_limits<double>::quiet_NaN();
  double stride_scale_sigma = std::numeric_limits<double>::quiet_NaN();
  double heading_offset_rad = std::numeric_limits<double>::quiet_NaN();  ///< wrapped to (−π, π]
  double heading_offset_sigma_rad = std::numeric_limits<double>::quiet_NaN();
};

/// Everything the methods need, prepared once: per GNSS epoch the SPP result (with every prepared
/// measurement: corrected pseudoranges, satellite states, σ) and, when IMU data were given, the PDR
/// displacement from the previous epoch.
struct MethodInput {
  std::vector<gnss::SppEpochResult> epochs;
  std::vector<PdrDisplacement> pdr;  ///< empty, or one per epoch (entry 0 unused)
  /// Empty, or one per epoch: 1 where the receiver clock restarted between epoch k−1 and k
  /// (Android HardwareClockDiscontinuityCount changed, RINEX epoch flag 1, or a jump of the
  /// single-point clock far beyond its drift). No clock-bias continuity is assumed across it.
  std::vector<std::uint8_t> clock_reset;
  /// Empty, or one per epoch: c times the clock estimate the receiver removed from the epoch's
  /// measurements (gnss::ObsEpoch::receiver_clock_steering_s, m). Between epochs of one clock
  /// segment the pseudorange clock bias changes by drift·dt minus the change of this value.
  std::vector<double> clock_steering_m;
  /// Epoch intervals where IMU data were given but did not cover them (IMU gap or a different
  /// clock origin): their PDR displacement is left invalid (counted here, reported by the tool).
  std::size_t pdr_uncovered = 0;
  /// True when the PDR headings are relative to the device (no magnetometer,
  /// pdr::HeadingReference::device): their directions are not geographic and enter a method only
  /// through an estimated heading offset (pdr_calibration with heading; methods/epoch_factors.hpp).
  bool pdr_device_heading = false;
  /// The carrier-phase links between consecutive epochs (gnss/carrier_continuity.hpp: links of
  /// epoch t to t − 1 at carrier.begin_of(t)..end_of(t)); empty when not computed (no TDCP factors).
  gnss::CarrierLinkSeries carrier;
  bool has_imu() const { return !pdr.empty(); }
  bool clock_reset_at(std::size_t k) const { return k < clock_reset.size() && clock_reset[k] != 0; }
  /// Change of clock_steering_m from epoch j to epoch k (0 when the source steers nothing).
  double clock_steering_step_m(std::size_t j, std::size_t k) const {
    return k < clock_steering_m.size() && j < clock_steering_m.size() ? clock_steering_m[k] - clock_steering_m[j] : 0.0;
  }
};

/// The kind of a GNSS residual: pseudorange (m) or Doppler as range rate (m/s).
enum class ResidualKind : std::uint8_t { pseudorange, doppler };
/// The name the result files give the kind ("pseudorange_m", "doppler_mps").
inline const char* to_string(ResidualKind k) { return k == ResidualKind::pseudorange ? "pseudorange_m" : "doppler_mps"; }

/// One measurement's residual after a solve, with the epoch and satellite it belongs to.
struct ResidualRecord {
  gnss::GpsTime time;
  gnss::SatId sat{};
  ResidualKind kind = ResidualKind::pseudorange;
  double value = std::numeric_limits<double>::quiet_NaN();  ///< m (pseudorange) or m/s (Doppler)
};

/// Residuals (measured − modelled) after a solve: the values of each kind (the paper's Fig. 14
/// histograms) and, per measurement, the same values with time and satellite.
/// Invariant when `records` is not empty: the records of kind pseudorange, in order, carry exactly
/// the values of `pseudorange_m`, and those of kind doppler exactly `doppler_mps`. A producer that
/// cannot name the satellites leaves `records` empty (add() without a satellite never fills it).
struct Residuals {
  std::vector<double> pseudorange_m;
  std::vector<double> doppler_mps;
  std::vector<ResidualRecord> records;
  /// Appends `value` to the vector of its kind and, with the record, to `records`.
  void add(ResidualKind kind, const gnss::GpsTime& time, const gnss::SatId& sat, double value) {
    (kind == ResidualKind::pseudorange ? pseudorange_m : doppler_mps).push_back(value);
    records.push_back({time, sat, kind, value});
  }
};

/// What the integrity checks (methods/integrity.hpp) found in one method's rows, with the bounds
/// they applied. A row failing several checks counts once in `suspect` and once per check.
struct IntegrityCounts {
  int checked = 0;    ///< rows with a position that were checked
  int suspect = 0;    ///< rows called suspect
  int height = 0;     ///< ... with a height outside [min_height_m, max_height_m]
  int speed = 0;      ///< ... with a speed above max_speed_mps
  int residuals = 0;  ///< ... whose pseudorange residuals failed the chi-square test
  double min_height_m = NAN, max_height_m = NAN, max_speed_mps = NAN, chi2_alpha = NAN;
};

/// One line for a warning, empty when no row is suspect: "3 of 120 positioned epochs suspect
/// (height outside [-500, 9000] m: 3, speed above 100 m/s: 1, residual chi-square at 1e-06: 0)".
inline std::string integrity_summary(const IntegrityCounts& c) {
  if (c.suspect == 0) return {};
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%d of %d positioned epochs suspect (height outside [%g, %g] m: %d, speed above %g m/s: %d, "
                "residual chi-square at %g: %d)",
                c.suspect, c.checked, c.min_height_m, c.max_height_m, c.height, c.max_speed_mps, c.speed, c.chi2_alpha,
                c.residuals);
  return buf;
}

struct MethodResult {
  std::vector<EpochSolution> solutions;  ///< one per input epoch, same order
  Residuals residuals;
  std::string summary;  ///< solver summary or filter statistics
  /// The run's a-posteriori variance factor σ̂0² (solvers/variance_factor.hpp for the factor graphs;
  /// NaN where the method has none) and the factor its reported position covariances were scaled by
  /// (MethodConfig::covariance_scale; 1: the raw covariance).
  double variance_factor = std::numeric_limits<double>::quiet_NaN();
  double covariance_scale = 1.0;
  /// Factor graphs with covariance = correlated: the pooled lag-1 autocorrelation ρ_1 of the
  /// satellites' residuals and the lags summed (methods/detail/covariance_inflation.hpp); else 0.
  double residual_correlation = 0.0;
  int residual_correlation_lags = 0;
  double solve_s = 0;
  IntegrityCounts integrity;  ///< what methods/integrity.hpp called suspect in `solutions`
  /// Factor-graph methods: the factors of the solved graph by kind (methods/epoch_factors.hpp,
  /// count_factors: "pseudorange", "doppler", "clock_bias", ...); kinds absent are not listed.
  std::map<std::string, std::size_t> factor_counts;
  /// The PDR calibration over time (FGO-PDR methods with pdr_calibration other than none), one
  /// entry per calibration block in time order; empty otherwise.
  std::vector<PdrCalibrationSample> pdr_calibration;
};

/// Scales every row's position covariance by `scale` (variances × scale, sigma_h_m × √scale): the
/// methods' a-posteriori variance factor (MethodConfig::covariance_scale).
inline void scale_position_covariances(std::vector<EpochSolution>& sol, double scale) {
  if (scale == 1.0) return;
  for (EpochSolution& s : sol) {
    s.covariance_enu_m2 *= scale;
    s.sigma_h_m *= std::sqrt(scale);
  }
}

/// Rows of a track with status `s`.
inline int count_status(const std::vector<EpochSolution>& sol, SolutionStatus s) {
  int n = 0;
  for (const auto& e : sol) n += e.status == s;
  return n;
}

}  // namespace canyon::methods
