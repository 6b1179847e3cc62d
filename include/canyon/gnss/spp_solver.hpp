// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_solver.hpp
/// The SPP solver: `solve_spp_epoch(...)` / `solve_spp(...)`: Gauss-Newton weighted least squares on
/// ECEF position and one receiver clock per constellation present, chi-square global test with
/// iterative exclusion of the largest normalised residual (RAIM-like fault detection and exclusion),
/// then velocity and clock drift from range rates by weighted least squares, DOPs, per-satellite
/// residuals (gnss/detail/spp_wls.hpp). `solve_spp` returns exactly one result per input epoch, with a
/// status. `solve_prepared_epoch` solves measurements prepared elsewhere (io/smartloc.hpp).

#include <array>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/detail/spp_wls.hpp>
#include <canyon/gnss/dual_frequency_ionosphere.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/spp_measurements.hpp>
#include <canyon/gnss/spp_result.hpp>
#include <canyon/gnss/spp_settings.hpp>
#include <canyon/gnss/statistics.hpp>

namespace canyon::gnss {

inline void solve_prepared_epoch(SppEpochResult& r, const SppSettings& s, const Eigen::Vector3d& initial_ecef_m,
                                 const std::array<double, kNumSystems>* initial_clock_m = nullptr);

/// SPP of one epoch. `initial_ecef_m` (may be the Earth's centre) starts the iteration; if it
/// does not converge from there, the iteration is restarted from the Earth's centre.
/// `initial_clock_m` (optional) starts the clocks. `iono` (optional) gives the satellites'
/// dual-frequency delays (used with IonosphereModel::DualFrequency). `r.measurements` keeps its
/// capacity across calls.
inline void solve_spp_epoch(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                            const SppSettings& s, const Eigen::Vector3d& initial_ecef_m, SppEpochResult& r,
                            const std::array<double, kNumSystems>* initial_clock_m = nullptr,
                            const DualFrequencyIonosphere* iono = nullptr) {
  std::vector<PreparedMeasurement> meas = std::move(r.measurements);
  r = SppEpochResult{};
  r.epoch_index = epoch;
  r.time = log.epochs[epoch].time;
  const PrepareCounts pc = select_signals(log, epoch, eph, s, meas);
  if (iono)
    for (PreparedMeasurement& m : meas)
      if (const IonosphereEstimate* est = iono->find(epoch, m.sat)) {
        m.dual_frequency_iono_l1_m = est->l1_delay_m;
        m.dual_frequency_iono_sigma_m = est->sigma_m;
      }
  r.measurements = std::move(meas);
  r.num_implausible = pc.implausible;
  auto& M = r.measurements;
  if (pc.selected > 0 && pc.no_ephemeris + pc.no_frequency == pc.selected) {
    r.status = SppStatus::NoEphemeris;
    update_corrections(M, r.time, initial_ecef_m, s);
    return;
  }
  solve_prepared_epoch(r, s, initial_ecef_m, initial_clock_m);
}

/// The solving part of solve_spp_epoch for measurements already selected into `r.measurements`
/// (with satellite states; corrections and masks are recomputed at every iterate) and `r.time` set:
/// for sources that deliver prepared measurements instead of an ObservationLog (io/smartloc.hpp).
inline void solve_prepared_epoch(SppEpochResult& r, const SppSettings& s, const Eigen::Vector3d& initial_ecef_m,
                                 const std::array<double, kNumSystems>* initial_clock_m) {
  auto& M = r.measurements;
  detail::PositionState st;
  detail::WlsOutcome out = detail::WlsOutcome::TooFew;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool from_centre = attempt == 1 || initial_ecef_m.squaredNorm() < 1e12;
    if (attempt == 1 && initial_ecef_m.squaredNorm() < 1e12) break;  // already tried the centre
    st = detail::PositionState{};
    st.p = from_centre ? Eigen::Vector3d::Zero() : initial_ecef_m;
    st.clock_m.fill(0.0);
    if (initial_clock_m && !from_centre)
      for (int k = 0; k < kNumSystems; ++k)
        st.clock_m[k] = std::isfinite((*initial_clock_m)[k]) ? (*initial_clock_m)[k] : 0.0;
    for (auto& m : M)
      if (m.reject == MeasurementReject::Outlier) m.reject = MeasurementReject::None;
    int exclusions = 0;
    for (;;) {
      out = detail::solve_position(M, r.time, s, st);
      if (out != detail::WlsOutcome::Converged) break;
      const int worst = detail::residuals_and_worst(M, st, s);
      const int dof = st.used - st.unknowns;
      r.chi2 = st.chi2;
      r.chi2_threshold = dof > 0 ? chi2_quantile(dof, s.chi2_false_alarm) : SppEpochResult::kNaN;
      if (dof < s.min_redundancy) {
        out = detail::WlsOutcome::TooFew;
        break;
      }
      if (dof == 0) {
        r.status = SppStatus::NoRedundancy;
        break;
      }
      if (!s.reject_outliers || st.chi2 <= r.chi2_threshold) {
        r.status = SppStatus::Ok;
        break;
      }
      // With one redundant measurement every normalised residual has the same magnitude: a fault
      // can be detected but not identified, so exclusion needs dof >= 2.
      if (exclusions >= s.max_exclusions || worst < 0 || dof < 2) {
        r.status = SppStatus::OutlierRejectionFailed;
        break;
      }
      M[static_cast<std::size_t>(worst)].reject = MeasurementReject::Outlier;
      ++exclusions;
    }
    if (out == detail::WlsOutcome::Converged || out == detail::WlsOutcome::TooFew) break;
  }

