// SPDX-License-Identifier: MIT
#pragma once
/// \file android/detail/record_fields.hpp
/// The fields of the GnssLogger record being read, with the columns its "# Type,..." header line
/// declared: typed access by column index, every error a ParseError naming file, line and column.

#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::detail {

/// One comma-separated record split into trimmed fields. Invariant while a record is read: `columns`
/// points at its type's header columns and `fields.size() == columns->size()` (the parse loop checks
/// the count before any handler runs).
class AndroidRecordFields {
 public:
  explicit AndroidRecordFields(const std::string& file_name) : name_(file_name) { fields_.reserve(64); }

  /// Splits `s` at every comma; each field trimmed.
  void split(std::string_view s) {
    fields_.clear();
    std::size_t b = 0;
    while (true) {
      const std::size_t e = s.find(',', b);
      if (e == std::string_view::npos) {
        fields_.push_back(io::trim(s.substr(b)));
        break;
      }
      fields_.push_back(io::trim(s.substr(b, e - b)));
      b = e + 1;
    }
  }
  /// The record now read has the header columns `cols` (or none yet) and starts at `line`.
  void set_record(const std::vector<std::string>* cols, std::size_t line) {
    columns_ = cols;
    line_ = line;
  }

  const std::vector<std::string_view>& fields() const noexcept { return fields_; }
  std::string_view operator[](std::size_t i) const { return fields_[i]; }
  std::size_t size() const noexcept { return fields_.size(); }
  const std::vector<std::string>& columns() const { return *columns_; }
  const std::vector<std::string>* columns_ptr() const noexcept { return columns_; }
  std::size_t line() const noexcept { return line_; }
  const std::string& file_name() const noexcept { return name_; }

  /// Index of column `n` in `cols`, -1 if absent.
  static int col_index(const std::vector<std::string>& cols, std::string_view n) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == n) return static_cast<int>(i);
    return -1;
  }
  /// Index of column `n` in the current record's columns, -1 if absent.
  int col(std::string_view n) const { return col_index(*columns_, n); }

  /// Name of column i for messages (its index when the header has none).
  std::string field_name(int i) const {
    return columns_ && i >= 0 && static_cast<std::size_t>(i) < columns_->size() ? (*columns_)[i] : std::to_string(i);
  }
  /// Column i as a number; NaN when blank or when i < 0 (no such column).
  double num(int i) const {
    if (i < 0) return std::numeric_limits<double>::quiet_NaN();
    const std::string_view s = fields_[static_cast<std::size_t>(i)];
    if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
    double v = 0;
    if (!io::parse_double(s, v)) throw ParseError(name_, line_, field_name(i), "not a number: '" + std::string(s) + "'");
    return v;
  }
  /// Column i as an integer; nullopt when blank or absent, which throws if `required`.
  std::optional<std::int64_t> i64(int i, bool required) const {
    if (i < 0) {
      if (required) throw ParseError(name_, line_, "", "record has no such column");
      return std::nullopt;
    }
    const std::string_view s = fields_[static_cast<std::size_t>(i)];
    if (s.empty()) {
      if (required) throw ParseError(name_, line_, field_name(i), "required integer is blank");
      return std::nullopt;
    }
    std::int64_t v = 0;
    if (!io::parse_int64(s, v)) throw ParseError(name_, line_, field_name(i), "not an integer: '" + std::string(s) + "'");
    return v;
  }
  /// utcTimeMillis 0 .. 5e12 ms and elapsedRealtimeNanos 0 .. 1e18 ns, so that their nanosecond
  /// arithmetic stays inside int64 whatever the file holds.
  void check_times(int i_utc, std::int64_t utc, int i_el, const std::optional<std::int64_t>& el) const {
    if (i_utc >= 0 && !io::plausible_timestamp_ms(utc))
      throw ParseError(name_, line_, field_name(i_utc), "implausible millisecond timestamp");
    if (el && (*el < 0 || *el > 1000000000000000000))
      throw ParseError(name_, line_, field_name(i_el), "implausible boot-clock time (ns)");
  }
  /// Throws ParseError(file, current line, field, msg).
  [[noreturn]] void fail(const std::string& field, const std::string& msg) const {
    throw ParseError(name_, line_, field, msg);
  }

 private:
  std::string name_;
  std::vector<std::string_view> fields_;
  const std::vector<std::string>* columns_ = nullptr;
  std::size_t line_ = 0;
};

}  // namespace canyon::detail
