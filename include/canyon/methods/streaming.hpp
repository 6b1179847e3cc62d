// SPDX-License-Identifier: MIT
#pragma once
/// \file streaming.hpp
/// The paper's factor-graph methods run epoch by epoch, as a phone app would: each GNSS epoch (with
/// its PDR displacement) becomes one update of an IncrementalSmoother or a FixedLagSmoother, the
/// epoch's filtered solution is available at once, and the smoothed track at the end.
///
/// The graph is the one run_fgo (fgo.hpp) builds, made causal: an epoch's variables and factors
/// depend only on it and the epoch before.
///  - Position/clocks exist when the epoch has enough measurements of its own (≥ 3 + number of
///    constellations), or when a motion factor links it to the previous epoch (PDR displacement
///    with FGO-PDR*, constant velocity with FGO-*CV*): the motion factors carry the track through
///    outages (status motion_only). The epochs at the start of a segment before its first
///    single-point fix (with those motion factors) are held and added with that fix in one update,
///    started from its values as the batch builder back-fills them: the smoothed track has them as
///    batch does, their filtered rows stay no_solution.
///  - A constellation's clock bias exists where it has measurements, and is carried through epochs
///    without them by the clock model (epoch_factors.hpp; clock_model = drift) where the positions
///    are linked. Plain FGO as ref. [16] (fgo_doppler = velocity_between_positions) links positions
///    by the previous epoch's Doppler velocity, as in fgo.hpp.
///  - No factor spans more than max_gap_s; the clock factors are cut at a receiver clock restart.
///  - Velocity exists with ≥ 4 range rates, or where CV/SMM links it to the previous epoch; with CV
///    and without SMM a link where either epoch has < 4 range rates gets the SMM tie (eq. (18)) as
///    in fgo.hpp.
///  - PDR calibration (epoch_factors.hpp): a block's StrideScale and HeadingOffset enter with the
///    first epoch that uses them, tied to the previous block by the random walks; the heading offset
///    of device-relative headings starts from a prior computed from the epochs seen so far. The
///    fixed-lag smoother estimates it only with a window of two blocks or more (60 s by default).
/// The measurement selection and the factors, with their weights and kernels (eqs. (3)-(7), (13),
/// (15), (18)), are epoch_factors.hpp's, the same calls as the batch builder makes.
///
/// Relinearisation thresholds: 0.5 m for positions and clock biases, 0.05 m/s for velocities and
/// drift. They are a fraction of the measurement noise (pseudorange σ of metres), below which the
/// only nonlinearity that matters here — the robust kernel's weights — does not change; finish()
/// at the end relinearises with thresholds a thousand times smaller (0.5 mm), up to 200 rounds, so
/// the final track is the batch optimum of the same graph (`canyon run --stream --check-batch`,
/// tests/tool/stream_test.sh).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <canyon/methods/detail/fgo_common.hpp>
#include <canyon/methods/detail/streaming_graph.hpp>
#include <canyon/methods/fgo.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/methods/streaming_result.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>
#include <canyon/solvers/variance_factor.hpp>

