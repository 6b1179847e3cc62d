// SPDX-License-Identifier: MIT
#pragma once
/// \file error.hpp
/// canyon's one error type. Every layer throws canyon::Error (or its ParseError refinement for
/// input files), so a caller catches one type and always gets a message that says what went wrong
/// and where.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace canyon {

/// `s` with every control character (bytes 0x00-0x1f and 0x7f: NUL, newline, escape, ...) written as
/// `\xNN`, so that text quoted from an input file can neither cut a message nor drive a terminal.
/// Other bytes (UTF-8 included) are kept.
inline std::string printable(std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

/// Base of every exception canyon throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A problem in an input file: names the file, the 1-based line and the field. The message is made
/// printable() (field text quoted from the file may hold any byte).
class ParseError : public Error {
 public:
  ParseError(std::string file, std::size_t line, std::string field, const std::string& message)
      : Error(format(file, line, field, message)),
        file_(std::move(file)),
        line_(line),
        field_(std::move(field)) {}

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  const std::string& field() const noexcept { return field_; }

 private:
  static std::string format(const std::string& file, std::size_t line, const std::string& field,
                            const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!field.empty()) s += ": field '" + field + "'";
    s += ": " + message;
    return printable(s);
  }
  std::string file_;
  std::size_t line_;
  std::string field_;
};

}  // namespace canyon
