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
///
/// Numerical safety: the optimiser never writes a non-finite number into the Values. A trial point
/// whose step, cost or gradient is not finite is rejected like a cost increase (LM then retries
/// with a larger damping, i.e. a shorter step, which gets it out of a region where a factor is
/// undefined); when no step helps it stops with Termination::NonFinite, and a step that would take
/// a state component beyond ±divergence_threshold stops with Termination::Diverged. In both cases
/// the last finite estimate is kept and OptimizerSummary::message names the factor and variables
/// that produced the non-finite value, or the variable that ran away. A non-finite cost or
/// gradient at the initial estimate stops at once with NonFinite and the initial estimate.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/values.hpp>
#include <canyon/linear/make_linear_solver.hpp>
#include <canyon/linear/normal_equations.hpp>
#include <canyon/solvers/detail/optimizer_diagnostics.hpp>
#include <canyon/solvers/detail/optimizer_run.hpp>
#include <canyon/solvers/optimizer_summary.hpp>

namespace canyon {

struct OptimizerSettings {
  int max_iterations = 100;
  double relative_cost_tolerance = 1e-10;  ///< stop when (F_old − F_new) ≤ tol · F_old
  double step_tolerance = 1e-10;           ///< stop when ‖δ‖ ≤ tol (‖x‖ + tol)
  double gradient_tolerance = 1e-12;       ///< stop when max |g_j| ≤ tol
  /// canyon's supernodal Cholesky (block_cholesky.hpp) by default: on GNSS chains its numeric
  /// factorisation is faster than CHOLMOD's (figures in docs/benchmarks.md). It needs the block_amd or natural
  /// ordering; with another ordering choose a CHOLMOD or Eigen backend.
  LinearSolverType linear_solver = LinearSolverType::BlockCholesky;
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
  /// Threads of the assembly: 1 (as Ceres) or more, used for graphs of >= 20 000 factors
  /// (NormalEquations::set_threads; docs/benchmarks.md, "Threads").
  int threads = 1;
  /// Stop with Termination::Diverged when a step would take any state component beyond ±this
  /// (0: no limit). 1e15 is far above any quantity canyon estimates (ECEF coordinates are ~6.4e6 m)
  /// and where a double's resolution is already 0.125.
  double divergence_threshold = 1e15;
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
    const auto t_start = std::chrono::steady_clock::now();
    OptimizerSummary sum;
    start_summary(graph, values, sum);
    detail::OptimizerRun run;
    run.lm = type_ == OptimizerType::LevenbergMarquardt;
    run.cost = ne_.assemble(graph, values);
    run.lambda = settings_.initial_lambda;
    sum.initial_cost = run.cost;
    sum.final_cost = run.cost;
    if (!initial_point_usable(graph, values, sum)) return finish_summary(sum, run.cost, t_start);
    sum.iterations.reserve(static_cast<std::size_t>(std::max(0, settings_.max_iterations)));
    if (settings_.check_rank && run.lm && !initial_rank_check(graph, values, sum))  // GN finds out in its first factorisation
      return finish_summary(sum, run.cost, t_start);
    for (int it = 0; it < settings_.max_iterations; ++it) {
      if (!iterate(graph, values, it, run, sum)) break;
      if (it + 1 == settings_.max_iterations) sum.termination = Termination::MaxIterations;
    }
    if (settings_.max_iterations <= 0) sum.termination = Termination::MaxIterations;
    return finish_summary(sum, run.cost, t_start);
  }

  /// The bound normal equations (after optimize): H and g at the last assembled point.
  const NormalEquations& normal_equations() const noexcept { return ne_; }

 private:
  using Clock = std::chrono::steady_clock;

  /// Binds the system (symbolic analysis when the structure changed) and names the run.
  void start_summary(const FactorGraph& graph, const Values& values, OptimizerSummary& sum) {
    sum.solver = std::string(type_ == OptimizerType::GaussNewton ? "gauss_newton" : "levenberg_marquardt") + "/" +
                 to_string(settings_.linear_solver) + "/" + to_string(settings_.ordering);
    if (values.empty()) throw Error("canyon: nothing to optimise (no variables)");
    ensure_bound(graph, values, sum);
    sum.num_variables = static_cast<int>(values.size());
    sum.num_factors = static_cast<int>(graph.size());
    sum.dimension = ne_.n();
  }

