// SPDX-License-Identifier: MIT
#pragma once
/// \file integrity.hpp
/// The integrity checks every method applies to its rows before it returns them: a row that has a
/// position (`ok` or `motion_only`) becomes `suspect` (SolutionStatus::Suspect, detail naming the
/// check) when
///  - its height above the ellipsoid is outside [integrity_min_height_m, integrity_max_height_m]
///    (defaults −500 … 9 000 m: a phone is on or near the ground, not 1 000 km up);
///  - its speed is above integrity_max_speed_mps (default 100 m/s, 360 km/h: above any pedestrian
///    and any road vehicle of the bundled drives, GSDC's Pixel 5 on a highway is at most ~35 m/s).
///    The speed is the row's velocity estimate; where the method has none, the displacement from
///    the latest earlier row that is not suspect and at least 1 s older (kSpeedBaseline_s; within
///    max_gap_s), over their time difference: at 5 Hz, single-point fixes tens of metres apart
///    (urban multipath) are not a speed, a kilometre in a second is;
///  - (rows with GNSS, `ok` only) its post-fit pseudorange residuals fail a chi-square test at
///    false-alarm probability integrity_chi2_alpha (default 1e-6, see method_config.hpp; 0 switches
///    the test off).
///
/// The residual test. At the row's position p, for each pseudorange the method uses (WLS: the
/// single-point solution's own set after its outlier exclusion; the other methods: the selection of
/// gnss_models.hpp, the σ of pseudorange_sigma_m), r_i = ρ_i − h_i(p); the receiver clock of each
/// constellation is re-estimated at p (iteratively re-weighted mean), e_i = (r_i − b_c)/σ_i, and
///     T = Σ w(e_i²) e_i²,  dof = n − 3 − (number of clocks)
/// with w the IRLS weight of the configured robust kernel (WLS: w = 1, no kernel). The row fails when
/// T > χ²_dof(1 − α) (gnss::chi2_quantile). Why this is fair:
///  - under the measurement model (Gaussian errors of the modelled σ) Σ e_i² at the epoch's own
///    least-squares solution is χ²(dof); w ≤ 1, so T ≤ Σ e_i² and on rows that fit the model the
///    false-alarm rate is about α or less — the weighted test flags no more than the plain one;
///  - the robust kernel bounds what one down-weighted outlier contributes (Cauchy: < k² each), so a
///    fix the robust estimator got right despite an NLOS measurement is not called suspect, while a
///    fix that no consistent majority of the measurements supports (every residual large) is, given
///    the redundancy: with Cauchy k = 2 a far-off residual adds < 4, so at α = 1e-3 it takes 5 of 8
///    satellites (dof 4), 10 of 20; at the default 1e-6, 12 of 12, 15 of 20 (8 satellites: never).
///    The default is therefore a test for gross inconsistency with the kernel; WLS (no kernel) and
///    kernel "none" get the full test;
///  - at a position held by motion factors (not the epoch's own optimum) T can only grow, which is
///    the point: such a row is tested against its own measurements.
/// The fractions of healthy rows called suspect on the bundled recordings are in docs/reliability.md
/// ("What is called `ok`"); tests/degenerate/degenerate_test.cpp asserts them.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

/// Which pseudoranges the residual test uses for a row.
enum class IntegrityMeasurements {
  SinglePoint,  ///< those the single-point solution used (WLS), plain σ, no kernel
  Selected,     ///< the method's selection (gnss_models.hpp), σ × scale, the configured kernel
};

