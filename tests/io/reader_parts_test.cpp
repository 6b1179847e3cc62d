// SPDX-License-Identifier: MIT
// The parts the two large readers are made of, each on its own: the RINEX epoch line read from the
// RINEX 2 and RINEX 3 column tables, the observation type lists read over continuation lines, the
// Android State-bit checks that choose the period a pseudorange is known modulo, and the GnssLogger
// record fields with their errors naming file, line and column.

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/rinex_obs.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace reader_parts_test {

using canyon::ParseError;
using canyon::gnss::GpsTime;
using canyon::gnss::System;

/// `text` written into `line` from 0-based column `col` (the line padded with blanks as needed).
void put(std::string& line, std::size_t col, const std::string& text) {
  if (line.size() < col + text.size()) line.resize(col + text.size(), ' ');
  line.replace(col, text.size(), text);
}

/// A header line: `body` in columns 1-60, `label` from column 61.
std::string header_line(const std::string& body, const std::string& label) {
  std::string l = body;
  l.resize(60, ' ');
  return l + label + "\n";
}

TEST(RinexEpochLine, SameEpochReadAlikeFromTheRinex2AndRinex3Columns) {
  // 2021-04-28 19:07:30.5, flag 1, 12 satellites, clock offset 0.000123456789 s.
  std::string v3 = "> 2021 04 28 19 07 30.5000000  1 12";
  put(v3, 41, " 0.000123456789");
  std::string v2 = " 21  4 28 19  7 30.5000000  1 12G01G02G03G04G05G06G07G08G09G10G11G12";
  put(v2, 68, "  .000123457");
  const canyon::detail::RinexObsFields p("f.obs");
  const auto e3 = canyon::detail::read_rinex_epoch_line(p, v3, 5, "GPS", canyon::detail::kRinex3Body.epoch);
  const auto e2 = canyon::detail::read_rinex_epoch_line(p, v2, 5, "GPS", canyon::detail::kRinex2Body.epoch);
  const GpsTime t = GpsTime::from_calendar(2021, 4, 28, 19, 7, 30.5, canyon::gnss::TimeScale::GPST);
  for (const auto* e : {&e3, &e2}) {
    EXPECT_EQ(e->flag, 1);
    EXPECT_EQ(e->nsat, 12);
    ASSERT_TRUE(e->time.has_value());
    EXPECT_EQ(e->time->whole_s(), t.whole_s());
    EXPECT_DOUBLE_EQ(e->time->frac_s(), 0.5);
  }
  EXPECT_DOUBLE_EQ(e3.clock_offset_s, 0.000123456789);
  EXPECT_DOUBLE_EQ(e2.clock_offset_s, 0.000123457);
  EXPECT_EQ(canyon::detail::rinex_epoch_time_text(v3, canyon::detail::kRinex3Body.epoch), "2021 04 28 19 07 30.5000000");
  EXPECT_EQ(canyon::detail::rinex_epoch_time_text(v2, canyon::detail::kRinex2Body.epoch), "21  4 28 19  7 30.5000000");
}

TEST(RinexEpochLine, TwoDigitYearsMarkerAndFieldErrors) {
  const canyon::detail::RinexObsFields p("f.obs");
  const auto& c2 = canyon::detail::kRinex2Body.epoch;
  const auto& c3 = canyon::detail::kRinex3Body.epoch;
  const auto y79 = canyon::detail::read_rinex_epoch_line(p, " 79  1  1  0  0  0.0000000  0  0", 1, "GPS", c2);
  const auto y80 = canyon::detail::read_rinex_epoch_line(p, " 80  1  6  0  0  0.0000000  0  0", 1, "GPS", c2);
  EXPECT_EQ(y79.time->whole_s(), GpsTime::from_calendar(2079, 1, 1, 0, 0, 0.0, canyon::gnss::TimeScale::GPST).whole_s());
  EXPECT_EQ(y80.time->whole_s(), 0);  // 1980-01-06 00:00:00 is the GPS epoch
  // A blank time (an event line) gives no time and no error.
  const auto blank = canyon::detail::read_rinex_epoch_line(p, ">                              4  2", 9, "GPS", c3);
  EXPECT_FALSE(blank.time.has_value());
  EXPECT_EQ(blank.flag, 4);
  EXPECT_EQ(blank.nsat, 2);
  auto error_of = [&](const std::string& l, const canyon::detail::RinexEpochColumns& c) -> ParseError {
    try {
      (void)canyon::detail::read_rinex_epoch_line(p, l, 17, "GPS", c);
    } catch (const ParseError& e) {
      return e;
    }
    ADD_FAILURE() << "no error for '" << l << "'";
    return ParseError("", 0, "", "");
  };
  const ParseError no_marker = error_of("  2021 04 28 19 07 30.5000000  0 12", c3);
  EXPECT_EQ(no_marker.line(), 17u);
  EXPECT_EQ(no_marker.field(), "epoch");
  EXPECT_NE(std::string(no_marker.what()).find("f.obs:17"), std::string::npos) << no_marker.what();
  EXPECT_EQ(error_of("> 2021 04 28 19 x7 30.5000000  0 12", c3).field(), "epoch minute");
  EXPECT_EQ(error_of(" 21  4 28 19  7 30.5000000  x 12", c2).field(), "epoch flag");
  EXPECT_EQ(error_of(" 21 13 28 19  7 30.5000000  0 12", c2).field(), "epoch");  // month 13 out of range
}

std::string rinex3_header(const std::string& continuation) {
  std::string v = "     3.04";
  put(v, 20, "OBSERVATION DATA");
  put(v, 40, "M");
  return header_line(v, "RINEX VERSION / TYPE") +
         header_line("G   15 C1C L1C D1C S1C C2W L2W D2W S2W C5Q L5Q D5Q S5Q C1W", "SYS / # / OBS TYPES") +
         header_line(continuation, "SYS / # / OBS TYPES") + header_line("", "END OF HEADER");
}

TEST(RinexObsTypeLists, ContinuationLinesAreReadLikeTheFirstLine) {
  const auto f3 = canyon::io::parse_rinex_obs(rinex3_header("       L1W S1W"), "h3.rnx");
  const auto& g = f3.header.obs_types[static_cast<int>(System::GPS)];
  const std::vector<std::string> want3 = {"C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "D2W", "S2W",
                                          "C5Q", "L5Q", "D5Q", "S5Q", "C1W", "L1W", "S1W"};
  ASSERT_EQ(g.size(), want3.size());
  for (std::size_t i = 0; i < want3.size(); ++i) {
    EXPECT_EQ(g[i].code, want3[i]);
    EXPECT_EQ(g[i].kind, want3[i][0]);
    EXPECT_EQ(g[i].signal.band, want3[i][1]);
    EXPECT_EQ(g[i].signal.attribute, want3[i][2]);
  }
  EXPECT_EQ(f3.header.end_of_header_line, 4u);
  // A continuation line with fewer types than announced names itself and the label.
  try {
    (void)canyon::io::parse_rinex_obs(rinex3_header("       L1W"), "h3.rnx");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "SYS / # / OBS TYPES");
    EXPECT_NE(std::string(e.what()).find("fewer observation types than announced"), std::string::npos) << e.what();
  }

  std::string v = "     2.11";
  put(v, 20, "OBSERVATION DATA");
  put(v, 40, "G");
  const std::string h2 = header_line(v, "RINEX VERSION / TYPE") +
                         header_line("    11    C1    L1    L2    P1    P2    D1    D2    S1    S2", "# / TYPES OF OBSERV") +
                         header_line("          C5    L5", "# / TYPES OF OBSERV") + header_line("", "END OF HEADER");
  const auto f2 = canyon::io::parse_rinex_obs(h2, "h2.05o");
  const std::vector<std::string> want2 = {"C1", "L1", "L2", "P1", "P2", "D1", "D2", "S1", "S2", "C5", "L5"};
  EXPECT_EQ(f2.header.rinex2_obs_types, want2);
  // Every system gets the list, mapped to RINEX 3 signals (GPS P2 -> 2W, C5 -> 5X).
  const auto& g2 = f2.header.obs_types[static_cast<int>(System::GPS)];
  ASSERT_EQ(g2.size(), want2.size());
  EXPECT_EQ(g2[4].signal.band, '2');
  EXPECT_EQ(g2[4].signal.attribute, 'W');
  EXPECT_EQ(g2[9].signal.band, '5');
  EXPECT_EQ(g2[9].signal.attribute, 'X');
  EXPECT_EQ(f2.header.obs_types[static_cast<int>(System::Galileo)].size(), want2.size());
}