  /// The final cost, factor size and time; prints the table when verbose.
  OptimizerSummary finish_summary(OptimizerSummary& sum, double cost, Clock::time_point t_start) const {
    sum.final_cost = cost;
    sum.factor_nnz = solver_->factor_nnz();
    sum.total_s = seconds(t_start, Clock::now());
    if (settings_.verbose) std::fputs(sum.report().c_str(), stderr);
    return sum;
  }

  /// False (Termination::NonFinite) when the cost or gradient at the initial estimate is not finite.
  bool initial_point_usable(const FactorGraph& graph, const Values& values, OptimizerSummary& sum) const {
    if (std::isfinite(sum.initial_cost) && all_finite(ne_.gradient())) return true;
    sum.termination = Termination::NonFinite;
    sum.message = "at the initial estimate: " + detail::describe_non_finite(graph, values, values.data());
    return false;
  }

  /// LM's rank check before iterating: throws IndeterminateSystemError naming the undetermined
  /// variables; false (Termination::NonFinite) when H itself is not finite.
  bool initial_rank_check(const FactorGraph& graph, const Values& values, OptimizerSummary& sum) {
    const auto st = solver_->factorize(ne_.hessian());
    if (st.ok) return true;
    if (!hessian_finite()) {
      sum.termination = Termination::NonFinite;
      sum.message = "at the initial estimate: " + detail::describe_non_finite(graph, values, values.data());
      return false;
    }
    throw_indeterminate(values, st);
  }

  /// One iteration: gradient test, damped factorisation and solve, trial point, its assembly, then
  /// the GN or LM decision. False when it ends the optimisation (sum.termination set). Allocates
  /// nothing except on the paths that stop with a message.
  bool iterate(const FactorGraph& graph, Values& values, int it, detail::OptimizerRun& run, OptimizerSummary& sum) {
    IterationSummary is;
    is.iteration = it + 1;
    const auto t_it = Clock::now();
    is.gradient_max_norm = gradient_into_rhs();
    if (is.gradient_max_norm <= settings_.gradient_tolerance) {
      sum.termination = Termination::GradientConverged;
      return false;
    }
    bool solved = false;
    if (!solve_damped(graph, values, run, is, t_it, sum, solved)) return false;
    const detail::TrialStep step = form_trial(values, solved);
    is.step_norm = step.norm;
    if (diverges(values, step, run, is, t_it, sum)) return false;
    // predicted decrease of the (damped) quadratic model, ½ δᵀ(λ D δ − g), before g is replaced
    const double pred = run.lm && step.finite ? predicted_decrease(run.lambda) : 0.0;
    const double trial_cost = evaluate_trial(graph, values, step.finite, run, is, sum);
    const bool finite_trial = std::isfinite(trial_cost);
    is.trial_cost = trial_cost;
    is.lambda = run.lm ? run.lambda : 0.0;
    bool accept = true;
    if (run.lm) {
      accept = lm_decision(run, trial_cost, pred, finite_trial, is);
    } else if (!gn_decision(run, trial_cost, finite_trial, is, t_it, sum)) {
      return false;
    }
    is.accepted = accept;
    if (accept) {
      run.nonfinite_since_accept = false;
      return accept_trial(values, run, step, is, t_it, sum);
    }
    finish_iteration(sum, is, t_it, run.cost);
    return !damping_exhausted(run, sum);
  }

  /// rhs = −g; returns max |g_j|.
  double gradient_into_rhs() {
    const auto& g = ne_.gradient();
    double gmax = 0.0;
    for (int j = 0; j < ne_.n(); ++j) {
      gmax = std::max(gmax, std::fabs(g[j]));
      rhs_[j] = -g[j];
    }
    return gmax;
  }

  /// Factorises H (LM: H + λ D, the diagonal restored afterwards) and solves for δ (`solved`: the
  /// factorisation succeeded). False (Termination::NonFinite) when H is not finite; GN throws
  /// IndeterminateSystemError when H is singular.
  bool solve_damped(const FactorGraph& graph, const Values& values, const detail::OptimizerRun& run,
                    IterationSummary& is, Clock::time_point t_it, OptimizerSummary& sum, bool& solved) {
    double* Hx = ne_.hessian_values();
    if (run.lm) damp_diagonal(Hx, run.lambda);
    const auto t0 = Clock::now();
    const auto st = solver_->factorize(ne_.hessian());
    const auto t1 = Clock::now();
    is.numeric_s = seconds(t0, t1);
    if (!st.ok && !hessian_finite()) {  // e.g. a Jacobian entry overflowed although g is finite
      if (run.lm) restore_diagonal(Hx);
      is.accepted = false;
      finish_iteration(sum, is, t_it, run.cost);
      sum.termination = Termination::NonFinite;
      sum.message = "the normal equations at the current estimate are not finite: " +
                    detail::describe_non_finite(graph, values, values.data());
      return false;
    }
    if (run.lm) restore_diagonal(Hx);
    solved = st.ok;
    if (!st.ok && !run.lm) throw_indeterminate(values, st);
    if (solved) {
      solver_->solve(rhs_.data(), delta_.data());
      is.solve_s = seconds(t1, Clock::now());
    }
    return true;
  }

