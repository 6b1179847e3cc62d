// SPDX-License-Identifier: MIT
#include <string>

#include <gtest/gtest.h>

#include "factor_testing.hpp"
#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;
using canyon::testing::jacobians_match;

// The test problems' own factors; core's PriorFactor and BetweenFactor are in the typed suite
// (tests/factors/factor_jacobian_test.cpp).
TEST(FactorJacobians, EngineFactors) {
  const RangeFactor range(Key<Point2>(0), Eigen::Vector2d(10, -4), 7.0, 0.5);
  EXPECT_TRUE(jacobians_match(range, {Eigen::Vector2d(1, 2)}));
  const DistanceFactor dist(Key<Point2>(0), Key<Point2>(1), 3.0, 0.1);
  EXPECT_TRUE(jacobians_match(dist, {Eigen::Vector2d(1, 2), Eigen::Vector2d(-3, 4)}));
}

TEST(FactorJacobians, AutoDiffEqualsAnalytic) {
  const RangeFactor analytic(Key<Point2>(0), Eigen::Vector2d(10, -4), 7.0, 0.5);
  const AutoRangeFactor automatic(Key<Point2>(0), Eigen::Vector2d(10, -4), 7.0, 0.5);
  EXPECT_TRUE(jacobians_match(automatic, {Eigen::Vector2d(1, 2)}));
  const Eigen::Vector2d x(1, 2);
  const double* p[] = {x.data()};
  Eigen::Matrix<double, 1, 1> e1, e2;
  jacobian_tuple_t<RangeFactor> J1;
  jacobian_tuple_t<AutoRangeFactor> J2;
  analytic.linearize(p, e1, J1);
  automatic.linearize(p, e2, J2);
  EXPECT_NEAR(e1[0], e2[0], 1e-15);
  EXPECT_TRUE(std::get<0>(J1).isApprox(std::get<0>(J2), 1e-14));
}

// The harness itself must catch a wrong Jacobian.
class WrongJacobianFactor final : public Factor<WrongJacobianFactor, 1, Point2> {
 public:
  explicit WrongJacobianFactor(Key<Point2> k) : Factor(k, NoiseModel<1>::isotropic(1.0)) {}
  Residual evaluate_error(const Eigen::Vector2d& p, Eigen::Matrix<double, 1, 2>* H) const {
    if (H) *H << 2 * p[0], p[1];  // should be 2 p[1] in the second entry
    return Residual(p[0] * p[0] + p[1] * p[1]);
  }
};
TEST(FactorJacobians, HarnessDetectsWrongJacobian) {
  EXPECT_FALSE(jacobians_match(WrongJacobianFactor(Key<Point2>(0)), {Eigen::Vector2d(1, 2)}));
}

TEST(FactorGraph, AddRemoveAndStaleIds) {
  FactorGraph g;
  const auto a = g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1)));
  const auto b = g.emplace<RangeFactor>(Key<Point2>(0), Eigen::Vector2d(1, 1), 2.0, 0.1);
  EXPECT_EQ(g.size(), 2u);
  EXPECT_TRUE(g.contains(a));
  const auto v0 = g.structure_version();
  g.remove(a);
  EXPECT_FALSE(g.contains(a));
  EXPECT_NE(g.structure_version(), v0);
  EXPECT_THROW(g.remove(a), Error);  // stale id
  // The freed place is reused, with a new generation: the old id stays stale.
  const auto c = g.add(PriorFactor<Point2>(Key<Point2>(1), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1)));
  EXPECT_EQ(c.index, a.index);
  EXPECT_FALSE(g.contains(a));
  EXPECT_TRUE(g.contains(c));
  EXPECT_TRUE(g.contains(b));
  EXPECT_EQ(g.factors<RangeFactor>()->alive_count(), 1u);
}

TEST(FactorGraph, BadInputIsCaughtWhereItHappens) {
  EXPECT_THROW(RangeFactor(Key<Point2>(0), Eigen::Vector2d(0, 0), NAN, 1.0), Error);
  EXPECT_THROW(RangeFactor(Key<Point2>(0), Eigen::Vector2d(0, 0), 1.0, 0.0), Error);
  EXPECT_THROW(RangeFactor(Key<Point2>(0), Eigen::Vector2d(0, 0), 1.0, -2.0), Error);
  EXPECT_THROW(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(INFINITY, 0), NoiseModel<2>::isotropic(1)), Error);
  try {
    BetweenFactor<Point2>(Key<Point2>(3), Key<Point2>(3), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1));
    FAIL() << "a factor on the same variable twice must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(3) twice"), std::string::npos) << e.what();
  }
}

// FactorGraph::error against costs worked out by hand: a prior with σ = 2 off by (3, 4) whitens to
// (1.5, 2), ½·6.25 = 3.125; a Huber (k = 1) between factor off by 3 costs ½(2·1·3 − 1) = 2.5.
TEST(FactorGraph, ErrorSumsTheHalfKernelCostsOfEveryFactor) {
  FactorGraph g;
  g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(2.0)));
  g.add(BetweenFactor<Point2>(Key<Point2>(0), Key<Point2>(1), Eigen::Vector2d(1, 0), NoiseModel<2>::isotropic(1.0),
                              RobustKernel::huber(1.0)));
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(3, 4));
  v.insert(Key<Point2>(1), Eigen::Vector2d(4, 7));
  EXPECT_NEAR(g.error(v), 3.125 + 2.5, 1e-12);

  Values missing;
  missing.insert(Key<Point2>(0), Eigen::Vector2d(3, 4));
  try {
    g.error(missing);
    FAIL() << "a missing variable must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(1)"), std::string::npos) << e.what();
  }
}

// The optimiser reports the same objective that error() computes, before and after the solve.
TEST(FactorGraph, ErrorIsTheObjectiveTheOptimiserReports) {
  FactorGraph g;
  Values v;
  for (int i = 0; i < 5; ++i) {
    v.insert(Key<Point2>(i), Eigen::Vector2d(i, 0.3 * i * i));
    g.add(RangeFactor(Key<Point2>(i), Eigen::Vector2d(0, 10), 10.0 + i, 0.5, RobustKernel::cauchy(1.0)));
    if (i > 0)
      g.add(BetweenFactor<Point2>(Key<Point2>(i - 1), Key<Point2>(i), Eigen::Vector2d(1, 0), NoiseModel<2>::isotropic(0.2)));
  }
  g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(0.1)));
  const double before = g.error(v);
  const auto summary = optimize_levenberg_marquardt(g, v);
  EXPECT_NEAR(summary.initial_cost, before, 1e-12 * before);
  EXPECT_NEAR(summary.final_cost, g.error(v), 1e-12 * before);
  EXPECT_LT(g.error(v), before);
}
