// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_csv.hpp
/// Writers of canyon's single-point-positioning results (gnss/spp.hpp) through canyon's one CSV
/// writer: one row per epoch (status, ECEF and geodetic position, its standard deviations, clocks,
/// velocity, DOPs, counts) and, optionally, one row per prepared measurement (the per-satellite
/// records: corrections, elevation, sigma, residuals, use). Blank fields where a value is NaN.

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/io/csv.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace canyon::io {

/// One row per epoch: gps_time_s (9 decimals), status, x/y/z (m, ECEF), lat/lon (deg), h (m,
/// ellipsoidal), sd_x/y/z (m, a-priori), clock_<sys>_m per system, vel_x/y/z (m/s, ECEF),
/// clock_drift_mps, gdop/pdop/hdop/vdop, used, rejected, usable, chi2.
inline void write_spp_csv(const std::string& path, const std::vector<gnss::SppEpochResult>& res) {
  std::vector<CsvColumn> cols = {{"gps_time_s", 9}, {"status", -1}, {"x_m", 4},  {"y_m", 4},  {"z_m", 4},
                                 {"lat_deg", 9},   {"lon_deg", 9}, {"h_m", 4},  {"sd_x_m", 3}, {"sd_y_m", 3},
                                 {"sd_z_m", 3}};
  for (int k = 0; k < gnss::kNumSystems; ++k)
    cols.push_back({std::string("clock_") + gnss::system_char(static_cast<gnss::System>(k)) + "_m", 4});
  for (const char* n : {"vel_x_mps", "vel_y_mps", "vel_z_mps", "clock_drift_mps"}) cols.push_back({n, 4});
  for (const char* n : {"gdop", "pdop", "hdop", "vdop"}) cols.push_back({n, 3});
  for (const char* n : {"used", "rejected", "usable"}) cols.push_back({n, -1});
  cols.push_back({"chi2", 4});
  CsvWriter w(path, cols);
  for (const auto& r : res) {
    w.add(static_cast<double>(r.time.whole_s()) + r.time.frac_s()).add(gnss::to_string(r.status));
    const gnss::Geodetic g = r.has_position() ? gnss::ecef_to_geodetic(r.position_ecef_m)
                                              : gnss::Geodetic{NAN, NAN, NAN};
    w.add(r.position_ecef_m.x()).add(r.position_ecef_m.y()).add(r.position_ecef_m.z());
    w.add(g.lat_rad * gnss::kRadToDeg).add(g.lon_rad * gnss::kRadToDeg).add(g.height_m);
    for (int k = 0; k < 3; ++k) w.add(std::sqrt(r.position_cov_m2(k, k)));
    for (double c : r.clock_bias_m) w.add(c);
    w.add(r.velocity_ecef_mps.x()).add(r.velocity_ecef_mps.y()).add(r.velocity_ecef_mps.z()).add(r.clock_drift_mps);
    w.add(r.dop.gdop).add(r.dop.pdop).add(r.dop.hdop).add(r.dop.vdop);
    w.add(r.num_used).add(r.num_rejected).add(r.num_usable).add(r.chi2);
    w.end_row();
  }
}

/// One row per prepared measurement of every epoch: gps_time_s, sat, signal, used, reject, el/az
/// (deg), cn0, pseudorange, corrected pseudorange, satellite clock, iono, tropo (m), sigma (m),
/// residual (m), normalised residual, range rate and its residual (m/s).
inline void write_spp_measurements_csv(const std::string& path, const std::vector<gnss::SppEpochResult>& res) {
  CsvWriter w(path, {{"gps_time_s", 9}, {"sat", -1}, {"signal", -1}, {"used", -1}, {"reject", -1},
                     {"elevation_deg", 3}, {"azimuth_deg", 3}, {"cn0_dbhz", 2}, {"pseudorange_m", 3},
                     {"corrected_pseudorange_m", 3}, {"satellite_clock_m", 3}, {"iono_m", 3}, {"tropo_m", 3},
                     {"sigma_m", 3}, {"residual_m", 3}, {"normalised_residual", 3}, {"range_rate_mps", 4},
                     {"range_rate_residual_mps", 4}});
  for (const auto& r : res) {
    for (const auto& m : r.measurements) {
      w.add(static_cast<double>(r.time.whole_s()) + r.time.frac_s()).add(m.sat.to_string()).add(m.signal.to_string());
      w.add(m.used ? 1 : 0).add(gnss::to_string(m.reject));
      w.add(m.elevation_rad * gnss::kRadToDeg).add(m.azimuth_rad * gnss::kRadToDeg).add(m.cn0_dbhz);
      w.add(m.pseudorange_m).add(m.corrected_pseudorange_m).add(m.satellite_clock_m).add(m.iono_m).add(m.tropo_m);
      w.add(m.sigma_m).add(m.residual_m).add(m.normalised_residual).add(m.range_rate_mps).add(m.range_rate_residual_mps);
      w.end_row();
    }
  }
}

}  // namespace canyon::io
