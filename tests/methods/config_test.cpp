// SPDX-License-Identifier: MIT
/// \file config_test.cpp
/// MethodConfig (methods/method_config.hpp) and its JSON file (method_config_json.hpp): every key's
/// range is checked when it is set and the error names the key and the range; numbers are read in
/// the "C" locale and written back shortest round-trip; a key given twice in the JSON is an error.

#include <gtest/gtest.h>

#include <clocale>
#include <string>

#include <canyon/methods/method_config.hpp>
#include <canyon/methods/method_config_json.hpp>

namespace {
using canyon::Error;
using canyon::methods::MethodConfig;

/// The message of the Error `f` throws ("" and a test failure if it does not throw).
template <class F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}
bool mentions(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(MethodConfig, OutOfRangeValuesNameTheKeyAndTheRange) {
  struct Case {
    const char* key;
    const char* value;
    const char* range;
  };
  const Case cases[] = {
      {"elevation_mask_deg", "-100", "in [0, 90]"},
      {"elevation_mask_deg", "200", "in [0, 90]"},
      {"cn0_mask_dbhz", "101", "in [0, 100]"},
      {"cn0_mask_dbhz", "-1", "in [0, 100]"},
      {"cv_sigma_mps", "0", "> 0"},
      {"pdr_sigma2_m2", "-0.1", "> 0"},
      {"doppler_weight_factor", "-10", "> 0"},
      {"pseudorange_sigma_scale", "0", "> 0"},
      {"smm_sigma_mps2", "0", "> 0"},
      {"clock_bias_sigma_m", "-3", "> 0"},
      {"ekf_position_process_sigma_m", "0", "> 0"},
      {"max_iterations", "0", ">= 1"},
      {"max_iterations", "-5", ">= 1"},
      {"relative_cost_tolerance", "-1e-6", ">= 0"},
      {"ekf_innovation_gate_sigma", "-1", ">= 0"},
      {"max_gap_s", "0", "> 0"},
      {"integrity_max_speed_mps", "0", "> 0"},
      {"integrity_chi2_alpha", "1", "in [0, 1)"},
      {"integrity_chi2_alpha", "-0.1", "in [0, 1)"},
  };
  for (const Case& c : cases) {
    MethodConfig cfg;
    const auto before = cfg.to_map();
    const std::string msg = config_error([&] { cfg.set(c.key, c.value); });
    EXPECT_TRUE(mentions(msg, std::string("'") + c.key + "'")) << msg;
    EXPECT_TRUE(mentions(msg, c.range)) << c.key << "=" << c.value << ": " << msg;
    EXPECT_EQ(cfg.to_map(), before) << c.key << ": a refused value changed the configuration";
  }
  // the ends of a closed range are accepted
  MethodConfig cfg;
  cfg.set("elevation_mask_deg", "90");
  cfg.set("elevation_mask_deg", "0");
  cfg.set("integrity_chi2_alpha", "0");
  cfg.set("relative_cost_tolerance", "0");
  EXPECT_EQ(cfg.elevation_mask_deg, 0.0);
}

TEST(MethodConfig, NotANumberAndKernelsAreRefused) {
  MethodConfig cfg;
  for (const char* v : {"nan", "inf", "1e999", "", "1,5", "0x10", "5 ", " 5", "--1"})
    EXPECT_TRUE(mentions(config_error([&] { cfg.set("cv_sigma_mps", v); }), "'cv_sigma_mps'")) << "'" << v << "'";
  for (const char* k : {"cauchy:-1", "cauchy:0", "huber:nan", "tukey:", "none:1", "fancy:1"}) {
    const std::string msg = config_error([&] { cfg.set("kernel", k); });
    EXPECT_TRUE(mentions(msg, "'kernel'")) << msg;
  }
  EXPECT_EQ(cfg.kernel, "cauchy:2");
  cfg.set("kernel", "cauchy:3.5");
  EXPECT_EQ(cfg.robust_kernel().parameter(), 3.5);
  cfg.set("cv_sigma_mps", "+0.25");
  EXPECT_EQ(cfg.cv_sigma_mps, 0.25);
}

TEST(MethodConfig, HeightBandMustBeOrdered) {
  MethodConfig cfg;
  cfg.set("integrity_min_height_m", "10000");  // one key at a time may pass through an unordered band
  cfg.set("integrity_max_height_m", "20000");
  EXPECT_NO_THROW(cfg.validate());
  cfg.set("integrity_max_height_m", "5000");
  const std::string msg = config_error([&] { cfg.validate(); });
  EXPECT_TRUE(mentions(msg, "integrity_min_height_m")) << msg;
  EXPECT_TRUE(mentions(msg, "integrity_max_height_m")) << msg;
}

TEST(MethodConfig, NumbersRoundTripAndIgnoreTheLocale) {
  MethodConfig cfg;
  cfg.set("relative_cost_tolerance", "1e-7");
  cfg.set("cv_sigma_mps", "0.1");
  cfg.set("max_gap_s", "12345.678901234567");
  const auto m = cfg.to_map();
  EXPECT_EQ(m.at("relative_cost_tolerance"), "1e-07");
  EXPECT_EQ(m.at("cv_sigma_mps"), "0.1");
  // every double key reads back to the same value (apply: `profile`, which resets the others, first)
  MethodConfig back;
  back.apply({m.begin(), m.end()});
  EXPECT_EQ(back.to_map(), m);
  EXPECT_EQ(back.relative_cost_tolerance, 1e-7);
  EXPECT_EQ(back.max_gap_s, 12345.678901234567);
  // a locale with a decimal comma does not change what "0.5" means (std::stod would stop at '.')
  if (std::setlocale(LC_ALL, "de_DE.UTF-8") || std::setlocale(LC_ALL, "fr_FR.UTF-8")) {
    MethodConfig de;
    de.set("cv_sigma_mps", "0.5");
    EXPECT_EQ(de.cv_sigma_mps, 0.5);
    EXPECT_EQ(de.to_map().at("cv_sigma_mps"), "0.5");
    std::setlocale(LC_ALL, "C");
  }
}

TEST(MethodConfigJson, DuplicatedKeysAreAnError) {
  MethodConfig cfg;
  const std::string msg =
      config_error([&] { apply_config_json(cfg, R"({"cv_sigma_mps": 0.4, "cv_sigma_mps": 0.6})", "cfg.json"); });
  EXPECT_TRUE(mentions(msg, "cfg.json")) << msg;
  EXPECT_TRUE(mentions(msg, "'cv_sigma_mps' is given more than once")) << msg;
  // distinct keys are applied
  MethodConfig ok;
  apply_config_json(ok, R"({"cv_sigma_mps": 0.4, "max_gap_s": 20})", "cfg.json");
  EXPECT_EQ(ok.cv_sigma_mps, 0.4);
  EXPECT_EQ(ok.max_gap_s, 20.0);
}

TEST(MethodConfigJson, RangeErrorsNameTheFileAndTheKey) {
  MethodConfig cfg;
  const std::string msg = config_error([&] { apply_config_json(cfg, R"({"max_iterations": 0})", "cfg.json"); });
  EXPECT_TRUE(mentions(msg, "cfg.json: ")) << msg;
  EXPECT_TRUE(mentions(msg, "'max_iterations'")) << msg;
  EXPECT_TRUE(mentions(msg, ">= 1")) << msg;
}

}  // namespace
