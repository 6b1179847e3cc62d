// SPDX-License-Identifier: MIT
#pragma once
/// \file consistency.hpp
/// Whether reported position covariances describe the errors they accompany. For an error x ~ N(0, C)
/// in two dimensions the squared Mahalanobis distance d² = xᵀ C⁻¹ x is χ²(2), so
///     P(d² ≤ 1) = 1 − e^(−1/2) = 39.35 %   (inside the 1-σ ellipse),
///     P(d² ≤ 4) = 1 − e^(−2)   = 86.47 %   (inside the 2-σ ellipse);
/// for a circular C = σ² I, the horizontal error lies within the DRMS √(C_EE + C_NN) = √2 σ with
/// P = 1 − e^(−1) = 63.21 %; a scalar error lies within its 1-σ with P = erf(1/√2) = 68.27 %.
/// Fractions well below these say the covariance is optimistic (too small), above pessimistic.

#include <cmath>

#include <Eigen/Core>

namespace canyon::methods {

inline constexpr double kWithin1SigmaEllipse2d = 0.39346934028736658;  ///< 1 − e^(−1/2)
inline constexpr double kWithin2SigmaEllipse2d = 0.8646647167633873;   ///< 1 − e^(−2)
inline constexpr double kWithinDrmsCircular = 0.63212055882855767;     ///< 1 − e^(−1)
inline constexpr double kWithin1Sigma1d = 0.68268949213708585;         ///< erf(1/√2)

/// d² = [E N] C_EN⁻¹ [E N]ᵀ of a horizontal error under the EN block of an ENU covariance (m²);
/// NaN when the error or the block is not finite or the block is not positive definite.
inline double horizontal_mahalanobis2(const Eigen::Vector2d& en_m, const Eigen::Matrix3d& cov_enu_m2) {
  const double a = cov_enu_m2(0, 0), b = 0.5 * (cov_enu_m2(0, 1) + cov_enu_m2(1, 0)), d = cov_enu_m2(1, 1);
  const double det = a * d - b * b;
  if (!en_m.allFinite() || !(a > 0.0) || !(det > 0.0) || !std::isfinite(det)) return NAN;
  const double e = en_m.x(), n = en_m.y();
  return (d * e * e - 2.0 * b * e * n + a * n * n) / det;
}

/// The fractions of epochs whose errors lie inside what their covariance claims (NaN where no epoch
/// has both an error and a covariance).
struct Consistency {
  double within_1sigma_ellipse = NAN;  ///< d² ≤ 1 of the EN block (39.3 % expected)
  double within_2sigma_ellipse = NAN;  ///< d² ≤ 4 (86.5 % expected)
  double within_sigma_h = NAN;         ///< horizontal error ≤ sigma_h_m (63.2 % for a circular Gaussian)
  double within_sigma_up = NAN;        ///< |U| ≤ √C_UU (68.3 % expected)
  int epochs_horizontal = 0;           ///< epochs in the first three fractions
  int epochs_vertical = 0;             ///< epochs in within_sigma_up
};

/// Counts epochs into a Consistency, one add() per epoch with an error.
class ConsistencyCounter {
 public:
  /// `enu_error_m`: position minus truth (U NaN without a truth height); `cov_enu_m2`, `sigma_h_m`:
  /// what the method reported (EpochSolution). Epochs without a usable covariance are skipped.
  void add(const Eigen::Vector3d& enu_error_m, const Eigen::Matrix3d& cov_enu_m2, double sigma_h_m) {
    const double d2 = horizontal_mahalanobis2(enu_error_m.head<2>(), cov_enu_m2);
    if (std::isfinite(d2) && std::isfinite(sigma_h_m)) {
      ++n_h_;
      in1_ += d2 <= 1.0;
      in2_ += d2 <= 4.0;
      in_h_ += std::hypot(enu_error_m.x(), enu_error_m.y()) <= sigma_h_m;
    }
    const double c_uu = cov_enu_m2(2, 2);
    if (std::isfinite(enu_error_m.z()) && std::isfinite(c_uu) && c_uu > 0.0) {
      ++n_u_;
      in_u_ += std::fabs(enu_error_m.z()) <= std::sqrt(c_uu);
    }
  }
  Consistency result() const {
    Consistency c;
    c.epochs_horizontal = n_h_;
    c.epochs_vertical = n_u_;
    if (n_h_ > 0) {
      c.within_1sigma_ellipse = static_cast<double>(in1_) / n_h_;
      c.within_2sigma_ellipse = static_cast<double>(in2_) / n_h_;
      c.within_sigma_h = static_cast<double>(in_h_) / n_h_;
    }
    if (n_u_ > 0) c.within_sigma_up = static_cast<double>(in_u_) / n_u_;
    return c;
  }

 private:
  int n_h_ = 0, in1_ = 0, in2_ = 0, in_h_ = 0, n_u_ = 0, in_u_ = 0;
};

}  // namespace canyon::methods
