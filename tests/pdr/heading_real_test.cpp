// SPDX-License-Identifier: MIT
// Step headings on real recordings against independent references. Prints "[heading]" lines:
// run `build/tests/pdr/pdr_test --gtest_filter='HeadingReal*'` to reproduce the figures in docs/pdr.md.
//
// data/walk-imu-rtk: a hand-held device (accelerometer + gyroscope, no magnetometer) and an RTK
// track at 4 Hz. The reference course of a step is the direction of the RTK displacement over +-1 s
// around it (one stride: the hand's sway averages out). The device frame's north is unknown, so one
// constant offset is removed: it is estimated on one half of the walk and the spread is reported on
// the other half (both ways). The IMU-to-RTK time lag is the one that best correlates the attitude
// filter's yaw rate with the RTK course rate (both smoothed over 2 s), searched over +-10 s; it
// uses no step, no heading and no threshold of the PDR.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

using namespace canyon;

namespace {

struct RtkWalk {
  io::ImuReadResult imu;
  gnss::GpsTime imu_t0;
  std::vector<gnss::GpsTime> rtk_t;
  std::vector<Eigen::Vector3d> rtk_enu;
  double lag_s = 0.0;  ///< RTK time = IMU time + lag_s
  double walk_begin_s = 0.0, walk_end_s = 0.0;  ///< IMU-relative, where the RTK track moves
};

/// RTK course (azimuth, rad) at IMU-relative time t: displacement over +-1 s; NaN if it is < 0.5 m.
double rtk_course(const RtkWalk& w, double t_imu_s) {
  const gnss::GpsTime t = w.imu_t0 + (t_imu_s + w.lag_s);
  const auto at = [&](double dt) {
    const auto it = std::lower_bound(w.rtk_t.begin(), w.rtk_t.end(), t + dt);
    return static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - w.rtk_t.begin(), w.rtk_t.size() - 1));
  };
  const Eigen::Vector3d d = w.rtk_enu[at(1.0)] - w.rtk_enu[at(-1.0)];
  if (d.head<2>().norm() < 0.5) return NAN;
  return std::atan2(d.x(), d.y());
}

const RtkWalk& rtk_walk() {
  static const RtkWalk w = [] {
    RtkWalk w;
    const std::string dir = std::string(CANYON_DATA_DIR) + "/walk-imu-rtk/";
    w.imu = io::read_walk_imu_csv(dir + "imu_1730.csv");
    const io::PosFile pos = io::read_rtklib_pos(dir + "gnss_1730_sf.pos");
    w.imu_t0 = w.imu.log.accel_mps2.origin + w.imu.log.accel_mps2.t_s.front();
    const Eigen::Vector3d ref = pos.records.front().ecef_m;
    for (const auto& r : pos.records) {
      w.rtk_t.push_back(r.t);
      w.rtk_enu.push_back(gnss::ecef_to_enu(r.ecef_m, ref));
    }
    // The IMU clock has an arbitrary origin; the recording starts were close. Coarse: the first RTK
    // record is IMU time 0; then the lag search.
    const double base = w.rtk_t.front() - w.imu_t0;
    const pdr::PdrResult r = pdr::PdrPipeline().run(w.imu.log);
    const auto& sig = r.signals;
    const double t_imu_end = sig.t_s(sig.device_azimuth_rad.size() - 1) + (sig.origin - w.imu_t0);
    // Yaw rate of the attitude filter, 2 s differences, at 0.25 s.
    auto yaw_at = [&](double t_imu) {
      const double ti = t_imu - (sig.origin - w.imu_t0);
      const auto i = static_cast<std::size_t>(std::clamp(std::lround((ti - sig.t0_s) / sig.dt_s), 0L,
                                                          static_cast<long>(sig.device_azimuth_rad.size() - 1)));
      return sig.device_azimuth_rad[i];
    };
    double best = -2, best_lag = base;
    for (double lag = base - 10.0; lag <= base + 10.0; lag += 0.1) {
      w.lag_s = lag;
      double sab = 0, saa = 0, sbb = 0;
      for (double t = 2.0; t + 2.0 < t_imu_end; t += 0.25) {
        const double c0 = rtk_course(w, t - 1.0), c1 = rtk_course(w, t + 1.0);
        if (std::isnan(c0) || std::isnan(c1)) continue;
        const double a = std::remainder(c1 - c0, 2 * M_PI), b = std::remainder(yaw_at(t + 1.0) - yaw_at(t - 1.0), 2 * M_PI);
        sab += a * b;
        saa += a * a;
        sbb += b * b;
      }
      const double c = sab / std::sqrt(saa * sbb);
      if (c > best) {
        best = c;
        best_lag = lag;
      }
    }
    w.lag_s = best_lag;
    // Walking span: where the RTK track moves more than 0.3 m in 1 s.
    bool first = true;
    for (std::size_t i = 4; i < w.rtk_t.size(); ++i)
      if ((w.rtk_enu[i] - w.rtk_enu[i - 4]).head<2>().norm() > 0.3) {
        const double t = (w.rtk_t[i - 4] - w.imu_t0) - w.lag_s;
        if (first) w.walk_begin_s = t;
        first = false;
        w.walk_end_s = t + 1.0;
      }
    std::printf("[heading] walk-imu-rtk: lag IMU->RTK %.1f s from the yaw-rate correlation (%.2f); walking %.0f-%.0f s\n",
                w.lag_s - base, best, w.walk_begin_s, w.walk_end_s);
    return w;
  }();
  return w;
}

