// SPDX-License-Identifier: MIT
// The page: the report.html asset filled with the parts drawn from ReportData, and its writer.

#include "report/detail.hpp"
#include "report/report.hpp"

#include "report_assets/report_css.hpp"
#include "report_assets/report_html.hpp"
#include "report_assets/report_js.hpp"
#include "report_assets/report_panels_js.hpp"

#include <canyon/io/output_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace canyon::report {
namespace {

namespace fs = std::filesystem;
using detail::cell;
using detail::html_escape;

std::string page_title(const ReportData& d, const ReportOptions& o) {
  if (!o.title.empty()) return o.title;
  std::string name = fs::path(d.dir).filename().string();
  if (name.empty() || name == ".") name = fs::path(d.dir).parent_path().filename().string();
  return "canyon compare: " + (name.empty() ? d.dir : name);
}

std::string first_epoch(const ReportData& d) {
  if (d.tracks.empty() || d.tracks.front().epochs.empty()) return {};
  const auto& e = d.tracks.front().epochs.front();
  if (d.relative_times)
    return " | <span id=\"relative-times\">times relative to the start of the recording (the input gives no GPS "
           "week): first epoch at " + cell(e.gps_tow_s, 1) + " s</span>";
  return " | first epoch: GPS week " + std::to_string(e.gps_week) + ", TOW " + cell(e.gps_tow_s, 1) + " s";
}

std::string error_sources(const ReportData& d);

bool any_epoch(const ReportData& d, bool (*has)(const TrackEpoch&)) {
  for (const auto& t : d.tracks)
    for (const auto& e : t.epochs)
      if (has(e)) return true;
  return false;
}

std::string chart(const std::string& id, const std::string& caption) {
  return "<svg class=\"chart\" id=\"" + id + "\" xmlns=\"http://www.w3.org/2000/svg\"></svg>\n<div class=\"cap\">" +
         caption + "</div>\n";
}

/// The panels that need truth (or error columns), or one note saying why they are absent.
std::string error_panels(const ReportData& d) {
  const bool errors = std::any_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) { return !t.error_source.empty(); });
  if (!errors)
    return "<section id=\"no-truth\"><h2>Errors against ground truth</h2><p class=\"muted\" id=\"no-truth-note\">No "
           "ground truth in this directory (no truth.csv, no error_h_m in the tracks): the horizontal error, its CDF, "
           "the east/north/up errors and the σ consistency are not drawn. The methods are compared with each other "
           "below.</p></section>\n";
  std::string h = "<section><h2>Horizontal error</h2>\n" +
                  chart("chart-error", "From the track's error_h_m column (file) or against truth.csv by gps_tow (truth): " +
                                           error_sources(d) + ". Paper Figs. 7 and 10. <span id=\"err-cap\"></span>") +
                  "</section>\n";
  h += "<section><h2>Error distribution</h2>\n" +
       chart("chart-cdf", "Empirical CDF of the horizontal error of each method: the height of a curve at x is the fraction "
                          "of its epochs (with a position and truth) whose error is at most x; the further left a curve "
                          "rises, the better. Dotted lines: 50 % and 95 %; the table gives P50, P95 and the GSDC score "
                          "(their mean).") +
       "</section>\n";
  if (any_epoch(d, [](const TrackEpoch& e) { return std::isfinite(e.error_e_m); }))
    h += "<section><h2>East, north and up errors</h2>\n" +
         chart("chart-err-e", "East error (estimate minus truth) [m].") + chart("chart-err-n", "North error [m].") +
         chart("chart-err-u", "Up error [m] (absent where the track or the truth has no height). A curve that stays on "
                              "one side of zero is a bias; one that swings is noise or multipath.") +
         "</section>\n";
  if (any_epoch(d, [](const TrackEpoch& e) { return std::isfinite(e.sigma_h_m) && std::isfinite(e.error_h_m); }))
    h += "<section><h2>Is σ<sub>h</sub> honest?</h2>\n" +
         chart("chart-consistency", "Each dot is one epoch: the method's own horizontal 1-σ (x, the track's sigma_h_m) "
                                    "against its actual horizontal error (y). Grey line: error = σ_h = √(σ_E² + σ_N²). For an "
                                    "honest 2-D Gaussian 63 % (circular) to 68 % (one-dimensional) of the dots lie below "
                                    "it and 95-98 % below 2σ_h; dots far above the line are epochs where the method claims more accuracy than it has. <span "
                                    "id=\"consistency-cap\"></span>") +
         "</section>\n";
  return h;
}

