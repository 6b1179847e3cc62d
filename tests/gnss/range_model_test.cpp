// SPDX-License-Identifier: MIT
// The one range / range-rate model (gnss/range_model.hpp): the Sagnac term against a value worked
// out by hand, against the exact Earth rotation during the light time, the range rate against a
// numerical time derivative of the range, every Jacobian against central differences, and each
// system's own Earth rotation rate in the prepared-measurement overloads.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/spp_measurements.hpp>

using namespace canyon::gnss;

namespace {
// A receiver on the equator at the prime meridian and a GPS-like satellite (radius 26 287 km,
// 20 200 km up at the sub-satellite point; elevation > 0 at the receiver).
const Eigen::Vector3d kRx(6378137.0, 0.0, 0.0);
const Eigen::Vector3d kSat(15000000.0, 21000000.0, 5000000.0);

// Central-difference gradient of f at x with step h.
template <class F>
RangeJacobian numeric_gradient(F f, const Eigen::Vector3d& x, double h) {
  RangeJacobian g;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return g;
}
}  // namespace

TEST(RangeModel, SagnacTermMatchesHandComputedValue) {
  // s = ω_E (x_s y_r − y_s x_r) / c = 7.2921151467e-5 · (15e6 · 0 − 21e6 · 6 378 137) / 299 792 458
  //   = −7.2921151467e-5 · 1.33940877e14 / 299 792 458 = −32.579 615 39 m (40-digit decimal arithmetic).
  EXPECT_NEAR(sagnac_correction_m(kSat, kRx, kGpsOmegaE_radps), -32.57961539292565, 1e-9);
  // GLONASS's ω_E = 7.292115e-5: −32.579 614 74 m, 0.655 µm less.
  EXPECT_NEAR(sagnac_correction_m(kSat, kRx, kGloOmegaE_radps), -32.57961473750134, 1e-9);
  // ‖p^s − p_r‖ = 23 245 139.741 261 376 m by hand; the range adds the Sagnac term.
  EXPECT_NEAR(geometric_range_m(kSat, kRx, kGpsOmegaE_radps), 23245139.741261376 - 32.57961539292565, 1e-6);
  EXPECT_NEAR(geometric_range_m(kSat, kRx, 0.0), 23245139.741261376, 1e-6);
  // The textbook bound: at most ω_E/c · 26 560 km · 6 378 km = 41.2 m for a GPS orbit.
  EXPECT_LT(std::fabs(sagnac_correction_m(kSat, kRx)), 41.3);
}

TEST(RangeModel, SagnacIsFirstOrderEarthRotationDuringLightTime) {
  // The exact range: rotate the transmit-frame satellite by ω_E τ about Z into the receive frame,
  // τ = range / c, iterated. The first-order Sagnac term must agree to < 1 mm (the neglected terms
  // are O(r (ω_E τ)²) ≈ 0.6 mm at most), and the range without it must not (the term is 11-31 m at
  // these longitudes; it vanishes at longitude 0, where the satellite and receiver share a meridian).
  for (double lon_deg : {-60.0, -20.0, 35.0, 70.0}) {
    const double lon = lon_deg * kDegToRad;
    const Eigen::Vector3d sat = 26.56e6 * Eigen::Vector3d(std::cos(lon) * 0.8, std::sin(lon) * 0.8, 0.6);
    double tau = 0.07;
    double exact = 0.0;
    for (int i = 0; i < 5; ++i) {
      exact = (rotate_earth(sat, tau, kGpsOmegaE_radps) - kRx).norm();
      tau = exact / kSpeedOfLight_mps;
    }
    EXPECT_NEAR(geometric_range_m(sat, kRx, kGpsOmegaE_radps), exact, 1e-3) << "longitude " << lon_deg;
    EXPECT_GT(std::fabs(geometric_range_m(sat, kRx, 0.0) - exact), 1.0) << "longitude " << lon_deg;
  }
}

TEST(RangeModel, RangeRateIsTimeDerivativeOfRange) {
  // Straight-line motion of both ends; h = 0.1 s: rounding 2.3e7 m · 1e-16 / 0.2 s ≈ 1e-8 m/s,
  // truncation ρ''' h² / 6 with ρ''' ~ |u|³ / r² ≈ 1e-4 m/s³ gives 2e-7 m/s.
  const Eigen::Vector3d v_sat(-1200.0, -1500.0, 3100.0), v_rx(12.0, -25.0, 3.0);
  for (double omega : {kGpsOmegaE_radps, kBdsOmegaE_radps, 0.0}) {
    auto range = [&](double t) { return geometric_range_m(kSat + v_sat * t, kRx + v_rx * t, omega); };
    const double h = 0.1;
    const double numeric = (range(h) - range(-h)) / (2.0 * h);
    EXPECT_NEAR(geometric_range_rate_mps(kSat, v_sat, kRx, v_rx, omega), numeric, 1e-6);
  }
  // The Sagnac rate is a few mm/s and its sign matters: the model without it is off.
  auto range = [&](double t) { return geometric_range_m(kSat + v_sat * t, kRx + v_rx * t); };
  const double numeric = (range(0.1) - range(-0.1)) / 0.2;
  EXPECT_GT(std::fabs(geometric_range_rate_mps(kSat, v_sat, kRx, v_rx, 0.0) - numeric), 1e-3);
}

