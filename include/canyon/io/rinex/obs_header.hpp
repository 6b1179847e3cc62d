// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/obs_header.hpp
/// Header of a RINEX 2/3 observation file (internal to io/rinex_obs.hpp): one header line at a time,
/// also the flag-3/4 header records inside the body. `# / TYPES OF OBSERV` (9 types a line) and
/// `SYS / # / OBS TYPES` (13 a line) continue over several lines; each list is read by one function
/// for its first and continuation lines. RINEX 2 types are mapped to RINEX 3 signals as RTKLIB does.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/rinex/detail/obs_fields.hpp>
#include <canyon/io/rinex/obs_file.hpp>
#include <canyon/io/text_file.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace canyon::detail {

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

/// Applies the header lines of one file to its RinexObsHeader (and counts unknown labels).
class RinexObsHeaderReader {
 public:
  RinexObsHeaderReader(const RinexObsFields& p, io::RinexObsHeader& h, io::RinexObsCounts& n) : p_(p), H(h), N(n) {}

  /// Applies one header line (also a flag-3/4 record of the body); true at END OF HEADER.
  bool line(std::string_view l, std::size_t lineno) {
    const std::string_view label = io::trim(io::column_slice(l, 60, 20));
    const std::string_view body = io::column_slice(l, 0, 60);
    if (pending_sys3_left_ > 0 && label == "SYS / # / OBS TYPES" && !l.empty() && l[0] == ' ') {
      rinex3_types(body, lineno);
      return false;
    }
    if (pending_r2_left_ > 0 && label == "# / TYPES OF OBSERV") {
      rinex2_types(body, lineno);
      return false;
    }
    if (label == "END OF HEADER") return true;
    if (text_line(label, l, body)) return false;
    if (label == "RINEX VERSION / TYPE") version_line(l, lineno);
    else if (label == "APPROX POSITION XYZ" || label == "ANTENNA: DELTA H/E/N") vector_line(label, l, lineno);
    else if (label == "# / TYPES OF OBSERV") {
      H.rinex2_obs_types.clear();
      pending_r2_left_ = p_.inum(io::column_slice(l, 0, 6), lineno, "# / TYPES OF OBSERV");
      rinex2_types(body, lineno);
    } else if (label == "SYS / # / OBS TYPES") sys3_types_line(l, body, lineno);
    else if (label == "SYS / SCALE FACTOR") scale_factor_line(l, lineno);
    else if (label == "INTERVAL") H.interval_s = p_.num(io::column_slice(l, 0, 10), lineno, "INTERVAL");
    else if (label == "TIME OF FIRST OBS" || label == "TIME OF LAST OBS") time_of_obs_line(label, l, lineno);
    else if (label == "LEAP SECONDS") H.leap_seconds = p_.inum(io::column_slice(l, 0, 6), lineno, "LEAP SECONDS");
    else if (label == "RCV CLOCK OFFS APPL")
      H.receiver_clock_offset_applied = p_.inum(io::column_slice(l, 0, 6), lineno, "RCV CLOCK OFFS APPL");
    else if (label == "GLONASS SLOT / FRQ #") glonass_slot_line(body, lineno);
    else {
      // WAVELENGTH FACT L1/2, SYS / PHASE SHIFT, GLONASS COD/PHS/BIS, # OF SATELLITES, PRN / # OF OBS,
      // ANTENNA: ..., CENTER OF MASS, SYS / DCBS APPLIED, ...: not needed by canyon.
      ++N.unknown_header_labels;
    }
    return false;
  }

  bool seen_version() const noexcept { return seen_version_; }
  /// A `# / TYPES OF OBSERV` or `SYS / # / OBS TYPES` list still awaits continuation lines.
  bool type_list_pending() const noexcept { return pending_r2_left_ > 0 || pending_sys3_left_ > 0; }

  /// After END OF HEADER: divides the values of the types SYS / SCALE FACTOR names by its factor.
  void apply_scale_factors() {
    for (const auto& [key, f] : scale_factors_pending_) {
      auto sys = gnss::system_from_char(key[0]);
      if (!sys || f == 0) continue;
      for (auto& t : H.obs_types[static_cast<int>(*sys)])
        if (key.substr(1) == "*" || key.substr(1) == t.code) t.scale = f;
    }
  }

