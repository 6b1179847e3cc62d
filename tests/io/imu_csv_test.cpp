// SPDX-License-Identifier: MIT
// Gyroscope columns of the IMU CSV readers (io/imu_csv.hpp): units and which columns are used.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <canyon/io/csv.hpp>
#include <canyon/io/imu_csv.hpp>

using namespace canyon;

namespace {

io::ImuReadResult read_plain_text(const std::string& text) {
  io::CsvReader csv("plain.csv", text);
  return io::read_plain_imu_csv(csv);
}

}  // namespace

TEST(ImuCsvGyro, PlainRadiansPerSecondAreKept) {
  const auto r = read_plain_text("t_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps,gz_radps\n0.0,0,0,9.8,0.1,-0.2,3.0\n");
  ASSERT_EQ(r.counts.gyro, 1u);
  EXPECT_EQ(r.log.gyro_radps.value[0], Eigen::Vector3d(0.1, -0.2, 3.0));
}

TEST(ImuCsvGyro, PlainDegreesPerSecondAreConverted) {
  const auto r = read_plain_text("t_s,ax_mps2,ay_mps2,az_mps2,gx_dps,gy_dps,gz_dps\n0.0,0,0,9.8,90,-180,1\n0.01,0,0,9.8,,,\n");
  ASSERT_EQ(r.counts.gyro, 1u);  // the blank gyro fields of the second row are no sample
  EXPECT_EQ(r.counts.accel, 2u);
  EXPECT_NEAR(r.log.gyro_radps.value[0].x(), M_PI / 2, 1e-15);
  EXPECT_NEAR(r.log.gyro_radps.value[0].y(), -M_PI, 1e-15);
  EXPECT_NEAR(r.log.gyro_radps.value[0].z(), M_PI / 180, 1e-15);
}

TEST(ImuCsvGyro, PlainRadiansWinOverDegreesAndIncompleteColumnsAreNoGyro) {
  const auto both = read_plain_text("t_s,ax_mps2,ay_mps2,az_mps2,gx_dps,gy_dps,gz_dps,gx_radps,gy_radps,gz_radps\n"
                                    "0,0,0,9.8,90,90,90,0.5,0.5,0.5\n");
  ASSERT_EQ(both.counts.gyro, 1u);
  EXPECT_EQ(both.log.gyro_radps.value[0], Eigen::Vector3d::Constant(0.5));
  const auto partial = read_plain_text("t_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps\n0,0,0,9.8,0.5,0.5\n");
  EXPECT_EQ(partial.counts.gyro, 0u);
  EXPECT_TRUE(partial.log.gyro_radps.empty());
}

TEST(ImuCsvGyro, WalkImuRtkGyroIsDegreesPerSecond) {
  // Row: ax, ay, az (g), gx, gy, gz (deg/s), t_ms.
  const auto r = io::parse_walk_imu_csv("0.0,0.0,1.0,90.0,-45.0,180.0,1000\n0.0,0.0,1.0,0,0,0,1006\n", "walk.csv");
  ASSERT_EQ(r.counts.gyro, 2u);
  EXPECT_NEAR(r.log.gyro_radps.value[0].x(), M_PI / 2, 1e-15);
  EXPECT_NEAR(r.log.gyro_radps.value[0].y(), -M_PI / 4, 1e-15);
  EXPECT_NEAR(r.log.gyro_radps.value[0].z(), M_PI, 1e-15);
  EXPECT_NEAR(r.log.accel_mps2.value[0].z(), 9.80665, 1e-12);
  EXPECT_NEAR(r.log.gyro_radps.t_s[1] - r.log.gyro_radps.t_s[0], 0.006, 1e-12);
  // The unit is an option: a file in rad/s is read with gyro_unit_radps = 1.
  io::WalkImuOptions o;
  o.gyro_unit_radps = 1.0;
  const auto rad = io::parse_walk_imu_csv("0.0,0.0,1.0,0.5,0,0,1000\n", "walk.csv", o);
  EXPECT_EQ(rad.log.gyro_radps.value[0].x(), 0.5);
}