  int usable = 0, rejected = 0;
  for (auto& m : M) {
    if (m.usable()) ++usable;
    if (m.reject == MeasurementReject::Outlier) ++rejected;
    if (out != detail::WlsOutcome::Converged) m.used = false;
  }
  r.num_usable = usable;
  r.num_rejected = rejected;
  r.num_used = st.used;
  r.num_unknowns = st.unknowns;
  r.iterations = st.iterations;
  if (out == detail::WlsOutcome::TooFew) {
    r.status = SppStatus::TooFewSatellites;
    return;
  }
  if (out == detail::WlsOutcome::Diverged) {
    r.status = SppStatus::Diverged;
    return;
  }
  r.dop = detail::dops(M, st, s);
  r.position_ecef_m = st.p;
  r.position_cov_m2 = st.cov.topLeftCorner<3, 3>();
  for (int k = 0; k < kNumSystems; ++k)
    if (st.column[detail::clock_slot(static_cast<System>(k), s)] >= 0)
      r.clock_bias_m[k] = st.clock_m[detail::clock_slot(static_cast<System>(k), s)];
  if ((r.status == SppStatus::Ok || r.status == SppStatus::NoRedundancy) && !(r.dop.gdop <= s.max_gdop))
    r.status = SppStatus::DopTooLarge;
  if (s.estimate_velocity) detail::solve_velocity(r, s);
}

/// SPP of every epoch of `log`: exactly one result per epoch, in order (epochs without a solution
/// carry their status). Each epoch starts from the previous epoch's position (settings.warm_start).
/// With IonosphereModel::DualFrequency the log is solved twice: first with Klobuchar, whose fixes
/// level the dual-frequency estimates (gnss/dual_frequency_ionosphere.hpp), then with them.
inline std::vector<SppEpochResult> solve_spp(const ObservationLog& log, const EphemerisStore& eph,
                                             const SppSettings& s = {}) {
  std::vector<SppEpochResult> out(log.size());
  std::optional<DualFrequencyIonosphere> iono;
  if (s.ionosphere == IonosphereModel::DualFrequency) {
    SppSettings klobuchar = s;
    klobuchar.ionosphere = IonosphereModel::Klobuchar;
    out = solve_spp(log, eph, klobuchar);
    iono = estimate_dual_frequency_ionosphere(log, eph, s, &out);
  }
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  std::array<double, kNumSystems> last_clock{};
  bool have_last = false;
  for (std::size_t i = 0; i < log.size(); ++i) {
    solve_spp_epoch(log, i, eph, s, s.warm_start && have_last ? last : Eigen::Vector3d::Zero(), out[i],
                    s.warm_start && have_last ? &last_clock : nullptr, iono ? &*iono : nullptr);
    if (out[i].has_position()) {
      last = out[i].position_ecef_m;
      last_clock = out[i].clock_bias_m;
      have_last = true;
    }
  }
  return out;
}

}  // namespace canyon::gnss
