// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/nav_header.hpp
/// Header of a RINEX 2/3 navigation file (internal to io/rinex_nav.hpp), one line at a time by its
/// label: RINEX VERSION / TYPE (RINEX 4 and non-navigation types rejected), ION ALPHA/BETA,
/// IONOSPHERIC CORR, TIME SYSTEM CORR, DELTA-UTC, CORR TO SYSTEM TIME, LEAP SECONDS, END OF HEADER.
/// Other labels are ignored.

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/io/rinex/nav_file.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// RINEX VERSION / TYPE: version, file type and system (RINEX 2: the system from the file type).
inline void nav_version_type(std::string_view l, std::size_t n, const std::string& name, RinexNavHeader& h) {
  h.version = rinex_number(l, 0, 9, name, n, "RINEX VERSION");
  h.file_type = l.size() > 20 ? l[20] : ' ';
  h.system = l.size() > 40 && l[40] != ' ' ? l[40] : 'G';
  if (h.version >= 4.0) throw ParseError(name, n, "RINEX VERSION", "RINEX 4 navigation files are not supported");
  if (h.version < 3.0) {
    if (h.file_type == 'N') h.system = 'G';
    else if (h.file_type == 'G') h.system = 'R';
    else if (h.file_type == 'H') h.system = 'S';
    else if (h.file_type == 'E') h.system = 'E';
    else throw ParseError(name, n, "FILE TYPE", std::string("not a navigation file: '") + h.file_type + "'");
  } else if (h.file_type != 'N') {
    throw ParseError(name, n, "FILE TYPE", std::string("not a navigation file: '") + h.file_type + "'");
  }
}

/// RINEX 2 ION ALPHA / ION BETA: GPS Klobuchar coefficients.
inline void nav_ion_alpha_beta(std::string_view l, std::string_view label, std::size_t n, const std::string& name,
                               RinexNavHeader& h) {
  auto& arr = label == "ION ALPHA" ? h.gps_iono.alpha : h.gps_iono.beta;
  for (int i = 0; i < 4; ++i) arr[i] = rinex_number(l, 2 + 12 * i, 12, name, n, "ION ALPHA/BETA");
}

/// RINEX 3 IONOSPHERIC CORR: Klobuchar halves per system, or Galileo's NeQuick a_i.
inline void nav_ionospheric_corr(std::string_view l, std::size_t n, const std::string& name, RinexNavHeader& h) {
  const std::string_view type = column_slice(l, 0, 4);
  double v[4];
  for (int i = 0; i < 4; ++i) v[i] = rinex_number(l, 5 + 12 * i, 12, name, n, "IONOSPHERIC CORR");
  auto put = [&](std::array<double, 4>& a) { for (int i = 0; i < 4; ++i) a[i] = v[i]; };
  if (type == "GPSA") put(h.gps_iono.alpha);
  else if (type == "GPSB") put(h.gps_iono.beta);
  else if (type == "BDSA") put(h.bds_iono.alpha);
  else if (type == "BDSB") put(h.bds_iono.beta);
  else if (type == "QZSA") put(h.qzss_iono.alpha);
  else if (type == "QZSB") put(h.qzss_iono.beta);
  else if (type == "IRNA") put(h.irnss_iono.alpha);
  else if (type == "IRNB") put(h.irnss_iono.beta);
  else if (type == "GAL ") h.gal_iono.ai = {v[0], v[1], v[2]};
}

/// RINEX 3 TIME SYSTEM CORR.
inline TimeSystemCorrection nav_time_system_corr(std::string_view l, std::size_t n, const std::string& name) {
  TimeSystemCorrection c;
  c.type = std::string(column_slice(l, 0, 4));
  c.a0_s = rinex_number(l, 5, 17, name, n, "TIME SYSTEM CORR a0");
  c.a1_sps = rinex_number(l, 22, 16, name, n, "TIME SYSTEM CORR a1");
  c.ref_time_s = rinex_int(l, 38, 7, name, n, "TIME SYSTEM CORR T");
  c.ref_week = rinex_int(l, 45, 5, name, n, "TIME SYSTEM CORR W");
  return c;
}

/// RINEX 2 DELTA-UTC: A0,A1,T,W (GPS to UTC).
inline TimeSystemCorrection nav_delta_utc(std::string_view l, std::size_t n, const std::string& name) {
  TimeSystemCorrection c;
  c.type = "GPUT";
  c.a0_s = rinex_number(l, 3, 19, name, n, "DELTA-UTC A0");
  c.a1_sps = rinex_number(l, 22, 19, name, n, "DELTA-UTC A1");
  c.ref_time_s = rinex_int(l, 41, 9, name, n, "DELTA-UTC T");
  c.ref_week = rinex_int(l, 50, 9, name, n, "DELTA-UTC W");
  return c;
}

/// RINEX 2 CORR TO SYSTEM TIME (GLONASS to UTC).
inline TimeSystemCorrection nav_corr_to_system_time(std::string_view l, std::size_t n, const std::string& name) {
  TimeSystemCorrection c;
  c.type = "GLUT";
  c.a0_s = rinex_number(l, 21, 19, name, n, "CORR TO SYSTEM TIME");
  return c;
}

/// Applies one header line to `h`; true at END OF HEADER. `have_version` is set by RINEX VERSION / TYPE.
inline bool nav_header_line(const TextLine& line, const std::string& name, RinexNavHeader& h, bool& have_version) {
  const std::string_view l = line.text;
  const std::string_view label = header_label(l);
  if (label == "RINEX VERSION / TYPE") {
    nav_version_type(l, line.number, name, h);
    have_version = true;
  } else if (label == "ION ALPHA" || label == "ION BETA") {
    nav_ion_alpha_beta(l, label, line.number, name, h);
  } else if (label == "IONOSPHERIC CORR") {
    nav_ionospheric_corr(l, line.number, name, h);
  } else if (label == "TIME SYSTEM CORR") {
    h.time_corrections.push_back(nav_time_system_corr(l, line.number, name));
  } else if (label == "DELTA-UTC: A0,A1,T,W") {
    h.time_corrections.push_back(nav_delta_utc(l, line.number, name));
  } else if (label == "CORR TO SYSTEM TIME") {
    h.time_corrections.push_back(nav_corr_to_system_time(l, line.number, name));
  } else if (label == "LEAP SECONDS") {
    h.leap_seconds = rinex_int(l, 0, 6, name, line.number, "LEAP SECONDS");
  } else if (label == "END OF HEADER") {
    return true;
  }
  return false;
}

/// Reads the header from `reader` up to and including END OF HEADER. A file without RINEX VERSION
/// / TYPE or without END OF HEADER is a ParseError.
inline void read_nav_header(LineReader& reader, const std::string& name, RinexNavHeader& h) {
  TextLine line;
  bool have_version = false, end_of_header = false;
  while (reader.next(line)) {
    if (nav_header_line(line, name, h, have_version)) {
      end_of_header = true;
      break;
    }
  }
  if (!have_version) throw ParseError(name, 1, "RINEX VERSION / TYPE", "missing header line");
  if (!end_of_header)
    throw ParseError(name, std::max<std::size_t>(reader.line_number(), 1), "END OF HEADER",
                     "file ends inside the header (no END OF HEADER)");
}

}  // namespace canyon::io::detail
