// SPDX-License-Identifier: MIT
#pragma once
/// \file gsdc.hpp
/// Readers of the Google Smartphone Decimeter Challenge (GSDC, Kaggle 2021-2023) CSV products:
///   - `device_gnss.csv` (2022/2023): the Android Raw fields per measurement plus Google's satellite
///     states (SvPosition/Velocity ECEF, SvClockBias/Drift), IsrbMeters, Ionospheric/Tropospheric
///     delays, RawPseudorangeMeters and the WLS position -> `GsdcDeviceGnss`;
///   - `*_derived.csv` (2021): Google's per-measurement satellite states and corrections -> rows;
///   - `device_imu.csv` (2022/2023) is read by io/imu_csv.hpp.
/// Ground truth files are read by truth.hpp.
///
/// device_gnss pseudoranges: computed by canyon from the raw fields exactly as for GnssLogger logs
/// (android_pseudorange, integer ns, per-epoch FullBiasNanos) when FullBiasNanos is written as an
/// exact integer (2022 files). Some 2023 files print FullBiasNanos as a 15-digit float
/// ("-1.37814834837619E+018"): the receive time is then known only to ~10 us and canyon uses Google's
/// RawPseudorangeMeters instead (counted in `pseudoranges_from_google`), and epoch times are
/// approximate to the same ~10 us (counted in `epochs_with_approximate_time`). Google's
/// RawPseudorangeMeters keeps an earlier FullBiasNanos (a continuous receiver clock): it differs from
/// canyon's by one receiver-clock term per epoch (tests/io/gsdc_test.cpp), which any clock estimate absorbs.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/util/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace canyon::io {

/// Google's satellite state and corrections for one measurement (NaN where blank).
struct GsdcSatState {
  Eigen::Vector3d sv_position_ecef_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d sv_velocity_ecef_mps = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double sv_clock_bias_m = std::numeric_limits<double>::quiet_NaN();     ///< c * dt_sv (add to the range model)
  double sv_clock_drift_mps = std::numeric_limits<double>::quiet_NaN();
  double isrb_m = std::numeric_limits<double>::quiet_NaN();              ///< inter-signal range bias
  double iono_delay_m = std::numeric_limits<double>::quiet_NaN();
  double tropo_delay_m = std::numeric_limits<double>::quiet_NaN();
  double raw_pseudorange_m = std::numeric_limits<double>::quiet_NaN();   ///< Google's RawPseudorangeMeters / rawPrM
  double raw_pseudorange_sigma_m = std::numeric_limits<double>::quiet_NaN();
  double sv_elevation_deg = std::numeric_limits<double>::quiet_NaN();
  double sv_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  /// Satellite transmit time, GPS ns since the GPS epoch (as written; a double, ~256 ns resolution).
  double received_sv_time_gps_ns = std::numeric_limits<double>::quiet_NaN();
};

/// RINEX-like signal of a GSDC SignalType: 2021/2022 names ("GPS_L1", "GAL_E5A", "BDS_B1I", ...) and
/// 2023 names with the code appended ("GPS_L1_CA", "GPS_L5_Q", "GAL_E1_C_P", "GAL_E5A_Q"). nullopt if
/// unknown or blank.
struct GsdcSignal {
  gnss::System system;
  gnss::SignalCode code;
};
inline std::optional<GsdcSignal> gsdc_signal(std::string_view t) {
  using gnss::System;
  struct E {
    const char* name;
    System sys;
    char band, attr;
  };
  static const E table[] = {{"GPS_L1", System::GPS, '1', 'C'},     {"GPS_L5", System::GPS, '5', 'X'},
                            {"GLO_G1", System::GLONASS, '1', 'C'}, {"GAL_E1", System::Galileo, '1', 'C'},
                            {"GAL_E5A", System::Galileo, '5', 'X'}, {"BDS_B1I", System::BeiDou, '2', 'I'},
                            {"BDS_B1C", System::BeiDou, '1', 'X'}, {"BDS_B2A", System::BeiDou, '5', 'X'},
                            {"QZS_J1", System::QZSS, '1', 'C'},    {"QZS_J5", System::QZSS, '5', 'X'},
                            {"IRN_L5", System::IRNSS, '5', 'X'},   {"SBS_L1", System::SBAS, '1', 'C'}};
  for (const auto& e : table) {
    const std::string_view n(e.name);
    if (t.substr(0, n.size()) != n || (t.size() > n.size() && t[n.size()] != '_')) continue;
    GsdcSignal g{e.sys, gnss::SignalCode{e.band, e.attr}};
    if (t.size() > n.size() + 1) {  // 2023 suffix: "CA" -> C, "Q" -> Q, "C_P" -> C (E1 pilot), "I" -> I
      const std::string_view suf = t.substr(n.size() + 1);
      g.code.attribute = suf == "CA" ? 'C' : suf[0];
    }
    return g;
  }
  return std::nullopt;
}

