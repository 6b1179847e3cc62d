// SPDX-License-Identifier: MIT
#pragma once
/// \file sim.hpp
/// The urban-canyon pedestrian simulator and the replay of a real IMU recording with simulated
/// GNSS (sim/). Component canyon::sim (Eigen only).

#include <canyon/sim/simulator.hpp>
#include <canyon/sim/replay.hpp>
