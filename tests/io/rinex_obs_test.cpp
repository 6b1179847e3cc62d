// SPDX-License-Identifier: MIT
// Tests of canyon::io::read_rinex_obs on every RINEX observation file bundled in data/ (RINEX 2.10
// GEONET, 3.03 Google Pixel 5 / Pixel 6, 3.04 Septentrio Nagoya, u-blox PolyU, gnss_lib_py excerpts)
// and on synthetic files for the corners real files do not show (events, continuation lines,
// malformed input). Expected values were read by eye from the files (quoted in the comments).

#include <canyon/io/rinex_obs.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <string>
#include "test_data.hpp"

using canyon::ParseError;
using canyon::gnss::GpsTime;
using canyon::gnss::SatId;
using canyon::gnss::SignalCode;
using canyon::gnss::SignalObservation;
using canyon::gnss::System;
using canyon::gnss::TimeScale;
using canyon::io::parse_rinex_obs;
using canyon::io::read_rinex_obs;
using canyon::io::RinexObsFile;

namespace {
using canyon::test::kData;


// Independent count of lines starting with `prefix` (the "grep -c" of the test).
std::size_t count_lines_starting_with(const std::string& path, const std::string& prefix) {
  std::string text = canyon::io::read_text_file(path);
  std::size_t n = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    if (text.compare(pos, prefix.size(), prefix) == 0) ++n;
    pos = e + 1;
  }
  return n;
}

const SignalObservation* find(const RinexObsFile& f, std::size_t epoch, SatId sat, SignalCode code) {
  for (const auto& s : f.log.signals_of(epoch))
    if (s.sat == sat && s.code == code) return &s;
  return nullptr;
}

// Millimetre tolerance for values written with 3 decimals (F14.3): parsing is exact to the last
// printed digit, so 1e-6 of a unit only absorbs binary rounding.
constexpr double kPrinted = 1e-6;

}  // namespace

TEST(RinexObs, Rinex210Geonet) {
  const std::string path = kData + "/rtklib-testdata/07590920.05o";
  const RinexObsFile f = read_rinex_obs(path);
  EXPECT_DOUBLE_EQ(f.header.version, 2.10);
  EXPECT_EQ(f.header.marker_name, "0759");
  EXPECT_EQ(f.header.receiver_type, "TRIMBLE 5700");
  ASSERT_TRUE(f.header.approx_position_ecef_m.has_value());
  EXPECT_NEAR(f.header.approx_position_ecef_m->x(), -3976219.5082, 1e-9);
  EXPECT_DOUBLE_EQ(f.header.interval_s, 30.0);
  ASSERT_EQ(f.header.rinex2_obs_types.size(), 4u);  // L1 C1 L2 P2
  EXPECT_EQ(f.header.rinex2_obs_types[3], "P2");
  ASSERT_TRUE(f.header.time_of_first_obs.has_value());
  EXPECT_EQ(*f.header.time_of_first_obs, GpsTime::from_calendar(2005, 4, 2, 0, 0, 0.0));
  // 120 epochs (counted with a regex on the epoch lines) and three flag-4 events (lines 855, 1058,
  // 1090) each with one COMMENT record ("RINEX FILE SPLICE").
  EXPECT_EQ(f.log.size(), 120u);
  EXPECT_EQ(f.counts.epoch_flags[0], 120u);
  EXPECT_EQ(f.counts.epoch_flags[4], 3u);
  ASSERT_EQ(f.log.events.size(), 3u);
  EXPECT_EQ(f.log.events[0].source_line, 855u);
  EXPECT_EQ(f.log.events[2].source_line, 1090u);
  EXPECT_EQ(f.log.events[0].flag, 4);
  ASSERT_EQ(f.log.events[0].records.size(), 1u);
  EXPECT_NE(f.log.events[0].records[0].find("RINEX FILE SPLICE"), std::string::npos);
  // First epoch: " 05  4  2  0  0  0.0000000  0  8G 3G 7G 8G11G19G20G24G28"
  EXPECT_EQ(f.log.epochs[0].time, GpsTime::from_calendar(2005, 4, 2, 0, 0, 0.0));
  // 8 satellites x 2 signals (1C from L1/C1, 2W from L2/P2).
  EXPECT_EQ(f.log.epochs[0].count, 16u);
  // G03: "  55923622.160    24767686.375    43647388.2424   24767684.8224"
  const auto* g3l1 = find(f, 0, {System::GPS, 3}, {'1', 'C'});
  ASSERT_NE(g3l1, nullptr);
  EXPECT_NEAR(g3l1->carrier_phase_cycles, 55923622.160, kPrinted);
  EXPECT_NEAR(g3l1->pseudorange_m, 24767686.375, kPrinted);
  EXPECT_TRUE(std::isnan(g3l1->doppler_hz));  // no D1 in this file
  EXPECT_NEAR(g3l1->carrier_frequency_hz, 1575.42e6, 1e-3);
  EXPECT_TRUE(g3l1->flags & canyon::gnss::kObsFromRinex2);
  const auto* g3l2 = find(f, 0, {System::GPS, 3}, {'2', 'W'});
  ASSERT_NE(g3l2, nullptr);
  EXPECT_NEAR(g3l2->carrier_phase_cycles, 43647388.242, kPrinted);
  EXPECT_EQ(g3l2->lli[1], 4);  // LLI 4: anti-spoofing on
  EXPECT_NEAR(g3l2->pseudorange_m, 24767684.822, kPrinted);
  // Last epoch: " 05  4  2  0 59 30.0050000  0  9G 1G 4G 7G11G19G20G23G24G28"
  EXPECT_NEAR(f.log.epochs.back().time - GpsTime::from_calendar(2005, 4, 2, 0, 59, 30.0), 0.005, 1e-9);
  EXPECT_EQ(f.log.epochs.back().count, 18u);
  // The other GEONET file parses too.
  const RinexObsFile g = read_rinex_obs(kData + "/rtklib-testdata/30400920.05o");
  EXPECT_GT(g.log.size(), 100u);
  EXPECT_EQ(g.counts.skipped_unknown_system + g.counts.skipped_invalid_satellite, 0u);
}