namespace canyon::methods {

namespace detail {

using FilteredCallback = std::function<void(std::size_t, const EpochSolution&)>;

/// One streaming run: the builder's state, the result it fills and what it keeps for the end.
struct StreamRun {
  StreamState& st;
  const StreamingOptions& opt;
  StreamingResult& res;
  const FilteredCallback& on_filtered;
  IntegrityChecker filtered_check;                         ///< each filtered row as it comes out
  std::map<std::uint64_t, PdrCalibrationSample> cal_left;  ///< fixed-lag: blocks as they left the window
  Values initial_all;                                      ///< with check_batch
};

inline constexpr const char* kHeldDetail = "held until the first single-point fix of its segment (the smoothed track has it)";

/// PDR calibration (epoch_factors.hpp), made causal: the heading offset's prior of device-relative
/// headings comes from the epochs seen so far, and their calibrated PDR factors start once it is
/// known (HeadingOffsetAccumulator: 5 consistent moving epochs, or the end of its window). The
/// fixed-lag smoother estimates it only with a window of at least two blocks (a block is still in
/// the window when the next is tied to it); with a shorter one it has the paper's fixed factor, and
/// refuses device-relative headings.
inline void setup_stream_calibration(StreamState& st, Method method, const StreamingOptions& opt) {
  const MethodInput& in = st.in;
  const MethodConfig& cfg = st.p.cfg;
  if (st.p.mf.pdr) require_geographic_pdr(method, in, cfg);
  const bool cal_window = !st.fl || opt.lag_s >= 2.0 * cfg.pdr_calibration_block_s;
  if (st.p.mf.pdr && !cal_window && in.has_imu() && in.pdr_device_heading)
    throw Error("canyon: " + std::string(method_name(method)) + ": the PDR headings are relative to the device and need the "
                "heading offset, which the fixed-lag smoother estimates only with a window of at least two calibration "
                "blocks (--lag >= " + MethodConfig::format_double(2.0 * cfg.pdr_calibration_block_s) +
                " s with pdr_calibration_block_s = " + MethodConfig::format_double(cfg.pdr_calibration_block_s) +
                "; the window is " + MethodConfig::format_double(opt.lag_s) + " s)");
  st.cal = st.p.mf.pdr && cal_window ? pdr_calibration_mode(cfg) : PdrCalibrationMode{};
  st.block_s = cfg.pdr_calibration_block_s;
  st.heading_prior = heading_offset_prior(MethodInput{}, cfg);  // geographic headings
  st.cal_started = st.cal.any() && !(st.cal.heading && in.pdr_device_heading);
}

/// Fixed-lag: the smoothed solution of an epoch (and a calibration block's estimate) is its
/// estimate when it leaves the window.
inline void keep_what_leaves_the_window(StreamRun& r) {
  FixedLagSmoother* fl = r.st.fl;
  fl->set_marginalization_callback([&r, fl](const Values& left) {
    for (const Slot& s : left.slots()) {
      if (!s.alive || raw_key_kind(s.key) != raw_key_kind(position_key(0).raw())) continue;
      const std::size_t t = raw_key_id(s.key);
      EpochSolution& e = r.res.smoothed.solutions[t];
      e.position_ecef_m = Eigen::Map<const Eigen::Vector3d>(left.data() + s.offset);
      if (left.exists(velocity_key(t))) e.velocity_ecef_mps = left.get(velocity_key(t));
      e.set_position_covariance_ecef(fl->marginal_covariance(position_key(t)));
    }
    for (const Slot& s : left.slots()) {
      if (!s.alive || raw_key_kind(s.key) != raw_key_kind(stride_scale_key(0).raw())) continue;
      const std::uint64_t b = raw_key_id(s.key);
      PdrCalibrationSample& c = r.cal_left[b];
      c.stride_scale = left.get(stride_scale_key(b))[0];
      if (r.st.cal.scale) c.stride_scale_sigma = std::sqrt(fl->marginal_covariance(stride_scale_key(b))(0, 0));
      if (left.exists(heading_offset_key(b))) {
        c.heading_offset_rad = wrap_angle_rad(left.get(heading_offset_key(b))[0]);
        if (r.st.cal.heading) c.heading_offset_sigma_rad = std::sqrt(fl->marginal_covariance(heading_offset_key(b))(0, 0));
      }
    }
  });
}

/// The held epochs [held_from, end) get no position: their smoothed rows say `why`.
inline void release_held(StreamRun& r, std::size_t end, const std::string& why) {
  for (std::size_t j = r.st.held_from; j < end; ++j) {
    r.st.has_pos[j] = 0;
    r.res.smoothed.solutions[j].status = SolutionStatus::NoSolution;
    r.res.smoothed.solutions[j].detail = why;
  }
  r.st.held_from = kNoEpoch;
}

/// Epoch t's usable measurements (epoch_factors.hpp, as the batch builder), and its contribution
/// to the heading offset's prior until the calibrated PDR factors start.
inline void observe_stream_epoch(StreamState& st, std::size_t t) {
  st.has_clk[t].fill(0);
  st.sel[t] = select_measurements(st.in.epochs[t].measurements, st.p.cfg);
  st.range_rates[t] = st.sel[t].range_rates;
  if (st.cal.any() && !st.cal_started && st.in.has_imu()) {
    st.heading_acc.add(st.in, t, st.p.cfg);
    const HeadingOffsetPrior p = st.heading_acc.prior();
    if ((p.samples >= 5 && p.resultant >= 0.3) || st.heading_acc.window_done()) st.heading_prior = p, st.cal_started = true;
  }
}

/// Which variables epoch t has. Epochs at the start of a segment before its first single-point fix
/// (FGO-PDR*/FGO-*CV*: linked by motion factors to what follows) are held: they enter the smoother
/// together with that fix, in one update, started from its values as the batch builder back-fills
/// them (fgo.hpp); their filtered rows stay no_solution (a filter cannot know them yet), the
/// smoothed track has them. False: the epoch's row is settled without an update now.
inline bool place_stream_epoch(StreamRun& r, std::size_t t) {
  StreamState& st = r.st;
  const FgoPlan& p = st.p;
  const gnss::SppEpochResult& ep = st.in.epochs[t];
  EpochSolution& out = r.res.filtered[t];
  const bool own = st.sel[t].own_fix();
  StreamLinks l = stream_links(st, t);
  if (st.held_from != kNoEpoch && !l.motion()) {  // the held run ends without a fix
    release_held(r, t, "segment without a single-point fix");
    l = stream_links(st, t);
  }
  st.has_pos[t] = own || (p.link_pos && l.motion());
  // a segment's first epoch that has no single-point fix to start from is held (see above)
  const bool starts_held = st.held_from == kNoEpoch && p.link_pos && !ep.has_position() &&
                           !(l.prev_ok && st.sm->exists(position_key(t - 1)));
  if (starts_held) st.has_pos[t] = 1;
  if (!st.has_pos[t]) {
    out.status = SolutionStatus::NoSolution;
    out.detail = st.sel[t].measurements.empty() ? "no usable measurements and no motion factor to the previous epoch"
                                    : "too few measurements for this method and no motion factor to the previous epoch";
    r.res.smoothed.solutions[t].status = SolutionStatus::NoSolution;
    r.res.smoothed.solutions[t].detail = out.detail;
    return false;
  }
  st.has_vel[t] = !p.doppler_between_positions &&
                  (st.sel[t].range_rates >= 4 || (p.link_vel && ((l.prev_ok && st.has_vel[t - 1]) || starts_held)));
  for (int s = 0; s < gnss::kNumSystems; ++s)
    st.has_clk[t][s] = st.sel[t].per_clock[s] > 0 || (p.link_pos && p.clock_model && l.clock && st.has_clk[t - 1][s]);
  if (starts_held) st.held_from = t;
  const bool prev_est = l.prev_ok && (st.held_from != kNoEpoch || st.sm->exists(position_key(t - 1)));
  if (!ep.has_position() && !prev_est && st.held_from == kNoEpoch) {
    // own measurements but no single-point fix and nothing before it (plain FGO): report
    st.has_pos[t] = 0;
    out.status = SolutionStatus::NoSolution;
    out.detail = "no single-point fix to start from";
    r.res.smoothed.solutions[t] = out;
    return false;
  }
  if (st.held_from != kNoEpoch && !ep.has_position()) {
    out.status = SolutionStatus::NoSolution;
    out.detail = kHeldDetail;
    return false;
  }
  return true;
}

inline void add_update_stats(SmootherUpdateStats& totals, const SmootherUpdateStats& st) {
  totals.variables_added += st.variables_added;
  totals.factors_added += st.factors_added;
  totals.variables_relinearized += st.variables_relinearized;
  totals.factors_relinearized += st.factors_relinearized;
  totals.rows_refactored += st.rows_refactored;
  totals.nodes_back_substituted += st.nodes_back_substituted;
  totals.variables_marginalized += st.variables_marginalized;
}

/// One smoother update with the variables and factors of epoch t (and of the held epochs before
/// it), and epoch t's filtered row. An indeterminate update leaves the smoother unchanged: this
/// epoch and the held ones have no solution.
inline void update_stream_epoch(StreamRun& r, std::size_t t) {
  using clock = std::chrono::steady_clock;
  StreamState& st = r.st;
  const gnss::SppEpochResult& ep = st.in.epochs[t];
  EpochSolution& out = r.res.filtered[t];
  Values nv;
  FactorGraph nf;
  const std::size_t first = st.held_from != kNoEpoch ? st.held_from : t;
  const PdrCalibrationBlocks::Mark cal_mark = st.cal_blocks.mark();  // to undo this update's blocks
  for (std::size_t j = first; j <= t; ++j) build_stream_epoch(st, j, nv, nf, st.held_from != kNoEpoch ? &ep : nullptr);
  st.held_from = kNoEpoch;

  const auto t0 = clock::now();
  try {
    add_update_stats(r.res.totals, st.sm->update(std::move(nf), nv, ep.time - st.in.epochs.front().time));
  } catch (const IndeterminateSystemError& e) {
    r.res.update_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count());
    out.status = SolutionStatus::NoSolution;
    out.detail = std::string("not determined by the graph: ") + e.what();
    st.cal_blocks.truncate(cal_mark);
    st.held_from = first;
    release_held(r, t + 1, out.detail);
    return;
  }
  r.res.update_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count());
  // the whole history stays: room for the rest of the input, so no array is copied mid-stream (not
  // an update: not in update_us)
  if (!st.fl && !st.reserved && ++st.updates_before_reserve >= std::max(1, r.opt.reserve_after_updates))
    st.sm->reserve(st.in.epochs.size() - t - 1), st.reserved = true;
  if (r.opt.check_batch && !st.fl)
    for (const Slot& sl : nv.slots()) r.initial_all.insert_raw(sl.key, sl.dim, nv.data() + sl.offset);
  out.position_ecef_m = st.sm->estimate(position_key(t));
  if (st.has_vel[t]) out.velocity_ecef_mps = st.sm->estimate(velocity_key(t));
  set_solved_status(out, st.gnss_count[t]);
  out.set_position_covariance_ecef(st.sm->marginal_covariance(position_key(t)));
  r.filtered_check.check(out, &ep);
}

