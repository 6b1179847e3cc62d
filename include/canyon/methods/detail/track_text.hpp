// SPDX-License-Identifier: MIT
#pragma once
/// \file track_text.hpp
/// The text pieces the track writers (methods/track_export.hpp) share: opening and closing a track
/// file so a write error is reported, XML escaping, UTC times rounded to the millisecond, NMEA
/// angles and checksums. Nothing here allocates per epoch except xml_escape (once per name).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/util/error.hpp>

namespace canyon::methods::detail {

/// Opens a track file for writing, or throws naming the path.
inline std::ofstream open_track_file(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open file for writing");
  return f;
}

/// Flushes and closes a track file, so that a full disk or a broken pipe is an error rather than a
/// truncated track that looks complete.
inline void finish_track_file(std::ofstream& f, const std::string& path) {
  f.flush();
  f.close();
  if (f.fail()) throw Error(path + ": write error (disk full, or the file became unwritable)");
}

inline double rad_to_deg(double rad) { return rad * 180.0 / gnss::kPi; }

/// `s` with the five XML special characters replaced by entities (names of tracks, file names).
inline std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

/// The UTC calendar date of `t` rounded to the nearest millisecond (GPST − UTC from the leap-second
/// table of gnss/time.hpp), so that 59.9996 s is written as the next minute's 00.000 and never as
/// 60.000. The second is a whole number of milliseconds (exact to ~1e-12 s).
inline gnss::Calendar utc_calendar_ms(const gnss::GpsTime& t) {
  const double ms = std::round(t.frac_s() * 1000.0);
  return gnss::GpsTime::from_seconds(t.whole_s(), ms / 1000.0).to_calendar(gnss::TimeScale::UTC);
}

/// Milliseconds of a calendar second rounded by utc_calendar_ms (0..60999: an inserted leap second
/// reads 60 s).
inline int calendar_ms(const gnss::Calendar& c) { return static_cast<int>(std::lround(c.second * 1000.0)); }

/// ISO 8601 UTC with milliseconds, "2021-04-28T19:00:00.000Z" (KML `<when>`, GPX `<time>`).
inline void format_iso_utc_ms(const gnss::GpsTime& t, char (&buf)[64]) {
  const gnss::Calendar c = utc_calendar_ms(t);
  const int ms = calendar_ms(c);
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", c.year, c.month, c.day, c.hour, c.minute,
                ms / 1000, ms % 1000);
}

/// An angle in NMEA's (d)ddmm.mmmmmmm form with its hemisphere letter: `deg_digits` 2 for latitude,
/// 3 for longitude; 7 decimals of a minute (0.2 mm), rounded once in integers so that the minutes
/// never print as 60.
inline void format_nmea_angle(double angle_deg, int deg_digits, char positive, char negative, char (&buf)[48]) {
  constexpr std::int64_t kUnitsPerMinute = 10000000;  // 1e7: 7 decimals
  const std::int64_t units = std::llround(std::fabs(angle_deg) * 60.0 * kUnitsPerMinute);
  const std::int64_t deg = units / (60 * kUnitsPerMinute);
  const std::int64_t rest = units - deg * 60 * kUnitsPerMinute;
  std::snprintf(buf, sizeof buf, "%0*lld%02lld.%07lld,%c", deg_digits, static_cast<long long>(deg),
                static_cast<long long>(rest / kUnitsPerMinute), static_cast<long long>(rest % kUnitsPerMinute),
                angle_deg < 0.0 ? negative : positive);
}

/// NMEA 0183 checksum: the XOR of every character between '$' and '*' (`body` excludes both).
inline unsigned nmea_checksum(const char* body) {
  unsigned x = 0;
  for (const char* p = body; *p; ++p) x ^= static_cast<unsigned char>(*p);
  return x;
}

/// Writes "$<body>*HH\r\n", HH the checksum in upper-case hex.
inline void write_nmea_sentence(std::ofstream& f, const char* body) {
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", nmea_checksum(body));
  f << '$' << body << tail;
}

}  // namespace canyon::methods::detail
