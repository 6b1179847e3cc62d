// SPDX-License-Identifier: MIT
#pragma once
/// \file replay.hpp
/// A real IMU recording with simulated GNSS along its real trajectory: the replay simulator.
/// \code
///   canyon::sim::ReplaySettings rs;
///   rs.scenario = canyon::sim::scenario_preset("dense-urban", "base.nav", 22);
///   const canyon::io::TruthTrack traj = canyon::sim::read_trajectory("gnss_1730_sf.pos");   // RTKLIB .pos or truth CSV
///   const canyon::pdr::ImuLog imu = canyon::io::read_walk_imu_csv("imu_1730.csv").log;
///   canyon::sim::ReplayResult r = canyon::sim::simulate_replay(rs, imu, traj);
///   canyon::sim::write_replay_outputs(r, "out/replay");   // gnss_log.txt, truth.csv, ground_truth.csv, ...
/// \endcode
///
/// The trajectory's shape (local East/North/Up about its first point) is moved into the preset's city:
/// its horizontal centroid goes to `anchor_en_m` (default: an open spot of the preset, replay_anchor_en_m),
/// turned by `rotation_deg` (azimuths grow by it) about the centroid, its height changes kept on top of the
/// preset's phone height above the ground. Time is the preset's: the first GNSS epoch is the preset's
/// start and is the first trajectory time that the IMU also covers; epochs follow at the preset's rate
/// over the span both cover. The GNSS measurements are those of GnssMeasurementSimulator (paper eq. (3)
/// and (6), every error term in SimSignal), at the trajectory's position (linear interpolation) and
/// velocity (difference of the positions 0.5 s either side).
///
/// The IMU samples are the recording's: values (and bias columns) unchanged, times moved onto the
/// scenario's clock with the offset `trajectory time = IMU time + imu_offset_s`. A recording on a device
/// clock (the walk-imu-rtk CSV counts milliseconds from an unknown zero) needs that offset: given, or
/// estimated. With a gyroscope, estimate_imu_offset_from_turns: the lag that maximises the correlation
/// of the device's yaw rate (gyroscope about the accelerometer's mean direction, i.e. about Up) with
/// the trajectory's course rate. A PDR heading is the device yaw, so this is the alignment at which
/// the steps' directions follow the course; and a turn is a short event, so the correlation is sharp. Without a gyroscope,
/// estimate_imu_offset: the lag that maximises the correlation of the IMU's motion energy (standard
/// deviation of |a| over 1 s) with the trajectory's speed (over 1 s). Motion energy changes little
/// from one step to the next, so its maximum is broad and may sit a second or more from the turns'
/// alignment (walk-imu-rtk: 1.2 s, tests/sim SimReplay), which on a walk that turns often points whole
/// epochs of steps off the path. Both search on a 0.1 s grid over every lag at which the
/// two series overlap by at least half the shorter one (0.1 s: 0.14 m of walking at 1.4 m/s).

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/gnss/frames.hpp>
#include <canyon/io/android_gnss_logger_writer.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/sim/simulator.hpp>

