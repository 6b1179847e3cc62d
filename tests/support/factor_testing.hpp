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

#include <canyon/core/dynamic_factor.hpp>
#include <canyon/core/factor.hpp>

namespace canyon::testing {

struct JacobianCheck {
  /// Central-difference step for component k: max(min_step, step_scale · |x_k|).
  double step_scale = 1e-6;
  /// |J_analytic − J_numeric| ≤ abs_tol + rel_tol · max|J_numeric| per block.
  double abs_tol = 1e-7;
  double rel_tol = 1e-6;
  double min_step = 1e-6;
};

namespace testing_detail {
/// Central differences of whitened(ptrs) (an Eigen::VectorXd of `rows`) in variable i, whose
/// value xi ptrs[i] points at.
template <class Eval, class Ptrs>
Eigen::MatrixXd central_differences(const Eval& whitened, const Ptrs& ptrs, const Eigen::VectorXd& xi, int i, int rows,
                                    const JacobianCheck& cfg) {
  Eigen::MatrixXd Jn(rows, xi.size());
  for (Eigen::Index k = 0; k < xi.size(); ++k) {
    const double h = std::max(cfg.min_step, cfg.step_scale * std::abs(xi[k]));
    Eigen::VectorXd xp = xi, xm = xi;
    xp[k] += h;
    xm[k] -= h;
    auto pp = ptrs, pm = ptrs;
    pp[i] = xp.data();
    pm[i] = xm.data();
    Jn.col(k) = (whitened(pp.data()) - whitened(pm.data())) / (2.0 * h);
  }
  return Jn;
}
/// |Ja − Jn| ≤ abs_tol + rel_tol·max|Jn|; otherwise appends both to `report`.
inline bool block_matches(const Eigen::MatrixXd& Ja, const Eigen::MatrixXd& Jn, int i, const JacobianCheck& cfg,
                          std::string& report) {
  const double scale = Jn.cwiseAbs().maxCoeff();
  const double err = (Ja - Jn).cwiseAbs().maxCoeff();
  if (err <= cfg.abs_tol + cfg.rel_tol * scale) return true;
  report += "\nJacobian of variable " + std::to_string(i) + ": max error " + std::to_string(err) + " (scale " +
            std::to_string(scale) + ")";
  std::ostringstream os;
  os << "\nanalytic:\n" << Ja << "\nnumeric:\n" << Jn;
  report += os.str();
  return false;
}
}  // namespace testing_detail

/// `x`: one value vector per connected variable (in the factor's order).
template <class F, std::enable_if_t<!is_dynamic_factor_v<F>, int> = 0>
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
  auto whitened = [&](const double* const* p) { return Eigen::VectorXd(factor.whitened_error(p)); };
  detail::static_for<N>([&](auto I) {
    constexpr int i = static_cast<int>(decltype(I)::value);
    const Eigen::MatrixXd Jn = testing_detail::central_differences(whitened, ptrs, x[i], i, R, cfg);
    ok = testing_detail::block_matches(std::get<i>(J), Jn, i, cfg, report) && ok;
  });
  if (!ok) return ::testing::AssertionFailure() << report;
  return result;
}

/// The same check for a dynamic factor (core/dynamic_factor.hpp).
inline ::testing::AssertionResult jacobians_match(const DynamicFactor& factor, std::vector<Eigen::VectorXd> x,
                                                  JacobianCheck cfg = {}) {
  const int N = factor.arity(), R = factor.residual_dim(), D = factor.total_dim();
  if (static_cast<int>(x.size()) != N) return ::testing::AssertionFailure() << "need " << N << " value vectors";
  std::vector<const double*> ptrs(N);
  for (int i = 0; i < N; ++i) {
    if (x[i].size() != factor.var_dim(i)) return ::testing::AssertionFailure() << "value " << i << " has wrong size";
    ptrs[i] = x[i].data();
  }
  Eigen::VectorXd e(R), e0(R);
  Eigen::MatrixXd Ja(R, D);
  factor.linearize(ptrs.data(), e.data(), Ja.data());
  factor.whitened_error(ptrs.data(), e0.data());
  if (!e.isApprox(e0, 1e-12) && (e - e0).norm() > 1e-12)
    return ::testing::AssertionFailure() << "linearize() and whitened_error() disagree: " << e.transpose() << " vs "
                                         << e0.transpose();
  bool ok = true;
  std::string report;
  auto whitened = [&](const double* const* p) {
    Eigen::VectorXd w(R);
    factor.whitened_error(p, w.data());
    return w;
  };
  for (int i = 0; i < N; ++i) {
    const Eigen::MatrixXd Jn = testing_detail::central_differences(whitened, ptrs, x[i], i, R, cfg);
    ok = testing_detail::block_matches(Ja.middleCols(factor.var_offset(i), factor.var_dim(i)), Jn, i, cfg, report) && ok;
  }
  if (!ok) return ::testing::AssertionFailure() << report;
  return ::testing::AssertionSuccess();
}

}  // namespace canyon::testing
