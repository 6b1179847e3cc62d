// SPDX-License-Identifier: MIT
#pragma once
/// \file android_gnss_logger.hpp
/// Reader of Android GnssLogger text logs (every version seen: 1.4 (Android N), v2.0.0.1, v2.0.4.2,
/// v3.0.x; GSDC 2021/2022/2023 `*_GnssLog.txt` / `gnss_log.txt`). The `# Raw,...`, `# Fix,...`, ...
/// header lines define each record type's columns per file; records are parsed by those names.
///
/// Raw -> gnss::ObservationLog (one epoch per TimeNanos). Pseudorange from the Android fields
/// (GSA white paper "Using GNSS raw measurements on Android devices", 2017, §2.4; Android
/// GnssMeasurement/GnssClock reference), in integer nanoseconds so the result keeps millimetres:
///   t_Rx  = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos)       [GPS ns since 1980-01-06]
///   GPS, QZSS, IRNSS, SBAS:  t_Rx mod week;          Galileo (TOW known): t_Rx mod week;
///   Galileo, only E1C 2nd code lock: t_Rx mod 100 ms; BeiDou: (t_Rx - 14 s) mod week;
///   GLONASS: (t_Rx + 3 h - leap seconds) mod day (GLONASS time of day, UTC(SU) + 3 h);
///   rho = c * (t_Rx,mod - ReceivedSvTimeNanos), wrapped across the week/day/100-ms boundary.
/// A pseudorange is given only when the State bits make ReceivedSvTimeNanos unambiguous
/// (CODE_LOCK and TOW_DECODED/TOW_KNOWN; GLO_TOD_DECODED/KNOWN; GAL E1C_2ND_CODE_LOCK; never with
/// MSEC_AMBIGUOUS) and it is plausible; otherwise it is NaN with kObsPseudorangeRejected, and the
/// reason is counted per epoch (`AndroidRawReport`). Doppler, C/N0 and carrier phase are kept either way.
/// Epoch time = receiver GPS time TimeNanos - (FullBiasNanos + BiasNanos) (the receiver's own clock
/// estimate applied, as in Google's RINEX files). An epoch whose FullBiasNanos is blank or "NaN" is
/// kept without measurements, timed with the bias of the nearest epoch of the same clock
/// (HardwareClockDiscontinuityCount), so that it is reported downstream; it is dropped, and counted,
/// only when no epoch of that clock has a bias. A blank or non-finite Cn0DbHz gives no pseudorange
/// (AndroidReject::kNoCn0), ConstellationType 0 / blank / unknown and invalid Svids are counted.
///
/// Other records: Accel/Gyro/Mag -> `imu` (pdr::ImuLog), UncalAccel/UncalGyro/UncalMag ->
/// `imu_uncalibrated` (with the sensor's bias estimate), Fix, OrientationDeg and Status -> structs.
/// Nav, Agc and unknown record types are counted, never fatal. A row with a bad number, a field count
/// different from its header, or a known type without a header line throws ParseError naming file,
/// line and column (or, with AndroidLogOptions::skip_malformed_rows, is skipped and reported).
/// STATE_MSEC_AMBIGUOUS pseudoranges are fixed with another signal of the same satellite when
/// possible (AndroidLogOptions::resolve_msec_ambiguity).
///
/// Parts: android/log_types.hpp (what is returned), android/pseudorange.hpp (the pseudorange and
/// receiver time from the Android fields), android/detail/ (one handler per record type); this file
/// holds the parse loop.

#include <canyon/io/android/detail/fix_status_records.hpp>
#include <canyon/io/android/detail/raw_records.hpp>
#include <canyon/io/android/detail/record_fields.hpp>
#include <canyon/io/android/detail/sensor_records.hpp>
#include <canyon/io/android/log_types.hpp>
#include <canyon/io/android/pseudorange.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::detail {

/// "# Version: v3.0.6.4 Platform: 14 Manufacturer: Google Model: Pixel 7" or "# Version: 1.4.0.0,
/// Platform: N" (`h` without the '#') -> version, platform, manufacturer, model.
inline void read_android_version_line(std::string_view h, io::AndroidLog& out) {
  auto grab = [&](std::string_view key) -> std::string {
    std::size_t p = h.find(key);
    if (p == std::string_view::npos) return {};
    std::size_t b = p + key.size();
    std::size_t e = h.size();
    for (std::string_view nk : {"Platform:", "Manufacturer:", "Model:"}) {
      std::size_t q = h.find(nk, b);
      if (q != std::string_view::npos) e = std::min(e, q);
    }
    std::string v(io::trim(h.substr(b, e - b)));
    while (!v.empty() && v.back() == ',') v.pop_back();
    return v;
  };
  out.version = grab("Version:");
  out.platform = grab("Platform:");
  out.manufacturer = grab("Manufacturer:");
  out.model = grab("Model:");
}