/// Statistics of (heading - course) with the constant offset estimated on the other half.
struct SpreadFigures {
  std::size_t steps = 0;
  double resultant = 0;        ///< mean resultant length, both halves pooled (offsets from the other half)
  double circular_std_rad = 0;  ///< sqrt(-2 ln R)
  double within_30deg = 0;     ///< fraction
  double within_sigma = 0;     ///< fraction with |error| < the step's heading_sigma_rad
  double offset_rad[2] = {0, 0};  ///< offsets of the two halves
};

SpreadFigures spread(const RtkWalk& w, const pdr::PdrTrack& track) {
  std::vector<double> d[2], sig[2];
  const double mid = 0.5 * (w.walk_begin_s + w.walk_end_s);
  for (const auto& st : track.steps()) {
    const double t = st.t - w.imu_t0;
    if (t < w.walk_begin_s + 1.0 || t > w.walk_end_s - 1.0) continue;
    const double c = rtk_course(w, t);
    if (std::isnan(c)) continue;
    const int h = t < mid ? 0 : 1;
    d[h].push_back(std::remainder(st.heading_rad - c, 2 * M_PI));
    sig[h].push_back(st.heading_sigma_rad);
  }
  SpreadFigures f;
  for (int h = 0; h < 2; ++h) {
    double sx = 0, sy = 0;
    for (double x : d[h]) {
      sx += std::sin(x);
      sy += std::cos(x);
    }
    f.offset_rad[h] = std::atan2(sx, sy);
  }
  double sx = 0, sy = 0;
  std::size_t within = 0, in_sigma = 0;
  for (int h = 0; h < 2; ++h)
    for (std::size_t k = 0; k < d[h].size(); ++k) {
      const double e = std::remainder(d[h][k] - f.offset_rad[1 - h], 2 * M_PI);
      sx += std::sin(e);
      sy += std::cos(e);
      within += std::abs(e) < M_PI / 6 ? 1 : 0;
      in_sigma += std::abs(e) < sig[h][k] ? 1 : 0;
      ++f.steps;
    }
  if (f.steps == 0) return f;
  f.resultant = std::hypot(sx, sy) / static_cast<double>(f.steps);
  f.circular_std_rad = std::sqrt(-2.0 * std::log(std::max(f.resultant, 1e-12)));
  f.within_30deg = static_cast<double>(within) / static_cast<double>(f.steps);
  f.within_sigma = static_cast<double>(in_sigma) / static_cast<double>(f.steps);
  return f;
}

SpreadFigures report(const char* name, const RtkWalk& w, const pdr::PdrPipeline::Settings& s) {
  const pdr::PdrResult r = pdr::PdrPipeline(s).run(w.imu.log);
  const SpreadFigures f = spread(w, r.track);
  std::printf("[heading] %-44s %3zu steps: resultant %.2f, circular std %4.0f deg, %3.0f%% within 30 deg, "
              "%3.0f%% within 1 sigma; half offsets %4.0f / %4.0f deg\n",
              name, f.steps, f.resultant, f.circular_std_rad * 180 / M_PI, 100 * f.within_30deg,
              100 * f.within_sigma, f.offset_rad[0] * 180 / M_PI, f.offset_rad[1] * 180 / M_PI);
  return f;
}

}  // namespace

TEST(HeadingRealWalk, GyroCsvColumnsAreDegreesPerSecond) {
  // The still end of the walk: a device at rest reads its bias only, so any unit works there; in the
  // walk a hand-held device turns at tens of deg/s. Read as deg/s the gyro's rate during the walk has
  // an RMS of ~1 rad/s; read as rad/s it would be ~57 rad/s (9 turns a second), which no hand does.
  // The yaw-rate correlation with the RTK course (printed by the lag search) is the positive check.
  const RtkWalk& w = rtk_walk();
  const auto& g = w.imu.log.gyro_radps;
  double ss = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double t = g.t_s[i] - g.t_s.front();
    if (t < w.walk_begin_s || t > w.walk_end_s) continue;
    ss += g.value[i].squaredNorm();
    ++n;
  }
  const double rms = std::sqrt(ss / static_cast<double>(n));
  std::printf("[heading] walk-imu-rtk gyro RMS while walking %.2f rad/s as read (deg/s in the file)\n", rms);
  EXPECT_GT(rms, 0.1);
  EXPECT_LT(rms, 5.0);
}

