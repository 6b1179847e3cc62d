// SPDX-License-Identifier: MIT
#pragma once
/// \file pseudorange_factor.hpp
/// Pseudorange factor, paper eqs. (3)-(4):  e = ‖p^s − p_r‖ + s(p_r) + δ_r − ρ̃.
///
/// ρ̃ is the pseudorange with the satellite clock, the group delay, the ionosphere and the
/// troposphere already removed (the front end does that, see gnss/satellite_state.hpp); p^s is the
/// satellite position at transmission time in the ECEF frame of transmission time. The Earth's
/// rotation during the signal's travel is the Sagnac term s(p_r) = ω_E/c (x^s y_r − y^s x_r)
/// (IS-GPS-200 §20.3.3.4.3.3.2, first order), which the paper's eq. (3) leaves implicit; it is
/// included here, with its Jacobian, by the one range model gnss/range_model.hpp, with the ω_E of
/// the satellite's system (or GPS's when the constructor is not told the system), unless the
/// satellite position was already rotated (then pass sagnac = false). The noise σ comes from
/// elevation and C/N0 (the goGPS model the paper cites, gnss/weighting.hpp).

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/factors/variables.hpp>
#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>

namespace canyon {

class PseudorangeFactor final : public Factor<PseudorangeFactor, 1, Position, ClockBias> {
  struct EarthRate {
    double omega_radps;
  };

 public:
  static constexpr double kSpeedOfLight_mps = gnss::kSpeedOfLight_mps;
  static constexpr double kOmegaEarth_radps = gnss::kGpsOmegaE_radps;  ///< WGS-84 / IS-GPS-200

  /// With the ω_E of `system` (gnss::earth_rotation_rate) in the Sagnac term.
  PseudorangeFactor(Key<Position> p, Key<ClockBias> b, double corrected_pseudorange_m,
                    const Eigen::Vector3d& sat_pos_ecef_m, gnss::System system, double sigma_m,
                    RobustKernel kernel = {})
      : PseudorangeFactor(p, b, corrected_pseudorange_m, sat_pos_ecef_m, sigma_m, kernel,
                          EarthRate{gnss::earth_rotation_rate(system)}) {}

  /// With GPS's ω_E in the Sagnac term, or none when `sagnac` is false.
  PseudorangeFactor(Key<Position> p, Key<ClockBias> b, double corrected_pseudorange_m,
                    const Eigen::Vector3d& sat_pos_ecef_m, double sigma_m, RobustKernel kernel = {},
                    bool sagnac = true)
      : PseudorangeFactor(p, b, corrected_pseudorange_m, sat_pos_ecef_m, sigma_m, kernel,
                          EarthRate{sagnac ? kOmegaEarth_radps : 0.0}) {}

  Residual evaluate_error(const Eigen::Vector3d& p, const Eigen::Matrix<double, 1, 1>& b,
                          Eigen::Matrix<double, 1, 3>* H_p, Eigen::Matrix<double, 1, 1>* H_b) const {
    if (H_b) (*H_b)(0) = 1.0;
    return Residual(gnss::geometric_range_m(sat_, p, omega_, H_p) + b[0] - rho_);
  }

  double measured() const noexcept { return rho_; }
  const Eigen::Vector3d& satellite_position() const noexcept { return sat_; }
  /// ω_E of the Sagnac term (0: none).
  double earth_rotation_rate_radps() const noexcept { return omega_; }

 private:
  PseudorangeFactor(Key<Position> p, Key<ClockBias> b, double rho_m, const Eigen::Vector3d& sat_m,
                    double sigma_m, RobustKernel kernel, EarthRate rate)
      : Factor(p, b, NoiseModel<1>::isotropic(sigma_m), kernel), rho_(rho_m), sat_(sat_m), omega_(rate.omega_radps) {
    require_finite(rho_m, "pseudorange");
    require_finite(sat_m, "satellite position");
  }

  double rho_;
  Eigen::Vector3d sat_;
  double omega_;
};

}  // namespace canyon