/// "# Type,Col1,Col2,..." (`h` without the '#'): defines the columns of records of Type (a word of
/// letters and digits). Returns false for any other comment.
inline bool read_android_columns_line(std::string_view h, AndroidRecordFields& fields, io::AndroidLog& out) {
  const std::size_t comma = h.find(',');
  if (comma == std::string_view::npos || comma == 0) return false;
  std::string type(io::trim(h.substr(0, comma)));
  bool word = !type.empty();
  for (char ch : type) word = word && (std::isalnum(static_cast<unsigned char>(ch)) != 0);
  if (!word) return false;
  fields.split(h);
  std::vector<std::string> cols;
  for (auto s : fields.fields()) cols.emplace_back(s);
  out.columns[type] = std::move(cols);
  return true;
}

/// Record types this reader knows (Nav and Agc are counted, not parsed).
inline bool is_known_android_record(std::string_view t) {
  static const char* const kKnown[] = {"Raw", "Fix", "Accel", "UncalAccel", "Gyro", "UncalGyro", "Mag", "UncalMag",
                                       "OrientationDeg", "Status", "Nav", "Agc"};
  for (const char* k : kKnown)
    if (t == k) return true;
  return false;
}

/// Checks the record's field count against its header, then hands it to its type's handler.
inline void read_android_record(const AndroidRecordFields& r, const std::string& type, AndroidRawRecords& raw,
                                AndroidSensorRecords& sensors, io::AndroidLog& out) {
  const std::size_t n = r.size(), n_cols = r.columns().size();
  if (n < n_cols)
    r.fail(r.columns()[n], type + " record has " + std::to_string(n) + " fields, its header " + std::to_string(n_cols) +
                               " (truncated line?)");
  if (n > n_cols)
    r.fail("", type + " record has " + std::to_string(n) + " fields, its header " + std::to_string(n_cols));
  if (type == "Raw") raw.read(r, out);
  else if (type == "Fix") read_android_fix(r, out);
  else if (type == "OrientationDeg") sensors.read_orientation(r, out);
  else if (type == "Status") read_android_status(r, out);
  else sensors.read_imu(r, type, out);
}

}  // namespace canyon::detail

namespace canyon::io {

/// Parses GnssLogger text already in memory; `name` is used in error messages.
inline AndroidLog parse_android_gnss_log(std::string_view text, const std::string& name,
                                         const AndroidLogOptions& opt = {}) {
  AndroidLog out;
  LineReader lines(text);
  TextLine ln;
  canyon::detail::AndroidRecordFields fields(name);
  canyon::detail::AndroidRawRecords raw(opt);
  canyon::detail::AndroidSensorRecords sensors;
  while (lines.next(ln)) {
    std::string_view l = trim(ln.text);
    if (l.empty()) continue;
    if (l[0] == '#') {
      const std::string_view h = trim(l.substr(1));
      if (h.rfind("Version:", 0) == 0) canyon::detail::read_android_version_line(h, out);
      else if (canyon::detail::read_android_columns_line(h, fields, out)) raw.columns_changed();  // columns may have moved
      continue;
    }
    fields.split(l);
    const std::string type(fields[0]);
    ++out.record_counts[type];
    auto it = out.columns.find(type);
    if (!canyon::detail::is_known_android_record(type)) {
      ++out.unknown_record_counts[type];
      continue;
    }
    if (type == "Nav" || type == "Agc") continue;  // counted; not used by canyon
    if (it == out.columns.end()) {
      // A known record whose columns no "# Type,..." header line defines: cannot be read by name.
      ParseError e(name, ln.number, type, "no '# " + type + ",...' header line defines the columns of this record");
      if (!opt.skip_malformed_rows) throw e;
      ++out.records_without_header;
      out.malformed_rows.push_back(e);
      continue;
    }
    fields.set_record(&it->second, ln.number);
    try {
      canyon::detail::read_android_record(fields, type, raw, sensors, out);
    } catch (const ParseError& e) {
      if (!opt.skip_malformed_rows) throw;
      out.malformed_rows.push_back(e);
    }
  }
  raw.finish(out);
  sensors.finish(out);
  return out;
}

/// Reads the GnssLogger file `path` (plain text; decompress .xz/.zip first).
inline AndroidLog read_android_gnss_log(const std::string& path, const AndroidLogOptions& opt = {}) {
  const std::string text = read_text_file(path);
  return parse_android_gnss_log(text, path, opt);
}

}  // namespace canyon::io