namespace canyon::sim {

/// Reads a trajectory: an RTKLIB .pos file (first non-blank character '%', or the extension .pos) or
/// any truth file io::read_truth reads (canyon truth CSV, GSDC ground truth). Points without a
/// position are dropped; the result is sorted by time. canyon::Error if fewer than two points remain.
inline io::TruthTrack read_trajectory(const std::string& path) {
  io::TruthTrack t;
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw Error(path + ": cannot open the trajectory file");
  char c = ' ';
  while (probe.get(c) && std::isspace(static_cast<unsigned char>(c))) {
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (c == '%' || ext == ".pos" || ext == ".POS") {
    const io::PosFile pos = io::read_rtklib_pos(path);
    t.format = "rtklib-pos";
    t.source = path;
    for (const io::PosRecord& r : pos.records)
      if (r.ecef_m.allFinite()) t.points.push_back(truth_point(r.t, r.ecef_m));
  } else {
    t = io::read_truth(path);
    t.points.erase(std::remove_if(t.points.begin(), t.points.end(), [](const io::TruthPoint& p) { return !p.ecef_m.allFinite(); }),
                   t.points.end());
  }
  std::stable_sort(t.points.begin(), t.points.end(), [](const io::TruthPoint& a, const io::TruthPoint& b) { return a.time < b.time; });
  if (t.points.size() < 2) throw Error(path + ": the trajectory needs at least two points with a position, it has " +
                                       std::to_string(t.points.size()));
  return t;
}

/// The time offset between an IMU recording and a trajectory: trajectory time = IMU time + offset_s.
struct ImuAlignment {
  double offset_s = 0.0;
  double correlation = NAN;   ///< of the two series the estimate correlates, at that lag (NaN when given)
  double overlap_s = 0.0;     ///< time both cover at that lag
  bool estimated = false;
  std::string method;         ///< how it was estimated (empty when given)
};

namespace detail {
/// Trajectory ECEF position at `t` (linear interpolation, clamped to the ends).
inline Eigen::Vector3d trajectory_position(const io::TruthTrack& traj, const gnss::GpsTime& t) {
  const auto& P = traj.points;
  if (!(P.front().time < t)) return P.front().ecef_m;
  if (!(t < P.back().time)) return P.back().ecef_m;
  const auto it = std::lower_bound(P.begin(), P.end(), t, [](const io::TruthPoint& p, const gnss::GpsTime& x) { return p.time < x; });
  const io::TruthPoint& b = *it;
  const io::TruthPoint& a = *(it - 1);
  const double span = b.time - a.time;
  const double w = span > 0.0 ? (t - a.time) / span : 0.0;
  return a.ecef_m + w * (b.ecef_m - a.ecef_m);
}
/// The accelerometer's first and last sample (absolute time).
inline std::pair<gnss::GpsTime, gnss::GpsTime> series_span(const pdr::ImuSeries& s) {
  const auto [lo, hi] = std::minmax_element(s.t_s.begin(), s.t_s.end());
  return {s.origin + *lo, s.origin + *hi};
}
}  // namespace detail

namespace detail {
/// A sensor series resampled on a regular grid: the mean of each component over ±half_window_s
/// about t0 + j·grid_s, j = 0..n−1 (prefix sums over the time-sorted samples; NaN where fewer than
/// three samples fall in the window). `f` maps a sample index to the quantity averaged.
template <int N, class F>
std::vector<Eigen::Matrix<double, N, 1>> windowed_means(const pdr::ImuSeries& s, double t0, double grid_s, std::size_t n,
                                                        double half_window_s, F f) {
  using V = Eigen::Matrix<double, N, 1>;
  std::vector<std::size_t> idx(s.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.t_s[a] < s.t_s[b]; });
  std::vector<double> ts(idx.size());
  std::vector<V> sum(idx.size() + 1, V::Zero());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    ts[k] = s.t_s[idx[k]];
    sum[k + 1] = sum[k] + f(idx[k]);
  }
  std::vector<V> out(n, V::Constant(NAN));
  for (std::size_t j = 0; j < n; ++j) {
    const double t = t0 + static_cast<double>(j) * grid_s;
    const auto a = static_cast<std::size_t>(std::lower_bound(ts.begin(), ts.end(), t - half_window_s) - ts.begin());
    const auto b = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t + half_window_s) - ts.begin());
    if (b >= a + 3) out[j] = (sum[b] - sum[a]) / static_cast<double>(b - a);
  }
  return out;
}

/// The lag (in grid steps: trajectory grid index = IMU grid index + lag) that maximises the Pearson
/// correlation of `imu` with `traj`, over every lag at which they overlap by at least half the shorter
/// series (NaN entries of `imu` skipped). `best_r` < −1.5 when no lag has both series varying.
struct GridLag {
  long lag = 0;
  long overlap = 0;
  double best_r = -2.0;
};
inline GridLag best_correlation_lag(const std::vector<double>& imu, const std::vector<double>& traj) {
  const long ni = static_cast<long>(imu.size()), nt = static_cast<long>(traj.size());
  const long min_overlap = std::min(ni, nt) / 2;
  GridLag best;
  for (long lag = -ni + 1; lag < nt; ++lag) {
    const long j0 = std::max(0L, -lag), j1 = std::min(ni, nt - lag);
    if (j1 - j0 < min_overlap) continue;
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    long n = 0;
    for (long j = j0; j < j1; ++j) {
      const double a = imu[static_cast<std::size_t>(j)], b = traj[static_cast<std::size_t>(j + lag)];
      if (std::isnan(a) || std::isnan(b)) continue;
      sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
      ++n;
    }
    if (n < min_overlap) continue;
    const double dn = static_cast<double>(n);
    const double va = saa - sa * sa / dn, vb = sbb - sb * sb / dn;
    if (!(va > 0.0) || !(vb > 0.0)) continue;
    const double r = (sab - sa * sb / dn) / std::sqrt(va * vb);
    if (r > best.best_r) best = {lag, n, r};
  }
  return best;
}

