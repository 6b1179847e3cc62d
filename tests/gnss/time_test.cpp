// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <canyon/gnss/time.hpp>

using canyon::gnss::GpsTime;
using canyon::gnss::TimeScale;

// Known anchors: GPS week 1024 began 1999-08-22 and week 2048 on 2019-04-07 (the two week-number
// rollovers); 2021-04-28 (GSDC MTV drive) is a Wednesday of week 2155.
TEST(GpsTime, WeekAnchors) {
  EXPECT_EQ(GpsTime::from_calendar(1999, 8, 22, 0, 0, 0).week(), 1024);
  EXPECT_EQ(GpsTime::from_calendar(1999, 8, 22, 0, 0, 0).tow_s(), 0.0);
  EXPECT_EQ(GpsTime::from_calendar(2019, 4, 7, 0, 0, 0).week(), 2048);
  const GpsTime t = GpsTime::from_calendar(2021, 4, 28, 13, 50, 0.25);
  EXPECT_EQ(t.week(), 2155);
  EXPECT_DOUBLE_EQ(t.tow_s(), 3 * 86400 + 13 * 3600 + 50 * 60 + 0.25);
  EXPECT_EQ(GpsTime::from_week_tow(2155, t.tow_s()), t);
}

TEST(GpsTime, WeekRolloverArithmetic) {
  GpsTime t = GpsTime::from_week_tow(2047, 604799.5);
  t += 1.0;
  EXPECT_EQ(t.week(), 2048);
  EXPECT_DOUBLE_EQ(t.tow_s(), 0.5);
  EXPECT_DOUBLE_EQ(t - GpsTime::from_week_tow(2047, 604799.5), 1.0);
  const GpsTime back = t - 1.0;
  EXPECT_EQ(back.week(), 2047);
  EXPECT_DOUBLE_EQ(back.tow_s(), 604799.5);
  // Negative TOW and TOW beyond a week normalise into the neighbouring week.
  EXPECT_EQ(GpsTime::from_week_tow(2100, -1.0), GpsTime::from_week_tow(2099, 604799.0));
  EXPECT_EQ(GpsTime::from_week_tow(2100, 604800.0 + 3.0), GpsTime::from_week_tow(2101, 3.0));
  EXPECT_EQ(canyon::gnss::resolve_week_rollover(2155 % 1024, 2150), 2155);
  EXPECT_EQ(canyon::gnss::resolve_week_rollover(1023, 2050), 2047);
  EXPECT_EQ(canyon::gnss::resolve_week_rollover(1, 2046), 2049);
}

TEST(GpsTime, FractionInvariantAndPrecision) {
  const GpsTime a = GpsTime::from_seconds(100, 0.999999999);
  const GpsTime b = a + 1e-9;
  EXPECT_GE(b.frac_s(), 0.0);
  EXPECT_LT(b.frac_s(), 1.0);
  EXPECT_NEAR(b - a, 1e-9, 1e-15);
  // Nanoseconds survive at 2021 epochs (a double of seconds would keep only ~0.2 us).
  const std::int64_t ns = 1303610400123456789LL;
  const GpsTime t = GpsTime::from_gps_nanos(ns);
  EXPECT_EQ(t.whole_s(), 1303610400);
  EXPECT_NEAR(t.frac_s(), 0.123456789, 1e-15);
  EXPECT_EQ(t.to_gps_nanos(), ns);
  EXPECT_EQ(GpsTime::from_gps_nanos(-1).whole_s(), -1);
  EXPECT_NEAR(GpsTime::from_gps_nanos(-1).frac_s(), 1.0 - 1e-9, 1e-15);
  EXPECT_LT(GpsTime::from_seconds(5, 0.1), GpsTime::from_seconds(5, 0.2));
  EXPECT_LE(GpsTime::from_seconds(5, 0.1), GpsTime::from_seconds(5, 0.1));
  EXPECT_GT(GpsTime::from_seconds(6), GpsTime::from_seconds(5, 0.9));
  EXPECT_NE(GpsTime::from_seconds(6), GpsTime::from_seconds(5, 0.9));
}

