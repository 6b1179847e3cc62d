// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/obs_body_v2.hpp
/// RINEX 2 observation records (RINEX 2.11, Gurtner & Estey 2007, Table A2), internal to
/// io/rinex_obs.hpp: the epoch line (2-digit year, satellite list from column 33, 12 satellites a
/// line with continuation lines), then per satellite ceil(types / 5) lines of 5 values
/// (F14.3, LLI, SSI) in `# / TYPES OF OBSERV` order.

#include <canyon/gnss/satellite.hpp>
#include <canyon/io/rinex/detail/obs_fields.hpp>
#include <canyon/io/rinex/obs_file.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::detail {

/// Columns before the first value of a record line, and the length of an epoch line up to its
/// satellite count (a last line shorter than that is cut).
inline constexpr std::size_t kRinex2RecordPrefix = 0, kRinex2EpochLineMin = 32;

/// The epoch time columns (for messages).
inline std::string_view rinex2_epoch_time_text(std::string_view l) { return io::trim(io::column_slice(l, 0, 26)); }

/// Epoch flag, satellite count, time (fields parsed in order: an error names the first bad one) and
/// receiver clock offset of a RINEX 2 epoch line.
inline RinexEpochLine read_rinex2_epoch_line(const RinexObsFields& p, std::string_view l, std::size_t eline,
                                             const std::string& time_system) {
  RinexEpochLine e;
  std::string_view fl = io::trim(io::column_slice(l, 28, 1));
  e.flag = fl.empty() ? 0 : p.inum(fl, eline, "epoch flag");
  std::string_view ns = io::trim(io::column_slice(l, 29, 3));
  e.nsat = ns.empty() ? 0 : p.inum(ns, eline, "number of satellites");
  if (!io::is_blank(io::column_slice(l, 0, 26))) {
    const int yy = p.inum(io::column_slice(l, 1, 2), eline, "epoch year");
    const int year = yy < 80 ? 2000 + yy : (yy < 100 ? 1900 + yy : yy);
    const int mo = p.inum(io::column_slice(l, 3, 3), eline, "epoch month");
    const int d = p.inum(io::column_slice(l, 6, 3), eline, "epoch day");
    const int hh = p.inum(io::column_slice(l, 9, 3), eline, "epoch hour");
    const int mi = p.inum(io::column_slice(l, 12, 3), eline, "epoch minute");
    const double sec = p.num(io::column_slice(l, 15, 11), eline, "epoch second");
    e.time = p.to_time(year, mo, d, hh, mi, sec, time_system, eline, "epoch");
  }
  std::string_view c = io::column_slice(l, 68, 12);
  if (!io::is_blank(c)) e.clock_offset_s = p.num(c, eline, "receiver clock offset");
  return e;
}

/// The satellite list of the epoch line `l` and its continuation lines (read from `lines` into
/// `ln`): nsat 3-column ids into `satlist`.
inline void read_rinex2_satellite_list(const RinexObsFields& p, io::LineReader& lines, io::TextLine& ln,
                                       std::string_view l, int nsat, std::vector<std::string_view>& satlist) {
  std::string_view cur = l;
  for (int i = 0; i < nsat; ++i) {
    if (i > 0 && i % 12 == 0) {
      if (!lines.next(ln))
        throw RinexCutShort{"the satellite list ends after " + std::to_string(i) + " of " + std::to_string(nsat) + " satellites"};
      cur = ln.text;
    }
    std::string_view s = io::column_slice(cur, 32 + 3 * (i % 12), 3);
    if (io::is_blank(s)) p.fail(ln.number, "satellite list", "satellite list shorter than announced");
    satlist.push_back(s);
  }
}

/// Lines of one satellite's record with `ntypes` observation types (5 a line, at least one).
inline int rinex2_record_lines(std::size_t ntypes) { return static_cast<int>(std::max<std::size_t>(1, (ntypes + 4) / 5)); }

/// Lines of the flag-6 (cycle slip) record of satellite `sat`: as many as its observation record.
inline int rinex2_cycle_slip_lines(std::string_view sat, const io::RinexObsHeader& H) {
  const char sc = sat.empty() ? ' ' : sat[0];
  auto sys = sc == ' ' ? std::optional<gnss::System>(gnss::System::GPS) : gnss::system_from_char(sc);
  return rinex2_record_lines(sys ? H.obs_types[static_cast<int>(*sys)].size() : H.rinex2_obs_types.size());
}

/// Where value `i` of a record starting at line `lineno` is: its line's text (`off` its column,
/// `lno` its line number). Throws when the types outnumber the record's lines (a changed type list).
inline std::string_view rinex2_value_line(const RinexObsFields& p, const std::vector<std::string_view>& obs_lines,
                                          std::size_t i, std::size_t lineno, std::size_t& off, std::size_t& lno) {
  if (i / 5 >= obs_lines.size())
    throw ParseError(p.name(), lineno, "# / TYPES OF OBSERV", "more observation types than the record has lines for");
  off = 16 * (i % 5);
  lno = lineno + i / 5;
  return obs_lines[i / 5];
}

/// Reads the nsat satellite records of an epoch (ids in `satlist`), each handed to
/// `emit(sat_text, first_line, obs_lines)`. `last_is_record` is set once a record line is read.
template <class Emit>
void read_rinex2_records(io::LineReader& lines, io::TextLine& ln, const io::RinexObsHeader& H, int nsat,
                         const std::vector<std::string_view>& satlist, std::vector<std::string_view>& obs_lines,
                         bool& last_is_record, Emit&& emit) {
  for (int i = 0; i < nsat; ++i) {
    obs_lines.clear();
    const int nl = rinex2_record_lines(H.rinex2_obs_types.size());
    std::size_t first_line = 0;
    for (int k = 0; k < nl; ++k) {
      if (!lines.next(ln))
        throw RinexCutShort{std::to_string(i) + " of " + std::to_string(nsat) + " satellite records (" +
                            std::string(io::trim(satlist[i])) + ": " + std::to_string(k) + " of " + std::to_string(nl) +
                            " lines)"};
      if (k == 0) first_line = ln.number;
      obs_lines.push_back(ln.text);
      last_is_record = true;
    }
    emit(satlist[i], first_line, obs_lines);
  }
}

}  // namespace canyon::detail