/// Inter-method distances (no truth), sky plot and C/N0, residuals per satellite.
std::string comparison_panels(const ReportData& d) {
  std::string h;
  const bool errors = std::any_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) { return !t.error_source.empty(); });
  if (!errors && d.tracks.size() >= 2)
    if (const MethodTrack* ref = detail::difference_reference(d))
      h += "<section id=\"difference-section\"><h2>Distance from " + html_escape(ref->method) + "</h2>\n" +
           chart("chart-diff", "Horizontal distance of each method's position from " + html_escape(ref->method) +
                                   "'s at the same epoch. Without truth this is not an error: it shows where the methods "
                                   "disagree, i.e. where at least one of them is wrong.") +
           "</section>\n";
  if (!d.satellites.empty()) {
    const bool nlos = std::any_of(d.satellites.begin(), d.satellites.end(), [](const SatelliteObservation& o) { return o.nlos >= 0; });
    const std::string colours = nlos ? "blue: line of sight, red: NLOS (from the simulation's signals.csv)"
                                     : "coloured by constellation (G GPS, R GLONASS, E Galileo, C BeiDou, J QZSS); LOS/NLOS "
                                       "unknown for a real log";
    h += "<section id=\"sky-section\"><h2>Satellites: sky plot and signal strength</h2>\n<div class=\"sky\">"
         "<svg class=\"chart\" id=\"chart-sky\" xmlns=\"http://www.w3.org/2000/svg\"></svg><div>" +
         chart("chart-cn0", "C/N0 [dB-Hz] of each satellite against time; " + colours +
                                ". Low C/N0 at high elevation is a sign of a blocked or reflected signal.") +
         "</div></div>\n<div class=\"cap\">Sky plot: each satellite's track in azimuth (north up, east right) and "
         "elevation (centre 90°, rim 0°) over the run, labelled at its last position; " + colours +
         "; thin lines: measurements not used in the single-point solution.</div></section>\n";
  }
  if (std::any_of(d.residuals.begin(), d.residuals.end(), [](const MethodResiduals& r) { return !r.per_satellite.empty(); }))
    h += "<section id=\"satres-section\"><h2>Residuals per satellite</h2>\n<div class=\"ctl\">method <select "
         "id=\"satres-method\"></select> kind <select id=\"satres-kind\"><option value=\"pr\">pseudorange [m]</option>"
         "<option value=\"dop\">Doppler [m/s]</option></select></div>\n" +
         chart("chart-satres", "Post-fit residual (measured minus modelled) of each satellite against time, one colour "
                               "per satellite. A satellite whose residual stays far from zero for a stretch is a likely "
                               "NLOS or multipath signal. <span id=\"satres-cap\"></span>") +
         "</section>\n";
  return h;
}

/// Says whether the num_sats curves coincide (computed, not assumed).
std::string satellites_caption(const ReportData& d) {
  bool same = d.tracks.size() > 1;
  for (std::size_t i = 1; same && i < d.tracks.size(); ++i) {
    const auto& a = d.tracks[0].epochs;
    const auto& b = d.tracks[i].epochs;
    same = a.size() == b.size();
    for (std::size_t k = 0; same && k < a.size(); ++k)
      same = a[k].num_sats == b[k].num_sats || (std::isnan(a[k].num_sats) && std::isnan(b[k].num_sats));
  }
  if (d.tracks.size() < 2) return "num_sats of the track (paper Figs. 8 and 11).";
  return same ? "num_sats of each track (paper Figs. 8 and 11): every method used the same number at every epoch, so the "
                "curves coincide."
              : "num_sats of each track (paper Figs. 8 and 11): the methods differ in how many measurements they kept "
                "(outlier rejection, robust weights, epochs without a solution).";
}

