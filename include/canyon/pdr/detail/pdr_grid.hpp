// SPDX-License-Identifier: MIT
#pragma once
/// \file pdr_grid.hpp
/// The series PdrPipeline (pdr_pipeline.hpp) works on, all on the accelerometer's processing grid,
/// and the steps that make them: another sensor's series resampled onto the grid, and the gravity
/// estimate with the device reference axis taken from it.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include <canyon/pdr/imu_preprocess.hpp>
#include <canyon/pdr/orientation.hpp>

namespace canyon::pdr::detail {

/// Inputs of the pipeline on one grid. Invariant: every series of the grid has the size, origin,
/// t0_s and dt_s of `accel_raw`.
struct PdrGrid {
  CleanSeries accel;                     ///< sanitized accelerometer (its origin is the grid's)
  UniformSeries accel_raw;               ///< the accelerometer on the grid, unfiltered
  UniformSeries accel_filtered;          ///< eq. (8)
  UniformSeries mag_filtered;            ///< eq. (9) magnetometer (meaningful when have_mag)
  bool have_mag = false;
  UniformSeries gyro;                    ///< gyroscope (meaningful when have_gyro)
  bool have_gyro = false;
  std::vector<Eigen::Vector3d> gravity;  ///< zero_phase_gravity of accel_raw
  Eigen::Vector3d reference_axis = Eigen::Vector3d::UnitZ();  ///< device axis whose azimuth is tracked
  std::size_t size() const noexcept { return accel_raw.size(); }
};

/// `c` (any origin) resampled onto the grid of `grid` (same origin, span and size; grid points past
/// the end of `c` invalid). `grid` must not be empty.
inline UniformSeries onto_grid(CleanSeries c, const UniformSeries& grid, double rate_hz, double max_gap_s) {
  const std::size_t n = grid.size();
  const double shift = c.origin - grid.origin;
  for (double& t : c.t_s) t += shift;
  c.origin = grid.origin;
  UniformSeries out = resample_uniform(c, rate_hz, max_gap_s, grid.t0_s, grid.t_s(n - 1));
  out.valid.resize(n, 0);
  out.value.resize(n, Eigen::Vector3d::Zero());
  return out;
}

/// Gravity: the valid samples of `a` through a first-order low-pass of time constant
/// `time_constant_s` (coefficient exp(-dt / tau)), forward then backward (zero phase); a gap
/// restarts the filter at its next valid sample.
inline std::vector<Eigen::Vector3d> zero_phase_gravity(const UniformSeries& a, double time_constant_s) {
  const std::size_t n = a.size();
  std::vector<Eigen::Vector3d> grav = a.value;
  const double ag = std::exp(-a.dt_s / time_constant_s);
  for (int pass = 0; pass < 2; ++pass) {
    bool have = false;
    Eigen::Vector3d st = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = pass == 0 ? k : n - 1 - k;
      if (!a.valid[i]) {
        have = false;
        continue;
      }
      st = have ? Eigen::Vector3d(ag * st + (1.0 - ag) * grav[i]) : grav[i];
      have = true;
      grav[i] = st;
    }
  }
  return grav;
}

/// The device reference axis (pick_reference_axis) for the mean of `gravity` over the valid
/// samples (+z when that mean is zero).
inline Eigen::Vector3d reference_axis(const std::vector<Eigen::Vector3d>& gravity,
                                      const std::vector<std::uint8_t>& valid) {
  Eigen::Vector3d mean_g = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < gravity.size(); ++i)
    if (valid[i]) mean_g += gravity[i];
  return pick_reference_axis(mean_g.norm() > 0 ? mean_g : Eigen::Vector3d::UnitZ());
}

}  // namespace canyon::pdr::detail
