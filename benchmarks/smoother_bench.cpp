// SPDX-License-Identifier: MIT
// Streaming smoothers: the time of one update against the length of the history already held.
//
//   smoother_update/incremental/N   IncrementalSmoother holding N epochs: the next 2000 updates
//   smoother_update/fixed_lag/N     FixedLagSmoother (10 s window) after N epochs: the next 2000 updates
//   smoother_window/fixed_lag/W/R   FixedLagSmoother with a W-second window after 1000 epochs, the
//                                   marginalisation prior linearised at the estimate with the front of
//                                   the window relinearised live (R = 1, the default), at the estimate
//                                   alone (R = 2: front_relinearization_fraction 0) or at the
//                                   linearisation point of the moment (R = 0: factor −1)
//   batch_resolve/N                 re-solving the whole graph in batch (LM) after every epoch, at N
//   smoother_thresholds/incremental/CM/IT  thresholds (CM cm; CM/1000 m/s) and iterations per update
//
// The problem is tests/support/streaming_chain.hpp: per epoch Position, Velocity, ClockDrift and two
// ClockBias, 20 pseudoranges and 20 Dopplers (Huber, 10 % NLOS-like outliers), CV, SMM and clock
// factors to the previous epoch. Settings of `canyon run --stream` (methods/streaming_options.hpp):
// wildfire threshold a tenth of each relinearisation threshold, 0.5 m (position, clock bias),
// 0.05 m/s (velocity, drift), half those for the fixed-lag smoother, past epochs checked for
// relinearisation every 10 updates (relinearize_skip). Each benchmark reports the median, p95, p99 and maximum of the timed
// updates (counters median_us, p95_us, p99_us, max_us), the memory held (rss_mb after building
// the history) and, for smoother_update, the heap allocations (operator new, counted by
// alloc_counter.hpp) per update. Building the history is not timed.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <canyon/methods/streaming_options.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include "alloc_counter.hpp"
#include <canyon/solvers/optimizer.hpp>
#include "streaming_chain.hpp"

namespace {

using namespace canyon;

// The settings of `canyon run --stream` (methods/streaming_options.hpp), thresholds scaled to `metres`.
IncrementalSmootherSettings gnss_thresholds(double metres = 0.5, int iterations = 2,
                                            methods::SmootherKind kind = methods::SmootherKind::Incremental) {
  methods::StreamingOptions o;
  o.smoother = kind;
  o.position_threshold_m = o.clock_threshold_m = metres;
  o.velocity_threshold_mps = o.drift_threshold_mps = metres / 10;
  o.iterations_per_update = iterations;
  return methods::smoother_settings(o);
}

double rss_mb() {
  std::ifstream f("/proc/self/statm");
  long pages_total = 0, pages_rss = 0;
  f >> pages_total >> pages_rss;
  return static_cast<double>(pages_rss) * 4096.0 / (1024.0 * 1024.0);
}

void report(benchmark::State& state, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[std::min(us.size() - 1, static_cast<std::size_t>(p * (us.size() - 1) + 0.5))]; };
  state.counters["median_us"] = q(0.5);
  state.counters["p95_us"] = q(0.95);
  state.counters["p99_us"] = q(0.99);
  state.counters["max_us"] = us.back();
}

constexpr int kTimedUpdates = 2000;

