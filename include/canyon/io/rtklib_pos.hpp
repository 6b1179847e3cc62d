// SPDX-License-Identifier: MIT
#pragma once
/// \file rtklib_pos.hpp
/// Reader of RTKLIB solution files (`.pos`, as written by rnx2rtkp / RTKPOST / rtknavi), all their
/// position forms and time forms:
///   positions: latitude/longitude in degrees `latitude(deg)` or in degrees-minutes-seconds
///              `latitude(d'")` (3 tokens each), with `height(m)`; ECEF `x-ecef(m) y-ecef(m) z-ecef(m)`;
///              baseline `e-baseline(m) n-baseline(m) u-baseline(m)` (relative to `% ref pos`);
///   time:      `yyyy/mm/dd hh:mm:ss.sss` or `week tow`, in GPST, UTC or JST (UTC + 9 h), named by the
///              first label of the column header;
///   fields:    Q (1 fix, 2 float, 3 sbas, 4 dgps, 5 single, 6 ppp), ns, the standard deviations with
///              RTKLIB's signed square roots of the covariances (sdne = sgn(c_ne) sqrt|c_ne|), age,
///              ratio and, when present, the velocity columns (vn ve vu / vx vy vz and their sd*).
/// The column header (the last `%` line before the data whose first label is GPST, UTC or JST) decides
/// how tokens map to fields; other `%` lines are comments (`% ref pos` is read). Lines that do not
/// match the header are a ParseError naming file, line and field.

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

enum class PosForm { llh_deg, llh_dms, xyz_ecef, enu_baseline };

/// One solution epoch.
struct PosRecord {
  gnss::GpsTime t{};
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Constant(NAN);  ///< position (ENU form: only if ref pos known)
  gnss::Geodetic geodetic{};                                ///< same point (NaN if unknown)
  Eigen::Vector3d enu_m = Eigen::Vector3d::Constant(NAN);   ///< ENU form: the baseline as written
  int q = 0;   ///< solution quality
  int ns = 0;  ///< number of satellites
  /// Position covariance in the form's own axes: (N, E, U) for llh, (x, y, z) for ECEF, (E, N, U)
  /// for the baseline form; NaN where the file has no such column.
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Constant(NAN);
  double age_s = NAN, ratio = NAN;
  /// Velocity as written: (vn, ve, vu) for llh, (vx, vy, vz) for ECEF, NaN if absent.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Constant(NAN);
};

struct PosFile {
  PosForm form = PosForm::llh_deg;
  gnss::TimeScale time_scale = gnss::TimeScale::GPST;  ///< GPST or UTC (JST is read as UTC + 9 h)
  bool week_tow = false;                               ///< times written as week + time of week
  std::optional<Eigen::Vector3d> ref_ecef;             ///< `% ref pos`, if given
  std::vector<PosRecord> records;
  std::size_t comment_lines = 0;
  std::size_t blank_lines = 0;
};