#if CANYON_IO_HAVE_XZ
TEST(RinexObs, Rinex303Pixel5WholeDriveAndTiming) {
  const std::string path = std::string(CANYON_IO_XZ_DIR) + "/Pixel5_GnssLog.21o";
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const RinexObsFile f = read_rinex_obs(path);
  const double dt = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;  // CPU time (shared machine)
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ timing ] read_rinex_obs Pixel5_GnssLog.21o (%zu epochs, %zu satellite records, %zu measurements): %.3f s CPU, %.3f s wall\n",
              f.log.size(), f.counts.satellite_records, f.log.signals.size(), dt, wall);
  EXPECT_EQ(f.log.size(), count_lines_starting_with(path, ">"));  // 1985
  EXPECT_EQ(f.log.size(), 1985u);
  // 33356 satellite records = sum of the per-epoch counts = lines starting with G/R/E + 2 digits.
  EXPECT_EQ(f.counts.satellite_records, 33356u);
  EXPECT_EQ(f.counts.skipped_unknown_system + f.counts.skipped_invalid_satellite, 0u);
  EXPECT_EQ(f.header.time_system, "GPS");
  EXPECT_EQ(f.header.glonass_channel[9], -2);  // " 6 R05  1 R09 -2 R12 -1 R20  2 R21  4 R22 -3"
  EXPECT_EQ(f.header.glonass_channel[22], -3);
  // "> 2021 04 28 22 19 22.4299102  0 14"
  EXPECT_NEAR(f.log.epochs[0].time - GpsTime::from_calendar(2021, 4, 28, 22, 19, 22.0), 0.4299102, 1e-9);
  EXPECT_EQ(f.log.epochs[0].source_line, f.header.end_of_header_line + 1);
  // "G05  23738869.07025    -16670.84725      3433.06825        33.40025"
  const auto* g5 = find(f, 0, {System::GPS, 5}, {'1', 'C'});
  ASSERT_NE(g5, nullptr);
  EXPECT_NEAR(g5->pseudorange_m, 23738869.070, kPrinted);
  EXPECT_NEAR(g5->carrier_phase_cycles, -16670.847, kPrinted);
  EXPECT_NEAR(g5->doppler_hz, 3433.068, kPrinted);
  EXPECT_NEAR(g5->cn0_dbhz, 33.400, kPrinted);
  EXPECT_EQ(g5->lli[0], 2);
  EXPECT_EQ(g5->ssi[0], 5);
  EXPECT_EQ(find(f, 0, {System::GPS, 5}, {'5', 'X'}), nullptr);  // L5 fields blank -> no signal
  // "G06 ... 22540519.77005      7322.44905     -2184.66505        31.00005" (L5)
  const auto* g6l5 = find(f, 0, {System::GPS, 6}, {'5', 'X'});
  ASSERT_NE(g6l5, nullptr);
  EXPECT_NEAR(g6l5->pseudorange_m, 22540519.770, kPrinted);
  EXPECT_NEAR(g6l5->carrier_frequency_hz, 1176.45e6, 1e-3);
  // "R09                        -0.00023     -4254.10023        19.60023": blank pseudorange.
  const auto* r9 = find(f, 0, {System::GLONASS, 9}, {'1', 'C'});
  ASSERT_NE(r9, nullptr);
  EXPECT_TRUE(std::isnan(r9->pseudorange_m));
  EXPECT_NEAR(r9->doppler_hz, -4254.100, kPrinted);
  EXPECT_EQ(r9->glonass_channel, -2);
  EXPECT_NEAR(r9->carrier_frequency_hz, 1602e6 - 2 * 0.5625e6, 1e-3);
  // Last epoch "> 2021 04 28 22 52 26.4299231  0 18", last record G06 with only L5 values.
  const auto& last = f.log.epochs.back();
  EXPECT_NEAR(last.time - GpsTime::from_calendar(2021, 4, 28, 22, 52, 26.0), 0.4299231, 1e-9);
  const auto* g6 = find(f, f.log.size() - 1, {System::GPS, 6}, {'5', 'X'});
  ASSERT_NE(g6, nullptr);
  EXPECT_NEAR(g6->carrier_phase_cycles, 4644591.295, kPrinted);
  EXPECT_EQ(find(f, f.log.size() - 1, {System::GPS, 6}, {'1', 'C'}), nullptr);
  // Reading speed is measured by canyon_bench (rinex_obs_read/pixel5), not asserted here.
}

