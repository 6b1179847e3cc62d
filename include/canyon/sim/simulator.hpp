// SPDX-License-Identifier: MIT
#pragma once
/// \file simulator.hpp
/// canyon's urban-canyon pedestrian simulator, the one header to include:
/// \code
///   auto s = canyon::sim::scenario_preset("dense-urban", "data/nagoya-septentrio-static/base.nav", 7);
///   canyon::sim::SimulationResult r = canyon::sim::simulate(s);
///   canyon::sim::write_outputs(r, "out/dense-urban");   // gnss_log.txt, ground_truth.csv, truth.csv, ...
/// \endcode
/// Files written by write_outputs (docs/simulator.md):
///   gnss_log.txt      Android GnssLogger v3 log: Raw (1 Hz), UncalAccel, UncalMag rows in time order
///   ground_truth.csv  GSDC 2023 columns (MessageType=Fix, Provider=GT, ..., UnixTimeMillis), 1 Hz
///   truth.csv         canyon plain truth (gps_time_s, lat/lon/height, ENU velocity), 1 Hz
///   signals.csv       every simulated signal with its error budget (LOS / multipath / NLOS, delays)
///   steps.csv         the true steps;   buildings.txt  the city (read_buildings format)
///   scenario.txt      the parameters that matter for regeneration (seed, nav file, presets)
///   observations.rnx  RINEX 3.04 (C, D, S) when settings.output.rinex_obs

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/gnss/frames.hpp>
#include <canyon/io/android_gnss_logger_writer.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs_writer.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/sim/city.hpp>
#include <canyon/sim/gnss_measurements.hpp>
#include <canyon/sim/settings.hpp>
#include <canyon/sim/walk.hpp>

namespace canyon::sim {

/// A truth point at `time` and `ecef_m` with its geodetic coordinates (velocity NaN).
inline io::TruthPoint truth_point(const gnss::GpsTime& time, const Eigen::Vector3d& ecef_m) {
  io::TruthPoint p;
  p.time = time;
  p.ecef_m = ecef_m;
  const gnss::Geodetic g = gnss::ecef_to_geodetic(ecef_m);
  p.lat_deg = g.lat_rad * gnss::kRadToDeg;
  p.lon_deg = g.lon_rad * gnss::kRadToDeg;
  p.height_m = g.height_m;
  return p;
}

struct SimulationResult {
  ScenarioSettings settings;
  City city;
  WalkTruth walk;
  SimulatedImu imu;
  std::vector<SimEpoch> epochs;
  std::string nav_file_name;  ///< basename of settings.nav_path
  Eigen::Vector3d origin_ecef_m = Eigen::Vector3d::Zero();
  /// Hardware clock TimeNanos of the first epoch and boot clock (elapsedRealtimeNanos) of the start.
  std::int64_t first_time_nanos = 0, start_elapsed_nanos = 0;

