// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/nav_file.hpp
/// What the RINEX navigation reader (io/rinex_nav.hpp) returns: the header (ionosphere
/// coefficients, time-system corrections, leap seconds), the ephemerides and the counts of what was
/// stored, skipped or dropped, and a one-line summary of them.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/io/read_report.hpp>

namespace canyon::io {

/// One "TIME SYSTEM CORR" (RINEX 3) / "DELTA-UTC" or "CORR TO SYSTEM TIME" (RINEX 2) line.
struct TimeSystemCorrection {
  std::string type;  ///< "GPUT", "GAGP", "GLUT", "BDUT", ... ; RINEX 2: "GPUT" or "GLUT"
  double a0_s = 0.0, a1_sps = 0.0;
  int ref_time_s = 0, ref_week = 0;
};

struct RinexNavHeader {
  double version = 0.0;
  char file_type = 'N';  ///< 'N' (v3 and v2 GPS), 'G' (v2 GLONASS)
  char system = 'G';     ///< 'G','R','E','C','J','I','S' or 'M' (mixed)
  gnss::KlobucharCoefficients gps_iono, bds_iono, qzss_iono, irnss_iono;
  gnss::NequickCoefficients gal_iono;
  std::optional<int> leap_seconds;
  std::vector<TimeSystemCorrection> time_corrections;
};

/// What was read from one or more navigation files.
struct RinexNavData {
  RinexNavHeader header;
  gnss::EphemerisStore ephemerides;
  std::array<std::size_t, gnss::kNumSystems> records{};  ///< records stored, per system
  std::array<std::size_t, gnss::kNumSystems> skipped{};  ///< records of a known but unsupported system (SBAS)
  std::size_t skipped_unknown_system = 0;                ///< records whose system letter is unknown
  std::size_t skipped_invalid_satellite = 0;             ///< satellite number out of range
  /// Set when the file ends inside its last record (fewer orbit lines than the record has, or a last
  /// line cut inside a value): that record is dropped, every record before it kept.
  std::optional<Truncation> truncation;

  std::size_t record_count(gnss::System s) const noexcept { return records[static_cast<int>(s)]; }
  std::size_t total_records() const noexcept {
    std::size_t n = 0;
    for (auto r : records) n += r;
    return n;
  }
  /// Adds another file's records (and header coefficients it has that this one lacks).
  void merge(const RinexNavData& o) {
    for (const auto& e : o.ephemerides.kepler()) ephemerides.add(e);
    for (const auto& e : o.ephemerides.glonass()) ephemerides.add(e);
    ephemerides.build();
    for (int i = 0; i < gnss::kNumSystems; ++i) {
      records[i] += o.records[i];
      skipped[i] += o.skipped[i];
    }
    skipped_unknown_system += o.skipped_unknown_system;
    skipped_invalid_satellite += o.skipped_invalid_satellite;
    if (!truncation) truncation = o.truncation;
    if (!header.gps_iono.valid()) header.gps_iono = o.header.gps_iono;
    if (!header.bds_iono.valid()) header.bds_iono = o.header.bds_iono;
    if (!header.qzss_iono.valid()) header.qzss_iono = o.header.qzss_iono;
    if (!header.irnss_iono.valid()) header.irnss_iono = o.header.irnss_iono;
    if (!header.gal_iono.valid()) header.gal_iono = o.header.gal_iono;
    if (!header.leap_seconds) header.leap_seconds = o.header.leap_seconds;
  }
};

/// One line: "records G 120, R 45; skipped SBAS 3" plus "; last record dropped (file cut at line N)".
inline std::string summary(const RinexNavData& d) {
  std::string s = "records";
  bool first = true;
  for (int i = 0; i < gnss::kNumSystems; ++i) {
    if (!d.records[static_cast<std::size_t>(i)]) continue;
    s += std::string(first ? " " : ", ") + gnss::system_char(static_cast<gnss::System>(i)) + " " +
         std::to_string(d.records[static_cast<std::size_t>(i)]);
    first = false;
  }
  if (first) s += " 0";
  for (int i = 0; i < gnss::kNumSystems; ++i)
    if (d.skipped[static_cast<std::size_t>(i)])
      s += std::string("; skipped ") + gnss::system_char(static_cast<gnss::System>(i)) + " " +
           std::to_string(d.skipped[static_cast<std::size_t>(i)]);
  if (d.skipped_unknown_system) s += "; skipped unknown system " + std::to_string(d.skipped_unknown_system);
  if (d.skipped_invalid_satellite) s += "; skipped invalid satellite " + std::to_string(d.skipped_invalid_satellite);
  if (d.truncation) s += "; last record dropped (file cut at line " + std::to_string(d.truncation->line) + ")";
  return s;
}

}  // namespace canyon::io
