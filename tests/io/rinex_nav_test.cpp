// SPDX-License-Identifier: MIT
// RINEX navigation reader: every bundled nav file parses, record counts per system equal an
// independent count of record-start lines (awk over the files, see docs/results.md),
// hand-checked fields, header coefficients, and error reporting.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <canyon/io/rinex_nav.hpp>
#include "gnss_test_util.hpp"

using namespace canyon::gnss;
using canyon::io::parse_rinex_nav;
using canyon::io::read_rinex_nav;
using canyon_test::data_path;

namespace {
struct Expected {
  const char* file;
  std::array<std::size_t, kNumSystems> records;  // G R E C J S I
  std::size_t sbas_skipped;
};
}  // namespace

TEST(RinexNav, RecordCountsOfEveryBundledFile) {
  const Expected cases[] = {
      {"gsdc-excerpts/rinex/nav/BRDC00WRD_S_20230730000_01D_MN.rnx", {4, 6, 38, 4, 4, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/BRDM00DLR_R_20130010000_01D_MN.rnx", {4, 4, 0, 0, 2, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/BRDM00DLR_S_20230730000_01D_MN.rnx", {6, 7, 6, 6, 6, 0, 6}, 6},
      {"gsdc-excerpts/rinex/nav/BRDM00DLR_S_20230730000_01D_MN_no_gps_iono.rnx", {1, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/GOLD00USA_R_20201370000_01D_EN.rnx", {0, 0, 3, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/VOIM00MDG_R_20140010000_01D_MN.rnx", {0, 2, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/WTZS00DEU_R_20230800000_01D_MN.rnx", {0, 0, 0, 2, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/ZIM200CHE_R_20201390000_01D_GN.rnx", {2, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/ZIM200CHE_R_20201390000_01D_RN.rnx", {0, 2, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc0730.17n", {4, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1180.21n", {105, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1190.21n", {106, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1200.21n", {67, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1360.20n", {12, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1370.20g", {0, 4, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1370.20n", {6, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/brdc1370_no_leapseconds.20n", {1, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/zim21380.20g", {0, 4, 0, 0, 0, 0, 0}, 0},
      {"gsdc-excerpts/rinex/nav/zim21380.20n", {4, 0, 0, 0, 0, 0, 0}, 0},
      {"polyu-ublox-static/COM6___9600_250916_020025_blockz.nav", {5, 4, 9, 8, 2, 0, 0}, 3},
      {"nagoya-septentrio-static/base.nav", {13, 19, 67, 32, 3, 0, 0}, 0},
      {"rtklib-testdata/07590920.05n", {162, 0, 0, 0, 0, 0, 0}, 0},
      {"gsdc2021-pixel5/MTV/2020-05-14-US-MTV-1/hour1350.20n", {415, 0, 0, 0, 0, 0, 0}, 0},
  };
  for (const auto& c : cases) {
    const auto d = read_rinex_nav(data_path(c.file));
    for (int s = 0; s < kNumSystems; ++s) {
      EXPECT_EQ(d.records[s], c.records[s]) << c.file << " " << system_name(static_cast<System>(s));
    }
    EXPECT_EQ(d.skipped[static_cast<int>(System::SBAS)], c.sbas_skipped) << c.file;
    EXPECT_EQ(d.skipped_unknown_system, 0u);
    // Every stored record gives a plausible orbit radius: from MEO (GLONASS 19 100 km altitude ->
    // ~25 500 km radius; GPS/Galileo/BeiDou MEO) up to the apogee of QZSS's eccentric quasi-zenith
    // orbit (a = 42 164 km, e ~ 0.075 -> 45 300 km).
    for (const auto& e : d.ephemerides.kepler()) {
      const double r = evaluate(e, e.toe).position_m.norm();
      EXPECT_GT(r, 19.0e6) << c.file << " " << e.sat.to_string();
      EXPECT_LT(r, 46.0e6) << c.file << " " << e.sat.to_string();
    }
  }
}

// Hand-checked against the file text.
TEST(RinexNav, Rinex3GalileoFields) {
  const auto d = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/BRDC00WRD_S_20230730000_01D_MN.rnx"));
  const auto& k = d.ephemerides.kepler();
  const auto it = std::find_if(k.begin(), k.end(), [](const KeplerEphemeris& e) {
    return e.sat == SatId{System::Galileo, 1} && e.data_source == 517;
  });
  ASSERT_NE(it, k.end());
  // E01 2023 03 13 23 50 00 -1.646194141358e-05 3.737454790098e-12 0
  EXPECT_EQ(it->toc, GpsTime::from_calendar(2023, 3, 13, 23, 50, 0));
  EXPECT_DOUBLE_EQ(it->af0_s, -1.646194141358e-05);
  EXPECT_DOUBLE_EQ(it->af1_sps, 3.737454790098e-12);
  EXPECT_EQ(it->iode, 31);
  EXPECT_DOUBLE_EQ(it->sqrt_a, 5.440624574661e+03);
  EXPECT_DOUBLE_EQ(it->toe_sow, 172200.0);
  EXPECT_EQ(it->toe, it->toc);  // Monday 23:50 = TOW 172200
  EXPECT_EQ(it->week, 2253);
  EXPECT_DOUBLE_EQ(it->tgd_s[0], 2.328306436539e-10);
  EXPECT_DOUBLE_EQ(it->tgd_s[1], 2.328306436539e-10);
  EXPECT_DOUBLE_EQ(it->ura_m, 3.12);
  EXPECT_EQ(it->ttr.whole_s(), 0);  // 9.999e8 = unknown transmission time
  // Its F/NAV twin (data sources 258) with BGD(E1,E5b) = 0 is kept as a separate record.
  EXPECT_EQ(std::count_if(k.begin(), k.end(), [&](const KeplerEphemeris& e) {
              return e.sat == it->sat && e.toe == it->toe;
            }), 2);
}

TEST(RinexNav, Rinex3HeaderCoefficients) {
  const auto d = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/BRDM00DLR_S_20230730000_01D_MN.rnx"));
  const auto& h = d.header;
  EXPECT_DOUBLE_EQ(h.version, 3.04);
  EXPECT_EQ(h.system, 'M');
  EXPECT_DOUBLE_EQ(h.gps_iono.alpha[0], 2.6077e-08);
  EXPECT_DOUBLE_EQ(h.gps_iono.beta[3], 1.3107e+05);
  EXPECT_DOUBLE_EQ(h.bds_iono.alpha[3], 1.6093e-06);
  EXPECT_DOUBLE_EQ(h.bds_iono.beta[2], 7.8643e+05);
  EXPECT_DOUBLE_EQ(h.qzss_iono.beta[3], 3.2113e+06);
  EXPECT_DOUBLE_EQ(h.irnss_iono.alpha[0], 7.6368e-08);
  EXPECT_DOUBLE_EQ(h.gal_iono.ai[0], 1.3875e+02);
  EXPECT_DOUBLE_EQ(h.gal_iono.ai[2], 1.8494e-02);
  ASSERT_TRUE(h.leap_seconds.has_value());
  EXPECT_EQ(*h.leap_seconds, 18);
  EXPECT_EQ(h.time_corrections.size(), 10u);
  EXPECT_EQ(h.time_corrections[0].type, "BDUT");
  EXPECT_DOUBLE_EQ(h.time_corrections[0].a0_s, -9.3132257462e-10);
  // G01 2023 03 14 00 00 00: IODE 12, fit interval 4 h, IODC 12, TGD 4.656612873077e-09.
  const EphemerisRef g = d.ephemerides.find({System::GPS, 1}, GpsTime::from_calendar(2023, 3, 14, 0, 0, 0));
  ASSERT_TRUE(g);
  EXPECT_EQ(g.kepler->iode, 12);
  EXPECT_EQ(g.kepler->iodc, 12);
  EXPECT_DOUBLE_EQ(g.kepler->fit_interval_h, 4.0);
  EXPECT_DOUBLE_EQ(g.kepler->tgd_s[0], 4.656612873077e-09);
  EXPECT_EQ(g.kepler->ttr, GpsTime::from_week_tow(2253, 165618.0));
  const auto no_iono = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/BRDM00DLR_S_20230730000_01D_MN_no_gps_iono.rnx"));
  EXPECT_FALSE(no_iono.header.gps_iono.valid());
  EXPECT_TRUE(no_iono.header.bds_iono.valid());
}

TEST(RinexNav, Rinex2GpsHeaderAndFortranExponents) {
  const auto d = read_rinex_nav(data_path("rtklib-testdata/07590920.05n"));
  EXPECT_DOUBLE_EQ(d.header.version, 2.10);
  EXPECT_DOUBLE_EQ(d.header.gps_iono.alpha[0], 1.1180e-08);
  EXPECT_DOUBLE_EQ(d.header.gps_iono.alpha[3], -5.9600e-08);
  EXPECT_DOUBLE_EQ(d.header.gps_iono.beta[0], 8.8060e+04);
  EXPECT_EQ(*d.header.leap_seconds, 13);
  ASSERT_EQ(d.header.time_corrections.size(), 1u);
  EXPECT_DOUBLE_EQ(d.header.time_corrections[0].a0_s, -2.793967723850e-09);
  EXPECT_EQ(d.header.time_corrections[0].ref_time_s, 61440);
  EXPECT_EQ(d.header.time_corrections[0].ref_week, 1061);
  // Two-digit year 05 -> 2005, toe in the week of toc (2005-04-02 is a Saturday of GPS week 1316).
  for (const auto& e : d.ephemerides.kepler()) {
    EXPECT_EQ(e.toc.to_calendar().year, 2005);
    EXPECT_LT(std::fabs(e.toe - e.toc), 7200.0 + 1.0);
  }
  const auto n = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/brdc1370_no_leapseconds.20n"));
  EXPECT_FALSE(n.header.leap_seconds.has_value());
}

TEST(RinexNav, Rinex2GlonassFields) {
  const auto d = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/brdc1370.20g"));
  ASSERT_EQ(d.header.system, 'R');
  const auto& g = d.ephemerides.glonass();
  ASSERT_EQ(g.size(), 4u);
  const GlonassEphemeris& e = g.front();  // R01 20 5 16 0 15 0.0 (UTC)
  EXPECT_EQ(e.sat, (SatId{System::GLONASS, 1}));
  EXPECT_EQ(e.toe, GpsTime::from_calendar(2020, 5, 16, 0, 15, 18.0));  // UTC + 18 s
  EXPECT_DOUBLE_EQ(e.tau_n_s, -0.615818426013e-04);
  EXPECT_DOUBLE_EQ(e.position_m.x(), 0.692037744141e+04 * 1e3);
  EXPECT_DOUBLE_EQ(e.velocity_mps.x(), -0.802021026611e-01 * 1e3);
  EXPECT_DOUBLE_EQ(e.acceleration_mps2.y(), -0.186264514923e-08 * 1e3);
  EXPECT_EQ(e.frequency_channel, 1);
  EXPECT_EQ(d.ephemerides.glonass_channel(e.sat), 1);
  EXPECT_FALSE(d.ephemerides.glonass_channel(SatId{System::GPS, 1}).has_value());
  EXPECT_EQ(d.ephemerides.satellites().size(), 2u);  // R01 and R02, two records each
  EXPECT_EQ(e.health, 0);
  ASSERT_EQ(d.header.time_corrections.size(), 1u);
  EXPECT_DOUBLE_EQ(d.header.time_corrections[0].a0_s, -0.465661287308e-09);
}

TEST(RinexNav, LeadingDotNumbersFromRtkconv) {
  // RTKCONV writes " -.132480636239D-05": no digit before the point, Fortran exponent.
  const auto d = read_rinex_nav(data_path("polyu-ublox-static/COM6___9600_250916_020025_blockz.nav"));
  const auto& k = d.ephemerides.kepler();
  const auto it = std::find_if(k.begin(), k.end(), [](const KeplerEphemeris& e) { return e.sat == SatId{System::QZSS, 3}; });
  ASSERT_NE(it, k.end());
  EXPECT_DOUBLE_EQ(it->af0_s, -0.132480636239e-05);
  EXPECT_DOUBLE_EQ(it->crs_m, 0.445531250000e+03);
  EXPECT_EQ(it->health, 1);
  EXPECT_TRUE(it->healthy());  // QZSS health bit 0 masked as RTKLIB does
}

namespace {
const char* kGoodV3 =
    "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
    "                                                            END OF HEADER\n"
    "G01 2023 03 14 00 00 00 2.030883915722e-04-3.865352482535e-12 0.000000000000e+00\n"
    "     1.200000000000e+01-7.940625000000e+01 3.783729036073e-09 2.407791404577e+00\n"
    "    -4.297122359276e-06 1.251155254431e-02 6.118789315224e-06 5.153655818939e+03\n"
    "     1.728000000000e+05-5.587935447693e-09-2.637111594763e+00-1.918524503708e-07\n"
    "     9.897955881821e-01 2.768750000000e+02 9.405539660537e-01-7.681391389355e-09\n"
    "    -1.153619481453e-10 1.000000000000e+00 2.253000000000e+03 0.000000000000e+00\n"
    "     2.000000000000e+00 0.000000000000e+00 4.656612873077e-09 1.200000000000e+01\n"
    "     1.656180000000e+05\n";
}  // namespace

TEST(RinexNav, MissingTrailingFieldsAndUnknownSystems) {
  std::string text = kGoodV3;
  // An unknown system letter 'X' record of 8 lines: skipped and counted, the G01 record kept.
  std::string x = std::string(kGoodV3).substr(std::string(kGoodV3).find("G01"));
  x[0] = 'X';
  text += x;
  const auto d = parse_rinex_nav(text, "mem.rnx");
  EXPECT_EQ(d.record_count(System::GPS), 1u);
  EXPECT_EQ(d.skipped_unknown_system, 1u);
  // Fit interval missing on the last line -> 0 (unknown), ttr present.
  EXPECT_EQ(d.ephemerides.kepler()[0].fit_interval_h, 0.0);
  EXPECT_EQ(d.ephemerides.kepler()[0].ttr, GpsTime::from_week_tow(2253, 165618.0));
}

TEST(RinexNav, ErrorsNameFileLineAndField) {
  std::string bad = kGoodV3;
  bad.replace(bad.find("5.153655818939e+03"), 18, "5.15365581x939e+03");
  try {
    (void)parse_rinex_nav(bad, "bad.rnx");
    FAIL() << "no exception";
  } catch (const canyon::ParseError& e) {
    EXPECT_EQ(e.file(), "bad.rnx");
    EXPECT_EQ(e.line(), 5u);
    EXPECT_EQ(e.field(), "sqrt(A)");
  }
  // A record of 3 orbit lines followed by another record: malformed, not a cut file.
  std::string truncated = kGoodV3;
  truncated = truncated.substr(0, truncated.find("     9.897955881821e-01"));
  EXPECT_THROW((void)parse_rinex_nav(truncated + std::string(kGoodV3).substr(std::string(kGoodV3).find("G01")), "t.rnx"),
               canyon::ParseError);
  // The same record at the end of the file: the file was cut; the record is dropped and reported.
  const auto cut = parse_rinex_nav(truncated, "t.rnx");
  EXPECT_EQ(cut.total_records(), 0u);
  ASSERT_TRUE(cut.truncation.has_value());
  EXPECT_EQ(cut.truncation->line, 3u);
  EXPECT_NE(cut.truncation->message.find("t.rnx:3: file ends inside the record at line 3 (G01 2023 03 14 00 00 00): 3 of 7 orbit lines; that record dropped"),
            std::string::npos) << cut.truncation->message;
  // RINEX 4 and observation files are refused.
  EXPECT_THROW((void)parse_rinex_nav("     4.00           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n", "v4"),
               canyon::ParseError);
  EXPECT_THROW((void)parse_rinex_nav("     3.04           O: OBSERVATION DATA M                   RINEX VERSION / TYPE\n", "o"),
               canyon::ParseError);
  EXPECT_THROW((void)parse_rinex_nav("no header\n", "x"), canyon::ParseError);
  EXPECT_THROW((void)read_rinex_nav(data_path("does/not/exist.rnx")), canyon::Error);
}

TEST(RinexNav, MergeFiles) {
  auto a = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/brdc1370.20n"));
  const auto b = read_rinex_nav(data_path("gsdc-excerpts/rinex/nav/brdc1370.20g"));
  a.merge(b);
  EXPECT_EQ(a.record_count(System::GPS), 6u);
  EXPECT_EQ(a.record_count(System::GLONASS), 4u);
  EXPECT_EQ(a.ephemerides.glonass().size(), 4u);
  EXPECT_TRUE(a.ephemerides.find({System::GLONASS, 1}, b.ephemerides.glonass()[0].toe));
}

namespace {
// Byte offset of the start of each line of `text`.
std::vector<std::size_t> line_starts(const std::string& text) {
  std::vector<std::size_t> v{0};
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' && i + 1 < text.size()) v.push_back(i + 1);
  return v;
}

std::string read_file(const std::string& path) { return canyon::io::read_text_file(path); }

// The nav files bundled under data/ (uncompressed).
const char* const kNavFiles[] = {
    "gsdc-excerpts/rinex/nav/BRDC00WRD_S_20230730000_01D_MN.rnx", "gsdc-excerpts/rinex/nav/BRDM00DLR_R_20130010000_01D_MN.rnx",
    "gsdc-excerpts/rinex/nav/BRDM00DLR_S_20230730000_01D_MN.rnx", "gsdc-excerpts/rinex/nav/GOLD00USA_R_20201370000_01D_EN.rnx",
    "gsdc-excerpts/rinex/nav/VOIM00MDG_R_20140010000_01D_MN.rnx", "gsdc-excerpts/rinex/nav/WTZS00DEU_R_20230800000_01D_MN.rnx",
    "gsdc-excerpts/rinex/nav/ZIM200CHE_R_20201390000_01D_GN.rnx", "gsdc-excerpts/rinex/nav/ZIM200CHE_R_20201390000_01D_RN.rnx",
    "gsdc-excerpts/rinex/nav/brdc0730.17n",  "gsdc-excerpts/rinex/nav/brdc1180.21n",
    "gsdc-excerpts/rinex/nav/brdc1360.20n",  "gsdc-excerpts/rinex/nav/brdc1370.20g",
    "gsdc-excerpts/rinex/nav/brdc1370.20n",  "gsdc-excerpts/rinex/nav/zim21380.20g",
    "gsdc-excerpts/rinex/nav/zim21380.20n",  "polyu-ublox-static/COM6___9600_250916_020025_blockz.nav",
    "nagoya-septentrio-static/base.nav",     "rtklib-testdata/07590920.05n",
};
}  // namespace

// A nav file cut anywhere inside its last record keeps exactly the records before it: the result
// equals the parse of the file cut just before that record, plus a truncation notice naming the
// record's line. Cuts are made inside a number (the value left would be wrong) and at the start of
// each line the record still needs (a GLONASS record needs 3 orbit lines, the others 7).
TEST(RinexNav, FileCutInsideItsLastRecordKeepsEveryCompleteRecord) {
  for (const char* rel : kNavFiles) {
    const std::string text = read_file(data_path(rel));
    const auto starts = line_starts(text);
    // The last record's first line: after END OF HEADER, the last line starting a record
    // (RINEX 3: a system letter in column 1; RINEX 2: a PRN in columns 1-2).
    const bool v3 = text.compare(5, 1, "3") == 0;
    std::size_t header_end = 0, last = 0;
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const std::string l = text.substr(starts[i], text.find('\n', starts[i]) - starts[i]);
      if (l.find("END OF HEADER") != std::string::npos) header_end = i;
      if (header_end && i > header_end && !l.empty() && (l[0] != ' ' || (!v3 && l.size() > 1 && l[1] != ' '))) last = i;
    }
    ASSERT_GT(last, header_end) << rel;
    const std::size_t rec_begin = starts[last];
    const bool glonass = v3 ? text[rec_begin] == 'R' : text.compare(20, 1, "G") == 0;
    const std::size_t needed_lines = glonass ? 4 : 8;
    const std::size_t rec_end = last + needed_lines < starts.size() ? starts[last + needed_lines] : text.size();
    const auto before = parse_rinex_nav(text.substr(0, rec_begin), rel);
    const auto full = parse_rinex_nav(text, rel);
    ASSERT_EQ(full.total_records(), before.total_records() + 1) << rel;  // the last record is a stored one
    EXPECT_FALSE(full.truncation.has_value()) << rel;
    std::size_t cuts = 0;
    for (std::size_t p = rec_begin + 1; p < rec_end; ++p) {
      const bool line_start = text[p - 1] == '\n';
      // Inside a number: between two characters of one field (values are 19 columns from column
      // 23 (RINEX 2: 22) of the record's first line, column 4 (3) of the others).
      const std::size_t ls = text.rfind('\n', p - 1) + 1, col0 = ls == rec_begin ? (v3 ? 23 : 22) : (v3 ? 4 : 3);
      const bool inside_number = text[p - 1] != ' ' && text[p - 1] != '\n' && text[p] != ' ' && text[p] != '\n' &&
                                 (p - ls < col0 || (p - ls - col0) % 19 != 0);
      if (!line_start && !inside_number) continue;
      if (!line_start && p % 7 != 0 && cuts > 40) continue;  // every line start, a sample of the other cuts
      ++cuts;
      const std::string cut = text.substr(0, p);
      canyon::io::RinexNavData d;
      try {
        d = parse_rinex_nav(cut, rel);
      } catch (const canyon::Error& e) {
        ADD_FAILURE() << rel << " cut at byte " << p << ": " << e.what();
        continue;
      }
      ASSERT_TRUE(d.truncation.has_value()) << rel << " cut at byte " << p;
      EXPECT_EQ(d.truncation->line, last + 1) << rel << " cut at byte " << p;
      EXPECT_EQ(d.truncation->message.rfind(std::string(rel) + ":" + std::to_string(last + 1) + ": file ends inside the record", 0), 0u)
          << d.truncation->message;
      EXPECT_NE(d.truncation->message.find("that record dropped"), std::string::npos) << d.truncation->message;
      EXPECT_NE(summary(d).find("; last record dropped (file cut at line " + std::to_string(last + 1) + ")"), std::string::npos)
          << summary(d);
      EXPECT_EQ(d.records, before.records) << rel << " cut at byte " << p;
      ASSERT_EQ(d.ephemerides.kepler().size(), before.ephemerides.kepler().size()) << rel;
      for (std::size_t i = 0; i < d.ephemerides.kepler().size(); ++i) {
        EXPECT_EQ(d.ephemerides.kepler()[i].sat, before.ephemerides.kepler()[i].sat);
        EXPECT_EQ(d.ephemerides.kepler()[i].toe, before.ephemerides.kepler()[i].toe);
        EXPECT_EQ(d.ephemerides.kepler()[i].sqrt_a, before.ephemerides.kepler()[i].sqrt_a);
      }
      ASSERT_EQ(d.ephemerides.glonass().size(), before.ephemerides.glonass().size()) << rel;
      for (std::size_t i = 0; i < d.ephemerides.glonass().size(); ++i) {
        EXPECT_EQ(d.ephemerides.glonass()[i].sat, before.ephemerides.glonass()[i].sat);
        EXPECT_EQ(d.ephemerides.glonass()[i].toe, before.ephemerides.glonass()[i].toe);
      }
    }
    EXPECT_GT(cuts, 10u) << rel;
    // Only the line terminator removed: the record is complete and kept.
    const auto no_newline = parse_rinex_nav(text.substr(0, text.size() - 1), rel);
    EXPECT_EQ(no_newline.total_records(), full.total_records()) << rel;
    EXPECT_FALSE(no_newline.truncation.has_value()) << rel;
  }
}

// A nav file cut inside its header: an error saying so (not a file without ephemerides).
TEST(RinexNav, FileCutInsideItsHeaderSaysSo) {
  for (const char* rel : kNavFiles) {
    const std::string text = read_file(data_path(rel));
    const std::size_t eoh = text.find("END OF HEADER");
    ASSERT_NE(eoh, std::string::npos);
    for (std::size_t p : {std::size_t{90}, eoh / 2, eoh - 61, eoh + 5}) {
      try {
        (void)parse_rinex_nav(text.substr(0, p), rel);
        ADD_FAILURE() << rel << " cut at " << p << ": no error";
      } catch (const canyon::ParseError& e) {
        EXPECT_EQ(e.field(), "END OF HEADER") << e.what();
        EXPECT_NE(std::string(e.what()).find("file ends inside the header (no END OF HEADER)"), std::string::npos) << e.what();
        EXPECT_EQ(e.file(), rel);
      }
    }
  }
}

// Non-finite ephemeris values ("nan", "inf", an overflowing exponent) are a ParseError naming the
// file, the line, the field and the satellite, like an impossible sqrt(A): they must not reach the
// orbit arithmetic (sqrt(A) = NaN) or the measurement model (TGD = NaN).
TEST(RinexNav, NonFiniteEphemerisValuesNameFileLineSatelliteAndField) {
  struct Case {
    const char* value;   // text replaced (19 columns)
    const char* with;
    std::size_t line;
    const char* field;
  };
  const Case cases[] = {
      {" 5.153655818939e+03", "                nan", 5, "sqrt(A)"},
      {" 5.153655818939e+03", "                NaN", 5, "sqrt(A)"},
      {" 4.656612873077e-09", "                nan", 9, "TGD/BGD"},
      {" 4.656612873077e-09", "               -inf", 9, "TGD/BGD"},
      {" 2.030883915722e-04", " 2.030883915722D+99", 3, ""},  // finite: accepted
      {" 2.030883915722e-04", " 2.03088391572e+999", 3, "af0"},
      {" 2.407791404577e+00", "           infinity", 4, "M0"},
  };
  for (const Case& c : cases) {
    std::string text = kGoodV3;
    const std::size_t at = text.find(c.value);
    ASSERT_NE(at, std::string::npos) << c.value;
    text.replace(at, 19, c.with);
    if (*c.field == 0) {
      EXPECT_NO_THROW((void)parse_rinex_nav(text, "nan.rnx")) << c.with;
      continue;
    }
    try {
      (void)parse_rinex_nav(text, "nan.rnx");
      ADD_FAILURE() << c.with << ": no error";
    } catch (const canyon::ParseError& e) {
      EXPECT_EQ(e.file(), "nan.rnx");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_NE(std::string(e.what()).find("value of G01 is not finite"), std::string::npos) << e.what();
    }
  }
  // In a header coefficient: named too.
  std::string h = "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
                  "GPSA   nan         2.2352E-08 -5.9605E-08 -1.1921E-07       IONOSPHERIC CORR\n"
                  "                                                            END OF HEADER\n";
  try {
    (void)parse_rinex_nav(h, "iono.rnx");
    ADD_FAILURE() << "no error";
  } catch (const canyon::ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.field(), "IONOSPHERIC CORR");
  }
}
