// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_wls.hpp
/// Internals of the SPP solver (gnss/spp_solver.hpp): the Gauss-Newton weighted least squares on
/// position and per-system clocks, the residuals and normalised residuals of the outlier test, the
/// DOPs and the velocity / clock-drift least squares. Allocation-free.

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp_measurements.hpp>
#include <canyon/gnss/spp_result.hpp>
#include <canyon/gnss/spp_settings.hpp>
#include <canyon/gnss/statistics.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss::detail {

inline int clock_slot(System sys, const SppSettings& s) noexcept {
  return static_cast<int>(receiver_clock_system(sys, s));
}

using SppMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSppMaxUnknowns, kSppMaxUnknowns>;
using SppVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSppMaxUnknowns, 1>;

/// State of the Gauss-Newton position solution.
struct PositionState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<double, kNumSystems> clock_m{};
  std::array<int, kNumSystems> column{};  ///< column of each system's clock, -1 if not estimated
  int unknowns = 0;
  int used = 0;
  int iterations = 0;
  SppMatrix cov;  ///< (H^T W H)^-1
  double chi2 = 0.0;
};

enum class WlsOutcome { Converged, TooFew, Diverged };

inline bool active(const PreparedMeasurement& m) noexcept { return m.reject == MeasurementReject::None; }


/// Iterated weighted least squares on position + per-system clocks over the active measurements,
/// recomputing corrections and masks at every iterate. Allocation-free.
/// The corrections (and masks) are recomputed while the last step exceeded 1 m, and never after the
/// 6th iteration: their position dependence is not in the Jacobian, and with a weak geometry
/// changes of the ionosphere/troposphere between iterates kept Gauss-Newton in a 12 m two-cycle
/// (GSDC Pixel 5 epoch 1024). From a start at the Earth's centre 6 iterations bring the position to
/// well below 1 km, where the corrections change by < 1 mm per metre of position.
inline WlsOutcome solve_position(std::vector<PreparedMeasurement>& meas, const GpsTime& t, const SppSettings& s,
                                 PositionState& st) {
  double last_step = std::numeric_limits<double>::infinity();
  for (int it = 0; it < s.max_iterations; ++it) {
    if (last_step > 1.0 && it < 6) update_corrections(meas, t, st.p, s);
    st.column.fill(-1);
    int n = 0, nsys = 0;
    for (const auto& m : meas) {
      if (!active(m)) continue;
      ++n;
      int& col = st.column[clock_slot(m.sat.system, s)];
      if (col < 0) col = 3 + nsys++;
    }
    st.unknowns = 3 + nsys;
    st.used = n;
    if (n < st.unknowns || nsys == 0) return WlsOutcome::TooFew;
    SppMatrix N = SppMatrix::Zero(st.unknowns, st.unknowns);
    SppVector b = SppVector::Zero(st.unknowns);
    SppVector h(st.unknowns);
    RangeJacobian g;
    for (const auto& m : meas) {
      if (!active(m)) continue;
      const int sys = clock_slot(m.sat.system, s);
      const double v = m.corrected_pseudorange_m - modelled_range_m(m, st.p, &g) - st.clock_m[sys];
      h.setZero();
      h.head<3>() = g.transpose();
      h(st.column[sys]) = 1.0;
      const double w = 1.0 / (m.sigma_m * m.sigma_m);
      N.noalias() += w * h * h.transpose();
      b.noalias() += w * v * h;
    }
    Eigen::LDLT<SppMatrix> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return WlsOutcome::Diverged;
    const SppVector dx = ldlt.solve(b);
    if (!dx.allFinite()) return WlsOutcome::Diverged;
    st.p += dx.head<3>();
    for (int k = 0; k < kNumSystems; ++k)
      if (st.column[k] >= 0) st.clock_m[k] += dx(st.column[k]);
    st.iterations = it + 1;
    last_step = dx.head<3>().norm();
    if (dx.norm() < s.convergence_m) {
      st.cov = ldlt.solve(SppMatrix::Identity(st.unknowns, st.unknowns));
      const double r = st.p.norm();
      // Non-physical results (inside the Earth, beyond ~1600 km altitude) count as divergence.
      if (!(r > 6.2e6 && r < 8.0e6)) return WlsOutcome::Diverged;
      return WlsOutcome::Converged;
    }
  }
  return WlsOutcome::Diverged;
}

/// Residuals of every measurement with a satellite state (used or not) at the solution; normalised
/// residuals w_i = (v_i / sigma_i) / sqrt(1 - a_i^T Q a_i) (a_i = h_i / sigma_i) of the used ones;
/// chi2 of the used ones. Returns the index of the used measurement with the largest |w| (-1 if none
/// is testable).
inline int residuals_and_worst(std::vector<PreparedMeasurement>& meas, PositionState& st, const SppSettings& s) {
  st.chi2 = 0.0;
  int worst = -1;
  double worst_w = 0.0;
  SppVector h(st.unknowns);
  RangeJacobian g;
  for (std::size_t i = 0; i < meas.size(); ++i) {
    PreparedMeasurement& m = meas[i];
    m.used = active(m);
    m.normalised_residual = PreparedMeasurement::kNaN;
    m.residual_m = PreparedMeasurement::kNaN;
    if (m.reject == MeasurementReject::NoEphemeris || m.reject == MeasurementReject::NoFrequency) continue;
    const int sys = clock_slot(m.sat.system, s);
    if (st.column[sys] < 0) continue;
    m.residual_m = m.corrected_pseudorange_m - modelled_range_m(m, st.p, &g) - st.clock_m[sys];
    if (!m.used) continue;
    const double z = m.residual_m / m.sigma_m;
    st.chi2 += z * z;
    h.setZero();
    h.head<3>() = g.transpose() / m.sigma_m;
    h(st.column[sys]) = 1.0 / m.sigma_m;
    const double qvv = 1.0 - h.dot(st.cov * h);
    if (qvv > 1e-8) {
      m.normalised_residual = z / std::sqrt(qvv);
      if (std::fabs(m.normalised_residual) > worst_w) {
        worst_w = std::fabs(m.normalised_residual);
        worst = static_cast<int>(i);
      }
    }
  }
  return worst;
}

