// SPDX-License-Identifier: MIT
// Tests of the GSDC readers (device_gnss.csv 2022/2023, *_derived.csv 2021, device_imu.csv) and of
// the truth readers/writer (GSDC 2021 and 2022/2023 ground_truth.csv, canyon's plain CSV).

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/gsdc.hpp>
#include <canyon/io/truth.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include "test_data.hpp"
#include <canyon/gnss/constants.hpp>

using canyon::ParseError;
using canyon::gnss::GpsTime;
using canyon::gnss::System;
using namespace canyon::io;

namespace {
using canyon::test::kData;
using canyon::test::kMillimetre;

std::size_t count_data_lines(const std::string& path) {  // lines after the header, non-empty
  std::ifstream in(path);
  std::string l;
  std::size_t n = 0;
  std::getline(in, l);
  while (std::getline(in, l))
    if (!l.empty()) ++n;
  return n;
}

// Within each epoch, (reference - ours) must be one common value (a receiver-clock term) that is
// an integer number of nanoseconds: see android_gnss_logger_test.cpp for why.
std::size_t check_common_mode(const canyon::gnss::ObservationLog& log, const std::vector<double>& ref,
                              double* max_spread = nullptr) {
  std::size_t compared = 0;
  if (max_spread) *max_spread = 0;
  for (const auto& ep : log.epochs) {
    double first = NAN;
    for (std::size_t i = ep.first; i < ep.first + ep.count; ++i) {
      const double d = ref[i] - log.signals[i].pseudorange_m;
      if (!std::isfinite(d)) continue;
      if (!std::isfinite(first)) {
        first = d;
        const double ns = d / canyon::gnss::kSpeedOfLight_mps * 1e9;
        EXPECT_NEAR(ns, std::round(ns), kMillimetre / canyon::gnss::kSpeedOfLight_mps * 1e9);
        continue;
      }
      EXPECT_NEAR(d, first, kMillimetre) << log.signals[i].sat.to_string() << " " << log.signals[i].code.to_string();
      if (max_spread) *max_spread = std::max(*max_spread, std::fabs(d - first));
      ++compared;
    }
  }
  return compared;
}
}  // namespace

TEST(Gsdc, DeviceGnss2022ExactFieldsAndGoogleStates) {
  const std::string path = kData + "/gsdc-excerpts/google_decimeter_2022/device_gnss.csv";
  canyon::io::AndroidLogOptions o;
  o.max_sv_time_uncertainty_ns = INFINITY;
  const GsdcDeviceGnss g = read_gsdc_device_gnss(path, o);
  EXPECT_EQ(g.rows, count_data_lines(path));  // 234 (SOURCE.txt: 234 rows / 6 epochs)
  EXPECT_EQ(g.rows, 234u);
  EXPECT_EQ(g.log.size(), 6u);
  EXPECT_EQ(g.epochs_with_approximate_time, 0u);
  EXPECT_EQ(g.pseudoranges_from_google, 0u);
  EXPECT_EQ(g.skipped_unknown_signal_type, 0u);
  EXPECT_EQ(g.signal_from_raw_fields, 80u);  // rows with a blank SignalType (e.g. QZSS, ConstellationType 4)
  EXPECT_EQ(g.sat.size(), g.log.signals.size());
  EXPECT_EQ(g.log.signals.size(), 234u);
  // First row: G02 ... SvPositionXEcefMeters -2600140.390513786, RawPseudorangeMeters 21431744.012356177
  const auto& s0 = g.log.signals[0];
  EXPECT_EQ(s0.sat.to_string(), "G02");
  EXPECT_EQ(s0.code.to_string(), "1C");
  EXPECT_DOUBLE_EQ(g.sat[0].sv_position_ecef_m.x(), -2600140.390513786);
  EXPECT_DOUBLE_EQ(g.sat[0].raw_pseudorange_m, 21431744.012356177);
  EXPECT_TRUE(g.wls_position_ecef_m[0].allFinite());
  // Signal types as listed in the file (BeiDou B1I is a 2I signal).
  std::size_t bds = 0;
  for (const auto& s : g.log.signals)
    if (s.sat.system == System::BeiDou) {
      EXPECT_EQ(s.code.to_string(), "2I");
      ++bds;
    }
  EXPECT_GT(bds, 0u);
  // Pseudoranges from the raw fields vs Google's RawPseudorangeMeters: common mode per epoch only.
  std::vector<double> ref;
  for (const auto& s : g.sat) ref.push_back(s.raw_pseudorange_m);
  double spread = 0;
  const std::size_t n = check_common_mode(g.log, ref, &spread);
  EXPECT_EQ(n, 148u);  // 154 rows with RawPseudorangeMeters, minus one reference per epoch
  std::printf("[ info ] GSDC 2022 device_gnss: %zu between-satellite differences vs RawPseudorangeMeters, max spread %.3g m\n",
              n, spread);
}

