// SPDX-License-Identifier: MIT
#pragma once
/// \file low_pass.hpp
/// The first-order low-pass filters of the paper, eqs. (8)-(9):
///   x_hat_t = (1 - alpha) x_t + alpha x_hat_{t-1},
/// alpha_acc = 0.6 for the accelerometer and alpha_mag = 0.84 for the magnetometer.
///
/// The paper's alpha is per sample, so its effect depends on the sample rate, which the paper does
/// not state. canyon keeps the filter's time constant instead: `alpha` is taken to hold at
/// `reference_rate_hz` (50 Hz by default, Android's SENSOR_DELAY_GAME, the usual rate of
/// phone PDR apps), which gives tau = -dt_ref / ln(alpha) (0.039 s for 0.6, 0.115 s for 0.84), and at
/// the actual interval dt the filter uses alpha' = exp(-dt / tau). Set reference_rate_hz = 0 to apply
/// alpha per sample exactly as printed, whatever the rate.

#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include <canyon/pdr/imu_preprocess.hpp>

namespace canyon::pdr {

/// Exponential smoothing, paper eq. (8) (accelerometer) and eq. (9) (magnetometer).
class ExponentialLowPass {
 public:
  struct Settings {
    double alpha = 0.6;               ///< paper: 0.6 accelerometer (eq. 8), 0.84 magnetometer (eq. 9)
    double reference_rate_hz = 50.0;  ///< rate at which `alpha` holds; 0: alpha per sample as given
  };
  static Settings accelerometer() { return Settings{0.6, 50.0}; }
  static Settings magnetometer() { return Settings{0.84, 50.0}; }

  ExponentialLowPass() = default;
  explicit ExponentialLowPass(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }

  /// The per-sample smoothing factor at sample interval dt_s.
  double alpha_at(double dt_s) const noexcept {
    if (s_.reference_rate_hz <= 0.0 || s_.alpha <= 0.0) return s_.alpha;
    if (s_.alpha >= 1.0) return 1.0;
    const double tau_s = -(1.0 / s_.reference_rate_hz) / std::log(s_.alpha);
    return std::exp(-dt_s / tau_s);
  }
  /// Filter time constant in seconds (0 when alpha is applied per sample).
  double time_constant_s() const noexcept {
    if (s_.reference_rate_hz <= 0.0 || s_.alpha <= 0.0 || s_.alpha >= 1.0) return 0.0;
    return -(1.0 / s_.reference_rate_hz) / std::log(s_.alpha);
  }

  /// Filters a uniform series in place. The state restarts at the first valid sample after a gap
  /// (x_hat = x there), so nothing leaks across missing data.
  void apply(UniformSeries& u) const {
    const double a = alpha_at(u.dt_s);
    bool have = false;
    Eigen::Vector3d state = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (!u.valid[i]) {
        have = false;
        continue;
      }
      if (!have) {
        state = u.value[i];
        have = true;
      } else {
        state = (1.0 - a) * u.value[i] + a * state;  // eqs. (8)-(9)
      }
      u.value[i] = state;
    }
  }

 private:
  Settings s_{};
};

}  // namespace canyon::pdr
