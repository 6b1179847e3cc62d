// SPDX-License-Identifier: MIT
/// \file paper_profile_test.cpp
/// The paper profile (`profile=paper`, docs/methods.md "Profiles"): each method's solved graph holds
/// exactly the paper's factors (eq. (19) and, for plain FGO, its ref. [16]), and each of canyon's
/// additions is its own key. Input: the first two minutes of the bundled simulated campus walk
/// (GnssLogger Raw + accelerometer/magnetometer; ≥ 8 satellites with Doppler at every epoch, so no
/// observability tie is needed).

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/prepare.hpp>
#include "compiled_pipeline.hpp"
#include "test_data.hpp"

namespace {
using namespace canyon;
using methods::Method;
using methods::MethodConfig;
using Kinds = std::set<std::string>;

/// The campus walk's first `seconds`, prepared as the tool does with `cfg`'s masks.
const methods::MethodInput& campus_input() {
  static const methods::MethodInput in = [] {
    const std::string full = io::read_text_file(test::kData + "/sim/campus/gnss_log.txt");
    io::AndroidLogOptions opt;
    io::AndroidLog log = io::parse_android_gnss_log(full, "campus", opt);
    io::sort_and_merge_epochs(log.log);
    log.log.epochs.resize(std::min<std::size_t>(log.log.epochs.size(), 120));
    const io::RinexNavData nav = io::read_rinex_nav(test::kData + "/nagoya-septentrio-static/base.nav");
    static const pdr::PdrResult pdr = test::run_pdr(log.imu_uncalibrated);
    const MethodConfig cfg;
    return test::prepare_input(log.log, nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), &pdr.track);
  }();
  return in;
}

Kinds kinds(const methods::MethodResult& r) {
  Kinds k;
  for (const auto& [name, n] : r.factor_counts)
    if (n > 0) k.insert(name);
  return k;
}

MethodConfig with(std::initializer_list<std::pair<std::string, std::string>> kv) {
  MethodConfig c;
  c.apply({kv.begin(), kv.end()});
  return c;
}
}  // namespace

TEST(PaperProfile, EachMethodHasExactlyThePapersFactors) {
  const methods::MethodInput& in = campus_input();
  ASSERT_GE(in.epochs.size(), 100u);
  const MethodConfig paper = with({{"profile", "paper"}});
  // eq. (19): pseudorange (S), Doppler (D), PDR (R), CV (C), SMM (M); plain FGO is ref. [16]
  const std::map<Method, Kinds> expected = {
      {Method::FGO, {"pseudorange", "doppler_velocity"}},
      {Method::FGO_CV, {"pseudorange", "doppler", "cv"}},
      {Method::FGO_CV_SMM, {"pseudorange", "doppler", "cv", "smm"}},
      {Method::FGO_PDR, {"pseudorange", "doppler", "pdr"}},
      {Method::FGO_PDR_SMM, {"pseudorange", "doppler", "pdr", "smm"}},
      {Method::FGO_PDR_CV, {"pseudorange", "doppler", "pdr", "cv"}},
      {Method::FGO_PDR_CV_SMM, {"pseudorange", "doppler", "pdr", "cv", "smm"}},
  };
  for (const auto& [m, k] : expected) {
    SCOPED_TRACE(methods::method_name(m));
    const methods::MethodResult r = test::run_method(m, in, paper);
    EXPECT_EQ(kinds(r), k);
    // one pseudorange factor per selected measurement, no clock factor at all
    EXPECT_GT(r.factor_counts.at("pseudorange"), 8 * in.epochs.size());
    // every epoch solved (without a kernel the residual test calls many of them suspect: NLOS)
    int solved = 0;
    for (const auto& s : r.solutions)
      solved += s.status == methods::SolutionStatus::Ok || s.status == methods::SolutionStatus::Suspect;
    EXPECT_EQ(solved, static_cast<int>(in.epochs.size()));
  }
  // canyon's profile: the same plus its receiver clock model, and plain FGO tightly coupled
  const MethodConfig canyon;
  EXPECT_EQ(kinds(test::run_method(Method::FGO, in, canyon)), (Kinds{"pseudorange", "doppler", "clock_bias", "clock_drift"}));
  EXPECT_EQ(kinds(test::run_method(Method::FGO_PDR_CV_SMM, in, canyon)),
            (Kinds{"pseudorange", "doppler", "pdr_calibrated", "stride_scale_prior", "stride_scale_walk",
                   "heading_offset_prior", "heading_offset_walk", "cv", "smm", "clock_bias", "clock_drift"}));
  // each addition is its own key: the paper profile with only the clock model switched on
  EXPECT_EQ(kinds(test::run_method(Method::FGO_CV, in, with({{"profile", "paper"}, {"clock_model", "drift"}}))),
            (Kinds{"pseudorange", "doppler", "cv", "clock_bias", "clock_drift"}));
  EXPECT_EQ(kinds(test::run_method(Method::FGO, in, with({{"profile", "paper"}, {"fgo_doppler", "tight"}}))),
            (Kinds{"pseudorange", "doppler"}));
}