/// The smoother's final estimate after finish(), with the marginals of its whole graph
/// (incremental only; fixed-lag: from the smoother itself).
struct SmoothedEstimate {
  Values est;
  std::unique_ptr<Marginals> marg;
};

inline SmoothedEstimate finish_smoother(StreamRun& r) {
  StreamState& st = r.st;
  SmoothedEstimate e;
  if (st.sm->num_variables() > 0) r.res.finish_rounds = st.sm->finish(r.opt.finish_max_rounds, r.opt.finish_threshold_factor);
  e.est = st.sm->num_variables() > 0 ? st.sm->estimate() : Values();
  if (!st.fl && !e.est.empty()) {
    try {
      e.marg = std::make_unique<Marginals>(st.sm->factors(), e.est);
    } catch (const Error&) {
      e.marg.reset();
    }
  }
  return e;
}

/// The smoothed rows from the final estimate (fixed-lag: the epochs that left the window keep the
/// estimate they left with).
inline void write_smoothed_rows(StreamRun& r, const SmoothedEstimate& e) {
  StreamState& st = r.st;
  for (std::size_t t = 0; t < st.has_pos.size(); ++t) {
    EpochSolution& s = r.res.smoothed.solutions[t];
    if (!st.has_pos[t]) {
      s.status = SolutionStatus::NoSolution;
      if (s.detail.empty()) s.detail = r.res.filtered[t].detail;
      continue;
    }
    set_solved_status(s, st.gnss_count[t]);
    if (e.est.exists(position_key(t))) {
      s.position_ecef_m = e.est.get(position_key(t));
      if (e.est.exists(velocity_key(t))) s.velocity_ecef_mps = e.est.get(velocity_key(t));
      if (e.marg) s.set_position_covariance_ecef(e.marg->covariance(position_key(t)));
      else if (st.fl) s.set_position_covariance_ecef(st.fl->marginal_covariance(position_key(t)));
    }
  }
}

