// SPDX-License-Identifier: MIT
#pragma once
/// \file time.hpp
/// canyon's one time type, `GpsTime`: continuous GPS time (GPST) since the GPS epoch
/// 1980-01-06 00:00:00 GPST, held as whole seconds (int64) plus a fraction in [0, 1), so that
/// nanosecond-resolution Android timestamps and week-long differences keep full precision.
/// Conversions to and from UTC (leap seconds), Galileo System Time, BeiDou Time and GLONASS time.
///
/// Time scales (IS-GPS-200 §20.3.3.5.2.4, Galileo OS SIS ICD §5.1.2, BDS-SIS-ICD-B1I §4.3,
/// GLONASS ICD 5.1 §3.3.3):
///   GPST = UTC + leap seconds (18 s since 2017-01-01);
///   GST  = GPST (sub-ns offset ignored); GST week 0 starts at GPS week 1024 (1999-08-22);
///   BDT  = GPST - 14 s; BDT week 0 starts 2006-01-01 00:00:00 UTC = GPS week 1356, TOW 14 s;
///   GLONASST = UTC(SU) + 3 h (no leap-second offset to UTC; it follows UTC's leap seconds).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <canyon/util/error.hpp>

namespace canyon::gnss {

/// A time scale in which a calendar date or a week/tow can be expressed.
enum class TimeScale { GPST, UTC, GST, BDT, GLONASST /* UTC(SU) + 3 h */ };

inline constexpr std::int64_t kSecondsPerDay = 86400;
inline constexpr std::int64_t kSecondsPerWeek = 604800;
/// Unix time (UTC seconds since 1970-01-01) of the GPS epoch 1980-01-06 00:00:00 (no leap seconds then).
inline constexpr std::int64_t kGpsEpochUnixS = 315964800;
/// GPST - BDT, seconds (BDS-SIS-ICD-B1I §4.3).
inline constexpr std::int64_t kGpsMinusBdtS = 14;
/// GPS week of BDT week 0 and of GST week 0.
inline constexpr int kBdtWeekOffset = 1356;
inline constexpr int kGstWeekOffset = 1024;
/// GLONASST - UTC, seconds.
inline constexpr std::int64_t kGlonassMinusUtcS = 3 * 3600;

namespace detail {

/// Days from 1970-01-01 to year-month-day of the proleptic Gregorian calendar (H. Hinnant's algorithm).
constexpr std::int64_t days_from_civil(std::int64_t y, int m, int d) noexcept {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t yoe = y - era * 400;
  const std::int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

/// Inverse of days_from_civil.
constexpr void civil_from_days(std::int64_t z, int& y, int& m, int& d) noexcept {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yoe + era * 400 + (m <= 2 ? 1 : 0));
}

constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) noexcept {
  const std::int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

/// Seconds since the GPS epoch of a calendar date taken in a scale without offset to GPST.
constexpr std::int64_t gps_epoch_seconds_of(int y, int mo, int d) noexcept {
  return (days_from_civil(y, mo, d) - days_from_civil(1980, 1, 6)) * kSecondsPerDay;
}

/// One UTC leap second insertion: from utc_s (UTC seconds since the GPS epoch, no leaps counted),
/// GPST - UTC equals leap_s.
struct LeapEntry {
  std::int64_t utc_s;
  int leap_s;
};

/// GPST - UTC from IERS Bulletin C (every insertion since 1980; the last, 2017-01-01, made it 18 s).
/// Must be extended when IERS announces a new leap second (none announced as of 2025).
inline constexpr LeapEntry kLeapTable[] = {
    {gps_epoch_seconds_of(1981, 7, 1), 1},  {gps_epoch_seconds_of(1982, 7, 1), 2},
    {gps_epoch_seconds_of(1983, 7, 1), 3},  {gps_epoch_seconds_of(1985, 7, 1), 4},
    {gps_epoch_seconds_of(1988, 1, 1), 5},  {gps_epoch_seconds_of(1990, 1, 1), 6},
    {gps_epoch_seconds_of(1991, 1, 1), 7},  {gps_epoch_seconds_of(1992, 7, 1), 8},
    {gps_epoch_seconds_of(1993, 7, 1), 9},  {gps_epoch_seconds_of(1994, 7, 1), 10},
    {gps_epoch_seconds_of(1996, 1, 1), 11}, {gps_epoch_seconds_of(1997, 7, 1), 12},
    {gps_epoch_seconds_of(1999, 1, 1), 13}, {gps_epoch_seconds_of(2006, 1, 1), 14},
    {gps_epoch_seconds_of(2009, 1, 1), 15}, {gps_epoch_seconds_of(2012, 7, 1), 16},
    {gps_epoch_seconds_of(2015, 7, 1), 17}, {gps_epoch_seconds_of(2017, 1, 1), 18},
};

/// GPST - UTC for a UTC instant given as UTC seconds since the GPS epoch (leap seconds not counted).
constexpr int leap_seconds_at_utc(std::int64_t utc_s) noexcept {
  int leap = 0;
  for (const auto& e : kLeapTable) {
    if (utc_s >= e.utc_s) leap = e.leap_s;
  }
  return leap;
}

/// GPST - UTC for a GPST instant (seconds since the GPS epoch). A leap insertion takes effect at
/// GPST = utc_s + leap_s; during the inserted second (UTC 23:59:60) the old value is returned.
constexpr int leap_seconds_at_gpst(std::int64_t gps_s) noexcept {
  int leap = 0;
  for (const auto& e : kLeapTable) {
    if (gps_s >= e.utc_s + e.leap_s) leap = e.leap_s;
  }
  return leap;
}

}  // namespace detail

/// Broken-down calendar time in some time scale.
struct Calendar {
  int year = 1980, month = 1, day = 6, hour = 0, minute = 0;
  double second = 0.0;
};

/// Continuous GPS time: whole seconds since 1980-01-06 00:00:00 GPST plus a fraction in [0, 1).
/// Invariant: 0 <= frac_s() < 1. Comparisons are exact; differences are exact to ~1e-16 s relative
/// to their own magnitude (the whole parts are subtracted in integers).
class GpsTime {
 public:
  GpsTime() = default;

