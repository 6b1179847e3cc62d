// SPDX-License-Identifier: MIT
#pragma once
/// \file factor_testing.hpp
/// The one Jacobian harness: checks any canyon factor's analytic (whitened) Jacobians against
/// central differences of its whitened error. Every factor shipped runs through it.

#include <array>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/core/factor.hpp"

namespace canyon::testing {

struct JacobianCheck {
  /// Central-difference step for component k: max(min_step, step_scale · |x_k|).
  double step_scale = 1e-6;
  /// |J_analytic − J_numeric| ≤ abs_tol + rel_tol · max|J_numeric| per block.
  double abs_tol = 1e-7;
  double rel_tol = 1e-6;
  double min_step = 1e-6;
};

/// `x`: one value vector per connected variable (in the factor's order).
template <class F>
::testing::AssertionResult jacobians_match(const F& factor, std::vector<Eigen::VectorXd> x, JacobianCheck cfg = {}) {
  constexpr int N = F::arity;
  constexpr int R = F::residual_dim;
  if (static_cast<int>(x.size()) != N) return ::testing::AssertionFailure() << "need " << N << " value vectors";
  std::array<const double*, N> ptrs;
  for (int i = 0; i < N; ++i) {
    if (x[i].size() != F::var_dims[i]) return ::testing::AssertionFailure() << "value " << i << " has wrong size";
    ptrs[i] = x[i].data();
  }
  typename F::Residual e;
  jacobian_tuple_t<F> J;
  factor.linearize(ptrs.data(), e, J);
  const typename F::Residual e0 = factor.whitened_error(ptrs.data());
  if (!e.isApprox(e0, 1e-12) && (e - e0).norm() > 1e-12)
    return ::testing::AssertionFailure() << "linearize() and whitened_error() disagree: " << e.transpose() << " vs "
                                         << e0.transpose();
  ::testing::AssertionResult result = ::testing::AssertionSuccess();
  bool ok = true;
  std::string report;
  detail::static_for<N>([&](auto I) {
    constexpr int i = static_cast<int>(decltype(I)::value);
    const auto& Ja = std::get<i>(J);
    Eigen::Matrix<double, R, F::template var_dim<i>> Jn;
    for (int k = 0; k < F::template var_dim<i>; ++k) {
      const double h = std::max(cfg.min_step, cfg.step_scale * std::abs(x[i][k]));
      Eigen::VectorXd xp = x[i], xm = x[i];
      xp[k] += h;
      xm[k] -= h;
      auto pp = ptrs, pm = ptrs;
      pp[i] = xp.data();
      pm[i] = xm.data();
      Jn.col(k) = (factor.whitened_error(pp.data()) - factor.whitened_error(pm.data())) / (2.0 * h);
    }
    const double scale = Jn.cwiseAbs().maxCoeff();
    const double err = (Ja - Jn).cwiseAbs().maxCoeff();
    if (!(err <= cfg.abs_tol + cfg.rel_tol * scale)) {
      ok = false;
      report += "\nJacobian of variable " + std::to_string(i) + ": max error " + std::to_string(err) +
                " (scale " + std::to_string(scale) + ")";
      std::ostringstream os;
      os << "\nanalytic:\n" << Ja << "\nnumeric:\n" << Jn;
      report += os.str();
    }
  });
  if (!ok) return ::testing::AssertionFailure() << report;
  return result;
}

}  // namespace canyon::testing
