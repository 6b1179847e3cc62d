// SPDX-License-Identifier: MIT
#pragma once
/// \file satellite_state.hpp
/// Satellite state at signal transmission: from the receive time and the pseudorange, the
/// transmission time (corrected for the satellite clock by iteration), position, velocity, clock
/// bias and drift, the per-signal group delay, and the Earth-rotation (Sagnac) correction for the
/// signal travel time. Allocation-free.
///
/// Frames. `position_m` is in the ECEF frame of the *transmission* epoch (what the broadcast
/// model gives). A range to a receiver expressed in the ECEF frame of the *receive* epoch needs either
/// the rotation `to_receive_frame` (rotate the satellite by omega_e * tau about Z) or the first-order
/// term `sagnac_correction_m` (RTKLIB's geodist, gnss/range_model.hpp); both agree to < 1 mm.

#include <cmath>
#include <optional>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>

namespace canyon::gnss {

/// Group delay (s) to subtract from the broadcast clock offset for a code on `band`
/// (dt_band = dt_sv - group_delay). The broadcast clock of each system refers to a signal combination:
///  - GPS/QZSS LNAV: L1/L2 P(Y) iono-free; L1: TGD, L2: (f1/f2)^2 TGD (IS-GPS-200 §20.3.3.3.3.2).
///    L5 from LNAV has no ISC; (f1/f5)^2 TGD is used (exact for the iono-free model's L1/L2 scaling,
///    ~1 ns off the CNAV ISC_L5 value), documented approximation.
///  - Galileo: F/NAV clock refers to E1/E5a, I/NAV to E1/E5b (OS SIS ICD §5.1.5): E1 -> BGD of the
///    record's pair, E5a -> (f1/f5a)^2 BGD(E1,E5a), E5b -> (f1/f5b)^2 BGD(E1,E5b).
///  - BeiDou D1/D2: clock refers to B3I (BDS-SIS-ICD-B1I §5.2.4.10): B1I -> TGD1, B2I -> TGD2, B3I -> 0.
///    B1C/B2a need the CNAV1/CNAV2 TGDs, which D1/D2 do not carry: 0 is returned (a ~1-10 ns error).
///  - GLONASS: tau_n refers to G1; G2 -> delta tau_n.
inline double group_delay_s(const EphemerisRef& eph, Band band) noexcept {
  if (eph.glonass) return band == Band::G2 ? eph.glonass->dtau_s : 0.0;
  if (!eph.kepler) return 0.0;
  const KeplerEphemeris& e = *eph.kepler;
  const double f1 = kFreqL1_hz;
  switch (e.sat.system) {
    case System::GPS:
    case System::QZSS:
    case System::IRNSS:
      switch (band) {
        case Band::L1: return e.tgd_s[0];
        case Band::L2: return (f1 / kFreqL2_hz) * (f1 / kFreqL2_hz) * e.tgd_s[0];
        case Band::L5: return (f1 / kFreqL5_hz) * (f1 / kFreqL5_hz) * e.tgd_s[0];
        default: return e.tgd_s[0];
      }
    case System::Galileo: {
      const bool fnav = (e.data_source & (galileo_source::kFnavE5a | galileo_source::kClockE5aE1)) != 0 &&
                        (e.data_source & galileo_source::kClockE5bE1) == 0;
      switch (band) {
        case Band::E5a: return (f1 / kFreqL5_hz) * (f1 / kFreqL5_hz) * e.tgd_s[0];
        case Band::E5b: return (f1 / kFreqE5b_hz) * (f1 / kFreqE5b_hz) * e.tgd_s[1];
        default: return fnav ? e.tgd_s[0] : e.tgd_s[1];
      }
    }
    case System::BeiDou:
      switch (band) {
        case Band::B1I: return e.tgd_s[0];
        case Band::B2I: return e.tgd_s[1];
        default: return 0.0;
      }
    default: return 0.0;
  }
}

/// Everything about one satellite at the transmission of one signal.
struct SatelliteState {
  SatId sat;
  GpsTime transmit_time;  ///< GPST of transmission (satellite clock corrected)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< ECEF of transmit_time
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< ECEF (rotating frame) velocity
  double clock_bias_s = 0.0;   ///< satellite clock offset incl. relativistic term, no group delay
  double clock_drift_sps = 0.0;
  double group_delay_s = 0.0;  ///< for the band asked for; code clock = clock_bias_s - group_delay_s
  double relativistic_s = 0.0;  ///< part of clock_bias_s (Kepler systems)
  int iode = 0;                 ///< issue of data of the record used (GLONASS: tb / 900 s)
  GpsTime toe;                  ///< toe of the record used

