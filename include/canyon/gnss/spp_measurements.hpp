// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_measurements.hpp
/// The GNSS front end every canyon method shares: `prepare_epoch(...)` turns one epoch of an
/// ObservationLog into `PreparedMeasurement`s: one signal per satellite (priority list per system),
/// satellite state at transmission (satellite_state.hpp), pseudorange corrected for the satellite
/// clock (relativity and group delay included), Klobuchar ionosphere scaled to the carrier and
/// Saastamoinen troposphere at a given receiver position, elevation / azimuth, masks, goGPS sigma
/// (paper §III-B, eq. (4)). The factor-graph methods call it with their own receiver position and
/// build their factors from exactly these records; `modelled_range_m` / `modelled_range_rate_mps`
/// evaluate the range model (gnss/range_model.hpp) for a record.
///
/// Noise: sigma^2 = goGPS(C/N0, E) (weighting.hpp, with its sigma0) + optional broadcast-model terms
/// (URA, a fraction of the ionospheric correction, a troposphere term), see `SppSettings`.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/spp_settings.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/gnss/troposphere.hpp>
#include <canyon/gnss/weighting.hpp>

namespace canyon::gnss {

/// Why a prepared measurement is not used (None: used, or usable but not yet solved).
enum class MeasurementReject : std::uint8_t {
  None,
  NoEphemeris,     ///< no healthy broadcast record within the system's validity
  NoFrequency,     ///< band unknown for the system (no group delay / iono scaling possible)
  LowElevation,    ///< below settings.mask.min_elevation_rad at the receiver position
  LowCn0,          ///< below settings.mask.min_cn0_dbhz
  Outlier,         ///< excluded by the chi-square / normalised-residual test
};

inline const char* to_string(MeasurementReject r) noexcept {
  switch (r) {
    case MeasurementReject::None: return "none";
    case MeasurementReject::NoEphemeris: return "no ephemeris";
    case MeasurementReject::NoFrequency: return "no frequency";
    case MeasurementReject::LowElevation: return "low elevation";
    case MeasurementReject::LowCn0: return "low C/N0";
    case MeasurementReject::Outlier: return "outlier";
  }
  return "?";
}

/// One satellite's preprocessed measurement (the record the factor-graph methods reuse).
struct PreparedMeasurement {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  SatId sat{};
  SignalCode signal{};
  Band band = Band::L1;
  double frequency_hz = kNaN;
  std::size_t signal_index = 0;  ///< index of the observation in ObservationLog::signals

  double pseudorange_m = kNaN;            ///< as measured
  /// P + c (dt^s - TGD) - I - T: what |p^s - p_r| + Sagnac + c dt_r,sys should equal.
  double corrected_pseudorange_m = kNaN;
  SatelliteState satellite{};             ///< position/velocity (transmit-epoch ECEF), clock, group delay
  double satellite_clock_m = kNaN;        ///< c (dt^s - TGD) added to the pseudorange
  double iono_m = 0.0;                    ///< ionospheric delay removed (on this carrier)
  /// The satellite's dual-frequency slant delay on L1 and its σ (gnss/dual_frequency_ionosphere.hpp),
  /// NaN without one; used for iono_m under IonosphereModel::DualFrequency.
  double dual_frequency_iono_l1_m = kNaN;
  double dual_frequency_iono_sigma_m = kNaN;
  double tropo_m = 0.0;                   ///< tropospheric delay removed
  double elevation_rad = kNaN, azimuth_rad = kNaN;  ///< at the receiver position used
  double cn0_dbhz = kNaN;                 ///< as measured (NaN if not given)
  double sigma_m = kNaN;                  ///< 1-sigma of corrected_pseudorange_m
  /// The weighting model's part of sigma_m alone (goGPS: sigma0 sqrt(q), paper eq. (4)), without the
  /// broadcast-model terms that SppSettings::add_model_variance adds.
  double receiver_sigma_m = kNaN;
  double cofactor = kNaN;                 ///< q of the weighting model (goGPS: weighting.hpp), >= 1

