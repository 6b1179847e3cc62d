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
#include <utility>
#include <vector>

#include <canyon/core/robust_kernel.hpp>
#include <canyon/pdr/stride_length.hpp>
#include <canyon/util/error.hpp>

namespace canyon::methods {

struct MethodConfig {
  // --- measurement selection (paper Section II) ---
  double elevation_mask_deg = 15.0;  ///< satellites below are excluded
  double cn0_mask_dbhz = 20.0;       ///< "SNR below 20 will be excluded"
  /// Ionospheric delay of the pseudoranges: klobuchar (the paper: the broadcast model), dual_frequency
  /// (canyon: each satellite's delay from its two carriers' codes, smoothed along its track, Klobuchar
  /// for satellites with one carrier; gnss/dual_frequency_ionosphere.hpp) or off.
  std::string ionosphere = "klobuchar";
  double ionosphere_window_s = 120.0;  ///< dual_frequency: span of the line fitted along a satellite's track, s
  // --- GNSS factors (eqs. (3)-(7)) ---
  std::string kernel = "cauchy:2";   ///< robust kernel on pseudorange and Doppler factors (canyon's choice; the
                                     ///< paper names none): none | huber:k | cauchy:k | geman-mcclure:k | tukey:k | dcs:k
  double pseudorange_sigma_scale = 1.0;  ///< multiplies the pseudorange σ (see pseudorange_model_variance)
  /// Pseudorange σ: true (canyon): the goGPS σ of eq. (4) plus the broadcast-model terms (URA²,
  /// (0.5 · iono)², (0.3 m / sin E)², gnss/spp.hpp); false (paper): the goGPS elevation/C/N0 σ alone.
  bool pseudorange_model_variance = true;
  /// Pseudorange σ model: gogps (the paper's eq. (4), C/N0 and elevation) or cn0 (canyon's phone
  /// model from C/N0 alone, fitted on the Pixel 5 drive: gnss::Cn0Weighting, docs/weighting.md; the
  /// whole σ, so pseudorange_model_variance does not apply).
  std::string pseudorange_weighting = "gogps";
  double doppler_weight_factor = 10.0;   ///< paper: "Σ^D is multiplied by a fixed coefficient valued at 10" (info ×10)
  /// Where the σ of a pseudorange rate comes from, before doppler_weight_factor:
  /// reported (canyon): the source's own (Android PseudorangeRateUncertaintyMetersPerSecond), else gogps;
  /// gogps (paper, eq. (7) "calculated based on the ELE and SNR [41]"): doppler_sigma_mps · √q, q the
  /// goGPS cofactor of the same measurement's pseudorange; fixed: doppler_sigma_mps for every rate.
  std::string doppler_sigma_source = "reported";
  double doppler_sigma_mps = 0.1;        ///< σ0 of the rate models above (0.1 m/s ≈ 0.5 Hz of L1 Doppler)
  bool use_doppler = true;
  /// Receiver clock between epochs: drift (canyon): the bias integrates the drift (σ clock_bias_sigma_m
  /// per √s), the drift is a random walk (clock_drift_sigma_mps per √s); none (paper, eq. (19) has no
  /// clock factor): one free bias per epoch and constellation, one free drift per epoch.
  std::string clock_model = "drift";
  /// Plain FGO's Doppler: tight (canyon): the Doppler factor of eqs. (5)-(7) on the epoch's velocity
  /// and drift, as in the other FGO methods; velocity_between_positions (paper, its FGO is ref. [16],
  /// GraphGNSSLib): the epoch's Doppler velocity (the single-point velocity solution) as a factor
  /// (p_{t} − p_{t−1}) / Δt = v_{t−1} between consecutive positions, σ fgo_doppler_velocity_sigma_mps.
  std::string fgo_doppler = "tight";
  double fgo_doppler_velocity_sigma_mps = 0.6;  ///< [16]'s fixed σ of the Doppler velocity, per axis
  /// Robust kernel of plain FGO's factors: "same" (the `kernel` key) or a kernel ([16] uses huber:1).
  std::string fgo_kernel = "same";
  // --- motion factors ---
  double pdr_sigma2_m2 = 0.1;      ///< Σ^PDR = 0.1 I (eq. (13), "experimentally determined as 0.1"), m² per axis
  bool pdr_use_pipeline_covariance = false;  ///< use the PDR pipeline's own covariance instead of the fixed Σ
  /// PDR calibration estimated in the FGO-PDR graphs (factors/pdr_calibration_factor.hpp):
  /// scale_heading (stride scale and heading offset), scale, heading, or none (the paper's fixed
  /// PDR factor, eq. (13)). Headings relative to the device need the heading offset.
  std::string pdr_calibration = "scale_heading";
  // --- the PDR pipeline (pdr/pdr_pipeline.hpp, methods::pdr_pipeline_settings) ---
  /// Step rule: gait (canyon: adaptive dip depth, stationarity and gait-period rules, step_detector.hpp)
  /// or paper (a dip of a_V below 7.5 m/s², the paper's literal rule).
  std::string pdr_step_rule = "gait";
  /// Weinberg's K of eq. (10) for a_V in m/s²: canyon's 0.57 was fitted on a hand-held walk
  /// (stride_length.hpp); the paper prints 0.713 without units (kPaperK; its g reading is 0.403).
  double pdr_stride_k = pdr::WeinbergStrideLength::kDefaultK;
  /// Step heading: device_yaw (canyon: the device's yaw + device-to-walking offset, heading.hpp) or
  /// pca (the paper: per-step PCA of the horizontal acceleration with the forward test).
  std::string pdr_heading = "device_yaw";
  /// Orient with the gyroscope (attitude_filter.hpp) when the IMU has one; the paper uses only the
  /// accelerometer and magnetometer.
  bool pdr_use_gyroscope = true;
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
  // --- time-differenced carrier phase (methods/tdcp_factors.hpp; canyon's addition) ---
  /// TDCP factors between consecutive epochs: method (the method's own choice: on for FGO-TDCP-CV-SMM
  /// and FGO-PDR-TDCP-CV-SMM, off for the paper's methods), on (every FGO method) or off.
  std::string tdcp = "method";
  double tdcp_sigma_m = 0.05;            ///< σ0 of a TDCP factor (× √q, the goGPS cofactor), m
  std::string tdcp_signals = "one";      ///< one TDCP factor per satellite (one) or per continuous signal (all)
  // --- solver ---
  int max_iterations = 50;
  /// LM stops when an accepted step lowers the cost by less than this fraction. With robust kernels
  /// the last iterations only re-balance the IRLS weights (cm-level changes): 1e-6 stops there.
  double relative_cost_tolerance = 1e-6;
  /// Threads assembling the batch methods' normal equations (OptimizerSettings::threads; graphs of
  /// >= 20 000 factors). The solution is the same up to the order of floating-point additions.
  int threads = 1;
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

