// SPDX-License-Identifier: MIT
// The evaluation against truth (methods/evaluation.hpp, methods/consistency.hpp) on synthetic
// errors drawn from known Gaussians: the ENU error and its sign, the percentiles, the vertical
// statistics, and the consistency fractions near their theory (and clearly off for a covariance
// that is too small or too large).
#include <canyon/methods/evaluation.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {
using namespace canyon;
using methods::EpochSolution;

const gnss::Geodetic kRef{35.0 * gnss::kPi / 180.0, 137.0 * gnss::kPi / 180.0, 50.0};

/// A truth track of `n` points one second apart, all at kRef (with or without a height).
io::TruthTrack still_truth(int n, bool with_height) {
  io::TruthTrack t;
  for (int i = 0; i < n; ++i) {
    io::TruthPoint p;
    p.time = gnss::GpsTime::from_week_tow(2200, 1000.0 + i);
    p.lat_deg = 35.0, p.lon_deg = 137.0;
    if (with_height) p.height_m = 50.0, p.ecef_m = gnss::geodetic_to_ecef(kRef);
    t.points.push_back(p);
  }
  return t;
}

/// One row `enu_m` off kRef at truth point i, with the ENU covariance `cov` as the method reports it.
EpochSolution row_at(const io::TruthTrack& t, int i, const Eigen::Vector3d& enu_m, const Eigen::Matrix3d& cov) {
  EpochSolution s;
  s.time = t.points[static_cast<std::size_t>(i)].time;
  s.status = methods::SolutionStatus::Ok;
  s.position_ecef_m = gnss::enu_to_ecef(enu_m, gnss::geodetic_to_ecef(kRef));
  s.covariance_enu_m2 = cov;
  s.sigma_h_m = std::sqrt(cov(0, 0) + cov(1, 1));
  return s;
}

/// `n` rows with errors drawn from N(0, cov_true), reporting `cov_reported`.
std::vector<EpochSolution> gaussian_rows(const io::TruthTrack& t, const Eigen::Matrix3d& cov_true,
                                         const Eigen::Matrix3d& cov_reported, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  const Eigen::Matrix3d L = cov_true.llt().matrixL();
  std::vector<EpochSolution> sol;
  for (int i = 0; i < static_cast<int>(t.size()); ++i) sol.push_back(row_at(t, i, L * Eigen::Vector3d(z(rng), z(rng), z(rng)), cov_reported));
  return sol;
}

Eigen::Matrix3d correlated_cov() {  // σ_E 3 m, σ_N 1.5 m, ρ_EN 0.6; σ_U 5 m
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = 9.0, c(1, 1) = 2.25, c(0, 1) = c(1, 0) = 0.6 * 3.0 * 1.5, c(2, 2) = 25.0;
  return c;
}

TEST(Evaluation, EnuErrorIsPositionMinusTruth) {
  const io::TruthTrack t = still_truth(1, true);
  const EpochSolution s = row_at(t, 0, {3.0, -4.0, 2.5}, Eigen::Matrix3d::Identity());
  const Eigen::Vector3d e = methods::enu_error_m(s.position_ecef_m, t.points[0]);
  EXPECT_NEAR(e.x(), 3.0, 1e-6);
  EXPECT_NEAR(e.y(), -4.0, 1e-6);
  EXPECT_NEAR(e.z(), 2.5, 1e-6);
  EXPECT_NEAR(methods::horizontal_error_m(s.position_ecef_m, t.points[0]), 5.0, 1e-6);
  // truth without a height: horizontal error as before, no vertical error
  const io::TruthTrack th = still_truth(1, false);
  const Eigen::Vector3d eh = methods::enu_error_m(s.position_ecef_m, th.points[0]);
  EXPECT_NEAR(std::hypot(eh.x(), eh.y()), 5.0, 1e-6);
  EXPECT_TRUE(std::isnan(eh.z()));
}

