// SPDX-License-Identifier: MIT
#pragma once
/// \file csv.hpp
/// canyon's one reader and one writer of delimited text with a header row.
///
/// CsvReader: columns by name (`column("Cn0DbHz")` throws ParseError naming the missing column),
/// numbers parsed with std::from_chars (no locale, no allocation per field), blank fields as NaN or
/// std::nullopt, every error naming file, 1-based line and column. Handles CRLF, a UTF-8 BOM, quoted
/// fields (RFC 4180: "" inside quotes, delimiters and newlines inside quotes), `#` comment lines
/// (optional), blank lines, header names with surrounding spaces.
///
/// CsvWriter: a fixed list of columns, each written with the shortest text that reads back to the
/// same double (default) or with a fixed number of decimals; NaN written as an empty field.
///
/// \code
///   auto csv = canyon::io::CsvReader::open("device_gnss.csv");
///   const auto c_cn0 = csv.column("Cn0DbHz");
///   while (csv.next()) { double cn0 = csv.number(c_cn0); ... }
/// \endcode

#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace canyon::io {

/// How CsvReader splits and filters lines.
struct CsvOptions {
  char delimiter = ',';
  bool skip_comments = true;   ///< lines whose first non-blank character is `comment` are skipped
  char comment = '#';
  bool skip_blank_lines = true;
  bool trim_fields = true;     ///< spaces/tabs around unquoted fields removed
  bool allow_short_rows = false;  ///< rows with fewer fields than the header: missing fields blank
  bool allow_long_rows = false;   ///< rows with more fields than the header: extra fields ignored
};

/// Reader of a delimited text file with a header row. Holds the whole file in memory; string_views
/// returned by str() stay valid until the next call of next().
class CsvReader {
 public:
  /// Reads the file `path` (canyon::Error if unreadable; ParseError if it has no header row).
  static CsvReader open(const std::string& path, CsvOptions options = {}) {
    return CsvReader(path, read_text_file(path), options);
  }

  /// Parses `text` already in memory; `name` is the file name used in errors.
  CsvReader(std::string name, std::string text, CsvOptions options = {})
      : name_(std::move(name)), text_(std::make_unique<std::string>(std::move(text))), opt_(options) {
    view_ = strip_bom(*text_);
    if (!read_record()) throw ParseError(name_, line_ == 0 ? 1 : line_, "", "no header row");
    header_line_ = record_line_;
    header_.reserve(fields_.size());
    for (auto f : fields_) header_.emplace_back(trim(f));
  }

  CsvReader(CsvReader&&) noexcept = default;
  CsvReader& operator=(CsvReader&&) noexcept = default;

  const std::string& file() const noexcept { return name_; }
  /// Column names as written in the header (trimmed).
  const std::vector<std::string>& header() const noexcept { return header_; }
  std::size_t header_line() const noexcept { return header_line_; }

  /// Index of column `name`, or nullopt.
  std::optional<std::size_t> find_column(std::string_view name) const {
    for (std::size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == name) return i;
    return std::nullopt;
  }
  bool has_column(std::string_view name) const { return find_column(name).has_value(); }
  /// Index of column `name`; ParseError(file, header line, name, "missing column") if absent.
  std::size_t column(std::string_view name) const {
    if (auto i = find_column(name)) return *i;
    throw ParseError(name_, header_line_, std::string(name), "missing column");
  }

  /// Advances to the next data row; false at the end of the file.
  bool next() {
    if (!read_record()) return false;
    ++rows_;
    const std::size_t n = header_.size();
    if (fields_.size() < n) {
      if (!opt_.allow_short_rows)
        throw ParseError(name_, record_line_, fields_.empty() ? "" : header_[fields_.size()],
                         "row has " + std::to_string(fields_.size()) + " fields, header has " +
                             std::to_string(n) + " (truncated line?)");
      fields_.resize(n, std::string_view());
    } else if (fields_.size() > n) {
      if (!opt_.allow_long_rows)
        throw ParseError(name_, record_line_, "", "row has " + std::to_string(fields_.size()) +
                                                      " fields, header has " + std::to_string(n));
      fields_.resize(n);
    }
    return true;
  }

