// SPDX-License-Identifier: MIT
// The C/N0 pseudorange weighting (gnss::Cn0Weighting, SppWeighting::Cn0) against goGPS on real phone
// data: a σ model is right when the residuals it normalises have the same spread at every C/N0.

#include "spp_datasets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

namespace {

using namespace canyon;

TEST(Cn0Weighting, ThermalNoiseTermHalvesEvery3dB) {
  const gnss::Cn0Weighting w;
  const double f2 = w.floor_m * w.floor_m;
  for (double c : {20.0, 30.0, 40.0}) {
    const double ratio = (w.variance_m2(c) - f2) / (w.variance_m2(c + 10.0 * std::log10(2.0)) - f2);
    EXPECT_NEAR(ratio, 2.0, 1e-9) << c;  // DLL thermal noise: variance ∝ 1 / (C/N0), linear units
  }
  EXPECT_NEAR(std::sqrt(w.variance_m2(60.0)), w.floor_m, 0.01);
}

#if CANYON_SPP_HAVE_XZ

double robust_sigma(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double med = v[v.size() / 2];
  for (double& x : v) x = std::fabs(x - med);
  std::sort(v.begin(), v.end());
  return 1.4826 * v[v.size() / 2];
}

/// The errors of the Pixel 5's pseudoranges at the true horizontal position: per epoch, the
/// corrected pseudorange minus the range from the GSDC ground truth, less a receiver clock and a
/// height offset fitted to those differences by least squares (sin E times the offset: the GSDC
/// 2021 truth heights sit ~60 m above every solution's, so the height is not taken from the truth),
/// for every GPS measurement passing the masks in epochs with at least six, binned by C/N0 in
/// 2 dB-Hz steps. Independent of any weighting.
struct Cn0Bin {
  double cn0_dbhz;
  std::size_t n;
  double sigma_m;
};
std::vector<Cn0Bin> pixel5_error_bins() {
  const spp_test::Dataset d = spp_test::load_dataset("gsdc2021-pixel5-mtv");
  const auto res = gnss::solve_spp(d.log, d.nav.ephemerides, spp_test::settings_for(d));
  std::map<int, std::vector<double>> bins;
  struct Row {
    double diff, up, cn0;
  };
  std::vector<Row> rows;
  for (const auto& r : res) {
    const auto truth = d.truth(r.time);
    if (!truth || !r.has_position()) continue;
    rows.clear();
    for (const auto& m : r.measurements)
      if ((m.reject == gnss::MeasurementReject::None || m.reject == gnss::MeasurementReject::Outlier) &&
          m.sat.system == gnss::System::GPS && std::isfinite(m.corrected_pseudorange_m) && std::isfinite(m.cn0_dbhz))
        rows.push_back({m.corrected_pseudorange_m - gnss::modelled_range_m(m, *truth), std::sin(m.elevation_rad), m.cn0_dbhz});
    if (rows.size() < 6) continue;
    // least squares for (clock, height offset): diff = clock - up * offset + error
    double n = 0, su = 0, suu = 0, sd = 0, sud = 0;
    for (const Row& x : rows) {
      n += 1;
      su += x.up;
      suu += x.up * x.up;
      sd += x.diff;
      sud += x.up * x.diff;
    }
    const double det = n * suu - su * su;
    if (!(det > 1e-6)) continue;
    const double clock = (suu * sd - su * sud) / det, slope = (n * sud - su * sd) / det;
    for (const Row& x : rows)
      bins[static_cast<int>(std::floor(x.cn0 / 2.0)) * 2].push_back(x.diff - clock - slope * x.up);
  }
  std::vector<Cn0Bin> out;
  for (auto& [b, v] : bins)
    if (v.size() >= 200) out.push_back({b + 1.0, v.size(), robust_sigma(v)});
  return out;
}

TEST(Cn0Weighting, MatchesThePixel5ErrorsAtTheTruth) {
  const std::vector<Cn0Bin> bins = pixel5_error_bins();
  ASSERT_GE(bins.size(), 6u);
  const gnss::Cn0Weighting w;
  const gnss::GoGpsWeighting g;
  // the model's floor and noise that fit these bins best (log σ, weighted by count), for the record
  double best = HUGE_VAL, bf = 0, bn = 0;
  for (int i = 10; i < 100; ++i)
    for (int j = 300; j < 700; ++j) {
      const double f = 0.05 * i, n = std::pow(10.0, 0.005 * j);
      double e = 0;
      for (const Cn0Bin& b : bins) {
        const double r = 0.5 * std::log(f * f + n * n * std::pow(10.0, -b.cn0_dbhz / 10.0)) - std::log(b.sigma_m);
        e += static_cast<double>(b.n) * r * r;
      }
      if (e < best) best = e, bf = f, bn = n;
    }
  std::printf("Pixel 5 pseudorange errors at the truth: C/N0 (dB-Hz), count, robust sigma (m), Cn0Weighting sigma, "
              "goGPS sigma0 = 1 m at 45 deg\n");
  for (const Cn0Bin& b : bins)
    std::printf("  %.0f  %zu  %.2f  %.2f  %.2f\n", b.cn0_dbhz, b.n, b.sigma_m, std::sqrt(w.variance_m2(b.cn0_dbhz)),
                g.sigma_m(b.cn0_dbhz, 45.0 * gnss::kDegToRad));
  std::printf("  best fit: floor_m = %.2f, noise_m = %.0f\n", bf, bn);
  for (const Cn0Bin& b : bins) {
    if (b.cn0_dbhz < 20 || b.cn0_dbhz > 44) continue;
    // within 30 %: the bins' own sampling error is a few per cent; the rest is the model's form
    EXPECT_NEAR(std::sqrt(w.variance_m2(b.cn0_dbhz)) / b.sigma_m, 1.0, 0.3) << b.cn0_dbhz << " dB-Hz";
  }
  // How much weaker signals err than strong ones: the C/N0 model's ratio within a tenth of the
  // errors' own on a log scale, goGPS's (same elevation) off by far more
  const Cn0Bin& weak = bins.front();
  const Cn0Bin& strong = bins[bins.size() - 2];
  const double observed = std::log(weak.sigma_m / strong.sigma_m);
  const double model = 0.5 * std::log(w.variance_m2(weak.cn0_dbhz) / w.variance_m2(strong.cn0_dbhz));
  const double gogps = std::log(g.sigma_m(weak.cn0_dbhz, 0.8) / g.sigma_m(strong.cn0_dbhz, 0.8));
  std::printf("  log error ratio %.0f to %.0f dB-Hz: errors %.2f, Cn0Weighting %.2f, goGPS %.2f\n", weak.cn0_dbhz,
              strong.cn0_dbhz, observed, model, gogps);
  EXPECT_LT(std::fabs(model - observed), 0.5 * std::fabs(gogps - observed));
}

#endif  // CANYON_SPP_HAVE_XZ

}  // namespace
