// SPDX-License-Identifier: MIT
#pragma once
/// \file smartloc.hpp
/// Reader of the TU Chemnitz smartLoc data set (Reisdorf et al., u-blox EVK-M8T in a car; e.g. the
/// Berlin Potsdamer Platz drive bundled in data/smartloc-berlin/), as distributed with libRSF:
/// one whitespace-separated measurement per line, first token the record type:
///
///   pseudorange3 t rho var x y z id sys el cn0
///       t: seconds since the start of the recording; rho: pseudorange (m) with the satellite clock
///       and the atmospheric delays already removed; var: its variance (m^2); x, y, z: satellite
///       ECEF position (m); id: satellite number; sys: 1 GPS, 2 SBAS, 4 GLONASS, 8 Galileo,
///       16 QZSS, 32 BeiDou; el: elevation (deg); cn0: C/N0 (dB-Hz)
///   odom3 t vx vy vz wx wy wz (6 variances)   vehicle-frame speed (m/s) and turn rate (rad/s)
///   point3 t x y z (9 covariance terms)        ground truth (NovAtel), ECEF (m): the *_GT.txt file
///
/// (column lists from the data set's readme.txt). Satellite numbers: GLONASS is written 3xx (slot
/// xx; e.g. 301..321 in the Berlin file), in the RTKLIB re-processed variant (smartLoc-RTKLIB) as
/// RTKLIB's satellite number 33..59 (slot + 32); otherwise a number above the system's largest PRN
/// is read modulo 100. `read_smartloc_input` makes every time stamp of the file an epoch holding the
/// pseudorange3 lines of that time (pseudorange3 lines in time order, odom3 lines in time order; the
/// Berlin file has all odom3 lines first): an odom3 time stamp without
/// pseudoranges is an epoch without GNSS (a total outage), reported by the methods with a status
/// rather than left out of the evaluation (in the Berlin file both sets of time stamps coincide).
/// odom3 lines are kept (canyon's methods do not use vehicle odometry; PDR needs an IMU, which this
/// data set does not have). The ground-truth file is
/// read by io/truth.hpp (`read_truth` recognises point3 lines).
///
/// The files carry no absolute date: time stamps become GPS times `t` seconds after the GPS epoch
/// (1980-01-06), the same mapping for input and truth (`smartloc_time` in io/truth.hpp).
///
/// `prepare_smartloc_epochs` turns the epochs into the per-epoch input every method consumes
/// (gnss::SppEpochResult with its PreparedMeasurement records): corrected pseudorange, satellite
/// position, C/N0, sigma (canyon's elevation/C/N0 model, eq. (4), as for every other source; the
/// data set's own variance column is read but not used), and the
/// single-point solution of the epoch (gnss/spp.hpp) that starts the factor graph. No satellite
/// velocity is given, so there is no Doppler: the methods run on pseudoranges alone.
///
/// Bad input (unknown record type, a field that is not a number, a wrong field count, an unknown
/// system, an invalid satellite number, a non-finite or non-positive variance, time going backwards)
/// is a ParseError naming file, line and field. A pseudorange3 record whose pseudorange, elevation or
/// C/N0 is written "nan"/"inf" is not stored and is counted per field in `SmartLocInput::report`
/// (with the first line). A file whose last line has no terminator and is cut short (or does not
/// parse) was cut while being written: that record and the other pseudorange3 records of its epoch
/// are dropped and reported in `report.truncation`; every epoch before it is kept.

#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

/// One pseudorange3 record.
struct SmartLocPseudorange {
  gnss::SatId sat{};
  double pseudorange_m = 0;  ///< satellite clock and atmosphere already removed
  double variance_m2 = 0;    ///< the data set's variance of the pseudorange
  Eigen::Vector3d satellite_ecef_m = Eigen::Vector3d::Zero();
  double elevation_deg = 0;
  double cn0_dbhz = 0;
  std::size_t line = 0;
};

/// One odom3 record (vehicle frame).
struct SmartLocOdometry {
  gnss::GpsTime time{};
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d turn_rate_radps = Eigen::Vector3d::Zero();
  std::array<double, 6> variances{};  ///< velocity x, y, z (m^2/s^2), turn rate x, y, z (rad^2/s^2)
  std::size_t line = 0;
};

/// One epoch: pseudoranges[first, first + count).
struct SmartLocEpoch {
  gnss::GpsTime time{};
  std::size_t first = 0, count = 0;
  std::size_t line = 0;  ///< line of its first record
};

