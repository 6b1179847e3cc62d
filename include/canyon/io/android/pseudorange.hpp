// SPDX-License-Identifier: MIT
#pragma once
/// \file android/pseudorange.hpp
/// Android GnssClock/GnssMeasurement fields -> pseudorange, receiver time and signal (GSA white paper
/// "Using GNSS raw measurements on Android devices", 2017, §2.4; Android GnssMeasurement reference),
/// in integer nanoseconds so that the result keeps millimetres:
///   t_Rx  = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos)       [GPS ns since 1980-01-06]
///   GPS, QZSS, IRNSS, SBAS:  t_Rx mod week;          Galileo (TOW known): t_Rx mod week;
///   Galileo, only E1C 2nd code lock: t_Rx mod 100 ms; BeiDou: (t_Rx - 14 s) mod week;
///   GLONASS: (t_Rx + 3 h - leap seconds) mod day (GLONASS time of day, UTC(SU) + 3 h);
///   rho = c * (t_Rx,mod - ReceivedSvTimeNanos), wrapped across the week/day/100-ms boundary.
/// A pseudorange is formed only when the State bits make ReceivedSvTimeNanos unambiguous.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/android/log_types.hpp>
#include <canyon/io/text_file.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace canyon::detail {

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

/// Galileo E1C pseudoranges without TOW are known modulo 100 ms.
inline constexpr std::int64_t kAndroid100msNs = 100000000;

/// Receiver GPS time TimeNanos - (FullBiasNanos + BiasNanos): integer ns exact, sub-ns from BiasNanos.
/// nullopt when TimeNanos - FullBiasNanos overflows or is not a plausible GPS time.
inline std::optional<gnss::GpsTime> android_receiver_time(std::int64_t time_nanos, std::int64_t full_bias_nanos,
                                                          double bias_ns) {
  std::int64_t whole_ns = 0;
  if (__builtin_sub_overflow(time_nanos, full_bias_nanos, &whole_ns) || !io::plausible_timestamp_ns(whole_ns))
    return std::nullopt;
  const double bfloor = std::floor(bias_ns);
  const std::int64_t t_ns = whole_ns - static_cast<std::int64_t>(bfloor);
  const double sub_ns = -(bias_ns - bfloor);  // in (-1, 0]
  return gnss::GpsTime::from_gps_nanos(t_ns) + sub_ns * 1e-9;
}

/// Period (ns) the system's ReceivedSvTimeNanos is known modulo, and the shift (ns) from GPS time to
/// the system's time, from the State bits: week (GPS, QZSS, SBAS, IRNSS, Galileo with TOW), day
/// (GLONASS, TOD), 100 ms (Galileo E1C 2nd code lock without TOW, if the options allow), GPS week
/// shifted by -14 s (BeiDou). Returns why no pseudorange can be formed, if so (CODE_LOCK, TOW/TOD,
/// then MSEC_AMBIGUOUS are checked in that order).
inline std::optional<io::AndroidReject> android_code_period(gnss::System sys, std::uint32_t state,
                                                            const io::AndroidLogOptions& opt, std::int64_t& period_ns,
                                                            std::int64_t& shift_ns) {
  using gnss::System;
  using io::AndroidReject;
  namespace st = io::android_state;
  constexpr std::int64_t kNsPerS = 1000000000;
  std::optional<AndroidReject> why;
  period_ns = gnss::kSecondsPerWeek * kNsPerS;
  shift_ns = 0;
  const bool tow = (state & (st::kTowDecoded | st::kTowKnown)) != 0;
  switch (sys) {
    case System::GLONASS:
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!(state & (st::kGloTodDecoded | st::kGloTodKnown))) why = AndroidReject::kTimeOfWeekUnknown;
      period_ns = gnss::kSecondsPerDay * kNsPerS;
      break;
    case System::Galileo:
      if (!(state & (st::kGalE1bcCodeLock | st::kCodeLock))) why = AndroidReject::kNoCodeLock;
      else if (!tow) {
        if ((state & st::kGalE1c2ndCodeLock) && opt.galileo_100ms) period_ns = kAndroid100msNs;
        else why = AndroidReject::kTimeOfWeekUnknown;
      }
      break;
    case System::BeiDou:
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!tow) why = AndroidReject::kTimeOfWeekUnknown;
      shift_ns = -gnss::kGpsMinusBdtS * kNsPerS;
      break;
    default:  // GPS, QZSS, SBAS, IRNSS: GPS week
      if (!(state & st::kCodeLock)) why = AndroidReject::kNoCodeLock;
      else if (!tow) why = AndroidReject::kTimeOfWeekUnknown;
      break;
  }
  if (!why && (state & st::kMsecAmbiguous)) why = AndroidReject::kMsecAmbiguous;
  return why;
}

}  // namespace canyon::detail

// The helpers above as the GSDC reader and the GnssLogger writer name them.
namespace canyon::io::detail {
using canyon::detail::android_system;
using canyon::detail::band_of_frequency;
using canyon::detail::default_attribute;
using canyon::detail::floor_mod;
}  // namespace canyon::io::detail

namespace canyon::io {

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
  constexpr double c = gnss::kSpeedOfLight_mps;
  constexpr std::int64_t kNsPerS = 1000000000;
  constexpr std::int64_t kWeekNs = gnss::kSecondsPerWeek * kNsPerS;
  constexpr std::int64_t k100msNs = canyon::detail::kAndroid100msNs;
  AndroidPseudorange r;
  std::optional<AndroidReject>& why = r.rejected;
  const std::int64_t rx_sv_ns = received_sv_time_nanos;
  const double sv_unc_ns = sv_time_uncertainty_nanos;
  const std::int64_t full_bias = full_bias_nanos;
  std::int64_t period = kWeekNs, shift = 0;
  why = canyon::detail::android_code_period(sys, state, opt, period, shift);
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
    if (sys == gnss::System::GLONASS) {
      // GLONASS time of day: UTC(SU) + 3 h; UTC = GPST - leap seconds at the epoch.
      const int leap = gnss::detail::leap_seconds_at_gpst(gnss::detail::floor_div(t_rx, kNsPerS));
      t_rx += (gnss::kGlonassMinusUtcS - leap) * kNsPerS;
    }
    std::int64_t pr_ns = canyon::detail::floor_mod(t_rx, period) - (period == k100msNs ? canyon::detail::floor_mod(rx_sv_ns, period) : rx_sv_ns);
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

}  // namespace canyon::io