namespace detail {

/// Chi-square statistic of one row's pseudoranges at `p` (see the file comment); dof ≤ 0: no test.
struct ResidualTest {
  double statistic = 0.0;
  int dof = 0;
};

inline ResidualTest residual_test(const gnss::SppEpochResult& ep, const Eigen::Vector3d& p, const MethodConfig& cfg,
                                  IntegrityMeasurements which, const RobustKernel& kernel) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto take = [&](const gnss::PreparedMeasurement& m, double& r, double& s) {
    if (which == IntegrityMeasurements::SinglePoint) {
      if (!m.used || !std::isfinite(m.corrected_pseudorange_m) || !(m.sigma_m > 0.0)) return false;
      s = m.sigma_m;
    } else {
      if (!pseudorange_selected(m, cfg, nan)) return false;
      s = pseudorange_sigma_m(m, cfg);
    }
    r = m.corrected_pseudorange_m - modelled_range_m(m, p);
    return std::isfinite(r) && s > 0.0 && std::isfinite(s);
  };
  std::array<double, gnss::kNumSystems> bias{};
  std::array<int, gnss::kNumSystems> count{};
  int n = 0;
  // clock per constellation: weighted mean, then re-weighted with the kernel (IRLS)
  for (int iter = 0; iter < 6; ++iter) {
    std::array<double, gnss::kNumSystems> sw{}, swr{};
    count.fill(0);
    n = 0;
    for (const auto& m : ep.measurements) {
      double r = 0, s = 0;
      if (!take(m, r, s)) continue;
      const int c = clock_index(m.sat.system);
      const double e = iter == 0 ? 0.0 : (r - bias[c]) / s;
      const double w = (which == IntegrityMeasurements::Selected ? kernel.weight(e * e) : 1.0) / (s * s);
      sw[c] += w;
      swr[c] += w * r;
      ++count[c];
      ++n;
    }
    for (int c = 0; c < gnss::kNumSystems; ++c)
      if (sw[c] > 0.0) bias[c] = swr[c] / sw[c];
    if (which == IntegrityMeasurements::SinglePoint) break;  // no kernel: the mean is the estimate
  }
  ResidualTest t;
  int clocks = 0;
  for (int c : count) clocks += c > 0;
  t.dof = n - 3 - clocks;
  for (const auto& m : ep.measurements) {
    double r = 0, s = 0;
    if (!take(m, r, s)) continue;
    const double e = (r - bias[clock_index(m.sat.system)]) / s;
    t.statistic += (which == IntegrityMeasurements::Selected ? kernel.weight(e * e) : 1.0) * e * e;
  }
  return t;
}

inline void mark_suspect(EpochSolution& s, const std::string& why) {
  if (s.status != SolutionStatus::Suspect) {
    s.detail = "suspect: " + why + (s.detail.empty() ? std::string() : " (" + s.detail + ")");
    s.status = SolutionStatus::Suspect;
  } else {
    s.detail.insert(std::string("suspect: ").size(), why + "; ");
  }
}

