// SPDX-License-Identifier: MIT
#pragma once
/// \file track_map_formats.hpp
/// A method's track for map viewers: KML with time (Google Earth; KML 2.2 and its gx extension),
/// GPX 1.1 (GPS tools, sports and mapping applications) and GeoJSON. KML and GPX carry one track
/// segment per continuous piece of the track (track_segments); every point carries its time and
/// status. Heights are WGS-84 ellipsoidal (no geoid model), and say so in the files.

#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <canyon/gnss/frames.hpp>
#include <canyon/methods/detail/track_text.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/track_segments.hpp>

namespace canyon::methods {

namespace detail {
/// A value for a KML array or a GPX element: "%.3f", or nothing where it is not finite.
inline const char* optional_value(double v, char (&buf)[32]) {
  if (!std::isfinite(v)) return "";
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

/// One `gx:Track` of the rows of `seg`: a `<when>` (UTC) and a `<gx:coord>` (lon lat height) per
/// epoch, and the per-epoch status, sigma_h_m, sigma_up_m and num_sats as ExtendedData arrays of
/// the schema "canyon_epoch" (Google Earth shows them beside the time slider).
inline void write_kml_gx_track(std::ofstream& f, const std::vector<EpochSolution>& sol, const TrackSegment& seg) {
  char buf[128], when[64], v[32];
  f << "<gx:Track>\n";
  for (std::size_t k = seg.begin; k < seg.end; ++k) {
    format_iso_utc_ms(sol[k].time, when);
    f << "<when>" << when << "</when>\n";
  }
  for (std::size_t k = seg.begin; k < seg.end; ++k) {
    const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[k].position_ecef_m);
    std::snprintf(buf, sizeof buf, "<gx:coord>%.9f %.9f %.3f</gx:coord>\n", rad_to_deg(g.lon_rad), rad_to_deg(g.lat_rad),
                  g.height_m);
    f << buf;
  }
  f << "<ExtendedData><SchemaData schemaUrl=\"#canyon_epoch\">\n<gx:SimpleArrayData name=\"status\">";
  for (std::size_t k = seg.begin; k < seg.end; ++k) f << "<gx:value>" << to_string(sol[k].status) << "</gx:value>";
  f << "</gx:SimpleArrayData>\n<gx:SimpleArrayData name=\"sigma_h_m\">";
  for (std::size_t k = seg.begin; k < seg.end; ++k) f << "<gx:value>" << optional_value(sol[k].sigma_h_m, v) << "</gx:value>";
  f << "</gx:SimpleArrayData>\n<gx:SimpleArrayData name=\"sigma_up_m\">";
  for (std::size_t k = seg.begin; k < seg.end; ++k)
    f << "<gx:value>" << optional_value(sol[k].sigma_up_m(), v) << "</gx:value>";
  f << "</gx:SimpleArrayData>\n<gx:SimpleArrayData name=\"num_sats\">";
  for (std::size_t k = seg.begin; k < seg.end; ++k) f << "<gx:value>" << sol[k].num_sats << "</gx:value>";
  f << "</gx:SimpleArrayData>\n</SchemaData></ExtendedData>\n</gx:Track>\n";
}

/// The segments again as plain LineStrings (KML 2.2 without gx; a segment of one point has no line).
inline void write_kml_line_strings(std::ofstream& f, const std::vector<EpochSolution>& sol,
                                   const std::vector<TrackSegment>& segs) {
  char buf[96];
  for (const TrackSegment& seg : segs) {
    if (seg.size() < 2) continue;
    f << "<LineString><tessellate>1</tessellate><coordinates>\n";
    for (std::size_t k = seg.begin; k < seg.end; ++k) {
      const gnss::Geodetic g = gnss::ecef_to_geodetic(sol[k].position_ecef_m);
      std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.3f\n", rad_to_deg(g.lon_rad), rad_to_deg(g.lat_rad), g.height_m);
      f << buf;
    }
    f << "</coordinates></LineString>\n";
  }
}

inline constexpr const char* kHeightNote =
    "Heights are WGS-84 ellipsoidal heights in metres (no geoid model applied).";
}  // namespace detail

/// KML 2.2: a Placemark `name` holding a gx:MultiTrack with one gx:Track per continuous segment
/// (track_segments with `max_gap_s`; times UTC to the millisecond, per-epoch status, sigma_h_m,
/// sigma_up_m and num_sats as ExtendedData), and a Placemark "`name` (line)" with the same segments
/// as LineStrings for viewers without the gx extension. Both are clamped to the ground (the heights
/// are ellipsoidal, not above sea level).
inline void write_solution_kml(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& name,
                               double max_gap_s = std::numeric_limits<double>::quiet_NaN()) {
  const std::vector<TrackSegment> segs = track_segments(sol, max_gap_s);
  const std::string n = detail::xml_escape(name);
  std::ofstream f = detail::open_track_file(path);
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:gx=\"http://www.google.com/kml/ext/2.2\">\n<Document><name>"
    << n << "</name>\n<description>" << detail::kHeightNote
    << " status: ok (GNSS solution), motion_only (no GNSS at the epoch: carried by the motion or PDR model), "
       "suspect (failed an integrity check).</description>\n"
       "<Schema id=\"canyon_epoch\" name=\"canyon_epoch\">\n"
       "<gx:SimpleArrayField name=\"status\" type=\"string\"><displayName>status</displayName></gx:SimpleArrayField>\n"
       "<gx:SimpleArrayField name=\"sigma_h_m\" type=\"float\"><displayName>sigma_h (m)</displayName></gx:SimpleArrayField>\n"
       "<gx:SimpleArrayField name=\"sigma_up_m\" type=\"float\"><displayName>sigma_up (m)</displayName></gx:SimpleArrayField>\n"
       "<gx:SimpleArrayField name=\"num_sats\" type=\"int\"><displayName>satellites</displayName></gx:SimpleArrayField>\n"
       "</Schema>\n<Placemark><name>"
    << n << "</name>\n<gx:MultiTrack><gx:interpolate>0</gx:interpolate>\n";
  for (const TrackSegment& seg : segs) detail::write_kml_gx_track(f, sol, seg);
  f << "</gx:MultiTrack></Placemark>\n<Placemark><name>" << n << " (line)</name><MultiGeometry>\n";
  detail::write_kml_line_strings(f, sol, segs);
  f << "</MultiGeometry></Placemark>\n</Document></kml>\n";
  detail::finish_track_file(f, path);
}

/// The GPX `<fix>` of a status: ok → "3d" (a GNSS position solution); motion_only → "none" (no
/// GNSS solution at the epoch: the position is dead reckoning, which GPX cannot name) and suspect →
/// "none" (the solution failed an integrity check). `<type>` of the point names the status itself.
inline const char* gpx_fix(SolutionStatus s) { return s == SolutionStatus::Ok ? "3d" : "none"; }

/// GPX 1.1: one `<trk>` named `name` with a `<trkseg>` per continuous segment (track_segments with
/// `max_gap_s`); each `<trkpt>` has lat/lon, `<ele>` = the WGS-84 ellipsoidal height (no geoid
/// model; the track's `<desc>` says so), `<time>` in UTC to the millisecond, `<type>` = the status,
/// `<fix>` (gpx_fix) and `<sat>` = num_sats. No DOP is written: canyon computes none.
inline void write_solution_gpx(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& name,
                               double max_gap_s = std::numeric_limits<double>::quiet_NaN()) {
  const std::vector<TrackSegment> segs = track_segments(sol, max_gap_s);
  const std::string n = detail::xml_escape(name);
  std::ofstream f = detail::open_track_file(path);
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<gpx version=\"1.1\" creator=\"canyon\" "
       "xmlns=\"http://www.topografix.com/GPX/1/1\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:schemaLocation=\"http://www.topografix.com/GPX/1/1 http://www.topografix.com/GPX/1/1/gpx.xsd\">\n"
       "<trk><name>"
    << n << "</name><desc>" << detail::kHeightNote
    << " type: canyon status (ok, motion_only, suspect); fix 3d: GNSS solution, none: motion-only or "
       "suspect.</desc>\n";
  char buf[192], when[64];
  for (const TrackSegment& seg : segs) {
    f << "<trkseg>\n";
    for (std::size_t k = seg.begin; k < seg.end; ++k) {
      const EpochSolution& s = sol[k];
      const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
      detail::format_iso_utc_ms(s.time, when);
      std::snprintf(buf, sizeof buf, "<trkpt lat=\"%.9f\" lon=\"%.9f\"><ele>%.3f</ele><time>%s</time>",
                    detail::rad_to_deg(g.lat_rad), detail::rad_to_deg(g.lon_rad), g.height_m, when);
      f << buf << "<type>" << to_string(s.status) << "</type><fix>" << gpx_fix(s.status) << "</fix><sat>" << s.num_sats
        << "</sat></trkpt>\n";
    }
    f << "</trkseg>\n";
  }
  f << "</trk>\n</gpx>\n";
  detail::finish_track_file(f, path);
}

/// GeoJSON FeatureCollection with one LineString of every row with a position.
inline void write_solution_geojson(const std::string& path, const std::vector<EpochSolution>& sol, const std::string& name) {
  std::ofstream f = detail::open_track_file(path);
  f << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\",\"properties\":{\"name\":\"" << name
    << "\"},\"geometry\":{\"type\":\"LineString\",\"coordinates\":[";
  bool first = true;
  char pt[96];
  for (const auto& s : sol) {
    if (!has_track_position(s)) continue;
    const gnss::Geodetic g = gnss::ecef_to_geodetic(s.position_ecef_m);
    std::snprintf(pt, sizeof pt, "%s[%.9f,%.9f,%.3f]", first ? "" : ",", detail::rad_to_deg(g.lon_rad),
                  detail::rad_to_deg(g.lat_rad), g.height_m);
    f << pt;
    first = false;
  }
  f << "]}}]}\n";
  detail::finish_track_file(f, path);
}

}  // namespace canyon::methods
