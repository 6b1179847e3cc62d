// SPDX-License-Identifier: MIT
/// \file integrity_test.cpp
/// The integrity checks (methods/integrity.hpp) on a synthetic epoch (8 satellites, pseudoranges
/// of 3 m noise at a known position), the .pos Q flag of each status (solution_io.hpp). The checks
/// on the bundled logs, through every method, are in tests/degenerate/degenerate_test.cpp.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <canyon/gnss/frames.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/solution_io.hpp>

namespace {
using namespace canyon;
using methods::EpochSolution;
using methods::IntegrityMeasurements;
using methods::SolutionStatus;

const Eigen::Vector3d kReceiver = gnss::geodetic_to_ecef({35.0 * M_PI / 180.0, 137.0 * M_PI / 180.0, 50.0});

/// One epoch: 8 GPS satellites spread over the sky, corrected pseudoranges = range + 1 km clock
/// bias + N(0, 3 m), σ 3 m, all used by the single-point solution.
gnss::SppEpochResult synthetic_epoch(unsigned seed = 3) {
  gnss::SppEpochResult ep;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 3.0);
  const gnss::Geodetic g = gnss::ecef_to_geodetic(kReceiver);
  const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);  // ECEF -> ENU
  for (int k = 0; k < 8; ++k) {
    const double az = k * 0.785 + 0.3, el = (20.0 + 8.0 * k) * M_PI / 180.0;
    const Eigen::Vector3d enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    gnss::PreparedMeasurement m;
    m.sat = gnss::SatId{gnss::System::GPS, k + 1};
    m.satellite.position_m = kReceiver + R.transpose() * enu * 2.2e7;
    m.corrected_pseudorange_m = methods::modelled_range_m(m.satellite.position_m, kReceiver) + 1000.0 + noise(rng);
    m.sigma_m = 3.0;
    m.cn0_dbhz = 45.0;
    m.elevation_rad = el;
    m.used = true;
    ep.measurements.push_back(m);
  }
  return ep;
}

methods::MethodInput one_epoch_input(const gnss::SppEpochResult& ep) {
  methods::MethodInput in;
  in.epochs.push_back(ep);
  return in;
}

EpochSolution ok_row(const Eigen::Vector3d& p, double t_s = 0.0) {
  EpochSolution s;
  s.time = gnss::GpsTime::from_seconds(1300000000) + t_s;
  s.status = SolutionStatus::Ok;
  s.position_ecef_m = p;
  return s;
}

TEST(Integrity, AHealthyFixStaysOk) {
  const methods::MethodInput in = one_epoch_input(synthetic_epoch());
  for (auto which : {IntegrityMeasurements::SinglePoint, IntegrityMeasurements::Selected}) {
    std::vector<EpochSolution> sol{ok_row(kReceiver)};
    const auto c = methods::check_integrity(sol, in, methods::MethodConfig(), which);
    EXPECT_EQ(sol[0].status, SolutionStatus::Ok) << sol[0].detail;
    EXPECT_EQ(c.checked, 1);
    EXPECT_EQ(c.suspect, 0);
    EXPECT_TRUE(methods::integrity_summary(c).empty());
  }
}

TEST(Integrity, AFixOneThousandKilometresUpIsSuspect) {
  const methods::MethodInput in = one_epoch_input(synthetic_epoch());
  std::vector<EpochSolution> sol{ok_row(kReceiver * (1.0 + 1.1e6 / kReceiver.norm()))};
  const auto c = methods::check_integrity(sol, in, methods::MethodConfig(), IntegrityMeasurements::Selected);
  EXPECT_EQ(sol[0].status, SolutionStatus::Suspect);
  EXPECT_STREQ(to_string(sol[0].status), "suspect");
  EXPECT_EQ(sol[0].detail.rfind("suspect: height 1100", 0), 0u) << sol[0].detail;
  EXPECT_NE(sol[0].detail.find(" m outside [-500, 9000] m"), std::string::npos) << sol[0].detail;
  EXPECT_EQ(c.height, 1);
  EXPECT_EQ(c.suspect, 1);
  EXPECT_EQ(methods::integrity_summary(c).rfind("1 of 1 positioned epochs suspect (height outside [-500, 9000] m: 1", 0), 0u)
      << methods::integrity_summary(c);
  // a configured band that holds it
  methods::MethodConfig high;
  high.set("integrity_max_height_m", "2e6");
  high.set("integrity_chi2_alpha", "0");  // the ranges do not fit that position either
  std::vector<EpochSolution> again{ok_row(sol[0].position_ecef_m)};
  methods::check_integrity(again, in, high, IntegrityMeasurements::Selected);
  EXPECT_EQ(again[0].status, SolutionStatus::Ok) << again[0].detail;
}

