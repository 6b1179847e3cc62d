// SPDX-License-Identifier: MIT
#pragma once
/// \file factors.hpp
/// Umbrella header of the paper's factors (the layer that joins the engine to the GNSS and PDR
/// models), with the engine they are solved by. Component canyon::factors.

#include <canyon/engine.hpp>
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/motion_factors.hpp>
#include <canyon/factors/pdr_calibration_factor.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
#include <canyon/factors/variables.hpp>
