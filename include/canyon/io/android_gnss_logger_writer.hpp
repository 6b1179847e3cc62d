// SPDX-License-Identifier: MIT
#pragma once
/// \file android_gnss_logger_writer.hpp
/// Writer of Android GnssLogger v3 text logs (the header lines of GnssLogger v3.0.6.4, then Raw,
/// UncalAccel and UncalMag rows), readable by io/android_gnss_logger.hpp and by Google's
/// gps-measurement-tools. Raw rows are built so that the standard computation (GSA white paper
/// "Using GNSS raw measurements on Android devices", 2017, §2.4, as android_pseudorange() does it)
///   t_Rx = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos),  rho = c (t_Rx mod P - ReceivedSvTimeNanos)
/// gives back the requested pseudorange to well under a millimetre: ReceivedSvTimeNanos is an
/// integer (1 ns = 0.3 m), so its sub-nanosecond remainder goes into TimeOffsetNanos (written with
/// 1e-6 ns), whose effect on the satellite position (< 1 ns of motion, < 4 um) is negligible.
/// Periods P: GPS/QZSS/Galileo week (GPST), BeiDou week (BDT = GPST - 14 s), GLONASS day
/// (UTC(SU) + 3 h).
///
/// Sensor rows: utcTimeMillis = floor(Unix ns / 1e6) and elapsedRealtimeNanos = the boot clock; the
/// reader maps the boot clock back with the median offset, exact when samples fall on whole ms.
/// `write_sensor` writes Accel/Gyro/Mag (or their Uncal* forms with the bias) with the shortest decimal
/// that reads back as the same double: a replayed recording's values pass through unchanged.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

/// One GnssMeasurement to write.
struct AndroidRawMeasurement {
  gnss::SatId sat;
  double carrier_frequency_hz = gnss::kFreqL1_hz;
  char code_type = 'C';
  double pseudorange_m = 0.0;
  double pseudorange_rate_mps = 0.0, pseudorange_rate_sigma_mps = 0.1;
  double cn0_dbhz = 40.0;
  double sv_time_uncertainty_ns = 10.0;
  std::uint32_t state = 0;   ///< 0: the usual fully locked state of the system (default_android_state)
  int multipath_indicator = 0;  ///< 0 unknown, 1 present, 2 absent (Android MULTIPATH_INDICATOR_*)
};

/// One GnssClock with its measurements.
struct AndroidRawEpoch {
  std::int64_t time_nanos = 0;       ///< hardware clock TimeNanos
  gnss::GpsTime receiver_gps_time;   ///< the phone's GPS time TimeNanos - (FullBiasNanos + BiasNanos)
  double bias_uncertainty_ns = 10.0;
  double drift_nsps = 0.0, drift_uncertainty_nsps = 1.0;
  int hardware_clock_discontinuity_count = 0;
  std::vector<AndroidRawMeasurement> measurements;
};

/// Android ConstellationType of a system.
inline int android_constellation_type(gnss::System s) {
  switch (s) {
    case gnss::System::GPS: return 1;
    case gnss::System::SBAS: return 2;
    case gnss::System::GLONASS: return 3;
    case gnss::System::QZSS: return 4;
    case gnss::System::BeiDou: return 5;
    case gnss::System::Galileo: return 6;
    case gnss::System::IRNSS: return 7;
  }
  return 0;
}

/// The State of a tracked signal with time of week (or day) known, as phones report it.
inline std::uint32_t default_android_state(gnss::System s) {
  namespace st = android_state;
  switch (s) {
    case gnss::System::GLONASS:
      return st::kCodeLock | st::kBitSync | st::kSymbolSync | st::kGloStringSync | st::kGloTodDecoded | st::kGloTodKnown;
    case gnss::System::Galileo:
      return st::kCodeLock | st::kBitSync | st::kTowDecoded | st::kGalE1bcCodeLock | st::kGalE1c2ndCodeLock |
             st::kGalE1bPageSync | st::kTowKnown;
    default:  // 16431, the value of Pixel logs
      return st::kCodeLock | st::kBitSync | st::kSubframeSync | st::kTowDecoded | st::kSymbolSync | st::kTowKnown;
  }
}

/// Android Svid of a satellite (GLONASS: slot; QZSS: 193-202; SBAS: PRN 120-158).
inline int android_svid(gnss::SatId s) {
  if (s.system == gnss::System::QZSS) return s.prn + 192;
  if (s.system == gnss::System::SBAS) return s.prn + 100;
  return s.prn;
}