  /// 1-based line where the current row starts.
  std::size_t line() const noexcept { return record_line_; }
  /// Number of data rows read so far.
  std::size_t rows_read() const noexcept { return rows_; }
  /// The current row's fields (size == header().size()).
  const std::vector<std::string_view>& fields() const noexcept { return fields_; }

  /// Raw text of column `col` in the current row.
  std::string_view str(std::size_t col) const { return fields_.at(col); }
  bool blank(std::size_t col) const { return is_blank(fields_.at(col)); }

  /// Number in column `col`; blank -> NaN; not a number -> ParseError.
  double number(std::size_t col) const {
    auto s = fields_.at(col);
    if (is_blank(s)) return std::numeric_limits<double>::quiet_NaN();
    double v = 0;
    if (!parse_double(s, v)) bad(col, "not a number");
    return v;
  }
  /// Number in column `col`; blank -> nullopt; not a number -> ParseError.
  std::optional<double> optional_number(std::size_t col) const {
    if (blank(col)) return std::nullopt;
    return number(col);
  }
  /// Number that must be present: blank or not a number -> ParseError.
  double required_number(std::size_t col) const {
    if (blank(col)) bad(col, "required value is blank");
    return number(col);
  }
  /// Integer in column `col`; blank or not an integer -> ParseError.
  std::int64_t integer(std::size_t col) const {
    if (blank(col)) bad(col, "required integer is blank");
    std::int64_t v = 0;
    if (!parse_int64(fields_.at(col), v)) bad(col, "not an integer");
    return v;
  }
  /// Integer in column `col`; blank -> nullopt; not an integer -> ParseError.
  std::optional<std::int64_t> optional_integer(std::size_t col) const {
    if (blank(col)) return std::nullopt;
    return integer(col);
  }

  /// Millisecond timestamp in column `col` (0 .. kMaxTimestampMs); blank or out of range -> ParseError.
  std::int64_t timestamp_ms(std::size_t col) const {
    const std::int64_t v = integer(col);
    if (!plausible_timestamp_ms(v)) bad(col, "implausible millisecond timestamp");
    return v;
  }

  /// Throws ParseError naming the current row's line and column `col`.
  [[noreturn]] void bad(std::size_t col, const std::string& msg) const {
    throw ParseError(name_, record_line_, col < header_.size() ? header_[col] : std::to_string(col),
                     msg + ": '" + std::string(col < fields_.size() ? fields_[col] : "") + "'");
  }

