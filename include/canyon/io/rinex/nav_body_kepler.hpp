// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/nav_body_kepler.hpp
/// A broadcast orbit record of GPS, Galileo, BeiDou, QZSS or NavIC to a gnss::KeplerEphemeris:
/// clock polynomial at toc (BDT for BeiDou, GPST otherwise), the Keplerian elements and their
/// corrections, week, accuracy, health, group delays; the system-specific fields (Galileo data
/// source and BGD E5b/E1, BeiDou TGD2 and AODC, GPS/QZSS IODC and fit interval). toe and the
/// transmission time are placed in the week nearest toc.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/io/rinex/detail/nav_record.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// The Keplerian elements and their harmonic corrections (values 3-19 of the record).
inline void read_kepler_elements(gnss::KeplerEphemeris& e, const NavRecordValues& v) {
  e.iode = v.int_value(3);
  e.crs_m = v[4];
  e.delta_n_radps = v[5];
  e.m0_rad = v[6];
  e.cuc_rad = v[7];
  e.e = v[8];
  e.cus_rad = v[9];
  e.sqrt_a = v[10];
  e.toe_sow = v.time_value(11);
  e.cic_rad = v[12];
  e.omega0_rad = v[13];
  e.cis_rad = v[14];
  e.i0_rad = v[15];
  e.crc_m = v[16];
  e.omega_rad = v[17];
  e.omega_dot_radps = v[18];
  e.idot_radps = v[19];
}

/// The ephemeris of a broadcast orbit record with at least 6 orbit lines (the 7th carries the
/// transmission time).
inline gnss::KeplerEphemeris kepler_ephemeris(const gnss::SatId& sat, const NavEpoch& ep, const NavRecordValues& v,
                                              const RecordLines& rec) {
  using gnss::System;
  const std::size_t orbit_lines = rec.count - 1;
  gnss::KeplerEphemeris e;
  e.sat = sat;
  const bool bds = sat.system == System::BeiDou;
  // BDT weeks start 14 s after GPS weeks (the 1356-week offset does not matter modulo a week).
  const std::int64_t week_start_offset_s = bds ? gnss::kGpsMinusBdtS : 0;
  e.toc = gnss::GpsTime::from_calendar(ep.year, ep.month, ep.day, ep.hour, ep.minute, ep.second,
                                       bds ? gnss::TimeScale::BDT : gnss::TimeScale::GPST);
  e.af0_s = v[0];
  e.af1_sps = v[1];
  e.af2_sps2 = v[2];
  read_kepler_elements(e, v);
  e.week = v.int_value(21);
  e.ura_m = v[23];
  e.health = v.int_value(24);
  e.tgd_s[0] = v[25];
  if (sat.system == System::Galileo) {
    e.data_source = static_cast<std::uint32_t>(v.int_value(20));
    e.tgd_s[1] = v[26];
  } else if (bds) {
    e.tgd_s[1] = v[26];
    e.iodc = v.int_value(28);  // AODC
  } else {
    e.iodc = v.int_value(26);
    if (sat.system == System::GPS || sat.system == System::QZSS) e.fit_interval_h = v[28];
  }
  if (e.sqrt_a < 1000.0 || e.e < 0.0 || e.e >= 1.0) {
    throw ParseError(*v.file, rec.lines[2].number, "sqrt(A)/e",
                     "implausible orbit of " + sat.to_string() + " (sqrt(A) = " + std::to_string(e.sqrt_a) + ")");
  }
  // toe from its seconds of week, in the week nearest toc (robust to week-number conventions).
  e.toe = nearest_week_time(e.toc, e.toe_sow, week_start_offset_s);
  if (orbit_lines >= 7 && std::fabs(v[27]) < 1e8) {
    e.ttr = nearest_week_time(e.toc, v[27], week_start_offset_s);
  }
  return e;
}

}  // namespace canyon::io::detail
