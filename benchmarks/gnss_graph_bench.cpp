// SPDX-License-Identifier: MIT
// Batch solves of realistic GNSS graphs (gnss_graph_problem.hpp) by canyon and by Ceres, and the
// assembly's scaling with threads (assembly_gnss_threads/<T>/3600):
//   canyon_solve_gnss/<N>, ceres_solve_gnss/<N> : the simulated dense-urban walk, N epochs
//   canyon_solve_smartloc, ceres_solve_smartloc : the smartLoc Berlin Potsdamer Platz drive
// Both start from the same values and report iterations, initial_cost and final_cost. canyon's
// also report its setup: bind_ms (NormalEquations::bind: the variable layout, the block AMD
// ordering and the Hessian pattern, timed on its own after the solves), symbolic_ms (the linear
// solver's symbolic analysis inside the solve), solve_ms (the whole optimize()) and
// setup_share = (bind_ms + symbolic_ms) / solve_ms; and, summed over the LM iterations, their time
// (iterations_ms), numeric factorisations (numeric_ms) and linearisations (assembly_ms).
#include <chrono>
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "ceres_problem.hpp"
#include "gnss_graph_problem.hpp"

using namespace canyon;
using namespace canyon::bench;

namespace {

const std::string kNav = std::string(CANYON_DATA_DIR) + "/nagoya-septentrio-static/base.nav";
const std::string kSmartLoc = std::string(CANYON_DATA_DIR) + "/smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz";

/// The problem of `n` epochs (0: the smartLoc drive), built once per process.
const GnssGraphProblem& gnss_problem(int n) {
  static std::map<int, std::unique_ptr<GnssGraphProblem>> cache;
  auto& p = cache[n];
  if (!p) p = std::make_unique<GnssGraphProblem>(n > 0 ? make_simulated_gnss_problem(n, kNav) : make_smartloc_problem(kSmartLoc));
  return *p;
}

void problem_counters(benchmark::State& state, const GnssGraphProblem& p) {
  state.counters["epochs"] = p.epochs;
  state.counters["factors"] = static_cast<double>(p.graph.size());
  state.counters["satellites_per_epoch"] = p.satellites_per_epoch;
  if (std::isfinite(p.nlos_fraction)) state.counters["nlos_fraction"] = p.nlos_fraction;
}

void bm_canyon_solve_gnss(benchmark::State& state, int n) {
  const GnssGraphProblem& p = gnss_problem(n);
  OptimizerSettings s;
  s.check_rank = false;
  s.relative_cost_tolerance = 1e-10;
  s.threads = 1;
  OptimizerSummary sum;
  for (auto _ : state) {
    state.PauseTiming();
    Values v = p.initial;
    state.ResumeTiming();
    sum = Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(p.graph, v);
  }
  using clock = std::chrono::steady_clock;
  NormalEquations ne;
  ne.set_threads(1);
  const auto t0 = clock::now();
  ne.bind(p.graph, p.initial, true);
  const double bind_s = std::chrono::duration<double>(clock::now() - t0).count();
  problem_counters(state, p);
  state.counters["iterations"] = static_cast<double>(sum.iterations.size());
  state.counters["initial_cost"] = sum.initial_cost;
  state.counters["final_cost"] = sum.final_cost;
  state.counters["bind_ms"] = bind_s * 1e3;
  state.counters["symbolic_ms"] = sum.symbolic_s * 1e3;
  state.counters["solve_ms"] = sum.total_s * 1e3;
  state.counters["setup_share"] = (bind_s + sum.symbolic_s) / sum.total_s;
  double iterations_s = 0, numeric_s = 0, assembly_s = 0;
  for (const IterationSummary& is : sum.iterations) {
    iterations_s += is.total_s;
    numeric_s += is.numeric_s;
    assembly_s += is.assembly_s;
  }
  state.counters["iterations_ms"] = iterations_s * 1e3;
  state.counters["numeric_ms"] = numeric_s * 1e3;
  state.counters["assembly_ms"] = assembly_s * 1e3;
}

/// One assembly of the linearised system (Jacobians, Hessian and gradient) of the realistic graph with
/// `threads` threads: what OptimizerSettings::threads parallelises. The machine's core count is in
/// the benchmark's context; more threads than cores only measures the scheduler.
void bm_assembly_gnss_threads(benchmark::State& state, int threads, int n) {
  const GnssGraphProblem& p = gnss_problem(n);
  NormalEquations ne;
  ne.set_threads(threads);
  ne.bind(p.graph, p.initial, true);
  double c = ne.assemble(p.graph, p.initial);  // workers started, buffers sized
  for (auto _ : state) benchmark::DoNotOptimize(c = ne.assemble(p.graph, p.initial));
  problem_counters(state, p);
  state.counters["threads"] = threads;
  state.counters["cost"] = c;
}

#ifdef CANYON_HAVE_CERES
void bm_ceres_solve_gnss(benchmark::State& state, int n) {
  const GnssGraphProblem& p = gnss_problem(n);
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    state.PauseTiming();
    Values v = p.initial;
    state.ResumeTiming();
    summary = solve_gnss_with_ceres(p.graph, v);
  }
  problem_counters(state, p);
  state.counters["iterations"] = static_cast<double>(summary.iterations.size() - 1);
  state.counters["initial_cost"] = summary.initial_cost;
  state.counters["final_cost"] = summary.final_cost;
}
#endif

}  // namespace

void register_gnss_graph_benchmarks() {
  for (int threads : {1, 2, 4})
    benchmark::RegisterBenchmark(("assembly_gnss_threads/" + std::to_string(threads) + "/3600").c_str(),
                                 bm_assembly_gnss_threads, threads, 3600)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  for (int n : {600, 3600, 36000, 0}) {
    const std::string suffix = n > 0 ? "_gnss/" + std::to_string(n) : "_smartloc";
    auto* c = benchmark::RegisterBenchmark(("canyon_solve" + suffix).c_str(), bm_canyon_solve_gnss, n)->Unit(benchmark::kMillisecond);
    if (n >= 36000) c->Iterations(1);
#ifdef CANYON_HAVE_CERES
    auto* r = benchmark::RegisterBenchmark(("ceres_solve" + suffix).c_str(), bm_ceres_solve_gnss, n)->Unit(benchmark::kMillisecond);
    if (n >= 36000) r->Iterations(1);
#endif
  }
}
