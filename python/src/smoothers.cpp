// SPDX-License-Identifier: MIT
// The streaming smoothers from Python: IncrementalSmoother and FixedLagSmoother, updated epoch by
// epoch with a FactorGraph and the Values of the new variables (the GIL released during updates).
#include "common.hpp"
#include "kinds.hpp"

#include <pybind11/eigen.h>
#include <pybind11/functional.h>

#include <cmath>
#include <limits>

#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>

namespace canyon::python {
namespace {

void bind_settings(py::module_& m) {
  py::class_<IncrementalSmootherSettings>(m, "IncrementalSmootherSettings",
                                          "Settings of IncrementalSmoother (smoothers/incremental_smoother.hpp).")
      .def(py::init<>())
      .def_readwrite("relinearize_threshold", &IncrementalSmootherSettings::relinearize_threshold)
      .def_readwrite("wildfire_threshold", &IncrementalSmootherSettings::wildfire_threshold)
      .def_readwrite("max_node_dim", &IncrementalSmootherSettings::max_node_dim)
      .def_readwrite("relinearize_skip", &IncrementalSmootherSettings::relinearize_skip)
      .def_readwrite("iterations_per_update", &IncrementalSmootherSettings::iterations_per_update)
      .def_readwrite("finish_max_rounds", &IncrementalSmootherSettings::finish_max_rounds)
      .def_readwrite("finish_threshold_factor", &IncrementalSmootherSettings::finish_threshold_factor)
      .def(
          "set_relinearize_threshold",
          [](IncrementalSmootherSettings& s, const std::string& kind, double t) {
            bool found = false;
            for_each_kind([&](auto tag) {
              using V = typename decltype(tag)::Variable;
              if (kind == V::name()) s.set_relinearize_threshold<V>(t), found = true;
            });
            if (!found) throw Error("canyon: set_relinearize_threshold: unknown variable kind '" + kind + "'");
          },
          py::arg("kind"), py::arg("threshold"), "The threshold of one kind ('Position', 'Velocity', ...).");
  py::class_<FixedLagSmootherSettings>(m, "FixedLagSmootherSettings",
                                       "Settings of FixedLagSmoother: the window (lag_s seconds of update time stamps,\n"
                                       "or lag_updates updates) and the engine's settings.")
      .def(py::init<>())
      .def_readwrite("incremental", &FixedLagSmootherSettings::incremental)
      .def_readwrite("lag_s", &FixedLagSmootherSettings::lag_s)
      .def_readwrite("lag_updates", &FixedLagSmootherSettings::lag_updates)
      .def_readwrite("marginalization_threshold_factor", &FixedLagSmootherSettings::marginalization_threshold_factor)
      .def_readwrite("front_relinearization_fraction", &FixedLagSmootherSettings::front_relinearization_fraction);
  py::class_<SmootherUpdateStats>(m, "SmootherUpdateStats", "What one update did.")
      .def_readonly("variables_added", &SmootherUpdateStats::variables_added)
      .def_readonly("factors_added", &SmootherUpdateStats::factors_added)
      .def_readonly("variables_relinearized", &SmootherUpdateStats::variables_relinearized)
      .def_readonly("factors_relinearized", &SmootherUpdateStats::factors_relinearized)
      .def_readonly("rows_refactored", &SmootherUpdateStats::rows_refactored)
      .def_readonly("nodes_back_substituted", &SmootherUpdateStats::nodes_back_substituted)
      .def_readonly("variables_marginalized", &SmootherUpdateStats::variables_marginalized);
}

void bind_incremental(py::module_& m) {
  py::class_<IncrementalSmoother> c(
      m, "IncrementalSmoother",
      "An incremental smoother (iSAM2-like): update(new_factors, new_values) once per epoch adds the epoch's\n"
      "variables and factors and refreshes the estimate; finish() relinearises until the whole track is at the\n"
      "batch optimum.");
  c.def(py::init<IncrementalSmootherSettings>(), py::arg("settings") = IncrementalSmootherSettings())
      .def(
          "update",
          [](IncrementalSmoother& s, FactorGraph& factors, const Values& values, double time) {
            py::gil_scoped_release nogil;
            FactorGraph taken = std::move(factors);
            factors = FactorGraph();  // a moved-from graph keeps its count: leave an empty one
            return s.update(std::move(taken), values, time);
          },
          py::arg("new_factors"), py::arg("new_values"), py::arg("time") = std::numeric_limits<double>::quiet_NaN(),
          "Adds the new variables (with initial estimates) and factors; `new_factors` is emptied (its factors\n"
          "move into the smoother). `time` stamps the new variables (the fixed-lag window). Raises canyon.Error,\n"
          "leaving the smoother as it was, for a variable added twice or a factor on an unknown variable.")
      .def("finish", [](IncrementalSmoother& s) { return s.finish(); }, py::call_guard<py::gil_scoped_release>(),
           "Relinearises until no variable moves beyond the (scaled) thresholds; returns the rounds.")
      .def("estimate_all", [](IncrementalSmoother& s) { return s.estimate(); }, py::call_guard<py::gil_scoped_release>(),
           "Estimates of every variable held (exact back-substitution): a Values.")
      .def_property_readonly("num_variables", &IncrementalSmoother::num_variables)
      .def_property_readonly("num_factors", &IncrementalSmoother::num_factors);
  for_each_kind([&](auto tag) {
    using V = typename decltype(tag)::Variable;
    c.def("estimate", [](const IncrementalSmoother& s, Key<V> k) { return Eigen::VectorXd(s.estimate(k)); }, py::arg("key"),
          "Current estimate of one variable (linearisation point + Δ).")
        .def("marginal_covariance", [](IncrementalSmoother& s, Key<V> k) { return Eigen::MatrixXd(s.marginal_covariance(k)); },
             py::arg("key"))
        .def("exists", [](const IncrementalSmoother& s, Key<V> k) { return s.exists(k); }, py::arg("key"));
  });
  py::class_<FixedLagSmoother, IncrementalSmoother>(
      m, "FixedLagSmoother",
      "The incremental smoother over a sliding window: variables older than the window are marginalised\n"
      "into priors (give update() a time stamp when the window is in seconds).")
      .def(py::init<FixedLagSmootherSettings>(), py::arg("settings"))
      .def_property_readonly("num_marginalized", &FixedLagSmoother::num_marginalized)
      .def("set_marginalization_callback", [](FixedLagSmoother& s, std::function<void(const Values&)> cb) {
        // called from update() while the GIL is released: take it for the Python callable
        s.set_marginalization_callback([cb = std::move(cb)](const Values& v) {
          py::gil_scoped_acquire gil;
          cb(v);
        });
      },
      py::arg("callback"), "callback(values) with the estimates of the variables leaving the window.");
}

}  // namespace

void register_smoothers(py::module_& m) {
  bind_settings(m);
  bind_incremental(m);
}

}  // namespace canyon::python
