// SPDX-License-Identifier: MIT
#pragma once
/// \file spp.hpp
/// Single-point positioning (SPP) from code pseudoranges and Doppler / pseudorange rates with
/// broadcast ephemerides: the front end every canyon method shares and the epoch-wise baseline.
///
/// Two layers:
///  - `prepare_epoch(...)` turns one epoch of an ObservationLog into `PreparedMeasurement`s: one signal
///    per satellite (priority list per system), satellite state at transmission (satellite_state.hpp),
///    pseudorange corrected for the satellite clock (relativity and group delay included), Klobuchar
///    ionosphere scaled to the carrier and Saastamoinen troposphere at a given receiver position,
///    elevation / azimuth, masks, goGPS sigma (paper §III-B, eq. (4)). The factor-graph methods call it
///    with their own receiver position and build their factors from exactly these records.
///  - `solve_spp_epoch(...)` / `solve_spp(...)`: Gauss-Newton weighted least squares on ECEF position
///    and one receiver clock per constellation present, chi-square global test with iterative
///    exclusion of the largest normalised residual (RAIM-like fault detection and exclusion), then
///    velocity and clock drift from range rates by weighted least squares, DOPs, per-satellite
///    residuals. `solve_spp` returns exactly one result per input epoch, with a status.
///
/// Measurement model (same as canyon's PseudorangeFactor / DopplerFactor, so the records plug in):
///   corrected_pseudorange = P + c (dt^s - TGD) - I - T = |p^s - p_r| + s(p_r) + c dt_r,sys + e
///   corrected_range_rate  = rr + c ddt^s              = e_LOS^T (v^s - v_r) + ds/dt + c ddt_r + e
/// with p^s, v^s in the ECEF frame of transmission and s the first-order Sagnac term
/// omega_e (x^s y_r - y^s x_r) / c (satellite_state.hpp).
///
/// Noise: sigma^2 = goGPS(C/N0, E) (weighting.hpp, with its sigma0) + optional broadcast-model terms
/// (URA, a fraction of the ionospheric correction, a troposphere term), see `SppSettings`.
/// Only the Eigen core and the standard library are used; no factor-graph engine.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "canyon/gnss/constants.hpp"
#include "canyon/gnss/ephemeris_store.hpp"
#include "canyon/gnss/frames.hpp"
#include "canyon/gnss/ionosphere.hpp"
#include "canyon/gnss/observation.hpp"
#include "canyon/gnss/satellite.hpp"
#include "canyon/gnss/satellite_state.hpp"
#include "canyon/gnss/time.hpp"
#include "canyon/gnss/troposphere.hpp"
#include "canyon/gnss/weighting.hpp"

namespace canyon::gnss {

/// Largest number of unknowns of the position solution: 3 coordinates + one clock per system.
inline constexpr int kSppMaxUnknowns = 3 + kNumSystems;

/// Tropospheric model of the SPP front end.
enum class TroposphereModel : std::uint8_t {
  None,
  Saastamoinen,       ///< Saastamoinen with its own 1/cos(z) mapping (what RTKLIB's rnx2rtkp uses)
  SaastamoinenNiell,  ///< Saastamoinen zenith delays with the Niell mapping functions
};

/// How the measurement variance is formed.
enum class SppWeighting : std::uint8_t {
  GoGps,      ///< goGPS C/N0-elevation cofactor (paper eq. (4)) x sigma0^2, plus model terms
  Elevation,  ///< sigma0^2 / sin^2(E), plus model terms (C/N0 ignored)
  Equal,      ///< sigma0^2 for all (plus model terms)
};

/// Settings of prepare_epoch and the SPP solver. Defaults: the paper's masks (15 deg, 20 dB-Hz),
/// GPS+GLONASS+Galileo+BeiDou+QZSS L1-band codes, goGPS weighting.
struct SppSettings {
  /// Systems to use (index = System). SBAS (no ranging model here) and NavIC off by default.
  std::array<bool, kNumSystems> use_system = {true, true, true, true, true, false, false};
  /// Signals in order of preference per system (RINEX 3 band + attribute). With
  /// `one_signal_per_satellite` the first available one is taken; otherwise every listed signal with a
  /// pseudorange becomes a measurement (then signals of one system share its clock: inter-frequency
  /// code biases are not estimated).
  std::array<std::vector<SignalCode>, kNumSystems> signal_priority = default_signal_priority();
  bool one_signal_per_satellite = true;

  MeasurementMask mask{};         ///< elevation 15 deg, C/N0 20 dB-Hz (paper §II)
  /// A missing C/N0 (e.g. RINEX file without S observations) passes the C/N0 mask and is weighted
  /// as this value.
  double cn0_when_unknown_dbhz = 45.0;

  SppWeighting weighting_model = SppWeighting::GoGps;
  GoGpsWeighting weighting{};     ///< goGPS parameters; weighting.sigma0_m scales the cofactor
  /// Broadcast-model error terms added to the receiver variance (set all to 0 for pure goGPS):
  /// the ephemeris URA (m, as broadcast; a Galileo SISA "no prediction" uses `ura_default_m`),
  /// `iono_error_fraction` of the Klobuchar delay (Klobuchar removes ~50 % rms: IS-GPS-200
  /// §20.3.3.5.2.5) and `tropo_error_m` / sin(E) for the troposphere model.
  bool add_model_variance = true;
  double ura_default_m = 3.0;
  /// GLONASS navigation messages carry no URA in RINEX; its broadcast orbits and clocks are about
  /// twice as poor as GPS's (signal-in-space range error ~1.5-2 m vs ~0.7 m: Montenbruck et al.
  /// 2015, GPS Solutions 19; RTKLIB inflates GLONASS errors by EFACT_GLO = 1.5). Used for GLONASS.
  double glonass_ura_m = 5.0;
  double iono_error_fraction = 0.5;
  double tropo_error_m = 0.3;