  // --- reported covariances (EpochSolution::covariance_enu_m2, sigma_h_m) ---
  /// correlated (canyon): the run's a-posteriori variance factor σ̂0² (solvers/variance_factor.hpp:
  /// χ² of the solved graph over its redundancy, robust weights included; the EKF's mean squared
  /// normalised pseudorange innovation; the single-point fixes' Σχ² / Σ dof) times, for the factor
  /// graphs, the time-correlation inflation of each epoch (methods/detail/covariance_inflation.hpp);
  /// variance_factor: σ̂0² alone; raw (paper): the marginal covariance H⁻¹ (the filter's P, the
  /// least-squares covariance) as the a-priori σ make it.
  std::string covariance = "correlated";
  /// covariance = correlated: the residual autocorrelation is summed over lags up to this long, s
  /// (fewer where it stops being positive first).
  double covariance_correlation_max_lag_s = 3.0;

  /// Which set of defaults the other keys start from: canyon (the defaults above) or paper (the
  /// paper's configuration exactly: paper()). Setting `profile` resets every key to that profile,
  /// so it comes first: apply() and the tool apply it before any other key, wherever it is given.
  std::string profile = "canyon";

  RobustKernel robust_kernel() const { return RobustKernel::parse(kernel); }

  /// The paper's configuration (docs/methods.md, "Profiles"): no robust kernel where eq. (19) has
  /// none, no receiver clock model, the goGPS σ alone for pseudoranges and Doppler, plain FGO as its
  /// ref. [16] (Doppler velocity between consecutive positions, Huber k = 1 on its factors), the fixed
  /// PDR factor of eq. (13), and its PDR: accelerometer and magnetometer, the 7.5 m/s² dip rule,
  /// K = 0.713, PCA headings.
  static MethodConfig paper() {
    MethodConfig c;
    c.profile = "paper";
    c.kernel = "none";
    c.pseudorange_model_variance = false;
    c.doppler_sigma_source = "gogps";
    c.clock_model = "none";
    c.fgo_doppler = "velocity_between_positions";
    c.fgo_kernel = "huber:1";
    c.pdr_calibration = "none";
    c.pdr_step_rule = "paper";
    c.pdr_stride_k = pdr::WeinbergStrideLength::kPaperK;
    c.pdr_heading = "pca";
    c.pdr_use_gyroscope = false;
    c.covariance = "raw";
    return c;
  }
  /// The configuration plain FGO runs with: `kernel` replaced by fgo_kernel unless that is "same".
  MethodConfig for_plain_fgo() const {
    MethodConfig c = *this;
    if (fgo_kernel != "same") c.kernel = fgo_kernel;
    return c;
  }
  bool clock_model_drift() const noexcept { return clock_model == "drift"; }
  bool fgo_doppler_between_positions() const noexcept { return fgo_doppler == "velocity_between_positions"; }
  /// The factor reported position variances get from a run's variance factor σ̂0²: σ̂0² (1 where it
  /// is not finite and positive), or 1 with covariance = raw.
  double covariance_scale(double variance_factor) const noexcept {
    if (covariance == "raw") return 1.0;
    return std::isfinite(variance_factor) && variance_factor > 0.0 ? variance_factor : 1.0;
  }
  /// covariance = correlated: the factor graphs also inflate for the residuals' time correlation.
  bool covariance_time_correlation() const noexcept { return covariance == "correlated"; }

