// SPDX-License-Identifier: MIT
/// \file ekf_test.cpp
/// EKF-PDR (include/canyon/methods/ekf_pdr.hpp) on synthetic MethodInputs with exact geometry: a
/// pedestrian walking at 1.3 m/s in Hong Kong (east 120 s, a 90° turn in 10 s, north), 10 satellites
/// of GPS + BeiDou on circular orbits, pseudoranges σ 3 m and range rates σ 0.1 m/s generated with the
/// range model (the range rate as its numerical time derivative, so the EKF's eq.-(6) model is checked
/// too), PDR displacements from the truth with N(0, 0.1 m²) noise per axis.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "random_noise.hpp"
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/methods/ekf_pdr.hpp>
#include <canyon/methods/gnss_models.hpp>
#include "compiled_pipeline.hpp"  // the FGO methods and the streaming run, compiled once

namespace {
using canyon::test::in_order;

using canyon::methods::EkfDiagnostics;
using canyon::methods::MethodConfig;
using canyon::methods::MethodInput;
using canyon::methods::MethodResult;
using canyon::methods::SolutionStatus;
namespace gnss = canyon::gnss;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeed_mps = 1.3;

struct Truth {
  Eigen::Vector3d p, v;  // ECEF
};

struct Satellite {
  gnss::SatId id;
  Eigen::Vector3d p0, v0;  // circular orbit: p(t) = p0 cos(nt) + v0/n sin(nt)
  double n = 0;
  Eigen::Vector3d pos(double t) const { return p0 * std::cos(n * t) + v0 / n * std::sin(n * t); }
  Eigen::Vector3d vel(double t) const { return -p0 * n * std::sin(n * t) + v0 * std::cos(n * t); }
};

struct Scenario {
  int epochs = 300;
  double sigma_pr_m = 3.0;
  double sigma_rr_mps = 0.1;
  double pdr_sigma2_m2 = 0.1;
  bool turn = true;           // else a straight walk east
  int outage_begin = -1, outage_end = -1;  // epochs [begin, end) without GNSS
  int outlier_begin = -1, outlier_end = -1;  // +outlier_m on one satellite
  double outlier_m = 100.0;
  unsigned seed = 1;
};

/// A synthetic run: the input, and the truth per epoch.
struct Synthetic {
  MethodInput input;
  std::vector<Truth> truth;
  std::vector<std::array<double, gnss::kNumSystems>> clock_m;
  Eigen::Vector3d origin;
};

constexpr int kGps = static_cast<int>(gnss::System::GPS);
constexpr int kBds = static_cast<int>(gnss::System::BeiDou);

/// ENU position and velocity of the walk at t: east, a 90° left turn at constant rate in [120, 130] s, north.
void walk_enu(double t, bool turn, Eigen::Vector3d& p, Eigen::Vector3d& v) {
  const double t1 = 120.0, T = 10.0, w = (kPi / 2) / T, r = kSpeed_mps / w;
  if (!turn || t <= t1) {
    p = {kSpeed_mps * t, 0, 0};
    v = {kSpeed_mps, 0, 0};
  } else if (t <= t1 + T) {
    const double a = w * (t - t1);  // heading turns from east to north
    p = {kSpeed_mps * t1 + r * std::sin(a), r * (1 - std::cos(a)), 0};
    v = {kSpeed_mps * std::cos(a), kSpeed_mps * std::sin(a), 0};
  } else {
    p = {kSpeed_mps * t1 + r, r + kSpeed_mps * (t - t1 - T), 0};
    v = {0, kSpeed_mps, 0};
  }
}

double true_clock(int sys, double t) { return 3.0e4 + 2.5 * t + 0.5 * std::sin(2 * kPi * t / 150) + (sys == kBds ? 25.0 : 0); }
double true_drift(double t) { return 2.5 + 0.5 * 2 * kPi / 150 * std::cos(2 * kPi * t / 150); }

std::vector<Satellite> constellation(const Eigen::Vector3d& rx) {
  // 6 GPS + 4 BeiDou at fixed azimuth/elevation at t = 0 (all above 25°, so they stay above the 15° mask).
  const std::array<std::array<double, 2>, 10> azel = {{{10, 70}, {80, 40}, {150, 30}, {220, 55}, {290, 30}, {330, 45},
                                                       {40, 30}, {120, 65}, {200, 30}, {260, 75}}};
  const gnss::Geodetic g = gnss::ecef_to_geodetic(rx);
  const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad).transpose();
  const double radius = 26.56e6, n = std::sqrt(3.986005e14 / (radius * radius * radius));
  std::vector<Satellite> sats;
  for (int i = 0; i < 10; ++i) {
    const double az = azel[i][0] * kPi / 180, el = azel[i][1] * kPi / 180;
    const Eigen::Vector3d u = R * Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    const double b = rx.dot(u), range = -b + std::sqrt(b * b - rx.squaredNorm() + radius * radius);
    Satellite s;
    s.id = {i < 6 ? gnss::System::GPS : gnss::System::BeiDou, i + 1};
    s.p0 = rx + range * u;
    const Eigen::Vector3d k = (s.p0.cross(Eigen::Vector3d::UnitZ()) + 0.3 * s.p0.cross(Eigen::Vector3d::UnitX()) *
                                                                          (i % 2 ? 1.0 : -1.0)).normalized();
    s.v0 = k.cross(s.p0).normalized() * (n * radius);
    s.n = n;
    sats.push_back(s);
  }
  return sats;
}

