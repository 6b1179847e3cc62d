// SPDX-License-Identifier: MIT
#pragma once
/// \file gnss_measurements.hpp
/// Simulated phone GNSS measurements: for each epoch and each satellite of the broadcast
/// ephemerides, the true range (canyon's own model: satellite at the transmit time, Sagnac term,
/// gnss/satellite_state.hpp), the satellite code clock from the ephemeris (clock - group delay),
/// Klobuchar (GPS coefficients, scaled to each carrier as phones' derived data do) and Saastamoinen
/// delays, the receiver clock, then the city: LOS (multipath), NLOS (reflected path's extra delay
/// and its rate, city.hpp) or lost; C/N0 and noise from C/N0 and elevation.
///
///   rho = |r_s(t_tx) - r_r| + Sagnac + c (dt_r - (dt_s - T_gd)) + I + T + [delta_NLOS] + m + e       (paper eq. (3))
///   rho_dot = e_LOS.(v_s - v_r) + Sagnac rate + c (dt_r' - dt_s') + [d delta / dt] + e_d            (paper eq. (6))
/// rho_dot is Android's uncorrected pseudorange rate (receiver and satellite clock drifts included).

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/troposphere.hpp>
#include <canyon/sim/city.hpp>
#include <canyon/sim/random.hpp>
#include <canyon/sim/settings.hpp>
#include <canyon/sim/walk.hpp>

namespace canyon::sim {

enum class Propagation : std::uint8_t { los, los_multipath, nlos };

/// One simulated signal at one epoch, with every term of its error budget.
struct SimSignal {
  gnss::SatId sat;
  gnss::Band band = gnss::Band::L1;
  double carrier_frequency_hz = gnss::kFreqL1_hz;
  int glonass_channel = 0;
  double pseudorange_m = 0.0;       ///< what the log holds
  double pseudorange_rate_mps = 0.0;
  double cn0_dbhz = 0.0;
  double pseudorange_sigma_m = 0.0, pseudorange_rate_sigma_mps = 0.0;
  Propagation propagation = Propagation::los;
  double range_m = 0.0;             ///< geometric incl. Sagnac
  double satellite_clock_m = 0.0;   ///< c (dt_s - T_gd)
  double iono_m = 0.0, tropo_m = 0.0;
  double nlos_delay_m = 0.0, nlos_delay_rate_mps = 0.0;
  double multipath_m = 0.0, noise_m = 0.0, doppler_noise_mps = 0.0;
  double elevation_deg = 0.0, azimuth_deg = 0.0;
  gnss::GpsTime transmit_time;
};

/// One epoch: the true time of reception, the receiver clock, the signals.
struct SimEpoch {
  gnss::GpsTime time;               ///< true GPS time of reception
  double clock_bias_s = 0.0;        ///< receiver clock offset dt_r (receiver time - true time)
  double clock_drift_sps = 0.0;
  double reported_drift_nsps = 0.0;  ///< the phone's DriftNanosPerSecond
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Zero();
  std::size_t visible = 0, blocked_lost = 0, weak_lost = 0;  ///< above the mask; lost to buildings; lost as too weak
  std::vector<SimSignal> signals;
};

namespace detail {
inline gnss::Band primary_band(gnss::System s) {
  switch (s) {
    case gnss::System::Galileo: return gnss::Band::E1;
    case gnss::System::BeiDou: return gnss::Band::B1I;
    case gnss::System::GLONASS: return gnss::Band::G1;
    default: return gnss::Band::L1;
  }
}
inline std::optional<gnss::Band> second_band(gnss::System s) {
  switch (s) {
    case gnss::System::GPS: case gnss::System::QZSS: return gnss::Band::L5;
    case gnss::System::Galileo: return gnss::Band::E5a;
    default: return std::nullopt;
  }
}
/// Klobuchar defaults (when a nav file has none): the coefficients of the bundled Nagoya file.
inline gnss::KlobucharCoefficients default_klobuchar() {
  gnss::KlobucharCoefficients k;
  k.alpha = {1.8626e-08, 2.2352e-08, -1.1921e-07, -5.9605e-08};
  k.beta = {1.2902e+05, 1.6384e+05, -1.9661e+05, -2.6214e+05};
  return k;
}
}  // namespace detail

/// Per-satellite persistent state (offsets and correlated errors).
struct SatelliteChannel {
  double cn0_offset_db = 0.0;
  double nlos_loss_db = 0.0;
  GaussMarkov multipath[2];
  GaussMarkov cn0[2];
};

/// Generates every epoch of the scenario.
class GnssMeasurementSimulator {
 public:
  GnssMeasurementSimulator(const ScenarioSettings& s, const gnss::EphemerisStore& store,
                           const gnss::KlobucharCoefficients& iono, const City& city)
      : s_(s), store_(store), iono_(iono.valid() ? iono : detail::default_klobuchar()), city_(city), rng_(s.seed, 501),
        clock_rng_(s.seed, 502) {
    origin_geo_ = gnss::Geodetic{s.site.lat_deg * gnss::kDegToRad, s.site.lon_deg * gnss::kDegToRad, s.site.ground_height_m};
    origin_ecef_ = gnss::geodetic_to_ecef(origin_geo_);
    r_enu_ = gnss::ecef_to_enu_rotation(origin_geo_.lat_rad, origin_geo_.lon_rad);
    for (gnss::SatId sat : store.satellites()) {
      bool want = false;
      for (gnss::System sys : s.gnss.systems) want = want || sys == sat.system;
      if (want) sats_.push_back(sat);
    }
    clock_bias_s_ = clock_rng_.uniform(-1.0, 1.0) * s.gnss.clock_offset_max_ns * 1e-9;
    clock_drift_sps_ = clock_rng_.normal(s.gnss.clock_drift_sigma_nsps) * 1e-9;
  }