std::string notes_list(const ReportData& d) {
  if (d.notes.empty()) return {};
  std::string h = "<ul class=\"notes\" id=\"notes\">\n";
  for (const auto& n : d.notes) h += "<li>" + html_escape(n) + "</li>\n";
  return h + "</ul>\n";
}

std::string error_sources(const ReportData& d) {
  std::string src;
  for (const auto& t : d.tracks)
    if (!t.error_source.empty()) src += (src.empty() ? "" : ", ") + t.method + " (" + t.error_source + ")";
  return html_escape(src.empty() ? std::string("none") : src);
}

std::string residual_panels(const ReportData& d) {
  if (d.residuals.empty()) return "<p class=\"muted\" id=\"no-residuals\">No residuals/ in the result directory.</p>\n";
  const auto any = [&](bool doppler) {
    return std::any_of(d.residuals.begin(), d.residuals.end(),
                       [&](const MethodResiduals& r) { return !(doppler ? r.doppler_mps : r.pseudorange_m).empty(); });
  };
  const auto panel = [](const char* kind) {
    return std::string("<div><svg class=\"chart\" id=\"hist-") + kind + "\" xmlns=\"http://www.w3.org/2000/svg\"></svg>"
           "<div class=\"cap\" id=\"hist-" + kind + "-cap\"></div></div>";
  };
  std::string h = "<div class=\"hists\">";
  if (any(false)) h += panel("pseudorange_m");
  if (any(true)) h += panel("doppler_mps");
  h += "</div>\n<div class=\"cap\">Histograms of the pseudorange and Doppler factor residuals (paper Fig. 14): a "
       "narrow peak at zero with thin tails is a consistent fit; a long one-sided tail is NLOS delay.";
  if (!any(true)) h += " <span id=\"no-doppler\">No method has Doppler residuals (no Doppler factors in these runs), so "
                       "there is no Doppler histogram.</span>";
  return h + "</div>\n";
}

std::string calibration_section(const ReportData& d) {
  if (d.pdr_calibration.empty()) return {};
  std::string h = "<section id=\"pdr-calibration\"><h2>PDR calibration in the graph</h2>\n<h3>Stride scale</h3>\n";
  h += detail::calibration_svg(d.pdr_calibration, true, "chart-stride-scale");
  h += "\n<h3>Heading offset [deg]</h3>\n";
  h += detail::calibration_svg(d.pdr_calibration, false, "chart-heading-offset");
  h += "\n<div class=\"cap\">Per calibration block: the stride scale that multiplies every PDR step length and the "
       "offset added to every PDR heading, estimated in the factor graph, with ±1σ bands from the marginals "
       "(pdr_calibration/&lt;METHOD&gt;.csv):";
  for (const auto& c : d.pdr_calibration)
    h += " <span class=\"sw\" style=\"background:" + method_colour(c.method) + "\"></span> " + html_escape(c.method);
  return h + ".</div></section>\n";
}

bool has_track(const ReportData& d, const std::string& method) {
  return std::any_of(d.tracks.begin(), d.tracks.end(), [&](const MethodTrack& t) { return t.method == method; });
}

std::string method_cell(const std::string& method) {
  return "<td><span class=\"sw\" style=\"background:" + method_colour(method) + "\"></span> " + html_escape(method) + "</td>";
}

/// The error table: one row per method that has a track; the others once, in a line below.
std::string summary_rows(const ReportData& d) {
  std::string h;
  for (const auto& r : d.summary) {
    if (!has_track(d, r.method)) continue;
    h += "<tr data-method=\"" + html_escape(r.method) + "\">" + method_cell(r.method) + "<td>" + cell(r.rmse_m, 2) +
         "</td><td>" + cell(r.mean_m, 2) + "</td><td>" + cell(r.std_m, 2) + "</td><td>" + cell(r.max_m, 2) + "</td><td>" +
         cell(r.p50_m, 2) + "</td><td>" + cell(r.p95_m, 2) + "</td><td>" + cell(r.gsdc_score_m, 2) + "</td><td>" +
         cell(r.availability, 3) + "</td><td>" + cell(r.improvement_rmse_pct, 1) + "</td></tr>\n";
  }
  return h;
}

