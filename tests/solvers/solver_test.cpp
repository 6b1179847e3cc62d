// SPDX-License-Identifier: MIT
// Solver tests: closed-form linear problems, a nonlinear localisation, robust kernels, backend
// agreement, rank-deficiency messages and structural changes between solves.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;

namespace {

struct LinearProblem {
  FactorGraph graph;
  Values initial;
  Eigen::VectorXd closed_form;  // stacked (x0, x1, ...) solution of the weighted LS problem
  double lambda_min = 0;        // smallest eigenvalue of the information matrix AᵀA
};

// A random chain of 3-D points with full-covariance priors and between factors. The closed form
// is computed independently: stack the whitened rows A x = b by hand and solve with QR.
LinearProblem make_linear_problem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N01;
  LinearProblem p;
  std::vector<Eigen::MatrixXd> rows_A;
  std::vector<Eigen::VectorXd> rows_b;
  const int dim = 3 * n;
  auto random_cov = [&] {
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i) = N01(rng);
    return Eigen::Matrix3d(M * M.transpose() + 0.5 * Eigen::Matrix3d::Identity());
  };
  auto add_rows = [&](const Eigen::Matrix3d& cov, int i0, int i1, const Eigen::Vector3d& z) {
    // e = x_i1 − x_i0 − z (or x_i1 − z for a prior): whitened by L⁻¹ with LLᵀ = Σ
    const Eigen::Matrix3d Winv = cov.llt().matrixL();
    const Eigen::Matrix3d W = Winv.inverse();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, dim);
    A.block<3, 3>(0, 3 * i1) = W;
    if (i0 >= 0) A.block<3, 3>(0, 3 * i0) = -W;
    rows_A.push_back(A);
    rows_b.push_back(W * z);
  };
  for (int i = 0; i < n; ++i) {
    p.initial.insert(Key<Point3>(i), Eigen::Vector3d(N01(rng), N01(rng), N01(rng)) * 10.0);
    if (i % 4 == 0) {
      const Eigen::Matrix3d c = random_cov();
      const Eigen::Vector3d z(N01(rng), N01(rng), N01(rng));
      p.graph.add(PriorFactor<Point3>(Key<Point3>(i), z, NoiseModel<3>::covariance(c)));
      add_rows(c, -1, i, z);
    }
    if (i > 0) {
      const Eigen::Matrix3d c = random_cov();
      const Eigen::Vector3d z(N01(rng), N01(rng), N01(rng));
      p.graph.add(BetweenFactor<Point3>(Key<Point3>(i - 1), Key<Point3>(i), z, NoiseModel<3>::covariance(c)));
      add_rows(c, i - 1, i, z);
    }
  }
  Eigen::MatrixXd A(3 * rows_A.size(), dim);
  Eigen::VectorXd b(3 * rows_b.size());
  for (std::size_t k = 0; k < rows_A.size(); ++k) {
    A.middleRows(3 * k, 3) = rows_A[k];
    b.segment(3 * k, 3) = rows_b[k];
  }
  p.closed_form = A.colPivHouseholderQr().solve(b);
  p.lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A.transpose() * A).eigenvalues().minCoeff();
  return p;
}

Eigen::VectorXd stacked(const Values& v, int n) {
  Eigen::VectorXd x(3 * n);
  for (int i = 0; i < n; ++i) x.segment<3>(3 * i) = v.get(Key<Point3>(i));
  return x;
}

}  // namespace

class BackendTest : public ::testing::TestWithParam<std::tuple<LinearSolverType, Ordering>> {};

