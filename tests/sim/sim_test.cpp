// SPDX-License-Identifier: MIT
// Tests of the urban-canyon simulator (include/canyon/sim): city geometry on hand-made cases, the
// GnssLogger round trip through canyon's reader, PDR on the simulated IMU, single-point positioning
// on open sky against the error the noise implies, determinism and the bundled scenarios; the replay
// simulator (sim/replay.hpp) on the real walk of data/walk-imu-rtk.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Dense>

#include <canyon/gnss/satellite_state.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/sim/replay.hpp>
#include <canyon/sim/simulator.hpp>

namespace fs = std::filesystem;
using namespace canyon;

namespace {

const std::string kNav = std::string(CANYON_DATA_DIR) + "/nagoya-septentrio-static/base.nav";

Eigen::Vector3d dir(double az_deg, double el_deg) {
  const double a = az_deg * gnss::kDegToRad, e = el_deg * gnss::kDegToRad;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("canyon_sim_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Seeds and settings of the bundled scenarios (data/sim/*/README.md says the same).
sim::ScenarioSettings bundled(const std::string& name) { return sim::scenario_preset(name, kNav, name == "campus" ? 11 : 22); }

}  // namespace

// ---- geometry -------------------------------------------------------------------------------------

TEST(SimCity, SatelliteBehindABoxIsBlockedAboveItIsNot) {
  // Box 20 m (E) x 10 m (N), 30 m tall, its south face 15 m north of the receiver at 1.5 m.
  sim::Building b;
  b.center_en_m = {0.0, 20.0};
  b.half_x_m = 10.0;
  b.half_y_m = 5.0;
  b.height_m = 30.0;
  const sim::City city({b});
  const Eigen::Vector3d rx(0, 0, 1.5);
  // North at 30 deg: the ray is at 1.5 + 15 tan 30 = 10.2 m at the face -> blocked.
  EXPECT_FALSE(city.line_of_sight(rx, dir(0, 30)));
  // North at 70 deg: 1.5 + 15 tan 70 = 42.7 m > 30 m -> clear.
  EXPECT_TRUE(city.line_of_sight(rx, dir(0, 70)));
  // Just above / below the roof edge: tan(el) = 28.5 / 15 at the near top edge... the far edge
  // (25 m) decides for rays entering the side: 1.5 + 15 tan(el) = 30 -> el = 62.24 deg.
  EXPECT_FALSE(city.line_of_sight(rx, dir(0, 62.0)));
  EXPECT_TRUE(city.line_of_sight(rx, dir(0, 62.5)));
  // South, east: nothing there.
  EXPECT_TRUE(city.line_of_sight(rx, dir(180, 10)));
  EXPECT_TRUE(city.line_of_sight(rx, dir(90, 10)));
  // Azimuth past the box's corner (atan(10/15) = 33.7 deg): clear at low elevation.
  EXPECT_FALSE(city.line_of_sight(rx, dir(30, 20)));
  EXPECT_TRUE(city.line_of_sight(rx, dir(36, 20)));
  // A rotated box (yaw 45 deg) that covers the north-east.
  sim::Building r = b;
  r.center_en_m = {20.0, 20.0};
  r.yaw_rad = gnss::kPi / 4;
  const sim::City rc({r});
  EXPECT_FALSE(rc.line_of_sight(rx, dir(45, 20)));
  EXPECT_TRUE(rc.line_of_sight(rx, dir(0, 20)));
}

TEST(SimCity, ReflectedPathDelayEqualsTheMirrorImageGeometry) {
  // A wall 10 m east of the receiver (west facade at x = 10, normal -x), 50 m tall, 100 m long.
  sim::Building wall;
  wall.center_en_m = {15.0, 0.0};
  wall.half_x_m = 5.0;
  wall.half_y_m = 50.0;
  wall.height_m = 50.0;
  const Eigen::Vector3d rx(0, 0, 1.5);
  const Eigen::Vector3d u = dir(270, 30);  // satellite in the west
  {
    const sim::City city({wall});
    ASSERT_TRUE(city.line_of_sight(rx, u));
    const auto refl = city.reflection(rx, u);
    ASSERT_TRUE(refl.has_value());  // LOS plus a facade echo: multipath
    // Plane wave: delta = 2 d (u.n) = 2 * 10 * cos 30 deg.
    EXPECT_NEAR(refl->extra_path_m, 2 * 10 * std::cos(30 * gnss::kDegToRad), 1e-9);
    // The reflection point is on the facade at 1.5 + 10 tan 30 m.
    EXPECT_NEAR(refl->point.x(), 10.0, 1e-9);
    EXPECT_NEAR(refl->point.z(), 1.5 + 10 * std::tan(30 * gnss::kDegToRad), 1e-9);
    // Explicit geometry: |Q - R| - (Q - R).u (satellite at infinity), and a satellite 20 000 km away.
    const Eigen::Vector3d q = refl->point;
    EXPECT_NEAR((q - rx).norm() - (q - rx).dot(u), refl->extra_path_m, 1e-9);
    const Eigen::Vector3d s = rx + 2.0e7 * u;
    // Finite distance: the angle between the legs differs by ~1e-6 rad; delta changes by < 1e-5 m.
    EXPECT_NEAR((s - q).norm() + (q - rx).norm() - (s - rx).norm(), refl->extra_path_m, 1e-5);
    // Mirror image R' = R - 2 d n: |S - R'| - |S - R| gives the same.
    const Eigen::Vector3d image = rx + Eigen::Vector3d(20.0, 0, 0);
    EXPECT_NEAR((s - image).norm() - (s - rx).norm(), refl->extra_path_m, 1e-5);
    // Rate: walking 1 m/s towards the wall shortens the path by 2 (v.n)(u.n) = 2 cos 30 m/s...
    const auto moving = city.reflection(rx, u, Eigen::Vector3d(1, 0, 0));
    EXPECT_NEAR(moving->extra_path_rate_mps, -2 * std::cos(30 * gnss::kDegToRad), 1e-12);
    const auto later = city.reflection(rx + Eigen::Vector3d(0.01, 0, 0), u);
    EXPECT_NEAR((later->extra_path_m - refl->extra_path_m) / 0.01, moving->extra_path_rate_mps, 1e-9);
    // ...and walking along it changes nothing (why NLOS Doppler is little hurt in a street).
    EXPECT_NEAR(city.reflection(rx, u, Eigen::Vector3d(0, 1.3, 0))->extra_path_rate_mps, 0.0, 1e-12);
    // A satellite behind the wall's plane (east) cannot be reflected by this facade.
    EXPECT_FALSE(city.reflection(rx, dir(90, 30)).has_value());
  }
  {
    // A 12 m building in the west blocks the direct ray (7.27 m at x = -10) but not the reflected
    // one (it passes x = -10 at 1.5 + 30 tan 30 = 18.8 m): NLOS with the same delay.
    sim::Building low;
    low.center_en_m = {-12.0, 0.0};
    low.half_x_m = 2.0;
    low.half_y_m = 50.0;
    low.height_m = 12.0;
    const sim::City city({wall, low});
    EXPECT_FALSE(city.line_of_sight(rx, u));
    const auto refl = city.reflection(rx, u);
    ASSERT_TRUE(refl.has_value());
    EXPECT_NEAR(refl->extra_path_m, 2 * 10 * std::cos(30 * gnss::kDegToRad), 1e-9);
    // 60 m instead: the reflected ray is blocked too, the signal is lost.
    sim::Building tall = low;
    tall.height_m = 60.0;
    EXPECT_FALSE(sim::City({wall, tall}).reflection(rx, u).has_value());
  }
}

TEST(SimCity, BuildingFileIsReadAndBadLinesNamed) {
  const fs::path d = temp_dir("buildings");
  {
    std::ofstream f(d / "b.txt");
    f << "# east north sx sy yaw h\n0 20 20 10 0 30\n\n15,0,10,100,0,50  # wall\n";
  }
  const sim::City c = sim::read_buildings((d / "b.txt").string());
  ASSERT_EQ(c.buildings().size(), 2u);
  EXPECT_EQ(c.facades().size(), 8u);
  EXPECT_DOUBLE_EQ(c.buildings()[1].half_y_m, 50.0);
  {
    std::ofstream f(d / "bad.txt");
    f << "0 20 20 10 0 30\n0 20 x 10 0 30\n";
  }
  try {
    sim::read_buildings((d / "bad.txt").string());
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.field(), "size_x_m");
  }
}

// ---- GnssLogger round trip --------------------------------------------------------------------------

TEST(SimAndroidLog, RoundTripsThroughCanyonsReaderWithinAMillimetre) {
  // Every system of the nav file, both frequencies: GPS/QZSS week, Galileo week, BeiDou (BDT week),
  // GLONASS (day, FDMA channels), L5/E5a.
  sim::ScenarioSettings s = sim::scenario_preset("dense-urban", kNav, 5);
  s.gnss.systems = {gnss::System::GPS, gnss::System::GLONASS, gnss::System::Galileo, gnss::System::BeiDou,
                    gnss::System::QZSS};
  s.gnss.dual_frequency = true;
  s.duration_s = 60.0;
  const sim::SimulationResult r = sim::simulate(s);
  const fs::path d = temp_dir("roundtrip");
  sim::write_android_log(r, (d / "gnss_log.txt").string());
  const io::AndroidLog log = io::read_android_gnss_log((d / "gnss_log.txt").string());
  EXPECT_EQ(log.version, "v3.0.6.4");
  ASSERT_EQ(log.log.size(), r.epochs.size());
  EXPECT_EQ(log.raw_report.measurements, r.signal_count());
  EXPECT_EQ(log.raw_report.with_pseudorange, r.signal_count());  // no rejections
  std::map<gnss::System, int> per_system;
  double worst_pr = 0, worst_prr = 0, worst_t = 0;
  for (std::size_t k = 0; k < r.epochs.size(); ++k) {
    const sim::SimEpoch& e = r.epochs[k];
    // Epoch time = the phone's GPS time, true time + receiver clock offset on the phone's hardware
    // clock, which counts integer nanoseconds (its clock estimate is held: sim/simulator.hpp).
    worst_t = std::max(worst_t, std::fabs(log.log.epochs[k].time - (e.time + e.clock_bias_s)));
    const auto span = log.log.signals_of(k);
    ASSERT_EQ(static_cast<std::size_t>(span.end() - span.begin()), e.signals.size());
    for (std::size_t i = 0; i < e.signals.size(); ++i) {
      const sim::SimSignal& sg = e.signals[i];
      const gnss::SignalObservation& o = span.begin()[i];
      ASSERT_EQ(o.sat, sg.sat);
      EXPECT_NEAR(o.carrier_frequency_hz, sg.carrier_frequency_hz, 0.5);
      worst_pr = std::max(worst_pr, std::fabs(o.pseudorange_m - sg.pseudorange_m));
      worst_prr = std::max(worst_prr, std::fabs(o.pseudorange_rate_mps - sg.pseudorange_rate_mps));
      EXPECT_NEAR(o.cn0_dbhz, sg.cn0_dbhz, 1e-9);  // simulated on the log's 0.01 dB grid
      if (sg.sat.system == gnss::System::GLONASS) {
        EXPECT_EQ(o.glonass_channel, sg.glonass_channel);
      }
      ++per_system[sg.sat.system];
    }
  }
  std::printf("round trip: %zu signals, worst pseudorange %.3g m, rate %.3g m/s, epoch time %.3g s\n",
              r.signal_count(), worst_pr, worst_prr, worst_t);
  EXPECT_LT(worst_pr, 1e-3);   // 1 mm; the log keeps TimeOffsetNanos to 1e-9 ns
  EXPECT_LT(worst_prr, 5.1e-5);  // 4 decimals written
  EXPECT_LT(worst_t, 0.5e-9 + 1e-12);  // half the hardware clock's nanosecond
  for (auto sys : {gnss::System::GPS, gnss::System::GLONASS, gnss::System::Galileo, gnss::System::BeiDou})
    EXPECT_GT(per_system[sys], 0) << gnss::system_name(sys);
  // IMU: UncalAccel / UncalMag with their bias columns, times exact to the microsecond.
  const auto& A = log.imu_uncalibrated.accel_mps2;
  const auto& M = log.imu_uncalibrated.mag_ut;
  ASSERT_EQ(A.size(), r.imu.accel_mps2.size());
  ASSERT_EQ(M.size(), r.imu.mag_ut.size());
  for (std::size_t i = 0; i < A.size(); i += 97) {
    EXPECT_NEAR(A.time(i) - r.imu.accel_mps2.time(i), 0.0, 1e-6);
    EXPECT_NEAR((A.value[i] - r.imu.accel_mps2.value[i]).norm(), 0.0, 8.7e-4);  // 3 decimals: sqrt(3) * 0.5e-3
  }
  for (std::size_t i = 0; i < M.size(); i += 31) {
    EXPECT_NEAR(M.time(i) - r.imu.mag_ut.time(i), 0.0, 1e-6);
    EXPECT_NEAR((M.calibrated(i) - r.imu.mag_ut.calibrated(i)).norm(), 0.0, 1.8e-3);  // 3 decimals, value and bias
  }
}

// ---- PDR ---------------------------------------------------------------------------------------------

TEST(SimWalk, PdrPipelineRecoversTheSimulatedSteps) {
  for (const char* name : {"campus", "dense-urban"}) {
    const sim::SimulationResult r = sim::simulate(bundled(name));
    const fs::path d = temp_dir(std::string("pdr_") + name);
    sim::write_android_log(r, (d / "gnss_log.txt").string());
    const io::AndroidLog log = io::read_android_gnss_log((d / "gnss_log.txt").string());
    // As a user would, from the file, with the K the simulator's walker was made with.
    pdr::PdrPipeline::Settings ps;
    ps.stride.k = bundled(name).walk.weinberg_k;
    const pdr::PdrResult p = pdr::PdrPipeline(ps).run(log.imu_uncalibrated);
    const double n_true = static_cast<double>(r.walk.steps.size());
    double l_true = 0, l_pdr = 0;
    for (const auto& st : r.walk.steps) l_true += st.length_m;
    for (const auto& st : p.track.steps()) l_pdr += st.length_m;
    const double n_pdr = static_cast<double>(p.track.steps().size());
    std::printf("%s: steps true %.0f pdr %.0f (%.1f %%), distance true %.1f m (path %.1f m) pdr %.1f m (%.1f %%)\n", name,
                n_true, n_pdr, 100 * (n_pdr / n_true - 1), l_true, r.walk.walked_distance_m, l_pdr,
                100 * (l_pdr / l_true - 1));
    // Count within 3 % (the detector's own figure on real walks is -4.5 to -7 %, docs/results.md;
    // the simulated walk is cleaner); distance within 10 % (Weinberg's per-step ~10 %, averaged).
    EXPECT_NEAR(n_pdr / n_true, 1.0, 0.03) << name;
    EXPECT_NEAR(l_pdr / l_true, 1.0, 0.10) << name;
    // Headings: the hand-held phone's step azimuths follow the walking direction (magnetic disturbance
    // and declination included): median absolute error below 15 deg.
    std::vector<double> err;
    for (const auto& st : p.track.steps()) {
      const double t_rel = st.t - r.settings.start;
      const double h_true = r.walk.heading_rad[r.walk.index(t_rel)];
      err.push_back(std::fabs(std::remainder(st.heading_rad - h_true, 2 * gnss::kPi)) * gnss::kRadToDeg);
    }
    ASSERT_FALSE(err.empty());
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    std::printf("%s: median heading error %.1f deg\n", name, err[err.size() / 2]);
    EXPECT_LT(err[err.size() / 2], 15.0) << name;
  }
}

// ---- single-point positioning on open sky ----------------------------------------------------------------

namespace {

struct SppStats {
  double rms_h_m = 0, predicted_h_m = 0, p95_h_m = 0, max_h_m = 0;
  double worst_clock_m = 0;  ///< largest |clock estimate - simulated clock|
  int epochs = 0, skipped = 0;
};

/// Minimal weighted least squares per epoch (position + one clock; the simulator has no
/// inter-system bias), satellite states from canyon's own ephemeris code with the measured
/// pseudorange, Klobuchar and Saastamoinen removed with canyon's models (as the simulator applied
/// them). Weights from the simulator's own code sigma (white + multipath process), so the formal
/// covariance is what the noise implies.
SppStats single_point_errors(const sim::SimulationResult& r, const io::RinexNavData& nav, double mask_deg,
                             double min_cn0_dbhz) {
  const auto& s = r.settings;
  SppStats out;
  std::vector<double> errs;
  double sum_h2 = 0, sum_pred_h2 = 0;
  for (const sim::SimEpoch& e : r.epochs) {
    Eigen::Vector4d x;
    x << r.origin_ecef_m, 0.0;
    const gnss::GpsTime t_rx = e.time + e.clock_bias_s;
    Eigen::MatrixXd H;
    Eigen::VectorXd w;
    bool ok = true;
    for (int it = 0; it < 10 && ok; ++it) {
      std::vector<Eigen::Vector4d> rows;
      std::vector<double> res, wt;
      const gnss::Geodetic g = gnss::ecef_to_geodetic(x.head<3>());
      for (const sim::SimSignal& sg : e.signals) {
        if (sg.elevation_deg < mask_deg || sg.cn0_dbhz < min_cn0_dbhz) continue;
        const auto st = gnss::satellite_state(nav.ephemerides, sg.sat, t_rx, sg.pseudorange_m, sg.band);
        if (!st) continue;
        const double omega = gnss::earth_rotation_rate(sg.sat.system);
        const gnss::AzEl ae = gnss::azimuth_elevation(x.head<3>(), g, st->position_m);
        const double iono = gnss::scale_iono_delay(gnss::klobuchar_delay_m(nav.header.gps_iono, g, ae, e.time),
                                                   gnss::kFreqL1_hz, sg.carrier_frequency_hz);
        const double pred = gnss::geometric_range_m(st->position_m, x.head<3>(), omega) + x[3] -
                            gnss::kSpeedOfLight_mps * st->code_clock_bias_s() + iono +
                            gnss::saastamoinen_delay_m(g, ae.elevation_rad);
        const Eigen::Vector3d los = (x.head<3>() - st->position_m).normalized();
        rows.push_back(Eigen::Vector4d(los.x(), los.y(), los.z(), 1.0));
        res.push_back(sg.pseudorange_m - pred);
        const double scale = std::pow(10.0, (45.0 - sg.cn0_dbhz) / 20.0);
        const double mp =
            s.gnss.multipath_sigma_at_45_m * scale / std::max(std::sin(sg.elevation_deg * gnss::kDegToRad), 0.1);
        wt.push_back(1.0 / (sg.pseudorange_sigma_m * sg.pseudorange_sigma_m + mp * mp));
      }
      if (rows.size() < 5) {
        ok = false;
        break;
      }
      H.resize(static_cast<Eigen::Index>(rows.size()), 4);
      Eigen::VectorXd y(H.rows());
      w.resize(H.rows());
      for (Eigen::Index i = 0; i < H.rows(); ++i) {
        H.row(i) = rows[static_cast<std::size_t>(i)].transpose();
        y[i] = res[static_cast<std::size_t>(i)];
        w[i] = wt[static_cast<std::size_t>(i)];
      }
      const Eigen::Matrix4d N = H.transpose() * w.asDiagonal() * H;
      const Eigen::Vector4d dx = N.ldlt().solve(H.transpose() * w.asDiagonal() * y);
      x += dx;
      if (dx.head<3>().norm() < 1e-4) break;
    }
    if (!ok) {
      ++out.skipped;
      continue;
    }
    const Eigen::Matrix4d cov = (H.transpose() * w.asDiagonal() * H).inverse();
    const gnss::Geodetic g = gnss::ecef_to_geodetic(x.head<3>());
    const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    const Eigen::Vector3d err = R * (x.head<3>() - e.position_ecef_m);
    const Eigen::Matrix3d cov_enu = R * cov.topLeftCorner<3, 3>() * R.transpose();
    sum_h2 += err.head<2>().squaredNorm();
    sum_pred_h2 += cov_enu(0, 0) + cov_enu(1, 1);
    errs.push_back(err.head<2>().norm());
    out.worst_clock_m = std::max(out.worst_clock_m, std::fabs(x[3] - e.clock_bias_s * gnss::kSpeedOfLight_mps));
    ++out.epochs;
  }
  if (out.epochs == 0) return out;
  out.rms_h_m = std::sqrt(sum_h2 / out.epochs);
  out.predicted_h_m = std::sqrt(sum_pred_h2 / out.epochs);
  std::sort(errs.begin(), errs.end());
  out.p95_h_m = errs[static_cast<std::size_t>(0.95 * (errs.size() - 1))];
  out.max_h_m = errs.back();
  return out;
}

}  // namespace

TEST(SimGnss, OpenSkySinglePointPositioningReachesTheNoiseLevel) {
  const io::RinexNavData nav = io::read_rinex_nav(kNav);
  const SppStats st = single_point_errors(sim::simulate(sim::scenario_preset("open-sky", kNav, 3)), nav, 10.0, 0.0);
  std::printf("open sky SPP: %d epochs, horizontal RMS %.2f m, predicted from the noise %.2f m, max %.2f m\n", st.epochs,
              st.rms_h_m, st.predicted_h_m, st.max_h_m);
  EXPECT_EQ(st.skipped, 0);
  // The multipath is correlated over 5 s (~60 independent samples per satellite in 300 s) and the
  // epochs are not independent: the empirical RMS may differ from the formal one by a few tens of %.
  EXPECT_GT(st.rms_h_m / st.predicted_h_m, 0.6);
  EXPECT_LT(st.rms_h_m / st.predicted_h_m, 1.6);
  EXPECT_LT(st.rms_h_m, 3.0);        // phone-grade open-sky SPP: 1-3 m horizontal
  EXPECT_LT(st.worst_clock_m, 15.0);  // the clock estimate is the simulated receiver clock
}

TEST(SimGnss, CityScenariosDegradeSinglePointPositioningLikeThePaper) {
  // The paper's masks (elevation 15 deg, C/N0 20 dB-Hz), no outlier rejection: the NLOS delays of
  // tens of metres go straight into the fix. Expected: campus several metres to ~10 m, dense urban
  // worse (the paper's FGO, which uses the same measurements more cleverly, has 15-17 m mean error).
  const io::RinexNavData nav = io::read_rinex_nav(kNav);
  const SppStats open = single_point_errors(sim::simulate(sim::scenario_preset("open-sky", kNav, 11)), nav, 15.0, 20.0);
  const SppStats campus = single_point_errors(sim::simulate(bundled("campus")), nav, 15.0, 20.0);
  const SppStats dense = single_point_errors(sim::simulate(bundled("dense-urban")), nav, 15.0, 20.0);
  for (auto [name, st] : {std::pair<const char*, SppStats>{"open-sky", open}, {"campus", campus}, {"dense-urban", dense}})
    std::printf("%s SPP (mask 15 deg, 20 dB-Hz): %d epochs (%d without a fix), horizontal RMS %.1f m, 95 %% %.1f m, max %.1f m\n",
                name, st.epochs, st.skipped, st.rms_h_m, st.p95_h_m, st.max_h_m);
  EXPECT_GT(campus.rms_h_m, 2.0 * open.rms_h_m);
  EXPECT_GT(dense.rms_h_m, campus.rms_h_m);
}

// ---- realism statistics ----------------------------------------------------------------------------------

TEST(SimGnss, NlosGrowsWithTheCityAndLooksLikeAPhone) {
  std::map<std::string, double> frac;
  for (const char* name : {"open-sky", "campus", "dense-urban"}) {
    const sim::SimulationResult r = sim::simulate(sim::scenario_preset(name, kNav, 4));
    double n = 0, nlos = 0, cn0_los = 0, cn0_nlos = 0, d_nlos = 0, rate_nlos = 0, los_n = 0;
    for (const auto& e : r.epochs)
      for (const auto& sg : e.signals) {
        ++n;
        if (sg.propagation == sim::Propagation::nlos) {
          ++nlos;
          cn0_nlos += sg.cn0_dbhz;
          d_nlos += sg.nlos_delay_m;
          rate_nlos += std::fabs(sg.nlos_delay_rate_mps);
        } else {
          ++los_n;
          cn0_los += sg.cn0_dbhz;
        }
      }
    frac[name] = nlos / n;
    std::printf("%s: %.1f signals/epoch, NLOS %.1f %%, mean C/N0 LOS %.1f NLOS %.1f dB-Hz, mean NLOS delay %.1f m, "
                "mean |delay rate| %.3f m/s\n",
                name, n / r.epochs.size(), 100 * nlos / n, cn0_los / los_n, nlos ? cn0_nlos / nlos : 0.0,
                nlos ? d_nlos / nlos : 0.0, nlos ? rate_nlos / nlos : 0.0);
    EXPECT_GT(cn0_los / los_n, 35.0);  // open-sky phone C/N0 35-45 dB-Hz
    EXPECT_LT(cn0_los / los_n, 45.0);
    if (nlos > 0) {
      EXPECT_GT(cn0_nlos / nlos, 15.0);  // NLOS 15-30 dB-Hz
      EXPECT_LT(cn0_nlos / nlos, 30.0);
      // Walking along streets, the reflected path's rate is a small fraction of its delay per second.
      EXPECT_LT(rate_nlos / nlos, 0.1 * d_nlos / nlos);
    }
  }
  EXPECT_EQ(frac["open-sky"], 0.0);
  EXPECT_GT(frac["campus"], 0.05);
  EXPECT_GT(frac["dense-urban"], frac["campus"]);
}

// ---- determinism and the bundled scenarios ------------------------------------------------------------

TEST(SimScenario, SameSeedSameBytesOtherSeedOtherNoise) {
  sim::ScenarioSettings s = sim::scenario_preset("campus", kNav, 9);
  s.duration_s = 30;
  const fs::path d = temp_dir("determinism");
  sim::write_outputs(sim::simulate(s), (d / "a").string());
  sim::write_outputs(sim::simulate(s), (d / "b").string());
  s.seed = 10;
  sim::write_outputs(sim::simulate(s), (d / "c").string());
  for (const char* f : {"gnss_log.txt", "ground_truth.csv", "truth.csv", "signals.csv", "steps.csv", "buildings.txt"}) {
    EXPECT_EQ(slurp(d / "a" / f), slurp(d / "b" / f)) << f;
  }
  EXPECT_NE(slurp(d / "a" / "gnss_log.txt"), slurp(d / "c" / "gnss_log.txt"));
}

// CANYON_SIM_REGENERATE=1 ./sim_test --gtest_filter=*Bundled* rewrites data/sim/{campus,dense-urban}
// (then skips): the one regeneration call, documented in data/sim/*/README.md and docs/simulator.md.
TEST(SimScenario, BundledScenariosRegenerateByteForByte) {
  if (const char* env = std::getenv("CANYON_SIM_REGENERATE"); env && std::string(env) == "1") {
    for (const char* name : {"campus", "dense-urban"}) {
      const fs::path dir = fs::path(CANYON_DATA_DIR) / "sim" / name;
      sim::write_outputs(sim::simulate(bundled(name)), dir.string());
      fs::remove(dir / "signals.csv");  // regenerable, 0.7-1.4 MB: not bundled
    }
    GTEST_SKIP() << "regenerated data/sim";
  }
  for (const char* name : {"campus", "dense-urban"}) {
    const fs::path bundled_dir = fs::path(CANYON_DATA_DIR) / "sim" / name;
    ASSERT_TRUE(fs::exists(bundled_dir / "gnss_log.txt")) << bundled_dir;
    const fs::path d = temp_dir(std::string("regen_") + name);
    const sim::SimulationResult r = sim::simulate(bundled(name));
    sim::write_outputs(r, d.string());
    for (const char* f : {"gnss_log.txt", "ground_truth.csv", "truth.csv", "steps.csv", "buildings.txt", "scenario.txt"}) {
      const std::string a = slurp(bundled_dir / f), b = slurp(d / f);
      EXPECT_FALSE(a.empty()) << name << "/" << f;
      EXPECT_TRUE(a == b) << name << "/" << f << " differs from the regenerated file (" << a.size() << " vs " << b.size()
                          << " bytes)";
    }
    // The bundled truth reads with canyon's truth reader in both formats, one point per GNSS epoch.
    const io::TruthTrack gt = io::read_truth((bundled_dir / "ground_truth.csv").string());
    const io::TruthTrack ct = io::read_truth((bundled_dir / "truth.csv").string());
    EXPECT_EQ(gt.format, "gsdc2022");
    EXPECT_EQ(ct.format, "canyon");
    ASSERT_EQ(gt.size(), r.epochs.size());
    ASSERT_EQ(ct.size(), r.epochs.size());
    for (std::size_t k = 0; k < r.epochs.size(); k += 17) {
      EXPECT_EQ(ct.points[k].time, r.epochs[k].time);
      EXPECT_LT((ct.points[k].ecef_m - r.epochs[k].position_ecef_m).norm(), 1e-3);  // 1e-10 deg, 1e-4 m written
      EXPECT_LT((gt.points[k].ecef_m - r.epochs[k].position_ecef_m).norm(), 2e-3);  // 1e-9 deg, 1 mm written
    }
  }
}

// ---- Doppler is the derivative of the pseudorange model -------------------------------------------------

TEST(SimGnss, PseudorangeRateIsTheDerivativeOfThePseudorangeModel) {
  // Central difference over +-1 s of the noise-free pseudorange (range + clocks + iono + tropo + NLOS
  // delay) against the simulated rate minus its noise. The difference is O(jerk dt^2 / 6): satellite
  // line-of-sight accelerations are ~0.1-0.2 m/s^2 and change slowly, the walker's turns are smoothed
  // over 1 s; 2 cm/s covers both. NLOS: same facade in the three epochs, and the neglected change of
  // the satellite direction in the extra-path rate (2 d du/dt.n, d up to 20 m) adds up to ~1 cm/s, and a
  // 2 s difference of a reflection point sliding along a finite facade a few cm/s more.
  const sim::SimulationResult r = sim::simulate(bundled("dense-urban"));
  auto model = [](const sim::SimEpoch& e, const sim::SimSignal& s) {
    // The receiver clock is left out: its drift is a random walk (1.5 cm/s a step), so the offset's
    // central difference is not the drift at the middle epoch; it is checked on its own below.
    (void)e;
    return s.range_m - s.satellite_clock_m + s.iono_m + s.tropo_m + s.nlos_delay_m;
  };
  auto find = [](const sim::SimEpoch& e, const sim::SimSignal& s) -> const sim::SimSignal* {
    for (const auto& x : e.signals)
      if (x.sat == s.sat && x.band == s.band) return &x;
    return nullptr;
  };
  double worst_los = 0, worst_nlos = 0;
  int n_los = 0, n_nlos = 0;
  for (std::size_t k = 1; k + 1 < r.epochs.size(); ++k) {
    // Only where the walker's velocity is steady over the 2 s (not starting, stopping or turning):
    // elsewhere the finite difference, not the model, is wrong by up to the 0.3 m/s of a 1 s ramp.
    const Eigen::Vector3d& v0 = r.epochs[k - 1].velocity_ecef_mps;
    if ((r.epochs[k].velocity_ecef_mps - v0).norm() > 0.01 || (r.epochs[k + 1].velocity_ecef_mps - v0).norm() > 0.01)
      continue;
    for (const auto& s : r.epochs[k].signals) {
      const auto* a = find(r.epochs[k - 1], s);
      const auto* b = find(r.epochs[k + 1], s);
      if (!a || !b || a->propagation != s.propagation || b->propagation != s.propagation) continue;
      const double fd = (model(r.epochs[k + 1], *b) - model(r.epochs[k - 1], *a)) / 2.0;
      const double d = std::fabs(
          fd - (s.pseudorange_rate_mps - s.doppler_noise_mps - gnss::kSpeedOfLight_mps * r.epochs[k].clock_drift_sps));
      if (s.propagation == sim::Propagation::nlos) {
        // Skip a change of reflecting facade (a jump of the extra path).
        if (std::fabs(b->nlos_delay_m - a->nlos_delay_m - 2.0 * s.nlos_delay_rate_mps) > 0.5) continue;
        worst_nlos = std::max(worst_nlos, d);
        ++n_nlos;
      } else {
        worst_los = std::max(worst_los, d);
        ++n_los;
      }
    }
  }
  // Receiver clock: offset increments are the trapezoid of the drift (exact by construction).
  for (std::size_t k = 1; k < r.epochs.size(); ++k)
    EXPECT_NEAR(r.epochs[k].clock_bias_s - r.epochs[k - 1].clock_bias_s,
                0.5 * (r.epochs[k].clock_drift_sps + r.epochs[k - 1].clock_drift_sps), 1e-15);
  std::printf("rate vs model derivative: LOS %d worst %.4f m/s, NLOS %d worst %.4f m/s\n", n_los, worst_los, n_nlos,
              worst_nlos);
  EXPECT_GT(n_los, 500);
  EXPECT_GT(n_nlos, 300);
  EXPECT_LT(worst_los, 0.02);
  EXPECT_LT(worst_nlos, 0.05);
}

// ---- a phone in the pocket ------------------------------------------------------------------------------

TEST(SimWalk, PocketPhoneStillGivesTheSteps) {
  // Upright phone swinging 8 deg with the leg: the gravity estimate (1 s time constant) lags the swing,
  // which leaks ~g (1 - cos 8 deg) = 0.1 m/s^2 into a_V at the stride frequency; the count should
  // still be within 5 % and the distance within 10 %.
  sim::ScenarioSettings s = bundled("campus");
  s.walk.placement = sim::PhonePlacement::pocket;
  const sim::SimulationResult r = sim::simulate(s);
  pdr::PdrPipeline::Settings ps;
  ps.stride.k = s.walk.weinberg_k;  // the simulator's walker's K
  const pdr::PdrResult p = pdr::PdrPipeline(ps).run(r.imu_log());
  double l_true = 0, l_pdr = 0;
  for (const auto& st : r.walk.steps) l_true += st.length_m;
  for (const auto& st : p.track.steps()) l_pdr += st.length_m;
  const double n_true = static_cast<double>(r.walk.steps.size()), n_pdr = static_cast<double>(p.track.steps().size());
  std::printf("pocket: steps true %.0f pdr %.0f, distance true %.1f pdr %.1f m\n", n_true, n_pdr, l_true, l_pdr);
  EXPECT_NEAR(n_pdr / n_true, 1.0, 0.05);
  EXPECT_NEAR(l_pdr / l_true, 1.0, 0.10);
}

// ---- RINEX 3 observation output ---------------------------------------------------------------------------

TEST(SimRinexObs, RoundTripsThroughCanyonsRinexReader) {
  sim::ScenarioSettings s = sim::scenario_preset("campus", kNav, 6);
  s.gnss.systems = {gnss::System::GPS, gnss::System::GLONASS, gnss::System::Galileo, gnss::System::BeiDou,
                    gnss::System::QZSS};
  s.gnss.dual_frequency = true;
  s.duration_s = 30.0;
  s.output.rinex_obs = true;
  const sim::SimulationResult r = sim::simulate(s);
  const fs::path d = temp_dir("rinex");
  sim::write_outputs(r, d.string());
  const io::RinexObsFile f = io::read_rinex_obs((d / "observations.rnx").string());
  const gnss::ObservationLog ref = r.observation_log();
  ASSERT_EQ(f.log.size(), ref.size());
  EXPECT_EQ(f.counts.measurements, ref.signals.size());
  double worst_pr = 0, worst_d = 0, worst_t = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    worst_t = std::max(worst_t, std::fabs(f.log.epochs[k].time - ref.epochs[k].time));
    for (const auto& o : ref.signals_of(k)) {
      const gnss::SignalObservation* x = f.log.find(k, o.sat, o.code);
      ASSERT_NE(x, nullptr) << o.sat.to_string() << " " << o.code.to_string();
      worst_pr = std::max(worst_pr, std::fabs(x->pseudorange_m - o.pseudorange_m));
      worst_d = std::max(worst_d, std::fabs(x->doppler_hz - o.doppler_hz));
      EXPECT_NEAR(x->cn0_dbhz, o.cn0_dbhz, 5e-4);
      if (o.sat.system == gnss::System::GLONASS) {
        EXPECT_EQ(x->glonass_channel, o.glonass_channel);
      }
    }
  }
  std::printf("RINEX obs: %zu signals, worst code %.2g m, Doppler %.2g Hz, epoch %.2g s\n", ref.signals.size(), worst_pr,
              worst_d, worst_t);
  EXPECT_LE(worst_pr, 5e-4 + 1e-9);  // F14.3
  EXPECT_LE(worst_d, 5e-4 + 1e-9);
  EXPECT_LE(worst_t, 5e-8 + 1e-12);  // F11.7 epoch seconds
}

