// SPDX-License-Identifier: MIT
#pragma once
/// \file ephemeris.hpp
/// Umbrella header for broadcast ephemerides: Keplerian (GPS/QZSS/Galileo/BeiDou/NavIC), GLONASS,
/// the ephemeris store and the satellite state at signal transmission.

#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/glonass_ephemeris.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/satellite_state.hpp>
