// SPDX-License-Identifier: MIT
/// \file degenerate_test.cpp
/// Degenerate inputs through the library API (reader -> sort_and_merge_epochs -> prepare_input ->
/// run_method), each built from the first minute of the bundled simulated campus walk
/// (data/sim/campus: GnssLogger v3 Raw + UncalAccel/UncalMag, 1 Hz GNSS, 43 satellites) with one
/// small transformation of its text. Every case checks, for every method, one solution per input
/// epoch in input order, a finite position wherever the status is ok or motion_only, and a reason
/// wherever it is no_solution (docs/reliability.md, "Degenerate inputs").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/prepare.hpp>
#include "compiled_pipeline.hpp"
#include "test_data.hpp"

namespace {
using canyon::test::kData;

using namespace canyon;
using methods::Method;
using methods::SolutionStatus;

constexpr std::int64_t kFirstEpochNanos = 12345000000000;  // TimeNanos of the campus log's first Raw epoch
// elapsedRealtimeNanos of the sensor sample at that time (another clock: utcTimeMillis maps both)
constexpr std::int64_t kFirstEpochElapsedNanos = 12340000000000;

std::vector<std::string> split(const std::string& l) {
  std::vector<std::string> f;
  std::size_t b = 0;
  while (true) {
    const std::size_t e = l.find(',', b);
    f.push_back(l.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) return f;
    b = e + 1;
  }
}
std::string join(const std::vector<std::string>& f) {
  std::string s;
  for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
  return s;
}

/// The campus log's header and its records of the first `seconds` (field 3 is TimeNanos for Raw,
/// elapsedRealtimeNanos for the sensors).
const std::string& campus(double seconds) {
  static std::map<double, std::string> cache;
  auto it = cache.find(seconds);
  if (it != cache.end()) return it->second;
  static const std::string full = io::read_text_file(kData + "/sim/campus/gnss_log.txt");
  std::istringstream in(full);
  std::string line, out;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') {
      const auto f = split(line);
      const std::int64_t t0 = f[0] == "Raw" ? kFirstEpochNanos : kFirstEpochElapsedNanos;
      if (f.size() < 3 || std::stoll(f[2]) >= t0 + static_cast<std::int64_t>((seconds + 0.5) * 1e9)) continue;
    }
    out += line + "\n";
  }
  return cache[seconds] = out;
}

/// Rewrites the Raw records: `edit(fields, epoch, row)` with epoch = whole seconds since the first
/// epoch and row = index of the record in its epoch; returns false to delete the record.
std::string edit_raw(const std::string& text, const std::function<bool(std::vector<std::string>&, int, int)>& edit) {
  std::istringstream in(text);
  std::string line, out;
  std::string last_time;
  int row = 0;
  while (std::getline(in, line)) {
    if (line.rfind("Raw,", 0) == 0) {
      auto f = split(line);
      if (f[2] != last_time) row = 0, last_time = f[2];
      // TimeNanos runs with the simulated receiver clock (± its offset of a few hundred ns): round
      const int epoch = static_cast<int>(std::llround(static_cast<double>(std::stoll(f[2]) - kFirstEpochNanos) * 1e-9));
      if (!edit(f, epoch, row++)) continue;
      line = join(f);
    }
    out += line + "\n";
  }
  return out;
}

const io::RinexNavData& base_nav() {
  static const io::RinexNavData nav = io::read_rinex_nav(kData + "/nagoya-septentrio-static/base.nav");
  return nav;
}
const io::TruthTrack& truth() {
  static const io::TruthTrack t = io::read_truth(kData + "/sim/campus/truth.csv");
  return t;
}

struct Prepared {
  io::AndroidLog log;
  io::EpochOrderReport order;
  methods::MethodInput input;
};

/// Reads `text` as the canyon tool does (malformed rows skipped and kept in log.malformed_rows),
/// sorts and merges the epochs, runs the PDR pipeline on the log's accelerometer and prepares.
Prepared prepare(const std::string& text, const io::RinexNavData& nav = base_nav(), bool imu_coverage_check = true) {
  Prepared p;
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;
  p.log = io::parse_android_gnss_log(text, "test_log.txt", opt);
  p.order = io::sort_and_merge_epochs(p.log.log);
  const pdr::PdrResult pdr_result = test::run_pdr(p.log.imu_uncalibrated);
  const methods::MethodConfig cfg;
  p.input = test::prepare_input(p.log.log, nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono),
                                   &pdr_result.track, imu_coverage_check ? &p.log.imu_uncalibrated.accel_mps2 : nullptr);
  return p;
}

/// One row per input epoch, same times, finite position with ok / motion_only, a reason otherwise.
void expect_rows(const methods::MethodInput& in, const methods::MethodResult& r, Method m) {
  SCOPED_TRACE(methods::method_name(m));
  ASSERT_EQ(r.solutions.size(), in.epochs.size());
  for (std::size_t t = 0; t < in.epochs.size(); ++t) {
    const auto& s = r.solutions[t];
    EXPECT_EQ(s.time, in.epochs[t].time) << "epoch " << t;
    if (s.status == SolutionStatus::NoSolution) EXPECT_FALSE(s.detail.empty()) << "epoch " << t;
    else EXPECT_TRUE(s.position_ecef_m.allFinite()) << "epoch " << t << " status " << to_string(s.status);
  }
}

