// SPDX-License-Identifier: MIT
#pragma once
/// \file method_config.hpp
/// Every parameter of the methods in one place, with the paper's values as defaults. The canyon
/// tool reads overrides from a JSON config file and from `--set key=value`; both go through
/// MethodConfig::set, so a key means the same everywhere (docs/methods.md lists them).

#include <charconv>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <map>
#include <string>

#include "canyon/core/robust_kernel.hpp"
#include "canyon/util/error.hpp"

namespace canyon::methods {

struct MethodConfig {
  // --- measurement selection (paper Section II) ---
  double elevation_mask_deg = 15.0;  ///< satellites below are excluded
  double cn0_mask_dbhz = 20.0;       ///< "SNR below 20 will be excluded"
  // --- GNSS factors (eqs. (3)-(7)) ---
  std::string kernel = "cauchy:2";   ///< robust kernel on pseudorange and Doppler factors (canyon's choice; the
                                     ///< paper names none): none | huber:k | cauchy:k | geman-mcclure:k | tukey:k | dcs:k
  double pseudorange_sigma_scale = 1.0;  ///< multiplies the goGPS σ of the pseudoranges
  double doppler_weight_factor = 10.0;   ///< paper: "Σ^D is multiplied by a fixed coefficient valued at 10" (info ×10)
  double doppler_sigma_mps = 0.5;        ///< σ of a pseudorange rate before the factor, scaled by elevation/C/N0 like
                                         ///< the pseudorange (goGPS model, normalised)
  bool use_doppler = true;
  // --- motion factors ---
  double pdr_sigma2_m2 = 0.1;      ///< Σ^PDR = 0.1 I (eq. (13), "experimentally determined as 0.1"), m² per axis
  bool pdr_use_pipeline_covariance = false;  ///< use the PDR pipeline's own covariance instead of the fixed Σ
  /// PDR calibration estimated in the FGO-PDR graphs (factors/pdr_calibration_factor.hpp):
  /// scale_heading (stride scale and heading offset), scale, heading, or none (the paper's fixed
  /// PDR factor, eq. (13)). Headings relative to the device need the heading offset.
  std::string pdr_calibration = "scale_heading";
  double pdr_calibration_block_s = 30.0;  ///< one stride scale / heading offset per block of this length, s
  double pdr_scale_prior_sigma = 0.3;     ///< prior of the stride scale: 1 ± this
  double pdr_scale_walk_sigma_per_sqrt_s = 0.002;  ///< random walk of the stride scale, per √s
  /// Random walk of the heading offset, rad per √s, of geographic (magnetometer) headings: the
  /// device-to-walking offset and slow magnetic disturbance (0.6° per 30 s block).
  double pdr_heading_walk_sigma_rad_per_sqrt_s = 0.002;
  /// ... of headings relative to the device (gyroscope-integrated yaw drifts: 3° per 30 s block).
  double pdr_device_heading_walk_sigma_rad_per_sqrt_s = 0.01;
  double pdr_heading_prior_sigma_rad = 0.35;  ///< prior 0 ± this on the offset of geographic (magnetometer) headings
  double pdr_heading_init_window_s = 120.0;   ///< GNSS course vs PDR heading over this long from the first motion
  double pdr_heading_init_min_speed_mps = 0.5;  ///< an epoch counts as moving above this GNSS speed
  double cv_sigma_mps = 0.5;       ///< Σ^C (eq. (15)): the paper fixes it without a value; σ of the velocity mismatch
  double smm_sigma_mps2 = 0.3;     ///< Σ^M (eq. (18)): σ of the acceleration (horizontal), m/s²
  double smm_vertical_sigma_mps2 = 0.1;  ///< vertical acceleration σ, m/s²
  double clock_bias_sigma_m = 3.0;       ///< σ of the clock-bias model between epochs (integrated drift)
  double clock_drift_sigma_mps = 0.3;    ///< random walk of the clock drift per epoch
  double max_gap_s = 30.0;               ///< no motion factor across a larger time gap
  // --- solver ---
  int max_iterations = 50;
  /// LM stops when an accepted step lowers the cost by less than this fraction. With robust kernels
  /// the last iterations only re-balance the IRLS weights (cm-level changes): 1e-6 stops there.
  double relative_cost_tolerance = 1e-6;
  // --- EKF-PDR ---
  double ekf_position_process_sigma_m = 1.0;   ///< per second, on the PDR prediction
  double ekf_velocity_process_sigma_mps = 0.5; ///< per second
  double ekf_clock_process_sigma_m = 10.0;     ///< per second
  double ekf_drift_process_sigma_mps = 0.5;    ///< per second
  double ekf_innovation_gate_sigma = 0.0;      ///< 0: no gating (a plain EKF, as the paper's baseline)

