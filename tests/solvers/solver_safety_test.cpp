// SPDX-License-Identifier: MIT
// Solver safety: the optimiser never writes NaN or infinity into the Values.
// A factor undefined in part of the space is stepped around, a factor that cannot be evaluated
// stops the solve with Termination::NonFinite naming it, and a problem without a minimum stops
// with Termination::Diverged naming the variable that runs away, each with the last finite estimate.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;

namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;

/// e = √x − z: NaN for x < 0.
class SqrtFactor final : public Factor<SqrtFactor, 1, Scalar> {
 public:
  SqrtFactor(Key<Scalar> k, double z) : Factor(k, NoiseModel<1>::isotropic(1.0)), z_(z) {}
  Residual evaluate_error(const Vec1& x, Eigen::Matrix<double, 1, 1>* H) const {
    const double r = std::sqrt(x[0]);
    if (H) (*H)(0, 0) = 0.5 / r;
    return Residual(r - z_);
  }

 private:
  double z_;
};

/// e = x − 1 on the side x ≥ edge, NaN below it (a model that cannot be evaluated there).
class EdgeFactor final : public Factor<EdgeFactor, 1, Scalar> {
 public:
  EdgeFactor(Key<Scalar> k, double edge) : Factor(k, NoiseModel<1>::isotropic(1.0)), edge_(edge) {}
  Residual evaluate_error(const Vec1& x, Eigen::Matrix<double, 1, 1>* H) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (H) (*H)(0, 0) = x[0] >= edge_ ? 1.0 : nan;
    return Residual(x[0] >= edge_ ? x[0] - 1.0 : nan);
  }

 private:
  double edge_;
};

/// A finite residual with a Jacobian left NaN (a factor that forgot to fill it).
class NanJacobianFactor final : public Factor<NanJacobianFactor, 1, Scalar> {
 public:
  explicit NanJacobianFactor(Key<Scalar> k) : Factor(k, NoiseModel<1>::isotropic(1.0)) {}
  Residual evaluate_error(const Vec1& x, Eigen::Matrix<double, 1, 1>* H) const {
    if (H) (*H)(0, 0) = std::numeric_limits<double>::quiet_NaN();
    return Residual(x[0] - 2.0);
  }
};

/// A dynamic factor on two points, NaN where the first point's x coordinate is below 0.
class DynamicEdgeFactor final : public DynamicFactor {
 public:
  explicit DynamicEdgeFactor(KeyList k) : DynamicFactor(std::move(k), 4) {}
  void evaluate_error(const double* const* x, ErrorMap e, JacobianMap* J) const override {
    const bool ok = x[0][0] >= 0.0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < 2; ++i) {
      e[i] = ok ? x[0][i] + 5.0 : nan;
      e[2 + i] = x[1][i];
    }
    if (J) J->setIdentity();
  }
};

/// e = atan(x) − z with z > π/2 outside the model's range: the cost falls for ever as x → ∞.
class AtanFactor final : public Factor<AtanFactor, 1, Scalar> {
 public:
  AtanFactor(Key<Scalar> k, double z, double sigma) : Factor(k, NoiseModel<1>::isotropic(sigma)), z_(z) {}
  Residual evaluate_error(const Vec1& x, Eigen::Matrix<double, 1, 1>* H) const {
    if (H) (*H)(0, 0) = 1.0 / (1.0 + x[0] * x[0]);
    return Residual(std::atan(x[0]) - z_);
  }

 private:
  double z_;
};

bool all_finite(const Values& v) {
  for (std::size_t k = 0; k < v.buffer_size(); ++k)
    if (!std::isfinite(v.data()[k])) return false;
  return true;
}

}  // namespace

