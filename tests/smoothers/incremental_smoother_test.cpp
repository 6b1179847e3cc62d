// SPDX-License-Identifier: MIT
// IncrementalSmoother against batch Levenberg-Marquardt on the same graph, its marginals against
// the batch marginals, and its edge cases.
#include <gtest/gtest.h>

#include <canyon/smoothers/incremental_smoother.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>
#include "streaming_chain.hpp"

namespace canyon {
namespace {

using test::StreamingChain;
using test::StreamingChainSettings;

// Runs `epochs` updates of an incremental smoother and builds the same graph for a batch solve.
struct Twin {
  IncrementalSmoother smoother;
  FactorGraph graph;
  Values values;
  Twin(int epochs, IncrementalSmootherSettings is, StreamingChainSettings cs = {}) : smoother(is) {
    StreamingChain a(cs), b(cs);
    for (int t = 0; t < epochs; ++t) {
      test::StreamingEpoch ea = a.next(), eb = b.next();
      smoother.update(std::move(ea.factors), ea.values);
      graph.absorb(std::move(eb.factors));
      for (const Slot& s : eb.values.slots()) values.insert_raw(s.key, s.dim, eb.values.data() + s.offset);
    }
  }
  void solve_batch() {
    OptimizerSettings os;
    os.max_iterations = 100;
    os.relative_cost_tolerance = 1e-12;
    Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(graph, values);
  }
};

double max_position_difference(const Values& a, const Values& b, int epochs) {
  double worst = 0.0;
  for (int t = 0; t < epochs; ++t)
    worst = std::max(worst, (a.get(position_key(t)) - b.get(position_key(t))).norm());
  return worst;
}

// The wildfire test is relative to each kind's relinearisation threshold: on the same linear chain,
// a position threshold 100 times larger stops the back-substitution sooner (fewer nodes solved, the
// older estimates left further from the exact solution), and the staleness it leaves is bounded by
// what the fraction allows.
TEST(IncrementalSmoother, WildfireTestIsInEachKindsUnits) {
  struct Run {
    std::size_t solved = 0;
    double stale_m = 0.0;
  };
  auto run = [](double position_threshold) {
    IncrementalSmootherSettings is;
    is.set_relinearize_threshold<Position>(position_threshold);
    IncrementalSmoother sm(is);
    std::mt19937 rng(3);
    std::normal_distribution<double> N;
    Run r;
    constexpr int kEpochs = 80;
    for (int t = 0; t < kEpochs; ++t) {
      FactorGraph nf;
      Values nv;
      nv.insert(position_key(t), Eigen::Vector3d(N(rng), N(rng), N(rng)));
      nf.add(PriorFactor<Position>(position_key(t), Eigen::Vector3d(t + N(rng), 2.0 * N(rng), N(rng)),
                                   NoiseModel<3>::isotropic(3.0)));
      if (t > 0)
        nf.add(BetweenFactor<Position>(position_key(t - 1), position_key(t), Eigen::Vector3d(1.0 + 0.1 * N(rng), 0.0, 0.0),
                                       NoiseModel<3>::isotropic(0.2)));
      r.solved += sm.update(std::move(nf), nv).nodes_back_substituted;
    }
    std::vector<Eigen::Vector3d> wildfire;
    for (int t = 0; t < kEpochs; ++t) wildfire.push_back(sm.estimate(position_key(t)));
    const Values exact = sm.estimate();  // full back-substitution
    for (int t = 0; t < kEpochs; ++t)
      r.stale_m = std::max(r.stale_m, (wildfire[t] - exact.get(position_key(t))).cwiseAbs().maxCoeff());
    return r;
  };
  const Run fine = run(0.1), coarse = run(10.0);
  std::printf("nodes solved: threshold 0.1 m %zu, 10 m %zu; largest staleness %.2e m and %.2e m\n", fine.solved,
              coarse.solved, fine.stale_m, coarse.stale_m);
  EXPECT_GT(fine.solved, 2 * coarse.solved);
  EXPECT_GT(coarse.stale_m, 10.0 * fine.stale_m);
  EXPECT_LT(fine.stale_m, 0.05);  // unvisited changes of < 1 mm each (0.01 × 0.1 m), over 80 updates
}

// A linear problem: one update with the exact settings (no relinearisation needed, Δ exact) equals the
// batch solution at every step to round-off.
TEST(IncrementalSmoother, LinearChainEqualsBatchAfterEveryUpdate) {
  IncrementalSmootherSettings is;
  is.wildfire_threshold = 0.0;
  IncrementalSmoother sm(is);
  FactorGraph g;
  Values v;
  std::mt19937 rng(3);
  std::normal_distribution<double> N;
  for (int t = 0; t < 60; ++t) {
    FactorGraph nf, bf;
    Values nv;
    const Eigen::Vector3d x0(N(rng), N(rng), N(rng));
    nv.insert(position_key(t), x0);
    v.insert(position_key(t), x0);
    const Eigen::Vector3d z(t + N(rng), 2.0 * N(rng), N(rng));
    nf.add(PriorFactor<Position>(position_key(t), z, NoiseModel<3>::isotropic(3.0)));
    bf.add(PriorFactor<Position>(position_key(t), z, NoiseModel<3>::isotropic(3.0)));
    if (t > 0) {
      const Eigen::Vector3d d(1.0 + 0.1 * N(rng), 0.1 * N(rng), 0.0);
      nf.add(BetweenFactor<Position>(position_key(t - 1), position_key(t), d, NoiseModel<3>::isotropic(0.2)));
      bf.add(BetweenFactor<Position>(position_key(t - 1), position_key(t), d, NoiseModel<3>::isotropic(0.2)));
    }
    sm.update(std::move(nf), nv);
    g.absorb(std::move(bf));
    if (t % 10 == 9) {
      Values batch = v;
      Optimizer(OptimizerType::GaussNewton).optimize(g, batch);
      const Values inc = sm.estimate();
      EXPECT_LT(max_position_difference(inc, batch, t + 1), 1e-9) << "after epoch " << t;
      // the newest estimate is exact without the full back-substitution
      EXPECT_LT((sm.estimate(position_key(t)) - batch.get(position_key(t))).norm(), 1e-9);
    }
  }
}

TEST(IncrementalSmoother, NonlinearRobustChainMatchesBatchWithinOneCentimetre) {
  constexpr int kEpochs = 300;
  Twin tw(kEpochs, IncrementalSmootherSettings{});
  // finish(): relinearise with the thresholds scaled by finish_threshold_factor until nothing moves,
  // as an app does at the end; it must stop because nothing moved, not at the round cap.
  const int rounds = tw.smoother.finish();
  EXPECT_LT(rounds, IncrementalSmootherSettings{}.finish_max_rounds);
  tw.solve_batch();
  const double d = max_position_difference(tw.smoother.estimate(), tw.values, kEpochs);
  EXPECT_LT(d, 0.01);
  RecordProperty("max_position_difference_m", std::to_string(d));
  std::printf("incremental vs batch LM over %d epochs: max position difference %.3g m\n", kEpochs, d);
}

TEST(IncrementalSmoother, MarginalCovarianceEqualsBatchMarginals) {
  constexpr int kEpochs = 80;
  IncrementalSmootherSettings is;
  is.relinearize_threshold = 0.0;  // every moved variable is relinearised: same point as the batch solution
  is.wildfire_threshold = 0.0;
  Twin tw(kEpochs, is);
  for (int k = 0; k < 8; ++k) tw.smoother.update(FactorGraph(), Values());
  tw.solve_batch();
  // Marginals of the batch graph at the smoother's linearisation point: the smoother's H is exactly that.
  Values at = tw.smoother.linearization_point();
  Marginals m(tw.graph, at);
  for (int t : {0, 17, 40, kEpochs - 2, kEpochs - 1}) {
    const Eigen::Matrix3d a = tw.smoother.marginal_covariance(position_key(t));
    const Eigen::Matrix3d b = m.covariance(position_key(t));
    EXPECT_LT((a - b).norm(), 1e-9 * b.norm()) << "epoch " << t;
    const auto ca = tw.smoother.marginal_covariance(clock_bias_key(t, 1));
    const auto cb = m.covariance(clock_bias_key(t, 1));
    EXPECT_NEAR(ca(0, 0), cb(0, 0), 1e-9 * cb(0, 0));
  }
}

TEST(IncrementalSmoother, EpochWithoutSatellitesIsCarriedByTheMotionFactors) {
  IncrementalSmoother sm;
  StreamingChain c;
  for (int t = 0; t < 30; ++t) {
    test::StreamingEpoch e = c.next(t >= 10 && t < 15 ? 0 : -1);
    ASSERT_NO_THROW(sm.update(std::move(e.factors), e.values)) << "epoch " << t;
    EXPECT_LT((sm.estimate(position_key(t)) - e.true_position).norm(), 30.0) << "epoch " << t;
  }
}

TEST(IncrementalSmoother, VariableAddedTwiceIsAnErrorAndChangesNothing) {
  IncrementalSmoother sm;
  StreamingChain c;
  test::StreamingEpoch e0 = c.next();
  sm.update(std::move(e0.factors), e0.values);
  const Eigen::Vector3d before = sm.estimate(position_key(0));
  Values again;
  again.insert(position_key(0), Eigen::Vector3d(1, 2, 3));
  FactorGraph f;
  f.add(PriorFactor<Position>(position_key(0), Eigen::Vector3d(1, 2, 3), NoiseModel<3>::isotropic(1.0)));
  try {
    sm.update(std::move(f), again);
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("Position(0) was added twice"), std::string::npos) << err.what();
  }
  EXPECT_EQ(sm.estimate(position_key(0)), before);
  EXPECT_EQ(sm.num_factors(), 40u);
}

TEST(IncrementalSmoother, FactorOnAnUnknownVariableNamesIt) {
  IncrementalSmoother sm;
  FactorGraph f;
  f.add(PriorFactor<Position>(position_key(5), Eigen::Vector3d(1, 2, 3), NoiseModel<3>::isotropic(1.0)));
  try {
    sm.update(std::move(f), Values());
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("Position(5)"), std::string::npos) << err.what();
  }
}

