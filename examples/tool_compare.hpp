// SPDX-License-Identifier: MIT
#pragma once
// What `canyon compare` writes beyond the error statistics, with or without ground truth: each
// method's availability, residual statistics and distance from a reference method (the columns
// appended to summary.csv), the residual files with epoch and satellite, and satellites.csv (every
// prepared measurement of every epoch, LOS/NLOS from a simulated scenario's signals.csv).
#include <canyon/io/csv.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/sim/simulator.hpp>
#include <canyon/util/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace canyon::tool {

/// RMS, P50 and P95 of |x| over the finite values of `x` (percentiles as summary.csv's error
/// percentiles: methods::percentile).
struct SpreadStats {
  double rms = NAN, p50 = NAN, p95 = NAN;
  int n = 0;
};
inline SpreadStats spread_stats(const std::vector<double>& x) {
  std::vector<double> a;
  a.reserve(x.size());
  double sum2 = 0;
  for (double v : x)
    if (std::isfinite(v)) {
      a.push_back(std::fabs(v));
      sum2 += v * v;
    }
  SpreadStats s;
  s.n = static_cast<int>(a.size());
  if (a.empty()) return s;
  s.rms = std::sqrt(sum2 / static_cast<double>(a.size()));
  s.p50 = methods::percentile(a, 0.50);
  s.p95 = methods::percentile(a, 0.95);
  return s;
}

/// One method's columns of summary.csv that need no truth.
struct RunStats {
  int epochs = 0, ok = 0, motion_only = 0, suspect = 0, no_solution = 0;
  SpreadStats pseudorange_m, doppler_mps;
  std::string diff_reference;  ///< the method the distances are from (empty for the reference itself)
  SpreadStats diff_m;          ///< horizontal distance from the reference at common epochs
};

inline RunStats run_stats(const methods::MethodResult& r) {
  RunStats s;
  s.epochs = static_cast<int>(r.solutions.size());
  s.ok = methods::count_status(r.solutions, methods::SolutionStatus::Ok);
  s.motion_only = methods::count_status(r.solutions, methods::SolutionStatus::MotionOnly);
  s.suspect = methods::count_status(r.solutions, methods::SolutionStatus::Suspect);
  s.no_solution = methods::count_status(r.solutions, methods::SolutionStatus::NoSolution);
  s.pseudorange_m = spread_stats(r.residuals.pseudorange_m);
  s.doppler_mps = spread_stats(r.residuals.doppler_mps);
  return s;
}

/// Horizontal distance per epoch of `sol` from `ref` (same epochs, same order), NaN where either has
/// no position: methods::horizontal_error_m with the reference position as the "truth" point.
inline std::vector<double> horizontal_differences_m(const std::vector<methods::EpochSolution>& sol,
                                                    const std::vector<methods::EpochSolution>& ref) {
  if (sol.size() != ref.size())
    throw Error("canyon compare: tracks of " + std::to_string(sol.size()) + " and " + std::to_string(ref.size()) +
                " epochs cannot be differenced");
  std::vector<double> d(sol.size(), NAN);
  for (std::size_t i = 0; i < sol.size(); ++i) {
    if (sol[i].status == methods::SolutionStatus::NoSolution || ref[i].status == methods::SolutionStatus::NoSolution) continue;
    io::TruthPoint p;
    p.time = ref[i].time;
    p.ecef_m = ref[i].position_ecef_m;
    d[i] = methods::horizontal_error_m(sol[i].position_ecef_m, p);
  }
  return d;
}

/// The columns appended to summary.csv after `epochs_suspect` (same order as add_run_columns).
inline std::vector<io::CsvColumn> run_columns() {
  return {{"epochs"},           {"epochs_ok"},          {"epochs_motion_only"},  {"epochs_no_solution"},
          {"frac_ok", 4},       {"frac_motion_only", 4}, {"frac_suspect", 4},    {"frac_no_solution", 4},
          {"pr_rms_m", 3},      {"pr_p50_abs_m", 3},    {"pr_p95_abs_m", 3},     {"doppler_rms_mps", 4},
          {"doppler_p50_abs_mps", 4}, {"doppler_p95_abs_mps", 4}, {"diff_reference"}, {"diff_epochs"},
          {"diff_rms_m", 3},    {"diff_p50_m", 3},      {"diff_p95_m", 3},       {"note"}};
}

