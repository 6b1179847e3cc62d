// SPDX-License-Identifier: MIT
#pragma once
/// \file ekf_pdr.hpp
/// EKF-PDR, the paper's filtering baseline (§IV.B (2): "GNSS pseudorange/Doppler/PDR-based extended
/// Kalman filter"): an extended Kalman filter on the FGO methods' state (eq. (2)), predicted by the PDR
/// displacement (eq. (11)) and updated by the pseudoranges (eq. (3)) and range rates (eq. (6)) of
/// each epoch, with the measurement models of gnss_models.hpp (the factor graphs' models).
///
/// The filter itself (state, prediction, update, the checks): methods/detail/ekf_filter.hpp.
///
/// Initialisation and resets: at the first epoch whose SPP passed its checks (SppStatus::Ok): p and the
/// clock drift (and v when SPP has a velocity) from SPP with broad priors (kInit*Sigma), then the
/// epoch's update, so the covariance is the filter's own (with the gate on, the initial update uses
/// only the measurements SPP's fault exclusion kept: the wide initial S would let outliers through).
/// Epochs before: NoSolution. Non-finite or absurd state or covariance (off the Earth's surface,
/// > 150 m/s, position σ > 10 km, > 1 km from an SPP fix that passed its checks): reset from
/// that epoch's SPP fix with a detail note; without one the filter waits (NoSolution) for the next.
/// With the gate on, kMaxGatedOutEpochs epochs in a row with most pseudoranges gated also reset (lock-out).
/// A common jump of a constellation's pseudorange innovations (receiver clock reset) re-seeds that clock;
/// an epoch marked in MethodInput::clock_reset (HardwareClockDiscontinuityCount change, RINEX flag 1)
/// re-seeds every clock whatever the size of the jump.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/detail/ekf_filter.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/util/error.hpp>

