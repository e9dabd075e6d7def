// Rigid body / lumped mass at a node, and the rigid transfer of a node's motion to a point.
#include "cmfm/elements/element_matrices.hpp"

namespace cmfm {

Matrix6 rigid_body_mass(const RigidBody& body) {
  // Kinetic energy with v_c = v_n + omega x c = [I, -[c]x] [v_n; omega]:
  // M = m [I; [c]x] [I, -[c]x] + blockdiag(0, I_c)   ([c]x^T = -[c]x).
  const Matrix3 c = cross_matrix(body.center_of_mass);
  Matrix6 m;
  m.topLeftCorner<3, 3>() = body.mass * Matrix3::Identity();
  m.topRightCorner<3, 3>() = -body.mass * c;
  m.bottomLeftCorner<3, 3>() = body.mass * c;
  m.bottomRightCorner<3, 3>() = body.inertia - body.mass * c * c;
  return m;
}

Matrix6 rigid_transfer(const Vector3& from_node, const Vector3& to_point) {
  // u_p = u_n + theta x r = u_n - [r]x theta, theta_p = theta.
  Matrix6 g = Matrix6::Identity();
  g.topRightCorner<3, 3>() = -cross_matrix(to_point - from_node);
  return g;
}

}  // namespace cmfm
