// SPDX-License-Identifier: MIT
// GnssLogger reader (io/android_gnss_logger.hpp) on damaged copies of a bundled Pixel 6 log (31
// epochs): every input epoch is kept or counted, every Raw row is stored or counted by reason.
//  - FullBiasNanos blank or "NaN": the epoch is kept without measurements, timed from the nearest
//    epoch of the same clock (HardwareClockDiscontinuityCount); dropped and counted when no epoch of
//    that clock has a bias.
//  - Cn0DbHz blank or "NaN": stored without pseudorange, counted as "no C/N0" (not taken as a
//    strong signal downstream).
//  - ConstellationType 0, 9, blank and Svid 0: not stored, counted by reason.

#include <canyon/io/android_gnss_logger.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>
#include "test_data.hpp"

namespace android_integrity_test {

using canyon::io::AndroidLog;
using canyon::io::AndroidReject;

const std::string kLog = canyon::test::kData + "/gsdc-excerpts/android/measurements/pixel6.txt";

// The log as lines; Raw rows edited by column name.
struct EditableLog {
  std::vector<std::string> lines;
  std::vector<std::string> raw_columns;

  explicit EditableLog(const std::string& text) {
    std::size_t p = 0;
    while (p < text.size()) {
      const std::size_t e = text.find('\n', p);
      lines.push_back(text.substr(p, e - p));
      p = e == std::string::npos ? text.size() : e + 1;
    }
    for (const auto& l : lines)
      if (l.rfind("# Raw,", 0) == 0) raw_columns = split(l.substr(2));
  }
  static std::vector<std::string> split(const std::string& l) {
    std::vector<std::string> v;
    std::size_t b = 0;
    while (true) {
      const std::size_t e = l.find(',', b);
      v.push_back(l.substr(b, e == std::string::npos ? std::string::npos : e - b));
      if (e == std::string::npos) return v;
      b = e + 1;
    }
  }
  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < raw_columns.size(); ++i)
      if (raw_columns[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  // Calls edit(fields, epoch index, row index in the epoch) for every Raw row.
  template <class F>
  void edit_raw(F&& edit) {
    const std::size_t it = column("TimeNanos");
    std::string last;
    int epoch = -1, row = 0;
    for (auto& l : lines) {
      if (l.rfind("Raw,", 0) != 0) continue;
      auto f = split(l);
      if (f[it] != last) {
        last = f[it];
        ++epoch;
        row = 0;
      }
      edit(f, epoch, row++);
      std::string s;
      for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
      l = s;
    }
  }
  std::string text() const {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
  }
};

std::size_t rows_of_epoch(const AndroidLog& a, std::size_t e) {
  std::size_t n = 0;
  for (auto c : a.raw_report.per_epoch[e]) n += c;
  return n;
}

}  // namespace android_integrity_test

TEST(AndroidIntegrity, EpochsWithoutFullBiasAreKeptWithoutMeasurementsTimedFromTheirClock) {
  using namespace android_integrity_test;
  const std::string text = canyon::io::read_text_file(kLog);
  const AndroidLog clean = canyon::io::parse_android_gnss_log(text, "p6.txt");
  ASSERT_EQ(clean.log.size(), 31u);
  ASSERT_EQ(clean.raw_report.epochs_without_clock, 0u);
  EditableLog m(text);
  const std::size_t fb = m.column("FullBiasNanos"), disc = m.column("HardwareClockDiscontinuityCount");
  std::vector<std::size_t> rows(31, 0);
  // Epochs 5-9: FullBiasNanos blank (5, 7, 9) or "NaN" (6, 8). Epochs 20-24: blank, and a clock of
  // their own (discontinuity count 99) that no epoch with a bias shares.
  m.edit_raw([&](std::vector<std::string>& f, int e, int) {
    ++rows[static_cast<std::size_t>(e)];
    if (e >= 5 && e <= 9) f[fb] = e % 2 ? "" : "NaN";
    if (e >= 20 && e <= 24) {
      f[fb] = "";
      f[disc] = "99";
    }
  });
  const AndroidLog a = canyon::io::parse_android_gnss_log(m.text(), "p6.txt");
  const auto& r = a.raw_report;
  EXPECT_EQ(r.epochs_without_clock, 10u);
  EXPECT_EQ(r.epochs_without_clock_timed, 5u);
  EXPECT_EQ(r.epochs_without_clock_dropped, 5u);
  ASSERT_EQ(a.log.size(), 26u);  // 31 - the 5 epochs of the clock without any bias
  ASSERT_EQ(r.per_epoch.size(), a.log.size());
  std::size_t no_clock_rows = 0;
  for (std::size_t e = 5; e <= 9; ++e) no_clock_rows += rows[e];
  for (std::size_t e = 20; e <= 24; ++e) no_clock_rows += rows[e];
  EXPECT_EQ(r.total[static_cast<int>(AndroidReject::kNoReceiverClock)], no_clock_rows);
  // Epochs 0-19 are the clean log's epochs 0-19 (5-9 without measurements, timed within 1 ms of
  // their true time: the nearest epoch's bias differs by the clock drift over a few seconds);
  // epochs 20-25 are the clean 25-30.
  for (std::size_t i = 0; i < a.log.size(); ++i) {
    const std::size_t c = i < 20 ? i : i + 5;
    const double dt = a.log.epochs[i].time - clean.log.epochs[c].time;
    if (i >= 5 && i <= 9) {
      EXPECT_EQ(a.log.epochs[i].count, 0u) << i;
      EXPECT_LT(std::fabs(dt), 1e-3) << i;
      EXPECT_NE(dt, 0.0) << i;  // not its own bias (it has none)
      EXPECT_EQ(r.per_epoch[i][static_cast<int>(AndroidReject::kNoReceiverClock)], rows[i]) << i;
      EXPECT_EQ(rows_of_epoch(a, i), rows[i]);
    } else {
      EXPECT_EQ(dt, 0.0) << i;
      EXPECT_EQ(a.log.epochs[i].count, clean.log.epochs[c].count) << i;
    }
    if (i > 0) {
      EXPECT_GT(a.log.epochs[i].time - a.log.epochs[i - 1].time, 0.5) << i;
    }
  }
  EXPECT_EQ(a.log.signals.size() + no_clock_rows, clean.log.signals.size());
  const std::string s = summary(r);
  EXPECT_NE(s.find("epochs without clock 10 (kept without measurements 5, dropped as untimeable 5)"), std::string::npos) << s;
}

TEST(AndroidIntegrity, MissingCn0GivesNoPseudorangeAndIsCounted) {
  using namespace android_integrity_test;
  const std::string text = canyon::io::read_text_file(kLog);
  const AndroidLog clean = canyon::io::parse_android_gnss_log(text, "p6.txt");
  EditableLog m(text);
  const std::size_t cn0 = m.column("Cn0DbHz");
  // First row of epochs 3, 4 (blank) and 12 (NaN), second row of epoch 12 ("nan").
  m.edit_raw([&](std::vector<std::string>& f, int e, int row) {
    if ((e == 3 || e == 4) && row == 0) f[cn0] = "";
    if (e == 12 && row < 2) f[cn0] = row == 0 ? "NaN" : "nan";
  });
  const AndroidLog a = canyon::io::parse_android_gnss_log(m.text(), "p6.txt");
  ASSERT_EQ(a.log.size(), clean.log.size());
  ASSERT_EQ(a.log.signals.size(), clean.log.signals.size());  // stored, without pseudorange
  const auto& r = a.raw_report;
  EXPECT_EQ(r.total[static_cast<int>(AndroidReject::kNoCn0)], 4u);
  EXPECT_EQ(r.per_epoch[3][static_cast<int>(AndroidReject::kNoCn0)], 1u);
  EXPECT_EQ(r.per_epoch[12][static_cast<int>(AndroidReject::kNoCn0)], 2u);
  std::size_t lost = 0;
  for (std::size_t e : {std::size_t{3}, std::size_t{4}, std::size_t{12}}) {
    const std::size_t n = e == 12 ? 2 : 1;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& o = a.log.signals[a.log.epochs[e].first + k];
      const auto& c = clean.log.signals[clean.log.epochs[e].first + k];
      EXPECT_TRUE(std::isnan(o.cn0_dbhz));
      EXPECT_TRUE(std::isnan(o.pseudorange_m)) << e;
      EXPECT_TRUE(o.flags & canyon::gnss::kObsPseudorangeRejected);
      if (c.has_pseudorange()) ++lost;
    }
  }
  EXPECT_GT(lost, 0u);
  EXPECT_EQ(r.with_pseudorange + lost, clean.raw_report.with_pseudorange);
  EXPECT_NE(summary(r).find("; no C/N0 4"), std::string::npos) << summary(r);
}

