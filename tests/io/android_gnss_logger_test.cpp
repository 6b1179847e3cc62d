// SPDX-License-Identifier: MIT
// Tests of canyon::io::read_android_gnss_log on every GnssLogger version bundled in data/ and of the
// pseudorange construction against Google's worked example and GSDC's own raw pseudoranges.

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/csv.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>
#include "test_data.hpp"
#include <canyon/gnss/constants.hpp>

using canyon::ParseError;
using canyon::gnss::System;
using canyon::io::AndroidLog;
using canyon::io::AndroidReject;
using canyon::io::CsvReader;
using canyon::io::parse_android_gnss_log;
using canyon::io::read_android_gnss_log;

namespace {
using canyon::test::kData;
using canyon::test::kMillimetre;


// Independent count of records per type: first comma-separated field of every non-comment line.
std::map<std::string, std::size_t> count_records(const std::string& path) {
  std::map<std::string, std::size_t> n;
  const std::string text = canyon::io::read_text_file(path);
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    std::string line = text.substr(pos, e - pos);
    pos = e + 1;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    ++n[line.substr(0, line.find(','))];
  }
  return n;
}

}  // namespace

TEST(AndroidGnssLogger, EveryLogVersionParsesAndRecordCountsMatch) {
  const char* files[] = {"/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt",
                         "/google-demo-logs/pseudoranges_log_2016_08_22_14_45_50.txt",
                         "/gnss-compare-mi8-static/mi8_excerpt_first2000lines.txt",
                         "/gsdc-excerpts/android/measurements/pixel6.txt",
                         "/gsdc-excerpts/android/measurements/all_sensors.txt",
                         "/gsdc-excerpts/google_decimeter_2021/Pixel4_GnssLog.txt",
                         "/gsdc-excerpts/google_decimeter_2023/2023-09-07-18-59-us-ca/pixel7pro/gnss_log.txt"};
  canyon::io::AndroidLogOptions skip;
  skip.skip_malformed_rows = true;  // Pixel4_GnssLog.txt line 88 is corrupt (checked below)
  for (const char* rel : files) {
    SCOPED_TRACE(rel);
    const std::string path = kData + rel;
    const AndroidLog a = read_android_gnss_log(path, skip);
    EXPECT_EQ(a.record_counts, count_records(path));
    const std::size_t raw = a.record_counts.count("Raw") ? a.record_counts.at("Raw") : 0;
    EXPECT_EQ(a.raw_report.raw_rows, raw);
    // Every Raw row is either stored or counted as not stored (no clock / unknown system / satellite).
    const auto& t = a.raw_report.total;
    EXPECT_EQ(a.raw_report.measurements + t[int(AndroidReject::kNoReceiverClock)] +
                  t[int(AndroidReject::kUnknownConstellation)] + t[int(AndroidReject::kUnknownSatellite)],
              raw);
    EXPECT_EQ(a.log.signals.size(), a.raw_report.measurements);
    EXPECT_EQ(a.raw_report.per_epoch.size(), a.log.size());
    const std::size_t fixes = a.record_counts.count("Fix") ? a.record_counts.at("Fix") : 0;
    EXPECT_EQ(a.fixes.size() + a.malformed_rows.size(), fixes);
    EXPECT_EQ(a.records_without_header, 0u);
  }
}

// Mi 8 (full 940-epoch log is too big to bundle; the excerpt has ~48 epochs): L5/E5a measurements
// come with STATE_MSEC_AMBIGUOUS although TOW is decoded. The integer millisecond is fixed with the
// satellite's L1/E1 pseudorange; the result must then agree with L1 to inter-frequency level
// (ionosphere L5-L1 ~ 1.8 x I1 plus hardware biases: well under 100 m; a wrong ms would be 300 km).
TEST(AndroidGnssLogger, MillisecondAmbiguityResolvedWithL1) {
  const AndroidLog a = read_android_gnss_log(kData + "/gnss-compare-mi8-static/mi8_excerpt_first2000lines.txt");
  EXPECT_GT(a.raw_report.msec_ambiguities_resolved, 100u);
  std::size_t checked = 0;
  for (std::size_t e = 0; e < a.log.size(); ++e) {
    for (const auto& s : a.log.signals_of(e)) {
      if (!(s.flags & canyon::gnss::kObsAmbiguityResolved)) continue;
      EXPECT_TRUE(s.has_pseudorange());
      for (const auto& r : a.log.signals_of(e))
        if (r.sat == s.sat && r.code.band == '1' && r.has_pseudorange()) {
          EXPECT_LT(std::fabs(s.pseudorange_m - r.pseudorange_m), 100.0) << s.sat.to_string();
          ++checked;
        }
    }
  }
  EXPECT_EQ(checked, a.raw_report.msec_ambiguities_resolved);
  // Off: the same measurements are rejected as ambiguous.
  canyon::io::AndroidLogOptions off;
  off.resolve_msec_ambiguity = false;
  const AndroidLog b = read_android_gnss_log(kData + "/gnss-compare-mi8-static/mi8_excerpt_first2000lines.txt", off);
  EXPECT_EQ(b.raw_report.total[int(AndroidReject::kMsecAmbiguous)],
            a.raw_report.total[int(AndroidReject::kMsecAmbiguous)] + a.raw_report.msec_ambiguities_resolved);
}

