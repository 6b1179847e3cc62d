// SPDX-License-Identifier: MIT
#pragma once
/// \file android/detail/raw_records.hpp
/// GnssLogger Raw records -> gnss::ObservationLog: one epoch per TimeNanos, one SignalObservation per
/// Raw row with its pseudorange (android/pseudorange.hpp), Doppler, C/N0 and carrier phase, and the
/// per-epoch rejection report. At the end of the file, MSEC_AMBIGUOUS pseudoranges are fixed with
/// another signal of the same satellite and epochs without FullBiasNanos are timed from the nearest
/// epoch of their clock (or dropped).

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/android/detail/record_fields.hpp>
#include <canyon/io/android/log_types.hpp>
#include <canyon/io/android/pseudorange.hpp>
#include <canyon/util/error.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <vector>

namespace canyon::detail {

/// Reader state across the Raw records of one file.
class AndroidRawRecords {
 public:
  explicit AndroidRawRecords(const io::AndroidLogOptions& opt) : opt_(opt) {}

  /// A "# Type,..." header line was read: the column objects may have changed.
  void columns_changed() noexcept { schema_for_ = nullptr; }

  /// Reads one Raw record into `out` (its field count already checked against its header).
  void read(const AndroidRecordFields& r, io::AndroidLog& out) {
    ++out.raw_report.raw_rows;
    if (schema_for_ != r.columns_ptr()) bind_columns(r);
    const std::int64_t time_nanos = *r.i64(rc_.time_nanos, true);
    // FullBiasNanos written "NaN" (or another non-finite value) is as blank: no clock for the epoch.
    double full_bias_value = 0.0;
    const bool full_bias_non_finite = rc_.full_bias >= 0 && io::parse_double(r[rc_.full_bias], full_bias_value) &&
                                      !std::isfinite(full_bias_value);
    std::int64_t full_bias_ns = 0;
    bool have_full_bias = false;
    if (!full_bias_non_finite) {
      const auto fbn = r.i64(rc_.full_bias, false);
      have_full_bias = fbn.has_value();
      full_bias_ns = fbn.value_or(0);
    }
    // New epoch? Everything is parsed and checked before the epoch is committed, so that a row
    // rejected here (skip_malformed_rows) leaves no half-made epoch behind.
    if (!cur_epoch_time_nanos_ || *cur_epoch_time_nanos_ != time_nanos) {
      if (!have_full_bias) begin_untimed_epoch(r, time_nanos, out);
      else begin_timed_epoch(r, time_nanos, full_bias_ns, out);
    }
    if (epoch_dropped_ || !have_full_bias) {  // a row without FullBiasNanos inside a timed epoch too
      reject(io::AndroidReject::kNoReceiverClock, out);
      return;
    }
    // No ConstellationType column (GnssLogger 1.4): GPS only. A blank one is unknown, like 0.
    const auto sys = android_system(rc_.constellation >= 0 ? r.i64(rc_.constellation, false).value_or(0) : 1);
    if (!sys) {
      reject(io::AndroidReject::kUnknownConstellation, out);
      return;
    }
    const int svid = static_cast<int>(*r.i64(rc_.svid, true));
    const auto sat = gnss::sat_from_svid(*sys, svid);
    if (!sat) {
      reject(io::AndroidReject::kUnknownSatellite, out);
      return;
    }
    gnss::SignalObservation o;
    o.sat = *sat;
    const std::uint32_t state = static_cast<std::uint32_t>(*r.i64(rc_.state, true));
    o.tracking_state = state;
    fill_signal(r, *sys, o);
    add_with_pseudorange(r, *sys, state, time_nanos, full_bias_ns, o, out);
  }

  /// After the last record: resolves millisecond ambiguities, then times (or drops) the epochs
  /// without FullBiasNanos.
  void finish(io::AndroidLog& out) const {
    resolve_msec_ambiguities(out);
    time_epochs_without_clock(out);
  }