Synthetic make(const Scenario& sc) {
  Synthetic out;
  std::mt19937 rng(sc.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  out.origin = gnss::geodetic_to_ecef({22.3 * kPi / 180, 114.17 * kPi / 180, 10.0});
  const gnss::Geodetic g = gnss::ecef_to_geodetic(out.origin);
  const Eigen::Matrix3d Rt = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad).transpose();
  const auto sats = constellation(out.origin);
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2300, 3600.0);
  auto truth_at = [&](double t) {
    Eigen::Vector3d pe, ve;
    walk_enu(t, sc.turn, pe, ve);
    return Truth{out.origin + Rt * pe, Rt * ve};
  };
  // Pseudorange (range model + clock), the reference for every measurement.
  auto range = [](const Satellite& s, double t, const Eigen::Vector3d& rx) {
    return canyon::methods::modelled_range_m(s.pos(t), rx);
  };
  out.input.pdr.resize(static_cast<std::size_t>(sc.epochs));
  for (int k = 0; k < sc.epochs; ++k) {
    const double t = k;
    const Truth tr = truth_at(t);
    out.truth.push_back(tr);
    std::array<double, gnss::kNumSystems> clk{};
    clk.fill(std::nan(""));
    clk[kGps] = true_clock(kGps, t);
    clk[kBds] = true_clock(kBds, t);
    out.clock_m.push_back(clk);

    gnss::SppEpochResult ep;
    ep.epoch_index = static_cast<std::size_t>(k);
    ep.time = t0 + t;
    const bool outage = k >= sc.outage_begin && k < sc.outage_end;
    if (!outage) {
      for (std::size_t i = 0; i < sats.size(); ++i) {
        const Satellite& s = sats[i];
        const int sys = static_cast<int>(s.id.system);
        gnss::PreparedMeasurement m;
        m.sat = s.id;
        m.satellite.sat = s.id;
        m.satellite.position_m = s.pos(t);
        m.satellite.velocity_mps = s.vel(t);
        m.corrected_pseudorange_m = range(s, t, tr.p) + clk[sys] + sc.sigma_pr_m * N01(rng);
        if (i == 2 && k >= sc.outlier_begin && k < sc.outlier_end) m.corrected_pseudorange_m += sc.outlier_m;
        // Range rate: central difference of the pseudorange model along the true trajectories.
        const double h = 1e-3;
        const double rr = (range(s, t + h, truth_at(t + h).p) - range(s, t - h, truth_at(t - h).p)) / (2 * h);
        m.corrected_range_rate_mps = rr + true_drift(t) + sc.sigma_rr_mps * N01(rng);
        m.sigma_m = sc.sigma_pr_m;
        m.range_rate_sigma_mps = sc.sigma_rr_mps;
        m.elevation_rad = gnss::azimuth_elevation(tr.p, m.satellite.position_m).elevation_rad;
        m.cn0_dbhz = 40.0;
        m.used = true;
        ep.measurements.push_back(m);
      }
      // An SPP-like fix (the filter takes only its position, drift and velocity, as a broad prior).
      ep.status = gnss::SppStatus::Ok;
      ep.position_ecef_m = tr.p + Rt * in_order(rng, N01, 2, 2, 4);
      ep.position_cov_m2 = 9.0 * Eigen::Matrix3d::Identity();
      ep.clock_bias_m[kGps] = clk[kGps] + 3 * N01(rng);
      ep.clock_bias_m[kBds] = clk[kBds] + 3 * N01(rng);
      ep.has_velocity = true;
      ep.velocity_ecef_mps = tr.v + 0.1 * in_order(rng, N01, 1.0, 1.0, 1.0);
      ep.clock_drift_mps = true_drift(t) + 0.1 * N01(rng);
      ep.num_used = ep.num_usable = static_cast<int>(ep.measurements.size());
      ep.num_unknowns = 5;
    } else {
      ep.status = gnss::SppStatus::TooFewSatellites;
    }
    out.input.epochs.push_back(ep);
    if (k > 0) {
      canyon::methods::PdrDisplacement d;
      d.valid = true;
      const double s = std::sqrt(sc.pdr_sigma2_m2);
      d.delta_ecef_m = tr.p - out.truth[static_cast<std::size_t>(k - 1)].p + s * in_order(rng, N01, 1.0, 1.0, 1.0);
      d.covariance_m2 = sc.pdr_sigma2_m2 * Eigen::Matrix3d::Identity();
      d.steps = 2;
      out.input.pdr[static_cast<std::size_t>(k)] = d;
    }
  }
  return out;
}

Eigen::Vector3d enu_error(const Synthetic& s, const canyon::methods::EpochSolution& sol, std::size_t k) {
  const gnss::Geodetic g = gnss::ecef_to_geodetic(s.origin);
  return gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * (sol.position_ecef_m - s.truth[k].p);
}

