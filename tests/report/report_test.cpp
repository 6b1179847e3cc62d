// SPDX-License-Identifier: MIT
/// Tests of canyon::report::write_html_report (the tool's report, examples/report): the reader of the
/// `canyon compare --out DIR` layout on a synthetic result directory (12 methods, 300 epochs, truth,
/// residuals, no_solution rows), the page's error figures against summary.csv on a `canyon compare`
/// run of the bundled campus scenario, and the page itself loaded in a real headless browser (Debian
/// `chromium`): no console output or script error, one SVG path per method on the map, the charts and
/// the statistics table present.

#include "report/detail.hpp"
#include "report/report.hpp"

#include <canyon/methods/evaluation.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace rep = canyon::report;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kA = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;
constexpr int kEpochs = 300;
constexpr double kTow0 = 200000.0;
constexpr int kWeek = 2300;

// Independent geodetic <-> ECEF (WGS-84) to build offsets without the report's own formula.
void to_ecef(double lat, double lon, double h, double x[3]) {
  const double s = std::sin(lat * kDeg), c = std::cos(lat * kDeg);
  const double n = kA / std::sqrt(1 - kE2 * s * s);
  x[0] = (n + h) * c * std::cos(lon * kDeg);
  x[1] = (n + h) * c * std::sin(lon * kDeg);
  x[2] = (n * (1 - kE2) + h) * s;
}
void to_geodetic(const double x[3], double& lat, double& lon, double& h) {
  lon = std::atan2(x[1], x[0]) / kDeg;
  const double p = std::hypot(x[0], x[1]);
  double phi = std::atan2(x[2], p * (1 - kE2));
  for (int i = 0; i < 10; ++i) {
    const double s = std::sin(phi);
    const double n = kA / std::sqrt(1 - kE2 * s * s);
    h = p / std::cos(phi) - n;
    phi = std::atan2(x[2], p * (1 - kE2 * n / (n + h)));
  }
  lat = phi / kDeg;
}
// Point `north_m`, `east_m` away from (lat, lon) along the local tangent plane.
void offset(double lat, double lon, double north_m, double east_m, double& lat2, double& lon2) {
  double x[3];
  to_ecef(lat, lon, 0, x);
  const double sl = std::sin(lat * kDeg), cl = std::cos(lat * kDeg);
  const double so = std::sin(lon * kDeg), co = std::cos(lon * kDeg);
  const double e[3] = {-so, co, 0};
  const double n[3] = {-sl * co, -sl * so, cl};
  for (int i = 0; i < 3; ++i) x[i] += north_m * n[i] + east_m * e[i];
  double h = 0;
  to_geodetic(x, lat2, lon2, h);
}

// Truth: an L-shaped walk at 1.3 m/s on a university campus in Hong Kong, 1 Hz.
void truth_at(int k, double& lat, double& lon) {
  const double lat0 = 22.30420, lon0 = 114.17950;
  const double along = 1.3 * k;
  if (k < 150) offset(lat0, lon0, 0, along, lat, lon);
  else offset(lat0, lon0, 1.3 * (k - 150), 1.3 * 150, lat, lon);
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << p;
}

std::string num(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// Writes a synthetic `canyon compare --out` directory. Methods get noise of their own size; FGO-CV
/// is a fixed 3 m north / 4 m east off truth (no error_h_m column: the report computes 5 m); WLS has
/// no_solution rows at epochs 80..99, every method at epoch 200; FGO-PDR has motion_only rows.
void make_result_dir(const fs::path& dir, bool optional_parts, const std::vector<std::string>& methods) {
  fs::remove_all(dir);
  fs::create_directories(dir / "tracks");
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  std::string summary = "method,rmse_m,mean_m,std_m,max_m,availability,improvement_rmse_pct\n";
  const double fgo_rmse = 14.0;
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const std::string& name = methods[m];
    const double sigma = name == "WLS" ? 20 : name == "PDR" ? 12 : 14.0 - 1.0 * static_cast<double>(m);
    const bool with_error = name != "FGO-CV" && (m % 2 == 0);
    std::string t =
        "gps_week,gps_tow,unix_ms,lat_deg,lon_deg,height_m,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_h_m,num_sats,status";
    t += with_error ? ",error_h_m\n" : "\n";
    double bn = 0, be = 0;
    for (int k = 0; k < kEpochs; ++k) {
      double tl = 0, to = 0;
      truth_at(k, tl, to);
      // Random-walk errors (smooth like a smoother's), fixed for FGO-CV.
      bn = 0.95 * bn + 0.3 * sigma * g(rng);
      be = 0.95 * be + 0.3 * sigma * g(rng);
      double dn = bn, de = be;
      if (name == "FGO-CV") dn = 3, de = 4;
      const bool none = (name == "WLS" && k >= 80 && k < 100) || k == 200;
      const bool motion = name == "FGO-PDR" && k >= 120 && k < 130;
      const int sats = 8 + static_cast<int>(6 * std::sin(k / 40.0)) + (name == "WLS" ? -1 : 0);
      t += std::to_string(kWeek) + "," + num(kTow0 + k, 3) + "," + std::to_string(1700000000000LL + 1000LL * k);
      if (none) {
        t += ",,,,,,,,,,," + std::to_string(sats) + ",no_solution" + (with_error ? ",\n" : "\n");
        continue;
      }
      double lat = 0, lon = 0;
      offset(tl, to, dn, de, lat, lon);
      t += "," + num(lat, 9) + "," + num(lon, 9) + ",10.0,0,0,0,0,0,0,3.5," + std::to_string(sats) + "," +
           (motion ? "motion_only" : "ok");
      if (with_error) t += "," + num(std::hypot(dn, de), 4);
      t += "\n";
    }
    write(dir / "tracks" / (name + ".csv"), t);
    const double rmse = sigma * 0.9;
    summary += name + "," + num(rmse, 3) + "," + num(rmse * 0.85, 3) + "," + num(rmse * 0.5, 3) + "," +
               num(rmse * 3, 3) + ",0.99,";
    if (name != "FGO" && name != "WLS" && name != "PDR") summary += num(100 * (fgo_rmse - rmse) / fgo_rmse, 2);
    summary += "\n";
  }
  write(dir / "summary.csv", summary);
  if (!optional_parts) return;

  std::string truth = "gps_tow,lat_deg,lon_deg,height_m\n";
  for (int k = 0; k < kEpochs; ++k) {
    double lat = 0, lon = 0;
    truth_at(k, lat, lon);
    truth += num(kTow0 + k, 3) + "," + num(lat, 9) + "," + num(lon, 9) + ",10.0\n";
  }
  write(dir / "truth.csv", truth);

  fs::create_directories(dir / "residuals");
  for (const auto& name : methods) {
    if (name.rfind("FGO", 0) != 0) continue;
    std::string r = "kind,value\n";
    const double spr = name.find("PDR") != std::string::npos ? 6 : 4;
    for (int i = 0; i < 12 * kEpochs; ++i) {
      r += "pseudorange_m," + num(spr * g(rng) + (i % 50 == 0 ? 60 : 0), 3) + "\n";
      r += "doppler_mps," + num(0.3 * g(rng), 4) + "\n";
    }
    write(dir / "residuals" / (name + ".csv"), r);
  }
  write(dir / "residuals" / "WLS.csv", "kind,value\n");  // canyon compare writes empty ones too
  // run.json with text that must not break out of the page.
  write(dir / "run.json",
        "{\"dataset\": \"synthetic-campus\", \"command\": \"canyon compare --out x\", "
        "\"note\": \"</script><script>throw new Error('escaped?')</script> & <b>bold</b>\"}\n");
}