TEST(PaperProfile, DopplerBetweenPositionsFollowsTheWalk) {
  // [16]'s FGO on a 1.3 m/s walk: the velocity factors tie consecutive positions, so the track is
  // at least as smooth as the tightly coupled FGO's, whose positions are independent per epoch.
  const methods::MethodInput& in = campus_input();
  const auto r16 = test::run_method(Method::FGO, in, with({{"profile", "paper"}}));
  const auto rtc = test::run_method(Method::FGO, in, with({{"profile", "paper"}, {"fgo_doppler", "tight"}}));
  auto roughness = [&](const methods::MethodResult& r) {  // mean |second difference| of positions, m
    double sum = 0.0;
    int n = 0;
    for (std::size_t t = 2; t < r.solutions.size(); ++t) {
      const auto& a = r.solutions[t - 2];
      const auto& b = r.solutions[t - 1];
      const auto& c = r.solutions[t];
      if (!a.position_ecef_m.allFinite() || !b.position_ecef_m.allFinite() || !c.position_ecef_m.allFinite()) continue;
      sum += (c.position_ecef_m - 2.0 * b.position_ecef_m + a.position_ecef_m).norm();
      ++n;
    }
    return n ? sum / n : 1e9;
  };
  EXPECT_LT(roughness(r16), roughness(rtc));
}

TEST(PaperProfile, ProfileResetsEveryKeyAndIsAppliedFirst) {
  const MethodConfig p = MethodConfig::paper();
  EXPECT_EQ(p.kernel, "none");
  EXPECT_EQ(p.for_plain_fgo().kernel, "huber:1");
  EXPECT_FALSE(p.pseudorange_model_variance);
  EXPECT_EQ(p.doppler_sigma_source, "gogps");
  EXPECT_EQ(p.clock_model, "none");
  EXPECT_EQ(p.fgo_doppler, "velocity_between_positions");
  // canyon's defaults differ in exactly these keys (and the profile's name)
  const auto a = MethodConfig{}.to_map(), b = p.to_map();
  std::set<std::string> differ;
  for (const auto& [k, v] : a)
    if (b.at(k) != v) differ.insert(k);
  EXPECT_EQ(differ, (std::set<std::string>{"profile", "kernel", "fgo_kernel", "pseudorange_model_variance",
                                           "doppler_sigma_source", "clock_model", "fgo_doppler", "pdr_calibration",
                                           "pdr_step_rule", "pdr_stride_k", "pdr_heading", "pdr_use_gyroscope",
                                           "covariance"}));
  EXPECT_EQ(p.covariance, "raw");  // the raw marginals: the paper scales no covariance
  // and the paper's PDR: literal dip rule, K = 0.713, PCA headings, no gyroscope
  const pdr::PdrPipeline::Settings ps = methods::pdr_pipeline_settings(p);
  EXPECT_FALSE(ps.steps.adaptive);
  EXPECT_EQ(ps.stride.k, 0.713);
  EXPECT_TRUE(ps.heading.use_pca);
  EXPECT_FALSE(ps.use_gyroscope);
  const pdr::PdrPipeline::Settings cs = methods::pdr_pipeline_settings(MethodConfig{});
  EXPECT_TRUE(cs.steps.adaptive);
  EXPECT_EQ(cs.stride.k, pdr::WeinbergStrideLength::kDefaultK);
  EXPECT_FALSE(cs.heading.use_pca);
  // `profile` resets the keys given before it in C++ ...
  MethodConfig c;
  c.set("kernel", "cauchy:3");
  c.set("profile", "paper");
  EXPECT_EQ(c.kernel, "none");
  // ... but apply() (the tool, the JSON file) applies it first wherever it comes
  const MethodConfig d = with({{"kernel", "cauchy:3"}, {"profile", "paper"}});
  EXPECT_EQ(d.kernel, "cauchy:3");
  EXPECT_EQ(d.clock_model, "none");
  EXPECT_THROW(with({{"profile", "papers"}}), Error);
  EXPECT_THROW(with({{"clock_model", "random"}}), Error);
  EXPECT_THROW(with({{"doppler_sigma_source", "android"}}), Error);
}

TEST(PaperProfile, SigmaKeysSelectTheModel) {
  gnss::PreparedMeasurement m;
  m.sigma_m = 5.0;           // goGPS + broadcast-model terms
  m.receiver_sigma_m = 3.0;  // goGPS alone
  m.cofactor = 4.0;
  m.reported_rate_sigma_mps = 0.7;
  MethodConfig c;
  EXPECT_DOUBLE_EQ(methods::pseudorange_sigma_m(m, c), 5.0);
  c.pseudorange_model_variance = false;
  EXPECT_DOUBLE_EQ(methods::pseudorange_sigma_m(m, c), 3.0);
  const double w = std::sqrt(c.doppler_weight_factor);
  EXPECT_DOUBLE_EQ(methods::range_rate_sigma_mps(m, c), 0.7 / w);        // reported
  c.doppler_sigma_source = "gogps";
  EXPECT_DOUBLE_EQ(methods::range_rate_sigma_mps(m, c), 0.1 * 2.0 / w);  // σ0 √q
  c.doppler_sigma_source = "fixed";
  EXPECT_DOUBLE_EQ(methods::range_rate_sigma_mps(m, c), 0.1 / w);
  m.reported_rate_sigma_mps = NAN;
  c.doppler_sigma_source = "reported";
  EXPECT_DOUBLE_EQ(methods::range_rate_sigma_mps(m, c), 0.1 * 2.0 / w);  // none reported: the goGPS model
}