  /// GPS Klobuchar coefficients (RINEX nav header "GPSA/GPSB" or ION ALPHA/BETA); applied to every
  /// system scaled by (f_L1 / f)^2, as Google's and RTKLIB's broadcast options do. Invalid (all zero)
  /// coefficients: no ionospheric correction.
  KlobucharCoefficients klobuchar{};
  bool correct_ionosphere = true;
  TroposphereModel troposphere = TroposphereModel::SaastamoinenNiell;
  double humidity = 0.7;  ///< relative humidity (0..1) of the standard atmosphere (RTKLIB: 0.7)

  EphemerisSelection ephemeris{};

  // ---- position solver ----
  /// QZSS L1 C/A shares the GPS receiver clock (QZSST is steered to GPST and the L1 C/A codes are
  /// interoperable, IS-QZSS-PNT §3.2; RTKLIB does the same) instead of getting its own clock.
  bool qzss_uses_gps_clock = true;
  int max_iterations = 20;           ///< Gauss-Newton iterations per least-squares solve
  double convergence_m = 1e-4;       ///< |dx| below which the iteration has converged (RTKLIB: 1e-4)
  /// Minimum redundancy (#used - #unknowns). With 0 an exactly determined epoch still gets a position
  /// (status NoRedundancy: it cannot be checked); with 1 it is reported TooFewSatellites.
  int min_redundancy = 0;
  bool reject_outliers = true;
  /// False-alarm probability of the chi-square global test on the weighted residuals; on failure the
  /// measurement with the largest normalised residual w_i = v_i / (sigma_i sqrt(q_vv,ii)) is excluded
  /// (Baarda's w-test) and the solution repeated, until the test passes.
  double chi2_false_alarm = 1e-3;
  /// Stop excluding after this many (then status OutlierRejectionFailed). A measurement is only
  /// excluded while the redundancy is >= 2 (with 1 the fault is detected but cannot be identified).
  int max_exclusions = 8;
  /// Solutions with GDOP above this are reported DopTooLarge (RTKLIB's maxgdop: 30).
  double max_gdop = 30.0;
  /// Start the iteration at the previous epoch's solution when it had one (falls back to the Earth's
  /// centre if that does not converge).
  bool warm_start = true;

  // ---- velocity solver ----
  bool estimate_velocity = true;
  /// Range-rate sigma when the source gives none: rate_sigma0_mps sqrt(q) with the same cofactor q
  /// as the pseudorange (0.1 m/s ~ 0.5 Hz of L1 Doppler).
  double rate_sigma0_mps = 0.1;
  bool use_reported_rate_sigma = true;  ///< Android PseudorangeRateUncertaintyMetersPerSecond

  static std::array<std::vector<SignalCode>, kNumSystems> default_signal_priority() {
    auto c = [](char b, char a) { return SignalCode{b, a}; };
    std::array<std::vector<SignalCode>, kNumSystems> p;
    p[static_cast<int>(System::GPS)] = {c('1', 'C'), c('1', 'W'), c('1', 'P'), c('1', 'X'), c('1', 'S'), c('1', 'L')};
    p[static_cast<int>(System::GLONASS)] = {c('1', 'C'), c('1', 'P')};
    p[static_cast<int>(System::Galileo)] = {c('1', 'C'), c('1', 'X'), c('1', 'B')};
    p[static_cast<int>(System::BeiDou)] = {c('2', 'I'), c('2', 'X'), c('2', 'Q')};
    p[static_cast<int>(System::QZSS)] = {c('1', 'C'), c('1', 'X'), c('1', 'S'), c('1', 'L')};
    p[static_cast<int>(System::SBAS)] = {c('1', 'C')};
    p[static_cast<int>(System::IRNSS)] = {c('5', 'A'), c('5', 'X')};
    return p;
  }
};

/// Why a prepared measurement is not used (None: used, or usable but not yet solved).
enum class MeasurementReject : std::uint8_t {
  None,
  NoEphemeris,     ///< no healthy broadcast record within the system's validity
  NoFrequency,     ///< band unknown for the system (no group delay / iono scaling possible)
  LowElevation,    ///< below settings.mask.min_elevation_rad at the receiver position
  LowCn0,          ///< below settings.mask.min_cn0_dbhz
  Outlier,         ///< excluded by the chi-square / normalised-residual test
};

inline const char* to_string(MeasurementReject r) noexcept {
  switch (r) {
    case MeasurementReject::None: return "none";
    case MeasurementReject::NoEphemeris: return "no ephemeris";
    case MeasurementReject::NoFrequency: return "no frequency";
    case MeasurementReject::LowElevation: return "low elevation";
    case MeasurementReject::LowCn0: return "low C/N0";
    case MeasurementReject::Outlier: return "outlier";
  }
  return "?";
}

/// One satellite's preprocessed measurement (the record the factor-graph methods reuse).
struct PreparedMeasurement {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  SatId sat{};
  SignalCode signal{};
  Band band = Band::L1;
  double frequency_hz = kNaN;
  std::size_t signal_index = 0;  ///< index of the observation in ObservationLog::signals

