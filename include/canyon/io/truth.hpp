// SPDX-License-Identifier: MIT
#pragma once
/// \file truth.hpp
/// Reference trajectories ("ground truth") for evaluation: one `TruthTrack` type and its readers for
/// GSDC 2021 `ground_truth.csv` (millisSinceGpsEpoch, latDeg, lngDeg, heightAboveWgs84EllipsoidM,
/// speedMps, courseDegree), GSDC 2022/2023 `ground_truth.csv` (MessageType=Fix, Provider=GT,
/// LatitudeDegrees, LongitudeDegrees, AltitudeMeters, SpeedMps, BearingDegrees, UnixTimeMillis) and
/// canyon's plain CSV (gps_time_s, lat_deg, lon_deg, height_m [, vel_e_mps, vel_n_mps, vel_u_mps]; also
/// gps_week + tow_s or unix_time_ms for the time and ecef_x_m/y/z for the position),
/// the smartLoc data set's `point3` ECEF lines (io/smartloc.hpp), plus a writer of the plain CSV.
/// `read_truth` picks the reader from the header.
///
/// Heights are WGS-84 ellipsoidal (GSDC documents AltitudeMeters of its truth as ellipsoidal height).
/// A blank height (GSDC 2022 has such rows) stays NaN and `ecef_m` is then NaN too: a horizontal-only
/// truth point.

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/util/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace canyon::io {

/// One reference point.
struct TruthPoint {
  gnss::GpsTime time{};
  double lat_deg = std::numeric_limits<double>::quiet_NaN();
  double lon_deg = std::numeric_limits<double>::quiet_NaN();
  double height_m = std::numeric_limits<double>::quiet_NaN();  ///< WGS-84 ellipsoidal
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Velocity east/north/up (m/s); NaN components where the source has none (GSDC: horizontal only,
  /// from speed and course).
  Eigen::Vector3d vel_enu_mps = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::size_t line = 0;  ///< source line
};

/// A reference trajectory in file order (readers do not sort; `is_sorted()` tells).
struct TruthTrack {
  std::vector<TruthPoint> points;
  std::string source;  ///< file read
  std::string format;  ///< "gsdc2021", "gsdc2022", "canyon"

  std::size_t size() const noexcept { return points.size(); }
  bool empty() const noexcept { return points.empty(); }
  bool is_sorted() const {
    for (std::size_t i = 1; i < points.size(); ++i)
      if (points[i].time < points[i - 1].time) return false;
    return true;
  }

  /// Truth at time `t` by linear interpolation between the two neighbouring points (ECEF and
  /// geodetic interpolated separately; velocity from the neighbours), nullopt if `t` lies outside
  /// the track or the neighbours are more than `max_gap_s` apart. Precondition: is_sorted().
  /// Exact points are returned unchanged. Linear interpolation of a 1 Hz pedestrian/vehicle track
  /// errs by a*dt^2/8: < 1 cm for accelerations < 0.08 m/s^2 over 1 s.
  std::optional<TruthPoint> interpolate(const gnss::GpsTime& t, double max_gap_s = 1.5) const {
    if (points.empty() || t < points.front().time || t > points.back().time) return std::nullopt;
    const auto it = std::lower_bound(points.begin(), points.end(), t,
                                     [](const TruthPoint& p, const gnss::GpsTime& x) { return p.time < x; });
    if (it->time == t) return *it;
    const TruthPoint& b = *it;
    const TruthPoint& a = *(it - 1);
    const double span = b.time - a.time;
    if (!(span > 0.0) || span > max_gap_s) return std::nullopt;
    const double w = (t - a.time) / span;
    TruthPoint p;
    p.time = t;
    p.lat_deg = a.lat_deg + w * (b.lat_deg - a.lat_deg);
    p.lon_deg = a.lon_deg + w * (b.lon_deg - a.lon_deg);  // tracks do not cross the antimeridian within a second
    p.height_m = a.height_m + w * (b.height_m - a.height_m);
    p.ecef_m = a.ecef_m + w * (b.ecef_m - a.ecef_m);
    p.vel_enu_mps = a.vel_enu_mps + w * (b.vel_enu_mps - a.vel_enu_mps);
    p.line = w < 0.5 ? a.line : b.line;
    return p;
  }
};

namespace detail {

inline void finish_truth_point(TruthPoint& p, double speed_mps = std::numeric_limits<double>::quiet_NaN(),
                               double course_deg = std::numeric_limits<double>::quiet_NaN()) {
  if (std::isfinite(p.lat_deg) && std::isfinite(p.lon_deg) && std::isfinite(p.height_m))
    p.ecef_m = gnss::geodetic_to_ecef(gnss::Geodetic{p.lat_deg * gnss::kDegToRad, p.lon_deg * gnss::kDegToRad, p.height_m});
  if (std::isfinite(speed_mps) && std::isfinite(course_deg)) {
    const double c = course_deg * gnss::kDegToRad;  // clockwise from north
    p.vel_enu_mps = Eigen::Vector3d(speed_mps * std::sin(c), speed_mps * std::cos(c),
                                    std::numeric_limits<double>::quiet_NaN());
  }
}

inline void check_lat_lon(const CsvReader& csv, std::size_t c_lat, std::size_t c_lon, const TruthPoint& p) {
  if (!(std::fabs(p.lat_deg) <= 90.0)) csv.bad(c_lat, "latitude outside [-90, 90] deg");
  if (!(std::fabs(p.lon_deg) <= 360.0)) csv.bad(c_lon, "longitude outside [-360, 360] deg");
}

}  // namespace detail

namespace detail {
/// Column names of a truth CSV with one geodetic fix per row (the GSDC formats).
struct GeodeticTruthColumns {
  const char* time;
  const char* lat_deg;
  const char* lon_deg;
  const char* height_m;
  const char* speed_mps;   ///< optional column
  const char* course_deg;  ///< optional column
};
/// Reads every row of a geodetic truth CSV; `time_of(ms)` turns the time column's milliseconds into GPS time.
template <class TimeOfMs>
TruthTrack read_geodetic_truth(CsvReader& csv, const char* format, const GeodeticTruthColumns& names,
                               TimeOfMs time_of) {
  TruthTrack t;
  t.source = csv.file();
  t.format = format;
  const auto c_t = csv.column(names.time), c_lat = csv.column(names.lat_deg), c_lon = csv.column(names.lon_deg),
             c_h = csv.column(names.height_m);
  const auto c_v = csv.find_column(names.speed_mps), c_c = csv.find_column(names.course_deg);
  while (csv.next()) {
    TruthPoint p;
    p.line = csv.line();
    p.time = time_of(csv.timestamp_ms(c_t));
    p.lat_deg = csv.required_number(c_lat);
    p.lon_deg = csv.required_number(c_lon);
    p.height_m = csv.number(c_h);
    check_lat_lon(csv, c_lat, c_lon, p);
    finish_truth_point(p, c_v ? csv.number(*c_v) : NAN, c_c ? csv.number(*c_c) : NAN);
    t.points.push_back(p);
  }
  return t;
}
}  // namespace detail

/// GSDC 2021 ground_truth.csv (millisSinceGpsEpoch is GPS time in ms).
inline TruthTrack read_gsdc2021_truth(CsvReader& csv) {
  return detail::read_geodetic_truth(
      csv, "gsdc2021",
      {"millisSinceGpsEpoch", "latDeg", "lngDeg", "heightAboveWgs84EllipsoidM", "speedMps", "courseDegree"},
      [](std::int64_t ms) { return gnss::GpsTime::from_gps_nanos(ms * 1000000); });
}

/// GSDC 2022/2023 ground_truth.csv (Fix rows; UnixTimeMillis is UTC).
inline TruthTrack read_gsdc2022_truth(CsvReader& csv) {
  return detail::read_geodetic_truth(
      csv, "gsdc2022",
      {"UnixTimeMillis", "LatitudeDegrees", "LongitudeDegrees", "AltitudeMeters", "SpeedMps", "BearingDegrees"},
      [](std::int64_t ms) { return gnss::GpsTime::from_unix_ms(ms); });
}

/// canyon's plain truth CSV. Time: `gps_time_s` (continuous GPS seconds since 1980-01-06, read
/// without loss: whole and fractional parts apart), or `gps_week` + `tow_s`, or `unix_time_ms` (UTC).
/// Position: `lat_deg`, `lon_deg`, `height_m` (WGS-84 ellipsoidal), or `ecef_x_m`, `ecef_y_m`,
/// `ecef_z_m` (WGS-84 ECEF; geodetic computed). Optional velocity `vel_e_mps`, `vel_n_mps`, `vel_u_mps`.
inline TruthTrack read_canyon_truth(CsvReader& csv) {
  TruthTrack t;
  t.source = csv.file();
  t.format = "canyon";
  const auto c_t = csv.find_column("gps_time_s"), c_w = csv.find_column("gps_week"), c_tow = csv.find_column("tow_s"),
             c_unix = csv.find_column("unix_time_ms");
  if (!c_t && !(c_w && c_tow) && !c_unix)
    throw ParseError(csv.file(), csv.header_line(), "gps_time_s", "missing column (or gps_week + tow_s, or unix_time_ms)");
  const auto c_lat = csv.find_column("lat_deg"), c_lon = csv.find_column("lon_deg"), c_h = csv.find_column("height_m");
  const auto c_x = csv.find_column("ecef_x_m"), c_y = csv.find_column("ecef_y_m"), c_z = csv.find_column("ecef_z_m");
  const bool geo = c_lat && c_lon;
  if (!geo && !(c_x && c_y && c_z))
    throw ParseError(csv.file(), csv.header_line(), "lat_deg", "missing column (or ecef_x_m, ecef_y_m, ecef_z_m)");
  const auto c_ve = csv.find_column("vel_e_mps"), c_vn = csv.find_column("vel_n_mps"), c_vu = csv.find_column("vel_u_mps");
  while (csv.next()) {
    TruthPoint p;
    p.line = csv.line();
    if (c_t) {
      // Split the text at the decimal point so whole seconds stay exact (a double holds ~0.1 us here).
      std::string_view s = trim(csv.str(*c_t));
      const std::size_t dot = s.find('.');
      std::int64_t whole = 0;
      double frac = 0;
      if (!parse_int64(s.substr(0, dot), whole) || whole < 0 || whole > kMaxTimestampMs)
        csv.bad(*c_t, "not a GPS time in seconds (0 .. 5e12)");
      if (dot != std::string_view::npos && dot + 1 < s.size()) {
        if (!parse_double("0" + std::string(s.substr(dot)), frac)) csv.bad(*c_t, "not a time in seconds");
        if (!s.empty() && s[0] == '-') frac = -frac;
      }
      p.time = gnss::GpsTime::from_seconds(whole, frac);
    } else if (c_w && c_tow) {
      const std::int64_t week = csv.integer(*c_w);
      const double tow = csv.required_number(*c_tow);
      if (week < 0 || week > 10000) csv.bad(*c_w, "GPS week outside 0..10000");
      if (!(tow >= 0.0 && tow < 604800.0)) csv.bad(*c_tow, "time of week outside [0, 604800) s");
      p.time = gnss::GpsTime::from_week_tow(static_cast<int>(week), tow);
    } else {
      p.time = gnss::GpsTime::from_unix_ms(csv.timestamp_ms(*c_unix));
    }
    if (geo) {
      p.lat_deg = csv.required_number(*c_lat);
      p.lon_deg = csv.required_number(*c_lon);
      p.height_m = c_h ? csv.number(*c_h) : NAN;
      detail::check_lat_lon(csv, *c_lat, *c_lon, p);
      detail::finish_truth_point(p);
    } else {
      p.ecef_m = Eigen::Vector3d(csv.required_number(*c_x), csv.required_number(*c_y), csv.required_number(*c_z));
      if (p.ecef_m.norm() < 6.0e6 || p.ecef_m.norm() > 7.0e6) csv.bad(*c_x, "ECEF position not near the Earth's surface");
      const gnss::Geodetic g = gnss::ecef_to_geodetic(p.ecef_m);
      p.lat_deg = g.lat_rad * gnss::kRadToDeg;
      p.lon_deg = g.lon_rad * gnss::kRadToDeg;
      p.height_m = g.height_m;
    }
    if (c_ve && c_vn) p.vel_enu_mps = Eigen::Vector3d(csv.number(*c_ve), csv.number(*c_vn), c_vu ? csv.number(*c_vu) : NAN);
    t.points.push_back(p);
  }
  return t;
}

/// The GPS time canyon gives a smartLoc time stamp (seconds since the start of the recording; the
/// files carry no date): `t_s` seconds after the GPS epoch. Input and truth use this one mapping.
inline gnss::GpsTime smartloc_time(double t_s, const std::string& file, std::size_t line) {
  if (!(t_s >= 0.0 && t_s < 1.0e9)) throw ParseError(file, line, "time", "time stamp outside [0, 1e9) s");
  return gnss::GpsTime::from_seconds_double(t_s);
}

/// smartLoc ground truth (`*_GT.txt`, io/smartloc.hpp): lines `point3 t x y z c11 .. c33`, ECEF in
/// metres, time in seconds since the start of the recording (`smartloc_time`). Blank and `#` lines
/// are skipped; anything else is a ParseError naming file, line and field.
inline TruthTrack parse_smartloc_truth(const std::string& name, std::string_view text) {
  TruthTrack t;
  t.source = name;
  t.format = "smartloc";
  LineReader lines(text);
  TextLine l;
  while (lines.next(l)) {
    std::string_view s = trim(l.text);
    if (s.empty() || s.front() == '#') continue;
    std::string_view tok[15];
    std::size_t n = 0;
    while (!s.empty() && n < 15) {
      std::size_t e = 0;
      while (e < s.size() && s[e] != ' ' && s[e] != '\t') ++e;
      tok[n++] = s.substr(0, e);
      s = trim(s.substr(e));
    }
    if (tok[0] != "point3") throw ParseError(name, l.number, "type", "expected a point3 record, found '" + std::string(tok[0]) + "'");
    if (n != 14 || !s.empty())
      throw ParseError(name, l.number, "", "point3 needs 14 fields (t, x, y, z, 9 covariance terms)");
    static const char* const kField[4] = {"time", "x", "y", "z"};
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!parse_double(tok[1 + k], v[k]) || !std::isfinite(v[k]))
        throw ParseError(name, l.number, kField[k], "not a finite number: '" + std::string(tok[1 + k]) + "'");
    TruthPoint p;
    p.line = l.number;
    p.time = smartloc_time(v[0], name, l.number);
    p.ecef_m = Eigen::Vector3d(v[1], v[2], v[3]);
    if (p.ecef_m.norm() < 6.0e6 || p.ecef_m.norm() > 7.0e6)
      throw ParseError(name, l.number, "x", "ECEF position not near the Earth's surface");
    const gnss::Geodetic g = gnss::ecef_to_geodetic(p.ecef_m);
    p.lat_deg = g.lat_rad * gnss::kRadToDeg;
    p.lon_deg = g.lon_rad * gnss::kRadToDeg;
    p.height_m = g.height_m;
    t.points.push_back(p);
  }
  return t;
}

/// True if `text` (a file's contents, or its first bytes) starts, after blanks and a BOM, with a
/// smartLoc `point3` record.
inline bool starts_with_point3(std::string_view text) {
  const std::string_view s = trim(strip_bom(text.substr(0, 64)));
  return s.substr(0, 7) == "point3 " || s.substr(0, 7) == "point3\t";
}
/// True if the file's first non-blank text is a smartLoc `point3` record.
inline bool is_smartloc_truth(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  char buf[64];
  const std::size_t n = std::fread(buf, 1, sizeof buf, f);
  std::fclose(f);
  return starts_with_point3(std::string_view(buf, n));
}

/// Reads a truth file of any of the formats above, chosen by its header; ParseError if none fits.
inline TruthTrack read_truth(CsvReader& csv) {
  if (csv.has_column("millisSinceGpsEpoch") && csv.has_column("latDeg")) return read_gsdc2021_truth(csv);
  if (csv.has_column("UnixTimeMillis") && csv.has_column("LatitudeDegrees")) return read_gsdc2022_truth(csv);
  if (csv.has_column("gps_time_s") || csv.has_column("tow_s") || csv.has_column("unix_time_ms"))
    return read_canyon_truth(csv);
  throw ParseError(csv.file(), csv.header_line(), "",
                   "not a known truth format (expected GSDC 2021/2022 ground_truth.csv or gps_time_s,lat_deg,lon_deg,height_m)");
}
/// The same from a file's text (`name` is what errors call it), e.g. text decompressed first.
inline TruthTrack read_truth_text(const std::string& name, std::string text) {
  if (starts_with_point3(text)) return parse_smartloc_truth(name, text);
  CsvReader csv(name, std::move(text));
  return read_truth(csv);
}
inline TruthTrack read_truth(const std::string& path) {
  if (is_smartloc_truth(path)) return parse_smartloc_truth(path, read_text_file(path));
  CsvReader csv = CsvReader::open(path);
  return read_truth(csv);
}

/// Writes canyon's plain truth CSV (time with 9 decimals: GPS seconds to the nanosecond; degrees with
/// 10 decimals: ~0.01 mm; height and velocity with 4 decimals).
inline void write_canyon_truth(const std::string& path, const TruthTrack& t) {
  CsvWriter w(path, {{"gps_time_s", -1}, {"lat_deg", 10}, {"lon_deg", 10}, {"height_m", 4},
                     {"vel_e_mps", 4}, {"vel_n_mps", 4}, {"vel_u_mps", 4}});
  for (const auto& p : t.points) {
    // Exact text of whole + frac seconds (whole part as an integer).
    char buf[48];
    std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(p.time.whole_s()),
                  static_cast<long long>(std::llround(p.time.frac_s() * 1e9) >= 1000000000 ? 999999999
                                                                                            : std::llround(p.time.frac_s() * 1e9)));
    w.add(std::string_view(buf)).add(p.lat_deg).add(p.lon_deg).add(p.height_m);
    w.add(p.vel_enu_mps.x()).add(p.vel_enu_mps.y()).add(p.vel_enu_mps.z());
    w.end_row();
  }
}

}  // namespace canyon::io