TEST(AndroidCodePeriod, StateBitsChooseThePeriodAndTheShift) {
  namespace st = canyon::io::android_state;
  using canyon::io::AndroidReject;
  const canyon::io::AndroidLogOptions opt;
  constexpr std::int64_t kWeekNs = 604800LL * 1000000000LL, kDayNs = 86400LL * 1000000000LL;
  std::int64_t period = 0, shift = 0;
  auto why = [&](System sys, std::uint32_t state, const canyon::io::AndroidLogOptions& o) {
    return canyon::detail::android_code_period(sys, state, o, period, shift);
  };
  EXPECT_FALSE(why(System::GPS, st::kCodeLock | st::kTowDecoded, opt));
  EXPECT_EQ(period, kWeekNs);
  EXPECT_EQ(shift, 0);
  EXPECT_FALSE(why(System::GLONASS, st::kCodeLock | st::kGloTodKnown, opt));
  EXPECT_EQ(period, kDayNs);
  EXPECT_FALSE(why(System::BeiDou, st::kCodeLock | st::kTowKnown, opt));
  EXPECT_EQ(period, kWeekNs);
  EXPECT_EQ(shift, -14LL * 1000000000LL);  // BDT = GPST - 14 s
  EXPECT_FALSE(why(System::Galileo, st::kGalE1bcCodeLock | st::kGalE1c2ndCodeLock, opt));
  EXPECT_EQ(period, 100000000);  // E1C secondary code: known modulo 100 ms
  canyon::io::AndroidLogOptions no100 = opt;
  no100.galileo_100ms = false;
  EXPECT_EQ(why(System::Galileo, st::kGalE1bcCodeLock | st::kGalE1c2ndCodeLock, no100), AndroidReject::kTimeOfWeekUnknown);
  EXPECT_EQ(why(System::GPS, st::kTowDecoded, opt), AndroidReject::kNoCodeLock);
  EXPECT_EQ(why(System::GLONASS, st::kCodeLock | st::kTowDecoded, opt), AndroidReject::kTimeOfWeekUnknown);
  EXPECT_EQ(why(System::GPS, st::kCodeLock | st::kTowDecoded | st::kMsecAmbiguous, opt), AndroidReject::kMsecAmbiguous);
  // No code lock is reported before an ambiguous millisecond.
  EXPECT_EQ(why(System::QZSS, st::kTowDecoded | st::kMsecAmbiguous, opt), AndroidReject::kNoCodeLock);
}

