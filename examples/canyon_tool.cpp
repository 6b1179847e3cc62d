// SPDX-License-Identifier: MIT
// The canyon command-line tool:
//   canyon run --method NAME (--log ANDROID_LOG | --obs RINEX_OBS) [--nav FILE]... [--imu FILE] [--config FILE]
//              [--set key=value]... --out FILE [--format csv|pos|kml|geojson|gpx|nmea]
//   canyon run/compare --smartloc SMARTLOC_INPUT.txt ...   (corrected pseudoranges with satellite positions; no --nav)
//   canyon run/compare --gsdc device_gnss.csv --nav FILE ...   (GSDC 2022/2023; device_imu.csv and
//              ground_truth.csv of its folder used as --imu and --truth unless given)
//   canyon compare [inputs as above] [--truth FILE] --out DIR [--methods A,B,...]
//   run and compare: [--time-start T] [--time-end T]   (WEEK:TOW, TOW or ISO UTC 2021-04-28T19:00:00Z)
//   Every input may be gzip or xz compressed (recognised by content, whatever its name).
//   canyon simulate --preset campus|dense-urban|open-sky --nav FILE --out DIR [--seed N] [--duration S]
//   canyon simulate --replay-imu IMU_FILE --trajectory POS_OR_TRUTH --preset P --nav FILE --out DIR
//                   [--imu-offset S] [--rotate-deg D] [--seed N]   (a real IMU, GNSS simulated along its trajectory)
//   canyon pdr (--imu FILE | --log ANDROID_LOG) --out steps.csv [--k K] [--calibrate-distance M]
//   canyon report DIR
//   canyon --version
// Every output is checked before any input is read (io/output_file.hpp): never an input, never twice
// the same file, never a directory; written complete or not at all.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <initializer_list>
#include <numeric>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/io/truth.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/method_config_json.hpp>
#include <canyon/methods/prepare.hpp>
#include <canyon/methods/solution_io.hpp>
#include <canyon/methods/streaming_result.hpp>
#include <canyon/sim/replay.hpp>
#include <canyon/sim/simulator.hpp>
#include "pipeline/compiled_pipeline.hpp"
#include "report/report.hpp"
#include "tool_compare.hpp"
#include "tool_inputs.hpp"
#include "tool_time_window.hpp"

using namespace canyon;
namespace fs = std::filesystem;

namespace {

/// Progress on stderr when it is a terminal; quiet otherwise (logs, CI).
struct Progress {
  bool tty = isatty(2) != 0;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  void say(const std::string& what) const {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (tty) std::fprintf(stderr, "\r\033[K[%6.2f s] %s", s, what.c_str());
  }
  void done() const {
    if (tty) std::fprintf(stderr, "\r\033[K");
  }
};

struct Inputs {
  std::string log, obs, imu, config, truth, smartloc, gsdc;
  std::vector<std::string> nav, set;
  std::string time_start, time_end;  ///< --time-start / --time-end as given (empty: open)