/// A row's run_columns(); `s` nullptr: a method that did not run (blank, with `note`).
inline void add_run_columns(io::CsvWriter& w, const RunStats* s, const std::string& note) {
  if (!s) {
    for (std::size_t k = 0; k + 1 < run_columns().size(); ++k) w.add_blank();
    w.add(note);
    return;
  }
  const double n = s->epochs > 0 ? s->epochs : NAN;
  w.add(s->epochs).add(s->ok).add(s->motion_only).add(s->no_solution);
  w.add(s->ok / n).add(s->motion_only / n).add(s->suspect / n).add(s->no_solution / n);
  w.add(s->pseudorange_m.rms).add(s->pseudorange_m.p50).add(s->pseudorange_m.p95);
  w.add(s->doppler_mps.rms).add(s->doppler_mps.p50).add(s->doppler_mps.p95);
  w.add(s->diff_reference);
  if (s->diff_reference.empty()) w.add_blank();
  else w.add(s->diff_m.n);
  w.add(s->diff_m.rms).add(s->diff_m.p50).add(s->diff_m.p95);
  w.add(note);
}

/// residuals/<METHOD>.csv: `kind,value` (pseudorange values, then Doppler, as the vectors hold them),
/// then `gps_tow,sat` of each where the method recorded them (blank otherwise).
inline void write_residuals_csv(const std::string& path, const methods::Residuals& r) {
  io::CsvWriter w(path, {{"kind"}, {"value", 4}, {"gps_tow", 3}, {"sat"}});
  const bool rec = !r.records.empty();
  for (methods::ResidualKind k : {methods::ResidualKind::pseudorange, methods::ResidualKind::doppler}) {
    if (rec) {
      for (const auto& x : r.records)
        if (x.kind == k) w.row(std::string_view(methods::to_string(k)), x.value, x.time.tow_s(), x.sat.valid() ? x.sat.to_string() : "");
      continue;
    }
    for (double v : k == methods::ResidualKind::pseudorange ? r.pseudorange_m : r.doppler_mps)
      w.row(std::string_view(methods::to_string(k)), v, NAN, std::string_view(""));
  }
  w.close();
}

/// LOS/NLOS of each simulated signal, from a scenario's signals.csv (sim/simulator.hpp): keyed by
/// whole GPS second, satellite and band name.
using SignalPropagation = std::map<std::tuple<std::int64_t, std::string, std::string>, bool>;
inline SignalPropagation read_signal_propagation(const std::string& signals_csv) {
  auto csv = io::CsvReader::open(signals_csv);
  const auto c_t = csv.column("gps_time_s"), c_sat = csv.column("sat"), c_band = csv.column("band"),
             c_p = csv.column("propagation");
  SignalPropagation out;
  while (csv.next())
    out[{std::llround(csv.required_number(c_t)), std::string(io::trim(csv.str(c_sat))), std::string(io::trim(csv.str(c_band)))}] =
        io::trim(csv.str(c_p)) == "NLOS";
  return out;
}

/// satellites.csv: one row per prepared measurement per epoch; `nlos` 1/0 from `prop` when given and
/// the signal is in it, else blank.
inline void write_satellites_csv(const std::string& path, const methods::MethodInput& in, const SignalPropagation* prop) {
  io::CsvWriter w(path, {{"gps_week"}, {"gps_tow", 3}, {"sat"}, {"elevation_deg", 2}, {"azimuth_deg", 2},
                         {"cn0_dbhz", 2}, {"used"}, {"nlos"}});
  for (const auto& e : in.epochs)
    for (const auto& m : e.measurements) {
      w.add(e.time.week()).add(e.time.tow_s()).add(m.sat.to_string());
      w.add(m.elevation_rad * gnss::kRadToDeg).add(m.azimuth_rad * gnss::kRadToDeg).add(m.cn0_dbhz).add(m.used ? 1 : 0);
      const auto it = prop ? prop->find({std::llround(e.time.to_seconds_double()), m.sat.to_string(),
                                         sim::detail::band_name(m.band)})
                           : SignalPropagation::const_iterator{};
      if (prop && it != prop->end()) w.add(it->second ? 1 : 0);
      else w.add_blank();
      w.end_row();
    }
  w.close();
}

}  // namespace canyon::tool
