// SPDX-License-Identifier: MIT
// Step counts on real phones: six recordings of the Oxford step counter data set (validation part;
// data/oxford-step-counter, CC BY 4.0): two people, phone in the hand, the front and the back
// trouser pocket, ~200 s of walking each, accelerometer only (Samsung S6, ~100 Hz), every step
// counted by a ground-truth device. The gait parameters were chosen on the data set's other part
// (`optimisation`, not bundled); these recordings were not used to choose them.
// Run `build/tests/pdr/pdr_test --gtest_filter='OxfordSteps.*'` for the "[oxford]" lines; with
// CANYON_OXFORD_DIR set to a checkout of the whole data set, OxfordFullDataSet.EveryPlacement gives
// the figures for every recording of both parts ("[oxford-all]" lines).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/pdr/pdr_pipeline.hpp>

using namespace canyon;

namespace {

/// The comma-separated fields of one CSV row.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

struct OxfordRecording {
  pdr::ImuSeries accel;
  double truth_steps = 0.0;
};

/// Appends the sample of row `c` (time in ns in column 0, x, y, z from column `x`), times relative
/// to the first row's (`t0_s` < 0 until then).
void add_sample(OxfordRecording& r, double& t0_s, const std::vector<std::string>& c, std::size_t x) {
  const double t = std::stod(c[0]) * 1e-9;
  if (t0_s < 0) t0_s = t;
  r.accel.push_back(t - t0_s, Eigen::Vector3d(std::stod(c[x]), std::stod(c[x + 1]), std::stod(c[x + 2])));
}

/// Reads a validation CSV: timestamp_ns, ax, ay, az, app steps, ground-truth steps, hardware steps.
/// The truth is the last row's cumulative ground-truth count minus the first's.
OxfordRecording read_oxford(const std::string& path) {
  OxfordRecording r;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  std::string line;
  double t0 = -1.0, first = -1.0, last = 0.0;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = fields(line);
    if (c.size() < 6) continue;
    add_sample(r, t0, c, 1);
    last = std::stod(c[5]);
    if (first < 0) first = last;
  }
  r.truth_steps = last - first;
  return r;
}

}  // namespace

struct OxfordCase {
  const char* file;
  const char* placement;
};

class OxfordSteps : public ::testing::TestWithParam<OxfordCase> {};

TEST_P(OxfordSteps, CountWithinThreePercent) {
#if !CANYON_PDR_HAVE_OXFORD
  GTEST_SKIP() << "xz not available: the Oxford recordings were not decompressed";
#endif
  const OxfordCase c = GetParam();
  const OxfordRecording rec = read_oxford(std::string(CANYON_PDR_XZ_DIR) + "/" + c.file);
  ASSERT_GT(rec.truth_steps, 300.0);
  const pdr::PdrResult r = pdr::PdrPipeline().run(rec.accel);
  pdr::PdrPipeline::Settings paper;
  paper.steps.adaptive = false;
  pdr::PdrPipeline::Settings no_gait;
  no_gait.gait_rules = false;
  const double n = static_cast<double>(r.track.steps().size());
  const double n_paper = static_cast<double>(pdr::PdrPipeline(paper).run(rec.accel).track.steps().size());
  const double n_no_gait = static_cast<double>(pdr::PdrPipeline(no_gait).run(rec.accel).track.steps().size());
  const double err = (n - rec.truth_steps) / rec.truth_steps;
  std::printf("[oxford] %-34s %-11s truth %4.0f  canyon %4.0f (%+5.1f%%)  without gait rules %4.0f (%+5.1f%%)  "
              "paper's 7.5 m/s^2 rule %4.0f (%+5.1f%%)  suppressed %zu\n",
              c.file, c.placement, rec.truth_steps, n, 100 * err, n_no_gait,
              100 * (n_no_gait - rec.truth_steps) / rec.truth_steps, n_paper,
              100 * (n_paper - rec.truth_steps) / rec.truth_steps, r.suppressed_steps.size());
  // 3 %: ~10 steps of ~340. The truth device and the phone start and stop on their own (the first
  // and last step of each bout, while the phone is put into or taken out of a pocket, are a few
  // steps either way), and a step that the phone's dips do not resolve is filled from the cadence.
  EXPECT_LT(std::abs(err), 0.03);
}

INSTANTIATE_TEST_SUITE_P(Validation, OxfordSteps,
                         ::testing::Values(OxfordCase{"user1_hand_1506421989895.csv", "in hand"},
                                           OxfordCase{"user2_hand_1506421987098.csv", "in hand"},
                                           OxfordCase{"user1_frontpocket_1506422223341.csv", "front pocket"},
                                           OxfordCase{"user2_frontpocket_1506422217391.csv", "front pocket"},
                                           OxfordCase{"user1_backpocket_1506422470497.csv", "back pocket"},
                                           OxfordCase{"user2_backpocket_1506422483834.csv", "back pocket"}),
                         [](const auto& info) {
                           std::string s = info.param.file;
                           return s.substr(0, s.find('_', 6));
                         });

