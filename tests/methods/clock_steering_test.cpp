// SPDX-License-Identifier: MIT
// A phone that steers its clock estimate (FullBiasNanos) every epoch: the Google demo log of
// 2016-08-22 (a static Nexus; FullBiasNanos moves by ~500 ns/s, its pseudorange rates carry the
// whole clock drift). The clock model must add the steering back between epochs
// (ObsEpoch::receiver_clock_steering_s, MethodInput::clock_steering_m); without it the drift from
// the Dopplers and the nearly constant pseudorange clock disagree by ~150 m/s, which the graph
// puts into the height (it ran from -14 km to +14 km over the 200 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <canyon/gnss/frames.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/prepare.hpp>
#include "compiled_pipeline.hpp"
#include "test_data.hpp"

namespace {
using namespace canyon;
using methods::Method;

struct Demo {
  io::AndroidLog log;
  methods::MethodInput in;
};

const Demo& demo() {
  static const Demo d = [] {
    Demo x;
    x.log = io::read_android_gnss_log(test::kData + "/google-demo-logs/pseudoranges_log_2016_08_22_14_45_50.txt");
    const io::RinexNavData nav = io::read_rinex_nav(test::kData + "/google-demo-logs/hour2350.16n");
    const methods::MethodConfig cfg;
    x.in = test::prepare_input(x.log.log, nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), nullptr);
    return x;
  }();
  return d;
}

// gps-measurement-tools ProcessGnssMeasScript.m: llaTrueDegDegM = [37.422578, -122.081678, -28]
const gnss::Geodetic kTruth{37.422578 * gnss::kDegToRad, -122.081678 * gnss::kDegToRad, -28.0};
}  // namespace

TEST(ClockSteering, ReaderRecordsThePhonesClockEstimateRelativeToTheSegmentStart) {
  const auto& epochs = demo().log.log.epochs;
  ASSERT_GT(epochs.size(), 100u);
  EXPECT_EQ(epochs.front().receiver_clock_steering_s, 0.0);
  // FullBiasNanos of the first Raw epoch (TimeNanos 10084000000) and of the one 12 s later
  // (22084000000): -1155937562915873645 and -1155937562915867625, BiasNanos 0: 6020 ns
  const auto later = std::find_if(epochs.begin(), epochs.end(), [&](const gnss::ObsEpoch& e) {
    return std::fabs((e.time - epochs.front().time) - 12.0) < 0.1;
  });
  ASSERT_NE(later, epochs.end());
  EXPECT_NEAR(later->receiver_clock_steering_s, 6020e-9, 1e-12);
  // the steering the methods see, in metres, grows by c * 500 ns/s
  const double per_s = (demo().in.clock_steering_m.back() - demo().in.clock_steering_m.front()) /
                       (demo().in.epochs.back().time - demo().in.epochs.front().time);
  EXPECT_GT(per_s, 100.0);
  EXPECT_LT(per_s, 200.0);
}

TEST(ClockSteering, FgoHeightsOfAStaticPhoneStayAtItsSurveyedHeight) {
  // The single-point heights of this phone scatter by ~10 m about the script's -28 m; a clock model
  // that disagrees with the Dopplers by 150 m/s moves FGO's height by kilometres.
  const Eigen::Vector3d truth = gnss::geodetic_to_ecef(kTruth);
  for (Method m : {Method::FGO, Method::FGO_CV}) {
    const methods::MethodResult r = test::run_method(m, demo().in, methods::MethodConfig{});
    int positioned = 0, suspect = 0;
    double worst_up = 0.0;
    for (const auto& s : r.solutions) {
      if (!s.position_ecef_m.allFinite()) continue;
      ++positioned;
      if (s.status == methods::SolutionStatus::Suspect) ++suspect;
      const Eigen::Vector3d enu = gnss::ecef_to_enu(s.position_ecef_m, truth);
      worst_up = std::max(worst_up, std::fabs(enu.z()));
    }
    EXPECT_GT(positioned, 190) << methods::method_name(m);
    EXPECT_EQ(suspect, 0) << methods::method_name(m);
    EXPECT_LT(worst_up, 30.0) << methods::method_name(m);
  }
}
