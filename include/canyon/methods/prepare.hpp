// SPDX-License-Identifier: MIT
#pragma once
/// \file prepare.hpp
/// Builds the input every method shares: the single-point solution of each epoch with its prepared
/// measurements (gnss/spp.hpp, masks from the method configuration) and, with IMU data, the PDR
/// displacement between consecutive epochs (pdr/pdr_pipeline.hpp, eq. (11)) in ENU and rotated to
/// ECEF at the epoch's single-point position (or the last one known). Headings relative to the
/// device (no magnetometer) are flagged in MethodInput::pdr_device_heading: their ECEF direction is
/// not geographic, and the methods use them only through an estimated heading offset.
///
/// Degenerate input (docs/reliability.md, "Degenerate inputs"): epochs must be in strictly
/// increasing time (a log with duplicated or out-of-order epochs is an error here that names the
/// source lines; io/observation_order.hpp sorts and merges them, the canyon tool does so with a
/// warning). Receiver clock restarts are marked in MethodInput::clock_reset. With the IMU's
/// accelerometer series given, an epoch interval the accelerometer does not cover (a gap longer
/// than kMaxImuGap_s, or samples on another clock) gets no PDR displacement rather than a
/// "no step, no motion" one, and is counted in MethodInput::pdr_uncovered.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <canyon/gnss/carrier_continuity.hpp>
#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