namespace {

/// Reads an `optimisation/data/<recording>/` folder: accelerometer.csv (timestamp_ns, sensor type,
/// ax, ay, az) and stepcounter.csv (timestamp_ns and two 0/1 columns, one per foot of the truth
/// device). A step is a 0 -> 1 transition of either column: on the in-hand recordings this gives
/// 2.0 steps/s (e.g. 323 steps in the 161 s of Pixel_Jamie_Hard_InHand_3, where canyon's detector,
/// which knows nothing of this convention, finds 327), the other readings (transitions of one
/// column, or every row) give half or 5.5 times that.
OxfordRecording read_oxford_optimisation(const std::filesystem::path& dir) {
  OxfordRecording r;
  std::ifstream a(dir / "accelerometer.csv"), sc(dir / "stepcounter.csv");
  std::string line;
  double t0 = -1.0;
  while (std::getline(a, line)) {
    const std::vector<std::string> c = fields(line);
    if (c.size() >= 5) add_sample(r, t0, c, 2);
  }
  int p1 = -1, p2 = -1;
  while (std::getline(sc, line)) {
    const std::vector<std::string> c = fields(line);
    if (c.size() < 3) continue;
    const int f1 = std::stoi(c[1]), f2 = std::stoi(c[2]);
    r.truth_steps += (p1 == 0 && f1 == 1 ? 1 : 0) + (p2 == 0 && f2 == 1 ? 1 : 0);
    p1 = f1;
    p2 = f2;
  }
  return r;
}

std::string placement_of(std::string name) {
  for (auto& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const char* known[] = {"inhand", "hand", "frontpocket", "backpocket", "armband", "neckpouch", "purse", "bag", "swingingarm"};
  for (const char* k : known)
    if (name.find(k) != std::string::npos) return std::string(k) == "inhand" ? "hand" : std::string(k) == "purse" ? "bag" : k;
  return "other";
}

}  // namespace

TEST(OxfordFullDataSet, EveryPlacement) {
  // The whole data set (a checkout of github.com/Oxford-step-counter/DataSet with its CSV files
  // uncompressed), when CANYON_OXFORD_DIR points at it: the figures of docs/pdr.md, per recording and
  // per placement, for both parts. Not bundled (31 MB); skipped without it.
  const char* root = std::getenv("CANYON_OXFORD_DIR");
  if (root == nullptr) GTEST_SKIP() << "set CANYON_OXFORD_DIR to a checkout of the Oxford step counter DataSet";
  namespace fs = std::filesystem;
  struct Row {
    std::string part, name, placement;
    double truth, n;
  };
  std::vector<Row> rows;
  const fs::path opt = fs::path(root) / "optimisation" / "data", val = fs::path(root) / "validation";
  std::vector<fs::path> dirs, files;
  if (fs::exists(opt))
    for (const auto& e : fs::directory_iterator(opt))
      if (fs::exists(e.path() / "accelerometer.csv") && fs::exists(e.path() / "stepcounter.csv")) dirs.push_back(e.path());
  if (fs::exists(val))
    for (const auto& e : fs::directory_iterator(val))
      if (e.path().extension() == ".csv") files.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  std::sort(files.begin(), files.end());
  for (const auto& d : dirs) {
    const OxfordRecording rec = read_oxford_optimisation(d);
    if (rec.truth_steps < 50) continue;  // a trace without a usable step truth (_Patient_3: one event)
    rows.push_back({"optimisation", d.filename().string(), placement_of(d.filename().string()), rec.truth_steps,
                    static_cast<double>(pdr::PdrPipeline().run(rec.accel).track.steps().size())});
  }
  for (const auto& f : files) {
    const OxfordRecording rec = read_oxford(f.string());
    rows.push_back({"validation", f.filename().string(), placement_of(f.filename().string()), rec.truth_steps,
                    static_cast<double>(pdr::PdrPipeline().run(rec.accel).track.steps().size())});
  }
  ASSERT_FALSE(rows.empty()) << "no recordings under " << root;
  for (const auto& r : rows)
    std::printf("[oxford-all] %-12s %-40s %-12s truth %4.0f canyon %4.0f (%+5.1f%%)\n", r.part.c_str(), r.name.c_str(),
                r.placement.c_str(), r.truth, r.n, 100 * (r.n - r.truth) / r.truth);
  for (const char* part : {"optimisation", "validation"}) {
    for (const char* pl : {"hand", "frontpocket", "backpocket", "armband", "neckpouch", "bag", "swingingarm"}) {
      double t = 0, n = 0, worst = 0;
      int cnt = 0, within = 0;
      for (const auto& r : rows) {
        if (r.part != part || r.placement != pl) continue;
        const double e = (r.n - r.truth) / r.truth;
        t += r.truth;
        n += r.n;
        ++cnt;
        within += std::abs(e) <= 0.03 ? 1 : 0;
        if (std::abs(e) > std::abs(worst)) worst = e;
      }
      if (cnt == 0) continue;
      std::printf("[oxford-all] %-12s %-12s %2d recordings, %5.0f steps: total %+5.1f%%, worst %+5.1f%%, %d within 3%%\n", part,
                  pl, cnt, t, 100 * (n - t) / t, 100 * worst, within);
      // Held-out part, the placements the detector is for: every recording within 3 %.
      const bool target = std::string(pl) == "hand" || std::string(pl) == "frontpocket" || std::string(pl) == "backpocket";
      if (std::string(part) == "validation" && target) {
        EXPECT_EQ(within, cnt) << pl;
      }
    }
  }
}