TEST(Gsdc, DeviceGnss2023FloatFullBiasFallsBackToGooglePseudoranges) {
  const std::string dir = kData + "/gsdc-excerpts/google_decimeter_2023/2023-09-07-18-59-us-ca/pixel7pro";
  const GsdcDeviceGnss g = read_gsdc_device_gnss(dir + "/device_gnss.csv");
  EXPECT_EQ(g.rows, 180u);
  EXPECT_EQ(g.epochs_with_approximate_time, g.log.size());  // FullBiasNanos "-1.37814834837619E+018"
  EXPECT_GT(g.pseudoranges_from_google, 100u);
  for (std::size_t i = 0; i < g.log.signals.size(); ++i) {
    if (std::isfinite(g.log.signals[i].pseudorange_m)) {
      EXPECT_EQ(g.log.signals[i].pseudorange_m, g.sat[i].raw_pseudorange_m);
    }
  }
  // 2023 names carry the code: "GPS_L5_Q" -> 5Q, "GAL_E1_C_P" -> 1C.
  std::size_t l5q = 0;
  for (const auto& s : g.log.signals)
    if (s.sat.system == System::GPS && s.code.to_string() == "5Q") ++l5q;
  EXPECT_EQ(l5q, 40u);
  // Epoch times agree with the exact ones from gnss_log.txt to the ~10 us the float print allows.
  const AndroidLog a = read_android_gnss_log(dir + "/gnss_log.txt");
  ASSERT_EQ(a.log.size(), g.log.size());
  for (std::size_t e = 0; e < g.log.size(); ++e) EXPECT_NEAR(g.log.epochs[e].time - a.log.epochs[e].time, 0.0, 1e-5);
}

