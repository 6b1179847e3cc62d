// SPDX-License-Identifier: MIT
#pragma once
/// \file attitude_filter.hpp
/// Device attitude from gyroscope, accelerometer and (optionally) magnetometer: a complementary
/// filter of the Mahony type (Mahony, Hamel, Pflimlin, "Nonlinear complementary filters on the
/// special orthogonal group", IEEE TAC 2008) with a gyro-bias integrator, a zero-rate bias update
/// while the device is still, and magnetic-disturbance rejection. It replaces the per-sample
/// getRotationMatrix frame of orientation.hpp when a gyroscope is present. The paper (Section
/// III.C.1) uses accelerometer and magnetometer only, judging the gyroscope unstable for a phone in a
/// trouser pocket; for a hand-held device the gyro is what keeps the yaw (docs/pdr.md, measured), and
/// PdrPipeline::Settings::use_gyroscope = false gives the paper's frame.
///
/// State: q, the rotation device -> East-North-Up (v_enu = q v_dev), and b, the gyro bias (rad/s).
/// Per sample of length dt, with w the gyro rate (device frame):
///   e_a = a_hat x (q^-1 e_up)                 tilt error: measured Up (accelerometer) x predicted Up
///   e_m = d_psi (q^-1 e_up),  d_psi = wrap(psi_B - D)   yaw error about Up only; psi_B = azimuth of
///                                              the field q B in ENU, D = declination (0: magnetic north)
///   q  <- q (x) Exp((w - b + k_a w_a e_a + k_m w_m e_m) dt)   w_a, w_m: sensor weights in [0, 1]
///   b  <- b - (k_i w_a e_a + k_i,m w_m e_m) dt  (and b <- b + (w - b) dt / tau_still while still)
/// The magnetometer only turns the yaw (e_m is along Up), so a disturbed field never tilts the frame.
///
/// Magnetometer weight w_m = w_field * w_consistency:
///   w_field (magnetic_model.hpp `magnetic_field_weight`): strength and dip against the expected field
///     (WMM2025 at the position, or the recording's median);
///   w_consistency: the yaw error d_psi against its own recent value (low-passed, time constant
///     `consistency_time_constant_s`): the gyro-propagated attitude keeps d_psi nearly constant, a
///     field bent by steel makes it jump. 1 below `consistency_tolerance_rad`, 0 at twice that.
///
/// Yaw uncertainty (1 sigma) relative to the heading reference:
///   sigma^2 = sigma_ref^2 + q_arw T + (sigma_b T)^2,
/// T = time since the last absolute yaw fix, T <- (T + dt)(1 - k_m w_m dt) (an undisturbed
/// magnetometer holds T near 1/k_m, the filter's memory); sigma_ref = `mag_yaw_sigma_rad` with a
/// magnetometer, 0 without one (the yaw is then relative to the initial device yaw).
///
/// Without a magnetometer the yaw is relative (HeadingReference::device) but follows the device's
/// turns; with only gravity and no gyro use orientation.hpp.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <canyon/gnss/constants.hpp>
#include <canyon/pdr/magnetic_model.hpp>
#include <canyon/pdr/orientation.hpp>
#include <canyon/util/error.hpp>

namespace canyon::pdr {

/// Azimuth (radians clockwise from North, in (-pi, pi]) of a device-frame axis under a device-to-ENU
/// rotation.
inline double axis_azimuth_rad(const Eigen::Quaterniond& device_to_enu, const Eigen::Vector3d& axis_device) {
  const Eigen::Vector3d a = device_to_enu * axis_device;
  return std::atan2(a.x(), a.y());
}

class AttitudeFilter {
 public:
  struct Settings {
    double accel_gain_radps = 0.5;  ///< k_a: tilt error decays with a time constant of 2 s
    double mag_gain_radps = 0.1;    ///< k_m: yaw follows the magnetometer with a time constant of 10 s
    double bias_gain_per_s2 = 0.02;  ///< k_i on the tilt error: with k_a, a tilt-axis bias converges in ~25 s
    /// k_i on the yaw error: s^2 + k_m s + k_i,m is overdamped for k_i,m < k_m^2 / 4; the yaw-axis
    /// bias then converges in ~36 s.
    double mag_bias_gain_per_s2 = 0.002;
    double max_bias_radps = 0.1;    ///< bias clamp (phone gyros: well under 0.05 rad/s)
    /// Accelerometer weight 1 while ||a| - g| is below this, 0 at twice this (walking: |a| swings
    /// by ~1-2 m/s^2 about g; a jolt or a fall carries no gravity direction).
    double accel_tolerance_mps2 = 2.0;
    double still_bias_time_constant_s = 1.0;  ///< zero-rate bias update while still
    MagneticDisturbanceSettings disturbance{};
    double consistency_tolerance_rad = 10.0 * gnss::kPi / 180.0;
    double consistency_time_constant_s = 20.0;  ///< gyro drift in 20 s: ~1 deg at 1e-3 rad/s
    double mag_yaw_sigma_rad = 0.10;  ///< yaw 1-sigma from an undisturbed, calibrated magnetometer
    /// Growth of the yaw uncertainty between fixes: residual bias (1 sigma) and a random walk that
    /// covers noise, scale-factor error and vibration.
    double gyro_bias_sigma_radps = 1e-3;
    double yaw_random_walk_rad2ps = 2.5e-5;  ///< q_arw, rad^2/s (0.3 deg/sqrt(s))
  };