std::string not_run(const ReportData& d) {
  std::string h;
  for (const auto& r : d.summary)
    if (!has_track(d, r.method))
      h += "<li data-method=\"" + html_escape(r.method) + "\">" + html_escape(r.method) + ": " +
           html_escape(r.note.empty() ? std::string("not run") : r.note) + "</li>";
  return h.empty() ? "" : "<ul class=\"notes\" id=\"not-run\">" + h + "</ul>\n";
}

/// The error table (paper Tables 2-5), or without any error figure a note and the methods not run.
std::string stats_section(const ReportData& d) {
  const bool errors = std::any_of(d.tracks.begin(), d.tracks.end(), [](const MethodTrack& t) { return !t.error_source.empty(); }) ||
                      std::any_of(d.summary.begin(), d.summary.end(), [](const SummaryRow& r) { return std::isfinite(r.rmse_m); });
  if (!errors)
    return "<section><h2>Methods</h2><p class=\"muted\" id=\"no-error-table\">No error statistics without ground truth "
           "(summary.csv's error columns are blank); availability, residuals and distances are in the next table.</p>\n" +
           not_run(d) + "</section>\n";
  return "<section><h2>Statistics of the horizontal error</h2>\n<table id=\"stats\">\n<thead><tr><th>method</th><th>RMSE "
         "[m]</th><th>mean [m]</th><th>std [m]</th><th>max [m]</th><th>P50 [m]</th><th>P95 [m]</th><th>GSDC score "
         "[m]</th><th>availability</th><th>RMSE improvement over FGO [%]</th></tr></thead>\n<tbody>\n" +
         summary_rows(d) + "</tbody></table>\n" + not_run(d) +
         "<div class=\"cap\">From summary.csv (paper Tables 2-5); P50 and P95: median and 95th percentile of the horizontal "
         "error, GSDC score: their mean (the Google Smartphone Decimeter Challenge metric); summary.csv's columns when "
         "present, else from the tracks' errors.</div></section>\n";
}

/// The table that needs no truth: availability, residual statistics, distance from the reference.
std::string run_table(const ReportData& d) {
  const bool any = std::any_of(d.summary.begin(), d.summary.end(), [](const SummaryRow& r) { return !r.columns.empty(); });
  if (!any) return {};
  std::string h = "<section><h2>Availability and residuals</h2>\n<table id=\"run-stats\"><thead><tr><th>method</th>"
                  "<th>ok</th><th>motion only</th><th>suspect</th><th>no solution</th><th>pseudorange RMS [m]</th>"
                  "<th>|pr| P95 [m]</th><th>Doppler RMS [m/s]</th><th>|Doppler| P95 [m/s]</th><th>distance from</th>"
                  "<th>distance RMS [m]</th><th>distance P95 [m]</th></tr></thead><tbody>\n";
  for (const auto& r : d.summary) {
    if (!has_track(d, r.method)) continue;
    h += "<tr data-method=\"" + html_escape(r.method) + "\">" + method_cell(r.method);
    for (const char* c : {"frac_ok", "frac_motion_only", "frac_suspect", "frac_no_solution"}) h += "<td>" + cell(r.column(c), 3) + "</td>";
    for (const char* c : {"pr_rms_m", "pr_p95_abs_m"}) h += "<td>" + cell(r.column(c), 2) + "</td>";
    for (const char* c : {"doppler_rms_mps", "doppler_p95_abs_mps"}) h += "<td>" + cell(r.column(c), 3) + "</td>";
    h += "<td>" + html_escape(r.diff_reference.empty() ? std::string("–") : r.diff_reference) + "</td><td>" +
         cell(r.column("diff_rms_m"), 2) + "</td><td>" + cell(r.column("diff_p95_m"), 2) + "</td></tr>\n";
  }
  return h + "</tbody></table>\n<div class=\"cap\">From summary.csv: fractions of epochs by status (suspect: a "
             "position failing an integrity check); RMS and 95th percentile of the absolute post-fit residuals; the "
             "horizontal distance from the reference method at common epochs (a disagreement, not an error).</div>"
             "</section>\n";
}