TEST(Integrity, ImpossibleSpeedFromTheVelocityOrFromTheTrack) {
  methods::MethodInput in;  // no measurements: only height and speed are checked
  std::vector<EpochSolution> sol{ok_row(kReceiver, 0.0), ok_row(kReceiver, 1.0), ok_row(kReceiver, 2.0)};
  sol[0].velocity_ecef_mps = Eigen::Vector3d(800.0, 0.0, 0.0);  // FGO-CV on time-shifted data
  sol[2].position_ecef_m += Eigen::Vector3d(0.0, 500.0, 0.0);   // 500 m in 1 s, no velocity
  sol[2].status = SolutionStatus::MotionOnly;
  const auto c = methods::check_integrity(sol, in, methods::MethodConfig(), IntegrityMeasurements::Selected);
  EXPECT_EQ(sol[0].status, SolutionStatus::Suspect);
  EXPECT_NE(sol[0].detail.find("speed 800.0 m/s above 100 m/s"), std::string::npos) << sol[0].detail;
  EXPECT_EQ(sol[1].status, SolutionStatus::Ok) << sol[1].detail;
  EXPECT_EQ(sol[2].status, SolutionStatus::Suspect) << "motion_only rows are checked too";
  EXPECT_NE(sol[2].detail.find("speed 500.0 m/s"), std::string::npos) << sol[2].detail;
  EXPECT_EQ(c.speed, 2);
  // a vehicle bound that allows it
  methods::MethodConfig fast;
  fast.set("integrity_max_speed_mps", "1000");
  std::vector<EpochSolution> again{ok_row(kReceiver)};
  again[0].velocity_ecef_mps = Eigen::Vector3d(800.0, 0.0, 0.0);
  methods::check_integrity(again, in, fast, IntegrityMeasurements::Selected);
  EXPECT_EQ(again[0].status, SolutionStatus::Ok);
}

TEST(Integrity, FixesTensOfMetresApartAtFiveHertzAreNotASpeed) {
  methods::MethodInput in;
  std::vector<EpochSolution> sol;
  for (int k = 0; k < 20; ++k) {  // 5 Hz, ±20 m of scatter: 200 m/s between neighbours, < 50 m/s over 1 s
    sol.push_back(ok_row(kReceiver + Eigen::Vector3d((k % 2 ? 20.0 : -20.0), 0.0, 0.0), 0.2 * k));
  }
  sol.push_back(ok_row(kReceiver + Eigen::Vector3d(0.0, 2000.0, 0.0), 4.2));  // 2 km in a second
  const auto c = methods::check_integrity(sol, in, methods::MethodConfig(), IntegrityMeasurements::SinglePoint);
  EXPECT_EQ(c.speed, 1);
  EXPECT_EQ(sol.back().status, SolutionStatus::Suspect);
  EXPECT_NE(sol.back().detail.find("m/s above 100 m/s"), std::string::npos) << sol.back().detail;
}