  const Eigen::Vector3d& origin_ecef() const noexcept { return origin_ecef_; }
  Eigen::Vector3d enu_to_ecef(const Eigen::Vector3d& enu) const { return origin_ecef_ + r_enu_.transpose() * enu; }
  Eigen::Vector3d enu_to_ecef_vector(const Eigen::Vector3d& v) const { return r_enu_.transpose() * v; }

  /// The epoch at true time t (seconds dt_s after the previous call: clock propagation).
  SimEpoch epoch(const gnss::GpsTime& t, const Eigen::Vector3d& pos_enu, const Eigen::Vector3d& vel_enu, double dt_s) {
    if (dt_s > 0.0) propagate_clock(dt_s);
    SimEpoch e = receiver_clock_at(t);
    const ReceiverAt rx = receiver_at(t, pos_enu, vel_enu);
    e.position_ecef_m = rx.ecef_m;
    e.velocity_ecef_mps = rx.vel_ecef_mps;
    for (gnss::SatId sat : sats_) add_satellite(e, sat, rx);
    return e;
  }

 private:
  /// The receiver at one epoch, in the frames the signal model needs.
  struct ReceiverAt {
    gnss::GpsTime t;  ///< true time of reception
    Eigen::Vector3d pos_enu, vel_enu, ecef_m, vel_ecef_mps;
    gnss::Geodetic geo;
    Eigen::Matrix3d r_enu;  ///< ECEF -> local ENU at the receiver
  };

  /// One satellite seen from the receiver: orbit and clock at the transmit time, the range with the
  /// Sagnac term, the direction, the city's verdict on the path and the range rate.
  struct SatelliteView {
    gnss::EphemerisRef eph;
    double omega_radps = 0.0;  ///< the system's Earth rotation rate
    gnss::GpsTime t_tx;
    gnss::SatelliteOrbitClock oc;
    double range_m = 0.0;
    gnss::AzEl ae;
    bool los = false;
    std::optional<Reflection> reflection;
    double range_rate_mps = 0.0;  ///< without the clocks
    double sin_el = 0.1;          ///< sin(elevation), at least 0.1 (multipath scaling)
  };