/// First and last sample time of `s` relative to its origin; canyon::Error naming `what` when it
/// has fewer than two samples or spans less than 10 s, or when the trajectory does.
inline std::pair<double, double> alignment_span(const pdr::ImuSeries& s, const io::TruthTrack& traj, const char* what) {
  if (s.size() < 2) throw Error(std::string("estimate_imu_offset: the ") + what + " has fewer than two samples");
  const auto [lo, hi] = std::minmax_element(s.t_s.begin(), s.t_s.end());
  const double imu_len_s = *hi - *lo, traj_len_s = traj.points.back().time - traj.points.front().time;
  if (!(imu_len_s >= 10.0) || !(traj_len_s >= 10.0))
    throw Error("estimate_imu_offset: the IMU recording (" + std::to_string(imu_len_s) + " s) and the trajectory (" +
                std::to_string(traj_len_s) + " s) must both be at least 10 s long to align them; give the offset");
  return {*lo, *hi};
}

/// The ImuAlignment of a grid lag: IMU grid time t0 + j·grid (on `origin`) ↔ trajectory grid time
/// traj_t0 + (j + lag)·grid.
inline ImuAlignment alignment_of(const GridLag& g, const gnss::GpsTime& origin, double t0, const io::TruthTrack& traj,
                                 double grid_s, const char* method) {
  ImuAlignment al;
  al.estimated = true;
  al.correlation = g.best_r;
  al.overlap_s = static_cast<double>(g.overlap) * grid_s;
  al.offset_s = (traj.points.front().time - (origin + t0)) + static_cast<double>(g.lag) * grid_s;
  al.method = method;
  return al;
}
}  // namespace detail

/// Estimates the offset of `accel` (any clock) against `traj` (GPS time) from motion energy against
/// speed (file comment). canyon::Error if the recording or the trajectory is shorter than 10 s or
/// the series is flat.
inline ImuAlignment estimate_imu_offset(const pdr::ImuSeries& accel, const io::TruthTrack& traj) {
  constexpr double kGrid_s = 0.1, kHalfWindow_s = 0.5;
  const auto [t0, t1] = detail::alignment_span(accel, traj, "accelerometer");
  const double traj_len_s = traj.points.back().time - traj.points.front().time;
  const std::size_t ni = static_cast<std::size_t>((t1 - t0) / kGrid_s) + 1, nt = static_cast<std::size_t>(traj_len_s / kGrid_s) + 1;
  // Motion energy: std of |a| over ±0.5 s, from the means of |a| and |a|².
  const auto m = detail::windowed_means<2>(accel, t0, kGrid_s, ni, kHalfWindow_s, [&](std::size_t i) {
    const double a = accel.calibrated(i).norm();
    return Eigen::Vector2d(a, a * a);
  });
  std::vector<double> energy(ni, NAN), speed(nt, NAN);
  for (std::size_t j = 0; j < ni; ++j)
    if (m[j].allFinite()) energy[j] = std::sqrt(std::max(0.0, m[j].y() - m[j].x() * m[j].x()));
  const gnss::GpsTime tr0 = traj.points.front().time;
  for (std::size_t k = 0; k < nt; ++k) {
    const gnss::GpsTime t = tr0 + static_cast<double>(k) * kGrid_s;
    speed[k] = (detail::trajectory_position(traj, t + kHalfWindow_s) - detail::trajectory_position(traj, t - kHalfWindow_s)).norm() /
               (2.0 * kHalfWindow_s);
  }
  const detail::GridLag g = detail::best_correlation_lag(energy, speed);
  if (g.best_r < -1.5)
    throw Error("estimate_imu_offset: no lag with both the IMU's motion and the trajectory's speed varying (a recording "
                "without motion, or a trajectory standing still); give the offset");
  return detail::alignment_of(g, accel.origin, t0, traj, kGrid_s, "motion energy vs speed");
}

