// SPDX-License-Identifier: MIT
#pragma once
/// \file pdr_calibration_factor.hpp
/// The PDR factor of eq. (13) with the PDR's own calibration estimated in the graph: a stride scale
/// s (StrideScale) that multiplies every step length and a heading offset ψ (HeadingOffset) that
/// adds to every step heading. The PDR displacement of an epoch interval, in the local East-North-Up
/// frame, d = Σ l_i (sin h_i, cos h_i, 0), becomes
///
///     Δp^ecef(s, ψ) = s · Rᵀ · R_U(ψ) · d,      R_U(ψ) = [  cos ψ  sin ψ  0 ]
///                                                       [ −sin ψ  cos ψ  0 ]
///                                                       [    0      0    1 ]
///
/// (R_U turns every heading h into h + ψ: l sin(h + ψ) = E cos ψ + N sin ψ, l cos(h + ψ) = N cos ψ −
/// E sin ψ), with R the ECEF-to-ENU rotation at the interval's reference position (eq. (11)). The
/// residual is that of eq. (13): e = (p_t − p_{t−1}) − Δp^ecef(s, ψ).
///
/// With s = 1 and ψ = 0 it is PdrFactor with Δp = Rᵀ d. The calibration is the only way a heading
/// that is relative to the device (no magnetometer) can enter the graph: ψ then absorbs the
/// unknown rotation from the device's reference to North.

#include <cmath>

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/factors/variables.hpp>

namespace canyon {

/// R_U(ψ) of the file comment: the rotation about the local Up axis that adds ψ to a heading.
inline Eigen::Matrix3d heading_rotation(double offset_rad) {
  const double c = std::cos(offset_rad), s = std::sin(offset_rad);
  Eigen::Matrix3d r;
  r << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

/// Calibrated PDR factor, eq. (13) with Δp = s · Rᵀ · R_U(ψ) · d (file comment), on
/// (Position_{t−1}, Position_t, StrideScale, HeadingOffset).
class CalibratedPdrFactor final
    : public Factor<CalibratedPdrFactor, 3, Position, Position, StrideScale, HeadingOffset> {
 public:
  using S = Eigen::Matrix<double, 1, 1>;
  using H31 = Eigen::Matrix<double, 3, 1>;
  /// `delta_enu_m`: the PDR displacement in ENU; `enu_to_ecef`: Rᵀ at the reference position.
  CalibratedPdrFactor(Key<Position> p_prev, Key<Position> p_next, Key<StrideScale> scale, Key<HeadingOffset> offset,
                      const Eigen::Vector3d& delta_enu_m, const Eigen::Matrix3d& enu_to_ecef, const NoiseModel<3>& noise,
                      RobustKernel kernel = {})
      : Factor(p_prev, p_next, scale, offset, noise, kernel), delta_enu_(delta_enu_m), enu_to_ecef_(enu_to_ecef) {
    require_finite(delta_enu_m, "PDR displacement (ENU)");
    if (!enu_to_ecef.allFinite()) throw Error("canyon: CalibratedPdrFactor: the ENU-to-ECEF rotation is not finite");
  }
  Residual evaluate_error(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const S& scale, const S& offset,
                          Eigen::Matrix3d* H0, Eigen::Matrix3d* H1, H31* Hs, H31* Hpsi) const {
    const double c = std::cos(offset[0]), s = std::sin(offset[0]);
    const double e = delta_enu_.x(), n = delta_enu_.y();
    const Eigen::Vector3d rotated(c * e + s * n, -s * e + c * n, delta_enu_.z());   // R_U(ψ) d
    const Eigen::Vector3d d_rotated(-s * e + c * n, -c * e - s * n, 0.0);          // ∂(R_U(ψ) d)/∂ψ
    if (H0) *H0 = -Eigen::Matrix3d::Identity();
    if (H1) H1->setIdentity();
    if (Hs) *Hs = -(enu_to_ecef_ * rotated);
    if (Hpsi) *Hpsi = -scale[0] * (enu_to_ecef_ * d_rotated);
    return (p1 - p0) - scale[0] * (enu_to_ecef_ * rotated);  // eq. (13), h(x) − z
  }
  const Eigen::Vector3d& delta_enu() const noexcept { return delta_enu_; }

 private:
  Eigen::Vector3d delta_enu_;
  Eigen::Matrix3d enu_to_ecef_;
};

}  // namespace canyon