fs::path test_root() {
  fs::path p = fs::temp_directory_path() / ("canyon_report_test_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

// The synthetic directories are removed when the test program ends (the screenshot is kept).
class RemoveTestRoot : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(test_root(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const remove_test_root =
    ::testing::AddGlobalTestEnvironment(new RemoveTestRoot);

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The browser: $CANYON_CHROMIUM, else chromium / chromium-browser / google-chrome on PATH.
std::string find_chromium() {
  if (const char* env = std::getenv("CANYON_CHROMIUM"); env && *env) return env;
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream ss(path);
  std::string d;
  while (std::getline(ss, d, ':')) {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
      fs::path p = fs::path(d) / name;
      std::error_code ec;
      if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
    }
  }
  return {};
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct BrowserRun {
  int exit_code = -1;
  std::string dom;
  std::string stderr_text;
};

/// Runs headless chromium on `html` with every host name unresolvable (so map tiles fail, as they do
/// offline) and a 90 s timeout. `extra` selects --dump-dom or --screenshot=...
BrowserRun run_browser(const std::string& chromium, const fs::path& html, const fs::path& work,
                       const std::string& extra) {
  const fs::path profile = work / "profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  const fs::path out = work / "stdout.txt", err = work / "stderr.txt";
  const std::string cmd = "timeout -k 5 90 " + quote(chromium) +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --disable-default-apps --mute-audio --hide-scrollbars"
                          " --host-resolver-rules=" + quote("MAP * ~NOTFOUND") +
                          " --user-data-dir=" + quote(profile.string()) +
                          " --enable-logging=stderr --v=0 " + extra + " " +
                          quote("file://" + fs::absolute(html).string()) + " > " + quote(out.string()) +
                          " 2> " + quote(err.string());
  BrowserRun r;
  const int rc = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.dom = slurp(out);
  r.stderr_text = slurp(err);
  return r;
}

/// Lines of chromium's log that carry console output of the page ("...:INFO:CONSOLE(12)] ..." or
/// "...:CONSOLE:12] ..."): the page writes nothing to the console, so every such line is a fault
/// (uncaught exceptions appear here as "Uncaught ...").
std::vector<std::string> console_lines(const std::string& log) {
  std::vector<std::string> lines;
  std::stringstream ss(log);
  std::string line;
  while (std::getline(ss, line))
    if (line.find(":CONSOLE") != std::string::npos || line.find("Uncaught") != std::string::npos)
      lines.push_back(line);
  return lines;
}

/// The text between the first occurrence of `from` and the next `to` (or the end).
std::string between(const std::string& s, const std::string& from, const std::string& to) {
  const auto a = s.find(from);
  if (a == std::string::npos) return {};
  const auto b = s.find(to, a + from.size());
  return s.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

/// Value of attribute `name` in one tag's text, or nullopt.
std::optional<std::string> attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto a = tag.find(key);
  if (a == std::string::npos) return std::nullopt;
  const auto b = tag.find('"', a + key.size());
  return tag.substr(a + key.size(), b - a - key.size());
}

/// data-method -> d of every <path> in `html` that has both.
std::vector<std::pair<std::string, std::string>> paths(const std::string& html) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t p = html.find("<path"); p != std::string::npos; p = html.find("<path", p + 1)) {
    const auto e = html.find('>', p);
    const std::string tag = html.substr(p, e - p);
    auto m = attribute(tag, "data-method");
    auto d = attribute(tag, "d");
    if (m && d) out.emplace_back(*m, *d);
  }
  return out;
}

bool has_nonempty_path(const std::vector<std::pair<std::string, std::string>>& ps, const std::string& m) {
  for (const auto& [name, d] : ps)
    if (name == m && d.size() > 10 && d[0] == 'M') return true;
  return false;
}

}  // namespace

TEST(Report, ReadsTheLayoutAndComputesErrorsAgainstTruth) {
  const fs::path dir = test_root() / "full";
  make_result_dir(dir, true, rep::method_names());
  const rep::ReportData d = rep::read_report_data(dir.string());
  ASSERT_EQ(d.tracks.size(), 12u);
  ASSERT_EQ(d.summary.size(), 12u);
  EXPECT_EQ(d.truth.size(), static_cast<std::size_t>(kEpochs));
  EXPECT_EQ(d.residuals.size(), 9u);  // the nine FGO methods
  ASSERT_TRUE(d.run_json.has_value());
  for (std::size_t i = 0; i < d.tracks.size(); ++i) EXPECT_EQ(d.tracks[i].method, rep::method_names()[i]);

  // FGO-CV sits 3 m north and 4 m east of truth (offset built here through ECEF, independent of the
  // library's East-North-Up evaluation); the 1e-9 deg rounding of the CSV is 0.1 mm: 1 mm tolerance.
  const auto& cv = d.tracks[4];
  ASSERT_EQ(cv.method, "FGO-CV");
  EXPECT_EQ(cv.error_source, "truth");
  int with_error = 0;
  for (const auto& e : cv.epochs) {
    if (e.status == rep::EpochStatus::no_solution) {
      EXPECT_TRUE(std::isnan(e.lat_deg));
      EXPECT_TRUE(std::isnan(e.error_h_m));
      continue;
    }
    ++with_error;
    EXPECT_NEAR(e.error_h_m, 5.0, 1e-3);
  }
  EXPECT_EQ(with_error, kEpochs - 1);

  // WLS: error_h_m from the file; its no_solution rows (80..99 and 200) have no position.
  const auto& wls = d.tracks[0];
  EXPECT_EQ(wls.error_source, "file");
  int none = 0;
  for (const auto& e : wls.epochs) none += e.status == rep::EpochStatus::no_solution;
  EXPECT_EQ(none, 21);
  int motion = 0;
  for (const auto& e : d.tracks[6].epochs) motion += e.status == rep::EpochStatus::motion_only;
  EXPECT_EQ(motion, 10);
}

TEST(Report, MissingSummaryOrTracksNameTheFile) {
  const fs::path root = test_root();
  const fs::path dir = root / "broken";
  make_result_dir(dir, false, {"FGO"});
  fs::remove(dir / "summary.csv");
  try {
    rep::write_html_report(dir.string());
    FAIL() << "no error without summary.csv";
  } catch (const canyon::Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "summary.csv").string()), std::string::npos) << e.what();
  }
  make_result_dir(dir, false, {"FGO"});
  fs::remove(dir / "tracks" / "FGO.csv");
  try {
    rep::write_html_report(dir.string());
    FAIL() << "no error without any track";
  } catch (const canyon::Error& e) {
    EXPECT_NE(std::string(e.what()).find("tracks"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FGO-PDR-CV-SMM.csv"), std::string::npos) << e.what();
  }
  // A malformed track names file, line and field.
  make_result_dir(dir, false, {"FGO"});
  write(dir / "tracks" / "FGO.csv",
        "gps_week,gps_tow,lat_deg,lon_deg,num_sats,status\n2300,1.0,22.3,114.1,8,ok\n2300,2.0,22.3,114.1,8,fixed\n");
  try {
    rep::write_html_report(dir.string());
    FAIL() << "no error for status 'fixed'";
  } catch (const canyon::ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "status");
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
}

TEST(Report, OptionalPartsOmittedWithNotes) {
  const fs::path dir = test_root() / "minimal";
  make_result_dir(dir, false, {"FGO", "FGO-PDR-CV-SMM"});
  rep::write_html_report(dir.string());
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("no truth.csv"), std::string::npos);
  EXPECT_NE(html.find("no residuals/"), std::string::npos);
  EXPECT_NE(html.find("(no run.json)"), std::string::npos);
  // FGO-PDR-CV-SMM (index 1) has no error_h_m and there is no truth: noted.
  EXPECT_NE(html.find("FGO-PDR-CV-SMM: no horizontal error"), std::string::npos);
}

