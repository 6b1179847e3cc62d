// SPDX-License-Identifier: MIT
#pragma once
/// \file imu_sample.hpp
/// The IMU data types every reader fills and the PDR pipeline consumes.
///
/// A series stores one `gnss::GpsTime` origin and, per sample, a `double` offset in seconds from it:
/// 8 bytes a sample instead of a full time object, exact enough (a double holds 1 ns over ~100 days)
/// and cheap at 500 Hz. Samples are kept exactly as recorded (possibly unsorted, duplicated, with
/// gaps or saturated values); `pdr::sanitize` (imu_preprocess.hpp) sorts, deduplicates and counts.
///
/// Frame: the phone's body frame, Android convention (x to the right of the screen, y up the
/// screen, z out of the screen). Units: accelerometer m/s^2 (specific force: a phone lying flat
/// reads about +9.81 on z), magnetometer microtesla, gyroscope rad/s.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/time.hpp>

namespace canyon::pdr {

/// One sensor's samples over time.
/// Invariant: `t_s.size() == value.size()`, and `bias` is either empty or the same size.
struct ImuSeries {
  gnss::GpsTime origin{};            ///< time of t_s == 0 (GPS time scale)
  std::vector<double> t_s;           ///< sample time, seconds since `origin`, as recorded
  std::vector<Eigen::Vector3d> value;  ///< measurement in the phone frame (units: see the file comment)
  /// Android `Uncal*` sensors report the raw value and the sensor's own bias estimate separately:
  /// then `uncalibrated` is true, `value` holds the raw value and `bias` the estimate
  /// (calibrated = value - bias). For calibrated sensors `bias` is empty (or holds what the
  /// source reported and `uncalibrated` is false: `value` is then already corrected).
  bool uncalibrated = false;
  std::vector<Eigen::Vector3d> bias;
  /// Sensor full-scale range in the series' units (Android `Sensor.getMaximumRange()`), 0 if
  /// unknown. Samples with any |component| >= 0.999 * full_scale count as saturated.
  double full_scale = 0.0;

  std::size_t size() const noexcept { return t_s.size(); }
  bool empty() const noexcept { return t_s.empty(); }
  void clear() {
    t_s.clear();
    value.clear();
    bias.clear();
  }
  void reserve(std::size_t n) {
    t_s.reserve(n);
    value.reserve(n);
  }
  /// Append a calibrated sample (or a raw one when no bias is known).
  void push_back(double t_since_origin_s, const Eigen::Vector3d& v) {
    t_s.push_back(t_since_origin_s);
    value.push_back(v);
    if (!bias.empty()) bias.push_back(Eigen::Vector3d::Zero());  // keep bias parallel to value
  }
  /// Append an uncalibrated sample with the sensor's bias estimate; sets `uncalibrated`.
  void push_back(double t_since_origin_s, const Eigen::Vector3d& v, const Eigen::Vector3d& b) {
    uncalibrated = true;
    bias.resize(value.size(), Eigen::Vector3d::Zero());
    t_s.push_back(t_since_origin_s);
    value.push_back(v);
    bias.push_back(b);
  }
  /// Absolute time of sample i.
  gnss::GpsTime time(std::size_t i) const { return origin + t_s[i]; }
  /// Seconds since `origin` of an absolute time (the inverse of `time`).
  double offset_s(const gnss::GpsTime& t) const { return t - origin; }
  /// The bias-corrected measurement of sample i (value - bias when uncalibrated with a bias).
  Eigen::Vector3d calibrated(std::size_t i) const {
    if (uncalibrated && bias.size() == value.size()) return value[i] - bias[i];
    return value[i];
  }
};

/// What one recording holds: accelerometer (required for PDR), magnetometer (for heading; may be
/// empty) and gyroscope (not used by the paper's PDR; kept for other users; may be empty).
/// Each series has its own origin; readers normally give all three the same origin.
struct ImuLog {
  ImuSeries accel_mps2;  ///< specific force, m/s^2, phone frame
  ImuSeries mag_ut;      ///< magnetic field, microtesla, phone frame
  ImuSeries gyro_radps;  ///< angular rate, rad/s, phone frame
  bool has_magnetometer() const noexcept { return !mag_ut.empty(); }
};

}  // namespace canyon::pdr