// ---- bad settings and outputs -------------------------------------------------------------------------

TEST(SimScenario, NavigationDataNotCoveringTheScenarioIsAnErrorNamingFileAndSpans) {
  const std::string other = std::string(CANYON_DATA_DIR) + "/gsdc-excerpts/rinex/nav/brdc1180.21n";  // 2021-04-28
  sim::ScenarioSettings s = sim::scenario_preset("open-sky", other, 1);
  s.duration_s = 5;
  try {
    (void)sim::simulate(s);
    FAIL() << "simulated a scenario the ephemerides do not cover";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("do not cover the scenario time"), std::string::npos) << m;
    EXPECT_NE(m.find(other + ": ephemerides from 2021-"), std::string::npos) << m;
    EXPECT_NE(m.find("2024-06-24T08:20:00 GPST to 2024-06-24T08:20:05 GPST"), std::string::npos) << m;
  }
}

TEST(SimScenario, NonFiniteOrNegativeDurationIsRefused) {
  for (double d : {-5.0, 0.0, std::nan(""), HUGE_VAL}) {
    sim::ScenarioSettings s = sim::scenario_preset("open-sky", kNav, 1);
    s.duration_s = d;
    EXPECT_THROW((void)sim::simulate(s), Error) << d;
  }
}

TEST(SimScenario, OutputsFollowASymbolicLinkAndLeaveNoTemporary) {
  sim::ScenarioSettings s = sim::scenario_preset("open-sky", kNav, 3);
  s.duration_s = 3;
  const fs::path d = temp_dir("outputs_link");
  fs::create_directories(d / "real");
  fs::create_directories(d / "out");
  fs::create_symlink("../real/truth_target.csv", d / "out" / "truth.csv");
  sim::write_outputs(sim::simulate(s), (d / "out").string());
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "out" / "truth.csv")));
  EXPECT_EQ(slurp(d / "real" / "truth_target.csv").rfind("gps_time_s,lat_deg", 0), 0u);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d / "out")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::vector<std::string> expected = sim::output_file_names(s);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(names, expected);
  EXPECT_THROW(sim::write_outputs(sim::simulate(s), (d / "out" / "gnss_log.txt").string()), Error);
}

