// SPDX-License-Identifier: MIT
// AttitudeFilter / estimate_attitude (attitude_filter.hpp) on synthetic gyro, accelerometer and
// magnetometer signals of a known attitude trajectory: a device turning at a constant yaw rate with
// a constant roll and an oscillating pitch, in a field of known declination and dip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <canyon/pdr/attitude_filter.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include "synthetic_walk.hpp"

using canyon::pdr::AttitudeFilter;
using canyon::pdr::AttitudeInputs;
using canyon::pdr::AttitudeTrack;
using canyon::pdr::ExpectedField;

namespace {

constexpr double kD2r = M_PI / 180.0;

/// A known attitude trajectory and the sensor signals it produces.
struct AttitudeScene {
  double dt_s = 0.01;
  double declination_rad = 12.0 * kD2r, dip_rad = 60.0 * kD2r, field_ut = 48.0;
  std::vector<Eigen::Matrix3d> r;  ///< device -> ENU (true north)
  std::vector<Eigen::Vector3d> gyro, accel, mag;
  Eigen::Vector3d field_enu() const {
    return field_ut * Eigen::Vector3d(std::cos(dip_rad) * std::sin(declination_rad),
                                      std::cos(dip_rad) * std::cos(declination_rad), -std::sin(dip_rad));
  }
  double true_yaw(std::size_t i) const {
    const Eigen::Vector3d y = r[i] * Eigen::Vector3d::UnitY();
    return std::atan2(y.x(), y.y());
  }
};

/// yaw(t) = yaw0 + rate (t - still_s) after `still_s` seconds at rest, roll 20 deg, pitch 10 deg
/// sin(0.5 t); gyro with `bias` and white noise, accelerometer with noise, magnetometer with noise.
AttitudeScene make_scene(double duration_s, double yaw_rate_radps, const Eigen::Vector3d& bias, double still_s = 0.0,
                         unsigned seed = 7) {
  AttitudeScene s;
  const std::size_t n = static_cast<std::size_t>(duration_s / s.dt_s) + 1;
  auto attitude = [&](double t) {
    const double moving = std::max(0.0, t - still_s);
    const double yaw_ccw = -(0.3 + yaw_rate_radps * moving);  // azimuth is clockwise: rotation about Up is -azimuth
    const double pitch = moving > 0 ? 10.0 * kD2r * std::sin(0.5 * moving) : 0.0;
    return Eigen::Matrix3d(Eigen::AngleAxisd(yaw_ccw, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                           Eigen::AngleAxisd(20.0 * kD2r, Eigen::Vector3d::UnitY()));
  };
  std::mt19937 rng(seed);
  std::normal_distribution<double> gn(0.0, 0.002), an(0.0, 0.05), mn(0.0, 0.3);
  auto noise = [&](std::normal_distribution<double>& d) { return Eigen::Vector3d(d(rng), d(rng), d(rng)); };
  const Eigen::Vector3d b_enu = s.field_enu();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * s.dt_s;
    const Eigen::Matrix3d r = attitude(t);
    s.r.push_back(r);
    // Body rate over the sample: log(R(t)^T R(t + dt)) / dt.
    const Eigen::AngleAxisd d(Eigen::Matrix3d(r.transpose() * attitude(t + s.dt_s)));
    s.gyro.push_back(d.angle() * d.axis() / s.dt_s + bias + noise(gn));
    s.accel.push_back(r.transpose() * Eigen::Vector3d(0, 0, canyon::pdr::kStandardGravity_mps2) + noise(an));
    s.mag.push_back(r.transpose() * b_enu + noise(mn));
  }
  return s;
}

AttitudeTrack run(const AttitudeScene& s, bool with_mag, const AttitudeFilter::Settings& fs = {}) {
  AttitudeInputs in;
  in.dt_s = s.dt_s;
  in.accel_mps2 = &s.accel;
  in.gyro_radps = &s.gyro;
  if (with_mag) in.mag_ut = &s.mag;
  in.declination_rad = s.declination_rad;
  in.expected_field = ExpectedField{s.field_ut, s.dip_rad};
  return canyon::pdr::estimate_attitude(in, fs);
}

double max_yaw_error_after(const AttitudeScene& s, const AttitudeTrack& a, double t_from_s, double offset = 0.0) {
  double worst = 0;
  for (std::size_t i = static_cast<std::size_t>(t_from_s / s.dt_s); i < s.r.size(); ++i)
    worst = std::max(worst, std::abs(std::remainder(a.yaw_rad[i] - s.true_yaw(i) - offset, 2 * M_PI)));
  return worst;
}

}  // namespace