  /// Every input file with the option that named it (for the output checks).
  std::vector<io::NamedPath> named() const {
    std::vector<io::NamedPath> v{{"--log", log}, {"--obs", obs}, {"--smartloc", smartloc}, {"--imu", imu},
                                 {"--config", config}, {"--truth", truth}, {"--gsdc", gsdc}};
    for (const auto& n : nav) v.push_back({"--nav", n});
    return v;
  }
};

void add_input_options(CLI::App* app, Inputs& in) {
  auto* g = app->add_option_group("input");
  auto* log = g->add_option("--log", in.log, "Android GnssLogger text log (Raw, and Accel/Mag for PDR)")->check(CLI::ExistingFile);
  auto* obs = g->add_option("--obs", in.obs, "RINEX 2.11 / 3.0x observation file")->check(CLI::ExistingFile);
  log->excludes(obs);
  g->add_option("--smartloc", in.smartloc,
                "smartLoc *_Input.txt (TU Chemnitz; pseudoranges already corrected, with satellite positions; no --nav)")
      ->check(CLI::ExistingFile);
  g->add_option("--gsdc", in.gsdc,
                "GSDC 2022/2023 device_gnss.csv (with --nav); device_imu.csv and ground_truth.csv of its folder are "
                "taken as --imu and --truth when those are not given")
      ->check(CLI::ExistingFile);
  g->require_option(1);
  app->add_option("--time-start", in.time_start,
                  "drop epochs before this GPS time: WEEK:TOW, TOW seconds (the log's first week) or ISO UTC "
                  "2021-04-28T19:00:00Z (as rnx2rtkp -ts)");
  app->add_option("--time-end", in.time_end, "drop epochs after this time (forms as --time-start)");
  app->add_option("--nav", in.nav, "RINEX navigation file (repeatable; merged; required with --log, --obs or --gsdc)")
      ->check(CLI::ExistingFile);
  app->add_option("--imu", in.imu, "IMU file: GSDC device_imu.csv or canyon plain CSV (t_s,ax,ay,az[,mx,my,mz])")
      ->check(CLI::ExistingFile);
  app->add_option("--config", in.config, "JSON object of configuration keys (see docs/methods.md)")->check(CLI::ExistingFile);
  app->add_option("--set", in.set, "override one configuration key: key=value (repeatable)");
}

methods::MethodConfig load_config(const Inputs& in) {
  methods::MethodConfig cfg;
  std::vector<std::pair<std::string, std::string>> file, sets;
  if (!in.config.empty()) file = methods::read_config_json(tool::read_input_text(in.config), in.config);
  for (const auto& kv : in.set) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set " + kv + ": expected key=value");
    sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  // `profile` resets every key, so it goes first: --set's over the file's; then the file's keys, then --set's
  const auto set_from = [&](const std::pair<std::string, std::string>& kv, bool from_file) {
    try {
      cfg.set(kv.first, kv.second);
    } catch (const Error& e) {
      if (!from_file) throw;
      throw Error(in.config + ": " + e.what());
    }
  };
  const auto is_profile = [](const auto& kv) { return kv.first == "profile"; };
  if (auto it = std::find_if(sets.rbegin(), sets.rend(), is_profile); it != sets.rend()) set_from(*it, false);
  else if (auto jt = std::find_if(file.rbegin(), file.rend(), is_profile); jt != file.rend()) set_from(*jt, true);
  for (const auto& kv : file)
    if (!is_profile(kv)) set_from(kv, true);
  for (const auto& kv : sets)
    if (!is_profile(kv)) set_from(kv, false);
  cfg.validate();  // relations between keys (a height band whose minimum is not below its maximum)
  return cfg;
}

struct Loaded {
  methods::MethodInput input;
  std::string description;
  std::size_t epochs = 0;
  double read_s = 0, preprocess_s = 0;  ///< reading files; SPP + PDR preparation
};
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Prints "canyon: KIND: MESSAGE" on stderr, the message's own leading "canyon: " dropped (library
/// messages carry it) and its control characters escaped (a NUL or newline quoted from a file).
void print_message(const char* kind, const std::string& message) {
  std::string_view m = message;
  while (m.substr(0, 8) == "canyon: ") m.remove_prefix(8);
  std::fprintf(stderr, "canyon: %s: %s\n", kind, printable(m).c_str());
}

/// Input problems canyon worked around: always printed (stderr), so that nothing is lost silently.
void warn(const std::string& what) { print_message("warning", what); }

/// The readers' counts of values that were not finite numbers (io/read_report.hpp), one warning per file.
void warn_non_finite(const std::string& file,
                     std::initializer_list<std::pair<const io::NonFiniteCount*, const char*>> counts) {
  std::string s;
  for (const auto& [count, label] : counts) count->append_to(s, label);
  if (!s.empty()) warn(file + ": values that are not finite numbers, not used" + s);
}
/// A file that ends inside its last record: every complete one was kept, the cut one is named.
void warn_truncation(const std::optional<io::Truncation>& t) {
  if (t) warn(t->message);
}

/// The integrity checks' verdict on a method's rows (methods/integrity.hpp), once per track.
void warn_suspect(const std::string& label, const methods::IntegrityCounts& c) {
  if (const std::string s = methods::integrity_summary(c); !s.empty())
    warn(label + ": " + s + "; status 'suspect' in the output (docs/methods.md, integrity_* keys)");
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// smartLoc input (io/smartloc.hpp): the prepared epochs straight from the file; no IMU in the data set.
Loaded load_smartloc(const Inputs& in, const methods::MethodConfig& cfg, bool need_imu, const Progress& prog) {
  if (!in.nav.empty()) throw Error("--smartloc: the file's pseudoranges are already corrected; give no --nav");
  if (!in.imu.empty()) throw Error("--smartloc with --imu: the smartLoc epochs carry no time base an IMU file could share");
  if (need_imu) throw Error("this method needs IMU data: the smartLoc data set has vehicle odometry but no IMU");
  if (!in.time_start.empty() || !in.time_end.empty())
    throw Error("--time-start/--time-end: not available with --smartloc (give them with --log, --obs or --gsdc)");
  Loaded L;
  const auto t_read = std::chrono::steady_clock::now();
  prog.say("reading smartLoc measurements");
  const io::SmartLocInput s = tool::read_smartloc(in.smartloc);
  warn_truncation(s.report.truncation);
  warn_non_finite(in.smartloc, {{&s.report.non_finite_pseudorange, "pseudoranges"},
                                {&s.report.non_finite_elevation, "elevations"},
                                {&s.report.non_finite_cn0, "C/N0"}});
  if (s.report.skipped_non_finite_records)
    warn(in.smartloc + ": " + std::to_string(s.report.skipped_non_finite_records) +
         " pseudorange3 record(s) with such values not used (their epochs kept)");
  if (s.epochs.empty()) throw Error(in.smartloc + ": no pseudorange3 records (empty time range)");
  L.read_s = since(t_read);
  const auto t_prep = std::chrono::steady_clock::now();
  prog.say("single-point positioning");
  L.input.epochs = io::prepare_smartloc_epochs(s, methods::spp_settings(cfg, {}));
  L.epochs = L.input.epochs.size();
  L.preprocess_s = since(t_prep);
  L.description = in.smartloc;
  return L;
}

/// --time-start / --time-end: removes the epochs of `log` outside the window and says how many on stdout.
void apply_time_window(const Inputs& in, const std::string& obs_file, gnss::ObservationLog& log) {
  if (in.time_start.empty() && in.time_end.empty()) return;
  const int week = log.epochs.front().time.week();
  std::optional<gnss::GpsTime> start, end;
  if (!in.time_start.empty()) start = tool::parse_time_bound("--time-start", in.time_start, week);
  if (!in.time_end.empty()) end = tool::parse_time_bound("--time-end", in.time_end, week);
  if (start && end && *end < *start)
    throw Error("--time-end " + in.time_end + " is before --time-start " + in.time_start);
  const std::string span = log.epochs.front().time.to_string(gnss::TimeScale::GPST, 1) + " to " +
                           log.epochs.back().time.to_string(gnss::TimeScale::GPST, 1);
  const std::size_t total = log.size();
  const std::size_t removed = tool::keep_epochs_in_window(log, start, end);
  const std::string window = (start ? start->to_string(gnss::TimeScale::GPST, 1) : std::string("start")) + " to " +
                             (end ? end->to_string(gnss::TimeScale::GPST, 1) : std::string("end"));
  if (log.empty())
    throw Error(obs_file + ": no epoch inside the time window " + window + " (the log spans " + span + ")");
  std::printf("time window %s: %zu of the %zu epochs of %s removed, %zu kept\n", window.c_str(), removed, total,
              obs_file.c_str(), log.size());
}

/// The observations of a GSDC device_gnss.csv (pseudoranges from the raw fields, as for a GnssLogger log).
gnss::ObservationLog read_gsdc_log(const std::string& path) {
  io::CsvReader csv = tool::open_input_csv(path);
  io::AndroidLogOptions opt;
  opt.skip_malformed_rows = true;
  io::GsdcDeviceGnss g = io::read_gsdc_device_gnss(csv, opt);
  if (g.pseudoranges_from_google)
    warn(path + ": " + std::to_string(g.pseudoranges_from_google) +
         " pseudorange(s) taken from RawPseudorangeMeters (FullBiasNanos not an exact integer)");
  return std::move(g.log);
}

/// Warns when satellites of the observations never had an ephemeris in the navigation data: per
/// system "n of m", and the remedy when a whole system is missing (its measurements are unused).
void warn_ephemeris_coverage(const methods::MethodInput& input, const std::string& nav_files, const std::string& obs_file) {
  std::string list;
  std::vector<std::string> missing;  // systems without any ephemeris
  for (const methods::SystemCoverage& c : methods::ephemeris_coverage(input)) {
    if (c.satellites_no_ephemeris == 0) continue;
    list += (list.empty() ? "" : ", ") + std::to_string(c.satellites_no_ephemeris) + " of " + std::to_string(c.satellites) +
            " " + gnss::system_name(c.system);
    if (c.satellites_no_ephemeris == c.satellites) missing.push_back(gnss::system_name(c.system));
  }
  if (list.empty()) return;
  std::string msg = nav_files + " have no ephemeris for " + list + " satellites of " + obs_file + ": their measurements are unused";
  if (!missing.empty()) {
    std::string names = missing.front();
    for (std::size_t k = 1; k < missing.size(); ++k) names += (k + 1 == missing.size() ? " or " : ", ") + missing[k];
    msg += "; no " + names + " ephemeris at all: a mixed-constellation navigation file (RINEX 3 '..._MN.rnx', e.g. "
           "IGS BRDC00WRD_S_YYYYDDD0000_01D_MN.rnx) covers every system";
  }
  warn(msg);
}

Loaded load_inputs(const Inputs& in, const methods::MethodConfig& cfg, bool need_imu, const Progress& prog) {
  if (!in.smartloc.empty()) return load_smartloc(in, cfg, need_imu, prog);
  if (in.nav.empty()) throw Error("--nav is required with --log, --obs and --gsdc (RINEX navigation file)");
  Loaded L;
  const auto t_read = std::chrono::steady_clock::now();
  prog.say("reading navigation data");
  io::RinexNavData nav;
  for (std::size_t i = 0; i < in.nav.size(); ++i) {
    io::RinexNavData n = tool::read_nav(in.nav[i]);
    warn_truncation(n.truncation);
    if (i == 0) nav = std::move(n);
    else nav.merge(n);
  }
  prog.say("reading observations");
  gnss::ObservationLog log;
  pdr::ImuLog imu;
  bool have_imu = false;
  if (!in.log.empty()) {
    io::AndroidLogOptions opt;
    opt.skip_malformed_rows = true;
    io::AndroidLog a = tool::read_android_log(in.log, opt);
    if (!a.malformed_rows.empty())
      warn(in.log + ": " + std::to_string(a.malformed_rows.size()) + " malformed row(s) skipped; first: " +
           a.malformed_rows.front().what() +
           (a.malformed_rows.size() > 1 ? std::string("; last: ") + a.malformed_rows.back().what() : std::string()));
    const io::AndroidRawReport& rr = a.raw_report;
    if (rr.epochs_without_clock_timed)
      warn(in.log + ": " + std::to_string(rr.epochs_without_clock_timed) +
           " Raw epoch(s) without FullBiasNanos kept without measurements (timed from the nearest epoch of the same "
           "clock; no pseudorange without the epoch's own bias): status in the output");
    if (rr.epochs_without_clock_dropped)
      warn(in.log + ": " + std::to_string(rr.epochs_without_clock_dropped) +
           " Raw epoch(s) without FullBiasNanos dropped: no epoch of their clock (HardwareClockDiscontinuityCount) has one "
           "to time them by");
    const auto rejected = [&](io::AndroidReject why) { return rr.total[static_cast<std::size_t>(why)]; };
    if (const std::size_t bad = rejected(io::AndroidReject::kImplausibleRange))
      warn(in.log + ": " + std::to_string(bad) + " pseudorange(s) outside the plausible range rejected");
    if (const std::size_t bad = rejected(io::AndroidReject::kNoCn0))
      warn(in.log + ": " + std::to_string(bad) + " measurement(s) without a finite Cn0DbHz: no pseudorange formed");
    if (const std::size_t c = rejected(io::AndroidReject::kUnknownConstellation), v = rejected(io::AndroidReject::kUnknownSatellite);
        c + v)
      warn(in.log + ": " + std::to_string(c) + " Raw row(s) of an unknown ConstellationType and " + std::to_string(v) +
           " of an invalid Svid not used");
    log = std::move(a.log);
    if (!a.imu_uncalibrated.accel_mps2.t_s.empty()) {
      imu = std::move(a.imu_uncalibrated);
      have_imu = true;
    } else if (!a.imu.accel_mps2.t_s.empty()) {
      imu = std::move(a.imu);
      have_imu = true;
    }
    L.description = in.log;
  } else if (!in.gsdc.empty()) {
    log = read_gsdc_log(in.gsdc);
    L.description = in.gsdc;
  } else {
    io::RinexObsFile r = tool::read_obs(in.obs);
    warn_truncation(r.counts.truncation);
    warn_non_finite(in.obs, {{&r.counts.non_finite_pseudorange, "pseudoranges"},
                             {&r.counts.non_finite_phase, "carrier phases"},
                             {&r.counts.non_finite_doppler, "Dopplers"},
                             {&r.counts.non_finite_cn0, "signal strengths"}});
    log = std::move(r.log);
    L.description = in.obs;
  }
  const std::string obs_file = !in.log.empty() ? in.log : !in.gsdc.empty() ? in.gsdc : in.obs;
  if (log.size() == 0) throw Error(obs_file + ": no observation epochs (empty time range)");
  const io::EpochOrderReport order = io::sort_and_merge_epochs(log);
  if (order.changed()) warn(obs_file + ": " + io::summary(order));
  apply_time_window(in, obs_file, log);
  if (!in.imu.empty()) {
    io::CsvReader csv = tool::open_input_csv(in.imu);
    imu = csv.has_column("MessageType") ? io::read_gsdc_device_imu(csv).log : io::read_plain_imu_csv(csv).log;
    have_imu = !imu.accel_mps2.t_s.empty();
    if (!have_imu) throw Error(in.imu + ": no accelerometer samples");
  }
  if (need_imu && !have_imu)
    throw Error("this method needs IMU data: give --imu FILE or a GnssLogger log with Accel/UncalAccel records");
  L.read_s = since(t_read);
  const auto t_prep = std::chrono::steady_clock::now();
  prog.say("single-point positioning");
  const gnss::SppSettings spp = methods::spp_settings(cfg, nav.header.gps_iono);
  std::optional<pdr::PdrResult> pdr_result;
  if (have_imu) {
    prog.say("pedestrian dead reckoning");
    pdr_result = compiled::run_pdr(methods::pdr_pipeline_settings(cfg), imu);
    const std::string imu_file = in.imu.empty() ? in.log : in.imu;
    const pdr::ImuPlausibility& plaus = pdr_result->report.plausibility;
    if (need_imu) pdr::require_usable(plaus, imu_file);
    if (const std::string s = pdr::imu_summary(plaus); !s.empty()) warn(imu_file + ": " + s);
    if (!plaus.usable) {  // a refused series has an empty track: no PDR at all, never a stand-still
      pdr_result.reset();
      have_imu = false;
    }
  }
  L.input = compiled::prepare_input(log, nav.ephemerides, spp, pdr_result ? &pdr_result->track : nullptr,
                                   have_imu ? &imu.accel_mps2 : nullptr);
  L.epochs = L.input.epochs.size();
  L.preprocess_s = since(t_prep);
  const std::string obs_span = log.epochs.front().time.to_string(gnss::TimeScale::GPST, 0) + " to " +
                               log.epochs.back().time.to_string(gnss::TimeScale::GPST, 0);
  std::size_t no_eph = 0, implausible = 0, resets = 0;
  for (const auto& e : L.input.epochs) {
    no_eph += e.status == gnss::SppStatus::NoEphemeris;
    implausible += static_cast<std::size_t>(e.num_implausible);
  }
  for (auto r : L.input.clock_reset) resets += r;
  const std::string nav_files = "the navigation data (" + join(in.nav) + ": " + sim::ephemeris_span(nav.ephemerides) + ")";
  if (no_eph == L.epochs)
    throw Error(nav_files + " do not cover the observation period (" + obs_file + ": " + obs_span +
                "): no satellite of any epoch has an ephemeris");
  if (no_eph > 0)
    warn(nav_files + " do not cover " + std::to_string(no_eph) + " of the " + std::to_string(L.epochs) + " epochs of " +
         obs_file + " (" + obs_span + "): those epochs have no GNSS solution (status in the output)");
  warn_ephemeris_coverage(L.input, nav_files, obs_file);
  if (implausible)
    warn(obs_file + ": " + std::to_string(implausible) +
         " measurement value(s) physically impossible (pseudorange <= 0 or > 1e8 m, C/N0 outside 0-100 dB-Hz, "
         "|range rate| > 1e4 m/s) ignored");
  if (resets)
    warn(obs_file + ": receiver clock restart at " + std::to_string(resets) +
         " epoch(s) (HardwareClockDiscontinuityCount change, RINEX epoch flag 1, or a clock jump > 1 km): no clock-bias "
         "continuity assumed there");
  if (have_imu && L.input.pdr_uncovered > 0) {
    const auto& a = imu.accel_mps2;
    const auto [lo, hi] = std::minmax_element(a.t_s.begin(), a.t_s.end());
    const std::string imu_span = (a.origin + *lo).to_string(gnss::TimeScale::GPST, 0) + " to " +
                                 (a.origin + *hi).to_string(gnss::TimeScale::GPST, 0);
    const std::string what = (in.imu.empty() ? in.log : in.imu) + ": the accelerometer samples (" + imu_span +
                             ") leave " + std::to_string(L.input.pdr_uncovered) + " of the " +
                             std::to_string(L.epochs - 1) + " GNSS epoch intervals (" + obs_span +
                             ") uncovered (IMU gaps, or IMU timestamps on another clock, e.g. elapsedRealtimeNanos "
                             "instead of GPS time)";
    if (need_imu && L.input.pdr_uncovered + 1 >= L.epochs) throw Error(what + ": no PDR displacement at all");
    warn(what + ": no PDR displacement there");
  }
  return L;
}

/// The track formats; the format of `out` when --format is not given: from the extension (.pos, .kml,
/// .geojson or .json, .gpx, .nmea, .csv; any other: csv). A --format that contradicts the extension is
/// kept, with a warning.
constexpr const char* kFormats[] = {"csv", "pos", "kml", "geojson", "gpx", "nmea"};
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::string track_format(const std::string& given, const std::string& out) {
  const std::string ext = lower(fs::path(out).extension().string());
  std::string from_ext;
  for (const char* f : kFormats)
    if (ext == std::string(".") + f) from_ext = f;
  if (ext == ".json") from_ext = "geojson";
  if (!given.empty()) {
    for (const char* f : kFormats)
      if (lower(given) == f) {
        if (!from_ext.empty() && from_ext != f)
          warn("--format " + given + " writes " + f + " into '" + out + "', whose extension " + ext + " says " + from_ext);
        return f;
      }
    throw Error("--format " + given + ": expected csv, pos, kml, geojson, gpx or nmea");
  }
  return from_ext.empty() ? "csv" : from_ext;
}

/// The `%` header of a .pos track written by `canyon run`: the program and method, the input files
/// (observations, IMU, navigation), the elevation mask, the ephemeris and troposphere model of the
/// front end when navigation files were given; obs start/end are the track's first and
/// last epoch (write_solution_pos).
methods::PosHeader pos_header(const Inputs& in, const methods::MethodConfig& cfg, const std::string& method_name) {
  methods::PosHeader h;
  h.program = "canyon " + method_name;
  for (const std::string* f : {&in.log, &in.obs, &in.gsdc, &in.smartloc, &in.imu})
    if (!f->empty()) h.input_files.push_back(*f);
  h.input_files.insert(h.input_files.end(), in.nav.begin(), in.nav.end());
  h.elevation_mask_deg = cfg.elevation_mask_deg;
  if (!in.nav.empty()) {  // satellites from the navigation files through the SPP front end (methods/prepare.hpp)
    h.ephemeris = "broadcast";
    h.troposphere = "saastamoinen";  // gnss::SppSettings' default model, which the tool does not change
    // RTKLIB's names where it has the model ("broadcast", "off"); the dual-frequency fit is canyon's
    h.ionosphere = cfg.ionosphere == "klobuchar" ? "broadcast" : cfg.ionosphere == "off" ? "off" : "dual-frequency code";
  }
  return h;
}

/// Writes a track (complete or not at all) in a format checked by track_format(); `pos` is the
/// header of a .pos track (default: the program line "canyon NAME" alone).
void write_track(const io::OutputTarget& out, const std::string& format, const methods::MethodResult& r,
                 const std::string& name, const std::vector<Eigen::Vector3d>* errors = nullptr,
                 const std::string* calibration_path = nullptr, const methods::PosHeader* pos = nullptr) {
  io::write_output(out, [&](const std::string& p) {
    if (format == "csv" && errors) methods::write_solution_csv(p, r.solutions, *errors);
    else if (format == "csv") methods::write_solution_csv(p, r.solutions);
    else if (format == "pos" && pos) methods::write_solution_pos(p, r.solutions, *pos);
    else if (format == "pos") methods::write_solution_pos(p, r.solutions, "canyon " + name);
    else if (format == "kml") methods::write_solution_kml(p, r.solutions, name);
    else if (format == "gpx") methods::write_solution_gpx(p, r.solutions, name);
    else if (format == "nmea") methods::write_solution_nmea(p, r.solutions);
    else methods::write_solution_geojson(p, r.solutions, name);
  });
  // FGO-PDR: the PDR calibration over time, beside the track (X.pdr_calibration.csv) unless named
  if (!r.pdr_calibration.empty() && (calibration_path || !out.write_through))
    io::write_output(io::check_output(calibration_path ? *calibration_path : out.path + ".pdr_calibration.csv",
                                      out.option + " calibration file", true),
                     [&](const std::string& p) { methods::write_pdr_calibration_csv(p, r.pdr_calibration); });
}

/// The outputs of `canyon run`: checked against each other and every input before anything is read.
struct RunOutputs {
  io::OutputTarget out;
  std::optional<io::OutputTarget> filtered;
  std::string format;
};
RunOutputs check_run_outputs(const Inputs& in, const std::string& out, const std::string& format,
                             const std::string* filtered_out) {
  RunOutputs o{io::check_output(out, "--out", true), std::nullopt, track_format(format, out)};
  std::vector<io::OutputTarget> all{o.out};
  if (filtered_out) {
    o.filtered = io::check_output(*filtered_out, "--filtered-out", true);
    all.push_back(*o.filtered);
  }
  io::check_not_inputs(all, in.named());
  return o;
}

/// The ground truth must cover at least one input epoch; checked before any solve.
void require_truth_covers(const io::TruthTrack& truth, const std::string& truth_path, const Loaded& L) {
  std::size_t with_truth = 0;
  for (const auto& e : L.input.epochs) with_truth += truth.interpolate(e.time).has_value();
  if (with_truth == 0 && !L.input.epochs.empty())
    throw Error(truth_path + ": the ground truth (" + truth.points.front().time.to_string(gnss::TimeScale::GPST, 1) + " to " +
                truth.points.back().time.to_string(gnss::TimeScale::GPST, 1) + ") covers none of the " +
                std::to_string(L.input.epochs.size()) + " epochs of " + L.description + " (" +
                L.input.epochs.front().time.to_string(gnss::TimeScale::GPST, 1) + " to " +
                L.input.epochs.back().time.to_string(gnss::TimeScale::GPST, 1) + ")");
}

/// `canyon run --truth FILE`: one line of horizontal error statistics of a track against ground truth,
/// on stdout (`truth <label>: rmse_m=… mean_m=… max_m=… availability=… epochs=… p50_m=… p95_m=… rmse_up_m=…
/// mean_up_m=… within_1sigma_ellipse=… within_2sigma_ellipse=…`; nan where not computable).
/// The truth is read before the run (a bad file fails at once, not after a long solve).
std::optional<io::TruthTrack> read_run_truth(const Inputs& in) {
  if (in.truth.empty()) return std::nullopt;
  io::TruthTrack t = tool::read_truth_file(in.truth);
  if (t.points.empty()) throw Error(in.truth + ": no ground-truth points");
  return t;
}
void print_truth_errors(const io::TruthTrack& truth, const std::string& truth_path, const std::string& label,
                        const std::vector<methods::EpochSolution>& solutions) {
  const methods::ErrorStats st = methods::error_stats(solutions, truth);
  if (st.epochs_with_truth == 0) throw Error(truth_path + ": the ground truth covers none of the solved epochs");
  std::printf("truth %s: rmse_m=%.3f mean_m=%.3f max_m=%.3f availability=%.4f epochs=%d p50_m=%.3f p95_m=%.3f "
              "rmse_up_m=%.3f mean_up_m=%.3f within_1sigma_ellipse=%.3f within_2sigma_ellipse=%.3f\n",
              label.c_str(), st.rmse_m, st.mean_m, st.max_m, st.availability, st.epochs_with_truth, st.p50_m, st.p95_m,
              st.rmse_up_m, st.mean_up_m, st.consistency.within_1sigma_ellipse, st.consistency.within_2sigma_ellipse);
}

/// Options of `canyon run --stream`.
struct StreamArgs {
  bool on = false;
  std::string smoother = "incremental";
  double lag_s = 10.0;
  std::string filtered_out;
  bool filtered_given = false, lag_given = false;
  bool check_batch = false;
  int iterations = methods::StreamingOptions{}.iterations_per_update;
  double threshold_scale = 1.0;
  int relinearize_skip = methods::StreamingOptions{}.relinearize_skip;
};

/// `canyon run --stream`: one smoother update per epoch; each epoch's filtered solution is written
/// to --filtered-out as it arrives, the smoothed track to --out at the end, and the update times
/// are printed.
int cmd_run_stream(const Inputs& in, const std::string& method_arg, const std::string& out_arg,
                   const std::string& format_arg, const StreamArgs& sa, bool verbose) {
  const Progress prog;
  const methods::Method m = methods::parse_method(method_arg);
  const std::string method_name = methods::method_name(m);
  if (!methods::factors_of(m).fgo)
    throw Error("--stream runs the factor-graph methods (FGO...); " + method_name + " is not one");
  methods::StreamingOptions opt;
  opt.smoother = methods::parse_smoother(sa.smoother);
  if (sa.lag_given && opt.smoother != methods::SmootherKind::FixedLag)
    throw Error("--lag is the window of --smoother fixed-lag; the " + sa.smoother + " smoother has none");
  if (!(sa.lag_s > 0.0) || !std::isfinite(sa.lag_s)) throw Error("--lag must be a positive number of seconds");
  opt.lag_s = sa.lag_s;
  opt.check_batch = sa.check_batch;
  if (sa.iterations < 1) throw Error("--smoother-iterations must be >= 1");
  opt.iterations_per_update = sa.iterations;
  if (sa.relinearize_skip < 1) throw Error("--relin-skip must be >= 1");
  opt.relinearize_skip = sa.relinearize_skip;
  if (!(sa.threshold_scale > 0.0)) throw Error("--relin-scale must be a positive number");
  opt.position_threshold_m *= sa.threshold_scale;
  opt.velocity_threshold_mps *= sa.threshold_scale;
  opt.clock_threshold_m *= sa.threshold_scale;
  opt.drift_threshold_mps *= sa.threshold_scale;
  const RunOutputs outs = check_run_outputs(in, out_arg, format_arg, sa.filtered_given ? &sa.filtered_out : nullptr);
  const methods::MethodConfig cfg = load_config(in);
  const std::optional<io::TruthTrack> truth = read_run_truth(in);
  Loaded L = load_inputs(in, cfg, methods::needs_imu(m), prog);
  if (truth) require_truth_covers(*truth, in.truth, L);
  // The filtered rows are written in place as they arrive (a reader may follow the file); the
  // smoothed track appears only when complete.
  std::unique_ptr<io::OutputFile> filtered_file;
  std::unique_ptr<io::CsvWriter> filtered;
  if (outs.filtered) {
    filtered_file = std::make_unique<io::OutputFile>(*outs.filtered, true);
    filtered = std::make_unique<io::CsvWriter>(filtered_file->path(), methods::solution_csv_columns());
  }
  prog.say(std::string("streaming ") + method_name + " (" + sa.smoother + ")");
  const auto t_solve = std::chrono::steady_clock::now();
  const std::size_t n = L.input.epochs.size();
  const methods::StreamingResult r =
      compiled::run_streaming(L.input, m, cfg, opt, [&](std::size_t k, const methods::EpochSolution& s) {
        if (filtered) {
          methods::write_solution_row(*filtered, s);
          filtered->flush();
        }
        if (k % 64 == 0)
          prog.say("streaming " + method_name + ": epoch " + std::to_string(k + 1) + " of " + std::to_string(n));
      });
  const double solve_s = since(t_solve);
  warn_suspect(method_name + " (smoothed)", r.smoothed.integrity);
  if (const int f = methods::count_status(r.filtered, methods::SolutionStatus::Suspect))
    warn(method_name + " (filtered): " + std::to_string(f) + " of " + std::to_string(r.filtered.size()) +
         " epochs suspect; status 'suspect' in the output");
  std::size_t solved = 0;
  for (const auto& s : r.smoothed.solutions) solved += s.status != methods::SolutionStatus::NoSolution;
  if (solved == 0)
    throw Error(method_name + ": no epoch could be solved" +
                (r.smoothed.solutions.empty() ? std::string() : " (" + r.smoothed.solutions.front().detail + ")"));
  if (filtered) {
    filtered->close();
    filtered_file->commit();
  }
  const methods::PosHeader pos = pos_header(in, cfg, method_name);
  write_track(outs.out, outs.format, r.smoothed, method_name, nullptr, nullptr, &pos);
  prog.done();
  std::fprintf(stderr, "%s (%s): %zu epochs, %zu with a solution, wrote %s%s%s\n", method_name.c_str(), sa.smoother.c_str(),
               r.smoothed.solutions.size(), solved, out_arg.c_str(), filtered ? " and " : "",
               filtered ? sa.filtered_out.c_str() : "");
  std::printf("update_us %s (%zu updates)\n", methods::update_time_summary(r.update_us).c_str(), r.update_us.size());
  if (truth) {
    print_truth_errors(*truth, in.truth, "filtered", r.filtered);
    print_truth_errors(*truth, in.truth, "smoothed", r.smoothed.solutions);
  }
  std::fprintf(stderr, "timing: read %.3f s, preprocess (SPP + PDR) %.3f s, stream %.3f s\n", L.read_s, L.preprocess_s, solve_s);
  if (sa.check_batch) {
    if (std::isnan(r.batch_max_difference_m))
      std::printf("batch check: not available (needs --smoother incremental)\n");
    else
      std::printf("batch check: max position difference to batch LM of the same graph %.4f m (%zu LM iterations); "
                  "cost smoother %.6f, batch %.6f; LM started at the smoothed track moves it by at most %.4f m\n",
                  r.batch_max_difference_m, r.batch_iterations, r.smoother_cost, r.batch_cost, r.polish_max_move_m);
  }
  if (verbose) {
    const double u = static_cast<double>(std::max<std::size_t>(1, r.update_us.size()));
    std::fprintf(stderr,
                 "per update: %.2f variables and %.2f factors added, %.2f variables (%.2f factors) relinearised, "
                 "%.2f rows of L recomputed, %.2f nodes back-substituted, %.2f variables marginalised\n",
                 r.totals.variables_added / u, r.totals.factors_added / u, r.totals.variables_relinearized / u,
                 r.totals.factors_relinearized / u, r.totals.rows_refactored / u, r.totals.nodes_back_substituted / u,
                 r.totals.variables_marginalized / u);
    std::fprintf(stderr, "final relinearisation: %d rounds\n", r.finish_rounds);
  }
  return 0;
}

int cmd_run(const Inputs& in, const std::string& method_arg, const std::string& out_arg, const std::string& format_arg,
            bool verbose) {
  const Progress prog;
  const methods::Method m = methods::parse_method(method_arg);
  const std::string method_name = methods::method_name(m);
  const RunOutputs outs = check_run_outputs(in, out_arg, format_arg, nullptr);
  const methods::MethodConfig cfg = load_config(in);
  const std::optional<io::TruthTrack> truth = read_run_truth(in);
  Loaded L = load_inputs(in, cfg, methods::needs_imu(m), prog);
  if (truth) require_truth_covers(*truth, in.truth, L);
  prog.say(std::string("solving ") + method_name);
  const auto t_solve = std::chrono::steady_clock::now();
  const methods::MethodResult r = compiled::run_method(m, L.input, cfg);
  const double solve_s = since(t_solve);
  warn_suspect(method_name, r.integrity);
  std::size_t solved = 0;
  for (const auto& s : r.solutions) solved += s.status != methods::SolutionStatus::NoSolution;
  if (solved == 0) throw Error(method_name + ": no epoch could be solved (" + r.solutions.front().detail + ")");
  const methods::PosHeader pos = pos_header(in, cfg, method_name);
  write_track(outs.out, outs.format, r, method_name, nullptr, nullptr, &pos);
  prog.done();
  std::fprintf(stderr, "%s: %zu epochs, %zu with a solution, wrote %s\n", method_name.c_str(), r.solutions.size(), solved,
               out_arg.c_str());
  std::fprintf(stderr, "timing: read %.3f s, preprocess (SPP + PDR) %.3f s, solve %.3f s\n", L.read_s, L.preprocess_s,
               solve_s);
  if (truth) print_truth_errors(*truth, in.truth, method_name, r.solutions);
  if (verbose) std::fputs(r.summary.c_str(), stderr);
  return 0;
}

/// The methods `compare --methods` names (any case, canonical order, each once; none given: all).
std::vector<methods::Method> compare_methods(const std::vector<std::string>& only) {
  std::vector<methods::Method> picked;
  for (const auto& name : only) picked.push_back(methods::parse_method(name));
  std::vector<methods::Method> v;
  for (methods::Method m : methods::kAllMethods)
    if (only.empty() || std::find(picked.begin(), picked.end(), m) != picked.end()) v.push_back(m);
  return v;
}

/// A file compare writes into its --out directory (relative name, e.g. "tracks/FGO.csv"); how the
/// messages call a file compare or simulate writes into --out.
std::string compare_file(const std::string& out_dir, const std::string& name) { return (fs::path(out_dir) / name).string(); }
constexpr const char* kOutDirFile = "--out directory file";

/// Every file compare writes is checked before anything is read: none may be an input.
void check_compare_outputs(const Inputs& in, const std::string& out_dir, const std::vector<methods::Method>& ms) {
  io::check_output_directory(out_dir, "--out");
  std::vector<std::string> names{"summary.csv", "truth.csv", "satellites.csv", "run.json", "report.html"};
  for (methods::Method m : ms)
    for (const char* sub : {"tracks/", "residuals/"}) names.push_back(sub + std::string(methods::method_name(m)) + ".csv");
  std::vector<io::OutputTarget> all;
  for (const auto& n : names) all.push_back(io::check_output(compare_file(out_dir, n), kOutDirFile, true));
  io::check_not_inputs(all, in.named());
}

/// One method of `canyon compare`: why it did not run (note), or its solutions and statistics.
struct CompareRow {
  std::string name;
  bool run = false;
  std::string note;
  methods::ErrorStats st;  ///< against the truth (none without truth)
  tool::RunStats rs;
  std::vector<methods::EpochSolution> solutions;
};

/// Runs `m` (or says why not) and writes its track, residuals and PDR calibration into `out_dir`.
CompareRow compare_one(methods::Method m, const Loaded& L, const methods::MethodConfig& cfg, const io::TruthTrack* truth,
                       const std::string& out_dir, const Progress& prog) {
  CompareRow row{methods::method_name(m), false, "", {}, {}, {}};
  if (const std::string why = compiled::not_run_reason(m, L.input, cfg); !why.empty()) {
    row.note = "not run: " + why;
    return row;
  }
  prog.say("solving " + row.name);
  methods::MethodResult r = compiled::run_method(m, L.input, cfg);
  warn_suspect(row.name, r.integrity);
  row.run = true;
  row.rs = tool::run_stats(r);
  std::vector<Eigen::Vector3d> err;
  if (truth) {
    row.st = methods::error_stats(r.solutions, *truth);
    err = methods::enu_errors(r.solutions, *truth);
  }
  const std::string cal_path = compare_file(out_dir, "pdr_calibration/" + row.name + ".csv");
  write_track(io::check_output(compare_file(out_dir, "tracks/" + row.name + ".csv"), kOutDirFile, true), "csv", r,
              row.name, truth ? &err : nullptr, &cal_path);
  io::write_output(compare_file(out_dir, "residuals/" + row.name + ".csv"), kOutDirFile,
                   [&](const std::string& p) { tool::write_residuals_csv(p, r.residuals); });
  row.solutions = std::move(r.solutions);
  return row;
}

/// Each run method's horizontal distance from the reference: FGO-CV-SMM when it ran, else the first
/// that ran (rows in method order).
void set_compare_differences(std::vector<CompareRow>& rows) {
  const CompareRow* ref = nullptr;
  for (const auto& r : rows)
    if (r.run && (!ref || r.name == "FGO-CV-SMM")) ref = &r;
  if (!ref) return;
  for (auto& r : rows) {
    if (!r.run || &r == ref) continue;
    r.rs.diff_reference = ref->name;
    r.rs.diff_m = tool::spread_stats(tool::horizontal_differences_m(r.solutions, ref->solutions));
  }
}

void write_compare_summary(const std::string& path, const std::vector<CompareRow>& rows, double fgo_rmse) {
  std::vector<io::CsvColumn> cols{{"method"}, {"rmse_m", 3}, {"mean_m", 3}, {"std_m", 3}, {"max_m", 3}, {"availability", 4},
                                  {"improvement_rmse_pct", 2}, {"epochs_suspect"}, {"p50_m", 3}, {"p95_m", 3},
                                  {"gsdc_score_m", 3}, {"rmse_up_m", 3}, {"mean_up_m", 3}, {"max_up_m", 3},
                                  {"within_1sigma_ellipse", 4}, {"within_2sigma_ellipse", 4}, {"within_sigma_h", 4},
                                  {"within_sigma_up", 4}};
  for (auto& c : tool::run_columns()) cols.push_back(c);
  io::CsvWriter s(path, cols);
  for (const auto& r : rows) {
    s.add(std::string_view(r.name));
    if (r.run) {
      s.add(r.st.rmse_m).add(r.st.mean_m).add(r.st.std_m).add(r.st.max_m).add(r.st.availability);
      s.add(r.name == "FGO" ? NAN : methods::rmse_improvement_pct(fgo_rmse, r.st.rmse_m));
      s.add(r.rs.suspect);
      s.add(r.st.p50_m).add(r.st.p95_m).add(r.st.gsdc_score_m).add(r.st.rmse_up_m).add(r.st.mean_up_m).add(r.st.max_up_m);
      const methods::Consistency& c = r.st.consistency;
      s.add(c.within_1sigma_ellipse).add(c.within_2sigma_ellipse).add(c.within_sigma_h).add(c.within_sigma_up);
    } else {
      for (int k = 0; k < 6; ++k) s.add(NAN);
      s.add(std::string_view(""));
      for (int k = 0; k < 10; ++k) s.add(NAN);
    }
    tool::add_run_columns(s, r.run ? &r.rs : nullptr, r.note);
    s.end_row();
  }
  s.close();
}

/// The console table: the error statistics with truth; without, what the summary has instead.
void print_compare_table(const std::vector<CompareRow>& rows, double fgo_rmse, bool have_truth) {
  if (have_truth)
    std::printf("%-16s %8s %8s %8s %8s %8s %12s %8s %8s %9s %8s\n", "method", "rmse_m", "mean_m", "std_m", "max_m", "avail",
                "impr_rmse_%", "p50_m", "p95_m", "rmse_up_m", "in_1sig");
  else {
    std::string ref;
    for (const auto& r : rows)
      if (r.run && !r.rs.diff_reference.empty()) ref = r.rs.diff_reference;
    std::printf("no ground truth: fractions of epochs by status, post-fit residual RMS, horizontal distance from %s\n",
                ref.empty() ? "the reference (one method only)" : ref.c_str());
    std::printf("%-16s %6s %8s %8s %8s %9s %11s %11s %11s\n", "method", "ok", "motion", "suspect", "none", "pr_rms_m",
                "dop_rms_mps", "diff_rms_m", "diff_p95_m");
  }
  for (const auto& r : rows) {
    if (!r.run) {
      std::printf("%-16s %s\n", r.name.c_str(), r.note.c_str());
      continue;
    }
    if (!have_truth) {
      const double n = r.rs.epochs > 0 ? r.rs.epochs : NAN;
      const auto f = [](double v, int decimals) {  // "-" where there is no value (no Doppler, the reference)
        char b[32];
        std::snprintf(b, sizeof b, "%.*f", decimals, v);
        return std::string(std::isfinite(v) ? b : "-");
      };
      std::printf("%-16s %6s %8s %8s %8s %9s %11s %11s %11s\n", r.name.c_str(), f(r.rs.ok / n, 3).c_str(),
                  f(r.rs.motion_only / n, 3).c_str(), f(r.rs.suspect / n, 3).c_str(), f(r.rs.no_solution / n, 3).c_str(),
                  f(r.rs.pseudorange_m.rms, 2).c_str(), f(r.rs.doppler_mps.rms, 3).c_str(), f(r.rs.diff_m.rms, 2).c_str(),
                  f(r.rs.diff_m.p95, 2).c_str());
      continue;
    }
    const double impr = r.name == "FGO" ? NAN : methods::rmse_improvement_pct(fgo_rmse, r.st.rmse_m);
    std::printf("%-16s %8.2f %8.2f %8.2f %8.2f %8.3f %12.2f %8.2f %8.2f %9.2f %8.3f\n", r.name.c_str(), r.st.rmse_m,
                r.st.mean_m, r.st.std_m, r.st.max_m, r.st.availability, impr, r.st.p50_m, r.st.p95_m, r.st.rmse_up_m,
                r.st.consistency.within_1sigma_ellipse);
  }
}

/// satellites.csv, with LOS/NLOS when the --log is a simulated scenario's (its signals.csv beside it);
/// returns the signals.csv used, or "".
std::string write_compare_satellites(const Inputs& in, const Loaded& L, const std::string& out_dir) {
  std::string signals;
  std::optional<tool::SignalPropagation> prop;
  if (!in.log.empty()) {
    const fs::path p = fs::path(in.log).parent_path() / "signals.csv";
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      signals = p.string();
      prop = tool::read_signal_propagation(signals);
    }
  }
  io::write_output(compare_file(out_dir, "satellites.csv"), kOutDirFile,
                   [&](const std::string& p) { tool::write_satellites_csv(p, L.input, prop ? &*prop : nullptr); });
  return signals;
}

int cmd_compare(const Inputs& in, const std::string& out_dir, const std::vector<std::string>& only) {
  const Progress prog;
  const std::vector<methods::Method> ms = compare_methods(only);
  check_compare_outputs(in, out_dir, ms);
  const methods::MethodConfig cfg = load_config(in);
  const bool have_truth = !in.truth.empty();
  io::TruthTrack truth;
  if (have_truth) {
    truth = tool::read_truth_file(in.truth);
    if (truth.points.empty()) throw Error(in.truth + ": no ground-truth points");
  }
  Loaded L = load_inputs(in, cfg, false, prog);
  if (have_truth) require_truth_covers(truth, in.truth, L);
  std::vector<CompareRow> rows;
  double fgo_rmse = NAN;
  for (methods::Method m : ms) {
    rows.push_back(compare_one(m, L, cfg, have_truth ? &truth : nullptr, out_dir, prog));
    if (m == methods::Method::FGO && rows.back().run) fgo_rmse = rows.back().st.rmse_m;
  }
  if (std::none_of(rows.begin(), rows.end(), [](const CompareRow& r) { return r.run; })) {
    std::string why = "none of the methods asked for can run on this input:";
    for (const auto& r : rows) why += "\n  " + r.name + ": " + r.note;
    throw Error("canyon: " + why);
  }
  set_compare_differences(rows);
  io::write_output(compare_file(out_dir, "summary.csv"), kOutDirFile,
                   [&](const std::string& p) { write_compare_summary(p, rows, fgo_rmse); });
  const std::string signals = write_compare_satellites(in, L, out_dir);
  if (have_truth) {
    io::write_output(compare_file(out_dir, "truth.csv"), kOutDirFile, [&](const std::string& p) {
      io::CsvWriter t(p, {{"gps_tow", 3}, {"lat_deg", 9}, {"lon_deg", 9}, {"height_m", 3}});
      for (const auto& q : truth.points) t.row(q.time.tow_s(), q.lat_deg, q.lon_deg, q.height_m);
      t.close();
    });
  } else {
    std::error_code ec;  // a truth.csv of an earlier run would be read by the report as this run's
    fs::remove(compare_file(out_dir, "truth.csv"), ec);
  }
  {
    nlohmann::json j;
    j["input"] = L.description;
    j["truth"] = have_truth ? nlohmann::json(in.truth) : nlohmann::json(nullptr);
    j["nav"] = in.nav;
    j["epochs"] = L.epochs;
    j["imu"] = L.input.has_imu();
    j["signals"] = signals.empty() ? nlohmann::json(nullptr) : nlohmann::json(signals);
    j["config"] = cfg.to_map();
    io::write_text_output(compare_file(out_dir, "run.json"), kOutDirFile, j.dump(2) + "\n");
  }
  prog.say("writing the report");
  report::write_html_report(out_dir);
  prog.done();
  print_compare_table(rows, fgo_rmse, have_truth);
  std::printf("wrote %s/summary.csv, satellites.csv, tracks/, residuals/ and report.html\n", out_dir.c_str());
  return 0;
}

/// `--seed`: a whole number 0 .. 2^64-1 (no sign: "-1" would wrap).
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw Error("--seed '" + text + "': expected a whole number from 0 to 18446744073709551615");
  return v;
}

