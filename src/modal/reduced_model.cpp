#include "cmfm/modal/reduced_model.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "../format.hpp"
#include "cmfm/error.hpp"

namespace cmfm {

Eigen::MatrixXd ReducedModel::operating_stiffness(double mass_flow, double pressure) const {
  return stiffness + mass_flow * mass_flow * flow_stiffness + pressure * pressure_stiffness;
}

ReducedModel reduce(const System& system, const Eigen::MatrixXd& basis) {
  const Eigen::Index n = static_cast<Eigen::Index>(system.size());
  if (basis.rows() != n || basis.cols() < 1) {
    throw InputError("reduce",
                     "the basis has " + std::to_string(basis.rows()) + " x " + std::to_string(basis.cols()) +
                         " entries for a model of " + std::to_string(n) + " free DOFs",
                     "give at least one column of length n (the free DOFs)");
  }
  const Eigen::MatrixXd mass_basis = system.mass.free * basis;
  const Eigen::MatrixXd gram = basis.transpose() * mass_basis;
  const double orthogonality =
      (gram - Eigen::MatrixXd::Identity(basis.cols(), basis.cols())).cwiseAbs().maxCoeff();
  if (!(orthogonality < 1e-8)) {
    throw InputError(
        "reduce",
        "the basis is not mass-orthonormal: max |V^T M V - I| = " + detail::format_number(orthogonality, 3),
        "use mass-normalised modes (undamped_modes) or coriolis_corrected_basis");
  }
  ReducedModel reduced;
  reduced.basis = basis;
  auto project = [&](const SparseMatrix& matrix) -> Eigen::MatrixXd {
    return basis.transpose() * (matrix * basis);
  };
  reduced.stiffness = project(system.stiffness.free);
  // K and D are symmetric: remove the round-off asymmetry of the projection.
  reduced.stiffness = 0.5 * (reduced.stiffness + reduced.stiffness.transpose()).eval();
  reduced.damping = project(system.damping.free);
  reduced.damping = 0.5 * (reduced.damping + reduced.damping.transpose()).eval();
  reduced.coriolis = project(system.coriolis.free);
  reduced.flow_stiffness = project(system.flow_stiffness.free);
  reduced.pressure_stiffness = project(system.pressure_stiffness.free);
  const Eigen::MatrixXd rigid = system.rigid_influence;
  reduced.casing_inertia =
      mass_basis.transpose() * rigid + basis.transpose() * Eigen::MatrixXd(system.mass.casing);
  reduced.casing_coriolis = basis.transpose() * (system.coriolis.free * rigid) +
                            basis.transpose() * Eigen::MatrixXd(system.coriolis.casing);
  return reduced;
}

Eigen::MatrixXd coriolis_corrected_basis(const System& system, const ModalBasis& modes, int corrected,
                                         const ProgressCallback& progress) {
  if (corrected < 0 || corrected > modes.count()) {
    throw InputError(
        "coriolis_corrected_basis",
        "asked to correct " + std::to_string(corrected) + " of " + std::to_string(modes.count()) + " modes",
        "give a number from 0 to the number of modes");
  }
  if (corrected == 0)
    return modes.shapes;
  const SparseMatrix& mass = system.mass.free;
  const int terms = std::max(1, modes.coriolis_correction_terms);
  const Eigen::Index vectors = static_cast<Eigen::Index>(corrected) * terms;
  Eigen::MatrixXd candidates(modes.shapes.rows(), vectors);
  if (modes.coriolis_correction.cols() >= vectors) {
    // Solved with the eigensolver's factorisation of K - sigma M: for sigma far below omega_i^2
    // (the default -1) the same span as K^-1 C1 v_i to O(sigma / omega^2).
    candidates = modes.coriolis_correction.leftCols(vectors);
  } else {
    if (progress)
      progress("static correction", 0, 0);
    Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> stiffness;
    stiffness.cholmod().print = 0;
    stiffness.compute(system.stiffness.free);
    if (stiffness.info() != Eigen::Success) {
      throw NumericalError("static correction",
                           "the stiffness matrix is singular (the model floats freely or is a mechanism)",
                           "support the model, or use the undamped modes without correction");
    }
    const Eigen::MatrixXd loads = system.coriolis.free * modes.shapes.leftCols(corrected);
    for (int i = 0; i < corrected; ++i) {
      candidates.col(i * terms) = stiffness.solve(loads.col(i));
      for (int t = 1; t < terms; ++t)
        candidates.col(i * terms + t) = stiffness.solve(mass * candidates.col(i * terms + t - 1));
    }
  }

  // M-orthonormalise (twice-is-enough Gram-Schmidt) against the modes and each other; drop what
  // is already in the span.
  Eigen::MatrixXd basis = modes.shapes;
  for (Eigen::Index j = 0; j < vectors; ++j) {
    Eigen::VectorXd w = candidates.col(j);
    const double scale = std::sqrt(w.dot(mass * w));
    for (int pass = 0; pass < 2; ++pass)
      w -= basis * (basis.transpose() * (mass * w));
    const double norm = std::sqrt(w.dot(mass * w));
    if (!(norm > 1e-10 * scale))
      continue;
    basis.conservativeResize(Eigen::NoChange, basis.cols() + 1);
    basis.col(basis.cols() - 1) = w / norm;
  }
  // Rayleigh-Ritz: V^T K V = diag, ascending.
  Eigen::MatrixXd k_small = basis.transpose() * (system.stiffness.free * basis);
  k_small = 0.5 * (k_small + k_small.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(k_small);
  Eigen::MatrixXd rotated = basis * ritz.eigenvectors();
  for (Eigen::Index i = 0; i < rotated.cols(); ++i) {
    const double modal_mass = rotated.col(i).dot(mass * rotated.col(i));
    rotated.col(i) /= std::sqrt(modal_mass);
  }
  return rotated;
}

}  // namespace cmfm
