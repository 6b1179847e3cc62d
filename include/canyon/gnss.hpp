// SPDX-License-Identifier: MIT
#pragma once
/// \file gnss.hpp
/// The GNSS models: time, frames, constants, ephemerides, atmospheric corrections, the range model
/// and single-point positioning (gnss/). Component canyon::gnss (Eigen only).

#include <canyon/gnss/constants.hpp>
#include <canyon/gnss/ephemeris.hpp>
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/frames.hpp>
#include <canyon/gnss/glonass_ephemeris.hpp>
#include <canyon/gnss/ionosphere.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/pseudorange_model.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/satellite_state.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/gnss/troposphere.hpp>
#include <canyon/gnss/weighting.hpp>
