// SPDX-License-Identifier: MIT
// The PDR on a real walk: data/walk-imu-rtk (hand-held device, accelerometer ~166 Hz in g, no
// magnetometer; RTKLIB RTK track at 4 Hz as truth). Prints the figures recorded in
// docs/results.md ("[walk]" lines): run `build/tests/pdr/pdr_test --gtest_filter='Walk.*'` to reproduce.
//
// How the references are obtained (nothing here is tuned to them):
// * Time alignment: the IMU clock is the device's own (ms, arbitrary origin). The lag between IMU
//   and RTK time is the one maximising the correlation of the PDR speed (step lengths per 1 s) with
//   the RTK speed (position differences per 1 s), searched over +-30 s in 0.1 s steps.
// * Walking span: from the first to the last second in which the RTK track moves > 0.3 m.
// * Reference step count: walking span / step period, the step period being the median over 8 s
//   windows (hop 4 s) inside the span of the lag of the autocorrelation peak of a_V between 0.35 and
//   0.8 s (windows with a peak correlation below 0.2 ignored). This uses no threshold of the step
//   detector. Its uncertainty: +-0.5 s at each end of the span (+-2 steps) and the period's
//   resolution (+-0.005 s of ~0.5 s, +-1%): about +-4 steps.
// * Reference distance: horizontal RTK path length over the walking span, one point per second
//   (one stride: the hand's side-to-side sway within a stride is not walked distance); the 0.5 s and
//   2 s decimations are printed to show the spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include <canyon/io/imu_csv.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

using namespace canyon;