TEST_P(BackendTest, LinearGaussianMatchesClosedForm) {
  auto [type, ordering] = GetParam();
  auto p = make_linear_problem(60, 7);
  OptimizerSettings s;
  s.linear_solver = type;
  s.ordering = ordering;
  Values v = p.initial;
  const auto sum = Optimizer(OptimizerType::GaussNewton, s).optimize(p.graph, v);
  // One GN step solves a linear problem exactly; a second confirms (zero step).
  EXPECT_LE(sum.iterations.size(), 3u) << sum.report();
  const Eigen::VectorXd x = stacked(v, 60);
  EXPECT_LT((x - p.closed_form).cwiseAbs().maxCoeff(), 1e-9) << to_string(type) << "/" << to_string(ordering);
  // LM reaches the same minimum, as far as a cost comparison can tell: LM accepts a step only if
  // the computed cost F decreases, and F is known to a few ulps, so near x* (F − F* = ½ δᵀHδ) it
  // cannot resolve an error δ below √(2 k ε F* / λ_min(H)). Observed: 2.4e-8 with clang -O1, < 1e-9
  // with gcc -O3, against a bound of 1.3e-6 (k = 16 ulps, λ_min = 0.032, F* = 7.38) for this chain.
  Values v2 = p.initial;
  s.relative_cost_tolerance = 1e-15;
  s.step_tolerance = 1e-14;
  const auto lm = Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(p.graph, v2);
  const double resolvable =
      std::sqrt(2.0 * 16.0 * std::numeric_limits<double>::epsilon() * lm.final_cost / p.lambda_min);
  EXPECT_LT((stacked(v2, 60) - p.closed_form).cwiseAbs().maxCoeff(), resolvable) << to_string(type) << "/" << to_string(ordering);
}

INSTANTIATE_TEST_SUITE_P(
    AllBackends, BackendTest,
    ::testing::Values(std::make_tuple(LinearSolverType::CholmodAuto, Ordering::Amd),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::Amd),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::BlockAmd),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::Colamd),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::Metis),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::Nesdis),
                      std::make_tuple(LinearSolverType::CholmodSupernodal, Ordering::Natural),
                      std::make_tuple(LinearSolverType::CholmodSimplicial, Ordering::Amd),
                      std::make_tuple(LinearSolverType::CholmodSimplicial, Ordering::Natural),
                      std::make_tuple(LinearSolverType::EigenSimplicialLDLT, Ordering::Amd),
                      std::make_tuple(LinearSolverType::EigenSimplicialLDLT, Ordering::Natural),
                      std::make_tuple(LinearSolverType::DenseLDLT, Ordering::Natural),
                      std::make_tuple(LinearSolverType::BlockCholesky, Ordering::BlockAmd),
                      std::make_tuple(LinearSolverType::BlockCholesky, Ordering::Natural)));

namespace {
// Localise 30 points in 2-D from ranges to 6 beacons and distances between neighbours.
struct RangeProblem {
  FactorGraph graph;
  Values initial;
  std::vector<Eigen::Vector2d> truth;
};
RangeProblem make_range_problem(unsigned seed, double outlier_fraction, RobustKernel kernel, double start_offset) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U(0, 1);
  const std::vector<Eigen::Vector2d> beacons{{0, 0},    {100, 0},  {0, 100}, {100, 100}, {50, -40},
                                             {-40, 50}, {140, 50}, {50, 140}, {-30, -30}, {130, 130}};
  const int n_out = static_cast<int>(std::lround(outlier_fraction * beacons.size()));
  RangeProblem p;
  const double sigma = 0.1;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d t(10 + 2.5 * i, 30 + 10 * std::sin(0.3 * i));
    p.truth.push_back(t);
    p.initial.insert(Key<Point2>(i), Eigen::Vector2d(t + Eigen::Vector2d(start_offset, -0.7 * start_offset)));
    // exactly outlier_fraction of each point's ranges are gross outliers (NLOS-like: too long)
    std::vector<int> order(beacons.size());
    for (std::size_t b = 0; b < order.size(); ++b) order[b] = static_cast<int>(b);
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t b = 0; b < beacons.size(); ++b) {
      double r = (t - beacons[b]).norm() + sigma * N01(rng);
      if (std::find(order.begin(), order.begin() + n_out, static_cast<int>(b)) != order.begin() + n_out)
        r += 20.0 + 30.0 * U(rng);
      p.graph.emplace<RangeFactor>(Key<Point2>(i), beacons[b], r, sigma, kernel);
    }
  }
  return p;
}
double max_error(const RangeProblem& p, const Values& v) {
  double e = 0;
  for (int i = 0; i < 30; ++i) e = std::max(e, (v.get(Key<Point2>(i)) - p.truth[i]).norm());
  return e;
}
}  // namespace