/// device_gnss.csv read whole.
struct GsdcDeviceGnss {
  gnss::ObservationLog log;
  std::vector<GsdcSatState> sat;  ///< parallel to log.signals
  std::vector<Eigen::Vector3d> wls_position_ecef_m;  ///< Google's WLS position per epoch (NaN if blank)
  AndroidRawReport report;        ///< pseudorange rejections by State bits (as for GnssLogger logs)
  std::size_t rows = 0;
  std::size_t pseudoranges_from_google = 0;      ///< rows whose pseudorange is RawPseudorangeMeters
  std::size_t epochs_with_approximate_time = 0;  ///< FullBiasNanos not an exact integer
  std::size_t skipped_unknown_signal_type = 0;  ///< rows whose signal cannot be told at all
  /// Rows with a blank/unknown SignalType (Google computed no states for them, e.g. QZSS): their
  /// signal is taken from ConstellationType, CarrierFrequencyHz and CodeType as for GnssLogger logs.
  std::size_t signal_from_raw_fields = 0;
  std::map<std::string, std::size_t> signal_types;  ///< rows per SignalType
};

namespace detail {

/// Columns of device_gnss.csv: the required ones (looked up first, a missing one is an error), then
/// the optional ones.
struct GsdcColumns {
  std::size_t tn, fb, sv, state, rst, ct, sig;
  std::optional<std::size_t> bias, bias_unc, toff, rstu, cn0, prr, prru, adrs, adr, adru, f, mp, code, drift, driftu, disc,
      rpr, rpru, rstg, px, py, pz, vx, vy, vz, el, az, cb, cd, isrb, iono, tropo, wx, wy, wz;

