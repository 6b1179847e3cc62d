// SPDX-License-Identifier: MIT
#pragma once
/// \file pdr_pipeline.hpp
/// The paper's PDR (Section III.C.1) from accelerometer, magnetometer and gyroscope to steps:
///   sanitize + resample (imu_preprocess.hpp) -> low-pass, eqs. (8)-(9) (low_pass.hpp)
///   -> orientation (attitude filter with a gyroscope, attitude_filter.hpp; else Android
///      getRotationMatrix, orientation.hpp) -> ENU acceleration
///   -> steps on a_V (step_detector.hpp) -> length, eq. (10) (stride_length.hpp)
///   -> heading, device yaw + offset or PCA + forward test (heading.hpp) -> PdrTrack (pdr_track.hpp).
///
/// \code
///   canyon::pdr::PdrPipeline pdr;                  // paper defaults
///   canyon::pdr::PdrResult r = pdr.run(imu_log);   // ImuLog from any reader or the simulator
///   auto d = r.track.displacement_ecef(t_prev_epoch, t_epoch, p_ref_ecef);  // PDR factor, eq. (11)
/// \endcode
///
/// Plausibility (imu_plausibility.hpp): accelerometer samples above 16 g are dropped; a series
/// slower than 20 Hz, without gravity (median |a| outside 9.81 ± 2 m/s²) or without two distinct
/// time stamps is refused whole: the track is PdrTrack::unusable() and PdrReport::plausibility says why
/// (imu_summary for the warning, require_usable to make it an error).
///
/// Declination: `Settings::declination_rad` if given, else WMM2025 at `Settings::position_ecef_m` if
/// given, else none (headings to magnetic north).
///
/// Orientation. getRotationMatrix needs gravity and the magnetic field. Gravity is the accelerometer
/// smoothed by a zero-phase (forward-backward) first-order filter of time constant
/// `gravity_time_constant_s` (1 s): the eq. (8) output (time constant 0.04 s) still carries every
/// step's dynamics, and fed as "gravity" it would tilt the frame by ~10 degrees each step and leak
/// horizontal acceleration into a_V. The eq. (8)-filtered acceleration is then rotated by R. The
/// magnetic field is the eq. (9) output. Where the magnetometer is missing or the rotation fails
/// (free fall, field along gravity, a magnetometer gap), the gravity-only frame is used, turned by
/// the last good magnetic frame's yaw if there was one; the counts are in PdrReport.
/// With a gyroscope (`use_gyroscope`) the frame is the attitude filter's instead (attitude_filter.hpp:
/// gyro-propagated, tilt from the raw accelerometer, yaw from the eq. (9) magnetometer where it
/// passes the disturbance test against WMM2025 at `position_ecef_m` or the recording's median field),
/// and the yaw's sigma (drift since the last magnetometer fix) enters the step heading sigma.
///
/// Without a magnetometer (e.g. canyon's walk-imu-rtk data) the steps, their lengths and the walked
/// distance are unaffected; headings are relative to the device's reference axis at the start
/// (HeadingReference::device). With a gyroscope the yaw follows the device's turns; without one the
/// turns of the walker that the device shares are invisible.
///
/// Step quality q in [0, 1]: min(1, depth / (2 depth_thr)) (a dip barely over the threshold is
/// 0.5) x 0.5 if a sample of the step was saturated x (1 for a PCA heading, 0.7 for device + learned
/// or configured offset, 0.4 for a bare device azimuth).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <canyon/pdr/attitude_filter.hpp>
#include <canyon/pdr/detail/pdr_grid.hpp>
#include <canyon/pdr/gait.hpp>
#include <canyon/pdr/heading.hpp>
#include <canyon/pdr/imu_plausibility.hpp>
#include <canyon/pdr/imu_preprocess.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/pdr/low_pass.hpp>
#include <canyon/pdr/magnetic_model.hpp>
#include <canyon/pdr/orientation.hpp>
#include <canyon/pdr/pdr_track.hpp>
#include <canyon/pdr/stationarity.hpp>
#include <canyon/pdr/step_detector.hpp>
#include <canyon/pdr/stride_length.hpp>

