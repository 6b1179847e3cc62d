// SPDX-License-Identifier: MIT
#pragma once
/// \file evaluation.hpp
/// Error against ground truth in local East-North-Up at the truth position, the statistics of the
/// paper's Tables 2-5 (RMSE, MEAN, STD, MAX) with availability, the percentiles of the smartphone
/// decimetre challenge (P50, P95 and their mean, the GSDC score), the vertical error, and whether
/// the reported covariances describe the errors (consistency; methods/consistency.hpp).
///
/// Suspect rows (SolutionStatus::Suspect, integrity.hpp): they are NOT available — availability
/// counts `ok` and `motion_only` rows only — and are counted apart (epochs_suspect). Their errors
/// ARE in every error statistic, as every positioned row's is: calling a fix suspect must not make a
/// method's accuracy look better than the positions it wrote (the CSV and .pos still hold them).

#include <canyon/gnss/frames.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/consistency.hpp>
#include <canyon/methods/epoch_solution.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace canyon::methods {

struct ErrorStats {
  double rmse_m = NAN, mean_m = NAN, std_m = NAN, max_m = NAN;  ///< of the horizontal error
  double p50_m = NAN, p95_m = NAN;  ///< horizontal error percentiles (linear between order statistics)
  double gsdc_score_m = NAN;        ///< (p50_m + p95_m) / 2, the smartphone decimetre challenge's score
  /// Vertical error U (position minus truth, up positive) over the epochs whose truth has a height:
  /// √(ΣU²/n), ΣU/n (the height bias) and max |U|; NaN where no truth point has a height.
  double rmse_up_m = NAN, mean_up_m = NAN, max_up_m = NAN;
  Consistency consistency;  ///< the covariances against the errors (consistency.hpp)
  double availability = NAN;  ///< epochs_available / epochs_with_truth
  int epochs_with_truth = 0;
  int epochs_solved = 0;     ///< epochs with truth and a position (any status but no_solution): the error statistics
  int epochs_available = 0;  ///< ... of them ok or motion_only
  int epochs_suspect = 0;    ///< ... of them suspect (not available)
  int epochs_with_up = 0;    ///< ... of them with a vertical error (truth with a height)
};

/// The "RMSE improvement over FGO" of the paper's tables: 100 (reference − rmse) / reference, %;
/// NaN where the reference is not a positive finite RMSE.
inline double rmse_improvement_pct(double reference_rmse_m, double rmse_m) {
  if (!(reference_rmse_m > 0.0) || !std::isfinite(reference_rmse_m)) return NAN;
  return 100.0 * (reference_rmse_m - rmse_m) / reference_rmse_m;
}

/// Truth is interpolated (io::TruthTrack::interpolate) between two points at most this far apart (s);
/// an epoch with no truth within reach has no error.
inline constexpr double kMaxTruthGap_s = 1.5;

/// Error (E, N, U) of `position_ecef_m` from the truth point in the local East-North-Up frame at the
/// truth position (gnss::ecef_to_enu): position minus truth. A truth point without height (NaN
/// `ecef_m`) is placed at the position's own ellipsoidal height and U is NaN. All NaN if either
/// position is not finite.
inline Eigen::Vector3d enu_error_m(const Eigen::Vector3d& position_ecef_m, const io::TruthPoint& truth) {
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(NAN);
  if (!position_ecef_m.allFinite()) return none;
  Eigen::Vector3d ref = truth.ecef_m;
  const bool has_height = ref.allFinite();
  if (!has_height) {
    if (!std::isfinite(truth.lat_deg) || !std::isfinite(truth.lon_deg)) return none;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(position_ecef_m);
    ref = gnss::geodetic_to_ecef({truth.lat_deg * gnss::kPi / 180.0, truth.lon_deg * gnss::kPi / 180.0, g.height_m});
  }
  Eigen::Vector3d enu = gnss::ecef_to_enu(position_ecef_m, ref);
  if (!has_height) enu.z() = NAN;
  return enu;
}

/// Horizontal distance (m) of `position_ecef_m` from the truth point: e = hypot(E, N) of
/// enu_error_m. NaN if either position is not finite.
inline double horizontal_error_m(const Eigen::Vector3d& position_ecef_m, const io::TruthPoint& truth) {
  const Eigen::Vector3d enu = enu_error_m(position_ecef_m, truth);
  return std::hypot(enu.x(), enu.y());
}

