// SPDX-License-Identifier: MIT
// Carrier-phase continuity (gnss/carrier_continuity.hpp): each break reason on a synthetic series of
// one GPS satellite with L1 and L5 phases consistent with their Doppler, and the links of the real
// GSDC 2021 Pixel 5 drive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <canyon/gnss/carrier_continuity.hpp>
#include <canyon/gnss/constants.hpp>
#include <canyon/io/rinex_obs.hpp>

#include "test_data.hpp"

namespace {
using namespace canyon;
using gnss::CarrierBreak;

constexpr double kCarrierRate_mps = -412.0;  // range rate of the satellite (constant: the trapezoid is exact)
const gnss::SatId kCarrierSat{gnss::System::GPS, 5};

gnss::SignalObservation signal(gnss::SignalCode code, double freq_hz, double t_s) {
  gnss::SignalObservation o;
  o.sat = kCarrierSat;
  o.code = code;
  o.carrier_frequency_hz = freq_hz;
  const double range_m = 2.2e7 + kCarrierRate_mps * t_s;
  o.pseudorange_m = range_m;
  o.carrier_phase_cycles = range_m / o.wavelength_m() + 1234.0;  // plus an arbitrary integer ambiguity
  o.doppler_hz = -kCarrierRate_mps / o.wavelength_m();
  o.cn0_dbhz = 40.0;
  return o;
}

/// n epochs 1 s apart (times `t_s` when given), L1C and L5Q of one satellite each.
gnss::ObservationLog series(int n, std::vector<double> t_s = {}) {
  gnss::ObservationLog log;
  for (int k = 0; k < n; ++k) {
    const double t = t_s.empty() ? k : t_s[static_cast<std::size_t>(k)];
    gnss::ObsEpoch e;
    e.time = gnss::GpsTime::from_week_tow(2150, 100000.0 + t);
    log.begin_epoch(e);
    log.add(signal({'1', 'C'}, gnss::kFreqL1_hz, t));
    log.add(signal({'5', 'Q'}, gnss::kFreqL5_hz, t));
  }
  return log;
}

gnss::SignalObservation& at(gnss::ObservationLog& log, std::size_t epoch, int which) {
  return log.signals[log.epochs[epoch].first + static_cast<std::size_t>(which)];
}

std::vector<std::size_t> all_epochs(const gnss::ObservationLog& log) {
  std::vector<std::size_t> v(log.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

/// Status of the link of signal `which` (0: L1, 1: L5) from epoch t − 1 to t.
CarrierBreak status(const gnss::CarrierLinkSeries& s, std::size_t t, int which) {
  EXPECT_EQ(s.end_of(t) - s.begin_of(t), 2u);
  return s.links[s.begin_of(t) + static_cast<std::size_t>(which)].status;
}

}  // namespace

TEST(CarrierContinuity, ConsistentPhaseAndDopplerAreContinuous) {
  const gnss::ObservationLog log = series(6);
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(s.counts.continuous(), 10u);
  EXPECT_EQ(s.counts.broken(), 0u);
  EXPECT_EQ(s.end_of(0), 0u);  // nothing before the first epoch
  for (const gnss::CarrierLink& l : s.links) {
    EXPECT_NEAR(l.delta_phase_m, kCarrierRate_mps, 1e-6);
    EXPECT_NEAR(l.doppler_misfit_m(), 0.0, 1e-6);
    // 5 σ of the trapezoid (σ_ṙ 0.1 m/s at both ends, Δt 1 s) + 2 m/s³ · 1 s³ / 12
    EXPECT_NEAR(l.doppler_threshold_m, 5.0 * 0.5 * std::hypot(0.1, 0.1) + 2.0 / 12.0, 1e-12);
  }
}

TEST(CarrierContinuity, SlipOfFiveCyclesFailsTheDopplerTest) {
  gnss::ObservationLog log = series(6);
  for (std::size_t k = 3; k < 6; ++k) at(log, k, 0).carrier_phase_cycles += 5.0;  // 0.95 m from epoch 3 on
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(status(s, 3, 0), CarrierBreak::DopplerMismatch);
  EXPECT_EQ(status(s, 3, 1), CarrierBreak::None);  // L5 is intact (and the GF test skips a broken partner)
  EXPECT_EQ(status(s, 4, 0), CarrierBreak::None);  // the new ambiguity continues
  EXPECT_EQ(s.counts.of(CarrierBreak::DopplerMismatch), 1u);
}

TEST(CarrierContinuity, SlipOfOneCycleIsFoundByTheGeometryFreeTest) {
  gnss::ObservationLog log = series(6);
  for (std::size_t k = 2; k < 6; ++k) at(log, k, 0).carrier_phase_cycles -= 1.0;  // 0.19 m: below the Doppler threshold
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(status(s, 2, 0), CarrierBreak::GeometryFree);
  EXPECT_EQ(status(s, 2, 1), CarrierBreak::GeometryFree);  // which carrier slipped is unknown: both break
  EXPECT_TRUE(std::isfinite(s.links[s.begin_of(2)].doppler_misfit_m()));
  EXPECT_LT(std::fabs(s.links[s.begin_of(2)].doppler_misfit_m()), s.links[s.begin_of(2)].doppler_threshold_m);
  EXPECT_EQ(s.counts.continuous(), 8u);
}

TEST(CarrierContinuity, AndroidAdrStateBitsBreakTheLink) {
  gnss::ObservationLog log = series(8);
  for (auto& o : log.signals) o.adr_state = gnss::detail::kAdrValid;
  at(log, 2, 0).adr_state |= gnss::detail::kAdrReset;
  at(log, 4, 0).adr_state |= gnss::detail::kAdrCycleSlip;
  at(log, 6, 0).adr_state = 0x10;  // HALF_CYCLE_REPORTED without VALID
  at(log, 5, 1).adr_state |= gnss::detail::kAdrHalfCycleReported;  // ... without RESOLVED
  at(log, 7, 1).adr_state |= gnss::detail::kAdrHalfCycleReported | gnss::detail::kAdrHalfCycleResolved;
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(status(s, 2, 0), CarrierBreak::AdrReset);
  EXPECT_EQ(status(s, 3, 0), CarrierBreak::None);
  EXPECT_EQ(status(s, 4, 0), CarrierBreak::AdrCycleSlip);
  EXPECT_EQ(status(s, 6, 0), CarrierBreak::AdrNotValid);
  EXPECT_EQ(status(s, 7, 0), CarrierBreak::AdrNotValid);  // the earlier epoch's state counts too
  EXPECT_EQ(status(s, 5, 1), CarrierBreak::HalfCycle);
  EXPECT_EQ(status(s, 6, 1), CarrierBreak::HalfCycle);
  EXPECT_EQ(status(s, 7, 1), CarrierBreak::None);  // reported and resolved: usable
  EXPECT_EQ(status(s, 4, 1), CarrierBreak::None);
}

TEST(CarrierContinuity, RinexLossOfLockAndHalfCycleIndicators) {
  gnss::ObservationLog log = series(6);
  at(log, 2, 0).lli[1] = 1;  // loss of lock before epoch 2
  at(log, 4, 1).lli[1] = 2;  // half-cycle ambiguity at epoch 4
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(status(s, 2, 0), CarrierBreak::LossOfLock);
  EXPECT_EQ(status(s, 3, 0), CarrierBreak::None);  // LLI bit 0 at the earlier epoch does not matter
  EXPECT_EQ(status(s, 4, 1), CarrierBreak::HalfCycle);
  EXPECT_EQ(status(s, 5, 1), CarrierBreak::HalfCycle);
  EXPECT_EQ(s.counts.of(CarrierBreak::LossOfLock), 1u);
  EXPECT_EQ(s.counts.of(CarrierBreak::HalfCycle), 2u);
}

TEST(CarrierContinuity, NoPhaseIntervalAndClockReset) {
  gnss::ObservationLog log = series(6, {0.0, 1.0, 2.0, 6.0, 7.0, 8.0});
  at(log, 1, 1).carrier_phase_cycles = 0.0;  // the converters' placeholder of an invalid ADR
  const std::vector<std::uint8_t> reset{0, 0, 0, 0, 0, 1};
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), reset);
  EXPECT_EQ(status(s, 1, 1), CarrierBreak::NoPhase);
  EXPECT_EQ(status(s, 2, 1), CarrierBreak::NoPhase);
  EXPECT_EQ(status(s, 3, 0), CarrierBreak::Interval);  // 4 s > max_interval_s
  EXPECT_EQ(status(s, 4, 0), CarrierBreak::None);
  EXPECT_EQ(status(s, 5, 0), CarrierBreak::ClockReset);
  EXPECT_EQ(s.counts.continuous() + s.counts.broken(), s.links.size());
}