/// Every method on `in`, checked with expect_rows.
std::map<Method, methods::MethodResult> run_all(const methods::MethodInput& in) {
  std::map<Method, methods::MethodResult> out;
  const methods::MethodConfig cfg;
  for (Method m : methods::kAllMethods) {
    out[m] = test::run_method(m, in, cfg);
    expect_rows(in, out[m], m);
  }
  return out;
}

/// The truth position at `t` (the campus truth is 1 Hz at the GNSS epochs; nearest point within 0.5 s).
Eigen::Vector3d truth_at(const gnss::GpsTime& t) {
  for (const auto& p : truth().points)
    if (std::fabs(p.time - t) < 0.5) return p.ecef_m;
  ADD_FAILURE() << "no truth point near " << t.to_string();
  return Eigen::Vector3d::Zero();
}

double horizontal_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const gnss::Geodetic g = gnss::ecef_to_geodetic(a);
  const Eigen::Vector3d d = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * (b - a);
  return std::hypot(d.x(), d.y());
}

// ---- 0, 1, 2, 3 usable satellites ---------------------------------------------------------------

class DegenerateFewSatellites : public ::testing::TestWithParam<int> {};

/// Epochs 20-29 keep K usable measurements; the other records stay in the log with State 0 (no code
/// lock), so the epochs exist with nothing else to use — what a phone writes under a deck or a roof.
TEST_P(DegenerateFewSatellites, MotionFactorsCarryTheTrackWlsAndFgoReportNoFix) {
  const int k = GetParam();
  const std::string text = edit_raw(campus(60), [&](std::vector<std::string>& f, int e, int row) {
    if (e >= 20 && e < 30 && row >= k) f[13] = "0";
    return true;
  });
  const Prepared p = prepare(text);
  ASSERT_EQ(p.input.epochs.size(), 61u);
  const auto r = run_all(p.input);
  const auto err = [&](Method m) { return methods::horizontal_errors(r.at(m).solutions, truth()); };
  for (int t = 20; t < 30; ++t) {
    SCOPED_TRACE("epoch " + std::to_string(t));
    EXPECT_EQ(r.at(Method::WLS).solutions[t].status, SolutionStatus::NoSolution);
    EXPECT_NE(r.at(Method::WLS).solutions[t].detail.find("single point"), std::string::npos);
    EXPECT_EQ(r.at(Method::FGO).solutions[t].status, SolutionStatus::NoSolution);
    for (Method m : {Method::FGO_CV, Method::FGO_CV_SMM, Method::FGO_PDR, Method::FGO_PDR_SMM, Method::FGO_PDR_CV,
                     Method::FGO_PDR_CV_SMM, Method::EKF_PDR}) {
      const auto& s = r.at(m).solutions[t];
      EXPECT_NE(s.status, SolutionStatus::NoSolution) << methods::method_name(m);
      if (k == 0) {
        EXPECT_EQ(s.status, SolutionStatus::MotionOnly) << methods::method_name(m);
      }
      // Not lost: the factor-graph methods stay within 12 m of the truth (measured 5.8-8.6 m over
      // the outage for K = 0-3, 7.2-9.0 m at the same epochs with every satellite); EKF-PDR, which
      // sees every NLOS pseudorange unfiltered, within 20 m (measured 14.4-16.4 m, 13.8 m clean).
      EXPECT_LT(err(m)[t], m == Method::EKF_PDR ? 20.0 : 12.0) << methods::method_name(m);
    }
  }
  // Carried, not frozen: over the outage (epoch 19 to 29) the track moves as the walker does
  // (11.2 m east). 3 m: about 2σ of ten PDR intervals (σ² = 0.1 m² per axis each, eq. (13)) or of
  // ten constant-velocity steps; measured 0.2-1.0 m off.
  const double walked = horizontal_distance(truth_at(p.input.epochs[19].time), truth_at(p.input.epochs[29].time));
  ASSERT_GT(walked, 10.0);
  for (Method m : {Method::FGO_CV, Method::FGO_CV_SMM, Method::FGO_PDR, Method::FGO_PDR_SMM, Method::FGO_PDR_CV,
                   Method::FGO_PDR_CV_SMM, Method::EKF_PDR}) {
    const auto& sol = r.at(m).solutions;
    EXPECT_NEAR(horizontal_distance(sol[19].position_ecef_m, sol[29].position_ecef_m), walked, 3.0)
        << methods::method_name(m);
  }
}
INSTANTIATE_TEST_SUITE_P(Usable, DegenerateFewSatellites, ::testing::Values(0, 1, 2, 3));

// ---- receiver clock reset ----------------------------------------------------------------------

