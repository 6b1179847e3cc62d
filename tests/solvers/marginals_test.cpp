// SPDX-License-Identifier: MIT
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;

// The sparse-inverse covariances equal the blocks of the dense inverse of H.
TEST(Marginals, MatchDenseInverse) {
  std::mt19937 rng(2);
  std::normal_distribution<double> N01;
  FactorGraph g;
  Values v;
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    v.insert(Key<Point3>(i), Eigen::Vector3d(N01(rng), N01(rng), N01(rng)));
    if (i % 7 == 0) g.add(PriorFactor<Point3>(Key<Point3>(i), Eigen::Vector3d::Zero(), NoiseModel<3>::isotropic(2.0)));
    if (i > 0) {
      Eigen::Matrix3d M;
      for (int k = 0; k < 9; ++k) M(k) = N01(rng);
      g.add(BetweenFactor<Point3>(Key<Point3>(i - 1), Key<Point3>(i), Eigen::Vector3d(1, 0, 0),
                                  NoiseModel<3>::covariance(M * M.transpose() + 0.1 * Eigen::Matrix3d::Identity())));
    }
    if (i > 3 && i % 5 == 0)  // loop closures make the pattern less trivial
      g.add(BetweenFactor<Point3>(Key<Point3>(i - 4), Key<Point3>(i), Eigen::Vector3d(4, 0, 0), NoiseModel<3>::isotropic(0.5)));
  }
  NormalEquations ne;
  ne.bind(g, v);
  ne.assemble(g, v);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(ne.n(), ne.n());
  const auto A = ne.hessian();
  for (int j = 0; j < A.n; ++j)
    for (int q = A.colptr[j]; q < A.colptr[j + 1]; ++q) H(A.rowidx[q], j) = H(j, A.rowidx[q]) = A.values[q];
  const Eigen::MatrixXd Hinv = H.inverse();
  for (auto ordering : {Ordering::Amd, Ordering::Natural, Ordering::Metis}) {
    Marginals m(g, v, ordering);
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix3d C = m.covariance(Key<Point3>(i));
      EXPECT_LT((C - Hinv.block<3, 3>(3 * i, 3 * i)).cwiseAbs().maxCoeff(), 1e-9 * Hinv.cwiseAbs().maxCoeff())
          << "variable " << i << " ordering " << to_string(ordering);
      if (i > 0) {
        const Eigen::Matrix3d X = m.cross_covariance(Key<Point3>(i - 1), Key<Point3>(i));
        EXPECT_LT((X - Hinv.block<3, 3>(3 * (i - 1), 3 * i)).cwiseAbs().maxCoeff(), 1e-9 * Hinv.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST(Marginals, SingularInformationNamesVariable) {
  FactorGraph g;
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(0, 0));
  v.insert(Key<Point2>(1), Eigen::Vector2d(1, 0));
  g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1)));
  g.emplace<DistanceFactor>(Key<Point2>(0), Key<Point2>(1), 1.0, 0.1);
  try {
    Marginals m(g, v);
    FAIL();
  } catch (const IndeterminateSystemError& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(1)"), std::string::npos) << e.what();
  }
}
