// SPDX-License-Identifier: MIT
#pragma once
/// \file fgo.hpp
/// The paper's factor-graph methods (FGO, FGO-CV, FGO-CV-SMM, FGO-PDR, FGO-PDR-SMM, FGO-PDR-CV,
/// FGO-PDR-CV-SMM), solved in batch with Levenberg-Marquardt (eq. (19)) and a robust kernel (canyon's addition: eq. (19) has none).
///
/// Graph per epoch t: Position, Velocity, ClockDrift, one ClockBias per constellation seen;
/// pseudorange factors (eqs. (3)-(4)) and Doppler factors (eqs. (5)-(7)) from the prepared
/// measurements that pass the masks; between epochs the receiver clock model (clock_model = drift,
/// canyon's addition: bias integrates the drift, drift a random walk; none: eq. (19) exactly), and
/// per method the PDR (eq. (13); by default with the stride scale and heading offset estimated per
/// block of epochs, epoch_factors.hpp), CV (eq. (15)) and SMM (eq. (18)) factors (the factors themselves,
/// their σ and the measurement selection are those of epoch_factors.hpp, shared with the streaming
/// builder, streaming.hpp). Plain FGO is either tightly coupled like the others (fgo_doppler = tight:
/// its epochs are linked only through the clock model, so an epoch without enough satellites of its
/// own has no solution there) or the paper's ref. [16] (velocity_between_positions: no velocity or
/// drift variable; the Doppler velocity of each epoch ties it to the next, fgo_kernel on its
/// factors). The motion factors carry the track through outages (status motion_only). A variable the graph cannot determine is reported
/// (IndeterminateSystemError names it) and its epoch is dropped from the graph and reported as
/// no_solution, never silently lost.
///
/// Degenerate input (docs/reliability.md): no factor spans a time gap longer than max_gap_s (each
/// side is its own segment); the clock-bias and clock-drift factors are cut where the receiver
/// clock restarted (MethodInput::clock_reset), the motion factors are not; FGO-CV (without SMM)
/// has nothing but Doppler to fix its velocities, so where an epoch has fewer than 4 range rates
/// the velocities either side are tied by the SMM factor (eq. (18), σ = smm_sigma_mps2) — without
/// it an outage of two epochs or more is under-determined; a position or velocity that ends up in
/// no factor at all is dropped (its epoch reported), as an indeterminate one is.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>

namespace canyon::methods {

/// The calibration blocks' estimates (MethodResult::pdr_calibration) from `values`, with σ from
/// `marg` (nullptr: NaN); a quantity the mode holds fixed gets NaN σ.
inline std::vector<PdrCalibrationSample> pdr_calibration_samples(const MethodInput& in, double block_s,
                                                                 const PdrCalibrationMode& cal,
                                                                 const PdrCalibrationBlocks& blocks, const Values& values,
                                                                 const Marginals* marg) {
  std::vector<PdrCalibrationSample> out;
  if (in.epochs.empty()) return out;
  for (std::uint64_t i = 0; i < blocks.size(); ++i) {
    PdrCalibrationSample c;
    const double b0 = static_cast<double>(blocks.time_block[i]) * block_s;
    c.t_begin = in.epochs.front().time + b0;
    c.t_end = in.epochs.front().time + (b0 + block_s);
    c.epochs = blocks.epochs[i];
    if (values.exists(stride_scale_key(i))) {
      c.stride_scale = values.get(stride_scale_key(i))[0];
      c.heading_offset_rad = wrap_angle_rad(values.get(heading_offset_key(i))[0]);
      if (marg && cal.scale) c.stride_scale_sigma = std::sqrt(std::max(0.0, marg->covariance(stride_scale_key(i))(0, 0)));
      if (marg && cal.heading)
        c.heading_offset_sigma_rad = std::sqrt(std::max(0.0, marg->covariance(heading_offset_key(i))(0, 0)));
    }
    out.push_back(c);
  }
  return out;
}

inline MethodResult run_fgo(const MethodInput& in, Method method, const MethodConfig& config) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const MethodFactors mf = factors_of(method);
  // plain FGO may have its own kernel (fgo_kernel; the paper's FGO, ref. [16], uses Huber k = 1)
  const MethodConfig cfg = method == Method::FGO ? config.for_plain_fgo() : config;
  // plain FGO as ref. [16]: no velocity, the Doppler velocity between consecutive positions
  const bool doppler_between_positions = method == Method::FGO && cfg.fgo_doppler_between_positions();
  const bool clock_model = cfg.clock_model_drift();
  // a drift variable per epoch for the Doppler factors or the clock model ([16] alone has neither)
  const bool with_drift = !doppler_between_positions || clock_model;
  if (!mf.fgo) throw Error(std::string("canyon: ") + method_name(method) + " is not a factor-graph method");
  if (mf.pdr && !in.has_imu())
    throw Error(std::string("canyon: ") + method_name(method) + " needs IMU data (--imu or a log with accelerometer records)");
  const std::size_t n = in.epochs.size();
  MethodResult res;
  res.solutions.resize(n);
  for (std::size_t t = 0; t < n; ++t) res.solutions[t].time = in.epochs[t].time;
  if (n == 0) return res;
  const RobustKernel kernel = cfg.robust_kernel();
  const bool link_pos = mf.pdr || mf.cv || doppler_between_positions;
  // PDR calibration (epoch_factors.hpp): stride scale and heading offset per block of epochs.
  if (mf.pdr) require_geographic_pdr(method, in, cfg);
  const PdrCalibrationMode cal = mf.pdr ? pdr_calibration_mode(cfg) : PdrCalibrationMode{};
  const HeadingOffsetPrior heading_prior = cal.any() ? heading_offset_prior(in, cfg) : HeadingOffsetPrior{};
  const double offset0 = cal.heading ? heading_prior.mean_rad : 0.0;
  const bool link_vel = mf.cv || mf.smm;