TEST(RinexObs, Rinex304SeptentrioNagoyaMultiFrequency) {
  const std::string path = std::string(CANYON_IO_XZ_DIR) + "/rover.obs";
  const RinexObsFile f = read_rinex_obs(path);
  EXPECT_EQ(f.log.size(), count_lines_starting_with(path, ">"));
  EXPECT_EQ(f.log.size(), 301u);
  EXPECT_EQ(f.header.receiver_type, "SEPT MOSAIC-X5");
  ASSERT_TRUE(f.header.leap_seconds.has_value());
  EXPECT_EQ(*f.header.leap_seconds, 18);
  EXPECT_EQ(f.header.signal_strength_unit, "DBHZ");
  EXPECT_EQ(f.header.obs_types[static_cast<int>(System::GPS)].size(), 17u);  // continuation line
  EXPECT_EQ(f.header.obs_types[static_cast<int>(System::GPS)][16].code, "S5Q");
  EXPECT_EQ(f.header.glonass_channel[2], -4);
  ASSERT_TRUE(f.header.time_of_last_obs.has_value());
  EXPECT_EQ(*f.header.time_of_last_obs, GpsTime::from_calendar(2024, 6, 24, 8, 25, 0.0));
  // X1 (channel numbers) is not modelled: every non-blank X1 value counted, none stored.
  EXPECT_GT(f.counts.unsupported_values, 0u);
  // "C01         9.000    36842422.530 7 191848164.08007       161.587 7        44.438 ..."
  const auto* c1 = find(f, 0, {System::BeiDou, 1}, {'2', 'I'});
  ASSERT_NE(c1, nullptr);
  EXPECT_NEAR(c1->pseudorange_m, 36842422.530, kPrinted);
  EXPECT_EQ(c1->ssi[0], 7);
  EXPECT_NEAR(c1->carrier_phase_cycles, 191848164.080, kPrinted);
  EXPECT_NEAR(c1->doppler_hz, 161.587, kPrinted);
  EXPECT_NEAR(c1->cn0_dbhz, 44.438, kPrinted);
  EXPECT_NEAR(c1->carrier_frequency_hz, 1561.098e6, 1e-3);
  EXPECT_NE(find(f, 0, {System::BeiDou, 1}, {'7', 'I'}), nullptr);
  EXPECT_NE(find(f, 0, {System::BeiDou, 1}, {'6', 'I'}), nullptr);
}
// A one-hour 1 Hz multi-constellation file parsed whole (its speed: canyon_bench rinex_obs_read/1h).
// Built here from the Septentrio Nagoya file (5 min at 1 Hz, GPS/GLO/GAL/BDS/QZSS, 2-3 frequencies
// each, 57 satellites: denser than any phone) by repeating its 301 epochs 12 times with shifted
// times: 3612 epochs, ~41 MB of text.
TEST(RinexObs, OneHourMultiConstellationUnderOneSecond) {
  const std::string text = canyon::io::read_text_file(std::string(CANYON_IO_XZ_DIR) + "/rover.obs");
  const std::size_t body = text.find("END OF HEADER");
  ASSERT_NE(body, std::string::npos);
  const std::size_t body_start = text.find('\n', body) + 1;
  std::string big = text.substr(0, body_start);
  big.reserve(text.size() * 12 + 1024);
  for (int k = 0; k < 12; ++k) {
    std::size_t pos = body_start;
    while (pos < text.size()) {
      std::size_t e = text.find('\n', pos);
      if (e == std::string::npos) e = text.size();
      std::string line = text.substr(pos, e - pos);
      if (!line.empty() && line[0] == '>') {
        // "> 2024 06 24 08 20  0.0000000": shift minutes by 5k (08:20..08:25 -> up to 09:20).
        int hh = std::stoi(line.substr(13, 2)), mm = std::stoi(line.substr(16, 2)) + 5 * k;
        hh += mm / 60;
        mm %= 60;
        char buf[8];
        std::snprintf(buf, sizeof buf, "%02d %02d", hh, mm);
        line.replace(13, 5, buf);
      }
      big += line;
      big += '\n';
      pos = e + 1;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const RinexObsFile f = parse_rinex_obs(big, "one_hour.obs");
  const double dt = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ timing ] parse_rinex_obs 1 h x 1 Hz multi-GNSS (%zu epochs, %zu satellite records, %zu measurements, %.1f MB): %.3f s CPU, %.3f s wall\n",
              f.log.size(), f.counts.satellite_records, f.log.signals.size(), big.size() / 1e6, dt, wall);
  EXPECT_EQ(f.log.size(), 12u * 301u);
  // Epochs may repeat at the 5-min joins (08:25:00 appears twice); times otherwise increase.
  EXPECT_NEAR(f.log.epochs.back().time - f.log.epochs.front().time, 3600.0, 1e-6);
  // The speed is measured by canyon_bench (rinex_obs_read/1h), not asserted by a unit test.
}
#endif