TEST(IncrementalSmoother, IndeterminateUpdateNamesTheVariableAndIsRolledBack) {
  IncrementalSmootherSettings is;
  is.wildfire_threshold = 0.0;
  IncrementalSmoother sm(is);
  StreamingChain c;
  for (int t = 0; t < 5; ++t) {
    test::StreamingEpoch e = c.next();
    sm.update(std::move(e.factors), e.values);
  }
  const Values before = sm.estimate();
  // An epoch with two pseudoranges and a clock of a system never linked: its clock and position are
  // determined only in two directions... give a lone new clock bias with no chain: rank deficient.
  FactorGraph f;
  Values v;
  v.insert(clock_bias_key(5, 3), Eigen::Matrix<double, 1, 1>(0.0));
  v.insert(clock_bias_key(5, 4), Eigen::Matrix<double, 1, 1>(0.0));
  // b3 − b4 measured, their sum not: indeterminate
  f.add(BetweenFactor<ClockBias>(clock_bias_key(5, 3), clock_bias_key(5, 4), Eigen::Matrix<double, 1, 1>(1.0),
                                 NoiseModel<1>::isotropic(1.0)));
  try {
    sm.update(std::move(f), v);
    FAIL() << "no error";
  } catch (const IndeterminateSystemError& err) {
    ASSERT_FALSE(err.keys().empty());
    EXPECT_NE(std::string(err.what()).find("ClockBias(43)"), std::string::npos) << err.what();
  }
  EXPECT_FALSE(sm.exists(clock_bias_key(5, 3)));
  const Values after = sm.estimate();
  EXPECT_LT(max_position_difference(before, after, 5), 1e-9);
  // and it goes on
  test::StreamingEpoch e = c.next();
  EXPECT_NO_THROW(sm.update(std::move(e.factors), e.values));
}

