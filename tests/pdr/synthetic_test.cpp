// SPDX-License-Identifier: MIT
// The whole PDR pipeline on synthetic walks whose every step is known (synthetic_walk.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <canyon/pdr/pdr_pipeline.hpp>
#include "synthetic_walk.hpp"
#include "test_data.hpp"

using canyon::pdr::HeadingReference;
using canyon::pdr::HeadingSource;
using canyon::pdr::PdrPipeline;
using canyon::pdr::test::SyntheticWalk;

namespace {
using canyon::test::kDeg;


double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

}  // namespace

// Step count at every supported rate: exactly the synthetic steps. The walk starts and ends on a
// vertical peak, so no half step at either end can be miscounted: the tolerance is zero.
class StepCountAtRate : public ::testing::TestWithParam<double> {};

TEST_P(StepCountAtRate, CountsEveryStepOfAHandHeldWalk) {
  SyntheticWalk w;
  w.rate_hz = GetParam();
  w.a_vertical_mps2 = 1.0;  // hand-held: a_V between 8.8 and 10.8 m/s^2
  const auto r = PdrPipeline().run(w.make());
  EXPECT_EQ(static_cast<int>(r.track.steps().size()), w.true_steps()) << "rate " << w.rate_hz;
  EXPECT_EQ(r.report.accel.gaps, 0u);
}

INSTANTIATE_TEST_SUITE_P(Rates, StepCountAtRate, ::testing::Values(20.0, 50.0, 100.0, 166.0, 200.0, 500.0));

class StepCountAtCadence : public ::testing::TestWithParam<double> {};

