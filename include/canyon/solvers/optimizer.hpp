// SPDX-License-Identifier: MIT
#pragma once
/// \file optimizer.hpp
/// Gauss-Newton and Levenberg-Marquardt over the sparse normal equations.
///
/// Both minimise F(x) = ½ Σ ρ(‖W_i e_i(x)‖²) by iteratively re-weighted least squares. An
/// optimiser object keeps the bound system and the symbolic factorisation between calls, so a
/// streaming user who optimises again after adding numbers (not structure) pays no analysis.
///
/// Levenberg-Marquardt solves (H + λ D) δ = −g with Marquardt's diagonal scaling
/// D = diag(clamp(H_jj, min_diagonal, max_diagonal)) and updates λ as Nielsen does (H. B. Nielsen,
/// "Damping parameter in Marquardt's method", IMM-REP-1999-05): after an accepted step with gain
/// ratio ϱ, λ ← λ · max(1/3, 1 − (2ϱ − 1)³), ν ← 2; after a rejected one, λ ← λ ν, ν ← 2ν.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "canyon/core/factor_graph.hpp"
#include "canyon/core/values.hpp"
#include "canyon/linear/make_linear_solver.hpp"
#include "canyon/linear/normal_equations.hpp"
#include "canyon/solvers/optimizer_summary.hpp"

namespace canyon {

struct OptimizerSettings {
  int max_iterations = 100;
  double relative_cost_tolerance = 1e-10;  ///< stop when (F_old − F_new) ≤ tol · F_old
  double step_tolerance = 1e-10;           ///< stop when ‖δ‖ ≤ tol (‖x‖ + tol)
  double gradient_tolerance = 1e-12;       ///< stop when max |g_j| ≤ tol
  LinearSolverType linear_solver = LinearSolverType::CholmodAuto;
  Ordering ordering = Ordering::BlockAmd;
  /// Check, before iterating, that the undamped system determines every variable (one extra
  /// numeric factorisation); throws IndeterminateSystemError naming them. GN always checks.
  bool check_rank = true;
  // Levenberg-Marquardt only
  double initial_lambda = 1e-4;
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;
  double max_lambda = 1e16;
  double min_lambda = 1e-12;  ///< floor of the damping after successful steps
  bool diagonal_scaling = true;  ///< false: D = I
  bool verbose = false;          ///< print the summary table to stderr as it goes
  int threads = 2;               ///< threads of the assembly (1 or 2; see NormalEquations::set_threads)
  /// Called after every iteration (progress displays, instrumentation); may be empty.
  std::function<void(const IterationSummary&)> callback;
};

enum class OptimizerType { GaussNewton, LevenbergMarquardt };

class Optimizer {
 public:
  explicit Optimizer(OptimizerType type = OptimizerType::LevenbergMarquardt, OptimizerSettings s = {})
      : type_(type), settings_(s) {}

  OptimizerSettings& settings() noexcept { return settings_; }
  const OptimizerSettings& settings() const noexcept { return settings_; }
  OptimizerType type() const noexcept { return type_; }

