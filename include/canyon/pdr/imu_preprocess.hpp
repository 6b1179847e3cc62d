// SPDX-License-Identifier: MIT
#pragma once
/// \file imu_preprocess.hpp
/// Turns a recorded IMU series (any rate 20-500 Hz, possibly unsorted, duplicated, gappy or
/// saturated) into a clean, uniformly sampled series the PDR filters can run on, and counts every
/// repair it makes.
///
/// 1. `sanitize`: stable sort by time; samples with a non-finite time or value dropped, and those
///    above an absurd magnitude when one is set (SanitizeSettings::max_abs_value); samples with
///    the same timestamp as the previous one dropped (the first is kept); saturated samples flagged.
/// 2. `resample_uniform`: onto a grid of `rate_hz`. A grid point takes the mean of the raw samples
///    within +-dt/2 (a box anti-alias filter when the input is faster than the grid), or the linear
///    interpolation of its two neighbours when no raw sample falls in its cell (input slower than
///    the grid). A grid point whose neighbours are more than `max_gap_s` apart is marked invalid:
///    nothing is invented across a gap, and the filters downstream restart after it.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include <canyon/pdr/imu_sample.hpp>

namespace canyon::pdr {

/// What `sanitize` found and repaired.
struct SanitizeReport {
  std::size_t input = 0;        ///< samples given
  std::size_t kept = 0;         ///< samples left
  std::size_t out_of_order = 0; ///< samples whose time was earlier than the previous sample's
  std::size_t duplicates = 0;   ///< samples dropped for repeating the previous timestamp
  std::size_t non_finite = 0;   ///< samples dropped for a NaN/inf time or value
  std::size_t absurd = 0;       ///< samples dropped for a magnitude above SanitizeSettings::max_abs_value
  std::size_t saturated = 0;    ///< samples kept but flagged as clipped (see SanitizeSettings)
  std::size_t gaps = 0;         ///< intervals between kept samples longer than the gap threshold
  double max_gap_s = 0.0;       ///< longest interval between kept samples
  double median_rate_hz = 0.0;  ///< 1 / median sample interval (0 if fewer than 2 samples)
};

struct SanitizeSettings {
  /// An interval longer than this counts as a gap (and is not interpolated across by
  /// resample_uniform when it is given the same value).
  double max_gap_s = 0.25;
  /// Saturation detection when the series' `full_scale` is unknown (0): a component counts as
  /// clipped when it sits at the series' extreme value (within `saturation_tolerance`) for at
  /// least `saturation_run` consecutive samples and that extreme is at least `min_saturation_level`
  /// (phone accelerometers clip at 2, 4, 8 or 16 g; 19 m/s^2 is just below 2 g). Noise makes an
  /// unclipped sensor repeat its extreme value only by chance.
  double min_saturation_level = 19.0;
  int saturation_run = 3;
  double saturation_tolerance = 1e-6;
  /// Samples whose (bias-corrected) magnitude is above this are dropped as absurd (counted in
  /// SanitizeReport::absurd); 0: no limit. The PDR pipeline sets it for the accelerometer
  /// (ImuPlausibilitySettings::max_accel_mps2).
  double max_abs_value = 0.0;
};

/// A clean series after `sanitize`: sorted, unique times, finite values, saturation flags.
struct CleanSeries {
  gnss::GpsTime origin{};
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> value;  ///< bias-corrected (ImuSeries::calibrated)
  std::vector<std::uint8_t> saturated;  ///< 1 if any raw (uncorrected) component was clipped
  std::size_t size() const noexcept { return t_s.size(); }
};

/// Sorts, deduplicates, drops non-finite samples and flags saturation (see the file comment).
inline CleanSeries sanitize(const ImuSeries& in, SanitizeReport& report, const SanitizeSettings& s = {}) {
  report = SanitizeReport{};
  report.input = in.size();
  CleanSeries out;
  out.origin = in.origin;
  const std::size_t n = std::min(in.t_s.size(), in.value.size());
  std::vector<std::size_t> idx;
  idx.reserve(n);
  double prev = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d v = in.calibrated(i);
    if (!std::isfinite(in.t_s[i]) || !v.allFinite()) {
      ++report.non_finite;
      continue;
    }
    if (s.max_abs_value > 0.0 && v.norm() > s.max_abs_value) {
      ++report.absurd;
      continue;
    }
    if (in.t_s[i] < prev) ++report.out_of_order;
    prev = in.t_s[i];
    idx.push_back(i);
  }
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return in.t_s[a] < in.t_s[b]; });
  out.t_s.reserve(idx.size());
  out.value.reserve(idx.size());
  std::vector<Eigen::Vector3d> raw;  // as measured: clipping happens before any bias correction
  raw.reserve(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const double t = in.t_s[idx[k]];
    if (!out.t_s.empty() && t == out.t_s.back()) {
      ++report.duplicates;
      continue;
    }
    out.t_s.push_back(t);
    out.value.push_back(in.calibrated(idx[k]));
    raw.push_back(in.value[idx[k]]);
  }
  const std::size_t m = out.t_s.size();
  report.kept = m;
  out.saturated.assign(m, 0);

  // Saturation: known full scale, or a run at the series' extreme.
  for (int c = 0; c < 3; ++c) {
    if (in.full_scale > 0.0) {
      for (std::size_t i = 0; i < m; ++i)
        if (std::abs(raw[i][c]) >= 0.999 * in.full_scale) out.saturated[i] = 1;
      continue;
    }
    double hi = -INFINITY, lo = INFINITY;
    for (std::size_t i = 0; i < m; ++i) {
      hi = std::max(hi, raw[i][c]);
      lo = std::min(lo, raw[i][c]);
    }
    for (double extreme : {hi, lo}) {
      if (!(std::abs(extreme) >= s.min_saturation_level)) continue;
      std::size_t run_start = 0;
      int run = 0;
      for (std::size_t i = 0; i <= m; ++i) {
        const bool at = i < m && std::abs(raw[i][c] - extreme) <= s.saturation_tolerance * std::abs(extreme);
        if (at) {
          if (run == 0) run_start = i;
          ++run;
        } else {
          if (run >= s.saturation_run)
            for (std::size_t j = run_start; j < i; ++j) out.saturated[j] = 1;
          run = 0;
        }
      }
    }
  }
  report.saturated = static_cast<std::size_t>(std::count(out.saturated.begin(), out.saturated.end(), 1));

  if (m >= 2) {
    std::vector<double> dt(m - 1);
    for (std::size_t i = 1; i < m; ++i) {
      dt[i - 1] = out.t_s[i] - out.t_s[i - 1];
      if (dt[i - 1] > s.max_gap_s) ++report.gaps;
      report.max_gap_s = std::max(report.max_gap_s, dt[i - 1]);
    }
    std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
    const double med = dt[dt.size() / 2];
    report.median_rate_hz = med > 0.0 ? 1.0 / med : 0.0;
  }
  return out;
}