// A row that fails to parse after its pseudorange was found millisecond-ambiguous must leave nothing
// behind when skipped: no rejection count and no pending resolution pointing at a measurement that was
// never stored (fuzz_android_log found the second as a heap overflow: the candidate's index then
// pointed past the last measurement, or at the next row's). The Mi 8 excerpt's first L5 row with
// STATE_MSEC_AMBIGUOUS gets an unparsable AgcDb; the result must be the clean file's minus that row.
TEST(AndroidGnssLogger, SkippedAmbiguousRowLeavesNoCandidate) {
  const std::string path = kData + "/gnss-compare-mi8-static/mi8_excerpt_first2000lines.txt";
  const std::string text = canyon::io::read_text_file(path);
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    lines.push_back(text.substr(pos, e - pos));
    pos = e + 1;
  }
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::size_t b = 0;
    for (std::size_t i = 0; i <= l.size(); ++i)
      if (i == l.size() || l[i] == ',') f.push_back(l.substr(b, i - b)), b = i + 1;
    return f;
  };
  int c_state = -1, c_freq = -1, c_agc = -1;
  std::size_t target = 0;
  for (std::size_t i = 0; i < lines.size() && target == 0; ++i) {
    auto f = split(lines[i]);
    if (f[0] == "# Raw") {
      for (std::size_t k = 0; k < f.size(); ++k) {
        if (f[k] == "State") c_state = int(k);
        if (f[k] == "CarrierFrequencyHz") c_freq = int(k);
        if (f[k] == "AgcDb") c_agc = int(k);
      }
    } else if (f[0] == "Raw" && c_state >= 0 && c_freq >= 0 && c_agc >= 0) {
      const long state = std::stol(f[std::size_t(c_state)]);
      const double fc = std::stod(f[std::size_t(c_freq)]);
      if ((state & long(canyon::io::android_state::kMsecAmbiguous)) && std::fabs(fc - 1176.45e6) < 1e5) {
        f[std::size_t(c_agc)] = "x";
        std::string joined;
        for (std::size_t k = 0; k < f.size(); ++k) joined += (k ? "," : "") + f[k];
        lines[i] = joined;
        target = i + 1;  // 1-based line number
      }
    }
  }
  ASSERT_GT(target, 0u) << "no ambiguous L5 row in " << path;
  std::string corrupted;
  for (const auto& l : lines) corrupted += l + "\n";

  canyon::io::AndroidLogOptions o;
  o.skip_malformed_rows = true;
  const AndroidLog clean = parse_android_gnss_log(text, path, o);
  const AndroidLog a = parse_android_gnss_log(corrupted, path, o);
  ASSERT_EQ(a.malformed_rows.size(), 1u);
  EXPECT_EQ(a.malformed_rows[0].line(), target);
  EXPECT_EQ(a.malformed_rows[0].field(), "AgcDb");
  EXPECT_EQ(a.raw_report.measurements + 1, clean.raw_report.measurements);
  EXPECT_EQ(a.log.signals.size() + 1, clean.log.signals.size());
  // The skipped row was either resolved or counted as ambiguous in the clean file; neither here.
  const auto amb = [](const AndroidLog& l) {
    return l.raw_report.total[int(AndroidReject::kMsecAmbiguous)] + l.raw_report.msec_ambiguities_resolved;
  };
  EXPECT_EQ(amb(a) + 1, amb(clean));
  EXPECT_LE(clean.raw_report.with_pseudorange - a.raw_report.with_pseudorange, 1u);
  // Every resolved signal still agrees with its satellite's L1 (a candidate applied to the wrong
  // measurement would not).
  for (std::size_t e = 0; e < a.log.size(); ++e)
    for (const auto& s : a.log.signals_of(e)) {
      if (!(s.flags & canyon::gnss::kObsAmbiguityResolved)) continue;
      for (const auto& r : a.log.signals_of(e)) {
        if (r.sat == s.sat && r.code.band == '1' && r.has_pseudorange()) {
          EXPECT_LT(std::fabs(s.pseudorange_m - r.pseudorange_m), 100.0) << s.sat.to_string();
        }
      }
    }
}