  explicit GsdcColumns(const CsvReader& csv)
      : tn(csv.column("TimeNanos")), fb(csv.column("FullBiasNanos")), sv(csv.column("Svid")), state(csv.column("State")),
        rst(csv.column("ReceivedSvTimeNanos")), ct(csv.column("ConstellationType")), sig(csv.column("SignalType")),
        bias(csv.find_column("BiasNanos")), bias_unc(csv.find_column("BiasUncertaintyNanos")),
        toff(csv.find_column("TimeOffsetNanos")), rstu(csv.find_column("ReceivedSvTimeUncertaintyNanos")),
        cn0(csv.find_column("Cn0DbHz")), prr(csv.find_column("PseudorangeRateMetersPerSecond")),
        prru(csv.find_column("PseudorangeRateUncertaintyMetersPerSecond")), adrs(csv.find_column("AccumulatedDeltaRangeState")),
        adr(csv.find_column("AccumulatedDeltaRangeMeters")), adru(csv.find_column("AccumulatedDeltaRangeUncertaintyMeters")),
        f(csv.find_column("CarrierFrequencyHz")), mp(csv.find_column("MultipathIndicator")), code(csv.find_column("CodeType")),
        drift(csv.find_column("DriftNanosPerSecond")), driftu(csv.find_column("DriftUncertaintyNanosPerSecond")),
        disc(csv.find_column("HardwareClockDiscontinuityCount")), rpr(csv.find_column("RawPseudorangeMeters")),
        rpru(csv.find_column("RawPseudorangeUncertaintyMeters")), rstg(csv.find_column("ReceivedSvTimeNanosSinceGpsEpoch")),
        px(csv.find_column("SvPositionXEcefMeters")), py(csv.find_column("SvPositionYEcefMeters")),
        pz(csv.find_column("SvPositionZEcefMeters")), vx(csv.find_column("SvVelocityXEcefMetersPerSecond")),
        vy(csv.find_column("SvVelocityYEcefMetersPerSecond")), vz(csv.find_column("SvVelocityZEcefMetersPerSecond")),
        el(csv.find_column("SvElevationDegrees")), az(csv.find_column("SvAzimuthDegrees")),
        cb(csv.find_column("SvClockBiasMeters")), cd(csv.find_column("SvClockDriftMetersPerSecond")),
        isrb(csv.find_column("IsrbMeters")), iono(csv.find_column("IonosphericDelayMeters")),
        tropo(csv.find_column("TroposphericDelayMeters")), wx(csv.find_column("WlsPositionXEcefMeters")),
        wy(csv.find_column("WlsPositionYEcefMeters")), wz(csv.find_column("WlsPositionZEcefMeters")) {}
};

/// The value of an optional column, NaN when the file has no such column.
inline double gsdc_value(const CsvReader& csv, const std::optional<std::size_t>& c) {
  return c ? csv.number(*c) : std::numeric_limits<double>::quiet_NaN();
}

/// The receiver clock of the epoch in progress (from its first row).
struct GsdcEpochClock {
  std::int64_t full_bias_ns = 0;
  double bias_ns = 0.0;
  bool approximate = false;  ///< FullBiasNanos printed as a float (see the file comment)
};

/// FullBiasNanos and BiasNanos of the row starting an epoch at TimeNanos `tn`, checked to give a
/// GPS time; counts an approximate FullBiasNanos in `out`.
inline GsdcEpochClock gsdc_epoch_clock(const CsvReader& csv, const GsdcColumns& c, std::int64_t tn, GsdcDeviceGnss& out) {
  GsdcEpochClock k;
  // FullBiasNanos: exact integer, or a float print (approximate, see the file comment).
  std::int64_t fb = 0;
  k.approximate = !parse_int64(csv.str(c.fb), fb) || csv.str(c.fb).find_first_of("eE") != std::string_view::npos;
  if (k.approximate) {
    const double d = csv.required_number(c.fb);
    fb = static_cast<std::int64_t>(std::llround(d));
    ++out.epochs_with_approximate_time;
  }
  k.full_bias_ns = fb;
  k.bias_ns = c.bias && !csv.blank(*c.bias) ? csv.number(*c.bias) : 0.0;
  if (!(std::fabs(k.bias_ns) < 1.0e9)) csv.bad(*c.bias, "BiasNanos outside (-1e9, 1e9)");
  std::int64_t gps_ns = 0;
  if (__builtin_sub_overflow(tn, fb, &gps_ns) || !plausible_timestamp_ns(gps_ns))
    csv.bad(c.fb, "TimeNanos - FullBiasNanos is not a GPS time");
  return k;
}

/// Opens the epoch of TimeNanos `tn` in `out`: its GPS time, clock drift, discontinuity count, an
/// empty rejection row and Google's WLS position.
inline void begin_gsdc_epoch(const CsvReader& csv, const GsdcColumns& c, std::int64_t tn, const GsdcEpochClock& k,
                             GsdcDeviceGnss& out) {
  gnss::ObsEpoch e;
  const double bf = std::floor(k.bias_ns);
  e.time = gnss::GpsTime::from_gps_nanos(tn - k.full_bias_ns - static_cast<std::int64_t>(bf)) + (-(k.bias_ns - bf)) * 1e-9;
  e.source_line = csv.line();
  e.receiver_clock_drift = gsdc_value(csv, c.drift) * 1e-9;
  e.receiver_clock_drift_sigma = gsdc_value(csv, c.driftu) * 1e-9;
  e.receiver_clock_bias_sigma_s = gsdc_value(csv, c.bias_unc) * 1e-9;
  if (c.disc && !csv.blank(*c.disc)) e.clock_discontinuity_count = static_cast<std::int32_t>(csv.integer(*c.disc));
  out.log.begin_epoch(e);
  out.report.per_epoch.emplace_back();
  out.report.per_epoch.back().fill(0);
  out.wls_position_ecef_m.emplace_back(gsdc_value(csv, c.wx), gsdc_value(csv, c.wy), gsdc_value(csv, c.wz));
}

/// Counts one rejection of the current epoch's row.
inline void count_gsdc_reject(GsdcDeviceGnss& out, AndroidReject why) {
  ++out.report.per_epoch.back()[static_cast<int>(why)];
  ++out.report.total[static_cast<int>(why)];
}

/// The row's signal: from SignalType when it names the row's system, else (no usable SignalType)
/// the band from the carrier frequency `fc` as for GnssLogger logs; nullopt if neither tells it.
inline std::optional<GsdcSignal> gsdc_row_signal(const std::string& sig_name, const std::optional<gnss::System>& sys, double fc,
                                                 GsdcDeviceGnss& out) {
  auto sig = gsdc_signal(sig_name);
  if (sys && (!sig || sig->system != *sys)) {
    int k = 0;
    const char band = band_of_frequency(*sys, fc, k);
    if (band != '?') {
      sig = GsdcSignal{*sys, gnss::SignalCode{band, default_attribute(*sys, band)}};
      ++out.signal_from_raw_fields;
    } else {
      sig.reset();
    }
  }
  return sig;
}

/// The row's observation without its pseudorange and its sigma: code (CodeType, or flagged as
/// guessed for 2021/2022 names), carrier, tracking state, C/N0, pseudorange rate and Doppler,
/// multipath, accumulated delta range (cycle slips flagged).
inline gnss::SignalObservation gsdc_observation(const CsvReader& csv, const GsdcColumns& c, gnss::SatId sat,
                                                const GsdcSignal& sig, const std::string& sig_name, double fc) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  gnss::SignalObservation o;
  o.sat = sat;
  o.code = sig.code;
  if (c.code && csv.str(*c.code).size() == 1) o.code.attribute = csv.str(*c.code)[0];
  else if (sig_name.size() <= 7) o.flags |= gnss::kObsCodeGuessed;  // 2021/2022 names carry no code
  int glo_k = gnss::kNoGlonassChannel;
  if (std::isfinite(fc)) (void)band_of_frequency(sat.system, fc, glo_k);
  o.glonass_channel = static_cast<std::int16_t>(glo_k);
  o.carrier_frequency_hz = std::isfinite(fc) ? fc : gnss::carrier_frequency_hz(sat.system, o.code.band, glo_k);
  o.tracking_state = static_cast<std::uint32_t>(csv.integer(c.state));
  o.cn0_dbhz = gsdc_value(csv, c.cn0);
  o.pseudorange_rate_mps = gsdc_value(csv, c.prr);
  const double prru = gsdc_value(csv, c.prru);
  o.pseudorange_rate_sigma_mps = prru < 1.0e8 ? prru : kNan;
  if (std::isfinite(o.pseudorange_rate_mps)) o.doppler_hz = -o.pseudorange_rate_mps / o.wavelength_m();
  if (c.mp && !csv.blank(*c.mp)) o.multipath = static_cast<std::uint8_t>(csv.integer(*c.mp));
  if (c.adrs && !csv.blank(*c.adrs)) {
    o.adr_state = static_cast<std::uint16_t>(csv.integer(*c.adrs));
    const double adr = gsdc_value(csv, c.adr);
    if ((o.adr_state & android_adr::kValid) && std::isfinite(adr)) {
      o.carrier_phase_cycles = adr / o.wavelength_m();
      const double u = gsdc_value(csv, c.adru);
      o.carrier_phase_sigma_cycles = u < 1.0e30 ? u / o.wavelength_m() : kNan;
    }
    if (o.adr_state & (android_adr::kReset | android_adr::kCycleSlip)) {
      o.flags |= gnss::kObsCycleSlip;
      o.lli[1] |= 1;
    }
  }
  return o;
}

