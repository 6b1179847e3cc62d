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

/// Epoch line " yy mm dd hh mm ss.sssssss  f nnn" (satellite ids from column 33, clock offset from
/// column 69); record lines hold values from column 1.
inline constexpr RinexBodyLayout kRinex2Body{
    {{28, 1}, {29, 3}, {0, 26}, {1, 2}, {3, 3}, {6, 3}, {9, 3}, {12, 3}, {15, 11}, {68, 12}, true, false}, 0, 32};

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
