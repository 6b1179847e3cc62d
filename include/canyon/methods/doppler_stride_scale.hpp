// SPDX-License-Identifier: MIT
#pragma once
/// \file doppler_stride_scale.hpp
/// The stride scale of the PDR calibration (epoch_factors.hpp, "PDR calibration in the graph")
/// informed by the Doppler speed: per epoch interval, the path the single-point Doppler velocities
/// integrate to over the path the PDR steps cover. Position differences are what the calibrated
/// PDR factor (eq. (13) × s · R_U(ψ)) fits the scale to; where the GNSS positions cover less ground
/// than the walker (position-dependent NLOS delays on a walk confined to a few street widths,
/// docs/results.md, "Replay scenarios"), that fit follows the shrunk motion. The Doppler speed is
/// biased by the rate of an NLOS extra path only, and does not depend on the heading, so its
/// factor holds the scale where the positions do not. Both builders (fgo.hpp, the streaming one)
/// add it beside every calibrated PDR factor.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include <canyon/methods/epoch_factors.hpp>

namespace canyon::methods {

/// The stride scale that the Doppler speed gives for the PDR interval of epoch t (the interval of
/// eq. (13)): the path that the single-point Doppler velocities (the range rates of eqs. (5)-(7))
/// of t − 1 and t integrate to, L = ½ (|v_{t−1}| + |v_t|) Δt
/// (horizontal speeds, each with the noise power removed: |v| = √max(0, |v̂|² − tr C_h), since
/// E|v̂|² = |v|² + tr C_h), over the PDR's path length D (Σ f_i l_i): s_D = L / D, σ = σ_L / D with
/// σ_L² = (Δt/2)² (σ²_{t−1} + σ²_t), σ² the velocity variance along the motion (at least
/// (0.05 m/s)²). A reflected signal's Doppler is the receiver velocity projected on the mirrored
/// direction (sim/city.hpp): it turns the velocity more than it changes its length, so the speed
/// is what the range rates give with the least NLOS bias, and it does not depend on the heading.
/// Invalid (NaN) unless both epochs have a Doppler velocity, both move faster than
/// pdr_heading_init_min_speed_mps and D ≥ 0.3 m (the "moving" epochs of the heading-offset prior).
struct DopplerStrideScale {
  double scale = std::numeric_limits<double>::quiet_NaN(), sigma = std::numeric_limits<double>::quiet_NaN();
  bool valid() const { return std::isfinite(scale) && std::isfinite(sigma) && sigma > 0.0; }
};
inline DopplerStrideScale doppler_stride_scale(const MethodInput& in, std::size_t t, const MethodConfig& cfg) {
  DopplerStrideScale r;
  if (t == 0 || t >= in.epochs.size() || t >= in.pdr.size() || !in.pdr[t].valid) return r;
  const double path_m = in.pdr[t].distance_m;
  if (!(path_m >= 0.3)) return r;
  double speed[2], var[2];
  for (int k = 0; k < 2; ++k) {
    const gnss::SppEpochResult& e = in.epochs[t - 1 + k];
    if (!e.has_position() || !e.has_velocity || !e.velocity_ecef_mps.allFinite() || !e.velocity_cov_m2ps2.allFinite())
      return r;
    const Eigen::Matrix3d R = detail::enu_rotation_at(e.position_ecef_m);
    const Eigen::Vector2d v = (R * e.velocity_ecef_mps).head<2>();
    const Eigen::Matrix2d C = (R * e.velocity_cov_m2ps2 * R.transpose()).topLeftCorner<2, 2>();
    if (v.norm() < cfg.pdr_heading_init_min_speed_mps) return r;
    const Eigen::Vector2d u = v.normalized();
    speed[k] = std::sqrt(std::max(0.0, v.squaredNorm() - C.trace()));
    var[k] = std::max(u.dot(C * u), 0.05 * 0.05);
  }
  const double dt = in.epochs[t].time - in.epochs[t - 1].time;
  r.scale = 0.5 * (speed[0] + speed[1]) * dt / path_m;
  r.sigma = 0.5 * dt * std::sqrt(var[0] + var[1]) / path_m;
  return r;
}

/// The Doppler speed's factor on the stride scale of block `block` for epoch t (a prior on
/// StrideScale, doppler_stride_scale's s_D ± σ): added when the mode estimates the scale and the
/// epoch has a valid s_D. Returns whether it was added.
inline bool add_doppler_stride_scale_factor(FactorGraph& g, const MethodInput& in, std::size_t t, std::uint64_t block,
                                            const PdrCalibrationMode& mode, const MethodConfig& cfg) {
  if (!mode.scale) return false;
  const DopplerStrideScale d = doppler_stride_scale(in, t, cfg);
  if (!d.valid()) return false;
  g.add(PriorFactor<StrideScale>(stride_scale_key(block), Eigen::Matrix<double, 1, 1>(d.scale),
                                 NoiseModel<1>::isotropic(d.sigma)));
  return true;
}

}  // namespace canyon::methods
