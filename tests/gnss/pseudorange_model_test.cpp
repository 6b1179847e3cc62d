// SPDX-License-Identifier: MIT
// End to end: the whole GNSS model chain (RINEX obs/nav, time, broadcast orbit and clock with TGD,
// transmit-time iteration, Sagnac, Klobuchar, Saastamoinen, frames) against real code measurements
// of a geodetic receiver at a surveyed point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <canyon/gnss/pseudorange_model.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;

namespace {
double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

// GEONET station 0759 (Trimble 5700, RINEX 2.10, 2005-04-02, 30 s; RTKLIB test data), C1 code on L1,
// at the header's APPROX POSITION (GEONET coordinates, cm-level). For every epoch (the excerpt holds the
// first hour, 120 epochs) the receiver
// clock is the median residual of the epoch (then the transmit times are recomputed with it), and the
// residuals P - model of satellites above 15 deg are collected.
// Expected size: C1 noise + multipath ~0.5 m, broadcast orbit/clock ~1 m, Klobuchar leaves ~50 % of
// the ionospheric delay (2005: a few metres slant), Saastamoinen ~5 cm: RMS of a few metres, with the
// tail set by the ionosphere. Measured RMS 0.82 m (5.0 m without Klobuchar), max 2.1 m. Bounds:
// RMS < 1.5 m, |residual| < 5 m. A wrong TGD sign moves every
// residual by ~1-3 m, a missing Sagnac term by up to 40 m, a missing relativistic term by up to 14 m,
// a wrong transmit time by the range rate x error; each would break these bounds or the per-system
// clock consistency.
TEST(PseudorangeModel, ResidualsAtGeonetStation) {
  const auto nav = canyon::io::read_rinex_nav(canyon_test::data_path("rtklib-testdata/07590920.05n"));
  const auto obs = canyon::io::read_rinex_obs(canyon_test::data_path("rtklib-testdata/07590920.05o"));
  ASSERT_TRUE(obs.header.approx_position_ecef_m.has_value());
  const Eigen::Vector3d rx = *obs.header.approx_position_ecef_m;
  const Geodetic rx_geo = ecef_to_geodetic(rx);
  AtmosphereSettings atm;
  atm.klobuchar = nav.header.gps_iono;
  ASSERT_TRUE(atm.klobuchar.valid());
  std::vector<double> all, all_no_iono;
  double max_abs = 0.0;
  int epochs = 0;
  for (std::size_t k = 0; k < obs.log.size(); ++k) {
    const ObsEpoch& ep = obs.log.epochs[k];
    double clock_m = 0.0;
    std::vector<double> res, res_no_iono;
    for (int pass = 0; pass < 2; ++pass) {
      res.clear();
      res_no_iono.clear();
      for (const SignalObservation& s : obs.log.signals_of(k)) {
        if (s.sat.system != System::GPS || s.code.band != '1' || s.code.attribute != 'C' || !s.has_pseudorange()) continue;
        const GpsTime t_rx = ep.time - clock_m / kSpeedOfLight_mps;
        const auto st = satellite_state(nav.ephemerides, s.sat, t_rx, s.pseudorange_m, Band::L1);
        if (!st) continue;
        const PseudorangeTerms m = pseudorange_terms(*st, rx, rx_geo, kFreqL1_hz, t_rx, atm);
        if (m.azel.elevation_rad < 15.0 * kDegToRad) continue;
        res.push_back(s.pseudorange_m - m.predicted_m(0.0));
        res_no_iono.push_back(res.back() + m.iono_m);
      }
      if (res.size() < 4) break;
      clock_m = median(res);
    }
    if (res.size() < 4) continue;
    for (std::size_t i = 0; i < res.size(); ++i) {
      all.push_back(res[i] - clock_m);
      all_no_iono.push_back(res_no_iono[i] - clock_m);
      max_abs = std::max(max_abs, std::fabs(res[i] - clock_m));
    }
    ++epochs;
  }
  auto rms = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  std::printf("GEONET 0759 C1: %d epochs, %zu residuals, RMS %.2f m (without Klobuchar %.2f m), max %.2f m"
              "\n", epochs, all.size(), rms(all), rms(all_no_iono), max_abs);
  EXPECT_GE(epochs, 110);
  EXPECT_LT(rms(all), 1.5);
  EXPECT_LT(max_abs, 5.0);
  EXPECT_LT(rms(all), rms(all_no_iono));  // the broadcast ionosphere helps
}

TEST(PseudorangeModel, TermsAndUninitialisedReceiver) {
  SatelliteState s;
  s.sat = {System::GPS, 1};
  s.position_m = Eigen::Vector3d(15.6e6, 10.0e6, 19.0e6);
  s.clock_bias_s = 1e-4;
  s.group_delay_s = 5e-9;
  const Eigen::Vector3d rx = geodetic_to_ecef({0.6, 2.4, 50.0});
  AtmosphereSettings atm;
  atm.klobuchar.alpha = {1e-8, 0, 0, 0};
  atm.klobuchar.beta = {9e4, 0, 0, 0};
  const GpsTime t = GpsTime::from_week_tow(2100, 3600.0);
  const PseudorangeTerms m = pseudorange_terms(s, rx, ecef_to_geodetic(rx), kFreqL1_hz, t, atm);
  EXPECT_NEAR(m.sat_clock_m, kSpeedOfLight_mps * (1e-4 - 5e-9), 1e-6);
  EXPECT_NEAR(m.range_m, geometric_range_m(s.position_m, rx), 1e-9);
  EXPECT_NEAR(m.predicted_m(100.0), m.range_m + 100.0 - m.sat_clock_m + m.iono_m + m.tropo_m, 1e-9);
  EXPECT_NEAR(m.corrected_pseudorange_m(m.predicted_m(100.0)), m.range_m + 100.0, 1e-6);
  if (m.azel.elevation_rad > 0) {
    EXPECT_GT(m.iono_m, 0.0);
    EXPECT_GT(m.tropo_m, 0.0);
  }
  // L5 ionosphere is (f1/f5)^2 = 1.793 times L1.
  const PseudorangeTerms m5 = pseudorange_terms(s, rx, ecef_to_geodetic(rx), kFreqL5_hz, t, atm);
  EXPECT_NEAR(m5.iono_m / m.iono_m, std::pow(1575.42 / 1176.45, 2), 1e-12);
  // Receiver at the Earth's centre: no atmosphere, elevation reported as 90 deg.
  const PseudorangeTerms z = pseudorange_terms(s, Eigen::Vector3d::Zero(), Geodetic{}, kFreqL1_hz, t, atm);
  EXPECT_EQ(z.iono_m, 0.0);
  EXPECT_EQ(z.tropo_m, 0.0);
}