  /// Damping (LM): writes H_jj + λ D_jj into the diagonal, remembering the undamped values.
  void damp_diagonal(double* Hx, double lambda) {
    for (int j = 0; j < ne_.n(); ++j) {
      double& h = Hx[ne_.diagonal_index(j)];
      diag_[j] = h;
      const double d = settings_.diagonal_scaling ? std::clamp(h, settings_.min_diagonal, settings_.max_diagonal) : 1.0;
      damp_[j] = d;
      h += lambda * d;
    }
  }
  void restore_diagonal(double* Hx) const {
    for (int j = 0; j < ne_.n(); ++j) Hx[ne_.diagonal_index(j)] = diag_[j];
  }

  /// Trial point x + δ in trial_ (when `solved`), with ‖δ‖, ‖x‖² and the largest |component|.
  detail::TrialStep form_trial(const Values& values, bool solved) {
    detail::TrialStep step;
    step.finite = solved;
    if (solved) {
      trial_.resize(values.buffer_size());
      std::copy(values.data(), values.data() + values.buffer_size(), trial_.begin());
      const auto& layout = ne_.layout();
      const auto& slots = values.slots();
      double step2 = 0.0;
      for (int j = 0; j < ne_.n(); ++j) {
        const std::uint32_t s = layout.col_slot[j];
        const std::size_t pos = slots[s].offset + static_cast<std::size_t>(j - layout.slot_col[s]);
        if (!std::isfinite(delta_[j])) step.finite = false;
        trial_[pos] += delta_[j];
        step2 += delta_[j] * delta_[j];
        step.x2 += values.data()[pos] * values.data()[pos];
        if (std::fabs(trial_[pos]) > step.xmax)
          step.xmax = std::fabs(trial_[pos]), step.xmax_value = trial_[pos], step.xmax_col = j;
      }
      step.norm = std::sqrt(step2);
    }
    return step;
  }

  /// True (Termination::Diverged) when the finite step would take a component beyond
  /// ±divergence_threshold.
  bool diverges(const Values& values, const detail::TrialStep& step, const detail::OptimizerRun& run,
                IterationSummary& is, Clock::time_point t_it, OptimizerSummary& sum) const {
    if (!(step.finite && settings_.divergence_threshold > 0 && step.xmax > settings_.divergence_threshold)) return false;
    is.accepted = false;
    is.lambda = run.lm ? run.lambda : 0.0;
    finish_iteration(sum, is, t_it, run.cost);
    sum.termination = Termination::Diverged;
    sum.message = "the step would take " + ne_.describe_column(values, step.xmax_col) + " to " +
                  detail::format_double(step.xmax_value) + " (divergence threshold " +
                  detail::format_double(settings_.divergence_threshold) +
                  "): the problem has a direction in which the cost keeps falling";
    return true;
  }

  /// ½ δᵀ(λ D δ − g): the decrease the damped quadratic model predicts.
  double predicted_decrease(double lambda) const {
    const auto& g = ne_.gradient();
    double pred = 0.0;
    for (int j = 0; j < ne_.n(); ++j) pred += delta_[j] * (lambda * damp_[j] * delta_[j] - g[j]);
    return pred * 0.5;
  }

  /// The cost at the trial point, its system assembled into the second buffer (an accepted step
  /// needs no further assembly). A trial point with a non-finite step, cost or gradient (a factor
  /// undefined there) costs +inf and is counted.
  double evaluate_trial(const FactorGraph& graph, const Values& values, bool finite_step, detail::OptimizerRun& run,
                        IterationSummary& is, OptimizerSummary& sum) {
    const auto tc = Clock::now();
    double trial_cost = finite_step ? ne_.assemble_trial(graph, trial_.data()) : INFINITY;
    is.assembly_s = seconds(tc, Clock::now());  // linearisation at the trial point, cost included
    const bool finite_trial = finite_step && std::isfinite(trial_cost) && all_finite(ne_.trial_gradient());
    if (!finite_trial) {
      ++sum.nonfinite_rejections;
      run.nonfinite_detail = finite_step ? "at the last trial point: " + detail::describe_non_finite(graph, values, trial_.data())
                                         : std::string("the linear solve gave a non-finite step");
      trial_cost = INFINITY;
      run.nonfinite_since_accept = true;
    }
    return trial_cost;
  }

