// SPDX-License-Identifier: MIT
#pragma once
/// \file step_detector.hpp
/// Step detection on the vertical acceleration (paper Section III.C.1(a)): every foot impact makes a
/// peak and a dip in the vertical specific force a_V (East-North-Up "Up" component of the low-passed
/// accelerometer, gravity included: about 9.81 m/s^2 at rest); a step is counted at each dip.
///
/// The threshold decision. The paper prints "a dip threshold at 7.5 m/s" without saying what it
/// is compared with. The only reading consistent with its units and size is: a dip is a_V falling
/// below 7.5 m/s^2 with gravity included, i.e. 2.31 m/s^2 below g (a gravity-removed acceleration
/// of 7.5 m/s^2 would be larger than walking produces anywhere but on the foot). That is what
/// `Settings::dip_threshold_mps2` means. It suits a phone in a trouser pocket (the paper's setting:
/// a_V swings roughly between 6 and 14 m/s^2 there), but a phone or device held in the hand sees a
/// far smoother a_V (dips of 0.5-1.5 m/s^2 below g on canyon's walk-imu-rtk recording, so a fixed
/// 7.5 detects almost no steps). With `adaptive` (default) the dip depth required below the local
/// baseline b(t) (centred moving mean of a_V) is
///     depth_thr(t) = clamp(adaptive_fraction * A(t), min_depth_mps2, g - dip_threshold_mps2),
/// where A(t) = sqrt(2) * (centred moving RMS of a_V - b), the amplitude of a sinusoid of that RMS:
/// the paper's 2.31 m/s^2 is the most ever required, and the floor `min_depth_mps2` keeps a still
/// or gently handled phone from producing steps. With `adaptive = false` the paper's rule is applied
/// literally (enter a dip below 7.5 m/s^2).
///
/// Hysteresis and timing: a dip starts when a_V drops below b - depth_thr (or 7.5), its step is
/// stamped at the dip's minimum, and the detector re-arms only after a_V has risen above
/// b + rearm_fraction * depth_thr (a peak must separate two dips). Two dips closer than
/// `min_step_interval_s` are one step (the deeper minimum is kept). Gaps in the data reset the state.
/// That is `detect`, and with `adaptive = false` the paper's literal rule.
///
/// Gait rules (`detect_gait`, what PdrPipeline uses with `adaptive`). A dip is only a candidate: a
/// phone in a trouser pocket shows two or three dips per stride at uneven times, a slow walker's
/// step has a second small dip, a phone shaken in place or set on a table dips too. Candidates are
/// the dips merged only within `candidate_merge_s`; those where the device is still
/// (stationarity.hpp) or the motion has no gait period (gait.hpp: autocorrelation of a_V) are
/// suppressed; of the rest, the steps are the sequence that best keeps the local step period T
/// (cadence_sequence: intervals of 0.5-1.6 T, a cost growing with (interval / T - 1)^2, a cost per
/// bout so that a few isolated dips are no walk); finally, where a bout spans more periods than it
/// has steps, the missing steps are inserted at the a_V minimum near their expected time
/// (fill_missed_steps, DetectedStep::filled). The parameters were chosen on the `optimisation` part
/// of the Oxford step counter data set and on data/walk-imu-rtk (docs/pdr.md).
///
/// The members that implement the gait rules (cadence_sequence, fill_missed_steps) are defined in
/// detail/step_gait_rules.hpp, included at the end of this file.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <canyon/pdr/gait.hpp>