/// The calibration blocks: the final estimates, or (fixed-lag) those they left the window with.
inline void write_smoothed_calibration(StreamRun& r, const SmoothedEstimate& e) {
  const StreamState& st = r.st;
  r.res.smoothed.pdr_calibration = pdr_calibration_samples(st.in, st.block_s, st.cal, st.cal_blocks, e.est, e.marg.get());
  for (std::uint64_t b = 0; b < r.res.smoothed.pdr_calibration.size(); ++b) {
    PdrCalibrationSample& c = r.res.smoothed.pdr_calibration[b];
    if (const auto it = r.cal_left.find(b); it != r.cal_left.end() && !e.est.exists(stride_scale_key(b))) {
      c.stride_scale = it->second.stride_scale, c.stride_scale_sigma = it->second.stride_scale_sigma;
      c.heading_offset_rad = it->second.heading_offset_rad, c.heading_offset_sigma_rad = it->second.heading_offset_sigma_rad;
    } else if (st.fl && e.est.exists(stride_scale_key(b))) {
      if (st.cal.scale) c.stride_scale_sigma = std::sqrt(std::max(0.0, st.fl->marginal_covariance(stride_scale_key(b))(0, 0)));
      if (st.cal.heading)
        c.heading_offset_sigma_rad = std::sqrt(std::max(0.0, st.fl->marginal_covariance(heading_offset_key(b))(0, 0)));
    }
  }
}

/// Largest position difference between two sets of values over the epochs `est` has.
inline double max_position_difference_m(const Values& est, const Values& other, std::size_t n) {
  double worst = 0.0;
  for (std::size_t t = 0; t < n; ++t)
    if (est.exists(position_key(t))) worst = std::max(worst, (est.get(position_key(t)) - other.get(position_key(t))).norm());
  return worst;
}