TEST(HeadingRealWalk, AttitudeYawFollowsTheRtkCourse) {
  const RtkWalk& w = rtk_walk();
  pdr::PdrPipeline::Settings pca_gravity;  // the pipeline without gyroscope, PCA headings
  pca_gravity.use_gyroscope = false;
  pca_gravity.heading.use_pca = true;
  pdr::PdrPipeline::Settings axis_gravity;  // device axis in the gravity-only frame
  axis_gravity.use_gyroscope = false;
  axis_gravity.heading.use_pca = false;
  pdr::PdrPipeline::Settings pca_att;  // attitude filter, PCA headings
  pca_att.heading.use_pca = true;
  pdr::PdrPipeline::Settings axis_att;  // attitude filter, device axis
  axis_att.heading.use_pca = false;
  axis_att.heading.learn_axis_offset = false;
  pdr::PdrPipeline::Settings learned_att;  // attitude filter, offset learned from PCA
  learned_att.heading.use_pca = false;
  learned_att.heading.learn_axis_offset = true;
  const SpreadFigures f_pca_g = report("PCA, gravity-only frame (no gyroscope)", w, pca_gravity);
  const SpreadFigures f_axis_g = report("device axis, gravity-only frame", w, axis_gravity);
  const SpreadFigures f_pca_a = report("PCA, attitude-filter frame", w, pca_att);
  const SpreadFigures f_axis_a = report("device axis + attitude yaw", w, axis_att);
  const SpreadFigures f_learn_a = report("attitude yaw + offset learned from PCA", w, learned_att);
  const SpreadFigures f_def = report("default settings", w, pdr::PdrPipeline::Settings{});
  // Nothing here was tuned on this walk: the filter's gains and the stillness thresholds come from
  // sensor physics (attitude_filter.hpp), the offset of each half is applied to the other.
  // The hand swings the device about the walking direction by ~10-20 deg within a stride, and the
  // RTK course over 2 s (~2.5 m at walking speed) follows the path's own curves; 25 deg of circular
  // spread leaves room for that and still fails if the yaw drifted by ~20 deg or a turn was lost.
  EXPECT_GT(f_axis_a.steps, 150u);
  EXPECT_GT(f_axis_a.resultant, 0.9);
  EXPECT_LT(f_axis_a.circular_std_rad, 25.0 * M_PI / 180);
  // The gyroscope is what makes it work: without it (or with per-step PCA) the headings are nearly
  // unrelated to the course.
  EXPECT_GT(f_axis_a.resultant, f_axis_g.resultant + 0.5);
  EXPECT_GT(f_axis_a.resultant, f_pca_a.resultant + 0.5);
  EXPECT_GT(f_axis_a.resultant, f_pca_g.resultant + 0.5);
  // Drift: the offsets of the two halves (~50 s apart) agree within 10 deg (residual bias 1e-3 rad/s
  // for 50 s is 3 deg: three sigma).
  EXPECT_LT(std::abs(std::remainder(f_axis_a.offset_rad[0] - f_axis_a.offset_rad[1], 2 * M_PI)), 10.0 * M_PI / 180);
  // Honest sigmas: about 68 % of the errors inside 1 sigma (55-90 % for a non-Gaussian spread of
  // ~190 steps).
  EXPECT_GT(f_axis_a.within_sigma, 0.55);
  EXPECT_LT(f_axis_a.within_sigma, 0.90);
  // The default is the measured best; learning the offset from PCA does not beat the fixed one here.
  EXPECT_NEAR(f_def.resultant, f_axis_a.resultant, 1e-12);
  EXPECT_GE(f_axis_a.resultant, f_learn_a.resultant);
}