TEST(Report, PageIsSelfContainedAndEscapesRunJson) {
  const fs::path dir = test_root() / "full";
  make_result_dir(dir, true, rep::method_names());
  rep::write_html_report(dir.string());
  const std::string html = slurp(dir / "report.html");
  // No external script, style sheet or font: nothing with src= or href= but the page's own anchors.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  // Only two <script> elements of code plus the JSON one; run.json's "</script>" is escaped.
  std::size_t scripts = 0;
  for (auto p = html.find("<script"); p != std::string::npos; p = html.find("<script", p + 1)) ++scripts;
  EXPECT_EQ(scripts, 3u);
  EXPECT_NE(html.find("&lt;/script&gt;&lt;script&gt;throw"), std::string::npos);
  for (const auto& m : rep::method_names())
    EXPECT_NE(html.find("<tr data-method=\"" + m + "\">"), std::string::npos) << m;
}

TEST(Report, LoadsInHeadlessChromiumWithoutErrors) {
  const std::string chromium = find_chromium();
  if (chromium.empty())
    GTEST_SKIP() << "chromium not installed (apt-get install chromium, or set CANYON_CHROMIUM): the "
                    "browser check of report.html is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser";
  make_result_dir(dir, true, rep::method_names());
  rep::write_html_report(dir.string());
  const fs::path html = dir / "report.html";

  const BrowserRun r = run_browser(chromium, html, root, "--dump-dom");
  ASSERT_EQ(r.exit_code, 0) << "chromium failed or timed out (124); stderr:\n" << r.stderr_text;
  ASSERT_FALSE(r.dom.empty()) << r.stderr_text;
  const auto console = console_lines(r.stderr_text);
  for (const auto& l : console) ADD_FAILURE() << "console output of the page: " << l;
  EXPECT_NE(r.dom.find("data-js-errors=\"0\""), std::string::npos) << "the page's script counted errors";
  EXPECT_NE(r.dom.find("data-report-ready=\"1\""), std::string::npos) << "the page's script did not finish";
  EXPECT_EQ(r.dom.find("escaped?')</script>"), std::string::npos) << "run.json broke out of its <pre>";

  // Map: one SVG path per method (and truth) with a non-empty d.
  const std::string map = between(r.dom, "id=\"map\"", "id=\"chart-error\"");
  ASSERT_FALSE(map.empty());
  const auto map_paths = paths(map);
  for (const auto& m : rep::method_names())
    EXPECT_TRUE(has_nonempty_path(map_paths, m)) << "no track on the map for " << m;
  EXPECT_TRUE(has_nonempty_path(map_paths, "truth"));
  // WLS has a gap (epochs 80..99 and 200) and so three pen-down moves.
  for (const auto& [m, d] : map_paths) {
    if (m == "WLS") {
      EXPECT_EQ(std::count(d.begin(), d.end(), 'M'), 3) << d.substr(0, 80);
    }
  }
  // Legend toggles: one per method and truth.
  const std::string legend = between(r.dom, "id=\"legend\"", "</nav>");
  for (const auto& m : rep::method_names())
    EXPECT_NE(legend.find("data-method=\"" + m + "\""), std::string::npos) << m;

  // Charts: every method's error and satellite curve; histograms of the nine FGO methods.
  const auto err_paths = paths(between(r.dom, "id=\"chart-error\"", "id=\"chart-sats\""));
  const auto sat_paths = paths(between(r.dom, "id=\"chart-sats\"", "</svg>"));
  for (const auto& m : rep::method_names()) {
    EXPECT_TRUE(has_nonempty_path(err_paths, m)) << "no error curve for " << m;
    EXPECT_TRUE(has_nonempty_path(sat_paths, m)) << "no satellite curve for " << m;
  }
  for (const char* kind : {"hist-pseudorange_m", "hist-doppler_mps"}) {
    const auto hp = paths(between(r.dom, std::string("id=\"") + kind + "\"", "</svg>"));
    EXPECT_EQ(hp.size(), 9u) << kind;
    for (const auto& [m, d] : hp) EXPECT_EQ(m.rfind("FGO", 0), 0u) << m;
  }
  // Statistics table: a row per method, with its numbers.
  const std::string table = between(r.dom, "id=\"stats\"", "</table>");
  for (const auto& m : rep::method_names())
    EXPECT_NE(table.find("<tr data-method=\"" + m + "\""), std::string::npos) << m;
  // Tiles were refused (no host resolves), the page says so and stays error-free.
  EXPECT_NE(r.dom.find("dataset: synthetic-campus"), std::string::npos);

  // Screenshot to look at, and the page itself, kept next to the test binary.
  fs::copy_file(html, fs::current_path() / "report_example.html", fs::copy_options::overwrite_existing);
  const fs::path shot = fs::current_path() / "report_screenshot.png";
  fs::remove(shot);
  const BrowserRun s =
      run_browser(chromium, html, root, "--window-size=1400,2200 --screenshot=" + quote(shot.string()));
  ASSERT_EQ(s.exit_code, 0) << s.stderr_text;
  for (const auto& l : console_lines(s.stderr_text)) ADD_FAILURE() << "console output of the page: " << l;
  ASSERT_TRUE(fs::exists(shot));
  const std::string png = slurp(shot);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_GT(png.size(), 20000u) << "screenshot suspiciously small (blank page?)";
  std::printf("screenshot: %s\n", shot.string().c_str());
}

