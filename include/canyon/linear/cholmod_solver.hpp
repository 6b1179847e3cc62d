// SPDX-License-Identifier: MIT
#pragma once
/// \file cholmod_solver.hpp
/// CHOLMOD backends: supernodal LLᵀ or simplicial LDLᵀ. The symbolic analysis is done once per
/// pattern; factorize() and solve() reuse the factor's storage and CHOLMOD's workspaces
/// (cholmod_solve2), so repeated iterations allocate nothing.

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <cholmod.h>

#include <canyon/linear/linear_solver.hpp>
#include <canyon/linear/make_linear_solver.hpp>

namespace canyon {

class CholmodSolver final : public LinearSolver {
 public:
  enum class Mode { Auto, Supernodal, Simplicial };
  CholmodSolver(Mode mode, Ordering ordering) : mode_(mode) {
    cholmod_start(&c_);
    c_.print = 0;              // canyon reports problems itself
    c_.error_handler = nullptr;
    c_.supernodal = mode == Mode::Auto ? CHOLMOD_AUTO : mode == Mode::Supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    c_.final_ll = 0;  // a simplicial factor stays LDLᵀ (a supernodal one is always LLᵀ)
    c_.nmethods = 1;
    c_.postorder = 1;
    c_.quick_return_if_not_posdef = 0;
    switch (ordering) {
      case Ordering::Amd: c_.method[0].ordering = CHOLMOD_AMD; break;
      case Ordering::Colamd: c_.method[0].ordering = CHOLMOD_COLAMD; break;
      case Ordering::Metis: c_.method[0].ordering = CHOLMOD_METIS; break;
      case Ordering::Nesdis: c_.method[0].ordering = CHOLMOD_NESDIS; break;
      // BlockAmd: the matrix arrives already in fill-reducing order (NormalEquations lays it out),
      // so CHOLMOD factorises it as it is, without permuted copies.
      case Ordering::Natural:
      case Ordering::BlockAmd: c_.method[0].ordering = CHOLMOD_NATURAL; c_.postorder = 0; break;
    }
  }
  ~CholmodSolver() override {
    free_all();
    cholmod_finish(&c_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  const char* name() const override {
    return mode_ == Mode::Auto ? "cholmod" : mode_ == Mode::Supernodal ? "cholmod_supernodal" : "cholmod_simplicial";
  }

  void analyze(const SymmetricCsc& A) override {
    free_all();
    n_ = A.n;
    wrap(A);
    L_ = cholmod_analyze(&A_, &c_);
    if (!L_ || c_.status < CHOLMOD_OK)
      throw Error("canyon: CHOLMOD symbolic analysis failed (status " + std::to_string(c_.status) + ")");
    B_.nrow = n_; B_.ncol = 1; B_.nzmax = n_; B_.d = n_;
    B_.xtype = CHOLMOD_REAL; B_.dtype = CHOLMOD_DOUBLE; B_.z = nullptr;
  }

  FactorizationStatus factorize(const SymmetricCsc& A) override {
    wrap(A);
    FactorizationStatus st;
    cholmod_factorize(&A_, L_, &c_);
    if (c_.status == CHOLMOD_NOT_POSDEF) {
      st.ok = false;
      // L->minor is the first failed column in the permuted order.
      const int* perm = static_cast<const int*>(L_->Perm);
      if (L_->minor < L_->n) st.deficient_columns.push_back(perm ? perm[L_->minor] : static_cast<int>(L_->minor));
      return st;
    }
    if (c_.status < CHOLMOD_OK)
      throw Error("canyon: CHOLMOD numeric factorisation failed (status " + std::to_string(c_.status) + ")");
    check_pivots(A, st);
    return st;
  }

  void solve(const double* b, double* x) override {
    if (!L_->is_super && !L_->is_ll) {
      solve_simplicial_ldlt(b, x);
      return;
    }
    B_.x = const_cast<double*>(b);
    if (!cholmod_solve2(CHOLMOD_A, L_, &B_, nullptr, &X_, nullptr, &Y_, &E_, &c_))
      throw Error("canyon: CHOLMOD solve failed (status " + std::to_string(c_.status) + ")");
    std::memcpy(x, X_->x, sizeof(double) * n_);
  }

  void solve_multiple(const double* B, int ncols, double* X) override {
    cholmod_dense Bm = B_;
    Bm.ncol = ncols; Bm.nzmax = static_cast<size_t>(n_) * ncols;
    Bm.x = const_cast<double*>(B);
    cholmod_dense* Xm = nullptr;
    if (!cholmod_solve2(CHOLMOD_A, L_, &Bm, nullptr, &Xm, nullptr, &Y_, &E_, &c_))
      throw Error("canyon: CHOLMOD solve failed (status " + std::to_string(c_.status) + ")");
    std::memcpy(X, Xm->x, sizeof(double) * n_ * ncols);
    cholmod_free_dense(&Xm, &c_);
  }

  // x = P' L'⁻¹ D⁻¹ L⁻¹ P b on CHOLMOD's simplicial factor, in a workspace kept between calls
  // (cholmod_solve2 reallocates two small workspaces per call in SuiteSparse 5).
  void solve_simplicial_ldlt(const double* b, double* x) {
    const int n = n_;
    work_.resize(n);
    const int* perm = static_cast<const int*>(L_->Perm);
    const int* Lp = static_cast<const int*>(L_->p);
    const int* Li = static_cast<const int*>(L_->i);
    const int* Lnz = static_cast<const int*>(L_->nz);
    const double* Lx = static_cast<const double*>(L_->x);
    double* y = work_.data();
    for (int k = 0; k < n; ++k) y[k] = b[perm ? perm[k] : k];
    for (int j = 0; j < n; ++j) {  // L y = Pb (unit diagonal; the first entry of a column is D_j)
      const double yj = y[j];
      for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) y[Li[q]] -= Lx[q] * yj;
    }
    for (int j = 0; j < n; ++j) y[j] /= Lx[Lp[j]];
    for (int j = n - 1; j >= 0; --j) {  // L' z = y
      double yj = y[j];
      for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) yj -= Lx[q] * y[Li[q]];
      y[j] = yj;
    }
    for (int k = 0; k < n; ++k) x[perm ? perm[k] : k] = y[k];
  }

