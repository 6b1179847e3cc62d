// SPDX-License-Identifier: MIT
#pragma once
/// \file stride_length.hpp
/// Stride (step) length by Weinberg's model, paper eq. (10) (Weinberg, Analog Devices AN-602, 2002):
///     l = K (a_V,max - a_V,min)^(1/4),
/// a_V,max / a_V,min the largest / smallest vertical acceleration of the step (m/s^2), l in metres,
/// K = 0.713 by default (paper) and calibratable from a walk of known length (`calibrate`).
/// K absorbs the person's leg length and the device's placement: it is per person and carry mode.

#include <cmath>
#include <vector>

#include "canyon/util/error.hpp"

namespace canyon::pdr {

class WeinbergStrideLength {
 public:
  struct Settings {
    double k = 0.713;             ///< paper eq. (10) constant, m / (m/s^2)^(1/4)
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
