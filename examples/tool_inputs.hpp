// SPDX-License-Identifier: MIT
#pragma once
// The canyon tool's file readers: every input the tool reads goes through these, so a gzip or xz
// compressed file is read like the plain one (by content, io_compressed/compressed_text.hpp) and a
// Hatanaka or Unix-compress file is refused with a message naming it. Each forwards to the library
// reader's text entry point with the file's path as the name its errors use.
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/gsdc.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/io_compressed/compressed_text.hpp>

#include <string>

namespace canyon::tool {

inline std::string read_input_text(const std::string& path) { return io::read_text_file_decompressed(path); }

inline io::CsvReader open_input_csv(const std::string& path) { return io::open_csv_decompressed(path); }

inline io::RinexNavData read_nav(const std::string& path) { return io::parse_rinex_nav(read_input_text(path), path); }

inline io::RinexObsFile read_obs(const std::string& path) { return io::parse_rinex_obs(read_input_text(path), path); }

inline io::AndroidLog read_android_log(const std::string& path, const io::AndroidLogOptions& opt) {
  return io::parse_android_gnss_log(read_input_text(path), path, opt);
}

inline io::SmartLocInput read_smartloc(const std::string& path) {
  return io::parse_smartloc_input(path, read_input_text(path));
}

/// Any truth format io::read_truth reads (smartLoc `point3` text, GSDC and canyon truth CSV).
inline io::TruthTrack read_truth_file(const std::string& path) { return io::read_truth_text(path, read_input_text(path)); }

}  // namespace canyon::tool
