// SPDX-License-Identifier: MIT
// The page's data as JSON (nlohmann-json): the tracks, truth, residual histograms and tile settings
// that assets/report.js draws.

#include "report/detail.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace canyon::report::detail {
namespace {

using Json = nlohmann::ordered_json;

/// `v` rounded to `decimals` decimals (the correctly rounded decimal, so the page holds exactly that
/// text), a whole number as an integer, null when not finite.
Json rounded(double v, int decimals) {
  if (!std::isfinite(v)) return nullptr;
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  double x = v;
  if (r.ec == std::errc()) std::from_chars(buf, r.ptr, x);
  if (std::fabs(x) < 9.0e15 && x == std::floor(x)) return static_cast<std::int64_t>(x);
  return x;
}

/// Histograms of one residual kind over all methods that have any, on shared bins.
Json histogram(const ReportData& d, bool pseudorange, const ReportOptions& o) {
  auto values = [&](const MethodResiduals& r) -> const std::vector<double>& {
    return pseudorange ? r.pseudorange_m : r.doppler_mps;
  };
  Json h;
  h["kind"] = pseudorange ? "pseudorange_m" : "doppler_mps";
  h["label"] = pseudorange ? "pseudorange residual [m]" : "Doppler residual [m/s]";
  std::vector<double> pooled;
  for (const auto& r : d.residuals)
    for (double v : values(r)) pooled.push_back(std::fabs(v));
  if (pooled.empty()) {
    h["series"] = Json::array();
    return h;
  }
  const double cov = std::clamp(o.histogram_coverage, 0.5, 1.0);
  const std::size_t k = std::min(pooled.size() - 1, static_cast<std::size_t>(cov * static_cast<double>(pooled.size() - 1)));
  std::nth_element(pooled.begin(), pooled.begin() + static_cast<std::ptrdiff_t>(k), pooled.end());
  const double half = nice_ceil(pooled[k] > 0 ? pooled[k] : 1.0);
  const int bins = std::max(4, o.histogram_bins);
  const double width = 2 * half / bins;
  h["lo"] = rounded(-half, 6);
  h["hi"] = rounded(half, 6);
  h["bins"] = bins;
  h["series"] = Json::array();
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
    h["series"].push_back(Json{{"name", r.method}, {"n", v.size()}, {"below", below}, {"above", above},
                               {"mean", rounded(mean, 4)}, {"std", rounded(sd, 4)}, {"counts", counts}});
  }
  return h;
}

/// One method's track: times since `t0_s`, positions (1e-8 deg is 1 mm: enough for a map), errors to
/// the millimetre, satellites and the motion_only flags.
Json method_json(const MethodTrack& t, double t0_s, const MethodTrack* ref) {
  Json m{{"name", t.method}, {"colour", method_colour(t.method)}, {"error_source", t.error_source}};
  for (const char* key : {"t", "lat", "lon", "err", "sats", "motion_only", "err_e", "err_n", "err_u", "sigma_h"})
    m[key] = Json::array();
  for (const auto& e : t.epochs) {
    m["t"].push_back(rounded(e.gps_week * 604800.0 + e.gps_tow_s - t0_s, 3));
    m["lat"].push_back(rounded(e.lat_deg, 8));
    m["lon"].push_back(rounded(e.lon_deg, 8));
    m["err"].push_back(rounded(e.error_h_m, 3));
    m["sats"].push_back(rounded(e.num_sats, 0));
    m["motion_only"].push_back(e.status == EpochStatus::motion_only ? 1 : 0);
    m["err_e"].push_back(rounded(e.error_e_m, 3));
    m["err_n"].push_back(rounded(e.error_n_m, 3));
    m["err_u"].push_back(rounded(e.error_up_m, 3));
    m["sigma_h"].push_back(rounded(e.sigma_h_m, 3));
  }
  m["diff"] = Json::array();
  if (ref && ref != &t)
    for (double v : track_differences_m(t, *ref)) m["diff"].push_back(rounded(v, 3));
  return m;
}

/// Seconds since `t0_s` of a time of week without a week: the week that puts it nearest to t0.
double relative_tow(double tow_s, double t0_s) {
  const double week = std::floor(t0_s / 604800.0);
  double t = week * 604800.0 + tow_s - t0_s;
  if (t > 302400.0) t -= 604800.0;
  if (t < -302400.0) t += 604800.0;
  return t;
}

