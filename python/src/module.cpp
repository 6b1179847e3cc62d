// SPDX-License-Identifier: MIT
// The compiled part of the Python package canyon: the module _canyon, which python/canyon/__init__.py
// re-exports. canyon::Error reaches Python as canyon.Error (a RuntimeError) with canyon's message;
// IndeterminateSystemError as its subclass canyon.IndeterminateSystemError.
#include "common.hpp"

#include <canyon/solvers/optimizer_summary.hpp>
#include <canyon/util/error.hpp>

PYBIND11_MODULE(_canyon, m) {
  namespace py = pybind11;
  m.doc() = "canyon: smartphone GNSS/PDR factor-graph positioning (compiled part; use the package canyon)";
  static py::exception<canyon::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<canyon::IndeterminateSystemError> indeterminate(m, "IndeterminateSystemError", error.ptr());
  // the most derived first: translators registered later are tried first
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const canyon::IndeterminateSystemError& e) {
      indeterminate(e.what());
    } catch (const canyon::Error& e) {
      error(e.what());
    }
  });
  canyon::python::register_readers(m);
  canyon::python::register_methods(m);
  canyon::python::register_tools(m);
  canyon::python::register_graph(m);
  canyon::python::register_smoothers(m);
}
