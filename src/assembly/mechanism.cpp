#include "mechanism.hpp"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "cmfm/error.hpp"

namespace cmfm::detail {

double zero_eigenvalue_threshold(const SparseMatrix& stiffness, const SparseMatrix& mass) {
  // The round-off of a computed zero eigenvalue is about eps * cond(K - sigma M) ~ 1e-16 times
  // the largest DOF-level K_jj / M_jj; 1e-13 of it leaves a margin of 1e3 and stays far below
  // the lowest real mode of any practical mesh.
  double scale = 0.0;
  for (long j = 0; j < stiffness.outerSize(); ++j) {
    const double m = mass.coeff(j, j), k = stiffness.coeff(j, j);
    if (m > 0)
      scale = std::max(scale, k / m);
  }
  return std::max(1e-6, 1e-13 * scale);
}

namespace {
[[noreturn]] void throw_mechanism(const DofMap& dofs, const Eigen::MatrixXd& null_modes,
                                  const std::string& what) {
  // The DOFs with the largest components of the null space.
  const Eigen::VectorXd amplitude = null_modes.rowwise().norm();
  const double largest = amplitude.maxCoeff();
  std::vector<std::size_t> moving;
  std::vector<std::string> labels;
  for (long i = 0; i < amplitude.size(); ++i) {
    if (amplitude[i] < 0.1 * largest)
      continue;
    moving.push_back(static_cast<std::size_t>(i));
    labels.push_back(dofs.label(moving.back()));
  }
  throw MechanismError("model", what + "; the motion involves " + dofs.describe(moving),
                       "add supports, elements or stiffer connections for these nodes and directions",
                       labels);
}
}  // namespace

void check_zero_energy_modes(const SparseMatrix& mass, const DofMap& dofs, const MatrixX6& rigid_influence,
                             const Eigen::VectorXd& eigenvalues, const Eigen::MatrixXd& shapes,
                             double threshold) {
  std::vector<long> zero;
  for (long i = 0; i < eigenvalues.size(); ++i)
    if (std::abs(eigenvalues[i]) < threshold)
      zero.push_back(i);
  const long allowed = dofs.grounded() ? 0 : 6;
  if (static_cast<long>(zero.size()) <= allowed)
    return;
  Eigen::MatrixXd null_modes(shapes.rows(), static_cast<long>(zero.size()));
  for (std::size_t k = 0; k < zero.size(); ++k)
    null_modes.col(static_cast<long>(k)) = shapes.col(zero[k]);
  if (!dofs.grounded()) {
    // Remove the rigid-body part (R spans it) so that only the mechanism remains.
    const Eigen::MatrixXd r = rigid_influence;
    const Eigen::MatrixXd mr = mass * r;
    null_modes -= r * (r.transpose() * mr).ldlt().solve(mr.transpose() * null_modes);
  }
  std::string what = std::to_string(zero.size()) + " zero-frequency modes in a " +
                     (dofs.grounded() ? "supported model (a supported model must have none"
                                      : "free model (at most six are rigid-body modes") +
                     "; zero means |omega^2| < " + format_number(threshold, 3) + " rad^2/s^2)";
  if (threshold > 1.0) {
    // The round-off level, not a real mechanism, may be the cause on a very fine mesh.
    what +=
        " (or the mesh is so fine for its section that these modes are lost in round-off: the threshold "
        "grows "
        "with the largest K_jj / M_jj; elements much shorter than the tube diameter cause it)";
  }
  throw_mechanism(dofs, null_modes, what);
}

void report_singular_stiffness(const SparseMatrix& stiffness, const SparseMatrix& mass, const DofMap& dofs,
                               const MatrixX6& rigid_influence, const std::string& context) {
  const long n = stiffness.rows();
  const long count = std::min<long>(12, n - 1);
  if (count >= 1) {
    try {
      ShiftInvertOperator op(stiffness, mass);
      Spectra::SparseSymMatProd<double> mass_op(mass);
      Spectra::SymGEigsShiftSolver<ShiftInvertOperator, Spectra::SparseSymMatProd<double>,
                                   Spectra::GEigsMode::ShiftInvert>
          solver(op, mass_op, count, std::min<long>(n, std::max<long>(2 * count + 1, 20)), -1.0);
      solver.init();
      solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10, Spectra::SortRule::SmallestAlge);
      if (solver.info() == Spectra::CompInfo::Successful) {
        Eigen::MatrixXd shapes = solver.eigenvectors();
        for (long i = 0; i < shapes.cols(); ++i)
          shapes.col(i) /= std::sqrt(shapes.col(i).dot(mass * shapes.col(i)));
        check_zero_energy_modes(mass, dofs, rigid_influence, solver.eigenvalues(), shapes,
                                zero_eigenvalue_threshold(stiffness, mass));
      }
    } catch (const MechanismError&) {
      throw;
    } catch (const Error&) {
      // fall through to the generic report
    }
  }
  throw MechanismError(
      "model",
      context +
          ": the free stiffness is singular (a mechanism), but its zero-energy motion could not be isolated",
      "check that every part is supported and every DOF has stiffness", {});
}

}  // namespace cmfm::detail
