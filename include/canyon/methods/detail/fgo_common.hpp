// SPDX-License-Identifier: MIT
#pragma once
/// \file fgo_common.hpp
/// What the batch (methods/fgo.hpp) and the streaming (methods/streaming.hpp) factor-graph methods
/// share beyond the factors of epoch_factors.hpp: which variables and links a method's graph has,
/// the velocity links between consecutive epochs, the rows written from an estimate, the GNSS
/// residuals at a solution and the calibration blocks' estimates.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/solvers/marginals.hpp>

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

namespace detail {

/// The calibration σ scaled as the position covariances are (variance × `scale`).
inline void scale_calibration_sigmas(std::vector<PdrCalibrationSample>& cal, double scale) {
  const double k = std::sqrt(scale);
  for (PdrCalibrationSample& c : cal) c.stride_scale_sigma *= k, c.heading_offset_sigma_rad *= k;
}

/// One line of a run's summary: its variance factor and the scale its covariances got.
inline std::string covariance_note(const MethodResult& r) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "a-posteriori variance factor %.3g; reported covariances scaled by %.3g; residual autocorrelation "
                "%.3g at lag 1, positive to lag %d\n",
                r.variance_factor, r.covariance_scale, r.residual_correlation, r.residual_correlation_lags);
  return buf;
}

/// What a factor-graph method's graph holds: its factors (method.hpp), the configuration it runs
/// with (plain FGO may have its own kernel, fgo_kernel; the paper's FGO, ref. [16], uses Huber
/// k = 1) and the links between epochs.
struct FgoPlan {
  MethodFactors mf;
  MethodConfig cfg;
  bool doppler_between_positions = false;  ///< plain FGO as ref. [16]: no velocity, Doppler between positions
  bool clock_model = false;                ///< clock_model = drift
  bool with_drift = false;                 ///< a drift variable per epoch (Doppler factors or clock model)
  bool link_pos = false;                   ///< motion factors link consecutive positions
  bool link_vel = false;                   ///< CV or SMM links consecutive velocities
  bool tdcp = false;                       ///< TDCP factors between consecutive epochs (key tdcp)
};

/// The plan of `method`; throws canyon::Error for a method that is no factor graph (`not_fgo_note`
/// appended to the message) or that needs IMU data the input does not have.
inline FgoPlan fgo_plan(const MethodInput& in, Method method, const MethodConfig& config, const char* not_fgo_note = "") {
  FgoPlan p;
  p.mf = factors_of(method);
  p.cfg = method == Method::FGO ? config.for_plain_fgo() : config;
  p.doppler_between_positions = method == Method::FGO && p.cfg.fgo_doppler_between_positions();
  p.clock_model = p.cfg.clock_model_drift();
  // [16] alone has neither a drift variable nor a clock model
  p.with_drift = !p.doppler_between_positions || p.clock_model;
  if (!p.mf.fgo) throw Error(std::string("canyon: ") + method_name(method) + " is not a factor-graph method" + not_fgo_note);
  if (p.mf.pdr && !in.has_imu())
    throw Error(std::string("canyon: ") + method_name(method) + " needs IMU data (--imu or a log with accelerometer records)");
  p.link_pos = p.mf.pdr || p.mf.cv || p.doppler_between_positions;
  p.link_vel = p.mf.cv || p.mf.smm;
  p.tdcp = p.cfg.tdcp == "on" || (p.cfg.tdcp == "method" && p.mf.tdcp);
  return p;
}

/// The velocity links of epoch t to t − 1 when both have a velocity: the CV factor (eq. (15)) and
/// the SMM factor (eq. (18)); FGO-CV (CV without SMM) gets the SMM tie where either epoch has
/// fewer than 4 range rates, as its velocities have nothing else to fix them there. `rr_*`: the
/// epochs' range rates; `p_t`: the linearisation position of epoch t.
struct VelocityLinks {
  bool cv = false, smm = false;
};
inline VelocityLinks add_velocity_links(FactorGraph& g, std::uint64_t t, double dt, const MethodFactors& mf,
                                        bool both_have_velocity, int rr_prev, int rr_t, const Eigen::Vector3d& p_t,
                                        const MethodConfig& cfg) {
  VelocityLinks l;
  if (!both_have_velocity) return l;
  l.cv = mf.cv;
  l.smm = mf.smm || (mf.cv && (rr_t < 4 || rr_prev < 4));
  if (l.cv) add_cv_factor(g, t, dt, cfg);
  if (l.smm) add_smm_factor(g, t, dt, p_t, cfg);
  return l;
}

/// A solved row's satellites and status: ok with GNSS factors, motion_only without.
inline void set_solved_status(EpochSolution& s, int gnss_count) {
  s.num_sats = gnss_count;
  s.status = gnss_count > 0 ? SolutionStatus::Ok : SolutionStatus::MotionOnly;
}

/// The prepared measurement of epoch `t` that a GNSS factor was built from (epoch_factors.hpp copies
/// the corrected value into the factor unchanged, so equality identifies it); nullptr if none.
template <class MeasuredOf>
const gnss::PreparedMeasurement* factor_measurement(const MethodInput& in, std::uint64_t t, double measured,
                                                    MeasuredOf&& measured_of) {
  if (t >= in.epochs.size()) return nullptr;
  for (const auto& m : in.epochs[t].measurements)
    if (measured_of(m) == measured) return &m;
  return nullptr;
}

/// The residuals of the graph's GNSS factors at `values` (Fig. 14) appended to `out`; with `in` (the
/// input the graph was built from, position keys numbered by epoch) also as records naming the epoch
/// and satellite of each (a default SatId if no measurement of the epoch matches), else without records.
inline void append_gnss_residuals(const FactorGraph& graph, const Values& values, Residuals& out,
                                  const MethodInput* in = nullptr) {
  const auto add = [&](ResidualKind kind, RawKey position, double measured, double value) {
    const std::uint64_t t = raw_key_id(position);
    const gnss::PreparedMeasurement* m =
        in ? factor_measurement(*in, t, measured, [kind](const gnss::PreparedMeasurement& p) {
               return kind == ResidualKind::pseudorange ? p.corrected_pseudorange_m : p.corrected_range_rate_mps;
             })
           : nullptr;
    if (in && t < in->epochs.size()) out.add(kind, in->epochs[t].time, m ? m->sat : gnss::SatId{}, value);
    else (kind == ResidualKind::pseudorange ? out.pseudorange_m : out.doppler_mps).push_back(value);
  };
  if (const auto* pr = graph.factors<PseudorangeFactor>())
    for (std::size_t i = 0; i < pr->capacity(); ++i)
      if (pr->alive(i)) add(ResidualKind::pseudorange, (*pr)[i].keys()[0], (*pr)[i].measured(), (*pr)[i].error(values)[0]);
  if (const auto* dp = graph.factors<DopplerFactor>())
    for (std::size_t i = 0; i < dp->capacity(); ++i)
      if (dp->alive(i)) add(ResidualKind::doppler, (*dp)[i].keys()[0], (*dp)[i].measured(), (*dp)[i].error(values)[0]);
}

}  // namespace detail

}  // namespace canyon::methods
