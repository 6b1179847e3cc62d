// SPDX-License-Identifier: MIT
/// Tests of canyon::gnss SPP (include/canyon/gnss/spp.hpp): exactness on simulated measurements
/// built from real broadcast ephemerides, outlier exclusion, statuses and one result per epoch, and
/// accuracy on the bundled static datasets and the GSDC 2021 Pixel 5 drive. The figures these tests
/// print are those of docs/results.md (rnx2rtkp side: tests/spp/compare_rnx2rtkp.sh).

#include "spp_datasets.hpp"

#include <canyon/io/csv.hpp>
#include <canyon/io/spp_csv.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace {

using namespace canyon;
using gnss::SppStatus;

// ------------------------------------------------------------------------------------------------
// Simulated epoch: exact pseudoranges / range rates from the Nagoya broadcast ephemerides for a known
// receiver state, with the same corrections the front end removes (so the solution must be exact).

struct Sim {
  gnss::ObservationLog log;
  io::RinexNavData nav;
  Eigen::Vector3d p_true;
  Eigen::Vector3d v_true{1.5, -2.0, 0.3};
  double clock_gps_m = 12345.678, isb_m[gnss::kNumSystems] = {0, 35.0, -12.0, 7.5, 0, 0, 0};
  double drift_mps = -3.21;
};

Sim make_sim(const gnss::SppSettings& s_in, int num_epochs = 1) {
  Sim sim;
  sim.nav = io::read_rinex_nav(spp_test::data_dir() + "/nagoya-septentrio-static/base.nav");
  sim.p_true = spp_test::llh_deg_to_ecef(35.13469901, 136.97757549, 104.8626);
  gnss::SppSettings s = s_in;
  s.klobuchar = sim.nav.header.gps_iono;
  const gnss::GpsTime t0 = gnss::GpsTime::from_calendar(2024, 6, 24, 8, 21, 0.0);
  for (int e = 0; e < num_epochs; ++e) {
    gnss::ObsEpoch ep;
    ep.time = t0 + e;
    sim.log.begin_epoch(ep);
    for (const gnss::SatId sat : sim.nav.ephemerides.satellites()) {
      if (!s.use_system[static_cast<int>(sat.system)]) continue;
      gnss::SignalObservation o;
      o.sat = sat;
      o.code = sat.system == gnss::System::BeiDou ? gnss::SignalCode{'2', 'I'} : gnss::SignalCode{'1', 'C'};
      o.cn0_dbhz = 45.0;
      o.pseudorange_m = 2.2e7;
      o.carrier_frequency_hz = gnss::carrier_frequency_hz(sat.system, o.code.band, 0);
      if (sat.system == gnss::System::GLONASS) {
        const auto k = sim.nav.ephemerides.glonass_channel(sat);
        if (!k) continue;
        o.glonass_channel = static_cast<std::int16_t>(*k);
        o.carrier_frequency_hz = gnss::glonass_g1_frequency_hz(*k);
      }
      // Fixed point: pseudorange -> transmission time -> modelled pseudorange.
      gnss::ObservationLog one;
      one.begin_epoch(ep);
      bool ok = true;
      for (int it = 0; it < 4 && ok; ++it) {
        one.signals.clear();
        one.epochs.back().count = 0;
        one.add(o);
        std::vector<gnss::PreparedMeasurement> m;
        gnss::prepare_epoch(one, 0, sim.nav.ephemerides, s, sim.p_true, m);
        if (m.size() != 1 || m[0].reject != gnss::MeasurementReject::None) {
          ok = false;
          break;
        }
        const gnss::PreparedMeasurement& pm = m[0];
        const double w = gnss::earth_rotation_rate(sat.system);
        const double clk = sim.clock_gps_m + sim.isb_m[static_cast<int>(sat.system)];
        o.pseudorange_m = gnss::geometric_range_m(pm.satellite.position_m, sim.p_true, w) + clk -
                          pm.satellite_clock_m + pm.iono_m + pm.tropo_m;
        const Eigen::Vector3d d = pm.satellite.position_m - sim.p_true;
        const Eigen::Vector3d u = pm.satellite.velocity_mps - sim.v_true;
        const Eigen::Vector3d& sp = pm.satellite.position_m;
        const Eigen::Vector3d& sv = pm.satellite.velocity_mps;
        const double sdot = gnss::kGpsOmegaE_radps / gnss::kSpeedOfLight_mps *
                            (sv.x() * sim.p_true.y() + sp.x() * sim.v_true.y() - sv.y() * sim.p_true.x() -
                             sp.y() * sim.v_true.x());
        o.pseudorange_rate_mps = d.normalized().dot(u) + sdot + sim.drift_mps -
                                 gnss::kSpeedOfLight_mps * pm.satellite.clock_drift_sps;
      }
      if (ok) sim.log.add(o);
    }
  }
  return sim;
}

