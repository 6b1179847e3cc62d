// SPDX-License-Identifier: MIT
#pragma once
/// \file dual_frequency_ionosphere.hpp
/// Each satellite's ionospheric delay from its pseudoranges on two carriers, instead of the broadcast
/// (Klobuchar) model: the ionosphere's first-order group delay scales with 1/f², so the difference of
/// two codes of one satellite, with the broadcast satellite group delays removed, is
///
///     (P_b − c TGD_b) − (P_a − c TGD_a) = I_1 f_1² (1/f_b² − 1/f_a²) + B_rx          (geometry-free)
///
/// with I_1 the slant delay on L1 (1575.42 MHz) and B_rx the receiver's inter-frequency code bias,
/// the same for every satellite of a constellation. A phone's code noise and multipath enter that
/// difference amplified (on L1/L5: I_1 = 1.26 × the difference), so each sample is replaced by a
/// local straight-line fit along the satellite's track over `window_s` (robust: samples beyond
/// 3 × the window's MAD are dropped and the line refitted). The ionosphere over a satellite
/// changes smoothly over minutes, so a line over two minutes follows it (a centred fit is unbiased
/// for a linear change), while multipath decorrelates within seconds to tens of seconds.
///
/// Each estimate carries its σ: the fit's residual scatter over the square root of the window's
/// independent samples (n (1 − ρ)/(1 + ρ), ρ the lag-one autocorrelation of the residuals, which
/// multipath makes large). The front end (spp_measurements.hpp) combines it with Klobuchar by
/// inverse variance, Klobuchar's σ being SppSettings::iono_error_fraction of its delay: where the
/// ionosphere is strong and the codes clean (a geodetic receiver near the solar maximum) the two
/// carriers decide; where a phone's code multipath makes the estimate poorer than the broadcast
/// model, Klobuchar keeps most of the weight.
///
/// The level: code alone cannot tell B_rx from a delay common to all satellites. Each
/// constellation's estimates are therefore shifted by one constant, the median over the log of
/// (estimate − Klobuchar at the single-point fix), so that they agree with the broadcast model on
/// average (a delay common to all satellites of a constellation goes into its receiver clock anyway)
/// and satellites with one carrier, which keep Klobuchar, stay consistent with the others. What the
/// two carriers add is each satellite's delay relative to the others and its change over time.
///
/// Pairs used, those whose satellite group delays the broadcast message gives: GPS and QZSS L1 + L5
/// (LNAV: the L5 delay as (f1/f5)² TGD, ~1 ns from CNAV's ISC; satellite_state.hpp) or L1 + L2,
/// Galileo E1 + E5a (F/NAV BGD) or E1 + E5b (I/NAV), BeiDou B1I + B2I or B3I (D1/D2 TGD1/TGD2). Not
/// GLONASS (FDMA: the receiver's inter-frequency bias differs per channel) nor BeiDou B2a (its CNAV
/// group delay is not in D1/D2).
///
/// gnss::solve_spp computes it when SppSettings::ionosphere is IonosphereModel::DualFrequency
/// (spp_solver.hpp) and every canyon method then uses the corrected pseudoranges.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/spp_measurements.hpp>
#include <canyon/gnss/spp_result.hpp>
#include <canyon/gnss/spp_settings.hpp>

namespace canyon::gnss {

namespace detail {

/// The second band of a dual-frequency pair for a system's primary band digit (RINEX), in order of
/// preference; the primary is the band of the front end's signal priority list.
inline const char* second_bands(System s) noexcept {
  switch (s) {
    case System::GPS: case System::QZSS: return "52";
    case System::Galileo: return "57";
    case System::BeiDou: return "76";
    default: return "";
  }
}

/// Index of `band` in second_bands(s), -1 if it is not there.
inline int pair_index(System s, char band) noexcept {
  const char* b = second_bands(s);
  for (int i = 0; b[i]; ++i)
    if (b[i] == band) return i;
  return -1;
}

}  // namespace detail

/// One satellite's estimated ionospheric delay at one epoch.
struct IonosphereEstimate {
  SatId sat{};
  double l1_delay_m = std::numeric_limits<double>::quiet_NaN();  ///< slant group delay on 1575.42 MHz
  double sigma_m = std::numeric_limits<double>::quiet_NaN();     ///< 1-σ of l1_delay_m (fit noise)
  char second_band = '?';  ///< RINEX band digit of the pair's second code (the first: the front end's)
};

/// The dual-frequency estimates of a log: per epoch of the ObservationLog, its satellites' estimates
/// (sorted by satellite).
class DualFrequencyIonosphere {
 public:
  /// The estimate of `sat` at log epoch `epoch`, nullptr when there is none (one carrier, too few
  /// samples along the track, a constellation without a usable pair).
  const IonosphereEstimate* find(std::size_t epoch, SatId sat) const noexcept {
    if (epoch + 1 >= first_.size()) return nullptr;
    for (std::size_t i = first_[epoch]; i < first_[epoch + 1]; ++i)
      if (entries_[i].sat == sat) return &entries_[i];
    return nullptr;
  }
  std::size_t size() const noexcept { return entries_.size(); }
  /// The shift applied to the estimates of a constellation's pair with second band `band` (RINEX
  /// digit; the level, see the file comment), m on L1. Each pair has its own receiver bias.
  double level_shift_m(System s, char band) const noexcept {
    const int i = detail::pair_index(s, band);
    return i < 0 ? 0.0 : level_m_[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)];
  }

