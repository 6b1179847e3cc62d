// SPDX-License-Identifier: MIT
// canyon.run, canyon.compare, canyon.prepare and canyon.run_streaming: the methods on files, with
// the inputs read and prepared as `canyon run` does (the whole pipeline is compiled in this unit
// only). The GIL is released while files are read and methods solve.
#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <canyon/gnss/constants.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/io_compressed/compressed_text.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/method_config_json.hpp>
#include <canyon/methods/prepare.hpp>
#include <pipeline/compiled_pipeline.hpp>  // the methods, compiled once (examples/pipeline)

namespace canyon::python {
namespace {

using ConfigPairs = std::vector<std::pair<std::string, std::string>>;

/// The input files of a run, as the options of `canyon run` name them.
struct Inputs {
  std::string log, obs, gsdc, imu;
  std::vector<std::string> nav;
};

/// The configuration of `pairs` (MethodConfig::apply: `profile` first), checked as a whole.
methods::MethodConfig make_config(const ConfigPairs& pairs) {
  methods::MethodConfig cfg;
  cfg.apply(pairs);
  cfg.validate();
  return cfg;
}

/// The observation file and its kind ("log", "obs" or "gsdc"); exactly one must be given.
std::pair<std::string, std::string> observation_file(const Inputs& in) {
  const int given = !in.log.empty() + !in.obs.empty() + !in.gsdc.empty();
  if (given != 1)
    throw Error("canyon: give exactly one of log= (GnssLogger log), obs= (RINEX observations) and gsdc= "
                "(GSDC device_gnss.csv); " + std::to_string(given) + " given");
  if (!in.log.empty()) return {in.log, "log"};
  if (!in.obs.empty()) return {in.obs, "obs"};
  return {in.gsdc, "gsdc"};
}

/// The PDR result of `imu` with the configuration's pipeline, or nothing when the series is refused
/// (refused with canyon::Error when the method needs it).
std::optional<pdr::PdrResult> run_pdr(const pdr::ImuLog& imu, const methods::MethodConfig& cfg, bool need_imu,
                                      const std::string& imu_file, Warnings& w) {
  std::optional<pdr::PdrResult> r = compiled::run_pdr(methods::pdr_pipeline_settings(cfg), imu);
  const pdr::ImuPlausibility& plaus = r->report.plausibility;
  if (need_imu) pdr::require_usable(plaus, imu_file);
  if (const std::string s = pdr::imu_summary(plaus); !s.empty()) w.add(imu_file + ": " + s);
  if (!plaus.usable) r.reset();
  return r;
}

/// The counts of the prepared input the tool warns about: implausible values, clock restarts, epoch
/// intervals the IMU does not cover.
void warn_counts(const methods::MethodInput& input, const std::string& obs_file, Warnings& w) {
  std::size_t implausible = 0, resets = 0;
  for (const auto& e : input.epochs) implausible += static_cast<std::size_t>(e.num_implausible);
  for (auto r : input.clock_reset) resets += r;
  if (implausible)
    w.add(obs_file + ": " + std::to_string(implausible) + " physically impossible measurement value(s) ignored");
  if (resets)
    w.add(obs_file + ": receiver clock restart at " + std::to_string(resets) +
          " epoch(s): no clock-bias continuity assumed there");
  if (input.has_imu() && input.pdr_uncovered > 0)
    w.add("the IMU samples leave " + std::to_string(input.pdr_uncovered) + " of the " +
          std::to_string(input.epochs.size() - 1) + " epoch intervals of " + obs_file + " uncovered: no PDR there");
}

/// The prepared input of a run: the files read, sorted and merged, SPP and PDR as in `canyon run`.
methods::MethodInput load_inputs(const Inputs& in, const methods::MethodConfig& cfg, bool need_imu, Warnings& w) {
  const auto [obs_file, kind] = observation_file(in);
  if (in.nav.empty()) throw Error("canyon: nav= is required (RINEX navigation file, or a list of them)");
  const io::RinexNavData nav = read_nav_files(in.nav, w);
  pdr::ImuLog imu;
  gnss::ObservationLog log = read_log_file(obs_file, kind, &imu, w);
  if (log.size() == 0) throw Error(obs_file + ": no observation epochs (empty time range)");
  const io::EpochOrderReport order = io::sort_and_merge_epochs(log);
  if (order.changed()) w.add(obs_file + ": " + io::summary(order));
  if (!in.imu.empty()) {
    imu = read_imu_file(in.imu);
    if (imu.accel_mps2.t_s.empty()) throw Error(in.imu + ": no accelerometer samples");
  }
  bool have_imu = !imu.accel_mps2.t_s.empty();
  if (need_imu && !have_imu)
    throw Error("canyon: this method needs IMU data: give imu= or a GnssLogger log with Accel/UncalAccel records");
  const gnss::SppSettings spp = methods::spp_settings(cfg, nav.header.gps_iono);
  std::optional<pdr::PdrResult> pdr_result;
  if (have_imu) pdr_result = run_pdr(imu, cfg, need_imu, in.imu.empty() ? obs_file : in.imu, w);
  have_imu = pdr_result.has_value();
  methods::MethodInput input = compiled::prepare_input(log, nav.ephemerides, spp, have_imu ? &pdr_result->track : nullptr,
                                                      have_imu ? &imu.accel_mps2 : nullptr);
  const std::size_t no_eph = static_cast<std::size_t>(std::count_if(
      input.epochs.begin(), input.epochs.end(), [](const auto& e) { return e.status == gnss::SppStatus::NoEphemeris; }));
  if (no_eph == input.epochs.size())
    throw Error("canyon: the navigation data do not cover the observation period of " + obs_file +
                ": no satellite of any epoch has an ephemeris");
  if (no_eph > 0)
    w.add("the navigation data do not cover " + std::to_string(no_eph) + " of the " +
          std::to_string(input.epochs.size()) + " epochs of " + obs_file + ": those epochs have no GNSS solution");
  warn_counts(input, obs_file, w);
  return input;
}

py::dict factor_counts(const methods::MethodResult& r) {
  py::dict d;
  for (const auto& [k, n] : r.factor_counts) d[py::str(k)] = n;
  return d;
}

py::dict calibration_table(const std::vector<methods::PdrCalibrationSample>& cal) {
  std::vector<std::int32_t> week, epochs;
  std::vector<double> t0, t1, s, s_sigma, h, h_sigma;
  for (const auto& c : cal) {
    week.push_back(c.t_begin.week()), t0.push_back(c.t_begin.tow_s());
    t1.push_back(c.t_end.tow_s() + 604800.0 * (c.t_end.week() - c.t_begin.week()));
    epochs.push_back(c.epochs), s.push_back(c.stride_scale), s_sigma.push_back(c.stride_scale_sigma);
    h.push_back(c.heading_offset_rad * gnss::kRadToDeg), h_sigma.push_back(c.heading_offset_sigma_rad * gnss::kRadToDeg);
  }
  py::dict t;  // the columns of methods::pdr_calibration_csv_columns()
  add_columns(t,
              {"gps_week", "tow_begin_s", "tow_end_s", "epochs", "stride_scale", "stride_scale_sigma",
               "heading_offset_deg", "heading_offset_sigma_deg"},
              std::move(week), std::move(t0), std::move(t1), std::move(epochs), std::move(s), std::move(s_sigma),
              std::move(h), std::move(h_sigma));
  return t;
}

/// The run's summary: the solver's report and the statistics of MethodResult.
py::dict result_summary(const methods::MethodResult& r, const std::string& method) {
  py::dict d;
  d["method"] = method;
  d["report"] = r.summary;
  d["solve_s"] = r.solve_s;
  d["variance_factor"] = r.variance_factor;
  d["covariance_scale"] = r.covariance_scale;
  d["residual_correlation"] = r.residual_correlation;
  d["factor_counts"] = factor_counts(r);
  d["epochs"] = r.solutions.size();
  d["epochs_solved"] = r.solutions.size() -
                       static_cast<std::size_t>(methods::count_status(r.solutions, methods::SolutionStatus::NoSolution));
  d["epochs_suspect"] = methods::count_status(r.solutions, methods::SolutionStatus::Suspect);
  d["integrity"] = methods::integrity_summary(r.integrity);
  d["pdr_calibration"] = calibration_table(r.pdr_calibration);
  return d;
}

py::tuple run(const std::string& method, const Inputs& in, const ConfigPairs& config) {
  Warnings w;
  methods::MethodResult r;
  const methods::Method m = methods::parse_method(method);
  {
    py::gil_scoped_release nogil;
    const methods::MethodConfig cfg = make_config(config);
    const methods::MethodInput input = load_inputs(in, cfg, methods::needs_imu(m), w);
    r = compiled::run_method(m, input, cfg);
    if (const std::string s = methods::integrity_summary(r.integrity); !s.empty())
      w.add(std::string(methods::method_name(m)) + ": " + s);
  }
  w.emit();
  return py::make_tuple(track_table(r.solutions), result_summary(r, methods::method_name(m)));
}

/// One row of compare()'s summary: the method's error statistics (NaN without truth or when not run).
struct CompareRow {
  std::string name, note;
  bool run = false;
  methods::ErrorStats st;
  int suspect = 0;
  double solve_s = NAN;
  std::vector<methods::EpochSolution> solutions;
};

py::dict compare_table(const std::vector<CompareRow>& rows) {
  double fgo_rmse = NAN;
  for (const auto& r : rows)
    if (r.name == "FGO" && r.run) fgo_rmse = r.st.rmse_m;
  py::dict t;
  std::vector<std::string> names, notes;
  std::vector<std::uint8_t> ran;
  std::vector<std::int32_t> suspect;
  const auto stat = [&](const char* name, auto get) {
    std::vector<double> v;
    for (const auto& r : rows) v.push_back(r.run ? get(r) : NAN);
    t[name] = column(std::move(v));
  };
  for (const auto& r : rows)
    names.push_back(r.name), notes.push_back(r.note), ran.push_back(r.run), suspect.push_back(r.run ? r.suspect : -1);
  t["method"] = string_column(names);
  stat("rmse_m", [](const CompareRow& r) { return r.st.rmse_m; });
  stat("mean_m", [](const CompareRow& r) { return r.st.mean_m; });
  stat("std_m", [](const CompareRow& r) { return r.st.std_m; });
  stat("max_m", [](const CompareRow& r) { return r.st.max_m; });
  stat("availability", [](const CompareRow& r) { return r.st.availability; });
  stat("improvement_rmse_pct", [&](const CompareRow& r) {
    return r.name == "FGO" ? NAN : methods::rmse_improvement_pct(fgo_rmse, r.st.rmse_m);
  });
  t["epochs_suspect"] = column(std::move(suspect));
  stat("p50_m", [](const CompareRow& r) { return r.st.p50_m; });
  stat("p95_m", [](const CompareRow& r) { return r.st.p95_m; });
  stat("gsdc_score_m", [](const CompareRow& r) { return r.st.gsdc_score_m; });
  stat("rmse_up_m", [](const CompareRow& r) { return r.st.rmse_up_m; });
  stat("mean_up_m", [](const CompareRow& r) { return r.st.mean_up_m; });
  stat("max_up_m", [](const CompareRow& r) { return r.st.max_up_m; });
  stat("within_1sigma_ellipse", [](const CompareRow& r) { return r.st.consistency.within_1sigma_ellipse; });
  stat("within_2sigma_ellipse", [](const CompareRow& r) { return r.st.consistency.within_2sigma_ellipse; });
  stat("within_sigma_h", [](const CompareRow& r) { return r.st.consistency.within_sigma_h; });
  stat("within_sigma_up", [](const CompareRow& r) { return r.st.consistency.within_sigma_up; });
  stat("solve_s", [](const CompareRow& r) { return r.solve_s; });
  t["run"] = column(std::move(ran));
  t["note"] = string_column(notes);
  return t;
}

std::vector<CompareRow> compare_rows(const std::vector<std::string>& only, const Inputs& in, const ConfigPairs& config,
                                     const std::string& truth_path, Warnings& w) {
  std::vector<methods::Method> picked;
  for (const auto& name : only) picked.push_back(methods::parse_method(name));
  const methods::MethodConfig cfg = make_config(config);
  std::optional<io::TruthTrack> truth;
  if (!truth_path.empty()) {
    truth = io::read_truth_text(truth_path, io::read_text_file_decompressed(truth_path));
    if (truth->points.empty()) throw Error(truth_path + ": no ground-truth points");
  }
  const methods::MethodInput input = load_inputs(in, cfg, false, w);
  std::vector<CompareRow> rows;
  for (methods::Method m : methods::kAllMethods) {
    if (!picked.empty() && std::find(picked.begin(), picked.end(), m) == picked.end()) continue;
    CompareRow row{methods::method_name(m), "", false, {}, 0, NAN, {}};
    if (const std::string why = compiled::not_run_reason(m, input, cfg); !why.empty()) row.note = "not run: " + why;
    if (row.note.empty()) {
      methods::MethodResult r = compiled::run_method(m, input, cfg);
      row.run = true;
      row.suspect = methods::count_status(r.solutions, methods::SolutionStatus::Suspect);
      row.solve_s = r.solve_s;
      if (truth) row.st = methods::error_stats(r.solutions, *truth);
      row.solutions = std::move(r.solutions);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

py::tuple compare(const std::vector<std::string>& only, const Inputs& in, const ConfigPairs& config,
                  const std::string& truth_path) {
  Warnings w;
  std::vector<CompareRow> rows;
  {
    py::gil_scoped_release nogil;
    rows = compare_rows(only, in, config, truth_path, w);
  }
  w.emit();
  py::dict tracks;
  for (const auto& r : rows)
    if (r.run) tracks[py::str(r.name)] = track_table(r.solutions);
  return py::make_tuple(compare_table(rows), tracks);
}

/// One row per prepared measurement of every epoch (the measurements a custom graph is built from).
py::dict measurement_table(const methods::MethodInput& in) {
  std::vector<std::int64_t> epoch;
  std::vector<std::int32_t> system;
  std::vector<std::uint8_t> used;
  std::vector<std::string> sat, signal;
  std::vector<double> tow, rho, sigma, sx, sy, sz, svx, svy, svz, rate, rate_sigma, el, cn0;
  for (std::size_t k = 0; k < in.epochs.size(); ++k)
    for (const gnss::PreparedMeasurement& p : in.epochs[k].measurements) {
      if (!p.usable()) continue;
      epoch.push_back(static_cast<std::int64_t>(k)), tow.push_back(in.epochs[k].time.tow_s());
      sat.push_back(p.sat.to_string()), signal.push_back(p.signal.to_string());
      system.push_back(static_cast<std::int32_t>(p.sat.system)), used.push_back(p.used);
      rho.push_back(p.corrected_pseudorange_m), sigma.push_back(p.sigma_m);
      sx.push_back(p.satellite.position_m.x()), sy.push_back(p.satellite.position_m.y());
      sz.push_back(p.satellite.position_m.z());
      svx.push_back(p.satellite.velocity_mps.x()), svy.push_back(p.satellite.velocity_mps.y());
      svz.push_back(p.satellite.velocity_mps.z());
      rate.push_back(p.corrected_range_rate_mps), rate_sigma.push_back(p.range_rate_sigma_mps);
      el.push_back(p.elevation_rad * gnss::kRadToDeg), cn0.push_back(p.cn0_dbhz);
    }
  py::dict t;
  add_columns(t, {"epoch", "gps_tow"}, std::move(epoch), std::move(tow));
  t["sat"] = string_column(sat);
  t["signal"] = string_column(signal);
  add_columns(
      t,
      {"system", "spp_used", "corrected_pseudorange_m", "sigma_m", "sat_x_m", "sat_y_m", "sat_z_m", "sat_vx_mps",
       "sat_vy_mps", "sat_vz_mps", "corrected_range_rate_mps", "range_rate_sigma_mps", "elevation_deg", "cn0_dbhz"},
      std::move(system), std::move(used), std::move(rho), std::move(sigma), std::move(sx), std::move(sy), std::move(sz),
      std::move(svx), std::move(svy), std::move(svz), std::move(rate), std::move(rate_sigma), std::move(el),
      std::move(cn0));
  return t;
}

/// One row per epoch of the single-point solution (status, position, velocity, clock drift).
py::dict epoch_table(const methods::MethodInput& in) {
  std::vector<std::int32_t> week, used;
  std::vector<double> tow, x, y, z, vx, vy, vz, drift;
  std::vector<std::string> status;
  for (const auto& e : in.epochs) {
    week.push_back(e.time.week()), tow.push_back(e.time.tow_s()), status.push_back(gnss::to_string(e.status));
    x.push_back(e.position_ecef_m.x()), y.push_back(e.position_ecef_m.y()), z.push_back(e.position_ecef_m.z());
    vx.push_back(e.velocity_ecef_mps.x()), vy.push_back(e.velocity_ecef_mps.y()), vz.push_back(e.velocity_ecef_mps.z());
    drift.push_back(e.clock_drift_mps), used.push_back(e.num_used);
  }
  py::dict t;
  add_columns(t, {"gps_week", "gps_tow"}, std::move(week), std::move(tow));
  t["spp_status"] = string_column(status);
  add_columns(t, {"x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "clock_drift_mps", "num_used"}, std::move(x),
              std::move(y), std::move(z), std::move(vx), std::move(vy), std::move(vz), std::move(drift),
              std::move(used));
  return t;
}

py::tuple prepare(const Inputs& in, const ConfigPairs& config) {
  Warnings w;
  methods::MethodInput input;
  {
    py::gil_scoped_release nogil;
    input = load_inputs(in, make_config(config), false, w);
  }
  w.emit();
  return py::make_tuple(epoch_table(input), measurement_table(input));
}

py::dict config_keys(const ConfigPairs& config) {
  py::dict d;
  for (const auto& [k, v] : make_config(config).to_map()) d[py::str(k)] = v;
  return d;
}

}  // namespace

void register_methods(py::module_& m) {
  py::class_<Inputs>(m, "_Inputs")
      .def(py::init<>())
      .def_readwrite("log", &Inputs::log)
      .def_readwrite("obs", &Inputs::obs)
      .def_readwrite("gsdc", &Inputs::gsdc)
      .def_readwrite("imu", &Inputs::imu)
      .def_readwrite("nav", &Inputs::nav);
  m.def("_run", &run, py::arg("method"), py::arg("inputs"), py::arg("config"));
  m.def("_compare", &compare, py::arg("methods"), py::arg("inputs"), py::arg("config"), py::arg("truth"));
  m.def("_prepare", &prepare, py::arg("inputs"), py::arg("config"));
  m.def("_config", &config_keys, py::arg("config"));
  std::vector<std::string> names;
  for (methods::Method x : methods::kAllMethods) names.push_back(methods::method_name(x));
  m.attr("METHODS") = py::tuple(py::cast(names));
}

}  // namespace canyon::python
