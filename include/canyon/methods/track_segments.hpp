// SPDX-License-Identifier: MIT
#pragma once
/// \file track_segments.hpp
/// Which rows of a method's track a track file carries (has_track_position), and where a track is
/// cut into continuous segments: where a row has no position and where consecutive epochs are more
/// than `max_gap_s` apart (default 3 × the median epoch interval), so that a viewer does not draw a
/// straight line across an outage (KML and GPX, methods/track_map_formats.hpp).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <canyon/methods/epoch_solution.hpp>

namespace canyon::methods {

/// True when the row has a position a track file can carry.
inline bool has_track_position(const EpochSolution& s) {
  return s.status != SolutionStatus::NoSolution && s.position_ecef_m.allFinite();
}

/// Median of the positive intervals between consecutive rows (s); NaN with fewer than two rows.
inline double median_epoch_interval_s(const std::vector<EpochSolution>& sol) {
  std::vector<double> dt;
  dt.reserve(sol.size());
  for (std::size_t k = 1; k < sol.size(); ++k)
    if (const double d = sol[k].time - sol[k - 1].time; d > 0.0) dt.push_back(d);
  if (dt.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

/// Rows [begin, end) of a track, every one with a position (has_track_position), no two
/// consecutive ones more than the gap threshold apart.
struct TrackSegment {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

/// The continuous segments of `sol` (file comment). `max_gap_s` NaN: 3 × median_epoch_interval_s
/// (no time cut when that is NaN too); a row more than max_gap_s after the previous row starts a
/// new segment, as does the first positioned row after rows without a position.
inline std::vector<TrackSegment> track_segments(const std::vector<EpochSolution>& sol,
                                                double max_gap_s = std::numeric_limits<double>::quiet_NaN()) {
  if (std::isnan(max_gap_s)) max_gap_s = 3.0 * median_epoch_interval_s(sol);
  std::vector<TrackSegment> out;
  bool open = false;
  for (std::size_t k = 0; k < sol.size(); ++k) {
    if (!has_track_position(sol[k])) {
      open = false;
      continue;
    }
    if (open && sol[k].time - sol[k - 1].time > max_gap_s) open = false;  // NaN threshold: never
    if (!open) out.push_back({k, k});
    out.back().end = k + 1;
    open = true;
  }
  return out;
}

}  // namespace canyon::methods
