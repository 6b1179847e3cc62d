// SPDX-License-Identifier: MIT
// The readers of the `canyon compare --out DIR` layout (report.hpp) and the errors of tracks that
// carry none, from the library's evaluation.

#include "report/detail.hpp"
#include "report/report.hpp"

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace canyon::report {
namespace {

namespace fs = std::filesystem;
constexpr double kSecondsPerWeek = 604800.0;

bool file_exists(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::vector<SummaryRow> read_summary(const std::string& path) {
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
    detail::read_summary_extras(csv, r);
    rows.push_back(std::move(r));
  }
  return rows;
}

/// Latitude and longitude (deg) of the row, checked; a longitude over 180 deg is wrapped to below it.
void read_lat_lon(const io::CsvReader& csv, std::size_t c_lat, std::size_t c_lon, double& lat_deg, double& lon_deg) {
  lat_deg = csv.number(c_lat);
  lon_deg = csv.number(c_lon);
  if (!(std::fabs(lat_deg) <= 90)) csv.bad(c_lat, "latitude outside -90..90");
  if (!(std::fabs(lon_deg) <= 360)) csv.bad(c_lon, "longitude outside -360..360");
  if (lon_deg > 180) lon_deg -= 360;
}

EpochStatus parse_status(const io::CsvReader& csv, std::size_t c_status) {
  const std::string_view st = io::trim(csv.str(c_status));
  if (st == "ok") return EpochStatus::ok;
  if (st == "motion_only") return EpochStatus::motion_only;
  if (st == "no_solution") return EpochStatus::no_solution;
  if (st == "suspect") return EpochStatus::suspect;
  csv.bad(c_status, "status must be ok, motion_only, suspect or no_solution");
  return EpochStatus::no_solution;
}

MethodTrack read_track(const std::string& path, const std::string& method) {
  auto csv = io::CsvReader::open(path);
  const auto c_week = csv.column("gps_week"), c_tow = csv.column("gps_tow");
  const auto c_lat = csv.column("lat_deg"), c_lon = csv.column("lon_deg");
  const auto c_sats = csv.column("num_sats"), c_status = csv.column("status");
  const auto c_h = csv.find_column("height_m"), c_err = csv.find_column("error_h_m");
  const auto c_sig = csv.find_column("sigma_h_m"), c_e = csv.find_column("error_e_m");
  const auto c_n = csv.find_column("error_n_m"), c_u = csv.find_column("error_up_m");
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
    e.status = parse_status(csv, c_status);
    if (e.status != EpochStatus::no_solution && !csv.blank(c_lat) && !csv.blank(c_lon)) {
      read_lat_lon(csv, c_lat, c_lon, e.lat_deg, e.lon_deg);
      if (c_h) e.height_m = csv.number(*c_h);
    }
    e.num_sats = csv.number(c_sats);
    if (c_err && e.status != EpochStatus::no_solution) e.error_h_m = csv.number(*c_err);
    if (e.status != EpochStatus::no_solution) {
      if (c_sig) e.sigma_h_m = csv.number(*c_sig);
      if (c_e) e.error_e_m = csv.number(*c_e);
      if (c_n) e.error_n_m = csv.number(*c_n);
      if (c_u) e.error_up_m = csv.number(*c_u);
    }
    t.epochs.push_back(e);
  }
  return t;
}

/// truth.csv of the layout (time of week only) as a TruthTrack sorted by time: each time of week
/// gets the GPS week that puts it nearest to `reference` (the first track epoch), so a run across a
/// week boundary keeps its order. Rows without a position are gaps and are skipped.
io::TruthTrack read_truth_csv(const std::string& path, const gnss::GpsTime& reference) {
  auto csv = io::CsvReader::open(path);
  const auto c_tow = csv.column("gps_tow"), c_lat = csv.column("lat_deg"), c_lon = csv.column("lon_deg");
  const auto c_h = csv.find_column("height_m");
  io::TruthTrack truth;
  truth.source = path;
  truth.format = "canyon compare truth.csv";
  const int week0 = reference.week();
  const double ref_tow_s = reference.tow_s();
  while (csv.next()) {
    if (csv.blank(c_lat) || csv.blank(c_lon)) continue;
    io::TruthPoint p;
    p.line = csv.line();
    const double tow = csv.required_number(c_tow);
    if (!(tow >= 0 && tow < 604800.5)) csv.bad(c_tow, "time of week outside 0..604800 s");
    const int week = tow - ref_tow_s > kSecondsPerWeek / 2    ? week0 - 1
                     : ref_tow_s - tow > kSecondsPerWeek / 2 ? week0 + 1
                                                              : week0;
    p.time = gnss::GpsTime::from_week_tow(week, tow);
    read_lat_lon(csv, c_lat, c_lon, p.lat_deg, p.lon_deg);
    p.height_m = c_h ? csv.number(*c_h) : NAN;
    if (std::isfinite(p.height_m))
      p.ecef_m = gnss::geodetic_to_ecef({p.lat_deg * gnss::kDegToRad, p.lon_deg * gnss::kDegToRad, p.height_m});
    truth.points.push_back(p);
  }
  std::stable_sort(truth.points.begin(), truth.points.end(),
                   [](const io::TruthPoint& a, const io::TruthPoint& b) { return a.time < b.time; });
  return truth;
}

/// Errors of a track against truth interpolated at the epoch, as summary.csv computes them: the
/// track's position (at its own height, else the truth's, else 0 m). `horizontal`: also error_h_m (a
/// track without that column); east/north/up only where the track has no columns of them.
void errors_against_truth(MethodTrack& t, const io::TruthTrack& truth, double max_gap_s, bool horizontal) {
  if (horizontal) t.error_source = "truth";
  for (auto& e : t.epochs) {
    if (e.status == EpochStatus::no_solution || !std::isfinite(e.lat_deg) || !std::isfinite(e.lon_deg)) continue;
    const auto tp = truth.interpolate(gnss::GpsTime::from_week_tow(e.gps_week, e.gps_tow_s), max_gap_s);
    if (!tp) continue;
    const double h = std::isfinite(e.height_m) ? e.height_m : std::isfinite(tp->height_m) ? tp->height_m : 0.0;
    const Eigen::Vector3d pos = gnss::geodetic_to_ecef({e.lat_deg * gnss::kDegToRad, e.lon_deg * gnss::kDegToRad, h});
    if (horizontal) e.error_h_m = methods::horizontal_error_m(pos, *tp);
    if (std::isnan(e.error_e_m) && std::isnan(e.error_n_m)) {
      // the east/north parts of horizontal_error_m's difference; up only where the truth has a height
      const bool truth_h = tp->ecef_m.allFinite();
      const Eigen::Vector3d ref =
          truth_h ? tp->ecef_m
                  : gnss::geodetic_to_ecef({tp->lat_deg * gnss::kDegToRad, tp->lon_deg * gnss::kDegToRad, h});
      const Eigen::Vector3d enu = gnss::ecef_to_enu(pos, ref);
      e.error_e_m = enu.x();
      e.error_n_m = enu.y();
      if (truth_h && std::isfinite(e.height_m)) e.error_up_m = enu.z();
    }
  }
}

/// Reads a PDR calibration file (methods/solution_io.hpp, write_pdr_calibration_csv).
PdrCalibrationSeries read_pdr_calibration(const std::string& path, const std::string& method) {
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

/// Reads residuals; kinds other than the two known ones are counted into `other`.
MethodResiduals read_residuals(const std::string& path, const std::string& method, std::size_t& other) {
  auto csv = io::CsvReader::open(path);
  const auto c_kind = csv.column("kind");
  const auto c_value = csv.column("value");
  const auto c_tow = csv.find_column("gps_tow"), c_sat = csv.find_column("sat");
  MethodResiduals r;
  r.method = method;
  while (csv.next()) {
    const std::string_view kind = io::trim(csv.str(c_kind));
    const double v = csv.number(c_value);
    if (!std::isfinite(v)) continue;
    if (kind == "pseudorange_m") r.pseudorange_m.push_back(v);
    else if (kind == "doppler_mps") r.doppler_mps.push_back(v);
    else {
      ++other;
      continue;
    }
    if (c_tow && c_sat && !csv.blank(*c_tow) && !io::trim(csv.str(*c_sat)).empty())
      r.per_satellite.push_back({csv.number(*c_tow), std::string(io::trim(csv.str(*c_sat))), kind == "doppler_mps", v});
  }
  return r;
}

bool is_method_name(const std::string& name) {
  return std::find(method_names().begin(), method_names().end(), name) != method_names().end();
}

/// tracks/<METHOD>.csv for every method that has one; Error listing the expected names when none has.
void read_tracks(ReportData& d, const fs::path& base) {
  const fs::path tracks_dir = base / "tracks";
  for (const auto& m : method_names()) {
    const fs::path p = tracks_dir / (m + ".csv");
    if (file_exists(p)) d.tracks.push_back(read_track(p.string(), m));
  }
  if (d.tracks.empty()) {
    std::string list;
    for (const auto& m : method_names()) list += (list.empty() ? "" : ", ") + m + ".csv";
    throw Error(tracks_dir.string() + "/: no track file (expected one or more of " + list + ")");
  }
  std::error_code ec;
  for (fs::directory_iterator it(tracks_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() == ".csv" && !is_method_name(p.stem().string()))
      d.notes.push_back("tracks/" + p.filename().string() + " ignored: not one of canyon's method names");
  }
}

/// truth.csv, and the errors of every track without its own.
void read_truth_and_errors(ReportData& d, const fs::path& base, const ReportOptions& options) {
  gnss::GpsTime reference{};
  for (const auto& t : d.tracks)
    if (!t.epochs.empty()) {
      reference = gnss::GpsTime::from_week_tow(t.epochs.front().gps_week, t.epochs.front().gps_tow_s);
      break;
    }
  const fs::path truth_path = base / "truth.csv";
  if (file_exists(truth_path)) d.truth = read_truth_csv(truth_path.string(), reference);
  else d.notes.push_back("no truth.csv: no reference track on the map and no error panels; the methods are compared "
                         "with each other instead");
  const bool some_file = std::any_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) { return t.error_source == "file"; });
  for (auto& t : d.tracks) {
    if (t.error_source == "file") {
      if (!d.truth.empty()) errors_against_truth(t, d.truth, options.truth_max_gap_s, false);  // east/north/up
      continue;
    }
    if (d.truth.empty()) {  // without any error at all the note above says it once
      if (some_file) d.notes.push_back(t.method + ": no horizontal error (track has no error_h_m column and there is no truth)");
      continue;
    }
    errors_against_truth(t, d.truth, options.truth_max_gap_s, true);
  }
}

