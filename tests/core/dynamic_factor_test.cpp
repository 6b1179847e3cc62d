// SPDX-License-Identifier: MIT
// Dynamic-size factors: the Jacobian harness on LinearPriorFactor and a nonlinear dynamic factor,
// assembly equal to the same model written with fixed-size factors (serial and two-thread),
// the per-factor interface, the rank check, and marginalisation into a LinearPriorFactor that
// reproduces the full problem's estimate and covariance.
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "../../benchmarks/alloc_counter.hpp"  // counts every operator new of this binary
#include "factor_testing.hpp"
#include "test_problems.hpp"

using namespace canyon;
using namespace canyon::test;

namespace {

/// A nonlinear dynamic factor on any number of 2-D points: e_k = ‖p_k − beacon‖ − r_k.
class MultiRangeFactor final : public DynamicFactor {
 public:
  MultiRangeFactor(KeyList keys, Eigen::Vector2d beacon, Eigen::VectorXd ranges, double sigma, bool wrong = false)
      : DynamicFactor(keys, Eigen::VectorXd::Constant(keys.size(), sigma)), beacon_(beacon), ranges_(std::move(ranges)),
        wrong_(wrong) {}
  MultiRangeFactor(KeyList keys, Eigen::Vector2d beacon, Eigen::VectorXd ranges, const Noise& noise)
      : DynamicFactor(keys, noise), beacon_(beacon), ranges_(std::move(ranges)), wrong_(false) {}
  void evaluate_error(const double* const* x, ErrorMap e, JacobianMap* J) const override {
    if (J) J->setZero();
    for (int k = 0; k < arity(); ++k) {
      const Eigen::Vector2d d = variable(x, k) - beacon_;
      e[k] = d.norm() - ranges_[k];
      if (J) jacobian_block(*J, k).row(k) = d.transpose() / d.norm() * (wrong_ ? 1.01 : 1.0);
    }
  }

 private:
  Eigen::Vector2d beacon_;
  Eigen::VectorXd ranges_;
  bool wrong_;
};

Eigen::MatrixXd random_matrix(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> N01;
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < M.size(); ++i) M(i) = N01(rng);
  return M;
}

Eigen::MatrixXd dense_hessian(const NormalEquations& ne) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(ne.n(), ne.n());
  const auto A = ne.hessian();
  for (int j = 0; j < A.n; ++j)
    for (int q = A.colptr[j]; q < A.colptr[j + 1]; ++q) H(A.rowidx[q], j) = H(j, A.rowidx[q]) = A.values[q];
  return H;
}

}  // namespace