  /// Truth at the GNSS epochs (true time; phone position and ENU velocity).
  io::TruthTrack truth() const {
    io::TruthTrack t;
    t.format = "canyon";
    t.source = settings.name;
    for (const SimEpoch& e : epochs) {
      io::TruthPoint p = truth_point(e.time, e.position_ecef_m);
      const gnss::Geodetic g = gnss::ecef_to_geodetic(e.position_ecef_m);
      p.vel_enu_mps = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * e.velocity_ecef_mps;
      t.points.push_back(p);
    }
    return t;
  }
  /// The IMU as canyon's readers give it (calibrated = value - bias via ImuSeries::calibrated).
  pdr::ImuLog imu_log() const {
    pdr::ImuLog l;
    l.accel_mps2 = imu.accel_mps2;
    l.mag_ut = imu.mag_ut;
    return l;
  }
  /// The measurements as an observation log (epoch times: the phone's GPS time, true + clock
  /// offset, as the GnssLogger reader gives them; RINEX codes C1C, C2I (BeiDou B1I), C5Q).
  gnss::ObservationLog observation_log() const {
    gnss::ObservationLog log;
    for (const SimEpoch& e : epochs) {
      gnss::ObsEpoch oe;
      oe.time = e.time + e.clock_bias_s;
      oe.receiver_clock_drift = e.reported_drift_nsps * 1e-9;
      log.begin_epoch(oe);
      for (const SimSignal& sg : e.signals) {
        gnss::SignalObservation o;
        o.sat = sg.sat;
        const bool l5 = sg.band == gnss::Band::L5 || sg.band == gnss::Band::E5a;
        o.code = l5 ? gnss::SignalCode{'5', 'Q'}
                    : sg.sat.system == gnss::System::BeiDou ? gnss::SignalCode{'2', 'I'} : gnss::SignalCode{'1', 'C'};
        o.carrier_frequency_hz = sg.carrier_frequency_hz;
        if (sg.sat.system == gnss::System::GLONASS) o.glonass_channel = static_cast<std::int16_t>(sg.glonass_channel);
        o.pseudorange_m = sg.pseudorange_m;
        o.pseudorange_rate_mps = sg.pseudorange_rate_mps;
        o.doppler_hz = -sg.pseudorange_rate_mps * sg.carrier_frequency_hz / gnss::kSpeedOfLight_mps;
        o.cn0_dbhz = sg.cn0_dbhz;
        o.pseudorange_sigma_m = sg.pseudorange_sigma_m;
        o.pseudorange_rate_sigma_mps = sg.pseudorange_rate_sigma_mps;
        log.add(o);
      }
    }
    return log;
  }
  /// Signals over all epochs, and those received NLOS.
  std::size_t signal_count() const {
    std::size_t n = 0;
    for (const auto& e : epochs) n += e.signals.size();
    return n;
  }
  std::size_t nlos_count() const {
    std::size_t n = 0;
    for (const auto& e : epochs)
      for (const auto& s : e.signals) n += s.propagation == Propagation::nlos ? 1 : 0;
    return n;
  }
};

/// Builds the city of the settings.
inline City make_city(const ScenarioSettings& s) {
  const auto& c = s.city;
  if (c.preset == "campus") return campus_city(s.seed);
  if (c.preset == "dense-urban")
    return dense_urban_city(s.seed, c.street_width_m, c.street_azimuth_deg, 600.0, c.min_height_m, c.max_height_m);
  if (c.preset == "open-sky") return City({}, "open-sky");
  if (c.preset == "file") return read_buildings(c.building_file);
  throw Error("simulate: unknown city preset '" + c.preset + "' (campus, dense-urban, open-sky, file)");
}

/// "ephemerides from A to B" (GPST times of ephemeris of the broadcast records), or "no ephemeris".
inline std::string ephemeris_span(const gnss::EphemerisStore& eph) {
  std::optional<gnss::GpsTime> lo, hi;
  auto see = [&](const gnss::GpsTime& t) {
    if (!lo || t < *lo) lo = t;
    if (!hi || *hi < t) hi = t;
  };
  for (const auto& e : eph.kepler()) see(e.toe);
  for (const auto& e : eph.glonass()) see(e.toe);
  if (!lo) return "no ephemeris";
  return "ephemerides from " + lo->to_string(gnss::TimeScale::GPST, 0) + " to " + hi->to_string(gnss::TimeScale::GPST, 0);
}

/// Runs a scenario. Deterministic for the settings (seed included), on every platform with
/// IEEE-754 doubles and the same compiler floating-point settings.
inline SimulationResult simulate(const ScenarioSettings& s) {
  if (s.nav_path.empty()) throw Error("simulate: settings.nav_path is empty (a RINEX navigation file is required)");
  if (!(s.duration_s > 0.0) || !(s.gnss.rate_hz > 0.0) || !std::isfinite(s.duration_s) || !std::isfinite(s.gnss.rate_hz))
    throw Error("simulate: duration and GNSS rate must be positive and finite");
  SimulationResult r;
  r.settings = s;
  r.nav_file_name = std::filesystem::path(s.nav_path).filename().string();
  const io::RinexNavData nav = io::read_rinex_nav(s.nav_path);
  r.city = make_city(s);
  r.walk = simulate_walk(s);
  r.imu = simulate_imu(s, r.walk, r.city);
  GnssMeasurementSimulator gsim(s, nav.ephemerides, nav.header.gps_iono, r.city);
  r.origin_ecef_m = gsim.origin_ecef();
  const double dt = 1.0 / s.gnss.rate_hz;
  const long n = static_cast<long>(std::floor(s.duration_s * s.gnss.rate_hz + 1e-9)) + 1;
  for (long k = 0; k < n; ++k) {
    const double t_rel = static_cast<double>(k) * dt;
    const std::size_t i = r.walk.index(t_rel);
    r.epochs.push_back(gsim.epoch(s.start + t_rel, r.walk.pos_enu_m[i], r.walk.vel_enu_mps[i], k == 0 ? 0.0 : dt));
  }
  if (r.signal_count() == 0) {
    const gnss::GpsTime end = s.start + static_cast<double>(n - 1) * dt;
    bool near = false;  // a broadcast record within 4 h of the scenario (GPS validity is +-2 h)
    auto see = [&](const gnss::GpsTime& toe) { near = near || (toe - s.start > -4 * 3600.0 && end - toe > -4 * 3600.0); };
    for (const auto& e : nav.ephemerides.kepler()) see(e.toe);
    for (const auto& e : nav.ephemerides.glonass()) see(e.toe);
    throw Error("simulate: no satellite signal in any of the " + std::to_string(r.epochs.size()) + " epochs (" +
                s.start.to_string(gnss::TimeScale::GPST, 0) + " to " + end.to_string(gnss::TimeScale::GPST, 0) + "): " +
                (near ? "every satellite of the navigation data (" + s.nav_path + ") is below the mask or blocked"
                      : "the navigation data (" + s.nav_path + ": " + ephemeris_span(nav.ephemerides) +
                            ") do not cover the scenario time"));
  }
  r.first_time_nanos = 12345000000000;   // ~3.4 h after boot
  r.start_elapsed_nanos = 12340000000000;
  return r;
}

namespace detail {
inline char android_code_type(gnss::System sys, gnss::Band b) {
  if (b == gnss::Band::L5 || b == gnss::Band::E5a) return 'Q';
  if (sys == gnss::System::BeiDou) return 'I';
  return 'C';
}
inline const char* band_name(gnss::Band b) {
  static const char* const n[] = {"L1", "L2", "L5", "E1", "E5a", "E5b", "E6", "B1I", "B2I", "B3I", "B1C", "B2a", "G1", "G2"};
  return n[static_cast<int>(b)];
}
inline const char* propagation_name(Propagation p) {
  return p == Propagation::los ? "LOS" : p == Propagation::los_multipath ? "LOS+MP" : "NLOS";
}
}  // namespace detail

namespace detail {
/// The Raw rows of one simulated epoch. TimeNanos is the phone's free-running hardware clock: it
/// starts at first_time_nanos with the scenario and runs with the simulated receiver clock offset,
/// so the pseudorange rates' drift is its drift, as on a phone. The phone's estimate of that clock
/// (FullBiasNanos + BiasNanos) is held at its first value, so its GPS time (TimeNanos minus the
/// estimate) is the true time + clock offset to within the integer nanosecond.
inline io::AndroidRawEpoch android_raw_epoch(const SimulationResult& r, const SimEpoch& e) {
  io::AndroidRawEpoch re;
  re.time_nanos = r.first_time_nanos +
                  static_cast<std::int64_t>(std::llround((e.time - r.settings.start + e.clock_bias_s) * 1e9));
  re.receiver_gps_time = r.settings.start + static_cast<double>(re.time_nanos - r.first_time_nanos) * 1e-9;
  re.drift_nsps = e.reported_drift_nsps;
  for (const SimSignal& sg : e.signals) {
    io::AndroidRawMeasurement m;
    m.sat = sg.sat;
    m.carrier_frequency_hz = sg.carrier_frequency_hz;
    m.code_type = android_code_type(sg.sat.system, sg.band);
    m.pseudorange_m = sg.pseudorange_m;
    m.pseudorange_rate_mps = sg.pseudorange_rate_mps;
    m.pseudorange_rate_sigma_mps = sg.pseudorange_rate_sigma_mps;
    m.cn0_dbhz = sg.cn0_dbhz;
    m.sv_time_uncertainty_ns = sg.pseudorange_sigma_m / gnss::kSpeedOfLight_mps * 1e9;
    re.measurements.push_back(m);
  }
  return re;
}
}  // namespace detail

/// Writes the Android log alone (also used by the round-trip test).
inline void write_android_log(const SimulationResult& r, const std::string& path) {
  io::AndroidGnssLogWriter w(path);
  const auto& s = r.settings;
  const std::int64_t start_unix_ns = s.start.to_unix_ms() * 1000000 +
                                     static_cast<std::int64_t>(std::llround(std::fmod(s.start.frac_s(), 1e-3) * 1e9));
  std::size_t ia = 0, im = 0;
  const auto& A = r.imu.accel_mps2;
  const auto& M = r.imu.mag_ut;
  auto ns_of = [](double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); };
  auto flush_sensors_until = [&](double t_rel) {
    while (true) {
      const bool a_ok = ia < A.size() && A.t_s[ia] <= t_rel;
      const bool m_ok = im < M.size() && M.t_s[im] <= t_rel;
      if (!a_ok && !m_ok) break;
      if (a_ok && (!m_ok || A.t_s[ia] <= M.t_s[im])) {
        const std::int64_t d = ns_of(A.t_s[ia]);
        w.write_uncal("UncalAccel", start_unix_ns + d, r.start_elapsed_nanos + d, A.value[ia], A.bias[ia], 3);
        ++ia;
      } else {
        const std::int64_t d = ns_of(M.t_s[im]);
        w.write_uncal("UncalMag", start_unix_ns + d, r.start_elapsed_nanos + d, M.value[im], M.bias[im], 3);
        ++im;
      }
    }
  };
  for (std::size_t k = 0; k < r.epochs.size(); ++k) {
    const SimEpoch& e = r.epochs[k];
    const double t_rel = e.time - s.start;
    flush_sensors_until(t_rel);
    w.write_raw(detail::android_raw_epoch(r, e));
  }
  flush_sensors_until(1e300);
  w.close();
}

