// SPDX-License-Identifier: MIT
#pragma once
/// \file gait.hpp
/// Gait periodicity: the local step period of a walk from the autocorrelation of the vertical
/// acceleration a_V, and how periodic the signal is.
///
/// In windows of `window_s` (centred, every `hop_s`), the normalised autocorrelation
///     R(L) = sum x_i x_{i+L} / sqrt(sum x_i^2 sum x_{i+L}^2),   x = a_V - window mean,
/// is evaluated for lags L in [min_lag_s, max_lag_s]. Walking repeats exactly every stride (two
/// steps): a phone in a trouser pocket moves with one leg, so its a_V repeats every stride and only
/// roughly every step; a phone in the hand sees both steps alike, but weakly and irregularly. So the
/// stride S is found first, as the shortest lag >= `min_stride_s` at a local maximum of R whose comb
/// score C(S) = (R(S) + R(2S)) / 2 is within `peak_ratio` of the best (a single R peak is too noisy
/// on a hand-held device). If R has a positive maximum near S/2 (R over [0.4 S, 0.6 S] above
/// max(`half_min_r`, `half_ratio` C(S))), S is a stride and the step period is S/2 (repeated while
/// the half is at least `min_step_s`); otherwise (a slow walk, whose a_V is in anti-phase at half its
/// step period) S is itself one step. The window is periodic, i.e. a walk, if C(S) >=
/// `min_periodicity` and R has no peak at a lag shorter than a step (`min_step_s`) reaching
/// `fast_ratio` C(S) (a shaken phone). The period assigned to each window is the median over `median_windows`
/// neighbouring windows.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace canyon::pdr {

/// Per-sample gait estimate (from the window nearest to the sample).
struct GaitPeriods {
  std::vector<double> step_period_s;   ///< local step period (0 where unknown)
  std::vector<double> periodicity;     ///< R at the stride (or step) lag, in [-1, 1]
};