std::string files_read(const ReportData& d) {
  std::string h = "summary.csv (" + std::to_string(d.summary.size()) + " rows)";
  for (const auto& t : d.tracks)
    h += ", tracks/" + html_escape(t.method) + ".csv (" + std::to_string(t.epochs.size()) + " epochs)";
  if (!d.truth.empty()) h += ", truth.csv (" + std::to_string(d.truth.size()) + " samples)";
  for (const auto& r : d.residuals)
    h += ", residuals/" + html_escape(r.method) + ".csv (" +
         std::to_string(r.pseudorange_m.size() + r.doppler_mps.size()) + " values)";
  return h;
}

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names{"WLS",        "PDR",         "FGO",        "EKF-PDR",
                                              "FGO-CV",     "FGO-CV-SMM",  "FGO-PDR",    "FGO-PDR-SMM",
                                              "FGO-PDR-CV", "FGO-PDR-CV-SMM", "FGO-TDCP-CV-SMM",
                                              "FGO-PDR-TDCP-CV-SMM"};
  return names;
}

std::string method_colour(std::string_view method) {
  static const std::array<std::pair<std::string_view, std::string_view>, 13> colours{{
      {"WLS", "#8c8c8c"},        {"PDR", "#8c564b"},         {"FGO", "#d62728"},
      {"EKF-PDR", "#2ca02c"},    {"FGO-CV", "#f7a8c8"},      {"FGO-CV-SMM", "#e7298a"},
      {"FGO-PDR", "#fdbf6f"},    {"FGO-PDR-SMM", "#ff7f00"}, {"FGO-PDR-CV", "#74b9e8"},
      {"FGO-PDR-CV-SMM", "#1f3fd1"}, {"FGO-TDCP-CV-SMM", "#7b2d8e"}, {"FGO-PDR-TDCP-CV-SMM", "#17becf"},
      {"truth", "#000000"}}};
  for (const auto& [name, colour] : colours)
    if (name == method) return std::string(colour);
  return "#444444";
}

std::string render_html_report(const ReportData& d, const ReportOptions& o) {
  const std::string title = html_escape(page_title(d, o));
  return detail::fill_template(
      assets::kReportHtml,
      {{"title", title},
       {"css", std::string(assets::kReportCss)},
       {"directory", html_escape(d.dir)},
       {"first_epoch", first_epoch(d)},
       {"method_count", std::to_string(d.tracks.size())},
       {"notes", notes_list(d)},
       {"tile_attribution", o.map_tiles ? "<div class=\"attrib\" id=\"attrib\" hidden>" + html_escape(o.tile_attribution) + "</div>" : ""},
       {"truth_caption", d.truth.empty() ? "no truth in this directory" : "truth dashed black"},
       {"error_panels", error_panels(d)},
       {"comparison_panels", comparison_panels(d)},
       {"satellites_caption", satellites_caption(d)},
       {"stats_section", stats_section(d)},
       {"run_table", run_table(d)},
       {"residuals", residual_panels(d)},
       {"pdr_calibration", calibration_section(d)},
       {"run_summary", d.run_json ? "" : " <span class=\"muted\">(no run.json)</span>"},
       {"run_json", d.run_json ? "<pre id=\"run-json\">" + html_escape(*d.run_json) + "</pre>\n" : ""},
       {"files_read", files_read(d)},
       {"data", detail::data_json(d, o)},
       {"script", std::string(assets::kReportJs) + "\n" + std::string(assets::kReportPanelsJs)}});
}

void write_html_report(const std::string& dir, const ReportOptions& options) {
  const ReportData d = read_report_data(dir, options);
  const fs::path base(dir.empty() ? "." : dir);
  const std::string path = (base / options.output_file).string();
  std::vector<io::NamedPath> read;
  for (const char* f : {"summary.csv", "truth.csv", "run.json", "satellites.csv"}) read.push_back({"of the report", (base / f).string()});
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