/// DOPs of the used measurements' geometry at p (unweighted, every estimated clock as a column).
inline Dop dops(const std::vector<PreparedMeasurement>& meas, const PositionState& st, const SppSettings& s) {
  SppMatrix G = SppMatrix::Zero(st.unknowns, st.unknowns);
  SppVector h(st.unknowns);
  for (const auto& m : meas) {
    if (!m.used) continue;
    const Eigen::Vector3d e = (m.satellite.position_m - st.p).normalized();
    h.setZero();
    h.head<3>() = -e;
    h(st.column[clock_slot(m.sat.system, s)]) = 1.0;
    G.noalias() += h * h.transpose();
  }
  Eigen::LDLT<SppMatrix> ldlt(G);
  Dop d;
  if (ldlt.info() != Eigen::Success) return d;
  const SppMatrix Q = ldlt.solve(SppMatrix::Identity(st.unknowns, st.unknowns));
  const Geodetic geo = ecef_to_geodetic(st.p);
  const Eigen::Matrix3d R = ecef_to_enu_rotation(geo.lat_rad, geo.lon_rad);
  const Eigen::Matrix3d Qenu = R * Q.topLeftCorner<3, 3>() * R.transpose();
  d.gdop = std::sqrt(Q.trace());
  d.pdop = std::sqrt(Qenu.trace());
  d.hdop = std::sqrt(Qenu(0, 0) + Qenu(1, 1));
  d.vdop = std::sqrt(Qenu(2, 2));
  d.tdop = std::sqrt(Q(3, 3));
  return d;
}

/// Velocity and clock drift by WLS on the corrected range rates of the used measurements
/// (DopplerFactor's model: e^T (v^s - v_r) + ds/dt + c ddt_r, gnss/range_model.hpp), with the same
/// chi-square exclusion.
inline void solve_velocity(SppEpochResult& r, const SppSettings& s) {
  auto& meas = r.measurements;
  for (auto& m : meas) m.rate_used = m.used && std::isfinite(m.corrected_range_rate_mps) && m.range_rate_sigma_mps > 0.0;
  const Eigen::Vector3d p = r.position_ecef_m;
  for (int excl = 0;; ++excl) {
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    int n = 0;
    // The model is linear in (v_r, d): model = model(v_r = 0) + H_v v_r + d.
    auto row = [&](const PreparedMeasurement& m, Eigen::Vector4d& h, double& y) {
      RangeJacobian H_v;
      const double at_rest = modelled_range_rate_mps(m, p, Eigen::Vector3d::Zero(), nullptr, &H_v);
      h << H_v.transpose(), 1.0;
      y = m.corrected_range_rate_mps - at_rest;
    };
    Eigen::Vector4d h;
    double y = 0.0;
    for (const auto& m : meas) {
      if (!m.rate_used) continue;
      row(m, h, y);
      const double w = 1.0 / (m.range_rate_sigma_mps * m.range_rate_sigma_mps);
      N.noalias() += w * h * h.transpose();
      b.noalias() += w * y * h;
      ++n;
    }
    r.num_rate_used = n;
    if (n < 4) return;
    Eigen::LDLT<Eigen::Matrix4d> ldlt(N);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return;
    const Eigen::Vector4d x = ldlt.solve(b);
    const Eigen::Matrix4d Q = ldlt.solve(Eigen::Matrix4d::Identity());
    double chi2 = 0.0, worst_w = 0.0;
    PreparedMeasurement* worst = nullptr;
    for (auto& m : meas) {
      m.range_rate_residual_mps = PreparedMeasurement::kNaN;
      if (!std::isfinite(m.corrected_range_rate_mps) || !m.used) continue;
      row(m, h, y);
      m.range_rate_residual_mps = y - h.dot(x);
      if (!m.rate_used) continue;
      const double z = m.range_rate_residual_mps / m.range_rate_sigma_mps;
      chi2 += z * z;
      const Eigen::Vector4d a = h / m.range_rate_sigma_mps;
      const double qvv = 1.0 - a.dot(Q * a);
      if (qvv > 1e-8 && std::fabs(z) / std::sqrt(qvv) > worst_w) {
        worst_w = std::fabs(z) / std::sqrt(qvv);
        worst = &m;
      }
    }
    const int dof = n - 4;
    if (s.reject_outliers && dof > 0 && chi2 > chi2_quantile(dof, s.chi2_false_alarm)) {
      if (excl >= s.max_exclusions || !worst || dof < 2) return;  // cannot identify: no velocity
      worst->rate_used = false;
      continue;
    }
    r.has_velocity = true;
    r.velocity_ecef_mps = x.head<3>();
    r.velocity_cov_m2ps2 = Q.topLeftCorner<3, 3>();
    r.clock_drift_mps = x(3);
    return;
  }
}


}  // namespace canyon::gnss::detail