 private:
  // Reads one record (possibly spanning lines inside quotes) into fields_. Returns false at EOF.
  bool read_record() {
    while (true) {
      if (pos_ >= view_.size()) return false;
      // Peek at the line to decide on comment / blank.
      std::size_t nl = view_.find('\n', pos_);
      std::size_t end = nl == std::string_view::npos ? view_.size() : nl;
      std::string_view raw = view_.substr(pos_, end - pos_);
      std::string_view t = trim(raw);
      if ((opt_.skip_blank_lines && t.empty()) ||
          (opt_.skip_comments && !t.empty() && t.front() == opt_.comment)) {
        ++line_;
        pos_ = nl == std::string_view::npos ? view_.size() : nl + 1;
        continue;
      }
      break;
    }
    record_line_ = ++line_;
    fields_.clear();
    spans_.clear();
    scratch_.clear();
    const char d = opt_.delimiter;
    const std::size_t n = view_.size();
    std::size_t i = pos_;
    while (true) {
      // One field starting at i.
      std::size_t b = i;
      while (b < n && (view_[b] == ' ' || view_[b] == '\t') && opt_.trim_fields) ++b;
      if (b < n && view_[b] == '"') {
        // Quoted field: copy unescaped text into scratch_.
        Span sp{true, scratch_.size(), 0};
        std::size_t j = b + 1;
        while (true) {
          if (j >= n) throw ParseError(name_, record_line_, "", "unterminated quoted field");
          char c = view_[j];
          if (c == '"') {
            if (j + 1 < n && view_[j + 1] == '"') {
              scratch_.push_back('"');
              j += 2;
              continue;
            }
            ++j;
            break;
          }
          if (c == '\n') ++line_;
          if (c == '\r' && j + 1 < n && view_[j + 1] == '\n') {  // CRLF inside quotes -> LF
            ++j;
            continue;
          }
          scratch_.push_back(c);
          ++j;
        }
        sp.len = scratch_.size() - sp.off;
        spans_.push_back(sp);
        // Skip to delimiter or end of line.
        while (j < n && view_[j] != d && view_[j] != '\n') ++j;
        i = j;
      } else {
        std::size_t j = i;
        while (j < n && view_[j] != d && view_[j] != '\n') ++j;
        std::size_t e = j;
        if (e > i && view_[e - 1] == '\r' && (e == n || view_[e] == '\n')) --e;
        std::size_t fb = i, fe = e;
        if (opt_.trim_fields) {
          while (fb < fe && (view_[fb] == ' ' || view_[fb] == '\t')) ++fb;
          while (fe > fb && (view_[fe - 1] == ' ' || view_[fe - 1] == '\t')) --fe;
        }
        spans_.push_back(Span{false, fb, fe - fb});
        i = j;
      }
      if (i < n && view_[i] == d) {
        ++i;
        continue;
      }
      // End of line or file.
      pos_ = i < n ? i + 1 : n;
      break;
    }
    fields_.reserve(spans_.size());
    for (const auto& sp : spans_)
      fields_.push_back(sp.quoted ? std::string_view(scratch_).substr(sp.off, sp.len)
                                  : view_.substr(sp.off, sp.len));
    return true;
  }

  struct Span {
    bool quoted;
    std::size_t off, len;
  };

  std::string name_;
  std::unique_ptr<std::string> text_;  // heap-held so views survive moves of the reader
  std::string_view view_;
  CsvOptions opt_;
  std::vector<std::string> header_;
  std::size_t header_line_ = 0;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::size_t record_line_ = 0;
  std::size_t rows_ = 0;
  std::vector<std::string_view> fields_;
  std::vector<Span> spans_;
  std::string scratch_;
};

// ------------------------------------------------------------------------------------------------

/// A column of CsvWriter: its header name and how numbers are printed.
struct CsvColumn {
  std::string name;
  /// Decimals after the point (fixed notation); negative: see `significant`.
  int decimals = -1;
  /// With decimals < 0: significant digits in %g style (e.g. 10 for "%.10g"); negative (default):
  /// the shortest text that reads back to the same double (std::to_chars round trip, i.e. full
  /// precision without noise digits).
  int significant = -1;
};

/// Writer of a delimited file with a fixed list of columns. Each row must give exactly one value per
/// column (canyon::Error otherwise). Doubles: NaN -> empty field; integers exact; strings quoted only
/// when they contain the delimiter, a quote or a newline.
class CsvWriter {
 public:
  /// Writes to `os` (which must outlive the writer); the header row is written at once.
  CsvWriter(std::ostream& os, std::vector<CsvColumn> columns, char delimiter = ',')
      : os_(&os), cols_(std::move(columns)), delim_(delimiter) {
    write_header();
  }
  /// Creates/truncates the file `path` (canyon::Error if it cannot).
  CsvWriter(const std::string& path, std::vector<CsvColumn> columns, char delimiter = ',')
      : file_(std::make_unique<std::ofstream>(path, std::ios::binary)), cols_(std::move(columns)),
        delim_(delimiter) {
    if (!*file_) throw Error(path + ": cannot open file for writing");
    os_ = file_.get();
    path_ = path;
    write_header();
  }