/// Google's derived satellite state of the row.
inline GsdcSatState gsdc_sat_state(const CsvReader& csv, const GsdcColumns& c) {
  GsdcSatState s;
  s.raw_pseudorange_m = gsdc_value(csv, c.rpr);
  s.raw_pseudorange_sigma_m = gsdc_value(csv, c.rpru);
  s.received_sv_time_gps_ns = gsdc_value(csv, c.rstg);
  s.sv_position_ecef_m = Eigen::Vector3d(gsdc_value(csv, c.px), gsdc_value(csv, c.py), gsdc_value(csv, c.pz));
  s.sv_velocity_ecef_mps = Eigen::Vector3d(gsdc_value(csv, c.vx), gsdc_value(csv, c.vy), gsdc_value(csv, c.vz));
  s.sv_elevation_deg = gsdc_value(csv, c.el);
  s.sv_azimuth_deg = gsdc_value(csv, c.az);
  s.sv_clock_bias_m = gsdc_value(csv, c.cb);
  s.sv_clock_drift_mps = gsdc_value(csv, c.cd);
  s.isrb_m = gsdc_value(csv, c.isrb);
  s.iono_delay_m = gsdc_value(csv, c.iono);
  s.tropo_delay_m = gsdc_value(csv, c.tropo);
  return s;
}

