// SPDX-License-Identifier: MIT
#pragma once
/// \file make_linear_solver.hpp
/// The one place where a backend is chosen by its enum.

#include <memory>

#include <canyon/linear/block_cholesky.hpp>
#include <canyon/linear/cholmod_solver.hpp>
#include <canyon/linear/eigen_solver.hpp>

namespace canyon {

inline std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverType type, Ordering ordering) {
  switch (type) {
    case LinearSolverType::CholmodAuto: return std::make_unique<CholmodSolver>(CholmodSolver::Mode::Auto, ordering);
    case LinearSolverType::CholmodSupernodal:
      return std::make_unique<CholmodSolver>(CholmodSolver::Mode::Supernodal, ordering);
    case LinearSolverType::CholmodSimplicial:
      return std::make_unique<CholmodSolver>(CholmodSolver::Mode::Simplicial, ordering);
    case LinearSolverType::EigenSimplicialLDLT: return std::make_unique<EigenLdltSolver>(ordering);
    case LinearSolverType::DenseLDLT: return std::make_unique<DenseLdltSolver>();
    case LinearSolverType::BlockCholesky: return std::make_unique<BlockCholeskySolver>(ordering);
  }
  throw Error("canyon: unknown linear solver type");
}

}  // namespace canyon
