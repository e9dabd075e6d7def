// Axial bar (truss) in global coordinates, embedded in the 12 DOFs of a two-node element.
#include "cmfm/elements/element_matrices.hpp"

namespace cmfm {

namespace {
Matrix12 translational_blocks(const Matrix3& block) {
  Matrix12 k = Matrix12::Zero();
  k.block<3, 3>(0, 0) = block;
  k.block<3, 3>(6, 6) = block;
  k.block<3, 3>(0, 6) = -block;
  k.block<3, 3>(6, 0) = -block;
  return k;
}
}  // namespace

Matrix12 truss_stiffness(const Vector3& node_a, const Vector3& node_b, double axial_stiffness_ea) {
  const Vector3 axis = node_b - node_a;
  const double length = axis.norm();
  const Vector3 t = axis / length;
  return translational_blocks(axial_stiffness_ea / length * t * t.transpose());
}

Matrix12 truss_geometric_stiffness(const Vector3& node_a, const Vector3& node_b, double axial_force) {
  const Vector3 axis = node_b - node_a;
  const double length = axis.norm();
  const Vector3 t = axis / length;
  return translational_blocks(axial_force / length * (Matrix3::Identity() - t * t.transpose()));
}

Matrix12 truss_mass(double length, double mass_per_length) {
  // Consistent mass of linear shape functions: m L / 6 [2 1; 1 2] in each direction.
  Matrix12 m = Matrix12::Zero();
  const double c = mass_per_length * length / 6.0;
  for (int d = 0; d < 3; ++d) {
    m(d, d) = m(6 + d, 6 + d) = 2 * c;
    m(d, 6 + d) = m(6 + d, d) = c;
  }
  return m;
}

}  // namespace cmfm