TEST_P(StepCountAtCadence, KnownCadenceIsRecovered) {
  SyntheticWalk w;
  w.cadence_hz = GetParam();
  const auto r = PdrPipeline().run(w.make());
  ASSERT_EQ(static_cast<int>(r.track.steps().size()), w.true_steps());
  // Median step interval = 1 / cadence to one grid sample (10 ms at 100 Hz).
  std::vector<double> dt;
  for (const auto& s : r.track.steps()) dt.push_back(s.t - s.t_begin);
  EXPECT_NEAR(median(dt), 1.0 / w.cadence_hz, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Cadences, StepCountAtCadence, ::testing::Values(1.2, 1.6, 2.0, 2.5, 3.0));

TEST(Steps, NoneForAPhoneLyingStill) {
  for (double noise : {0.02, 0.05, 0.1}) {  // good to poor phone accelerometers, m/s^2 per sample
    SyntheticWalk w;
    w.a_vertical_mps2 = w.a_forward_mps2 = w.a_lateral_mps2 = 0.0;
    w.accel_noise_mps2 = noise;
    w.pitch_rad = 0.02;  // on a table
    w.duration_s = 120.0;
    const auto r = PdrPipeline().run(w.make());
    EXPECT_EQ(r.track.steps().size(), 0u) << "noise " << noise;
  }
}

TEST(Steps, PaperFixedThresholdNeedsAPocketSizedSignal) {
  // Literal paper rule: a dip below 7.5 m/s^2. A pocket-like a_V (g +- 4 m/s^2) passes it on every
  // step; a hand-held a_V (g +- 1 m/s^2) never does: this is why canyon's default is adaptive.
  PdrPipeline::Settings s;
  s.steps.adaptive = false;
  SyntheticWalk pocket;
  pocket.a_vertical_mps2 = 4.0;
  EXPECT_EQ(static_cast<int>(PdrPipeline(s).run(pocket.make()).track.steps().size()), pocket.true_steps());
  SyntheticWalk hand;
  hand.a_vertical_mps2 = 1.0;
  EXPECT_EQ(PdrPipeline(s).run(hand.make()).track.steps().size(), 0u);
  // The adaptive rule counts both.
  EXPECT_EQ(static_cast<int>(PdrPipeline().run(pocket.make()).track.steps().size()), pocket.true_steps());
  EXPECT_EQ(static_cast<int>(PdrPipeline().run(hand.make()).track.steps().size()), hand.true_steps());
}

TEST(Stride, WeinbergLengthOfTheSyntheticSteps) {
  // a_V peak-to-peak is 2 A_v = 4 m/s^2 before eq. (8); the filter (tau = 39 ms) scales a 1.8 Hz
  // sinusoid by 1/sqrt(1 + (2 pi f tau)^2) = 0.915, and l by 0.915^(1/4) = 0.978; noise peaks
  // (0.05 m/s^2 on 4) add less than 1%: expected 0.978 K (2 A_v)^(1/4), 1.5% tolerance.
  SyntheticWalk w;
  const auto r = PdrPipeline().run(w.make());
  ASSERT_EQ(static_cast<int>(r.track.steps().size()), w.true_steps());
  const double tau = 0.02 / std::log(1.0 / 0.6), wt = 2.0 * M_PI * w.cadence_hz * tau;
  const double expected = PdrPipeline::Settings{}.stride.k * std::pow(2.0 * w.a_vertical_mps2 / std::sqrt(1.0 + wt * wt), 0.25);
  std::vector<double> l;
  for (const auto& s : r.track.steps()) l.push_back(s.length_m);
  EXPECT_NEAR(median(l), expected, 0.015 * expected);
  EXPECT_NEAR(r.track.total_distance_m(), w.true_steps() * expected, 0.015 * w.true_steps() * expected);
  // Each step carries its feature: K x feature is its length (no clamp is reached here), and
  // calibrating on the walked distance the steps add up to gives the K they were made with.
  const double k = PdrPipeline::Settings{}.stride.k;
  for (const auto& s : r.track.steps()) EXPECT_NEAR(k * s.feature, s.length_m, 1e-12);
  EXPECT_NEAR(WeinbergStrideLength::calibrate(r.track.features(), r.track.total_distance_m()), k, 1e-12);
  EXPECT_NEAR(WeinbergStrideLength::calibrate(r.track.features(), 1.1 * r.track.total_distance_m()), 1.1 * k, 1e-12);
}

// A straight walk's heading, magnetometer on, for several walking directions and ways of holding
// the phone: within 3 degrees (the synthetic signals are noise-limited to ~1 degree; 3 leaves room for
// the PCA's finite window).
struct HeadingCase {
  double heading_deg, device_offset_deg, declination_deg;
};
class StraightWalkHeading : public ::testing::TestWithParam<HeadingCase> {};

TEST_P(StraightWalkHeading, RecoveredWithinThreeDegrees) {
  const HeadingCase c = GetParam();
  SyntheticWalk w;
  w.heading_rad = c.heading_deg * kDeg;
  w.device_yaw_offset_rad = c.device_offset_deg * kDeg;
  w.declination_rad = c.declination_deg * kDeg;
  PdrPipeline::Settings s;
  s.declination_rad = w.declination_rad;
  s.heading.use_pca = true;
  const auto r = PdrPipeline(s).run(w.make());
  ASSERT_EQ(r.track.heading_reference(), HeadingReference::true_north);
  ASSERT_EQ(static_cast<int>(r.track.steps().size()), w.true_steps());
  std::vector<double> err;
  std::size_t pca = 0;
  for (const auto& st : r.track.steps()) {
    err.push_back(std::abs(canyon::pdr::wrap_pi(st.heading_rad - w.heading_rad)));
    pca += st.heading_source == HeadingSource::pca ? 1 : 0;
  }
  EXPECT_LT(median(err), 3.0 * kDeg);
  // Every step but those whose PCA window reaches into the standing parts is a PCA step.
  EXPECT_GE(pca + 4, r.track.steps().size());
  // No forward/backward confusion anywhere (the steps at either end of the walk, whose PCA window
  // reaches into standing still, are the least accurate: ~10 degrees).
  for (double e : err) EXPECT_LT(e, 20.0 * kDeg);
  // The walked displacement points the same way.
  const auto d = r.track.displacement(r.track.steps().front().t_begin, r.track.steps().back().t);
  EXPECT_LT(std::abs(canyon::pdr::wrap_pi(std::atan2(d.delta_m.x(), d.delta_m.y()) - w.heading_rad)), 2.0 * kDeg);
}

INSTANTIATE_TEST_SUITE_P(Headings, StraightWalkHeading,
                         ::testing::Values(HeadingCase{0, 0, 0}, HeadingCase{60, 0, 0}, HeadingCase{135, 30, 0},
                                           HeadingCase{250, -40, 0}, HeadingCase{300, 0, 12}, HeadingCase{20, 90, -8}));

TEST(Heading, DeclinationFromTheWorldMagneticModel) {
  // Walk at Boulder (WMM2025: D = +7.70 deg on 2025-08-28) with the synthetic field turned by that
  // declination; the pipeline is given only the position.
  const canyon::gnss::Geodetic where{40.0967 * kDeg, -105.1472 * kDeg, 1601.0};
  const auto t0 = canyon::gnss::GpsTime::from_calendar(2025, 8, 28, 17, 30, 0.0, canyon::gnss::TimeScale::UTC);
  SyntheticWalk w;
  w.heading_rad = 100 * kDeg;
  w.declination_rad = canyon::pdr::WorldMagneticModel::field(where, t0).declination_rad;
  auto log = w.make();
  log.accel_mps2.origin = log.mag_ut.origin = t0;
  PdrPipeline::Settings s;
  s.position_ecef_m = canyon::gnss::geodetic_to_ecef(where);
  const auto r = PdrPipeline(s).run(log);
  ASSERT_TRUE(r.report.declination_rad);
  EXPECT_NEAR(*r.report.declination_rad / kDeg, 7.70, 0.01);
  EXPECT_EQ(r.track.heading_reference(), HeadingReference::true_north);
  std::vector<double> err;
  for (const auto& st : r.track.steps()) err.push_back(std::abs(canyon::pdr::wrap_pi(st.heading_rad - w.heading_rad)));
  EXPECT_LT(median(err), 3.0 * kDeg);
}

TEST(Heading, WithoutMagnetometerIsDeviceRelativeButStepsAndLengthsAreUnchanged) {
  SyntheticWalk w;
  w.heading_rad = 70 * kDeg;
  const auto with_mag = PdrPipeline().run(w.make());
  w.with_magnetometer = false;
  const auto no_mag = PdrPipeline().run(w.make());
  EXPECT_EQ(no_mag.track.heading_reference(), HeadingReference::device);
  ASSERT_EQ(no_mag.track.steps().size(), with_mag.track.steps().size());
  EXPECT_NEAR(no_mag.track.total_distance_m(), with_mag.track.total_distance_m(), 1e-6 * with_mag.track.total_distance_m());
  // Device frame: "North" is the phone's y axis on the horizontal, which the walker holds pointing
  // forward (device_yaw_offset 0): headings are near 0 in that frame.
  std::vector<double> h;
  for (const auto& st : no_mag.track.steps()) h.push_back(std::abs(canyon::pdr::wrap_pi(st.heading_rad)));
  EXPECT_LT(median(h), 3.0 * kDeg);
}

TEST(Heading, DeviceAxisModeUsesTheMagnetometerHeadingOfThePhone) {
  SyntheticWalk w;
  w.heading_rad = 200 * kDeg;
  w.device_yaw_offset_rad = 0.0;  // phone pointing the way the walker goes
  PdrPipeline::Settings s;
  s.heading.use_pca = false;
  const auto r = PdrPipeline(s).run(w.make());
  ASSERT_EQ(static_cast<int>(r.track.steps().size()), w.true_steps());
  for (const auto& st : r.track.steps()) {
    EXPECT_EQ(st.heading_source, HeadingSource::device_axis);
    // Magnetometer noise 0.3 uT on a 20 uT horizontal field after eq. (9): well under 3 degrees.
    EXPECT_NEAR(canyon::pdr::wrap_pi(st.heading_rad - w.heading_rad), 0.0, 3.0 * kDeg);
  }
}

TEST(Heading, StandingStepsFallBackToTheMagnetometer) {
  // Shuffling on the spot: vertical bounce but no forward/lateral acceleration, so PCA has nothing
  // to work with; the heading must come from the device azimuth (phone y axis = 40 deg).
  SyntheticWalk w;
  w.a_forward_mps2 = 0.0;
  w.a_lateral_mps2 = 0.0;
  w.heading_rad = 40 * kDeg;
  PdrPipeline::Settings s;
  s.heading.use_pca = true;
  const auto r = PdrPipeline(s).run(w.make());
  ASSERT_GT(r.track.steps().size(), 50u);
  for (const auto& st : r.track.steps()) {
    EXPECT_EQ(st.heading_source, HeadingSource::device_only);
    EXPECT_NEAR(canyon::pdr::wrap_pi(st.heading_rad - w.heading_rad), 0.0, 3.0 * kDeg);
    EXPECT_LT(st.quality, 0.5);
  }
}

TEST(Displacement, PartialStepsAddUpAndScaleWithTime) {
  SyntheticWalk w;
  w.heading_rad = 30 * kDeg;
  const auto r = PdrPipeline().run(w.make());
  const auto& tr = r.track;
  ASSERT_GT(tr.steps().size(), 10u);
  const auto& st = tr.steps()[5];
  const auto t0 = st.t_begin, t1 = st.t;
  const auto mid = t0 + 0.3 * (t1 - t0);
  const auto a = tr.displacement(t0, mid), b = tr.displacement(mid, t1), ab = tr.displacement(t0, t1);
  EXPECT_NEAR((a.delta_m + b.delta_m - ab.delta_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(a.delta_m.norm(), 0.3 * st.length_m, 1e-9);
  EXPECT_NEAR(ab.steps, 1.0, 1e-12);
  // Reverse interval.
  EXPECT_NEAR((tr.displacement(t1, t0).delta_m + ab.delta_m).norm(), 0.0, 1e-12);
  // GNSS-epoch-like 1 s intervals tile the walk exactly.
  const auto start = r.signals.origin + r.signals.t0_s;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 61; ++k) sum += tr.displacement(start + k, start + k + 1).delta_m;
  EXPECT_NEAR((sum - tr.displacement(start, start + 61).delta_m).norm(), 0.0, 1e-9);
}

TEST(Robustness, UnsortedDuplicatedNonFiniteSamplesAndGapsAreRepairedAndCounted) {
  SyntheticWalk w;
  auto clean = w.make();
  const auto ref = PdrPipeline().run(clean);
  auto dirty = clean;
  auto& a = dirty.accel_mps2;
  std::mt19937 rng(7);
  // 1% of samples swapped with their neighbour (out of order), 1% duplicated, 5 NaN samples.
  const std::size_t n = a.size();
  std::size_t swaps = 0;
  for (std::size_t i = 10; i + 1 < n; i += 100) {
    std::swap(a.t_s[i], a.t_s[i + 1]);
    std::swap(a.value[i], a.value[i + 1]);
    ++swaps;
  }
  std::size_t dups = 0;
  for (std::size_t i = 55; i < n; i += 100) {
    a.t_s.push_back(a.t_s[i]);
    a.value.push_back(a.value[i]);
    ++dups;
  }
  for (std::size_t i = 1000; i < 1005; ++i) a.value[i].x() = NAN;
  const auto r = PdrPipeline().run(dirty);
  EXPECT_EQ(r.report.accel.duplicates, dups);
  EXPECT_EQ(r.report.accel.non_finite, 5u);
  EXPECT_GE(r.report.accel.out_of_order, swaps);  // each swap, plus the appended duplicates
  EXPECT_EQ(r.track.steps().size(), ref.track.steps().size());

  // A 3 s hole in the middle of the walk: counted as a gap; no step inside or across it.
  auto gappy = clean;
  auto& g = gappy.accel_mps2;

  {
    std::vector<double> t;
    std::vector<Eigen::Vector3d> v;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (g.t_s[i] < 30.0 || g.t_s[i] > 33.0) {
        t.push_back(g.t_s[i]);
        v.push_back(g.value[i]);
      }
    g.t_s = t;
    g.value = v;
  }
  const auto rg = PdrPipeline().run(gappy);
  EXPECT_EQ(rg.report.accel.gaps, 1u);
  EXPECT_NEAR(rg.report.accel.max_gap_s, 3.0, 0.02);
  for (const auto& st : rg.track.steps()) {
    const double tb = st.t_begin - rg.signals.origin, te = st.t - rg.signals.origin;
    EXPECT_FALSE(te > 30.0 && tb < 33.0) << "step " << tb << ".." << te << " overlaps the gap";
  }
  // Steps lost: those in the gap (3 s x 1.8 /s) plus at most one re-arming step on each side.
  EXPECT_NEAR(static_cast<double>(rg.track.steps().size()), ref.track.steps().size() - 3.0 * w.cadence_hz, 3.0);
}

TEST(Robustness, SaturatedSamplesAreCountedAndTheirStepsFlagged) {
  SyntheticWalk w;
  w.a_vertical_mps2 = 12.0;  // violent bounce: specific force up to 2.2 g
  w.pitch_rad = 0.0;
  w.roll_rad = 0.0;
  auto log = w.make();
  for (auto& v : log.accel_mps2.value)
    for (int c = 0; c < 3; ++c) v[c] = std::clamp(v[c], -19.6133, 19.6133);  // a 2 g accelerometer
  const auto r = PdrPipeline().run(log);
  EXPECT_GT(r.report.accel.saturated, 100u);
  ASSERT_GT(r.track.steps().size(), 50u);
  std::size_t flagged = 0;
  for (const auto& st : r.track.steps()) flagged += st.saturated ? 1 : 0;
  EXPECT_GE(flagged + 2, r.track.steps().size());
  EXPECT_EQ(r.report.saturated_steps, flagged);
}