/// satellites.csv per satellite in time order: t, elevation, azimuth, C/N0, used, nlos (null unknown).
Json sky_json(const std::vector<SatelliteObservation>& obs, double t0_s) {
  std::map<std::string, Json> per;
  bool nlos_known = false;
  for (const auto& o : obs) {
    Json& s = per[o.sat];
    if (s.is_null()) {
      s = Json{{"sat", o.sat}};
      for (const char* key : {"t", "el", "az", "cn0", "used", "nlos"}) s[key] = Json::array();
    }
    s["t"].push_back(rounded(o.gps_week * 604800.0 + o.gps_tow_s - t0_s, 3));
    s["el"].push_back(rounded(o.elevation_deg, 2));
    s["az"].push_back(rounded(o.azimuth_deg, 2));
    s["cn0"].push_back(rounded(o.cn0_dbhz, 1));
    s["used"].push_back(o.used ? 1 : 0);
    s["nlos"].push_back(o.nlos < 0 ? Json(nullptr) : Json(o.nlos));
    nlos_known = nlos_known || o.nlos >= 0;
  }
  Json sats = Json::array();
  for (auto& [name, s] : per) sats.push_back(std::move(s));
  return Json{{"nlos_known", nlos_known}, {"sats", std::move(sats)}};
}

/// Residuals per method, kind and satellite in file order: {name, pr: {sat: [[t...], [v...]]}, dop: ...}.
Json satellite_residuals_json(const std::vector<MethodResiduals>& all, double t0_s) {
  Json out = Json::array();
  for (const auto& r : all) {
    if (r.per_satellite.empty()) continue;
    Json m{{"name", r.method}, {"pr", Json::object()}, {"dop", Json::object()}};
    for (const auto& x : r.per_satellite) {
      Json& s = m[x.doppler ? "dop" : "pr"][x.sat];
      if (s.is_null()) s = Json::array({Json::array(), Json::array()});
      s[0].push_back(rounded(relative_tow(x.gps_tow_s, t0_s), 3));
      s[1].push_back(rounded(x.value, x.doppler ? 4 : 3));
    }
    out.push_back(std::move(m));
  }
  return out;
}

Json truth_json(const io::TruthTrack& truth) {
  if (truth.empty()) return nullptr;
  Json t{{"name", "truth"}, {"colour", method_colour("truth")}, {"lat", Json::array()}, {"lon", Json::array()}};
  for (const auto& p : truth.points) {
    t["lat"].push_back(rounded(p.lat_deg, 8));
    t["lon"].push_back(rounded(p.lon_deg, 8));
  }
  return t;
}

}  // namespace

std::string data_json(const ReportData& d, const ReportOptions& o) {
  // Time axis: seconds since the earliest epoch of any method, weeks included.
  double t0 = std::numeric_limits<double>::infinity();
  for (const auto& t : d.tracks)
    for (const auto& e : t.epochs) t0 = std::min(t0, e.gps_week * 604800.0 + e.gps_tow_s);
  if (!std::isfinite(t0)) t0 = 0;
  Json j;
  j["methods"] = Json::array();
  const bool errors = std::any_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) { return !t.error_source.empty(); });
  const MethodTrack* ref = errors || d.tracks.size() < 2 ? nullptr : difference_reference(d);
  for (const auto& t : d.tracks) j["methods"].push_back(method_json(t, t0, ref));
  j["diff_reference"] = ref ? Json(ref->method) : Json(nullptr);
  j["truth"] = truth_json(d.truth);
  j["hist"] = Json::array();
  for (const bool pseudorange : {true, false}) {
    Json h = histogram(d, pseudorange, o);
    if (!h["series"].empty()) j["hist"].push_back(std::move(h));  // a kind no method has: no panel
  }
  j["sky"] = d.satellites.empty() ? Json(nullptr) : sky_json(d.satellites, t0);
  j["satres"] = satellite_residuals_json(d.residuals, t0);
  j["tiles"] = Json{{"enabled", o.map_tiles}, {"url", o.tile_url}, {"attribution", o.tile_attribution}};
  // '<', '>' and '&' occur only inside strings in JSON text, so escaping them everywhere keeps the
  // JSON equal and lets it sit inside <script> ("</script>" cannot appear).
  const std::string text = j.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') out += "\\u003c";
    else if (c == '>') out += "\\u003e";
    else if (c == '&') out += "\\u0026";
    else out += c;
  }
  return out;
}

}  // namespace canyon::report::detail
