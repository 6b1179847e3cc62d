// SPDX-License-Identifier: MIT
#pragma once
/// \file settings.hpp
/// Every parameter of a simulated scenario, with defaults that give a Hong Kong pedestrian with a
/// mid-range Android phone (docs/simulator.md explains each and where its value comes from).
/// `scenario_preset("campus" | "dense-urban" | "open-sky", nav_path)` fills a complete scenario.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/util/error.hpp>

namespace canyon::sim {

/// A corner of the walked path (local East/North metres); the walker pauses `stop_s` there.
struct Waypoint {
  double east_m = 0.0, north_m = 0.0;
  double stop_s = 0.0;
};

enum class PhonePlacement { hand, pocket };

struct ScenarioSettings {
  std::string name = "campus";
  std::uint64_t seed = 1;
  /// RINEX 3 (or 2) navigation file: satellites, clocks and Klobuchar coefficients come from it.
  std::string nav_path;
  /// First GNSS epoch (true GPS time) and length. The default lies inside the bundled Nagoya nav
  /// file's validity (2024-06-24, GPS toe 08:00-10:00, Galileo/BeiDou/GLONASS 08:00-08:30).
  gnss::GpsTime start = gnss::GpsTime::from_calendar(2024, 6, 24, 8, 20, 0.0);
  double duration_s = 300.0;

  struct Site {
    double lat_deg = 22.3045, lon_deg = 114.1796;  ///< local ENU origin (Hong Kong, Hung Hom)
    double ground_height_m = 5.0;                  ///< WGS-84 ellipsoidal height of the ground
  } site;

  struct City {
    std::string preset = "campus";  ///< "campus", "dense-urban", "open-sky" or "file"
    std::string building_file;      ///< with preset "file" (format: city.hpp read_buildings)
    double street_width_m = 22.0;   ///< dense-urban: facade to facade
    double street_azimuth_deg = -15.0;
    double min_height_m = 20.0, max_height_m = 150.0;
  } city;

  struct Walk {
    std::vector<Waypoint> path;  ///< empty: the preset's path
    double speed_min_mps = 1.1, speed_max_mps = 1.5;  ///< per leg, uniform
    /// Cadence rises with speed (linear from min to max speed), steps per second.
    double cadence_at_min_hz = 1.8, cadence_at_max_hz = 2.0;
    double still_start_s = 5.0, still_end_s = 5.0;  ///< standing before the first / after the last step
    /// Constant of Weinberg's model, eq. (10), that ties the vertical bounce to the stride:
    /// peak-to-peak a_V = (stride / k)^4. The paper's 0.713 (kPaperK): a walker unlike the hand-held
    /// one canyon's PDR default K = 0.57 was fitted on (stride_length.hpp), so the PDR's steps are
    /// 20 % short and the FGO-PDR methods' stride scale (about 1.25) has something to find.
    double weinberg_k = 0.713;
    double stride_variability = 0.03;  ///< per-step relative 1-sigma of the bounce
    double corner_smoothing_s = 1.0;   ///< moving average of the path (rounds corners, eases stops)
    PhonePlacement placement = PhonePlacement::hand;
    double phone_height_hand_m = 1.2, phone_height_pocket_m = 0.8;
  } walk;

  struct Imu {
    double accel_rate_hz = 50.0, mag_rate_hz = 10.0;  ///< 10 Hz mag keeps a 5-min log under ~3 MB; heading needs no more
    double accel_noise_mps2 = 0.04, accel_bias_mps2 = 0.05;  ///< white 1-sigma; per-axis constant bias 1-sigma
    double mag_noise_ut = 0.4, mag_hard_iron_ut = 25.0;      ///< white; hard-iron bias 1-sigma per axis
    double mag_bias_estimate_error_ut = 0.5;  ///< UncalMag bias column = hard iron + this error
    /// Earth field (IGRF-13 at Hong Kong, 2024): horizontal, downward, declination (east positive).
    double field_horizontal_ut = 38.8, field_down_ut = 23.8, declination_deg = -3.2;
    /// Local disturbances (steel, cars): amplitude near a facade, e-folding distance, background.
    double disturbance_near_ut = 6.0, disturbance_decay_m = 6.0, disturbance_background_ut = 1.0;
    double hand_pitch_deg = 35.0, hand_yaw_offset_deg = 0.0, attitude_wobble_deg = 3.0;
    double pocket_pitch_deg = 85.0, pocket_yaw_offset_deg = 90.0, pocket_swing_deg = 8.0;
  } imu;