  // --- integrity (methods/integrity.hpp): a fix failing one of these is `suspect`, not `ok` ---
  double integrity_min_height_m = -500.0;  ///< lowest plausible height above the ellipsoid
  double integrity_max_height_m = 9000.0;  ///< highest plausible height above the ellipsoid
  double integrity_max_speed_mps = 100.0;  ///< fastest plausible motion (pedestrian or road vehicle)
  /// False-alarm probability of the residual test (0: off). 1e-6, not 1e-3: real urban drives have
  /// NLOS errors the σ model does not describe, so at 1e-3 the test flags many rows that are worse
  /// but not impossible, while at 1e-6 a fix that no consistent subset of the measurements explains
  /// still fails (methods/integrity.hpp; the fractions flagged are in docs/reliability.md).
  double integrity_chi2_alpha = 1e-6;

  RobustKernel robust_kernel() const { return RobustKernel::parse(kernel); }

  /// Sets one parameter by its name; throws naming the key and the accepted keys, or the key and
  /// its accepted range. Numbers are read in the "C" locale (std::from_chars).
  void set(const std::string& key, const std::string& value) {
    auto& table = setters();
    const auto it = table.find(key);
    if (it == table.end()) {
      std::string keys;
      for (const auto& kv : table) keys += (keys.empty() ? "" : ", ") + kv.first;
      throw Error("canyon: unknown configuration key '" + key + "' (keys: " + keys + ")");
    }
    try {
      it->second.set(*this, value);
    } catch (const Error& e) {
      throw Error("canyon: configuration key '" + key + "': bad value '" + value + "': " + e.what());
    } catch (const std::exception&) {
      throw Error("canyon: configuration key '" + key + "': bad value '" + value + "' (expected " +
                  it->second.accepted + ")");
    }
  }
  /// Checks what no single key can: integrity_min_height_m below integrity_max_height_m. The
  /// methods call it before they run (methods/integrity.hpp); throws naming both keys.
  void validate() const {
    if (!(integrity_min_height_m < integrity_max_height_m))
      throw Error("canyon: configuration keys integrity_min_height_m (" + format_double(integrity_min_height_m) +
                  ") and integrity_max_height_m (" + format_double(integrity_max_height_m) +
                  "): the minimum must be below the maximum");
  }
  /// All keys with their current values (for the run log and the report); doubles in the shortest
  /// form that reads back to the same value (std::to_chars).
  std::map<std::string, std::string> to_map() const {
    std::map<std::string, std::string> m;
    for (const auto& kv : setters()) m[kv.first] = kv.second.get(*this);
    return m;
  }
  /// What `key` accepts ("a number in [0, 90]"); throws for an unknown key.
  static std::string accepted_values(const std::string& key) {
    const auto it = setters().find(key);
    if (it == setters().end()) throw Error("canyon: unknown configuration key '" + key + "'");
    return it->second.accepted;
  }
  /// Shortest round-trip text of a double ("1e-07", "0.5").
  static std::string format_double(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }

