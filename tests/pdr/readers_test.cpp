// SPDX-License-Identifier: MIT
// Readers of IMU CSV files (io/imu_csv.hpp) and RTKLIB solution files (io/rtklib_pos.hpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <canyon/gnss/frames.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include "test_data.hpp"

using namespace canyon;

namespace {
using canyon::test::kData;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Three epochs of the same single-point solution written by rnx2rtkp 2.4.3 (Debian package) from
// data/polyu-ublox-static, in three of RTKLIB's forms:
//   rnx2rtkp -p 0 [-t] [-e | -g] [-u] -ts 2025/09/16 02:01:00 -te 2025/09/16 02:01:02 obs nav
const char* kLlhTow =
    "% program   : rnx2rtkp ver.2.4.3 b34\n"
    "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
    "2384 180060.000   22.305780544  114.180379650    60.5819   5   5   7.1234  16.5865  54.1494   4.1325 -25.9290   9.0599   0.00    0.0\n"
    "2384 180061.000   22.305790154  114.180380094    62.3862   5   5   7.1227  16.5968  54.1706   4.1344 -25.9485   9.0521   0.00    0.0\n"
    "2384 180062.000   22.305785251  114.180368445    48.2178   5   5   7.1220  16.6072  54.1918   4.1362 -25.9680   9.0443   0.00    0.0\n";
const char* kXyzCal =
    "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\r\n"
    "2025/09/16 02:01:00.000  -2418248.6121   5385779.0590   2405796.1497   5   5  13.1111  50.6225  22.8797 -19.9656  32.7778 -14.8326   0.00    0.0\r\n"
    "2025/09/16 02:01:01.000  -2418249.1721   5385780.1946   2405797.8190   5   5  13.1084  50.6469  22.8845 -19.9660  32.7900 -14.8310   0.00    0.0\r\n"
    "2025/09/16 02:01:02.000  -2418242.7923   5385768.9162   2405791.9391   5   5  13.1057  50.6714  22.8894 -19.9664  32.8022 -14.8295   0.00    0.0\r\n";
const char* kDmsUtc =
    "%  UTC                     latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdue(m) age(s)  ratio\n"
    "2025/09/16 02:00:42.000   22 18 20.80996  114 10 49.36674    60.5819   5   5   7.1234  16.5865  54.1494   4.1325 -25.9290   9.0599   0.00    0.0\n"
    "2025/09/16 02:00:43.000   22 18 20.84455  114 10 49.36834    62.3862   5   5   7.1227  16.5968  54.1706   4.1344 -25.9485   9.0521   0.00    0.0\n"
    "2025/09/16 02:00:44.000   22 18 20.82690  114 10 49.32640    48.2178   5   5   7.1220  16.6072  54.1918   4.1362 -25.9680   9.0443   0.00    0.0\n";
}  // namespace

TEST(RtklibPos, AllFormsOfTheSameSolutionAgree) {
  const auto llh = io::parse_rtklib_pos("llh_tow.pos", kLlhTow);
  const auto xyz = io::parse_rtklib_pos("xyz.pos", kXyzCal);
  const auto dms = io::parse_rtklib_pos("dms_utc.pos", kDmsUtc);
  EXPECT_EQ(llh.form, io::PosForm::llh_deg);
  EXPECT_TRUE(llh.week_tow);
  EXPECT_EQ(xyz.form, io::PosForm::xyz_ecef);
  EXPECT_EQ(dms.form, io::PosForm::llh_dms);
  EXPECT_EQ(dms.time_scale, gnss::TimeScale::UTC);
  ASSERT_EQ(llh.records.size(), 3u);
  ASSERT_EQ(xyz.records.size(), 3u);
  ASSERT_EQ(dms.records.size(), 3u);
  const auto t0 = gnss::GpsTime::from_week_tow(2384, 180060.0);
  for (std::size_t i = 0; i < 3; ++i) {
    // Times: week/tow, GPST calendar and UTC calendar (18 leap seconds) are the same instants.
    EXPECT_EQ(llh.records[i].t, t0 + static_cast<double>(i));
    EXPECT_EQ(xyz.records[i].t, t0 + static_cast<double>(i));
    EXPECT_EQ(dms.records[i].t, t0 + static_cast<double>(i));
    // Positions: 1e-9 deg is 0.1 mm, 1e-5 arcsec 0.3 mm, ECEF printed to 0.1 mm: 2 mm tolerance.
    EXPECT_LT((llh.records[i].ecef_m - xyz.records[i].ecef_m).norm(), 2e-3);
    EXPECT_LT((dms.records[i].ecef_m - xyz.records[i].ecef_m).norm(), 2e-3);
    EXPECT_EQ(llh.records[i].q, 5);
    EXPECT_EQ(llh.records[i].ns, 5);
    // Covariances: RTKLIB's NEU and XYZ matrices are rotations of each other. They are printed as
    // square roots to 1e-4 m, so each element is known to ~2 * 50 m * 1e-4 m = 0.01 m^2.
    const gnss::Geodetic g = llh.records[i].geodetic;
    const Eigen::Matrix3d r = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    Eigen::Matrix3d enu = r * xyz.records[i].cov_m2 * r.transpose();
    Eigen::Matrix3d p;  // ENU -> NEU
    p << 0, 1, 0, 1, 0, 0, 0, 0, 1;
    const Eigen::Matrix3d neu = p * enu * p.transpose();
    EXPECT_LT((neu - llh.records[i].cov_m2).cwiseAbs().maxCoeff(), 0.05) << neu << "\n" << llh.records[i].cov_m2;
    EXPECT_LT((dms.records[i].cov_m2 - llh.records[i].cov_m2).norm(), 1e-12);  // sdue in dms = sdun
  }
  EXPECT_NEAR(xyz.records[0].cov_m2(0, 1), -19.9656 * 19.9656, 1e-9);  // signed square root
  EXPECT_NEAR(llh.records[0].cov_m2(1, 2), -25.9290 * 25.9290, 1e-9);  // sdeu
}

