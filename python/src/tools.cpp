// SPDX-License-Identifier: MIT
// canyon.simulate and canyon.pdr: the urban-canyon simulator and pedestrian dead reckoning alone,
// as `canyon simulate` and `canyon pdr` run them.
#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include <canyon/gnss/constants.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include <canyon/sim/simulator.hpp>

namespace canyon::python {
namespace {

py::dict simulate(const std::string& preset, const std::string& nav, std::uint64_t seed, std::optional<double> duration_s,
                  const std::string& out) {
  sim::SimulationResult r;
  std::vector<std::string> files;
  std::size_t silent = 0;
  {
    py::gil_scoped_release nogil;
    sim::ScenarioSettings s = sim::scenario_preset(preset, nav, seed);
    if (duration_s) {
      if (!(*duration_s > 0.0 && *duration_s <= 86400.0))
        throw Error("canyon.simulate: duration_s " + std::to_string(*duration_s) + ": expected seconds > 0 and <= 86400");
      s.duration_s = *duration_s;
    }
    if (!out.empty()) {  // every output checked before anything is simulated, as `canyon simulate` does
      io::check_output_directory(out, "out");
      for (const auto& name : sim::output_file_names(s)) {
        files.push_back((std::filesystem::path(out) / name).string());
        io::check_output(files.back(), "out", true);
      }
    }
    r = sim::simulate(s);
    for (const auto& e : r.epochs) silent += e.signals.empty();
    if (!out.empty()) sim::write_outputs(r, out);
  }
  if (silent) {
    const std::string w = std::to_string(silent) + " of the " + std::to_string(r.epochs.size()) +
                          " simulated epochs have no satellite signal (the ephemerides of " + nav +
                          " do not cover them, or every satellite is blocked)";
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  }
  py::dict d;
  d["truth"] = truth_table(r.truth());
  d["epochs"] = r.epochs.size();
  d["duration_s"] = r.settings.duration_s;
  d["files"] = files;
  return d;
}

/// The steps table of `canyon pdr --out`: accepted steps and suppressed candidates in time order.
py::dict steps_table(const pdr::PdrResult& r, const gnss::GpsTime& t0) {
  std::vector<std::pair<const pdr::Step*, bool>> rows;  // (step, suppressed)
  for (const pdr::Step& st : r.track.steps()) rows.emplace_back(&st, false);
  for (const pdr::Step& st : r.suppressed_steps) rows.emplace_back(&st, true);
  std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
    return x.first->t < y.first->t || (!(y.first->t < x.first->t) && x.second && !y.second);
  });
  std::vector<double> t, tow, len, heading, feature;
  std::vector<std::int32_t> week;
  std::vector<std::uint8_t> stationary;
  for (const auto& [st, suppressed] : rows) {
    double h = std::fmod(st->heading_rad * gnss::kRadToDeg, 360.0);  // [0, 360)
    if (h < 0) h += 360.0;
    t.push_back(st->t - t0), week.push_back(st->t.week()), tow.push_back(st->t.tow_s());
    len.push_back(suppressed ? 0.0 : st->length_m), heading.push_back(h), feature.push_back(st->feature);
    stationary.push_back(suppressed ? 1 : 0);
  }
  py::dict d;
  add_columns(d, {"t_s", "gps_week", "gps_tow", "length_m", "heading_deg", "feature", "stationary"}, std::move(t),
              std::move(week), std::move(tow), std::move(len), std::move(heading), std::move(feature),
              std::move(stationary));
  return d;
}

const char* heading_reference(pdr::HeadingReference h) {
  return h == pdr::HeadingReference::device ? "device" : h == pdr::HeadingReference::true_north ? "true_north"
                                                                                              : "magnetic_north";
}

py::tuple pdr_steps(const std::string& path, std::optional<double> k) {
  pdr::PdrResult r;
  pdr::ImuLog imu;
  pdr::PdrPipeline pipeline;
  {
    py::gil_scoped_release nogil;
    if (k) {
      if (!(*k > 0.0) || !std::isfinite(*k)) throw Error("canyon.pdr: k must be a positive finite number");
      pipeline.settings().stride.k = *k;
    }
    imu = read_imu_file(path);
    if (imu.accel_mps2.empty()) throw Error(path + ": no accelerometer samples");
    r = pipeline.run(imu);
    pdr::require_usable(r.report.plausibility, path);
  }
  if (const std::string w = pdr::imu_summary(r.report.plausibility); !w.empty())
    if (PyErr_WarnEx(PyExc_UserWarning, (path + ": " + w).c_str(), 1) != 0) throw py::error_already_set();
  const auto& acc = imu.accel_mps2;
  const gnss::GpsTime t0 = acc.origin + *std::min_element(acc.t_s.begin(), acc.t_s.end());
  py::dict summary;
  summary["steps"] = r.track.steps().size();
  summary["suppressed"] = r.suppressed_steps.size();
  summary["distance_m"] = r.track.total_distance_m();
  summary["k"] = pipeline.settings().stride.k;
  summary["heading_reference"] = heading_reference(r.track.heading_reference());
  return py::make_tuple(steps_table(r, t0), summary);
}

}  // namespace

void register_tools(py::module_& m) {
  m.def("_simulate", &simulate, py::arg("preset"), py::arg("nav"), py::arg("seed"), py::arg("duration_s"), py::arg("out"));
  m.def("_pdr", &pdr_steps, py::arg("imu"), py::arg("k"));
}

}  // namespace canyon::python
