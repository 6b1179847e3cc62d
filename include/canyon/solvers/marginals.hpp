// SPDX-License-Identifier: MIT
#pragma once
/// \file marginals.hpp
/// Marginal covariances of chosen variables at an estimate, from a sparse LDLᵀ factorisation of
/// the information matrix H, without forming H⁻¹.
///
/// The entries of Z = H⁻¹ on the pattern of the factor L are computed by the Takahashi recurrence
/// (Takahashi, Fagan and Chen 1973; Erisman and Tinney 1975), from the last column backwards:
///     Z_ij = −Σ_{k>j, L_kj≠0} L_kj Z_ik   (i > j, L_ij ≠ 0),
///     Z_jj = 1/D_j − Σ_{k>j, L_kj≠0} L_kj Z_kj,
/// which only needs Z on the pattern of L (the rows of a column form a clique of later columns).
/// The cost is Σ_j |L_:j|², linear in the number of epochs for a chain. Every variable's own block
/// lies on that pattern (its block of H is dense), and so does the block of any two variables that
/// share a factor.

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/linear/cholmod_solver.hpp>
#include <canyon/linear/normal_equations.hpp>
#include <canyon/solvers/optimizer_summary.hpp>

namespace canyon {

class Marginals {
 public:
  /// Linearises the graph at `values` and computes the sparse inverse. Throws
  /// IndeterminateSystemError naming the variables when H is singular.
  Marginals(const FactorGraph& graph, const Values& values, Ordering ordering = Ordering::BlockAmd)
      : values_(&values) {
    ne_.bind(graph, values, ordering == Ordering::BlockAmd);
    ne_.assemble(graph, values);
    CholmodSolver solver(CholmodSolver::Mode::Simplicial, ordering);  // LDLᵀ
    solver.analyze(ne_.hessian());
    const auto st = solver.factorize(ne_.hessian());
    if (!st.ok) {
      std::vector<RawKey> keys;
      std::string msg = "canyon::Marginals: the information matrix is singular in ";
      for (std::size_t i = 0; i < st.deficient_columns.size() && i < 12; ++i)
        msg += (i ? ", " : "") + ne_.describe_column(values, st.deficient_columns[i]);
      for (int c : st.deficient_columns) keys.push_back(values.slots()[ne_.layout().col_slot[c]].key);
      throw IndeterminateSystemError(msg, keys);
    }
    takahashi(*solver.factor());
  }

  /// Marginal covariance of one variable.
  template <class V>
  Eigen::Matrix<double, V::dim, V::dim> covariance(Key<V> key) const {
    const std::uint32_t s = values_->checked_slot(key.raw());
    const int c0 = ne_.layout().slot_col[s];
    Eigen::Matrix<double, V::dim, V::dim> C;
    for (int a = 0; a < V::dim; ++a)
      for (int b = 0; b < V::dim; ++b) C(a, b) = entry(c0 + a, c0 + b);
    return C;
  }
  /// Cross-covariance of two variables that share a factor (or whose entries are on the pattern).
  template <class V1, class V2>
  Eigen::Matrix<double, V1::dim, V2::dim> cross_covariance(Key<V1> k1, Key<V2> k2) const {
    const int c1 = ne_.layout().slot_col[values_->checked_slot(k1.raw())];
    const int c2 = ne_.layout().slot_col[values_->checked_slot(k2.raw())];
    Eigen::Matrix<double, V1::dim, V2::dim> C;
    for (int a = 0; a < V1::dim; ++a)
      for (int b = 0; b < V2::dim; ++b) C(a, b) = entry(c1 + a, c2 + b);
    return C;
  }

  /// (H⁻¹)_ij for original columns i, j; throws if the entry is off the factor's pattern.
  double entry(int i, int j) const {
    int pi = pinv_[i], pj = pinv_[j];
    if (pi < pj) std::swap(pi, pj);  // lower triangle: row pi, column pj
    const auto first = Li_.begin() + Lp_[pj], last = Li_.begin() + Lp_[pj + 1];
    const auto it = std::lower_bound(first, last, pi);
    if (it == last || *it != pi)
      throw Error("canyon::Marginals: the covariance between columns " + std::to_string(i) + " and " +
                  std::to_string(j) + " is not on the pattern of the factor (the variables share no factor)");
    return Z_[it - Li_.begin()];
  }

 private:
  void takahashi(const cholmod_factor& L) {
    if (L.is_ll || L.is_super) throw Error("canyon::Marginals: expected a simplicial LDL' factor");
    const int n = static_cast<int>(L.n);
    const int* Lp = static_cast<const int*>(L.p);
    const int* Li = static_cast<const int*>(L.i);
    const int* Lnz = static_cast<const int*>(L.nz);
    const double* Lx = static_cast<const double*>(L.x);
    const int* perm = static_cast<const int*>(L.Perm);
    // Copy into packed, sorted CSC (diagonal first in each column).
    Lp_.assign(n + 1, 0);
    for (int j = 0; j < n; ++j) Lp_[j + 1] = Lp_[j] + Lnz[j];
    Li_.resize(Lp_[n]);
    std::vector<double> lx(Lp_[n]);
    D_.resize(n);
    std::vector<std::pair<int, double>> col;
    for (int j = 0; j < n; ++j) {
      col.clear();
      for (int q = Lp[j]; q < Lp[j] + Lnz[j]; ++q) col.emplace_back(Li[q], Lx[q]);
      std::sort(col.begin(), col.end());
      if (col.empty() || col[0].first != j) throw Error("canyon::Marginals: factor column without diagonal");
      D_[j] = col[0].second;
      for (std::size_t k = 0; k < col.size(); ++k) {
        Li_[Lp_[j] + k] = col[k].first;
        lx[Lp_[j] + k] = col[k].second;
      }
    }
    pinv_.resize(n);
    for (int k = 0; k < n; ++k) pinv_[perm ? perm[k] : k] = k;
    Z_.assign(Lp_[n], 0.0);
    std::vector<double> lrow(n, 0.0), acc(n, 0.0);
    std::vector<int> mark(n, -1);
    for (int j = n - 1; j >= 0; --j) {
      const int b = Lp_[j] + 1, e = Lp_[j + 1];
      for (int q = b; q < e; ++q) {
        mark[Li_[q]] = j;
        lrow[Li_[q]] = lx[q];
        acc[Li_[q]] = 0.0;
      }
      // acc_i = Σ_k L_kj Z_ik over k in the column's rows (i in the rows as well).
      for (int q = b; q < e; ++q) {
        const int k = Li_[q];
        const double lkj = lx[q];
        // diagonal Z_kk contributes to acc_k
        acc[k] += lkj * Z_[Lp_[k]];
        // column k of Z holds Z_ik for i > k
        for (int r = Lp_[k] + 1; r < Lp_[k + 1]; ++r) {
          const int i = Li_[r];
          if (mark[i] != j) continue;
          const double zik = Z_[r];
          acc[i] += lkj * zik;       // term k of Z_ij
          acc[k] += lrow[i] * zik;   // term i of Z_kj (Z_ki = Z_ik)
        }
      }
      double zjj = 1.0 / D_[j];
      for (int q = b; q < e; ++q) {
        const int i = Li_[q];
        Z_[q] = -acc[i];
        zjj -= lx[q] * Z_[q];
      }
      Z_[Lp_[j]] = zjj;
    }
  }

  const Values* values_;
  NormalEquations ne_;
  std::vector<int> Lp_, Li_, pinv_;
  std::vector<double> Z_, D_;
};

}  // namespace canyon
