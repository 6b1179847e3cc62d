// SPDX-License-Identifier: MIT
// The streaming smoothers on the realistic GNSS graph (gnss_graph_problem.hpp: the simulated
// dense-urban walk, per epoch Position, Velocity, ClockDrift and a ClockBias per constellation,
// ~12 Huber pseudoranges and Dopplers, CV / SMM / clock factors), fed one epoch per update as
// `canyon run --stream` feeds them (its settings, methods/streaming_options.hpp):
//
//   smoother_gnss/incremental/N   IncrementalSmoother over the whole stream of N epochs
//   smoother_gnss/fixed_lag/N     FixedLagSmoother (10 s window) over the same stream
//   smoother_gnss_thresholds/incremental/3600/S   the incremental one with the thresholds times S/1000
//
// Counters: the median, p95, p99 and maximum of every update's time (median_us, p95_us, p99_us,
// max_us) and of the last 100 (last100_median_us, last100_max_us); for the incremental smoother the
// whole graph's cost at the estimate after the last update, against the batch Levenberg-Marquardt
// optimum of the same graph from the same start (cost_gap_pct = 100 (cost - batch) / batch; the
// batch solve runs to convergence, up to 1000 iterations), and the same after finish()
// (finish_gap_pct, finish_ms), and the time of its one reserve() call (reserve_ms, after
// StreamingOptions::reserve_after_updates updates; not among the update times). The timed figure is the whole stream.
#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <type_traits>
#include <vector>

#include <benchmark/benchmark.h>

#include <canyon/methods/streaming_options.hpp>
#include <canyon/smoothers/fixed_lag_smoother.hpp>
#include <canyon/solvers/optimizer.hpp>
#include "gnss_graph_problem.hpp"

using namespace canyon;
using namespace canyon::bench;

namespace {

const std::string kNav = std::string(CANYON_DATA_DIR) + "/nagoya-septentrio-static/base.nav";

/// The prepared input of the `n`-epoch walk, simulated once per process.
const methods::MethodInput& stream_input(int n) {
  static std::map<int, std::unique_ptr<methods::MethodInput>> cache;
  auto& in = cache[n];
  double nlos = NAN;
  if (!in) in = std::make_unique<methods::MethodInput>(make_simulated_gnss_input(n, kNav, &nlos));
  return *in;
}

/// The whole graph of the stream and the cost of its batch optimum from the same start (once).
struct BatchReference {
  GnssGraphProblem problem;
  double cost = NAN;
  int iterations = 0;
};
const BatchReference& batch_reference(int n) {
  static std::map<int, std::unique_ptr<BatchReference>> cache;
  auto& r = cache[n];
  if (r) return *r;
  r = std::make_unique<BatchReference>();
  GnssGraphProblem p = make_fgo_cv_graph(stream_input(n), gnss_graph_config(), true);  // the stream's graph, whole
  for (std::size_t t = 0; t < p.epoch_factors.size(); ++t) {
    r->problem.graph.absorb(std::move(p.epoch_factors[t]));
    const Values& v = p.epoch_values[t];
    for (const Slot& sl : v.slots())
      if (sl.alive) r->problem.initial.insert_raw(sl.key, static_cast<int>(sl.dim), v.data() + sl.offset);
  }
  OptimizerSettings s;
  s.check_rank = false;
  s.threads = 1;
  s.max_iterations = 1000;
  s.relative_cost_tolerance = 1e-12;
  Values v = r->problem.initial;
  const OptimizerSummary sum = Optimizer(OptimizerType::LevenbergMarquardt, s).optimize(r->problem.graph, v);
  r->cost = sum.final_cost;
  r->iterations = static_cast<int>(sum.iterations.size());
  return *r;
}

double quantile(std::vector<double> us, double q) {
  std::sort(us.begin(), us.end());
  return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size() - 1) + 0.5))];
}