TEST(RangeModel, JacobiansMatchNumericalDifferentiation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double omega : {kGpsOmegaE_radps, kGloOmegaE_radps, kBdsOmegaE_radps, 0.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d sat = 2.6e7 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d sat_v = 3900.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d rx = 6.37e6 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d rx_v(30.0 * u(rng), 30.0 * u(rng), 5.0 * u(rng));

      // Range: entries O(1); step 0.1 m, rounding 3e7 · 1e-16 / 0.2 = 1.5e-8.
      RangeJacobian H;
      const double r = geometric_range_m(sat, rx, omega, &H);
      EXPECT_DOUBLE_EQ(r, geometric_range_m(sat, rx, omega));
      const RangeJacobian Hn = numeric_gradient([&](const Eigen::Vector3d& x) { return geometric_range_m(sat, x, omega); }, rx, 0.1);
      EXPECT_LT((H - Hn).cwiseAbs().maxCoeff(), 1e-7) << "omega " << omega << " trial " << trial;

      // Range rate: ∂/∂p entries O(|u| / r) ~ 1e-4, step 1 m, rounding 5e3 · 1e-16 / 2 ≈ 3e-13;
      // ∂/∂v entries O(1), the model is linear in v.
      RangeJacobian Hp, Hv;
      const double rr = geometric_range_rate_mps(sat, sat_v, rx, rx_v, omega, &Hp, &Hv);
      EXPECT_DOUBLE_EQ(rr, geometric_range_rate_mps(sat, sat_v, rx, rx_v, omega));
      const RangeJacobian Hpn = numeric_gradient(
          [&](const Eigen::Vector3d& x) { return geometric_range_rate_mps(sat, sat_v, x, rx_v, omega); }, rx, 1.0);
      const RangeJacobian Hvn = numeric_gradient(
          [&](const Eigen::Vector3d& x) { return geometric_range_rate_mps(sat, sat_v, rx, x, omega); }, rx_v, 0.1);
      EXPECT_LT((Hp - Hpn).cwiseAbs().maxCoeff(), 1e-10) << "omega " << omega << " trial " << trial;
      EXPECT_LT((Hv - Hvn).cwiseAbs().maxCoeff(), 1e-9) << "omega " << omega << " trial " << trial;
      // The Sagnac parts are in the Jacobians: ∂ρ/∂p_r differs from −e_LOSᵀ by ω_E/c (−y^s, x^s, 0).
      const RangeJacobian e = -(sat - rx).normalized().transpose();
      EXPECT_NEAR(H(0) - e(0), -omega / kSpeedOfLight_mps * sat.y(), 1e-15);
      EXPECT_NEAR(H(1) - e(1), omega / kSpeedOfLight_mps * sat.x(), 1e-15);
      EXPECT_NEAR(H(2) - e(2), 0.0, 1e-15);
    }
  }
}

TEST(RangeModel, PreparedMeasurementUsesItsSystemsEarthRate) {
  PreparedMeasurement m;
  m.satellite.position_m = kSat;
  m.satellite.velocity_mps = Eigen::Vector3d(-1200.0, -1500.0, 3100.0);
  const Eigen::Vector3d v_rx(1.0, 2.0, 0.5);
  for (System s : {System::GPS, System::GLONASS, System::Galileo, System::BeiDou, System::QZSS}) {
    m.sat = SatId{s, 1};
    const double w = earth_rotation_rate(s);
    RangeJacobian H, Hp, Hv, Hp_ref, Hv_ref;
    EXPECT_EQ(modelled_range_m(m, kRx, &H), geometric_range_m(kSat, kRx, w));
    EXPECT_EQ(modelled_range_rate_mps(m, kRx, v_rx, &Hp, &Hv),
              geometric_range_rate_mps(kSat, m.satellite.velocity_mps, kRx, v_rx, w, &Hp_ref, &Hv_ref));
    EXPECT_EQ(Hp, Hp_ref);
    EXPECT_EQ(Hv, Hv_ref);
  }
  // GLONASS and BeiDou (7.292115e-5 rad/s) against GPS (7.2921151467e-5): 1.467e-12 rad/s, which
  // moves this satellite's range by 0.655 µm (hand value above), never a millimetre.
  m.sat = SatId{System::GPS, 1};
  const double gps = modelled_range_m(m, kRx);
  m.sat = SatId{System::GLONASS, 1};
  // Tolerance: the ranges' rounding (23 245 km · 2.2e-16 ≈ 5e-9 m).
  EXPECT_NEAR(modelled_range_m(m, kRx) - gps, 6.5542431544e-7, 1e-8);
  m.sat = SatId{System::BeiDou, 1};
  EXPECT_NEAR(modelled_range_m(m, kRx) - gps, 6.5542431544e-7, 1e-8);
}
