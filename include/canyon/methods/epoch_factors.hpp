// SPDX-License-Identifier: MIT
#pragma once
/// \file epoch_factors.hpp
/// The factors of one epoch t and of its link to epoch t − 1, written once for the two builders of
/// the factor-graph methods: the batch one (fgo.hpp, the whole log at once) and the streaming one
/// (streaming.hpp, an epoch per smoother update). The builders decide which variables exist (batch
/// looks at the whole segment, streaming only backwards); what a factor is, its σ and its kernel
/// are decided here, so that the two cannot drift apart.
///
///  - measurement selection and σ: gnss_models.hpp (pseudorange_selected, range_rate_selected,
///    pseudorange_sigma_m, range_rate_sigma_mps), as the EKF-PDR baseline uses them;
///  - pseudorange (eqs. (3)-(4)) and Doppler (eqs. (5)-(7)) factors, with the robust kernel canyon adds (eq. (19) has none);
///  - receiver clock model (clock_model = drift; eq. (19) has none): bias integrates the drift, drift
///    a random walk (σ × √dt);
///  - plain FGO as ref. [16] (fgo_doppler = velocity_between_positions): the Doppler velocity between
///    consecutive positions;
///  - PDR relative motion (eq. (13)), fixed or with the stride scale and heading offset estimated
///    in the graph (the PDR calibration section below), constant velocity (eq. (15)), smoothness-driven motion
///    model (eq. (18), σ horizontal / vertical in the local ENU frame).

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

namespace detail {

inline Eigen::Matrix3d enu_rotation_at(const Eigen::Vector3d& ecef) {
  const gnss::Geodetic g = gnss::ecef_to_geodetic(ecef);
  return gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
}

}  // namespace detail

/// Which receiver clocks (one per clock_index) an epoch has.
using ClockSet = std::array<std::uint8_t, gnss::kNumSystems>;

/// The measurements of one epoch a method uses (pseudorange_selected at the front end's elevation),
/// with their count per receiver clock and the number that also have a usable range rate.
struct EpochSelection {
  std::vector<std::size_t> measurements;  ///< indices into the epoch's prepared measurements
  std::array<int, gnss::kNumSystems> per_clock{};
  int range_rates = 0;
  /// Constellations seen (receiver clocks to estimate).
  int clocks() const {
    int n = 0;
    for (int c : per_clock) n += c > 0;
    return n;
  }
  /// Enough pseudoranges for a position fix of the epoch's own: 3 + one per clock.
  bool own_fix() const {
    const int nc = clocks();
    return static_cast<int>(measurements.size()) >= 3 + (nc > 1 ? nc : 1);
  }
};

inline EpochSelection select_measurements(const std::vector<gnss::PreparedMeasurement>& ms, const MethodConfig& cfg) {
  EpochSelection sel;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < ms.size(); ++k)
    if (pseudorange_selected(ms[k], cfg, nan)) {
      sel.measurements.push_back(k);
      ++sel.per_clock[detail::clock_index(ms[k].sat.system)];
      if (range_rate_selected(ms[k], cfg, nan)) ++sel.range_rates;
    }
  return sel;
}

/// What add_gnss_factors added.
struct GnssFactorCounts {
  int pseudoranges = 0;
  int dopplers = 0;
};

/// Pseudorange factors (eqs. (3)-(4)) of epoch t for the selected measurements whose receiver clock
/// exists, and, when the epoch has a velocity, their Doppler factors (eqs. (5)-(7)).
inline GnssFactorCounts add_gnss_factors(FactorGraph& g, std::uint64_t t, const std::vector<gnss::PreparedMeasurement>& ms,
                                         const EpochSelection& sel, const ClockSet& clocks, bool with_velocity,
                                         const MethodConfig& cfg, const RobustKernel& kernel) {
  GnssFactorCounts n;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k : sel.measurements) {
    const gnss::PreparedMeasurement& m = ms[k];
    const int s = detail::clock_index(m.sat.system);
    if (!clocks[s]) continue;
    g.add(PseudorangeFactor(position_key(t), clock_bias_key(t, s), m.corrected_pseudorange_m, m.satellite.position_m,
                            m.sat.system, pseudorange_sigma_m(m, cfg), kernel));
    ++n.pseudoranges;
    if (with_velocity && range_rate_selected(m, cfg, nan)) {
      g.add(DopplerFactor(position_key(t), velocity_key(t), clock_drift_key(t), m.corrected_range_rate_mps,
                          m.satellite.position_m, m.satellite.velocity_mps, m.sat.system, range_rate_sigma_mps(m, cfg),
                          kernel));
      ++n.dopplers;
    }
  }
  return n;
}

