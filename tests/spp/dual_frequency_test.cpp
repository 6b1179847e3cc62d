// SPDX-License-Identifier: MIT
// The dual-frequency ionosphere (gnss/dual_frequency_ionosphere.hpp) on the Nagoya geodetic receiver
// (static, RTK-surveyed, GPS L1/L2/L5, Galileo E1/E5a/E5b, BeiDou B1I/B2I/B3I; June 2024, near the
// solar maximum, when the Klobuchar residual dominates its single-point error) and the Pixel 5 drive.
// The references are independent of the estimator: the surveyed position, and the carrier phases,
// whose geometry-free combination follows the change of the ionosphere to millimetres.

#include "spp_datasets.hpp"

#include <canyon/gnss/dual_frequency_ionosphere.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace {

using namespace canyon;

#if CANYON_SPP_HAVE_XZ

gnss::SppSettings dual_settings(const spp_test::Dataset& d) {
  gnss::SppSettings s = spp_test::settings_for(d);
  s.ionosphere = gnss::IonosphereModel::DualFrequency;
  return s;
}

TEST(DualFrequencyIonosphere, NagoyaCloserToTheSurveyedPosition) {
  const spp_test::Dataset d = spp_test::load_dataset("nagoya-septentrio-static");
  const auto klob = gnss::solve_spp(d.log, d.nav.ephemerides, spp_test::settings_for(d));
  const auto dual = gnss::solve_spp(d.log, d.nav.ephemerides, dual_settings(d));
  ASSERT_EQ(dual.size(), d.log.size());
  const spp_test::ErrorStats k = spp_test::evaluate(d, klob), f = spp_test::evaluate(d, dual);
  std::size_t with_estimate = 0, used = 0;
  for (const auto& r : dual)
    for (const auto& m : r.measurements)
      if (m.used) {
        ++used;
        if (std::isfinite(m.dual_frequency_iono_l1_m)) ++with_estimate;
      }
  std::printf("Nagoya SPP: Klobuchar horizontal RMSE %.2f m, vertical %.2f m; dual-frequency %.2f m, %.2f m; "
              "%zu of %zu used measurements with a dual-frequency delay\n",
              k.h_rmse_m, k.v_rmse_m, f.h_rmse_m, f.v_rmse_m, with_estimate, used);
  EXPECT_EQ(f.with_solution, d.log.size());
  // GPS, Galileo and BeiDou have pairs with broadcast group delays; GLONASS keeps Klobuchar.
  EXPECT_GT(with_estimate, used / 2);
  // Klobuchar leaves a steady 2.5 m north offset here (spp_test: SppData.NagoyaSeptentrioStatic):
  // half of 7-15 m slant delays. With each satellite's own delay that offset goes; what stays is
  // broadcast orbit and clock error (~1 m signal-in-space) and the fit's noise.
  EXPECT_LT(f.h_rmse_m, 0.6 * k.h_rmse_m);
  EXPECT_LT(f.h_rmse_m, 1.5);
  EXPECT_LT(f.v_rmse_m, k.v_rmse_m);
}

