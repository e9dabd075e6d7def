// Fluid terms of a fluid-conveying tube element (plug flow): see docs/formulation.md §8.
#include "cmfm/elements/element_matrices.hpp"
#include "quadrature.hpp"

namespace cmfm {

TubeFluidMatrices tube_local_fluid_matrices(const BeamShape& shape) {
  const double L = shape.length();
  TubeFluidMatrices f;
  f.mass.setZero();
  f.coriolis.setZero();
  f.centrifugal.setZero();
  for (const auto& point : detail::gauss5()) {
    const Matrix3x12 n = shape.translation(point.xi);
    const Matrix3x12 dn = shape.translation_derivative(point.xi);
    const double w = point.weight * L;
    f.mass += w * n.transpose() * n;             // int N^T N ds
    f.coriolis += 2.0 * w * n.transpose() * dn;  // 2 int N^T N' ds (C = Phi C1)
    f.centrifugal -= w * dn.transpose() * dn;    // -int N'^T N' ds (times P)
  }
  f.mass = 0.5 * (f.mass + f.mass.transpose());
  f.centrifugal = 0.5 * (f.centrifugal + f.centrifugal.transpose());
  // Boundary terms of the integration by parts of -P u'' at the ends of the flow path.
  f.inlet_end = -shape.translation(0.0).transpose() * shape.translation_derivative(0.0);
  f.outlet_end = shape.translation(1.0).transpose() * shape.translation_derivative(1.0);
  return f;
}

std::vector<TubeFluidProperties> TubeFluidProperties::of(const Model& model) {
  // Flow leaves node a into the tube and enters node b from it.
  std::vector<int> inflow(model.nodes().size(), 0), outflow(model.nodes().size(), 0);
  for (const Tube& tube : model.tubes()) {
    ++outflow[tube.beam.nodes[0]];
    ++inflow[tube.beam.nodes[1]];
  }
  std::vector<TubeFluidProperties> out;
  out.reserve(model.tubes().size());
  for (const Tube& tube : model.tubes()) {
    TubeFluidProperties p;
    p.fluid_density = model.fluids()[tube.fluid].density;
    p.bore_area = model.sections()[tube.beam.section].bore_area();
    p.flow_fraction = tube.flow_fraction;
    p.path_starts = inflow[tube.beam.nodes[0]] == 0;
    p.path_ends = outflow[tube.beam.nodes[1]] == 0;
    out.push_back(p);
  }
  return out;
}

TubeFluidElement tube_fluid_element(const TubeFluidProperties& tube, const TubeFluidMatrices& local,
                                    const Matrix3& lambda, const Vector3& node_a, const Vector3& node_b) {
  // The bracket of §8.4 for this element: -int N'^T N' plus the end terms where the path ends.
  Matrix12 centrifugal = local.centrifugal;
  if (tube.path_starts)
    centrifugal += local.inlet_end;
  if (tube.path_ends)
    centrifugal += local.outlet_end;
  // P = Phi_e^2 / (rho_f A_f) + p A_f with Phi_e = f_e Phi.
  const double per_flow_squared =
      tube.flow_fraction * tube.flow_fraction / (tube.fluid_density * tube.bore_area);
  const double per_pressure = tube.bore_area;
  const Matrix12 centrifugal_global = rotate_to_global(centrifugal, lambda);
  // Steady load of the same operator on the undeformed centreline (§8.5): F = -N X, X the node
  // positions with zero rotations (interpolated as the straight chord).
  Vector12 centreline = Vector12::Zero();
  centreline.segment<3>(0) = node_a;
  centreline.segment<3>(6) = node_b;
  const Vector12 unit_load = -centrifugal_global * centreline;

  TubeFluidElement e;
  e.mass = rotate_to_global(tube.fluid_density * tube.bore_area * local.mass, lambda);
  e.coriolis = rotate_to_global(tube.flow_fraction * local.coriolis, lambda);
  e.flow_stiffness = per_flow_squared * centrifugal_global;
  e.pressure_stiffness = per_pressure * centrifugal_global;
  e.steady_flow_load = per_flow_squared * unit_load;
  e.steady_pressure_load = per_pressure * unit_load;
  return e;
}

}  // namespace cmfm
