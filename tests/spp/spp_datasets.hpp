// SPDX-License-Identifier: MIT
#pragma once
/// \file spp_datasets.hpp
/// The datasets the SPP tests and spp_compare run on: where the observation and navigation files
/// are, how they are read, what the reference position is, and the error statistics (horizontal
/// error in the local ENU frame at the reference) shared by the tests and the comparison with
/// RTKLIB's rnx2rtkp.

#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/util/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace canyon::spp_test {

inline std::string data_dir() { return CANYON_DATA_DIR; }
inline std::string xz_dir() { return CANYON_SPP_XZ_DIR; }

/// One dataset, loaded: observations, ephemerides, iono coefficients and the reference.
struct Dataset {
  std::string name;
  std::string obs_path;                  ///< RINEX obs (for rnx2rtkp too) or Android log
  std::vector<std::string> nav_paths;
  bool android = false;
  gnss::ObservationLog log;
  io::RinexNavData nav;
  /// Reference ECEF at an epoch time (nothing: no reference then).
  std::function<std::optional<Eigen::Vector3d>(const gnss::GpsTime&)> truth;
  std::string truth_note;
  std::vector<bool> systems_in_nav = std::vector<bool>(gnss::kNumSystems, false);
};

inline Eigen::Vector3d llh_deg_to_ecef(double lat_deg, double lon_deg, double h_m) {
  return gnss::geodetic_to_ecef({lat_deg * gnss::kDegToRad, lon_deg * gnss::kDegToRad, h_m});
}

/// Static reference: the same point at every epoch.
inline std::function<std::optional<Eigen::Vector3d>(const gnss::GpsTime&)> fixed(const Eigen::Vector3d& p) {
  return [p](const gnss::GpsTime&) -> std::optional<Eigen::Vector3d> { return p; };
}

/// Names of the datasets, in the order of docs/results.md.
inline std::vector<std::string> dataset_names() {
  return {"nagoya-septentrio-static", "polyu-ublox-static", "geonet-0759", "geonet-3040",
          "google-demo-2016-06-30", "google-demo-2016-08-22", "gsdc2021-pixel5-mtv"};
}

