// SPDX-License-Identifier: MIT
// The calibrated PDR factor (factors/pdr_calibration_factor.hpp; its Jacobians are checked by the
// typed suite, factor_jacobian_test.cpp): its model, and the calibration blocks of
// methods/epoch_factors.hpp recovering a wrong stride scale and an unknown heading offset from
// noisy positions; the Doppler speed's stride-scale factor (methods/doppler_stride_scale.hpp): its
// model, and the scale it holds where the positions cover less ground than the walker.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "random_noise.hpp"
#include <canyon/factors.hpp>
#include <canyon/methods/doppler_stride_scale.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>

using namespace canyon;

namespace {
using canyon::test::in_order;
using S = Eigen::Matrix<double, 1, 1>;
const Eigen::Vector3d kOrigin = gnss::geodetic_to_ecef({22.3 * gnss::kPi / 180, 114.17 * gnss::kPi / 180, 10.0});
Eigen::Matrix3d enu_to_ecef() {
  const gnss::Geodetic g = gnss::ecef_to_geodetic(kOrigin);
  return gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad).transpose();
}
}  // namespace

TEST(PdrCalibration, CalibratedFactorModel) {
  const Eigen::Matrix3d M = enu_to_ecef();
  const Eigen::Vector3d north(0.0, 1.0, 0.0);  // one metre "North" in the PDR's frame
  const CalibratedPdrFactor f(position_key(0), position_key(1), stride_scale_key(0), heading_offset_key(0), north, M,
                              NoiseModel<3>::isotropic(1.0));
  // Offset +90° turns the heading from North to East (clockwise), scale 2 doubles the length.
  const Eigen::Vector3d p0 = kOrigin, p1 = kOrigin + M * Eigen::Vector3d(2.0, 0.0, 0.0);
  const S s(2.0), psi(gnss::kPi / 2);
  const double* x[] = {p0.data(), p1.data(), s.data(), psi.data()};
  EXPECT_LT(f.unwhitened_error(x).norm(), 1e-9);
  // With s = 1, ψ = 0 it is the paper's factor with Δp = Rᵀ d.
  const S one(1.0), zero(0.0);
  const Eigen::Vector3d q1 = kOrigin + Eigen::Vector3d(0.3, 0.2, -0.1);
  const double* y[] = {p0.data(), q1.data(), one.data(), zero.data()};
  const PdrFactor paper(position_key(0), position_key(1), M * north, NoiseModel<3>::isotropic(1.0));
  const double* z[] = {p0.data(), q1.data()};
  EXPECT_LT((f.unwhitened_error(y) - paper.unwhitened_error(z)).norm(), 1e-12);
  EXPECT_THROW(CalibratedPdrFactor(position_key(0), position_key(1), stride_scale_key(0), heading_offset_key(0),
                                   Eigen::Vector3d(NAN, 0, 0), M, NoiseModel<3>::isotropic(1.0)),
               Error);
}