  static GpsTime from_seconds(std::int64_t whole_s, double frac_s = 0.0) {
    if (!(std::fabs(frac_s) < 1e15)) throw canyon::Error("GpsTime: non-finite or out-of-range seconds");
    GpsTime t;
    t.whole_ = whole_s;
    t.frac_ = frac_s;
    t.normalise();
    return t;
  }
  /// Seconds since the GPS epoch given as one double (loses precision below ~1e-7 s at today's epochs).
  static GpsTime from_seconds_double(double s) {
    if (!(std::fabs(s) < 1e15)) throw canyon::Error("GpsTime: non-finite or out-of-range seconds");
    const double w = std::floor(s);
    return from_seconds(static_cast<std::int64_t>(w), s - w);
  }
  /// Full (not modulo-1024) GPS week and time of week.
  static GpsTime from_week_tow(int week, double tow_s) {
    return from_seconds(static_cast<std::int64_t>(week) * kSecondsPerWeek, tow_s);
  }
  /// BeiDou week and BDT time of week.
  static GpsTime from_bdt_week_tow(int bdt_week, double tow_s) {
    return from_seconds(static_cast<std::int64_t>(bdt_week + kBdtWeekOffset) * kSecondsPerWeek + kGpsMinusBdtS,
                        tow_s);
  }
  /// Galileo week (GST, week 0 = GPS week 1024) and time of week.
  static GpsTime from_gst_week_tow(int gst_week, double tow_s) {
    return from_week_tow(gst_week + kGstWeekOffset, tow_s);
  }
  /// Nanoseconds since the GPS epoch (Android: TimeNanos - FullBiasNanos - BiasNanos domain).
  static GpsTime from_gps_nanos(std::int64_t gps_ns) {
    const std::int64_t whole = detail::floor_div(gps_ns, 1000000000);
    const std::int64_t rem = gps_ns - whole * 1000000000;
    return from_seconds(whole, static_cast<double>(rem) * 1e-9);
  }
  /// UTC milliseconds since 1970-01-01 (Unix time, e.g. Android's utcTimeMillis), leap seconds applied.
  static GpsTime from_unix_ms(std::int64_t utc_unix_ms) {
    const std::int64_t ms = utc_unix_ms - kGpsEpochUnixS * 1000;
    const std::int64_t whole_utc = detail::floor_div(ms, 1000);
    const std::int64_t rem = ms - whole_utc * 1000;
    return from_seconds(whole_utc + detail::leap_seconds_at_utc(whole_utc), static_cast<double>(rem) * 1e-3);
  }
  /// A calendar date and time of day in `scale`. For UTC the leap seconds at that date are added;
  /// an inserted leap second is written 23:59:60 and maps to its own GPST second.
  static GpsTime from_calendar(int year, int month, int day, int hour, int minute, double second,
                               TimeScale scale = TimeScale::GPST) {
    const double wsec = std::floor(second);
    std::int64_t s = detail::gps_epoch_seconds_of(year, month, day) + hour * 3600 + minute * 60 +
                     static_cast<std::int64_t>(wsec);
    const double frac = second - wsec;
    // second = 60 is an inserted leap second (23:59:60 UTC): it takes the old GPST - UTC.
    const bool in_leap = wsec >= 60.0;
    switch (scale) {
      case TimeScale::GPST:
      case TimeScale::GST:
        break;
      case TimeScale::BDT:
        s += kGpsMinusBdtS;
        break;
      case TimeScale::UTC:
        s += detail::leap_seconds_at_utc(in_leap ? s - 1 : s);
        break;
      case TimeScale::GLONASST:
        s -= kGlonassMinusUtcS;
        s += detail::leap_seconds_at_utc(in_leap ? s - 1 : s);
        break;
    }
    return from_seconds(s, frac);
  }

