// SPDX-License-Identifier: MIT
#pragma once
/// \file optimizer_summary.hpp
/// What an optimisation did, for users to print and for tests to check: per-iteration cost,
/// damping, step, timings by phase, and why it stopped.

#include <cstdio>
#include <string>
#include <vector>

#include <canyon/core/key.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

enum class Termination {
  NotRun,
  CostConverged,       ///< relative cost decrease below tolerance
  StepConverged,       ///< step small relative to the state
  GradientConverged,   ///< largest gradient component below tolerance
  MaxIterations,
  LambdaTooLarge,      ///< LM could not find a decreasing step: at a minimum to working precision
  CostIncreased,       ///< GN step increased the cost; the better estimate was kept
  NonFinite,           ///< NaN or infinity that no smaller step avoids; the last finite estimate was kept
  Diverged             ///< a step would take the state beyond OptimizerSettings::divergence_threshold
};

inline const char* to_string(Termination t) {
  switch (t) {
    case Termination::NotRun: return "not run";
    case Termination::CostConverged: return "relative cost decrease below tolerance";
    case Termination::StepConverged: return "step below tolerance";
    case Termination::GradientConverged: return "gradient below tolerance";
    case Termination::MaxIterations: return "maximum number of iterations";
    case Termination::LambdaTooLarge: return "damping too large: no decreasing step";
    case Termination::CostIncreased: return "cost increased (last good estimate kept)";
    case Termination::NonFinite: return "non-finite cost, residual, Jacobian or step (last good estimate kept)";
    case Termination::Diverged: return "diverged: the state ran beyond the divergence threshold (last good estimate kept)";
  }
  return "?";
}

struct IterationSummary {
  int iteration = 0;
  double cost = 0;            ///< cost after the iteration (of the accepted estimate)
  double trial_cost = 0;      ///< cost at the trial point
  double lambda = 0;          ///< LM damping used (0 for GN)
  double step_norm = 0;
  double gradient_max_norm = 0;
  double gain_ratio = 0;      ///< actual / predicted decrease (LM)
  bool accepted = true;
  double assembly_s = 0;  ///< linearisation (and cost) at the trial point
  double numeric_s = 0, solve_s = 0, total_s = 0;
};

struct OptimizerSummary {
  std::vector<IterationSummary> iterations;
  double initial_cost = 0;
  double final_cost = 0;
  Termination termination = Termination::NotRun;
  int num_symbolic = 0;        ///< symbolic analyses done during this run
  long factor_nnz = 0;
  int num_variables = 0, num_factors = 0, dimension = 0;
  double symbolic_s = 0;       ///< time spent in symbolic analysis during this run
  double total_s = 0;
  std::string solver;
  /// Why it stopped, in detail, when it stopped on trouble (NonFinite, Diverged): the factor and
  /// variables that produced the non-finite value, or the variable that ran away. Non-finite
  /// trial points that a smaller step avoided are counted in `nonfinite_rejections`.
  std::string message;
  int nonfinite_rejections = 0;

  bool converged() const {
    return termination == Termination::CostConverged || termination == Termination::StepConverged ||
           termination == Termination::GradientConverged || termination == Termination::LambdaTooLarge;
  }
  /// A table users can print.
  std::string report() const {
    std::string s;
    char line[256];
    std::snprintf(line, sizeof line, "%s: %d variables (dim %d), %d factors, factor nnz %ld\n", solver.c_str(),
                  num_variables, dimension, num_factors, factor_nnz);
    s += line;
    s += " iter        cost     trial_cost    lambda   |step|    |grad|inf   ok  assemble  numeric   solve   total [ms]\n";
    for (const auto& it : iterations) {
      std::snprintf(line, sizeof line, "%5d %13.6e %13.6e %9.2e %9.2e %9.2e %4s %8.3f %8.3f %8.3f %8.3f\n", it.iteration,
                    it.cost, it.trial_cost, it.lambda, it.step_norm, it.gradient_max_norm, it.accepted ? "yes" : "no",
                    it.assembly_s * 1e3, it.numeric_s * 1e3, it.solve_s * 1e3, it.total_s * 1e3);
      s += line;
    }
    std::snprintf(line, sizeof line, "initial cost %.9e, final cost %.9e, %zu iterations, %.3f ms: %s\n", initial_cost,
                  final_cost, iterations.size(), total_s * 1e3, to_string(termination));
    s += line;
    if (nonfinite_rejections > 0)
      s += std::to_string(nonfinite_rejections) + " trial point(s) with non-finite values rejected\n";
    if (!message.empty()) s += message + "\n";
    return s;
  }
};

/// The linear system does not determine some variables. keys() lists them; what() names them and
/// the components.
class IndeterminateSystemError : public Error {
 public:
  IndeterminateSystemError(const std::string& what, std::vector<RawKey> keys)
      : Error(what), keys_(std::move(keys)) {}
  const std::vector<RawKey>& keys() const noexcept { return keys_; }

 private:
  std::vector<RawKey> keys_;
};

}  // namespace canyon
