// SPDX-License-Identifier: MIT
#pragma once
/// \file satellite.hpp
/// GNSS constellations and satellite identifiers. A `SatId` holds the system and the RINEX 3
/// satellite number ("G05", "R12", "E30", "C19", "J02" = QZSS PRN 194, "S23" = SBAS PRN 123,
/// "I05"). `dense_index` maps every valid SatId to 0..kNumSatSlots-1 so that per-satellite tables
/// can be plain vectors (no map lookups in hot loops).

#include <array>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace canyon::gnss {

enum class System : std::uint8_t { GPS, GLONASS, Galileo, BeiDou, QZSS, SBAS, IRNSS };

inline constexpr int kNumSystems = 7;

/// RINEX 3 system letter.
constexpr char system_char(System s) noexcept {
  constexpr char chars[kNumSystems] = {'G', 'R', 'E', 'C', 'J', 'S', 'I'};
  return chars[static_cast<int>(s)];
}

/// Inverse of system_char; accepts lower case too. Nothing for unknown letters.
constexpr std::optional<System> system_from_char(char c) noexcept {
  switch (c) {
    case 'G': case 'g': return System::GPS;
    case 'R': case 'r': return System::GLONASS;
    case 'E': case 'e': return System::Galileo;
    case 'C': case 'c': return System::BeiDou;
    case 'J': case 'j': return System::QZSS;
    case 'S': case 's': return System::SBAS;
    case 'I': case 'i': return System::IRNSS;
    default: return std::nullopt;
  }
}

constexpr const char* system_name(System s) noexcept {
  constexpr const char* names[kNumSystems] = {"GPS", "GLONASS", "Galileo", "BeiDou", "QZSS", "SBAS", "IRNSS"};
  return names[static_cast<int>(s)];
}

/// Largest RINEX satellite number per system (GPS 32, GLONASS slots incl. spares 32, Galileo 36,
/// BeiDou 63, QZSS J01-J10, SBAS S20-S58 i.e. PRN 120-158, NavIC 14).
inline constexpr std::array<int, kNumSystems> kMaxSatNumber = {32, 32, 36, 63, 10, 58, 14};

namespace detail {
constexpr std::array<int, kNumSystems + 1> sat_slot_offsets() noexcept {
  std::array<int, kNumSystems + 1> o{};
  for (int i = 0; i < kNumSystems; ++i) o[i + 1] = o[i] + kMaxSatNumber[i];
  return o;
}
inline constexpr std::array<int, kNumSystems + 1> kSatSlotOffset = sat_slot_offsets();
}  // namespace detail

/// Number of dense satellite slots over all systems.
inline constexpr int kNumSatSlots = detail::kSatSlotOffset[kNumSystems];

/// A satellite: system + RINEX 3 satellite number (1-based).
struct SatId {
  System system = System::GPS;
  int prn = 0;

  constexpr bool valid() const noexcept {
    return prn >= 1 && prn <= kMaxSatNumber[static_cast<int>(system)];
  }
  /// "G05", "C19", "S23".
  std::string to_string() const {
    std::string s(3, '0');
    s[0] = system_char(system);
    const int p = prn < 0 ? 0 : prn % 100;
    s[1] = static_cast<char>('0' + p / 10);
    s[2] = static_cast<char>('0' + p % 10);
    return s;
  }
  friend constexpr bool operator==(SatId a, SatId b) noexcept { return a.system == b.system && a.prn == b.prn; }
  friend constexpr bool operator!=(SatId a, SatId b) noexcept { return !(a == b); }
  friend constexpr bool operator<(SatId a, SatId b) noexcept {
    return a.system != b.system ? a.system < b.system : a.prn < b.prn;
  }
  friend constexpr bool operator>(SatId a, SatId b) noexcept { return b < a; }
  friend constexpr bool operator<=(SatId a, SatId b) noexcept { return !(b < a); }
  friend constexpr bool operator>=(SatId a, SatId b) noexcept { return !(a < b); }
};

/// Dense index in [0, kNumSatSlots) of a valid satellite, -1 if invalid.
constexpr int dense_index(SatId s) noexcept {
  return s.valid() ? detail::kSatSlotOffset[static_cast<int>(s.system)] + s.prn - 1 : -1;
}
/// Inverse of dense_index (precondition: 0 <= i < kNumSatSlots).
constexpr SatId sat_from_dense_index(int i) noexcept {
  int sys = 0;
  while (sys + 1 < kNumSystems && i >= detail::kSatSlotOffset[sys + 1]) ++sys;
  return SatId{static_cast<System>(sys), i - detail::kSatSlotOffset[sys] + 1};
}

/// Parse "G05", "G 5", "G5" (also RINEX 2 style " 5" = GPS when `default_system` is given).
/// Converts SBAS PRN 120-158 and QZSS PRN 193-202 to RINEX numbers. Nothing if malformed.
inline std::optional<SatId> parse_sat_id(std::string_view text,
                                         std::optional<System> default_system = std::nullopt) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\r' || text.back() == '\n')) text.remove_suffix(1);
  if (text.empty()) return std::nullopt;
  std::optional<System> sys;
  if (std::isdigit(static_cast<unsigned char>(text.front()))) {
    sys = default_system;
  } else {
    sys = system_from_char(text.front());
    text.remove_prefix(1);
  }
  if (!sys) return std::nullopt;
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  if (text.empty() || text.size() > 3) return std::nullopt;
  int n = 0;
  for (char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    n = n * 10 + (c - '0');
  }
  if (*sys == System::SBAS && n >= 100) n -= 100;
  if (*sys == System::QZSS && n >= 193) n -= 192;
  SatId id{*sys, n};
  if (!id.valid()) return std::nullopt;
  return id;
}

/// Satellite from a system and an Android/ICD "svid" (SBAS 120-158, QZSS 193-202 accepted).
constexpr std::optional<SatId> sat_from_svid(System sys, int svid) noexcept {
  int n = svid;
  if (sys == System::SBAS && n >= 100) n -= 100;
  if (sys == System::QZSS && n >= 193) n -= 192;
  const SatId id{sys, n};
  if (!id.valid()) return std::nullopt;
  return id;
}

}  // namespace canyon::gnss

template <>
struct std::hash<canyon::gnss::SatId> {
  std::size_t operator()(canyon::gnss::SatId s) const noexcept {
    return std::hash<int>{}(static_cast<int>(s.system) * 256 + s.prn);
  }
};
