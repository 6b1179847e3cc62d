// SPDX-License-Identifier: MIT
#pragma once
/// \file observation.hpp
/// The GNSS observation model every canyon reader produces (RINEX obs, Android GnssLogger, GSDC).
///
/// One `ObservationLog` holds all epochs of a recording. Measurements are stored contiguously: one
/// vector of `SignalObservation` (one element per satellite and signal) and, per `ObsEpoch`, the index
/// range of its measurements. No maps, no per-epoch allocation; an epoch's measurements are a span.
///
/// Conventions (RINEX 3.05 §5.2 and Android `GnssMeasurement`):
///   - pseudorange_m: code pseudorange, m (blank -> NaN);
///   - carrier_phase_cycles: carrier phase, cycles, RINEX sign (grows with range; Android ADR / lambda);
///   - doppler_hz: RINEX sign (positive when approaching: D = -range_rate / lambda);
///   - pseudorange_rate_mps: range rate, m/s (Android PseudorangeRateMetersPerSecond; -lambda * D);
///   - cn0_dbhz: carrier-to-noise density, dB-Hz;
///   - *_sigma_*: 1-sigma uncertainties when the source gives them, NaN otherwise.
/// A field the source did not give (or gave as invalid) is NaN. The flags say why a value is absent
/// when the reader knows (e.g. Android state bits did not allow a pseudorange).

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::gnss {

/// RINEX 3 signal identifier without the observation-type letter: band digit + attribute letter,
/// e.g. "1C" (GPS L1 C/A), "5X" (GPS L5 I+Q, Galileo E5a I+Q), "2I" (BeiDou B1I), "1P" (GLONASS G1 P).
struct SignalCode {
  char band = '?';       ///< '1','2','5','6','7','8','9' (RINEX 3.05 Table 4..10)
  char attribute = '?';  ///< 'C','P','W','X','I','Q',...

  constexpr bool known() const noexcept { return band != '?' && attribute != '?'; }
  std::string to_string() const { return std::string{band, attribute}; }
  /// From "1C" (two characters). Nothing if malformed.
  static std::optional<SignalCode> parse(std::string_view s) {
    if (s.size() != 2 || s[0] < '0' || s[0] > '9') return std::nullopt;
    return SignalCode{s[0], s[1]};
  }
  friend constexpr bool operator==(SignalCode a, SignalCode b) noexcept {
    return a.band == b.band && a.attribute == b.attribute;
  }
  friend constexpr bool operator!=(SignalCode a, SignalCode b) noexcept { return !(a == b); }
  friend constexpr bool operator<(SignalCode a, SignalCode b) noexcept {
    return a.band != b.band ? a.band < b.band : a.attribute < b.attribute;
  }
};

/// Sentinel of `SignalObservation::glonass_channel` when unknown or not GLONASS.
inline constexpr int kNoGlonassChannel = -128;

/// Nominal carrier frequency (Hz) of a RINEX 3 band for a system; GLONASS FDMA bands 1 and 2 need
/// the channel number k (-7..+6). NaN if the band is unknown for that system. RINEX 3.05 Tables 4-10.
inline double carrier_frequency_hz(System sys, char band, int glonass_channel = kNoGlonassChannel) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  switch (sys) {
    case System::GPS:
    case System::QZSS:
      switch (band) {
        case '1': return kFreqL1_hz;
        case '2': return kFreqL2_hz;
        case '5': return kFreqL5_hz;
        case '6': return sys == System::QZSS ? kFreqE6_hz : nan;  // QZSS L6 = 1278.75 MHz
        default: return nan;
      }
    case System::SBAS:
      return band == '1' ? kFreqL1_hz : band == '5' ? kFreqL5_hz : nan;
    case System::Galileo:
      switch (band) {
        case '1': return kFreqL1_hz;
        case '5': return kFreqL5_hz;
        case '7': return kFreqE5b_hz;
        case '8': return 1191.795e6;  // E5 (E5a+E5b AltBOC)
        case '6': return kFreqE6_hz;
        default: return nan;
      }
    case System::BeiDou:
      switch (band) {
        case '2': return kFreqB1I_hz;
        case '1': return kFreqL1_hz;  // B1C (RINEX 3.04+)
        case '5': return kFreqL5_hz;  // B2a
        case '7': return kFreqE5b_hz;  // B2I / B2b
        case '8': return 1191.795e6;  // B2 (B2a+B2b)
        case '6': return kFreqB3I_hz;
        default: return nan;
      }
    case System::GLONASS:
      switch (band) {
        case '1': return glonass_channel == kNoGlonassChannel ? nan : glonass_g1_frequency_hz(glonass_channel);
        case '2': return glonass_channel == kNoGlonassChannel ? nan : glonass_g2_frequency_hz(glonass_channel);
        case '4': return 1600.995e6;  // G1a CDMA
        case '6': return 1248.06e6;   // G2a CDMA
        case '3': return 1202.025e6;  // G3 CDMA
        default: return nan;
      }
    case System::IRNSS:
      return band == '5' ? kFreqL5_hz : band == '9' ? 2492.028e6 : nan;
  }
  return nan;
}