TEST(Integrity, ResidualsThatNoPositionExplainsFailTheChiSquareTest) {
  const methods::MethodInput in = one_epoch_input(synthetic_epoch());
  // 1 km east of the true position: every residual hundreds of metres, no consistent subset
  const gnss::Geodetic g = gnss::ecef_to_geodetic(kReceiver);
  const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  const Eigen::Vector3d off = kReceiver + R.transpose() * Eigen::Vector3d(1000.0, 0.0, 0.0);
  methods::MethodConfig cfg;
  cfg.set("integrity_chi2_alpha", "1e-3");  // 8 satellites, dof 4: each kernel-bounded residual adds < 4
  for (auto which : {IntegrityMeasurements::SinglePoint, IntegrityMeasurements::Selected}) {
    std::vector<EpochSolution> sol{ok_row(off)};
    const auto c = methods::check_integrity(sol, in, cfg, which);
    EXPECT_EQ(sol[0].status, SolutionStatus::Suspect);
    EXPECT_NE(sol[0].detail.find("chi-square test"), std::string::npos) << sol[0].detail;
    EXPECT_NE(sol[0].detail.find("dof 4"), std::string::npos) << sol[0].detail;  // 8 - 3 - 1 clock
    EXPECT_EQ(c.residuals, 1);
  }
}

TEST(Integrity, OneOutlierTheKernelDownWeightsDoesNotMakeAFixSuspect) {
  gnss::SppEpochResult ep = synthetic_epoch();
  ep.measurements[2].corrected_pseudorange_m += 150.0;  // NLOS-like
  const methods::MethodInput in = one_epoch_input(ep);
  std::vector<EpochSolution> robust{ok_row(kReceiver)}, plain{ok_row(kReceiver)};
  methods::MethodConfig cfg;
  cfg.set("integrity_chi2_alpha", "1e-3");
  methods::check_integrity(robust, in, cfg, IntegrityMeasurements::Selected);
  EXPECT_EQ(robust[0].status, SolutionStatus::Ok) << robust[0].detail;
  // without a kernel the same residuals fail: the kernel is what makes the difference
  methods::MethodConfig none = cfg;
  none.set("kernel", "none");
  methods::check_integrity(plain, in, none, IntegrityMeasurements::Selected);
  EXPECT_EQ(plain[0].status, SolutionStatus::Suspect) << plain[0].detail;
}

TEST(Integrity, RowsWithoutAPositionAreLeftAlone) {
  methods::MethodInput in;
  std::vector<EpochSolution> sol(2);
  sol[0].detail = "too few measurements";
  const auto c = methods::check_integrity(sol, in, methods::MethodConfig(), IntegrityMeasurements::Selected);
  EXPECT_EQ(sol[0].status, SolutionStatus::NoSolution);
  EXPECT_EQ(sol[0].detail, "too few measurements");
  EXPECT_EQ(c.checked, 0);
}

TEST(SolutionPos, QualityFlagFollowsTheStatus) {
  std::vector<EpochSolution> sol{ok_row(kReceiver, 0.0), ok_row(kReceiver, 1.0), ok_row(kReceiver, 2.0),
                                 ok_row(kReceiver, 3.0)};
  sol[1].status = SolutionStatus::MotionOnly;
  sol[2].status = SolutionStatus::Suspect;
  sol[3].status = SolutionStatus::NoSolution;
  const std::string path = ::testing::TempDir() + "integrity_q.pos";
  methods::write_solution_pos(path, sol, "canyon test");
  std::ifstream f(path);
  std::string line, header;
  std::vector<int> q;
  while (std::getline(f, line)) {
    if (line.rfind("%", 0) == 0) {
      header += line;
      continue;
    }
    std::istringstream ss(line);
    double week, tow, lat, lon, h;
    int flag;
    ss >> week >> tow >> lat >> lon >> h >> flag;
    q.push_back(flag);
  }
  std::remove(path.c_str());
  EXPECT_EQ(q, (std::vector<int>{5, 7, 0})) << "ok 5 (single), motion_only 7 (dead reckoning), suspect 0; no_solution not written";
  EXPECT_NE(header.find("5:single,6:ppp,7:dr,0:suspect"), std::string::npos) << header;
}

}  // namespace
