// SPDX-License-Identifier: MIT
#pragma once
/// \file html_report.hpp
/// The report of `canyon compare` / `canyon report DIR`: one self-contained HTML page
/// (`DIR/report.html`) drawn from the result directory that `canyon compare --out DIR` writes.
///
/// Layout read (exactly):
///   - `DIR/summary.csv` (required): `method,rmse_m,mean_m,std_m,max_m,availability,improvement_rmse_pct`
///     (further columns, such as `epochs_suspect`, are ignored)
///   - `DIR/tracks/<METHOD>.csv` (at least one): `gps_week,gps_tow,lat_deg,lon_deg,num_sats,status`
///     are read (other columns of the layout are allowed and ignored), `error_h_m` used when present;
///     `status` is `ok`, `motion_only`, `suspect` (a position failing an integrity check,
///     methods/integrity.hpp; drawn like the others) or `no_solution`.
///   - `DIR/truth.csv` (optional): `gps_tow,lat_deg,lon_deg,height_m`
///   - `DIR/residuals/<METHOD>.csv` (optional): `kind,value`, kind `pseudorange_m` or `doppler_mps`
///   - `DIR/run.json` (optional): shown verbatim (HTML-escaped) in a details section.
///   - `DIR/pdr_calibration/<METHOD>.csv` (optional, FGO-PDR methods): `tow_begin_s,tow_end_s,stride_scale,
///     stride_scale_sigma,heading_offset_deg,heading_offset_sigma_deg` (methods/solution_io.hpp), drawn as
///     the stride scale and heading offset against time with their ±1σ bands.
///
/// The page (paper Section IV: Figs. 6/9 trajectories on OpenStreetMap, Figs. 7/10 horizontal error,
/// Figs. 8/11 satellites, Fig. 14 residual histograms, Tables 2-5 statistics): tracks on a map drawn in
/// SVG over optional raster tiles (loaded only when `navigator.onLine`, failures hidden, so the tracks
/// show offline), horizontal error against time, satellites per epoch, residual histograms, the
/// statistics table, a legend with a toggle per method. Everything inline: no external script, style
/// or font; the data are embedded as JSON. The page's own script counts script errors into
/// `<body data-js-errors="N">` and sets `data-report-ready="1"` when it has drawn everything.
///
/// \code
///   canyon::report::write_html_report("out/campus");   // writes out/campus/report.html
/// \endcode

#include <canyon/io/csv.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace canyon::report {

/// How the page is made.
struct ReportOptions {
  /// Page title; empty: "canyon compare: <directory name>".
  std::string title;
  /// File written inside the result directory.
  std::string output_file = "report.html";
  /// Fetch raster map tiles (only when the browser says it is online; failures are hidden).
  bool map_tiles = true;
  /// Tile URL template ({z}/{x}/{y}); OpenStreetMap's standard tiles by default (their usage policy
  /// applies: light interactive use, attribution shown).
  std::string tile_url = "https://tile.openstreetmap.org/{z}/{x}/{y}.png";
  std::string tile_attribution = "\xC2\xA9 OpenStreetMap contributors";
  /// Bins of each residual histogram (paper Fig. 14).
  int histogram_bins = 60;
  /// The histogram range is symmetric about zero and covers this fraction of all residuals of a kind
  /// (pooled over methods), rounded up to a 1-1.5-2-2.5-3-4-5-6-8 step; the rest is counted as outside.
  double histogram_coverage = 0.95;
  /// Truth is interpolated linearly between two samples at most this far apart (s); an epoch with no
  /// truth sample within reach has no error.
  double truth_max_gap_s = 2.0;
  /// run.json larger than this is cut (the page says so).
  std::size_t max_run_json_bytes = std::size_t{1} << 20;
};

/// The methods in the paper's order (Tables 2-5) with the two baselines first.
inline const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names{"WLS",        "PDR",         "FGO",        "EKF-PDR",
                                              "FGO-CV",     "FGO-CV-SMM",  "FGO-PDR",    "FGO-PDR-SMM",
                                              "FGO-PDR-CV", "FGO-PDR-CV-SMM"};
  return names;
}

/// The paper's colours (Figs. 6, 7, 9, 10: FGO red, EKF-PDR green, FGO-CV light pink, FGO-CV-SMM pink,
/// FGO-PDR light orange, FGO-PDR-SMM orange, FGO-PDR-CV light blue, FGO-PDR-CV-SMM blue); truth black;
/// the baselines WLS grey and PDR brown (our choice). Unknown names: dark grey.
inline std::string method_colour(std::string_view method) {
  static const std::array<std::pair<std::string_view, std::string_view>, 11> colours{{
      {"WLS", "#8c8c8c"},        {"PDR", "#8c564b"},         {"FGO", "#d62728"},
      {"EKF-PDR", "#2ca02c"},    {"FGO-CV", "#f7a8c8"},      {"FGO-CV-SMM", "#e7298a"},
      {"FGO-PDR", "#fdbf6f"},    {"FGO-PDR-SMM", "#ff7f00"}, {"FGO-PDR-CV", "#74b9e8"},
      {"FGO-PDR-CV-SMM", "#1f3fd1"}, {"truth", "#000000"}}};
  for (const auto& [name, colour] : colours)
    if (name == method) return std::string(colour);
  return "#444444";
}

/// Solution status of one epoch of a track.
enum class EpochStatus { ok, motion_only, no_solution, suspect };

/// One epoch of a method's track (what the page uses of it).
struct TrackEpoch {
  int gps_week = 0;
  double gps_tow_s = 0;
  double lat_deg = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no position
  double lon_deg = std::numeric_limits<double>::quiet_NaN();
  double num_sats = std::numeric_limits<double>::quiet_NaN();
  double error_h_m = std::numeric_limits<double>::quiet_NaN();  ///< from the file or against truth
  EpochStatus status = EpochStatus::no_solution;
};

/// One method's track file.
struct MethodTrack {
  std::string method;
  std::vector<TrackEpoch> epochs;
  /// Where error_h_m came from: "file" (error_h_m column), "truth" (computed), or "" (none).
  std::string error_source;
};

/// One row of summary.csv (NaN where blank).
struct SummaryRow {
  std::string method;
  double rmse_m = std::numeric_limits<double>::quiet_NaN();
  double mean_m = std::numeric_limits<double>::quiet_NaN();
  double std_m = std::numeric_limits<double>::quiet_NaN();
  double max_m = std::numeric_limits<double>::quiet_NaN();
  double availability = std::numeric_limits<double>::quiet_NaN();
  double improvement_rmse_pct = std::numeric_limits<double>::quiet_NaN();
};

/// One sample of truth.csv.
struct TruthSample {
  double gps_tow_s = 0, lat_deg = 0, lon_deg = 0, height_m = 0;
};

/// One method's residuals after optimisation (paper Fig. 14).
struct MethodResiduals {
  std::string method;
  std::vector<double> pseudorange_m;
  std::vector<double> doppler_mps;
};

/// One method's PDR calibration over time (one entry per calibration block).
struct PdrCalibrationSeries {
  std::string method;
  std::vector<double> tow_mid_s, stride_scale, stride_scale_sigma, heading_offset_deg, heading_offset_sigma_deg;
};

/// Everything read from a result directory.
struct ReportData {
  std::string dir;
  std::vector<SummaryRow> summary;
  std::vector<MethodTrack> tracks;  ///< in method_names() order
  std::vector<TruthSample> truth;   ///< sorted by time; empty without truth.csv
  std::vector<MethodResiduals> residuals;
  std::optional<std::string> run_json;
  std::vector<PdrCalibrationSeries> pdr_calibration;  ///< in method_names() order
  /// Human-readable notes about omitted or odd parts (shown on the page).
  std::vector<std::string> notes;
};

namespace detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline bool file_exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

/// Horizontal distance (m) between two nearby geodetic points: north/east offsets on the WGS-84
/// ellipsoid's meridian (M) and prime-vertical (N) radii at the reference latitude. The local-plane
/// approximation errs by about (d / R) relative, i.e. < 2 cm at 100 m.
inline double horizontal_distance_m(double lat_deg, double lon_deg, double ref_lat_deg, double ref_lon_deg) {
  constexpr double kA = 6378137.0;               // WGS-84 semi-major axis (m)
  constexpr double kE2 = 6.69437999014e-3;       // WGS-84 first eccentricity squared
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double s = std::sin(ref_lat_deg * kDeg);
  const double w = 1.0 - kE2 * s * s;
  const double m = kA * (1.0 - kE2) / (w * std::sqrt(w));
  const double n = kA / std::sqrt(w);
  double dlon = lon_deg - ref_lon_deg;
  if (dlon > 180) dlon -= 360;
  if (dlon < -180) dlon += 360;
  const double dn = (lat_deg - ref_lat_deg) * kDeg * m;
  const double de = dlon * kDeg * n * std::cos(ref_lat_deg * kDeg);
  return std::hypot(dn, de);
}

