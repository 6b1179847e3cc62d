// SPDX-License-Identifier: MIT
#pragma once
/// \file canyon.hpp
/// Umbrella header of the whole library, for component canyon::canyon: the engine (core, linear
/// algebra, solvers, smoothers), the GNSS and PDR models, the paper's factors, the readers and
/// writers, the simulator and the methods. Lighter umbrellas take one layer each:
/// canyon/engine.hpp, canyon/gnss.hpp, canyon/pdr.hpp, canyon/io.hpp, canyon/sim.hpp,
/// canyon/factors.hpp, canyon/methods.hpp. Left out: methods/method_config_json.hpp, which needs
/// nlohmann-json (component canyon::methods_json).

#include <canyon/engine.hpp>
#include <canyon/factors.hpp>
#include <canyon/gnss.hpp>
#include <canyon/io.hpp>
#include <canyon/methods.hpp>
#include <canyon/pdr.hpp>
#include <canyon/sim.hpp>