namespace detail {

/// The window, hop and lag bounds of the gait analysis, in samples.
struct GaitLags {
  std::size_t window = 0, hop = 1, min_lag = 1, max_lag = 0, min_stride = 0;
};

/// Per-window results of the gait analysis and the samples each window is assigned to.
struct GaitWindows {
  std::vector<double> period_s;  ///< 0: no step period found
  std::vector<double> r;         ///< comb score C(S); -1 without a stride, NaN with too few valid samples
  std::vector<std::size_t> lo, hi;  ///< the window's samples [lo, hi)
};

/// Normalised autocorrelation R(L) (file comment) of a_v[s, s + window) minus its mean, into r[L]
/// for L in [min_lag, max_lag + 1]; `x` is scratch of the window's size. False (r untouched) when
/// no more than 80 % of the window's samples are valid.
inline bool window_autocorrelation(const std::vector<double>& a_v, const std::vector<std::uint8_t>& valid,
                                   std::size_t s, const GaitLags& lags, std::vector<double>& x,
                                   std::vector<double>& r) {
  const std::size_t w = lags.window;
  auto ok = [&](std::size_t i) { return valid.empty() || valid[i] != 0; };
  double m = 0.0, cnt = 0.0;
  for (std::size_t i = 0; i < w; ++i)
    if (ok(s + i)) {
      m += a_v[s + i];
      cnt += 1.0;
    }
  if (!(cnt > 0.8 * static_cast<double>(w))) return false;
  m /= cnt;
  for (std::size_t i = 0; i < w; ++i) x[i] = ok(s + i) ? a_v[s + i] - m : 0.0;
  for (std::size_t lag = lags.min_lag; lag <= lags.max_lag + 1; ++lag) {
    double ab = 0.0, aa = 0.0, bb = 0.0;
    for (std::size_t i = 0; i + lag < w; ++i) {
      ab += x[i] * x[i + lag];
      aa += x[i] * x[i];
      bb += x[i + lag] * x[i + lag];
    }
    r[lag] = aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
  }
  return true;
}

/// The largest R within 2 lags of `lag` (up to max_lag + 1).
inline double r_near(const std::vector<double>& r, std::size_t lag, std::size_t max_lag) {
  double v = -1.0;
  for (std::size_t q = lag > 2 ? lag - 2 : 0; q <= std::min(max_lag + 1, lag + 2); ++q) v = std::max(v, r[q]);
  return v;
}

/// The median of v (reordered).
inline double median_of(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace detail

class GaitPeriodEstimator {
 public:
  struct Settings {
    double window_s = 5.0;         ///< at least two strides of a slow (0.9 s) step
    double hop_s = 0.5;
    double min_lag_s = 0.1;
    double max_lag_s = 2.6;        ///< a stride of 1.3 s steps (46 steps/min)
    double min_stride_s = 0.6;     ///< shortest stride considered (running: 0.65 s)
    double peak_ratio = 0.8;
    double half_ratio = 0.1;
    double half_min_r = 0.05;
    double min_step_s = 0.3;       ///< shortest step period (3.3 steps/s)
    /// Not a walk if R has a peak at a lag below min_step_s of at least this fraction of C(S)
    /// (a hand or phone shaken at 4-10 Hz).
    double fast_ratio = 0.9;
    double min_periodicity = 0.2;
    std::size_t median_windows = 17; ///< the period is the median over this many neighbouring windows
  };

  GaitPeriodEstimator() = default;
  explicit GaitPeriodEstimator(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }

  GaitPeriods estimate(const std::vector<double>& a_v, double dt_s, const std::vector<std::uint8_t>& valid = {}) const {
    const std::size_t n = a_v.size();
    GaitPeriods g;
    g.step_period_s.assign(n, 0.0);
    g.periodicity.assign(n, -1.0);
    const detail::GaitLags lags = lags_for(dt_s);
    if (n < lags.window || lags.window <= lags.max_lag + 2) return g;
    spread_medians(analyse_windows(a_v, dt_s, valid, lags), g);
    return g;
  }

  /// Whether a periodicity value counts as walking.
  bool periodic(double r) const noexcept { return r >= s_.min_periodicity; }

 private:
  detail::GaitLags lags_for(double dt_s) const {
    detail::GaitLags l;
    l.window = static_cast<std::size_t>(std::lround(s_.window_s / dt_s));
    l.hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(s_.hop_s / dt_s)));
    l.min_lag = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(s_.min_lag_s / dt_s)));
    l.max_lag = static_cast<std::size_t>(std::lround(s_.max_lag_s / dt_s));
    l.min_stride = static_cast<std::size_t>(std::lround(s_.min_stride_s / dt_s));
    return l;
  }

  /// Period and comb score of every window (every hop, the last one ending at the series' end).
  detail::GaitWindows analyse_windows(const std::vector<double>& a_v, double dt_s,
                                      const std::vector<std::uint8_t>& valid, const detail::GaitLags& lags) const {
    const std::size_t n = a_v.size(), w = lags.window, hop = lags.hop;
    std::vector<double> x(w), r(lags.max_lag + 2, 0.0);
    detail::GaitWindows win;
    const std::size_t n_win = (n - w) / hop + 2;
    win.period_s.reserve(n_win);
    win.r.reserve(n_win);
    win.lo.reserve(n_win);
    win.hi.reserve(n_win);
    for (std::size_t start = 0;; start += hop) {
      const std::size_t s = std::min(start, n - w);
      double per = 0.0, rs = NAN;  // NaN: too few valid samples to tell
      if (detail::window_autocorrelation(a_v, valid, s, lags, x, r)) window_period(r, dt_s, lags, per, rs);
      win.period_s.push_back(per);
      win.r.push_back(rs);
      win.lo.push_back(start == 0 ? 0 : (s + w / 2 > hop / 2 ? s + w / 2 - hop / 2 : 0));
      win.hi.push_back(s + w >= n ? n : std::min(n, s + w / 2 + (hop + 1) / 2));
      if (s + w >= n) break;
    }
    return win;
  }

  /// The stride S: the shortest lag in [min_stride_s, max_lag_s / 2] at a local maximum of R whose
  /// comb score (R(S) + R(2S)) / 2 is within peak_ratio of the best (3 steps also repeat); 0: none.
  std::size_t stride_lag(const std::vector<double>& r, const detail::GaitLags& lags) const {
    const std::size_t l1 = lags.max_lag;
    double cmax = -1.0;
    for (std::size_t lag = lags.min_stride; 2 * lag <= l1; ++lag)
      cmax = std::max(cmax, 0.5 * (r[lag] + detail::r_near(r, 2 * lag, l1)));
    for (std::size_t lag = lags.min_stride; 2 * lag <= l1 && cmax > 0.0; ++lag)
      if (0.5 * (r[lag] + detail::r_near(r, 2 * lag, l1)) >= s_.peak_ratio * cmax && r[lag] >= r[lag - 1] &&
          r[lag] >= r[lag + 1])
        return lag;
    return 0;
  }

  /// A window's step period `per` (s) and comb score `rs` from its autocorrelation r: the stride,
  /// halved while R is positive near half of it and the half is still a possible step; no period
  /// (rs = -1) without a stride or for a shaken phone.
  void window_period(const std::vector<double>& r, double dt_s, const detail::GaitLags& lags, double& per,
                     double& rs) const {
    rs = -1.0;
    const std::size_t stride = stride_lag(r, lags);
    if (stride == 0) return;
    const std::size_t l0 = lags.min_lag, l1 = lags.max_lag;
    rs = 0.5 * (r[stride] + detail::r_near(r, 2 * stride, l1));
    double p = static_cast<double>(stride);
    while (0.5 * p * dt_s >= s_.min_step_s) {
      double half = -1.0;
      const std::size_t h0 = std::max(l0, static_cast<std::size_t>(0.4 * p));
      const std::size_t h1 = static_cast<std::size_t>(0.6 * p);
      for (std::size_t lag = h0; lag <= h1; ++lag) half = std::max(half, r[lag]);
      if (!(half > std::max(s_.half_min_r, s_.half_ratio * rs))) break;
      p *= 0.5;
    }
    per = p * dt_s;
    // Faster than any step: a shaken phone repeats within min_step_s (a walk's a_V does not:
    // it is near anti-phase a fraction of a step away).
    const std::size_t lf = static_cast<std::size_t>(std::lround(s_.min_step_s / dt_s));
    for (std::size_t lag = l0 + 1; lag < std::min(lf, l1); ++lag)
      if (r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1] && r[lag] >= s_.fast_ratio * rs && r[lag] > 0.0) {
        per = 0.0;
        rs = -1.0;
        return;
      }
  }

  /// Each window's period is the median of the known periods of its `median_windows` neighbours (a
  /// window alone may lock on a stride or on three steps), and so is its periodicity (a window
  /// without any stride counts as -1; one with too few valid samples does not count); both are
  /// written to the window's samples.
  void spread_medians(const detail::GaitWindows& win, GaitPeriods& g) const {
    const std::size_t nw = win.period_s.size(), hm = s_.median_windows / 2;
    std::vector<double> near, near_r;
    near.reserve(2 * hm + 1);
    near_r.reserve(2 * hm + 1);
    for (std::size_t k = 0; k < nw; ++k) {
      near.clear();
      near_r.clear();
      for (std::size_t j = k > hm ? k - hm : 0; j < std::min(nw, k + hm + 1); ++j) {
        if (win.period_s[j] > 0.0) near.push_back(win.period_s[j]);
        if (!std::isnan(win.r[j])) near_r.push_back(win.r[j]);
      }
      const double per = !near.empty() && 2 * near.size() >= near_r.size() ? detail::median_of(near) : 0.0;
      const double rs = near_r.empty() ? -1.0 : detail::median_of(near_r);
      for (std::size_t i = win.lo[k]; i < win.hi[k]; ++i) {
        g.step_period_s[i] = per;
        g.periodicity[i] = rs;
      }
    }
  }
  Settings s_{};
};

}  // namespace canyon::pdr
