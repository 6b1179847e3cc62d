// SPDX-License-Identifier: MIT
#pragma once
/// \file solution_io.hpp
/// Writers of a method's track: canyon CSV (the columns scripts rely on), RTKLIB .pos (so existing
/// tools plot it), KML and GeoJSON. Every writer emits one record per epoch that has a position;
/// the CSV has one row per input epoch, with the status where there is no solution.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/methods/epoch_solution.hpp>

namespace canyon::methods {

namespace detail {
/// Flushes and closes a track file, so that a full disk or a broken pipe is an error rather than a
/// truncated track that looks complete.
inline void finish_track_file(std::ofstream& f, const std::string& path) {
  f.flush();
  f.close();
  if (f.fail()) throw Error(path + ": write error (disk full, or the file became unwritable)");
}
}  // namespace detail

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

/// The RTKLIB quality flag Q of a row (rtklib.h: SOLQ_NONE 0, FIX 1, FLOAT 2, SBAS 3, DGPS 4,
/// SINGLE 5, PPP 6, DR 7): ok → 5 (single: code-based), motion_only → 7 (dead reckoning: carried by
/// the motion/PDR factors or the filter's prediction alone), suspect → 0 (no valid quality; the row
/// is still written so nothing is lost), no_solution → 0 (not written).
inline int pos_quality(SolutionStatus s) {
  switch (s) {
    case SolutionStatus::Ok: return 5;
    case SolutionStatus::MotionOnly: return 7;
    case SolutionStatus::Suspect: return 0;
    case SolutionStatus::NoSolution: return 0;
  }
  return 0;
}

/// RTKLIB solution format (lat/lon/height in degrees, GPST week/tow), readable by rtkplot. Q follows
/// the status (pos_quality); every row with a position is written, suspect ones with Q = 0.
inline void write_solution_pos(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& program) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot open file for writing");
  f << "% program   : " << program << "\n% pos mode  : single\n% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,"
       "3:sbas,4:dgps,5:single,6:ppp,7:dr,0:suspect,ns=# of satellites)\n"
    << "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  "
       "sdeu(m)  sdun(m) age(s)  ratio\n";
  char line[256];
  for (const auto& s : sol) {
    if (s.status == SolutionStatus::NoSolution || !s.position_ecef_m.allFinite()) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    const double sd = std::isfinite(s.sigma_h_m) ? s.sigma_h_m / std::sqrt(2.0) : 0.0;
    std::snprintf(line, sizeof line, "%4d %10.3f   %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f\n",
                  s.time.week(), s.time.tow_s(), g.lat_rad * 180.0 / gnss::kPi, g.lon_rad * 180.0 / gnss::kPi, g.height_m,
                  pos_quality(s.status), s.num_sats, sd, sd, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    f << line;
  }
  detail::finish_track_file(f, path);
}

inline void write_solution_kml(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& name) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot open file for writing");
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document><name>" << name
    << "</name><Placemark><name>" << name << "</name><LineString><tessellate>1</tessellate><coordinates>\n";
  char line[96];
  for (const auto& s : sol) {
    if (s.status == SolutionStatus::NoSolution || !s.position_ecef_m.allFinite()) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    std::snprintf(line, sizeof line, "%.9f,%.9f,%.3f\n", g.lon_rad * 180.0 / gnss::kPi, g.lat_rad * 180.0 / gnss::kPi, g.height_m);
    f << line;
  }
  f << "</coordinates></LineString></Placemark></Document></kml>\n";
  detail::finish_track_file(f, path);
}

inline void write_solution_geojson(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& name) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot open file for writing");
  f << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\",\"properties\":{\"name\":\"" << name
    << "\"},\"geometry\":{\"type\":\"LineString\",\"coordinates\":[";
  bool first = true;
  char pt[96];
  for (const auto& s : sol) {
    if (s.status == SolutionStatus::NoSolution || !s.position_ecef_m.allFinite()) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    std::snprintf(pt, sizeof pt, "%s[%.9f,%.9f,%.3f]", first ? "" : ",", g.lon_rad * 180.0 / gnss::kPi, g.lat_rad * 180.0 / gnss::kPi,
                  g.height_m);
    f << pt;
    first = false;
  }
  f << "]}}]}\n";
  detail::finish_track_file(f, path);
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