/// `canyon simulate`: every argument and output checked before the navigation file is read.
int cmd_simulate(const std::string& preset, const std::string& nav, const std::string& out, const std::string& seed_arg,
                 const std::optional<std::string>& duration) {
  constexpr double kMaxDuration_s = 86400.0;
  const std::uint64_t seed = parse_seed(seed_arg);
  sim::ScenarioSettings s = sim::scenario_preset(preset, nav, seed);
  if (duration) {
    double d = NAN;
    if (!io::parse_double(*duration, d) || !(d > 0.0 && d <= kMaxDuration_s))
      throw Error("--duration '" + *duration + "': expected a number of seconds > 0 and <= 86400 (one day)");
    s.duration_s = d;
  }
  io::check_output_directory(out, "--out");
  std::vector<io::OutputTarget> files;
  for (const auto& name : sim::output_file_names(s))
    files.push_back(io::check_output((fs::path(out) / name).string(), kOutDirFile, true));
  io::check_not_inputs(files, {{"--nav", nav}});
  const sim::SimulationResult r = sim::simulate(s);
  std::size_t silent = 0;
  for (const auto& e : r.epochs) silent += e.signals.empty();
  if (silent)
    warn(std::to_string(silent) + " of the " + std::to_string(r.epochs.size()) +
         " simulated epochs have no satellite signal (the ephemerides of " + nav +
         " do not cover them, or every satellite is blocked): the log has no Raw rows there");
  sim::write_outputs(r, out);
  std::fprintf(stderr, "simulated %s (%g s, seed %llu) into %s\n", preset.c_str(), s.duration_s,
               static_cast<unsigned long long>(seed), out.c_str());
  return 0;
}