/// The receiver clock model from t − 1 to t (dt seconds): the bias of each clock present at both
/// epochs integrates the drift, less the receiver's own steering of its clock between them
/// (`steering_step_m`, MethodInput::clock_steering_step_m), the drift is a random walk. Returns the
/// number of bias factors.
inline int add_clock_link(FactorGraph& g, std::uint64_t t, double dt, const ClockSet& before, const ClockSet& now,
                          const MethodConfig& cfg, double steering_step_m = 0.0) {
  int n = 0;
  for (int s = 0; s < gnss::kNumSystems; ++s)
    if (before[s] && now[s]) {
      g.add(ClockBiasFactor(clock_bias_key(t - 1, s), clock_bias_key(t, s), clock_drift_key(t - 1), clock_drift_key(t), dt,
                            cfg.clock_bias_sigma_m * std::sqrt(dt), {}, steering_step_m));
      ++n;
    }
  g.add(BetweenFactor<ClockDrift>(clock_drift_key(t - 1), clock_drift_key(t), Eigen::Matrix<double, 1, 1>(0.0),
                                  NoiseModel<1>::isotropic(cfg.clock_drift_sigma_mps * std::sqrt(dt))));
  return n;
}

/// Plain FGO as the paper's ref. [16]: the Doppler velocity of epoch t − 1 (its single-point
/// velocity solution) between Position(t − 1) and Position(t), σ fgo_doppler_velocity_sigma_mps per
/// axis, with the given kernel ([16]: Huber k = 1).
inline void add_doppler_velocity_factor(FactorGraph& g, std::uint64_t t, double dt, const Eigen::Vector3d& v_doppler,
                                        const MethodConfig& cfg, const RobustKernel& kernel) {
  g.add(DopplerVelocityFactor(position_key(t - 1), position_key(t), v_doppler, dt,
                              NoiseModel<3>::isotropic(cfg.fgo_doppler_velocity_sigma_mps), kernel));
}

/// PDR relative-motion factor (eq. (13)) from Position(t − 1) to Position(t): the pipeline's own
/// covariance, or the paper's isotropic σ² (pdr_sigma2_m2).
inline void add_pdr_factor(FactorGraph& g, std::uint64_t t, const PdrDisplacement& pdr, const MethodConfig& cfg) {
  const auto noise = cfg.pdr_use_pipeline_covariance
                         ? NoiseModel<3>::covariance(pdr.covariance_m2 + 1e-6 * Eigen::Matrix3d::Identity())
                         : NoiseModel<3>::isotropic(std::sqrt(cfg.pdr_sigma2_m2));
  g.add(PdrFactor(position_key(t - 1), position_key(t), pdr.delta_ecef_m, noise));
}

// ---- PDR calibration in the graph (factors/pdr_calibration_factor.hpp) ----
//
// One StrideScale and one HeadingOffset per block of pdr_calibration_block_s seconds (a block holds
// the PDR factors of the epochs whose time since the first epoch falls in [b·B, (b+1)·B)): the
// calibration drifts over minutes (grip, gyroscope bias, pace), not from one epoch to the next, so
// a variable per epoch would add two unknowns per epoch that the data cannot tell apart, and a
// block keeps the graph sparse (two variables and two random-walk factors per block). Consecutive
// blocks (PdrCalibrationBlocks: not across a gap longer than max_gap_s) are tied by random walks, σ = σ_walk · √(Δt between the blocks' starts), the
// heading's σ_walk larger for device-relative headings (gyroscope drift) than geographic ones; the
// first block (and the first after a gap) has the priors: stride scale 1 ± pdr_scale_prior_sigma, heading offset from
// heading_offset_prior. A quantity the mode does not estimate is held at its neutral value (scale
// 1, offset 0) by a prior of σ kFixedCalibrationSigma in every block.

/// Which calibration quantities pdr_calibration asks for.
struct PdrCalibrationMode {
  bool scale = false;
  bool heading = false;
  bool any() const { return scale || heading; }
};

