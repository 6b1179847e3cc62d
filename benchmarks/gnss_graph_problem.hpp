// SPDX-License-Identifier: MIT
#pragma once
// Realistic GNSS graphs for the batch benchmarks, built the way the FGO-CV method builds its graph
// (methods/fgo.hpp) and from the same factor builders (methods/epoch_factors.hpp): per epoch
// Position, Velocity, ClockDrift and one ClockBias per constellation; a pseudorange factor
// (eqs. (3)-(4)) and a Doppler factor (eqs. (5)-(7)) per selected measurement, Huber k = 1.345;
// between epochs the clock model (bias integrates the drift, drift a random walk), the CV factor
// (eq. (15)) and, where an epoch has fewer than 4 range rates, the SMM bridge (eq. (18)). Initial
// values are the single-point solutions, carried forward where an epoch has none. Two sources:
//   - simulated: canyon's simulator (sim/simulator.hpp) walking up and down the dense-urban street
//     (Mong Kok-like, buildings 20-150 m) with GPS + BeiDou, satellite orbits and clocks from the
//     bundled Nagoya broadcast navigation file, fixed seed; its observation log goes through the
//     methods' front end (methods/prepare.hpp: SPP, masks, corrections) like a phone log does;
//   - the smartLoc Berlin Potsdamer Platz drive (data/smartloc-berlin), prepared as the tool does.
// The graph differs from run_fgo's only where run_fgo repairs degenerate input (dropping epochs an
// indeterminate system reports), which neither input needs.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <canyon/factors.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/prepare.hpp>
#include <canyon/sim/simulator.hpp>