namespace canyon::methods {

/// The SPP settings implied by a method configuration (its masks, ionosphere and pseudorange
/// weighting; everything else SPP's defaults).
inline gnss::SppSettings spp_settings(const MethodConfig& cfg, const gnss::KlobucharCoefficients& klobuchar) {
  gnss::SppSettings s;
  s.mask.min_elevation_rad = cfg.elevation_mask_deg * gnss::kPi / 180.0;
  s.mask.min_cn0_dbhz = cfg.cn0_mask_dbhz;
  s.klobuchar = klobuchar;
  s.ionosphere = cfg.ionosphere == "off"              ? gnss::IonosphereModel::None
                 : cfg.ionosphere == "dual_frequency" ? gnss::IonosphereModel::DualFrequency
                                                      : gnss::IonosphereModel::Klobuchar;
  s.dual_frequency.window_s = cfg.ionosphere_window_s;
  if (cfg.pseudorange_weighting == "cn0") s.weighting_model = gnss::SppWeighting::Cn0;
  return s;
}

/// The PDR pipeline's settings implied by a method configuration (pdr_step_rule, pdr_stride_k,
/// pdr_heading, pdr_use_gyroscope; everything else the pipeline's defaults).
inline pdr::PdrPipeline::Settings pdr_pipeline_settings(const MethodConfig& cfg) {
  pdr::PdrPipeline::Settings s;
  s.steps.adaptive = cfg.pdr_step_rule != "paper";  // false: the literal 7.5 m/s² dip, no gait rules
  s.stride.k = cfg.pdr_stride_k;                     // eq. (10)
  s.heading.use_pca = cfg.pdr_heading == "pca";
  s.use_gyroscope = cfg.pdr_use_gyroscope;
  return s;
}

/// Longest spacing of consecutive accelerometer samples (s) that is not a hole: phones deliver
/// 50-400 Hz with hiccups of a few hundred ms at most; across a longer hole the walk is unknown,
/// not still (the step detector sees no step there).
inline constexpr double kMaxImuGap_s = 1.0;
/// A hole that overlaps an epoch interval by less than this cannot hide a step (a step lasts
/// ~0.5 s at 1.8-2 Hz cadence): IMU and GNSS clocks may differ by µs at the hole's edge.
inline constexpr double kImuHoleOverlap_s = 0.25;
/// A change of the single-point clock between two checked fixes this much beyond the drift
/// (1 km = 3.3 µs; real receiver clocks drift metres per second, SPP clock noise is metres) is a
/// receiver clock reset even without a discontinuity counter (RINEX, older Android logs).
inline constexpr double kClockJumpDetect_m = 1000.0;

namespace detail {

/// The accelerometer samples `t_s` (sorted, seconds since `origin`) cover (t0, t1]: no hole
/// overlaps it by more than kImuHoleOverlap_s, a hole being the time between consecutive samples
/// more than kMaxImuGap_s apart, before the first sample or after the last.
inline bool imu_covers(const std::vector<double>& t_s, const gnss::GpsTime& origin, const gnss::GpsTime& t0,
                       const gnss::GpsTime& t1) {
  if (t_s.empty()) return false;
  const double s0 = t0 - origin, s1 = t1 - origin;
  auto overlap = [&](double a, double b) { return std::min(b, s1) - std::max(a, s0); };
  if (overlap(-INFINITY, t_s.front()) > kImuHoleOverlap_s || overlap(t_s.back(), INFINITY) > kImuHoleOverlap_s)
    return false;
  std::size_t i = static_cast<std::size_t>(std::lower_bound(t_s.begin(), t_s.end(), s0) - t_s.begin());
  if (i > 0) --i;
  for (; i + 1 < t_s.size() && t_s[i] < s1; ++i)
    if (t_s[i + 1] - t_s[i] > kMaxImuGap_s && overlap(t_s[i], t_s[i + 1]) > kImuHoleOverlap_s) return false;
  return true;
}

}  // namespace detail

/// Builds the MethodInput of `log` (epochs in strictly increasing time, else canyon::Error naming
/// the source lines). `accel`: the accelerometer series the PDR track was computed from, to check
/// that it covers each epoch interval (nullptr: no check).
inline MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                 const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                 const pdr::ImuSeries* accel = nullptr) {
  for (std::size_t k = 1; k < log.size(); ++k)
    if (!(log.epochs[k].time - log.epochs[k - 1].time > 0.0))
      throw Error("canyon: observation epoch " + std::to_string(k) + " (source line " +
                  std::to_string(log.epochs[k].source_line) + ", GPS tow " + std::to_string(log.epochs[k].time.tow_s()) +
                  " s) is not later than the one before (line " + std::to_string(log.epochs[k - 1].source_line) +
                  "): duplicated or out-of-order epochs; sort and merge them first (io::sort_and_merge_epochs)");
  MethodInput in;
  in.epochs = gnss::solve_spp(log, eph, spp);
  in.clock_reset.assign(in.epochs.size(), 0);
  in.clock_steering_m.assign(in.epochs.size(), 0.0);
  for (std::size_t t = 0; t < in.epochs.size(); ++t)
    in.clock_steering_m[t] = gnss::kSpeedOfLight_mps * log.epochs[in.epochs[t].epoch_index].receiver_clock_steering_s;
  for (std::size_t t = 1; t < in.epochs.size(); ++t) {
    const gnss::ObsEpoch& a = log.epochs[in.epochs[t - 1].epoch_index];
    const gnss::ObsEpoch& b = log.epochs[in.epochs[t].epoch_index];
    bool reset = b.flag == 1 || (a.clock_discontinuity_count >= 0 && b.clock_discontinuity_count >= 0 &&
                                 a.clock_discontinuity_count != b.clock_discontinuity_count);
    const gnss::SppEpochResult& p = in.epochs[t - 1];
    const gnss::SppEpochResult& q = in.epochs[t];
    if (!reset && p.passed_checks() && q.passed_checks()) {
      const double dt = q.time - p.time;
      const double drift = std::isfinite(p.clock_drift_mps) ? p.clock_drift_mps : 0.0;
      for (int s = 0; s < gnss::kNumSystems; ++s) {
        const double jump = q.clock_bias_m[static_cast<std::size_t>(s)] - p.clock_bias_m[static_cast<std::size_t>(s)] -
                            drift * dt + in.clock_steering_step_m(t - 1, t);
        if (std::isfinite(jump) && std::fabs(jump) > kClockJumpDetect_m) reset = true;
      }
    }
    in.clock_reset[t] = reset ? 1 : 0;
  }
  std::vector<std::size_t> epoch_index(in.epochs.size());
  for (std::size_t t = 0; t < in.epochs.size(); ++t) epoch_index[t] = in.epochs[t].epoch_index;
  in.carrier = gnss::carrier_link_series(log, epoch_index, in.clock_reset);  // for the TDCP factors
  if (track && track->usable()) {  // a refused IMU series gives no PDR at all (methods needing it refuse)
    std::vector<double> accel_t;  // sorted sample times (a log's records may be out of order)
    if (accel) {
      accel_t = accel->t_s;
      std::sort(accel_t.begin(), accel_t.end());
    }
    in.pdr.resize(in.epochs.size());
    in.pdr_device_heading = track->heading_reference() == pdr::HeadingReference::device;
    Eigen::Vector3d ref = Eigen::Vector3d::Zero();
    bool have_ref = false;
    for (const auto& e : in.epochs)
      if (e.has_position()) {
        ref = e.position_ecef_m;
        have_ref = true;
        break;
      }
    for (std::size_t t = 1; t < in.epochs.size() && have_ref; ++t) {
      if (in.epochs[t].has_position()) ref = in.epochs[t].position_ecef_m;
      if (accel && !detail::imu_covers(accel_t, accel->origin, in.epochs[t - 1].time, in.epochs[t].time)) {
        ++in.pdr_uncovered;
        continue;
      }
      const pdr::Displacement d = track->displacement(in.epochs[t - 1].time, in.epochs[t].time);
      if (!d.delta_m.allFinite() || !d.cov_m2.allFinite()) continue;
      const gnss::Geodetic g = gnss::ecef_to_geodetic(ref);
      const Eigen::Matrix3d r = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);  // eq. (11)
      PdrDisplacement& p = in.pdr[t];
      p.valid = true;
      p.delta_enu_m = d.delta_m;
      p.covariance_enu_m2 = d.cov_m2;
      p.enu_to_ecef = r.transpose();
      p.delta_ecef_m = r.transpose() * d.delta_m;
      p.covariance_m2 = r.transpose() * d.cov_m2 * r;
      p.distance_m = d.distance_m;
      p.steps = static_cast<int>(std::lround(d.steps));
    }
  }
  return in;
}