// ---- replay: the real walk of data/walk-imu-rtk with simulated GNSS ---------------------------------

namespace {

const std::string kWalkDir = std::string(CANYON_DATA_DIR) + "/walk-imu-rtk/";

struct Replayed {
  io::ImuReadResult imu;
  io::TruthTrack traj;
  sim::ReplayResult r;
};
const Replayed& replayed_open_sky() {
  static const Replayed x = [] {
    Replayed v;
    v.imu = io::read_walk_imu_csv(kWalkDir + "imu_1730.csv");
    v.traj = sim::read_trajectory(kWalkDir + "gnss_1730_sf.pos");
    sim::ReplaySettings rs;
    rs.scenario = sim::scenario_preset("open-sky", kNav, 5);
    v.r = sim::simulate_replay(rs, v.imu.log, v.traj);
    return v;
  }();
  return x;
}

/// The last time (trajectory clock, 0.1 s grid) at which `moving(t)` holds, within the trajectory.
template <class F>
double last_time(const io::TruthTrack& traj, F&& moving) {
  const double len = traj.points.back().time - traj.points.front().time;
  for (double t = len; t >= 0.0; t -= 0.1)
    if (moving(traj.points.front().time + t)) return t;
  return NAN;
}

}  // namespace

TEST(SimReplay, PseudorangesAreTheModelAlongThePlacedTrajectory) {
  const Replayed& v = replayed_open_sky();
  const sim::ReplayResult& r = v.r;
  ASSERT_GT(r.sim.epochs.size(), 100u);  // ~120 s of overlap at 1 Hz
  std::size_t n = 0;
  double worst = 0.0;
  for (const sim::SimEpoch& e : r.sim.epochs)
    for (const sim::SimSignal& sg : e.signals) {
      // eq. (3): geometric range (with Sagnac) + receiver clock - satellite clock + iono + tropo + NLOS + multipath + noise
      const double model = sg.range_m + e.clock_bias_s * gnss::kSpeedOfLight_mps - sg.satellite_clock_m + sg.iono_m +
                           sg.tropo_m + sg.nlos_delay_m + sg.multipath_m + sg.noise_m;
      worst = std::max(worst, std::fabs(sg.pseudorange_m - model));
      ++n;
    }
  EXPECT_GT(n, 1000u);
  EXPECT_LT(worst, 1e-6);
  // The epochs follow the trajectory's shape: consecutive epoch spacing equals the trajectory's over the
  // same second (placement is a rotation + translation; 1 mm covers the ENU frames' curvature over 20 m).
  for (std::size_t k = 1; k < r.sim.epochs.size(); ++k) {
    const gnss::GpsTime ta = r.trajectory_start + static_cast<double>(k - 1), tb = ta + 1.0;
    const double d_traj = (sim::detail::trajectory_position(v.traj, tb) - sim::detail::trajectory_position(v.traj, ta)).norm();
    const double d_sim = (r.sim.epochs[k].position_ecef_m - r.sim.epochs[k - 1].position_ecef_m).norm();
    ASSERT_NEAR(d_sim, d_traj, 1e-3) << "epoch " << k;
  }
  std::printf("replay: %zu epochs, %zu signals, path %.1f m, offset %.3f s (correlation %.2f)\n", r.sim.epochs.size(), n,
              r.path_length_m, r.alignment.offset_s, r.alignment.correlation);
}