namespace {

struct Walk {
  io::ImuReadResult imu;
  io::PosFile pos;
  pdr::PdrResult pdr;
  gnss::GpsTime imu_t0, rtk_t0;
  double lag_s = 0.0;  ///< rtk_rel = imu_rel + lag_s
  double walk_begin_s = 0, walk_end_s = 0;  ///< RTK-relative
  std::vector<double> rtk_rel;               ///< per record
  std::vector<Eigen::Vector3d> rtk_enu;      ///< per record, about the first record
};

double rtk_rel_of_step(const Walk& w, const gnss::GpsTime& t) { return (t - w.imu_t0) + w.lag_s; }

/// Horizontal RTK path length between RTK-relative times a and b, one point every `every_s`.
double rtk_length(const Walk& w, double a, double b, double every_s) {
  double len = 0, last = -1e9;
  Eigen::Vector3d prev;
  bool have = false;
  for (std::size_t i = 0; i < w.rtk_rel.size(); ++i) {
    const double t = w.rtk_rel[i];
    if (t < a - 1e-9 || t > b + 1e-9) continue;
    if (have && t - last < every_s - 1e-9) continue;
    if (have) len += (w.rtk_enu[i] - prev).head<2>().norm();
    prev = w.rtk_enu[i];
    last = t;
    have = true;
  }
  return len;
}

const Walk& walk() {
  static const Walk w = [] {
    Walk w;
    const std::string dir = std::string(CANYON_DATA_DIR) + "/walk-imu-rtk/";
    w.imu = io::read_walk_imu_csv(dir + "imu_1730.csv");
    w.pos = io::read_rtklib_pos(dir + "gnss_1730_sf.pos");
    w.pdr = pdr::PdrPipeline().run(w.imu.log);
    w.imu_t0 = w.imu.log.accel_mps2.origin + w.imu.log.accel_mps2.t_s.front();
    w.rtk_t0 = w.pos.records.front().t;
    const Eigen::Vector3d ref = w.pos.records.front().ecef_m;
    for (const auto& r : w.pos.records) {
      w.rtk_rel.push_back(r.t - w.rtk_t0);
      w.rtk_enu.push_back(gnss::ecef_to_enu(r.ecef_m, ref));
    }
    // RTK speed per 1 s bin (4 records), PDR speed per 1 s bin.
    const int nb = static_cast<int>(w.rtk_rel.back()) + 1;
    std::vector<double> v_rtk(nb, 0.0);
    for (std::size_t i = 4; i < w.rtk_rel.size(); i += 4)
      v_rtk[static_cast<int>(w.rtk_rel[i - 4])] = (w.rtk_enu[i] - w.rtk_enu[i - 4]).head<2>().norm();
    auto corr_at = [&](double lag) {
      std::vector<double> v_pdr(nb, 0.0);
      for (const auto& st : w.pdr.track.steps()) {
        const int b = static_cast<int>(std::floor((st.t - w.imu_t0) + lag));
        if (b >= 0 && b < nb) v_pdr[b] += st.length_m;
      }
      const double ma = std::accumulate(v_rtk.begin(), v_rtk.end(), 0.0) / nb;
      const double mb = std::accumulate(v_pdr.begin(), v_pdr.end(), 0.0) / nb;
      double sab = 0, saa = 0, sbb = 0;
      for (int i = 0; i < nb; ++i) {
        sab += (v_rtk[i] - ma) * (v_pdr[i] - mb);
        saa += (v_rtk[i] - ma) * (v_rtk[i] - ma);
        sbb += (v_pdr[i] - mb) * (v_pdr[i] - mb);
      }
      return sab / std::sqrt(saa * sbb);
    };
    double best = -2;
    for (double lag = -30; lag <= 30; lag += 0.1) {
      const double c = corr_at(lag);
      if (c > best) {
        best = c;
        w.lag_s = lag;
      }
    }
    std::printf("[walk] time lag IMU->RTK %.1f s (speed correlation %.2f)\n", w.lag_s, best);
    int first = -1, last = -1;
    for (int i = 0; i < nb; ++i)
      if (v_rtk[i] > 0.3) {
        if (first < 0) first = i;
        last = i;
      }
    w.walk_begin_s = first;
    w.walk_end_s = last + 1;
    return w;
  }();
  return w;
}

/// Median autocorrelation step period of a_V inside the walking span (see the file comment).
double reference_step_period_s(const Walk& w) {
  const auto& sig = w.pdr.signals;
  const auto& v = sig.vertical_mps2;
  const double dt = sig.dt_s;
  const std::size_t win = static_cast<std::size_t>(8.0 / dt), hop = win / 2;
  std::vector<double> periods;
  for (std::size_t s = 0; s + win <= v.size(); s += hop) {
    const double t_mid_rtk = (sig.origin + sig.t_s(s + win / 2) - w.imu_t0) + w.lag_s;
    if (t_mid_rtk - 4.0 < w.walk_begin_s || t_mid_rtk + 4.0 > w.walk_end_s) continue;
    double m = 0;
    for (std::size_t i = s; i < s + win; ++i) m += v[i];
    m /= static_cast<double>(win);
    double best_r = -1, best_lag = 0;
    std::vector<double> rs;
    for (std::size_t lag = static_cast<std::size_t>(0.35 / dt); lag <= static_cast<std::size_t>(0.8 / dt); ++lag) {
      double a = 0, b = 0, c = 0;
      for (std::size_t i = s; i + lag < s + win; ++i) {
        a += (v[i] - m) * (v[i + lag] - m);
        b += (v[i] - m) * (v[i] - m);
        c += (v[i + lag] - m) * (v[i + lag] - m);
      }
      const double r = a / std::sqrt(b * c);
      if (r > best_r) {
        best_r = r;
        best_lag = static_cast<double>(lag) * dt;
      }
    }
    if (best_r >= 0.2) periods.push_back(best_lag);
  }
  EXPECT_GE(periods.size(), 10u);
  std::sort(periods.begin(), periods.end());
  return periods[periods.size() / 2];
}

/// The walk through the paper's PCA headings in the gravity-only frame (no gyroscope): what the two
/// PCA tests below measure (the default headings are measured in heading_real_test.cpp).
const pdr::PdrTrack& gravity_frame_pca_track(const Walk& w) {
  static const pdr::PdrTrack t = [&] {
    pdr::PdrPipeline::Settings s;
    s.use_gyroscope = false;
    s.heading.use_pca = true;
    return pdr::PdrPipeline(s).run(w.imu.log).track;
  }();
  return t;
}

}  // namespace

