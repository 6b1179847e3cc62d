// SPDX-License-Identifier: MIT
#pragma once
/// \file android_gnss_logger.hpp
/// Reader of Android GnssLogger text logs (every version seen: 1.4 (Android N), v2.0.0.1, v2.0.4.2,
/// v3.0.x; GSDC 2021/2022/2023 `*_GnssLog.txt` / `gnss_log.txt`). The `# Raw,...`, `# Fix,...`, ...
/// header lines define each record type's columns per file; records are parsed by those names.
///
/// Raw -> gnss::ObservationLog (one epoch per TimeNanos). Pseudorange from the Android fields
/// (GSA white paper "Using GNSS raw measurements on Android devices", 2017, §2.4; Android
/// GnssMeasurement/GnssClock reference), in integer nanoseconds so the result keeps millimetres:
///   t_Rx  = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos)       [GPS ns since 1980-01-06]
///   GPS, QZSS, IRNSS, SBAS:  t_Rx mod week;          Galileo (TOW known): t_Rx mod week;
///   Galileo, only E1C 2nd code lock: t_Rx mod 100 ms; BeiDou: (t_Rx - 14 s) mod week;
///   GLONASS: (t_Rx + 3 h - leap seconds) mod day (GLONASS time of day, UTC(SU) + 3 h);
///   rho = c * (t_Rx,mod - ReceivedSvTimeNanos), wrapped across the week/day/100-ms boundary.
/// A pseudorange is given only when the State bits make ReceivedSvTimeNanos unambiguous
/// (CODE_LOCK and TOW_DECODED/TOW_KNOWN; GLO_TOD_DECODED/KNOWN; GAL E1C_2ND_CODE_LOCK; never with
/// MSEC_AMBIGUOUS) and it is plausible; otherwise it is NaN with kObsPseudorangeRejected, and the
/// reason is counted per epoch (`AndroidRawReport`). Doppler, C/N0 and carrier phase are kept either way.
/// Epoch time = receiver GPS time TimeNanos - (FullBiasNanos + BiasNanos) (the receiver's own clock
/// estimate applied, as in Google's RINEX files). An epoch whose FullBiasNanos is blank or "NaN" is
/// kept without measurements, timed with the bias of the nearest epoch of the same clock
/// (HardwareClockDiscontinuityCount), so that it is reported downstream; it is dropped, and counted,
/// only when no epoch of that clock has a bias. A blank or non-finite Cn0DbHz gives no pseudorange
/// (AndroidReject::kNoCn0), ConstellationType 0 / blank / unknown and invalid Svids are counted.
///
/// Other records: Accel/Gyro/Mag -> `imu` (pdr::ImuLog), UncalAccel/UncalGyro/UncalMag ->
/// `imu_uncalibrated` (with the sensor's bias estimate), Fix, OrientationDeg and Status -> structs.
/// Nav, Agc and unknown record types are counted, never fatal. A row with a bad number, a field count
/// different from its header, or a known type without a header line throws ParseError naming file,
/// line and column (or, with AndroidLogOptions::skip_malformed_rows, is skipped and reported).
/// STATE_MSEC_AMBIGUOUS pseudoranges are fixed with another signal of the same satellite when
/// possible (AndroidLogOptions::resolve_msec_ambiguity).

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/util/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::io {

/// Android GnssMeasurement State bits (android.location.GnssMeasurement STATE_*).
namespace android_state {
inline constexpr std::uint32_t kCodeLock = 1u << 0;
inline constexpr std::uint32_t kBitSync = 1u << 1;
inline constexpr std::uint32_t kSubframeSync = 1u << 2;
inline constexpr std::uint32_t kTowDecoded = 1u << 3;
inline constexpr std::uint32_t kMsecAmbiguous = 1u << 4;
inline constexpr std::uint32_t kSymbolSync = 1u << 5;
inline constexpr std::uint32_t kGloStringSync = 1u << 6;
inline constexpr std::uint32_t kGloTodDecoded = 1u << 7;
inline constexpr std::uint32_t kBdsD2BitSync = 1u << 8;
inline constexpr std::uint32_t kBdsD2SubframeSync = 1u << 9;
inline constexpr std::uint32_t kGalE1bcCodeLock = 1u << 10;
inline constexpr std::uint32_t kGalE1c2ndCodeLock = 1u << 11;
inline constexpr std::uint32_t kGalE1bPageSync = 1u << 12;
inline constexpr std::uint32_t kSbasSync = 1u << 13;
inline constexpr std::uint32_t kTowKnown = 1u << 14;
inline constexpr std::uint32_t kGloTodKnown = 1u << 15;
inline constexpr std::uint32_t k2ndCodeLock = 1u << 16;
}  // namespace android_state

/// Android AccumulatedDeltaRangeState bits (ADR_STATE_*).
namespace android_adr {
inline constexpr std::uint16_t kValid = 1;
inline constexpr std::uint16_t kReset = 2;
inline constexpr std::uint16_t kCycleSlip = 4;
inline constexpr std::uint16_t kHalfCycleResolved = 8;
inline constexpr std::uint16_t kHalfCycleReported = 16;
}  // namespace android_adr

/// Why a Raw measurement got no pseudorange (or was not stored at all).
enum class AndroidReject : std::uint8_t {
  kNoCodeLock,             ///< State lacks CODE_LOCK (or the system's equivalent)
  kTimeOfWeekUnknown,      ///< no TOW_DECODED/TOW_KNOWN (GLONASS: no TOD; Galileo: no 2nd code/TOW)
  kMsecAmbiguous,          ///< STATE_MSEC_AMBIGUOUS set
  kSvTimeUncertainty,      ///< ReceivedSvTimeUncertaintyNanos above the option's limit
  kImplausibleRange,       ///< pseudorange outside [min, max] of the options
  kNoReceiverClock,        ///< FullBiasNanos blank or NaN: no clock bias for the epoch (measurement not stored)
  kUnknownConstellation,   ///< ConstellationType 0 or unknown (not stored)
  kUnknownSatellite,       ///< Svid invalid for the system, e.g. GLONASS FCN-only svid 93-106 (not stored)
  /// Cn0DbHz blank or not finite: the measurement is stored (NaN C/N0) without a pseudorange. A C/N0
  /// the phone always reports is missing, so the row is damaged; downstream a missing C/N0 would pass
  /// the C/N0 mask and be weighted as a strong signal (gnss::SppSettings::cn0_when_unknown_dbhz).
  kNoCn0,
  kCount
};

inline const char* to_string(AndroidReject r) {
  static const char* const names[] = {"no code lock",        "time of week unknown", "millisecond ambiguous",
                                      "sv time uncertainty", "implausible range",    "no receiver clock",
                                      "unknown constellation", "unknown satellite",  "no C/N0"};
  return names[static_cast<int>(r)];
}

inline constexpr int kNumAndroidRejects = static_cast<int>(AndroidReject::kCount);

/// Per-epoch rejection counts (parallel to log.epochs) and totals.
struct AndroidRawReport {
  std::vector<std::array<std::uint16_t, kNumAndroidRejects>> per_epoch;
  std::array<std::size_t, kNumAndroidRejects> total{};
  std::size_t raw_rows = 0;           ///< Raw records read
  std::size_t measurements = 0;       ///< stored in log.signals
  std::size_t with_pseudorange = 0;   ///< of which have a pseudorange
  /// Epochs whose FullBiasNanos is blank or not finite. Each is kept without measurements (a
  /// pseudorange needs the epoch's own clock bias), timed with TimeNanos and the FullBiasNanos +
  /// BiasNanos of the nearest epoch of the same HardwareClockDiscontinuityCount
  /// (`epochs_without_clock_timed`), or dropped when no epoch of that clock has one
  /// (`epochs_without_clock_dropped`). Their Raw rows are counted as kNoReceiverClock.
  std::size_t epochs_without_clock = 0;
  std::size_t epochs_without_clock_timed = 0;    ///< of which kept, timed from a neighbouring epoch
  std::size_t epochs_without_clock_dropped = 0;  ///< of which dropped: no epoch of their clock has a bias
  std::size_t clock_discontinuities = 0;  ///< changes of HardwareClockDiscontinuityCount
  /// MSEC_AMBIGUOUS pseudoranges fixed with another signal of the same satellite (no longer counted
  /// as rejected; flagged kObsAmbiguityResolved).
  std::size_t msec_ambiguities_resolved = 0;
};

/// One line per non-zero reason, e.g. "raw 1379, stored 1379, with pseudorange 1376; sv time uncertainty 3".
inline std::string summary(const AndroidRawReport& r) {
  std::string s = "raw " + std::to_string(r.raw_rows) + ", stored " + std::to_string(r.measurements) +
                  ", with pseudorange " + std::to_string(r.with_pseudorange);
  if (r.msec_ambiguities_resolved) s += ", ms ambiguities resolved " + std::to_string(r.msec_ambiguities_resolved);
  if (r.epochs_without_clock)
    s += ", epochs without clock " + std::to_string(r.epochs_without_clock) + " (kept without measurements " +
         std::to_string(r.epochs_without_clock_timed) + ", dropped as untimeable " + std::to_string(r.epochs_without_clock_dropped) + ")";
  if (r.clock_discontinuities) s += ", clock discontinuities " + std::to_string(r.clock_discontinuities);
  for (int i = 0; i < kNumAndroidRejects; ++i)
    if (r.total[static_cast<std::size_t>(i)])
      s += std::string("; ") + to_string(static_cast<AndroidReject>(i)) + " " + std::to_string(r.total[static_cast<std::size_t>(i)]);
  return s;
}

/// A Fix record (the phone's own position).
struct AndroidFix {
  std::string provider;
  double latitude_deg = std::numeric_limits<double>::quiet_NaN();
  double longitude_deg = std::numeric_limits<double>::quiet_NaN();
  double altitude_m = std::numeric_limits<double>::quiet_NaN();  ///< WGS-84 ellipsoidal (Android)
  double speed_mps = std::numeric_limits<double>::quiet_NaN();
  double accuracy_m = std::numeric_limits<double>::quiet_NaN();
  double bearing_deg = std::numeric_limits<double>::quiet_NaN();
  double vertical_accuracy_m = std::numeric_limits<double>::quiet_NaN();
  std::int64_t unix_time_ms = 0;
  gnss::GpsTime time{};
  std::size_t line = 0;
};

/// An OrientationDeg record (Android's fused orientation).
struct AndroidOrientation {
  gnss::GpsTime time{};
  double yaw_deg = 0, roll_deg = 0, pitch_deg = 0;
  std::size_t line = 0;
};

/// A Status record (one signal of GnssStatus).
struct AndroidStatus {
  gnss::GpsTime time{};
  int constellation_type = 0;
  int svid = 0;
  double carrier_frequency_hz = std::numeric_limits<double>::quiet_NaN();
  double cn0_dbhz = std::numeric_limits<double>::quiet_NaN();
  double azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double elevation_deg = std::numeric_limits<double>::quiet_NaN();
  bool used_in_fix = false, has_almanac = false, has_ephemeris = false;
  std::size_t line = 0;
};

/// Options of the GnssLogger reader.
struct AndroidLogOptions {
  /// Pseudoranges with ReceivedSvTimeUncertaintyNanos above this are rejected (Google's
  /// gps-measurement-tools use 500 ns, ~150 m). Infinity keeps every unambiguous one.
  double max_sv_time_uncertainty_ns = 500.0;
  /// Plausible pseudorange interval (m): ~60 ms (LEO-free GNSS lower bound) to ~200 ms of travel.
  double min_pseudorange_m = 1.0e7;
  double max_pseudorange_m = 6.0e7;
  /// Accept Galileo pseudoranges known modulo 100 ms (E1C 2nd code lock without TOW).
  bool galileo_100ms = true;
  /// A row with a bad number or a wrong field count: false (default) throws ParseError; true skips
  /// the row and records the error in AndroidLog::malformed_rows (real logs have corrupt rows, e.g.
  /// GSDC 2021 Pixel4 "Fix,NLP,...,-29co.199999,...").
  bool skip_malformed_rows = false;
  /// Fix STATE_MSEC_AMBIGUOUS pseudoranges (TOW known, integer ms unknown) with an unambiguous
  /// signal of the same satellite in the same epoch, when the fixed value lies within
  /// max_msec_resolution_m of it (inter-frequency code differences are tens of metres).
  bool resolve_msec_ambiguity = true;
  double max_msec_resolution_m = 1000.0;
};

/// Raw fields kept per measurement that the observation model has no place for (NaN when the
/// log's version has no such column). Parallel to AndroidLog::log.signals.
struct AndroidSignalExtra {
  double agc_db = std::numeric_limits<double>::quiet_NaN();             ///< AgcDb
  double baseband_cn0_dbhz = std::numeric_limits<double>::quiet_NaN();  ///< BasebandCn0DbHz
  double full_isb_ns = std::numeric_limits<double>::quiet_NaN();        ///< FullInterSignalBiasNanos
  double full_isb_sigma_ns = std::numeric_limits<double>::quiet_NaN();  ///< FullInterSignalBiasUncertaintyNanos
  double satellite_isb_ns = std::numeric_limits<double>::quiet_NaN();   ///< SatelliteInterSignalBiasNanos
  double satellite_isb_sigma_ns = std::numeric_limits<double>::quiet_NaN();
  double snr_db = std::numeric_limits<double>::quiet_NaN();             ///< SnrInDb
  std::int64_t received_sv_time_ns = 0;                                  ///< ReceivedSvTimeNanos as logged
  std::int64_t time_nanos = 0;                                           ///< TimeNanos of the epoch
};

/// Everything read from one GnssLogger file.
struct AndroidLog {
  std::string version;   ///< "1.4.0.0", "v3.0.6.4", ... from the "# Version:" line
  std::string platform, manufacturer, model;
  gnss::ObservationLog log;
  std::vector<AndroidSignalExtra> extras;  ///< parallel to log.signals
  AndroidRawReport raw_report;
  pdr::ImuLog imu;               ///< Accel, Mag, Gyro
  pdr::ImuLog imu_uncalibrated;  ///< UncalAccel, UncalMag, UncalGyro (value raw, bias = sensor's estimate)
  std::vector<AndroidFix> fixes;
  std::vector<AndroidOrientation> orientations;
  std::vector<AndroidStatus> statuses;
  /// Records per type as read (including Nav, Agc and unknown types), header lines excluded.
  std::map<std::string, std::size_t> record_counts;
  std::map<std::string, std::size_t> unknown_record_counts;  ///< subset: types this reader does not parse
  /// Rows of a known type whose "# Type,..." header was missing (an error unless skip_malformed_rows).
  std::size_t records_without_header = 0;
  /// Rows skipped with AndroidLogOptions::skip_malformed_rows: the ParseError of each.
  std::vector<ParseError> malformed_rows;
  /// Column names per record type as declared in the file.
  std::map<std::string, std::vector<std::string>> columns;
};

namespace detail {

inline std::optional<gnss::System> android_system(std::int64_t constellation_type) {
  using gnss::System;
  switch (constellation_type) {
    case 1: return System::GPS;
    case 2: return System::SBAS;
    case 3: return System::GLONASS;
    case 4: return System::QZSS;
    case 5: return System::BeiDou;
    case 6: return System::Galileo;
    case 7: return System::IRNSS;
    default: return std::nullopt;
  }
}

/// RINEX band of a carrier frequency for a system ('?' if none matches within 2 MHz, GLONASS FDMA
/// bands by range) and the GLONASS channel when it can be derived.
inline char band_of_frequency(gnss::System sys, double f_hz, int& glo_k) {
  using gnss::System;
  glo_k = gnss::kNoGlonassChannel;
  auto near = [&](double ref) { return std::fabs(f_hz - ref) < 2.0e6; };
  if (!std::isfinite(f_hz)) return '?';
  if (sys == System::GLONASS) {
    if (f_hz > 1592.0e6 && f_hz < 1610.0e6) {
      glo_k = static_cast<int>(std::lround((f_hz - gnss::kFreqG1_hz) / gnss::kFreqG1Step_hz));
      return '1';
    }
    if (f_hz > 1237.0e6 && f_hz < 1254.0e6) {
      glo_k = static_cast<int>(std::lround((f_hz - gnss::kFreqG2_hz) / gnss::kFreqG2Step_hz));
      return '2';
    }
    return '?';
  }
  if (sys == System::BeiDou) {
    if (near(gnss::kFreqB1I_hz)) return '2';
    if (near(gnss::kFreqL1_hz)) return '1';
    if (near(gnss::kFreqL5_hz)) return '5';
    if (near(gnss::kFreqE5b_hz)) return '7';
    if (near(gnss::kFreqB3I_hz)) return '6';
    return '?';
  }
  if (near(gnss::kFreqL1_hz)) return '1';
  if (near(gnss::kFreqL5_hz)) return '5';
  if (near(gnss::kFreqL2_hz)) return '2';
  if (near(gnss::kFreqE5b_hz)) return '7';
  if (near(gnss::kFreqE6_hz)) return '6';
  return '?';
}

/// Attribute a phone's signal gets when the log has no CodeType (what Google's RINEX writer and
/// GSDC use): L1/E1/G1 'C', BeiDou B1I 'I', L5/E5a 'X' (I+Q unknown), others 'X'.
inline char default_attribute(gnss::System sys, char band) {
  using gnss::System;
  if (band == '1') return sys == System::BeiDou ? 'X' : 'C';
  if (band == '2' && sys == System::BeiDou) return 'I';
  if (band == '2' && sys == System::GLONASS) return 'C';
  return 'X';
}

inline std::int64_t floor_mod(std::int64_t a, std::int64_t m) {
  std::int64_t r = a % m;
  return r < 0 ? r + m : r;
}

}  // namespace detail

/// Result of android_pseudorange().
struct AndroidPseudorange {
  double pseudorange_m = std::numeric_limits<double>::quiet_NaN();
  std::optional<AndroidReject> rejected;  ///< set when no pseudorange could be formed
};

/// Pseudorange (m) of one Android measurement from GnssClock/GnssMeasurement fields, in integer
/// nanoseconds (GSA white paper §2.4): t_Rx = TimeNanos + TimeOffsetNanos - (FullBiasNanos +
/// BiasNanos) reduced to the system's time of week/day (or 100 ms for Galileo E1C without TOW),
/// minus ReceivedSvTimeNanos, wrapped across the rollover. Checks the State bits and the options.
inline AndroidPseudorange android_pseudorange(gnss::System sys, std::uint32_t state, std::int64_t time_nanos,
                                              std::int64_t full_bias_nanos, double bias_nanos, double time_offset_nanos,
                                              std::int64_t received_sv_time_nanos, double sv_time_uncertainty_nanos,
                                              const AndroidLogOptions& opt = {}) {
  using gnss::System;
  namespace st = android_state;
  constexpr double c = gnss::kSpeedOfLight_mps;
  constexpr std::int64_t kNsPerS = 1000000000;
  constexpr std::int64_t kWeekNs = gnss::kSecondsPerWeek * kNsPerS;
  constexpr std::int64_t kDayNs = gnss::kSecondsPerDay * kNsPerS;
  constexpr std::int64_t k100msNs = 100000000;
  AndroidPseudorange r;
  std::optional<AndroidReject>& why = r.rejected;
  const std::int64_t rx_sv_ns = received_sv_time_nanos;
  const double sv_unc_ns = sv_time_uncertainty_nanos;
  const std::int64_t full_bias = full_bias_nanos;
  std::int64_t period = kWeekNs, shift = 0;
  const bool tow = (state & (st::kTowDecoded | st::kTowKnown)) != 0;
  switch (sys) {
    case System::GLONASS:
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!(state & (st::kGloTodDecoded | st::kGloTodKnown))) why = AndroidReject::kTimeOfWeekUnknown;
      period = kDayNs;
      break;
    case System::Galileo:
      if (!(state & (st::kGalE1bcCodeLock | st::kCodeLock))) why = AndroidReject::kNoCodeLock;
      else if (!tow) {
        if ((state & st::kGalE1c2ndCodeLock) && opt.galileo_100ms) period = k100msNs;
        else why = AndroidReject::kTimeOfWeekUnknown;
      }
      break;
    case System::BeiDou:
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!tow) why = AndroidReject::kTimeOfWeekUnknown;
      shift = -gnss::kGpsMinusBdtS * kNsPerS;
      break;
    default:  // GPS, QZSS, SBAS, IRNSS: GPS week
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!tow) why = AndroidReject::kTimeOfWeekUnknown;
      break;
  }
  if (!why && (state & st::kMsecAmbiguous)) why = AndroidReject::kMsecAmbiguous;
  if (!why && std::isfinite(sv_unc_ns) && sv_unc_ns > opt.max_sv_time_uncertainty_ns)
    why = AndroidReject::kSvTimeUncertainty;
  // Inputs that cannot be a measurement (also keeps the integer arithmetic below in range).
  std::int64_t gps_ns = 0;
  if (!why && (__builtin_sub_overflow(time_nanos, full_bias, &gps_ns) || !plausible_timestamp_ns(gps_ns) ||
               !(std::fabs(time_offset_nanos - bias_nanos) < 1.0e9) || rx_sv_ns < 0 || rx_sv_ns > kWeekNs))
    why = AndroidReject::kImplausibleRange;
  if (!why) {
    // t_Rx = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos): integer ns + fraction.
    const double frac_ns = time_offset_nanos - bias_nanos;
    const double ffl = std::floor(frac_ns);
    std::int64_t t_rx = time_nanos - full_bias + static_cast<std::int64_t>(ffl) + shift;
    if (sys == System::GLONASS) {
      // GLONASS time of day: UTC(SU) + 3 h; UTC = GPST - leap seconds at the epoch.
      const int leap = gnss::detail::leap_seconds_at_gpst(gnss::detail::floor_div(t_rx, kNsPerS));
      t_rx += (gnss::kGlonassMinusUtcS - leap) * kNsPerS;
    }
    std::int64_t pr_ns = detail::floor_mod(t_rx, period) - (period == k100msNs ? detail::floor_mod(rx_sv_ns, period) : rx_sv_ns);
    if (period == k100msNs) {
      if (pr_ns < 0) pr_ns += period;
    } else {
      if (pr_ns < -period / 2) pr_ns += period;
      if (pr_ns > period / 2) pr_ns -= period;
    }
    const double pr_m = (static_cast<double>(pr_ns) + (frac_ns - ffl)) * 1e-9 * c;
    if (!(pr_m >= opt.min_pseudorange_m && pr_m <= opt.max_pseudorange_m)) why = AndroidReject::kImplausibleRange;
    else r.pseudorange_m = pr_m;
  }
  return r;
}