/// What the reader skipped: nothing is dropped without being counted here.
struct SmartLocReport {
  std::size_t pseudorange_records = 0;  ///< pseudorange3 lines read (stored or skipped)
  std::size_t odometry_records = 0;     ///< odom3 lines read
  /// pseudorange3 records not stored because a value is not finite, per field (a record with two
  /// such fields is counted in both).
  NonFiniteCount non_finite_pseudorange, non_finite_elevation, non_finite_cn0;
  std::size_t skipped_non_finite_records = 0;  ///< pseudorange3 records not stored for that reason
  /// Set when the file was cut inside its last line: the records dropped.
  std::optional<Truncation> truncation;
};

/// One line: "pseudorange3 10480 (stored 10478), odom3 1500; non-finite pseudoranges 2 (first at
/// line 20)" plus "; last epoch's pseudoranges dropped (file cut at line N)" when it was cut.
inline std::string summary(const SmartLocReport& r, std::size_t stored_pseudoranges) {
  std::string s = "pseudorange3 " + std::to_string(r.pseudorange_records) + " (stored " + std::to_string(stored_pseudoranges) +
                  "), odom3 " + std::to_string(r.odometry_records);
  r.non_finite_pseudorange.append_to(s, "non-finite pseudoranges");
  r.non_finite_elevation.append_to(s, "non-finite elevations");
  r.non_finite_cn0.append_to(s, "non-finite C/N0");
  if (r.truncation) s += "; last record dropped (file cut at line " + std::to_string(r.truncation->line) + ")";
  return s;
}

struct SmartLocInput {
  std::string source;
  std::vector<SmartLocEpoch> epochs;
  std::vector<SmartLocPseudorange> pseudoranges;
  std::vector<SmartLocOdometry> odometry;
  SmartLocReport report;
};

/// summary(report) with the number of pseudoranges stored.
inline std::string summary(const SmartLocInput& in) { return summary(in.report, in.pseudoranges.size()); }

namespace detail {

/// Splits a line at blanks into at most N tokens; returns the token count (N + 1 if there are more).
template <std::size_t N>
inline std::size_t tokens(std::string_view s, std::array<std::string_view, N>& out) {
  std::size_t n = 0, i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i == b) break;
    if (n == N) return N + 1;
    out[n++] = s.substr(b, i - b);
  }
  return n;
}

inline double number(std::string_view tok, const std::string& file, std::size_t line, const char* field) {
  double v = 0;
  if (!parse_double(tok, v) || !std::isfinite(v))
    throw ParseError(file, line, field, "not a finite number: '" + std::string(tok) + "'");
  return v;
}

/// A number that may be written "nan"/"inf" (then counted in `count` and returned as is); any other
/// text that is not a number is a ParseError.
inline double number_or_count(std::string_view tok, const std::string& file, std::size_t line, const char* field,
                              NonFiniteCount& count) {
  double v = 0;
  if (!parse_double(tok, v)) throw ParseError(file, line, field, "not a number: '" + std::string(tok) + "'");
  if (!std::isfinite(v)) count.add(line);
  return v;
}

inline gnss::System system_of(std::string_view tok, const std::string& file, std::size_t line) {
  int code = 0;
  if (!parse_int(tok, code)) throw ParseError(file, line, "system", "not an integer: '" + std::string(tok) + "'");
  switch (code) {
    case 1: return gnss::System::GPS;
    case 2: return gnss::System::SBAS;
    case 4: return gnss::System::GLONASS;
    case 8: return gnss::System::Galileo;
    case 16: return gnss::System::QZSS;
    case 32: return gnss::System::BeiDou;
    default:
      throw ParseError(file, line, "system",
                       "unknown satellite system " + std::to_string(code) + " (1 GPS, 2 SBAS, 4 GLONASS, 8 Galileo, 16 QZSS, 32 BeiDou)");
  }
}

/// Tokens of one record line (at most 16 kept; the count says 17 when there are more).
using SmartLocTokens = std::array<std::string_view, 16>;

/// "found N" of a field-count message ("more than 16" when the line had more tokens than kept).
inline std::string smartloc_found(std::size_t n) { return n > 16 ? std::string("more than 16") : std::to_string(n); }

/// The epoch of a pseudorange3 time stamp: the last epoch's if it is the same time, else a new one
/// (a time before the last epoch's is a ParseError).
inline void open_smartloc_epoch(SmartLocInput& in, const gnss::GpsTime& time, const std::string& name, std::size_t line) {
  if (!in.epochs.empty() && in.epochs.back().time == time) return;
  if (!in.epochs.empty() && time < in.epochs.back().time)
    throw ParseError(name, line, "time", "time stamp before the previous pseudorange3 record's (must be in time order)");
  SmartLocEpoch e;
  e.time = time;
  e.first = in.pseudoranges.size();
  e.line = line;
  in.epochs.push_back(e);
}

