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

#include <canyon/gnss/frames.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/epoch_solution.hpp>

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <vector>

namespace canyon::methods {

struct ErrorStats {
  double rmse_m = NAN, mean_m = NAN, std_m = NAN, max_m = NAN;
  double availability = NAN;  ///< epochs_available / epochs_with_truth
  int epochs_with_truth = 0;
  int epochs_solved = 0;     ///< epochs with truth and a position (any status but no_solution): the error statistics
  int epochs_available = 0;  ///< ... of them ok or motion_only
  int epochs_suspect = 0;    ///< ... of them suspect (not available)
};

/// Truth is interpolated (io::TruthTrack::interpolate) between two points at most this far apart (s);
/// an epoch with no truth within reach has no error.
inline constexpr double kMaxTruthGap_s = 1.5;

/// Horizontal distance (m) of `position_ecef_m` from the truth point: the east and north components of
/// their difference in the local East-North-Up frame at the truth position (gnss::ecef_to_enu),
/// e = hypot(E, N). A truth point without height (NaN `ecef_m`) is placed at the position's own
/// ellipsoidal height. NaN if either position is not finite.
inline double horizontal_error_m(const Eigen::Vector3d& position_ecef_m, const io::TruthPoint& truth) {
  if (!position_ecef_m.allFinite()) return NAN;
  Eigen::Vector3d ref = truth.ecef_m;
  if (!ref.allFinite()) {
    if (!std::isfinite(truth.lat_deg) || !std::isfinite(truth.lon_deg)) return NAN;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(position_ecef_m);
    ref = gnss::geodetic_to_ecef({truth.lat_deg * gnss::kPi / 180.0, truth.lon_deg * gnss::kPi / 180.0, g.height_m});
  }
  const Eigen::Vector3d enu = gnss::ecef_to_enu(position_ecef_m, ref);
  return std::hypot(enu.x(), enu.y());
}

/// Horizontal error per epoch (NaN where there is no solution or no truth).
inline std::vector<double> horizontal_errors(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                                             double max_truth_gap_s = kMaxTruthGap_s) {
  std::vector<double> err(sol.size(), NAN);
  for (std::size_t i = 0; i < sol.size(); ++i) {
    if (sol[i].status == SolutionStatus::NoSolution) continue;
    if (const auto tp = truth.interpolate(sol[i].time, max_truth_gap_s)) err[i] = horizontal_error_m(sol[i].position_ecef_m, *tp);
  }
  return err;
}

inline ErrorStats error_stats(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                              double max_truth_gap_s = kMaxTruthGap_s) {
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
