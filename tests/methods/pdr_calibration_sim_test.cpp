// SPDX-License-Identifier: MIT
/// \file pdr_calibration_sim_test.cpp
/// The PDR calibration in the graph on a simulated walk whose steps the PDR pipeline gets wrong: the
/// bundled campus scenario (seed 11) simulated with a walker whose Weinberg constant is k = 0.771 K,
/// K the pipeline's default, so every PDR step is 1 / 0.771 = 1.30 times too long (true stride scale
/// 0.771, the ratio of a hand-held phone's 0.55 to the paper's 0.713). The whole chain of the tool:
/// GnssLogger log written and read back, the PDR pipeline, the single-point front end,
/// FGO-PDR-CV-SMM with and without the calibration. The same scenario with k = K is the control.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/prepare.hpp>
#include <canyon/sim/simulator.hpp>
#include "compiled_pipeline.hpp"

namespace {

namespace fs = std::filesystem;
using namespace canyon;

const std::string kNav = std::string(CANYON_DATA_DIR) + "/nagoya-septentrio-static/base.nav";

struct CampusRun {
  double rmse_none_m = NAN, rmse_cal_m = NAN;
  double mean_scale = NAN;
  methods::MethodResult cal;
};

CampusRun run_campus(double sim_k, const std::string& tag) {
  sim::ScenarioSettings s = sim::scenario_preset("campus", kNav, 11);
  s.walk.weinberg_k = sim_k;
  const fs::path dir = fs::temp_directory_path() / ("canyon-pdr-calibration-" + tag + "-" + std::to_string(::getpid()));
  sim::write_outputs(sim::simulate(s), dir.string());
  io::AndroidLog a = io::read_android_gnss_log((dir / "gnss_log.txt").string());
  const io::RinexNavData nav = io::read_rinex_nav(kNav);
  const io::TruthTrack truth = io::read_truth((dir / "truth.csv").string());
  const methods::MethodConfig base;
  const pdr::PdrResult p = test::run_pdr(a.imu_uncalibrated);
  const methods::MethodInput in = test::prepare_input(a.log, nav.ephemerides, methods::spp_settings(base, nav.header.gps_iono),
                                                      &p.track, &a.imu_uncalibrated.accel_mps2);
  fs::remove_all(dir);
  methods::MethodConfig none;
  none.set("pdr_calibration", "none");
  CampusRun r;
  r.rmse_none_m = methods::error_stats(test::run_method(methods::Method::FGO_PDR_CV_SMM, in, none).solutions, truth).rmse_m;
  r.cal = test::run_method(methods::Method::FGO_PDR_CV_SMM, in, base);
  r.rmse_cal_m = methods::error_stats(r.cal.solutions, truth).rmse_m;
  double w = 0, sum = 0;
  for (const auto& c : r.cal.pdr_calibration) sum += c.epochs * c.stride_scale, w += c.epochs;
  r.mean_scale = sum / w;
  std::printf("campus, simulated k %.3f: FGO-PDR-CV-SMM rmse %.2f m fixed factor, %.2f m calibrated; stride scale "
              "(mean over blocks, by PDR factors) %.4f, first block %.4f ± %.4f, last %.4f ± %.4f\n",
              sim_k, r.rmse_none_m, r.rmse_cal_m, r.mean_scale, r.cal.pdr_calibration.front().stride_scale,
              r.cal.pdr_calibration.front().stride_scale_sigma, r.cal.pdr_calibration.back().stride_scale,
              r.cal.pdr_calibration.back().stride_scale_sigma);
  return r;
}

}  // namespace

TEST(PdrCalibrationSim, RecoversAWrongStrideLengthOnTheCampusWalk) {
  const double k = pdr::PdrPipeline::Settings{}.stride.k;  // the pipeline's K (test::run_pdr's)
  const double truth_scale = 0.55 / 0.713;
  const CampusRun wrong = run_campus(truth_scale * k, "wrong");
  const CampusRun right = run_campus(k, "right");
  // The pipeline's steps are 1 / 0.771 = 1.296 times too long: the graph's stride scale must find
  // 0.771 within 5 % (the bound on the estimated scale), every block within 8 % (a block's σ is ~2 %).
  EXPECT_NEAR(wrong.mean_scale, truth_scale, 0.05 * truth_scale);
  for (const auto& c : wrong.cal.pdr_calibration) EXPECT_NEAR(c.stride_scale, truth_scale, 0.08 * truth_scale);
  // Against the control the ratio is the deliberate error alone (the pipeline's own few-% bias on the
  // simulated bounce cancels): within 2 %, the σ of the two means (~1 % each).
  EXPECT_NEAR(wrong.mean_scale / right.mean_scale, truth_scale, 0.02 * truth_scale);
  EXPECT_NEAR(right.mean_scale, 1.0, 0.05);
  // The calibrated track with the wrong K is as good as with the right one (5 %), and better than the
  // fixed factor that trusts the long steps (10 %).
  EXPECT_LT(wrong.rmse_cal_m, 1.05 * right.rmse_cal_m);
  EXPECT_LT(wrong.rmse_cal_m, 0.9 * wrong.rmse_none_m);
}
