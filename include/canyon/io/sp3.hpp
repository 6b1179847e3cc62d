// SPDX-License-Identifier: MIT
#pragma once
/// \file sp3.hpp
/// SP3-c / SP3-d precise orbit reader and interpolator (used to check broadcast orbits and for tests).
/// Positions (km in the file) and clocks (microseconds) are stored per epoch and satellite in one
/// contiguous array; `interpolate` evaluates a Lagrange polynomial of order `order` (default 10,
/// i.e. 11 epochs of 5 or 15 min: interpolation error < 1 mm for GNSS orbits at 15 min spacing)
/// over a window centred on the epoch, and its analytic derivative for the velocity. Clocks are
/// interpolated linearly between the two neighbouring epochs (clocks are not smooth enough for
/// high-order polynomials). Positions refer to the satellite centre of mass in the file's frame
/// (IGS realisations of ITRF, within a few cm of WGS-84); epochs in the file's time system (GPS, GAL,
/// UTC, TAI, BDT), converted to GPST.

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

/// A precise satellite state.
struct PreciseState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double clock_bias_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN if the file has no clock there
};

class Sp3Orbit {
 public:
  char version = 'd';
  std::string coordinate_system;  ///< e.g. "IGS20", "IGb14"
  std::string time_system = "GPS";
  std::string agency;
  double interval_s = 0.0;

  const std::vector<gnss::GpsTime>& epochs() const noexcept { return epochs_; }
  const std::vector<gnss::SatId>& satellites() const noexcept { return sats_; }
  bool has(gnss::SatId s) const noexcept { return column(s) >= 0; }

  /// Tabulated position (m) at epoch index i; NaN if missing.
  Eigen::Vector3d position_at(std::size_t i, gnss::SatId s) const {
    const int c = column(s);
    if (c < 0) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return pos_[i * sats_.size() + static_cast<std::size_t>(c)];
  }
  double clock_at(std::size_t i, gnss::SatId s) const {
    const int c = column(s);
    return c < 0 ? std::numeric_limits<double>::quiet_NaN() : clk_[i * sats_.size() + static_cast<std::size_t>(c)];
  }

  /// Interpolated state at t; nothing outside the tabulated span or if a needed epoch is missing.
  std::optional<PreciseState> interpolate(gnss::SatId s, const gnss::GpsTime& t, int order = 10) const {
    const int c = column(s);
    const std::size_t n = epochs_.size();
    if (c < 0 || n < 2) return std::nullopt;
    if (t < epochs_.front() || t > epochs_.back()) return std::nullopt;
    const std::size_t m = static_cast<std::size_t>(order + 1 < static_cast<int>(n) ? order + 1 : static_cast<int>(n));
    // Index of the last epoch <= t.
    std::size_t k = 0;
    {
      std::size_t lo = 0, hi = n - 1;
      while (lo < hi) {
        const std::size_t mid = (lo + hi + 1) / 2;
        if (epochs_[mid] <= t) lo = mid; else hi = mid - 1;
      }
      k = lo;
    }
    std::ptrdiff_t start = static_cast<std::ptrdiff_t>(k) - static_cast<std::ptrdiff_t>((m - 1) / 2);
    if (start < 0) start = 0;
    if (static_cast<std::size_t>(start) + m > n) start = static_cast<std::ptrdiff_t>(n - m);
    PreciseState out;
    out.position_m.setZero();
    out.velocity_mps.setZero();
    double x[32];
    for (std::size_t j = 0; j < m; ++j) x[j] = epochs_[static_cast<std::size_t>(start) + j] - t;
    for (std::size_t j = 0; j < m; ++j) {
      const Eigen::Vector3d& p = pos_[(static_cast<std::size_t>(start) + j) * sats_.size() + static_cast<std::size_t>(c)];
      if (!std::isfinite(p.x())) return std::nullopt;
      // Lagrange basis L_j(0) and its derivative L_j'(0) (nodes x relative to t).
      double lj = 1.0, dlj = 0.0;
      for (std::size_t i = 0; i < m; ++i) {
        if (i == j) continue;
        const double denom = x[j] - x[i];
        dlj = dlj * (-x[i]) / denom + lj / denom;
        lj *= -x[i] / denom;
      }
      out.position_m += lj * p;
      out.velocity_mps += dlj * p;
    }
    // Clock: linear between neighbours.
    const std::size_t k1 = k + 1 < n ? k + 1 : k;
    const double c0 = clk_[k * sats_.size() + static_cast<std::size_t>(c)];
    const double c1 = clk_[k1 * sats_.size() + static_cast<std::size_t>(c)];
    if (k1 == k) {
      out.clock_bias_s = c0;
    } else {
      const double w = (t - epochs_[k]) / (epochs_[k1] - epochs_[k]);
      out.clock_bias_s = c0 + w * (c1 - c0);
    }
    return out;
  }

