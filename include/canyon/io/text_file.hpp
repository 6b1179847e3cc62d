// SPDX-License-Identifier: MIT
#pragma once
/// \file text_file.hpp
/// Whole-file text input for every canyon reader: read a plain-text file into memory once, iterate its
/// lines with 1-based line numbers (LF or CRLF, UTF-8 BOM dropped), and parse numbers from
/// `std::string_view` slices with `std::from_chars` (locale-independent, no allocation per field).
/// Compressed files are not read here: decompress them first (e.g. `xz -dc`).

#include <canyon/util/error.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace canyon::io {

/// Reads the whole file `path` into a string. Throws canyon::Error with the operating system's reason
/// (e.g. "No such file or directory", "Permission denied", "Is a directory") if it cannot be opened
/// or read.
inline std::string read_text_file(const std::string& path) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw Error(path + ": cannot open file for reading: " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t n = 0;
  errno = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const int err = errno;
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw Error(path + ": read error: " + std::strerror(err != 0 ? err : EIO));
  return text;
}

/// Removes a leading UTF-8 byte-order mark, if any.
inline std::string_view strip_bom(std::string_view s) {
  if (s.size() >= 3 && static_cast<unsigned char>(s[0]) == 0xEF &&
      static_cast<unsigned char>(s[1]) == 0xBB && static_cast<unsigned char>(s[2]) == 0xBF)
    s.remove_prefix(3);
  return s;
}

/// Spaces, tabs, CR and LF trimmed from both ends.
inline std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '\n')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '\n')) --e;
  return s.substr(b, e - b);
}

/// True if `s` is empty or only whitespace.
inline bool is_blank(std::string_view s) { return trim(s).empty(); }

/// Fixed-column slice `s[pos, pos+len)` clipped to the string (RINEX lines may be shorter than their
/// format when trailing fields are blank).
inline std::string_view column_slice(std::string_view s, std::size_t pos, std::size_t len) {
  if (pos >= s.size()) return {};
  return s.substr(pos, std::min(len, s.size() - pos));
}

/// Parses a whole trimmed field as a double ("1.5", "-2e3", "+4", "nan", "inf"). Returns false if the
/// field is not entirely a number. An empty field is not a number (callers decide what blank means).
inline bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto r = std::from_chars(s.data(), end, out);
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves `out` unchanged on overflow/underflow; decide the value from the text.
    bool neg = s.front() == '-';
    bool tiny = false;
    for (std::size_t i = 0; i < s.size(); ++i)
      if ((s[i] == 'e' || s[i] == 'E') && i + 1 < s.size() && s[i + 1] == '-') tiny = true;
    out = tiny ? (neg ? -0.0 : 0.0)
               : (neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity());
    return r.ptr == end;
  }
  return r.ec == std::errc() && r.ptr == end;
}

/// Parses a whole trimmed field as a signed 64-bit integer. Also accepts "12.0"-style integral
/// decimals (some writers print integer columns as floats) when they are exact.
inline bool parse_int64(std::string_view s, std::int64_t& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto r = std::from_chars(s.data(), end, out);
  if (r.ec == std::errc() && r.ptr == end) return true;
  if (r.ec == std::errc() && r.ptr < end && *r.ptr == '.') {  // "15.0", "15."
    const char* p = r.ptr + 1;
    while (p < end && *p == '0') ++p;
    if (p == end) return true;
  }
  // Integral values written in floating-point notation (e.g. "1.27352946336306E+018") are not exact
  // integers in general; accept them only when they round-trip exactly.
  double d = 0;
  if (parse_double(s, d) && std::isfinite(d) && std::fabs(d) < 9.0e15 && d == std::floor(d)) {
    out = static_cast<std::int64_t>(d);
    return true;
  }
  return false;
}

/// Parses an int field (range-checked against `int`).
inline bool parse_int(std::string_view s, int& out) {
  std::int64_t v = 0;
  if (!parse_int64(s, v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    return false;
  out = static_cast<int>(v);
  return true;
}

/// Millisecond timestamps (Unix or GPS epoch) the readers accept: 0 .. 5e12 ms (up to year ~2128).
/// Bounding them keeps the nanosecond arithmetic done on them inside int64 for any input.
inline constexpr std::int64_t kMaxTimestampMs = 5000000000000;
inline bool plausible_timestamp_ms(std::int64_t ms) { return ms >= 0 && ms <= kMaxTimestampMs; }
/// Nanosecond counts (GPS time since 1980, boot-clock time) accepted: 0 .. 4e18 ns (~126 years).
inline constexpr std::int64_t kMaxTimestampNs = 4000000000000000000;
inline bool plausible_timestamp_ns(std::int64_t ns) { return ns >= 0 && ns <= kMaxTimestampNs; }

/// A field that must be a number: throws ParseError(file, line, field, ...) otherwise; blank -> NaN.
inline double require_double_or_nan(std::string_view s, const std::string& file, std::size_t line,
                                    const std::string& field) {
  if (is_blank(s)) return std::numeric_limits<double>::quiet_NaN();
  double v = 0;
  if (!parse_double(s, v))
    throw ParseError(file, line, field, "not a number: '" + std::string(trim(s)) + "'");
  return v;
}

/// One line of a text file: its 1-based number and its text without the line terminator.
struct TextLine {
  std::size_t number = 0;
  std::string_view text;
};

/// Iterates the lines of an in-memory text (LF or CRLF; a final line without terminator counts; a
/// UTF-8 BOM at the start is dropped). The text must outlive the reader.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(strip_bom(text)) {}

  /// Next line into `out`; false at the end of the text.
  bool next(TextLine& out) {
    if (pos_ >= text_.size()) return false;
    std::size_t nl = text_.find('\n', pos_);
    std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    std::size_t stop = end;
    if (stop > pos_ && text_[stop - 1] == '\r') --stop;
    out.number = ++line_;
    out.text = text_.substr(pos_, stop - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    return true;
  }

  /// Pushes back one line so the next call of next() returns it again (one level only).
  void unread(const TextLine& l) {
    pos_ = static_cast<std::size_t>(l.text.data() - text_.data());
    line_ = l.number - 1;
  }

  /// Number of the last line returned (0 before the first).
  std::size_t line_number() const noexcept { return line_; }
  /// Byte offset of the next unread character.
  std::size_t position() const noexcept { return pos_; }
  /// The whole text (BOM removed).
  std::string_view text() const noexcept { return text_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

/// A file read whole into memory plus the name used in error messages.
class TextFile {
 public:
  /// Reads `path` (canyon::Error if unreadable).
  static TextFile read(const std::string& path) { return TextFile(path, read_text_file(path)); }
  /// Wraps text already in memory; `name` is what errors call it.
  TextFile(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {}

  const std::string& name() const noexcept { return name_; }
  const std::string& text() const noexcept { return text_; }
  LineReader lines() const { return LineReader(text_); }

 private:
  std::string name_;
  std::string text_;
};

}  // namespace canyon::io
