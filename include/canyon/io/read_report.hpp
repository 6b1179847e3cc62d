// SPDX-License-Identifier: MIT
#pragma once
/// \file read_report.hpp
/// Pieces of the reports the readers return with their data: the notice of a file that ends inside
/// its last record (a recording that stopped abruptly, a file still being written), and a counter of
/// values that were not finite numbers ("nan", "inf", an overflowing exponent). Readers keep every
/// complete item before such an end and drop only the incomplete one, saying so here; values that
/// are not finite are not stored and are counted here with the first line where they occurred.

#include <cstddef>
#include <string>
#include <string_view>

namespace canyon::io {

/// The last item of a file was incomplete and dropped.
struct Truncation {
  std::size_t line = 0;  ///< 1-based line where the dropped item starts
  /// Ready to print: "NAME:LINE: file ends inside the epoch at line LINE (...): 8 of 17 satellite
  /// records; that epoch dropped".
  std::string message;
};

/// Makes a Truncation whose message starts with "name:line: ".
inline Truncation make_truncation(const std::string& name, std::size_t line, const std::string& what) {
  return Truncation{line, name + ":" + std::to_string(line) + ": " + what};
}

/// The message of a ParseError without its leading "file:line: " (to quote it inside a Truncation).
inline std::string without_location(const std::string& what, const std::string& file, std::size_t line) {
  const std::string prefix = file + ":" + std::to_string(line) + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

/// Count of values of one kind that were not finite, and the first line with one.
struct NonFiniteCount {
  std::size_t count = 0;
  std::size_t first_line = 0;  ///< 0 while count == 0

  void add(std::size_t line) noexcept {
    if (count++ == 0) first_line = line;
  }
  /// Appends "; <label> N (first at line L)" to `s` when the count is not zero.
  void append_to(std::string& s, std::string_view label) const {
    if (count == 0) return;
    s += "; ";
    s += label;
    s += " " + std::to_string(count) + " (first at line " + std::to_string(first_line) + ")";
  }
};

/// True if the text is empty or its last character ends a line: a final line without a terminator
/// may be a line cut short.
inline bool ends_with_line_terminator(std::string_view text) noexcept {
  return text.empty() || text.back() == '\n' || text.back() == '\r';
}

}  // namespace canyon::io