  /// LM: accept when the gain ratio ϱ = actual / predicted decrease is positive and the cost did
  /// not rise; then the trust-region update of λ and ν (Nielsen, file comment).
  bool lm_decision(detail::OptimizerRun& run, double trial_cost, double pred, bool finite_trial,
                   IterationSummary& is) const {
    const double actual = run.cost - trial_cost;
    const double rho = (finite_trial && pred > 0) ? actual / pred : -1.0;
    is.gain_ratio = rho;
    const bool accept = rho > 0.0 && actual >= 0.0;
    update_damping(run, accept, rho);
    return accept;
  }

  /// Nielsen's update: after an accepted step λ ← max(min_lambda, λ max(1/3, 1 − (2ϱ − 1)³)),
  /// ν ← 2; after a rejected one λ ← λ ν, ν ← 2ν.
  void update_damping(detail::OptimizerRun& run, bool accepted, double rho) const {
    if (accepted) {
      const double r = 2.0 * rho - 1.0;
      run.lambda = std::max(settings_.min_lambda, run.lambda * std::max(1.0 / 3.0, 1.0 - r * r * r));
      run.nu = 2.0;
    } else {
      run.lambda *= run.nu;
      run.nu *= 2.0;
    }
  }

  /// GN: the step is taken unless the trial is not finite (Termination::NonFinite) or costs more
  /// (Termination::CostIncreased); false stops the optimisation.
  bool gn_decision(const detail::OptimizerRun& run, double trial_cost, bool finite_trial, IterationSummary& is,
                   Clock::time_point t_it, OptimizerSummary& sum) const {
    if (finite_trial && trial_cost <= run.cost) return true;
    is.accepted = false;
    finish_iteration(sum, is, t_it, run.cost);
    sum.termination = finite_trial ? Termination::CostIncreased : Termination::NonFinite;
    if (!finite_trial) sum.message = run.nonfinite_detail;
    return false;
  }

  /// Moves to the trial point, records the iteration and applies the convergence tests; false
  /// when one of them stops the optimisation.
  bool accept_trial(Values& values, detail::OptimizerRun& run, const detail::TrialStep& step, IterationSummary& is,
                    Clock::time_point t_it, OptimizerSummary& sum) {
    std::copy(trial_.begin(), trial_.end(), values.data());
    ne_.accept_trial();
    const double old_cost = run.cost;
    run.cost = is.trial_cost;
    finish_iteration(sum, is, t_it, run.cost);
    return !converged(old_cost, run.cost, step, sum);
  }

  /// The convergence tests after an accepted step: relative cost decrease, then step size.
  bool converged(double old_cost, double cost, const detail::TrialStep& step, OptimizerSummary& sum) const {
    if (old_cost - cost <= settings_.relative_cost_tolerance * old_cost) {
      sum.termination = Termination::CostConverged;
      return true;
    }
    if (step.norm <= settings_.step_tolerance * (std::sqrt(step.x2) + settings_.step_tolerance)) {
      sum.termination = Termination::StepConverged;
      return true;
    }
    return false;
  }

  /// After a rejected LM step: true when λ passed max_lambda, i.e. at a minimum
  /// (Termination::LambdaTooLarge) or stuck in front of a region where the steps meet non-finite
  /// values, the shortest ones then only rounding to no change (Termination::NonFinite).
  bool damping_exhausted(const detail::OptimizerRun& run, OptimizerSummary& sum) const {
    if (!(run.lambda > settings_.max_lambda)) return false;
    sum.termination = run.nonfinite_since_accept ? Termination::NonFinite : Termination::LambdaTooLarge;
    if (run.nonfinite_since_accept) sum.message = "no step avoids non-finite values; " + run.nonfinite_detail;
    return true;
  }
  static double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  static bool all_finite(const std::vector<double>& v) {
    bool ok = true;
    for (double d : v) ok &= std::isfinite(d);  // no early exit: vectorises
    return ok;
  }
  bool hessian_finite() const {
    const SymmetricCsc H = ne_.hessian();
    const double* x = H.values;
    bool ok = true;
    for (int k = 0; k < H.nnz(); ++k) ok &= std::isfinite(x[k]);
    return ok;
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
