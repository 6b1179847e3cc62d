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
///  - PDR relative motion (eq. (13)), constant velocity (eq. (15)), smoothness-driven motion
///    model (eq. (18), σ horizontal / vertical in the local ENU frame).

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "canyon/factors.hpp"
#include "canyon/gnss/frames.hpp"
#include "canyon/methods/epoch_solution.hpp"
#include "canyon/methods/gnss_models.hpp"
#include "canyon/methods/method_config.hpp"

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
                            pseudorange_sigma_m(m, cfg), kernel));
    ++n.pseudoranges;
    if (with_velocity && range_rate_selected(m, cfg, nan)) {
      g.add(DopplerFactor(position_key(t), velocity_key(t), clock_drift_key(t), m.corrected_range_rate_mps,
                          m.satellite.position_m, m.satellite.velocity_mps, range_rate_sigma_mps(m, cfg), kernel));
      ++n.dopplers;
    }
  }
  return n;
}

/// The receiver clock model from t − 1 to t (dt seconds): the bias of each clock present at both
/// epochs integrates the drift, the drift is a random walk. Returns the number of bias factors.
inline int add_clock_link(FactorGraph& g, std::uint64_t t, double dt, const ClockSet& before, const ClockSet& now,
                          const MethodConfig& cfg) {
  int n = 0;
  for (int s = 0; s < gnss::kNumSystems; ++s)
    if (before[s] && now[s]) {
      g.add(ClockBiasFactor(clock_bias_key(t - 1, s), clock_bias_key(t, s), clock_drift_key(t - 1), clock_drift_key(t), dt,
                            cfg.clock_bias_sigma_m * std::sqrt(dt)));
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
  add("cv", g.factors<ConstantVelocityFactor>());                       // eq. (15)
  add("smm", g.factors<SmoothnessFactor>());                            // eq. (18)
  add("clock_bias", g.factors<ClockBiasFactor>());                      // clock model (canyon)
  add("clock_drift", g.factors<BetweenFactor<ClockDrift>>());           // clock model (canyon)
  add("drift_anchor", g.factors<PriorFactor<ClockDrift>>());            // weak prior, see add_drift_anchor
  return n;
}

}  // namespace canyon::methods
