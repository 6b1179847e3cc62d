// SPDX-License-Identifier: MIT
#pragma once
/// \file walk.hpp
/// The simulated pedestrian: a walk along a polyline with stops, its truth on a 100 Hz grid, its
/// steps, and the phone's accelerometer and magnetometer in the phone frame (Android axes, as
/// pdr/imu_sample.hpp).
///
/// Walking model (inverted pendulum, as tests/pdr/synthetic_walk.hpp and pdr/heading.hpp assume):
/// step phase phi advances at the cadence f while walking; each step's vertical dip is at
/// phi = k + 1/2, and with psi = 2 pi (phi - 1/2)
///   vertical specific force  a_V = g - A_v cos(psi),   A_v = (l / k_w)^4 / 2   (eq. (10) inverted),
///   forward acceleration     a_F = 0.8 A_v sin(psi)   (positive right after the dip),
///   lateral sway             a_L = 0.35 A_v sin(psi / 2) (stride frequency).
/// A walking bout starts on a vertical peak and keeps whole steps only (the remainder of the last
/// step is a glide without bounce), so the true step count is exact. Stride l = v / f per leg,
/// cadence rising with speed. The path is a moving average of the polyline walk (corners rounded,
/// stops eased); its own acceleration is added to the specific force.
///
/// Phone attitude: device-to-ENU R = Rz(-yaw) Rx(pitch) Ry(roll), yaw = azimuth of the device y
/// axis (hand: screen up, tilted `hand_pitch_deg`, y forward; pocket: upright, screen sideways,
/// swinging with the leg at the stride frequency). accel = R^T f + bias + noise; mag = R^T (B_earth
/// + disturbance) + hard iron + noise, the disturbance strongest near facades.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <canyon/pdr/imu_sample.hpp>
#include <canyon/sim/city.hpp>
#include <canyon/sim/random.hpp>
#include <canyon/sim/settings.hpp>