 private:
  struct RawCols {
    int time_nanos = -1, time_offset = -1, full_bias = -1, bias = -1, bias_unc = -1, drift = -1, drift_unc = -1,
        hw_disc = -1, svid = -1, state = -1, rx_sv_time = -1, rx_sv_time_unc = -1, cn0 = -1, prr = -1, prr_unc = -1,
        adr_state = -1, adr = -1, adr_unc = -1, carrier_freq = -1, multipath = -1, constellation = -1,
        code_type = -1, agc = -1, bb_cn0 = -1, fisb = -1, fisb_unc = -1, sisb = -1, sisb_unc = -1, snr = -1;
  };
  struct MsecCandidate {
    std::size_t signal;    // index in out.log.signals
    double pseudorange_m;  // computed as if STATE_MSEC_AMBIGUOUS were clear
    std::size_t epoch;
  };
  // Epochs without FullBiasNanos, timed at the end of the file from the nearest epoch (in TimeNanos)
  // of the same HardwareClockDiscontinuityCount that has one.
  struct ClockFix {
    std::int64_t time_nanos = 0, full_bias_nanos = 0;
    double bias_nanos = 0.0;
  };
  struct UntimedEpoch {
    std::size_t epoch;  // index in out.log.epochs
    std::int64_t time_nanos;
    std::int32_t disc;
    std::optional<ClockFix> before, after;
  };

  void bind_columns(const AndroidRecordFields& r) {
    rc_ = RawCols{};
    auto col = [&](const char* n) { return r.col(n); };
    rc_.time_nanos = col("TimeNanos");
    rc_.time_offset = col("TimeOffsetNanos");
    rc_.full_bias = col("FullBiasNanos");
    rc_.bias = col("BiasNanos");
    rc_.bias_unc = col("BiasUncertaintyNanos");
    rc_.drift = col("DriftNanosPerSecond");
    rc_.drift_unc = col("DriftUncertaintyNanosPerSecond");
    rc_.hw_disc = col("HardwareClockDiscontinuityCount");
    rc_.svid = col("Svid");
    rc_.state = col("State");
    rc_.rx_sv_time = col("ReceivedSvTimeNanos");
    rc_.rx_sv_time_unc = col("ReceivedSvTimeUncertaintyNanos");
    rc_.cn0 = col("Cn0DbHz");
    rc_.prr = col("PseudorangeRateMetersPerSecond");
    rc_.prr_unc = col("PseudorangeRateUncertaintyMetersPerSecond");
    rc_.adr_state = col("AccumulatedDeltaRangeState");
    rc_.adr = col("AccumulatedDeltaRangeMeters");
    rc_.adr_unc = col("AccumulatedDeltaRangeUncertaintyMeters");
    rc_.carrier_freq = col("CarrierFrequencyHz");
    rc_.multipath = col("MultipathIndicator");
    rc_.constellation = col("ConstellationType");
    rc_.code_type = col("CodeType");
    rc_.agc = col("AgcDb");
    rc_.bb_cn0 = col("BasebandCn0DbHz");
    rc_.fisb = col("FullInterSignalBiasNanos");
    rc_.fisb_unc = col("FullInterSignalBiasUncertaintyNanos");
    rc_.sisb = col("SatelliteInterSignalBiasNanos");
    rc_.sisb_unc = col("SatelliteInterSignalBiasUncertaintyNanos");
    rc_.snr = col("SnrInDb");
    for (auto [idx, nm] : {std::pair<int, const char*>{rc_.time_nanos, "TimeNanos"}, {rc_.full_bias, "FullBiasNanos"},
                           {rc_.svid, "Svid"}, {rc_.state, "State"}, {rc_.rx_sv_time, "ReceivedSvTimeNanos"}}) {
      if (idx < 0) r.fail(nm, "Raw header lacks this column");
    }
    schema_for_ = r.columns_ptr();
  }

  void open_epoch_report(io::AndroidLog& out) {
    out.raw_report.per_epoch.emplace_back();
    out.raw_report.per_epoch.back().fill(0);
    epoch_rej_ = &out.raw_report.per_epoch.back();
  }

