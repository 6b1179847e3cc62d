// SPDX-License-Identifier: MIT
#pragma once
/// \file evaluation.hpp
/// Horizontal error against ground truth in local East-North-Up at the truth position, and the
/// statistics of the paper's Tables 2-5 (RMSE, MEAN, STD, MAX) with availability.
///
/// Suspect rows (SolutionStatus::Suspect, integrity.hpp): they are NOT available — availability
/// counts `ok` and `motion_only` rows only — and are counted apart (epochs_suspect). Their errors
/// ARE in RMSE/MEAN/STD/MAX, as every positioned row's is: calling a fix suspect must not make a
/// method's accuracy look better than the positions it wrote (the CSV and .pos still hold them).

#include <cmath>
#include <optional>
#include <vector>

#include "canyon/gnss/frames.hpp"
#include "canyon/io/truth.hpp"
#include "canyon/methods/epoch_solution.hpp"

namespace canyon::methods {

struct ErrorStats {
  double rmse_m = NAN, mean_m = NAN, std_m = NAN, max_m = NAN;
  double availability = NAN;  ///< epochs_available / epochs_with_truth
  int epochs_with_truth = 0;
  int epochs_solved = 0;     ///< epochs with truth and a position (any status but no_solution): the error statistics
  int epochs_available = 0;  ///< ... of them ok or motion_only
  int epochs_suspect = 0;    ///< ... of them suspect (not available)
};

/// Horizontal error per epoch (NaN where there is no solution or no truth).
inline std::vector<double> horizontal_errors(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                                             double max_truth_gap_s = 1.5) {
  std::vector<double> err(sol.size(), NAN);
  for (std::size_t i = 0; i < sol.size(); ++i) {
    const auto tp = truth.interpolate(sol[i].time, max_truth_gap_s);
    if (!tp || sol[i].status == SolutionStatus::NoSolution || !sol[i].position_ecef_m.allFinite()) continue;
    Eigen::Vector3d ref = tp->ecef_m;
    if (!ref.allFinite()) {  // truth without height: compare horizontally at the solution's height
      const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[i].position_ecef_m);
      ref = gnss::geodetic_to_ecef({tp->lat_deg * M_PI / 180.0, tp->lon_deg * M_PI / 180.0, g.height_m});
    }
    const Eigen::Vector3d enu = gnss::ecef_to_enu(sol[i].position_ecef_m, ref);
    err[i] = std::hypot(enu.x(), enu.y());
  }
  return err;
}

inline ErrorStats error_stats(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                              double max_truth_gap_s = 1.5) {
  ErrorStats s;
  const auto err = horizontal_errors(sol, truth, max_truth_gap_s);
  double sum = 0, sum2 = 0, mx = 0;
  for (std::size_t i = 0; i < sol.size(); ++i) {
    if (!truth.interpolate(sol[i].time, max_truth_gap_s)) continue;
    ++s.epochs_with_truth;
    if (!std::isfinite(err[i])) continue;
    ++s.epochs_solved;
    if (sol[i].status == SolutionStatus::Suspect) ++s.epochs_suspect;
    else ++s.epochs_available;
    sum += err[i];
    sum2 += err[i] * err[i];
    mx = std::max(mx, err[i]);
  }
  if (s.epochs_with_truth > 0) s.availability = static_cast<double>(s.epochs_available) / s.epochs_with_truth;
  if (s.epochs_solved > 0) {
    const double k = s.epochs_solved;
    s.mean_m = sum / k;
    s.rmse_m = std::sqrt(sum2 / k);
    s.std_m = std::sqrt(std::max(0.0, sum2 / k - s.mean_m * s.mean_m));
    s.max_m = mx;
  }
  return s;
}

}  // namespace canyon::methods
