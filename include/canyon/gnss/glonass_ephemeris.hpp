// SPDX-License-Identifier: MIT
#pragma once
/// \file glonass_ephemeris.hpp
/// GLONASS broadcast ephemeris (FDMA navigation message, GLONASS ICD 5.1 Appendix A.3.1.2): a PZ-90
/// state vector at tb with the luni-solar acceleration, integrated with 4th-order Runge-Kutta under
/// the central field + J2 + Earth rotation; clock dt = -tau_n + gamma_n (t - tb).
///
/// The ICD's simplified algorithm works in an inertial frame; the equivalent ECEF equations of
/// motion used here (as RTKLIB does) include the centrifugal and Coriolis terms. Step 60 s:
/// against a 1 s step the difference over +-15 min is below 1 mm.

#include <cmath>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

struct GlonassEphemeris {
  SatId sat{System::GLONASS, 0};
  GpsTime toe;  ///< tb converted to GPST (RINEX gives it in UTC)
  GpsTime tof;  ///< message frame time converted to GPST
  int frequency_channel = 0;  ///< k in -7..+6
  int health = 0;             ///< Bn (RINEX health flag), 0 = healthy
  int age_days = 0;           ///< En
  double tau_n_s = 0.0;       ///< tau_n (RINEX stores -tau_n)
  double gamma_n = 0.0;       ///< relative frequency bias
  double dtau_s = 0.0;        ///< delta tau_n: G2 - G1 delay (s), RINEX 3.05 only
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< PZ-90 ECEF at tb
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  ///< luni-solar, ECEF

  bool healthy() const noexcept { return health == 0; }
};

namespace detail {
/// ECEF equations of motion (GLONASS ICD A.3.1.2, rotating frame): state x = (r, v).
inline void glonass_derivative(const double* x, const Eigen::Vector3d& acc, double* xdot) noexcept {
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  const double r3 = r2 * std::sqrt(r2);
  const double w2 = kGloOmegaE_radps * kGloOmegaE_radps;
  const double a = 1.5 * kGloJ2 * kGloMu_m3ps2 * kGloA_m * kGloA_m / r2 / r3;  // J2 term
  const double b = 5.0 * x[2] * x[2] / r2;
  const double c = -kGloMu_m3ps2 / r3 - a * (1.0 - b);
  xdot[0] = x[3];
  xdot[1] = x[4];
  xdot[2] = x[5];
  xdot[3] = (c + w2) * x[0] + 2.0 * kGloOmegaE_radps * x[4] + acc.x();
  xdot[4] = (c + w2) * x[1] - 2.0 * kGloOmegaE_radps * x[3] + acc.y();
  xdot[5] = (c - 2.0 * a) * x[2] + acc.z();
}

inline void glonass_rk4_step(double h, double* x, const Eigen::Vector3d& acc) noexcept {
  double k1[6], k2[6], k3[6], k4[6], w[6];
  glonass_derivative(x, acc, k1);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + 0.5 * h * k1[i];
  glonass_derivative(w, acc, k2);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + 0.5 * h * k2[i];
  glonass_derivative(w, acc, k3);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + h * k3[i];
  glonass_derivative(w, acc, k4);
  for (int i = 0; i < 6; ++i) x[i] += h * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
}
}  // namespace detail

inline constexpr double kGlonassIntegrationStep_s = 60.0;

/// Clock offset (s) at GPS time t: -tau_n + gamma_n (t - tb) (GLONASS ICD §3.3.3; t is satellite time).
inline double clock_bias_s(const GlonassEphemeris& eph, const GpsTime& t) noexcept {
  return -eph.tau_n_s + eph.gamma_n * (t - eph.toe);
}

/// Position/velocity (PZ-90 ~ WGS-84 at the decimetre level since PZ-90.11) and clock at GPS time t.
/// The relativistic correction is part of the broadcast tau_n (no separate term; ICD §3.3.3).
inline SatelliteOrbitClock evaluate(const GlonassEphemeris& eph, const GpsTime& t) noexcept {
  SatelliteOrbitClock out;
  double x[6] = {eph.position_m.x(), eph.position_m.y(), eph.position_m.z(),
                 eph.velocity_mps.x(), eph.velocity_mps.y(), eph.velocity_mps.z()};
  double tt = t - eph.toe;
  const double step = tt < 0.0 ? -kGlonassIntegrationStep_s : kGlonassIntegrationStep_s;
  while (std::fabs(tt) > 1e-9) {
    const double h = std::fabs(tt) < kGlonassIntegrationStep_s ? tt : step;
    detail::glonass_rk4_step(h, x, eph.acceleration_mps2);
    tt -= h;
  }
  out.position_m = Eigen::Vector3d(x[0], x[1], x[2]);
  out.velocity_mps = Eigen::Vector3d(x[3], x[4], x[5]);
  out.clock_bias_s = clock_bias_s(eph, t);
  out.clock_drift_sps = eph.gamma_n;
  return out;
}

/// GLONASS records are used within 30 min of tb (they are broadcast every 30 min; RTKLIB MAXDTOE_GLO).
inline double max_age_s(const GlonassEphemeris&) noexcept { return 1800.0; }

}  // namespace canyon::gnss
