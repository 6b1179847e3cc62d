// SPDX-License-Identifier: MIT
/// \file incremental_stream.cpp
/// The incremental smoother on a stream of epochs, as a phone app would feed it: at every epoch a
/// pedestrian's position and receiver clock bias are new variables, pseudoranges to the satellites
/// in view (paper eqs. (3)-(4), Huber kernel, one NLOS-like outlier every few epochs) and a PDR
/// displacement from the previous epoch (eq. (13)) are new factors, and one update() gives the
/// current estimate without re-solving the past. finish() then relinearises what is left, and the
/// smoothed track is compared with the filtered one. Exits non-zero unless the filtered track is
/// within 10 m RMS of truth and smoothing improves it.
///
///     incremental_stream        (no arguments; the measurements are simulated)

#include <canyon/factors.hpp>
#include <canyon/gnss/frames.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

int main() {
  using namespace canyon;
  const int epochs = 60;
  const double dt_s = 1.0, sigma_pr_m = 3.0, sigma_pdr_m = 0.3;
  const Eigen::Vector3d origin = gnss::geodetic_to_ecef({22.3 * gnss::kDegToRad, 114.17 * gnss::kDegToRad, 10.0});
  // Six satellites 20 000 km away, spread in azimuth and elevation (local East-North-Up).
  std::vector<Eigen::Vector3d> sats;
  for (int k = 0; k < 6; ++k) {
    const double az = k * 60.0 * gnss::kDegToRad, el = (20.0 + 10.0 * k) * gnss::kDegToRad;
    const Eigen::Vector3d dir(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    sats.push_back(gnss::enu_to_ecef(2.0e7 * dir, origin));
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);

  IncrementalSmoother smoother;
  std::vector<Eigen::Vector3d> truth;
  std::vector<double> filtered_error_m;
  // Initial values: the first epoch starts from the site, later ones from the last estimate.
  Eigen::Vector3d guess = origin;
  double clock_guess_m = 0.0;
  for (int t = 0; t < epochs; ++t) {
    const Eigen::Vector3d enu(1.2 * t, 8.0 * std::sin(0.05 * t), 0.0);  // walking east, weaving north
    truth.push_back(gnss::enu_to_ecef(enu, origin));
    const double clock_m = 5000.0 + 0.3 * t;  // receiver clock bias, drifting

    FactorGraph factors;
    for (std::size_t k = 0; k < sats.size(); ++k) {
      double pr_m = (sats[k] - truth[t]).norm() + clock_m + sigma_pr_m * n01(rng);
      if (t % 7 == 3 && k == 0) pr_m += 60.0;  // a reflected signal, taken by the Huber kernel
      if (t == 0 && k == 0) clock_guess_m = pr_m - (sats[k] - guess).norm();
      factors.add(PseudorangeFactor(position_key(t), clock_bias_key(t, 0), pr_m, sats[k], sigma_pr_m,
                                    RobustKernel::huber(1.345), /*sagnac=*/false));
    }
    if (t > 0) {
      const Eigen::Vector3d pdr_m = truth[t] - truth[t - 1] + sigma_pdr_m * Eigen::Vector3d(n01(rng), n01(rng), 0.0);
      factors.add(PdrFactor(position_key(t - 1), position_key(t), pdr_m, NoiseModel<3>::isotropic(sigma_pdr_m)));
    }
    Values values;
    values.insert(position_key(t), guess);
    values.insert(clock_bias_key(t, 0), Eigen::Matrix<double, 1, 1>(clock_guess_m));
    smoother.update(std::move(factors), values, t * dt_s);
    guess = smoother.estimate(position_key(t));
    clock_guess_m = smoother.estimate(clock_bias_key(t, 0))(0);
    filtered_error_m.push_back((guess - truth[t]).norm());
    if (t % 10 == 0)
      std::printf("epoch %2d: estimate %.1f m from truth, clock %.1f m\n", t, filtered_error_m.back(), clock_guess_m);
  }
  smoother.finish();

  double filtered_rms = 0.0, smoothed_rms = 0.0;
  for (int t = 0; t < epochs; ++t) {
    filtered_rms += filtered_error_m[t] * filtered_error_m[t];
    smoothed_rms += (smoother.estimate(position_key(t)) - truth[t]).squaredNorm();
  }
  filtered_rms = std::sqrt(filtered_rms / epochs);
  smoothed_rms = std::sqrt(smoothed_rms / epochs);
  std::printf("%d epochs, %zu factors: 3-D RMS error filtered %.2f m, smoothed %.2f m\n", epochs,
              smoother.num_factors(), filtered_rms, smoothed_rms);
  return filtered_rms < 10.0 && smoothed_rms < filtered_rms ? 0 : 1;  // smoothing uses the later epochs too
}
