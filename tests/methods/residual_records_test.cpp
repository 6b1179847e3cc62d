// SPDX-License-Identifier: MIT
/// \file residual_records_test.cpp
/// methods::Residuals::records: every residual a method reports carries its epoch and satellite, the
/// records of each kind hold exactly the values of the Fig. 14 vectors in their order, and each record
/// names a satellite the epoch really measured, once per epoch and kind. On the first minute of the bundled simulated campus
/// walk, for WLS (single point), EKF-PDR (filter) and the batch factor-graph methods.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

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
using methods::ResidualKind;

const methods::MethodInput& campus_minute() {
  static const methods::MethodInput in = [] {
    io::AndroidLog log =
        io::parse_android_gnss_log(io::read_text_file(test::kData + "/sim/campus/gnss_log.txt"), "campus", io::AndroidLogOptions{});
    io::sort_and_merge_epochs(log.log);
    log.log.epochs.resize(std::min<std::size_t>(log.log.epochs.size(), 60));
    const io::RinexNavData nav = io::read_rinex_nav(test::kData + "/nagoya-septentrio-static/base.nav");
    static const pdr::PdrResult pdr = test::run_pdr(log.imu_uncalibrated);
    return test::prepare_input(log.log, nav.ephemerides, methods::spp_settings(methods::MethodConfig{}, nav.header.gps_iono),
                               &pdr.track);
  }();
  return in;
}

/// The records split by kind equal the vectors; each names a satellite measured at its epoch.
void expect_records_match(const methods::Residuals& r, const methods::MethodInput& in, const char* what) {
  ASSERT_FALSE(r.pseudorange_m.empty()) << what;
  ASSERT_EQ(r.records.size(), r.pseudorange_m.size() + r.doppler_mps.size()) << what;
  std::map<std::int64_t, const gnss::SppEpochResult*> epochs;
  for (const auto& e : in.epochs) epochs[std::llround(e.time.to_seconds_double() * 1e3)] = &e;
  std::size_t ip = 0, id = 0;
  std::set<std::tuple<std::int64_t, int, std::string>> seen;  // one residual per epoch, kind and satellite
  for (const auto& x : r.records) {
    EXPECT_TRUE(seen.insert({std::llround(x.time.to_seconds_double() * 1e3), static_cast<int>(x.kind), x.sat.to_string()}).second)
        << what << ": " << x.sat.to_string() << " twice at one epoch (single-frequency walk)";
    const bool pr = x.kind == ResidualKind::pseudorange;
    const std::vector<double>& v = pr ? r.pseudorange_m : r.doppler_mps;
    std::size_t& i = pr ? ip : id;
    ASSERT_LT(i, v.size()) << what;
    EXPECT_EQ(x.value, v[i]) << what << " record " << i;
    ++i;
    const auto e = epochs.find(std::llround(x.time.to_seconds_double() * 1e3));
    ASSERT_NE(e, epochs.end()) << what << ": a record at a time no epoch has";
    ASSERT_TRUE(x.sat.valid()) << what;
    bool measured = false;
    for (const auto& m : e->second->measurements) measured = measured || (m.sat.system == x.sat.system && m.sat.prn == x.sat.prn);
    EXPECT_TRUE(measured) << what << ": " << x.sat.to_string() << " not measured at its epoch";
  }
  EXPECT_EQ(ip, r.pseudorange_m.size());
  EXPECT_EQ(id, r.doppler_mps.size());
}
}  // namespace

TEST(ResidualRecords, EveryMethodNamesEpochAndSatellite) {
  const methods::MethodInput& in = campus_minute();
  ASSERT_EQ(in.epochs.size(), 60u);
  for (Method m : {Method::WLS, Method::EKF_PDR, Method::FGO, Method::FGO_CV_SMM, Method::FGO_PDR_CV_SMM}) {
    const methods::MethodResult r = test::run_method(m, in, methods::MethodConfig{});
    expect_records_match(r.residuals, in, methods::method_name(m));
  }
}

TEST(ResidualRecords, AddKeepsVectorsAndRecordsTogether) {
  methods::Residuals r;
  const gnss::GpsTime t = gnss::GpsTime::from_week_tow(2300, 100.0);
  r.add(ResidualKind::pseudorange, t, gnss::SatId{gnss::System::GPS, 5}, 1.5);
  r.add(ResidualKind::doppler, t, gnss::SatId{gnss::System::BeiDou, 23}, -0.25);
  r.add(ResidualKind::pseudorange, t, gnss::SatId{gnss::System::Galileo, 11}, -3.0);
  EXPECT_EQ(r.pseudorange_m, (std::vector<double>{1.5, -3.0}));
  EXPECT_EQ(r.doppler_mps, (std::vector<double>{-0.25}));
  ASSERT_EQ(r.records.size(), 3u);
  EXPECT_EQ(r.records[1].sat.to_string(), "C23");
  EXPECT_STREQ(methods::to_string(r.records[1].kind), "doppler_mps");
  EXPECT_STREQ(methods::to_string(ResidualKind::pseudorange), "pseudorange_m");
}
