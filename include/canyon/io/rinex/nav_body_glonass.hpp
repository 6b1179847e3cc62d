// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/nav_body_glonass.hpp
/// A GLONASS navigation record (RINEX 2 'G' files, RINEX 3 'R' records) to a
/// gnss::GlonassEphemeris: epoch in UTC, -TauN, GammaN, the message frame time, position, velocity
/// and acceleration in PZ-90 (km -> m), health, frequency number (-7..13), age, and RINEX 3's
/// delta tau.

#include <cmath>
#include <cstddef>
#include <string>

#include <Eigen/Core>

#include <canyon/gnss/glonass_ephemeris.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/io/rinex/detail/nav_record.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// Message frame time: `tk_s` is seconds of the UTC day (v2) or UTC week (v3); anchored on toe's
/// UTC day, the day nearest toe.
inline gnss::GpsTime glonass_frame_time(const NavEpoch& ep, const gnss::GpsTime& toe, double tk_s) {
  using gnss::GpsTime;
  const double tk_day = std::fmod(tk_s, 86400.0);
  const GpsTime day0 = GpsTime::from_calendar(ep.year, ep.month, ep.day, 0, 0, 0.0, gnss::TimeScale::UTC);
  GpsTime tof = day0 + tk_day;
  if (tof - toe > 43200.0) tof -= 86400.0;
  if (tof - toe < -43200.0) tof += 86400.0;
  return tof;
}

/// The ephemeris of a complete GLONASS record (at least 3 orbit lines).
inline gnss::GlonassEphemeris glonass_ephemeris(const gnss::SatId& sat, const NavEpoch& ep, const NavRecordValues& v,
                                                const RecordLines& rec, bool v3) {
  const std::size_t orbit_lines = rec.count - 1;
  gnss::GlonassEphemeris e;
  e.sat = sat;
  e.toe = gnss::GpsTime::from_calendar(ep.year, ep.month, ep.day, ep.hour, ep.minute, ep.second, gnss::TimeScale::UTC);
  e.tau_n_s = -v[0];
  e.gamma_n = v[1];
  e.tof = glonass_frame_time(ep, e.toe, v.time_value(2));
  e.position_m = Eigen::Vector3d(v[3], v[7], v[11]) * 1e3;
  e.velocity_mps = Eigen::Vector3d(v[4], v[8], v[12]) * 1e3;
  e.acceleration_mps2 = Eigen::Vector3d(v[5], v[9], v[13]) * 1e3;
  e.health = v.int_value(6);
  (void)v.int_value(10);  // range check before the rounding cast
  e.frequency_channel = static_cast<int>(std::lround(v[10]));
  e.age_days = v.int_value(14);
  if (orbit_lines >= 4 && v3) e.dtau_s = v[16];
  if (e.frequency_channel < -7 || e.frequency_channel > 13) {
    throw ParseError(*v.file, rec.lines[2].number, "frequency number", "out of range: " + std::to_string(e.frequency_channel));
  }
  return e;
}

}  // namespace canyon::io::detail
