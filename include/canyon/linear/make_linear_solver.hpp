// SPDX-License-Identifier: MIT
#pragma once
/// \file make_linear_solver.hpp
/// The one place where a backend is chosen by its enum.
///
/// The default backend, BlockCholesky (block_cholesky.hpp), is always there. The others are
/// compiled only into programs that include their header somewhere: cholmod_solver.hpp (the three
/// CHOLMOD modes) and eigen_solver.hpp (EigenSimplicialLDLT, DenseLDLT). Each registers its
/// factory when the program starts, so the optimisers choose any of them at run time from
/// OptimizerSettings::linear_solver, while a file that uses only the default does not compile
/// CHOLMOD's and Eigen's factorisations (gcc -O2: 25 s of CPU for a file with the GNSS factors and
/// LM with every backend, 16 s with the default alone). The umbrella headers canyon/engine.hpp and
/// canyon/canyon.hpp include every backend.

#include <array>
#include <cstddef>
#include <memory>
#include <string>

#include <canyon/linear/block_cholesky.hpp>
#include <canyon/linear/linear_solver.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

namespace detail {

using LinearSolverFactory = std::unique_ptr<LinearSolver> (*)(LinearSolverType, Ordering);
inline constexpr std::size_t kLinearSolverTypeCount = static_cast<std::size_t>(LinearSolverType::BlockCholesky) + 1;

/// The factory of each backend whose header the program includes (null where none is).
inline std::array<LinearSolverFactory, kLinearSolverTypeCount>& linear_solver_factories() {
  static std::array<LinearSolverFactory, kLinearSolverTypeCount> factories{};
  return factories;
}

/// Called by a backend's header (at static initialisation) for each type it provides; returns true.
inline bool register_linear_solver(LinearSolverType type, LinearSolverFactory factory) {
  linear_solver_factories()[static_cast<std::size_t>(type)] = factory;
  return true;
}

/// The header that provides `type`.
inline const char* linear_solver_header(LinearSolverType type) {
  switch (type) {
    case LinearSolverType::CholmodAuto:
    case LinearSolverType::CholmodSupernodal:
    case LinearSolverType::CholmodSimplicial: return "canyon/linear/cholmod_solver.hpp";
    case LinearSolverType::EigenSimplicialLDLT:
    case LinearSolverType::DenseLDLT: return "canyon/linear/eigen_solver.hpp";
    case LinearSolverType::BlockCholesky: return "canyon/linear/block_cholesky.hpp";
  }
  return "?";
}

}  // namespace detail

/// A new solver of `type`; canyon::Error when `type` is unknown or its header is in no file of the
/// program.
inline std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverType type, Ordering ordering) {
  if (type == LinearSolverType::BlockCholesky) return std::make_unique<BlockCholeskySolver>(ordering);
  const auto index = static_cast<std::size_t>(type);
  if (index >= detail::kLinearSolverTypeCount) throw Error("canyon: unknown linear solver type");
  if (detail::LinearSolverFactory f = detail::linear_solver_factories()[index]) return f(type, ordering);
  throw Error(std::string("canyon: linear solver ") + to_string(type) + " is not compiled into this program: #include <" +
              detail::linear_solver_header(type) + "> in one of its files (canyon/engine.hpp includes every backend)");
}

}  // namespace canyon
