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

/// Epoch line "> yyyy mm dd hh mm ss.sssssss  f nnn" (clock offset from column 42); record lines
/// start with the satellite id (A3).
inline constexpr RinexBodyLayout kRinex3Body{
    {{31, 1}, {32, 3}, {2, 27}, {2, 4}, {7, 2}, {10, 2}, {13, 2}, {16, 2}, {18, 11}, {41, 15}, false, true}, 3, 35};

/// Where value `i` of a record is: its (only) line, `off` its column.
inline std::string_view rinex3_value_line(const std::vector<std::string_view>& obs_lines, std::size_t i,
                                          std::size_t& off) {
  off = kRinex3Body.record_prefix + 16 * i;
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
