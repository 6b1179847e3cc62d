// SPDX-License-Identifier: MIT
// Downstream smoke test: a receiver position and clock from four pseudoranges, solved with
// canyon's Levenberg-Marquardt; exits non-zero unless it recovers the truth.
#include <cstdio>

#include <canyon/factors.hpp>

int main() {
  using namespace canyon;
  const Eigen::Vector3d truth(-2418000.0, 5385000.0, 2405000.0);
  const double bias = 42.0;
  const Eigen::Vector3d sats[] = {{-14e6, 10e6, 20e6}, {-5e6, 25e6, 5e6}, {-20e6, 15e6, -2e6}, {3e6, 20e6, 16e6},
                                  {-22e6, 2e6, 14e6}};
  FactorGraph graph;
  Values values;
  values.insert(position_key(0), Eigen::Vector3d(0, 0, 0));
  values.insert(clock_bias_key(0, 0), Eigen::Matrix<double, 1, 1>(0.0));
  for (const auto& s : sats) {
    const double sagnac = PseudorangeFactor::kOmegaEarth_radps / PseudorangeFactor::kSpeedOfLight_mps *
                          (s.x() * truth.y() - s.y() * truth.x());
    graph.add(PseudorangeFactor(position_key(0), clock_bias_key(0, 0), (s - truth).norm() + sagnac + bias, s, 3.0));
  }
  const OptimizerSummary summary = optimize_levenberg_marquardt(graph, values);
  const double err = (values.get(position_key(0)) - truth).norm();
  std::printf("canyon downstream: %zu iterations, position error %.2e m\n", summary.iterations.size(), err);
  return err < 1e-3 ? 0 : 1;
}