  /// An epoch without FullBiasNanos: kept without measurements (timed at the end of the file), so
  /// that it is reported.
  void begin_untimed_epoch(const AndroidRecordFields& r, std::int64_t time_nanos, io::AndroidLog& out) {
    const auto d = r.i64(rc_.hw_disc, false);
    const std::int32_t disc = d ? static_cast<std::int32_t>(*d) : -1;
    gnss::ObsEpoch e;
    e.source_line = r.line();
    e.clock_discontinuity_count = disc;
    cur_epoch_time_nanos_ = time_nanos;
    epoch_dropped_ = true;
    ++out.raw_report.epochs_without_clock;
    UntimedEpoch u{out.log.size(), time_nanos, disc, std::nullopt, std::nullopt};
    if (auto it = last_clock_of_.find(disc); it != last_clock_of_.end()) u.before = it->second;
    awaiting_[disc].push_back(untimed_.size());
    untimed_.push_back(u);
    out.log.begin_epoch(e);
    open_epoch_report(out);
  }

  void begin_timed_epoch(const AndroidRecordFields& r, std::int64_t time_nanos, std::int64_t full_bias_ns,
                         io::AndroidLog& out) {
    const double bias_ns = rc_.bias >= 0 && !r[rc_.bias].empty() ? r.num(rc_.bias) : 0.0;
    if (!(std::fabs(bias_ns) < 1.0e9)) r.fail("BiasNanos", "outside (-1e9, 1e9) ns");
    const std::optional<gnss::GpsTime> t = android_receiver_time(time_nanos, full_bias_ns, bias_ns);
    if (!t) r.fail("FullBiasNanos", "TimeNanos - FullBiasNanos is not a GPS time");
    gnss::ObsEpoch e;
    e.time = *t;
    e.source_line = r.line();
    e.receiver_clock_drift = r.num(rc_.drift) * 1e-9;
    e.receiver_clock_drift_sigma = r.num(rc_.drift_unc) * 1e-9;
    e.receiver_clock_bias_sigma_s = r.num(rc_.bias_unc) * 1e-9;
    const auto d = r.i64(rc_.hw_disc, false);
    if (d) {
      e.clock_discontinuity_count = static_cast<std::int32_t>(*d);
      if (last_disc_ >= 0 && *d != last_disc_) ++out.raw_report.clock_discontinuities;
      last_disc_ = static_cast<std::int32_t>(*d);
    }
    const ClockFix clock{time_nanos, full_bias_ns, bias_ns};
    last_clock_of_[e.clock_discontinuity_count] = clock;
    // the phone's clock estimate relative to its segment's first: integer ns exact, then the fraction
    // (a difference beyond int64, only in damaged files, starts the segment's reference again)
    ClockFix& first = first_clock_of_.try_emplace(e.clock_discontinuity_count, clock).first->second;
    std::int64_t steered_ns = 0;
    if (__builtin_sub_overflow(full_bias_ns, first.full_bias_nanos, &steered_ns)) {
      first = clock;
      steered_ns = 0;
    }
    e.receiver_clock_steering_s = (static_cast<double>(steered_ns) + (bias_ns - first.bias_nanos)) * 1e-9;
    if (auto it = awaiting_.find(e.clock_discontinuity_count); it != awaiting_.end()) {
      for (std::size_t k : it->second) untimed_[k].after = clock;
      awaiting_.erase(it);
    }
    cur_epoch_time_nanos_ = time_nanos;
    epoch_dropped_ = false;
    out.log.begin_epoch(e);
    open_epoch_report(out);
  }