  long factor_nnz() const override {
    if (!L_) return 0;
    if (L_->is_super) return static_cast<long>(L_->xsize);
    return static_cast<long>(L_->nzmax);
  }

  /// The factor (for marginal covariances).
  const cholmod_factor* factor() const { return L_; }
  cholmod_common* common() { return &c_; }

 private:
  void wrap(const SymmetricCsc& A) {
    std::memset(&A_, 0, sizeof(A_));
    A_.nrow = A.n; A_.ncol = A.n; A_.nzmax = A.nnz();
    A_.p = const_cast<int*>(A.colptr); A_.i = const_cast<int*>(A.rowidx);
    A_.x = const_cast<double*>(A.values);
    A_.stype = 1; A_.itype = CHOLMOD_INT; A_.xtype = CHOLMOD_REAL; A_.dtype = CHOLMOD_DOUBLE;
    A_.sorted = 1; A_.packed = 1;
  }

  // Pivots relative to the diagonal of A: d_j / A_jj, with d_j = L_jj² (LLᵀ) or D_j (LDLᵀ).
  void check_pivots(const SymmetricCsc& A, FactorizationStatus& st) const {
    const int* perm = static_cast<const int*>(L_->Perm);
    const double* Lx = static_cast<const double*>(L_->x);
    auto a_diag = [&](int orig) { return A.values[A.colptr[orig + 1] - 1]; };
    auto test = [&](int j, double d) {
      const int orig = perm ? perm[j] : j;
      const double ajj = a_diag(orig);
      if (!(d > pivot_tolerance * std::fabs(ajj)) || !std::isfinite(d)) st.deficient_columns.push_back(orig);
    };
    if (L_->is_super) {
      const int* super = static_cast<const int*>(L_->super);
      const int* pi = static_cast<const int*>(L_->pi);
      const int* px = static_cast<const int*>(L_->px);
      for (size_t s = 0; s < L_->nsuper; ++s) {
        const int k1 = super[s], k2 = super[s + 1];
        const int nsrow = pi[s + 1] - pi[s];
        for (int j = k1; j < k2; ++j) {
          const double l = Lx[px[s] + (j - k1) + static_cast<long>(j - k1) * nsrow];
          test(j, l * l);
        }
      }
    } else {
      const int* Lp = static_cast<const int*>(L_->p);
      for (size_t j = 0; j < L_->n; ++j) {
        const double d = Lx[Lp[j]];
        test(static_cast<int>(j), L_->is_ll ? d * d : d);
      }
    }
    if (!st.deficient_columns.empty()) st.ok = false;
  }

  void free_all() {
    if (L_) cholmod_free_factor(&L_, &c_);
    if (X_) cholmod_free_dense(&X_, &c_);
    if (Y_) cholmod_free_dense(&Y_, &c_);
    if (E_) cholmod_free_dense(&E_, &c_);
  }

  Mode mode_;
  cholmod_common c_{};
  cholmod_sparse A_{};
  cholmod_dense B_{};
  cholmod_factor* L_ = nullptr;
  cholmod_dense* X_ = nullptr;
  cholmod_dense* Y_ = nullptr;
  cholmod_dense* E_ = nullptr;
  std::vector<double> work_;
};

namespace detail {

inline std::unique_ptr<LinearSolver> make_cholmod_solver(LinearSolverType type, Ordering ordering) {
  const CholmodSolver::Mode mode = type == LinearSolverType::CholmodSupernodal   ? CholmodSolver::Mode::Supernodal
                                   : type == LinearSolverType::CholmodSimplicial ? CholmodSolver::Mode::Simplicial
                                                                                 : CholmodSolver::Mode::Auto;
  return std::make_unique<CholmodSolver>(mode, ordering);
}

/// make_linear_solver's CHOLMOD types, registered in every program that includes this header.
inline const bool kCholmodSolverRegistered =
    register_linear_solver(LinearSolverType::CholmodAuto, &make_cholmod_solver) &&
    register_linear_solver(LinearSolverType::CholmodSupernodal, &make_cholmod_solver) &&
    register_linear_solver(LinearSolverType::CholmodSimplicial, &make_cholmod_solver);

}  // namespace detail

}  // namespace canyon
