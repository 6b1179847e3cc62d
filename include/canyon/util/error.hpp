// SPDX-License-Identifier: MIT
#pragma once
/// \file error.hpp
/// canyon's one error type. Every layer throws canyon::Error (or its ParseError refinement for
/// input files), so a caller catches one type and always gets a message that says what went wrong
/// and where.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace canyon {

/// Base of every exception canyon throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A problem in an input file: names the file, the 1-based line and the field.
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
    return s;
  }
  std::string file_;
  std::size_t line_;
  std::string field_;
};

}  // namespace canyon