double horizontal_error(const Synthetic& s, const MethodResult& r, std::size_t k) {
  return enu_error(s, r.solutions[k], k).head<2>().norm();
}

/// RMS of the horizontal error over epochs [a, b).
double rms_horizontal(const Synthetic& s, const MethodResult& r, int a, int b) {
  double sum = 0;
  for (int k = a; k < b; ++k) sum += std::pow(horizontal_error(s, r, static_cast<std::size_t>(k)), 2);
  return std::sqrt(sum / (b - a));
}

bool all_finite(const MethodResult& r) {
  for (const auto& s : r.solutions) {
    if (s.status == SolutionStatus::NoSolution) continue;
    if (!s.position_ecef_m.allFinite() || !s.velocity_ecef_mps.allFinite() || !std::isfinite(s.sigma_h_m)) return false;
  }
  for (double v : r.residuals.pseudorange_m)
    if (!std::isfinite(v)) return false;
  for (double v : r.residuals.doppler_mps)
    if (!std::isfinite(v)) return false;
  return true;
}

// --- the shared models are the factor graphs' models -------------------------------------------------

TEST(GnssModels, SameValueAndJacobiansAsTheFactors) {
  const Eigen::Vector3d sat(1.5e7, -1.2e7, 1.8e7), satv(1200.0, 2500.0, -800.0);
  const Eigen::Vector3d p(-2.4e6, 5.38e6, 2.4e6), v(0.9, -0.4, 0.3);
  const double rho = 2.2e7, drift = 3.0, bias = 1234.0;
  const canyon::PseudorangeFactor pf(canyon::position_key(0), canyon::clock_bias_key(0, 0), rho, sat, 3.0);
  Eigen::Matrix<double, 1, 3> Hf, Hm, Hvf, Hvm;
  Eigen::Matrix<double, 1, 1> Hb, b, d, Hd;
  b << bias;
  d << drift;
  const double ef = pf.evaluate_error(p, b, &Hf, &Hb)(0);
  const double model = canyon::methods::modelled_range_m(sat, p, &Hm) + bias;
  // Values of ~2e7 m in double: agreement to 1e-7 m is the rounding level.
  EXPECT_NEAR(model - rho, ef, 1e-7);
  EXPECT_LT((Hm - Hf).norm(), 1e-15);
  const canyon::DopplerFactor df(canyon::position_key(0), canyon::velocity_key(0), canyon::clock_drift_key(0), -150.0,
                                 sat, satv, 0.1);
  const double edf = df.evaluate_error(p, v, d, &Hf, &Hvf, &Hd)(0);
  const double rr = canyon::methods::modelled_range_rate_mps(sat, satv, p, v, &Hm, &Hvm) + drift;
  EXPECT_NEAR(rr + 150.0, edf, 1e-9);
  EXPECT_LT((Hm - Hf).norm(), 1e-15);
  EXPECT_LT((Hvm - Hvf).norm(), 1e-15);
}

// --- convergence, velocity, clocks ------------------------------------------------------------------

