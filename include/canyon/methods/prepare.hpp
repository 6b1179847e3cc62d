// SPDX-License-Identifier: MIT
#pragma once
/// \file prepare.hpp
/// Builds the input every method shares: the single-point solution of each epoch with its prepared
/// measurements (gnss/spp.hpp, masks from the method configuration) and, with IMU data, the PDR
/// displacement between consecutive epochs (pdr/pdr_pipeline.hpp, eq. (11)) rotated to ECEF at
/// the epoch's single-point position (or the last one known).

#include <optional>

#include "canyon/gnss/spp.hpp"
#include "canyon/methods/epoch_solution.hpp"
#include "canyon/methods/method_config.hpp"
#include "canyon/pdr/pdr_pipeline.hpp"

namespace canyon::methods {

/// The SPP settings implied by a method configuration (its masks; everything else SPP's defaults).
inline gnss::SppSettings spp_settings(const MethodConfig& cfg, const gnss::KlobucharCoefficients& klobuchar) {
  gnss::SppSettings s;
  s.mask.min_elevation_rad = cfg.elevation_mask_deg * M_PI / 180.0;
  s.mask.min_cn0_dbhz = cfg.cn0_mask_dbhz;
  s.klobuchar = klobuchar;
  return s;
}

inline MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                 const gnss::SppSettings& spp, const pdr::PdrTrack* track) {
  MethodInput in;
  in.epochs = gnss::solve_spp(log, eph, spp);
  if (track) {
    in.pdr.resize(in.epochs.size());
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
      const pdr::Displacement d = track->displacement_ecef(in.epochs[t - 1].time, in.epochs[t].time, ref);
      if (!d.delta_m.allFinite() || !d.cov_m2.allFinite()) continue;
      in.pdr[t].valid = true;
      in.pdr[t].delta_ecef_m = d.delta_m;
      in.pdr[t].covariance_m2 = d.cov_m2;
      in.pdr[t].steps = static_cast<int>(std::lround(d.steps));
    }
  }
  return in;
}

}  // namespace canyon::methods