TEST(AttitudeFilter, FollowsAKnownYawWithTiltAndMagnetometer) {
  // 10 deg/s turn, bias-free gyro: the yaw of the y axis (true north via the declination) and the
  // tilt follow the truth. Tolerance 1 deg: the 0.3 uT magnetometer noise on a 24 uT horizontal
  // field is 0.7 deg per sample, averaged by the 10 s filter memory; tilt enters through the
  // accelerometer noise (0.05 m/s^2, 0.3 deg) the same way. The initial tilt is the mean
  // accelerometer of the first second, during which the pitch changes by 5 deg: the tilt is checked
  // after 10 s (five time constants of the 2 s tilt loop).
  const AttitudeScene s = make_scene(60.0, 10.0 * kD2r, Eigen::Vector3d::Zero());
  const AttitudeTrack a = run(s, true);
  EXPECT_TRUE(a.absolute);
  EXPECT_LT(max_yaw_error_after(s, a, 0.0), 1.0 * kD2r);
  double worst_tilt = 0;
  for (std::size_t i = 1000; i < s.r.size(); ++i) {
    const Eigen::Vector3d up_true = s.r[i].transpose().col(2), up_est = a.device_to_enu[i].conjugate() * Eigen::Vector3d::UnitZ();
    worst_tilt = std::max(worst_tilt, std::acos(std::clamp(up_true.dot(up_est), -1.0, 1.0)));
  }
  EXPECT_LT(worst_tilt, 1.0 * kD2r);
  EXPECT_EQ(a.disturbed_samples, 0u);  // an undisturbed field is never rejected
}

TEST(AttitudeFilter, GyroBiasConvergesWithTheMagnetometer) {
  // A constant bias of 1-2 deg/s on every axis, no still period: the tilt error (accelerometer) and
  // the yaw error (magnetometer) drive the bias integrator. While the device turns every body axis
  // meets both references, so all three components converge; after 300 s (about 12 time constants
  // of the 25 s tilt loop) within 0.1 deg/s, and the yaw within 2 deg.
  const Eigen::Vector3d bias(0.02, -0.03, 0.025);
  const AttitudeScene s = make_scene(300.0, 5.0 * kD2r, bias);
  const AttitudeTrack a = run(s, true);
  EXPECT_EQ(a.still_samples, 0u);
  EXPECT_LT((a.final_gyro_bias_radps - bias).cwiseAbs().maxCoeff(), 0.1 * kD2r);
  EXPECT_LT(max_yaw_error_after(s, a, 200.0), 2.0 * kD2r);
}