inline PdrCalibrationMode pdr_calibration_mode(const MethodConfig& cfg) {
  const std::string& m = cfg.pdr_calibration;
  if (m == "none") return {};
  if (m == "scale") return {true, false};
  if (m == "heading") return {false, true};
  if (m == "scale_heading") return {true, true};
  throw Error("canyon: pdr_calibration '" + m + "' is not one of none, scale, heading, scale_heading");
}

/// σ of the prior that holds a calibration quantity the mode does not estimate (scale 1, offset 0).
inline constexpr double kFixedCalibrationSigma = 1e-6;

/// Why `method` must not run on `in`, empty when it may: a method that would use device-relative
/// PDR headings (MethodInput::pdr_device_heading) as geographic directions. Only the heading offset
/// estimated in an FGO-PDR graph (pdr_calibration scale_heading or heading) turns them into courses;
/// EKF-PDR and the PDR baseline have no such offset.
inline std::string pdr_heading_refusal(Method m, const MethodInput& in, const MethodConfig& cfg) {
  if (!in.has_imu() || !in.pdr_device_heading || !needs_imu(m)) return {};
  const std::string name = method_name(m);
  if (factors_of(m).fgo) {
    if (pdr_calibration_mode(cfg).heading) return {};
    return "canyon: " + name +
           ": the PDR headings are relative to the device (no magnetometer), so their directions are not "
           "geographic; estimate the heading offset in the graph (--set pdr_calibration=scale_heading or "
           "heading) or give an IMU with a magnetometer (pdr_calibration is '" + cfg.pdr_calibration + "')";
  }
  return "canyon: " + name +
         ": the PDR headings are relative to the device (no magnetometer) and " + name +
         " would take them as geographic directions; give an IMU with a magnetometer, or use an FGO-PDR method, "
         "which estimates the heading offset (pdr_calibration=scale_heading)";
}

/// Throws pdr_heading_refusal's reason, if any.
inline void require_geographic_pdr(Method m, const MethodInput& in, const MethodConfig& cfg) {
  if (std::string why = pdr_heading_refusal(m, in, cfg); !why.empty()) throw Error(why);
}

/// The ENU displacement of a PDR interval, its covariance and the ENU-to-ECEF rotation (eq. (11)):
/// those of the PdrDisplacement, or, when only its ECEF members are set, derived from them at `near`.
struct PdrEnu {
  Eigen::Vector3d delta_m;
  Eigen::Matrix3d covariance_m2;
  Eigen::Matrix3d enu_to_ecef;
};
inline PdrEnu pdr_enu(const PdrDisplacement& d, const Eigen::Vector3d& near) {
  if (d.delta_enu_m.allFinite() && d.enu_to_ecef.allFinite())
    return {d.delta_enu_m, d.covariance_enu_m2.allFinite() ? d.covariance_enu_m2 : Eigen::Matrix3d(d.enu_to_ecef.transpose() * d.covariance_m2 * d.enu_to_ecef),
            d.enu_to_ecef};
  const Eigen::Matrix3d r = detail::enu_rotation_at(near);
  return {r * d.delta_ecef_m, r * d.covariance_m2 * r.transpose(), r.transpose()};
}

/// s · Rᵀ · R_U(ψ) · d: the calibrated displacement in ECEF (initial values of motion-only epochs).
inline Eigen::Vector3d calibrated_pdr_ecef(const PdrDisplacement& d, const Eigen::Vector3d& near, double scale,
                                           double offset_rad) {
  const PdrEnu e = pdr_enu(d, near);
  return scale * (e.enu_to_ecef * (heading_rotation(offset_rad) * e.delta_m));
}

/// The prior of the first block's heading offset.
struct HeadingOffsetPrior {
  double mean_rad = 0.0;
  double sigma_rad = gnss::kPi;
  int samples = 0;         ///< epochs of the circular mean (0: not from GNSS)
  bool device = true;      ///< headings relative to the device (else geographic)
  double resultant = NAN;  ///< their mean resultant length
};

