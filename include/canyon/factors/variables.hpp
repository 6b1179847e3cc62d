// SPDX-License-Identifier: MIT
#pragma once
/// \file variables.hpp
/// The receiver state of the paper, eq. (2): x_t = (p_t, v_t, δ_t, δ̇_t), as canyon variable kinds.
/// One ClockBias per constellation and epoch (inter-system biases are not assumed), one ClockDrift
/// per epoch (all constellations share the receiver oscillator). Keys are built from the epoch
/// index so every method names its variables the same way.
///
/// The PDR calibration (pdr_calibration_factor.hpp) adds two scalar variables per block of epochs:
/// the stride scale (multiplies every PDR step length) and the heading offset (adds to every PDR
/// step heading). Their keys are built from the block index.

#include <cstdint>

#include <canyon/core/key.hpp>
#include <canyon/core/variable.hpp>

namespace canyon {

CANYON_VARIABLE(Position, 3, "receiver position, ECEF, m");
CANYON_VARIABLE(Velocity, 3, "receiver velocity, ECEF, m/s");
CANYON_VARIABLE(ClockBias, 1, "receiver clock bias of one constellation, m");
CANYON_VARIABLE(ClockDrift, 1, "receiver clock drift, m/s");
CANYON_VARIABLE(StrideScale, 1, "PDR stride scale: true step length / PDR step length, dimensionless");
CANYON_VARIABLE(HeadingOffset, 1, "PDR heading offset: true course − PDR heading, rad (clockwise from North)");

/// Keys of epoch t (0-based index in the trajectory).
inline Key<Position> position_key(std::uint64_t epoch) { return Key<Position>(epoch); }
inline Key<Velocity> velocity_key(std::uint64_t epoch) { return Key<Velocity>(epoch); }
inline Key<ClockDrift> clock_drift_key(std::uint64_t epoch) { return Key<ClockDrift>(epoch); }
/// `system` is the constellation's dense index (0..7): id = 8·epoch + system.
inline Key<ClockBias> clock_bias_key(std::uint64_t epoch, int system) {
  return Key<ClockBias>(epoch * 8 + static_cast<std::uint64_t>(system));
}
/// Keys of the PDR calibration block b (0-based index of the block of epochs it covers).
inline Key<StrideScale> stride_scale_key(std::uint64_t block) { return Key<StrideScale>(block); }
inline Key<HeadingOffset> heading_offset_key(std::uint64_t block) { return Key<HeadingOffset>(block); }

}  // namespace canyon