  /// Clock: the offset integrates the drift over dt_s; the drift is a random walk.
  void propagate_clock(double dt_s) {
    const double drift0 = clock_drift_sps_;
    clock_drift_sps_ += clock_rng_.normal(s_.gnss.clock_drift_walk_nsps_per_sqrt_s * 1e-9 * std::sqrt(dt_s));
    clock_bias_s_ += 0.5 * (drift0 + clock_drift_sps_) * dt_s;
  }

  /// A new epoch at t carrying the receiver clock and the phone's reported (noisy) drift.
  SimEpoch receiver_clock_at(const gnss::GpsTime& t) {
    SimEpoch e;
    e.time = t;
    e.clock_bias_s = clock_bias_s_;
    e.clock_drift_sps = clock_drift_sps_;
    e.reported_drift_nsps = clock_drift_sps_ * 1e9 + clock_rng_.normal(0.5);
    return e;
  }

  ReceiverAt receiver_at(const gnss::GpsTime& t, const Eigen::Vector3d& pos_enu, const Eigen::Vector3d& vel_enu) const {
    ReceiverAt rx;
    rx.t = t;
    rx.pos_enu = pos_enu;
    rx.vel_enu = vel_enu;
    rx.ecef_m = enu_to_ecef(pos_enu);
    rx.vel_ecef_mps = enu_to_ecef_vector(vel_enu);
    rx.geo = gnss::ecef_to_geodetic(rx.ecef_m);
    rx.r_enu = gnss::ecef_to_enu_rotation(rx.geo.lat_rad, rx.geo.lon_rad);
    return rx;
  }

  /// The satellite's orbit at its transmit time, found by iterating on the geometric range
  /// (satellite clock applied to the signal's sv time); nullopt without an ephemeris.
  std::optional<SatelliteView> satellite_view(gnss::SatId sat, const ReceiverAt& rx) const {
    constexpr double c = gnss::kSpeedOfLight_mps;
    SatelliteView v;
    v.eph = store_.find(sat, rx.t);
    if (!v.eph) return std::nullopt;
    v.omega_radps = gnss::earth_rotation_rate(sat.system);
    double tau = 0.07;
    for (int it = 0; it < 4; ++it) {
      v.t_tx = rx.t - tau;
      v.oc = gnss::evaluate(v.eph, v.t_tx);
      tau = gnss::geometric_range_m(v.oc.position_m, rx.ecef_m, v.omega_radps) / c;
    }
    v.range_m = gnss::geometric_range_m(v.oc.position_m, rx.ecef_m, v.omega_radps);
    v.ae = gnss::azimuth_elevation(rx.ecef_m, rx.geo, v.oc.position_m);
    return v;
  }

  /// Range rate (paper eq. (6) without the clocks): LOS projection of the relative velocity plus
  /// the Sagnac rate.
  static double range_rate_mps(const SatelliteView& v, const ReceiverAt& rx) {
    constexpr double c = gnss::kSpeedOfLight_mps;
    const Eigen::Vector3d& r = rx.ecef_m;
    const Eigen::Vector3d& vr = rx.vel_ecef_mps;
    const Eigen::Vector3d los_ecef = (v.oc.position_m - r).normalized();
    return los_ecef.dot(v.oc.velocity_mps - vr) +
           v.omega_radps / c *
               (v.oc.velocity_mps.y() * r.x() + v.oc.position_m.y() * vr.x() - v.oc.velocity_mps.x() * r.y() -
                v.oc.position_m.x() * vr.y());
  }