/// The heading offset's prior. Geographic headings (magnetometer): 0 ± pdr_heading_prior_sigma_rad.
/// Device-relative headings: the circular mean of (GNSS course − PDR heading) over the epochs within
/// pdr_heading_init_window_s of the first that moves (single-point Doppler velocity faster than
/// pdr_heading_init_min_speed_mps and a PDR displacement of at least 0.3 m horizontally), with the
/// samples' circular standard deviation √(−2 ln R̄) as σ (at least 0.05 rad); with fewer than 5
/// such epochs or R̄ < 0.3 (no consistent offset), 0 ± π. Epochs are added in time order (the
/// streaming builder adds them as they come).
class HeadingOffsetAccumulator {
 public:
  /// Adds epoch t (t ≥ 1) of `in`.
  void add(const MethodInput& in, std::size_t t, const MethodConfig& cfg) {
    if (t == 0 || t >= in.epochs.size() || t >= in.pdr.size() || window_done_) return;
    const gnss::SppEpochResult& e = in.epochs[t];
    const PdrDisplacement& d = in.pdr[t];
    if (!d.valid || !e.has_position() || !e.has_velocity) return;
    const double since = e.time - in.epochs.front().time;
    if (std::isfinite(t_first_) && since - t_first_ > cfg.pdr_heading_init_window_s) {
      window_done_ = true;
      return;
    }
    const Eigen::Vector3d v = detail::enu_rotation_at(e.position_ecef_m) * e.velocity_ecef_mps;
    const Eigen::Vector3d dp = pdr_enu(d, e.position_ecef_m).delta_m;
    if (!v.allFinite() || !dp.allFinite() || std::hypot(v.x(), v.y()) < cfg.pdr_heading_init_min_speed_mps ||
        std::hypot(dp.x(), dp.y()) < 0.3)
      return;
    if (!std::isfinite(t_first_)) t_first_ = since;
    const double diff = std::atan2(v.x(), v.y()) - std::atan2(dp.x(), dp.y());
    c_ += std::cos(diff);
    s_ += std::sin(diff);
    ++n_;
  }
  /// True once an epoch beyond the window was seen.
  bool window_done() const { return window_done_; }
  /// The prior of device-relative headings from the epochs added so far.
  HeadingOffsetPrior prior() const {
    HeadingOffsetPrior p;
    if (n_ < 5) return p;
    const double r = std::hypot(c_, s_) / n_;
    p.samples = n_;
    p.resultant = r;
    if (r < 0.3) return p;
    p.mean_rad = std::atan2(s_, c_);
    p.sigma_rad = std::max(0.05, std::sqrt(-2.0 * std::log(r)));
    return p;
  }

 private:
  double c_ = 0.0, s_ = 0.0, t_first_ = NAN;
  int n_ = 0;
  bool window_done_ = false;
};

/// The heading offset's prior from the whole input (HeadingOffsetAccumulator).
inline HeadingOffsetPrior heading_offset_prior(const MethodInput& in, const MethodConfig& cfg) {
  if (!in.pdr_device_heading) {
    HeadingOffsetPrior p;
    p.sigma_rad = cfg.pdr_heading_prior_sigma_rad;
    p.device = false;
    return p;
  }
  HeadingOffsetAccumulator acc;
  for (std::size_t t = 1; t < in.epochs.size() && !acc.window_done(); ++t) acc.add(in, t, cfg);
  return acc.prior();
}