 private:
  friend DualFrequencyIonosphere estimate_dual_frequency_ionosphere(const ObservationLog&, const EphemerisStore&,
                                                                    const SppSettings&,
                                                                    const std::vector<SppEpochResult>*);
  std::vector<std::size_t> first_;  // epoch e's estimates: entries_[first_[e], first_[e + 1])
  std::vector<IonosphereEstimate> entries_;
  std::array<std::array<double, 2>, kNumSystems> level_m_{};
};

namespace detail {

/// A geometry-free sample: time (s from the log's first epoch) and the L1 delay it implies, B_rx
/// included.
struct GeometryFreeSample {
  double t_s = 0.0;
  double raw_l1_m = 0.0;
  std::size_t epoch = 0;
  char second_band = '?';
};

/// The value at `t` of a straight line fitted to the samples `s[lo, hi)` with `keep` set, the
/// residuals' standard deviation and the lag-one autocorrelation of consecutive kept residuals;
/// false when fewer than three samples are kept.
inline bool fit_line(const std::vector<GeometryFreeSample>& s, std::size_t lo, std::size_t hi,
                     const std::vector<std::uint8_t>& keep, double t, double& value, double& rms, int& n,
                     double& rho) {
  double sw = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t j = lo; j < hi; ++j) {
    if (!keep[j - lo]) continue;
    const double x = s[j].t_s - t;
    sw += 1.0;
    st += x;
    sy += s[j].raw_l1_m;
    stt += x * x;
    sty += x * s[j].raw_l1_m;
  }
  n = static_cast<int>(sw);
  if (n < 3) return false;
  const double det = sw * stt - st * st;
  double a = sy / sw, b = 0.0;  // a: value at t, b: slope
  if (det > 1e-9 * sw * sw) {
    b = (sw * sty - st * sy) / det;
    a = (sy - b * st) / sw;
  }
  double ss = 0.0, s1 = 0.0, prev = 0.0;
  bool have_prev = false;
  for (std::size_t j = lo; j < hi; ++j) {
    if (!keep[j - lo]) {
      have_prev = false;
      continue;
    }
    const double r = s[j].raw_l1_m - (a + b * (s[j].t_s - t));
    ss += r * r;
    if (have_prev) s1 += r * prev;
    prev = r;
    have_prev = true;
  }
  value = a;
  rms = std::sqrt(ss / std::max(1, n - 2));
  rho = ss > 0.0 ? std::clamp(s1 / ss, 0.0, 0.99) : 0.0;
  return true;
}

}  // namespace detail