// A rolled-back update that had added several factors to an older variable must take all of them off
// its factor list (they were popped oldest first, so only the last came off: the others stayed on the
// list as references to removed factors, whose places the next factors reuse). The run then goes on
// and must still reach the batch solution of the graph without the rejected factors.
TEST(IncrementalSmoother, RolledBackUpdateLeavesNoFactorOnOlderVariables) {
  constexpr int kBefore = 10, kAfter = 40;
  Twin tw(kBefore, IncrementalSmootherSettings{});
  StreamingChain ra, rb;  // the twin's chain again, past the epochs it has
  for (int t = 0; t < kBefore; ++t) ra.next(), rb.next();
  FactorGraph f;
  Values v;
  // three priors pulling an existing position 100 m away, and a pair of new clocks whose sum no
  // factor measures: the update is indeterminate and rolled back
  const Eigen::Vector3d far = tw.smoother.estimate(position_key(kBefore - 1)) + Eigen::Vector3d(100.0, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) f.add(PriorFactor<Position>(position_key(kBefore - 1), far, NoiseModel<3>::isotropic(0.1)));
  v.insert(clock_bias_key(kBefore, 3), Eigen::Matrix<double, 1, 1>(0.0));
  v.insert(clock_bias_key(kBefore, 4), Eigen::Matrix<double, 1, 1>(0.0));
  f.add(BetweenFactor<ClockBias>(clock_bias_key(kBefore, 3), clock_bias_key(kBefore, 4), Eigen::Matrix<double, 1, 1>(1.0),
                                 NoiseModel<1>::isotropic(1.0)));
  EXPECT_THROW(tw.smoother.update(std::move(f), v), IndeterminateSystemError);
  EXPECT_EQ(tw.smoother.num_factors(), tw.graph.size());
  for (int t = 0; t < kAfter; ++t) {
    test::StreamingEpoch ea = ra.next(), eb = rb.next();
    tw.smoother.update(std::move(ea.factors), ea.values);
    tw.graph.absorb(std::move(eb.factors));
    for (const Slot& s : eb.values.slots()) tw.values.insert_raw(s.key, s.dim, eb.values.data() + s.offset);
  }
  tw.smoother.finish();
  tw.solve_batch();
  const double d = max_position_difference(tw.smoother.estimate(), tw.values, kBefore + kAfter);
  EXPECT_LT(d, 0.01) << "the rejected priors still act on position " << kBefore - 1;
}