namespace canyon::pdr {

/// What the pipeline found in its input and how it coped.
struct PdrReport {
  SanitizeReport accel;
  SanitizeReport mag;
  double processing_rate_hz = 0.0;
  std::size_t grid_samples = 0;
  std::size_t invalid_grid_samples = 0;      ///< grid points inside accelerometer gaps
  /// Grid points whose yaw the magnetometer fixed: getRotationMatrix, or with a gyroscope the
  /// attitude filter with a magnetometer weight >= 0.5.
  std::size_t magnetic_frame_samples = 0;
  std::size_t gravity_frame_samples = 0;     ///< grid points without such a fix (gravity or gyroscope only)
  std::size_t rotation_failures = 0;         ///< getRotationMatrix rejections with a magnetometer sample present
  SanitizeReport gyro;
  std::size_t attitude_filter_samples = 0;   ///< grid points oriented by the attitude filter (gyroscope)
  std::size_t still_samples = 0;             ///< of these, at rest (zero-rate gyro bias update)
  std::size_t disturbed_mag_samples = 0;     ///< magnetometer samples the attitude filter judged disturbed
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();  ///< initial gyro bias (mean of the still samples)
  HeadingReference heading_reference = HeadingReference::device;
  std::optional<double> declination_rad;     ///< the declination applied (user's or WMM2025's)
  std::size_t pca_headings = 0, flipped_headings = 0, fallback_headings = 0;
  std::size_t saturated_steps = 0;
  /// The accelerometer's plausibility (imu_plausibility.hpp): what was dropped, or why the whole
  /// series was refused (then the track is empty). imu_summary(plausibility) is the warning line.
  ImuPlausibility plausibility;
};

/// Intermediate signals on the processing grid (for diagnostics, plots and tests).
struct PdrSignals {
  gnss::GpsTime origin{};
  double t0_s = 0.0, dt_s = 0.01;
  std::vector<Eigen::Vector3d> accel_enu_mps2;  ///< eq. (8)-filtered acceleration in ENU
  std::vector<double> vertical_mps2;            ///< its Up component, a_V
  std::vector<double> device_azimuth_rad;
  std::vector<double> device_azimuth_sigma_rad;  ///< attitude filter's yaw 1-sigma (empty without gyroscope)
  std::vector<std::uint8_t> valid;
  double t_s(std::size_t i) const noexcept { return t0_s + static_cast<double>(i) * dt_s; }
};

struct PdrResult {
  PdrTrack track;
  PdrReport report;
  std::vector<DetectedStep> detections;  ///< times relative to signals.origin
  std::vector<StepHeading> headings;     ///< one per detection
  /// Candidate steps the pipeline did not count (e.g. while the phone was still): not in `track`,
  /// listed so that a user can see what was rejected and why.
  std::vector<Step> suppressed_steps;
  PdrSignals signals;
};

namespace detail {

/// Empty signals on the grid of `a` (every grid point as valid as the accelerometer there).
inline void init_signals(const UniformSeries& a, PdrSignals& sig) {
  const std::size_t n = a.size();
  sig.origin = a.origin;
  sig.t0_s = a.t0_s;
  sig.dt_s = a.dt_s;
  sig.valid = a.valid;
  sig.accel_enu_mps2.assign(n, Eigen::Vector3d::Zero());
  sig.vertical_mps2.assign(n, 0.0);
  sig.device_azimuth_rad.assign(n, 0.0);
}

/// ENU acceleration and device azimuth from the attitude filter's frame (gyro-propagated, gravity-
/// and magnetometer-corrected); a grid point counts as magnetic where the magnetometer weight is
/// at least 0.5.
inline void orient_by_attitude(const AttitudeTrack& att, const PdrGrid& grid, PdrSignals& sig, PdrReport& rep) {
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!grid.accel_raw.valid[i]) continue;
    const Eigen::Matrix3d r = att.device_to_enu[i].toRotationMatrix();
    sig.accel_enu_mps2[i] = r * grid.accel_filtered.value[i];
    sig.vertical_mps2[i] = sig.accel_enu_mps2[i].z();
    sig.device_azimuth_rad[i] = att.yaw_rad[i];
    sig.device_azimuth_sigma_rad[i] = att.yaw_sigma_rad[i];
    ++rep.attitude_filter_samples;
    ++(att.mag_weight[i] >= 0.5 ? rep.magnetic_frame_samples : rep.gravity_frame_samples);
  }
}

