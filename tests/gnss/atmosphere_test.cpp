// SPDX-License-Identifier: MIT
// Ionosphere, troposphere, masks and weighting against RTKLIB's own unit-test values
// (data/rtklib-testdata/ORACLES_t_atmos.txt, transcribed from RTKLIB test/utest/t_atmos.c, where RTKLIB
// asserts |value - expected| < 1e-8) and against the defining formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/troposphere.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/weighting.hpp>
#include <canyon/io/rinex_nav.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;

namespace {
struct OracleRow {
  GpsTime t;
  double lat, lon, h, az, el, humi = 0.0, v1 = 0.0, v2 = 0.0;
};
GpsTime parse_iso(const std::string& s) {
  int y, mo, d, h, mi, se;
  std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%d", &y, &mo, &d, &h, &mi, &se);
  return GpsTime::from_calendar(y, mo, d, h, mi, se);
}
/// Rows of one section ("Klobuchar", "Saastamoinen", "Niell") of the oracle file.
std::vector<OracleRow> oracle(const std::string& section) {
  std::ifstream in(canyon_test::data_path("rtklib-testdata/ORACLES_t_atmos.txt"));
  std::string line, current;
  std::vector<OracleRow> rows;
  while (std::getline(in, line)) {
    if (line.rfind("# Klobuchar", 0) == 0) current = "Klobuchar";
    if (line.rfind("# Saastamoinen", 0) == 0) current = "Saastamoinen";
    if (line.rfind("# Niell", 0) == 0) current = "Niell";
    if (line.empty() || line[0] == '#' || current != section) continue;
    std::stringstream ss(line);
    OracleRow r;
    if (section == "Saastamoinen") {
      ss >> r.lat >> r.lon >> r.h >> r.az >> r.el >> r.humi >> r.v1;
    } else {
      std::string t;
      ss >> t >> r.lat >> r.lon >> r.h >> r.az >> r.el >> r.v1;
      if (section == "Niell") ss >> r.v2;
      r.t = parse_iso(t);
    }
    rows.push_back(r);
  }
  return rows;
}
Geodetic geo(const OracleRow& r) { return {r.lat * kDegToRad, r.lon * kDegToRad, r.h}; }
AzEl azel(const OracleRow& r) { return {r.az * kDegToRad, r.el * kDegToRad}; }
}  // namespace

// RTKLIB t_atmos.c utest1: Klobuchar with its test coefficients; same 1e-8 m tolerance as RTKLIB.
TEST(AtmosphereTest, KlobucharMatchesRtklib) {
  KlobucharCoefficients c;
  c.alpha = {0.2e-7, -0.8e-8, -0.5e-7, 0.1e-6};
  c.beta = {0.2e6, 0.2e6, -0.1e6, -0.1e7};
  const auto rows = oracle("Klobuchar");
  ASSERT_EQ(rows.size(), 8u);
  for (const auto& r : rows) EXPECT_NEAR(klobuchar_delay_m(c, geo(r), azel(r), r.t), r.v1, 1e-8) << r.lat << " " << r.el;
  // Below the horizon and far below the ground: zero.
  EXPECT_EQ(klobuchar_delay_m(c, {0.6, 2.4, 100.0}, {0.0, -0.1}, rows[0].t), 0.0);
  EXPECT_EQ(klobuchar_delay_m(c, {0.6, 2.4, -2000.0}, {0.0, 0.5}, rows[0].t), 0.0);
}

// RTKLIB t_atmos.c utest2: Saastamoinen, 1e-8 m.
TEST(AtmosphereTest, SaastamoinenMatchesRtklib) {
  const auto rows = oracle("Saastamoinen");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& r : rows) EXPECT_NEAR(saastamoinen_delay_m(geo(r), r.el * kDegToRad, r.humi), r.v1, 1e-8) << r.h << " " << r.el;
}