  /// Signal code, carrier frequency, C/N0, pseudorange rate, Doppler, multipath and carrier phase.
  void fill_signal(const AndroidRecordFields& r, gnss::System sys, gnss::SignalObservation& o) const {
    constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
    // Signal: band from the carrier frequency (blank in 1.4 logs: L1/E1/G1/B1I), attribute from CodeType.
    const double fc = r.num(rc_.carrier_freq);
    int glo_k = gnss::kNoGlonassChannel;
    char band = '?';
    if (std::isfinite(fc)) band = band_of_frequency(sys, fc, glo_k);
    if (!std::isfinite(fc) || band == '?') {
      if (!std::isfinite(fc)) band = sys == gnss::System::BeiDou ? '2' : '1';
      o.flags |= gnss::kObsCodeGuessed;
    }
    char attr = '?';
    if (rc_.code_type >= 0 && !r[rc_.code_type].empty() && r[rc_.code_type].size() == 1) {
      attr = r[rc_.code_type][0];
    } else {
      attr = default_attribute(sys, band);
      o.flags |= gnss::kObsCodeGuessed;
    }
    o.code = gnss::SignalCode{band, attr};
    o.glonass_channel = static_cast<std::int16_t>(glo_k);
    o.carrier_frequency_hz = std::isfinite(fc) ? fc : gnss::carrier_frequency_hz(sys, band, glo_k);
    o.cn0_dbhz = r.num(rc_.cn0);
    o.pseudorange_rate_mps = r.num(rc_.prr);
    const double prr_unc = r.num(rc_.prr_unc);
    o.pseudorange_rate_sigma_mps = prr_unc < 1.0e8 ? prr_unc : kNan;  // c is GnssLogger's "unknown"
    if (std::isfinite(o.pseudorange_rate_mps)) o.doppler_hz = -o.pseudorange_rate_mps / o.wavelength_m();
    if (auto mp = r.i64(rc_.multipath, false)) o.multipath = static_cast<std::uint8_t>(*mp);
    fill_carrier_phase(r, o);
  }

  /// Carrier phase from the accumulated delta range; ADR reset / cycle slip and unresolved half
  /// cycles set the phase LLI bits.
  void fill_carrier_phase(const AndroidRecordFields& r, gnss::SignalObservation& o) const {
    namespace adr = io::android_adr;
    constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
    auto as = r.i64(rc_.adr_state, false);
    if (!as) return;
    o.adr_state = static_cast<std::uint16_t>(*as);
    const double adr_m = r.num(rc_.adr);
    if ((o.adr_state & adr::kValid) && std::isfinite(adr_m) && std::isfinite(o.carrier_frequency_hz)) {
      o.carrier_phase_cycles = adr_m / o.wavelength_m();
      const double u = r.num(rc_.adr_unc);
      o.carrier_phase_sigma_cycles = u < 1.0e30 ? u / o.wavelength_m() : kNan;  // FLT_MAX = unknown
    }
    if (o.adr_state & (adr::kReset | adr::kCycleSlip)) {
      o.flags |= gnss::kObsCycleSlip;
      o.lli[1] |= 1;
    }
    if ((o.adr_state & adr::kHalfCycleReported) && !(o.adr_state & adr::kHalfCycleResolved)) {
      o.flags |= gnss::kObsHalfCycleAmbiguous;
      o.lli[1] |= 2;
    }
  }

