// SPDX-License-Identifier: MIT
#pragma once
/// \file fgo.hpp
/// The paper's factor-graph methods (FGO, FGO-CV, FGO-CV-SMM, FGO-PDR, FGO-PDR-SMM, FGO-PDR-CV,
/// FGO-PDR-CV-SMM; and canyon's FGO-TDCP-CV-SMM and FGO-PDR-TDCP-CV-SMM, with the time-differenced
/// carrier phase of tdcp_factors.hpp), solved in batch with Levenberg-Marquardt (eq. (19)) and a
/// robust kernel (canyon's addition: eq. (19) has none).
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
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/methods/detail/covariance_inflation.hpp>
#include <canyon/methods/detail/fgo_common.hpp>
#include <canyon/methods/doppler_stride_scale.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/tdcp_factors.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>
#include <canyon/solvers/variance_factor.hpp>

namespace canyon::methods {

namespace detail {

/// What one batch run holds fixed over its attempts: the plan, the measurement selection of every
/// epoch, the PDR calibration (epoch_factors.hpp: stride scale and heading offset per block of
/// epochs) and the initial values.
struct BatchRun {
  const MethodInput& in;
  const FgoPlan& p;
  RobustKernel kernel;
  PdrCalibrationMode cal;
  HeadingOffsetPrior heading_prior;
  double offset0 = 0.0;  ///< the heading offset's initial value
  std::vector<EpochSelection> sel;
  // initial values: SPP where available, else interpolation / propagation
  std::vector<Eigen::Vector3d> p0, v0;
  std::vector<std::array<double, gnss::kNumSystems>> b0;
  std::vector<double> d0;
  std::size_t size() const { return in.epochs.size(); }
};

/// Which epochs get which variables in one attempt. Segments: maximal runs of consecutive epochs
/// closer than max_gap_s (motion factors never span a larger gap).
struct BatchLayout {
  std::vector<std::uint8_t> has_pos, has_vel;
  std::vector<ClockSet> has_clk;
  std::vector<int> seg_of;
  /// A clock chain only links epochs that both have a position (plain FGO: isolated epochs).
  bool linked(std::size_t t) const { return t > 0 && has_pos[t] && has_pos[t - 1] && seg_of[t] == seg_of[t - 1]; }
};

/// The segment of every epoch not excluded (-1: excluded); returns the number of segments.
inline int batch_segments(const BatchRun& r, const std::vector<std::uint8_t>& excluded, std::vector<int>& seg_of) {
  const std::size_t n = r.size();
  int seg = -1;
  for (std::size_t t = 0; t < n; ++t) {
    if (excluded[t]) continue;
    std::size_t prev = t;
    while (prev > 0 && excluded[prev - 1]) --prev;
    const bool new_seg = seg < 0 || prev == 0 || excluded[t - 1] ||
                         r.in.epochs[t].time - r.in.epochs[t - 1].time > r.p.cfg.max_gap_s ||
                         !(r.in.epochs[t].time - r.in.epochs[t - 1].time > 0.0);
    if (new_seg) ++seg;
    seg_of[t] = seg;
  }
  return seg + 1;
}

inline BatchLayout batch_layout(const BatchRun& r, const std::vector<std::uint8_t>& excluded,
                                const std::vector<std::uint8_t>& no_velocity) {
  const std::size_t n = r.size();
  const FgoPlan& p = r.p;
  BatchLayout L;
  L.has_pos.assign(n, 0);
  L.has_vel.assign(n, 0);
  L.has_clk.resize(n);
  for (auto& c : L.has_clk) c.fill(0);
  L.seg_of.assign(n, -1);
  const int nseg = batch_segments(r, excluded, L.seg_of);
  // Per segment: does it hold any GNSS at all; which systems.
  std::vector<int> seg_pr(nseg, 0);
  std::vector<std::array<int, gnss::kNumSystems>> seg_sys(nseg);
  for (auto& a : seg_sys) a.fill(0);
  for (std::size_t t = 0; t < n; ++t)
    if (L.seg_of[t] >= 0) {
      seg_pr[L.seg_of[t]] += static_cast<int>(r.sel[t].measurements.size());
      for (int s = 0; s < gnss::kNumSystems; ++s) seg_sys[L.seg_of[t]][s] += r.sel[t].per_clock[s];
    }
  for (std::size_t t = 0; t < n; ++t) {
    if (L.seg_of[t] < 0) continue;
    L.has_pos[t] = p.link_pos ? (seg_pr[L.seg_of[t]] >= 4) : r.sel[t].own_fix();
    if (!L.has_pos[t]) continue;
    L.has_vel[t] = !p.doppler_between_positions && !no_velocity[t] && (p.link_vel || p.mf.cv || r.sel[t].range_rates >= 4);
    // a clock without measurements of its own exists only where the clock model carries it
    for (int s = 0; s < gnss::kNumSystems; ++s)
      L.has_clk[t][s] = p.link_pos && p.clock_model ? seg_sys[L.seg_of[t]][s] > 0 : r.sel[t].per_clock[s] > 0;
  }
  return L;
}

/// Clocks never seen by SPP at an epoch: the nearest estimate of the same system.
inline void fill_clock_gaps(std::vector<std::array<double, gnss::kNumSystems>>& b0) {
  const std::size_t n = b0.size();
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
}

/// Initial values: SPP where available, else propagated from the last fix (by the PDR displacement
/// where there is one); epochs before the first fix back-filled from it. False: no epoch has a fix.
inline bool batch_initial_values(BatchRun& r) {
  const std::size_t n = r.size();
  const MethodInput& in = r.in;
  r.p0.assign(n, Eigen::Vector3d::Constant(NAN));
  r.v0.assign(n, Eigen::Vector3d::Zero());
  r.b0.resize(n);
  r.d0.assign(n, 0.0);
  auto &p0 = r.p0, &v0 = r.v0;
  auto& b0 = r.b0;
  auto& d0 = r.d0;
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
        p0[t] = p0[t - 1] + (r.cal.any() ? calibrated_pdr_ecef(in.pdr[t], p0[t - 1], 1.0, r.offset0) : in.pdr[t].delta_ecef_m);
      v0[t] = v0[last];
      d0[t] = d0[last];
      for (int s = 0; s < gnss::kNumSystems; ++s) b0[t][s] = b0[last][s] + d0[last] * dt;
    }
  }
  int first = -1;
  for (std::size_t t = 0; t < n && first < 0; ++t)
    if (std::isfinite(p0[t][0])) first = static_cast<int>(t);
  if (first < 0) return false;
  for (int t = first - 1; t >= 0; --t) {
    p0[t] = p0[t + 1];
    v0[t] = v0[t + 1];
    b0[t] = b0[t + 1];
    d0[t] = d0[t + 1];
  }
  fill_clock_gaps(b0);
  return true;
}

