// SPDX-License-Identifier: MIT
// Tests of canyon::io::CsvReader / CsvWriter / LineReader on synthetic text and on a real file with
// quoted multi-line header fields (Google's worked pseudorange spreadsheet).

#include <canyon/io/csv.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using canyon::ParseError;
using canyon::io::CsvColumn;
using canyon::io::CsvOptions;
using canyon::io::CsvReader;
using canyon::io::CsvWriter;
using canyon::io::LineReader;
using canyon::io::TextLine;

TEST(LineReader, CrlfBomAndFinalLineWithoutTerminator) {
  std::string text = "\xEF\xBB\xBF" "a\r\nb\n\nc";
  LineReader r(text);
  TextLine l;
  ASSERT_TRUE(r.next(l));
  EXPECT_EQ(l.number, 1u);
  EXPECT_EQ(l.text, "a");
  ASSERT_TRUE(r.next(l));
  EXPECT_EQ(l.text, "b");
  ASSERT_TRUE(r.next(l));
  EXPECT_EQ(l.text, "");
  ASSERT_TRUE(r.next(l));
  EXPECT_EQ(l.number, 4u);
  EXPECT_EQ(l.text, "c");
  r.unread(l);
  ASSERT_TRUE(r.next(l));
  EXPECT_EQ(l.text, "c");
  EXPECT_FALSE(r.next(l));
}

TEST(ParseNumbers, FromCharsEdgeCases) {
  double d = 0;
  EXPECT_TRUE(canyon::io::parse_double(" +1.5e3 ", d));
  EXPECT_DOUBLE_EQ(d, 1500.0);
  EXPECT_FALSE(canyon::io::parse_double("1.5x", d));
  EXPECT_FALSE(canyon::io::parse_double("", d));
  EXPECT_TRUE(canyon::io::parse_double("1e-400", d));
  EXPECT_EQ(d, 0.0);
  std::int64_t i = 0;
  EXPECT_TRUE(canyon::io::parse_int64("-1151285108458180000", i));
  EXPECT_EQ(i, -1151285108458180000LL);
  EXPECT_TRUE(canyon::io::parse_int64("15.0", i));
  EXPECT_EQ(i, 15);
  EXPECT_FALSE(canyon::io::parse_int64("15.5", i));
  EXPECT_TRUE(canyon::io::parse_int64("1.5E+3", i));
  EXPECT_EQ(i, 1500);
}

TEST(CsvReader, ColumnsByNameBlankQuotedCommentsCrlf) {
  std::string text =
      "\xEF\xBB\xBF# a comment\r\n"
      "t_s, Cn0DbHz ,name\r\n"
      "1.0,42.5,\"a,b\"\r\n"
      "\r\n"
      "2.0,,\"say \"\"hi\"\"\"\r\n"
      "# another comment\n"
      "3,7,\"multi\nline\"\n"
      "4,8,plain";
  CsvReader csv("mem.csv", text);
  EXPECT_EQ(csv.header_line(), 2u);
  ASSERT_EQ(csv.header().size(), 3u);
  const auto c_t = csv.column("t_s");
  const auto c_cn0 = csv.column("Cn0DbHz");  // header name trimmed
  const auto c_name = csv.column("name");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 3u);
  EXPECT_DOUBLE_EQ(csv.number(c_t), 1.0);
  EXPECT_DOUBLE_EQ(csv.number(c_cn0), 42.5);
  EXPECT_EQ(csv.str(c_name), "a,b");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 5u);
  EXPECT_TRUE(std::isnan(csv.number(c_cn0)));
  EXPECT_FALSE(csv.optional_number(c_cn0).has_value());
  EXPECT_EQ(csv.str(c_name), "say \"hi\"");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 7u);
  EXPECT_EQ(csv.integer(c_cn0), 7);
  EXPECT_EQ(csv.str(c_name), "multi\nline");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 9u);  // the quoted newline counted as a line
  EXPECT_EQ(csv.str(c_name), "plain");
  EXPECT_FALSE(csv.next());
  EXPECT_EQ(csv.rows_read(), 4u);
}

