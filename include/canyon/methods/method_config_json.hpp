// SPDX-License-Identifier: MIT
#pragma once
/// \file method_config_json.hpp
/// The JSON configuration file of the canyon tool: one JSON object of `key: value`, each pair applied
/// through MethodConfig::set (so a key means the same as in `--set key=value`; docs/methods.md lists
/// them). Strings are passed as they are, other values as their JSON text ("0.5", "true"). A
/// `profile` key is applied before the others (it resets them), wherever it is in the object.
///
/// Unlike the core headers this one needs nlohmann-json; only programs that read config files (the
/// tool, the config fuzzer) include it.

#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <canyon/methods/method_config.hpp>
#include <canyon/util/error.hpp>

namespace canyon::methods {

/// The key: value pairs of the JSON object `text`, in the object's order; `name` (the file) prefixes
/// every error. Throws canyon::Error if the text is not JSON, not an object, or gives a key twice.
inline std::vector<std::pair<std::string, std::string>> read_config_json(std::string_view text, const std::string& name) {
  nlohmann::ordered_json j;
  // a key given twice in the object would be applied once, silently: refuse it
  std::set<std::string> seen;
  const auto no_duplicates = [&](int depth, nlohmann::ordered_json::parse_event_t event, nlohmann::ordered_json& parsed) {
    if (event == nlohmann::ordered_json::parse_event_t::key && depth == 1 && !seen.insert(parsed.get<std::string>()).second)
      throw Error(name + ": configuration key '" + parsed.get<std::string>() + "' is given more than once");
    return true;
  };
  try {
    j = nlohmann::ordered_json::parse(text.begin(), text.end(), no_duplicates);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(name + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(name + ": the configuration must be a JSON object of key: value");
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& [k, v] : j.items()) pairs.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
  return pairs;
}

/// Applies the JSON object `text` to `cfg` (MethodConfig::apply: a `profile` key first, wherever it
/// is); `name` (the file) prefixes every error. Throws canyon::Error for what read_config_json
/// refuses, an unknown key or a bad value.
inline void apply_config_json(MethodConfig& cfg, std::string_view text, const std::string& name) {
  const auto pairs = read_config_json(text, name);
  try {
    cfg.apply(pairs);
  } catch (const Error& e) {
    throw Error(name + ": " + e.what());
  }
}

}  // namespace canyon::methods