// android_pseudorange on synthetic fields built from a known transmit-receive interval, for every
// time scale and across the week / day / 100-ms rollovers.
TEST(AndroidGnssLogger, PseudorangeRolloversAllSystems) {
  using canyon::io::android_pseudorange;
  namespace st = canyon::io::android_state;
  constexpr long long kNs = 1000000000LL, kWeek = 604800LL * kNs, kDay = 86400LL * kNs;
  const long long full_bias = -1303768821813692247LL;  // any value; TimeNanos chosen to give t_rx
  const long long tau_ns = 72123456;                     // 72.123456 ms travel time
  const double expected = tau_ns * 1e-9 * canyon::gnss::kSpeedOfLight_mps;
  canyon::io::AndroidLogOptions o;
  // Receive times just after a GPS week start (t_tx in the previous week) and mid-week.
  for (long long t_rx : {2155LL * kWeek + 30000000LL, 2155LL * kWeek + 3 * kDay + 123456789LL}) {
    const long long time_nanos = t_rx + full_bias;
    const long long t_tx = t_rx - tau_ns;
    auto mod = [](long long a, long long m) { return ((a % m) + m) % m; };
    struct Case {
      System sys;
      std::uint32_t state;
      long long rx_sv;
    } cases[] = {
        {System::GPS, st::kCodeLock | st::kTowDecoded, mod(t_tx, kWeek)},
        {System::QZSS, st::kCodeLock | st::kTowKnown, mod(t_tx, kWeek)},
        {System::Galileo, st::kGalE1bcCodeLock | st::kTowDecoded, mod(t_tx, kWeek)},
        {System::Galileo, st::kGalE1bcCodeLock | st::kGalE1c2ndCodeLock, mod(t_tx, 100000000LL)},
        {System::BeiDou, st::kCodeLock | st::kTowDecoded, mod(t_tx - 14 * kNs, kWeek)},
        {System::GLONASS, st::kCodeLock | st::kGloTodDecoded, mod(t_tx + (3 * 3600 - 18) * kNs, kDay)},
    };
    for (const auto& c : cases) {
      const auto r = android_pseudorange(c.sys, c.state, time_nanos, full_bias, 0.0, 0.0, c.rx_sv, 10.0, o);
      ASSERT_FALSE(r.rejected.has_value()) << canyon::gnss::system_name(c.sys);
      EXPECT_NEAR(r.pseudorange_m, expected, 1e-6) << canyon::gnss::system_name(c.sys);
    }
    // Sub-nanosecond BiasNanos and TimeOffsetNanos enter with their signs: t_rx + toff - bias.
    const auto r = android_pseudorange(System::GPS, st::kCodeLock | st::kTowDecoded, time_nanos, full_bias, 0.25, 0.75,
                                       mod(t_tx, kWeek), 10.0, o);
    EXPECT_NEAR(r.pseudorange_m, (tau_ns + 0.5) * 1e-9 * canyon::gnss::kSpeedOfLight_mps, 1e-6);
    // State bits that leave the time ambiguous are rejected with the right reason.
    EXPECT_EQ(*android_pseudorange(System::GPS, st::kCodeLock, time_nanos, full_bias, 0, 0, 0, 10, o).rejected,
              AndroidReject::kTimeOfWeekUnknown);
    EXPECT_EQ(*android_pseudorange(System::GPS, st::kTowDecoded, time_nanos, full_bias, 0, 0, 0, 10, o).rejected,
              AndroidReject::kNoCodeLock);
    EXPECT_EQ(*android_pseudorange(System::GPS, st::kCodeLock | st::kTowDecoded | st::kMsecAmbiguous, time_nanos,
                                   full_bias, 0, 0, mod(t_tx, kWeek), 10, o).rejected,
              AndroidReject::kMsecAmbiguous);
    EXPECT_EQ(*android_pseudorange(System::GLONASS, st::kCodeLock | st::kGloStringSync, time_nanos, full_bias, 0, 0, 0, 10,
                                   o).rejected,
              AndroidReject::kTimeOfWeekUnknown);
    EXPECT_EQ(*android_pseudorange(System::GPS, st::kCodeLock | st::kTowDecoded, time_nanos, full_bias, 0, 0,
                                   mod(t_tx, kWeek), 1000.0, o).rejected,
              AndroidReject::kSvTimeUncertainty);
    EXPECT_EQ(*android_pseudorange(System::GPS, st::kCodeLock | st::kTowDecoded, time_nanos, full_bias, 0, 0,
                                   mod(t_tx + 50000000, kWeek), 10, o).rejected,
              AndroidReject::kImplausibleRange);  // 22 ms: 6600 km, not a GNSS range
  }
}