  // Usable measurements per epoch and receiver clock (epoch_factors.hpp).
  std::vector<EpochSelection> sel(n);
  for (std::size_t t = 0; t < n; ++t) sel[t] = select_measurements(in.epochs[t].measurements, cfg);
  std::vector<std::uint8_t> excluded(n, 0);
  std::vector<std::uint8_t> no_velocity(n, 0);

  for (int attempt = 0; attempt < 16; ++attempt) {
    // Segments: maximal runs of consecutive epochs closer than max_gap_s (motion factors never span
    // a larger gap). Which epochs get which variables:
    std::vector<std::uint8_t> has_pos(n, 0), has_vel(n, 0);
    std::vector<ClockSet> has_clk(n);
    std::vector<int> seg_of(n, -1);
    int seg = -1;
    for (std::size_t t = 0; t < n; ++t) {
      has_clk[t].fill(0);
      if (excluded[t]) continue;
      std::size_t prev = t;
      while (prev > 0 && excluded[prev - 1]) --prev;
      const bool new_seg = seg < 0 || prev == 0 || excluded[t - 1] ||
                           in.epochs[t].time - in.epochs[t - 1].time > cfg.max_gap_s ||
                           !(in.epochs[t].time - in.epochs[t - 1].time > 0.0);
      if (new_seg) ++seg;
      seg_of[t] = seg;
    }
    // Per segment: does it hold any GNSS at all; which systems.
    const int nseg = seg + 1;
    std::vector<int> seg_pr(nseg, 0);
    std::vector<std::array<int, gnss::kNumSystems>> seg_sys(nseg);
    for (auto& a : seg_sys) a.fill(0);
    for (std::size_t t = 0; t < n; ++t)
      if (seg_of[t] >= 0) {
        seg_pr[seg_of[t]] += static_cast<int>(sel[t].measurements.size());
        for (int s = 0; s < gnss::kNumSystems; ++s) seg_sys[seg_of[t]][s] += sel[t].per_clock[s];
      }
    for (std::size_t t = 0; t < n; ++t) {
      if (seg_of[t] < 0) continue;
      has_pos[t] = link_pos ? (seg_pr[seg_of[t]] >= 4) : sel[t].own_fix();
      if (!has_pos[t]) continue;
      has_vel[t] = !doppler_between_positions && !no_velocity[t] && (link_vel || mf.cv || sel[t].range_rates >= 4);
      // a clock without measurements of its own exists only where the clock model carries it
      for (int s = 0; s < gnss::kNumSystems; ++s)
        has_clk[t][s] = link_pos && clock_model ? seg_sys[seg_of[t]][s] > 0 : sel[t].per_clock[s] > 0;
    }
    // A clock chain only links epochs that both have a position (plain FGO: isolated epochs).
    auto linked = [&](std::size_t t) {
      return t > 0 && has_pos[t] && has_pos[t - 1] && seg_of[t] == seg_of[t - 1];
    };
    // ... and not across a receiver clock restart.
    auto clock_linked = [&](std::size_t t) { return linked(t) && !in.clock_reset_at(t); };

    // ---- initial values: SPP where available, else interpolation / propagation ----
    std::vector<Eigen::Vector3d> p0(n, Eigen::Vector3d::Constant(NAN)), v0(n, Eigen::Vector3d::Zero());
    std::vector<std::array<double, gnss::kNumSystems>> b0(n);
    std::vector<double> d0(n, 0.0);
    int last = -1;
    for (std::size_t t = 0; t < n; ++t) {
      const auto& e = in.epochs[t];
      b0[t].fill(NAN);
      if (e.has_position()) {
        p0[t] = e.position_ecef_m;
        b0[t] = e.clock_bias_m;
        if (e.has_velocity) v0[t] = e.velocity_ecef_mps;
        if (std::isfinite(e.clock_drift_mps)) d0[t] = e.clock_drift_mps;
        last = static_cast<int>(t);
      } else if (last >= 0) {
        const double dt = e.time - in.epochs[last].time;
        p0[t] = p0[last] + v0[last] * dt;
        if (in.has_imu() && in.pdr[t].valid && t > 0 && std::isfinite(p0[t - 1][0]))
          p0[t] = p0[t - 1] + (cal.any() ? calibrated_pdr_ecef(in.pdr[t], p0[t - 1], 1.0, offset0) : in.pdr[t].delta_ecef_m);
        v0[t] = v0[last];
        d0[t] = d0[last];
        for (int s = 0; s < gnss::kNumSystems; ++s) b0[t][s] = b0[last][s] + d0[last] * dt;
      }
    }
    // epochs before the first fix: back-fill from the first fix
    int first = -1;
    for (std::size_t t = 0; t < n && first < 0; ++t)
      if (std::isfinite(p0[t][0])) first = static_cast<int>(t);
    if (first < 0) {
      for (auto& s : res.solutions) s.detail = "no epoch with a single-point fix to start from";
      res.summary = "no initial fix";
      return res;
    }
    for (int t = first - 1; t >= 0; --t) {
      p0[t] = p0[t + 1];
      v0[t] = v0[t + 1];
      b0[t] = b0[t + 1];
      d0[t] = d0[t + 1];
    }
    // clocks never seen by SPP at an epoch: the nearest estimate of the same system
    for (int s = 0; s < gnss::kNumSystems; ++s) {
      double lastb = NAN;
      for (std::size_t t = 0; t < n; ++t) {
        if (std::isfinite(b0[t][s])) lastb = b0[t][s];
        else b0[t][s] = lastb;
      }
      for (int t = static_cast<int>(n) - 1; t >= 0; --t)
        if (!std::isfinite(b0[t][s])) b0[t][s] = (t + 1 < static_cast<int>(n)) ? b0[t + 1][s] : 0.0;
      for (std::size_t t = 0; t < n; ++t)
        if (!std::isfinite(b0[t][s])) b0[t][s] = 0.0;
    }

    // ---- graph ----
    FactorGraph graph;
    Values values;
    for (std::size_t t = 0; t < n; ++t) {
      if (!has_pos[t]) continue;
      values.insert(position_key(t), p0[t]);
      if (has_vel[t]) values.insert(velocity_key(t), v0[t]);
      if (with_drift) values.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(d0[t]));
      for (int s = 0; s < gnss::kNumSystems; ++s)
        if (has_clk[t][s]) values.insert(clock_bias_key(t, s), Eigen::Matrix<double, 1, 1>(b0[t][s]));
    }
    std::vector<int> gnss_count(n, 0);
    std::vector<std::uint8_t> drift_touched(n, 0);
    std::vector<int> pos_factors(n, 0), vel_factors(n, 0);  // factors on Position(t) / Velocity(t)
    PdrCalibrationBlocks cal_blocks;                          // calibration blocks in use
    std::vector<PdrCalibrationBlocks::Use> cal_new;           // ... as they were created
    for (std::size_t t = 0; t < n; ++t) {
      if (!has_pos[t]) continue;
      const GnssFactorCounts c =
          add_gnss_factors(graph, t, in.epochs[t].measurements, sel[t], has_clk[t], has_vel[t], cfg, kernel);
      gnss_count[t] = c.pseudoranges;
      pos_factors[t] += c.pseudoranges;
      vel_factors[t] += c.dopplers;
      if (c.dopplers > 0) drift_touched[t] = 1;
    }
    for (std::size_t t = 1; t < n; ++t) {
      if (!linked(t)) continue;
      const double dt = in.epochs[t].time - in.epochs[t - 1].time;
      if (clock_model && clock_linked(t)) {
        add_clock_link(graph, t, dt, has_clk[t - 1], has_clk[t], cfg, in.clock_steering_step_m(t - 1, t));
        drift_touched[t] = drift_touched[t - 1] = 1;
      }
      if (doppler_between_positions && in.epochs[t - 1].has_velocity && in.epochs[t - 1].velocity_ecef_mps.allFinite()) {
        add_doppler_velocity_factor(graph, t, dt, in.epochs[t - 1].velocity_ecef_mps, cfg, kernel);
        ++pos_factors[t - 1], ++pos_factors[t];
      }
      if (mf.pdr && in.pdr[t].valid) {
        if (cal.any()) {
          const PdrCalibrationBlocks::Use u = cal_blocks.use(in, t, cfg.pdr_calibration_block_s, cfg.max_gap_s);
          if (u.created) cal_new.push_back(u);
          add_calibrated_pdr_factor(graph, t, u.id, in.pdr[t], p0[t - 1], offset0, cfg);
        } else {
          add_pdr_factor(graph, t, in.pdr[t], cfg);
        }
        ++pos_factors[t - 1], ++pos_factors[t];
      }
      if (mf.cv && has_vel[t] && has_vel[t - 1]) {
        add_cv_factor(graph, t, dt, cfg);
        ++pos_factors[t - 1], ++pos_factors[t], ++vel_factors[t - 1], ++vel_factors[t];
      }
      // FGO-CV: velocities without a Doppler fix of their own are tied by the SMM factor (see top).
      const bool smm_bridge = mf.cv && !mf.smm && (sel[t].range_rates < 4 || sel[t - 1].range_rates < 4);
      if ((mf.smm || smm_bridge) && has_vel[t] && has_vel[t - 1]) {
        add_smm_factor(graph, t, dt, p0[t], cfg);
        ++vel_factors[t - 1], ++vel_factors[t];
      }
    }
    for (const PdrCalibrationBlocks::Use& u : cal_new) {
      values.insert(stride_scale_key(u.id), Eigen::Matrix<double, 1, 1>(1.0));
      values.insert(heading_offset_key(u.id), Eigen::Matrix<double, 1, 1>(offset0));
      const std::uint64_t prev = u.id - 1;
      add_pdr_calibration_block(graph, u.id, u.tied ? &prev : nullptr, u.dt_s, cal, heading_prior, cfg);
    }
    // A position or velocity in no factor (e.g. its velocity dropped above, no GNSS, no PDR): drop it.
    bool dropped = false;
    for (std::size_t t = 0; t < n; ++t) {
      if (has_pos[t] && pos_factors[t] == 0) excluded[t] = 1, dropped = true;
      else if (has_vel[t] && vel_factors[t] == 0) no_velocity[t] = 1, dropped = true;
    }
    if (dropped) continue;
    // An isolated epoch (plain FGO) whose drift has no Doppler: tie it weakly to its SPP value.
    for (std::size_t t = 0; t < n; ++t)
      if (has_pos[t] && !drift_touched[t] && with_drift) add_drift_anchor(graph, t, d0[t]);
    if (values.empty()) {
      for (auto& s : res.solutions) s.detail = "no epoch has enough measurements for this method";
      res.summary = "empty graph";
      return res;
    }

