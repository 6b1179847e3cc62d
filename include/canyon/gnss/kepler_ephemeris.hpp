// SPDX-License-Identifier: MIT
#pragma once
/// \file kepler_ephemeris.hpp
/// Broadcast Keplerian ephemerides of GPS LNAV, QZSS LNAV, Galileo I/NAV and F/NAV and BeiDou D1/D2:
/// satellite position, analytic velocity, clock bias and drift, and the group-delay terms.
///
/// The orbit model is IS-GPS-200 Table 20-IV for all four systems, with each system's own
/// gravitational constant and Earth rotation rate (constants.hpp), and the BeiDou GEO exception of
/// BDS-SIS-ICD-B1I §5.2.4.12 (orbit computed in an inertial-like frame, then rotated by -5 deg about X
/// and by omega_e * tk about Z). Velocities are the time derivatives of the same equations (as in
/// IS-GPS-200 Table 30-II's velocity addendum), not finite differences.

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

/// Galileo "data sources" word of RINEX 3 (OS SIS ICD / RINEX 3.04 Table A8): which message the
/// record came from and to which signal pair its clock refers.
namespace galileo_source {
inline constexpr std::uint32_t kInavE1B = 1u << 0;
inline constexpr std::uint32_t kFnavE5a = 1u << 1;
inline constexpr std::uint32_t kInavE5b = 1u << 2;
inline constexpr std::uint32_t kClockE5aE1 = 1u << 8;  ///< af0..af2/toc refer to the E5a,E1 pair (F/NAV)
inline constexpr std::uint32_t kClockE5bE1 = 1u << 9;  ///< af0..af2/toc refer to the E5b,E1 pair (I/NAV)
}  // namespace galileo_source

/// One broadcast Keplerian ephemeris + clock record.
struct KeplerEphemeris {
  SatId sat;
  GpsTime toe;  ///< reference time of ephemeris (full time, converted from the system's week/TOW)
  GpsTime toc;  ///< reference time of clock
  GpsTime ttr;  ///< transmission time of message (from RINEX), if known
  double toe_sow = 0.0;  ///< toe as seconds of week in the system's own time scale (enters Omega_k)
  int week = 0;          ///< week number as broadcast (GPS/GAL continuous GPS week in RINEX, BDT week for BDS)
  int iode = 0;          ///< IODE (GPS/QZSS), IODnav (Galileo), AODE (BeiDou)
  int iodc = 0;          ///< IODC (GPS/QZSS), AODC (BeiDou)
  int health = 0;        ///< SV health word as broadcast (0 = healthy for every system)
  double ura_m = 0.0;    ///< URA / SISA (m); Galileo SISA 'no accuracy prediction' is negative
  double fit_interval_h = 0.0;  ///< GPS/QZSS curve fit interval (h), 0 if not given (means 4 h)
  std::uint32_t data_source = 0;  ///< Galileo data-source bits (galileo_source), 0 otherwise

  // Clock (IS-GPS-200 §20.3.3.3.3.1).
  double af0_s = 0.0, af1_sps = 0.0, af2_sps2 = 0.0;
  /// Group delays (s): GPS/QZSS TGD in [0]; Galileo BGD(E1,E5a) in [0] and BGD(E1,E5b) in [1];
  /// BeiDou TGD1 (B1I-B3I) in [0] and TGD2 (B2I-B3I) in [1].
  double tgd_s[2] = {0.0, 0.0};

  // Orbit.
  double sqrt_a = 0.0, e = 0.0, i0_rad = 0.0, omega0_rad = 0.0, omega_rad = 0.0, m0_rad = 0.0;
  double delta_n_radps = 0.0, idot_radps = 0.0, omega_dot_radps = 0.0;
  double cuc_rad = 0.0, cus_rad = 0.0, crc_m = 0.0, crs_m = 0.0, cic_rad = 0.0, cis_rad = 0.0;