void read_residual_files(ReportData& d, const fs::path& base) {
  std::size_t other_kinds = 0;
  for (const auto& t : d.tracks) {
    const fs::path p = base / "residuals" / (t.method + ".csv");
    if (!file_exists(p)) continue;
    MethodResiduals r = read_residuals(p.string(), t.method, other_kinds);
    // canyon compare writes a file for every method; those without a graph (WLS, PDR, EKF) stay empty.
    if (!r.pseudorange_m.empty() || !r.doppler_mps.empty()) d.residuals.push_back(std::move(r));
  }
  if (d.residuals.empty()) d.notes.push_back("no residuals/ (or all empty): the residual histograms are omitted");
  if (other_kinds > 0)
    d.notes.push_back(std::to_string(other_kinds) +
                      " residual rows of a kind other than pseudorange_m / doppler_mps ignored");
}

void read_run_json(ReportData& d, const fs::path& base, const ReportOptions& options) {
  const fs::path run_path = base / "run.json";
  if (!file_exists(run_path)) return;
  std::string text = io::read_text_file(run_path.string());
  if (text.size() > options.max_run_json_bytes) {
    text.resize(options.max_run_json_bytes);
    d.notes.push_back("run.json cut to " + std::to_string(options.max_run_json_bytes) + " bytes");
  }
  d.run_json = std::move(text);
}

}  // namespace

