// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/detail/nav_record.hpp
/// One navigation record as read from its lines: the epoch as written and all values in order with
/// the line each came from, so a value out of range is reported at its own line and field.

#include <cmath>
#include <cstddef>
#include <string>

#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// The epoch of a record (toc; toe of GLONASS) as written, in the record's time scale.
struct NavEpoch {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
};

/// All values of one record, in order (3 on the epoch line, 4 on each orbit line), with their
/// line numbers. Values used as integers (IODE, week, health, ...) or as times are read through
/// int_value / time_value, which check the range first: a cast of an out-of-range double is
/// undefined behaviour, a non-finite time cannot be placed.
struct NavRecordValues {
  static constexpr std::size_t kMax = 40;
  double v[kMax] = {};
  std::size_t vline[kMax] = {};
  std::size_t count = 0;
  bool glonass = false;        ///< names the values as GLONASS fields
  std::size_t first_line = 0;  ///< the epoch line (for values without a line)
  const std::string* file = nullptr;

  double operator[](std::size_t i) const { return v[i]; }
  const char* field_name(std::size_t i) const { return glonass ? glonass_field_name(i) : kepler_field_name(i); }
  std::size_t line_of(std::size_t i) const { return vline[i] > 0 ? vline[i] : first_line; }
  int int_value(std::size_t i) const {
    if (!(std::fabs(v[i]) < 2147483647.0))
      throw ParseError(*file, line_of(i), field_name(i), "integer value out of range: " + std::to_string(v[i]));
    return static_cast<int>(v[i]);
  }
  double time_value(std::size_t i) const {
    if (!(std::fabs(v[i]) < 1.0e7))
      throw ParseError(*file, line_of(i), field_name(i), "time of week/day out of range: " + std::to_string(v[i]));
    return v[i];
  }
};

/// Reads every value of `rec` (19 columns each, from `first_col` on the epoch line and `cont_col`
/// on the orbit lines); a bad number is a ParseError naming its field and `sat`.
inline NavRecordValues read_nav_record_values(const RecordLines& rec, const gnss::SatId& sat, bool glonass, std::size_t first_col,
                                          std::size_t cont_col, const std::string& name) {
  NavRecordValues out;
  out.glonass = glonass;
  out.first_line = rec.lines[0].number;
  out.file = &name;
  std::size_t& nv = out.count;
  for (int k = 0; k < 3; ++k, ++nv) {
    out.v[nv] = rinex_number(rec.lines[0].text, first_col + 19 * k, 19, name, out.first_line, out.field_name(nv), &sat);
    out.vline[nv] = out.first_line;
  }
  for (std::size_t li = 1; li < rec.count; ++li) {
    for (int k = 0; k < 4 && nv < NavRecordValues::kMax; ++k, ++nv) {
      out.v[nv] = rinex_number(rec.lines[li].text, cont_col + 19 * k, 19, name, rec.lines[li].number, out.field_name(nv), &sat);
      out.vline[nv] = rec.lines[li].number;
    }
  }
  return out;
}

}  // namespace canyon::io::detail