TEST(SimReplay, OpenSkySinglePointPositioningLandsOnTheTrajectory) {
  const io::RinexNavData nav = io::read_rinex_nav(kNav);
  const SppStats st = single_point_errors(replayed_open_sky().r.sim, nav, 10.0, 0.0);
  std::printf("replay open sky SPP: %d epochs, horizontal RMS %.2f m, predicted %.2f m, max %.2f m\n", st.epochs, st.rms_h_m,
              st.predicted_h_m, st.max_h_m);
  EXPECT_EQ(st.skipped, 0);
  // As the open-sky scenario (same noise model): the empirical RMS within 0.6-1.6 of the formal one
  // (correlated multipath, ~120 s), and phone-grade open-sky SPP is 1-3 m horizontally.
  EXPECT_GT(st.rms_h_m / st.predicted_h_m, 0.6);
  EXPECT_LT(st.rms_h_m / st.predicted_h_m, 1.6);
  EXPECT_LT(st.rms_h_m, 3.0);
  EXPECT_LT(st.worst_clock_m, 15.0);
}

TEST(SimReplay, MotionEnergyOffsetPutsTheWalksFinalStopAtTheSameTimeInBoth) {
  const Replayed& v = replayed_open_sky();
  const sim::ImuAlignment energy = sim::estimate_imu_offset(v.imu.log.accel_mps2, v.traj);
  ASSERT_TRUE(energy.estimated);
  EXPECT_EQ(energy.method, "motion energy vs speed");
  EXPECT_GT(energy.correlation, 0.5);
  // An edge, not a correlation: the walk ends with 18 s standing still. The last moment the RTK track
  // moves (> 0.3 m over 1 s) and the last moment the accelerometer moves (std of |a| > 0.3 m/s^2 over
  // 1 s; standing still it is 0.01, walking 0.5-1.5) agree at the estimated offset. Both use 1 s
  // windows, which blur each edge by up to 0.5 s: the tolerance.
  const pdr::ImuSeries& A = v.imu.log.accel_mps2;
  const double offset = energy.offset_s;
  auto imu_moving = [&](const gnss::GpsTime& t) {
    double s1 = 0, s2 = 0;
    int n = 0;
    for (std::size_t i = 0; i < A.size(); ++i)
      if (std::fabs((A.time(i) + offset) - t) <= 0.5) {
        const double m = A.value[i].norm();
        s1 += m, s2 += m * m, ++n;
      }
    return n > 3 && std::sqrt(std::max(0.0, s2 / n - (s1 / n) * (s1 / n))) > 0.3;
  };
  auto rtk_moving = [&](const gnss::GpsTime& t) {
    return (sim::detail::trajectory_position(v.traj, t + 0.5) - sim::detail::trajectory_position(v.traj, t - 0.5)).norm() > 0.3;
  };
  const double stop_rtk = last_time(v.traj, rtk_moving), stop_imu = last_time(v.traj, imu_moving);
  std::printf("replay: walk stops %.1f s after the first RTK point in the RTK track, %.1f s in the IMU at the offset\n",
              stop_rtk, stop_imu);
  EXPECT_NEAR(stop_imu, stop_rtk, 0.5);
  // Shifting the recording's clock by a known amount shifts the estimate by the same amount (0.1 s grid).
  pdr::ImuSeries shifted = A;
  shifted.origin = shifted.origin + 1234.56;
  const sim::ImuAlignment b = sim::estimate_imu_offset(shifted, v.traj);
  EXPECT_NEAR(b.offset_s, offset - 1234.56, 0.1 + 1e-6);
}