namespace canyon::pdr {

/// One detected step, times in seconds on the series' time axis.
struct DetectedStep {
  double t_s = 0.0;        ///< time of the vertical-acceleration dip (the step's event time)
  double t_begin_s = 0.0;  ///< start of the step's interval (previous step, or t_s - typical period)
  std::size_t index = 0;   ///< sample index of the dip
  double a_max_mps2 = 0.0; ///< largest a_V in [t_begin, t] (Weinberg, eq. 10)
  double a_min_mps2 = 0.0; ///< a_V at the dip
  double depth_mps2 = 0.0; ///< baseline - a_min
  double threshold_depth_mps2 = 0.0;  ///< depth that was required
  bool saturated = false;  ///< a clipped sample lies in [t_begin, t]
  bool filled = false;     ///< inserted by the gait rule for a missed step (no dip of its own)
};

/// Why a candidate step was not counted.
enum class SuppressedReason : std::uint8_t {
  stationary,    ///< the device was still (stationarity.hpp)
  not_periodic,  ///< the motion around it is not a periodic gait (gait.hpp)
  off_cadence,   ///< not part of the sequence of steps that keeps the local cadence
};

/// Result of StepDetector::detect_gait: the steps counted and the candidates rejected.
struct GaitSteps {
  std::vector<DetectedStep> accepted;
  std::vector<DetectedStep> suppressed;
  std::vector<SuppressedReason> reasons;  ///< one per suppressed candidate
};

/// Vertical-acceleration dip detector (see the file comment for the rule and the threshold).
class StepDetector {
 public:
  struct Settings {
    double dip_threshold_mps2 = 7.5;   ///< paper: dip level of a_V, gravity included
    double gravity_mps2 = 9.80665;     ///< g used to turn the paper's level into a depth (2.31)
    bool adaptive = true;              ///< depth relative to the local baseline and amplitude
    /// depth_thr = fraction * local amplitude (before clamping). 0.35 was chosen on the walk-imu-rtk
    /// recording (0.5: -11% steps, 0.35: -7%, 0.2: -4.5%, docs/parts/results-pdr.md); the still-phone
    /// protection is the floor, not this fraction.
    double adaptive_fraction = 0.35;
    double min_depth_mps2 = 0.2;       ///< floor: 20x the 0.005-0.01 m/s^2 a_V noise of a still device after eq. (8)
    double baseline_window_s = 2.0;    ///< centred window of the baseline and the amplitude (~4 steps)
    double rearm_fraction = 0.25;      ///< re-arm above b + fraction * depth_thr (hysteresis)
    double min_step_interval_s = 0.3;  ///< fastest cadence 3.3 steps/s (running is ~3)
    double max_step_interval_s = 1.5;  ///< slower than this (40 steps/min) is a new walking bout
    double typical_step_period_s = 0.55;  ///< assumed duration of the first step of a bout
    /// Optional centred moving average applied to a_V for the detection only (0: none, the default).
    /// It suppresses shaking above the step band, but on the hand-held walk-imu-rtk recording the
    /// step dips are short (~0.1 s) and 0.2 s of smoothing lost 20% of the steps (docs/pdr.md), so
    /// it is off. Weinberg's a_max / a_min always come from the unsmoothed a_V.
    double smoothing_s = 0.0;
    /// Gait rules (detect_gait): candidate dips closer than this are one (the deeper kept); the
    /// stricter cadence rule below then decides.
    double candidate_merge_s = 0.15;
    /// Cadence sequence (cadence_sequence): intervals allowed between consecutive steps, in local
    /// step periods (a step period varies by 10-15 % from step to step, and a phone in a trouser
    /// pocket sees its two legs' dips at uneven times: 0.65 and 1.35 periods), their cost, the cost
    /// of beginning a bout and the weight of a dip's depth.
    double cadence_min_ratio = 0.5;
    double cadence_max_ratio = 1.6;
    double cadence_penalty = 5.0;
    double bout_start_cost = 5.0;
    double depth_weight = 0.2;
    /// Cost of a link over one missing step (an interval of cadence_max_ratio to bout_break_ratio
    /// periods), on top of the cadence cost of half the interval: a missing step costs what a
    /// counted one gains, so a real dip is preferred where there is one.
    double skip_cost = 1.0;
    /// Missed steps (fill_missed_steps): a bout ends at an interval longer than `bout_break_ratio`
    /// local periods; a step is added only to an interval of at least `missed_step_ratio` periods.
    double bout_break_ratio = 2.6;
    double missed_step_ratio = 1.3;
    bool fill_missed_steps = true;
  };

  StepDetector() = default;
  explicit StepDetector(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }

  /// Detects steps in the vertical specific force `a_v` (m/s^2), sampled every `dt_s` from `t0_s`;
  /// `valid[i] == 0` marks gaps, `saturated[i] != 0` clipped samples (both may be empty = all valid,
  /// none clipped).
  std::vector<DetectedStep> detect(const std::vector<double>& a_raw, double t0_s, double dt_s,
                                   const std::vector<std::uint8_t>& valid = {},
                                   const std::vector<std::uint8_t>& saturated = {}) const {
    std::vector<DetectedStep> steps = dips(a_raw, t0_s, dt_s, valid, s_.min_step_interval_s);
    finish(steps, a_raw, t0_s, dt_s, valid, saturated);
    return steps;
  }