/// Estimates the offset of a recording with a gyroscope against `traj` from the turns (file
/// comment): the lag that maximises the correlation of the device's yaw rate, −ω̄·ā/|ā| (the
/// gyroscope's mean over ±0.5 s projected on the accelerometer's mean over ±1 s, i.e. on Up; minus:
/// a heading grows clockwise), with the trajectory's course rate (the change of the course of the
/// ±0.5 s displacement over 0.1 s, 0 where the trajectory moves slower than 0.3 m/s), both on a 0.1 s
/// grid. Turning is what PDR headings are made of, and a turn is a short event: the correlation peaks
/// within a few tenths of a second where motion energy, which changes little between steps, gives a
/// broad maximum. canyon::Error if a series is shorter than 10 s or no lag has both rates varying.
inline ImuAlignment estimate_imu_offset_from_turns(const pdr::ImuSeries& accel, const pdr::ImuSeries& gyro,
                                                   const io::TruthTrack& traj) {
  constexpr double kGrid_s = 0.1, kHalfWindow_s = 0.5, kGravityHalfWindow_s = 1.0, kMinSpeed_mps = 0.3;
  detail::alignment_span(accel, traj, "accelerometer");
  const auto [t0, t1] = detail::alignment_span(gyro, traj, "gyroscope");
  const double traj_len_s = traj.points.back().time - traj.points.front().time;
  const std::size_t ni = static_cast<std::size_t>((t1 - t0) / kGrid_s) + 1, nt = static_cast<std::size_t>(traj_len_s / kGrid_s) + 1;
  // Both series on the gyroscope's grid (times relative to the gyroscope's origin).
  const double shift = accel.origin - gyro.origin;
  pdr::ImuSeries a = accel;
  for (double& t : a.t_s) t += shift;
  const auto up = detail::windowed_means<3>(a, t0, kGrid_s, ni, kGravityHalfWindow_s, [&](std::size_t i) { return a.calibrated(i); });
  const auto w = detail::windowed_means<3>(gyro, t0, kGrid_s, ni, kHalfWindow_s, [&](std::size_t i) { return gyro.calibrated(i); });
  std::vector<double> yaw_rate(ni, NAN), course_rate(nt, 0.0);
  for (std::size_t j = 0; j < ni; ++j)
    if (up[j].allFinite() && w[j].allFinite() && up[j].norm() > 0.0) yaw_rate[j] = -w[j].dot(up[j].normalized());
  const gnss::GpsTime tr0 = traj.points.front().time;
  auto displacement = [&](const gnss::GpsTime& t) {
    return Eigen::Vector3d(detail::trajectory_position(traj, t + kHalfWindow_s) - detail::trajectory_position(traj, t - kHalfWindow_s));
  };
  const Eigen::Vector3d ref = traj.points.front().ecef_m;
  const gnss::Geodetic g0 = gnss::ecef_to_geodetic(ref);
  const Eigen::Matrix3d r_enu = gnss::ecef_to_enu_rotation(g0.lat_rad, g0.lon_rad);
  for (std::size_t k = 0; k < nt; ++k) {
    const gnss::GpsTime t = tr0 + static_cast<double>(k) * kGrid_s;
    const Eigen::Vector3d d0 = r_enu * displacement(t - 0.5 * kGrid_s), d1 = r_enu * displacement(t + 0.5 * kGrid_s);
    const double v_min = kMinSpeed_mps * 2.0 * kHalfWindow_s;
    if (d0.head<2>().norm() < v_min || d1.head<2>().norm() < v_min) continue;
    const double dc = std::remainder(std::atan2(d1.x(), d1.y()) - std::atan2(d0.x(), d0.y()), 2.0 * gnss::kPi);
    course_rate[k] = dc / kGrid_s;
  }
  const detail::GridLag g = detail::best_correlation_lag(yaw_rate, course_rate);
  if (g.best_r < -1.5)
    throw Error("estimate_imu_offset_from_turns: no lag with both the device's yaw rate and the trajectory's course rate "
                "varying (a walk without turns); give the offset");
  return detail::alignment_of(g, gyro.origin, t0, traj, kGrid_s, "yaw rate vs course rate");
}