namespace detail {

/// The raw geometry-free samples of every satellite with a usable pair (both codes plausible, above
/// the C/N0 mask, an ephemeris for the group delays), per satellite slot in time order.
inline std::vector<std::vector<GeometryFreeSample>> geometry_free_samples(const ObservationLog& log,
                                                                         const EphemerisStore& eph,
                                                                         const SppSettings& settings) {
  std::vector<std::vector<GeometryFreeSample>> tracks(static_cast<std::size_t>(kNumSatSlots));
  if (log.size() == 0) return tracks;
  const GpsTime t0 = log.epochs.front().time;
  for (std::size_t e = 0; e < log.size(); ++e) {
    const SignalSpan sig = log.signals_of(e);
    const GpsTime t = log.epochs[e].time;
    auto usable = [&](const SignalObservation& o) {
      return o.has_pseudorange() && o.pseudorange_m > 0.0 && o.pseudorange_m <= kMaxPlausiblePseudorange_m &&
             !(o.flags & kObsPseudorangeAmbiguous) && !(std::isfinite(o.cn0_dbhz) && o.cn0_dbhz < settings.mask.min_cn0_dbhz);
    };
    for (std::size_t i = 0; i < sig.size(); ++i) {
      const SignalObservation& a = sig[i];
      const int slot = dense_index(a.sat);
      const char* second = second_bands(a.sat.system);
      if (slot < 0 || !*second || !settings.use_system[static_cast<int>(a.sat.system)] || !usable(a)) continue;
      // a must be the satellite's best-ranked signal of the priority list (one sample per epoch)
      const int rank = signal_rank(settings, a.sat.system, a.code);
      if (rank < 0) continue;
      bool best = true;
      for (std::size_t j = 0; j < sig.size() && best; ++j) {
        if (j == i || sig[j].sat != a.sat || !usable(sig[j])) continue;
        const int r = signal_rank(settings, a.sat.system, sig[j].code);
        if (r >= 0 && (r < rank || (r == rank && j < i))) best = false;
      }
      if (!best) continue;
      const SignalObservation* b = nullptr;
      for (const char* band = second; *band && !b; ++band)
        for (std::size_t j = 0; j < sig.size(); ++j)
          if (sig[j].sat == a.sat && sig[j].code.band == *band && usable(sig[j])) {
            b = &sig[j];
            break;
          }
      if (!b) continue;
      const std::optional<Band> band_a = band_from_rinex(a.sat.system, a.code.band);
      const std::optional<Band> band_b = band_from_rinex(b->sat.system, b->code.band);
      if (!band_a || !band_b) continue;
      const EphemerisRef ref = eph.find(a.sat, t - a.pseudorange_m / kSpeedOfLight_mps, settings.ephemeris);
      if (!ref) continue;
      const double fa = band_frequency_hz(*band_a), fb = band_frequency_hz(*band_b);
      const double gf = (b->pseudorange_m - kSpeedOfLight_mps * group_delay_s(ref, *band_b)) -
                        (a.pseudorange_m - kSpeedOfLight_mps * group_delay_s(ref, *band_a));
      const double k = kFreqL1_hz * kFreqL1_hz * (1.0 / (fb * fb) - 1.0 / (fa * fa));
      tracks[static_cast<std::size_t>(slot)].push_back({t - t0, gf / k, e, b->code.band});
    }
  }
  return tracks;
}

/// An estimate before its level, with the track it belongs to.
struct PendingEstimate {
  IonosphereEstimate est;
  std::size_t track = 0;
};

/// A robust local line per sample within its track (tracks broken at gaps longer than
/// `d.max_gap_s` or where the second band changes): the estimates of each of `epochs` epochs;
/// `tracks_found` the number of tracks.
inline std::vector<std::vector<PendingEstimate>> fit_tracks(const std::vector<std::vector<GeometryFreeSample>>& tracks,
                                                            const DualFrequencyIonosphereSettings& d, std::size_t epochs,
                                                            std::size_t& tracks_found) {
  std::vector<std::vector<PendingEstimate>> per_epoch(epochs);
  tracks_found = 0;
  std::vector<std::uint8_t> keep;
  std::vector<double> dev, sorted;  // reused: no allocation per sample once grown
  const double half = 0.5 * d.window_s;
  for (std::size_t slot = 0; slot < tracks.size(); ++slot) {
    const auto& s = tracks[slot];
    std::size_t begin = 0;
    while (begin < s.size()) {
      std::size_t end = begin + 1;
      while (end < s.size() && s[end].t_s - s[end - 1].t_s <= d.max_gap_s && s[end].second_band == s[begin].second_band)
        ++end;
      std::size_t lo = begin, hi = begin;
      const std::size_t track = tracks_found++;
      for (std::size_t i = begin; i < end; ++i) {
        while (s[lo].t_s < s[i].t_s - half) ++lo;
        while (hi < end && s[hi].t_s <= s[i].t_s + half) ++hi;
        keep.assign(hi - lo, 1);
        double value = 0.0, rms = 0.0, rho = 0.0;
        int n = 0;
        if (!fit_line(s, lo, hi, keep, s[i].t_s, value, rms, n, rho)) continue;
        // drop samples beyond 3 MADs of the first line's residuals, then refit
        dev.clear();
        for (std::size_t j = lo; j < hi; ++j) dev.push_back(std::fabs(s[j].raw_l1_m - value));
        sorted.assign(dev.begin(), dev.end());
        std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
        const double mad = std::max(sorted[sorted.size() / 2], d.min_spread_m);
        for (std::size_t j = lo; j < hi; ++j) keep[j - lo] = dev[j - lo] <= 3.0 * 1.4826 * mad;
        if (!fit_line(s, lo, hi, keep, s[i].t_s, value, rms, n, rho) || n < d.min_samples) continue;
        // multipath keeps neighbouring samples alike: the independent samples of a first-order
        // autoregressive series with lag-one correlation rho, n (1 - rho) / (1 + rho)
        const double n_eff = std::max(1.0, n * (1.0 - rho) / (1.0 + rho));
        IonosphereEstimate est;
        est.sat = sat_from_dense_index(static_cast<int>(slot));
        est.l1_delay_m = value;
        est.sigma_m = rms / std::sqrt(n_eff);
        est.second_band = s[i].second_band;
        per_epoch[s[i].epoch].push_back({est, track});
      }
      begin = end;
    }
  }
  return per_epoch;
}

}  // namespace detail

