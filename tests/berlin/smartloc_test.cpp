// SPDX-License-Identifier: MIT
// Tests of the smartLoc reader (io/smartloc.hpp: pseudorange3/odom3 input, point3 truth through
// io/truth.hpp) on hand-written text, good and bad, and on the bundled Berlin Potsdamer Platz drive
// (data/smartloc-berlin/, decompressed at configure time).

#include <canyon/gnss/satellite_state.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/prepare.hpp>

#include "compiled_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using canyon::ParseError;
using canyon::gnss::System;
using namespace canyon::io;

namespace {

const std::string kXz = CANYON_BERLIN_XZ_DIR;

// Two epochs, a GPS and a GLONASS satellite each, odometry between them (values from the Berlin file).
const char* kGood =
    "odom3 0 5.85 0 0 0 0 -0.0059341194567807 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06                 \n"
    "pseudorange3 0 19949087.65382 25 14567933.924248 2809850.9686675 21875628.068424 12 1 85.146780644512 49   \n"
    "pseudorange3 0 19713469.019098 64 18145814.939546 11532054.185286 13684003.65378 320 4 58.149927708824 40\n"
    "\n"
    "# a comment\n"
    "pseudorange3 0.29999995231628 19949074.963026 25 14567581.388939 2810614.9299597 21875770.037672 12 1 85.147100792504 49\r\n"
    "odom3 0.29999995231628 6.0777777777778 0 0 0 0 -0.016929693744345 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n";

std::string good_line(const std::string& t = "0.5") {
  return "pseudorange3 " + t + " 22751144.6 121 -5941116.75 -9510788.70 22950281.25 302 4 17.77 28\n";
}

/// The ParseError of parsing `text` (fails the test if none is thrown).
ParseError parse_error(const std::string& text) {
  try {
    parse_smartloc_input("in.txt", text);
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError for: " << text;
  return ParseError("", 0, "", "");
}

}  // namespace

TEST(SmartLocReader, ReadsEpochsSatellitesAndOdometry) {
  const SmartLocInput in = parse_smartloc_input("in.txt", kGood);
  ASSERT_EQ(in.epochs.size(), 2u);
  ASSERT_EQ(in.pseudoranges.size(), 3u);
  ASSERT_EQ(in.odometry.size(), 2u);
  EXPECT_EQ(in.epochs[0].count, 2u);
  EXPECT_EQ(in.epochs[1].first, 2u);
  EXPECT_EQ(in.epochs[1].count, 1u);
  EXPECT_EQ(in.epochs[1].line, 6u);
  EXPECT_DOUBLE_EQ(in.epochs[1].time.to_seconds_double(), 0.29999995231628);
  const SmartLocPseudorange& g = in.pseudoranges[1];
  EXPECT_EQ(g.sat.system, System::GLONASS);
  EXPECT_EQ(g.sat.prn, 20);  // 320: GLONASS slot 20
  EXPECT_EQ(in.pseudoranges[0].sat.system, System::GPS);
  EXPECT_EQ(in.pseudoranges[0].sat.prn, 12);
  // The RTKLIB re-processed variant numbers GLONASS as RTKLIB does: 52 = R20.
  const SmartLocInput r = parse_smartloc_input(
      "rtk.txt", "pseudorange3 0 19713469.0 64 18145814.9 11532054.1 13684003.6 52 4 58.1 40\n");
  EXPECT_EQ(r.pseudoranges[0].sat.prn, 20);
  EXPECT_DOUBLE_EQ(g.pseudorange_m, 19713469.019098);
  EXPECT_DOUBLE_EQ(g.variance_m2, 64.0);
  EXPECT_DOUBLE_EQ(g.satellite_ecef_m.y(), 11532054.185286);
  EXPECT_DOUBLE_EQ(g.elevation_deg, 58.149927708824);
  EXPECT_DOUBLE_EQ(g.cn0_dbhz, 40.0);
  EXPECT_EQ(g.line, 3u);
  EXPECT_DOUBLE_EQ(in.odometry[1].velocity_mps.x(), 6.0777777777778);
  EXPECT_DOUBLE_EQ(in.odometry[1].turn_rate_radps.z(), -0.016929693744345);
  EXPECT_DOUBLE_EQ(in.odometry[1].variances[5], 4e-06);
}

TEST(SmartLocReader, OdometryTimeWithoutPseudorangesIsAnEpochWithoutGnss) {
  // A total GNSS outage: the odometry (and the truth) go on, the pseudoranges stop. The epoch is kept
  // (reported with a status by every method), not left out of the evaluation.
  const SmartLocInput in = parse_smartloc_input(
      "in.txt", std::string(kGood) + "odom3 0.5 6.2 0 0 0 0 -0.01 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n");
  ASSERT_EQ(in.epochs.size(), 3u);
  EXPECT_EQ(in.epochs[2].count, 0u);
  EXPECT_EQ(in.epochs[2].line, 8u);
  const auto prepared = prepare_smartloc_epochs(in, canyon::gnss::SppSettings{});
  ASSERT_EQ(prepared.size(), 3u);
  EXPECT_EQ(prepared[2].status, canyon::gnss::SppStatus::TooFewSatellites);
  EXPECT_TRUE(prepared[2].measurements.empty());
}

TEST(SmartLocReader, BadInputNamesFileLineAndField) {
  struct Case {
    std::string text;
    std::size_t line;
    const char* field;
  };
  const Case cases[] = {
      {good_line() + "pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 302 4 17.77\n", 2, ""},  // 10 fields
      {good_line() + "pseudorange3 0.6 2.2e7x 121 -5941116.75 -9510788.70 22950281.25 302 4 17.77 28\n", 2, "pseudorange"},
      {"pseudorange3 0.6 2.2e7 0 -5941116.75 -9510788.70 22950281.25 302 4 17.77 28\n", 1, "variance"},
      {"pseudorange3 0.6 2.2e7 nan -5941116.75 -9510788.70 22950281.25 302 4 17.77 28\n", 1, "variance"},
      {"pseudorange3 0.6 2.2e7 121 -5941.75 -9510.70 22950.25 302 4 17.77 28\n", 1, "satellite x"},
      {"pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 302 3 17.77 28\n", 1, "system"},
      {"pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 340 4 17.77 28\n", 1, "satellite id"},
      {"pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 3.5 4 17.77 28\n", 1, "satellite id"},
      {"pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 302 4 97 28\n", 1, "elevation"},
      {"pseudorange3 0.6 2.2e7 121 -5941116.75 -9510788.70 22950281.25 302 4 17.77 -3\n", 1, "cn0"},
      {"pseudorange3 -1 2.2e7 121 -5941116.75 -9510788.70 22950281.25 302 4 17.77 28\n", 1, "time"},
      {good_line("1.0") + good_line("0.5"), 2, "time"},  // time goes backwards
      {"odom3 1.0 6.1 0 0 0 0 -0.01 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n"
       "odom3 0.5 6.1 0 0 0 0 -0.01 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n", 2, "time"},
      {good_line() + "odom3 0.5 6.1 0 0 0 0 -0.01 0.0025 0.0009 0.0009 4e-06 4e-06\n", 2, ""},
      {good_line() + "odom3 0.5 6.1 0 0 0 0 -0.01 0.0025 0.0009 0.0009 4e-06 4e-06 x\n", 2, "var turn rate z"},
      {good_line() + "point3 0 3785108.11 899901.49 5037234.45 0 0 0 0 0 0 0 0 0\n", 2, "type"},
      {"range3 0 1 2 3\n", 1, "type"},
  };
  for (const Case& c : cases) {
    const ParseError e = parse_error(c.text);
    EXPECT_EQ(e.file(), "in.txt") << c.text;
    EXPECT_EQ(e.line(), c.line) << c.text;
    EXPECT_EQ(e.field(), c.field) << c.text << " -> " << e.what();
  }
  // A truth line in the input file is explained.
  EXPECT_NE(std::string(parse_error(good_line() + "point3 0 1 2 3 0 0 0 0 0 0 0 0 0\n").what()).find("--truth"),
            std::string::npos);
  EXPECT_THROW(read_smartloc_input(kXz + "/no_such_file.txt"), canyon::Error);
}

TEST(SmartLocReader, TruthPointsGoodAndBad) {
  const std::string path = testing::TempDir() + "smartloc_gt.txt";
  {
    std::ofstream f(path);
    f << "point3 0 3785108.1107158 899901.49390314 5037234.4571748 0 0 0 0 0 0 0 0 0                 \n"
         "point3 0.29999995231628 3785106.686634 899901.7043552 5037235.49532 0 0 0 0 0 0 0 0 0\n";
  }
  const TruthTrack t = read_truth(path);  // recognised by its point3 records
  EXPECT_EQ(t.format, "smartloc");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.points[1].ecef_m.z(), 5037235.49532);
  EXPECT_EQ(t.points[1].line, 2u);
  // Potsdamer Platz: 52.509 N, 13.376 E.
  EXPECT_NEAR(t.points[0].lat_deg, 52.509, 0.01);
  EXPECT_NEAR(t.points[0].lon_deg, 13.376, 0.01);
  // Same time mapping as the input reader: the epoch at 0.29999995231628 s finds its truth point exactly.
  const SmartLocInput in = parse_smartloc_input("in.txt", kGood);
  const auto tp = t.interpolate(in.epochs[1].time);
  ASSERT_TRUE(tp.has_value());
  EXPECT_EQ(tp->line, 2u);