  /// The signals of one satellite above the mask: counted as visible, then lost to the buildings,
  /// lost as too weak on every band, or added to `e`.
  void add_satellite(SimEpoch& e, gnss::SatId sat, const ReceiverAt& rx) {
    const auto& g = s_.gnss;
    std::optional<SatelliteView> v = satellite_view(sat, rx);
    if (!v) return;
    if (v->ae.elevation_rad < g.elevation_mask_deg * gnss::kDegToRad) return;
    ++e.visible;
    const Eigen::Vector3d u_enu = (rx.r_enu * (v->oc.position_m - rx.ecef_m)).normalized();
    SatelliteChannel& ch = channel(sat);
    v->los = city_.line_of_sight(rx.pos_enu, u_enu);
    v->reflection = city_.reflection(rx.pos_enu, u_enu, rx.vel_enu);
    if (!v->los && !v->reflection) {
      ++e.blocked_lost;
      return;
    }
    v->range_rate_mps = range_rate_mps(*v, rx);
    v->sin_el = std::max(std::sin(v->ae.elevation_rad), 0.1);
    const int nb = g.dual_frequency && detail::second_band(sat.system) ? 2 : 1;
    bool any = false;
    for (int bi = 0; bi < nb; ++bi) {
      std::optional<SimSignal> sg = band_signal(e, sat, bi, *v, rx, ch);
      if (!sg) continue;
      e.signals.push_back(*sg);
      any = true;
    }
    if (!any) ++e.weak_lost;
  }

  /// The deterministic terms of the signal on band `bi` (0 primary, 1 second): carrier, range,
  /// satellite clock minus group delay, ionosphere scaled to the carrier, troposphere.
  SimSignal signal_terms(gnss::SatId sat, int bi, const SatelliteView& v, const ReceiverAt& rx) const {
    const auto& g = s_.gnss;
    constexpr double c = gnss::kSpeedOfLight_mps;
    const gnss::Band band = bi == 0 ? detail::primary_band(sat.system) : *detail::second_band(sat.system);
    int k = 0;
    if (sat.system == gnss::System::GLONASS) k = store_.glonass_channel(sat).value_or(0);
    const double f = gnss::band_frequency_hz(band, k);
    SimSignal sg;
    sg.sat = sat;
    sg.band = band;
    sg.carrier_frequency_hz = f;
    sg.glonass_channel = k;
    sg.transmit_time = v.t_tx;
    sg.elevation_deg = v.ae.elevation_rad * gnss::kRadToDeg;
    sg.azimuth_deg = v.ae.azimuth_rad * gnss::kRadToDeg;
    sg.range_m = v.range_m;
    sg.satellite_clock_m = c * (v.oc.clock_bias_s - gnss::group_delay_s(v.eph, band));
    sg.iono_m =
        g.ionosphere ? gnss::scale_iono_delay(gnss::klobuchar_delay_m(iono_, rx.geo, v.ae, rx.t), gnss::kFreqL1_hz, f) : 0.0;
    sg.tropo_m = g.troposphere ? gnss::saastamoinen_delay_m(rx.geo, v.ae.elevation_rad) : 0.0;
    return sg;
  }

  /// C/N0 before tracking (elevation profile, satellite offset, correlated noise, band and system
  /// offsets, NLOS loss); sets the propagation and, for NLOS, the reflected path's delay and rate.
  double received_cn0_dbhz(SimSignal& sg, int bi, const SatelliteView& v, SatelliteChannel& ch) {
    const auto& g = s_.gnss;
    double cn0 = g.cn0_los_min_dbhz + (g.cn0_los_max_dbhz - g.cn0_los_min_dbhz) * std::sin(v.ae.elevation_rad) +
                 ch.cn0_offset_db + ch.cn0[bi].step(rng_, g.cn0_noise_db, 2.0, 1.0 / g.rate_hz);
    if (bi == 1) cn0 += g.cn0_l5_offset_db;
    if (sg.sat.system == gnss::System::BeiDou) cn0 += g.cn0_beidou_offset_db;
    if (v.los) {
      sg.propagation = v.reflection ? Propagation::los_multipath : Propagation::los;
    } else {
      sg.propagation = Propagation::nlos;
      cn0 -= ch.nlos_loss_db;
      sg.nlos_delay_m = v.reflection->extra_path_m;
      sg.nlos_delay_rate_mps = v.reflection->extra_path_rate_mps;
    }
    return cn0;
  }

