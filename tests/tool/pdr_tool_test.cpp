// SPDX-License-Identifier: MIT
// `canyon pdr` against the library: the tool's steps CSV holds exactly the steps of pdr::PdrPipeline on
// the same file (count, times, lengths, features), for the walk-imu-rtk CSV and a GnssLogger log, and
// --calibrate-distance prints D / sum(features) (WeinbergStrideLength::calibrate).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "canyon/io/android_gnss_logger.hpp"
#include "canyon/io/csv.hpp"
#include "canyon/io/imu_csv.hpp"
#include "canyon/pdr/pdr_pipeline.hpp"

namespace fs = std::filesystem;
using namespace canyon;

namespace {

const std::string kData = CANYON_DATA_DIR;

struct ToolRun {
  int status = -1;
  std::string out;  ///< stdout
};
ToolRun run_tool(const std::string& args, const fs::path& stdout_file) {
  const std::string cmd = std::string("\"") + CANYON_TOOL_PATH + "\" " + args + " > \"" + stdout_file.string() + "\"";
  ToolRun r;
  r.status = std::system(cmd.c_str());
  std::ifstream in(stdout_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.out = ss.str();
  return r;
}

struct Row {
  double t_s, tow, length, heading, feature;
  int week, stationary;
};
std::vector<Row> read_steps(const fs::path& p, std::string& header) {
  std::ifstream in(p);
  std::getline(in, header);
  io::CsvReader csv = io::CsvReader::open(p.string());
  std::vector<Row> v;
  while (csv.next())
    v.push_back({csv.number(0), csv.number(2), csv.number(3), csv.number(4), csv.blank(5) ? NAN : csv.number(5),
                 static_cast<int>(csv.integer(1)), static_cast<int>(csv.integer(6))});
  return v;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("canyon_pdr_tool_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The tool's accepted rows equal the library's steps (CSV decimals: 1 ms, 1 mm, 1e-6).
void expect_same_steps(const std::vector<Row>& rows, const pdr::PdrResult& lib) {
  std::vector<Row> accepted;
  for (const Row& r : rows) {
    ASSERT_TRUE(r.stationary == 0 || r.stationary == 1);
    if (r.stationary == 0) accepted.push_back(r);
    else EXPECT_EQ(r.length, 0.0);
  }
  const auto& steps = lib.track.steps();
  ASSERT_EQ(accepted.size(), steps.size());
  ASSERT_EQ(rows.size() - accepted.size(), lib.suppressed_steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(accepted[i].week, steps[i].t.week());
    EXPECT_NEAR(accepted[i].tow, steps[i].t.tow_s(), 0.5e-3 + 1e-9);
    EXPECT_NEAR(accepted[i].length, steps[i].length_m, 0.5e-3 + 1e-9);
    EXPECT_NEAR(accepted[i].feature, steps[i].feature, 0.5e-6 + 1e-12);
  }
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_LE(rows[i - 1].t_s, rows[i].t_s) << "row " << i;
}

}  // namespace

TEST(PdrTool, WalkCsvStepsAreThePipelines) {
  const fs::path d = temp_dir("walk");
  const std::string imu = kData + "/walk-imu-rtk/imu_1730.csv";
  const ToolRun r = run_tool("pdr --imu \"" + imu + "\" --out \"" + (d / "steps.csv").string() + "\"", d / "stdout.txt");
  ASSERT_EQ(r.status, 0) << r.out;
  std::string header;
  const std::vector<Row> rows = read_steps(d / "steps.csv", header);
  EXPECT_EQ(header, "t_s,gps_week,gps_tow,length_m,heading_deg,feature,stationary");
  const pdr::PdrResult lib = pdr::PdrPipeline().run(io::read_walk_imu_csv(imu).log);
  expect_same_steps(rows, lib);
  char expect[96];
  std::snprintf(expect, sizeof expect, "steps %zu (suppressed candidates %zu), distance %.2f m", lib.track.steps().size(),
                lib.suppressed_steps.size(), lib.track.total_distance_m());
  EXPECT_NE(r.out.find(expect), std::string::npos) << r.out;
  for (const Row& x : rows) {
    EXPECT_GE(x.heading, 0.0);
    EXPECT_LT(x.heading, 360.0);
  }
}

TEST(PdrTool, GnssLoggerLogStepsAreThePipelines) {
  const fs::path d = temp_dir("log");
  const std::string log = kData + "/sim/campus/gnss_log.txt";
  const ToolRun r = run_tool("pdr --log \"" + log + "\" --out \"" + (d / "steps.csv").string() + "\"", d / "stdout.txt");
  ASSERT_EQ(r.status, 0) << r.out;
  std::string header;
  const std::vector<Row> rows = read_steps(d / "steps.csv", header);
  io::AndroidLog a = io::read_android_gnss_log(log);
  const pdr::PdrResult lib = pdr::PdrPipeline().run(a.imu_uncalibrated);  // the log has UncalAccel/UncalMag rows
  ASSERT_GT(lib.track.steps().size(), 300u);
  expect_same_steps(rows, lib);
}

TEST(PdrTool, CalibrateDistancePrintsDistanceOverTheSumOfFeatures) {
  const fs::path d = temp_dir("calibrate");
  const std::string imu = kData + "/walk-imu-rtk/imu_1730.csv";
  const ToolRun r = run_tool("pdr --imu \"" + imu + "\" --out \"" + (d / "steps.csv").string() + "\" --calibrate-distance 100",
                         d / "stdout.txt");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto pos = r.out.find("calibrate: K ");
  ASSERT_NE(pos, std::string::npos) << r.out;
  const double k = std::atof(r.out.c_str() + pos + 13);
  std::string header;
  double sum = 0.0;
  for (const Row& x : read_steps(d / "steps.csv", header))
    if (x.stationary == 0 && x.feature > 0) sum += x.feature;
  ASSERT_GT(sum, 0.0);
  EXPECT_NEAR(k, 100.0 / sum, 1e-4 + 1e-6 * k);  // K printed with 4 decimals, features with 6
  // Using that K: the distance is 100 m (up to the length clamps, none of which bites on this walk).
  const ToolRun again =
      run_tool("pdr --imu \"" + imu + "\" --out \"" + (d / "steps2.csv").string() + "\" --k " + std::to_string(k), d / "stdout2.txt");
  ASSERT_EQ(again.status, 0);
  const auto dpos = again.out.find("distance ");
  ASSERT_NE(dpos, std::string::npos);
  EXPECT_NEAR(std::atof(again.out.c_str() + dpos + 9), 100.0, 0.1);
}
