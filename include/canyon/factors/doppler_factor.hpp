// SPDX-License-Identifier: MIT
#pragma once
/// \file doppler_factor.hpp
/// Tightly coupled Doppler factor, paper eqs. (5)-(7):  e = rr(p_r, v_r, δ̇_r) − ỹ, with
///
///   rr = e_LOSᵀ (v^s − v_r) + ṡ + δ̇_r                                                    (6)
///
/// with e_LOS = (p^s − p_r)/‖p^s − p_r‖ and ṡ the time derivative of the pseudorange factor's Sagnac
/// term s = ω_E/c (x^s y_r − y^s x_r):  ṡ = ω_E/c (v^s_x y_r + x^s v_{r,y} − v^s_y x_r − y^s v_{r,x}).
/// Eq. (6) as printed (and RTKLIB's resdop) has the four products with the opposite sign; canyon
/// uses the derivative of its own range model, so that pseudorange and Doppler factors agree, and
/// tests it against a numerical derivative of the range (tests/factors) and against real static
/// Doppler data (tests/methods). The term is a few mm/s (at most ω_E/c·|v^s|·|p_r| < 6 mm/s). ỹ is the measured pseudorange rate in m/s (λ·d in eq. (5)
/// with d the Doppler shift in the sign convention of a pseudorange *rate*: Android's
/// PseudorangeRateMetersPerSecond, or −λ·D for a RINEX Doppler D in Hz), with the satellite clock
/// drift c·ḋt^s added back by the front end. The second term is the time derivative of the
/// Sagnac term of the pseudorange factor.
///
/// The paper's weighting: Σ^D from elevation and C/N0 like the pseudorange, "multiplied by a fixed
/// coefficient valued at 10, which means larger weightings" — canyon reads that as information ×10
/// (σ_D = σ / √10) and makes the factor a parameter of the method configuration.

#include <Eigen/Core>

#include "canyon/core/factor.hpp"
#include "canyon/factors/variables.hpp"

namespace canyon {

class DopplerFactor final : public Factor<DopplerFactor, 1, Position, Velocity, ClockDrift> {
 public:
  static constexpr double kSpeedOfLight_mps = 299792458.0;
  static constexpr double kOmegaEarth_radps = 7.2921151467e-5;

  DopplerFactor(Key<Position> p, Key<Velocity> v, Key<ClockDrift> d, double range_rate_mps,
                const Eigen::Vector3d& sat_pos_ecef_m, const Eigen::Vector3d& sat_vel_ecef_mps, double sigma_mps,
                RobustKernel kernel = {})
      : Factor(p, v, d, NoiseModel<1>::isotropic(sigma_mps), kernel),
        y_(range_rate_mps),
        sat_p_(sat_pos_ecef_m),
        sat_v_(sat_vel_ecef_mps) {
    require_finite(range_rate_mps, "pseudorange rate");
    require_finite(sat_pos_ecef_m, "satellite position");
    require_finite(sat_vel_ecef_mps, "satellite velocity");
  }

  Residual evaluate_error(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Matrix<double, 1, 1>& drift,
                          Eigen::Matrix<double, 1, 3>* H_p, Eigen::Matrix<double, 1, 3>* H_v,
                          Eigen::Matrix<double, 1, 1>* H_d) const {
    constexpr double w = kOmegaEarth_radps / kSpeedOfLight_mps;
    const Eigen::Vector3d d = sat_p_ - p;
    const double r = d.norm();
    const Eigen::Vector3d e = d / r;
    const Eigen::Vector3d u = sat_v_ - v;
    const double los_rate = e.dot(u);
    const double earth = w * (sat_v_.x() * p.y() + sat_p_.x() * v.y() - sat_v_.y() * p.x() - sat_p_.y() * v.x());
    if (H_p) {
      // ∂(eᵀu)/∂p_r = −uᵀ (I − e eᵀ)/r
      *H_p = -(u - e * los_rate).transpose() / r;
      (*H_p)(0) += -w * sat_v_.y();
      (*H_p)(1) += w * sat_v_.x();
    }
    if (H_v) {
      *H_v = -e.transpose();
      (*H_v)(0) += -w * sat_p_.y();
      (*H_v)(1) += w * sat_p_.x();
    }
    if (H_d) (*H_d)(0) = 1.0;
    return Residual(los_rate + earth + drift[0] - y_);
  }

  double measured() const noexcept { return y_; }

 private:
  double y_;
  Eigen::Vector3d sat_p_, sat_v_;
};

/// Doppler velocity between consecutive positions, the Doppler factor of the paper's plain FGO (its
/// ref. [16], GraphGNSSLib's pseudorange/Doppler fusion): the receiver velocity v_D estimated from one
/// epoch's Doppler measurements alone (the single-point velocity solution) constrains the mean
/// velocity between that epoch and the next,
///
///   e = (p_{t+1} − p_t) / Δt − v_D,t,
///
/// 3-D, ECEF, m/s. Unlike DopplerFactor it has no velocity or drift variable: the Doppler is loosely
/// coupled (first solved per epoch, then used), which is why the paper calls only its methods 3-8
/// tightly coupled.
class DopplerVelocityFactor final : public Factor<DopplerVelocityFactor, 3, Position, Position> {
 public:
  DopplerVelocityFactor(Key<Position> p0, Key<Position> p1, const Eigen::Vector3d& doppler_velocity_ecef_mps, double dt_s,
                        const NoiseModel<3>& noise, RobustKernel kernel = {})
      : Factor(p0, p1, noise, kernel), v_(doppler_velocity_ecef_mps), dt_(dt_s) {
    require_finite(doppler_velocity_ecef_mps, "Doppler velocity");
    if (!(dt_s > 0.0) || !std::isfinite(dt_s))
      throw Error("canyon: DopplerVelocityFactor needs a positive time step, got " + std::to_string(dt_s));
  }
  Residual evaluate_error(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, Eigen::Matrix3d* H0,
                          Eigen::Matrix3d* H1) const {
    if (H0) *H0 = -Eigen::Matrix3d::Identity() / dt_;
    if (H1) *H1 = Eigen::Matrix3d::Identity() / dt_;
    return (p1 - p0) / dt_ - v_;
  }
  const Eigen::Vector3d& velocity() const noexcept { return v_; }
  double dt() const noexcept { return dt_; }

 private:
  Eigen::Vector3d v_;
  double dt_;
};

}  // namespace canyon
