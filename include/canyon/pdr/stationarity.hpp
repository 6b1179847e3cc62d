// SPDX-License-Identifier: MIT
#pragma once
/// \file stationarity.hpp
/// Stationarity detector: marks the samples where the device is held still or lies on a table, so
/// that no step is counted there (step candidates inside are reported as suppressed).
///
/// Rule, per grid sample i (uniform grid, gaps marked invalid):
///     s_a(i) = standard deviation of |a| over a centred window of `window_s` (m/s^2),
///     s_g(i) = mean of |omega| over the same window (rad/s), if a gyroscope is given;
/// the device is still where s_a < `accel_std_enter_mps2` (and s_g < `gyro_enter_radps` with a
/// gyroscope); it stays still until s_a > `accel_std_exit_mps2` (or s_g > `gyro_exit_radps`):
/// hysteresis, so a still period does not flicker at the threshold. Walking with a phone in the hand
/// gives s_a of 1-3 m/s^2 (the step impacts), a phone on a table 0.01-0.03 m/s^2 (sensor noise), a
/// phone held still in a hand 0.03-0.15 m/s^2 (tremor). The smoothest walk canyon knows (its
/// simulator's walker, a_V 0.9 m/s^2 peak to peak: a sinusoid of std 0.33 m/s^2) must never read
/// as still: the exit threshold is 0.2 m/s^2 (a bounce of 0.6 m/s^2 peak to peak) and the enter
/// threshold 0.12 m/s^2, inside a still hand's range (a trembling hand that stays above it is
/// silenced by the dip detector's 0.2 m/s^2 floor and the gait rules instead). With the gyroscope a
/// device turned slowly in the hand (|omega| > 0.5 rad/s) is not still even if |a| is calm;
/// without one the accelerometer alone decides (somewhat worse: a slow, smooth handling then reads
/// as still, which only suppresses steps that are not there).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace canyon::pdr {

class StationarityDetector {
 public:
  struct Settings {
    double window_s = 1.0;                ///< centred window (about two steps)
    double accel_std_enter_mps2 = 0.12;   ///< still below this std of |a|
    double accel_std_exit_mps2 = 0.2;     ///< no longer still above this
    double gyro_enter_radps = 0.3;        ///< and below this mean |omega| (gyroscope only)
    double gyro_exit_radps = 0.6;         ///< no longer still above this
  };

  StationarityDetector() = default;
  explicit StationarityDetector(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }

  /// `accel` (m/s^2) on a uniform grid of step `dt_s`; `valid` as in the step detector (empty = all
  /// valid); `gyro_radps` on the same grid or empty (no gyroscope); `gyro_valid` its validity (empty =
  /// all valid). Returns 1 where the device is still. Invalid samples are never still (and reset the
  /// hysteresis).
  std::vector<std::uint8_t> detect(const std::vector<Eigen::Vector3d>& accel, double dt_s,
                                   const std::vector<std::uint8_t>& valid = {},
                                   const std::vector<Eigen::Vector3d>& gyro_radps = {},
                                   const std::vector<std::uint8_t>& gyro_valid = {}) const {
    const std::size_t n = accel.size();
    const bool have_gyro = gyro_radps.size() == n && n > 0;
    auto ok = [&](std::size_t i) { return valid.empty() || valid[i] != 0; };
    auto gok = [&](std::size_t i) { return have_gyro && (gyro_valid.empty() || gyro_valid[i] != 0); };
    std::vector<double> s1(n + 1, 0.0), s2(n + 1, 0.0), c(n + 1, 0.0), g1(n + 1, 0.0), gc(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = ok(i) ? accel[i].norm() : 0.0;
      s1[i + 1] = s1[i] + a;
      s2[i + 1] = s2[i] + a * a;
      c[i + 1] = c[i] + (ok(i) ? 1.0 : 0.0);
      g1[i + 1] = g1[i] + (gok(i) ? gyro_radps[i].norm() : 0.0);
      gc[i + 1] = gc[i] + (gok(i) ? 1.0 : 0.0);
    }
    const std::size_t half = static_cast<std::size_t>(std::lround(0.5 * s_.window_s / dt_s));
    std::vector<std::uint8_t> still(n, 0);
    bool state = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!ok(i)) {
        state = false;
        continue;
      }
      const std::size_t lo = i > half ? i - half : 0, hi = std::min(n, i + half + 1);
      const double cnt = c[hi] - c[lo];
      const double mean = (s1[hi] - s1[lo]) / cnt;
      const double sd = std::sqrt(std::max(0.0, (s2[hi] - s2[lo]) / cnt - mean * mean));
      const double gcnt = gc[hi] - gc[lo];
      const bool g_known = gcnt > 0.5 * cnt;
      const double gm = g_known ? (g1[hi] - g1[lo]) / gcnt : 0.0;
      if (state) state = !(sd > s_.accel_std_exit_mps2 || (g_known && gm > s_.gyro_exit_radps));
      else state = sd < s_.accel_std_enter_mps2 && (!g_known || gm < s_.gyro_enter_radps);
      still[i] = state ? 1 : 0;
    }
    return still;
  }

 private:
  Settings s_{};
};

}  // namespace canyon::pdr