/// Per navigation system: how many distinct satellites the prepared epochs observed, and how many
/// of them never had an ephemeris (every one of their measurements rejected with NoEphemeris). A
/// system whose every satellite lacks one usually means a navigation file of other systems only
/// (e.g. a GPS-only `brdcDDD0.YYn` beside a multi-GNSS phone log).
struct SystemCoverage {
  gnss::System system = gnss::System::GPS;
  int satellites = 0;                ///< distinct satellites with a prepared measurement
  int satellites_no_ephemeris = 0;   ///< ... of them never with an ephemeris
};

/// SystemCoverage of every system observed in `in`, in gnss::System order.
inline std::vector<SystemCoverage> ephemeris_coverage(const MethodInput& in) {
  constexpr int kMaxPrn = 256;  // SatId::prn is below this for every system
  std::vector<std::uint8_t> seen(gnss::kNumSystems * kMaxPrn, 0);  // bit 0: observed, bit 1: had an ephemeris
  for (const gnss::SppEpochResult& e : in.epochs)
    for (const gnss::PreparedMeasurement& m : e.measurements) {
      if (m.sat.prn < 0 || m.sat.prn >= kMaxPrn) continue;
      std::uint8_t& b = seen[static_cast<std::size_t>(static_cast<int>(m.sat.system) * kMaxPrn + m.sat.prn)];
      b |= 1;
      if (m.reject != gnss::MeasurementReject::NoEphemeris) b |= 2;
    }
  std::vector<SystemCoverage> out;
  for (int s = 0; s < gnss::kNumSystems; ++s) {
    SystemCoverage c{static_cast<gnss::System>(s), 0, 0};
    for (int prn = 0; prn < kMaxPrn; ++prn) {
      const std::uint8_t b = seen[static_cast<std::size_t>(s * kMaxPrn + prn)];
      c.satellites += (b & 1) != 0;
      c.satellites_no_ephemeris += b == 1;
    }
    if (c.satellites > 0) out.push_back(c);
  }
  return out;
}

}  // namespace canyon::methods
