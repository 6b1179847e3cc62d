// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <unordered_set>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/satellite.hpp>

using namespace canyon::gnss;

TEST(Satellite, SystemChars) {
  for (int i = 0; i < kNumSystems; ++i) {
    const auto s = static_cast<System>(i);
    EXPECT_EQ(system_from_char(system_char(s)), s);
  }
  EXPECT_EQ(system_char(System::BeiDou), 'C');
  EXPECT_FALSE(system_from_char('X').has_value());
}

TEST(Satellite, ParseAndPrint) {
  EXPECT_EQ(parse_sat_id("G05"), (SatId{System::GPS, 5}));
  EXPECT_EQ(parse_sat_id("G 5"), (SatId{System::GPS, 5}));
  EXPECT_EQ(parse_sat_id(" E30 "), (SatId{System::Galileo, 30}));
  EXPECT_EQ(parse_sat_id("C59"), (SatId{System::BeiDou, 59}));
  EXPECT_EQ(parse_sat_id("S123"), (SatId{System::SBAS, 23}));
  EXPECT_EQ(parse_sat_id("J194"), (SatId{System::QZSS, 2}));
  EXPECT_EQ(parse_sat_id("12", System::GPS), (SatId{System::GPS, 12}));
  EXPECT_FALSE(parse_sat_id("12").has_value());
  EXPECT_FALSE(parse_sat_id("G00").has_value());
  EXPECT_FALSE(parse_sat_id("G33").has_value());
  EXPECT_FALSE(parse_sat_id("X01").has_value());
  EXPECT_FALSE(parse_sat_id("G0a").has_value());
  EXPECT_EQ((SatId{System::GPS, 5}).to_string(), "G05");
  EXPECT_EQ((SatId{System::SBAS, 23}).to_string(), "S23");
  EXPECT_EQ(sat_from_svid(System::QZSS, 193), (SatId{System::QZSS, 1}));
  EXPECT_EQ(sat_from_svid(System::SBAS, 131), (SatId{System::SBAS, 31}));
}

TEST(Satellite, OrderHashAndDenseIndex) {
  EXPECT_LT((SatId{System::GPS, 32}), (SatId{System::GLONASS, 1}));
  EXPECT_LT((SatId{System::GPS, 3}), (SatId{System::GPS, 4}));
  std::unordered_set<SatId> set;
  for (int i = 0; i < kNumSatSlots; ++i) {
    const SatId s = sat_from_dense_index(i);
    ASSERT_TRUE(s.valid());
    ASSERT_EQ(dense_index(s), i);
    set.insert(s);
  }
  EXPECT_EQ(static_cast<int>(set.size()), kNumSatSlots);
  EXPECT_EQ(dense_index(SatId{System::GPS, 0}), -1);
  EXPECT_EQ(dense_index(SatId{System::GPS, 1}), 0);
  EXPECT_EQ(dense_index(SatId{System::GLONASS, 1}), 32);
}

// RINEX 3 band digits -> bands and frequencies (RINEX 3.05 Tables 4-10).
TEST(Satellite, BandsFromRinex) {
  EXPECT_EQ(band_from_rinex(System::GPS, '5'), Band::L5);
  EXPECT_EQ(band_from_rinex(System::Galileo, '7'), Band::E5b);
  EXPECT_EQ(band_from_rinex(System::BeiDou, '2'), Band::B1I);
  EXPECT_EQ(band_from_rinex(System::BeiDou, '1'), Band::B1C);
  EXPECT_FALSE(band_from_rinex(System::GLONASS, '5').has_value());
  EXPECT_DOUBLE_EQ(band_frequency_hz(Band::B1I), 1561.098e6);
  EXPECT_DOUBLE_EQ(band_frequency_hz(Band::G1, -7), 1602.0e6 - 7 * 0.5625e6);
  EXPECT_DOUBLE_EQ(band_frequency_hz(Band::E5a), 1176.45e6);
  EXPECT_NEAR(wavelength_m(kFreqL1_hz), 0.19029367, 1e-8);
}
