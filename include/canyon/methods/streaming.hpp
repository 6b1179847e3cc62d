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
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <canyon/methods/fgo.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>

namespace canyon::methods {


struct StreamingResult {
  std::vector<EpochSolution> filtered;  ///< each epoch's solution right after its update
  MethodResult smoothed;                ///< the track after the last update (fixed-lag: as each epoch left the window)
  std::vector<double> update_us;        ///< wall time of each smoother update, µs
  double batch_max_difference_m = std::numeric_limits<double>::quiet_NaN();  ///< with check_batch
  std::size_t batch_iterations = 0;
  double batch_cost = std::numeric_limits<double>::quiet_NaN();     ///< final cost of the batch solve
  double smoother_cost = std::numeric_limits<double>::quiet_NaN();  ///< cost of the smoothed track
  /// Largest position change when batch LM starts from the smoothed track (0: it is a minimum).
  double polish_max_move_m = std::numeric_limits<double>::quiet_NaN();
  SmootherUpdateStats totals;  ///< summed over all updates
  int finish_rounds = 0;       ///< relinearisation rounds of the final finish()
};

namespace detail {

/// Horizontal 1-σ from an ECEF position covariance.
inline double horizontal_sigma(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov) {
  const Eigen::Matrix3d R = enu_rotation_at(p);
  const Eigen::Matrix3d C = R * cov * R.transpose();
  return std::sqrt(std::max(0.0, C(0, 0) + C(1, 1)));
}

}  // namespace detail

/// Runs an FGO-family method epoch by epoch. `on_filtered(k, solution)` is called after epoch k's
/// update (every input epoch, in order, with its status).
inline StreamingResult run_streaming(const MethodInput& in, Method method, const MethodConfig& config,
                                     const StreamingOptions& opt,
                                     const std::function<void(std::size_t, const EpochSolution&)>& on_filtered = {}) {
  using clock = std::chrono::steady_clock;
  const MethodFactors mf = factors_of(method);
  // as run_fgo (fgo.hpp): plain FGO's own kernel, [16]'s Doppler velocity between positions, clock model
  const MethodConfig cfg = method == Method::FGO ? config.for_plain_fgo() : config;
  const bool doppler_between_positions = method == Method::FGO && cfg.fgo_doppler_between_positions();
  const bool clock_model = cfg.clock_model_drift();
  const bool with_drift = !doppler_between_positions || clock_model;  // as fgo.hpp
  if (!mf.fgo) throw Error(std::string("canyon: ") + method_name(method) + " is not a factor-graph method; --stream runs FGO methods");
  if (mf.pdr && !in.has_imu())
    throw Error(std::string("canyon: ") + method_name(method) + " needs IMU data (--imu or a log with accelerometer records)");
  const std::size_t n = in.epochs.size();
  StreamingResult res;
  res.filtered.resize(n);
  res.smoothed.solutions.resize(n);
  for (std::size_t t = 0; t < n; ++t) res.filtered[t].time = res.smoothed.solutions[t].time = in.epochs[t].time;
  const auto t_start = clock::now();
  Values initial_all;  // with check_batch

  IncrementalSmootherSettings is = smoother_settings(opt);
  // PDR calibration: 0.5 % of the stride scale and 0.005 rad (0.3°) of the heading offset move a
  // 30 s block of walking (~40 m) by 0.2 m, below the position threshold.
  is.set_relinearize_threshold<StrideScale>(0.005 * opt.position_threshold_m / 0.5);
  is.set_relinearize_threshold<HeadingOffset>(0.005 * opt.position_threshold_m / 0.5);
  std::unique_ptr<IncrementalSmoother> sm;
  FixedLagSmoother* fl = nullptr;
  if (opt.smoother == SmootherKind::FixedLag) {
    FixedLagSmootherSettings fs;
    fs.incremental = is;
    fs.lag_s = opt.lag_s;
    auto p = std::make_unique<FixedLagSmoother>(fs);
    fl = p.get();
    sm = std::move(p);
  } else {
    sm = std::make_unique<IncrementalSmoother>(is);
  }

  const RobustKernel kernel = cfg.robust_kernel();
  // PDR calibration (epoch_factors.hpp), made causal: the heading offset's prior of device-relative
  // headings comes from the epochs seen so far, and their calibrated PDR factors start once it is
  // known (HeadingOffsetAccumulator: 5 consistent moving epochs, or the end of its window). The
  // fixed-lag smoother estimates it only with a window of at least two blocks (a block is still in
  // the window when the next is tied to it); with a shorter one it has the paper's fixed factor, and
  // refuses device-relative headings.
  if (mf.pdr) require_geographic_pdr(method, in, cfg);
  const bool cal_window = !fl || opt.lag_s >= 2.0 * cfg.pdr_calibration_block_s;
  if (mf.pdr && !cal_window && in.has_imu() && in.pdr_device_heading)
    throw Error("canyon: " + std::string(method_name(method)) + ": the PDR headings are relative to the device and need the "
                "heading offset, which the fixed-lag smoother estimates only with a window of at least two calibration "
                "blocks (--lag >= " + MethodConfig::format_double(2.0 * cfg.pdr_calibration_block_s) +
                " s with pdr_calibration_block_s = " + MethodConfig::format_double(cfg.pdr_calibration_block_s) +
                "; the window is " + MethodConfig::format_double(opt.lag_s) + " s)");
  const PdrCalibrationMode cal = mf.pdr && cal_window ? pdr_calibration_mode(cfg) : PdrCalibrationMode{};
  const double block_s = cfg.pdr_calibration_block_s;
  HeadingOffsetAccumulator heading_acc;
  HeadingOffsetPrior heading_prior = heading_offset_prior(MethodInput{}, cfg);  // geographic headings
  bool cal_started = cal.any() && !(cal.heading && in.pdr_device_heading);
  PdrCalibrationBlocks cal_blocks;                         // blocks created
  std::map<std::uint64_t, PdrCalibrationSample> cal_left;  // fixed-lag: blocks as they left the window
  IntegrityChecker filtered_check(cfg, IntegrityMeasurements::Selected);  // each filtered row as it comes out
  const bool link_pos = mf.pdr || mf.cv || doppler_between_positions;
  const bool link_vel = mf.cv || mf.smm;
  std::vector<std::uint8_t> has_pos(n, 0), has_vel(n, 0);
  std::vector<ClockSet> has_clk(n);
  for (auto& c : has_clk) c.fill(0);
  std::vector<int> gnss_count(n, 0), range_rates(n, 0);
  // fixed-lag: the smoothed solution of an epoch is its estimate when it leaves the window
  if (fl)
    fl->set_marginalization_callback([&](const Values& left) {
      for (const Slot& s : left.slots()) {
        if (!s.alive || raw_key_kind(s.key) != raw_key_kind(position_key(0).raw())) continue;
        const std::size_t t = raw_key_id(s.key);
        EpochSolution& e = res.smoothed.solutions[t];
        e.position_ecef_m = Eigen::Map<const Eigen::Vector3d>(left.data() + s.offset);
        if (left.exists(velocity_key(t))) e.velocity_ecef_mps = left.get(velocity_key(t));
        e.sigma_h_m = detail::horizontal_sigma(e.position_ecef_m, fl->marginal_covariance(position_key(t)));
      }
      for (const Slot& s : left.slots()) {
        if (!s.alive || raw_key_kind(s.key) != raw_key_kind(stride_scale_key(0).raw())) continue;
        const std::uint64_t b = raw_key_id(s.key);
        PdrCalibrationSample& c = cal_left[b];
        c.stride_scale = left.get(stride_scale_key(b))[0];
        if (cal.scale) c.stride_scale_sigma = std::sqrt(fl->marginal_covariance(stride_scale_key(b))(0, 0));
        if (left.exists(heading_offset_key(b))) {
          c.heading_offset_rad = wrap_angle_rad(left.get(heading_offset_key(b))[0]);
          if (cal.heading) c.heading_offset_sigma_rad = std::sqrt(fl->marginal_covariance(heading_offset_key(b))(0, 0));
        }
      }
    });

  // Epochs at the start of a segment before its first single-point fix (FGO-PDR*/FGO-*CV*: linked
  // by motion factors to what follows) are held: they enter the smoother together with that fix,
  // in one update, started from its values as the batch builder back-fills them (fgo.hpp). Their
  // filtered rows stay no_solution (a filter cannot know them yet); the smoothed track has them.
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t held_from = kNone;  // first held epoch, kNone: nothing held
  const char* const kHeldDetail = "held until the first single-point fix of its segment (the smoothed track has it)";
  auto release_held = [&](std::size_t end, const std::string& why) {  // the held epochs [held_from, end) get no position
    for (std::size_t j = held_from; j < end; ++j) {
      has_pos[j] = 0;
      res.smoothed.solutions[j].status = SolutionStatus::NoSolution;
      res.smoothed.solutions[j].detail = why;
    }
    held_from = kNone;
  };
  // The motion links of epoch t to epoch t − 1 (as the batch builder's, from the flags of t − 1).
  struct Links {
    double dt = 0.0;
    bool prev_ok = false, clock = false, pdr = false, cv = false, doppler_velocity = false;
    bool motion() const { return pdr || cv || doppler_velocity; }
  };
  auto links_of = [&](std::size_t t) {
    Links l;
    l.dt = t > 0 ? in.epochs[t].time - in.epochs[t - 1].time : 0.0;
    l.prev_ok = t > 0 && has_pos[t - 1] && l.dt > 0.0 && l.dt <= cfg.max_gap_s;
    l.clock = l.prev_ok && !in.clock_reset_at(t);
    l.pdr = mf.pdr && l.prev_ok && in.pdr[t].valid && (!cal.any() || cal_started);
    l.cv = mf.cv && l.prev_ok && has_vel[t - 1];
    l.doppler_velocity = doppler_between_positions && l.prev_ok && in.epochs[t - 1].has_velocity &&
                         in.epochs[t - 1].velocity_ecef_mps.allFinite();
    return l;
  };
  // The previous epoch's estimate: from the values of this update (held epochs), else the smoother.
  auto have_prev = [&](const Values& nv, auto key) { return nv.exists(key) || sm->exists(key); };
  auto prev_value = [&](const Values& nv, auto key) { return nv.exists(key) ? nv.get(key) : sm->estimate(key); };
  std::vector<EpochSelection> sel(n);

  // Variables and factors of epoch t into (nv, nf); `seed`: the epoch whose single-point fix starts
  // the held epochs before it (nullptr: none held).
  auto build_epoch = [&](std::size_t t, Values& nv, FactorGraph& nf, const gnss::SppEpochResult* seed) {
    const gnss::SppEpochResult& ep = in.epochs[t];
    const Links l = links_of(t);
    const bool prev_est = t > 0 && has_pos[t - 1] && have_prev(nv, position_key(t - 1));
    Eigen::Vector3d p0, v0 = Eigen::Vector3d::Zero(), pp = Eigen::Vector3d::Zero(), vp = Eigen::Vector3d::Zero();
    double d0 = 0.0, dp = 0.0;
    std::array<double, gnss::kNumSystems> b0;
    b0.fill(NAN);
    if (prev_est) {
      pp = prev_value(nv, position_key(t - 1));
      if (have_prev(nv, velocity_key(t - 1))) vp = prev_value(nv, velocity_key(t - 1));
      else if (l.doppler_velocity) vp = in.epochs[t - 1].velocity_ecef_mps;
      if (have_prev(nv, clock_drift_key(t - 1))) dp = prev_value(nv, clock_drift_key(t - 1))[0];
    }
    const gnss::SppEpochResult* fix = ep.has_position() ? &ep : (prev_est ? nullptr : seed);
    if (fix) {
      p0 = fix->position_ecef_m;
      b0 = fix->clock_bias_m;
      v0 = fix->has_velocity ? fix->velocity_ecef_mps : vp;
      d0 = std::isfinite(fix->clock_drift_mps) ? fix->clock_drift_mps : dp;
    } else {
      p0 = l.pdr ? Eigen::Vector3d(pp + (cal.any() ? calibrated_pdr_ecef(in.pdr[t], pp, 1.0, heading_prior.mean_rad)
                                                   : in.pdr[t].delta_ecef_m))
                 : Eigen::Vector3d(pp + vp * l.dt);
      v0 = vp;
      d0 = dp;
    }
    for (int s = 0; s < gnss::kNumSystems; ++s) {
      if (!has_clk[t][s] || std::isfinite(b0[s])) continue;
      if (prev_est && have_prev(nv, clock_bias_key(t - 1, s))) {
        b0[s] = prev_value(nv, clock_bias_key(t - 1, s))[0] + d0 * l.dt;
      } else {  // the mean pseudorange residual of that constellation at p0
        double sum = 0.0;
        int cnt = 0;
        for (std::size_t k : sel[t].measurements) {
          const auto& m = ep.measurements[k];
          if (detail::clock_index(m.sat.system) != s) continue;
          sum += m.corrected_pseudorange_m - (m.satellite.position_m - p0).norm();
          ++cnt;
        }
        b0[s] = cnt ? sum / cnt : 0.0;
      }
    }
    nv.insert(position_key(t), p0);
    if (has_vel[t]) nv.insert(velocity_key(t), v0);
    if (with_drift) nv.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(d0));
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (has_clk[t][s]) nv.insert(clock_bias_key(t, s), Eigen::Matrix<double, 1, 1>(b0[s]));
    const GnssFactorCounts c = add_gnss_factors(nf, t, ep.measurements, sel[t], has_clk[t], has_vel[t], cfg, kernel);
    gnss_count[t] = c.pseudoranges;
    bool drift_touched = c.dopplers > 0 || !with_drift;  // [16] alone: no drift variable
    if (l.clock && clock_model) {
      add_clock_link(nf, t, l.dt, has_clk[t - 1], has_clk[t], cfg, in.clock_steering_step_m(t - 1, t));
      drift_touched = true;
    }
    if (l.prev_ok) {
      if (l.pdr && cal.any()) {
        const PdrCalibrationBlocks::Use u = cal_blocks.use(in, t, block_s, cfg.max_gap_s);
        if (u.created) {
          // a new block starts from the last one's estimate, tied to it when it is still there
          const std::uint64_t prev = u.id - 1;
          const bool tie = u.tied && have_prev(nv, stride_scale_key(prev));
          const double s0 = tie ? prev_value(nv, stride_scale_key(prev))[0] : 1.0;
          const double o0 = tie ? prev_value(nv, heading_offset_key(prev))[0] : heading_prior.mean_rad;
          nv.insert(stride_scale_key(u.id), Eigen::Matrix<double, 1, 1>(s0));
          nv.insert(heading_offset_key(u.id), Eigen::Matrix<double, 1, 1>(o0));
          add_pdr_calibration_block(nf, u.id, tie ? &prev : nullptr, u.dt_s, cal, heading_prior, cfg);
        }
        const double o = prev_value(nv, heading_offset_key(u.id))[0];
        add_calibrated_pdr_factor(nf, t, u.id, in.pdr[t], pp, o, cfg);
      } else if (l.pdr) {
        add_pdr_factor(nf, t, in.pdr[t], cfg);
      }
      if (l.doppler_velocity) add_doppler_velocity_factor(nf, t, l.dt, in.epochs[t - 1].velocity_ecef_mps, cfg, kernel);
      if (mf.cv && has_vel[t] && has_vel[t - 1]) add_cv_factor(nf, t, l.dt, cfg);
      // as fgo.hpp: CV alone leaves the velocity of an epoch with < 4 range rates (either side) free
      const bool smm_tie = mf.cv && !mf.smm && (range_rates[t] < 4 || range_rates[t - 1] < 4);
      if ((mf.smm || smm_tie) && has_vel[t] && has_vel[t - 1]) add_smm_factor(nf, t, l.dt, p0, cfg);
    }
    if (!drift_touched) add_drift_anchor(nf, t, d0);
  };

