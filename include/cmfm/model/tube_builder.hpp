// cmfm/model/tube_builder.hpp: a tube path added to a Model as a chain of fluid-conveying elements.
//
// add_tube_path() is what a `tubes:` entry of a model file does (docs/model-format.md §10): it
// discretises the path (cmfm/model/tube_path.hpp), adds a node at every point and a tube element between
// neighbours, orients the elements and holds the ends.
//
// Example: a U of two legs and two rounded corners, clamped to the casing at both feet
//
//   cmfm::TubeRun run;
//   run.name = "u";
//   run.path.corners = {{0, 0, 0}, {0, 0, 0.2}, {0.1, 0, 0.2}, {0.1, 0, 0}};
//   run.path.bend_radii = {0.02, 0.02};
//   run.path.max_element_length = 5e-3;
//   run.section = tube; run.material = steel; run.fluid = water;   // indices in the model
//   run.inlet.kind = run.outlet.kind = cmfm::TubeEnd::Kind::casing;
//   const cmfm::TubeRunMesh mesh = cmfm::add_tube_path(model, run);
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cmfm/error.hpp"
#include "cmfm/model/model.hpp"
#include "cmfm/model/tube_path.hpp"

namespace cmfm {

/// How one end of a tube run is held.
struct TubeEnd {
  enum class Kind {
    free,    ///< held by nothing (other elements may still join its node)
    fixed,   ///< all six DOFs fixed to the ground (Model::fix)
    casing,  ///< attached rigidly to the casing, whose motion is prescribed (Model::attach_to_casing)
    node,    ///< ends on an existing node (a flange, another tube): it must lie at the path's end point
  };
  Kind kind = Kind::free;
  std::size_t node = 0;  ///< Kind::node: the node's index in the model
};

/// A run of tube: its centre line and what its elements are made of.
struct TubeRun {
  std::string name;  ///< nodes "name.0", "name.1", ... from inlet to outlet; elements "name[0]", ...
  TubePath path;
  std::size_t section = 0, material = 0, fluid = 0;  ///< indices in the model
  double flow_fraction = 1.0;                        ///< share of the model's mass flow (Model::add_tube)
  /// Orientation vector of every element (Beam::orientation). Empty: the normal of the path's plane
  /// when the corners lie in one plane and the normal is not within 26 degrees of the element's axis
  /// (|cos| < 0.9), else global z, or global y for an element within 26 degrees of z.
  std::optional<Vector3> orientation;
  BeamTheory theory = BeamTheory::euler_bernoulli;
  bool rotary_inertia = true;
  TubeEnd inlet, outlet;
};

/// What add_tube_path added to the model.
struct TubeRunMesh {
  DiscretisedPath path;            ///< the discretised centre line: points, arc lengths, corners, stations
  std::vector<std::size_t> nodes;  ///< per path point: its node (an end's existing node, or "name.i")
  std::vector<std::size_t> tubes;  ///< per element, inlet to outlet: its index in Model::tubes()
  /// The node at the middle of inner corner `corner`'s bend (0-based; at the kink of a sharp corner).
  std::size_t corner_node(std::size_t corner) const { return nodes.at(path.corner_point.at(corner)); }
  /// The node at TubePath::stations[station].
  std::size_t station_node(std::size_t station) const { return nodes.at(path.station_point.at(station)); }
};

/// An InputError about one part of a TubeRun other than its path; part() says which, so that a file
/// loader reports it where that part is written. where() names the tube.
class TubeRunError : public InputError {
 public:
  enum class Part {
    inlet,    ///< the inlet's node does not lie at the path's first point
    outlet,   ///< the outlet's node does not lie at the path's last point
    node,     ///< Model::add_node refused a path node (its name "name.i" is taken)
    element,  ///< Model::add_tube refused an element (an orientation along its axis, a section without bore)
  };
  TubeRunError(Part part, std::string where, std::string problem, std::string fix)
      : InputError(std::move(where), std::move(problem), std::move(fix)), part_(part) {}
  Part part() const noexcept { return part_; }

 private:
  Part part_;
};

/// Adds `run` to `model`: discretise(run.path, run.name, clearance) with the clearance the outer
/// diameter of a circular tube section (1e-9 of the polyline's length for a generic section, so
/// that only crossing centre lines are refused), a node per point, a tube element per pair of
/// neighbours, then the end conditions. Throws what discretise() throws (InputError,
/// TubePathError, TubeStationError), InputError for an index out of range in `run`, and
/// TubeRunError for an end node away from the path's end (more than 1e-9 max(1 m, |end|)) or a
/// node or element that the model refuses. On a throw the model may hold part of the run.
TubeRunMesh add_tube_path(Model& model, const TubeRun& run);

}  // namespace cmfm
