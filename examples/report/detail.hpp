// SPDX-License-Identifier: MIT
#pragma once
/// \file detail.hpp
/// Internals shared by the report's source files: text helpers, the page's JSON data and the
/// server-drawn PDR calibration charts.

#include "report/report.hpp"

#include <canyon/io/csv.hpp>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace canyon::report::detail {

/// `s` with & < > " ' written as HTML character references.
std::string html_escape(std::string_view s);

/// Table cell text: `decimals` fixed decimals (locale-independent, no "-0"), "–" when not finite.
std::string cell(double v, int decimals);

/// Smallest 1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten that is >= x (x > 0).
double nice_ceil(double x);

/// The page's data (methods, truth, histograms, tiles) as JSON text that is safe inside
/// `<script type="application/json">`: '<', '>' and '&' appear only as \u escapes.
std::string data_json(const ReportData& d, const ReportOptions& o);

/// A static SVG chart (720 × 200) of the stride scale (`scale`) or heading offset against time for
/// each series, with a ±1σ band where σ is finite.
std::string calibration_svg(const std::vector<PdrCalibrationSeries>& all, bool scale, const std::string& id);

/// The columns of a summary.csv row beyond the seven the table always shows, by name, into `r`:
/// p50_m, p95_m, gsdc_score_m, diff_reference, note, and every other field that reads as a number.
void read_summary_extras(const io::CsvReader& csv, SummaryRow& r);

/// satellites.csv (report.hpp); ParseError for a malformed row.
std::vector<SatelliteObservation> read_satellites_csv(const std::string& path);

/// p50_m / p95_m / gsdc_score_m of every summary row that lacks them, from its track's horizontal
/// errors (nearest rank over the epochs with an error, as summary.csv's RMSE counts them).
void fill_error_percentiles(ReportData& d);

/// Horizontal distance (m) per epoch of `t` from `ref` at the same GPS time (NaN where either has no
/// position): methods::horizontal_error_m with the reference position as the truth point.
std::vector<double> track_differences_m(const MethodTrack& t, const MethodTrack& ref);

/// The method the inter-method distances are from: summary.csv's diff_reference when given, else
/// FGO-CV-SMM when it has a track, else the first track; nullptr without tracks.
const MethodTrack* difference_reference(const ReportData& d);

/// `tpl` with each `{{name}}` replaced by its value from `values`, in one pass (a value's own text is
/// never scanned for placeholders). canyon::Error naming the placeholder when one has no value.
std::string fill_template(std::string_view tpl, const std::vector<std::pair<std::string_view, std::string>>& values);

}  // namespace canyon::report::detail
