// SPDX-License-Identifier: MIT
// canyon_bench: per-phase and per-iteration timings of canyon's solvers on the GNSS-like chain.
// Names are stable for scripts: assembly/<N>, symbolic/<backend>/<N>, numeric/<backend>/<N>,
// solve/<backend>/<N>, lm_iteration/<backend>/<N>, gn_iteration/<backend>/<N>, canyon_solve/<N>,
// block_cholesky_zeros/<percent>/3600, and (when Ceres is found) ceres_solve/<N>; the realistic
// GNSS graphs' canyon_solve_gnss/<N>, ceres_solve_gnss/<N>, *_solve_smartloc: gnss_graph_bench.cpp.
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "alloc_counter.hpp"
#include "chain_problem.hpp"

using namespace canyon;
using namespace canyon::bench;

namespace {

const ChainProblem& problem(int epochs) {
  static std::map<int, std::unique_ptr<ChainProblem>> cache;
  auto& p = cache[epochs];
  if (!p) p = std::make_unique<ChainProblem>(make_chain_problem(epochs));
  return *p;
}

struct BackendChoice {
  const char* name;
  LinearSolverType type;
  Ordering ordering;
};
// Names: backend, then the ordering where it is not the default (block AMD layout).
const BackendChoice kBackends[] = {
    {"cholmod", LinearSolverType::CholmodAuto, Ordering::BlockAmd},
    {"cholmod_supernodal", LinearSolverType::CholmodSupernodal, Ordering::BlockAmd},
    {"cholmod_simplicial", LinearSolverType::CholmodSimplicial, Ordering::BlockAmd},
    {"cholmod_simplicial_amd", LinearSolverType::CholmodSimplicial, Ordering::Amd},
    {"cholmod_supernodal_amd", LinearSolverType::CholmodSupernodal, Ordering::Amd},
    {"cholmod_supernodal_metis", LinearSolverType::CholmodSupernodal, Ordering::Metis},
    {"eigen_ldlt", LinearSolverType::EigenSimplicialLDLT, Ordering::BlockAmd},
    {"eigen_ldlt_amd", LinearSolverType::EigenSimplicialLDLT, Ordering::Amd},
    {"block_cholesky", LinearSolverType::BlockCholesky, Ordering::BlockAmd},
};

void bm_assembly(benchmark::State& state, int n) {
  const auto& p = problem(n);
  Values v = p.initial;
  NormalEquations ne;
  ne.bind(p.graph, v, true);
  double c = 0;
  for (auto _ : state) {
    c = ne.assemble(p.graph, v);
    benchmark::DoNotOptimize(c);
  }
  state.counters["factors"] = static_cast<double>(p.graph.size());
  state.counters["nnz_H"] = ne.hessian().nnz();
}

// The linear system of the chain at its initial values, laid out for backend b.
struct LinearSetup {
  Values v;
  NormalEquations ne;
  LinearSetup(const ChainProblem& p, const BackendChoice& b) : v(p.initial) {
    ne.bind(p.graph, v, b.ordering == Ordering::BlockAmd);
    ne.assemble(p.graph, v);
  }
  /// A backend with the symbolic analysis and one numeric factorisation done.
  std::unique_ptr<LinearSolver> factorised(const BackendChoice& b) const {
    auto solver = make_linear_solver(b.type, b.ordering);
    solver->analyze(ne.hessian());
    solver->factorize(ne.hessian());
    return solver;
  }
};

void bm_symbolic(benchmark::State& state, BackendChoice b, int n) {
  const LinearSetup setup(problem(n), b);
  const NormalEquations& ne = setup.ne;
  for (auto _ : state) {
    auto solver = make_linear_solver(b.type, b.ordering);
    solver->analyze(ne.hessian());
    benchmark::DoNotOptimize(solver.get());
  }
}

void bm_numeric(benchmark::State& state, BackendChoice b, int n) {
  const LinearSetup setup(problem(n), b);
  const NormalEquations& ne = setup.ne;
  auto solver = setup.factorised(b);
  for (auto _ : state) benchmark::DoNotOptimize(solver->factorize(ne.hessian()).ok);
  state.counters["nnz_L"] = static_cast<double>(solver->factor_nnz());
}

// Numeric factorisation of block_cholesky against the relaxed amalgamation's zero allowance.
void bm_block_zeros(benchmark::State& state, int percent, int n) {
  const BackendChoice b{"block_cholesky", LinearSolverType::BlockCholesky, Ordering::BlockAmd};
  const LinearSetup setup(problem(n), b);
  BlockCholeskySolver solver(Ordering::BlockAmd);
  solver.max_zero_fraction = percent / 100.0;
  solver.analyze(setup.ne.hessian());
  for (auto _ : state) benchmark::DoNotOptimize(solver.factorize(setup.ne.hessian()).ok);
  state.counters["nnz_L"] = static_cast<double>(solver.factor_nnz());
  state.counters["supernodes"] = solver.num_supernodes();
}

void bm_solve(benchmark::State& state, BackendChoice b, int n) {
  const LinearSetup setup(problem(n), b);
  const NormalEquations& ne = setup.ne;
  auto solver = setup.factorised(b);
  std::vector<double> x(ne.n());
  for (auto _ : state) {
    solver->solve(ne.gradient().data(), x.data());
    benchmark::DoNotOptimize(x.data());
  }
}

// One optimiser iteration (damping, numeric factorisation, solve, linearisation at the trial
// point, step acceptance) in steady state: each benchmark repetition runs 4 iterations from the
// same start and reports (manual time) the mean of iterations 2-4 as measured by the optimiser.
// allocs_per_iter counts heap allocations (operator new and SuiteSparse's malloc) made between
// the ends of consecutive iterations, i.e. inside iterations 2-4.
void bm_iteration(benchmark::State& state, BackendChoice b, OptimizerType type, int n) {
  const auto& p = problem(n);
  Values v = p.initial;
  OptimizerSettings s;
  s.linear_solver = b.type;
  s.ordering = b.ordering;
  s.check_rank = false;
  s.max_iterations = 4;
  s.relative_cost_tolerance = 0;
  s.step_tolerance = 0;
  s.gradient_tolerance = 0;
  long allocs = 0, counted = 0, last_count = 0;
  int seen = 0;
  double it_time = 0;
  s.callback = [&](const IterationSummary& is) {
    const long now = allocation_count().load();
    if (seen++ > 0) {
      allocs += now - last_count;
      ++counted;
      it_time += is.total_s;
    }
    last_count = now;
  };
  Optimizer opt(type, s);
  opt.optimize(p.graph, v);  // binds, analyses, warms up
  double cost = 0;
  for (auto _ : state) {
    v.assign_data(p.initial);
    seen = 0;
    it_time = 0;
    const long counted_before = counted;
    cost = opt.optimize(p.graph, v).final_cost;
    state.SetIterationTime(it_time / static_cast<double>(std::max(1L, counted - counted_before)));
  }
  state.counters["allocs_per_iter"] = counted ? static_cast<double>(allocs) / static_cast<double>(counted) : -1.0;
  state.counters["cost_after_4"] = cost;
}

void bm_canyon_solve(benchmark::State& state, int n) {
  const auto& p = problem(n);
  OptimizerSummary sum;
  for (auto _ : state) {
    state.PauseTiming();
    Values v = p.initial;
    state.ResumeTiming();
    OptimizerSettings s;
    s.check_rank = false;
    s.relative_cost_tolerance = 1e-10;
    s.threads = 1;  // as Ceres
    sum = Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(p.graph, v);
  }
  state.counters["iterations"] = static_cast<double>(sum.iterations.size());
  state.counters["initial_cost"] = sum.initial_cost;
  state.counters["final_cost"] = sum.final_cost;
}

}  // namespace