  struct Gnss {
    std::vector<gnss::System> systems = {gnss::System::GPS, gnss::System::GLONASS, gnss::System::Galileo,
                                         gnss::System::BeiDou, gnss::System::QZSS};
    bool dual_frequency = false;      ///< add GPS/QZSS L5 and Galileo E5a
    double rate_hz = 1.0;
    double elevation_mask_deg = 5.0;  ///< phones track down to ~5 deg
    // C/N0 (dB-Hz): LOS = min + (max - min) sin(el) + per-satellite offset; NLOS: minus a loss.
    double cn0_los_min_dbhz = 33.0, cn0_los_max_dbhz = 45.0;
    double cn0_satellite_sigma_db = 1.5, cn0_noise_db = 1.0;
    double cn0_l5_offset_db = -2.0;
    double cn0_beidou_offset_db = -1.0;
    double nlos_loss_min_db = 8.0, nlos_loss_max_db = 18.0;
    double tracking_threshold_dbhz = 17.0;  ///< weaker signals are lost
    // Code: white sigma = code_sigma_at_45 10^((45 - C/N0) / 20), capped; multipath: Gauss-Markov
    // sigma = multipath_sigma_at_45 10^((45 - C/N0) / 20) / max(sin el, 0.1), x2 where a facade reflection also arrives.
    double code_sigma_at_45_m = 1.5, code_sigma_max_m = 30.0;
    double multipath_sigma_at_45_m = 0.4, multipath_tau_s = 5.0;
    double nlos_extra_sigma_m = 2.0;  ///< added white noise on NLOS code
    // Doppler (pseudorange rate): white sigma = doppler_sigma_at_45 10^((45 - C/N0) / 20), capped.
    double doppler_sigma_at_45_mps = 0.08, doppler_sigma_max_mps = 1.0;
    double nlos_doppler_extra_sigma_mps = 0.1;
    // Receiver clock: offset, drift (random walk), as left in the pseudoranges by the phone.
    double clock_offset_max_ns = 300.0;   ///< initial offset uniform in +-
    double clock_drift_sigma_nsps = 20.0;  ///< initial drift 1-sigma (ns/s)
    double clock_drift_walk_nsps_per_sqrt_s = 0.05;
    bool ionosphere = true, troposphere = true;
  } gnss;

  struct Output {
    bool signals_csv = true;  ///< per-signal truth (LOS/NLOS, extra delay, errors) for analysis
    bool steps_csv = true;
    bool rinex_obs = false;   ///< also observations.rnx (RINEX 3.04: code, Doppler, C/N0)
  } output;
};

/// A complete scenario by name: "campus" (PolyU-like campus loop, 5 min), "dense-urban" (straight
/// street between tall buildings, Mong Kok-like, 5 min), "open-sky" (campus path, no buildings).
inline ScenarioSettings scenario_preset(const std::string& name, const std::string& nav_path, std::uint64_t seed = 1) {
  ScenarioSettings s;
  s.name = name;
  s.seed = seed;
  s.nav_path = nav_path;
  // The paper's phone logged GPS + BeiDou; the presets add Galileo and QZSS (Hong Kong sees both).
  // GLONASS is simulated too when listed (it would push the campus log over ~3 MB).
  s.gnss.systems = {gnss::System::GPS, gnss::System::Galileo, gnss::System::BeiDou, gnss::System::QZSS};
  if (name == "campus" || name == "open-sky") {
    s.city.preset = name;
    // Loop around the central block (|e| = 75, |n| = 50), a stop at two corners.
    s.walk.path = {{-75, -50, 0}, {75, -50, 8}, {75, 50, 0}, {-75, 50, 6}, {-75, -30, 0}};
  } else if (name == "dense-urban") {
    s.city.preset = "dense-urban";
    s.site.lat_deg = 22.3193;  // Mong Kok, Nathan Road
    s.site.lon_deg = 114.1694;
    // Along the east sidewalk (4 m from the facade) of a street at azimuth -15 deg, one stop at a crossing.
    const double az = s.city.street_azimuth_deg * 3.14159265358979323846 / 180.0;
    const double off = s.city.street_width_m / 2 - 4.0;
    auto at = [&](double along, double stop) {
      return Waypoint{along * std::sin(az) + off * std::cos(az), along * std::cos(az) - off * std::sin(az), stop};
    };
    s.walk.path = {at(-170, 0), at(-40, 15), at(170, 0)};
  } else {
    throw Error("scenario_preset: unknown scenario '" + name + "' (campus, dense-urban, open-sky)");
  }
  return s;
}

}  // namespace canyon::sim