/// Feeds the whole stream of `n` epochs to `sm` (its graphs built before the first update), timing
/// each update; `reserve_ms` (incremental smoother): the time of its reserve() call, which is not an
/// update and not in the update times.
template <class Smoother>
std::vector<double> stream_updates(Smoother& sm, int n, double* reserve_ms = nullptr) {
  const methods::MethodInput& in = stream_input(n);
  GnssGraphProblem p = make_fgo_cv_graph(in, gnss_graph_config(), true);
  std::vector<double> us;
  us.reserve(p.epoch_factors.size());
  for (std::size_t t = 0; t < p.epoch_factors.size(); ++t) {
    const auto t0 = std::chrono::steady_clock::now();
    sm.update(std::move(p.epoch_factors[t]), p.epoch_values[t], in.epochs[t].time - in.epochs.front().time);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    // as `canyon run --stream` does: the incremental smoother keeps everything, so it reserves the
    // rest of the stream once the first updates show its sizes
    if constexpr (!std::is_same_v<Smoother, FixedLagSmoother>) {
      if (t + 1 == static_cast<std::size_t>(methods::StreamingOptions{}.reserve_after_updates)) {
        sm.reserve(p.epoch_factors.size() - t - 1);
        if (reserve_ms) *reserve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
      }
    }
  }
  return us;
}

void time_counters(benchmark::State& state, const std::vector<double>& us) {
  state.counters["median_us"] = quantile(us, 0.5);
  state.counters["p95_us"] = quantile(us, 0.95);
  state.counters["p99_us"] = quantile(us, 0.99);
  state.counters["max_us"] = *std::max_element(us.begin(), us.end());
  const std::vector<double> last(us.end() - std::min<std::ptrdiff_t>(100, static_cast<std::ptrdiff_t>(us.size())), us.end());
  state.counters["last100_median_us"] = quantile(last, 0.5);
  state.counters["last100_max_us"] = *std::max_element(last.begin(), last.end());
}

methods::StreamingOptions stream_options(methods::SmootherKind kind) {
  methods::StreamingOptions o;
  o.smoother = kind;
  return o;
}

/// `scale`: the relinearisation thresholds of `canyon run --stream` times this.
void bm_incremental_gnss(benchmark::State& state, int n, double scale) {
  const BatchReference& batch = batch_reference(n);
  methods::StreamingOptions o = stream_options(methods::SmootherKind::Incremental);
  o.position_threshold_m *= scale;
  o.velocity_threshold_mps *= scale;
  o.clock_threshold_m *= scale;
  o.drift_threshold_mps *= scale;
  const FactorGraph& graph = batch.problem.graph;
  std::vector<double> us;
  double gap = NAN, finish_gap = NAN, finish_ms = NAN, reserve_ms = NAN;
  for (auto _ : state) {
    IncrementalSmoother sm(methods::smoother_settings(o));
    us = stream_updates(sm, n, &reserve_ms);
    state.SetIterationTime(std::accumulate(us.begin(), us.end(), 0.0) * 1e-6);
    gap = 100.0 * (graph.error(sm.estimate()) - batch.cost) / batch.cost;
    const auto t0 = std::chrono::steady_clock::now();
    sm.finish();
    finish_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    finish_gap = 100.0 * (graph.error(sm.estimate()) - batch.cost) / batch.cost;
  }
  time_counters(state, us);
  state.counters["epochs"] = n;
  state.counters["cost_gap_pct"] = gap;
  state.counters["finish_gap_pct"] = finish_gap;
  state.counters["finish_ms"] = finish_ms;
  state.counters["reserve_ms"] = reserve_ms;
  state.counters["batch_iterations"] = batch.iterations;
}

void bm_fixed_lag_gnss(benchmark::State& state, int n) {
  std::vector<double> us;
  for (auto _ : state) {
    const methods::StreamingOptions o = stream_options(methods::SmootherKind::FixedLag);
    FixedLagSmootherSettings fs;
    fs.incremental = methods::smoother_settings(o);
    fs.lag_s = o.lag_s;
    FixedLagSmoother sm(fs);
    us = stream_updates(sm, n);
    state.SetIterationTime(std::accumulate(us.begin(), us.end(), 0.0) * 1e-6);
  }
  time_counters(state, us);
  state.counters["epochs"] = n;
}

}  // namespace

void register_smoother_gnss_benchmarks() {
  for (int permille : {300, 100, 30, 10})
    benchmark::RegisterBenchmark(("smoother_gnss_thresholds/incremental/3600/" + std::to_string(permille)).c_str(),
                                 bm_incremental_gnss, 3600, permille / 1000.0)
        ->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
  for (int n : {3600, 36000}) {
    benchmark::RegisterBenchmark(("smoother_gnss/incremental/" + std::to_string(n)).c_str(), bm_incremental_gnss, n, 1.0)
        ->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
    benchmark::RegisterBenchmark(("smoother_gnss/fixed_lag/" + std::to_string(n)).c_str(), bm_fixed_lag_gnss, n)
        ->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
  }
}
