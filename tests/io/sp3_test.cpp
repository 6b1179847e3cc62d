// SPDX-License-Identifier: MIT
// SP3 reader and Lagrange interpolation.
#include <gtest/gtest.h>

#include <canyon/io/sp3.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;
using canyon::io::Sp3Orbit;
using canyon_test::data_path;

TEST(Sp3, HeaderAndRecords) {
  const auto o = Sp3Orbit::read(data_path("gsdc-excerpts/sp3/COD0MGXFIN_20211180000_01D_05M_ORB.SP3"));
  EXPECT_EQ(o.version, 'd');
  EXPECT_EQ(o.coordinate_system, "IGb14");
  EXPECT_EQ(o.time_system, "GPS");
  EXPECT_DOUBLE_EQ(o.interval_s, 300.0);
  EXPECT_EQ(o.satellites().size(), 116u);
  ASSERT_EQ(o.epochs().size(), 73u);
  EXPECT_EQ(o.epochs().front(), GpsTime::from_calendar(2021, 4, 28, 18, 0, 0));
  EXPECT_EQ(o.epochs().back(), GpsTime::from_calendar(2021, 4, 29, 0, 0, 0));
  const auto g = Sp3Orbit::read(data_path("gsdc-excerpts/sp3/grg21553.sp3"));
  EXPECT_EQ(g.version, 'c');
  // grg21553.sp3 first epoch: "PR01  13818.344365  11019.631511  18392.405369     78.600322"
  const SatId r01{System::GLONASS, 1};
  ASSERT_TRUE(g.has(r01));
  EXPECT_NEAR(g.position_at(0, r01).x(), 13818344.365, 1e-6);
  EXPECT_NEAR(g.position_at(0, r01).z(), 18392405.369, 1e-6);
  EXPECT_NEAR(g.clock_at(0, r01), 78.600322e-6, 1e-15);
  EXPECT_FALSE(g.has(SatId{System::BeiDou, 1}));
}

// Interpolation: exact at the nodes; between nodes in the interior the order-10 and order-8
// polynomials agree to < 1 mm (5 min spacing); within 5 epochs of either end the window becomes
// one-sided and the two differ by up to ~1 cm (bound 2 cm). The velocity of the interpolant
// matches a difference of interpolated positions and is the ECEF speed of a GPS satellite
// (2.5-3.3 km/s; 3.87 km/s inertial). Outside the span nothing is returned.
TEST(Sp3, LagrangeInterpolation) {
  const auto o = Sp3Orbit::read(data_path("gsdc-excerpts/sp3/COD0MGXFIN_20211180000_01D_05M_ORB.SP3"));
  const SatId g05{System::GPS, 5};
  const auto at_node = o.interpolate(g05, o.epochs()[20]);
  ASSERT_TRUE(at_node);
  EXPECT_LT((at_node->position_m - o.position_at(20, g05)).norm(), 1e-6);
  EXPECT_NEAR(at_node->clock_bias_s, o.clock_at(20, g05), 1e-18);
  int n = 0;
  const std::size_t ne = o.epochs().size();
  for (std::size_t k = 0; k + 1 < ne; k += 3) {
    const GpsTime t = o.epochs()[k] + 137.0;
    const auto a = o.interpolate(g05, t, 10), b = o.interpolate(g05, t, 8);
    ASSERT_TRUE(a && b);
    const bool interior = k >= 5 && k + 6 < ne;
    EXPECT_LT((a->position_m - b->position_m).norm(), interior ? 1e-3 : 2e-2) << t.to_string();
    const auto m = o.interpolate(g05, t - 0.5), p = o.interpolate(g05, t + 0.5);
    EXPECT_LT((a->velocity_mps - (p->position_m - m->position_m)).norm(), 1e-3);
    EXPECT_GT(a->velocity_mps.norm(), 2500.0);
    EXPECT_LT(a->velocity_mps.norm(), 3300.0);
    ++n;
  }
  EXPECT_GE(n, 10);
  EXPECT_FALSE(o.interpolate(g05, o.epochs().back() + 1.0));
  EXPECT_FALSE(o.interpolate(g05, o.epochs().front() - 1.0));
  EXPECT_FALSE(o.interpolate(SatId{System::BeiDou, 60}, o.epochs()[3]));
}

TEST(Sp3, Errors) {
  EXPECT_THROW((void)Sp3Orbit::parse("not sp3\n", "x.sp3"), canyon::ParseError);
  EXPECT_THROW((void)Sp3Orbit::parse("#zP2021\n", "x.sp3"), canyon::ParseError);
  const std::string bad =
      "#dP2021  4 28 18  0  0.00000000       1 d+D   IGb14 FIT AIUB\n"
      "## 2155 259200.00000000   300.00000000 59332 0.0000000000000\n"
      "+    1   G01  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0\n"
      "*  2021  4 28 18  0  0.00000000\n"
      "PG01  13818.34x365  11019.631511  18392.405369     78.600322\n";
  try {
    (void)Sp3Orbit::parse(bad, "bad.sp3");
    FAIL();
  } catch (const canyon::ParseError& e) {
    EXPECT_EQ(e.line(), 5u);
    EXPECT_EQ(e.field(), "x");
  }
}