// √x − 0.1 from x = 4: the first Gauss-Newton step (−7.6) lands where √x is NaN. LM rejects it,
// raises the damping and reaches the minimum x = 0.01; GN, which cannot shorten its step, stops
// with NonFinite and keeps the start.
TEST(SolverSafety, StepsIntoAnUndefinedRegionAreRejected) {
  FactorGraph g;
  g.emplace<SqrtFactor>(Key<Scalar>(0), 0.1);
  Values v;
  v.insert(Key<Scalar>(0), Vec1(4.0));
  Values lm = v;
  const auto s = optimize_levenberg_marquardt(g, lm);
  EXPECT_TRUE(s.converged()) << s.report();
  EXPECT_GE(s.nonfinite_rejections, 1) << s.report();
  EXPECT_NEAR(lm.get(Key<Scalar>(0))[0], 0.01, 1e-8) << s.report();
  EXPECT_TRUE(all_finite(lm));

  Values gn = v;
  const auto sg = optimize_gauss_newton(g, gn);
  EXPECT_EQ(sg.termination, Termination::NonFinite) << sg.report();
  EXPECT_FALSE(sg.converged());
  EXPECT_EQ(gn.get(Key<Scalar>(0))[0], 4.0);
  EXPECT_NE(sg.message.find("SqrtFactor #0 on Scalar(0) has a non-finite residual"), std::string::npos) << sg.message;
}

// Every step from x = 5 towards the minimum at 1 crosses the edge at 5 where the factor is NaN:
// LM rejects them all and stops with NonFinite and the start, naming the factor.
TEST(SolverSafety, NoStepAvoidsTheNonFiniteRegion) {
  FactorGraph g;
  g.emplace<EdgeFactor>(Key<Scalar>(0), 5.0);
  Values v;
  v.insert(Key<Scalar>(0), Vec1(5.0));
  const auto s = optimize_levenberg_marquardt(g, v);
  EXPECT_EQ(s.termination, Termination::NonFinite) << s.report();
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(v.get(Key<Scalar>(0))[0], 5.0);
  EXPECT_GE(s.nonfinite_rejections, 5);
  EXPECT_NE(s.message.find("EdgeFactor #0 on Scalar(0) has a non-finite residual"), std::string::npos) << s.message;
  EXPECT_NE(s.report().find(s.message), std::string::npos);
}

// A NaN Jacobian (finite residual) at the start: stop at once, keep the start, name the factor
// and the variable of the Jacobian block; the same for a non-finite initial residual, and for a
// dynamic factor (the other store type).
TEST(SolverSafety, NonFiniteAtTheStartIsNamed) {
  for (auto type : {OptimizerType::GaussNewton, OptimizerType::LevenbergMarquardt}) {
    FactorGraph g;
    g.add(PriorFactor<Scalar>(Key<Scalar>(1), Vec1(0.0), NoiseModel<1>::isotropic(1.0)));
    g.emplace<NanJacobianFactor>(Key<Scalar>(0));
    Values v;
    v.insert(Key<Scalar>(0), Vec1(1.0));
    v.insert(Key<Scalar>(1), Vec1(3.0));
    const auto s = Optimizer(type).optimize(g, v);
    EXPECT_EQ(s.termination, Termination::NonFinite) << s.report();
    EXPECT_TRUE(s.iterations.empty());
    EXPECT_EQ(v.get(Key<Scalar>(0))[0], 1.0);
    EXPECT_EQ(v.get(Key<Scalar>(1))[0], 3.0);
    EXPECT_NE(s.message.find("NanJacobianFactor #0 on Scalar(0) has a non-finite Jacobian with respect to Scalar(0)"),
              std::string::npos)
        << s.message;

    FactorGraph g2;
    g2.emplace<EdgeFactor>(Key<Scalar>(0), 5.0);
    Values v2;
    v2.insert(Key<Scalar>(0), Vec1(2.0));
    const auto s2 = Optimizer(type).optimize(g2, v2);
    EXPECT_EQ(s2.termination, Termination::NonFinite);
    EXPECT_EQ(v2.get(Key<Scalar>(0))[0], 2.0);
    EXPECT_NE(s2.message.find("at the initial estimate: factor"), std::string::npos) << s2.message;
    EXPECT_NE(s2.message.find("non-finite residual at Scalar(0) = (2)"), std::string::npos) << s2.message;

    FactorGraph g3;
    g3.add(DynamicEdgeFactor(KeyList().add(Key<Point2>(0)).add(Key<Point2>(1))));
    Values v3;
    v3.insert(Key<Point2>(0), Eigen::Vector2d(-1.0, 0.0));
    v3.insert(Key<Point2>(1), Eigen::Vector2d(1.0, 1.0));
    const auto s3 = Optimizer(type).optimize(g3, v3);
    EXPECT_EQ(s3.termination, Termination::NonFinite);
    EXPECT_NE(s3.message.find("DynamicEdgeFactor #0 on Point2(0), Point2(1) has a non-finite residual"),
              std::string::npos)
        << s3.message;
    EXPECT_TRUE(all_finite(v3));
  }
}

