// SPDX-License-Identifier: MIT
#pragma once
/// \file step_gait_rules.hpp
/// The gait rules of StepDetector::detect_gait (step_detector.hpp, file comment) after the
/// threshold rule has found the candidate dips: the cadence-keeping sequence of candidates
/// (dynamic programming) and the missed steps inserted into it. Included at the end of
/// step_detector.hpp, which declares these members.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <canyon/pdr/gait.hpp>
#include <canyon/pdr/step_detector.hpp>

namespace canyon::pdr {

inline std::vector<std::uint8_t> StepDetector::cadence_sequence(const std::vector<DetectedStep>& cand,
                                                                const std::vector<std::uint8_t>& usable,
                                                                const GaitPeriods& gait,
                                                                const std::vector<std::uint8_t>& valid) const {
  const std::size_t m = cand.size(), none = static_cast<std::size_t>(-1);
  std::vector<double> score(m, -INFINITY);
  std::vector<std::size_t> from(m, none);
  std::vector<std::size_t> gap_before(m, 0);  // number of gaps before each candidate
  std::size_t gaps = 0, scan = 0;
  for (std::size_t k = 0; k < m; ++k) {
    for (; scan <= cand[k].index; ++scan)
      if (!valid.empty() && !valid[scan]) ++gaps;
    gap_before[k] = gaps;
  }
  double best = 0.0;       // best score of any sequence ending before the current candidate
  std::size_t best_at = none;
  std::size_t best_prefix_k = 0;
  for (std::size_t j = 0; j < m; ++j) {
    // Best sequence ending strictly before j.
    for (; best_prefix_k < j; ++best_prefix_k)
      if (score[best_prefix_k] > best) {
        best = score[best_prefix_k];
        best_at = best_prefix_k;
      }
    if (!usable[j]) continue;
    const DetectedStep& c = cand[j];
    const double per = gait.step_period_s[c.index];
    const double w = 1.0 + s_.depth_weight * std::min(3.0, c.threshold_depth_mps2 > 0 ? c.depth_mps2 / c.threshold_depth_mps2 : 1.0);
    double v = best - s_.bout_start_cost;
    std::size_t f = best_at;
    for (std::size_t i = j; i-- > 0;) {
      const double r = (c.t_s - cand[i].t_s) / per;
      if (r > s_.bout_break_ratio) break;
      if (r < s_.cadence_min_ratio || !(score[i] > -INFINITY) || gap_before[i] != gap_before[j]) continue;
      // One step between i and j without a dip of its own (fill_missed_steps inserts it).
      const double vi = r <= s_.cadence_max_ratio
                            ? score[i] - s_.cadence_penalty * (r - 1.0) * (r - 1.0)
                            : score[i] - s_.skip_cost - s_.cadence_penalty * (0.5 * r - 1.0) * (0.5 * r - 1.0);
      if (vi > v) {
        v = vi;
        f = i;
      }
    }
    score[j] = w + v;
    from[j] = f;
  }
  for (; best_prefix_k < m; ++best_prefix_k)
    if (score[best_prefix_k] > best) {
      best = score[best_prefix_k];
      best_at = best_prefix_k;
    }
  std::vector<std::uint8_t> chosen(m, 0);
  for (std::size_t k = best_at; k != none; k = from[k]) chosen[k] = 1;
  return chosen;
}

inline double StepDetector::local_period(const GaitPeriods& gait, std::size_t a, std::size_t b) {
  const double mid = gait.step_period_s[(a + b) / 2];
  if (mid > 0.0) return mid;
  const double pa = gait.step_period_s[a], pb = gait.step_period_s[b];
  return pa > 0.0 && pb > 0.0 ? 0.5 * (pa + pb) : std::max(pa, pb);
}

inline void StepDetector::fill_missed_steps(std::vector<DetectedStep>& steps,
                                            const std::vector<double>& a_v,
                                            double t0_s,
                                            double dt_s,
                                            const GaitPeriods& gait,
                                            const std::vector<std::uint8_t>& still,
                                            const std::vector<std::uint8_t>& valid) const {
  const std::size_t m = steps.size();
  if (m < 2) return;
  // ratio[k]: interval k-1 -> k in local periods (0 where the two do not belong to one bout).
  std::vector<double> ratio(m, 0.0);
  std::vector<std::size_t> added(m, 0);
  for (std::size_t k = 1; k < m; ++k) {
    const DetectedStep& a = steps[k - 1];
    const DetectedStep& b = steps[k];
    const double per = local_period(gait, a.index, b.index);
    if (!(per > 0.0)) continue;
    const double r = (b.t_s - a.t_s) / per;
    bool same_bout = r <= s_.bout_break_ratio;
    for (std::size_t i = a.index; same_bout && i <= b.index; ++i)
      same_bout = (valid.empty() || valid[i]) && (still.empty() || !still[i]);
    if (same_bout) ratio[k] = r;
  }
  std::size_t total = 0;
  for (std::size_t k0 = 1; k0 < m;) {
    if (ratio[k0] <= 0.0) {
      ++k0;
      continue;
    }
    std::size_t k1 = k0;
    double sum = 0.0;
    for (; k1 < m && ratio[k1] > 0.0; ++k1) sum += ratio[k1];
    long missing = std::lround(sum) - static_cast<long>(k1 - k0);
    for (; missing > 0; --missing) {
      std::size_t best = k0;
      for (std::size_t k = k0; k < k1; ++k)
        if (ratio[k] / static_cast<double>(added[k] + 1) > ratio[best] / static_cast<double>(added[best] + 1)) best = k;
      if (ratio[best] / static_cast<double>(added[best] + 1) < s_.missed_step_ratio) break;
      ++added[best];
      ++total;
    }
    k0 = k1;
  }
  if (total == 0) return;
  std::vector<DetectedStep> out;
  out.reserve(m + total);
  out.push_back(steps[0]);
  for (std::size_t k = 1; k < m; ++k) {
    const DetectedStep& a = steps[k - 1];
    const double spacing = (steps[k].t_s - a.t_s) / static_cast<double>(added[k] + 1);
    const double per = local_period(gait, a.index, steps[k].index);
    const std::size_t q = static_cast<std::size_t>(std::lround(0.25 * per / dt_s));
    for (std::size_t e = 1; e <= added[k]; ++e) {
      const std::size_t ie = a.index + static_cast<std::size_t>(std::lround(static_cast<double>(e) * spacing / dt_s));
      std::size_t best = ie;
      double sum = 0.0;
      std::size_t cnt = 0;
      for (std::size_t i = ie > 2 * q ? ie - 2 * q : 0; i <= std::min(a_v.size() - 1, ie + 2 * q); ++i) {
        sum += a_v[i];
        ++cnt;
        if (i + q >= ie && i <= ie + q && a_v[i] < a_v[best]) best = i;
      }
      DetectedStep st;
      st.index = best;
      st.t_s = t0_s + static_cast<double>(best) * dt_s;
      st.a_min_mps2 = a_v[best];
      st.depth_mps2 = sum / static_cast<double>(cnt) - a_v[best];
      st.threshold_depth_mps2 = std::max(st.depth_mps2, s_.min_depth_mps2);  // quality 0.5 at most
      st.filled = true;
      out.push_back(st);
    }
    out.push_back(steps[k]);
  }
  steps.swap(out);
}

}  // namespace canyon::pdr