  /// Pseudorange (integer nanoseconds; GSA white paper §2.4), the extra fields, then stores `o`.
  void add_with_pseudorange(const AndroidRecordFields& r, gnss::System sys, std::uint32_t state,
                            std::int64_t time_nanos, std::int64_t full_bias_ns, gnss::SignalObservation& o,
                            io::AndroidLog& out) {
    using io::AndroidReject;
    const std::int64_t rx_sv_ns = *r.i64(rc_.rx_sv_time, true);
    const double sv_unc_ns = r.num(rc_.rx_sv_time_unc);
    o.pseudorange_sigma_m = sv_unc_ns * 1e-9 * gnss::kSpeedOfLight_mps;
    const double time_offset_ns = rc_.time_offset >= 0 && !r[rc_.time_offset].empty() ? r.num(rc_.time_offset) : 0.0;
    const double bias_ns = rc_.bias >= 0 && !r[rc_.bias].empty() ? r.num(rc_.bias) : 0.0;
    if (!(std::fabs(time_offset_ns) < 1.0e9)) r.fail("TimeOffsetNanos", "outside (-1e9, 1e9) ns");
    // Every field that can still fail to parse is read before anything is counted or queued, so that a
    // row rejected below (skip_malformed_rows) leaves no count and no millisecond candidate behind
    // pointing at a measurement that was never stored (found by fuzz_android_log).
    io::AndroidSignalExtra x;
    x.agc_db = r.num(rc_.agc);
    x.baseband_cn0_dbhz = r.num(rc_.bb_cn0);
    x.full_isb_ns = r.num(rc_.fisb);
    x.full_isb_sigma_ns = r.num(rc_.fisb_unc);
    x.satellite_isb_ns = r.num(rc_.sisb);
    x.satellite_isb_sigma_ns = r.num(rc_.sisb_unc);
    x.snr_db = r.num(rc_.snr);
    x.received_sv_time_ns = rx_sv_ns;
    x.time_nanos = time_nanos;
    std::optional<double> msec_candidate;
    const io::AndroidPseudorange apr =
        io::android_pseudorange(sys, state, time_nanos, full_bias_ns, bias_ns, time_offset_ns, rx_sv_ns, sv_unc_ns, opt_);
    std::optional<AndroidReject> why = apr.rejected;
    if (!why && rc_.cn0 >= 0 && !std::isfinite(o.cn0_dbhz)) why = AndroidReject::kNoCn0;
    if (!why) o.pseudorange_m = apr.pseudorange_m;
    if (why && *why == AndroidReject::kMsecAmbiguous && opt_.resolve_msec_ambiguity) {
      // Keep the value with the ambiguity ignored; resolved against another signal of the same
      // satellite once the epoch is complete (resolve_msec_ambiguities).
      const io::AndroidPseudorange cand =
          io::android_pseudorange(sys, state & ~io::android_state::kMsecAmbiguous, time_nanos, full_bias_ns, bias_ns,
                                  time_offset_ns, rx_sv_ns, sv_unc_ns, opt_);
      if (!cand.rejected) msec_candidate = cand.pseudorange_m;
    }
    if (why) {
      o.flags |= gnss::kObsPseudorangeRejected;
      if (*why == AndroidReject::kTimeOfWeekUnknown || *why == AndroidReject::kMsecAmbiguous)
        o.flags |= gnss::kObsPseudorangeAmbiguous;
      reject(*why, out);
    } else {
      ++out.raw_report.with_pseudorange;
    }
    if (msec_candidate) msec_candidates_.push_back({out.log.signals.size(), *msec_candidate, out.log.size() - 1});
    out.log.add(o);
    out.extras.push_back(x);
    ++out.raw_report.measurements;
  }

  void reject(io::AndroidReject why, io::AndroidLog& out) {
    ++out.raw_report.total[static_cast<int>(why)];
    auto& a = epoch_rej_ ? *epoch_rej_ : orphan_rej_;
    ++a[static_cast<int>(why)];
  }