/// Bits of `SignalObservation::flags`: what the reader knows about the measurement.
enum ObsFlag : std::uint16_t {
  kObsPseudorangeAmbiguous = 1u << 0,  ///< Android: only a sub-ms/100-ms/2-s part is known (not usable)
  kObsPseudorangeRejected = 1u << 1,   ///< reader set pseudorange NaN for a reason (see the reader's counts)
  kObsHalfCycleAmbiguous = 1u << 2,    ///< carrier phase may be off by half a cycle (LLI bit 1 / ADR state)
  kObsCycleSlip = 1u << 3,             ///< loss of lock / reset / cycle slip reported before this phase
  kObsFromRinex2 = 1u << 4,            ///< signal code inferred from a RINEX 2 observation type
  kObsCodeGuessed = 1u << 5,           ///< signal attribute inferred (source did not say which code)
  kObsAmbiguityResolved = 1u << 6,     ///< Android: millisecond ambiguity fixed with another signal of the satellite
};

/// One measurement: one satellite, one signal, at one epoch.
struct SignalObservation {
  SatId sat{};
  SignalCode code{};
  std::int16_t glonass_channel = kNoGlonassChannel;  ///< FDMA channel k (-7..+6), kNoGlonassChannel if unknown
  std::uint16_t flags = 0;                            ///< ObsFlag bits
  double carrier_frequency_hz = std::numeric_limits<double>::quiet_NaN();

  double pseudorange_m = std::numeric_limits<double>::quiet_NaN();
  double carrier_phase_cycles = std::numeric_limits<double>::quiet_NaN();
  double doppler_hz = std::numeric_limits<double>::quiet_NaN();
  double pseudorange_rate_mps = std::numeric_limits<double>::quiet_NaN();
  double cn0_dbhz = std::numeric_limits<double>::quiet_NaN();

  double pseudorange_sigma_m = std::numeric_limits<double>::quiet_NaN();  ///< Android ReceivedSvTimeUncertaintyNanos * c
  double pseudorange_rate_sigma_mps = std::numeric_limits<double>::quiet_NaN();
  double carrier_phase_sigma_cycles = std::numeric_limits<double>::quiet_NaN();

  /// RINEX loss-of-lock indicators (bit 0: lost lock, bit 1: half-cycle ambiguity, bit 2: BOC/AS),
  /// one per observation kind: [0] code, [1] phase, [2] Doppler, [3] signal strength. 0 if blank.
  std::uint8_t lli[4] = {0, 0, 0, 0};
  /// RINEX signal-strength indicators 1..9 per observation kind (0 = unknown/blank), same order.
  std::uint8_t ssi[4] = {0, 0, 0, 0};
  /// Android GnssMeasurement.getMultipathIndicator(): 0 unknown, 1 detected, 2 not detected.
  std::uint8_t multipath = 0;
  /// Android AccumulatedDeltaRangeState bits (VALID 1, RESET 2, CYCLE_SLIP 4, HALF_CYCLE_RESOLVED 8, ...).
  std::uint16_t adr_state = 0;
  /// Android tracking State bits (CODE_LOCK 1, TOW_DECODED 8, ...), 0 for other sources.
  std::uint32_t tracking_state = 0;

  bool has_pseudorange() const noexcept { return std::isfinite(pseudorange_m); }
  bool has_carrier_phase() const noexcept { return std::isfinite(carrier_phase_cycles); }
  bool has_doppler() const noexcept { return std::isfinite(doppler_hz); }
  bool has_range_rate() const noexcept { return std::isfinite(range_rate_mps()); }
  /// Wavelength (m) of the carrier, NaN if its frequency is unknown.
  double wavelength_m() const noexcept { return kSpeedOfLight_mps / carrier_frequency_hz; }
  /// Range rate, m/s: the pseudorange rate if given, else -lambda * Doppler.
  double range_rate_mps() const noexcept {
    if (std::isfinite(pseudorange_rate_mps)) return pseudorange_rate_mps;
    return -doppler_hz * wavelength_m();
  }
  /// Carrier phase expressed in metres (phase * lambda), NaN if either is unknown.
  double carrier_phase_m() const noexcept { return carrier_phase_cycles * wavelength_m(); }
};