// The per-node arrays live in a pool owned by the smoother (util/block_pool.hpp). Moving the smoother
// — construction, and assignment over one that holds a history of its own — must keep every array
// with the pool it came from: the moved smoother continues the stream bit for bit like one that was
// never moved, and the smoother assigned over frees its old arrays safely (a block freed into the
// wrong or a destroyed pool corrupts the next allocations, which the continued stream would show).
TEST(IncrementalSmoother, MovedSmootherContinuesTheStreamUnchanged) {
  StreamingChainSettings other;
  other.seed = 99;
  StreamingChain ref_chain, moved_chain, other_chain(other);
  IncrementalSmoother ref, first, target;
  for (int t = 0; t < 40; ++t) {
    test::StreamingEpoch a = ref_chain.next(), b = moved_chain.next();
    ref.update(std::move(a.factors), a.values);
    first.update(std::move(b.factors), b.values);
  }
  for (int t = 0; t < 25; ++t) {
    test::StreamingEpoch c = other_chain.next();
    target.update(std::move(c.factors), c.values);
  }
  target = std::move(first);             // assignment over a smoother with its own history
  IncrementalSmoother moved(std::move(target));  // and construction
  for (int t = 40; t < 80; ++t) {
    test::StreamingEpoch a = ref_chain.next(), b = moved_chain.next();
    ref.update(std::move(a.factors), a.values);
    moved.update(std::move(b.factors), b.values);
    ASSERT_EQ(moved.estimate(position_key(t)), ref.estimate(position_key(t))) << "epoch " << t;
  }
  const Values a = ref.estimate(), b = moved.estimate();
  EXPECT_EQ(max_position_difference(a, b, 80), 0.0);
  // a moved-from smoother can be assigned a new one and used again
  target = IncrementalSmoother();
  first = IncrementalSmoother();
  StreamingChain fresh;
  test::StreamingEpoch e = fresh.next();
  EXPECT_NO_THROW(target.update(std::move(e.factors), e.values));
  EXPECT_TRUE(target.exists(position_key(0)));
}