namespace canyon::sim {

inline constexpr double kGravity_mps2 = 9.80665;
inline constexpr double kSimPi = 3.14159265358979323846;

/// One true step (the vertical dip event).
struct TrueStep {
  double t_s = 0.0;          ///< seconds since the scenario start
  double length_m = 0.0;     ///< leg stride v / f
  double heading_rad = 0.0;  ///< walking azimuth (true north, clockwise)
  Eigen::Vector2d en_m = Eigen::Vector2d::Zero();
};

/// The walker's truth on a uniform grid (t = i dt from the scenario start).
struct WalkTruth {
  double dt_s = 0.01;
  std::vector<Eigen::Vector3d> pos_enu_m;  ///< phone position (Up = phone height above the ground)
  std::vector<Eigen::Vector3d> vel_enu_mps;
  std::vector<Eigen::Vector3d> acc_enu_mps2;  ///< of the smoothed path
  std::vector<double> heading_rad;            ///< walking azimuth (held through stops)
  std::vector<double> phase;                  ///< step phase (0 when standing)
  std::vector<double> bounce_mps2;            ///< A_v of the current step (0 when not stepping)
  std::vector<double> cadence_hz;
  std::vector<TrueStep> steps;
  double walked_distance_m = 0.0;  ///< along the smoothed path within the scenario
  std::size_t size() const noexcept { return pos_enu_m.size(); }
  /// Index of the grid point nearest t.
  std::size_t index(double t_s) const {
    const long i = std::lround(t_s / dt_s);
    return static_cast<std::size_t>(std::clamp<long>(i, 0, static_cast<long>(size()) - 1));
  }
};

namespace detail {

/// One grid point of the raw (unsmoothed) polyline walk.
struct RawWalkPoint {
  Eigen::Vector2d p;  ///< east, north (m)
  bool walking;
  double f, l;  ///< cadence (Hz) and leg stride (m); 0 when standing
};

/// The raw polyline walk on the grid dt_s, at least n points: standing at the start, each leg at a
/// speed drawn per leg (cadence rising with it), the stops, standing at the end.
inline std::vector<RawWalkPoint> raw_polyline_walk(const ScenarioSettings::Walk& w, double dt, std::size_t n, Rng& rng) {
  std::vector<RawWalkPoint> raw;
  raw.reserve(n + 1000);
  auto push_still = [&](const Eigen::Vector2d& p, double dur) {
    const std::size_t k = static_cast<std::size_t>(std::lround(dur / dt));
    for (std::size_t i = 0; i < k; ++i) raw.push_back({p, false, 0.0, 0.0});
  };
  Eigen::Vector2d p(w.path[0].east_m, w.path[0].north_m);
  push_still(p, w.still_start_s);
  for (std::size_t leg = 0; leg + 1 < w.path.size(); ++leg) {
    const Eigen::Vector2d a(w.path[leg].east_m, w.path[leg].north_m), b(w.path[leg + 1].east_m, w.path[leg + 1].north_m);
    const double v = rng.uniform(w.speed_min_mps, w.speed_max_mps);
    const double x = w.speed_max_mps > w.speed_min_mps ? (v - w.speed_min_mps) / (w.speed_max_mps - w.speed_min_mps) : 0.5;
    const double f = w.cadence_at_min_hz + x * (w.cadence_at_max_hz - w.cadence_at_min_hz);
    const double len = (b - a).norm();
    const std::size_t k = static_cast<std::size_t>(std::lround(len / v / dt));
    for (std::size_t i = 1; i <= k; ++i) raw.push_back({a + (b - a) * (static_cast<double>(i) / k), true, f, v / f});
    push_still(b, w.path[leg + 1].stop_s);
  }
  push_still(Eigen::Vector2d(w.path.back().east_m, w.path.back().north_m), w.still_end_s);
  while (raw.size() < n) raw.push_back({raw.back().p, false, 0.0, 0.0});
  return raw;
}

/// Moving average of the raw path over 2 half + 1 points (indices clamped at the ends).
inline std::vector<Eigen::Vector2d> smoothed_path(const std::vector<RawWalkPoint>& raw, std::size_t n, int half) {
  std::vector<Eigen::Vector2d> sm(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d acc = Eigen::Vector2d::Zero();
    for (int j = -half; j <= half; ++j) {
      const long k = std::clamp<long>(static_cast<long>(i) + j, 0, static_cast<long>(raw.size()) - 1);
      acc += raw[static_cast<std::size_t>(k)].p;
    }
    sm[i] = acc / (2 * half + 1);
  }
  return sm;
}

/// Position (at phone height), velocity (central differences), acceleration (second differences,
/// 0 at the ends) and walked distance of the smoothed path; sizes every per-point series of `out`.
inline void fill_path_kinematics(WalkTruth& out, const std::vector<Eigen::Vector2d>& sm, double height) {
  const std::size_t n = sm.size();
  const double dt = out.dt_s;
  out.pos_enu_m.resize(n);
  out.vel_enu_mps.resize(n);
  out.acc_enu_mps2.resize(n);
  out.heading_rad.resize(n);
  out.phase.assign(n, 0.0);
  out.bounce_mps2.assign(n, 0.0);
  out.cadence_hz.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    out.pos_enu_m[i] = Eigen::Vector3d(sm[i].x(), sm[i].y(), height);
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    const Eigen::Vector2d v = (sm[b] - sm[a]) / ((b - a) * dt);
    out.vel_enu_mps[i] = Eigen::Vector3d(v.x(), v.y(), 0.0);
    const Eigen::Vector2d acc = (i > 0 && i + 1 < n) ? Eigen::Vector2d((sm[i + 1] - 2 * sm[i] + sm[i - 1]) / (dt * dt))
                                                      : Eigen::Vector2d::Zero();
    out.acc_enu_mps2[i] = Eigen::Vector3d(acc.x(), acc.y(), 0.0);
    if (i > 0) out.walked_distance_m += (sm[i] - sm[i - 1]).norm();
  }
}

/// Heading: direction of travel (from the first leg before moving), held while (nearly) still.
inline void fill_heading(WalkTruth& out, const std::vector<Waypoint>& path) {
  const Eigen::Vector2d d0(path[1].east_m - path[0].east_m, path[1].north_m - path[0].north_m);
  double hd = std::atan2(d0.x(), d0.y());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3d& v = out.vel_enu_mps[i];
    if (std::hypot(v.x(), v.y()) > 0.2) hd = std::atan2(v.x(), v.y());
    out.heading_rad[i] = hd;
  }
}

