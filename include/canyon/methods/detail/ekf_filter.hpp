// SPDX-License-Identifier: MIT
#pragma once
/// \file ekf_filter.hpp
/// The EKF-PDR filter (methods/ekf_pdr.hpp runs it over the epochs): its state, time update,
/// measurement update and the checks that decide a reset.
///
/// State (fixed size kEkfStateSize = 3 + 3 + kNumSystems + 1, no allocation in the epoch loop):
///   x = [p (ECEF, m), v (ECEF, m/s), δ_r,sys (m, one per constellation, dense System index), δ̇_r (m/s)].
/// A constellation's clock enters when its first measurement appears (rows/columns of an absent clock
/// are zero), seeded with the median of its pseudorange residuals at the predicted position.
///
/// Prediction over dt (t_k − t_{k−1}):
///   with a valid PDR displacement Δp:  p⁺ = p + Δp,      Q_pp = Σ_PDR + σ_p² dt I
///   without:                           p⁺ = p + v dt,    Q_pp = σ_v² dt³/3 I, Q_pv = σ_v² dt²/2 I
///   v⁺ = v,  Q_vv = σ_v² dt I (random walk)
///   δ_s⁺ = δ_s + δ̇ dt − c ΔE (ΔE: the receiver's own clock steering, MethodInput::clock_steering_m),
///   Q_ss = σ_c² dt + σ_d² dt³/3,  Q_st = σ_d² dt³/3 (s ≠ t: the common drift), Q_sd = σ_d² dt²/2
///   δ̇⁺ = δ̇,  Q_dd = σ_d² dt
/// (σ_p, σ_v, σ_c, σ_d = MethodConfig::ekf_position/velocity/clock/drift_process_sigma_*, per √s;
/// Σ_PDR = pdr_sigma2_m2 I, or the pipeline's covariance with pdr_use_pipeline_covariance.)
/// The PDR displacement's direction is taken as geographic: headings relative to the device (no
/// magnetometer, MethodInput::pdr_device_heading) are refused (epoch_factors.hpp, pdr_heading_refusal).
/// A gap dt > max_gap_s without PDR also adds (kGapSpeed_mps dt)² to the position and kGapVelocityVar
/// to the velocity variance (a pedestrian may have stopped or turned meanwhile).
///
/// Update: every measurement that passed the front end and the masks (usable(), NOT only those SPP
/// kept: the filter sees the NLOS outliers, like the paper's EKF), as sequential scalar updates
/// linearised at the current estimate (for uncorrelated noise equal to the batch update up to
/// second-order terms in correction / range), in Joseph form P = (I − K h) P (I − K h)ᵀ + K r Kᵀ,
/// symmetrised. Pseudoranges first, then range rates (σ / √doppler_weight_factor). Optional gate:
/// |ν| / √S > ekf_innovation_gate_sigma rejects the measurement (0: off, the paper's plain EKF).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

inline constexpr int kEkfStateSize = 3 + 3 + gnss::kNumSystems + 1;

/// What the filter saw, for tests and tuning (run_ekf_pdr fills it when asked).
struct EkfDiagnostics {
  /// ν / √S of every scalar update tried (accepted or gated), in processing order: N(0, 1) for a
  /// consistent filter.
  std::vector<double> normalised_pseudorange;
  std::vector<double> normalised_range_rate;
  /// Per input epoch: the clock estimates (m; NaN for absent constellations or without a solution)
  /// and the clock drift (m/s).
  std::vector<std::array<double, gnss::kNumSystems>> clock_bias_m;
  std::vector<double> clock_drift_mps;
  int resets = 0;
  int gated_pseudoranges = 0;
  int gated_range_rates = 0;
  int clock_jumps = 0;
};

