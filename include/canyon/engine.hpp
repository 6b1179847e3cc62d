// SPDX-License-Identifier: MIT
#pragma once
/// \file engine.hpp
/// The factor-graph engine: variables, keys, values, factors, noise models and robust kernels
/// (core/), the normal equations and their backends (linear/), Gauss-Newton and
/// Levenberg-Marquardt with marginals (solvers/), the incremental and fixed-lag smoothers
/// (smoothers/). Knows nothing of GNSS. Component canyon::engine (Eigen, CHOLMOD, Threads).

#include <canyon/core/autodiff_factor.hpp>
#include <canyon/core/dynamic_factor.hpp>
#include <canyon/core/factor.hpp>
#include <canyon/core/factor_graph.hpp>
#include <canyon/core/key.hpp>
#include <canyon/core/linear_prior_factor.hpp>
#include <canyon/core/noise_model.hpp>
#include <canyon/core/prior_factor.hpp>
#include <canyon/core/robust_kernel.hpp>
#include <canyon/core/values.hpp>
#include <canyon/core/variable.hpp>
#include <canyon/linear/block_cholesky.hpp>
#include <canyon/linear/cholmod_solver.hpp>
#include <canyon/linear/eigen_solver.hpp>
#include <canyon/linear/linear_solver.hpp>
#include <canyon/linear/make_linear_solver.hpp>
#include <canyon/linear/normal_equations.hpp>
#include <canyon/solvers/marginalization.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>
#include <canyon/solvers/optimizer_summary.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>
#include <canyon/util/block_pool.hpp>
#include <canyon/util/error.hpp>
#include <canyon/util/huge_page_allocator.hpp>