TEST(AndroidIntegrity, UnknownConstellationAndSvidZeroAreCountedByReason) {
  using namespace android_integrity_test;
  const std::string text = canyon::io::read_text_file(kLog);
  const AndroidLog clean = canyon::io::parse_android_gnss_log(text, "p6.txt");
  EditableLog m(text);
  const std::size_t ct = m.column("ConstellationType"), svid = m.column("Svid");
  m.edit_raw([&](std::vector<std::string>& f, int e, int row) {
    if (e == 2 && row == 0) f[ct] = "0";
    if (e == 2 && row == 1) f[ct] = "9";
    if (e == 2 && row == 2) f[ct] = "";
    if (e == 7 && row == 0) f[svid] = "0";
  });
  const AndroidLog a = canyon::io::parse_android_gnss_log(m.text(), "p6.txt");
  const auto& r = a.raw_report;
  EXPECT_EQ(r.total[static_cast<int>(AndroidReject::kUnknownConstellation)], 3u);
  EXPECT_EQ(r.per_epoch[2][static_cast<int>(AndroidReject::kUnknownConstellation)], 3u);
  EXPECT_EQ(r.total[static_cast<int>(AndroidReject::kUnknownSatellite)], 1u);
  EXPECT_EQ(r.per_epoch[7][static_cast<int>(AndroidReject::kUnknownSatellite)], 1u);
  EXPECT_EQ(a.log.signals.size() + 4, clean.log.signals.size());
  EXPECT_EQ(r.raw_rows, clean.raw_report.raw_rows);
  const std::string s = summary(r);
  EXPECT_NE(s.find("; unknown constellation 3; unknown satellite 1"), std::string::npos) << s;
}
