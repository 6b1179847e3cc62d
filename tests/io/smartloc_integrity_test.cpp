// SPDX-License-Identifier: MIT
// smartLoc reader (io/smartloc.hpp) on damaged copies of the bundled Berlin Potsdamer Platz input:
// a file cut inside its last line keeps every epoch before the last one and reports the cut; "nan"
// and "inf" pseudoranges, elevations and C/N0 are counted per field with their first line and not
// stored, the rest of the file being read.

#include <canyon/io/smartloc.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace smartloc_integrity_test {

const std::string kBerlin = std::string(CANYON_IO_XZ_DIR) + "/Berlin_Potsdamer_Platz_Input.txt";

std::size_t line_offset(const std::string& text, std::size_t line) {
  std::size_t p = 0;
  for (std::size_t l = 1; l < line; ++l) p = text.find('\n', p) + 1;
  return p;
}

// Replaces whitespace-separated token `index` (0 = record type) of line `line` with `with`.
void replace_token(std::string& text, std::size_t line, int index, const std::string& with) {
  std::size_t p = line_offset(text, line);
  for (int i = 0; i < index; ++i) {
    p = text.find(' ', p);
    p = text.find_first_not_of(' ', p);
  }
  const std::size_t e = text.find_first_of(" \n", p);
  text.replace(p, e - p, with);
}

}  // namespace smartloc_integrity_test

#if CANYON_IO_HAVE_XZ
TEST(SmartLocIntegrity, FileCutInsideItsLastLineKeepsEveryEpochBeforeTheLast) {
  using namespace smartloc_integrity_test;
  using canyon::io::parse_smartloc_input;
  const std::string text = canyon::io::read_text_file(kBerlin);
  const auto full = parse_smartloc_input("berlin.txt", text);
  EXPECT_FALSE(full.report.truncation.has_value());
  // The last pseudorange3 epoch: its records are the last lines of the file.
  std::size_t last = full.epochs.size() - 1;
  while (full.epochs[last].count == 0) --last;
  const auto& E = full.epochs[last];
  ASSERT_EQ(E.first + E.count, full.pseudoranges.size());
  const std::size_t begin = line_offset(text, E.line);
  const auto before = parse_smartloc_input("berlin.txt", text.substr(0, begin));
  ASSERT_EQ(before.pseudoranges.size(), E.first);
  // Cuts inside each of the epoch's lines (one byte in 37, not at line starts), after the time of
  // its first line (before it, the line may belong to the epoch before: that one is dropped too,
  // tested below).
  std::size_t cuts = 0;
  for (std::size_t p = begin + 40; p + 1 < text.size(); p += 37) {
    if (text[p - 1] == '\n') continue;
    ++cuts;
    const auto cut = parse_smartloc_input("berlin.txt", text.substr(0, p));
    ASSERT_TRUE(cut.report.truncation.has_value()) << "cut at " << p;
    const std::size_t cut_line = static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(p), '\n')) + 1;
    EXPECT_EQ(cut.report.truncation->line, cut_line);
    const std::string& m = cut.report.truncation->message;
    EXPECT_EQ(m.rfind("berlin.txt:" + std::to_string(cut_line) + ": the file's last line has no line terminator (cut)", 0), 0u) << m;
    const std::size_t others = cut_line - E.line;  // records of the epoch before the cut line
    if (others == 0)
      EXPECT_EQ(m.substr(m.size() - 21), ": that record dropped") << m;
    else
      EXPECT_NE(m.find("that record and the " + std::to_string(others) +
                       " other pseudorange3 records of its epoch (t = 282.7990000248 s) dropped"),
                std::string::npos)
          << m;
    // Exactly the pseudoranges of the epochs before; the epoch itself stays as one without GNSS
    // (its odom3 time stamp), so that it is reported with a status, not lost.
    ASSERT_EQ(cut.pseudoranges.size(), before.pseudoranges.size()) << "cut at " << p;
    for (std::size_t i = 0; i < cut.pseudoranges.size(); ++i)
      ASSERT_EQ(cut.pseudoranges[i].pseudorange_m, before.pseudoranges[i].pseudorange_m);
    ASSERT_EQ(cut.epochs.size(), full.epochs.size());
    EXPECT_EQ(cut.epochs[last].count, 0u);
    for (std::size_t i = 0; i < last; ++i) EXPECT_EQ(cut.epochs[i].count, full.epochs[i].count);
    EXPECT_NE(summary(cut).find("last record dropped (file cut at line " + std::to_string(cut_line) + ")"), std::string::npos);
  }
  EXPECT_GT(cuts, 50u);
  // Cut before the time of the epoch's first line is complete: the line may continue the epoch
  // before, which is dropped too (said in the message).
  const auto early = parse_smartloc_input("berlin.txt", text.substr(0, begin + 15));
  ASSERT_TRUE(early.report.truncation.has_value());
  EXPECT_NE(early.report.truncation->message.find("other pseudorange3 records of its epoch (t = " +
                                                  text.substr(line_offset(text, E.line - 1) + 13, 15) + " s) dropped"),
            std::string::npos)
      << early.report.truncation->message;
  EXPECT_EQ(early.pseudoranges.size(), full.epochs[last - 1].first);
  // A line cut short before the end of the file stays an error.
  std::string bad = text.substr(0, begin);
  bad.insert(line_offset(bad, E.line - 1) + 20, "\n");
  EXPECT_THROW((void)parse_smartloc_input("berlin.txt", bad), canyon::ParseError);
}