gnss::SppSettings sim_settings() {
  gnss::SppSettings s;
  s.use_system = {true, true, true, true, false, false, false};  // the file's QZSS has 3 records only
  return s;
}

TEST(SppSimulated, RecoversPositionClocksVelocityExactly) {
  const gnss::SppSettings s0 = sim_settings();
  Sim sim = make_sim(s0);
  gnss::SppSettings s = s0;
  s.klobuchar = sim.nav.header.gps_iono;
  const auto res = gnss::solve_spp(sim.log, sim.nav.ephemerides, s);
  ASSERT_EQ(res.size(), 1u);
  const auto& r = res[0];
  ASSERT_EQ(r.status, SppStatus::Ok) << gnss::to_string(r.status);
  std::printf("simulated: %d used of %zu, GDOP %.2f, |dp| %.2e m\n", r.num_used, r.measurements.size(), r.dop.gdop,
              (r.position_ecef_m - sim.p_true).norm());
  EXPECT_GE(r.num_used, 20);
  // Exact data, the same model both ways: only the 1e-4 m convergence threshold and rounding remain.
  EXPECT_LT((r.position_ecef_m - sim.p_true).norm(), 1e-3);
  EXPECT_NEAR(r.clock_bias_m[0], sim.clock_gps_m, 1e-3);
  EXPECT_NEAR(r.clock_bias_m[1] - r.clock_bias_m[0], sim.isb_m[1], 1e-3);
  EXPECT_NEAR(r.clock_bias_m[2] - r.clock_bias_m[0], sim.isb_m[2], 1e-3);
  EXPECT_NEAR(r.clock_bias_m[3] - r.clock_bias_m[0], sim.isb_m[3], 1e-3);
  EXPECT_EQ(r.clock_bias_m[4], r.clock_bias_m[0]);  // QZSS reports the GPS clock (qzss_uses_gps_clock)
  EXPECT_TRUE(std::isnan(r.clock_bias_m[5]));          // SBAS not estimated
  EXPECT_LT(r.chi2, 1e-6);
  ASSERT_TRUE(r.has_velocity);
  // Linear model, exact rates: velocity to rounding (1e-6 m/s of 1e3 m/s satellite speeds).
  EXPECT_LT((r.velocity_ecef_mps - sim.v_true).norm(), 1e-5);
  EXPECT_NEAR(r.clock_drift_mps, sim.drift_mps, 1e-5);
  for (const auto& m : r.measurements) {
    if (!m.used) continue;
    EXPECT_LT(std::fabs(m.residual_m), 1e-3) << m.sat.to_string();
    EXPECT_GE(m.elevation_rad, s.mask.min_elevation_rad);
    EXPECT_GT(m.sigma_m, 0.0);
  }
  // DOP invariants: HDOP^2 + VDOP^2 = PDOP^2 <= GDOP^2.
  EXPECT_NEAR(r.dop.hdop * r.dop.hdop + r.dop.vdop * r.dop.vdop, r.dop.pdop * r.dop.pdop, 1e-9);
  EXPECT_LT(r.dop.pdop, r.dop.gdop);
}