TEST(Evaluation, PercentilesAndVerticalStatistics) {
  // horizontal errors 1, 2, ..., 100 m east; vertical +2 m on even rows, -1 m on odd ones
  const io::TruthTrack t = still_truth(100, true);
  std::vector<EpochSolution> sol;
  for (int i = 0; i < 100; ++i) sol.push_back(row_at(t, i, {i + 1.0, 0.0, i % 2 == 0 ? 2.0 : -1.0}, Eigen::Matrix3d::Identity()));
  const methods::ErrorStats s = methods::error_stats(sol, t);
  EXPECT_EQ(s.epochs_solved, 100);
  EXPECT_NEAR(s.p50_m, 50.5, 1e-6);   // between the 50th and 51st of 100 sorted values
  EXPECT_NEAR(s.p95_m, 95.05, 1e-6);  // position 0.95 · 99 = 94.05
  EXPECT_NEAR(s.gsdc_score_m, (50.5 + 95.05) / 2, 1e-6);
  EXPECT_NEAR(s.mean_up_m, 0.5, 1e-6);
  EXPECT_NEAR(s.rmse_up_m, std::sqrt(2.5), 1e-6);
  EXPECT_NEAR(s.max_up_m, 2.0, 1e-6);
  EXPECT_EQ(s.epochs_with_up, 100);
  // without truth heights there is no vertical statistic
  const methods::ErrorStats sh = methods::error_stats(sol, still_truth(100, false));
  EXPECT_TRUE(std::isnan(sh.rmse_up_m));
  EXPECT_TRUE(std::isnan(sh.consistency.within_sigma_up));
  EXPECT_NEAR(sh.p50_m, 50.5, 1e-3);
}

// The paper's "RMSE improvement over FGO": 10 m -> 4 m is 60 %; a worse method is negative; no
// reference (NaN, 0) gives NaN rather than an infinity.
TEST(Evaluation, RmseImprovementOverAReference) {
  EXPECT_DOUBLE_EQ(methods::rmse_improvement_pct(10.0, 4.0), 60.0);
  EXPECT_DOUBLE_EQ(methods::rmse_improvement_pct(4.0, 5.0), -25.0);
  EXPECT_TRUE(std::isnan(methods::rmse_improvement_pct(NAN, 4.0)));
  EXPECT_TRUE(std::isnan(methods::rmse_improvement_pct(0.0, 4.0)));
}

TEST(Evaluation, PercentileEdgeCases) {
  std::vector<double> none, one{4.0}, two{3.0, 1.0};
  EXPECT_TRUE(std::isnan(methods::percentile(none, 0.5)));
  EXPECT_EQ(methods::percentile(one, 0.95), 4.0);
  EXPECT_NEAR(methods::percentile(two, 0.5), 2.0, 1e-12);
  EXPECT_EQ(methods::percentile(two, 1.0), 3.0);
}

TEST(Evaluation, MahalanobisOfTheEnBlock) {
  const Eigen::Matrix3d c = correlated_cov();
  // along an eigenvector of the EN block the distance is the error over that axis' σ
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c.topLeftCorner<2, 2>());
  const Eigen::Vector2d v = es.eigenvectors().col(1) * 2.0 * std::sqrt(es.eigenvalues()(1));
  EXPECT_NEAR(methods::horizontal_mahalanobis2(v, c), 4.0, 1e-9);
  Eigen::Matrix3d singular = Eigen::Matrix3d::Zero();
  singular(0, 0) = 1.0;
  EXPECT_TRUE(std::isnan(methods::horizontal_mahalanobis2({1.0, 0.0}, singular)));
  EXPECT_TRUE(std::isnan(methods::horizontal_mahalanobis2({1.0, 0.0}, Eigen::Matrix3d::Constant(NAN))));
}