/// The file's last line has no terminator: it was cut while written, and what is left of its last
/// value would be read as a wrong number. The record is dropped, with the rest of the last epoch
/// when it is (the start of) a pseudorange3 record of that epoch's time (or of the start of it,
/// when the line ends inside the time); reported in in.report.truncation.
inline void drop_cut_last_line(SmartLocInput& in, const SmartLocTokens& tok, std::size_t n,
                               std::string_view last_epoch_time_token, const std::string& name, std::size_t line) {
  std::string what = "the file's last line has no line terminator (cut): that record";
  auto starts = [](std::string_view a, std::string_view prefix) { return a.substr(0, prefix.size()) == prefix; };
  const bool of_last_epoch = !in.epochs.empty() && starts("pseudorange3", tok[0]) &&
                             (n < 2 || (n == 2 ? starts(last_epoch_time_token, tok[1]) : tok[1] == last_epoch_time_token));
  if (of_last_epoch) {
    const std::size_t k = in.epochs.back().count;
    in.pseudoranges.resize(in.epochs.back().first);
    in.epochs.pop_back();
    what += " and the " + std::to_string(k) + " other pseudorange3 records of its epoch (t = " +
            std::string(last_epoch_time_token) + " s)";
  }
  in.report.truncation = make_truncation(name, line, what + " dropped");
}

/// The satellite of a pseudorange3 record from its id and system code. smartLoc writes GLONASS
/// 3xx; its RTKLIB re-processing writes RTKLIB's numbers (GLONASS 33..59 = R01..R27).
inline gnss::SatId smartloc_satellite(std::string_view id_tok, std::string_view sys_tok, const std::string& name,
                                      std::size_t line) {
  int id = 0;
  if (!parse_int(id_tok, id)) throw ParseError(name, line, "satellite id", "not an integer: '" + std::string(id_tok) + "'");
  gnss::SatId sat;
  sat.system = system_of(sys_tok, name, line);
  sat.prn = id;
  if (id > gnss::kMaxSatNumber[static_cast<int>(sat.system)]) {
    sat.prn = sat.system == gnss::System::GLONASS && id > 32 && id < 60 ? id - 32 : id % 100;
  }
  if (!sat.valid())
    throw ParseError(name, line, "satellite id",
                     "satellite number " + std::to_string(id) + " is not valid for " +
                         std::string(1, gnss::system_char(sat.system)));
  return sat;
}

/// The fields of a pseudorange3 record after its time, checked; `finite` is false when the
/// pseudorange, elevation or C/N0 is written "nan"/"inf" (counted in `rep`).
inline SmartLocPseudorange pseudorange3_fields(const SmartLocTokens& tok, const std::string& name, std::size_t line,
                                               SmartLocReport& rep, bool& finite) {
  SmartLocPseudorange p;
  p.line = line;
  p.pseudorange_m = number_or_count(tok[2], name, line, "pseudorange", rep.non_finite_pseudorange);
  finite = std::isfinite(p.pseudorange_m);
  p.variance_m2 = number(tok[3], name, line, "variance");
  if (!(p.variance_m2 > 0.0)) throw ParseError(name, line, "variance", "must be positive");
  p.satellite_ecef_m = Eigen::Vector3d(number(tok[4], name, line, "satellite x"), number(tok[5], name, line, "satellite y"),
                                       number(tok[6], name, line, "satellite z"));
  const double r = p.satellite_ecef_m.norm();
  if (!(r > 1.0e7 && r < 5.0e7))
    throw ParseError(name, line, "satellite x", "satellite position not at a GNSS orbit radius (10 000 .. 50 000 km)");
  p.sat = smartloc_satellite(tok[7], tok[8], name, line);
  p.elevation_deg = number_or_count(tok[9], name, line, "elevation", rep.non_finite_elevation);
  if (std::isfinite(p.elevation_deg) && !(std::fabs(p.elevation_deg) <= 90.0))
    throw ParseError(name, line, "elevation", "outside [-90, 90] deg");
  p.cn0_dbhz = number_or_count(tok[10], name, line, "cn0", rep.non_finite_cn0);
  if (std::isfinite(p.cn0_dbhz) && !(p.cn0_dbhz >= 0.0 && p.cn0_dbhz < 100.0))
    throw ParseError(name, line, "cn0", "outside [0, 100) dB-Hz");
  finite = finite && std::isfinite(p.elevation_deg) && std::isfinite(p.cn0_dbhz);
  return p;
}