TEST(RtklibPos, BaselineFormUsesTheReferencePosition) {
  const std::string text =
      "% ref pos   : 35.134707705  136.977577939   104.8530\n"
      "%  GPST                  e-baseline(m)  n-baseline(m)  u-baseline(m)   Q  ns   sde(m)   sdn(m)   sdu(m)  sden(m)  sdnu(m)  sdue(m) age(s)  ratio\n"
      "2024/06/24 08:20:00.000       -0.2236        -0.9640         0.0089   1  42   0.0024   0.0024   0.0069   0.0008  -0.0024  -0.0013   0.00   12.0\n";
  const auto f = io::parse_rtklib_pos("enu.pos", text);
  ASSERT_TRUE(f.ref_ecef);
  ASSERT_EQ(f.records.size(), 1u);
  const auto& r = f.records[0];
  EXPECT_EQ(f.form, io::PosForm::enu_baseline);
  EXPECT_LT((gnss::ecef_to_enu(r.ecef_m, *f.ref_ecef) - Eigen::Vector3d(-0.2236, -0.9640, 0.0089)).norm(), 1e-6);
  EXPECT_NEAR(r.cov_m2(0, 2), -0.0013 * 0.0013, 1e-15);  // sdue: E-U in ENU order
  EXPECT_NEAR(r.cov_m2(1, 2), -0.0024 * 0.0024, 1e-15);  // sdnu
  EXPECT_NEAR(r.ratio, 12.0, 1e-12);
}

TEST(RtklibPos, ErrorsNameFileLineAndField) {
  const std::string bad = std::string(kLlhTow) + "2384 180063.000   22.3057x  114.18    48.2   5   5   7.1   16.6   54.2   4.1 -25.9   9.0   0.00    0.0\n";
  try {
    io::parse_rtklib_pos("bad.pos", bad);
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "bad.pos");
    EXPECT_EQ(e.line(), 7u);
    EXPECT_EQ(e.field(), "latitude(deg)");
  }
  EXPECT_THROW(io::parse_rtklib_pos("trunc.pos", std::string(kLlhTow) + "2384 180063.000   22.3 114.1 48.2 5\n"), ParseError);
}

TEST(RtklibPos, WalkTruthFile) {
  const auto f = io::read_rtklib_pos(kData + "/walk-imu-rtk/gnss_1730_sf.pos");
  ASSERT_EQ(f.records.size(), 536u);  // SOURCE.txt: 536 epochs at 4 Hz
  std::size_t fix = 0, flt = 0;
  for (const auto& r : f.records) (r.q == 1 ? fix : flt) += 1;
  EXPECT_EQ(fix, 349u);
  EXPECT_EQ(flt, 187u);
  EXPECT_EQ(f.records.front().t, gnss::GpsTime::from_calendar(2025, 8, 28, 17, 30, 39.749));
  EXPECT_NEAR(f.records.back().t - f.records.front().t, 535 * 0.25, 1e-6);
  EXPECT_TRUE(std::isfinite(f.records[0].velocity_mps.x()));
}

TEST(ImuCsv, WalkRecordingWithTruncatedFirstAndLastRows) {
  const auto r = io::read_walk_imu_csv(kData + "/walk-imu-rtk/imu_1730.csv");
  EXPECT_EQ(r.counts.rows, 20457u);
  EXPECT_EQ(r.counts.truncated_rows, 2u);  // SOURCE.txt: first row truncated; the last one too
  ASSERT_EQ(r.log.accel_mps2.size(), 20455u);
  EXPECT_TRUE(r.log.mag_ut.empty());
  // First full row: -0.017,-0.007,1.011 g ... 3326345 ms.
  EXPECT_NEAR(r.log.accel_mps2.t_s[0], 3326.345, 1e-9);
  EXPECT_NEAR(r.log.accel_mps2.value[0].z(), 1.011 * 9.80665, 1e-12);
  EXPECT_NEAR(r.log.gyro_radps.value[0].x(), 0.038 * M_PI / 180.0, 1e-15);
}