  /// Health as RTKLIB judges it: any set bit is unhealthy, except bit 0 for QZSS, which RTKLIB masks
  /// (satexclude: svh &= 0xFE). QZSS J03/J07 broadcast health 1 in the PolyU 2025 file and RTKLIB
  /// uses them (tests/gnss/ephemeris_test.cpp, RtklibTables).
  bool healthy() const noexcept { return (sat.system == System::QZSS ? (health & 0xFE) : health) == 0; }
  /// BeiDou GEO satellites (C01-C05, C59-C63) use the rotated orbit computation.
  bool is_beidou_geo() const noexcept {
    return sat.system == System::BeiDou && (sat.prn <= 5 || sat.prn >= 59);
  }
};

/// Satellite position/velocity (ECEF of the evaluation epoch) and clock from a broadcast ephemeris.
struct SatelliteOrbitClock {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double clock_bias_s = 0.0;    ///< satellite clock offset incl. relativistic correction, no group delay
  double clock_drift_sps = 0.0;  ///< its rate
  double relativistic_s = 0.0;  ///< the relativistic part -2 r.v / c^2 = F e sqrt(A) sin E, already in clock_bias_s
};

namespace detail {
struct KeplerConst {
  double mu, omega_e, f;
};
constexpr KeplerConst kepler_constants(System s) noexcept {
  switch (s) {
    case System::Galileo: return {kGalMu_m3ps2, kGalOmegaE_radps, kGalF};
    case System::BeiDou: return {kBdsMu_m3ps2, kBdsOmegaE_radps, kBdsF};
    default: return {kGpsMu_m3ps2, kGpsOmegaE_radps, kGpsF};  // GPS, QZSS, IRNSS
  }
}
}  // namespace detail

/// Eccentric anomaly of mean anomaly m (Newton iteration, |dE| < 1e-14 rad, i.e. < 0.3 um along track).
inline double solve_kepler(double m, double e) noexcept {
  double ek = m;
  for (int i = 0; i < 30; ++i) {
    const double d = (ek - e * std::sin(ek) - m) / (1.0 - e * std::cos(ek));
    ek -= d;
    if (std::fabs(d) < 1e-14) break;
  }
  return ek;
}

