// SPDX-License-Identifier: MIT
#pragma once
/// \file imu_plausibility.hpp
/// Is an accelerometer series one PDR can run on? After `sanitize` (imu_preprocess.hpp: sorted,
/// duplicated and non-finite samples dropped, absurd values beyond `max_accel_mps2` dropped) the
/// series is refused whole — no PDR at all, with the reason — when
///  - fewer than 2 samples with distinct time stamps are left (e.g. every time stamp the same);
///  - its median sample rate is below `min_rate_hz` (20 Hz: the step detector's peaks of ~2 Hz
///    walking need several samples per step phase; a 1 Hz log has none);
///  - the median magnitude of the specific force is outside [min_gravity_mps2, max_gravity_mps2]
///    (a phone carried by a walker averages about 9.81 m/s²: all zeros, or a series in g instead of
///    m/s², is not an accelerometer in m/s²).
/// What was dropped but left a usable series is counted (ImuPlausibility) and reported in one line
/// (imu_summary) for the warning a program prints.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include <canyon/pdr/imu_preprocess.hpp>
#include <canyon/util/error.hpp>

namespace canyon::pdr {

struct ImuPlausibilitySettings {
  double min_rate_hz = 20.0;         ///< below: no step detection possible
  double min_gravity_mps2 = 7.8;     ///< median |a| band (9.81 ± 2)
  double max_gravity_mps2 = 11.8;
  double max_accel_mps2 = 16.0 * 9.80665;  ///< |a| above (16 g, the largest phone full scale): dropped as absurd
};

/// The verdict on one accelerometer series, with what was dropped on the way.
struct ImuPlausibility {
  bool checked = false;  ///< false when no accelerometer series was given
  bool usable = true;    ///< false: the whole series was refused (reason says why)
  std::string reason;
  std::size_t input = 0, kept = 0;
  std::size_t absurd = 0, non_finite = 0, duplicates = 0, out_of_order = 0, saturated = 0;
  double median_rate_hz = 0.0;
  double median_magnitude_mps2 = 0.0;
  double max_accel_mps2 = 0.0;  ///< the absurd-value bound applied
};

/// Checks a sanitized accelerometer series (its `report` from sanitize) against `s`.
inline ImuPlausibility assess_accelerometer(const SanitizeReport& report, const CleanSeries& clean,
                                            const ImuPlausibilitySettings& s = {}) {
  ImuPlausibility p;
  p.checked = report.input > 0;
  p.input = report.input;
  p.kept = report.kept;
  p.absurd = report.absurd;
  p.non_finite = report.non_finite;
  p.duplicates = report.duplicates;
  p.out_of_order = report.out_of_order;
  p.saturated = report.saturated;
  p.median_rate_hz = report.median_rate_hz;
  p.max_accel_mps2 = s.max_accel_mps2;
  if (!p.checked) return p;
  char buf[200];
  if (clean.size() < 2) {
    p.usable = false;
    std::snprintf(buf, sizeof buf, "%zu of %zu samples left with distinct time stamps and plausible values", clean.size(),
                  report.input);
    p.reason = buf;
    return p;
  }
  std::vector<double> mag(clean.size());
  for (std::size_t i = 0; i < clean.size(); ++i) mag[i] = clean.value[i].norm();
  std::nth_element(mag.begin(), mag.begin() + mag.size() / 2, mag.end());
  p.median_magnitude_mps2 = mag[mag.size() / 2];
  if (!(report.median_rate_hz >= s.min_rate_hz)) {
    p.usable = false;
    std::snprintf(buf, sizeof buf, "median sample rate %.3g Hz below the %.3g Hz step detection needs",
                  report.median_rate_hz, s.min_rate_hz);
    p.reason = buf;
  } else if (!(p.median_magnitude_mps2 >= s.min_gravity_mps2 && p.median_magnitude_mps2 <= s.max_gravity_mps2)) {
    p.usable = false;
    std::snprintf(buf, sizeof buf, "median |a| %.3g m/s^2 outside [%.3g, %.3g] (no gravity: not an accelerometer in m/s^2)",
                  p.median_magnitude_mps2, s.min_gravity_mps2, s.max_gravity_mps2);
    p.reason = buf;
  }
  return p;
}

/// One line for a warning, empty when nothing was dropped or refused: "accelerometer refused (no
/// PDR): median sample rate 1 Hz below ..." or "accelerometer: 1 of 6000 samples dropped (|a|
/// above 156.9 m/s^2: 1, non-finite: 0, duplicated time stamp: 0); 0 out of order (sorted)".
inline std::string imu_summary(const ImuPlausibility& p) {
  if (!p.checked) return {};
  const std::size_t dropped = p.input - p.kept;
  if (p.usable && dropped == 0 && p.out_of_order == 0) return {};
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%zu of %zu samples dropped (|a| above %.4g m/s^2: %zu, non-finite: %zu, duplicated time stamp: %zu); "
                "%zu out of order (sorted)",
                dropped, p.input, p.max_accel_mps2, p.absurd, p.non_finite, p.duplicates, p.out_of_order);
  if (!p.usable) return "accelerometer refused (no PDR): " + p.reason + "; " + buf;
  return std::string("accelerometer: ") + buf;
}

/// Throws canyon::Error with `what` and the reason when the series was refused.
inline void require_usable(const ImuPlausibility& p, const std::string& what) {
  if (p.checked && !p.usable) throw Error(what + ": accelerometer refused (no PDR possible): " + p.reason);
}

}  // namespace canyon::pdr