TEST(AndroidGnssLogger, VersionsSensorsAndFields) {
  {
    const AndroidLog a = read_android_gnss_log(kData + "/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt");
    EXPECT_EQ(a.version, "1.4.0.0");
    EXPECT_EQ(a.platform, "N");
    EXPECT_EQ(a.log.size(), 223u);  // SOURCE.txt: "Raw 1379 (223 epochs)"
    EXPECT_EQ(a.raw_report.raw_rows, 1379u);
    // First Fix: "Fix,gps,37.422541,-122.081659,-33.000000,0.000000,3.000000,1467321969000"
    ASSERT_FALSE(a.fixes.empty());
    EXPECT_EQ(a.fixes[0].provider, "gps");
    EXPECT_DOUBLE_EQ(a.fixes[0].latitude_deg, 37.422541);
    EXPECT_EQ(a.fixes[0].unix_time_ms, 1467321969000);
    // 1.4 logs have no CarrierFrequencyHz: GPS L1 C/A assumed and flagged.
    const auto& s = a.log.signals[0];
    EXPECT_EQ(s.code.to_string(), "1C");
    EXPECT_TRUE(s.flags & canyon::gnss::kObsCodeGuessed);
    EXPECT_NEAR(s.carrier_frequency_hz, 1575.42e6, 1e-3);
    // "...,188,2,0.0,15,422785326362991,13,31.6,-384.09503173828125,0.0342..." : G02, 31.6 dB-Hz
    EXPECT_EQ(s.sat.to_string(), "G02");
    EXPECT_DOUBLE_EQ(s.cn0_dbhz, 31.6);
    EXPECT_DOUBLE_EQ(s.pseudorange_rate_mps, -384.09503173828125);
    EXPECT_NEAR(s.doppler_hz, 384.09503173828125 / (canyon::gnss::kSpeedOfLight_mps / 1575.42e6), 1e-9);
    EXPECT_NEAR(s.pseudorange_sigma_m, 13e-9 * canyon::gnss::kSpeedOfLight_mps, 1e-9);
    EXPECT_EQ(a.extras[0].received_sv_time_ns, 422785326362991);
    EXPECT_EQ(a.extras[0].time_nanos, 72076939000000);
    EXPECT_TRUE(std::isnan(a.extras[0].agc_db));  // 1.4 logs have no AgcDb
    EXPECT_EQ(a.log.epochs[0].clock_discontinuity_count, 188);
    EXPECT_EQ(canyon::io::summary(a.raw_report),
              "raw 1379, stored 1379, with pseudorange 1376, clock discontinuities 214; sv time uncertainty 3");
    // (duty-cycled log: the hardware clock restarts between most epochs)
  }
  {
    // Mi 8, v2.0.0.1: dual frequency; GLONASS FCN-only svids (93-106) cannot be identified.
    const AndroidLog a = read_android_gnss_log(kData + "/gnss-compare-mi8-static/mi8_excerpt_first2000lines.txt");
    EXPECT_EQ(a.version, "v2.0.0.1");
    EXPECT_EQ(a.manufacturer, "Xiaomi");
    EXPECT_GT(a.raw_report.total[int(AndroidReject::kUnknownSatellite)], 0u);
    std::size_t l5 = 0, e5a = 0, glo_k = 0;
    for (const auto& s : a.log.signals) {
      if (s.sat.system == System::GPS && s.code.band == '5') ++l5;
      if (s.sat.system == System::Galileo && s.code.band == '5') ++e5a;
      if (s.sat.system == System::GLONASS && s.glonass_channel != canyon::gnss::kNoGlonassChannel) ++glo_k;
    }
    EXPECT_GT(l5, 0u);
    EXPECT_GT(e5a, 0u);
    EXPECT_GT(glo_k, 0u);  // channel from CarrierFrequencyHz
    // Row 2 of the file: G03 state 16431 with ADR uncertainty FLT_MAX and ADR state 4 (cycle slip).
    const auto& g3 = a.log.signals[1];
    EXPECT_EQ(g3.sat.to_string(), "G03");
    EXPECT_TRUE(std::isnan(g3.carrier_phase_cycles));  // ADR state lacks VALID
    EXPECT_TRUE(g3.flags & canyon::gnss::kObsCycleSlip);
    // Row 7: G20 with State 16 (MSEC_AMBIGUOUS only, no code lock): no pseudorange.
    const auto& g20 = a.log.signals[6];
    EXPECT_EQ(g20.sat.to_string(), "G20");
    EXPECT_TRUE(std::isnan(g20.pseudorange_m));
    EXPECT_TRUE(g20.flags & canyon::gnss::kObsPseudorangeRejected);
    EXPECT_EQ(a.raw_report.per_epoch[0][int(AndroidReject::kNoCodeLock)] > 0, true);
  }
  {
    // Pixel 7, v3.0.6.4: UncalAccel/UncalGyro/UncalMag and OrientationDeg thinned to 10 each.
    const AndroidLog a = read_android_gnss_log(kData + "/gsdc-excerpts/android/measurements/pixel6.txt");
    EXPECT_EQ(a.version, "v3.0.6.4");
    EXPECT_EQ(a.model, "Pixel 7");
    EXPECT_EQ(a.imu_uncalibrated.accel_mps2.size(), 10u);
    EXPECT_EQ(a.imu_uncalibrated.gyro_radps.size(), 10u);
    EXPECT_EQ(a.imu_uncalibrated.mag_ut.size(), 10u);
    EXPECT_TRUE(a.imu_uncalibrated.accel_mps2.uncalibrated);
    EXPECT_EQ(a.orientations.size(), 10u);
    EXPECT_EQ(a.record_counts.at("Agc"), 80u);
    EXPECT_EQ(a.log.size(), 31u);
    ASSERT_EQ(a.extras.size(), a.log.signals.size());
    // First Raw row: "...,1,,25.324739456176758,-0.20372681261465636,1.0,..." (AgcDb blank, then
    // BasebandCn0DbHz, FullInterSignalBiasNanos, its uncertainty).
    EXPECT_TRUE(std::isnan(a.extras[0].agc_db));
    EXPECT_DOUBLE_EQ(a.extras[0].baseband_cn0_dbhz, 25.324739456176758);
    EXPECT_DOUBLE_EQ(a.extras[0].full_isb_ns, -0.20372681261465636);
    EXPECT_DOUBLE_EQ(a.extras[0].full_isb_sigma_ns, 1.0);
    EXPECT_TRUE(std::isfinite(a.log.epochs[0].receiver_clock_bias_sigma_s));
  }
  {
    // all_sensors.txt: one line of each sensor type.
    const AndroidLog a = read_android_gnss_log(kData + "/gsdc-excerpts/android/measurements/all_sensors.txt");
    ASSERT_EQ(a.imu.accel_mps2.size(), 1u);
    // "Accel,1699400576750,16118836475732,0.17288144,0.44925246,9.886545"
    EXPECT_DOUBLE_EQ(a.imu.accel_mps2.value[0].z(), 9.886545);
    ASSERT_EQ(a.imu_uncalibrated.mag_ut.size(), 1u);
    // "UncalMag,...,-54.1436,-88.937996,-147.3638,-79.950134,-76.57953,-113.967804"
    EXPECT_DOUBLE_EQ(a.imu_uncalibrated.mag_ut.bias[0].x(), -79.950134);
    EXPECT_DOUBLE_EQ(a.imu_uncalibrated.mag_ut.value[0].y(), -88.937996);
    ASSERT_EQ(a.orientations.size(), 1u);
    EXPECT_DOUBLE_EQ(a.orientations[0].yaw_deg, 245.0);
    // Accel and Gyro share elapsedRealtimeNanos 16118836475732: same time; Mag is 2.349801 ms earlier.
    const double dt = a.imu.accel_mps2.time(0) - a.imu.mag_ut.time(0);
    EXPECT_NEAR(dt, (16118836475732 - 16118834125931) * 1e-9, 1e-9);
    // Absolute time within ~1 ms of utcTimeMillis 1699400576750 (median boot-clock offset).
    EXPECT_NEAR(a.imu.accel_mps2.time(0) - canyon::gnss::GpsTime::from_unix_ms(1699400576750), 0.0, 2e-3);
  }
  {
    // GSDC 2021 Pixel 4 (v2.0.4.2): Status records, Accel/Gyro/Mag, and one corrupt Fix row
    // (line 88: "Fix,NLP,37.4239073,-122.0944650,-29co.199999,..."): an error by default, skipped
    // and reported on request.
    const std::string path = kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_GnssLog.txt";
    try {
      read_android_gnss_log(path);
      ADD_FAILURE() << "no ParseError";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 88u);
      EXPECT_EQ(e.field(), "AltitudeMeters");
    }
    canyon::io::AndroidLogOptions o;
    o.skip_malformed_rows = true;
    const AndroidLog a = read_android_gnss_log(path, o);
    ASSERT_EQ(a.malformed_rows.size(), 1u);
    EXPECT_EQ(a.malformed_rows[0].line(), 88u);
    EXPECT_EQ(a.fixes.size(), 4u);
    EXPECT_EQ(a.statuses.size(), 14u);
    EXPECT_EQ(a.imu.accel_mps2.size(), 22u);
    EXPECT_EQ(a.imu.gyro_radps.size(), 22u);
    EXPECT_EQ(a.imu.mag_ut.size(), 7u);
  }
}