/// From epoch 30 on, a 50 µs clock jump (15 km of clock bias in every pseudorange, the geometry
/// unchanged). `Jump::estimate_with_counter`: the phone's clock estimate jumps (BiasNanos − 50000)
/// and HardwareClockDiscontinuityCount says so; `Jump::hardware_clock`: TimeNanos jumps and the
/// estimate does not follow, no counter (only the single-point clock shows it);
/// `Jump::estimate`: the estimate jumps, no counter: the steering term carries it
/// (ObsEpoch::receiver_clock_steering_s), no reset is needed.
enum class Jump { estimate_with_counter, hardware_clock, estimate };
std::string clock_reset(Jump jump) {
  return edit_raw(campus(60), [&](std::vector<std::string>& f, int e, int) {
    if (e >= 30) {
      if (jump == Jump::hardware_clock) f[2] = std::to_string(std::stoll(f[2]) + 50000);
      else f[6] = std::to_string(std::stod(f[6]) - 50000.0);
      if (jump == Jump::estimate_with_counter) f[10] = "1";
    }
    return true;
  });
}

void expect_reset_ignored(const std::string& text, bool reset_expected) {
  const Prepared base = prepare(campus(60));
  const Prepared p = prepare(text);
  ASSERT_EQ(p.input.clock_reset.size(), 61u);
  for (std::size_t t = 0; t < 61; ++t)
    EXPECT_EQ(p.input.clock_reset[t], reset_expected && t == 30 ? 1 : 0) << "epoch " << t;
  const auto r0 = run_all(base.input);
  const auto r = run_all(p.input);
  for (Method m : methods::kAllMethods) {
    if (m == Method::WLS || m == Method::PDR) continue;  // per-epoch clocks: nothing to cut
    double worst = 0.0;
    for (std::size_t t = 0; t < 61; ++t)
      worst = std::max(worst, horizontal_distance(r0.at(m).solutions[t].position_ecef_m, r.at(m).solutions[t].position_ecef_m));
    // With the clock chain across the reset the 15 km jump pulled these tracks 14-21 km off; cut (or
    // carried by the steering term), the track is the one without the jump up to the changed solver
    // path (LM stops at 1e-6 relative cost change) — 1 m is far below the 4-9 m error of the methods.
    EXPECT_LT(worst, 1.0) << methods::method_name(m);
  }
}

TEST(DegenerateClockReset, HardwareClockDiscontinuityCutsTheClockChain) {
  const std::string text = clock_reset(Jump::estimate_with_counter);
  io::AndroidLogOptions opt;
  EXPECT_EQ(io::parse_android_gnss_log(text, "t", opt).raw_report.clock_discontinuities, 1u);
  expect_reset_ignored(text, true);
}

TEST(DegenerateClockReset, JumpWithoutCounterDetectedFromTheSinglePointClock) {
  expect_reset_ignored(clock_reset(Jump::hardware_clock), true);
}

TEST(DegenerateClockReset, JumpOfThePhonesClockEstimateIsCarriedByTheSteeringTerm) {
  expect_reset_ignored(clock_reset(Jump::estimate), false);
}

// ---- time gaps ---------------------------------------------------------------------------------

/// 150 s with a 5 s gap (epochs 20-24 missing) and a 60 s one (40-99): longer than max_gap_s = 30 s.
TEST(DegenerateTimeGaps, NoMotionFactorSpansAGapLongerThanMaxGap) {
  const std::string text = edit_raw(campus(150), [](std::vector<std::string>&, int e, int) {
    return !((e >= 20 && e < 25) || (e >= 40 && e < 100));
  });
  const Prepared p = prepare(text);
  ASSERT_EQ(p.input.epochs.size(), 151u - 5u - 60u);
  const auto r = run_all(p.input);
  const std::size_t after = 40 - 5;  // first epoch after the long gap
  ASSERT_NEAR(p.input.epochs[after].time - p.input.epochs[after - 1].time, 61.0, 1e-3);  // receiver time: µs clock bias
  EXPECT_NE(r.at(Method::EKF_PDR).solutions[after].detail.find("gap of 61 s"), std::string::npos)
      << r.at(Method::EKF_PDR).solutions[after].detail;
  // The part after the long gap alone gives the same track: nothing links it to the part before.
  const std::string tail = edit_raw(campus(150), [](std::vector<std::string>&, int e, int) { return e >= 100; });
  const Prepared q = prepare(tail);
  ASSERT_EQ(q.input.epochs.size(), p.input.epochs.size() - after);
  methods::MethodConfig bridged;
  bridged.max_gap_s = 120.0;
  for (Method m : {Method::FGO_PDR, Method::FGO_CV, Method::FGO_PDR_CV_SMM}) {
    const auto alone = test::run_method(m, q.input, {});
    const auto linked = test::run_method(m, p.input, bridged);
    double worst = 0.0, worst_bridged = 0.0;
    for (std::size_t t = 0; t < q.input.epochs.size(); ++t) {
      worst = std::max(worst, horizontal_distance(alone.solutions[t].position_ecef_m,
                                                  r.at(m).solutions[after + t].position_ecef_m));
      worst_bridged = std::max(worst_bridged, horizontal_distance(alone.solutions[t].position_ecef_m,
                                                                  linked.solutions[after + t].position_ecef_m));
    }
    EXPECT_LT(worst, 0.05) << methods::method_name(m);  // LM stopping point (1e-6 relative cost)
    // The check sees a bridge: a PDR factor across the minute (σ² = 0.1 m² per axis) moves the track
    // after it. (A CV factor over 61 s constrains the positions to ±30 m only: bridged FGO-CV moves 1 cm.)
    if (methods::factors_of(m).pdr) {
      EXPECT_GT(worst_bridged, 0.05) << methods::method_name(m) << ": the check would not see a bridge";
    }
  }
}

