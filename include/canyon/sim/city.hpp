// SPDX-License-Identifier: MIT
#pragma once
/// \file city.hpp
/// 2.5-D city model of the simulator: buildings are vertical boxes (a rectangle footprint, any
/// orientation, a height) standing on flat ground z = 0 in a local East-North-Up frame (metres).
/// Line of sight by ray casting (slab test in each box's own frame); a blocked signal may arrive
/// reflected by one vertical facade, found with the mirror-image method:
///   receiver R in front of a facade plane (outward normal n, distance d = (R - P0).n > 0), satellite
///   direction u (unit, receiver -> satellite) also in front (u.n > 0): the image receiver is
///   R' = R - 2 d n, the reflection point Q = R' + (d / u.n) u must lie on the facade, and the
///   reflected path is longer than the direct one by   delta = 2 d (u.n)   (plane wave; for a
///   satellite at finite distance S: |S - R'| - |S - R|). Its rate for a receiver moving at v is
///   d(delta)/dt = 2 (v.n)(u.n) (the slow change of u neglected): zero when walking along the wall,
///   which is why NLOS Doppler is far less hurt than NLOS pseudorange (paper §V-B).
/// Presets: "open-sky" (no buildings), "campus", "dense-urban"; or a building list from a file.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <canyon/sim/random.hpp>
#include <canyon/util/error.hpp>

namespace canyon::sim {

/// A vertical box: footprint centred at (east, north), half sizes along its own x (rotated by
/// yaw from East towards North) and y axes, height above the ground.
struct Building {
  Eigen::Vector2d center_en_m = Eigen::Vector2d::Zero();
  double half_x_m = 10.0, half_y_m = 10.0;
  double yaw_rad = 0.0;  ///< rotation of the box's x axis from East, counter-clockwise (towards North)
  double height_m = 30.0;

  /// ENU point -> box frame (x, y, z).
  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    const double dx = p.x() - center_en_m.x(), dy = p.y() - center_en_m.y();
    return {c * dx + s * dy, -s * dx + c * dy, p.z()};
  }
  Eigen::Vector3d dir_to_local(const Eigen::Vector3d& d) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
  }
  bool contains(const Eigen::Vector3d& p, double margin_m = 0.0) const {
    const Eigen::Vector3d l = to_local(p);
    return std::fabs(l.x()) < half_x_m + margin_m && std::fabs(l.y()) < half_y_m + margin_m && l.z() < height_m &&
           l.z() >= 0.0;
  }
};

/// One vertical facade (a wall) of a building: segment a -> b on the ground, outward normal n.
struct Facade {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  ///< z = 0
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();                          ///< horizontal, outward
  double height_m = 0.0;
  std::size_t building = 0;
};

/// A reflected (NLOS or multipath) path.
struct Reflection {
  double extra_path_m = 0.0;       ///< delta = 2 d (u.n)
  double extra_path_rate_mps = 0.0;  ///< 2 (v.n)(u.n)
  double wall_distance_m = 0.0;    ///< d
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< Q, on the facade
  std::size_t building = 0;
};