template <class Smoother>
void run_updates(benchmark::State& state, Smoother& sm, test::StreamingChain& chain, int history) {
  for (int t = 0; t < history; ++t) {
    test::StreamingEpoch e = chain.next();
    sm.update(std::move(e.factors), e.values, static_cast<double>(t));
  }
  state.counters["rss_mb"] = rss_mb();
  std::vector<double> us;
  us.reserve(kTimedUpdates);
  long allocs = 0;
  for (auto _ : state) {
    for (int k = 0; k < kTimedUpdates; ++k) {
      test::StreamingEpoch e = chain.next();
      const double t = static_cast<double>(chain.epochs() - 1);
      const long a0 = bench::allocation_count().load();
      const auto t0 = std::chrono::steady_clock::now();
      sm.update(std::move(e.factors), e.values, t);
      const auto t1 = std::chrono::steady_clock::now();
      allocs += bench::allocation_count().load() - a0;
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    state.SetIterationTime(std::accumulate(us.begin(), us.end(), 0.0) * 1e-6 / kTimedUpdates);
  }
  report(state, us);
  state.counters["allocs_per_update"] = static_cast<double>(allocs) / kTimedUpdates;
}

void BM_IncrementalUpdate(benchmark::State& state) {
  const int history = static_cast<int>(state.range(0));
  IncrementalSmoother sm(gnss_thresholds());
  test::StreamingChain chain;
  run_updates(state, sm, chain, history);
}

void BM_FixedLagUpdate(benchmark::State& state) {
  const int history = static_cast<int>(state.range(0));
  FixedLagSmootherSettings s;
  s.incremental = gnss_thresholds(0.5, 2, methods::SmootherKind::FixedLag);
  s.lag_s = 10.0;
  FixedLagSmoother sm(s);
  test::StreamingChain chain;
  run_updates(state, sm, chain, history);
}

void BM_FixedLagWindow(benchmark::State& state) {
  FixedLagSmootherSettings s;
  s.incremental = gnss_thresholds(0.5, 2, methods::SmootherKind::FixedLag);
  s.lag_s = static_cast<double>(state.range(0));
  if (state.range(1) == 0) s.marginalization_threshold_factor = -1.0;
  if (state.range(1) == 2) s.front_relinearization_fraction = 0.0;
  FixedLagSmoother sm(s);
  test::StreamingChain chain;
  run_updates(state, sm, chain, 1000);
}

// Re-solving in batch after each new epoch, warm-started from the previous solution (what one
// would do without an incremental solver): a few epochs timed at history N.
void BM_BatchResolve(benchmark::State& state) {
  const int history = static_cast<int>(state.range(0));
  test::StreamingChain chain;
  FactorGraph g;
  Values v;
  auto add = [&] {
    test::StreamingEpoch e = chain.next();
    g.absorb(std::move(e.factors));
    for (const Slot& s : e.values.slots()) v.insert_raw(s.key, s.dim, e.values.data() + s.offset);
  };
  for (int t = 0; t < history; ++t) add();
  OptimizerSettings os;
  os.max_iterations = 20;
  Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(g, v);
  std::vector<double> us;
  for (auto _ : state) {
    add();
    const auto t0 = std::chrono::steady_clock::now();
    Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(g, v);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    us.push_back(dt * 1e6);
    state.SetIterationTime(dt);
  }
  report(state, us);
}

// Relinearisation thresholds (cm for positions/clocks, a tenth in m/s for velocities/drift) and
// iterations per update against the update time and the filtered accuracy: 5000 updates from the
// start; counter filtered_rmse_m is the 3-D error of each epoch's estimate right after its update.
void BM_IncrementalThresholds(benchmark::State& state) {
  IncrementalSmoother sm(gnss_thresholds(static_cast<double>(state.range(0)) / 100.0, static_cast<int>(state.range(1))));
  test::StreamingChain chain;
  std::vector<double> us;
  double err2 = 0.0;
  int counted = 0;
  for (auto _ : state) {
    for (int t = 0; t < 5000; ++t) {
      test::StreamingEpoch e = chain.next();
      const Eigen::Vector3d truth = e.true_position;
      const auto t0 = std::chrono::steady_clock::now();
      sm.update(std::move(e.factors), e.values);
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      if (t >= 100) err2 += (sm.estimate(position_key(t)) - truth).squaredNorm(), ++counted;
    }
    state.SetIterationTime(std::accumulate(us.begin(), us.end(), 0.0) * 1e-6 / us.size());
  }
  report(state, us);
  state.counters["filtered_rmse_m"] = std::sqrt(err2 / counted);
}

}  // namespace

BENCHMARK(BM_IncrementalThresholds)->Name("smoother_thresholds/incremental")->Args({50, 2})->Args({50, 1})
    ->Args({100, 1})->Args({200, 1})->Iterations(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IncrementalUpdate)->Name("smoother_update/incremental")->Arg(1000)->Arg(10000)->Arg(100000)
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FixedLagUpdate)->Name("smoother_update/fixed_lag")->Arg(1000)->Arg(10000)->Arg(100000)
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FixedLagWindow)->Name("smoother_window/fixed_lag")->Args({10, 1})->Args({10, 2})->Args({10, 0})
    ->Args({100, 1})->Args({100, 2})->Args({100, 0})->Iterations(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BatchResolve)->Name("batch_resolve")->Arg(1000)->Arg(10000)
    ->Iterations(5)->UseManualTime()->Unit(benchmark::kMillisecond);