/// A pseudorange3 record (n tokens): opens or extends its epoch; a record with a non-finite value
/// is counted and not stored (its epoch stays, with its other records).
inline void add_pseudorange3(SmartLocInput& in, const SmartLocTokens& tok, std::size_t n, const std::string& name,
                             std::size_t line, std::string_view& last_epoch_time_token) {
  SmartLocReport& rep = in.report;
  ++rep.pseudorange_records;
  if (n != 11)
    throw ParseError(name, line, n < 11 ? std::string("") : std::string("cn0"),
                     "pseudorange3 needs 11 fields (t, pseudorange, variance, x, y, z, id, system, elevation, C/N0), found " +
                         smartloc_found(n));
  const double t = number(tok[1], name, line, "time");
  bool finite = true;
  const SmartLocPseudorange p = pseudorange3_fields(tok, name, line, rep, finite);
  open_smartloc_epoch(in, smartloc_time(t, name, line), name, line);
  last_epoch_time_token = tok[1];
  if (!finite) {
    ++rep.skipped_non_finite_records;
    return;
  }
  in.pseudoranges.push_back(p);
  ++in.epochs.back().count;
}

/// An odom3 record (n tokens): time (in order), velocity, turn rate and their 6 variances.
inline void add_odom3(SmartLocInput& in, const SmartLocTokens& tok, std::size_t n, const std::string& name, std::size_t line) {
  ++in.report.odometry_records;
  if (n != 14)
    throw ParseError(name, line, "", "odom3 needs 14 fields (t, velocity x/y/z, turn rate x/y/z, 6 variances), found " +
                                         smartloc_found(n));
  SmartLocOdometry o;
  o.line = line;
  o.time = smartloc_time(number(tok[1], name, line, "time"), name, line);
  if (!in.odometry.empty() && o.time < in.odometry.back().time)
    throw ParseError(name, line, "time", "time stamp before the previous odom3 record's (must be in time order)");
  static const char* const kNames[12] = {"velocity x", "velocity y", "velocity z", "turn rate x", "turn rate y", "turn rate z",
                                         "var velocity x", "var velocity y", "var velocity z", "var turn rate x",
                                         "var turn rate y", "var turn rate z"};
  double v[12];
  for (int k = 0; k < 12; ++k) v[k] = number(tok[2 + k], name, line, kNames[k]);
  o.velocity_mps = Eigen::Vector3d(v[0], v[1], v[2]);
  o.turn_rate_radps = Eigen::Vector3d(v[3], v[4], v[5]);
  for (int k = 0; k < 6; ++k) o.variances[static_cast<std::size_t>(k)] = v[6 + k];
  in.odometry.push_back(o);
}

/// Odometry time stamps without pseudoranges become epochs without GNSS (merged in time order;
/// a repeated odometry time stamp gives one epoch).
inline void add_odometry_epochs(SmartLocInput& in) {
  std::vector<SmartLocEpoch> merged;
  merged.reserve(in.epochs.size());
  std::size_t k = 0;
  for (const SmartLocOdometry& o : in.odometry) {
    while (k < in.epochs.size() && in.epochs[k].time < o.time) merged.push_back(in.epochs[k++]);
    if (k < in.epochs.size() && in.epochs[k].time == o.time) continue;
    if (!merged.empty() && merged.back().time == o.time) continue;  // repeated odometry time stamp
    SmartLocEpoch e;
    e.time = o.time;
    e.first = k < in.epochs.size() ? in.epochs[k].first : in.pseudoranges.size();
    e.line = o.line;
    merged.push_back(e);
  }
  while (k < in.epochs.size()) merged.push_back(in.epochs[k++]);
  in.epochs = std::move(merged);
}

}  // namespace detail

/// Parses smartLoc input text already in memory (`name` is used in errors). Lines that are blank
/// or start with '#' are skipped.
inline SmartLocInput parse_smartloc_input(const std::string& name, std::string_view text) {
  SmartLocInput in;
  in.source = name;
  LineReader lines(text);
  TextLine l;
  detail::SmartLocTokens tok;
  const bool terminated = ends_with_line_terminator(text);
  std::string_view last_epoch_time_token;  // the time as written in the last stored epoch's records
  while (lines.next(l)) {
    const std::string_view s = trim(l.text);
    if (s.empty() || s.front() == '#') continue;
    const std::size_t n = detail::tokens(s, tok);
    if (!terminated && lines.position() >= lines.text().size()) {
      detail::drop_cut_last_line(in, tok, n, last_epoch_time_token, name, l.number);
      break;
    }
    if (tok[0] == "pseudorange3") {
      detail::add_pseudorange3(in, tok, n, name, l.number, last_epoch_time_token);
    } else if (tok[0] == "odom3") {
      detail::add_odom3(in, tok, n, name, l.number);
    } else {
      throw ParseError(name, l.number, "type",
                       "unknown record type '" + std::string(tok[0]) + "' (expected pseudorange3 or odom3" +
                           (tok[0] == "point3" ? "; point3 is ground truth: give this file as --truth)" : ")"));
    }
  }
  detail::add_odometry_epochs(in);
  return in;
}