/// The calibration blocks a builder has created, in time order; block i has the keys
/// stride_scale_key(i) and heading_offset_key(i) and covers the time block `time_block[i]` (epochs
/// whose time since the first epoch is in [B·time_block, B·(time_block + 1))). A block continues the
/// random walk of the one before unless more than max_gap_s separate the last epoch of that one
/// from the first of this one: like every motion factor, the calibration does not bridge a gap, and
/// the part after it restarts from the priors.
struct PdrCalibrationBlocks {
  std::vector<std::uint64_t> time_block;
  std::vector<int> epochs;          ///< PDR factors using the block
  std::vector<double> last_use_s;   ///< time of its last epoch, since the first epoch
  /// What use() did for one epoch.
  struct Use {
    std::uint64_t id = 0;  ///< key id of the block
    bool created = false;  ///< a new block
    bool tied = false;     ///< ... continuing the previous block's random walk
    double dt_s = 0.0;     ///< ... whose start is this long after the previous block's
  };
  /// The block of epoch t (a new one when its time block differs from the last block's, or after a gap).
  Use use(const MethodInput& in, std::size_t t, double block_s, double max_gap_s) {
    const double since = in.epochs[t].time - in.epochs.front().time;
    const auto b = static_cast<std::uint64_t>(std::max(0.0, std::floor(since / block_s)));
    Use u;
    const bool gap = !time_block.empty() && since - last_use_s.back() > max_gap_s;
    if (time_block.empty() || time_block.back() != b || gap) {
      u.created = true;
      u.tied = !time_block.empty() && !gap;
      if (u.tied) u.dt_s = static_cast<double>(b - time_block.back()) * block_s;
      time_block.push_back(b);
      epochs.push_back(0);
      last_use_s.push_back(since);
    }
    u.id = time_block.size() - 1;
    ++epochs.back();
    last_use_s.back() = since;
    return u;
  }
  /// A state to go back to (truncate) when an update that added blocks fails.
  struct Mark {
    std::size_t n = 0;
    int epochs = 0;
    double last_use_s = 0.0;
  };
  Mark mark() const { return time_block.empty() ? Mark{} : Mark{time_block.size(), epochs.back(), last_use_s.back()}; }
  void truncate(const Mark& m) {
    time_block.resize(m.n);
    epochs.resize(m.n);
    last_use_s.resize(m.n);
    if (m.n) epochs.back() = m.epochs, last_use_s.back() = m.last_use_s;
  }
  std::size_t size() const { return time_block.size(); }
};

/// The calibrated PDR factor (eq. (13) with s · R_U(ψ), factors/pdr_calibration_factor.hpp) from
/// Position(t − 1) to Position(t) on the calibration block `block`; its noise is that of
/// add_pdr_factor (the pipeline's covariance rotated by the initial offset ψ0, or the paper's σ²).
inline void add_calibrated_pdr_factor(FactorGraph& g, std::uint64_t t, std::uint64_t block, const PdrDisplacement& pdr,
                                      const Eigen::Vector3d& near, double offset0_rad, const MethodConfig& cfg) {
  const PdrEnu e = pdr_enu(pdr, near);
  NoiseModel<3> noise = NoiseModel<3>::isotropic(std::sqrt(cfg.pdr_sigma2_m2));
  if (cfg.pdr_use_pipeline_covariance) {
    const Eigen::Matrix3d m = e.enu_to_ecef * heading_rotation(offset0_rad);
    const Eigen::Matrix3d c = m * e.covariance_m2 * m.transpose();
    noise = NoiseModel<3>::covariance(0.5 * (c + c.transpose()) + 1e-6 * Eigen::Matrix3d::Identity());
  }
  g.add(CalibratedPdrFactor(position_key(t - 1), position_key(t), stride_scale_key(block), heading_offset_key(block),
                            e.delta_m, e.enu_to_ecef, noise));
}

/// The factors of a new calibration block `block` starting `dt_s` after the block `prev` (nullptr:
/// the first block, which takes the priors): random walks for the estimated quantities, the fixed
/// prior for the others. Returns the number of factors added.
inline int add_pdr_calibration_block(FactorGraph& g, std::uint64_t block, const std::uint64_t* prev, double dt_s,
                                     const PdrCalibrationMode& mode, const HeadingOffsetPrior& heading,
                                     const MethodConfig& cfg) {
  using S = Eigen::Matrix<double, 1, 1>;
  int n = 0;
  if (mode.scale && prev)
    g.add(BetweenFactor<StrideScale>(stride_scale_key(*prev), stride_scale_key(block), S(0.0),
                                     NoiseModel<1>::isotropic(cfg.pdr_scale_walk_sigma_per_sqrt_s * std::sqrt(dt_s)))), ++n;
  else
    g.add(PriorFactor<StrideScale>(stride_scale_key(block), S(1.0),
                                   NoiseModel<1>::isotropic(mode.scale ? cfg.pdr_scale_prior_sigma : kFixedCalibrationSigma))), ++n;
  const double walk = heading.device ? cfg.pdr_device_heading_walk_sigma_rad_per_sqrt_s : cfg.pdr_heading_walk_sigma_rad_per_sqrt_s;
  if (mode.heading && prev)
    g.add(BetweenFactor<HeadingOffset>(heading_offset_key(*prev), heading_offset_key(block), S(0.0),
                                       NoiseModel<1>::isotropic(walk * std::sqrt(dt_s)))), ++n;
  else
    g.add(PriorFactor<HeadingOffset>(heading_offset_key(block), S(mode.heading ? heading.mean_rad : 0.0),
                                     NoiseModel<1>::isotropic(mode.heading ? heading.sigma_rad : kFixedCalibrationSigma))), ++n;
  return n;
}