namespace detail {

inline std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

inline double num(std::string_view tok, const std::string& file, std::size_t line, const std::string& field) {
  double v = 0;
  if (!parse_double(tok, v)) throw ParseError(file, line, field, "not a number: '" + std::string(tok) + "'");
  return v;
}

/// Degrees-minutes-seconds with the sign on the degrees ("-105 08 49.7994"; "-0 30 00" too).
inline double dms_to_deg(std::string_view d, std::string_view m, std::string_view s, const std::string& file,
                         std::size_t line, const std::string& field) {
  const double dv = num(d, file, line, field), mv = num(m, file, line, field), sv = num(s, file, line, field);
  const bool neg = !d.empty() && d.front() == '-';
  const double a = std::abs(dv) + mv / 60.0 + sv / 3600.0;
  return neg ? -a : a;
}

/// Signed square root as RTKLIB writes the off-diagonal sd's: c = sgn(s) s^2.
inline double signed_square(double s) { return s < 0 ? -s * s : s * s; }

/// `% ref pos : ...` (the text after "%"): the reference position in ECEF (3 values above 1000 km),
/// degrees and height (3 values) or d m s d m s height (7 values); other forms are ignored.
inline void read_pos_ref_pos(std::string_view body, const std::string& name, std::size_t line, PosFile& out) {
  const auto colon = body.find(':');
  if (colon == std::string_view::npos) return;
  const auto tok = split_ws(body.substr(colon + 1));
  if (tok.size() == 3) {
    const Eigen::Vector3d v(num(tok[0], name, line, "ref pos"), num(tok[1], name, line, "ref pos"),
                            num(tok[2], name, line, "ref pos"));
    if (v.norm() > 1e6) {
      out.ref_ecef = v;
    } else {
      out.ref_ecef = gnss::geodetic_to_ecef({v.x() * gnss::kPi / 180.0, v.y() * gnss::kPi / 180.0, v.z()});
    }
  } else if (tok.size() == 7) {
    const double lat = dms_to_deg(tok[0], tok[1], tok[2], name, line, "ref pos");
    const double lon = dms_to_deg(tok[3], tok[4], tok[5], name, line, "ref pos");
    out.ref_ecef = gnss::geodetic_to_ecef({lat * gnss::kPi / 180.0, lon * gnss::kPi / 180.0, num(tok[6], name, line, "ref pos")});
  }
}

/// A column header comment ("GPST latitude(deg) ..."): time scale, position form and the labels of
/// the data columns after the time; false if the comment is not a column header. JST adds a
/// "#JST" marker label in front.
inline bool read_pos_column_header(const std::vector<std::string_view>& tok, const std::string& name, std::size_t line,
                               PosFile& out, std::vector<std::string>& labels) {
  if (tok.empty() || !(tok[0] == "GPST" || tok[0] == "UTC" || tok[0] == "JST")) return false;
  out.time_scale = tok[0] == "GPST" ? gnss::TimeScale::GPST : gnss::TimeScale::UTC;
  labels.clear();
  for (std::size_t i = 1; i < tok.size(); ++i) labels.emplace_back(tok[i]);
  if (labels.empty()) throw ParseError(name, line, "", "column header without columns");
  const std::string& p = labels[0];
  if (p == "latitude(deg)") out.form = PosForm::llh_deg;
  else if (p == "latitude(d'\")") out.form = PosForm::llh_dms;
  else if (p == "x-ecef(m)") out.form = PosForm::xyz_ecef;
  else if (p == "e-baseline(m)") out.form = PosForm::enu_baseline;
  else throw ParseError(name, line, p, "unknown RTKLIB position form");
  if (tok[0] == "JST") labels.insert(labels.begin(), "#JST");  // marker, removed below
  return true;
}

/// The time of a data line: "yyyy/mm/dd hh:mm:ss.sss" or "week tow" in the header's scale (JST
/// shifted by 9 h; RTKLIB writes UTC week/tow as GPST shifted by the leap seconds).
inline gnss::GpsTime pos_record_time(const std::vector<std::string_view>& tok, bool jst, const std::string& name,
                                     std::size_t line, PosFile& out) {
  gnss::GpsTime t;
  if (tok[0].find('/') != std::string_view::npos) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double s = 0;
    const std::string ds(tok[0]), ts(tok[1]);
    if (std::sscanf(ds.c_str(), "%d/%d/%d", &y, &mo, &d) != 3 || std::sscanf(ts.c_str(), "%d:%d:%lf", &h, &mi, &s) != 3)
      throw ParseError(name, line, "time", "bad date/time '" + ds + " " + ts + "'");
    t = gnss::GpsTime::from_calendar(y, mo, d, h, mi, s, out.time_scale);
    if (jst) t -= 9.0 * 3600.0;
  } else {
    int week = 0;
    if (!parse_int(tok[0], week)) throw ParseError(name, line, "week", "not a week number: '" + std::string(tok[0]) + "'");
    t = gnss::GpsTime::from_week_tow(week, num(tok[1], name, line, "tow"));
    out.week_tow = true;
    if (out.time_scale == gnss::TimeScale::UTC) {
      t += static_cast<double>(t.leap_seconds());
      if (jst) t -= 9.0 * 3600.0;
    }
  }
  return t;
}

