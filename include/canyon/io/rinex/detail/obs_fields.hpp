// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/detail/obs_fields.hpp
/// Field parsing shared by the RINEX observation header and body readers: numbers, integers and
/// calendar times of fixed columns, each error a ParseError naming file, line and field.

#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace canyon::detail {

/// Parses the fields of one RINEX observation file named `name` (in messages).
class RinexObsFields {
 public:
  explicit RinexObsFields(const std::string& name) : name_(name) {}

  const std::string& name() const noexcept { return name_; }

  [[noreturn]] void fail(std::size_t line, const std::string& field, const std::string& msg) const {
    throw ParseError(name_, line, field, msg);
  }
  double num(std::string_view s, std::size_t line, const char* field) const {
    double v = 0;
    if (!io::parse_double(s, v)) fail(line, field, "not a number: '" + std::string(io::trim(s)) + "'");
    return v;
  }
  int inum(std::string_view s, std::size_t line, const char* field) const {
    int v = 0;
    if (!io::parse_int(s, v)) fail(line, field, "not an integer: '" + std::string(io::trim(s)) + "'");
    return v;
  }
  /// Calendar time in the time system `ts` (GPS, GLO = UTC(SU), GAL, BDT; others as GPS) -> GPST.
  /// The calendar fields are range-checked first: a garbled date must not reach the time arithmetic.
  gnss::GpsTime to_time(int y, int mo, int d, int h, int mi, double sec, const std::string& ts, std::size_t lineno,
                        const char* field) const {
    if (y < 1980 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 24 || mi < 0 || mi > 59 ||
        !(sec >= 0.0 && sec < 61.0))
      fail(lineno, field, "date/time out of range");
    gnss::TimeScale scale = gnss::TimeScale::GPST;
    if (ts == "GLO") scale = gnss::TimeScale::UTC;  // RINEX: GLO epochs are UTC(SU)
    else if (ts == "GAL") scale = gnss::TimeScale::GST;
    else if (ts == "BDT") scale = gnss::TimeScale::BDT;
    return gnss::GpsTime::from_calendar(y, mo, d, h, mi, sec, scale);
  }

 private:
  const std::string& name_;
};

/// The epoch line of an observation epoch or event (RINEX 2 or 3 layout).
struct RinexEpochLine {
  int flag = 0;  ///< 0..6 once checked
  int nsat = 0;  ///< satellites, or special records of an event
  std::optional<gnss::GpsTime> time;  ///< blank for some events
  double clock_offset_s = std::numeric_limits<double>::quiet_NaN();
};

/// Thrown when the file ends inside the current epoch or event; caught by the body reader, which
/// drops that epoch and reports the truncation.
struct RinexCutShort {
  std::string what;
};

}  // namespace canyon::detail
