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
  std::string name_;
};

/// The epoch line of an observation epoch or event (RINEX 2 or 3 layout).
struct RinexEpochLine {
  int flag = 0;  ///< 0..6 once checked
  int nsat = 0;  ///< satellites, or special records of an event
  std::optional<gnss::GpsTime> time;  ///< blank for some events
  double clock_offset_s = std::numeric_limits<double>::quiet_NaN();
};

/// Where the fields of an epoch line stand ({first column, width}, 0-based), per RINEX version.
struct RinexEpochColumns {
  struct Span {
    std::size_t col, width;
  };
  Span flag, nsat, time, year, month, day, hour, minute, second, clock;
  bool two_digit_year;  ///< RINEX 2: yy < 80 -> 20yy, else 19yy
  bool marker;          ///< RINEX 3: the line starts with '>'
};

/// Line layout of one RINEX version's body.
struct RinexBodyLayout {
  RinexEpochColumns epoch;
  std::size_t record_prefix;   ///< columns before the first value of a record line (satellite id)
  std::size_t epoch_line_min;  ///< length of an epoch line up to its satellite count
};

/// The epoch time columns of the epoch line `l` (for messages).
inline std::string_view rinex_epoch_time_text(std::string_view l, const RinexEpochColumns& c) {
  return io::trim(io::column_slice(l, c.time.col, c.time.width));
}

/// Epoch flag, satellite count, time (fields parsed in order: an error names the first bad one) and
/// receiver clock offset of the epoch line `l` (number `eline`) laid out as `c`.
inline RinexEpochLine read_rinex_epoch_line(const RinexObsFields& p, std::string_view l, std::size_t eline,
                                            const std::string& time_system, const RinexEpochColumns& c) {
  auto at = [&](RinexEpochColumns::Span s) { return io::column_slice(l, s.col, s.width); };
  if (c.marker && l[0] != '>') p.fail(eline, "epoch", "expected an epoch line starting with '>'");
  RinexEpochLine e;
  const std::string_view fl = io::trim(at(c.flag));
  e.flag = fl.empty() ? 0 : p.inum(fl, eline, "epoch flag");
  const std::string_view ns = io::trim(at(c.nsat));
  e.nsat = ns.empty() ? 0 : p.inum(ns, eline, "number of satellites");
  if (!io::is_blank(at(c.time))) {
    int year = p.inum(at(c.year), eline, "epoch year");
    if (c.two_digit_year) year = year < 80 ? 2000 + year : (year < 100 ? 1900 + year : year);
    const int mo = p.inum(at(c.month), eline, "epoch month");
    const int d = p.inum(at(c.day), eline, "epoch day");
    const int hh = p.inum(at(c.hour), eline, "epoch hour");
    const int mi = p.inum(at(c.minute), eline, "epoch minute");
    const double sec = p.num(at(c.second), eline, "epoch second");
    e.time = p.to_time(year, mo, d, hh, mi, sec, time_system, eline, "epoch");
  }
  const std::string_view clk = at(c.clock);
  if (!io::is_blank(clk)) e.clock_offset_s = p.num(clk, eline, "receiver clock offset");
  return e;
}

/// Thrown when the file ends inside the current epoch or event; caught by the body reader, which
/// drops that epoch and reports the truncation.
struct RinexCutShort {
  std::string what;
};

}  // namespace canyon::detail
