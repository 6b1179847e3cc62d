// SPDX-License-Identifier: MIT
/// \file custom_factor.cpp
/// A factor of your own on a variable of your own, solved with Levenberg-Marquardt: a robot in the
/// plane ranges to three beacons at every pose, and odometry links consecutive poses. The range
/// factor gives its analytic Jacobian; the odometry is core's BetweenFactor. The example checks
/// the Jacobian against central differences, and exits non-zero unless it recovers the path.
///
///     custom_factor            (no arguments)

#include <canyon/engine.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

/// A variable kind is one line: its name, its dimension and what it is (for error messages).
CANYON_VARIABLE(Point2, 2, "robot position in the plane, m");

/// Range from the robot to a beacon at a known position b:
///   e = ‖x − b‖ − r,   ∂e/∂x = (x − b)ᵀ / ‖x − b‖.
class RangeFactor final : public canyon::Factor<RangeFactor, 1, Point2> {
 public:
  RangeFactor(canyon::Key<Point2> x, const Eigen::Vector2d& beacon_m, double range_m, double sigma_m)
      : Factor(x, canyon::NoiseModel<1>::isotropic(sigma_m)), beacon_(beacon_m), range_(range_m) {
    require_finite(beacon_m, "beacon position");
  }
  /// The one function a factor writes: its error at x and, when H is given, ∂e/∂x.
  Residual evaluate_error(const Eigen::Vector2d& x, Eigen::Matrix<double, 1, 2>* H) const {
    const Eigen::Vector2d d = x - beacon_;
    const double rho = d.norm();
    if (H) *H = d.transpose() / rho;
    return Residual(rho - range_);
  }

 private:
  Eigen::Vector2d beacon_;
  double range_;
};

/// Largest difference between RangeFactor's Jacobian and central differences at x.
double jacobian_error(const RangeFactor& f, const Eigen::Vector2d& x) {
  Eigen::Matrix<double, 1, 2> H;
  f.evaluate_error(x, &H);
  double worst = 0.0;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d h = 1e-6 * Eigen::Vector2d::Unit(i);
    const double numeric = (f.evaluate_error(x + h, nullptr)(0) - f.evaluate_error(x - h, nullptr)(0)) / 2e-6;
    worst = std::max(worst, std::fabs(numeric - H(0, i)));
  }
  return worst;
}

int main() {
  using namespace canyon;
  const std::vector<Eigen::Vector2d> beacons = {{0.0, 0.0}, {40.0, 0.0}, {20.0, 30.0}};
  const int poses = 20;
  std::mt19937 rng(1);
  std::normal_distribution<double> range_noise(0.0, 0.1), odo_noise(0.0, 0.05), start_noise(0.0, 3.0);

  FactorGraph graph;
  Values values;
  std::vector<Eigen::Vector2d> truth;
  double worst_jacobian = 0.0;
  for (int t = 0; t < poses; ++t) {
    truth.emplace_back(5.0 + 1.5 * t, 10.0 + 5.0 * std::sin(0.3 * t));  // a wavy path, m
    const Key<Point2> x(t);
    values.insert(x, truth[t] + Eigen::Vector2d(start_noise(rng), start_noise(rng)));  // a poor guess
    for (const Eigen::Vector2d& b : beacons) {
      const RangeFactor f(x, b, (truth[t] - b).norm() + range_noise(rng), 0.1);
      worst_jacobian = std::max(worst_jacobian, jacobian_error(f, values.get(x)));
      graph.add(f);
    }
    if (t > 0) {
      const Eigen::Vector2d odometry = truth[t] - truth[t - 1] + Eigen::Vector2d(odo_noise(rng), odo_noise(rng));
      graph.add(BetweenFactor<Point2>(Key<Point2>(t - 1), x, odometry, NoiseModel<2>::isotropic(0.05)));
    }
  }

  const OptimizerSummary summary = optimize_levenberg_marquardt(graph, values);
  std::printf("%s\n", summary.report().c_str());
  double worst_m = 0.0;
  for (int t = 0; t < poses; ++t) worst_m = std::max(worst_m, (values.get(Key<Point2>(t)) - truth[t]).norm());
  const Marginals marginals(graph, values);
  const Eigen::Matrix2d P = marginals.covariance(Key<Point2>(poses - 1));
  std::printf("Jacobian vs central differences: %.1e; largest position error %.3f m; last pose sigma %.3f m\n",
              worst_jacobian, worst_m, std::sqrt(P.trace()));
  return summary.converged() && worst_jacobian < 1e-6 && worst_m < 0.3 ? 0 : 1;
}
