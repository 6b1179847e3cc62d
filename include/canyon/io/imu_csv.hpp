// SPDX-License-Identifier: MIT
#pragma once
/// \file imu_csv.hpp
/// Readers of IMU recordings in CSV form into canyon::pdr::ImuLog (the Android GnssLogger text log
/// is read by io/android_gnss_logger.hpp). All use canyon's CsvReader (io/csv.hpp).
///
/// * GSDC `device_imu.csv` (Google Smartphone Decimeter Challenge 2022/2023): columns by name
///   `MessageType, utcTimeMillis, [elapsedRealtimeNanos,] MeasurementX, MeasurementY, MeasurementZ,
///   BiasX, BiasY, BiasZ`; MessageType UncalAccel (m/s^2), UncalGyro (rad/s), UncalMag (uT), and
///   also the calibrated Accel/Gyro/Mag. Uncal rows keep value and bias apart (ImuSeries::bias).
///   Other message types are skipped and counted.
/// * A plain CSV, one header row, any subset of sensors per row (blank fields where a sensor has no
///   sample at that time):
///       t_s, ax_mps2, ay_mps2, az_mps2 [, mx_ut, my_ut, mz_ut] [, gx_radps, gy_radps, gz_radps]
///   t_s = seconds since `PlainImuOptions::origin`; accelerometer columns may instead be
///   `ax_g, ay_g, az_g` (g = 9.80665 m/s^2) and gyro columns `gx_dps, ...` (degrees/s; the
///   `_radps` columns are used when both are present; a gyro is read only if all three of its
///   columns are). `#` lines are comments.
/// * The walk-imu-rtk recording (rtklibexplorer/GNSS_IMU `imu_*.csv`): no header, 7 columns
///   `ax, ay, az` (g), `gx, gy, gz` (degrees/s), `t_ms` (device milliseconds, arbitrary origin).
///   Truncated rows (the first and last of the file) are skipped and counted. The gyro unit is not
///   documented upstream; degrees/s is what the data say: read so, the yaw rate correlates with the
///   RTK course rate at 0.94 and the rate while walking has an RMS of 0.83 rad/s (in rad/s it would
///   be 48 rad/s, 7.6 turns a second); tests/pdr/heading_real_test.cpp measures both.
/// Rows whose numbers are not finite are skipped and counted; a field that is not a number is a
/// ParseError naming file, line and column.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/pdr/orientation.hpp>
#include <canyon/util/error.hpp>

