// SPDX-License-Identifier: MIT
// Front-end speed: reading RINEX observation files and computing every satellite state.
//   rinex_obs_read/pixel5 : the GSDC Pixel 5 drive (RINEX 3.03, 1985 epochs)
//   rinex_obs_read/1h     : one hour at 1 Hz of multi-GNSS multi-frequency data (the Nagoya 5-min
//                           file concatenated 12 times, 41.8 MB)
//   satellite_states/1h   : 3600 epochs x every satellite of the Nagoya nav (store lookup,
//                           transmit-time iteration, orbit and clock)
#include <cstdio>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include <canyon/gnss/satellite_state.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>

using namespace canyon;

namespace {
std::string xz_text(const std::string& path) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(("xz -dc '" + path + "'").c_str(), "r"), pclose);
  if (!p) return out;
  char buf[1 << 16];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  return out;
}

void bm_read(benchmark::State& state, std::string file, int repeat) {
  const std::string one = xz_text(std::string(CANYON_DATA_DIR) + "/" + file);
  if (one.empty()) {
    state.SkipWithError("cannot decompress the data file (xz missing?)");
    return;
  }
  // Repeat the epochs (not the header) `repeat` times.
  std::string text = one;
  const auto body = one.find("END OF HEADER");
  const std::string epochs = one.substr(one.find('\n', body) + 1);
  for (int k = 1; k < repeat; ++k) text += epochs;
  std::size_t signals = 0;
  for (auto _ : state) {
    const io::RinexObsFile f = io::parse_rinex_obs(text, file);
    signals = f.log.signals.size();
    benchmark::DoNotOptimize(signals);
  }
  state.counters["measurements"] = static_cast<double>(signals);
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
}

void bm_satellite_states(benchmark::State& state) {
  const io::RinexNavData nav = io::read_rinex_nav(std::string(CANYON_DATA_DIR) + "/nagoya-septentrio-static/base.nav");
  const gnss::GpsTime t0 = gnss::GpsTime::from_calendar(2024, 6, 24, 8, 0, 0.0);
  std::vector<gnss::SatId> sats;
  for (int k = 0; k < gnss::kNumSatSlots; ++k) {
    const gnss::SatId s = gnss::sat_from_dense_index(k);
    if (nav.ephemerides.find(s, t0)) sats.push_back(s);
  }
  long n = 0;
  for (auto _ : state) {
    n = 0;
    double sink = 0;
    for (int sec = 0; sec < 3600; ++sec) {
      const gnss::GpsTime t = t0 + static_cast<double>(sec);
      for (const gnss::SatId s : sats)
        if (const auto st = gnss::satellite_state(nav.ephemerides, s, t, 2.2e7, gnss::Band::L1)) {
          sink += st->position_m.x();
          ++n;
        }
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["states"] = static_cast<double>(n);
  state.counters["satellites"] = static_cast<double>(sats.size());
}

const int kRegistered = [] {
  benchmark::RegisterBenchmark("rinex_obs_read/pixel5", bm_read, std::string("gsdc2021-pixel5/Pixel5_GnssLog.21o.xz"), 1)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("rinex_obs_read/1h", bm_read, std::string("nagoya-septentrio-static/rover.obs.xz"), 12)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("satellite_states/1h", bm_satellite_states)->Unit(benchmark::kMillisecond);
  return 0;
}();
}  // namespace
