// SPDX-License-Identifier: MIT
#pragma once
/// \file covariance_inflation.hpp
/// The time-correlation inflation of a smoothed position covariance (MethodConfig::covariance =
/// correlated). The factor graph weighs every epoch's pseudoranges as independent of the last, so
/// where the motion factors pool N epochs the marginal covariance shrinks as 1/N. Urban errors are
/// not independent: an NLOS delay lasts as long as the same building blocks the same satellite. For
/// a stationary sequence with autocorrelation ρ_k the variance of a mean of N samples is the
/// white-noise one times
///     g(N) = 1 + 2 Σ_{k=1}^{N−1} (1 − k/N) ρ_k
/// (the effective sample size of a correlated series; Box, Jenkins and Reinsel, "Time series
/// analysis", §2.1.5). Both are taken from the solved run itself: ρ_k pooled over every satellite's
/// residuals k epochs apart (whitened, robust weights applied), summed up to the first lag where it
/// is no longer positive (Geyer's initial positive sequence, Statistical Science 7, 1992) and at most
/// MethodConfig::covariance_correlation_max_lag_s (the one constant, set on one data set), and per
/// epoch N = tr(P_own) / tr(P), P the marginal position covariance and P_own the covariance of the
/// epoch's own pseudoranges alone (clocks eliminated, the same σ and weights), at least 1; an epoch
/// without a fix of its own pools without bound (all lags). A snapshot solution (N = 1) is not
/// inflated. The residuals are post-fit: an error common to all satellites for long (a height bias)
/// is partly absorbed by the position and not seen, so g is a lower bound of the inflation.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include <canyon/core/values.hpp>
#include <canyon/factors.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/gnss_models.hpp>

namespace canyon::methods::detail {


/// g(N) above from `acf` (acf[k − 1] = ρ_k, positive up to its end); N ≥ 1, infinite: every lag.
inline double correlated_variance_inflation(double n_epochs, const std::vector<double>& acf) {
  double g = 1.0;
  for (std::size_t k = 1; k <= acf.size() && k < n_epochs; ++k)
    g += 2.0 * (std::isfinite(n_epochs) ? 1.0 - k / n_epochs : 1.0) * acf[k - 1];
  return g;
}

/// One epoch's pseudoranges at the solution: the whitened, robustly weighted residuals √w·e/σ and the
/// position information of the epoch alone (clocks eliminated by the Schur complement).
struct EpochResiduals {
  std::vector<std::pair<int, double>> z;  ///< (satellite code, √w·e/σ)
  Eigen::Matrix3d own_information = Eigen::Matrix3d::Zero();
  bool own_fix = false;  ///< own_information is invertible (enough measurements of the epoch)
};

/// The residuals of epoch t's selected pseudoranges on the clocks it has, at `values` (which hold
/// its position and clocks).
inline EpochResiduals epoch_residuals(std::uint64_t t, const std::vector<gnss::PreparedMeasurement>& ms,
                                      const EpochSelection& sel, const ClockSet& clocks, const Values& values,
                                      const MethodConfig& cfg, const RobustKernel& kernel) {
  EpochResiduals r;
  constexpr int K = gnss::kNumSystems;
  Eigen::Matrix<double, 3 + K, 3 + K> H = Eigen::Matrix<double, 3 + K, 3 + K>::Zero();
  const Eigen::Vector3d p = values.get(position_key(t));
  for (std::size_t k : sel.measurements) {
    const gnss::PreparedMeasurement& m = ms[k];
    const int s = clock_index(m.sat.system);
    if (!clocks[s]) continue;
    const double sigma = pseudorange_sigma_m(m, cfg);
    const PseudorangeFactor f(position_key(t), clock_bias_key(t, s), m.corrected_pseudorange_m, m.satellite.position_m,
                              m.sat.system, sigma, kernel);
    const double e = f.error(values)[0] / sigma;
    const double w = kernel.weight(e * e);
    r.z.emplace_back(static_cast<int>(m.sat.system) * 256 + m.sat.prn, std::sqrt(w) * e);
    Eigen::Matrix<double, 1, 3 + K> J = Eigen::Matrix<double, 1, 3 + K>::Zero();
    J.head<3>() = (p - m.satellite.position_m).normalized().transpose();
    J(3 + s) = 1.0;
    H.noalias() += (w / (sigma * sigma)) * J.transpose() * J;
  }
  // eliminate the clocks present (Schur complement of their block)
  Eigen::Matrix3d Hpp = H.topLeftCorner<3, 3>();
  for (int s = 0; s < K; ++s) {
    const double d = H(3 + s, 3 + s);
    if (!(d > 0.0)) continue;
    const Eigen::Vector3d c = H.block<3, 1>(0, 3 + s);
    Hpp -= c * c.transpose() / d;  // clocks are coupled only through the position: one at a time is exact
  }
  r.own_information = Hpp;
  r.own_fix = Hpp.allFinite() && Hpp.determinant() > 1e-12 * std::pow(Hpp.trace(), 3);
  return r;
}

/// The residuals' autocorrelation ρ_1, ρ_2, ... pooled over every satellite (`epochs[t]` empty where
/// the epoch is not solved), up to the first lag where it is not positive (not included), `max_lag`
/// (MethodConfig::covariance_correlation_max_lag_s in epochs) or a quarter of the epochs.
inline std::vector<double> residual_autocorrelation(const std::vector<EpochResiduals>& epochs, int max_lag_epochs) {
  std::map<int, std::vector<std::pair<int, double>>> seq;  // satellite -> (epoch, z)
  for (std::size_t t = 0; t < epochs.size(); ++t)
    for (const auto& [sat, z] : epochs[t].z) seq[sat].emplace_back(static_cast<int>(t), z);
  const int max_lag = std::min<int>(max_lag_epochs, static_cast<int>(epochs.size()) / 4);
  std::vector<double> sxy(max_lag + 1, 0.0), sxx(max_lag + 1, 0.0), syy(max_lag + 1, 0.0);
  for (const auto& [sat, v] : seq)
    for (std::size_t j = 0; j < v.size(); ++j)
      for (std::size_t i = j + 1; i < v.size() && v[i].first - v[j].first <= max_lag; ++i) {
        const int k = v[i].first - v[j].first;
        sxy[k] += v[i].second * v[j].second, sxx[k] += v[j].second * v[j].second, syy[k] += v[i].second * v[i].second;
      }
  std::vector<double> acf;
  for (int k = 1; k <= max_lag; ++k) {
    const double r = sxx[k] > 0.0 && syy[k] > 0.0 ? sxy[k] / std::sqrt(sxx[k] * syy[k]) : 0.0;
    if (!(r > 0.0)) break;
    acf.push_back(r);
  }
  return acf;
}

/// g(N) of an epoch with marginal position covariance `cov_m2` (the raw marginal: only its trace
/// against the epoch's own information matters).
inline double epoch_inflation(const EpochResiduals& e, const Eigen::Matrix3d& cov_m2, const std::vector<double>& acf) {
  if (!e.own_fix) return correlated_variance_inflation(INFINITY, acf);
  const double n = e.own_information.inverse().trace() / cov_m2.trace();
  return correlated_variance_inflation(std::isfinite(n) ? std::max(1.0, n) : INFINITY, acf);
}

}  // namespace canyon::methods::detail