TEST(Walk, InputIsReadAndCounted) {
  const Walk& w = walk();
  EXPECT_EQ(w.imu.counts.truncated_rows, 2u);
  EXPECT_EQ(w.pdr.report.accel.gaps, 0u);
  EXPECT_NEAR(w.pdr.report.accel.median_rate_hz, 166.7, 1.0);
  EXPECT_EQ(w.pdr.track.heading_reference(), pdr::HeadingReference::device);  // no magnetometer
  std::printf("[walk] imu rows %zu, truncated %zu, kept %zu, duplicates %zu, out of order %zu, saturated %zu, gaps %zu, "
              "median rate %.1f Hz\n",
              w.imu.counts.rows, w.imu.counts.truncated_rows, w.pdr.report.accel.kept, w.pdr.report.accel.duplicates,
              w.pdr.report.accel.out_of_order, w.pdr.report.accel.saturated, w.pdr.report.accel.gaps,
              w.pdr.report.accel.median_rate_hz);
  // The lag must put the walk inside the IMU record (IMU and RTK were started together: |lag| < 10 s).
  EXPECT_LT(std::abs(w.lag_s), 10.0);
}

TEST(Walk, StepCountMatchesTheCadenceReference) {
  const Walk& w = walk();
  const double period = reference_step_period_s(w);
  const double span = w.walk_end_s - w.walk_begin_s;
  const double n_ref = span / period;
  std::size_t in_span = 0, outside = 0, after_end = 0;
  for (const auto& st : w.pdr.track.steps()) {
    const double t = rtk_rel_of_step(w, st.t);
    if (t >= w.walk_begin_s && t <= w.walk_end_s) ++in_span;
    else ++outside;
    if (t > w.walk_end_s + 2.0) ++after_end;
  }
  std::size_t before_begin = 0;
  for (const auto& st : w.pdr.track.steps()) before_begin += rtk_rel_of_step(w, st.t) < w.walk_begin_s - 2.0 ? 1 : 0;
  const double err = (static_cast<double>(in_span) - n_ref) / n_ref;
  std::printf("[walk] walking span %.0f-%.0f s (%.0f s), reference step period %.3f s -> %.1f steps (+-4)\n",
              w.walk_begin_s, w.walk_end_s, span, period, n_ref);
  std::printf("[walk] detected %zu steps in the span (%+.1f%%), %zu outside it (%zu after the walk ended)\n", in_span,
              100.0 * err, outside, after_end);
  // Step timing: intervals of consecutive steps against the reference period.
  std::vector<double> iv;
  for (std::size_t k = 1; k < w.pdr.track.steps().size(); ++k) {
    const auto& st = w.pdr.track.steps()[k];
    if (st.t_begin == w.pdr.track.steps()[k - 1].t) iv.push_back(st.t - st.t_begin);
  }
  std::sort(iv.begin(), iv.end());
  std::printf("[walk] step intervals: 10%% %.2f s, median %.2f s, 90%% %.2f s (reference period %.3f s)\n",
              iv[iv.size() / 10], iv[iv.size() / 2], iv[iv.size() * 9 / 10], period);
  std::printf("[walk] %zu steps more than 2 s before the walk began, %zu suppressed candidates in all\n", before_begin,
              w.pdr.suppressed_steps.size());
  // A hand-held device's a_V is weak and irregular (dips 0.4-1.3 m/s^2, no clean pattern, a weak
  // autocorrelation): a miss rate below 10% is what the detector achieves on it.
  EXPECT_LT(std::abs(err), 0.10);
  // The device is held still before and after the walk (RTK: no motion for 12 s and 18 s; 2 s of
  // margin for the RTK's 1 s speed bins and the lag): no steps there.
  EXPECT_EQ(after_end, 0u);
  EXPECT_EQ(before_begin, 0u);
}