  double pseudorange_m = kNaN;            ///< as measured
  /// P + c (dt^s - TGD) - I - T: what |p^s - p_r| + Sagnac + c dt_r,sys should equal.
  double corrected_pseudorange_m = kNaN;
  SatelliteState satellite{};             ///< position/velocity (transmit-epoch ECEF), clock, group delay
  double satellite_clock_m = kNaN;        ///< c (dt^s - TGD) added to the pseudorange
  double iono_m = 0.0;                    ///< ionospheric delay removed (on this carrier)
  double tropo_m = 0.0;                   ///< tropospheric delay removed
  double elevation_rad = kNaN, azimuth_rad = kNaN;  ///< at the receiver position used
  double cn0_dbhz = kNaN;                 ///< as measured (NaN if not given)
  double sigma_m = kNaN;                  ///< 1-sigma of corrected_pseudorange_m
  /// The weighting model's part of sigma_m alone (goGPS: sigma0 sqrt(q), paper eq. (4)), without the
  /// broadcast-model terms that SppSettings::add_model_variance adds.
  double receiver_sigma_m = kNaN;
  double cofactor = kNaN;                 ///< q of the weighting model (goGPS: weighting.hpp), >= 1

  double range_rate_mps = kNaN;           ///< measured pseudorange rate (NaN if none)
  double corrected_range_rate_mps = kNaN; ///< range_rate + c ddt^s
  double range_rate_sigma_mps = kNaN;
  double reported_rate_sigma_mps = kNaN;  ///< the source's own sigma of the rate (Android), NaN if none
  double ura_m = kNaN;                    ///< broadcast URA/SISA used in the model variance

  MeasurementReject reject = MeasurementReject::None;
  bool used = false;       ///< in the position solution
  bool rate_used = false;  ///< in the velocity solution
  double residual_m = kNaN;            ///< corrected - modelled at the solution (also for unused ones)
  double normalised_residual = kNaN;   ///< Baarda w of the last test (used measurements)
  double range_rate_residual_mps = kNaN;

