// Spring-damper (bushing) between two nodes acting at a point in a local frame.
#include "cmfm/elements/element_matrices.hpp"

namespace cmfm {

Matrix12 bushing_matrix(const Matrix6& local, const Matrix3& frame, const Vector3& location,
                        const Vector3& node_a, const Vector3& node_b) {
  // Local relative motion at the point: d = Q^T (G_b q_b - G_a q_a), Q = blockdiag(frame, frame).
  Matrix6 q = Matrix6::Zero();
  q.topLeftCorner<3, 3>() = frame;
  q.bottomRightCorner<3, 3>() = frame;
  const Matrix6 global = q * local * q.transpose();
  Eigen::Matrix<double, 6, 12> b;
  b.leftCols<6>() = -rigid_transfer(node_a, location);
  b.rightCols<6>() = rigid_transfer(node_b, location);
  const Matrix12 k = b.transpose() * global * b;
  return 0.5 * (k + k.transpose());
}

}  // namespace cmfm
