// SPDX-License-Identifier: MIT
/// \file fgo_from_gnss_logger.cpp
/// Factor-graph positioning of an Android GnssLogger recording with canyon's readers and methods:
/// read the broadcast ephemerides (RINEX navigation) and the log's Raw measurements and IMU
/// records, order the epochs, turn the IMU into a PDR track, run single-point positioning per
/// epoch to prepare the input, then solve the whole recording as one graph: the paper's full
/// method FGO-PDR-CV-SMM when the log has an accelerometer, FGO (pseudorange and Doppler) when it
/// has not. Prints a few solutions and, given a truth file, the horizontal error statistics.
///
///     fgo_from_gnss_logger <gnss_log.txt> <nav.rnx> [truth.csv [max_rmse_m]]
///
/// Exits non-zero when fewer than half the epochs are solved, or when the horizontal RMSE against
/// the truth exceeds max_rmse_m (default 10 m).

// Target canyon::canyon; only the headers this program uses (canyon/canyon.hpp would bring the
// whole library: smoothers, simulator, streaming methods).
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/fgo.hpp>
#include <canyon/methods/prepare.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>

int main(int argc, char** argv) {
  using namespace canyon;
  if (argc < 3 || argc > 5) {
    std::fprintf(stderr, "usage: %s <gnss_log.txt> <nav.rnx> [truth.csv [max_rmse_m]]\n", argv[0]);
    return 2;
  }
  try {
    // 1. Read: ephemerides and Klobuchar coefficients, then the log, its epochs in time order.
    const io::RinexNavData nav = io::read_rinex_nav(argv[2]);
    io::AndroidLog log = io::read_android_gnss_log(argv[1]);
    io::sort_and_merge_epochs(log.log);
    std::printf("%s: %zu epochs; %s\n", argv[1], log.log.size(), io::summary(nav).c_str());

    // 2. PDR from the accelerometer and magnetometer (uncalibrated records where the log has them).
    const methods::MethodConfig config;  // the paper's settings
    const pdr::ImuLog& imu = log.imu_uncalibrated.accel_mps2.t_s.empty() ? log.imu : log.imu_uncalibrated;
    std::optional<pdr::PdrResult> pdr;
    if (!imu.accel_mps2.t_s.empty()) {
      pdr::PdrPipeline pipeline(methods::pdr_pipeline_settings(config));
      pdr = pipeline.run(imu);
      if (!pdr->report.plausibility.usable) pdr.reset();  // a refused series gives no PDR at all
    }

    // 3. Prepare: single-point positioning of every epoch gives the initial values and the
    //    corrected measurements; with PDR, the displacement between consecutive epochs.
    const gnss::SppSettings spp = methods::spp_settings(config, nav.header.gps_iono);
    const methods::MethodInput input = methods::prepare_input(log.log, nav.ephemerides, spp,
                                                              pdr ? &pdr->track : nullptr,
                                                              pdr ? &imu.accel_mps2 : nullptr);

    // 4. Solve the whole recording as one factor graph.
    const methods::Method method = input.has_imu() ? methods::Method::FGO_PDR_CV_SMM : methods::Method::FGO;
    const methods::MethodResult result = methods::run_fgo(input, method, config);
    std::printf("%s\n%s\n", methods::method_name(method), result.summary.c_str());

    // 5. Report.
    const std::size_t n = result.solutions.size();
    for (std::size_t k = 0; k < n; ++k) {
      if (k >= 3 && k + 3 < n) continue;
      const methods::EpochSolution& s = result.solutions[k];
      const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
      std::printf("%s  %-10s lat %.7f lon %.7f h %6.1f m  %2d measurements\n", s.time.to_string().c_str(),
                  methods::to_string(s.status), g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg, g.height_m,
                  s.num_sats);
    }
    const int solved = methods::count_status(result.solutions, methods::SolutionStatus::Ok);
    std::printf("%d of %zu epochs solved with GNSS\n", solved, n);
    if (n == 0 || 2 * static_cast<std::size_t>(solved) < n) return 1;
    if (argc < 4) return 0;
    const methods::ErrorStats e = methods::error_stats(result.solutions, io::read_truth(argv[3]));
    const double max_rmse_m = argc == 5 ? std::atof(argv[4]) : 10.0;
    std::printf("horizontal error: RMSE %.2f m (limit %.2f), mean %.2f m, max %.2f m, availability %.3f\n",
                e.rmse_m, max_rmse_m, e.mean_m, e.max_m, e.availability);
    return e.epochs_solved > 0 && e.rmse_m <= max_rmse_m ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
