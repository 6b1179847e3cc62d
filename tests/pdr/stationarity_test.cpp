// SPDX-License-Identifier: MIT
// Stationarity detector and gait rules on synthetic segments whose truth is known by construction:
// a still phone, a phone shaken in place, a walk, a slow walk whose every step has a second small
// dip, and a phone set down with knocks on the table. (The same detector on a real recording:
// walk_test.cpp, Walk.StationarityOnTheStillParts.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <canyon/pdr/gait.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include <canyon/pdr/stationarity.hpp>

using namespace canyon;

namespace {

constexpr double kG = 9.80665;
constexpr double kPi = 3.14159265358979323846;

/// Accelerometer series (device z up) at 100 Hz whose vertical specific force is g + dv(t), with
/// white noise of `noise_mps2` on every axis.
template <class F>
pdr::ImuSeries vertical_series(double duration_s, F dv, double noise_mps2 = 0.02, unsigned seed = 3) {
  pdr::ImuSeries s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_mps2);
  for (double t = 0.0; t < duration_s; t += 0.01) s.push_back(t, Eigen::Vector3d(n(rng), n(rng), kG + dv(t) + n(rng)));
  return s;
}

std::vector<Eigen::Vector3d> values(const pdr::ImuSeries& s) { return s.value; }

double still_fraction(const std::vector<std::uint8_t>& still, std::size_t from, std::size_t to) {
  double c = 0;
  for (std::size_t i = from; i < to; ++i) c += still[i];
  return c / static_cast<double>(to - from);
}

}  // namespace

TEST(Stationarity, StillPhoneIsStill) {
  // A phone on a table: sensor noise 0.02 m/s^2 per axis, far below the 0.12 m/s^2 enter threshold.
  const auto s = vertical_series(10.0, [](double) { return 0.0; });
  const auto still = pdr::StationarityDetector().detect(values(s), 0.01);
  EXPECT_EQ(still_fraction(still, 0, still.size()), 1.0);
}

TEST(Stationarity, WalkingAndShakingAreNotStill) {
  // Walking: a_V swings +-0.45 m/s^2 (as smooth as the simulator's walker) at 1.8 steps/s; shaking:
  // +-3 m/s^2 at 6 Hz.
  const auto walk = vertical_series(10.0, [](double t) { return -0.45 * std::cos(2 * kPi * 1.8 * t); });
  const auto shake = vertical_series(10.0, [](double t) { return 3.0 * std::sin(2 * kPi * 6.0 * t); });
  EXPECT_EQ(still_fraction(pdr::StationarityDetector().detect(values(walk), 0.01), 0, 1000), 0.0);
  EXPECT_EQ(still_fraction(pdr::StationarityDetector().detect(values(shake), 0.01), 0, 1000), 0.0);
}

TEST(Stationarity, GyroscopeTellsASlowTurnFromStillness) {
  // A phone turned slowly in the hand: |a| is calm (noise only) but it rotates at 1 rad/s.
  const auto s = vertical_series(10.0, [](double) { return 0.0; });
  const std::vector<Eigen::Vector3d> gyro(s.size(), Eigen::Vector3d(0.0, 0.0, 1.0));
  const std::vector<Eigen::Vector3d> gyro_still(s.size(), Eigen::Vector3d(0.0, 0.0, 0.01));
  EXPECT_EQ(still_fraction(pdr::StationarityDetector().detect(values(s), 0.01, {}, gyro), 0, s.size()), 0.0);
  EXPECT_EQ(still_fraction(pdr::StationarityDetector().detect(values(s), 0.01, {}, gyro_still), 0, s.size()), 1.0);
  // Without the gyroscope the accelerometer alone decides: still.
  EXPECT_EQ(still_fraction(pdr::StationarityDetector().detect(values(s), 0.01), 0, s.size()), 1.0);
}

TEST(Stationarity, HysteresisHoldsThroughAKnock) {
  // 20 s still with a knock (a 0.5 m/s^2 dip for 0.05 s, then its rebound) every 2 s: the 1 s std
  // stays ~0.16 m/s^2 < the 0.2 m/s^2 exit threshold, so the phone stays still; the knocks are step
  // candidates (dips deeper than the 0.2 m/s^2 floor) and must be listed as suppressed, not counted.
  auto knock = [](double t) {
    const double u = std::fmod(t, 2.0);
    if (t < 1.0) return 0.0;
    return (u > 1.0 && u < 1.05) ? -0.5 : (u >= 1.05 && u < 1.1) ? 0.5 : 0.0;  // a dip and its rebound
  };
  const auto s = vertical_series(20.0, knock);
  const auto still = pdr::StationarityDetector().detect(values(s), 0.01);
  EXPECT_GT(still_fraction(still, 0, still.size()), 0.99);
  const auto r = pdr::PdrPipeline().run(s);
  EXPECT_EQ(r.track.steps().size(), 0u);
  EXPECT_GE(r.suppressed_steps.size(), 5u);
  // The paper's literal rule (no gait rules) sees no dip below 7.5 m/s^2 here either.
  pdr::PdrPipeline::Settings paper;
  paper.steps.adaptive = false;
  EXPECT_EQ(pdr::PdrPipeline(paper).run(s).track.steps().size(), 0u);
}

