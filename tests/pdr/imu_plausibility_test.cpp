// SPDX-License-Identifier: MIT
/// \file imu_plausibility_test.cpp
/// Accelerometer plausibility (pdr/imu_plausibility.hpp) on the bundled walk (data/walk-imu-rtk,
/// ~166 Hz, a phone carried by a walker) mangled in C++: one absurd sample, all zeros, 1 Hz,
/// duplicated and constant time stamps. Each gets a report saying what was dropped or refused.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <canyon/io/imu_csv.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include "test_data.hpp"

namespace {
using namespace canyon;

const pdr::ImuLog& bundled_walk_imu() {
  static const pdr::ImuLog log = io::read_walk_imu_csv(canyon::test::kData + "/walk-imu-rtk/imu_1730.csv").log;
  return log;
}
const pdr::PdrResult& bundled_walk_pdr() {
  static const pdr::PdrResult r = pdr::PdrPipeline().run(bundled_walk_imu());
  return r;
}
bool has_text(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(ImuPlausibility, TheBundledWalkPassesUntouched) {
  const pdr::ImuPlausibility& p = bundled_walk_pdr().report.plausibility;
  EXPECT_TRUE(p.checked);
  EXPECT_TRUE(p.usable) << p.reason;
  EXPECT_EQ(p.absurd, 0u);
  EXPECT_NEAR(p.median_magnitude_mps2, 9.81, 0.5);
  EXPECT_GT(p.median_rate_hz, 100.0);
  EXPECT_GT(bundled_walk_pdr().track.steps().size(), 100u);
}

TEST(ImuPlausibility, OneAbsurdSampleIsDroppedAndCounted) {
  pdr::ImuLog log = bundled_walk_imu();
  log.accel_mps2.value[log.accel_mps2.size() / 2] = Eigen::Vector3d(1e30, 0.0, 0.0);
  const pdr::PdrResult r = pdr::PdrPipeline().run(log);
  const pdr::ImuPlausibility& p = r.report.plausibility;
  EXPECT_TRUE(p.usable) << p.reason;
  EXPECT_EQ(p.absurd, 1u);
  EXPECT_EQ(p.kept + 1, p.input);
  const std::string line = pdr::imu_summary(p);
  EXPECT_TRUE(has_text(line, "1 of " + std::to_string(p.input) + " samples dropped")) << line;
  EXPECT_TRUE(has_text(line, "above 156.9 m/s^2: 1")) << line;
  // the walk is still walked: the same steps within two
  const double n0 = static_cast<double>(bundled_walk_pdr().track.steps().size());
  EXPECT_NEAR(static_cast<double>(r.track.steps().size()), n0, 2.0);
}

TEST(ImuPlausibility, AllZerosHaveNoGravityAndAreRefused) {
  pdr::ImuLog log = bundled_walk_imu();
  for (auto& v : log.accel_mps2.value) v.setZero();
  const pdr::PdrResult r = pdr::PdrPipeline().run(log);
  const pdr::ImuPlausibility& p = r.report.plausibility;
  EXPECT_FALSE(p.usable);
  EXPECT_TRUE(has_text(p.reason, "median |a| 0 m/s^2 outside [7.8, 11.8]")) << p.reason;
  EXPECT_TRUE(r.track.steps().empty());
  EXPECT_TRUE(has_text(pdr::imu_summary(p), "accelerometer refused (no PDR)")) << pdr::imu_summary(p);
  try {
    pdr::require_usable(p, "walk.csv");
    ADD_FAILURE() << "require_usable accepted a refused series";
  } catch (const Error& e) {
    EXPECT_TRUE(has_text(e.what(), "walk.csv: accelerometer refused")) << e.what();
  }
}

// A refused series' track is marked unusable, so that no caller (methods::prepare_input) reads its
// empty step list as a walker standing still; the bundled walk's track is usable.
TEST(ImuPlausibility, ARefusedSeriesTrackIsUnusableNotAStandStill) {
  pdr::ImuLog log = bundled_walk_imu();
  EXPECT_TRUE(pdr::PdrPipeline().run(log).track.usable());
  for (auto& v : log.accel_mps2.value) v.setZero();
  EXPECT_FALSE(pdr::PdrPipeline().run(log).track.usable());
}

TEST(ImuPlausibility, OneHertzIsTooSlowForStepDetection) {
  const pdr::ImuSeries& a = bundled_walk_imu().accel_mps2;
  pdr::ImuLog log;
  log.accel_mps2.origin = a.origin;
  double next = a.t_s.front();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.t_s[i] >= next) {
      log.accel_mps2.push_back(a.t_s[i], a.value[i]);
      next += 1.0;
    }
  ASSERT_GT(log.accel_mps2.size(), 60u);
  const pdr::PdrResult r = pdr::PdrPipeline().run(log);
  EXPECT_FALSE(r.report.plausibility.usable);
  EXPECT_TRUE(has_text(r.report.plausibility.reason, "below the 20 Hz step detection needs")) << r.report.plausibility.reason;
  EXPECT_TRUE(r.track.steps().empty());
}

TEST(ImuPlausibility, DuplicatedTimeStampsAreDroppedAndCounted) {
  const pdr::ImuSeries& a = bundled_walk_imu().accel_mps2;
  pdr::ImuLog log;
  log.accel_mps2.origin = a.origin;
  for (std::size_t i = 0; i < a.size(); ++i) {  // every sample twice, the copy with another value
    log.accel_mps2.push_back(a.t_s[i], a.value[i]);
    log.accel_mps2.push_back(a.t_s[i], a.value[i] * 1.01);
  }
  log.gyro_radps = bundled_walk_imu().gyro_radps;  // the same orientation as the bundled walk's
  const pdr::PdrResult r = pdr::PdrPipeline().run(log);
  const pdr::ImuPlausibility& p = r.report.plausibility;
  EXPECT_TRUE(p.usable) << p.reason;
  EXPECT_EQ(p.duplicates, a.size());
  EXPECT_TRUE(has_text(pdr::imu_summary(p), "duplicated time stamp: " + std::to_string(a.size()))) << pdr::imu_summary(p);
  EXPECT_EQ(r.track.steps().size(), bundled_walk_pdr().track.steps().size());  // the first of each pair is kept

  // every sample at the same time stamp: nothing to detect steps in
  for (double& t : log.accel_mps2.t_s) t = 0.0;
  const pdr::PdrResult same = pdr::PdrPipeline().run(log);
  EXPECT_FALSE(same.report.plausibility.usable);
  EXPECT_TRUE(has_text(same.report.plausibility.reason, "1 of " + std::to_string(log.accel_mps2.size()) +
                                                            " samples left with distinct time stamps"))
      << same.report.plausibility.reason;
}

}  // namespace