 private:
  /// Labels whose fields are text: true when `label` is one of them.
  bool text_line(std::string_view label, std::string_view l, std::string_view body) {
    auto text = [&](std::size_t col, std::size_t width) { return std::string(io::trim(io::column_slice(l, col, width))); };
    if (label == "PGM / RUN BY / DATE") {
      H.program = text(0, 20);
      H.run_by = text(20, 20);
      H.date = text(40, 20);
    } else if (label == "COMMENT") {
      H.comments.emplace_back(io::trim(body));
    } else if (label == "MARKER NAME") {
      H.marker_name = std::string(io::trim(body));
    } else if (label == "MARKER NUMBER") {
      H.marker_number = text(0, 20);
    } else if (label == "MARKER TYPE") {
      H.marker_type = text(0, 20);
    } else if (label == "OBSERVER / AGENCY") {
      H.observer = text(0, 20);
      H.agency = text(20, 40);
    } else if (label == "REC # / TYPE / VERS") {
      H.receiver_number = text(0, 20);
      H.receiver_type = text(20, 20);
      H.receiver_version = text(40, 20);
    } else if (label == "ANT # / TYPE") {
      H.antenna_number = text(0, 20);
      H.antenna_type = text(20, 20);
    } else if (label == "SIGNAL STRENGTH UNIT") {
      H.signal_strength_unit = text(0, 20);
    } else {
      return false;
    }
    return true;
  }

  void version_line(std::string_view l, std::size_t lineno) {
    // Once only: the body's layout (v2 or v3 records) follows the version of the first line.
    if (seen_version_) p_.fail(lineno, "RINEX VERSION / TYPE", "repeated RINEX VERSION / TYPE");
    H.version = p_.num(io::column_slice(l, 0, 9), lineno, "RINEX VERSION");
    std::string_view ft = io::trim(io::column_slice(l, 20, 1));
    H.file_type = ft.empty() ? '?' : ft[0];
    std::string_view ss = io::column_slice(l, 40, 1);
    H.satellite_system = (ss.empty() || ss[0] == ' ') ? 'G' : ss[0];
    if (H.file_type != 'O') p_.fail(lineno, "RINEX VERSION / TYPE", "not an observation file (type '" + std::string(ft) + "')");
    if (H.version < 2.0 || H.version >= 5.0) p_.fail(lineno, "RINEX VERSION", "unsupported RINEX version");
    seen_version_ = true;
  }

  /// APPROX POSITION XYZ (all-zero = unknown) or ANTENNA: DELTA H/E/N: three F14.4 fields.
  void vector_line(std::string_view label, std::string_view l, std::size_t lineno) {
    const bool position = label == "APPROX POSITION XYZ";
    const char* const names[2][3] = {{"ANTENNA DELTA H", "ANTENNA DELTA E", "ANTENNA DELTA N"},
                                     {"APPROX POSITION X", "APPROX POSITION Y", "APPROX POSITION Z"}};
    const double a = p_.num(io::column_slice(l, 0, 14), lineno, names[position][0]);
    const double b = p_.num(io::column_slice(l, 14, 14), lineno, names[position][1]);
    const double c = p_.num(io::column_slice(l, 28, 14), lineno, names[position][2]);
    const Eigen::Vector3d v(a, b, c);
    if (!position) H.antenna_delta_hen_m = v;
    else if (v.norm() > 0) H.approx_position_ecef_m = v;
    else H.approx_position_ecef_m.reset();
  }

  /// Up to 9 RINEX 2 types (A6 each from column 10) of a first or continuation line.
  void rinex2_types(std::string_view body, std::size_t lineno) {
    for (std::size_t i = 0; i < 9 && pending_r2_left_ > 0; ++i) {
      std::string_view c = io::trim(io::column_slice(body, 10 + 6 * i, 2));
      if (c.empty()) p_.fail(lineno, "# / TYPES OF OBSERV", "fewer observation types than announced");
      H.rinex2_obs_types.emplace_back(c);
      --pending_r2_left_;
    }
    if (pending_r2_left_ == 0) set_rinex2_types();
  }

  /// The RINEX 2 list becomes every system's list, each type mapped to its RINEX 3 signal.
  void set_rinex2_types() {
    for (int s = 0; s < gnss::kNumSystems; ++s) {
      auto& v = H.obs_types[s];
      v.clear();
      for (const auto& t : H.rinex2_obs_types) {
        io::RinexObsType o;
        o.code = t;
        o.kind = t.empty() ? '?' : rinex_obs_kind(t[0]);
        o.signal = rinex2_signal(H.version, static_cast<gnss::System>(s), t);
        v.push_back(o);
      }
    }
  }

  /// First line of a system's RINEX 3 list: system letter, count, then its first 13 types.
  void sys3_types_line(std::string_view l, std::string_view body, std::size_t lineno) {
    if (H.version < 3.0) p_.fail(lineno, "SYS / # / OBS TYPES", "RINEX 3 record in a RINEX 2 file");
    std::string_view s = io::column_slice(l, 0, 1);
    if (s.empty() || s[0] == ' ') p_.fail(lineno, "SYS / # / OBS TYPES", "missing system letter");
    pending_sys3_ = std::string(s);
    pending_sys3_left_ = p_.inum(io::column_slice(l, 3, 3), lineno, "SYS / # / OBS TYPES");
    auto sys = gnss::system_from_char(s[0]);
    if (sys) H.obs_types[static_cast<int>(*sys)].clear();
    rinex3_types(body, lineno);
    if (!sys) ++N.unknown_header_labels;  // types of an unknown system: counted, ignored
  }