/// ENU acceleration and device azimuth without a gyroscope: getRotationMatrix of gravity and the
/// eq. (9) field (declination applied) where the magnetometer sample is valid and the rotation
/// succeeds; else the gravity-only frame turned by the yaw of the last good magnetic frame; a grid
/// point with neither (free fall) is made invalid.
inline void orient_by_rotation_matrix(const PdrGrid& grid, const std::optional<double>& declination, PdrSignals& sig,
                                      PdrReport& rep) {
  std::optional<Eigen::Matrix3d> last_yaw;  // R_mag * R_grav^T at the last good magnetic sample
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!grid.accel_raw.valid[i]) continue;
    const std::optional<Eigen::Matrix3d> rg = gravity_only_rotation(grid.gravity[i], grid.reference_axis);
    std::optional<Eigen::Matrix3d> r;
    if (grid.have_mag && grid.mag_filtered.valid[i]) {
      r = rotation_matrix(grid.gravity[i], grid.mag_filtered.value[i]);
      if (!r) ++rep.rotation_failures;
    }
    if (r) {
      if (declination) *r = apply_declination(*r, *declination);
      if (rg) last_yaw = *r * rg->transpose();
      ++rep.magnetic_frame_samples;
    } else if (rg) {
      r = last_yaw ? Eigen::Matrix3d(*last_yaw * *rg) : *rg;
      ++rep.gravity_frame_samples;
    } else {
      sig.valid[i] = 0;  // free fall / degenerate: no frame
      continue;
    }
    sig.accel_enu_mps2[i] = *r * grid.accel_filtered.value[i];
    sig.vertical_mps2[i] = sig.accel_enu_mps2[i].z();
    const Eigen::Vector3d ax = *r * grid.reference_axis;
    sig.device_azimuth_rad[i] = std::atan2(ax.x(), ax.y());
  }
}

/// What the heading estimator reads of the signals.
inline HeadingSignals heading_signals(const PdrSignals& sig, bool azimuth_tracks_rotation) {
  HeadingSignals hs;
  hs.t0_s = sig.t0_s;
  hs.dt_s = sig.dt_s;
  hs.horizontal_mps2.resize(sig.accel_enu_mps2.size());
  for (std::size_t i = 0; i < sig.accel_enu_mps2.size(); ++i) hs.horizontal_mps2[i] = sig.accel_enu_mps2[i].head<2>();
  hs.device_azimuth_rad = sig.device_azimuth_rad;
  hs.device_azimuth_sigma_rad = sig.device_azimuth_sigma_rad;
  hs.valid = sig.valid;
  hs.device_azimuth_tracks_rotation = azimuth_tracks_rotation;
  return hs;
}

/// A step's times (absolute, from `origin`), eq. (10) length and Weinberg feature and saturation;
/// quality, sigmas and heading are left at their defaults.
inline Step step_from_detection(const DetectedStep& d, gnss::GpsTime origin, const WeinbergStrideLength& stride) {
  Step st;
  st.t = origin + d.t_s;
  st.t_begin = origin + d.t_begin_s;
  st.length_m = stride.length_m(d.a_max_mps2, d.a_min_mps2);  // eq. (10)
  st.feature = WeinbergStrideLength::feature(d.a_max_mps2, d.a_min_mps2);
  st.saturated = d.saturated;
  return st;
}

/// The quality factor of a heading source (1 PCA, 0.7 device + offset, 0.4 bare device azimuth),
/// counted in `rep`.
inline double heading_quality(HeadingSource source, PdrReport& rep) {
  switch (source) {
    case HeadingSource::pca: ++rep.pca_headings; return 1.0;
    case HeadingSource::pca_flipped: ++rep.pca_headings; ++rep.flipped_headings; return 1.0;
    case HeadingSource::device_offset: ++rep.fallback_headings; return 0.7;
    case HeadingSource::device_only: ++rep.fallback_headings; return 0.4;
    case HeadingSource::device_axis: return 0.7;
  }
  return 1.0;
}

/// The suppressed candidates as steps of quality 0 (not in the track).
inline std::vector<Step> suppressed_steps(const std::vector<DetectedStep>& suppressed, gnss::GpsTime origin,
                                          const WeinbergStrideLength& stride) {
  std::vector<Step> out;
  out.reserve(suppressed.size());
  for (const DetectedStep& d : suppressed) {
    Step st = detail::step_from_detection(d, origin, stride);
    st.quality = 0.0;
    out.push_back(st);
  }
  return out;
}

}  // namespace detail