// RTKLIB t_atmos.c utest3: Niell dry and wet mapping functions, 1e-8.
TEST(AtmosphereTest, NiellMatchesRtklib) {
  const auto rows = oracle("Niell");
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& r : rows) {
    const MappingFactors m = niell_mapping(r.t, geo(r), r.el * kDegToRad);
    EXPECT_NEAR(m.hydrostatic, r.v1, 1e-8) << r.t.to_string() << " " << r.el;
    EXPECT_NEAR(m.wet, r.v2, 1e-8) << r.t.to_string() << " " << r.el;
  }
  // Saastamoinen zenith delays mapped by Niell vs the 1/cos(z) Saastamoinen: at zenith both are the
  // zenith delay; at 75 deg they agree to 1 mm (mapping ~ 1/sin(el) there).
  const Geodetic g{35 * kDegToRad, 140 * kDegToRad, 100};
  EXPECT_NEAR(tropo_delay_niell_m(rows[0].t, g, kPi / 2), saastamoinen_delay_m(g, kPi / 2), 1e-9);
  EXPECT_NEAR(tropo_delay_niell_m(rows[0].t, g, 75 * kDegToRad), saastamoinen_delay_m(g, 75 * kDegToRad), 1e-3);
}

// BeiDou Klobuchar (BDS-SIS-ICD-B1I §5.2.4.7). Checks of the definition: at night (local time far from
// 14 h) the vertical delay is the constant 5 ns; by day it follows A2 cos(2pi (t - 50400)/A4) and
// scales with the single-layer slant factor. Coefficients: BDSA/BDSB of BRDM00DLR 2023-073.
TEST(AtmosphereTest, BeidouKlobuchar) {
  KlobucharCoefficients c;
  c.alpha = {3.3528e-08, 6.7055e-08, -1.0133e-06, 1.6093e-06};
  c.beta = {1.1878e+05, 3.2768e+04, 7.8643e+05, -7.8643e+05};
  const Geodetic rx{30 * kDegToRad, 0.0, 0.0};
  // Zenith, BDT 02:00 at longitude 0 -> local time 2 h: night value 5 ns.
  const GpsTime night = GpsTime::from_bdt_week_tow(900, 2 * 3600.0);
  EXPECT_NEAR(beidou_klobuchar_delay_m(c, rx, {0.0, kPi / 2}, night), kSpeedOfLight_mps * 5e-9, 1e-9);
  // Zenith at local 14 h: 5 ns + A2 (phi = 30 deg = 1/6 semicircle, geographic).
  const GpsTime noon = GpsTime::from_bdt_week_tow(900, 14 * 3600.0);
  const double p = 30.0 / 180.0;
  const double a2 = c.alpha[0] + p * (c.alpha[1] + p * (c.alpha[2] + p * c.alpha[3]));
  EXPECT_NEAR(beidou_klobuchar_delay_m(c, rx, {0.0, kPi / 2}, noon), kSpeedOfLight_mps * (5e-9 + a2), 1e-9);
  // Slant factor of the 375 km shell at 20 deg elevation: 1/sqrt(1 - (6378/6753 cos 20deg)^2) = 2.1702.
  const double slant = beidou_klobuchar_delay_m(c, rx, {kPi, 20 * kDegToRad}, night) / (kSpeedOfLight_mps * 5e-9);
  EXPECT_NEAR(slant, 2.1702, 1e-4);
  // Frequency scaling: B1I -> B3I by (f_B1I / f_B3I)^2.
  EXPECT_NEAR(scale_iono_delay(1.0, kFreqB1I_hz, kFreqB3I_hz), std::pow(1561.098 / 1268.52, 2), 1e-15);
}

TEST(AtmosphereTest, StandardAtmosphere) {
  const auto a = standard_atmosphere(0.0, 0.5);
  EXPECT_DOUBLE_EQ(a.pressure_hpa, 1013.25);
  EXPECT_NEAR(a.temperature_k, 288.16, 1e-12);
  // 6.108 hPa * exp(...) is the saturation vapour pressure, ~17 hPa at 15 deg C.
  EXPECT_NEAR(a.water_vapour_hpa / 0.5, 17.0, 0.3);
}