TEST(DynamicFactor, JacobiansMatchTheHarness) {
  std::mt19937 rng(3);
  const KeyList keys = KeyList().add(Key<Point3>(1)).add(Key<Scalar>(2)).add(Key<Point2>(3));
  const Eigen::MatrixXd R = random_matrix(rng, 6, 6).triangularView<Eigen::Upper>();
  const LinearPriorFactor prior(keys, R + 3.0 * Eigen::MatrixXd::Identity(6, 6), random_matrix(rng, 6, 1));
  EXPECT_TRUE(canyon::testing::jacobians_match(
      prior, {Eigen::Vector3d(1, -2, 3), Eigen::Matrix<double, 1, 1>(0.5), Eigen::Vector2d(-1, 4)}));
  // A rectangular square root (2 rows on 6 unknowns), as a semi-definite marginal gives.
  const LinearPriorFactor thin(keys, random_matrix(rng, 2, 6), Eigen::VectorXd::Zero(6));
  EXPECT_EQ(thin.residual_dim(), 2);
  EXPECT_TRUE(canyon::testing::jacobians_match(
      thin, {Eigen::Vector3d(1, 2, 3), Eigen::Matrix<double, 1, 1>(-4), Eigen::Vector2d(5, 6)}));
  // A nonlinear dynamic factor: the harness passes it, and catches a wrong Jacobian.
  const KeyList pts = KeyList().add(Key<Point2>(0)).add(Key<Point2>(1)).add(Key<Point2>(2));
  const MultiRangeFactor mr(pts, Eigen::Vector2d(10, -3), Eigen::Vector3d(5, 6, 7), 0.3);
  const std::vector<Eigen::VectorXd> x{Eigen::Vector2d(1, 2), Eigen::Vector2d(-3, 4), Eigen::Vector2d(7, 7)};
  EXPECT_TRUE(canyon::testing::jacobians_match(mr, x));
  const MultiRangeFactor bad(pts, Eigen::Vector2d(10, -3), Eigen::Vector3d(5, 6, 7), 0.3, true);
  EXPECT_FALSE(canyon::testing::jacobians_match(bad, x));
  // With a full covariance the error and the Jacobian are whitened by the same W (Wᵀ W = Σ⁻¹).
  const Eigen::MatrixXd C = (Eigen::Matrix3d() << 0.5, 0.1, 0.0, 0.1, 0.4, 0.2, 0.0, 0.2, 0.9).finished();
  const MultiRangeFactor full(pts, Eigen::Vector2d(10, -3), Eigen::Vector3d(5, 6, 7),
                              DynamicFactor::Noise::covariance(C));
  EXPECT_TRUE(canyon::testing::jacobians_match(full, x));
  const double* p[3] = {x[0].data(), x[1].data(), x[2].data()};
  Eigen::VectorXd ew(3);
  full.whitened_error(p, ew.data());
  const Eigen::Matrix3d W = NoiseModel<3>::covariance(C).sqrt_information();
  const Eigen::Vector3d eu = full.error_at(p);
  EXPECT_LT((ew - W * eu).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(0.5 * ew.squaredNorm(), 0.5 * eu.dot(C.inverse() * eu), 1e-9);
}

TEST(DynamicFactor, FromInformationReproducesTheQuadraticModel) {
  std::mt19937 rng(4);
  const KeyList keys = KeyList().add(Key<Point3>(0)).add(Key<Point2>(1));
  const Eigen::MatrixXd M = random_matrix(rng, 5, 5);
  const Eigen::MatrixXd H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(5, 5);
  const Eigen::VectorXd g = random_matrix(rng, 5, 1), x0 = random_matrix(rng, 5, 1);
  const auto f = LinearPriorFactor::from_information(keys, H, g, x0);
  EXPECT_EQ(f.residual_dim(), 5);
  // ½‖e(x0 + δ)‖² − ½‖e(x0)‖² = gᵀδ + ½δᵀHδ for any δ.
  auto half_sq = [&](const Eigen::VectorXd& x) {
    const double* p[2] = {x.data(), x.data() + 3};
    Eigen::VectorXd e(f.residual_dim());
    f.whitened_error(p, e.data());
    return 0.5 * e.squaredNorm();
  };
  for (int t = 0; t < 5; ++t) {
    const Eigen::VectorXd d = random_matrix(rng, 5, 1);
    const double model = g.dot(d) + 0.5 * d.dot(H * d);
    EXPECT_NEAR(half_sq(x0 + d) - half_sq(x0), model, 1e-9 * (1.0 + std::abs(model)));
  }
  // A semi-definite H of rank 3 keeps three informed directions; g in its range.
  const Eigen::MatrixXd B = random_matrix(rng, 5, 3);
  const Eigen::MatrixXd H3 = B * B.transpose();
  const Eigen::VectorXd g3 = B * random_matrix(rng, 3, 1);
  const auto f3 = LinearPriorFactor::from_information(keys, H3, g3, x0);
  EXPECT_EQ(f3.residual_dim(), 3);
  EXPECT_LT((f3.sqrt_information().transpose() * f3.sqrt_information() - H3).cwiseAbs().maxCoeff(), 1e-9);
  // Bad input is named.
  EXPECT_THROW(LinearPriorFactor::from_information(keys, -H, g, x0), Error);
  EXPECT_THROW(LinearPriorFactor::from_information(keys, Eigen::MatrixXd::Zero(5, 5), g, x0), Error);
  EXPECT_THROW(LinearPriorFactor(keys, Eigen::MatrixXd::Identity(4, 4), Eigen::VectorXd::Zero(4)), Error);
  Eigen::MatrixXd Rn = Eigen::MatrixXd::Identity(5, 5);
  Rn(1, 2) = std::nan("");
  try {
    LinearPriorFactor(keys, Rn, Eigen::VectorXd::Zero(5));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("square-root information of a linear prior is not finite"), std::string::npos);
  }
  EXPECT_THROW(KeyList().add(Key<Point2>(1)).add(Key<Point2>(1)), Error);
}

