// SPDX-License-Identifier: MIT
// The TDCP factors of a factor-graph method (methods/tdcp_factors.hpp) on a hand-built input of two
// epochs and two satellites: which links become factors (one per satellite or every signal, the
// receiver clocks, the broadcast record), what they measure, and the keys and method names.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/tdcp_factors.hpp>

namespace {
using namespace canyon;
using methods::ClockSet;
using methods::MethodConfig;

const gnss::SatId kG05{gnss::System::GPS, 5}, kG07{gnss::System::GPS, 7};

/// A prepared measurement of `sat` that the default configuration selects (40 dB-Hz at 45°, q = 4).
gnss::PreparedMeasurement tdcp_prepared(gnss::SatId sat, double clock_m, const Eigen::Vector3d& sat_m) {
  gnss::PreparedMeasurement m;
  m.sat = sat;
  m.signal = {'1', 'C'};
  m.corrected_pseudorange_m = 2.2e7;
  m.sigma_m = 3.0;
  m.cofactor = 4.0;
  m.elevation_rad = 0.785;
  m.cn0_dbhz = 40.0;
  m.satellite.position_m = sat_m;
  m.satellite.iode = 17;
  m.satellite_clock_m = clock_m;
  return m;
}

gnss::CarrierLink tdcp_link(gnss::SatId sat, gnss::SignalCode code, double delta_m, gnss::CarrierBreak status) {
  gnss::CarrierLink l;
  l.sat = sat;
  l.code = code;
  l.dt_s = 1.0;
  l.delta_phase_m = delta_m;
  l.status = status;
  return l;
}

/// Epochs 0 and 1; links of epoch 1: G05 L1 and L5 continuous, G07 L1 lost lock, G07 L5 continuous.
methods::MethodInput tdcp_input() {
  methods::MethodInput in;
  in.epochs.resize(2);
  const Eigen::Vector3d s5(-1.4e7, 1.0e7, 2.0e7), s7(1.0e7, 1.5e7, 1.8e7);
  for (int t = 0; t < 2; ++t) {
    const Eigen::Vector3d move = t * Eigen::Vector3d(-1200.0, -1500.0, 3100.0);
    in.epochs[static_cast<std::size_t>(t)].measurements = {tdcp_prepared(kG05, 10.0 + 0.3 * t, s5 + move),
                                                           tdcp_prepared(kG07, -4.0 - 0.2 * t, s7 - move)};
  }
  in.carrier.first = {0, 0, 4};
  in.carrier.links = {tdcp_link(kG05, {'1', 'C'}, 101.0, gnss::CarrierBreak::None),
                      tdcp_link(kG05, {'5', 'Q'}, 102.0, gnss::CarrierBreak::None),
                      tdcp_link(kG07, {'1', 'C'}, 201.0, gnss::CarrierBreak::LossOfLock),
                      tdcp_link(kG07, {'5', 'Q'}, 202.0, gnss::CarrierBreak::None)};
  in.clock_steering_m = {0.0, 0.5};
  return in;
}

std::vector<double> tdcp_measured(const FactorGraph& g) {
  std::vector<double> v;
  if (const auto* s = g.factors<TdcpFactor>())
    for (std::size_t i = 0; i < s->capacity(); ++i)
      if (s->alive(i)) v.push_back((*s)[i].measured());
  return v;
}

ClockSet gps_clock() {
  ClockSet c{};
  c[static_cast<std::size_t>(methods::detail::clock_index(gnss::System::GPS))] = 1;
  return c;
}

}  // namespace

TEST(TdcpFactors, OnePerSatelliteOnTheFrontEndsSignalElseTheFirstContinuousOne) {
  const methods::MethodInput in = tdcp_input();
  FactorGraph g;
  EXPECT_EQ(methods::add_tdcp_factors(g, 1, in, gps_clock(), gps_clock(), MethodConfig{}, {}), 2);
  // y = λΔΦ + c Δdt^s − c ΔE: G05 on L1 (not L5), G07 on L5 (its L1 lost lock)
  const std::vector<double> y = tdcp_measured(g);
  ASSERT_EQ(y.size(), 2u);
  EXPECT_NEAR(y[0], 101.0 + 0.3 - 0.5, 1e-9);
  EXPECT_NEAR(y[1], 202.0 - 0.2 - 0.5, 1e-9);
}