// Google's worked example (gps-measurement-tools demoFiles/prsWithPrInMeters.csv) lists, per Raw
// row of pseudoranges_log_2016_06_30_21_26_07.txt, Week #, tRxNanos and tTxNanos. Its tRxNanos was
// computed in double precision (the ~1.15e18 ns intermediate has a 256 ns spacing), so it differs
// from the exact integer value by a multiple of 64 ns up to a few hundred ns (tens of metres). We check
// that (1) tTx and the week agree exactly, (2) the sheet's tRx equals the exact integer tRx to within
// that rounding, and (3) our pseudorange equals c * (exact tRx - tTx) to the millimetre, with the
// exact tRx computed here independently from the log's integer fields.
TEST(AndroidGnssLogger, PseudorangesAgainstGoogleWorkedExample) {
  const AndroidLog a = read_android_gnss_log(kData + "/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt",
                                             [] {
                                               canyon::io::AndroidLogOptions o;
                                               o.max_sv_time_uncertainty_ns = INFINITY;
                                               return o;
                                             }());
  // Index our measurements by (TimeNanos via epoch, svid): the log is GPS only, one signal per sat.
  // Re-read the log's integer fields independently.
  std::map<std::pair<long long, int>, std::pair<long long, double>> fullbias_bias;  // (TimeNanos,svid)->(FullBias,Bias)
  {
    const std::string text =
        canyon::io::read_text_file(kData + "/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt");
    canyon::io::LineReader lr(text);
    canyon::io::TextLine l;
    while (lr.next(l)) {
      if (l.text.rfind("Raw,", 0) != 0) continue;
      std::vector<std::string> f;
      std::string s(l.text);
      std::size_t b = 0;
      while (true) {
        std::size_t e = s.find(',', b);
        f.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
        if (e == std::string::npos) break;
        b = e + 1;
      }
      fullbias_bias[{std::stoll(f[2]), std::stoi(f[11])}] = {std::stoll(f[5]), std::stod(f[6])};
    }
  }
  // Our pseudoranges keyed the same way: epoch i's TimeNanos is not stored, but epochs follow the
  // file's TimeNanos order, so walk the log's Raw rows in order.
  std::map<std::pair<long long, int>, double> ours;
  {
    const std::string text =
        canyon::io::read_text_file(kData + "/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt");
    canyon::io::LineReader lr(text);
    canyon::io::TextLine l;
    std::size_t k = 0;
    while (lr.next(l)) {
      if (l.text.rfind("Raw,", 0) != 0) continue;
      std::string s(l.text);
      const auto p1 = s.find(',', 4), p2 = s.find(',', p1 + 1);
      const long long tn = std::stoll(s.substr(p1 + 1, p2 - p1 - 1));
      int commas = 0;
      std::size_t q = 0;
      while (commas < 11) q = s.find(',', q) + 1, ++commas;
      const int svid = std::stoi(s.substr(q));
      ASSERT_LT(k, a.log.signals.size());
      ASSERT_EQ(a.log.signals[k].sat.prn, svid);
      ours[{tn, svid}] = a.log.signals[k].pseudorange_m;
      ++k;
    }
  }
  CsvReader csv = CsvReader::open(kData + "/google-demo-logs/prsWithPrInMeters.csv");
  const auto c_tn = csv.column("TimeNanos"), c_sv = csv.column("Svid"), c_week = csv.column("Week #"),
             c_trx = csv.column("tRxNanos"), c_ttx = csv.column("tTxNanos =\nReceivedSvTimeNanos");
  constexpr long long kWeekNs = 604800LL * 1000000000LL;
  std::size_t n = 0, compared = 0;
  long long max_sheet_dev_ns = 0;
  double max_err_m = 0;
  while (csv.next()) {
    ++n;
    const long long tn = csv.integer(c_tn);
    const int sv = static_cast<int>(csv.integer(c_sv));
    const auto it = fullbias_bias.find({tn, sv});
    ASSERT_NE(it, fullbias_bias.end());
    const long long fb = it->second.first;
    ASSERT_EQ(it->second.second, 0.0);  // BiasNanos 0 and TimeOffsetNanos 0 in this log
    const long long gps_ns = tn - fb;
    const long long week = gps_ns / kWeekNs;
    EXPECT_EQ(week, csv.integer(c_week));
    const long long trx_exact = gps_ns - week * kWeekNs;
    const long long dev = trx_exact - csv.integer(c_trx);
    EXPECT_EQ(dev % 64, 0);          // double-precision rounding steps of the sheet
    EXPECT_LE(std::llabs(dev), 512);  // at most two 256-ns ulps
    max_sheet_dev_ns = std::max(max_sheet_dev_ns, std::llabs(dev));
    const double expected_m = static_cast<double>(trx_exact - csv.integer(c_ttx)) * 1e-9 * canyon::gnss::kSpeedOfLight_mps;
    const double got = ours.at({tn, sv});
    if (std::isfinite(got)) {
      EXPECT_NEAR(got, expected_m, kMillimetre);
      max_err_m = std::max(max_err_m, std::fabs(got - expected_m));
      ++compared;
    }
  }
  EXPECT_EQ(n, 1379u);
  EXPECT_GT(compared, 1300u);  // all state-15 (code lock + TOW) rows
  std::printf("[ info ] worked example: %zu rows, %zu pseudoranges compared (max error %.3g m), sheet tRx rounding up to %lld ns\n",
              n, compared, max_err_m, max_sheet_dev_ns);
}