// ---- duplicated and out-of-order records -------------------------------------------------------

TEST(DegenerateDuplicatesAndOrder, SortedAndMergedWithCountsOrRefused) {
  // Raw records of epochs 10-14 written twice, the whole epoch 20 again after epoch 21, epochs 30
  // and 31 swapped.
  const std::string& base_text = campus(60);
  std::istringstream in(base_text);
  std::string line, out, epoch20, epoch30;
  std::size_t rows10 = 0, rows20 = 0;
  while (std::getline(in, line)) {
    if (line.rfind("Raw,", 0) == 0) {
      const int e = static_cast<int>(std::llround(static_cast<double>(std::stoll(split(line)[2]) - kFirstEpochNanos) * 1e-9));
      if (e >= 10 && e < 15) out += line + "\n", ++rows10;
      if (e == 20) epoch20 += line + "\n", ++rows20;
      if (e == 22 && !epoch20.empty()) out += epoch20, epoch20.clear();
      if (e == 30) {
        epoch30 += line + "\n";
        continue;
      }
      if (e == 32 && !epoch30.empty()) out += epoch30, epoch30.clear();
    }
    out += line + "\n";
  }
  io::AndroidLogOptions opt;
  io::AndroidLog raw = io::parse_android_gnss_log(out, "dup.txt", opt);
  ASSERT_EQ(raw.log.size(), 62u);  // the repeated epoch 20 is a separate epoch in file order
  // Not sorted: the methods' front end refuses it with the source lines.
  const methods::MethodConfig cfg;
  try {
    test::prepare_input(raw.log, base_nav().ephemerides, methods::spp_settings(cfg, base_nav().header.gps_iono), nullptr);
    ADD_FAILURE() << "unsorted log accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not later than the one before"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("source line"), std::string::npos) << e.what();
  }
  const io::EpochOrderReport rep = io::sort_and_merge_epochs(raw.log);
  EXPECT_EQ(rep.epochs_in, 62u);
  EXPECT_EQ(rep.duplicate_epochs, 1u);
  EXPECT_EQ(rep.epochs_out_of_order, 1u);
  EXPECT_EQ(rep.duplicate_measurements, rows10 + rows20);
  EXPECT_NE(io::summary(rep).find("repeated epoch(s) merged"), std::string::npos);
  // After sorting and merging: the very log without the damage (same WLS fixes).
  const Prepared fixed = prepare(out), clean = prepare(base_text);
  EXPECT_EQ(fixed.order.duplicate_measurements, rows10 + rows20);
  ASSERT_EQ(fixed.input.epochs.size(), clean.input.epochs.size());
  const auto r = run_all(fixed.input);
  const auto r0 = test::run_method(Method::WLS, clean.input, cfg);
  for (std::size_t t = 0; t < clean.input.epochs.size(); ++t) {
    EXPECT_EQ(fixed.input.epochs[t].time, clean.input.epochs[t].time);
    EXPECT_LT((r.at(Method::WLS).solutions[t].position_ecef_m - r0.solutions[t].position_ecef_m).norm(), 1e-6) << t;
  }
}

// ---- a log cut in the middle of a line ---------------------------------------------------------

TEST(DegenerateCutLog, LastLineHalfWrittenIsReportedAndTheRestSolved) {
  const std::string& text = campus(60);
  const std::size_t last_raw = text.rfind("\nRaw,");
  ASSERT_NE(last_raw, std::string::npos);
  const std::size_t line_end = text.find('\n', last_raw + 1);
  const std::string cut = text.substr(0, last_raw + 1 + (line_end - last_raw - 1) / 2);  // no newline at the end
  std::size_t cut_line = 0;
  for (char c : cut) cut_line += c == '\n';
  ++cut_line;
  // Without skipping: a ParseError naming the file and the line.
  try {
    io::parse_android_gnss_log(cut, "cut.txt");
    ADD_FAILURE() << "a half-written line was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), cut_line);
    EXPECT_NE(std::string(e.what()).find("truncated line?"), std::string::npos) << e.what();
  }
  const Prepared p = prepare(cut);
  ASSERT_EQ(p.log.malformed_rows.size(), 1u);
  EXPECT_EQ(p.log.malformed_rows[0].line(), cut_line);
  EXPECT_EQ(p.input.epochs.size(), 61u);  // the cut record's epoch keeps its other records
  run_all(p.input);
}

// ---- NaN and absurd values ---------------------------------------------------------------------

