// SPDX-License-Identifier: MIT
// ceres_solve/<N>: the identical chain problem solved by Ceres Solver (SPARSE_NORMAL_CHOLESKY over
// SuiteSparse, Levenberg-Marquardt, one thread), with the same whitened residuals and analytic
// Jacobians (each Ceres cost function calls the canyon factor's own linearize()) and the same
// Huber loss, so that the ratio canyon/Ceres measures the solvers and not the models.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "chain_problem.hpp"

#include "ceres_problem.hpp"

#ifdef CANYON_HAVE_CERES

using namespace canyon;
using namespace canyon::bench;

namespace {

void bm_ceres_solve(benchmark::State& state, int n) {
  const ChainProblem p = make_chain_problem(n);
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    state.PauseTiming();
    Values v = p.initial;
    ceres::Problem problem;
    state.ResumeTiming();
    add_all<PseudorangeFactor>(problem, p.graph, v);
    add_all<DopplerFactor>(problem, p.graph, v);
    add_all<ConstantVelocityFactor>(problem, p.graph, v);
    add_all<ClockBiasFactor>(problem, p.graph, v);
    add_all<BetweenFactor<ClockDrift>>(problem, p.graph, v);
    ceres::Solve(ceres_options(), &problem, &summary);
  }
  state.counters["iterations"] = static_cast<double>(summary.iterations.size() - 1);
  state.counters["initial_cost"] = summary.initial_cost;
  state.counters["final_cost"] = summary.final_cost;
}

}  // namespace

void register_ceres_benchmarks(const std::vector<int>& sizes) {
  for (int n : sizes) {
    auto* b = benchmark::RegisterBenchmark(("ceres_solve/" + std::to_string(n)).c_str(), bm_ceres_solve, n)->Unit(benchmark::kMillisecond);
    if (n >= 100000) b->Iterations(1);
  }
}
#else
void register_ceres_benchmarks(const std::vector<int>&) {}
#endif