TEST(SppSimulated, ExcludesAGrossPseudorangeError) {
  const gnss::SppSettings s0 = sim_settings();
  Sim sim = make_sim(s0);
  gnss::SppSettings s = s0;
  s.klobuchar = sim.nav.header.gps_iono;
  // Receiver noise only (goGPS at 45 dB-Hz: sigma 1-2 m). With the default broadcast-model terms
  // (URA + 50 % of the ionosphere, sigma 4-8 m, deliberately conservative: real geodetic data give
  // chi2/dof ~ 0.05) a 60 m error among 40 satellites would pass the test.
  s.add_model_variance = false;
  // 60 m on a GPS satellite above the mask: > 30 sigma.
  const auto clean = gnss::solve_spp(sim.log, sim.nav.ephemerides, s)[0];
  gnss::SatId victim{};
  for (const auto& m : clean.measurements)
    if (m.used && m.sat.system == gnss::System::GPS) victim = m.sat;
  for (auto& o : sim.log.signals)
    if (o.sat == victim) o.pseudorange_m += 60.0;
  const auto r = gnss::solve_spp(sim.log, sim.nav.ephemerides, s)[0];
  ASSERT_EQ(r.status, SppStatus::Ok);
  EXPECT_EQ(r.num_rejected, 1);
  for (const auto& m : r.measurements) {
    if (m.sat == victim) {
      EXPECT_EQ(m.reject, gnss::MeasurementReject::Outlier);
      EXPECT_NEAR(m.residual_m, 60.0, 1e-3);  // residual of the excluded one at the clean solution
    }
  }
  EXPECT_LT((r.position_ecef_m - sim.p_true).norm(), 1e-3);
  // Without exclusion the same epoch fails the test (status still Ok when rejection is off).
  s.reject_outliers = false;
  const auto r2 = gnss::solve_spp(sim.log, sim.nav.ephemerides, s)[0];
  EXPECT_GT(r2.chi2, gnss::chi2_quantile(r2.redundancy(), s.chi2_false_alarm));
  EXPECT_GT((r2.position_ecef_m - sim.p_true).norm(), 1.0);
}

TEST(SppSimulated, OneResultPerEpochWithStatus) {
  const gnss::SppSettings s0 = sim_settings();
  Sim sim = make_sim(s0, 2);
  gnss::SppSettings s = s0;
  s.klobuchar = sim.nav.header.gps_iono;
  // Epoch 2: empty. Epoch 3: a satellite without any ephemeris (G01 has none in base.nav? use an
  // invalid one: GPS PRN 32 is not in the file). Epoch 4: only 3 GPS satellites.
  gnss::ObservationLog log = sim.log;
  gnss::ObsEpoch e;
  e.time = log.epochs.back().time + 1.0;
  log.begin_epoch(e);
  e.time = e.time + 1.0;
  log.begin_epoch(e);
  gnss::SignalObservation o;
  o.sat = {gnss::System::GPS, 1};
  for (const auto& x : sim.nav.ephemerides.satellites()) ASSERT_NE(x, o.sat) << "test assumes no G01 record";
  o.code = {'1', 'C'};
  o.pseudorange_m = 2.1e7;
  log.add(o);
  e.time = e.time + 1.0;
  log.begin_epoch(e);
  int n = 0;
  for (const auto& x : sim.log.signals_of(0)) {
    if (x.sat.system == gnss::System::GPS && n < 3) {
      log.add(x);
      ++n;
    }
  }
  const auto res = gnss::solve_spp(log, sim.nav.ephemerides, s);
  ASSERT_EQ(res.size(), log.size());
  EXPECT_EQ(res[0].status, SppStatus::Ok);
  EXPECT_EQ(res[1].status, SppStatus::Ok);
  EXPECT_EQ(res[2].status, SppStatus::TooFewSatellites);
  EXPECT_EQ(res[3].status, SppStatus::NoEphemeris);
  EXPECT_EQ(res[4].status, SppStatus::TooFewSatellites);
  for (std::size_t i = 0; i < res.size(); ++i) EXPECT_EQ(res[i].epoch_index, i);
  EXPECT_FALSE(res[2].has_position());
  EXPECT_TRUE(std::isnan(res[4].position_ecef_m.x()));
}

TEST(SppSimulated, CsvWritersRoundTrip) {
  const gnss::SppSettings s0 = sim_settings();
  Sim sim = make_sim(s0, 2);
  gnss::SppSettings s = s0;
  s.klobuchar = sim.nav.header.gps_iono;
  gnss::ObservationLog log = sim.log;
  gnss::ObsEpoch e;
  e.time = log.epochs.back().time + 1.0;
  log.begin_epoch(e);  // an empty epoch: a row with blank position
  const auto res = gnss::solve_spp(log, sim.nav.ephemerides, s);
  const std::string dir = ::testing::TempDir();
  io::write_spp_csv(dir + "spp_epochs.csv", res);
  io::write_spp_measurements_csv(dir + "spp_meas.csv", res);
  auto csv = io::CsvReader::open(dir + "spp_epochs.csv");
  const auto cx = csv.column("x_m"), cs = csv.column("status"), cg = csv.column("clock_G_m");
  std::size_t row = 0;
  while (csv.next()) {
    ASSERT_LT(row, res.size());
    if (res[row].has_position()) {
      EXPECT_NEAR(csv.number(cx), res[row].position_ecef_m.x(), 1e-4);  // written with 4 decimals
      EXPECT_NEAR(csv.number(cg), res[row].clock_bias_m[0], 1e-4);
    } else {
      EXPECT_TRUE(std::isnan(csv.number(cx)));
    }
    EXPECT_EQ(csv.str(cs), gnss::to_string(res[row].status));
    ++row;
  }
  EXPECT_EQ(row, res.size());
  auto m = io::CsvReader::open(dir + "spp_meas.csv");
  std::size_t n = 0, expected = 0;
  for (const auto& r : res) expected += r.measurements.size();
  while (m.next()) ++n;
  EXPECT_EQ(n, expected);
}