namespace {
/// Per-second PDR displacement against the trajectory's at a given IMU offset: the residual of the
/// best fit truth ≈ s·R(ψ)·pdr (one complex factor over the walk) and that s.
struct PdrFit {
  double scale = NAN, residual_m2 = NAN;
};
PdrFit pdr_fit_at(const Replayed& v, const pdr::PdrTrack& track, double offset_s) {
  const gnss::GpsTime t0 = v.traj.points.front().time;
  const double len = v.traj.points.back().time - t0;
  std::complex<double> num = 0.0, zz = 0.0;
  std::vector<std::pair<std::complex<double>, std::complex<double>>> pairs;
  const Eigen::Vector3d ref = v.traj.points.front().ecef_m;
  auto enu = [&](const gnss::GpsTime& t) { return gnss::ecef_to_enu(sim::detail::trajectory_position(v.traj, t), ref); };
  for (double t = 1.0; t <= len; t += 1.0) {
    // IMU time = trajectory time - offset
    const pdr::Displacement d = track.displacement(t0 + (t - 1.0 - offset_s), t0 + (t - offset_s));
    const Eigen::Vector3d dt = enu(t0 + t) - enu(t0 + (t - 1.0));
    const std::complex<double> p(d.delta_m.x(), d.delta_m.y()), q(dt.x(), dt.y());
    num += std::conj(p) * q, zz += std::norm(p);
    pairs.emplace_back(p, q);
  }
  PdrFit f;
  const std::complex<double> a = num / zz;
  f.scale = std::abs(a);
  f.residual_m2 = 0.0;
  for (const auto& [p, q] : pairs) f.residual_m2 += std::norm(q - a * p);
  return f;
}
}  // namespace