TEST(AttitudeFilter, GyroAndAccelerometerOnlyGiveAConsistentRelativeYaw) {
  // No magnetometer: 5 s at rest (the still window gives the bias), then 60 s of turning at 20 deg/s
  // (1200 deg in all). The yaw is relative: compared after removing the initial offset it must
  // follow the truth within 1 deg (gyro noise 0.002 rad/s per sample integrates to ~0.1 deg; the
  // bias estimate from 4 s of still samples is good to ~1e-4 rad/s, 0.4 deg after 60 s).
  const Eigen::Vector3d bias(0.01, -0.02, 0.015);
  const AttitudeScene s = make_scene(65.0, 20.0 * kD2r, bias, 5.0);
  const AttitudeTrack a = run(s, false);
  EXPECT_FALSE(a.absolute);
  EXPECT_GT(a.still_samples, 300u);
  EXPECT_LT((a.initial_gyro_bias_radps - bias).norm(), 5e-4);
  const double offset = std::remainder(a.yaw_rad[0] - s.true_yaw(0), 2 * M_PI);
  EXPECT_LT(max_yaw_error_after(s, a, 0.0, offset), 1.0 * kD2r);
  // The uncertainty grows with time since the start (the only reference).
  EXPECT_GT(a.yaw_sigma_rad.back(), a.yaw_sigma_rad[600]);
  EXPECT_GT(a.yaw_sigma_rad[600], 0.0);
  // Without the still-period bias, the yaw drifts by the z bias x 60 s: the bias matters.
  AttitudeScene moving = make_scene(60.0, 20.0 * kD2r, bias, 0.0);
  const AttitudeTrack b = run(moving, false);
  const double off_b = std::remainder(b.yaw_rad[0] - moving.true_yaw(0), 2 * M_PI);
  EXPECT_GT(max_yaw_error_after(moving, b, 0.0, off_b), 10.0 * kD2r);
}

TEST(AttitudeFilter, FieldAnomalyDoesNotTurnTheYaw) {
  // The device turns at 5 deg/s. From 20 to 30 s a steel structure adds 30 uT along East in
  // the world frame (strength and dip both change); from 40 to 45 s another rotates the horizontal
  // field by 40 deg about Up (strength and dip kept: only the consistency test can see it).
  // With the disturbance tests the yaw stays within 2 deg of the truth; with them switched off it
  // is pulled away by more than 5 deg (so the test can fail).
  AttitudeScene s = make_scene(60.0, 5.0 * kD2r, Eigen::Vector3d::Zero());
  const Eigen::AngleAxisd turn(-40.0 * kD2r, Eigen::Vector3d::UnitZ());
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    const double t = static_cast<double>(i) * s.dt_s;
    if (t >= 20.0 && t < 30.0) s.mag[i] += s.r[i].transpose() * Eigen::Vector3d(30.0, 0.0, 0.0);
    if (t >= 40.0 && t < 45.0) s.mag[i] = s.r[i].transpose() * (turn * s.field_enu());
  }
  const AttitudeTrack a = run(s, true);
  EXPECT_LT(max_yaw_error_after(s, a, 0.0), 2.0 * kD2r);
  EXPECT_GT(a.disturbed_samples, 1400u);  // 15 s of the 60 s flagged (at 100 Hz)
  double w_in = 0, w_out = 0;
  for (std::size_t i = 2000; i < 3000; ++i) w_in += a.mag_weight[i];
  for (std::size_t i = 5000; i < 6000; ++i) w_out += a.mag_weight[i];
  EXPECT_LT(w_in / 1000.0, 0.05);
  EXPECT_GT(w_out / 1000.0, 0.95);
  // The yaw uncertainty grows while the magnetometer is rejected.
  EXPECT_GT(a.yaw_sigma_rad[2999], a.yaw_sigma_rad[1999]);

  AttitudeFilter::Settings off;
  off.disturbance.strength_tolerance = 1e9;
  off.disturbance.dip_tolerance_rad = 1e9;
  off.consistency_tolerance_rad = 1e9;
  const AttitudeTrack b = run(s, true, off);
  EXPECT_GT(max_yaw_error_after(s, b, 0.0), 5.0 * kD2r);
}

TEST(AttitudeFilter, RejectsANonPositiveTimeStep) {
  AttitudeFilter f;
  const Eigen::Vector3d w = Eigen::Vector3d::Zero();
  EXPECT_THROW(f.update(0.0, &w, nullptr, nullptr), canyon::Error);
}