TEST(Walk, ThresholdSensitivity) {
  // Steps in the walking span for other choices of the detector's adaptive fraction, the paper's
  // fixed 7.5 m/s^2 rule and a detection smoothing (printed for docs/results.md).
  const Walk& w = walk();
  auto count = [&](const pdr::PdrPipeline::Settings& s) {
    const auto r = pdr::PdrPipeline(s).run(w.imu.log);
    std::size_t n = 0;
    for (const auto& st : r.track.steps()) {
      const double t = rtk_rel_of_step(w, st.t);
      n += (t >= w.walk_begin_s && t <= w.walk_end_s) ? 1 : 0;
    }
    return n;
  };
  for (double f : {0.2, 0.35, 0.5, 0.7}) {
    pdr::PdrPipeline::Settings s;
    s.steps.adaptive_fraction = f;
    std::printf("[walk] adaptive fraction %.2f: %zu steps in the span\n", f, count(s));
  }
  pdr::PdrPipeline::Settings paper;
  paper.steps.adaptive = false;
  const std::size_t n_paper = count(paper);
  std::printf("[walk] paper's fixed rule (a_V < 7.5 m/s^2): %zu steps in the span\n", n_paper);
  EXPECT_LT(n_paper, 20u);  // the hand-held a_V hardly ever dips below 7.5 m/s^2
  pdr::PdrPipeline::Settings sm;
  sm.steps.smoothing_s = 0.2;
  std::printf("[walk] with 0.2 s detection smoothing: %zu steps in the span\n", count(sm));
}