TEST(DegenerateAbsurdValues, ImpossibleValuesIgnoredAndCountedNaNDopplerDropsOnlyTheRate) {
  // Epochs 10-19: record 0 C/N0 1e9, record 1 Doppler NaN, record 2 received SV time +0.1 s (negative
  // pseudorange), record 3 C/N0 −5, record 4 pseudorange rate 1e7 m/s.
  const std::string text = edit_raw(campus(60), [](std::vector<std::string>& f, int e, int row) {
    if (e < 10 || e >= 20) return true;
    if (row == 0) f[16] = "1e9";
    if (row == 1) f[17] = "NaN";
    if (row == 2) f[14] = std::to_string(std::stoll(f[14]) + 100000000);
    if (row == 3) f[16] = "-5";
    if (row == 4) f[17] = "1e7";
    return true;
  });
  const Prepared p = prepare(text);
  EXPECT_TRUE(p.log.malformed_rows.empty());
  EXPECT_EQ(p.log.raw_report.total[static_cast<int>(io::AndroidReject::kImplausibleRange)], 10u);
  int implausible = 0;
  for (const auto& e : p.input.epochs) implausible += e.num_implausible;
  EXPECT_EQ(implausible, 30);  // C/N0 1e9, C/N0 -5, rate 1e7: 10 epochs each
  for (int t = 10; t < 20; ++t) {
    const auto& e = p.input.epochs[static_cast<std::size_t>(t)];
    int nan_rate_used = 0;
    for (const auto& m : e.measurements) {
      EXPECT_TRUE(!std::isfinite(m.cn0_dbhz) || (m.cn0_dbhz >= 0.0 && m.cn0_dbhz <= 100.0));
      EXPECT_TRUE(!std::isfinite(m.range_rate_mps) || std::fabs(m.range_rate_mps) <= 1e4);
      nan_rate_used += m.used && std::isnan(m.range_rate_mps);
    }
    EXPECT_GE(nan_rate_used, 1) << "the NaN-Doppler record's pseudorange is used, epoch " << t;
    EXPECT_TRUE(e.passed_checks()) << t;
  }
  run_all(p.input);
}

// ---- navigation data that do not cover the observation period ----------------------------------

TEST(DegenerateNavCoverage, NoEphemerisEverywhereGivesNoSolutionRowsWithTheReason) {
  const io::RinexNavData other = io::read_rinex_nav(kData + "/google-demo-logs/hour1820.16n");  // 2016
  const Prepared p = prepare(campus(30), other);
  for (const auto& e : p.input.epochs) EXPECT_EQ(e.status, gnss::SppStatus::NoEphemeris);
  const auto r = run_all(p.input);
  for (const auto& [m, res] : r)
    for (const auto& s : res.solutions) EXPECT_EQ(s.status, SolutionStatus::NoSolution) << methods::method_name(m);
  EXPECT_NE(r.at(Method::WLS).solutions[0].detail.find("no ephemeris"), std::string::npos);
}

TEST(DegenerateNavCoverage, PartlyCoveredLogSolvesWhatTheNavigationDataCover) {
  // A 2016 GnssLogger 1.4 recording (GPS only, its own Raw header) followed by the 2024 campus
  // walk: base.nav covers only the walk; merged with hour1820.16n both parts.
  const std::string old = io::read_text_file(kData + "/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt");
  const std::string text = old + campus(30);
  const Prepared only_base = prepare(text);
  const std::size_t n_old = only_base.input.epochs.size() - 31;
  ASSERT_GT(n_old, 100u);
  for (std::size_t t = 0; t < n_old; ++t) EXPECT_EQ(only_base.input.epochs[t].status, gnss::SppStatus::NoEphemeris);
  const auto r = run_all(only_base.input);
  for (Method m : methods::kAllMethods) {
    std::size_t solved_old = 0, solved_new = 0;
    for (std::size_t t = 0; t < only_base.input.epochs.size(); ++t)
      (t < n_old ? solved_old : solved_new) += r.at(m).solutions[t].status != SolutionStatus::NoSolution;
    EXPECT_EQ(solved_old, 0u) << methods::method_name(m);
    EXPECT_EQ(solved_new, 31u) << methods::method_name(m);
  }
  io::RinexNavData both = base_nav();
  both.merge(io::read_rinex_nav(kData + "/google-demo-logs/hour1820.16n"));
  const Prepared p = prepare(text, both);
  std::size_t wls_old = 0;
  for (std::size_t t = 0; t < n_old; ++t) wls_old += p.input.epochs[t].has_position();
  EXPECT_GT(wls_old, n_old / 2);
}

// ---- IMU gaps and another IMU clock ------------------------------------------------------------