TEST(Report, MapTilesArePlacedWhenTheyLoad) {
  // Tiles from a local file (a 1x1 PNG) stand in for a tile server: the page must place one <img>
  // per visible 256-px tile, count the loads, and still log nothing.
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser check is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser-tiles";
  make_result_dir(dir, true, {"FGO", "FGO-PDR-CV-SMM"});
  static const unsigned char kPng[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
      0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x02, 0x00, 0x00, 0x00, 0x90, 0x77, 0x53,
      0xde, 0x00, 0x00, 0x00, 0x0c, 0x49, 0x44, 0x41, 0x54, 0x08, 0xd7, 0x63, 0xf8, 0xcf, 0xc0, 0x00,
      0x00, 0x03, 0x01, 0x01, 0x00, 0x18, 0xdd, 0x8d, 0xb0, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e,
      0x44, 0xae, 0x42, 0x60, 0x82};
  write(root / "tile.png", std::string(reinterpret_cast<const char*>(kPng), sizeof kPng));
  rep::ReportOptions opt;
  opt.tile_url = "file://" + fs::absolute(root / "tile.png").string() + "?{z}/{x}/{y}";
  rep::write_html_report(dir.string(), opt);
  const BrowserRun r = run_browser(chromium, dir / "report.html", root, "--window-size=1400,1000 --dump-dom");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const auto& l : console_lines(r.stderr_text)) ADD_FAILURE() << "console output of the page: " << l;
  EXPECT_NE(r.dom.find("data-js-errors=\"0\""), std::string::npos);
  const std::string tiles = between(r.dom, "id=\"tiles\"", "class=\"mapctl\"");
  std::size_t imgs = 0;
  for (auto p = tiles.find("<img"); p != std::string::npos; p = tiles.find("<img", p + 1)) ++imgs;
  // In a 1400 px window the map is about 1318 x 560 px: at least 6 x 3 tiles of 256 px cover it.
  EXPECT_GE(imgs, 18u) << tiles.substr(0, 400);
  const std::string note = between(r.dom, "id=\"map-note\"", ">");
  EXPECT_EQ(note.find("data-tiles-ok=\"0\""), std::string::npos) << note;
  EXPECT_NE(note.find("data-tiles-failed=\"0\""), std::string::npos) << note;
}

namespace {
/// Three calibration blocks of FGO-PDR-CV-SMM in DIR/pdr_calibration/ (the last without σ).
void write_pdr_calibration(const fs::path& dir) {
  fs::create_directories(dir / "pdr_calibration");
  write(dir / "pdr_calibration" / "FGO-PDR-CV-SMM.csv",
        "gps_week,tow_begin_s,tow_end_s,epochs,stride_scale,stride_scale_sigma,heading_offset_deg,heading_offset_sigma_deg\n"
        "2300,200000.000,200030.000,30,0.91000,0.02000,12.000,4.000\n"
        "2300,200030.000,200060.000,30,0.92500,0.01500,11.000,3.000\n"
        "2300,200060.000,200090.000,30,0.93000,,10.500,\n");
}
}  // namespace

TEST(Report, MinimalPageLoadsInHeadlessChromiumWithoutErrors) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser check is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser-minimal";
  make_result_dir(dir, false, {"PDR", "FGO-PDR-CV-SMM"});
  write_pdr_calibration(dir);
  rep::write_html_report(dir.string());
  const BrowserRun r = run_browser(chromium, dir / "report.html", root, "--dump-dom");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const auto& l : console_lines(r.stderr_text)) ADD_FAILURE() << "console output of the page: " << l;
  EXPECT_NE(r.dom.find("data-js-errors=\"0\""), std::string::npos);
  EXPECT_NE(r.dom.find("data-report-ready=\"1\""), std::string::npos);
  const auto map_paths = paths(between(r.dom, "id=\"map\"", "id=\"chart-error\""));
  EXPECT_TRUE(has_nonempty_path(map_paths, "PDR"));
  EXPECT_TRUE(has_nonempty_path(map_paths, "FGO-PDR-CV-SMM"));
  EXPECT_NE(r.dom.find("id=\"no-residuals\""), std::string::npos);
  EXPECT_NE(r.dom.find("id=\"chart-heading-offset\""), std::string::npos);  // the PDR calibration panel
}

TEST(Report, LegendTogglesAndZoomWork) {
  // A script appended to a copy of the page clicks "none", then FGO's toggle, then zooms the map with
  // the mouse wheel and moves the mouse over the error chart, and writes what is visible into the DOM
  // for this test to read.
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser check is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser-toggle";
  make_result_dir(dir, true, rep::method_names());
  rep::write_html_report(dir.string());
  std::string html = slurp(dir / "report.html");
  const std::string probe = R"JS(<script>
(function(){
  function visibleIn(sel){ var out=[], ps=document.querySelectorAll(sel+' path[data-method]');
    for(var i=0;i<ps.length;i++) if(ps[i].style.display!=='none') out.push(ps[i].getAttribute('data-method'));
    return out.join(','); }
  var bs=document.querySelectorAll('#legend button');
  for(var i=0;i<bs.length;i++) if(bs[i].textContent==='none') bs[i].click();
  document.querySelector('#legend label[data-method="FGO"] input').click();
  var b=document.body;
  b.setAttribute('data-probe-map', visibleIn('#map'));
  b.setAttribute('data-probe-error', visibleIn('#chart-error'));
  b.setAttribute('data-probe-hist', visibleIn('#hist-pseudorange_m'));
  b.setAttribute('data-probe-rows', String(document.querySelectorAll('#stats tbody tr:not(.off)').length));
  var note=document.getElementById('map-note').textContent;
  var m=document.getElementById('map'), r=m.getBoundingClientRect();
  m.dispatchEvent(new WheelEvent('wheel',{deltaY:-100,clientX:r.left+r.width/2,clientY:r.top+r.height/2,bubbles:true,cancelable:true}));
  var z1=+document.getElementById('map-note').textContent.match(/zoom (\d+)/)[1];
  b.setAttribute('data-probe-zoom', String(z1-(+note.match(/zoom (\d+)/)[1])));
  var ov=document.querySelector('#chart-error rect.overlay'), o=ov.getBoundingClientRect();
  ov.dispatchEvent(new MouseEvent('mousemove',{clientX:o.left+o.width/2,clientY:o.top+o.height/2,bubbles:true}));
  b.setAttribute('data-probe-readout', document.querySelector('#chart-error g.readout').textContent);
  b.setAttribute('data-probe-marks', String(document.querySelectorAll('#map circle[data-mark]').length));
})();
</script>
)JS";
  const auto p = html.rfind("</body>");
  ASSERT_NE(p, std::string::npos);
  html.insert(p, probe);
  write(dir / "report.html", html);
  const BrowserRun r = run_browser(chromium, dir / "report.html", root, "--dump-dom");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const auto& l : console_lines(r.stderr_text)) ADD_FAILURE() << "console output of the page: " << l;
  EXPECT_NE(r.dom.find("data-js-errors=\"0\""), std::string::npos);
  EXPECT_NE(r.dom.find("data-probe-map=\"FGO\""), std::string::npos) << between(r.dom, "<body", ">");
  EXPECT_NE(r.dom.find("data-probe-error=\"FGO\""), std::string::npos) << between(r.dom, "<body", ">");
  EXPECT_NE(r.dom.find("data-probe-hist=\"FGO\""), std::string::npos) << between(r.dom, "<body", ">");
  EXPECT_NE(r.dom.find("data-probe-rows=\"1\""), std::string::npos) << between(r.dom, "<body", ">");
  EXPECT_NE(r.dom.find("data-probe-zoom=\"1\""), std::string::npos) << between(r.dom, "<body", ">");
  // Read-out at the middle of the error chart: the epoch near t = 150 s and FGO's error there.
  const std::string readout = between(r.dom, "data-probe-readout=\"", "\" ");
  EXPECT_NE(readout.find("t = 1"), std::string::npos) << readout;
  EXPECT_NE(readout.find("FGO: "), std::string::npos) << readout;
  EXPECT_EQ(readout.find("WLS"), std::string::npos) << readout;  // hidden methods not listed
  // ... and FGO's position at that epoch marked on the map (one dot: only FGO is visible).
  EXPECT_NE(r.dom.find("data-probe-marks=\"1\""), std::string::npos) << between(r.dom, "<body", ">");
}