/// Position, velocity and clock of `eph` at GPS time `t` (satellite transmission time).
inline SatelliteOrbitClock evaluate(const KeplerEphemeris& eph, const GpsTime& t) noexcept {
  const auto k = detail::kepler_constants(eph.sat.system);
  SatelliteOrbitClock out;
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double tk = t - eph.toe;  // full times: no +-302400 s week-crossover fix needed
  const double n = std::sqrt(k.mu / (a * a * a)) + eph.delta_n_radps;
  const double m = eph.m0_rad + n * tk;
  const double ek = solve_kepler(m, eph.e);
  const double sin_e = std::sin(ek), cos_e = std::cos(ek);
  const double one_m_ecos = 1.0 - eph.e * cos_e;
  const double sq1e2 = std::sqrt(1.0 - eph.e * eph.e);
  const double nu = std::atan2(sq1e2 * sin_e, cos_e - eph.e);
  const double phi = nu + eph.omega_rad;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double du = eph.cus_rad * s2 + eph.cuc_rad * c2;
  const double dr = eph.crs_m * s2 + eph.crc_m * c2;
  const double di = eph.cis_rad * s2 + eph.cic_rad * c2;
  const double u = phi + du;
  const double r = a * one_m_ecos + dr;
  const double inc = eph.i0_rad + eph.idot_radps * tk + di;
  // Rates.
  const double e_dot = n / one_m_ecos;
  const double nu_dot = e_dot * sq1e2 / one_m_ecos;
  const double u_dot = nu_dot * (1.0 + 2.0 * (eph.cus_rad * c2 - eph.cuc_rad * s2));
  const double r_dot = a * eph.e * sin_e * e_dot + 2.0 * nu_dot * (eph.crs_m * c2 - eph.crc_m * s2);
  const double i_dot = eph.idot_radps + 2.0 * nu_dot * (eph.cis_rad * c2 - eph.cic_rad * s2);
  const double cu = std::cos(u), su = std::sin(u);
  const double xp = r * cu, yp = r * su;
  const double xp_dot = r_dot * cu - r * u_dot * su;
  const double yp_dot = r_dot * su + r * u_dot * cu;
  const double ci = std::cos(inc), si = std::sin(inc);

  // Omega_k (IS-GPS-200 Table 20-IV); BeiDou GEO: inertial-like, no Earth rotation term.
  const bool geo = eph.is_beidou_geo();
  const double omega_rate = geo ? eph.omega_dot_radps : eph.omega_dot_radps - k.omega_e;
  const double big_omega = eph.omega0_rad + omega_rate * tk - k.omega_e * eph.toe_sow;
  const double co = std::cos(big_omega), so = std::sin(big_omega);
  Eigen::Vector3d p(xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si);
  Eigen::Vector3d v(xp_dot * co - yp_dot * ci * so + yp * si * so * i_dot - omega_rate * p.y(),
                    xp_dot * so + yp_dot * ci * co - yp * si * co * i_dot + omega_rate * p.x(),
                    yp_dot * si + yp * ci * i_dot);
  if (geo) {
    // BDS-SIS-ICD-B1I §5.2.4.12: p = Rz(omega_e tk) Rx(-5 deg) p_G.
    constexpr double kCos5 = 0.99619469809174553, kSin5 = -0.087155742747658174;  // cos/sin(-5 deg)
    const double th = k.omega_e * tk, ct = std::cos(th), st = std::sin(th);
    const Eigen::Vector3d pg = p, vg = v;
    // Rx(phi) = [1 0 0; 0 cos sin; 0 -sin cos], Rz(phi) = [cos sin 0; -sin cos 0; 0 0 1].
    const Eigen::Vector3d px(pg.x(), kCos5 * pg.y() + kSin5 * pg.z(), -kSin5 * pg.y() + kCos5 * pg.z());
    const Eigen::Vector3d vx(vg.x(), kCos5 * vg.y() + kSin5 * vg.z(), -kSin5 * vg.y() + kCos5 * vg.z());
    p = Eigen::Vector3d(ct * px.x() + st * px.y(), -st * px.x() + ct * px.y(), px.z());
    v = Eigen::Vector3d(ct * vx.x() + st * vx.y() + k.omega_e * (-st * px.x() + ct * px.y()),
                        -st * vx.x() + ct * vx.y() + k.omega_e * (-ct * px.x() - st * px.y()), vx.z());
  }
  out.position_m = p;
  out.velocity_mps = v;

  // Clock (IS-GPS-200 §20.3.3.3.3.1), relativistic term dtr = F e sqrt(A) sin E.
  const double dt = t - eph.toc;
  out.relativistic_s = k.f * eph.e * eph.sqrt_a * sin_e;
  out.clock_bias_s = eph.af0_s + eph.af1_sps * dt + eph.af2_sps2 * dt * dt + out.relativistic_s;
  out.clock_drift_sps = eph.af1_sps + 2.0 * eph.af2_sps2 * dt + k.f * eph.e * eph.sqrt_a * cos_e * e_dot;
  return out;
}

/// Clock offset only (cheap; used to iterate the transmission time). Includes the relativistic term.
inline double clock_bias_s(const KeplerEphemeris& eph, const GpsTime& t) noexcept {
  const auto k = detail::kepler_constants(eph.sat.system);
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double tk = t - eph.toe;
  const double n = std::sqrt(k.mu / (a * a * a)) + eph.delta_n_radps;
  const double ek = solve_kepler(eph.m0_rad + n * tk, eph.e);
  const double dt = t - eph.toc;
  return eph.af0_s + eph.af1_sps * dt + eph.af2_sps2 * dt * dt + k.f * eph.e * eph.sqrt_a * std::sin(ek);
}

/// Maximum |t - toe| (s) for which a broadcast record is used (as RTKLIB's MAXDTOE*): GPS/QZSS/IRNSS
/// 2 h (or half the fit interval if longer), Galileo 4 h, BeiDou 6 h.
inline double max_age_s(const KeplerEphemeris& eph) noexcept {
  switch (eph.sat.system) {
    case System::Galileo: return 14400.0;
    case System::BeiDou: return 21600.0;
    default: {
      const double fit = eph.fit_interval_h > 0.0 ? eph.fit_interval_h * 1800.0 : 0.0;
      return fit > 7200.0 ? fit : 7200.0;
    }
  }
}

}  // namespace canyon::gnss
