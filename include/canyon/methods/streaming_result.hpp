// SPDX-License-Identifier: MIT
#pragma once
/// \file streaming_result.hpp
/// What methods::run_streaming (streaming.hpp) returns, in a header of its own: code that only
/// passes the result on (the tool, the compiled pipeline's callers) does not need the smoothers.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <string>
#include <limits>
#include <vector>

#include <canyon/methods/epoch_solution.hpp>
#include <canyon/smoothers/smoother_update_stats.hpp>

namespace canyon::methods {

struct StreamingResult {
  std::vector<EpochSolution> filtered;  ///< each epoch's solution right after its update
  MethodResult smoothed;                ///< the track after the last update (fixed-lag: as each epoch left the window)
  std::vector<double> update_us;        ///< wall time of each smoother update, µs
  double batch_max_difference_m = std::numeric_limits<double>::quiet_NaN();  ///< with check_batch
  std::size_t batch_iterations = 0;
  double batch_cost = std::numeric_limits<double>::quiet_NaN();     ///< final cost of the batch solve
  double smoother_cost = std::numeric_limits<double>::quiet_NaN();  ///< cost of the smoothed track
  /// Largest position change when batch LM starts from the smoothed track (0: it is a minimum).
  double polish_max_move_m = std::numeric_limits<double>::quiet_NaN();
  SmootherUpdateStats totals;  ///< summed over all updates
  int finish_rounds = 0;       ///< relinearisation rounds of the final finish()
};

/// Median, 95th percentile and maximum of a list of times: "median=… p95=… max=…".
inline std::string update_time_summary(std::vector<double> us) {
  if (us.empty()) return "median=- p95=- max=-";
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[std::min(us.size() - 1, static_cast<std::size_t>(p * (us.size() - 1) + 0.5))]; };
  char buf[128];
  std::snprintf(buf, sizeof buf, "median=%.1f p95=%.1f max=%.1f", q(0.5), q(0.95), us.back());
  return buf;
}

}  // namespace canyon::methods
