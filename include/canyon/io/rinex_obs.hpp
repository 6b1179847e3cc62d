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

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::io {

/// One observation type of the header: its code ("C1C"; RINEX 2 types are stored as read, "P2")
/// and where it goes.
struct RinexObsType {
  std::string code;            ///< as written in the header ("C1C", or RINEX 2 "L1")
  char kind = '?';             ///< 'C' (also RINEX 2 'P'), 'L', 'D', 'S', 'X', 'I'
  gnss::SignalCode signal{};   ///< RINEX 3 signal this value belongs to
  double scale = 1.0;          ///< SYS / SCALE FACTOR (values are divided by it)
};

/// Header of a RINEX observation file (fields absent from the file keep their defaults).
struct RinexObsHeader {
  double version = 0.0;
  char file_type = 'O';
  char satellite_system = 'G';  ///< col 41 of RINEX VERSION / TYPE ('M' mixed; blank = 'G')
  std::string program, run_by, date;
  std::string marker_name, marker_number, marker_type, observer, agency;
  std::string receiver_number, receiver_type, receiver_version, antenna_number, antenna_type;
  std::optional<Eigen::Vector3d> approx_position_ecef_m;  ///< absent or all-zero -> nullopt
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();
  double interval_s = std::numeric_limits<double>::quiet_NaN();
  std::string time_system = "GPS";  ///< of the epoch times: GPS, GLO (UTC), GAL, BDT, QZS, IRN
  std::optional<gnss::GpsTime> time_of_first_obs, time_of_last_obs;
  std::optional<int> leap_seconds;
  std::string signal_strength_unit;
  /// RCV CLOCK OFFS APPL: 1 if epoch times, code and phase were corrected by the receiver clock
  /// offset written in the epoch lines, 0 if not, nullopt if the header does not say.
  std::optional<int> receiver_clock_offset_applied;
  /// Observation types per system (index = gnss::System). RINEX 2: the same list for every system.
  std::array<std::vector<RinexObsType>, gnss::kNumSystems> obs_types;
  /// RINEX 2 `# / TYPES OF OBSERV` as written (empty for RINEX 3).
  std::vector<std::string> rinex2_obs_types;
  /// GLONASS FDMA channel per slot 1..32 (index = slot), gnss::kNoGlonassChannel where unknown.
  std::array<int, 33> glonass_channel;
  std::vector<std::string> comments;
  std::size_t end_of_header_line = 0;

  RinexObsHeader() { glonass_channel.fill(gnss::kNoGlonassChannel); }
};

/// What the reader saw and skipped. Nothing is dropped without being counted here.
struct RinexObsCounts {
  std::size_t epochs = 0;         ///< epochs with flag 0 or 1 stored in log.epochs
  std::size_t measurements = 0;   ///< SignalObservation elements stored
  std::size_t satellite_records = 0;
  std::array<std::size_t, 7> epoch_flags{};   ///< epoch lines per flag 0..6
  std::size_t header_records_in_body = 0;     ///< flag-4 records applied to the header
  std::size_t skipped_unknown_system = 0;     ///< satellite records of an unknown system letter
  std::size_t skipped_invalid_satellite = 0;  ///< e.g. "R45", "G00"
  std::size_t skipped_system_without_types = 0;  ///< system with no observation types in the header
  std::size_t unsupported_values = 0;         ///< non-blank X/I (or unknown) observation values not stored
  std::size_t empty_satellite_records = 0;    ///< records with every value blank
  std::size_t unknown_header_labels = 0;      ///< header lines with labels this reader does not use
  /// Values written as "nan"/"inf" (or overflowing) per observable kind; not stored (as if blank).
  NonFiniteCount non_finite_pseudorange, non_finite_phase, non_finite_doppler, non_finite_cn0;
  /// Set when the file ends inside its last epoch (or event): that epoch is dropped, every epoch
  /// before it kept. A record malformed before the end of the file is still a ParseError.
  std::optional<Truncation> truncation;
};

/// One line: "epochs 2880, measurements 74112, satellite records 30121" and every non-zero count of
/// what was skipped, e.g. "; non-finite pseudoranges 3 (first at line 120)"; "; last epoch dropped
/// (file cut at line 3385)" when the file was cut.
inline std::string summary(const RinexObsCounts& n) {
  std::string s = "epochs " + std::to_string(n.epochs) + ", measurements " + std::to_string(n.measurements) +
                  ", satellite records " + std::to_string(n.satellite_records);
  auto add = [&](std::size_t v, const char* label) {
    if (v) s += std::string("; ") + label + " " + std::to_string(v);
  };
  add(n.skipped_unknown_system, "skipped records of unknown systems");
  add(n.skipped_invalid_satellite, "skipped records of invalid satellites");
  add(n.skipped_system_without_types, "skipped records of systems without observation types");
  add(n.unsupported_values, "unsupported values");
  add(n.empty_satellite_records, "empty satellite records");
  n.non_finite_pseudorange.append_to(s, "non-finite pseudoranges");
  n.non_finite_phase.append_to(s, "non-finite carrier phases");
  n.non_finite_doppler.append_to(s, "non-finite Dopplers");
  n.non_finite_cn0.append_to(s, "non-finite signal strengths");
  if (n.truncation) s += "; last epoch dropped (file cut at line " + std::to_string(n.truncation->line) + ")";
  return s;
}

/// A RINEX observation file read whole.
struct RinexObsFile {
  RinexObsHeader header;
  gnss::ObservationLog log;
  RinexObsCounts counts;
};

namespace detail {

inline int rinex_system_index(gnss::System s) { return static_cast<int>(s); }

/// RINEX 2 observation type ("C1", "P2", "L1", "S5") -> RINEX 3 signal for system `sys`
/// (RTKLIB convcode conventions). Unknown -> band '?'.
inline gnss::SignalCode rinex2_signal(double version, gnss::System sys, std::string_view t) {
  using gnss::System;
  if (t.size() != 2) return {};
  const char k = t[0], b = t[1];
  auto sc = [](char band, char attr) { return gnss::SignalCode{band, attr}; };
  const bool gps_glo = sys == System::GPS || sys == System::GLONASS;
  if (k == 'P' && b == '1' && gps_glo) return sys == System::GLONASS ? sc('1', 'P') : sc('1', 'W');
  if (k == 'P' && b == '2' && gps_glo) return sys == System::GLONASS ? sc('2', 'P') : sc('2', 'W');
  if (k == 'C' && b == '1') return sys == System::Galileo ? sc('1', 'X') : sc('1', 'C');
  if (k == 'C' && b == '2') {
    if (sys == System::GPS) return version >= 2.12 ? sc('2', 'W') : sc('2', 'X');
    if (sys == System::GLONASS) return sc('2', 'C');
    return sc('2', 'X');  // QZSS L2C, BeiDou B1 (2.12)
  }
  switch (b) {
    case '1':
      return sys == System::Galileo ? sc('1', 'X') : sc('1', 'C');
    case '2':
      if (sys == System::GPS) return sc('2', 'W');
      if (sys == System::GLONASS) return sc('2', 'P');
      return sc('2', 'X');
    case '5': case '6': case '7': case '8':
      return sc(b, 'X');
    default:
      return {};
  }
}

inline char rinex_obs_kind(char c) { return c == 'P' ? 'C' : c; }

inline int kind_slot(char kind) {
  switch (kind) {
    case 'C': return 0;
    case 'L': return 1;
    case 'D': return 2;
    case 'S': return 3;
    default: return -1;
  }
}

/// Per system: the distinct signals and, per observation type, which signal/slot it fills.
struct SystemLayout {
  std::vector<gnss::SignalCode> signals;
  std::vector<int> type_signal;  ///< per obs type: index into signals, -1 if not stored
  std::vector<int> type_slot;    ///< per obs type: 0 code, 1 phase, 2 Doppler, 3 strength, -1 other
  std::vector<double> type_scale;
};

inline SystemLayout make_layout(const std::vector<RinexObsType>& types) {
  SystemLayout L;
  for (const auto& t : types) {
    const int slot = kind_slot(t.kind);
    int sig = -1;
    if (slot >= 0 && t.signal.known()) {
      for (std::size_t j = 0; j < L.signals.size(); ++j)
        if (L.signals[j] == t.signal) sig = static_cast<int>(j);
      if (sig < 0) {
        L.signals.push_back(t.signal);
        sig = static_cast<int>(L.signals.size()) - 1;
      }
    }
    L.type_signal.push_back(sig);
    L.type_slot.push_back(sig >= 0 ? slot : -1);
    L.type_scale.push_back(t.scale);
  }
  return L;
}

/// Fast fixed-format field parse: F14.3-style number or blank. Returns false if not a number.
inline bool parse_fixed(std::string_view s, double& out, bool& blank) {
  std::size_t b = 0, e = s.size();
  while (b < e && s[b] == ' ') ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\r')) --e;
  if (b == e) {
    blank = true;
    return true;
  }
  blank = false;
  return parse_double(s.substr(b, e - b), out);
}

}  // namespace detail

/// Options of the RINEX observation reader.
struct RinexObsOptions {
  /// Keep satellite records whose values are all blank as measurements with every field NaN
  /// (default: skip and count them in `empty_satellite_records`).
  bool keep_empty_records = false;
};

/// Parses RINEX observation text already in memory; `name` is used in error messages.
inline RinexObsFile parse_rinex_obs(std::string_view text, const std::string& name,
                                    const RinexObsOptions& options = {}) {
  using gnss::GpsTime;
  using gnss::System;
  RinexObsFile out;
  RinexObsHeader& H = out.header;
  RinexObsCounts& N = out.counts;
  LineReader lines(text);
  TextLine ln;

  auto fail = [&](std::size_t line, const std::string& field, const std::string& msg) -> void {
    throw ParseError(name, line, field, msg);
  };
  auto num = [&](std::string_view s, std::size_t line, const char* field) {
    double v = 0;
    if (!parse_double(s, v)) fail(line, field, "not a number: '" + std::string(trim(s)) + "'");
    return v;
  };
  auto inum = [&](std::string_view s, std::size_t line, const char* field) {
    int v = 0;
    if (!parse_int(s, v)) fail(line, field, "not an integer: '" + std::string(trim(s)) + "'");
    return v;
  };

  // ---- header -------------------------------------------------------------------------------
  std::string pending_sys3;   // RINEX 3 SYS / # / OBS TYPES being continued
  int pending_sys3_left = 0;
  int pending_r2_left = 0;    // RINEX 2 # / TYPES OF OBSERV being continued
  int pending_glo_left = 0;
  bool seen_version = false;
  std::vector<std::pair<std::string, double>> scale_factors_pending;  // applied after header

  auto to_time = [&](int y, int mo, int d, int h, int mi, double sec, const std::string& ts, std::size_t lineno,
                     const char* field) {
    // Calendar fields in range (a garbled date must not reach the time arithmetic).
    if (y < 1980 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 24 || mi < 0 || mi > 59 ||
        !(sec >= 0.0 && sec < 61.0))
      fail(lineno, field, "date/time out of range");
    gnss::TimeScale scale = gnss::TimeScale::GPST;
    if (ts == "GLO") scale = gnss::TimeScale::UTC;  // RINEX: GLO epochs are UTC(SU)
    else if (ts == "GAL") scale = gnss::TimeScale::GST;
    else if (ts == "BDT") scale = gnss::TimeScale::BDT;
    return GpsTime::from_calendar(y, mo, d, h, mi, sec, scale);
  };

  auto set_rinex2_types = [&]() {
    for (int s = 0; s < gnss::kNumSystems; ++s) {
      auto& v = H.obs_types[s];
      v.clear();
      for (const auto& t : H.rinex2_obs_types) {
        RinexObsType o;
        o.code = t;
        o.kind = t.empty() ? '?' : detail::rinex_obs_kind(t[0]);
        o.signal = detail::rinex2_signal(H.version, static_cast<System>(s), t);
        v.push_back(o);
      }
    }
  };

  // Applies one header line (also used for flag-4 records in the body).
  auto header_line = [&](std::string_view l, std::size_t lineno) -> bool /*end of header*/ {
    const std::string_view label = trim(column_slice(l, 60, 20));
    const std::string_view body = column_slice(l, 0, 60);
    if (pending_sys3_left > 0 && label == "SYS / # / OBS TYPES" && !l.empty() && l[0] == ' ') {
      auto sys = gnss::system_from_char(pending_sys3[0]);
      for (std::size_t i = 0; i < 13 && pending_sys3_left > 0; ++i) {
        std::string_view c = trim(column_slice(body, 7 + 4 * i, 3));
        if (c.empty()) fail(lineno, "SYS / # / OBS TYPES", "fewer observation types than announced");
        RinexObsType o;
        o.code = std::string(c);
        o.kind = c[0];
        if (c.size() == 3) o.signal = gnss::SignalCode{c[1], c[2]};
        if (sys) H.obs_types[static_cast<int>(*sys)].push_back(o);
        --pending_sys3_left;
      }
      return false;
    }
    if (pending_r2_left > 0 && label == "# / TYPES OF OBSERV") {
      for (std::size_t i = 0; i < 9 && pending_r2_left > 0; ++i) {
        std::string_view c = trim(column_slice(body, 10 + 6 * i, 2));
        if (c.empty()) fail(lineno, "# / TYPES OF OBSERV", "fewer observation types than announced");
        H.rinex2_obs_types.emplace_back(c);
        --pending_r2_left;
      }
      if (pending_r2_left == 0) set_rinex2_types();
      return false;
    }
    if (label == "RINEX VERSION / TYPE") {
      // Once only: the body's layout (v2 or v3 records) follows the version of the first line.
      if (seen_version) fail(lineno, "RINEX VERSION / TYPE", "repeated RINEX VERSION / TYPE");
      H.version = num(column_slice(l, 0, 9), lineno, "RINEX VERSION");
      std::string_view ft = trim(column_slice(l, 20, 1));
      H.file_type = ft.empty() ? '?' : ft[0];
      std::string_view ss = column_slice(l, 40, 1);
      H.satellite_system = (ss.empty() || ss[0] == ' ') ? 'G' : ss[0];
      if (H.file_type != 'O') fail(lineno, "RINEX VERSION / TYPE", "not an observation file (type '" + std::string(ft) + "')");
      if (H.version < 2.0 || H.version >= 5.0) fail(lineno, "RINEX VERSION", "unsupported RINEX version");
      seen_version = true;
    } else if (label == "PGM / RUN BY / DATE") {
      H.program = std::string(trim(column_slice(l, 0, 20)));
      H.run_by = std::string(trim(column_slice(l, 20, 20)));
      H.date = std::string(trim(column_slice(l, 40, 20)));
    } else if (label == "COMMENT") {
      H.comments.emplace_back(trim(body));
    } else if (label == "MARKER NAME") {
      H.marker_name = std::string(trim(body));
    } else if (label == "MARKER NUMBER") {
      H.marker_number = std::string(trim(column_slice(l, 0, 20)));
    } else if (label == "MARKER TYPE") {
      H.marker_type = std::string(trim(column_slice(l, 0, 20)));
    } else if (label == "OBSERVER / AGENCY") {
      H.observer = std::string(trim(column_slice(l, 0, 20)));
      H.agency = std::string(trim(column_slice(l, 20, 40)));
    } else if (label == "REC # / TYPE / VERS") {
      H.receiver_number = std::string(trim(column_slice(l, 0, 20)));
      H.receiver_type = std::string(trim(column_slice(l, 20, 20)));
      H.receiver_version = std::string(trim(column_slice(l, 40, 20)));
    } else if (label == "ANT # / TYPE") {
      H.antenna_number = std::string(trim(column_slice(l, 0, 20)));
      H.antenna_type = std::string(trim(column_slice(l, 20, 20)));
    } else if (label == "APPROX POSITION XYZ") {
      const double x = num(column_slice(l, 0, 14), lineno, "APPROX POSITION X");
      const double y = num(column_slice(l, 14, 14), lineno, "APPROX POSITION Y");
      const double z = num(column_slice(l, 28, 14), lineno, "APPROX POSITION Z");
      const Eigen::Vector3d p(x, y, z);
      if (p.norm() > 0) H.approx_position_ecef_m = p; else H.approx_position_ecef_m.reset();
    } else if (label == "ANTENNA: DELTA H/E/N") {
      const double dh = num(column_slice(l, 0, 14), lineno, "ANTENNA DELTA H");
      const double de = num(column_slice(l, 14, 14), lineno, "ANTENNA DELTA E");
      const double dn = num(column_slice(l, 28, 14), lineno, "ANTENNA DELTA N");
      H.antenna_delta_hen_m = Eigen::Vector3d(dh, de, dn);
    } else if (label == "# / TYPES OF OBSERV") {
      H.rinex2_obs_types.clear();
      pending_r2_left = inum(column_slice(l, 0, 6), lineno, "# / TYPES OF OBSERV");
      for (std::size_t i = 0; i < 9 && pending_r2_left > 0; ++i) {
        std::string_view c = trim(column_slice(body, 10 + 6 * i, 2));
        if (c.empty()) fail(lineno, "# / TYPES OF OBSERV", "fewer observation types than announced");
        H.rinex2_obs_types.emplace_back(c);
        --pending_r2_left;
      }
      if (pending_r2_left == 0) set_rinex2_types();
    } else if (label == "SYS / # / OBS TYPES") {
      if (H.version < 3.0) fail(lineno, "SYS / # / OBS TYPES", "RINEX 3 record in a RINEX 2 file");
      std::string_view s = column_slice(l, 0, 1);
      if (s.empty() || s[0] == ' ') fail(lineno, "SYS / # / OBS TYPES", "missing system letter");
      pending_sys3 = std::string(s);
      pending_sys3_left = inum(column_slice(l, 3, 3), lineno, "SYS / # / OBS TYPES");
      auto sys = gnss::system_from_char(s[0]);
      if (sys) H.obs_types[static_cast<int>(*sys)].clear();
      for (std::size_t i = 0; i < 13 && pending_sys3_left > 0; ++i) {
        std::string_view c = trim(column_slice(body, 7 + 4 * i, 3));
        if (c.empty()) fail(lineno, "SYS / # / OBS TYPES", "fewer observation types than announced");
        RinexObsType o;
        o.code = std::string(c);
        o.kind = c[0];
        if (c.size() == 3) o.signal = gnss::SignalCode{c[1], c[2]};
        if (sys) H.obs_types[static_cast<int>(*sys)].push_back(o);
        --pending_sys3_left;
      }
      if (!sys) ++N.unknown_header_labels;  // types of an unknown system: counted, ignored
    } else if (label == "SYS / SCALE FACTOR") {
      // A1, 1X, I4 factor, 2X, I2 n, 12 x (1X, A3); n == 0 -> all types of the system.
      std::string_view s = column_slice(l, 0, 1);
      double f = num(column_slice(l, 2, 4), lineno, "SYS / SCALE FACTOR");
      int n = 0;
      std::string_view ns = trim(column_slice(l, 8, 2));
      if (!ns.empty()) n = inum(ns, lineno, "SYS / SCALE FACTOR");
      if (!s.empty() && s[0] != ' ') {
        if (n == 0) scale_factors_pending.emplace_back(std::string(s) + "*", f);
        for (int i = 0; i < n && i < 12; ++i)
          scale_factors_pending.emplace_back(std::string(s) + std::string(trim(column_slice(l, 11 + 4 * i, 3))), f);
      }
    } else if (label == "INTERVAL") {
      H.interval_s = num(column_slice(l, 0, 10), lineno, "INTERVAL");
    } else if (label == "TIME OF FIRST OBS" || label == "TIME OF LAST OBS") {
      const bool first = label == "TIME OF FIRST OBS";
      std::string ts(trim(column_slice(l, 48, 3)));
      if (first) {
        if (!ts.empty()) H.time_system = ts;
        else if (H.satellite_system == 'R') H.time_system = "GLO";
        else if (H.satellite_system == 'E') H.time_system = "GAL";
        else if (H.satellite_system == 'C') H.time_system = "BDT";
      }
      const char* f = first ? "TIME OF FIRST OBS" : "TIME OF LAST OBS";
      const int y = inum(column_slice(l, 0, 6), lineno, f), mo = inum(column_slice(l, 6, 6), lineno, f),
                d = inum(column_slice(l, 12, 6), lineno, f), hh = inum(column_slice(l, 18, 6), lineno, f),
                mi = inum(column_slice(l, 24, 6), lineno, f);
      const double sec = num(column_slice(l, 30, 13), lineno, f);
      GpsTime t = to_time(y, mo, d, hh, mi, sec, ts.empty() ? H.time_system : ts, lineno, f);
      (first ? H.time_of_first_obs : H.time_of_last_obs) = t;
    } else if (label == "LEAP SECONDS") {
      H.leap_seconds = inum(column_slice(l, 0, 6), lineno, "LEAP SECONDS");
    } else if (label == "RCV CLOCK OFFS APPL") {
      H.receiver_clock_offset_applied = inum(column_slice(l, 0, 6), lineno, "RCV CLOCK OFFS APPL");
    } else if (label == "SIGNAL STRENGTH UNIT") {
      H.signal_strength_unit = std::string(trim(column_slice(l, 0, 20)));
    } else if (label == "GLONASS SLOT / FRQ #") {
      // I3,1X,8(A3,1X,I2,1X) per the spec; writers differ by a column, so read it as tokens.
      std::vector<std::string_view> tok;
      for (std::size_t i = 0; i < body.size();) {
        while (i < body.size() && body[i] == ' ') ++i;
        std::size_t j = i;
        while (j < body.size() && body[j] != ' ') ++j;
        if (j > i) tok.push_back(body.substr(i, j - i));
        i = j;
      }
      std::size_t k0 = 0;
      if (!tok.empty() && gnss::system_from_char(tok[0][0]) == std::nullopt) {
        pending_glo_left = inum(tok[0], lineno, "GLONASS SLOT / FRQ #");
        k0 = 1;
      }
      for (std::size_t i = k0; i + 1 < tok.size() && pending_glo_left > 0; i += 2, --pending_glo_left) {
        auto id = gnss::parse_sat_id(tok[i]);
        if (!id || id->system != System::GLONASS)
          fail(lineno, "GLONASS SLOT / FRQ #", "not a GLONASS satellite: '" + std::string(tok[i]) + "'");
        const int k = inum(tok[i + 1], lineno, "GLONASS SLOT / FRQ #");
        if (k < -7 || k > 13) fail(lineno, "GLONASS SLOT / FRQ #", "channel outside -7..+13");
        H.glonass_channel[id->prn] = k;
      }
    } else if (label == "END OF HEADER") {
      return true;
    } else {
      // WAVELENGTH FACT L1/2, SYS / PHASE SHIFT, GLONASS COD/PHS/BIS, # OF SATELLITES, PRN / # OF OBS,
      // ANTENNA: ..., CENTER OF MASS, SYS / DCBS APPLIED, ...: not needed by canyon.
      ++N.unknown_header_labels;
    }
    return false;
  };

  bool end_header = false;
  while (lines.next(ln)) {
    if (!seen_version && trim(column_slice(ln.text, 60, 20)) != "RINEX VERSION / TYPE")
      fail(ln.number, "RINEX VERSION / TYPE", "first header line must be RINEX VERSION / TYPE");
    if (header_line(ln.text, ln.number)) {
      end_header = true;
      H.end_of_header_line = ln.number;
      break;
    }
  }
  if (!end_header)  // an empty file has no line: the header was expected at line 1
    fail(std::max<std::size_t>(lines.line_number(), 1), "END OF HEADER", "missing END OF HEADER");
  if (pending_r2_left > 0 || pending_sys3_left > 0)
    fail(H.end_of_header_line, "OBS TYPES", "observation type list not completed");
  const bool v3 = H.version >= 3.0;

  // Scale factors.
  for (const auto& [key, f] : scale_factors_pending) {
    auto sys = gnss::system_from_char(key[0]);
    if (!sys || f == 0) continue;
    for (auto& t : H.obs_types[static_cast<int>(*sys)])
      if (key.substr(1) == "*" || key.substr(1) == t.code) t.scale = f;
  }

  std::array<detail::SystemLayout, gnss::kNumSystems> layout;
  auto rebuild_layouts = [&]() {
    for (int s = 0; s < gnss::kNumSystems; ++s) layout[s] = detail::make_layout(H.obs_types[s]);
  };
  rebuild_layouts();

  // ---- body -----------------------------------------------------------------------------------
  out.log.epochs.reserve(text.size() / 1500 + 16);
  out.log.signals.reserve(text.size() / 60 + 16);
  std::vector<double> vals;
  std::vector<std::uint8_t> llis, ssis;
  std::vector<std::string_view> satlist;  // RINEX 2 satellite list of the current epoch

  // Parses the values of one satellite record (already gathered as `fields` text) and appends.
  auto emit_satellite = [&](std::string_view sat_text, std::size_t lineno,
                            const std::vector<std::string_view>& obs_lines) {
    ++N.satellite_records;
    std::optional<System> sys;
    char sc = sat_text.empty() ? ' ' : sat_text[0];
    if (sc == ' ') sys = System::GPS;  // RINEX 2: blank = GPS
    else sys = gnss::system_from_char(sc);
    if (!sys) {
      ++N.skipped_unknown_system;
      return;
    }
    auto id = gnss::parse_sat_id(sat_text, System::GPS);
    if (!id) {
      ++N.skipped_invalid_satellite;
      return;
    }
    const auto& L = layout[static_cast<int>(*sys)];
    const std::size_t ntypes = L.type_signal.size();
    if (ntypes == 0) {
      ++N.skipped_system_without_types;
      return;
    }
    vals.assign(ntypes, std::numeric_limits<double>::quiet_NaN());
    llis.assign(ntypes, 0);
    ssis.assign(ntypes, 0);
    bool any = false;
    for (std::size_t i = 0; i < ntypes; ++i) {
      std::string_view src;
      std::size_t off = 0, lno = lineno;
      if (v3) {
        src = obs_lines[0];
        off = 3 + 16 * i;
      } else {
        if (i / 5 >= obs_lines.size())  // types and record lines out of step (a changed type list)
          throw ParseError(name, lineno, "# / TYPES OF OBSERV", "more observation types than the record has lines for");
        src = obs_lines[i / 5];
        off = 16 * (i % 5);
        lno = lineno + i / 5;
      }
      std::string_view f = column_slice(src, off, 14);
      double v = 0;
      bool blank = true;
      if (!detail::parse_fixed(f, v, blank))
        throw ParseError(name, lno, (v3 ? H.obs_types[static_cast<int>(*sys)][i].code : H.rinex2_obs_types[i]) +
                                        " of " + id->to_string(),
                         "not a number: '" + std::string(trim(f)) + "'");
      std::string_view lf = column_slice(src, off + 14, 1), sf = column_slice(src, off + 15, 1);
      const std::uint8_t lli = (!lf.empty() && lf[0] >= '0' && lf[0] <= '9') ? static_cast<std::uint8_t>(lf[0] - '0') : std::uint8_t{0};
      const std::uint8_t ssi = (!sf.empty() && sf[0] >= '0' && sf[0] <= '9') ? static_cast<std::uint8_t>(sf[0] - '0') : std::uint8_t{0};
      if (blank) continue;
      if (L.type_signal[i] < 0) {
        ++N.unsupported_values;
        continue;
      }
      if (!std::isfinite(v / L.type_scale[i])) {
        switch (L.type_slot[i]) {
          case 0: N.non_finite_pseudorange.add(lno); break;
          case 1: N.non_finite_phase.add(lno); break;
          case 2: N.non_finite_doppler.add(lno); break;
          default: N.non_finite_cn0.add(lno); break;
        }
        continue;
      }
      vals[i] = v / L.type_scale[i];
      llis[i] = lli;
      ssis[i] = ssi;
      any = true;
    }
    if (!any && !options.keep_empty_records) {
      ++N.empty_satellite_records;
      return;
    }
    const int glo_k = *sys == System::GLONASS && id->prn <= 32 ? H.glonass_channel[id->prn] : gnss::kNoGlonassChannel;
    for (std::size_t j = 0; j < L.signals.size(); ++j) {
      gnss::SignalObservation o;
      o.sat = *id;
      o.code = L.signals[j];
      o.glonass_channel = static_cast<std::int16_t>(glo_k);
      o.carrier_frequency_hz = gnss::carrier_frequency_hz(*sys, o.code.band, glo_k);
      if (!v3) o.flags |= gnss::kObsFromRinex2;
      bool has = false;
      for (std::size_t i = 0; i < ntypes; ++i) {
        if (L.type_signal[i] != static_cast<int>(j) || std::isnan(vals[i])) continue;
        has = true;
        const int slot = L.type_slot[i];
        o.lli[slot] = llis[i];
        o.ssi[slot] = ssis[i];
        switch (slot) {
          case 0: o.pseudorange_m = vals[i]; break;
          case 1: o.carrier_phase_cycles = vals[i]; break;
          case 2: o.doppler_hz = vals[i]; break;
          case 3: o.cn0_dbhz = vals[i]; break;
        }
      }
      if (!has && !options.keep_empty_records) continue;
      if (o.lli[1] & 1) o.flags |= gnss::kObsCycleSlip;
      if (o.lli[1] & 2) o.flags |= gnss::kObsHalfCycleAmbiguous;
      out.log.add(o);
      ++N.measurements;
    }
  };

  std::vector<std::string_view> obs_lines;
  // The file ends inside the current epoch or event (thrown by the body, caught below).
  struct CutShort {
    std::string what;
  };
  const bool terminated = ends_with_line_terminator(text);
  // A line is cut short if it is the file's last, has no terminator and ends inside a field:
  // observation values are 16 columns (F14.3, LLI, SSI) after the satellite (RINEX 3: 3 columns).
  auto rtrimmed_size = [](std::string_view t) {
    std::size_t n = t.size();
    while (n > 0 && (t[n - 1] == ' ' || t[n - 1] == '\r')) --n;
    return n;
  };
  auto is_cut_line = [&](std::size_t number) {
    return !terminated && number == lines.line_number() && lines.position() >= lines.text().size();
  };
  auto record_line_cut_short = [&](std::string_view t) {
    const std::size_t n = rtrimmed_size(t), off = v3 ? 3 : 0;
    if (n <= off) return true;
    const std::size_t r = (n - off) % 16;
    return !(r == 0 || r == 14 || r == 15);
  };
  while (lines.next(ln)) {
    std::string_view l = ln.text;
    if (is_blank(l)) continue;  // tolerated (some writers end with blank lines)
    const std::size_t eline = ln.number;
    // Everything this epoch adds is undone if the file ends inside it.
    const std::size_t epochs_before = out.log.epochs.size(), signals_before = out.log.signals.size(),
                      events_before = out.log.events.size();
    const RinexObsCounts counts_before = N;
    const std::string_view epoch_time_text = trim(v3 ? column_slice(l, 2, 27) : column_slice(l, 0, 26));
    bool is_event = false;
    bool last_is_record = false;  // the last line read is an observation record line
    auto drop_epoch = [&](const std::string& what) {
      out.log.epochs.resize(epochs_before);
      out.log.signals.resize(signals_before);
      out.log.events.resize(events_before);
      N = counts_before;
      N.truncation = make_truncation(
          name, eline,
          std::string("file ends inside the ") + (is_event ? "event" : "epoch") + " at line " + std::to_string(eline) +
              " (" + std::string(epoch_time_text) + "): " + what + "; that " + (is_event ? "event" : "epoch") + " dropped");
    };
    try {
    int flag = 0, nsat = 0;
    std::optional<GpsTime> t;
    double clk = std::numeric_limits<double>::quiet_NaN();
    if (v3) {
      if (l[0] != '>') fail(eline, "epoch", "expected an epoch line starting with '>'");
      std::string_view fl = trim(column_slice(l, 31, 1));
      flag = fl.empty() ? 0 : inum(fl, eline, "epoch flag");
      std::string_view ns = trim(column_slice(l, 32, 3));
      nsat = ns.empty() ? 0 : inum(ns, eline, "number of satellites");
      if (!is_blank(column_slice(l, 2, 27))) {
        // Fields parsed in order so that an error names the first bad one.
        const int y = inum(column_slice(l, 2, 4), eline, "epoch year");
        const int mo = inum(column_slice(l, 7, 2), eline, "epoch month");
        const int d = inum(column_slice(l, 10, 2), eline, "epoch day");
        const int hh = inum(column_slice(l, 13, 2), eline, "epoch hour");
        const int mi = inum(column_slice(l, 16, 2), eline, "epoch minute");
        const double sec = num(column_slice(l, 18, 11), eline, "epoch second");
        t = to_time(y, mo, d, hh, mi, sec, H.time_system, eline, "epoch");
      }
      std::string_view c = column_slice(l, 41, 15);
      if (!is_blank(c)) clk = num(c, eline, "receiver clock offset");
    } else {
      std::string_view fl = trim(column_slice(l, 28, 1));
      flag = fl.empty() ? 0 : inum(fl, eline, "epoch flag");
      std::string_view ns = trim(column_slice(l, 29, 3));
      nsat = ns.empty() ? 0 : inum(ns, eline, "number of satellites");
      if (!is_blank(column_slice(l, 0, 26))) {
        const int yy = inum(column_slice(l, 1, 2), eline, "epoch year");
        const int year = yy < 80 ? 2000 + yy : (yy < 100 ? 1900 + yy : yy);
        const int mo = inum(column_slice(l, 3, 3), eline, "epoch month");
        const int d = inum(column_slice(l, 6, 3), eline, "epoch day");
        const int hh = inum(column_slice(l, 9, 3), eline, "epoch hour");
        const int mi = inum(column_slice(l, 12, 3), eline, "epoch minute");
        const double sec = num(column_slice(l, 15, 11), eline, "epoch second");
        t = to_time(year, mo, d, hh, mi, sec, H.time_system, eline, "epoch");
      }
      std::string_view c = column_slice(l, 68, 12);
      if (!is_blank(c)) clk = num(c, eline, "receiver clock offset");
    }
    if (flag < 0 || flag > 6) fail(eline, "epoch flag", "epoch flag must be 0..6");
    if (nsat < 0) fail(eline, "number of satellites", "negative count");
    ++N.epoch_flags[flag];

    if (flag >= 2 && flag <= 5) {
      is_event = true;
      // Event: nsat special records follow.
      gnss::ObsEvent ev;
      ev.time = t;
      ev.flag = static_cast<std::uint8_t>(flag);
      ev.source_line = eline;
      bool header_changed = false;
      for (int i = 0; i < nsat; ++i) {
        if (!lines.next(ln))
          throw CutShort{std::to_string(i) + " of " + std::to_string(nsat) + " event records"};
        ev.records.emplace_back(ln.text);
        if (flag == 4 || flag == 3) {
          const std::string_view label = trim(column_slice(ln.text, 60, 20));
          if (!label.empty() && label != "COMMENT") header_changed = true;
          (void)header_line(ln.text, ln.number);
          ++N.header_records_in_body;
        }
      }
      if (pending_r2_left > 0 || pending_sys3_left > 0)
        fail(eline, "OBS TYPES", "observation type list not completed in the header records of the event");
      if (header_changed) rebuild_layouts();
      out.log.events.push_back(std::move(ev));
      continue;
    }
    if (!t) fail(eline, "epoch", "observation epoch without a time");

    // Gather satellite ids (RINEX 2: from the epoch line and its continuation lines).
    satlist.clear();
    if (!v3) {
      std::string_view cur = l;
      for (int i = 0; i < nsat; ++i) {
        if (i > 0 && i % 12 == 0) {
          if (!lines.next(ln)) throw CutShort{"the satellite list ends after " + std::to_string(i) + " of " + std::to_string(nsat) + " satellites"};
          cur = ln.text;
        }
        std::string_view s = column_slice(cur, 32 + 3 * (i % 12), 3);
        if (is_blank(s)) fail(ln.number, "satellite list", "satellite list shorter than announced");
        satlist.push_back(s);
      }
    }

    if (flag == 6) {
      is_event = true;
      // Cycle-slip records: same layout as observations; kept verbatim, not used as measurements.
      gnss::ObsEvent ev;
      ev.time = t;
      ev.flag = 6;
      ev.source_line = eline;
      for (int i = 0; i < nsat; ++i) {
        int nl = 1;
        if (!v3) {
          char sc = satlist[i].empty() ? ' ' : satlist[i][0];
          auto sys = sc == ' ' ? std::optional<System>(System::GPS) : gnss::system_from_char(sc);
          const std::size_t nt = sys ? H.obs_types[static_cast<int>(*sys)].size() : H.rinex2_obs_types.size();
          nl = static_cast<int>(std::max<std::size_t>(1, (nt + 4) / 5));
        }
        for (int k = 0; k < nl; ++k) {
          if (!lines.next(ln)) throw CutShort{std::to_string(i) + " of " + std::to_string(nsat) + " cycle-slip records"};
          ev.records.emplace_back(ln.text);
        }
      }
      out.log.events.push_back(std::move(ev));
      continue;
    }

    gnss::ObsEpoch e;
    e.time = *t;
    e.flag = static_cast<std::uint8_t>(flag);
    e.receiver_clock_offset_s = clk;
    e.source_line = eline;
    out.log.begin_epoch(e);
    ++N.epochs;
    for (int i = 0; i < nsat; ++i) {
      obs_lines.clear();
      if (v3) {
        if (!lines.next(ln)) throw CutShort{std::to_string(i) + " of " + std::to_string(nsat) + " satellite records"};
        if (!ln.text.empty() && ln.text[0] == '>')
          fail(ln.number, "satellite records", "epoch announced " + std::to_string(nsat) + " satellites, found " + std::to_string(i));
        obs_lines.push_back(ln.text);
        last_is_record = true;
        emit_satellite(column_slice(ln.text, 0, 3), ln.number, obs_lines);
      } else {
        const std::size_t nt = H.rinex2_obs_types.size();
        const int nl = static_cast<int>(std::max<std::size_t>(1, (nt + 4) / 5));
        std::size_t first_line = 0;
        for (int k = 0; k < nl; ++k) {
          if (!lines.next(ln))
            throw CutShort{std::to_string(i) + " of " + std::to_string(nsat) + " satellite records (" + std::string(trim(satlist[i])) +
                           ": " + std::to_string(k) + " of " + std::to_string(nl) + " lines)"};
          if (k == 0) first_line = ln.number;
          obs_lines.push_back(ln.text);
          last_is_record = true;
        }
        emit_satellite(satlist[i], first_line, obs_lines);
      }
    }
      // A last line without terminator that ends inside a value (or an epoch line cut before its
      // satellite count) is a cut, not a short record: its values would be wrong.
      if (is_cut_line(ln.number)) {
        if (last_is_record && record_line_cut_short(ln.text))
          throw CutShort{"its last line " + std::to_string(ln.number) + " is cut short"};
        if (!last_is_record && !is_event && rtrimmed_size(ln.text) < (v3 ? 35u : 32u))
          throw CutShort{"the epoch line is cut short"};
      }
    } catch (const CutShort& c) {
      drop_epoch(c.what);
      break;
    } catch (const ParseError& e) {
      if (!is_cut_line(e.line())) throw;
      drop_epoch("its last line " + std::to_string(e.line()) + " is cut short (" +
                 without_location(e.what(), name, e.line()) + ")");
      break;
    }
  }
  return out;
}

/// Reads the RINEX observation file `path` (plain text; decompress .gz/.Z/.crx first).
inline RinexObsFile read_rinex_obs(const std::string& path, const RinexObsOptions& options = {}) {
  const std::string text = read_text_file(path);
  return parse_rinex_obs(text, path, options);
}

}  // namespace canyon::io