// ---- IMU files, `canyon pdr`, `canyon simulate --replay-imu` -------------------------------------

/// The IMU series of a GnssLogger log: the Uncal* rows when the log has uncalibrated accelerometer
/// rows (as `canyon run` takes them), else the calibrated ones.
pdr::ImuLog imu_of_android_log(io::AndroidLog& a) {
  return a.imu_uncalibrated.accel_mps2.t_s.empty() ? std::move(a.imu) : std::move(a.imu_uncalibrated);
}

/// An IMU file told apart by its content: a GnssLogger log ("# Raw," or sensor rows near the top), GSDC
/// device_imu.csv (a MessageType column), the walk-imu-rtk CSV (no header: the first line is numbers)
/// or canyon's plain CSV (t_s, ax_mps2, ...). `kind` names the format for messages.
struct ImuFile {
  pdr::ImuLog log;
  std::string kind;
};
ImuFile read_imu_file(const std::string& path) {
  const std::string text = tool::read_input_text(path);
  const std::string head = text.substr(0, 65536);
  ImuFile out;
  if (head.find("# Raw,") != std::string::npos || head.find("\nUncalAccel,") != std::string::npos ||
      head.find("\nAccel,") != std::string::npos) {
    io::AndroidLogOptions opt;
    opt.skip_malformed_rows = true;
    io::AndroidLog a = io::parse_android_gnss_log(text, path, opt);
    out.log = imu_of_android_log(a);
    out.kind = "GnssLogger log";
    return out;
  }
  std::size_t i = 0;  // first line that is neither blank nor a comment
  while (i < head.size()) {
    const std::size_t e = std::min(head.find('\n', i), head.size());
    const std::string_view line(head.data() + i, e - i);
    const std::size_t k = line.find_first_not_of(" \t\r");
    if (k != std::string_view::npos && line[k] != '#') {
      i += k;
      break;
    }
    i = e + 1;
  }
  const char c = i < head.size() ? head[i] : '\0';
  if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
    io::ImuReadResult r = io::parse_walk_imu_csv(text, path);
    out.log = std::move(r.log);
    out.kind = "headerless accelerometer(g)/gyroscope/milliseconds CSV (walk-imu-rtk layout)";
    return out;
  }
  io::CsvReader csv(path, text);
  if (csv.has_column("MessageType")) {
    out.log = io::read_gsdc_device_imu(csv).log;
    out.kind = "GSDC device_imu.csv";
  } else {
    out.log = io::read_plain_imu_csv(csv).log;
    out.kind = "plain IMU CSV";
  }
  return out;
}

