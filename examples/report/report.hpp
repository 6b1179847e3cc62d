// SPDX-License-Identifier: MIT
#pragma once
/// \file report.hpp
/// The report of `canyon compare` / `canyon report DIR`: one self-contained HTML page
/// (`DIR/report.html`) drawn from the result directory that `canyon compare --out DIR` writes. Part
/// of the canyon tool (library `canyon_report`), not of the header-only library: the page's HTML,
/// CSS and script are the asset files in `assets/`, embedded at build time.
///
/// Layout read (exactly):
///   - `DIR/summary.csv` (required): `method,rmse_m,mean_m,std_m,max_m,availability,improvement_rmse_pct`
///     (blank without truth); further columns by name (below)
///   - `DIR/tracks/<METHOD>.csv` (at least one): `gps_week,gps_tow,lat_deg,lon_deg,num_sats,status`
///     are read (other columns of the layout are allowed and ignored; `height_m` is used when present),
///     `error_h_m` used when present; `status` is `ok`, `motion_only`, `suspect` (a position failing an
///     integrity check, methods/integrity.hpp; drawn like the others) or `no_solution`.
///   - `DIR/truth.csv` (optional): `gps_tow,lat_deg,lon_deg,height_m`; its GPS week is the one that
///     puts each time of week nearest to the first track epoch.
///   - `DIR/residuals/<METHOD>.csv` (optional): `kind,value`, kind `pseudorange_m` or `doppler_mps`
///   - `DIR/run.json` (optional): shown verbatim (HTML-escaped) in a details section.
///   - `DIR/satellites.csv` (optional): `gps_week,gps_tow,sat,elevation_deg,azimuth_deg,cn0_dbhz,used,nlos`
///     (nlos 1/0 or blank), drawn as a sky plot and C/N0 against time.
///   - residuals may carry `gps_tow,sat` (drawn per satellite against time); summary.csv's further
///     columns are read by name when present (p50_m, p95_m, gsdc_score_m, frac_*, pr_*, doppler_*,
///     diff_*, note); tracks' sigma_h_m and error_e_m/error_n_m/error_up_m when present.
///   - `DIR/pdr_calibration/<METHOD>.csv` (optional, FGO-PDR methods): `tow_begin_s,tow_end_s,stride_scale,
///     stride_scale_sigma,heading_offset_deg,heading_offset_sigma_deg` (methods/solution_io.hpp), drawn as
///     the stride scale and heading offset against time with their ±1σ bands.
///
/// A track without `error_h_m` gets its errors against truth.csv from the library's evaluation
/// (methods::horizontal_error_m at io::TruthTrack::interpolate, within methods::kMaxTruthGap_s), the
/// same computation as summary.csv's.
///
/// The page (paper Section IV: Figs. 6/9 trajectories on OpenStreetMap, Figs. 7/10 horizontal error,
/// Figs. 8/11 satellites, Fig. 14 residual histograms, Tables 2-5 statistics): tracks on a map drawn in
/// SVG over optional raster tiles (loaded only when `navigator.onLine`, failures hidden, so the tracks
/// show offline); with truth the horizontal error against time, its CDF, east/north/up errors and σ_h
/// against error; without truth a note and each method's distance from a reference method; a sky
/// plot, C/N0 and residuals per satellite (with satellites.csv and per-satellite residuals);
/// satellites per epoch, residual histograms, the statistics tables, a legend with a toggle per method.
/// docs/report.md describes every panel. Everything inline: no external script, style
/// or font; the data are embedded as JSON. The page's own script counts script errors into
/// `<body data-js-errors="N">` and sets `data-report-ready="1"` when it has drawn everything.
///
/// \code
///   canyon::report::write_html_report("out/campus");   // writes out/campus/report.html
/// \endcode

#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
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
  /// truth sample within reach has no error. The default is summary.csv's.
  double truth_max_gap_s = methods::kMaxTruthGap_s;
  /// run.json larger than this is cut (the page says so).
  std::size_t max_run_json_bytes = std::size_t{1} << 20;
};

/// The methods in the paper's order (Tables 2-5) with the two baselines first, then canyon's two with TDCP.
const std::vector<std::string>& method_names();

/// The paper's colours (Figs. 6, 7, 9, 10: FGO red, EKF-PDR green, FGO-CV light pink, FGO-CV-SMM pink,
/// FGO-PDR light orange, FGO-PDR-SMM orange, FGO-PDR-CV light blue, FGO-PDR-CV-SMM blue); truth black;
/// the baselines WLS grey and PDR brown, FGO-TDCP-CV-SMM purple and FGO-PDR-TDCP-CV-SMM cyan (our
/// choice). Unknown names: dark grey.
std::string method_colour(std::string_view method);