TEST(SppSimulated, ChiSquareQuantile) {
  // Exact chi2 quantiles at alpha = 1e-3 (RTKLIB's chisqr table): Wilson-Hilferty is 3.0 % high at
  // dof 1, 1.4 % at dof 4, 0.6 % at dof 10 (a slightly more tolerant test at low redundancy).
  const double exact[] = {10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12, 27.88, 29.59};
  for (int k = 1; k <= 10; ++k) {
    const double ratio = gnss::chi2_quantile(k, 1e-3) / exact[k - 1];
    EXPECT_GE(ratio, 1.0) << k;
    EXPECT_LT(ratio, k < 4 ? 1.031 : 1.014) << k;
  }
}

// ------------------------------------------------------------------------------------------------
// Real data.

struct DatasetRun {
  spp_test::Dataset d;
  std::vector<gnss::SppEpochResult> res;
  spp_test::ErrorStats all, ok;
};

DatasetRun run_dataset(const std::string& name) {
  DatasetRun r{spp_test::load_dataset(name), {}, {}, {}};
  r.res = gnss::solve_spp(r.d.log, r.d.nav.ephemerides, spp_test::settings_for(r.d));
  r.all = spp_test::evaluate(r.d, r.res);
  r.ok = spp_test::evaluate(r.d, r.res, true);
  std::printf("%-24s epochs %zu, positions %zu (checked %zu), >=4 usable %zu; horizontal RMSE %.2f m, mean %.2f, "
              "max %.2f, 95%% %.2f; checked: RMSE %.2f, max %.2f; vertical RMSE %.2f m\n",
              name.c_str(), r.all.epochs, r.all.with_solution, r.ok.with_solution, r.all.eligible, r.all.h_rmse_m,
              r.all.h_mean_m, r.all.h_max_m, r.all.h_p95_m, r.ok.h_rmse_m, r.ok.h_max_m, r.all.v_rmse_m);
  return r;
}

/// The requirement: a position at every epoch with at least as many usable satellites as unknowns.
void expect_position_whenever_solvable(const DatasetRun& r) {
  EXPECT_EQ(r.res.size(), r.d.log.size());
  for (const auto& e : r.res) {
    if (e.num_usable >= e.num_unknowns && e.num_unknowns >= 4) {
      EXPECT_TRUE(e.has_position()) << r.d.name << " epoch " << e.epoch_index << ": " << gnss::to_string(e.status);
    }
  }
}

#if CANYON_SPP_HAVE_XZ
TEST(SppData, NagoyaSeptentrioStatic) {
  const DatasetRun r = run_dataset("nagoya-septentrio-static");
  expect_position_whenever_solvable(r);
  EXPECT_EQ(r.ok.with_solution, r.all.epochs);  // open sky, 42 satellites: every epoch passes the test
  // Geodetic receiver, open sky, GPS+GLO+GAL+BDS+QZSS: the error is dominated by the Klobuchar
  // residual (~50 % of 7-15 m slant delays, common to all satellites), which shows as a steady 2.5 m
  // north offset (rnx2rtkp: 2.52 m RMSE on the same file). 4 m allows a metre of broadcast orbit/clock
  // and weighting differences on top.
  EXPECT_LT(r.all.h_rmse_m, 4.0);
  EXPECT_LT(r.all.h_max_m, 5.0);
  // Static antenna: Doppler velocity at the cm/s level (Septentrio Doppler noise ~1 cm/s, 40 satellites).
  double v2 = 0;
  int nv = 0;
  for (const auto& e : r.res)
    if (e.has_velocity) {
      v2 += e.velocity_ecef_mps.squaredNorm();
      ++nv;
    }
  EXPECT_EQ(nv, static_cast<int>(r.res.size()));
  std::printf("  static velocity RMS %.3f m/s\n", std::sqrt(v2 / nv));
  EXPECT_LT(std::sqrt(v2 / nv), 0.05);
}

