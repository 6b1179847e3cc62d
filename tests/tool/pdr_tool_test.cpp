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

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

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

/// Runs `canyon pdr INPUT_OPTION FILE --out DIR/NAME EXTRA` and reads the steps CSV (header too).
struct PdrRun {
  ToolRun run;
  std::string header;
  std::vector<Row> rows;
};
PdrRun run_pdr(const std::string& input_option, const std::string& file, const fs::path& dir, const std::string& name,
               const std::string& extra = "") {
  PdrRun p;
  p.run = run_tool("pdr " + input_option + " \"" + file + "\" --out \"" + (dir / name).string() + "\" " + extra,
                   dir / (name + ".stdout"));
  if (p.run.status == 0) p.rows = read_steps(dir / name, p.header);
  return p;
}

}  // namespace

TEST(PdrTool, WalkCsvStepsAreThePipelines) {
  const std::string imu = kData + "/walk-imu-rtk/imu_1730.csv";
  const PdrRun p = run_pdr("--imu", imu, temp_dir("walk"), "steps.csv");
  const ToolRun& r = p.run;
  const std::vector<Row>& rows = p.rows;
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(p.header, "t_s,gps_week,gps_tow,length_m,heading_deg,feature,stationary");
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
  const std::string log = kData + "/sim/campus/gnss_log.txt";
  const PdrRun p = run_pdr("--log", log, temp_dir("log"), "steps.csv");
  ASSERT_EQ(p.run.status, 0) << p.run.out;
  io::AndroidLog a = io::read_android_gnss_log(log);
  const pdr::PdrResult lib = pdr::PdrPipeline().run(a.imu_uncalibrated);  // the log has UncalAccel/UncalMag rows
  ASSERT_GT(lib.track.steps().size(), 300u);
  expect_same_steps(p.rows, lib);
}

TEST(PdrTool, CalibrateDistancePrintsDistanceOverTheSumOfFeatures) {
  const fs::path d = temp_dir("calibrate");
  const std::string imu = kData + "/walk-imu-rtk/imu_1730.csv";
  const PdrRun p = run_pdr("--imu", imu, d, "steps.csv", "--calibrate-distance 100");
  ASSERT_EQ(p.run.status, 0) << p.run.out;
  const auto pos = p.run.out.find("calibrate: K ");
  ASSERT_NE(pos, std::string::npos) << p.run.out;
  const double k = std::atof(p.run.out.c_str() + pos + 13);
  double sum = 0.0;
  for (const Row& x : p.rows)
    if (x.stationary == 0 && x.feature > 0) sum += x.feature;
  ASSERT_GT(sum, 0.0);
  EXPECT_NEAR(k, 100.0 / sum, 1e-4 + 1e-6 * k);  // K printed with 4 decimals, features with 6
  // Using that K: the distance is 100 m (up to the length clamps, none of which bites on this walk).
  const PdrRun again = run_pdr("--imu", imu, d, "steps2.csv", "--k " + std::to_string(k));
  ASSERT_EQ(again.run.status, 0);
  const auto dpos = again.run.out.find("distance ");
  ASSERT_NE(dpos, std::string::npos);
  EXPECT_NEAR(std::atof(again.run.out.c_str() + dpos + 9), 100.0, 0.1);
}