TEST(ImuCsv, WalkRecordingBadNumberIsAParseErrorOnTheFilesOwnLine) {
  const std::string path = write_temp("walk_bad.csv", "0.1,0.2\n0.0,0.0,1.0,0,0,0,1000\n0.0,0.0,abc,0,0,0,1006\n");
  try {
    io::read_walk_imu_csv(path);
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "az_g");
  }
}

TEST(ImuCsv, GsdcDeviceImu) {
  const std::string path = write_temp(
      "device_imu.csv",
      "MessageType,utcTimeMillis,elapsedRealtimeNanos,MeasurementX,MeasurementY,MeasurementZ,BiasX,BiasY,BiasZ\n"
      "UncalAccel,1619711400000,100,0.1,0.2,9.8,0.01,0.02,0.03\n"
      "UncalGyro,1619711400001,200,0.001,0.002,0.003,0,0,0\n"
      "UncalMag,1619711400005,300,10,20,-40,1,2,3\n"
      "UncalAccel,1619711400010,400,0.2,0.1,9.7,0.01,0.02,0.03\n"
      "OrientationDeg,1619711400011,500,1,2,3,,,\n"
      "UncalAccel,1619711400020,600,nan,0.1,9.7,0.01,0.02,0.03\n");
  const auto r = io::read_gsdc_device_imu(path);
  EXPECT_EQ(r.counts.rows, 6u);
  EXPECT_EQ(r.counts.accel, 2u);
  EXPECT_EQ(r.counts.gyro, 1u);
  EXPECT_EQ(r.counts.mag, 1u);
  EXPECT_EQ(r.counts.non_finite_rows, 1u);
  EXPECT_EQ(r.counts.skipped_types.at("OrientationDeg"), 1u);
  EXPECT_EQ(r.log.accel_mps2.origin, gnss::GpsTime::from_unix_ms(1619711400000));
  EXPECT_NEAR(r.log.accel_mps2.t_s[1], 0.010, 1e-12);
  EXPECT_NEAR(r.log.mag_ut.t_s[0], 0.005, 1e-12);
  EXPECT_TRUE(r.log.accel_mps2.uncalibrated);
  EXPECT_LT((r.log.accel_mps2.calibrated(0) - Eigen::Vector3d(0.09, 0.18, 9.77)).norm(), 1e-12);
  EXPECT_LT((r.log.mag_ut.calibrated(0) - Eigen::Vector3d(9, 18, -43)).norm(), 1e-12);
}

TEST(ImuCsv, PlainCsvWithMixedRatesAndUnits) {
  const std::string path = write_temp("plain.csv",
                                      "# canyon plain IMU CSV\n"
                                      "t_s,ax_g,ay_g,az_g,mx_ut,my_ut,mz_ut\n"
                                      "0.00,0,0,1,10,20,-40\n"
                                      "0.01,0,0,1.01,,,\n"
                                      "0.02,0,0,0.99,11,21,-41\n");
  io::PlainImuOptions opt;
  opt.origin = gnss::GpsTime::from_week_tow(2300, 5.0);
  const auto r = io::read_plain_imu_csv(path, opt);
  EXPECT_EQ(r.counts.accel, 3u);
  EXPECT_EQ(r.counts.mag, 2u);
  EXPECT_NEAR(r.log.accel_mps2.value[1].z(), 1.01 * 9.80665, 1e-12);
  EXPECT_EQ(r.log.mag_ut.time(1), opt.origin + 0.02);
  // Missing accelerometer columns is an error naming the header line.
  const std::string bad = write_temp("plain_bad.csv", "t_s,mx_ut,my_ut,mz_ut\n0,1,2,3\n");
  EXPECT_THROW(io::read_plain_imu_csv(bad), ParseError);
}

TEST(ImuFromGnssLogger, FeedsThePipeline) {
  // The GnssLogger reader (io/android_gnss_logger.hpp) fills pdr::ImuLog; the pipeline runs on it.
  // GSDC 2021 Pixel 4 excerpt: 22 Accel and 7 Mag records over ~50 ms in a car: no steps, and the
  // orientation comes from getRotationMatrix (magnetometer present).
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;  // the excerpt has one corrupt Fix row
  const auto log = io::read_android_gnss_log(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_GnssLog.txt", opt);
  ASSERT_EQ(log.imu.accel_mps2.size(), 22u);
  ASSERT_EQ(log.imu.mag_ut.size(), 7u);
  const auto r = pdr::PdrPipeline().run(log.imu);
  EXPECT_EQ(r.track.steps().size(), 0u);
  EXPECT_GT(r.report.magnetic_frame_samples, 0u);
  EXPECT_EQ(r.report.heading_reference, pdr::HeadingReference::magnetic_north);
  EXPECT_EQ(r.report.accel.duplicates + r.report.accel.kept, 22u);
}