/// A number option given as text: finite, and inside (lo, hi] when `positive`.
double parse_number_option(const std::string& option, const std::string& text, bool positive) {
  double v = NAN;
  if (!io::parse_double(text, v) || !std::isfinite(v) || (positive && !(v > 0.0)))
    throw Error(option + " '" + text + "': expected a " + (positive ? "positive " : "") + "finite number");
  return v;
}

/// Options of `canyon pdr`.
struct PdrArgs {
  std::string imu, log, out, k, distance;
};

/// `canyon pdr`: the PDR pipeline alone; one CSV row per step (see the option's help), a summary on
/// stdout, the plausibility checks' warnings on stderr.
int cmd_pdr(const PdrArgs& a) {
  const std::string in = a.imu.empty() ? a.log : a.imu;
  const io::OutputTarget out = io::check_output(a.out, "--out");
  io::check_not_inputs({out}, {{"--imu", a.imu}, {"--log", a.log}});
  pdr::PdrPipeline pipeline;
  if (!a.k.empty()) pipeline.settings().stride.k = parse_number_option("--k", a.k, true);
  const double distance = a.distance.empty() ? NAN : parse_number_option("--calibrate-distance", a.distance, true);
  pdr::ImuLog imu;
  if (!a.imu.empty()) {
    imu = read_imu_file(a.imu).log;
  } else {
    io::AndroidLogOptions opt;
    opt.skip_malformed_rows = true;
    io::AndroidLog l = tool::read_android_log(a.log, opt);
    imu = imu_of_android_log(l);
  }
  if (imu.accel_mps2.empty()) throw Error(in + ": no accelerometer samples");
  const pdr::PdrResult r = compiled::run_pdr(pipeline.settings(), imu);
  const pdr::ImuPlausibility& plaus = r.report.plausibility;
  if (const std::string w = pdr::imu_summary(plaus); !w.empty()) warn(in + ": " + w);
  pdr::require_usable(plaus, in);
  const auto& acc = imu.accel_mps2;
  const gnss::GpsTime t0 = acc.origin + *std::min_element(acc.t_s.begin(), acc.t_s.end());
  const std::vector<pdr::Step>& steps = r.track.steps();
  // Accepted steps and suppressed candidates in time order (a candidate before a step at the same time).
  std::vector<std::pair<const pdr::Step*, bool>> rows;
  for (const pdr::Step& st : steps) rows.emplace_back(&st, false);
  for (const pdr::Step& st : r.suppressed_steps) rows.emplace_back(&st, true);
  std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
    return x.first->t < y.first->t || (!(y.first->t < x.first->t) && x.second && !y.second);
  });
  io::write_output(out, [&](const std::string& p) {
    io::CsvWriter w(p, {{"t_s", 3}, {"gps_week"}, {"gps_tow", 3}, {"length_m", 3}, {"heading_deg", 2}, {"feature", 6},
                        {"stationary"}});
    for (const auto& [st, suppressed] : rows) {
      // [0, 360) as written (2 decimals): -0.001 deg or 359.999 deg would otherwise print as 360.00
      double h = std::round(std::fmod(st->heading_rad * gnss::kRadToDeg, 360.0) * 100.0) / 100.0;
      if (h < 0) h += 360.0;
      if (h >= 360.0) h -= 360.0;
      w.row(st->t - t0, st->t.week(), st->t.tow_s(), suppressed ? 0.0 : st->length_m, h, st->feature, suppressed ? 1 : 0);
    }
    w.close();
  });
  // Cadence: median rate of consecutive accepted steps less than 2 s apart (stops excluded).
  std::vector<double> rates;
  for (std::size_t i = 1; i < steps.size(); ++i)
    if (const double d = steps[i].t - steps[i - 1].t; d > 0.0 && d < 2.0) rates.push_back(1.0 / d);
  double cadence = NAN;
  if (!rates.empty()) {
    std::nth_element(rates.begin(), rates.begin() + static_cast<long>(rates.size() / 2), rates.end());
    cadence = rates[rates.size() / 2];
  }
  const double dist = r.track.total_distance_m();
  std::printf("steps %zu (suppressed candidates %zu), distance %.2f m, mean step %.3f m, cadence %.3f steps/s, K %.4f, "
              "headings %s\n",
              steps.size(), r.suppressed_steps.size(), dist, steps.empty() ? NAN : dist / static_cast<double>(steps.size()),
              cadence, pipeline.settings().stride.k,
              r.track.heading_reference() == pdr::HeadingReference::device ? "relative to the device (no magnetometer frame)"
              : r.track.heading_reference() == pdr::HeadingReference::true_north ? "from true north"
                                                                                 : "from magnetic north");
  if (std::isfinite(distance)) {
    std::vector<double> f;
    for (double x : r.track.features())
      if (std::isfinite(x) && x > 0.0) f.push_back(x);
    const double k = pdr::WeinbergStrideLength::calibrate(f, distance);  // D / sum of eq. (10) features
    pdr::PdrPipeline::Settings again = pipeline.settings();
    again.stride.k = k;
    again.keep_signals = false;
    const double d2 = compiled::run_pdr(again, imu).track.total_distance_m();
    const double kf = k * std::accumulate(f.begin(), f.end(), 0.0);  // = distance
    std::printf("calibrate: K %.4f gives %.2f m over the %zu accepted steps", k, d2, f.size());
    if (std::fabs(d2 - kf) > 0.005)
      std::printf(" (K x sum of features = %.2f m: steps clamped to [%.2f, %.2f] m make the difference)", kf,
                  pipeline.settings().stride.min_length_m, pipeline.settings().stride.max_length_m);
    std::printf("; use it with: canyon pdr ... --k %.4f (library: PdrPipeline::Settings::stride.k)\n", k);
  }
  std::fprintf(stderr, "wrote %s (%zu rows)\n", a.out.c_str(), rows.size());
  return 0;
}

