// SPDX-License-Identifier: MIT
// The pieces of honest covariances: the a-posteriori variance factor of a graph
// (solvers/variance_factor.hpp) and the time-correlation inflation (methods/detail/covariance_inflation.hpp)
// on problems whose answer is known.
#include <canyon/factors.hpp>
#include <canyon/methods/detail/covariance_inflation.hpp>
#include <canyon/solvers/variance_factor.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {
using namespace canyon;

/// `n` priors of σ `sigma_declared_m` on one position, their means drawn with σ `sigma_true_m`, and the
/// least-squares solution (their mean).
struct PriorProblem {
  FactorGraph graph;
  Values values;
};
PriorProblem prior_problem(int n, double sigma_declared_m, double sigma_true_m, unsigned seed) {
  PriorProblem p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d m(sigma_true_m * z(rng), sigma_true_m * z(rng), sigma_true_m * z(rng));
    p.graph.add(PriorFactor<Position>(position_key(0), m, NoiseModel<3>::isotropic(sigma_declared_m)));
    sum += m;
  }
  p.values.insert(position_key(0), Eigen::Vector3d(sum / n));
  return p;
}

TEST(VarianceFactor, IsOneWhenTheSigmaIsRightAndTheVarianceRatioOtherwise) {
  // 400 priors: 1200 rows, 3 unknowns; σ̂0² ~ χ²(1197)/1197, relative σ √(2/1197) = 4 %
  const PriorProblem right = prior_problem(400, 1.0, 1.0, 3);
  const VarianceFactor v = variance_factor(right.graph, right.values);
  EXPECT_EQ(v.rows, 1200.0);
  EXPECT_EQ(v.unknowns, 3.0);
  EXPECT_NEAR(v.factor(), 1.0, 0.15);
  const PriorProblem wrong = prior_problem(400, 1.0, 2.0, 4);  // σ declared half the true one
  EXPECT_NEAR(variance_factor(wrong.graph, wrong.values).factor(), 4.0, 0.6);
}

TEST(VarianceFactor, NoRedundancyIsNaN) {
  const PriorProblem one = prior_problem(1, 1.0, 1.0, 5);
  EXPECT_TRUE(std::isnan(variance_factor(one.graph, one.values).factor()));
}

TEST(CovarianceInflation, SumOfTheAutocorrelation) {
  using methods::detail::correlated_variance_inflation;
  const std::vector<double> acf{0.5, 0.25, 0.125};
  EXPECT_DOUBLE_EQ(correlated_variance_inflation(1.0, acf), 1.0);           // a snapshot: no pooling
  EXPECT_DOUBLE_EQ(correlated_variance_inflation(2.0, acf), 1.5);           // 1 + 2 (1 − 1/2) 0.5
  EXPECT_DOUBLE_EQ(correlated_variance_inflation(INFINITY, acf), 2.75);     // 1 + 2 Σ ρ_k
  EXPECT_DOUBLE_EQ(correlated_variance_inflation(INFINITY, {}), 1.0);       // white residuals
}

TEST(CovarianceInflation, AutocorrelationOfAr1Residuals) {
  // 12 satellites, 2000 epochs of AR(1) residuals with ρ = 0.8: ρ_1 within 0.03 (σ ≈ 0.005), and
  // the long-run inflation near (1 + ρ)/(1 − ρ) = 9 (the sum stops at the first non-positive lag)
  std::mt19937_64 rng(21);
  std::normal_distribution<double> z;
  const double rho = 0.8;
  std::vector<methods::detail::EpochResiduals> ep(2000);
  std::vector<double> state(12, 0.0);
  for (auto& e : ep)
    for (int s = 0; s < 12; ++s) {
      state[s] = rho * state[s] + std::sqrt(1.0 - rho * rho) * z(rng);
      e.z.emplace_back(s, state[s]);
    }
  const std::vector<double> acf = methods::detail::residual_autocorrelation(ep, 500);
  ASSERT_GE(acf.size(), 5u);
  EXPECT_NEAR(acf[0], rho, 0.03);
  EXPECT_NEAR(acf[4], std::pow(rho, 5), 0.05);
  EXPECT_NEAR(methods::detail::correlated_variance_inflation(INFINITY, acf), 9.0, 2.0);
  // white residuals: the sum stops at once or after a few noise-level lags
  std::vector<methods::detail::EpochResiduals> white(2000);
  for (auto& e : white)
    for (int s = 0; s < 12; ++s) e.z.emplace_back(s, z(rng));
  EXPECT_LT(methods::detail::correlated_variance_inflation(INFINITY, methods::detail::residual_autocorrelation(white, 500)), 1.2);
  // the lags summed stop at max_lag
  EXPECT_EQ(methods::detail::residual_autocorrelation(ep, 3).size(), 3u);
}

}  // namespace