/// The files write_outputs() writes (names inside the output directory) for these output settings.
inline std::vector<std::string> output_file_names(const ScenarioSettings& s) {
  std::vector<std::string> n{"gnss_log.txt", "truth.csv", "ground_truth.csv"};
  if (s.output.signals_csv) n.emplace_back("signals.csv");
  if (s.output.steps_csv) n.emplace_back("steps.csv");
  n.emplace_back("buildings.txt");
  if (s.output.rinex_obs) n.emplace_back("observations.rnx");
  n.emplace_back("scenario.txt");
  return n;
}

/// Writes every output file into `dir` (created if needed), each through io::write_output (complete
/// or not at all; symbolic links followed). `write_log(path)` writes gnss_log.txt (the replay
/// simulator's log carries a recording's sensor rows); `walk_text`, when not empty, replaces the
/// simulated walk's lines of scenario.txt (placement to walked distance).
template <class WriteLog>
inline void write_outputs_with_log(const SimulationResult& r, const std::string& dir, WriteLog&& write_log,
                                   const std::string& walk_text) {
  namespace fs = std::filesystem;
  io::check_output_directory(dir, "simulate output directory");
  fs::create_directories(dir);
  const fs::path d(dir);
  auto out = [&](const char* name, auto&& write) { io::write_output((d / name).string(), "simulate output", write); };
  out("gnss_log.txt", write_log);
  const io::TruthTrack truth = r.truth();
  out("truth.csv", [&](const std::string& p) { io::write_canyon_truth(p, truth); });
  out("ground_truth.csv", [&](const std::string& file) {
    io::CsvWriter w(file,
                    {{"MessageType"}, {"Provider"}, {"LatitudeDegrees", 9}, {"LongitudeDegrees", 9}, {"AltitudeMeters", 3},
                     {"SpeedMps", 3}, {"AccuracyMeters", 2}, {"BearingDegrees", 2}, {"UnixTimeMillis"},
                     {"SpeedAccuracyMps"}, {"BearingAccuracyDegrees"}, {"elapsedRealtimeNanos"}, {"VerticalAccuracyMeters"}});
    for (const auto& p : truth.points) {
      const double sp = std::hypot(p.vel_enu_mps.x(), p.vel_enu_mps.y());
      double brg = std::atan2(p.vel_enu_mps.x(), p.vel_enu_mps.y()) * gnss::kRadToDeg;
      if (brg < 0) brg += 360.0;
      w.add("Fix").add("GT").add(p.lat_deg).add(p.lon_deg).add(p.height_m).add(sp).add(0.1).add(brg);
      w.add(static_cast<std::int64_t>(p.time.to_unix_ms())).add_blank().add_blank().add_blank().add_blank();
      w.end_row();
    }
    w.close();
  });
  if (r.settings.output.signals_csv) out("signals.csv", [&](const std::string& p) {
    io::CsvWriter w(p,
                    {{"gps_time_s", 0}, {"sat"}, {"band"}, {"propagation"}, {"elevation_deg", 2}, {"azimuth_deg", 2},
                     {"cn0_dbhz", 2}, {"pseudorange_m", 4}, {"pseudorange_rate_mps", 4}, {"range_m", 4},
                     {"receiver_clock_m", 4}, {"satellite_clock_m", 4}, {"iono_m", 4}, {"tropo_m", 4},
                     {"nlos_delay_m", 4}, {"nlos_delay_rate_mps", 4}, {"multipath_m", 4}, {"noise_m", 4},
                     {"doppler_noise_mps", 4}, {"pseudorange_sigma_m", 3}, {"pseudorange_rate_sigma_mps", 3}});
    for (const SimEpoch& e : r.epochs)
      for (const SimSignal& sg : e.signals) {
        w.add(e.time.to_seconds_double()).add(sg.sat.to_string()).add(detail::band_name(sg.band))
            .add(detail::propagation_name(sg.propagation)).add(sg.elevation_deg).add(sg.azimuth_deg).add(sg.cn0_dbhz)
            .add(sg.pseudorange_m).add(sg.pseudorange_rate_mps).add(sg.range_m)
            .add(e.clock_bias_s * gnss::kSpeedOfLight_mps).add(sg.satellite_clock_m).add(sg.iono_m).add(sg.tropo_m)
            .add(sg.nlos_delay_m).add(sg.nlos_delay_rate_mps).add(sg.multipath_m).add(sg.noise_m)
            .add(sg.doppler_noise_mps).add(sg.pseudorange_sigma_m).add(sg.pseudorange_rate_sigma_mps);
        w.end_row();
      }
    w.close();
  });
  if (r.settings.output.steps_csv) out("steps.csv", [&](const std::string& p) {
    io::CsvWriter w(p,
                    {{"t_s", 3}, {"gps_time_s", 3}, {"east_m", 3}, {"north_m", 3}, {"length_m", 3}, {"heading_deg", 2}});
    for (const TrueStep& st : r.walk.steps)
      w.row(st.t_s, (r.settings.start + st.t_s).to_seconds_double(), st.en_m.x(), st.en_m.y(), st.length_m,
            st.heading_rad * gnss::kRadToDeg);
    w.close();
  });
  {
    std::ostringstream b;
    b << "# " << r.city.name() << ": center_east_m center_north_m size_x_m size_y_m yaw_deg height_m (ENU about "
      << r.settings.site.lat_deg << " N " << r.settings.site.lon_deg << " E)\n";
    char buf[160];
    for (const Building& B : r.city.buildings()) {
      std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f %.3f %.4f %.2f\n", B.center_en_m.x(), B.center_en_m.y(), 2 * B.half_x_m,
                    2 * B.half_y_m, B.yaw_rad * 180.0 / kSimPi, B.height_m);
      b << buf;
    }
    io::write_text_output((d / "buildings.txt").string(), "simulate output", b.str());
  }
  if (r.settings.output.rinex_obs) out("observations.rnx", [&](const std::string& p) {
    io::RinexObsWriterHeader h;
    h.marker_name = "CANYON-SIM-" + r.settings.name;
    h.comments = {"canyon simulator, seed " + std::to_string(r.settings.seed) + ", nav " + r.nav_file_name};
    h.approx_position_ecef_m = r.origin_ecef_m;
    h.interval_s = 1.0 / r.settings.gnss.rate_hz;
    h.date = "20240624 000000 UTC";  // fixed: the file must not depend on when it was made
    io::write_rinex_obs(p, r.observation_log(), h);
  });
  {
    const auto& s = r.settings;
    std::ostringstream o;
    o.precision(10);
    o << "name " << s.name << "\nseed " << s.seed << "\nnav_file " << r.nav_file_name << "\nstart "
      << s.start.to_string(gnss::TimeScale::GPST, 3) << "\nduration_s " << s.duration_s << "\nsite " << s.site.lat_deg
      << " " << s.site.lon_deg << " " << s.site.ground_height_m << "\ncity " << s.city.preset << "\n";
    if (walk_text.empty())
      o << "placement " << (s.walk.placement == PhonePlacement::hand ? "hand" : "pocket") << "\naccel_rate_hz "
        << s.imu.accel_rate_hz << "\nmag_rate_hz " << s.imu.mag_rate_hz << "\n";
    else
      o << walk_text;
    o << "gnss_rate_hz " << s.gnss.rate_hz << "\ndual_frequency " << s.gnss.dual_frequency << "\nepochs "
      << r.epochs.size() << "\nsignals " << r.signal_count() << "\nnlos " << r.nlos_count() << "\n";
    if (walk_text.empty())
      o << "true_steps " << r.walk.steps.size() << "\nwalked_distance_m " << r.walk.walked_distance_m << "\n";
    io::write_text_output((d / "scenario.txt").string(), "simulate output", o.str());
  }
}

/// Writes every output file of a simulate() result into `dir` (see the file comment).
inline void write_outputs(const SimulationResult& r, const std::string& dir) {
  write_outputs_with_log(r, dir, [&](const std::string& p) { write_android_log(r, p); }, std::string());
}

}  // namespace canyon::sim
