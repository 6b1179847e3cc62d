// SPDX-License-Identifier: MIT
#pragma once
/// \file carrier_continuity.hpp
/// Carrier-phase continuity between two receiver epochs: for each satellite and signal, whether the
/// phase at the later epoch continues the phase at the earlier one (same integer ambiguity), so that
/// their difference is a time-differenced carrier phase (TDCP, factors/tdcp_factor.hpp). Every link
/// that is not continuous gets the first reason found, in this order:
///
///  1. no phase at one of the epochs (a phase of exactly 0 cycles is the converters' placeholder of an
///     invalid accumulated delta range: GNSSToRINEX writes 0.000 with LLI 2);
///  2. the epochs lie further apart than max_interval_s, or the receiver clock restarted in between
///     (the phase accumulates on the receiver clock);
///  3. what the receiver says: Android AccumulatedDeltaRangeState without VALID, with RESET or
///     CYCLE_SLIP at the later epoch; HALF_CYCLE_REPORTED without HALF_CYCLE_RESOLVED at either
///     epoch (a half cycle resolved between them would jump by λ/2); RINEX LLI bit 0 (loss of lock)
///     at the later epoch, bit 1 (half-cycle ambiguity) at either;
///  4. Doppler consistency: the phase change λΔΦ against the integral of the range rate, trapezoidal,
///     (ṙ_{k−1} + ṙ_k) Δt / 2 (one rate alone when the other is missing, untested when both are);
///     with σ_ṙ the rates' 1-σ (the source's, else doppler_sigma_mps) the integral has
///     σ = Δt/2 · √(σ²_{k−1} + σ²_k), and the trapezoid's own error for a range acceleration that
///     changes at j m/s³ (a car braking, the phone swinging) is j Δt³ / 12. The threshold is
///     doppler_k_sigma σ + jerk_mps3 Δt³ / 12: with σ_ṙ = 0.1 m/s, Δt = 1 s, k = 5 and j = 2 it is
///     0.52 m (2.7 L1 cycles) — a slip of a few cycles passes, a reset of the accumulator does not;
///  5. geometry-free: for a satellite with two carriers both continuous after 1-4, the change of
///     λ₁Φ₁ − λ₂Φ₂ is the change of the ionosphere's dispersive delay (≈ 0.13 m per TECU on L1/L5:
///     mm per second) plus the phase noise; a change beyond gf_k_sigma · √2 · √(σ₁² + σ₂²) +
///     gf_rate_mps Δt breaks both links (which carrier slipped is not known). With σ = 1 cm per
///     phase, k = 4 and 0.02 m/s it is 0.10 m at 1 s: one L1 cycle (0.19 m) or one L5 cycle (0.25 m) is found.
///
/// Sign: the phase grows with the range (RINEX; Android ADR / λ), as `range_rate_mps` does
/// (observation.hpp), so λΔΦ ≈ ∫ṙ dt with the receiver clock drift in both.
/// Allocation-free once the output vector has grown (carrier_links reuses it).

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <canyon/gnss/observation.hpp>

