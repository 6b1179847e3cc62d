// SPDX-License-Identifier: MIT
// canyon.read_*: the file readers of canyon::io, returning tables (dicts of numpy columns). Every
// input is read through io_compressed, like the canyon tool's, so .gz and .xz files are read too.
#include "common.hpp"

#include <cmath>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/gsdc.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/io_compressed/compressed_text.hpp>

namespace canyon::python {

py::array string_column(const std::vector<std::string>& v) {
  py::list l(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) l[i] = py::str(v[i]);
  return py::module_::import("numpy").attr("array")(l, py::arg("dtype") = "str");
}

void Warnings::emit() const {
  for (const std::string& m : messages)
    if (PyErr_WarnEx(PyExc_UserWarning, m.c_str(), 1) != 0) throw py::error_already_set();
}

py::dict observation_table(const gnss::ObservationLog& log) {
  const std::size_t n = log.signals.size();
  std::vector<std::int32_t> week(n);
  std::vector<std::int64_t> epoch(n);
  std::vector<std::int16_t> channel(n);
  std::vector<std::uint16_t> flags(n);
  std::vector<double> tow(n), pr(n), cp(n), dop(n), prr(n), cn0(n), f(n), pr_sigma(n), prr_sigma(n);
  std::vector<std::string> sat(n), signal(n);
  for (std::size_t k = 0; k < log.epochs.size(); ++k) {
    const gnss::ObsEpoch& e = log.epochs[k];
    for (std::size_t i = e.first; i < e.first + e.count; ++i) {
      const gnss::SignalObservation& s = log.signals[i];
      week[i] = e.time.week();
      tow[i] = e.time.tow_s();
      epoch[i] = static_cast<std::int64_t>(k);
      sat[i] = s.sat.to_string();
      signal[i] = s.code.to_string();
      pr[i] = s.pseudorange_m;
      cp[i] = s.carrier_phase_cycles;
      dop[i] = s.doppler_hz;
      prr[i] = s.pseudorange_rate_mps;
      cn0[i] = s.cn0_dbhz;
      f[i] = s.carrier_frequency_hz;
      pr_sigma[i] = s.pseudorange_sigma_m;
      prr_sigma[i] = s.pseudorange_rate_sigma_mps;
      channel[i] = s.glonass_channel;
      flags[i] = s.flags;
    }
  }
  py::dict t;
  add_columns(t, {"gps_week", "gps_tow", "epoch"}, std::move(week), std::move(tow), std::move(epoch));
  t["sat"] = string_column(sat);
  t["signal"] = string_column(signal);
  add_columns(t,
              {"pseudorange_m", "carrier_phase_cycles", "doppler_hz", "pseudorange_rate_mps", "cn0_dbhz",
               "carrier_frequency_hz", "pseudorange_sigma_m", "pseudorange_rate_sigma_mps", "glonass_channel", "flags"},
              std::move(pr), std::move(cp), std::move(dop), std::move(prr), std::move(cn0), std::move(f),
              std::move(pr_sigma), std::move(prr_sigma), std::move(channel), std::move(flags));
  return t;
}

py::dict track_table(const std::vector<methods::EpochSolution>& sol) {
  const std::size_t n = sol.size();
  std::vector<std::int32_t> week(n), num_sats(n);
  std::vector<std::int64_t> unix_ms(n);
  std::vector<double> tow(n), lat(n), lon(n), h(n), x(n), y(n), z(n), vx(n), vy(n), vz(n), sh(n), sup(n);
  std::vector<std::string> status(n);
  for (std::size_t i = 0; i < n; ++i) {
    const methods::EpochSolution& s = sol[i];
    week[i] = s.time.week();
    tow[i] = s.time.tow_s();
    unix_ms[i] = static_cast<std::int64_t>(s.time.to_unix_ms());
    // as methods::detail::write_solution_fields: no position where there is no solution
    if (s.status != methods::SolutionStatus::NoSolution && s.position_ecef_m.allFinite()) {
      const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
      lat[i] = g.lat_rad * 180.0 / gnss::kPi;
      lon[i] = g.lon_rad * 180.0 / gnss::kPi;
      h[i] = g.height_m;
      x[i] = s.position_ecef_m.x(), y[i] = s.position_ecef_m.y(), z[i] = s.position_ecef_m.z();
    } else {
      lat[i] = lon[i] = h[i] = x[i] = y[i] = z[i] = NAN;
    }
    vx[i] = s.velocity_ecef_mps.x(), vy[i] = s.velocity_ecef_mps.y(), vz[i] = s.velocity_ecef_mps.z();
    sh[i] = s.sigma_h_m;
    num_sats[i] = s.num_sats;
    status[i] = methods::to_string(s.status);
    sup[i] = s.sigma_up_m();
  }
  py::dict t;
  add_columns(t,
              {"gps_week", "gps_tow", "unix_ms", "lat_deg", "lon_deg", "height_m", "x_m", "y_m", "z_m", "vx_mps",
               "vy_mps", "vz_mps", "sigma_h_m", "num_sats"},
              std::move(week), std::move(tow), std::move(unix_ms), std::move(lat), std::move(lon), std::move(h),
              std::move(x), std::move(y), std::move(z), std::move(vx), std::move(vy), std::move(vz), std::move(sh),
              std::move(num_sats));
  t["status"] = string_column(status);
  t["sigma_up_m"] = column(std::move(sup));
  return t;
}

py::dict truth_table(const io::TruthTrack& tr) {
  const std::size_t n = tr.points.size();
  std::vector<std::int32_t> week(n);
  std::vector<double> tow(n), lat(n), lon(n), h(n), x(n), y(n), z(n), ve(n), vn(n), vu(n);
  for (std::size_t i = 0; i < n; ++i) {
    const io::TruthPoint& p = tr.points[i];
    week[i] = p.time.week(), tow[i] = p.time.tow_s();
    lat[i] = p.lat_deg, lon[i] = p.lon_deg, h[i] = p.height_m;
    x[i] = p.ecef_m.x(), y[i] = p.ecef_m.y(), z[i] = p.ecef_m.z();
    ve[i] = p.vel_enu_mps.x(), vn[i] = p.vel_enu_mps.y(), vu[i] = p.vel_enu_mps.z();
  }
  py::dict t;
  add_columns(
      t, {"gps_week", "gps_tow", "lat_deg", "lon_deg", "height_m", "x_m", "y_m", "z_m", "ve_mps", "vn_mps", "vu_mps"},
      std::move(week), std::move(tow), std::move(lat), std::move(lon), std::move(h), std::move(x), std::move(y),
      std::move(z), std::move(ve), std::move(vn), std::move(vu));
  return t;
}

io::RinexNavData read_nav_files(const std::vector<std::string>& paths, Warnings& w) {
  io::RinexNavData nav;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    io::RinexNavData n = io::parse_rinex_nav(io::read_text_file_decompressed(paths[i]), paths[i]);
    if (n.truncation) w.add(n.truncation->message);
    if (i == 0) nav = std::move(n);
    else nav.merge(n);
  }
  return nav;
}

