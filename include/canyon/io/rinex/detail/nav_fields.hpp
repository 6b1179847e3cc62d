// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/detail/nav_fields.hpp
/// Field parsing shared by the RINEX navigation header and body readers: fixed-column numbers and
/// integers (each error a ParseError naming file, line and field), the header label, the names of
/// a record's values, and the week-relative time placement.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// A fixed-column RINEX number: 'D'/'d' exponents accepted, blank -> 0 (unknown per RINEX). A value
/// that is not finite ("nan", "inf", an exponent out of range) is a ParseError too, naming `sat` when
/// the value belongs to a satellite's record.
inline double rinex_number(std::string_view line, std::size_t pos, std::size_t len, const std::string& file,
                           std::size_t line_no, const char* field, const gnss::SatId* sat = nullptr) {
  std::string_view s = trim(column_slice(line, pos, len));
  if (s.empty()) return 0.0;
  char buf[48];
  if (s.size() >= sizeof buf) throw ParseError(file, line_no, field, "field too long");
  for (std::size_t i = 0; i < s.size(); ++i) buf[i] = (s[i] == 'D' || s[i] == 'd') ? 'E' : s[i];
  double v = 0.0;
  if (!parse_double(std::string_view(buf, s.size()), v)) {
    // "-.123D-05" style (no leading digit) is valid Fortran; from_chars handles ".5" but not "+.5".
    throw ParseError(file, line_no, field, "not a number: '" + std::string(s) + "'");
  }
  if (!std::isfinite(v))
    throw ParseError(file, line_no, field,
                     (sat ? "value of " + sat->to_string() + " " : std::string("value ")) + "is not finite: '" + std::string(s) + "'");
  return v;
}

inline int rinex_int(std::string_view line, std::size_t pos, std::size_t len, const std::string& file,
                     std::size_t line_no, const char* field) {
  std::string_view s = trim(column_slice(line, pos, len));
  if (s.empty()) return 0;
  int v = 0;
  if (!parse_int(s, v)) throw ParseError(file, line_no, field, "not an integer: '" + std::string(s) + "'");
  return v;
}

inline std::string_view header_label(std::string_view line) { return trim(column_slice(line, 60, 20)); }

/// Names of the fields of a broadcast orbit record in order (for error messages).
inline const char* kepler_field_name(std::size_t i) {
  static const char* const names[] = {
      "af0", "af1", "af2", "IODE", "Crs", "Delta n", "M0", "Cuc", "e", "Cus", "sqrt(A)", "Toe", "Cic",
      "OMEGA0", "Cis", "i0", "Crc", "omega", "OMEGA DOT", "IDOT", "codes/data sources", "week",
      "L2P flag", "accuracy", "health", "TGD/BGD", "IODC/BGD/TGD2", "transmission time", "fit interval/AODC",
      "spare", "spare"};
  return i < sizeof names / sizeof names[0] ? names[i] : "value";
}
inline const char* glonass_field_name(std::size_t i) {
  static const char* const names[] = {"-TauN", "GammaN", "tk", "X", "Xdot", "Xacc", "health", "Y", "Ydot", "Yacc",
                                      "frequency number", "Z", "Zdot", "Zacc", "age", "status flags", "delta tau",
                                      "URAI", "health flags"};
  return i < sizeof names / sizeof names[0] ? names[i] : "value";
}

struct RecordLines {
  std::array<TextLine, 10> lines;
  std::size_t count = 0;
};

/// The full GpsTime nearest to `ref` whose week-relative seconds are `sow` in a scale whose week
/// starts `offset_s` after the GPS week (0 for GPST/GST, 14 s for BDT).
inline gnss::GpsTime nearest_week_time(const gnss::GpsTime& ref, double sow, std::int64_t offset_s) {
  const std::int64_t rel = ref.whole_s() - offset_s;
  const std::int64_t week_start = gnss::detail::floor_div(rel, gnss::kSecondsPerWeek) * gnss::kSecondsPerWeek + offset_s;
  gnss::GpsTime t = gnss::GpsTime::from_seconds(week_start) + sow;
  const double d = t - ref;
  if (d > 302400.0) t -= 604800.0;
  if (d < -302400.0) t += 604800.0;
  return t;
}

}  // namespace canyon::io::detail
