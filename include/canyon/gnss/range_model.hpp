// SPDX-License-Identifier: MIT
#pragma once
/// \file range_model.hpp
/// The one geometric range and range-rate model of canyon, with the Earth-rotation (Sagnac) term
/// and analytic Jacobians. Every consumer calls it: the pseudorange and Doppler factors, the SPP
/// position and velocity solutions, the EKF baseline, the methods' residuals and the simulator.
///
/// Frames: the satellite position p^s and velocity v^s are in the ECEF frame of the signal's
/// transmission epoch (what a broadcast orbit gives, gnss/satellite_state.hpp); the receiver p_r, v_r
/// in the ECEF frame of its reception epoch. The Earth turns by ω_E τ (τ = ρ/c) in between; to first
/// order in ω_E τ the range between the two frames is (IS-GPS-200 §20.3.3.4.3.4, RTKLIB geodist)
///
///   ρ(p_r)      = ‖p^s − p_r‖ + s(p_r),     s = ω_E/c (x^s y_r − y^s x_r)              paper eq. (3)
///   ρ̇(p_r, v_r) = e_LOSᵀ (v^s − v_r) + ṡ,   ṡ = ω_E/c (v^s_x y_r + x^s v_{r,y} − v^s_y x_r − y^s v_{r,x})
///                                                                                   paper eq. (6)
/// with e_LOS = (p^s − p_r)/‖p^s − p_r‖. ṡ is the time derivative of s (the receiver's own motion
/// and the satellite's), so the pseudorange and the range-rate models agree; eq. (6) as printed and
/// RTKLIB's resdop carry the four products with the opposite sign. |s| ≤ ω_E/c ‖p^s‖ ‖p_r‖ ≈ 41 m for a
/// GPS orbit, |ṡ| ≲ 6 mm/s for a static receiver. Jacobians (row vectors, ∂/∂p_r and ∂/∂v_r):
///
///   ∂ρ/∂p_r = −e_LOSᵀ + ω_E/c (−y^s, x^s, 0)
///   ∂ρ̇/∂p_r = −(u − e_LOS (e_LOSᵀ u))ᵀ / ‖p^s − p_r‖ + ω_E/c (−v^s_y, v^s_x, 0),  u = v^s − v_r
///   ∂ρ̇/∂v_r = −e_LOSᵀ + ω_E/c (−y^s, x^s, 0)
///
/// ω_E is the satellite system's own value (earth_rotation_rate in constants.hpp: a broadcast orbit
/// is consistent with its own ICD's rate). The GPS and GLONASS / BeiDou rates differ by 1.467e-12 rad/s
/// (relative 2.0e-8), which moves s by ≤ 0.8 µm at GPS height (≤ 1.3 µm for a BeiDou GEO/IGSO). GM does not enter the range: it enters the orbit and
/// the relativistic clock term (kepler_ephemeris.hpp). Allocation-free, no branches on the data.

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>

namespace canyon::gnss {

/// Row Jacobian of a scalar model with respect to a 3-vector.
using RangeJacobian = Eigen::Matrix<double, 1, 3>;

/// Sagnac term s (m) to add to ‖sat − rx‖ when sat is in the transmit-epoch frame and rx in the
/// receive-epoch frame: ω_E (x^s y_r − y^s x_r) / c.
inline double sagnac_correction_m(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m,
                                  double omega_radps = kGpsOmegaE_radps) noexcept {
  return omega_radps * (sat_m.x() * rx_m.y() - sat_m.y() * rx_m.x()) / kSpeedOfLight_mps;
}

/// Geometric range ‖sat − rx‖ + s(rx) (m, eq. (3) without the clocks); `H_rx` (if given) its gradient
/// with respect to rx. Precondition: sat ≠ rx.
inline double geometric_range_m(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m,
                                double omega_radps = kGpsOmegaE_radps, RangeJacobian* H_rx = nullptr) noexcept {
  const Eigen::Vector3d d = sat_m - rx_m;
  const double r = d.norm();
  if (H_rx) {
    const double w = omega_radps / kSpeedOfLight_mps;
    *H_rx = -d.transpose() / r;  // −e_LOSᵀ
    (*H_rx)(0) -= w * sat_m.y();
    (*H_rx)(1) += w * sat_m.x();
  }
  return r + sagnac_correction_m(sat_m, rx_m, omega_radps);
}

/// Geometric range rate e_LOSᵀ (v^s − v_r) + ṡ (m/s, eq. (6) without the clock drifts), the time
/// derivative of geometric_range_m; `H_rx`, `H_vrx` (if given) its gradients with respect to the
/// receiver position and velocity. It is linear in the receiver velocity. Precondition: sat ≠ rx.
inline double geometric_range_rate_mps(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& sat_vel_mps,
                                       const Eigen::Vector3d& rx_m, const Eigen::Vector3d& rx_vel_mps,
                                       double omega_radps = kGpsOmegaE_radps, RangeJacobian* H_rx = nullptr,
                                       RangeJacobian* H_vrx = nullptr) noexcept {
  const double w = omega_radps / kSpeedOfLight_mps;
  const Eigen::Vector3d d = sat_m - rx_m;
  const double r = d.norm();
  const Eigen::Vector3d e = d / r;
  const Eigen::Vector3d u = sat_vel_mps - rx_vel_mps;
  const double los_rate = e.dot(u);
  if (H_rx) {
    *H_rx = -(u - e * los_rate).transpose() / r;  // ∂(eᵀu)/∂p_r = −uᵀ (I − e eᵀ) / r
    (*H_rx)(0) -= w * sat_vel_mps.y();
    (*H_rx)(1) += w * sat_vel_mps.x();
  }
  if (H_vrx) {
    *H_vrx = -e.transpose();
    (*H_vrx)(0) -= w * sat_m.y();
    (*H_vrx)(1) += w * sat_m.x();
  }
  const double sagnac_rate = w * (sat_vel_mps.x() * rx_m.y() + sat_m.x() * rx_vel_mps.y() -
                                  sat_vel_mps.y() * rx_m.x() - sat_m.y() * rx_vel_mps.x());
  return los_rate + sagnac_rate;
}

}  // namespace canyon::gnss