/// Step phase, bounce amplitude and cadence over the walking bout [i, j) and its true steps (one
/// per dip at phase k + 1/2); whole steps only, the remainder of the last one is a glide.
inline void add_walking_bout(WalkTruth& out, const std::vector<RawWalkPoint>& raw, std::size_t i, std::size_t j,
                             const ScenarioSettings::Walk& w, Rng& rng) {
  const double dt = out.dt_s;
  std::vector<double> ph(j - i);
  double phi = 0.0;
  for (std::size_t k = i; k < j; ++k) {
    ph[k - i] = phi;
    phi += raw[k].f * dt;
  }
  const double whole = std::floor(phi);
  double amp = 0.0;
  long last_step = -1;
  for (std::size_t k = i; k < j; ++k) {
    const double pk = ph[k - i];
    if (pk >= whole) break;
    const long step = static_cast<long>(std::floor(pk));
    if (step != last_step) {
      last_step = step;
      const double l = raw[k].l * (1.0 + w.stride_variability * rng.normal());
      amp = 0.5 * std::pow(std::max(l, 0.05) / w.weinberg_k, 4.0);
    }
    out.phase[k] = pk;
    out.bounce_mps2[k] = amp;
    out.cadence_hz[k] = raw[k].f;
    // Dip of this step at phase step + 0.5.
    if (pk <= step + 0.5 && pk + raw[k].f * dt > step + 0.5) {
      TrueStep st;
      st.t_s = static_cast<double>(k) * dt + (step + 0.5 - pk) / raw[k].f;
      st.length_m = raw[k].l;
      st.heading_rad = out.heading_rad[k];
      st.en_m = out.pos_enu_m[k].head<2>();
      out.steps.push_back(st);
    }
  }
}

/// Every walking bout of the first out.size() raw points, in time order.
inline void add_steps(WalkTruth& out, const std::vector<RawWalkPoint>& raw, const ScenarioSettings::Walk& w, Rng& rng) {
  const std::size_t n = out.size();
  std::size_t i = 0;
  while (i < n) {
    if (!raw[i].walking) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && raw[j].walking) ++j;
    add_walking_bout(out, raw, i, j, w, rng);
    i = j;
  }
}

}  // namespace detail

/// Generates the walk over [0, duration_s].
inline WalkTruth simulate_walk(const ScenarioSettings& s) {
  const auto& w = s.walk;
  if (w.path.size() < 2) throw Error("simulate_walk: the path needs at least two waypoints");
  Rng rng(s.seed, 201);
  WalkTruth out;
  const double dt = out.dt_s;
  const std::size_t n = static_cast<std::size_t>(std::lround(s.duration_s / dt)) + 1;
  const std::vector<detail::RawWalkPoint> raw = detail::raw_polyline_walk(w, dt, n, rng);
  const double height = w.placement == PhonePlacement::hand ? w.phone_height_hand_m : w.phone_height_pocket_m;
  const int half = std::max(0, static_cast<int>(std::lround(w.corner_smoothing_s / dt / 2)));
  detail::fill_path_kinematics(out, detail::smoothed_path(raw, n, half), height);
  detail::fill_heading(out, w.path);
  detail::add_steps(out, raw, w, rng);
  return out;
}

/// Earth magnetic field in ENU (microtesla).
inline Eigen::Vector3d earth_field_enu(const ScenarioSettings::Imu& m) {
  const double d = m.declination_deg * kSimPi / 180.0;
  return {m.field_horizontal_ut * std::sin(d), m.field_horizontal_ut * std::cos(d), -m.field_down_ut};
}

/// Local magnetic disturbance at an ENU point: a smooth spatial pattern (8-25 m wavelengths),
/// strongest next to buildings.
inline Eigen::Vector3d field_disturbance_enu(const ScenarioSettings& s, const City& city, const Eigen::Vector3d& p) {
  Rng rng(s.seed, 301);  // fixed pattern per seed
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      const double lam = rng.uniform(8.0, 25.0), az = rng.uniform(0.0, 2 * kSimPi), ph = rng.uniform(0.0, 2 * kSimPi);
      d[c] += std::sin(2 * kSimPi / lam * (p.x() * std::sin(az) + p.y() * std::cos(az)) + ph) / std::sqrt(3.0);
    }
  }
  const double dist = city.distance_to_buildings(p);
  const double amp = s.imu.disturbance_background_ut +
                     (std::isfinite(dist) ? s.imu.disturbance_near_ut * std::exp(-dist / s.imu.disturbance_decay_m) : 0.0);
  return amp * d;
}