/// One attempt's graph, its initial values, and the factors on each epoch's variables.
struct BatchGraph {
  FactorGraph graph;
  Values values;
  std::vector<int> gnss_count;
  std::vector<std::uint8_t> drift_touched;
  std::vector<int> pos_factors, vel_factors;    ///< factors on Position(t) / Velocity(t)
  PdrCalibrationBlocks cal_blocks;              ///< calibration blocks in use
  std::vector<PdrCalibrationBlocks::Use> cal_new;  ///< ... as they were created
};

/// The variables of every epoch with a position, and their GNSS factors (eqs. (3)-(7)).
inline void add_batch_epochs(const BatchRun& r, const BatchLayout& L, BatchGraph& g) {
  const std::size_t n = r.size();
  for (std::size_t t = 0; t < n; ++t) {
    if (!L.has_pos[t]) continue;
    g.values.insert(position_key(t), r.p0[t]);
    if (L.has_vel[t]) g.values.insert(velocity_key(t), r.v0[t]);
    if (r.p.with_drift) g.values.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(r.d0[t]));
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (L.has_clk[t][s]) g.values.insert(clock_bias_key(t, s), Eigen::Matrix<double, 1, 1>(r.b0[t][s]));
  }
  for (std::size_t t = 0; t < n; ++t) {
    if (!L.has_pos[t]) continue;
    const GnssFactorCounts c =
        add_gnss_factors(g.graph, t, r.in.epochs[t].measurements, r.sel[t], L.has_clk[t], L.has_vel[t], r.p.cfg, r.kernel);
    g.gnss_count[t] = c.pseudoranges;
    g.pos_factors[t] += c.pseudoranges;
    g.vel_factors[t] += c.dopplers;
    if (c.dopplers > 0) g.drift_touched[t] = 1;
  }
}