TEST(Solvers, RangeLocalisationConvergesFromFarStart) {
  // Start 80 m off (the beacons span 100 m): GN may fail from here, LM must not.
  auto p = make_range_problem(3, 0.0, RobustKernel::none(), 80.0);
  Values v = p.initial;
  const auto sum = optimize_levenberg_marquardt(p.graph, v);
  EXPECT_TRUE(sum.converged()) << sum.report();
  // 6 ranges of σ = 0.1 m per point: errors of a few σ at most.
  EXPECT_LT(max_error(p, v), 0.5) << sum.report();
  // At the minimum, 2F is χ² with 300 − 60 = 240 degrees of freedom: mean 240, sd 22.
  EXPECT_LT(2.0 * sum.final_cost, 240.0 + 4 * 22.0) << sum.report();
  // Iterations are recorded with decreasing accepted cost.
  double last = sum.initial_cost;
  for (const auto& it : sum.iterations)
    if (it.accepted) {
      EXPECT_LE(it.cost, last);
      last = it.cost;
    }
}

TEST(Solvers, RobustKernelsResistTwentyPercentOutliers) {
  auto plain = make_range_problem(11, 0.2, RobustKernel::none(), 3.0);
  Values v = plain.initial;
  optimize_levenberg_marquardt(plain.graph, v);
  const double plain_err = max_error(plain, v);
  EXPECT_GT(plain_err, 2.0) << "least squares should be pulled off by 20 % outliers";
  for (auto kernel : {RobustKernel::cauchy(2.0), RobustKernel::geman_mcclure(2.0), RobustKernel::tukey(4.0),
                      RobustKernel::dcs(2.0), RobustKernel::huber(1.345)}) {
    auto p = make_range_problem(11, 0.2, kernel, 3.0);
    // Start where a user would: at the least-squares solution. The strongly redescending kernels
    // (Tukey, whose weight is zero beyond 4σ, Geman-McClure and DCS with k = 2σ) give every
    // residual almost no weight that far from the truth and stall; as in graduated schemes they
    // start from the Cauchy solution.
    Values w = v;
    if (kernel.kind() == KernelKind::Tukey || kernel.kind() == KernelKind::GemanMcClure ||
        kernel.kind() == KernelKind::DCS) {
      auto pc = make_range_problem(11, 0.2, RobustKernel::cauchy(2.0), 3.0);
      optimize_levenberg_marquardt(pc.graph, w);
    }
    const auto sum = optimize_levenberg_marquardt(p.graph, w);
    // Redescending kernels reject the outliers: errors back at the noise level (σ = 0.1 m,
    // 8 inliers per point, so a few σ at most). Huber only bounds their influence.
    const double tol = kernel.kind() == KernelKind::Huber ? 0.35 * plain_err : 0.5;
    EXPECT_LT(max_error(p, w), tol) << kernel_name(kernel.kind()) << "\n" << sum.report();
  }
}

TEST(Solvers, AllBackendsAgreeOnNonlinearProblem) {
  auto p = make_range_problem(5, 0.1, RobustKernel::cauchy(2.0), 5.0);
  // Converge fully, so that the comparison measures the backends and not the stopping point.
  std::vector<Values> results;
  for (auto type : all_backends()) {
    OptimizerSettings s;
    s.linear_solver = type;
    s.relative_cost_tolerance = 0;
    s.step_tolerance = 1e-14;
    s.gradient_tolerance = 1e-13;
    s.max_iterations = 200;
    Values v = p.initial;
    Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(p.graph, v);
    results.push_back(v);
  }
  for (std::size_t b = 1; b < results.size(); ++b)
    for (int i = 0; i < 30; ++i)
      EXPECT_LT((results[b].get(Key<Point2>(i)) - results[0].get(Key<Point2>(i))).cwiseAbs().maxCoeff(), 1e-8)
          << to_string(all_backends()[b]);
}

// Each backend's header registers its types with make_linear_solver (test_problems.hpp includes
// canyon/engine.hpp, which includes them all); a type whose header no file includes is refused with
// the header to include, not run with another backend.
TEST(Solvers, MakeLinearSolverHasEveryBackendAndNamesTheHeaderOfAMissingOne) {
  for (auto type : all_backends()) {
    const auto solver = make_linear_solver(type, Ordering::BlockAmd);
    ASSERT_NE(solver, nullptr) << to_string(type);
  }
  auto& factories = detail::linear_solver_factories();
  const auto cholmod = static_cast<std::size_t>(LinearSolverType::CholmodSupernodal);
  const detail::LinearSolverFactory saved = factories[cholmod];
  factories[cholmod] = nullptr;  // as in a program that never includes cholmod_solver.hpp
  try {
    make_linear_solver(LinearSolverType::CholmodSupernodal, Ordering::Amd);
    ADD_FAILURE() << "a backend without its factory was made";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("#include <canyon/linear/cholmod_solver.hpp>"), std::string::npos) << e.what();
  }
  factories[cholmod] = saved;
  EXPECT_NE(make_linear_solver(LinearSolverType::BlockCholesky, Ordering::BlockAmd), nullptr);  // always there
}