namespace canyon::methods {

namespace detail {

inline std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

/// Appends `what` to a "; "-separated detail note.
inline void append_note(std::string& note, const std::string& what) { note += (note.empty() ? "" : "; ") + what; }

/// The filter and its counters over one run of run_ekf_pdr.
struct EkfRun {
  EkfRun(const MethodInput& in, const MethodConfig& c, EkfDiagnostics* d)
      : input(in), config(c), diag(d), gate(c.ekf_innovation_gate_sigma) {
    scratch.reserve(64);
  }
  const MethodInput& input;
  const MethodConfig& config;
  EkfDiagnostics* diag;
  double gate;  ///< MethodConfig::ekf_innovation_gate_sigma
  Filter f;
  std::vector<double> scratch;
  int n_ok = 0, n_motion = 0, n_none = 0, resets = 0, gated_pr = 0, gated_rr = 0, jumps = 0;
  int gated_out_epochs = 0;  ///< epochs in a row with most pseudoranges gated
};

/// One epoch of the run: what happened to the filter, for its row.
struct EkfEpoch {
  std::size_t k;
  const gnss::SppEpochResult& ep;
  double steering_m;  ///< MethodInput::clock_steering_m at epoch k
  std::string note;
  UpdateCounts u;
  bool spp_taken = false;  ///< the SPP fix itself, not the filter's update, is the solution
};

inline bool checked_fix(const gnss::SppEpochResult& ep) { return ep.passed_checks() && ep.position_ecef_m.allFinite(); }

/// (Re)initialises from the epoch's checked SPP fix, then updates with its measurements (after a
/// divergence, or with the gate on, only those SPP's fault exclusion kept). If even that update is
/// absurd, the SPP fix itself is taken (clocks from SPP). `why` null: the first start.
inline void ekf_start_from_spp(EkfRun& r, EkfEpoch& e, const char* why) {
  initialise(r.f, e.ep, e.steering_m);
  e.u = update(r.f, e.ep, r.config, r.gate > 0.0 || why != nullptr, r.scratch, r.diag);
  if (why) {
    ++r.resets;
    e.note = std::string("reset from SPP: ") + why;
  }
  if (absurd(r.f, e.ep)) {
    initialise(r.f, e.ep, e.steering_m);
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (std::isfinite(e.ep.clock_bias_m[static_cast<std::size_t>(s)]))
        seed_clock(r.f, s, e.ep.clock_bias_m[static_cast<std::size_t>(s)]);
    e.u = UpdateCounts{};
    e.spp_taken = true;
    append_note(e.note, "measurements inconsistent with the SPP fix: SPP fix taken");
  }
}

/// An epoch while the filter is not running: start it from a checked SPP fix, else the row has no
/// solution (returns false).
inline bool ekf_try_start(EkfRun& r, EkfEpoch& e, EpochSolution& sol) {
  if (checked_fix(e.ep)) {
    ekf_start_from_spp(r, e, r.resets > 0 || r.n_ok + r.n_motion > 0 ? "filter had diverged" : nullptr);
    return true;
  }
  sol.status = SolutionStatus::NoSolution;
  sol.detail = r.n_ok + r.n_motion == 0 ? std::string("EKF not initialised: no checked SPP fix yet (SPP: ") +
                                              gnss::to_string(e.ep.status) + ")"
                                        : std::string("EKF diverged: waiting for a checked SPP fix (SPP: ") +
                                              gnss::to_string(e.ep.status) + ")";
  ++r.n_none;
  return false;
}

/// Time update to the epoch (PDR displacement or constant velocity, the receiver's clock steering,
/// a clock restart), then its measurement update, or a reset when the prediction is absurd, or
/// after kMaxGatedOutEpochs locked-out epochs.
inline void ekf_predict_and_update(EkfRun& r, EkfEpoch& e) {
  double dt = e.ep.time - r.f.time;
  if (!std::isfinite(dt) || dt < 0.0) {
    e.note = "time went backwards: no prediction";
    dt = 0.0;
  }
  const bool gap = dt > r.config.max_gap_s;
  const PdrDisplacement* pdr = nullptr;
  if (r.input.has_imu() && r.input.pdr[e.k].valid && r.input.pdr[e.k].delta_ecef_m.allFinite()) pdr = &r.input.pdr[e.k];
  predict(r.f, dt, pdr, r.config, gap, e.steering_m - r.f.clock_steering_m);
  r.f.time = e.ep.time;
  r.f.clock_steering_m = e.steering_m;
  if (gap) e.note = format(pdr ? "gap of %.0f s bridged by PDR" : "gap of %.0f s: covariance inflated", dt);
  if (r.input.clock_reset_at(e.k)) {  // the update re-seeds every clock from its median residual
    for (auto& a : r.f.active) a = false;
    append_note(e.note, "receiver clock restart: clocks re-seeded");
  }
  if (const char* why = absurd(r.f, e.ep)) {
    if (checked_fix(e.ep)) ekf_start_from_spp(r, e, why);
    else r.f.initialised = false;
    return;
  }
  e.u = update(r.f, e.ep, r.config, false, r.scratch, r.diag);
  const bool locked_out = r.gate > 0.0 && e.u.pseudoranges >= 4 && 2 * e.u.pseudoranges_accepted < e.u.pseudoranges;
  r.gated_out_epochs = locked_out ? r.gated_out_epochs + 1 : 0;
  if (r.gated_out_epochs >= kMaxGatedOutEpochs && checked_fix(e.ep)) {
    ekf_start_from_spp(r, e, "the gate rejected most pseudoranges for 5 epochs");
    r.gated_out_epochs = 0;
  }
}

/// After the update: an absurd state is reset from a checked fix (unless this epoch already was),
/// else the filter stops until the next one.
inline void ekf_check_state(EkfRun& r, EkfEpoch& e) {
  if (!r.f.initialised || e.spp_taken) return;
  if (const char* why = absurd(r.f, e.ep)) {
    if (checked_fix(e.ep) && e.note.rfind("reset", 0) != 0) ekf_start_from_spp(r, e, why);
    else r.f.initialised = false;
  }
}

/// The epoch's row from the filter: position, velocity, horizontal σ, status and what was gated;
/// its residuals into `res`, its clocks into the diagnostics.
inline void ekf_write_solution(EkfRun& r, EkfEpoch& e, EpochSolution& sol, Residuals& res) {
  const UpdateCounts& u = e.u;
  r.gated_pr += u.pseudoranges - u.pseudoranges_accepted;
  r.gated_rr += u.rates - u.rates_accepted;
  r.jumps += u.clock_jumps;
  if (u.clock_jumps > 0) append_note(e.note, "receiver clock jump: clock re-seeded");
  residuals(r.f, e.ep, r.config, res);

  sol.position_ecef_m = r.f.x.segment<3>(kPos);
  sol.velocity_ecef_mps = r.f.x.segment<3>(kVel);
  sol.set_position_covariance_ecef(r.f.P.block<3, 3>(kPos, kPos));
  sol.num_sats = e.spp_taken ? e.ep.num_used : u.pseudoranges_accepted;
  if (e.spp_taken) {
    sol.status = SolutionStatus::Ok;
    ++r.n_ok;
  } else if (u.pseudoranges_accepted + u.rates_accepted > 0) {
    sol.status = SolutionStatus::Ok;
    ++r.n_ok;
    if (u.pseudoranges_accepted < u.pseudoranges || u.rates_accepted < u.rates)
      append_note(e.note, format("gated %.0f of %.0f measurements",
                                 u.pseudoranges + u.rates - u.pseudoranges_accepted - u.rates_accepted,
                                 u.pseudoranges + u.rates));
  } else {
    sol.status = SolutionStatus::MotionOnly;
    ++r.n_motion;
    append_note(e.note, u.pseudoranges + u.rates > 0 ? format("all %.0f GNSS measurements gated out", u.pseudoranges + u.rates)
                                                     : std::string("no usable GNSS measurement: prediction only"));
  }
  sol.detail = std::move(e.note);
  if (r.diag) {
    for (int s = 0; s < gnss::kNumSystems; ++s)
      r.diag->clock_bias_m[e.k][static_cast<std::size_t>(s)] =
          r.f.active[static_cast<std::size_t>(s)] ? r.f.x(kClk + s) : std::numeric_limits<double>::quiet_NaN();
    r.diag->clock_drift_mps[e.k] = r.f.x(kDrift);
  }
}

/// The run's one-line summary (MethodResult::summary).
inline std::string ekf_summary(const EkfRun& r, std::size_t n) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "EKF-PDR: %zu epochs (ok %d, motion-only %d, no solution %d); resets %d; gated %d pseudoranges, %d "
                "range rates (gate %.1f sigma); clock jumps %d",
                n, r.n_ok, r.n_motion, r.n_none, r.resets, r.gated_pr, r.gated_rr, r.gate, r.jumps);
  return buf;
}

}  // namespace detail