/// The dual-frequency ionosphere of `log`: the geometry-free samples, a robust local line over
/// `settings.dual_frequency.window_s` per sample, and each constellation's level from `klobuchar_fixes`
/// (single-point results of the same log with Klobuchar: their measurements' iono_m at used
/// fixes). Without them, or without valid Klobuchar coefficients, the level is left at zero.
inline DualFrequencyIonosphere estimate_dual_frequency_ionosphere(const ObservationLog& log, const EphemerisStore& eph,
                                                                  const SppSettings& settings,
                                                                  const std::vector<SppEpochResult>* klobuchar_fixes) {
  const DualFrequencyIonosphereSettings& d = settings.dual_frequency;
  DualFrequencyIonosphere out;
  out.first_.assign(log.size() + 1, 0);
  if (log.size() == 0) return out;
  const GpsTime t0 = log.epochs.front().time;
  std::size_t tracks_found = 0;
  std::vector<std::vector<detail::PendingEstimate>> per_epoch =
      detail::fit_tracks(detail::geometry_free_samples(log, eph, settings), d, log.size(), tracks_found);
  std::vector<std::uint8_t> keep;

  // Each constellation's level against Klobuchar at the single-point fixes, and each track's
  // scatter about Klobuchar: both follow the ionosphere's slow change along a track, so what a
  // straight line through (estimate − Klobuchar) leaves is the estimate's own error, including
  // multipath slower than the window, which the window's σ cannot see.
  std::vector<double> track_sigma(tracks_found, 0.0);
  if (klobuchar_fixes && settings.klobuchar.valid()) {
    std::array<std::array<std::vector<double>, 2>, kNumSystems> diff;
    std::vector<std::vector<detail::GeometryFreeSample>> along(tracks_found);
    for (const SppEpochResult& r : *klobuchar_fixes) {
      if (!r.passed_checks() || r.epoch_index >= per_epoch.size()) continue;
      for (const PreparedMeasurement& m : r.measurements) {
        if (!m.used || !(m.iono_m > 0.0) || !std::isfinite(m.frequency_hz)) continue;
        for (const detail::PendingEstimate& p : per_epoch[r.epoch_index])
          if (p.est.sat == m.sat) {
            const double klob_l1 = m.iono_m * (m.frequency_hz / kFreqL1_hz) * (m.frequency_hz / kFreqL1_hz);
            diff[static_cast<std::size_t>(m.sat.system)]
                [static_cast<std::size_t>(detail::pair_index(m.sat.system, p.est.second_band))]
                    .push_back(p.est.l1_delay_m - klob_l1);
            along[p.track].push_back({r.time - t0, p.est.l1_delay_m - klob_l1, r.epoch_index, p.est.second_band});
          }
      }
    }
    for (std::size_t sys = 0; sys < diff.size(); ++sys)
      for (std::size_t p = 0; p < 2; ++p) {
        auto& v = diff[sys][p];
        if (v.empty()) continue;
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        out.level_m_[sys][p] = v[v.size() / 2];
      }
    for (std::size_t k = 0; k < tracks_found; ++k) {
      const auto& a = along[k];
      if (a.size() < static_cast<std::size_t>(d.min_samples)) continue;
      keep.assign(a.size(), 1);
      double value = 0.0, rms = 0.0, rho = 0.0;
      int n = 0;
      if (!detail::fit_line(a, 0, a.size(), keep, a[a.size() / 2].t_s, value, rms, n, rho)) continue;
      track_sigma[k] = rms;
    }
  }

  // The table, sorted by satellite within each epoch.
  for (std::size_t e = 0; e < log.size(); ++e) {
    auto& v = per_epoch[e];
    std::sort(v.begin(), v.end(),
              [](const detail::PendingEstimate& a, const detail::PendingEstimate& b) { return dense_index(a.est.sat) < dense_index(b.est.sat); });
    out.first_[e] = out.entries_.size();
    for (const detail::PendingEstimate& p : v) {
      IonosphereEstimate est = p.est;
      est.l1_delay_m -= out.level_shift_m(est.sat.system, est.second_band);
      est.sigma_m = std::max(est.sigma_m, track_sigma[p.track]);
      out.entries_.push_back(est);
    }
  }
  out.first_[log.size()] = out.entries_.size();
  return out;
}

}  // namespace canyon::gnss