/// The campus accelerometer as a plain CSV (t_s, ax, ay, az) with t_s either GPS seconds (the
/// format's default origin) or the phone's boot clock (elapsedRealtimeNanos / 1e9).
std::string plain_imu_csv(bool boot_clock) {
  const std::string path = testing::TempDir() + (boot_clock ? "imu_boot.csv" : "imu_gps.csv");
  std::ofstream f(path);
  f << "t_s,ax_mps2,ay_mps2,az_mps2\n";
  std::istringstream in(campus(60));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("UncalAccel,", 0) != 0) continue;
    const auto v = split(line);
    const double t = boot_clock ? std::stod(v[2]) * 1e-9 : gnss::GpsTime::from_unix_ms(std::stoll(v[1])) - gnss::GpsTime{};
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.3f,%s,%s,%s\n", t, v[3].c_str(), v[4].c_str(), v[5].c_str());
    f << buf;
  }
  return path;
}

TEST(DegenerateImuStream, GapGivesNoPdrDisplacementNotAStandStill) {
  // No accelerometer samples from epoch 20 to 40 (the simulated walker keeps walking).
  std::istringstream in(campus(60));
  std::string line, text;
  while (std::getline(in, line)) {
    if (line.rfind("UncalAccel,", 0) == 0) {
      const double t = static_cast<double>(std::stoll(split(line)[2]) - kFirstEpochElapsedNanos) * 1e-9;
      if (t > 20.0 && t < 40.0) continue;
    }
    text += line + "\n";
  }
  const Prepared unchecked = prepare(text, base_nav(), false);
  // What the coverage check prevents: PDR claims "no step, so no motion" across the hole.
  EXPECT_TRUE(unchecked.input.pdr[30].valid);
  EXPECT_EQ(unchecked.input.pdr[30].steps, 0);
  const Prepared p = prepare(text);
  EXPECT_EQ(p.input.pdr_uncovered, 20u);
  for (std::size_t t = 1; t < 61; ++t) EXPECT_EQ(p.input.pdr[t].valid, !(t > 20 && t <= 40)) << t;
  const auto r = run_all(p.input);
  for (std::size_t t = 0; t < 61; ++t)  // the GNSS measurements carry the hole
    EXPECT_EQ(r.at(Method::FGO_PDR).solutions[t].status, SolutionStatus::Ok) << t;
}

TEST(DegenerateImuStream, ImuOnAnotherClockCoversNothingAndIsCounted) {
  const Prepared log = prepare(campus(60));
  const methods::MethodConfig cfg;
  const auto spp = methods::spp_settings(cfg, base_nav().header.gps_iono);
  for (bool boot : {false, true}) {
    SCOPED_TRACE(boot ? "boot clock" : "GPS time");
    const pdr::ImuLog imu = io::read_plain_imu_csv(plain_imu_csv(boot)).log;
    ASSERT_GT(imu.accel_mps2.size(), 2900u);
    const pdr::PdrResult pr = test::run_pdr(imu);
    const methods::MethodInput in = test::prepare_input(log.log.log, base_nav().ephemerides, spp, &pr.track, &imu.accel_mps2);
    EXPECT_EQ(in.pdr_uncovered, boot ? 60u : 0u);
    // accelerometer only: headings relative to the device, used by FGO-PDR through the estimated
    // heading offset; EKF-PDR would take them as geographic and refuses
    EXPECT_TRUE(in.pdr_device_heading);
    expect_rows(in, test::run_method(Method::FGO_PDR, in, cfg), Method::FGO_PDR);
    EXPECT_THROW(test::run_method(Method::EKF_PDR, in, cfg), Error);
  }
}

}  // namespace

// ---- integrity: never call an impossible fix ok -------------------------------------------------

/// Rows with a position that are ok or motion_only are plausible: height in [-500, 9000] m, speed at
/// most 100 m/s (the defaults); a suspect row says which check it failed.
void expect_plausible_or_suspect(const methods::MethodResult& r, Method m) {
  SCOPED_TRACE(methods::method_name(m));
  for (std::size_t t = 0; t < r.solutions.size(); ++t) {
    const auto& s = r.solutions[t];
    if (s.status == SolutionStatus::Suspect) {
      EXPECT_EQ(s.detail.rfind("suspect: ", 0), 0u) << "epoch " << t << ": " << s.detail;
      continue;
    }
    if (s.status == SolutionStatus::NoSolution) continue;
    const double h = gnss::ecef_to_geodetic(s.position_ecef_m).height_m;
    EXPECT_TRUE(h >= -500.0 && h <= 9000.0) << "epoch " << t << " " << to_string(s.status) << " at height " << h;
    if (s.velocity_ecef_mps.allFinite()) {
      EXPECT_LE(s.velocity_ecef_mps.norm(), 100.0) << "epoch " << t;
    }
  }
  EXPECT_EQ(r.integrity.suspect, methods::count_status(r.solutions, SolutionStatus::Suspect));
}