/// What a replay takes besides the recording and the trajectory.
struct ReplaySettings {
  /// City, site, start time, GNSS settings, seed and navigation file: a scenario_preset().
  ScenarioSettings scenario;
  /// trajectory time = IMU time + this; estimated when absent (estimate_imu_offset_from_turns with a
  /// gyroscope, else estimate_imu_offset).
  std::optional<double> imu_offset_s;
  /// The trajectory is turned by this about its centroid (azimuths grow by it), then its centroid is
  /// put at `anchor_en_m` (city ENU; default replay_anchor_en_m of the preset).
  double rotation_deg = 0.0;
  std::optional<Eigen::Vector2d> anchor_en_m;
};

/// An open spot of each preset's city for a walk of ~20 m across: campus and open-sky 2 m south of the
/// southern leg of the loop, in the middle of the 21 m passage (north 39-60 m south of the origin)
/// between the central block and a gap in the south row; dense-urban the middle of the street; a
/// building file: the origin.
inline Eigen::Vector2d replay_anchor_en_m(const ScenarioSettings& s) {
  if (s.city.preset == "campus" || s.city.preset == "open-sky") return {0.0, -52.0};
  return {0.0, 0.0};
}

struct ReplayResult {
  /// Settings (duration = the replayed span), city, epochs (position = the placed trajectory), clocks.
  SimulationResult sim;
  /// The recording's samples, values unchanged, on the scenario's clock (origin = scenario start).
  pdr::ImuLog imu;
  ImuAlignment alignment;
  gnss::GpsTime trajectory_start;  ///< trajectory time of the first GNSS epoch
  double rotation_deg = 0.0;
  Eigen::Vector2d anchor_en_m = Eigen::Vector2d::Zero();
  double path_length_m = 0.0;      ///< horizontal, over the epochs (1 s apart at 1 Hz)
  std::string imu_name, trajectory_name;  ///< file names for scenario.txt
};

