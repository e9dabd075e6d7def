// Discretisation of a tube centre line (cmfm/model/tube_path.hpp): geometry, not file reading.
#include "cmfm/model/tube_path.hpp"

#include <algorithm>
#include <cmath>

#include "../format.hpp"
#include "cmfm/constants.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

namespace {

// A straight piece or a circular arc of the centre line, from arc length begin to end.
struct Piece {
  bool arc = false;
  double begin = 0, end = 0;
  Vector3 start = Vector3::Zero(), direction = Vector3::Zero();  // straight: start, unit direction
  Vector3 centre = Vector3::Zero(), from = Vector3::Zero();      // arc: centre, centre->start
  Vector3 binormal = Vector3::Zero();                            // arc: rotation axis
  double radius = 0, angle = 0;
  int elements = 1;  // elements for the whole piece

  Vector3 at(double s) const {
    if (!arc)
      return start + (s - begin) * direction;
    const double phi = (s - begin) / radius;
    return centre + std::cos(phi) * from + std::sin(phi) * binormal.cross(from);
  }
};

// Smallest distance between segments [p0, p1] and [q0, q1] (closest points of two segments).
double segment_distance(const Vector3& p0, const Vector3& p1, const Vector3& q0, const Vector3& q1) {
  const Vector3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r), c = d1.dot(r), b = d1.dot(d2);
  const double denominator = a * e - b * b;
  double s = denominator > 1e-14 * a * e ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

// ceil(length / max_length) elements, refused before it overflows an int or exhausts memory.
int element_count(double length, double max_length, const std::string& who) {
  const double count = std::ceil(length / max_length - 1e-9);
  if (!(count <= 2e6)) {
    throw InputError(who,
                     "would need " + detail::format_number(count) + " elements of at most " +
                         detail::format_number(max_length) + " m (limit 2e6)",
                     "choose a larger max_element_length");
  }
  return std::max(1, static_cast<int>(count));
}

}  // namespace

double polyline_length(const TubePath& path) {
  double length = 0;
  for (std::size_t i = 0; i + 1 < path.corners.size(); ++i)
    length += (path.corners[i + 1] - path.corners[i]).norm();
  return length;
}

