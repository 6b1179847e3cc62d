// SPDX-License-Identifier: MIT
// Unit tests of the PDR building blocks: orientation (Android getRotationMatrix), filters,
// preprocessing, Weinberg, and PdrTrack's displacement, covariance and ECEF rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include <canyon/gnss/frames.hpp>
#include <canyon/pdr/imu_preprocess.hpp>
#include <canyon/pdr/low_pass.hpp>
#include <canyon/pdr/magnetic_model.hpp>
#include <canyon/pdr/orientation.hpp>
#include <canyon/pdr/pdr_track.hpp>
#include <canyon/pdr/stride_length.hpp>
#include "test_data.hpp"

using namespace canyon;
using namespace canyon::pdr;

namespace {
using canyon::test::kDeg;
const Eigen::Vector3d kUpG(0.0, 0.0, 9.80665);
const Eigen::Vector3d kFieldEnu(0.0, 20.0, -40.0);  // 20 uT north, 40 uT down (mid northern latitudes)
}  // namespace

TEST(RotationMatrix, FlatPhoneFacingNorthIsIdentity) {
  const auto r = rotation_matrix(kUpG, kFieldEnu);
  ASSERT_TRUE(r);
  EXPECT_LT((*r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(RotationMatrix, RecoversArbitraryAttitudes) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix3d r_true = (Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.45 * u(rng), Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitY()))
                                       .toRotationMatrix();
    // The device measures the world vectors in its own frame: v_dev = R^T v_enu.
    Eigen::Matrix3d inc;
    const auto r = rotation_matrix(r_true.transpose() * kUpG, r_true.transpose() * kFieldEnu, &inc);
    ASSERT_TRUE(r);
    EXPECT_LT((*r - r_true).norm(), 1e-9);
    EXPECT_NEAR((*r * r->transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r->determinant(), 1.0, 1e-12);
    // Dip of the field: atan2(-40, 20) below the horizon, as Android's getInclination reports it.
    EXPECT_NEAR(inclination_rad(inc), std::atan2(-40.0, 20.0), 1e-9);
  }
}

TEST(RotationMatrix, RejectsFreeFallAndAFieldAlongGravity) {
  EXPECT_FALSE(rotation_matrix(Eigen::Vector3d(0.1, 0.2, 0.5), kFieldEnu));  // |a| < 0.1 g
  EXPECT_FALSE(rotation_matrix(kUpG, Eigen::Vector3d(0.0, 0.0, -45.0)));    // field || gravity
  EXPECT_FALSE(rotation_matrix(kUpG, Eigen::Vector3d::Zero()));
}

TEST(RotationMatrix, DeclinationTurnsMagneticIntoTrueAzimuth) {
  // Phone pointing to magnetic north; declination 10 deg east: true azimuth is +10 deg.
  const auto r = rotation_matrix(kUpG, kFieldEnu);
  ASSERT_TRUE(r);
  EXPECT_NEAR(device_azimuth_rad(*r), 0.0, 1e-12);
  EXPECT_NEAR(device_azimuth_rad(apply_declination(*r, 10 * kDeg)), 10 * kDeg, 1e-12);
  // A vector pointing to magnetic north (world frame) is at azimuth 10 deg in true ENU.
  const Eigen::Vector3d mn = apply_declination(*r, 10 * kDeg) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(std::atan2(mn.x(), mn.y()), 10 * kDeg, 1e-12);
}

TEST(RotationMatrix, GravityOnlyFrameHasExactUp) {
  const Eigen::Matrix3d r_true = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Eigen::Vector3d g_dev = r_true.transpose() * kUpG;
  const auto r = gravity_only_rotation(g_dev, pick_reference_axis(g_dev));
  ASSERT_TRUE(r);
  EXPECT_LT((r->row(2).transpose() - r_true.row(2).transpose()).norm(), 1e-12);
  EXPECT_NEAR(device_azimuth_rad(*r), 0.0, 1e-12);  // "North" is the device's y axis
  EXPECT_NEAR(r->determinant(), 1.0, 1e-12);
  // Phone upright (y up): the reference axis becomes -z.
  EXPECT_EQ(pick_reference_axis(Eigen::Vector3d(0, 9.8, 0.5)), -Eigen::Vector3d::UnitZ());
}

TEST(LowPass, PaperAlphaHoldsAtTheReferenceRateAndKeepsItsTimeConstant) {
  const ExponentialLowPass acc(ExponentialLowPass::accelerometer()), mag(ExponentialLowPass::magnetometer());
  EXPECT_NEAR(acc.alpha_at(0.02), 0.6, 1e-12);   // eq. (8) at 50 Hz
  EXPECT_NEAR(mag.alpha_at(0.02), 0.84, 1e-12);  // eq. (9) at 50 Hz
  EXPECT_NEAR(acc.time_constant_s(), 0.02 / std::log(1 / 0.6), 1e-12);
  // Step response at 200 Hz reaches 1 - 1/e at one time constant.
  UniformSeries u;
  u.dt_s = 0.005;
  const std::size_t n = 400;
  u.value.assign(n, Eigen::Vector3d::Ones());
  u.value[0].setZero();
  u.valid.assign(n, 1);
  u.saturated.assign(n, 0);
  acc.apply(u);
  const std::size_t i_tau = static_cast<std::size_t>(std::round(acc.time_constant_s() / u.dt_s));
  EXPECT_NEAR(u.value[i_tau].x(), 1.0 - std::exp(-static_cast<double>(i_tau) * u.dt_s / acc.time_constant_s()), 1e-9);
  EXPECT_NEAR(u.value[i_tau].x(), 1.0 - std::exp(-1.0), 0.03);
  // Per-sample mode: alpha as printed whatever the rate.
  EXPECT_EQ(ExponentialLowPass({0.6, 0.0}).alpha_at(0.001), 0.6);
}

TEST(Preprocess, SortsDeduplicatesAndResamplesAnySignalRate) {
  for (double rate : {20.0, 166.0, 500.0}) {
    ImuSeries s;
    for (double t = 0; t < 10; t += 1 / rate) s.push_back(t, Eigen::Vector3d(std::sin(2 * M_PI * 1.5 * t), 0, 9.8));
    std::swap(s.t_s[5], s.t_s[6]);
    std::swap(s.value[5], s.value[6]);
    s.push_back(s.t_s[20], s.value[20]);
    SanitizeReport rep;
    const CleanSeries c = sanitize(s, rep);
    EXPECT_EQ(rep.duplicates, 1u);
    EXPECT_GE(rep.out_of_order, 1u);
    EXPECT_NEAR(rep.median_rate_hz, rate, 0.01 * rate);
    for (std::size_t i = 1; i < c.size(); ++i) ASSERT_LT(c.t_s[i - 1], c.t_s[i]);
    const UniformSeries u = resample_uniform(c, 100.0, 0.25);
    // A 1.5 Hz sinusoid survives: the box filter of width 10 ms attenuates it by sinc(0.015) ~ 1e-3,
    // linear interpolation from 20 Hz by at most (pi f dt)^2/2 = 0.03 (amplitude 1).
    double worst = 0;
    for (std::size_t i = 0; i < u.size(); ++i) {
      ASSERT_TRUE(u.valid[i]);
      worst = std::max(worst, std::abs(u.value[i].x() - std::sin(2 * M_PI * 1.5 * u.t_s(i))));
    }
    EXPECT_LT(worst, rate < 50 ? 0.035 : 0.02) << rate;
  }
}

TEST(Preprocess, GapsAreInvalidNotInterpolated) {
  ImuSeries s;
  for (double t = 0; t < 2; t += 0.01) s.push_back(t, Eigen::Vector3d::Ones());
  for (double t = 3; t < 5; t += 0.01) s.push_back(t, Eigen::Vector3d::Ones());
  s.push_back(5.5, Eigen::Vector3d(NAN, 0, 0));
  SanitizeReport rep;
  const auto u = resample_uniform(sanitize(s, rep), 100.0, 0.25);
  EXPECT_EQ(rep.gaps, 1u);
  EXPECT_EQ(rep.non_finite, 1u);
  EXPECT_NEAR(rep.max_gap_s, 1.01, 1e-6);
  std::size_t invalid = 0;
  for (std::size_t i = 0; i < u.size(); ++i) invalid += u.valid[i] ? 0 : 1;
  EXPECT_NEAR(static_cast<double>(invalid), 100.0, 1.0);  // the 1 s hole at 100 Hz
}

TEST(Preprocess, SaturationFromFullScaleOrFromRunsAtTheExtreme) {
  ImuSeries s;
  for (int i = 0; i < 100; ++i) s.push_back(i * 0.01, Eigen::Vector3d(0, 0, i >= 40 && i < 45 ? 39.2266 : 9.8 + 0.01 * (i % 7)));
  SanitizeReport rep;
  sanitize(s, rep);
  EXPECT_EQ(rep.saturated, 5u);  // 4 g clipping, found without knowing the range
  s.full_scale = 20.0;
  sanitize(s, rep);
  EXPECT_EQ(rep.saturated, 5u);
}

TEST(Weinberg, DefaultKAndThePapersReadings) {
  // The paper's 0.713 read for m/s^2 and for g (converted to m/s^2 units), and canyon's default (fitted on
  // the first half of data/walk-imu-rtk, see stride_length.hpp) between the two.
  EXPECT_EQ(WeinbergStrideLength::kPaperK, 0.713);
  EXPECT_NEAR(WeinbergStrideLength::kPaperKgReading, 0.713 / std::pow(9.80665, 0.25), 1e-5);
  EXPECT_EQ(WeinbergStrideLength::Settings{}.k, WeinbergStrideLength::kDefaultK);
  EXPECT_EQ(WeinbergStrideLength::kDefaultK, 0.57);
  // A 4 m/s^2 swing (a hand-held walk): 0.81 m with the default, 1.01 m and 0.57 m with the two readings.
  EXPECT_NEAR(WeinbergStrideLength().length_m(11.81, 7.81), 0.806, 0.001);
  WeinbergStrideLength::Settings paper;
  paper.k = WeinbergStrideLength::kPaperK;
  EXPECT_NEAR(WeinbergStrideLength(paper).length_m(11.81, 7.81), 1.008, 0.001);
}

TEST(Weinberg, FormulaAndCalibration) {
  const WeinbergStrideLength w;
  EXPECT_NEAR(w.length_m(11.81, 7.81), w.settings().k * std::pow(4.0, 0.25), 1e-12);  // eq. (10)
  EXPECT_EQ(w.length_m(9.8, 9.8), w.settings().min_length_m);
  const std::vector<double> f = {1.2, 1.3, 1.1, 1.25};
  const double k = WeinbergStrideLength::calibrate(f, 3.0);
  EXPECT_NEAR(k * (1.2 + 1.3 + 1.1 + 1.25), 3.0, 1e-12);
  EXPECT_THROW(WeinbergStrideLength::calibrate({}, 3.0), canyon::Error);
}

namespace {
PdrTrack straight_track(double heading_rad, int n, double l = 0.7, double period = 0.5) {
  std::vector<Step> steps;
  const auto t0 = gnss::GpsTime::from_week_tow(2300, 1000.0);
  for (int k = 0; k < n; ++k) {
    Step s;
    s.t_begin = t0 + k * period;
    s.t = t0 + (k + 1) * period;
    s.length_m = l;
    s.heading_rad = heading_rad;
    s.length_sigma_m = 0.07;
    s.heading_sigma_rad = 0.1;
    steps.push_back(s);
  }
  return PdrTrack(steps, HeadingReference::true_north);
}
}  // namespace

TEST(Track, CovarianceFollowsTheModel) {
  PdrTrack::Settings zero;
  zero.stride_scale_sigma_rel = zero.heading_bias_sigma_rad = zero.up_sigma_per_step_m = zero.floor_sigma_m = 0.0;
  PdrTrack tr = straight_track(0.0, 10);  // walking north
  tr.settings() = zero;
  const auto t0 = tr.steps().front().t_begin, t1 = tr.steps().back().t;
  const auto d = tr.displacement(t0, t1);
  EXPECT_NEAR(d.delta_m.y(), 7.0, 1e-12);
  EXPECT_NEAR(d.delta_m.x(), 0.0, 1e-12);
  // Independent steps: along-track variance 10 s_l^2, cross-track 10 (l s_h)^2.
  EXPECT_NEAR(d.cov_m2(1, 1), 10 * 0.07 * 0.07, 1e-12);
  EXPECT_NEAR(d.cov_m2(0, 0), 10 * std::pow(0.7 * 0.1, 2), 1e-12);
  EXPECT_NEAR(d.cov_m2(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(d.distance_m, 7.0, 1e-12);
  EXPECT_NEAR(d.distance_sigma_m, std::sqrt(10 * 0.07 * 0.07), 1e-12);
  // Correlated scale error: adds (s_K D)^2 along track.
  tr.settings().stride_scale_sigma_rel = 0.05;
  EXPECT_NEAR(tr.displacement(t0, t1).cov_m2(1, 1), 10 * 0.07 * 0.07 + std::pow(0.05 * 7.0, 2), 1e-12);
  // Defaults: symmetric positive definite, also for an interval with no step (floor).
  PdrTrack def = straight_track(1.0, 10);
  for (const auto& dd : {def.displacement(t0, t1), def.displacement(t1 + 5.0, t1 + 6.0)}) {
    EXPECT_LT((dd.cov_m2 - dd.cov_m2.transpose()).norm(), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(dd.cov_m2).eigenvalues().minCoeff(), 0.0);
  }
  EXPECT_EQ(def.displacement(t1 + 5.0, t1 + 6.0).delta_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(def.step_count(t0, t1), 10u);
}

TEST(Track, EcefRotationAtTheReferencePosition) {
  const PdrTrack tr = straight_track(90 * kDeg, 4);  // walking east
  const gnss::Geodetic g{40.0967 * kDeg, -105.1472 * kDeg, 1601.0};
  const Eigen::Vector3d ref = gnss::geodetic_to_ecef(g);
  const auto t0 = tr.steps().front().t_begin, t1 = tr.steps().back().t;
  const auto enu = tr.displacement(t0, t1);
  const auto ecef = tr.displacement_ecef(t0, t1, ref);
  // East unit vector in ECEF is (-sin lon, cos lon, 0).
  EXPECT_LT((ecef.delta_m - 2.8 * Eigen::Vector3d(-std::sin(g.lon_rad), std::cos(g.lon_rad), 0.0)).norm(), 1e-9);
  // Same point displaced in ENU and converted, to the curvature of the Earth over 2.8 m (< 1 um).
  EXPECT_LT((ref + ecef.delta_m - gnss::enu_to_ecef(enu.delta_m, ref)).norm(), 1e-6);
  // Covariance rotated, not changed: same eigenvalues.
  const auto e1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(enu.cov_m2).eigenvalues();
  const auto e2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ecef.cov_m2).eigenvalues();
  EXPECT_LT((e1 - e2).norm(), 1e-12);
}

// WMM2025 against an independent implementation: npm package `geomagnetism` 0.2.0 (its own copy of
// WMM.COF 2025, data/wmm-2025.json), `model(new Date(d)).point([lat, lon, alt_km])`. The published
// model is printed to 0.01 deg / 0.1 nT; both implement the same series, so agreement to 0.01 deg and
// 1 nT is expected (date conventions differ by < 1 day: < 0.001 deg of secular variation).
TEST(WorldMagneticModel, AgreesWithAnIndependentImplementation) {
  struct Case {
    const char* date;
    int y, mo, d, h;
    double lat, lon, alt_km, decl, incl, x, yv, z;
  };
  const Case cases[] = {
      {"2025-08-28T17:30Z", 2025, 8, 28, 17, 40.0967, -105.1472, 1.601, 7.6965, 66.1553, 20539.2, 2775.7, 46892.9},
      {"2025-09-16T02:00Z", 2025, 9, 16, 2, 22.3058, 114.1804, 0, -3.2886, 33.8501, 37726.6, -2167.8, 25345.4},
      {"2025-01-01T00:00Z", 2025, 1, 1, 0, 0, 0, 0, -4.0162, -30.1890, 27453.9, -1927.6, -16010.8},
      {"2027-07-02T12:00Z", 2027, 7, 2, 12, -45, 170, 0, 25.5703, -70.1595, 17884.2, 8557.3, -54947.1},
      {"2029-06-01T00:00Z", 2029, 6, 1, 0, 70, -40, 10, -21.6023, 79.8871, 8887.1, -3519.1, 53590.9},
      {"2026-03-15T00:00Z", 2026, 3, 15, 0, -75, 120, 2, -139.8409, -80.1503, -8127.0, -6857.9, -61246.9},
      {"2028-12-31T00:00Z", 2028, 12, 31, 0, 51.5, -0.1, 0.05, 1.5974, 66.5659, 19563.3, 545.6, 45152.0},
  };
  for (const Case& c : cases) {
    const auto t = gnss::GpsTime::from_calendar(c.y, c.mo, c.d, c.h, 0, 0.0, gnss::TimeScale::UTC);
    const auto f = WorldMagneticModel::field({c.lat * kDeg, c.lon * kDeg, c.alt_km * 1000.0}, t);
    EXPECT_NEAR(f.declination_rad / kDeg, c.decl, 0.01) << c.date;
    EXPECT_NEAR(f.inclination_rad / kDeg, c.incl, 0.01) << c.date;
    EXPECT_NEAR(f.ned_nt.x(), c.x, 1.0) << c.date;
    EXPECT_NEAR(f.ned_nt.y(), c.yv, 1.0) << c.date;
    EXPECT_NEAR(f.ned_nt.z(), c.z, 1.0) << c.date;
  }
  EXPECT_NEAR(decimal_year(gnss::GpsTime::from_calendar(2025, 7, 2, 12, 0, 0.0, gnss::TimeScale::UTC)), 2025.5, 1e-9);
}