TEST(CarrierContinuity, MissingDopplerLeavesTheLinkUntestedOrUsesTheOtherRate) {
  gnss::ObservationLog log = series(4);
  at(log, 1, 0).doppler_hz = NAN;
  at(log, 2, 0).doppler_hz = NAN;
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(log, all_epochs(log), {});
  EXPECT_EQ(status(s, 1, 0), CarrierBreak::None);
  EXPECT_NEAR(s.links[s.begin_of(1)].doppler_delta_m, kCarrierRate_mps, 1e-6);  // epoch 0's rate alone
  EXPECT_NEAR(s.links[s.begin_of(1)].doppler_threshold_m, 5.0 * 0.1 + 2.0 / 12.0, 1e-12);
  EXPECT_TRUE(std::isnan(s.links[s.begin_of(2)].doppler_delta_m));  // neither epoch has a rate
  EXPECT_EQ(s.counts.doppler_untested, 1u);
}

#ifdef CANYON_GNSS_PIXEL5_OBS
// The GSDC 2021 Pixel 5 drive (GPS and Galileo L1 + L5 phases, 1 Hz, RINEX from GnssLogger).
TEST(CarrierContinuity, Pixel5DriveHasContinuousLinksThatAgreeWithTheDoppler) {
  const io::RinexObsFile f = io::read_rinex_obs(CANYON_GNSS_PIXEL5_OBS);
  const std::vector<std::size_t> idx = all_epochs(f.log);
  gnss::CarrierContinuitySettings untested;  // the Doppler and geometry-free tests off: their raw inputs
  untested.doppler_k_sigma = untested.gf_k_sigma = 1e9;
  const gnss::CarrierLinkSeries raw = gnss::carrier_link_series(f.log, idx, {}, untested);
  const gnss::CarrierLinkSeries s = gnss::carrier_link_series(f.log, idx, {});
  // ~1 800 epochs of ~20 phase-carrying signals: most links continuous, LLI bit 0 and half cycles seen
  EXPECT_GT(s.counts.continuous(), 20000u) << s.counts.report();
  EXPECT_GT(s.counts.of(CarrierBreak::LossOfLock), 1000u);
  EXPECT_GT(s.counts.of(CarrierBreak::HalfCycle), 500u);
  // the tests remove only the tail: fewer than 10 % of the links the receiver calls continuous
  EXPECT_GT(s.counts.continuous(), raw.counts.continuous() * 9 / 10);
  EXPECT_GT(s.counts.of(CarrierBreak::DopplerMismatch), 0u);
  EXPECT_GT(s.counts.of(CarrierBreak::GeometryFree), 0u);
  // the phone's Doppler predicts its phase change to decimetres: median |λΔΦ − ∫ṙ| below 0.3 m
  // (a time-tag or sign error would give metres), and the geometry-free phase moves by < 2 cm a second
  std::vector<double> misfit, gf;
  for (std::size_t t = 1; t < idx.size(); ++t)
    for (std::size_t i = raw.begin_of(t); i < raw.end_of(t); ++i) {
      const gnss::CarrierLink& a = raw.links[i];
      if (!a.continuous()) continue;
      if (std::isfinite(a.doppler_delta_m)) misfit.push_back(std::fabs(a.doppler_misfit_m()));
      for (std::size_t j = i + 1; j < raw.end_of(t); ++j)
        if (raw.links[j].sat == a.sat && raw.links[j].continuous() && raw.links[j].code.band != a.code.band)
          gf.push_back(std::fabs(a.delta_phase_m - raw.links[j].delta_phase_m));
    }
  ASSERT_GT(misfit.size(), 10000u);
  ASSERT_GT(gf.size(), 3000u);
  std::sort(misfit.begin(), misfit.end());
  std::sort(gf.begin(), gf.end());
  const auto pct = [](const std::vector<double>& v, double p) { return v[static_cast<std::size_t>(p * (v.size() - 1))]; };
  // the distributions the thresholds were set from (docs/tdcp.md)
  std::printf("Doppler misfit of %zu links: P50 %.3f m, P99 %.3f m; geometry-free change of %zu pairs: P50 %.4f m, "
              "P99 %.4f m\ncarrier links: %s\n",
              misfit.size(), pct(misfit, 0.5), pct(misfit, 0.99), gf.size(), pct(gf, 0.5), pct(gf, 0.99),
              s.counts.report().c_str());
  EXPECT_LT(pct(misfit, 0.5), 0.3);
  EXPECT_LT(pct(gf, 0.5), 0.02);
}
#endif