/// Pseudorange of the row: State checks as for GnssLogger logs (a rejection flagged and counted);
/// the value from the raw fields when the epoch's time is exact, else Google's RawPseudorangeMeters.
inline void set_gsdc_pseudorange(const CsvReader& csv, const GsdcColumns& c, std::int64_t tn, const GsdcEpochClock& k,
                                 double sv_unc_ns, const GsdcSatState& s, const AndroidLogOptions& opt,
                                 gnss::SignalObservation& o, GsdcDeviceGnss& out) {
  const double toff = c.toff && !csv.blank(*c.toff) ? csv.number(*c.toff) : 0.0;
  if (!(std::fabs(toff) < 1.0e9)) csv.bad(*c.toff, "TimeOffsetNanos outside (-1e9, 1e9)");
  const AndroidPseudorange pr = android_pseudorange(o.sat.system, o.tracking_state, tn, k.full_bias_ns, k.bias_ns, toff,
                                                    csv.integer(c.rst), sv_unc_ns, opt);
  if (pr.rejected) {
    o.flags |= gnss::kObsPseudorangeRejected;
    count_gsdc_reject(out, *pr.rejected);
  } else if (k.approximate) {
    o.pseudorange_m = s.raw_pseudorange_m;
    ++out.pseudoranges_from_google;
  } else {
    o.pseudorange_m = pr.pseudorange_m;
  }
}

/// One row of the epoch in progress: its signal and satellite (rows that tell neither are
/// counted and skipped), observation, satellite state and pseudorange, added to `out`.
inline void read_gsdc_row(const CsvReader& csv, const GsdcColumns& c, std::int64_t tn, const GsdcEpochClock& k,
                          const std::string& sig_name, const AndroidLogOptions& opt, GsdcDeviceGnss& out) {
  ++out.report.raw_rows;
  const auto sys = android_system(csv.integer(c.ct));
  const double fc = gsdc_value(csv, c.f);
  const std::optional<GsdcSignal> sig = gsdc_row_signal(sig_name, sys, fc, out);
  if (!sig || !sys) {
    ++out.skipped_unknown_signal_type;
    count_gsdc_reject(out, AndroidReject::kUnknownConstellation);
    return;
  }
  const auto sat = gnss::sat_from_svid(*sys, static_cast<int>(csv.integer(c.sv)));
  if (!sat) {
    count_gsdc_reject(out, AndroidReject::kUnknownSatellite);
    return;
  }
  gnss::SignalObservation o = gsdc_observation(csv, c, *sat, *sig, sig_name, fc);
  const double sv_unc = gsdc_value(csv, c.rstu);
  o.pseudorange_sigma_m = sv_unc * 1e-9 * gnss::kSpeedOfLight_mps;
  const GsdcSatState s = gsdc_sat_state(csv, c);
  set_gsdc_pseudorange(csv, c, tn, k, sv_unc, s, opt, o, out);
  if (std::isfinite(o.pseudorange_m)) ++out.report.with_pseudorange;
  out.log.add(o);
  out.sat.push_back(s);
  ++out.report.measurements;
}

}  // namespace detail

/// Reads a GSDC 2022/2023 device_gnss.csv already opened as `csv` (a file, or text in memory).
inline GsdcDeviceGnss read_gsdc_device_gnss(CsvReader& csv, const AndroidLogOptions& opt = {}) {
  GsdcDeviceGnss out;
  const detail::GsdcColumns c(csv);
  std::optional<std::int64_t> cur_tn;
  detail::GsdcEpochClock clock;
  while (csv.next()) {
    ++out.rows;
    const std::int64_t tn = csv.integer(c.tn);
    const std::string sig_name(csv.str(c.sig));
    ++out.signal_types[sig_name];
    if (!cur_tn || *cur_tn != tn) {
      cur_tn = tn;
      clock = detail::gsdc_epoch_clock(csv, c, tn, out);
      detail::begin_gsdc_epoch(csv, c, tn, clock, out);
    }
    detail::read_gsdc_row(csv, c, tn, clock, sig_name, opt, out);
  }
  return out;
}

