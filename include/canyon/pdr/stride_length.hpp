// SPDX-License-Identifier: MIT
#pragma once
/// \file stride_length.hpp
/// Stride (step) length by Weinberg's model, paper eq. (10) (Weinberg, Analog Devices AN-602, 2002):
///     l = K (a_V,max - a_V,min)^(1/4),
/// a_V,max / a_V,min the largest / smallest vertical acceleration of the step (m/s^2), l in metres,
/// calibratable from a walk of known length (`calibrate`). K absorbs the person's leg length and the
/// device's placement: it is per person and carry mode.
///
/// The default K. The paper calls K_w = 0.713 "a constant for unit conversion" (Weinberg's wording)
/// and gives no units. Applied to a_V in m/s^2 (kPaperK) it gives 0.91-1.27 m steps for the a_V swings
/// of 2.6-10 m/s^2 that walks produce; read for a_V in g it is 0.713 / 9.80665^(1/4) = 0.403 in m/s^2
/// units (kPaperKgReading) and gives 0.51-0.72 m. canyon's only recording with distance truth, the
/// hand-held walk of data/walk-imu-rtk (RTK path 125.5 m, 187 steps detected), decides: K fitted on
/// its first half is 0.573, so the default is 0.57; on the second half (not used to choose it) 0.57
/// gives +1.4 %, the m/s^2 reading of 0.713 +25.0 % and the g reading -29.4 % over the whole walk
/// (`build/tests/pdr/pdr_test --gtest_filter=Walk.DistanceAgainstTheRtkTrack`, docs/pdr.md). One
/// hand-held walk of one person is all the truth there is: calibrate K for your own walker.

#include <cmath>
#include <vector>

#include <canyon/util/error.hpp>

namespace canyon::pdr {

class WeinbergStrideLength {
 public:
  /// The paper's K_w of eq. (10), as printed (no units), applied to a_V in m/s^2 ("the m/s^2
  /// reading"): long steps on hand-held walks (see the file comment).
  static constexpr double kPaperK = 0.713;
  /// The same 0.713 read for a_V in g (Weinberg's accelerometer output), converted for a_V in
  /// m/s^2: 0.713 / 9.80665^(1/4) (short steps on hand-held walks).
  static constexpr double kPaperKgReading = 0.40291;
  /// canyon's default for a_V in m/s^2 (see the file comment for how it was chosen).
  static constexpr double kDefaultK = 0.57;

  struct Settings {
    double k = kDefaultK;         ///< eq. (10) constant, m / (m/s^2)^(1/4); kPaperK for the paper
    double min_length_m = 0.15;   ///< clamp: shuffling
    double max_length_m = 1.6;    ///< clamp: a running stride; anything longer is a detector error
  };

  WeinbergStrideLength() = default;
  explicit WeinbergStrideLength(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }
  void set_k(double k) { s_.k = k; }

  /// The model's feature (a_max - a_min)^(1/4) (zero for a non-positive range).
  static double feature(double a_max_mps2, double a_min_mps2) noexcept {
    const double r = a_max_mps2 - a_min_mps2;
    return r > 0.0 ? std::pow(r, 0.25) : 0.0;
  }
  /// Step length in metres, eq. (10), clamped to [min_length_m, max_length_m].
  double length_m(double a_max_mps2, double a_min_mps2) const noexcept {
    const double l = s_.k * feature(a_max_mps2, a_min_mps2);
    return std::fmin(std::fmax(l, s_.min_length_m), s_.max_length_m);
  }

  /// K that makes the steps' summed length equal `true_distance_m` (least squares on the total, the
  /// only thing a track of known length constrains): K = D / sum(feature_i).
  /// canyon::Error if there are no steps with a positive feature.
  static double calibrate(const std::vector<double>& features, double true_distance_m) {
    double sum = 0.0;
    for (double f : features) sum += f;
    if (!(sum > 0.0)) throw Error("WeinbergStrideLength::calibrate: no steps to calibrate K from");
    return true_distance_m / sum;
  }

 private:
  Settings s_{};
};

}  // namespace canyon::pdr