namespace canyon::io {

/// What an IMU reader read and what it skipped.
struct ImuReadCounts {
  std::size_t rows = 0;            ///< data rows seen
  std::size_t accel = 0, mag = 0, gyro = 0;  ///< samples stored per sensor
  std::size_t truncated_rows = 0;  ///< rows with missing fields (skipped)
  std::size_t non_finite_rows = 0; ///< rows with NaN/inf values (skipped)
  std::map<std::string, std::size_t> skipped_types;  ///< unknown MessageType -> rows skipped
};

struct ImuReadResult {
  pdr::ImuLog log;
  ImuReadCounts counts;
};

namespace detail {

inline bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

inline std::array<std::size_t, 3> columns3(const CsvReader& csv, const char* x, const char* y, const char* z) {
  return {csv.column(x), csv.column(y), csv.column(z)};
}
inline std::optional<std::array<std::size_t, 3>> find3(const CsvReader& csv, const char* x, const char* y, const char* z) {
  auto a = csv.find_column(x), b = csv.find_column(y), c = csv.find_column(z);
  if (a && b && c) return std::array<std::size_t, 3>{*a, *b, *c};
  return std::nullopt;
}
/// Reads three numbers; nullopt if all are blank (that sensor has no sample in this row).
inline std::optional<Eigen::Vector3d> read3(const CsvReader& csv, const std::array<std::size_t, 3>& c) {
  if (csv.blank(c[0]) && csv.blank(c[1]) && csv.blank(c[2])) return std::nullopt;
  return Eigen::Vector3d(csv.required_number(c[0]), csv.required_number(c[1]), csv.required_number(c[2]));
}

}  // namespace detail

/// GSDC `device_imu.csv` (see the file comment) already opened as `csv`. Every series' origin is the
/// first row's time.
inline ImuReadResult read_gsdc_device_imu(CsvReader& csv) {
  ImuReadResult res;
  const std::size_t c_type = csv.column("MessageType");
  const std::size_t c_ms = csv.column("utcTimeMillis");
  const auto c_m = detail::columns3(csv, "MeasurementX", "MeasurementY", "MeasurementZ");
  const auto c_b = detail::find3(csv, "BiasX", "BiasY", "BiasZ");
  std::optional<gnss::GpsTime> origin;
  while (csv.next()) {
    ++res.counts.rows;
    const std::string_view type = csv.str(c_type);
    pdr::ImuSeries* series = nullptr;
    bool uncal = false;
    std::size_t* count = nullptr;
    if (type == "UncalAccel" || type == "Accel") {
      series = &res.log.accel_mps2;
      count = &res.counts.accel;
      uncal = type == "UncalAccel";
    } else if (type == "UncalMag" || type == "Mag") {
      series = &res.log.mag_ut;
      count = &res.counts.mag;
      uncal = type == "UncalMag";
    } else if (type == "UncalGyro" || type == "Gyro") {
      series = &res.log.gyro_radps;
      count = &res.counts.gyro;
      uncal = type == "UncalGyro";
    } else {
      ++res.counts.skipped_types[std::string(type)];
      continue;
    }
    const gnss::GpsTime t = gnss::GpsTime::from_unix_ms(csv.integer(c_ms));
    if (!origin) {
      origin = t;
      res.log.accel_mps2.origin = res.log.mag_ut.origin = res.log.gyro_radps.origin = t;
    }
    const std::optional<Eigen::Vector3d> v = detail::read3(csv, c_m);
    if (!v) {
      ++res.counts.truncated_rows;
      continue;
    }
    std::optional<Eigen::Vector3d> b;
    if (c_b) b = detail::read3(csv, *c_b);
    if (!detail::finite3(*v) || (b && !detail::finite3(*b))) {
      ++res.counts.non_finite_rows;
      continue;
    }
    const double ts = t - *origin;
    if (uncal && b)
      series->push_back(ts, *v, *b);
    else
      series->push_back(ts, *v);
    ++*count;
  }
  return res;
}
inline ImuReadResult read_gsdc_device_imu(const std::string& path) {
  CsvReader csv = CsvReader::open(path);
  return read_gsdc_device_imu(csv);
}

struct PlainImuOptions {
  gnss::GpsTime origin{};  ///< time of t_s == 0
};

/// Plain CSV (see the file comment) already opened as `csv`.
inline ImuReadResult read_plain_imu_csv(CsvReader& csv, const PlainImuOptions& opt = {}) {
  ImuReadResult res;
  const std::size_t c_t = csv.column("t_s");
  double acc_scale = 1.0, gyro_scale = 1.0;
  auto c_a = detail::find3(csv, "ax_mps2", "ay_mps2", "az_mps2");
  if (!c_a) {
    c_a = detail::find3(csv, "ax_g", "ay_g", "az_g");
    acc_scale = pdr::kStandardGravity_mps2;
  }
  if (!c_a) throw ParseError(csv.file(), csv.header_line(), "ax_mps2", "missing accelerometer columns (ax_mps2.. or ax_g..)");
  const auto c_m = detail::find3(csv, "mx_ut", "my_ut", "mz_ut");
  auto c_g = detail::find3(csv, "gx_radps", "gy_radps", "gz_radps");
  if (!c_g) {
    c_g = detail::find3(csv, "gx_dps", "gy_dps", "gz_dps");
    gyro_scale = gnss::kPi / 180.0;
  }
  res.log.accel_mps2.origin = res.log.mag_ut.origin = res.log.gyro_radps.origin = opt.origin;
  while (csv.next()) {
    ++res.counts.rows;
    const double t = csv.required_number(c_t);
    const auto a = detail::read3(csv, *c_a);
    const auto m = c_m ? detail::read3(csv, *c_m) : std::nullopt;
    const auto g = c_g ? detail::read3(csv, *c_g) : std::nullopt;
    if (!std::isfinite(t) || (a && !a->allFinite()) || (m && !m->allFinite()) || (g && !g->allFinite())) {
      ++res.counts.non_finite_rows;
      continue;
    }
    if (a) {
      res.log.accel_mps2.push_back(t, acc_scale * *a);
      ++res.counts.accel;
    }
    if (m) {
      res.log.mag_ut.push_back(t, *m);
      ++res.counts.mag;
    }
    if (g) {
      res.log.gyro_radps.push_back(t, gyro_scale * *g);
      ++res.counts.gyro;
    }
  }
  return res;
}
inline ImuReadResult read_plain_imu_csv(const std::string& path, const PlainImuOptions& opt = {}) {
  CsvReader csv = CsvReader::open(path);
  return read_plain_imu_csv(csv, opt);
}

struct WalkImuOptions {
  gnss::GpsTime origin{};  ///< time of t_ms == 0 (the device clock's zero; unknown upstream)
  double accel_unit_mps2 = pdr::kStandardGravity_mps2;  ///< the file's accelerometer is in g
  double gyro_unit_radps = gnss::kPi / 180.0;                ///< degrees/s (see the file comment)
};

/// The walk-imu-rtk `imu_*.csv` (see the file comment) from its text in memory; `path` names it in errors.
inline ImuReadResult parse_walk_imu_csv(const std::string& text, const std::string& path, const WalkImuOptions& opt = {}) {
  ImuReadResult res;
  // The file has no header row: give CsvReader one; its line numbers are then one too high.
  CsvOptions co;
  co.allow_short_rows = true;
  co.skip_comments = false;
  CsvReader csv(path, "ax_g,ay_g,az_g,gx,gy,gz,t_ms\n" + text, co);
  res.log.accel_mps2.origin = res.log.gyro_radps.origin = opt.origin;
  try {
    while (csv.next()) {
      ++res.counts.rows;
      bool truncated = false;
      for (std::size_t c = 0; c < 7; ++c) truncated = truncated || csv.blank(c);
      if (truncated) {
        ++res.counts.truncated_rows;
        continue;
      }
      const double t_s = static_cast<double>(csv.integer(6)) * 1e-3;
      const Eigen::Vector3d a(csv.number(0), csv.number(1), csv.number(2));
      const Eigen::Vector3d g(csv.number(3), csv.number(4), csv.number(5));
      if (!a.allFinite() || !g.allFinite()) {
        ++res.counts.non_finite_rows;
        continue;
      }
      res.log.accel_mps2.push_back(t_s, opt.accel_unit_mps2 * a);
      res.log.gyro_radps.push_back(t_s, opt.gyro_unit_radps * g);
      ++res.counts.accel;
      ++res.counts.gyro;
    }
  } catch (const ParseError& e) {
    // Re-state the line number of the file itself (without the header line added above).
    const std::string msg = e.what();
    const auto pos = msg.find("': ");
    throw ParseError(path, e.line() > 0 ? e.line() - 1 : 0, e.field(),
                     pos == std::string::npos ? msg : msg.substr(pos + 3));
  }
  return res;
}
inline ImuReadResult read_walk_imu_csv(const std::string& path, const WalkImuOptions& opt = {}) {
  return parse_walk_imu_csv(read_text_file(path), path, opt);
}

}  // namespace canyon::io