/// Against the carrier phases: on an arc of continuous phase, (λ_1 Φ_1 − λ_5 Φ_5) / k is the L1
/// delay plus a constant (the ambiguities and phase biases) with mm noise. With the constant taken
/// out (the arc's mean difference), what is left of (code delay − phase delay) is the error of the
/// code-derived delay's variation: for the raw geometry-free code of each epoch and for the
/// estimator's fitted value. GPS L1 C/A + L5Q, the pair the estimator uses for those satellites.
TEST(DualFrequencyIonosphere, NagoyaFollowsTheCarrierPhase) {
  const spp_test::Dataset d = spp_test::load_dataset("nagoya-septentrio-static");
  const gnss::SppSettings s = dual_settings(d);
  const gnss::DualFrequencyIonosphere iono = gnss::estimate_dual_frequency_ionosphere(d.log, d.nav.ephemerides, s, nullptr);
  ASSERT_GT(iono.size(), 0u);
  const double fa = gnss::kFreqL1_hz, fb = gnss::kFreqL5_hz, c = gnss::kSpeedOfLight_mps;
  const double k = fa * fa * (1.0 / (fb * fb) - 1.0 / (fa * fa));
  struct Sample {
    double raw, fitted, phase;
  };
  std::map<int, std::vector<std::vector<Sample>>> arcs;  // satellite -> arcs of continuous phase
  std::map<int, std::size_t> last_epoch;
  for (std::size_t e = 0; e < d.log.size(); ++e) {
    for (const auto& a : d.log.signals_of(e)) {
      if (a.sat.system != gnss::System::GPS || a.code != gnss::SignalCode{'1', 'C'}) continue;
      const gnss::SignalObservation* b = d.log.find(e, a.sat, gnss::SignalCode{'5', 'Q'});
      const gnss::IonosphereEstimate* est = iono.find(e, a.sat);
      if (!b || !est || est->second_band != '5' || !a.has_carrier_phase() || !b->has_carrier_phase()) continue;
      const gnss::EphemerisRef ref = d.nav.ephemerides.find(a.sat, d.log.epochs[e].time);
      ASSERT_TRUE(ref);
      const int slot = gnss::dense_index(a.sat);
      auto& v = arcs[slot];
      const bool slip = (a.lli[1] & 1) || (b->lli[1] & 1);
      if (v.empty() || slip || last_epoch[slot] + 1 != e) v.emplace_back();
      last_epoch[slot] = e;
      const double raw = ((b->pseudorange_m - c * gnss::group_delay_s(ref, gnss::Band::L5)) -
                          (a.pseudorange_m - c * gnss::group_delay_s(ref, gnss::Band::L1))) / k;
      const double phase = (a.carrier_phase_cycles * c / fa - b->carrier_phase_cycles * c / fb) / k;
      v.back().push_back({raw, est->l1_delay_m, phase});
    }
  }
  double s_raw = 0.0, s_fit = 0.0;
  std::size_t n = 0, used_arcs = 0;
  for (const auto& [slot, list] : arcs)
    for (const auto& arc : list) {
      if (arc.size() < 120) continue;  // a constant that is well determined
      double m_raw = 0.0, m_fit = 0.0;
      for (const Sample& x : arc) {
        m_raw += x.raw - x.phase;
        m_fit += x.fitted - x.phase;
      }
      m_raw /= static_cast<double>(arc.size());
      m_fit /= static_cast<double>(arc.size());
      for (const Sample& x : arc) {
        s_raw += (x.raw - x.phase - m_raw) * (x.raw - x.phase - m_raw);
        s_fit += (x.fitted - x.phase - m_fit) * (x.fitted - x.phase - m_fit);
      }
      n += arc.size();
      ++used_arcs;
    }
  ASSERT_GT(used_arcs, 3u);
  const double rms_raw = std::sqrt(s_raw / static_cast<double>(n)), rms_fit = std::sqrt(s_fit / static_cast<double>(n));
  std::printf("Nagoya GPS L1/L5, %zu arcs, %zu epochs: L1 delay against the carrier phases, RMS %.3f m raw code, "
              "%.3f m fitted\n", used_arcs, n, rms_raw, rms_fit);
  // The fit must remove most of the code noise and multipath that the raw geometry-free code carries
  // (it averages ~120 samples, of which multipath keeps tens correlated), without bending away from
  // the ionosphere's own change, which the phase shows.
  EXPECT_LT(rms_fit, 0.5 * rms_raw);
}

TEST(DualFrequencyIonosphere, OneCarrierSatellitesHaveNoEstimate) {
  const spp_test::Dataset d = spp_test::load_dataset("nagoya-septentrio-static");
  const gnss::SppSettings s = dual_settings(d);
  const gnss::DualFrequencyIonosphere iono = gnss::estimate_dual_frequency_ionosphere(d.log, d.nav.ephemerides, s, nullptr);
  std::size_t glonass = 0, gps = 0;
  for (std::size_t e = 0; e < d.log.size(); ++e)
    for (const auto& o : d.log.signals_of(e)) {
      if (o.sat.system == gnss::System::GLONASS && iono.find(e, o.sat)) ++glonass;
      if (o.sat.system == gnss::System::GPS && iono.find(e, o.sat)) ++gps;
    }
  EXPECT_EQ(glonass, 0u);  // FDMA: not paired
  EXPECT_GT(gps, 0u);
  EXPECT_EQ(iono.level_shift_m(gnss::System::GPS, '5'), 0.0);  // no Klobuchar fixes given: no level
  EXPECT_EQ(iono.find(d.log.size(), gnss::SatId{gnss::System::GPS, 1}), nullptr);
}

TEST(DualFrequencyIonosphere, Pixel5DriveUsesTheL5Satellites) {
  const spp_test::Dataset d = spp_test::load_dataset("gsdc2021-pixel5-mtv");
  const auto klob = gnss::solve_spp(d.log, d.nav.ephemerides, spp_test::settings_for(d));
  const auto dual = gnss::solve_spp(d.log, d.nav.ephemerides, dual_settings(d));
  const spp_test::ErrorStats k = spp_test::evaluate(d, klob), f = spp_test::evaluate(d, dual);
  std::size_t with = 0, used = 0;
  for (const auto& r : dual)
    for (const auto& m : r.measurements)
      if (m.used) {
        ++used;
        with += std::isfinite(m.dual_frequency_iono_l1_m) ? 1 : 0;
      }
  std::printf("Pixel 5 SPP: Klobuchar horizontal RMSE %.2f m, vertical %.2f m; dual-frequency %.2f m, %.2f m; "
              "%zu of %zu used measurements with a dual-frequency delay\n",
              k.h_rmse_m, k.v_rmse_m, f.h_rmse_m, f.v_rmse_m, with, used);
  EXPECT_GT(with, 0u);
  // the same epochs get a position
  EXPECT_EQ(f.with_solution, k.with_solution);
}

#endif  // CANYON_SPP_HAVE_XZ

}  // namespace