TEST(AttitudeFilter, DrivesThePipelineFrameWhenAGyroscopeIsGiven) {
  // The scene's signals as an ImuLog at 100 Hz through PdrPipeline: the grid's device azimuth is the
  // filter's yaw of the y axis, referred to true north with the declination given. 2 deg: the 1 deg
  // of the filter alone plus the lag of the eq. (9) magnetometer low-pass (~0.1 s at 10 deg/s).
  // Bias-free gyro: a bias b holds the yaw b / k_m off until the integrator has learned it
  // (GyroBiasConvergesWithTheMagnetometer).
  const AttitudeScene s = make_scene(60.0, 10.0 * kD2r, Eigen::Vector3d::Zero());
  canyon::pdr::ImuLog log;
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    const double t = static_cast<double>(i) * s.dt_s;
    log.accel_mps2.push_back(t, s.accel[i]);
    log.gyro_radps.push_back(t, s.gyro[i]);
    log.mag_ut.push_back(t, s.mag[i]);
  }
  canyon::pdr::PdrPipeline::Settings ps;
  ps.declination_rad = s.declination_rad;
  const canyon::pdr::PdrResult r = canyon::pdr::PdrPipeline(ps).run(log);
  EXPECT_EQ(r.report.attitude_filter_samples, s.r.size());
  EXPECT_EQ(r.report.heading_reference, canyon::pdr::HeadingReference::true_north);
  ASSERT_EQ(r.signals.device_azimuth_rad.size(), s.r.size());
  double worst = 0;
  for (std::size_t i = 1000; i < s.r.size(); ++i)
    worst = std::max(worst, std::abs(std::remainder(r.signals.device_azimuth_rad[i] - s.true_yaw(i), 2 * M_PI)));
  EXPECT_LT(worst, 2.0 * kD2r);
  // Without the gyroscope the same log goes through getRotationMatrix per sample, as before.
  ps.use_gyroscope = false;
  const canyon::pdr::PdrResult g = canyon::pdr::PdrPipeline(ps).run(log);
  EXPECT_EQ(g.report.attitude_filter_samples, 0u);
  EXPECT_GT(g.report.magnetic_frame_samples, 0u);
  EXPECT_TRUE(g.signals.device_azimuth_sigma_rad.empty());
}

TEST(HeadingOffset, LearnedFromPcaWhereItAgreesElseConfigured) {
  // Synthetic straight walk (synthetic_walk.hpp: clean inverted-pendulum accelerations, PCA works)
  // with the phone's y axis held 90 deg off the walking direction. The default (device axis +
  // configured offset 0) is off by the 90 deg; the offset learned from PCA recovers the walking
  // direction within 3 deg (the PCA tolerance of the synthetic tests); a configured 90 deg offset does too.
  canyon::pdr::test::SyntheticWalk w;
  w.heading_rad = 20.0 * kD2r;
  w.device_yaw_offset_rad = 90.0 * kD2r;
  const canyon::pdr::ImuLog log = w.make();
  auto median_error = [&](const canyon::pdr::PdrPipeline::Settings& s, canyon::pdr::HeadingSource expect) {
    const canyon::pdr::PdrResult r = canyon::pdr::PdrPipeline(s).run(log);
    std::vector<double> e;
    std::size_t with_source = 0;
    for (const auto& st : r.track.steps()) {
      e.push_back(std::abs(std::remainder(st.heading_rad - w.heading_rad, 2 * M_PI)));
      with_source += st.heading_source == expect ? 1 : 0;
    }
    EXPECT_GT(with_source, r.track.steps().size() / 2);
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
    return e[e.size() / 2];
  };
  canyon::pdr::PdrPipeline::Settings s;
  EXPECT_NEAR(median_error(s, canyon::pdr::HeadingSource::device_axis), 90.0 * kD2r, 3.0 * kD2r);
  s.heading.learn_axis_offset = true;
  EXPECT_LT(median_error(s, canyon::pdr::HeadingSource::device_offset), 3.0 * kD2r);
  s.heading.learn_axis_offset = false;
  s.heading.device_axis_offset_rad = -90.0 * kD2r;  // heading = device azimuth + offset
  EXPECT_LT(median_error(s, canyon::pdr::HeadingSource::device_axis), 3.0 * kD2r);
}