/// Reads a GSDC 2022/2023 device_gnss.csv.
inline GsdcDeviceGnss read_gsdc_device_gnss(const std::string& path, const AndroidLogOptions& opt = {}) {
  CsvReader csv = CsvReader::open(path);
  return read_gsdc_device_gnss(csv, opt);
}

/// One row of a GSDC 2021 `*_derived.csv`.
struct GsdcDerivedRow {
  gnss::GpsTime time{};  ///< millisSinceGpsEpoch (the measurement epoch, ms resolution)
  gnss::SatId sat{};
  gnss::SignalCode code{};
  GsdcSatState state;
  std::size_t line = 0;
};

/// GSDC 2021 `*_derived.csv` read whole; rows of unknown signal types or satellites are counted.
struct GsdcDerived {
  std::vector<GsdcDerivedRow> rows;
  std::size_t skipped_unknown_signal = 0;
};

inline GsdcDerived read_gsdc2021_derived(CsvReader& csv) {
  GsdcDerived out;
  const auto c_t = csv.column("millisSinceGpsEpoch"), c_ct = csv.column("constellationType"), c_sv = csv.column("svid"),
             c_sig = csv.column("signalType"), c_rst = csv.column("receivedSvTimeInGpsNanos"), c_x = csv.column("xSatPosM"),
             c_y = csv.column("ySatPosM"), c_z = csv.column("zSatPosM"), c_vx = csv.column("xSatVelMps"),
             c_vy = csv.column("ySatVelMps"), c_vz = csv.column("zSatVelMps"), c_cb = csv.column("satClkBiasM"),
             c_cd = csv.column("satClkDriftMps"), c_pr = csv.column("rawPrM"), c_pru = csv.column("rawPrUncM"),
             c_isrb = csv.column("isrbM"), c_iono = csv.column("ionoDelayM"), c_tropo = csv.column("tropoDelayM");
  while (csv.next()) {
    const auto sig = gsdc_signal(csv.str(c_sig));
    const auto sys = detail::android_system(csv.integer(c_ct));
    std::optional<gnss::SatId> sat;
    if (sig && sys && sig->system == *sys) sat = gnss::sat_from_svid(*sys, static_cast<int>(csv.integer(c_sv)));
    if (!sat) {
      ++out.skipped_unknown_signal;
      continue;
    }
    GsdcDerivedRow r;
    r.line = csv.line();
    r.time = gnss::GpsTime::from_gps_nanos(csv.timestamp_ms(c_t) * 1000000);
    r.sat = *sat;
    r.code = sig->code;
    r.state.received_sv_time_gps_ns = csv.number(c_rst);
    r.state.sv_position_ecef_m = Eigen::Vector3d(csv.number(c_x), csv.number(c_y), csv.number(c_z));
    r.state.sv_velocity_ecef_mps = Eigen::Vector3d(csv.number(c_vx), csv.number(c_vy), csv.number(c_vz));
    r.state.sv_clock_bias_m = csv.number(c_cb);
    r.state.sv_clock_drift_mps = csv.number(c_cd);
    r.state.raw_pseudorange_m = csv.number(c_pr);
    r.state.raw_pseudorange_sigma_m = csv.number(c_pru);
    r.state.isrb_m = csv.number(c_isrb);
    r.state.iono_delay_m = csv.number(c_iono);
    r.state.tropo_delay_m = csv.number(c_tropo);
    out.rows.push_back(r);
  }
  return out;
}
inline GsdcDerived read_gsdc2021_derived(const std::string& path) {
  CsvReader csv = CsvReader::open(path);
  return read_gsdc2021_derived(csv);
}

// device_imu.csv is read by io/imu_csv.hpp (read_gsdc_device_imu), the one IMU reader of canyon.

}  // namespace canyon::io
