// SPDX-License-Identifier: MIT
// Checks of the paper factors' models; their Jacobians are checked by the typed suite
// (factor_jacobian_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include <canyon/factors.hpp>
#include "factor_testing.hpp"

using namespace canyon;
using canyon::testing::JacobianCheck;
using canyon::testing::jacobians_match;

namespace {
// A receiver in Hong Kong and a GPS satellite 20 200 km up, moving at 3.9 km/s.
const Eigen::Vector3d kRx(-2418000.0, 5385000.0, 2405000.0);
const Eigen::Vector3d kSat(-14000000.0, 10000000.0, 20000000.0);
const Eigen::Vector3d kSatVel(-1200.0, -1500.0, 3100.0);
// the factor-test harness's tolerances in ECEF metres (the system-specific constructors below)
const JacobianCheck kEcef{1e-7, 1e-7, 1e-6, 0.1};
}  // namespace

TEST(PaperFactors, PseudorangeModel) {
  // At the true position the corrected pseudorange minus bias equals the range plus Sagnac term.
  const double bias = 123.4;
  const double sagnac = 7.2921151467e-5 / 299792458.0 * (kSat.x() * kRx.y() - kSat.y() * kRx.x());
  const double rho = (kSat - kRx).norm() + sagnac + bias;
  const PseudorangeFactor f(position_key(0), clock_bias_key(0, 0), rho, kSat, 3.0);
  const Eigen::Matrix<double, 1, 1> b(bias);
  const double* x[] = {kRx.data(), b.data()};
  EXPECT_NEAR(f.unwhitened_error(x)[0], 0.0, 1e-6);
  // The Sagnac term is tens of metres for GPS: a factor without it must disagree.
  EXPECT_GT(std::abs(sagnac), 5.0);
}

TEST(PaperFactors, SystemEarthRotationRate) {
  // Built with a system, the factors use that system's ω_E in the Sagnac term (GLONASS 7.292115e-5
  // rad/s, BeiDou 7.2921150e-5) and keep their Jacobians; built without, GPS's 7.2921151467e-5.
  const double x_y = kSat.x() * kRx.y() - kSat.y() * kRx.x();
  const Eigen::Matrix<double, 1, 1> b(0.0), d(0.0);
  const Eigen::Vector3d v_rx(1.0, -2.0, 0.5);
  for (auto [sys, omega] : {std::pair{gnss::System::GPS, 7.2921151467e-5}, std::pair{gnss::System::GLONASS, 7.292115e-5},
                            std::pair{gnss::System::BeiDou, 7.2921150e-5}, std::pair{gnss::System::Galileo, 7.2921151467e-5}}) {
    const PseudorangeFactor f(position_key(0), clock_bias_key(0, 0), 0.0, kSat, sys, 3.0);
    EXPECT_EQ(f.earth_rotation_rate_radps(), omega);
    const double* x[] = {kRx.data(), b.data()};
    EXPECT_NEAR(f.unwhitened_error(x)[0], (kSat - kRx).norm() + omega / 299792458.0 * x_y, 1e-7);
    EXPECT_TRUE(jacobians_match(f, {kRx + Eigen::Vector3d(12, -7, 3), Eigen::Matrix<double, 1, 1>(15.0)}, kEcef));
    const DopplerFactor g(position_key(0), velocity_key(0), clock_drift_key(0), 0.0, kSat, kSatVel, sys, 0.1);
    EXPECT_EQ(g.earth_rotation_rate_radps(), omega);
    EXPECT_TRUE(jacobians_match(g, {kRx, v_rx, d}, kEcef));
  }
  EXPECT_EQ(PseudorangeFactor(position_key(0), clock_bias_key(0, 0), 0.0, kSat, 3.0).earth_rotation_rate_radps(),
            7.2921151467e-5);
  EXPECT_EQ(PseudorangeFactor(position_key(0), clock_bias_key(0, 0), 0.0, kSat, 3.0, {}, false).earth_rotation_rate_radps(),
            0.0);
  EXPECT_EQ(DopplerFactor(position_key(0), velocity_key(0), clock_drift_key(0), 0.0, kSat, kSatVel, 0.1)
                .earth_rotation_rate_radps(),
            7.2921151467e-5);
  // GLONASS against GPS: 1.467e-12 rad/s moves this Sagnac term by well under a micrometre.
  const PseudorangeFactor gps(position_key(0), clock_bias_key(0, 0), 0.0, kSat, gnss::System::GPS, 3.0);
  const PseudorangeFactor glo(position_key(0), clock_bias_key(0, 0), 0.0, kSat, gnss::System::GLONASS, 3.0);
  const double* x[] = {kRx.data(), b.data()};
  const double diff = gps.unwhitened_error(x)[0] - glo.unwhitened_error(x)[0];
  EXPECT_NEAR(diff, 1.467e-12 / 299792458.0 * x_y, 1e-8);
  EXPECT_LT(std::fabs(diff), 1e-6);
}