/// Runs the replay (see the file comment). canyon::Error for an empty recording, a trajectory of fewer
/// than two points, or a recording and trajectory that do not overlap (the spans and the offset named).
inline ReplayResult simulate_replay(const ReplaySettings& rs, const pdr::ImuLog& imu, const io::TruthTrack& traj) {
  const ScenarioSettings& s0 = rs.scenario;
  if (s0.nav_path.empty()) throw Error("simulate_replay: settings.nav_path is empty (a RINEX navigation file is required)");
  if (!(s0.gnss.rate_hz > 0.0) || !std::isfinite(s0.gnss.rate_hz)) throw Error("simulate_replay: the GNSS rate must be positive");
  if (imu.accel_mps2.size() < 2) throw Error("simulate_replay: the IMU recording has fewer than two accelerometer samples");
  if (traj.points.size() < 2 || !traj.is_sorted()) throw Error("simulate_replay: the trajectory needs two or more points in time order");
  if (!std::isfinite(rs.rotation_deg)) throw Error("simulate_replay: the rotation is not a finite number of degrees");
  ReplayResult out;
  if (rs.imu_offset_s) out.alignment = ImuAlignment{*rs.imu_offset_s, NAN, 0.0, false, {}};
  else if (imu.gyro_radps.size() >= 2) out.alignment = estimate_imu_offset_from_turns(imu.accel_mps2, imu.gyro_radps, traj);
  else out.alignment = estimate_imu_offset(imu.accel_mps2, traj);
  if (!std::isfinite(out.alignment.offset_s)) throw Error("simulate_replay: the IMU offset is not a finite number of seconds");
  const auto [imu_a, imu_b] = detail::series_span(imu.accel_mps2);
  const gnss::GpsTime a = imu_a + out.alignment.offset_s, b = imu_b + out.alignment.offset_s;
  const gnss::GpsTime t_first = std::max(a, traj.points.front().time), t_last = std::min(b, traj.points.back().time);
  if (!(t_last - t_first >= 1.0 / s0.gnss.rate_hz))
    throw Error("simulate_replay: with the IMU offset " + std::to_string(out.alignment.offset_s) + " s the IMU recording (" +
                a.to_string(gnss::TimeScale::GPST, 1) + " to " + b.to_string(gnss::TimeScale::GPST, 1) +
                " on the trajectory's clock) and the trajectory (" + traj.points.front().time.to_string(gnss::TimeScale::GPST, 1) +
                " to " + traj.points.back().time.to_string(gnss::TimeScale::GPST, 1) + ") share less than one GNSS epoch interval");
  const long n = static_cast<long>(std::floor((t_last - t_first) * s0.gnss.rate_hz + 1e-9)) + 1;
  const double dt = 1.0 / s0.gnss.rate_hz;

  SimulationResult& r = out.sim;
  r.settings = s0;
  r.settings.duration_s = static_cast<double>(n - 1) * dt;
  r.settings.output.steps_csv = false;  // no simulated steps: the recording has the real ones
  r.nav_file_name = std::filesystem::path(s0.nav_path).filename().string();
  out.trajectory_start = t_first;

  // Placement: local ENU about the first trajectory point -> city ENU.
  const Eigen::Vector3d ref = traj.points.front().ecef_m;
  auto local = [&](const gnss::GpsTime& t) { return gnss::ecef_to_enu(detail::trajectory_position(traj, t), ref); };
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (long k = 0; k < n; ++k) centroid += local(t_first + static_cast<double>(k) * dt).head<2>();
  centroid /= static_cast<double>(n);
  const double up0 = local(t_first).z();
  out.rotation_deg = rs.rotation_deg;
  out.anchor_en_m = rs.anchor_en_m ? *rs.anchor_en_m : replay_anchor_en_m(s0);
  const double rot = rs.rotation_deg * gnss::kDegToRad;
  Eigen::Matrix2d R;  // azimuth (clockwise from north) grows by rot: a clockwise turn seen from above
  R << std::cos(rot), std::sin(rot), -std::sin(rot), std::cos(rot);
  const double phone_h = s0.walk.placement == PhonePlacement::hand ? s0.walk.phone_height_hand_m : s0.walk.phone_height_pocket_m;
  auto placed = [&](const gnss::GpsTime& t) {
    const Eigen::Vector3d l = local(t);
    Eigen::Vector3d p;
    p.head<2>() = out.anchor_en_m + R * (l.head<2>() - centroid);
    p.z() = phone_h + (l.z() - up0);
    return p;
  };

  const io::RinexNavData nav = io::read_rinex_nav(s0.nav_path);
  r.city = make_city(r.settings);
  GnssMeasurementSimulator gsim(r.settings, nav.ephemerides, nav.header.gps_iono, r.city);
  r.origin_ecef_m = gsim.origin_ecef();
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (long k = 0; k < n; ++k) {
    const double t_rel = static_cast<double>(k) * dt;
    const gnss::GpsTime tt = t_first + t_rel;
    const Eigen::Vector3d p = placed(tt);
    // Velocity: positions 0.5 s either side (one-sided at the ends of the trajectory).
    const gnss::GpsTime lo = std::max(tt - 0.5, traj.points.front().time), hi = std::min(tt + 0.5, traj.points.back().time);
    const Eigen::Vector3d v = hi - lo > 0.0 ? Eigen::Vector3d((placed(hi) - placed(lo)) / (hi - lo)) : Eigen::Vector3d::Zero();
    r.epochs.push_back(gsim.epoch(s0.start + t_rel, p, v, k == 0 ? 0.0 : dt));
    if (k > 0) out.path_length_m += (p - prev).head<2>().norm();
    prev = p;
  }
  r.walk.walked_distance_m = out.path_length_m;
  if (r.signal_count() == 0)
    throw Error("simulate_replay: no satellite signal in any of the " + std::to_string(n) + " epochs (" +
                s0.start.to_string(gnss::TimeScale::GPST, 0) + " on): the navigation data (" + s0.nav_path + ": " +
                ephemeris_span(nav.ephemerides) + ") do not cover the scenario time, or every satellite is blocked");
  r.first_time_nanos = 12345000000000;  // as simulate(): ~3.4 h after boot
  r.start_elapsed_nanos = 12340000000000;

  // The recording on the scenario clock: scenario time = start + (IMU time + offset - t_first).
  auto move = [&](const pdr::ImuSeries& in) {
    pdr::ImuSeries o = in;
    o.origin = s0.start;
    const double shift = (in.origin + out.alignment.offset_s) - t_first;
    for (double& t : o.t_s) t += shift;
    return o;
  };
  out.imu.accel_mps2 = move(imu.accel_mps2);
  out.imu.gyro_radps = move(imu.gyro_radps);
  out.imu.mag_ut = move(imu.mag_ut);
  return out;
}