namespace {

gnss::ObservationLog read_android(const std::string& path, pdr::ImuLog* imu, Warnings& w) {
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;
  io::AndroidLog a = io::parse_android_gnss_log(io::read_text_file_decompressed(path), path, opt);
  if (!a.malformed_rows.empty())
    w.add(path + ": " + std::to_string(a.malformed_rows.size()) + " malformed row(s) skipped; first: " +
          a.malformed_rows.front().what());
  if (imu) {
    if (!a.imu_uncalibrated.accel_mps2.t_s.empty()) *imu = std::move(a.imu_uncalibrated);
    else if (!a.imu.accel_mps2.t_s.empty()) *imu = std::move(a.imu);
  }
  return std::move(a.log);
}

gnss::ObservationLog read_gsdc(const std::string& path, Warnings& w) {
  io::CsvReader csv = io::open_csv_decompressed(path);
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;
  io::GsdcDeviceGnss g = io::read_gsdc_device_gnss(csv, opt);
  if (g.pseudoranges_from_google)
    w.add(path + ": " + std::to_string(g.pseudoranges_from_google) +
          " pseudorange(s) taken from RawPseudorangeMeters (FullBiasNanos not an exact integer)");
  return std::move(g.log);
}

/// One table per sensor: t_s (seconds since the series' origin), gps_week and gps_tow of each
/// sample, x, y, z in the phone frame, and the sensor's bias estimate (bias_x, ...) for Uncal* series.
py::dict imu_series_table(const pdr::ImuSeries& s) {
  const std::size_t n = s.size();
  std::vector<double> t(n), tow(n), x(n), y(n), z(n), bx(n, NAN), by(n, NAN), bz(n, NAN);
  std::vector<std::int32_t> week(n);
  for (std::size_t i = 0; i < n; ++i) {
    const gnss::GpsTime ti = s.origin + s.t_s[i];
    t[i] = s.t_s[i], week[i] = ti.week(), tow[i] = ti.tow_s();
    x[i] = s.value[i].x(), y[i] = s.value[i].y(), z[i] = s.value[i].z();
    if (i < s.bias.size()) bx[i] = s.bias[i].x(), by[i] = s.bias[i].y(), bz[i] = s.bias[i].z();
  }
  py::dict d;
  add_columns(d, {"t_s", "gps_week", "gps_tow", "x", "y", "z"}, std::move(t), std::move(week), std::move(tow),
              std::move(x), std::move(y), std::move(z));
  if (!s.bias.empty()) {
    add_columns(d, {"bias_x", "bias_y", "bias_z"}, std::move(bx), std::move(by), std::move(bz));
  }
  return d;
}

py::dict nav_table(const io::RinexNavData& nav) {
  std::vector<std::string> sat, kind;
  std::vector<std::int32_t> week, health, iode;
  std::vector<double> tow, ura, sqrt_a;
  for (const gnss::KeplerEphemeris& e : nav.ephemerides.kepler()) {
    sat.push_back(e.sat.to_string()), kind.push_back("kepler");
    week.push_back(e.toe.week()), tow.push_back(e.toe.tow_s());
    health.push_back(e.health), iode.push_back(e.iode), ura.push_back(e.ura_m), sqrt_a.push_back(e.sqrt_a);
  }
  for (const gnss::GlonassEphemeris& e : nav.ephemerides.glonass()) {
    sat.push_back(e.sat.to_string()), kind.push_back("glonass");
    week.push_back(e.toe.week()), tow.push_back(e.toe.tow_s());
    health.push_back(e.health), iode.push_back(-1), ura.push_back(NAN), sqrt_a.push_back(NAN);
  }
  py::dict t;
  t["sat"] = string_column(sat);
  t["kind"] = string_column(kind);
  add_columns(t, {"toe_week", "toe_tow", "health", "iode", "ura_m", "sqrt_a"}, std::move(week), std::move(tow),
              std::move(health), std::move(iode), std::move(ura), std::move(sqrt_a));
  return t;
}

/// Runs `read` with the GIL released, then issues its warnings.
template <class Fn>
auto released(Fn&& read) {
  Warnings w;
  auto r = [&] {
    py::gil_scoped_release nogil;
    return read(w);
  }();
  w.emit();
  return r;
}

}  // namespace

