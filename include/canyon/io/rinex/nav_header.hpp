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
#include <utility>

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

/// Where a0, a1, the reference time T and week W stand on a time-correction line (start column,
/// width) and the field names of their errors.
struct TimeCorrectionColumns {
  std::size_t a0, a0_len, a1, a1_len, t, t_len, w, w_len;
  const char *a0_field, *a1_field, *t_field, *w_field;
};
inline constexpr TimeCorrectionColumns kTimeSystemCorrColumns{
    5, 17, 22, 16, 38, 7, 45, 5, "TIME SYSTEM CORR a0", "TIME SYSTEM CORR a1", "TIME SYSTEM CORR T", "TIME SYSTEM CORR W"};
inline constexpr TimeCorrectionColumns kDeltaUtcColumns{
    3, 19, 22, 19, 41, 9, 50, 9, "DELTA-UTC A0", "DELTA-UTC A1", "DELTA-UTC T", "DELTA-UTC W"};

/// RINEX 3 TIME SYSTEM CORR (type in columns 1-4) or RINEX 2 DELTA-UTC: A0,A1,T,W (type "GPUT").
inline TimeSystemCorrection nav_time_correction(std::string_view l, std::size_t n, const std::string& name, std::string type,
                                                const TimeCorrectionColumns& k) {
  TimeSystemCorrection c;
  c.type = std::move(type);
  c.a0_s = rinex_number(l, k.a0, k.a0_len, name, n, k.a0_field);
  c.a1_sps = rinex_number(l, k.a1, k.a1_len, name, n, k.a1_field);
  c.ref_time_s = rinex_int(l, k.t, k.t_len, name, n, k.t_field);
  c.ref_week = rinex_int(l, k.w, k.w_len, name, n, k.w_field);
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
    h.time_corrections.push_back(
        nav_time_correction(l, line.number, name, std::string(column_slice(l, 0, 4)), kTimeSystemCorrColumns));
  } else if (label == "DELTA-UTC: A0,A1,T,W") {
    h.time_corrections.push_back(nav_time_correction(l, line.number, name, "GPUT", kDeltaUtcColumns));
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
