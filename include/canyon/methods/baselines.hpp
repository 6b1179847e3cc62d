// SPDX-License-Identifier: MIT
#pragma once
/// \file baselines.hpp
/// The two baselines: WLS (the single-point solution of every epoch, gnss/spp.hpp) and PDR (dead
/// reckoning from the first single-point fix, with the PDR displacements alone). Both apply the
/// integrity checks of `cfg` (integrity.hpp) to their rows.

#include <string>

#include <canyon/gnss/frames.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

inline MethodResult run_wls(const MethodInput& in, const MethodConfig& cfg = MethodConfig()) {
  MethodResult r;
  r.solutions.resize(in.epochs.size());
  for (std::size_t t = 0; t < in.epochs.size(); ++t) {
    const auto& e = in.epochs[t];
    EpochSolution& s = r.solutions[t];
    s.time = e.time;
    s.num_sats = e.num_used;
    if (!e.has_position()) {
      s.status = SolutionStatus::NoSolution;
      s.detail = std::string("single point: ") + gnss::to_string(e.status);
      continue;
    }
    s.status = SolutionStatus::Ok;
    s.position_ecef_m = e.position_ecef_m;
    if (e.has_velocity) s.velocity_ecef_mps = e.velocity_ecef_mps;
    s.set_position_covariance_ecef(e.position_cov_m2);
    for (const auto& p : e.measurements)
      if (p.used && std::isfinite(p.residual_m)) r.residuals.add(ResidualKind::pseudorange, e.time, p.sat, p.residual_m);
  }
  // the track's variance factor: Σχ² / Σ redundancy of the fixes that have redundancy
  double chi2 = 0.0, dof = 0.0;
  for (const auto& e : in.epochs)
    if (e.has_position() && e.redundancy() > 0 && std::isfinite(e.chi2)) chi2 += e.chi2, dof += e.redundancy();
  if (dof > 0.0) r.variance_factor = chi2 / dof;
  r.covariance_scale = cfg.covariance_scale(r.variance_factor);
  scale_position_covariances(r.solutions, r.covariance_scale);
  check_integrity(r, in, cfg, IntegrityMeasurements::SinglePoint);
  return r;
}

inline MethodResult run_pdr_only(const MethodInput& in, const MethodConfig& cfg = MethodConfig()) {
  if (!in.has_imu()) throw Error("canyon: PDR needs IMU data (--imu or a log with accelerometer records)");
  require_geographic_pdr(Method::PDR, in, cfg);  // dead reckoning takes the directions as geographic
  MethodResult r;
  r.solutions.resize(in.epochs.size());
  bool started = false;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t t = 0; t < in.epochs.size(); ++t) {
    const auto& e = in.epochs[t];
    EpochSolution& s = r.solutions[t];
    s.time = e.time;
    if (!started) {
      if (!e.has_position()) {
        s.status = SolutionStatus::NoSolution;
        s.detail = "before the first single-point fix (the start of dead reckoning)";
        continue;
      }
      started = true;
      p = e.position_ecef_m;
      cov = e.position_cov_m2.allFinite() ? e.position_cov_m2 : Eigen::Matrix3d::Identity() * 25.0;
    } else if (in.pdr[t].valid) {
      p += in.pdr[t].delta_ecef_m;
      cov += in.pdr[t].covariance_m2;
    }
    s.status = SolutionStatus::MotionOnly;
    s.position_ecef_m = p;
    s.set_position_covariance_ecef(cov);
  }
  check_integrity(r, in, cfg, IntegrityMeasurements::Selected);
  return r;
}

}  // namespace canyon::methods