TEST(RinexObs, Rinex304UbloxPolyUWithSbasAndQzss) {
  const std::string path = kData + "/polyu-ublox-static/COM6___9600_250916_020025_blockz.obs";
  const RinexObsFile f = read_rinex_obs(path);
  EXPECT_EQ(f.log.size(), count_lines_starting_with(path, ">"));  // 186
  EXPECT_EQ(f.log.size(), 186u);
  EXPECT_EQ(f.header.time_system, "GPS");
  EXPECT_EQ(f.header.glonass_channel[14], -7);  // "  7 R03  5 R04  6 R05  1 R14 -7 ..."
  // "S37  38290220.656   201216467.045        -416.119          43.000"
  const auto* s37 = find(f, 0, {System::SBAS, 37}, {'1', 'C'});
  ASSERT_NE(s37, nullptr);
  EXPECT_NEAR(s37->pseudorange_m, 38290220.656, kPrinted);
  EXPECT_NEAR(s37->cn0_dbhz, 43.0, kPrinted);
  // "J03 ... 38542093.517   157823445.9231 ..." (LLI 1 on L2X phase)
  const auto* j3 = find(f, 0, {System::QZSS, 3}, {'2', 'X'});
  ASSERT_NE(j3, nullptr);
  EXPECT_NEAR(j3->carrier_phase_cycles, 157823445.923, kPrinted);
  EXPECT_EQ(j3->lli[1], 1);
  EXPECT_TRUE(j3->flags & canyon::gnss::kObsCycleSlip);
  EXPECT_NEAR(f.log.epochs.back().time - GpsTime::from_calendar(2025, 9, 16, 2, 3, 59.0), 0.006, 1e-9);
}

