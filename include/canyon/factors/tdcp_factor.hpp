// SPDX-License-Identifier: MIT
#pragma once
/// \file tdcp_factor.hpp
/// Time-differenced carrier-phase (TDCP) factor between epochs k − 1 and k for one satellite and
/// one signal whose phase is continuous (gnss/carrier_continuity.hpp):
///
///   λ (Φ_k − Φ_{k−1}) = ρ_k(p_k) − ρ_{k−1}(p_{k−1}) + (δ_k − δ_{k−1}) + c ΔE − c (dt^s_k − dt^s_{k−1}) + ε
///
///   e = ρ_k(p_k) − ρ_{k−1}(p_{k−1}) + δ_k − δ_{k−1} − y,   y = λΔΦ + c Δdt^s − c ΔE,
///
/// with ρ the range model of eq. (3) (gnss/range_model.hpp: ‖p^s − p_r‖ plus the Sagnac term, the
/// satellite at each epoch's own transmission time), δ the receiver clock bias of the satellite's
/// constellation in the pseudoranges (m), c Δdt^s the change of the satellite clock (relativistic
/// term included; the group delay is constant and cancels) and c ΔE the change of the clock estimate
/// the receiver removed from its pseudoranges but not from its phase (Android steering:
/// gnss::ObsEpoch::receiver_clock_steering_s; 0 for RINEX). The integer ambiguity cancels because
/// the phase is continuous; no ambiguity is estimated.
///
/// Neglected (the model has no atmosphere): over Δt = 1 s the tropospheric delay changes by
/// ≤ 5 mm at 15° elevation (Saastamoinen 2.3 m / sin E, elevation rate ≈ 1.5e-4 rad/s of a GPS
/// satellite: 2.3 cos E / sin² E · 1.5e-4 ≈ 5 mm/s; 1.3 mm/s at 30°) and the ionospheric one by
/// ≈ 1.6 mm on L1 per 0.01 TECU/s of slant TEC change (quiet conditions), both below the phone's
/// phase noise and multipath (cm).
///
/// Jacobians: ∂e/∂p_k = ∂ρ_k/∂p (−e_LOS,kᵀ plus the Sagnac part), ∂e/∂p_{k−1} = −∂ρ_{k−1}/∂p,
/// ∂e/∂δ_k = 1, ∂e/∂δ_{k−1} = −1.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include <canyon/core/factor.hpp>
#include <canyon/factors/variables.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

class TdcpFactor final : public Factor<TdcpFactor, 1, Position, Position, ClockBias, ClockBias> {
 public:
  /// `delta_phase_m`: λ (Φ_k − Φ_{k−1}); `sat_clock_change_m`: c (dt^s_k − dt^s_{k−1});
  /// `sat_prev_m`, `sat_now_m`: the satellite at the two transmission times (ECEF of transmission);
  /// `steering_step_m`: c ΔE, the receiver's clock steering between the epochs; the ω_E of `system`.
  TdcpFactor(Key<Position> p_prev, Key<Position> p_now, Key<ClockBias> b_prev, Key<ClockBias> b_now,
             double delta_phase_m, double sat_clock_change_m, const Eigen::Vector3d& sat_prev_m,
             const Eigen::Vector3d& sat_now_m, gnss::System system, double sigma_m, RobustKernel kernel = {},
             double steering_step_m = 0.0)
      : Factor(p_prev, p_now, b_prev, b_now, NoiseModel<1>::isotropic(sigma_m), kernel),
        y_(delta_phase_m + sat_clock_change_m - steering_step_m),
        sat_prev_(sat_prev_m),
        sat_now_(sat_now_m),
        omega_(gnss::earth_rotation_rate(system)) {
    require_finite(delta_phase_m, "carrier-phase change");
    require_finite(sat_clock_change_m, "satellite clock change");
    require_finite(steering_step_m, "receiver clock steering step");
    require_finite(sat_prev_m, "satellite position at the earlier epoch");
    require_finite(sat_now_m, "satellite position at the later epoch");
  }

  using S = Eigen::Matrix<double, 1, 1>;
  using Row3 = Eigen::Matrix<double, 1, 3>;
  Residual evaluate_error(const Eigen::Vector3d& p_prev, const Eigen::Vector3d& p_now, const S& b_prev, const S& b_now,
                          Row3* H_pprev, Row3* H_pnow, S* H_bprev, S* H_bnow) const {
    if (H_bprev) (*H_bprev)(0) = -1.0;
    if (H_bnow) (*H_bnow)(0) = 1.0;
    const double r_prev = gnss::geometric_range_m(sat_prev_, p_prev, omega_, H_pprev);
    const double r_now = gnss::geometric_range_m(sat_now_, p_now, omega_, H_pnow);
    if (H_pprev) *H_pprev = -*H_pprev;
    return Residual((r_now - r_prev) + (b_now[0] - b_prev[0]) - y_);
  }

  /// y = λΔΦ + c Δdt^s − c ΔE: what ρ_k − ρ_{k−1} + δ_k − δ_{k−1} should equal, m.
  double measured() const noexcept { return y_; }
  const Eigen::Vector3d& satellite_position_prev() const noexcept { return sat_prev_; }
  const Eigen::Vector3d& satellite_position_now() const noexcept { return sat_now_; }

 private:
  double y_;
  Eigen::Vector3d sat_prev_, sat_now_;
  double omega_;
};

}  // namespace canyon
