// SPDX-License-Identifier: MIT
// The TDCP factor (factors/tdcp_factor.hpp) against values computed here by hand; its Jacobians
// are checked by the typed suite (factor_jacobian_test.cpp, factor_traits.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include <canyon/factors.hpp>

using namespace canyon;

namespace {
// (names prefixed: the unity build shares this unit with factors_test.cpp)
// A receiver in Hong Kong and a GPS satellite 20 200 km up that moves for 1 s at 3.9 km/s.
const Eigen::Vector3d kTdcpRx(-2418000.0, 5385000.0, 2405000.0);
const Eigen::Vector3d kTdcpSat0(-14000000.0, 10000000.0, 20000000.0);
const Eigen::Vector3d kTdcpSat1 = kTdcpSat0 + Eigen::Vector3d(-1200.0, -1500.0, 3100.0);
constexpr double kTdcpOmega = 7.2921151467e-5, kTdcpC = 299792458.0;

/// ‖p^s − p‖ + ω_E/c (x^s y − y^s x), written out.
double tdcp_range(const Eigen::Vector3d& sat, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = sat - p;
  return std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z()) + kTdcpOmega / kTdcpC * (sat.x() * p.y() - sat.y() * p.x());
}
}  // namespace

TEST(TdcpFactor, ResidualIsRangeAndClockChangeMinusThePhaseChange) {
  using S = Eigen::Matrix<double, 1, 1>;
  const Eigen::Vector3d p1 = kTdcpRx + Eigen::Vector3d(0.8, -0.3, 0.2);  // the receiver moved 0.9 m
  const S b0(100.0), b1(100.25);
  const double sat_clock_m = 0.3, steering_m = 0.1;
  // the phase change that leaves a residual of exactly 0.07 m
  const double dphi = tdcp_range(kTdcpSat1, p1) - tdcp_range(kTdcpSat0, kTdcpRx) + 0.25 - sat_clock_m + steering_m - 0.07;
  const TdcpFactor f(position_key(0), position_key(1), clock_bias_key(0, 0), clock_bias_key(1, 0), dphi, sat_clock_m,
                     kTdcpSat0, kTdcpSat1, gnss::System::GPS, 0.05, {}, steering_m);
  const double* x[] = {kTdcpRx.data(), p1.data(), b0.data(), b1.data()};
  EXPECT_NEAR(f.unwhitened_error(x)[0], 0.07, 1e-7);
  EXPECT_NEAR(f.measured(), dphi + sat_clock_m - steering_m, 1e-9);
  // the satellite's own motion is ~3.5 km of range change: the two epochs' positions must differ
  EXPECT_GT(std::fabs(tdcp_range(kTdcpSat1, kTdcpRx) - tdcp_range(kTdcpSat0, kTdcpRx)), 1000.0);
  // moving the later position 1 m towards the satellite shortens the later range by ~1 m
  const Eigen::Vector3d towards = p1 + (kTdcpSat1 - p1).normalized();
  const double* y[] = {kTdcpRx.data(), towards.data(), b0.data(), b1.data()};
  EXPECT_NEAR(f.unwhitened_error(y)[0], 0.07 - 1.0, 1e-3);
  // the earlier position enters with the opposite sign
  const Eigen::Vector3d towards0 = kTdcpRx + (kTdcpSat0 - kTdcpRx).normalized();
  const double* z[] = {towards0.data(), p1.data(), b0.data(), b1.data()};
  EXPECT_NEAR(f.unwhitened_error(z)[0], 0.07 + 1.0, 1e-3);
}

TEST(TdcpFactor, RefusesNonFiniteInput) {
  EXPECT_THROW(TdcpFactor(position_key(0), position_key(1), clock_bias_key(0, 0), clock_bias_key(1, 0), NAN, 0.0, kTdcpSat0,
                          kTdcpSat1, gnss::System::GPS, 0.05),
               Error);
  EXPECT_THROW(TdcpFactor(position_key(0), position_key(1), clock_bias_key(0, 0), clock_bias_key(1, 0), 1.0, 0.0, kTdcpSat0,
                          Eigen::Vector3d::Constant(NAN), gnss::System::GPS, 0.05),
               Error);
}
