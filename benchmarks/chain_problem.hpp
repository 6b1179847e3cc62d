// SPDX-License-Identifier: MIT
#pragma once
// The synthetic GNSS-like chain problem of the solver benchmarks: a pedestrian walking for N
// epochs at 1 Hz, per epoch a 9-dimensional state (position, velocity, two clock biases, clock
// drift), 20 pseudoranges and 20 Dopplers (Huber kernel) to satellites spread over the sky, and
// between epochs a constant-velocity factor, two clock-bias factors and a drift random walk.
// Built from canyon's paper factors so that the benchmark measures what the methods run.

#include <cmath>
#include <random>
#include <vector>

#include <canyon/factors.hpp>

namespace canyon::bench {

struct ChainProblem {
  FactorGraph graph;
  Values initial;
  int epochs = 0;
};

struct ChainSettings {
  int sats_per_system = 10;
  double pr_sigma_m = 3.0;
  double dop_sigma_mps = 0.1;
  double outlier_fraction = 0.1;  // NLOS-like pseudorange errors of 20-80 m
  double huber_k = 1.345;
  unsigned seed = 42;
};

inline ChainProblem make_chain_problem(int epochs, ChainSettings s = {}) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  ChainProblem p;
  p.epochs = epochs;
  const Eigen::Vector3d origin(-2418000.0, 5385000.0, 2405000.0);  // Hong Kong
  const Eigen::Vector3d up = origin.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
  const Eigen::Vector3d north = up.cross(east);
  const int nsat = 2 * s.sats_per_system;
  std::vector<Eigen::Vector3d> sat_dir(nsat), sat_vel(nsat);
  for (int k = 0; k < nsat; ++k) {
    const double az = 2 * M_PI * U(rng), el = (15.0 + 70.0 * U(rng)) * M_PI / 180.0;
    sat_dir[k] = std::cos(el) * (std::sin(az) * east + std::cos(az) * north) + std::sin(el) * up;
    sat_vel[k] = Eigen::Vector3d(N01(rng), N01(rng), N01(rng)).normalized() * 3000.0;
  }
  const auto huber = RobustKernel::huber(s.huber_k);
  const auto cv_noise = NoiseModel<3>::isotropic(0.5);
  Eigen::Vector3d pos = origin, vel = 1.3 * east;
  double bias[2] = {1000.0, 1200.0}, drift = 2.0;
  for (int t = 0; t < epochs; ++t) {
    if (t > 0) {
      const double turn = 0.02 * N01(rng);
      vel = (vel + turn * up.cross(vel)).normalized() * 1.3;
      pos += vel;
      drift += 0.01 * N01(rng);
      bias[0] += drift;
      bias[1] += drift;
    }
    const auto P = position_key(t);
    const auto V = velocity_key(t);
    const auto D = clock_drift_key(t);
    p.initial.insert(P, Eigen::Vector3d(pos + 5.0 * Eigen::Vector3d(N01(rng), N01(rng), N01(rng))));
    p.initial.insert(V, Eigen::Vector3d(vel + 0.3 * Eigen::Vector3d(N01(rng), N01(rng), N01(rng))));
    p.initial.insert(D, Eigen::Matrix<double, 1, 1>(drift + 0.2 * N01(rng)));
    for (int sys = 0; sys < 2; ++sys)
      p.initial.insert(clock_bias_key(t, sys), Eigen::Matrix<double, 1, 1>(bias[sys] + 5.0 * N01(rng)));
    for (int k = 0; k < nsat; ++k) {
      const int sys = k / s.sats_per_system;
      const Eigen::Vector3d sat = pos + 2.2e7 * sat_dir[k] + 10.0 * t * sat_vel[k].cross(up).normalized();
      const double sagnac = 7.2921151467e-5 / 299792458.0 * (sat.x() * pos.y() - sat.y() * pos.x());
      double rho = (sat - pos).norm() + sagnac + bias[sys] + s.pr_sigma_m * N01(rng);
      if (U(rng) < s.outlier_fraction) rho += 20.0 + 60.0 * U(rng);
      p.graph.add(PseudorangeFactor(P, clock_bias_key(t, sys), rho, sat, s.pr_sigma_m, huber));
      const Eigen::Vector3d e = (sat - pos).normalized();
      const double w = 7.2921151467e-5 / 299792458.0;
      const double rate = e.dot(sat_vel[k] - vel) +
                          w * (sat_vel[k].x() * pos.y() + sat.x() * vel.y() - sat_vel[k].y() * pos.x() - sat.y() * vel.x()) +
                          drift + s.dop_sigma_mps * N01(rng);
      p.graph.add(DopplerFactor(P, V, D, rate, sat, sat_vel[k], s.dop_sigma_mps, huber));
    }
    if (t > 0) {
      p.graph.add(ConstantVelocityFactor(position_key(t - 1), P, velocity_key(t - 1), V, 1.0, cv_noise));
      for (int sys = 0; sys < 2; ++sys)
        p.graph.add(ClockBiasFactor(clock_bias_key(t - 1, sys), clock_bias_key(t, sys), clock_drift_key(t - 1), D, 1.0, 0.5));
      p.graph.add(BetweenFactor<ClockDrift>(clock_drift_key(t - 1), D, Eigen::Matrix<double, 1, 1>(0.0),
                                            NoiseModel<1>::isotropic(0.05)));
    }
  }
  return p;
}

}  // namespace canyon::bench