  /// Optimises `values` in place. Returns the summary; throws IndeterminateSystemError when the
  /// problem does not determine some variables, canyon::Error on inconsistent input.
  OptimizerSummary optimize(const FactorGraph& graph, Values& values) {
    using clock = std::chrono::steady_clock;
    const auto t_start = clock::now();
    OptimizerSummary sum;
    sum.solver = std::string(type_ == OptimizerType::GaussNewton ? "gauss_newton" : "levenberg_marquardt") + "/" +
                 to_string(settings_.linear_solver) + "/" + to_string(settings_.ordering);
    if (values.empty()) throw Error("canyon: nothing to optimise (no variables)");
    ensure_bound(graph, values, sum);
    const int n = ne_.n();
    sum.num_variables = static_cast<int>(values.size());
    sum.num_factors = static_cast<int>(graph.size());
    sum.dimension = n;

    double cost = ne_.assemble(graph, values);
    if (!std::isfinite(cost)) throw Error("canyon: the initial cost is not finite (check the initial values and measurements)");
    sum.initial_cost = cost;
    sum.final_cost = cost;
    const bool lm = type_ == OptimizerType::LevenbergMarquardt;
    double lambda = settings_.initial_lambda, nu = 2.0;
    sum.iterations.reserve(static_cast<std::size_t>(std::max(0, settings_.max_iterations)));

    if (settings_.check_rank && lm) {  // GN finds out in its first factorisation
      const auto st = solver_->factorize(ne_.hessian());
      if (!st.ok) throw_indeterminate(values, st);
    }

    for (int it = 0; it < settings_.max_iterations; ++it) {
      IterationSummary is;
      is.iteration = it + 1;
      const auto t_it = clock::now();
      const auto& g = ne_.gradient();
      double gmax = 0.0;
      for (int j = 0; j < n; ++j) gmax = std::max(gmax, std::fabs(g[j]));
      is.gradient_max_norm = gmax;
      if (gmax <= settings_.gradient_tolerance) {
        sum.termination = Termination::GradientConverged;
        break;
      }
      for (int j = 0; j < n; ++j) rhs_[j] = -g[j];

      // Damping (LM): write H_jj + λ D_jj into the diagonal, remember the undamped values.
      double* Hx = ne_.hessian_values();
      if (lm) {
        for (int j = 0; j < n; ++j) {
          double& h = Hx[ne_.diagonal_index(j)];
          diag_[j] = h;
          const double d = settings_.diagonal_scaling
                               ? std::clamp(h, settings_.min_diagonal, settings_.max_diagonal)
                               : 1.0;
          damp_[j] = d;
          h += lambda * d;
        }
      }
      auto t0 = clock::now();
      const auto st = solver_->factorize(ne_.hessian());
      auto t1 = clock::now();
      is.numeric_s = seconds(t0, t1);
      if (lm)
        for (int j = 0; j < n; ++j) Hx[ne_.diagonal_index(j)] = diag_[j];
      bool solved = st.ok;
      if (!st.ok && !lm) throw_indeterminate(values, st);
      if (solved) {
        solver_->solve(rhs_.data(), delta_.data());
        is.solve_s = seconds(t1, clock::now());
      }
      // Trial point x + δ; its system is assembled into the second buffer, so an accepted step
      // needs no further assembly.
      double step2 = 0.0, x2 = 0.0;
      bool finite_step = solved;
      if (solved) {
        trial_.resize(values.buffer_size());
        std::copy(values.data(), values.data() + values.buffer_size(), trial_.begin());
        const auto& layout = ne_.layout();
        const auto& slots = values.slots();
        for (int j = 0; j < n; ++j) {
          const std::uint32_t s = layout.col_slot[j];
          const std::size_t pos = slots[s].offset + static_cast<std::size_t>(j - layout.slot_col[s]);
          if (!std::isfinite(delta_[j])) finite_step = false;
          trial_[pos] += delta_[j];
          step2 += delta_[j] * delta_[j];
          x2 += values.data()[pos] * values.data()[pos];
        }
      }
      const double step_norm = std::sqrt(step2);
      is.step_norm = step_norm;
      // predicted decrease of the (damped) quadratic model, ½ δᵀ(λ D δ − g), before g is replaced
      double pred = 0.0;
      if (lm && finite_step)
        for (int j = 0; j < n; ++j) pred += delta_[j] * (lambda * damp_[j] * delta_[j] - g[j]);
      pred *= 0.5;
      const auto tc = clock::now();
      const double trial_cost = finite_step ? ne_.assemble_trial(graph, trial_.data()) : INFINITY;
      is.assembly_s = seconds(tc, clock::now());  // linearisation at the trial point, cost included
      is.trial_cost = trial_cost;
      is.lambda = lm ? lambda : 0.0;

      bool accept;
      if (lm) {
        const double actual = cost - trial_cost;
        const double rho = (finite_step && std::isfinite(trial_cost) && pred > 0) ? actual / pred : -1.0;
        is.gain_ratio = rho;
        accept = rho > 0.0 && actual >= 0.0;
        if (accept) {
          const double r = 2.0 * rho - 1.0;
          lambda = std::max(settings_.min_lambda, lambda * std::max(1.0 / 3.0, 1.0 - r * r * r));
          nu = 2.0;
        } else {
          lambda *= nu;
          nu *= 2.0;
        }
      } else {
        if (!finite_step || !std::isfinite(trial_cost)) {
          is.accepted = false;
          finish_iteration(sum, is, t_it, cost);
          sum.termination = Termination::NonFinite;
          break;
        }
        accept = trial_cost <= cost;
        if (!accept) {
          is.accepted = false;
          finish_iteration(sum, is, t_it, cost);
          sum.termination = Termination::CostIncreased;
          break;
        }
      }
      is.accepted = accept;
      if (accept) {
        std::copy(trial_.begin(), trial_.end(), values.data());
        ne_.accept_trial();
        const double old_cost = cost;
        cost = trial_cost;
        finish_iteration(sum, is, t_it, cost);
        if (old_cost - cost <= settings_.relative_cost_tolerance * old_cost) {
          sum.termination = Termination::CostConverged;
          break;
        }
        if (step_norm <= settings_.step_tolerance * (std::sqrt(x2) + settings_.step_tolerance)) {
          sum.termination = Termination::StepConverged;
          break;
        }
      } else {
        finish_iteration(sum, is, t_it, cost);
        if (lambda > settings_.max_lambda) {
          sum.termination = Termination::LambdaTooLarge;
          break;
        }
      }
      if (it + 1 == settings_.max_iterations) sum.termination = Termination::MaxIterations;
    }
    if (settings_.max_iterations <= 0) sum.termination = Termination::MaxIterations;
    sum.final_cost = cost;
    sum.factor_nnz = solver_->factor_nnz();
    sum.total_s = seconds(t_start, clock::now());
    if (settings_.verbose) std::fputs(sum.report().c_str(), stderr);
    return sum;
  }

