// SPDX-License-Identifier: MIT
#pragma once
/// \file heading.hpp
/// Walking direction of each step (paper Section III.C.1(c)).
///
/// Default (`use_pca = false`): heading = device azimuth + device-to-walking offset. The device
/// azimuth is the yaw of the device's reference axis (attitude_filter.hpp with a gyroscope,
/// getRotationMatrix without, see orientation.hpp); the offset is learned from the PCA steps nearby
/// (steps 1-2 below) where they agree on one offset (`learn_axis_offset`, off by default), else
/// the configured `device_axis_offset_rad`. The step's sigma combines `sigma_fallback_rad` (the hand's swing about
/// the offset) with the azimuth's own sigma (gyro drift since the last magnetometer fix).
/// With `use_pca = true`, the paper's method per step:
///
/// 1. Principal-component analysis (PCA) of the horizontal acceleration: the East and North
///    components of the low-passed acceleration in the ENU frame are smoothed by a centred moving
///    average (`moving_average_s`), and in a window of `window_s` centred on the step the 2x2
///    covariance is decomposed; the eigenvector of the largest eigenvalue is the axis of
///    forward-backward motion (ref. [30] of the paper).
/// 2. Forward or backward (ref. [45]): forward acceleration peaks right after the vertical dip
///    the step was detected at (the body is slowest at the top of its arc, mid-stance, then
///    accelerates forward as it falls onto the next foot). For every step dip in the window the
///    acceleration along the axis is summed over the half step period after the dip; a positive sum
///    means the axis points forward. With `sign_consensus_steps > 0` a step whose sign disagrees
///    with a consistent majority of its neighbours (compared through the device-to-walking-direction
///    offset, which stays constant while the phone is held the same way) is flipped.
/// 3. Fallback where PCA is ill-conditioned (standing, turning, a window with a gap): the ratio of
///    the eigenvalues is below `min_eigen_ratio`, the largest below `min_variance_mps4`, or the
///    device turned by more than `max_turn_rad` within the window. Then heading = device azimuth
///    (the heading of the device's reference axis) + the offset between walking direction and device learned from the nearest
///    steps where PCA was good (0 if there are none: the device's axis is assumed to point forward).
///
/// Angles are azimuths: radians clockwise from the frame's North (true north with declination
/// applied, magnetic north without, the device's initial reference-axis direction when there is no
/// magnetometer).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <canyon/gnss/constants.hpp>
#include <canyon/pdr/step_detector.hpp>