TEST(Report, BrowserCheckDetectsScriptErrors) {
  // The check above must be able to fail: a page with an uncaught exception is caught by both the
  // console log and the page's own error counter.
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser check is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser-faulty";
  make_result_dir(dir, false, {"FGO"});
  rep::write_html_report(dir.string());
  std::string html = slurp(dir / "report.html");
  const std::string marker = "document.body.setAttribute('data-report-ready','1');";
  const auto p = html.find(marker);
  ASSERT_NE(p, std::string::npos);
  html.insert(p, "null.boom;");
  write(dir / "report.html", html);
  const BrowserRun r = run_browser(chromium, dir / "report.html", root, "--dump-dom");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_FALSE(console_lines(r.stderr_text).empty()) << r.stderr_text;
  EXPECT_NE(r.dom.find("data-js-errors=\"1\""), std::string::npos);
  EXPECT_EQ(r.dom.find("data-report-ready=\"1\""), std::string::npos);
}

TEST(Report, PdrCalibrationPanel) {
  // pdr_calibration/<METHOD>.csv (methods/solution_io.hpp layout) is read and drawn as two static
  // charts with one line per method (the page with it in a browser: MinimalPageLoads...).
  const fs::path root = test_root();
  const fs::path dir = root / "pdr-calibration";
  make_result_dir(dir, false, {"PDR", "FGO-PDR-CV-SMM"});
  write_pdr_calibration(dir);
  const rep::ReportData d = rep::read_report_data(dir.string());
  ASSERT_EQ(d.pdr_calibration.size(), 1u);
  EXPECT_EQ(d.pdr_calibration[0].method, "FGO-PDR-CV-SMM");
  ASSERT_EQ(d.pdr_calibration[0].stride_scale.size(), 3u);
  EXPECT_DOUBLE_EQ(d.pdr_calibration[0].stride_scale[1], 0.925);
  EXPECT_DOUBLE_EQ(d.pdr_calibration[0].tow_mid_s[2], 200075.0);
  EXPECT_TRUE(std::isnan(d.pdr_calibration[0].heading_offset_sigma_deg[2]));
  const std::string page = rep::render_html_report(d);
  for (const char* id : {"id=\"pdr-calibration\"", "id=\"chart-stride-scale\"", "id=\"chart-heading-offset\""})
    EXPECT_NE(page.find(id), std::string::npos) << id;
  const std::string scale_chart = between(page, "id=\"chart-stride-scale\"", "</svg>");
  const std::string line = between(scale_chart, "data-method=\"FGO-PDR-CV-SMM\" points=\"", "\"");
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), 3) << line;  // three blocks
  // Without the directory there is no panel.
  const fs::path plain = root / "pdr-calibration-none";
  make_result_dir(plain, false, {"PDR"});
  EXPECT_EQ(rep::render_html_report(rep::read_report_data(plain.string())).find("id=\"pdr-calibration\""), std::string::npos);
}

namespace {
/// The JSON data embedded in a page (`<script type="application/json" id="report-data">`).
nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const auto a = html.find(open);
  if (a == std::string::npos) return nullptr;
  const auto b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

/// The comma-separated fields of one CSV line (no quoting in the files of the layout).
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) v.push_back(x);
  if (!line.empty() && line.back() == ',') v.emplace_back();
  return v;
}

/// summary.csv's columns by name for each method (read here, apart from the report's reader).
std::map<std::string, std::map<std::string, double>> summary_table(const fs::path& file) {
  std::ifstream f(file);
  std::string line;
  std::getline(f, line);
  const auto head = split_fields(line);
  std::map<std::string, std::map<std::string, double>> t;
  while (std::getline(f, line)) {
    const auto v = split_fields(line);
    for (std::size_t i = 1; i < v.size() && i < head.size(); ++i) {
      if (head[i] == "note" || head[i] == "diff_reference") continue;  // the text columns
      t[v[0]][head[i]] = v[i].empty() ? NAN : std::stod(v[i]);
    }
  }
  return t;
}

/// A track file without its error_h_m column (the report must then compute the errors itself).
void drop_error_column(const fs::path& track) {
  std::ifstream f(track);
  std::string line, out;
  std::size_t col = std::string::npos;
  while (std::getline(f, line)) {
    const auto v = split_fields(line);
    if (col == std::string::npos) col = static_cast<std::size_t>(std::find(v.begin(), v.end(), "error_h_m") - v.begin());
    std::string row;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (i != col) row += (row.empty() ? "" : ",") + v[i];
    out += row + "\n";
  }
  f.close();
  write(track, out);
}

/// RMSE, mean, std and max of the finite errors of one method of the page.
std::map<std::string, double> page_stats(const nlohmann::json& method) {
  double n = 0, sum = 0, sum2 = 0, mx = 0;
  for (const auto& e : method.at("err")) {
    if (e.is_null()) continue;
    const double v = e.get<double>();
    n += 1, sum += v, sum2 += v * v, mx = std::max(mx, v);
  }
  const double mean = sum / n;
  return {{"rmse_m", std::sqrt(sum2 / n)}, {"mean_m", mean}, {"std_m", std::sqrt(std::max(0.0, sum2 / n - mean * mean))},
          {"max_m", mx}, {"epochs", n}};
}

/// Checks every method of the page whose errors came from `source` against summary.csv: the report's
/// error figures are summary.csv's (both rounded to the millimetre, so within 1 mm).
void expect_page_matches_summary(const fs::path& dir, const std::string& source, std::size_t methods) {
  const auto summary = summary_table(dir / "summary.csv");
  const nlohmann::json data = page_data(slurp(dir / "report.html"));
  ASSERT_TRUE(data.is_object());
  ASSERT_EQ(data.at("methods").size(), methods);
  for (const auto& m : data.at("methods")) {
    const std::string name = m.at("name").get<std::string>();
    EXPECT_EQ(m.at("error_source").get<std::string>(), source) << name;
    ASSERT_TRUE(summary.count(name)) << name;
    const auto st = page_stats(m);
    EXPECT_GT(st.at("epochs"), 200) << name;
    for (const char* k : {"rmse_m", "mean_m", "std_m", "max_m"})
      EXPECT_NEAR(st.at(k), summary.at(name).at(k), 1e-3) << name << " " << k << " (" << source << ")";
  }
}
}  // namespace