TEST(Walk, DistanceAgainstTheRtkTrack) {
  const Walk& w = walk();
  const double a = w.walk_begin_s, b = w.walk_end_s, mid = 0.5 * (a + b);
  const double d1 = rtk_length(w, a, b, 1.0), d05 = rtk_length(w, a, b, 0.5), d2 = rtk_length(w, a, b, 2.0);
  std::printf("[walk] RTK path length %.1f m (1 s points; 0.5 s: %.1f m, 2 s: %.1f m)\n", d1, d05, d2);
  // PDR feature sums per half (steps assigned by their event time).
  double f_a = 0, f_b = 0, l_all = 0;
  for (const auto& st : w.pdr.track.steps()) {
    const double t = rtk_rel_of_step(w, st.t);
    if (t < a || t > b) continue;
    (t < mid ? f_a : f_b) += st.feature;
    l_all += st.length_m;
  }
  const double err_uncal = (l_all - d1) / d1;
  const double k_default = pdr::WeinbergStrideLength::Settings{}.k;
  const double f_all = f_a + f_b;
  std::printf("[walk] PDR distance with the default K = %.3f: %.1f m (%+.1f%%); with the paper's 0.713 read for m/s^2: "
              "%.1f m (%+.1f%%); read for g (%.3f in m/s^2): %.1f m (%+.1f%%)\n",
              k_default, l_all, 100 * err_uncal, pdr::WeinbergStrideLength::kPaperK * f_all,
              100 * (pdr::WeinbergStrideLength::kPaperK * f_all - d1) / d1, pdr::WeinbergStrideLength::kPaperKgReading,
              pdr::WeinbergStrideLength::kPaperKgReading * f_all,
              100 * (pdr::WeinbergStrideLength::kPaperKgReading * f_all - d1) / d1);
  const double rtk_a = rtk_length(w, a, mid, 1.0), rtk_b = rtk_length(w, mid, b, 1.0);
  const double k_a = pdr::WeinbergStrideLength::calibrate({f_a}, rtk_a);
  const double k_b = pdr::WeinbergStrideLength::calibrate({f_b}, rtk_b);
  const double err_b = (k_a * f_b - rtk_b) / rtk_b, err_a = (k_b * f_a - rtk_a) / rtk_a;
  std::printf("[walk] 2-fold K calibration: K(first half) = %.3f -> second half %.1f m vs %.1f m (%+.1f%%); "
              "K(second half) = %.3f -> first half %.1f m vs %.1f m (%+.1f%%)\n",
              k_a, k_a * f_b, rtk_b, 100 * err_b, k_b, k_b * f_a, rtk_a, 100 * err_a);
  // Weinberg's K is per person and carrying mode, and it is not even constant within one walk:
  // the two halves of this one give K 7% apart. With K from the other half the distance must be
  // within 10% (the RTK length itself is uncertain by ~3%, see the decimations).
  EXPECT_LT(std::abs(err_a), 0.10);
  EXPECT_LT(std::abs(err_b), 0.10);
  // The default K was chosen on the first half (stride_length.hpp): on the second half, and on the
  // whole walk, it must give the distance within 25 % without any calibration.
  const double err_default_b = (k_default * f_b - rtk_b) / rtk_b;
  std::printf("[walk] default K on the second half (not used to choose it): %.1f m vs %.1f m (%+.1f%%)\n",
              k_default * f_b, rtk_b, 100 * err_default_b);
  EXPECT_LT(std::abs(err_default_b), 0.25);
  EXPECT_LT(std::abs(err_uncal), 0.25);

  // 10 s windows: PdrTrack::distance_m (partial steps interpolated) with K from the whole walk.
  const double k_all = pdr::WeinbergStrideLength::calibrate({f_a + f_b}, d1);
  double se = 0;
  int n = 0;
  for (double t = a; t + 10.0 <= b; t += 10.0) {
    const auto t0 = w.imu_t0 + (t - w.lag_s), t1 = w.imu_t0 + (t + 10.0 - w.lag_s);
    const double pdr_d = w.pdr.track.distance_m(t0, t1) * k_all / k_default;
    const double rtk_d = rtk_length(w, t, t + 10.0, 1.0);
    se += (pdr_d - rtk_d) * (pdr_d - rtk_d);
    ++n;
  }
  const double rms = std::sqrt(se / n);
  std::printf("[walk] 10 s windows (K = %.3f from the whole walk): RMS distance error %.2f m over %d windows (%.1f%% of %.1f m)\n",
              k_all, rms, n, 100 * rms / (d1 / (b - a) * 10.0), d1 / (b - a) * 10.0);
  // Stride varies within the walk (see the 2-fold K) and 10 s holds only ~20 steps: 15%.
  EXPECT_LT(rms, 0.15 * d1 / (b - a) * 10.0);
}

TEST(Walk, HeadingWithoutMagnetometerIsDeviceRelativeAndStable) {
  // The device is carried pointing the way the walker goes, so its device-relative walking
  // direction should stay near one value; a forward/backward error would show as +-180 deg.
  const Walk& w = walk();
  const pdr::PdrTrack& track = gravity_frame_pca_track(w);
  std::vector<double> h;
  std::size_t pca = 0;
  for (const auto& st : track.steps())
    if (st.heading_source == pdr::HeadingSource::pca || st.heading_source == pdr::HeadingSource::pca_flipped) {
      h.push_back(st.heading_rad);
      ++pca;
    }
  ASSERT_FALSE(h.empty());
  double sx = 0, sy = 0;
  for (double x : h) {
    sx += std::sin(x);
    sy += std::cos(x);
  }
  const double mean = std::atan2(sx, sy);
  std::size_t within45 = 0, reversed = 0;
  for (double x : h) {
    const double d = std::abs(pdr::wrap_pi(x - mean));
    within45 += d < M_PI / 4 ? 1 : 0;
    reversed += d > 3 * M_PI / 4 ? 1 : 0;
  }
  std::printf("[walk] heading (device frame): %zu of %zu steps from PCA (%zu flipped by consensus); circular mean %.0f deg; "
              "%.0f%% within 45 deg of it, %.0f%% reversed (> 135 deg)\n",
              pca, track.steps().size(),
              static_cast<std::size_t>(std::count_if(track.steps().begin(), track.steps().end(), [](const pdr::Step& st) {
                return st.heading_source == pdr::HeadingSource::pca_flipped;
              })),
              mean * 180 / M_PI,
              100.0 * within45 / h.size(), 100.0 * reversed / h.size());
  EXPECT_GT(pca, track.steps().size() / 3);
}