/// The links of epoch t to t − 1: clock model, [16]'s Doppler velocity, PDR (eq. (13), calibrated
/// or fixed), CV, SMM and (key tdcp) the time-differenced carrier phase (tdcp_factors.hpp).
inline void add_batch_links(const BatchRun& r, const BatchLayout& L, std::size_t t, BatchGraph& g) {
  const MethodInput& in = r.in;
  const FgoPlan& p = r.p;
  const MethodConfig& cfg = p.cfg;
  const double dt = in.epochs[t].time - in.epochs[t - 1].time;
  if (p.clock_model && !in.clock_reset_at(t)) {  // not across a receiver clock restart
    add_clock_link(g.graph, t, dt, L.has_clk[t - 1], L.has_clk[t], cfg, in.clock_steering_step_m(t - 1, t));
    g.drift_touched[t] = g.drift_touched[t - 1] = 1;
  }
  if (p.doppler_between_positions && in.epochs[t - 1].has_velocity && in.epochs[t - 1].velocity_ecef_mps.allFinite()) {
    add_doppler_velocity_factor(g.graph, t, dt, in.epochs[t - 1].velocity_ecef_mps, cfg, r.kernel);
    ++g.pos_factors[t - 1], ++g.pos_factors[t];
  }
  if (p.mf.pdr && in.pdr[t].valid) {
    if (r.cal.any()) {
      const PdrCalibrationBlocks::Use u = g.cal_blocks.use(in, t, cfg.pdr_calibration_block_s, cfg.max_gap_s);
      if (u.created) g.cal_new.push_back(u);
      add_calibrated_pdr_factor(g.graph, t, u.id, in.pdr[t], r.p0[t - 1], r.offset0, cfg);
      add_doppler_stride_scale_factor(g.graph, in, t, u.id, r.cal, cfg);
    } else {
      add_pdr_factor(g.graph, t, in.pdr[t], cfg);
    }
    ++g.pos_factors[t - 1], ++g.pos_factors[t];
  }
  const VelocityLinks v = add_velocity_links(g.graph, t, dt, p.mf, L.has_vel[t] && L.has_vel[t - 1],
                                             r.sel[t - 1].range_rates, r.sel[t].range_rates, r.p0[t], cfg);
  if (v.cv) ++g.pos_factors[t - 1], ++g.pos_factors[t], ++g.vel_factors[t - 1], ++g.vel_factors[t];
  if (v.smm) ++g.vel_factors[t - 1], ++g.vel_factors[t];
  if (p.tdcp && add_tdcp_factors(g.graph, t, in, L.has_clk[t - 1], L.has_clk[t], cfg, r.kernel) > 0)
    ++g.pos_factors[t - 1], ++g.pos_factors[t];
}

/// One attempt's graph: variables, GNSS factors, links, and the calibration blocks' variables and
/// random walks.
inline void build_batch_graph(const BatchRun& r, const BatchLayout& L, BatchGraph& g) {
  const std::size_t n = r.size();
  g.gnss_count.assign(n, 0);
  g.drift_touched.assign(n, 0);
  g.pos_factors.assign(n, 0);
  g.vel_factors.assign(n, 0);
  add_batch_epochs(r, L, g);
  for (std::size_t t = 1; t < n; ++t)
    if (L.linked(t)) add_batch_links(r, L, t, g);
  for (const PdrCalibrationBlocks::Use& u : g.cal_new) {
    g.values.insert(stride_scale_key(u.id), Eigen::Matrix<double, 1, 1>(1.0));
    g.values.insert(heading_offset_key(u.id), Eigen::Matrix<double, 1, 1>(r.offset0));
    const std::uint64_t prev = u.id - 1;
    add_pdr_calibration_block(g.graph, u.id, u.tied ? &prev : nullptr, u.dt_s, r.cal, r.heading_prior, r.p.cfg);
  }
}

