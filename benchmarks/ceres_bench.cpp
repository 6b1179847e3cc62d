// SPDX-License-Identifier: MIT
// ceres_solve/<N>: the identical chain problem solved by Ceres Solver (SPARSE_NORMAL_CHOLESKY over
// SuiteSparse, Levenberg-Marquardt, one thread), with the same whitened residuals and analytic
// Jacobians (each Ceres cost function calls the canyon factor's own linearize()) and the same
// Huber loss, so that the ratio canyon/Ceres measures the solvers and not the models.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "chain_problem.hpp"

#ifdef CANYON_HAVE_CERES
#include <ceres/ceres.h>

using namespace canyon;
using namespace canyon::bench;

namespace {

template <class F>
class FactorCost final : public ceres::CostFunction {
 public:
  explicit FactorCost(const F& f) : f_(f) {
    set_num_residuals(F::residual_dim);
    for (int d : F::var_dims) mutable_parameter_block_sizes()->push_back(d);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    typename F::Residual e;
    jacobian_tuple_t<F> J;
    f_.linearize(params, e, J);
    for (int r = 0; r < F::residual_dim; ++r) residuals[r] = e[r];
    if (jacobians) {
      detail::static_for<F::arity>([&](auto I) {
        constexpr int i = static_cast<int>(decltype(I)::value);
        if (!jacobians[i]) return;
        const auto& Ji = std::get<i>(J);
        for (int r = 0; r < F::residual_dim; ++r)
          for (int c = 0; c < F::template var_dim<i>; ++c) jacobians[i][r * F::template var_dim<i> + c] = Ji(r, c);
      });
    }
    return true;
  }

 private:
  F f_;
};

template <class F>
void add_all(ceres::Problem& problem, const FactorGraph& g, Values& v) {
  const auto* store = g.factors<F>();
  if (!store) return;
  for (std::size_t i = 0; i < store->capacity(); ++i) {
    if (!store->alive(i)) continue;
    const F& f = (*store)[i];
    std::vector<double*> blocks;
    for (RawKey k : f.keys()) blocks.push_back(v.data() + v.slots()[v.checked_slot(k)].offset);
    ceres::LossFunction* loss = nullptr;
    if (f.kernel().kind() == KernelKind::Huber) loss = new ceres::HuberLoss(f.kernel().parameter());
    problem.AddResidualBlock(new FactorCost<F>(f), loss, blocks);
  }
}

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
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    o.minimizer_type = ceres::TRUST_REGION;
    o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    o.num_threads = 1;
    o.max_num_iterations = 100;
    o.function_tolerance = 1e-10;
    o.gradient_tolerance = 1e-12;
    o.parameter_tolerance = 1e-10;
    o.logging_type = ceres::SILENT;
    ceres::Solve(o, &problem, &summary);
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