namespace canyon::gnss {

/// Why a carrier link is not continuous (None: it is).
enum class CarrierBreak : std::uint8_t {
  None,             ///< continuous: the phase difference is a TDCP measurement
  NoPhase,          ///< no phase at one of the two epochs
  Interval,         ///< the epochs are further apart than max_interval_s (or not in time order)
  ClockReset,       ///< the receiver clock restarted between the epochs
  AdrNotValid,      ///< Android ADR state without VALID at one of the epochs
  AdrReset,         ///< Android ADR RESET at the later epoch
  AdrCycleSlip,     ///< Android ADR CYCLE_SLIP at the later epoch
  HalfCycle,        ///< half-cycle ambiguity unresolved at either epoch (ADR state or RINEX LLI bit 1)
  LossOfLock,       ///< RINEX LLI bit 0 at the later epoch
  DopplerMismatch,  ///< the phase change disagrees with the integrated Doppler
  GeometryFree,     ///< the geometry-free phase of the satellite's two carriers jumped
};
inline constexpr int kNumCarrierBreaks = 11;

inline const char* to_string(CarrierBreak b) noexcept {
  switch (b) {
    case CarrierBreak::None: return "continuous";
    case CarrierBreak::NoPhase: return "no phase";
    case CarrierBreak::Interval: return "interval too long";
    case CarrierBreak::ClockReset: return "receiver clock reset";
    case CarrierBreak::AdrNotValid: return "ADR not valid";
    case CarrierBreak::AdrReset: return "ADR reset";
    case CarrierBreak::AdrCycleSlip: return "ADR cycle slip";
    case CarrierBreak::HalfCycle: return "half cycle unresolved";
    case CarrierBreak::LossOfLock: return "loss of lock (LLI)";
    case CarrierBreak::DopplerMismatch: return "Doppler mismatch";
    case CarrierBreak::GeometryFree: return "geometry-free jump";
  }
  return "?";
}

/// Thresholds of the continuity tests (the file comment derives them).
struct CarrierContinuitySettings {
  double max_interval_s = 2.5;      ///< longest link: one missing epoch at 1 Hz
  double doppler_sigma_mps = 0.1;   ///< σ of a range rate whose source gives none (RINEX)
  double doppler_k_sigma = 5.0;     ///< Doppler test at this many σ of the integrated rate
  double jerk_mps3 = 2.0;           ///< change of the range acceleration the trapezoid must allow
  double phase_sigma_m = 0.01;      ///< σ of a phase whose source gives none (phone: noise and multipath)
  double gf_k_sigma = 4.0;          ///< geometry-free test at this many σ
  double gf_rate_mps = 0.02;        ///< allowed ionospheric rate of the geometry-free phase (≈ 0.15 TECU/s)
};

/// One satellite's signal between two epochs.
struct CarrierLink {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  SatId sat{};
  SignalCode code{};
  std::size_t signal_prev = 0, signal_now = 0;  ///< indices into ObservationLog::signals
  double dt_s = kNaN;                           ///< t_k − t_{k−1}
  double wavelength_m = kNaN;
  double delta_phase_m = kNaN;     ///< λ (Φ_k − Φ_{k−1})
  double phase_sigma_m = kNaN;     ///< 1-σ of delta_phase_m: √(σ²_{k−1} + σ²_k)
  double doppler_delta_m = kNaN;   ///< integrated range rate over the interval, NaN if untested
  double doppler_threshold_m = kNaN;
  CarrierBreak status = CarrierBreak::NoPhase;
  bool continuous() const noexcept { return status == CarrierBreak::None; }
  /// λΔΦ − ∫ṙ dt (NaN when the Doppler test did not run).
  double doppler_misfit_m() const noexcept { return delta_phase_m - doppler_delta_m; }
};

/// Counts of links by status.
struct CarrierContinuityCounts {
  std::array<std::size_t, kNumCarrierBreaks> by_status{};
  std::size_t doppler_untested = 0;  ///< continuous links whose Doppler test could not run
  void add(const CarrierLink& l) noexcept {
    ++by_status[static_cast<std::size_t>(l.status)];
    if (l.continuous() && !std::isfinite(l.doppler_delta_m)) ++doppler_untested;
  }
  std::size_t continuous() const noexcept { return by_status[0]; }
  std::size_t of(CarrierBreak b) const noexcept { return by_status[static_cast<std::size_t>(b)]; }
  std::size_t broken() const noexcept {
    std::size_t n = 0;
    for (std::size_t i = 1; i < by_status.size(); ++i) n += by_status[i];
    return n;
  }
  /// "continuous 1234, Doppler mismatch 5, ..." (statuses with a count only).
  std::string report() const {
    std::string s;
    for (int i = 0; i < kNumCarrierBreaks; ++i)
      if (by_status[static_cast<std::size_t>(i)] > 0)
        s += std::string(s.empty() ? "" : ", ") + to_string(static_cast<CarrierBreak>(i)) + " " +
             std::to_string(by_status[static_cast<std::size_t>(i)]);
    return s.empty() ? "no carrier links" : s;
  }
};

namespace detail {

// Android GnssMeasurement AccumulatedDeltaRangeState bits (the values of io::android_adr).
inline constexpr std::uint16_t kAdrValid = 1, kAdrReset = 2, kAdrCycleSlip = 4, kAdrHalfCycleResolved = 8,
                               kAdrHalfCycleReported = 16;

/// A usable phase: finite and not the 0.000 placeholder.
inline bool has_phase(const SignalObservation& o) noexcept {
  return std::isfinite(o.carrier_phase_cycles) && o.carrier_phase_cycles != 0.0 && std::isfinite(o.wavelength_m());
}
inline bool half_cycle_unresolved(const SignalObservation& o) noexcept {
  if (o.adr_state != 0)
    return (o.adr_state & kAdrHalfCycleReported) != 0 && (o.adr_state & kAdrHalfCycleResolved) == 0;
  return (o.lli[1] & 2) != 0;
}

/// Tests 1-3 of the file comment (what the receiver and the epochs say).
inline CarrierBreak receiver_status(const SignalObservation& a, const SignalObservation& b, double dt_s,
                                    bool clock_reset, const CarrierContinuitySettings& s) noexcept {
  if (!has_phase(a) || !has_phase(b)) return CarrierBreak::NoPhase;
  if (!(dt_s > 0.0) || dt_s > s.max_interval_s) return CarrierBreak::Interval;
  if (clock_reset) return CarrierBreak::ClockReset;
  const bool android = a.adr_state != 0 || b.adr_state != 0;
  if (android) {
    if (!(a.adr_state & kAdrValid) || !(b.adr_state & kAdrValid)) return CarrierBreak::AdrNotValid;
    if (b.adr_state & kAdrReset) return CarrierBreak::AdrReset;
    if (b.adr_state & kAdrCycleSlip) return CarrierBreak::AdrCycleSlip;
  } else if (b.lli[1] & 1) {
    return CarrierBreak::LossOfLock;
  }
  if (half_cycle_unresolved(a) || half_cycle_unresolved(b)) return CarrierBreak::HalfCycle;
  if (b.flags & kObsCycleSlip) return android ? CarrierBreak::AdrCycleSlip : CarrierBreak::LossOfLock;
  return CarrierBreak::None;
}

/// Test 4: fills doppler_delta_m / doppler_threshold_m and breaks the link on a mismatch.
inline void doppler_test(const SignalObservation& a, const SignalObservation& b, const CarrierContinuitySettings& s,
                         CarrierLink& l) noexcept {
  const double ra = a.range_rate_mps(), rb = b.range_rate_mps();
  const auto sigma = [&](const SignalObservation& o) {
    return o.pseudorange_rate_sigma_mps > 0.0 ? o.pseudorange_rate_sigma_mps : s.doppler_sigma_mps;
  };
  const double dt = l.dt_s;
  double sd = 0.0;
  if (std::isfinite(ra) && std::isfinite(rb)) {
    l.doppler_delta_m = 0.5 * (ra + rb) * dt;
    sd = 0.5 * dt * std::hypot(sigma(a), sigma(b));
  } else if (std::isfinite(ra) || std::isfinite(rb)) {
    const bool use_a = std::isfinite(ra);
    l.doppler_delta_m = (use_a ? ra : rb) * dt;
    sd = dt * sigma(use_a ? a : b);  // one rate stands for the interval
  } else {
    return;
  }
  l.doppler_threshold_m = s.doppler_k_sigma * sd + s.jerk_mps3 * dt * dt * dt / 12.0;
  if (!(std::fabs(l.doppler_misfit_m()) <= l.doppler_threshold_m)) l.status = CarrierBreak::DopplerMismatch;
}

inline double phase_sigma_m(const SignalObservation& o, const CarrierContinuitySettings& s) noexcept {
  const double v = o.carrier_phase_sigma_cycles * o.wavelength_m();
  return v > 0.0 && std::isfinite(v) ? v : s.phase_sigma_m;
}

/// Test 5 over the links of one epoch pair (`first`: where this pair's links start in `out`).
inline void geometry_free_test(std::vector<CarrierLink>& out, std::size_t first, const CarrierContinuitySettings& s) {
  for (std::size_t i = first; i < out.size(); ++i) {
    if (!out[i].continuous()) continue;
    for (std::size_t j = i + 1; j < out.size(); ++j) {
      CarrierLink& a = out[i];
      CarrierLink& b = out[j];
      if (!(b.sat == a.sat) || !b.continuous() || b.code.band == a.code.band) continue;
      const double gf = a.delta_phase_m - b.delta_phase_m;
      const double tol = s.gf_k_sigma * std::hypot(a.phase_sigma_m, b.phase_sigma_m) + s.gf_rate_mps * a.dt_s;
      if (!(std::fabs(gf) <= tol)) a.status = b.status = CarrierBreak::GeometryFree;
      break;  // one pair per satellite: the first two bands
    }
  }
}

}  // namespace detail

/// The links of every signal with a phase at epoch `now` or at epoch `prev` of `log` (matched by
/// satellite and signal code), appended to `out`; `clock_reset`: the receiver clock restarted in
/// between. Returns the number appended. Allocation-free once `out` has grown.
inline std::size_t carrier_links(const ObservationLog& log, std::size_t prev, std::size_t now, bool clock_reset,
                                 const CarrierContinuitySettings& s, std::vector<CarrierLink>& out) {
  const std::size_t first = out.size();
  const double dt = log.epochs[now].time - log.epochs[prev].time;
  const SignalSpan a_sig = log.signals_of(prev), b_sig = log.signals_of(now);
  const std::size_t a0 = log.epochs[prev].first, b0 = log.epochs[now].first;
  for (std::size_t j = 0; j < b_sig.size(); ++j) {
    const SignalObservation& b = b_sig[j];
    const SignalObservation* a = nullptr;
    std::size_t ai = 0;
    for (std::size_t i = 0; i < a_sig.size() && !a; ++i)
      if (a_sig[i].sat == b.sat && a_sig[i].code == b.code) a = &a_sig[i], ai = i;
    if (!detail::has_phase(b) && !(a && detail::has_phase(*a))) continue;  // no carrier on this signal
    CarrierLink l;
    l.sat = b.sat;
    l.code = b.code;
    l.signal_now = b0 + j;
    l.signal_prev = a ? a0 + ai : l.signal_now;
    l.dt_s = dt;
    l.wavelength_m = b.wavelength_m();
    l.status = a ? detail::receiver_status(*a, b, dt, clock_reset, s) : CarrierBreak::NoPhase;
    if (a && detail::has_phase(*a) && detail::has_phase(b)) {
      l.delta_phase_m = (b.carrier_phase_cycles - a->carrier_phase_cycles) * l.wavelength_m;
      l.phase_sigma_m = std::hypot(detail::phase_sigma_m(*a, s), detail::phase_sigma_m(b, s));
    }
    if (l.continuous()) detail::doppler_test(*a, b, s, l);
    out.push_back(l);
  }
  detail::geometry_free_test(out, first, s);
  return out.size() - first;
}

/// The carrier links of a sequence of epochs: `links[first[t], first[t + 1])` join epoch
/// `epoch_index[t − 1]` to `epoch_index[t]` of the log (first[0] = first[1] = 0: nothing before the
/// first epoch), with their counts by status.
struct CarrierLinkSeries {
  std::vector<CarrierLink> links;
  std::vector<std::size_t> first;  ///< size: epochs + 1 (empty: no links computed)
  CarrierContinuityCounts counts;
  bool empty() const noexcept { return first.empty(); }
  std::size_t begin_of(std::size_t t) const noexcept { return t < first.size() ? first[t] : links.size(); }
  std::size_t end_of(std::size_t t) const noexcept { return t + 1 < first.size() ? first[t + 1] : links.size(); }
};

/// The links between consecutive entries of `epoch_index` (epoch numbers of `log`, increasing);
/// `clock_reset[t]` (empty, or one per entry) marks a receiver clock restart between entries t − 1 and t.
inline CarrierLinkSeries carrier_link_series(const ObservationLog& log, const std::vector<std::size_t>& epoch_index,
                                             const std::vector<std::uint8_t>& clock_reset,
                                             const CarrierContinuitySettings& s = {}) {
  CarrierLinkSeries r;
  r.first.assign(epoch_index.size() + 1, 0);
  for (std::size_t t = 1; t < epoch_index.size(); ++t) {
    r.first[t] = r.links.size();
    const bool reset = t < clock_reset.size() && clock_reset[t] != 0;
    carrier_links(log, epoch_index[t - 1], epoch_index[t], reset, s, r.links);
  }
  r.first[epoch_index.size()] = r.links.size();
  for (const CarrierLink& l : r.links) r.counts.add(l);
  return r;
}

}  // namespace canyon::gnss