/// The position of a data line in the file's form (llh in degrees), read from token 2 on; `k` is
/// set to the first token after it.
inline Eigen::Vector3d pos_record_position(const std::vector<std::string_view>& tok, PosForm form,
                                       const std::vector<std::string>& labels, std::size_t l0, const std::string& name,
                                       std::size_t line, std::size_t& k) {
  Eigen::Vector3d p;
  if (form == PosForm::llh_dms) {
    p.x() = dms_to_deg(tok[2], tok[3], tok[4], name, line, labels[l0]);
    p.y() = dms_to_deg(tok[5], tok[6], tok[7], name, line, labels[l0 + 1]);
    p.z() = num(tok[8], name, line, labels[l0 + 2]);
    k = 9;
  } else {
    for (int i = 0; i < 3; ++i) p[i] = num(tok[2 + i], name, line, labels[l0 + i]);
    k = 5;
  }
  return p;
}

/// Geodetic, ECEF and (baseline form) ENU of `r` from the position `p` as written; a baseline
/// without `% ref pos` has no geodetic or ECEF position.
inline void set_pos_position(PosRecord& r, const Eigen::Vector3d& p, const PosFile& out) {
  switch (out.form) {
    case PosForm::llh_deg:
    case PosForm::llh_dms:
      r.geodetic = {p.x() * gnss::kPi / 180.0, p.y() * gnss::kPi / 180.0, p.z()};
      r.ecef_m = gnss::geodetic_to_ecef(r.geodetic);
      break;
    case PosForm::xyz_ecef:
      r.ecef_m = p;
      r.geodetic = gnss::ecef_to_geodetic(p);
      break;
    case PosForm::enu_baseline:
      r.enu_m = p;
      if (out.ref_ecef) {
        r.ecef_m = gnss::enu_to_ecef(p, *out.ref_ecef);
        r.geodetic = gnss::ecef_to_geodetic(r.ecef_m);
      } else {
        r.geodetic = {NAN, NAN, NAN};
      }
      break;
  }
}

/// Stores the value `v` of the column labelled `lab` in `r` (standard deviations as covariance
/// entries, signed squares off the diagonal) or in `vel`; velocity sd columns and unknown labels
/// are not stored.
inline void set_pos_labelled_value(PosRecord& r, Eigen::Vector3d& vel, const std::string& lab, double v, PosForm form) {
  auto set_cov = [&](int a, int b, bool offdiag) {
    const double c = offdiag ? signed_square(v) : v * v;
    r.cov_m2(a, b) = c;
    r.cov_m2(b, a) = c;
  };
  const bool enu = form == PosForm::enu_baseline;
  // Axis order of cov_m2: llh (N, E, U); xyz (x, y, z); enu (E, N, U).
  if (lab == "Q") r.q = static_cast<int>(v);
  else if (lab == "ns") r.ns = static_cast<int>(v);
  else if (lab == "age(s)") r.age_s = v;
  else if (lab == "ratio") r.ratio = v;
  else if (lab == "sdn(m)") set_cov(enu ? 1 : 0, enu ? 1 : 0, false);
  else if (lab == "sde(m)") set_cov(enu ? 0 : 1, enu ? 0 : 1, false);
  else if (lab == "sdu(m)" || lab == "sdz(m)") set_cov(2, 2, false);
  else if (lab == "sdx(m)") set_cov(0, 0, false);
  else if (lab == "sdy(m)") set_cov(1, 1, false);
  else if (lab == "sdne(m)" || lab == "sden(m)" || lab == "sdxy(m)") set_cov(0, 1, true);
  else if (lab == "sdeu(m)") set_cov(enu ? 0 : 1, 2, true);
  else if (lab == "sdue(m)") set_cov(0, 2, true);  // enu: E-U; llh dms header: RTKLIB's name for sdun
  else if (lab == "sdun(m)") set_cov(0, 2, true);
  else if (lab == "sdnu(m)") set_cov(1, 2, true);
  else if (lab == "sdyz(m)") set_cov(1, 2, true);
  else if (lab == "sdzx(m)") set_cov(0, 2, true);
  else if (lab == "vn(m/s)" || lab == "vx(m/s)") vel.x() = v;
  else if (lab == "ve(m/s)" || lab == "vy(m/s)") vel.y() = v;
  else if (lab == "vu(m/s)" || lab == "vz(m/s)") vel.z() = v;
}