  /// Clock offset of the code on the requested band (what multiplies c in the pseudorange model).
  double code_clock_bias_s() const noexcept { return clock_bias_s - group_delay_s; }
};

/// Rotation about Z by omega * dt: maps a vector given in the ECEF frame at epoch T into the ECEF
/// frame at epoch T + dt (the Earth has turned by omega dt meanwhile).
inline Eigen::Vector3d rotate_earth(const Eigen::Vector3d& v, double dt_s, double omega_radps) noexcept {
  const double th = omega_radps * dt_s, c = std::cos(th), s = std::sin(th);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}

/// The state expressed in the ECEF frame of the receive epoch (transmit + travel_time_s).
inline SatelliteState to_receive_frame(const SatelliteState& s, double travel_time_s) noexcept {
  SatelliteState r = s;
  const double w = earth_rotation_rate(s.sat.system);
  r.position_m = rotate_earth(s.position_m, travel_time_s, w);
  r.velocity_mps = rotate_earth(s.velocity_mps, travel_time_s, w);
  return r;
}

/// State of `eph` at the transmission of a signal received at `receive_time` (receiver time, GPST)
/// with pseudorange `pseudorange_m`: t_tx = t_rx - P/c - dt_sv(t_tx), iterated (3 iterations bring
/// dt_sv to < 1e-15 s since d(dt_sv)/dt ~ 1e-11). An error of the receiver clock of dt_r shifts
/// the transmit time by dt_r, i.e. the position by ~3.9 km/s * dt_r along track (1 ms -> 3.9 m):
/// pass the clock-corrected receive time if known. Precondition: `eph` is set and pseudorange_m is
/// finite (a non-finite value makes GpsTime throw canyon::Error).
inline SatelliteState satellite_state(const EphemerisRef& eph, SatId sat, const GpsTime& receive_time,
                                      double pseudorange_m, Band band) {
  SatelliteState st;
  st.sat = sat;
  const GpsTime t_nominal = receive_time - pseudorange_m / kSpeedOfLight_mps;
  double dts = 0.0;
  for (int i = 0; i < 3; ++i) dts = clock_bias_s(eph, t_nominal - dts);
  st.transmit_time = t_nominal - dts;
  const SatelliteOrbitClock oc = evaluate(eph, st.transmit_time);
  st.position_m = oc.position_m;
  st.velocity_mps = oc.velocity_mps;
  st.clock_bias_s = oc.clock_bias_s;
  st.clock_drift_sps = oc.clock_drift_sps;
  st.relativistic_s = oc.relativistic_s;
  st.group_delay_s = group_delay_s(eph, band);
  if (eph.kepler) {
    st.iode = eph.kepler->iode;
    st.toe = eph.kepler->toe;
  } else {
    st.iode = static_cast<int>(std::lround(eph.glonass->toe.glonass_tod_s() / 900.0));
    st.toe = eph.glonass->toe;
  }
  return st;
}

/// Same, choosing the ephemeris from the store; nothing when no usable record exists.
inline std::optional<SatelliteState> satellite_state(const EphemerisStore& store, SatId sat,
                                                     const GpsTime& receive_time, double pseudorange_m,
                                                     Band band, const EphemerisSelection& sel = {}) {
  if (!std::isfinite(pseudorange_m)) return std::nullopt;
  const GpsTime t_guess = receive_time - pseudorange_m / kSpeedOfLight_mps;
  const EphemerisRef eph = store.find(sat, t_guess, sel);
  if (!eph) return std::nullopt;
  return satellite_state(eph, sat, receive_time, pseudorange_m, band);
}

}  // namespace canyon::gnss