TEST(Solvers, RankDeficiencyNamesTheVariable) {
  // Point 0 is fixed by a prior; point 1 only by one distance: its direction is free.
  // Point 2 by two ranges that determine it. The error must name Point2(1).
  for (auto type : all_backends()) {
    FactorGraph g;
    Values v;
    v.insert(Key<Point2>(0), Eigen::Vector2d(0, 0));
    v.insert(Key<Point2>(1), Eigen::Vector2d(3, 0.5));
    v.insert(Key<Point2>(2), Eigen::Vector2d(5, 5));
    g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(0.1)));
    g.emplace<DistanceFactor>(Key<Point2>(0), Key<Point2>(1), 3.0, 0.1);
    g.emplace<RangeFactor>(Key<Point2>(2), Eigen::Vector2d(0, 0), 7.0, 0.1);
    g.emplace<RangeFactor>(Key<Point2>(2), Eigen::Vector2d(10, 0), 7.0, 0.1);
    expect_indeterminate(g, v, type, Key<Point2>(1).raw(), "Point2(1)");
  }
}

TEST(Solvers, MissingAndUntouchedVariablesAreNamed) {
  FactorGraph g;
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(0, 0));
  g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(1, 1), NoiseModel<2>::isotropic(1)));
  g.emplace<RangeFactor>(Key<Point2>(9), Eigen::Vector2d(0, 0), 1.0, 0.1);
  try {
    optimize_gauss_newton(g, v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(9), which is not in the Values"), std::string::npos) << e.what();
  }
  FactorGraph g2;
  Values v2;
  v2.insert(Key<Point2>(0), Eigen::Vector2d(0, 0));
  v2.insert(Key<Scalar>(4), Eigen::Matrix<double, 1, 1>(0));
  g2.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(1, 1), NoiseModel<2>::isotropic(1)));
  try {
    optimize_gauss_newton(g2, v2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("touched by no factor: Scalar(4)"), std::string::npos) << e.what();
  }
}

TEST(Solvers, AddingAndRemovingBetweenSolves) {
  // A chain grows by one point per step, an early point is later removed with its factors, and
  // each solve matches a fresh solve of the same graph.
  FactorGraph g;
  Values v;
  std::vector<std::vector<FactorId>> factors_of(20);
  Optimizer opt(OptimizerType::LevenbergMarquardt);
  std::mt19937 rng(1);
  std::normal_distribution<double> N01;
  for (int i = 0; i < 20; ++i) {
    v.insert(Key<Point2>(i), Eigen::Vector2d(i + 0.3 * N01(rng), 0.3 * N01(rng)));
    factors_of[i].push_back(g.add(PriorFactor<Point2>(Key<Point2>(i), Eigen::Vector2d(i, 0), NoiseModel<2>::isotropic(1.0))));
    if (i > 0)
      factors_of[i].push_back(g.add(BetweenFactor<Point2>(Key<Point2>(i - 1), Key<Point2>(i), Eigen::Vector2d(1, 0.1),
                                                          NoiseModel<2>::isotropic(0.1))));
    const auto sum = opt.optimize(g, v);
    EXPECT_EQ(sum.num_symbolic, 1) << "structure changed: one analysis";
    Values fresh = v;
    Optimizer(OptimizerType::LevenbergMarquardt).optimize(g, fresh);
    for (int k = 0; k <= i; ++k) EXPECT_LT((fresh.get(Key<Point2>(k)) - v.get(Key<Point2>(k))).norm(), 1e-6);
  }
  // Same structure, new numbers: no new symbolic analysis.
  v.update(Key<Point2>(3), Eigen::Vector2d(10, 10));
  EXPECT_EQ(opt.optimize(g, v).num_symbolic, 0);
  // Remove point 0 and its factors, plus the between factor to point 1.
  for (auto id : factors_of[0]) g.remove(id);
  g.remove(factors_of[1][1]);
  v.erase(Key<Point2>(0));
  const auto sum = opt.optimize(g, v);
  EXPECT_EQ(sum.num_symbolic, 1);
  EXPECT_EQ(sum.num_variables, 19);
  EXPECT_TRUE(sum.converged());
  // Removing a variable but keeping a factor on it is caught and named.
  v.erase(Key<Point2>(5));
  EXPECT_THROW(opt.optimize(g, v), Error);
}

