// SPDX-License-Identifier: MIT
#pragma once
/// \file android/log_types.hpp
/// What the GnssLogger reader (io/android_gnss_logger.hpp) returns: the Android State and ADR bits it
/// checks, why a Raw measurement got no pseudorange, the per-epoch report, the Fix, OrientationDeg and
/// Status records, the reader's options and the AndroidLog holding everything read from one file.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/util/error.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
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

}  // namespace canyon::io
