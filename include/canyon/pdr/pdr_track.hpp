// SPDX-License-Identifier: MIT
#pragma once
/// \file pdr_track.hpp
/// The PDR output: the list of steps and, for any two times, the pedestrian's displacement with
/// its covariance, in East-North-Up or rotated to ECEF for the PDR factor (paper eqs. (11)-(13)).
///
/// Partial steps. Step i moves the pedestrian by d_i = l_i (sin h_i, cos h_i, 0) (East, North, Up)
/// uniformly in time over its interval [t_begin_i, t_i]; an interval [t0, t1] collects the fraction
/// f_i = |[t0, t1] n [t_begin_i, t_i]| / (t_i - t_begin_i) of every step it overlaps, so a step cut by
/// a GNSS epoch is shared between the two epochs' factors and the parts add up to the whole.
///
/// Covariance model (first order in the stride-length and heading errors):
///   per step (independent):  f^2 [ s_l^2 u u^T + (l s_h)^2 v v^T + s_up^2 e_U e_U^T ],
///       u = (sin h, cos h, 0) along the step, v = (cos h, -sin h, 0) across it,
///       s_l the step's length sigma, s_h its heading sigma, s_up = `up_sigma_per_step_m`;
///   correlated over the interval (common to all steps, the errors that do not average out):
///       stride scale (K miscalibration):  s_K^2 D D^T,   D = sum f_i l_i u_i,
///       heading bias (magnetic disturbance, device offset):  s_b^2 C C^T,  C = sum f_i l_i v_i;
///   plus a floor s_0^2 I so that an interval without steps (standing) is not an exact zero.
/// The paper instead uses a fixed Sigma = 0.1 (eq. 13); a factor may still choose that.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/pdr/heading.hpp>

namespace canyon::pdr {

/// What the headings' "North" is.
enum class HeadingReference : std::uint8_t {
  true_north,      ///< magnetometer with declination applied: ENU is geographic
  magnetic_north,  ///< magnetometer without declination: ENU is rotated by the declination
  device,          ///< no magnetometer: "North" is a device axis; only lengths are geographic
};

/// One step of the pedestrian.
struct Step {
  gnss::GpsTime t{};        ///< event time (the vertical-acceleration dip)
  gnss::GpsTime t_begin{};  ///< start of the step's interval (previous step's time, usually)
  double length_m = 0.0;
  double heading_rad = 0.0;        ///< azimuth, clockwise from North (see HeadingReference)
  double length_sigma_m = 0.0;
  double heading_sigma_rad = 0.0;
  double quality = 1.0;            ///< in [0, 1]; see PdrPipeline
  HeadingSource heading_source = HeadingSource::pca;
  bool saturated = false;
  /// Weinberg's feature (a_V,max - a_V,min)^(1/4) of the step, a_V in m/s^2 (stride_length.hpp):
  /// length_m = K x feature before clamping, so WeinbergStrideLength::calibrate takes these.
  double feature = std::numeric_limits<double>::quiet_NaN();
  /// The step's ENU displacement l (sin h, cos h, 0).
  Eigen::Vector3d enu_m() const { return length_m * Eigen::Vector3d(std::sin(heading_rad), std::cos(heading_rad), 0.0); }
};

/// A displacement between two times and its covariance.
struct Displacement {
  Eigen::Vector3d delta_m = Eigen::Vector3d::Zero();   ///< ENU (or ECEF, see displacement_ecef)
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();    ///< 3x3 covariance of delta_m
  double steps = 0.0;      ///< sum of the step fractions in the interval
  double distance_m = 0.0; ///< sum of f_i l_i (path length, not |delta|)
  /// 1-sigma of distance_m: sqrt(sum f_i^2 s_l,i^2 + (s_K distance)^2 + s_0^2). For a distance-only
  /// factor, e.g. when the headings are device-relative (HeadingReference::device).
  double distance_sigma_m = 0.0;
};

class PdrTrack {
 public:
  struct Settings {
    double stride_scale_sigma_rel = 0.05;  ///< s_K: K known to 5% (calibrated); use ~0.15 uncalibrated
    double heading_bias_sigma_rad = 0.05;  ///< s_b: common heading error over one interval (~3 deg)
    double up_sigma_per_step_m = 0.05;     ///< s_up: PDR has no height; a kerb is ~0.15 m
    double floor_sigma_m = 0.05;           ///< s_0: every interval, also one without steps
  };

  PdrTrack() = default;
  PdrTrack(std::vector<Step> steps, HeadingReference reference) : PdrTrack(std::move(steps), reference, Settings{}) {}
  PdrTrack(std::vector<Step> steps, HeadingReference reference, Settings s)
      : steps_(std::move(steps)), ref_(reference), s_(s) {
    std::sort(steps_.begin(), steps_.end(), [](const Step& a, const Step& b) { return a.t < b.t; });
  }

