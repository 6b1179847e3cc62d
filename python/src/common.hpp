// SPDX-License-Identifier: MIT
#pragma once
/// \file common.hpp
/// What the translation units of the Python module share: numpy columns that own their C++ storage
/// (no copy), the tables of observations and tracks, the input files read as the canyon tool reads
/// them, and the registration function of each unit.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <initializer_list>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include <canyon/gnss/observation.hpp>
#include <canyon/io/rinex/nav_file.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/pdr/imu_sample.hpp>

namespace canyon::python {

namespace py = pybind11;

/// A 1-D numpy array that takes over `v` (the array's base owns the vector): no copy.
template <class T>
py::array_t<T> column(std::vector<T>&& v) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                        owned->data(), base);
}

/// Sets `table[names[i]]` to column(std::move(columns_i)), in order: one numeric column a name.
template <class... Columns>
void add_columns(py::dict& table, std::initializer_list<const char*> names, Columns&&... columns) {
  static_assert((!std::is_lvalue_reference_v<Columns> && ...), "add_columns takes the columns over: std::move them");
  const char* const* name = names.begin();
  ((table[*name++] = column(std::move(columns))), ...);
}

/// A numpy array of str (dtype '<U…') from `v`.
py::array string_column(const std::vector<std::string>& v);

/// One row per measurement of `log`: gps_week, gps_tow, epoch (index), sat ("G05"), signal ("1C"),
/// pseudorange_m, carrier_phase_cycles, doppler_hz, pseudorange_rate_mps, cn0_dbhz,
/// carrier_frequency_hz, pseudorange_sigma_m, pseudorange_rate_sigma_mps, glonass_channel, flags
/// (the SignalObservation fields; NaN where the source gave none).
py::dict observation_table(const gnss::ObservationLog& log);

/// The track as `canyon run --out x.csv` writes it: the columns of methods::solution_csv_columns(),
/// one entry per epoch (NaN where a row is empty).
py::dict track_table(const std::vector<methods::EpochSolution>& sol);

/// A ground-truth track: gps_week, gps_tow, lat_deg, lon_deg, height_m, x_m, y_m, z_m, ve_mps,
/// vn_mps, vu_mps.
py::dict truth_table(const io::TruthTrack& truth);

/// Warnings gathered while the GIL is released, given to Python's `warnings` once it is held again.
struct Warnings {
  std::vector<std::string> messages;
  void add(std::string m) { messages.push_back(std::move(m)); }
  /// Issues every message as a UserWarning (the GIL held); throws if a warning filter made it an error.
  void emit() const;
};

/// Navigation files read and merged as `canyon run --nav A --nav B` does.
io::RinexNavData read_nav_files(const std::vector<std::string>& paths, Warnings& w);
/// The observations of a GnssLogger log, a RINEX observation file or a GSDC device_gnss.csv as the
/// tool reads them (malformed rows of a GnssLogger log skipped with a warning). A GnssLogger log's
/// IMU series (Uncal* rows preferred) is moved into `imu` when it has accelerometer rows.
gnss::ObservationLog read_log_file(const std::string& path, const std::string& kind, pdr::ImuLog* imu, Warnings& w);
/// An IMU file: GSDC device_imu.csv (a MessageType column), canyon's plain CSV, or a GnssLogger log.
pdr::ImuLog read_imu_file(const std::string& path);

void register_readers(py::module_& m);
void register_methods(py::module_& m);
void register_tools(py::module_& m);
void register_graph(py::module_& m);
void register_smoothers(py::module_& m);

}  // namespace canyon::python
