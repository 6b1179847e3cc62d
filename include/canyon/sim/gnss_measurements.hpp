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
    const auto& g = s_.gnss;
    if (dt_s > 0.0) {
      // Clock: offset integrates the drift; the drift is a random walk.
      const double drift0 = clock_drift_sps_;
      clock_drift_sps_ += clock_rng_.normal(g.clock_drift_walk_nsps_per_sqrt_s * 1e-9 * std::sqrt(dt_s));
      clock_bias_s_ += 0.5 * (drift0 + clock_drift_sps_) * dt_s;
    }
    SimEpoch e;
    e.time = t;
    e.clock_bias_s = clock_bias_s_;
    e.clock_drift_sps = clock_drift_sps_;
    e.reported_drift_nsps = clock_drift_sps_ * 1e9 + clock_rng_.normal(0.5);
    const Eigen::Vector3d rx = enu_to_ecef(pos_enu), vr = enu_to_ecef_vector(vel_enu);
    e.position_ecef_m = rx;
    e.velocity_ecef_mps = vr;
    const gnss::Geodetic rx_geo = gnss::ecef_to_geodetic(rx);
    const Eigen::Matrix3d r_enu = gnss::ecef_to_enu_rotation(rx_geo.lat_rad, rx_geo.lon_rad);
    constexpr double c = gnss::kSpeedOfLight_mps;
    for (gnss::SatId sat : sats_) {
      const gnss::EphemerisRef eph = store_.find(sat, t);
      if (!eph) continue;
      const double omega = gnss::earth_rotation_rate(sat.system);
      // Transmit time by iteration on the geometric range (satellite clock applied to the signal's sv time).
      double tau = 0.07;
      gnss::SatelliteOrbitClock oc;
      gnss::GpsTime t_tx;
      for (int it = 0; it < 4; ++it) {
        t_tx = t - tau;
        oc = gnss::evaluate(eph, t_tx);
        tau = gnss::geometric_range_m(oc.position_m, rx, omega) / c;
      }
      const double range = gnss::geometric_range_m(oc.position_m, rx, omega);
      const gnss::AzEl ae = gnss::azimuth_elevation(rx, rx_geo, oc.position_m);
      if (ae.elevation_rad < g.elevation_mask_deg * gnss::kDegToRad) continue;
      ++e.visible;
      const Eigen::Vector3d u_enu = (r_enu * (oc.position_m - rx)).normalized();
      SatelliteChannel& ch = channel(sat);
      const bool los = city_.line_of_sight(pos_enu, u_enu);
      const std::optional<Reflection> refl = city_.reflection(pos_enu, u_enu, vel_enu);
      if (!los && !refl) {
        ++e.blocked_lost;
        continue;
      }
      // Range rate (paper eq. (6) without the clocks).
      const Eigen::Vector3d los_ecef = (oc.position_m - rx).normalized();
      const double rr = los_ecef.dot(oc.velocity_mps - vr) +
                        omega / c *
                            (oc.velocity_mps.y() * rx.x() + oc.position_m.y() * vr.x() - oc.velocity_mps.x() * rx.y() -
                             oc.position_m.x() * vr.y());
      const double sin_el = std::max(std::sin(ae.elevation_rad), 0.1);
      const int nb = g.dual_frequency && detail::second_band(sat.system) ? 2 : 1;
      bool any = false;
      for (int bi = 0; bi < nb; ++bi) {
        const gnss::Band band = bi == 0 ? detail::primary_band(sat.system) : *detail::second_band(sat.system);
        int k = 0;
        if (sat.system == gnss::System::GLONASS) k = store_.glonass_channel(sat).value_or(0);
        const double f = gnss::band_frequency_hz(band, k);
        SimSignal sg;
        sg.sat = sat;
        sg.band = band;
        sg.carrier_frequency_hz = f;
        sg.glonass_channel = k;
        sg.transmit_time = t_tx;
        sg.elevation_deg = ae.elevation_rad * gnss::kRadToDeg;
        sg.azimuth_deg = ae.azimuth_rad * gnss::kRadToDeg;
        sg.range_m = range;
        sg.satellite_clock_m = c * (oc.clock_bias_s - gnss::group_delay_s(eph, band));
        sg.iono_m = g.ionosphere ? gnss::scale_iono_delay(gnss::klobuchar_delay_m(iono_, rx_geo, ae, t), gnss::kFreqL1_hz, f) : 0.0;
        sg.tropo_m = g.troposphere ? gnss::saastamoinen_delay_m(rx_geo, ae.elevation_rad) : 0.0;
        // C/N0.
        double cn0 = g.cn0_los_min_dbhz + (g.cn0_los_max_dbhz - g.cn0_los_min_dbhz) * std::sin(ae.elevation_rad) +
                     ch.cn0_offset_db + ch.cn0[bi].step(rng_, g.cn0_noise_db, 2.0, 1.0 / g.rate_hz);
        if (bi == 1) cn0 += g.cn0_l5_offset_db;
        if (sat.system == gnss::System::BeiDou) cn0 += g.cn0_beidou_offset_db;
        if (los) {
          sg.propagation = refl ? Propagation::los_multipath : Propagation::los;
        } else {
          sg.propagation = Propagation::nlos;
          cn0 -= ch.nlos_loss_db;
          sg.nlos_delay_m = refl->extra_path_m;
          sg.nlos_delay_rate_mps = refl->extra_path_rate_mps;
        }
        if (cn0 < g.tracking_threshold_dbhz) continue;
        sg.cn0_dbhz = std::round(cn0 * 100.0) / 100.0;  // as the log holds it (2 decimals)
        cn0 = sg.cn0_dbhz;
        const double scale = std::pow(10.0, (45.0 - cn0) / 20.0);
        sg.pseudorange_sigma_m = std::min(g.code_sigma_at_45_m * scale, g.code_sigma_max_m);
        sg.pseudorange_rate_sigma_mps = std::min(g.doppler_sigma_at_45_mps * scale, g.doppler_sigma_max_mps);
        const double mp_sigma =
            g.multipath_sigma_at_45_m * scale / sin_el * (sg.propagation == Propagation::los ? 1.0 : 2.0);
        sg.multipath_m = ch.multipath[bi].step(rng_, mp_sigma, g.multipath_tau_s, 1.0 / g.rate_hz);
        sg.noise_m = rng_.normal(sg.pseudorange_sigma_m);
        if (sg.propagation == Propagation::nlos) sg.noise_m += rng_.normal(g.nlos_extra_sigma_m);
        sg.doppler_noise_mps = rng_.normal(sg.pseudorange_rate_sigma_mps);
        if (sg.propagation == Propagation::nlos) sg.doppler_noise_mps += rng_.normal(g.nlos_doppler_extra_sigma_mps);
        sg.pseudorange_m = range + c * e.clock_bias_s - sg.satellite_clock_m + sg.iono_m + sg.tropo_m + sg.nlos_delay_m +
                           sg.multipath_m + sg.noise_m;
        sg.pseudorange_rate_mps =
            rr + c * (e.clock_drift_sps - oc.clock_drift_sps) + sg.nlos_delay_rate_mps + sg.doppler_noise_mps;
        e.signals.push_back(sg);
        any = true;
      }
      if (!any) ++e.weak_lost;
    }
    return e;
  }

 private:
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