TEST(Report, ErrorFiguresEqualSummaryOnTheBundledCampusRun) {
  // `canyon compare` on the bundled campus scenario; the page's per-epoch errors, first as written in
  // the tracks (error_h_m) and then recomputed by the report against truth.csv with the column
  // removed, give summary.csv's RMSE, mean, std and max for every method.
  const fs::path root = test_root();
  const fs::path dir = root / "campus-run";
  const std::string data = CANYON_DATA_DIR;
  const std::vector<std::string> methods{"WLS", "FGO", "EKF-PDR", "FGO-CV-SMM", "FGO-PDR-CV-SMM"};
  std::string list;
  for (const auto& m : methods) list += (list.empty() ? "" : ",") + m;
  const std::string cmd = quote(CANYON_TOOL_PATH) + " compare --log " + quote(data + "/sim/campus/gnss_log.txt") +
                          " --nav " + quote(data + "/nagoya-septentrio-static/base.nav") + " --truth " +
                          quote(data + "/sim/campus/truth.csv") + " --methods " + list + " --out " +
                          quote(dir.string()) + " > " + quote((root / "compare.txt").string()) + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(root / "compare.txt");
  expect_page_matches_summary(dir, "file", methods.size());

  for (const auto& m : methods) drop_error_column(dir / "tracks" / (m + ".csv"));
  rep::write_html_report(dir.string());
  expect_page_matches_summary(dir, "truth", methods.size());
}

TEST(Report, TruthGapsAreThoseOfTheLibraryEvaluation) {
  // Truth at 1 Hz with samples missing: an epoch between two truth samples more than
  // methods::kMaxTruthGap_s apart has no error (as in summary.csv), one inside a 1 s gap has one.
  const fs::path dir = test_root() / "truth-gap";
  make_result_dir(dir, true, {"FGO-CV"});  // no error_h_m column: errors against truth
  std::string truth = "gps_tow,lat_deg,lon_deg,height_m\n";
  for (int k = 0; k < kEpochs; ++k) {
    if (k == 50 || k == 100 || k == 101) continue;  // gaps of 2 s around 50, 3 s around 100.5
    double lat = 0, lon = 0;
    truth_at(k, lat, lon);
    truth += num(kTow0 + k, 3) + "," + num(lat, 9) + "," + num(lon, 9) + ",10.0\n";
  }
  write(dir / "truth.csv", truth);
  ASSERT_LT(canyon::methods::kMaxTruthGap_s, 2.0);
  const rep::ReportData d = rep::read_report_data(dir.string());
  ASSERT_EQ(d.tracks.size(), 1u);
  const auto& e = d.tracks[0].epochs;
  EXPECT_TRUE(std::isnan(e[50].error_h_m));
  EXPECT_TRUE(std::isnan(e[100].error_h_m));
  EXPECT_TRUE(std::isnan(e[101].error_h_m));
  EXPECT_NEAR(e[49].error_h_m, 5.0, 1e-3);
  EXPECT_NEAR(e[51].error_h_m, 5.0, 1e-3);
  // A wider gap allowed by the options: the epoch at 50 is interpolated (5 m off the interpolated truth
  // up to the curvature of the walk: none, it is straight there).
  rep::ReportOptions wide;
  wide.truth_max_gap_s = 2.5;
  EXPECT_NEAR(rep::read_report_data(dir.string(), wide).tracks[0].epochs[50].error_h_m, 5.0, 1e-3);
}

TEST(Report, PageEmbedsTheAssetFilesExactly) {
  // The style sheet and the script are the asset files byte for byte (embedded at build time), and
  // no placeholder of the report.html template is left in the page.
  const fs::path dir = test_root() / "assets";
  make_result_dir(dir, true, {"FGO"});
  rep::write_html_report(dir.string());
  const std::string html = slurp(dir / "report.html");
  const fs::path assets = CANYON_REPORT_ASSET_DIR;
  for (const char* f : {"report.css", "report.js", "report_panels.js"}) {
    const std::string text = slurp(assets / f);
    ASSERT_GT(text.size(), 1000u) << f;
    EXPECT_NE(html.find(text), std::string::npos) << f << " is not in the page as it is";
  }
  const std::string tpl = slurp(assets / "report.html");
  EXPECT_EQ(html.substr(0, 100), tpl.substr(0, 100));
  EXPECT_EQ(html.find("{{"), std::string::npos);
}

TEST(Report, TemplatePlaceholdersAreFilledInOnePass) {
  namespace detail = canyon::report::detail;
  // A value that looks like a placeholder is copied, not expanded again.
  EXPECT_EQ(detail::fill_template("a{{x}}b{{y}}c", {{"x", "{{y}}"}, {"y", "Z"}}), "a{{y}}bZc");
  EXPECT_EQ(detail::fill_template("no placeholders", {}), "no placeholders");
  try {
    detail::fill_template("<p>{{missing}}</p>", {{"x", "1"}});
    FAIL() << "no error for a placeholder without a value";
  } catch (const canyon::Error& e) {
    EXPECT_NE(std::string(e.what()).find("{{missing}}"), std::string::npos) << e.what();
  }
  EXPECT_THROW(detail::fill_template("{{open", {}), canyon::Error);
}

TEST(Report, HorizontalErrorOfTheLibraryEvaluation) {
  // methods::horizontal_error_m, which the report and summary.csv share: a position 3 m north and 4 m
  // east of the truth (built here through ECEF, both on the ellipsoid: at height h the same angles would
  // be 5 (1 + h/R) m apart) is 5 m off; a truth point without height is compared at the position's
  // height; no position, no error.
  const double lat0 = 22.30420, lon0 = 114.17950, h0 = 0.0;
  double lat = 0, lon = 0, truth_x[3], pos_x[3];
  offset(lat0, lon0, 3.0, 4.0, lat, lon);
  to_ecef(lat0, lon0, h0, truth_x);
  to_ecef(lat, lon, h0, pos_x);
  canyon::io::TruthPoint truth;
  truth.lat_deg = lat0, truth.lon_deg = lon0, truth.height_m = h0;
  truth.ecef_m = Eigen::Vector3d(truth_x[0], truth_x[1], truth_x[2]);
  const Eigen::Vector3d pos(pos_x[0], pos_x[1], pos_x[2]);
  EXPECT_NEAR(canyon::methods::horizontal_error_m(pos, truth), 5.0, 1e-6);
  canyon::io::TruthPoint flat = truth;  // horizontal-only truth
  flat.height_m = NAN;
  flat.ecef_m.setConstant(NAN);
  EXPECT_NEAR(canyon::methods::horizontal_error_m(pos, flat), 5.0, 1e-6);
  // 40 m above the truth: no horizontal error beyond the curvature of the vertical (micrometres).
  double up_x[3];
  to_ecef(lat0, lon0, h0 + 40.0, up_x);
  EXPECT_NEAR(canyon::methods::horizontal_error_m(Eigen::Vector3d(up_x[0], up_x[1], up_x[2]), truth), 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(canyon::methods::horizontal_error_m(Eigen::Vector3d::Constant(NAN), truth)));
}