TEST(SimReplay, TurnsOffsetMakesTheStepsFollowTheCourse) {
  // The replay aligns the recording by its turns (yaw rate vs course rate). Checked on what the
  // alignment is for and the estimator does not use: the PDR's steps (step detector, lengths, headings)
  // per second against the RTK track's displacement, fitted with one scale and one heading offset.
  const Replayed& v = replayed_open_sky();
  ASSERT_TRUE(v.r.alignment.estimated);
  EXPECT_EQ(v.r.alignment.method, "yaw rate vs course rate");
  EXPECT_GT(v.r.alignment.correlation, 0.8);
  const sim::ImuAlignment energy = sim::estimate_imu_offset(v.imu.log.accel_mps2, v.traj);
  const pdr::PdrResult pdr = pdr::PdrPipeline().run(v.imu.log);
  const PdrFit turns = pdr_fit_at(v, pdr.track, v.r.alignment.offset_s);
  const PdrFit by_energy = pdr_fit_at(v, pdr.track, energy.offset_s);
  std::printf("replay alignment: yaw rate vs course rate %.3f s (correlation %.2f), motion energy vs speed %.3f s "
              "(correlation %.2f): %.1f s apart\n",
              v.r.alignment.offset_s, v.r.alignment.correlation, energy.offset_s, energy.correlation,
              v.r.alignment.offset_s - energy.offset_s);
  std::printf("replay alignment: PDR per second vs RTK, one scale and offset fitted: at the turns' offset scale %.3f, "
              "residual %.1f m^2; at the energy offset scale %.3f, residual %.1f m^2\n",
              turns.scale, turns.residual_m2, by_energy.scale, by_energy.residual_m2);
  EXPECT_LT(turns.residual_m2, 0.5 * by_energy.residual_m2);
  EXPECT_GT(turns.scale, 0.85);
  // Shifting the recording's clock by a known amount shifts the estimate by the same amount.
  pdr::ImuSeries a = v.imu.log.accel_mps2, g = v.imu.log.gyro_radps;
  a.origin = a.origin + 1234.56, g.origin = g.origin + 1234.56;
  EXPECT_NEAR(sim::estimate_imu_offset_from_turns(a, g, v.traj).offset_s, v.r.alignment.offset_s - 1234.56, 0.1 + 1e-6);
}

