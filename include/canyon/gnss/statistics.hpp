// SPDX-License-Identifier: MIT
#pragma once
/// \file statistics.hpp
/// Quantiles of the normal and chi-square distributions for the SPP solver's global test.

#include <cmath>
#include <limits>

namespace canyon::gnss {

namespace detail {

/// Standard normal quantile (Acklam's rational approximation, |rel. error| < 1.2e-9).
inline double normal_quantile(double p) noexcept {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double pl = 0.02425;
  if (p < pl) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - pl) return -normal_quantile(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace detail

/// Upper quantile chi2_{dof}(1 - alpha) by the Wilson-Hilferty cube approximation; at alpha = 1e-3
/// it is 3.0 % above the exact value at dof 1 (11.16 vs 10.83), 1.4 % at dof 4, 0.6 % at dof 10.
inline double chi2_quantile(int dof, double alpha) noexcept {
  if (dof <= 0) return std::numeric_limits<double>::quiet_NaN();
  const double k = dof, z = detail::normal_quantile(1.0 - alpha);
  const double h = 2.0 / (9.0 * k);
  const double t = 1.0 - h + z * std::sqrt(h);
  return k * t * t * t;
}

}  // namespace canyon::gnss
