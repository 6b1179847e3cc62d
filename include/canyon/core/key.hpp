// SPDX-License-Identifier: MIT
#pragma once
/// \file key.hpp
/// Typed keys. `Key<Position>{17}` names the Position variable with id 17; connecting it to a
/// factor slot that expects a Velocity does not compile. Internally every key is a RawKey: the
/// variable kind's index in the high byte (from a hash of its name, detail::kind_hash) and the user id in the low 56 bits.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include <canyon/core/variable.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

/// The untyped form of a key: kind index (8 bits) | user id (56 bits).
using RawKey = std::uint64_t;

namespace detail {
/// Runtime registry of variable kinds: names for messages and dimensions for checks.
struct KindInfo {
  const char* name;
  int dim;
};
/// One slot per kind index; a slot is written once, under kind_registry_mutex(), and published by
/// the release store of its name, so key_to_string reads it without the lock.
struct KindSlot {
  std::atomic<const char*> name{nullptr};
  std::atomic<int> dim{0};
};
/// Kind indices 0-254 (255 stays unused: RawKey 2^64 − 1 is a "none" sentinel elsewhere).
inline constexpr std::size_t kMaxKinds = 255;
inline std::array<KindSlot, kMaxKinds>& kind_slots() {
  static std::array<KindSlot, kMaxKinds> slots;
  return slots;
}
inline std::mutex& kind_registry_mutex() {
  static std::mutex m;
  return m;
}
/// The preferred index of a kind: FNV-1a of its name folded to 8 bits (mod 255). It depends on the
/// name only, so a kind's index is the same whatever order the kinds are first used in; two names
/// with the same hash (or two kinds of the same name in different namespaces) take the next free
/// index, the only case where the order of first use matters.
constexpr std::uint8_t kind_hash(const char* name) {
  std::uint32_t h = 2166136261u;
  for (const char* c = name; *c; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 16777619u;
  return static_cast<std::uint8_t>((h ^ (h >> 8) ^ (h >> 16) ^ (h >> 24)) % kMaxKinds);
}
/// Registers `name` (once per kind V, see kind_index) at its hashed index or the next free one.
inline std::uint8_t register_kind(const char* name, int dim) {
  std::lock_guard<std::mutex> lock(kind_registry_mutex());
  auto& slots = kind_slots();
  std::size_t i = kind_hash(name);
  for (std::size_t probe = 0; probe < kMaxKinds; ++probe, i = (i + 1) % kMaxKinds) {
    if (slots[i].name.load(std::memory_order_relaxed) != nullptr) continue;
    slots[i].dim.store(dim, std::memory_order_relaxed);
    slots[i].name.store(name, std::memory_order_release);
    return static_cast<std::uint8_t>(i);
  }
  throw Error("canyon: more than 255 variable kinds declared");
}
/// The registered kind at `index` (name nullptr if none).
inline KindInfo kind_info(std::uint8_t index) {
  if (index >= kMaxKinds) return {nullptr, 0};
  const KindSlot& s = kind_slots()[index];
  const char* name = s.name.load(std::memory_order_acquire);
  return {name, name ? s.dim.load(std::memory_order_relaxed) : 0};
}
template <class V>
std::uint8_t kind_index() {
  static const std::uint8_t index = register_kind(V::name(), V::dim);
  return index;
}
constexpr std::uint64_t kIdMask = (std::uint64_t{1} << 56) - 1;
}  // namespace detail

inline std::uint8_t raw_key_kind(RawKey k) { return static_cast<std::uint8_t>(k >> 56); }
inline std::uint64_t raw_key_id(RawKey k) { return k & detail::kIdMask; }

/// "Position(17)": the kind's name and the user id. Safe to call while other threads register kinds.
inline std::string key_to_string(RawKey k) {
  const char* name = detail::kind_info(raw_key_kind(k)).name;
  std::string s = name ? name : "Unknown";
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