TEST(Walk, HeadingCheckedAgainstTheRtkCourseThroughTheGyro) {
  // Without a magnetometer the headings are in the device frame. The gyroscope (not used by the
  // PDR) tells how that frame turned: azimuth change = -integral of (omega . up) dt, up from the
  // accelerometer averaged over 1 s, bias from the still second before the walk. Device-frame PCA
  // heading + gyro azimuth should then equal the RTK course (atan2 of the RTK displacement over
  // +-1 s) up to one constant. The spread of the difference measures the PCA heading with its
  // forward/backward test on real data. The gyro's unit is undocumented (SOURCE.txt); the reader's
  // deg/s assumption is tested by also trying rad/s (the "gyro scale" printed is the one that fits).
  const Walk& w = walk();
  const auto& acc = w.imu.log.accel_mps2;
  const auto& gyr = w.imu.log.gyro_radps;
  const std::size_t n = gyr.size();
  std::vector<double> yaw_rate(n);
  const std::size_t half = 83;  // ~0.5 s at 166 Hz
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t j = i > half ? i - half : 0; j < std::min(n, i + half); ++j) g += acc.value[j];
    yaw_rate[i] = gyr.value[i].dot(g.normalized());
  }
  // Bias from the still part at the end of the record (RTK: no motion after the walk).
  double bias = 0;
  int nb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = (acc.origin + acc.t_s[i] - w.imu_t0) + w.lag_s;
    if (t > w.walk_end_s + 3.0) {
      bias += yaw_rate[i];
      ++nb;
    }
  }
  bias /= std::max(nb, 1);
  std::vector<double> az(n, 0.0);  // device azimuth change, radians, for the reader's deg/s scale
  for (std::size_t i = 1; i < n; ++i) az[i] = az[i - 1] - (yaw_rate[i] - bias) * (gyr.t_s[i] - gyr.t_s[i - 1]);
  auto course_at = [&](double t_rtk) {
    std::size_t a = 0, b = 0;
    for (std::size_t i = 0; i < w.rtk_rel.size(); ++i) {
      if (w.rtk_rel[i] <= t_rtk - 1.0) a = i;
      if (w.rtk_rel[i] <= t_rtk + 1.0) b = i;
    }
    const Eigen::Vector3d d = w.rtk_enu[b] - w.rtk_enu[a];
    return std::atan2(d.x(), d.y());
  };
  for (bool pca_mode : {false, true}) {
  double best_r = -1, best_scale = 0, best_within = 0, best_rev = 0;
  std::size_t used = 0;
  for (double scale : {1.0, 180.0 / M_PI}) {  // deg/s as read; rad/s if the file was in rad/s
    std::vector<double> off;
    for (const auto& st : gravity_frame_pca_track(w).steps()) {
      if (st.heading_source != pdr::HeadingSource::pca && st.heading_source != pdr::HeadingSource::pca_flipped) continue;
      const double t = rtk_rel_of_step(w, st.t);
      if (t < w.walk_begin_s + 1 || t > w.walk_end_s - 1) continue;
      const double ti = st.t - acc.origin;
      const std::size_t i = static_cast<std::size_t>(
          std::lower_bound(gyr.t_s.begin(), gyr.t_s.end(), ti) - gyr.t_s.begin());
      off.push_back(pdr::wrap_pi((pca_mode ? st.heading_rad : 0.0) + scale * az[std::min(i, n - 1)] - course_at(t)));
    }
    double sx = 0, sy = 0;
    for (double o : off) {
      sx += std::sin(o);
      sy += std::cos(o);
    }
    const double r = std::hypot(sx, sy) / off.size(), mean = std::atan2(sx, sy);
    double ax = 0, ay = 0;  // axial statistics (angles doubled): is the axis right, whatever the sign?
    for (double o : off) {
      ax += std::sin(2 * o);
      ay += std::cos(2 * o);
    }
    const double r_axial = std::hypot(ax, ay) / off.size();
    if (scale == 1.0) std::printf("[walk]   (%s, deg/s) axial resultant length %.2f\n", pca_mode ? "PCA" : "gyro", r_axial);
    std::size_t within = 0, rev = 0;
    for (double o : off) {
      const double d = std::abs(pdr::wrap_pi(o - mean));
      within += d < M_PI / 6 ? 1 : 0;
      rev += d > 5 * M_PI / 6 ? 1 : 0;
    }
    if (r > best_r) {
      best_r = r;
      best_scale = scale;
      best_within = 100.0 * within / off.size();
      best_rev = 100.0 * rev / off.size();
      used = off.size();
    }
  }
  std::printf("[walk] %s vs RTK course (gyro scale %s): %zu steps, resultant length %.2f, "
              "%.0f%% within 30 deg of the mean offset, %.0f%% reversed (> 150 deg)\n",
              pca_mode ? "PCA heading (default) + gyro azimuth" : "device axis (use_pca = false) + gyro azimuth",
              best_scale == 1.0 ? "deg/s" : "rad/s", used, best_r, best_within, best_rev);
  EXPECT_GT(used, 50u);
  }
}