/// The first 120 epochs of the GSDC Pixel 5 drive (RINEX, decompressed at configure time) with
/// every time tag one hour late, as a receiver with a wrong clock writes them: the single-point
/// solution converges ~1 100 km up for most epochs, FGO-CV to a track hundreds of km up at hundreds
/// of m/s. None of those rows may be ok.
TEST(DegenerateIntegrity, TimeTagsOneHourOffAreSuspectNotOk) {
#ifndef CANYON_PIXEL5_OBS
  GTEST_SKIP() << "the Pixel 5 RINEX was not decompressed (xz missing at configure time)";
#else
  const std::string full = io::read_text_file(CANYON_PIXEL5_OBS);
  std::size_t cut = 0;
  for (int epochs = 0; epochs <= 120 && cut != std::string::npos;)
    if ((cut = full.find("\n>", cut + 1)) != std::string::npos) ++epochs;
  ASSERT_NE(cut, std::string::npos);
  io::RinexObsFile obs = io::parse_rinex_obs(full.substr(0, cut + 1), "Pixel5_GnssLog.21o");
  ASSERT_EQ(obs.log.epochs.size(), 120u);
  for (auto& e : obs.log.epochs) e.time = e.time + 3600.0;
  const io::RinexNavData nav = io::read_rinex_nav(kData + "/gsdc-excerpts/rinex/nav/brdc1180.21n");
  const methods::MethodConfig cfg;
  const methods::MethodInput in =
      test::prepare_input(obs.log, nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), nullptr);
  for (Method m : {Method::WLS, Method::FGO, Method::FGO_CV, Method::FGO_CV_SMM}) {
    const methods::MethodResult r = test::run_method(m, in, cfg);
    expect_rows(in, r, m);
    expect_plausible_or_suspect(r, m);
    std::printf("[integrity] 1 h time shift, %s: %d of %zu rows suspect (height %d, speed %d, residuals %d), %d ok\n",
                methods::method_name(m), r.integrity.suspect, r.solutions.size(), r.integrity.height, r.integrity.speed,
                r.integrity.residuals, methods::count_status(r.solutions, SolutionStatus::Ok));
    // most epochs are positioned, and every positioned one is far from the ground
    EXPECT_GE(r.integrity.suspect, 70) << methods::method_name(m);
    EXPECT_EQ(r.integrity.height, r.integrity.suspect) << methods::method_name(m);
  }
#endif
}

/// On the unmodified bundled simulated walks (campus, dense urban: real NLOS geometry) the checks
/// call few rows suspect: the fractions are printed and bounded here.
TEST(DegenerateIntegrity, HealthyRunsAreRarelySuspect) {
  for (const char* scene : {"campus", "dense-urban"}) {
    SCOPED_TRACE(scene);
    io::AndroidLogOptions opt;
    opt.skip_malformed_rows = true;
    io::AndroidLog log =
        io::parse_android_gnss_log(io::read_text_file(kData + "/sim/" + scene + "/gnss_log.txt"), "gnss_log.txt", opt);
    io::sort_and_merge_epochs(log.log);
    const pdr::PdrResult pr = test::run_pdr(log.imu_uncalibrated);
    const methods::MethodConfig cfg;
    const methods::MethodInput in = test::prepare_input(log.log, base_nav().ephemerides,
                                                        methods::spp_settings(cfg, base_nav().header.gps_iono), &pr.track,
                                                        &log.imu_uncalibrated.accel_mps2);
    const io::TruthTrack scene_truth = io::read_truth(kData + "/sim/" + scene + "/truth.csv");
    for (Method m : methods::kAllMethods) {
      const methods::MethodResult r = test::run_method(m, in, cfg);
      const double frac = r.integrity.checked ? static_cast<double>(r.integrity.suspect) / r.integrity.checked : 0.0;
      // the horizontal error of the suspect rows against the others: the test picks the worse fixes
      const std::vector<double> err = methods::horizontal_errors(r.solutions, scene_truth);
      double e_s = 0, e_o = 0;
      int n_s = 0, n_o = 0;
      for (std::size_t t = 0; t < err.size(); ++t) {
        if (!std::isfinite(err[t])) continue;
        if (r.solutions[t].status == SolutionStatus::Suspect) {
          e_s += err[t];
          ++n_s;
        } else {
          e_o += err[t];
          ++n_o;
        }
      }
      std::printf("[integrity] %s %s: %d of %d positioned rows suspect (%.2f %%; height %d, speed %d, residuals %d); "
                  "mean horizontal error suspect %.1f m, others %.1f m\n",
                  scene, methods::method_name(m), r.integrity.suspect, r.integrity.checked, 100.0 * frac,
                  r.integrity.height, r.integrity.speed, r.integrity.residuals, n_s ? e_s / n_s : NAN, n_o ? e_o / n_o : NAN);
      EXPECT_EQ(r.integrity.height + r.integrity.speed, 0);
      // measured: 0 of 301 for every method and scene (at integrity_chi2_alpha 1e-3 EKF-PDR, a plain
      // EKF, has 14 of 301 in dense urban, mean error 34.5 m against 10.3 m)
      EXPECT_LE(frac, 0.01) << methods::method_name(m);
      if (n_s > 0) {
        EXPECT_GT(e_s / n_s, e_o / n_o) << methods::method_name(m) << ": the suspect rows are not the worse ones";
      }
    }
  }
}

