// SPDX-License-Identifier: MIT
#pragma once
/// \file android/detail/fix_status_records.hpp
/// GnssLogger Fix records (the phone's own position) -> AndroidLog::fixes and Status records (one
/// signal of GnssStatus) -> AndroidLog::statuses. Columns are found by name, with the names older
/// GnssLogger versions used.

#include <canyon/gnss/time.hpp>
#include <canyon/io/android/detail/record_fields.hpp>
#include <canyon/io/android/log_types.hpp>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

namespace canyon::detail {

/// Reads one Fix record into out.fixes; its time column (UnixTimeMillis, (UTC)TimeInMs or
/// utcTimeMillis) is required.
inline void read_android_fix(const AndroidRecordFields& r, io::AndroidLog& out) {
  auto pick = [&](std::initializer_list<const char*> names) {
    for (const char* n : names)
      if (int i = r.col(n); i >= 0) return i;
    return -1;
  };
  io::AndroidFix x;
  x.line = r.line();
  x.provider = r.size() > 1 ? std::string(r[1]) : std::string();
  x.latitude_deg = r.num(pick({"LatitudeDegrees", "Latitude"}));
  x.longitude_deg = r.num(pick({"LongitudeDegrees", "Longitude"}));
  x.altitude_m = r.num(pick({"AltitudeMeters", "Altitude"}));
  x.speed_mps = r.num(pick({"SpeedMps", "Speed"}));
  x.accuracy_m = r.num(pick({"AccuracyMeters", "Accuracy"}));
  x.bearing_deg = r.num(pick({"BearingDegrees", "Bearing"}));
  x.vertical_accuracy_m = r.num(pick({"VerticalAccuracyMeters"}));
  const int it = pick({"UnixTimeMillis", "(UTC)TimeInMs", "utcTimeMillis"});
  if (it < 0) r.fail("UnixTimeMillis", "Fix header has no time column");
  x.unix_time_ms = *r.i64(it, true);
  r.check_times(it, x.unix_time_ms, -1, std::nullopt);
  x.time = gnss::GpsTime::from_unix_ms(x.unix_time_ms);
  out.fixes.push_back(std::move(x));
}

/// Reads one Status record into out.statuses (absent columns keep the AndroidStatus defaults).
inline void read_android_status(const AndroidRecordFields& r, io::AndroidLog& out) {
  io::AndroidStatus s;
  s.line = r.line();
  const int it = r.col("UnixTimeMillis");
  if (it >= 0) {
    const std::int64_t utc = *r.i64(it, true);
    r.check_times(it, utc, -1, std::nullopt);
    s.time = gnss::GpsTime::from_unix_ms(utc);
  }
  s.constellation_type = static_cast<int>(r.i64(r.col("ConstellationType"), false).value_or(0));
  s.svid = static_cast<int>(r.i64(r.col("Svid"), false).value_or(0));
  s.carrier_frequency_hz = r.num(r.col("CarrierFrequencyHz"));
  s.cn0_dbhz = r.num(r.col("Cn0DbHz"));
  s.azimuth_deg = r.num(r.col("AzimuthDegrees"));
  s.elevation_deg = r.num(r.col("ElevationDegrees"));
  s.used_in_fix = r.i64(r.col("UsedInFix"), false).value_or(0) != 0;
  s.has_almanac = r.i64(r.col("HasAlmanacData"), false).value_or(0) != 0;
  s.has_ephemeris = r.i64(r.col("HasEphemerisData"), false).value_or(0) != 0;
  out.statuses.push_back(s);
}

}  // namespace canyon::detail