ReportData read_report_data(const std::string& dir, const ReportOptions& options) {
  ReportData d;
  d.dir = dir;
  const fs::path base(dir.empty() ? std::string(".") : dir);
  const fs::path summary_path = base / "summary.csv";
  if (!file_exists(summary_path))
    throw Error(summary_path.string() + ": missing (canyon report reads the directory written by "
                                        "`canyon compare --out DIR`)");
  d.summary = read_summary(summary_path.string());
  read_tracks(d, base);
  read_truth_and_errors(d, base, options);
  read_residual_files(d, base);
  for (const auto& m : method_names()) {
    const fs::path p = base / "pdr_calibration" / (m + ".csv");
    if (file_exists(p)) d.pdr_calibration.push_back(read_pdr_calibration(p.string(), m));
  }
  read_run_json(d, base, options);
  if (const fs::path p = base / "satellites.csv"; file_exists(p)) d.satellites = detail::read_satellites_csv(p.string());
  else d.notes.push_back("no satellites.csv: no sky plot, C/N0 or per-satellite panels");
  d.relative_times = std::all_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) {
    return std::all_of(t.epochs.begin(), t.epochs.end(), [](const TrackEpoch& e) { return e.gps_week == 0; });
  });
  detail::fill_error_percentiles(d);
  for (const auto& t : d.tracks) {
    const bool listed = std::any_of(d.summary.begin(), d.summary.end(),
                                    [&](const SummaryRow& r) { return r.method == t.method; });
    if (!listed) d.notes.push_back(t.method + " has a track but no row in summary.csv");
  }
  return d;
}

}  // namespace canyon::report