// A graph with a dynamic factor gives the same normal equations as the same model written with
// fixed-size factors, in one thread and split over two (≥ 20 000 factors), and per factor the
// store's linearize_one/cost_one/keys_into agree with it.
TEST(DynamicFactor, AssemblyEqualsFixedSizeFactors) {
  std::mt19937 rng(5);
  std::normal_distribution<double> N01;
  const int n = 10400;
  FactorGraph fixed, dynamic;
  Values v;
  for (int i = 0; i < n; ++i) {
    v.insert(Key<Point2>(i), Eigen::Vector2d(i + N01(rng), N01(rng)));
    const Eigen::Vector2d beacon(i - 5.0, 30.0);
    const double range = std::hypot(5.0, 30.0) + 0.1 * N01(rng);
    fixed.emplace<RangeFactor>(Key<Point2>(i), beacon, range, 0.1);
    dynamic.add(MultiRangeFactor(KeyList().add(Key<Point2>(i)), beacon, Eigen::VectorXd::Constant(1, range), 0.1));
    if (i > 0) {
      // between factor with a full covariance, as a fixed factor and as a LinearPriorFactor
      const Eigen::Matrix2d C = (Eigen::Matrix2d() << 0.04, 0.01, 0.01, 0.09).finished();
      const Eigen::Vector2d z(1.0, 0.0);
      fixed.add(BetweenFactor<Point2>(Key<Point2>(i - 1), Key<Point2>(i), z, NoiseModel<2>::covariance(C)));
      const Eigen::Matrix2d W = NoiseModel<2>::covariance(C).sqrt_information();
      Eigen::MatrixXd R(2, 4);
      R << -W, W;  // e = W (x_i − x_{i−1} − z) = R ([x_{i−1}; x_i] − [0; z])
      Eigen::VectorXd mean(4);
      mean << 0, 0, z;
      // keys in the opposite order for odd i, so both orientations of the off-diagonal block occur
      if (i % 2) {
        Eigen::MatrixXd Rs(2, 4);
        Rs << W, -W;
        Eigen::VectorXd ms(4);
        ms << z, 0, 0;
        dynamic.add(LinearPriorFactor(KeyList().add(Key<Point2>(i)).add(Key<Point2>(i - 1)), Rs, ms));
      } else {
        dynamic.add(LinearPriorFactor(KeyList().add(Key<Point2>(i - 1)).add(Key<Point2>(i)), R, mean));
      }
    }
  }
  fixed.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1.0)));
  dynamic.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1.0)));
  ASSERT_GE(dynamic.size(), 20000u);
  {
    // After the first assembly, assembling (two threads) and costing allocate nothing.
    NormalEquations ne;
    const long at_bind = canyon::bench::allocation_count().load();
    ne.bind(dynamic, v, true);
    ne.assemble(dynamic, v);
    const long before = canyon::bench::allocation_count().load();
    EXPECT_GT(before - at_bind, 0) << "the counter counts (binding allocates)";
    double c = 0;
    for (int k = 0; k < 3; ++k) c += ne.assemble(dynamic, v) + ne.cost(dynamic, v.data());
    EXPECT_EQ(canyon::bench::allocation_count().load() - before, 0) << c;
  }
  for (int threads : {1, 2, 3}) {
    NormalEquations a, b;
    a.set_threads(threads);
    b.set_threads(threads);
    a.bind(fixed, v, true);
    b.bind(dynamic, v, true);
    const double ca = a.assemble(fixed, v), cb = b.assemble(dynamic, v);
    EXPECT_NEAR(ca, cb, 1e-10 * ca);
    EXPECT_NEAR(a.cost(fixed, v.data()), b.cost(dynamic, v.data()), 1e-10 * ca);
    ASSERT_EQ(a.hessian().nnz(), b.hessian().nnz());
    // Compare the diagonal and the gradient variable by variable (the layouts may differ).
    double dmax = 0, gmax = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint32_t s = v.checked_slot(Key<Point2>(i).raw());
      const int ja = a.layout().slot_col[s], jb = b.layout().slot_col[s];
      for (int c = 0; c < 2; ++c) {
        dmax = std::max(dmax, std::abs(a.hessian().values[a.diagonal_index(ja + c)] -
                                       b.hessian().values[b.diagonal_index(jb + c)]));
        gmax = std::max(gmax, std::abs(a.gradient()[ja + c] - b.gradient()[jb + c]));
      }
    }
    EXPECT_LT(dmax, 1e-8) << threads << " threads";
    EXPECT_LT(gmax, 1e-8) << threads << " threads";
  }
  // The whole systems, densely, on a short chain.
  FactorGraph fs, ds;
  Values vs;
  for (int i = 0; i < 30; ++i) vs.insert(Key<Point2>(i), v.get(Key<Point2>(i)));
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d beacon(i - 5.0, 30.0);
    fs.emplace<RangeFactor>(Key<Point2>(i), beacon, 30.0, 0.1);
    ds.add(MultiRangeFactor(KeyList().add(Key<Point2>(i)), beacon, Eigen::VectorXd::Constant(1, 30.0), 0.1));
    if (i > 1) {  // three-variable dense factors, compared below with their AᵀA added by hand
      const Eigen::MatrixXd R = random_matrix(rng, 6, 6);
      const Eigen::VectorXd m = random_matrix(rng, 6, 1);
      ds.add(LinearPriorFactor(KeyList().add(Key<Point2>(i)).add(Key<Point2>(i - 2)).add(Key<Point2>(i - 1)), R, m));
    }
  }
  NormalEquations nd;
  nd.bind(ds, vs, false);  // columns in slot order: column 2i is Point2(i)
  nd.assemble(ds, vs);
  NormalEquations nf;
  nf.bind(fs, vs, false);
  nf.assemble(fs, vs);
  Eigen::MatrixXd Hexp = dense_hessian(nf);
  Eigen::VectorXd gexp = Eigen::Map<const Eigen::VectorXd>(nf.gradient().data(), nf.n());
  const auto* store = ds.factors<LinearPriorFactor>();
  ASSERT_NE(store, nullptr);
  EXPECT_FALSE(store->uniform_shape());
  for (std::size_t f = 0; f < store->capacity(); ++f) {
    const LinearPriorFactor& p = (*store)[f];
    ASSERT_EQ(store->arity_of(f), 3);
    ASSERT_EQ(store->residual_dim_of(f), 6);
    RawKey k[3];
    store->keys_into(f, k);
    std::vector<int> col(3);
    const double* x[3];
    for (int j = 0; j < 3; ++j) {
      col[j] = 2 * static_cast<int>(raw_key_id(k[j]));
      x[j] = vs.data() + vs.slots()[vs.checked_slot(k[j])].offset;
    }
    Eigen::MatrixXd A(6, 6);
    Eigen::VectorXd b(6);
    const double c = store->linearize_one(f, x, A.data(), b.data());
    EXPECT_NEAR(c, store->cost_one(f, x), 1e-12 * (1 + c));
    EXPECT_NEAR(c, 0.5 * b.squaredNorm(), 1e-12 * (1 + c));
    EXPECT_LT((A - p.sqrt_information()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::MatrixXd AtA = A.transpose() * A;
    const Eigen::VectorXd Atb = A.transpose() * b;
    for (int a = 0; a < 3; ++a) {
      gexp.segment<2>(col[a]) += Atb.segment<2>(2 * a);
      for (int q = 0; q < 3; ++q) Hexp.block<2, 2>(col[a], col[q]) += AtA.block<2, 2>(2 * a, 2 * q);
    }
  }
  const Eigen::MatrixXd Hd = dense_hessian(nd);
  EXPECT_LT((Hd - Hexp).cwiseAbs().maxCoeff(), 1e-9 * Hexp.cwiseAbs().maxCoeff());
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(nd.gradient().data(), nd.n()) - gexp).cwiseAbs().maxCoeff(), 1e-9);
}