/// Parses GnssLogger text already in memory; `name` is used in error messages.
inline AndroidLog parse_android_gnss_log(std::string_view text, const std::string& name,
                                         const AndroidLogOptions& opt = {}) {
  using gnss::GpsTime;
  using gnss::System;
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double c = gnss::kSpeedOfLight_mps;

  AndroidLog out;
  std::map<std::string, std::vector<std::string>>& schema = out.columns;
  LineReader lines(text);
  TextLine ln;
  std::vector<std::string_view> f;
  f.reserve(64);

  auto split = [&](std::string_view s) {
    f.clear();
    std::size_t b = 0;
    while (true) {
      std::size_t e = s.find(',', b);
      if (e == std::string_view::npos) {
        f.push_back(trim(s.substr(b)));
        break;
      }
      f.push_back(trim(s.substr(b, e - b)));
      b = e + 1;
    }
  };
  auto col_index = [&](const std::vector<std::string>& cols, std::string_view n) -> int {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == n) return static_cast<int>(i);
    return -1;
  };

  // Current record's schema and accessors.
  const std::vector<std::string>* cur_cols = nullptr;
  std::size_t cur_line = 0;
  auto field_name = [&](int i) -> std::string {
    return cur_cols && i >= 0 && static_cast<std::size_t>(i) < cur_cols->size() ? (*cur_cols)[i] : std::to_string(i);
  };
  auto num = [&](int i) -> double {  // blank -> NaN
    if (i < 0) return kNan;
    std::string_view s = f[static_cast<std::size_t>(i)];
    if (s.empty()) return kNan;
    double v = 0;
    if (!parse_double(s, v)) throw ParseError(name, cur_line, field_name(i), "not a number: '" + std::string(s) + "'");
    return v;
  };
  auto i64 = [&](int i, bool required) -> std::optional<std::int64_t> {
    if (i < 0) {
      if (required) throw ParseError(name, cur_line, "", "record has no such column");
      return std::nullopt;
    }
    std::string_view s = f[static_cast<std::size_t>(i)];
    if (s.empty()) {
      if (required) throw ParseError(name, cur_line, field_name(i), "required integer is blank");
      return std::nullopt;
    }
    std::int64_t v = 0;
    if (!parse_int64(s, v)) throw ParseError(name, cur_line, field_name(i), "not an integer: '" + std::string(s) + "'");
    return v;
  };

  // ---- Raw state -----------------------------------------------------------------------------
  struct RawCols {
    int time_nanos = -1, time_offset = -1, full_bias = -1, bias = -1, bias_unc = -1, drift = -1, drift_unc = -1,
        hw_disc = -1, svid = -1, state = -1, rx_sv_time = -1, rx_sv_time_unc = -1, cn0 = -1, prr = -1, prr_unc = -1,
        adr_state = -1, adr = -1, adr_unc = -1, carrier_freq = -1, multipath = -1, constellation = -1,
        code_type = -1, agc = -1, bb_cn0 = -1, fisb = -1, fisb_unc = -1, sisb = -1, sisb_unc = -1, snr = -1;
  };
  const std::vector<std::string>* raw_schema_for = nullptr;
  RawCols rc;
  std::optional<std::int64_t> cur_epoch_time_nanos;
  std::int32_t last_disc = -1;
  std::array<std::uint16_t, kNumAndroidRejects>* epoch_rej = nullptr;
  std::array<std::uint16_t, kNumAndroidRejects> orphan_rej{};  // for rows of dropped epochs
  bool epoch_dropped = false;  // the current epoch has no clock: its rows are counted, not stored

  struct MsecCandidate {
    std::size_t signal;  // index in out.log.signals
    double pseudorange_m;  // computed as if STATE_MSEC_AMBIGUOUS were clear
    std::size_t epoch;
  };
  std::vector<MsecCandidate> msec_candidates;

  // Epochs without FullBiasNanos, timed at the end of the file from the nearest epoch (in TimeNanos)
  // of the same HardwareClockDiscontinuityCount that has one.
  struct ClockFix {
    std::int64_t time_nanos = 0, full_bias_nanos = 0;
    double bias_nanos = 0.0;
  };
  struct UntimedEpoch {
    std::size_t epoch;  // index in out.log.epochs
    std::int64_t time_nanos;
    std::int32_t disc;
    std::optional<ClockFix> before, after;
  };
  std::vector<UntimedEpoch> untimed;
  std::map<std::int32_t, ClockFix> last_clock_of;              // per discontinuity count
  std::map<std::int32_t, std::vector<std::size_t>> awaiting;   // untimed epochs waiting for a later clock
  // Receiver GPS time TimeNanos - (FullBiasNanos + BiasNanos): integer ns exact, sub-ns from BiasNanos.
  auto receiver_time = [](std::int64_t time_nanos, std::int64_t full_bias_nanos, double bias_ns) -> std::optional<GpsTime> {
    std::int64_t whole_ns = 0;
    if (__builtin_sub_overflow(time_nanos, full_bias_nanos, &whole_ns) || !plausible_timestamp_ns(whole_ns)) return std::nullopt;
    const double bfloor = std::floor(bias_ns);
    const std::int64_t t_ns = whole_ns - static_cast<std::int64_t>(bfloor);
    const double sub_ns = -(bias_ns - bfloor);  // in (-1, 0]
    return GpsTime::from_gps_nanos(t_ns) + sub_ns * 1e-9;
  };

  auto reject = [&](AndroidReject r) {
    ++out.raw_report.total[static_cast<int>(r)];
    auto& a = epoch_rej ? *epoch_rej : orphan_rej;
    ++a[static_cast<int>(r)];
  };

  auto handle_raw = [&]() {
    ++out.raw_report.raw_rows;
    if (raw_schema_for != cur_cols) {
      const auto& C = *cur_cols;
      rc = RawCols{};
      rc.time_nanos = col_index(C, "TimeNanos");
      rc.time_offset = col_index(C, "TimeOffsetNanos");
      rc.full_bias = col_index(C, "FullBiasNanos");
      rc.bias = col_index(C, "BiasNanos");
      rc.bias_unc = col_index(C, "BiasUncertaintyNanos");
      rc.drift = col_index(C, "DriftNanosPerSecond");
      rc.drift_unc = col_index(C, "DriftUncertaintyNanosPerSecond");
      rc.hw_disc = col_index(C, "HardwareClockDiscontinuityCount");
      rc.svid = col_index(C, "Svid");
      rc.state = col_index(C, "State");
      rc.rx_sv_time = col_index(C, "ReceivedSvTimeNanos");
      rc.rx_sv_time_unc = col_index(C, "ReceivedSvTimeUncertaintyNanos");
      rc.cn0 = col_index(C, "Cn0DbHz");
      rc.prr = col_index(C, "PseudorangeRateMetersPerSecond");
      rc.prr_unc = col_index(C, "PseudorangeRateUncertaintyMetersPerSecond");
      rc.adr_state = col_index(C, "AccumulatedDeltaRangeState");
      rc.adr = col_index(C, "AccumulatedDeltaRangeMeters");
      rc.adr_unc = col_index(C, "AccumulatedDeltaRangeUncertaintyMeters");
      rc.carrier_freq = col_index(C, "CarrierFrequencyHz");
      rc.multipath = col_index(C, "MultipathIndicator");
      rc.constellation = col_index(C, "ConstellationType");
      rc.code_type = col_index(C, "CodeType");
      rc.agc = col_index(C, "AgcDb");
      rc.bb_cn0 = col_index(C, "BasebandCn0DbHz");
      rc.fisb = col_index(C, "FullInterSignalBiasNanos");
      rc.fisb_unc = col_index(C, "FullInterSignalBiasUncertaintyNanos");
      rc.sisb = col_index(C, "SatelliteInterSignalBiasNanos");
      rc.sisb_unc = col_index(C, "SatelliteInterSignalBiasUncertaintyNanos");
      rc.snr = col_index(C, "SnrInDb");
      for (auto [idx, nm] : {std::pair<int, const char*>{rc.time_nanos, "TimeNanos"}, {rc.full_bias, "FullBiasNanos"},
                             {rc.svid, "Svid"}, {rc.state, "State"}, {rc.rx_sv_time, "ReceivedSvTimeNanos"}}) {
        if (idx < 0) throw ParseError(name, cur_line, nm, "Raw header lacks this column");
      }
      raw_schema_for = cur_cols;
    }
    const std::int64_t time_nanos = *i64(rc.time_nanos, true);
    // FullBiasNanos written "NaN" (or another non-finite value) is as blank: no clock for the epoch.
    double full_bias_value = 0.0;
    const bool full_bias_non_finite = rc.full_bias >= 0 && parse_double(f[rc.full_bias], full_bias_value) &&
                                      !std::isfinite(full_bias_value);
    std::int64_t full_bias_ns = 0;
    bool have_full_bias = false;
    if (!full_bias_non_finite) {
      const auto fbn = i64(rc.full_bias, false);
      have_full_bias = fbn.has_value();
      full_bias_ns = fbn.value_or(0);
    }
    // New epoch? Everything is parsed and checked before the epoch is committed, so that a row
    // rejected here (skip_malformed_rows) leaves no half-made epoch behind.
    if (!cur_epoch_time_nanos || *cur_epoch_time_nanos != time_nanos) {
      if (!have_full_bias) {
        // Kept without measurements (timed at the end of the file), so that it is reported.
        const auto d = i64(rc.hw_disc, false);
        const std::int32_t disc = d ? static_cast<std::int32_t>(*d) : -1;
        gnss::ObsEpoch e;
        e.source_line = cur_line;
        e.clock_discontinuity_count = disc;
        cur_epoch_time_nanos = time_nanos;
        epoch_dropped = true;
        ++out.raw_report.epochs_without_clock;
        UntimedEpoch u{out.log.size(), time_nanos, disc, std::nullopt, std::nullopt};
        if (auto it = last_clock_of.find(disc); it != last_clock_of.end()) u.before = it->second;
        awaiting[disc].push_back(untimed.size());
        untimed.push_back(u);
        out.log.begin_epoch(e);
        out.raw_report.per_epoch.emplace_back();
        out.raw_report.per_epoch.back().fill(0);
        epoch_rej = &out.raw_report.per_epoch.back();
      } else {
        const double bias_ns = rc.bias >= 0 && !f[rc.bias].empty() ? num(rc.bias) : 0.0;
        if (!(std::fabs(bias_ns) < 1.0e9)) throw ParseError(name, cur_line, "BiasNanos", "outside (-1e9, 1e9) ns");
        const std::optional<GpsTime> t = receiver_time(time_nanos, full_bias_ns, bias_ns);
        if (!t) throw ParseError(name, cur_line, "FullBiasNanos", "TimeNanos - FullBiasNanos is not a GPS time");
        gnss::ObsEpoch e;
        e.time = *t;
        e.source_line = cur_line;
        e.receiver_clock_drift = num(rc.drift) * 1e-9;
        e.receiver_clock_drift_sigma = num(rc.drift_unc) * 1e-9;
        e.receiver_clock_bias_sigma_s = num(rc.bias_unc) * 1e-9;
        const auto d = i64(rc.hw_disc, false);
        if (d) {
          e.clock_discontinuity_count = static_cast<std::int32_t>(*d);
          if (last_disc >= 0 && *d != last_disc) ++out.raw_report.clock_discontinuities;
          last_disc = static_cast<std::int32_t>(*d);
        }
        const ClockFix clock{time_nanos, full_bias_ns, bias_ns};
        last_clock_of[e.clock_discontinuity_count] = clock;
        if (auto it = awaiting.find(e.clock_discontinuity_count); it != awaiting.end()) {
          for (std::size_t k : it->second) untimed[k].after = clock;
          awaiting.erase(it);
        }
        cur_epoch_time_nanos = time_nanos;
        epoch_dropped = false;
        out.log.begin_epoch(e);
        out.raw_report.per_epoch.emplace_back();
        out.raw_report.per_epoch.back().fill(0);
        epoch_rej = &out.raw_report.per_epoch.back();
      }
    }
    if (epoch_dropped || !have_full_bias) {  // a row without FullBiasNanos inside a timed epoch too
      reject(AndroidReject::kNoReceiverClock);
      return;
    }
    // No ConstellationType column (GnssLogger 1.4): GPS only. A blank one is unknown, like 0.
    const auto sys = detail::android_system(rc.constellation >= 0 ? i64(rc.constellation, false).value_or(0) : 1);
    if (!sys) {
      reject(AndroidReject::kUnknownConstellation);
      return;
    }
    const int svid = static_cast<int>(*i64(rc.svid, true));
    const auto sat = gnss::sat_from_svid(*sys, svid);
    if (!sat) {
      reject(AndroidReject::kUnknownSatellite);
      return;
    }
    gnss::SignalObservation o;
    o.sat = *sat;
    const std::uint32_t state = static_cast<std::uint32_t>(*i64(rc.state, true));
    o.tracking_state = state;
    // Signal: band from the carrier frequency (blank in 1.4 logs: L1/E1/G1/B1I), attribute from CodeType.
    const double fc = num(rc.carrier_freq);
    int glo_k = gnss::kNoGlonassChannel;
    char band = '?';
    if (std::isfinite(fc)) band = detail::band_of_frequency(*sys, fc, glo_k);
    if (!std::isfinite(fc) || band == '?') {
      if (!std::isfinite(fc)) band = *sys == System::BeiDou ? '2' : '1';
      o.flags |= gnss::kObsCodeGuessed;
    }
    char attr = '?';
    if (rc.code_type >= 0 && !f[rc.code_type].empty() && f[rc.code_type].size() == 1) {
      attr = f[rc.code_type][0];
    } else {
      attr = detail::default_attribute(*sys, band);
      o.flags |= gnss::kObsCodeGuessed;
    }
    o.code = gnss::SignalCode{band, attr};
    o.glonass_channel = static_cast<std::int16_t>(glo_k);
    o.carrier_frequency_hz = std::isfinite(fc) ? fc : gnss::carrier_frequency_hz(*sys, band, glo_k);
    o.cn0_dbhz = num(rc.cn0);
    o.pseudorange_rate_mps = num(rc.prr);
    const double prr_unc = num(rc.prr_unc);
    o.pseudorange_rate_sigma_mps = prr_unc < 1.0e8 ? prr_unc : kNan;  // c is GnssLogger's "unknown"
    if (std::isfinite(o.pseudorange_rate_mps)) o.doppler_hz = -o.pseudorange_rate_mps / o.wavelength_m();
    if (auto mp = i64(rc.multipath, false)) o.multipath = static_cast<std::uint8_t>(*mp);
    // Carrier phase from the accumulated delta range.
    if (auto as = i64(rc.adr_state, false)) {
      o.adr_state = static_cast<std::uint16_t>(*as);
      const double adr = num(rc.adr);
      if ((o.adr_state & android_adr::kValid) && std::isfinite(adr) && std::isfinite(o.carrier_frequency_hz)) {
        o.carrier_phase_cycles = adr / o.wavelength_m();
        const double u = num(rc.adr_unc);
        o.carrier_phase_sigma_cycles = u < 1.0e30 ? u / o.wavelength_m() : kNan;  // FLT_MAX = unknown
      }
      if (o.adr_state & (android_adr::kReset | android_adr::kCycleSlip)) {
        o.flags |= gnss::kObsCycleSlip;
        o.lli[1] |= 1;
      }
      if ((o.adr_state & android_adr::kHalfCycleReported) && !(o.adr_state & android_adr::kHalfCycleResolved)) {
        o.flags |= gnss::kObsHalfCycleAmbiguous;
        o.lli[1] |= 2;
      }
    }
    // Pseudorange (integer nanoseconds; GSA white paper §2.4).
    const std::int64_t rx_sv_ns = *i64(rc.rx_sv_time, true);
    const double sv_unc_ns = num(rc.rx_sv_time_unc);
    o.pseudorange_sigma_m = sv_unc_ns * 1e-9 * c;
    const double time_offset_ns = rc.time_offset >= 0 && !f[rc.time_offset].empty() ? num(rc.time_offset) : 0.0;
    const double bias_ns = rc.bias >= 0 && !f[rc.bias].empty() ? num(rc.bias) : 0.0;
    if (!(std::fabs(time_offset_ns) < 1.0e9)) throw ParseError(name, cur_line, "TimeOffsetNanos", "outside (-1e9, 1e9) ns");
    // Every field that can still fail to parse is read before anything is counted or queued, so that a
    // row rejected below (skip_malformed_rows) leaves no count and no millisecond candidate behind
    // pointing at a measurement that was never stored (found by fuzz_android_log).
    AndroidSignalExtra x;
    x.agc_db = num(rc.agc);
    x.baseband_cn0_dbhz = num(rc.bb_cn0);
    x.full_isb_ns = num(rc.fisb);
    x.full_isb_sigma_ns = num(rc.fisb_unc);
    x.satellite_isb_ns = num(rc.sisb);
    x.satellite_isb_sigma_ns = num(rc.sisb_unc);
    x.snr_db = num(rc.snr);
    x.received_sv_time_ns = rx_sv_ns;
    x.time_nanos = time_nanos;
    std::optional<double> msec_candidate;
    const AndroidPseudorange apr = android_pseudorange(*sys, state, time_nanos, full_bias_ns, bias_ns, time_offset_ns,
                                                       rx_sv_ns, sv_unc_ns, opt);
    std::optional<AndroidReject> why = apr.rejected;
    if (!why && rc.cn0 >= 0 && !std::isfinite(o.cn0_dbhz)) why = AndroidReject::kNoCn0;
    if (!why) o.pseudorange_m = apr.pseudorange_m;
    if (why && *why == AndroidReject::kMsecAmbiguous && opt.resolve_msec_ambiguity) {
      // Keep the value with the ambiguity ignored; resolved against another signal of the same
      // satellite once the epoch is complete (see below).
      const AndroidPseudorange cand =
          android_pseudorange(*sys, state & ~android_state::kMsecAmbiguous, time_nanos, full_bias_ns, bias_ns, time_offset_ns,
                              rx_sv_ns, sv_unc_ns, opt);
      if (!cand.rejected) msec_candidate = cand.pseudorange_m;
    }
    if (why) {
      o.flags |= gnss::kObsPseudorangeRejected;
      if (*why == AndroidReject::kTimeOfWeekUnknown || *why == AndroidReject::kMsecAmbiguous)
        o.flags |= gnss::kObsPseudorangeAmbiguous;
      reject(*why);
    } else {
      ++out.raw_report.with_pseudorange;
    }
    if (msec_candidate)
      msec_candidates.push_back({out.log.signals.size(), *msec_candidate, out.log.size() - 1});
    out.log.add(o);
    out.extras.push_back(x);
    ++out.raw_report.measurements;
  };

  // ---- sensor records --------------------------------------------------------------------------
  // Sensor samples go straight into their series; their raw time keys are kept aside (16 bytes a
  // sample) until the boot-clock-to-GPS mapping is known at the end of the file.
  struct SeriesTimes {
    std::vector<std::int64_t> elapsed_ns;  // -1 if the row has no elapsedRealtimeNanos
    std::vector<std::int64_t> utc_ms;
  };
  std::array<SeriesTimes, 6> series_times;
  auto series_of = [&](const std::string& type, SeriesTimes*& times) -> pdr::ImuSeries& {
    const bool uncal = type.rfind("Uncal", 0) == 0;
    pdr::ImuLog& L = uncal ? out.imu_uncalibrated : out.imu;
    const int k = (type.find("Accel") != std::string::npos) ? 0 : (type.find("Mag") != std::string::npos) ? 1 : 2;
    times = &series_times[static_cast<std::size_t>(k + (uncal ? 3 : 0))];
    return k == 0 ? L.accel_mps2 : k == 1 ? L.mag_ut : L.gyro_radps;
  };
  struct TimedRow {
    std::int64_t utc_ms;
    std::optional<std::int64_t> elapsed_ns;
  };
  std::vector<TimedRow> orient_times;
  std::vector<std::int64_t> boot_offsets;  // utc_ms * 1e6 - elapsed_ns, sampled
  std::size_t boot_offset_rows = 0;
  auto note_offset = [&](std::int64_t utc_ms, std::int64_t elapsed_ns) {
    // Keep all of the first 100000, then every 16th: the median needs no more.
    if (utc_ms <= 0) return;
    if (boot_offset_rows++ < 100000 || boot_offset_rows % 16 == 0) boot_offsets.push_back(utc_ms * 1000000 - elapsed_ns);
  };

  // utcTimeMillis 0 .. 5e12 ms and elapsedRealtimeNanos 0 .. 1e18 ns, so that their nanosecond
  // arithmetic stays inside int64 whatever the file holds.
  auto check_times = [&](int i_utc, std::int64_t utc, int i_el, const std::optional<std::int64_t>& el) {
    if (i_utc >= 0 && !plausible_timestamp_ms(utc))
      throw ParseError(name, cur_line, field_name(i_utc), "implausible millisecond timestamp");
    if (el && (*el < 0 || *el > 1000000000000000000))
      throw ParseError(name, cur_line, field_name(i_el), "implausible boot-clock time (ns)");
  };

  auto handle_imu = [&](const std::string& type) {
    const auto& C = *cur_cols;
    const bool uncal = type.rfind("Uncal", 0) == 0;
    const int i_utc = col_index(C, "utcTimeMillis");
    const int i_el = col_index(C, "elapsedRealtimeNanos");
    if (i_utc < 0 && i_el < 0) throw ParseError(name, cur_line, "utcTimeMillis", type + " header has no time column");
    // Values are the 3 columns after the time columns; bias/drift the 3 after those (Uncal*).
    const int first = std::max(i_utc, i_el) + 1;
    if (static_cast<int>(C.size()) < first + (uncal ? 6 : 3))
      throw ParseError(name, cur_line, type, "header has too few value columns");
    const std::int64_t utc = i_utc >= 0 ? *i64(i_utc, true) : 0;
    const auto el = i64(i_el, false);
    check_times(i_utc, utc, i_el, el);
    auto vec3 = [&](int i0) {  // components parsed in order: an error names the first bad column
      const double x = num(i0), y = num(i0 + 1), z = num(i0 + 2);
      return Eigen::Vector3d(x, y, z);
    };
    const Eigen::Vector3d v = vec3(first);
    SeriesTimes* times = nullptr;
    pdr::ImuSeries& S = series_of(type, times);
    if (uncal) S.push_back(0.0, v, vec3(first + 3));
    else S.push_back(0.0, v);
    times->elapsed_ns.push_back(el ? *el : -1);
    times->utc_ms.push_back(utc);
    if (el) note_offset(utc, *el);
  };

  auto time_from_utc = [](std::int64_t utc_ms) { return GpsTime::from_unix_ms(utc_ms); };

  auto handle_fix = [&]() {
    const auto& C = *cur_cols;
    auto pick = [&](std::initializer_list<const char*> names) {
      for (const char* n : names)
        if (int i = col_index(C, n); i >= 0) return i;
      return -1;
    };
    AndroidFix x;
    x.line = cur_line;
    x.provider = f.size() > 1 ? std::string(f[1]) : std::string();
    x.latitude_deg = num(pick({"LatitudeDegrees", "Latitude"}));
    x.longitude_deg = num(pick({"LongitudeDegrees", "Longitude"}));
    x.altitude_m = num(pick({"AltitudeMeters", "Altitude"}));
    x.speed_mps = num(pick({"SpeedMps", "Speed"}));
    x.accuracy_m = num(pick({"AccuracyMeters", "Accuracy"}));
    x.bearing_deg = num(pick({"BearingDegrees", "Bearing"}));
    x.vertical_accuracy_m = num(pick({"VerticalAccuracyMeters"}));
    const int it = pick({"UnixTimeMillis", "(UTC)TimeInMs", "utcTimeMillis"});
    if (it < 0) throw ParseError(name, cur_line, "UnixTimeMillis", "Fix header has no time column");
    x.unix_time_ms = *i64(it, true);
    check_times(it, x.unix_time_ms, -1, std::nullopt);
    x.time = time_from_utc(x.unix_time_ms);
    out.fixes.push_back(std::move(x));
  };

  auto handle_orientation = [&]() {
    const auto& C = *cur_cols;
    const int i_utc = col_index(C, "utcTimeMillis");
    AndroidOrientation o;
    o.line = cur_line;
    o.yaw_deg = num(col_index(C, "yawDeg"));
    o.roll_deg = num(col_index(C, "rollDeg"));
    o.pitch_deg = num(col_index(C, "pitchDeg"));
    const std::int64_t utc = i_utc >= 0 ? *i64(i_utc, true) : 0;
    const int i_el = col_index(C, "elapsedRealtimeNanos");
    const auto el = i64(i_el, false);
    check_times(i_utc, utc, i_el, el);
    o.time = time_from_utc(utc);
    out.orientations.push_back(o);
    orient_times.push_back({utc, el});
  };

  auto handle_status = [&]() {
    const auto& C = *cur_cols;
    AndroidStatus s;
    s.line = cur_line;
    const int it = col_index(C, "UnixTimeMillis");
    if (it >= 0) {
      const std::int64_t utc = *i64(it, true);
      check_times(it, utc, -1, std::nullopt);
      s.time = time_from_utc(utc);
    }
    s.constellation_type = static_cast<int>(i64(col_index(C, "ConstellationType"), false).value_or(0));
    s.svid = static_cast<int>(i64(col_index(C, "Svid"), false).value_or(0));
    s.carrier_frequency_hz = num(col_index(C, "CarrierFrequencyHz"));
    s.cn0_dbhz = num(col_index(C, "Cn0DbHz"));
    s.azimuth_deg = num(col_index(C, "AzimuthDegrees"));
    s.elevation_deg = num(col_index(C, "ElevationDegrees"));
    s.used_in_fix = i64(col_index(C, "UsedInFix"), false).value_or(0) != 0;
    s.has_almanac = i64(col_index(C, "HasAlmanacData"), false).value_or(0) != 0;
    s.has_ephemeris = i64(col_index(C, "HasEphemerisData"), false).value_or(0) != 0;
    out.statuses.push_back(s);
  };

  static const char* const kKnown[] = {"Raw", "Fix", "Accel", "UncalAccel", "Gyro", "UncalGyro", "Mag", "UncalMag",
                                       "OrientationDeg", "Status", "Nav", "Agc"};
  auto is_known = [](std::string_view t) {
    for (const char* k : kKnown)
      if (t == k) return true;
    return false;
  };

  // ---- main loop -------------------------------------------------------------------------------
  while (lines.next(ln)) {
    std::string_view l = trim(ln.text);
    if (l.empty()) continue;
    if (l[0] == '#') {
      std::string_view h = trim(l.substr(1));
      if (h.rfind("Version:", 0) == 0) {
        // "Version: v3.0.6.4 Platform: 14 Manufacturer: Google Model: Pixel 7" or "Version: 1.4.0.0, Platform: N"
        auto grab = [&](std::string_view key) -> std::string {
          std::size_t p = h.find(key);
          if (p == std::string_view::npos) return {};
          std::size_t b = p + key.size();
          std::size_t e = h.size();
          for (std::string_view nk : {"Platform:", "Manufacturer:", "Model:"}) {
            std::size_t q = h.find(nk, b);
            if (q != std::string_view::npos) e = std::min(e, q);
          }
          std::string v(trim(h.substr(b, e - b)));
          while (!v.empty() && v.back() == ',') v.pop_back();
          return v;
        };
        out.version = grab("Version:");
        out.platform = grab("Platform:");
        out.manufacturer = grab("Manufacturer:");
        out.model = grab("Model:");
        continue;
      }
      std::size_t comma = h.find(',');
      if (comma != std::string_view::npos && comma > 0) {
        std::string type(trim(h.substr(0, comma)));
        bool word = !type.empty();
        for (char ch : type) word = word && (std::isalnum(static_cast<unsigned char>(ch)) != 0);
        if (word) {
          split(h);
          std::vector<std::string> cols;
          for (auto s : f) cols.emplace_back(s);
          schema[type] = std::move(cols);
          raw_schema_for = nullptr;  // schema objects may have moved
        }
      }
      continue;
    }
    split(l);
    const std::string type(f[0]);
    ++out.record_counts[type];
    auto it = schema.find(type);
    if (!is_known(type)) {
      ++out.unknown_record_counts[type];
      continue;
    }
    if (type == "Nav" || type == "Agc") continue;  // counted; not used by canyon
    if (it == schema.end()) {
      // A known record whose columns no "# Type,..." header line defines: cannot be read by name.
      ParseError e(name, ln.number, type, "no '# " + type + ",...' header line defines the columns of this record");
      if (!opt.skip_malformed_rows) throw e;
      ++out.records_without_header;
      out.malformed_rows.push_back(e);
      continue;
    }
    cur_cols = &it->second;
    cur_line = ln.number;
    try {
      if (f.size() < cur_cols->size())
        throw ParseError(name, ln.number, (*cur_cols)[f.size()],
                         type + " record has " + std::to_string(f.size()) + " fields, its header " +
                             std::to_string(cur_cols->size()) + " (truncated line?)");
      if (f.size() > cur_cols->size())
        throw ParseError(name, ln.number, "", type + " record has " + std::to_string(f.size()) + " fields, its header " +
                                                  std::to_string(cur_cols->size()));
      if (type == "Raw") handle_raw();
      else if (type == "Fix") handle_fix();
      else if (type == "OrientationDeg") handle_orientation();
      else if (type == "Status") handle_status();
      else handle_imu(type);
    } catch (const ParseError& e) {
      if (!opt.skip_malformed_rows) throw;
      out.malformed_rows.push_back(e);
    }
  }

  // ---- millisecond ambiguity: fix the integer ms with an unambiguous signal of the same satellite ----
  // A signal flagged MSEC_AMBIGUOUS (e.g. Xiaomi Mi 8 L5/E5a with TOW decoded) is right modulo 1 ms;
  // another signal of the same satellite (L1/E1, same epoch) differs from it by inter-frequency
  // terms of tens of metres only, so n = round((rho_ref - rho) / (c * 1 ms)) is unambiguous
  // (1 ms = 299.8 km). Accepted when the corrected value lies within max_msec_resolution_m.
  {
    constexpr double kMs_m = 1e-3 * gnss::kSpeedOfLight_mps;
    for (const auto& m : msec_candidates) {
      const gnss::ObsEpoch& e = out.log.epochs[m.epoch];
      gnss::SignalObservation& o = out.log.signals[m.signal];
      const gnss::SignalObservation* ref = nullptr;
      for (std::size_t i = e.first; i < e.first + e.count; ++i) {
        const auto& r = out.log.signals[i];
        if (i == m.signal || r.sat != o.sat || !r.has_pseudorange()) continue;
        if (!ref || (r.code.band == '1' && ref->code.band != '1')) ref = &r;
      }
      if (!ref) continue;
      const double n = std::round((ref->pseudorange_m - m.pseudorange_m) / kMs_m);
      const double pr = m.pseudorange_m + n * kMs_m;
      if (std::fabs(pr - ref->pseudorange_m) > opt.max_msec_resolution_m) continue;
      if (!(pr >= opt.min_pseudorange_m && pr <= opt.max_pseudorange_m)) continue;
      o.pseudorange_m = pr;
      o.flags &= static_cast<std::uint16_t>(~(gnss::kObsPseudorangeRejected | gnss::kObsPseudorangeAmbiguous));
      o.flags |= gnss::kObsAmbiguityResolved;
      --out.raw_report.per_epoch[m.epoch][static_cast<int>(AndroidReject::kMsecAmbiguous)];
      --out.raw_report.total[static_cast<int>(AndroidReject::kMsecAmbiguous)];
      ++out.raw_report.msec_ambiguities_resolved;
      ++out.raw_report.with_pseudorange;
    }
  }

  // ---- epochs without FullBiasNanos: timed from the nearest epoch of their clock, else dropped ------
  if (!untimed.empty()) {
    std::vector<bool> drop(out.log.size(), false);
    for (const UntimedEpoch& u : untimed) {
      const ClockFix* c = nullptr;
      auto dist = [&](const ClockFix& k) { return k.time_nanos > u.time_nanos ? k.time_nanos - u.time_nanos : u.time_nanos - k.time_nanos; };
      if (u.before) c = &*u.before;
      if (u.after && (!c || dist(*u.after) < dist(*c))) c = &*u.after;
      const std::optional<GpsTime> t = c ? receiver_time(u.time_nanos, c->full_bias_nanos, c->bias_nanos) : std::nullopt;
      if (t) {
        out.log.epochs[u.epoch].time = *t;
        ++out.raw_report.epochs_without_clock_timed;
      } else {
        drop[u.epoch] = true;
        ++out.raw_report.epochs_without_clock_dropped;
      }
    }
    // Dropped epochs hold no measurement: removing them leaves every other epoch's signals in place.
    std::size_t k = 0;
    for (std::size_t i = 0; i < out.log.size(); ++i) {
      if (drop[i]) continue;
      out.log.epochs[k] = out.log.epochs[i];
      out.raw_report.per_epoch[k] = out.raw_report.per_epoch[i];
      ++k;
    }
    out.log.epochs.resize(k);
    out.raw_report.per_epoch.resize(k);
  }

  // ---- IMU series: time from elapsedRealtimeNanos mapped to GPS time -----------------------------
  // utcTimeMillis is the logging time (ms, truncated); elapsedRealtimeNanos the sensor event time
  // (ns, boot clock). The boot-clock-to-UTC offset is the median of (utc_ms * 1e6 - elapsed_ns) over
  // the sensor rows: robust to logging delays, ~1 ms absolute (the median logging latency), exact
  // relative spacing. Rows without elapsedRealtimeNanos use utcTimeMillis (1 ms resolution).
  for (const auto& r : orient_times)
    if (r.elapsed_ns) note_offset(r.utc_ms, *r.elapsed_ns);
  std::optional<std::int64_t> boot_to_unix_ns;
  if (!boot_offsets.empty()) {
    std::nth_element(boot_offsets.begin(), boot_offsets.begin() + boot_offsets.size() / 2, boot_offsets.end());
    boot_to_unix_ns = boot_offsets[boot_offsets.size() / 2];
  }
  auto gps_of = [&](std::int64_t utc_ms, std::int64_t el) {
    if (el >= 0 && boot_to_unix_ns) {
      const std::int64_t unix_ns = el + *boot_to_unix_ns;
      const std::int64_t ms = gnss::detail::floor_div(unix_ns, 1000000);
      return GpsTime::from_unix_ms(ms) + static_cast<double>(unix_ns - ms * 1000000) * 1e-9;
    }
    return GpsTime::from_unix_ms(utc_ms);
  };
  for (std::size_t i = 0; i < out.orientations.size(); ++i)
    out.orientations[i].time = gps_of(orient_times[i].utc_ms, orient_times[i].elapsed_ns.value_or(-1));
  // One origin for every series (whole second at or before the earliest sample).
  std::optional<GpsTime> origin;
  for (const auto& st : series_times)
    for (std::size_t i = 0; i < st.utc_ms.size(); ++i) {
      const GpsTime g = gps_of(st.utc_ms[i], st.elapsed_ns[i]);
      if (!origin || g < *origin) origin = g;
    }
  if (origin) {
    *origin = GpsTime::from_seconds(origin->whole_s(), 0.0);
    for (const char* type : {"Accel", "Mag", "Gyro", "UncalAccel", "UncalMag", "UncalGyro"}) {
      SeriesTimes* times = nullptr;
      pdr::ImuSeries& S = series_of(type, times);
      S.origin = *origin;
      for (std::size_t i = 0; i < S.t_s.size(); ++i) S.t_s[i] = gps_of(times->utc_ms[i], times->elapsed_ns[i]) - *origin;
    }
  }
  return out;
}

/// Reads the GnssLogger file `path` (plain text; decompress .xz/.zip first).
inline AndroidLog read_android_gnss_log(const std::string& path, const AndroidLogOptions& opt = {}) {
  const std::string text = read_text_file(path);
  return parse_android_gnss_log(text, path, opt);
}

}  // namespace canyon::io
