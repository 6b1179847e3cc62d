// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex_obs_writer.hpp
/// Writer of RINEX 3.04 observation files (RINEX 3.04 §5.1, Tables A2-A3) from a
/// gnss::ObservationLog: code (C), Doppler (D) and signal strength (S) of every signal present,
/// no carrier phase. Epoch times GPST (TIME OF FIRST OBS "GPS"), written to 0.1 us (F11.7);
/// values F14.3 (code 1 mm). Doppler in Hz: the log's doppler_hz, or -pseudorange_rate / lambda.
/// GLONASS SLOT / FRQ # from the signals' channels. Readable by io/rinex_obs.hpp and RTKLIB.

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

/// Header fields the writer does not derive from the observations.
struct RinexObsWriterHeader {
  std::string program = "canyon", run_by = "canyon", date = "20240101 000000 UTC";
  std::string marker_name = "CANYON", observer = "canyon", agency = "canyon";
  std::string receiver_type = "ANDROID", antenna_type = "PHONE";
  Eigen::Vector3d approx_position_ecef_m = Eigen::Vector3d::Zero();
  double interval_s = 1.0;
  std::vector<std::string> comments;
};

namespace detail {
inline std::string rinex_label(std::string content, const char* label) {
  content.resize(60, ' ');
  return content + label + "\n";
}

/// Signal codes present per system (index = gnss::System), in order of first appearance.
using RinexSystemCodes = std::array<std::vector<gnss::SignalCode>, gnss::kNumSystems>;

inline RinexSystemCodes rinex_codes_present(const gnss::ObservationLog& log) {
  RinexSystemCodes codes;
  for (const auto& s : log.signals) {
    auto& c = codes[static_cast<int>(s.sat.system)];
    bool have = false;
    for (const auto& x : c) have = have || x == s.code;
    if (!have) c.push_back(s.code);
  }
  return codes;
}

/// GLONASS FDMA channel per slot, from the signals that carry one.
inline std::map<int, int> rinex_glonass_channels(const gnss::ObservationLog& log) {
  std::map<int, int> glo;
  for (const auto& s : log.signals)
    if (s.sat.system == gnss::System::GLONASS && s.glonass_channel != gnss::kNoGlonassChannel) glo[s.sat.prn] = s.glonass_channel;
  return glo;
}

/// SYS / # / OBS TYPES: C, D and S of every code of each system present, 13 types a line.
inline void write_rinex_obs_types(std::ostream& out, const RinexSystemCodes& codes) {
  char b[256];
  for (int si = 0; si < gnss::kNumSystems; ++si) {
    const auto& c = codes[si];
    if (c.empty()) continue;
    std::vector<std::string> types;
    for (const auto& sc : c)
      for (char k : {'C', 'D', 'S'}) types.push_back(std::string{k, sc.band, sc.attribute});
    std::snprintf(b, sizeof b, "%c  %3zu", gnss::system_char(static_cast<gnss::System>(si)), types.size());
    std::string line = b;
    for (std::size_t i = 0; i < types.size(); ++i) {
      if (i > 0 && i % 13 == 0) {
        out << rinex_label(line, "SYS / # / OBS TYPES");
        line = "      ";
      }
      line += " " + types[i];
    }
    out << rinex_label(line, "SYS / # / OBS TYPES");
  }
}

/// GLONASS SLOT / FRQ #, 8 slots a line (nothing without GLONASS channels).
inline void write_rinex_glonass_slots(std::ostream& out, const std::map<int, int>& glo) {
  if (glo.empty()) return;
  char b[256];
  std::snprintf(b, sizeof b, "%3zu ", glo.size());
  std::string line = b;
  std::size_t n = 0;
  for (const auto& [slot, k] : glo) {
    if (n > 0 && n % 8 == 0) {
      out << rinex_label(line, "GLONASS SLOT / FRQ #");
      line = "    ";
    }
    std::snprintf(b, sizeof b, "R%02d %2d ", slot, k);
    line += b;
    ++n;
  }
  out << rinex_label(line, "GLONASS SLOT / FRQ #");
}

/// The header lines up to END OF HEADER.
inline void write_rinex_obs_header(std::ostream& out, const gnss::ObservationLog& log, const RinexObsWriterHeader& h,
                                   const RinexSystemCodes& codes) {
  char b[256];
  out << rinex_label("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
  std::snprintf(b, sizeof b, "%-20.20s%-20.20s%-20.20s", h.program.c_str(), h.run_by.c_str(), h.date.c_str());
  out << rinex_label(b, "PGM / RUN BY / DATE");
  for (const auto& c : h.comments) out << rinex_label(c.substr(0, 60), "COMMENT");
  out << rinex_label(h.marker_name.substr(0, 60), "MARKER NAME");
  std::snprintf(b, sizeof b, "%-20.20s%-40.40s", h.observer.c_str(), h.agency.c_str());
  out << rinex_label(b, "OBSERVER / AGENCY");
  std::snprintf(b, sizeof b, "%-20.20s%-20.20s%-20.20s", "0", h.receiver_type.c_str(), "0");
  out << rinex_label(b, "REC # / TYPE / VERS");
  std::snprintf(b, sizeof b, "%-20.20s%-20.20s", "0", h.antenna_type.c_str());
  out << rinex_label(b, "ANT # / TYPE");
  std::snprintf(b, sizeof b, "%14.4f%14.4f%14.4f", h.approx_position_ecef_m.x(), h.approx_position_ecef_m.y(),
                h.approx_position_ecef_m.z());
  out << rinex_label(b, "APPROX POSITION XYZ");
  out << rinex_label("        0.0000        0.0000        0.0000", "ANTENNA: DELTA H/E/N");
  write_rinex_obs_types(out, codes);
  out << rinex_label("DBHZ", "SIGNAL STRENGTH UNIT");
  std::snprintf(b, sizeof b, "%10.3f", h.interval_s);
  out << rinex_label(b, "INTERVAL");
  if (!log.epochs.empty()) {
    const gnss::Calendar c = log.epochs.front().time.to_calendar(gnss::TimeScale::GPST);
    std::snprintf(b, sizeof b, "%6d%6d%6d%6d%6d%13.7f     GPS", c.year, c.month, c.day, c.hour, c.minute, c.second);
    out << rinex_label(b, "TIME OF FIRST OBS");
  }
  write_rinex_glonass_slots(out, rinex_glonass_channels(log));
  out << rinex_label("     0", "RCV CLOCK OFFS APPL");
  out << rinex_label("", "END OF HEADER");
}

/// One F14.3 value and two blank flags; blank when not finite or too large for the field.
inline void write_rinex_obs_value(std::ostream& out, double v) {
  if (!std::isfinite(v) || std::fabs(v) >= 1e10) {
    out << "                ";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%14.3f  ", v);
  out << b;
}

/// The line of satellite `sat` in epoch `ep`: code, Doppler (Hz; from the pseudorange rate when
/// the log has none) and C/N0 of each of its system's codes, blank where the epoch lacks it.
inline void write_rinex_obs_satellite(std::ostream& out, const gnss::ObservationLog& log, const gnss::ObsEpoch& ep,
                                      gnss::SatId sat, const RinexSystemCodes& codes) {
  out << sat.to_string();
  for (const auto& sc : codes[static_cast<int>(sat.system)]) {
    const gnss::SignalObservation* o = nullptr;
    for (std::size_t i = ep.first; i < ep.first + ep.count; ++i)
      if (log.signals[i].sat == sat && log.signals[i].code == sc) o = &log.signals[i];
    if (!o) {
      out << std::string(48, ' ');
      continue;
    }
    double dop = o->doppler_hz;
    if (!std::isfinite(dop) && std::isfinite(o->pseudorange_rate_mps) && std::isfinite(o->carrier_frequency_hz))
      dop = -o->pseudorange_rate_mps * o->carrier_frequency_hz / gnss::kSpeedOfLight_mps;
    write_rinex_obs_value(out, o->pseudorange_m);
    write_rinex_obs_value(out, dop);
    write_rinex_obs_value(out, o->cn0_dbhz);
  }
  out << "\n";
}

/// One epoch record: the epoch line (time rounded to the written 0.1 us first, so 59.99999996 s
/// prints as the next minute), then its satellites in order of appearance.
inline void write_rinex_obs_epoch(std::ostream& out, const gnss::ObservationLog& log, const gnss::ObsEpoch& ep,
                                  const RinexSystemCodes& codes) {
  std::vector<gnss::SatId> sats;
  for (std::size_t i = ep.first; i < ep.first + ep.count; ++i) {
    bool have = false;
    for (auto s : sats) have = have || s == log.signals[i].sat;
    if (!have) sats.push_back(log.signals[i].sat);
  }
  const gnss::GpsTime t = gnss::GpsTime::from_seconds(ep.time.whole_s(), std::round(ep.time.frac_s() * 1e7) / 1e7);
  const gnss::Calendar c = t.to_calendar(gnss::TimeScale::GPST);
  char b[256];
  std::snprintf(b, sizeof b, "> %4d %02d %02d %02d %02d%11.7f  0%3zu\n", c.year, c.month, c.day, c.hour, c.minute, c.second,
                sats.size());
  out << b;
  for (gnss::SatId sat : sats) write_rinex_obs_satellite(out, log, ep, sat, codes);
}

}  // namespace detail

/// Writes `log` to `path` as RINEX 3.04 (mixed). Throws canyon::Error if the file cannot be written.
inline void write_rinex_obs(const std::string& path, const gnss::ObservationLog& log, const RinexObsWriterHeader& h = {}) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path + ": cannot open file for writing");
  const detail::RinexSystemCodes codes = detail::rinex_codes_present(log);
  detail::write_rinex_obs_header(out, log, h, codes);
  for (const gnss::ObsEpoch& ep : log.epochs) detail::write_rinex_obs_epoch(out, log, ep, codes);
  if (!out) throw Error(path + ": write failed");
}

}  // namespace canyon::io
