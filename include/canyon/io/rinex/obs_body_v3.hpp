// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/obs_body_v3.hpp
/// RINEX 3 observation records (RINEX 3.05, IGS/RTCM 2020, Table A3), internal to io/rinex_obs.hpp:
/// the epoch line "> yyyy mm dd hh mm ss.sssssss  f nnn" with the receiver clock offset from column
/// 42, then one line per satellite: its id (A3) and the values (F14.3, LLI, SSI) in
/// `SYS / # / OBS TYPES` order of its system.

#include <canyon/io/rinex/detail/obs_fields.hpp>
#include <canyon/io/text_file.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::detail {

/// Columns before the first value of a record line (the satellite id), and the length of an epoch
/// line up to its satellite count (a last line shorter than that is cut).
inline constexpr std::size_t kRinex3RecordPrefix = 3, kRinex3EpochLineMin = 35;

/// The epoch time columns (for messages).
inline std::string_view rinex3_epoch_time_text(std::string_view l) { return io::trim(io::column_slice(l, 2, 27)); }

/// Epoch flag, satellite count, time (fields parsed in order: an error names the first bad one) and
/// receiver clock offset of a RINEX 3 epoch line.
inline RinexEpochLine read_rinex3_epoch_line(const RinexObsFields& p, std::string_view l, std::size_t eline,
                                             const std::string& time_system) {
  RinexEpochLine e;
  if (l[0] != '>') p.fail(eline, "epoch", "expected an epoch line starting with '>'");
  std::string_view fl = io::trim(io::column_slice(l, 31, 1));
  e.flag = fl.empty() ? 0 : p.inum(fl, eline, "epoch flag");
  std::string_view ns = io::trim(io::column_slice(l, 32, 3));
  e.nsat = ns.empty() ? 0 : p.inum(ns, eline, "number of satellites");
  if (!io::is_blank(io::column_slice(l, 2, 27))) {
    const int y = p.inum(io::column_slice(l, 2, 4), eline, "epoch year");
    const int mo = p.inum(io::column_slice(l, 7, 2), eline, "epoch month");
    const int d = p.inum(io::column_slice(l, 10, 2), eline, "epoch day");
    const int hh = p.inum(io::column_slice(l, 13, 2), eline, "epoch hour");
    const int mi = p.inum(io::column_slice(l, 16, 2), eline, "epoch minute");
    const double sec = p.num(io::column_slice(l, 18, 11), eline, "epoch second");
    e.time = p.to_time(y, mo, d, hh, mi, sec, time_system, eline, "epoch");
  }
  std::string_view c = io::column_slice(l, 41, 15);
  if (!io::is_blank(c)) e.clock_offset_s = p.num(c, eline, "receiver clock offset");
  return e;
}

/// Where value `i` of a record is: its (only) line, `off` its column.
inline std::string_view rinex3_value_line(const std::vector<std::string_view>& obs_lines, std::size_t i,
                                          std::size_t& off) {
  off = kRinex3RecordPrefix + 16 * i;
  return obs_lines[0];
}

/// Reads the nsat satellite records of an epoch, each handed to `emit(sat_text, line, obs_lines)`.
/// A line starting with '>' before nsat records is an error. `last_is_record` is set once a record
/// line is read.
template <class Emit>
void read_rinex3_records(const RinexObsFields& p, io::LineReader& lines, io::TextLine& ln, int nsat,
                         std::vector<std::string_view>& obs_lines, bool& last_is_record, Emit&& emit) {
  for (int i = 0; i < nsat; ++i) {
    obs_lines.clear();
    if (!lines.next(ln)) throw RinexCutShort{std::to_string(i) + " of " + std::to_string(nsat) + " satellite records"};
    if (!ln.text.empty() && ln.text[0] == '>')
      p.fail(ln.number, "satellite records",
             "epoch announced " + std::to_string(nsat) + " satellites, found " + std::to_string(i));
    obs_lines.push_back(ln.text);
    last_is_record = true;
    emit(io::column_slice(ln.text, 0, 3), ln.number, obs_lines);
  }
}

}  // namespace canyon::detail