/// ENU error per epoch (all NaN where there is no solution or no truth; U NaN where the truth has
/// no height).
inline std::vector<Eigen::Vector3d> enu_errors(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                                               double max_truth_gap_s = kMaxTruthGap_s) {
  std::vector<Eigen::Vector3d> err(sol.size(), Eigen::Vector3d::Constant(NAN));
  for (std::size_t i = 0; i < sol.size(); ++i) {
    if (sol[i].status == SolutionStatus::NoSolution) continue;
    if (const auto tp = truth.interpolate(sol[i].time, max_truth_gap_s)) err[i] = enu_error_m(sol[i].position_ecef_m, *tp);
  }
  return err;
}

/// Horizontal error per epoch (NaN where there is no solution or no truth).
inline std::vector<double> horizontal_errors(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                                             double max_truth_gap_s = kMaxTruthGap_s) {
  const std::vector<Eigen::Vector3d> enu = enu_errors(sol, truth, max_truth_gap_s);
  std::vector<double> err(enu.size());
  for (std::size_t i = 0; i < enu.size(); ++i) err[i] = std::hypot(enu[i].x(), enu[i].y());
  return err;
}

/// The `p`-quantile (0 ≤ p ≤ 1) of `v` with linear interpolation between order statistics (position
/// p·(n − 1) in the sorted values, numpy's default); NaN for an empty `v`. Sorts `v`.
inline double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double x = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(x));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

namespace detail {

/// RMSE, MEAN, STD, MAX and P50/P95 of the horizontal errors `h` (all finite) into `s`.
inline void horizontal_stats(std::vector<double>& h, ErrorStats& s) {
  if (h.empty()) return;
  double sum = 0, sum2 = 0;
  for (double e : h) sum += e, sum2 += e * e;
  const double k = static_cast<double>(h.size());
  s.mean_m = sum / k;
  s.rmse_m = std::sqrt(sum2 / k);
  s.std_m = std::sqrt(std::max(0.0, sum2 / k - s.mean_m * s.mean_m));
  s.max_m = *std::max_element(h.begin(), h.end());
  s.p50_m = percentile(h, 0.50);
  s.p95_m = percentile(h, 0.95);
  s.gsdc_score_m = 0.5 * (s.p50_m + s.p95_m);
}

/// RMSE, mean and max |U| of the vertical errors `up` (all finite) into `s`.
inline void vertical_stats(const std::vector<double>& up, ErrorStats& s) {
  s.epochs_with_up = static_cast<int>(up.size());
  if (up.empty()) return;
  double sum = 0, sum2 = 0, mx = 0;
  for (double u : up) sum += u, sum2 += u * u, mx = std::max(mx, std::fabs(u));
  const double k = static_cast<double>(up.size());
  s.mean_up_m = sum / k;
  s.rmse_up_m = std::sqrt(sum2 / k);
  s.max_up_m = mx;
}

}  // namespace detail

/// The error statistics of a track against truth (ErrorStats): over the epochs with truth and a
/// position (epochs_solved), whatever their status.
inline ErrorStats error_stats(const std::vector<EpochSolution>& sol, const io::TruthTrack& truth,
                              double max_truth_gap_s = kMaxTruthGap_s) {
  ErrorStats s;
  const std::vector<Eigen::Vector3d> err = enu_errors(sol, truth, max_truth_gap_s);
  std::vector<double> h, up;
  ConsistencyCounter cc;
  for (std::size_t i = 0; i < sol.size(); ++i) {
    if (!truth.interpolate(sol[i].time, max_truth_gap_s)) continue;
    ++s.epochs_with_truth;
    const double e_h = std::hypot(err[i].x(), err[i].y());
    if (!std::isfinite(e_h)) continue;
    ++s.epochs_solved;
    if (sol[i].status == SolutionStatus::Suspect) ++s.epochs_suspect;
    else ++s.epochs_available;
    h.push_back(e_h);
    if (std::isfinite(err[i].z())) up.push_back(err[i].z());
    cc.add(err[i], sol[i].covariance_enu_m2, sol[i].sigma_h_m);
  }
  if (s.epochs_with_truth > 0) s.availability = static_cast<double>(s.epochs_available) / s.epochs_with_truth;
  detail::horizontal_stats(h, s);
  detail::vertical_stats(up, s);
  s.consistency = cc.result();
  return s;
}

}  // namespace canyon::methods