namespace {
/// A walk around a 60 m square at 1.2 m/s, one epoch per second, with a "GNSS" prior of σ 5 m on every
/// position and PDR displacements that are short by 1/scale and rotated by −offset (a device-relative
/// heading), with 0.1 m noise. Returns the horizontal RMSE after the solve.
struct Walk {
  double true_scale = 1.25, true_offset_rad = 1.0;
  int epochs = 600;
  bool calibrate = true;
  /// GNSS positions that cover less ground than the walker: the prior's mean is the truth shrunk
  /// by this factor towards the square's centre (what position-dependent NLOS delays do).
  double gnss_shrink = 1.0;
  /// Doppler stride-scale factors (add_doppler_stride_scale_factor) from the true velocity with
  /// 0.1 m/s noise, σ 0.1 m/s.
  bool doppler_speed = false;
};
struct WalkResult {
  double rmse_m = NAN;
  std::vector<double> scale, scale_sigma, offset, offset_sigma;
};
Eigen::Vector3d square_enu(double t) {
  const double side = 60.0, v = 1.2, per = side / v;
  const double u = std::fmod(t, 4 * per);
  const int leg = static_cast<int>(u / per);
  const double a = (u - leg * per) * v;
  switch (leg) {
    case 0: return {a, 0, 0};
    case 1: return {side, a, 0};
    case 2: return {side - a, side, 0};
    default: return {0, side - a, 0};
  }
}
WalkResult solve_walk(const Walk& w) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Matrix3d M = enu_to_ecef();
  methods::MethodConfig cfg;
  const methods::PdrCalibrationMode mode{true, true};
  FactorGraph g;
  Values v;
  std::vector<Eigen::Vector3d> truth;
  std::vector<std::uint64_t> blocks;
  for (int k = 0; k < w.epochs; ++k) {
    const Eigen::Vector3d p = kOrigin + M * square_enu(k);
    truth.push_back(p);
    const Eigen::Vector3d centre(30.0, 30.0, 0.0);
    const Eigen::Vector3d meas =
        kOrigin + M * (centre + w.gnss_shrink * (square_enu(k) - centre)) + 5.0 * in_order(rng, n01, 1.0, 1.0, 1.0);
    v.insert(position_key(k), meas);
    g.add(PriorFactor<Position>(position_key(k), meas, NoiseModel<3>::isotropic(5.0)));
    if (k == 0) continue;
    const Eigen::Vector3d d_true = square_enu(k) - square_enu(k - 1);
    const Eigen::Vector3d d_pdr =
        heading_rotation(-w.true_offset_rad) * d_true / w.true_scale + 0.1 * in_order(rng, n01, 1.0, 1.0, 0.0);
    if (!w.calibrate) {
      g.add(PdrFactor(position_key(k - 1), position_key(k), M * d_pdr, NoiseModel<3>::isotropic(std::sqrt(0.1))));
      continue;
    }
    const std::uint64_t b = static_cast<std::uint64_t>(k / cfg.pdr_calibration_block_s);
    if (blocks.empty() || blocks.back() != b) {
      v.insert(stride_scale_key(b), S(1.0));
      v.insert(heading_offset_key(b), S(0.0));
      const methods::HeadingOffsetPrior none;  // 0 ± π: the offset is unknown
      methods::add_pdr_calibration_block(g, b, blocks.empty() ? nullptr : &blocks.back(), cfg.pdr_calibration_block_s,
                                         mode, none, cfg);
      blocks.push_back(b);
    }
    methods::PdrDisplacement d;
    d.valid = true;
    d.delta_enu_m = d_pdr;
    d.enu_to_ecef = M;
    d.delta_ecef_m = M * d_pdr;
    methods::add_calibrated_pdr_factor(g, k, b, d, kOrigin, 0.0, cfg);
    if (w.doppler_speed) {
      d.distance_m = d_pdr.head<2>().norm();
      methods::MethodInput in;
      for (int j : {k - 1, k}) {
        gnss::SppEpochResult e;
        e.time = gnss::GpsTime::from_week_tow(2300, 100.0 + j);
        e.status = gnss::SppStatus::Ok;
        e.position_ecef_m = p;
        e.has_velocity = true;
        const Eigen::Vector3d vel = square_enu(j + 0.5) - square_enu(j - 0.5);
        e.velocity_ecef_mps = M * (vel + 0.1 * in_order(rng, n01, 1.0, 1.0, 0.0));
        e.velocity_cov_m2ps2 = 0.01 * Eigen::Matrix3d::Identity();
        in.epochs.push_back(e);
      }
      in.pdr = {methods::PdrDisplacement{}, d};
      methods::add_doppler_stride_scale_factor(g, in, 1, b, mode, cfg);
    }
  }
  OptimizerSettings os;
  os.max_iterations = 100;
  const OptimizerSummary sum = Optimizer(OptimizerType::LevenbergMarquardt, os).optimize(g, v);
  EXPECT_NE(sum.termination, Termination::Diverged);
  WalkResult r;
  double se = 0;
  const Eigen::Matrix3d R = M.transpose();
  for (int k = 0; k < w.epochs; ++k) se += (R * (v.get(position_key(k)) - truth[k])).head<2>().squaredNorm();
  r.rmse_m = std::sqrt(se / w.epochs);
  if (w.calibrate) {
    const Marginals marg(g, v);
    for (std::uint64_t b : blocks) {
      r.scale.push_back(v.get(stride_scale_key(b))[0]);
      r.offset.push_back(methods::wrap_angle_rad(v.get(heading_offset_key(b))[0]));
      r.scale_sigma.push_back(std::sqrt(marg.covariance(stride_scale_key(b))(0, 0)));
      r.offset_sigma.push_back(std::sqrt(marg.covariance(heading_offset_key(b))(0, 0)));
    }
  }
  return r;
}
}  // namespace