TEST(Solvers, SummaryReportsIterations) {
  auto p = make_range_problem(3, 0.0, RobustKernel::none(), 5.0);
  Values v = p.initial;
  const auto sum = optimize_levenberg_marquardt(p.graph, v);
  ASSERT_FALSE(sum.iterations.empty());
  EXPECT_EQ(sum.num_variables, 30);
  EXPECT_EQ(sum.num_factors, 300);
  EXPECT_GT(sum.factor_nnz, 0);
  const std::string r = sum.report();
  EXPECT_NE(r.find("levenberg_marquardt/block_cholesky/block_amd"), std::string::npos) << r;
  EXPECT_NE(r.find("final cost"), std::string::npos);
}

// The multi-threaded assembly (graphs of >= 20 000 factors) gives the serial system up to rounding,
// and the same solution, for any thread count (3 and 5 do not divide the factor counts evenly).
TEST(Solvers, ParallelAssemblyEqualsSerial) {
  std::mt19937 rng(9);
  std::normal_distribution<double> N01;
  FactorGraph g;
  Values v;
  const int n = 12000;
  for (int i = 0; i < n; ++i) {
    v.insert(Key<Point2>(i), Eigen::Vector2d(i + N01(rng), N01(rng)));
    g.emplace<RangeFactor>(Key<Point2>(i), Eigen::Vector2d(i - 5.0, 30.0), std::hypot(5.0, 30.0) + 0.1 * N01(rng), 0.1,
                           RobustKernel::cauchy(2.0));
    if (i > 0) g.emplace<DistanceFactor>(Key<Point2>(i - 1), Key<Point2>(i), 1.0, 0.05);
    if (i % 10 == 0) g.add(PriorFactor<Point2>(Key<Point2>(i), Eigen::Vector2d(i, 0), NoiseModel<2>::isotropic(1.0)));
  }
  ASSERT_GE(g.size(), 20000u);
  NormalEquations serial;
  serial.set_threads(1);
  serial.bind(g, v, true);
  const double c1 = serial.assemble(g, v);
  const auto H1 = serial.hessian();
  OptimizerSettings s1;
  s1.threads = 1;
  Values v1 = v;
  Optimizer(OptimizerType::LevenbergMarquardt, s1).optimize(g, v1);
  for (int threads : {2, 3, 5}) {
    NormalEquations parallel;
    parallel.set_threads(threads);
    EXPECT_EQ(parallel.threads(), threads);
    parallel.bind(g, v, true);
    for (int round = 0; round < 2; ++round) {  // the second reuses the workers and their buffers
      const double c2 = parallel.assemble(g, v);
      EXPECT_NEAR(c1, c2, 1e-9 * c1) << threads;
      const auto H2 = parallel.hessian();
      ASSERT_EQ(H1.nnz(), H2.nnz());
      double hmax = 0, dmax = 0;
      for (int k = 0; k < H1.nnz(); ++k) {
        hmax = std::max(hmax, std::abs(H1.values[k]));
        dmax = std::max(dmax, std::abs(H1.values[k] - H2.values[k]));
      }
      EXPECT_LE(dmax, 1e-12 * hmax) << threads;  // only the order of the additions differs
      for (int j = 0; j < serial.n(); ++j) EXPECT_NEAR(serial.gradient()[j], parallel.gradient()[j], 1e-9) << threads;
    }
    OptimizerSettings s2;
    s2.threads = threads;
    Values v2 = v;
    Optimizer(OptimizerType::LevenbergMarquardt, s2).optimize(g, v2);
    double diff = 0;
    for (int i = 0; i < n; ++i) diff = std::max(diff, (v1.get(Key<Point2>(i)) - v2.get(Key<Point2>(i))).norm());
    EXPECT_LT(diff, 1e-6) << threads;
  }
}