  /// The track of an IMU series the pipeline refused (imu_plausibility.hpp): it has no steps and
  /// says nothing about the motion, so it must not give "no step, no motion" displacements.
  static PdrTrack unusable(Settings s) {
    PdrTrack t({}, HeadingReference::device, s);
    t.usable_ = false;
    return t;
  }
  /// False for a refused series' track: no displacement may be taken from it.
  bool usable() const noexcept { return usable_; }

  const std::vector<Step>& steps() const noexcept { return steps_; }
  HeadingReference heading_reference() const noexcept { return ref_; }
  const Settings& settings() const noexcept { return s_; }
  Settings& settings() noexcept { return s_; }

  /// Number of step events (dips) with t0 < t <= t1.
  std::size_t step_count(const gnss::GpsTime& t0, const gnss::GpsTime& t1) const {
    std::size_t c = 0;
    for (const Step& st : steps_) c += (st.t > t0 && st.t <= t1) ? 1 : 0;
    return c;
  }
  /// Path length walked in [t0, t1] (partial steps interpolated).
  double distance_m(const gnss::GpsTime& t0, const gnss::GpsTime& t1) const { return displacement(t0, t1).distance_m; }
  /// Every step's Weinberg feature, in step order (input of WeinbergStrideLength::calibrate).
  std::vector<double> features() const {
    std::vector<double> f;
    f.reserve(steps_.size());
    for (const Step& st : steps_) f.push_back(st.feature);
    return f;
  }
  /// Total length of all steps.
  double total_distance_m() const {
    double d = 0.0;
    for (const Step& st : steps_) d += st.length_m;
    return d;
  }

  /// ENU displacement from t0 to t1 (t1 < t0 gives the opposite displacement) with its covariance
  /// (model in the file comment).
  Displacement displacement(const gnss::GpsTime& t0, const gnss::GpsTime& t1) const {
    if (t1 < t0) {
      Displacement d = displacement(t1, t0);
      d.delta_m = -d.delta_m;
      return d;
    }
    Displacement d;
    Eigen::Vector3d along_sum = Eigen::Vector3d::Zero(), across_sum = Eigen::Vector3d::Zero();
    double dist_var = 0.0;
    for (const Step& st : steps_) {
      const double span = st.t - st.t_begin;
      double f;
      if (span <= 0.0) {
        f = (st.t > t0 && st.t <= t1) ? 1.0 : 0.0;
      } else {
        const gnss::GpsTime a = std::max(t0, st.t_begin), b = std::min(t1, st.t);
        f = b > a ? (b - a) / span : 0.0;
      }
      if (f <= 0.0) continue;
      const Eigen::Vector3d u(std::sin(st.heading_rad), std::cos(st.heading_rad), 0.0);
      const Eigen::Vector3d v(std::cos(st.heading_rad), -std::sin(st.heading_rad), 0.0);
      d.delta_m += f * st.length_m * u;
      d.steps += f;
      d.distance_m += f * st.length_m;
      const double sl = st.length_sigma_m, sh = st.length_m * st.heading_sigma_rad;
      d.cov_m2 += f * f * (sl * sl * u * u.transpose() + sh * sh * v * v.transpose());
      d.cov_m2(2, 2) += f * f * s_.up_sigma_per_step_m * s_.up_sigma_per_step_m;
      along_sum += f * st.length_m * u;
      across_sum += f * st.length_m * v;
      dist_var += f * f * sl * sl;
    }
    d.distance_sigma_m = std::sqrt(dist_var + std::pow(s_.stride_scale_sigma_rel * d.distance_m, 2) +
                                   s_.floor_sigma_m * s_.floor_sigma_m);
    d.cov_m2 += s_.stride_scale_sigma_rel * s_.stride_scale_sigma_rel * along_sum * along_sum.transpose();
    d.cov_m2 += s_.heading_bias_sigma_rad * s_.heading_bias_sigma_rad * across_sum * across_sum.transpose();
    d.cov_m2 += s_.floor_sigma_m * s_.floor_sigma_m * Eigen::Matrix3d::Identity();
    return d;
  }

  /// The same displacement in ECEF (paper eq. (11)): delta_ecef = R^T delta_enu and
  /// cov_ecef = R^T cov_enu R, R the ECEF-to-ENU rotation at `ref_ecef` (gnss/frames.hpp).
  /// Meaningful as a geographic direction only with HeadingReference::true_north.
  Displacement displacement_ecef(const gnss::GpsTime& t0, const gnss::GpsTime& t1, const Eigen::Vector3d& ref_ecef) const {
    Displacement d = displacement(t0, t1);
    const gnss::Geodetic g = gnss::ecef_to_geodetic(ref_ecef);
    const Eigen::Matrix3d r = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    d.delta_m = r.transpose() * d.delta_m;
    d.cov_m2 = r.transpose() * d.cov_m2 * r;
    return d;
  }

 private:
  std::vector<Step> steps_;
  HeadingReference ref_ = HeadingReference::device;
  bool usable_ = true;
  Settings s_{};
};

}  // namespace canyon::pdr
