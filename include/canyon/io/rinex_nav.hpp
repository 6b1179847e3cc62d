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

#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/glonass_ephemeris.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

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

namespace detail {

/// A fixed-column RINEX number: 'D'/'d' exponents accepted, blank -> 0 (unknown per RINEX). A value
/// that is not finite ("nan", "inf", an exponent out of range) is a ParseError too, naming `sat` when
/// the value belongs to a satellite's record.
inline double rinex_number(std::string_view line, std::size_t pos, std::size_t len, const std::string& file,
                           std::size_t line_no, const char* field, const gnss::SatId* sat = nullptr) {
  std::string_view s = trim(column_slice(line, pos, len));
  if (s.empty()) return 0.0;
  char buf[48];
  if (s.size() >= sizeof buf) throw ParseError(file, line_no, field, "field too long");
  for (std::size_t i = 0; i < s.size(); ++i) buf[i] = (s[i] == 'D' || s[i] == 'd') ? 'E' : s[i];
  double v = 0.0;
  if (!parse_double(std::string_view(buf, s.size()), v)) {
    // "-.123D-05" style (no leading digit) is valid Fortran; from_chars handles ".5" but not "+.5".
    throw ParseError(file, line_no, field, "not a number: '" + std::string(s) + "'");
  }
  if (!std::isfinite(v))
    throw ParseError(file, line_no, field,
                     (sat ? "value of " + sat->to_string() + " " : std::string("value ")) + "is not finite: '" + std::string(s) + "'");
  return v;
}

inline int rinex_int(std::string_view line, std::size_t pos, std::size_t len, const std::string& file,
                     std::size_t line_no, const char* field) {
  std::string_view s = trim(column_slice(line, pos, len));
  if (s.empty()) return 0;
  int v = 0;
  if (!parse_int(s, v)) throw ParseError(file, line_no, field, "not an integer: '" + std::string(s) + "'");
  return v;
}

inline std::string_view header_label(std::string_view line) { return trim(column_slice(line, 60, 20)); }

/// Names of the fields of a broadcast orbit record in order (for error messages).
inline const char* kepler_field_name(std::size_t i) {
  static const char* const names[] = {
      "af0", "af1", "af2", "IODE", "Crs", "Delta n", "M0", "Cuc", "e", "Cus", "sqrt(A)", "Toe", "Cic",
      "OMEGA0", "Cis", "i0", "Crc", "omega", "OMEGA DOT", "IDOT", "codes/data sources", "week",
      "L2P flag", "accuracy", "health", "TGD/BGD", "IODC/BGD/TGD2", "transmission time", "fit interval/AODC",
      "spare", "spare"};
  return i < sizeof names / sizeof names[0] ? names[i] : "value";
}
inline const char* glonass_field_name(std::size_t i) {
  static const char* const names[] = {"-TauN", "GammaN", "tk", "X", "Xdot", "Xacc", "health", "Y", "Ydot", "Yacc",
                                      "frequency number", "Z", "Zdot", "Zacc", "age", "status flags", "delta tau",
                                      "URAI", "health flags"};
  return i < sizeof names / sizeof names[0] ? names[i] : "value";
}

struct RecordLines {
  std::array<TextLine, 10> lines;
  std::size_t count = 0;
};

/// The full GpsTime nearest to `ref` whose week-relative seconds are `sow` in a scale whose week
/// starts `offset_s` after the GPS week (0 for GPST/GST, 14 s for BDT).
inline gnss::GpsTime nearest_week_time(const gnss::GpsTime& ref, double sow, std::int64_t offset_s) {
  const std::int64_t rel = ref.whole_s() - offset_s;
  const std::int64_t week_start = gnss::detail::floor_div(rel, gnss::kSecondsPerWeek) * gnss::kSecondsPerWeek + offset_s;
  gnss::GpsTime t = gnss::GpsTime::from_seconds(week_start) + sow;
  const double d = t - ref;
  if (d > 302400.0) t -= 604800.0;
  if (d < -302400.0) t += 604800.0;
  return t;
}

}  // namespace detail