TEST(GpsTime, LeapSeconds) {
  EXPECT_EQ(canyon::gnss::leap_seconds_at(GpsTime::from_calendar(1980, 1, 6, 0, 0, 0)), 0);
  EXPECT_EQ(canyon::gnss::leap_seconds_at(GpsTime::from_calendar(2005, 6, 1, 0, 0, 0)), 13);
  EXPECT_EQ(canyon::gnss::leap_seconds_at(GpsTime::from_calendar(2016, 6, 1, 0, 0, 0)), 17);
  EXPECT_EQ(canyon::gnss::leap_seconds_at(GpsTime::from_calendar(2021, 4, 28, 0, 0, 0)), 18);
  // 2016-12-31 23:59:60 UTC was inserted: one UTC "second" apart on the clock, two seconds of GPST.
  const GpsTime before = GpsTime::from_calendar(2016, 12, 31, 23, 59, 59, TimeScale::UTC);
  const GpsTime after = GpsTime::from_calendar(2017, 1, 1, 0, 0, 0, TimeScale::UTC);
  EXPECT_DOUBLE_EQ(after - before, 2.0);
  EXPECT_EQ(before.leap_seconds(), 17);
  EXPECT_EQ(after.leap_seconds(), 18);
  // 23:59:60 UTC, the inserted second itself, is the GPST second between them.
  const GpsTime leap = GpsTime::from_calendar(2016, 12, 31, 23, 59, 60.5, TimeScale::UTC);
  EXPECT_DOUBLE_EQ(leap - before, 1.5);
  EXPECT_DOUBLE_EQ(after - leap, 0.5);
  const auto lc = leap.to_calendar(TimeScale::UTC);
  EXPECT_EQ(lc.year, 2016);
  EXPECT_EQ(lc.minute, 59);
  EXPECT_DOUBLE_EQ(lc.second, 60.5);
  EXPECT_EQ(after.to_calendar(TimeScale::UTC).second, 0.0);
  // GPST 2017-01-01 00:00:18 is UTC midnight; the GPST second before it is the leap second itself.
  EXPECT_EQ(after, GpsTime::from_calendar(2017, 1, 1, 0, 0, 18));
  EXPECT_EQ(GpsTime::from_calendar(2017, 1, 1, 0, 0, 16).to_calendar(TimeScale::UTC).second, 59.0);
  // 1981-07-01, the first insertion.
  EXPECT_DOUBLE_EQ(GpsTime::from_calendar(1981, 7, 1, 0, 0, 0, TimeScale::UTC) -
                       GpsTime::from_calendar(1981, 6, 30, 23, 59, 59, TimeScale::UTC),
                   2.0);
}

TEST(GpsTime, UnixMilliseconds) {
  // 2017-01-01T00:00:00Z = 1483228800 s Unix = 1167264018 s GPS (published conversions agree).
  const GpsTime t = GpsTime::from_unix_ms(1483228800000LL);
  EXPECT_EQ(t.whole_s(), 1167264018);
  EXPECT_EQ(t.to_unix_ms(), 1483228800000LL);
  const GpsTime u = GpsTime::from_unix_ms(1619617800123LL);  // 2021-04-28T13:50:00.123Z
  EXPECT_EQ(u.to_unix_ms(), 1619617800123LL);
  EXPECT_NEAR(u - GpsTime::from_calendar(2021, 4, 28, 13, 50, 18.123, TimeScale::GPST), 0.0, 1e-12);
  EXPECT_EQ(GpsTime::from_unix_ms(315964800000LL), GpsTime());
}

TEST(GpsTime, DayBoundaryCalendar) {
  // GPST 2021-01-01 00:00:10 is still 2020-12-31 in UTC (GPST - UTC = 18 s).
  const GpsTime t = GpsTime::from_calendar(2021, 1, 1, 0, 0, 10);
  const auto c = t.to_calendar(TimeScale::UTC);
  EXPECT_EQ(c.year, 2020);
  EXPECT_EQ(c.month, 12);
  EXPECT_EQ(c.day, 31);
  EXPECT_EQ(c.hour, 23);
  EXPECT_EQ(c.minute, 59);
  EXPECT_DOUBLE_EQ(c.second, 52.0);
  const auto g = GpsTime::from_calendar(2020, 2, 29, 23, 59, 59.5).to_calendar();
  EXPECT_EQ(g.month, 2);
  EXPECT_EQ(g.day, 29);
  EXPECT_DOUBLE_EQ(g.second, 59.5);
  EXPECT_EQ(GpsTime::from_calendar(2021, 4, 28, 13, 50, 0.0004).to_string(), "2021-04-28T13:50:00.000 GPST");
  EXPECT_EQ(GpsTime::from_calendar(2021, 4, 28, 13, 59, 59.9996).to_string(), "2021-04-28T14:00:00.000 GPST");
  EXPECT_EQ(GpsTime::from_calendar(2021, 4, 28, 13, 50, 0).to_string(TimeScale::UTC, 0), "2021-04-28T13:49:42 UTC");
}