  /// Sigmas from the logged C/N0, then the multipath, code noise and Doppler noise draws.
  void draw_errors(SimSignal& sg, int bi, const SatelliteView& v, SatelliteChannel& ch) {
    const auto& g = s_.gnss;
    const double scale = std::pow(10.0, (45.0 - sg.cn0_dbhz) / 20.0);
    sg.pseudorange_sigma_m = std::min(g.code_sigma_at_45_m * scale, g.code_sigma_max_m);
    sg.pseudorange_rate_sigma_mps = std::min(g.doppler_sigma_at_45_mps * scale, g.doppler_sigma_max_mps);
    const double mp_sigma = g.multipath_sigma_at_45_m * scale / v.sin_el * (sg.propagation == Propagation::los ? 1.0 : 2.0);
    sg.multipath_m = ch.multipath[bi].step(rng_, mp_sigma, g.multipath_tau_s, 1.0 / g.rate_hz);
    sg.noise_m = rng_.normal(sg.pseudorange_sigma_m);
    if (sg.propagation == Propagation::nlos) sg.noise_m += rng_.normal(g.nlos_extra_sigma_m);
    sg.doppler_noise_mps = rng_.normal(sg.pseudorange_rate_sigma_mps);
    if (sg.propagation == Propagation::nlos) sg.doppler_noise_mps += rng_.normal(g.nlos_doppler_extra_sigma_mps);
  }

  /// The signal on band `bi` as the log holds it (paper eqs. (3) and (6)); nullopt when its C/N0 is
  /// below the tracking threshold.
  std::optional<SimSignal> band_signal(const SimEpoch& e, gnss::SatId sat, int bi, const SatelliteView& v,
                                       const ReceiverAt& rx, SatelliteChannel& ch) {
    constexpr double c = gnss::kSpeedOfLight_mps;
    SimSignal sg = signal_terms(sat, bi, v, rx);
    const double cn0 = received_cn0_dbhz(sg, bi, v, ch);
    if (cn0 < s_.gnss.tracking_threshold_dbhz) return std::nullopt;
    sg.cn0_dbhz = std::round(cn0 * 100.0) / 100.0;  // as the log holds it (2 decimals)
    draw_errors(sg, bi, v, ch);
    sg.pseudorange_m = v.range_m + c * e.clock_bias_s - sg.satellite_clock_m + sg.iono_m + sg.tropo_m + sg.nlos_delay_m +
                       sg.multipath_m + sg.noise_m;
    sg.pseudorange_rate_mps =
        v.range_rate_mps + c * (e.clock_drift_sps - v.oc.clock_drift_sps) + sg.nlos_delay_rate_mps + sg.doppler_noise_mps;
    return sg;
  }

  SatelliteChannel& channel(gnss::SatId sat) {
    auto it = channels_.find(sat);
    if (it != channels_.end()) return it->second;
    // Per-satellite draws from a stream of their own: adding a system does not reshuffle the others.
    Rng r(s_.seed, 600 + static_cast<std::uint64_t>(gnss::dense_index(sat)));
    SatelliteChannel ch;
    ch.cn0_offset_db = r.normal(s_.gnss.cn0_satellite_sigma_db);
    ch.nlos_loss_db = r.uniform(s_.gnss.nlos_loss_min_db, s_.gnss.nlos_loss_max_db);
    return channels_.emplace(sat, ch).first->second;
  }

  ScenarioSettings s_;
  const gnss::EphemerisStore& store_;
  gnss::KlobucharCoefficients iono_;
  const City& city_;
  Rng rng_, clock_rng_;
  gnss::Geodetic origin_geo_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d r_enu_;
  std::vector<gnss::SatId> sats_;
  std::map<gnss::SatId, SatelliteChannel> channels_;
  double clock_bias_s_ = 0.0, clock_drift_sps_ = 0.0;
};

}  // namespace canyon::sim
