// SPDX-License-Identifier: MIT
#pragma once
/// \file marginalization.hpp
/// Marginalising variables out of a factor graph into a LinearPriorFactor on their neighbours.
///
/// The factors that touch the variables M to remove are linearised at `values` (√w-scaled
/// whitened rows, FactorStoreBase::linearize_one) and summed into the dense information of M and
/// their separator S (the other variables of those factors):
///
///     [H_mm H_ms] [δ_m]   [g_m]
///     [H_sm H_ss] [δ_s] + [g_s]  (normal equations H δ = −g)
///
/// Eliminating δ_m leaves the Schur complement H̃ = H_ss − H_sm H_mm⁻¹ H_ms and
/// g̃ = g_s − H_sm H_mm⁻¹ g_m, which a LinearPriorFactor::from_information carries exactly for a
/// linear-Gaussian problem (and to first order otherwise). The caller removes `factors` and the
/// variables M from the graph and adds `prior` (when the separator is not empty): the estimate
/// and covariance of the rest are then those of the full problem.
///
/// The two steps, detail::add_normal_terms (one factor's terms into a dense system) and
/// detail::schur_complement (the elimination), are the one implementation of marginalisation in
/// canyon: FixedLagSmoother (smoothers/detail/front_marginalization.hpp) marginalises the front of
/// its window with them.

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/linear_prior_factor.hpp>
#include <canyon/core/values.hpp>
#include <canyon/linear/dense_kernels.hpp>
#include <canyon/solvers/optimizer_summary.hpp>