  /// The bound normal equations (after optimize): H and g at the last assembled point.
  const NormalEquations& normal_equations() const noexcept { return ne_; }

 private:
  static double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  void finish_iteration(OptimizerSummary& sum, IterationSummary& is, std::chrono::steady_clock::time_point t_it,
                        double cost) const {
    is.cost = cost;
    is.total_s = seconds(t_it, std::chrono::steady_clock::now());
    sum.iterations.push_back(is);
    if (settings_.callback) settings_.callback(is);
  }

  void ensure_bound(const FactorGraph& graph, const Values& values, OptimizerSummary& sum) {
    const bool new_solver = !solver_ || solver_type_ != settings_.linear_solver || solver_ordering_ != settings_.ordering;
    if (new_solver) {
      solver_ = make_linear_solver(settings_.linear_solver, settings_.ordering);
      solver_type_ = settings_.linear_solver;
      solver_ordering_ = settings_.ordering;
    }
    const bool layout = settings_.ordering == Ordering::BlockAmd;
    ne_.set_threads(settings_.threads);
    if (new_solver || ne_.needs_bind(graph, values, layout)) {
      ne_.bind(graph, values, layout);
      const int n = ne_.n();
      rhs_.assign(n, 0.0);
      delta_.assign(n, 0.0);
      diag_.assign(n, 0.0);
      damp_.assign(n, 0.0);
      const auto t0 = std::chrono::steady_clock::now();
      solver_->analyze(ne_.hessian());
      last_symbolic_s_ = seconds(t0, std::chrono::steady_clock::now());
      sum.symbolic_s += last_symbolic_s_;
      ++sum.num_symbolic;
    }
  }

  /// Finds every undetermined column: a backend reports the first vanishing pivot (some stop
  /// there), so the column is pinned down by a unit-scale regularisation and the system factorised
  /// again until it succeeds (at most 32 rounds; only on this error path).
  [[noreturn]] void throw_indeterminate(const Values& values, FactorizationStatus st) {
    std::vector<int> cols = st.deficient_columns;
    std::vector<double> saved(ne_.hessian_values(), ne_.hessian_values() + ne_.hessian().nnz());
    for (int round = 0; round < 32 && !st.ok; ++round) {
      for (int c : st.deficient_columns) {
        double& h = ne_.hessian_values()[ne_.diagonal_index(c)];
        h = std::max(1.0, 2.0 * std::fabs(h)) * 1e3;
      }
      st = solver_->factorize(ne_.hessian());
      for (int c : st.deficient_columns)
        if (std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
    }
    std::copy(saved.begin(), saved.end(), ne_.hessian_values());
    std::sort(cols.begin(), cols.end());
    st.deficient_columns = cols;
    std::vector<RawKey> keys;
    std::string msg = "canyon: the problem does not determine ";
    int shown = 0;
    for (int col : st.deficient_columns) {
      const RawKey k = values.slots()[ne_.layout().col_slot[col]].key;
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
      if (shown < 12) msg += (shown ? ", " : "") + ne_.describe_column(values, col);
      ++shown;
    }
    if (shown > 12) msg += ", ... (" + std::to_string(shown) + " components in all)";
    msg += ": add measurements or priors that constrain them";
    throw IndeterminateSystemError(msg, std::move(keys));
  }

  OptimizerType type_;
  OptimizerSettings settings_;
  NormalEquations ne_;
  std::unique_ptr<LinearSolver> solver_;
  LinearSolverType solver_type_{};
  Ordering solver_ordering_{};
  std::vector<double> rhs_, delta_, diag_, damp_, trial_;
  double last_symbolic_s_ = 0;
};

/// Gauss-Newton with default settings.
inline OptimizerSummary optimize_gauss_newton(const FactorGraph& graph, Values& values, OptimizerSettings s = {}) {
  return Optimizer(OptimizerType::GaussNewton, s).optimize(graph, values);
}
/// Levenberg-Marquardt with default settings.
inline OptimizerSummary optimize_levenberg_marquardt(const FactorGraph& graph, Values& values,
                                                     OptimizerSettings s = {}) {
  return Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(graph, values);
}

}  // namespace canyon