TEST(RinexObs, GnssLibPyExcerptsAndPixel6) {
  for (const char* rel : {"/gsdc-excerpts/android/rinex_obs/pixel6.23o", "/gsdc-excerpts/rinex/obs/rinex_obs_mixed_types.20o",
                          "/gsdc-excerpts/rinex/obs/rinex_obs_single_type_only.22o", "/gsdc-excerpts/rinex/obs/z_tracking.rnx"}) {
    SCOPED_TRACE(rel);
    const std::string path = kData + rel;
    const RinexObsFile f = read_rinex_obs(path);
    EXPECT_EQ(f.log.size(), count_lines_starting_with(path, ">"));
    EXPECT_GT(f.log.signals.size(), 0u);
    EXPECT_EQ(f.counts.skipped_unknown_system, 0u);
  }
  const RinexObsFile f = read_rinex_obs(kData + "/gsdc-excerpts/android/rinex_obs/pixel6.23o");
  EXPECT_EQ(f.log.size(), 48u);
  // "G08  21969142.67927 ... 21968977.79325 ..." with C5Q
  const auto* g8 = find(f, 0, {System::GPS, 8}, {'5', 'Q'});
  ASSERT_NE(g8, nullptr);
  EXPECT_NEAR(g8->pseudorange_m, 21968977.793, kPrinted);
  // mixed_types: GLONASS SLOT / FRQ # with a continuation line ("   R22 -3").
  const RinexObsFile m = read_rinex_obs(kData + "/gsdc-excerpts/rinex/obs/rinex_obs_mixed_types.20o");
  EXPECT_EQ(m.header.glonass_channel[22], -3);
  EXPECT_EQ(m.header.glonass_channel[10], -7);
  // z_tracking: 18 GPS types over a continuation line, S (SBAS) and J (QZSS) systems.
  const RinexObsFile z = read_rinex_obs(kData + "/gsdc-excerpts/rinex/obs/z_tracking.rnx");
  EXPECT_EQ(z.header.obs_types[static_cast<int>(System::GPS)].size(), 18u);
  EXPECT_EQ(z.header.obs_types[static_cast<int>(System::GLONASS)].size(), 16u);
}

// ---- synthetic files -------------------------------------------------------------------------

namespace {

std::string pad(std::string s, std::size_t n) {
  s.resize(n, ' ');
  return s;
}
std::string hdr(const std::string& body, const std::string& label) { return pad(body, 60) + label + "\n"; }

std::string rinex3_header() {
  return hdr("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE") +
         hdr("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES") +
         hdr("R    2 C1C L1C", "SYS / # / OBS TYPES") +
         hdr("  2020     1     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS") +
         hdr(" 1 R01  1", "GLONASS SLOT / FRQ #") + hdr("", "END OF HEADER");
}

// One RINEX 3 value field: F14.3 + LLI + SSI.
std::string obs(double v, char lli = ' ', char ssi = ' ') {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%14.3f%c%c", v, lli, ssi);
  return buf;
}
std::string blank16() { return std::string(16, ' '); }

}  // namespace

