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
/// drift c·ḋt^s added back by the front end. The model and its Jacobians are those of
/// gnss/range_model.hpp, with the ω_E of the satellite's system (GPS's when the constructor is not
/// told the system).
///
/// The paper's weighting: Σ^D from elevation and C/N0 like the pseudorange, "multiplied by a fixed
/// coefficient valued at 10, which means larger weightings" — canyon reads that as information ×10
/// (σ_D = σ / √10) and makes the factor a parameter of the method configuration.

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/factors/variables.hpp>
#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>

namespace canyon {

class DopplerFactor final : public Factor<DopplerFactor, 1, Position, Velocity, ClockDrift> {
 public:
  static constexpr double kSpeedOfLight_mps = gnss::kSpeedOfLight_mps;
  static constexpr double kOmegaEarth_radps = gnss::kGpsOmegaE_radps;  ///< WGS-84 / IS-GPS-200

  /// With GPS's ω_E in the Sagnac rate.
  DopplerFactor(Key<Position> p, Key<Velocity> v, Key<ClockDrift> d, double range_rate_mps,
                const Eigen::Vector3d& sat_pos_ecef_m, const Eigen::Vector3d& sat_vel_ecef_mps, double sigma_mps,
                RobustKernel kernel = {})
      : DopplerFactor(p, v, d, range_rate_mps, sat_pos_ecef_m, sat_vel_ecef_mps, gnss::System::GPS, sigma_mps,
                      kernel) {}

  /// With the ω_E of `system` (gnss::earth_rotation_rate) in the Sagnac rate.
  DopplerFactor(Key<Position> p, Key<Velocity> v, Key<ClockDrift> d, double range_rate_mps,
                const Eigen::Vector3d& sat_pos_ecef_m, const Eigen::Vector3d& sat_vel_ecef_mps, gnss::System system,
                double sigma_mps, RobustKernel kernel = {})
      : Factor(p, v, d, NoiseModel<1>::isotropic(sigma_mps), kernel),
        y_(range_rate_mps),
        sat_p_(sat_pos_ecef_m),
        sat_v_(sat_vel_ecef_mps),
        omega_(gnss::earth_rotation_rate(system)) {
    require_finite(range_rate_mps, "pseudorange rate");
    require_finite(sat_pos_ecef_m, "satellite position");
    require_finite(sat_vel_ecef_mps, "satellite velocity");
  }

  Residual evaluate_error(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Matrix<double, 1, 1>& drift,
                          Eigen::Matrix<double, 1, 3>* H_p, Eigen::Matrix<double, 1, 3>* H_v,
                          Eigen::Matrix<double, 1, 1>* H_d) const {
    if (H_d) (*H_d)(0) = 1.0;
    return Residual(gnss::geometric_range_rate_mps(sat_p_, sat_v_, p, v, omega_, H_p, H_v) + drift[0] - y_);
  }

  double measured() const noexcept { return y_; }
  /// ω_E of the Sagnac rate.
  double earth_rotation_rate_radps() const noexcept { return omega_; }

 private:
  double y_;
  Eigen::Vector3d sat_p_, sat_v_;
  double omega_;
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
