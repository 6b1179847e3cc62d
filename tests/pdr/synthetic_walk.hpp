// SPDX-License-Identifier: MIT
#pragma once
/// \file synthetic_walk.hpp
/// Test helper: accelerometer and magnetometer samples of an idealised walk whose every step is known.
///
/// Walking model (inverted pendulum, the relation heading.hpp relies on): with phase
/// phi = 2 pi f (t - t_dip) after each step's vertical dip,
///   vertical specific force a_V = g - A_v cos(phi)      (dip at phi = 0),
///   forward acceleration     a_F = A_f sin(phi)         (positive right after the dip),
///   lateral acceleration     a_L = A_l sin(phi / 2)     (sway at the stride frequency).
/// The device is rigidly held at a fixed attitude (yaw offset from the walking direction, pitch,
/// roll); the magnetic field has horizontal strength B_h towards magnetic north (declination D east
/// of true north) and B_z downwards.

#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <canyon/pdr/imu_sample.hpp>

namespace canyon::pdr::test {

struct SyntheticWalk {
  double rate_hz = 100.0;
  double mag_rate_hz = 50.0;
  double duration_s = 60.0;
  double still_before_s = 3.0;  ///< standing still before the first step
  double still_after_s = 3.0;
  double cadence_hz = 1.8;      ///< steps per second
  double heading_rad = 0.0;     ///< walking azimuth (true north)
  double a_vertical_mps2 = 2.0, a_forward_mps2 = 1.5, a_lateral_mps2 = 0.6;
  double device_yaw_offset_rad = 0.0;  ///< device y-axis azimuth minus walking azimuth
  double pitch_rad = 0.3, roll_rad = -0.1;
  double declination_rad = 0.0;
  double b_horizontal_ut = 20.0, b_down_ut = 40.0;
  double accel_noise_mps2 = 0.05, mag_noise_ut = 0.3;
  bool with_magnetometer = true;
  unsigned seed = 1;

  double walk_start_s() const { return still_before_s; }
  /// The walk lasts a whole number of steps, so it starts and ends on a vertical peak.
  double walk_end_s() const {
    return walk_start_s() + std::floor((duration_s - still_after_s - walk_start_s()) * cadence_hz) / cadence_hz;
  }
  /// Number of complete steps (dips) in the walking span; the first dip is half a period after the start.
  int true_steps() const {
    int n = 0;
    for (double t = walk_start_s() + 0.5 / cadence_hz; t <= walk_end_s() - 0.5 / cadence_hz + 1e-9; t += 1.0 / cadence_hz) ++n;
    return n;
  }

  /// Device-to-ENU(true) rotation.
  Eigen::Matrix3d attitude() const {
    const double yaw = heading_rad + device_yaw_offset_rad;
    return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
  }

  /// Specific force in ENU at time t.
  Eigen::Vector3d specific_force_enu(double t) const {
    const double g = 9.80665;
    Eigen::Vector3d f(0.0, 0.0, g);
    const double t_first_dip = walk_start_s() + 0.5 / cadence_hz;
    if (t >= walk_start_s() && t <= walk_end_s()) {
      const double phi = 2.0 * M_PI * cadence_hz * (t - t_first_dip);
      const Eigen::Vector3d fwd(std::sin(heading_rad), std::cos(heading_rad), 0.0);
      const Eigen::Vector3d lat(std::cos(heading_rad), -std::sin(heading_rad), 0.0);
      // Fade in/out over half a step so the start and end are not steps of their own.
      f.z() -= a_vertical_mps2 * std::cos(phi);
      f += a_forward_mps2 * std::sin(phi) * fwd + a_lateral_mps2 * std::sin(0.5 * phi) * lat;
    }
    return f;
  }

  ImuLog make() const {
    ImuLog log;
    std::mt19937 rng(seed);
    std::normal_distribution<double> na(0.0, accel_noise_mps2), nm(0.0, mag_noise_ut);
    const Eigen::Matrix3d r = attitude();
    for (double t = 0.0; t <= duration_s; t += 1.0 / rate_hz) {
      const Eigen::Vector3d dev = r.transpose() * specific_force_enu(t);
      log.accel_mps2.push_back(t, dev + Eigen::Vector3d(na(rng), na(rng), na(rng)));
    }
    if (with_magnetometer) {
      const Eigen::Vector3d b(b_horizontal_ut * std::sin(declination_rad), b_horizontal_ut * std::cos(declination_rad),
                              -b_down_ut);
      for (double t = 0.0; t <= duration_s; t += 1.0 / mag_rate_hz)
        log.mag_ut.push_back(t, r.transpose() * b + Eigen::Vector3d(nm(rng), nm(rng), nm(rng)));
    }
    return log;
  }
};

}  // namespace canyon::pdr::test