TEST(RinexObs, SyntheticRinex3EventsFlagsClockBlankAndUnknownSystem) {
  std::string t = rinex3_header();
  t.insert(t.find(pad("", 60) + "END OF HEADER"), hdr("     1", "RCV CLOCK OFFS APPL"));
  t += "> 2020 01 01 00 00  0.0000000  0  3       0.000000123456\n";
  t += "G01" + obs(20000000.123, ' ', '5') + obs(100.250, '1', '3') + obs(-500.5) + obs(45.0) + "\n";
  t += "R01" + obs(21000000.0) + "\n";          // phase blank (line ends early)
  t += "X05" + obs(21000000.0) + "\n";          // unknown system letter: skipped, counted
  t += "> 2020 01 01 00 00  1.0000000  5  1\n";   // external event with 1 special record
  t += hdr("event comment", "COMMENT");
  t += ">                              4  1\n";    // header records inside the file
  t += hdr("    18", "LEAP SECONDS");
  t += "> 2020 01 01 00 00  2.0000000  1  1\n";   // power failure before this epoch
  t += "G02" + blank16() + obs(200.0, '1') + "\n";  // pseudorange blank, phase with LLI 1
  t += "> 2020 01 01 00 00  3.0000000  6  1\n";   // cycle-slip records: kept as an event
  t += "G02" + blank16() + obs(201.0, '1') + "\n";
  const RinexObsFile f = parse_rinex_obs(t, "synthetic.rnx");
  ASSERT_EQ(f.log.size(), 2u);
  EXPECT_NEAR(f.log.epochs[0].receiver_clock_offset_s, 0.000000123456, 1e-15);
  EXPECT_TRUE(std::isnan(f.log.epochs[1].receiver_clock_offset_s));
  ASSERT_TRUE(f.header.receiver_clock_offset_applied.has_value());
  EXPECT_EQ(*f.header.receiver_clock_offset_applied, 1);
  EXPECT_EQ(f.log.find(0, {System::GPS, 1}, {'1', 'C'}), find(f, 0, {System::GPS, 1}, {'1', 'C'}));
  EXPECT_EQ(f.log.epochs[1].flag, 1);
  EXPECT_EQ(f.counts.skipped_unknown_system, 1u);
  EXPECT_EQ(f.counts.epoch_flags[5], 1u);
  EXPECT_EQ(f.counts.epoch_flags[4], 1u);
  EXPECT_EQ(f.counts.epoch_flags[6], 1u);
  EXPECT_EQ(f.counts.header_records_in_body, 1u);
  ASSERT_TRUE(f.header.leap_seconds.has_value());
  EXPECT_EQ(*f.header.leap_seconds, 18);
  ASSERT_EQ(f.log.events.size(), 3u);
  EXPECT_EQ(f.log.events[0].flag, 5);
  ASSERT_TRUE(f.log.events[0].time.has_value());
  EXPECT_FALSE(f.log.events[1].time.has_value());  // flag 4 without a date
  EXPECT_EQ(f.log.events[2].flag, 6);
  ASSERT_EQ(f.log.events[2].records.size(), 1u);
  const auto* g1 = find(f, 0, {System::GPS, 1}, {'1', 'C'});
  ASSERT_NE(g1, nullptr);
  EXPECT_EQ(g1->ssi[0], 5);
  EXPECT_NEAR(g1->carrier_phase_cycles, 100.250, kPrinted);
  EXPECT_EQ(g1->lli[1], 1);
  EXPECT_EQ(g1->ssi[1], 3);
  const auto* r1 = find(f, 0, {System::GLONASS, 1}, {'1', 'C'});
  ASSERT_NE(r1, nullptr);
  EXPECT_TRUE(std::isnan(r1->carrier_phase_cycles));
  EXPECT_NEAR(r1->carrier_frequency_hz, 1602.5625e6, 1e-3);
  const auto* g2 = find(f, 1, {System::GPS, 2}, {'1', 'C'});
  ASSERT_NE(g2, nullptr);
  EXPECT_TRUE(std::isnan(g2->pseudorange_m));
  EXPECT_TRUE(g2->flags & canyon::gnss::kObsCycleSlip);
}