TEST(PdrCalibration, RecoversWrongScaleAndDeviceHeadingOffset) {
  // Steps 20 % short (the pipeline's scale wrong by 1/1.25) and headings 57° off, started from
  // scale 1 and offset 0 with the uninformative offset prior 0 ± π.
  const WalkResult cal = solve_walk({});
  ASSERT_EQ(cal.scale.size(), 20u);
  for (std::size_t b = 0; b < cal.scale.size(); ++b) {
    // 5 % of the scale and 5° of the offset (each block averages 30 displacements against σ 5 m
    // positions, tied to its neighbours by the random walks: the offset's marginal σ is 1-1.3°, and
    // 4 σ ≈ 5° allows for the edge blocks, which have one neighbour); the marginal σ must cover the error.
    EXPECT_NEAR(cal.scale[b], 1.25, 0.05 * 1.25) << "block " << b;
    EXPECT_NEAR(cal.offset[b], 1.0, 5.0 * gnss::kPi / 180) << "block " << b;
    EXPECT_LT(std::fabs(cal.scale[b] - 1.25), 4.0 * cal.scale_sigma[b]) << "block " << b;
    EXPECT_LT(std::fabs(cal.offset[b] - 1.0), 4.0 * cal.offset_sigma[b]) << "block " << b;
    EXPECT_LT(cal.scale_sigma[b], 0.05);
  }
  // The paper's fixed factor takes the same displacements at face value: far worse.
  const WalkResult fixed = solve_walk({1.25, 1.0, 600, false});
  double worst_scale = 0, worst_offset = 0;
  for (std::size_t b = 0; b < cal.scale.size(); ++b) {
    worst_scale = std::max(worst_scale, std::fabs(cal.scale[b] / 1.25 - 1.0));
    worst_offset = std::max(worst_offset, std::fabs(cal.offset[b] - 1.0));
  }
  std::printf("calibrated: rmse %.2f m, worst block scale error %.2f %%, offset error %.2f deg; fixed factor: rmse %.2f m\n",
              cal.rmse_m, 100 * worst_scale, worst_offset * 180 / gnss::kPi, fixed.rmse_m);
  EXPECT_LT(cal.rmse_m, 0.5 * fixed.rmse_m) << "calibrated " << cal.rmse_m << " m, fixed " << fixed.rmse_m << " m";
  // With a right PDR the calibration stays at the neutral values.
  const WalkResult right = solve_walk({1.0, 0.0, 600, true});
  for (std::size_t b = 0; b < right.scale.size(); ++b) {
    EXPECT_NEAR(right.scale[b], 1.0, 0.05);
    EXPECT_NEAR(right.offset[b], 0.0, 5.0 * gnss::kPi / 180);
  }
}

