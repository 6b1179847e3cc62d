// SPDX-License-Identifier: MIT
#pragma once
/// \file track_export.hpp
/// A method's track in the formats other tools read: RTKLIB .pos (rtkplot, pos2kml;
/// methods/track_pos.hpp), KML with time (Google Earth), GPX 1.1 and GeoJSON
/// (methods/track_map_formats.hpp) and NMEA 0183 GGA + RMC (methods/track_nmea.hpp). Each writes one
/// record per epoch that has a position (status ok, motion_only or suspect, the status kept in the
/// record) and none for a no_solution row; KML and GPX cut the track into continuous segments
/// (methods/track_segments.hpp). Heights are WGS-84 ellipsoidal everywhere: no geoid model is
/// applied. canyon's own CSV is in methods/solution_io.hpp.

#include <canyon/methods/track_map_formats.hpp>
#include <canyon/methods/track_nmea.hpp>
#include <canyon/methods/track_pos.hpp>
#include <canyon/methods/track_segments.hpp>
