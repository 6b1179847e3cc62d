// SPDX-License-Identifier: MIT
// The PDR calibration charts, drawn as static SVG (the page's script does not touch them).

#include "report/detail.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace canyon::report::detail {

std::string calibration_svg(const std::vector<PdrCalibrationSeries>& all, bool scale, const std::string& id) {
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

}  // namespace canyon::report::detail