TEST(PdrCalibration, DopplerSpeedHoldsTheScaleWhenTheGnssTrackShrinks) {
  // GNSS positions that cover 70 % of the walker's ground: the position differences alone fit the
  // stride scale to the shrunk motion (1.25 × 0.7 = 0.875 in the limit); the Doppler speed, which the
  // shrinkage does not touch, holds it at the truth. Bounds: 5 % (as the unshrunk recovery above)
  // with the speed factors, and at least 10 % low without them (halfway to the shrunk 0.875).
  const WalkResult pos_only = solve_walk({1.25, 1.0, 600, true, 0.7, false});
  const WalkResult speed = solve_walk({1.25, 1.0, 600, true, 0.7, true});
  ASSERT_EQ(speed.scale.size(), pos_only.scale.size());
  double mean_pos = 0, mean_speed = 0;
  for (std::size_t b = 0; b < speed.scale.size(); ++b) {
    mean_pos += pos_only.scale[b] / speed.scale.size();
    mean_speed += speed.scale[b] / speed.scale.size();
    EXPECT_NEAR(speed.scale[b], 1.25, 0.05 * 1.25) << "block " << b;
  }
  std::printf("GNSS track shrunk to 70 %%: stride scale (mean over blocks) %.3f from positions alone, %.3f with the "
              "Doppler speed (truth 1.25); rmse %.2f / %.2f m\n",
              mean_pos, mean_speed, pos_only.rmse_m, speed.rmse_m);
  EXPECT_LT(mean_pos, 0.9 * 1.25);
  EXPECT_LT(speed.rmse_m, pos_only.rmse_m);
}

TEST(PdrCalibration, DopplerStrideScaleModel) {
  // Two epochs 1 s apart moving at (1.2, 0.5) m/s East-North (1.3 m/s), velocity covariance
  // diag(0.01, 0.04, 0.09) m²/s² in ENU, a PDR path of 1.04 m: the speed without the noise power is
  // √(1.69 − 0.05), s = that / 1.04, and σ = ½ √(2 uᵀC u) / 1.04, uᵀC u = (1.44·0.01 + 0.25·0.04) / 1.69.
  const Eigen::Matrix3d M = enu_to_ecef();
  methods::MethodInput in;
  for (int k = 0; k < 2; ++k) {
    gnss::SppEpochResult e;
    e.time = gnss::GpsTime::from_week_tow(2300, 100.0 + k);
    e.status = gnss::SppStatus::Ok;
    e.position_ecef_m = kOrigin;
    e.has_velocity = true;
    e.velocity_ecef_mps = M * Eigen::Vector3d(1.2, 0.5, 0.3);
    e.velocity_cov_m2ps2 = M * Eigen::Vector3d(0.01, 0.04, 0.09).asDiagonal() * M.transpose();
    in.epochs.push_back(e);
  }
  methods::PdrDisplacement d;
  d.valid = true;
  d.distance_m = 1.04;
  in.pdr = {methods::PdrDisplacement{}, d};
  const methods::MethodConfig cfg;
  const methods::DopplerStrideScale r = methods::doppler_stride_scale(in, 1, cfg);
  ASSERT_TRUE(r.valid());
  EXPECT_NEAR(r.scale, std::sqrt(1.69 - 0.05) / 1.04, 1e-9);
  EXPECT_NEAR(r.sigma, 0.5 * std::sqrt(2.0 * (1.44 * 0.01 + 0.25 * 0.04) / 1.69) / 1.04, 1e-9);
  FactorGraph g;
  EXPECT_TRUE(methods::add_doppler_stride_scale_factor(g, in, 1, 0, {true, true}, cfg));
  EXPECT_FALSE(methods::add_doppler_stride_scale_factor(g, in, 1, 0, {false, true}, cfg));  // scale not estimated
  EXPECT_FALSE(methods::doppler_stride_scale(in, 0, cfg).valid());                            // no interval
  in.pdr[1].distance_m = 0.2;                                                                  // a standing walker
  EXPECT_FALSE(methods::doppler_stride_scale(in, 1, cfg).valid());
  in.pdr[1].distance_m = 1.04;
  in.epochs[0].velocity_ecef_mps = M * Eigen::Vector3d(0.3, 0.3, 0.0);  // slower than 0.5 m/s
  EXPECT_FALSE(methods::doppler_stride_scale(in, 1, cfg).valid());
  in.epochs[0].has_velocity = false;
  EXPECT_FALSE(methods::doppler_stride_scale(in, 1, cfg).valid());
}