namespace canyon {

namespace detail {
/// Adds AᵀA and Aᵀb of one whitened linearised factor (A: R × D column-major, b: R) to the dense
/// normal equations H (symmetric, both triangles) and g, column c of A going to row and column
/// pos[c] (negative: dropped). G (D × D, leading dimension ldg) and gb (D) are scratch.
inline void add_normal_terms(const double* A, const double* b, int R, int D, const int* pos, Eigen::MatrixXd& H,
                             Eigen::VectorXd& g, double* G, int ldg, double* gb) {
  small::normal_terms(A, b, R, D, 1.0, G, ldg, gb);
  for (int j = 0; j < D; ++j) {
    if (pos[j] < 0) continue;
    g[pos[j]] += gb[j];
    for (int i = 0; i <= j; ++i) {
      if (pos[i] < 0) continue;
      const double u = G[static_cast<std::ptrdiff_t>(j) * ldg + i];
      H(pos[i], pos[j]) += u;
      if (i != j) H(pos[j], pos[i]) += u;
    }
  }
}

/// Workspace of schur_complement (kept between calls: no allocation once sizes are reached).
struct SchurWorkspace {
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd W;
  Eigen::VectorXd w;
};

/// Eliminates the first n_m scalars of the normal equations (H, g), H δ = −g:
///     P = H_ss − H_sm H_mm⁻¹ H_ms (symmetrised),   g_P = g_s − H_sm H_mm⁻¹ g_m,
/// through H_mm = L Lᵀ, W = L⁻¹ H_ms, w = L⁻¹ g_m: P = H_ss − Wᵀ W, g_P = g_s − Wᵀ w.
/// Returns false, leaving P and g_P unset, when H_mm is not positive definite or a pivot L_jj² is
/// not above pivot_tolerance × (H_mm)_jj: the eliminated variables are not determined.
inline bool schur_complement(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int n_m, SchurWorkspace& ws,
                             Eigen::MatrixXd& P, Eigen::VectorXd& gP, double pivot_tolerance = 1e-13) {
  const int n_s = static_cast<int>(H.rows()) - n_m;
  ws.llt.compute(H.topLeftCorner(n_m, n_m));
  if (ws.llt.info() != Eigen::Success) return false;
  const auto L = ws.llt.matrixLLT();
  for (int j = 0; j < n_m; ++j)
    if (!(L(j, j) * L(j, j) > pivot_tolerance * H(j, j))) return false;
  ws.W = H.topRightCorner(n_m, n_s);
  ws.llt.matrixL().solveInPlace(ws.W);
  ws.w = g.head(n_m);
  ws.llt.matrixL().solveInPlace(ws.w);
  P = H.bottomRightCorner(n_s, n_s);
  P.noalias() -= ws.W.transpose() * ws.W;
  P = 0.5 * (P + P.transpose());
  gP = g.tail(n_s);
  gP.noalias() -= ws.W.transpose() * ws.w;
  return true;
}
/// H (dim × dim) and g (dim) of the factors `ids` of `graph` linearised at `values`, the columns of
/// variable k starting at column_of(k).
template <class ColumnOf>
void dense_information(const FactorGraph& graph, const Values& values, const std::vector<FactorId>& ids,
                       const ColumnOf& column_of, int dim, Eigen::MatrixXd& H, Eigen::VectorXd& g) {
  H = Eigen::MatrixXd::Zero(dim, dim);
  g = Eigen::VectorXd::Zero(dim);
  std::vector<RawKey> fk;
  std::vector<const double*> x;
  std::vector<int> cols;
  std::vector<double> A, b, G, gb;
  for (const FactorId& f : ids) {
    const FactorStoreBase& st = *graph.stores()[f.store];
    const int n = st.arity_of(f.index), r = st.residual_dim_of(f.index);
    fk.resize(static_cast<std::size_t>(n));
    st.keys_into(f.index, fk.data());
    x.resize(static_cast<std::size_t>(n));
    cols.clear();
    for (int j = 0; j < n; ++j) {
      x[j] = values.data() + values.slots()[values.checked_slot(fk[j])].offset;
      for (int c = 0; c < st.var_dim_of(f.index, j); ++c) cols.push_back(column_of(fk[j]) + c);
    }
    const int width = static_cast<int>(cols.size());
    A.resize(static_cast<std::size_t>(r) * width);
    b.resize(static_cast<std::size_t>(r));
    G.resize(static_cast<std::size_t>(width) * width);
    gb.resize(static_cast<std::size_t>(width));
    st.linearize_one(f.index, x.data(), A.data(), b.data());
    add_normal_terms(A.data(), b.data(), r, width, cols.data(), H, g, G.data(), width, gb.data());
  }
}
}  // namespace detail

struct Marginalization {
  /// The prior on the separator; empty when the marginalised variables touch no other variable.
  std::optional<LinearPriorFactor> prior;
  /// The separator variables, in the prior's order.
  KeyList separator;
  /// The factors that touched the marginalised variables (to be removed with them).
  std::vector<FactorId> factors;
};

/// Marginalises the variables `keys` out of `graph` at `values` (nothing is modified). Throws
/// IndeterminateSystemError naming them when their own factors do not determine them.
inline Marginalization marginalize(const FactorGraph& graph, const Values& values, const std::vector<RawKey>& keys,
                                   double rank_tolerance = 1e-12) {
  Marginalization out;
  // Columns of the dense system: the marginalised variables first, then the separator.
  std::vector<RawKey> vars;
  std::vector<int> offset;
  int dim = 0;
  auto column_of = [&](RawKey k) -> int {
    for (std::size_t v = 0; v < vars.size(); ++v)
      if (vars[v] == k) return offset[v];
    return -1;
  };
  auto add_var = [&](RawKey k) {
    const std::uint32_t s = values.checked_slot(k);
    vars.push_back(k);
    offset.push_back(dim);
    dim += values.slots()[s].dim;
  };
  for (RawKey k : keys) {
    if (column_of(k) >= 0) throw Error("canyon::marginalize: " + key_to_string(k) + " listed twice");
    add_var(k);
  }
  const int dim_m = dim;
  const std::size_t num_m = vars.size();
  auto is_marginalised = [&](RawKey k) {
    return std::find(vars.begin(), vars.begin() + static_cast<std::ptrdiff_t>(num_m), k) !=
           vars.begin() + static_cast<std::ptrdiff_t>(num_m);
  };
  // The factors that touch M, and the separator in order of appearance.
  std::vector<RawKey> fk;
  const auto& stores = graph.stores();
  for (std::uint32_t si = 0; si < stores.size(); ++si) {
    if (!stores[si]) continue;
    const FactorStoreBase& st = *stores[si];
    for (std::size_t i = 0; i < st.capacity(); ++i) {
      if (!st.alive(i)) continue;
      fk.resize(static_cast<std::size_t>(st.arity_of(i)));
      st.keys_into(i, fk.data());
      if (std::none_of(fk.begin(), fk.end(), is_marginalised)) continue;
      out.factors.push_back(FactorId{si, static_cast<std::uint32_t>(i), st.generation(i)});
      for (RawKey k : fk)
        if (column_of(k) < 0) {
          add_var(k);
          out.separator.add_raw(k, values.slots()[values.checked_slot(k)].dim);
        }
    }
  }
  // Dense information of the involved factors.
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  detail::dense_information(graph, values, out.factors, column_of, dim, H, g);
  // Schur complement onto the separator.
  detail::SchurWorkspace ws;
  Eigen::MatrixXd Hs;
  Eigen::VectorXd gs;
  if (!detail::schur_complement(H, g, dim_m, ws, Hs, gs)) {
    std::vector<RawKey> named(vars.begin(), vars.begin() + static_cast<std::ptrdiff_t>(num_m));
    std::string msg = "canyon::marginalize: the factors of ";
    for (std::size_t v = 0; v < named.size() && v < 12; ++v) msg += (v ? ", " : "") + key_to_string(named[v]);
    msg += " do not determine them, so they cannot be marginalised";
    throw IndeterminateSystemError(msg, std::move(named));
  }
  const int dim_s = dim - dim_m;
  if (dim_s == 0) return out;
  Eigen::VectorXd x0(dim_s);
  for (std::size_t v = num_m; v < vars.size(); ++v) {
    const Slot& s = values.slots()[values.checked_slot(vars[v])];
    for (int c = 0; c < s.dim; ++c) x0[offset[v] - dim_m + c] = values.data()[s.offset + c];
  }
  out.prior.emplace(LinearPriorFactor::from_information(out.separator, Hs, gs, x0,
                                                        rank_tolerance));
  return out;
}

}  // namespace canyon