 private:
  struct Entry {
    std::function<void(MethodConfig&, const std::string&)> set;
    std::function<std::string(const MethodConfig&)> get;
    std::string accepted;  ///< for messages
  };
  /// A finite number, the whole text ("C" locale; a leading '+' is accepted).
  static double number(const std::string& v) {
    const char* b = v.data();
    const char* e = b + v.size();
    if (b != e && *b == '+') ++b;
    double d = 0.0;
    const auto r = std::from_chars(b, e, d);
    if (r.ec != std::errc() || r.ptr != e || b == e || !std::isfinite(d)) throw std::invalid_argument(v);
    return d;
  }
  /// An integral number within int (a cast of a larger double is undefined behaviour).
  static int integer(const std::string& v) {
    const double d = number(v);
    if (!(std::fabs(d) <= 2147483647.0) || d != std::floor(d)) throw std::invalid_argument(v);
    return static_cast<int>(d);
  }
  static bool boolean(const std::string& v) {
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw std::invalid_argument(v);
  }
  /// The accepted range of a numeric key: lo/hi with open (strict) or closed ends.
  struct Range {
    double lo = -HUGE_VAL, hi = HUGE_VAL;
    bool lo_open = false, hi_open = false;
    bool contains(double d) const {
      return (lo_open ? d > lo : d >= lo) && (hi_open ? d < hi : d <= hi);
    }
    std::string text(const char* what) const {
      if (hi == HUGE_VAL) return std::string(what) + (lo_open ? " > " : " >= ") + format_double(lo);
      if (lo == -HUGE_VAL) return std::string(what) + (hi_open ? " < " : " <= ") + format_double(hi);
      return std::string(what) + " in " + (lo_open ? "(" : "[") + format_double(lo) + ", " + format_double(hi) +
             (hi_open ? ")" : "]");
    }
  };
  static Range positive() { return {0.0, HUGE_VAL, true, false}; }
  static Range non_negative() { return {0.0, HUGE_VAL, false, false}; }
  static Range any() { return {}; }
  template <class T>
  static void add(std::map<std::string, Entry>& t, const char* name, T MethodConfig::*field, Range range = any()) {
    Entry& e = t[name];
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      constexpr bool real = std::is_same_v<T, double>;
      e.accepted = range.text(real ? "a finite number" : "an integer");
      e.set = [field, range, acc = e.accepted](MethodConfig& c, const std::string& v) {
        const T d = static_cast<T>(real ? number(v) : integer(v));
        if (!range.contains(d)) throw Error("out of range (expected " + acc + ")");
        c.*field = d;
      };
      e.get = [field](const MethodConfig& c) { return real ? format_double(c.*field) : std::to_string(c.*field); };
    } else if constexpr (std::is_same_v<T, bool>) {
      e.accepted = "true, false, 1 or 0";
      e.set = [field](MethodConfig& c, const std::string& v) { c.*field = boolean(v); };
      e.get = [field](const MethodConfig& c) { return std::string(c.*field ? "true" : "false"); };
    } else {
      e.accepted = "a robust kernel: none | huber[:k] | cauchy[:k] | geman-mcclure[:k] | tukey[:k] | dcs[:k], k > 0";
      e.set = [field](MethodConfig& c, const std::string& v) {
        (void)RobustKernel::parse(v);  // validate now
        c.*field = v;
      };
      e.get = [field](const MethodConfig& c) { return c.*field; };
    }
  }
  static void build(std::map<std::string, Entry>& t) {
    const Range degrees{0.0, 90.0}, dbhz{0.0, 100.0};
    add(t, "elevation_mask_deg", &MethodConfig::elevation_mask_deg, degrees);
    add(t, "cn0_mask_dbhz", &MethodConfig::cn0_mask_dbhz, dbhz);
    add(t, "kernel", &MethodConfig::kernel);
    add(t, "pseudorange_sigma_scale", &MethodConfig::pseudorange_sigma_scale, positive());
    add(t, "doppler_weight_factor", &MethodConfig::doppler_weight_factor, positive());
    add(t, "doppler_sigma_mps", &MethodConfig::doppler_sigma_mps, positive());
    add(t, "use_doppler", &MethodConfig::use_doppler);
    add(t, "pdr_sigma2_m2", &MethodConfig::pdr_sigma2_m2, positive());
    add(t, "pdr_use_pipeline_covariance", &MethodConfig::pdr_use_pipeline_covariance);
    {
      Entry& e = t["pdr_calibration"];
      e.accepted = "none, scale, heading or scale_heading";
      e.set = [](MethodConfig& c, const std::string& v) {
        if (v != "none" && v != "scale" && v != "heading" && v != "scale_heading")
          throw Error("expected none, scale, heading or scale_heading");
        c.pdr_calibration = v;
      };
      e.get = [](const MethodConfig& c) { return c.pdr_calibration; };
    }
    add(t, "pdr_calibration_block_s", &MethodConfig::pdr_calibration_block_s, positive());
    add(t, "pdr_scale_prior_sigma", &MethodConfig::pdr_scale_prior_sigma, positive());
    add(t, "pdr_scale_walk_sigma_per_sqrt_s", &MethodConfig::pdr_scale_walk_sigma_per_sqrt_s, positive());
    add(t, "pdr_heading_walk_sigma_rad_per_sqrt_s", &MethodConfig::pdr_heading_walk_sigma_rad_per_sqrt_s, positive());
    add(t, "pdr_device_heading_walk_sigma_rad_per_sqrt_s", &MethodConfig::pdr_device_heading_walk_sigma_rad_per_sqrt_s,
        positive());
    add(t, "pdr_heading_prior_sigma_rad", &MethodConfig::pdr_heading_prior_sigma_rad, positive());
    add(t, "pdr_heading_init_window_s", &MethodConfig::pdr_heading_init_window_s, positive());
    add(t, "pdr_heading_init_min_speed_mps", &MethodConfig::pdr_heading_init_min_speed_mps, non_negative());
    add(t, "cv_sigma_mps", &MethodConfig::cv_sigma_mps, positive());
    add(t, "smm_sigma_mps2", &MethodConfig::smm_sigma_mps2, positive());
    add(t, "smm_vertical_sigma_mps2", &MethodConfig::smm_vertical_sigma_mps2, positive());
    add(t, "clock_bias_sigma_m", &MethodConfig::clock_bias_sigma_m, positive());
    add(t, "clock_drift_sigma_mps", &MethodConfig::clock_drift_sigma_mps, positive());
    add(t, "max_gap_s", &MethodConfig::max_gap_s, positive());
    add(t, "max_iterations", &MethodConfig::max_iterations, Range{1.0, HUGE_VAL});
    add(t, "relative_cost_tolerance", &MethodConfig::relative_cost_tolerance, non_negative());
    add(t, "ekf_position_process_sigma_m", &MethodConfig::ekf_position_process_sigma_m, positive());
    add(t, "ekf_velocity_process_sigma_mps", &MethodConfig::ekf_velocity_process_sigma_mps, positive());
    add(t, "ekf_clock_process_sigma_m", &MethodConfig::ekf_clock_process_sigma_m, positive());
    add(t, "ekf_drift_process_sigma_mps", &MethodConfig::ekf_drift_process_sigma_mps, positive());
    add(t, "ekf_innovation_gate_sigma", &MethodConfig::ekf_innovation_gate_sigma, non_negative());
    add(t, "integrity_min_height_m", &MethodConfig::integrity_min_height_m);
    add(t, "integrity_max_height_m", &MethodConfig::integrity_max_height_m);
    add(t, "integrity_max_speed_mps", &MethodConfig::integrity_max_speed_mps, positive());
    add(t, "integrity_chi2_alpha", &MethodConfig::integrity_chi2_alpha, Range{0.0, 1.0, false, true});
  }
  static const std::map<std::string, Entry>& setters() {
    static const auto table = [] {
      std::map<std::string, Entry> t;
      build(t);
      return t;
    }();
    return table;
  }
};

}  // namespace canyon::methods