/// check_batch: the smoother's final graph solved in batch with LM from the same initial values,
/// and from the smoothed track (0 move: it is a minimum).
inline void compare_with_batch(StreamRun& r, const Values& est) {
  const FactorGraph& graph = r.st.sm->factors();
  const std::size_t n = r.st.has_pos.size();
  // run to convergence in position (flat directions of weakly observed epochs converge slowly)
  OptimizerSettings os;
  os.max_iterations = 500;
  os.relative_cost_tolerance = 1e-16;
  os.step_tolerance = 0.0;  // relative to the whole state's norm it would stop a long track early
  const OptimizerSummary sum = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(graph, r.initial_all);
  r.res.batch_iterations = sum.iterations.size();
  r.res.batch_max_difference_m = max_position_difference_m(est, r.initial_all, n);
  r.res.batch_cost = sum.final_cost;
  Values polished = est;
  const OptimizerSummary ps = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(graph, polished);
  r.res.smoother_cost = ps.initial_cost;
  r.res.polish_max_move_m = max_position_difference_m(est, polished, n);
}

}  // namespace detail

/// Runs an FGO-family method epoch by epoch. `on_filtered(k, solution)` is called after epoch k's
/// update (every input epoch, in order, with its status).
inline StreamingResult run_streaming(const MethodInput& in, Method method, const MethodConfig& config,
                                     const StreamingOptions& opt,
                                     const std::function<void(std::size_t, const EpochSolution&)>& on_filtered = {}) {
  using clock = std::chrono::steady_clock;
  using namespace detail;
  const FgoPlan plan = fgo_plan(in, method, config, "; --stream runs FGO methods");
  if (config.ionosphere == "dual_frequency")
    throw Error(std::string("canyon: ") + method_name(method) +
                ": the dual-frequency ionosphere is fitted over a window that reaches into later epochs, so it "
                "runs in batch only; --stream needs --set ionosphere=klobuchar");
  const std::size_t n = in.epochs.size();
  StreamingResult res;
  res.filtered.resize(n);
  res.smoothed.solutions.resize(n);
  for (std::size_t t = 0; t < n; ++t) res.filtered[t].time = res.smoothed.solutions[t].time = in.epochs[t].time;
  const auto t_start = clock::now();
  StreamState st(in, plan);
  st.sm = make_smoother(opt, st.fl);
  st.kernel = plan.cfg.robust_kernel();
  setup_stream_calibration(st, method, opt);
  StreamRun r{st, opt, res, on_filtered, IntegrityChecker(plan.cfg, IntegrityMeasurements::Selected), {}, {}};
  if (st.fl) keep_what_leaves_the_window(r);

  for (std::size_t t = 0; t < n; ++t) {
    observe_stream_epoch(st, t);
    if (place_stream_epoch(r, t)) update_stream_epoch(r, t);
    if (on_filtered) on_filtered(t, res.filtered[t]);
  }
  if (st.held_from != kNoEpoch) release_held(r, n, "segment without a single-point fix");

  // the smoothed track
  const SmoothedEstimate e = finish_smoother(r);
  write_smoothed_rows(r, e);
  write_smoothed_calibration(r, e);
  // incremental: the whole graph's a-posteriori variance factor scales the smoothed covariances, as
  // in the batch (fgo.hpp; the time-correlation inflation is the batch's alone)
  if (!st.fl && !e.est.empty()) {
    res.smoothed.variance_factor = variance_factor(st.sm->factors(), e.est).factor();
    res.smoothed.covariance_scale = plan.cfg.covariance_scale(res.smoothed.variance_factor);
    scale_position_covariances(res.smoothed.solutions, res.smoothed.covariance_scale);
    scale_calibration_sigmas(res.smoothed.pdr_calibration, res.smoothed.covariance_scale);
  }
  check_integrity(res.smoothed, in, plan.cfg, IntegrityMeasurements::Selected);
  // residuals of the GNSS factors at the smoothed solution (incremental: the whole graph)
  if (!st.fl && !e.est.empty()) append_gnss_residuals(st.sm->factors(), e.est, res.smoothed.residuals);
  res.smoothed.solve_s = std::chrono::duration<double>(clock::now() - t_start).count();
  if (opt.check_batch && !st.fl && !e.est.empty()) compare_with_batch(r, e.est);
  return res;
}

}  // namespace canyon::methods

