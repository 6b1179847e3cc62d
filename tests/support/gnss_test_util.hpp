// SPDX-License-Identifier: MIT
#pragma once
/// \file gnss_test_util.hpp
/// Small helpers shared by the GNSS tests: data paths and a minimal numeric CSV reader for the
/// oracle tables (the tables are plain numbers, comma-separated, with "NaN" for empty cells).

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace canyon_test {

inline std::string data_path(const std::string& rel) { return std::string(CANYON_DATA_DIR) + "/" + rel; }

/// Numeric matrix (rows of the file, cells split at commas; non-numbers become NaN).
inline std::vector<std::vector<double>> read_numeric_csv(const std::string& path) {
  std::vector<std::vector<double>> m;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      row.push_back(end != cell.c_str() ? v : std::numeric_limits<double>::quiet_NaN());
    }
    m.push_back(row);
  }
  return m;
}

/// CSV with a header line: each row as a name -> text map.
inline std::vector<std::map<std::string, std::string>> read_named_csv(const std::string& path) {
  std::vector<std::map<std::string, std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) out.push_back(c);
    if (!l.empty() && l.back() == ',') out.emplace_back();
    return out;
  };
  if (!std::getline(in, line)) return rows;
  names = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < names.size() && i < cells.size(); ++i) r[names[i]] = cells[i];
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace canyon_test