/// Parses a RINEX navigation file held in memory; `name` is used in error messages.
inline RinexNavData parse_rinex_nav(std::string_view text, const std::string& name) {
  using namespace gnss;
  RinexNavData out;
  RinexNavHeader& h = out.header;
  LineReader reader(text);
  TextLine line;
  bool have_version = false, end_of_header = false;
  // ---- header ----
  while (reader.next(line)) {
    const std::string_view l = line.text;
    const std::string_view label = detail::header_label(l);
    if (label == "RINEX VERSION / TYPE") {
      h.version = detail::rinex_number(l, 0, 9, name, line.number, "RINEX VERSION");
      h.file_type = l.size() > 20 ? l[20] : ' ';
      h.system = l.size() > 40 && l[40] != ' ' ? l[40] : 'G';
      if (h.version >= 4.0) throw ParseError(name, line.number, "RINEX VERSION", "RINEX 4 navigation files are not supported");
      if (h.version < 3.0) {
        if (h.file_type == 'N') h.system = 'G';
        else if (h.file_type == 'G') h.system = 'R';
        else if (h.file_type == 'H') h.system = 'S';
        else if (h.file_type == 'E') h.system = 'E';
        else throw ParseError(name, line.number, "FILE TYPE", std::string("not a navigation file: '") + h.file_type + "'");
      } else if (h.file_type != 'N') {
        throw ParseError(name, line.number, "FILE TYPE", std::string("not a navigation file: '") + h.file_type + "'");
      }
      have_version = true;
    } else if (label == "ION ALPHA" || label == "ION BETA") {
      auto& arr = label == "ION ALPHA" ? h.gps_iono.alpha : h.gps_iono.beta;
      for (int i = 0; i < 4; ++i) arr[i] = detail::rinex_number(l, 2 + 12 * i, 12, name, line.number, "ION ALPHA/BETA");
    } else if (label == "IONOSPHERIC CORR") {
      const std::string_view type = column_slice(l, 0, 4);
      double v[4];
      for (int i = 0; i < 4; ++i) v[i] = detail::rinex_number(l, 5 + 12 * i, 12, name, line.number, "IONOSPHERIC CORR");
      auto put = [&](std::array<double, 4>& a) { for (int i = 0; i < 4; ++i) a[i] = v[i]; };
      if (type == "GPSA") put(h.gps_iono.alpha);
      else if (type == "GPSB") put(h.gps_iono.beta);
      else if (type == "BDSA") put(h.bds_iono.alpha);
      else if (type == "BDSB") put(h.bds_iono.beta);
      else if (type == "QZSA") put(h.qzss_iono.alpha);
      else if (type == "QZSB") put(h.qzss_iono.beta);
      else if (type == "IRNA") put(h.irnss_iono.alpha);
      else if (type == "IRNB") put(h.irnss_iono.beta);
      else if (type == "GAL ") h.gal_iono.ai = {v[0], v[1], v[2]};
    } else if (label == "TIME SYSTEM CORR") {
      TimeSystemCorrection c;
      c.type = std::string(column_slice(l, 0, 4));
      c.a0_s = detail::rinex_number(l, 5, 17, name, line.number, "TIME SYSTEM CORR a0");
      c.a1_sps = detail::rinex_number(l, 22, 16, name, line.number, "TIME SYSTEM CORR a1");
      c.ref_time_s = detail::rinex_int(l, 38, 7, name, line.number, "TIME SYSTEM CORR T");
      c.ref_week = detail::rinex_int(l, 45, 5, name, line.number, "TIME SYSTEM CORR W");
      h.time_corrections.push_back(c);
    } else if (label == "DELTA-UTC: A0,A1,T,W") {
      TimeSystemCorrection c;
      c.type = "GPUT";
      c.a0_s = detail::rinex_number(l, 3, 19, name, line.number, "DELTA-UTC A0");
      c.a1_sps = detail::rinex_number(l, 22, 19, name, line.number, "DELTA-UTC A1");
      c.ref_time_s = detail::rinex_int(l, 41, 9, name, line.number, "DELTA-UTC T");
      c.ref_week = detail::rinex_int(l, 50, 9, name, line.number, "DELTA-UTC W");
      h.time_corrections.push_back(c);
    } else if (label == "CORR TO SYSTEM TIME") {
      TimeSystemCorrection c;
      c.type = "GLUT";
      c.a0_s = detail::rinex_number(l, 21, 19, name, line.number, "CORR TO SYSTEM TIME");
      h.time_corrections.push_back(c);
    } else if (label == "LEAP SECONDS") {
      h.leap_seconds = detail::rinex_int(l, 0, 6, name, line.number, "LEAP SECONDS");
    } else if (label == "END OF HEADER") {
      end_of_header = true;
      break;
    }
  }
  if (!have_version) throw ParseError(name, 1, "RINEX VERSION / TYPE", "missing header line");
  if (!end_of_header)
    throw ParseError(name, std::max<std::size_t>(reader.line_number(), 1), "END OF HEADER",
                     "file ends inside the header (no END OF HEADER)");
  const bool v3 = h.version >= 3.0;
  const std::size_t first_col = v3 ? 23 : 22;  // first value on the epoch line
  const std::size_t cont_col = v3 ? 4 : 3;     // first value on a continuation line

  auto is_record_start = [&](std::string_view l) {
    if (l.empty()) return false;
    if (v3) return l[0] != ' ';
    return (l[0] != ' ' || (l.size() > 1 && l[1] != ' '));
  };

  // ---- records ----
  const bool terminated = ends_with_line_terminator(text);
  TextLine first;
  bool pending = reader.next(first);
  while (pending) {
    if (is_blank(first.text)) {
      pending = reader.next(first);
      continue;
    }
    if (!is_record_start(first.text)) {
      throw ParseError(name, first.number, "record", "continuation line without a record start");
    }
    detail::RecordLines rec;
    rec.lines[rec.count++] = first;
    pending = false;
    while (reader.next(line)) {
      if (is_blank(line.text)) continue;
      if (is_record_start(line.text)) {
        first = line;
        pending = true;
        break;
      }
      if (rec.count < rec.lines.size()) rec.lines[rec.count++] = line;
    }
    const std::string_view l0 = rec.lines[0].text;
    const std::size_t n0 = rec.lines[0].number;
    // The file's last record may be cut: fewer orbit lines than a complete record has, or a last
    // line without terminator that ends inside a value (values are 19 columns wide). Such a record
    // is dropped and reported; an incomplete record before the end of the file stays an error.
    const bool last_record = !pending;
    const TextLine& last_line = rec.lines[rec.count - 1];
    const bool last_line_cut_possible = last_record && !terminated && last_line.number == reader.line_number();
    auto drop_last_record = [&](const std::string& what) {
      out.truncation = make_truncation(name, n0,
                                       "file ends inside the record at line " + std::to_string(n0) + " (" +
                                           std::string(trim(column_slice(l0, 0, v3 ? 23 : 22))) + "): " + what +
                                           "; that record dropped");
    };
    if (last_line_cut_possible) {
      std::size_t n = last_line.text.size();
      while (n > 0 && last_line.text[n - 1] == ' ') --n;
      const std::size_t col0 = rec.count == 1 ? first_col : cont_col;
      if (n <= col0 || (n - col0) % 19 != 0) {
        drop_last_record("its last line " + std::to_string(last_line.number) + " is cut short");
        break;
      }
    }
    try {
      // System and satellite number.
      System sys;
      int prn = 0;
      if (v3) {
        const auto s = system_from_char(l0[0]);
        if (!s) {
          ++out.skipped_unknown_system;
          continue;
        }
        sys = *s;
        prn = detail::rinex_int(l0, 1, 2, name, n0, "satellite number");
      } else {
        sys = h.system == 'R' ? System::GLONASS : (h.system == 'S' ? System::SBAS : (h.system == 'E' ? System::Galileo : System::GPS));
        prn = detail::rinex_int(l0, 0, 2, name, n0, "PRN");
      }
      if (sys == System::SBAS) {
        ++out.skipped[static_cast<int>(sys)];
        continue;
      }
      const auto sat = sat_from_svid(sys, prn);
      if (!sat) {
        ++out.skipped_invalid_satellite;
        continue;
      }
      // Epoch (toc / toe of GLONASS).
      int year, mon, day, hour, min;
      double sec;
      if (v3) {
        year = detail::rinex_int(l0, 4, 4, name, n0, "epoch year");
        mon = detail::rinex_int(l0, 9, 2, name, n0, "epoch month");
        day = detail::rinex_int(l0, 12, 2, name, n0, "epoch day");
        hour = detail::rinex_int(l0, 15, 2, name, n0, "epoch hour");
        min = detail::rinex_int(l0, 18, 2, name, n0, "epoch minute");
        sec = detail::rinex_number(l0, 21, 2, name, n0, "epoch second");
      } else {
        year = detail::rinex_int(l0, 3, 2, name, n0, "epoch year");
        year += year < 80 ? 2000 : 1900;
        mon = detail::rinex_int(l0, 6, 2, name, n0, "epoch month");
        day = detail::rinex_int(l0, 9, 2, name, n0, "epoch day");
        hour = detail::rinex_int(l0, 12, 2, name, n0, "epoch hour");
        min = detail::rinex_int(l0, 15, 2, name, n0, "epoch minute");
        sec = detail::rinex_number(l0, 17, 5, name, n0, "epoch second");
      }
      if (mon < 1 || mon > 12 || day < 1 || day > 31 || hour < 0 || hour > 24 || min < 0 || min > 59 ||
          !(sec >= 0.0 && sec < 61.0)) {
        throw ParseError(name, n0, "epoch", "invalid date");
      }
      // All values, in order, with their line numbers.
      const bool glo = sys == System::GLONASS;
      double v[40] = {};
      std::size_t vline[40] = {};
      std::size_t nv = 0;
      auto field_name = [&](std::size_t i) { return glo ? detail::glonass_field_name(i) : detail::kepler_field_name(i); };
      for (int k = 0; k < 3; ++k, ++nv) {
        v[nv] = detail::rinex_number(l0, first_col + 19 * k, 19, name, n0, field_name(nv), &*sat);
        vline[nv] = n0;
      }
      for (std::size_t li = 1; li < rec.count; ++li) {
        for (int k = 0; k < 4 && nv < 40; ++k, ++nv) {
          v[nv] = detail::rinex_number(rec.lines[li].text, cont_col + 19 * k, 19, name, rec.lines[li].number, field_name(nv),
                                       &*sat);
          vline[nv] = rec.lines[li].number;
        }
      }
      // Values used as integers (IODE, week, health, ...) or as times must be in range: a cast of an
      // out-of-range double is undefined behaviour, a non-finite time cannot be placed.
      auto int_value = [&](std::size_t i) {
        if (!(std::fabs(v[i]) < 2147483647.0))
          throw ParseError(name, vline[i] > 0 ? vline[i] : n0, field_name(i), "integer value out of range: " + std::to_string(v[i]));
        return static_cast<int>(v[i]);
      };
      auto time_value = [&](std::size_t i) {
        if (!(std::fabs(v[i]) < 1.0e7))
          throw ParseError(name, vline[i] > 0 ? vline[i] : n0, field_name(i), "time of week/day out of range: " + std::to_string(v[i]));
        return v[i];
      };
      const std::size_t orbit_lines = rec.count - 1;
      if (glo) {
        if (last_record && orbit_lines < 3) {
          drop_last_record(std::to_string(orbit_lines) + " of 3 orbit lines");
          break;
        }
        if (orbit_lines < 3) throw ParseError(name, n0, "record", "GLONASS record needs 3 orbit lines, found " + std::to_string(orbit_lines));
        GlonassEphemeris e;
        e.sat = *sat;
        e.toe = GpsTime::from_calendar(year, mon, day, hour, min, sec, TimeScale::UTC);
        e.tau_n_s = -v[0];
        e.gamma_n = v[1];
        // Message frame time: seconds of the UTC day (v2) or UTC week (v3); anchor on toe's UTC day.
        {
          const double tk_day = std::fmod(time_value(2), 86400.0);
          const GpsTime day0 = GpsTime::from_calendar(year, mon, day, 0, 0, 0.0, TimeScale::UTC);
          GpsTime tof = day0 + tk_day;
          if (tof - e.toe > 43200.0) tof -= 86400.0;
          if (tof - e.toe < -43200.0) tof += 86400.0;
          e.tof = tof;
        }
        e.position_m = Eigen::Vector3d(v[3], v[7], v[11]) * 1e3;
        e.velocity_mps = Eigen::Vector3d(v[4], v[8], v[12]) * 1e3;
        e.acceleration_mps2 = Eigen::Vector3d(v[5], v[9], v[13]) * 1e3;
        e.health = int_value(6);
        (void)int_value(10);  // range check before the rounding cast
        e.frequency_channel = static_cast<int>(std::lround(v[10]));
        e.age_days = int_value(14);
        if (orbit_lines >= 4 && v3) e.dtau_s = v[16];
        if (e.frequency_channel < -7 || e.frequency_channel > 13) {
          throw ParseError(name, rec.lines[2].number, "frequency number", "out of range: " + std::to_string(e.frequency_channel));
        }
        out.ephemerides.add(e);
        ++out.records[static_cast<int>(sys)];
        continue;
      }
      if (last_record && orbit_lines < 7) {
        drop_last_record(std::to_string(orbit_lines) + " of 7 orbit lines");
        break;
      }
      if (orbit_lines < 6) {
        throw ParseError(name, n0, "record", "broadcast orbit record needs at least 6 orbit lines, found " + std::to_string(orbit_lines));
      }
      KeplerEphemeris e;
      e.sat = *sat;
      const bool bds = sys == System::BeiDou;
      // BDT weeks start 14 s after GPS weeks (the 1356-week offset does not matter modulo a week).
      const std::int64_t week_start_offset_s = bds ? kGpsMinusBdtS : 0;
      e.toc = GpsTime::from_calendar(year, mon, day, hour, min, sec, bds ? TimeScale::BDT : TimeScale::GPST);
      e.af0_s = v[0];
      e.af1_sps = v[1];
      e.af2_sps2 = v[2];
      e.iode = int_value(3);
      e.crs_m = v[4];
      e.delta_n_radps = v[5];
      e.m0_rad = v[6];
      e.cuc_rad = v[7];
      e.e = v[8];
      e.cus_rad = v[9];
      e.sqrt_a = v[10];
      e.toe_sow = time_value(11);
      e.cic_rad = v[12];
      e.omega0_rad = v[13];
      e.cis_rad = v[14];
      e.i0_rad = v[15];
      e.crc_m = v[16];
      e.omega_rad = v[17];
      e.omega_dot_radps = v[18];
      e.idot_radps = v[19];
      e.week = int_value(21);
      e.ura_m = v[23];
      e.health = int_value(24);
      e.tgd_s[0] = v[25];
      if (sys == System::Galileo) {
        e.data_source = static_cast<std::uint32_t>(int_value(20));
        e.tgd_s[1] = v[26];
      } else if (bds) {
        e.tgd_s[1] = v[26];
        e.iodc = int_value(28);  // AODC
      } else {
        e.iodc = int_value(26);
        if (sys == System::GPS || sys == System::QZSS) e.fit_interval_h = v[28];
      }
      if (e.sqrt_a < 1000.0 || e.e < 0.0 || e.e >= 1.0) {
        throw ParseError(name, rec.lines[2].number, "sqrt(A)/e",
                         "implausible orbit of " + sat->to_string() + " (sqrt(A) = " + std::to_string(e.sqrt_a) + ")");
      }
      // toe from its seconds of week, in the week nearest toc (robust to week-number conventions).
      e.toe = detail::nearest_week_time(e.toc, e.toe_sow, week_start_offset_s);
      if (orbit_lines >= 7 && std::fabs(v[27]) < 1e8) {
        e.ttr = detail::nearest_week_time(e.toc, v[27], week_start_offset_s);
      }
      out.ephemerides.add(e);
      ++out.records[static_cast<int>(sys)];
    } catch (const ParseError& e) {
      if (!(last_line_cut_possible && e.line() == last_line.number)) throw;
      drop_last_record("its last line " + std::to_string(last_line.number) + " is cut short (" +
                         without_location(e.what(), name, e.line()) + ")");
      break;
    }
  }
  out.ephemerides.build();
  return out;
}

/// Reads a RINEX navigation file from disk.
inline RinexNavData read_rinex_nav(const std::string& path) {
  const TextFile f = TextFile::read(path);
  return parse_rinex_nav(f.text(), f.name());
}

}  // namespace canyon::io