  /// One estimate.
  struct State {
    Eigen::Quaterniond device_to_enu = Eigen::Quaterniond::Identity();
    Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
    double yaw_sigma_rad = 0.0;
    double mag_weight = 0.0;      ///< weight the magnetometer got in the last update
    double since_fix_s = 0.0;     ///< T above
  };

  AttitudeFilter() = default;
  explicit AttitudeFilter(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }
  const State& state() const noexcept { return x_; }

  /// Starts at `device_to_enu` with bias `gyro_bias_radps`; `absolute` says whether the initial yaw
  /// is an absolute fix (magnetometer) or the relative reference. `expected` is the field the
  /// magnetometer should read; `declination_rad` turns magnetic into true north (0: magnetic north).
  void reset(const Eigen::Quaterniond& device_to_enu, const Eigen::Vector3d& gyro_bias_radps, bool absolute,
             const ExpectedField& expected = {}, double declination_rad = 0.0) {
    x_ = State{};
    x_.device_to_enu = device_to_enu.normalized();
    x_.gyro_bias_radps = gyro_bias_radps;
    absolute_ = absolute;
    expected_ = expected;
    declination_rad_ = declination_rad;
    have_innovation_ = false;
    x_.yaw_sigma_rad = yaw_sigma();
  }

  /// One sample: gyro rate (rad/s, device frame; nullptr = none this sample, the attitude is held),
  /// specific force (m/s^2; nullptr = none), magnetic field (uT; nullptr = none), `still` = the
  /// device is at rest (zero-rate bias update).
  const State& update(double dt_s, const Eigen::Vector3d* gyro_radps, const Eigen::Vector3d* accel_mps2,
                      const Eigen::Vector3d* mag_ut, bool still = false) {
    if (!(dt_s > 0.0)) throw Error("AttitudeFilter::update: dt_s must be positive, got " + std::to_string(dt_s));
    const Eigen::Quaterniond& q = x_.device_to_enu;
    const Eigen::Vector3d up_dev = q.conjugate() * Eigen::Vector3d::UnitZ();
    Eigen::Vector3d e_a = Eigen::Vector3d::Zero(), e_m = Eigen::Vector3d::Zero();
    double w_a = 0.0, w_m = 0.0;
    if (accel_mps2 != nullptr) {
      const double an = accel_mps2->norm();
      w_a = std::clamp(2.0 - std::abs(an - kStandardGravity_mps2) / s_.accel_tolerance_mps2, 0.0, 1.0);
      if (w_a > 0.0) e_a = (*accel_mps2 / an).cross(up_dev);
    }
    if (mag_ut != nullptr && expected_.total_ut > 0.0) {
      const Eigen::Vector3d b_enu = q * *mag_ut;
      if (b_enu.head<2>().norm() > 1e-6) {
        const double d_psi = wrap(std::atan2(b_enu.x(), b_enu.y()) - declination_rad_);
        const double w_field = magnetic_field_weight(*mag_ut, up_dev, expected_, s_.disturbance);
        double w_cons = 1.0;
        if (have_innovation_) {
          const double jump = std::abs(wrap(d_psi - innovation_lp_rad_));
          w_cons = std::clamp(2.0 - jump / s_.consistency_tolerance_rad, 0.0, 1.0);
        }
        if (w_field > 0.0) {  // track the innovation of plausible fields, so a lasting change is accepted
          if (!have_innovation_) innovation_lp_rad_ = d_psi;
          const double g = std::min(1.0, w_field * dt_s / s_.consistency_time_constant_s);
          innovation_lp_rad_ = wrap(innovation_lp_rad_ + g * wrap(d_psi - innovation_lp_rad_));
          have_innovation_ = true;
        }
        w_m = w_field * w_cons;
        e_m = d_psi * up_dev;
      }
    }
    Eigen::Vector3d rate = s_.accel_gain_radps * w_a * e_a + s_.mag_gain_radps * w_m * e_m;
    if (gyro_radps != nullptr) {
      rate += *gyro_radps - x_.gyro_bias_radps;
      x_.gyro_bias_radps -= (s_.bias_gain_per_s2 * w_a * e_a + s_.mag_bias_gain_per_s2 * w_m * e_m) * dt_s;
      if (still)
        x_.gyro_bias_radps += std::min(1.0, dt_s / s_.still_bias_time_constant_s) * (*gyro_radps - x_.gyro_bias_radps);
      x_.gyro_bias_radps = x_.gyro_bias_radps.cwiseMax(-s_.max_bias_radps).cwiseMin(s_.max_bias_radps);
    }
    x_.device_to_enu = (q * exp_map(rate * dt_s)).normalized();  // q (x) Exp(w dt)
    x_.since_fix_s = (x_.since_fix_s + dt_s) * std::max(0.0, 1.0 - s_.mag_gain_radps * w_m * dt_s);
    if (w_m > 0.0) absolute_ = true;
    x_.mag_weight = w_m;
    x_.yaw_sigma_rad = yaw_sigma();
    return x_;
  }