/// Reads a smartLoc *_Input.txt file (decompressed).
inline SmartLocInput read_smartloc_input(const std::string& path) {
  return parse_smartloc_input(path, read_text_file(path));
}

/// The data set's measurements as the prepared epochs every method consumes, one per epoch, in
/// order, each with its single-point solution (status where there is none). The settings' masks,
/// weighting and outlier test apply; the atmosphere and the satellite clock are not modelled again
/// (the file's pseudoranges are already corrected): ionosphere and troposphere corrections are
/// switched off, and the broadcast-model variance terms (URA, iono/tropo model errors) are not
/// added because the file does not say which broadcast products it used. The receiver model is
/// |p^s - p_r| + Sagnac + c dt_r,sys (gnss/spp.hpp), the satellite positions being the file's.
/// Epochs without a single-point position keep elevations and sigmas computed at the nearest
/// earlier (else later) single-point position, so the factor graph can still use their measurements.
inline std::vector<gnss::SppEpochResult> prepare_smartloc_epochs(const SmartLocInput& in, gnss::SppSettings s) {
  s.ionosphere = gnss::IonosphereModel::None;
  s.troposphere = gnss::TroposphereModel::None;
  s.add_model_variance = false;
  std::vector<gnss::SppEpochResult> out(in.epochs.size());
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  std::array<double, gnss::kNumSystems> last_clock{};
  bool have_last = false;
  auto fill = [&](std::size_t i) {
    const SmartLocEpoch& e = in.epochs[i];
    std::vector<gnss::PreparedMeasurement>& m = out[i].measurements;
    m.clear();
    for (std::size_t k = e.first; k < e.first + e.count; ++k) {
      const SmartLocPseudorange& p = in.pseudoranges[k];
      if (!s.use_system[static_cast<int>(p.sat.system)]) continue;
      gnss::PreparedMeasurement pm;
      pm.sat = p.sat;
      pm.band = p.sat.system == gnss::System::GLONASS ? gnss::Band::G1 : gnss::Band::L1;
      pm.frequency_hz = gnss::band_frequency_hz(pm.band);
      pm.signal_index = k;
      pm.pseudorange_m = p.pseudorange_m;
      pm.satellite_clock_m = 0.0;
      pm.satellite.position_m = p.satellite_ecef_m;
      pm.ura_m = 0.0;
      pm.cn0_dbhz = p.cn0_dbhz;
      pm.elevation_rad = p.elevation_deg * gnss::kDegToRad;
      if (p.cn0_dbhz < s.mask.min_cn0_dbhz) pm.reject = gnss::MeasurementReject::LowCn0;
      m.push_back(pm);
    }
  };
  for (std::size_t i = 0; i < in.epochs.size(); ++i) {
    fill(i);
    gnss::SppEpochResult& r = out[i];
    r.epoch_index = i;
    r.time = in.epochs[i].time;
    gnss::solve_prepared_epoch(r, s, s.warm_start && have_last ? last : Eigen::Vector3d::Zero(),
                               s.warm_start && have_last ? &last_clock : nullptr);
    if (r.has_position()) {
      last = r.position_ecef_m;
      last_clock = r.clock_bias_m;
      have_last = true;
    }
  }
  // Elevation, mask and sigma of epochs without a position: at the nearest earlier (else later) fix.
  std::vector<std::ptrdiff_t> nearest(out.size(), -1);
  std::ptrdiff_t prev = -1;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].has_position()) prev = static_cast<std::ptrdiff_t>(i);
    nearest[i] = prev;
  }
  std::ptrdiff_t next = -1;
  for (std::size_t i = out.size(); i-- > 0;) {
    if (out[i].has_position()) next = static_cast<std::ptrdiff_t>(i);
    if (nearest[i] < 0) nearest[i] = next;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].has_position() || nearest[i] < 0) continue;
    gnss::update_corrections(out[i].measurements, out[i].time, out[static_cast<std::size_t>(nearest[i])].position_ecef_m, s);
  }
  return out;
}

}  // namespace canyon::io
