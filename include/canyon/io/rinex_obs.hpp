// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex_obs.hpp
/// Reader of RINEX observation files, versions 2.10/2.11 and 3.00-3.05 (RINEX 3.05 spec, IGS/RTCM
/// 2020; RINEX 2.11, Gurtner & Estey 2007), into canyon's `gnss::ObservationLog`.
///
/// Supported: all systems (G R E C J S I; RINEX 2 blank system = GPS), any observation codes from
/// `SYS / # / OBS TYPES` and `# / TYPES OF OBSERV` (with continuation lines), `SYS / SCALE FACTOR`,
/// epoch flags 0-6 (event records kept verbatim in `log.events`; flag-4 header records inside the
/// file are applied to the header, e.g. a new list of observation types), LLI and signal-strength
/// digits, blank values (NaN), RINEX 2 epochs with more than 12 satellites (continuation lines) and
/// more than 5 observations per satellite, receiver clock offsets, header fields (marker, receiver,
/// antenna, APPROX POSITION XYZ, ANTENNA: DELTA H/E/N, INTERVAL, TIME OF FIRST/LAST OBS with their
/// time system, GLONASS SLOT / FRQ #, LEAP SECONDS, SIGNAL STRENGTH UNIT, comments).
///
/// Epoch times are converted to GPST from the file's time system (TIME OF FIRST OBS; GLO = UTC,
/// GAL = GST, BDT = BeiDou time). Satellites of unknown systems or with invalid numbers and the
/// values of observation kinds canyon does not model (X channel numbers, I ionosphere) are skipped
/// and counted in `RinexObsCounts`, never fatal; so are values written "nan"/"inf" (not stored,
/// counted per kind with their first line). Malformed input (bad number, an epoch with fewer records
/// than announced before the end of the file, missing END OF HEADER, unsupported version) throws
/// ParseError naming file, line and field. A file that ends inside its last epoch or event (fewer
/// records than announced, or a last line without terminator cut inside a value) keeps every epoch
/// before it: the incomplete one is dropped and reported in `RinexObsCounts::truncation`.
///
/// RINEX 2 observation types are mapped to RINEX 3 signal codes as RTKLIB does (C1 -> 1C,
/// P1 -> GPS 1W / GLONASS 1P, L1/D1/S1 -> 1C, P2 and L2 -> GPS 2W / GLONASS 2P, C2 -> GPS 2X
/// (2.11) or 2W (2.12), band 5/6/7/8 -> X); such signals carry `kObsFromRinex2`.
///
/// Parts: rinex/obs_file.hpp (what is returned), rinex/obs_header.hpp (header lines),
/// rinex/obs_body.hpp with rinex/obs_body_v2.hpp and rinex/obs_body_v3.hpp (epochs and records).

#include <canyon/io/rinex/detail/obs_fields.hpp>
#include <canyon/io/rinex/obs_body.hpp>
#include <canyon/io/rinex/obs_file.hpp>
#include <canyon/io/rinex/obs_header.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>

namespace canyon::io {

/// Parses RINEX observation text already in memory; `name` is used in error messages.
inline RinexObsFile parse_rinex_obs(std::string_view text, const std::string& name,
                                    const RinexObsOptions& options = {}) {
  RinexObsFile out;
  LineReader lines(text);
  TextLine ln;
  const canyon::detail::RinexObsFields p(name);
  canyon::detail::RinexObsHeaderReader header(p, out.header, out.counts);
  bool end_header = false;
  while (lines.next(ln)) {
    if (!header.seen_version() && trim(column_slice(ln.text, 60, 20)) != "RINEX VERSION / TYPE")
      p.fail(ln.number, "RINEX VERSION / TYPE", "first header line must be RINEX VERSION / TYPE");
    if (header.line(ln.text, ln.number)) {
      end_header = true;
      out.header.end_of_header_line = ln.number;
      break;
    }
  }
  if (!end_header)  // an empty file has no line: the header was expected at line 1
    p.fail(std::max<std::size_t>(lines.line_number(), 1), "END OF HEADER", "missing END OF HEADER");
  if (header.type_list_pending())
    p.fail(out.header.end_of_header_line, "OBS TYPES", "observation type list not completed");
  header.apply_scale_factors();
  canyon::detail::RinexObsBodyReader(p, lines, header, out, options).read();
  return out;
}

/// Reads the RINEX observation file `path` (plain text; decompress .gz/.Z/.crx first).
inline RinexObsFile read_rinex_obs(const std::string& path, const RinexObsOptions& options = {}) {
  const std::string text = read_text_file(path);
  return parse_rinex_obs(text, path, options);
}

}  // namespace canyon::io
