// SPDX-License-Identifier: MIT
// The page: the report.html asset filled with the parts drawn from ReportData, and its writer.

#include "report/detail.hpp"
#include "report/report.hpp"

#include "report_assets/report_css.hpp"
#include "report_assets/report_html.hpp"
#include "report_assets/report_js.hpp"

#include <canyon/io/output_file.hpp>
#include <canyon/util/error.hpp>

#include <array>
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
  return " | first epoch: GPS week " + std::to_string(e.gps_week) + ", TOW " + cell(e.gps_tow_s, 1) + " s";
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
  return "<div class=\"hists\"><div><svg class=\"chart\" id=\"hist-pseudorange_m\" "
         "xmlns=\"http://www.w3.org/2000/svg\"></svg><div class=\"cap\" id=\"hist-pseudorange_m-cap\"></div></div>"
         "<div><svg class=\"chart\" id=\"hist-doppler_mps\" xmlns=\"http://www.w3.org/2000/svg\"></svg>"
         "<div class=\"cap\" id=\"hist-doppler_mps-cap\"></div></div></div>\n"
         "<div class=\"cap\">Histograms of pseudorange and Doppler factor residuals (paper Fig. 14).</div>\n";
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

std::string summary_rows(const ReportData& d) {
  std::string h;
  for (const auto& r : d.summary) {
    h += "<tr data-method=\"" + html_escape(r.method) + "\"><td><span class=\"sw\" style=\"background:" +
         method_colour(r.method) + "\"></span> " + html_escape(r.method) + "</td><td>" + cell(r.rmse_m, 2) +
         "</td><td>" + cell(r.mean_m, 2) + "</td><td>" + cell(r.std_m, 2) + "</td><td>" + cell(r.max_m, 2) +
         "</td><td>" + cell(r.availability, 3) + "</td><td>" + cell(r.improvement_rmse_pct, 1) + "</td></tr>\n";
  }
  return h;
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
                                              "FGO-PDR-CV", "FGO-PDR-CV-SMM"};
  return names;
}

std::string method_colour(std::string_view method) {
  static const std::array<std::pair<std::string_view, std::string_view>, 11> colours{{
      {"WLS", "#8c8c8c"},        {"PDR", "#8c564b"},         {"FGO", "#d62728"},
      {"EKF-PDR", "#2ca02c"},    {"FGO-CV", "#f7a8c8"},      {"FGO-CV-SMM", "#e7298a"},
      {"FGO-PDR", "#fdbf6f"},    {"FGO-PDR-SMM", "#ff7f00"}, {"FGO-PDR-CV", "#74b9e8"},
      {"FGO-PDR-CV-SMM", "#1f3fd1"}, {"truth", "#000000"}}};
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
       {"tile_attribution", o.map_tiles ? "<div class=\"attrib\">" + html_escape(o.tile_attribution) + "</div>" : ""},
       {"error_sources", error_sources(d)},
       {"residuals", residual_panels(d)},
       {"pdr_calibration", calibration_section(d)},
       {"summary_rows", summary_rows(d)},
       {"run_summary", d.run_json ? "" : " <span class=\"muted\">(no run.json)</span>"},
       {"run_json", d.run_json ? "<pre id=\"run-json\">" + html_escape(*d.run_json) + "</pre>\n" : ""},
       {"files_read", files_read(d)},
       {"data", detail::data_json(d, o)},
       {"script", std::string(assets::kReportJs)}});
}

void write_html_report(const std::string& dir, const ReportOptions& options) {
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