DiscretisedPath discretise(const TubePath& path, const std::string& name, double clearance) {
  const std::string who = "tube path '" + name + "'";
  const auto& c = path.corners;
  if (c.size() < 2)
    throw InputError(who, "has fewer than two points", "give the path as a list of at least two points");
  if (path.bend_radii.size() != c.size() - 2) {
    throw InputError(who,
                     "has " + std::to_string(path.bend_radii.size()) + " bend radii for " +
                         std::to_string(c.size() - 2) + " corners",
                     "give one bend radius per inner corner, or a single radius for all");
  }
  if (!(path.max_element_length > 0) || !std::isfinite(path.max_element_length)) {
    throw InputError(who, "maximum element length must be positive", "give max_element_length in metres");
  }
  if (path.elements_per_bend < 1)
    throw InputError(who, "needs at least one element per bend", "set elements_per_bend >= 1");
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    if (!c[i].allFinite() || !c[i + 1].allFinite())
      throw TubePathError(c[i].allFinite() ? i + 1 : i, who, "has a non-finite point",
                          "give finite coordinates");
    if ((c[i + 1] - c[i]).norm() == 0.0) {
      throw TubePathError(i + 1, who,
                          "segment " + std::to_string(i + 1) + " (points " + std::to_string(i + 1) + " and " +
                              std::to_string(i + 2) + ") has zero length",
                          "remove the repeated point");
    }
  }

  // Tangent points: each rounded corner k takes setback r tan(turn / 2) from both neighbours.
  // The tube's wall needs room too: the inner wall of a bend has radius r - D/2, so r < D/2
  // cannot be bent, and a sharp (mitred) corner cuts the inner wall back by (D/2) tan(turn / 2)
  // along both legs (the mitre plane bisects the corner). wall_setback is that room, with
  // D = clearance; a leg shorter than it means the tube folds back onto itself.
  const std::size_t corners = c.size() - 2;
  const double half_diameter = 0.5 * clearance;
  std::vector<double> setback(corners, 0.0), wall_setback(corners, 0.0), turn(corners, 0.0);
  for (std::size_t k = 0; k < corners; ++k) {
    const Vector3 in = (c[k + 1] - c[k]).normalized(), out = (c[k + 2] - c[k + 1]).normalized();
    turn[k] = std::acos(std::clamp(in.dot(out), -1.0, 1.0));
    const double radius = path.bend_radii[k];
    if (!(radius >= 0) || !std::isfinite(radius)) {
      throw TubePathError(
          k + 1, who,
          "bend radius at corner " + std::to_string(k + 1) + " is " + detail::format_number(radius),
          "give a bend radius of zero (sharp kink) or more");
    }
    if (radius > 0 && radius < half_diameter) {
      throw TubePathError(k + 1, who,
                          "bend radius " + detail::format_number(radius) + " m at corner " +
                              std::to_string(k + 1) + " is less than half the tube's outer diameter (" +
                              detail::format_number(half_diameter) + " m): the inner wall cannot be bent",
                          "give a bend radius of at least half the outer diameter (tubes are bent at 1.5 "
                          "diameters or more), or 0 for a sharp mitred corner");
    }
    if (turn[k] > pi - 1e-9) {
      throw TubePathError(
          k + 1, who, "turns back on itself at corner " + std::to_string(k + 1) + " (a 180 degree U-turn)",
          "add a corner point so that the U-turn is made of two bends");
    }
    setback[k] = radius * std::tan(turn[k] / 2);
    wall_setback[k] = std::max(radius, half_diameter) * std::tan(turn[k] / 2);
  }
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const double length = (c[i + 1] - c[i]).norm();
    const double before = i >= 1 ? setback[i - 1] : 0.0, after = i < corners ? setback[i] : 0.0;
    const double wall_before = i >= 1 ? wall_setback[i - 1] : 0.0,
                 wall_after = i < corners ? wall_setback[i] : 0.0;
    // The corner that takes more of the segment is the one to change.
    const std::size_t worse = i >= 1 && (i >= corners || wall_before >= wall_after) ? i : i + 1;
    if (before + after > length * (1 + 1e-12)) {
      throw TubePathError(worse, who,
                          "the bend radii at the ends of segment " + std::to_string(i + 1) + " need " +
                              detail::format_number(before + after) + " m of it, but it is only " +
                              detail::format_number(length) + " m long",
                          "make the bend radius smaller or the segment longer");
    }
    if (wall_before + wall_after > length * (1 + 1e-12)) {
      const double degrees = turn[worse - 1] * 180 / pi;
      throw TubePathError(worse, who,
                          "the corner at point " + std::to_string(worse + 1) + " turns by " +
                              detail::format_number(degrees) + " degrees: a tube of outer diameter " +
                              detail::format_number(clearance) + " m folds back onto itself along " +
                              detail::format_number(wall_before + wall_after) + " m of segment " +
                              std::to_string(i + 1) + ", which is only " + detail::format_number(length) +
                              " m long",
                          "turn less, lengthen the segment, or make a U-turn of two bends with a bend radius "
                          "of at least half the outer diameter");
    }
  }
  // Non-neighbouring segments of the corner polyline must keep the clearance.
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    for (std::size_t j = i + 2; j + 1 < c.size(); ++j) {
      if (segment_distance(c[i], c[i + 1], c[j], c[j + 1]) < clearance) {
        throw TubePathError(j, who,
                            "segments " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                " come closer than " + detail::format_number(clearance) +
                                " m: the path intersects itself",
                            "move the points so that the tube does not cross itself");
      }
    }
  }

  // The pieces in order.
  std::vector<Piece> pieces;
  double s = 0;
  Vector3 position = c[0];
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const Vector3 direction = (c[i + 1] - c[i]).normalized();
    const Vector3 straight_end = c[i + 1] - (i < corners ? setback[i] : 0.0) * direction;
    const double length = (straight_end - position).norm();
    if (length > 0) {
      Piece piece;
      piece.begin = s;
      piece.end = s + length;
      piece.start = position;
      piece.direction = direction;
      piece.elements = element_count(length, path.max_element_length, who);
      pieces.push_back(piece);
      s = piece.end;
    }
    position = straight_end;
    if (i < corners && path.bend_radii[i] > 0 && turn[i] > 1e-12) {
      const Vector3 out = (c[i + 2] - c[i + 1]).normalized();
      Piece arc;
      arc.arc = true;
      arc.radius = path.bend_radii[i];
      arc.angle = turn[i];
      arc.begin = s;
      arc.end = s + arc.radius * arc.angle;
      arc.centre = position + arc.radius * (out - direction.dot(out) * direction).normalized();
      arc.from = position - arc.centre;
      arc.binormal = direction.cross(out).normalized();
      arc.elements =
          std::max(path.elements_per_bend, element_count(arc.end - arc.begin, path.max_element_length, who));
      pieces.push_back(arc);
      s = arc.end;
      position = arc.at(arc.end);
    }
  }

  DiscretisedPath out;
  out.length = s;
  for (std::size_t k = 0; k < path.stations.size(); ++k) {
    const double station = path.stations[k];
    if (!(station >= 0 && station <= out.length * (1 + 1e-12))) {
      throw TubeStationError(k, out.length, who,
                             "a point at arc length " + detail::format_number(station) +
                                 " m lies outside the path (length " + detail::format_number(out.length) +
                                 " m)",
                             "give an arc length between 0 and the path length");
    }
  }
  // Breakpoints: the stations and every bend's middle inside each piece.
  out.points.push_back(c[0]);
  out.arc_length.push_back(0.0);
  std::vector<double> bend_middles;
  for (const Piece& piece : pieces)
    if (piece.arc)
      bend_middles.push_back(0.5 * (piece.begin + piece.end));
  for (const Piece& piece : pieces) {
    std::vector<double> cuts{piece.begin, piece.end};
    for (double station : path.stations)
      if (station > piece.begin && station < piece.end)
        cuts.push_back(station);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(
        std::unique(cuts.begin(), cuts.end(), [&](double a, double b) { return b - a < 1e-12 * out.length; }),
        cuts.end());
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double share = (cuts[k + 1] - cuts[k]) / (piece.end - piece.begin);
      const int elements = std::max(1, static_cast<int>(std::ceil(piece.elements * share - 1e-9)));
      for (int e = 1; e <= elements; ++e) {
        const double at = cuts[k] + (cuts[k + 1] - cuts[k]) * e / elements;
        out.points.push_back(piece.at(at));
        out.arc_length.push_back(at);
      }
    }
  }
  auto nearest = [&](double target) {
    const auto it =
        std::lower_bound(out.arc_length.begin(), out.arc_length.end(), target - 1e-12 * out.length);
    std::size_t index = static_cast<std::size_t>(it - out.arc_length.begin());
    if (index >= out.arc_length.size())
      index = out.arc_length.size() - 1;
    if (index > 0 && std::abs(out.arc_length[index - 1] - target) < std::abs(out.arc_length[index] - target))
      --index;
    return index;
  };
  // Corner points: the middle of each bend, or the kink itself.
  std::size_t arc_index = 0;
  double corner_s = 0;
  for (std::size_t k = 0; k < corners; ++k) {
    corner_s += (c[k + 1] - c[k]).norm() - (k > 0 ? setback[k - 1] : 0.0) - setback[k];
    if (k > 0 && path.bend_radii[k - 1] > 0 && turn[k - 1] > 1e-12)
      corner_s += path.bend_radii[k - 1] * turn[k - 1];
    const bool rounded = path.bend_radii[k] > 0 && turn[k] > 1e-12;
    out.corner_point.push_back(nearest(rounded ? bend_middles[arc_index++] : corner_s));
  }
  for (double station : path.stations)
    out.station_point.push_back(nearest(station));
  return out;
}

std::size_t nearest_point(const DiscretisedPath& path, const Vector3& target) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < path.points.size(); ++i)
    if ((path.points[i] - target).norm() < (path.points[best] - target).norm())
      best = i;
  return best;
}

}  // namespace cmfm
