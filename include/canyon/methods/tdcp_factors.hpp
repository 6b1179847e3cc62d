// SPDX-License-Identifier: MIT
#pragma once
/// \file tdcp_factors.hpp
/// The time-differenced carrier-phase factors (factors/tdcp_factor.hpp) of the link of epoch t to
/// epoch t − 1 in a factor-graph method: one per continuous carrier link
/// (MethodInput::carrier, gnss/carrier_continuity.hpp) of a satellite whose prepared measurement
/// passes the method's selection (pseudorange_selected: ephemeris, elevation and C/N0 masks) at
/// both epochs, computed from the same broadcast record at both (iode and toe), and whose receiver
/// clock exists at both. The satellite state, its clock and the
/// goGPS cofactor q (gnss/weighting.hpp, the C/N0 and elevation model of eq. (4)) come from the
/// prepared measurements; the signal's own phase is the link's.
///
/// σ = tdcp_sigma_m · √q. The phase's thermal noise on a phone is mm (Android's ADR uncertainty),
/// but its difference over 1 s also carries the change of multipath and of
/// the antenna's phase pattern as the phone moves: that is cm, and it grows at low C/N0 and
/// elevation the way the pseudorange noise does, hence the same cofactor.
///
/// tdcp_signals = one (default): one factor per satellite, on the signal the front end chose for
/// its pseudorange when that link is continuous, else on its first continuous signal. The L1 and
/// L5 differences of one satellite share the geometry, the clocks and most of their multipath
/// change, so two factors would count nearly the same information twice with independent noise;
/// `all` adds every continuous signal (each with the σ above) for whoever wants it.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <canyon/factors.hpp>
#include <canyon/gnss/carrier_continuity.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/method_config.hpp>

namespace canyon::methods {

namespace detail {

/// The prepared measurement of `sat` in `ms` that the method selects, nullptr if none.
inline const gnss::PreparedMeasurement* selected_measurement_of(const std::vector<gnss::PreparedMeasurement>& ms,
                                                                const gnss::SatId& sat, const MethodConfig& cfg) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const gnss::PreparedMeasurement& m : ms)
    if (m.sat == sat) return pseudorange_selected(m, cfg, nan) ? &m : nullptr;
  return nullptr;
}

}  // namespace detail

/// σ of a TDCP factor from the prepared measurement of its satellite at the later epoch (file comment).
inline double tdcp_sigma_m(const gnss::PreparedMeasurement& m, const MethodConfig& cfg) noexcept {
  const double q = std::isfinite(m.cofactor) && m.cofactor > 0.0 ? m.cofactor : 1.0;
  return cfg.tdcp_sigma_m * std::sqrt(q);
}

/// The TDCP factors of the link of epoch t (≥ 1) to t − 1 (file comment) for the receiver clocks
/// present at both epochs (`before`, `now`); returns the number added.
inline int add_tdcp_factors(FactorGraph& g, std::uint64_t t, const MethodInput& in, const ClockSet& before,
                            const ClockSet& now, const MethodConfig& cfg, const RobustKernel& kernel) {
  if (in.carrier.empty() || t == 0 || t >= in.epochs.size()) return 0;
  const auto& ms0 = in.epochs[t - 1].measurements;
  const auto& ms1 = in.epochs[t].measurements;
  const bool all = cfg.tdcp_signals == "all";
  std::array<std::uint8_t, gnss::kNumSatSlots> done{};
  int n = 0;
  // pass 0: the front end's signal of each satellite; pass 1 (tdcp_signals = one): satellites still
  // without a factor take their first continuous signal; with `all` pass 0 takes every signal.
  for (int pass = 0; pass < (all ? 1 : 2); ++pass)
    for (std::size_t i = in.carrier.begin_of(t); i < in.carrier.end_of(t); ++i) {
      const gnss::CarrierLink& l = in.carrier.links[i];
      const int slot = gnss::dense_index(l.sat);
      if (!l.continuous() || slot < 0 || (!all && done[static_cast<std::size_t>(slot)])) continue;
      const gnss::PreparedMeasurement* m0 = detail::selected_measurement_of(ms0, l.sat, cfg);
      const gnss::PreparedMeasurement* m1 = detail::selected_measurement_of(ms1, l.sat, cfg);
      if (!m0 || !m1 || (!all && pass == 0 && !(l.code == m1->signal))) continue;
      // a new broadcast record between the epochs moves the orbit and clock by up to dm: not a TDCP
      if (m0->satellite.iode != m1->satellite.iode || m1->satellite.toe - m0->satellite.toe != 0.0) continue;
      const int s = detail::clock_index(l.sat.system);
      if (!before[s] || !now[s]) continue;
      g.add(TdcpFactor(position_key(t - 1), position_key(t), clock_bias_key(t - 1, s), clock_bias_key(t, s),
                       l.delta_phase_m, m1->satellite_clock_m - m0->satellite_clock_m, m0->satellite.position_m,
                       m1->satellite.position_m, l.sat.system, tdcp_sigma_m(*m1, cfg), kernel,
                       in.clock_steering_step_m(t - 1, t)));
      done[static_cast<std::size_t>(slot)] = 1;
      ++n;
    }
  return n;
}

}  // namespace canyon::methods
