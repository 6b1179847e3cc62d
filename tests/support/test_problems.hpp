// SPDX-License-Identifier: MIT
#pragma once
// Small engine-level problems shared by the core and solver tests: 2-D points, an analytic range
// factor and its automatic-differentiation twin.

#include <random>
#include <string>

#include <gtest/gtest.h>

#include <canyon/engine.hpp>

namespace canyon::test {

CANYON_VARIABLE(Point2, 2, "2-D point, m");
CANYON_VARIABLE(Point3, 3, "3-D point, m");
CANYON_VARIABLE(Scalar, 1, "scalar");

/// e = ‖p − beacon‖ − range (analytic Jacobian).
class RangeFactor final : public Factor<RangeFactor, 1, Point2> {
 public:
  RangeFactor(Key<Point2> k, Eigen::Vector2d beacon, double range, double sigma, RobustKernel kernel = {})
      : Factor(k, NoiseModel<1>::isotropic(sigma), kernel), beacon_(beacon), range_(range) {
    require_finite(range, "range measurement");
  }
  Residual evaluate_error(const Eigen::Vector2d& p, Eigen::Matrix<double, 1, 2>* H) const {
    const Eigen::Vector2d d = p - beacon_;
    const double r = d.norm();
    if (H) *H = d.transpose() / r;
    return Residual(r - range_);
  }

 private:
  Eigen::Vector2d beacon_;
  double range_;
};

/// The same model through AutoDiffFactor.
class AutoRangeFactor final : public AutoDiffFactor<AutoRangeFactor, 1, Point2> {
 public:
  AutoRangeFactor(Key<Point2> k, Eigen::Vector2d beacon, double range, double sigma)
      : AutoDiffFactor(k, NoiseModel<1>::isotropic(sigma)), beacon_(beacon), range_(range) {}
  template <class T>
  Eigen::Matrix<T, 1, 1> error(const Eigen::Matrix<T, 2, 1>& p) const {
    const T dx = p[0] - T(beacon_[0]), dy = p[1] - T(beacon_[1]);
    return Eigen::Matrix<T, 1, 1>(sqrt(dx * dx + dy * dy) - T(range_));
  }

 private:
  Eigen::Vector2d beacon_;
  double range_;
};

/// A 2-variable nonlinear factor for cross-term tests: e = ‖p2 − p1‖ − d.
class DistanceFactor final : public Factor<DistanceFactor, 1, Point2, Point2> {
 public:
  DistanceFactor(Key<Point2> a, Key<Point2> b, double d, double sigma)
      : Factor(a, b, NoiseModel<1>::isotropic(sigma)), d_(d) {}
  Residual evaluate_error(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, Eigen::Matrix<double, 1, 2>* H1,
                          Eigen::Matrix<double, 1, 2>* H2) const {
    const Eigen::Vector2d v = p2 - p1;
    const double r = v.norm();
    if (H1) *H1 = -v.transpose() / r;
    if (H2) *H2 = v.transpose() / r;
    return Residual(r - d_);
  }

 private:
  double d_;
};

/// Solves `g` with GN and LM on `backend` and checks that IndeterminateSystemError names exactly
/// `key`, and `text` in its message.
inline void expect_indeterminate(const FactorGraph& g, const Values& v, LinearSolverType backend, RawKey key,
                                 const std::string& text) {
  for (auto opt : {OptimizerType::GaussNewton, OptimizerType::LevenbergMarquardt}) {
    OptimizerSettings s;
    s.linear_solver = backend;
    Values w = v;
    try {
      Optimizer(opt, s).optimize(g, w);
      ADD_FAILURE() << "expected IndeterminateSystemError with " << to_string(backend);
    } catch (const IndeterminateSystemError& e) {
      ASSERT_EQ(e.keys().size(), 1u) << e.what();
      EXPECT_EQ(e.keys()[0], key) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
}

inline const std::vector<LinearSolverType>& all_backends() {
  static const std::vector<LinearSolverType> b{LinearSolverType::CholmodAuto, LinearSolverType::CholmodSupernodal, LinearSolverType::CholmodSimplicial,
                                               LinearSolverType::EigenSimplicialLDLT, LinearSolverType::DenseLDLT,
                                               LinearSolverType::BlockCholesky};
  return b;
}

}  // namespace canyon::test