inline std::string format_number(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace detail

/// The checks of this file, one row at a time in time order (a filter's rows as they come out): the
/// speed fallback needs the previous positioned row that is not suspect. Allocates nothing per row
/// beyond the detail text of a suspect row.
class IntegrityChecker {
 public:
  /// Shortest time over which a speed is taken from two positions (see the file comment).
  static constexpr double kSpeedBaseline_s = 1.0;

  IntegrityChecker(const MethodConfig& cfg, IntegrityMeasurements which)
      : cfg_(cfg), which_(which), kernel_(cfg.robust_kernel()) {
    cfg.validate();
    counts_.min_height_m = cfg.integrity_min_height_m;
    counts_.max_height_m = cfg.integrity_max_height_m;
    counts_.max_speed_mps = cfg.integrity_max_speed_mps;
    counts_.chi2_alpha = cfg.integrity_chi2_alpha;
  }

  /// Checks row `s` of epoch `ep` (nullptr: no measurements to test); rows already `no_solution` or
  /// `suspect` are left as they are.
  void check(EpochSolution& s, const gnss::SppEpochResult* ep) {
    if (s.status == SolutionStatus::Suspect) ++counts_.suspect, ++counts_.checked;
    if (s.status != SolutionStatus::Ok && s.status != SolutionStatus::MotionOnly) return;
    if (!s.position_ecef_m.allFinite()) return;
    ++counts_.checked;
    const double h = gnss::ecef_to_geodetic(s.position_ecef_m).height_m;
    if (!(h >= cfg_.integrity_min_height_m && h <= cfg_.integrity_max_height_m)) {
      ++counts_.height;
      detail::mark_suspect(s, "height " + detail::format_number("%.0f", h) + " m outside [" +
                                  detail::format_number("%g", cfg_.integrity_min_height_m) + ", " +
                                  detail::format_number("%g", cfg_.integrity_max_height_m) + "] m");
    }
    double speed = std::numeric_limits<double>::quiet_NaN();
    if (s.velocity_ecef_mps.allFinite()) {
      speed = s.velocity_ecef_mps.norm();
    } else {
      for (std::size_t k = 0; k < std::min(past_count_, kPast); ++k) {  // newest first
        const Past& q = past_[(past_count_ - 1 - k) % kPast];
        const double dt = s.time - q.time;
        if (!(dt >= kSpeedBaseline_s)) continue;
        if (dt <= cfg_.max_gap_s) speed = (s.position_ecef_m - q.position_ecef_m).norm() / dt;
        break;
      }
    }
    if (std::isfinite(speed) && speed > cfg_.integrity_max_speed_mps) {
      ++counts_.speed;
      detail::mark_suspect(s, "speed " + detail::format_number("%.1f", speed) + " m/s above " +
                                  detail::format_number("%g", cfg_.integrity_max_speed_mps) + " m/s");
    }
    if (s.status == SolutionStatus::Ok && cfg_.integrity_chi2_alpha > 0.0 && ep) {
      const detail::ResidualTest rt = detail::residual_test(*ep, s.position_ecef_m, cfg_, which_, kernel_);
      if (rt.dof > 0) {
        const double limit = gnss::chi2_quantile(rt.dof, cfg_.integrity_chi2_alpha);
        if (rt.statistic > limit) {
          ++counts_.residuals;
          detail::mark_suspect(s, "pseudorange residuals fail the chi-square test (" +
                                      detail::format_number("%.1f", rt.statistic) + " > " +
                                      detail::format_number("%.1f", limit) + ", dof " + std::to_string(rt.dof) + ")");
        }
      }
    }
    if (s.status == SolutionStatus::Suspect) {
      ++counts_.suspect;
    } else {
      past_[past_count_ % kPast] = {s.time, s.position_ecef_m};
      ++past_count_;
    }
  }
  const IntegrityCounts& counts() const noexcept { return counts_; }

 private:
  const MethodConfig& cfg_;
  IntegrityMeasurements which_;
  RobustKernel kernel_;
  IntegrityCounts counts_;
  /// The recent rows that were not suspect (a ring), for the speed without a velocity estimate.
  struct Past {
    gnss::GpsTime time;
    Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  };
  static constexpr std::size_t kPast = 64;
  std::array<Past, kPast> past_{};
  std::size_t past_count_ = 0;  // rows pushed so far (the ring holds the last kPast)
};

/// Applies the checks of this file to `sol` (one row per epoch of `in`, as a method returns them)
/// and returns the counts.
inline IntegrityCounts check_integrity(std::vector<EpochSolution>& sol, const MethodInput& in, const MethodConfig& cfg,
                                       IntegrityMeasurements which) {
  IntegrityChecker checker(cfg, which);
  for (std::size_t t = 0; t < sol.size(); ++t) checker.check(sol[t], t < in.epochs.size() ? &in.epochs[t] : nullptr);
  return checker.counts();
}

/// check_integrity on a method's rows; the counts are kept in the result.
inline void check_integrity(MethodResult& r, const MethodInput& in, const MethodConfig& cfg, IntegrityMeasurements which) {
  r.integrity = check_integrity(r.solutions, in, cfg, which);
}

}  // namespace canyon::methods
