// SPDX-License-Identifier: MIT
#pragma once
/// \file track_nmea.hpp
/// A method's track as NMEA 0183 sentences (talker GN, combined GNSS): per epoch with a position a
/// GGA (fix) and an RMC (recommended minimum: date, speed, course), each with its checksum and CR LF,
/// as a receiver would stream them; rows without a position are omitted (a time gap). A ZDA (UTC
/// date) comes before the first GGA and before the first GGA of each new UTC day, so that a reader
/// that dates a GGA from the last date it saw (RTKLIB) dates the first one too.
///
/// Fields that canyon does not know are left empty rather than invented: HDOP, age of differential
/// corrections, station id, magnetic variation, and the course where the horizontal speed is below
/// kNmeaMinCourseSpeedMps (at rest the direction of the velocity is noise). The altitude field is
/// the WGS-84 ellipsoidal height with the geoid separation written 0.000: canyon applies no geoid
/// model, and a reader's altitude + separation is then the ellipsoidal height exactly.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/methods/detail/track_text.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/track_segments.hpp>

namespace canyon::methods {

/// Below this horizontal speed the RMC course field is left empty.
inline constexpr double kNmeaMinCourseSpeedMps = 0.1;
/// Metres per second in one knot (1852 m / 3600 s).
inline constexpr double kMpsPerKnot = 1852.0 / 3600.0;

/// The GGA fix quality of a status (NMEA 0183 2.3: 0 invalid, 1 GPS fix, 2 DGPS, ..., 6 estimated
/// (dead reckoning)): ok → 1, motion_only → 6, suspect → 0 (the position is written but marked
/// invalid, as the .pos Q = 0), no_solution → 0 (no sentence is written).
inline int nmea_fix_quality(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::Ok: return 1;
    case SolutionStatus::MotionOnly: return 6;
    case SolutionStatus::Suspect: return 0;
    case SolutionStatus::NoSolution: return 0;
  }
  return 0;
}

namespace detail {
/// "hhmmss.sss" and "ddmmyy" of `t` in UTC (to the millisecond).
inline void format_nmea_time(const gnss::GpsTime& t, char (&hms)[64], char (&date)[40]) {
  const gnss::Calendar c = utc_calendar_ms(t);
  const int ms = calendar_ms(c);
  std::snprintf(hms, sizeof hms, "%02d%02d%02d.%03d", c.hour, c.minute, ms / 1000, ms % 1000);
  std::snprintf(date, sizeof date, "%02d%02d%02d", c.day, c.month, c.year % 100);
}

/// Speed over ground (knots) and course over ground (degrees from true north, [0, 360)) of an ECEF
/// velocity at `g`, as RMC fields: both empty when the velocity is not finite, the course empty
/// below kNmeaMinCourseSpeedMps.
inline void format_nmea_speed_course(const Eigen::Vector3d& v_ecef_mps, const gnss::Geodetic& g, char (&speed)[24],
                                     char (&course)[24]) {
  speed[0] = course[0] = '\0';
  if (!v_ecef_mps.allFinite()) return;
  const Eigen::Vector3d v = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * v_ecef_mps;
  const double h = std::hypot(v.x(), v.y());
  std::snprintf(speed, sizeof speed, "%.3f", h / kMpsPerKnot);
  if (h < kNmeaMinCourseSpeedMps) return;
  double c = rad_to_deg(std::atan2(v.x(), v.y()));
  if (c < 0.0) c += 360.0;
  std::snprintf(course, sizeof course, "%.2f", c >= 359.995 ? 0.0 : c);
}
}  // namespace detail

/// NMEA 0183 ZDA (first epoch and each new UTC day), GGA + RMC per epoch with a position (file
/// comment). GGA: UTC time, latitude and longitude in (d)ddmm.mmmmmmm, the fix quality (nmea_fix_quality), the satellites used, HDOP
/// empty, altitude = ellipsoidal height, geoid separation 0. RMC: status A (valid) for ok and
/// motion_only and V (void) for suspect, speed in knots, course, date ddmmyy, magnetic variation
/// empty, mode A (autonomous), E (estimated: motion_only) or N (not valid: suspect).
inline void write_solution_nmea(const std::string& path, const std::vector<EpochSolution>& sol) {
  std::ofstream f = detail::open_track_file(path);
  char body[320], hms[64], date[40], lat[48], lon[48], speed[24], course[24];
  int last_day = -1;
  for (const EpochSolution& s : sol) {
    if (!has_track_position(s)) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    detail::format_nmea_time(s.time, hms, date);
    if (const gnss::Calendar c = detail::utc_calendar_ms(s.time); c.year * 400 + c.month * 32 + c.day != last_day) {
      last_day = c.year * 400 + c.month * 32 + c.day;
      std::snprintf(body, sizeof body, "GNZDA,%s,%02d,%02d,%04d,00,00", hms, c.day, c.month, c.year);
      detail::write_nmea_sentence(f, body);
    }
    detail::format_nmea_angle(detail::rad_to_deg(g.lat_rad), 2, 'N', 'S', lat);
    detail::format_nmea_angle(detail::rad_to_deg(g.lon_rad), 3, 'E', 'W', lon);
    std::snprintf(body, sizeof body, "GNGGA,%s,%s,%s,%d,%02d,,%.3f,M,0.000,M,,", hms, lat, lon, nmea_fix_quality(s.status),
                  s.num_sats, g.height_m);
    detail::write_nmea_sentence(f, body);
    detail::format_nmea_speed_course(s.velocity_ecef_mps, g, speed, course);
    const bool valid = s.status != SolutionStatus::Suspect;
    const char mode = s.status == SolutionStatus::Ok ? 'A' : s.status == SolutionStatus::MotionOnly ? 'E' : 'N';
    std::snprintf(body, sizeof body, "GNRMC,%s,%c,%s,%s,%s,%s,%s,,,%c", hms, valid ? 'A' : 'V', lat, lon, speed, course,
                  date, mode);
    detail::write_nmea_sentence(f, body);
  }
  detail::finish_track_file(f, path);
}

}  // namespace canyon::methods
