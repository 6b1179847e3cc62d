// SPDX-License-Identifier: MIT
#pragma once
// A canyon factor graph as a Ceres problem, solved the way the batch benchmarks compare: each
// Ceres cost function calls the canyon factor's own linearize() (same whitened residuals, same
// analytic Jacobians), a Huber-kernelled factor gets ceres::HuberLoss with the same k, and Ceres
// runs SPARSE_NORMAL_CHOLESKY over SuiteSparse, Levenberg-Marquardt, one thread, with canyon's
// default tolerances. Only built when Ceres is found (CANYON_HAVE_CERES).
#ifdef CANYON_HAVE_CERES
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include <canyon/factors.hpp>

namespace canyon::bench {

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
      canyon::detail::static_for<F::arity>([&](auto I) {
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

/// Adds every live factor of type F of `g` to `problem`, its parameter blocks in `v`'s storage.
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

/// The solver options of every Ceres benchmark (see the top of this file).
inline ceres::Solver::Options ceres_options() {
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
  return o;
}

/// Builds the Ceres problem of the GNSS factors of `g` (pseudorange, Doppler, CV, clock bias, drift
/// walk, smoothness) over `v` and solves it; throws canyon::Error when `g` holds another factor type.
inline ceres::Solver::Summary solve_gnss_with_ceres(const FactorGraph& g, Values& v) {
  ceres::Problem problem;
  add_all<PseudorangeFactor>(problem, g, v);
  add_all<DopplerFactor>(problem, g, v);
  add_all<ConstantVelocityFactor>(problem, g, v);
  add_all<ClockBiasFactor>(problem, g, v);
  add_all<BetweenFactor<ClockDrift>>(problem, g, v);
  add_all<SmoothnessFactor>(problem, g, v);
  if (static_cast<std::size_t>(problem.NumResidualBlocks()) != g.size())
    throw Error("solve_gnss_with_ceres: the graph has " + std::to_string(g.size()) + " factors, " +
                std::to_string(problem.NumResidualBlocks()) + " of the types the Ceres problem knows");
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_options(), &problem, &summary);
  return summary;
}

}  // namespace canyon::bench
#endif