TEST(Gait, ShakenInPlaceIsNotAWalk) {
  // A phone shaken up and down at 5 Hz, +-4 m/s^2 (vigorous): every shake is a dip deeper than the
  // threshold, but 5 Hz is no gait (faster than 3.3 steps/s): no steps. Without the gait rules the
  // dip detector counts dips at up to one per 0.3 s (its shortest interval).
  const auto s = vertical_series(20.0, [](double t) { return 4.0 * std::sin(2 * kPi * 5.0 * t); });
  const auto r = pdr::PdrPipeline().run(s);
  std::printf("[gait] shaken 5 Hz for 20 s: %zu steps, %zu suppressed\n", r.track.steps().size(), r.suppressed_steps.size());
  EXPECT_EQ(r.track.steps().size(), 0u);
  pdr::PdrPipeline::Settings no_gait;
  no_gait.gait_rules = false;
  const std::size_t n_no_gait = pdr::PdrPipeline(no_gait).run(s).track.steps().size();
  std::printf("[gait] shaken 5 Hz, dip rule alone: %zu steps\n", n_no_gait);
  EXPECT_GT(n_no_gait, 30u);
}

TEST(Gait, SlowWalkSecondDipIsNotAStep) {
  // A slow walk, one step per 1.1 s, whose a_V has after each main dip (1.5 m/s^2) a second smaller
  // dip (0.8 m/s^2) 0.4 s later: one step each, not two.
  const double period = 1.1;
  auto dv = [&](double t) {
    const double u = std::fmod(t, period);
    auto bump = [](double x, double w) { return std::exp(-0.5 * x * x / (w * w)); };
    return -1.5 * bump(u - 0.3, 0.06) - 0.8 * bump(u - 0.7, 0.05) + 0.6 * bump(u - 0.5, 0.08) + 0.6 * bump(u - 0.95, 0.08);
  };
  const double duration = 44.0;
  const auto s = vertical_series(duration, dv, 0.02);
  const auto r = pdr::PdrPipeline().run(s);
  const double truth = std::floor(duration / period);
  std::printf("[gait] slow walk with double dips: %zu steps (truth %.0f), %zu suppressed\n", r.track.steps().size(), truth,
              r.suppressed_steps.size());
  // The first and last step may be lost to the window edges.
  EXPECT_NEAR(static_cast<double>(r.track.steps().size()), truth, 2.0);
  // Without the gait rules the second dip is counted too.
  pdr::PdrPipeline::Settings no_gait;
  no_gait.gait_rules = false;
  const double n_no_gait = static_cast<double>(pdr::PdrPipeline(no_gait).run(s).track.steps().size());
  std::printf("[gait] slow walk with double dips, dip rule alone: %.0f steps\n", n_no_gait);
  EXPECT_GT(n_no_gait, 1.6 * truth);
  // The period estimator sees one step per 1.1 s (not the 0.4 s between the two dips).
  const auto g = pdr::GaitPeriodEstimator().estimate(r.signals.vertical_mps2, r.signals.dt_s, r.signals.valid);
  EXPECT_NEAR(g.step_period_s[g.step_period_s.size() / 2], period, 0.03);
}

TEST(Gait, PeriodOfAPocketLikeStride) {
  // A phone in a trouser pocket: the stride (two steps, 1.08 s) repeats exactly, the two steps of it
  // differ (a deep dip of the leg carrying the phone, a shallow one of the other). The step period
  // is half the stride.
  const double stride = 1.08;
  auto dv = [&](double t) {
    const double u = std::fmod(t, stride);
    auto bump = [](double x, double w) { return std::exp(-0.5 * x * x / (w * w)); };
    return -5.0 * bump(u - 0.2, 0.08) + 6.0 * bump(u - 0.35, 0.04) - 1.5 * bump(u - 0.74, 0.05) + 2.0 * bump(u - 0.85, 0.05);
  };
  const auto s = vertical_series(30.0, dv, 0.05);
  const auto r = pdr::PdrPipeline().run(s);
  const auto g = pdr::GaitPeriodEstimator().estimate(r.signals.vertical_mps2, r.signals.dt_s, r.signals.valid);
  EXPECT_NEAR(g.step_period_s[g.step_period_s.size() / 2], 0.5 * stride, 0.03);
  const double truth = 2.0 * std::floor(30.0 / stride);
  std::printf("[gait] pocket-like stride: %zu steps (truth %.0f)\n", r.track.steps().size(), truth);
  EXPECT_NEAR(static_cast<double>(r.track.steps().size()), truth, 3.0);
}