void register_ceres_benchmarks(const std::vector<int>& sizes);
void register_gnss_graph_benchmarks();
void register_smoother_gnss_benchmarks();

int main(int argc, char** argv) {
  install_suitesparse_counter();
  const std::vector<int> sizes{1000, 3600, 10000, 100000};
  for (int n : sizes) {
    benchmark::RegisterBenchmark(("assembly/" + std::to_string(n)).c_str(), bm_assembly, n)->Unit(benchmark::kMillisecond);
    for (const auto& b : kBackends) {
      if (n == 100000 && b.type == LinearSolverType::EigenSimplicialLDLT) continue;
      const std::string suffix = std::string(b.name) + "/" + std::to_string(n);
      benchmark::RegisterBenchmark(("symbolic/" + suffix).c_str(), bm_symbolic, b, n)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("numeric/" + suffix).c_str(), bm_numeric, b, n)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("solve/" + suffix).c_str(), bm_solve, b, n)->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("lm_iteration/" + suffix).c_str(), bm_iteration, b, OptimizerType::LevenbergMarquardt, n)
          ->UseManualTime()->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("gn_iteration/" + suffix).c_str(), bm_iteration, b, OptimizerType::GaussNewton, n)
          ->UseManualTime()->Unit(benchmark::kMillisecond);
    }
    if (n == 3600)
      for (int percent : {0, 5, 10, 20, 30, 50})
        benchmark::RegisterBenchmark(("block_cholesky_zeros/" + std::to_string(percent) + "/" + std::to_string(n)).c_str(),
                                     bm_block_zeros, percent, n)
            ->Unit(benchmark::kMillisecond);
    auto* cs = benchmark::RegisterBenchmark(("canyon_solve/" + std::to_string(n)).c_str(), bm_canyon_solve, n)->Unit(benchmark::kMillisecond);
    if (n >= 100000) cs->Iterations(1);
  }
  register_ceres_benchmarks(sizes);
  register_gnss_graph_benchmarks();
  register_smoother_gnss_benchmarks();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