/// Solution status of one epoch of a track.
enum class EpochStatus { ok, motion_only, no_solution, suspect };

/// One epoch of a method's track (what the page uses of it).
struct TrackEpoch {
  int gps_week = 0;
  double gps_tow_s = 0;
  double lat_deg = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no position
  double lon_deg = std::numeric_limits<double>::quiet_NaN();
  double height_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no height_m column or blank
  double num_sats = std::numeric_limits<double>::quiet_NaN();
  double error_h_m = std::numeric_limits<double>::quiet_NaN();  ///< from the file or against truth
  /// East, north and up error (m, local ENU at the truth): the track's error_e_m/error_n_m/error_up_m
  /// columns when present, else against truth like error_h_m (up NaN without heights).
  double error_e_m = std::numeric_limits<double>::quiet_NaN();
  double error_n_m = std::numeric_limits<double>::quiet_NaN();
  double error_up_m = std::numeric_limits<double>::quiet_NaN();
  double sigma_h_m = std::numeric_limits<double>::quiet_NaN();  ///< the track's sigma_h_m column, NaN if none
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
  /// Median and 95th percentile of the horizontal error and the GSDC score (their mean): the columns
  /// p50_m, p95_m, gsdc_score_m when summary.csv has them, else from the track's errors (nearest rank).
  double p50_m = std::numeric_limits<double>::quiet_NaN();
  double p95_m = std::numeric_limits<double>::quiet_NaN();
  double gsdc_score_m = std::numeric_limits<double>::quiet_NaN();
  /// Every other numeric column of the row by name (e.g. frac_ok, pr_rms_m, diff_rms_m); blank: NaN.
  std::vector<std::pair<std::string, double>> columns;
  std::string diff_reference;  ///< column diff_reference: the method distances are measured from
  std::string note;            ///< column note, e.g. "not run: no IMU data"
  /// The value of `columns` named `name`, NaN when absent.
  double column(std::string_view name) const {
    for (const auto& [n, v] : columns)
      if (n == name) return v;
    return std::numeric_limits<double>::quiet_NaN();
  }
};

/// One residual with its epoch and satellite (residuals/<METHOD>.csv columns gps_tow, sat).
struct SatelliteResidual {
  double gps_tow_s = std::numeric_limits<double>::quiet_NaN();
  std::string sat;  ///< "G05", "C23"
  bool doppler = false;  ///< false: pseudorange (m), true: Doppler (m/s)
  double value = std::numeric_limits<double>::quiet_NaN();
};

/// One method's residuals after optimisation (paper Fig. 14).
struct MethodResiduals {
  std::string method;
  std::vector<double> pseudorange_m;
  std::vector<double> doppler_mps;
  /// The rows that name their epoch and satellite (empty for a file without gps_tow, sat).
  std::vector<SatelliteResidual> per_satellite;
};

/// One prepared measurement of one epoch (satellites.csv).
struct SatelliteObservation {
  int gps_week = 0;
  double gps_tow_s = 0;
  std::string sat;
  double elevation_deg = std::numeric_limits<double>::quiet_NaN();
  double azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double cn0_dbhz = std::numeric_limits<double>::quiet_NaN();
  bool used = false;
  int nlos = -1;  ///< 1 NLOS, 0 line of sight, -1 unknown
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
  io::TruthTrack truth;             ///< sorted by time; empty without truth.csv
  std::vector<MethodResiduals> residuals;
  std::optional<std::string> run_json;
  std::vector<PdrCalibrationSeries> pdr_calibration;  ///< in method_names() order
  std::vector<SatelliteObservation> satellites;       ///< satellites.csv; empty without it
  /// True when the epochs carry no GPS week (week 0 throughout, e.g. smartLoc's relative times).
  bool relative_times = false;
  /// Human-readable notes about omitted or odd parts (shown on the page).
  std::vector<std::string> notes;
};

/// Reads a result directory (layout in the file comment). canyon::Error naming the file when
/// summary.csv is missing or no track file exists; ParseError for malformed files; missing optional
/// parts are noted in ReportData::notes.
ReportData read_report_data(const std::string& dir, const ReportOptions& options = {});

/// The page for `d` as one HTML string.
std::string render_html_report(const ReportData& d, const ReportOptions& options = {});

/// Reads the result directory `dir` and writes `dir/<options.output_file>` (report.html) through
/// io::write_output (complete or not at all; a symbolic link is followed). canyon::Error naming the
/// file when summary.csv or every track is missing, or when the page cannot be written.
/// The page may not be (e.g. through a symbolic link) a file the report reads.
void write_html_report(const std::string& dir, const ReportOptions& options = {});

}  // namespace canyon::report
