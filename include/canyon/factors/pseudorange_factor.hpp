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
/// included here, with its Jacobian, unless the satellite position was already rotated (then pass
/// sagnac = false). The noise σ comes from elevation and C/N0 (the goGPS model the paper cites,
/// gnss/weighting.hpp).

#include <Eigen/Core>

#include "canyon/core/factor.hpp"
#include "canyon/factors/variables.hpp"

namespace canyon {

class PseudorangeFactor final : public Factor<PseudorangeFactor, 1, Position, ClockBias> {
 public:
  static constexpr double kSpeedOfLight_mps = 299792458.0;
  static constexpr double kOmegaEarth_radps = 7.2921151467e-5;  // WGS-84 / IS-GPS-200

  PseudorangeFactor(Key<Position> p, Key<ClockBias> b, double corrected_pseudorange_m,
                    const Eigen::Vector3d& sat_pos_ecef_m, double sigma_m, RobustKernel kernel = {},
                    bool sagnac = true)
      : Factor(p, b, NoiseModel<1>::isotropic(sigma_m), kernel),
        rho_(corrected_pseudorange_m),
        sat_(sat_pos_ecef_m),
        sagnac_(sagnac ? kOmegaEarth_radps / kSpeedOfLight_mps : 0.0) {
    require_finite(corrected_pseudorange_m, "pseudorange");
    require_finite(sat_pos_ecef_m, "satellite position");
  }

  Residual evaluate_error(const Eigen::Vector3d& p, const Eigen::Matrix<double, 1, 1>& b,
                          Eigen::Matrix<double, 1, 3>* H_p, Eigen::Matrix<double, 1, 1>* H_b) const {
    const Eigen::Vector3d d = sat_ - p;
    const double r = d.norm();
    if (H_p) {
      *H_p = -d.transpose() / r;  // −e_LOSᵀ
      (*H_p)(0) += -sagnac_ * sat_.y();
      (*H_p)(1) += sagnac_ * sat_.x();
    }
    if (H_b) (*H_b)(0) = 1.0;
    return Residual(r + sagnac_ * (sat_.x() * p.y() - sat_.y() * p.x()) + b[0] - rho_);
  }

  double measured() const noexcept { return rho_; }
  const Eigen::Vector3d& satellite_position() const noexcept { return sat_; }

 private:
  double rho_;
  Eigen::Vector3d sat_;
  double sagnac_;
};

}  // namespace canyon