  /// Up to 13 RINEX 3 types (1X, A3 each from column 7) of a first or continuation line.
  void rinex3_types(std::string_view body, std::size_t lineno) {
    auto sys = gnss::system_from_char(pending_sys3_[0]);
    for (std::size_t i = 0; i < 13 && pending_sys3_left_ > 0; ++i) {
      std::string_view c = io::trim(io::column_slice(body, 7 + 4 * i, 3));
      if (c.empty()) p_.fail(lineno, "SYS / # / OBS TYPES", "fewer observation types than announced");
      io::RinexObsType o;
      o.code = std::string(c);
      o.kind = c[0];
      if (c.size() == 3) o.signal = gnss::SignalCode{c[1], c[2]};
      if (sys) H.obs_types[static_cast<int>(*sys)].push_back(o);
      --pending_sys3_left_;
    }
  }

  void scale_factor_line(std::string_view l, std::size_t lineno) {
    // A1, 1X, I4 factor, 2X, I2 n, 12 x (1X, A3); n == 0 -> all types of the system.
    std::string_view s = io::column_slice(l, 0, 1);
    double f = p_.num(io::column_slice(l, 2, 4), lineno, "SYS / SCALE FACTOR");
    int n = 0;
    std::string_view ns = io::trim(io::column_slice(l, 8, 2));
    if (!ns.empty()) n = p_.inum(ns, lineno, "SYS / SCALE FACTOR");
    if (!s.empty() && s[0] != ' ') {
      if (n == 0) scale_factors_pending_.emplace_back(std::string(s) + "*", f);
      for (int i = 0; i < n && i < 12; ++i)
        scale_factors_pending_.emplace_back(std::string(s) + std::string(io::trim(io::column_slice(l, 11 + 4 * i, 3))), f);
    }
  }

  void time_of_obs_line(std::string_view label, std::string_view l, std::size_t lineno) {
    const bool first = label == "TIME OF FIRST OBS";
    std::string ts(io::trim(io::column_slice(l, 48, 3)));
    if (first) {
      if (!ts.empty()) H.time_system = ts;
      else if (H.satellite_system == 'R') H.time_system = "GLO";
      else if (H.satellite_system == 'E') H.time_system = "GAL";
      else if (H.satellite_system == 'C') H.time_system = "BDT";
    }
    const char* f = first ? "TIME OF FIRST OBS" : "TIME OF LAST OBS";
    const int y = p_.inum(io::column_slice(l, 0, 6), lineno, f), mo = p_.inum(io::column_slice(l, 6, 6), lineno, f),
              d = p_.inum(io::column_slice(l, 12, 6), lineno, f), hh = p_.inum(io::column_slice(l, 18, 6), lineno, f),
              mi = p_.inum(io::column_slice(l, 24, 6), lineno, f);
    const double sec = p_.num(io::column_slice(l, 30, 13), lineno, f);
    gnss::GpsTime t = p_.to_time(y, mo, d, hh, mi, sec, ts.empty() ? H.time_system : ts, lineno, f);
    (first ? H.time_of_first_obs : H.time_of_last_obs) = t;
  }

  void glonass_slot_line(std::string_view body, std::size_t lineno) {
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
      pending_glo_left_ = p_.inum(tok[0], lineno, "GLONASS SLOT / FRQ #");
      k0 = 1;
    }
    for (std::size_t i = k0; i + 1 < tok.size() && pending_glo_left_ > 0; i += 2, --pending_glo_left_) {
      auto id = gnss::parse_sat_id(tok[i]);
      if (!id || id->system != gnss::System::GLONASS)
        p_.fail(lineno, "GLONASS SLOT / FRQ #", "not a GLONASS satellite: '" + std::string(tok[i]) + "'");
      const int k = p_.inum(tok[i + 1], lineno, "GLONASS SLOT / FRQ #");
      if (k < -7 || k > 13) p_.fail(lineno, "GLONASS SLOT / FRQ #", "channel outside -7..+13");
      H.glonass_channel[id->prn] = k;
    }
  }

  const RinexObsFields& p_;
  io::RinexObsHeader& H;
  io::RinexObsCounts& N;
  std::string pending_sys3_;   // RINEX 3 SYS / # / OBS TYPES being continued
  int pending_sys3_left_ = 0;
  int pending_r2_left_ = 0;    // RINEX 2 # / TYPES OF OBSERV being continued
  int pending_glo_left_ = 0;
  bool seen_version_ = false;
  std::vector<std::pair<std::string, double>> scale_factors_pending_;  // applied after the header
};

}  // namespace canyon::detail