/// One receiver epoch; its measurements are `ObservationLog::signals[first, first + count)`.
struct ObsEpoch {
  GpsTime time{};          ///< receiver time of the measurements (GPST)
  std::uint8_t flag = 0;   ///< RINEX epoch flag 0 (OK) or 1 (power failure before this epoch)
  double receiver_clock_offset_s = std::numeric_limits<double>::quiet_NaN();  ///< if the source gives it
  /// Android: receiver clock drift (DriftNanosPerSecond * 1e-9, s/s) and its 1-sigma; NaN otherwise.
  double receiver_clock_drift = std::numeric_limits<double>::quiet_NaN();
  double receiver_clock_drift_sigma = std::numeric_limits<double>::quiet_NaN();
  /// Android: 1-sigma of the receiver's clock estimate applied to `time` (BiasUncertaintyNanos * 1e-9, s).
  double receiver_clock_bias_sigma_s = std::numeric_limits<double>::quiet_NaN();
  /// The receiver's own clock-bias estimate removed from this epoch's measurement time (Android:
  /// FullBiasNanos + BiasNanos, s), relative to the first epoch of the same clock segment
  /// (`clock_discontinuity_count`); 0 when the source removes none or keeps it fixed. A phone that
  /// steers this estimate every epoch leaves a pseudorange clock bias r_k = c (T_k − E_k) whose
  /// change between epochs is c·(drift·dt − ΔE), while its (uncorrected) pseudorange rates carry the
  /// whole drift dT/dt: the clock model must add c·ΔE back (methods/epoch_factors.hpp).
  double receiver_clock_steering_s = 0.0;
  /// Android HardwareClockDiscontinuityCount (-1 if not given): a change means the receiver clock
  /// restarted, so clock-bias continuity (and carrier phase) must not be assumed across it.
  std::int32_t clock_discontinuity_count = -1;
  std::size_t first = 0;   ///< index of the first measurement in ObservationLog::signals
  std::size_t count = 0;   ///< number of measurements
  std::size_t source_line = 0;  ///< 1-based line in the source file where the epoch starts
};

/// A RINEX event (epoch flags 2..6) or another non-measurement record kept verbatim.
struct ObsEvent {
  std::optional<GpsTime> time;  ///< blank for some event flags
  std::uint8_t flag = 0;        ///< 2 start moving, 3 new site, 4 header info, 5 external event, 6 cycle slips
  std::size_t source_line = 0;
  std::vector<std::string> records;  ///< the special records that follow the event line, as written
};

/// Contiguous view of one epoch's measurements.
struct SignalSpan {
  const SignalObservation* b = nullptr;
  const SignalObservation* e = nullptr;
  const SignalObservation* begin() const noexcept { return b; }
  const SignalObservation* end() const noexcept { return e; }
  std::size_t size() const noexcept { return static_cast<std::size_t>(e - b); }
  bool empty() const noexcept { return b == e; }
  const SignalObservation& operator[](std::size_t i) const noexcept { return b[i]; }
};

/// All epochs of a recording. Invariant: epochs are in file order, each epoch's range lies inside
/// `signals`, ranges are consecutive and do not overlap.
struct ObservationLog {
  std::vector<ObsEpoch> epochs;
  std::vector<SignalObservation> signals;
  std::vector<ObsEvent> events;

  std::size_t size() const noexcept { return epochs.size(); }
  bool empty() const noexcept { return epochs.empty(); }
  SignalSpan signals_of(std::size_t epoch) const noexcept {
    const ObsEpoch& e = epochs[epoch];
    return SignalSpan{signals.data() + e.first, signals.data() + e.first + e.count};
  }
  /// Starts a new epoch; measurements appended with add() belong to it until the next begin_epoch().
  ObsEpoch& begin_epoch(const ObsEpoch& e) {
    epochs.push_back(e);
    epochs.back().first = signals.size();
    epochs.back().count = 0;
    return epochs.back();
  }
  /// Appends a measurement to the last epoch (precondition: begin_epoch() was called).
  SignalObservation& add(const SignalObservation& s) {
    signals.push_back(s);
    ++epochs.back().count;
    return signals.back();
  }
  /// The measurement of `sat` on `code` at epoch `epoch`, nullptr if absent (linear in the epoch's size).
  const SignalObservation* find(std::size_t epoch, SatId sat, SignalCode code) const noexcept {
    for (const auto& s : signals_of(epoch))
      if (s.sat == sat && s.code == code) return &s;
    return nullptr;
  }
  /// Removes the last epoch and its measurements (precondition: it is the last one added).
  void drop_last_epoch() {
    signals.resize(epochs.back().first);
    epochs.pop_back();
  }
};

/// Fills the FDMA channel and carrier frequency of GLONASS band-1/2 signals whose channel is unknown
/// (RINEX 2 files, RINEX 3 files without GLONASS SLOT / FRQ #, old Android logs) from a slot ->
/// channel table (index = slot 1..32, kNoGlonassChannel where unknown; e.g. from a GLONASS
/// navigation file, or RinexObsHeader::glonass_channel of another file of the same day). Returns the number of signals updated.
inline std::size_t assign_glonass_channels(ObservationLog& log, const std::array<int, 33>& channel_of_slot) {
  std::size_t n = 0;
  for (auto& s : log.signals) {
    if (s.sat.system != System::GLONASS || s.glonass_channel != kNoGlonassChannel) continue;
    if (s.sat.prn < 1 || s.sat.prn > 32 || channel_of_slot[static_cast<std::size_t>(s.sat.prn)] == kNoGlonassChannel) continue;
    if (s.code.band != '1' && s.code.band != '2') continue;
    s.glonass_channel = static_cast<std::int16_t>(channel_of_slot[static_cast<std::size_t>(s.sat.prn)]);
    s.carrier_frequency_hz = carrier_frequency_hz(System::GLONASS, s.code.band, s.glonass_channel);
    ++n;
  }
  return n;
}

}  // namespace canyon::gnss