// GSDC 2023 Pixel 7 Pro: device_gnss.csv was produced by Google from the same gnss_log.txt and holds
// RawPseudorangeMeters per Raw row (same order). Google's receive time keeps a FullBiasNanos from
// earlier in the trace (a continuous receiver clock), ours uses each epoch's FullBiasNanos (the
// receiver's current clock estimate): the two differ by one receiver-clock term per epoch, an
// integer number of nanoseconds (the FullBiasNanos change; here 62 ns growing ~60 ns/s, the
// DriftNanosPerSecond of the log). Everything satellite-dependent must agree to the millimetre:
// within an epoch, ref - ours is the same for every satellite and signal, and is an integer ns.
TEST(AndroidGnssLogger, PseudorangesAgainstGsdc2023RawPseudorangeMeters) {
  const std::string dir = kData + "/gsdc-excerpts/google_decimeter_2023/2023-09-07-18-59-us-ca/pixel7pro";
  canyon::io::AndroidLogOptions o;
  o.max_sv_time_uncertainty_ns = INFINITY;
  const AndroidLog a = read_android_gnss_log(dir + "/gnss_log.txt", o);
  CsvReader csv = CsvReader::open(dir + "/device_gnss.csv");
  const auto c_pr = csv.column("RawPseudorangeMeters"), c_sv = csv.column("Svid"),
             c_ct = csv.column("ConstellationType");
  std::vector<double> diff(a.log.signals.size(), NAN);
  std::size_t k = 0;
  while (csv.next()) {
    ASSERT_LT(k, a.log.signals.size());
    const auto& s = a.log.signals[k];
    ASSERT_EQ(s.sat, *canyon::gnss::sat_from_svid(*canyon::detail::android_system(csv.integer(c_ct)),
                                                   static_cast<int>(csv.integer(c_sv))));
    diff[k++] = csv.number(c_pr) - s.pseudorange_m;
  }
  EXPECT_EQ(k, a.log.signals.size());
  std::size_t compared = 0;
  double max_spread = 0;
  for (std::size_t e = 0; e < a.log.size(); ++e) {
    const auto& ep = a.log.epochs[e];
    double first = NAN;
    for (std::size_t i = ep.first; i < ep.first + ep.count; ++i) {
      if (!std::isfinite(diff[i])) continue;
      if (!std::isfinite(first)) {
        first = diff[i];
        const double ns = first / canyon::gnss::kSpeedOfLight_mps * 1e9;
        EXPECT_NEAR(ns, std::round(ns), kMillimetre / canyon::gnss::kSpeedOfLight_mps * 1e9) << "epoch " << e;
        continue;
      }
      EXPECT_NEAR(diff[i], first, kMillimetre) << a.log.signals[i].sat.to_string();
      max_spread = std::max(max_spread, std::fabs(diff[i] - first));
      ++compared;
    }
  }
  EXPECT_GT(compared, 100u);
  std::printf("[ info ] GSDC 2023: %zu between-satellite pseudorange differences compared, max spread %.3g m\n",
              compared, max_spread);
}