// relinearize_skip: past epochs are relinearised only at every skip-th update, so the updates
// between only recompute the rows of the newest epochs; with 1 a past epoch that moved beyond its
// threshold recomputes every row from it to the newest at once. After finish() both reach the batch
// optimum (NonlinearRobustChainMatchesBatchWithinOneCentimetre runs the default, 10).
TEST(IncrementalSmoother, RelinearizeSkipDefersPastEpochs) {
  auto worst_rows_between_checks = [](int skip, std::size_t& worst_at_checks) {
    IncrementalSmootherSettings is;
    is.relinearize_skip = skip;
    IncrementalSmoother sm(is);
    StreamingChain c;
    std::size_t worst = 0;
    worst_at_checks = 0;
    for (int t = 1; t <= 300; ++t) {
      test::StreamingEpoch e = c.next();
      const SmootherUpdateStats st = sm.update(std::move(e.factors), e.values);
      if (t < 20) continue;  // the start, before the chain's estimates settle
      if (t % 10 == 0)
        worst_at_checks = std::max(worst_at_checks, st.rows_refactored);
      else
        worst = std::max(worst, st.rows_refactored);
    }
    return worst;
  };
  std::size_t checks_10 = 0, checks_1 = 0;
  const std::size_t between_10 = worst_rows_between_checks(10, checks_10);
  const std::size_t between_1 = worst_rows_between_checks(1, checks_1);
  std::printf("rows refactored per update, worst: skip 10 %zu between checks, %zu at checks; skip 1 %zu / %zu\n",
              between_10, checks_10, between_1, checks_1);
  // each pass recomputes the rows of the epochs it relinearised or extended and of those after them:
  // the newest two or three epochs per pass
  EXPECT_LE(between_10, 6u);
  EXPECT_GT(checks_10, 6u);  // the waiting past epochs, relinearised together
  EXPECT_GT(between_1, 6u);  // without the skip, past epochs are relinearised at any update
  EXPECT_THROW(IncrementalSmoother([] {
                 IncrementalSmootherSettings is;
                 is.relinearize_skip = 0;
                 return is;
               }()),
               Error);
}

// A node moves as a whole: a variable whose own threshold is never crossed (velocity, 1e9 m/s) is
// relinearised with its epoch's position, so no factor stays linearised at a stale velocity.
TEST(IncrementalSmoother, RelinearisationMovesTheWholeNode) {
  IncrementalSmootherSettings is;
  is.set_relinearize_threshold<Position>(0.05);
  is.set_relinearize_threshold<Velocity>(1e9);
  IncrementalSmoother sm(is);
  StreamingChain c;
  std::vector<Values> initial;
  for (int t = 0; t < 100; ++t) {
    test::StreamingEpoch e = c.next();
    initial.push_back(e.values);
    sm.update(std::move(e.factors), e.values);
  }
  int moved_positions = 0;
  for (int t = 0; t < 100; ++t) {
    const Values& lin = sm.linearization_point();
    if (!initial[t].exists(velocity_key(t))) continue;
    if (lin.get(position_key(t)) == initial[t].get(position_key(t))) continue;
    ++moved_positions;
    EXPECT_NE(lin.get(velocity_key(t)), initial[t].get(velocity_key(t))) << "epoch " << t;
  }
  EXPECT_GT(moved_positions, 50);
}

// reserve() sets room aside and changes no result: the same stream with and without it gives the
// same estimates to the last bit, also past the reservation.
TEST(IncrementalSmoother, ReserveChangesNoEstimate) {
  IncrementalSmoother plain, reserved;
  StreamingChain a, b;
  for (int t = 0; t < 120; ++t) {
    test::StreamingEpoch ea = a.next(), eb = b.next();
    plain.update(std::move(ea.factors), ea.values);
    reserved.update(std::move(eb.factors), eb.values);
    if (t == 0) reserved.reserve(80);  // less than the stream: it grows by doubling after that
    if (t == 0) reserved.reserve(0);   // no-op
  }
  const Values x = plain.estimate(), y = reserved.estimate();
  for (int t = 0; t < 120; ++t) EXPECT_EQ(x.get(position_key(t)), y.get(position_key(t))) << "epoch " << t;
}

TEST(IncrementalSmoother, NewVariableWithoutFactorIsNamed) {
  IncrementalSmoother sm;
  Values v;
  v.insert(velocity_key(2), Eigen::Vector3d::Zero());
  try {
    sm.update(FactorGraph(), v);
    FAIL() << "no error";
  } catch (const IndeterminateSystemError& err) {
    EXPECT_NE(std::string(err.what()).find("Velocity(2)"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace canyon