  /// Passed the ephemeris, frequency and mask checks (outlier decisions aside).
  bool usable() const noexcept {
    return reject == MeasurementReject::None || reject == MeasurementReject::Outlier;
  }
};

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

namespace detail {

/// Standard normal quantile (Acklam's rational approximation, |rel. error| < 1.2e-9).
inline double normal_quantile(double p) noexcept {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double pl = 0.02425;
  if (p < pl) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - pl) return -normal_quantile(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace detail

/// Upper quantile chi2_{dof}(1 - alpha) by the Wilson-Hilferty cube approximation; at alpha = 1e-3
/// it is 3.0 % above the exact value at dof 1 (11.16 vs 10.83), 1.4 % at dof 4, 0.6 % at dof 10.
inline double chi2_quantile(int dof, double alpha) noexcept {
  if (dof <= 0) return std::numeric_limits<double>::quiet_NaN();
  const double k = dof, z = detail::normal_quantile(1.0 - alpha);
  const double h = 2.0 / (9.0 * k);
  const double t = 1.0 - h + z * std::sqrt(h);
  return k * t * t * t;
}

/// Carrier frequency of a signal: the observation's own (GLONASS FDMA from the reader), else the
/// nominal one of the band (GLONASS channel from the ephemeris store, k = 0 if unknown).
inline double signal_frequency_hz(const SignalObservation& o, Band band, const EphemerisStore& eph) {
  if (std::isfinite(o.carrier_frequency_hz) && o.carrier_frequency_hz > 0.0) return o.carrier_frequency_hz;
  int k = 0;
  if (o.sat.system == System::GLONASS) {
    if (o.glonass_channel != kNoGlonassChannel) {
      k = o.glonass_channel;
    } else if (auto ch = eph.glonass_channel(o.sat)) {
      k = *ch;
    }
  }
  return band_frequency_hz(band, k);
}

/// Rank of `code` in the system's priority list, -1 if not listed.
inline int signal_rank(const SppSettings& s, System sys, SignalCode code) noexcept {
  const auto& list = s.signal_priority[static_cast<int>(sys)];
  for (std::size_t i = 0; i < list.size(); ++i)
    if (list[i] == code) return static_cast<int>(i);
  return -1;
}

/// Receiver-position-dependent part of the preprocessing: elevation/azimuth, ionosphere,
/// troposphere, corrected pseudorange, sigma and masks, for records whose satellite state is known.
/// `rx_ecef_m` at the Earth's centre (unknown position) gives elevation 90 deg, no atmospheric
/// corrections and no masks (the first Gauss-Newton iterations; RTKLIB does the same).
/// Allocation-free.
inline void update_corrections(std::vector<PreparedMeasurement>& meas, const GpsTime& time,
                               const Eigen::Vector3d& rx_ecef_m, const SppSettings& s) {
  const bool rx_known = rx_ecef_m.squaredNorm() > 1e12;  // > 1000 km from the centre
  const Geodetic geo = rx_known ? ecef_to_geodetic(rx_ecef_m) : Geodetic{0.0, 0.0, -kWgs84A_m};
  for (PreparedMeasurement& m : meas) {
    if (m.reject == MeasurementReject::NoEphemeris || m.reject == MeasurementReject::NoFrequency) continue;
    const AzEl ae = rx_known ? azimuth_elevation(rx_ecef_m, geo, m.satellite.position_m) : AzEl{0.0, kPi / 2.0};
    m.elevation_rad = ae.elevation_rad;
    m.azimuth_rad = ae.azimuth_rad;
    m.iono_m = 0.0;
    m.tropo_m = 0.0;
    if (rx_known) {
      if (s.correct_ionosphere && s.klobuchar.valid()) {
        // IS-GPS-200 §20.3.3.5.2.5 (L1 delay), scaled by (f_L1 / f)^2 (first-order group delay).
        m.iono_m = scale_iono_delay(klobuchar_delay_m(s.klobuchar, geo, ae, time), kFreqL1_hz, m.frequency_hz);
      }
      switch (s.troposphere) {
        case TroposphereModel::None: break;
        case TroposphereModel::Saastamoinen: m.tropo_m = saastamoinen_delay_m(geo, ae.elevation_rad, s.humidity); break;
        case TroposphereModel::SaastamoinenNiell:
          m.tropo_m = tropo_delay_niell_m(time, geo, ae.elevation_rad, s.humidity);
          break;
      }
    }
    m.corrected_pseudorange_m = m.pseudorange_m + m.satellite_clock_m - m.iono_m - m.tropo_m;

    // Variance: receiver part (paper eq. (4), goGPS) + broadcast-model part.
    const double cn0 = std::isfinite(m.cn0_dbhz) ? m.cn0_dbhz : s.cn0_when_unknown_dbhz;
    const double el = std::max(ae.elevation_rad, 1.0 * kDegToRad);  // sin(E) -> 0 guard below the horizon
    const double s0 = s.weighting.sigma0_m;
    double q = 1.0;
    switch (s.weighting_model) {
      case SppWeighting::GoGps: q = s.weighting.cofactor(cn0, el); break;
      case SppWeighting::Elevation: q = 1.0 / (std::sin(el) * std::sin(el)); break;
      case SppWeighting::Equal: q = 1.0; break;
    }
    double var = s0 * s0 * q;
    m.cofactor = q;
    m.receiver_sigma_m = std::sqrt(var);
    if (s.add_model_variance) {
      const double ti = s.tropo_error_m / std::sin(el);
      const double ii = s.iono_error_fraction * m.iono_m;
      var += m.ura_m * m.ura_m + ii * ii + ti * ti;
    }
    m.sigma_m = std::sqrt(var);
    if (std::isfinite(m.corrected_range_rate_mps)) {
      m.range_rate_sigma_mps = s.use_reported_rate_sigma && m.reported_rate_sigma_mps > 0.0
                                   ? m.reported_rate_sigma_mps
                                   : s.rate_sigma0_mps * std::sqrt(q);
    }

    // Elevation mask, once the receiver position is known (the C/N0 mask is applied in prepare).
    if (m.reject == MeasurementReject::LowElevation) m.reject = MeasurementReject::None;
    if (rx_known && m.reject == MeasurementReject::None && ae.elevation_rad < s.mask.min_elevation_rad)
      m.reject = MeasurementReject::LowElevation;
  }
}


/// Plausible measurement values. Anything outside is a corrupt record (a phone writes whatever
/// its chipset reports), never a measurement to weight: a pseudorange must lie in
/// (0, kMaxPlausiblePseudorange_m] (BeiDou GEO ~ 40 000 km plus a receiver clock offset of up to
/// 1 ms ≈ 300 km stays far below), C/N0 in [0, kMaxPlausibleCn0_dbhz] (the strongest open-sky
/// signals are ~55 dB-Hz), a range rate within ±kMaxPlausibleRangeRate_mps (satellite motion
/// ≲ 1 km/s plus a phone clock drift ≲ 1 km/s).
inline constexpr double kMaxPlausiblePseudorange_m = 1.0e8;
inline constexpr double kMaxPlausibleCn0_dbhz = 100.0;
inline constexpr double kMaxPlausibleRangeRate_mps = 1.0e4;

/// What prepare_epoch saw in an epoch.
struct PrepareCounts {
  int with_pseudorange = 0;  ///< signals of enabled systems with a listed code and a pseudorange
  int selected = 0;          ///< records written (one per satellite by default)
  int no_ephemeris = 0;
  int no_frequency = 0;
  int low_cn0 = 0;
  int implausible = 0;  ///< signals with an impossible pseudorange, C/N0 or range rate
};

/// Receiver-independent part of prepare_epoch: selects the signals and computes each satellite's
/// state at transmission, its clock correction and the measured range rate. `out` is cleared and
/// refilled (its capacity is kept: no allocation once it has grown).
inline PrepareCounts select_signals(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                                    const SppSettings& s, std::vector<PreparedMeasurement>& out) {
  PrepareCounts c;
  out.clear();
  const SignalSpan sig = log.signals_of(epoch);
  const GpsTime t = log.epochs[epoch].time;
  std::array<int, kNumSatSlots> best_rank;
  std::array<std::size_t, kNumSatSlots> best_index;
  best_rank.fill(-1);
  auto implausible = [](const SignalObservation& o) {
    return !(o.pseudorange_m > 0.0 && o.pseudorange_m <= kMaxPlausiblePseudorange_m) ||
           (!std::isnan(o.cn0_dbhz) && !(o.cn0_dbhz >= 0.0 && o.cn0_dbhz <= kMaxPlausibleCn0_dbhz));
  };
  auto candidate = [&](const SignalObservation& o) -> int {
    if (!s.use_system[static_cast<int>(o.sat.system)] || !o.has_pseudorange() || implausible(o)) return -1;
    if (o.flags & kObsPseudorangeAmbiguous) return -1;
    return signal_rank(s, o.sat.system, o.code);
  };
  const std::size_t first = log.epochs[epoch].first;
  for (std::size_t i = 0; i < sig.size(); ++i) {
    if (s.use_system[static_cast<int>(sig[i].sat.system)] && sig[i].has_pseudorange() && implausible(sig[i]))
      ++c.implausible;
    const int rank = candidate(sig[i]);
    const int slot = dense_index(sig[i].sat);
    if (rank < 0 || slot < 0) continue;
    ++c.with_pseudorange;
    if (best_rank[slot] < 0 || rank < best_rank[slot]) {
      best_rank[slot] = rank;
      best_index[slot] = i;
    }
  }
  for (std::size_t i = 0; i < sig.size(); ++i) {
    const SignalObservation& o = sig[i];
    const int slot = dense_index(o.sat);
    if (slot < 0 || best_rank[slot] < 0) continue;
    if (s.one_signal_per_satellite ? best_index[slot] != i : candidate(o) < 0) continue;
    PreparedMeasurement m;
    m.sat = o.sat;
    m.signal = o.code;
    m.signal_index = first + i;
    m.pseudorange_m = o.pseudorange_m;
    m.cn0_dbhz = o.cn0_dbhz;
    m.reported_rate_sigma_mps = o.pseudorange_rate_sigma_mps;
    const std::optional<Band> band = band_from_rinex(o.sat.system, o.code.band);
    if (!band) {
      m.reject = MeasurementReject::NoFrequency;
      ++c.no_frequency;
      out.push_back(m);
      continue;
    }
    m.band = *band;
    m.frequency_hz = signal_frequency_hz(o, *band, eph);
    const EphemerisRef ref = eph.find(o.sat, t - o.pseudorange_m / kSpeedOfLight_mps, s.ephemeris);
    if (!ref) {
      m.reject = MeasurementReject::NoEphemeris;
      ++c.no_ephemeris;
      out.push_back(m);
      continue;
    }
    // Transmission time from the receiver time tag and the pseudorange: the receiver clock error
    // cancels (t_rx + dt_r - (rho/c + dt_r - dt^s) - dt^s = t_tx), see satellite_state.hpp.
    m.satellite = satellite_state(ref, o.sat, t, o.pseudorange_m, *band);
    m.satellite_clock_m = kSpeedOfLight_mps * m.satellite.code_clock_bias_s();
    const double ura = ref.kepler ? ref.kepler->ura_m : 0.0;
    m.ura_m = (ura > 0.0 && ura < 100.0) ? ura : (o.sat.system == System::GLONASS ? s.glonass_ura_m : s.ura_default_m);
    m.range_rate_mps = o.range_rate_mps();
    if (std::isfinite(m.range_rate_mps) && !(std::fabs(m.range_rate_mps) <= kMaxPlausibleRangeRate_mps)) {
      m.range_rate_mps = PreparedMeasurement::kNaN;
      ++c.implausible;
    }
    if (std::isfinite(m.range_rate_mps))
      m.corrected_range_rate_mps = m.range_rate_mps + kSpeedOfLight_mps * m.satellite.clock_drift_sps;
    if (std::isfinite(o.cn0_dbhz) && o.cn0_dbhz < s.mask.min_cn0_dbhz) {
      m.reject = MeasurementReject::LowCn0;
      ++c.low_cn0;
    }
    out.push_back(m);
  }
  c.selected = static_cast<int>(out.size());
  return c;
}

/// Preprocessed measurements of epoch `epoch` for a receiver at `rx_ecef_m` (ECEF; the Earth's
/// centre if unknown): select_signals then update_corrections. This is the front end of every canyon
/// method: the factor-graph methods call it with their current receiver position.
inline PrepareCounts prepare_epoch(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                                   const SppSettings& s, const Eigen::Vector3d& rx_ecef_m,
                                   std::vector<PreparedMeasurement>& out) {
  const PrepareCounts c = select_signals(log, epoch, eph, s, out);
  update_corrections(out, log.epochs[epoch].time, rx_ecef_m, s);
  return c;
}

/// Same, returning a new vector.
inline std::vector<PreparedMeasurement> prepare_epoch(const ObservationLog& log, std::size_t epoch,
                                                      const EphemerisStore& eph, const SppSettings& s,
                                                      const Eigen::Vector3d& rx_ecef_m) {
  std::vector<PreparedMeasurement> out;
  prepare_epoch(log, epoch, eph, s, rx_ecef_m, out);
  return out;
}

/// The receiver clock a system's measurements share: its own, or GPS's for QZSS when
/// settings.qzss_uses_gps_clock (the factor-graph methods should group their clock variables the same way).
inline System receiver_clock_system(System sys, const SppSettings& s) noexcept {
  return sys == System::QZSS && s.qzss_uses_gps_clock ? System::GPS : sys;
}

namespace detail {

inline int clock_slot(System sys, const SppSettings& s) noexcept {
  return static_cast<int>(receiver_clock_system(sys, s));
}

using SppMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSppMaxUnknowns, kSppMaxUnknowns>;
using SppVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSppMaxUnknowns, 1>;

/// Modelled range |p^s - p_r| + Sagnac and its gradient with respect to p_r.
inline double modelled_range(const PreparedMeasurement& m, const Eigen::Vector3d& p, Eigen::Vector3d* grad) noexcept {
  const Eigen::Vector3d& sp = m.satellite.position_m;
  const double w = earth_rotation_rate(m.sat.system);
  const Eigen::Vector3d d = sp - p;
  const double r = d.norm();
  if (grad) {
    *grad = -d / r;
    (*grad)(0) += -w * sp.y() / kSpeedOfLight_mps;
    (*grad)(1) += w * sp.x() / kSpeedOfLight_mps;
  }
  return r + sagnac_correction_m(sp, p, w);
}

/// State of the Gauss-Newton position solution.
struct PositionState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<double, kNumSystems> clock_m{};
  std::array<int, kNumSystems> column{};  ///< column of each system's clock, -1 if not estimated
  int unknowns = 0;
  int used = 0;
  int iterations = 0;
  SppMatrix cov;  ///< (H^T W H)^-1
  double chi2 = 0.0;
};

enum class WlsOutcome { Converged, TooFew, Diverged };

inline bool active(const PreparedMeasurement& m) noexcept { return m.reject == MeasurementReject::None; }


/// Iterated weighted least squares on position + per-system clocks over the active measurements,
/// recomputing corrections and masks at every iterate. Allocation-free.
/// The corrections (and masks) are recomputed while the last step exceeded 1 m, and never after the
/// 6th iteration: their position dependence is not in the Jacobian, and with a weak geometry
/// changes of the ionosphere/troposphere between iterates kept Gauss-Newton in a 12 m two-cycle
/// (GSDC Pixel 5 epoch 1024). From a start at the Earth's centre 6 iterations bring the position to
/// well below 1 km, where the corrections change by < 1 mm per metre of position.
inline WlsOutcome solve_position(std::vector<PreparedMeasurement>& meas, const GpsTime& t, const SppSettings& s,
                                 PositionState& st) {
  double last_step = std::numeric_limits<double>::infinity();
  for (int it = 0; it < s.max_iterations; ++it) {
    if (last_step > 1.0 && it < 6) update_corrections(meas, t, st.p, s);
    st.column.fill(-1);
    int n = 0, nsys = 0;
    for (const auto& m : meas) {
      if (!active(m)) continue;
      ++n;
      int& col = st.column[clock_slot(m.sat.system, s)];
      if (col < 0) col = 3 + nsys++;
    }
    st.unknowns = 3 + nsys;
    st.used = n;
    if (n < st.unknowns || nsys == 0) return WlsOutcome::TooFew;
    SppMatrix N = SppMatrix::Zero(st.unknowns, st.unknowns);
    SppVector b = SppVector::Zero(st.unknowns);
    SppVector h(st.unknowns);
    Eigen::Vector3d g;
    for (const auto& m : meas) {
      if (!active(m)) continue;
      const int sys = clock_slot(m.sat.system, s);
      const double v = m.corrected_pseudorange_m - modelled_range(m, st.p, &g) - st.clock_m[sys];
      h.setZero();
      h.head<3>() = g;
      h(st.column[sys]) = 1.0;
      const double w = 1.0 / (m.sigma_m * m.sigma_m);
      N.noalias() += w * h * h.transpose();
      b.noalias() += w * v * h;
    }
    Eigen::LDLT<SppMatrix> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return WlsOutcome::Diverged;
    const SppVector dx = ldlt.solve(b);
    if (!dx.allFinite()) return WlsOutcome::Diverged;
    st.p += dx.head<3>();
    for (int k = 0; k < kNumSystems; ++k)
      if (st.column[k] >= 0) st.clock_m[k] += dx(st.column[k]);
    st.iterations = it + 1;
    last_step = dx.head<3>().norm();
    if (dx.norm() < s.convergence_m) {
      st.cov = ldlt.solve(SppMatrix::Identity(st.unknowns, st.unknowns));
      const double r = st.p.norm();
      // Non-physical results (inside the Earth, beyond ~1600 km altitude) count as divergence.
      if (!(r > 6.2e6 && r < 8.0e6)) return WlsOutcome::Diverged;
      return WlsOutcome::Converged;
    }
  }
  return WlsOutcome::Diverged;
}

/// Residuals of every measurement with a satellite state (used or not) at the solution; normalised
/// residuals w_i = (v_i / sigma_i) / sqrt(1 - a_i^T Q a_i) (a_i = h_i / sigma_i) of the used ones;
/// chi2 of the used ones. Returns the index of the used measurement with the largest |w| (-1 if none
/// is testable).
inline int residuals_and_worst(std::vector<PreparedMeasurement>& meas, PositionState& st, const SppSettings& s) {
  st.chi2 = 0.0;
  int worst = -1;
  double worst_w = 0.0;
  SppVector h(st.unknowns);
  Eigen::Vector3d g;
  for (std::size_t i = 0; i < meas.size(); ++i) {
    PreparedMeasurement& m = meas[i];
    m.used = active(m);
    m.normalised_residual = PreparedMeasurement::kNaN;
    m.residual_m = PreparedMeasurement::kNaN;
    if (m.reject == MeasurementReject::NoEphemeris || m.reject == MeasurementReject::NoFrequency) continue;
    const int sys = clock_slot(m.sat.system, s);
    if (st.column[sys] < 0) continue;
    m.residual_m = m.corrected_pseudorange_m - modelled_range(m, st.p, &g) - st.clock_m[sys];
    if (!m.used) continue;
    const double z = m.residual_m / m.sigma_m;
    st.chi2 += z * z;
    h.setZero();
    h.head<3>() = g / m.sigma_m;
    h(st.column[sys]) = 1.0 / m.sigma_m;
    const double qvv = 1.0 - h.dot(st.cov * h);
    if (qvv > 1e-8) {
      m.normalised_residual = z / std::sqrt(qvv);
      if (std::fabs(m.normalised_residual) > worst_w) {
        worst_w = std::fabs(m.normalised_residual);
        worst = static_cast<int>(i);
      }
    }
  }
  return worst;
}

/// DOPs of the used measurements' geometry at p (unweighted, every estimated clock as a column).
inline Dop dops(const std::vector<PreparedMeasurement>& meas, const PositionState& st, const SppSettings& s) {
  SppMatrix G = SppMatrix::Zero(st.unknowns, st.unknowns);
  SppVector h(st.unknowns);
  for (const auto& m : meas) {
    if (!m.used) continue;
    const Eigen::Vector3d e = (m.satellite.position_m - st.p).normalized();
    h.setZero();
    h.head<3>() = -e;
    h(st.column[clock_slot(m.sat.system, s)]) = 1.0;
    G.noalias() += h * h.transpose();
  }
  Eigen::LDLT<SppMatrix> ldlt(G);
  Dop d;
  if (ldlt.info() != Eigen::Success) return d;
  const SppMatrix Q = ldlt.solve(SppMatrix::Identity(st.unknowns, st.unknowns));
  const Geodetic geo = ecef_to_geodetic(st.p);
  const Eigen::Matrix3d R = ecef_to_enu_rotation(geo.lat_rad, geo.lon_rad);
  const Eigen::Matrix3d Qenu = R * Q.topLeftCorner<3, 3>() * R.transpose();
  d.gdop = std::sqrt(Q.trace());
  d.pdop = std::sqrt(Qenu.trace());
  d.hdop = std::sqrt(Qenu(0, 0) + Qenu(1, 1));
  d.vdop = std::sqrt(Qenu(2, 2));
  d.tdop = std::sqrt(Q(3, 3));
  return d;
}

/// Velocity and clock drift by WLS on the corrected range rates of the used measurements
/// (DopplerFactor's model: e^T (v^s - v_r) + ds/dt + c ddt_r), with the same chi-square exclusion.
inline void solve_velocity(SppEpochResult& r, const SppSettings& s) {
  constexpr double kW = kGpsOmegaE_radps / kSpeedOfLight_mps;
  auto& meas = r.measurements;
  for (auto& m : meas) m.rate_used = m.used && std::isfinite(m.corrected_range_rate_mps) && m.range_rate_sigma_mps > 0.0;
  const Eigen::Vector3d p = r.position_ecef_m;
  for (int excl = 0;; ++excl) {
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    int n = 0;
    auto row = [&](const PreparedMeasurement& m, Eigen::Vector4d& h, double& y) {
      const Eigen::Vector3d& sp = m.satellite.position_m;
      const Eigen::Vector3d& sv = m.satellite.velocity_mps;
      const Eigen::Vector3d e = (sp - p).normalized();
      // model = e.(sv - v) + kW (svx py + spx vy - svy px - spy vx) + d  (linear in v, d)
      h << -e.x() - kW * sp.y(), -e.y() + kW * sp.x(), -e.z(), 1.0;
      y = m.corrected_range_rate_mps - e.dot(sv) - kW * (sv.x() * p.y() - sv.y() * p.x());
    };
    Eigen::Vector4d h;
    double y = 0.0;
    for (const auto& m : meas) {
      if (!m.rate_used) continue;
      row(m, h, y);
      const double w = 1.0 / (m.range_rate_sigma_mps * m.range_rate_sigma_mps);
      N.noalias() += w * h * h.transpose();
      b.noalias() += w * y * h;
      ++n;
    }
    r.num_rate_used = n;
    if (n < 4) return;
    Eigen::LDLT<Eigen::Matrix4d> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return;
    const Eigen::Vector4d x = ldlt.solve(b);
    const Eigen::Matrix4d Q = ldlt.solve(Eigen::Matrix4d::Identity());
    double chi2 = 0.0, worst_w = 0.0;
    PreparedMeasurement* worst = nullptr;
    for (auto& m : meas) {
      m.range_rate_residual_mps = PreparedMeasurement::kNaN;
      if (!std::isfinite(m.corrected_range_rate_mps) || !m.used) continue;
      row(m, h, y);
      m.range_rate_residual_mps = y - h.dot(x);
      if (!m.rate_used) continue;
      const double z = m.range_rate_residual_mps / m.range_rate_sigma_mps;
      chi2 += z * z;
      const Eigen::Vector4d a = h / m.range_rate_sigma_mps;
      const double qvv = 1.0 - a.dot(Q * a);
      if (qvv > 1e-8 && std::fabs(z) / std::sqrt(qvv) > worst_w) {
        worst_w = std::fabs(z) / std::sqrt(qvv);
        worst = &m;
      }
    }
    const int dof = n - 4;
    if (s.reject_outliers && dof > 0 && chi2 > chi2_quantile(dof, s.chi2_false_alarm)) {
      if (excl >= s.max_exclusions || !worst || dof < 2) return;  // cannot identify: no velocity
      worst->rate_used = false;
      continue;
    }
    r.has_velocity = true;
    r.velocity_ecef_mps = x.head<3>();
    r.velocity_cov_m2ps2 = Q.topLeftCorner<3, 3>();
    r.clock_drift_mps = x(3);
    return;
  }
}

}  // namespace detail

inline void solve_prepared_epoch(SppEpochResult& r, const SppSettings& s, const Eigen::Vector3d& initial_ecef_m,
                                 const std::array<double, kNumSystems>* initial_clock_m = nullptr);

/// SPP of one epoch. `initial_ecef_m` (may be the Earth's centre) starts the iteration; if it
/// does not converge from there, the iteration is restarted from the Earth's centre.
/// `initial_clock_m` (optional) starts the clocks. `r.measurements` keeps its capacity across calls.
inline void solve_spp_epoch(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                            const SppSettings& s, const Eigen::Vector3d& initial_ecef_m, SppEpochResult& r,
                            const std::array<double, kNumSystems>* initial_clock_m = nullptr) {
  std::vector<PreparedMeasurement> meas = std::move(r.measurements);
  r = SppEpochResult{};
  r.epoch_index = epoch;
  r.time = log.epochs[epoch].time;
  const PrepareCounts pc = select_signals(log, epoch, eph, s, meas);
  r.measurements = std::move(meas);
  r.num_implausible = pc.implausible;
  auto& M = r.measurements;
  if (pc.selected > 0 && pc.no_ephemeris + pc.no_frequency == pc.selected) {
    r.status = SppStatus::NoEphemeris;
    update_corrections(M, r.time, initial_ecef_m, s);
    return;
  }
  solve_prepared_epoch(r, s, initial_ecef_m, initial_clock_m);
}

/// The solving part of solve_spp_epoch for measurements already selected into `r.measurements`
/// (with satellite states; corrections and masks are recomputed at every iterate) and `r.time` set:
/// for sources that deliver prepared measurements instead of an ObservationLog (io/smartloc.hpp).
inline void solve_prepared_epoch(SppEpochResult& r, const SppSettings& s, const Eigen::Vector3d& initial_ecef_m,
                                 const std::array<double, kNumSystems>* initial_clock_m) {
  auto& M = r.measurements;
  detail::PositionState st;
  detail::WlsOutcome out = detail::WlsOutcome::TooFew;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool from_centre = attempt == 1 || initial_ecef_m.squaredNorm() < 1e12;
    if (attempt == 1 && initial_ecef_m.squaredNorm() < 1e12) break;  // already tried the centre
    st = detail::PositionState{};
    st.p = from_centre ? Eigen::Vector3d::Zero() : initial_ecef_m;
    st.clock_m.fill(0.0);
    if (initial_clock_m && !from_centre)
      for (int k = 0; k < kNumSystems; ++k)
        st.clock_m[k] = std::isfinite((*initial_clock_m)[k]) ? (*initial_clock_m)[k] : 0.0;
    for (auto& m : M)
      if (m.reject == MeasurementReject::Outlier) m.reject = MeasurementReject::None;
    int exclusions = 0;
    for (;;) {
      out = detail::solve_position(M, r.time, s, st);
      if (out != detail::WlsOutcome::Converged) break;
      const int worst = detail::residuals_and_worst(M, st, s);
      const int dof = st.used - st.unknowns;
      r.chi2 = st.chi2;
      r.chi2_threshold = dof > 0 ? chi2_quantile(dof, s.chi2_false_alarm) : SppEpochResult::kNaN;
      if (dof < s.min_redundancy) {
        out = detail::WlsOutcome::TooFew;
        break;
      }
      if (dof == 0) {
        r.status = SppStatus::NoRedundancy;
        break;
      }
      if (!s.reject_outliers || st.chi2 <= r.chi2_threshold) {
        r.status = SppStatus::Ok;
        break;
      }
      // With one redundant measurement every normalised residual has the same magnitude: a fault
      // can be detected but not identified, so exclusion needs dof >= 2.
      if (exclusions >= s.max_exclusions || worst < 0 || dof < 2) {
        r.status = SppStatus::OutlierRejectionFailed;
        break;
      }
      M[static_cast<std::size_t>(worst)].reject = MeasurementReject::Outlier;
      ++exclusions;
    }
    if (out == detail::WlsOutcome::Converged || out == detail::WlsOutcome::TooFew) break;
  }

