// SPDX-License-Identifier: MIT
/// The track writers for other tools (methods/track_export.hpp) on hand-made tracks: the .pos file
/// read back by canyon's RTKLIB reader (positions, Q, standard deviations, header lines), RTKLIB's
/// signed square roots of a known covariance, the segment rule, KML and GPX segments and times (UTC
/// from GPST with the leap seconds of the date), NMEA fields and checksums recomputed here.
/// Independent readers (RTKLIB pos2kml, gpsbabel, xmllint) check the tool's files in
/// tests/tool/track_formats_test.sh.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/gnss/frames.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/methods/track_export.hpp>

namespace {

using canyon::gnss::GpsTime;
using canyon::methods::EpochSolution;
using canyon::methods::SolutionStatus;
namespace gnss = canyon::gnss;
namespace methods = canyon::methods;

constexpr double kDeg = gnss::kPi / 180.0;

/// A walk east-north-east from (35 N, 139 E, 50 m) at 1 Hz from GPS week 2155, tow 331200.25
/// (2021-04-28 20:00:00.25 GPST = 19:59:42.25 UTC), velocity 1 m/s east + 0.5 m/s north, and an
/// ENU covariance that changes with the row.
std::vector<EpochSolution> walk(int n, double lat_deg = 35.0, double lon_deg = 139.0) {
  const Eigen::Vector3d p0 = gnss::geodetic_to_ecef({lat_deg * kDeg, lon_deg * kDeg, 50.0});
  const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(lat_deg * kDeg, lon_deg * kDeg);
  std::vector<EpochSolution> sol(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    EpochSolution& s = sol[static_cast<std::size_t>(k)];
    s.time = GpsTime::from_week_tow(2155, 331200.25 + k);
    s.status = SolutionStatus::Ok;
    s.position_ecef_m = p0 + R.transpose() * Eigen::Vector3d(1.0 * k, 0.5 * k, 0.1 * k);
    s.velocity_ecef_mps = R.transpose() * Eigen::Vector3d(1.0, 0.5, 0.0);
    Eigen::Matrix3d c;
    c << 4.0 + k, -1.0 + 0.1 * k, 0.5, -1.0 + 0.1 * k, 9.0, -2.0, 0.5, -2.0, 16.0 + 0.5 * k;
    s.set_position_covariance_ecef(R.transpose() * c * R);
    s.num_sats = 5 + k % 4;
  }
  return sol;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

std::string temp(const std::string& name) { return ::testing::TempDir() + "track_export_" + name; }

/// xmllint --noout: well-formed XML (skips when xmllint is not installed).
void expect_well_formed(const std::string& path) {
  if (std::system("command -v xmllint >/dev/null 2>&1") != 0) {
    std::printf("xmllint not installed (apt-get install libxml2-utils): well-formedness not checked\n");
    return;
  }
  EXPECT_EQ(std::system(("xmllint --noout '" + path + "'").c_str()), 0) << path;
}

/// The text `write(path)` writes to a temporary file `name` (checked well-formed with `xml`).
template <class Write>
std::string written(const std::string& name, Write write, bool xml) {
  const std::string path = temp(name);
  write(path);
  const std::string t = read_all(path);
  if (xml) expect_well_formed(path);
  std::remove(path.c_str());
  return t;
}

TEST(TrackExport, PosRoundTripThroughCanyonsReader) {
  std::vector<EpochSolution> sol = walk(8);
  sol[2].status = SolutionStatus::MotionOnly;
  sol[3].status = SolutionStatus::Suspect;
  sol[4].status = SolutionStatus::NoSolution;
  sol[5].covariance_enu_m2.setConstant(NAN);  // a method without covariance: sd 0.0000 as RTKLIB
  const std::string path = temp("roundtrip.pos");
  methods::write_solution_pos(path, sol, "canyon test");
  const canyon::io::PosFile pf = canyon::io::read_rtklib_pos(path);
  ASSERT_EQ(pf.records.size(), 7u) << "every row with a position, no_solution left out";
  EXPECT_EQ(pf.form, canyon::io::PosForm::llh_deg);
  std::size_t r = 0;
  const int expected_q[] = {5, 5, 7, 0, 5, 5, 5};
  for (std::size_t k = 0; k < sol.size(); ++k) {
    if (sol[k].status == SolutionStatus::NoSolution) continue;
    const canyon::io::PosRecord& rec = pf.records[r];
    const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[k].position_ecef_m);
    EXPECT_NEAR(rec.t - sol[k].time, 0.0, 5e-4) << k;
    EXPECT_NEAR(rec.geodetic.lat_rad / kDeg, g.lat_rad / kDeg, 1e-9) << k;
    EXPECT_NEAR(rec.geodetic.lon_rad / kDeg, g.lon_rad / kDeg, 1e-9) << k;
    EXPECT_NEAR(rec.geodetic.height_m, g.height_m, 5e-5) << k;
    EXPECT_EQ(rec.q, expected_q[r]) << k;
    EXPECT_EQ(rec.ns, sol[k].num_sats) << k;
    // the reader's covariance is in (N, E, U); the file's precision is 1e-4 m on each sd
    const Eigen::Matrix3d& c = sol[k].covariance_enu_m2;
    if (k == 5) {
      EXPECT_EQ(rec.cov_m2, Eigen::Matrix3d::Zero()) << "no covariance: every sd written 0";
    } else {
      EXPECT_NEAR(std::sqrt(rec.cov_m2(0, 0)), std::sqrt(c(1, 1)), 5e-5) << k;
      EXPECT_NEAR(std::sqrt(rec.cov_m2(1, 1)), std::sqrt(c(0, 0)), 5e-5) << k;
      EXPECT_NEAR(std::sqrt(rec.cov_m2(2, 2)), std::sqrt(c(2, 2)), 5e-5) << k;
      const auto sroot = [](double v) { return v < 0 ? -std::sqrt(-v) : std::sqrt(v); };
      EXPECT_NEAR(sroot(rec.cov_m2(0, 1)), sroot(c(0, 1)), 5e-5) << "sdne, row " << k;
      EXPECT_NEAR(sroot(rec.cov_m2(1, 2)), sroot(c(0, 2)), 5e-5) << "sdeu, row " << k;
      EXPECT_NEAR(sroot(rec.cov_m2(0, 2)), sroot(c(1, 2)), 5e-5) << "sdun, row " << k;
    }
    EXPECT_EQ(rec.age_s, 0.0);
    EXPECT_EQ(rec.ratio, 0.0);
    ++r;
  }
  std::remove(path.c_str());
}

TEST(TrackExport, OffDiagonalsAreRtklibsSignedSquareRoots) {
  Eigen::Matrix3d c;  // E, N, U
  c << 2.25, -4.0, 2.25, -4.0, 16.0, -0.01, 2.25, -0.01, 6.25;
  const Eigen::Matrix<double, 6, 1> sd = methods::pos_standard_deviations(c);
  // sdn sde sdu sdne sdeu sdun
  EXPECT_DOUBLE_EQ(sd[0], 4.0);
  EXPECT_DOUBLE_EQ(sd[1], 1.5);
  EXPECT_DOUBLE_EQ(sd[2], 2.5);
  EXPECT_DOUBLE_EQ(sd[3], -2.0);
  EXPECT_DOUBLE_EQ(sd[4], 1.5);
  EXPECT_DOUBLE_EQ(sd[5], -0.1);
  EXPECT_EQ(methods::pos_standard_deviations(Eigen::Matrix3d::Constant(NAN)), (Eigen::Matrix<double, 6, 1>::Zero()));
  // and as written in the file, columns 8-13 of the row
  std::vector<EpochSolution> sol = walk(1);
  const Eigen::Vector3d p = sol[0].position_ecef_m;
  const gnss::Geodetic g = gnss::ecef_to_geodetic(p);
  const Eigen::Matrix3d R = gnss::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  sol[0].set_position_covariance_ecef(R.transpose() * c * R);
  std::istringstream text(
      written("sd.pos", [&](const std::string& p) { methods::write_solution_pos(p, sol, "canyon test"); }, false));
  std::string line, row;
  while (std::getline(text, line))
    if (!line.empty() && line[0] != '%') row = line;
  std::istringstream ss(row);
  std::vector<std::string> tok;
  for (std::string t; ss >> t;) tok.push_back(t);
  ASSERT_EQ(tok.size(), 15u) << row;
  EXPECT_EQ(std::vector<std::string>(tok.begin() + 7, tok.begin() + 13),
            (std::vector<std::string>{"4.0000", "1.5000", "2.5000", "-2.0000", "1.5000", "-0.1000"}))
      << row;
}

TEST(TrackExport, PosHeaderLinesAsRtklibWritesThem) {
  const std::vector<EpochSolution> sol = walk(3);
  methods::PosHeader h;
  h.program = "canyon FGO";
  h.input_files = {"phone.21o", "brdc.21n"};
  h.elevation_mask_deg = 15.0;
  h.ionosphere = "broadcast";
  h.troposphere = "saastamoinen";
  h.ephemeris = "broadcast";
  h.navigation_systems = {"gps", "glonass"};
  const std::string t = written("header.pos", [&](const std::string& p) { methods::write_solution_pos(p, sol, h); }, false);
  const char* expected =
      "% program   : canyon FGO\n"
      "% inp file  : phone.21o\n"
      "% inp file  : brdc.21n\n"
      "% obs start : 2021/04/28 20:00:00.3 GPST (week2155 331200.3s)\n"
      "% obs end   : 2021/04/28 20:00:02.3 GPST (week2155 331202.3s)\n"
      "% pos mode  : single\n"
      "% elev mask : 15.0 deg\n"
      "% ionos opt : broadcast\n"
      "% tropo opt : saastamoinen\n"
      "% ephemeris : broadcast\n"
      "% navi sys  : gps glonass\n"
      "%\n";
  EXPECT_EQ(t.substr(0, std::string(expected).size()), expected);
  EXPECT_NE(t.find("\n%  GPST "), std::string::npos);
  // given times win over the track's
  h.obs_start = GpsTime::from_week_tow(2155, 0.0);
  EXPECT_NE(written("header.pos", [&](const std::string& p) { methods::write_solution_pos(p, sol, h); }, false)
                .find("% obs start : 2021/04/25 00:00:00.0 GPST (week2155      0.0s)\n"),
            std::string::npos);
}

TEST(TrackExport, SegmentsBreakAtMissingPositionsAndTimeGaps) {
  std::vector<EpochSolution> sol = walk(12);
  EXPECT_DOUBLE_EQ(methods::median_epoch_interval_s(sol), 1.0);
  auto ranges = [](const std::vector<methods::TrackSegment>& s) {
    std::vector<std::pair<std::size_t, std::size_t>> v;
    for (const auto& x : s) v.emplace_back(x.begin, x.end);
    return v;
  };
  using R = std::vector<std::pair<std::size_t, std::size_t>>;
  EXPECT_EQ(ranges(methods::track_segments(sol)), (R{{0, 12}}));
  sol[4].status = SolutionStatus::NoSolution;
  sol[5].status = SolutionStatus::NoSolution;
  sol[8].position_ecef_m.setConstant(NAN);  // a row without a position, whatever its status
  EXPECT_EQ(ranges(methods::track_segments(sol)), (R{{0, 4}, {6, 8}, {9, 12}}));
  // a time gap of 3.5 s > 3 x 1 s: cut; one of 2.9 s is not
  std::vector<EpochSolution> gap = walk(8);
  for (std::size_t k = 3; k < gap.size(); ++k) gap[k].time += 2.5;
  EXPECT_EQ(ranges(methods::track_segments(gap)), (R{{0, 3}, {3, 8}}));
  for (std::size_t k = 3; k < gap.size(); ++k) gap[k].time -= 0.6;
  EXPECT_EQ(ranges(methods::track_segments(gap)), (R{{0, 8}}));
  EXPECT_EQ(ranges(methods::track_segments(gap, 1.5)), (R{{0, 3}, {3, 8}})) << "an explicit threshold";
  // nothing positioned: no segment
  std::vector<EpochSolution> none(3);
  EXPECT_TRUE(methods::track_segments(none).empty());
  EXPECT_TRUE(std::isnan(methods::median_epoch_interval_s(std::vector<EpochSolution>(1))));
}

/// The walk with a no_solution hole at rows 4-5 and a suspect and a motion_only row.
std::vector<EpochSolution> walk_with_hole() {
  std::vector<EpochSolution> sol = walk(10);
  sol[4].status = SolutionStatus::NoSolution;
  sol[5].status = SolutionStatus::NoSolution;
  sol[2].status = SolutionStatus::MotionOnly;
  sol[7].status = SolutionStatus::Suspect;
  sol[9].covariance_enu_m2.setConstant(NAN);
  sol[9].sigma_h_m = NAN;
  return sol;
}

TEST(TrackExport, KmlHasOneTimedTrackPerSegment) {
  const std::vector<EpochSolution> sol = walk_with_hole();
  const std::string t =
      written("hole.kml", [&](const std::string& p) { methods::write_solution_kml(p, sol, "FGO & <me>"); }, true);
  EXPECT_EQ(count(t, "<gx:MultiTrack>"), 1u);
  EXPECT_EQ(count(t, "<gx:Track>"), 2u) << "the no_solution hole starts a new track";
  EXPECT_EQ(count(t, "<LineString>"), 2u) << "the same segments without gx";
  EXPECT_EQ(count(t, "<when>"), 8u);
  EXPECT_EQ(count(t, "<gx:coord>"), 8u);
  EXPECT_NE(t.find("<when>2021-04-28T19:59:42.250Z</when>"), std::string::npos) << "UTC = GPST - 18 s in 2021";
  EXPECT_NE(t.find("<when>2021-04-28T19:59:48.250Z</when>"), std::string::npos) << "first epoch after the hole";
  EXPECT_EQ(t.find("19:59:46.250Z"), std::string::npos) << "no_solution rows are not written";
  EXPECT_NE(t.find("<name>FGO &amp; &lt;me&gt;</name>"), std::string::npos);
  // first segment rows 0-3: ok ok motion_only ok; second rows 6-9: ok suspect ok ok
  EXPECT_NE(t.find("<gx:value>ok</gx:value><gx:value>ok</gx:value><gx:value>motion_only</gx:value><gx:value>ok</gx:value>"),
            std::string::npos);
  EXPECT_NE(t.find("<gx:value>suspect</gx:value>"), std::string::npos);
  char sig[64];
  std::snprintf(sig, sizeof sig, "<gx:value>%.3f</gx:value>", sol[0].sigma_up_m());
  EXPECT_NE(t.find(sig), std::string::npos) << sig;
  EXPECT_NE(t.find("<gx:value>4.000</gx:value>"), std::string::npos) << "sigma_up of row 0: sqrt(16)";
  EXPECT_NE(t.find("<gx:value></gx:value></gx:SimpleArrayData>"), std::string::npos) << "row 9: no sigma, empty";
  const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[6].position_ecef_m);
  std::snprintf(sig, sizeof sig, "<gx:coord>%.9f %.9f %.3f</gx:coord>", g.lon_rad / kDeg, g.lat_rad / kDeg, g.height_m);
  EXPECT_NE(t.find(sig), std::string::npos) << sig;
}