  std::int64_t whole_s() const noexcept { return whole_; }
  double frac_s() const noexcept { return frac_; }
  /// Seconds since the GPS epoch as one double (precision ~1e-7 s; use for logging or coarse work).
  double to_seconds_double() const noexcept { return static_cast<double>(whole_) + frac_; }

  /// Full GPS week number (not modulo 1024) and time of week in [0, 604800).
  int week() const noexcept { return static_cast<int>(detail::floor_div(whole_, kSecondsPerWeek)); }
  double tow_s() const noexcept {
    return static_cast<double>(whole_ - detail::floor_div(whole_, kSecondsPerWeek) * kSecondsPerWeek) + frac_;
  }
  /// BeiDou week and BDT time of week.
  int bdt_week() const noexcept {
    return static_cast<int>(detail::floor_div(bdt_whole(), kSecondsPerWeek));
  }
  double bdt_tow_s() const noexcept {
    const std::int64_t b = bdt_whole();
    return static_cast<double>(b - detail::floor_div(b, kSecondsPerWeek) * kSecondsPerWeek) + frac_;
  }
  /// Galileo week (GST week 0 = GPS week 1024) and time of week (= GPS TOW).
  int gst_week() const noexcept { return week() - kGstWeekOffset; }
  double gst_tow_s() const noexcept { return tow_s(); }

  /// GPST - UTC (leap seconds) at this instant.
  int leap_seconds() const noexcept { return detail::leap_seconds_at_gpst(whole_); }
  /// GLONASS time of day in [0, 86400) s (UTC(SU) + 3 h), as used by GLONASS ephemerides (tb, tk).
  double glonass_tod_s() const noexcept {
    const std::int64_t g = glonass_whole();
    return static_cast<double>(g - detail::floor_div(g, kSecondsPerDay) * kSecondsPerDay) + frac_;
  }

  /// Difference this - ref in seconds, with the whole parts subtracted exactly.
  double seconds_since(const GpsTime& ref) const noexcept {
    return static_cast<double>(whole_ - ref.whole_) + (frac_ - ref.frac_);
  }
  double operator-(const GpsTime& o) const noexcept { return seconds_since(o); }
  GpsTime operator+(double dt_s) const {
    GpsTime t = *this;
    t += dt_s;
    return t;
  }
  GpsTime operator-(double dt_s) const { return *this + (-dt_s); }
  /// Throws canyon::Error for a non-finite or absurd (> 1e15 s) offset instead of overflowing.
  GpsTime& operator+=(double dt_s) {
    if (!(std::fabs(dt_s) < 1e15)) throw canyon::Error("GpsTime: adding a non-finite or out-of-range offset");
    const double w = std::floor(dt_s);
    whole_ += static_cast<std::int64_t>(w);
    frac_ += dt_s - w;
    normalise();
    return *this;
  }
  GpsTime& operator-=(double dt_s) { return *this += -dt_s; }

  bool operator==(const GpsTime& o) const noexcept { return whole_ == o.whole_ && frac_ == o.frac_; }
  bool operator!=(const GpsTime& o) const noexcept { return !(*this == o); }
  bool operator<(const GpsTime& o) const noexcept {
    return whole_ < o.whole_ || (whole_ == o.whole_ && frac_ < o.frac_);
  }
  bool operator>(const GpsTime& o) const noexcept { return o < *this; }
  bool operator<=(const GpsTime& o) const noexcept { return !(o < *this); }
  bool operator>=(const GpsTime& o) const noexcept { return !(*this < o); }