class PdrPipeline {
 public:
  struct Settings {
    double processing_rate_hz = 100.0;     ///< internal grid (inputs of 20-500 Hz are resampled to it)
    SanitizeSettings sanitize{};           ///< includes max_gap_s (0.25 s): longer holes are gaps
    ImuPlausibilitySettings plausibility{};  ///< rate, gravity and absurd-value checks of the accelerometer
    ExponentialLowPass::Settings accel_filter = ExponentialLowPass::accelerometer();  ///< eq. (8)
    ExponentialLowPass::Settings mag_filter = ExponentialLowPass::magnetometer();     ///< eq. (9)
    double gravity_time_constant_s = 1.0;  ///< gravity estimate for the orientation (see above)
    bool use_magnetometer = true;
    /// Orient with the attitude filter (attitude_filter.hpp) when a gyroscope series is given; false:
    /// getRotationMatrix per sample as without a gyroscope.
    bool use_gyroscope = true;
    AttitudeFilter::Settings attitude{};
    StillnessSettings stillness{};
    /// Magnetic declination (positive east), if known: headings then refer to true north.
    std::optional<double> declination_rad;
    /// Where the walk is (ECEF, m; a rough position is enough: the declination changes by well under
    /// a degree over 10 km at mid latitudes). When set and `declination_rad` is not, the declination
    /// is WMM2025's (magnetic_model.hpp) at this position and the first accelerometer sample's time.
    std::optional<Eigen::Vector3d> position_ecef_m;
    StepDetector::Settings steps{};
    /// With `steps.adaptive`: suppress candidate steps while the device is still (stationarity.hpp)
    /// or the motion is not a periodic gait, and the second dip of one step (gait.hpp,
    /// StepDetector::detect_gait). `steps.adaptive = false` is the paper's literal rule without them.
    bool gait_rules = true;
    StationarityDetector::Settings stationarity{};
    GaitPeriodEstimator::Settings gait{};
    WeinbergStrideLength::Settings stride{};
    PcaHeadingEstimator::Settings heading{};
    double stride_sigma_rel = 0.10;        ///< per-step length 1-sigma, relative (Weinberg ~10%)
    double stride_sigma_abs_m = 0.02;      ///< plus this
    PdrTrack::Settings track{};
    bool keep_signals = true;              ///< fill PdrResult::signals
  };

  PdrPipeline() = default;
  explicit PdrPipeline(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }
  Settings& settings() noexcept { return s_; }

  PdrResult run(const ImuLog& log) const {
    return run(log.accel_mps2, s_.use_magnetometer ? &log.mag_ut : nullptr, &log.gyro_radps);
  }

  /// Runs on an accelerometer series and, optionally, magnetometer and gyroscope series (any
  /// origins; an empty series is the same as none).
  PdrResult run(const ImuSeries& accel, const ImuSeries* mag = nullptr, const ImuSeries* gyro = nullptr) const {
    PdrResult res;
    PdrReport& rep = res.report;
    detail::PdrGrid grid;
    if (!clean_accelerometer(accel, grid, rep)) {
      res.track = PdrTrack::unusable(s_.track);  // never read as a stand-still
      return res;
    }
    put_on_grid(mag, gyro, grid, rep);
    PdrSignals sig;
    const bool azimuth_tracks_rotation = orient(grid, sig, rep);
    const std::vector<DetectedStep> suppressed = detect_steps(grid, gyro, sig, res.detections);
    res.headings = PcaHeadingEstimator(s_.heading).estimate(res.detections,
                                                            detail::heading_signals(sig, azimuth_tracks_rotation));
    const WeinbergStrideLength stride(s_.stride);
    std::vector<Step> steps = counted_steps(res.detections, res.headings, sig.origin, stride, rep);
    res.suppressed_steps = detail::suppressed_steps(suppressed, sig.origin, stride);
    res.track = PdrTrack(std::move(steps), rep.heading_reference, s_.track);
    if (s_.keep_signals) res.signals = std::move(sig);
    return res;
  }

 private:
  /// Sanitizes the accelerometer (samples above the plausibility limit dropped) into `grid.accel`
  /// and judges it (PdrReport::plausibility). False: the series is refused whole.
  bool clean_accelerometer(const ImuSeries& accel, detail::PdrGrid& grid, PdrReport& rep) const {
    SanitizeSettings accel_sanitize = s_.sanitize;
    accel_sanitize.max_abs_value = s_.plausibility.max_accel_mps2;
    grid.accel = sanitize(accel, rep.accel, accel_sanitize);
    rep.processing_rate_hz = s_.processing_rate_hz;
    rep.plausibility = assess_accelerometer(rep.accel, grid.accel, s_.plausibility);
    return grid.accel.size() >= 2 && rep.plausibility.usable;
  }