  /// Rotation vector -> unit quaternion.
  static Eigen::Quaterniond exp_map(const Eigen::Vector3d& v) {
    const double a = v.norm();
    if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, v / a));
  }

 private:
  static double wrap(double a) noexcept { return std::remainder(a, 2.0 * gnss::kPi); }
  double yaw_sigma() const {
    const double t = x_.since_fix_s, sb = s_.gyro_bias_sigma_radps * t;
    const double ref = absolute_ ? s_.mag_yaw_sigma_rad : 0.0;
    return std::sqrt(ref * ref + s_.yaw_random_walk_rad2ps * t + sb * sb);
  }

  Settings s_{};
  State x_{};
  bool absolute_ = false;
  ExpectedField expected_{};
  double declination_rad_ = 0.0;
  bool have_innovation_ = false;
  double innovation_lp_rad_ = 0.0;
};

/// Inputs of `estimate_attitude`, all on one uniform grid of step `dt_s` (the PdrPipeline grid).
struct AttitudeInputs {
  double dt_s = 0.01;
  const std::vector<Eigen::Vector3d>* accel_mps2 = nullptr;  ///< specific force (required)
  const std::vector<std::uint8_t>* accel_valid = nullptr;    ///< nullptr: all valid
  const std::vector<Eigen::Vector3d>* gyro_radps = nullptr;  ///< required
  const std::vector<std::uint8_t>* gyro_valid = nullptr;
  const std::vector<Eigen::Vector3d>* mag_ut = nullptr;      ///< optional
  const std::vector<std::uint8_t>* mag_valid = nullptr;
  double declination_rad = 0.0;
  std::optional<ExpectedField> expected_field;  ///< nullopt: the recording's median field
  Eigen::Vector3d reference_axis = Eigen::Vector3d::UnitY();  ///< device axis whose azimuth is the yaw
};

/// Stillness detection for the zero-rate bias update: the device is at rest at a sample if, in the
/// window of `window_s` centred on it, the standard deviation of every accelerometer axis is below
/// `accel_std_mps2`, that of every gyro axis below `gyro_std_radps` (MEMS noise is ~0.1 deg/s per
/// sample; a hand holding a device still trembles by ~1 deg/s), and the mean gyro rate below
/// `max_rate_radps` (a steady turn about gravity keeps both constant; phone gyro biases stay well
/// under 2 deg/s).
struct StillnessSettings {
  double window_s = 1.0;
  double accel_std_mps2 = 0.1;
  double gyro_std_radps = 0.01;
  double max_rate_radps = 0.03;
};