TEST(EkfPdr, ConvergesToTheNoiseLevel) {
  const Synthetic s = make({});
  MethodConfig cfg;
  EkfDiagnostics diag;
  const MethodResult r = canyon::methods::run_ekf_pdr(s.input, cfg, &diag);
  ASSERT_EQ(r.solutions.size(), s.input.epochs.size());
  EXPECT_TRUE(all_finite(r));
  for (const auto& sol : r.solutions) EXPECT_EQ(sol.status, SolutionStatus::Ok) << sol.detail;
  // Expected level: one epoch's WLS gives per horizontal axis R ≈ (3 m)² · HDOP² / 2 ≈ 5.4 m² (HDOP ≈ 1.1);
  // the PDR chain adds q = 0.1 + 1.0 · 1 s = 1.1 m² per axis and step. A random walk observed with noise R
  // has the steady-state variance P = (−q + √(q² + 4qR)) / 2 ≈ 1.95 m², σ_h = √(2P) ≈ 2.0 m. The RMS after
  // 30 s must be below 3 m, and consistent with the filter's own σ_h (within a factor 1.5 either way;
  // the RMS is a sample of 270 strongly correlated epochs, so no tighter).
  const double rms = rms_horizontal(s, r, 30, 300);
  double mean_sigma = 0;
  for (int k = 30; k < 300; ++k) mean_sigma += r.solutions[static_cast<std::size_t>(k)].sigma_h_m / 270;
  std::printf("converged: horizontal RMS %.2f m, mean sigma_h %.2f m\n", rms, mean_sigma);
  EXPECT_LT(rms, 3.0);
  EXPECT_LT(rms, 1.5 * mean_sigma);
  EXPECT_GT(rms, mean_sigma / 1.5);  // not pessimistic either

  // Velocity: one epoch's Doppler WLS (velocity + drift, 4 unknowns) has σ_h = 0.1 m/s · HDOP and
  // σ_u = 0.1 m/s · VDOP (printed below, ≈ 1.0 and 1.7 for this sky); the 0.5 m/s/√s velocity random walk
  // leaves little averaging across epochs (and the paper's ×10 Doppler weight makes the filter believe
  // σ = 0.032 m/s), so the filter is at about that level: < 0.15 m/s horizontal, < 0.3 m/s vertical.
  {
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    for (const auto& m : s.input.epochs[0].measurements) {
      Eigen::Vector4d h;
      h << -(m.satellite.position_m - s.truth[0].p).normalized(), 1.0;
      N += h * h.transpose();
    }
    const Eigen::Matrix4d Q = N.inverse();
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.origin);
    const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    const Eigen::Matrix3d Qe = R * Q.topLeftCorner<3, 3>() * R.transpose();
    std::printf("velocity DOPs: HDOP %.2f, VDOP %.2f\n", std::sqrt(Qe(0, 0) + Qe(1, 1)), std::sqrt(Qe(2, 2)));
  }
  const gnss::Geodetic g0 = gnss::ecef_to_geodetic(s.origin);
  const Eigen::Matrix3d R0 = gnss::ecef_to_enu_rotation(g0.lat_rad, g0.lon_rad);
  double sum_vh = 0, sum_vu = 0;
  for (int k = 30; k < 300; ++k) {
    const Eigen::Vector3d dv = R0 * (r.solutions[static_cast<std::size_t>(k)].velocity_ecef_mps - s.truth[static_cast<std::size_t>(k)].v);
    sum_vh += dv.head<2>().squaredNorm();
    sum_vu += dv.z() * dv.z();
  }
  const double rms_vh = std::sqrt(sum_vh / 270), rms_vu = std::sqrt(sum_vu / 270);
  std::printf("velocity RMS horizontal %.3f m/s, vertical %.3f m/s\n", rms_vh, rms_vu);
  EXPECT_LT(rms_vh, 0.15);
  EXPECT_LT(rms_vu, 0.3);

  // Clocks: each constellation's clock follows the truth to the vertical-position level (the clock and
  // the height are correlated, σ ≈ 2-4 m); the inter-system bias (25 m) is estimated to ~2 m (it is
  // observed through 4 BeiDou satellites, σ 3 m each, averaged by the filter), the drift to the
  // velocity level.
  double sum_g = 0, sum_c = 0, sum_isb = 0, sum_d = 0;
  for (int k = 30; k < 300; ++k) {
    const auto& est = diag.clock_bias_m[static_cast<std::size_t>(k)];
    const auto& tru = s.clock_m[static_cast<std::size_t>(k)];
    sum_g += std::pow(est[kGps] - tru[kGps], 2);
    sum_c += std::pow(est[kBds] - tru[kBds], 2);
    sum_isb += std::pow((est[kBds] - est[kGps]) - (tru[kBds] - tru[kGps]), 2);
    sum_d += std::pow(diag.clock_drift_mps[static_cast<std::size_t>(k)] - true_drift(k), 2);
  }
  std::printf("clock RMS: GPS %.2f m, BeiDou %.2f m, ISB %.2f m, drift %.3f m/s\n", std::sqrt(sum_g / 270),
              std::sqrt(sum_c / 270), std::sqrt(sum_isb / 270), std::sqrt(sum_d / 270));
  EXPECT_LT(std::sqrt(sum_g / 270), 5.0);
  EXPECT_LT(std::sqrt(sum_c / 270), 5.0);
  EXPECT_LT(std::sqrt(sum_isb / 270), 2.5);
  EXPECT_LT(std::sqrt(sum_d / 270), 0.2);
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
    if (sys != kGps && sys != kBds) {
      EXPECT_TRUE(std::isnan(diag.clock_bias_m.back()[static_cast<std::size_t>(sys)]));
    }
  }
  EXPECT_EQ(r.residuals.pseudorange_m.size(), 300u * 10u);
  EXPECT_EQ(r.residuals.doppler_mps.size(), 300u * 10u);
}

TEST(EkfPdr, WithoutImuFollowsTheWalkByConstantVelocity) {
  Synthetic s = make({});
  s.input.pdr.clear();
  const MethodResult r = canyon::methods::run_ekf_pdr(s.input, MethodConfig{});
  EXPECT_TRUE(all_finite(r));
  const double rms = rms_horizontal(s, r, 30, 300);
  std::printf("no IMU: horizontal RMS %.2f m\n", rms);
  // Position from pseudoranges + Doppler-driven CV prediction: at most the single-epoch level (≈ 3.6 m).
  EXPECT_LT(rms, 4.0);
}

// --- outage ------------------------------------------------------------------------------------------

