// SPDX-License-Identifier: MIT
#pragma once
/// \file constants.hpp
/// Physical and per-constellation constants of the GNSS models: speed of light, Earth rotation
/// rate and gravitational constant as each ICD defines them (they differ in the last digits and the
/// broadcast orbits are only consistent with their own values), carrier frequencies and wavelengths.

#include <cstdint>
#include <optional>

#include <canyon/gnss/satellite.hpp>

namespace canyon::gnss {

inline constexpr double kPi = 3.1415926535897932;  ///< IS-GPS-200 uses this exact value of pi
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kSpeedOfLight_mps = 299792458.0;

// ---- Earth models of the ICDs ----
/// GPS / QZSS / IRNSS (IS-GPS-200 Table 30-II, WGS-84).
inline constexpr double kGpsMu_m3ps2 = 3.986005e14;
inline constexpr double kGpsOmegaE_radps = 7.2921151467e-5;
/// Galileo (OS SIS ICD §5.1.1, GTRF).
inline constexpr double kGalMu_m3ps2 = 3.986004418e14;
inline constexpr double kGalOmegaE_radps = 7.2921151467e-5;
/// BeiDou (BDS-SIS-ICD-B1I §5.2.4, CGCS2000).
inline constexpr double kBdsMu_m3ps2 = 3.986004418e14;
inline constexpr double kBdsOmegaE_radps = 7.2921150e-5;
/// GLONASS (ICD 5.1 §3.1.3 / Table 3.2, PZ-90.11).
inline constexpr double kGloMu_m3ps2 = 3.9860044e14;
inline constexpr double kGloOmegaE_radps = 7.292115e-5;
inline constexpr double kGloA_m = 6378136.0;  ///< PZ-90 semi-major axis
inline constexpr double kGloJ2 = 1.0826257e-3;  ///< second zonal harmonic (C20 = -J2)

/// Relativistic clock constant F = -2 sqrt(mu) / c^2 (IS-GPS-200 §20.3.3.3.3.1), s/m^(1/2).
inline constexpr double kGpsF = -4.442807633e-10;
inline constexpr double kGalF = -4.442807309e-10;  ///< Galileo OS SIS ICD §5.1.4
inline constexpr double kBdsF = -4.442807309e-10;  ///< BDS-SIS-ICD §5.2.4.10

/// Earth rotation rate used for the Sagnac correction of a system's broadcast orbits.
constexpr double earth_rotation_rate(System s) noexcept {
  switch (s) {
    case System::BeiDou: return kBdsOmegaE_radps;
    case System::GLONASS: return kGloOmegaE_radps;
    default: return kGpsOmegaE_radps;
  }
}
constexpr double gravitational_constant(System s) noexcept {
  switch (s) {
    case System::Galileo: return kGalMu_m3ps2;
    case System::BeiDou: return kBdsMu_m3ps2;
    case System::GLONASS: return kGloMu_m3ps2;
    default: return kGpsMu_m3ps2;
  }
}

// ---- carriers (Hz) ----
inline constexpr double kFreqL1_hz = 1575.42e6;   ///< GPS L1, Galileo E1, QZSS L1, BeiDou B1C, SBAS L1
inline constexpr double kFreqL2_hz = 1227.60e6;   ///< GPS L2
inline constexpr double kFreqL5_hz = 1176.45e6;   ///< GPS L5, Galileo E5a, BeiDou B2a, QZSS L5, NavIC L5
inline constexpr double kFreqE5b_hz = 1207.14e6;  ///< Galileo E5b, BeiDou B2I/B2b
inline constexpr double kFreqE6_hz = 1278.75e6;   ///< Galileo E6
inline constexpr double kFreqB1I_hz = 1561.098e6;  ///< BeiDou B1I
inline constexpr double kFreqB3I_hz = 1268.52e6;   ///< BeiDou B3I
inline constexpr double kFreqG1_hz = 1602.0e6;     ///< GLONASS G1 FDMA centre (k = 0)
inline constexpr double kFreqG1Step_hz = 0.5625e6;  ///< GLONASS G1 channel spacing
inline constexpr double kFreqG2_hz = 1246.0e6;
inline constexpr double kFreqG2Step_hz = 0.4375e6;

/// GLONASS G1 carrier of frequency channel k (-7..+6): 1602 MHz + k * 562.5 kHz (GLONASS ICD §3.3.1.4).
constexpr double glonass_g1_frequency_hz(int k) noexcept { return kFreqG1_hz + k * kFreqG1Step_hz; }
constexpr double glonass_g2_frequency_hz(int k) noexcept { return kFreqG2_hz + k * kFreqG2Step_hz; }
constexpr double wavelength_m(double frequency_hz) noexcept { return kSpeedOfLight_mps / frequency_hz; }

/// A carrier band of a signal; together with the system it fixes the frequency and the group delay.
enum class Band : std::uint8_t { L1, L2, L5, E1, E5a, E5b, E6, B1I, B2I, B3I, B1C, B2a, G1, G2 };

/// Carrier frequency of `band`; `glonass_channel` is used for G1/G2 only.
constexpr double band_frequency_hz(Band b, int glonass_channel = 0) noexcept {
  switch (b) {
    case Band::L1: case Band::E1: case Band::B1C: return kFreqL1_hz;
    case Band::L2: return kFreqL2_hz;
    case Band::L5: case Band::E5a: case Band::B2a: return kFreqL5_hz;
    case Band::E5b: case Band::B2I: return kFreqE5b_hz;
    case Band::E6: return kFreqE6_hz;
    case Band::B1I: return kFreqB1I_hz;
    case Band::B3I: return kFreqB3I_hz;
    case Band::G1: return glonass_g1_frequency_hz(glonass_channel);
    case Band::G2: return glonass_g2_frequency_hz(glonass_channel);
  }
  return kFreqL1_hz;
}

/// Band of a RINEX 3 observation code's band digit (RINEX 3.05 §5.1, Tables 4-10; BeiDou with the
/// 3.02+ numbering: '2' = B1I, '1' = B1C, '5' = B2a, '7' = B2I/B2b, '6' = B3I). Nothing if unknown.
constexpr std::optional<Band> band_from_rinex(System s, char band_digit) noexcept {
  switch (s) {
    case System::GPS:
    case System::QZSS:
      if (band_digit == '1') return Band::L1;
      if (band_digit == '2') return Band::L2;
      if (band_digit == '5') return Band::L5;
      return std::nullopt;
    case System::GLONASS:
      if (band_digit == '1') return Band::G1;
      if (band_digit == '2') return Band::G2;
      return std::nullopt;
    case System::Galileo:
      if (band_digit == '1') return Band::E1;
      if (band_digit == '5') return Band::E5a;
      if (band_digit == '7') return Band::E5b;
      if (band_digit == '6') return Band::E6;
      return std::nullopt;
    case System::BeiDou:
      if (band_digit == '2') return Band::B1I;
      if (band_digit == '1') return Band::B1C;
      if (band_digit == '5') return Band::B2a;
      if (band_digit == '7') return Band::B2I;
      if (band_digit == '6') return Band::B3I;
      return std::nullopt;
    case System::SBAS:
      if (band_digit == '1') return Band::L1;
      if (band_digit == '5') return Band::L5;
      return std::nullopt;
    case System::IRNSS:
      if (band_digit == '5') return Band::L5;
      return std::nullopt;
  }
  return std::nullopt;
}

inline constexpr double kLambdaL1_m = kSpeedOfLight_mps / kFreqL1_hz;
inline constexpr double kLambdaL5_m = kSpeedOfLight_mps / kFreqL5_hz;
inline constexpr double kLambdaB1I_m = kSpeedOfLight_mps / kFreqB1I_hz;

}  // namespace canyon::gnss
