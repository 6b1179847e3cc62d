// SPDX-License-Identifier: MIT
#pragma once
/// \file linear_prior_factor.hpp
/// canyon::LinearPriorFactor: a dense Gaussian prior on a set of variables of any kinds,
///
///     e(x) = R (x − x̄),   cost ½‖R (x − x̄)‖²,
///
/// with x the connected variables stacked in key order, R (m × n, m ≤ n) a square root of the
/// information (RᵀR = Λ) and x̄ the prior mean. It is what marginalising variables out of a
/// linear(ised) Gaussian problem leaves on the variables next to them (the Schur complement,
/// solvers/marginalization.hpp): a fixed-lag smoother adds it when it drops old states, and a user
/// adds it to carry what an earlier batch solve knew into the next one.
///
/// From an information pair (H, g) at a linearisation point x₀ — the quadratic model
/// F(x₀ + δ) ≈ F₀ + gᵀδ + ½δᵀHδ of the normal equations H δ = −g — the factor has
/// R = U (H = UᵀU, Cholesky) and x̄ = x₀ − H⁻¹g, so that ½‖e‖² equals the model up to a constant.
/// A merely positive semi-definite H (some directions not informed) keeps only its informed
/// directions: H = VΛVᵀ, R = Λᵣ^{1/2}Vᵣᵀ over the r eigenvalues above rank_tolerance·λ_max and
/// x̄ = x₀ − VᵣΛᵣ⁻¹Vᵣᵀg, a residual of dimension r < n.

#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <canyon/core/dynamic_factor.hpp>

namespace canyon {

class LinearPriorFactor final : public DynamicFactor {
 public:
  /// e = R (x − mean): R is m × keys.total_dim() (m ≥ 1), mean has keys.total_dim() entries.
  LinearPriorFactor(KeyList keys, Eigen::MatrixXd sqrt_information, Eigen::VectorXd mean, RobustKernel kernel = {})
      : DynamicFactor(keys, check_shape(keys, sqrt_information, mean), kernel),
        R_(std::move(sqrt_information)),
        mean_(std::move(mean)) {}

  /// From the information pair (H, g) of the quadratic model at x₀ (see the file comment).
  /// Throws when H is not symmetric positive semi-definite or informs no direction.
  static LinearPriorFactor from_information(KeyList keys, const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                                            const Eigen::VectorXd& x0, double rank_tolerance = 1e-12,
                                            RobustKernel kernel = {}) {
    const Eigen::Index n = keys.total_dim();
    if (H.rows() != n || H.cols() != n || g.size() != n || x0.size() != n)
      throw Error("canyon::LinearPriorFactor: information of size " + std::to_string(H.rows()) + "x" +
                  std::to_string(H.cols()) + ", gradient " + std::to_string(g.size()) + " and point " +
                  std::to_string(x0.size()) + " given for variables of total dimension " + std::to_string(n));
    require_finite(H, "information matrix of a linear prior");
    require_finite(g, "information vector of a linear prior");
    require_finite(x0, "linearisation point of a linear prior");
    const double scale = H.cwiseAbs().maxCoeff();
    if (!((H - H.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale))
      throw Error("canyon::LinearPriorFactor: the information matrix is not symmetric");
    const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
    const Eigen::LLT<Eigen::MatrixXd> llt(Hs);
    if (llt.info() == Eigen::Success) {
      const Eigen::MatrixXd U = llt.matrixU();
      bool regular = true;  // a pivot tiny against the diagonal: treat H as semi-definite below
      for (Eigen::Index j = 0; j < n; ++j)
        if (!(U(j, j) * U(j, j) > rank_tolerance * Hs(j, j))) regular = false;
      if (regular) return LinearPriorFactor(std::move(keys), U, x0 - llt.solve(g), kernel);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
    if (es.info() != Eigen::Success) throw Error("canyon::LinearPriorFactor: eigen-decomposition of H failed");
    const Eigen::VectorXd& lambda = es.eigenvalues();  // ascending
    const double lmax = lambda[n - 1];
    if (!(lmax > 0.0)) throw Error("canyon::LinearPriorFactor: the information matrix informs no direction");
    if (lambda[0] < -1e-9 * lmax)
      throw Error("canyon::LinearPriorFactor: the information matrix is not positive semi-definite (eigenvalue " +
                  std::to_string(lambda[0]) + ")");
    Eigen::Index first = 0;
    while (lambda[first] <= rank_tolerance * lmax) ++first;
    const Eigen::Index r = n - first;
    const Eigen::MatrixXd V = es.eigenvectors().rightCols(r);
    const Eigen::VectorXd l = lambda.tail(r);
    const Eigen::MatrixXd R = l.cwiseSqrt().asDiagonal() * V.transpose();
    const Eigen::VectorXd mean = x0 - V * (l.cwiseInverse().asDiagonal() * (V.transpose() * g));
    return LinearPriorFactor(std::move(keys), R, mean, kernel);
  }

  void evaluate_error(const double* const* x, ErrorMap e, JacobianMap* J) const override {
    // e = R (x − x̄), accumulated variable by variable (x is not contiguous).
    e.setZero();
    for (int j = 0; j < arity(); ++j) {
      const int o = var_offset(j);
      const auto xj = variable(x, j);
      for (int c = 0; c < var_dim(j); ++c) e.noalias() += R_.col(o + c) * (xj[c] - mean_[o + c]);
    }
    if (J) *J = R_;
  }

  /// R, the square root of the information (residual_dim() × total_dim()).
  const Eigen::MatrixXd& sqrt_information() const noexcept { return R_; }
  /// x̄, the prior mean of the stacked variables.
  const Eigen::VectorXd& mean() const noexcept { return mean_; }

 private:
  static int check_shape(const KeyList& keys, const Eigen::MatrixXd& R, const Eigen::VectorXd& mean) {
    if (R.cols() != keys.total_dim() || mean.size() != keys.total_dim() || R.rows() < 1)
      throw Error("canyon::LinearPriorFactor: square-root information " + std::to_string(R.rows()) + "x" +
                  std::to_string(R.cols()) + " and mean of size " + std::to_string(mean.size()) +
                  " given for variables of total dimension " + std::to_string(keys.total_dim()));
    require_finite(R, "square-root information of a linear prior");
    require_finite(mean, "mean of a linear prior");
    return static_cast<int>(R.rows());
  }

  Eigen::MatrixXd R_;
  Eigen::VectorXd mean_;
};

}  // namespace canyon