/// A position or velocity in no factor (e.g. its velocity dropped, no GNSS, no PDR): drops it for
/// the next attempt. True: something was dropped.
inline bool drop_unconstrained(const BatchLayout& L, const BatchGraph& g, std::vector<std::uint8_t>& excluded,
                               std::vector<std::uint8_t>& no_velocity) {
  bool dropped = false;
  for (std::size_t t = 0; t < L.has_pos.size(); ++t) {
    if (L.has_pos[t] && g.pos_factors[t] == 0) excluded[t] = 1, dropped = true;
    else if (L.has_vel[t] && g.vel_factors[t] == 0) no_velocity[t] = 1, dropped = true;
  }
  return dropped;
}

/// Drops what an IndeterminateSystemError names for the next attempt (the epochs are reported).
/// False: nothing new to drop.
inline bool drop_indeterminate(const IndeterminateSystemError& e, std::size_t n, std::vector<std::uint8_t>& excluded,
                               std::vector<std::uint8_t>& no_velocity) {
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
  return changed;
}

/// Every row says why when the solver stopped without a solution (docs/reliability.md): the last
/// finite estimate is not one.
inline void report_solver_failure(const OptimizerSummary& sum, MethodResult& res) {
  const std::string why = std::string("solver stopped: ") + to_string(sum.termination) +
                          (sum.message.empty() ? std::string() : " (" + sum.message + ")");
  for (EpochSolution& s : res.solutions) {
    s.status = SolutionStatus::NoSolution;
    s.detail = why;
  }
  res.summary = sum.report();
}

/// The rows, calibration, integrity, residuals and factor counts of the solved graph.
inline void write_batch_results(const BatchRun& r, const BatchLayout& L, const BatchGraph& g,
                                const std::vector<std::uint8_t>& excluded, MethodResult& res) {
  std::unique_ptr<Marginals> marg;
  try {
    marg = std::make_unique<Marginals>(g.graph, g.values);
  } catch (const Error&) {
    marg.reset();  // covariances unavailable (e.g. a robust kernel zeroed all weights): sigma_h stays NaN
  }
  const VarianceFactor vf = variance_factor(g.graph, g.values);
  const double scale = r.p.cfg.covariance_scale(vf.factor());
  res.variance_factor = vf.factor();
  res.covariance_scale = scale;
  // the residuals' correlation in time and each epoch's own information (covariance_inflation.hpp)
  std::vector<EpochResiduals> own(r.size());
  std::vector<double> acf;
  if (marg && r.p.cfg.covariance_time_correlation()) {
    for (std::size_t t = 0; t < r.size(); ++t)
      if (L.has_pos[t])
        own[t] = epoch_residuals(t, r.in.epochs[t].measurements, r.sel[t], L.has_clk[t], g.values, r.p.cfg, r.kernel);
    const double span_s = r.in.epochs.back().time - r.in.epochs.front().time;
    const double dt_s = r.size() > 1 && span_s > 0.0 ? span_s / static_cast<double>(r.size() - 1) : 1.0;
    acf = residual_autocorrelation(own, static_cast<int>(std::lround(r.p.cfg.covariance_correlation_max_lag_s / dt_s)));
  }
  res.residual_correlation = acf.empty() ? 0.0 : acf[0];
  res.residual_correlation_lags = static_cast<int>(acf.size());
  for (std::size_t t = 0; t < r.size(); ++t) {
    EpochSolution& s = res.solutions[t];
    if (!L.has_pos[t]) {
      s.status = SolutionStatus::NoSolution;
      s.detail = excluded[t] ? "not determined by the graph (dropped after an indeterminate-system report)"
                             : (r.p.link_pos ? "segment without GNSS measurements" : "too few measurements for this method");
      continue;
    }
    s.position_ecef_m = g.values.get(position_key(t));
    if (L.has_vel[t]) s.velocity_ecef_mps = g.values.get(velocity_key(t));
    set_solved_status(s, g.gnss_count[t]);
    if (marg) {
      const Eigen::Matrix3d C = marg->covariance(position_key(t));
      s.set_position_covariance_ecef(scale * (acf.empty() ? 1.0 : epoch_inflation(own[t], C, acf)) * C);
    }
  }
  res.pdr_calibration =
      pdr_calibration_samples(r.in, r.p.cfg.pdr_calibration_block_s, r.cal, g.cal_blocks, g.values, marg.get());
  scale_calibration_sigmas(res.pdr_calibration, scale);
  check_integrity(res, r.in, r.p.cfg, IntegrityMeasurements::Selected);
  append_gnss_residuals(g.graph, g.values, res.residuals, &r.in);
  res.factor_counts = count_factors(g.graph);
}