gnss::ObservationLog read_log_file(const std::string& path, const std::string& kind, pdr::ImuLog* imu, Warnings& w) {
  if (kind == "log") return read_android(path, imu, w);
  if (kind == "gsdc") return read_gsdc(path, w);
  io::RinexObsFile r = io::parse_rinex_obs(io::read_text_file_decompressed(path), path);
  if (r.counts.truncation) w.add(r.counts.truncation->message);
  return std::move(r.log);
}

pdr::ImuLog read_imu_file(const std::string& path) {
  const std::string text = io::read_text_file_decompressed(path);
  const std::string_view head = std::string_view(text).substr(0, 65536);
  if (head.find("# Raw,") != std::string_view::npos || head.find("\nUncalAccel,") != std::string_view::npos ||
      head.find("\nAccel,") != std::string_view::npos) {
    io::AndroidLogOptions opt;
    opt.skip_malformed_rows = true;
    io::AndroidLog a = io::parse_android_gnss_log(text, path, opt);
    return a.imu_uncalibrated.accel_mps2.t_s.empty() ? std::move(a.imu) : std::move(a.imu_uncalibrated);
  }
  io::CsvReader csv(path, text);
  return csv.has_column("MessageType") ? io::read_gsdc_device_imu(csv).log : io::read_plain_imu_csv(csv).log;
}