// A variable informed only through a rank-deficient dense prior is named with its component.
TEST(DynamicFactor, RankCheckNamesWhatThePriorLeavesFree) {
  for (auto type : all_backends()) {
    FactorGraph g;
    Values v;
    v.insert(Key<Point2>(0), Eigen::Vector2d(1, 2));
    v.insert(Key<Scalar>(1), Eigen::Matrix<double, 1, 1>(3));
    g.add(PriorFactor<Point2>(Key<Point2>(0), Eigen::Vector2d(0, 0), NoiseModel<2>::isotropic(1.0)));
    // informs Point2(0) and nothing of Scalar(1): R has a zero column
    Eigen::MatrixXd R(2, 3);
    R << 2, 0, 0, 0, 3, 0;
    g.add(LinearPriorFactor(KeyList().add(Key<Point2>(0)).add(Key<Scalar>(1)), R, Eigen::Vector3d(1, 1, 1)));
    expect_indeterminate(g, v, type, Key<Scalar>(1).raw(), "Scalar(1) component 0");
  }
  // A dynamic factor on a missing variable, or with the wrong dimension, is named at binding.
  FactorGraph g;
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(1, 2));
  g.add(LinearPriorFactor(KeyList().add(Key<Point2>(0)).add(Key<Point2>(7)), Eigen::MatrixXd::Identity(4, 4),
                          Eigen::VectorXd::Zero(4)));
  try {
    optimize_levenberg_marquardt(g, v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(7), which is not in the Values"), std::string::npos) << e.what();
  }
  FactorGraph g2;
  g2.add(LinearPriorFactor(KeyList().add_raw(Key<Point2>(0).raw(), 3), Eigen::MatrixXd::Identity(3, 3),
                           Eigen::VectorXd::Zero(3)));
  try {
    optimize_levenberg_marquardt(g2, v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(0) has dimension 2 but the factor expects 3"), std::string::npos)
        << e.what();
  }
}

namespace {
// A linear-Gaussian problem over points and scalars of different kinds: priors, full-covariance
// between factors, and a scalar tied to two points (a dense 5-variable coupling).
struct Mixed {
  FactorGraph graph;
  Values values;
  std::vector<FactorId> ids;
};
Mixed make_mixed(int n, std::mt19937& rng) {
  std::normal_distribution<double> N01;
  Mixed m;
  auto cov3 = [&] {
    const Eigen::MatrixXd M = random_matrix(rng, 3, 3);
    return Eigen::Matrix3d(M * M.transpose() + 0.3 * Eigen::Matrix3d::Identity());
  };
  for (int i = 0; i < n; ++i) {
    m.values.insert(Key<Point3>(i), Eigen::Vector3d(N01(rng), N01(rng), N01(rng)));
    m.values.insert(Key<Scalar>(i), Eigen::Matrix<double, 1, 1>(N01(rng)));
    m.graph.add(PriorFactor<Scalar>(Key<Scalar>(i), Eigen::Matrix<double, 1, 1>(N01(rng)), NoiseModel<1>::isotropic(2.0)));
    if (i == 0 || i % 5 == 0)
      m.graph.add(PriorFactor<Point3>(Key<Point3>(i), Eigen::Vector3d(N01(rng), N01(rng), N01(rng)),
                                      NoiseModel<3>::covariance(cov3())));
    if (i > 0) {
      m.graph.add(BetweenFactor<Point3>(Key<Point3>(i - 1), Key<Point3>(i), Eigen::Vector3d(1, N01(rng), 0),
                                        NoiseModel<3>::covariance(cov3())));
      m.graph.add(BetweenFactor<Scalar>(Key<Scalar>(i - 1), Key<Scalar>(i), Eigen::Matrix<double, 1, 1>(0.1),
                                        NoiseModel<1>::isotropic(0.5)));
      // a dense linear factor coupling scalar i with both points (7 unknowns, 2 rows)
      const KeyList k = KeyList().add(Key<Scalar>(i)).add(Key<Point3>(i - 1)).add(Key<Point3>(i));
      m.graph.add(LinearPriorFactor(k, random_matrix(rng, 2, 7), random_matrix(rng, 7, 1)));
    }
  }
  return m;
}
}  // namespace

// Marginalising the first variables of a linear-Gaussian problem into a LinearPriorFactor and
// solving the rest gives the full problem's estimate and covariance (exact for a linear problem;
// 1e-9 allows for rounding in two different factorisations).
TEST(DynamicFactor, MarginalisedPriorReproducesTheFullProblem) {
  std::mt19937 rng(6);
  const int n = 12, drop = 4;
  Mixed full = make_mixed(n, rng);
  Values xf = full.values;
  const auto sf = optimize_gauss_newton(full.graph, xf);
  ASSERT_TRUE(sf.converged()) << sf.report();
  const Marginals mf(full.graph, xf);

  for (bool twice : {false, true}) {  // all at once, or in two steps (a prior of a prior)
    std::mt19937 rng2(6);
    Mixed red = make_mixed(n, rng2);
    std::vector<std::vector<RawKey>> steps;
    if (twice) {
      steps.push_back({Key<Point3>(0).raw(), Key<Scalar>(0).raw()});
      steps.push_back({Key<Point3>(1).raw(), Key<Scalar>(1).raw(), Key<Point3>(2).raw(), Key<Scalar>(2).raw(),
                       Key<Point3>(3).raw(), Key<Scalar>(3).raw()});
    } else {
      steps.emplace_back();
      for (int i = 0; i < drop; ++i) {
        steps.back().push_back(Key<Point3>(i).raw());
        steps.back().push_back(Key<Scalar>(i).raw());
      }
    }
    for (const auto& keys : steps) {
      Marginalization m = marginalize(red.graph, red.values, keys);
      ASSERT_TRUE(m.prior.has_value());
      for (FactorId id : m.factors) red.graph.remove(id);
      for (RawKey k : keys) red.values.erase(k);
      red.graph.add(*m.prior);
    }
    // The separator is Point3(4) and Scalar(4); the prior is dense on them.
    Values xr = red.values;
    const auto sr = optimize_gauss_newton(red.graph, xr);
    ASSERT_TRUE(sr.converged()) << sr.report();
    const Marginals mr(red.graph, xr);
    for (int i = drop; i < n; ++i) {
      EXPECT_LT((xr.get(Key<Point3>(i)) - xf.get(Key<Point3>(i))).cwiseAbs().maxCoeff(), 1e-9) << i;
      EXPECT_NEAR(xr.get(Key<Scalar>(i))[0], xf.get(Key<Scalar>(i))[0], 1e-9) << i;
      EXPECT_LT((mr.covariance(Key<Point3>(i)) - mf.covariance(Key<Point3>(i))).cwiseAbs().maxCoeff(), 1e-9) << i;
      EXPECT_NEAR(mr.covariance(Key<Scalar>(i))(0, 0), mf.covariance(Key<Scalar>(i))(0, 0), 1e-9) << i;
    }
    EXPECT_LT((mr.cross_covariance(Key<Point3>(drop), Key<Scalar>(drop)) -
               mf.cross_covariance(Key<Point3>(drop), Key<Scalar>(drop)))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
  }
  // Variables their own factors do not determine cannot be marginalised, and are named.
  FactorGraph g;
  Values v;
  v.insert(Key<Point2>(0), Eigen::Vector2d(0, 0));
  v.insert(Key<Point2>(1), Eigen::Vector2d(1, 0));
  g.emplace<DistanceFactor>(Key<Point2>(0), Key<Point2>(1), 1.0, 0.1);
  g.add(PriorFactor<Point2>(Key<Point2>(1), Eigen::Vector2d(1, 0), NoiseModel<2>::isotropic(0.1)));
  try {
    marginalize(g, v, {Key<Point2>(0).raw()});
    FAIL();
  } catch (const IndeterminateSystemError& e) {
    EXPECT_NE(std::string(e.what()).find("Point2(0)"), std::string::npos) << e.what();
  }
}