/// Writer of a GnssLogger v3 file.
class AndroidGnssLogWriter {
 public:
  /// Opens `path` and writes the GnssLogger v3 header lines (all record types, as the app does).
  explicit AndroidGnssLogWriter(const std::string& path, const std::string& manufacturer = "canyon",
                                const std::string& model = "simulator")
      : out_(path, std::ios::binary) {
    if (!out_) throw Error(path + ": cannot open file for writing");
    path_ = path;
    out_ << "#\n# Header Description:\n#\n# Version: v3.0.6.4 Platform: 14 Manufacturer: " << manufacturer
         << " Model: " << model << "\n#\n"
         << "# Raw,utcTimeMillis,TimeNanos,LeapSecond,TimeUncertaintyNanos,FullBiasNanos,BiasNanos,BiasUncertaintyNanos,"
            "DriftNanosPerSecond,DriftUncertaintyNanosPerSecond,HardwareClockDiscontinuityCount,Svid,TimeOffsetNanos,"
            "State,ReceivedSvTimeNanos,ReceivedSvTimeUncertaintyNanos,Cn0DbHz,PseudorangeRateMetersPerSecond,"
            "PseudorangeRateUncertaintyMetersPerSecond,AccumulatedDeltaRangeState,AccumulatedDeltaRangeMeters,"
            "AccumulatedDeltaRangeUncertaintyMeters,CarrierFrequencyHz,CarrierCycles,CarrierPhase,"
            "CarrierPhaseUncertainty,MultipathIndicator,SnrInDb,ConstellationType,AgcDb,BasebandCn0DbHz,"
            "FullInterSignalBiasNanos,FullInterSignalBiasUncertaintyNanos,SatelliteInterSignalBiasNanos,"
            "SatelliteInterSignalBiasUncertaintyNanos,CodeType,ChipsetElapsedRealtimeNanos\n#\n"
         << "# UncalAccel,utcTimeMillis,elapsedRealtimeNanos,UncalAccelXMps2,UncalAccelYMps2,UncalAccelZMps2,BiasXMps2,"
            "BiasYMps2,BiasZMps2\n#\n"
         << "# Accel,utcTimeMillis,elapsedRealtimeNanos,AccelXMps2,AccelYMps2,AccelZMps2\n#\n"
         << "# UncalGyro,utcTimeMillis,elapsedRealtimeNanos,UncalGyroXRadPerSec,UncalGyroYRadPerSec,"
            "UncalGyroZRadPerSec,DriftXRadPerSec,DriftYRadPerSec,DriftZRadPerSec\n#\n"
         << "# Gyro,utcTimeMillis,elapsedRealtimeNanos,GyroXRadPerSec,GyroYRadPerSec,GyroZRadPerSec\n#\n"
         << "# UncalMag,utcTimeMillis,elapsedRealtimeNanos,UncalMagXMicroT,UncalMagYMicroT,UncalMagZMicroT,BiasXMicroT,"
            "BiasYMicroT,BiasZMicroT\n#\n"
         << "# Mag,utcTimeMillis,elapsedRealtimeNanos,MagXMicroT,MagYMicroT,MagZMicroT\n#\n"
         << "# OrientationDeg,utcTimeMillis,elapsedRealtimeNanos,yawDeg,rollDeg,pitchDeg\n#\n"
         << "# Fix,Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,AccuracyMeters,BearingDegrees,"
            "UnixTimeMillis,SpeedAccuracyMps,BearingAccuracyDegrees,elapsedRealtimeNanos,VerticalAccuracyMeters,"
            "MockLocation,NumberOfUsedSignals,VerticalSpeedAccuracyMps,SolutionType\n#\n"
         << "#,\n# Nav,Svid,Type,Status,MessageId,Sub-messageId,Data(Bytes)\n#\n"
         << "# Status,UnixTimeMillis,SignalCount,SignalIndex,ConstellationType,Svid,CarrierFrequencyHz,Cn0DbHz,"
            "AzimuthDegrees,ElevationDegrees,UsedInFix,HasAlmanacData,HasEphemerisData,BasebandCn0DbHz\n#\n"
         << "# Agc,utcTimeMillis,TimeNanos,LeapSecond,TimeUncertaintyNanos,FullBiasNanos,BiasNanos,BiasUncertaintyNanos,"
            "DriftNanosPerSecond,DriftUncertaintyNanosPerSecond,HardwareClockDiscontinuityCount,AgcDb,"
            "CarrierFrequencyHz,ConstellationType\n#\n";
  }