/// Slab test: does the ray p + t u (t in (t_min, t_max)) pass through the box?
inline bool ray_hits(const Building& b, const Eigen::Vector3d& p, const Eigen::Vector3d& u, double t_min = 0.0,
                     double t_max = std::numeric_limits<double>::infinity()) {
  const Eigen::Vector3d o = b.to_local(p), d = b.dir_to_local(u);
  const double lo[3] = {-b.half_x_m, -b.half_y_m, 0.0}, hi[3] = {b.half_x_m, b.half_y_m, b.height_m};
  double t0 = t_min, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

/// The city: buildings, a name, and the facades derived from them.
class City {
 public:
  City() = default;
  explicit City(std::vector<Building> b, std::string name = "custom") : buildings_(std::move(b)), name_(std::move(name)) {
    for (std::size_t i = 0; i < buildings_.size(); ++i) {
      const Building& B = buildings_[i];
      const double c = std::cos(B.yaw_rad), s = std::sin(B.yaw_rad);
      const Eigen::Vector3d ex(c, s, 0.0), ey(-s, c, 0.0), ctr(B.center_en_m.x(), B.center_en_m.y(), 0.0);
      const Eigen::Vector3d corner[4] = {ctr - B.half_x_m * ex - B.half_y_m * ey, ctr + B.half_x_m * ex - B.half_y_m * ey,
                                         ctr + B.half_x_m * ex + B.half_y_m * ey, ctr - B.half_x_m * ex + B.half_y_m * ey};
      const Eigen::Vector3d normal[4] = {-ey, ex, ey, -ex};
      for (int k = 0; k < 4; ++k) facades_.push_back({corner[k], corner[(k + 1) % 4], normal[k], B.height_m, i});
    }
  }
  const std::vector<Building>& buildings() const noexcept { return buildings_; }
  const std::vector<Facade>& facades() const noexcept { return facades_; }
  const std::string& name() const noexcept { return name_; }

  /// True when the ray from p towards direction u (unit ENU) meets no building.
  bool line_of_sight(const Eigen::Vector3d& p, const Eigen::Vector3d& u) const {
    for (const Building& b : buildings_)
      if (ray_hits(b, p, u, 1e-6)) return false;
    return true;
  }
  /// True when the segment p -> q meets no building.
  bool segment_clear(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const {
    const Eigen::Vector3d d = q - p;
    const double len = d.norm();
    if (len < 1e-9) return true;
    for (const Building& b : buildings_)
      if (ray_hits(b, p, d / len, 1e-6, len - 1e-6)) return false;
    return true;
  }

  /// The single-bounce specular reflection off a facade with the shortest extra path, if any:
  /// receiver at p (velocity v), satellite direction u. Both legs (satellite -> Q and Q -> p) must
  /// be clear of every building.
  std::optional<Reflection> reflection(const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                                       const Eigen::Vector3d& v = Eigen::Vector3d::Zero()) const {
    std::optional<Reflection> best;
    for (const Facade& f : facades_) {
      const double d = (p - f.a).dot(f.normal);
      const double un = u.dot(f.normal);
      if (d <= 0.0 || un <= 1e-9) continue;
      const double delta = 2.0 * d * un;
      if (best && delta >= best->extra_path_m) continue;
      const Eigen::Vector3d image = p - 2.0 * d * f.normal;
      const Eigen::Vector3d q = image + (d / un) * u;  // on the plane
      const Eigen::Vector3d ab = f.b - f.a;
      const double along = (q - f.a).dot(ab) / ab.squaredNorm();
      if (along < 0.0 || along > 1.0 || q.z() < 0.0 || q.z() > f.height_m) continue;
      const Eigen::Vector3d q_off = q + 1e-4 * f.normal;  // just in front of the wall
      if (!line_of_sight(q_off, u) || !segment_clear(p, q_off)) continue;
      Reflection r;
      r.extra_path_m = delta;
      r.extra_path_rate_mps = 2.0 * v.dot(f.normal) * un;
      r.wall_distance_m = d;
      r.point = q;
      r.building = f.building;
      best = r;
    }
    return best;
  }

  /// Distance (m) from p to the nearest facade (horizontal), infinity without buildings.
  double distance_to_buildings(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Building& b : buildings_) {
      const Eigen::Vector3d l = b.to_local(p);
      const double dx = std::max(0.0, std::fabs(l.x()) - b.half_x_m), dy = std::max(0.0, std::fabs(l.y()) - b.half_y_m);
      best = std::min(best, std::hypot(dx, dy));
    }
    return best;
  }

 private:
  std::vector<Building> buildings_;
  std::vector<Facade> facades_;
  std::string name_ = "custom";
};

/// A building list file: one building a line, '#' comments, whitespace or comma separated
///   center_east_m center_north_m size_x_m size_y_m yaw_deg height_m
/// (full sizes, yaw of the x side from East towards North). ParseError names the bad line/field.
inline City read_buildings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open building list");
  std::vector<Building> out;
  std::string line;
  std::size_t n = 0;
  static const char* const fields[] = {"center_east_m", "center_north_m", "size_x_m", "size_y_m", "yaw_deg", "height_m"};
  while (std::getline(in, line)) {
    ++n;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double v[6];
    int k = 0;
    std::string tok;
    while (ss >> tok) {
      if (k >= 6) throw ParseError(path, n, "", "more than 6 values");
      char* end = nullptr;
      v[k] = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(v[k])) throw ParseError(path, n, fields[k], "not a number: '" + tok + "'");
      ++k;
    }
    if (k == 0) continue;
    if (k != 6) throw ParseError(path, n, fields[k], "expected 6 values");
    if (v[2] <= 0 || v[3] <= 0) throw ParseError(path, n, v[2] <= 0 ? "size_x_m" : "size_y_m", "must be positive");
    if (v[5] <= 0) throw ParseError(path, n, "height_m", "must be positive");
    Building b;
    b.center_en_m = {v[0], v[1]};
    b.half_x_m = v[2] / 2;
    b.half_y_m = v[3] / 2;
    b.yaw_rad = v[4] * 3.14159265358979323846 / 180.0;
    b.height_m = v[5];
    out.push_back(b);
  }
  return City(std::move(out), path);
}