// 4000 draws: the binomial σ of a fraction near 0.4 is √(0.4 · 0.6 / 4000) = 0.8 points, so a 3-point
// tolerance fails with probability < 1e-3 for a correct implementation (and the seed is fixed).
constexpr int kDraws = 4000;
constexpr double kTol = 0.03;

TEST(Evaluation, ConsistencyOfAnHonestCovariance) {
  const io::TruthTrack t = still_truth(kDraws, true);
  const methods::ErrorStats s = methods::error_stats(gaussian_rows(t, correlated_cov(), correlated_cov(), 7), t);
  const methods::Consistency& c = s.consistency;
  EXPECT_EQ(c.epochs_horizontal, kDraws);
  EXPECT_EQ(c.epochs_vertical, kDraws);
  EXPECT_NEAR(c.within_1sigma_ellipse, methods::kWithin1SigmaEllipse2d, kTol);
  EXPECT_NEAR(c.within_2sigma_ellipse, methods::kWithin2SigmaEllipse2d, kTol);
  EXPECT_NEAR(c.within_sigma_up, methods::kWithin1Sigma1d, kTol);
  // the DRMS fraction is 63.2 % only for a circular covariance
  Eigen::Matrix3d circ = Eigen::Matrix3d::Identity() * 4.0;
  const methods::ErrorStats sc = methods::error_stats(gaussian_rows(t, circ, circ, 8), t);
  EXPECT_NEAR(sc.consistency.within_sigma_h, methods::kWithinDrmsCircular, kTol);
  EXPECT_NEAR(sc.rmse_m, 2.0 * std::sqrt(2.0), 0.1);  // E[e_h²] = C_EE + C_NN
}

TEST(Evaluation, ConsistencyOfAWrongCovariance) {
  const io::TruthTrack t = still_truth(kDraws, true);
  // reported 2x too small (variance halved): P(χ²₂ ≤ 1/2) = 22.1 %, P(χ²₂ ≤ 2) = 63.2 %
  const Eigen::Matrix3d c = correlated_cov();
  const methods::Consistency small = methods::error_stats(gaussian_rows(t, c, 0.5 * c, 9), t).consistency;
  EXPECT_NEAR(small.within_1sigma_ellipse, 1.0 - std::exp(-0.25), kTol);
  EXPECT_NEAR(small.within_2sigma_ellipse, 1.0 - std::exp(-1.0), kTol);
  EXPECT_LT(small.within_1sigma_ellipse, methods::kWithin1SigmaEllipse2d - 0.1);
  EXPECT_LT(small.within_sigma_up, methods::kWithin1Sigma1d - 0.1);
  // reported 2x too large: P(χ²₂ ≤ 2) = 63.2 %
  const methods::Consistency large = methods::error_stats(gaussian_rows(t, c, 2.0 * c, 10), t).consistency;
  EXPECT_NEAR(large.within_1sigma_ellipse, 1.0 - std::exp(-1.0), kTol);
  EXPECT_GT(large.within_sigma_up, methods::kWithin1Sigma1d + 0.1);
}

TEST(Evaluation, RowsWithoutCovarianceAreLeftOutOfConsistencyOnly) {
  const io::TruthTrack t = still_truth(10, true);
  std::vector<EpochSolution> sol;
  for (int i = 0; i < 10; ++i) sol.push_back(row_at(t, i, {0.9, 0.0, 0.0}, Eigen::Matrix3d::Identity()));
  for (int i = 0; i < 4; ++i) sol[static_cast<std::size_t>(i)].covariance_enu_m2.setConstant(NAN);
  const methods::ErrorStats s = methods::error_stats(sol, t);
  EXPECT_EQ(s.epochs_solved, 10);
  EXPECT_EQ(s.consistency.epochs_horizontal, 6);
  EXPECT_EQ(s.consistency.within_1sigma_ellipse, 1.0);  // d² = 0.81
  EXPECT_EQ(s.consistency.within_sigma_up, 1.0);
}

}  // namespace