TEST(EkfPdr, BridgesA20sOutageWithPdr) {
  Scenario sc;
  sc.outage_begin = 150;
  sc.outage_end = 170;
  const Synthetic s = make(sc);
  const MethodResult r = canyon::methods::run_ekf_pdr(s.input, MethodConfig{});
  EXPECT_TRUE(all_finite(r));
  double worst = 0;
  for (int k = 150; k < 170; ++k) {
    const auto& sol = r.solutions[static_cast<std::size_t>(k)];
    EXPECT_EQ(sol.status, SolutionStatus::MotionOnly);
    EXPECT_FALSE(sol.detail.empty());
    worst = std::max(worst, horizontal_error(s, r, static_cast<std::size_t>(k)));
  }
  const double e0 = horizontal_error(s, r, 149);
  std::printf("outage: error before %.2f m, worst in outage %.2f m, sigma_h at end %.2f m (before %.2f m)\n", e0, worst,
              r.solutions[169].sigma_h_m, r.solutions[149].sigma_h_m);
  // 20 PDR steps of N(0, 0.1 m²) per axis add a horizontal random walk of rms √(20 · 0.1 · 2) = 2 m; with
  // the ≈ 2 m at the start, 4σ of the sum stays below 2 + 4 · 2 = 10 m.
  EXPECT_LT(worst, 10.0);
  // The covariance grows through the outage (≈ 1.1 m² per axis and step) and covers the error.
  EXPECT_GT(r.solutions[169].sigma_h_m, r.solutions[149].sigma_h_m + 2.0);
  EXPECT_LT(horizontal_error(s, r, 169), 3.0 * r.solutions[169].sigma_h_m);
  // Back to the noise level 30 s after the outage.
  EXPECT_LT(rms_horizontal(s, r, 200, 300), 3.0);
}

// --- outliers: the plain EKF is pulled, the gated one is not -----------------------------------------

TEST(EkfPdr, GatingRejectsA100mOutlierThePlainFilterIsPulledBy) {
  Scenario clean_sc, bad_sc;
  bad_sc.outlier_begin = 200;
  bad_sc.outlier_end = 215;  // a persistent NLOS reflection of 15 s
  const Synthetic clean = make(clean_sc), bad = make(bad_sc);
  // doppler_weight_factor 1 in both: the range rates here carry their true σ, and the paper's ×10 would
  // make the gate reject honest range rates (≈ 20 % at 4σ with σ claimed 0.032 m/s for 0.1 m/s noise).
  MethodConfig plain, gated;
  plain.doppler_weight_factor = gated.doppler_weight_factor = 1.0;
  gated.ekf_innovation_gate_sigma = 4.0;  // two-sided 6e-5: ≈ 0.4 false rejections in 6000 clean updates
  EkfDiagnostics dg;
  const MethodResult rp_clean = canyon::methods::run_ekf_pdr(clean.input, plain);
  const MethodResult rp_bad = canyon::methods::run_ekf_pdr(bad.input, plain);
  const MethodResult rg_clean = canyon::methods::run_ekf_pdr(clean.input, gated);
  const MethodResult rg_bad = canyon::methods::run_ekf_pdr(bad.input, gated, &dg);
  EXPECT_TRUE(all_finite(rp_bad) && all_finite(rg_bad));
  double pull_plain = 0, pull_gated = 0, err_plain = 0, err_gated = 0;
  for (std::size_t k = 200; k < 215; ++k) {
    pull_plain = std::max(pull_plain, (rp_bad.solutions[k].position_ecef_m - rp_clean.solutions[k].position_ecef_m).norm());
    pull_gated = std::max(pull_gated, (rg_bad.solutions[k].position_ecef_m - rg_clean.solutions[k].position_ecef_m).norm());
    err_plain = std::max(err_plain, horizontal_error(bad, rp_bad, k));
    err_gated = std::max(err_gated, horizontal_error(bad, rg_bad, k));
  }
  std::printf("outlier: pull plain %.2f m, gated %.2g m; worst horizontal error plain %.2f m, gated %.2f m; gated %d\n",
              pull_plain, pull_gated, err_plain, err_gated, dg.gated_pseudoranges);
  // Every one of the 15 outlying pseudoranges is gated (100 m against √S ≈ 3.3 m, z ≈ 30) and hardly
  // anything else (≤ 2 false alarms expected at most); the gated run then differs from the clean one only
  // by the loss of one satellite in ten: the difference of the two estimates has a variance of ≈ 10 % of
  // the 3-D position variance (σ_3D ≈ 3.5 m), σ ≈ 1.2 m; 4 m is 3.3 σ over the 15 epochs.
  // The plain filter is pulled by tens of metres (P is small, so it trusts its state, and the persistent
  // bias accumulates through the PDR chain, as in the paper's dense-urban run).
  EXPECT_GE(dg.gated_pseudoranges, 15);
  EXPECT_LE(dg.gated_pseudoranges + dg.gated_range_rates, 17);
  EXPECT_LT(pull_gated, 4.0);
  EXPECT_GT(pull_plain, 10.0);
  EXPECT_GT(err_plain, 3.0 * err_gated);
  bool noted = false;
  for (std::size_t k = 200; k < 215; ++k) noted |= rg_bad.solutions[k].detail.find("gated") != std::string::npos;
  EXPECT_TRUE(noted);

  // The hazard of the paper's ×10 Doppler weight with a gate: honest range rates (σ 0.1 m/s, claimed
  // 0.032 m/s) fail a 4σ gate whenever |noise| > ~0.13 m/s + the velocity uncertainty: a large fraction.
  MethodConfig gated10;
  gated10.ekf_innovation_gate_sigma = 4.0;
  EkfDiagnostics d10;
  (void)canyon::methods::run_ekf_pdr(clean.input, gated10, &d10);
  const double frac = static_cast<double>(d10.gated_range_rates) / static_cast<double>(d10.normalised_range_rate.size());
  std::printf("doppler_weight_factor 10 + 4 sigma gate on clean data: %.1f %% of range rates gated\n", 100 * frac);
  EXPECT_GT(frac, 0.05);
}

