// SPDX-License-Identifier: MIT
#pragma once
/// \file streaming_graph.hpp
/// The streaming builder's state and its epoch step (methods/streaming.hpp runs them): which
/// variables each epoch has, its links to the epoch before, and the variables, initial values and
/// factors one epoch adds to a smoother update. The factors, their weights and kernels are
/// epoch_factors.hpp's, the same calls as the batch builder (methods/fgo.hpp) makes.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/methods/tdcp_factors.hpp>
#include <canyon/methods/detail/fgo_common.hpp>
#include <canyon/methods/doppler_stride_scale.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>

namespace canyon::methods::detail {

inline constexpr std::size_t kNoEpoch = std::numeric_limits<std::size_t>::max();

/// What the streaming builder knows of the epochs so far, and the smoother it feeds.
struct StreamState {
  StreamState(const MethodInput& input, const FgoPlan& plan)
      : in(input), p(plan), has_pos(input.epochs.size(), 0), has_vel(input.epochs.size(), 0),
        has_clk(input.epochs.size()), gnss_count(input.epochs.size(), 0), range_rates(input.epochs.size(), 0),
        sel(input.epochs.size()) {
    for (auto& c : has_clk) c.fill(0);
  }
  const MethodInput& in;
  const FgoPlan& p;
  RobustKernel kernel;
  std::unique_ptr<IncrementalSmoother> sm;
  FixedLagSmoother* fl = nullptr;  ///< sm as a fixed-lag smoother (nullptr: incremental)
  bool reserved = false;           ///< the incremental smoother has room for the whole input
  int updates_before_reserve = 0;  ///< successful updates so far, until reserved
  // PDR calibration (epoch_factors.hpp), made causal
  PdrCalibrationMode cal;
  double block_s = 0.0;
  HeadingOffsetAccumulator heading_acc;
  HeadingOffsetPrior heading_prior;
  bool cal_started = false;        ///< the calibrated PDR factors have started
  PdrCalibrationBlocks cal_blocks;  ///< blocks created
  std::vector<std::uint8_t> has_pos, has_vel;
  std::vector<ClockSet> has_clk;
  std::vector<int> gnss_count, range_rates;
  std::vector<EpochSelection> sel;
  std::size_t held_from = kNoEpoch;  ///< first held epoch (kNoEpoch: nothing held)
};

/// The smoother of the options: incremental, or fixed-lag (`fl` set to it).
inline std::unique_ptr<IncrementalSmoother> make_smoother(const StreamingOptions& opt, FixedLagSmoother*& fl) {
  IncrementalSmootherSettings is = smoother_settings(opt);
  // PDR calibration: 0.5 % of the stride scale and 0.005 rad (0.3°) of the heading offset move a
  // 30 s block of walking (~40 m) by 0.2 m, below the position threshold.
  is.set_relinearize_threshold<StrideScale>(0.005 * opt.position_threshold_m / 0.5);
  is.set_relinearize_threshold<HeadingOffset>(0.005 * opt.position_threshold_m / 0.5);
  fl = nullptr;
  if (opt.smoother != SmootherKind::FixedLag) return std::make_unique<IncrementalSmoother>(is);
  FixedLagSmootherSettings fs;
  fs.incremental = is;
  fs.lag_s = opt.lag_s;
  auto p = std::make_unique<FixedLagSmoother>(fs);
  fl = p.get();
  return p;
}

/// The motion links of epoch t to epoch t − 1 (as the batch builder's, from the flags of t − 1).
struct StreamLinks {
  double dt = 0.0;
  bool prev_ok = false, clock = false, pdr = false, cv = false, doppler_velocity = false;
  bool motion() const { return pdr || cv || doppler_velocity; }
};

inline StreamLinks stream_links(const StreamState& st, std::size_t t) {
  const MethodInput& in = st.in;
  StreamLinks l;
  l.dt = t > 0 ? in.epochs[t].time - in.epochs[t - 1].time : 0.0;
  l.prev_ok = t > 0 && st.has_pos[t - 1] && l.dt > 0.0 && l.dt <= st.p.cfg.max_gap_s;
  l.clock = l.prev_ok && !in.clock_reset_at(t);
  l.pdr = st.p.mf.pdr && l.prev_ok && in.pdr[t].valid && (!st.cal.any() || st.cal_started);
  l.cv = st.p.mf.cv && l.prev_ok && st.has_vel[t - 1];
  l.doppler_velocity = st.p.doppler_between_positions && l.prev_ok && in.epochs[t - 1].has_velocity &&
                       in.epochs[t - 1].velocity_ecef_mps.allFinite();
  return l;
}

/// The previous epoch's estimate: from the values of this update (held epochs), else the smoother.
template <class K>
bool have_prev(const StreamState& st, const Values& nv, K key) {
  return nv.exists(key) || st.sm->exists(key);
}
template <class K>
auto prev_value(const StreamState& st, const Values& nv, K key) {
  return nv.exists(key) ? nv.get(key) : st.sm->estimate(key);
}

/// Epoch t's links and initial values.
struct StreamEpochStart {
  StreamLinks l;
  Eigen::Vector3d p0, v0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d pp = Eigen::Vector3d::Zero(), vp = Eigen::Vector3d::Zero();  ///< previous epoch's estimate
  double d0 = 0.0, dp = 0.0;
  std::array<double, gnss::kNumSystems> b0;
};

/// The mean pseudorange residual of constellation `s` at `p0` among the epoch's selected
/// measurements (0 without any).
inline double mean_clock_residual(const gnss::SppEpochResult& ep, const EpochSelection& sel, int s,
                                  const Eigen::Vector3d& p0) {
  double sum = 0.0;
  int cnt = 0;
  for (std::size_t k : sel.measurements) {
    const auto& m = ep.measurements[k];
    if (clock_index(m.sat.system) != s) continue;
    sum += m.corrected_pseudorange_m - (m.satellite.position_m - p0).norm();
    ++cnt;
  }
  return cnt ? sum / cnt : 0.0;
}

/// Initial values of epoch t: its single-point fix (or `seed`'s, for held epochs before it), else
/// the previous estimate propagated by the PDR displacement or the velocity; a clock without an
/// SPP value from the previous one plus the drift, else its mean pseudorange residual.
inline StreamEpochStart stream_epoch_start(const StreamState& st, std::size_t t, const Values& nv,
                                           const gnss::SppEpochResult* seed) {
  const MethodInput& in = st.in;
  const gnss::SppEpochResult& ep = in.epochs[t];
  StreamEpochStart s;
  s.l = stream_links(st, t);
  const bool prev_est = t > 0 && st.has_pos[t - 1] && have_prev(st, nv, position_key(t - 1));
  s.b0.fill(NAN);
  if (prev_est) {
    s.pp = prev_value(st, nv, position_key(t - 1));
    if (have_prev(st, nv, velocity_key(t - 1))) s.vp = prev_value(st, nv, velocity_key(t - 1));
    else if (s.l.doppler_velocity) s.vp = in.epochs[t - 1].velocity_ecef_mps;
    if (have_prev(st, nv, clock_drift_key(t - 1))) s.dp = prev_value(st, nv, clock_drift_key(t - 1))[0];
  }
  const gnss::SppEpochResult* fix = ep.has_position() ? &ep : (prev_est ? nullptr : seed);
  if (fix) {
    s.p0 = fix->position_ecef_m;
    s.b0 = fix->clock_bias_m;
    s.v0 = fix->has_velocity ? fix->velocity_ecef_mps : s.vp;
    s.d0 = std::isfinite(fix->clock_drift_mps) ? fix->clock_drift_mps : s.dp;
  } else {
    s.p0 = s.l.pdr ? Eigen::Vector3d(s.pp + (st.cal.any() ? calibrated_pdr_ecef(in.pdr[t], s.pp, 1.0, st.heading_prior.mean_rad)
                                                          : in.pdr[t].delta_ecef_m))
                   : Eigen::Vector3d(s.pp + s.vp * s.l.dt);
    s.v0 = s.vp;
    s.d0 = s.dp;
  }
  for (int c = 0; c < gnss::kNumSystems; ++c) {
    if (!st.has_clk[t][c] || std::isfinite(s.b0[c])) continue;
    if (prev_est && have_prev(st, nv, clock_bias_key(t - 1, c)))
      s.b0[c] = prev_value(st, nv, clock_bias_key(t - 1, c))[0] + s.d0 * s.l.dt;
    else
      s.b0[c] = mean_clock_residual(ep, st.sel[t], c, s.p0);
  }
  return s;
}

/// The calibrated PDR factor of epoch t (eq. (13) with the block's stride scale and heading
/// offset); a new block starts from the last one's estimate, tied to it when it is still there.
inline void add_stream_calibrated_pdr(StreamState& st, std::size_t t, const StreamEpochStart& s, Values& nv,
                                      FactorGraph& nf) {
  const MethodConfig& cfg = st.p.cfg;
  const PdrCalibrationBlocks::Use u = st.cal_blocks.use(st.in, t, st.block_s, cfg.max_gap_s);
  if (u.created) {
    const std::uint64_t prev = u.id - 1;
    const bool tie = u.tied && have_prev(st, nv, stride_scale_key(prev));
    const double s0 = tie ? prev_value(st, nv, stride_scale_key(prev))[0] : 1.0;
    const double o0 = tie ? prev_value(st, nv, heading_offset_key(prev))[0] : st.heading_prior.mean_rad;
    nv.insert(stride_scale_key(u.id), Eigen::Matrix<double, 1, 1>(s0));
    nv.insert(heading_offset_key(u.id), Eigen::Matrix<double, 1, 1>(o0));
    add_pdr_calibration_block(nf, u.id, tie ? &prev : nullptr, u.dt_s, st.cal, st.heading_prior, cfg);
  }
  const double o = prev_value(st, nv, heading_offset_key(u.id))[0];
  add_calibrated_pdr_factor(nf, t, u.id, st.in.pdr[t], s.pp, o, cfg);
  add_doppler_stride_scale_factor(nf, st.in, t, u.id, st.cal, cfg);
}

/// Variables and factors of epoch t into (nv, nf); `seed`: the epoch whose single-point fix starts
/// the held epochs before it (nullptr: none held).
inline void build_stream_epoch(StreamState& st, std::size_t t, Values& nv, FactorGraph& nf,
                               const gnss::SppEpochResult* seed) {
  const MethodInput& in = st.in;
  const FgoPlan& p = st.p;
  const MethodConfig& cfg = p.cfg;
  const StreamEpochStart s = stream_epoch_start(st, t, nv, seed);
  const StreamLinks& l = s.l;
  nv.insert(position_key(t), s.p0);
  if (st.has_vel[t]) nv.insert(velocity_key(t), s.v0);
  if (p.with_drift) nv.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(s.d0));
  for (int c = 0; c < gnss::kNumSystems; ++c)
    if (st.has_clk[t][c]) nv.insert(clock_bias_key(t, c), Eigen::Matrix<double, 1, 1>(s.b0[c]));
  const GnssFactorCounts c = add_gnss_factors(nf, t, in.epochs[t].measurements, st.sel[t], st.has_clk[t], st.has_vel[t], cfg, st.kernel);
  st.gnss_count[t] = c.pseudoranges;
  bool drift_touched = c.dopplers > 0 || !p.with_drift;  // [16] alone: no drift variable
  if (l.clock && p.clock_model) {
    add_clock_link(nf, t, l.dt, st.has_clk[t - 1], st.has_clk[t], cfg, in.clock_steering_step_m(t - 1, t));
    drift_touched = true;
  }
  if (l.prev_ok) {
    if (l.pdr && st.cal.any()) add_stream_calibrated_pdr(st, t, s, nv, nf);
    else if (l.pdr) add_pdr_factor(nf, t, in.pdr[t], cfg);
    if (l.doppler_velocity) add_doppler_velocity_factor(nf, t, l.dt, in.epochs[t - 1].velocity_ecef_mps, cfg, st.kernel);
    add_velocity_links(nf, t, l.dt, p.mf, st.has_vel[t] && st.has_vel[t - 1], st.range_rates[t - 1], st.range_rates[t],
                       s.p0, cfg);
    // causal: a carrier link joins epochs t − 1 and t and is judged from those two alone
    if (p.tdcp) add_tdcp_factors(nf, t, in, st.has_clk[t - 1], st.has_clk[t], cfg, st.kernel);
  }
  if (!drift_touched) add_drift_anchor(nf, t, s.d0);
}

}  // namespace canyon::methods::detail