namespace canyon::pdr {

/// Wraps an angle to (-pi, pi].
inline double wrap_pi(double a) noexcept {
  a = std::fmod(a + gnss::kPi, 2.0 * gnss::kPi);
  if (a <= 0.0) a += 2.0 * gnss::kPi;
  return a - gnss::kPi;
}

/// Where a step's heading came from.
enum class HeadingSource : std::uint8_t {
  pca,             ///< PCA axis with the vertical-forward sign rule
  pca_flipped,     ///< PCA axis, sign overruled by the neighbours' consensus
  device_offset,   ///< fallback: device azimuth + offset learned from neighbouring PCA steps
  device_only,     ///< fallback: device azimuth, no PCA step to learn the offset from
  device_axis,     ///< Settings::use_pca == false: device azimuth + a configured offset, by choice
};

/// Heading of one step.
struct StepHeading {
  double heading_rad = 0.0;  ///< azimuth of the walking direction
  double sigma_rad = 0.0;    ///< 1-sigma uncertainty
  HeadingSource source = HeadingSource::device_only;
  double eigen_ratio = 0.0;  ///< lambda1 / lambda2 of the PCA window (0 if not computed)
  double sign_confidence = 0.0;  ///< |sum| / sum|.| of the forward test, in [0, 1]
};

/// Inputs the heading estimator needs, all on one uniform time grid.
struct HeadingSignals {
  double t0_s = 0.0, dt_s = 0.01;
  std::vector<Eigen::Vector2d> horizontal_mps2;  ///< (East, North) acceleration, eq. (8)-filtered
  std::vector<double> vertical_mps2;             ///< a_V (for reference only; not required)
  std::vector<double> device_azimuth_rad;        ///< azimuth of the device's reference axis
  std::vector<double> device_azimuth_sigma_rad;  ///< its 1-sigma (attitude filter); empty = 0
  std::vector<std::uint8_t> valid;               ///< empty = all valid
  bool device_azimuth_tracks_rotation = true;    ///< false without magnetometer and gyroscope (azimuth constant)
};

namespace detail {

/// Whether grid point i is valid (an empty mask: all are).
inline bool heading_sample_ok(const HeadingSignals& sig, std::size_t i) {
  return sig.valid.empty() || sig.valid[i] != 0;
}
/// The device azimuth at grid point i (0 past the end of the series).
inline double device_azimuth(const HeadingSignals& sig, std::size_t i) {
  return i < sig.device_azimuth_rad.size() ? sig.device_azimuth_rad[i] : 0.0;
}
/// `sigma` combined with the device azimuth's own sigma at i (gyro drift since the last fix): a
/// heading built on the device azimuth carries its uncertainty too.
inline double with_azimuth_sigma(const HeadingSignals& sig, double sigma, std::size_t i) {
  return i < sig.device_azimuth_sigma_rad.size() ? std::hypot(sigma, sig.device_azimuth_sigma_rad[i]) : sigma;
}
/// The grid point of a step's dip, clamped to a grid of n points.
inline std::size_t step_sample(const DetectedStep& step, std::size_t n) { return std::min(step.index, n ? n - 1 : 0); }
/// The unit vector (East, North) of an azimuth: summed, its direction is the circular mean.
inline Eigen::Vector2d azimuth_vector(double azimuth_rad) {
  return Eigen::Vector2d(std::sin(azimuth_rad), std::cos(azimuth_rad));
}

/// Centred moving average of the valid horizontal acceleration over `window_s` (invalid samples
/// count as zero).
inline std::vector<Eigen::Vector2d> smoothed_horizontal(const HeadingSignals& sig, double window_s) {
  const std::size_t n = sig.horizontal_mps2.size();
  const std::size_t hm = static_cast<std::size_t>(std::lround(0.5 * window_s / sig.dt_s));
  std::vector<Eigen::Vector2d> pre(n + 1, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < n; ++i)
    pre[i + 1] = pre[i] + (heading_sample_ok(sig, i) ? sig.horizontal_mps2[i] : Eigen::Vector2d::Zero());
  std::vector<Eigen::Vector2d> sm(n, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i > hm ? i - hm : 0, hi = std::min(n, i + hm + 1);
    sm[i] = (pre[hi] - pre[lo]) / static_cast<double>(hi - lo);
  }
  return sm;
}

/// The 2x2 covariance of sm[lo..hi] (divided by the count).
inline Eigen::Matrix2d window_covariance(const std::vector<Eigen::Vector2d>& sm, std::size_t lo, std::size_t hi) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = lo; i <= hi; ++i) mean += sm[i];
  mean /= static_cast<double>(hi - lo + 1);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (std::size_t i = lo; i <= hi; ++i) cov += (sm[i] - mean) * (sm[i] - mean).transpose();
  cov /= static_cast<double>(hi - lo + 1);
  return cov;
}

/// The forward test (step 2 of the file comment): over every step dip in [lo, hi], the
/// acceleration along `u` summed over the half step period after the dip. Returns (sum, sum of |.|).
inline Eigen::Vector2d forward_sums(const std::vector<DetectedStep>& steps, const std::vector<Eigen::Vector2d>& sm,
                                    const Eigen::Vector2d& u, std::size_t lo, std::size_t hi, double dt_s) {
  const std::size_t n = sm.size();
  double sum = 0.0, sum_abs = 0.0;
  for (std::size_t j = 0; j < steps.size(); ++j) {
    if (steps[j].index < lo || steps[j].index > hi) continue;
    const double period = std::max(steps[j].t_s - steps[j].t_begin_s, 2.0 * dt_s);
    const std::size_t end = std::min(n - 1, steps[j].index + static_cast<std::size_t>(0.5 * period / dt_s));
    for (std::size_t i = steps[j].index; i <= end; ++i) {
      const double f = sm[i].dot(u);
      sum += f;
      sum_abs += std::abs(f);
    }
  }
  return Eigen::Vector2d(sum, sum_abs);
}

}  // namespace detail