  /// The accelerometer, magnetometer and gyroscope on the processing grid, the eq. (8) and (9)
  /// filters, gravity and the reference axis. A magnetometer or gyroscope series with fewer than
  /// two samples counts as absent.
  void put_on_grid(const ImuSeries* mag, const ImuSeries* gyro, detail::PdrGrid& grid, PdrReport& rep) const {
    grid.accel_raw = resample_uniform(grid.accel, s_.processing_rate_hz, s_.sanitize.max_gap_s);
    const std::size_t n = grid.size();
    rep.grid_samples = n;
    for (std::size_t i = 0; i < n; ++i) rep.invalid_grid_samples += grid.accel_raw.valid[i] ? 0 : 1;
    auto to_grid = [&](const ImuSeries& in, SanitizeReport& report, double max_gap_s, UniformSeries& out) {
      CleanSeries c = sanitize(in, report, s_.sanitize);
      const bool enough = c.size() >= 2;
      out = detail::onto_grid(std::move(c), grid.accel_raw, s_.processing_rate_hz, max_gap_s);
      return enough;
    };
    if (mag != nullptr && !mag->empty()) {
      // Magnetometers run slower (often 50 Hz or less): allow a wider hole before calling it a gap.
      grid.have_mag = to_grid(*mag, rep.mag, std::max(s_.sanitize.max_gap_s, 0.5), grid.mag_filtered);
      ExponentialLowPass(s_.mag_filter).apply(grid.mag_filtered);  // eq. (9)
    }
    grid.have_gyro = s_.use_gyroscope && gyro != nullptr && !gyro->empty() &&
                     to_grid(*gyro, rep.gyro, s_.sanitize.max_gap_s, grid.gyro);
    grid.gravity = detail::zero_phase_gravity(grid.accel_raw, s_.gravity_time_constant_s);
    grid.reference_axis = detail::reference_axis(grid.gravity, grid.accel_raw.valid);
    grid.accel_filtered = grid.accel_raw;
    ExponentialLowPass(s_.accel_filter).apply(grid.accel_filtered);  // eq. (8)
  }

  /// The configured declination, else WMM2025's at the configured position and the first sample.
  std::optional<double> declination(const UniformSeries& a) const {
    if (!s_.declination_rad && s_.position_ecef_m)
      return WorldMagneticModel::declination_rad(*s_.position_ecef_m, a.origin + a.t0_s);
    return s_.declination_rad;
  }

  /// The attitude filter over the grid (gyroscope required); its still and disturbed counts and
  /// initial gyro bias go into `rep`.
  AttitudeTrack attitude(const detail::PdrGrid& grid, const std::optional<double>& declination,
                         PdrReport& rep) const {
    const UniformSeries& a = grid.accel_raw;
    AttitudeInputs ai;
    ai.dt_s = a.dt_s;
    ai.accel_mps2 = &a.value;
    ai.accel_valid = &a.valid;
    ai.gyro_radps = &grid.gyro.value;
    ai.gyro_valid = &grid.gyro.valid;
    if (grid.have_mag) {
      ai.mag_ut = &grid.mag_filtered.value;
      ai.mag_valid = &grid.mag_filtered.valid;
    }
    ai.declination_rad = declination.value_or(0.0);
    if (s_.position_ecef_m)
      ai.expected_field = ExpectedField::from_model(
          WorldMagneticModel::field(gnss::ecef_to_geodetic(*s_.position_ecef_m), a.origin + a.t0_s));
    ai.reference_axis = grid.reference_axis;
    AttitudeTrack att = estimate_attitude(ai, s_.attitude, s_.stillness);
    rep.still_samples = att.still_samples;
    rep.disturbed_mag_samples = att.disturbed_samples;
    rep.gyro_bias_radps = att.initial_gyro_bias_radps;
    return att;
  }