/// Device-to-ENU rotation (Android axes) at grid index i.
inline Eigen::Matrix3d phone_attitude(const ScenarioSettings& s, const WalkTruth& wt, std::size_t i) {
  const auto& m = s.imu;
  const double t = static_cast<double>(i) * wt.dt_s;
  const double wob = m.attitude_wobble_deg * kSimPi / 180.0 * std::sin(2 * kSimPi * 0.13 * t);
  double yaw, pitch, roll = 0.0;
  if (s.walk.placement == PhonePlacement::hand) {
    yaw = wt.heading_rad[i] + m.hand_yaw_offset_deg * kSimPi / 180.0 + wob;
    pitch = m.hand_pitch_deg * kSimPi / 180.0 + 0.5 * wob;
    roll = 0.02 * std::sin(kSimPi * wt.phase[i]);
  } else {
    yaw = wt.heading_rad[i] + m.pocket_yaw_offset_deg * kSimPi / 180.0 + 0.5 * wob;
    const double swing = wt.bounce_mps2[i] > 0 ? m.pocket_swing_deg * kSimPi / 180.0 * std::sin(kSimPi * wt.phase[i]) : 0.0;
    pitch = m.pocket_pitch_deg * kSimPi / 180.0 + swing;
  }
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

/// Specific force in ENU at grid index i (gravity + path acceleration + step dynamics).
inline Eigen::Vector3d specific_force_enu(const WalkTruth& wt, std::size_t i) {
  Eigen::Vector3d f = wt.acc_enu_mps2[i] + Eigen::Vector3d(0, 0, kGravity_mps2);
  const double A = wt.bounce_mps2[i];
  if (A > 0.0) {
    const double psi = 2 * kSimPi * (wt.phase[i] - 0.5);
    const double h = wt.heading_rad[i];
    const Eigen::Vector3d fwd(std::sin(h), std::cos(h), 0.0), lat(std::cos(h), -std::sin(h), 0.0);
    f.z() -= A * std::cos(psi);
    f += 0.8 * A * std::sin(psi) * fwd + 0.35 * A * std::sin(0.5 * psi) * lat;
  }
  return f;
}

/// Phone IMU as the sensors report it: raw (uncalibrated) accelerometer and magnetometer, with the
/// phone's bias estimates (accelerometer: none, 0; magnetometer: hard iron + an error).
struct SimulatedImu {
  pdr::ImuSeries accel_mps2;  ///< uncalibrated, bias = 0 estimate
  pdr::ImuSeries mag_ut;      ///< uncalibrated, bias = hard-iron estimate
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_hard_iron_ut = Eigen::Vector3d::Zero();
};

inline SimulatedImu simulate_imu(const ScenarioSettings& s, const WalkTruth& wt, const City& city) {
  SimulatedImu out;
  Rng rng(s.seed, 401);
  for (int k = 0; k < 3; ++k) out.accel_bias_mps2[k] = rng.normal(s.imu.accel_bias_mps2);
  for (int k = 0; k < 3; ++k) out.mag_hard_iron_ut[k] = rng.normal(s.imu.mag_hard_iron_ut);
  Eigen::Vector3d mag_est = out.mag_hard_iron_ut;
  for (int k = 0; k < 3; ++k) mag_est[k] += rng.normal(s.imu.mag_bias_estimate_error_ut);
  const double T = static_cast<double>(wt.size() - 1) * wt.dt_s;
  out.accel_mps2.origin = s.start;
  out.mag_ut.origin = s.start;
  // Sample times are whole milliseconds (multiples of the 10 ms grid when the rate divides 100 Hz).
  const double da = 1.0 / s.imu.accel_rate_hz;
  for (double t = 0.0; t <= T + 1e-9; t += da) {
    const double tq = std::round(t * 1000.0) / 1000.0;
    const std::size_t i = wt.index(tq);
    const Eigen::Matrix3d R = phone_attitude(s, wt, i);
    Eigen::Vector3d a = R.transpose() * specific_force_enu(wt, i) + out.accel_bias_mps2;
    for (int k = 0; k < 3; ++k) a[k] += rng.normal(s.imu.accel_noise_mps2);
    out.accel_mps2.push_back(tq, a, Eigen::Vector3d::Zero());
  }
  const Eigen::Vector3d b_earth = earth_field_enu(s.imu);
  const double dm = 1.0 / s.imu.mag_rate_hz;
  for (double t = 0.0; t <= T + 1e-9; t += dm) {
    const double tq = std::round(t * 1000.0) / 1000.0;
    const std::size_t i = wt.index(tq);
    const Eigen::Matrix3d R = phone_attitude(s, wt, i);
    Eigen::Vector3d m = R.transpose() * (b_earth + field_disturbance_enu(s, city, wt.pos_enu_m[i])) + out.mag_hard_iron_ut;
    for (int k = 0; k < 3; ++k) m[k] += rng.normal(s.imu.mag_noise_ut);
    out.mag_ut.push_back(tq, m, mag_est);
  }
  return out;
}

}  // namespace canyon::sim