class PcaHeadingEstimator {
 public:
  struct Settings {
    double moving_average_s = 0.1;   ///< smoothing before PCA (paper: "a moving average")
    double window_s = 1.2;           ///< PCA window centred on the step (about one stride, 2 steps)
    double min_eigen_ratio = 2.0;    ///< below: the forward axis is ill-defined (standing, turning)
    double min_variance_mps4 = 0.005;  ///< below: too little horizontal motion for PCA, (m/s^2)^2
    double max_turn_rad = 0.5;       ///< device turned more than this within the window: fallback
    int sign_consensus_steps = 4;    ///< neighbours on each side for the sign vote (0: off)
    double sigma_pca_rad = 0.10;     ///< heading 1-sigma of a well-conditioned PCA step (~6 deg)
    double sigma_fallback_rad = 0.25;  ///< device azimuth + learned offset (~14 deg)
    double sigma_unknown_rad = gnss::kPi / 2.0;  ///< device azimuth without any learned offset
    /// false (default): every step's heading is the device azimuth + `device_axis_offset_rad` (a
    /// phone held in front, pointing the way the walker goes), or + an offset learned from PCA
    /// (`learn_axis_offset`). On the hand-held walk-imu-rtk recording this follows the RTK course
    /// (circular std 15 deg with the attitude filter's yaw) where per-step PCA does not (99 deg;
    /// docs/pdr.md).
    /// true: the paper's per-step PCA with the forward test, the device azimuth as fallback.
    bool use_pca = false;
    double device_axis_offset_rad = 0.0;
    /// With use_pca == false: learn the offset as the circular mean of (PCA heading - device
    /// azimuth) over the well-conditioned PCA steps within `offset_window_steps` on each side, if
    /// there are at least `min_offset_steps` of them and their mean resultant length reaches
    /// `min_offset_resultant` (0.8: circular std < 38 deg, the offsets agree on one way of holding
    /// the device). Off by default: on the hand-held walk the PCA steps passed this test in places
    /// and the learned offset was worse than the fixed one (circular std 22 deg against 15 deg).
    bool learn_axis_offset = false;
    int offset_window_steps = 20;
    int min_offset_steps = 6;
    double min_offset_resultant = 0.8;
  };

  PcaHeadingEstimator() = default;
  explicit PcaHeadingEstimator(const Settings& s) : s_(s) {}
  const Settings& settings() const noexcept { return s_; }

  std::vector<StepHeading> estimate(const std::vector<DetectedStep>& steps, const HeadingSignals& sig) const {
    std::vector<StepHeading> out(steps.size());
    if (!s_.use_pca && !s_.learn_axis_offset) {
      device_axis_headings(steps, sig, nullptr, nullptr, out);
      return out;
    }
    const std::vector<Eigen::Vector2d> sm = detail::smoothed_horizontal(sig, s_.moving_average_s);
    std::vector<char> good(steps.size(), 0);
    for (std::size_t k = 0; k < steps.size(); ++k) good[k] = pca_heading(steps, k, sig, sm, out[k]);
    std::vector<double> offset = axis_offsets(steps, sig, good, out);
    if (s_.sign_consensus_steps > 0) sign_consensus(good, offset, out);
    if (!s_.use_pca) {
      device_axis_headings(steps, sig, &good, &offset, out);
      return out;
    }
    fallback_headings(steps, sig, good, offset, out);
    return out;
  }