  double range_rate_mps = kNaN;           ///< measured pseudorange rate (NaN if none)
  double corrected_range_rate_mps = kNaN; ///< range_rate + c ddt^s
  double range_rate_sigma_mps = kNaN;
  double reported_rate_sigma_mps = kNaN;  ///< the source's own sigma of the rate (Android), NaN if none
  double ura_m = kNaN;                    ///< broadcast URA/SISA used in the model variance

  MeasurementReject reject = MeasurementReject::None;
  bool used = false;       ///< in the position solution
  bool rate_used = false;  ///< in the velocity solution
  double residual_m = kNaN;            ///< corrected - modelled at the solution (also for unused ones)
  double normalised_residual = kNaN;   ///< Baarda w of the last test (used measurements)
  double range_rate_residual_mps = kNaN;

  /// Passed the ephemeris, frequency and mask checks (outlier decisions aside).
  bool usable() const noexcept {
    return reject == MeasurementReject::None || reject == MeasurementReject::Outlier;
  }
};

/// Carrier frequency of a signal: the observation's own (GLONASS FDMA from the reader), else the
/// nominal one of the band (GLONASS channel from the ephemeris store, k = 0 if unknown).
inline double signal_frequency_hz(const SignalObservation& o, Band band, const EphemerisStore& eph) {
  if (std::isfinite(o.carrier_frequency_hz) && o.carrier_frequency_hz > 0.0) return o.carrier_frequency_hz;
  int k = 0;
  if (o.sat.system == System::GLONASS) {
    if (o.glonass_channel != kNoGlonassChannel) {
      k = o.glonass_channel;
    } else if (auto ch = eph.glonass_channel(o.sat)) {
      k = *ch;
    }
  }
  return band_frequency_hz(band, k);
}

/// Rank of `code` in the system's priority list, -1 if not listed.
inline int signal_rank(const SppSettings& s, System sys, SignalCode code) noexcept {
  const auto& list = s.signal_priority[static_cast<int>(sys)];
  for (std::size_t i = 0; i < list.size(); ++i)
    if (list[i] == code) return static_cast<int>(i);
  return -1;
}

/// Receiver-position-dependent part of the preprocessing: elevation/azimuth, ionosphere,
/// troposphere, corrected pseudorange, sigma and masks, for records whose satellite state is known.
/// `rx_ecef_m` at the Earth's centre (unknown position) gives elevation 90 deg, no atmospheric
/// corrections and no masks (the first Gauss-Newton iterations; RTKLIB does the same).
/// Allocation-free.
inline void update_corrections(std::vector<PreparedMeasurement>& meas, const GpsTime& time,
                               const Eigen::Vector3d& rx_ecef_m, const SppSettings& s) {
  const bool rx_known = rx_ecef_m.squaredNorm() > 1e12;  // > 1000 km from the centre
  const Geodetic geo = rx_known ? ecef_to_geodetic(rx_ecef_m) : Geodetic{0.0, 0.0, -kWgs84A_m};
  for (PreparedMeasurement& m : meas) {
    if (m.reject == MeasurementReject::NoEphemeris || m.reject == MeasurementReject::NoFrequency) continue;
    const AzEl ae = rx_known ? azimuth_elevation(rx_ecef_m, geo, m.satellite.position_m) : AzEl{0.0, kPi / 2.0};
    m.elevation_rad = ae.elevation_rad;
    m.azimuth_rad = ae.azimuth_rad;
    m.iono_m = 0.0;
    m.tropo_m = 0.0;
    double iono_sigma_m = 0.0;  // model σ of iono_m
    if (rx_known) {
      if (s.ionosphere != IonosphereModel::None && s.klobuchar.valid()) {
        // IS-GPS-200 §20.3.3.5.2.5 (L1 delay), scaled by (f_L1 / f)^2 (first-order group delay).
        m.iono_m = scale_iono_delay(klobuchar_delay_m(s.klobuchar, geo, ae, time), kFreqL1_hz, m.frequency_hz);
        iono_sigma_m = s.iono_error_fraction * m.iono_m;
      }
      if (s.ionosphere == IonosphereModel::DualFrequency && std::isfinite(m.dual_frequency_iono_l1_m)) {
        // inverse-variance combination with Klobuchar (gnss/dual_frequency_ionosphere.hpp)
        const double d = scale_iono_delay(m.dual_frequency_iono_l1_m, kFreqL1_hz, m.frequency_hz);
        const double sd = scale_iono_delay(m.dual_frequency_iono_sigma_m, kFreqL1_hz, m.frequency_hz);
        if (iono_sigma_m > 0.0) {
          const double vk = iono_sigma_m * iono_sigma_m, vd = sd * sd;
          m.iono_m += vk / (vk + vd) * (d - m.iono_m);
          iono_sigma_m = std::sqrt(vk * vd / (vk + vd));
        } else {
          m.iono_m = d;
          iono_sigma_m = sd;
        }
      }
      switch (s.troposphere) {
        case TroposphereModel::None: break;
        case TroposphereModel::Saastamoinen: m.tropo_m = saastamoinen_delay_m(geo, ae.elevation_rad, s.humidity); break;
        case TroposphereModel::SaastamoinenNiell:
          m.tropo_m = tropo_delay_niell_m(time, geo, ae.elevation_rad, s.humidity);
          break;
      }
    }
    m.corrected_pseudorange_m = m.pseudorange_m + m.satellite_clock_m - m.iono_m - m.tropo_m;

    // Variance: receiver part (paper eq. (4), goGPS) + broadcast-model part.
    const double cn0 = std::isfinite(m.cn0_dbhz) ? m.cn0_dbhz : s.cn0_when_unknown_dbhz;
    const double el = std::max(ae.elevation_rad, 1.0 * kDegToRad);  // sin(E) -> 0 guard below the horizon
    const double s0 = s.weighting.sigma0_m;
    double q = 1.0;
    double var = 0.0;
    switch (s.weighting_model) {
      case SppWeighting::GoGps: q = s.weighting.cofactor(cn0, el); break;
      case SppWeighting::Elevation: q = 1.0 / (std::sin(el) * std::sin(el)); break;
      case SppWeighting::Equal: q = 1.0; break;
      case SppWeighting::Cn0:
        var = s.cn0_weighting.variance_m2(cn0);
        q = var / (s.cn0_weighting.floor_m * s.cn0_weighting.floor_m);
        break;
    }
    if (s.weighting_model != SppWeighting::Cn0) var = s0 * s0 * q;
    m.cofactor = q;
    m.receiver_sigma_m = std::sqrt(var);
    if (s.add_model_variance && s.weighting_model != SppWeighting::Cn0) {
      const double ti = s.tropo_error_m / std::sin(el);
      var += m.ura_m * m.ura_m + iono_sigma_m * iono_sigma_m + ti * ti;
    }
    m.sigma_m = std::sqrt(var);
    if (std::isfinite(m.corrected_range_rate_mps)) {
      m.range_rate_sigma_mps = s.use_reported_rate_sigma && m.reported_rate_sigma_mps > 0.0
                                   ? m.reported_rate_sigma_mps
                                   : s.rate_sigma0_mps * std::sqrt(q);
    }

    // Elevation mask, once the receiver position is known (the C/N0 mask is applied in prepare).
    if (m.reject == MeasurementReject::LowElevation) m.reject = MeasurementReject::None;
    if (rx_known && m.reject == MeasurementReject::None && ae.elevation_rad < s.mask.min_elevation_rad)
      m.reject = MeasurementReject::LowElevation;
  }
}


/// Plausible measurement values. Anything outside is a corrupt record (a phone writes whatever
/// its chipset reports), never a measurement to weight: a pseudorange must lie in
/// (0, kMaxPlausiblePseudorange_m] (BeiDou GEO ~ 40 000 km plus a receiver clock offset of up to
/// 1 ms ≈ 300 km stays far below), C/N0 in [0, kMaxPlausibleCn0_dbhz] (the strongest open-sky
/// signals are ~55 dB-Hz), a range rate within ±kMaxPlausibleRangeRate_mps (satellite motion
/// ≲ 1 km/s plus a phone clock drift ≲ 1 km/s).
inline constexpr double kMaxPlausiblePseudorange_m = 1.0e8;
inline constexpr double kMaxPlausibleCn0_dbhz = 100.0;
inline constexpr double kMaxPlausibleRangeRate_mps = 1.0e4;

/// What prepare_epoch saw in an epoch.
struct PrepareCounts {
  int with_pseudorange = 0;  ///< signals of enabled systems with a listed code and a pseudorange
  int selected = 0;          ///< records written (one per satellite by default)
  int no_ephemeris = 0;
  int no_frequency = 0;
  int low_cn0 = 0;
  int implausible = 0;  ///< signals with an impossible pseudorange, C/N0 or range rate
};

/// Receiver-independent part of prepare_epoch: selects the signals and computes each satellite's
/// state at transmission, its clock correction and the measured range rate. `out` is cleared and
/// refilled (its capacity is kept: no allocation once it has grown).
inline PrepareCounts select_signals(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                                    const SppSettings& s, std::vector<PreparedMeasurement>& out) {
  PrepareCounts c;
  out.clear();
  const SignalSpan sig = log.signals_of(epoch);
  const GpsTime t = log.epochs[epoch].time;
  std::array<int, kNumSatSlots> best_rank;
  std::array<std::size_t, kNumSatSlots> best_index;
  best_rank.fill(-1);
  auto implausible = [](const SignalObservation& o) {
    return !(o.pseudorange_m > 0.0 && o.pseudorange_m <= kMaxPlausiblePseudorange_m) ||
           (!std::isnan(o.cn0_dbhz) && !(o.cn0_dbhz >= 0.0 && o.cn0_dbhz <= kMaxPlausibleCn0_dbhz));
  };
  auto candidate = [&](const SignalObservation& o) -> int {
    if (!s.use_system[static_cast<int>(o.sat.system)] || !o.has_pseudorange() || implausible(o)) return -1;
    if (o.flags & kObsPseudorangeAmbiguous) return -1;
    return signal_rank(s, o.sat.system, o.code);
  };
  const std::size_t first = log.epochs[epoch].first;
  for (std::size_t i = 0; i < sig.size(); ++i) {
    if (s.use_system[static_cast<int>(sig[i].sat.system)] && sig[i].has_pseudorange() && implausible(sig[i]))
      ++c.implausible;
    const int rank = candidate(sig[i]);
    const int slot = dense_index(sig[i].sat);
    if (rank < 0 || slot < 0) continue;
    ++c.with_pseudorange;
    if (best_rank[slot] < 0 || rank < best_rank[slot]) {
      best_rank[slot] = rank;
      best_index[slot] = i;
    }
  }
  for (std::size_t i = 0; i < sig.size(); ++i) {
    const SignalObservation& o = sig[i];
    const int slot = dense_index(o.sat);
    if (slot < 0 || best_rank[slot] < 0) continue;
    if (s.one_signal_per_satellite ? best_index[slot] != i : candidate(o) < 0) continue;
    PreparedMeasurement m;
    m.sat = o.sat;
    m.signal = o.code;
    m.signal_index = first + i;
    m.pseudorange_m = o.pseudorange_m;
    m.cn0_dbhz = o.cn0_dbhz;
    m.reported_rate_sigma_mps = o.pseudorange_rate_sigma_mps;
    const std::optional<Band> band = band_from_rinex(o.sat.system, o.code.band);
    if (!band) {
      m.reject = MeasurementReject::NoFrequency;
      ++c.no_frequency;
      out.push_back(m);
      continue;
    }
    m.band = *band;
    m.frequency_hz = signal_frequency_hz(o, *band, eph);
    const EphemerisRef ref = eph.find(o.sat, t - o.pseudorange_m / kSpeedOfLight_mps, s.ephemeris);
    if (!ref) {
      m.reject = MeasurementReject::NoEphemeris;
      ++c.no_ephemeris;
      out.push_back(m);
      continue;
    }
    // Transmission time from the receiver time tag and the pseudorange: the receiver clock error
    // cancels (t_rx + dt_r - (rho/c + dt_r - dt^s) - dt^s = t_tx), see satellite_state.hpp.
    m.satellite = satellite_state(ref, o.sat, t, o.pseudorange_m, *band);
    m.satellite_clock_m = kSpeedOfLight_mps * m.satellite.code_clock_bias_s();
    const double ura = ref.kepler ? ref.kepler->ura_m : 0.0;
    m.ura_m = (ura > 0.0 && ura < 100.0) ? ura : (o.sat.system == System::GLONASS ? s.glonass_ura_m : s.ura_default_m);
    m.range_rate_mps = o.range_rate_mps();
    if (std::isfinite(m.range_rate_mps) && !(std::fabs(m.range_rate_mps) <= kMaxPlausibleRangeRate_mps)) {
      m.range_rate_mps = PreparedMeasurement::kNaN;
      ++c.implausible;
    }
    if (std::isfinite(m.range_rate_mps))
      m.corrected_range_rate_mps = m.range_rate_mps + kSpeedOfLight_mps * m.satellite.clock_drift_sps;
    if (std::isfinite(o.cn0_dbhz) && o.cn0_dbhz < s.mask.min_cn0_dbhz) {
      m.reject = MeasurementReject::LowCn0;
      ++c.low_cn0;
    }
    out.push_back(m);
  }
  c.selected = static_cast<int>(out.size());
  return c;
}

/// Preprocessed measurements of epoch `epoch` for a receiver at `rx_ecef_m` (ECEF; the Earth's
/// centre if unknown): select_signals then update_corrections. This is the front end of every canyon
/// method: the factor-graph methods call it with their current receiver position.
inline PrepareCounts prepare_epoch(const ObservationLog& log, std::size_t epoch, const EphemerisStore& eph,
                                   const SppSettings& s, const Eigen::Vector3d& rx_ecef_m,
                                   std::vector<PreparedMeasurement>& out) {
  const PrepareCounts c = select_signals(log, epoch, eph, s, out);
  update_corrections(out, log.epochs[epoch].time, rx_ecef_m, s);
  return c;
}

/// Same, returning a new vector.
inline std::vector<PreparedMeasurement> prepare_epoch(const ObservationLog& log, std::size_t epoch,
                                                      const EphemerisStore& eph, const SppSettings& s,
                                                      const Eigen::Vector3d& rx_ecef_m) {
  std::vector<PreparedMeasurement> out;
  prepare_epoch(log, epoch, eph, s, rx_ecef_m, out);
  return out;
}

/// The receiver clock a system's measurements share: its own, or GPS's for QZSS when
/// settings.qzss_uses_gps_clock (the factor-graph methods should group their clock variables the same way).
inline System receiver_clock_system(System sys, const SppSettings& s) noexcept {
  return sys == System::QZSS && s.qzss_uses_gps_clock ? System::GPS : sys;
}

/// ‖p^s − p‖ + Sagnac of measurement `m` at receiver position `p` (gnss/range_model.hpp, eq. (3)
/// without the clock), with the ω_E of the measurement's system; `H_p` its gradient.
inline double modelled_range_m(const PreparedMeasurement& m, const Eigen::Vector3d& p,
                               RangeJacobian* H_p = nullptr) noexcept {
  return geometric_range_m(m.satellite.position_m, p, earth_rotation_rate(m.sat.system), H_p);
}

/// e_LOSᵀ (v^s − v) + ṡ of measurement `m` at receiver position `p` and velocity `v`
/// (gnss/range_model.hpp, eq. (6) without the clock drift), with its gradients.
inline double modelled_range_rate_mps(const PreparedMeasurement& m, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      RangeJacobian* H_p = nullptr, RangeJacobian* H_v = nullptr) noexcept {
  return geometric_range_rate_mps(m.satellite.position_m, m.satellite.velocity_mps, p, v,
                                  earth_rotation_rate(m.sat.system), H_p, H_v);
}

}  // namespace canyon::gnss