/// Truth at `tow` by linear interpolation between samples at most `max_gap_s` apart (an exact sample
/// within 1 ms is taken as is). Returns false when there is none.
inline bool truth_at(const std::vector<TruthSample>& truth, double tow, double max_gap_s, double& lat,
                     double& lon) {
  if (truth.empty()) return false;
  auto it = std::lower_bound(truth.begin(), truth.end(), tow,
                             [](const TruthSample& p, double t) { return p.gps_tow_s < t; });
  if (it != truth.end() && std::fabs(it->gps_tow_s - tow) <= 1e-3) {
    lat = it->lat_deg;
    lon = it->lon_deg;
    return true;
  }
  if (it != truth.begin() && std::fabs((it - 1)->gps_tow_s - tow) <= 1e-3) {
    lat = (it - 1)->lat_deg;
    lon = (it - 1)->lon_deg;
    return true;
  }
  if (it == truth.begin() || it == truth.end()) return false;
  const TruthSample& a = *(it - 1);
  const TruthSample& b = *it;
  if (b.gps_tow_s - a.gps_tow_s > max_gap_s) return false;
  const double f = (tow - a.gps_tow_s) / (b.gps_tow_s - a.gps_tow_s);
  lat = a.lat_deg + f * (b.lat_deg - a.lat_deg);
  double dlon = b.lon_deg - a.lon_deg;
  if (dlon > 180) dlon -= 360;
  if (dlon < -180) dlon += 360;
  lon = a.lon_deg + f * dlon;
  return true;
}

/// Appends `v` with `decimals` decimals (fixed, locale-independent), or `null` if not finite.
inline void json_number(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(buf, buf + sizeof buf, v);
  std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
  // Trim trailing zeros of the fraction ("12.500" -> "12.5", "3.000" -> "3"): smaller page.
  if (s.find('.') != std::string_view::npos) {
    while (!s.empty() && s.back() == '0') s.remove_suffix(1);
    if (!s.empty() && s.back() == '.') s.remove_suffix(1);
  }
  if (s == "-0") s = "0";
  out += s;
}

/// Appends a JSON string literal; '<' is written as \u003c so the JSON can sit inside <script>.
inline void json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default:
        if (u < 0x20) {
          static const char* hex = "0123456789abcdef";
          out += "\\u00";
          out += hex[u >> 4];
          out += hex[u & 15];
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

inline std::string html_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + s.size() / 8);
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

/// Table cell text: fixed decimals, "–" when blank.
inline std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "\xE2\x80\x93";
  std::string s;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(buf, buf + sizeof buf, v);
  s.assign(buf, r.ptr);
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s.erase(0, s[0] == '-' ? 1 : 0);
  return s;
}

/// Smallest 1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten that is >= x (x > 0).
inline double nice_ceil(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10 * p;
}

inline std::vector<SummaryRow> read_summary(const std::string& path) {
  auto csv = io::CsvReader::open(path);
  const auto c_m = csv.column("method");
  const std::array<std::size_t, 6> c{csv.column("rmse_m"),       csv.column("mean_m"),
                                     csv.column("std_m"),        csv.column("max_m"),
                                     csv.column("availability"), csv.column("improvement_rmse_pct")};
  std::vector<SummaryRow> rows;
  while (csv.next()) {
    SummaryRow r;
    r.method = std::string(io::trim(csv.str(c_m)));
    if (r.method.empty()) csv.bad(c_m, "blank method name");
    r.rmse_m = csv.number(c[0]);
    r.mean_m = csv.number(c[1]);
    r.std_m = csv.number(c[2]);
    r.max_m = csv.number(c[3]);
    r.availability = csv.number(c[4]);
    r.improvement_rmse_pct = csv.number(c[5]);
    rows.push_back(std::move(r));
  }
  return rows;
}

inline MethodTrack read_track(const std::string& path, const std::string& method) {
  auto csv = io::CsvReader::open(path);
  const auto c_week = csv.column("gps_week");
  const auto c_tow = csv.column("gps_tow");
  const auto c_lat = csv.column("lat_deg");
  const auto c_lon = csv.column("lon_deg");
  const auto c_sats = csv.column("num_sats");
  const auto c_status = csv.column("status");
  const auto c_err = csv.find_column("error_h_m");
  MethodTrack t;
  t.method = method;
  if (c_err) t.error_source = "file";
  while (csv.next()) {
    TrackEpoch e;
    const std::int64_t week = csv.integer(c_week);
    if (week < 0 || week > 100000) csv.bad(c_week, "implausible GPS week");
    e.gps_week = static_cast<int>(week);
    e.gps_tow_s = csv.required_number(c_tow);
    if (!(e.gps_tow_s >= 0 && e.gps_tow_s < 604800.5)) csv.bad(c_tow, "time of week outside 0..604800 s");
    const std::string_view st = io::trim(csv.str(c_status));
    if (st == "ok") e.status = EpochStatus::ok;
    else if (st == "motion_only") e.status = EpochStatus::motion_only;
    else if (st == "no_solution") e.status = EpochStatus::no_solution;
    else if (st == "suspect") e.status = EpochStatus::suspect;
    else csv.bad(c_status, "status must be ok, motion_only, suspect or no_solution");
    if (e.status != EpochStatus::no_solution && !csv.blank(c_lat) && !csv.blank(c_lon)) {
      e.lat_deg = csv.number(c_lat);
      e.lon_deg = csv.number(c_lon);
      if (!(std::fabs(e.lat_deg) <= 90)) csv.bad(c_lat, "latitude outside -90..90");
      if (!(std::fabs(e.lon_deg) <= 360)) csv.bad(c_lon, "longitude outside -360..360");
      if (e.lon_deg > 180) e.lon_deg -= 360;
    }
    e.num_sats = csv.number(c_sats);
    if (c_err && e.status != EpochStatus::no_solution) e.error_h_m = csv.number(*c_err);
    t.epochs.push_back(e);
  }
  return t;
}

inline std::vector<TruthSample> read_truth(const std::string& path) {
  auto csv = io::CsvReader::open(path);
  const auto c_tow = csv.column("gps_tow");
  const auto c_lat = csv.column("lat_deg");
  const auto c_lon = csv.column("lon_deg");
  const auto c_h = csv.find_column("height_m");
  std::vector<TruthSample> truth;
  while (csv.next()) {
    if (csv.blank(c_lat) || csv.blank(c_lon)) continue;  // a truth gap
    TruthSample s;
    s.gps_tow_s = csv.required_number(c_tow);
    s.lat_deg = csv.number(c_lat);
    s.lon_deg = csv.number(c_lon);
    if (!(std::fabs(s.lat_deg) <= 90)) csv.bad(c_lat, "latitude outside -90..90");
    if (!(std::fabs(s.lon_deg) <= 360)) csv.bad(c_lon, "longitude outside -360..360");
    if (s.lon_deg > 180) s.lon_deg -= 360;
    s.height_m = c_h ? csv.number(*c_h) : kNaN;
    truth.push_back(s);
  }
  std::stable_sort(truth.begin(), truth.end(),
                   [](const TruthSample& a, const TruthSample& b) { return a.gps_tow_s < b.gps_tow_s; });
  return truth;
}

/// Reads a PDR calibration file (methods/solution_io.hpp, write_pdr_calibration_csv).
inline PdrCalibrationSeries read_pdr_calibration(const std::string& path, const std::string& method) {
  auto csv = io::CsvReader::open(path);
  const auto c_b = csv.column("tow_begin_s"), c_e = csv.column("tow_end_s");
  const auto c_s = csv.column("stride_scale"), c_ss = csv.column("stride_scale_sigma");
  const auto c_o = csv.column("heading_offset_deg"), c_os = csv.column("heading_offset_sigma_deg");
  PdrCalibrationSeries r;
  r.method = method;
  while (csv.next()) {
    r.tow_mid_s.push_back(0.5 * (csv.number(c_b) + csv.number(c_e)));
    r.stride_scale.push_back(csv.number(c_s));
    r.stride_scale_sigma.push_back(csv.number(c_ss));
    r.heading_offset_deg.push_back(csv.number(c_o));
    r.heading_offset_sigma_deg.push_back(csv.number(c_os));
  }
  return r;
}