/// Runs EKF-PDR over `input` (one EpochSolution per input epoch, same order). `diag` (optional)
/// receives the normalised innovations and the clock estimates. Throws canyon::Error when input.pdr is
/// neither empty nor one entry per epoch.
inline MethodResult run_ekf_pdr(const MethodInput& input, const MethodConfig& config, EkfDiagnostics* diag = nullptr) {
  using namespace detail;
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t n = input.epochs.size();
  if (input.has_imu() && input.pdr.size() != n)
    throw Error("canyon: EKF-PDR: MethodInput has " + std::to_string(input.pdr.size()) + " PDR displacements for " +
                std::to_string(n) + " epochs (need none or one per epoch)");
  require_geographic_pdr(Method::EKF_PDR, input, config);  // its PDR prediction takes the directions as geographic
  MethodResult result;
  result.solutions.resize(n);
  if (diag) {
    *diag = EkfDiagnostics{};
    diag->clock_bias_m.assign(n, {});
    diag->clock_drift_mps.assign(n, std::numeric_limits<double>::quiet_NaN());
  }
  std::size_t total_meas = 0;
  for (const auto& e : input.epochs) total_meas += e.measurements.size();
  result.residuals.pseudorange_m.reserve(total_meas);
  result.residuals.doppler_mps.reserve(total_meas);
  result.residuals.records.reserve(2 * total_meas);

  EkfRun r(input, config, diag);
  for (std::size_t k = 0; k < n; ++k) {
    EkfEpoch e{k, input.epochs[k], k < input.clock_steering_m.size() ? input.clock_steering_m[k] : 0.0, {}, {}, false};
    EpochSolution& sol = result.solutions[k];
    sol.time = e.ep.time;
    if (!r.f.initialised) {
      if (!ekf_try_start(r, e, sol)) continue;
    } else {
      ekf_predict_and_update(r, e);
    }
    ekf_check_state(r, e);
    if (!r.f.initialised) {
      sol.status = SolutionStatus::NoSolution;
      sol.detail = "EKF diverged and no checked SPP fix to reset from (SPP: " + std::string(gnss::to_string(e.ep.status)) + ")";
      ++r.n_none;
      continue;
    }
    ekf_write_solution(r, e, sol, result.residuals);
  }
  for (auto& s : result.solutions)
    if (s.status == SolutionStatus::NoSolution && s.detail.empty()) s.detail = "no solution";

  if (diag) {
    diag->resets = r.resets;
    diag->clock_jumps = r.jumps;
  }
  result.summary = ekf_summary(r, n);
  // the run's variance factor: the mean squared normalised pseudorange innovation
  if (r.f.pseudorange_nis_count > 0) result.variance_factor = r.f.pseudorange_nis_sum / r.f.pseudorange_nis_count;
  result.covariance_scale = config.covariance_scale(result.variance_factor);
  scale_position_covariances(result.solutions, result.covariance_scale);
  check_integrity(result, input, config, IntegrityMeasurements::Selected);
  result.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace canyon::methods
