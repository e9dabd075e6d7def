// A tube path added to a Model (cmfm/model/tube_builder.hpp): nodes, oriented tube elements, end
// conditions.
#include "cmfm/model/tube_builder.hpp"

#include <algorithm>
#include <cmath>

namespace cmfm {

namespace {

// The normal of the plane of the corner polyline, from its first pair of segments that are not
// parallel (|cross| > 1e-12 of the first segment's length squared); zero for a straight path. As
// every element's orientation vector, it gives a planar path the same local axes relative to its
// plane all along: local y out of the plane, local z in it.
Vector3 plane_normal(const std::vector<Vector3>& corners) {
  for (std::size_t i = 0; i + 2 < corners.size(); ++i) {
    const Vector3 n = (corners[i + 1] - corners[i]).cross(corners[i + 2] - corners[i + 1]);
    if (n.norm() > 1e-12 * (corners[i + 1] - corners[i]).squaredNorm())
      return n.normalized();
  }
  return Vector3::Zero();
}

// Default orientation of an element along `axis` (unit): the plane's normal, unless it is within
// acos(0.9) = 26 degrees of the axis (a non-planar path, whose "normal" is that of its first
// corner); else global z, or global y for an element near z (the rule of explicit elements).
Vector3 automatic_orientation(const Vector3& normal, const Vector3& axis) {
  if (!normal.isZero() && std::abs(normal.dot(axis)) < 0.9)
    return normal;
  return std::abs(axis.z()) > 0.9 ? Vector3::UnitY() : Vector3::UnitZ();
}

// Checks that an end's node lies at the path's end point `tip`, within 1e-9 max(1 m, |tip|): the
// path's end is computed from its segments and bends, so round-off of that order separates them.
void check_end_node(const Model& model, const TubeEnd& end, const Vector3& tip, bool inlet,
                    const std::string& who) {
  if (end.kind != TubeEnd::Kind::node)
    return;
  const char* side = inlet ? "inlet" : "outlet";
  if (end.node >= model.nodes().size())
    throw InputError(who, std::string(side) + " node index is out of range", "add the node first");
  const Node& node = model.nodes()[end.node];
  if ((node.position - tip).norm() > 1e-9 * std::max(1.0, tip.norm())) {
    throw TubeRunError(inlet ? TubeRunError::Part::inlet : TubeRunError::Part::outlet, who,
                       std::string(side) + " node '" + node.name + "' is not at the path's " +
                           (inlet ? "first" : "last") + " point",
                       "make the path start/end at the node's position, or use casing, fixed or free");
  }
}

void hold(Model& model, const TubeEnd& end, std::size_t node) {
  if (end.kind == TubeEnd::Kind::casing)
    model.attach_to_casing(node);
  if (end.kind == TubeEnd::Kind::fixed)
    model.fix(node);
}

}  // namespace

TubeRunMesh add_tube_path(Model& model, const TubeRun& run) {
  const std::string who = "tube '" + run.name + "'";
  if (run.section >= model.sections().size())
    throw InputError(who, "section index is out of range", "add the section first");
  const Section& section = model.sections()[run.section];
  // Generic sections have no diameter: they are still checked for crossing centre lines.
  const double clearance = section.kind() == Section::Kind::circular_tube ? section.outer_diameter()
                                                                          : 1e-9 * polyline_length(run.path);
  TubeRunMesh mesh;
  mesh.path = discretise(run.path, run.name, clearance);
  const std::vector<Vector3>& points = mesh.path.points;
  check_end_node(model, run.inlet, points.front(), true, who);
  check_end_node(model, run.outlet, points.back(), false, who);

  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i == 0 && run.inlet.kind == TubeEnd::Kind::node) {
      mesh.nodes.push_back(run.inlet.node);
    } else if (i + 1 == points.size() && run.outlet.kind == TubeEnd::Kind::node) {
      mesh.nodes.push_back(run.outlet.node);
    } else {
      try {
        mesh.nodes.push_back(model.add_node(run.name + "." + std::to_string(i), points[i]));
      } catch (const InputError& error) {
        throw TubeRunError(TubeRunError::Part::node, error.where(), error.problem(), error.fix());
      }
    }
  }
  const Vector3 normal = plane_normal(run.path.corners);
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Vector3 axis = (points[i + 1] - points[i]).normalized();
    const Beam beam{run.name + "[" + std::to_string(i) + "]",
                    {mesh.nodes[i], mesh.nodes[i + 1]},
                    run.section,
                    run.material,
                    run.orientation ? *run.orientation : automatic_orientation(normal, axis),
                    run.theory,
                    run.rotary_inertia};
    try {
      mesh.tubes.push_back(model.add_tube(beam, run.fluid, run.flow_fraction));
    } catch (const InputError& error) {
      throw TubeRunError(TubeRunError::Part::element, error.where(), error.problem(), error.fix());
    }
  }
  hold(model, run.inlet, mesh.nodes.front());
  hold(model, run.outlet, mesh.nodes.back());
  return mesh;
}

}  // namespace cmfm