/// One line of a run's summary when it has TDCP factors: their number and the carrier links by status.
inline std::string tdcp_note(const FgoPlan& p, const MethodInput& in, const MethodResult& res) {
  if (!p.tdcp) return {};
  const auto it = res.factor_counts.find("tdcp");
  return std::to_string(it == res.factor_counts.end() ? 0 : it->second) +
         " TDCP factors; carrier links: " + in.carrier.counts.report() + "\n";
}

inline void set_all_details(MethodResult& res, const char* detail, const char* summary) {
  for (auto& s : res.solutions) s.detail = detail;
  res.summary = summary;
}

}  // namespace detail

inline MethodResult run_fgo(const MethodInput& in, Method method, const MethodConfig& config) {
  using clock = std::chrono::steady_clock;
  using namespace detail;
  const auto t0 = clock::now();
  const FgoPlan plan = fgo_plan(in, method, config);
  const MethodConfig& cfg = plan.cfg;
  const std::size_t n = in.epochs.size();
  MethodResult res;
  res.solutions.resize(n);
  for (std::size_t t = 0; t < n; ++t) res.solutions[t].time = in.epochs[t].time;
  if (n == 0) return res;
  BatchRun r{in, plan, cfg.robust_kernel(), {}, {}, 0.0, {}, {}, {}, {}, {}};
  if (plan.mf.pdr) require_geographic_pdr(method, in, cfg);
  r.cal = plan.mf.pdr ? pdr_calibration_mode(cfg) : PdrCalibrationMode{};
  r.heading_prior = r.cal.any() ? heading_offset_prior(in, cfg) : HeadingOffsetPrior{};
  r.offset0 = r.cal.heading ? r.heading_prior.mean_rad : 0.0;
  r.sel.resize(n);
  for (std::size_t t = 0; t < n; ++t) r.sel[t] = select_measurements(in.epochs[t].measurements, cfg);
  if (!batch_initial_values(r)) {
    set_all_details(res, "no epoch with a single-point fix to start from", "no initial fix");
    return res;
  }

  std::vector<std::uint8_t> excluded(n, 0), no_velocity(n, 0);
  for (int attempt = 0; attempt < 16; ++attempt) {
    const BatchLayout L = batch_layout(r, excluded, no_velocity);
    BatchGraph g;
    build_batch_graph(r, L, g);
    if (drop_unconstrained(L, g, excluded, no_velocity)) continue;
    // An isolated epoch (plain FGO) whose drift has no Doppler: tie it weakly to its SPP value.
    for (std::size_t t = 0; t < n; ++t)
      if (L.has_pos[t] && !g.drift_touched[t] && plan.with_drift) add_drift_anchor(g.graph, t, r.d0[t]);
    if (g.values.empty()) {
      set_all_details(res, "no epoch has enough measurements for this method", "empty graph");
      return res;
    }
    OptimizerSettings os;
    os.max_iterations = cfg.max_iterations;
    os.relative_cost_tolerance = cfg.relative_cost_tolerance;
    os.threads = cfg.threads;
    os.check_rank = true;
    OptimizerSummary sum;
    try {
      sum = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(g.graph, g.values);
    } catch (const IndeterminateSystemError& e) {
      // Drop what the graph cannot determine and solve again; the epochs are reported.
      if (!drop_indeterminate(e, n, excluded, no_velocity)) throw;
      continue;
    }
    if (sum.termination == Termination::NonFinite || sum.termination == Termination::Diverged) {
      report_solver_failure(sum, res);
      res.solve_s = std::chrono::duration<double>(clock::now() - t0).count();
      return res;
    }
    const auto t_marg = clock::now();
    write_batch_results(r, L, g, excluded, res);
    res.summary = sum.report() + covariance_note(res) + tdcp_note(plan, in, res) + "marginal covariances and results: " +
                  std::to_string(std::chrono::duration<double>(clock::now() - t_marg).count() * 1e3) + " ms\n";
    res.solve_s = std::chrono::duration<double>(clock::now() - t0).count();
    return res;
  }
  throw Error("canyon: the factor graph stayed indeterminate after dropping undetermined epochs");
}

}  // namespace canyon::methods