  /// Applies key=value pairs in order, except that the last `profile` among them is applied first
  /// (it resets every key); throws as set() does.
  void apply(const std::vector<std::pair<std::string, std::string>>& pairs) {
    for (auto it = pairs.rbegin(); it != pairs.rend(); ++it)
      if (it->first == "profile") {
        set(it->first, it->second);
        break;
      }
    for (const auto& kv : pairs)
      if (kv.first != "profile") set(kv.first, kv.second);
  }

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
  static void add(std::map<std::string, Entry>& t, const char* name, T MethodConfig::*field, Range range = any(),
                  const char* const* choices = nullptr, bool same_allowed = false) {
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
    } else if (choices != nullptr) {
      std::string acc;
      for (const char* const* c = choices; *c != nullptr; ++c) acc += std::string(acc.empty() ? "" : " | ") + *c;
      e.accepted = "one of " + acc;
      e.set = [field, choices, acc](MethodConfig& c, const std::string& v) {
        for (const char* const* k = choices; *k != nullptr; ++k)
          if (v == *k) {
            c.*field = v;
            return;
          }
        throw Error("expected one of " + acc);
      };
      e.get = [field](const MethodConfig& c) { return c.*field; };
    } else {
      e.accepted = std::string(same_allowed ? "same | " : "") +
                   "a robust kernel: none | huber[:k] | cauchy[:k] | geman-mcclure[:k] | tukey[:k] | dcs[:k], k > 0";
      e.set = [field, same_allowed](MethodConfig& c, const std::string& v) {
        if (!(same_allowed && v == "same")) (void)RobustKernel::parse(v);  // validate now
        c.*field = v;
      };
      e.get = [field](const MethodConfig& c) { return c.*field; };
    }
  }
  static void build(std::map<std::string, Entry>& t) {
    const Range degrees{0.0, 90.0}, dbhz{0.0, 100.0};
    add(t, "elevation_mask_deg", &MethodConfig::elevation_mask_deg, degrees);
    add(t, "cn0_mask_dbhz", &MethodConfig::cn0_mask_dbhz, dbhz);
    static const char* const rate_sources[] = {"reported", "gogps", "fixed", nullptr};
    static const char* const clock_models[] = {"drift", "none", nullptr};
    static const char* const fgo_dopplers[] = {"tight", "velocity_between_positions", nullptr};
    t["profile"].accepted = "canyon | paper";
    t["profile"].set = [](MethodConfig& c, const std::string& v) {
      if (v == "canyon") c = MethodConfig{};
      else if (v == "paper") c = MethodConfig::paper();
      else throw Error("expected one of canyon | paper");
    };
    t["profile"].get = [](const MethodConfig& c) { return c.profile; };
    static const char* const ionospheres[] = {"klobuchar", "dual_frequency", "off", nullptr};
    add(t, "ionosphere", &MethodConfig::ionosphere, any(), ionospheres);
    add(t, "ionosphere_window_s", &MethodConfig::ionosphere_window_s, positive());
    add(t, "kernel", &MethodConfig::kernel);
    add(t, "fgo_kernel", &MethodConfig::fgo_kernel, any(), nullptr, true);
    add(t, "pseudorange_model_variance", &MethodConfig::pseudorange_model_variance);
    static const char* const weightings[] = {"gogps", "cn0", nullptr};
    add(t, "pseudorange_weighting", &MethodConfig::pseudorange_weighting, any(), weightings);
    add(t, "doppler_sigma_source", &MethodConfig::doppler_sigma_source, any(), rate_sources);
    add(t, "clock_model", &MethodConfig::clock_model, any(), clock_models);
    add(t, "fgo_doppler", &MethodConfig::fgo_doppler, any(), fgo_dopplers);
    add(t, "fgo_doppler_velocity_sigma_mps", &MethodConfig::fgo_doppler_velocity_sigma_mps, positive());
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
    static const char* const step_rules[] = {"gait", "paper", nullptr};
    static const char* const pdr_headings[] = {"device_yaw", "pca", nullptr};
    add(t, "pdr_step_rule", &MethodConfig::pdr_step_rule, any(), step_rules);
    add(t, "pdr_stride_k", &MethodConfig::pdr_stride_k, positive());
    add(t, "pdr_heading", &MethodConfig::pdr_heading, any(), pdr_headings);
    add(t, "pdr_use_gyroscope", &MethodConfig::pdr_use_gyroscope);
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
    static const char* const tdcp_modes[] = {"method", "on", "off", nullptr};
    static const char* const tdcp_signal_sets[] = {"one", "all", nullptr};
    add(t, "tdcp", &MethodConfig::tdcp, any(), tdcp_modes);
    add(t, "tdcp_sigma_m", &MethodConfig::tdcp_sigma_m, positive());
    add(t, "tdcp_signals", &MethodConfig::tdcp_signals, any(), tdcp_signal_sets);
    add(t, "max_iterations", &MethodConfig::max_iterations, Range{1.0, HUGE_VAL});
    add(t, "relative_cost_tolerance", &MethodConfig::relative_cost_tolerance, non_negative());
    add(t, "threads", &MethodConfig::threads, Range{1.0, 1024.0});
    add(t, "ekf_position_process_sigma_m", &MethodConfig::ekf_position_process_sigma_m, positive());
    add(t, "ekf_velocity_process_sigma_mps", &MethodConfig::ekf_velocity_process_sigma_mps, positive());
    add(t, "ekf_clock_process_sigma_m", &MethodConfig::ekf_clock_process_sigma_m, positive());
    add(t, "ekf_drift_process_sigma_mps", &MethodConfig::ekf_drift_process_sigma_mps, positive());
    add(t, "ekf_innovation_gate_sigma", &MethodConfig::ekf_innovation_gate_sigma, non_negative());
    add(t, "integrity_min_height_m", &MethodConfig::integrity_min_height_m);
    add(t, "integrity_max_height_m", &MethodConfig::integrity_max_height_m);
    add(t, "integrity_max_speed_mps", &MethodConfig::integrity_max_speed_mps, positive());
    add(t, "integrity_chi2_alpha", &MethodConfig::integrity_chi2_alpha, Range{0.0, 1.0, false, true});
    static const char* const covariances[] = {"correlated", "variance_factor", "raw", nullptr};
    add(t, "covariance", &MethodConfig::covariance, any(), covariances);
    add(t, "covariance_correlation_max_lag_s", &MethodConfig::covariance_correlation_max_lag_s, positive());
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
