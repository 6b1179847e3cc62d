// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/nav_body.hpp
/// Records of a RINEX 2/3 navigation file after its header (internal to io/rinex_nav.hpp): each
/// record is its epoch line and the orbit lines up to the next record start; its satellite is told
/// from the line (RINEX 3) or the header (RINEX 2), its values read in order, and the ephemeris
/// built by rinex/nav_body_glonass.hpp or rinex/nav_body_kepler.hpp. SBAS records, unknown
/// systems and invalid satellite numbers are skipped and counted. The file's last record may be
/// cut (fewer orbit lines than a complete record, or a last line without terminator that ends
/// inside a value): it is dropped and reported in RinexNavData::truncation; an incomplete record
/// before the end of the file is a ParseError.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/io/rinex/detail/nav_record.hpp>
#include <canyon/io/rinex/nav_body_glonass.hpp>
#include <canyon/io/rinex/nav_body_kepler.hpp>
#include <canyon/io/rinex/nav_file.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io::detail {

/// Reads the records from `reader` (positioned after END OF HEADER) into `out`.
class RinexNavBodyReader {
 public:
  RinexNavBodyReader(std::string_view text, const std::string& name, LineReader& reader, RinexNavData& out)
      : name_(name), reader_(reader), out_(out), terminated_(ends_with_line_terminator(text)),
        v3_(out.header.version >= 3.0), first_col_(v3_ ? 23 : 22), cont_col_(v3_ ? 4 : 3) {}

  void read() {
    TextLine first;
    bool pending = reader_.next(first);
    while (pending) {
      if (is_blank(first.text)) {
        pending = reader_.next(first);
        continue;
      }
      if (!is_record_start(first.text)) {
        throw ParseError(name_, first.number, "record", "continuation line without a record start");
      }
      RecordLines rec;
      pending = collect_record(first, rec);
      read_record(rec, !pending);
    }
  }

 private:
  /// RINEX 3: a record starts in column 1; RINEX 2: the PRN in columns 1-2.
  bool is_record_start(std::string_view l) const {
    if (l.empty()) return false;
    if (v3_) return l[0] != ' ';
    return (l[0] != ' ' || (l.size() > 1 && l[1] != ' '));
  }

  /// `first` and its non-blank continuation lines (at most rec.lines.size() kept) into `rec`; true
  /// when the next record's first line was read, into `first`.
  bool collect_record(TextLine& first, RecordLines& rec) {
    rec.lines[rec.count++] = first;
    TextLine line;
    while (reader_.next(line)) {
      if (is_blank(line.text)) continue;
      if (is_record_start(line.text)) {
        first = line;
        return true;
      }
      if (rec.count < rec.lines.size()) rec.lines[rec.count++] = line;
    }
    return false;
  }

  /// Drops the file's last record `rec`, saying why in `what`.
  void drop_last_record(const RecordLines& rec, const std::string& what) {
    const std::size_t n0 = rec.lines[0].number;
    out_.truncation = make_truncation(name_, n0,
                                      "file ends inside the record at line " + std::to_string(n0) + " (" +
                                          std::string(trim(column_slice(rec.lines[0].text, 0, v3_ ? 23 : 22))) + "): " + what +
                                          "; that record dropped");
  }

  /// True when `last` (the last line of the record, on the epoch line if `only_line`) ends inside a
  /// value: the values after the first column are not a whole number of 19-column fields.
  bool ends_inside_a_value(const TextLine& last, bool only_line) const {
    std::size_t n = last.text.size();
    while (n > 0 && last.text[n - 1] == ' ') --n;
    const std::size_t col0 = only_line ? first_col_ : cont_col_;
    return n <= col0 || (n - col0) % 19 != 0;
  }

  /// One record: stored, skipped and counted, or (the file's last record, cut) dropped.
  void read_record(const RecordLines& rec, bool last_record) {
    const TextLine& last_line = rec.lines[rec.count - 1];
    const bool last_line_cut_possible = last_record && !terminated_ && last_line.number == reader_.line_number();
    if (last_line_cut_possible && ends_inside_a_value(last_line, rec.count == 1)) {
      drop_last_record(rec, "its last line " + std::to_string(last_line.number) + " is cut short");
      return;
    }
    try {
      decode_record(rec, last_record);
    } catch (const ParseError& e) {
      if (!(last_line_cut_possible && e.line() == last_line.number)) throw;
      drop_last_record(rec, "its last line " + std::to_string(last_line.number) + " is cut short (" +
                                without_location(e.what(), name_, e.line()) + ")");
    }
  }