/// A static SVG chart of y ± σ against time for each series (NaN σ: no band), 720 × 200.
inline std::string calibration_svg(const std::vector<PdrCalibrationSeries>& all, bool scale, const std::string& id) {
  double t0 = HUGE_VAL, t1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  auto y_of = [&](const PdrCalibrationSeries& c) -> const std::vector<double>& { return scale ? c.stride_scale : c.heading_offset_deg; };
  auto s_of = [&](const PdrCalibrationSeries& c) -> const std::vector<double>& {
    return scale ? c.stride_scale_sigma : c.heading_offset_sigma_deg;
  };
  for (const auto& c : all)
    for (std::size_t i = 0; i < c.tow_mid_s.size(); ++i) {
      const double y = y_of(c)[i], sg = std::isfinite(s_of(c)[i]) ? s_of(c)[i] : 0.0;
      if (!std::isfinite(y) || !std::isfinite(c.tow_mid_s[i])) continue;
      t0 = std::min(t0, c.tow_mid_s[i]), t1 = std::max(t1, c.tow_mid_s[i]);
      y0 = std::min(y0, y - sg), y1 = std::max(y1, y + sg);
    }
  const double W = 720, H = 200, L = 60, R = 10, T = 10, B = 30;
  std::string h = "<svg class=\"chart\" id=\"" + id + "\" viewBox=\"0 0 720 200\" xmlns=\"http://www.w3.org/2000/svg\">";
  if (!(t1 >= t0) || !(y1 >= y0)) return h + "</svg>";
  if (t1 - t0 < 1.0) t1 = t0 + 1.0;
  if (y1 - y0 < (scale ? 0.02 : 2.0)) {
    const double m = 0.5 * (y0 + y1), half = scale ? 0.01 : 1.0;
    y0 = m - half, y1 = m + half;
  }
  auto X = [&](double t) { return L + (t - t0) / (t1 - t0) * (W - L - R); };
  auto Y = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
  auto num = [](double v, int d) { return cell(v, d); };
  h += "<line x1=\"" + num(L, 0) + "\" y1=\"" + num(H - B, 0) + "\" x2=\"" + num(W - R, 0) + "\" y2=\"" + num(H - B, 0) +
       "\" stroke=\"#888\"/><line x1=\"" + num(L, 0) + "\" y1=\"" + num(T, 0) + "\" x2=\"" + num(L, 0) + "\" y2=\"" +
       num(H - B, 0) + "\" stroke=\"#888\"/>";
  const int dy = scale ? 3 : 1;
  h += "<text x=\"4\" y=\"" + num(T + 10, 0) + "\" font-size=\"11\">" + num(y1, dy) + "</text>";
  h += "<text x=\"4\" y=\"" + num(H - B, 0) + "\" font-size=\"11\">" + num(y0, dy) + "</text>";
  h += "<text x=\"" + num(L, 0) + "\" y=\"" + num(H - 8, 0) + "\" font-size=\"11\">GPS TOW " + num(t0, 0) + " s</text>";
  h += "<text x=\"" + num(W - R - 90, 0) + "\" y=\"" + num(H - 8, 0) + "\" font-size=\"11\">" + num(t1, 0) + " s</text>";
  for (const auto& c : all) {
    const std::string col = method_colour(c.method);
    std::string band_hi, band_lo, line;
    for (std::size_t i = 0; i < c.tow_mid_s.size(); ++i) {
      const double y = y_of(c)[i], sg = s_of(c)[i];
      if (!std::isfinite(y)) continue;
      line += num(X(c.tow_mid_s[i]), 1) + "," + num(Y(y), 1) + " ";
      if (std::isfinite(sg)) {
        band_hi += num(X(c.tow_mid_s[i]), 1) + "," + num(Y(y + sg), 1) + " ";
        band_lo = num(X(c.tow_mid_s[i]), 1) + "," + num(Y(y - sg), 1) + " " + band_lo;
      }
    }
    if (!band_hi.empty())
      h += "<polygon points=\"" + band_hi + band_lo + "\" fill=\"" + col + "\" fill-opacity=\"0.15\" stroke=\"none\"/>";
    h += "<polyline data-method=\"" + html_escape(c.method) + "\" points=\"" + line + "\" fill=\"none\" stroke=\"" + col +
         "\" stroke-width=\"2\"/>";
  }
  return h + "</svg>";
}

/// Reads residuals; kinds other than the two known ones are counted into `other`.
inline MethodResiduals read_residuals(const std::string& path, const std::string& method, std::size_t& other) {
  auto csv = io::CsvReader::open(path);
  const auto c_kind = csv.column("kind");
  const auto c_value = csv.column("value");
  MethodResiduals r;
  r.method = method;
  while (csv.next()) {
    const std::string_view kind = io::trim(csv.str(c_kind));
    const double v = csv.number(c_value);
    if (!std::isfinite(v)) continue;
    if (kind == "pseudorange_m") r.pseudorange_m.push_back(v);
    else if (kind == "doppler_mps") r.doppler_mps.push_back(v);
    else ++other;
  }
  return r;
}

}  // namespace detail

