// SPDX-License-Identifier: MIT
#pragma once
/// \file android/detail/sensor_records.hpp
/// GnssLogger sensor records: Accel, Gyro, Mag -> AndroidLog::imu, UncalAccel, UncalGyro, UncalMag ->
/// AndroidLog::imu_uncalibrated (value and the sensor's bias estimate), OrientationDeg ->
/// AndroidLog::orientations. Samples are timed at the end of the file, when the boot-clock-to-GPS
/// mapping is known.

#include <canyon/gnss/time.hpp>
#include <canyon/io/android/detail/record_fields.hpp>
#include <canyon/io/android/log_types.hpp>
#include <canyon/pdr/imu_sample.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace canyon::detail {

/// Reader state across the sensor records of one file.
class AndroidSensorRecords {
 public:
  /// Reads one Accel/Gyro/Mag/UncalAccel/UncalGyro/UncalMag record of type `type`.
  void read_imu(const AndroidRecordFields& r, const std::string& type, io::AndroidLog& out) {
    const auto& C = r.columns();
    const bool uncal = type.rfind("Uncal", 0) == 0;
    const int i_utc = r.col("utcTimeMillis");
    const int i_el = r.col("elapsedRealtimeNanos");
    if (i_utc < 0 && i_el < 0) r.fail("utcTimeMillis", type + " header has no time column");
    // Values are the 3 columns after the time columns; bias/drift the 3 after those (Uncal*).
    const int first = std::max(i_utc, i_el) + 1;
    if (static_cast<int>(C.size()) < first + (uncal ? 6 : 3)) r.fail(type, "header has too few value columns");
    const std::int64_t utc = i_utc >= 0 ? *r.i64(i_utc, true) : 0;
    const auto el = r.i64(i_el, false);
    r.check_times(i_utc, utc, i_el, el);
    auto vec3 = [&](int i0) {  // components parsed in order: an error names the first bad column
      const double x = r.num(i0), y = r.num(i0 + 1), z = r.num(i0 + 2);
      return Eigen::Vector3d(x, y, z);
    };
    const Eigen::Vector3d v = vec3(first);
    SeriesTimes* times = nullptr;
    pdr::ImuSeries& S = series_of(type, times, out);
    if (uncal) S.push_back(0.0, v, vec3(first + 3));
    else S.push_back(0.0, v);
    times->elapsed_ns.push_back(el ? *el : -1);
    times->utc_ms.push_back(utc);
    if (el) note_offset(utc, *el);
  }

  /// Reads one OrientationDeg record.
  void read_orientation(const AndroidRecordFields& r, io::AndroidLog& out) {
    const int i_utc = r.col("utcTimeMillis");
    io::AndroidOrientation o;
    o.line = r.line();
    o.yaw_deg = r.num(r.col("yawDeg"));
    o.roll_deg = r.num(r.col("rollDeg"));
    o.pitch_deg = r.num(r.col("pitchDeg"));
    const std::int64_t utc = i_utc >= 0 ? *r.i64(i_utc, true) : 0;
    const int i_el = r.col("elapsedRealtimeNanos");
    const auto el = r.i64(i_el, false);
    r.check_times(i_utc, utc, i_el, el);
    o.time = gnss::GpsTime::from_unix_ms(utc);
    out.orientations.push_back(o);
    orient_times_.push_back({utc, el});
  }

