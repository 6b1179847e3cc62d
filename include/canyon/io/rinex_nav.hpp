// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex_nav.hpp
/// RINEX navigation message reader: RINEX 2.x (GPS "N", GLONASS "G"; 2.01-2.11) and 3.0x (3.00-3.05,
/// mixed and single-system: GPS, GLONASS, Galileo I/NAV + F/NAV, BeiDou D1/D2, QZSS, NavIC).
/// Fills a gnss::EphemerisStore and the header's ionosphere coefficients (ION ALPHA/BETA,
/// IONOSPHERIC CORR GPSA/GPSB/GAL/BDSA/BDSB/QZSA/QZSB/IRNA/IRNB), time-system corrections and leap
/// seconds. Fortran 'D' exponents and blank (missing) fields are accepted (blank = 0, as the RINEX
/// specification says for unknown values); a malformed or non-finite number ("nan", "inf", an
/// exponent out of range) throws canyon::ParseError naming the file, the 1-based line, the field and
/// the satellite; so does a file that ends inside its header. A file that ends inside its last record
/// (fewer orbit lines than a complete record, or a last line without terminator cut inside a value)
/// keeps every record before it and reports the dropped one in `RinexNavData::truncation`.
/// SBAS records and unknown systems are skipped and counted.
/// RINEX 4 files (record type lines "> EPH") are rejected with a ParseError.
///
/// Parts: rinex/nav_file.hpp (what is returned), rinex/nav_header.hpp (header lines),
/// rinex/nav_body.hpp (records) with rinex/nav_body_glonass.hpp and rinex/nav_body_kepler.hpp (the
/// ephemeris of each kind of record).

#include <string>
#include <string_view>

#include <canyon/io/rinex/detail/nav_fields.hpp>
#include <canyon/io/rinex/nav_body.hpp>
#include <canyon/io/rinex/nav_file.hpp>
#include <canyon/io/rinex/nav_header.hpp>
#include <canyon/io/text_file.hpp>

namespace canyon::io {

/// Parses a RINEX navigation file held in memory; `name` is used in error messages.
inline RinexNavData parse_rinex_nav(std::string_view text, const std::string& name) {
  RinexNavData out;
  LineReader reader(text);
  detail::read_nav_header(reader, name, out.header);
  detail::RinexNavBodyReader(text, name, reader, out).read();
  out.ephemerides.build();
  return out;
}

/// Reads a RINEX navigation file from disk.
inline RinexNavData read_rinex_nav(const std::string& path) {
  const TextFile f = TextFile::read(path);
  return parse_rinex_nav(f.text(), f.name());
}

}  // namespace canyon::io