  /// Orientation and ENU acceleration on the grid: the attitude filter's frame with a gyroscope,
  /// else getRotationMatrix or the gravity-only frame (see the file comment). Sets the frame counts,
  /// the declination and the heading reference of `rep`. Returns whether the device azimuth
  /// follows the device's turns.
  bool orient(const detail::PdrGrid& grid, PdrSignals& sig, PdrReport& rep) const {
    detail::init_signals(grid.accel_raw, sig);
    const std::optional<double> decl = declination(grid.accel_raw);
    rep.declination_rad = decl;
    std::optional<AttitudeTrack> att;
    if (grid.have_gyro) {
      att = attitude(grid, decl, rep);
      sig.device_azimuth_sigma_rad.assign(grid.size(), 0.0);
      detail::orient_by_attitude(*att, grid, sig, rep);
    } else {
      detail::orient_by_rotation_matrix(grid, decl, sig, rep);
    }
    const bool magnetic = att ? att->absolute
                              : rep.magnetic_frame_samples > 0 && rep.magnetic_frame_samples >= rep.gravity_frame_samples;
    rep.heading_reference = !magnetic ? HeadingReference::device
                            : decl    ? HeadingReference::true_north
                                      : HeadingReference::magnetic_north;
    return magnetic || att.has_value();
  }

  /// Steps on a_V: with `steps.adaptive` and `gait_rules` the gait rules (stationarity, gait
  /// periodicity, cadence), else the threshold rule alone. The counted steps go into `detections`;
  /// returns the suppressed candidates.
  std::vector<DetectedStep> detect_steps(const detail::PdrGrid& grid, const ImuSeries* gyro, const PdrSignals& sig,
                                         std::vector<DetectedStep>& detections) const {
    const StepDetector detector(s_.steps);
    const UniformSeries& a = grid.accel_raw;
    if (!(s_.steps.adaptive && s_.gait_rules)) {
      detections = detector.detect(sig.vertical_mps2, sig.t0_s, sig.dt_s, sig.valid, a.saturated);
      return {};
    }
    const std::vector<std::uint8_t> still = stationary_samples(a, gyro);
    const GaitPeriodEstimator periodicity(s_.gait);
    const GaitPeriods gait = periodicity.estimate(sig.vertical_mps2, sig.dt_s, sig.valid);
    GaitSteps g = detector.detect_gait(sig.vertical_mps2, sig.t0_s, sig.dt_s, gait, periodicity, still, sig.valid,
                                       a.saturated);
    detections = std::move(g.accepted);
    return std::move(g.suppressed);
  }

  /// The counted steps: eq. (10) length and its sigma, heading, quality (file comment); counts the
  /// saturated steps and the heading sources in `rep`.
  std::vector<Step> counted_steps(const std::vector<DetectedStep>& detections, const std::vector<StepHeading>& headings,
                                  gnss::GpsTime origin, const WeinbergStrideLength& stride, PdrReport& rep) const {
    std::vector<Step> steps;
    steps.reserve(detections.size());
    for (std::size_t k = 0; k < detections.size(); ++k) {
      const DetectedStep& d = detections[k];
      const StepHeading& h = headings[k];
      Step st = detail::step_from_detection(d, origin, stride);
      st.length_sigma_m = s_.stride_sigma_rel * st.length_m + s_.stride_sigma_abs_m;
      st.heading_rad = h.heading_rad;
      st.heading_sigma_rad = h.sigma_rad;
      st.heading_source = h.source;
      double q = d.threshold_depth_mps2 > 0 ? std::min(1.0, d.depth_mps2 / (2.0 * d.threshold_depth_mps2)) : 1.0;
      if (d.saturated) {
        q *= 0.5;
        st.length_sigma_m *= 2.0;  // a clipped peak makes a_max, hence l, too small
        ++rep.saturated_steps;
      }
      st.quality = q * detail::heading_quality(h.source, rep);
      steps.push_back(st);
    }
    return steps;
  }

  /// Stationarity on the grid of `a_raw`, with the gyroscope resampled onto it when there is one.
  std::vector<std::uint8_t> stationary_samples(const UniformSeries& a_raw, const ImuSeries* gyro) const {
    UniformSeries g;
    if (gyro != nullptr && gyro->size() >= 2) {
      SanitizeReport rep;
      CleanSeries gc = sanitize(*gyro, rep, s_.sanitize);
      if (gc.size() >= 2) g = detail::onto_grid(std::move(gc), a_raw, s_.processing_rate_hz, s_.sanitize.max_gap_s);
    }
    return StationarityDetector(s_.stationarity).detect(a_raw.value, a_raw.dt_s, a_raw.valid, g.value, g.valid);
  }
  Settings s_{};
};

}  // namespace canyon::pdr
