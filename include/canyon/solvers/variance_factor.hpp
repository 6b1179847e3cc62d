// SPDX-License-Identifier: MIT
#pragma once
/// \file variance_factor.hpp
/// The a-posteriori variance factor (variance of unit weight) of a solved least-squares graph:
///     σ̂0² = Σ_i w_i s_i / (m − n),
/// s_i = ‖W_i e_i‖² the squared whitened residual of factor i at the solution, w_i = ρ'(s_i) its robust
/// weight (robust_kernel.hpp; 1 without a kernel), m = Σ_i m_i the residual rows and n the unknowns.
/// Without kernels this is the textbook vᵀPv / (m − n) (Koch, "Parameter estimation and hypothesis
/// testing in linear models", 1999, §3.2.5): E[σ̂0²] = 1 when the factors' σ describe their errors,
/// and the marginal covariance H⁻¹ scaled by σ̂0² is the covariance the residuals support. With a
/// kernel the residuals enter as they do in the information matrix H of the marginals (weighted by
/// w_i: an M-estimator's scale estimate, Huber 1981 §7.8), while every row counts in the redundancy.

#include <algorithm>
#include <cmath>
#include <vector>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>

namespace canyon {

struct VarianceFactor {
  double weighted_chi2 = 0.0;  ///< Σ w_i s_i
  double rows = 0.0;           ///< m
  double unknowns = 0.0;       ///< n
  double redundancy() const noexcept { return rows - unknowns; }
  /// σ̂0²; NaN without redundancy.
  double factor() const noexcept { return redundancy() > 0.0 ? weighted_chi2 / redundancy() : NAN; }
};

/// Calls visit(store, i, keys, w·s, m_i) for every alive factor of `graph` at `values` (store: its
/// FactorStoreBase, i its index there, keys its arity_of(i) keys; w·s as above). Reuses its buffers.
template <class Visit>
void for_each_weighted_residual(const FactorGraph& graph, const Values& values, Visit&& visit) {
  std::vector<RawKey> keys;
  std::vector<const double*> x;
  std::vector<double> A, b;
  for (const auto& store : graph.stores()) {
    if (!store) continue;
    for (std::size_t i = 0; i < store->capacity(); ++i) {
      if (!store->alive(i)) continue;
      const int arity = store->arity_of(i), rows = store->residual_dim_of(i);
      int cols = 0;
      for (int j = 0; j < arity; ++j) cols += store->var_dim_of(i, j);
      keys.resize(static_cast<std::size_t>(arity));
      x.resize(static_cast<std::size_t>(arity));
      A.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(std::max(cols, 1)));
      b.resize(static_cast<std::size_t>(rows));
      store->keys_into(i, keys.data());
      for (int j = 0; j < arity; ++j) x[j] = values.data() + values.slots()[values.checked_slot(keys[j])].offset;
      store->linearize_one(i, x.data(), A.data(), b.data());  // b = √w · W e
      double ws = 0.0;
      for (double v : b) ws += v * v;
      visit(*store, i, keys.data(), ws, rows);
    }
  }
}

/// The variance factor of `graph` at `values` (normally the solution), over every factor; the unknowns
/// are every variable in `values` (Values::dim()).
inline VarianceFactor variance_factor(const FactorGraph& graph, const Values& values) {
  VarianceFactor v;
  for_each_weighted_residual(graph, values, [&](const FactorStoreBase&, std::size_t, const RawKey*, double ws, int rows) {
    v.weighted_chi2 += ws;
    v.rows += rows;
  });
  v.unknowns = static_cast<double>(values.dim());
  return v;
}

}  // namespace canyon