  int usable = 0, rejected = 0;
  for (auto& m : M) {
    if (m.usable()) ++usable;
    if (m.reject == MeasurementReject::Outlier) ++rejected;
    if (out != detail::WlsOutcome::Converged) m.used = false;
  }
  r.num_usable = usable;
  r.num_rejected = rejected;
  r.num_used = st.used;
  r.num_unknowns = st.unknowns;
  r.iterations = st.iterations;
  if (out == detail::WlsOutcome::TooFew) {
    r.status = SppStatus::TooFewSatellites;
    return;
  }
  if (out == detail::WlsOutcome::Diverged) {
    r.status = SppStatus::Diverged;
    return;
  }
  r.dop = detail::dops(M, st, s);
  r.position_ecef_m = st.p;
  r.position_cov_m2 = st.cov.topLeftCorner<3, 3>();
  for (int k = 0; k < kNumSystems; ++k)
    if (st.column[detail::clock_slot(static_cast<System>(k), s)] >= 0)
      r.clock_bias_m[k] = st.clock_m[detail::clock_slot(static_cast<System>(k), s)];
  if ((r.status == SppStatus::Ok || r.status == SppStatus::NoRedundancy) && !(r.dop.gdop <= s.max_gdop))
    r.status = SppStatus::DopTooLarge;
  if (s.estimate_velocity) detail::solve_velocity(r, s);
}

/// SPP of every epoch of `log`: exactly one result per epoch, in order (epochs without a solution
/// carry their status). Each epoch starts from the previous epoch's position (settings.warm_start).
inline std::vector<SppEpochResult> solve_spp(const ObservationLog& log, const EphemerisStore& eph,
                                             const SppSettings& s = {}) {
  std::vector<SppEpochResult> out(log.size());
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  std::array<double, kNumSystems> last_clock{};
  bool have_last = false;
  for (std::size_t i = 0; i < log.size(); ++i) {
    solve_spp_epoch(log, i, eph, s, s.warm_start && have_last ? last : Eigen::Vector3d::Zero(), out[i],
                    s.warm_start && have_last ? &last_clock : nullptr);
    if (out[i].has_position()) {
      last = out[i].position_ecef_m;
      last_clock = out[i].clock_bias_m;
      have_last = true;
    }
  }
  return out;
}

}  // namespace canyon::gnss
