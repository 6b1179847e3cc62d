// SPDX-License-Identifier: MIT
#pragma once
/// \file track_pos.hpp
/// A method's track as an RTKLIB solution file (.pos: lat/lon/height, GPST week/tow), with the
/// header lines RTKLIB writes and the standard deviations of the ENU position covariance, so that
/// rtkplot, pos2kml and canyon's own reader (io/rtklib_pos.hpp) read it as one of RTKLIB's.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/methods/detail/track_text.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/track_segments.hpp>

namespace canyon::methods {

/// The RTKLIB quality flag Q of a row (rtklib.h: SOLQ_NONE 0, FIX 1, FLOAT 2, SBAS 3, DGPS 4,
/// SINGLE 5, PPP 6, DR 7): ok → 5 (single: code-based), motion_only → 7 (dead reckoning: carried by
/// the motion/PDR factors or the filter's prediction alone), suspect → 0 (no valid quality; the row
/// is still written so nothing is lost), no_solution → 0 (not written).
inline int pos_quality(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::Ok: return 5;
    case SolutionStatus::MotionOnly: return 7;
    case SolutionStatus::Suspect: return 0;
    case SolutionStatus::NoSolution: return 0;
  }
  return 0;
}

/// What the `%` header of a .pos file says about the run, in RTKLIB's lines (postpos.c outheader,
/// solution.c outprcopts); a member left empty is not written.
struct PosHeader {
  std::string program = "canyon";               ///< `% program   :`
  std::vector<std::string> input_files;         ///< one `% inp file  :` line each (observations, nav, IMU)
  std::optional<gnss::GpsTime> obs_start;       ///< `% obs start :`; default: the track's first row
  std::optional<gnss::GpsTime> obs_end;         ///< `% obs end   :`; default: the track's last row
  std::string pos_mode = "single";              ///< `% pos mode  :` (RTKLIB's names: single, ppp-kinematic, ...)
  std::optional<double> elevation_mask_deg;     ///< `% elev mask : 15.0 deg`
  std::string ionosphere, troposphere;          ///< `% ionos opt :`, `% tropo opt :` (e.g. broadcast, saastamoinen)
  std::string ephemeris;                        ///< `% ephemeris :` (e.g. broadcast)
  std::vector<std::string> navigation_systems;  ///< `% navi sys  :` (e.g. gps glonass galileo)
};

/// The standard deviations of a .pos row from the ENU covariance C (E = 0, N = 1, U = 2), in
/// RTKLIB's column order sdn, sde, sdu, sdne, sdeu, sdun: √C_NN, √C_EE, √C_UU, then the off-diagonal
/// terms as RTKLIB writes them, the signed square root sgn(c)·√|c| of C_EN, C_EU, C_NU (solution.c,
/// sqvar). All 0 where the covariance is not finite (RTKLIB's value for "unknown").
inline Eigen::Matrix<double, 6, 1> pos_standard_deviations(const Eigen::Matrix3d& c_enu_m2) {
  Eigen::Matrix<double, 6, 1> sd = Eigen::Matrix<double, 6, 1>::Zero();
  if (!c_enu_m2.allFinite()) return sd;
  auto root = [](double v) { return std::sqrt(std::max(0.0, v)); };
  auto signed_root = [](double c) { return c < 0.0 ? -std::sqrt(-c) : std::sqrt(c); };
  sd << root(c_enu_m2(1, 1)), root(c_enu_m2(0, 0)), root(c_enu_m2(2, 2)), signed_root(c_enu_m2(0, 1)),
      signed_root(c_enu_m2(0, 2)), signed_root(c_enu_m2(1, 2));
  return sd;
}

namespace detail {
/// `% obs start : 2005/04/02 00:00:00.0 GPST (week1316 518400.0s)` as RTKLIB writes it.
inline void write_pos_time_line(std::ofstream& f, const char* label, const gnss::GpsTime& t) {
  const gnss::GpsTime r = gnss::GpsTime::from_seconds(t.whole_s(), std::round(t.frac_s() * 10.0) / 10.0);
  const gnss::Calendar c = r.to_calendar(gnss::TimeScale::GPST);
  char line[128];
  std::snprintf(line, sizeof line, "%% %s : %04d/%02d/%02d %02d:%02d:%04.1f GPST (week%04d %8.1fs)\n", label, c.year,
                c.month, c.day, c.hour, c.minute, c.second, r.week(), r.tow_s());
  f << line;
}

/// The `%` lines of a .pos file above its column header.
inline void write_pos_header(std::ofstream& f, const std::vector<EpochSolution>& sol, const PosHeader& h) {
  f << "% program   : " << h.program << '\n';
  for (const std::string& in : h.input_files) f << "% inp file  : " << in << '\n';
  if (h.obs_start || !sol.empty()) write_pos_time_line(f, "obs start", h.obs_start ? *h.obs_start : sol.front().time);
  if (h.obs_end || !sol.empty()) write_pos_time_line(f, "obs end  ", h.obs_end ? *h.obs_end : sol.back().time);
  f << "% pos mode  : " << h.pos_mode << '\n';
  if (h.elevation_mask_deg) {
    char m[48];
    std::snprintf(m, sizeof m, "%% elev mask : %.1f deg\n", *h.elevation_mask_deg);
    f << m;
  }
  if (!h.ionosphere.empty()) f << "% ionos opt : " << h.ionosphere << '\n';
  if (!h.troposphere.empty()) f << "% tropo opt : " << h.troposphere << '\n';
  if (!h.ephemeris.empty()) f << "% ephemeris : " << h.ephemeris << '\n';
  if (!h.navigation_systems.empty()) {
    f << "% navi sys  :";
    for (const std::string& s : h.navigation_systems) f << ' ' << s;
    f << '\n';
  }
  f << "%\n% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,7:dr,0:suspect,"
       "ns=# of satellites)\n"
    << "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  "
       "sdeu(m)  sdun(m) age(s)  ratio\n";
}
}  // namespace detail

/// RTKLIB solution format (lat/lon/height in degrees, GPST week/tow), readable by rtkplot and
/// pos2kml. Q follows the status (pos_quality); every row with a position is written, suspect ones
/// with Q = 0; the sd columns come from covariance_enu_m2 (pos_standard_deviations); age and ratio 0.
inline void write_solution_pos(const std::string& path, const std::vector<EpochSolution>& sol, const PosHeader& header) {
  std::ofstream f = detail::open_track_file(path);
  detail::write_pos_header(f, sol, header);
  char line[256];
  for (const auto& s : sol) {
    if (!has_track_position(s)) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    const Eigen::Matrix<double, 6, 1> sd = pos_standard_deviations(s.covariance_enu_m2);
    std::snprintf(line, sizeof line, "%4d %10.3f   %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f\n",
                  s.time.week(), s.time.tow_s(), detail::rad_to_deg(g.lat_rad), detail::rad_to_deg(g.lon_rad), g.height_m,
                  pos_quality(s.status), s.num_sats, sd[0], sd[1], sd[2], sd[3], sd[4], sd[5], 0.0, 0.0);
    f << line;
  }
  detail::finish_track_file(f, path);
}

/// The same with only the program line given (`% program   : <program>`).
inline void write_solution_pos(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& program) {
  PosHeader h;
  h.program = program;
  write_solution_pos(path, sol, h);
}

}  // namespace canyon::methods