/// Loads one dataset by name (canyon::Error for an unknown name or a missing file).
inline Dataset load_dataset(const std::string& name) {
  Dataset d;
  d.name = name;
  const std::string D = data_dir() + "/";
  auto read_rinex = [&](const std::string& obs) {
    d.obs_path = obs;
    io::RinexObsFile f = io::read_rinex_obs(obs);
    d.log = std::move(f.log);
    return f.header;
  };
  auto read_nav = [&](std::vector<std::string> paths) {
    d.nav_paths = paths;
    d.nav = io::read_rinex_nav(paths[0]);
    for (std::size_t i = 1; i < paths.size(); ++i) d.nav.merge(io::read_rinex_nav(paths[i]));
    for (int s = 0; s < gnss::kNumSystems; ++s) d.systems_in_nav[s] = d.nav.records[s] > 0;
  };
  if (name == "nagoya-septentrio-static") {
    read_rinex(xz_dir() + "/rover.obs");
    read_nav({D + "nagoya-septentrio-static/base.nav"});
    // rover_position.txt: "lat lon h" (deg, deg, m ellipsoidal) of the antenna from the MatRTKLIB RTK fix.
    const std::string txt = io::read_text_file(D + "nagoya-septentrio-static/rover_position.txt");
    double lat = 0, lon = 0, h = 0;
    if (std::sscanf(txt.c_str(), "%lf %lf %lf", &lat, &lon, &h) != 3) throw Error("rover_position.txt unreadable");
    d.truth = fixed(llh_deg_to_ecef(lat, lon, h));
    d.truth_note = "rover_position.txt (RTK-fixed, cm)";
  } else if (name == "polyu-ublox-static") {
    const std::string base = D + "polyu-ublox-static/COM6___9600_250916_020025_blockz";
    read_rinex(base + ".obs");
    read_nav({base + ".nav"});
    // Reference: component-wise median of the bundled RTKLIB (RTKPOST-EX 2.5.0) single-point
    // solution of the same file; not a surveyed point (the antenna is static).
    const io::PosFile pos = io::read_rtklib_pos(base + ".pos");
    Eigen::Vector3d med;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> v;
      for (const auto& r : pos.records) v.push_back(r.ecef_m[k]);
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      med[k] = v[v.size() / 2];
    }
    d.truth = fixed(med);
    d.truth_note = "median of the bundled RTKLIB SPP .pos (not surveyed)";
  } else if (name == "geonet-0759" || name == "geonet-3040") {
    const std::string st = name.substr(7);
    const io::RinexObsHeader h = read_rinex(D + "rtklib-testdata/" + st + "0920.05o");
    read_nav({D + "rtklib-testdata/" + st + "0920.05n"});
    d.truth = fixed(*h.approx_position_ecef_m);
    d.truth_note = "RINEX header APPROX POSITION XYZ (GSI coordinates, cm)";
  } else if (name == "google-demo-2016-06-30" || name == "google-demo-2016-08-22") {
    d.android = true;
    const bool first = name == "google-demo-2016-06-30";
    d.obs_path = D + "google-demo-logs/pseudoranges_log_" +
                 std::string(first ? "2016_06_30_21_26_07" : "2016_08_22_14_45_50") + ".txt";
    io::AndroidLog a = io::read_android_gnss_log(d.obs_path);
    d.log = std::move(a.log);
    read_nav({D + "google-demo-logs/" + std::string(first ? "hour1820.16n" : "hour2350.16n")});
    // gps-measurement-tools ProcessGnssMeasScript.m: param.llaTrueDegDegM = [37.422578, -122.081678, -28].
    d.truth = fixed(llh_deg_to_ecef(37.422578, -122.081678, -28.0));
    d.truth_note = "ProcessGnssMeasScript.m llaTrueDegDegM (survey quality unknown)";
  } else if (name == "gsdc2021-pixel5-mtv") {
    read_rinex(xz_dir() + "/Pixel5_GnssLog.21o");
    // GPS broadcast ephemerides of 2021 DOY 118 (CDDIS brdc; the same GPS records as the drive's
    // hour1180.21n for 18:00-24:00 GPST). The obs file also has GLONASS and Galileo, without nav here.
    read_nav({D + "gsdc-excerpts/rinex/nav/brdc1180.21n"});
    const io::TruthTrack t = io::read_truth(D + "gsdc2021-pixel5/ground_truth.csv");
    std::vector<io::TruthPoint> pts = t.points;
    d.truth = [pts](const gnss::GpsTime& tt) -> std::optional<Eigen::Vector3d> {
      // Linear interpolation between the 1 Hz NovAtel SPAN points bracketing tt (within 1.5 s).
      auto it = std::lower_bound(pts.begin(), pts.end(), tt,
                                 [](const io::TruthPoint& p, const gnss::GpsTime& x) { return p.time < x; });
      if (it != pts.end() && std::fabs(it->time - tt) < 1e-3) return it->ecef_m;
      if (it == pts.begin() || it == pts.end()) return std::nullopt;
      const io::TruthPoint& b = *it;
      const io::TruthPoint& a = *(it - 1);
      const double dt = b.time - a.time;
      if (dt > 1.5) return std::nullopt;
      const double f = (tt - a.time) / dt;
      return Eigen::Vector3d(a.ecef_m + f * (b.ecef_m - a.ecef_m));
    };
    d.truth_note = "GSDC ground_truth.csv (NovAtel SPAN, interpolated)";
  } else {
    throw Error("unknown SPP dataset " + name);
  }
  return d;
}

