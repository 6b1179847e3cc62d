// SPDX-License-Identifier: MIT
// Broadcast ephemerides and satellite states, against Google's derived values (GSDC 2021/2022),
// RTKLIB's own satellite tables (PolyU 2025, MatRTKLIB satpos) and IGS/MGEX precise orbits (SP3).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/troposphere.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/sp3.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;
using canyon_test::data_path;

namespace {

const canyon::io::RinexNavData& nav(const std::string& rel) {
  static std::map<std::string, canyon::io::RinexNavData> cache;
  auto it = cache.find(rel);
  if (it == cache.end()) it = cache.emplace(rel, canyon::io::read_rinex_nav(data_path(rel))).first;
  return it->second;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

// Analytic Kepler velocity vs a central difference of the position (step +-0.5 s: truncation error
// jerk * h^2 / 6 ~ 8e-5 m/s^3 * 0.25 / 6 ~ 4e-6 m/s), for GPS, Galileo, BeiDou MEO/IGSO and the
// rotated BeiDou GEO orbits: bound 2e-5 m/s (measured < 1e-6 m/s with a 0.05 s step); the clock
// drift vs a difference of the clock bias.
TEST(KeplerEphemeris, VelocityAndDriftAreDerivatives) {
  const auto& d = nav("nagoya-septentrio-static/base.nav");
  int checked = 0, geo = 0;
  for (const auto& e : d.ephemerides.kepler()) {
    const GpsTime t = e.toe + 1234.5;
    const auto a = evaluate(e, t), m = evaluate(e, t - 0.5), p = evaluate(e, t + 0.5);
    const Eigen::Vector3d v_num = (p.position_m - m.position_m) / 1.0;
    EXPECT_LT((a.velocity_mps - v_num).norm(), 2e-5) << e.sat.to_string();
    EXPECT_NEAR(a.clock_drift_sps, (p.clock_bias_s - m.clock_bias_s) / 1.0, 1e-15) << e.sat.to_string();
    ++checked;
    geo += e.is_beidou_geo() ? 1 : 0;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GE(geo, 8);
}

// BeiDou GEO (BDS ICD §5.2.4.12 rotations). Two checks:
// (1) RTKLIB 2.4.3 (Debian rnx2rtkp, SPP of the Nagoya rover with base.nav, `-y 2` status output) reports
//     azimuth/elevation of the GEOs at GPS week 2320, TOW 116400 s from its solution
//     35.134724921 N, 136.977588561 E, 123.3541 m, printed to 0.1 deg: ours agree within 0.06 deg
//     (0.05 rounding; 0.06 deg is ~40 km at GEO distance, while a missing or wrong-sign -5 deg
//     rotation moves the satellite by degrees);
// (2) physics: geostationary radius (42 164 km +-0.2%), |lat| < 3.5 deg (BDS GEO inclinations are
//     below ~2.5 deg; a wrong tilt gives up to ~10 deg), longitude drift < 0.2 deg over 2 h (a frame
//     error of omega_e tk gives 15 deg/h), ECEF speed < 300 m/s (inclination 2 deg -> ~110 m/s).
TEST(KeplerEphemeris, BeidouGeo) {
  const auto& d = nav("nagoya-septentrio-static/base.nav");
  const GpsTime t = GpsTime::from_week_tow(2320, 116400.0) - 0.125;  // ~transmission time
  const Eigen::Vector3d rx = geodetic_to_ecef({35.134724921 * kDegToRad, 136.977588561 * kDegToRad, 123.3541});
  const std::map<int, std::pair<double, double>> rtklib_azel = {
      {1, {166.4, 50.5}}, {2, {248.0, 22.8}}, {3, {222.3, 42.3}}, {4, {142.4, 43.8}}, {59, {174.3, 51.4}}, {60, {251.5, 19.8}}};
  for (const auto& [prn, ae_ref] : rtklib_azel) {
    const SatId s{System::BeiDou, prn};
    const EphemerisRef e = d.ephemerides.find(s, t);
    ASSERT_TRUE(e) << s.to_string();
    ASSERT_TRUE(e.kepler->is_beidou_geo());
    const AzEl ae = azimuth_elevation(rx, evaluate(e, t).position_m);
    EXPECT_NEAR(ae.azimuth_rad * kRadToDeg, ae_ref.first, 0.06) << s.to_string();
    EXPECT_NEAR(ae.elevation_rad * kRadToDeg, ae_ref.second, 0.06) << s.to_string();
  }
  int n = 0;
  for (const auto& e : d.ephemerides.kepler()) {
    if (!e.is_beidou_geo()) continue;
    const auto a = evaluate(e, e.toe - 3600.0), b = evaluate(e, e.toe + 3600.0);
    const Geodetic ga = ecef_to_geodetic(a.position_m), gb = ecef_to_geodetic(b.position_m);
    EXPECT_NEAR(a.position_m.norm(), 42164.0e3, 90e3) << e.sat.to_string();
    EXPECT_LT(std::fabs(ga.lat_rad) * kRadToDeg, 3.5) << e.sat.to_string();
    EXPECT_LT(std::fabs(gb.lon_rad - ga.lon_rad) * kRadToDeg, 0.2) << e.sat.to_string();
    EXPECT_LT(a.velocity_mps.norm(), 300.0) << e.sat.to_string();
    ++n;
  }
  EXPECT_GE(n, 8);
}

// GLONASS: integrating to t and back to tb returns the broadcast state (RK4 with 60 s steps is
// reversible to < 1 mm over 15 min); the integrated velocity is the derivative of the integrated
// position (bound 2e-5 m/s, as for Kepler above).
TEST(GlonassEphemeris, IntegrationConsistency) {
  const auto& d = nav("nagoya-septentrio-static/base.nav");
  ASSERT_FALSE(d.ephemerides.glonass().empty());
  for (const auto& e : d.ephemerides.glonass()) {
    const auto s0 = evaluate(e, e.toe);
    EXPECT_LT((s0.position_m - e.position_m).norm(), 1e-9);
    const auto a = evaluate(e, e.toe + 900.0), m = evaluate(e, e.toe + 899.5), p = evaluate(e, e.toe + 900.5);
    EXPECT_LT((a.velocity_mps - (p.position_m - m.position_m)).norm(), 2e-5) << e.sat.to_string();
    EXPECT_NEAR(a.position_m.norm(), 25.5e6, 0.3e6);  // GLONASS orbit radius 25 510 km
    GlonassEphemeris back = e;
    back.toe = e.toe + 900.0;
    back.position_m = a.position_m;
    back.velocity_mps = a.velocity_mps;
    EXPECT_LT((evaluate(back, e.toe).position_m - e.position_m).norm(), 1e-3);
  }
}

TEST(EphemerisStore, SelectionRules) {
  KeplerEphemeris base;
  base.sat = {System::GPS, 7};
  base.sqrt_a = 5153.6;
  EphemerisStore store;
  const GpsTime t0 = GpsTime::from_week_tow(2155, 7200.0);
  for (int k = 0; k < 5; ++k) {
    KeplerEphemeris e = base;
    e.toe = e.toc = t0 + 7200.0 * k;
    e.iode = k;
    e.health = k == 2 ? 1 : 0;  // record 2 unhealthy
    store.add(e);
  }
  store.add(base);  // toe 0 (1980): never chosen for 2021 epochs
  KeplerEphemeris dup = base;
  dup.toe = dup.toc = t0;
  dup.iode = 0;
  store.add(dup);  // exact duplicate of record 0: removed by build()
  EXPECT_THROW((void)store.find(base.sat, t0), canyon::Error);
  store.build();
  EXPECT_EQ(store.count(base.sat), 6u);
  EXPECT_EQ(store.find(base.sat, t0 + 100.0).kepler->iode, 0);
  EXPECT_EQ(store.find(base.sat, t0 + 3700.0).kepler->iode, 1);
  // Nearest toe is the unhealthy record 2: the next-nearest healthy one is taken.
  EXPECT_EQ(store.find(base.sat, t0 + 14400.0 + 100.0).kepler->iode, 3);
  EphemerisSelection any;
  any.accept_unhealthy = true;
  EXPECT_EQ(store.find(base.sat, t0 + 14400.0 + 100.0, any).kepler->iode, 2);
  // Beyond 2 h from the last toe nothing is returned; other satellites have nothing.
  EXPECT_FALSE(store.find(base.sat, t0 + 4 * 7200.0 + 7300.0));
  EXPECT_FALSE(store.find(SatId{System::GPS, 8}, t0));
  EXPECT_FALSE(store.find(SatId{System::GLONASS, 7}, t0));
  EXPECT_FALSE(satellite_state(store, base.sat, t0, std::nan(""), Band::L1).has_value());
}

TEST(EphemerisStore, GalileoMessagePreference) {
  EphemerisStore store;
  KeplerEphemeris inav, fnav;
  inav.sat = fnav.sat = {System::Galileo, 11};
  inav.sqrt_a = fnav.sqrt_a = 5440.6;
  inav.toe = fnav.toe = GpsTime::from_week_tow(2253, 1000.0);
  inav.data_source = galileo_source::kInavE1B | galileo_source::kClockE5bE1;
  fnav.data_source = galileo_source::kFnavE5a | galileo_source::kClockE5aE1;
  inav.tgd_s[0] = fnav.tgd_s[0] = 2e-9;  // BGD(E1,E5a)
  inav.tgd_s[1] = fnav.tgd_s[1] = 3e-9;  // BGD(E1,E5b)
  store.add(inav);
  store.add(fnav);
  store.build();
  EphemerisSelection sel;
  const EphemerisRef i = store.find(inav.sat, inav.toe, sel);
  sel.galileo = EphemerisSelection::GalileoMessage::FNav;
  const EphemerisRef f = store.find(inav.sat, inav.toe, sel);
  EXPECT_EQ(i.kepler->data_source & galileo_source::kFnavE5a, 0u);
  EXPECT_NE(f.kepler->data_source & galileo_source::kFnavE5a, 0u);
  // E1 group delay follows the clock's signal pair; E5a/E5b scale by (f1/f)^2.
  EXPECT_DOUBLE_EQ(group_delay_s(i, Band::E1), 3e-9);
  EXPECT_DOUBLE_EQ(group_delay_s(f, Band::E1), 2e-9);
  EXPECT_NEAR(group_delay_s(f, Band::E5a), 2e-9 * std::pow(1575.42 / 1176.45, 2), 1e-20);
  EXPECT_NEAR(group_delay_s(i, Band::E5b), 3e-9 * std::pow(1575.42 / 1207.14, 2), 1e-20);
}

// Google's derived satellite states of GSDC 2022 (device_gnss.csv, 2021-04-29, GPS L1/L5) with the
// same day's broadcast file brdc1190.21n. Finding: Google's SvPosition is the position at the
// transmission time in the ECEF frame OF THE TRANSMISSION TIME (no Earth-rotation correction): our
// state agrees to < 1 mm, whereas rotated into the receive-time frame it differs by 80-150 m.
// SvClockBiasMeters = c (dt_sv incl. relativistic term - group delay of the signal) [L1: TGD,
// L5: (f1/f5)^2 TGD]: agreement < 1 mm. Velocities agree to ~1 mm/s: ours is the exact derivative of
// the orbit (VelocityAndDriftAreDerivatives, < 1e-6 m/s), so Google's velocity carries a ~1 mm/s
// approximation; drift to 1e-5 m/s.
TEST(SatelliteState, MatchesGoogleDerived2022) {
  const auto& d = nav("gsdc-excerpts/rinex/nav/brdc1190.21n");
  const auto rows = canyon_test::read_named_csv(data_path("gsdc-excerpts/google_decimeter_2022/device_gnss.csv"));
  int n = 0;
  double max_pos = 0, max_clk = 0, max_vel = 0, min_rot = 1e9;
  for (const auto& r : rows) {
    if (r.at("ConstellationType") != "1" || r.at("SvPositionXEcefMeters").empty()) continue;
    const SatId sat{System::GPS, std::stoi(r.at("Svid"))};
    const Band band = r.at("SignalType") == "GPS_L5" ? Band::L5 : Band::L1;
    const GpsTime t_rx = GpsTime::from_gps_nanos(static_cast<std::int64_t>(std::stod(r.at("ArrivalTimeNanosSinceGpsEpoch"))));
    const double pr = std::stod(r.at("RawPseudorangeMeters"));
    const auto st = satellite_state(d.ephemerides, sat, t_rx, pr, band);
    ASSERT_TRUE(st.has_value()) << sat.to_string();
    const Eigen::Vector3d g(std::stod(r.at("SvPositionXEcefMeters")), std::stod(r.at("SvPositionYEcefMeters")),
                            std::stod(r.at("SvPositionZEcefMeters")));
    const Eigen::Vector3d gv(std::stod(r.at("SvVelocityXEcefMetersPerSecond")),
                             std::stod(r.at("SvVelocityYEcefMetersPerSecond")),
                             std::stod(r.at("SvVelocityZEcefMetersPerSecond")));
    max_pos = std::max(max_pos, (st->position_m - g).norm());
    max_vel = std::max(max_vel, (st->velocity_mps - gv).norm());
    max_clk = std::max(max_clk, std::fabs(st->code_clock_bias_s() * kSpeedOfLight_mps - std::stod(r.at("SvClockBiasMeters"))));
    EXPECT_NEAR(st->clock_drift_sps * kSpeedOfLight_mps, std::stod(r.at("SvClockDriftMetersPerSecond")), 1e-5);
    min_rot = std::min(min_rot, (to_receive_frame(*st, pr / kSpeedOfLight_mps).position_m - g).norm());
    ++n;
  }
  std::printf("GSDC2022 GPS: %d signals, max |dpos| %.4f m, max |dclk| %.4f m, max |dvel| %.4f m/s, "
              "receive-frame rotation would differ by >= %.1f m\n", n, max_pos, max_clk, max_vel, min_rot);
  EXPECT_GE(n, 50);
  EXPECT_LT(max_pos, 0.005);  // mm-level: same model, Google prints 1e-9 m digits
  EXPECT_LT(max_clk, 0.005);
  EXPECT_LT(max_vel, 0.005);
  EXPECT_GT(min_rot, 50.0);  // the frame question is decided unambiguously
}

// GSDC 2021 Pixel4_derived.csv (2020-05-14, GPS) with hour1350.20n. The file prints positions with
// 3 decimals and Google's transmission time there is ~1e-6 s different: agreement < 3 cm; clock
// (with TGD) < 5 mm; drift printed with 3 decimals (< 1e-3 m/s).
TEST(SatelliteState, MatchesGoogleDerived2021) {
  const auto& d = nav("gsdc2021-pixel5/MTV/2020-05-14-US-MTV-1/hour1350.20n");
  const auto rows = canyon_test::read_named_csv(data_path("gsdc-excerpts/google_decimeter_2021/Pixel4_derived.csv"));
  int n = 0;
  double max_pos = 0;
  for (const auto& r : rows) {
    if (r.at("constellationType") != "1") continue;
    const SatId sat{System::GPS, std::stoi(r.at("svid"))};
    const Band band = r.at("signalType") == "GPS_L5" ? Band::L5 : Band::L1;
    const double pr = std::stod(r.at("rawPrM"));
    const GpsTime t_tx_meas = GpsTime::from_gps_nanos(static_cast<std::int64_t>(std::stod(r.at("receivedSvTimeInGpsNanos"))));
    const auto st = satellite_state(d.ephemerides, sat, t_tx_meas + pr / kSpeedOfLight_mps, pr, band);
    ASSERT_TRUE(st.has_value());
    const Eigen::Vector3d g(std::stod(r.at("xSatPosM")), std::stod(r.at("ySatPosM")), std::stod(r.at("zSatPosM")));
    max_pos = std::max(max_pos, (st->position_m - g).norm());
    EXPECT_NEAR(st->code_clock_bias_s() * kSpeedOfLight_mps, std::stod(r.at("satClkBiasM")), 0.005);
    EXPECT_NEAR(st->clock_drift_sps * kSpeedOfLight_mps, std::stod(r.at("satClkDriftMps")), 1e-3);
    ++n;
  }
  std::printf("GSDC2021 GPS: %d signals, max |dpos| %.4f m\n", n, max_pos);
  EXPECT_GE(n, 40);
  EXPECT_LT(max_pos, 0.03);
}

// RTKLIB's own satellite positions/clocks (MatRTKLIB satpos), Klobuchar and Saastamoinen values for
// the PolyU u-blox session (GPS, GLONASS, Galileo, BeiDou MEO/IGSO, QZSS; 186 epochs). Rows carry
// no satellite id: each row is matched to the satellite whose computed position is nearest (the
// next satellite is thousands of km away). The header has no ION ALPHA/BETA, so RTKLIB used its
// built-in default coefficients (ion_default in rtkcmn.c, 2004/1/1), reproduced here; iono values
// are per carrier ((f1/f)^2 for GLONASS G1 channels and BeiDou B1I). The receiver position is
// RTKLIB's SPP output (.pos) of the same epoch.
// Tolerances: position 1 mm, clock 1 mm (same algorithms; differences are rounding);
// iono 1 mm; tropo: RMS 1 cm, max 5 cm. The tables were not computed at the .pos position (their
// tropo values imply a height a few metres off the SPP height, and the SPP height itself scatters by
// tens of metres epoch to epoch); 1 m of height changes the slant delay by ~0.3 mm / sin(el), so a
// 20-70 m height difference at 15-30 deg elevation explains the few-cm tail. The exact Saastamoinen
// check is against RTKLIB's unit-test values (AtmosphereTest).
TEST(SatelliteState, MatchesRtklibTables) {
  const std::string dir = "polyu-ublox-static/";
  const auto& d = nav(dir + "COM6___9600_250916_020025_blockz.nav");
  const auto P = canyon_test::read_numeric_csv(data_path(dir + "pseudoranges_meas.csv"));
  const auto X = canyon_test::read_numeric_csv(data_path(dir + "satellite_positions.csv"));
  const auto C = canyon_test::read_numeric_csv(data_path(dir + "satellite_clock_bias.csv"));
  const auto I = canyon_test::read_numeric_csv(data_path(dir + "ionospheric_delay.csv"));
  const auto T = canyon_test::read_numeric_csv(data_path(dir + "tropospheric_delay.csv"));
  std::vector<Eigen::Vector3d> rx;
  {
    std::ifstream in(data_path(dir + "COM6___9600_250916_020025_blockz.pos"));
    std::string l;
    while (std::getline(in, l)) {
      if (l.empty() || l[0] == '%') continue;
      std::stringstream ss(l);
      std::string day, tod;
      double lat, lon, h;
      ss >> day >> tod >> lat >> lon >> h;
      rx.push_back(geodetic_to_ecef({lat * kDegToRad, lon * kDegToRad, h}));
    }
  }
  ASSERT_EQ(rx.size(), 186u);
  ASSERT_EQ(P.size(), 26u);
  KlobucharCoefficients ion_default;  // RTKLIB rtkcmn.c ion_default
  ion_default.alpha = {0.1118E-07, -0.7451E-08, -0.5961E-07, 0.1192E-06};
  ion_default.beta = {0.1167E+06, -0.2294E+06, -0.1311E+06, 0.1049E+07};
  std::array<int, kNumSystems> per_system{};
  double max_pos = 0, max_clk = 0, max_ion = 0, max_trop = 0;
  std::vector<double> trop;
  int n = 0;
  for (std::size_t j = 0; j < rx.size(); ++j) {
    const GpsTime t = GpsTime::from_calendar(2025, 9, 16, 2, 0, 54.006 + static_cast<double>(j));
    const Geodetic g = ecef_to_geodetic(rx[j]);
    for (std::size_t i = 0; i < P.size(); ++i) {
      const double pr = P[i][j];
      if (!std::isfinite(pr)) continue;
      const Eigen::Vector3d ref(X[i][3 * j], X[i][3 * j + 1], X[i][3 * j + 2]);
      double best = 1e30;
      SatelliteState bs;
      for (int k = 0; k < kNumSatSlots; ++k) {
        const SatId s = sat_from_dense_index(k);
        if (d.ephemerides.count(s) == 0) continue;
        const auto st = satellite_state(d.ephemerides, s, t, pr, Band::L1);
        if (st && (st->position_m - ref).norm() < best) {
          best = (st->position_m - ref).norm();
          bs = *st;
        }
      }
      ASSERT_LT(best, 1e-3) << "epoch " << j << " row " << i;
      ++per_system[static_cast<int>(bs.sat.system)];
      max_pos = std::max(max_pos, best);
      max_clk = std::max(max_clk, std::fabs(bs.clock_bias_s * kSpeedOfLight_mps - C[i][j]));
      const AzEl ae = azimuth_elevation(rx[j], g, bs.position_m);
      double f = kFreqL1_hz;
      if (bs.sat.system == System::BeiDou) f = kFreqB1I_hz;
      if (bs.sat.system == System::GLONASS) {
        const EphemerisRef e = d.ephemerides.find(bs.sat, bs.transmit_time);
        f = glonass_g1_frequency_hz(e.glonass->frequency_channel);
      }
      const double ion = scale_iono_delay(klobuchar_delay_m(ion_default, g, ae, t), kFreqL1_hz, f);
      max_ion = std::max(max_ion, std::fabs(ion - I[i][j]));
      trop.push_back(saastamoinen_delay_m(g, ae.elevation_rad, 0.7) - T[i][j]);
      max_trop = std::max(max_trop, std::fabs(trop.back()));
      ++n;
    }
  }
  std::printf("RTKLIB tables: %d rows (G %d R %d E %d C %d J %d): max |dpos| %.2e m, |dclk| %.2e m, |diono| %.2e m, "
              "|dtropo| %.2e m (RMS %.2e m)\n", n, per_system[0], per_system[1], per_system[2], per_system[3], per_system[4], max_pos,
              max_clk, max_ion, max_trop, rms(trop));
  EXPECT_GT(n, 3000);
  for (int s : {0, 1, 2, 3, 4}) EXPECT_GT(per_system[s], 100) << system_name(static_cast<System>(s));
  EXPECT_LT(max_pos, 1e-3);
  EXPECT_LT(max_clk, 1e-3);
  EXPECT_LT(max_ion, 1e-3);
  EXPECT_LT(rms(trop), 0.01);
  EXPECT_LT(max_trop, 0.05);
}

namespace {
struct OrbitStats {
  std::vector<double> pos, clk_ns;
  double max_pos = 0;
};

// Broadcast minus precise at every SP3 epoch for every satellite with an ephemeris. Precise orbits
// are at the centre of mass, broadcast ones at the antenna phase centre; SP3 clocks exclude the
// periodic relativistic term, so it is removed from the broadcast clock. Clock differences are
// reduced by their per-epoch, per-system mean (the precise clock datum and, for Galileo/GLONASS,
// the reference-signal and system-time offsets are common to all satellites of a system).
std::map<System, OrbitStats> compare(const canyon::io::RinexNavData& d, const canyon::io::Sp3Orbit& sp3) {
  std::map<System, OrbitStats> out;
  for (std::size_t k = 0; k < sp3.epochs().size(); ++k) {
    const GpsTime t = sp3.epochs()[k];
    std::map<System, std::vector<double>> clk;
    for (const SatId s : sp3.satellites()) {
      const EphemerisRef e = d.ephemerides.find(s, t);
      const Eigen::Vector3d p = sp3.position_at(k, s);
      if (!e || !std::isfinite(p.x())) continue;
      const auto b = evaluate(e, t);
      const double dp = (b.position_m - p).norm();
      auto& st = out[s.system];
      st.pos.push_back(dp);
      st.max_pos = std::max(st.max_pos, dp);
      const double c = sp3.clock_at(k, s);
      if (std::isfinite(c)) clk[s.system].push_back(((b.clock_bias_s - b.relativistic_s) - c) * 1e9);
    }
    for (auto& [sys, v] : clk) {
      if (v.size() < 2) continue;
      const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
      for (double x : v) out[sys].clk_ns.push_back(x - mean);
    }
  }
  return out;
}
}  // namespace

// GPS broadcast vs CODE MGEX final (COD0MGXFIN, 2021-04-28 18-24 h, 5 min) and GRGS (grg21553):
// The GPS SPS PS (2020) promises SIS URE <= 7.8 m 95% worst-case; typical broadcast orbit errors
// are ~1 m RMS 3D plus the 0-2 m antenna offset between APC and CoM. Measured (see results): RMS
// 1.7 m, max 5.2 m (G14). Limits: RMS < 2.5 m, every value < 7 m; clocks (common part removed)
// RMS < 2 ns (SPS PS clock part ~1-2 ns RMS), every value < 10 ns (measured max 7.5 ns: records used
// up to 2 h from toc).
TEST(BroadcastVsPrecise, Gps2021) {
  const auto& d = nav("gsdc-excerpts/rinex/nav/brdc1180.21n");
  for (const char* f : {"gsdc-excerpts/sp3/COD0MGXFIN_20211180000_01D_05M_ORB.SP3", "gsdc-excerpts/sp3/grg21553.sp3"}) {
    const auto sp3 = canyon::io::Sp3Orbit::read(data_path(f));
    const auto st = compare(d, sp3);
    const auto& g = st.at(System::GPS);
    double max_clk = 0;
    for (double c : g.clk_ns) max_clk = std::max(max_clk, std::fabs(c));
    std::printf("%s: GPS %zu sat-epochs, orbit RMS %.2f m max %.2f m; clock RMS %.2f ns max %.2f ns\n", f, g.pos.size(),
                rms(g.pos), g.max_pos, rms(g.clk_ns), max_clk);
    EXPECT_GT(g.pos.size(), 300u);
    EXPECT_LT(rms(g.pos), 2.5);
    EXPECT_LT(g.max_pos, 7.0);
    EXPECT_LT(rms(g.clk_ns), 2.0);
    EXPECT_LT(max_clk, 10.0);
  }
}

// Multi-GNSS broadcast (BKG BRDC00WRD, 2023-073) vs CODE rapid (COD0OPSRAP, 00:00-00:10):
// G, E orbits within 3 m (Galileo SISRE ~0.3 m, APC-CoM ~0.8 m radial), GLONASS within 5 m
// (GLONASS broadcast ~2-3 m, APC-CoM ~2.3 m radial). The excerpt has two satellites per system.
TEST(BroadcastVsPrecise, MultiGnss2023) {
  const auto& d = nav("gsdc-excerpts/rinex/nav/BRDC00WRD_S_20230730000_01D_MN.rnx");
  const auto sp3 = canyon::io::Sp3Orbit::read(data_path("gsdc-excerpts/sp3/COD0OPSRAP_20230730000_01D_05M_ORB.SP3"));
  const auto st = compare(d, sp3);
  for (const auto& [sys, s] : st) {
    std::printf("2023-073 %s: %zu sat-epochs, orbit RMS %.2f m max %.2f m, clock (demeaned) RMS %.2f ns\n",
                system_name(sys), s.pos.size(), rms(s.pos), s.max_pos, rms(s.clk_ns));
  }
  ASSERT_TRUE(st.count(System::GPS) && st.count(System::Galileo) && st.count(System::GLONASS));
  EXPECT_LT(st.at(System::GPS).max_pos, 3.0);
  EXPECT_LT(st.at(System::Galileo).max_pos, 3.0);
  EXPECT_LT(st.at(System::GLONASS).max_pos, 5.0);
  EXPECT_LT(rms(st.at(System::GPS).clk_ns), 2.0);
  EXPECT_LT(rms(st.at(System::Galileo).clk_ns), 2.0);
  EXPECT_LT(rms(st.at(System::GLONASS).clk_ns), 10.0);  // GLONASS broadcast clocks: ~5-10 ns
}

// One hour at 1 Hz x 30 satellites (108 000 states) all computed; the speed itself is measured by
// canyon_bench (satellite_states/1h), not asserted here.
TEST(SatelliteState, SpeedOneHourThirtySatellites) {
  const auto& d = nav("nagoya-septentrio-static/base.nav");
  std::vector<SatId> sats;
  const GpsTime t0 = GpsTime::from_calendar(2024, 6, 24, 8, 0, 0.0);
  for (int k = 0; k < kNumSatSlots && sats.size() < 30; ++k) {
    const SatId s = sat_from_dense_index(k);
    if (d.ephemerides.find(s, t0)) sats.push_back(s);
  }
  ASSERT_GE(sats.size(), 25u);
  const auto start = std::chrono::steady_clock::now();
  double sink = 0.0;
  int n = 0;
  for (int sec = 0; sec < 3600; ++sec) {
    const GpsTime t = t0 + static_cast<double>(sec);
    for (const SatId s : sats) {
      const auto st = satellite_state(d.ephemerides, s, t, 2.2e7, Band::L1);
      if (st) {
        sink += st->position_m.x();
        ++n;
      }
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("satellite_state: %d states in %.3f s (%.2f us each) [sink %g]\n", n, secs, 1e6 * secs / n, sink);
  EXPECT_GT(n, 3600 * 20);
}

// Earth rotation during the signal travel: rotating the satellite into the receive-time frame and
// the first-order Sagnac range term give the same range to < 1 mm (second-order term
// (omega tau)^2 r ~ 0.1 mm); the Sagnac term is up to ~40 m for a GPS satellite.
TEST(SatelliteState, SagnacRotationAndRangeTermAgree) {
  const auto& d = nav("gsdc-excerpts/rinex/nav/brdc1190.21n");
  const Eigen::Vector3d rx = geodetic_to_ecef({37.4 * kDegToRad, -122.1 * kDegToRad, 0.0});
  const GpsTime t_rx = GpsTime::from_calendar(2021, 4, 29, 22, 35, 43.0);
  double max_sagnac = 0.0;
  int n = 0;
  for (int prn = 1; prn <= 32; ++prn) {
    const SatId s{System::GPS, prn};
    const EphemerisRef e = d.ephemerides.find(s, t_rx);
    if (!e) continue;
    // Iterate the geometric range for a consistent travel time.
    double tau = 0.075;
    SatelliteState st;
    for (int i = 0; i < 5; ++i) {
      st = satellite_state(e, s, t_rx, tau * kSpeedOfLight_mps, Band::L1);
      tau = (to_receive_frame(st, tau).position_m - rx).norm() / kSpeedOfLight_mps;
    }
    const double r_rot = (to_receive_frame(st, tau).position_m - rx).norm();
    const double r_sag = geometric_range_m(st.position_m, rx);
    EXPECT_NEAR(r_rot, r_sag, 1e-3) << s.to_string();
    max_sagnac = std::max(max_sagnac, std::fabs(sagnac_correction_m(st.position_m, rx)));
    // Transmit time: t_rx - P/c - dts (dts iterated).
    EXPECT_NEAR(t_rx - st.transmit_time, tau + st.clock_bias_s, 1e-12);
    ++n;
  }
  EXPECT_GE(n, 20);
  EXPECT_GT(max_sagnac, 5.0);
  EXPECT_LT(max_sagnac, 45.0);
}

TEST(SatelliteState, GroupDelayPerSignal) {
  KeplerEphemeris g;
  g.sat = {System::GPS, 3};
  g.tgd_s[0] = -1e-8;
  EphemerisRef r;
  r.kepler = &g;
  // IS-GPS-200 §20.3.3.3.3.2: L1 -> TGD, L2 -> gamma TGD, gamma = (77/60)^2.
  EXPECT_DOUBLE_EQ(group_delay_s(r, Band::L1), -1e-8);
  EXPECT_NEAR(group_delay_s(r, Band::L2), -1e-8 * (77.0 / 60.0) * (77.0 / 60.0), 1e-22);
  EXPECT_NEAR(group_delay_s(r, Band::L5), -1e-8 * (154.0 / 115.0) * (154.0 / 115.0), 1e-22);
  KeplerEphemeris c;
  c.sat = {System::BeiDou, 20};
  c.tgd_s[0] = 2e-9;
  c.tgd_s[1] = -3e-9;
  r.kepler = &c;
  EXPECT_DOUBLE_EQ(group_delay_s(r, Band::B1I), 2e-9);
  EXPECT_DOUBLE_EQ(group_delay_s(r, Band::B2I), -3e-9);
  EXPECT_DOUBLE_EQ(group_delay_s(r, Band::B3I), 0.0);
  GlonassEphemeris glo;
  glo.dtau_s = 4e-9;
  EphemerisRef rg;
  rg.glonass = &glo;
  EXPECT_DOUBLE_EQ(group_delay_s(rg, Band::G1), 0.0);
  EXPECT_DOUBLE_EQ(group_delay_s(rg, Band::G2), 4e-9);
}