/// (−π, π]
inline double wrap_angle_rad(double a) {
  a = std::remainder(a, 2.0 * gnss::kPi);
  return a <= -gnss::kPi ? a + 2.0 * gnss::kPi : a;
}

/// Constant-velocity factor (eq. (15)) between epochs t − 1 and t.
inline void add_cv_factor(FactorGraph& g, std::uint64_t t, double dt, const MethodConfig& cfg) {
  g.add(ConstantVelocityFactor(position_key(t - 1), position_key(t), velocity_key(t - 1), velocity_key(t), dt,
                               NoiseModel<3>::isotropic(cfg.cv_sigma_mps)));
}

/// Smoothness-driven motion-model factor (eq. (18)) between the velocities of t − 1 and t: σ
/// horizontal (smm_sigma_mps2) and vertical (smm_vertical_sigma_mps2) in the ENU frame at `near`.
inline void add_smm_factor(FactorGraph& g, std::uint64_t t, double dt, const Eigen::Vector3d& near, const MethodConfig& cfg) {
  const Eigen::Matrix3d R = detail::enu_rotation_at(near);
  const Eigen::Vector3d s2(cfg.smm_sigma_mps2 * cfg.smm_sigma_mps2, cfg.smm_sigma_mps2 * cfg.smm_sigma_mps2,
                           cfg.smm_vertical_sigma_mps2 * cfg.smm_vertical_sigma_mps2);
  const Eigen::Matrix3d cov = R.transpose() * s2.asDiagonal() * R;
  g.add(SmoothnessFactor(velocity_key(t - 1), velocity_key(t), dt, NoiseModel<3>::covariance(0.5 * (cov + cov.transpose()))));
}

/// A weak prior (σ 100 m/s) on the clock drift of an epoch that no Doppler and no clock link reach,
/// so that it stays determined: its value is whatever it starts from (the SPP drift).
inline void add_drift_anchor(FactorGraph& g, std::uint64_t t, double drift_mps) {
  g.add(PriorFactor<ClockDrift>(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(drift_mps), NoiseModel<1>::isotropic(100.0)));
}

/// The factors of `g` by kind (MethodResult::factor_counts): the paper's factors and canyon's
/// additions, named as docs/methods.md names them; kinds the graph does not hold are left out.
inline std::map<std::string, std::size_t> count_factors(const FactorGraph& g) {
  std::map<std::string, std::size_t> n;
  const auto add = [&](const char* name, const auto* store) {
    if (store != nullptr && store->alive_count() > 0) n[name] = store->alive_count();
  };
  add("pseudorange", g.factors<PseudorangeFactor>());                   // eqs. (3)-(4)
  add("doppler", g.factors<DopplerFactor>());                           // eqs. (5)-(7)
  add("doppler_velocity", g.factors<DopplerVelocityFactor>());          // ref. [16]
  add("pdr", g.factors<PdrFactor>());                                   // eq. (13)
  add("pdr_calibrated", g.factors<CalibratedPdrFactor>());              // eq. (13) × scale, offset (canyon)
  add("stride_scale_prior", g.factors<PriorFactor<StrideScale>>());     // PDR calibration (canyon)
  add("stride_scale_walk", g.factors<BetweenFactor<StrideScale>>());
  add("heading_offset_prior", g.factors<PriorFactor<HeadingOffset>>());
  add("heading_offset_walk", g.factors<BetweenFactor<HeadingOffset>>());
  add("cv", g.factors<ConstantVelocityFactor>());                       // eq. (15)
  add("smm", g.factors<SmoothnessFactor>());                            // eq. (18)
  add("clock_bias", g.factors<ClockBiasFactor>());                      // clock model (canyon)
  add("clock_drift", g.factors<BetweenFactor<ClockDrift>>());           // clock model (canyon)
  add("drift_anchor", g.factors<PriorFactor<ClockDrift>>());            // weak prior, see add_drift_anchor
  add("tdcp", g.factors<TdcpFactor>());                                 // carrier phase (canyon, tdcp_factors.hpp)
  return n;
}

}  // namespace canyon::methods