TEST(EkfPdr, GatedFilterRecoversFromAPdrGlitch) {
  // A 300 m PDR glitch (ECEF; 129 m of it horizontal) at epoch 100 puts the state outside the gate (≥ 300 m · cos 75° ≈ 78 m along any
  // line of sight, against 4 √S ≈ 14 m): every pseudorange is rejected, and the covariance (+1.1 m² per
  // axis and epoch) would need thousands of epochs to open the gate again. The lock-out guard resets from the SPP fix after 5 epochs; the plain filter is
  // pulled back by the measurements themselves.
  Synthetic s = make({});
  s.input.pdr[100].delta_ecef_m += Eigen::Vector3d(180.0, -240.0, 0.0);
  MethodConfig gated;
  gated.doppler_weight_factor = 1.0;
  gated.ekf_innovation_gate_sigma = 4.0;
  EkfDiagnostics diag;
  const MethodResult rg = canyon::methods::run_ekf_pdr(s.input, gated, &diag);
  const MethodResult rp = canyon::methods::run_ekf_pdr(s.input, MethodConfig{});
  EXPECT_TRUE(all_finite(rg) && all_finite(rp));
  EXPECT_EQ(diag.resets, 1);
  bool noted = false;
  for (std::size_t k = 100; k < 110; ++k) {
    noted |= rg.solutions[k].detail.find("reset from SPP") != std::string::npos;
  }
  EXPECT_TRUE(noted);
  std::printf("PDR glitch: RMS epochs 110-300 gated %.2f m, plain %.2f m\n", rms_horizontal(s, rg, 110, 300),
              rms_horizontal(s, rp, 110, 300));
  EXPECT_LT(rms_horizontal(s, rg, 110, 300), 3.0);
  EXPECT_LT(rms_horizontal(s, rp, 130, 300), 3.0);
}

// --- consistency ------------------------------------------------------------------------------------

TEST(EkfPdr, NormalisedInnovationsHaveUnitVarianceOnCleanData) {
  // A straight walk (constant velocity) with clocks of constant drift up to a 0.5 m sine: the truth
  // is (nearly) inside the model, so with small process noise the normalised innovations ν/√S are
  // N(0, 1). The range rates carry their true σ (doppler_weight_factor 1: the ×10 weighting of the
  // paper would make them deliberately over-confident).
  Scenario sc;
  sc.turn = false;
  sc.seed = 7;
  const Synthetic s = make(sc);
  MethodConfig cfg;
  cfg.doppler_weight_factor = 1.0;
  cfg.ekf_position_process_sigma_m = 0.05;   // the PDR noise itself is the process noise
  cfg.ekf_velocity_process_sigma_mps = 0.01;
  cfg.ekf_clock_process_sigma_m = 0.3;       // covers the 0.5 m sine on the clocks
  cfg.ekf_drift_process_sigma_mps = 0.03;
  EkfDiagnostics diag;
  const MethodResult r = canyon::methods::run_ekf_pdr(s.input, cfg, &diag);
  EXPECT_TRUE(all_finite(r));
  auto variance = [](const std::vector<double>& z, std::size_t skip) {
    double sum = 0;
    for (std::size_t i = skip; i < z.size(); ++i) sum += z[i] * z[i];
    return sum / static_cast<double>(z.size() - skip);
  };
  // Skip the first 20 epochs (200 updates) of convergence from the broad prior.
  const double vp = variance(diag.normalised_pseudorange, 200), vd = variance(diag.normalised_range_rate, 200);
  std::printf("NIS: pseudorange %.3f (%zu), range rate %.3f (%zu)\n", vp, diag.normalised_pseudorange.size() - 200, vd,
              diag.normalised_range_rate.size() - 200);
  // The mean of n = 2800 squared N(0, 1) has σ = √(2/n) = 0.027; 4σ ≈ 0.11. A further 0.04 allows for
  // the small remaining model mismatch (process noise slightly above the truth's).
  EXPECT_NEAR(vp, 1.0, 0.15);
  EXPECT_NEAR(vd, 1.0, 0.15);
}

// --- robustness: never NaN, one solution per epoch --------------------------------------------------