    OptimizerSettings os;
    os.max_iterations = cfg.max_iterations;
    os.relative_cost_tolerance = cfg.relative_cost_tolerance;
    os.check_rank = true;
    OptimizerSummary sum;
    try {
      sum = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(graph, values);
    } catch (const IndeterminateSystemError& e) {
      // Drop what the graph cannot determine and solve again; the epochs are reported.
      bool changed = false;
      for (RawKey k : e.keys()) {
        const std::uint64_t id = raw_key_id(k);
        const auto kind = raw_key_kind(k);
        if (kind == raw_key_kind(stride_scale_key(0).raw()) || kind == raw_key_kind(heading_offset_key(0).raw())) {
          continue;  // the calibration has priors: its positions are what is undetermined
        } else if (kind == Key<Velocity>(0).raw() >> 56) {
          if (id < n && !no_velocity[id]) no_velocity[id] = 1, changed = true;
        } else {
          const std::size_t t = kind == Key<ClockBias>(0).raw() >> 56 ? id / 8 : id;
          if (t < n && !excluded[t]) excluded[t] = 1, changed = true;
        }
      }
      if (!changed) throw;
      continue;
    }

    // ---- results ----
    if (sum.termination == Termination::NonFinite || sum.termination == Termination::Diverged) {
      // the last finite estimate is not a solution: every epoch says why (docs/reliability.md)
      const std::string why = std::string("solver stopped: ") + to_string(sum.termination) +
                              (sum.message.empty() ? std::string() : " (" + sum.message + ")");
      for (std::size_t t = 0; t < n; ++t) {
        res.solutions[t].status = SolutionStatus::NoSolution;
        res.solutions[t].detail = why;
      }
      res.summary = sum.report();
      res.solve_s = std::chrono::duration<double>(clock::now() - t0).count();
      return res;
    }
    const auto t_marg = clock::now();
    std::unique_ptr<Marginals> marg;
    try {
      marg = std::make_unique<Marginals>(graph, values);
    } catch (const Error&) {
      marg.reset();  // covariances unavailable (e.g. a robust kernel zeroed all weights): sigma_h stays NaN
    }
    for (std::size_t t = 0; t < n; ++t) {
      EpochSolution& s = res.solutions[t];
      if (!has_pos[t]) {
        s.status = SolutionStatus::NoSolution;
        s.detail = excluded[t] ? "not determined by the graph (dropped after an indeterminate-system report)"
                               : (link_pos ? "segment without GNSS measurements" : "too few measurements for this method");
        continue;
      }
      s.position_ecef_m = values.get(position_key(t));
      if (has_vel[t]) s.velocity_ecef_mps = values.get(velocity_key(t));
      s.num_sats = gnss_count[t];
      s.status = gnss_count[t] > 0 ? SolutionStatus::Ok : SolutionStatus::MotionOnly;
      if (marg) {
        const Eigen::Matrix3d R = detail::enu_rotation_at(s.position_ecef_m);
        const Eigen::Matrix3d C = R * marg->covariance(position_key(t)) * R.transpose();
        s.sigma_h_m = std::sqrt(std::max(0.0, C(0, 0) + C(1, 1)));
      }
    }
    res.pdr_calibration = pdr_calibration_samples(in, cfg.pdr_calibration_block_s, cal, cal_blocks, values, marg.get());
    check_integrity(res, in, cfg, IntegrityMeasurements::Selected);
    // Residuals of the GNSS factors at the solution (Fig. 14).
    if (const auto* pr = graph.factors<PseudorangeFactor>())
      for (std::size_t i = 0; i < pr->capacity(); ++i)
        if (pr->alive(i)) res.residuals.pseudorange_m.push_back((*pr)[i].error(values)[0]);
    if (const auto* dp = graph.factors<DopplerFactor>())
      for (std::size_t i = 0; i < dp->capacity(); ++i)
        if (dp->alive(i)) res.residuals.doppler_mps.push_back((*dp)[i].error(values)[0]);
    res.factor_counts = count_factors(graph);
    res.summary = sum.report() + "marginal covariances and results: " +
                  std::to_string(std::chrono::duration<double>(clock::now() - t_marg).count() * 1e3) + " ms\n";
    res.solve_s = std::chrono::duration<double>(clock::now() - t0).count();
    return res;
  }
  throw Error("canyon: the factor graph stayed indeterminate after dropping undetermined epochs");
}

}  // namespace canyon::methods