/// One data line (`t`, trimmed) under the column header `labels`: time, position, then every
/// labelled column (each checked to be a number).
inline PosRecord read_pos_record(std::string_view t, const std::vector<std::string>& labels, const std::string& name,
                             std::size_t line, PosFile& out) {
  const bool jst = !labels.empty() && labels[0] == "#JST";
  const std::size_t l0 = jst ? 1 : 0;
  const auto tok = split_ws(t);
  if (tok.size() < 2) throw ParseError(name, line, "time", "truncated line");
  PosRecord r;
  r.t = pos_record_time(tok, jst, name, line, out);
  const std::size_t pos_tokens = out.form == PosForm::llh_dms ? 7 : 3;
  const std::size_t rest = labels.size() - l0 - 3;
  if (tok.size() < 2 + pos_tokens + rest)
    throw ParseError(name, line, "", "truncated line: " + std::to_string(tok.size()) + " fields, header needs " +
                                         std::to_string(2 + pos_tokens + rest));
  std::size_t k = 2;
  set_pos_position(r, pos_record_position(tok, out.form, labels, l0, name, line, k), out);
  Eigen::Vector3d vel = Eigen::Vector3d::Constant(NAN);
  for (std::size_t li = l0 + 3; li < labels.size(); ++li, ++k)
    set_pos_labelled_value(r, vel, labels[li], num(tok[k], name, line, labels[li]), out.form);
  r.velocity_mps = vel;
  return r;
}

}  // namespace detail

/// Parses RTKLIB solution text already in memory (`name` is used in errors).
inline PosFile parse_rtklib_pos(const std::string& name, const std::string& text) {
  PosFile out;
  std::vector<std::string> labels;  // data column labels after the time (position labels expanded)
  bool have_header = false;
  LineReader lr(text);
  TextLine ln;
  while (lr.next(ln)) {
    const std::string_view t = trim(ln.text);
    if (t.empty()) {
      ++out.blank_lines;
      continue;
    }
    if (t.front() == '%') {
      ++out.comment_lines;
      const std::string_view body = trim(t.substr(1));
      if (body.rfind("ref pos", 0) == 0) detail::read_pos_ref_pos(body, name, ln.number, out);
      else if (detail::read_pos_column_header(detail::split_ws(body), name, ln.number, out, labels)) have_header = true;
      continue;
    }
    if (!have_header) throw ParseError(name, ln.number, "", "data line before the RTKLIB column header");
    out.records.push_back(detail::read_pos_record(t, labels, name, ln.number, out));
  }
  return out;
}

/// Reads an RTKLIB `.pos` file (see the file comment).
inline PosFile read_rtklib_pos(const std::string& path) { return parse_rtklib_pos(path, read_text_file(path)); }

/// Length of the horizontal path through the records (metres), summing the ENU distances between
/// points taken every `min_interval_s` (decimation keeps centimetre noise from adding up at high
/// rates); records with q outside [1, max_q] or without a position are skipped.
inline double horizontal_path_length_m(const std::vector<PosRecord>& recs, double min_interval_s = 1.0, int max_q = 2) {
  double len = 0.0;
  const PosRecord* prev = nullptr;
  for (const PosRecord& r : recs) {
    if (r.q < 1 || r.q > max_q || !r.ecef_m.allFinite()) continue;
    if (prev == nullptr) {
      prev = &r;
      continue;
    }
    if (r.t - prev->t < min_interval_s) continue;
    const Eigen::Vector3d d = gnss::ecef_to_enu(r.ecef_m, prev->ecef_m);
    len += d.head<2>().norm();
    prev = &r;
  }
  return len;
}

}  // namespace canyon::io
