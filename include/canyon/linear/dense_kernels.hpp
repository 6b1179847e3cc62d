// SPDX-License-Identifier: MIT
#pragma once
/// \file dense_kernels.hpp
/// Dense kernels on small column-major blocks (a few to 64 scalars wide): the products, triangular
/// solves, Gram updates and Cholesky factorisation of the incremental smoother's elimination tree
/// (smoothers/detail/elimination_tree.hpp) and the normal-equation terms of one factor that the
/// tree's assembly and the marginalisation (solvers/marginalization.hpp) share. Plain loops: at
/// these sizes they beat the dispatch and blocking of Eigen's dynamic-size products and solves.
/// Every pointer argument is column-major with the stated leading dimension; nothing allocates.

#include <cmath>
#include <cstddef>

namespace canyon {

namespace detail {
/// Small dense kernels (a smoother node is ≤ 64 scalars wide, typically 5-9).
namespace small {
/// C (m × n, leading dimension ldc) −= A (m × p) · B (p × n).
inline void sub_ab(double* C, int ldc, const double* A, int lda, const double* B, int ldb, int m, int p, int n) {
  for (int j = 0; j < n; ++j) {
    double* c = C + static_cast<std::ptrdiff_t>(j) * ldc;
    for (int q = 0; q < p; ++q) {
      const double b = B[q + static_cast<std::ptrdiff_t>(j) * ldb];
      const double* a = A + static_cast<std::ptrdiff_t>(q) * lda;
      for (int i = 0; i < m; ++i) c[i] -= a[i] * b;
    }
  }
}
/// X (d × n) ← L⁻¹ X for lower-triangular L (d × d) whose reciprocal pivots 1/L_ii are inv (d).
/// (The reciprocals are kept with L: a division per pivot in the chain of dependent steps cost
/// more than the rest of a back-substitution step.)
inline void solve_lower(const double* L, const double* inv, int d, double* X, int n) {
  for (int j = 0; j < n; ++j) {
    double* x = X + static_cast<std::ptrdiff_t>(j) * d;
    for (int i = 0; i < d; ++i) {
      const double* l = L + static_cast<std::ptrdiff_t>(i) * d;
      const double xi = x[i] * inv[i];
      x[i] = xi;
      for (int r = i + 1; r < d; ++r) x[r] -= l[r] * xi;
    }
  }
}
/// x (d) ← L⁻ᵀ x for lower-triangular L (d × d) with reciprocal pivots inv (d).
inline void solve_lower_transposed(const double* L, const double* inv, int d, double* x) {
  for (int i = d; i-- > 0;) {
    const double* l = L + static_cast<std::ptrdiff_t>(i) * d;
    double s = x[i];
    for (int r = i + 1; r < d; ++r) s -= l[r] * x[r];
    x[i] = s * inv[i];
  }
}
/// One factor's normal-equation terms: the upper triangle of G (D × D, column-major, leading
/// dimension ldg) = sign · AᵀA and gb (D) = sign · Aᵀb, for A (R × D, column-major) and b (R).
inline void normal_terms(const double* A, const double* b, int R, int D, double sign, double* G, int ldg, double* gb) {
  for (int j = 0; j < D; ++j) {
    const double* aj = A + static_cast<std::ptrdiff_t>(j) * R;
    double s = 0.0;
    for (int r = 0; r < R; ++r) s += aj[r] * b[r];
    gb[j] = sign * s;
    for (int i = 0; i <= j; ++i) {
      const double* ai = A + static_cast<std::ptrdiff_t>(i) * R;
      double t = 0.0;
      for (int r = 0; r < R; ++r) t += ai[r] * aj[r];
      G[static_cast<std::ptrdiff_t>(j) * ldg + i] = sign * t;
    }
  }
}
/// Lower triangle of S (n × n) −= Xᵀ X, and r (n) −= Xᵀ y, for X (d × n).
inline void sub_gram(double* S, double* r, const double* X, const double* y, int d, int n) {
  for (int c = 0; c < n; ++c) {
    const double* xc = X + static_cast<std::ptrdiff_t>(c) * d;
    double t = 0.0;
    for (int i = 0; i < d; ++i) t += xc[i] * y[i];
    r[c] -= t;
    for (int q = c; q < n; ++q) {
      const double* xq = X + static_cast<std::ptrdiff_t>(q) * d;
      double u = 0.0;
      for (int i = 0; i < d; ++i) u += xq[i] * xc[i];
      S[q + static_cast<std::ptrdiff_t>(c) * n] -= u;
    }
  }
}
/// In-place Cholesky of the lower triangle of S (n × n): S = L Lᵀ, the strict upper part set to 0.
/// Returns the first column whose pivot is not positive (or not finite), or −1.
inline int cholesky(double* S, int n) {
  for (int j = 0; j < n; ++j) {
    double* sj = S + static_cast<std::ptrdiff_t>(j) * n;
    for (int q = 0; q < j; ++q) {
      const double* sq = S + static_cast<std::ptrdiff_t>(q) * n;
      const double l = sq[j];
      for (int i = j; i < n; ++i) sj[i] -= sq[i] * l;
    }
    const double p = sj[j];
    if (!(p > 0.0) || !std::isfinite(p)) return j;
    const double piv = std::sqrt(p);
    sj[j] = piv;
    for (int i = j + 1; i < n; ++i) sj[i] /= piv;
    for (int i = 0; i < j; ++i) sj[i] = 0.0;
  }
  return -1;
}
}  // namespace small
}  // namespace detail

}  // namespace canyon
