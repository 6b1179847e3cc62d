// SPDX-License-Identifier: MIT
// Text helpers of the page: HTML escaping, table cells, axis steps and the template filler.

#include "report/detail.hpp"

#include <canyon/util/error.hpp>

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace canyon::report::detail {

std::string html_escape(std::string_view s) {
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

std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "\xE2\x80\x93";
  std::string s;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) r = std::to_chars(buf, buf + sizeof buf, v);
  s.assign(buf, r.ptr);
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s.erase(0, s[0] == '-' ? 1 : 0);
  return s;
}

double nice_ceil(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10 * p;
}

std::string fill_template(std::string_view tpl, const std::vector<std::pair<std::string_view, std::string>>& values) {
  std::string out;
  std::size_t size = tpl.size();
  for (const auto& v : values) size += v.second.size();
  out.reserve(size);
  std::size_t pos = 0;
  while (true) {
    const std::size_t open = tpl.find("{{", pos);
    if (open == std::string_view::npos) break;
    const std::size_t close = tpl.find("}}", open + 2);
    if (close == std::string_view::npos)
      throw Error("report template: '{{' at offset " + std::to_string(open) + " is not closed");
    const std::string_view name = tpl.substr(open + 2, close - open - 2);
    const std::string* value = nullptr;
    for (const auto& v : values)
      if (v.first == name) value = &v.second;
    if (value == nullptr) throw Error("report template: no value for the placeholder {{" + std::string(name) + "}}");
    out.append(tpl.substr(pos, open - pos));
    out += *value;
    pos = close + 2;
  }
  out.append(tpl.substr(pos));
  return out;
}

}  // namespace canyon::report::detail
