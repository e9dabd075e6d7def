// Fluid terms of a fluid-conveying tube element (plug flow): see docs/formulation.md.
#include "cmfm/elements.hpp"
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

}  // namespace cmfm