  /// Steps that also pass the gait rules (see the file comment): candidates are the dips of the
  /// threshold rule merged only within `candidate_merge_s`. A candidate is suppressed where `still`
  /// is set (may be empty: never still) or where the gait is not periodic; of the others, the steps
  /// are the sequence that best keeps the local cadence (cadence_sequence), and the steps still
  /// missing from it are inserted (fill_missed_steps).
  GaitSteps detect_gait(const std::vector<double>& a_raw, double t0_s, double dt_s, const GaitPeriods& gait,
                        const GaitPeriodEstimator& periodicity, const std::vector<std::uint8_t>& still = {},
                        const std::vector<std::uint8_t>& valid = {},
                        const std::vector<std::uint8_t>& saturated = {}) const {
    GaitSteps out;
    const std::vector<DetectedStep> cand = dips(a_raw, t0_s, dt_s, valid, s_.candidate_merge_s);
    std::vector<SuppressedReason> why(cand.size(), SuppressedReason::off_cadence);
    std::vector<std::uint8_t> usable(cand.size(), 0);
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const std::size_t i = cand[k].index;
      if (!still.empty() && still[i]) why[k] = SuppressedReason::stationary;
      else if (gait.step_period_s[i] <= 0.0 || !periodicity.periodic(gait.periodicity[i]))
        why[k] = SuppressedReason::not_periodic;
      else usable[k] = 1;
    }
    const std::vector<std::uint8_t> chosen = cadence_sequence(cand, usable, gait, valid);
    out.accepted.reserve(cand.size());
    for (std::size_t k = 0; k < cand.size(); ++k) {
      if (chosen[k]) {
        out.accepted.push_back(cand[k]);
      } else {
        out.suppressed.push_back(cand[k]);
        out.reasons.push_back(why[k]);
      }
    }
    if (s_.fill_missed_steps) fill_missed_steps(out.accepted, a_raw, t0_s, dt_s, gait, still, valid);
    finish(out.accepted, a_raw, t0_s, dt_s, valid, saturated);
    finish(out.suppressed, a_raw, t0_s, dt_s, valid, saturated);
    return out;
  }

 private:
  /// The candidates that form the best cadence-keeping sequence (dynamic programming over the
  /// usable candidates in time order). A sequence scores, per step, 1 + depth_weight x
  /// min(depth / depth_thr, 3); consecutive steps must be [cadence_min_ratio, cadence_max_ratio]
  /// local periods T apart and cost cadence_penalty x (interval / T - 1)^2, or up to
  /// bout_break_ratio periods apart (a step without a dip between them) for skip_cost more; every
  /// bout (a sequence begun anew, also after a gap) costs bout_start_cost. So the second small dip of one step
  /// (< 0.5 T after it) is left out, a jittered step (0.7 T) is kept, and a bout must hold more
  /// than ~bout_start_cost steps to be counted at all.
  std::vector<std::uint8_t> cadence_sequence(const std::vector<DetectedStep>& cand, const std::vector<std::uint8_t>& usable,
                                             const GaitPeriods& gait, const std::vector<std::uint8_t>& valid) const;

  /// The step period between samples a and b: at their midpoint, or the mean of the ends' where the
  /// midpoint's is unknown (0 if none is known).
  static double local_period(const GaitPeriods& gait, std::size_t a, std::size_t b);

  /// Inserts the steps a periodic walk must contain but that have no dip of their own. Per bout
  /// (consecutive counted steps, each periodic, at most `bout_break_ratio` local periods T apart,
  /// without a gap or stillness between them), the number of steps the cadence implies is
  /// round(sum of interval / T) intervals; while fewer were counted, one step is added to the
  /// interval with the largest interval / (T (steps added there + 1)), if that ratio is at least
  /// `missed_step_ratio`. An added step lies at the lowest a_V within a quarter period of its
  /// equally spaced time.
  void fill_missed_steps(std::vector<DetectedStep>& steps, const std::vector<double>& a_v, double t0_s, double dt_s,
                         const GaitPeriods& gait, const std::vector<std::uint8_t>& still,
                         const std::vector<std::uint8_t>& valid) const;

