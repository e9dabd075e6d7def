// Private: diagonal balancing, shared by the FE library's and the control library's frequency
// responses.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace cmfm::detail {

/// Diagonal balancing of a square matrix (Parlett & Reinsch 1969, the scaling step of LAPACK's
/// dgebal, which Eigen does not offer): powers of 2 d_i (exact) such that row and column i of
/// D^-1 A D have about equal norms. Used before the eigendecomposition of a reduced model (x = [z; z']
/// mixes displacements and velocities, so A's blocks differ by omega^2) and before the Hessenberg
/// reduction of the control library's frequency response (lumped masses 1e4 apart).
inline Eigen::VectorXd balancing(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd b = a;
  // Factors of 2 per step change the column norm by f and the row norm by 1/f: compare column f
  // with row / f, that is column f^2 with row (LAPACK's dgebal); |log2 f| is bounded so that no
  // factor can overflow.
  const double largest = std::ldexp(1.0, 200);
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      double column = b.col(i).cwiseAbs().sum() - std::abs(b(i, i));
      const double row = b.row(i).cwiseAbs().sum() - std::abs(b(i, i));
      if (column == 0 || row == 0)
        continue;
      const double sum = column + row;
      double f = 1;
      while (column < row / 2 && f < largest) {
        column *= 4;
        f *= 2;
      }
      while (column >= row * 2 && f > 1 / largest) {
        column /= 4;
        f /= 2;
      }
      if ((column + row) / f < 0.95 * sum) {
        changed = true;
        d[i] *= f;
        b.row(i) /= f;
        b.col(i) *= f;
      }
    }
  }
  return d;
}

}  // namespace cmfm::detail