TEST(SimReplay, TurnsOffsetRecoversAKnownLagWithTheHeadingConvention) {
  // A synthetic walk at 1.2 m/s on a 4 Hz trajectory: every 24 s a right turn (clockwise, the heading
  // grows) of 90 deg over 2 s and a left turn of 90 deg over 3 s. The device is held level (specific
  // force +z, up) and turns with the walker, so its gyroscope z is minus the course rate
  // (counter-clockwise positive); 100 Hz, with step-like accelerations; trajectory time = IMU time +
  // 37.3 s. Taking the gyroscope's sign the other way would correlate the left turns with the right.
  const double offset_s = 37.3;
  auto course_rate = [](double t) {  // rad/s, clockwise
    const double u = std::fmod(t, 24.0);
    if (u >= 5.0 && u < 7.0) return 0.25 * gnss::kPi;
    if (u >= 17.0 && u < 20.0) return -gnss::kPi / 6.0;
    return 0.0;
  };
  const Eigen::Vector3d ref = gnss::geodetic_to_ecef({0.6, 2.0, 30.0});
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2300, 1000.0);
  io::TruthTrack traj;
  double e = 0.0, n = 0.0, c = 0.3;
  for (int k = 0; k <= 4 * 130; ++k) {
    const double t = 0.25 * k;
    traj.points.push_back(sim::truth_point(t0 + t, gnss::enu_to_ecef(Eigen::Vector3d(e, n, 0.0), ref)));
    for (int s = 0; s < 25; ++s) {  // 0.01 s steps to the next point
      c += course_rate(t + 0.01 * s) * 0.01;
      e += 1.2 * std::sin(c) * 0.01, n += 1.2 * std::cos(c) * 0.01;
    }
  }
  pdr::ImuSeries acc, gyr;
  acc.origin = gyr.origin = t0;
  for (int i = 0; i < 100 * 80; ++i) {  // IMU times 0-80 s: trajectory times 37.3-117.3 s after t0
    const double t = 0.01 * i;
    acc.push_back(t, Eigen::Vector3d(0.3 * std::sin(12.0 * t), 0.0, 9.81 + 0.5 * std::sin(12.6 * t)));
    gyr.push_back(t, Eigen::Vector3d(0.0, 0.0, -course_rate(t + offset_s)));
  }
  const sim::ImuAlignment al = sim::estimate_imu_offset_from_turns(acc, gyr, traj);
  std::printf("synthetic turns: offset %.3f s (true %.3f s), correlation %.3f\n", al.offset_s, offset_s, al.correlation);
  EXPECT_NEAR(al.offset_s, offset_s, 0.1 + 1e-6);
  EXPECT_GT(al.correlation, 0.9);
  // a walk without turns has nothing to align
  pdr::ImuSeries still = gyr;
  for (auto& w : still.value) w.setZero();
  EXPECT_THROW(sim::estimate_imu_offset_from_turns(acc, still, traj), Error);
}