  const struct {
    const char* text;
    const char* field;
  } bad[] = {{"point3 0 3785108.1 899901.4 5037234.4 0 0 0 0 0 0 0 0\n", ""},
             {"point3 0 3785108.1 899901.4 5037234.4 0 0 0 0 0 0 0 0 0 0\n", ""},
             {"point3 0 3785108.1 8999y1.4 5037234.4 0 0 0 0 0 0 0 0 0\n", "y"},
             {"point3 0 37851.1 89991.4 50372.4 0 0 0 0 0 0 0 0 0\n", "x"},
             {"point3 x 3785108.1 899901.4 5037234.4 0 0 0 0 0 0 0 0 0\n", "time"}};
  for (const auto& b : bad) {
    try {
      parse_smartloc_truth("gt.txt", std::string("point3 0 3785108.1 899901.4 5037234.4 0 0 0 0 0 0 0 0 0\n") + b.text);
      ADD_FAILURE() << "no ParseError for " << b.text;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 2u) << b.text;
      EXPECT_EQ(e.field(), b.field) << b.text;
    }
  }
  std::remove(path.c_str());
}

#if CANYON_BERLIN_HAVE_XZ
TEST(SmartLocBerlin, BundledDriveReadsWhole) {
  // Counts from `xz -dc data/smartloc-berlin/*_Input.txt.xz | awk '{print $1}' | sort | uniq -c` and
  // the number of distinct pseudorange3 time stamps.
  const SmartLocInput in = read_smartloc_input(kXz + "/Berlin_Potsdamer_Platz_Input.txt");
  EXPECT_EQ(in.pseudoranges.size(), 20038u);
  EXPECT_EQ(in.odometry.size(), 1372u);
  EXPECT_EQ(in.epochs.size(), 1372u);
  const TruthTrack t = read_truth(kXz + "/Berlin_Potsdamer_Platz_GT.txt");
  EXPECT_EQ(t.size(), 1372u);
  ASSERT_TRUE(t.is_sorted());
  std::size_t with_truth = 0;
  for (const auto& e : in.epochs) with_truth += t.interpolate(e.time, 0.0).has_value();
  EXPECT_EQ(with_truth, in.epochs.size());  // every epoch has a truth point at its exact time stamp

  // The prepared input: one result per epoch, the methods without IMU run, the PDR ones refuse.
  canyon::methods::MethodConfig cfg;
  canyon::methods::MethodInput mi;
  mi.epochs = prepare_smartloc_epochs(in, canyon::methods::spp_settings(cfg, {}));
  ASSERT_EQ(mi.epochs.size(), in.epochs.size());
  std::size_t fixes = 0;
  for (const auto& e : mi.epochs) fixes += e.has_position();
  EXPECT_GT(fixes, in.epochs.size() * 9 / 10);
  for (auto m : {canyon::methods::Method::PDR, canyon::methods::Method::EKF_PDR, canyon::methods::Method::FGO_PDR,
                 canyon::methods::Method::FGO_PDR_CV_SMM}) {
    try {
      canyon::test::run_method(m, mi, cfg);
      ADD_FAILURE() << canyon::methods::method_name(m) << " ran without IMU data";
    } catch (const canyon::Error& e) {
      EXPECT_NE(std::string(e.what()).find("needs IMU data"), std::string::npos) << e.what();
    }
  }
}
#endif