// goGPS weighting (weighting.hpp): unit cofactor at/above T = 50 dB-Hz, A = 30 at F = 10 dB-Hz and
// zenith, 1/sin^2(E) below T, monotone in C/N0; paper masks 15 deg / 20 dB-Hz.
TEST(Weighting, GoGpsModel) {
  const GoGpsWeighting w;
  EXPECT_DOUBLE_EQ(w.cofactor(50.0, 0.3), 1.0);
  EXPECT_DOUBLE_EQ(w.cofactor(55.0, 0.3), 1.0);
  EXPECT_NEAR(w.cofactor(10.0, kPi / 2), 30.0, 1e-12);
  EXPECT_NEAR(w.cofactor(49.999999, kPi / 2), 1.0, 1e-5);  // continuous at T
  EXPECT_NEAR(w.cofactor(30.0, 30 * kDegToRad), 4.0 * w.cofactor(30.0, kPi / 2), 1e-12);
  double prev = 1e9;
  for (double s = 10.0; s < 50.0; s += 1.0) {
    const double q = w.cofactor(s, kPi / 2);
    EXPECT_LT(q, prev);
    prev = q;
  }
  // Value from the formula at 35 dB-Hz, zenith: 10^(15/30) * ((30/10^(40/30) - 1)/(-40) * (-15) + 1).
  const double k = (30.0 / std::pow(10.0, 40.0 / 30.0) - 1.0) / (-40.0);
  EXPECT_NEAR(w.cofactor(35.0, kPi / 2), std::pow(10.0, 0.5) * (k * -15.0 + 1.0), 1e-12);
  GoGpsWeighting w2;
  w2.sigma0_m = 3.0;
  EXPECT_NEAR(w2.variance_m2(35.0, 1.0), 9.0 * w.cofactor(35.0, 1.0), 1e-12);
  const MeasurementMask mask;
  EXPECT_TRUE(mask.accepts(15.0 * kDegToRad, 20.0));
  EXPECT_FALSE(mask.accepts(14.9 * kDegToRad, 40.0));
  EXPECT_FALSE(mask.accepts(40.0 * kDegToRad, 19.9));
}

// Google's IonosphericDelayMeters in GSDC 2022 device_gnss.csv is GPS Klobuchar with the coefficients
// of the day's GPS nav header (brdc1190.21n ION ALPHA/BETA), evaluated at the WLS position with
// Google's own az/el, scaled by (f_L1/f)^2 for every constellation (GPS L1/L5, GLONASS G1, BeiDou
// B1I, Galileo E1/E5a). Agreement < 1 mm (measured ~1e-4 m: WLS position and az/el rounding).
// Google's TroposphericDelayMeters is NOT Saastamoinen: it is ~3 % larger at high elevation (see
// docs/results.md); not asserted.
TEST(AtmosphereTest, KlobucharMatchesGoogleDerived2022) {
  const auto nav = canyon::io::read_rinex_nav(canyon_test::data_path("gsdc-excerpts/rinex/nav/brdc1190.21n"));
  ASSERT_TRUE(nav.header.gps_iono.valid());
  const auto rows = canyon_test::read_named_csv(canyon_test::data_path("gsdc-excerpts/google_decimeter_2022/device_gnss.csv"));
  int n = 0;
  double max_d = 0.0;
  for (const auto& r : rows) {
    if (r.at("SvPositionXEcefMeters").empty() || r.at("IonosphericDelayMeters").empty()) continue;
    const Eigen::Vector3d rx(std::stod(r.at("WlsPositionXEcefMeters")), std::stod(r.at("WlsPositionYEcefMeters")),
                             std::stod(r.at("WlsPositionZEcefMeters")));
    const GpsTime t = GpsTime::from_gps_nanos(static_cast<std::int64_t>(std::stod(r.at("ArrivalTimeNanosSinceGpsEpoch"))));
    const AzEl ae{std::stod(r.at("SvAzimuthDegrees")) * kDegToRad, std::stod(r.at("SvElevationDegrees")) * kDegToRad};
    const double f = std::stod(r.at("CarrierFrequencyHz"));
    const double ion = scale_iono_delay(klobuchar_delay_m(nav.header.gps_iono, ecef_to_geodetic(rx), ae, t), kFreqL1_hz, f);
    max_d = std::max(max_d, std::fabs(ion - std::stod(r.at("IonosphericDelayMeters"))));
    ++n;
  }
  std::printf("Google iono: %d signals, max |d| %.2e m\n", n, max_d);
  EXPECT_GE(n, 150);  // all rows with a satellite state (154)
  EXPECT_LT(max_d, 1e-3);
}
