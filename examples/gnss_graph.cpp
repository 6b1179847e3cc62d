// SPDX-License-Identifier: MIT
/// \file gnss_graph.cpp
/// A tightly coupled GNSS factor graph written by hand, including only the headers it uses: a
/// pedestrian walks east at 1.2 m/s for two minutes under eight GPS satellites, some of whose
/// pseudoranges arrive 25-60 m late (NLOS reflections). Per epoch: ECEF position, velocity, GPS
/// clock bias and clock drift; a pseudorange factor (eqs. (3)-(4)) and a Doppler factor (eqs.
/// (5)-(7)) per satellite with a Huber kernel (k = 1.345); between epochs the constant-velocity
/// factor (eqs. (14)-(15)) and the receiver clock model. Solved with Levenberg-Marquardt from a
/// start 30 m off, once with the Huber kernel and once without a kernel. Exits non-zero unless both
/// converge and the kernel helps: Huber's influence is bounded (a reflected pseudorange pulls like a
/// residual of k σ = 1.3 m, not 25-60 m), so its track must be closer to the truth than the plain
/// least-squares one, and within 3 m (the bounded pull, amplified by the geometry's DOP of about 2).
///
///     gnss_graph            (no arguments)
///
/// What a file like this costs to compile is one of the figures of docs/benchmarks.md ("Compile
/// cost"): the optimiser with its default linear backend and four factor kinds.

#include <canyon/core/between_factor.hpp>
#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/motion_factors.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
#include <canyon/factors/variables.hpp>
#include <canyon/solvers/optimizer.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

int main() {
  using namespace canyon;
  using Vec1 = Eigen::Matrix<double, 1, 1>;
  const double c = PseudorangeFactor::kSpeedOfLight_mps, w = PseudorangeFactor::kOmegaEarth_radps;
  // The walker: start in Hong Kong (ECEF), east and up from the geodetic normal there.
  const Eigen::Vector3d start(-2418000.0, 5385000.0, 2405000.0);
  const Eigen::Vector3d up = start.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
  const Eigen::Vector3d vel = 1.2 * east;
  // Eight satellites at 20 200 km altitude spread over the sky (elevation >= 20 deg), drifting 3 km/s.
  std::vector<Eigen::Vector3d> sat_pos, sat_vel;
  const Eigen::Vector3d north = up.cross(east);
  for (int s = 0; s < 8; ++s) {
    const double az = 2.0 * 3.141592653589793 * s / 8.0, el = (s % 2 ? 35.0 : 70.0) * 3.141592653589793 / 180.0;
    const Eigen::Vector3d los = std::cos(el) * (std::sin(az) * east + std::cos(az) * north) + std::sin(el) * up;
    sat_pos.push_back(start + 2.02e7 * los);
    sat_vel.push_back(3000.0 * los.cross(up).normalized());
  }
  struct Run {
    bool converged;
    double rmse_m;
  };
  auto solve = [&](const RobustKernel& kernel, const char* name) {
    std::mt19937 rng(7);  // the same measurements for both runs
    std::normal_distribution<double> n01(0.0, 1.0);
    const int epochs = 120;
    const double bias0_m = 1200.0, drift_mps = 0.3;  // receiver clock: c·δt and c·δṫ
    FactorGraph graph;
    Values values;
    std::vector<Eigen::Vector3d> truth;
    int nlos = 0;
    for (int t = 0; t < epochs; ++t) {
      const Eigen::Vector3d p = start + vel * t;
      truth.push_back(p);
      const double bias = bias0_m + drift_mps * t;
      for (int s = 0; s < 8; ++s) {
        const Eigen::Vector3d sp = sat_pos[s] + sat_vel[s] * t;
        const double sagnac = w / c * (sp.x() * p.y() - sp.y() * p.x());
        // satellites 2 and 5 are reflected for the first and the last minute: their ranges arrive late
        const bool reflected = (s == 2 && t < 60) || (s == 5 && t >= 60);
        nlos += reflected;
        const double pr = (sp - p).norm() + sagnac + bias + n01(rng) + (reflected ? 25.0 + 35.0 * (s == 5) : 0.0);
        const Eigen::Vector3d u = (sp - p).normalized();
        const double rate = u.dot(sat_vel[s] - vel) + drift_mps + 0.05 * n01(rng);
        graph.add(PseudorangeFactor(position_key(t), clock_bias_key(t, 0), pr, sp, gnss::System::GPS, 1.0, kernel));
        graph.add(DopplerFactor(position_key(t), velocity_key(t), clock_drift_key(t), rate, sp, sat_vel[s],
                                gnss::System::GPS, 0.05, kernel));
      }
      if (t > 0) {
        graph.add(ConstantVelocityFactor(position_key(t - 1), position_key(t), velocity_key(t - 1), velocity_key(t),
                                         1.0, NoiseModel<3>::isotropic(0.5)));
        graph.add(ClockBiasFactor(clock_bias_key(t - 1, 0), clock_bias_key(t, 0), clock_drift_key(t - 1),
                                  clock_drift_key(t), 1.0, 0.5));
        graph.add(BetweenFactor<ClockDrift>(clock_drift_key(t - 1), clock_drift_key(t), Vec1(0.0),
                                            NoiseModel<1>::isotropic(0.1)));
      }
      values.insert(position_key(t), Eigen::Vector3d(p + Eigen::Vector3d(20.0, -15.0, 16.0)));  // ~30 m off
      values.insert(velocity_key(t), Eigen::Vector3d::Zero());
      values.insert(clock_bias_key(t, 0), Vec1(0.0));
      values.insert(clock_drift_key(t), Vec1(0.0));
    }
    const OptimizerSummary summary = optimize_levenberg_marquardt(graph, values);
    double sum2 = 0.0;
    for (int t = 0; t < epochs; ++t) {
      const Eigen::Vector3d d = values.get(position_key(t)) - truth[t];
      sum2 += (d - d.dot(up) * up).squaredNorm();
    }
    const double rmse = std::sqrt(sum2 / epochs);
    std::printf("gnss_graph, %s: %d epochs, %zu factors (%d NLOS pseudoranges), %zu LM iterations, cost %.6g -> %.6g, "
                "horizontal RMSE %.3f m\n",
                name, epochs, graph.size(), nlos, summary.iterations.size(), summary.initial_cost, summary.final_cost, rmse);
    return Run{summary.converged(), rmse};
  };
  const Run robust = solve(RobustKernel::huber(1.345), "huber 1.345");
  const Run plain = solve(RobustKernel{}, "no kernel");
  return robust.converged && plain.converged && robust.rmse_m < plain.rmse_m && robust.rmse_m < 3.0 ? 0 : 1;
}
