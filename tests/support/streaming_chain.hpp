// SPDX-License-Identifier: MIT
#pragma once
// A synthetic GNSS/motion chain delivered epoch by epoch, as a phone app feeds a streaming
// smoother: per epoch a Position, Velocity, ClockDrift and one ClockBias per constellation,
// `sats` pseudoranges and Dopplers (Huber kernel, a share of NLOS-like pseudorange outliers) to
// satellites spread over the sky, and to the previous epoch a constant-velocity factor, the
// smoothness-driven motion model (eq. (18)), the clock-bias chain and the drift random walk. Initial values are the truth plus SPP-like noise.
// Used by the smoother tests and benchmarks (the batch solver benchmarks have their own whole-graph
// problem in benchmarks/chain_problem.hpp).

#include <cmath>
#include <random>
#include <vector>

#include <canyon/factors.hpp>

namespace canyon::test {

struct StreamingChainSettings {
  int sats = 20;              ///< per epoch, split over `systems` constellations
  int systems = 2;
  double pr_sigma_m = 3.0;
  double dop_sigma_mps = 0.1;
  double outlier_fraction = 0.1;
  double init_sigma_m = 5.0;  ///< initial position error (SPP-like)
  unsigned seed = 7;
};

struct StreamingEpoch {
  FactorGraph factors;
  Values values;
  Eigen::Vector3d true_position;
};

class StreamingChain {
 public:
  explicit StreamingChain(StreamingChainSettings s = {}) : s_(s), rng_(s.seed) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    origin_ = Eigen::Vector3d(-2418000.0, 5385000.0, 2405000.0);
    up_ = origin_.normalized();
    east_ = Eigen::Vector3d::UnitZ().cross(up_).normalized();
    north_ = up_.cross(east_);
    for (int k = 0; k < s_.sats; ++k) {
      const double az = 2 * M_PI * U(rng_), el = (15.0 + 70.0 * U(rng_)) * M_PI / 180.0;
      dir_.push_back(std::cos(el) * (std::sin(az) * east_ + std::cos(az) * north_) + std::sin(el) * up_);
      std::normal_distribution<double> N01;
      satvel_.push_back(Eigen::Vector3d(N01(rng_), N01(rng_), N01(rng_)).normalized() * 3000.0);
    }
    pos_ = origin_;
    vel_ = 1.3 * east_;
    bias_.assign(s_.systems, 1000.0);
  }

  /// The factors and new variables of the next epoch (t = 0, 1, ...). With `satellites` < 0 all
  /// satellites are seen; 0 gives an epoch with motion factors only.
  StreamingEpoch next(int satellites = -1) {
    std::normal_distribution<double> N01;
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const std::uint64_t t = t_++;
    if (t > 0) {
      vel_ = (vel_ + 0.02 * N01(rng_) * up_.cross(vel_)).normalized() * 1.3;
      pos_ += vel_;
      drift_ += 0.01 * N01(rng_);
      for (double& b : bias_) b += drift_;
    }
    StreamingEpoch e;
    e.true_position = pos_;
    const auto P = position_key(t);
    const auto V = velocity_key(t);
    const auto D = clock_drift_key(t);
    e.values.insert(P, Eigen::Vector3d(pos_ + s_.init_sigma_m * Eigen::Vector3d(N01(rng_), N01(rng_), N01(rng_))));
    e.values.insert(V, Eigen::Vector3d(vel_ + 0.3 * Eigen::Vector3d(N01(rng_), N01(rng_), N01(rng_))));
    e.values.insert(D, Eigen::Matrix<double, 1, 1>(drift_ + 0.2 * N01(rng_)));
    for (int sys = 0; sys < s_.systems; ++sys)
      e.values.insert(clock_bias_key(t, sys), Eigen::Matrix<double, 1, 1>(bias_[sys] + s_.init_sigma_m * N01(rng_)));
    const auto huber = RobustKernel::huber(1.345);
    const int n = satellites < 0 ? s_.sats : std::min(satellites, s_.sats);
    const double w = 7.2921151467e-5 / 299792458.0;
    for (int k = 0; k < n; ++k) {
      const int sys = k % s_.systems;
      const Eigen::Vector3d sat = origin_ + 2.2e7 * dir_[k] + 10.0 * static_cast<double>(t) * satvel_[k].cross(up_).normalized();
      const double sagnac = w * (sat.x() * pos_.y() - sat.y() * pos_.x());
      double rho = (sat - pos_).norm() + sagnac + bias_[sys] + s_.pr_sigma_m * N01(rng_);
      if (U(rng_) < s_.outlier_fraction) rho += 20.0 + 60.0 * U(rng_);
      e.factors.add(PseudorangeFactor(P, clock_bias_key(t, sys), rho, sat, s_.pr_sigma_m, huber));
      const Eigen::Vector3d u = (sat - pos_).normalized();
      const double rate = u.dot(satvel_[k] - vel_) +
                          w * (satvel_[k].x() * pos_.y() + sat.x() * vel_.y() - satvel_[k].y() * pos_.x() - sat.y() * vel_.x()) +
                          drift_ + s_.dop_sigma_mps * N01(rng_);
      e.factors.add(DopplerFactor(P, V, D, rate, sat, satvel_[k], s_.dop_sigma_mps, huber));
    }
    if (t > 0) {
      e.factors.add(ConstantVelocityFactor(position_key(t - 1), P, velocity_key(t - 1), V, 1.0, NoiseModel<3>::isotropic(0.5)));
      e.factors.add(SmoothnessFactor(velocity_key(t - 1), V, 1.0, NoiseModel<3>::isotropic(0.3)));
      for (int sys = 0; sys < s_.systems; ++sys)
        e.factors.add(ClockBiasFactor(clock_bias_key(t - 1, sys), clock_bias_key(t, sys), clock_drift_key(t - 1), D, 1.0, 0.5));
      e.factors.add(BetweenFactor<ClockDrift>(clock_drift_key(t - 1), D, Eigen::Matrix<double, 1, 1>(0.0),
                                              NoiseModel<1>::isotropic(0.05)));
    }
    return e;
  }
  std::uint64_t epochs() const { return t_; }

 private:
  StreamingChainSettings s_;
  std::mt19937 rng_;
  Eigen::Vector3d origin_, up_, east_, north_, pos_, vel_;
  std::vector<Eigen::Vector3d> dir_, satvel_;
  std::vector<double> bias_;
  double drift_ = 2.0;
  std::uint64_t t_ = 0;
};

}  // namespace canyon::test
