// SPDX-License-Identifier: MIT
#pragma once
/// \file solution_io.hpp
/// canyon's CSV of a method's track (the columns scripts rely on: one row per input epoch, with the
/// status where there is no solution) and the PDR calibration CSV. The formats for other tools
/// (RTKLIB .pos, KML, GPX, GeoJSON, NMEA) are in methods/track_export.hpp, included here.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/track_export.hpp>

namespace canyon::methods {

/// The columns of canyon's solution CSV:
/// `gps_week,gps_tow,unix_ms,lat_deg,lon_deg,height_m,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_h_m,num_sats,status,sigma_up_m`
/// (sigma_h_m = √(C_EE + C_NN), sigma_up_m = √C_UU of EpochSolution::covariance_enu_m2), plus with
/// `with_errors` `error_h_m,error_e_m,error_n_m,error_up_m`: the error against truth, position minus
/// truth in East-North-Up at the truth position (evaluation.hpp), empty where unknown (error_up_m
/// also where the truth has no height).
inline std::vector<io::CsvColumn> solution_csv_columns(bool with_errors = false) {
  std::vector<io::CsvColumn> cols{{"gps_week"}, {"gps_tow", 3}, {"unix_ms"}, {"lat_deg", 9}, {"lon_deg", 9},
                                  {"height_m", 3}, {"x_m", 3}, {"y_m", 3}, {"z_m", 3}, {"vx_mps", 3},
                                  {"vy_mps", 3}, {"vz_mps", 3}, {"sigma_h_m", 3}, {"num_sats"}, {"status"},
                                  {"sigma_up_m", 3}};
  if (with_errors)
    for (const char* c : {"error_h_m", "error_e_m", "error_n_m", "error_up_m"}) cols.push_back({c, 3});
  return cols;
}

namespace detail {
/// The columns of a solution row up to sigma_up_m.
inline void write_solution_fields(io::CsvWriter& w, const EpochSolution& s) {
  w.add(s.time.week()).add(s.time.tow_s()).add(static_cast<std::int64_t>(s.time.to_unix_ms()));
  if (s.status != SolutionStatus::NoSolution && s.position_ecef_m.allFinite()) {
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    w.add(g.lat_rad * 180.0 / gnss::kPi).add(g.lon_rad * 180.0 / gnss::kPi).add(g.height_m);
    w.add(s.position_ecef_m.x()).add(s.position_ecef_m.y()).add(s.position_ecef_m.z());
  } else {
    for (int k = 0; k < 6; ++k) w.add(NAN);
  }
  w.add(s.velocity_ecef_mps.x()).add(s.velocity_ecef_mps.y()).add(s.velocity_ecef_mps.z());
  w.add(s.sigma_h_m).add(s.num_sats).add(std::string_view(to_string(s.status))).add(s.sigma_up_m());
}
}  // namespace detail

/// One row of the solution CSV (a writer made with solution_csv_columns(error != nullptr)); with
/// only the horizontal error `error`, the ENU error columns are empty.
inline void write_solution_row(io::CsvWriter& w, const EpochSolution& s, const double* error = nullptr) {
  detail::write_solution_fields(w, s);
  if (error) w.add(*error).add(NAN).add(NAN).add(NAN);
  w.end_row();
}

/// One row of the solution CSV with its error columns (a writer made with solution_csv_columns(true)):
/// `enu_error_m` is position minus truth in East-North-Up (evaluation.hpp, enu_error_m).
inline void write_solution_row(io::CsvWriter& w, const EpochSolution& s, const Eigen::Vector3d& enu_error_m) {
  detail::write_solution_fields(w, s);
  w.add(std::hypot(enu_error_m.x(), enu_error_m.y())).add(enu_error_m.x()).add(enu_error_m.y()).add(enu_error_m.z());
  w.end_row();
}

/// The whole solution CSV (see solution_csv_columns).
inline void write_solution_csv(const std::string& path, const std::vector<EpochSolution>& sol,
                               const std::vector<double>* errors = nullptr) {
  io::CsvWriter w(path, solution_csv_columns(errors != nullptr));
  for (std::size_t i = 0; i < sol.size(); ++i) write_solution_row(w, sol[i], errors ? &(*errors)[i] : nullptr);
  w.close();  // reports a write error (a full disk) instead of leaving a truncated track
}

/// The whole solution CSV with its error columns, one ENU error per row (evaluation.hpp, enu_errors).
inline void write_solution_csv(const std::string& path, const std::vector<EpochSolution>& sol,
                               const std::vector<Eigen::Vector3d>& enu_errors_m) {
  if (enu_errors_m.size() != sol.size())
    throw Error(path + ": " + std::to_string(enu_errors_m.size()) + " errors for " + std::to_string(sol.size()) + " rows");
  io::CsvWriter w(path, solution_csv_columns(true));
  for (std::size_t i = 0; i < sol.size(); ++i) write_solution_row(w, sol[i], enu_errors_m[i]);
  w.close();
}

/// The columns of the PDR calibration CSV (one row per calibration block, MethodResult::pdr_calibration):
/// `gps_week,tow_begin_s,tow_end_s,epochs,stride_scale,stride_scale_sigma,heading_offset_deg,heading_offset_sigma_deg`
/// (week and times of the block's start and end, the PDR factors using it, the estimates with 1-σ from
/// the marginals; a σ is empty for a quantity the configuration does not estimate).
inline std::vector<io::CsvColumn> pdr_calibration_csv_columns() {
  return {{"gps_week"}, {"tow_begin_s", 3}, {"tow_end_s", 3}, {"epochs"}, {"stride_scale", 5}, {"stride_scale_sigma", 5},
          {"heading_offset_deg", 3}, {"heading_offset_sigma_deg", 3}};
}

/// Writes the PDR calibration CSV (pdr_calibration_csv_columns).
inline void write_pdr_calibration_csv(const std::string& path, const std::vector<PdrCalibrationSample>& cal) {
  io::CsvWriter w(path, pdr_calibration_csv_columns());
  for (const PdrCalibrationSample& c : cal) {
    w.add(c.t_begin.week()).add(c.t_begin.tow_s()).add(c.t_end.tow_s() + 604800.0 * (c.t_end.week() - c.t_begin.week()));
    w.add(c.epochs).add(c.stride_scale).add(c.stride_scale_sigma);
    w.add(c.heading_offset_rad * 180.0 / gnss::kPi).add(c.heading_offset_sigma_rad * 180.0 / gnss::kPi);
    w.end_row();
  }
  w.close();
}

}  // namespace canyon::methods
