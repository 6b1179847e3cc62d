// SPDX-License-Identifier: MIT
#pragma once
/// \file detail.hpp
/// Internals shared by the report's source files: text helpers, the page's JSON data and the
/// server-drawn PDR calibration charts.

#include "report/report.hpp"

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

/// `tpl` with each `{{name}}` replaced by its value from `values`, in one pass (a value's own text is
/// never scanned for placeholders). canyon::Error naming the placeholder when one has no value.
std::string fill_template(std::string_view tpl, const std::vector<std::pair<std::string_view, std::string>>& values);

}  // namespace canyon::report::detail
