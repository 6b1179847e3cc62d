// SPDX-License-Identifier: MIT
// Robustness of the readers against damaged input: real files truncated at random points, with
// random bytes overwritten and random lines deleted. Every reader must either succeed or throw
// canyon::Error (ParseError naming file and line); never crash, never throw anything else. Run it
// under -DCANYON_SANITIZE=ON to also catch out-of-bounds reads.

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/gsdc.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/truth.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include "test_data.hpp"

namespace {
using canyon::test::kData;

#ifndef CANYON_ROBUSTNESS_SCALE  // -DCANYON_ROBUSTNESS_SCALE=10 for a longer hunt
#define CANYON_ROBUSTNESS_SCALE 1
#endif

std::string mutate(const std::string& text, std::mt19937& rng) {
  std::string s = text;
  std::uniform_int_distribution<int> kind(0, 3);
  const char alphabet[] = "0123456789 .,-+eE\nxG>#\r\"";
  const int k = kind(rng);
  auto pos = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n ? n - 1 : 0)(rng); };
  if (k == 0 && !s.empty()) {
    s.resize(pos(s.size()));  // truncation anywhere, also inside a line
  } else if (k == 1) {
    for (int i = 0; i < 20 && !s.empty(); ++i) s[pos(s.size())] = alphabet[pos(sizeof alphabet - 1)];
  } else if (k == 2) {
    for (int i = 0; i < 5 && !s.empty(); ++i) {  // delete a line
      const std::size_t p = s.find('\n', pos(s.size()));
      if (p == std::string::npos) break;
      const std::size_t q = s.find('\n', p + 1);
      s.erase(p, q == std::string::npos ? std::string::npos : q - p);
    }
  } else {
    for (int i = 0; i < 5 && !s.empty(); ++i) s.insert(pos(s.size()), 1, alphabet[pos(sizeof alphabet - 1)]);
  }
  return s;
}

// Runs `parse` on `rounds` mutations of `path`; returns how many parsed and how many threw Error.
void hammer(const std::string& path, int rounds, const std::function<void(const std::string&)>& parse) {
  const std::string text = canyon::io::read_text_file(path);
  std::mt19937 rng(12345);
  rounds *= CANYON_ROBUSTNESS_SCALE;
  int ok = 0, errors = 0;
  for (int r = 0; r < rounds; ++r) {
    const std::string m = mutate(text, rng);
    try {
      parse(m);
      ++ok;
    } catch (const canyon::Error&) {
      ++errors;
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << " round " << r << ": non-canyon exception " << e.what();
    }
  }
  EXPECT_EQ(ok + errors, rounds);
  std::printf("[ info ] %s: %d mutations parsed, %d rejected with canyon::Error\n", path.c_str(), ok, errors);
}

std::string temp_file(const std::string& text, const std::string& name) {
  const std::string p = ::testing::TempDir() + "/" + name;
  std::ofstream f(p, std::ios::binary);
  f << text;
  return p;
}

}  // namespace

TEST(Robustness, RinexObsMutations) {
  hammer(kData + "/rtklib-testdata/07590920.05o", 150, [](const std::string& t) { canyon::io::parse_rinex_obs(t, "m.05o"); });
  hammer(kData + "/gsdc-excerpts/android/rinex_obs/pixel6.23o", 150,
         [](const std::string& t) { canyon::io::parse_rinex_obs(t, "m.23o"); });
  hammer(kData + "/gsdc-excerpts/rinex/obs/z_tracking.rnx", 150,
         [](const std::string& t) { canyon::io::parse_rinex_obs(t, "m.rnx"); });
}

TEST(Robustness, AndroidLogMutations) {
  hammer(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_GnssLog.txt", 200, [](const std::string& t) {
    canyon::io::AndroidLogOptions o;
    o.skip_malformed_rows = true;
    canyon::io::parse_android_gnss_log(t, "m.txt", o);
  });
  hammer(kData + "/gsdc-excerpts/android/measurements/pixel6.txt", 60,
         [](const std::string& t) { canyon::io::parse_android_gnss_log(t, "m.txt"); });
}

TEST(Robustness, CsvGsdcAndTruthMutations) {
  hammer(kData + "/gsdc-excerpts/google_decimeter_2022/device_gnss.csv", 100,
         [](const std::string& t) { canyon::io::read_gsdc_device_gnss(temp_file(t, "m_device_gnss.csv")); });
  hammer(kData + "/gsdc-excerpts/google_decimeter_2021/Pixel4_derived.csv", 100,
         [](const std::string& t) { canyon::io::read_gsdc2021_derived(temp_file(t, "m_derived.csv")); });
  hammer(kData + "/gsdc-excerpts/google_decimeter_2022/ground_truth.csv", 100,
         [](const std::string& t) { canyon::io::read_truth(temp_file(t, "m_gt.csv")); });
  hammer(kData + "/google-demo-logs/prsWithPrInMeters.csv", 100, [](const std::string& t) {
    canyon::io::CsvReader csv("m.csv", t);
    while (csv.next())
      for (std::size_t i = 0; i < csv.header().size(); ++i) (void)csv.optional_number(i);
  });
}