  /// Writes the Raw rows of one epoch.
  void write_raw(const AndroidRawEpoch& e) {
    constexpr std::int64_t kNsPerS = 1000000000;
    constexpr double c = gnss::kSpeedOfLight_mps;
    // FullBiasNanos + BiasNanos = TimeNanos - t_gps, with FullBiasNanos integer and BiasNanos in [0, 1).
    const std::int64_t t_whole = e.receiver_gps_time.whole_s();
    const double t_frac_ns = e.receiver_gps_time.frac_s() * 1e9;  // [0, 1e9)
    const double fl = std::floor(t_frac_ns);
    const std::int64_t t_int_ns = t_whole * kNsPerS + static_cast<std::int64_t>(fl);
    const double r = t_frac_ns - fl;  // t_gps = t_int_ns + r
    std::int64_t full_bias = e.time_nanos - t_int_ns;
    double bias = 0.0;
    if (r > 0.0) {
      full_bias -= 1;
      bias = 1.0 - r;
    }
    const std::int64_t utc_ms = e.receiver_gps_time.to_unix_ms();
    for (const AndroidRawMeasurement& m : e.measurements) {
      const std::uint32_t state = m.state ? m.state : default_android_state(m.sat.system);
      // Reader: J = TimeNanos - FullBiasNanos (+ shift), X = J mod P, rho_ns = X - sv + (offset - bias).
      std::int64_t j = e.time_nanos - full_bias, period = gnss::kSecondsPerWeek * kNsPerS;
      if (m.sat.system == gnss::System::BeiDou) j -= gnss::kGpsMinusBdtS * kNsPerS;
      if (m.sat.system == gnss::System::GLONASS) {
        const int leap = gnss::detail::leap_seconds_at_gpst(gnss::detail::floor_div(j, kNsPerS));
        j += (gnss::kGlonassMinusUtcS - leap) * kNsPerS;
        period = gnss::kSecondsPerDay * kNsPerS;
      }
      const std::int64_t x = detail::floor_mod(j, period);
      const double tau_ns = m.pseudorange_m / c * 1e9;
      const double tau_floor = std::floor(tau_ns);
      const std::int64_t sv = detail::floor_mod(x - static_cast<std::int64_t>(tau_floor), period);
      const double time_offset = (tau_ns - tau_floor) + bias;  // offset - bias = fraction of tau
      char buf[640];
      const int n = std::snprintf(
          buf, sizeof buf,
          "Raw,%lld,%lld,,,%lld,%.9f,%.1f,%.3f,%.1f,%d,%d,%.9f,%u,%lld,%.0f,%.2f,%.4f,%.3f,0,0.0,0.0,%.0f,,,,%d,,%d,,,,,,,%c,\n",
          static_cast<long long>(utc_ms), static_cast<long long>(e.time_nanos), static_cast<long long>(full_bias), bias,
          e.bias_uncertainty_ns, e.drift_nsps, e.drift_uncertainty_nsps, e.hardware_clock_discontinuity_count,
          android_svid(m.sat), time_offset, state, static_cast<long long>(sv), std::ceil(m.sv_time_uncertainty_ns),
          m.cn0_dbhz, m.pseudorange_rate_mps, m.pseudorange_rate_sigma_mps, m.carrier_frequency_hz,
          m.multipath_indicator, android_constellation_type(m.sat.system), m.code_type);
      if (n < 0 || n >= static_cast<int>(sizeof buf)) throw Error(path_ + ": Raw row too long");
      out_.write(buf, n);
    }
  }

  /// One uncalibrated sensor row ("UncalAccel" or "UncalMag"): value (raw) and the bias estimate.
  void write_uncal(const char* type, std::int64_t unix_ns, std::int64_t elapsed_ns, const Eigen::Vector3d& v,
                   const Eigen::Vector3d& bias, int decimals) {
    char buf[256];
    const long long ms = static_cast<long long>(gnss::detail::floor_div(unix_ns, 1000000));
    const int n = std::snprintf(buf, sizeof buf, "%s,%lld,%lld,%.*f,%.*f,%.*f,%s,%s,%s\n", type, ms,
                                static_cast<long long>(elapsed_ns), decimals, v.x(), decimals, v.y(), decimals, v.z(),
                                num(bias.x(), decimals).c_str(), num(bias.y(), decimals).c_str(),
                                num(bias.z(), decimals).c_str());
    out_.write(buf, n);
  }

  /// One sensor row of any type ("Accel", "Gyro", "Mag", or "UncalAccel", "UncalGyro", "UncalMag" when
  /// `bias` is given: the raw value, then the bias estimate), every number in the shortest form that
  /// reads back as the same double (std::to_chars), in the log's units (m/s^2, rad/s, uT).
  void write_sensor(const char* type, std::int64_t unix_ns, std::int64_t elapsed_ns, const Eigen::Vector3d& v,
                    const Eigen::Vector3d* bias = nullptr) {
    char buf[320];
    char* p = buf;
    char* const end = buf + sizeof buf;
    auto put = [&](std::string_view s) {
      if (static_cast<std::size_t>(end - p) < s.size()) throw Error(path_ + ": sensor row too long");
      for (char c : s) *p++ = c;
    };
    auto put_int = [&](long long x) {
      const auto r = std::to_chars(p, end, x);
      if (r.ec != std::errc()) throw Error(path_ + ": sensor row too long");
      p = r.ptr;
    };
    auto put_num = [&](double x) {
      put(",");
      const auto r = std::to_chars(p, end, x);
      if (r.ec != std::errc()) throw Error(path_ + ": sensor row too long");
      p = r.ptr;
    };
    put(type);
    put(",");
    put_int(static_cast<long long>(gnss::detail::floor_div(unix_ns, 1000000)));
    put(",");
    put_int(static_cast<long long>(elapsed_ns));
    for (int k = 0; k < 3; ++k) put_num(v[k]);
    if (bias)
      for (int k = 0; k < 3; ++k) put_num((*bias)[k]);
    put("\n");
    out_.write(buf, p - buf);
  }

  void close() { out_.close(); }

 private:
  static std::string num(double v, int decimals) {
    if (v == 0.0) return "0";
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
  }
  std::ofstream out_;
  std::string path_;
};

}  // namespace canyon::io
