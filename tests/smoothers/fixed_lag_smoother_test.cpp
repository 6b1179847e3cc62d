// SPDX-License-Identifier: MIT
// FixedLagSmoother: marginalisation by Schur complement is exact on a linear problem, matches
// batch LM over the window on the nonlinear robust chain, keeps the state bounded, and rejects
// factors on marginalised variables.
#include <gtest/gtest.h>

#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>
#include "streaming_chain.hpp"

namespace canyon {
namespace {

FixedLagSmootherSettings window_of(double lag_s) {
  FixedLagSmootherSettings s;
  s.lag_s = lag_s;
  return s;
}

// A linear chain with priors and betweens (positions only): the fixed-lag window estimate and its
// marginal covariance equal the full batch solution's, since marginalisation of a linear-Gaussian
// problem is exact.
TEST(FixedLagSmoother, LinearChainWindowEqualsFullBatchExactly) {
  FixedLagSmootherSettings s = window_of(10.0);
  s.incremental.wildfire_threshold = 0.0;
  FixedLagSmoother fl(s);
  FactorGraph g;
  Values v;
  std::mt19937 rng(5);
  std::normal_distribution<double> N;
  constexpr int kEpochs = 80;
  for (int t = 0; t < kEpochs; ++t) {
    FactorGraph nf, bf;
    Values nv;
    const Eigen::Vector3d x0(t + N(rng), N(rng), N(rng));
    nv.insert(position_key(t), x0);
    nv.insert(velocity_key(t), Eigen::Vector3d(1, 0, 0));
    v.insert(position_key(t), x0);
    v.insert(velocity_key(t), Eigen::Vector3d(1, 0, 0));
    const Eigen::Vector3d z(t + 2.0 * N(rng), 2.0 * N(rng), N(rng));
    for (FactorGraph* gg : {&nf, &bf}) {
      gg->add(PriorFactor<Position>(position_key(t), z, NoiseModel<3>::isotropic(3.0)));
      gg->add(PriorFactor<Velocity>(velocity_key(t), Eigen::Vector3d(1, 0, 0), NoiseModel<3>::isotropic(1.0)));
    }
    if (t > 0) {
      const Eigen::Vector3d d(1.0 + 0.1 * N(rng), 0.1 * N(rng), 0.0);
      for (FactorGraph* gg : {&nf, &bf}) {
        gg->add(BetweenFactor<Position>(position_key(t - 1), position_key(t), d, NoiseModel<3>::isotropic(0.3)));
        gg->add(BetweenFactor<Velocity>(velocity_key(t - 1), velocity_key(t), Eigen::Vector3d::Zero(),
                                        NoiseModel<3>::isotropic(0.2)));
      }
    }
    fl.update(std::move(nf), nv, static_cast<double>(t));
    g.absorb(std::move(bf));
  }
  EXPECT_GT(fl.num_marginalized(), 0u);
  EXPECT_LE(fl.num_variables(), 2u * 12u);
  Values batch = v;
  Optimizer(OptimizerType::GaussNewton).optimize(g, batch);
  Marginals m(g, batch);
  const Values est = fl.estimate();
  for (int t = kEpochs - 10; t < kEpochs; ++t) {
    ASSERT_TRUE(est.exists(position_key(t))) << t;
    EXPECT_LT((est.get(position_key(t)) - batch.get(position_key(t))).norm(), 1e-8) << "epoch " << t;
    const Eigen::Matrix3d a = fl.marginal_covariance(position_key(t)), b = m.covariance(position_key(t));
    EXPECT_LT((a - b).norm(), 1e-8 * b.norm()) << "epoch " << t;
  }
}

// A long window (100 s) on the nonlinear robust chain, against batch LM of the whole graph, over the
// window, for eight seeds of the chain: within 1 cm. The factors that leave the window
// are frozen into the prior, so it is linearised at the estimate (marginalization_threshold_factor,
// default 0.02) with the older half of the window relinearised live once (front_relinearization_fraction,
// default 0.5): 0.8-2.2 mm on the eight seeds; at the estimate alone (fraction 0) 0.8-5.0 mm. At the linearisation point fluid
// relinearisation left (up to a threshold away, robust weights included; factor −1) 8.5-17.1 mm,
// six seeds over 1 cm (docs/smoothers.md, "Fixed-lag against batch"). finish() runs with thresholds
// scaled to 1 mm: at the default 5 mm the smoother's own convergence floor is 5-9 mm even without
// marginalisation (a 1000 s window).
double worst_window_difference(const FixedLagSmootherSettings& s, unsigned seed) {
  constexpr int kEpochs = 300;
  FixedLagSmoother fl(s);
  test::StreamingChainSettings cs;
  cs.seed = seed;
  test::StreamingChain a(cs), b(cs);
  FactorGraph g;
  Values v;
  for (int t = 0; t < kEpochs; ++t) {
    test::StreamingEpoch ea = a.next(), eb = b.next();
    fl.update(std::move(ea.factors), ea.values, static_cast<double>(t));
    g.absorb(std::move(eb.factors));
    for (const Slot& sl : eb.values.slots()) v.insert_raw(sl.key, sl.dim, eb.values.data() + sl.offset);
  }
  fl.finish(10, 0.01);
  OptimizerSettings os;
  os.max_iterations = 100;
  os.relative_cost_tolerance = 1e-12;
  Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(g, v);
  const Values est = fl.estimate();
  double worst = 0.0;
  int in_window = 0;
  for (int t = 0; t < kEpochs; ++t)
    if (est.exists(position_key(t))) {
      ++in_window;
      worst = std::max(worst, (est.get(position_key(t)) - v.get(position_key(t))).norm());
    }
  EXPECT_GE(in_window, 100) << "seed " << seed;
  EXPECT_LE(in_window, 102) << "seed " << seed;
  return worst;
}

TEST(FixedLagSmoother, LongWindowStaysCloseToBatchLmOverTheWindow) {
  for (const bool live : {true, false}) {
    FixedLagSmootherSettings s = window_of(100.0);
    if (!live) s.front_relinearization_fraction = 0.0;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      const double worst = worst_window_difference(s, seed);
      EXPECT_LT(worst, 0.01) << "seed " << seed << (live ? "" : ", front not relinearised");
      std::printf("seed %u%s: fixed-lag (100 s) vs batch LM over the window: max position difference %.4f m\n", seed,
                  live ? "" : " (front not relinearised)", worst);
    }
  }
}

// estimate() solves the problem the smoother holds: one batch Gauss-Newton step from its
// linearisation point over its factors and its marginalisation priors (an independent assembly and
// solve) lands on estimate() to rounding. Mid-stream, with the front not relinearised, so that rows
// of L are stale when estimate() is called: it must refresh them (their system differs by the
// difference between the priors at the estimate and at the linearisation point, millimetres).
TEST(FixedLagSmoother, EstimateSolvesTheWindowAndItsPriors) {
  for (const double fraction : {0.0, 0.5}) {
    FixedLagSmootherSettings s = window_of(20.0);
    s.front_relinearization_fraction = fraction;
    FixedLagSmoother fl(s);
    test::StreamingChain a, b;  // b: the same factors again, for the batch graph
    std::vector<FactorGraph> copies;
    for (int t = 0; t < 120; ++t) {
      test::StreamingEpoch e = a.next();
      fl.update(std::move(e.factors), e.values, static_cast<double>(t));
      copies.push_back(std::move(b.next().factors));
    }
    const Values est = fl.estimate();
    // the window's factors: those of the copies whose variables are all still held
    FactorGraph g = fl.marginalization_priors();
    ASSERT_GE(g.size(), 1u);
    for (FactorGraph& c : copies) {
      std::vector<FactorId> gone;
      for (std::uint32_t st = 0; st < c.stores().size(); ++st) {
        const auto& store = c.stores()[st];
        if (!store) continue;
        for (std::size_t i = 0; i < store->capacity(); ++i) {
          if (!store->alive(i)) continue;
          for (RawKey k : store->keys_of(i))
            if (!fl.exists(k)) {
              gone.push_back(FactorId{st, static_cast<std::uint32_t>(i), store->generation(i)});
              break;
            }
        }
      }
      for (const FactorId& id : gone) c.remove(id);
      g.absorb(std::move(c));
    }
    EXPECT_EQ(g.size(), fl.num_factors() + fl.marginalization_priors().size());
    Values x = fl.linearization_point();
    OptimizerSettings os;
    os.max_iterations = 1;
    Optimizer(OptimizerType::GaussNewton, os).optimize(g, x);
    double worst = 0.0;
    for (const Slot& sl : x.slots()) {
      if (!sl.alive) continue;
      const Eigen::Map<const Eigen::VectorXd> xa(x.data() + sl.offset, sl.dim);
      const Eigen::Map<const Eigen::VectorXd> xb(est.data() + est.slots()[est.slot_of(sl.key)].offset, sl.dim);
      worst = std::max(worst, (xa - xb).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-6) << "front relinearisation fraction " << fraction;
    std::printf("fraction %.1f: estimate() vs one batch Gauss-Newton step over the window and its priors: %.2e\n", fraction, worst);
  }
}

TEST(FixedLagSmoother, StateStaysBoundedAndEveryVariableIsReportedWhenItLeaves) {
  FixedLagSmootherSettings s;
  s.lag_updates = 10;
  FixedLagSmoother fl(s);
  std::size_t reported = 0;
  fl.set_marginalization_callback([&](const Values& left) { reported += left.size(); });
  test::StreamingChain c;
  std::size_t max_vars = 0, max_factors = 0;
  for (int t = 0; t < 1000; ++t) {
    test::StreamingEpoch e = c.next();
    fl.update(std::move(e.factors), e.values);
    max_vars = std::max(max_vars, fl.num_variables());
    max_factors = std::max(max_factors, fl.num_factors());
    ASSERT_LT((fl.estimate(position_key(t)) - e.true_position).norm(), 20.0) << t;
  }
  EXPECT_LE(max_vars, 11u * 5u);
  EXPECT_LE(max_factors, 11u * 45u);
  EXPECT_EQ(reported + fl.num_variables(), 1000u * 5u);
}

TEST(FixedLagSmoother, FactorOnAMarginalisedVariableIsAClearError) {
  FixedLagSmoother fl(window_of(3.0));
  test::StreamingChain c;
  for (int t = 0; t < 10; ++t) {
    test::StreamingEpoch e = c.next();
    fl.update(std::move(e.factors), e.values, static_cast<double>(t));
  }
  FactorGraph f;
  f.add(PriorFactor<Position>(position_key(1), Eigen::Vector3d::Zero(), NoiseModel<3>::isotropic(1.0)));
  try {
    fl.update(std::move(f), Values(), 10.0);
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("Position(1), which was marginalised"), std::string::npos) << err.what();
  }
  EXPECT_THROW(fl.estimate(position_key(1)), Error);
}

TEST(FixedLagSmoother, NeedsAWindow) {
  EXPECT_THROW(FixedLagSmoother(FixedLagSmootherSettings{}), Error);
}

}  // namespace
}  // namespace canyon