/// Reads a result directory (layout in the file comment). canyon::Error naming the file when
/// summary.csv is missing or no track file exists; ParseError for malformed files; missing optional
/// parts are noted in ReportData::notes.
inline ReportData read_report_data(const std::string& dir, const ReportOptions& options = {}) {
  namespace fs = std::filesystem;
  ReportData d;
  d.dir = dir;
  const std::string base = dir.empty() ? std::string(".") : dir;
  const std::string summary_path = (fs::path(base) / "summary.csv").string();
  if (!detail::file_exists(summary_path))
    throw Error(summary_path + ": missing (canyon report reads the directory written by "
                               "`canyon compare --out DIR`)");
  d.summary = detail::read_summary(summary_path);

  const fs::path tracks_dir = fs::path(base) / "tracks";
  for (const auto& m : method_names()) {
    const std::string p = (tracks_dir / (m + ".csv")).string();
    if (detail::file_exists(p)) d.tracks.push_back(detail::read_track(p, m));
  }
  if (d.tracks.empty()) {
    std::string list;
    for (const auto& m : method_names()) list += (list.empty() ? "" : ", ") + m + ".csv";
    throw Error(tracks_dir.string() + "/: no track file (expected one or more of " + list + ")");
  }
  {
    std::error_code ec;
    for (fs::directory_iterator it(tracks_dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& p = it->path();
      if (p.extension() != ".csv") continue;
      const std::string stem = p.stem().string();
      if (std::find(method_names().begin(), method_names().end(), stem) == method_names().end())
        d.notes.push_back("tracks/" + p.filename().string() + " ignored: not one of the paper's method names");
    }
  }

  const std::string truth_path = (fs::path(base) / "truth.csv").string();
  if (detail::file_exists(truth_path)) d.truth = detail::read_truth(truth_path);
  else d.notes.push_back("no truth.csv: the map shows no reference track");

  for (auto& t : d.tracks) {
    if (t.error_source == "file") continue;
    if (d.truth.empty()) {
      d.notes.push_back(t.method + ": no horizontal error (track has no error_h_m column and there is no truth)");
      continue;
    }
    t.error_source = "truth";
    for (auto& e : t.epochs) {
      double lat = 0, lon = 0;
      if (std::isfinite(e.lat_deg) &&
          detail::truth_at(d.truth, e.gps_tow_s, options.truth_max_gap_s, lat, lon))
        e.error_h_m = detail::horizontal_distance_m(e.lat_deg, e.lon_deg, lat, lon);
    }
  }

  const fs::path res_dir = fs::path(base) / "residuals";
  std::size_t other_kinds = 0;
  for (const auto& t : d.tracks) {
    const std::string p = (res_dir / (t.method + ".csv")).string();
    if (!detail::file_exists(p)) continue;
    MethodResiduals r = detail::read_residuals(p, t.method, other_kinds);
    // canyon compare writes a file for every method; those without a graph (WLS, PDR, EKF) stay empty.
    if (!r.pseudorange_m.empty() || !r.doppler_mps.empty()) d.residuals.push_back(std::move(r));
  }
  if (d.residuals.empty()) d.notes.push_back("no residuals/ (or all empty): the residual histograms are omitted");
  if (other_kinds > 0)
    d.notes.push_back(std::to_string(other_kinds) +
                      " residual rows of a kind other than pseudorange_m / doppler_mps ignored");

  for (const auto& m : method_names()) {
    const std::string p = (fs::path(base) / "pdr_calibration" / (m + ".csv")).string();
    if (detail::file_exists(p)) d.pdr_calibration.push_back(detail::read_pdr_calibration(p, m));
  }

  const std::string run_path = (fs::path(base) / "run.json").string();
  if (detail::file_exists(run_path)) {
    std::string text = io::read_text_file(run_path);
    if (text.size() > options.max_run_json_bytes) {
      text.resize(options.max_run_json_bytes);
      d.notes.push_back("run.json cut to " + std::to_string(options.max_run_json_bytes) + " bytes");
    }
    d.run_json = std::move(text);
  }

  for (const auto& t : d.tracks) {
    const bool listed = std::any_of(d.summary.begin(), d.summary.end(),
                                    [&](const SummaryRow& r) { return r.method == t.method; });
    if (!listed) d.notes.push_back(t.method + " has a track but no row in summary.csv");
  }
  return d;
}

namespace detail {

/// Histograms of one residual kind over all methods that have any, on shared bins.
inline void histogram_json(std::string& out, const ReportData& d, bool pseudorange, const ReportOptions& o) {
  auto values = [&](const MethodResiduals& r) -> const std::vector<double>& {
    return pseudorange ? r.pseudorange_m : r.doppler_mps;
  };
  std::vector<double> pooled;
  for (const auto& r : d.residuals)
    for (double v : values(r)) pooled.push_back(std::fabs(v));
  out += "{\"kind\":";
  json_string(out, pseudorange ? "pseudorange_m" : "doppler_mps");
  out += ",\"label\":";
  json_string(out, pseudorange ? "pseudorange residual [m]" : "Doppler residual [m/s]");
  if (pooled.empty()) {
    out += ",\"series\":[]}";
    return;
  }
  const double cov = std::clamp(o.histogram_coverage, 0.5, 1.0);
  const std::size_t k = std::min(pooled.size() - 1, static_cast<std::size_t>(cov * static_cast<double>(pooled.size() - 1)));
  std::nth_element(pooled.begin(), pooled.begin() + static_cast<std::ptrdiff_t>(k), pooled.end());
  double half = pooled[k];
  if (!(half > 0)) half = 1;
  half = nice_ceil(half);
  const int bins = std::max(4, o.histogram_bins);
  const double width = 2 * half / bins;
  out += ",\"lo\":";
  json_number(out, -half, 6);
  out += ",\"hi\":";
  json_number(out, half, 6);
  out += ",\"bins\":" + std::to_string(bins) + ",\"series\":[";
  bool first = true;
  for (const auto& r : d.residuals) {
    const auto& v = values(r);
    if (v.empty()) continue;
    std::vector<std::size_t> counts(static_cast<std::size_t>(bins), 0);
    std::size_t below = 0, above = 0;
    double sum = 0, sum2 = 0;
    for (double x : v) {
      sum += x;
      sum2 += x * x;
      if (x < -half) ++below;
      else if (x > half) ++above;
      else counts[std::min(static_cast<std::size_t>(bins - 1), static_cast<std::size_t>((x + half) / width))]++;
    }
    const double n = static_cast<double>(v.size());
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    if (!first) out += ',';
    first = false;
    out += "{\"name\":";
    json_string(out, r.method);
    out += ",\"n\":" + std::to_string(v.size()) + ",\"below\":" + std::to_string(below) +
           ",\"above\":" + std::to_string(above) + ",\"mean\":";
    json_number(out, mean, 4);
    out += ",\"std\":";
    json_number(out, sd, 4);
    out += ",\"counts\":[";
    for (std::size_t i = 0; i < counts.size(); ++i) {
      if (i) out += ',';
      out += std::to_string(counts[i]);
    }
    out += "]}";
  }
  out += "]}";
}

/// The page's data as JSON (safe to embed in <script type="application/json">).
inline std::string data_json(const ReportData& d, const ReportOptions& o) {
  // Time axis: seconds since the earliest epoch of any method, weeks included.
  double t0 = std::numeric_limits<double>::infinity();
  for (const auto& t : d.tracks)
    for (const auto& e : t.epochs) t0 = std::min(t0, e.gps_week * 604800.0 + e.gps_tow_s);
  if (!std::isfinite(t0)) t0 = 0;
  std::string out;
  out.reserve(1 << 16);
  out += "{\"methods\":[";
  for (std::size_t i = 0; i < d.tracks.size(); ++i) {
    const auto& t = d.tracks[i];
    if (i) out += ',';
    out += "{\"name\":";
    json_string(out, t.method);
    out += ",\"colour\":";
    json_string(out, method_colour(t.method));
    out += ",\"error_source\":";
    json_string(out, t.error_source);
    auto array = [&](const char* key, auto get, int decimals) {
      out += ",\"";
      out += key;
      out += "\":[";
      for (std::size_t j = 0; j < t.epochs.size(); ++j) {
        if (j) out += ',';
        json_number(out, get(t.epochs[j]), decimals);
      }
      out += ']';
    };
    // 1e-8 deg is 1 mm: enough for a map; errors to the millimetre.
    array("t", [&](const TrackEpoch& e) { return e.gps_week * 604800.0 + e.gps_tow_s - t0; }, 3);
    array("lat", [](const TrackEpoch& e) { return e.lat_deg; }, 8);
    array("lon", [](const TrackEpoch& e) { return e.lon_deg; }, 8);
    array("err", [](const TrackEpoch& e) { return e.error_h_m; }, 3);
    array("sats", [](const TrackEpoch& e) { return e.num_sats; }, 0);
    array("motion_only", [](const TrackEpoch& e) { return e.status == EpochStatus::motion_only ? 1.0 : 0.0; }, 0);
    out += '}';
  }
  out += "],\"truth\":";
  if (d.truth.empty()) {
    out += "null";
  } else {
    out += "{\"name\":\"truth\",\"colour\":";
    json_string(out, method_colour("truth"));
    out += ",\"lat\":[";
    for (std::size_t j = 0; j < d.truth.size(); ++j) {
      if (j) out += ',';
      json_number(out, d.truth[j].lat_deg, 8);
    }
    out += "],\"lon\":[";
    for (std::size_t j = 0; j < d.truth.size(); ++j) {
      if (j) out += ',';
      json_number(out, d.truth[j].lon_deg, 8);
    }
    out += "]}";
  }
  out += ",\"hist\":[";
  if (!d.residuals.empty()) {
    histogram_json(out, d, true, o);
    out += ',';
    histogram_json(out, d, false, o);
  }
  out += "],\"tiles\":{\"enabled\":";
  out += o.map_tiles ? "true" : "false";
  out += ",\"url\":";
  json_string(out, o.tile_url);
  out += ",\"attribution\":";
  json_string(out, o.tile_attribution);
  out += "}}";
  return out;
}

inline constexpr const char* kCss = R"CSS(
:root{--fg:#1d2329;--muted:#5f6b76;--line:#d9dee3;--bg:#f6f7f9}
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:var(--fg);background:var(--bg)}
header{padding:16px 24px 8px;background:#fff;border-bottom:1px solid var(--line)}
h1{font-size:20px;margin:0 0 4px}
h2{font-size:16px;margin:0 0 8px}
.muted{color:var(--muted)}
main{max-width:1360px;margin:0 auto;padding:12px 24px 40px}
section{background:#fff;border:1px solid var(--line);border-radius:6px;padding:14px 16px;margin:12px 0}
#legend{position:sticky;top:0;z-index:10;background:#fff;border-bottom:1px solid var(--line);padding:8px 24px;display:flex;flex-wrap:wrap;gap:6px;align-items:center}
#legend label{display:inline-flex;align-items:center;gap:5px;padding:3px 8px;border:1px solid var(--line);border-radius:14px;cursor:pointer;user-select:none;font-size:13px}
#legend label.off{opacity:.4}
#legend input{margin:0}
#legend button{font:inherit;font-size:12px;padding:3px 8px;border:1px solid var(--line);background:#f3f4f6;border-radius:4px;cursor:pointer}
.sw{display:inline-block;width:18px;height:4px;border-radius:2px}
#map{position:relative;height:560px;overflow:hidden;border:1px solid var(--line);border-radius:4px;cursor:grab;
 background-color:#eef1f3;background-image:linear-gradient(#e2e6e9 1px,transparent 1px),linear-gradient(90deg,#e2e6e9 1px,transparent 1px);background-size:64px 64px}
#map.drag{cursor:grabbing}
#tiles,#map svg{position:absolute;left:0;top:0}
#tiles img{position:absolute;width:256px;height:256px;user-select:none;-webkit-user-drag:none;pointer-events:none}
#map svg{width:100%;height:100%}
.mapctl{position:absolute;right:8px;top:8px;display:flex;flex-direction:column;gap:4px;z-index:2}
.mapctl button{width:30px;height:30px;font-size:16px;padding:0;border:1px solid #aab;background:#fff;border-radius:4px;cursor:pointer}
.mapctl button.fit{font-size:11px}
.mapnote{position:absolute;left:8px;bottom:6px;font-size:12px;background:rgba(255,255,255,.8);padding:1px 6px;border-radius:3px}
.attrib{position:absolute;right:4px;bottom:4px;font-size:11px;background:rgba(255,255,255,.8);padding:0 4px}
svg.chart{width:100%;height:auto;display:block}
svg.chart text{font-size:12px;fill:#333}
svg.chart .grid{stroke:#e6e9ec;stroke-width:1}
svg.chart .axis{stroke:#888;stroke-width:1}
.hists{display:grid;grid-template-columns:1fr 1fr;gap:16px}
table{border-collapse:collapse;width:100%;font-variant-numeric:tabular-nums}
th,td{padding:5px 10px;border-bottom:1px solid var(--line);text-align:right}
th:first-child,td:first-child{text-align:left}
thead th{background:#f3f4f6}
tr.off td{opacity:.4}
pre{background:#f3f4f6;padding:10px;overflow:auto;max-height:420px;font-size:12px}
ul.notes{margin:4px 0 0;padding-left:20px;color:var(--muted)}
.cap{font-size:12px;color:var(--muted);margin-top:4px}
)CSS";

/// First script: counts script errors into <body data-js-errors>, before anything else runs.
inline constexpr const char* kErrorJs = R"JS(
(function(){
  var n=0;
  function mark(){ n++; document.body.setAttribute('data-js-errors', String(n)); }
  window.onerror=function(){ mark(); return false; };
  window.addEventListener('unhandledrejection', function(){ mark(); });
  var ce=console.error;
  console.error=function(){ mark(); return ce.apply(console, arguments); };
})();
)JS";

inline constexpr const char* kMainJs1 = R"JS(
(function(){
'use strict';
var D=JSON.parse(document.getElementById('report-data').textContent);
var NS='http://www.w3.org/2000/svg';
var visible={};
var i;
for(i=0;i<D.methods.length;i++) visible[D.methods[i].name]=true;
if(D.truth) visible.truth=true;
function el(tag,attrs,parent,text){
  var e=document.createElementNS(NS,tag);
  for(var k in attrs) if(Object.prototype.hasOwnProperty.call(attrs,k)) e.setAttribute(k,String(attrs[k]));
  if(text!==undefined) e.textContent=text;
  if(parent) parent.appendChild(e);
  return e;
}
function clear(node){ while(node.firstChild) node.removeChild(node.firstChild); }
function fin(v){ return v!==null && v!==undefined && isFinite(v); }
function niceStep(span,n){
  if(!(span>0)) return 1;
  var raw=span/n, p=Math.pow(10,Math.floor(Math.log10(raw))), m=[1,2,2.5,5,10];
  for(var j=0;j<m.length;j++) if(m[j]*p>=raw) return m[j]*p;
  return 10*p;
}
function nearest(ts,t){  // index of the epoch nearest to t in the ascending times ts, -1 if none
  var lo=0,hi=ts.length-1;
  if(hi<0) return -1;
  while(hi-lo>1){ var mid=(lo+hi)>>1; if(ts[mid]<t) lo=mid; else hi=mid; }
  return Math.abs(ts[lo]-t)<=Math.abs(ts[hi]-t)?lo:hi;
}
function fmt(v,step){
  var d=0;  // as many decimals as the step needs (2.5 -> 1, 0.25 -> 2)
  while(d<6 && Math.abs(Math.round(step*Math.pow(10,d))-step*Math.pow(10,d))>1e-6*step*Math.pow(10,d)) d++;
  return v.toFixed(d);
}
// ---- legend ---------------------------------------------------------------------------------
var legend=document.getElementById('legend');
function legendItem(name,colour){
  var lab=document.createElement('label');
  lab.setAttribute('data-method',name);
  var cb=document.createElement('input'); cb.type='checkbox'; cb.checked=true;
  var sw=document.createElement('span'); sw.className='sw'; sw.style.background=colour;
  var tx=document.createElement('span'); tx.textContent=name;
  lab.appendChild(cb); lab.appendChild(sw); lab.appendChild(tx);
  cb.addEventListener('change',function(){ visible[name]=cb.checked; lab.className=cb.checked?'':'off'; redraw(); });
  legend.appendChild(lab);
}
for(i=0;i<D.methods.length;i++) legendItem(D.methods[i].name,D.methods[i].colour);
if(D.truth) legendItem('truth',D.truth.colour);
function setAll(on){
  var labs=legend.querySelectorAll('label');
  for(var j=0;j<labs.length;j++){ var cb=labs[j].querySelector('input'); cb.checked=on; labs[j].className=on?'':'off'; visible[labs[j].getAttribute('data-method')]=on; }
  redraw();
}
var bAll=document.createElement('button'); bAll.textContent='all'; bAll.addEventListener('click',function(){setAll(true);});
var bNone=document.createElement('button'); bNone.textContent='none'; bNone.addEventListener('click',function(){setAll(false);});
legend.appendChild(bAll); legend.appendChild(bNone);
// ---- map: Web Mercator in zoom-0 world pixels (0..256), tiles as plain <img> -----------------------
var mapDiv=document.getElementById('map'), tilesDiv=document.getElementById('tiles');
var mapSvg=el('svg',{'xmlns':NS},mapDiv);
var mapNote=document.getElementById('map-note');
function wx(lon){ return (lon+180)/360*256; }
function wy(lat){ var s=Math.sin(lat*Math.PI/180); s=Math.max(-0.9999,Math.min(0.9999,s)); return (0.5-Math.log((1+s)/(1-s))/(4*Math.PI))*256; }
var layers=[];
for(i=0;i<D.methods.length;i++) layers.push(D.methods[i]);
if(D.truth) layers.push(D.truth);
var proj=[];  // per layer: arrays of world x/y (null = pen up)
for(i=0;i<layers.length;i++){
  var L=layers[i], xs=[], ys=[];
  for(var j=0;j<L.lat.length;j++){
    if(fin(L.lat[j])&&fin(L.lon[j])){ xs.push(wx(L.lon[j])); ys.push(wy(L.lat[j])); } else { xs.push(null); ys.push(null); }
  }
  proj.push({x:xs,y:ys});
}
var view={z:16,cx:128,cy:128};
function fit(){
  var x0=Infinity,x1=-Infinity,y0=Infinity,y1=-Infinity;
  for(var a=0;a<layers.length;a++){
    if(!visible[layers[a].name]) continue;
    var P=proj[a];
    for(var b=0;b<P.x.length;b++) if(P.x[b]!==null){ x0=Math.min(x0,P.x[b]); x1=Math.max(x1,P.x[b]); y0=Math.min(y0,P.y[b]); y1=Math.max(y1,P.y[b]); }
  }
  if(!isFinite(x0)) return;
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560;
  var dx=Math.max(x1-x0,1e-9), dy=Math.max(y1-y0,1e-9);
  var z=Math.floor(Math.log2(Math.min(0.92*W/dx,0.92*H/dy)));
  view.z=Math.max(1,Math.min(19,z)); view.cx=(x0+x1)/2; view.cy=(y0+y1)/2;
}
var tileCache={}, tilesOk=0, tilesFailed=0;
var tilesWanted=D.tiles.enabled && navigator.onLine;
function drawTiles(W,H,s){
  if(!tilesWanted) return;
  var z=view.z, n=Math.pow(2,z);
  var left=view.cx*s-W/2, top=view.cy*s-H/2;
  var tx0=Math.floor(left/256), tx1=Math.floor((left+W)/256), ty0=Math.max(0,Math.floor(top/256)), ty1=Math.min(n-1,Math.floor((top+H)/256));
  var keep={};
  for(var tx=tx0;tx<=tx1;tx++) for(var ty=ty0;ty<=ty1;ty++){
    var key=z+'/'+tx+'/'+ty;
    keep[key]=true;
    var img=tileCache[key];
    if(!img){
      img=document.createElement('img');
      img.alt=''; img.decoding='async';
      img.onload=function(){ tilesOk++; updateNote(); };
      img.onerror=function(){ this.style.display='none'; tilesFailed++; updateNote(); };
      var xx=((tx%n)+n)%n;
      img.src=D.tiles.url.replace('{z}',z).replace('{x}',xx).replace('{y}',ty);
      tileCache[key]=img; tilesDiv.appendChild(img);
    }
    img.style.left=(tx*256-left)+'px'; img.style.top=(ty*256-top)+'px';
  }
  for(var k in tileCache) if(!keep[k]){ if(tileCache[k].parentNode) tileCache[k].parentNode.removeChild(tileCache[k]); delete tileCache[k]; }
}
function updateNote(){
  var t;
  if(!D.tiles.enabled) t='map tiles off; tracks on a plain grid';
  else if(!navigator.onLine) t='offline: no map tiles; tracks on a plain grid';
  else if(tilesOk===0&&tilesFailed>0) t='map tiles could not be loaded; tracks on a plain grid';
  else t='';
  mapNote.textContent=t+(t?' | ':'')+'scale: '+scaleText;
  mapNote.setAttribute('data-tiles-ok',String(tilesOk));
  mapNote.setAttribute('data-tiles-failed',String(tilesFailed));
}
var scaleText='';
function drawMap(){
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560, s=Math.pow(2,view.z);
  clear(mapSvg);
  mapSvg.setAttribute('viewBox','0 0 '+W+' '+H);
  var ox=W/2-view.cx*s, oy=H/2-view.cy*s;
  var order=[];  // truth first (below), then methods in order
  if(D.truth) order.push(layers.length-1);
  for(var a=0;a<D.methods.length;a++) order.push(a);
  for(var o=0;o<order.length;o++){
    var li=order[o], Lr=layers[li], P=proj[li], dd=[], pen=false;
    for(var b=0;b<P.x.length;b++){
      if(P.x[b]===null){ pen=false; continue; }
      dd.push((pen?'L':'M')+(P.x[b]*s+ox).toFixed(1)+' '+(P.y[b]*s+oy).toFixed(1));
      pen=true;
    }
    var isTruth=(Lr.name==='truth');
    var path=el('path',{'data-method':Lr.name,'d':dd.join(''),'fill':'none','stroke':Lr.colour,
      'stroke-width':isTruth?3:2,'stroke-linejoin':'round','stroke-linecap':'round','stroke-opacity':isTruth?0.9:0.85},mapSvg);
    if(isTruth) path.setAttribute('stroke-dasharray','7 4');
    if(!visible[Lr.name]) path.style.display='none';
    el('title',{},path,Lr.name);
  }
  // scale bar: metres per pixel at the centre latitude
  var lat=Math.atan(Math.sinh(Math.PI*(1-2*view.cy/256)))*180/Math.PI;
  var mpp=156543.03392*Math.cos(lat*Math.PI/180)/s;
  var len=niceStep(120*mpp,1); if(len/mpp>140) len/=2;
  var px=len/mpp;
  var g=el('g',{'class':'scale'},mapSvg);
  el('rect',{'x':10,'y':H-46,'width':px+16,'height':22,'fill':'#fff','fill-opacity':0.8},g);
  el('path',{'d':'M18 '+(H-30)+'v6h'+px.toFixed(1)+'v-6','fill':'none','stroke':'#222','stroke-width':2},g);
  el('text',{'x':18+px/2,'y':H-32,'text-anchor':'middle','font-size':11},g,(len>=1000?(len/1000)+' km':len+' m'));
  scaleText=(len>=1000?(len/1000)+' km':len+' m')+' bar, zoom '+view.z;
  marks=el('g',{'class':'marks'},mapSvg);
  drawMarks();
  drawTiles(W,H,s);
  updateNote();
}
// Positions of the visible methods at the epoch under the chart cursor (markT), as dots on the map.
var markT=null, marks=null;
function drawMarks(){
  if(!marks) return;
  clear(marks);
  if(markT===null) return;
  var W=mapDiv.clientWidth||1200, H=mapDiv.clientHeight||560, s=Math.pow(2,view.z);
  var ox=W/2-view.cx*s, oy=H/2-view.cy*s;
  for(var a=0;a<D.methods.length;a++){
    var M=D.methods[a]; if(!visible[M.name]) continue;
    var j=nearest(M.t,markT); if(j<0||proj[a].x[j]===null) continue;
    el('circle',{'data-mark':M.name,'cx':(proj[a].x[j]*s+ox).toFixed(1),'cy':(proj[a].y[j]*s+oy).toFixed(1),'r':5,
      'fill':M.colour,'stroke':'#fff','stroke-width':1.5},marks);
  }
}
)JS";

inline constexpr const char* kMainJs2 = R"JS(
// map interaction: wheel zoom about the cursor, drag to pan, buttons
mapDiv.addEventListener('wheel',function(ev){
  ev.preventDefault();
  var r=mapDiv.getBoundingClientRect(), W=r.width, H=r.height, s=Math.pow(2,view.z);
  var mx=view.cx+(ev.clientX-r.left-W/2)/s, my=view.cy+(ev.clientY-r.top-H/2)/s;
  var z=Math.max(1,Math.min(19,view.z+(ev.deltaY<0?1:-1)));
  var s2=Math.pow(2,z);
  view.cx=mx-(ev.clientX-r.left-W/2)/s2; view.cy=my-(ev.clientY-r.top-H/2)/s2; view.z=z;
  drawMap();
},{passive:false});
var drag=null;
mapDiv.addEventListener('mousedown',function(ev){ if(ev.target.tagName==='BUTTON') return; drag={x:ev.clientX,y:ev.clientY,cx:view.cx,cy:view.cy}; mapDiv.className='drag'; ev.preventDefault(); });
window.addEventListener('mousemove',function(ev){ if(!drag) return; var s=Math.pow(2,view.z); view.cx=drag.cx-(ev.clientX-drag.x)/s; view.cy=drag.cy-(ev.clientY-drag.y)/s; drawMap(); });
window.addEventListener('mouseup',function(){ drag=null; mapDiv.className=''; });
function zoomBy(dz){ view.z=Math.max(1,Math.min(19,view.z+dz)); drawMap(); }
document.getElementById('zoom-in').addEventListener('click',function(){zoomBy(1);});
document.getElementById('zoom-out').addEventListener('click',function(){zoomBy(-1);});
document.getElementById('zoom-fit').addEventListener('click',function(){fit(); drawMap();});
// ---- line / step charts ----------------------------------------------------------------------
function frame(svg,H,xr,yr,xlabel,ylabel,CW,intY){
  clear(svg);
  svg.setAttribute('viewBox','0 0 '+CW+' '+H);
  var m={l:64,r:16,t:12,b:42}, pw=CW-m.l-m.r, ph=H-m.t-m.b;
  var X=function(v){ return m.l+(v-xr[0])/(xr[1]-xr[0])*pw; };
  var Y=function(v){ return m.t+ph-(v-yr[0])/(yr[1]-yr[0])*ph; };
  var xs=niceStep(xr[1]-xr[0],CW/120), ys=niceStep(yr[1]-yr[0],6), v;
  if(intY) ys=Math.max(1,Math.round(ys));
  for(v=Math.ceil(xr[0]/xs)*xs; v<=xr[1]+1e-9*xs; v+=xs){
    el('line',{'class':'grid','x1':X(v),'x2':X(v),'y1':m.t,'y2':m.t+ph},svg);
    el('text',{'x':X(v),'y':m.t+ph+16,'text-anchor':'middle'},svg,fmt(v,xs));
  }
  for(v=Math.ceil(yr[0]/ys)*ys; v<=yr[1]+1e-9*ys; v+=ys){
    el('line',{'class':'grid','x1':m.l,'x2':m.l+pw,'y1':Y(v),'y2':Y(v)},svg);
    el('text',{'x':m.l-6,'y':Y(v)+4,'text-anchor':'end'},svg,fmt(v,ys));
  }
  el('rect',{'x':m.l,'y':m.t,'width':pw,'height':ph,'fill':'none','class':'axis'},svg);
  el('text',{'x':m.l+pw/2,'y':H-6,'text-anchor':'middle'},svg,xlabel);
  el('text',{'x':14,'y':m.t+ph/2,'text-anchor':'middle','transform':'rotate(-90 14 '+(m.t+ph/2)+')'},svg,ylabel);
  var clip='clip-'+svg.id;
  var defs=el('defs',{},svg), cp=el('clipPath',{'id':clip},defs);
  el('rect',{'x':m.l,'y':m.t,'width':pw,'height':ph},cp);
  return {X:X,Y:Y,g:el('g',{'clip-path':'url(#'+clip+')'},svg),left:m.l,top:m.t,pw:pw,ph:ph,
          Xinv:function(px){ return xr[0]+(px-m.l)/pw*(xr[1]-xr[0]); }};
}
// Read-out under the cursor: a vertical line and each visible method's value at the nearest epoch.
function hover(svg,f,key,unit,decimals){
  var vline=el('line',{'x1':0,'x2':0,'y1':f.top,'y2':f.top+f.ph,'stroke':'#555','stroke-dasharray':'3 3','visibility':'hidden','pointer-events':'none'},svg);
  var box=el('g',{'class':'readout','visibility':'hidden','pointer-events':'none'},svg);
  var ov=el('rect',{'class':'overlay','x':f.left,'y':f.top,'width':f.pw,'height':f.ph,'fill':'transparent'},svg);
  ov.addEventListener('mousemove',function(ev){
    var ctm=svg.getScreenCTM(); if(!ctm) return;
    var pt=svg.createSVGPoint(); pt.x=ev.clientX; pt.y=ev.clientY; pt=pt.matrixTransform(ctm.inverse());
    var t=f.Xinv(pt.x), lines=[], tt=null;
    for(var a=0;a<D.methods.length;a++){
      var M=D.methods[a]; if(!visible[M.name]) continue;
      var j=nearest(M.t,t); if(j<0) continue;
      if(tt===null) tt=M.t[j];
      lines.push([M.colour,M.name+': '+(fin(M[key][j])?M[key][j].toFixed(decimals)+' '+unit:'no value')]);
    }
    clear(box);
    if(tt===null) return;
    var x=f.X(tt), w=190, h=18+16*lines.length, bx=(x+w+12>f.left+f.pw)?x-w-8:x+8;
    vline.setAttribute('x1',x); vline.setAttribute('x2',x); vline.setAttribute('visibility','visible');
    el('rect',{'x':bx,'y':f.top+4,'width':w,'height':h,'fill':'#fff','fill-opacity':0.92,'stroke':'#bbb'},box);
    el('text',{'x':bx+8,'y':f.top+18,'font-weight':'bold'},box,'t = '+tt.toFixed(1)+' s');
    for(var k=0;k<lines.length;k++){
      el('rect',{'x':bx+8,'y':f.top+26+16*k,'width':10,'height':4,'fill':lines[k][0]},box);
      el('text',{'x':bx+24,'y':f.top+32+16*k},box,lines[k][1]);
    }
    box.setAttribute('visibility','visible');
    markT=tt; drawMarks();
  });
  ov.addEventListener('mouseleave',function(){ vline.setAttribute('visibility','hidden'); box.setAttribute('visibility','hidden'); markT=null; drawMarks(); });
}
function seriesPath(f,xs,ys,step){
  var d=[], pen=false, py=0;
  for(var j=0;j<xs.length;j++){
    if(!fin(xs[j])||!fin(ys[j])){ pen=false; continue; }
    var x=f.X(xs[j]).toFixed(1), y=f.Y(ys[j]).toFixed(1);
    if(!pen) d.push('M'+x+' '+y); else if(step) d.push('H'+x+'V'+y); else d.push('L'+x+' '+y);
    pen=true; py=y;
  }
  return d.join('');
}
function lineChart(id,key,H,ylabel,step,ycap){
  var svg=document.getElementById(id); if(!svg) return;
  var x0=Infinity,x1=-Infinity,y1=0,any=false;
  for(var a=0;a<D.methods.length;a++){
    var M=D.methods[a];
    for(var j=0;j<M.t.length;j++){
      if(!fin(M.t[j])) continue;
      x0=Math.min(x0,M.t[j]); x1=Math.max(x1,M.t[j]);
      if(visible[M.name]&&fin(M[key][j])){ y1=Math.max(y1,M[key][j]); any=true; }
    }
  }
  if(!isFinite(x0)){ x0=0; x1=1; }
  if(x1<=x0) x1=x0+1;
  if(!any) y1=1;
  if(ycap) y1=Math.min(y1,ycap(key));
  var f=frame(svg,H,[x0,x1],[0,y1*1.05],'time since first epoch [s]',ylabel,1240,key==='sats');
  for(var b=0;b<D.methods.length;b++){
    var Mb=D.methods[b];
    var p=el('path',{'data-method':Mb.name,'d':seriesPath(f,Mb.t,Mb[key],step),'fill':'none','stroke':Mb.colour,'stroke-width':1.6,'stroke-linejoin':'round'},f.g);
    if(!visible[Mb.name]) p.style.display='none';
    el('title',{},p,Mb.name);
  }
  hover(svg,f,key,key==='sats'?'':'m',key==='sats'?0:2);
}
// Error axis: up to the largest visible value, but at most 3x the 95th percentile of the visible
// errors so one outlier does not flatten every curve (the cut is said under the chart).
function errCap(){
  var all=[];
  for(var a=0;a<D.methods.length;a++){ var M=D.methods[a]; if(!visible[M.name]) continue; for(var j=0;j<M.err.length;j++) if(fin(M.err[j])) all.push(M.err[j]); }
  if(all.length<20) return Infinity;
  all.sort(function(p,q){return p-q;});
  var cap=3*all[Math.floor(0.95*(all.length-1))], mx=all[all.length-1];
  document.getElementById('err-cap').textContent= mx>cap ? ('axis cut at '+cap.toFixed(1)+' m (largest visible error '+mx.toFixed(1)+' m).') : '';
  return cap;
}
function histChart(id,h){
  var svg=document.getElementById(id); if(!svg) return;
  var H=340, ymax=1, a, j;
  for(a=0;a<h.series.length;a++) if(visible[h.series[a].name]) for(j=0;j<h.series[a].counts.length;j++) ymax=Math.max(ymax,h.series[a].counts[j]);
  var f=frame(svg,H,[h.lo,h.hi],[0,ymax*1.05],h.label,'count',620,true);
  var w=(h.hi-h.lo)/h.bins;
  for(a=0;a<h.series.length;a++){
    var S=h.series[a], colour=null;
    for(j=0;j<D.methods.length;j++) if(D.methods[j].name===S.name) colour=D.methods[j].colour;
    var d='M'+f.X(h.lo).toFixed(1)+' '+f.Y(0).toFixed(1);
    for(j=0;j<S.counts.length;j++) d+='V'+f.Y(S.counts[j]).toFixed(1)+'H'+f.X(h.lo+(j+1)*w).toFixed(1);
    d+='V'+f.Y(0).toFixed(1);
    var p=el('path',{'data-method':S.name,'d':d,'fill':colour||'#444','fill-opacity':0.08,'stroke':colour||'#444','stroke-width':1.6},f.g);
    if(!visible[S.name]) p.style.display='none';
    el('title',{},p,S.name+': n='+S.n+', mean '+S.mean+', std '+S.std+', outside range '+(S.below+S.above));
  }
  var cap=document.getElementById(id+'-cap');
  if(cap){
    var parts=[];
    for(a=0;a<h.series.length;a++) if(visible[h.series[a].name]){ var T=h.series[a]; parts.push(T.name+': n='+T.n+', mean '+T.mean+', std '+T.std+(T.below+T.above?(', '+(T.below+T.above)+' outside'):'')); }
    cap.textContent='range '+h.lo+' .. '+h.hi+', '+h.bins+' bins. '+parts.join('; ');
  }
}
function redraw(){
  drawMap();
  lineChart('chart-error','err',320,'horizontal error [m]',false,errCap);
  lineChart('chart-sats','sats',220,'satellites',true,null);
  for(var k=0;k<D.hist.length;k++) histChart('hist-'+D.hist[k].kind,D.hist[k]);
  var rows=document.querySelectorAll('#stats tbody tr');
  for(var r=0;r<rows.length;r++){ var nm=rows[r].getAttribute('data-method'); rows[r].className=(visible[nm]===false)?'off':''; }
}
fit();
redraw();
window.addEventListener('resize',function(){ drawMap(); });
// run.json: pretty-print if it parses, and name the dataset in the header.
var rj=document.getElementById('run-json');
if(rj){
  try{
    var J=JSON.parse(rj.textContent);
    rj.textContent=JSON.stringify(J,null,2);
    var name=J&&(J.dataset||J.dataset_name||J.name||J.input);
    if(typeof name==='string') document.getElementById('dataset').textContent='dataset: '+name+' | ';
  }catch(e){ /* not JSON: shown as it is */ }
}
document.body.setAttribute('data-report-ready','1');
})();
)JS";

}  // namespace detail

/// The page for `d` as one HTML string.
inline std::string render_html_report(const ReportData& d, const ReportOptions& o = {}) {
  using detail::html_escape;
  namespace fs = std::filesystem;
  std::string title = o.title;
  if (title.empty()) {
    std::string name = fs::path(d.dir).filename().string();
    if (name.empty() || name == ".") name = fs::path(d.dir).parent_path().filename().string();
    title = "canyon compare: " + (name.empty() ? d.dir : name);
  }
  std::string h;
  h.reserve(1 << 17);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
       "<meta name=\"generator\" content=\"canyon::report::write_html_report\">\n<title>";
  h += html_escape(title);
  h += "</title>\n<style>";
  h += detail::kCss;
  h += "</style>\n</head>\n<body data-js-errors=\"0\">\n<script>";
  h += detail::kErrorJs;
  h += "</script>\n<header>\n<h1>";
  h += html_escape(title);
  h += "</h1>\n<div class=\"muted\"><span id=\"dataset\"></span> directory: <code>";
  h += html_escape(d.dir);
  h += "</code>";
  if (!d.tracks.empty() && !d.tracks.front().epochs.empty()) {
    const auto& e = d.tracks.front().epochs.front();
    h += " | first epoch: GPS week " + std::to_string(e.gps_week) + ", TOW " + detail::cell(e.gps_tow_s, 1) + " s";
  }
  h += " | methods: " + std::to_string(d.tracks.size()) + "</div>\n";
  if (!d.notes.empty()) {
    h += "<ul class=\"notes\" id=\"notes\">\n";
    for (const auto& n : d.notes) h += "<li>" + html_escape(n) + "</li>\n";
    h += "</ul>\n";
  }
  h += "</header>\n<nav id=\"legend\" aria-label=\"methods\"></nav>\n<main>\n";

  h += "<section id=\"map-section\"><h2>Trajectories</h2>\n"
       "<div id=\"map\"><div id=\"tiles\"></div>"
       "<div class=\"mapctl\"><button id=\"zoom-in\" title=\"zoom in\">+</button>"
       "<button id=\"zoom-out\" title=\"zoom out\">&minus;</button>"
       "<button id=\"zoom-fit\" title=\"fit tracks\" class=\"fit\">fit</button></div>"
       "<div class=\"mapnote\" id=\"map-note\"></div>";
  if (o.map_tiles) h += "<div class=\"attrib\">" + html_escape(o.tile_attribution) + "</div>";
  h += "</div>\n<div class=\"cap\">Wheel or +/&minus; to zoom, drag to pan. Epochs without a solution "
       "break the line; truth dashed black (paper Figs. 6 and 9).</div></section>\n";

  h += "<section><h2>Horizontal error</h2>\n<svg class=\"chart\" id=\"chart-error\" "
       "xmlns=\"http://www.w3.org/2000/svg\"></svg>\n<div class=\"cap\">";
  {
    std::string src;
    for (const auto& t : d.tracks)
      if (!t.error_source.empty()) src += (src.empty() ? "" : ", ") + t.method + " (" + t.error_source + ")";
    h += "From the track's error_h_m column (file) or against truth.csv by gps_tow (truth): " +
         html_escape(src.empty() ? std::string("none") : src) +
         ". Paper Figs. 7 and 10. <span id=\"err-cap\"></span>";
  }
  h += "</div></section>\n";

  h += "<section><h2>Satellites per epoch</h2>\n<svg class=\"chart\" id=\"chart-sats\" "
       "xmlns=\"http://www.w3.org/2000/svg\"></svg>\n<div class=\"cap\">num_sats of each track "
       "(paper Figs. 8 and 11); identical curves overlap.</div></section>\n";

  h += "<section><h2>Residuals after optimisation</h2>\n";
  if (d.residuals.empty()) {
    h += "<p class=\"muted\" id=\"no-residuals\">No residuals/ in the result directory.</p>\n";
  } else {
    h += "<div class=\"hists\"><div><svg class=\"chart\" id=\"hist-pseudorange_m\" "
         "xmlns=\"http://www.w3.org/2000/svg\"></svg><div class=\"cap\" id=\"hist-pseudorange_m-cap\"></div></div>"
         "<div><svg class=\"chart\" id=\"hist-doppler_mps\" xmlns=\"http://www.w3.org/2000/svg\"></svg>"
         "<div class=\"cap\" id=\"hist-doppler_mps-cap\"></div></div></div>\n"
         "<div class=\"cap\">Histograms of pseudorange and Doppler factor residuals (paper Fig. 14).</div>\n";
  }
  h += "</section>\n";

  if (!d.pdr_calibration.empty()) {
    h += "<section id=\"pdr-calibration\"><h2>PDR calibration in the graph</h2>\n<h3>Stride scale</h3>\n";
    h += detail::calibration_svg(d.pdr_calibration, true, "chart-stride-scale");
    h += "\n<h3>Heading offset [deg]</h3>\n";
    h += detail::calibration_svg(d.pdr_calibration, false, "chart-heading-offset");
    h += "\n<div class=\"cap\">Per calibration block: the stride scale that multiplies every PDR step length and the "
         "offset added to every PDR heading, estimated in the factor graph, with ±1σ bands from the marginals "
         "(pdr_calibration/&lt;METHOD&gt;.csv):";
    for (const auto& c : d.pdr_calibration)
      h += " <span class=\"sw\" style=\"background:" + method_colour(c.method) + "\"></span> " + html_escape(c.method);
    h += ".</div></section>\n";
  }

  h += "<section><h2>Statistics of the horizontal error</h2>\n<table id=\"stats\">\n<thead><tr>"
       "<th>method</th><th>RMSE [m]</th><th>mean [m]</th><th>std [m]</th><th>max [m]</th>"
       "<th>availability</th><th>RMSE improvement over FGO [%]</th></tr></thead>\n<tbody>\n";
  for (const auto& r : d.summary) {
    h += "<tr data-method=\"" + html_escape(r.method) + "\"><td><span class=\"sw\" style=\"background:" +
         method_colour(r.method) + "\"></span> " + html_escape(r.method) + "</td><td>" +
         detail::cell(r.rmse_m, 2) + "</td><td>" + detail::cell(r.mean_m, 2) + "</td><td>" +
         detail::cell(r.std_m, 2) + "</td><td>" + detail::cell(r.max_m, 2) + "</td><td>" +
         detail::cell(r.availability, 3) + "</td><td>" + detail::cell(r.improvement_rmse_pct, 1) +
         "</td></tr>\n";
  }
  h += "</tbody></table>\n<div class=\"cap\">From summary.csv (paper Tables 2-5).</div></section>\n";

  h += "<section><details id=\"run-details\"><summary><b>Run</b>";
  if (!d.run_json) h += " <span class=\"muted\">(no run.json)</span>";
  h += "</summary>\n";
  if (d.run_json) h += "<pre id=\"run-json\">" + html_escape(*d.run_json) + "</pre>\n";
  h += "<p class=\"muted\">Files read: summary.csv (" + std::to_string(d.summary.size()) + " rows)";
  for (const auto& t : d.tracks)
    h += ", tracks/" + html_escape(t.method) + ".csv (" + std::to_string(t.epochs.size()) + " epochs)";
  if (!d.truth.empty()) h += ", truth.csv (" + std::to_string(d.truth.size()) + " samples)";
  for (const auto& r : d.residuals)
    h += ", residuals/" + html_escape(r.method) + ".csv (" +
         std::to_string(r.pseudorange_m.size() + r.doppler_mps.size()) + " values)";
  h += ".</p></details></section>\n</main>\n";

  h += "<script type=\"application/json\" id=\"report-data\">";
  h += detail::data_json(d, o);
  h += "</script>\n<script>";
  h += detail::kMainJs1;
  h += detail::kMainJs2;
  h += "</script>\n</body>\n</html>\n";
  return h;
}

/// Reads the result directory `dir` and writes `dir/<options.output_file>` (report.html) through
/// io::write_output (complete or not at all; a symbolic link is followed). canyon::Error naming the
/// file when summary.csv or every track is missing, or when the page cannot be written.
/// The page may not be (e.g. through a symbolic link) a file the report reads.
inline void write_html_report(const std::string& dir, const ReportOptions& options = {}) {
  namespace fs = std::filesystem;
  const ReportData d = read_report_data(dir, options);
  const fs::path base(dir.empty() ? "." : dir);
  const std::string path = (base / options.output_file).string();
  std::vector<io::NamedPath> read;
  for (const char* f : {"summary.csv", "truth.csv", "run.json"}) read.push_back({"of the report", (base / f).string()});
  for (const char* sub : {"tracks", "residuals", "pdr_calibration"}) {
    std::error_code ec;
    for (fs::directory_iterator it(base / sub, ec), end; !ec && it != end; it.increment(ec))
      read.push_back({"of the report", it->path().string()});
  }
  const io::OutputTarget out = io::check_output(path, "report");
  io::check_not_inputs({out}, read);
  io::write_text_output(path, "report", render_html_report(d, options));
}

}  // namespace canyon::report