TEST(EkfPdr, NeverNanOnDamagedInput) {
  Synthetic s = make({});
  auto& E = s.input.epochs;
  // Epochs 0-4: no SPP fix yet (measurements present but SPP failed) → NoSolution with a reason.
  for (int k = 0; k < 5; ++k) E[static_cast<std::size_t>(k)].status = gnss::SppStatus::TooFewSatellites;
  // A NaN pseudorange, a NaN satellite position, a NaN PDR displacement.
  E[40].measurements[0].corrected_pseudorange_m = std::nan("");
  E[41].measurements[1].satellite.position_m.x() = std::nan("");
  s.input.pdr[42].delta_ecef_m.x() = std::nan("");
  // A duplicated time tag and a 60 s gap (later epochs shifted).
  E[60].time = E[59].time;
  for (std::size_t k = 100; k < E.size(); ++k) E[k].time = E[k].time + 60.0;
  // Garbage at epoch 150: every pseudorange off by ±N(0, 1e6) m → the plain EKF is thrown off; reset.
  std::mt19937 rng(3);
  std::normal_distribution<double> big(0.0, 1e6);
  for (auto& m : E[150].measurements) m.corrected_pseudorange_m += big(rng);
  // A receiver clock jump of 1 ms (300 km) on every pseudorange from epoch 200 on.
  for (std::size_t k = 200; k < E.size(); ++k)
    for (auto& m : E[k].measurements) m.corrected_pseudorange_m += 299792.458;
  EkfDiagnostics diag;
  const MethodResult r = canyon::methods::run_ekf_pdr(s.input, MethodConfig{}, &diag);
  ASSERT_EQ(r.solutions.size(), E.size());
  EXPECT_TRUE(all_finite(r));
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(r.solutions[static_cast<std::size_t>(k)].status, SolutionStatus::NoSolution);
    EXPECT_NE(r.solutions[static_cast<std::size_t>(k)].detail.find("not initialised"), std::string::npos);
  }
  for (std::size_t k = 5; k < E.size(); ++k) EXPECT_NE(r.solutions[k].status, SolutionStatus::NoSolution) << k;
  std::printf("damaged: resets %d, clock jumps %d; %s\n", diag.resets, diag.clock_jumps, r.summary.c_str());
  std::printf("epoch 150: %s; epoch 200: %s\n", r.solutions[150].detail.c_str(), r.solutions[200].detail.c_str());
  EXPECT_GE(diag.resets, 1);
  EXPECT_GE(diag.clock_jumps, 2);  // both constellations' clocks
  EXPECT_NE(r.solutions[100].detail.find("gap"), std::string::npos);
  // After the reset and the clock jump the filter is back at the noise level.
  EXPECT_LT(rms_horizontal(s, r, 230, 300), 3.0);
}

TEST(EkfPdr, EmptyAndMismatchedInputs) {
  MethodInput empty;
  EXPECT_TRUE(canyon::methods::run_ekf_pdr(empty, MethodConfig{}).solutions.empty());
  Synthetic s = make({});
  s.input.pdr.resize(10);
  EXPECT_THROW(canyon::methods::run_ekf_pdr(s.input, MethodConfig{}), canyon::Error);
  // No GNSS at all: one NoSolution per epoch, never NaN in what is reported.
  Synthetic none = make({});
  for (auto& e : none.input.epochs) {
    e.measurements.clear();
    e.status = gnss::SppStatus::TooFewSatellites;
  }
  const MethodResult r = canyon::methods::run_ekf_pdr(none.input, MethodConfig{});
  ASSERT_EQ(r.solutions.size(), none.input.epochs.size());
  for (const auto& sol : r.solutions) EXPECT_EQ(sol.status, SolutionStatus::NoSolution);
}

}  // namespace

// --- FGO-PDR with the PDR calibration in the graph, on the same synthetic input ---------------------

namespace {
/// The input's PDR displacements made 1/`scale` as long and rotated by −`offset_rad` about Up, as a
/// pipeline with a wrong stride length and device-relative headings would give them.
void miscalibrate(Synthetic& s, double scale, double offset_rad) {
  s.input.pdr_device_heading = true;
  for (std::size_t k = 1; k < s.input.pdr.size(); ++k) {
    canyon::methods::PdrDisplacement& d = s.input.pdr[k];
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.truth[k].p);
    const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    d.delta_enu_m = canyon::heading_rotation(-offset_rad) * (R * d.delta_ecef_m) / scale;
    d.enu_to_ecef = R.transpose();
    d.delta_ecef_m = R.transpose() * d.delta_enu_m;
    d.covariance_enu_m2 = R * d.covariance_m2 * R.transpose();
  }
}
}  // namespace

