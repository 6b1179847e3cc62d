// SPDX-License-Identifier: MIT
#pragma once
/// \file linear_solver.hpp
/// The interface of the sparse symmetric positive-definite solvers behind the optimisers, and the
/// choice of backend and fill-reducing ordering. One virtual call per factorisation or solve,
/// never per entry.

#include <string>
#include <vector>

#include <canyon/linear/normal_equations.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

enum class LinearSolverType {
  CholmodAuto,        ///< CHOLMOD chooses supernodal or simplicial from flops / nnz(L) (its default rule)
  CholmodSupernodal,  ///< CHOLMOD supernodal LLᵀ (BLAS-3 on dense supernodes)
  CholmodSimplicial,  ///< CHOLMOD simplicial LDLᵀ (column by column)
  EigenSimplicialLDLT,///< Eigen::SimplicialLDLT (Eigen's AMD for Ordering::Amd, else natural order)
  DenseLDLT,          ///< Eigen dense LDLT with pivoting, for tiny problems and as a reference
  BlockCholesky       ///< canyon's supernodal LLᵀ on dense column panels (block_cholesky.hpp), in the
                      ///< block-AMD layout's order
};

enum class Ordering {
  Amd,      ///< CHOLMOD's approximate minimum degree on the scalar pattern
  BlockAmd, ///< AMD on the variable graph, applied by laying out H's columns in that order (default):
            ///< the backend factorises in natural order, so no permuted copy of H is made
  Colamd,   ///< CHOLMOD_COLAMD: for a symmetric matrix CHOLMOD applies AMD (documented behaviour)
  Metis,    ///< METIS nested dissection (through CHOLMOD)
  Nesdis,   ///< CHOLMOD's own nested dissection (CAMD/CCOLAMD based)
  Natural   ///< no reordering: columns in variable order
};

inline const char* to_string(LinearSolverType t) {
  switch (t) {
    case LinearSolverType::CholmodAuto: return "cholmod";
    case LinearSolverType::CholmodSupernodal: return "cholmod_supernodal";
    case LinearSolverType::CholmodSimplicial: return "cholmod_simplicial";
    case LinearSolverType::EigenSimplicialLDLT: return "eigen_ldlt";
    case LinearSolverType::DenseLDLT: return "dense_ldlt";
    case LinearSolverType::BlockCholesky: return "block_cholesky";
  }
  return "?";
}
inline const char* to_string(Ordering o) {
  switch (o) {
    case Ordering::Amd: return "amd";
    case Ordering::BlockAmd: return "block_amd";
    case Ordering::Colamd: return "colamd";
    case Ordering::Metis: return "metis";
    case Ordering::Nesdis: return "nesdis";
    case Ordering::Natural: return "natural";
  }
  return "?";
}
inline LinearSolverType parse_linear_solver(const std::string& s) {
  for (auto t : {LinearSolverType::CholmodAuto, LinearSolverType::CholmodSupernodal, LinearSolverType::CholmodSimplicial,
                 LinearSolverType::EigenSimplicialLDLT, LinearSolverType::DenseLDLT, LinearSolverType::BlockCholesky})
    if (s == to_string(t)) return t;
  throw Error("canyon: unknown linear solver '" + s +
              "' (cholmod, cholmod_supernodal, cholmod_simplicial, eigen_ldlt, dense_ldlt, block_cholesky)");
}
inline Ordering parse_ordering(const std::string& s) {
  for (auto o : {Ordering::Amd, Ordering::BlockAmd, Ordering::Colamd, Ordering::Metis, Ordering::Nesdis,
                 Ordering::Natural})
    if (s == to_string(o)) return o;
  throw Error("canyon: unknown ordering '" + s + "' (amd, block_amd, colamd, metis, nesdis, natural)");
}

/// Outcome of a numeric factorisation.
struct FactorizationStatus {
  bool ok = true;
  /// Columns (original numbering) whose pivot vanished: the variables the system does not
  /// determine. Filled when !ok.
  std::vector<int> deficient_columns;
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual const char* name() const = 0;
  /// Symbolic analysis (ordering, elimination tree, storage of the factor) of the pattern of A.
  virtual void analyze(const SymmetricCsc& A) = 0;
  /// Numeric factorisation of A (same pattern as analysed). A pivot d_j with
  /// d_j ≤ pivot_tolerance · A_jj marks column j as not determined.
  virtual FactorizationStatus factorize(const SymmetricCsc& A) = 0;
  /// Solves A x = b with the last factorisation (b and x may not alias).
  virtual void solve(const double* b, double* x) = 0;
  /// Solves A X = B for `ncols` right-hand sides stored column-major.
  virtual void solve_multiple(const double* B, int ncols, double* X) {
    const int n = n_;
    for (int k = 0; k < ncols; ++k) solve(B + static_cast<std::size_t>(k) * n, X + static_cast<std::size_t>(k) * n);
  }
  /// Non-zeros of the factor (after analysis).
  virtual long factor_nnz() const = 0;

  /// Relative pivot threshold (see factorize); ~1e3 · machine epsilon by default.
  double pivot_tolerance = 1e-13;

 protected:
  int n_ = 0;
};

}  // namespace canyon
