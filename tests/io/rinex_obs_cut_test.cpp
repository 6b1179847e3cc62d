// SPDX-License-Identifier: MIT
// RINEX observation files cut inside their last epoch (a recording that stopped abruptly, a file
// still being written): the first epochs of every bundled RINEX 2 and 3 file, cut at many byte
// positions inside the last of them, keep exactly the epochs before it (the parse of the file cut
// just before that epoch), and the cut is reported with the file, the line and what was dropped. Also: values written "nan"/"inf"
// are counted per kind with their first line, never stored, never silently absorbed.

#include <canyon/io/rinex_obs.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>
#include "test_data.hpp"

namespace rinex_obs_cut_test {

using canyon::io::parse_rinex_obs;
using canyon::io::RinexObsFile;

struct ObsFile {
  std::string path;
  std::string name;
};

std::vector<ObsFile> bundled_obs_files() {
  const std::string d = canyon::test::kData;
  std::vector<ObsFile> v = {
      {d + "/rtklib-testdata/07590920.05o", "07590920.05o"},
      {d + "/rtklib-testdata/30400920.05o", "30400920.05o"},
      {d + "/gsdc-excerpts/rinex/obs/rinex_obs_mixed_types.20o", "rinex_obs_mixed_types.20o"},
      {d + "/gsdc-excerpts/rinex/obs/rinex_obs_single_type_only.22o", "rinex_obs_single_type_only.22o"},
      {d + "/gsdc-excerpts/rinex/obs/z_tracking.rnx", "z_tracking.rnx"},
      {d + "/gsdc-excerpts/android/rinex_obs/pixel6.23o", "pixel6.23o"},
      {d + "/polyu-ublox-static/COM6___9600_250916_020025_blockz.obs", "blockz.obs"},
  };
#if CANYON_IO_HAVE_XZ
  v.push_back({std::string(CANYON_IO_XZ_DIR) + "/rover.obs", "rover.obs"});
#endif
  return v;
}

// Epochs kept of each bundled file before its last one is cut.
constexpr std::size_t kPrefixEpochs = 12;

// Byte offset where 1-based line `line` starts.
std::size_t offset_of_line(const std::string& text, std::size_t line) {
  std::size_t p = 0;
  for (std::size_t l = 1; l < line; ++l) p = text.find('\n', p) + 1;
  return p;
}

void expect_same_epochs(const RinexObsFile& a, const RinexObsFile& b, const std::string& where) {
  ASSERT_EQ(a.log.epochs.size(), b.log.epochs.size()) << where;
  ASSERT_EQ(a.log.signals.size(), b.log.signals.size()) << where;
  for (std::size_t i = 0; i < a.log.epochs.size(); ++i) {
    EXPECT_EQ(a.log.epochs[i].time, b.log.epochs[i].time) << where;
    EXPECT_EQ(a.log.epochs[i].count, b.log.epochs[i].count) << where;
  }
  for (std::size_t i = 0; i < a.log.signals.size(); ++i) {
    const auto &x = a.log.signals[i], &y = b.log.signals[i];
    EXPECT_TRUE(x.sat == y.sat && x.code == y.code) << where << " signal " << i;
    EXPECT_TRUE(x.pseudorange_m == y.pseudorange_m || (std::isnan(x.pseudorange_m) && std::isnan(y.pseudorange_m)))
        << where << " signal " << i;
  }
  EXPECT_EQ(a.log.events.size(), b.log.events.size()) << where;
  EXPECT_EQ(a.counts.measurements, b.counts.measurements) << where;
  EXPECT_EQ(a.counts.epochs, b.counts.epochs) << where;
}

}  // namespace rinex_obs_cut_test