TEST(FgoPdrCalibration, RecoversStrideScaleAndHeadingOffset) {
  using canyon::methods::Method;
  Scenario sc;
  sc.outage_begin = 150, sc.outage_end = 170;  // 20 s carried by the calibrated PDR alone
  const Synthetic clean = make(sc);
  Synthetic s = make(sc);
  miscalibrate(s, 1.25, 0.7);  // steps 20 % short, headings 40° off
  MethodConfig none;
  none.set("pdr_calibration", "none");
  const MethodResult ref = canyon::test::run_method(Method::FGO_PDR_CV_SMM, clean.input, none);
  const MethodResult r = canyon::test::run_method(Method::FGO_PDR_CV_SMM, s.input, MethodConfig{});
  ASSERT_EQ(r.pdr_calibration.size(), 10u);  // 300 s in blocks of 30 s
  // The PDR noise (σ 0.32 m per axis and epoch, on 1.3 m steps) attenuates a least-squares scale
  // (errors in the regressor): regressing the true horizontal displacements on the noisy ones gives
  // 1.25 · a, a = Σ d·d̃ / Σ |d̃|² < 1. The graph, which also has the GNSS positions, must land
  // between that and the true 1.25, within 4 σ of its marginals.
  double num = 0.0, den = 0.0;
  for (std::size_t k = 1; k < clean.input.pdr.size(); ++k) {
    const gnss::Geodetic g = gnss::ecef_to_geodetic(clean.truth[k].p);
    const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    const Eigen::Vector2d d = (R * (clean.truth[k].p - clean.truth[k - 1].p)).head<2>();
    const Eigen::Vector2d dn = (R * clean.input.pdr[k].delta_ecef_m).head<2>();
    num += d.dot(dn), den += dn.squaredNorm();
  }
  const double lower = 1.25 * num / den;
  std::printf("least-squares scale of the noisy PDR alone: %.4f\n", lower);
  ASSERT_LT(lower, 1.25);
  auto scale_ok = [&](const canyon::methods::PdrCalibrationSample& c) {
    return c.stride_scale > lower - 4 * c.stride_scale_sigma && c.stride_scale < 1.25 + 4 * c.stride_scale_sigma;
  };
  for (const auto& c : r.pdr_calibration) {
    std::printf("block at %.0f s: scale %.4f ± %.4f, offset %.2f ± %.2f deg\n", c.t_begin - clean.input.epochs[0].time,
                c.stride_scale, c.stride_scale_sigma, c.heading_offset_rad * 180 / kPi, c.heading_offset_sigma_rad * 180 / kPi);
    // The offset within 4 σ of the marginals and at most 6°: the PDR noise alone (14° per epoch)
    // averages to 2.6° over a 30 s block.
    EXPECT_TRUE(scale_ok(c)) << "scale " << c.stride_scale << " ± " << c.stride_scale_sigma << ", bounds " << lower << "-1.25";
    EXPECT_LT(std::fabs(c.heading_offset_rad - 0.7), std::min(6.0 * kPi / 180, 4 * c.heading_offset_sigma_rad));
    EXPECT_LT(c.stride_scale_sigma, 0.05);
  }
  const double rms_ref = rms_horizontal(clean, ref, 0, sc.epochs), rms_cal = rms_horizontal(s, r, 0, sc.epochs);
  const double out_ref = rms_horizontal(clean, ref, 150, 170), out_cal = rms_horizontal(s, r, 150, 170);
  std::printf("FGO-PDR-CV-SMM: right PDR, fixed factor %.2f m (outage %.2f m); miscalibrated PDR, calibrated %.2f m "
              "(outage %.2f m); block 0 scale %.4f offset %.2f deg\n",
              rms_ref, out_ref, rms_cal, out_cal, r.pdr_calibration[0].stride_scale,
              r.pdr_calibration[0].heading_offset_rad * 180 / kPi);
  // The calibrated graph with a wrong PDR comes within 0.5 m of the fixed one with the right PDR.
  EXPECT_LT(rms_cal, rms_ref + 0.5);
  EXPECT_LT(out_cal, out_ref + 1.0);
  // Streaming (incremental smoother): the same calibration, causally.
  const canyon::test::StreamingRows st =
      canyon::test::run_streaming(s.input, Method::FGO_PDR_CV_SMM, MethodConfig{}, canyon::methods::StreamingOptions{});
  ASSERT_FALSE(st.smoothed.pdr_calibration.empty());
  for (const auto& c : st.smoothed.pdr_calibration) {
    EXPECT_TRUE(scale_ok(c)) << "scale " << c.stride_scale << " ± " << c.stride_scale_sigma << ", bounds " << lower << "-1.25";
    EXPECT_LT(std::fabs(c.heading_offset_rad - 0.7), std::min(6.0 * kPi / 180, 4 * c.heading_offset_sigma_rad));
  }
  EXPECT_LT(rms_horizontal(s, st.smoothed, 0, sc.epochs), rms_ref + 0.5);
}

TEST(FgoPdrCalibration, DeviceHeadingsRefusedWithoutTheOffset) {
  using canyon::methods::Method;
  Synthetic s = make(Scenario{});
  miscalibrate(s, 1.0, 0.0);
  for (const char* mode : {"none", "scale"}) {
    MethodConfig c;
    c.set("pdr_calibration", mode);
    EXPECT_THROW(canyon::test::run_method(Method::FGO_PDR, s.input, c), canyon::Error) << mode;
    EXPECT_THROW(canyon::test::run_streaming(s.input, Method::FGO_PDR, c, canyon::methods::StreamingOptions{}),
                 canyon::Error)
        << mode;
  }
  EXPECT_THROW(canyon::methods::run_ekf_pdr(s.input, MethodConfig{}), canyon::Error);
  // Methods without PDR are unaffected.
  MethodConfig none;
  none.set("pdr_calibration", "none");
  EXPECT_NO_THROW(canyon::test::run_method(Method::FGO_CV_SMM, s.input, none));
  // Geographic headings with the calibration off: the paper's factor, no calibration output.
  s.input.pdr_device_heading = false;
  EXPECT_TRUE(canyon::test::run_method(Method::FGO_PDR, s.input, none).pdr_calibration.empty());
}
