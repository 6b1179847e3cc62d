// SPDX-License-Identifier: MIT
/// \file spp_compare.cpp
/// canyon's SPP on one bundled dataset, and optionally RTKLIB's rnx2rtkp solution of the same
/// observations, against the dataset's reference (compare_rnx2rtkp.sh drives it).
///
///   spp_compare <dataset> [--pos rnx2rtkp.pos] [--write-rinex out.obs] [--csv canyon.csv]
///
/// Prints one line per solver: availability, horizontal RMSE / mean / max / 95 % (m), vertical RMSE,
/// and canyon's status counts. --write-rinex writes the dataset's observations (Android logs) as a
/// minimal RINEX 3.03 file (C1C/D1C/S1C-type records of the L1-band codes) for rnx2rtkp.

#include "spp_datasets.hpp"

#include <canyon/io/spp_csv.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace {

using namespace canyon;

void print_stats(const char* who, const spp_test::Dataset& d, const spp_test::ErrorStats& s) {
  std::printf("%-19s %-24s epochs %5zu  solutions %5zu  eligible(>=4 usable) %5zu  hRMSE %8.2f  hmean %8.2f  hmax %8.2f  h95 %8.2f  vRMSE %8.2f\n",
              who, d.name.c_str(), s.epochs, s.with_solution, s.eligible, s.h_rmse_m, s.h_mean_m, s.h_max_m,
              s.h_p95_m, s.v_rmse_m);
}

/// Minimal RINEX 3.03 observation writer: every signal of the log with its pseudorange, Doppler,
/// C/N0 as C<bc>/D<bc>/S<bc> (bc = band + attribute). Enough for rnx2rtkp's single mode.
void write_rinex3(const gnss::ObservationLog& log, const Eigen::Vector3d& approx, const std::string& path) {
  std::map<gnss::System, std::set<gnss::SignalCode>> codes;
  for (const auto& s : log.signals) codes[s.sat.system].insert(s.code);
  std::ofstream f(path);
  auto hdr = [&](const std::string& body, const char* label) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%-60.60s%-20s\n", body.c_str(), label);
    f << buf;
  };
  hdr("     3.03           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
  hdr("canyon spp_compare", "PGM / RUN BY / DATE");
  hdr("ANDROID", "MARKER NAME");
  char b[128];
  std::snprintf(b, sizeof b, "%14.4f%14.4f%14.4f", approx.x(), approx.y(), approx.z());
  hdr(b, "APPROX POSITION XYZ");
  for (const auto& [sys, set] : codes) {
    std::string line;
    std::snprintf(b, sizeof b, "%c  %3zu", gnss::system_char(sys), set.size() * 3);
    line = b;
    int n = 0;
    for (const auto& c : set) {
      for (char k : {'C', 'D', 'S'}) {
        if (n == 13) {
          hdr(line, "SYS / # / OBS TYPES");
          line = "      ";
          n = 0;
        }
        line += ' ';
        line += k;
        line += c.band;
        line += c.attribute;
        ++n;
      }
    }
    hdr(line, "SYS / # / OBS TYPES");
  }
  const gnss::Calendar c0 = log.epochs.front().time.to_calendar();
  std::snprintf(b, sizeof b, "%6d%6d%6d%6d%6d%13.7f     GPS", c0.year, c0.month, c0.day, c0.hour, c0.minute, c0.second);
  hdr(b, "TIME OF FIRST OBS");
  hdr("", "END OF HEADER");
  for (std::size_t e = 0; e < log.size(); ++e) {
    const auto sig = log.signals_of(e);
    std::map<gnss::SatId, std::vector<const gnss::SignalObservation*>> by_sat;
    for (const auto& s : sig) by_sat[s.sat].push_back(&s);
    const gnss::Calendar c = log.epochs[e].time.to_calendar();
    std::snprintf(b, sizeof b, "> %4d %02d %02d %02d %02d%11.7f  0%3zu\n", c.year, c.month, c.day, c.hour, c.minute,
                  c.second, by_sat.size());
    f << b;
    for (const auto& [sat, list] : by_sat) {
      f << sat.to_string();
      for (const auto& code : codes[sat.system]) {
        const gnss::SignalObservation* o = nullptr;
        for (auto* x : list)
          if (x->code == code) o = x;
        const double vals[3] = {o ? o->pseudorange_m : NAN, o ? -o->range_rate_mps() / o->wavelength_m() : NAN,
                                o ? o->cn0_dbhz : NAN};
        for (double v : vals) {
          if (std::isfinite(v) && std::fabs(v) < 1e10) {
            std::snprintf(b, sizeof b, "%14.3f  ", v);
            f << b;
          } else {
            f << "                ";
          }
        }
      }
      f << '\n';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: spp_compare <dataset> [--pos file.pos] [--write-rinex out.obs] [--csv out.csv]\n");
    for (const auto& n : spp_test::dataset_names()) std::fprintf(stderr, "  %s\n", n.c_str());
    return 2;
  }
  try {
    const spp_test::Dataset d = spp_test::load_dataset(argv[1]);
    std::string pos, rinex, csv;
    for (int i = 2; i + 1 < argc; i += 2) {
      const std::string a = argv[i];
      if (a == "--pos") pos = argv[i + 1];
      else if (a == "--write-rinex") rinex = argv[i + 1];
      else if (a == "--csv") csv = argv[i + 1];
    }
    if (!rinex.empty()) {
      write_rinex3(d.log, *d.truth(d.log.epochs.front().time), rinex);
      return 0;
    }
    const gnss::SppSettings s = spp_test::settings_for(d);
    const auto res = gnss::solve_spp(d.log, d.nav.ephemerides, s);
    print_stats("canyon", d, spp_test::evaluate(d, res));
    print_stats("canyon-ok", d, spp_test::evaluate(d, res, true));
    std::map<std::string, int> status;
    for (const auto& r : res) ++status[gnss::to_string(r.status)];
    std::printf("          statuses:");
    for (const auto& [k, v] : status) std::printf("  %s %d", k.c_str(), v);
    std::printf("\n");
    if (!csv.empty()) io::write_spp_csv(csv, res);
    if (!pos.empty()) {
      const io::PosFile pf = io::read_rtklib_pos(pos);
      print_stats("rnx2rtkp", d, spp_test::evaluate_pos(d, pf));
      // Same epochs: those where both rnx2rtkp and canyon (all positions / checked ones) have one.
      for (bool checked : {false, true}) {
        std::set<long long> c, both;
        for (const auto& r : res)
          if (checked ? r.passed_checks() : r.has_position()) c.insert(spp_test::epoch_key(r.time));
        for (const auto& r : pf.records)
          if (c.count(spp_test::epoch_key(r.t))) both.insert(spp_test::epoch_key(r.t));
        print_stats(checked ? "common-ok:canyon" : "common:canyon", d, spp_test::evaluate(d, res, checked, &both));
        print_stats(checked ? "common-ok:rnx2rtkp" : "common:rnx2rtkp", d, spp_test::evaluate_pos(d, pf, &both));
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spp_compare: %s\n", e.what());
    return 1;
  }
  return 0;
}