TEST(SimReplay, LogCarriesTheRecordingsImuValuesUnchanged) {
  const Replayed& v = replayed_open_sky();
  const fs::path d = temp_dir("replay_log");
  sim::write_replay_outputs(v.r, d.string());
  const io::AndroidLog a = io::read_android_gnss_log((d / "gnss_log.txt").string());
  const pdr::ImuSeries& A0 = v.imu.log.accel_mps2;
  const pdr::ImuSeries& G0 = v.imu.log.gyro_radps;
  const pdr::ImuSeries& A = a.imu.accel_mps2;
  const pdr::ImuSeries& G = a.imu.gyro_radps;
  ASSERT_EQ(A.size(), A0.size());
  ASSERT_EQ(G.size(), G0.size());
  EXPECT_TRUE(a.imu.mag_ut.empty());  // the recording has no magnetometer
  EXPECT_TRUE(a.imu_uncalibrated.accel_mps2.empty());
  double worst_t = 0.0;
  for (std::size_t i = 0; i < A0.size(); ++i) {
    // Bit for bit: the values the recording's reader gives (m/s^2, rad/s), written in shortest round-trip form.
    ASSERT_EQ(A.value[i], A0.value[i]) << "accelerometer sample " << i;
    ASSERT_EQ(G.value[i], G0.value[i]) << "gyroscope sample " << i;
    // Time: scenario start + (recording time + offset - trajectory time of the first epoch).
    const gnss::GpsTime expect = v.r.sim.settings.start + ((A0.time(i) + v.r.alignment.offset_s) - v.r.trajectory_start);
    worst_t = std::max(worst_t, std::fabs(A.time(i) - expect));
  }
  EXPECT_LT(worst_t, 1e-6);
  // The GNSS part reads back too: every epoch, truth one row per epoch, no steps.csv (no simulated walk).
  EXPECT_EQ(a.log.size(), v.r.sim.epochs.size());
  EXPECT_EQ(io::read_truth((d / "truth.csv").string()).size(), v.r.sim.epochs.size());
  EXPECT_FALSE(fs::exists(d / "steps.csv"));
  const std::string sc = slurp(d / "scenario.txt");
  EXPECT_NE(sc.find("imu_offset_s "), std::string::npos);
  EXPECT_NE(sc.find("(estimated from yaw rate vs course rate, correlation"), std::string::npos);
}

TEST(SimReplay, RecordingAndTrajectoryThatDoNotOverlapAreRefused) {
  const Replayed& v = replayed_open_sky();
  sim::ReplaySettings rs;
  rs.scenario = sim::scenario_preset("open-sky", kNav, 5);
  rs.imu_offset_s = v.r.alignment.offset_s + 1000.0;  // the IMU then starts ~15 min after the trajectory ends
  try {
    (void)sim::simulate_replay(rs, v.imu.log, v.traj);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("share less than one GNSS epoch interval"), std::string::npos) << e.what();
  }
  const fs::path d = temp_dir("replay_bad");
  {
    std::ofstream(d / "one.pos") << "%  GPST latitude(deg) longitude(deg) height(m) Q ns\n"
                                 << "2025/08/28 17:30:39.749 40.0966916 -105.1471665 1601.435 1 25\n";
  }
  EXPECT_THROW((void)sim::read_trajectory((d / "one.pos").string()), Error);
  EXPECT_THROW((void)sim::read_trajectory((d / "missing.pos").string()), Error);
}