TEST(TrackExport, GpxSegmentsTimesAndFix) {
  const std::vector<EpochSolution> sol = walk_with_hole();
  const std::string t = written("hole.gpx", [&](const std::string& p) { methods::write_solution_gpx(p, sol, "FGO"); }, true);
  EXPECT_EQ(count(t, "<trk>"), 1u);
  EXPECT_EQ(count(t, "<trkseg>"), 2u) << "the no_solution hole starts a new segment";
  EXPECT_EQ(count(t, "<trkpt "), 8u);
  EXPECT_NE(t.find("version=\"1.1\""), std::string::npos);
  EXPECT_NE(t.find("xmlns=\"http://www.topografix.com/GPX/1/1\""), std::string::npos);
  EXPECT_NE(t.find("ellipsoidal"), std::string::npos) << "the desc says what ele is";
  const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[0].position_ecef_m);
  char pt[256];
  std::snprintf(pt, sizeof pt,
                "<trkpt lat=\"%.9f\" lon=\"%.9f\"><ele>%.3f</ele><time>2021-04-28T19:59:42.250Z</time><type>ok</type>"
                "<fix>3d</fix><sat>5</sat></trkpt>",
                g.lat_rad / kDeg, g.lon_rad / kDeg, g.height_m);
  EXPECT_NE(t.find(pt), std::string::npos) << pt;
  EXPECT_NE(t.find("<type>motion_only</type><fix>none</fix>"), std::string::npos);
  EXPECT_NE(t.find("<type>suspect</type><fix>none</fix>"), std::string::npos);
  EXPECT_EQ(t.find("hdop"), std::string::npos) << "no DOP is invented";
}

