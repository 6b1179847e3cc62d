// SPDX-License-Identifier: MIT
#pragma once
/// \file motion_factors.hpp
/// The factors that connect consecutive states: PDR displacement (paper eqs. (11)-(13)),
/// constant velocity (eqs. (14)-(15)), the smoothness-driven motion model (eqs. (16)-(18)) and the
/// receiver clock model.

#include <Eigen/Core>

#include <canyon/core/between_factor.hpp>
#include <canyon/core/factor.hpp>
#include <canyon/factors/variables.hpp>

namespace canyon {

/// PDR factor, eq. (13): e = (p_t − p_{t−1}) − Δp^ecef_pdr, with Δp from the PDR pipeline
/// rotated from ENU to ECEF at the reference position (eq. (11)). It is the between factor on
/// positions (core/between_factor.hpp), named so that a graph counts its PDR factors apart. The
/// paper fixes Σ^PDR = 0.1 (read as 0.1 m² per axis); the PDR pipeline's own covariance may be used
/// instead.
class PdrFactor final : public BetweenFactor<Position> {
 public:
  PdrFactor(Key<Position> p_prev, Key<Position> p_next, const Eigen::Vector3d& delta_ecef_m,
            const NoiseModel<3>& noise, RobustKernel kernel = {})
      : BetweenFactor(p_prev, p_next, delta_ecef_m, noise, kernel, "PDR displacement") {}
  /// Δp^ecef_pdr, m.
  const Eigen::Vector3d& delta() const noexcept { return measured(); }
};
static_assert(sizeof(PdrFactor) == sizeof(BetweenFactor<Position>), "PdrFactor adds no state to the between factor");

/// Constant-velocity factor, eqs. (14)-(15): e = (p_{t+1} − p_t)/Δt − (v_t + v_{t+1})/2.
class ConstantVelocityFactor final : public Factor<ConstantVelocityFactor, 3, Position, Position, Velocity, Velocity> {
 public:
  ConstantVelocityFactor(Key<Position> p0, Key<Position> p1, Key<Velocity> v0, Key<Velocity> v1, double dt_s,
                         const NoiseModel<3>& noise, RobustKernel kernel = {})
      : Factor(p0, p1, v0, v1, noise, kernel), dt_(dt_s) {
    if (!(dt_s > 0.0) || !std::isfinite(dt_s))
      throw Error("canyon: ConstantVelocityFactor needs a positive time step, got " + std::to_string(dt_s));
  }
  Residual evaluate_error(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& v0,
                          const Eigen::Vector3d& v1, Eigen::Matrix3d* Hp0, Eigen::Matrix3d* Hp1, Eigen::Matrix3d* Hv0,
                          Eigen::Matrix3d* Hv1) const {
    if (Hp0) *Hp0 = -Eigen::Matrix3d::Identity() / dt_;
    if (Hp1) *Hp1 = Eigen::Matrix3d::Identity() / dt_;
    if (Hv0) *Hv0 = -0.5 * Eigen::Matrix3d::Identity();
    if (Hv1) *Hv1 = -0.5 * Eigen::Matrix3d::Identity();
    return (p1 - p0) / dt_ - 0.5 * (v0 + v1);
  }

 private:
  double dt_;
};

/// Smoothness-driven motion model, eqs. (16)-(18): e = (v_{t+1} − v_t)/Δt (zero acceleration).
/// Eq. (16) as printed repeats the y component in its first row; the x component is meant and is
/// what this factor implements.
class SmoothnessFactor final : public Factor<SmoothnessFactor, 3, Velocity, Velocity> {
 public:
  SmoothnessFactor(Key<Velocity> v0, Key<Velocity> v1, double dt_s, const NoiseModel<3>& noise,
                   RobustKernel kernel = {})
      : Factor(v0, v1, noise, kernel), dt_(dt_s) {
    if (!(dt_s > 0.0) || !std::isfinite(dt_s))
      throw Error("canyon: SmoothnessFactor needs a positive time step, got " + std::to_string(dt_s));
  }
  Residual evaluate_error(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1, Eigen::Matrix3d* H0,
                          Eigen::Matrix3d* H1) const {
    if (H0) *H0 = -Eigen::Matrix3d::Identity() / dt_;
    if (H1) *H1 = Eigen::Matrix3d::Identity() / dt_;
    return (v1 - v0) / dt_;
  }

 private:
  double dt_;
};

/// Receiver clock model between epochs: e = δ_{t+1} − δ_t − ½(δ̇_t + δ̇_{t+1}) Δt, one per
/// constellation. (The drift itself is tied between epochs by BetweenFactor<ClockDrift>.)
class ClockBiasFactor final : public Factor<ClockBiasFactor, 1, ClockBias, ClockBias, ClockDrift, ClockDrift> {
 public:
  /// `steering_step_m`: the change between the two epochs of the clock estimate the receiver
  /// removed from its pseudoranges (c·ΔE, gnss::ObsEpoch::receiver_clock_steering_s); the bias in
  /// the pseudoranges then changes by the integrated drift minus it.
  ClockBiasFactor(Key<ClockBias> b0, Key<ClockBias> b1, Key<ClockDrift> d0, Key<ClockDrift> d1, double dt_s,
                  double sigma_m, RobustKernel kernel = {}, double steering_step_m = 0.0)
      : Factor(b0, b1, d0, d1, NoiseModel<1>::isotropic(sigma_m), kernel), dt_(dt_s), steering_m_(steering_step_m) {
    if (!(dt_s > 0.0) || !std::isfinite(dt_s))
      throw Error("canyon: ClockBiasFactor needs a positive time step, got " + std::to_string(dt_s));
    if (!std::isfinite(steering_step_m))
      throw Error("canyon: ClockBiasFactor needs a finite clock steering step, got " + std::to_string(steering_step_m));
  }
  using S = Eigen::Matrix<double, 1, 1>;
  Residual evaluate_error(const S& b0, const S& b1, const S& d0, const S& d1, S* Hb0, S* Hb1, S* Hd0, S* Hd1) const {
    if (Hb0) (*Hb0)(0) = -1.0;
    if (Hb1) (*Hb1)(0) = 1.0;
    if (Hd0) (*Hd0)(0) = -0.5 * dt_;
    if (Hd1) (*Hd1)(0) = -0.5 * dt_;
    return Residual(b1[0] - b0[0] + steering_m_ - 0.5 * (d0[0] + d1[0]) * dt_);
  }

 private:
  double dt_;
  double steering_m_;
};

}  // namespace canyon