namespace canyon::bench {

struct GnssGraphProblem {
  FactorGraph graph;  ///< the whole graph (empty when built per epoch)
  Values initial;
  /// Built per epoch (make_fgo_cv_graph's `per_epoch`): epoch t's new factors and variables, in the
  /// order a streaming smoother receives them; `graph` and `initial` are then empty.
  std::vector<FactorGraph> epoch_factors;
  std::vector<Values> epoch_values;
  int epochs = 0;
  double satellites_per_epoch = 0.0;  ///< pseudorange factors per epoch
  double nlos_fraction = NAN;         ///< simulated only: NLOS share of the received GPS + BeiDou signals
};

/// The method configuration of the benchmark graphs: canyon's defaults with Huber k = 1.345.
inline methods::MethodConfig gnss_graph_config() {
  methods::MethodConfig cfg;
  cfg.kernel = "huber:1.345";
  return cfg;
}

/// Adds a weak prior (1 km, 10 m/s) on every variable of `v` that no factor of `g` touches. A streaming
/// smoother takes an epoch only when each new variable has a factor in it; a clock bias at the start
/// of a segment with no measurement of its system there is otherwise tied only to the next epoch.
inline void anchor_untouched(FactorGraph& g, const Values& v) {
  std::vector<RawKey> touched;
  for (const auto& store : g.stores())
    if (store)
      for (std::size_t i = 0; i < store->capacity(); ++i)
        if (store->alive(i))
          for (RawKey k : store->keys_of(i)) touched.push_back(k);
  std::sort(touched.begin(), touched.end());
  auto is_touched = [&](RawKey k) { return std::binary_search(touched.begin(), touched.end(), k); };
  auto anchor = [&](auto tag, double sigma) {
    using V = decltype(tag);
    v.for_each<V>([&](Key<V> k, const auto& x) {
      if (!is_touched(k.raw())) g.add(PriorFactor<V>(k, x, NoiseModel<V::dim>::isotropic(sigma)));
    });
  };
  anchor(Position{}, 1e3);
  anchor(Velocity{}, 10.0);
  anchor(ClockBias{}, 1e3);
  anchor(ClockDrift{}, 10.0);
}

/// The FGO-CV graph of `in` (see the top of this file): segments split at gaps > max_gap_s, clock
/// links cut at receiver clock restarts; epochs before the first single-point fix start from it.
/// `per_epoch`: into epoch_factors / epoch_values instead (each factor with its newest epoch), with
/// anchor_untouched on each epoch's new variables.
inline GnssGraphProblem make_fgo_cv_graph(const methods::MethodInput& in, const methods::MethodConfig& cfg,
                                          bool per_epoch = false) {
  using namespace canyon::methods;
  GnssGraphProblem p;
  const std::size_t n = in.epochs.size();
  p.epochs = static_cast<int>(n);
  const RobustKernel kernel = cfg.robust_kernel();
  std::vector<EpochSelection> sel(n);
  std::vector<int> seg_of(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    sel[t] = select_measurements(in.epochs[t].measurements, cfg);
    if (t > 0) seg_of[t] = seg_of[t - 1] + (in.epochs[t].time - in.epochs[t - 1].time > cfg.max_gap_s ? 1 : 0);
  }
  std::vector<ClockSet> seg_clk(static_cast<std::size_t>(n ? seg_of.back() + 1 : 0));
  for (auto& c : seg_clk) c.fill(0);
  for (std::size_t t = 0; t < n; ++t)
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (sel[t].per_clock[s] > 0) seg_clk[seg_of[t]][s] = 1;
  // Initial values: the SPP solution, else the last one propagated by its velocity and drift.
  Eigen::Vector3d pos = Eigen::Vector3d::Constant(NAN), vel = Eigen::Vector3d::Zero();
  std::array<double, gnss::kNumSystems> bias{};
  double drift = 0.0;
  std::size_t first = 0;
  while (first < n && !in.epochs[first].has_position()) ++first;
  if (first == n) throw Error("make_fgo_cv_graph: no epoch has a single-point fix");
  std::size_t pr = 0;
  if (per_epoch) {
    p.epoch_factors.resize(n);
    p.epoch_values.resize(n);
  }
  for (std::size_t t = 0; t < n; ++t) {
    FactorGraph& graph = per_epoch ? p.epoch_factors[t] : p.graph;
    Values& values = per_epoch ? p.epoch_values[t] : p.initial;
    const auto& e = in.epochs[std::max(t, first)];
    if (e.has_position()) {
      pos = e.position_ecef_m;
      if (e.has_velocity) vel = e.velocity_ecef_mps;
      if (std::isfinite(e.clock_drift_mps)) drift = e.clock_drift_mps;
      for (int s = 0; s < gnss::kNumSystems; ++s)
        if (std::isfinite(e.clock_bias_m[s])) bias[s] = e.clock_bias_m[s];
    } else if (t > 0) {
      const double dt = in.epochs[t].time - in.epochs[t - 1].time;
      pos += vel * dt;
      for (double& b : bias) b += drift * dt;
    }
    const ClockSet& clk = seg_clk[seg_of[t]];
    values.insert(position_key(t), pos);
    values.insert(velocity_key(t), vel);
    values.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(drift));
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (clk[s]) values.insert(clock_bias_key(t, s), Eigen::Matrix<double, 1, 1>(bias[s]));
    pr += static_cast<std::size_t>(add_gnss_factors(graph, t, in.epochs[t].measurements, sel[t], clk, true, cfg, kernel).pseudoranges);
    if (t > 0 && seg_of[t] == seg_of[t - 1]) {
      const double dt = in.epochs[t].time - in.epochs[t - 1].time;
      if (cfg.clock_model_drift() && !in.clock_reset_at(t))
        add_clock_link(graph, t, dt, clk, clk, cfg, in.clock_steering_step_m(t - 1, t));
      add_cv_factor(graph, t, dt, cfg);
      if (sel[t].range_rates < 4 || sel[t - 1].range_rates < 4) add_smm_factor(graph, t, dt, pos, cfg);
    }
    if (per_epoch) anchor_untouched(graph, values);
  }
  p.satellites_per_epoch = n ? static_cast<double>(pr) / static_cast<double>(n) : 0.0;
  return p;
}