/// The attitude at every grid sample.
struct AttitudeTrack {
  std::vector<Eigen::Quaterniond> device_to_enu;
  std::vector<double> yaw_rad;        ///< azimuth of AttitudeInputs::reference_axis
  std::vector<double> yaw_sigma_rad;  ///< see AttitudeFilter
  std::vector<double> mag_weight;     ///< 0 where the magnetometer was missing or judged disturbed
  std::vector<std::uint8_t> valid;    ///< 0 before the first accelerometer sample or without gyro and accel
  std::vector<std::uint8_t> still;
  Eigen::Vector3d initial_gyro_bias_radps = Eigen::Vector3d::Zero();  ///< mean gyro of the still samples
  Eigen::Vector3d final_gyro_bias_radps = Eigen::Vector3d::Zero();
  ExpectedField expected_field{};     ///< what the disturbance test compared with
  std::size_t still_samples = 0, magnetic_samples = 0, disturbed_samples = 0;
  bool absolute = false;              ///< the yaw is referred to (magnetic or true) north
};

/// Centred-window stillness flags (see StillnessSettings).
inline std::vector<std::uint8_t> detect_stillness(double dt_s, const std::vector<Eigen::Vector3d>& accel_mps2,
                                                  const std::vector<Eigen::Vector3d>& gyro_radps,
                                                  const std::vector<std::uint8_t>* valid, const StillnessSettings& s = {}) {
  const std::size_t n = std::min(accel_mps2.size(), gyro_radps.size());
  std::vector<std::uint8_t> still(n, 0);
  if (n == 0) return still;
  // Prefix sums of (a, w) and of their squares (component-wise) over valid samples.
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  std::vector<Vector6d> s1(n + 1, Vector6d::Zero()), s2(n + 1, Vector6d::Zero());
  std::vector<std::size_t> cnt(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = valid == nullptr || (*valid)[i] != 0;
    Vector6d v;
    v << accel_mps2[i], gyro_radps[i];
    s1[i + 1] = s1[i] + (ok ? v : Vector6d::Zero());
    s2[i + 1] = s2[i] + (ok ? Vector6d(v.cwiseProduct(v)) : Vector6d::Zero());
    cnt[i + 1] = cnt[i] + (ok ? 1 : 0);
  }
  const std::size_t h = static_cast<std::size_t>(std::lround(0.5 * s.window_s / dt_s));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i > h ? i - h : 0, hi = std::min(n, i + h + 1);
    const std::size_t m = cnt[hi] - cnt[lo];
    if (m < hi - lo || m < 3) continue;  // a gap in the window: not judged still
    const Vector6d mean = (s1[hi] - s1[lo]) / static_cast<double>(m);
    const Vector6d var = ((s2[hi] - s2[lo]) / static_cast<double>(m) - mean.cwiseProduct(mean)).cwiseMax(0.0);
    still[i] = var.head<3>().maxCoeff() < s.accel_std_mps2 * s.accel_std_mps2 &&
               var.tail<3>().maxCoeff() < s.gyro_std_radps * s.gyro_std_radps &&
               mean.tail<3>().norm() < s.max_rate_radps;
  }
  return still;
}

/// The recording's median field (ExpectedField::from_recording), Up from the accelerometer smoothed
/// by a first-order low-pass of time constant `smoothing_s` (good to a few degrees while walking).
inline ExpectedField recording_field(const AttitudeInputs& in, double smoothing_s) {
  auto ok = [](const std::vector<std::uint8_t>* v, std::size_t i) { return v == nullptr || (*v)[i] != 0; };
  std::vector<Eigen::Vector3d> f, up;
  Eigen::Vector3d a_run = Eigen::Vector3d::Zero();
  const double k = std::min(1.0, in.dt_s / smoothing_s);
  bool have = false;
  const std::size_t n = std::min(in.accel_mps2->size(), in.mag_ut->size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok(in.accel_valid, i)) continue;
    a_run = have ? Eigen::Vector3d(a_run + k * ((*in.accel_mps2)[i] - a_run)) : (*in.accel_mps2)[i];
    have = true;
    if (ok(in.mag_valid, i)) {
      f.push_back((*in.mag_ut)[i]);
      up.push_back(a_run);
    }
  }
  return ExpectedField::from_recording(f, up);
}