/// Options of `canyon simulate --replay-imu`.
struct ReplayArgs {
  std::string imu, trajectory, offset, rotate;
};

/// `canyon simulate --replay-imu`: the recording's IMU rows, GNSS simulated along the trajectory in
/// the preset's city (sim/replay.hpp). Arguments and outputs checked before anything is read.
int cmd_simulate_replay(const std::string& preset, const std::string& nav, const std::string& out,
                        const std::string& seed_arg, const ReplayArgs& ra) {
  if (ra.imu.empty() || ra.trajectory.empty())
    throw Error("--replay-imu and --trajectory go together: the IMU recording and the trajectory it was walked along");
  sim::ReplaySettings rs;
  rs.scenario = sim::scenario_preset(preset, nav, parse_seed(seed_arg));
  if (!ra.offset.empty()) rs.imu_offset_s = parse_number_option("--imu-offset", ra.offset, false);
  if (!ra.rotate.empty()) rs.rotation_deg = parse_number_option("--rotate-deg", ra.rotate, false);
  io::check_output_directory(out, "--out");
  std::vector<io::OutputTarget> files;
  for (const auto& name : sim::replay_output_file_names(rs.scenario))
    files.push_back(io::check_output((fs::path(out) / name).string(), kOutDirFile, true));
  io::check_not_inputs(files, {{"--nav", nav}, {"--replay-imu", ra.imu}, {"--trajectory", ra.trajectory}});
  const ImuFile imu = read_imu_file(ra.imu);
  if (imu.log.accel_mps2.size() < 2) throw Error(ra.imu + " (" + imu.kind + "): fewer than two accelerometer samples");
  const io::TruthTrack traj = sim::read_trajectory(ra.trajectory);
  sim::ReplayResult r = sim::simulate_replay(rs, imu.log, traj);
  r.imu_name = fs::path(ra.imu).filename().string();
  r.trajectory_name = fs::path(ra.trajectory).filename().string();
  const sim::ImuAlignment& al = r.alignment;
  if (al.estimated) {
    std::printf("IMU offset: trajectory time = IMU time + %.3f s (estimated: %s correlation %.2f over "
                "%.1f s; give --imu-offset to set it)\n",
                al.offset_s, al.method.c_str(), al.correlation, al.overlap_s);
    if (al.correlation < 0.5)
      warn("the IMU-to-trajectory alignment is weak (correlation " + std::to_string(al.correlation) +
           " < 0.5): check it, or give --imu-offset");
  } else {
    std::printf("IMU offset: trajectory time = IMU time + %.3f s (given)\n", al.offset_s);
  }
  std::size_t silent = 0;
  for (const auto& e : r.sim.epochs) silent += e.signals.empty();
  if (silent)
    warn(std::to_string(silent) + " of the " + std::to_string(r.sim.epochs.size()) +
         " simulated epochs have no satellite signal: the log has no Raw rows there");
  sim::write_replay_outputs(r, out);
  std::fprintf(stderr,
               "replayed %s (%s: %zu accelerometer, %zu gyroscope, %zu magnetometer samples) along %s (%zu epochs, "
               "%.1f m, from %s) in %s (seed %s) into %s\n",
               ra.imu.c_str(), imu.kind.c_str(), r.imu.accel_mps2.size(), r.imu.gyro_radps.size(), r.imu.mag_ut.size(),
               ra.trajectory.c_str(), r.sim.epochs.size(), r.path_length_m,
               r.trajectory_start.to_string(gnss::TimeScale::GPST, 1).c_str(), preset.c_str(), seed_arg.c_str(), out.c_str());
  return 0;
}

}  // namespace