TEST(TdcpFactors, AllSignalsClocksAndBroadcastRecords) {
  methods::MethodInput in = tdcp_input();
  MethodConfig all;
  all.set("tdcp_signals", "all");
  FactorGraph g;
  EXPECT_EQ(methods::add_tdcp_factors(g, 1, in, gps_clock(), gps_clock(), all, {}), 3);
  FactorGraph no_clock;
  EXPECT_EQ(methods::add_tdcp_factors(no_clock, 1, in, ClockSet{}, gps_clock(), MethodConfig{}, {}), 0);
  FactorGraph first;  // nothing links into the first epoch
  EXPECT_EQ(methods::add_tdcp_factors(first, 0, in, gps_clock(), gps_clock(), MethodConfig{}, {}), 0);
  in.epochs[1].measurements[1].satellite.iode = 18;  // G07 has a new broadcast record at epoch 1
  FactorGraph g2;
  EXPECT_EQ(methods::add_tdcp_factors(g2, 1, in, gps_clock(), gps_clock(), MethodConfig{}, {}), 1);
  in.epochs[0].measurements[0].elevation_rad = 0.1;  // G05 below the 15° mask at epoch 0
  FactorGraph g3;
  EXPECT_EQ(methods::add_tdcp_factors(g3, 1, in, gps_clock(), gps_clock(), MethodConfig{}, {}), 0);
}

TEST(TdcpFactors, SigmaFollowsTheGoGpsCofactor) {
  const gnss::PreparedMeasurement m = tdcp_prepared(kG05, 0.0, Eigen::Vector3d(1e7, 1e7, 1e7));
  MethodConfig cfg;
  EXPECT_DOUBLE_EQ(methods::tdcp_sigma_m(m, cfg), 0.05 * 2.0);  // q = 4
  cfg.set("tdcp_sigma_m", "0.02");
  EXPECT_DOUBLE_EQ(methods::tdcp_sigma_m(m, cfg), 0.04);
}

TEST(TdcpFactors, KeysAndMethods) {
  MethodConfig cfg;
  EXPECT_EQ(cfg.tdcp, "method");
  for (const char* v : {"on", "off", "method"}) {
    cfg.set("tdcp", v);
    EXPECT_EQ(cfg.tdcp, v);
  }
  try {
    cfg.set("tdcp", "yes");
    ADD_FAILURE() << "tdcp=yes accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'tdcp'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("method | on | off"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cfg.set("tdcp_sigma_m", "0"), Error);
  EXPECT_THROW(cfg.set("tdcp_signals", "both"), Error);
  EXPECT_EQ(MethodConfig::paper().tdcp, "method");  // the paper's methods have none either way
  using methods::Method;
  EXPECT_EQ(methods::parse_method("fgo-tdcp-cv-smm"), Method::FGO_TDCP_CV_SMM);
  EXPECT_EQ(methods::parse_method("FGO-PDR-TDCP-CV-SMM"), Method::FGO_PDR_TDCP_CV_SMM);
  for (Method m : methods::kAllMethods) {
    const methods::MethodFactors f = methods::factors_of(m);
    const bool tdcp_method = m == Method::FGO_TDCP_CV_SMM || m == Method::FGO_PDR_TDCP_CV_SMM;
    EXPECT_EQ(f.tdcp, tdcp_method) << methods::method_name(m);
    if (tdcp_method) {
      EXPECT_TRUE(f.fgo && f.cv && f.smm);
    }
  }
  EXPECT_TRUE(methods::factors_of(Method::FGO_PDR_TDCP_CV_SMM).pdr);
  EXPECT_FALSE(methods::factors_of(Method::FGO_TDCP_CV_SMM).pdr);
  EXPECT_TRUE(methods::needs_imu(Method::FGO_PDR_TDCP_CV_SMM));
}