namespace {
/// satellites.csv of the synthetic run: 6 satellites over the 300 epochs, G07 and C23 NLOS in the
/// second half (the others line of sight); residuals of FGO and FGO-CV-SMM with gps_tow and sat.
void write_satellites_and_residuals(const fs::path& dir, bool doppler) {
  const std::vector<std::string> sats{"G05", "G07", "E11", "C23", "R02", "J01"};
  std::string s = "gps_week,gps_tow,sat,elevation_deg,azimuth_deg,cn0_dbhz,used,nlos\n";
  for (int k = 0; k < kEpochs; ++k)
    for (std::size_t i = 0; i < sats.size(); ++i) {
      const bool nlos = k >= kEpochs / 2 && (sats[i] == "G07" || sats[i] == "C23");
      s += std::to_string(kWeek) + "," + num(kTow0 + k, 3) + "," + sats[i] + "," + num(20 + 10.0 * static_cast<double>(i) + 0.02 * k, 2) +
           "," + num(std::fmod(60.0 * static_cast<double>(i) + 0.1 * k, 360.0), 2) + "," + num(nlos ? 24 : 40, 2) + "," +
           (nlos ? "0" : "1") + "," + (nlos ? "1" : "0") + "\n";
    }
  write(dir / "satellites.csv", s);
  fs::create_directories(dir / "residuals");
  for (const char* m : {"FGO", "FGO-CV-SMM"}) {
    std::string r = "kind,value,gps_tow,sat\n";
    for (int k = 0; k < kEpochs; ++k)
      for (const auto& sat : sats) r += "pseudorange_m," + num(std::sin(k * 0.1) * 3, 3) + "," + num(kTow0 + k, 3) + "," + sat + "\n";
    if (doppler)
      for (int k = 0; k < kEpochs; ++k)
        for (const auto& sat : sats) r += "doppler_mps," + num(std::cos(k * 0.1) * 0.2, 4) + "," + num(kTow0 + k, 3) + "," + sat + "\n";
    write(dir / "residuals" / (std::string(m) + ".csv"), r);
  }
}

/// --dump-dom of `html`, expecting a clean load: exit 0, no console line, no script error, ready.
BrowserRun load_page(const std::string& chromium, const fs::path& html, const fs::path& work) {
  BrowserRun r = run_browser(chromium, html, work, "--dump-dom");
  EXPECT_EQ(r.exit_code, 0) << "chromium failed or timed out (124); stderr:\n" << r.stderr_text;
  for (const auto& l : console_lines(r.stderr_text)) ADD_FAILURE() << "console output of the page: " << l;
  EXPECT_NE(r.dom.find("data-js-errors=\"0\""), std::string::npos) << "the page's script counted errors";
  EXPECT_NE(r.dom.find("data-report-ready=\"1\""), std::string::npos) << "the page's script did not finish";
  return r;
}

/// The DOM without its <script> elements (whose source text may contain any word).
std::string page_text(const std::string& dom) {
  std::string out;
  std::size_t p = 0;
  for (auto a = dom.find("<script", p); a != std::string::npos; a = dom.find("<script", p)) {
    out += dom.substr(p, a - p);
    const auto b = dom.find("</script>", a);
    if (b == std::string::npos) return out;
    p = b + 9;
  }
  return out + dom.substr(p);
}

/// Elements `<tag` (e.g. "<path data-method") between `from` and the next `</svg>` of the DOM.
std::size_t count_in_svg(const std::string& dom, const std::string& id, const std::string& tag) {
  const std::string svg = between(dom, "id=\"" + id + "\"", "</svg>");
  std::size_t n = 0;
  for (auto p = svg.find(tag); p != std::string::npos; p = svg.find(tag, p + 1)) ++n;
  return n;
}

/// A run directory without truth, as `canyon compare` writes it: tracks without error columns and
/// summary.csv with blank error columns, the no-truth columns and a method that did not run.
void make_no_truth_dir(const fs::path& dir) {
  make_result_dir(dir, false, {"WLS", "FGO", "FGO-CV-SMM"});
  for (const char* m : {"WLS", "FGO", "FGO-CV-SMM"}) drop_error_column(dir / "tracks" / (std::string(m) + ".csv"));
  write(dir / "summary.csv",
        "method,rmse_m,mean_m,std_m,max_m,availability,improvement_rmse_pct,epochs_suspect,epochs,frac_ok,frac_no_solution,"
        "pr_rms_m,diff_reference,diff_rms_m,diff_p95_m,note\n"
        "WLS,,,,,,,0,300,0.930,0.070,5.1,FGO-CV-SMM,9.5,20.1,\n"
        "PDR,,,,,,,,,,,,,,,not run: no IMU data\n"
        "FGO,,,,,,,0,300,0.997,0.003,4.2,FGO-CV-SMM,7.5,15.2,\n"
        "FGO-CV-SMM,,,,,,,0,300,0.997,0.003,4.0,,,,\n");
  write_satellites_and_residuals(dir, false);
}
}  // namespace

TEST(Report, ReadsSatellitesPerSatelliteResidualsAndEnuErrors) {
  const fs::path dir = test_root() / "satellites";
  make_result_dir(dir, true, rep::method_names());
  write_satellites_and_residuals(dir, true);
  const rep::ReportData d = rep::read_report_data(dir.string());
  ASSERT_EQ(d.satellites.size(), 6u * kEpochs);
  EXPECT_EQ(d.satellites[1].sat, "G07");
  EXPECT_EQ(d.satellites[1].nlos, 0);
  EXPECT_EQ(d.satellites[6 * (kEpochs - 1) + 1].nlos, 1);
  EXPECT_FALSE(d.satellites[6 * (kEpochs - 1) + 1].used);
  EXPECT_FALSE(d.relative_times);
  std::size_t with_sat = 0;
  for (const auto& r : d.residuals) with_sat += r.per_satellite.size();
  EXPECT_EQ(with_sat, 2u * 2u * 6u * kEpochs);  // FGO and FGO-CV-SMM, both kinds
  // FGO-CV: 3 m north and 4 m east of truth at the same height (built through ECEF above).
  const auto& cv = d.tracks[4];
  ASSERT_EQ(cv.method, "FGO-CV");
  EXPECT_NEAR(cv.epochs[10].error_e_m, 4.0, 1e-3);
  EXPECT_NEAR(cv.epochs[10].error_n_m, 3.0, 1e-3);
  EXPECT_NEAR(cv.epochs[10].error_up_m, 0.0, 1e-2);
  EXPECT_DOUBLE_EQ(cv.epochs[10].sigma_h_m, 3.5);
  // P50 / P95 / GSDC score from the track's errors when summary.csv has none: FGO-CV is 5 m throughout.
  const auto row = std::find_if(d.summary.begin(), d.summary.end(), [](const rep::SummaryRow& r) { return r.method == "FGO-CV"; });
  ASSERT_NE(row, d.summary.end());
  EXPECT_NEAR(row->p50_m, 5.0, 1e-3);
  EXPECT_NEAR(row->p95_m, 5.0, 1e-3);
  EXPECT_NEAR(row->gsdc_score_m, 5.0, 1e-3);
}