namespace detail {

constexpr int kN = kEkfStateSize;
constexpr int kPos = 0, kVel = 3, kClk = 6, kDrift = 6 + gnss::kNumSystems;
using StateVector = Eigen::Matrix<double, kN, 1>;
using StateMatrix = Eigen::Matrix<double, kN, kN>;
using StateRow = Eigen::Matrix<double, 1, kN>;

inline constexpr double kInitPositionSigma_m = 30.0;   ///< prior around the SPP fix (NLOS-level errors)
inline constexpr double kInitVelocitySigma_mps = 2.0;  ///< a pedestrian's speed range
inline constexpr double kInitDriftSigma_mps = 100.0;   ///< phone oscillators: |δ̇| up to ~100 m/s
inline constexpr double kNewClockSigma_m = 100.0;      ///< a clock seeded from a median residual
inline constexpr double kGapSpeed_mps = 2.0;           ///< position inflation per second of gap
inline constexpr double kGapVelocityVar_m2ps2 = 1.0;   ///< velocity inflation at a gap
inline constexpr double kClockJumpMin_m = 300.0;       ///< common innovation that is a clock jump (1 µs)
inline constexpr double kMinRadius_m = 6.2e6, kMaxRadius_m = 6.5e6;  ///< −170 km .. +120 km
inline constexpr double kMaxSpeed_mps = 150.0;
inline constexpr double kMaxPositionSigma_m = 1e4;
inline constexpr double kMaxDistanceToSpp_m = 1000.0;
/// With the gate on: epochs in a row in which the gate rejected more than half of >= 4 pseudoranges
/// before the filter is reset from a checked SPP fix (a state outside the gate cannot come back by itself
/// until its covariance has grown to the error, ~100 epochs for a 50 m PDR glitch).
inline constexpr int kMaxGatedOutEpochs = 5;

struct Filter {
  StateVector x = StateVector::Zero();
  StateMatrix P = StateMatrix::Zero();
  std::array<bool, gnss::kNumSystems> active{};
  bool initialised = false;
  gnss::GpsTime time{};
  double clock_steering_m = 0.0;  ///< MethodInput::clock_steering_m at `time`
  /// Σ (ν/√S)² and the count over the accepted pseudorange updates: their mean is the run's
  /// variance factor (E = 1 when P and the measurement σ describe the errors).
  double pseudorange_nis_sum = 0.0;
  int pseudorange_nis_count = 0;
};

inline int system_index(const gnss::PreparedMeasurement& m) noexcept { return static_cast<int>(m.sat.system); }

/// One scalar EKF update in Joseph form. Returns false (and leaves the filter alone) when S is not
/// positive or the gate rejects; `z` receives ν/√S.
inline bool scalar_update(Filter& f, const StateRow& h, double innovation, double r, double gate, double& z) {
  const StateVector Ph = f.P * h.transpose();
  const double s = h.dot(Ph) + r;
  z = std::numeric_limits<double>::quiet_NaN();
  if (!(s > 0.0) || !std::isfinite(s) || !std::isfinite(innovation)) return false;
  z = innovation / std::sqrt(s);
  if (gate > 0.0 && std::fabs(z) > gate) return false;
  const StateVector K = Ph / s;
  f.x.noalias() += K * innovation;
  StateMatrix A = StateMatrix::Identity();
  A.noalias() -= K * h;
  const StateMatrix AP = A * f.P;
  f.P.noalias() = AP * A.transpose();
  f.P.noalias() += r * K * K.transpose();
  f.P = 0.5 * (f.P + f.P.transpose()).eval();
  return true;
}

/// Adds clock `sys` with value `value_m` and σ kNewClockSigma_m, uncorrelated with the rest.
inline void seed_clock(Filter& f, int sys, double value_m) {
  const int i = kClk + sys;
  f.P.row(i).setZero();
  f.P.col(i).setZero();
  f.P(i, i) = kNewClockSigma_m * kNewClockSigma_m;
  f.x(i) = value_m;
  f.active[static_cast<std::size_t>(sys)] = true;
}

/// Time update over dt_s (see the file comment). `pdr` null: constant velocity. `steering_step_m`:
/// the change of the clock estimate the receiver removed from its pseudoranges since f.time
/// (MethodInput::clock_steering_step_m), taken off every clock bias.
inline void predict(Filter& f, double dt, const PdrDisplacement* pdr, const MethodConfig& c, bool gap,
                    double steering_step_m = 0.0) {
  if (!(dt > 0.0)) return;
  StateMatrix F = StateMatrix::Identity();
  if (!pdr) F.block<3, 3>(kPos, kVel).diagonal().setConstant(dt);
  for (int s = 0; s < gnss::kNumSystems; ++s)
    if (f.active[static_cast<std::size_t>(s)]) F(kClk + s, kDrift) = dt;
  StateVector x = F * f.x;
  if (pdr) x.segment<3>(kPos) += pdr->delta_ecef_m;
  x.segment<gnss::kNumSystems>(kClk).array() -= steering_step_m;
  f.x = x;
  const StateMatrix FP = F * f.P;
  f.P.noalias() = FP * F.transpose();

  const double qv = c.ekf_velocity_process_sigma_mps * c.ekf_velocity_process_sigma_mps;
  const double qp = c.ekf_position_process_sigma_m * c.ekf_position_process_sigma_m;
  const double qc = c.ekf_clock_process_sigma_m * c.ekf_clock_process_sigma_m;
  const double qd = c.ekf_drift_process_sigma_mps * c.ekf_drift_process_sigma_mps;
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  for (int a = 0; a < 3; ++a) {
    f.P(kVel + a, kVel + a) += qv * dt;
    if (!pdr) {
      f.P(kPos + a, kPos + a) += qv * dt3 / 3.0;
      f.P(kPos + a, kVel + a) += qv * dt2 / 2.0;
      f.P(kVel + a, kPos + a) += qv * dt2 / 2.0;
    } else {
      f.P(kPos + a, kPos + a) += qp * dt;
    }
  }
  if (pdr) {
    if (c.pdr_use_pipeline_covariance && pdr->covariance_m2.allFinite())
      f.P.block<3, 3>(kPos, kPos) += 0.5 * (pdr->covariance_m2 + pdr->covariance_m2.transpose());
    else
      f.P.block<3, 3>(kPos, kPos) += c.pdr_sigma2_m2 * Eigen::Matrix3d::Identity();
  } else if (gap) {
    f.P.block<3, 3>(kPos, kPos) += (kGapSpeed_mps * dt) * (kGapSpeed_mps * dt) * Eigen::Matrix3d::Identity();
    f.P.block<3, 3>(kVel, kVel) += kGapVelocityVar_m2ps2 * Eigen::Matrix3d::Identity();
  }
  for (int s = 0; s < gnss::kNumSystems; ++s) {
    if (!f.active[static_cast<std::size_t>(s)]) continue;
    const int i = kClk + s;
    f.P(i, i) += qc * dt;
    f.P(i, kDrift) += qd * dt2 / 2.0;
    f.P(kDrift, i) += qd * dt2 / 2.0;
    for (int t = 0; t < gnss::kNumSystems; ++t)
      if (f.active[static_cast<std::size_t>(t)]) f.P(i, kClk + t) += qd * dt3 / 3.0;
  }
  f.P(kDrift, kDrift) += qd * dt;
  f.P = 0.5 * (f.P + f.P.transpose()).eval();
}

/// Why the state cannot be trusted (nullptr: it can).
inline const char* absurd(const Filter& f, const gnss::SppEpochResult& spp) {
  if (!f.x.allFinite() || !f.P.allFinite()) return "non-finite state or covariance";
  for (int i = 0; i < kN; ++i)
    if (f.P(i, i) < -1e-6) return "covariance not positive";
  const double r = f.x.segment<3>(kPos).norm();
  if (r < kMinRadius_m || r > kMaxRadius_m) return "position off the Earth's surface";
  if (f.x.segment<3>(kVel).norm() > kMaxSpeed_mps) return "speed above 150 m/s";
  if (f.P.block<3, 3>(kPos, kPos).trace() > kMaxPositionSigma_m * kMaxPositionSigma_m)
    return "position sigma above 10 km";
  if (spp.passed_checks() && spp.position_ecef_m.allFinite() &&
      (f.x.segment<3>(kPos) - spp.position_ecef_m).norm() > kMaxDistanceToSpp_m)
    return "more than 1 km from a checked SPP fix";
  return nullptr;
}

/// Prior from an SPP fix (clocks are seeded by the update that follows).
inline void initialise(Filter& f, const gnss::SppEpochResult& spp, double clock_steering_m) {
  const double nis_sum = f.pseudorange_nis_sum;  // the run's innovations survive a reset
  const int nis_count = f.pseudorange_nis_count;
  f = Filter{};
  f.pseudorange_nis_sum = nis_sum, f.pseudorange_nis_count = nis_count;
  f.clock_steering_m = clock_steering_m;
  f.x.segment<3>(kPos) = spp.position_ecef_m;
  f.P.block<3, 3>(kPos, kPos).diagonal().setConstant(kInitPositionSigma_m * kInitPositionSigma_m);
  if (spp.has_velocity && spp.velocity_ecef_mps.allFinite()) f.x.segment<3>(kVel) = spp.velocity_ecef_mps;
  f.P.block<3, 3>(kVel, kVel).diagonal().setConstant(kInitVelocitySigma_mps * kInitVelocitySigma_mps);
  f.x(kDrift) = std::isfinite(spp.clock_drift_mps) ? spp.clock_drift_mps : 0.0;
  const double sd = std::isfinite(spp.clock_drift_mps) ? kInitDriftSigma_mps : 10.0 * kInitDriftSigma_mps;
  f.P(kDrift, kDrift) = sd * sd;
  f.initialised = true;
  f.time = spp.time;
}

/// Median of the first n entries of `v` (reorders them); n > 0.
inline double median(std::vector<double>& v, std::size_t n) {
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.begin() + static_cast<std::ptrdiff_t>(n));
  const double hi = *mid;
  if (n % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), mid);
  return 0.5 * (lo + hi);
}

