// SPDX-License-Identifier: MIT
#pragma once
/// \file orientation.hpp
/// Device orientation from gravity and the magnetic field, computed as Android's
/// `SensorManager.getRotationMatrix(R, I, gravity, geomagnetic)` documents and implements it
/// (paper Section III.C.1, ref. [43]), re-written here:
///
///   A = gravity (device frame; specific force at rest, i.e. pointing up), E = geomagnetic field.
///   Reject if |A|^2 < 0.01 g^2 (free fall: no usable gravity).
///   H = E x A; reject if |H| < 0.1 (field parallel to gravity, or no field); H /= |H|  -> East
///   A /= |A|                                                                         -> Up
///   M = A x H                                                                        -> (magnetic) North
///   R = [H; M; A] (rows), so that v_world = R v_device with world axes East, North, Up.
///   Inclination matrix I = [1 0 0; 0 c s; 0 -s c], c = E.M/|E|, s = E.A/|E| (s = sin of the dip).
///
/// The "North" of R is magnetic north; `apply_declination` turns it to true north when the
/// declination is known. Without a magnetometer, `gravity_only_rotation` gives a frame whose Up is
/// exact and whose "North" is a device axis projected on the horizontal: headings in that frame
/// are relative to the device, not to geographic north.

#include <cmath>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace canyon::pdr {

/// Standard gravity, m/s^2, used by Android's free-fall test.
inline constexpr double kStandardGravity_mps2 = 9.80665;

/// Android `getRotationMatrix`: the rotation from the device frame to East-North-Up (magnetic
/// north). `gravity` in m/s^2 (specific force, up), `geomagnetic` in any unit (microtesla on
/// Android: the 0.1 rejection threshold assumes microtesla). nullopt where Android returns false.
/// If `inclination` is given it receives Android's I matrix.
inline std::optional<Eigen::Matrix3d> rotation_matrix(const Eigen::Vector3d& gravity, const Eigen::Vector3d& geomagnetic,
                                                      Eigen::Matrix3d* inclination = nullptr) {
  const double normsq_a = gravity.squaredNorm();
  const double free_fall_gravity_squared = 0.01 * kStandardGravity_mps2 * kStandardGravity_mps2;
  if (normsq_a < free_fall_gravity_squared) return std::nullopt;  // device in free fall
  Eigen::Vector3d h = geomagnetic.cross(gravity);
  const double norm_h = h.norm();
  if (norm_h < 0.1) return std::nullopt;  // in space, near a magnetic pole, or field along gravity
  h /= norm_h;
  const Eigen::Vector3d a = gravity / std::sqrt(normsq_a);
  const Eigen::Vector3d m = a.cross(h);
  Eigen::Matrix3d r;
  r.row(0) = h.transpose();
  r.row(1) = m.transpose();
  r.row(2) = a.transpose();
  if (inclination != nullptr) {
    const double inv_e = 1.0 / geomagnetic.norm();
    const double c = geomagnetic.dot(m) * inv_e;
    const double s = geomagnetic.dot(a) * inv_e;
    *inclination << 1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c;
  }
  return r;
}

/// Magnetic dip (inclination) angle in radians from Android's I matrix, as
/// `SensorManager.getInclination` does: atan2(I[5], I[4]).
inline double inclination_rad(const Eigen::Matrix3d& inclination) {
  return std::atan2(inclination(1, 2), inclination(1, 1));
}

/// Turns a device-to-ENU(magnetic north) rotation into device-to-ENU(true north). Declination
/// `declination_rad` is positive when magnetic north lies east of true north; true azimuth =
/// magnetic azimuth + declination, so the world frame is rotated by -declination about Up.
inline Eigen::Matrix3d apply_declination(const Eigen::Matrix3d& r_device_to_enu_mag, double declination_rad) {
  const double c = std::cos(declination_rad), s = std::sin(declination_rad);
  Eigen::Matrix3d rz;
  rz << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return rz * r_device_to_enu_mag;
}

/// Azimuth of the device's y axis (top of the screen) from "North", clockwise, radians in (-pi, pi]:
/// Android `getOrientation`'s first value, atan2(R[1], R[4]).
inline double device_azimuth_rad(const Eigen::Matrix3d& r_device_to_enu) {
  return std::atan2(r_device_to_enu(0, 1), r_device_to_enu(1, 1));
}

/// A device-to-"ENU" rotation from gravity alone: Up exact, "North" = the horizontal projection of
/// `reference_axis` (a device-frame direction; choose one far from vertical, e.g. with
/// `pick_reference_axis`). Headings in this frame are relative to the device. nullopt in free fall
/// or if the reference axis is within ~1 degree of vertical.
inline std::optional<Eigen::Matrix3d> gravity_only_rotation(const Eigen::Vector3d& gravity,
                                                            const Eigen::Vector3d& reference_axis) {
  const double ng = gravity.norm();
  if (ng * ng < 0.01 * kStandardGravity_mps2 * kStandardGravity_mps2) return std::nullopt;
  const Eigen::Vector3d up = gravity / ng;
  Eigen::Vector3d north = reference_axis - reference_axis.dot(up) * up;
  const double nn = north.norm();
  if (nn < 0.02 * reference_axis.norm()) return std::nullopt;
  north /= nn;
  const Eigen::Vector3d east = north.cross(up);
  Eigen::Matrix3d r;
  r.row(0) = east.transpose();
  r.row(1) = north.transpose();
  r.row(2) = up.transpose();
  return r;
}

/// The device axis to use as the gravity-only frame's "North": +y (top of the screen, the walking
/// direction of a phone held in front) unless y is within 45 degrees of vertical, then -z (out of
/// the back of the screen, the walking direction of a phone held upright). Decide once per recording
/// (from the mean gravity), so that the heading reference does not jump.
inline Eigen::Vector3d pick_reference_axis(const Eigen::Vector3d& mean_gravity) {
  const Eigen::Vector3d up = mean_gravity.normalized();
  if (std::abs(up.y()) < std::sqrt(0.5)) return Eigen::Vector3d::UnitY();
  return -Eigen::Vector3d::UnitZ();
}

}  // namespace canyon::pdr