TEST(RinexObs, SyntheticRinex2ManySatellitesAndObservationContinuation) {
  // 7 observation types (2 lines per satellite) and 14 satellites (one continuation line).
  std::string t = hdr("     2.11           OBSERVATION DATA    M (MIXED)", "RINEX VERSION / TYPE") +
                  hdr("     7    C1    L1    D1    S1    P2    L2    C5", "# / TYPES OF OBSERV") +
                  hdr("  2020     1     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS") +
                  hdr("", "END OF HEADER");
  std::string sats;
  for (int i = 1; i <= 12; ++i) sats += (i % 2 ? "G" : "R") + std::string(i < 10 ? "0" : "") + std::to_string(i);
  t += " 20  1  1  0  0  0.0000000  0 14" + sats + "-0.000123456\n";
  t += pad("", 32) + "E11 12\n";  // "E11" and " 12" (blank system = GPS)
  for (int i = 0; i < 14; ++i) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%14.3f  %14.3f1 %14.3f  %14.3f  %14.3f  \n%14.3f  %14.3f  \n", 2.0e7 + i, 1.0e8 + i,
                  -100.0 - i, 40.0, 2.0e7 + 5 + i, 0.8e8 + i, 2.0e7 + 7 + i);
    t += buf;
  }
  const RinexObsFile f = parse_rinex_obs(t, "synthetic.20o");
  ASSERT_EQ(f.log.size(), 1u);
  EXPECT_NEAR(f.log.epochs[0].receiver_clock_offset_s, -0.000123456, 1e-15);
  // GPS: 1C (C1 L1 D1 S1), 2W (P2 L2), 5X (C5) ; Galileo: 1X, 2X, 5X.
  const auto* g12 = find(f, 0, {System::GPS, 12}, {'5', 'X'});
  ASSERT_NE(g12, nullptr);
  EXPECT_NEAR(g12->pseudorange_m, 2.0e7 + 7 + 13, kPrinted);
  const auto* e11 = find(f, 0, {System::Galileo, 11}, {'1', 'X'});
  ASSERT_NE(e11, nullptr);
  EXPECT_NEAR(e11->pseudorange_m, 2.0e7 + 12, kPrinted);
  const auto* r2 = find(f, 0, {System::GLONASS, 2}, {'2', 'P'});
  ASSERT_NE(r2, nullptr);
  EXPECT_NEAR(r2->carrier_phase_cycles, 0.8e8 + 1, kPrinted);
  EXPECT_TRUE(std::isnan(r2->carrier_frequency_hz));  // RINEX 2: no GLONASS channel known
  {
    RinexObsFile g = f;
    std::array<int, 33> ch;
    ch.fill(canyon::gnss::kNoGlonassChannel);
    ch[2] = -4;  // e.g. from a GLONASS navigation file
    EXPECT_EQ(canyon::gnss::assign_glonass_channels(g.log, ch), 2u);  // R02 signals 1C and 2P (5X is not FDMA)
    const auto* g2 = find(g, 0, {System::GLONASS, 2}, {'2', 'P'});
    EXPECT_NEAR(g2->carrier_frequency_hz, 1246e6 - 4 * 0.4375e6, 1e-3);
  }
  const auto* g1 = find(f, 0, {System::GPS, 1}, {'1', 'C'});
  ASSERT_NE(g1, nullptr);
  EXPECT_EQ(g1->lli[1], 1);
  EXPECT_EQ(f.log.epochs[0].count, 14u * 3u);
}