TEST(HeadingRealWalk, HeadingSigmaGrowsWithoutAnAbsoluteFix) {
  // No magnetometer: the yaw's only reference is the start, so the step sigma grows along the walk.
  const RtkWalk& w = rtk_walk();
  const pdr::PdrResult r = pdr::PdrPipeline().run(w.imu.log);
  ASSERT_GT(r.track.steps().size(), 100u);
  EXPECT_EQ(r.track.heading_reference(), pdr::HeadingReference::device);
  EXPECT_GT(r.report.still_samples, 1000u);  // the 18 s at rest after the walk
  const auto& st = r.track.steps();
  for (std::size_t k = 1; k < st.size(); ++k) EXPECT_GE(st[k].heading_sigma_rad, st[k - 1].heading_sigma_rad - 1e-12);
  EXPECT_GT(st.back().heading_sigma_rad, st.front().heading_sigma_rad);
  std::printf("[heading] walk-imu-rtk: step heading sigma %.1f deg at the first step, %.1f deg at the last; gyro bias "
              "from %zu still samples (%.3f, %.3f, %.3f) deg/s\n",
              st.front().heading_sigma_rad * 180 / M_PI, st.back().heading_sigma_rad * 180 / M_PI,
              r.report.still_samples, r.report.gyro_bias_radps.x() * 180 / M_PI, r.report.gyro_bias_radps.y() * 180 / M_PI,
              r.report.gyro_bias_radps.z() * 180 / M_PI);
}

TEST(HeadingRealGsdc, CarFieldIsFlaggedAgainstTheWorldMagneticModel) {
  // GSDC 2021 Pixel 4 excerpt (data/gsdc-excerpts): the phone in a car, stopped at Mountain View;
  // 22 Accel/Gyro and 7 Mag records (calibrated by Android) over 50 ms. WMM2025 at the
  // ground-truth position (2020-05-14: 5 years before the model epoch, secular variation
  // extrapolated: ~0.5 % of the field, ~0.1 deg of dip) against the measured field: the dip agrees
  // within 3 deg (tilt from the accelerometer of a stopped car: ~1 deg; WMM: ~0.3 deg); the
  // strength is ~17 % too high (the car's steel), beyond the 10 % tolerance of
  // magnetic_field_weight, so these samples give no absolute yaw fix. The excerpt has too little
  // motion to compare the fused yaw with a course (the car does not move in it).
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;  // the excerpt has one corrupt Fix row
  const std::string dir = std::string(CANYON_DATA_DIR) + "/gsdc-excerpts/google_decimeter_2021/";
  const auto log = io::read_android_gnss_log(dir + "Pixel4_GnssLog.txt", opt);
  const io::TruthTrack truth = io::read_truth(dir + "Pixel4_ground_truth.csv");
  ASSERT_FALSE(truth.empty());
  ASSERT_GE(log.imu.mag_ut.size(), 5u);
  const gnss::Geodetic where{truth.points.front().lat_deg * M_PI / 180, truth.points.front().lon_deg * M_PI / 180,
                             truth.points.front().height_m};
  const pdr::GeomagneticField wmm = pdr::WorldMagneticModel::field(where, log.imu.mag_ut.time(0));
  const pdr::ExpectedField expected = pdr::ExpectedField::from_model(wmm);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& a : log.imu.accel_mps2.value) up += a;
  up.normalize();
  double worst_dip = 0, min_ratio = 1e9, max_weight = 0;
  for (std::size_t i = 0; i < log.imu.mag_ut.size(); ++i) {
    const Eigen::Vector3d b = log.imu.mag_ut.calibrated(i);
    const double dip = std::asin(-b.dot(up) / b.norm());
    worst_dip = std::max(worst_dip, std::abs(dip - expected.dip_rad));
    min_ratio = std::min(min_ratio, b.norm() / expected.total_ut);
    max_weight = std::max(max_weight, pdr::magnetic_field_weight(b, up, expected));
  }
  std::printf("[heading] GSDC Pixel 4 in a car: WMM2025 |B| %.1f uT, dip %.1f deg, declination %.1f deg; measured |B| >= "
              "%.0f%% of it, dip within %.1f deg; largest magnetometer weight %.2f\n",
              expected.total_ut, expected.dip_rad * 180 / M_PI, wmm.declination_rad * 180 / M_PI, 100 * min_ratio,
              worst_dip * 180 / M_PI, max_weight);
  EXPECT_LT(worst_dip, 3.0 * M_PI / 180);
  EXPECT_GT(min_ratio, 1.12);
  EXPECT_LT(max_weight, 0.5);
  // Through the pipeline with the position: the attitude filter (gyro present) gets no absolute
  // fix, so the headings stay device-relative; without the position the recording's own median
  // field is the reference and the yaw is magnetic.
  pdr::PdrPipeline::Settings s;
  s.position_ecef_m = gnss::geodetic_to_ecef(where);
  const auto with_model = pdr::PdrPipeline(s).run(log.imu);
  EXPECT_GT(with_model.report.attitude_filter_samples, 0u);
  EXPECT_EQ(with_model.report.heading_reference, pdr::HeadingReference::device);
  const auto own_median = pdr::PdrPipeline().run(log.imu);
  EXPECT_EQ(own_median.report.heading_reference, pdr::HeadingReference::magnetic_north);
}