  /// UTC milliseconds since 1970 (rounded to the nearest ms). During an inserted leap second the
  /// result repeats the following second, as Unix time does.
  std::int64_t to_unix_ms() const noexcept {
    const std::int64_t utc = whole_ - leap_seconds();
    return (utc + kGpsEpochUnixS) * 1000 + static_cast<std::int64_t>(std::llround(frac_ * 1000.0));
  }
  /// Nanoseconds since the GPS epoch (rounded).
  std::int64_t to_gps_nanos() const noexcept {
    return whole_ * 1000000000 + static_cast<std::int64_t>(std::llround(frac_ * 1e9));
  }

  /// Calendar date and time in `scale`.
  /// During an inserted leap second UTC and GLONASST show 23:59:60 (second in [60, 61)).
  Calendar to_calendar(TimeScale scale = TimeScale::GPST) const noexcept {
    std::int64_t s = whole_;
    const bool in_leap = (scale == TimeScale::UTC || scale == TimeScale::GLONASST) &&
                         detail::leap_seconds_at_gpst(whole_ + 1) > detail::leap_seconds_at_gpst(whole_);
    switch (scale) {
      case TimeScale::GPST:
      case TimeScale::GST:
        break;
      case TimeScale::BDT:
        s -= kGpsMinusBdtS;
        break;
      case TimeScale::UTC:
        s -= leap_seconds();
        break;
      case TimeScale::GLONASST:
        s = glonass_whole();
        break;
    }
    if (in_leap) --s;  // show the inserted second as :60 of the previous second's minute
    const std::int64_t days = detail::floor_div(s, kSecondsPerDay);
    const std::int64_t sod = s - days * kSecondsPerDay;
    Calendar c;
    detail::civil_from_days(days + detail::days_from_civil(1980, 1, 6), c.year, c.month, c.day);
    c.hour = static_cast<int>(sod / 3600);
    c.minute = static_cast<int>((sod % 3600) / 60);
    c.second = static_cast<double>(sod % 60) + frac_ + (in_leap ? 1.0 : 0.0);
    return c;
  }

  /// ISO-8601-like text "2021-04-28T13:50:00.000000000 GPST" with `decimals` digits of the second.
  std::string to_string(TimeScale scale = TimeScale::GPST, int decimals = 3) const {
    // Round the fraction first so that 59.9999 does not print as 60.000.
    const double scale10 = std::pow(10.0, decimals);
    GpsTime r = *this;
    const double fr = std::round(frac_ * scale10) / scale10;
    r.frac_ = 0.0;
    r += fr;
    const Calendar c = r.to_calendar(scale);
    const double sec_frac = c.second - std::floor(c.second);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d", c.year, c.month, c.day, c.hour, c.minute,
                  static_cast<int>(std::floor(c.second)));
    std::string out = buf;
    if (decimals > 0) {
      char fbuf[32];
      std::snprintf(fbuf, sizeof fbuf, "%.*f", decimals, sec_frac);
      out += (fbuf + 1);  // skip the leading '0'
    }
    static const char* const names[] = {"GPST", "UTC", "GST", "BDT", "GLONASST"};
    out += ' ';
    out += names[static_cast<int>(scale)];
    return out;
  }

 private:
  void normalise() {
    if (!(frac_ >= 0.0 && frac_ < 1.0)) {
      const double w = std::floor(frac_);
      whole_ += static_cast<std::int64_t>(w);
      frac_ -= w;
      if (frac_ >= 1.0) {  // rounding of e.g. -1e-17 - floor(-1e-17)
        frac_ = 0.0;
        ++whole_;
      }
    }
  }
  std::int64_t bdt_whole() const noexcept {
    return whole_ - kGpsMinusBdtS - static_cast<std::int64_t>(kBdtWeekOffset) * kSecondsPerWeek;
  }
  std::int64_t glonass_whole() const noexcept { return whole_ - leap_seconds() + kGlonassMinusUtcS; }

  std::int64_t whole_ = 0;
  double frac_ = 0.0;
};

/// GPST - UTC in seconds at GPS time `t` (0 before 1981-07-01, 18 from 2017-01-01; see detail::kLeapTable).
inline int leap_seconds_at(const GpsTime& t) noexcept { return t.leap_seconds(); }

/// Convert a GPS week that is known only modulo 1024 (e.g. from a RINEX 2 header or LNAV) to the full
/// week closest to `ref_week`.
inline int resolve_week_rollover(int week_mod1024, int ref_week) noexcept {
  int w = week_mod1024 + (ref_week - week_mod1024 + 512) / 1024 * 1024;
  if (w - ref_week > 512) w -= 1024;
  if (ref_week - w > 512) w += 1024;
  return w;
}

}  // namespace canyon::gnss