TEST(AndroidGnssLogger, MalformedInputAndUnknownRecords) {
  const std::string hdr =
      "# Raw,utcTimeMillis,TimeNanos,LeapSecond,TimeUncertaintyNanos,FullBiasNanos,BiasNanos,BiasUncertaintyNanos,"
      "DriftNanosPerSecond,DriftUncertaintyNanosPerSecond,HardwareClockDiscontinuityCount,Svid,TimeOffsetNanos,State,"
      "ReceivedSvTimeNanos,ReceivedSvTimeUncertaintyNanos,Cn0DbHz,PseudorangeRateMetersPerSecond,"
      "PseudorangeRateUncertaintyMetersPerSecond,AccumulatedDeltaRangeState,AccumulatedDeltaRangeMeters,"
      "AccumulatedDeltaRangeUncertaintyMeters,CarrierFrequencyHz,CarrierCycles,CarrierPhase,CarrierPhaseUncertainty,"
      "MultipathIndicator,SnrInDb,ConstellationType\n";
  const std::string good =
      "Raw,1,72076939000000,,,-1151285108458178048,0.0,26.5,-0.6,5.8,188,2,0.0,15,422785326362991,13,31.6,-384.1,0.03,"
      "0,0.0,0.0,,,,,0,,1\n";
  {
    // Unknown record types counted, not fatal.
    const AndroidLog a = parse_android_gnss_log(hdr + good + "Banana,1,2,3\nGameRotationVector,1,2\n", "x.txt");
    EXPECT_EQ(a.unknown_record_counts.at("Banana"), 1u);
    EXPECT_EQ(a.unknown_record_counts.at("GameRotationVector"), 1u);
    EXPECT_EQ(a.record_counts.at("Banana"), 1u);
    EXPECT_EQ(a.log.size(), 1u);
    // A known record type without its "# Fix,..." header: ParseError, or skipped and reported.
    try {
      parse_android_gnss_log(hdr + good + "Fix,gps,1,2\n", "x.txt");
      ADD_FAILURE() << "no ParseError";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 3u);
      EXPECT_EQ(e.field(), "Fix");
    }
    canyon::io::AndroidLogOptions skip;
    skip.skip_malformed_rows = true;
    const AndroidLog b = parse_android_gnss_log(hdr + good + "Fix,gps,1,2\n", "x.txt", skip);
    EXPECT_EQ(b.records_without_header, 1u);
    ASSERT_EQ(b.malformed_rows.size(), 1u);
  }
  auto expect_error = [&](const std::string& text, std::size_t line, const std::string& field) {
    try {
      parse_android_gnss_log(text, "bad.txt");
      ADD_FAILURE() << "no ParseError";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "bad.txt");
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  // Bad number in Cn0DbHz (line 2).
  std::string bad = good;
  bad.replace(bad.find("31.6"), 4, "3x.6");
  expect_error(hdr + bad, 2, "Cn0DbHz");
  // Truncated line: ends after Svid.
  expect_error(hdr + good.substr(0, good.find(",2,0.0,15")) + ",2\n", 2, "TimeOffsetNanos");
  // Raw header without ReceivedSvTimeNanos.
  std::string h2 = hdr;
  h2.replace(h2.find("ReceivedSvTimeNanos,"), 20, "Foo,");
  expect_error(h2 + good, 2, "ReceivedSvTimeNanos");
  // Blank FullBiasNanos: epoch dropped and counted, not fatal.
  std::string nob = good;
  nob.replace(nob.find("-1151285108458178048"), 20, "");
  const AndroidLog a = parse_android_gnss_log(hdr + nob, "x.txt");
  EXPECT_EQ(a.log.size(), 0u);
  EXPECT_EQ(a.raw_report.epochs_without_clock, 1u);
  EXPECT_EQ(a.raw_report.total[int(AndroidReject::kNoReceiverClock)], 1u);
}