#if CANYON_BERLIN_HAVE_XZ
TEST(SmartLocBerlin, SatellitePositionsNeedTheSagnacTerm) {
  // The file's satellite positions are taken in the ECEF frame of transmission (the model of
  // gnss/spp.hpp and PseudorangeFactor adds the Sagnac term). Check it on the data: at the truth
  // position, residuals of strong high satellites (>= 30 deg, >= 40 dB-Hz) about their per-epoch,
  // per-system median scatter less with the Sagnac term than without (measured 8.06 vs 13.70 m RMS;
  // the term differs between satellites by up to ~30 m, so the wrong frame shows as tens of metres).
  const SmartLocInput in = read_smartloc_input(kXz + "/Berlin_Potsdamer_Platz_Input.txt");
  const TruthTrack truth = read_truth(kXz + "/Berlin_Potsdamer_Platz_GT.txt");
  double rms[2] = {0, 0};
  for (int with_sagnac = 0; with_sagnac < 2; ++with_sagnac) {
    double ss = 0;
    std::size_t n = 0;
    for (const auto& e : in.epochs) {
      const auto tp = truth.interpolate(e.time, 0.0);
      ASSERT_TRUE(tp.has_value());
      std::vector<double> res[canyon::gnss::kNumSystems];
      for (std::size_t k = e.first; k < e.first + e.count; ++k) {
        const SmartLocPseudorange& p = in.pseudoranges[k];
        if (p.elevation_deg < 30 || p.cn0_dbhz < 40) continue;
        double r = (p.satellite_ecef_m - tp->ecef_m).norm();
        if (with_sagnac)
          r += canyon::gnss::sagnac_correction_m(p.satellite_ecef_m, tp->ecef_m, canyon::gnss::earth_rotation_rate(p.sat.system));
        res[static_cast<int>(p.sat.system)].push_back(p.pseudorange_m - r);
      }
      for (auto& v : res) {
        if (v.size() < 3) continue;
        std::vector<double> sorted = v;
        std::sort(sorted.begin(), sorted.end());
        const double med = sorted[sorted.size() / 2];
        for (double x : v)
          if (std::fabs(x - med) < 50.0) ss += (x - med) * (x - med), ++n;
      }
    }
    ASSERT_GT(n, 3000u);
    rms[with_sagnac] = std::sqrt(ss / static_cast<double>(n));
    std::printf("Sagnac term %s: residual RMS about the median %.2f m over %zu residuals\n", with_sagnac ? "on" : "off",
                rms[with_sagnac], n);
  }
  EXPECT_LT(rms[1], 0.8 * rms[0]);
}
#endif