/// --gsdc: the device_imu.csv and ground_truth.csv of the device_gnss.csv's folder stand in for --imu
/// and --truth when those are not given (said on stdout). `truth_required`: refused without a truth.
void gsdc_companions(Inputs& in, bool truth_required) {
  if (!in.gsdc.empty()) {
    const fs::path dir = fs::path(in.gsdc).parent_path();
    const auto take = [&](std::string& slot, const char* name, const char* option) {
      const fs::path p = dir / name;
      std::error_code ec;
      if (!slot.empty() || !fs::is_regular_file(p, ec)) return;
      slot = p.string();
      std::printf("--gsdc: %s %s from its folder\n", option, slot.c_str());
    };
    take(in.imu, "device_imu.csv", "--imu");
    take(in.truth, "ground_truth.csv", "--truth");
  }
  if (truth_required && in.truth.empty())
    throw Error("--truth is required (or --gsdc with a ground_truth.csv in its folder)");
}

int main(int argc, char** argv) {
  CLI::App app{"canyon: smartphone GNSS/PDR positioning in urban canyons (Zhong, Wen and Hsu's FGO methods)"};
  app.require_subcommand(1);
  Inputs run_in, cmp_in;
  std::string method, out, format, out_dir, report_dir, preset = "campus", sim_nav, sim_out;
  std::vector<std::string> only;
  std::string seed = "1", duration;
  bool verbose = false;

  auto* run = app.add_subcommand("run", "run one method on a log and write its track");
  add_input_options(run, run_in);
  run->add_option("--method", method, methods::method_names_list() + " (any case)")->required();
  run->add_option("--out", out, "output file (never an input; a symbolic link is followed; devices and FIFOs are written through)")
      ->required();
  run->add_option("--truth", run_in.truth,
                  "ground truth (as for compare): also print the track's horizontal errors (with --stream: filtered and smoothed)")
      ->check(CLI::ExistingFile);
  run->add_option("--format", format,
                  "csv, pos (RTKLIB), kml (Google Earth, with time), geojson, gpx (GPX 1.1), nmea (NMEA 0183 GGA+RMC) (default: "
                  "from the --out extension .pos/.kml/.geojson/.json/.gpx/.nmea, else csv)");
  run->add_flag("--verbose", verbose, "print the solver's summary (iterations, cost, timings)");
  StreamArgs stream;
  run->add_flag("--stream", stream.on, "process the log epoch by epoch with an incremental or fixed-lag smoother");
  run->add_option("--smoother", stream.smoother, "with --stream: incremental (default) or fixed-lag");
  run->add_option("--lag", stream.lag_s, "with --smoother fixed-lag: window in seconds (default 10)");
  run->add_option("--filtered-out", stream.filtered_out,
                  "with --stream: CSV of each epoch's filtered solution, written as it arrives (columns as --out)");
  run->add_flag("--check-batch", stream.check_batch,
                "with --stream (incremental): also solve the same graph in batch and print the largest difference");
  run->add_option("--smoother-iterations", stream.iterations,
                  "with --stream: Gauss-Newton passes per update (default " + std::to_string(stream.iterations) + ")");
  run->add_option("--relin-scale", stream.threshold_scale,
                  "with --stream: multiply the relinearisation thresholds (0.5 m, 0.05 m/s; fixed-lag: half) by this "
                  "(default 1)");
  run->add_option("--relin-skip", stream.relinearize_skip,
                  "with --stream: check past epochs for relinearisation every N updates (default " +
                      std::to_string(stream.relinearize_skip) + "; 1 = every update)");

  auto* cmp = app.add_subcommand("compare", "run every method (against ground truth when given); write summary, tracks and report");
  add_input_options(cmp, cmp_in);
  cmp->add_option("--truth", cmp_in.truth,
                  "ground truth: GSDC ground_truth.csv or canyon truth CSV (with --gsdc: default the ground_truth.csv "
                  "beside it); without it the summary has availability, residual statistics and each method's "
                  "distance from FGO-CV-SMM (else the first method run), and the error columns stay blank")
      ->check(CLI::ExistingFile);
  cmp->add_option("--out", out_dir, "output directory")->required();
  cmp->add_option("--methods", only, "only these methods (comma separated, any case)")->delimiter(',');

  auto* simc = app.add_subcommand("simulate", "generate an urban-canyon pedestrian scenario in real log formats");
  simc->add_option("--preset", preset, "campus, dense-urban or open-sky");
  simc->add_option("--nav", sim_nav, "RINEX navigation file for the satellites")->check(CLI::ExistingFile)->required();
  simc->add_option("--out", sim_out, "output directory")->required();
  simc->add_option("--seed", seed, "random seed (0 .. 2^64-1)");
  simc->add_option("--duration", duration, "seconds, > 0 and <= 86400 (default: the preset's)");
  ReplayArgs replay;
  simc->add_option("--replay-imu", replay.imu,
                   "replay a real IMU recording (GnssLogger log, GSDC device_imu.csv, plain IMU CSV or walk-imu-rtk CSV): "
                   "its sensor rows go into the log unchanged, GNSS is simulated along --trajectory")
      ->check(CLI::ExistingFile);
  simc->add_option("--trajectory", replay.trajectory,
                   "with --replay-imu: where the recording was walked (RTKLIB .pos or truth CSV); placed in the preset's "
                   "city at the preset's start time")
      ->check(CLI::ExistingFile);
  simc->add_option("--imu-offset", replay.offset,
                   "with --replay-imu: seconds with trajectory time = IMU time + offset (default: estimated from motion "
                   "energy vs speed)");
  simc->add_option("--rotate-deg", replay.rotate, "with --replay-imu: turn the trajectory by this (azimuths grow; default 0)");

  PdrArgs pdr_args;
  auto* pdrc = app.add_subcommand("pdr", "pedestrian dead reckoning alone: the steps of an IMU recording");
  {
    auto* g = pdrc->add_option_group("input");
    g->add_option("--imu", pdr_args.imu,
                  "IMU file: GSDC device_imu.csv, plain CSV (t_s,ax_mps2,...), walk-imu-rtk CSV, or a GnssLogger log")
        ->check(CLI::ExistingFile);
    g->add_option("--log", pdr_args.log, "Android GnssLogger log (its Accel/Gyro/Mag or Uncal* rows)")
        ->check(CLI::ExistingFile);
    g->require_option(1);
  }
  pdrc->add_option("--out", pdr_args.out,
                   "steps CSV, one row per step: t_s (since the first accelerometer sample), gps_week, gps_tow, length_m, "
                   "heading_deg (clockwise from north; from the device axis without a magnetometer), feature (Weinberg "
                   "(a_max - a_min)^(1/4), a in m/s^2: length = K x feature), stationary (0: an accepted step; 1: a "
                   "candidate the pipeline suppressed, e.g. while the phone was still, length 0); in time order")
      ->required();
  pdrc->add_option("--k", pdr_args.k, "Weinberg constant K of eq. (10) (default: the pipeline's)");
  pdrc->add_option("--calibrate-distance", pdr_args.distance,
                   "metres actually walked: print the K that makes the accepted steps add up to it");

  auto* rep = app.add_subcommand("report", "write DIR/report.html from the files of `canyon compare`");
  rep->add_option("dir", report_dir, "directory written by canyon compare")->required()->check(CLI::ExistingDirectory);

  app.set_version_flag("--version", std::string("canyon ") + CANYON_VERSION);
  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) gsdc_companions(run_in, false);
    if (*cmp) gsdc_companions(cmp_in, false);  // without truth: availability, residuals, inter-method distances
    if (*run) {
      if (!stream.on && (!stream.filtered_out.empty() || stream.check_batch || run->count("--smoother") || run->count("--lag") ||
                         run->count("--smoother-iterations") || run->count("--relin-scale") || run->count("--relin-skip")))
        throw Error("--smoother, --lag, --smoother-iterations, --relin-scale, --relin-skip, --filtered-out and --check-batch "
                    "need --stream");
      stream.filtered_given = run->count("--filtered-out") > 0;
      stream.lag_given = run->count("--lag") > 0;
      if (stream.on) return cmd_run_stream(run_in, method, out, format, stream, verbose);
      return cmd_run(run_in, method, out, format, verbose);
    }
    if (*cmp) return cmd_compare(cmp_in, out_dir, only);
    if (*simc && (simc->count("--replay-imu") || simc->count("--trajectory") || simc->count("--imu-offset") ||
                  simc->count("--rotate-deg"))) {
      if (simc->count("--duration")) throw Error("--duration with --replay-imu: the recording and trajectory set the length");
      return cmd_simulate_replay(preset, sim_nav, sim_out, seed, replay);
    }
    if (*simc)
      return cmd_simulate(preset, sim_nav, sim_out, seed,
                          simc->count("--duration") ? std::optional<std::string>(duration) : std::nullopt);
    if (*pdrc) return cmd_pdr(pdr_args);
    if (*rep) {
      report::write_html_report(report_dir);
      std::printf("wrote %s/report.html\n", report_dir.c_str());
      return 0;
    }
  } catch (const std::exception& e) {
    if (isatty(2)) std::fputc('\n', stderr);  // after a progress line
    print_message("error", e.what());
    return 1;
  }
  return 0;
}