TEST(TrackExport, UtcTimesUseTheLeapSecondsOfTheDateAndRoundToTheMillisecond) {
  char buf[64];
  // GPS week 1900 tow 0 = 2016-06-05 00:00:00 GPST; GPST - UTC was 17 s then
  canyon::methods::detail::format_iso_utc_ms(GpsTime::from_week_tow(1900, 0.0), buf);
  EXPECT_STREQ(buf, "2016-06-04T23:59:43.000Z");
  // 0.9996 s rounds up into the next minute, never "60.000"
  canyon::methods::detail::format_iso_utc_ms(GpsTime::from_week_tow(2155, 331217.9996), buf);
  EXPECT_STREQ(buf, "2021-04-28T20:00:00.000Z");
  char hms[64], date[40];
  canyon::methods::detail::format_nmea_time(GpsTime::from_week_tow(2155, 331217.9996), hms, date);
  EXPECT_STREQ(hms, "200000.000");
  EXPECT_STREQ(date, "280421");
}

/// The fields of an NMEA sentence "$BODY*HH" after checking HH against the XOR of BODY.
std::vector<std::string> nmea_fields(const std::string& s) {
  EXPECT_GE(s.size(), 6u);
  EXPECT_EQ(s.front(), '$') << s;
  const std::size_t star = s.rfind('*');
  EXPECT_NE(star, std::string::npos) << s;
  unsigned x = 0;
  for (std::size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(s[i]);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", x);
  EXPECT_EQ(s.substr(star + 1), hex) << s;
  std::vector<std::string> f;
  std::string cur;
  for (std::size_t i = 1; i < star; ++i) {
    if (s[i] == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += s[i];
    }
  }
  f.push_back(cur);
  return f;
}

double nmea_angle_deg(const std::string& v, const std::string& hemi) {
  const double a = std::stod(v);
  const double d = std::floor(a / 100.0) + std::fmod(a, 100.0) / 60.0;
  return hemi == "S" || hemi == "W" ? -d : d;
}

TEST(TrackExport, NmeaGgaAndRmcFieldsAndChecksums) {
  std::vector<EpochSolution> sol = walk_with_hole();
  sol[8].velocity_ecef_mps = Eigen::Vector3d::Zero();  // at rest: no course
  const std::string t = written("hole.nmea", [&](const std::string& p) { methods::write_solution_nmea(p, sol); }, false);
  std::vector<std::string> lines;
  std::istringstream ss(t);
  for (std::string l; std::getline(ss, l);) {
    ASSERT_FALSE(l.empty());
    EXPECT_EQ(l.back(), '\r') << "CR LF line ends";
    lines.push_back(l.substr(0, l.size() - 1));
  }
  ASSERT_EQ(lines.size(), 17u) << "a ZDA, then a GGA and an RMC for each of the 8 rows with a position";
  EXPECT_EQ(nmea_fields(lines[0]), (std::vector<std::string>{"GNZDA", "195942.250", "28", "04", "2021", "00", "00"}));
  const std::size_t rows[] = {0, 1, 2, 3, 6, 7, 8, 9};
  for (std::size_t i = 0; i < 8; ++i) {
    const EpochSolution& s = sol[rows[i]];
    const std::vector<std::string> gga = nmea_fields(lines[2 * i + 1]);
    const std::vector<std::string> rmc = nmea_fields(lines[2 * i + 2]);
    ASSERT_EQ(gga.size(), 15u) << lines[2 * i + 1];
    ASSERT_EQ(rmc.size(), 13u) << lines[2 * i + 2];
    EXPECT_EQ(gga[0], "GNGGA");
    EXPECT_EQ(rmc[0], "GNRMC");
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    EXPECT_NEAR(nmea_angle_deg(gga[2], gga[3]), g.lat_rad / kDeg, 2e-9);
    EXPECT_NEAR(nmea_angle_deg(gga[4], gga[5]), g.lon_rad / kDeg, 2e-9);
    EXPECT_EQ(gga[6], s.status == SolutionStatus::Ok ? "1" : s.status == SolutionStatus::MotionOnly ? "6" : "0");
    char ns[8];
    std::snprintf(ns, sizeof ns, "%02d", s.num_sats);
    EXPECT_EQ(gga[7], ns);
    EXPECT_EQ(gga[8], "") << "HDOP unknown: empty";
    EXPECT_NEAR(std::stod(gga[9]), g.height_m, 5e-4);
    EXPECT_EQ(gga[10], "M");
    EXPECT_EQ(gga[11], "0.000") << "no geoid: separation 0, altitude + separation = ellipsoidal height";
    EXPECT_EQ(gga[1], rmc[1]);
    EXPECT_EQ(rmc[2], s.status == SolutionStatus::Suspect ? "V" : "A");
    EXPECT_EQ(rmc[3], gga[2]);
    EXPECT_EQ(rmc[5], gga[4]);
    EXPECT_EQ(rmc[9], "280421");
    EXPECT_EQ(rmc[12], s.status == SolutionStatus::Ok ? "A" : s.status == SolutionStatus::MotionOnly ? "E" : "N");
    if (rows[i] == 8) {
      EXPECT_EQ(rmc[7], "0.000");
      EXPECT_EQ(rmc[8], "") << "no course at rest";
    } else {
      // 1 m/s east + 0.5 m/s north at the first point: 1.118 m/s = 2.173 kn towards atan2(1, 0.5) =
      // 63.435 deg (the local north turns by the meridian convergence along the walk: < 1e-4 deg)
      EXPECT_EQ(rmc[7], "2.173");
      EXPECT_NEAR(std::stod(rmc[8]), 63.435, 0.006);
    }
  }
  EXPECT_EQ(nmea_fields(lines[1])[1], "195942.250");
  EXPECT_EQ(nmea_fields(lines[9])[1], "195948.250") << "rows 4-5 (no_solution) have no sentence";
}

TEST(TrackExport, NmeaZdaAtTheStartAndAtEachNewUtcDay) {
  // 2021-04-29 00:00:00 UTC = 00:00:18 GPST = week 2155 tow 4 x 86400 + 18 = 345618
  std::vector<EpochSolution> sol = walk(4);
  for (int k = 0; k < 4; ++k) sol[static_cast<std::size_t>(k)].time = GpsTime::from_week_tow(2155, 345616.0 + k);
  const std::string t = written("midnight.nmea", [&](const std::string& p) { methods::write_solution_nmea(p, sol); }, false);
  std::vector<std::string> zda;
  std::istringstream ss(t);
  for (std::string l; std::getline(ss, l);)
    if (l.rfind("$GNZDA", 0) == 0) zda.push_back(l.substr(0, l.find('*')));
  EXPECT_EQ(zda, (std::vector<std::string>{"$GNZDA,235958.000,28,04,2021,00,00", "$GNZDA,000000.000,29,04,2021,00,00"}));
  EXPECT_NE(t.find("$GNRMC,000001.000,A,"), std::string::npos);
  EXPECT_NE(t.find(",290421,,,A*"), std::string::npos) << "the RMC date after midnight";
}

TEST(TrackExport, NmeaHemispheresAndDegreeDigits) {
  const std::vector<EpochSolution> sol = walk(1, -33.5, -70.25);
  const std::string t = written("south.nmea", [&](const std::string& p) { methods::write_solution_nmea(p, sol); }, false);
  EXPECT_EQ(t.substr(t.find("$GNGGA"), 53), "$GNGGA,195942.250,3330.0000000,S,07015.0000000,W,1,05") << t;
  char buf[48];
  canyon::methods::detail::format_nmea_angle(12.99999999999, 2, 'N', 'S', buf);
  EXPECT_STREQ(buf, "1300.0000000,N") << "minutes never print as 60";
}

}  // namespace