/// Dense urban preset: a long straight street (width `street_width_m`, axis through the origin at
/// azimuth `street_azimuth_deg`), lined on both sides by buildings 18-45 m wide (frontage),
/// 25 m deep, 20-150 m tall, with a 12 m cross street every ~110 m, like the paper's second
/// experiment (Hong Kong, Mong Kok / Nathan Road). `length_m` of street from -length/2 to +length/2.
inline City dense_urban_city(std::uint64_t seed, double street_width_m = 22.0, double street_azimuth_deg = -15.0,
                             double length_m = 600.0, double min_height_m = 20.0, double max_height_m = 150.0) {
  Rng rng(seed, 101);
  std::vector<Building> b;
  const double az = street_azimuth_deg * 3.14159265358979323846 / 180.0;
  const Eigen::Vector2d along(std::sin(az), std::cos(az)), across(std::cos(az), -std::sin(az));
  const double yaw = std::atan2(along.y(), along.x());  // box x along the street
  const double depth = 25.0;
  for (int side = -1; side <= 1; side += 2) {
    double s = -length_m / 2;
    double next_cross = -length_m / 2 + 110.0;
    while (s < length_m / 2) {
      const double w = rng.uniform(18.0, 45.0);
      // Heights skewed towards the tall end of the range (towers are common on main streets).
      const double h = min_height_m + (max_height_m - min_height_m) * std::sqrt(rng.uniform());
      Building B;
      B.center_en_m = (s + w / 2) * along + side * (street_width_m / 2 + depth / 2) * across;
      B.half_x_m = w / 2 - 0.5;  // 1 m gap between neighbours
      B.half_y_m = depth / 2;
      B.yaw_rad = yaw;
      B.height_m = h;
      b.push_back(B);
      s += w;
      if (s >= next_cross) {  // a 12 m cross street every ~110 m
        s += 12.0;
        next_cross += 110.0;
      }
    }
  }
  return City(std::move(b), "dense-urban");
}

/// Campus preset: moderate buildings (12-40 m) around open spaces, like the paper's first
/// experiment (PolyU campus): a ring of blocks ~10 m off a 150 m x 100 m walking loop, 20-30 m
/// gaps between them, a lower central block inside the loop; trees are not modelled.
inline City campus_city(std::uint64_t seed) {
  Rng rng(seed, 102);
  std::vector<Building> b;
  auto add = [&](double e, double n, double sx, double sy, double hmin, double hmax) {
    Building B;
    B.center_en_m = {e, n};
    B.half_x_m = sx / 2;
    B.half_y_m = sy / 2;
    B.yaw_rad = 0.0;
    B.height_m = rng.uniform(hmin, hmax);
    b.push_back(B);
  };
  // The loop path runs on the rectangle |e| = 75, |n| = 50; buildings stand ~10 m off it, with
  // 20-30 m gaps between them (open passages and lawns).
  add(0.0, 0.0, 130.0, 78.0, 12.0, 20.0);     // central block inside the loop
  add(-45.0, 75.0, 60.0, 30.0, 25.0, 40.0);   // north side
  add(40.0, 72.0, 50.0, 24.0, 18.0, 30.0);
  add(-45.0, -75.0, 55.0, 30.0, 18.0, 35.0);  // south side
  add(45.0, -76.0, 45.0, 32.0, 25.0, 40.0);
  add(100.0, 25.0, 30.0, 60.0, 20.0, 35.0);   // east side
  add(98.0, -45.0, 26.0, 35.0, 12.0, 25.0);
  add(-100.0, 10.0, 30.0, 70.0, 20.0, 35.0);  // west side
  return City(std::move(b), "campus");
}

}  // namespace canyon::sim