  /// The record's satellite, or nullopt (counted) for an unknown system, SBAS or an invalid number.
  std::optional<gnss::SatId> record_satellite(const TextLine& first) {
    using gnss::System;
    const std::string_view l0 = first.text;
    System sys;
    int prn = 0;
    if (v3_) {
      const auto s = gnss::system_from_char(l0[0]);
      if (!s) {
        ++out_.skipped_unknown_system;
        return std::nullopt;
      }
      sys = *s;
      prn = rinex_int(l0, 1, 2, name_, first.number, "satellite number");
    } else {
      const char h = out_.header.system;
      sys = h == 'R' ? System::GLONASS : (h == 'S' ? System::SBAS : (h == 'E' ? System::Galileo : System::GPS));
      prn = rinex_int(l0, 0, 2, name_, first.number, "PRN");
    }
    if (sys == System::SBAS) {
      ++out_.skipped[static_cast<int>(sys)];
      return std::nullopt;
    }
    const auto sat = gnss::sat_from_svid(sys, prn);
    if (!sat) ++out_.skipped_invalid_satellite;
    return sat;
  }

  /// The epoch of the record's first line (RINEX 2: two-digit year, 80-99 -> 19xx); an impossible
  /// date is a ParseError.
  NavEpoch record_epoch(const TextLine& first) const {
    const std::string_view l0 = first.text;
    const std::size_t n0 = first.number;
    NavEpoch ep;
    if (v3_) {
      ep.year = rinex_int(l0, 4, 4, name_, n0, "epoch year");
      ep.month = rinex_int(l0, 9, 2, name_, n0, "epoch month");
      ep.day = rinex_int(l0, 12, 2, name_, n0, "epoch day");
      ep.hour = rinex_int(l0, 15, 2, name_, n0, "epoch hour");
      ep.minute = rinex_int(l0, 18, 2, name_, n0, "epoch minute");
      ep.second = rinex_number(l0, 21, 2, name_, n0, "epoch second");
    } else {
      ep.year = rinex_int(l0, 3, 2, name_, n0, "epoch year");
      ep.year += ep.year < 80 ? 2000 : 1900;
      ep.month = rinex_int(l0, 6, 2, name_, n0, "epoch month");
      ep.day = rinex_int(l0, 9, 2, name_, n0, "epoch day");
      ep.hour = rinex_int(l0, 12, 2, name_, n0, "epoch hour");
      ep.minute = rinex_int(l0, 15, 2, name_, n0, "epoch minute");
      ep.second = rinex_number(l0, 17, 5, name_, n0, "epoch second");
    }
    if (ep.month < 1 || ep.month > 12 || ep.day < 1 || ep.day > 31 || ep.hour < 0 || ep.hour > 24 || ep.minute < 0 ||
        ep.minute > 59 || !(ep.second >= 0.0 && ep.second < 61.0)) {
      throw ParseError(name_, n0, "epoch", "invalid date");
    }
    return ep;
  }

  /// Satellite, epoch and values of `rec`, then its ephemeris by system (a GLONASS record needs 3
  /// orbit lines, a broadcast orbit record 6; the file's last record with fewer is dropped).
  void decode_record(const RecordLines& rec, bool last_record) {
    const std::size_t n0 = rec.lines[0].number;
    const std::optional<gnss::SatId> sat = record_satellite(rec.lines[0]);
    if (!sat) return;
    const NavEpoch ep = record_epoch(rec.lines[0]);
    const bool glo = sat->system == gnss::System::GLONASS;
    const NavRecordValues v = read_nav_record_values(rec, *sat, glo, first_col_, cont_col_, name_);
    const std::size_t orbit_lines = rec.count - 1;
    if (glo) {
      if (last_record && orbit_lines < 3) {
        drop_last_record(rec, std::to_string(orbit_lines) + " of 3 orbit lines");
        return;
      }
      if (orbit_lines < 3)
        throw ParseError(name_, n0, "record", "GLONASS record needs 3 orbit lines, found " + std::to_string(orbit_lines));
      out_.ephemerides.add(glonass_ephemeris(*sat, ep, v, rec, v3_));
    } else {
      if (last_record && orbit_lines < 7) {
        drop_last_record(rec, std::to_string(orbit_lines) + " of 7 orbit lines");
        return;
      }
      if (orbit_lines < 6) {
        throw ParseError(name_, n0, "record",
                         "broadcast orbit record needs at least 6 orbit lines, found " + std::to_string(orbit_lines));
      }
      out_.ephemerides.add(kepler_ephemeris(*sat, ep, v, rec));
    }
    ++out_.records[static_cast<int>(sat->system)];
  }

  const std::string& name_;
  LineReader& reader_;
  RinexNavData& out_;
  const bool terminated_;
  const bool v3_;
  const std::size_t first_col_;  ///< first value on the epoch line
  const std::size_t cont_col_;   ///< first value on a continuation line
};

}  // namespace canyon::io::detail