/// SPP settings for a dataset: the paper's masks and weighting, the systems that have ephemerides.
inline gnss::SppSettings settings_for(const Dataset& d) {
  gnss::SppSettings s;
  s.klobuchar = d.nav.header.gps_iono;
  for (int k = 0; k < gnss::kNumSystems; ++k) s.use_system[k] = s.use_system[k] && d.systems_in_nav[k];
  return s;
}

/// Error statistics over a set of epochs.
struct ErrorStats {
  std::size_t epochs = 0;          ///< epochs in the input
  std::size_t with_solution = 0;   ///< epochs with an accepted position
  std::size_t with_truth = 0;      ///< of those, with a reference
  std::size_t eligible = 0;        ///< epochs with >= 4 usable satellites (canyon's prepare_epoch)
  double h_rmse_m = NAN, h_mean_m = NAN, h_max_m = NAN, h_p95_m = NAN;
  double v_rmse_m = NAN;
  void add(const Eigen::Vector3d& enu) {
    h_.push_back(std::hypot(enu.x(), enu.y()));
    v_.push_back(enu.z());
  }
  void finish() {
    with_truth = h_.size();
    if (h_.empty()) return;
    double s2 = 0, s = 0, m = 0, v2 = 0;
    for (std::size_t i = 0; i < h_.size(); ++i) {
      s2 += h_[i] * h_[i];
      s += h_[i];
      m = std::max(m, h_[i]);
      v2 += v_[i] * v_[i];
    }
    const double n = static_cast<double>(h_.size());
    h_rmse_m = std::sqrt(s2 / n);
    h_mean_m = s / n;
    h_max_m = m;
    v_rmse_m = std::sqrt(v2 / n);
    std::vector<double> sorted = h_;
    std::sort(sorted.begin(), sorted.end());
    h_p95_m = sorted[static_cast<std::size_t>(std::min(n - 1.0, std::floor(0.95 * (n - 1.0) + 0.5)))];
  }
  const std::vector<double>& horizontal() const { return h_; }

 private:
  std::vector<double> h_, v_;
};

/// Epoch key for matching solutions of different programs: GPS time rounded to 0.1 s. RTKLIB stamps
/// its solutions with the receiver time corrected by the estimated clock (PolyU: 02:00:54.006 in the
/// file, 02:00:54.000 in the .pos), and every dataset here is at 1 Hz or slower.
inline long long epoch_key(const gnss::GpsTime& t) { return (t.to_gps_nanos() + 50000000) / 100000000; }

/// Statistics of canyon's SPP results against the dataset's reference: every epoch with a position
/// (or only those that passed the checks), optionally only epochs whose key is in `only`.
inline ErrorStats evaluate(const Dataset& d, const std::vector<gnss::SppEpochResult>& res, bool checked_only = false,
                           const std::set<long long>* only = nullptr) {
  ErrorStats st;
  st.epochs = res.size();
  for (const auto& r : res) {
    if (r.num_usable >= 4) ++st.eligible;
    if (checked_only ? !r.passed_checks() : !r.has_position()) continue;
    if (only && !only->count(epoch_key(r.time))) continue;
    ++st.with_solution;
    const auto t = d.truth(r.time);
    if (!t || !t->allFinite()) continue;
    st.add(gnss::ecef_to_enu(r.position_ecef_m, *t));
  }
  st.finish();
  return st;
}

/// Statistics of an RTKLIB .pos against the dataset's reference (epochs = the dataset's epochs).
inline ErrorStats evaluate_pos(const Dataset& d, const io::PosFile& pos, const std::set<long long>* only = nullptr) {
  ErrorStats st;
  st.epochs = d.log.size();
  for (const auto& r : pos.records) {
    if (only && !only->count(epoch_key(r.t))) continue;
    ++st.with_solution;
    const auto t = d.truth(r.t);
    if (!t || !t->allFinite() || !r.ecef_m.allFinite()) continue;
    st.add(gnss::ecef_to_enu(r.ecef_m, *t));
  }
  st.finish();
  return st;
}

}  // namespace canyon::spp_test