/// Runs AttitudeFilter over a whole recording (offline, so it may look ahead where that helps):
/// the initial gyro bias is the mean gyro over all still samples (detect_stillness); the initial
/// tilt is the mean accelerometer over the first `still.window_s`; the initial yaw is
/// getRotationMatrix's (orientation.hpp) where the first magnetometer samples pass the disturbance
/// test, else the reference axis points to "North" (HeadingReference::device).
inline AttitudeTrack estimate_attitude(const AttitudeInputs& in, const AttitudeFilter::Settings& fs = {},
                                       const StillnessSettings& ss = {}) {
  if (in.accel_mps2 == nullptr || in.gyro_radps == nullptr)
    throw Error("estimate_attitude: the accelerometer and gyroscope series are required");
  const auto& acc = *in.accel_mps2;
  const auto& gyr = *in.gyro_radps;
  const std::size_t n = acc.size();
  if (gyr.size() != n) throw Error("estimate_attitude: gyroscope and accelerometer grids differ in length");
  auto ok = [](const std::vector<std::uint8_t>* v, std::size_t i) { return v == nullptr || (*v)[i] != 0; };
  const bool have_mag = in.mag_ut != nullptr && in.mag_ut->size() == n;
  AttitudeTrack out;
  out.device_to_enu.assign(n, Eigen::Quaterniond::Identity());
  out.yaw_rad.assign(n, 0.0);
  out.yaw_sigma_rad.assign(n, 0.0);
  out.mag_weight.assign(n, 0.0);
  out.valid.assign(n, 0);

  std::vector<std::uint8_t> both(n, 0);
  for (std::size_t i = 0; i < n; ++i) both[i] = ok(in.accel_valid, i) && ok(in.gyro_valid, i);
  out.still = detect_stillness(in.dt_s, acc, gyr, &both, ss);
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i)
    if (out.still[i]) {
      bias += gyr[i];
      ++out.still_samples;
    }
  if (out.still_samples > 0) bias /= static_cast<double>(out.still_samples);
  bias = bias.cwiseMax(-fs.max_bias_radps).cwiseMin(fs.max_bias_radps);
  out.initial_gyro_bias_radps = bias;

  // First accelerometer sample and the initial tilt.
  std::size_t i0 = 0;
  while (i0 < n && !ok(in.accel_valid, i0)) ++i0;
  if (i0 == n) return out;
  Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
  const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(ss.window_s / in.dt_s));
  for (std::size_t i = i0; i < std::min(n, i0 + w); ++i)
    if (ok(in.accel_valid, i)) g0 += acc[i];

  if (have_mag) out.expected_field = in.expected_field ? *in.expected_field : recording_field(in, ss.window_s);

  Eigen::Matrix3d r0 = gravity_only_rotation(g0, in.reference_axis).value_or(Eigen::Matrix3d::Identity());
  bool absolute = false;
  if (have_mag) {
    for (std::size_t i = i0; i < std::min(n, i0 + w); ++i) {
      if (!ok(in.mag_valid, i)) continue;
      const Eigen::Vector3d& m = (*in.mag_ut)[i];
      if (magnetic_field_weight(m, g0.normalized(), out.expected_field, fs.disturbance) < 0.5) continue;
      if (const auto r = rotation_matrix(g0, m)) {
        r0 = apply_declination(*r, in.declination_rad);
        absolute = true;
        break;
      }
    }
  }
  AttitudeFilter f(fs);
  f.reset(Eigen::Quaterniond(r0), bias, absolute, out.expected_field, in.declination_rad);
  for (std::size_t i = i0; i < n; ++i) {
    const bool a_ok = ok(in.accel_valid, i), g_ok = ok(in.gyro_valid, i);
    const bool m_ok = have_mag && ok(in.mag_valid, i);
    const AttitudeFilter::State& st = i == i0 ? f.state()
                                              : f.update(in.dt_s, g_ok ? &gyr[i] : nullptr, a_ok ? &acc[i] : nullptr,
                                                         m_ok ? &(*in.mag_ut)[i] : nullptr, out.still[i] != 0);
    out.device_to_enu[i] = st.device_to_enu;
    out.yaw_rad[i] = axis_azimuth_rad(st.device_to_enu, in.reference_axis);
    out.yaw_sigma_rad[i] = st.yaw_sigma_rad;
    out.mag_weight[i] = st.mag_weight;
    out.valid[i] = a_ok || g_ok;
    if (m_ok && i > i0) {
      ++out.magnetic_samples;
      out.disturbed_samples += st.mag_weight < 0.5 ? 1 : 0;
    }
  }
  out.final_gyro_bias_radps = f.state().gyro_bias_radps;
  out.absolute = absolute || out.magnetic_samples > out.disturbed_samples;
  return out;
}

}  // namespace canyon::pdr