TEST(CsvReader, ErrorsNameFileLineAndColumn) {
  {
    CsvReader csv("f.csv", "a,b\n1,2\n");
    try {
      csv.column("Cn0DbHz");
      FAIL() << "no throw";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "f.csv");
      EXPECT_EQ(e.line(), 1u);
      EXPECT_EQ(e.field(), "Cn0DbHz");
    }
  }
  {
    CsvReader csv("f.csv", "a,b\n1,2\n3,x\n");
    ASSERT_TRUE(csv.next());
    ASSERT_TRUE(csv.next());
    try {
      (void)csv.number(1);
      FAIL() << "no throw";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 3u);
      EXPECT_EQ(e.field(), "b");
      EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos);
    }
  }
  {
    CsvReader csv("f.csv", "a,b,c\n1,2\n");  // truncated line
    try {
      csv.next();
      FAIL() << "no throw";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 2u);
      EXPECT_EQ(e.field(), "c");
    }
  }
  {
    CsvOptions o;
    o.allow_short_rows = true;
    CsvReader csv("f.csv", "a,b,c\n1,2\n", o);
    ASSERT_TRUE(csv.next());
    EXPECT_TRUE(std::isnan(csv.number(2)));
    EXPECT_THROW(csv.required_number(2), ParseError);
  }
  EXPECT_THROW(CsvReader("empty.csv", "# only a comment\n"), ParseError);
  {
    CsvReader q("q.csv", "a\n\"open\n");
    EXPECT_THROW(q.next(), ParseError);  // unterminated quoted field
  }
  EXPECT_THROW(CsvReader::open("/nonexistent/dir/x.csv"), canyon::Error);
}

TEST(CsvWriter, RoundTripFullPrecisionAndDecimals) {
  std::ostringstream os;
  {
    CsvWriter w(os, {{"t_s", 3}, {"x_m"}, {"label"}, {"n"}});
    w.row(1.0, 0.1 + 0.2, "plain", 3);
    w.row(2.5, std::nan(""), "with,comma", std::int64_t{-1151285108458180000});
    EXPECT_EQ(w.rows_written(), 2u);
    EXPECT_THROW(w.row(1.0, 2.0), canyon::Error);  // too few values
  }
  const std::string s = os.str();
  EXPECT_EQ(s.substr(0, s.find('\n')), "t_s,x_m,label,n");
  CsvReader csv("mem", s.substr(0, s.rfind("1.000,2")));  // drop the failed partial row
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.str(0), "1.000");
  EXPECT_EQ(csv.number(1), 0.1 + 0.2);  // exact round trip of the shortest representation
  ASSERT_TRUE(csv.next());
  EXPECT_TRUE(std::isnan(csv.number(1)));
  EXPECT_EQ(csv.str(2), "with,comma");
  EXPECT_EQ(csv.integer(3), -1151285108458180000LL);
}

TEST(CsvWriter, SignificantDigitsAndHugeFixed) {
  std::ostringstream os;
  CsvWriter w(os, {{"g10", -1, 10}, {"fix3", 3}});
  w.row(299792458.123456789, 1e30);  // 1e30 with 3 decimals still fits the buffer
  w.row(1.0 / 3.0, -0.0005);
  const std::string s = os.str();
  EXPECT_NE(s.find("299792458.1,"), std::string::npos);
  EXPECT_NE(s.find("0.3333333333,"), std::string::npos);
  EXPECT_NE(s.find("-0.001\n"), std::string::npos);  // -0.0005 is stored as -0.000500000000000000010: rounds to -0.001
  CsvReader r("mem", s);
  ASSERT_TRUE(r.next());
  EXPECT_DOUBLE_EQ(r.number(1), 1e30);
}

TEST(CsvReader, RealFileWithQuotedMultiLineHeader) {
  auto csv = CsvReader::open(std::string(CANYON_DATA_DIR) + "/google-demo-logs/prsWithPrInMeters.csv");
  // Header field "Week #\n" is quoted and spans two lines; " Svid" has a leading space.
  EXPECT_TRUE(csv.has_column("Svid"));
  EXPECT_TRUE(csv.has_column("Week #"));  // trailing newline inside the quotes trimmed
  const auto c_svid = csv.column("Svid");
  const auto c_tx = csv.column("tTxNanos =\nReceivedSvTimeNanos");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.integer(c_svid), 2);
  EXPECT_EQ(csv.integer(c_tx), 422785326362991LL);
  std::size_t n = 1;
  while (csv.next()) ++n;
  EXPECT_GT(n, 5u);
}