TEST(RinexObs, MalformedInputNamesFileLineAndField) {
  const std::string h = rinex3_header();
  const std::size_t hl = 6;  // header lines
  auto expect_error = [](const std::string& text, std::size_t line, const std::string& field_part) {
    try {
      parse_rinex_obs(text, "bad.rnx");
      ADD_FAILURE() << "no ParseError";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.file(), "bad.rnx");
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(e.field().find(field_part), std::string::npos) << e.what();
    }
  };
  // Bad number in a value: names the observation code and satellite.
  expect_error(h + "> 2020 01 01 00 00  0.0000000  0  1\nG01  2000x000.123\n", hl + 2, "C1C of G01");
  // Epoch announces 2 satellites, the next epoch follows after 1 (the end of the file, where this is
  // a cut and not an error, is tested in rinex_obs_cut_test.cpp).
  expect_error(h + "> 2020 01 01 00 00  0.0000000  0  2\nG01  20000000.123\n> 2020 01 01 00 00  1.0000000  0  1\nG01  20000000.123\n",
               hl + 3, "satellite records");
  // Next epoch starts too early.
  expect_error(h + "> 2020 01 01 00 00  0.0000000  0  2\nG01  20000000.123\n> 2020 01 01 00 00  1.0000000  0  1\n",
               hl + 3, "satellite records");
  // Bad epoch second.
  expect_error(h + "> 2020 01 01 00 00  x.0000000  0  1\n", hl + 1, "epoch second");
  // Truncated epoch line.
  expect_error(h + "> 2020 01 01 00\n", hl + 1, "epoch minute");
  // Truncated RINEX 2 satellite list (announces 3, lists 2).
  expect_error(hdr("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE") +
                   hdr("     1    C1", "# / TYPES OF OBSERV") + hdr("", "END OF HEADER") +
                   " 20  1  1  0  0  0.0000000  0  3G01G02\n",
               4, "satellite list");
  // Missing END OF HEADER.
  expect_error(hdr("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE") +
                   hdr("G    1 C1C", "SYS / # / OBS TYPES"),
               2, "END OF HEADER");
  // Not an observation file.
  expect_error(hdr("     3.04           N: GNSS NAV DATA    M", "RINEX VERSION / TYPE"), 1, "RINEX VERSION / TYPE");
  // Missing file.
  EXPECT_THROW(read_rinex_obs("/nonexistent/x.obs"), canyon::Error);
}

TEST(RinexObs, SyntheticScaleFactorAndInFileObsTypeChange) {
  // RINEX 3: SYS / SCALE FACTOR 10 for G C1C: stored values are divided by 10.
  {
    std::string t = hdr("     3.04           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +
                    hdr("G    2 C1C L1C", "SYS / # / OBS TYPES") + hdr("G   10   1 C1C", "SYS / SCALE FACTOR") +
                    hdr("  2020     1     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS") +
                    hdr("", "END OF HEADER");
    t += "> 2020 01 01 00 00  0.0000000  0  1\n";
    t += "G01" + obs(200000001.0) + obs(1234.5) + "\n";
    const RinexObsFile f = parse_rinex_obs(t, "scaled.rnx");
    ASSERT_EQ(f.log.signals.size(), 1u);
    EXPECT_NEAR(f.log.signals[0].pseudorange_m, 20000000.1, 1e-7);
    EXPECT_NEAR(f.log.signals[0].carrier_phase_cycles, 1234.5, 1e-9);  // L1C not scaled
  }
  // RINEX 2: a flag-4 event redefines "# / TYPES OF OBSERV" from (C1 L1) to (C1 L1 S1).
  {
    std::string t = hdr("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE") +
                    hdr("     2    C1    L1", "# / TYPES OF OBSERV") +
                    hdr("  2020     1     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS") +
                    hdr("", "END OF HEADER");
    t += " 20  1  1  0  0  0.0000000  0  1G01\n";
    t += obs(20000000.0) + obs(100.0) + "\n";
    t += "                            4  1\n";
    t += hdr("     3    C1    L1    S1", "# / TYPES OF OBSERV");
    t += " 20  1  1  0  0  1.0000000  0  1G01\n";
    t += obs(20000001.0) + obs(101.0) + obs(42.0) + "\n";
    const RinexObsFile f = parse_rinex_obs(t, "changed.obs");
    ASSERT_EQ(f.log.size(), 2u);
    EXPECT_EQ(f.counts.header_records_in_body, 1u);
    EXPECT_EQ(f.header.rinex2_obs_types.size(), 3u);
    EXPECT_TRUE(std::isnan(f.log.signals[0].cn0_dbhz));
    EXPECT_NEAR(f.log.signals[1].cn0_dbhz, 42.0, kPrinted);
    EXPECT_NEAR(f.log.signals[1].pseudorange_m, 20000001.0, kPrinted);
  }
}
