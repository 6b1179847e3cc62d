// SPDX-License-Identifier: MIT
#pragma once
/// \file key.hpp
/// Typed keys. `Key<Position>{17}` names the Position variable with id 17; connecting it to a
/// factor slot that expects a Velocity does not compile. Internally every key is a RawKey: the
/// variable kind's runtime index in the high byte and the user id in the low 56 bits.

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "canyon/core/variable.hpp"
#include "canyon/util/error.hpp"

namespace canyon {

/// The untyped form of a key: kind index (8 bits) | user id (56 bits).
using RawKey = std::uint64_t;

namespace detail {
/// Runtime registry of variable kinds: names for messages and dimensions for checks.
struct KindInfo {
  const char* name;
  int dim;
};
inline std::vector<KindInfo>& kind_registry() {
  static std::vector<KindInfo> kinds;
  return kinds;
}
inline std::mutex& kind_registry_mutex() {
  static std::mutex m;
  return m;
}
template <class V>
std::uint8_t kind_index() {
  static const std::uint8_t index = [] {
    std::lock_guard<std::mutex> lock(kind_registry_mutex());
    auto& kinds = kind_registry();
    if (kinds.size() >= 255) throw Error("canyon: more than 255 variable kinds declared");
    kinds.push_back({V::name(), V::dim});
    return static_cast<std::uint8_t>(kinds.size() - 1);
  }();
  return index;
}
constexpr std::uint64_t kIdMask = (std::uint64_t{1} << 56) - 1;
}  // namespace detail

inline std::uint8_t raw_key_kind(RawKey k) { return static_cast<std::uint8_t>(k >> 56); }
inline std::uint64_t raw_key_id(RawKey k) { return k & detail::kIdMask; }

/// "Position(17)": the kind's name and the user id.
inline std::string key_to_string(RawKey k) {
  const auto& kinds = detail::kind_registry();
  const auto kind = raw_key_kind(k);
  std::string s = kind < kinds.size() ? kinds[kind].name : "Unknown";
  return s + "(" + std::to_string(raw_key_id(k)) + ")";
}

/// A key to a variable of kind V.
template <class V>
struct Key {
  static_assert(is_variable_v<V>, "Key<V>: V must be declared with CANYON_VARIABLE");
  using Variable = V;
  std::uint64_t id = 0;

  constexpr Key() = default;
  constexpr explicit Key(std::uint64_t id_) : id(id_) {}

  RawKey raw() const {
    if (id > detail::kIdMask) throw Error("canyon: key id " + std::to_string(id) + " exceeds 2^56-1");
    return (static_cast<RawKey>(detail::kind_index<V>()) << 56) | id;
  }
  std::string to_string() const { return key_to_string(raw()); }
  friend bool operator==(Key a, Key b) { return a.id == b.id; }
  friend bool operator!=(Key a, Key b) { return a.id != b.id; }
  friend bool operator<(Key a, Key b) { return a.id < b.id; }
};

}  // namespace canyon