  const std::vector<CsvColumn>& columns() const noexcept { return cols_; }

  CsvWriter& add(double v) {
    sep();
    if (std::isnan(v)) return *this;
    char buf[64];
    std::to_chars_result r{};
    const CsvColumn& c = cols_[col_ - 1];
    if (c.decimals >= 0 && std::fabs(v) < 1e300) {
      r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, std::min(c.decimals, 17));
      if (r.ec != std::errc()) r = std::to_chars(buf, buf + sizeof buf, v);  // too long for fixed: round trip
    } else if (c.significant > 0) {
      r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, std::min(c.significant, 17));
    } else {
      r = std::to_chars(buf, buf + sizeof buf, v);
    }
    os_->write(buf, r.ptr - buf);
    return *this;
  }
  CsvWriter& add(float v) { return add(static_cast<double>(v)); }
  CsvWriter& add(std::int64_t v) {
    sep();
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    os_->write(buf, r.ptr - buf);
    return *this;
  }
  CsvWriter& add(int v) { return add(static_cast<std::int64_t>(v)); }
  CsvWriter& add(long long v) { return add(static_cast<std::int64_t>(v)); }
  CsvWriter& add(unsigned v) { return add(static_cast<std::int64_t>(v)); }
  CsvWriter& add(std::size_t v) { return add(static_cast<std::int64_t>(v)); }
  CsvWriter& add(std::string_view s) {
    sep();
    write_text(s);
    return *this;
  }
  CsvWriter& add(const char* s) { return add(std::string_view(s)); }
  CsvWriter& add(const std::string& s) { return add(std::string_view(s)); }
  /// An empty field.
  CsvWriter& add_blank() {
    sep();
    return *this;
  }

  /// Ends the row; canyon::Error if the row does not have one value per column.
  void end_row() {
    if (col_ != cols_.size())
      throw Error(where() + "row has " + std::to_string(col_) + " values, writer has " +
                  std::to_string(cols_.size()) + " columns");
    os_->put('\n');
    col_ = 0;
    ++rows_;
  }

  /// Writes one whole row: `w.row(t, x, y, "label")`.
  template <typename... Args>
  void row(const Args&... args) {
    (add(args), ...);
    end_row();
  }

  std::size_t rows_written() const noexcept { return rows_; }
  /// Flushes; canyon::Error if a write failed (e.g. the disk is full).
  void flush() {
    os_->flush();
    if (!*os_) throw Error(where() + "write error");
  }
  /// Flushes and, for a writer that opened a file, closes it; canyon::Error if a write failed. The
  /// destructor closes too but cannot report a failure.
  void close() {
    flush();
    if (file_) {
      file_->close();
      if (!*file_) throw Error(where() + "write error");
    }
  }

 private:
  void write_header() {
    for (std::size_t i = 0; i < cols_.size(); ++i) {
      if (i) os_->put(delim_);
      write_text(cols_[i].name);
    }
    os_->put('\n');
  }
  void sep() {
    if (col_ >= cols_.size())
      throw Error(where() + "more values than the " + std::to_string(cols_.size()) + " columns");
    if (col_) os_->put(delim_);
    ++col_;
  }
  void write_text(std::string_view s) {
    bool quote = s.find_first_of(std::string{delim_, '"', '\n', '\r'}) != std::string_view::npos;
    if (!quote) {
      os_->write(s.data(), static_cast<std::streamsize>(s.size()));
      return;
    }
    os_->put('"');
    for (char c : s) {
      if (c == '"') os_->put('"');
      os_->put(c);
    }
    os_->put('"');
  }
  std::string where() const { return (path_.empty() ? std::string("CSV writer") : path_) + ": "; }

  std::unique_ptr<std::ofstream> file_;
  std::ostream* os_ = nullptr;
  std::string path_;
  std::vector<CsvColumn> cols_;
  char delim_;
  std::size_t col_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace canyon::io