void register_readers(py::module_& m) {
  m.def(
      "read_gnss_log",
      [](const std::string& path) {
        return observation_table(released([&](Warnings& w) { return read_android(path, nullptr, w); }));
      },
      py::arg("path"),
      "The GNSS measurements of an Android GnssLogger log (.txt, or .gz/.xz), one row per measurement.\n\n"
      "Columns: gps_week, gps_tow, epoch (0-based epoch index), sat ('G05'), signal ('1C'), pseudorange_m,\n"
      "carrier_phase_cycles, doppler_hz, pseudorange_rate_mps, cn0_dbhz, carrier_frequency_hz,\n"
      "pseudorange_sigma_m, pseudorange_rate_sigma_mps, glonass_channel (-128: none), flags (ObsFlag bits).\n"
      "NaN where the log gives no value. Malformed rows are skipped with a warning, as `canyon run` does.\n"
      "The log's IMU rows: read_imu(path).");
  m.def(
      "read_rinex_obs",
      [](const std::string& path) {
        return observation_table(released([&](Warnings& w) { return read_log_file(path, "obs", nullptr, w); }));
      },
      py::arg("path"), "The measurements of a RINEX 2.11/3.0x observation file: the columns of read_gnss_log.");
  m.def(
      "read_gsdc_device_gnss",
      [](const std::string& path) {
        return observation_table(released([&](Warnings& w) { return read_gsdc(path, w); }));
      },
      py::arg("path"), "The measurements of a GSDC 2022/2023 device_gnss.csv: the columns of read_gnss_log.");
  m.def(
      "read_rinex_nav",
      [](const std::vector<std::string>& paths) {
        return nav_table(released([&](Warnings& w) { return read_nav_files(paths, w); }));
      },
      py::arg("paths"),
      "The broadcast ephemerides of one or more RINEX navigation files (merged as `canyon run --nav A --nav B`),\n"
      "one row per ephemeris: sat, kind ('kepler' or 'glonass'), toe_week, toe_tow (GPST), health, iode\n"
      "(-1 for GLONASS), ura_m, sqrt_a (NaN for GLONASS).");
  m.def(
      "read_imu",
      [](const std::string& path) {
        const pdr::ImuLog imu = released([&](Warnings&) { return read_imu_file(path); });
        py::dict d;
        d["accel_mps2"] = imu_series_table(imu.accel_mps2);
        d["gyro_radps"] = imu_series_table(imu.gyro_radps);
        d["mag_ut"] = imu_series_table(imu.mag_ut);
        return d;
      },
      py::arg("path"),
      "The IMU series of a GnssLogger log (its Uncal* rows when it has them), a GSDC device_imu.csv or\n"
      "canyon's plain CSV (t_s,ax,ay,az[,mx,my,mz]): a dict of three tables, 'accel_mps2', 'gyro_radps'\n"
      "and 'mag_ut', each with t_s (s since the series' origin), gps_week, gps_tow, x, y, z (phone frame)\n"
      "and, for uncalibrated sensors, the sensor's bias estimate bias_x, bias_y, bias_z.");
  m.def(
      "read_truth",
      [](const std::string& path) {
        return truth_table(released([&](Warnings&) {
          return io::read_truth_text(path, io::read_text_file_decompressed(path));
        }));
      },
      py::arg("path"),
      "A ground-truth track (GSDC ground_truth.csv, canyon truth CSV, smartLoc reference): gps_week, gps_tow,\n"
      "lat_deg, lon_deg, height_m (WGS-84 ellipsoidal), x_m, y_m, z_m (ECEF), ve_mps, vn_mps, vu_mps\n"
      "(East-North-Up velocity, NaN where the file has none).");
}

}  // namespace canyon::python