TEST(SppData, GsdcPixel5Drive) {
  const DatasetRun r = run_dataset("gsdc2021-pixel5-mtv");
  expect_position_whenever_solvable(r);
  // Phone in a car, GPS only (the bundled nav is GPS), L1 C/A, Mountain View: 4-8 satellites above
  // 15 deg and multipath; rnx2rtkp with RAIM FDE gives 18.98 m on 1922 epochs. Every solvable epoch
  // must have a position; 25 m bounds canyon's 18.4 m with margin for small model changes.
  EXPECT_GE(r.all.with_solution, r.all.eligible - 0);
  EXPECT_LT(r.all.h_rmse_m, 25.0);
  EXPECT_LT(r.ok.h_rmse_m, 20.0);
  // Doppler velocity against the SPAN speed/course (horizontal): median 0.14 m/s, 95 % 0.94 m/s
  // (the tail: accelerations between 1 Hz truth samples, course noise when stopped). Phone L1 Doppler
  // is good to ~0.1 m/s per satellite; 0.3 m/s median leaves margin.
  const io::TruthTrack truth = io::read_truth(spp_test::data_dir() + "/gsdc2021-pixel5/ground_truth.csv");
  std::vector<double> err;
  std::size_t j = 0;
  for (const auto& e : r.res) {
    if (!e.has_velocity) continue;
    while (j < truth.points.size() && truth.points[j].time < e.time - 0.01) ++j;
    if (j == truth.points.size() || std::fabs(truth.points[j].time - e.time) > 0.01) continue;
    const auto& tp = truth.points[j];
    if (!std::isfinite(tp.vel_enu_mps.x())) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(e.position_ecef_m);
    const Eigen::Vector3d v = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * e.velocity_ecef_mps;
    err.push_back(std::hypot(v.x() - tp.vel_enu_mps.x(), v.y() - tp.vel_enu_mps.y()));
  }
  ASSERT_GT(err.size(), r.res.size() * 9 / 10);
  std::sort(err.begin(), err.end());
  std::printf("  horizontal velocity error: median %.3f m/s, 95%% %.3f m/s (%zu epochs)\n", err[err.size() / 2],
              err[err.size() * 95 / 100], err.size());
  EXPECT_LT(err[err.size() / 2], 0.3);
}
#endif

TEST(SppData, GeonetStations) {
  for (const char* name : {"geonet-0759", "geonet-3040"}) {
    const DatasetRun r = run_dataset(name);
    expect_position_whenever_solvable(r);
    // Geodetic receivers (Trimble 5700), GPS only, 30 s, no C/N0 in the file: checked epochs 0.7 m
    // RMSE (rnx2rtkp 0.67/0.74 m). 1.5 m: twice that. The few GDOP > 30 epochs (5 of 120, 6-8 GPS
    // satellites above 15 deg in a 2005 constellation) reach 10 m and are reported DopTooLarge.
    EXPECT_LT(r.ok.h_rmse_m, 1.5) << name;
    EXPECT_GE(r.ok.with_solution, r.all.epochs * 9 / 10) << name;
    EXPECT_LT(r.all.h_rmse_m, 3.0) << name;
  }
}

TEST(SppData, PolyuUbloxStatic) {
  const DatasetRun r = run_dataset("polyu-ublox-static");
  expect_position_whenever_solvable(r);
  // Reference = median of RTKLIB's own SPP of the file (not surveyed); u-blox patch antenna at PolyU
  // Block Z, partly blocked sky: both solvers scatter 15-30 m around it (rnx2rtkp 16.6 m RMSE).
  EXPECT_LT(r.all.h_rmse_m, 22.0);
  EXPECT_EQ(r.all.with_solution, r.all.epochs);
}

TEST(SppData, GoogleDemoLogs) {
  // Nexus-era phones (2016), GPS only, static at the Charleston Park test site; rnx2rtkp on the same
  // measurements: 10.3 / 7.3 m RMSE on the epochs passing its chi-square test (165/223, 179/207).
  const DatasetRun a = run_dataset("google-demo-2016-06-30");
  expect_position_whenever_solvable(a);
  EXPECT_LT(a.all.h_rmse_m, 16.0);
  const DatasetRun b = run_dataset("google-demo-2016-08-22");
  expect_position_whenever_solvable(b);
  EXPECT_LT(b.all.h_rmse_m, 10.0);
}

}  // namespace
