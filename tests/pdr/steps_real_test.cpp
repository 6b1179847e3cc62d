// SPDX-License-Identifier: MIT
// Step counts on real phones: six recordings of the Oxford step counter data set (validation part;
// data/oxford-step-counter, CC BY 4.0): two people, phone in the hand, the front and the back
// trouser pocket, ~200 s of walking each, accelerometer only (Samsung S6, ~100 Hz), every step
// counted by a ground-truth device. The gait parameters were chosen on the data set's other part
// (`optimisation`, not bundled); these recordings were not used to choose them.
// Run `build/tests/pdr/pdr_test --gtest_filter='OxfordSteps.*'` for the "[oxford]" lines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "canyon/pdr/pdr_pipeline.hpp"

using namespace canyon;

namespace {

struct OxfordRecording {
  pdr::ImuSeries accel;
  double truth_steps = 0.0;
};

/// Reads a validation CSV: timestamp_ns, ax, ay, az, app steps, ground-truth steps, hardware steps.
/// The truth is the last row's cumulative ground-truth count minus the first's.
OxfordRecording read_oxford(const std::string& path) {
  OxfordRecording r;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  std::string line;
  double t0 = -1.0, first = -1.0, last = 0.0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string c[7];
    int k = 0;
    while (k < 7 && std::getline(ss, c[k], ',')) ++k;
    if (k < 6) continue;
    const double t = std::stod(c[0]) * 1e-9;
    if (t0 < 0) t0 = t;
    r.accel.push_back(t - t0, Eigen::Vector3d(std::stod(c[1]), std::stod(c[2]), std::stod(c[3])));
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
