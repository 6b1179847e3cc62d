// SPDX-License-Identifier: MIT
#pragma once
/// \file noise_model.hpp
/// Gaussian noise models of fixed dimension R. A noise model whitens a residual r into
/// e = W r with W^T W = Σ^{-1} (W is the upper-triangular Cholesky factor of the information
/// matrix), so that the factor's cost is ½‖e‖². Isotropic and diagonal models keep only their
/// diagonal; the whitening of a full model is one small triangular product.

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Core>

#include <canyon/util/error.hpp>

namespace canyon {

enum class NoiseKind : unsigned char { Isotropic, Diagonal, Full };

template <int R>
class NoiseModel {
 public:
  using Vector = Eigen::Matrix<double, R, 1>;
  using Matrix = Eigen::Matrix<double, R, R>;

  /// σ the same in every component (σ > 0, finite).
  static NoiseModel isotropic(double sigma, int dim = R) {
    check_sigma(sigma, 0);
    NoiseModel n(NoiseKind::Isotropic, dim);
    n.inv_sigma_.setConstant(dim, 1.0 / sigma);
    return n;
  }
  /// Independent components with standard deviations `sigmas`.
  static NoiseModel diagonal(const Vector& sigmas) {
    NoiseModel n(NoiseKind::Diagonal, static_cast<int>(sigmas.size()));
    for (Eigen::Index i = 0; i < sigmas.size(); ++i) check_sigma(sigmas[i], static_cast<int>(i));
    n.inv_sigma_ = sigmas.cwiseInverse();
    return n;
  }
  /// Full covariance Σ (symmetric positive definite).
  static NoiseModel covariance(const Matrix& sigma) {
    if (!sigma.allFinite()) throw Error("canyon::NoiseModel: covariance is not finite");
    if (!sigma.isApprox(sigma.transpose(), 1e-9))
      throw Error("canyon::NoiseModel: covariance is not symmetric");
    const Matrix info = sigma.inverse();
    Eigen::LLT<Matrix> llt(info);
    if (llt.info() != Eigen::Success || !info.allFinite())
      throw Error("canyon::NoiseModel: covariance is not positive definite");
    NoiseModel n(NoiseKind::Full, static_cast<int>(sigma.rows()));
    n.sqrt_info_ = llt.matrixU();  // U^T U = Σ^{-1}
    n.inv_sigma_ = n.sqrt_info_.diagonal();
    return n;
  }
  /// Information matrix Λ = Σ^{-1} directly.
  static NoiseModel information(const Matrix& info) {
    if (!info.allFinite()) throw Error("canyon::NoiseModel: information matrix is not finite");
    Eigen::LLT<Matrix> llt(info);
    if (llt.info() != Eigen::Success)
      throw Error("canyon::NoiseModel: information matrix is not positive definite");
    NoiseModel n(NoiseKind::Full, static_cast<int>(info.rows()));
    n.sqrt_info_ = llt.matrixU();
    n.inv_sigma_ = n.sqrt_info_.diagonal();
    return n;
  }

  NoiseKind kind() const noexcept { return kind_; }
  int dim() const noexcept { return static_cast<int>(inv_sigma_.size()); }

  /// e = W r, in place.
  template <class Derived>
  void whiten_in_place(Eigen::MatrixBase<Derived>& r) const {
    if (kind_ == NoiseKind::Full) r = sqrt_info_.template triangularView<Eigen::Upper>() * r;
    else r = inv_sigma_.asDiagonal() * r;
  }
  /// Rows of a Jacobian whitened like the residual: J ← W J.
  template <class Derived>
  void whiten_rows(Eigen::MatrixBase<Derived>& J) const {
    if (kind_ == NoiseKind::Full) J = sqrt_info_.template triangularView<Eigen::Upper>() * J;
    else J = inv_sigma_.asDiagonal() * J;
  }
  Vector whiten(const Vector& r) const {
    Vector e = r;
    whiten_in_place(e);
    return e;
  }
  /// W, the square root of the information matrix.
  Matrix sqrt_information() const {
    if (kind_ == NoiseKind::Full) return sqrt_info_;
    return inv_sigma_.asDiagonal();
  }
  Matrix covariance_matrix() const {
    const Matrix W = sqrt_information();
    return (W.transpose() * W).inverse();
  }

 private:
  NoiseModel(NoiseKind kind, int dim) : kind_(kind) {
    if (R != Eigen::Dynamic && dim != R)
      throw Error("canyon::NoiseModel: dimension " + std::to_string(dim) + " given for a " +
                  std::to_string(R) + "-dimensional residual");
    if constexpr (R == Eigen::Dynamic) sqrt_info_.resize(dim, dim);
  }
  static void check_sigma(double sigma, int component) {
    if (!(sigma > 0.0) || !std::isfinite(sigma))
      throw Error("canyon::NoiseModel: sigma " + std::to_string(sigma) + " of component " +
                  std::to_string(component) + " must be positive and finite");
  }

  NoiseKind kind_ = NoiseKind::Isotropic;
  Vector inv_sigma_;
  Matrix sqrt_info_;
};

}  // namespace canyon