/// Per-epoch update outcome.
struct UpdateCounts {
  int pseudoranges = 0, pseudoranges_accepted = 0;
  int rates = 0, rates_accepted = 0;
  int new_clocks = 0, clock_jumps = 0;
};

/// One scalar measurement of update(): counted in `tried` (and `accepted`), its ν/√S appended to
/// `normalised` and a gated one counted in `gated` (both nullptr: no diagnostics). Returns ν/√S of
/// an accepted update, NaN otherwise.
inline double apply_measurement(Filter& f, const StateRow& h, double innovation, double sigma, double gate, int& tried,
                                int& accepted, std::vector<double>* normalised, int* gated) {
  double z = 0.0;
  ++tried;
  const bool ok = scalar_update(f, h, innovation, sigma * sigma, gate, z);
  if (ok) ++accepted;
  if (normalised) {
    if (std::isfinite(z)) normalised->push_back(z);
    if (!ok && std::isfinite(z)) ++*gated;
  }
  return ok ? z : std::numeric_limits<double>::quiet_NaN();
}

/// Measurement update with the epoch's selected measurements. `spp_used_only`: only those SPP kept.
inline UpdateCounts update(Filter& f, const gnss::SppEpochResult& ep, const MethodConfig& c, bool spp_used_only,
                           std::vector<double>& scratch, EkfDiagnostics* diag) {
  UpdateCounts n;
  const double gate = c.ekf_innovation_gate_sigma;
  const Eigen::Vector3d p0 = f.x.segment<3>(kPos);
  const gnss::Geodetic geo = gnss::ecef_to_geodetic(p0);
  const auto& M = ep.measurements;
  scratch.resize(std::max(scratch.size(), M.size()));
  auto elevation = [&](const gnss::PreparedMeasurement& m) {
    return gnss::azimuth_elevation(p0, geo, m.satellite.position_m).elevation_rad;
  };
  auto selected = [&](const gnss::PreparedMeasurement& m, double el) {
    return pseudorange_selected(m, c, el) && (!spp_used_only || m.used);
  };

  // New constellations and clock jumps: median pseudorange residual per system at the prediction.
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
    std::size_t k = 0;
    double max_sigma2 = 0.0;
    for (const auto& m : M) {
      if (system_index(m) != sys || !selected(m, elevation(m))) continue;
      scratch[k++] = m.corrected_pseudorange_m - modelled_range_m(m, p0);
      max_sigma2 = std::max(max_sigma2, pseudorange_sigma_m(m, c) * pseudorange_sigma_m(m, c));
    }
    if (k == 0) continue;
    const double med = median(scratch, k);
    if (!f.active[static_cast<std::size_t>(sys)]) {
      seed_clock(f, sys, med);
      ++n.new_clocks;
      continue;
    }
    const int i = kClk + sys;
    const double jump = med - f.x(i);
    const double s = f.P(i, i) + f.P.block<3, 3>(kPos, kPos).trace() + max_sigma2;
    if (k >= 2 && std::fabs(jump) > std::max(kClockJumpMin_m, 8.0 * std::sqrt(std::max(s, 0.0)))) {
      seed_clock(f, sys, med);
      ++n.clock_jumps;
    }
  }

  // Pseudoranges (eq. (3)), then range rates (eq. (6)); each scalar linearised at the current x.
  StateRow h;
  Eigen::Matrix<double, 1, 3> Hp, Hv;
  for (const auto& m : M) {
    if (!selected(m, elevation(m))) continue;
    const int sys = system_index(m);
    const Eigen::Vector3d p = f.x.segment<3>(kPos);
    const double pred = modelled_range_m(m, p, &Hp) + f.x(kClk + sys);
    h.setZero();
    h.segment<3>(kPos) = Hp;
    h(kClk + sys) = 1.0;
    const double z = apply_measurement(f, h, m.corrected_pseudorange_m - pred, pseudorange_sigma_m(m, c), gate,
                                       n.pseudoranges, n.pseudoranges_accepted,
                                       diag ? &diag->normalised_pseudorange : nullptr,
                                       diag ? &diag->gated_pseudoranges : nullptr);
    if (std::isfinite(z)) f.pseudorange_nis_sum += z * z, ++f.pseudorange_nis_count;
  }
  for (const auto& m : M) {
    const double el = elevation(m);
    if (!selected(m, el) || !range_rate_selected(m, c, el)) continue;
    const Eigen::Vector3d p = f.x.segment<3>(kPos), v = f.x.segment<3>(kVel);
    const double pred = modelled_range_rate_mps(m, p, v, &Hp, &Hv) + f.x(kDrift);
    h.setZero();
    h.segment<3>(kPos) = Hp;
    h.segment<3>(kVel) = Hv;
    h(kDrift) = 1.0;
    apply_measurement(f, h, m.corrected_range_rate_mps - pred, range_rate_sigma_mps(m, c), gate, n.rates,
                      n.rates_accepted, diag ? &diag->normalised_range_rate : nullptr,
                      diag ? &diag->gated_range_rates : nullptr);
  }
  return n;
}

/// Post-update residuals (measured − modelled) of the epoch's selected measurements, gated ones included.
inline void residuals(const Filter& f, const gnss::SppEpochResult& ep, const MethodConfig& c, Residuals& out) {
  const Eigen::Vector3d p = f.x.segment<3>(kPos), v = f.x.segment<3>(kVel);
  const gnss::Geodetic geo = gnss::ecef_to_geodetic(p);
  for (const auto& m : ep.measurements) {
    const double el = gnss::azimuth_elevation(p, geo, m.satellite.position_m).elevation_rad;
    if (!pseudorange_selected(m, c, el) || !f.active[static_cast<std::size_t>(system_index(m))]) continue;
    out.add(ResidualKind::pseudorange, ep.time, m.sat,
            m.corrected_pseudorange_m - modelled_range_m(m, p) - f.x(kClk + system_index(m)));
    if (range_rate_selected(m, c, el))
      out.add(ResidualKind::doppler, ep.time, m.sat,
              m.corrected_range_rate_mps - modelled_range_rate_mps(m, p, v) - f.x(kDrift));
  }
}

}  // namespace detail

}  // namespace canyon::methods