  /// Parses SP3 text; `name` is used in error messages.
  static Sp3Orbit parse(std::string_view text, const std::string& name);
  static Sp3Orbit read(const std::string& path) {
    const TextFile f = TextFile::read(path);
    return parse(f.text(), f.name());
  }

 private:
  /// The SP3 header up to the first epoch line (left unread in `r`): version line, ## interval,
  /// + satellite list, %c time system; then the columns of the valid listed satellites, storage
  /// reserved for the announced epochs.
  void read_header(LineReader& r, const std::string& name);
  /// Satellite ids of one "+ " header line into `header_sats` (the count of the list is read from
  /// the first such line; blank and zero ids skipped, at most the count kept).
  static void read_satellite_list_line(std::string_view s, std::size_t line, const std::string& name, int& declared_sats,
                                       std::size_t& sat_lines, std::vector<gnss::SatId>& header_sats);
  /// An epoch line "*  yyyy mm dd hh mm ss.ssssssss" in the file's time system: a new row of NaN.
  void add_epoch(std::string_view s, std::size_t line, const std::string& name);
  /// A "P" record of the last epoch: position (km -> m; 0 0 0 or blank = missing) and clock
  /// (us -> s; 999999 or blank = missing). Satellites not in the header list are ignored.
  void add_position(std::string_view s, std::size_t line, const std::string& name);

  int column(gnss::SatId s) const noexcept {
    const int d = gnss::dense_index(s);
    return d < 0 ? -1 : col_of_slot_[static_cast<std::size_t>(d)];
  }
  std::vector<gnss::GpsTime> epochs_;
  std::vector<gnss::SatId> sats_;
  std::vector<int> col_of_slot_ = std::vector<int>(gnss::kNumSatSlots, -1);
  std::vector<Eigen::Vector3d> pos_;  // [epoch][sat]
  std::vector<double> clk_;           // [epoch][sat], s
};

namespace detail {

/// A fixed-column SP3 number; blank -> NaN, anything else that is not a number a ParseError.
inline double sp3_number(std::string_view s, std::size_t pos, std::size_t len, const char* field, const std::string& name,
                         std::size_t line) {
  std::string_view f = trim(column_slice(s, pos, len));
  double v = 0.0;
  if (f.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!parse_double(f, v)) throw ParseError(name, line, field, "not a number: '" + std::string(f) + "'");
  return v;
}

}  // namespace detail

inline void Sp3Orbit::read_satellite_list_line(std::string_view s, std::size_t line, const std::string& name, int& declared_sats,
                                               std::size_t& sat_lines, std::vector<gnss::SatId>& header_sats) {
  if (sat_lines == 0 || declared_sats < 0) {
    const double n = detail::sp3_number(s, 3, 3, "number of satellites", name, line);
    if (!std::isfinite(n) || n < 0) throw ParseError(name, line, "number of satellites", "missing");
    if (declared_sats < 0) declared_sats = static_cast<int>(n);
  }
  ++sat_lines;
  for (int k = 0; k < 17; ++k) {
    if (static_cast<int>(header_sats.size()) >= declared_sats) break;
    const std::string_view id = column_slice(s, 9 + 3 * static_cast<std::size_t>(k), 3);
    if (trim(id).empty() || trim(id) == "0" || trim(id) == "00") continue;
    const auto sat = gnss::parse_sat_id(id, gnss::System::GPS);  // SP3-a: blank system = GPS
    header_sats.push_back(sat.value_or(gnss::SatId{gnss::System::GPS, 0}));
  }
}