// GSDC 2021: the Pixel4 GnssLog excerpt holds one epoch (GPS ms 1273529463442.43); the derived
// excerpt starts at millisSinceGpsEpoch 1273529464442. GSDC 2021's derived files are known to be
// stamped one epoch late relative to the raw log (Kaggle GSDC 2021 discussion); the test checks it:
// our pseudoranges of the log epoch agree with rawPrM of the first derived epoch up to the per-epoch
// receiver-clock term, to the millimetre.
TEST(Gsdc, Derived2021AgainstGnssLogOneEpochLate) {
  const GsdcDerived d = read_gsdc2021_derived(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_derived.csv");
  EXPECT_EQ(d.rows.size(), count_data_lines(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_derived.csv"));
  EXPECT_EQ(d.rows.size(), 198u);
  EXPECT_EQ(d.skipped_unknown_signal, 0u);
  // "2020-05-14-US-MTV-1,Pixel4,1273529464442,3,24,GLO_G1,...,-25399008.471,...,23794983.727,..."
  EXPECT_EQ(d.rows[0].sat.to_string(), "R24");
  EXPECT_DOUBLE_EQ(d.rows[0].state.sv_position_ecef_m.x(), -25399008.471);
  EXPECT_DOUBLE_EQ(d.rows[0].state.raw_pseudorange_m, 23794983.727);
  EXPECT_EQ(d.rows[0].time, GpsTime::from_gps_nanos(1273529464442LL * 1000000));

  AndroidLogOptions o;
  o.skip_malformed_rows = true;  // line 88, a corrupt Fix row
  o.max_sv_time_uncertainty_ns = INFINITY;
  const AndroidLog a = read_android_gnss_log(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_GnssLog.txt", o);
  ASSERT_EQ(a.log.size(), 1u);
  const GpsTime first_derived = d.rows[0].time;
  EXPECT_NEAR(first_derived - a.log.epochs[0].time, 1.0, 1e-3);  // one epoch later
  std::vector<double> ref(a.log.signals.size(), NAN);
  std::size_t matched = 0;
  for (std::size_t i = 0; i < a.log.signals.size(); ++i)
    for (const auto& r : d.rows)
      if (r.time == first_derived && r.sat == a.log.signals[i].sat && r.code.band == a.log.signals[i].code.band) {
        ref[i] = r.state.raw_pseudorange_m;
        ++matched;
      }
  EXPECT_GT(matched, 15u);
  // rawPrM is printed with 3 decimals: allow half a millimetre of rounding on each side.
  std::size_t n = 0;
  double first = NAN, spread = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double dd = ref[i] - a.log.signals[i].pseudorange_m;
    if (!std::isfinite(dd)) continue;
    if (!std::isfinite(first)) {
      first = dd;
      continue;
    }
    EXPECT_NEAR(dd, first, kMillimetre) << a.log.signals[i].sat.to_string();
    spread = std::max(spread, std::fabs(dd - first));
    ++n;
  }
  EXPECT_GT(n, 10u);
  std::printf("[ info ] GSDC 2021 derived: %zu between-satellite rawPrM differences, max spread %.3g m; common term %.4f m\n",
              n, spread, first);
}

// device_imu.csv: tests/pdr/readers_test.cpp (io/imu_csv.hpp).

TEST(Truth, Gsdc2021Pixel5GroundTruth) {
  const std::string path = kData + "/gsdc2021-pixel5/ground_truth.csv";
  const TruthTrack t = read_truth(path);
  EXPECT_EQ(t.format, "gsdc2021");
  EXPECT_EQ(t.size(), count_data_lines(path));
  EXPECT_EQ(t.size(), 1985u);
  EXPECT_TRUE(t.is_sorted());
  // "2021-04-28-US-MTV-1,Pixel5,1303683562430,37.3958422483,-122.1029571933,58.31,..."
  EXPECT_EQ(t.points[0].time, GpsTime::from_gps_nanos(1303683562430LL * 1000000));
  EXPECT_DOUBLE_EQ(t.points[0].lat_deg, 37.3958422483);
  EXPECT_DOUBLE_EQ(t.points[0].height_m, 58.31);
  // ECEF from WGS-84: |r| within the Earth's radius range and consistent with the latitude.
  EXPECT_NEAR(t.points[0].ecef_m.norm(), 6370e3, 10e3);
  EXPECT_NEAR(std::atan2(t.points[0].ecef_m.y(), t.points[0].ecef_m.x()) * 180 / M_PI, -122.1029571933, 1e-9);
  // Interpolation: exact at a point, half-way between two, none outside or across a gap.
  const auto& a = t.points[100];
  const auto& b = t.points[101];
  EXPECT_EQ(t.interpolate(a.time)->ecef_m, a.ecef_m);
  const auto mid = t.interpolate(a.time + 0.5 * (b.time - a.time));
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR((mid->ecef_m - 0.5 * (a.ecef_m + b.ecef_m)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(t.interpolate(t.points.front().time - 1.0).has_value());
  EXPECT_FALSE(t.interpolate(a.time + 0.5, /*max_gap_s=*/0.5).has_value());
}

TEST(Truth, Gsdc2022And2023GroundTruthAndBlankAltitude) {
  const TruthTrack t = read_truth(kData + "/gsdc-excerpts/google_decimeter_2022/ground_truth.csv");
  EXPECT_EQ(t.format, "gsdc2022");
  EXPECT_EQ(t.size(), count_data_lines(kData + "/gsdc-excerpts/google_decimeter_2022/ground_truth.csv"));
  // "Fix,GT,37.395817,-122.102916,-4.488,0.0014129388,0.1,118.020386,1619735725999"
  EXPECT_EQ(t.points[0].time, GpsTime::from_unix_ms(1619735725999));
  EXPECT_DOUBLE_EQ(t.points[0].height_m, -4.488);
  EXPECT_NEAR(t.points[0].vel_enu_mps.head<2>().norm(), 0.0014129388, 1e-12);
  const TruthTrack n = read_truth(kData + "/gsdc-excerpts/google_decimeter_2022/alt_nan_ground_truth.csv");
  ASSERT_FALSE(n.empty());
  EXPECT_TRUE(std::isnan(n.points[0].height_m));
  EXPECT_TRUE(std::isnan(n.points[0].ecef_m.x()));
  const TruthTrack p = read_truth(kData + "/gsdc-excerpts/google_decimeter_2023/2023-09-07-18-59-us-ca/pixel7pro/ground_truth.csv");
  EXPECT_EQ(p.format, "gsdc2022");
  EXPECT_GT(p.size(), 0u);
}

TEST(Truth, CanyonCsvRoundTripAndErrors) {
  TruthTrack t;
  TruthPoint a;
  a.time = GpsTime::from_seconds(1303683562, 0.430000001);
  a.lat_deg = 37.3958422483;
  a.lon_deg = -122.1029571933;
  a.height_m = 58.31;
  a.vel_enu_mps = Eigen::Vector3d(1.5, -0.25, NAN);
  t.points.push_back(a);
  const std::string path = ::testing::TempDir() + "/truth.csv";
  write_canyon_truth(path, t);
  const TruthTrack r = read_truth(path);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r.format, "canyon");
  EXPECT_EQ(r.points[0].time.whole_s(), 1303683562);
  EXPECT_NEAR(r.points[0].time.frac_s(), 0.430000001, 1e-12);  // nanosecond text, exact
  EXPECT_NEAR(r.points[0].lat_deg, a.lat_deg, 1e-10);
  EXPECT_DOUBLE_EQ(r.points[0].vel_enu_mps.x(), 1.5);
  EXPECT_TRUE(std::isnan(r.points[0].vel_enu_mps.z()));
  // Bad latitude and unknown format.
  const std::string bad = ::testing::TempDir() + "/bad_truth.csv";
  {
    std::ofstream f(bad);
    f << "gps_time_s,lat_deg,lon_deg,height_m\n1.0,37.0,-122.0,10\n2.0,97.0,-122.0,10\n";
  }
  try {
    read_truth(bad);
    ADD_FAILURE() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "lat_deg");
  }
  {
    std::ofstream f(bad);
    f << "a,b\n1,2\n";
  }
  EXPECT_THROW(read_truth(bad), ParseError);
  // Week/TOW time and ECEF position variant: geodetic computed from ECEF.
  {
    const Eigen::Vector3d x = canyon::gnss::geodetic_to_ecef({37.4 * M_PI / 180, -122.1 * M_PI / 180, 30.0});
    std::ofstream f(bad);
    f.precision(12);
    f << "gps_week,tow_s,ecef_x_m,ecef_y_m,ecef_z_m\n2155,345600.5," << x.x() << "," << x.y() << "," << x.z() << "\n";
  }
  const TruthTrack e = read_truth(bad);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e.points[0].time, GpsTime::from_week_tow(2155, 345600.5));
  EXPECT_NEAR(e.points[0].lat_deg, 37.4, 1e-9);
  EXPECT_NEAR(e.points[0].height_m, 30.0, 1e-4);
}