/// The prepared input of the simulated dense-urban walk of `epochs` GNSS epochs from 08:20 GPST: at
/// 1 Hz up to 3 600 epochs, at 10 Hz beyond (36 000 epochs: the same hour; the Nagoya file's GPS
/// ephemerides, used within 2 h of their reference times 08:00 and 10:00, cover 6 hours, not 10).
/// Walks up and down the 340 m of sidewalk of the dense-urban preset with a 15 s stop at the
/// crossing, GPS + BeiDou L1/B1I only, simulator seed 22 (the bundled dense-urban scenario's).
/// `nlos_fraction`: the NLOS share of the received signals.
inline methods::MethodInput make_simulated_gnss_input(int epochs, const std::string& nav_path, double* nlos_fraction) {
  sim::ScenarioSettings s = sim::scenario_preset("dense-urban", nav_path, 22);
  s.gnss.systems = {gnss::System::GPS, gnss::System::BeiDou};
  s.gnss.rate_hz = epochs > 3600 ? 10.0 : 1.0;
  s.duration_s = (epochs - 1) / s.gnss.rate_hz;
  const double az = s.city.street_azimuth_deg * gnss::kPi / 180.0;
  const double off = s.city.street_width_m / 2 - 4.0;
  auto at = [&](double along, double stop) {
    return sim::Waypoint{along * std::sin(az) + off * std::cos(az), along * std::cos(az) - off * std::sin(az), stop};
  };
  s.walk.path = {at(-170, 0)};
  while (s.walk.path.size() < 4 + 4 * static_cast<std::size_t>(s.duration_s / 500.0))
    for (const auto& w : {at(-40, 15), at(170, 0), at(-40, 15), at(-170, 0)}) s.walk.path.push_back(w);
  const sim::SimulationResult r = sim::simulate(s);
  const io::RinexNavData nav = io::read_rinex_nav(nav_path);
  const methods::MethodConfig cfg = gnss_graph_config();
  *nlos_fraction = static_cast<double>(r.nlos_count()) / static_cast<double>(std::max<std::size_t>(1, r.signal_count()));
  return methods::prepare_input(r.observation_log(), nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), nullptr);
}

/// The FGO-CV graph of the simulated dense-urban walk (make_simulated_gnss_input).
inline GnssGraphProblem make_simulated_gnss_problem(int epochs, const std::string& nav_path) {
  double nlos = NAN;
  const methods::MethodInput in = make_simulated_gnss_input(epochs, nav_path, &nlos);
  GnssGraphProblem p = make_fgo_cv_graph(in, gnss_graph_config());
  p.nlos_fraction = nlos;
  return p;
}

/// The smartLoc Berlin Potsdamer Platz drive (`xz_path`: the bundled .txt.xz input), prepared as
/// the canyon tool prepares a smartLoc input.
inline GnssGraphProblem make_smartloc_problem(const std::string& xz_path) {
  std::string text;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(("xz -dc '" + xz_path + "'").c_str(), "r"), pclose);
  if (!pipe) throw Error("make_smartloc_problem: cannot run xz on " + xz_path);
  char buf[1 << 16];
  std::size_t got;
  while ((got = fread(buf, 1, sizeof buf, pipe.get())) > 0) text.append(buf, got);
  if (text.empty()) throw Error("make_smartloc_problem: " + xz_path + " decompressed to nothing (xz missing?)");
  const io::SmartLocInput sl = io::parse_smartloc_input(xz_path, text);
  const methods::MethodConfig cfg = gnss_graph_config();
  methods::MethodInput in;
  in.epochs = io::prepare_smartloc_epochs(sl, methods::spp_settings(cfg, {}));
  return make_fgo_cv_graph(in, cfg);
}

}  // namespace canyon::bench
