// cmfm/model/tube_path.hpp: a tube centre line from a polyline with bend radii, split into elements.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "cmfm/error.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm {

/// A polyline of corner points; every inner corner is rounded with its bend radius (0 keeps a
/// sharp kink). Straight parts are split into elements of at most max_element_length; a bend
/// into elements_per_bend elements (more if its arc is longer than elements_per_bend times
/// max_element_length). Stations are arc lengths where a node must lie (sensor positions, ...).
struct TubePath {
  std::vector<Vector3> corners;
  std::vector<double> bend_radii;  ///< one per inner corner: corners.size() - 2 values [m]
  double max_element_length = 0;   ///< [m] > 0
  int elements_per_bend = 8;       ///< >= 1
  std::vector<double> stations;    ///< arc lengths [m] in [0, length]
};

struct DiscretisedPath {
  std::vector<Vector3> points;             ///< node positions from inlet to outlet
  std::vector<double> arc_length;          ///< arc length of each point [m]
  std::vector<std::size_t> corner_point;   ///< per inner corner: the point at the middle of its bend
  std::vector<std::size_t> station_point;  ///< per station: its point
  double length = 0;                       ///< total arc length [m]
};

/// An InputError about one point of the path: point() is its index in TubePath::corners (the
/// model loader reports the error at that point's place in the file).
class TubePathError : public InputError {
 public:
  TubePathError(std::size_t point, std::string where, std::string problem, std::string fix)
      : InputError(std::move(where), std::move(problem), std::move(fix)), point_(point) {}
  std::size_t point() const noexcept { return point_; }

 private:
  std::size_t point_;
};

/// An InputError about one station of the path: station() is its index in TubePath::stations,
/// path_length() the length [m] it exceeds (the model loader reports the error at the station's
/// arc_length in the file, with the point's name).
class TubeStationError : public InputError {
 public:
  TubeStationError(std::size_t station, double path_length, std::string where, std::string problem,
                   std::string fix)
      : InputError(std::move(where), std::move(problem), std::move(fix)),
        station_(station),
        path_length_(path_length) {}
  std::size_t station() const noexcept { return station_; }
  double path_length() const noexcept { return path_length_; }

 private:
  std::size_t station_;
  double path_length_;
};

/// Length [m] of the corner polyline (the sum of its segments; the rounded path is shorter).
double polyline_length(const TubePath& path);

/// Discretises a path. Throws InputError (with `name` in the message) for fewer than two
/// corners or a bad element size, TubeStationError for a station outside the path, and TubePathError for a
/// zero-length segment, a U-turn (180 degree corner), a negative radius, a radius below clearance / 2, a bend
/// radius whose tangent points do not fit on the adjacent segments, a sharp corner folded so far that the
/// tube (of outer diameter `clearance`) would lie on itself, or segments that come closer than
/// `clearance` without being neighbours (a self-intersecting path). `clearance` is the outer
/// diameter of a circular tube (a tiny length for a generic section, which has none).
DiscretisedPath discretise(const TubePath& path, const std::string& name, double clearance);

/// Index of the point of `path` nearest to `target` (the first of equally near ones); 0 for a
/// path without points.
std::size_t nearest_point(const DiscretisedPath& path, const Vector3& target);

}  // namespace cmfm