TEST(AndroidRecordFields, TypedFieldsAndErrorsNamingFileLineAndColumn) {
  const std::string name = "log.txt";
  canyon::detail::AndroidRecordFields r(name);
  const std::vector<std::string> cols = {"Raw", "TimeNanos", "Cn0DbHz", "Svid"};
  r.split("Raw, 12 ,x,");
  r.set_record(&cols, 7);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[1], "12");
  EXPECT_EQ(r.col("Svid"), 3);
  EXPECT_EQ(r.col("State"), -1);
  EXPECT_DOUBLE_EQ(r.num(1), 12.0);
  EXPECT_EQ(r.i64(1, true).value(), 12);
  EXPECT_TRUE(std::isnan(r.num(3)));   // blank
  EXPECT_TRUE(std::isnan(r.num(-1)));  // no such column
  EXPECT_FALSE(r.i64(3, false).has_value());
  auto error_of = [&](auto&& f) -> ParseError {
    try {
      f();
    } catch (const ParseError& e) {
      return e;
    }
    ADD_FAILURE() << "no error";
    return ParseError("", 0, "", "");
  };
  const ParseError bad = error_of([&] { (void)r.num(2); });
  EXPECT_EQ(bad.file(), name);
  EXPECT_EQ(bad.line(), 7u);
  EXPECT_EQ(bad.field(), "Cn0DbHz");
  EXPECT_NE(std::string(bad.what()).find("not a number: 'x'"), std::string::npos) << bad.what();
  EXPECT_EQ(error_of([&] { (void)r.i64(3, true); }).field(), "Svid");
  EXPECT_EQ(error_of([&] { (void)r.i64(-1, true); }).field(), "");
  const ParseError el = error_of([&] { r.check_times(-1, 0, 2, std::int64_t{-5}); });
  EXPECT_EQ(el.field(), "Cn0DbHz");
  EXPECT_NE(std::string(el.what()).find("implausible boot-clock time"), std::string::npos) << el.what();
}

}  // namespace reader_parts_test