inline void Sp3Orbit::read_header(LineReader& r, const std::string& name) {
  TextLine l;
  if (!r.next(l) || l.text.size() < 2 || l.text[0] != '#') throw ParseError(name, 1, "version", "not an SP3 file");
  version = l.text[1];
  if (version != 'c' && version != 'd' && version != 'b' && version != 'a') {
    throw ParseError(name, 1, "version", std::string("unsupported SP3 version '") + version + "'");
  }
  coordinate_system = std::string(trim(column_slice(l.text, 46, 5)));
  agency = std::string(trim(column_slice(l.text, 56, 4)));
  int declared_sats = -1;
  std::vector<gnss::SatId> header_sats;
  std::size_t sat_lines = 0;
  bool time_system_seen = false;
  const double ne = detail::sp3_number(l.text, 32, 7, "number of epochs", name, l.number);
  const std::size_t expected_epochs = std::isfinite(ne) && ne > 0 ? static_cast<std::size_t>(ne) : 0;
  while (r.next(l)) {
    const std::string_view s = l.text;
    if (s.rfind("##", 0) == 0) {
      interval_s = detail::sp3_number(s, 24, 14, "epoch interval", name, l.number);
    } else if (s.rfind("+ ", 0) == 0 && s.rfind("++", 0) != 0) {
      read_satellite_list_line(s, l.number, name, declared_sats, sat_lines, header_sats);
    } else if (s.rfind("%c", 0) == 0 && !time_system_seen) {
      time_system = std::string(trim(column_slice(s, 9, 3)));
      if (time_system.empty() || time_system == "ccc") time_system = "GPS";
      time_system_seen = true;
    } else if (s.rfind("*", 0) == 0) {
      r.unread(l);
      break;
    }
  }
  // Columns: only valid satellites.
  for (const gnss::SatId& sat : header_sats) {
    if (sat.valid() && col_of_slot_[static_cast<std::size_t>(gnss::dense_index(sat))] < 0) {
      col_of_slot_[static_cast<std::size_t>(gnss::dense_index(sat))] = static_cast<int>(sats_.size());
      sats_.push_back(sat);
    }
  }
  epochs_.reserve(expected_epochs);
  pos_.reserve(expected_epochs * sats_.size());
  clk_.reserve(expected_epochs * sats_.size());
}

inline void Sp3Orbit::add_epoch(std::string_view s, std::size_t line, const std::string& name) {
  using gnss::TimeScale;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int y = static_cast<int>(detail::sp3_number(s, 3, 4, "epoch year", name, line));
  const int mo = static_cast<int>(detail::sp3_number(s, 8, 2, "epoch month", name, line));
  const int d = static_cast<int>(detail::sp3_number(s, 11, 2, "epoch day", name, line));
  const int h = static_cast<int>(detail::sp3_number(s, 14, 2, "epoch hour", name, line));
  const int mi = static_cast<int>(detail::sp3_number(s, 17, 2, "epoch minute", name, line));
  const double sec = detail::sp3_number(s, 20, 11, "epoch second", name, line);
  TimeScale scale = TimeScale::GPST;
  if (time_system == "UTC") scale = TimeScale::UTC;
  else if (time_system == "BDT") scale = TimeScale::BDT;
  else if (time_system == "GLO") scale = TimeScale::GLONASST;
  gnss::GpsTime t = gnss::GpsTime::from_calendar(y, mo, d, h, mi, sec, scale);
  if (time_system == "TAI") t -= 19.0;  // GPST = TAI - 19 s
  epochs_.push_back(t);
  pos_.resize(epochs_.size() * sats_.size(), Eigen::Vector3d::Constant(nan));
  clk_.resize(epochs_.size() * sats_.size(), nan);
}

inline void Sp3Orbit::add_position(std::string_view s, std::size_t line, const std::string& name) {
  if (epochs_.empty()) throw ParseError(name, line, "P record", "position before the first epoch");
  const auto sat = gnss::parse_sat_id(column_slice(s, 1, 3), gnss::System::GPS);
  if (!sat) return;
  const int c = column(*sat);
  if (c < 0) return;  // not in the header list: ignored
  const double x = detail::sp3_number(s, 4, 14, "x", name, line), yv = detail::sp3_number(s, 18, 14, "y", name, line),
               z = detail::sp3_number(s, 32, 14, "z", name, line);
  const double ck = detail::sp3_number(s, 46, 14, "clock", name, line);
  const std::size_t idx = (epochs_.size() - 1) * sats_.size() + static_cast<std::size_t>(c);
  if (std::isfinite(x) && std::isfinite(yv) && std::isfinite(z) && !(x == 0.0 && yv == 0.0 && z == 0.0)) {
    pos_[idx] = Eigen::Vector3d(x, yv, z) * 1e3;
  }
  if (std::isfinite(ck) && ck < 999999.0) clk_[idx] = ck * 1e-6;
}

inline Sp3Orbit Sp3Orbit::parse(std::string_view text, const std::string& name) {
  Sp3Orbit o;
  LineReader r(text);
  o.read_header(r, name);
  TextLine l;
  while (r.next(l)) {
    const std::string_view s = l.text;
    if (s.empty()) continue;
    if (s.rfind("EOF", 0) == 0) break;
    if (s[0] == '*') o.add_epoch(s, l.number, name);
    else if (s[0] == 'P') o.add_position(s, l.number, name);
    // 'V' (velocity) and 'E' (correlation) records are not needed: velocity comes from the interpolant.
  }
  return o;
}

}  // namespace canyon::io