  for (std::size_t t = 0; t < n; ++t) {
    has_clk[t].fill(0);
    const gnss::SppEpochResult& ep = in.epochs[t];
    EpochSolution& out = res.filtered[t];
    // usable measurements (epoch_factors.hpp, as the batch builder)
    sel[t] = select_measurements(ep.measurements, cfg);
    range_rates[t] = sel[t].range_rates;
    if (cal.any() && !cal_started && in.has_imu()) {
      heading_acc.add(in, t, cfg);
      const HeadingOffsetPrior p = heading_acc.prior();
      if ((p.samples >= 5 && p.resultant >= 0.3) || heading_acc.window_done()) heading_prior = p, cal_started = true;
    }
    const bool own = sel[t].own_fix();
    Links l = links_of(t);
    if (held_from != kNone && !l.motion()) {  // the held run ends without a fix
      release_held(t, "segment without a single-point fix");
      l = links_of(t);
    }
    has_pos[t] = own || (link_pos && l.motion());
    // a segment's first epoch that has no single-point fix to start from is held (see above)
    const bool starts_held = held_from == kNone && link_pos && !ep.has_position() &&
                             !(l.prev_ok && sm->exists(position_key(t - 1)));
    if (starts_held) has_pos[t] = 1;
    if (!has_pos[t]) {
      out.status = SolutionStatus::NoSolution;
      out.detail = sel[t].measurements.empty() ? "no usable measurements and no motion factor to the previous epoch"
                                : "too few measurements for this method and no motion factor to the previous epoch";
      res.smoothed.solutions[t].status = SolutionStatus::NoSolution;
      res.smoothed.solutions[t].detail = out.detail;
      if (on_filtered) on_filtered(t, out);
      continue;
    }
    has_vel[t] = !doppler_between_positions &&
                 (sel[t].range_rates >= 4 || (link_vel && ((l.prev_ok && has_vel[t - 1]) || starts_held)));
    for (int s = 0; s < gnss::kNumSystems; ++s)
      has_clk[t][s] = sel[t].per_clock[s] > 0 || (link_pos && clock_model && l.clock && has_clk[t - 1][s]);
    if (starts_held) held_from = t;
    const bool prev_est = l.prev_ok && (held_from != kNone || sm->exists(position_key(t - 1)));
    if (!ep.has_position() && !prev_est && held_from == kNone) {
      // own measurements but no single-point fix and nothing before it (plain FGO): report
      has_pos[t] = 0;
      out.status = SolutionStatus::NoSolution;
      out.detail = "no single-point fix to start from";
      res.smoothed.solutions[t] = out;
      if (on_filtered) on_filtered(t, out);
      continue;
    }
    if (held_from != kNone && !ep.has_position()) {
      out.status = SolutionStatus::NoSolution;
      out.detail = kHeldDetail;
      if (on_filtered) on_filtered(t, out);
      continue;
    }

    // ---- variables and factors of epoch t (and of the held epochs before it) ----
    Values nv;
    FactorGraph nf;
    const std::size_t first = held_from != kNone ? held_from : t;
    const PdrCalibrationBlocks::Mark cal_mark = cal_blocks.mark();  // to undo this update's blocks
    for (std::size_t j = first; j <= t; ++j) build_epoch(j, nv, nf, held_from != kNone ? &ep : nullptr);
    held_from = kNone;

    // ---- update ----
    const auto t0 = clock::now();
    try {
      const SmootherUpdateStats st = sm->update(std::move(nf), nv, ep.time - in.epochs.front().time);
      res.totals.variables_added += st.variables_added;
      res.totals.factors_added += st.factors_added;
      res.totals.variables_relinearized += st.variables_relinearized;
      res.totals.factors_relinearized += st.factors_relinearized;
      res.totals.rows_refactored += st.rows_refactored;
      res.totals.nodes_back_substituted += st.nodes_back_substituted;
      res.totals.variables_marginalized += st.variables_marginalized;
    } catch (const IndeterminateSystemError& e) {
      // the smoother is unchanged; this epoch (and the held ones) have no solution
      res.update_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count());
      out.status = SolutionStatus::NoSolution;
      out.detail = std::string("not determined by the graph: ") + e.what();
      cal_blocks.truncate(cal_mark);
      held_from = first;
      release_held(t + 1, out.detail);
      if (on_filtered) on_filtered(t, out);
      continue;
    }
    res.update_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count());
    if (opt.check_batch && !fl)
      for (const Slot& sl : nv.slots()) initial_all.insert_raw(sl.key, sl.dim, nv.data() + sl.offset);
    out.position_ecef_m = sm->estimate(position_key(t));
    if (has_vel[t]) out.velocity_ecef_mps = sm->estimate(velocity_key(t));
    out.num_sats = gnss_count[t];
    out.status = gnss_count[t] > 0 ? SolutionStatus::Ok : SolutionStatus::MotionOnly;
    out.sigma_h_m = detail::horizontal_sigma(out.position_ecef_m, sm->marginal_covariance(position_key(t)));
    filtered_check.check(out, &ep);
    if (on_filtered) on_filtered(t, out);
  }

  if (held_from != kNone) release_held(n, "segment without a single-point fix");

  // ---- the smoothed track ----
  if (sm->num_variables() > 0) res.finish_rounds = sm->finish(opt.finish_max_rounds, opt.finish_threshold_factor);
  const Values est = sm->num_variables() > 0 ? sm->estimate() : Values();
  std::unique_ptr<Marginals> marg;
  if (!fl && !est.empty()) {
    try {
      marg = std::make_unique<Marginals>(sm->factors(), est);
    } catch (const Error&) {
      marg.reset();
    }
  }
  for (std::size_t t = 0; t < n; ++t) {
    EpochSolution& s = res.smoothed.solutions[t];
    if (!has_pos[t]) {
      s.status = SolutionStatus::NoSolution;
      if (s.detail.empty()) s.detail = res.filtered[t].detail;
      continue;
    }
    s.num_sats = gnss_count[t];
    s.status = gnss_count[t] > 0 ? SolutionStatus::Ok : SolutionStatus::MotionOnly;
    if (est.exists(position_key(t))) {
      s.position_ecef_m = est.get(position_key(t));
      if (est.exists(velocity_key(t))) s.velocity_ecef_mps = est.get(velocity_key(t));
      if (marg) s.sigma_h_m = detail::horizontal_sigma(s.position_ecef_m, marg->covariance(position_key(t)));
      else if (fl) s.sigma_h_m = detail::horizontal_sigma(s.position_ecef_m, fl->marginal_covariance(position_key(t)));
    }
  }
  // the calibration blocks: the final estimates, or (fixed-lag) those they left the window with
  res.smoothed.pdr_calibration = pdr_calibration_samples(in, block_s, cal, cal_blocks, est, marg.get());
  for (std::uint64_t b = 0; b < res.smoothed.pdr_calibration.size(); ++b) {
    PdrCalibrationSample& c = res.smoothed.pdr_calibration[b];
    if (const auto it = cal_left.find(b); it != cal_left.end() && !est.exists(stride_scale_key(b))) {
      c.stride_scale = it->second.stride_scale, c.stride_scale_sigma = it->second.stride_scale_sigma;
      c.heading_offset_rad = it->second.heading_offset_rad, c.heading_offset_sigma_rad = it->second.heading_offset_sigma_rad;
    } else if (fl && est.exists(stride_scale_key(b))) {
      if (cal.scale) c.stride_scale_sigma = std::sqrt(std::max(0.0, fl->marginal_covariance(stride_scale_key(b))(0, 0)));
      if (cal.heading)
        c.heading_offset_sigma_rad = std::sqrt(std::max(0.0, fl->marginal_covariance(heading_offset_key(b))(0, 0)));
    }
  }
  check_integrity(res.smoothed, in, cfg, IntegrityMeasurements::Selected);
  // residuals of the GNSS factors at the smoothed solution (incremental: the whole graph)
  if (!fl && !est.empty()) {
    if (const auto* pr = sm->factors().factors<PseudorangeFactor>())
      for (std::size_t i = 0; i < pr->capacity(); ++i)
        if (pr->alive(i)) res.smoothed.residuals.pseudorange_m.push_back((*pr)[i].error(est)[0]);
    if (const auto* dp = sm->factors().factors<DopplerFactor>())
      for (std::size_t i = 0; i < dp->capacity(); ++i)
        if (dp->alive(i)) res.smoothed.residuals.doppler_mps.push_back((*dp)[i].error(est)[0]);
  }
  res.smoothed.solve_s = std::chrono::duration<double>(clock::now() - t_start).count();
  if (opt.check_batch && !fl && !est.empty()) {
    // run to convergence in position (flat directions of weakly observed epochs converge slowly)
    OptimizerSettings os;
    os.max_iterations = 500;
    os.relative_cost_tolerance = 1e-16;
    os.step_tolerance = 0.0;  // relative to the whole state's norm it would stop a long track early
    const OptimizerSummary sum = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(sm->factors(), initial_all);
    res.batch_iterations = sum.iterations.size();
    double worst = 0.0;
    for (std::size_t t = 0; t < n; ++t)
      if (est.exists(position_key(t)))
        worst = std::max(worst, (est.get(position_key(t)) - initial_all.get(position_key(t))).norm());
    res.batch_max_difference_m = worst;
    res.batch_cost = sum.final_cost;
    Values polished = est;
    const OptimizerSummary ps = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(sm->factors(), polished);
    res.smoother_cost = ps.initial_cost;
    double move = 0.0;
    for (std::size_t t = 0; t < n; ++t)
      if (est.exists(position_key(t)))
        move = std::max(move, (est.get(position_key(t)) - polished.get(position_key(t))).norm());
    res.polish_max_move_m = move;
  }
  return res;
}

/// Median, 95th percentile and maximum of a list of times: "median=… p95=… max=…".
inline std::string update_time_summary(std::vector<double> us) {
  if (us.empty()) return "median=- p95=- max=-";
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[std::min(us.size() - 1, static_cast<std::size_t>(p * (us.size() - 1) + 0.5))]; };
  char buf[128];
  std::snprintf(buf, sizeof buf, "median=%.1f p95=%.1f max=%.1f", q(0.5), q(0.95), us.back());
  return buf;
}

}  // namespace canyon::methods