TEST(SmartLocIntegrity, NonFiniteValuesAreCountedPerFieldAndNotStored) {
  using namespace smartloc_integrity_test;
  using canyon::io::parse_smartloc_input;
  std::string text = canyon::io::read_text_file(kBerlin);
  const auto clean = parse_smartloc_input("berlin.txt", text);
  // Epoch 100's first three records: pseudorange nan, elevation NaN, C/N0 inf; epoch 200's first
  // record: pseudorange -inf.
  const auto& e100 = clean.epochs[100];
  const auto& e200 = clean.epochs[200];
  ASSERT_GE(e100.count, 3u);
  const std::size_t l100 = clean.pseudoranges[e100.first].line, l200 = clean.pseudoranges[e200.first].line;
  replace_token(text, l100, 2, "nan");
  replace_token(text, l100 + 1, 9, "NaN");
  replace_token(text, l100 + 2, 10, "inf");
  replace_token(text, l200, 2, "-inf");
  const auto in = parse_smartloc_input("berlin.txt", text);
  EXPECT_EQ(in.report.non_finite_pseudorange.count, 2u);
  EXPECT_EQ(in.report.non_finite_pseudorange.first_line, l100);
  EXPECT_EQ(in.report.non_finite_elevation.count, 1u);
  EXPECT_EQ(in.report.non_finite_elevation.first_line, l100 + 1);
  EXPECT_EQ(in.report.non_finite_cn0.count, 1u);
  EXPECT_EQ(in.report.non_finite_cn0.first_line, l100 + 2);
  EXPECT_EQ(in.report.skipped_non_finite_records, 4u);
  EXPECT_EQ(in.report.pseudorange_records, clean.pseudoranges.size());
  EXPECT_EQ(in.pseudoranges.size(), clean.pseudoranges.size() - 4);
  ASSERT_EQ(in.epochs.size(), clean.epochs.size());
  EXPECT_EQ(in.epochs[100].count, e100.count - 3);
  EXPECT_EQ(in.epochs[200].count, e200.count - 1);
  for (const auto& p : in.pseudoranges)
    ASSERT_TRUE(std::isfinite(p.pseudorange_m) && std::isfinite(p.elevation_deg) && std::isfinite(p.cn0_dbhz)) << p.line;
  const std::string s = summary(in);
  EXPECT_NE(s.find("non-finite pseudoranges 2 (first at line " + std::to_string(l100) + ")"), std::string::npos) << s;
  EXPECT_NE(s.find("non-finite C/N0 1"), std::string::npos) << s;
  // Text that is not a number at all is still an error naming the field.
  std::string bad = canyon::io::read_text_file(kBerlin);
  replace_token(bad, l100, 2, "2.2e7x");
  try {
    (void)parse_smartloc_input("berlin.txt", bad);
    ADD_FAILURE() << "no error";
  } catch (const canyon::ParseError& e) {
    EXPECT_EQ(e.line(), l100);
    EXPECT_EQ(e.field(), "pseudorange");
  }
}
#endif