  /// The dips of the threshold rule (hysteresis; dips closer than `merge_s` are one).
  std::vector<DetectedStep> dips(const std::vector<double>& a_raw, double t0_s, double dt_s,
                                 const std::vector<std::uint8_t>& valid, double merge_s) const {
    const std::size_t n = a_raw.size();
    auto ok = [&](std::size_t i) { return valid.empty() || valid[i] != 0; };
    const std::vector<double> a_v = smooth(a_raw, valid, dt_s);

    // Centred moving baseline and RMS over valid samples (prefix sums).
    std::vector<double> s1(n + 1, 0.0), s2(n + 1, 0.0), cnt(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const bool v = ok(i);
      s1[i + 1] = s1[i] + (v ? a_v[i] : 0.0);
      s2[i + 1] = s2[i] + (v ? a_v[i] * a_v[i] : 0.0);
      cnt[i + 1] = cnt[i] + (v ? 1.0 : 0.0);
    }
    const std::size_t half = static_cast<std::size_t>(std::lround(0.5 * s_.baseline_window_s / dt_s));
    std::vector<double> base(n, s_.gravity_mps2), thr(n, s_.gravity_mps2 - s_.dip_threshold_mps2);
    const double paper_depth = s_.gravity_mps2 - s_.dip_threshold_mps2;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i > half ? i - half : 0, hi = std::min(n, i + half + 1);
      const double c = cnt[hi] - cnt[lo];
      if (c < 1.0) continue;
      const double mean = (s1[hi] - s1[lo]) / c;
      const double var = std::max(0.0, (s2[hi] - s2[lo]) / c - mean * mean);
      base[i] = mean;
      if (s_.adaptive) {
        const double amp = std::sqrt(2.0 * var);
        thr[i] = std::clamp(s_.adaptive_fraction * amp, s_.min_depth_mps2, std::max(s_.min_depth_mps2, paper_depth));
      }
    }

    std::vector<DetectedStep> steps;
    enum class State { armed, in_dip, disarmed } state = State::disarmed;
    std::size_t i_min = 0;
    double a_min = 0.0;
    auto enter_level = [&](std::size_t i) { return s_.adaptive ? base[i] - thr[i] : s_.dip_threshold_mps2; };
    auto rearm_level = [&](std::size_t i) { return base[i] + s_.rearm_fraction * thr[i]; };
    std::size_t last_gap_end = 0;  // first valid index after the most recent gap

    auto emit = [&](std::size_t im) {
      const double t = t0_s + static_cast<double>(im) * dt_s;
      if (!steps.empty() && steps.back().index >= last_gap_end &&
          t - steps.back().t_s < merge_s) {
        // Too close to the previous step: one step; keep the deeper minimum.
        if (a_v[im] < steps.back().a_min_mps2) {
          DetectedStep& p = steps.back();
          p.t_s = t;
          p.index = im;
          p.a_min_mps2 = a_v[im];
          p.depth_mps2 = base[im] - a_v[im];
          p.threshold_depth_mps2 = thr[im];
        }
        return;
      }
      DetectedStep st;
      st.t_s = t;
      st.index = im;
      st.a_min_mps2 = a_v[im];
      st.depth_mps2 = base[im] - a_v[im];
      st.threshold_depth_mps2 = s_.adaptive ? thr[im] : base[im] - s_.dip_threshold_mps2;
      steps.push_back(st);
    };

    for (std::size_t i = 0; i < n; ++i) {
      if (!ok(i)) {
        state = State::disarmed;
        last_gap_end = i + 1;
        continue;
      }
      const double a = a_v[i];
      switch (state) {
        case State::disarmed:
          if (a > rearm_level(i)) state = State::armed;
          break;
        case State::armed:
          if (a < enter_level(i)) {
            state = State::in_dip;
            i_min = i;
            a_min = a;
          }
          break;
        case State::in_dip:
          if (a < a_min) {
            a_min = a;
            i_min = i;
          }
          if (a > rearm_level(i)) {
            emit(i_min);
            state = State::armed;
          }
          break;
      }
    }
    // A dip still open at the end of the data is not counted (its step is not complete).

