// SPDX-License-Identifier: MIT
#pragma once
/// \file gnss_models.hpp
/// The GNSS measurement models and measurement selection shared by the methods, written once so that
/// the EKF-PDR baseline and the factor-graph methods predict a measurement in exactly the same way.
///
///  - pseudorange (paper eq. (3)):  h = ‖p^s − p_r‖ + s(p_r) + δ_r,  s = ω_E/c (x^s y_r − y^s x_r);
///  - range rate  (paper eq. (6)):  rr = e_LOSᵀ (v^s − v_r) + ṡ + δ̇_r,  ṡ = ω_E/c (v^s_x y_r + x^s v_{r,y}
///    − v^s_y x_r − y^s v_{r,x}) (the time derivative of the range model, the sign convention of
///    factors/doppler_factor.hpp, not eq. (6) as printed).
/// p^s, v^s: satellite at transmission in the ECEF frame of transmission (gnss/satellite_state.hpp).
/// Both are the one range model gnss/range_model.hpp: called with a PreparedMeasurement they use the
/// ω_E of its system, as PseudorangeFactor / DopplerFactor do when built from one; called with bare
/// vectors, GPS's ω_E (the ICDs' rates move the Sagnac term by < 1 µm). tests/methods/ekf_test.cpp
/// checks value and Jacobians against the two factors.
///
/// Selection (paper §II): a prepared measurement is used by a method when the front end found it usable
/// (ephemeris, frequency, masks; SPP's own outlier decision is NOT applied: a method sees the NLOS
/// measurements and must cope with them) and it passes the method's elevation and C/N0 masks.
/// Depends on gnss/ and method_config.hpp only (no factor-graph engine).

#include <cmath>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

namespace detail {
/// Receiver clock index of a constellation: QZSS shares the GPS clock (same time system).
inline int clock_index(gnss::System s) {
  return s == gnss::System::QZSS ? static_cast<int>(gnss::System::GPS) : static_cast<int>(s);
}
}  // namespace detail

/// ω_E / c of the range model with GPS's ω_E (s⁻¹ · s/m = 1/m).
inline constexpr double kSagnacRate_per_m = gnss::kGpsOmegaE_radps / gnss::kSpeedOfLight_mps;

/// ‖p^s − p‖ + s(p) of a prepared measurement, its system's ω_E (gnss/spp_measurements.hpp).
using gnss::modelled_range_m;
/// e_LOSᵀ (v^s − v) + ṡ of a prepared measurement, its system's ω_E (gnss/spp_measurements.hpp).
using gnss::modelled_range_rate_mps;

/// ‖p^s − p‖ + s(p): the pseudorange model without the receiver clock (eq. (3)), GPS's ω_E; `H_p` its
/// gradient.
inline double modelled_range_m(const Eigen::Vector3d& sat_p, const Eigen::Vector3d& p,
                               Eigen::Matrix<double, 1, 3>* H_p = nullptr) noexcept {
  return gnss::geometric_range_m(sat_p, p, gnss::kGpsOmegaE_radps, H_p);
}

/// e_LOSᵀ (v^s − v) + ṡ: the range-rate model without the clock drift (eq. (6)), GPS's ω_E, with its
/// gradients.
inline double modelled_range_rate_mps(const Eigen::Vector3d& sat_p, const Eigen::Vector3d& sat_v,
                                      const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      Eigen::Matrix<double, 1, 3>* H_p = nullptr,
                                      Eigen::Matrix<double, 1, 3>* H_v = nullptr) noexcept {
  return gnss::geometric_range_rate_mps(sat_p, sat_v, p, v, gnss::kGpsOmegaE_radps, H_p, H_v);
}

/// The prepared measurement's pseudorange passes the front end and the method's masks at elevation
/// `elevation_rad` (the method's own receiver position; NaN: the front end's elevation is used).
inline bool pseudorange_selected(const gnss::PreparedMeasurement& m, const MethodConfig& c,
                                 double elevation_rad) noexcept {
  if (!m.usable()) return false;
  if (!std::isfinite(m.corrected_pseudorange_m) || !(m.sigma_m > 0.0) || !std::isfinite(m.sigma_m)) return false;
  if (!m.satellite.position_m.allFinite()) return false;
  const double el = std::isfinite(elevation_rad) ? elevation_rad : m.elevation_rad;
  if (std::isfinite(el) && el < c.elevation_mask_deg * gnss::kDegToRad) return false;
  if (std::isfinite(m.cn0_dbhz) && m.cn0_dbhz < c.cn0_mask_dbhz) return false;
  return true;
}

/// Same for the range rate (the pseudorange's selection, a finite rate and satellite velocity, use_doppler).
inline bool range_rate_selected(const gnss::PreparedMeasurement& m, const MethodConfig& c,
                                double elevation_rad) noexcept {
  return c.use_doppler && pseudorange_selected(m, c, elevation_rad) && std::isfinite(m.corrected_range_rate_mps) &&
         m.satellite.velocity_mps.allFinite();
}

/// σ of the corrected pseudorange (eq. (4)) × pseudorange_sigma_scale: the front end's σ with the
/// broadcast-model terms (pseudorange_model_variance, canyon's default) or its goGPS σ alone (paper).
inline double pseudorange_sigma_m(const gnss::PreparedMeasurement& m, const MethodConfig& c) noexcept {
  const double s = !c.pseudorange_model_variance && std::isfinite(m.receiver_sigma_m) ? m.receiver_sigma_m : m.sigma_m;
  return s * c.pseudorange_sigma_scale;
}

/// σ of the corrected range rate (eq. (7)) by doppler_sigma_source: `reported`, the source's own σ
/// (Android), else as `gogps`; `gogps`, doppler_sigma_mps · √q with q the goGPS cofactor of the
/// measurement (weighting.hpp; q = 1 when the front end has none); `fixed`, doppler_sigma_mps. Then
/// divided by √doppler_weight_factor (paper §III-B: "Σ^D is multiplied by a fixed coefficient valued
/// at 10, which means larger weightings": information × 10).
inline double range_rate_sigma_mps(const gnss::PreparedMeasurement& m, const MethodConfig& c) noexcept {
  const double q = std::isfinite(m.cofactor) && m.cofactor > 0.0 ? m.cofactor : 1.0;
  double s = c.doppler_sigma_mps * std::sqrt(q);
  if (c.doppler_sigma_source == "fixed") s = c.doppler_sigma_mps;
  else if (c.doppler_sigma_source == "reported" && std::isfinite(m.reported_rate_sigma_mps) && m.reported_rate_sigma_mps > 0.0)
    s = m.reported_rate_sigma_mps;
  const double f = c.doppler_weight_factor > 0.0 ? c.doppler_weight_factor : 1.0;
  return s / std::sqrt(f);
}

}  // namespace canyon::methods