// A dynamic factor whose minimum (x = −5) lies in its NaN region: LM rejects the steps that
// cross the edge and walks up to it with shorter ones; whatever the stopping test, the estimate
// stays finite and on the defined side.
TEST(SolverSafety, DynamicFactorNaNRegionIsApproachedNotEntered) {
  FactorGraph g;
  g.add(DynamicEdgeFactor(KeyList().add(Key<Point2>(0)).add(Key<Point2>(1))));
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(3.0, 1.0));
  v.insert(Key<Point2>(1), Eigen::Vector2d(1.0, 1.0));
  const auto s = optimize_levenberg_marquardt(g, v);
  EXPECT_GE(s.nonfinite_rejections, 1) << s.report();
  EXPECT_TRUE(all_finite(v));
  EXPECT_GE(v.get(Key<Point2>(0))[0], 0.0);
  EXPECT_LT(v.get(Key<Point2>(0))[0], 1.5) << s.report();  // it did move towards the edge
  EXPECT_LT(s.final_cost, s.initial_cost);
}

// atan(x) = 1.6 has no solution (atan < π/2 ≈ 1.5708): every step lowers the cost and the
// Gauss-Newton step grows roughly like x², so GN — and LM when its damping floor does not bound the
// step (min_diagonal ≈ 0) — stops with Diverged before the state leaves the threshold, keeping the
// last estimate and naming the variable. With the default floor (min_diagonal = 1e-6) LM's steps
// stay bounded once H_jj ≪ 1e-6, the decrease stalls and it stops on the cost test, finite.
TEST(SolverSafety, ADivergingProblemStopsWithTheLastGoodEstimate) {
  FactorGraph g;
  g.emplace<AtanFactor>(Key<Scalar>(0), 1.6, 1e-6);
  OptimizerSettings unbounded;
  unbounded.min_diagonal = 1e-300;
  for (auto [type, os] : {std::pair{OptimizerType::GaussNewton, OptimizerSettings{}},
                          std::pair{OptimizerType::LevenbergMarquardt, unbounded}}) {
    Values v;
    v.insert(Key<Scalar>(0), Vec1(10.0));
    const auto s = Optimizer(type, os).optimize(g, v);
    EXPECT_EQ(s.termination, Termination::Diverged) << s.report();
    EXPECT_FALSE(s.converged());
    const double x = v.get(Key<Scalar>(0))[0];
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_GT(x, 1e3) << "it ran away for a while";
    EXPECT_LE(x, 1e15);
    EXPECT_NE(s.message.find("the step would take Scalar(0) component 0 to"), std::string::npos) << s.message;
    // With no threshold the same run ends far out on the (absolute) gradient test, still finite.
    os.divergence_threshold = 0;
    Values w;
    w.insert(Key<Scalar>(0), Vec1(10.0));
    Optimizer(type, os).optimize(g, w);
    EXPECT_TRUE(all_finite(w));
  }
  Values v;
  v.insert(Key<Scalar>(0), Vec1(10.0));
  const auto s = optimize_levenberg_marquardt(g, v);
  EXPECT_NE(s.termination, Termination::Diverged) << s.report();
  EXPECT_TRUE(all_finite(v));
  EXPECT_LT(s.final_cost, s.initial_cost);
}
