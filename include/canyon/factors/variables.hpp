// SPDX-License-Identifier: MIT
#pragma once
/// \file variables.hpp
/// The receiver state of the paper, eq. (2): x_t = (p_t, v_t, δ_t, δ̇_t), as canyon variable kinds.
/// One ClockBias per constellation and epoch (inter-system biases are not assumed), one ClockDrift
/// per epoch (all constellations share the receiver oscillator). Keys are built from the epoch
/// index so every method names its variables the same way.

#include <cstdint>

#include "canyon/core/key.hpp"
#include "canyon/core/variable.hpp"

namespace canyon {

CANYON_VARIABLE(Position, 3, "receiver position, ECEF, m");
CANYON_VARIABLE(Velocity, 3, "receiver velocity, ECEF, m/s");
CANYON_VARIABLE(ClockBias, 1, "receiver clock bias of one constellation, m");
CANYON_VARIABLE(ClockDrift, 1, "receiver clock drift, m/s");

/// Keys of epoch t (0-based index in the trajectory).
inline Key<Position> position_key(std::uint64_t epoch) { return Key<Position>(epoch); }
inline Key<Velocity> velocity_key(std::uint64_t epoch) { return Key<Velocity>(epoch); }
inline Key<ClockDrift> clock_drift_key(std::uint64_t epoch) { return Key<ClockDrift>(epoch); }
/// `system` is the constellation's dense index (0..7): id = 8·epoch + system.
inline Key<ClockBias> clock_bias_key(std::uint64_t epoch, int system) {
  return Key<ClockBias>(epoch * 8 + static_cast<std::uint64_t>(system));
}

}  // namespace canyon