  /// A signal flagged MSEC_AMBIGUOUS (e.g. Xiaomi Mi 8 L5/E5a with TOW decoded) is right modulo 1 ms;
  /// another signal of the same satellite (L1/E1, same epoch) differs from it by inter-frequency
  /// terms of tens of metres only, so n = round((rho_ref - rho) / (c * 1 ms)) is unambiguous
  /// (1 ms = 299.8 km). Accepted when the corrected value lies within max_msec_resolution_m.
  void resolve_msec_ambiguities(io::AndroidLog& out) const {
    constexpr double kMs_m = 1e-3 * gnss::kSpeedOfLight_mps;
    constexpr int kMsec = static_cast<int>(io::AndroidReject::kMsecAmbiguous);
    for (const auto& m : msec_candidates_) {
      const gnss::ObsEpoch& e = out.log.epochs[m.epoch];
      gnss::SignalObservation& o = out.log.signals[m.signal];
      const gnss::SignalObservation* ref = nullptr;
      for (std::size_t i = e.first; i < e.first + e.count; ++i) {
        const auto& s = out.log.signals[i];
        if (i == m.signal || s.sat != o.sat || !s.has_pseudorange()) continue;
        if (!ref || (s.code.band == '1' && ref->code.band != '1')) ref = &s;
      }
      if (!ref) continue;
      const double n = std::round((ref->pseudorange_m - m.pseudorange_m) / kMs_m);
      const double pr = m.pseudorange_m + n * kMs_m;
      if (std::fabs(pr - ref->pseudorange_m) > opt_.max_msec_resolution_m) continue;
      if (!(pr >= opt_.min_pseudorange_m && pr <= opt_.max_pseudorange_m)) continue;
      o.pseudorange_m = pr;
      o.flags &= static_cast<std::uint16_t>(~(gnss::kObsPseudorangeRejected | gnss::kObsPseudorangeAmbiguous));
      o.flags |= gnss::kObsAmbiguityResolved;
      --out.raw_report.per_epoch[m.epoch][kMsec];
      --out.raw_report.total[kMsec];
      ++out.raw_report.msec_ambiguities_resolved;
      ++out.raw_report.with_pseudorange;
    }
  }

  /// Epochs without FullBiasNanos: timed from the nearest epoch of their clock, else dropped.
  void time_epochs_without_clock(io::AndroidLog& out) const {
    if (untimed_.empty()) return;
    std::vector<bool> drop(out.log.size(), false);
    for (const UntimedEpoch& u : untimed_) {
      const ClockFix* c = nullptr;
      auto dist = [&](const ClockFix& k) {
        return k.time_nanos > u.time_nanos ? k.time_nanos - u.time_nanos : u.time_nanos - k.time_nanos;
      };
      if (u.before) c = &*u.before;
      if (u.after && (!c || dist(*u.after) < dist(*c))) c = &*u.after;
      const std::optional<gnss::GpsTime> t =
          c ? android_receiver_time(u.time_nanos, c->full_bias_nanos, c->bias_nanos) : std::nullopt;
      if (t) {
        out.log.epochs[u.epoch].time = *t;
        ++out.raw_report.epochs_without_clock_timed;
      } else {
        drop[u.epoch] = true;
        ++out.raw_report.epochs_without_clock_dropped;
      }
    }
    // Dropped epochs hold no measurement: removing them leaves every other epoch's signals in place.
    std::size_t k = 0;
    for (std::size_t i = 0; i < out.log.size(); ++i) {
      if (drop[i]) continue;
      out.log.epochs[k] = out.log.epochs[i];
      out.raw_report.per_epoch[k] = out.raw_report.per_epoch[i];
      ++k;
    }
    out.log.epochs.resize(k);
    out.raw_report.per_epoch.resize(k);
  }

  const io::AndroidLogOptions& opt_;
  const std::vector<std::string>* schema_for_ = nullptr;  // the columns rc_ was bound to
  RawCols rc_;
  std::optional<std::int64_t> cur_epoch_time_nanos_;
  std::int32_t last_disc_ = -1;
  std::array<std::uint16_t, io::kNumAndroidRejects>* epoch_rej_ = nullptr;
  std::array<std::uint16_t, io::kNumAndroidRejects> orphan_rej_{};  // for rows of dropped epochs
  bool epoch_dropped_ = false;  // the current epoch has no clock: its rows are counted, not stored
  std::vector<MsecCandidate> msec_candidates_;
  std::vector<UntimedEpoch> untimed_;
  std::map<std::int32_t, ClockFix> last_clock_of_;             // per discontinuity count
  std::map<std::int32_t, ClockFix> first_clock_of_;            // per discontinuity count
  std::map<std::int32_t, std::vector<std::size_t>> awaiting_;  // untimed epochs waiting for a later clock
};

}  // namespace canyon::detail