    return steps;
  }

  /// Step intervals, a_max and saturation of the steps `steps` (in time order).
  void finish(std::vector<DetectedStep>& steps, const std::vector<double>& a_raw, double t0_s, double dt_s,
              const std::vector<std::uint8_t>& valid, const std::vector<std::uint8_t>& saturated) const {
    const std::size_t n = a_raw.size();
    auto ok = [&](std::size_t i) { return valid.empty() || valid[i] != 0; };
    auto sat = [&](std::size_t i) { return !saturated.empty() && saturated[i] != 0; };
    // Step intervals, a_max and saturation over [t_begin, t].
    for (std::size_t k = 0; k < steps.size(); ++k) {
      DetectedStep& st = steps[k];
      std::size_t i_begin;
      const bool chained = k > 0 && st.t_s - steps[k - 1].t_s <= s_.max_step_interval_s &&
                           !gap_between(valid, steps[k - 1].index, st.index);
      if (chained) {
        i_begin = steps[k - 1].index;
        st.t_begin_s = steps[k - 1].t_s;
      } else {
        st.t_begin_s = st.t_s - s_.typical_step_period_s;
        const double back = s_.typical_step_period_s / dt_s;
        i_begin = st.index > static_cast<std::size_t>(back) ? st.index - static_cast<std::size_t>(back) : 0;
        if (k > 0) {
          // Do not reach back past the previous step.
          i_begin = std::max(i_begin, steps[k - 1].index);
          st.t_begin_s = std::max(st.t_begin_s, steps[k - 1].t_s);
        }
        // Nor into a gap: the step starts at the earliest valid sample after it.
        if (!valid.empty()) {
          for (std::size_t i = st.index; i > i_begin; --i) {
            if (!valid[i - 1]) {
              i_begin = i;
              st.t_begin_s = std::max(st.t_begin_s, t0_s + static_cast<double>(i) * dt_s);
              break;
            }
          }
        }
      }
      // Weinberg's extremes from the unsmoothed a_V over the step.
      double amax = -INFINITY, amin = INFINITY;
      bool any_sat = false;
      for (std::size_t i = i_begin; i <= st.index; ++i) {
        if (!ok(i)) continue;
        amax = std::max(amax, a_raw[i]);
        amin = std::min(amin, a_raw[i]);
        any_sat = any_sat || sat(i);
      }
      // ... and the dip's own minimum, which may lie just after the smoothed one.
      const std::size_t hs = half_window(dt_s);
      for (std::size_t i = st.index; i <= std::min(n - 1, st.index + hs); ++i)
        if (ok(i)) amin = std::min(amin, a_raw[i]);
      st.a_max_mps2 = std::isfinite(amax) ? amax : st.a_min_mps2;
      st.a_min_mps2 = std::isfinite(amin) ? amin : st.a_min_mps2;
      st.saturated = any_sat;
    }
  }

  std::size_t half_window(double dt_s) const {
    return s_.smoothing_s > 0.0 ? static_cast<std::size_t>(std::lround(0.5 * s_.smoothing_s / dt_s)) : 0;
  }
  /// Centred moving average over valid samples (gaps are not averaged across).
  std::vector<double> smooth(const std::vector<double>& a, const std::vector<std::uint8_t>& valid, double dt_s) const {
    const std::size_t h = half_window(dt_s), n = a.size();
    if (h == 0) return a;
    std::vector<double> s1(n + 1, 0.0), c(n + 1, 0.0), out(a);
    for (std::size_t i = 0; i < n; ++i) {
      const bool v = valid.empty() || valid[i];
      s1[i + 1] = s1[i] + (v ? a[i] : 0.0);
      c[i + 1] = c[i] + (v ? 1.0 : 0.0);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i > h ? i - h : 0, hi = std::min(n, i + h + 1);
      if (c[hi] - c[lo] > 0.0) out[i] = (s1[hi] - s1[lo]) / (c[hi] - c[lo]);
    }
    return out;
  }
  static bool gap_between(const std::vector<std::uint8_t>& valid, std::size_t a, std::size_t b) {
    if (valid.empty()) return false;
    for (std::size_t i = a; i <= b && i < valid.size(); ++i)
      if (!valid[i]) return true;
    return false;
  }
  Settings s_{};
};

}  // namespace canyon::pdr

#include <canyon/pdr/detail/step_gait_rules.hpp>