// Cut inside the last observation epoch: inside a value (what is left of it would be a wrong
// number), inside the epoch line, and at the start of every line of the epoch (fewer satellite
// records, or fewer lines of a RINEX 2 record, than announced).
TEST(RinexObsCut, FileCutInsideItsLastEpochKeepsEveryCompleteEpoch) {
  using namespace rinex_obs_cut_test;
  for (const ObsFile& f : bundled_obs_files()) {
    // The file up to its kPrefixEpochs-th epoch: to the reader that is a whole file, and each cut
    // parses only it (the full 24-hour files would make every one of the hundreds of cuts a parse of
    // thousands of epochs).
    std::string text = canyon::io::read_text_file(f.path);
    {
      const RinexObsFile whole = parse_rinex_obs(text, f.name);
      if (whole.log.epochs.size() > kPrefixEpochs)
        text.resize(offset_of_line(text, whole.log.epochs[kPrefixEpochs].source_line));
    }
    const RinexObsFile full = parse_rinex_obs(text, f.name);
    ASSERT_GE(full.log.epochs.size(), 2u) << f.name;
    EXPECT_FALSE(full.counts.truncation.has_value()) << f.name;
    const bool v3 = full.header.version >= 3.0;
    const std::size_t last_line = full.log.epochs.back().source_line;
    const std::size_t begin = offset_of_line(text, last_line);
    // The epoch ends where the next epoch or event line starts (or at the end of the file).
    std::size_t end = text.size();
    for (const auto& ev : full.log.events)
      if (ev.source_line > last_line) {
        end = offset_of_line(text, ev.source_line);
        break;
      }
    const RinexObsFile before = parse_rinex_obs(text.substr(0, begin), f.name);
    ASSERT_EQ(before.log.epochs.size() + 1, full.log.epochs.size()) << f.name;
    std::size_t cuts = 0, inside = 0;
    for (std::size_t p = begin + 1; p + 1 < end; ++p) {
      const bool line_start = text[p - 1] == '\n';
      // Inside a value: between two characters of a number of one 16-column field (RINEX 3 records
      // start with 3 columns of satellite), or inside the epoch line.
      const std::size_t ls = text.rfind('\n', p - 1) + 1;
      const bool epoch_line = ls == begin;
      const std::size_t col = p - ls, off = v3 ? 3 : 0;
      const bool in_field = epoch_line ? col < 26 : (col > off && (col - off) % 16 != 0 && (col - off) % 16 < 14);
      const bool inside_number =
          text[p - 1] != ' ' && text[p - 1] != '\n' && text[p] != ' ' && text[p] != '\n' && text[p] != '\r' && in_field;
      if (!line_start && !inside_number) continue;
      if (!line_start && ++inside % 5 != 0) continue;  // every line start, every 5th inside cut
      ++cuts;
      const std::string where = f.name + " cut at byte " + std::to_string(p);
      RinexObsFile cut;
      try {
        cut = parse_rinex_obs(text.substr(0, p), f.name);
      } catch (const canyon::Error& e) {
        ADD_FAILURE() << where << ": " << e.what();
        continue;
      }
      ASSERT_TRUE(cut.counts.truncation.has_value()) << where;
      EXPECT_EQ(cut.counts.truncation->line, last_line) << where;
      const std::string& m = cut.counts.truncation->message;
      EXPECT_EQ(m.rfind(f.name + ":" + std::to_string(last_line) + ": file ends inside the epoch at line " + std::to_string(last_line), 0), 0u) << m;
      EXPECT_NE(m.find("; that epoch dropped"), std::string::npos) << m;
      expect_same_epochs(cut, before, where);
    }
    EXPECT_GT(cuts, 10u) << f.name;
    // The whole epoch, without the final line terminator: complete, kept.
    const RinexObsFile no_newline = parse_rinex_obs(text.substr(0, end - 1), f.name);
    EXPECT_FALSE(no_newline.counts.truncation.has_value()) << f.name;
    EXPECT_EQ(no_newline.log.epochs.size(), full.log.epochs.size()) << f.name;
    EXPECT_EQ(no_newline.log.signals.size(), full.log.signals.size()) << f.name;
  }
}

// The message names what was dropped, e.g. "8 of 17 satellite records".
TEST(RinexObsCut, MessageSaysHowManyRecordsOfTheEpochWereThere) {
  using namespace rinex_obs_cut_test;
  const std::string path = canyon::test::kData + "/gsdc-excerpts/rinex/obs/rinex_obs_mixed_types.20o";
  const std::string text = canyon::io::read_text_file(path);
  const RinexObsFile full = parse_rinex_obs(text, "m.20o");
  const std::size_t l = full.log.epochs.back().source_line;
  // Keep the epoch line and its first 8 satellite lines.
  const std::string cut = text.substr(0, offset_of_line(text, l + 9));
  const RinexObsFile f = parse_rinex_obs(cut, "m.20o");
  ASSERT_TRUE(f.counts.truncation.has_value());
  const std::string epoch_text = text.substr(offset_of_line(text, l) + 2, 27);
  EXPECT_EQ(f.counts.truncation->message,
            "m.20o:" + std::to_string(l) + ": file ends inside the epoch at line " + std::to_string(l) + " (" + epoch_text +
                "): 8 of " + std::to_string(std::stoi(text.substr(offset_of_line(text, l) + 32, 3))) +
                " satellite records; that epoch dropped");
  EXPECT_NE(canyon::io::summary(f.counts).find("last epoch dropped (file cut at line " + std::to_string(l) + ")"), std::string::npos);
  // A malformed record before the end of the file is still an error.
  std::string bad = text;
  const std::size_t first_epoch = offset_of_line(text, full.log.epochs.front().source_line + 1);
  bad[first_epoch + 8] = 'x';
  EXPECT_THROW((void)parse_rinex_obs(bad, "m.20o"), canyon::ParseError);
}