TEST(PaperFactors, DopplerIsTimeDerivativeOfPseudorange) {
  // rr of eq. (6) must be d/dt of range + Sagnac term along straight-line motion of both ends.
  const Eigen::Vector3d v_rx(1.1, -0.6, 0.3);
  const double drift = 2.5;
  auto range = [&](double t) {
    const Eigen::Vector3d ps = kSat + kSatVel * t, pr = kRx + v_rx * t;
    return (ps - pr).norm() + 7.2921151467e-5 / 299792458.0 * (ps.x() * pr.y() - ps.y() * pr.x()) + drift * t;
  };
  // h = 0.05 s: rounding 2.4e7 m * 1e-16 / 0.1 s = 2e-8 m/s; truncation f3 h^2/6 with the third
  // derivative f3 ~ |v|^3/r^2 = 2e-4 m/s^3 gives 1e-7 m/s.
  const double h = 0.05;
  const double numeric = (range(h) - range(-h)) / (2 * h);
  const DopplerFactor f(position_key(0), velocity_key(0), clock_drift_key(0), 0.0, kSat, kSatVel, 0.1);
  const Eigen::Matrix<double, 1, 1> d(drift);
  const double* x[] = {kRx.data(), v_rx.data(), d.data()};
  EXPECT_NEAR(f.unwhitened_error(x)[0], numeric, 1e-6);
}

TEST(PaperFactors, DopplerVelocityModel) {
  // the paper's plain FGO (ref. [16]): Doppler velocity between consecutive positions
  const Eigen::Vector3d p0 = kRx, p1 = kRx + Eigen::Vector3d(1.1, 0.3, -0.2);
  const DopplerVelocityFactor dv(position_key(0), position_key(1), Eigen::Vector3d(1.1, 0.2, -0.3), 0.9,
                                 NoiseModel<3>::isotropic(0.6), RobustKernel::huber(1.0));
  const double* px[] = {p0.data(), p1.data()};
  EXPECT_TRUE(dv.unwhitened_error(px).isApprox((p1 - p0) / 0.9 - Eigen::Vector3d(1.1, 0.2, -0.3)));
  EXPECT_THROW(DopplerVelocityFactor(position_key(0), position_key(1), Eigen::Vector3d(1, 0, 0), 0.0,
                                     NoiseModel<3>::isotropic(0.6)), Error);
}

TEST(PaperFactors, PdrFactorIsTheBetweenFactorOnPositions) {
  // Same error as BetweenFactor<Position> bit for bit, a type of its own in a graph, and the
  // measurement named in the error a non-finite displacement raises.
  const Eigen::Vector3d p0 = kRx, p1 = kRx + Eigen::Vector3d(1.1, 0.3, -0.2), d(1, 0.2, 0);
  const NoiseModel<3> noise = NoiseModel<3>::isotropic(std::sqrt(0.1));
  const PdrFactor pdr(position_key(0), position_key(1), d, noise);
  const BetweenFactor<Position> between(position_key(0), position_key(1), d, noise);
  const double* px[] = {p0.data(), p1.data()};
  EXPECT_EQ(pdr.unwhitened_error(px), between.unwhitened_error(px));
  EXPECT_EQ(pdr.unwhitened_error(px), (p1 - p0) - d);
  EXPECT_EQ(pdr.delta(), d);
  FactorGraph g;
  g.add(pdr);
  g.add(between);
  g.add(between);
  ASSERT_NE(g.factors<PdrFactor>(), nullptr);
  ASSERT_NE(g.factors<BetweenFactor<Position>>(), nullptr);
  EXPECT_EQ(g.factors<PdrFactor>()->alive_count(), 1u);
  EXPECT_EQ(g.factors<BetweenFactor<Position>>()->alive_count(), 2u);
  try {
    PdrFactor(position_key(0), position_key(1), Eigen::Vector3d(NAN, 0, 0), noise);
    ADD_FAILURE() << "a non-finite PDR displacement was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("PDR displacement"), std::string::npos) << e.what();
  }
}

TEST(PaperFactors, MotionModelValues) {
  // CV: moving at exactly the mean velocity gives zero error; SMM: equal velocities give zero.
  const Eigen::Vector3d p0(0, 0, 0), v0(1, 2, 0), v1(3, 2, 0);
  const Eigen::Vector3d p1 = p0 + 0.5 * (v0 + v1) * 2.0;
  const ConstantVelocityFactor cv(position_key(0), position_key(1), velocity_key(0), velocity_key(1), 2.0,
                                  NoiseModel<3>::isotropic(1));
  const double* x[] = {p0.data(), p1.data(), v0.data(), v1.data()};
  EXPECT_LT(cv.unwhitened_error(x).norm(), 1e-15);
  const SmoothnessFactor smm(velocity_key(0), velocity_key(1), 2.0, NoiseModel<3>::isotropic(1));
  const double* y[] = {v0.data(), v1.data()};
  EXPECT_TRUE(smm.unwhitened_error(y).isApprox(Eigen::Vector3d(1, 0, 0)));  // x component, not y (eq. (16) typo)
  EXPECT_THROW(SmoothnessFactor(velocity_key(0), velocity_key(1), 0.0, NoiseModel<3>::isotropic(1)), Error);
  EXPECT_THROW(PseudorangeFactor(position_key(0), clock_bias_key(0, 0), NAN, kSat, 3.0), Error);
  EXPECT_THROW(DopplerFactor(position_key(0), velocity_key(0), clock_drift_key(0), 1.0, kSat, kSatVel, 0.0), Error);
}