/// The whole GSDC Pixel 5 drive (a car, 1 985 epochs): measured WLS 1 suspect row, FGO and FGO-CV none.
TEST(DegenerateIntegrity, HealthyRealDriveIsRarelySuspect) {
#ifndef CANYON_PIXEL5_OBS
  GTEST_SKIP() << "the Pixel 5 RINEX was not decompressed (xz missing at configure time)";
#else
  const io::RinexObsFile obs = io::read_rinex_obs(CANYON_PIXEL5_OBS);
  const io::RinexNavData nav = io::read_rinex_nav(kData + "/gsdc-excerpts/rinex/nav/brdc1180.21n");
  const methods::MethodConfig cfg;
  const methods::MethodInput in =
      test::prepare_input(obs.log, nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), nullptr);
  for (Method m : {Method::WLS, Method::FGO, Method::FGO_CV}) {
    const methods::MethodResult r = test::run_method(m, in, cfg);
    std::printf("[integrity] Pixel 5 drive %s: %d of %d positioned rows suspect (height %d, speed %d, residuals %d)\n",
                methods::method_name(m), r.integrity.suspect, r.integrity.checked, r.integrity.height, r.integrity.speed,
                r.integrity.residuals);
    EXPECT_GT(r.integrity.checked, 1900);
    EXPECT_LE(r.integrity.suspect, r.integrity.checked / 200) << methods::method_name(m);  // 0.5 %
  }
#endif
}

/// Availability counts ok and motion_only rows; suspect ones are counted apart, their errors kept.
TEST(DegenerateIntegrity, SuspectRowsAreNotAvailable) {
  const Prepared p = prepare(campus(60));
  const methods::MethodConfig cfg;
  methods::MethodResult r = test::run_method(Method::FGO_PDR_CV_SMM, p.input, cfg);
  const methods::ErrorStats before = methods::error_stats(r.solutions, truth());
  ASSERT_EQ(before.epochs_suspect, 0);
  for (std::size_t t = 10; t < 15; ++t) r.solutions[t].status = SolutionStatus::Suspect;
  const methods::ErrorStats after = methods::error_stats(r.solutions, truth());
  EXPECT_EQ(after.epochs_suspect, 5);
  EXPECT_EQ(after.epochs_available, before.epochs_available - 5);
  EXPECT_DOUBLE_EQ(after.availability, static_cast<double>(before.epochs_available - 5) / before.epochs_with_truth);
  EXPECT_EQ(after.epochs_solved, before.epochs_solved);  // errors still over every positioned row
  EXPECT_DOUBLE_EQ(after.rmse_m, before.rmse_m);
}

// ---- streaming: the first epochs before the first fix -------------------------------------------

/// The first 10 epochs of the campus minute keep K = 0-3 usable records: the smoothed track of the
/// streaming methods gives them what the batch solve gives (motion_only / ok, the same positions),
/// the filtered rows say they were held.
TEST(DegenerateStreaming, FirstEpochsWithoutAFixMatchBatch) {
  for (int k : {0, 3}) {
    SCOPED_TRACE("K = " + std::to_string(k));
    const std::string text = edit_raw(campus(60), [&](std::vector<std::string>& f, int e, int row) {
      if (e < 10 && row >= k) f[13] = "0";
      return true;
    });
    const Prepared p = prepare(text);
    const methods::MethodConfig cfg;
    for (Method m : {Method::FGO, Method::FGO_CV, Method::FGO_PDR, Method::FGO_PDR_CV_SMM}) {
      SCOPED_TRACE(methods::method_name(m));
      const methods::MethodResult batch = test::run_method(m, p.input, cfg);
      for (methods::SmootherKind kind : {methods::SmootherKind::Incremental, methods::SmootherKind::FixedLag}) {
        methods::StreamingOptions opt;
        opt.smoother = kind;
        const test::StreamingRows s = test::run_streaming(p.input, m, cfg, opt);
        double worst = 0.0;
        for (std::size_t t = 0; t < p.input.epochs.size(); ++t) {
          const auto& b = batch.solutions[t];
          const auto& st = s.smoothed.solutions[t];
          EXPECT_EQ(to_string(st.status), std::string(to_string(b.status))) << "epoch " << t << ": " << st.detail;
          if (b.status != SolutionStatus::NoSolution && st.position_ecef_m.allFinite())
            worst = std::max(worst, (st.position_ecef_m - b.position_ecef_m).norm());
          if (t < 10 && m != Method::FGO) {
            EXPECT_EQ(s.filtered[t].status, SolutionStatus::NoSolution) << "epoch " << t;
            EXPECT_NE(s.filtered[t].detail.find("held until the first single-point fix"), std::string::npos)
                << s.filtered[t].detail;
          }
        }
        std::printf("[streaming] K=%d %s %s: largest smoothed-vs-batch position difference %.3f m\n", k,
                    methods::method_name(m), kind == methods::SmootherKind::FixedLag ? "fixed-lag" : "incremental", worst);
        // incremental: the batch optimum of the same graph (measured <= 0.036 m); fixed-lag: each epoch
        // as it left the 10 s window (metres from batch on every epoch, not only the first ten)
        if (kind == methods::SmootherKind::Incremental) {
          EXPECT_LT(worst, 0.1);
        }
      }
    }
  }
}