 private:
  /// Device azimuth + `device_axis_offset_rad` for every step; with `good` and `offset`, + the
  /// circular mean of the offsets of the good steps within `offset_window_steps` instead, where
  /// they agree (`min_offset_steps`, `min_offset_resultant`).
  void device_axis_headings(const std::vector<DetectedStep>& steps, const HeadingSignals& sig,
                            const std::vector<char>* good, const std::vector<double>* offset,
                            std::vector<StepHeading>& out) const {
    const std::size_t n = sig.horizontal_mps2.size();
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const std::size_t c = detail::step_sample(steps[k], n);
      StepHeading& h = out[k];
      h.heading_rad = wrap_pi(detail::device_azimuth(sig, c) + s_.device_axis_offset_rad);
      h.sigma_rad = detail::with_azimuth_sigma(sig, s_.sigma_fallback_rad, c);
      h.source = HeadingSource::device_axis;
      if (good == nullptr) continue;
      Eigen::Vector2d r = Eigen::Vector2d::Zero();
      int m = 0;
      const std::size_t w = static_cast<std::size_t>(std::max(0, s_.offset_window_steps));
      for (std::size_t j = k > w ? k - w : 0; j <= std::min(steps.size() - 1, k + w); ++j) {
        if (!(*good)[j]) continue;
        r += detail::azimuth_vector((*offset)[j]);
        ++m;
      }
      if (m < std::max(1, s_.min_offset_steps) || r.norm() / m < s_.min_offset_resultant) continue;
      h.heading_rad = wrap_pi(detail::device_azimuth(sig, c) + std::atan2(r.x(), r.y()));
      h.source = HeadingSource::device_offset;
    }
  }

  /// Whether the PCA window [lo, hi] around grid point c is usable: no gap, and (where the device
  /// azimuth follows turns) no turn beyond `max_turn_rad`.
  bool pca_window_ok(const HeadingSignals& sig, std::size_t lo, std::size_t hi, std::size_t c) const {
    bool window_ok = true;
    for (std::size_t i = lo; i <= hi; ++i) window_ok = window_ok && detail::heading_sample_ok(sig, i);
    if (sig.device_azimuth_tracks_rotation && window_ok) {
      double max_turn = 0.0;
      for (std::size_t i = lo; i <= hi; ++i)
        max_turn = std::max(max_turn, std::abs(wrap_pi(detail::device_azimuth(sig, i) - detail::device_azimuth(sig, c))));
      if (max_turn > s_.max_turn_rad) window_ok = false;
    }
    return window_ok;
  }

  /// Steps 1-2 of the file comment for step k: the PCA axis of the window, signed by the forward
  /// test, into `h`. False where PCA is ill-conditioned (then `h` holds at most the eigen ratio).
  bool pca_heading(const std::vector<DetectedStep>& steps, std::size_t k, const HeadingSignals& sig,
                   const std::vector<Eigen::Vector2d>& sm, StepHeading& h) const {
    const std::size_t n = sig.horizontal_mps2.size();
    const std::size_t hw = static_cast<std::size_t>(std::lround(0.5 * s_.window_s / sig.dt_s));
    const std::size_t c = detail::step_sample(steps[k], n);
    if (n == 0) return false;
    const std::size_t lo = c > hw ? c - hw : 0, hi = std::min(n - 1, c + hw);
    if (!pca_window_ok(sig, lo, hi, c)) return false;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(detail::window_covariance(sm, lo, hi));
    const double l1 = es.eigenvalues()(1), l2 = std::max(es.eigenvalues()(0), 1e-12);
    h.eigen_ratio = l1 / l2;
    if (l1 < s_.min_variance_mps4 || h.eigen_ratio < s_.min_eigen_ratio) return false;
    Eigen::Vector2d u = es.eigenvectors().col(1);  // (East, North) of the principal axis
    const Eigen::Vector2d sums = detail::forward_sums(steps, sm, u, lo, hi, sig.dt_s);
    const double sum = sums(0), sum_abs = sums(1);
    if (sum < 0.0) u = -u;
    h.sign_confidence = sum_abs > 0.0 ? std::abs(sum) / sum_abs : 0.0;
    h.heading_rad = std::atan2(u.x(), u.y());
    h.source = HeadingSource::pca;
    // Well-conditioned (ratio >= 4): sigma_pca; approaching the threshold: up to twice that.
    const double q = std::clamp((h.eigen_ratio - s_.min_eigen_ratio) / (4.0 - s_.min_eigen_ratio), 0.0, 1.0);
    h.sigma_rad = s_.sigma_pca_rad * (2.0 - q);
    return true;
  }

  /// Offsets walking direction - device azimuth at the good steps (0 at the others).
  static std::vector<double> axis_offsets(const std::vector<DetectedStep>& steps, const HeadingSignals& sig,
                                          const std::vector<char>& good, const std::vector<StepHeading>& out) {
    const std::size_t n = sig.horizontal_mps2.size();
    std::vector<double> offset(steps.size(), 0.0);
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (good[k]) offset[k] = wrap_pi(out[k].heading_rad - detail::device_azimuth(sig, std::min(steps[k].index, n - 1)));
    return offset;
  }

  /// Sign consensus among neighbours: a good step whose offset is more than 90 degrees from the
  /// circular mean of its `sign_consensus_steps` neighbours' on each side (at least 2 of them,
  /// resultant above 0.5) is turned round.
  void sign_consensus(const std::vector<char>& good, std::vector<double>& offset,
                      std::vector<StepHeading>& out) const {
    const std::size_t count = out.size();
    std::vector<double> flipped = offset;
    for (std::size_t k = 0; k < count; ++k) {
      if (!good[k]) continue;
      Eigen::Vector2d r = Eigen::Vector2d::Zero();
      int m = 0;
      const std::size_t kl = k > static_cast<std::size_t>(s_.sign_consensus_steps) ? k - s_.sign_consensus_steps : 0;
      const std::size_t kh = std::min(count - 1, k + s_.sign_consensus_steps);
      for (std::size_t j = kl; j <= kh; ++j) {
        if (j == k || !good[j]) continue;
        r += detail::azimuth_vector(offset[j]);
        ++m;
      }
      if (m < 2) continue;
      const double resultant = r.norm() / m;
      const double consensus = std::atan2(r.x(), r.y());
      if (resultant > 0.5 && std::abs(wrap_pi(offset[k] - consensus)) > gnss::kPi / 2.0) {
        flipped[k] = wrap_pi(offset[k] + gnss::kPi);
        out[k].heading_rad = wrap_pi(out[k].heading_rad + gnss::kPi);
        out[k].source = HeadingSource::pca_flipped;
      }
    }
    offset = flipped;
  }

  /// Step 3 of the file comment, for the ill-conditioned steps: device azimuth + the circular mean
  /// offset of the nearest good steps (up to 3 on each side), or the bare device azimuth.
  void fallback_headings(const std::vector<DetectedStep>& steps, const HeadingSignals& sig,
                         const std::vector<char>& good, const std::vector<double>& offset,
                         std::vector<StepHeading>& out) const {
    const std::size_t n = sig.horizontal_mps2.size();
    for (std::size_t k = 0; k < steps.size(); ++k) {
      if (good[k]) continue;
      StepHeading& h = out[k];
      const std::size_t c = detail::step_sample(steps[k], n);
      const double dev = detail::device_azimuth(sig, c);
      Eigen::Vector2d r = Eigen::Vector2d::Zero();
      int found = 0;
      for (int side : {-1, 1}) {
        int taken = 0;
        for (long j = static_cast<long>(k) + side; j >= 0 && j < static_cast<long>(steps.size()) && taken < 3; j += side) {
          if (!good[static_cast<std::size_t>(j)]) continue;
          r += detail::azimuth_vector(offset[j]);
          ++taken;
          ++found;
        }
      }
      if (found > 0) {
        h.heading_rad = wrap_pi(dev + std::atan2(r.x(), r.y()));
        h.source = HeadingSource::device_offset;
        h.sigma_rad = detail::with_azimuth_sigma(sig, s_.sigma_fallback_rad, c);
      } else {
        h.heading_rad = wrap_pi(dev);
        h.source = HeadingSource::device_only;
        h.sigma_rad = detail::with_azimuth_sigma(sig, s_.sigma_unknown_rad, c);
      }
    }
  }
  Settings s_{};
};

}  // namespace canyon::pdr