TEST(Report, NewPanelsRenderInHeadlessChromium) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser check is skipped";
  const fs::path root = test_root();
  const fs::path dir = root / "browser-panels";
  make_result_dir(dir, true, rep::method_names());
  write_satellites_and_residuals(dir, true);
  rep::write_html_report(dir.string());
  const BrowserRun r = load_page(chromium, dir / "report.html", root);
  // one CDF curve per method; east/north/up curves; the consistency dots and the 1:1 line
  EXPECT_EQ(count_in_svg(r.dom, "chart-cdf", "<path data-method"), 12u);
  for (const char* id : {"chart-err-e", "chart-err-n", "chart-err-u"}) EXPECT_EQ(count_in_svg(r.dom, id, "<path data-method"), 12u) << id;
  EXPECT_EQ(count_in_svg(r.dom, "chart-consistency", "class=\"one-to-one\""), 1u);
  EXPECT_GT(count_in_svg(r.dom, "chart-consistency", "<circle"), 1000u);  // ~300 dots a method, 12 methods
  // sky plot and C/N0: each satellite drawn; G07 and C23 change LOS -> NLOS: two runs each, in both colours
  EXPECT_EQ(count_in_svg(r.dom, "chart-sky", "<path data-sat"), 8u);
  EXPECT_EQ(count_in_svg(r.dom, "chart-cn0", "<path data-sat"), 8u);
  EXPECT_GE(count_in_svg(r.dom, "chart-sky", "#d7301f"), 2u);  // NLOS red
  // residuals per satellite of the selected method (FGO-CV-SMM preselected): one curve per satellite
  EXPECT_EQ(count_in_svg(r.dom, "chart-satres", "<path data-sat"), 6u);
  EXPECT_NE(r.dom.find("FGO-CV-SMM, 6 satellites"), std::string::npos);
  // the table has the P50 / P95 / GSDC columns; both residual kinds are drawn; no "undefined" anywhere
  EXPECT_NE(r.dom.find("GSDC score [m]"), std::string::npos);
  EXPECT_NE(r.dom.find("id=\"hist-doppler_mps\""), std::string::npos);
  EXPECT_EQ(page_text(r.dom).find("undefined"), std::string::npos);
  EXPECT_EQ(page_text(r.dom).find("NaN"), std::string::npos);
  // no tile loaded (offline): the attribution is hidden
  EXPECT_NE(r.dom.find("id=\"attrib\" hidden"), std::string::npos);
  // the method selector redraws: choosing FGO and Doppler
  std::string html = slurp(dir / "report.html");
  html.insert(html.rfind("</body>"), "<script>(function(){var m=document.getElementById('satres-method');m.value='FGO';"
                                     "var k=document.getElementById('satres-kind');k.value='dop';k.dispatchEvent(new Event('change'));"
                                     "document.body.setAttribute('data-probe',document.getElementById('satres-cap').textContent);})();"
                                     "</script>\n");
  write(dir / "probe.html", html);
  const BrowserRun p = load_page(chromium, dir / "probe.html", root);
  EXPECT_NE(p.dom.find("data-probe=\"FGO, 6 satellites"), std::string::npos) << between(p.dom, "<body", ">");
  EXPECT_NE(between(p.dom, "id=\"chart-satres\"", "</svg>").find("Doppler residual"), std::string::npos);
}

TEST(Report, NoTruthDirectoryRendersWithNotes) {
  const std::string chromium = find_chromium();
  const fs::path root = test_root();
  const fs::path dir = root / "no-truth";
  make_no_truth_dir(dir);
  const rep::ReportData d = rep::read_report_data(dir.string());
  ASSERT_EQ(d.summary.size(), 4u);
  EXPECT_EQ(d.summary[1].note, "not run: no IMU data");
  EXPECT_EQ(d.summary[0].diff_reference, "FGO-CV-SMM");
  EXPECT_DOUBLE_EQ(d.summary[0].column("diff_rms_m"), 9.5);
  EXPECT_TRUE(std::isnan(d.summary[0].column("no_such_column")));
  rep::write_html_report(dir.string());
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("id=\"no-truth-note\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"chart-error\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"chart-cdf\""), std::string::npos);
  EXPECT_NE(html.find("id=\"chart-diff\""), std::string::npos);
  EXPECT_NE(html.find("<li data-method=\"PDR\">PDR: not run: no IMU data</li>"), std::string::npos);
  EXPECT_EQ(html.find("<tr data-method=\"PDR\""), std::string::npos);  // listed once, not as a row of "–"
  EXPECT_NE(html.find("id=\"run-stats\""), std::string::npos);
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser part is skipped";
  const BrowserRun r = load_page(chromium, dir / "report.html", root);
  // distances from FGO-CV-SMM: a curve for WLS and FGO (the reference itself has none)
  const auto diff = paths(between(r.dom, "id=\"chart-diff\"", "</svg>"));
  EXPECT_TRUE(has_nonempty_path(diff, "WLS"));
  EXPECT_TRUE(has_nonempty_path(diff, "FGO"));
  EXPECT_FALSE(has_nonempty_path(diff, "FGO-CV-SMM"));
  EXPECT_EQ(count_in_svg(r.dom, "chart-sky", "<path data-sat"), 8u);
  EXPECT_EQ(page_text(r.dom).find("undefined"), std::string::npos);
}

TEST(Report, RelativeTimesAndNoDopplerAsForSmartLoc) {
  // smartLoc's times are relative (GPS week 0) and its runs have no Doppler: the header says the times
  // are relative, there is no Doppler histogram (and no "undefined" range above an empty chart).
  const fs::path root = test_root();
  const fs::path dir = root / "relative";
  make_no_truth_dir(dir);
  for (const char* m : {"WLS", "FGO", "FGO-CV-SMM"}) {
    const fs::path p = dir / "tracks" / (std::string(m) + ".csv");
    std::string t = slurp(p), out;
    std::stringstream ss(t);
    std::string line;
    std::getline(ss, line);
    out = line + "\n";
    while (std::getline(ss, line)) out += "0" + line.substr(line.find(',')) + "\n";  // week 0
    write(p, out);
  }
  rep::write_html_report(dir.string());
  const std::string html = slurp(dir / "report.html");
  EXPECT_NE(html.find("id=\"relative-times\""), std::string::npos);
  EXPECT_EQ(html.find("GPS week 0"), std::string::npos);
  EXPECT_EQ(html.find("id=\"hist-doppler_mps\""), std::string::npos);
  EXPECT_NE(html.find("id=\"no-doppler\""), std::string::npos);
  // the synthetic WLS keeps one satellite fewer: the caption must not call the curves identical
  EXPECT_NE(html.find("the methods differ in how many measurements they kept"), std::string::npos);
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the browser part is skipped";
  const BrowserRun r = load_page(chromium, dir / "report.html", root);
  EXPECT_EQ(page_text(r.dom).find("undefined"), std::string::npos);
  EXPECT_EQ(count_in_svg(r.dom, "hist-pseudorange_m", "<path data-method"), 2u);
}

TEST(Report, SatellitesCaptionSaysWhenCurvesCoincide) {
  const fs::path dir = test_root() / "same-sats";
  make_result_dir(dir, false, {"FGO", "FGO-CV"});  // the same num_sats for both
  const std::string html = rep::render_html_report(rep::read_report_data(dir.string()));
  EXPECT_NE(html.find("every method used the same number at every epoch"), std::string::npos);
}
