// SPDX-License-Identifier: MIT
#pragma once
/// \file eigen_solver.hpp
/// Eigen backends: Eigen::SimplicialLDLT on the CSC upper triangle (mapped, not copied) and a
/// dense pivoting LDLT for tiny problems and as a reference.

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <canyon/linear/linear_solver.hpp>
#include <canyon/linear/make_linear_solver.hpp>

namespace canyon {

class EigenLdltSolver final : public LinearSolver {
 public:
  explicit EigenLdltSolver(Ordering ordering) : natural_(ordering != Ordering::Amd) {}
  const char* name() const override { return "eigen_ldlt"; }

  void analyze(const SymmetricCsc& A) override {
    n_ = A.n;
    const auto M = map(A);
    if (natural_) natural_solver_.analyzePattern(M.selfadjointView<Eigen::Upper>());
    else amd_solver_.analyzePattern(M.selfadjointView<Eigen::Upper>());
    x_.resize(n_);
  }
  FactorizationStatus factorize(const SymmetricCsc& A) override {
    const auto M = map(A);
    FactorizationStatus st;
    Eigen::VectorXd D;
    Eigen::VectorXi perm;
    if (natural_) {
      natural_solver_.factorize(M.selfadjointView<Eigen::Upper>());
      D = natural_solver_.vectorD();
    } else {
      amd_solver_.factorize(M.selfadjointView<Eigen::Upper>());
      D = amd_solver_.vectorD();
      perm = amd_solver_.permutationP().indices();
    }
    nnz_ = natural_ ? static_cast<long>(natural_solver_.matrixL().nestedExpression().nonZeros())
                    : static_cast<long>(amd_solver_.matrixL().nestedExpression().nonZeros());
    // D is in permuted order: permutationP maps original j to position perm[j]. Eigen stops at
    // the first vanishing pivot (later entries of D are then unset): report only that one.
    const bool stopped = (natural_ ? natural_solver_.info() : amd_solver_.info()) != Eigen::Success;
    if (stopped) {
      int first = n_;
      for (int j = 0; j < n_; ++j) {
        const int pos = natural_ ? j : perm[j];
        const double ajj = A.values[A.colptr[j + 1] - 1];
        if (!(D[pos] > pivot_tolerance * std::fabs(ajj)) && pos < first) first = pos;
      }
      for (int j = 0; j < n_; ++j)
        if ((natural_ ? j : perm[j]) == first) st.deficient_columns.push_back(j);
      if (st.deficient_columns.empty()) st.deficient_columns.push_back(0);
      st.ok = false;
      return st;
    }
    for (int j = 0; j < n_; ++j) {
      const int pos = natural_ ? j : perm[j];
      const double ajj = A.values[A.colptr[j + 1] - 1];
      if (!(D[pos] > pivot_tolerance * std::fabs(ajj)) || !std::isfinite(D[pos])) st.deficient_columns.push_back(j);
    }
    st.ok = st.deficient_columns.empty();
    return st;
  }
  void solve(const double* b, double* x) override {
    Eigen::Map<const Eigen::VectorXd> bb(b, n_);
    if (natural_) x_ = natural_solver_.solve(bb);
    else x_ = amd_solver_.solve(bb);
    Eigen::Map<Eigen::VectorXd>(x, n_) = x_;
  }
  long factor_nnz() const override { return nnz_; }  // known after the first factorisation

 private:
  using Csc = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>;
  static Csc map(const SymmetricCsc& A) { return Csc(A.n, A.n, A.nnz(), A.colptr, A.rowidx, A.values); }
  bool natural_;
  long nnz_ = 0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Upper,
                        Eigen::AMDOrdering<int>> amd_solver_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Upper,
                        Eigen::NaturalOrdering<int>> natural_solver_;
  Eigen::VectorXd x_;
};

class DenseLdltSolver final : public LinearSolver {
 public:
  const char* name() const override { return "dense_ldlt"; }
  void analyze(const SymmetricCsc& A) override {
    n_ = A.n;
    if (n_ > 5000) throw Error("canyon: dense_ldlt is for small problems (n = " + std::to_string(n_) + " > 5000)");
    H_.resize(n_, n_);
  }
  FactorizationStatus factorize(const SymmetricCsc& A) override {
    H_.setZero();
    for (int j = 0; j < n_; ++j)
      for (int q = A.colptr[j]; q < A.colptr[j + 1]; ++q) {
        H_(A.rowidx[q], j) = A.values[q];
        H_(j, A.rowidx[q]) = A.values[q];
      }
    ldlt_.compute(H_);
    FactorizationStatus st;
    // Pivoted LDLT: P A Pᵀ = L D Lᵀ with P the product of the transpositions; position k of D
    // belongs to the original column orig[k] = (P · (0, 1, ..., n−1))[k].
    const Eigen::VectorXd D = ldlt_.vectorD();
    orig_.resize(n_);
    for (int k = 0; k < n_; ++k) orig_[k] = k;
    const auto& T = ldlt_.transpositionsP();
    for (int k = 0; k < n_; ++k) std::swap(orig_[k], orig_[T.coeff(k)]);
    for (int k = 0; k < n_; ++k) {
      const int orig = orig_[k];
      const double ajj = H_(orig, orig);
      if (!(D[k] > pivot_tolerance * std::fabs(ajj)) || !std::isfinite(D[k])) st.deficient_columns.push_back(orig);
    }
    std::sort(st.deficient_columns.begin(), st.deficient_columns.end());
    st.ok = st.deficient_columns.empty();
    return st;
  }
  void solve(const double* b, double* x) override {
    Eigen::Map<Eigen::VectorXd>(x, n_) = ldlt_.solve(Eigen::Map<const Eigen::VectorXd>(b, n_));
  }
  long factor_nnz() const override { return static_cast<long>(n_) * (n_ + 1) / 2; }

 private:
  Eigen::MatrixXd H_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  std::vector<int> orig_;
};

namespace detail {

inline std::unique_ptr<LinearSolver> make_eigen_solver(LinearSolverType type, Ordering ordering) {
  if (type == LinearSolverType::DenseLDLT) return std::make_unique<DenseLdltSolver>();
  return std::make_unique<EigenLdltSolver>(ordering);
}

/// make_linear_solver's Eigen types, registered in every program that includes this header.
inline const bool kEigenSolverRegistered =
    register_linear_solver(LinearSolverType::EigenSimplicialLDLT, &make_eigen_solver) &&
    register_linear_solver(LinearSolverType::DenseLDLT, &make_eigen_solver);

}  // namespace detail

}  // namespace canyon