TEST(GpsTime, BeiDouTime) {
  // BDT week 0 starts 2006-01-01 00:00:00 UTC = GPS week 1356 TOW 14 s; BDT = GPST - 14 s.
  const GpsTime epoch = GpsTime::from_bdt_week_tow(0, 0.0);
  EXPECT_EQ(epoch, GpsTime::from_calendar(2006, 1, 1, 0, 0, 0, TimeScale::UTC));
  EXPECT_EQ(epoch, GpsTime::from_calendar(2006, 1, 1, 0, 0, 0, TimeScale::BDT));
  EXPECT_EQ(epoch.week(), 1356);
  EXPECT_DOUBLE_EQ(epoch.tow_s(), 14.0);
  const GpsTime t = GpsTime::from_week_tow(2155, 309000.0);
  EXPECT_EQ(t.bdt_week(), 2155 - 1356);
  EXPECT_DOUBLE_EQ(t.bdt_tow_s(), 309000.0 - 14.0);
  // Just after GPS week start, BDT is still in the previous BDT week.
  const GpsTime w = GpsTime::from_week_tow(2155, 5.0);
  EXPECT_EQ(w.bdt_week(), 2155 - 1356 - 1);
  EXPECT_DOUBLE_EQ(w.bdt_tow_s(), 604800.0 - 9.0);
  EXPECT_EQ(GpsTime::from_bdt_week_tow(w.bdt_week(), w.bdt_tow_s()), w);
  const auto cb = GpsTime::from_calendar(2021, 4, 28, 13, 50, 30.0).to_calendar(TimeScale::BDT);
  EXPECT_EQ(cb.minute, 50);
  EXPECT_DOUBLE_EQ(cb.second, 16.0);
}

TEST(GpsTime, GalileoTime) {
  const GpsTime t = GpsTime::from_week_tow(2155, 1234.5);
  EXPECT_EQ(t.gst_week(), 1131);
  EXPECT_DOUBLE_EQ(t.gst_tow_s(), 1234.5);
  EXPECT_EQ(GpsTime::from_gst_week_tow(1131, 1234.5), t);
  EXPECT_EQ(GpsTime::from_gst_week_tow(0, 0.0), GpsTime::from_calendar(1999, 8, 22, 0, 0, 0, TimeScale::GST));
}

TEST(GpsTime, GlonassTime) {
  // GLONASST = UTC + 3 h, so 22:30 UTC is 01:30 of the next GLONASS day.
  const GpsTime t = GpsTime::from_calendar(2021, 4, 28, 22, 30, 0, TimeScale::UTC);
  EXPECT_DOUBLE_EQ(t.glonass_tod_s(), 5400.0);
  EXPECT_EQ(t, GpsTime::from_calendar(2021, 4, 29, 1, 30, 0, TimeScale::GLONASST));
  const auto c = t.to_calendar(TimeScale::GLONASST);
  EXPECT_EQ(c.day, 29);
  EXPECT_EQ(c.hour, 1);
  // GPST 13:50:18 -> UTC 13:50:00 -> GLONASST 16:50:00.
  EXPECT_DOUBLE_EQ(GpsTime::from_calendar(2021, 4, 28, 13, 50, 18).glonass_tod_s(), 16 * 3600 + 50 * 60);
}

TEST(GpsTime, NonFiniteOffsetsThrow) {
  GpsTime t = GpsTime::from_week_tow(2155, 0.0);
  EXPECT_THROW(t += std::nan(""), canyon::Error);
  EXPECT_THROW((void)(t + 1e300), canyon::Error);
  EXPECT_THROW((void)GpsTime::from_seconds(0, std::numeric_limits<double>::infinity()), canyon::Error);
  EXPECT_EQ(t, GpsTime::from_week_tow(2155, 0.0));  // unchanged after the failed +=
}