TEST(PdrCalibration, HeadingOffsetPriorFromGnssCourse) {
  // Device-relative PDR headings rotated by −0.8 rad from the GNSS course: the prior's mean is 0.8.
  methods::MethodInput in;
  in.pdr_device_heading = true;
  const Eigen::Matrix3d M = enu_to_ecef();
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2300, 100.0);
  for (int k = 0; k < 200; ++k) {
    gnss::SppEpochResult e;
    e.time = t0 + static_cast<double>(k);
    e.status = gnss::SppStatus::Ok;
    e.position_ecef_m = kOrigin + M * square_enu(k);
    e.has_velocity = true;
    const Eigen::Vector3d d = square_enu(k + 0.5) - square_enu(k - 0.5);
    e.velocity_ecef_mps = M * (d + 0.2 * in_order(rng, n01, 1.0, 1.0, 0.0));
    in.epochs.push_back(e);
    methods::PdrDisplacement p;
    p.valid = k > 0;
    p.delta_enu_m = heading_rotation(-0.8) * d;
    p.enu_to_ecef = M;
    p.delta_ecef_m = M * p.delta_enu_m;
    in.pdr.push_back(p);
  }
  methods::MethodConfig cfg;
  const methods::HeadingOffsetPrior p = methods::heading_offset_prior(in, cfg);
  EXPECT_NEAR(p.mean_rad, 0.8, 0.05);
  EXPECT_LT(p.sigma_rad, 0.5);
  EXPECT_EQ(p.samples, 121);  // the epochs within 120 s of the first moving one (k = 1 .. 121)
  // Geographic headings: 0 ± pdr_heading_prior_sigma_rad whatever GNSS says.
  in.pdr_device_heading = false;
  const methods::HeadingOffsetPrior g = methods::heading_offset_prior(in, cfg);
  EXPECT_EQ(g.mean_rad, 0.0);
  EXPECT_EQ(g.sigma_rad, cfg.pdr_heading_prior_sigma_rad);
  // No GNSS velocity: 0 ± π.
  in.pdr_device_heading = true;
  for (auto& e : in.epochs) e.has_velocity = false;
  const methods::HeadingOffsetPrior none = methods::heading_offset_prior(in, cfg);
  EXPECT_EQ(none.samples, 0);
  EXPECT_EQ(none.sigma_rad, gnss::kPi);
}

TEST(PdrCalibration, DeviceHeadingsNeedTheHeadingOffset) {
  methods::MethodInput in;
  in.pdr.resize(2);
  in.pdr_device_heading = true;
  methods::MethodConfig cfg;
  using methods::Method;
  EXPECT_NO_THROW(methods::require_geographic_pdr(Method::FGO_PDR, in, cfg));
  EXPECT_NO_THROW(methods::require_geographic_pdr(Method::FGO_CV, in, cfg));  // no PDR at all
  for (Method m : {Method::EKF_PDR, Method::PDR}) {
    const std::string why = methods::pdr_heading_refusal(m, in, cfg);
    EXPECT_NE(why.find("relative to the device"), std::string::npos) << why;
  }
  for (const char* mode : {"none", "scale"}) {
    cfg.set("pdr_calibration", mode);
    try {
      methods::require_geographic_pdr(Method::FGO_PDR_CV_SMM, in, cfg);
      ADD_FAILURE() << mode << ": device-relative headings accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("pdr_calibration"), std::string::npos) << e.what();
    }
  }
  in.pdr_device_heading = false;
  EXPECT_NO_THROW(methods::require_geographic_pdr(Method::FGO_PDR, in, cfg));
  EXPECT_NO_THROW(methods::require_geographic_pdr(Method::EKF_PDR, in, cfg));
  EXPECT_THROW(cfg.set("pdr_calibration", "yes"), Error);
}