/// A uniformly sampled series: sample i is at origin + t0_s + i * dt_s.
struct UniformSeries {
  gnss::GpsTime origin{};
  double t0_s = 0.0;
  double dt_s = 0.01;
  std::vector<Eigen::Vector3d> value;
  std::vector<std::uint8_t> valid;      ///< 0 inside a gap (value meaningless there)
  std::vector<std::uint8_t> saturated;  ///< 1 if a clipped raw sample contributed
  std::size_t size() const noexcept { return value.size(); }
  double t_s(std::size_t i) const noexcept { return t0_s + static_cast<double>(i) * dt_s; }
  double rate_hz() const noexcept { return 1.0 / dt_s; }
};

/// Resamples `in` onto a uniform grid of `rate_hz` from `t0_s` to `t1_s` (seconds since
/// `in.origin`; defaults: the series' own span). See the file comment for the method.
inline UniformSeries resample_uniform(const CleanSeries& in, double rate_hz, double max_gap_s,
                                      double t0_s = NAN, double t1_s = NAN) {
  UniformSeries out;
  out.origin = in.origin;
  out.dt_s = 1.0 / rate_hz;
  const std::size_t m = in.size();
  if (m == 0) return out;
  if (!std::isfinite(t0_s)) t0_s = in.t_s.front();
  if (!std::isfinite(t1_s)) t1_s = in.t_s.back();
  out.t0_s = t0_s;
  if (t1_s < t0_s) return out;
  const std::size_t n = static_cast<std::size_t>(std::floor((t1_s - t0_s) / out.dt_s + 1e-9)) + 1;
  out.value.assign(n, Eigen::Vector3d::Zero());
  out.valid.assign(n, 0);
  out.saturated.assign(n, 0);
  const double half = 0.5 * out.dt_s;
  std::size_t j = 0;  // first raw sample with t >= cell start
  for (std::size_t i = 0; i < n; ++i) {
    const double tc = out.t_s(i);
    while (j < m && in.t_s[j] < tc - half) ++j;
    std::size_t k = j;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int cnt = 0;
    bool sat = false;
    while (k < m && in.t_s[k] < tc + half) {
      sum += in.value[k];
      sat = sat || in.saturated[k];
      ++cnt;
      ++k;
    }
    if (cnt > 0) {
      // Box mean; a cell whose raw samples straddle a gap is still a measurement (its samples exist).
      out.value[i] = sum / cnt;
      out.valid[i] = 1;
      out.saturated[i] = sat;
      continue;
    }
    // No raw sample in the cell: interpolate between the neighbours j-1 (before) and j (after).
    if (j == 0 || j >= m) continue;
    const double ta = in.t_s[j - 1], tb = in.t_s[j];
    if (tb - ta > max_gap_s) continue;
    const double w = (tc - ta) / (tb - ta);
    out.value[i] = (1.0 - w) * in.value[j - 1] + w * in.value[j];
    out.valid[i] = 1;
    out.saturated[i] = in.saturated[j - 1] || in.saturated[j];
  }
  return out;
}

}  // namespace canyon::pdr
