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
  FactorGraph graph;
  Values initial;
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

/// The FGO-CV graph of `in` (see the top of this file): segments split at gaps > max_gap_s, clock
/// links cut at receiver clock restarts; epochs before the first single-point fix start from it.
inline GnssGraphProblem make_fgo_cv_graph(const methods::MethodInput& in, const methods::MethodConfig& cfg) {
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
  for (std::size_t t = 0; t < n; ++t) {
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
    p.initial.insert(position_key(t), pos);
    p.initial.insert(velocity_key(t), vel);
    p.initial.insert(clock_drift_key(t), Eigen::Matrix<double, 1, 1>(drift));
    for (int s = 0; s < gnss::kNumSystems; ++s)
      if (clk[s]) p.initial.insert(clock_bias_key(t, s), Eigen::Matrix<double, 1, 1>(bias[s]));
    pr += static_cast<std::size_t>(add_gnss_factors(p.graph, t, in.epochs[t].measurements, sel[t], clk, true, cfg, kernel).pseudoranges);
    if (t == 0 || seg_of[t] != seg_of[t - 1]) continue;
    const double dt = in.epochs[t].time - in.epochs[t - 1].time;
    if (cfg.clock_model_drift() && !in.clock_reset_at(t))
      add_clock_link(p.graph, t, dt, clk, clk, cfg, in.clock_steering_step_m(t - 1, t));
    add_cv_factor(p.graph, t, dt, cfg);
    if (sel[t].range_rates < 4 || sel[t - 1].range_rates < 4) add_smm_factor(p.graph, t, dt, pos, cfg);
  }
  p.satellites_per_epoch = n ? static_cast<double>(pr) / static_cast<double>(n) : 0.0;
  return p;
}

/// The simulated dense-urban walk of `epochs` GNSS epochs from 08:20 GPST: at 1 Hz up to 3 600
/// epochs, at 10 Hz beyond (36 000 epochs: the same hour; the Nagoya file's GPS ephemerides, used
/// within 2 h of their reference times 08:00 and 10:00, cover 6 hours, not 10). Walks up and down the 340 m of sidewalk of the dense-urban preset with a 15 s stop
/// at the crossing, GPS + BeiDou L1/B1I only, simulator seed 22 (the bundled dense-urban scenario's).
inline GnssGraphProblem make_simulated_gnss_problem(int epochs, const std::string& nav_path) {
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
  const methods::MethodInput in =
      methods::prepare_input(r.observation_log(), nav.ephemerides, methods::spp_settings(cfg, nav.header.gps_iono), nullptr);
  GnssGraphProblem p = make_fgo_cv_graph(in, cfg);
  p.nlos_fraction = static_cast<double>(r.nlos_count()) / static_cast<double>(std::max<std::size_t>(1, r.signal_count()));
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