TEST(Walk, StationarityOnTheStillParts) {
  // The device is held still before and after the walk (RTK). The stationarity detector, on the
  // accelerometer resampled as the pipeline does it, with and without the gyroscope: still over
  // most of those parts (2 s margins), and hardly ever during the walk.
  const Walk& w = walk();
  auto grid = [&](const pdr::ImuSeries& s, const pdr::UniformSeries* like) {
    pdr::SanitizeReport rep;
    pdr::CleanSeries c = pdr::sanitize(s, rep);
    if (like == nullptr) return pdr::resample_uniform(c, 100.0, 0.25);
    for (double& t : c.t_s) t += c.origin - like->origin;
    c.origin = like->origin;
    auto g = pdr::resample_uniform(c, 100.0, 0.25, like->t0_s, like->t_s(like->size() - 1));
    g.value.resize(like->size(), Eigen::Vector3d::Zero());
    g.valid.resize(like->size(), 0);
    return g;
  };
  const pdr::UniformSeries acc = grid(w.imu.log.accel_mps2, nullptr);
  const pdr::UniformSeries gyr = grid(w.imu.log.gyro_radps, &acc);
  const pdr::StationarityDetector det;
  for (int with_gyro = 1; with_gyro >= 0; --with_gyro) {
    const auto still = with_gyro ? det.detect(acc.value, acc.dt_s, acc.valid, gyr.value, gyr.valid)
                                 : det.detect(acc.value, acc.dt_s, acc.valid);
    double s_still = 0, n_still = 0, s_walk = 0, n_walk = 0;
    for (std::size_t i = 0; i < still.size(); ++i) {
      const double t = (acc.origin + acc.t_s(i) - w.imu_t0) + w.lag_s;
      if (t < w.walk_begin_s - 2.0 || t > w.walk_end_s + 2.0) {
        s_still += still[i];
        ++n_still;
      } else if (t > w.walk_begin_s + 2.0 && t < w.walk_end_s - 2.0) {
        s_walk += still[i];
        ++n_walk;
      }
    }
    std::printf("[walk] stationarity %s gyroscope: %.0f%% of the %.0f s still parts still, %.1f%% of the walk\n",
                with_gyro ? "with" : "without", 100 * s_still / n_still, n_still * acc.dt_s, 100 * s_walk / n_walk);
    EXPECT_GT(n_still * acc.dt_s, 15.0);
    EXPECT_GT(s_still / n_still, 0.8);
    EXPECT_LT(s_walk / n_walk, 0.02);
  }
}