  /// After the last record: times every sample. utcTimeMillis is the logging time (ms, truncated);
  /// elapsedRealtimeNanos the sensor event time (ns, boot clock). The boot-clock-to-UTC offset is the
  /// median of (utc_ms * 1e6 - elapsed_ns) over the sensor rows: robust to logging delays, ~1 ms
  /// absolute (the median logging latency), exact relative spacing. Rows without
  /// elapsedRealtimeNanos use utcTimeMillis (1 ms resolution). Every series gets one origin, the
  /// whole second at or before the earliest sample.
  void finish(io::AndroidLog& out) {
    for (const auto& r : orient_times_)
      if (r.elapsed_ns) note_offset(r.utc_ms, *r.elapsed_ns);
    std::optional<std::int64_t> boot_to_unix_ns;
    if (!boot_offsets_.empty()) {
      std::nth_element(boot_offsets_.begin(), boot_offsets_.begin() + boot_offsets_.size() / 2, boot_offsets_.end());
      boot_to_unix_ns = boot_offsets_[boot_offsets_.size() / 2];
    }
    auto gps_of = [&](std::int64_t utc_ms, std::int64_t el) {
      if (el >= 0 && boot_to_unix_ns) {
        const std::int64_t unix_ns = el + *boot_to_unix_ns;
        const std::int64_t ms = gnss::detail::floor_div(unix_ns, 1000000);
        return gnss::GpsTime::from_unix_ms(ms) + static_cast<double>(unix_ns - ms * 1000000) * 1e-9;
      }
      return gnss::GpsTime::from_unix_ms(utc_ms);
    };
    for (std::size_t i = 0; i < out.orientations.size(); ++i)
      out.orientations[i].time = gps_of(orient_times_[i].utc_ms, orient_times_[i].elapsed_ns.value_or(-1));
    std::optional<gnss::GpsTime> origin;
    for (const auto& st : series_times_)
      for (std::size_t i = 0; i < st.utc_ms.size(); ++i) {
        const gnss::GpsTime g = gps_of(st.utc_ms[i], st.elapsed_ns[i]);
        if (!origin || g < *origin) origin = g;
      }
    if (!origin) return;
    *origin = gnss::GpsTime::from_seconds(origin->whole_s(), 0.0);
    for (const char* type : {"Accel", "Mag", "Gyro", "UncalAccel", "UncalMag", "UncalGyro"}) {
      SeriesTimes* times = nullptr;
      pdr::ImuSeries& S = series_of(type, times, out);
      S.origin = *origin;
      for (std::size_t i = 0; i < S.t_s.size(); ++i) S.t_s[i] = gps_of(times->utc_ms[i], times->elapsed_ns[i]) - *origin;
    }
  }

 private:
  // Sensor samples go straight into their series; their raw time keys are kept aside (16 bytes a
  // sample) until the boot-clock-to-GPS mapping is known at the end of the file.
  struct SeriesTimes {
    std::vector<std::int64_t> elapsed_ns;  // -1 if the row has no elapsedRealtimeNanos
    std::vector<std::int64_t> utc_ms;
  };
  struct TimedRow {
    std::int64_t utc_ms;
    std::optional<std::int64_t> elapsed_ns;
  };

  pdr::ImuSeries& series_of(const std::string& type, SeriesTimes*& times, io::AndroidLog& out) {
    const bool uncal = type.rfind("Uncal", 0) == 0;
    pdr::ImuLog& L = uncal ? out.imu_uncalibrated : out.imu;
    const int k = (type.find("Accel") != std::string::npos) ? 0 : (type.find("Mag") != std::string::npos) ? 1 : 2;
    times = &series_times_[static_cast<std::size_t>(k + (uncal ? 3 : 0))];
    return k == 0 ? L.accel_mps2 : k == 1 ? L.mag_ut : L.gyro_radps;
  }

  void note_offset(std::int64_t utc_ms, std::int64_t elapsed_ns) {
    // Keep all of the first 100000, then every 16th: the median needs no more.
    if (utc_ms <= 0) return;
    if (boot_offset_rows_++ < 100000 || boot_offset_rows_ % 16 == 0) boot_offsets_.push_back(utc_ms * 1000000 - elapsed_ns);
  }

  std::array<SeriesTimes, 6> series_times_;
  std::vector<TimedRow> orient_times_;
  std::vector<std::int64_t> boot_offsets_;  // utc_ms * 1e6 - elapsed_ns, sampled
  std::size_t boot_offset_rows_ = 0;
};

}  // namespace canyon::detail