/// The GnssLogger log of a replay: Raw rows of the simulated epochs and the recording's sensor rows
/// (Accel / Gyro / Mag, or UncalAccel / UncalGyro / UncalMag with their bias for uncalibrated series),
/// in time order; each series' rows in the recording's order.
inline void write_replay_android_log(const ReplayResult& rr, const std::string& path) {
  const SimulationResult& r = rr.sim;
  io::AndroidGnssLogWriter w(path);
  const gnss::GpsTime& start = r.settings.start;
  const std::int64_t start_unix_ns =
      start.to_unix_ms() * 1000000 + static_cast<std::int64_t>(std::llround(std::fmod(start.frac_s(), 1e-3) * 1e9));
  struct Stream {
    const pdr::ImuSeries* s;
    const char* cal;
    const char* uncal;
    std::size_t i = 0;
  };
  Stream st[3] = {{&rr.imu.accel_mps2, "Accel", "UncalAccel"}, {&rr.imu.gyro_radps, "Gyro", "UncalGyro"},
                  {&rr.imu.mag_ut, "Mag", "UncalMag"}};
  auto flush_until = [&](double t_rel) {
    while (true) {
      Stream* next = nullptr;
      for (Stream& x : st)
        if (x.i < x.s->size() && x.s->t_s[x.i] <= t_rel && (!next || x.s->t_s[x.i] < next->s->t_s[next->i])) next = &x;
      if (!next) break;
      const pdr::ImuSeries& s = *next->s;
      const std::int64_t d = static_cast<std::int64_t>(std::llround(s.t_s[next->i] * 1e9));
      const bool uncal = s.uncalibrated && s.bias.size() == s.value.size();
      w.write_sensor(uncal ? next->uncal : next->cal, start_unix_ns + d, r.start_elapsed_nanos + d, s.value[next->i],
                     uncal ? &s.bias[next->i] : nullptr);
      ++next->i;
    }
  };
  for (const SimEpoch& e : r.epochs) {
    flush_until(e.time - start);
    w.write_raw(detail::android_raw_epoch(r, e));
  }
  flush_until(1e300);
  w.close();
}

/// The files write_replay_outputs() writes (names inside the output directory).
inline std::vector<std::string> replay_output_file_names(const ScenarioSettings& s) {
  ScenarioSettings t = s;
  t.output.steps_csv = false;
  return output_file_names(t);
}

/// Writes gnss_log.txt (write_replay_android_log), truth.csv, ground_truth.csv, signals.csv (when the
/// settings ask), buildings.txt, observations.rnx (when asked) and scenario.txt (the replay's inputs,
/// offset, placement) into `dir`, each complete or not at all.
inline void write_replay_outputs(const ReplayResult& rr, const std::string& dir) {
  std::ostringstream o;
  o.precision(10);
  char offset[48];
  std::snprintf(offset, sizeof offset, "%.3f", rr.alignment.offset_s);
  o << "replay_imu " << rr.imu_name << "\nimu_offset_s " << offset << " ("
    << (rr.alignment.estimated ? "estimated" : "given");
  if (rr.alignment.estimated) o << " from " << rr.alignment.method << ", correlation " << rr.alignment.correlation << " over " << rr.alignment.overlap_s << " s";
  o << ")\ntrajectory " << rr.trajectory_name << "\ntrajectory_start " << rr.trajectory_start.to_string(gnss::TimeScale::GPST, 3)
    << "\nrotation_deg " << rr.rotation_deg << "\nanchor_en_m " << rr.anchor_en_m.x() << " " << rr.anchor_en_m.y()
    << "\naccel_samples " << rr.imu.accel_mps2.size() << "\ngyro_samples " << rr.imu.gyro_radps.size() << "\nmag_samples "
    << rr.imu.mag_ut.size() << "\npath_length_m " << rr.path_length_m << "\n";
  write_outputs_with_log(rr.sim, dir, [&](const std::string& p) { write_replay_android_log(rr, p); }, o.str());
}

}  // namespace canyon::sim
