// SPDX-License-Identifier: MIT
// The parts of the result directory beyond the error statistics: summary.csv's further columns,
// satellites.csv, the error percentiles a summary lacks, and the distances between methods.

#include "report/detail.hpp"
#include "report/report.hpp"

#include <canyon/gnss/frames.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace canyon::report::detail {
namespace {

/// The field as a number, NaN when blank or not a number.
double parse_or_nan(std::string_view s) {
  s = io::trim(s);
  if (s.empty()) return NAN;
  double v = NAN;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() ? v : NAN;
}

Eigen::Vector3d epoch_ecef(const TrackEpoch& e) {
  const double h = std::isfinite(e.height_m) ? e.height_m : 0.0;
  return gnss::geodetic_to_ecef({e.lat_deg * gnss::kDegToRad, e.lon_deg * gnss::kDegToRad, h});
}

std::int64_t epoch_ms(const TrackEpoch& e) { return std::llround((e.gps_week * 604800.0 + e.gps_tow_s) * 1000.0); }

}  // namespace

void read_summary_extras(const io::CsvReader& csv, SummaryRow& r) {
  static const std::vector<std::string_view> shown{"method", "rmse_m", "mean_m", "std_m",
                                                   "max_m",  "availability", "improvement_rmse_pct"};
  const auto& h = csv.header();
  for (std::size_t c = 0; c < h.size(); ++c) {
    const std::string& name = h[c];
    if (std::find(shown.begin(), shown.end(), name) != shown.end()) continue;
    const std::string_view field = io::trim(csv.str(c));
    if (name == "note") r.note = std::string(field);
    else if (name == "diff_reference") r.diff_reference = std::string(field);
    else if (name == "p50_m") r.p50_m = parse_or_nan(field);
    else if (name == "p95_m") r.p95_m = parse_or_nan(field);
    else if (name == "gsdc_score_m") r.gsdc_score_m = parse_or_nan(field);
    else r.columns.emplace_back(name, parse_or_nan(field));
  }
}

std::vector<SatelliteObservation> read_satellites_csv(const std::string& path) {
  auto csv = io::CsvReader::open(path);
  const auto c_week = csv.column("gps_week"), c_tow = csv.column("gps_tow"), c_sat = csv.column("sat");
  const auto c_el = csv.column("elevation_deg"), c_az = csv.column("azimuth_deg"), c_cn0 = csv.column("cn0_dbhz");
  const auto c_used = csv.column("used"), c_nlos = csv.column("nlos");
  std::vector<SatelliteObservation> out;
  while (csv.next()) {
    SatelliteObservation o;
    o.gps_week = static_cast<int>(csv.integer(c_week));
    o.gps_tow_s = csv.required_number(c_tow);
    o.sat = std::string(io::trim(csv.str(c_sat)));
    if (o.sat.empty()) csv.bad(c_sat, "blank satellite");
    o.elevation_deg = csv.number(c_el);
    o.azimuth_deg = csv.number(c_az);
    if (std::isfinite(o.elevation_deg) && !(std::fabs(o.elevation_deg) <= 90)) csv.bad(c_el, "elevation outside -90..90");
    o.cn0_dbhz = csv.number(c_cn0);
    o.used = csv.integer(c_used) != 0;
    if (const auto n = csv.optional_integer(c_nlos)) {
      if (*n != 0 && *n != 1) csv.bad(c_nlos, "nlos must be 0, 1 or blank");
      o.nlos = static_cast<int>(*n);
    }
    out.push_back(std::move(o));
  }
  return out;
}

void fill_error_percentiles(ReportData& d) {
  for (auto& row : d.summary) {
    if (std::isfinite(row.p50_m) && std::isfinite(row.p95_m)) {
      if (!std::isfinite(row.gsdc_score_m)) row.gsdc_score_m = 0.5 * (row.p50_m + row.p95_m);
      continue;
    }
    const auto t = std::find_if(d.tracks.begin(), d.tracks.end(), [&](const MethodTrack& m) { return m.method == row.method; });
    if (t == d.tracks.end()) continue;
    std::vector<double> err;
    for (const auto& e : t->epochs)
      if (std::isfinite(e.error_h_m)) err.push_back(e.error_h_m);
    if (err.empty()) continue;
    row.p50_m = methods::percentile(err, 0.50);  // as summary.csv's (methods::error_stats)
    row.p95_m = methods::percentile(err, 0.95);
    row.gsdc_score_m = 0.5 * (row.p50_m + row.p95_m);
  }
}

std::vector<double> track_differences_m(const MethodTrack& t, const MethodTrack& ref) {
  std::map<std::int64_t, const TrackEpoch*> at;
  for (const auto& e : ref.epochs)
    if (std::isfinite(e.lat_deg) && std::isfinite(e.lon_deg)) at[epoch_ms(e)] = &e;
  std::vector<double> d(t.epochs.size(), NAN);
  for (std::size_t i = 0; i < t.epochs.size(); ++i) {
    const TrackEpoch& e = t.epochs[i];
    if (!std::isfinite(e.lat_deg) || !std::isfinite(e.lon_deg)) continue;
    const auto it = at.find(epoch_ms(e));
    if (it == at.end()) continue;
    io::TruthPoint p;
    p.lat_deg = it->second->lat_deg;
    p.lon_deg = it->second->lon_deg;
    if (std::isfinite(it->second->height_m)) p.ecef_m = epoch_ecef(*it->second);
    d[i] = methods::horizontal_error_m(epoch_ecef(e), p);
  }
  return d;
}

const MethodTrack* difference_reference(const ReportData& d) {
  const auto named = [&](const std::string& name) -> const MethodTrack* {
    for (const auto& t : d.tracks)
      if (t.method == name) return &t;
    return nullptr;
  };
  for (const auto& r : d.summary)
    if (!r.diff_reference.empty())
      if (const MethodTrack* t = named(r.diff_reference)) return t;
  if (const MethodTrack* t = named("FGO-CV-SMM")) return t;
  return d.tracks.empty() ? nullptr : &d.tracks.front();
}

}  // namespace canyon::report::detail
