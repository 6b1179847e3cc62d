// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_settings.hpp
/// Settings of the SPP front end (gnss/spp_measurements.hpp) and solver (gnss/spp_solver.hpp):
/// systems and signals, masks, weighting, atmospheric models, Gauss-Newton, outlier test, velocity.

#include <array>
#include <cstdint>
#include <vector>

#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/weighting.hpp>

namespace canyon::gnss {

/// Tropospheric model of the SPP front end.
enum class TroposphereModel : std::uint8_t {
  None,
  Saastamoinen,       ///< Saastamoinen with its own 1/cos(z) mapping (what RTKLIB's rnx2rtkp uses)
  SaastamoinenNiell,  ///< Saastamoinen zenith delays with the Niell mapping functions
};

/// Ionospheric delay model of the SPP front end.
enum class IonosphereModel : std::uint8_t {
  None,
  Klobuchar,      ///< the broadcast model (GPS coefficients, scaled by (f_L1 / f)^2), as RTKLIB's "broadcast"
  /// each satellite's delay from its two carriers' codes, smoothed along its track, Klobuchar where a
  /// satellite has one carrier (gnss/dual_frequency_ionosphere.hpp)
  DualFrequency,
};

/// Settings of the dual-frequency ionosphere (gnss/dual_frequency_ionosphere.hpp). Not fitted to a
/// data set: the window follows from how slowly the ionosphere over a satellite changes (minutes)
/// against how fast code multipath decorrelates (seconds to tens of seconds).
struct DualFrequencyIonosphereSettings {
  double window_s = 120.0;  ///< span of the local line fitted along a satellite's track, s
  double max_gap_s = 10.0;  ///< a longer gap in a satellite's dual-frequency samples starts a new track, s
  int min_samples = 10;     ///< fewer samples kept in the window: no estimate (Klobuchar is used)
  /// Floor of the robust spread (MAD) below which no sample is dropped, m: the geometry-free code
  /// noise of a good receiver.
  double min_spread_m = 0.1;
};

/// How the measurement variance is formed.
enum class SppWeighting : std::uint8_t {
  GoGps,      ///< goGPS C/N0-elevation cofactor (paper eq. (4)) x sigma0^2, plus model terms
  Elevation,  ///< sigma0^2 / sin^2(E), plus model terms (C/N0 ignored)
  Equal,      ///< sigma0^2 for all (plus model terms)
  /// Cn0Weighting's σ² from the C/N0 alone, fitted on a phone; the whole σ (no model terms: the fit
  /// includes them). Cofactor q = σ² / floor².
  Cn0,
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
  Cn0Weighting cn0_weighting{};   ///< parameters of SppWeighting::Cn0
  /// Broadcast-model error terms added to the receiver variance (set all to 0 for pure goGPS):
  /// the ephemeris URA (m, as broadcast; a Galileo SISA "no prediction" uses `ura_default_m`),
  /// `iono_error_fraction` of the Klobuchar delay (Klobuchar removes ~50 % rms: IS-GPS-200
  /// §20.3.3.5.2.5; a dual-frequency estimate adds its own σ instead) and `tropo_error_m` / sin(E) for the troposphere model.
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
  IonosphereModel ionosphere = IonosphereModel::Klobuchar;
  DualFrequencyIonosphereSettings dual_frequency{};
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

}  // namespace canyon::gnss