// "nan", "inf" and overflowing values are counted per observable kind with their first line.
TEST(RinexObsCut, NonFiniteValuesAreCountedPerKindWithTheirFirstLine) {
  using namespace rinex_obs_cut_test;
  const std::string path = canyon::test::kData + "/gsdc-excerpts/rinex/obs/rinex_obs_mixed_types.20o";
  std::string text = canyon::io::read_text_file(path);
  const RinexObsFile clean = parse_rinex_obs(text, "m.20o");
  ASSERT_EQ(clean.header.obs_types[0][0].code, "C1C");
  ASSERT_EQ(clean.header.obs_types[0][1].code, "L1C");
  ASSERT_EQ(clean.header.obs_types[0][2].code, "D1C");
  ASSERT_EQ(clean.header.obs_types[0][3].code, "S1C");
  // The GPS records of the first two epochs with L1 values: C1C of each "nan"; L1C of the second "inf";
  // D1C of the first "-1e999" (overflow); S1C of the first "NaN".
  std::vector<std::size_t> gps_lines;
  for (std::size_t e = 0; e < 2; ++e) {
    const std::size_t l0 = clean.log.epochs[e].source_line;
    for (std::size_t l = l0 + 1;; ++l) {
      const std::size_t p = offset_of_line(text, l);
      if (text[p] == '>') break;
      if (text[p] == 'G' && text.substr(p + 3, 32).find_first_not_of(' ') < 14 &&
          text.substr(p + 19, 14).find_first_not_of(' ') != std::string::npos)
        gps_lines.push_back(l);  // C1C and L1C present
    }
  }
  ASSERT_GE(gps_lines.size(), 4u);
  auto put = [&](std::size_t line, int field, const std::string& v) {
    const std::size_t p = offset_of_line(text, line) + 3 + 16 * static_cast<std::size_t>(field);
    ASSERT_NE(text.substr(p, 14), std::string(14, ' ')) << "field " << field << " of line " << line << " is blank";
    text.replace(p, 14, std::string(14 - v.size(), ' ') + v);
  };
  for (std::size_t l : gps_lines) put(l, 0, "nan");
  put(gps_lines.back(), 1, "inf");
  put(gps_lines.front(), 2, "-1e999");
  put(gps_lines.front(), 3, "NaN");
  const RinexObsFile f = parse_rinex_obs(text, "m.20o");
  EXPECT_EQ(f.counts.non_finite_pseudorange.count, gps_lines.size());
  EXPECT_EQ(f.counts.non_finite_pseudorange.first_line, gps_lines.front());
  EXPECT_EQ(f.counts.non_finite_phase.count, 1u);
  EXPECT_EQ(f.counts.non_finite_phase.first_line, gps_lines.back());
  EXPECT_EQ(f.counts.non_finite_doppler.count, 1u);
  EXPECT_EQ(f.counts.non_finite_cn0.count, 1u);
  EXPECT_EQ(f.counts.non_finite_cn0.first_line, gps_lines.front());
  // Not stored: no GPS L1 C/A pseudorange in those epochs is anything but finite or NaN (blank).
  std::size_t gps_with_pr = 0;
  for (std::size_t e = 0; e < 2; ++e)
    for (const auto& o : f.log.signals_of(e)) {
      EXPECT_FALSE(std::isinf(o.pseudorange_m) || std::isinf(o.carrier_phase_cycles) || std::isinf(o.doppler_hz));
      if (o.sat.system == canyon::gnss::System::GPS && o.code == canyon::gnss::SignalCode{'1', 'C'} &&
          std::isfinite(o.pseudorange_m))
        ++gps_with_pr;
    }
  EXPECT_EQ(gps_with_pr, 0u);
  EXPECT_EQ(f.log.epochs.size(), clean.log.epochs.size());
  const std::string s = canyon::io::summary(f.counts);
  EXPECT_NE(s.find("non-finite pseudoranges " + std::to_string(gps_lines.size()) + " (first at line " +
                   std::to_string(gps_lines.front()) + ")"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("non-finite carrier phases 1"), std::string::npos) << s;
}
